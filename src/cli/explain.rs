//! `mdlc explain CODE`: the entry of docs/diagnostics.md for a diagnostic code, as
//! `rustc --explain` does.

use super::Error;
use std::io::Write;

/// The reference of every diagnostic, built into the binary so that it matches the version.
const DIAGNOSTICS_MD: &str = include_str!("../../docs/diagnostics.md");

/// Every `### \`CODE\`` section: the code and its text up to the next heading.
fn sections(doc: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let starts = doc.match_indices("\n### `").map(|(i, _)| i + 1);
    for start in starts {
        let head = &doc[start + 5..];
        let Some(close) = head.find('`') else { continue };
        let code = &head[..close];
        let rest = &doc[start..];
        // The section ends at the next heading of any level outside a code block.
        let mut end = rest.len();
        let mut fenced = false;
        let mut at = 0;
        for line in rest.split_inclusive('\n') {
            if at > 0 {
                if line.starts_with("```") {
                    fenced = !fenced;
                } else if !fenced && line.starts_with('#') && line.trim_start_matches('#').starts_with(' ') {
                    end = at;
                    break;
                }
            }
            at += line.len();
        }
        out.push((code, rest[..end].trim_end()));
    }
    out
}

pub fn run(query: &str) -> Result<(), Error> {
    let all = sections(DIAGNOSTICS_MD);
    let q = query.trim().trim_matches('`');
    // `mdl::` may be left out, like any leading part of a code (`mdlc::lint::code`).
    match mdlc::lint::code(q).map(|code| all.iter().find(|(c, _)| *c == code)) {
        Ok(Some((_, text))) => {
            let _ = writeln!(std::io::stdout(), "{text}");
            Ok(())
        }
        Ok(None) => Err(Error::Usage(format!("`{q}` has no entry in docs/diagnostics.md (this is a bug in mdlc; please report it)"))),
        Err(mdlc::lint::NameError::Ambiguous(many)) => {
            let names: Vec<String> = many.iter().map(|c| format!("`{c}`")).collect();
            Err(Error::Usage(format!("`{query}` is the end of several codes: {}; give one whole", names.join(", "))))
        }
        Err(e) => {
            let mut message = format!("no diagnostic has the code `{query}`");
            // The suggestion in full, whether it came as a whole code or a last part.
            let suggestion = match e {
                mdlc::lint::NameError::Unknown { suggestion } => suggestion.and_then(|s| mdlc::lint::code(s).ok()),
                _ => None,
            };
            match suggestion {
                Some(s) => message.push_str(&format!("; did you mean `{s}`?")),
                None => message.push_str("; docs/diagnostics.md lists them all"),
            }
            Err(Error::Usage(message))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_is_found_and_ends_before_the_next() {
        let all = sections(DIAGNOSTICS_MD);
        assert!(all.len() > 50, "{}", all.len());
        for (code, text) in &all {
            assert!(code.starts_with("mdl::"), "{code}");
            assert!(text.starts_with(&format!("### `{code}`")), "{text}");
            assert_eq!(text.matches("\n### ").count(), 0, "{code}");
        }
        // Every code the lint table knows has its entry.
        for (code, _) in mdlc::lint::CODES {
            assert!(all.iter().any(|(c, _)| c == code), "{code}");
        }
    }

    #[test]
    fn headings_in_code_blocks_do_not_end_a_section() {
        let doc = "# D\n\n### `zz::a::x`\n\nA.\n\n```text\n# a comment line\n```\n\n### `zz::b::x`\n\nB.\n## Next\n";
        let all = sections(doc);
        assert_eq!(all, [("zz::a::x", "### `zz::a::x`\n\nA.\n\n```text\n# a comment line\n```"), ("zz::b::x", "### `zz::b::x`\n\nB.")]);
    }
}
