//! Writes a [`Program`] as a `.mdlb` file (format version [`VERSION`], laid out byte by byte in
//! docs/bytecode.md; `load` reads it back): a short header that names the robot and the digest
//! of its joint table, then the body, compact (LEB128 integers, instructions as an opcode byte
//! and operand deltas, numbers in their shortest exact form) and DEFLATE-compressed, then a
//! CRC-32. The same program always gives the same bytes.

use super::op::{Op, INSTRUCTIONS, MAX_OPERANDS};
use super::program::{Control, Input, PhaseKind, Program};
use super::wire::{put_int, put_number, put_uint};
use crate::ir::Repeat;

pub const MAGIC: [u8; 4] = *b"MDLB";

/// The format version this module writes and the only one `load` reads. Any change to the
/// bytes a program encodes to is a new version (docs/bytecode.md, "Versioning").
pub const VERSION: u16 = 4;

/// Header flag: the body ends with the source table (pc → span); `mdlc build --strip` leaves
/// it out.
pub const FLAG_SOURCES: u16 = 1;
/// Header flag: the program's joint control is FCP's step rule (`Control::FcpStep`), not the PID.
pub const FLAG_FCP_STEP: u16 = 2;

/// The fixed start of the header: magic (4), version (2), flags (2); the robot's name, its
/// digest (8) and the body's length (4) follow.
pub const HEADER_LEN: usize = 8;

/// The DEFLATE level mdlc writes with (any level reads).
const LEVEL: u8 = 9;

/// The repeat count as the body stores it: 0 none given, 1 forever, n + 2 that many times.
fn repeat_code(repeat: Option<Repeat>) -> u64 {
    match repeat {
        None => 0,
        Some(Repeat::Forever) => 1,
        Some(Repeat::Times(n)) => u64::from(n) + 2,
    }
}

/// The `.mdlb` bytes of `p`, with its source table unless `strip`.
pub fn encode(p: &Program, strip: bool) -> Vec<u8> {
    let sources = if strip || p.spans.is_empty() { 0 } else { FLAG_SOURCES };
    let control = match p.control {
        Control::Pid => 0,
        Control::FcpStep => FLAG_FCP_STEP,
    };
    seal(sources | control, &p.robot, p.digest(), &body(p, strip))
}

/// A file of these header fields and this (uncompressed) body: the header, the compressed body
/// and the checksum. `encode` writes every file through it; tests and the fuzz target use it to
/// make files of bodies of their own.
pub fn seal(flags: u16, robot: &str, digest: u64, body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 + body.len() / 2);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&flags.to_le_bytes());
    put_uint(&mut out, robot.len() as u64);
    out.extend_from_slice(robot.as_bytes());
    out.extend_from_slice(&digest.to_le_bytes());
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    out.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(body, LEVEL));
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// The body before compression, in the order docs/bytecode.md gives.
fn body(p: &Program, strip: bool) -> Vec<u8> {
    let mut w = Vec::new();
    for g in p.default_gains {
        put_number(&mut w, g);
    }
    put_number(&mut w, p.step_timeout);
    put_uint(&mut w, repeat_code(p.repeat));

    put_uint(&mut w, p.params.len() as u64);
    for (name, value) in &p.params {
        put_uint(&mut w, name.len() as u64);
        w.extend_from_slice(name.as_bytes());
        put_number(&mut w, *value);
    }

    put_uint(&mut w, p.inputs.len() as u64);
    for input in &p.inputs {
        let (kind, index) = match *input {
            Input::Sensor(i) => (0, i),
            Input::Joint(i) => (1, i),
            Input::StartAngle(i) => (2, i),
            Input::Param(i) => (3, i),
        };
        put_uint(&mut w, u64::from(index) << 2 | kind);
    }

    put_uint(&mut w, p.consts.len() as u64);
    for &c in &p.consts {
        put_number(&mut w, c);
    }

    put_uint(&mut w, p.registers.into());
    put_uint(&mut w, p.code.len() as u64);
    let mut last = [[0u16; MAX_OPERANDS]; INSTRUCTIONS.len()];
    for op in &p.code {
        code(&mut w, op, &mut last);
    }

    put_uint(&mut w, p.phases.len() as u64);
    let mut cursor = 0;
    for ph in &p.phases {
        let (kind, hold) = match ph.kind {
            PhaseKind::Slot { hold } => (0, hold),
            PhaseKind::Steps => (1, false),
            PhaseKind::Wait => (2, false),
            PhaseKind::Periodic => (3, false),
        };
        w.push(kind | u8::from(hold) << 2 | u8::from(ph.substeps.is_some()) << 3);
        put_uint(&mut w, ph.duration.into());
        if let Some(n) = ph.substeps {
            put_uint(&mut w, n.into());
        }
        for (block, from) in [(&ph.init, cursor), (&ph.tick, ph.init.end)] {
            put_int(&mut w, i64::from(block.start) - i64::from(from));
            put_int(&mut w, i64::from(block.end) - i64::from(block.start));
        }
        cursor = ph.tick.end;
    }

    if !strip && !p.spans.is_empty() {
        put_uint(&mut w, p.spans.len() as u64);
        let (mut next, mut end) = (0, 0);
        for (pc, span) in &p.spans {
            put_int(&mut w, i64::from(*pc) - next);
            put_int(&mut w, span.start as i64 - end);
            put_int(&mut w, span.end as i64 - span.start as i64);
            (next, end) = (i64::from(*pc) + 1, span.end as i64);
        }
    }
    w
}

/// One instruction: its opcode, then each operand as the zigzag difference from the same
/// operand of the last instruction with that opcode (0 before the first), so that the
/// registers of a run of similar instructions are mostly 0s and small steps.
fn code(w: &mut Vec<u8>, op: &Op, last: &mut [[u16; MAX_OPERANDS]]) {
    let opcode = op.opcode();
    w.push(opcode);
    let (x, n) = op.operands();
    let prev = &mut last[opcode as usize - 1];
    for k in 0..n {
        put_int(w, i64::from(x[k]) - i64::from(prev[k]));
        prev[k] = x[k];
    }
}

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF),
/// the checksum the file ends with.
pub fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    };
    !bytes.iter().fold(!0u32, |c, &b| TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_ieee_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"The quick brown fox jumps over the lazy dog"), 0x414F_A339);
    }

    #[test]
    fn an_instruction_is_its_opcode_and_operand_deltas() {
        let mut last = [[0u16; MAX_OPERANDS]; INSTRUCTIONS.len()];
        let mut w = Vec::new();
        code(&mut w, &Op::LinearInterp { pos: 24, vel: 25, from: 1, to: 10, duration: 9 }, &mut last);
        code(&mut w, &Op::Mov { dst: 30, a: 2 }, &mut last);
        code(&mut w, &Op::LinearInterp { pos: 26, vel: 27, from: 2, to: 10, duration: 9 }, &mut last);
        assert_eq!(w, [13, 48, 50, 2, 20, 18, 1, 60, 4, 13, 4, 4, 2, 0, 0]);
    }
}
