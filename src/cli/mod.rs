//! The subcommands of `mdlc`, one file each. `main.rs` only parses arguments.

pub mod args;
pub mod build;
pub mod check;
pub mod compare;
pub mod disasm;
pub mod eval;
pub mod explain;
pub mod lsp;
pub mod mirror;
pub mod optimize;
pub mod progress;
pub mod robot;
pub mod run;
pub mod timeouts;
pub mod trace;
pub mod view;
pub mod watch;

use mdlc::robot::{Protocol, Robot};
use std::io::Write;
use std::path::Path;

/// Exit codes shared by every subcommand (0: every file clean, the runs made): 3 (the server
/// could not be started or reached, died, or stopped answering) and 130 (Ctrl-C) are the
/// library's, which reads them back from a cluster's `mdlc eval`.
pub mod exit {
    pub use mdlc::optimize::cluster::exit::{INTERRUPTED, SERVER};
    /// A file has errors (or warnings made errors by `--deny`).
    pub const ERRORS: i32 = 1;
    /// Bad command line, unreadable file, unknown robot (or one the server does not run).
    pub const USAGE: i32 = 2;
}

/// Why a subcommand failed. Each variant is one exit status of [`exit`], and `main` is the one
/// place that prints it (`error: MESSAGE` on standard error) and exits with its code, so a
/// subcommand returns its error where it finds it instead of printing it there.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad command line, a file that cannot be read or written, an unknown robot (or one the
    /// server does not run): [`exit::USAGE`].
    #[error("{0}")]
    Usage(String),
    /// The behavior has errors: [`exit::ERRORS`]. Its diagnostics were shown, so nothing more
    /// is said.
    #[error("the behavior has errors (its diagnostics are above)")]
    Errors,
    /// The behavior cannot be used though no diagnostic says why (a damaged `.mdlb`, or a
    /// program mdlc itself got wrong): [`exit::ERRORS`], with the reason.
    #[error("{0}")]
    Invalid(String),
    /// A server could not be started or reached, died or stopped answering: [`exit::SERVER`].
    #[error("{0}")]
    Server(String),
    /// Stopped by Ctrl-C: [`exit::INTERRUPTED`].
    #[error("interrupted")]
    Interrupted,
    /// An error that stopped a command after it printed or kept part of its work: `error`'s exit
    /// status, and its message followed by `kept`, which says what there is (` (3 runs measured,
    /// above)`).
    #[error("{error}{kept}")]
    Kept { error: Box<Error>, kept: String },
    /// Usage errors that did not stop the command, each said as it came (files that could not
    /// be read or written, a search space shown as a diagnostic), or that cannot be said (a
    /// closed standard output): [`exit::USAGE`], and nothing more is said.
    #[error("usage errors (said above)")]
    UsageSaid,
    /// Stopped by Ctrl-C after the command printed what it did, which says so:
    /// [`exit::INTERRUPTED`], and nothing more is said.
    #[error("interrupted (said above)")]
    InterruptedSaid,
}

impl Error {
    /// The exit status.
    pub fn code(&self) -> i32 {
        match self {
            Error::Usage(_) | Error::UsageSaid => exit::USAGE,
            Error::Errors | Error::Invalid(_) => exit::ERRORS,
            Error::Server(_) => exit::SERVER,
            Error::Interrupted | Error::InterruptedSaid => exit::INTERRUPTED,
            Error::Kept { error, .. } => error.code(),
        }
    }

    /// Whether what it has to say was printed before it (diagnostics, messages as they came, the
    /// command's result): then `main` prints nothing more.
    pub fn already_said(&self) -> bool {
        matches!(self, Error::Errors | Error::UsageSaid | Error::InterruptedSaid)
    }

    /// This error, said with what the command kept of its work.
    pub fn kept(self, kept: String) -> Error {
        Error::Kept { error: Box::new(self), kept }
    }
}

/// An evaluation's error, by what stopped it: its set-up is the command line's fault.
impl From<mdlc::eval::Error> for Error {
    fn from(e: mdlc::eval::Error) -> Error {
        match e {
            mdlc::eval::Error::Setup(m) => Error::Usage(m),
            mdlc::eval::Error::Server(m) | mdlc::eval::Error::Placement(m) => Error::Server(m),
            mdlc::eval::Error::Interrupted => Error::Interrupted,
        }
    }
}

/// A run's error: a robot the server does not run, or one that cannot be driven as asked, is the
/// command line's fault.
impl From<mdlc::agent::RunError> for Error {
    fn from(e: mdlc::agent::RunError) -> Error {
        match e {
            mdlc::agent::RunError::ServerGone(m) => Error::Server(m),
            mdlc::agent::RunError::RobotMismatch(m) | mdlc::agent::RunError::Setup(m) => Error::Usage(m),
        }
    }
}

/// A managed server that cannot be found, started or stopped, or that died.
impl From<mdlc::server::ServerError> for Error {
    fn from(e: mdlc::server::ServerError) -> Error {
        Error::Server(e.to_string())
    }
}

/// The robot file inside a custom rcssservermj model directory (beside its `robot.xml`).
pub const MODEL_DIR_ROBOT: &str = "robot.toml";

/// `--robot nao|t1|k1|<file>|<dir>`: a built-in name, a robot TOML file, or a custom
/// rcssservermj model directory (its `robot.xml` for the server, its `robot.toml` for mdlc; the
/// server is told the directory's absolute path, rcssservermj.md §13).
pub fn load_robot(spec: &str) -> Result<Robot, Error> {
    if let Some(r) = Robot::builtin(spec) {
        return Ok(r);
    }
    let path = Path::new(spec);
    if path.is_dir() {
        let file = path.join(MODEL_DIR_ROBOT);
        let mut robot = Robot::load(&file).map_err(|e| Error::Usage(format!("cannot load robot `{}`: {e}", file.display())))?;
        let dir = path.canonicalize().map_err(|e| Error::Usage(format!("cannot resolve `{spec}`: {e}")))?;
        // The directory is the rcssservermj model, whatever the robot file (or its base) says.
        let dir = dir.to_string_lossy().into_owned();
        let Some(server) = robot.servers.iter_mut().find(|s| s.protocol == Protocol::Rcssmj) else {
            return Err(Error::Usage(format!("robot `{}` of `{}` names no rcssmj server, which a model directory is for", robot.name, file.display())));
        };
        server.model = dir;
        server.mjcf = None;
        robot.server = server.clone();
        return Ok(robot);
    }
    if path.exists() {
        return Robot::load(path).map_err(|e| Error::Usage(format!("cannot load robot `{spec}`: {e}")));
    }
    // A path, not a name: say that the file is missing.
    if spec.contains(std::path::MAIN_SEPARATOR) || spec.ends_with(".toml") {
        return Err(Error::Usage(format!("cannot load robot `{spec}`: there is no such file or directory")));
    }
    Err(Error::Usage(format!(
        "unknown robot `{spec}`: the built-in robots are {}, or give the path of a robot TOML file or of a model directory holding robot.xml and {MODEL_DIR_ROBOT}",
        Robot::builtin_names().join(", ")
    )))
}

/// The behaviors of a run: the main one, the one run before it (`--prep`), those after it
/// (`mdlc run A B C`: B and C) and the one that takes over when they end (`--then`).
pub struct Behaviors {
    pub main: Source,
    pub prep: Option<Source>,
    pub next: Vec<Source>,
    pub then: Option<Source>,
}

impl Behaviors {
    /// Each compiled (or loaded) and verified for the engine.
    pub fn verified(&self) -> Result<mdlc::vm::Programs, Error> {
        let then = self.after().map(|(_, s)| s.verified()).collect::<Result<_, _>>()?;
        Ok(mdlc::vm::Programs { prep: self.prep.as_ref().map(Source::verified).transpose()?, main: self.main.verified()?, then })
    }

    /// The behaviors after the main one, in order, each with the flag that named it (`""` for
    /// a file named after the first).
    fn after(&self) -> impl Iterator<Item = (&'static str, &Source)> {
        self.next.iter().map(|s| ("", s)).chain(self.then.iter().map(|s| ("--then", s)))
    }

    /// Every behavior in the order they run ([`mdlc::vm::Commands::stage`]), with its flag.
    pub fn in_order(&self) -> Vec<(&'static str, &Source)> {
        self.prep.iter().map(|s| ("--prep", s)).chain(std::iter::once(("", &self.main))).chain(self.after()).collect()
    }

    /// Each behavior's name and its phases' labels, in the order they run, for a record
    /// (`programs`: these, verified).
    pub fn labelled(&self, programs: &mdlc::vm::Programs) -> Vec<(String, Vec<String>)> {
        self.in_order().iter().zip(programs.in_order()).map(|((_, s), v)| (s.name.clone(), mdlc::view::phase_labels(v.program()))).collect()
    }

    /// [`check_params`] for all of them.
    pub fn check_params(&self) -> Result<(), Error> {
        let others: Vec<(&str, &Source)> = self.prep.iter().map(|s| ("--prep", s)).chain(self.after()).collect();
        check_params(&self.main, &others)
    }

    /// A behavior after one that never ends by itself is refused: it would never run
    /// (`repeat`: the command has `--repeat`, which would end a main behavior; `switch`: it has
    /// `--switch-after`, which hands any over).
    pub fn check_then(&self, engine: &mdlc::vm::Engine, repeat: bool, switch: bool) -> Result<(), Error> {
        let Some(k) = engine.never_started() else { return Ok(()) };
        let order = self.in_order();
        let (Some((_, before)), Some((flag, after))) = (order.get(k - 1), order.get(k)) else { return Ok(()) };
        let after = if flag.is_empty() { format!("`{}` after it", after.name) } else { format!("its {flag} `{}`", after.name) };
        let mut how = Vec::new();
        if switch {
            how.push("give --switch-after S (seconds of it before the next)");
        }
        if repeat && std::ptr::eq(*before, &self.main) {
            how.push("--repeat N (a gait: N cycles)");
        }
        let how = if how.is_empty() { String::new() } else { format!(": {}", how.join(", or ")) };
        Err(Error::Usage(format!("`{}` runs until stopped, so {after} would never start{how}", before.name)))
    }
}

/// A behavior named on the command line: its bytes, the robot it is for, and how to read it.
pub struct Source {
    pub name: String,
    pub bytes: Vec<u8>,
    /// `--robot`, else the robot the file names (a `.mdlb`: the one it was built for), else
    /// the default (`mdlc::target`).
    pub robot: Robot,
    pub options: mdlc::driver::Options,
    pub color: check::Color,
    /// What a source file declares or uses (`$depth`, `p3`), read before any analysis (none for
    /// a `.mdlb`, or a file that does not read).
    params: Option<Vec<mdlc::ir::Param>>,
    /// `robot` is `--robot`'s (not the file's choice).
    robot_given: bool,
}

impl Source {
    /// Reads `name` (`-`: standard input) and chooses its robot, or says why not.
    pub fn read(name: &str, given: Option<Robot>, options: mdlc::driver::Options, color: check::Color) -> Result<Source, Error> {
        let bytes = check::read(name).map_err(|e| Error::Usage(format!("cannot read `{name}`: {e}")))?;
        let options = options.for_file(name);
        let mut source =
            Source { name: name.to_string(), bytes, robot: mdlc::target::default_robot(), options, color, params: None, robot_given: given.is_some() };
        if source.is_bytecode() {
            // A damaged file says so when it is loaded; until then, any robot will do.
            let built_for = mdlc::bc::load::header(&source.bytes).ok().map(|h| h.robot);
            source.robot = match (given, built_for) {
                (Some(robot), _) => robot,
                (None, Some(built_for)) => match Robot::builtin(&built_for) {
                    Some(robot) => robot,
                    None => {
                        return Err(Error::Usage(format!("`{name}` was built for robot `{built_for}`, which is not built in: give its file with --robot")));
                    }
                },
                (None, None) => source.robot,
            };
        } else {
            // The robot and the parameters, without analysing the file: `check_params` refuses
            // a `--param` before any analysis runs with it.
            let preview = mdlc::driver::preview(&source.bytes, given.as_ref(), &source.options);
            source.robot = preview.robot.into_owned();
            source.params = preview.params;
        }
        Ok(source)
    }

    /// A `.mdlb` file (by its magic bytes, whatever its name).
    pub fn is_bytecode(&self) -> bool {
        self.bytes.starts_with(b"MDLB")
    }

    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.bytes).into_owned()
    }

    /// Checks and compiles the source. A source with errors has every diagnostic printed
    /// (warnings too), and [`Error::Errors`] says so; a clean one's warnings are one line, which
    /// says how to see them (`mdlc check` shows each; `--verbose` here too).
    pub fn compile(&self) -> Result<mdlc::bc::Program, Error> {
        if self.is_bytecode() {
            return Err(Error::Usage(format!("`{}` is already bytecode", self.name)));
        }
        let given = self.robot_given.then_some(&self.robot);
        let (checked, _) = mdlc::driver::check_for(&self.bytes, given, &self.options);
        let render = mdlc::diag::RenderOptions { color: check::stderr_color(self.color), ..Default::default() };
        let shown = if self.name == "-" { "<stdin>" } else { self.name.as_str() };
        let errors = checked.diags.iter().any(|d| d.is_error());
        let text = match checked.diags.len() {
            0 => String::new(),
            _ if errors || self.options.verbose => mdlc::diag::render_human(shown, &checked.src, &checked.diags, render),
            1 => format!("{shown}: 1 warning (`mdlc check {shown}` shows it)\n"),
            n => format!("{shown}: {n} warnings (`mdlc check {shown}` shows them)\n"),
        };
        let _ = std::io::Write::write_all(&mut std::io::stderr(), text.as_bytes());
        let motion = checked.motion.as_ref().filter(|_| !checked.diags.iter().any(|d| d.is_error())).ok_or(Error::Errors)?;
        mdlc::bc::compile::compile(motion, &self.robot)
            .map_err(|e| Error::Invalid(format!("cannot compile `{shown}`: {e} (this is a bug in mdlc; please report it)")))
    }

    /// Loads and verifies a `.mdlb` file.
    pub fn load(&self) -> Result<mdlc::bc::Verified, Error> {
        if let Some(given) = self.options.params.first() {
            return Err(Error::Usage(format!("--param {}: `{}` is compiled, with its parameters fixed; give --param to `mdlc build`", given.name, self.name)));
        }
        if let Ok(h) = mdlc::bc::load::header(&self.bytes) {
            if h.robot != self.robot.name {
                return Err(Error::Usage(format!(
                    "`{}` was built for robot `{}`, not `{}`: leave out --robot, or build it again for that robot",
                    self.name, h.robot, self.robot.name
                )));
            }
        }
        mdlc::bc::load::load(&self.bytes, &self.robot).map_err(|e| Error::Invalid(format!("`{}` is not a valid bytecode file: {e}", self.name)))
    }

    /// A verified program from either kind of file.
    pub fn verified(&self) -> Result<mdlc::bc::Verified, Error> {
        if self.is_bytecode() {
            return self.load();
        }
        mdlc::bc::load::verify(self.compile()?)
            .map_err(|e| Error::Invalid(format!("the compiled program does not verify: {e} (this is a bug in mdlc; please report it)")))
    }
}

/// A `--param` that names no parameter of `main` or of the behaviors run with it (`others`, each
/// with its flag) is a typo that would run the defaults, and one outside its declared range
/// breaks what the file's checks assumed: a usage error, before any analysis runs with it.
pub fn check_params(main: &Source, others: &[(&str, &Source)]) -> Result<(), Error> {
    let all = || std::iter::once(main).chain(others.iter().map(|(_, s)| *s));
    if all().any(|s| s.is_bytecode()) {
        // A compiled file refuses `--param` itself when it is loaded.
        return Ok(());
    }
    let Some(e) = misfit_param(&main.options.params, all().map(|s| s.params.clone())) else { return Ok(()) };
    let named: Vec<String> = std::iter::once(format!("`{}`", main.name))
        .chain(others.iter().map(|(flag, s)| if flag.is_empty() { format!("`{}`", s.name) } else { format!("its {flag} `{}`", s.name) }))
        .collect();
    let whose = match named.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => named.join(""),
    };
    Err(Error::Usage(format!("{e} ({whose})")))
}

/// Why the first of `given` does not fit the parameters of `files` (each file's, or `None` for a
/// file that does not read: then nothing is refused, as that file may have the parameter, and
/// its own errors say what is wrong with it).
pub fn misfit_param(given: &[mdlc::lower::Given], files: impl IntoIterator<Item = Option<Vec<mdlc::ir::Param>>>) -> Option<String> {
    if given.is_empty() {
        return None;
    }
    let mut has = Vec::new();
    for params in files {
        has.extend(params?);
    }
    given.iter().find_map(|g| mdlc::lower::check_given(g, &has).err()).map(|e| e.to_string())
}

/// `--joints NAME,NAME`: joint ids of `robot` by name or alias, or an error naming the unknown one.
/// `None` when no names were given.
pub fn joint_ids(robot: &Robot, names: &[String]) -> Result<Option<Vec<usize>>, Error> {
    if names.is_empty() {
        return Ok(None);
    }
    names
        .iter()
        .map(|n| {
            let n = n.trim();
            robot.joint_by_name(n).map(|j| j.id as usize).ok_or_else(|| {
                let all: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
                Error::Usage(format!("--joints: robot `{}` has no joint `{n}`; its joints are {}", robot.name, all.join(", ")))
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// How a result is printed on standard output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// for a reader
    Human,
    /// for a program (the fields are in the command's docs)
    Json,
}

/// An error line on standard error (a closed stream is not worth a panic): how `main` prints an
/// [`Error`], and how a command says one that does not stop it.
pub fn report(e: &str) {
    let _ = writeln!(std::io::stderr(), "error: {e}");
}

/// A progress line on standard error.
pub fn say(s: &str) {
    let _ = writeln!(std::io::stderr(), "{s}");
}
