//! Why a `.mdlb` file or a program was refused: every [`LoadError`] says what is wrong and
//! where (an offset, a pc or a phase), in the words of docs/bytecode.md.

use super::MAX_BODY;
use crate::bc::encode::VERSION;
use crate::bc::op::Reg;
use crate::bc::program::PhaseKind;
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
