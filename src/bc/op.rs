//! The instruction set: register code over f64, straight-line within a block (there are no
//! jumps; control flow is the phase table, run by the engine).
//!
//! The register file is laid out as
//!
//! | registers | hold | written by |
//! |---|---|---|
//! | `r0` | `s`, the phase's local time plus one cycle (s), clamped to the phase's duration | the engine, before each tick block |
//! | `r1 ..= rI` | the program's inputs (`Program::inputs`: sensors, measured angles, angles at phase start, parameters) | the engine, before each block |
//! | next `C` | the constant pool (`Program::consts`) | the engine, once, when it loads the program |
//! | the rest | temporaries | the blocks |
//!
//! Every operand is a register index. The verifier checks that each index is below
//! `Program::registers` and that no block reads a temporary it (or, for a tick block, its phase's
//! init block) has not written.

pub use crate::ir::Func;

#[cfg(test)]
mod tests;

/// A register index.
pub type Reg = u16;

/// How an instruction uses one of its operands (the verifier's access lists, the encoding's
/// field types and the disassembly all follow from it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A register it reads.
    Read,
    /// A register it writes.
    Write,
    /// A register it reads and then writes (an accumulator).
    Update,
    /// `n` consecutive registers from this one, read.
    ReadBlock(u16),
    /// `n` consecutive registers from this one, written.
    WriteBlock(u16),
    /// A joint id (an index into the joint table), not a register.
    Joint,
    /// The id of a one-argument [`Func`] (its index in `Func::UNARY`).
    Func1,
    /// The id of a two-argument [`Func`] (its index in `Func::BINARY`).
    Func2,
    /// The leg of `odw` (0–3: bit 0 the side, bit 1 trailing).
    Leg,
}

impl Kind {
    /// Whether the operand names registers.
    pub fn is_register(self) -> bool {
        matches!(self, Kind::Read | Kind::Write | Kind::Update | Kind::ReadBlock(_) | Kind::WriteBlock(_))
    }
}

/// One operand of an instruction: its field name in [`Op`] and how it is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Operand {
    pub name: &'static str,
    pub kind: Kind,
}

/// An instruction's entry in [`INSTRUCTIONS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Info {
    /// Its opcode in the file (1 ..= the number of instructions; 0 is none).
    pub opcode: u8,
    /// The `Op` variant.
    pub variant: &'static str,
    /// Its operands, in the order of the variant's fields (and of the file).
    pub operands: &'static [Operand],
    /// Its disassembly: `{field}` is replaced by the operand's text.
    pub syntax: &'static str,
}

/// The most operands an instruction has.
pub const MAX_OPERANDS: usize = 7;

/// An instruction's operands as numbers, in field order (a register index, a joint id, a
/// function id or the leg).
pub type Operands = ([u16; MAX_OPERANDS], usize);

/// Why [`Op::from_operands`] made no instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bad {
    Opcode,
    /// Operand `i` is not a valid function id.
    Function(usize),
    /// Operand `i` (the leg) is out of range.
    Leg(usize),
}

macro_rules! field_type {
    (Read) => {
        Reg
    };
    (Write) => {
        Reg
    };
    (Update) => {
        Reg
    };
    (ReadBlock) => {
        Reg
    };
    (WriteBlock) => {
        Reg
    };
    (Joint) => {
        u16
    };
    (Leg) => {
        u16
    };
    (Func1) => {
        Func
    };
    (Func2) => {
        Func
    };
}

macro_rules! field_kind {
    ($kind:ident) => {
        Kind::$kind
    };
    ($kind:ident $n:expr) => {
        Kind::$kind($n)
    };
}

/// The operand as a number (a function of the wrong arity, which the verifier refuses, as
/// `u16::MAX`).
macro_rules! to_number {
    (Func1, $v:expr) => {
        $v.id().filter(|_| $v.arity() == 1).unwrap_or(u16::MAX)
    };
    (Func2, $v:expr) => {
        $v.id().filter(|_| $v.arity() == 2).unwrap_or(u16::MAX)
    };
    ($kind:ident, $v:expr) => {
        $v
    };
}

/// The operand from a number, checked.
macro_rules! from_number {
    (Func1, $x:expr, $i:expr) => {
        Func::UNARY.get($x as usize).copied().ok_or(Bad::Function($i))?
    };
    (Func2, $x:expr, $i:expr) => {
        Func::BINARY.get($x as usize).copied().ok_or(Bad::Function($i))?
    };
    (Leg, $x:expr, $i:expr) => {
        if $x <= 3 {
            $x
        } else {
            return Err(Bad::Leg($i));
        }
    };
    ($kind:ident, $x:expr, $i:expr) => {
        $x
    };
}

/// Defines [`Op`] and [`INSTRUCTIONS`] from one list: each instruction's opcode, variant,
/// operands with their kinds, and disassembly. Everything else that knows an instruction's
/// shape (the encoder, the decoder, the verifier, the disassembler, the tests) reads it from
/// here; what an instruction does is its arm in `vm::engine` and its section in docs/bytecode.md.
macro_rules! instructions {
    ($( $(#[$doc:meta])* $opcode:literal $variant:ident { $($field:ident: $kind:ident $(($n:expr))?),* } $syntax:literal )*) => {
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum Op {
            $( $(#[$doc])* $variant { $($field: field_type!($kind)),* }, )*
        }

        /// Every instruction, by opcode: `INSTRUCTIONS[k]` has opcode `k + 1`.
        pub const INSTRUCTIONS: &[Info] = &[
            $( Info {
                opcode: $opcode,
                variant: stringify!($variant),
                operands: &[$(Operand { name: stringify!($field), kind: field_kind!($kind $($n)?) }),*],
                syntax: $syntax,
            }, )*
        ];

        impl Op {
            pub fn opcode(&self) -> u8 {
                match self {
                    $( Op::$variant { .. } => $opcode, )*
                }
            }

            /// The operands in field order.
            pub fn operands(&self) -> Operands {
                let mut x = [0; MAX_OPERANDS];
                let mut n = 0;
                match *self {
                    $( Op::$variant { $($field),* } => {
                        $( x[n] = to_number!($kind, $field); n += 1; )*
                    } )*
                }
                (x, n)
            }

            /// The instruction of `opcode` with these operands (as many as it has; function ids
            /// and the leg are checked, registers and joints are the verifier's).
            pub fn from_operands(opcode: u8, x: &[u16]) -> Result<Op, Bad> {
                let mut it = x.iter().copied().enumerate();
                let mut next = || it.next().unwrap_or((MAX_OPERANDS, 0));
                #[allow(unused_variables)]
                match opcode {
                    $( $opcode => Ok(Op::$variant { $($field: { let (i, v) = next(); from_number!($kind, v, i) }),* }), )*
                    _ => Err(Bad::Opcode),
                }
            }
        }
    };
}

instructions! {
    /// `dst = a`
    1 Mov { dst: Write, a: Read } "mov {dst}, {a}"
    /// `dst = -a`
    2 Neg { dst: Write, a: Read } "neg {dst}, {a}"
    /// `dst = a + b`
    3 Add { dst: Write, a: Read, b: Read } "add {dst}, {a}, {b}"
    /// `dst = a - b`
    4 Sub { dst: Write, a: Read, b: Read } "sub {dst}, {a}, {b}"
    /// `dst = a * b`
    5 Mul { dst: Write, a: Read, b: Read } "mul {dst}, {a}, {b}"
    /// `dst = a / b`
    6 Div { dst: Write, a: Read, b: Read } "div {dst}, {a}, {b}"
    /// `dst = a ^ b` (`f64::powf`)
    7 Pow { dst: Write, a: Read, b: Read } "pow {dst}, {a}, {b}"
    /// `dst = f(a)`
    8 Call1 { f: Func1, dst: Write, a: Read } "{f} {dst}, {a}"
    /// `dst = f(a, b)`
    9 Call2 { f: Func2, dst: Write, a: Read, b: Read } "{f} {dst}, {a}, {b}"
    /// `dst = clamp(x, lo, hi)` = `max(min(x, hi), lo)`; NaN in any operand gives NaN.
    10 Clamp { dst: Write, x: Read, lo: Read, hi: Read } "clamp {dst}, {x}, {lo}, {hi}"
    /// One Fourier term at `s = r0` (thesis eq. 6.7), accumulated:
    /// `pos += amp·sin(omega·s + phase) + offset`, `vel += amp·omega·cos(omega·s + phase)`,
    /// with `omega = 2π/T` in rad/s (computed once, shared by every term of that period).
    11 FourierTerm { pos: Update, vel: Update, amp: Read, omega: Read, phase: Read, offset: Read }
        "fourier {pos}, {vel} += amp {amp} omega {omega} phase {phase} offset {offset}"
    /// Sine interpolation at `s = r0` over `duration` (eq. 6.4–6.6), from `from` to `to`:
    /// `A = (to − from)/(sin φf − sin φi)`, `α = from − A·sin φi`,
    /// `pos = A·sin((φf − φi)/δ·s + φi) + α`, `vel = A·(φf − φi)/δ·cos(...)`; from `s ≥ δ` on,
    /// `pos` is exactly `to`.
    12 SineInterp { pos: Write, vel: Write, from: Read, to: Read, phasei: Read, phasef: Read, duration: Read }
        "sine {pos}, {vel} = from {from} to {to} phases {phasei} {phasef} over {duration}"
    /// Linear interpolation at `s = r0` (FCPCodebase): `p = min(1, s/δ)` (1 when δ is NaN),
    /// `pos = from + (to − from)·p`, `vel = (to − from)/δ`, the ramp's slope, on every tick of
    /// the slot including its last (the engine's hold after the slot commands velocity 0).
    13 LinearInterp { pos: Write, vel: Write, from: Read, to: Read, duration: Read } "linear {pos}, {vel} = from {from} to {to} over {duration}"
    /// The PID step of one joint (eq. 5.8) and its output: clamps `pos` to the joint's range,
    /// guards NaN (holds the last good values), runs the joint's PID with these gains on the
    /// measured angle, clamps the command to the joint's speed, and marks the joint active.
    14 Emit { joint: Joint, pos: Read, vel: Read, kp: Read, ki: Read, kd: Read } "emit {joint} pos {pos} vel {vel} kp {kp} ki {ki} kd {kd}"
    /// A step-script move (eq. 6.3): the joint's current sub-target lies between `from` and
    /// `to` by the engine's sub-step counter; the joint is emitted with `kp = gain` and reports
    /// to the engine whether it is within `tol` (°) of its sub-target.
    15 Step { joint: Joint, from: Read, to: Read, tol: Read, gain: Read } "step {joint} from {from} to {to} tol {tol} gain {gain}"
    /// One leg of the omnidirectional walk (thesis §6.4, `ir::odw`): the CPG at the gait phase
    /// and controls in the [`ODW_ARGS`] registers from `args` (φ_gait, a_r, a_p, a_y, v_short,
    /// o_short, v_load, v_swing, o_swing), then the leg solution with the [`ODW_GEOM`] registers
    /// from `geom` (thigh length, thigh tilt, shank length, shank tilt), written as the
    /// [`ODW_OUT`] joint angles (°: hip yaw-pitch, hip roll, hip pitch, knee, ankle pitch, ankle
    /// roll) from `out`. `leg` is not a register: bit 0 the side (0 left, 1 right), bit 1 set
    /// when the leg trails (φ_leg = φ_gait + π/2, else − π/2).
    16 Odw { leg: Leg, out: WriteBlock(ODW_OUT), args: ReadBlock(ODW_ARGS), geom: ReadBlock(ODW_GEOM) }
        "odw {leg} {out} = phase and controls {args} leg {geom}"
}

impl Op {
    /// The instruction's entry in [`INSTRUCTIONS`].
    pub fn info(&self) -> &'static Info {
        &INSTRUCTIONS[self.opcode() as usize - 1]
    }

    /// Each operand with its kind and number, in field order.
    pub fn each_operand(&self) -> impl Iterator<Item = (Operand, u16)> {
        let (x, n) = self.operands();
        self.info().operands.iter().copied().zip(x).take(n)
    }

    /// The registers it reads, in field order (a block register by register).
    pub fn reads(&self) -> impl Iterator<Item = Reg> + '_ {
        self.each_operand().flat_map(|(o, x)| match o.kind {
            Kind::Read | Kind::Update => block(x, 1),
            Kind::ReadBlock(n) => block(x, n),
            _ => block(x, 0),
        })
    }

    /// The registers it writes, in field order.
    pub fn writes(&self) -> impl Iterator<Item = Reg> + '_ {
        self.each_operand().flat_map(|(o, x)| match o.kind {
            Kind::Write | Kind::Update => block(x, 1),
            Kind::WriteBlock(n) => block(x, n),
            _ => block(x, 0),
        })
    }

    /// The joint it commands.
    pub fn joint(&self) -> Option<u16> {
        self.each_operand().find(|(o, _)| o.kind == Kind::Joint).map(|(_, x)| x)
    }

    /// The same instruction with every register operand mapped by `f` (a block by its first).
    pub fn map_registers(&self, mut f: impl FnMut(Reg) -> Reg) -> Op {
        let (mut x, n) = self.operands();
        for (k, o) in self.info().operands.iter().enumerate() {
            if o.kind.is_register() {
                x[k] = f(x[k]);
            }
        }
        // The same opcode and the same non-register operands: always an instruction.
        Op::from_operands(self.opcode(), &x[..n]).unwrap_or(*self)
    }
}

/// How many registers `Odw` reads from `args`, reads from `geom` and writes from `out`.
pub const ODW_ARGS: u16 = 9;
pub const ODW_GEOM: u16 = 4;
pub const ODW_OUT: u16 = 6;

/// The registers `base ..` of a block of `n` (saturating: a block past the last register
/// ends in register 65535, which no program has).
pub fn block(base: Reg, n: u16) -> impl Iterator<Item = Reg> {
    (0..n).map(move |k| base.saturating_add(k))
}

/// The `leg` operand of `Odw`: the side and whether the leg leads.
pub fn odw_leg(side: crate::ir::odw::Side, leads: bool) -> u16 {
    side.code() | if leads { 0 } else { 2 }
}
