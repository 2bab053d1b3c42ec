//! ArithExpression (seed Appendix C.2): a logos lexer, an adapter feeding the lalrpop grammar in
//! `grammar/expr.lalrpop`, and a printer.
//!
//! # Tokens
//! | token | form | becomes |
//! |---|---|---|
//! | number | `1`, `1.5`, `.5`, `5.`, `1e-3`, `2.5E+4` | [`ExprKind::Number`]; a literal that does not fit in an `f64` is `mdl::syntax::number_out_of_range` |
//! | `pi` | `pi` | [`ExprKind::Pi`] |
//! | identifier | letters, digits, `_`, not starting with a digit, dotted segments: `t`, `gyro.x`, `joint.LKnee` | [`ExprKind::Var`], or the name of a call |
//! | `p<digits>` | `p0`, `p12` | [`ExprKind::PosParam`] (`p12x` is an identifier) |
//! | `$name` | `$A1` | [`ExprKind::NamedParam`] (`A1`, without the `$`) |
//! | punctuation | `+ - * / ^ \| ( ) ,` | |
//!
//! Space, tab, CR and LF separate tokens; any other character is `mdl::syntax::unknown_character`.
//!
//! # Precedence (loosest first)
//! | level | operators | associativity | example |
//! |---|---|---|---|
//! | 1 | binary `+ -` | left | `1-2-3` = `(1-2)-3` = −4 |
//! | 2 | `* /` | left | `8/4/2` = 1 |
//! | 3 | unary `-` | prefix | `-2^2` = `-(2^2)` = −4; `-a*b` = `(-a)*b` |
//! | 4 | `^` | right | `2^3^2` = `2^9` = 512; the exponent may be negated: `2^-1` = 0.5 |
//! | 5 | atoms | | number, `pi`, variable, `p<i>`, `$name`, `( e )`, `\| e \|`, `name(e, ...)` |
//!
//! `|` opens an absolute value where an operand is expected and closes one after an operand, so
//! `|a|-|b|` is `abs(a) - abs(b)` and `||a|-|b||` nests. There is no implicit multiplication
//! (`2pi` and `2(3)` are errors) and no unary plus. A call takes zero or more comma-separated
//! arguments; its name is checked when lowering, not here.
//!
//! # Spans and depth
//! Every node's span covers its text, including any parentheses around it (parentheses leave no
//! node); spans are mapped through [`MappedText::span`] into the file. Nesting (each operator,
//! parenthesis, `|...|` and call is one level) deeper than [`MAX_DEPTH`] is refused while parsing
//! with `mdl::syntax::expression_too_deep`, so a parsed tree is at most that deep and recursive
//! passes over it (printing, lowering, dropping) cannot overflow the stack.

use super::ast::{BinOp, Expr, ExprKind};
use crate::diag::Diag;
use crate::span::MappedText;
use lalrpop_util::ParseError;
use logos::Logos;
use std::ops::Range;

lalrpop_util::lalrpop_mod!(
    #[allow(clippy::unwrap_used)]
    grammar,
    "/expr.rs"
);

/// The deepest nesting the parser accepts.
pub const MAX_DEPTH: u32 = 256;

/// Parses one expression; spans in the result and in the diagnostics point into the file through
/// `text`'s map. `None` when the text is not an expression (the diagnostics say why).
pub fn parse(text: &MappedText) -> (Option<Expr>, Vec<Diag>) {
    let src = text.text.as_str();
    if Lexer::new(src).next().is_none() {
        return (None, vec![msg::empty(text.whole())]);
    }
    let tokens = Lexer::new(src).map(|t| t.map_err(Error::Lex));
    match grammar::ExprParser::new().parse(text, tokens) {
        Ok(n) => (Some(n.expr), Vec::new()),
        Err(e) => (None, vec![diagnose(text, e)]),
    }
}

/// [`parse`] of a string that starts at offset 0 of its file.
pub fn parse_str(src: &str) -> (Option<Expr>, Vec<Diag>) {
    parse(&MappedText::verbatim(src, 0))
}

/// Prints `e` with the fewest parentheses that make [`parse`] give the same tree back (spans
/// aside), spaces around binary `+ -` only. Numbers are printed so they re-read as the same `f64`.
/// Names are printed as they are, so a `Var("pi")` would come back as `Pi`; the parser never
/// makes one.
pub fn print(e: &Expr) -> String {
    let mut out = String::new();
    write(&mut out, e, 1);
    out
}

/// The precedence level of the table in the module doc at which `e` is written.
fn level(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Binary(BinOp::Add | BinOp::Sub, ..) => 1,
        ExprKind::Binary(BinOp::Mul | BinOp::Div, ..) => 2,
        ExprKind::Neg(_) => 3,
        ExprKind::Number(v) if v.is_sign_negative() => 3,
        ExprKind::Binary(BinOp::Pow, ..) => 4,
        _ => 5,
    }
}

/// Writes `e` where the grammar expects a node of level `min` or higher.
fn write(out: &mut String, e: &Expr, min: u8) {
    if level(e) < min {
        out.push('(');
        write(out, e, 1);
        out.push(')');
        return;
    }
    match &e.kind {
        ExprKind::Number(v) => {
            // A negative literal (never made by the parser) is written as a negation.
            if v.is_sign_negative() {
                out.push('-');
            }
            let (plain, exp) = (format!("{}", v.abs()), format!("{:e}", v.abs()));
            out.push_str(if exp.len() < plain.len() { &exp } else { &plain });
        }
        ExprKind::Pi => out.push_str("pi"),
        ExprKind::Var(name) => out.push_str(name),
        ExprKind::PosParam(i) => out.push_str(&format!("p{i}")),
        ExprKind::NamedParam(name) => out.push_str(&format!("${name}")),
        ExprKind::Neg(x) => {
            out.push('-');
            write(out, x, 3);
        }
        ExprKind::Binary(op, l, r) => {
            let (lmin, rmin) = match op {
                BinOp::Add | BinOp::Sub => (1, 2),
                BinOp::Mul | BinOp::Div => (2, 3),
                BinOp::Pow => (5, 3),
            };
            write(out, l, lmin);
            match op {
                BinOp::Add | BinOp::Sub => out.push_str(&format!(" {} ", op.symbol())),
                _ => out.push_str(op.symbol()),
            }
            write(out, r, rmin);
        }
        ExprKind::Abs(x) => {
            out.push('|');
            write(out, x, 1);
            out.push('|');
        }
        ExprKind::Call { name, args, .. } => {
            out.push_str(name);
            out.push('(');
            for (i, a) in args.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write(out, a, 1);
            }
            out.push(')');
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Lexer

#[derive(Logos, Clone, Copy, Debug, PartialEq)]
#[logos(skip r"[ \t\r\n]+")]
enum RawTok {
    #[regex(r"[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?")]
    #[regex(r"\.[0-9]+([eE][+-]?[0-9]+)?")]
    Number,
    #[token("pi")]
    Pi,
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*")]
    Ident,
    #[regex(r"p[0-9]+", priority = 10)]
    PosParam,
    #[regex(r"\$[A-Za-z_][A-Za-z0-9_]*")]
    NamedParam,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("^")]
    Caret,
    #[token("|")]
    Bar,
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token(",")]
    Comma,
}

/// A token as the grammar sees it, with literals already converted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tok<'a> {
    Number(f64),
    Pi,
    Ident(&'a str),
    PosParam(u32),
    /// Without the `$`.
    NamedParam(&'a str),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Bar,
    LParen,
    RParen,
    Comma,
}

/// A lexical error with the byte range (in the lexed text) of the offending input.
#[derive(Clone, Debug, PartialEq)]
pub enum LexError {
    UnknownChar(char, Range<usize>),
    /// A number literal that overflows `f64`.
    NumberOutOfRange(Range<usize>),
    /// A `p<i>` index that overflows `u32`.
    ParamOutOfRange(Range<usize>),
}

/// The adapter from logos to lalrpop: `(start, token, end)` triples with offsets into the text.
pub struct Lexer<'a> {
    inner: logos::Lexer<'a, RawTok>,
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a str) -> Lexer<'a> {
        Lexer { inner: RawTok::lexer(src) }
    }
}

impl<'a> Iterator for Lexer<'a> {
    type Item = Result<(usize, Tok<'a>, usize), LexError>;

    fn next(&mut self) -> Option<Self::Item> {
        let raw = self.inner.next()?;
        let r = self.inner.span();
        let slice = self.inner.slice();
        let tok = match raw {
            Err(()) => {
                // logos reports the text it could not match; the culprit is its first char.
                let src = self.inner.source();
                let c = src.get(r.start..).and_then(|s| s.chars().next()).unwrap_or('\u{fffd}');
                let at = r.start..r.start + c.len_utf8();
                // Resume right after that char, not after whatever logos swallowed.
                self.inner = RawTok::lexer(src);
                self.inner.bump(at.end);
                return Some(Err(LexError::UnknownChar(c, at)));
            }
            Ok(RawTok::Number) => match slice.parse::<f64>() {
                Ok(v) if v.is_finite() => Tok::Number(v),
                _ => return Some(Err(LexError::NumberOutOfRange(r))),
            },
            Ok(RawTok::PosParam) => match slice[1..].parse::<u32>() {
                Ok(i) => Tok::PosParam(i),
                Err(_) => return Some(Err(LexError::ParamOutOfRange(r))),
            },
            Ok(RawTok::Pi) => Tok::Pi,
            Ok(RawTok::Ident) => Tok::Ident(slice),
            Ok(RawTok::NamedParam) => Tok::NamedParam(&slice[1..]),
            Ok(RawTok::Plus) => Tok::Plus,
            Ok(RawTok::Minus) => Tok::Minus,
            Ok(RawTok::Star) => Tok::Star,
            Ok(RawTok::Slash) => Tok::Slash,
            Ok(RawTok::Caret) => Tok::Caret,
            Ok(RawTok::Bar) => Tok::Bar,
            Ok(RawTok::LParen) => Tok::LParen,
            Ok(RawTok::RParen) => Tok::RParen,
            Ok(RawTok::Comma) => Tok::Comma,
        };
        Some(Ok((r.start, tok, r.end)))
    }
}

// ---------------------------------------------------------------------------------------------
// Grammar support

/// The error type of the grammar: a lexical error, or nesting deeper than [`MAX_DEPTH`] at the
/// operator or opening token `at` (text offsets).
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    Lex(LexError),
    TooDeep { at: Range<usize> },
}

/// A node under construction and how deeply it nests (an atom is 1).
pub struct Node {
    expr: Expr,
    depth: u32,
}

fn node(text: &MappedText, whole: Range<usize>, op: Range<usize>, depth: u32, kind: ExprKind) -> Result<Node, Error> {
    if depth > MAX_DEPTH {
        return Err(Error::TooDeep { at: op });
    }
    Ok(Node { expr: Expr { kind, span: text.span(whole) }, depth })
}

fn binary<T>(text: &MappedText, whole: Range<usize>, (op, at): (BinOp, Range<usize>), l: Node, r: Node) -> Result<Node, ParseError<usize, T, Error>> {
    let depth = l.depth.max(r.depth) + 1;
    node(text, whole, at, depth, ExprKind::Binary(op, Box::new(l.expr), Box::new(r.expr))).map_err(user)
}

fn user<T>(error: Error) -> ParseError<usize, T, Error> {
    ParseError::User { error }
}

// ---------------------------------------------------------------------------------------------
// Diagnostics

fn diagnose(text: &MappedText, e: ParseError<usize, Tok<'_>, Error>) -> Diag {
    let src = text.text.as_str();
    match e {
        ParseError::User { error: Error::Lex(LexError::UnknownChar(c, at)) } => msg::unknown_character(c, text.span(at)),
        ParseError::User { error: Error::Lex(LexError::NumberOutOfRange(at)) } => msg::number_out_of_range(&src[at.clone()], text.span(at)),
        ParseError::User { error: Error::Lex(LexError::ParamOutOfRange(at)) } => msg::param_out_of_range(&src[at.clone()], text.span(at)),
        ParseError::User { error: Error::TooDeep { at } } => msg::too_deep(text.span(at)),
        ParseError::UnrecognizedEof { location, expected } => {
            let open = unclosed(src).map(|(at, open)| (text.span(at), open));
            msg::unexpected_end(text.span(location..location), &expected, open)
        }
        ParseError::UnrecognizedToken { token: (l, tok, r), expected } => unexpected(text, l..r, tok, &expected),
        ParseError::ExtraToken { token: (l, tok, r) } => unexpected(text, l..r, tok, &[]),
        // The lexer is ours; lalrpop only makes this error with its built-in one.
        ParseError::InvalidToken { location } => crate::diag::internal("lalrpop reported an invalid token", text.span(location..location)),
    }
}

fn unexpected(text: &MappedText, at: Range<usize>, tok: Tok<'_>, expected: &[String]) -> Diag {
    let starts_operand = matches!(tok, Tok::Number(_) | Tok::Pi | Tok::Ident(_) | Tok::PosParam(_) | Tok::NamedParam(_) | Tok::LParen | Tok::Bar);
    msg::unexpected_token(&tok, &text.text[at.clone()], text.span(at), expected, starts_operand)
}

/// The innermost `(` or `|` left open at the end of `src`, which the parser accepted up to its
/// end. A `|` opens where an operand is expected and closes after one, as in the grammar.
fn unclosed(src: &str) -> Option<(Range<usize>, char)> {
    let mut open: Vec<(Range<usize>, char)> = Vec::new();
    let mut after_operand = false;
    for t in Lexer::new(src) {
        let Ok((l, tok, r)) = t else { break };
        match tok {
            Tok::LParen => {
                open.push((l..r, '('));
                after_operand = false;
            }
            Tok::Bar if !after_operand => open.push((l..r, '|')),
            Tok::RParen | Tok::Bar => {
                open.pop();
                after_operand = true;
            }
            Tok::Number(_) | Tok::Pi | Tok::Ident(_) | Tok::PosParam(_) | Tok::NamedParam(_) => after_operand = true,
            Tok::Plus | Tok::Minus | Tok::Star | Tok::Slash | Tok::Caret | Tok::Comma => after_operand = false,
        }
    }
    open.pop()
}

pub(crate) use msg::with_lookalike;

mod msg {
    //! The wording of every diagnostic of the expression parser.
    use super::{Tok, MAX_DEPTH};
    use crate::diag::Diag;
    use crate::span::Span;

    pub const EMPTY_EXPRESSION: &str = "mdl::syntax::empty_expression";
    pub const UNKNOWN_CHARACTER: &str = "mdl::syntax::unknown_character";
    pub const NUMBER_OUT_OF_RANGE: &str = "mdl::syntax::number_out_of_range";
    pub const EXPRESSION_TOO_DEEP: &str = "mdl::syntax::expression_too_deep";
    pub const UNEXPECTED_END: &str = "mdl::syntax::unexpected_end_of_expression";
    pub const UNEXPECTED_TOKEN: &str = "mdl::syntax::unexpected_token";

    pub fn empty(span: Span) -> Diag {
        Diag::error(EMPTY_EXPRESSION, "empty expression", span, "expected an expression here").with_help("write a number or an expression, for example `0`")
    }

    pub fn unknown_character(c: char, span: Span) -> Diag {
        let d = Diag::error(UNKNOWN_CHARACTER, format!("unknown character `{}` in expression", c.escape_debug()), span, "not part of any expression token");
        // Typographic look-alikes, as a word processor or a PDF gives them.
        with_lookalike(d, c, span, "expressions use numbers, names, `pi`, `p<i>`, `$name`, `+ - * / ^`, `|x|`, parentheses and `name(args)`")
    }

    /// `d` (an unknown character `c` at `span`) with help: the ASCII character a typographic
    /// look-alike stands for, as help and as its fix, else `otherwise`.
    pub fn with_lookalike(d: Diag, c: char, span: Span, otherwise: &str) -> Diag {
        match lookalike(c) {
            Some((ascii, name)) => d
                .with_help(format!("did you mean `{ascii}`? this is {name} (U+{:04X}), not the ASCII `{ascii}`", u32::from(c)))
                .with_fix(span, ascii.to_string()),
            None => d.with_help(otherwise),
        }
    }

    /// The ASCII character a typographic one stands for, and its name.
    pub fn lookalike(c: char) -> Option<(char, &'static str)> {
        Some(match c {
            '\u{2212}' => ('-', "a minus sign"),
            '\u{2013}' => ('-', "an en dash"),
            '\u{2014}' => ('-', "an em dash"),
            '\u{00D7}' | '\u{22C5}' => ('*', "a multiplication sign"),
            '\u{00F7}' | '\u{2215}' => ('/', "a division sign"),
            '\u{00A0}' => (' ', "a no-break space"),
            _ => return None,
        })
    }

    /// The literal `number` does not fit in an `f64`.
    pub fn number_out_of_range(number: &str, span: Span) -> Diag {
        Diag::error(NUMBER_OUT_OF_RANGE, format!("`{number}` does not fit in a 64-bit float"), span, "number out of range")
            .with_help(format!("the largest finite number is about {:e}", f64::MAX))
    }

    /// The index of `p<i>` (the token `param`) does not fit in a `u32`.
    pub fn param_out_of_range(param: &str, span: Span) -> Diag {
        Diag::error(NUMBER_OUT_OF_RANGE, format!("`{param}` is not a valid parameter index"), span, "index out of range")
            .with_help(format!("parameter indices go up to {}", u32::MAX))
    }

    /// The token at `span` nests deeper than [`MAX_DEPTH`].
    pub fn too_deep(span: Span) -> Diag {
        Diag::error(
            EXPRESSION_TOO_DEEP,
            format!("expression is nested more than {MAX_DEPTH} levels deep"),
            span,
            format!("this reaches nesting level {}", MAX_DEPTH + 1),
        )
        .with_help("simplify the expression or remove redundant parentheses")
    }

    /// The expression ends at `end` where one of `expected` should come; `open` is the innermost
    /// `(` or `|` left open, if any, and where.
    pub fn unexpected_end(end: Span, expected: &[String], open: Option<(Span, char)>) -> Diag {
        let mut d = Diag::error(UNEXPECTED_END, "unexpected end of expression", end, expected_list(expected));
        if let Some((at, open)) = open {
            d = d.with_label(at, format!("`{open}` opened here"));
            let close = if open == '(' { ')' } else { '|' };
            if expected.iter().any(|x| x.contains(&format!("`{close}`"))) {
                d = d.with_help(format!("add `{close}` to close it"));
            }
        }
        d
    }

    /// The token `tok`, written `slice`, at `span` where one of `expected` (or the end, if none)
    /// should come; `starts_operand`: it could begin an operand.
    pub fn unexpected_token(tok: &Tok<'_>, slice: &str, span: Span, expected: &[String], starts_operand: bool) -> Diag {
        let what = match tok {
            Tok::Number(_) => format!("number `{slice}`"),
            Tok::Ident(_) => format!("identifier `{slice}`"),
            _ => format!("`{slice}`"),
        };
        let label = if expected.is_empty() { "expected the end of the expression".to_string() } else { expected_list(expected) };
        let d = Diag::error(UNEXPECTED_TOKEN, format!("unexpected {what}"), span, label);
        if starts_operand && expected.iter().any(|x| x.contains("`*`")) {
            d.with_help("there is no implicit multiplication; write `*` between factors")
        } else {
            d
        }
    }

    /// "expected number", "expected `)` or `+`", "expected one of number, identifier, `(`".
    fn expected_list(expected: &[String]) -> String {
        let names: Vec<&str> = expected.iter().map(|x| x.trim_matches('"')).collect();
        match names.as_slice() {
            [] => "unexpected here".to_string(),
            [one] => format!("expected {one}"),
            [a, b] => format!("expected {a} or {b}"),
            _ => format!("expected one of {}", names.join(", ")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::span::Span;
    use crate::test_rng::Rng;

    fn parsed(src: &str) -> Expr {
        let (e, diags) = parse_str(src);
        assert!(diags.is_empty(), "{src:?} gave {diags:#?}");
        e.expect("no diagnostics means a tree")
    }

    /// The tree as an s-expression, spans left out: `-2^2` is `(neg (^ 2 2))`.
    fn sexp(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(v) => format!("{v}"),
            ExprKind::Pi => "pi".to_string(),
            ExprKind::Var(n) => n.clone(),
            ExprKind::PosParam(i) => format!("p{i}"),
            ExprKind::NamedParam(n) => format!("${n}"),
            ExprKind::Neg(x) => format!("(neg {})", sexp(x)),
            ExprKind::Binary(op, l, r) => format!("({} {} {})", op.symbol(), sexp(l), sexp(r)),
            ExprKind::Abs(x) => format!("(abs {})", sexp(x)),
            ExprKind::Call { name, args, .. } => {
                let args: Vec<String> = args.iter().map(sexp).collect();
                format!("(call {name}{})", args.iter().map(|a| format!(" {a}")).collect::<String>())
            }
        }
    }

    fn tree(src: &str) -> String {
        sexp(&parsed(src))
    }

    /// The same tree with every span set to the default, for comparisons that ignore spans.
    fn without_spans(e: &Expr) -> Expr {
        let b = |x: &Expr| Box::new(without_spans(x));
        let kind = match &e.kind {
            ExprKind::Neg(x) => ExprKind::Neg(b(x)),
            ExprKind::Binary(op, l, r) => ExprKind::Binary(*op, b(l), b(r)),
            ExprKind::Abs(x) => ExprKind::Abs(b(x)),
            ExprKind::Call { name, args, .. } => {
                ExprKind::Call { name: name.clone(), name_span: Span::default(), args: args.iter().map(without_spans).collect() }
            }
            leaf => leaf.clone(),
        };
        Expr { kind, span: Span::default() }
    }

    fn only_diag(src: &str) -> Diag {
        let (e, diags) = parse_str(src);
        assert!(e.is_none(), "{src:?} should not parse");
        assert_eq!(diags.len(), 1, "{src:?} gave {diags:#?}");
        diags.into_iter().next().expect("one diagnostic")
    }

    #[test]
    fn numbers_are_read_in_every_form() {
        for (src, v) in [("1", 1.0), ("1.5", 1.5), (".5", 0.5), ("5.", 5.0), ("1e-3", 1e-3), ("2.5E+4", 2.5e4), ("007", 7.0)] {
            assert_eq!(parsed(src).kind, ExprKind::Number(v), "{src}");
        }
    }

    #[test]
    fn names_params_and_pi_are_told_apart() {
        assert_eq!(parsed("pi").kind, ExprKind::Pi);
        assert_eq!(parsed("p3").kind, ExprKind::PosParam(3));
        assert_eq!(parsed("$A1").kind, ExprKind::NamedParam("A1".into()));
        for name in ["t", "gyro.x", "joint.LKnee", "pi2", "p12x", "p1.x", "_a"] {
            assert_eq!(parsed(name).kind, ExprKind::Var(name.into()), "{name}");
        }
    }

    #[test]
    fn the_lexer_reports_each_unknown_character_and_goes_on_after_it() {
        let toks: Vec<_> = Lexer::new("a#é$b 1e 5.x").collect();
        assert_eq!(
            toks,
            [
                Ok((0, Tok::Ident("a"), 1)),
                Err(LexError::UnknownChar('#', 1..2)),
                Err(LexError::UnknownChar('é', 2..4)),
                Ok((4, Tok::NamedParam("b"), 6)),
                Ok((7, Tok::Number(1.0), 8)),
                Ok((8, Tok::Ident("e"), 9)),
                Ok((10, Tok::Number(5.0), 12)),
                Ok((12, Tok::Ident("x"), 13)),
            ]
        );
    }

    #[test]
    fn unary_minus_binds_looser_than_power() {
        assert_eq!(tree("-2^2"), "(neg (^ 2 2))");
    }

    #[test]
    fn power_is_right_associative() {
        assert_eq!(tree("2^3^2"), "(^ 2 (^ 3 2))");
    }

    #[test]
    fn an_exponent_may_be_negated() {
        assert_eq!(tree("2^-1"), "(^ 2 (neg 1))");
        assert_eq!(tree("2^-1*3"), "(* (^ 2 (neg 1)) 3)");
        assert_eq!(tree("2^--3^2"), "(^ 2 (neg (neg (^ 3 2))))");
    }

    #[test]
    fn addition_and_multiplication_are_left_associative() {
        assert_eq!(tree("1-2-3"), "(- (- 1 2) 3)");
        assert_eq!(tree("8/4/2"), "(/ (/ 8 4) 2)");
        assert_eq!(tree("1+2*3-4/5"), "(- (+ 1 (* 2 3)) (/ 4 5))");
        assert_eq!(tree("-a*b"), "(* (neg a) b)");
        assert_eq!(tree("a--b"), "(- a (neg b))");
    }

    #[test]
    fn bars_close_after_an_operand_and_open_elsewhere() {
        assert_eq!(tree("|a|-|b|"), "(- (abs a) (abs b))");
        assert_eq!(tree("||a|-|b||"), "(abs (- (abs a) (abs b)))");
        assert_eq!(tree("|-a|"), "(abs (neg a))");
    }

    #[test]
    fn parentheses_group_and_calls_take_any_number_of_arguments() {
        assert_eq!(tree("(1+2)*3"), "(* (+ 1 2) 3)");
        assert_eq!(tree("f()"), "(call f)");
        assert_eq!(tree("max(1, 2*t, |x|)"), "(call max 1 (* 2 t) (abs x))");
        assert_eq!(tree("sin(2*pi*t/p1)+$A1"), "(+ (call sin (/ (* (* 2 pi) t) p1)) $A1)");
    }

    #[test]
    fn spans_cover_each_node_and_its_parentheses() {
        let e = parsed("30 + |gyro.x|");
        assert_eq!(e.span, Span::new(0, 13));
        let ExprKind::Binary(BinOp::Add, l, r) = &e.kind else { panic!("{e:?}") };
        assert_eq!(l.span, Span::new(0, 2));
        assert_eq!(r.span, Span::new(5, 13));
        let ExprKind::Abs(v) = &r.kind else { panic!("{r:?}") };
        assert_eq!(v.kind, ExprKind::Var("gyro.x".into()));
        assert_eq!(v.span, Span::new(6, 12));

        let e = parsed(" (1) * 2");
        let ExprKind::Binary(BinOp::Mul, l, _) = &e.kind else { panic!("{e:?}") };
        assert_eq!((l.span, e.span), (Span::new(1, 4), Span::new(1, 8)));

        let e = parsed("max(1, 2)");
        let ExprKind::Call { name_span, args, .. } = &e.kind else { panic!("{e:?}") };
        assert_eq!((*name_span, args[1].span), (Span::new(0, 3), Span::new(7, 8)));
    }

    #[test]
    fn spans_of_trees_and_diagnostics_are_mapped_into_the_file() {
        let (e, diags) = parse(&MappedText::verbatim("30 + |gyro.x|", 100));
        assert!(diags.is_empty());
        let e = e.expect("parses");
        let ExprKind::Binary(_, _, r) = &e.kind else { panic!("{e:?}") };
        let ExprKind::Abs(v) = &r.kind else { panic!("{r:?}") };
        assert_eq!((e.span, v.span), (Span::new(100, 113), Span::new(106, 112)));

        let (_, diags) = parse(&MappedText::verbatim("1 + #", 100));
        assert_eq!(diags[0].span(), Span::new(104, 105));
    }

    #[test]
    fn an_unknown_character_is_reported_with_its_span() {
        let d = only_diag("1 # 2");
        assert_eq!(d.code, "mdl::syntax::unknown_character");
        assert_eq!(d.message, "unknown character `#` in expression");
        assert_eq!(d.span(), Span::new(2, 3));
        let d = only_diag("1 + é");
        assert_eq!((d.code, d.span()), ("mdl::syntax::unknown_character", Span::new(4, 6)));
        assert_eq!(only_diag("$").code, "mdl::syntax::unknown_character");
        assert_eq!(only_diag("gyro.").span(), Span::new(4, 5));
    }

    #[test]
    fn a_number_that_overflows_f64_is_out_of_range() {
        let d = only_diag("2 * 1e400");
        assert_eq!(d.code, "mdl::syntax::number_out_of_range");
        assert_eq!(d.message, "`1e400` does not fit in a 64-bit float");
        assert_eq!(d.span(), Span::new(4, 9));
        let huge = format!("1{}", "0".repeat(400));
        assert_eq!(only_diag(&huge).code, "mdl::syntax::number_out_of_range");
        let d = only_diag("p99999999999");
        assert_eq!((d.code, d.span()), ("mdl::syntax::number_out_of_range", Span::new(0, 12)));
        // Underflow is not overflow: it is the nearest f64, zero.
        assert_eq!(parsed("1e-400").kind, ExprKind::Number(0.0));
    }

    #[test]
    fn an_unexpected_token_says_what_was_expected() {
        let d = only_diag("1 + )");
        assert_eq!(d.code, "mdl::syntax::unexpected_token");
        assert_eq!(d.message, "unexpected `)`");
        assert_eq!(d.span(), Span::new(4, 5));
        assert_eq!(d.labels[0].message, "expected one of number, `pi`, identifier, parameter `p<i>`, parameter `$name`, `-`, `(`, `|`");

        let d = only_diag("2 x");
        assert_eq!(d.message, "unexpected identifier `x`");
        assert!(d.help.as_deref().is_some_and(|h| h.contains("implicit multiplication")), "{d:?}");
        assert_eq!(only_diag("2(3)").message, "unexpected `(`");
        assert_eq!(only_diag("f(1,)").message, "unexpected `)`");
        assert_eq!(only_diag("+1").message, "unexpected `+`");
        assert_eq!(only_diag("1 2").message, "unexpected number `2`");
    }

    #[test]
    fn an_unexpected_end_points_at_the_end_and_at_the_unclosed_opener() {
        let d = only_diag("(1 + 2  ");
        assert_eq!(d.code, "mdl::syntax::unexpected_end_of_expression");
        assert_eq!(d.message, "unexpected end of expression");
        assert_eq!(d.span(), Span::point(6));
        assert_eq!(d.labels[1].span, Span::new(0, 1));
        assert_eq!(d.labels[1].message, "`(` opened here");
        assert_eq!(d.help.as_deref(), Some("add `)` to close it"));

        let d = only_diag("1 + |a - (b)");
        assert_eq!((d.labels[1].span, d.labels[1].message.as_str()), (Span::new(4, 5), "`|` opened here"));

        let d = only_diag("1 +");
        assert_eq!((d.span(), d.labels.len()), (Span::point(3), 1));
        assert!(d.labels[0].message.contains("number"), "{d:?}");
    }

    #[test]
    fn an_empty_expression_is_reported() {
        for src in ["", "  \t\r\n"] {
            let d = only_diag(src);
            assert_eq!(d.code, "mdl::syntax::empty_expression", "{src:?}");
            assert_eq!(d.message, "empty expression");
        }
    }

    #[test]
    fn nesting_up_to_the_limit_is_accepted_and_one_more_level_is_not() {
        let at = |n: usize| format!("{}1{}", "(".repeat(n), ")".repeat(n));
        assert!(parse_str(&at(MAX_DEPTH as usize - 1)).0.is_some());
        let d = only_diag(&at(MAX_DEPTH as usize));
        assert_eq!(d.code, "mdl::syntax::expression_too_deep");
        assert_eq!(d.message, "expression is nested more than 256 levels deep");
        assert_eq!(d.span(), Span::new(0, 1));
    }

    #[test]
    fn ten_thousand_levels_of_any_kind_give_a_diagnostic_without_overflowing() {
        const N: usize = 10_000;
        let cases = [
            (format!("{}1{}", "(".repeat(N), ")".repeat(N)), "mdl::syntax::expression_too_deep"),
            (format!("{}x", "-".repeat(N)), "mdl::syntax::expression_too_deep"),
            (vec!["1"; N].join("+"), "mdl::syntax::expression_too_deep"),
            (format!("{}2", "2^".repeat(N)), "mdl::syntax::expression_too_deep"),
            (format!("{}x{}", "|".repeat(N), "|".repeat(N)), "mdl::syntax::expression_too_deep"),
            (format!("{}{}", "f(".repeat(N), ")".repeat(N)), "mdl::syntax::expression_too_deep"),
            ("|".repeat(N), "mdl::syntax::unexpected_end_of_expression"),
            ("(".repeat(N), "mdl::syntax::unexpected_end_of_expression"),
            (format!("{}1 1", "(".repeat(N)), "mdl::syntax::unexpected_token"),
        ];
        for (src, code) in cases {
            assert_eq!(only_diag(&src).code, code, "{}...", &src[..20]);
        }
    }

    #[test]
    fn print_uses_the_fewest_parentheses() {
        for src in [
            "(1 + 2)*3",
            "1 - (2 - 3)",
            "1 - 2 - 3",
            "a*(b*c)",
            "a/b*c",
            "2^3^2",
            "(2^3)^2",
            "-2^2",
            "(-2)^2",
            "2^-1",
            "-a*b",
            "-(a*b)",
            "a - -b",
            "--x",
            "|a| - |b|",
            "||a| - |b||",
            "max(1, f(), |-t|)",
            "sin(2*pi*t/p1) + $A1",
            "gyro.x",
        ] {
            assert_eq!(print(&parsed(src)), src);
        }
    }

    #[test]
    fn print_writes_numbers_that_read_back_bit_for_bit() {
        for v in [0.0, 0.1, 1.5, 100.0, 1e21, 1e-7, 123456789.125, 5e-324, f64::MAX, f64::MIN_POSITIVE] {
            let e = Expr { kind: ExprKind::Number(v), span: Span::default() };
            let ExprKind::Number(back) = parsed(&print(&e)).kind else { panic!("{v}") };
            assert_eq!(back.to_bits(), v.to_bits(), "{v} printed as {}", print(&e));
        }
        assert_eq!(print(&parsed("1e300")), "1e300");
        let neg = Expr { kind: ExprKind::Number(-2.0), span: Span::default() };
        let pow = Expr { kind: ExprKind::Binary(BinOp::Pow, Box::new(neg.clone()), Box::new(neg)), span: Span::default() };
        assert_eq!(print(&pow), "(-2)^-2");
    }

    fn random_tree(rng: &mut Rng, depth: u32) -> Expr {
        let b = |rng: &mut Rng| Box::new(random_tree(rng, depth - 1));
        let kind = if depth == 0 || rng.below(4) == 0 {
            match rng.below(6) {
                0 => {
                    let bits = f64::from_bits(rng.next()).abs();
                    ExprKind::Number(if bits.is_finite() { bits } else { 1.0 })
                }
                1 => ExprKind::Number([0.0, 1.0, 0.5, 2.5e4, 1e-3, 1e21, 360.0][rng.below(7)]),
                2 => ExprKind::Pi,
                3 => ExprKind::Var(["t", "gyro.x", "joint.LKnee", "_a1"][rng.below(4)].into()),
                4 => ExprKind::PosParam(rng.below(20) as u32),
                _ => ExprKind::NamedParam("A1".into()),
            }
        } else {
            match rng.below(10) {
                0 | 1 => ExprKind::Neg(b(rng)),
                2 => ExprKind::Abs(b(rng)),
                3 => {
                    let args = (0..rng.below(4)).map(|_| random_tree(rng, depth - 1)).collect();
                    ExprKind::Call { name: "f".into(), name_span: Span::default(), args }
                }
                _ => {
                    let op = [BinOp::Add, BinOp::Sub, BinOp::Mul, BinOp::Div, BinOp::Pow][rng.below(5)];
                    ExprKind::Binary(op, b(rng), b(rng))
                }
            }
        };
        Expr { kind, span: Span::default() }
    }

    #[test]
    fn printing_then_parsing_gives_back_the_same_tree() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..3000 {
            let e = random_tree(&mut rng, 7);
            let text = print(&e);
            let (back, diags) = parse_str(&text);
            assert!(diags.is_empty(), "{text} gave {diags:#?}");
            assert_eq!(back.as_ref().map(without_spans), Some(e.clone()), "{text}");

            // No pair of grouping parentheses can be dropped without changing the tree.
            let bytes = text.as_bytes();
            let mut open = Vec::new();
            for (i, &c) in bytes.iter().enumerate() {
                match c {
                    b'(' => open.push((i, i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'))),
                    b')' => {
                        let Some((j, is_call)) = open.pop() else { panic!("{text}") };
                        if !is_call {
                            let fewer = format!("{}{}{}", &text[..j], &text[j + 1..i], &text[i + 1..]);
                            let (again, _) = parse_str(&fewer);
                            assert_ne!(again.as_ref().map(without_spans), Some(e.clone()), "{text}: {fewer} is the same tree");
                        }
                    }
                    _ => {}
                }
            }
        }
    }
}
