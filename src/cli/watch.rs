//! `--watch` (`check`, `trace`, `run`, `eval`): the command runs, then again each time a file it
//! reads changes ([`mdlc::watch::Watch`]), until Ctrl-C.

use super::{exit, report, say, Error, MODEL_DIR_ROBOT};
use mdlc::robot::Robot;
use mdlc::watch::{Target, Watch};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// What a watching command does again, and the files it reads.
pub struct Plan {
    /// The command as a verb, for the header: `checking`, `tracing`.
    pub verb: &'static str,
    pub targets: Vec<Target>,
}

impl Plan {
    /// The behaviors `files` (a directory: the behavior files below it) and the file of
    /// `--robot` (`robot`: a robot TOML file, or a model directory's robot files; a built-in
    /// robot has none). Standard input (`-`) cannot be watched.
    pub fn new<'a>(verb: &'static str, files: impl IntoIterator<Item = &'a String>, robot: Option<&str>) -> Result<Plan, Error> {
        let mut targets = Vec::new();
        for file in files {
            if file == "-" {
                return Err(Error::Usage("--watch cannot watch standard input (`-`): name the file".into()));
            }
            let path = PathBuf::from(file);
            targets.push(if path.is_dir() { Target::Tree { root: path, extensions: vec!["xml".into(), "step".into()] } } else { Target::File(path) });
        }
        match robot.filter(|r| Robot::builtin(r).is_none()).map(Path::new) {
            Some(dir) if dir.is_dir() => targets.extend([MODEL_DIR_ROBOT, "robot.xml"].map(|f| Target::File(dir.join(f)))),
            Some(file) => targets.push(Target::File(file.to_path_buf())),
            None => {}
        }
        Ok(Plan { verb, targets })
    }
}

/// Runs `command`, then again after each change of a file of `plan`, until Ctrl-C ([`exit::INTERRUPTED`]).
/// A run's error is said (if it was not) and the watch goes on: a file that does not check, or
/// cannot be read for a moment, is one to fix, and then to run again.
pub fn run(plan: &Plan, mut command: impl FnMut() -> Result<(), Error>) -> Result<(), Error> {
    let mut watch = Watch::new(&plan.targets).map_err(|e| Error::Usage(e.to_string()))?;
    mdlc::server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    let mut changed = None::<PathBuf>;
    loop {
        if let Some(path) = &changed {
            if std::io::stdout().is_terminal() {
                let mut out = std::io::stdout();
                let _ = out.write_all(b"\x1b[2J\x1b[H").and_then(|_| out.flush());
            }
            say(&format!("[watch] {} changed: {} again (Ctrl-C stops)", path.display(), plan.verb));
        }
        let result = command();
        // Standard output may be a pipe, read as each run ends.
        let _ = std::io::stdout().flush();
        if mdlc::server::interrupted() {
            return Err(match result {
                Err(e) if e.code() == exit::INTERRUPTED => e,
                _ => Error::InterruptedSaid,
            });
        }
        if let Err(e) = result {
            if !e.already_said() {
                report(&e.to_string());
            }
        }
        if changed.is_none() {
            say(&format!("[watch] waiting for {} to change (Ctrl-C stops)", watched(&plan.targets)));
        }
        changed = match watch.wait(&mdlc::server::interrupted).map_err(|e| Error::Usage(e.to_string()))? {
            Some(path) => Some(path),
            None => return Err(Error::InterruptedSaid),
        };
    }
}

/// The watched paths, for a reader: `kick.xml, stand.xml or the behavior files below examples/`.
fn watched(targets: &[Target]) -> String {
    let names: Vec<String> = targets
        .iter()
        .map(|t| match t {
            Target::File(p) => p.display().to_string(),
            Target::Tree { root, .. } => format!("the behavior files below {}", root.display()),
        })
        .collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => names.join(""),
    }
}
