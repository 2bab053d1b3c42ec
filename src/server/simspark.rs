//! The managed SimSpark (rcssserver3d 0.7.3 on spark 0.3.2): where `scripts/setup-simspark`
//! installed it, and the configuration a managed instance runs with.
//!
//! The build is the project's own (third_party/simspark/, built headless by
//! `scripts/setup-simspark` into a per-machine cache). The installed tree is never changed: each
//! server gets edited copies of three of its Ruby scripts in its scratch directory, which is also
//! its HOME (the server copies its init scripts into `~/.simspark`) and its working directory:
//!
//! | script | edits | why |
//! |---|---|---|
//! | `spark.rb` | `$agentSyncMode`, `$threadedAgentControl = false`, `$serverMultiThreadedMode = false` | sync mode waits for every agent's `(syn)` each cycle; the threaded modes crash this build (Ruby 3.1) |
//! | `rcssserver3d.rb` | `$enableRealTimeMode` | off for as fast as it goes |
//! | `naosoccersim.rb` | `BeamNoiseXY` 0, `BeamNoiseAngle` 0 | an agent's `(beam …)` puts the robot where it asks, so runs start alike |
//!
//! `spark.rb` is found through `--init-script-prefix` (tried before `~/.simspark` and the
//! installed copy); `rcssserver3d.rb` is given by `--script-path`; it runs `naosoccersim.rb`,
//! which the server's file server finds in the working directory first.

use super::Pacing;
use std::fs;
use std::path::{Path, PathBuf};

/// The environment variable that overrides where SimSpark is installed (the prefix
/// `scripts/setup-simspark` built into: `bin/rcssserver3d`, `lib/`, `share/`).
pub const PREFIX_ENV: &str = "MDLC_SIMSPARK";

/// The prefix's name under the cache directory (`$XDG_CACHE_HOME`, else `~/.cache`), as
/// `scripts/setup-simspark` names it: the versions and the source's commit.
pub const CACHE_NAME: &str = "mdlc/simspark-0.7.3-f6934a6";

/// The file `scripts/setup-simspark` writes last, when the build is complete.
pub const BUILD_MARK: &str = "mdlc-build.txt";

/// An installed SimSpark.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Install {
    pub prefix: PathBuf,
}

impl Install {
    pub fn executable(&self) -> PathBuf {
        self.prefix.join("bin/rcssserver3d")
    }

    /// `LD_LIBRARY_PATH` for the server: spark's and rcssserver3d's libraries and plugins.
    pub fn library_path(&self) -> String {
        ["lib", "lib/simspark", "lib/rcssserver3d"].map(|d| self.prefix.join(d).to_string_lossy().into_owned()).join(":")
    }

    fn script(&self, rel: &str) -> PathBuf {
        self.prefix.join("share").join(rel)
    }
}

/// Where SimSpark is looked for: `$MDLC_SIMSPARK` when set (and then nothing else), else the
/// cache directory's [`CACHE_NAME`].
pub fn prefix() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(PREFIX_ENV) {
        return Some(PathBuf::from(p));
    }
    let cache = match std::env::var_os("XDG_CACHE_HOME").filter(|c| !c.is_empty()) {
        Some(c) => PathBuf::from(c),
        None => PathBuf::from(std::env::var_os("HOME")?).join(".cache"),
    };
    Some(cache.join(CACHE_NAME))
}

/// The installed SimSpark, if its build is complete; else the prefix looked at.
pub fn locate() -> Result<Install, Option<PathBuf>> {
    let prefix = prefix().ok_or(None)?;
    let install = Install { prefix };
    if super::is_executable(&install.executable()) && install.prefix.join(BUILD_MARK).is_file() {
        Ok(install)
    } else {
        Err(Some(install.prefix))
    }
}

/// One edit of a script: the line that must be there exactly once, and what replaces it.
struct Edit {
    line: &'static str,
    with: String,
}

fn set(line: &'static str, with: impl Into<String>) -> Edit {
    Edit { line, with: with.into() }
}

/// `text` with each edit's line replaced; an error names a line that is missing or repeated
/// (a SimSpark whose scripts differ from the ones this was written for).
fn edit(name: &str, text: &str, edits: &[Edit]) -> Result<String, String> {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        let at: Vec<usize> = lines.iter().enumerate().filter(|(_, l)| l.trim() == e.line).map(|(i, _)| i).collect();
        match at[..] {
            [i] => lines[i] = e.with.clone(),
            _ => return Err(format!("`{name}` has {} lines `{}` where one was expected: not the SimSpark mdlc was written for", at.len(), e.line)),
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    Ok(out)
}

/// Writes the edited scripts into `dir` (module docs) and returns the server's arguments after
/// the port options.
pub fn configure(install: &Install, pacing: Pacing, dir: &Path) -> Result<Vec<String>, String> {
    let sync = pacing == Pacing::Fast;
    let scripts = [
        (
            "simspark/spark.rb",
            vec![
                set("$agentSyncMode = false", format!("$agentSyncMode = {sync}")),
                set("$threadedAgentControl = true", "$threadedAgentControl = false"),
                set("$serverMultiThreadedMode = true", "$serverMultiThreadedMode = false"),
            ],
        ),
        ("rcssserver3d/rcssserver3d.rb", vec![set("$enableRealTimeMode = true", format!("$enableRealTimeMode = {}", !sync))]),
        (
            "rcssserver3d/naosoccersim.rb",
            vec![
                set("addSoccerVar('BeamNoiseXY',0.05)", "addSoccerVar('BeamNoiseXY',0.0)"),
                set("addSoccerVar('BeamNoiseAngle',10.0)", "addSoccerVar('BeamNoiseAngle',0.0)"),
            ],
        ),
    ];
    let init = dir.join("init");
    fs::create_dir_all(&init).map_err(|e| format!("cannot create `{}`: {e}", init.display()))?;
    for (rel, edits) in &scripts {
        let from = install.script(rel);
        let text = fs::read_to_string(&from).map_err(|e| format!("cannot read SimSpark's `{}`: {e}", from.display()))?;
        let name = rel.rsplit('/').next().unwrap_or(rel);
        let to = if name == "spark.rb" { init.join(name) } else { dir.join(name) };
        fs::write(&to, edit(name, &text, edits)?).map_err(|e| format!("cannot write `{}`: {e}", to.display()))?;
    }
    Ok(vec![
        "--init-script-prefix".into(),
        init.to_string_lossy().into_owned(),
        "--script-path".into(),
        dir.join("rcssserver3d.rb").to_string_lossy().into_owned(),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_replaces_its_one_line_and_refuses_a_missing_or_repeated_one() {
        let text = "# a\n$agentSyncMode = false\n  $x = 1\n";
        let out = edit("spark.rb", text, &[set("$agentSyncMode = false", "$agentSyncMode = true")]).unwrap();
        assert_eq!(out, "# a\n$agentSyncMode = true\n  $x = 1\n");
        let missing = edit("spark.rb", text, &[set("$y = 2", "$y = 3")]).unwrap_err();
        assert!(missing.contains("has 0 lines `$y = 2`"), "{missing}");
        let twice = edit("spark.rb", "$x = 1\n$x = 1\n", &[set("$x = 1", "$x = 2")]).unwrap_err();
        assert!(twice.contains("has 2 lines"), "{twice}");
    }
}
