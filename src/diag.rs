//! Diagnostics: what every stage reports, and how they are shown (rustc-like text via miette, or
//! JSON lines). Wording lives with each stage; this module only carries and renders.

use crate::span::Span;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Warning,
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// A span with a short message. The first label of a [`Diag`] says what is wrong here; the
/// others say why ("limit declared here").
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// One diagnostic. `code` is `mdl::<stage>::<name>` and is listed in docs/diagnostics.md.
#[derive(Clone, Debug, PartialEq)]
pub struct Diag {
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    /// The primary label first; never empty.
    pub labels: Vec<Label>,
    pub help: Option<String>,
    /// A replacement that fixes it, where one is sure (the suggestion of a "did you mean"): what
    /// an editor offers as a quick fix.
    pub fix: Option<Box<Fix>>,
}

/// Text that replaces a span of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Fix {
    pub span: Span,
    pub replacement: String,
}

impl Diag {
    pub fn error(code: &'static str, message: impl Into<String>, span: Span, label: impl Into<String>) -> Diag {
        Diag::new(Severity::Error, code, message, span, label)
    }

    pub fn warning(code: &'static str, message: impl Into<String>, span: Span, label: impl Into<String>) -> Diag {
        Diag::new(Severity::Warning, code, message, span, label)
    }

    fn new(severity: Severity, code: &'static str, message: impl Into<String>, span: Span, label: impl Into<String>) -> Diag {
        Diag { code, severity, message: message.into(), labels: vec![Label { span, message: label.into() }], help: None, fix: None }
    }

    /// Adds a secondary label.
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Diag {
        self.labels.push(Label { span, message: message.into() });
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Diag {
        self.help = Some(help.into());
        self
    }

    /// Adds `help: did you mean ...?` when there is a suggestion.
    pub fn with_suggestion(self, suggestion: Option<&str>) -> Diag {
        match suggestion {
            Some(s) => self.with_help(format!("did you mean `{s}`?")),
            None => self,
        }
    }

    /// Adds the fix: `replacement` in place of `span`.
    pub fn with_fix(mut self, span: Span, replacement: String) -> Diag {
        self.fix = Some(Box::new(Fix { span, replacement }));
        self
    }

    /// [`Diag::with_suggestion`], and the suggestion as a fix: `replacement(suggestion)` in
    /// place of `span`.
    pub fn with_suggested_fix(self, suggestion: Option<&str>, span: Span, replacement: impl FnOnce(&str) -> String) -> Diag {
        match suggestion {
            Some(s) => self.with_suggestion(Some(s)).with_fix(span, replacement(s)),
            None => self,
        }
    }

    pub fn span(&self) -> Span {
        self.labels[0].span
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A bug in mdlc, reported rather than panicking.
pub const INTERNAL: &str = "mdl::internal";

pub fn internal(what: impl fmt::Display, span: Span) -> Diag {
    Diag::error(INTERNAL, format!("internal error: {what}"), span, "while checking this")
        .with_help("this is a bug in mdlc; please report it with the file that triggers it")
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a plausible typo.
/// Comparison ignores ASCII case.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = name.to_ascii_lowercase();
    let limit = (name.chars().count() / 3).max(1);
    candidates.into_iter().map(|c| (edit_distance(&lower, &c.to_ascii_lowercase()), c)).filter(|&(d, _)| d <= limit).min_by_key(|&(d, _)| d).map(|(_, c)| c)
}

/// Edit distance over chars where inserting, deleting, substituting a char or swapping two
/// adjacent chars costs one (optimal string alignment), so `angel` is one edit from `angle`.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // Three rows of the dynamic-programming table: two back, one back, current.
    let mut prev2: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur: Vec<usize> = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                cur[j] = cur[j].min(prev2[j - 2] + 1);
            }
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// Line and column (both 1-based; the column counts chars) of byte `offset` in `src`.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = floor_char_boundary(src, offset.min(src.len()));
    let before = &src[..offset];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// How diagnostics are printed.
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    pub color: bool,
    pub unicode: bool,
    pub width: usize,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions { color: false, unicode: true, width: 100 }
    }
}

/// Renders diagnostics like rustc: a header with severity, code and message, the source lines with
/// labels, `help:`, and a last line saying how to read more about the code (`mdlc explain`).
pub fn render_human(file: &str, src: &str, diags: &[Diag], opts: RenderOptions) -> String {
    use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteDiagnostic, NamedSource};

    let theme = match (opts.unicode, opts.color) {
        (true, true) => GraphicalTheme::unicode(),
        (true, false) => GraphicalTheme::unicode_nocolor(),
        (false, true) => GraphicalTheme::ascii(),
        (false, false) => GraphicalTheme::none(),
    };
    let handler = GraphicalReportHandler::new_themed(theme).with_width(opts.width).with_links(false);
    let mut out = String::new();
    for d in diags {
        let labels = d.labels.iter().enumerate().map(|(i, l)| {
            let span = visible_span(src, l.span);
            let msg = (!l.message.is_empty()).then(|| l.message.clone());
            if i == 0 {
                LabeledSpan::new_primary_with_span(msg, span)
            } else {
                LabeledSpan::new_with_span(msg, span)
            }
        });
        let mut md = MietteDiagnostic::new(d.message.clone())
            .with_code(d.code)
            .with_severity(match d.severity {
                Severity::Error => miette::Severity::Error,
                Severity::Warning => miette::Severity::Warning,
            })
            .with_labels(labels);
        if let Some(h) = &d.help {
            md = md.with_help(h.clone());
        }
        let report = miette::Report::new(md).with_source_code(NamedSource::new(file, src.to_string()));
        if handler.render_report(&mut out, report.as_ref()).is_err() {
            out.push_str(&format!("{}[{}]: {}\n", d.severity, d.code, d.message));
        }
        if !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str(&format!("  = explain: mdlc explain {}\n", d.code));
    }
    out
}

/// miette draws no empty label at the very end of the source: show it on the last character.
fn visible_span(src: &str, s: Span) -> Span {
    let s = clamp_span(src, s);
    if s.is_empty() && s.start == src.len() && s.start > 0 {
        let prev = floor_char_boundary(src, s.start - 1);
        return Span::new(prev, s.start);
    }
    s
}

fn clamp_span(src: &str, s: Span) -> Span {
    let start = floor_char_boundary(src, s.start.min(src.len()));
    let end = floor_char_boundary(src, s.end.min(src.len())).max(start);
    Span::new(start, end)
}

/// One diagnostic with its places as lines and columns: what `--format json` prints (schema in
/// docs/diagnostics.md) and what the embeddings (`crate::embed`) hand to their callers.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Record {
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub file: String,
    /// Byte offsets of the primary label, `end` exclusive.
    pub start: usize,
    pub end: usize,
    /// 1-based; the column counts characters.
    pub line: usize,
    pub column: usize,
    /// Every label, the primary one first.
    pub labels: Vec<RecordLabel>,
    pub help: Option<String>,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RecordLabel {
    pub message: String,
    pub primary: bool,
    pub start: usize,
    pub end: usize,
    pub line: usize,
    pub column: usize,
}

/// `d` in `file` (whose text is `src`) as a [`Record`].
pub fn record(file: &str, src: &str, d: &Diag) -> Record {
    let place = |span: Span| {
        let s = clamp_span(src, span);
        let (line, column) = line_col(src, s.start);
        (s, line, column)
    };
    let (span, line, column) = place(d.span());
    let labels = d
        .labels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let (s, line, column) = place(l.span);
            RecordLabel { message: l.message.clone(), primary: i == 0, start: s.start, end: s.end, line, column }
        })
        .collect();
    Record {
        code: d.code,
        severity: d.severity,
        message: d.message.clone(),
        file: file.to_string(),
        start: span.start,
        end: span.end,
        line,
        column,
        labels,
        help: d.help.clone(),
    }
}

/// One diagnostic as a JSON object (schema in docs/diagnostics.md), its keys in alphabetical
/// order.
pub fn to_json(file: &str, src: &str, d: &Diag) -> serde_json::Value {
    serde_json::to_value(record(file, src, d)).unwrap_or(serde_json::Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn did_you_mean_finds_a_near_name_ignoring_case() {
        let names = ["LKnee", "RKnee", "LAnkle1"];
        assert_eq!(did_you_mean("Lknee", names), Some("LKnee"));
        assert_eq!(did_you_mean("LKne", names), Some("LKnee"));
        assert_eq!(did_you_mean("Elbow", names), None);
    }

    #[test]
    fn a_swap_of_two_letters_is_one_edit() {
        assert_eq!(edit_distance("angel", "angle"), 1);
        assert_eq!(edit_distance("nmae", "name"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(did_you_mean("angel", ["angle", "delta"]), Some("angle"));
    }

    #[test]
    fn line_col_counts_lines_and_chars() {
        let src = "ab\ncdé\nf";
        assert_eq!(line_col(src, 0), (1, 1));
        assert_eq!(line_col(src, 4), (2, 2));
        assert_eq!(line_col(src, 8), (3, 1));
    }
}
