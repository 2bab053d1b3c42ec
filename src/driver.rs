//! The pipeline behind `mdlc check`: bytes → text → surface tree → Motion IR → checks.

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
        let declared = target::declared(file.as_ref(), &directives, &mut diags);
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
        }
        robot = Some(chosen);
    }
    Resolved { command_line: &opts.levels, file: &file_levels }.apply(&mut diags);
    diags.sort_by_key(|d| (d.span().start, std::cmp::Reverse(d.severity)));
    let robot = robot.unwrap_or_else(|| given.map_or_else(|| Cow::Owned(target::default_robot()), Cow::Borrowed));
    (Checked { src, motion, directives, diags }, robot)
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
    let declared = target::declared(file.as_ref(), &directives, &mut ignored);
    let robot = target::choose(given, declared.as_ref(), &mut ignored);
    let params = file.map(|file| lower::lower(&file, &robot, &[], &mut ignored).params);
    Preview { robot, params }
}

pub const EMPTY_FILE: &str = "mdl::syntax::empty_file";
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
        return Some(
            Diag::error(NOT_XML, "this `.xml` file does not start with an XML element", Span::new(lead, lead + len), "expected `<`")
                .with_help("a slot or Fourier file starts with `<behavior` (or `<?xml`, `<!DOCTYPE`, a comment); to read a step script, name it `.step` or give `--lang step`"),
        );
    }
    None
}
