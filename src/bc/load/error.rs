//! Why a `.mdlb` file or a program was refused: every [`LoadError`] says what is wrong and
//! where (an offset, a pc or a phase), in the words of docs/bytecode.md.

use super::MAX_BODY;
use crate::bc::encode::VERSION;
use crate::bc::op::Reg;
use crate::bc::program::PhaseKind;

/// Why a file or a program was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LoadError {
    /// The file does not start with `MDLB`.
    #[error("not a .mdlb file: it starts with {} instead of `MDLB`", hex(.found))]
    BadMagic { found: Vec<u8> },
    #[error("format version {found} is not read by this mdlc, which reads version {VERSION}: rebuild the file from its source with `mdlc build`")]
    UnsupportedVersion { found: u16 },
    #[error("checksum mismatch: the file says {stored:#010x} but its contents give {computed:#010x} (the file is damaged)")]
    ChecksumMismatch { stored: u32, computed: u32 },
    #[error("unknown header flags {flags:#06x} at offset 6 (bit 0 is the source table, bit 1 FCP's step control)")]
    UnknownFlags { flags: u16 },
    /// The file was built for another robot than the one it is loaded for.
    #[error("it was built for robot `{built_for}`, not `{given}`")]
    WrongRobot { built_for: String, given: String },
    /// The robot has the file's name but not the joint table and sensors it was built for.
    #[error("it was built for a robot `{robot}` with other joints or sensors (digest {stored:#018x}; this `{robot}` has {computed:#018x}): rebuild it from its source with `mdlc build`")]
    RobotDigest { robot: String, stored: u64, computed: u64 },
    /// The body's declared length is over [`MAX_BODY`], or not what it inflates to.
    #[error("{}", body_length(*.declared, *.actual))]
    BodyLength { declared: u32, actual: Option<usize> },
    /// The body is not a DEFLATE stream.
    #[error("the body is not a valid DEFLATE stream ({message})")]
    Inflate { message: String },
    /// A read needs `needed` bytes at `offset` (of the file in the header, of the body after)
    /// but only `available` are left.
    #[error("`{part}` is truncated at {}: {needed} bytes needed, {available} left", offset_in(.part, *.offset))]
    Truncated { part: &'static str, offset: usize, needed: usize, available: usize },
    /// The body goes on after its last part.
    #[error("the body has {extra} bytes after its last part, at offset {offset} of the body")]
    Overlong { offset: usize, extra: usize },
    /// A count of records (each at least a byte) larger than what is left of the body.
    #[error("`{part}` at {} counts {count} records, but only {available} bytes follow", offset_in(.part, *.offset))]
    Count { part: &'static str, offset: usize, count: u64, available: usize },
    #[error("the name of parameter {index} at offset {offset} of the body is not valid UTF-8")]
    InvalidUtf8 { offset: usize, index: usize },
    /// A field that must be one of a few values, or within a range, is not.
    #[error("`{part}` at {}: invalid {what} {value}", offset_in(.part, *.offset))]
    BadField { part: &'static str, offset: usize, what: &'static str, value: u64 },
    #[error("unknown opcode {opcode} at pc {pc} (offset {offset} of the body)")]
    UnknownOpcode { pc: usize, offset: usize, opcode: u8 },
    #[error("unknown function id {id} at pc {pc} (offset {offset} of the body)")]
    UnknownFunction { pc: usize, offset: usize, id: u16 },
    #[error("{what} is {value}, not a finite number")]
    NonFinite { what: String, value: f64 },
    #[error("joint `{joint}` has its minimum {min}° above its maximum {max}°")]
    JointRange { joint: String, min: f64, max: f64 },
    #[error("joint `{joint}` has maximum speed {max_speed}°/s; it must be positive")]
    MaxSpeed { joint: String, max_speed: f64 },
    /// The step timeout is not a positive, finite number of seconds.
    #[error("the step timeout is {value} s; it must be a positive, finite number of seconds")]
    StepTimeout { value: f64 },
    #[error("the program declares {registers} registers, fewer than the {needed} that time, inputs and constants take")]
    TooFewRegisters { registers: u16, needed: usize },
    #[error("input {input} reads {kind} {index}, but the program has {count}")]
    InputIndex { input: usize, kind: &'static str, index: u16, count: usize },
    #[error("pc {pc} uses register r{reg}, but the program has {registers} registers")]
    RegisterOutOfRange { pc: usize, reg: Reg, registers: u16 },
    /// An instruction writes `r0`, an input or a constant.
    #[error("pc {pc} writes r{reg}, which holds time, an input or a constant (temporaries start at r{first_temp})")]
    WritesReserved { pc: usize, reg: Reg, first_temp: usize },
    #[error("pc {pc} commands joint {joint}, but the program has {joints} joints")]
    JointIndex { pc: usize, joint: u16, joints: usize },
    /// A `call1` of a function that does not take one argument, or a `call2` of one that does
    /// not take two.
    #[error("pc {pc} calls `{function}` with {given} argument(s), but it takes {arity}")]
    FunctionArity { pc: usize, function: &'static str, given: usize, arity: usize },
    /// The leg operand of `odw` is not 0–3.
    #[error("pc {pc}: the leg of `odw` is 0 to 3 (bit 0 the side, bit 1 trailing), not {leg}")]
    OdwLeg { pc: usize, leg: u16 },
    /// `Emit`/`Step` in an init block, or `Step` outside a step phase.
    #[error("pc {pc} in phase {phase}: {message}")]
    Misplaced { pc: usize, phase: usize, message: &'static str },
    /// A block's code range is backwards or beyond the code.
    #[error("phase {phase} has {block} block {start}..{end}, which is {} the {code} instructions", if .start > .end { "backwards, against" } else { "beyond" })]
    PhaseRange { phase: usize, block: &'static str, start: u32, end: u32, code: usize },
    #[error("the {block} block of phase {phase} overlaps the {other_block} block of phase {other_phase}")]
    PhaseOverlap { phase: usize, block: &'static str, other_phase: usize, other_block: &'static str },
    #[error("phase {phase} reads its {what} from r{reg}, but the program has {registers} registers")]
    PhaseRegister { phase: usize, what: &'static str, reg: Reg, registers: u16 },
    /// A temporary the engine reads after the init block that the init block does not write.
    #[error("phase {phase} reads its {what} from r{reg}, which its init block does not write")]
    PhaseRegisterUnwritten { phase: usize, what: &'static str, reg: Reg },
    /// A step phase without a sub-step register, or another phase with one.
    #[error("{}", substeps(*.phase, *.kind))]
    Substeps { phase: usize, kind: PhaseKind },
    #[error("pc {pc} in the {block} block of phase {phase} reads r{reg} before anything writes it")]
    Uninitialized { pc: usize, reg: Reg, phase: usize, block: &'static str },
    #[error("span {index} is for pc {pc}, but the program has {code} instructions")]
    SpanPc { index: usize, pc: u32, code: usize },
    #[error("span {index} is for pc {pc}, not after the previous span's pc {previous}")]
    SpanOrder { index: usize, pc: u32, previous: u32 },
    #[error("span {index} runs backwards, from {start} to {end}")]
    SpanReversed { index: usize, start: usize, end: usize },
}

/// Where an offset is: `offset N` in the header, `offset N of the body` in `part` of the body.
fn offset_in(part: &str, offset: usize) -> String {
    if part == "header" {
        format!("offset {offset}")
    } else {
        format!("offset {offset} of the body")
    }
}

/// [`LoadError::BodyLength`]'s message: a body longer than a file may have, or than it inflates to.
fn body_length(declared: u32, actual: Option<usize>) -> String {
    match actual {
        None => format!("the body declares {declared} bytes, more than the {MAX_BODY} a file may have"),
        Some(n) => format!("the body declares {declared} bytes but inflates to {n}"),
    }
}

/// [`LoadError::Substeps`]'s message: a step phase without a sub-step register, or another with one.
fn substeps(phase: usize, kind: PhaseKind) -> String {
    match kind {
        PhaseKind::Steps => format!("step phase {phase} has no sub-step register"),
        _ => format!("phase {phase} has a sub-step register but is not a step phase"),
    }
}

fn hex(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "nothing (the file is empty)".into();
    }
    let parts: Vec<String> = bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!("bytes `{}`", parts.join(" "))
}
