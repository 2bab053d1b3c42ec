//! `mdlc disasm`: the bytecode of a behavior, compiled from source or read from a `.mdlb` file.

use super::{exit, Source};
use std::io::Write;

pub fn run(source: &Source) -> i32 {
    let verified = match super::check_params(source, &[]).and_then(|()| source.verified()) {
        Ok(v) => v,
        Err(code) => return code,
    };
    // Source lines are shown beside the instructions only when the source is at hand.
    let text = (!source.is_bytecode()).then(|| source.text());
    let listing = mdlc::bc::disasm::disasm(verified.program(), text.as_deref());
    let _ = std::io::stdout().write_all(listing.as_bytes());
    exit::OK
}
