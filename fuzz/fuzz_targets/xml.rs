//! The XML front-ends (slot, FCP dialect, Fourier, the omnidirectional walk): read arbitrary bytes
//! as a behavior file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::syntax::{self, ast::File};

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else { return };
    let (file, diags) = syntax::parse_file(src, Some(syntax::Lang::Slot), None);
    assert!(diags.iter().all(|d| d.code != mdlc::diag::INTERNAL));
    for d in &diags {
        assert!(d.labels.iter().all(|l| l.span.start <= l.span.end && l.span.end <= src.len()), "span out of the file");
    }
    if let (Some(File::Slot(b)), true) = (file, diags.iter().all(|d| !d.is_error())) {
        let printed = syntax::slot::print_slot(&b);
        let (again, diags) = syntax::parse_file(&printed, Some(syntax::Lang::Slot), Some(b.dialect));
        assert!(diags.iter().all(|d| !d.is_error()), "printed form does not read:\n{printed}");
        assert!(matches!(again, Some(File::Slot(_))));
    }
    let _ = syntax::parse_file(src, Some(syntax::Lang::Fourier), None);
    let _ = syntax::parse_file(src, Some(syntax::Lang::Odw), None);
});
