//! The best behavior as a file in its own language: the found values in place of the `<param
//! value>` defaults, by editing only those stretches of the source (as `lower::mirror` does), so
//! that comments and layout stay; a header comment records how the values were found.

use crate::syntax::{self, ast};

/// Why the values cannot be written back.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WriteBackError {
    /// A step script: it declares no `<param>`.
    #[error("a step script declares no `<param>` to write values into")]
    StepScript,
    /// The behavior does not parse.
    #[error("the behavior does not parse")]
    Unparsed,
    #[error("the behavior declares no parameter `{0}`")]
    NoSuchParam(String),
    /// The parameter is declared without a `value`.
    #[error("parameter `{0}` has no `value` to replace")]
    NoValue(String),
    /// The value's span is not in the text (a value from an entity).
    #[error("the value of `{0}` is not where the file has it")]
    Misplaced(String),
    #[error("two parameters' values overlap in the text (an entity?)")]
    Overlap,
}

/// `src` with each parameter of `values` given its value in its `<param value="...">`, and
/// `provenance` (lines without `--`) as a comment before the behavior; or why not.
pub fn write_back(src: &str, values: &[(String, f64)], provenance: &[String]) -> Result<String, WriteBackError> {
    let (file, _) = syntax::parse_file(src, None, None);
    let params = match &file {
        Some(ast::File::Slot(b)) => &b.params,
        Some(ast::File::Fourier(b)) => &b.params,
        Some(ast::File::Odw(b)) => &b.params,
        Some(ast::File::Step(_)) => return Err(WriteBackError::StepScript),
        None => return Err(WriteBackError::Unparsed),
    };
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    for (name, v) in values {
        let p = params.iter().find(|p| &p.name == name).ok_or_else(|| WriteBackError::NoSuchParam(name.clone()))?;
        let e = p.value.as_ref().ok_or_else(|| WriteBackError::NoValue(name.clone()))?;
        let (start, end) = (e.span.start, e.span.end);
        if end > src.len() || start > end || !src.is_char_boundary(start) || !src.is_char_boundary(end) {
            return Err(WriteBackError::Misplaced(name.clone()));
        }
        edits.push((start, end, number(*v)));
    }
    edits.sort_by_key(|e| e.0);
    if edits.windows(2).any(|w| w[0].1 > w[1].0) {
        return Err(WriteBackError::Overlap);
    }
    let mut out = String::with_capacity(src.len() + 512);
    // The header goes after an XML declaration, else first.
    let body_at = if src.trim_start().starts_with("<?xml") { src.find("?>").map_or(0, |i| i + 2) } else { 0 };
    out.push_str(&src[..body_at]);
    if body_at > 0 {
        out.push('\n');
    }
    out.push_str("<!--\n");
    for line in provenance {
        out.push_str("  ");
        out.push_str(&line.replace("--", "- -"));
        out.push('\n');
    }
    out.push_str("-->\n");
    // The line break after the declaration is the one written above.
    let rest = &src[body_at..];
    let mut at = if body_at > 0 { body_at + (rest.len() - rest.trim_start_matches(['\r', '\n']).len()) } else { 0 };
    for (start, end, text) in edits {
        out.push_str(&src[at..start]);
        out.push_str(&text);
        at = end;
    }
    out.push_str(&src[at..]);
    Ok(out)
}

/// A value as written back: exact (the shortest text that reads back as the same f64).
pub fn number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_values_change_and_the_header_is_first() {
        let src = "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<behavior name=\"x\" type=\"fourier\">\n  <param name=\"kp\" value=\"3\" min=\"0\" max=\"20\" />\n  <param name=\"kd\"  value=\" 0.1 \" min=\"0\" max=\"2\"/>\n</behavior>\n";
        let out = write_back(src, &[("kd".into(), 0.25), ("kp".into(), 4.5)], &["found by -- hc".into()]).unwrap();
        assert_eq!(
            out,
            "<?xml version=\"1.0\"?>\n<!--\n  found by - - hc\n-->\n<!-- a comment -->\n<behavior name=\"x\" type=\"fourier\">\n  <param name=\"kp\" value=\"4.5\" min=\"0\" max=\"20\" />\n  <param name=\"kd\"  value=\" 0.25 \" min=\"0\" max=\"2\"/>\n</behavior>\n"
        );
        assert_eq!(write_back(src, &[("kq".into(), 1.0)], &[]), Err(WriteBackError::NoSuchParam("kq".into())));
    }
}
