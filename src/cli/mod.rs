//! The subcommands of `mdlc`, one file each. `main.rs` only parses arguments.

pub mod check;
pub mod robot;

use mdlc::robot::Robot;
use std::path::Path;

/// Exit codes shared by every subcommand.
pub mod exit {
    /// Every file is clean (warnings allowed unless `--deny-warnings`).
    pub const OK: i32 = 0;
    /// A file has errors (or warnings with `--deny-warnings`).
    pub const ERRORS: i32 = 1;
    /// Bad command line, unreadable file, unknown robot.
    pub const USAGE: i32 = 2;
}

/// `--robot nao|t1|k1|<path>`: a built-in name, else a robot TOML file.
pub fn load_robot(spec: &str) -> Result<Robot, String> {
    if let Some(r) = Robot::builtin(spec) {
        return Ok(r);
    }
    let path = Path::new(spec);
    if path.exists() {
        return Robot::load(path).map_err(|e| format!("cannot load robot `{spec}`: {e}"));
    }
    Err(format!(
        "unknown robot `{spec}`: the built-in robots are {}, or give the path of a robot TOML file",
        Robot::builtin_names().join(", ")
    ))
}
