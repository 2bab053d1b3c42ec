//! `mdlc explain CODE`: the entry of docs/diagnostics.md for a diagnostic code, as
//! `rustc --explain` does, as text for a terminal: the Markdown taken off, the example checked
//! here and its diagnostics shown as `mdlc check` shows them. `mdlc explain` lists the codes.

use super::Error;
use std::io::Write;

pub fn run(query: Option<&str>) -> Result<(), Error> {
    let all = mdlc::explain::entries();
    let Some(query) = query else {
        let _ = std::io::stdout().write_all(list(&all).as_bytes());
        return Ok(());
    };
    let q = query.trim().trim_matches('`');
    // `mdl::` may be left out, like any leading part of a code (`mdlc::lint::code`).
    match mdlc::lint::code(q).map(|code| all.iter().find(|(c, _)| *c == code)) {
        Ok(Some((code, text))) => {
            let _ = std::io::stdout().write_all(render(code, text).as_bytes());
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

/// Every code, its severity and the first sentence of its entry, one a line.
fn list(all: &[(&str, &str)]) -> String {
    let width = all.iter().map(|(c, _)| c.len()).max().unwrap_or(0);
    let mut out = String::new();
    for (code, text) in all {
        let first = paragraphs(text).into_iter().next().unwrap_or_default();
        let (severity, about) = match first.strip_prefix("**") {
            Some(rest) => rest.split_once("**").map_or(("", rest), |(s, a)| (s.trim_end_matches('.'), a.trim())),
            None => ("", first.as_str()),
        };
        let sentence = about.split_inclusive(". ").next().unwrap_or(about).trim_end();
        out.push_str(&format!("{code:<width$}  {severity:<7}  {}\n", plain(sentence)));
    }
    out
}

/// A section's paragraphs outside code blocks, each on one line.
fn paragraphs(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    let mut current = String::new();
    for line in text.lines().skip(1) {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        if line.trim().is_empty() {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
        } else {
            if !current.is_empty() {
                current.push(' ');
            }
            current.push_str(line.trim());
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Markdown emphasis and links taken off (`[text](url)` is its text).
fn plain(s: &str) -> String {
    let s = s.replace("**", "");
    let mut out = String::new();
    let mut rest = s.as_str();
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](") else { break };
        let Some(close) = rest[open + mid..].find(')') else { break };
        out.push_str(&rest[..open]);
        out.push_str(&rest[open + 1..open + mid]);
        rest = &rest[open + mid + close + 1..];
    }
    out.push_str(rest);
    out
}

/// A section for a terminal: the code and its severity, the text wrapped at 90 columns without
/// Markdown or what only the test suite needs, the example indented, and the example's
/// diagnostics as `mdlc check` renders them (checked now, so they are this version's).
fn render(code: &str, text: &str) -> String {
    let mut out = format!("{code}\n\n");
    let mut example: Option<(String, &str)> = None;
    let mut block: Option<(String, Vec<&str>)> = None;
    let mut paragraph = String::new();
    let flush = |paragraph: &mut String, out: &mut String| {
        if paragraph.is_empty() {
            return;
        }
        // What is about the project's own tests (fixtures, headers) is left out.
        let text = if paragraph.starts_with("Example") {
            "Example:".to_string()
        } else {
            let kept: Vec<&str> = paragraph.split_inclusive(". ").filter(|s| !s.contains("fixture") && !s.contains("expect:")).collect();
            plain(kept.concat().trim())
        };
        if !text.is_empty() {
            out.push_str(&wrap(&text, 90));
            out.push('\n');
        }
        paragraph.clear();
    };
    for line in text.lines().skip(1) {
        if let Some((lang, lines)) = &mut block {
            if !line.starts_with("```") {
                lines.push(line);
                continue;
            }
            let shown: Vec<&str> = lines.iter().copied().filter(|l| !l.contains("expect:")).collect();
            if lang == "text" {
                // The example's own diagnostics, rendered now. An entry without an example to
                // check shows none: its sketch is in no format `mdlc check` prints.
                match example.as_ref().map(|(src, name)| checked(src, name)).filter(|r| !r.is_empty()) {
                    Some(rendered) => out.push_str(&indent(&rendered)),
                    None => {
                        block = None;
                        continue;
                    }
                }
            } else {
                let src = shown.join("\n");
                out.push_str(&indent(&src));
                if lang == "xml" || lang == "step" {
                    example = Some((src, if lang == "xml" { "example.xml" } else { "example.step" }));
                }
            }
            out.push('\n');
            block = None;
            continue;
        }
        if let Some(lang) = line.strip_prefix("```") {
            flush(&mut paragraph, &mut out);
            block = Some((lang.trim().to_string(), Vec::new()));
        } else if line.trim().is_empty() {
            flush(&mut paragraph, &mut out);
        } else {
            if !paragraph.is_empty() {
                paragraph.push(' ');
            }
            paragraph.push_str(line.trim());
        }
    }
    flush(&mut paragraph, &mut out);
    // An example that was only a sketch leaves its heading alone at the end.
    match out.trim_end().strip_suffix("Example:") {
        Some(kept) => format!("{}\n", kept.trim_end()),
        None => out,
    }
}

/// `src` checked as a file named `name` for the NAO, rendered as `mdlc check` does (no color).
fn checked(src: &str, name: &str) -> String {
    let robot = mdlc::target::default_robot();
    let checked = mdlc::driver::check(src.as_bytes(), &robot, &mdlc::driver::Options::default().for_file(name));
    mdlc::diag::render_human(name, &checked.src, &checked.diags, mdlc::diag::RenderOptions { width: 86, ..Default::default() })
}

fn indent(text: &str) -> String {
    text.lines().map(|l| if l.is_empty() { "\n".to_string() } else { format!("    {l}\n") }).collect()
}

/// `text` broken into lines of at most `width` characters at blanks.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_is_shown_without_markdown_with_its_example_checked_now() {
        let all = mdlc::explain::entries();
        let (code, text) = all.iter().find(|(c, _)| *c == "mdl::check::joint_limit").unwrap();
        let shown = render(code, text);
        assert!(shown.starts_with("mdl::check::joint_limit\n\nerror. "), "{shown}");
        for raw in ["###", "**", "```", "](", "expect:", "fixture"] {
            assert!(!shown.contains(raw), "{raw} in:\n{shown}");
        }
        // The example's diagnostic as `mdlc check` draws it, with the source line under it.
        assert!(shown.contains("× target 60° is outside the range of `LKnee`") && shown.contains("╭─[example.xml:"), "{shown}");
        let listed = list(&all);
        assert_eq!(listed.lines().count(), all.len());
        assert!(listed.lines().any(|l| l.starts_with("mdl::check::joint_limit") && l.contains("error")), "{listed}");
    }
}
