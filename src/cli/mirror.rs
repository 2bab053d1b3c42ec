//! `mdlc mirror`: a behavior's text, left for right (the robot's mirror table), in its own
//! language with its comments, to standard output or a file.

use super::{exit, report, say, Source};

pub fn run(source: &Source, output: Option<&str>) -> i32 {
    if source.is_bytecode() {
        report(&format!("`{}` is bytecode; `mdlc mirror` rewrites a behavior's source", source.name));
        return exit::USAGE;
    }
    // The file must check first: its diagnostics, and no mirror of a broken file.
    if let Err(code) = source.compile() {
        return code;
    }
    let text = source.text();
    let opts = &source.options;
    let (file, _) = mdlc::syntax::parse_file(&text, opts.lang, opts.dialect);
    let Some(file) = file else {
        report(&format!("cannot read `{}`", source.name));
        return exit::ERRORS;
    };
    let mirrored = match mdlc::lower::mirror::mirror_text(&text, &file, &source.robot) {
        Ok(t) => t,
        Err(e) => {
            report(&format!("cannot mirror `{}`: {e}", source.name));
            return exit::USAGE;
        }
    };
    match output {
        None | Some("-") => {
            use std::io::Write;
            // A closed pipe (`mdlc mirror f | head`) is not an error worth reporting.
            let _ = std::io::stdout().write_all(mirrored.as_bytes());
        }
        Some(path) => {
            if let Err(e) = std::fs::write(path, mirrored) {
                report(&format!("cannot write `{path}`: {e}"));
                return exit::USAGE;
            }
            say(&format!("wrote {path}: `{}` mirrored for robot `{}`", source.name, source.robot.name));
        }
    }
    exit::OK
}
