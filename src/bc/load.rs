//! Reads a `.mdlb` file back into a program and verifies it; the only way to make a
//! [`Verified`]. Any input, however damaged or hostile, gives a [`LoadError`] that says what is
//! wrong and where (an offset, a pc or a phase), never a panic; it allocates no more than the
//! body's declared length (at most [`MAX_BODY`]) and a small multiple of it. The rules are
//! listed in docs/bytecode.md, "The verifier".

use super::encode::{crc32, FLAG_FCP_STEP, FLAG_SOURCES, HEADER_LEN, MAGIC, VERSION};
use super::op::{Bad, Op, Reg, INSTRUCTIONS, MAX_OPERANDS};
use super::program::{joint_table, Control, Input, Phase, PhaseKind, Program, Verified};
use super::wire::{from_decimal, unzigzag, NUM_DECIMAL, NUM_F32, NUM_F64};
use crate::ir::Repeat;
use crate::robot::Robot;
use crate::span::Span;
use std::fmt;

/// The largest body a file may declare (16 MiB; the 19 FCPCodebase behaviors take 2 KB each).
pub const MAX_BODY: u32 = 16 << 20;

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
    /// The file was built for another robot than the one it is loaded for.
    WrongRobot {
        built_for: String,
        given: String,
    },
    /// The robot has the file's name but not the joint table and sensors it was built for.
    RobotDigest {
        robot: String,
        stored: u64,
        computed: u64,
    },
    /// The body's declared length is over [`MAX_BODY`], or not what it inflates to.
    BodyLength {
        declared: u32,
        actual: Option<usize>,
    },
    /// The body is not a DEFLATE stream.
    Inflate {
        message: String,
    },
    /// A read needs `needed` bytes at `offset` (of the file in the header, of the body after)
    /// but only `available` are left.
    Truncated {
        part: &'static str,
        offset: usize,
        needed: usize,
        available: usize,
    },
    /// The body goes on after its last part.
    Overlong {
        offset: usize,
        extra: usize,
    },
    /// A count of records (each at least a byte) larger than what is left of the body.
    Count {
        part: &'static str,
        offset: usize,
        count: u64,
        available: usize,
    },
    InvalidUtf8 {
        offset: usize,
        index: usize,
    },
    /// A field that must be one of a few values, or within a range, is not.
    BadField {
        part: &'static str,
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
        id: u16,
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
    /// A `call1` of a function that does not take one argument, or a `call2` of one that does
    /// not take two.
    FunctionArity {
        pc: usize,
        function: &'static str,
        given: usize,
        arity: usize,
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
        let at = |part: &str, offset: &usize| if *part == *"header" { format!("offset {offset}") } else { format!("offset {offset} of the body") };
        match self {
            BadMagic { found } => write!(f, "not a .mdlb file: it starts with {} instead of `MDLB`", hex(found)),
            UnsupportedVersion { found } => write!(
                f,
                "format version {found} is not read by this mdlc, which reads version {VERSION}: rebuild the file from its source with `mdlc build`"
            ),
            ChecksumMismatch { stored, computed } => write!(
                f,
                "checksum mismatch: the file says {stored:#010x} but its contents give {computed:#010x} (the file is damaged)"
            ),
            UnknownFlags { flags } => write!(f, "unknown header flags {flags:#06x} at offset 6 (bit 0 is the source table, bit 1 FCP's step control)"),
            WrongRobot { built_for, given } => write!(f, "it was built for robot `{built_for}`, not `{given}`"),
            RobotDigest { robot, stored, computed } => write!(
                f,
                "it was built for a robot `{robot}` with other joints or sensors (digest {stored:#018x}; this `{robot}` has {computed:#018x}): rebuild it from its source with `mdlc build`"
            ),
            BodyLength { declared, actual: None } => write!(f, "the body declares {declared} bytes, more than the {MAX_BODY} a file may have"),
            BodyLength { declared, actual: Some(n) } => write!(f, "the body declares {declared} bytes but inflates to {n}"),
            Inflate { message } => write!(f, "the body is not a valid DEFLATE stream ({message})"),
            Truncated { part, offset, needed, available } => write!(f, "`{part}` is truncated at {}: {needed} bytes needed, {available} left", at(part, offset)),
            Overlong { offset, extra } => write!(f, "the body has {extra} bytes after its last part, at offset {offset} of the body"),
            Count { part, offset, count, available } => write!(
                f,
                "`{part}` at {} counts {count} records, but only {available} bytes follow",
                at(part, offset)
            ),
            InvalidUtf8 { offset, index } => write!(f, "the name of parameter {index} at offset {offset} of the body is not valid UTF-8"),
            BadField { part, offset, what, value } => write!(f, "`{part}` at {}: invalid {what} {value}", at(part, offset)),
            UnknownOpcode { pc, offset, opcode } => write!(f, "unknown opcode {opcode} at pc {pc} (offset {offset} of the body)"),
            UnknownFunction { pc, offset, id } => write!(f, "unknown function id {id} at pc {pc} (offset {offset} of the body)"),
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
            FunctionArity { pc, function, given, arity } => write!(f, "pc {pc} calls `{function}` with {given} argument(s), but it takes {arity}"),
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

/// What the header of a `.mdlb` file says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Header {
    pub flags: u16,
    /// The name of the robot the file was built for.
    pub robot: String,
    /// The digest of that robot's joint table and sensors (`program::digest`).
    pub digest: u64,
    /// The body's length once inflated.
    pub body_len: u32,
    /// Where the compressed body starts.
    pub body_at: usize,
}

/// Reads and checks a file's header (magic, version, checksum, flags, robot): what a caller
/// needs to choose the robot to [`load`] it for.
pub fn header(bytes: &[u8]) -> Result<Header, LoadError> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(LoadError::BadMagic { found: bytes[..bytes.len().min(MAGIC.len())].to_vec() });
    }
    let mut r = Reader { bytes, pos: MAGIC.len(), part: "header" };
    let version = u16::from_le_bytes(r.array()?);
    if version != VERSION {
        return Err(LoadError::UnsupportedVersion { found: version });
    }
    if bytes.len() < HEADER_LEN + 4 {
        return Err(LoadError::Truncated { part: "header", offset: 0, needed: HEADER_LEN + 4, available: bytes.len() });
    }
    let end = bytes.len() - 4;
    let stored = u32::from_le_bytes([bytes[end], bytes[end + 1], bytes[end + 2], bytes[end + 3]]);
    let computed = crc32(&bytes[..end]);
    if stored != computed {
        return Err(LoadError::ChecksumMismatch { stored, computed });
    }
    r.bytes = &bytes[..end];
    let flags = u16::from_le_bytes(r.array()?);
    if flags & !(FLAG_SOURCES | FLAG_FCP_STEP) != 0 {
        return Err(LoadError::UnknownFlags { flags });
    }
    let len = r.count()?;
    let at = r.pos;
    let robot = std::str::from_utf8(r.take(len)?).map_err(|_| r.bad(at, "robot name (not UTF-8)", len as u64))?.to_string();
    let digest = u64::from_le_bytes(r.array()?);
    let body_len = u32::from_le_bytes(r.array()?);
    if body_len > MAX_BODY {
        return Err(LoadError::BodyLength { declared: body_len, actual: None });
    }
    Ok(Header { flags, robot, digest, body_len, body_at: r.pos })
}

/// Reads and verifies a `.mdlb` file for `robot`, which must be the robot it was built for
/// (by name and by the digest of its joints and sensors).
pub fn load(bytes: &[u8], robot: &Robot) -> Result<Verified, LoadError> {
    verify(parse(bytes, robot)?)
}

/// Checks every rule of docs/bytecode.md ("The verifier") on a program, however it was made.
pub fn verify(p: Program) -> Result<Verified, LoadError> {
    check(&p)?;
    Ok(Verified::checked(p))
}

fn parse(bytes: &[u8], robot: &Robot) -> Result<Program, LoadError> {
    let h = header(bytes)?;
    if h.robot != robot.name {
        return Err(LoadError::WrongRobot { built_for: h.robot, given: robot.name.clone() });
    }
    let joints = joint_table(robot);
    let sensors: Vec<String> = robot.sensors.iter().map(|s| s.name.clone()).collect();
    let computed = super::program::digest(&joints, &sensors);
    if h.digest != computed {
        return Err(LoadError::RobotDigest { robot: h.robot, stored: h.digest, computed });
    }
    let body = inflate(&bytes[h.body_at..bytes.len() - 4], h.body_len)?;
    let mut r = Reader { bytes: &body, pos: 0, part: "settings" };
    let default_gains = [r.number()?, r.number()?, r.number()?];
    let step_timeout = r.number()?;
    let at = r.pos;
    let repeat = match r.uint()? {
        0 => None,
        1 => Some(Repeat::Forever),
        n => Some(Repeat::Times(u32::try_from(n - 2).map_err(|_| r.bad(at, "repeat count", n))?)),
    };
    let params = params(&mut r)?;
    let inputs = inputs(&mut r)?;
    r.part = "consts";
    let consts = (0..r.count()?).map(|_| r.number()).collect::<Result<_, _>>()?;
    r.part = "code";
    let registers = r.u16("register count")?;
    let code = code(&mut r)?;
    let phases = phases(&mut r)?;
    let spans = if h.flags & FLAG_SOURCES != 0 { sources(&mut r)? } else { Vec::new() };
    if r.pos != body.len() {
        return Err(LoadError::Overlong { offset: r.pos, extra: body.len() - r.pos });
    }
    let control = if h.flags & FLAG_FCP_STEP != 0 { Control::FcpStep } else { Control::Pid };
    Ok(Program { robot: h.robot, joints, sensors, params, default_gains, control, step_timeout, repeat, inputs, consts, registers, code, phases, spans })
}

/// The body, inflated to exactly its declared length.
fn inflate(stream: &[u8], declared: u32) -> Result<Vec<u8>, LoadError> {
    // One byte more than declared tells a longer body from one of the declared length.
    let body = miniz_oxide::inflate::decompress_to_vec_with_limit(stream, declared as usize + 1).map_err(|e| match e.status {
        miniz_oxide::inflate::TINFLStatus::HasMoreOutput => LoadError::BodyLength { declared, actual: Some(declared as usize + 1) },
        status => LoadError::Inflate { message: format!("{status:?}") },
    })?;
    if body.len() != declared as usize {
        return Err(LoadError::BodyLength { declared, actual: Some(body.len()) });
    }
    Ok(body)
}

fn params(r: &mut Reader) -> Result<Vec<(String, f64)>, LoadError> {
    r.part = "params";
    let n = r.count()?;
    let mut params = Vec::with_capacity(n);
    for index in 0..n {
        let len = r.count()?;
        let offset = r.pos;
        let name = std::str::from_utf8(r.take(len)?).map_err(|_| LoadError::InvalidUtf8 { offset, index })?;
        params.push((name.to_string(), r.number()?));
    }
    Ok(params)
}

fn inputs(r: &mut Reader) -> Result<Vec<Input>, LoadError> {
    r.part = "inputs";
    let n = r.count()?;
    let mut inputs = Vec::with_capacity(n);
    for _ in 0..n {
        let at = r.pos;
        let x = r.uint()?;
        let index = u16::try_from(x >> 2).map_err(|_| r.bad(at, "input index", x >> 2))?;
        inputs.push(match x & 3 {
            0 => Input::Sensor(index),
            1 => Input::Joint(index),
            2 => Input::StartAngle(index),
            _ => Input::Param(index),
        });
    }
    Ok(inputs)
}

/// The instructions: each an opcode byte and its operands as differences from the same operand
/// of the previous instruction with that opcode.
fn code(r: &mut Reader) -> Result<Vec<Op>, LoadError> {
    let n = r.count()?;
    let mut code = Vec::with_capacity(n);
    let mut last = [[0u16; MAX_OPERANDS]; INSTRUCTIONS.len()];
    for pc in 0..n {
        let offset = r.pos;
        let opcode = r.take(1)?[0];
        let Some(info) = opcode.checked_sub(1).and_then(|k| INSTRUCTIONS.get(k as usize)) else {
            return Err(LoadError::UnknownOpcode { pc, offset, opcode });
        };
        let prev = &mut last[opcode as usize - 1];
        for x in prev.iter_mut().take(info.operands.len()) {
            let at = r.pos;
            let delta = r.int()?;
            *x = u16::try_from(i64::from(*x).saturating_add(delta)).map_err(|_| r.bad(at, "operand (beyond 0..=65535)", delta.unsigned_abs()))?;
        }
        let x = &prev[..info.operands.len()];
        code.push(Op::from_operands(opcode, x).map_err(|e| match e {
            Bad::Function(i) => LoadError::UnknownFunction { pc, offset, id: x[i] },
            Bad::Leg(i) => LoadError::OdwLeg { pc, leg: x[i] },
            Bad::Opcode => LoadError::UnknownOpcode { pc, offset, opcode },
        })?);
    }
    Ok(code)
}

fn phases(r: &mut Reader) -> Result<Vec<Phase>, LoadError> {
    r.part = "phases";
    let n = r.count()?;
    let mut phases = Vec::with_capacity(n);
    let mut cursor = 0u32;
    for _ in 0..n {
        let at = r.pos;
        let byte = r.take(1)?[0];
        let kind = match byte & 3 {
            0 => PhaseKind::Slot { hold: byte & 4 != 0 },
            1 => PhaseKind::Steps,
            2 => PhaseKind::Wait,
            _ => PhaseKind::Periodic,
        };
        let known = if matches!(kind, PhaseKind::Slot { .. }) { 0b1111 } else { 0b1011 };
        if byte & !known != 0 {
            return Err(r.bad(at, "phase kind and flags", byte.into()));
        }
        let duration = r.u16("duration register")?;
        let substeps = if byte & 8 != 0 { Some(r.u16("sub-step register")?) } else { None };
        let init = r.block(cursor)?;
        let tick = r.block(init.end)?;
        cursor = tick.end;
        phases.push(Phase { kind, init, tick, duration, substeps });
    }
    Ok(phases)
}

/// The source table: each entry's pc as the difference from the previous entry's pc + 1, its
/// span's start as the difference from the previous span's end, and its length (all signed:
/// the verifier, not the reader, says what is out of order).
fn sources(r: &mut Reader) -> Result<Vec<(u32, Span)>, LoadError> {
    r.part = "sources";
    let n = r.count()?;
    let mut spans = Vec::with_capacity(n);
    let (mut next, mut end) = (0i64, 0i64);
    for _ in 0..n {
        let at = r.pos;
        let pc = next.saturating_add(r.int()?);
        let pc = u32::try_from(pc).map_err(|_| r.bad(at, "pc", pc.unsigned_abs()))?;
        let at = r.pos;
        let start = end.saturating_add(r.int()?);
        let stop = start.saturating_add(r.int()?);
        let (Ok(s), Ok(e)) = (usize::try_from(start), usize::try_from(stop)) else { return Err(r.bad(at, "span offset", start.min(stop).unsigned_abs())) };
        spans.push((pc, Span { start: s, end: e }));
        (next, end) = (i64::from(pc) + 1, stop);
    }
    Ok(spans)
}

/// Reads fields from `bytes` at `pos`: the file (its header) or the body, whose offsets the
/// errors give.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    part: &'static str,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], LoadError> {
        let available = self.bytes.len() - self.pos;
        if n > available {
            return Err(LoadError::Truncated { part: self.part, offset: self.pos, needed: n, available });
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

    /// An unsigned LEB128 integer of at most 64 bits.
    fn uint(&mut self) -> Result<u64, LoadError> {
        let at = self.pos;
        let mut x = 0u64;
        for k in 0..10 {
            let b = self.take(1)?[0];
            let bits = u64::from(b & 0x7f);
            if k == 9 && bits > 1 {
                break;
            }
            x |= bits << (7 * k);
            if b & 0x80 == 0 {
                return Ok(x);
            }
        }
        Err(self.bad(at, "integer (over 64 bits)", x))
    }

    fn int(&mut self) -> Result<i64, LoadError> {
        Ok(unzigzag(self.uint()?))
    }

    fn u16(&mut self, what: &'static str) -> Result<u16, LoadError> {
        let at = self.pos;
        let x = self.uint()?;
        u16::try_from(x).map_err(|_| self.bad(at, what, x))
    }

    /// A count of records or bytes, each at least one byte: never more than what is left.
    fn count(&mut self) -> Result<usize, LoadError> {
        let offset = self.pos;
        let count = self.uint()?;
        let available = self.bytes.len() - self.pos;
        if count > available as u64 {
            return Err(LoadError::Count { part: self.part, offset, count, available });
        }
        Ok(count as usize)
    }

    fn number(&mut self) -> Result<f64, LoadError> {
        let at = self.pos;
        let h = self.uint()?;
        match h & 3 {
            NUM_DECIMAL => {
                let exponent = unzigzag(h >> 2);
                let mantissa = self.int()?;
                Ok(f64::from_bits(from_decimal(mantissa, exponent)))
            }
            NUM_F32 if h == NUM_F32 => Ok(f32::from_bits(u32::from_le_bytes(self.array()?)) as f64),
            NUM_F64 if h == NUM_F64 => Ok(f64::from_bits(u64::from_le_bytes(self.array()?))),
            _ => Err(self.bad(at, "number form", h)),
        }
    }

    /// A block of code: its start as the difference from `from`, then its end as the
    /// difference from its start.
    fn block(&mut self, from: u32) -> Result<std::ops::Range<u32>, LoadError> {
        let mut pc = |base: u32, what| {
            let at = self.pos;
            let x = i64::from(base).saturating_add(self.int()?);
            u32::try_from(x).map_err(|_| self.bad(at, what, x.unsigned_abs()))
        };
        let start = pc(from, "block start")?;
        let end = pc(start, "block end")?;
        Ok(start..end)
    }

    fn bad(&self, offset: usize, what: &'static str, value: u64) -> LoadError {
        LoadError::BadField { part: self.part, offset, what, value }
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
    check_numbers(p)?;
    check_code(p)?;
    check_phases(p)?;
    check_spans(p)
}

/// Rules 23–27: the joint table, the gains, parameters, constants and the step timeout.
fn check_numbers(p: &Program) -> Result<(), LoadError> {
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
    Ok(())
}

/// Rules 28–32, 43 and 44: the register layout, the inputs and every instruction's operands.
fn check_code(p: &Program) -> Result<(), LoadError> {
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
        if let Some(reg) = op.reads().chain(op.writes()).find(|&r| r >= p.registers) {
            return Err(LoadError::RegisterOutOfRange { pc, reg, registers: p.registers });
        }
        if let Some(reg) = op.writes().find(|&r| (r as usize) < first_temp) {
            return Err(LoadError::WritesReserved { pc, reg, first_temp });
        }
        if let Some(joint) = op.joint().filter(|&j| j as usize >= p.joints.len()) {
            return Err(LoadError::JointIndex { pc, joint, joints: p.joints.len() });
        }
        let called = match *op {
            Op::Odw { leg, .. } if leg > 3 => return Err(LoadError::OdwLeg { pc, leg }),
            Op::Call1 { f, .. } => Some((f, 1)),
            Op::Call2 { f, .. } => Some((f, 2)),
            _ => None,
        };
        if let Some((f, given)) = called.filter(|&(f, given)| f.arity() != given) {
            return Err(LoadError::FunctionArity { pc, function: f.name(), given, arity: f.arity() });
        }
    }

    Ok(())
}

/// Rules 33–39: the phase table and the data flow of each phase's blocks.
fn check_phases(p: &Program) -> Result<(), LoadError> {
    let first_temp = p.first_temp();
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

    Ok(())
}

/// Rules 40–42: the source table.
fn check_spans(p: &Program) -> Result<(), LoadError> {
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
        if let Some(reg) = op.reads().find(|&r| r as usize >= first_temp && !written[r as usize]) {
            return Err(LoadError::Uninitialized { pc, reg, phase, block });
        }
        for w in op.writes() {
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
        assert_eq!(header(b"").unwrap_err(), LoadError::BadMagic { found: vec![] });
        assert_eq!(header(b"MD").unwrap_err(), LoadError::BadMagic { found: b"MD".to_vec() });
        assert!(matches!(header(b"MDLB").unwrap_err(), LoadError::Truncated { part: "header", .. }));
        assert!(matches!(header(b"MDLB\x04\x00").unwrap_err(), LoadError::Truncated { part: "header", .. }));
        assert_eq!(header(b"\x7fELF....").unwrap_err().to_string(), "not a .mdlb file: it starts with bytes `7f 45 4c 46` instead of `MDLB`");
    }

    #[test]
    fn another_version_is_refused_before_the_checksum_with_a_rebuild() {
        for v in [1u8, 3, 5] {
            let e = header(&[b'M', b'D', b'L', b'B', v, 0]).unwrap_err();
            assert_eq!(e, LoadError::UnsupportedVersion { found: v.into() });
        }
        assert_eq!(
            LoadError::UnsupportedVersion { found: 3 }.to_string(),
            "format version 3 is not read by this mdlc, which reads version 4: rebuild the file from its source with `mdlc build`"
        );
    }
}
