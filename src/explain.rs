//! The reference of every diagnostic (docs/diagnostics.md), built in so that it matches the
//! version: `mdlc explain CODE` shows an entry, the language server's hover on a code too.

/// docs/diagnostics.md.
const DIAGNOSTICS_MD: &str = include_str!("../docs/diagnostics.md");

/// Every entry of the built-in reference: the code and its Markdown, in the document's order.
pub fn entries() -> Vec<(&'static str, &'static str)> {
    sections(DIAGNOSTICS_MD)
}

/// The entry of `code` (a whole code, `mdl::check::joint_limit`), as Markdown.
pub fn entry(code: &str) -> Option<&'static str> {
    entries().into_iter().find(|(c, _)| *c == code).map(|(_, text)| text)
}

/// Every `### \`CODE\`` section: the code and its text up to the next heading.
pub fn sections(doc: &str) -> Vec<(&str, &str)> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_is_found_and_ends_before_the_next() {
        let all = entries();
        assert!(all.len() > 50, "{}", all.len());
        for (code, text) in &all {
            assert!(code.starts_with("mdl::"), "{code}");
            assert!(text.starts_with(&format!("### `{code}`")), "{text}");
            assert_eq!(text.matches("\n### ").count(), 0, "{code}");
        }
        // Every code the lint table knows has its entry.
        for (code, _) in crate::lint::CODES {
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
