//! `mdlc view`: the replay page of a record; and the record and page that `run`, `eval` and
//! `trace` write with `--record FILE.json` and `--view FILE.html`.

use super::{say, Error};
use mdlc::view::{self, Record};
use std::fs::File;
use std::io::Write;

/// `mdlc view RECORD [-o FILE.html]`: the page next to the record (its name with `.html`)
/// unless `-o` says where.
pub fn run(record: &str, out: Option<&str>) -> Result<(), Error> {
    if std::path::Path::new(record).is_dir() {
        return Err(Error::Usage(format!("`{record}` is a directory: give one of its records (`mdlc eval --record DIR` names the worst run's)")));
    }
    let out = match out {
        Some(o) => o.to_string(),
        None => std::path::Path::new(record).with_extension("html").to_string_lossy().into_owned(),
    };
    ends_in(&out, ".html", "-o")?;
    let record = Record::read(record).map_err(|e| Error::Usage(e.to_string()))?;
    Outputs::create(None, Some(&out))?.write(&record).map_err(Error::Usage)
}

/// A file made before the run, so that a path that cannot be written is said first and costs
/// no run.
struct Out {
    path: String,
    file: File,
}

impl Out {
    fn create(path: &str, ext: &str, flag: &str) -> Result<Out, Error> {
        ends_in(path, ext, flag)?;
        let file = File::create(path).map_err(|e| Error::Usage(format!("cannot create `{path}`: {e}")))?;
        Ok(Out { path: path.to_string(), file })
    }

    fn write(mut self, text: &str) -> Result<(), String> {
        self.file.write_all(text.as_bytes()).map_err(|e| format!("cannot write `{}`: {e}", self.path))?;
        say(&format!("wrote {} ({})", self.path, size(text.len())));
        Ok(())
    }
}

fn ends_in(path: &str, ext: &str, flag: &str) -> Result<(), Error> {
    if path.ends_with(ext) {
        Ok(())
    } else {
        Err(Error::Usage(format!("`{flag} {path}`: the file must end in {ext}")))
    }
}

/// A byte count as people read it.
fn size(bytes: usize) -> String {
    match bytes {
        b if b < 1 << 10 => format!("{b} B"),
        b if b < 1 << 20 => format!("{:.0} kB", b as f64 / 1024.0),
        b => format!("{:.1} MB", b as f64 / (1024.0 * 1024.0)),
    }
}

/// `--record FILE.json` and `--view FILE.html`: the record, and the page that replays it.
pub struct Outputs {
    record: Option<Out>,
    page: Option<Out>,
}

impl Outputs {
    pub fn create(record: Option<&str>, page: Option<&str>) -> Result<Outputs, Error> {
        Ok(Outputs {
            record: record.map(|p| Out::create(p, ".json", "--record")).transpose()?,
            page: page.map(|p| Out::create(p, ".html", "--view")).transpose()?,
        })
    }

    /// Whether anything is to be written (and a record made).
    pub fn wanted(&self) -> bool {
        self.record.is_some() || self.page.is_some()
    }

    /// Writes both, saying each; the first failure.
    pub fn write(self, record: &Record) -> Result<(), String> {
        let recorded = self.record.map_or(Ok(()), |o| o.write(&format!("{}\n", record.to_json())));
        let paged = self.page.map_or(Ok(()), |o| o.write(&view::page(record)));
        recorded.and(paged)
    }
}
