//! Directives: settings a behavior file gives mdlc in a comment, the same way in every language.
//!
//! A comment whose text starts with `mdlc:` is a directive, `name(arg, ...)`:
//!
//! ```text
//! # mdlc: robot(t1)                                  (step script: a comment line)
//! <!-- mdlc: allow(joint_limit_clamped) -->          (XML: a comment anywhere)
//! ```
//!
//! This module only reads their form; what each one means (which robot, which lint, which
//! timeout) is up to the part of mdlc that uses it, which also reports a bad argument. A comment
//! that starts with `mdlc:` but is not of that form, or names no known directive, is an error: a
//! mistyped directive must not be silently ignored.

use crate::diag::Diag;
use crate::span::Span;

/// The directives mdlc knows.
pub const NAMES: [&str; 6] = ["robot", "allow", "warn", "deny", "timeout", "repeat"];

const PREFIX: &str = "mdlc:";

/// One `name(arg, ...)` read from a comment.
#[derive(Clone, Debug, PartialEq)]
pub struct Directive {
    pub name: String,
    pub name_span: Span,
    pub args: Vec<Arg>,
    /// From the name to the closing parenthesis.
    pub span: Span,
}

/// One argument of a directive, blanks around it removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    pub text: String,
    pub span: Span,
}

impl Directive {
    /// The argument of a directive that takes exactly one, or the error that says it takes one.
    pub fn single(&self) -> Result<&Arg, Diag> {
        match self.args.as_slice() {
            [one] => Ok(one),
            _ => Err(msg::not_single(self)),
        }
    }
}

pub use msg::{MALFORMED, UNKNOWN};

/// Reads the directives in the comments of a file: comment lines (`#`) of a step script, or
/// `<!-- -->` comments of an XML file (outside CDATA sections).
pub fn scan(src: &str, xml: bool) -> (Vec<Directive>, Vec<Diag>) {
    let mut out = Vec::new();
    let mut diags = Vec::new();
    let mut read = |body: &str, at: usize| {
        let trimmed = body.trim_start();
        if let Some(rest) = trimmed.strip_prefix(PREFIX) {
            let at = at + (body.len() - trimmed.len()) + PREFIX.len();
            match parse(rest, at) {
                Ok(d) => out.push(d),
                Err(d) => diags.push(d),
            }
        }
    };
    if xml {
        let mut i = 0;
        while let Some(open) = src[i..].find("<!").map(|k| i + k) {
            let rest = &src[open..];
            if rest.starts_with("<![CDATA[") {
                i = rest.find("]]>").map_or(src.len(), |k| open + k + 3);
            } else if rest.starts_with("<!--") {
                let body = open + 4;
                let end = src[body..].find("-->").map_or(src.len(), |k| body + k);
                read(&src[body..end], body);
                i = (end + 3).min(src.len());
            } else {
                i = open + 2;
            }
        }
    } else {
        let mut at = 0;
        for line in src.split_inclusive('\n') {
            let text = line.trim_end_matches(['\n', '\r']);
            let blank = text.len() - text.trim_start_matches([' ', '\t']).len();
            if let Some(body) = text[blank..].strip_prefix('#') {
                read(body, at + blank + 1);
            }
            at += line.len();
        }
    }
    (out, diags)
}

/// `name(arg, ...)` with blanks anywhere between the parts, starting at file offset `at`.
fn parse(text: &str, at: usize) -> Result<Directive, Diag> {
    let text = text.trim_end();
    let start = text.len() - text.trim_start().len();
    let name_len = text[start..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(text.len() - start);
    let name = &text[start..start + name_len];
    let name_span = Span::new(at + start, at + start + name_len);
    if name.is_empty() {
        return Err(msg::malformed(Span::new(at, at + text.len().max(1)), "expected a directive name"));
    }
    if !NAMES.contains(&name) {
        return Err(msg::unknown(name, name_span));
    }
    let after = start + name_len;
    let open = after + (text[after..].len() - text[after..].trim_start().len());
    if !text[open..].starts_with('(') {
        return Err(msg::malformed(Span::new(at + open, at + open + 1), "expected `(`"));
    }
    let Some(close) = text[open..].find(')').map(|k| open + k) else {
        return Err(msg::malformed(Span::new(at + open, at + text.len()), "this `(` is never closed"));
    };
    if !text[close + 1..].trim().is_empty() {
        return Err(msg::malformed(Span::new(at + close + 1, at + text.len()), "nothing may follow the `)`"));
    }
    let mut args = Vec::new();
    let inner = &text[open + 1..close];
    if !inner.trim().is_empty() {
        let mut from = open + 1;
        for part in inner.split(',') {
            let lead = part.len() - part.trim_start().len();
            let arg = part.trim();
            if arg.is_empty() || arg.contains('(') {
                let span = Span::new(at + from, at + from + part.len().max(1));
                return Err(msg::malformed(span, "expected an argument"));
            }
            args.push(Arg { text: arg.to_string(), span: Span::new(at + from + lead, at + from + lead + arg.len()) });
            from += part.len() + 1;
        }
    }
    Ok(Directive { name: name.to_string(), name_span, args, span: Span::new(at + start, at + close + 1) })
}

mod msg {
    //! The wording of the diagnostics about a directive's form.
    use super::{Directive, NAMES};
    use crate::diag::{did_you_mean, Diag};
    use crate::span::Span;

    pub const MALFORMED: &str = "mdl::syntax::malformed_directive";
    pub const UNKNOWN: &str = "mdl::syntax::unknown_directive";

    /// `d` takes one argument and has another number of them.
    pub fn not_single(d: &Directive) -> Diag {
        Diag::error(MALFORMED, format!("`{}` takes one argument, not {}", d.name, d.args.len()), d.span, "here")
            .with_help(format!("write it as `mdlc: {}(VALUE)`", d.name))
    }

    /// An `mdlc:` comment not of the form `NAME(ARG, ...)`; `label` says what is wrong at `span`.
    pub fn malformed(span: Span, label: &str) -> Diag {
        Diag::error(MALFORMED, "this `mdlc:` comment is not a directive", span, label)
            .with_help("a directive is `mdlc: NAME(ARG, ...)`, for example `mdlc: robot(t1)`; directives: robot, allow, warn, deny, timeout")
    }

    /// `name` at `span` is none of [`NAMES`].
    pub fn unknown(name: &str, span: Span) -> Diag {
        let d = Diag::error(UNKNOWN, format!("unknown directive `{name}`"), span, "not a directive");
        match did_you_mean(name, NAMES) {
            Some(s) => d.with_help(format!("did you mean `{s}`?")),
            None => d.with_help("directives: robot, allow, warn, deny, timeout"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(src: &str, xml: bool) -> Directive {
        let (mut ds, diags) = scan(src, xml);
        assert!(diags.is_empty(), "{diags:?}");
        assert_eq!(ds.len(), 1, "{ds:?}");
        ds.remove(0)
    }

    fn error(src: &str, xml: bool) -> Diag {
        let (ds, mut diags) = scan(src, xml);
        assert!(ds.is_empty(), "{ds:?}");
        assert_eq!(diags.len(), 1, "{diags:?}");
        diags.remove(0)
    }

    #[test]
    fn a_step_comment_line_gives_a_directive_with_spans_into_the_file() {
        let src = "j8 -60 2 g4\n  #mdlc:  robot( t1 )\n";
        let d = one(src, false);
        assert_eq!(d.name, "robot");
        assert_eq!(&src[d.name_span.start..d.name_span.end], "robot");
        assert_eq!(d.args.len(), 1);
        assert_eq!(d.args[0].text, "t1");
        assert_eq!(&src[d.args[0].span.start..d.args[0].span.end], "t1");
        assert_eq!(&src[d.span.start..d.span.end], "robot( t1 )");
    }

    #[test]
    fn xml_comments_anywhere_give_directives_and_cdata_does_not() {
        let src = "<?xml version=\"1.0\"?>\n<!-- mdlc: allow(a, mdl::check::joint_limit_clamped) -->\n<behavior>\
                   <![CDATA[ <!-- mdlc: robot(k1) --> ]]><!--mdlc:timeout(3)--></behavior>";
        let (ds, diags) = scan(src, true);
        assert!(diags.is_empty(), "{diags:?}");
        let names: Vec<_> = ds.iter().map(|d| (d.name.as_str(), d.args.iter().map(|a| a.text.as_str()).collect::<Vec<_>>())).collect();
        assert_eq!(names, [("allow", vec!["a", "mdl::check::joint_limit_clamped"]), ("timeout", vec!["3"])]);
        assert_eq!(&src[ds[0].args[1].span.start..ds[0].args[1].span.end], "mdl::check::joint_limit_clamped");
    }

    #[test]
    fn ordinary_comments_are_not_directives() {
        for (src, xml) in [("# mdlc is great\n# robot(t1)\n", false), ("<!-- robot(t1) --><b/>", true), ("j8 0 1 # mdlc: robot(t1)", false)] {
            let (ds, diags) = scan(src, xml);
            assert!(ds.is_empty() && diags.is_empty(), "{src}: {ds:?} {diags:?}");
        }
    }

    #[test]
    fn a_mistyped_directive_is_an_error_with_a_suggestion() {
        let d = error("# mdlc: robto(t1)\n", false);
        assert_eq!(d.code, UNKNOWN);
        assert_eq!(d.help.as_deref(), Some("did you mean `robot`?"));
        let d = error("# mdlc: frobnicate(1)\n", false);
        assert_eq!(d.help.as_deref(), Some("directives: robot, allow, warn, deny, timeout"));
    }

    #[test]
    fn malformed_directives_say_what_was_expected() {
        for (src, label) in [
            ("# mdlc: robot t1\n", "expected `(`"),
            ("# mdlc: robot(t1\n", "this `(` is never closed"),
            ("# mdlc: robot(t1) and more\n", "nothing may follow the `)`"),
            ("# mdlc: allow(a,,b)\n", "expected an argument"),
            ("# mdlc:\n", "expected a directive name"),
            ("<!-- mdlc: (x) --><b/>", "expected a directive name"),
        ] {
            let d = error(src, src.starts_with('<'));
            assert_eq!(d.code, MALFORMED, "{src}");
            assert_eq!(d.labels[0].message, label, "{src}");
        }
    }

    #[test]
    fn empty_parentheses_give_no_arguments_and_single_says_so() {
        let d = one("# mdlc: timeout()\n", false);
        assert!(d.args.is_empty());
        assert_eq!(d.single().unwrap_err().message, "`timeout` takes one argument, not 0");
        let d = one("# mdlc: timeout(2.5)\n", false);
        assert_eq!(d.single().unwrap().text, "2.5");
    }

    #[test]
    fn an_unclosed_xml_comment_still_ends_the_scan() {
        let (ds, diags) = scan("<b/><!-- mdlc: robot(t1)", true);
        assert_eq!(ds.len(), 1);
        assert!(diags.is_empty());
    }
}
