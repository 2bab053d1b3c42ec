//! `mdlc build`: check, compile, verify and write a `.mdlb` file.

use super::{exit, report, say, Source};
use std::path::Path;

pub fn run(source: &Source, output: Option<&str>) -> i32 {
    if source.is_bytecode() {
        report(&format!("`{}` is already bytecode; `mdlc disasm` shows it", source.name));
        return exit::USAGE;
    }
    let verified = match super::check_params(&[source]).and_then(|()| source.verified()) {
        Ok(v) => v,
        Err(code) => return code,
    };
    let out = match output {
        Some(o) => o.to_string(),
        None if source.name == "-" => {
            report("reading standard input needs `-o FILE` to say where the bytecode goes");
            return exit::USAGE;
        }
        None => Path::new(&source.name).with_extension("mdlb").to_string_lossy().into_owned(),
    };
    let bytes = mdlc::bc::encode::encode(verified.program());
    if let Err(e) = std::fs::write(&out, &bytes) {
        report(&format!("cannot write `{out}`: {e}"));
        return exit::USAGE;
    }
    let p = verified.program();
    say(&format!(
        "wrote {out}: {} bytes, {} instructions, {} phases, {} registers, robot {}",
        bytes.len(),
        p.code.len(),
        p.phases.len(),
        p.registers,
        p.robot
    ));
    exit::OK
}
