//! Reads a `.mdlb` file back into a program and verifies it; the only way to make a
//! [`Verified`]. Any input, however damaged or hostile, gives a [`LoadError`] that says what is
//! wrong and where (an offset, a pc or a phase), never a panic; it allocates no more than the
//! body's declared length (at most [`MAX_BODY`]) and a small multiple of it. The rules are
//! listed in docs/bytecode.md, "The verifier".

use super::encode::{crc32, FLAG_FCP_STEP, FLAG_SOURCES, HEADER_LEN, MAGIC, VERSION};
use super::op::{Bad, Op, INSTRUCTIONS, MAX_OPERANDS};
use super::program::{joint_table, Control, Input, Phase, PhaseKind, Program, Verified};
use super::wire::{from_decimal, unzigzag, NUM_DECIMAL, NUM_F32, NUM_F64};
use crate::ir::Repeat;
use crate::robot::Robot;
use crate::span::Span;

/// The largest body a file may declare (16 MiB; the 19 FCPCodebase behaviors take 2 KB each).
pub const MAX_BODY: u32 = 16 << 20;

mod error;
mod verify;

pub use error::LoadError;
pub use verify::verify;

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
