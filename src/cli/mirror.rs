//! `mdlc mirror`: a behavior's text, left for right (the robot's mirror table), in its own
//! language with its comments, to standard output or a file.

use super::{say, Error, Source};

pub fn run(source: &Source, output: Option<&str>) -> Result<(), Error> {
    if source.is_bytecode() {
        return Err(Error::Usage(format!("`{}` is bytecode; `mdlc mirror` rewrites a behavior's source", source.name)));
    }
    // The file must check first: its diagnostics, and no mirror of a broken file.
    source.compile()?;
    let text = source.text();
    let opts = &source.options;
    let (file, _) = mdlc::syntax::parse_file(&text, opts.lang, opts.dialect);
    let Some(file) = file else { return Err(Error::Invalid(format!("cannot read `{}`", source.name))) };
    let mirrored = mdlc::lower::mirror::mirror_text(&text, &file, &source.robot).map_err(|e| Error::Usage(format!("cannot mirror `{}`: {e}", source.name)))?;
    match output {
        None | Some("-") => {
            use std::io::Write;
            // A closed pipe (`mdlc mirror f | head`) is not an error worth reporting.
            let _ = std::io::stdout().write_all(mirrored.as_bytes());
        }
        Some(path) => {
            std::fs::write(path, mirrored).map_err(|e| Error::Usage(format!("cannot write `{path}`: {e}")))?;
            say(&format!("wrote {path}: `{}` mirrored for robot `{}`", source.name, source.robot.name));
        }
    }
    Ok(())
}
