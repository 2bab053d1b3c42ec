//! The subcommands of `mdlc`, one file each. `main.rs` only parses arguments.

pub mod build;
pub mod check;
pub mod disasm;
pub mod robot;
pub mod run;
pub mod trace;

use mdlc::robot::Robot;
use std::io::Write;
use std::path::Path;

/// Exit codes shared by every subcommand.
pub mod exit {
    /// Every file is clean (warnings allowed unless `--deny-warnings`).
    pub const OK: i32 = 0;
    /// A file has errors (or warnings with `--deny-warnings`).
    pub const ERRORS: i32 = 1;
    /// Bad command line, unreadable file, unknown robot (or one the server does not run).
    pub const USAGE: i32 = 2;
    /// `mdlc run`: the server could not be started or reached, died, or stopped answering.
    pub const SERVER: i32 = 3;
}

/// The robot file inside a custom rcssservermj model directory (beside its `robot.xml`).
pub const MODEL_DIR_ROBOT: &str = "robot.toml";

/// `--robot nao|t1|k1|<file>|<dir>`: a built-in name, a robot TOML file, or a custom
/// rcssservermj model directory (its `robot.xml` for the server, its `robot.toml` for mdlc; the
/// server is told the directory's absolute path, rcssservermj.md §13).
pub fn load_robot(spec: &str) -> Result<Robot, String> {
    if let Some(r) = Robot::builtin(spec) {
        return Ok(r);
    }
    let path = Path::new(spec);
    if path.is_dir() {
        let file = path.join(MODEL_DIR_ROBOT);
        let mut robot = Robot::load(&file).map_err(|e| format!("cannot load robot `{}`: {e}", file.display()))?;
        let dir = path.canonicalize().map_err(|e| format!("cannot resolve `{spec}`: {e}"))?;
        robot.server.model = dir.to_string_lossy().into_owned();
        return Ok(robot);
    }
    if path.exists() {
        return Robot::load(path).map_err(|e| format!("cannot load robot `{spec}`: {e}"));
    }
    Err(format!(
        "unknown robot `{spec}`: the built-in robots are {}, or give the path of a robot TOML file or of a model directory holding robot.xml and {MODEL_DIR_ROBOT}",
        Robot::builtin_names().join(", ")
    ))
}

/// A behavior named on the command line: its bytes and how to read them.
pub struct Source {
    pub name: String,
    pub bytes: Vec<u8>,
    pub robot: Robot,
    pub options: mdlc::driver::Options,
}

impl Source {
    /// Reads `name` (`-`: standard input), or reports why not.
    pub fn read(name: &str, robot: Robot, options: mdlc::driver::Options) -> Result<Source, i32> {
        match check::read(name) {
            Ok(bytes) => Ok(Source { name: name.to_string(), bytes, robot, options }),
            Err(e) => {
                report(&format!("cannot read `{name}`: {e}"));
                Err(exit::USAGE)
            }
        }
    }

    /// A `.mdlb` file (by its magic bytes, whatever its name).
    pub fn is_bytecode(&self) -> bool {
        self.bytes.starts_with(b"MDLB")
    }

    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.bytes).into_owned()
    }

    /// Checks and compiles the source; prints its diagnostics (warnings too) and returns `None`
    /// if it has errors.
    pub fn compile(&self) -> Option<mdlc::bc::Program> {
        let checked = mdlc::driver::check(&self.bytes, &self.robot, &self.options);
        let render = mdlc::diag::RenderOptions { color: check::stderr_color(check::Color::Auto), ..Default::default() };
        let shown = if self.name == "-" { "<stdin>" } else { self.name.as_str() };
        let text = mdlc::diag::render_human(shown, &checked.src, &checked.diags, render);
        let _ = std::io::Write::write_all(&mut std::io::stderr(), text.as_bytes());
        let motion = checked.motion.filter(|_| !checked.diags.iter().any(|d| d.is_error()))?;
        match mdlc::bc::compile::compile(&motion, &self.robot) {
            Ok(p) => Some(p),
            Err(e) => {
                report(&format!("cannot compile `{shown}`: {e} (this is a bug in mdlc; please report it)"));
                None
            }
        }
    }

    /// Loads and verifies a `.mdlb` file.
    pub fn load(&self) -> Option<mdlc::bc::Verified> {
        match mdlc::bc::load::load(&self.bytes) {
            Ok(v) => Some(v),
            Err(e) => {
                report(&format!("`{}` is not a valid bytecode file: {e}", self.name));
                None
            }
        }
    }

    /// A verified program from either kind of file.
    pub fn verified(&self) -> Option<mdlc::bc::Verified> {
        if self.is_bytecode() {
            return self.load();
        }
        match mdlc::bc::load::verify(self.compile()?) {
            Ok(v) => Some(v),
            Err(e) => {
                report(&format!("the compiled program does not verify: {e} (this is a bug in mdlc; please report it)"));
                None
            }
        }
    }
}

/// An error line on standard error (a closed stream is not worth a panic).
pub fn report(e: &str) {
    let _ = writeln!(std::io::stderr(), "error: {e}");
}

/// A progress line on standard error.
pub fn say(s: &str) {
    let _ = writeln!(std::io::stderr(), "{s}");
}
