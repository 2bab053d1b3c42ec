//! The `.mdlb` loader on arbitrary bytes: it refuses or loads, never panics, and a program it
//! loads encodes to a file that loads again to the same program.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::bc::{encode::encode, load::load};

fuzz_target!(|data: &[u8]| {
    if let Ok(v) = load(data) {
        let again = load(&encode(v.program())).expect("a loaded program encodes to a loadable file");
        assert_eq!(again, v);
    }
});
