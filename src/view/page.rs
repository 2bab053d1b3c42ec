//! The page `mdlc view` writes: one HTML file with its style, its script (src/view/viewer.js,
//! ours) and the record inline, which needs nothing else when it is opened.

use super::Record;

const TEMPLATE: &str = include_str!("page.html");
const STYLE: &str = include_str!("viewer.css");
const SCRIPT: &str = include_str!("viewer.js");

/// The page that replays `record`.
pub fn page(record: &Record) -> String {
    // Inside <script>, `</script` ends the element and `<!--` can start a comment that hides
    // its end: with every `<` written `\u003c` (only strings hold one) the JSON says the same.
    let json = record.to_json().replace('<', "\\u003c");
    let title = escape(&record.title);
    // The markers are looked for in the template only, never in what replaces them.
    let mut out = String::with_capacity(TEMPLATE.len() + STYLE.len() + SCRIPT.len() + json.len());
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start..].find("}}") else { break };
        let with = match &rest[start + 2..start + len] {
            "title" => title.as_str(),
            "style" => STYLE,
            "script" => SCRIPT,
            "record" => json.as_str(),
            _ => &rest[start..start + len + 2],
        };
        out.push_str(&rest[..start]);
        out.push_str(with);
        rest = &rest[start + len + 2..];
    }
    out.push_str(rest);
    out
}

/// Text as HTML shows it.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}
