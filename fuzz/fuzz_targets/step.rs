//! Step script: parse arbitrary text; a clean parse must print and parse back to the same text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::syntax::step;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else { return };
    let (script, diags) = step::parse(src);
    if diags.is_empty() {
        let printed = step::print(&script);
        let (again, diags) = step::parse(&printed);
        assert!(diags.is_empty(), "printed form does not parse:\n{printed}");
        assert_eq!(step::print(&again), printed);
    }
});
