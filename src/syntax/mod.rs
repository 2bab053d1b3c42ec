//! Front-ends: text → surface syntax tree + diagnostics. Parsing never fails: every function here
//! returns what it could read and the diagnostics for the rest.
//!
//! Architecture invariant: `syntax` never imports `lower`, `ir`, `robot` or anything after them.

pub mod ast;
pub mod directive;
pub mod expr;
pub mod fourier;
pub mod odw;
pub mod slot;
pub mod step;
pub mod xml;

use crate::diag::Diag;
use ast::{Dialect, File};

/// The surface language of a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Lang {
    /// step script (seed Appendix C.1)
    Step,
    /// slot XML with sine interpolation (seed C.2) or the FCP dialect
    Slot,
    /// Fourier XML (seed C.3)
    Fourier,
    /// omnidirectional walk XML (the CPG of thesis §6.4)
    Odw,
}

/// Files larger than this are refused before parsing (the largest real behavior is a few KiB).
pub const MAX_FILE_BYTES: usize = 8 << 20;

/// Parses a file in any language. `lang` and `dialect` override detection: XML files are told
/// apart by the root element's `type` attribute (`slot`, `fourier`) or, for the FCP dialect, by
/// `auto_head`/`description`; anything that does not start with `<` is a step script.
pub fn parse_file(src: &str, lang: Option<Lang>, dialect: Option<Dialect>) -> (Option<File>, Vec<Diag>) {
    if src.len() > MAX_FILE_BYTES {
        return (None, vec![msg::file_too_large()]);
    }
    if is_xml(src, lang) {
        xml_file(src, lang, dialect)
    } else {
        step_file(src)
    }
}

/// Whether a file is read as XML: `lang` when given, else whether it starts with `<`.
pub fn is_xml(src: &str, lang: Option<Lang>) -> bool {
    match lang {
        Some(Lang::Step) => false,
        Some(_) => true,
        None => src.trim_start_matches('\u{feff}').trim_start().starts_with('<'),
    }
}

fn step_file(src: &str) -> (Option<File>, Vec<Diag>) {
    let (script, diags) = step::parse(src);
    (Some(File::Step(script)), diags)
}

fn xml_file(src: &str, lang: Option<Lang>, dialect: Option<Dialect>) -> (Option<File>, Vec<Diag>) {
    let (root, mut diags) = xml::parse(src);
    let Some(root) = root.filter(|_| !diags.iter().any(|d| xml::is_structural(d.code))) else { return (None, diags) };
    let lang = lang.unwrap_or_else(|| match root.attr("type").map(|a| a.value.text.trim()) {
        Some("fourier") => Lang::Fourier,
        Some("odw") => Lang::Odw,
        _ => Lang::Slot,
    });
    let file = match lang {
        Lang::Fourier => File::Fourier(fourier::read(&root, &mut diags)),
        Lang::Odw => File::Odw(odw::read(&root, &mut diags)),
        _ => {
            let dialect = dialect.unwrap_or_else(|| slot::detect_dialect(&root));
            File::Slot(slot::read(&root, dialect, &mut diags))
        }
    };
    (Some(file), diags)
}

mod msg {
    //! The wording of the one diagnostic made before any front end reads the file.
    use super::MAX_FILE_BYTES;
    use crate::diag::Diag;
    use crate::span::Span;

    pub const FILE_TOO_LARGE: &str = "mdl::syntax::file_too_large";

    pub fn file_too_large() -> Diag {
        Diag::error(
            FILE_TOO_LARGE,
            format!("the file is larger than {} MiB, the most a behavior file may have", MAX_FILE_BYTES >> 20),
            Span::point(0),
            "this file",
        )
        .with_help("behavior files are small; check that this is the file you meant")
    }
}
