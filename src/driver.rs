//! The pipeline behind `mdlc check`: bytes → text → surface tree → Motion IR → checks; and the
//! same front end for one expression on its own ([`expression`]).

use crate::diag::Diag;
use crate::ir::{self, Motion};
use crate::lint::{Levels, Resolved};
use crate::lower::{self, Given};
use crate::robot::Robot;
use crate::span::Span;
use crate::syntax::{self, ast::Dialect, directive::Directive, Lang};
use crate::target;
use std::borrow::Cow;

/// What the user chose on the command line.
#[derive(Clone, Debug, Default)]
pub struct Options {
    pub lang: Option<Lang>,
    pub dialect: Option<Dialect>,
    pub params: Vec<Given>,
    /// Lint levels from the command line (`--allow`, `--warn`, `--deny`); a file's directives
    /// override them (`lint`).
    pub levels: Levels,
    /// Every instance of a warning that is summarised by default (`--verbose`).
    pub verbose: bool,
    /// The file's name as the user gave it (`None` for standard input). A name ending in `.xml`
    /// is always read as XML, never as a step script, whatever the file starts with.
    pub file_name: Option<String>,
}

impl Options {
    /// These options for the file `name` (`-`: standard input, which has no name).
    pub fn for_file(&self, name: &str) -> Options {
        Options { file_name: (name != "-").then(|| name.to_string()), ..self.clone() }
    }

    /// Whether the file's name says it is XML (`.xml`, any case).
    fn named_xml(&self) -> bool {
        self.file_name.as_deref().and_then(|n| std::path::Path::new(n).extension()).is_some_and(|e| e.eq_ignore_ascii_case("xml"))
    }
}

/// The result of checking one file.
#[derive(Debug)]
pub struct Checked {
    /// The text the diagnostics point into (invalid UTF-8 replaced, so it can be shown).
    pub src: String,
    pub motion: Option<Motion>,
    /// The syntax tree the motion was lowered from (where the file parsed), with the spans an
    /// editor needs (the language server's hover, completion and outline).
    pub file: Option<syntax::ast::File>,
    /// The file's `mdlc:` comments (syntax::directive), well-formed ones only.
    pub directives: Vec<Directive>,
    /// In source order, errors before warnings at the same place.
    pub diags: Vec<Diag>,
}

/// Checks a file's bytes against a robot (as `--robot` does: a file naming another robot gets a
/// warning).
pub fn check(bytes: &[u8], robot: &Robot, opts: &Options) -> Checked {
    check_for(bytes, Some(robot), opts).0
}

/// Checks a file's bytes against `given`, else the robot the file names, else the default
/// ([`target`]), and returns that robot too.
pub fn check_for<'r>(bytes: &[u8], given: Option<&'r Robot>, opts: &Options) -> (Checked, Cow<'r, Robot>) {
    if let Some(d) = refuse_binary(bytes) {
        // Nothing of a binary file is shown: its bytes would fill the terminal.
        let robot = given.map_or_else(|| Cow::Owned(target::default_robot()), Cow::Borrowed);
        return (Checked { src: String::new(), motion: None, file: None, directives: Vec::new(), diags: vec![d] }, robot);
    }
    let (src, mut diags) = match std::str::from_utf8(bytes) {
        Ok(s) => (s.to_string(), Vec::new()),
        Err(e) => {
            let at = e.valid_up_to();
            // Shown in the repaired text, where the bad byte became U+FFFD (3 bytes).
            let d = Diag::error("mdl::syntax::invalid_utf8", "the file is not valid UTF-8", Span::new(at, at + '\u{fffd}'.len_utf8()), "invalid byte")
                .with_help(format!("behavior files are UTF-8 text; the first invalid byte is at offset {at}"));
            (String::from_utf8_lossy(bytes).into_owned(), vec![d])
        }
    };
    let mut motion = None;
    let mut parsed = None;
    let mut directives = Vec::new();
    let mut robot = None;
    let mut file_levels = Levels::default();
    if diags.is_empty() {
        diags.extend(refuse_unreadable(&src, opts));
    }
    if diags.is_empty() {
        let xml = syntax::is_xml(&src, opts.lang);
        let (found, directive_diags) = syntax::directive::scan(&src, xml);
        directives = found;
        diags.extend(directive_diags);
        file_levels = Levels::from_directives(&directives, &mut diags);
        let (file, syntax_diags) = syntax::parse_file(&src, opts.lang, opts.dialect);
        diags.extend(syntax_diags);
        if let Some(syntax::ast::File::Step(script)) = &file {
            diags.extend(not_a_step_script(&src, script));
        }
        let declared = target::declared(file.as_ref(), &directives, given, &mut diags);
        let chosen = target::choose(given, declared.as_ref(), &mut diags);
        if let Some(file) = file {
            let mut m = lower::lower(&file, &chosen, &opts.params, &mut diags);
            m.step_timeout = lower::settings::step_timeout(&directives, matches!(file, syntax::ast::File::Step(_)), &mut diags);
            m.repeat = lower::settings::repeat(&directives, &mut diags);
            let levels = Resolved { command_line: &opts.levels, file: &file_levels };
            let each_clamp = opts.verbose || levels.asked_for(ir::check::CLAMPED);
            ir::check::check(&m, &chosen, &src, each_clamp, &mut diags);
            target::hint_other_robot(&file, &chosen, &opts.params, declared.as_ref(), xml, &mut diags);
            motion = Some(m);
            parsed = Some(file);
        }
        robot = Some(chosen);
    }
    Resolved { command_line: &opts.levels, file: &file_levels }.apply(&mut diags);
    diags.sort_by_key(|d| (d.span().start, std::cmp::Reverse(d.severity)));
    let robot = robot.unwrap_or_else(|| given.map_or_else(|| Cow::Owned(target::default_robot()), Cow::Borrowed));
    (Checked { src, motion, file: parsed, directives, diags }, robot)
}

/// Why [`build`] made no program.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The file has errors: every diagnostic, warnings too (the first error says what).
    #[error("{}", .0.iter().find(|d| d.is_error()).map_or("the file has errors", |d| d.message.as_str()))]
    Diagnostics(Vec<Diag>),
    /// The compiler refused the checked motion.
    #[error("cannot compile it: {0}")]
    Compile(#[from] crate::bc::compile::CompileError),
    /// The compiled program did not verify: a bug in the compiler.
    #[error("the compiled program does not verify: {0} (this is a bug in mdlc; please report it)")]
    Verify(String),
}

/// Checks `bytes` for `robot` with `opts` (its parameters given) and compiles and verifies the
/// program the engine runs: what an in-process evaluation runs for each candidate.
pub fn build(bytes: &[u8], robot: &Robot, opts: &Options) -> Result<crate::bc::Verified, BuildError> {
    let (checked, _) = check_for(bytes, Some(robot), opts);
    let motion = match checked.motion {
        Some(m) if !checked.diags.iter().any(Diag::is_error) => m,
        _ => return Err(BuildError::Diagnostics(checked.diags)),
    };
    let program = crate::bc::compile::compile(&motion, robot)?;
    crate::bc::load::verify(program).map_err(|e| BuildError::Verify(e.to_string()))
}

/// What a file says before any analysis: the robot it is for and its parameters.
pub struct Preview<'r> {
    /// `given`, else the robot the file names, else the default (as [`check_for`] chooses).
    pub robot: Cow<'r, Robot>,
    /// The parameters it declares or uses (`$depth`, `p3`), with their declared ranges and
    /// without the `--param` values: what a `--param` is checked against before any analysis
    /// runs with it. `None` if the file does not read.
    pub params: Option<Vec<ir::Param>>,
}

/// Reads a file as far as its robot and parameters, without analysing it; its diagnostics are
/// left to [`check_for`].
pub fn preview<'r>(bytes: &[u8], given: Option<&'r Robot>, opts: &Options) -> Preview<'r> {
    let fallback = || given.map_or_else(|| Cow::Owned(target::default_robot()), Cow::Borrowed);
    let Some(src) = std::str::from_utf8(bytes).ok().filter(|src| refuse_unreadable(src, opts).is_none()) else {
        return Preview { robot: fallback(), params: None };
    };
    let mut ignored = Vec::new();
    let (directives, _) = syntax::directive::scan(src, syntax::is_xml(src, opts.lang));
    let (file, _) = syntax::parse_file(src, opts.lang, opts.dialect);
    let declared = target::declared(file.as_ref(), &directives, given, &mut ignored);
    let robot = target::choose(given, declared.as_ref(), &mut ignored);
    let params = file.map(|file| lower::lower(&file, &robot, &[], &mut ignored).params);
    Preview { robot, params }
}

pub const EMPTY_FILE: &str = "mdl::syntax::empty_file";
pub const BINARY_FILE: &str = "mdl::syntax::binary_file";
pub const NOT_A_BEHAVIOR: &str = "mdl::syntax::not_a_behavior";

/// A step script without a single sequence whose lines read as another format: XML (`--lang
/// step` on a slot file), or TOML and INI (`[section]`, `key = value`: a space or robot file).
/// Its lines would all be comments, and the file would pass as a behavior that does nothing.
fn not_a_step_script(src: &str, script: &crate::syntax::ast::StepScript) -> Option<Diag> {
    if !script.sequences.is_empty() {
        return None;
    }
    let mut at = 0;
    for line in src.split_inclusive('\n') {
        let t = line.trim();
        let lead = at + (line.len() - line.trim_start().len());
        at += line.len();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let (kind, help) = if t.starts_with('<') {
            ("XML", "read as a step script (`--lang step`) every line is a comment; leave out --lang to read it as XML")
        } else if (t.starts_with('[') && t.ends_with(']')) || t.split_once('=').is_some_and(|(k, _)| !k.trim().is_empty() && !k.trim().contains(' ')) {
            ("TOML", "a step script holds sequence lines like `j8 -60 2 g4`; a search space (`--space`) or a robot file (`--robot`) is given to the option that reads it")
        } else {
            continue;
        };
        let span = Span::new(lead, lead + t.len());
        return Some(
            Diag::error(NOT_A_BEHAVIOR, format!("this is {kind}, not a step script: it has no sequence"), span, format!("{kind}, not a sequence"))
                .with_help(help),
        );
    }
    None
}

/// A compiled behavior (`.mdlb`, by its magic bytes) or another binary file (a NUL byte in its
/// first 8 KiB, which no text has) is not read as a source.
fn refuse_binary(bytes: &[u8]) -> Option<Diag> {
    if bytes.starts_with(b"MDLB") {
        return Some(
            Diag::error(BINARY_FILE, "this is a compiled behavior (`.mdlb`), not a source", Span::point(0), "")
                .with_help("`mdlc disasm FILE` shows its code; `mdlc run` and `mdlc trace` run it as it is"),
        );
    }
    let head = &bytes[..bytes.len().min(8192)];
    head.contains(&0).then(|| {
        Diag::error(BINARY_FILE, "this is a binary file, not a behavior", Span::point(0), "")
            .with_help("behavior files are text: a step script, or a slot, Fourier or ODW `<behavior>` in XML")
    })
}
pub const NOT_XML: &str = "mdl::syntax::not_xml";

/// A file with nothing to read, or a `.xml` file that is not XML (read as a step script, it would
/// be a behavior of comments that moves nothing): the one error about it, else nothing.
fn refuse_unreadable(src: &str, opts: &Options) -> Option<Diag> {
    let body = src.strip_prefix('\u{feff}').unwrap_or(src);
    let lead = src.len() - body.len() + (body.len() - body.trim_start().len());
    if body.trim().is_empty() {
        let what = if src.is_empty() { "the file is empty" } else { "the file is empty: it holds only blanks" };
        return Some(
            Diag::error(EMPTY_FILE, what, Span::point(0), "nothing here")
                .with_help("a step script holds sequence lines like `j8 -60 2 g4`; a slot or Fourier file one `<behavior>` element"),
        );
    }
    if opts.lang.is_none() && opts.named_xml() && !syntax::is_xml(src, None) {
        let first = body.trim_start();
        // The first word (`first` is not empty, and does not start with a blank).
        let len = first.find(char::is_whitespace).unwrap_or(first.len());
        return Some(Diag::error(NOT_XML, "this `.xml` file does not start with an XML element", Span::new(lead, lead + len), "expected `<`").with_help(
            "a slot or Fourier file starts with `<behavior` (or `<?xml`, `<!DOCTYPE`, a comment); to read a step script, name it `.step` or give `--lang step`",
        ));
    }
    None
}

/// Why a text is not an expression the engine can run on its own.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExpressionError {
    /// It does not parse or lower (the first error's message).
    #[error("`{text}` is not an expression mdlc can compile: {why}")]
    NotAnExpression { text: String, why: String },
    /// The compiler refused it (too many registers or constants).
    #[error(transparent)]
    Compile(crate::bc::compile::CompileError),
    /// The compiled program did not verify: a bug in the compiler.
    #[error("the compiled expression does not verify: {0}")]
    Verify(String),
}

/// Parses, lowers, compiles and verifies `text` against `robot`'s sensors, for the engine's
/// interpreter to evaluate on its own (`vm::Expression`). Positional and named parameters are
/// numbered in order of first use and take their values at each `eval`.
pub fn expression(text: &str, robot: &Robot) -> Result<crate::vm::Expression, ExpressionError> {
    let (ast, mut diags) = syntax::expr::parse_str(text);
    let lowered = ast.and_then(|e| {
        let (e, params) = lower::expression(&e, robot, &[], &mut Vec::new());
        e.map(|e| (e, params))
    });
    let Some((e, mut params)) = lowered else {
        diags.retain(Diag::is_error);
        let why = diags.first().map_or_else(|| "it does not lower".to_string(), |d| d.message.clone());
        return Err(ExpressionError::NotAnExpression { text: text.to_string(), why });
    };
    // Any finite value satisfies the compiler; `eval` supplies the real ones.
    for p in &mut params {
        p.value = Some(0.0);
    }
    let (program, result) = crate::bc::compile::compile_expression(&e, &params, robot).map_err(ExpressionError::Compile)?;
    let verified = crate::bc::load::verify(program).map_err(|e| ExpressionError::Verify(e.to_string()))?;
    crate::vm::Expression::from_verified(verified, result).ok_or_else(|| ExpressionError::Verify("the result is not a register".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::eval;

    #[test]
    fn the_issue_expressions_evaluate_as_written() {
        let robot = Robot::builtin("nao").unwrap();
        let gyro = robot.sensors.iter().position(|s| s.name == "gyro.x").unwrap();
        let mut sensors = vec![0.0; robot.sensors.len()];
        sensors[gyro] = -12.5;
        let mut e1 = expression("30 + |gyro.x|", &robot).unwrap();
        assert_eq!(e1.eval(0.0, &sensors, &[]), 42.5);
        let mut e2 = expression("-9.6*sin(2*pi/0.4*t) - 50 - sin(4*pi/0.4*t)", &robot).unwrap();
        let t = 0.07;
        let want = -9.6 * (2.0 * std::f64::consts::PI / 0.4 * t).sin() - 50.0 - (4.0 * std::f64::consts::PI / 0.4 * t).sin();
        assert!((e2.eval(t, &sensors, &[]) - want).abs() < 1e-12);
        let mut e3 = expression("(1 - 2^4)*5", &robot).unwrap();
        assert_eq!(e3.eval(3.0, &sensors, &[]), -75.0);
        // Parameters in order of first use, one folded into the init block.
        let mut p = expression("$b*t + p1^2", &robot).unwrap();
        assert_eq!(p.eval(2.0, &sensors, &[3.0, 4.0]), 22.0);
        assert_eq!(p.eval(1.0, &sensors, &[1.0, -1.0]), 2.0);
    }

    #[test]
    fn it_agrees_with_the_reference_evaluator() {
        let robot = Robot::builtin("nao").unwrap();
        let text = "atan2(gyro.y, 1 + |gyro.x|) * clamp(t, -1, 1) - min(gyro.z, max(2, t)) / sqrt(4 + t*t) + exp(-t) * ln(2 + |t|)";
        let mut vm = expression(text, &robot).unwrap();
        let (ast, _) = crate::syntax::expr::parse_str(text);
        let (ir, _) = crate::lower::expression(&ast.unwrap(), &robot, &[], &mut Vec::new());
        let ir = ir.unwrap();
        let mut sensors = vec![0.0; robot.sensors.len()];
        for k in 0..200 {
            let t = k as f64 * 0.037 - 3.0;
            for (i, s) in sensors.iter_mut().enumerate() {
                *s = ((k * 7 + i * 13) % 41) as f64 - 20.0;
            }
            let want = eval::eval(&ir, &eval::Env { time: t, sensors: &sensors, joints: &[], params: &[] });
            let got = vm.eval(t, &sensors, &[]);
            assert!(got == want || (got - want).abs() <= 1e-12 * want.abs().max(1.0), "t = {t}: {got} vs {want}");
        }
    }

    #[test]
    fn what_does_not_compile_is_an_error() {
        let robot = Robot::builtin("nao").unwrap();
        for bad in ["30 + |gyro.q|", "1 +", "foo(1)", "1/0"] {
            let e = expression(bad, &robot).err().unwrap();
            assert!(matches!(e, ExpressionError::NotAnExpression { .. }), "{e:?}");
            assert!(e.to_string().starts_with(&format!("`{bad}` is not an expression")), "{e}");
        }
    }
}
