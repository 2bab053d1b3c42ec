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

lalrpop_util::lalrpop_mod!(grammar, "/expr.rs");

/// The deepest nesting the parser accepts.
pub const MAX_DEPTH: u32 = 256;

/// Parses one expression; spans in the result and in the diagnostics point into the file through
/// `text`'s map. `None` when the text is not an expression (the diagnostics say why).
pub fn parse(text: &MappedText) -> (Option<Expr>, Vec<Diag>) {
    let src = text.text.as_str();
    if Lexer::new(src).next().is_none() {
        let d = Diag::error("mdl::syntax::empty_expression", "empty expression", text.whole(), "expected an expression here")
            .with_help("write a number or an expression, for example `0`");
        return (None, vec![d]);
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
        ParseError::User { error: Error::Lex(LexError::UnknownChar(c, at)) } => Diag::error(
            "mdl::syntax::unknown_character",
            format!("unknown character `{}` in expression", c.escape_debug()),
            text.span(at),
            "not part of any expression token",
        )
        .with_help("expressions use numbers, names, `pi`, `p<i>`, `$name`, `+ - * / ^`, `|x|`, parentheses and `name(args)`"),
        ParseError::User { error: Error::Lex(LexError::NumberOutOfRange(at)) } => Diag::error(
            "mdl::syntax::number_out_of_range",
            format!("`{}` does not fit in a 64-bit float", &src[at.clone()]),
            text.span(at),
            "number out of range",
        )
        .with_help(format!("the largest finite number is about {:e}", f64::MAX)),
        ParseError::User { error: Error::Lex(LexError::ParamOutOfRange(at)) } => Diag::error(
            "mdl::syntax::number_out_of_range",
            format!("`{}` is not a valid parameter index", &src[at.clone()]),
            text.span(at),
            "index out of range",
        )
        .with_help(format!("parameter indices go up to {}", u32::MAX)),
        ParseError::User { error: Error::TooDeep { at } } => Diag::error(
            "mdl::syntax::expression_too_deep",
            format!("expression is nested more than {MAX_DEPTH} levels deep"),
            text.span(at),
            format!("this reaches nesting level {}", MAX_DEPTH + 1),
        )
        .with_help("simplify the expression or remove redundant parentheses"),
        ParseError::UnrecognizedEof { location, expected } => {
            let mut d = Diag::error(
                "mdl::syntax::unexpected_end_of_expression",
                "unexpected end of expression",
                text.span(location..location),
                expected_list(&expected),
            );
            if let Some((at, open)) = unclosed(src) {
                d = d.with_label(text.span(at), format!("`{open}` opened here"));
                let close = if open == '(' { ')' } else { '|' };
                if expected.iter().any(|x| x.contains(&format!("`{close}`"))) {
                    d = d.with_help(format!("add `{close}` to close it"));
                }
            }
            d
        }
        ParseError::UnrecognizedToken { token: (l, tok, r), expected } => unexpected(text, l..r, tok, &expected),
        ParseError::ExtraToken { token: (l, tok, r) } => unexpected(text, l..r, tok, &[]),
        // The lexer is ours; lalrpop only makes this error with its built-in one.
        ParseError::InvalidToken { location } => crate::diag::internal("lalrpop reported an invalid token", text.span(location..location)),
    }
}

fn unexpected(text: &MappedText, at: Range<usize>, tok: Tok<'_>, expected: &[String]) -> Diag {
    let slice = &text.text[at.clone()];
    let what = match tok {
        Tok::Number(_) => format!("number `{slice}`"),
        Tok::Ident(_) => format!("identifier `{slice}`"),
        _ => format!("`{slice}`"),
    };
    let label = if expected.is_empty() { "expected the end of the expression".to_string() } else { expected_list(expected) };
    let d = Diag::error("mdl::syntax::unexpected_token", format!("unexpected {what}"), text.span(at), label);
    let starts_operand = matches!(
        tok,
        Tok::Number(_) | Tok::Pi | Tok::Ident(_) | Tok::PosParam(_) | Tok::NamedParam(_) | Tok::LParen | Tok::Bar
    );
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
