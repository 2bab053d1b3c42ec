//! `mdlc check FILE...`: parse, resolve and check behavior files, print diagnostics.

use super::{Error, Format};
use mdlc::diag::{self, RenderOptions, Severity};
use mdlc::driver::{self, Options};
use mdlc::robot::Robot;
use std::io::{IsTerminal, Read, Write};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Color {
    /// color when standard error is a terminal and NO_COLOR is not set
    Auto,
    /// color, even in a file or a pipe
    Always,
    /// no color
    Never,
}

pub struct Args {
    /// Files, directories (searched for behavior files) and `-` (standard input).
    pub files: Vec<String>,
    /// `--robot`: overrides the robot each file names.
    pub robot: Option<Robot>,
    pub options: Options,
    pub format: Format,
    pub color: Color,
}

pub fn run(args: Args) -> Result<(), Error> {
    // Directories name the behavior files below them.
    let mut files = Vec::new();
    for name in &args.files {
        if name != "-" && std::path::Path::new(name).is_dir() {
            let found = behavior_files(name);
            if found.is_empty() {
                let _ = writeln!(std::io::stderr(), "warning: `{name}` holds no behavior files (.xml, .step)");
            }
            files.extend(found);
        } else {
            files.push(name.clone());
        }
    }
    // Every file is read first (standard input can be read only once), for `params_fit`.
    let inputs: Vec<(&String, std::io::Result<Vec<u8>>)> = files.iter().map(|name| (name, read(name))).collect();
    params_fit(&args, &inputs)?;
    let color = stderr_color(args.color);
    let render = RenderOptions { color, ..RenderOptions::default() };
    let (mut errors, mut warnings, mut unreadable) = (0usize, 0usize, 0usize);
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for (name, bytes) in inputs {
        let bytes = match bytes {
            Ok(b) => b,
            Err(e) => {
                let message = format!("cannot read `{name}`: {e}");
                let written = match args.format {
                    Format::Human => writeln!(std::io::stderr(), "error: {message}"),
                    Format::Json => writeln!(out, "{}", unreadable_json(name, &message)),
                };
                if written.is_err() {
                    return Err(Error::UsageSaid);
                }
                unreadable += 1;
                continue;
            }
        };
        let shown = if name == "-" { "<stdin>" } else { name.as_str() };
        let (checked, _) = driver::check_for(&bytes, args.robot.as_ref(), &args.options.for_file(name));
        errors += checked.diags.iter().filter(|d| d.severity == Severity::Error).count();
        warnings += checked.diags.iter().filter(|d| d.severity == Severity::Warning).count();
        let written = match args.format {
            Format::Human => std::io::stderr().write_all(diag::render_human(shown, &checked.src, &checked.diags, render).as_bytes()),
            Format::Json => checked.diags.iter().try_for_each(|d| writeln!(out, "{}", diag::to_json(shown, &checked.src, d))),
        };
        if written.is_err() {
            return Err(Error::UsageSaid); // stdout closed
        }
    }
    if args.format == Format::Human {
        let _ = writeln!(std::io::stderr(), "{}", summary(files.len() - unreadable, unreadable, errors, warnings));
    }
    // Each file that could not be read was said, and each error shown.
    if unreadable > 0 {
        Err(Error::UsageSaid)
    } else if errors > 0 {
        Err(Error::Errors)
    } else {
        Ok(())
    }
}

/// The code of the JSON record of a file that cannot be read (docs/diagnostics.md).
pub const UNREADABLE: &str = "mdl::io::unreadable";

/// A file that cannot be read, as a JSON record with the fields of a diagnostic (no place in
/// the file: offsets 0, line and column 1, no labels).
fn unreadable_json(name: &str, message: &str) -> serde_json::Value {
    serde_json::json!({
        "code": UNREADABLE,
        "severity": "error",
        "message": message,
        "file": name,
        "start": 0,
        "end": 0,
        "line": 1,
        "column": 1,
        "labels": [],
        "help": "check the path and that the file can be read",
    })
}

/// The behavior files (`.xml`, `.step`) below `dir`, at any depth, sorted by path.
fn behavior_files(dir: &str) -> Vec<String> {
    let mut out = Vec::new();
    // As ripgrep walks: hidden files and folders (`.venv/`, `.git/`) and what a `.gitignore`
    // or `.ignore` ignores are skipped, in a git checkout or not; links are not followed.
    let walk = ignore::WalkBuilder::new(dir).require_git(false).build();
    for entry in walk {
        match entry {
            Ok(e) if e.file_type().is_some_and(|t| t.is_file()) && e.path().extension().is_some_and(|x| x == "step") => out.push(e.into_path()),
            // An XML file of another kind (a MuJoCo model, an XSD) is not a behavior to check
            // here; named on the command line, it is checked and says so.
            Ok(e) if e.file_type().is_some_and(|t| t.is_file()) && e.path().extension().is_some_and(|x| x == "xml") && !other_xml(e.path()) => {
                out.push(e.into_path());
            }
            Ok(_) => {}
            // Unreadable: named as a file, so that it is reported as one.
            Err(e) => out.extend(unreadable_path(&e)),
        }
    }
    out.sort();
    out.into_iter().map(|p| p.to_string_lossy().into_owned()).collect()
}

/// Whether an XML file's root element is another format's: a name that is not `<behavior>` nor
/// a likely typo of it (read from its first 64 KiB).
fn other_xml(path: &std::path::Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let Ok(f) = std::fs::File::open(path) else { return false };
    if f.take(64 * 1024).read_to_end(&mut head).is_err() {
        return false;
    }
    let text = String::from_utf8_lossy(&head);
    let mut rest = text.as_ref();
    // Past the prolog, comments, processing instructions and a DOCTYPE: the first element.
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        if let Some(after) = rest.strip_prefix("!--") {
            let Some(end) = after.find("-->") else { return false };
            rest = &after[end + 3..];
        } else if rest.starts_with('?') || rest.starts_with('!') {
            let Some(end) = rest.find('>') else { return false };
            rest = &rest[end + 1..];
        } else {
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | ':' | '.')).collect();
            return !name.is_empty() && mdlc::diag::edit_distance(&name.to_ascii_lowercase(), "behavior") > 3;
        }
    }
    false
}

/// The path an error of the walk is about, if it says.
fn unreadable_path(e: &ignore::Error) -> Option<std::path::PathBuf> {
    match e {
        ignore::Error::WithPath { path, .. } => Some(path.clone()),
        ignore::Error::WithDepth { err, .. } | ignore::Error::WithLineNumber { err, .. } => unreadable_path(err),
        ignore::Error::Partial(errs) => errs.iter().find_map(unreadable_path),
        _ => None,
    }
}

/// A `--param` must name a parameter of some file checked, within its declared range: checked
/// before any file is analysed, so that no diagnostic is computed with a value that is refused.
/// Files that cannot be read or do not parse are left out, and then nothing is refused (such a
/// file may have the parameter; its own errors are reported when it is checked).
fn params_fit(args: &Args, inputs: &[(&String, std::io::Result<Vec<u8>>)]) -> Result<(), Error> {
    let files = inputs.iter().map(|(name, bytes)| {
        let bytes = bytes.as_ref().ok()?;
        driver::preview(bytes, args.robot.as_ref(), &args.options.for_file(name)).params
    });
    match super::misfit_param(&args.options.params, files) {
        Some(e) => Err(Error::Usage(e)),
        None => Ok(()),
    }
}

/// Whether diagnostics on standard error are colored.
pub fn stderr_color(choice: Color) -> bool {
    match choice {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()),
    }
}

/// Reads a file, or standard input for `-`, up to one byte past the size limit (the parser
/// refuses larger files; reading them whole would cost memory for nothing).
pub fn read(name: &str) -> std::io::Result<Vec<u8>> {
    let limit = mdlc::syntax::MAX_FILE_BYTES as u64 + 1;
    let mut bytes = Vec::new();
    if name == "-" {
        std::io::stdin().lock().take(limit).read_to_end(&mut bytes)?;
    } else {
        std::fs::File::open(name)?.take(limit).read_to_end(&mut bytes)?;
    }
    Ok(bytes)
}

fn summary(files: usize, unreadable: usize, errors: usize, warnings: usize) -> String {
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    let mut s = format!("checked {}: {}, {}", plural(files, "file"), plural(errors, "error"), plural(warnings, "warning"));
    if unreadable > 0 {
        s.push_str(&format!("; {} could not be read", plural(unreadable, "file")));
    }
    s
}
