//! `mdlc disasm`: the bytecode of a behavior, compiled from source or read from a `.mdlb` file.

use super::{Error, Source};
use std::io::Write;

pub fn run(source: &Source) -> Result<(), Error> {
    super::check_params(source, &[])?;
    let verified = source.verified()?;
    // Source lines are shown beside the instructions only when the source is at hand.
    let text = (!source.is_bytecode()).then(|| source.text());
    let listing = mdlc::bc::disasm::disasm(verified.program(), text.as_deref());
    let _ = std::io::stdout().write_all(listing.as_bytes());
    Ok(())
}
