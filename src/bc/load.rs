//! Reads a `.mdlb` file back into a program and verifies it; the only way to make a
//! [`Verified`]. Any input, however damaged or hostile, gives a [`LoadError`] that says what is
//! wrong and where (a file offset, a pc or a phase), never a panic, and allocates no more than a
//! small multiple of the file's size. The rules are listed in docs/bytecode.md, "The verifier".

use super::encode::{crc32, record, FLAG_FCP_STEP, FLAG_SPANS, HEADER_LEN, MAGIC, OLDEST_VERSION, OPERANDS, OP_LEN, SECTIONS, SECTION_ENTRY_LEN, VERSION};
use super::op::{block, Func1, Func2, Op, Reg, ODW_ARGS, ODW_GEOM, ODW_OUT};
use super::program::{Control, Input, JointInfo, Phase, PhaseKind, Program, Verified};
use crate::span::Span;
use std::fmt;

/// Why a file or a program was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The file does not start with `MDLB`.
    BadMagic {
        found: Vec<u8>,
    },
    UnsupportedVersion {
        found: u16,
    },
    ChecksumMismatch {
        stored: u32,
        computed: u32,
    },
    UnknownFlags {
        flags: u16,
    },
    /// The section table does not describe the format's sections back to back.
    SectionTable {
        offset: usize,
        message: String,
    },
    /// A read needs `needed` bytes at `offset` but the section (or file) has only `available`.
    Truncated {
        section: &'static str,
        offset: usize,
        needed: usize,
        available: usize,
    },
    /// The section's records end at `offset`, `extra` bytes before the section does.
    Overlong {
        section: &'static str,
        offset: usize,
        extra: usize,
    },
    /// A count whose records cannot fit in what is left of the section.
    Count {
        section: &'static str,
        offset: usize,
        count: u32,
        record: usize,
        available: usize,
    },
    InvalidUtf8 {
        offset: usize,
        index: usize,
    },
    /// A name refers to a string that does not exist or that another name already uses.
    StringIndex {
        section: &'static str,
        offset: usize,
        index: u32,
        message: &'static str,
    },
    /// A field that must be one of a few values (or zero) is not.
    BadField {
        section: &'static str,
        offset: usize,
        what: &'static str,
        value: u64,
    },
    UnknownOpcode {
        pc: usize,
        offset: usize,
        opcode: u8,
    },
    UnknownFunction {
        pc: usize,
        offset: usize,
        id: u8,
    },

    NonFinite {
        what: String,
        value: f64,
    },
    JointRange {
        joint: String,
        min: f64,
        max: f64,
    },
    MaxSpeed {
        joint: String,
        max_speed: f64,
    },
    /// The step timeout is not a positive, finite number of seconds.
    StepTimeout {
        value: f64,
    },
    TooFewRegisters {
        registers: u16,
        needed: usize,
    },
    InputIndex {
        input: usize,
        kind: &'static str,
        index: u16,
        count: usize,
    },
    RegisterOutOfRange {
        pc: usize,
        reg: Reg,
        registers: u16,
    },
    /// An instruction writes `r0`, an input or a constant.
    WritesReserved {
        pc: usize,
        reg: Reg,
        first_temp: usize,
    },
    JointIndex {
        pc: usize,
        joint: u16,
        joints: usize,
    },
    /// The leg operand of `odw` is not 0–3.
    OdwLeg {
        pc: usize,
        leg: u16,
    },
    /// `Emit`/`Step` in an init block, or `Step` outside a step phase.
    Misplaced {
        pc: usize,
        phase: usize,
        message: &'static str,
    },
    /// A block's code range is backwards or beyond the code.
    PhaseRange {
        phase: usize,
        block: &'static str,
        start: u32,
        end: u32,
        code: usize,
    },
    PhaseOverlap {
        phase: usize,
        block: &'static str,
        other_phase: usize,
        other_block: &'static str,
    },
    PhaseRegister {
        phase: usize,
        what: &'static str,
        reg: Reg,
        registers: u16,
    },
    /// A temporary the engine reads after the init block that the init block does not write.
    PhaseRegisterUnwritten {
        phase: usize,
        what: &'static str,
        reg: Reg,
    },
    /// A step phase without a sub-step register, or another phase with one.
    Substeps {
        phase: usize,
        kind: PhaseKind,
    },
    Uninitialized {
        pc: usize,
        reg: Reg,
        phase: usize,
        block: &'static str,
    },
    SpanPc {
        index: usize,
        pc: u32,
        code: usize,
    },
    SpanOrder {
        index: usize,
        pc: u32,
        previous: u32,
    },
    SpanReversed {
        index: usize,
        start: usize,
        end: usize,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use LoadError::*;
        match self {
            BadMagic { found } => write!(f, "not a .mdlb file: it starts with {} instead of `MDLB`", hex(found)),
            UnsupportedVersion { found } => write!(
                f,
                "format version {found} is not supported: this mdlc reads versions {OLDEST_VERSION} to {VERSION}; rebuild the file from its source with `mdlc build`"
            ),
            ChecksumMismatch { stored, computed } => write!(
                f,
                "checksum mismatch: the file says {stored:#010x} but its contents give {computed:#010x} (the file is damaged)"
            ),
            UnknownFlags { flags } => write!(f, "unknown header flags {flags:#06x} at offset 6 (bit 0 is the span table; version 2 adds bit 1, FCP's step control)"),
            SectionTable { offset, message } => write!(f, "bad section table at offset {offset}: {message}"),
            Truncated { section, offset, needed, available } => write!(
                f,
                "`{section}` is truncated at offset {offset}: {needed} bytes needed, {available} left"
            ),
            Overlong { section, offset, extra } => {
                write!(f, "`{section}` has {extra} bytes after its last record, at offset {offset}")
            }
            Count { section, offset, count, record, available } => write!(
                f,
                "`{section}` at offset {offset} counts {count} records of at least {record} bytes, but only {available} bytes follow"
            ),
            InvalidUtf8 { offset, index } => write!(f, "string {index} at offset {offset} is not valid UTF-8"),
            StringIndex { section, offset, index, message } => {
                write!(f, "`{section}` at offset {offset} names string {index}, which {message}")
            }
            BadField { section, offset, what, value } => write!(f, "`{section}` at offset {offset}: invalid {what} {value}"),
            UnknownOpcode { pc, offset, opcode } => write!(f, "unknown opcode {opcode} at pc {pc} (offset {offset})"),
            UnknownFunction { pc, offset, id } => write!(f, "unknown function id {id} at pc {pc} (offset {offset})"),
            NonFinite { what, value } => write!(f, "{what} is {value}, not a finite number"),
            JointRange { joint, min, max } => write!(f, "joint `{joint}` has its minimum {min}° above its maximum {max}°"),
            MaxSpeed { joint, max_speed } => write!(f, "joint `{joint}` has maximum speed {max_speed}°/s; it must be positive"),
            StepTimeout { value } => write!(f, "the step timeout is {value} s; it must be a positive, finite number of seconds"),
            TooFewRegisters { registers, needed } => write!(
                f,
                "the program declares {registers} registers, fewer than the {needed} that time, inputs and constants take"
            ),
            InputIndex { input, kind, index, count } => {
                write!(f, "input {input} reads {kind} {index}, but the program has {count}")
            }
            RegisterOutOfRange { pc, reg, registers } => {
                write!(f, "pc {pc} uses register r{reg}, but the program has {registers} registers")
            }
            WritesReserved { pc, reg, first_temp } => write!(
                f,
                "pc {pc} writes r{reg}, which holds time, an input or a constant (temporaries start at r{first_temp})"
            ),
            JointIndex { pc, joint, joints } => write!(f, "pc {pc} commands joint {joint}, but the program has {joints} joints"),
            OdwLeg { pc, leg } => write!(f, "pc {pc}: the leg of `odw` is 0 to 3 (bit 0 the side, bit 1 trailing), not {leg}"),
            Misplaced { pc, phase, message } => write!(f, "pc {pc} in phase {phase}: {message}"),
            PhaseRange { phase, block, start, end, code } => write!(
                f,
                "phase {phase} has {block} block {start}..{end}, which is {} the {code} instructions",
                if start > end { "backwards, against" } else { "beyond" }
            ),
            PhaseOverlap { phase, block, other_phase, other_block } => write!(
                f,
                "the {block} block of phase {phase} overlaps the {other_block} block of phase {other_phase}"
            ),
            PhaseRegister { phase, what, reg, registers } => {
                write!(f, "phase {phase} reads its {what} from r{reg}, but the program has {registers} registers")
            }
            PhaseRegisterUnwritten { phase, what, reg } => {
                write!(f, "phase {phase} reads its {what} from r{reg}, which its init block does not write")
            }
            Substeps { phase, kind } => match kind {
                PhaseKind::Steps => write!(f, "step phase {phase} has no sub-step register"),
                _ => write!(f, "phase {phase} has a sub-step register but is not a step phase"),
            },
            Uninitialized { pc, reg, phase, block } => {
                write!(f, "pc {pc} in the {block} block of phase {phase} reads r{reg} before anything writes it")
            }
            SpanPc { index, pc, code } => write!(f, "span {index} is for pc {pc}, but the program has {code} instructions"),
            SpanOrder { index, pc, previous } => {
                write!(f, "span {index} is for pc {pc}, not after the previous span's pc {previous}")
            }
            SpanReversed { index, start, end } => write!(f, "span {index} runs backwards, from {start} to {end}"),
        }
    }
}

impl std::error::Error for LoadError {}

fn hex(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "nothing (the file is empty)".into();
    }
    let parts: Vec<String> = bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!("bytes `{}`", parts.join(" "))
}

/// Reads and verifies a `.mdlb` file.
pub fn load(bytes: &[u8]) -> Result<Verified, LoadError> {
    verify(parse(bytes)?)
}

/// Checks every rule of docs/bytecode.md ("The verifier") on a program, however it was made.
pub fn verify(p: Program) -> Result<Verified, LoadError> {
    check(&p)?;
    Ok(Verified::checked(p))
}

/// Reads fields from `bytes[pos..end]`; offsets in errors are offsets into the file.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
    section: &'static str,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], LoadError> {
        let available = self.end - self.pos;
        if n > available {
            return Err(LoadError::Truncated { section: self.section, offset: self.pos, needed: n, available });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], LoadError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn u8(&mut self) -> Result<u8, LoadError> {
        Ok(self.array::<1>()?[0])
    }

    fn u16(&mut self) -> Result<u16, LoadError> {
        Ok(u16::from_le_bytes(self.array()?))
    }

    fn u32(&mut self) -> Result<u32, LoadError> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn u64(&mut self) -> Result<u64, LoadError> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    fn f64(&mut self) -> Result<f64, LoadError> {
        Ok(f64::from_bits(self.u64()?))
    }

    fn usize64(&mut self) -> Result<usize, LoadError> {
        let offset = self.pos;
        let x = self.u64()?;
        usize::try_from(x).map_err(|_| self.bad(offset, "span offset", x))
    }

    /// A record count, checked against the bytes left (each record takes at least `record`).
    fn count(&mut self, record: usize) -> Result<usize, LoadError> {
        let offset = self.pos;
        let count = self.u32()?;
        let available = self.end - self.pos;
        if (count as u64).saturating_mul(record as u64) > available as u64 {
            return Err(LoadError::Count { section: self.section, offset, count, record, available });
        }
        Ok(count as usize)
    }

    fn bad(&self, offset: usize, what: &'static str, value: u64) -> LoadError {
        LoadError::BadField { section: self.section, offset, what, value }
    }

    fn finish(self) -> Result<(), LoadError> {
        if self.pos != self.end {
            return Err(LoadError::Overlong { section: self.section, offset: self.pos, extra: self.end - self.pos });
        }
        Ok(())
    }
}

/// The string pool; each string is moved out by the one name that uses it, so a file cannot
/// multiply its size by naming one long string many times.
struct Strings(Vec<Option<String>>);

impl Strings {
    fn name(&mut self, r: &mut Reader) -> Result<String, LoadError> {
        let offset = r.pos;
        let index = r.u32()?;
        let err = |message| LoadError::StringIndex { section: r.section, offset, index, message };
        match self.0.get_mut(index as usize) {
            None => Err(err("does not exist")),
            Some(slot) => slot.take().ok_or_else(|| err("another name already uses")),
        }
    }
}

fn parse(bytes: &[u8]) -> Result<Program, LoadError> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(LoadError::BadMagic { found: bytes[..bytes.len().min(MAGIC.len())].to_vec() });
    }
    let mut r = Reader { bytes, pos: MAGIC.len(), end: bytes.len(), section: "header" };
    let version = r.u16()?;
    if !(OLDEST_VERSION..=VERSION).contains(&version) {
        return Err(LoadError::UnsupportedVersion { found: version });
    }
    if bytes.len() < HEADER_LEN + 4 {
        return Err(LoadError::Truncated { section: "header", offset: 0, needed: HEADER_LEN + 4, available: bytes.len() });
    }
    let body = bytes.len() - 4;
    let mut stored = [0; 4];
    stored.copy_from_slice(&bytes[body..]);
    let (stored, computed) = (u32::from_le_bytes(stored), crc32(&bytes[..body]));
    if stored != computed {
        return Err(LoadError::ChecksumMismatch { stored, computed });
    }
    r.end = body;
    let flags = r.u16()?;
    // Version 1 knows only the span table; version 2 adds FCP's step control.
    let known = if version >= 2 { FLAG_SPANS | FLAG_FCP_STEP } else { FLAG_SPANS };
    if flags & !known != 0 {
        return Err(LoadError::UnknownFlags { flags });
    }
    let has_spans = flags & FLAG_SPANS != 0;
    let control = if flags & FLAG_FCP_STEP != 0 { Control::FcpStep } else { Control::Pid };
    let expected = if has_spans { SECTIONS.len() } else { SECTIONS.len() - 1 };
    let count_at = r.pos;
    let count = r.u16()? as usize;
    if count != expected {
        let message = format!("{count} sections, but a file {} a span table has {expected}", if has_spans { "with" } else { "without" });
        return Err(LoadError::SectionTable { offset: count_at, message });
    }

    r.section = "section table";
    let mut next = HEADER_LEN + SECTION_ENTRY_LEN * count;
    let mut ranges = Vec::with_capacity(count);
    for (i, name) in SECTIONS[..count].iter().enumerate() {
        let at = r.pos;
        let (id, offset, len) = (r.u16()?, r.u32()? as usize, r.u32()? as usize);
        let message = if id as usize != i + 1 {
            Some(format!("entry {i} has id {id}, expected {} (`{name}`)", i + 1))
        } else if offset != next {
            Some(format!("section `{name}` starts at {offset}, expected {next} (right after the previous one)"))
        } else {
            None
        };
        if let Some(message) = message {
            return Err(LoadError::SectionTable { offset: at, message });
        }
        if len > body - offset.min(body) {
            return Err(LoadError::Truncated { section: name, offset, needed: len, available: body - offset.min(body) });
        }
        ranges.push((name, offset, offset + len));
        next = offset + len;
    }
    if next != body {
        let message = format!("{} bytes between the last section and the checksum", body.saturating_sub(next));
        return Err(LoadError::SectionTable { offset: next, message });
    }

    let mut sections = ranges.into_iter().map(|(name, pos, end)| Reader { bytes, pos, end, section: name });
    let mut next_section = || sections.next().expect("the table has every section");

    let mut r = next_section();
    let n = r.count(4)?;
    let mut pool = Vec::with_capacity(n);
    for index in 0..n {
        let len = r.u32()? as usize;
        let offset = r.pos;
        let s = std::str::from_utf8(r.take(len)?).map_err(|_| LoadError::InvalidUtf8 { offset, index })?;
        pool.push(Some(s.to_string()));
    }
    r.finish()?;
    let mut strings = Strings(pool);

    let mut r = next_section();
    let robot = strings.name(&mut r)?;
    let default_gains = [r.f64()?, r.f64()?, r.f64()?];
    // Version 1 has no step timeout: its engine always used 2 s.
    let step_timeout = if version >= 2 { r.f64()? } else { crate::ir::DEFAULT_STEP_TIMEOUT };
    // Version 3 adds the repeat count (0: none given).
    let repeat = if version >= 3 {
        match r.u32()? {
            0 => None,
            u32::MAX => Some(crate::ir::Repeat::Forever),
            n => Some(crate::ir::Repeat::Times(n)),
        }
    } else {
        None
    };
    r.finish()?;

    let mut r = next_section();
    let n = r.count(28)?;
    let mut joints = Vec::with_capacity(n);
    for _ in 0..n {
        let name = strings.name(&mut r)?;
        joints.push(JointInfo { name, min: r.f64()?, max: r.f64()?, max_speed: r.f64()? });
    }
    r.finish()?;

    let mut r = next_section();
    let n = r.count(4)?;
    let mut sensors = Vec::with_capacity(n);
    for _ in 0..n {
        sensors.push(strings.name(&mut r)?);
    }
    r.finish()?;

    let mut r = next_section();
    let n = r.count(12)?;
    let mut params = Vec::with_capacity(n);
    for _ in 0..n {
        params.push((strings.name(&mut r)?, r.f64()?));
    }
    r.finish()?;

    let mut r = next_section();
    let n = r.count(3)?;
    let mut inputs = Vec::with_capacity(n);
    for _ in 0..n {
        let at = r.pos;
        let (kind, index) = (r.u8()?, r.u16()?);
        inputs.push(match kind {
            0 => Input::Sensor(index),
            1 => Input::Joint(index),
            2 => Input::StartAngle(index),
            3 => Input::Param(index),
            _ => return Err(r.bad(at, "input kind", kind.into())),
        });
    }
    r.finish()?;

    let mut r = next_section();
    let n = r.count(8)?;
    let mut consts = Vec::with_capacity(n);
    for _ in 0..n {
        consts.push(r.f64()?);
    }
    r.finish()?;

    let mut r = next_section();
    let registers = r.u16()?;
    let n = r.count(OP_LEN)?;
    let mut code = Vec::with_capacity(n);
    for pc in 0..n {
        let offset = r.pos;
        let (opcode, func) = (r.u8()?, r.u8()?);
        let mut x = [0; OPERANDS];
        for v in &mut x {
            *v = r.u16()?;
        }
        // Version 3 adds `odw`.
        if opcode == 16 && version < 3 {
            return Err(LoadError::UnknownOpcode { pc, offset, opcode });
        }
        let op = decode(opcode, func, x).map_err(|e| match e {
            Bad::Opcode => LoadError::UnknownOpcode { pc, offset, opcode },
            Bad::Function => LoadError::UnknownFunction { pc, offset, id: func },
        })?;
        let (_, f, canonical) = record(&op);
        if f != func {
            return Err(r.bad(offset + 1, "function byte (must be 0 for this opcode)", func.into()));
        }
        if let Some(i) = (0..OPERANDS).find(|&i| canonical[i] != x[i]) {
            return Err(r.bad(offset + 2 + 2 * i, "unused operand (must be 0)", x[i].into()));
        }
        code.push(op);
    }
    r.finish()?;

    let mut r = next_section();
    let n = r.count(22)?;
    let mut phases = Vec::with_capacity(n);
    for _ in 0..n {
        let at = r.pos;
        let (kind, flags) = (r.u8()?, r.u8()?);
        let kind = match kind {
            0 => PhaseKind::Slot { hold: flags & 1 != 0 },
            1 => PhaseKind::Steps,
            2 => PhaseKind::Wait,
            3 => PhaseKind::Periodic,
            _ => return Err(r.bad(at, "phase kind", kind.into())),
        };
        let known = if matches!(kind, PhaseKind::Slot { .. }) { 0b11 } else { 0b10 };
        if flags & !known != 0 {
            return Err(r.bad(at + 1, "phase flags", flags.into()));
        }
        let duration = r.u16()?;
        let substeps_at = r.pos;
        let substeps = r.u16()?;
        let substeps = if flags & 0b10 != 0 {
            Some(substeps)
        } else if substeps != 0 {
            return Err(r.bad(substeps_at, "sub-step register of a phase without sub-steps (must be 0)", substeps.into()));
        } else {
            None
        };
        let init = r.u32()?..r.u32()?;
        let tick = r.u32()?..r.u32()?;
        phases.push(Phase { kind, init, tick, duration, substeps });
    }
    r.finish()?;

    let mut spans = Vec::new();
    if has_spans {
        let mut r = next_section();
        let n = r.count(20)?;
        spans.reserve_exact(n);
        for _ in 0..n {
            let pc = r.u32()?;
            spans.push((pc, Span { start: r.usize64()?, end: r.usize64()? }));
        }
        r.finish()?;
    }

    Ok(Program { robot, joints, sensors, params, default_gains, control, step_timeout, repeat, inputs, consts, registers, code, phases, spans })
}

enum Bad {
    Opcode,
    Function,
}

/// The inverse of `encode::record` (unused operands are checked by the caller).
fn decode(opcode: u8, func: u8, x: [u16; OPERANDS]) -> Result<Op, Bad> {
    let f1 = || Func1::ALL.get(func as usize).copied().ok_or(Bad::Function);
    let f2 = || Func2::ALL.get(func as usize).copied().ok_or(Bad::Function);
    Ok(match opcode {
        1 => Op::Mov { dst: x[0], a: x[1] },
        2 => Op::Neg { dst: x[0], a: x[1] },
        3 => Op::Add { dst: x[0], a: x[1], b: x[2] },
        4 => Op::Sub { dst: x[0], a: x[1], b: x[2] },
        5 => Op::Mul { dst: x[0], a: x[1], b: x[2] },
        6 => Op::Div { dst: x[0], a: x[1], b: x[2] },
        7 => Op::Pow { dst: x[0], a: x[1], b: x[2] },
        8 => Op::Call1 { f: f1()?, dst: x[0], a: x[1] },
        9 => Op::Call2 { f: f2()?, dst: x[0], a: x[1], b: x[2] },
        10 => Op::Clamp { dst: x[0], x: x[1], lo: x[2], hi: x[3] },
        11 => Op::FourierTerm { pos: x[0], vel: x[1], amp: x[2], omega: x[3], phase: x[4], offset: x[5] },
        12 => Op::SineInterp { pos: x[0], vel: x[1], from: x[2], to: x[3], phasei: x[4], phasef: x[5], duration: x[6] },
        13 => Op::LinearInterp { pos: x[0], vel: x[1], from: x[2], to: x[3], duration: x[4] },
        14 => Op::Emit { joint: x[0], pos: x[1], vel: x[2], kp: x[3], ki: x[4], kd: x[5] },
        15 => Op::Step { joint: x[0], from: x[1], to: x[2], tol: x[3], gain: x[4] },
        16 => Op::Odw { leg: x[0], out: x[1], args: x[2], geom: x[3] },
        _ => return Err(Bad::Opcode),
    })
}

/// The registers an instruction reads (in order, before it writes) and writes, and the joint it
/// commands.
fn access(op: &Op) -> (Vec<Reg>, Vec<Reg>, Option<u16>) {
    match *op {
        Op::Mov { dst, a } | Op::Neg { dst, a } | Op::Call1 { dst, a, .. } => (vec![a], vec![dst], None),
        Op::Add { dst, a, b } | Op::Sub { dst, a, b } | Op::Mul { dst, a, b } | Op::Div { dst, a, b } | Op::Pow { dst, a, b } | Op::Call2 { dst, a, b, .. } => {
            (vec![a, b], vec![dst], None)
        }
        Op::Clamp { dst, x, lo, hi } => (vec![x, lo, hi], vec![dst], None),
        Op::FourierTerm { pos, vel, amp, omega, phase, offset } => (vec![pos, vel, amp, omega, phase, offset], vec![pos, vel], None),
        Op::SineInterp { pos, vel, from, to, phasei, phasef, duration } => (vec![from, to, phasei, phasef, duration], vec![pos, vel], None),
        Op::LinearInterp { pos, vel, from, to, duration } => (vec![from, to, duration], vec![pos, vel], None),
        Op::Emit { joint, pos, vel, kp, ki, kd } => (vec![pos, vel, kp, ki, kd], vec![], Some(joint)),
        Op::Step { joint, from, to, tol, gain } => (vec![from, to, tol, gain], vec![], Some(joint)),
        Op::Odw { out, args, geom, .. } => (block(args, ODW_ARGS).chain(block(geom, ODW_GEOM)).collect(), block(out, ODW_OUT).collect(), None),
    }
}

fn finite(what: impl FnOnce() -> String, value: f64) -> Result<(), LoadError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LoadError::NonFinite { what: what(), value })
    }
}

fn check(p: &Program) -> Result<(), LoadError> {
    for j in &p.joints {
        finite(|| format!("the minimum of joint `{}`", j.name), j.min)?;
        finite(|| format!("the maximum of joint `{}`", j.name), j.max)?;
        finite(|| format!("the maximum speed of joint `{}`", j.name), j.max_speed)?;
        if j.min > j.max {
            return Err(LoadError::JointRange { joint: j.name.clone(), min: j.min, max: j.max });
        }
        if j.max_speed <= 0.0 {
            return Err(LoadError::MaxSpeed { joint: j.name.clone(), max_speed: j.max_speed });
        }
    }
    for (g, name) in p.default_gains.iter().zip(["kp", "ki", "kd"]) {
        finite(|| format!("the default gain {name}"), *g)?;
    }
    if !(p.step_timeout > 0.0 && p.step_timeout.is_finite()) {
        return Err(LoadError::StepTimeout { value: p.step_timeout });
    }
    for (name, v) in &p.params {
        finite(|| format!("parameter `{name}`"), *v)?;
    }
    for (i, c) in p.consts.iter().enumerate() {
        finite(|| format!("constant {i}"), *c)?;
    }

    let first_temp = p.first_temp();
    if (p.registers as usize) < first_temp {
        return Err(LoadError::TooFewRegisters { registers: p.registers, needed: first_temp });
    }
    for (input, x) in p.inputs.iter().enumerate() {
        let (kind, index, count) = match *x {
            Input::Sensor(i) => ("sensor", i, p.sensors.len()),
            Input::Joint(i) => ("joint", i, p.joints.len()),
            Input::StartAngle(i) => ("the start angle of joint", i, p.joints.len()),
            Input::Param(i) => ("parameter", i, p.params.len()),
        };
        if index as usize >= count {
            return Err(LoadError::InputIndex { input, kind, index, count });
        }
    }

    for (pc, op) in p.code.iter().enumerate() {
        let (reads, writes, joint) = access(op);
        if let Some(&reg) = reads.iter().chain(&writes).find(|&&r| r >= p.registers) {
            return Err(LoadError::RegisterOutOfRange { pc, reg, registers: p.registers });
        }
        if let Some(&reg) = writes.iter().find(|&&r| (r as usize) < first_temp) {
            return Err(LoadError::WritesReserved { pc, reg, first_temp });
        }
        if let Some(joint) = joint.filter(|&j| j as usize >= p.joints.len()) {
            return Err(LoadError::JointIndex { pc, joint, joints: p.joints.len() });
        }
        if let Op::Odw { leg, .. } = *op {
            if leg > 3 {
                return Err(LoadError::OdwLeg { pc, leg });
            }
        }
    }

    let mut blocks = Vec::new();
    for (phase, ph) in p.phases.iter().enumerate() {
        for (block, r) in [("init", &ph.init), ("tick", &ph.tick)] {
            if r.start > r.end || r.end as usize > p.code.len() {
                return Err(LoadError::PhaseRange { phase, block, start: r.start, end: r.end, code: p.code.len() });
            }
            if r.start < r.end {
                blocks.push((r.start, r.end, phase, block));
            }
        }
        for (what, reg) in [("duration", Some(ph.duration)), ("sub-step count", ph.substeps)] {
            if let Some(reg) = reg.filter(|&r| r >= p.registers) {
                return Err(LoadError::PhaseRegister { phase, what, reg, registers: p.registers });
            }
        }
        if (ph.kind == PhaseKind::Steps) != ph.substeps.is_some() {
            return Err(LoadError::Substeps { phase, kind: ph.kind });
        }
    }
    blocks.sort();
    for w in blocks.windows(2) {
        let ((_, end, phase, block), (start, _, other_phase, other_block)) = (w[0], w[1]);
        if start < end {
            return Err(LoadError::PhaseOverlap { phase: other_phase, block: other_block, other_phase: phase, other_block: block });
        }
    }

    let mut written = vec![false; p.registers as usize];
    for (phase, ph) in p.phases.iter().enumerate() {
        written.iter_mut().for_each(|w| *w = false);
        flow(p, phase, "init", ph.init.clone(), &mut written)?;
        for (what, reg) in [("duration", Some(ph.duration)), ("sub-step count", ph.substeps)] {
            if let Some(reg) = reg.filter(|&r| r as usize >= first_temp && !written[r as usize]) {
                return Err(LoadError::PhaseRegisterUnwritten { phase, what, reg });
            }
        }
        flow(p, phase, "tick", ph.tick.clone(), &mut written)?;
    }

    for (index, &(pc, span)) in p.spans.iter().enumerate() {
        if pc as usize >= p.code.len() {
            return Err(LoadError::SpanPc { index, pc, code: p.code.len() });
        }
        if index > 0 && pc <= p.spans[index - 1].0 {
            return Err(LoadError::SpanOrder { index, pc, previous: p.spans[index - 1].0 });
        }
        if span.start > span.end {
            return Err(LoadError::SpanReversed { index, start: span.start, end: span.end });
        }
    }
    Ok(())
}

/// Checks one block's reads of temporaries against `written` (what ran before it in the phase)
/// and records its writes there; also where `Emit` and `Step` may appear.
fn flow(p: &Program, phase: usize, block: &'static str, code: std::ops::Range<u32>, written: &mut [bool]) -> Result<(), LoadError> {
    let first_temp = p.first_temp();
    for pc in code.start as usize..code.end as usize {
        let op = &p.code[pc];
        let message = match op {
            Op::Emit { .. } | Op::Step { .. } if block == "init" => Some("an init block computes durations and counts; it commands no joint"),
            Op::Step { .. } if p.phases[phase].kind != PhaseKind::Steps => Some("`step` belongs in step phases only"),
            _ => None,
        };
        if let Some(message) = message {
            return Err(LoadError::Misplaced { pc, phase, message });
        }
        let (reads, writes, _) = access(op);
        if let Some(&reg) = reads.iter().find(|&&r| r as usize >= first_temp && !written[r as usize]) {
            return Err(LoadError::Uninitialized { pc, reg, phase, block });
        }
        for w in writes {
            written[w as usize] = true;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_or_foreign_file_is_not_mdlb() {
        assert_eq!(load(b"").unwrap_err(), LoadError::BadMagic { found: vec![] });
        assert_eq!(load(b"MD").unwrap_err(), LoadError::BadMagic { found: b"MD".to_vec() });
        assert!(matches!(load(b"MDLB").unwrap_err(), LoadError::Truncated { section: "header", .. }));
        assert!(matches!(load(b"MDLB\x01\x00").unwrap_err(), LoadError::Truncated { section: "header", .. }));
        assert_eq!(load(b"\x7fELF....").unwrap_err().to_string(), "not a .mdlb file: it starts with bytes `7f 45 4c 46` instead of `MDLB`");
    }

    #[test]
    fn a_future_version_is_refused_before_the_checksum() {
        let e = load(b"MDLB\x04\x00").unwrap_err();
        assert_eq!(e, LoadError::UnsupportedVersion { found: 4 });
        assert!(e.to_string().contains("reads versions 1 to 3"), "{e}");
    }
}
