//! `mdlc build`: check, compile, verify and write a `.mdlb` file.

use super::{exit, report, say, Source};
use std::path::Path;

pub fn run(source: &Source, output: Option<&str>, strip: bool) -> i32 {
    if source.is_bytecode() {
        report(&format!("`{}` is already bytecode; `mdlc disasm` shows it", source.name));
        return exit::USAGE;
    }
    let verified = match super::check_params(source, &[]).and_then(|()| source.verified()) {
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
    let bytes = mdlc::bc::encode::encode(verified.program(), strip);
    if let Err(e) = std::fs::write(&out, &bytes) {
        report(&format!("cannot write `{out}`: {e}"));
        return exit::USAGE;
    }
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
    exit::OK
}
