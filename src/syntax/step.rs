//! Step script (seed Appendix C.1, semantics §6.1): logos lexer + lalrpop parser
//! (grammar/step.lalrpop, which has the grammar).
//!
//! A file is read line by line (`\n` or `\r\n`). A line whose first non-blank character is not
//! `j` or `w` is a comment. Every other line is one sequence: it is lexed, ended with an
//! end-of-line token and parsed on its own, so a line with an error is reported and skipped
//! while the other lines are still read. Blanks are spaces and tabs.
//!
//! Tokens: `j<digits>` (joint id), `p<digits>` (positional parameter), numbers with an optional
//! sign, fraction and exponent (`-60`, `+2`, `0.5`, `.5`, `1.`, `1e-3`), and the letters `w`, `g`
//! and `N`. Two numbers, parameters or joints must be separated by a blank (`1.5.5` is an error,
//! not `1.5 .5`); the letters may touch their argument (`g0.5`, `N4`, `w10`).

use super::ast::{Expr, ExprKind, Sequence, StepMove, StepScript};
use crate::diag::Diag;
use crate::span::Span;
use logos::Logos;
use std::fmt::Write;

lalrpop_util::lalrpop_mod!(
    #[allow(clippy::unwrap_used)]
    step_grammar,
    "/step.rs"
);

#[derive(Logos, Clone, Debug, PartialEq)]
#[logos(error = LexError)]
#[logos(skip r"[ \t]+")]
enum Tok {
    #[regex(r"j[0-9]*", |lex| index(lex.slice(), LexError::MissingJointId))]
    Joint(u32),
    #[regex(r"p[0-9]*", |lex| index(lex.slice(), LexError::MissingParamIndex))]
    Param(u32),
    #[regex(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?", number)]
    Number(f64),
    #[token("w")]
    Wait,
    #[token("g")]
    Gain,
    #[token("N")]
    Substeps,
    /// Never lexed: ends every sequence line.
    Eol,
}

#[derive(Clone, Debug, Default, PartialEq)]
enum LexError {
    #[default]
    UnknownChar,
    MissingJointId,
    MissingParamIndex,
    IntegerTooLarge,
    NumberOutOfRange,
}

/// The number after the letter of `j<id>` or `p<i>`.
fn index(slice: &str, missing: LexError) -> Result<u32, LexError> {
    let digits = &slice[1..];
    if digits.is_empty() {
        return Err(missing);
    }
    digits.parse().map_err(|_| LexError::IntegerTooLarge)
}

fn number(lex: &mut logos::Lexer<Tok>) -> Result<f64, LexError> {
    match lex.slice().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(LexError::NumberOutOfRange),
    }
}

/// `g <arg>` or `N <arg>` after the moves of a line.
struct StepOption {
    substeps: bool,
    value: Expr,
    span: Span,
}

impl StepOption {
    fn letter(&self) -> &'static str {
        if self.substeps {
            "N"
        } else {
            "g"
        }
    }
}

/// Builds a move from `j<id>` and its arguments, which must be 2 (hinge) or 4 (universal).
fn step_move(joint: u32, joint_span: Span, args: Vec<Expr>, span: Span) -> Result<StepMove, Diag> {
    let mut args = args.into_iter();
    match (args.next(), args.next(), args.next(), args.next(), args.len()) {
        (Some(angle), Some(tolerance), None, None, 0) => Ok(StepMove { joint, joint_span, angle, tolerance, second: None, span }),
        (Some(angle), Some(tolerance), Some(a2), Some(t2), 0) => Ok(StepMove { joint, joint_span, angle, tolerance, second: Some((a2, t2)), span }),
        (a, b, c, d, rest) => {
            let found = [a, b, c, d].iter().flatten().count() + rest;
            Err(msg::move_arguments(joint, found, span))
        }
    }
}

/// Builds a line of moves, checking that `g` and `N` are each given at most once.
fn moves_sequence(moves: Vec<StepMove>, options: Vec<StepOption>, span: Span) -> Result<Sequence, Diag> {
    let mut gain: Option<StepOption> = None;
    let mut substeps: Option<StepOption> = None;
    for o in options {
        let slot = if o.substeps { &mut substeps } else { &mut gain };
        if let Some(first) = slot {
            return Err(msg::duplicate_option(o.letter(), o.substeps, o.span, first.span));
        }
        *slot = Some(o);
    }
    Ok(Sequence::Moves { moves, gain: gain.map(|o| o.value), substeps: substeps.map(|o| o.value), span })
}

/// Parses a step script. Never fails: a line with an error is reported and left out.
pub fn parse(src: &str) -> (StepScript, Vec<Diag>) {
    let parser = step_grammar::LineParser::new();
    let mut script = StepScript::default();
    let mut diags = Vec::new();
    let mut offset = 0;
    for raw in src.split('\n') {
        let start = offset;
        offset += raw.len() + 1;
        let mut line = raw.strip_suffix('\r').unwrap_or(raw);
        let mut line_start = start;
        if start == 0 {
            if let Some(rest) = line.strip_prefix('\u{feff}') {
                line = rest;
                line_start += '\u{feff}'.len_utf8();
            }
        }
        if !matches!(line.trim_start_matches([' ', '\t']).bytes().next(), Some(b'j' | b'w')) {
            if let Some(d) = upper_case_sequence(&parser, line, line_start) {
                diags.push(d);
            }
            continue;
        }
        match parse_line(&parser, line, line_start) {
            Ok(seq) => script.sequences.push(seq),
            Err(d) => diags.push(with_comment_help(d, line)),
        }
    }
    (script, diags)
}

fn parse_line(parser: &step_grammar::LineParser, line: &str, at: usize) -> Result<Sequence, Diag> {
    let mut tokens = Vec::new();
    let mut lex = Tok::lexer(line);
    let mut prev: Option<(Tok, std::ops::Range<usize>)> = None;
    while let Some(tok) = lex.next() {
        let r = lex.span();
        let span = Span::new(at + r.start, at + r.end);
        let tok = tok.map_err(|e| lex_diag(e, lex.slice(), &line[r.start..], span))?;
        if let Some((p, pr)) = &prev {
            if pr.end == r.start && is_value(p) && is_value(&tok) {
                return Err(msg::missing_blank(&line[pr.clone()], lex.slice(), span));
            }
        }
        tokens.push(Ok((span.start, tok.clone(), span.end)));
        prev = Some((tok, r));
    }
    let end = at + line.trim_end_matches([' ', '\t']).len();
    tokens.push(Ok((end, Tok::Eol, end)));
    parser.parse(tokens).map_err(|e| parse_diag(e, line, at))
}

fn is_value(t: &Tok) -> bool {
    matches!(t, Tok::Joint(_) | Tok::Param(_) | Tok::Number(_))
}

/// `rest` is the line from the start of the bad token on (for the unknown character).
fn lex_diag(e: LexError, slice: &str, rest: &str, span: Span) -> Diag {
    match e {
        LexError::UnknownChar => {
            let c = rest.chars().next().unwrap_or(' ');
            msg::unknown_character(c, Span::new(span.start, span.start + c.len_utf8()))
        }
        LexError::MissingJointId => msg::missing_joint_id(span),
        LexError::MissingParamIndex => msg::missing_param_index(span),
        LexError::IntegerTooLarge => msg::integer_too_large(slice.starts_with('j'), &slice[1..], span),
        LexError::NumberOutOfRange => msg::number_out_of_range(slice, span),
    }
}

type ParseError = lalrpop_util::ParseError<usize, Tok, Diag>;

fn parse_diag(e: ParseError, line: &str, at: usize) -> Diag {
    use lalrpop_util::ParseError as E;
    let (l, tok, r, expected) = match e {
        E::User { error } => return error,
        E::UnrecognizedToken { token: (l, tok, r), expected } => (l, Some(tok), r, expected),
        E::ExtraToken { token: (l, tok, r) } => (l, Some(tok), r, Vec::new()),
        E::UnrecognizedEof { location, expected } => (location, None, location, expected),
        E::InvalidToken { location } => (location, None, location, Vec::new()),
    };
    let found = match tok {
        Some(Tok::Eol) | None => "end of line".to_string(),
        Some(_) => format!("`{}`", &line[l - at..r - at]),
    };
    let expected: Vec<String> = expected.iter().map(|s| s.trim_matches('"').to_string()).collect();
    msg::unexpected_token(&found, &expected, Span::new(l, r))
}

pub use msg::UPPER_CASE_SEQUENCE;

/// A comment line that was meant as a sequence: it starts with `J<digits>` or `W<digits>`, and
/// reads as a sequence once its upper-case `J<digits>` and a leading `W` are written in lower
/// case (`J8 -60 2 J9 -60 2 g4`, `W10`). Prose (`J1 is the head`, `W3C`) does not read as one.
fn upper_case_sequence(parser: &step_grammar::LineParser, line: &str, at: usize) -> Option<Diag> {
    let blank = line.len() - line.trim_start_matches([' ', '\t']).len();
    let body = &line[blank..];
    let letter = *body.as_bytes().first()?;
    if !matches!(letter, b'J' | b'W') || !body.as_bytes().get(1).is_some_and(u8::is_ascii_digit) {
        return None;
    }
    let mut lowered = line.as_bytes().to_vec();
    lowered[blank] = letter.to_ascii_lowercase();
    for i in blank + 1..lowered.len() {
        let starts_token = matches!(lowered[i - 1], b' ' | b'\t');
        if lowered[i] == b'J' && starts_token && lowered.get(i + 1).is_some_and(u8::is_ascii_digit) {
            lowered[i] = b'j';
        }
    }
    // Only ASCII letters changed, so this is still the line's UTF-8, byte for byte.
    let lowered = String::from_utf8(lowered).ok()?;
    parse_line(parser, &lowered, at).ok()?;
    let start = at + blank;
    Some(msg::upper_case_sequence(letter == b'J', Span::new(start, start + 1), lowered[blank..].trim_end()))
}

/// A line like `walk forward` starts with `w` but was meant as a comment: say how to write one
/// (instead of any other help).
fn with_comment_help(d: Diag, line: &str) -> Diag {
    let word = line.trim_start_matches([' ', '\t']).split([' ', '\t']).next().unwrap_or("");
    if word.len() >= 2 && word.bytes().all(|b| b.is_ascii_alphabetic()) {
        msg::with_comment_help(d)
    } else {
        d
    }
}

/// Prints a script in canonical form: one sequence per line, `j8 -60 2 j9 -60 2 g0.5 N4`,
/// `w10`, `j1 p0 2 g p1`. Numbers are written so that they parse back to the same `f64`. Only numbers and
/// `p<i>` can be written in a step script; any other expression (which [`parse`] never
/// produces) is written as `?`, which does not parse.
pub fn print(s: &StepScript) -> String {
    let mut out = String::new();
    for seq in &s.sequences {
        match seq {
            Sequence::Wait { cycles, .. } => option(&mut out, "w", cycles),
            Sequence::Moves { moves, gain, substeps, .. } => {
                for (i, m) in moves.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    let _ = write!(out, "j{}", m.joint);
                    let second = m.second.as_ref().map(|(a, t)| [a, t]);
                    for e in [&m.angle, &m.tolerance].into_iter().chain(second.into_iter().flatten()) {
                        out.push(' ');
                        arg(&mut out, e);
                    }
                }
                if let Some(g) = gain {
                    option(&mut out, " g", g);
                }
                if let Some(n) = substeps {
                    option(&mut out, " N", n);
                }
            }
        }
        out.push('\n');
    }
    out
}

/// `w10`, `g0.5`, but `g p1` as the BNF writes it.
fn option(out: &mut String, letter: &str, e: &Expr) {
    out.push_str(letter);
    if let ExprKind::PosParam(_) = e.kind {
        out.push(' ');
    }
    arg(out, e);
}

fn arg(out: &mut String, e: &Expr) {
    let _ = match e.kind {
        // Both forms are the shortest text that reads back as the same f64.
        ExprKind::Number(x) if x != 0.0 && !(1e-5..1e16).contains(&x.abs()) => write!(out, "{x:e}"),
        ExprKind::Number(x) => write!(out, "{x}"),
        ExprKind::PosParam(i) => write!(out, "p{i}"),
        _ => write!(out, "?"),
    };
}

mod msg {
    //! The wording of every diagnostic of the step script.
    use crate::diag::Diag;
    use crate::span::Span;

    pub const STEP_ARGUMENTS: &str = "mdl::syntax::step_arguments";
    pub const DUPLICATE_OPTION: &str = "mdl::syntax::step_duplicate_option";
    pub const MISSING_BLANK: &str = "mdl::syntax::missing_blank";
    pub const UNKNOWN_CHARACTER: &str = "mdl::syntax::unknown_character";
    pub const UNEXPECTED_TOKEN: &str = "mdl::syntax::unexpected_token";
    pub const INTEGER_OUT_OF_RANGE: &str = "mdl::syntax::integer_out_of_range";
    pub const NUMBER_OUT_OF_RANGE: &str = "mdl::syntax::number_out_of_range";
    pub const UPPER_CASE_SEQUENCE: &str = "mdl::syntax::upper_case_sequence";

    /// `j<joint>` at `span` has `found` arguments, neither 2 nor 4.
    pub fn move_arguments(joint: u32, found: usize, span: Span) -> Diag {
        let plural = if found == 1 { "" } else { "s" };
        Diag::error(
            STEP_ARGUMENTS,
            format!("a move takes 2 arguments (hinge) or 4 (universal), found {found}"),
            span,
            format!("`j{joint}` has {found} argument{plural}"),
        )
        .with_help(
            "write `j<id> <angle> <tolerance>` for a hinge joint or \
             `j<id> <angle1> <tolerance1> <angle2> <tolerance2>` for a universal joint (degrees)",
        )
    }

    /// The option `letter` (`N` when `substeps`, else `g`) at `span` a second time on its line.
    pub fn duplicate_option(letter: &str, substeps: bool, span: Span, first: Span) -> Diag {
        let what = if substeps { "sub-steps" } else { "gain" };
        Diag::error(DUPLICATE_OPTION, format!("option `{letter}` ({what}) is given twice"), span, format!("second `{letter}`"))
            .with_label(first, "first given here")
            .with_help(format!("keep one `{letter}` per line"))
    }

    /// The value `this` at `span` touches the value `before` it.
    pub fn missing_blank(before: &str, this: &str, span: Span) -> Diag {
        Diag::error(MISSING_BLANK, format!("missing blank between `{before}` and `{this}`"), span, format!("this touches the `{before}` before it"))
            .with_help("separate arguments with a blank")
    }

    pub fn unknown_character(c: char, span: Span) -> Diag {
        let d = Diag::error(UNKNOWN_CHARACTER, format!("unknown character `{}`", c.escape_debug()), span, "not part of a step script");
        crate::syntax::expr::with_lookalike(
            d,
            c,
            span,
            "a sequence line is `j<id>` moves with numbers or `p<i>` parameters, then `g<gain>` and `N<steps>`; or `w<cycles>`",
        )
    }

    pub fn missing_joint_id(span: Span) -> Diag {
        Diag::error(UNEXPECTED_TOKEN, "expected a joint id after `j`", span, "`j` without a joint id")
            .with_help("write the joint's number right after `j`, as in `j8`")
    }

    pub fn missing_param_index(span: Span) -> Diag {
        Diag::error(UNEXPECTED_TOKEN, "expected a parameter index after `p`", span, "`p` without an index")
            .with_help("write the parameter's index right after `p`, as in `p3`")
    }

    /// The digits of a joint id (`joint`) or parameter index do not fit in a `u32`.
    pub fn integer_too_large(joint: bool, digits: &str, span: Span) -> Diag {
        let what = if joint { "joint id" } else { "parameter index" };
        Diag::error(INTEGER_OUT_OF_RANGE, format!("{what} `{digits}` is too large"), span, format!("larger than {}", u32::MAX))
    }

    pub fn number_out_of_range(number: &str, span: Span) -> Diag {
        Diag::error(NUMBER_OUT_OF_RANGE, format!("number `{number}` is out of range"), span, format!("beyond the largest number, about {:e}", f64::MAX))
    }

    /// `found` (a token in backticks, or the end of the line) where one of `expected` should be.
    pub fn unexpected_token(found: &str, expected: &[String], span: Span) -> Diag {
        let message = match expected {
            [] => format!("unexpected {found}"),
            [one] => format!("expected {one}, found {found}"),
            [init @ .., last] => format!("expected one of {} or {last}, found {found}", init.join(", ")),
        };
        Diag::error(UNEXPECTED_TOKEN, message, span, format!("unexpected {found}"))
    }

    /// A comment line that reads as moves (`moves`) or waits once written `lowered`; `span` is
    /// its first letter.
    pub fn upper_case_sequence(moves: bool, span: Span, lowered: &str) -> Diag {
        let (what, lower) = if moves { ("moves", 'j') } else { ("waits", 'w') };
        Diag::warning(
            UPPER_CASE_SEQUENCE,
            format!("this line is read as a comment; {what} start with lower-case `{lower}`"),
            span,
            "upper case: the whole line is a comment",
        )
        .with_help(format!("write `{lowered}` to run it; to keep it a comment, start the line with `#`"))
    }

    /// `d`, on a line of words starting with `w` or `j`, with the help that says how to write a
    /// comment instead of its own.
    pub fn with_comment_help(d: Diag) -> Diag {
        d.with_help("a line starting with `j` or `w` is a sequence; start a comment line with `#`")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(src: &str) -> StepScript {
        let (s, d) = parse(src);
        assert!(d.is_empty(), "unexpected diagnostics for {src:?}: {d:#?}");
        s
    }

    /// The one diagnostic of `src`, which must have no sequences left.
    fn err(src: &str) -> Diag {
        let (s, mut d) = parse(src);
        assert_eq!(d.len(), 1, "expected one diagnostic for {src:?}: {d:#?}");
        assert!(s.sequences.is_empty(), "the bad line should be skipped: {s:#?}");
        d.remove(0)
    }

    fn span_text(src: &str, s: Span) -> &str {
        &src[s.range()]
    }

    /// The arguments of a sequence as text-free values, for comparing trees.
    #[derive(Debug, PartialEq)]
    enum A {
        N(f64),
        P(u32),
    }

    fn a(e: &Expr) -> A {
        match e.kind {
            ExprKind::Number(x) => A::N(x),
            ExprKind::PosParam(i) => A::P(i),
            _ => panic!("not a step argument: {e:?}"),
        }
    }

    /// A script with spans dropped: each sequence as `(joints and args, gain, substeps)` or a wait.
    #[derive(Debug, PartialEq)]
    enum S {
        W(A),
        M(Vec<(u32, Vec<A>)>, Option<A>, Option<A>),
    }

    fn shape(s: &StepScript) -> Vec<S> {
        s.sequences
            .iter()
            .map(|q| match q {
                Sequence::Wait { cycles, .. } => S::W(a(cycles)),
                Sequence::Moves { moves, gain, substeps, .. } => S::M(
                    moves
                        .iter()
                        .map(|m| {
                            let mut args = vec![a(&m.angle), a(&m.tolerance)];
                            if let Some((x, y)) = &m.second {
                                args.extend([a(x), a(y)]);
                            }
                            (m.joint, args)
                        })
                        .collect(),
                    gain.as_ref().map(a),
                    substeps.as_ref().map(a),
                ),
            })
            .collect()
    }

    use A::{N, P};

    #[test]
    fn a_hinge_move_has_angle_and_tolerance_and_spans_into_the_file() {
        let src = "j8 -60 2\n";
        let s = ok(src);
        let Sequence::Moves { moves, gain, substeps, span } = &s.sequences[0] else { panic!() };
        assert_eq!(span_text(src, *span), "j8 -60 2");
        assert_eq!((gain, substeps), (&None, &None));
        let m = &moves[0];
        assert_eq!(m.joint, 8);
        assert_eq!(span_text(src, m.joint_span), "j8");
        assert_eq!(span_text(src, m.span), "j8 -60 2");
        assert_eq!(a(&m.angle), N(-60.0));
        assert_eq!(span_text(src, m.angle.span), "-60");
        assert_eq!(a(&m.tolerance), N(2.0));
        assert_eq!(m.second, None);
    }

    #[test]
    fn several_moves_and_a_universal_move_share_one_line() {
        let src = "j8 -60 2 j1 10 1 -5 0.5 j9 p0 p1";
        assert_eq!(shape(&ok(src)), [S::M(vec![(8, vec![N(-60.0), N(2.0)]), (1, vec![N(10.0), N(1.0), N(-5.0), N(0.5)]), (9, vec![P(0), P(1)]),], None, None)]);
        let Sequence::Moves { moves, .. } = &ok(src).sequences[0] else { panic!() };
        assert_eq!(span_text(src, moves[1].span), "j1 10 1 -5 0.5");
        assert_eq!(span_text(src, moves[1].joint_span), "j1");
    }

    #[test]
    fn options_come_in_either_order_with_or_without_a_blank() {
        let both = vec![S::M(vec![(2, vec![N(1.0), N(2.0)])], Some(N(0.5)), Some(N(4.0)))];
        for src in ["j2 1 2 g0.5 N4", "j2 1 2 N4 g0.5", "j2 1 2 g 0.5 N 4", "j2 1 2 N 4 g .5", "j2 1 2g0.5N4"] {
            assert_eq!(shape(&ok(src)), both, "{src}");
        }
        assert_eq!(shape(&ok("j2 1 2 g p3")), [S::M(vec![(2, vec![N(1.0), N(2.0)])], Some(P(3)), None)]);
        assert_eq!(shape(&ok("j2 1 2 N p1")), [S::M(vec![(2, vec![N(1.0), N(2.0)])], None, Some(P(1)))]);
    }

    #[test]
    fn a_wait_takes_a_number_or_a_parameter() {
        assert_eq!(shape(&ok("w10\nw 10\n  w p2")), [S::W(N(10.0)), S::W(N(10.0)), S::W(P(2))]);
        let src = "  w 10  ";
        let Sequence::Wait { span, cycles } = &ok(src).sequences[0] else { panic!() };
        assert_eq!(span_text(src, *span), "w 10");
        assert_eq!(span_text(src, cycles.span), "10");
    }

    #[test]
    fn numbers_take_signs_fractions_and_exponents() {
        let s = ok("j1 -60 +2 0.5 .5\nj2 1e-3 1. 2E+2 -.25");
        assert_eq!(
            shape(&s),
            [S::M(vec![(1, vec![N(-60.0), N(2.0), N(0.5), N(0.5)])], None, None), S::M(vec![(2, vec![N(1e-3), N(1.0), N(200.0), N(-0.25)])], None, None),]
        );
    }

    #[test]
    fn lines_not_starting_with_j_or_w_are_comments() {
        let src = "# kick\n// by hand\n\n   \nbend the knees\nK j8 1 2\n\tj8 -60 2\nx\n;w10";
        let s = ok(src);
        assert_eq!(shape(&s), [S::M(vec![(8, vec![N(-60.0), N(2.0)])], None, None)]);
        assert_eq!(span_text(src, s.sequences[0].span()), "j8 -60 2");
        assert_eq!(ok("").sequences, []);
        assert_eq!(ok("\n\n").sequences, []);
    }

    #[test]
    fn an_upper_case_sequence_is_a_comment_with_a_warning() {
        let src = "# kick\n  J8 -60 2 J9 -60 2 g4\nW10\nj8 0 2\n";
        let (s, d) = parse(src);
        assert_eq!(shape(&s), [S::M(vec![(8, vec![N(0.0), N(2.0)])], None, None)]);
        let got: Vec<_> = d.iter().map(|d| (d.code, d.is_error(), span_text(src, d.span()), d.message.as_str(), d.help.as_deref().unwrap())).collect();
        assert_eq!(
            got,
            [
                (
                    UPPER_CASE_SEQUENCE,
                    false,
                    "J",
                    "this line is read as a comment; moves start with lower-case `j`",
                    "write `j8 -60 2 j9 -60 2 g4` to run it; to keep it a comment, start the line with `#`"
                ),
                (
                    UPPER_CASE_SEQUENCE,
                    false,
                    "W",
                    "this line is read as a comment; waits start with lower-case `w`",
                    "write `w10` to run it; to keep it a comment, start the line with `#`"
                ),
            ]
        );
    }

    #[test]
    fn prose_starting_with_an_upper_case_j_or_w_is_just_a_comment() {
        for src in ["J1 is the head\n", "W3C XML\n", "Joints 8 and 9 bend\n", "J8 -60\n", "Wait 10\n", "J\n", "# J8 -60 2\n", "W10 cycles\n", "J8 -60 2 Jx\n"] {
            assert_eq!(ok(src).sequences, [], "{src}");
        }
    }

    #[test]
    fn crlf_line_endings_are_accepted_and_spans_stay_in_the_file() {
        let src = "# c\r\nj8 -60 2\r\nw10\r\n";
        let s = ok(src);
        assert_eq!(shape(&s), [S::M(vec![(8, vec![N(-60.0), N(2.0)])], None, None), S::W(N(10.0))]);
        assert_eq!(span_text(src, s.sequences[0].span()), "j8 -60 2");
        assert_eq!(span_text(src, s.sequences[1].span()), "w10");
    }

    #[test]
    fn a_byte_order_mark_before_the_first_line_is_ignored() {
        let src = "\u{feff}w5";
        let s = ok(src);
        assert_eq!(span_text(src, s.sequences[0].span()), "w5");
    }

    #[test]
    fn a_line_with_an_error_is_skipped_and_the_others_are_read() {
        let src = "j8 -60 2\nj9 1 2 3\nw10\nw\n";
        let (s, d) = parse(src);
        assert_eq!(shape(&s), [S::M(vec![(8, vec![N(-60.0), N(2.0)])], None, None), S::W(N(10.0))]);
        let codes: Vec<_> = d.iter().map(|d| d.code).collect();
        assert_eq!(codes, ["mdl::syntax::step_arguments", "mdl::syntax::unexpected_token"]);
    }

    #[test]
    fn an_unexpected_token_lists_what_was_expected() {
        let src = "j8 1 2 g";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::unexpected_token");
        assert_eq!(d.message, "expected one of parameter `p<i>` or number, found end of line");
        assert_eq!(d.span(), Span::point(8));

        let src = "j8 1 2 g1 j9 1 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::unexpected_token");
        assert!(d.message.starts_with("expected one of "), "{}", d.message);
        assert!(d.message.contains("end of line"), "{}", d.message);
        assert!(d.message.ends_with("found `j9`"), "{}", d.message);
        assert_eq!(span_text(src, d.span()), "j9");

        let src = "w 1 2";
        let d = err(src);
        assert_eq!(d.message, "expected end of line, found `2`");
        assert_eq!(span_text(src, d.span()), "2");

        let src = "j8 1 2 w3";
        assert_eq!(span_text(src, err(src).span()), "w");
    }

    #[test]
    fn a_j_or_p_without_digits_is_reported() {
        let src = "j 1 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::unexpected_token");
        assert_eq!(d.message, "expected a joint id after `j`");
        assert_eq!(span_text(src, d.span()), "j");
        let src = "j1 p 2";
        let d = err(src);
        assert_eq!(d.message, "expected a parameter index after `p`");
        assert_eq!(span_text(src, d.span()), "p");
    }

    #[test]
    fn a_move_with_three_arguments_is_reported_on_the_move() {
        let src = "j8 -60 2 j9 1 2 3 g1";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::step_arguments");
        assert_eq!(d.message, "a move takes 2 arguments (hinge) or 4 (universal), found 3");
        assert_eq!(span_text(src, d.span()), "j9 1 2 3");
        let d = err("j9 1");
        assert_eq!(d.message, "a move takes 2 arguments (hinge) or 4 (universal), found 1");
        assert_eq!(d.labels[0].message, "`j9` has 1 argument");
        let d = err("j9 1 2 3 4 5");
        assert_eq!(d.message, "a move takes 2 arguments (hinge) or 4 (universal), found 5");
        let src = "j9 g1";
        let d = err(src);
        assert_eq!(d.message, "a move takes 2 arguments (hinge) or 4 (universal), found 0");
        assert_eq!(span_text(src, d.span()), "j9");
    }

    #[test]
    fn an_option_given_twice_is_reported_on_the_second() {
        let src = "j8 1 2 g1 N4 g 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::step_duplicate_option");
        assert_eq!(d.message, "option `g` (gain) is given twice");
        assert_eq!(span_text(src, d.span()), "g 2");
        assert_eq!(span_text(src, d.labels[1].span), "g1");
        let src = "j8 1 2 N4 N5";
        let d = err(src);
        assert_eq!(d.message, "option `N` (sub-steps) is given twice");
        assert_eq!(span_text(src, d.span()), "N5");
    }

    #[test]
    fn a_joint_id_or_parameter_index_beyond_u32_is_reported() {
        let src = "j4294967296 1 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::integer_out_of_range");
        assert_eq!(d.message, "joint id `4294967296` is too large");
        assert_eq!(span_text(src, d.span()), "j4294967296");
        let src = "j1 p99999999999999999999 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::integer_out_of_range");
        assert_eq!(d.message, "parameter index `99999999999999999999` is too large");
        assert_eq!(span_text(src, d.span()), "p99999999999999999999");
        assert_eq!(shape(&ok("j4294967295 p4294967295 1")), [S::M(vec![(u32::MAX, vec![P(u32::MAX), N(1.0)])], None, None)]);
    }

    #[test]
    fn a_number_beyond_f64_is_reported() {
        let src = "j1 1e400 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::number_out_of_range");
        assert_eq!(d.message, "number `1e400` is out of range");
        assert_eq!(span_text(src, d.span()), "1e400");
        let src = "w -1e309";
        assert_eq!(span_text(src, err(src).span()), "-1e309");
        // Too small to represent is not an error: it reads as zero.
        assert_eq!(shape(&ok("w 1e-400")), [S::W(N(0.0))]);
    }

    #[test]
    fn an_unknown_character_is_reported_with_its_span() {
        let src = "j1 10 2 # knee";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::unknown_character");
        assert_eq!(d.message, "unknown character `#`");
        assert_eq!(span_text(src, d.span()), "#");
        let src = "w 1°";
        let d = err(src);
        assert_eq!(d.message, "unknown character `°`");
        assert_eq!(span_text(src, d.span()), "°");
        let src = "j1 1e 2";
        assert_eq!(span_text(src, err(src).span()), "e");
        let src = "w1\r2";
        assert_eq!(err(src).message, "unknown character `\\r`");
    }

    #[test]
    fn a_line_meant_as_a_comment_gets_help_on_writing_one() {
        let d = err("walk forward");
        assert_eq!(d.help.as_deref(), Some("a line starting with `j` or `w` is a sequence; start a comment line with `#`"));
        assert_eq!(err("w 1 2").help, None);
    }

    #[test]
    fn touching_arguments_need_a_blank() {
        let src = "j1 1.5.5 2";
        let d = err(src);
        assert_eq!(d.code, "mdl::syntax::missing_blank");
        assert_eq!(d.message, "missing blank between `1.5` and `.5`");
        assert_eq!(span_text(src, d.span()), ".5");
        let src = "j8-60 2";
        assert_eq!(span_text(src, err(src).span()), "-60");
        assert_eq!(err("j1 1 2j2 1 2").code, "mdl::syntax::missing_blank");
    }

    #[test]
    fn a_file_of_a_hundred_thousand_lines_parses() {
        let mut src = String::new();
        for i in 0..100_000 {
            match i % 4 {
                0 => src.push_str("# comment\n"),
                1 => src.push_str("j8 -60 2 j9 -60 2 g0.5 N4\n"),
                2 => src.push_str("j1 10 1 -5 0.5\r\n"),
                _ => src.push_str("w10\n"),
            }
        }
        let s = ok(&src);
        assert_eq!(s.sequences.len(), 75_000);
        let last = s.sequences.last().map(|q| span_text(&src, q.span()));
        assert_eq!(last, Some("w10"));
    }

    #[test]
    fn one_very_long_line_parses() {
        let src = "j1 1 2 ".repeat(200_000);
        let Sequence::Moves { moves, .. } = &ok(&src).sequences[0] else { panic!() };
        assert_eq!(moves.len(), 200_000);
    }

    #[test]
    fn print_writes_canonical_text() {
        let s = ok("j8   -60 2.0 j9 -60 +2 N 4 g .5\n# x\n w 10\nj1 1 2 3 4 g p1\nwp2");
        assert_eq!(print(&s), "j8 -60 2 j9 -60 2 g0.5 N4\nw10\nj1 1 2 3 4 g p1\nw p2\n");
    }

    #[test]
    fn print_uses_exponents_only_for_huge_and_tiny_numbers() {
        let s = ok("w 1e300\nw -1.5e-7\nw 123456.75\nw 0");
        assert_eq!(print(&s), "w1e300\nw-1.5e-7\nw123456.75\nw0\n");
    }

    struct XorShift(u64);

    impl XorShift {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }

        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }

        fn arg(&mut self) -> Expr {
            let kind = match self.below(5) {
                0 => ExprKind::PosParam(self.next() as u32),
                1 => ExprKind::Number(self.below(200) as f64 - 100.0),
                2 => ExprKind::Number((self.below(20_001) as f64 - 10_000.0) / 16.0),
                _ => loop {
                    let x = f64::from_bits(self.next());
                    if x.is_finite() {
                        break ExprKind::Number(x);
                    }
                },
            };
            Expr { kind, span: Span::default() }
        }
    }

    fn random_script(r: &mut XorShift) -> StepScript {
        let sp = Span::default();
        let sequences = (0..r.below(8))
            .map(|_| {
                if r.below(4) == 0 {
                    return Sequence::Wait { cycles: r.arg(), span: sp };
                }
                let moves = (0..1 + r.below(4))
                    .map(|_| StepMove {
                        joint: r.next() as u32 >> r.below(32),
                        joint_span: sp,
                        angle: r.arg(),
                        tolerance: r.arg(),
                        second: (r.below(3) == 0).then(|| (r.arg(), r.arg())),
                        span: sp,
                    })
                    .collect();
                let gain = (r.below(2) == 0).then(|| r.arg());
                let substeps = (r.below(2) == 0).then(|| r.arg());
                Sequence::Moves { moves, gain, substeps, span: sp }
            })
            .collect();
        StepScript { sequences }
    }

    #[test]
    fn printed_scripts_parse_back_to_the_same_tree() {
        let mut r = XorShift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..2000 {
            let s = random_script(&mut r);
            let text = print(&s);
            let back = ok(&text);
            assert_eq!(shape(&back), shape(&s), "{text}");
            // Bit-identical numbers, not only equal ones (`-0` stays `-0`).
            let bits = |s: &StepScript| format!("{:?}", shape(s));
            assert_eq!(bits(&back), bits(&s), "{text}");
        }
    }

    #[test]
    fn random_text_gives_diagnostics_with_spans_inside_the_file() {
        let alphabet: Vec<char> = "jwgNp0123456789.+-eE \t\r\n#x°".chars().collect();
        let mut r = XorShift(0x2545_f491_4f6c_dd1d);
        for _ in 0..3000 {
            let src: String = (0..r.below(60)).map(|_| alphabet[r.below(alphabet.len() as u64) as usize]).collect();
            let (s, diags) = parse(&src);
            let spans = diags.iter().flat_map(|d| d.labels.iter().map(|l| l.span));
            let spans = spans.chain(s.sequences.iter().map(|q| q.span()));
            for sp in spans {
                assert!(sp.end <= src.len() && src.is_char_boundary(sp.start) && src.is_char_boundary(sp.end));
                assert!(!src[sp.range()].contains('\n'), "{src:?} {sp:?}");
            }
        }
    }
}
