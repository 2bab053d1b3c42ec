//! Writes a [`Program`] as a `.mdlb` file (format version [`VERSION`], laid out byte by byte in
//! docs/bytecode.md; `load` reads it back). Little-endian throughout; the same program always
//! gives the same bytes.

use super::op::Op;
use super::program::{Control, Input, PhaseKind, Program};
use crate::ir::Repeat;

pub const MAGIC: [u8; 4] = *b"MDLB";

/// The format version this module writes and `load` reads (and versions 1, which lacks the step
/// timeout, and 2, which lacks the repeat count). Any change to the bytes a program encodes to is a new version (docs/bytecode.md,
/// "Versioning").
pub const VERSION: u16 = 3;

/// The oldest format version `load` reads.
pub const OLDEST_VERSION: u16 = 1;

/// Header flag: the file has a span table (section `spans`).
pub const FLAG_SPANS: u16 = 1;
/// Header flag: the program's joint control is FCP's step rule (`Control::FcpStep`), not the PID.
/// A file without it is a PID program, as every file was before the flag existed.
pub const FLAG_FCP_STEP: u16 = 2;

/// The repeat count as version 3 stores it: 0 none given, `u32::MAX` forever, else the count
/// (a count of `u32::MAX` runs are forever in any case).
pub fn repeat_code(repeat: Option<Repeat>) -> u32 {
    match repeat {
        None => 0,
        Some(Repeat::Forever) => u32::MAX,
        Some(Repeat::Times(n)) => n.min(u32::MAX - 1),
    }
}

/// Header: magic (4), version (2), flags (2), section count (2).
pub const HEADER_LEN: usize = 10;
/// A section table entry: id (2), offset (4), length (4).
pub const SECTION_ENTRY_LEN: usize = 10;
/// One instruction: opcode (1), function id (1), seven operands (2 each).
pub const OP_LEN: usize = 16;
pub const OPERANDS: usize = 7;

/// The sections of versions 1 and 2, by id (1-based: section `i` has id `i + 1`), in file order.
/// `spans` is present exactly when the header has [`FLAG_SPANS`].
pub const SECTIONS: [&str; 10] = ["strings", "robot", "joints", "sensors", "params", "inputs", "consts", "code", "phases", "spans"];

/// The `.mdlb` bytes of `p`.
pub fn encode(p: &Program) -> Vec<u8> {
    let mut strings = Vec::new();
    let mut string = |s: &str| {
        strings.push(s.to_string());
        (strings.len() - 1) as u32
    };
    let robot_name = string(&p.robot);
    let joint_names: Vec<u32> = p.joints.iter().map(|j| string(&j.name)).collect();
    let sensor_names: Vec<u32> = p.sensors.iter().map(|s| string(s)).collect();
    let param_names: Vec<u32> = p.params.iter().map(|(n, _)| string(n)).collect();

    let mut sections: Vec<Vec<u8>> = Vec::new();

    let mut w = Vec::new();
    put_len(&mut w, strings.len());
    for s in &strings {
        put_len(&mut w, s.len());
        w.extend_from_slice(s.as_bytes());
    }
    sections.push(w);

    let mut w = Vec::new();
    put_u32(&mut w, robot_name);
    for g in p.default_gains {
        put_f64(&mut w, g);
    }
    put_f64(&mut w, p.step_timeout);
    put_u32(&mut w, repeat_code(p.repeat));
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, p.joints.len());
    for (j, &name) in p.joints.iter().zip(&joint_names) {
        put_u32(&mut w, name);
        put_f64(&mut w, j.min);
        put_f64(&mut w, j.max);
        put_f64(&mut w, j.max_speed);
    }
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, sensor_names.len());
    for name in sensor_names {
        put_u32(&mut w, name);
    }
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, p.params.len());
    for ((_, value), name) in p.params.iter().zip(param_names) {
        put_u32(&mut w, name);
        put_f64(&mut w, *value);
    }
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, p.inputs.len());
    for input in &p.inputs {
        let (kind, index) = match *input {
            Input::Sensor(i) => (0, i),
            Input::Joint(i) => (1, i),
            Input::StartAngle(i) => (2, i),
            Input::Param(i) => (3, i),
        };
        w.push(kind);
        put_u16(&mut w, index);
    }
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, p.consts.len());
    for &c in &p.consts {
        put_f64(&mut w, c);
    }
    sections.push(w);

    let mut w = Vec::new();
    put_u16(&mut w, p.registers);
    put_len(&mut w, p.code.len());
    for op in &p.code {
        let (opcode, func, operands) = record(op);
        w.push(opcode);
        w.push(func);
        for x in operands {
            put_u16(&mut w, x);
        }
    }
    sections.push(w);

    let mut w = Vec::new();
    put_len(&mut w, p.phases.len());
    for ph in &p.phases {
        let (kind, hold) = match ph.kind {
            PhaseKind::Slot { hold } => (0, hold),
            PhaseKind::Steps => (1, false),
            PhaseKind::Wait => (2, false),
            PhaseKind::Periodic => (3, false),
        };
        w.push(kind);
        w.push(u8::from(hold) | u8::from(ph.substeps.is_some()) << 1);
        put_u16(&mut w, ph.duration);
        put_u16(&mut w, ph.substeps.unwrap_or(0));
        for x in [ph.init.start, ph.init.end, ph.tick.start, ph.tick.end] {
            put_u32(&mut w, x);
        }
    }
    sections.push(w);

    if !p.spans.is_empty() {
        let mut w = Vec::new();
        put_len(&mut w, p.spans.len());
        for (pc, span) in &p.spans {
            put_u32(&mut w, *pc);
            put_u64(&mut w, span.start as u64);
            put_u64(&mut w, span.end as u64);
        }
        sections.push(w);
    }

    let mut out = Vec::new();
    out.extend_from_slice(&MAGIC);
    put_u16(&mut out, VERSION);
    let spans = if p.spans.is_empty() { 0 } else { FLAG_SPANS };
    let control = match p.control {
        Control::Pid => 0,
        Control::FcpStep => FLAG_FCP_STEP,
    };
    put_u16(&mut out, spans | control);
    put_u16(&mut out, sections.len() as u16);
    let mut offset = HEADER_LEN + SECTION_ENTRY_LEN * sections.len();
    for (i, s) in sections.iter().enumerate() {
        put_u16(&mut out, i as u16 + 1);
        put_len(&mut out, offset);
        put_len(&mut out, s.len());
        offset += s.len();
    }
    for s in &sections {
        out.extend_from_slice(s);
    }
    let crc = crc32(&out);
    put_u32(&mut out, crc);
    out
}

/// An instruction's record: opcode, function id (0 unless `Call1`/`Call2`), operands in the
/// order of the variant's fields, unused ones 0. Opcode 0 is not an instruction, so a zeroed
/// record never decodes.
pub(crate) fn record(op: &Op) -> (u8, u8, [u16; OPERANDS]) {
    let pad = |x: &[u16]| {
        let mut a = [0; OPERANDS];
        a[..x.len()].copy_from_slice(x);
        a
    };
    match *op {
        Op::Mov { dst, a } => (1, 0, pad(&[dst, a])),
        Op::Neg { dst, a } => (2, 0, pad(&[dst, a])),
        Op::Add { dst, a, b } => (3, 0, pad(&[dst, a, b])),
        Op::Sub { dst, a, b } => (4, 0, pad(&[dst, a, b])),
        Op::Mul { dst, a, b } => (5, 0, pad(&[dst, a, b])),
        Op::Div { dst, a, b } => (6, 0, pad(&[dst, a, b])),
        Op::Pow { dst, a, b } => (7, 0, pad(&[dst, a, b])),
        Op::Call1 { f, dst, a } => (8, f as u8, pad(&[dst, a])),
        Op::Call2 { f, dst, a, b } => (9, f as u8, pad(&[dst, a, b])),
        Op::Clamp { dst, x, lo, hi } => (10, 0, pad(&[dst, x, lo, hi])),
        Op::FourierTerm { pos, vel, amp, omega, phase, offset } => (11, 0, pad(&[pos, vel, amp, omega, phase, offset])),
        Op::SineInterp { pos, vel, from, to, phasei, phasef, duration } => (12, 0, [pos, vel, from, to, phasei, phasef, duration]),
        Op::LinearInterp { pos, vel, from, to, duration } => (13, 0, pad(&[pos, vel, from, to, duration])),
        Op::Emit { joint, pos, vel, kp, ki, kd } => (14, 0, pad(&[joint, pos, vel, kp, ki, kd])),
        Op::Step { joint, from, to, tol, gain } => (15, 0, pad(&[joint, from, to, tol, gain])),
        Op::Odw { leg, out, args, geom } => (16, 0, pad(&[leg, out, args, geom])),
    }
}

fn put_u16(w: &mut Vec<u8>, x: u16) {
    w.extend_from_slice(&x.to_le_bytes());
}

fn put_u32(w: &mut Vec<u8>, x: u32) {
    w.extend_from_slice(&x.to_le_bytes());
}

/// A count, length or offset; a program too large for u32 cannot be written in version 1.
fn put_len(w: &mut Vec<u8>, x: usize) {
    put_u32(w, x as u32);
}

fn put_u64(w: &mut Vec<u8>, x: u64) {
    w.extend_from_slice(&x.to_le_bytes());
}

fn put_f64(w: &mut Vec<u8>, x: f64) {
    put_u64(w, x.to_bits());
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
    fn every_record_has_a_distinct_nonzero_opcode() {
        use crate::bc::op::{Func1, Func2};
        let ops = [
            Op::Mov { dst: 0, a: 0 },
            Op::Neg { dst: 0, a: 0 },
            Op::Add { dst: 0, a: 0, b: 0 },
            Op::Sub { dst: 0, a: 0, b: 0 },
            Op::Mul { dst: 0, a: 0, b: 0 },
            Op::Div { dst: 0, a: 0, b: 0 },
            Op::Pow { dst: 0, a: 0, b: 0 },
            Op::Call1 { f: Func1::Sin, dst: 0, a: 0 },
            Op::Call2 { f: Func2::Atan2, dst: 0, a: 0, b: 0 },
            Op::Clamp { dst: 0, x: 0, lo: 0, hi: 0 },
            Op::FourierTerm { pos: 0, vel: 0, amp: 0, omega: 0, phase: 0, offset: 0 },
            Op::SineInterp { pos: 0, vel: 0, from: 0, to: 0, phasei: 0, phasef: 0, duration: 0 },
            Op::LinearInterp { pos: 0, vel: 0, from: 0, to: 0, duration: 0 },
            Op::Emit { joint: 0, pos: 0, vel: 0, kp: 0, ki: 0, kd: 0 },
            Op::Step { joint: 0, from: 0, to: 0, tol: 0, gain: 0 },
            Op::Odw { leg: 0, out: 0, args: 0, geom: 0 },
        ];
        let codes: Vec<u8> = ops.iter().map(|op| record(op).0).collect();
        assert_eq!(codes, (1..=16).collect::<Vec<u8>>());
    }

    #[test]
    fn operands_keep_the_order_of_the_fields() {
        let op = Op::SineInterp { pos: 1, vel: 2, from: 3, to: 4, phasei: 5, phasef: 6, duration: 7 };
        assert_eq!(record(&op), (12, 0, [1, 2, 3, 4, 5, 6, 7]));
        let op = Op::Call2 { f: crate::bc::op::Func2::Max, dst: 9, a: 8, b: 7 };
        assert_eq!(record(&op), (9, 2, [9, 8, 7, 0, 0, 0, 0]));
    }
}
