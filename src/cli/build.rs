//! `mdlc build`: check, compile, verify and write a `.mdlb` file.

use super::{say, Error, Source};
use std::path::Path;

pub fn run(source: &Source, output: Option<&str>, strip: bool) -> Result<(), Error> {
    if source.is_bytecode() {
        return Err(Error::Usage(format!("`{}` is already bytecode; `mdlc disasm` shows it", source.name)));
    }
    super::check_params(source, &[])?;
    let verified = source.verified()?;
    let out = match output {
        Some(o) => o.to_string(),
        None if source.name == "-" => return Err(Error::Usage("reading standard input needs `-o FILE` to say where the bytecode goes".into())),
        None => Path::new(&source.name).with_extension("mdlb").to_string_lossy().into_owned(),
    };
    let bytes = mdlc::bc::encode::encode(verified.program(), strip);
    std::fs::write(&out, &bytes).map_err(|e| Error::Usage(format!("cannot write `{out}`: {e}")))?;
    let p = verified.program();
    let n = |count: usize, one: &str, many: &str| format!("{count} {}", if count == 1 { one } else { many });
    say(&format!(
        "wrote {out}: {}, {}, {}, {}, robot {}",
        n(bytes.len(), "byte", "bytes"),
        n(p.code.len(), "instruction", "instructions"),
        n(p.phases.len(), "phase", "phases"),
        n(p.registers as usize, "register", "registers"),
        p.robot
    ));
    Ok(())
}
