//! `mdlc disasm`: the bytecode of a behavior, compiled from source or read from a `.mdlb` file.

use super::{exit, Source};
use std::io::Write;

pub fn run(source: &Source) -> i32 {
    let Some(verified) = source.verified() else { return exit::ERRORS };
    // Source lines are shown beside the instructions only when the source is at hand.
    let text = (!source.is_bytecode()).then(|| source.text());
    let listing = mdlc::bc::disasm::disasm(verified.program(), text.as_deref());
    let _ = std::io::stdout().write_all(listing.as_bytes());
    exit::OK
}
