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

use std::fmt;

/// A register index.
pub type Reg = u16;

/// One-argument functions (radians for the trigonometric ones).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Func1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Abs,
    Exp,
    Ln,
}

/// Two-argument functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Func2 {
    Atan2,
    Min,
    Max,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// `dst = a`
    Mov { dst: Reg, a: Reg },
    /// `dst = -a`
    Neg { dst: Reg, a: Reg },
    /// `dst = a + b`
    Add { dst: Reg, a: Reg, b: Reg },
    /// `dst = a - b`
    Sub { dst: Reg, a: Reg, b: Reg },
    /// `dst = a * b`
    Mul { dst: Reg, a: Reg, b: Reg },
    /// `dst = a / b`
    Div { dst: Reg, a: Reg, b: Reg },
    /// `dst = a ^ b` (`f64::powf`)
    Pow { dst: Reg, a: Reg, b: Reg },
    /// `dst = f(a)`
    Call1 { f: Func1, dst: Reg, a: Reg },
    /// `dst = f(a, b)`
    Call2 { f: Func2, dst: Reg, a: Reg, b: Reg },
    /// `dst = clamp(x, lo, hi)` = `max(min(x, hi), lo)`; NaN in any operand gives NaN.
    Clamp { dst: Reg, x: Reg, lo: Reg, hi: Reg },
    /// One Fourier term at `s = r0` (thesis eq. 6.7), accumulated:
    /// `pos += amp·sin(omega·s + phase) + offset`, `vel += amp·omega·cos(omega·s + phase)`,
    /// with `omega = 2π/T` in rad/s (computed once, shared by every term of that period).
    FourierTerm { pos: Reg, vel: Reg, amp: Reg, omega: Reg, phase: Reg, offset: Reg },
    /// Sine interpolation at `s = r0` over `duration` (eq. 6.4–6.6), from `from` to `to`:
    /// `A = (to − from)/(sin φf − sin φi)`, `α = from − A·sin φi`,
    /// `pos = A·sin((φf − φi)/δ·s + φi) + α`, `vel = A·(φf − φi)/δ·cos(...)`; from `s ≥ δ` on,
    /// `pos` is exactly `to`.
    SineInterp { pos: Reg, vel: Reg, from: Reg, to: Reg, phasei: Reg, phasef: Reg, duration: Reg },
    /// Linear interpolation at `s = r0` (FCPCodebase): `p = min(1, s/δ)` (1 when δ is NaN),
    /// `pos = from + (to − from)·p`, `vel = (to − from)/δ`, the ramp's slope, on every tick of
    /// the slot including its last (the engine's hold after the slot commands velocity 0).
    LinearInterp { pos: Reg, vel: Reg, from: Reg, to: Reg, duration: Reg },
    /// The PID step of one joint (eq. 5.8) and its output: clamps `pos` to the joint's range,
    /// guards NaN (holds the last good values), runs the joint's PID with these gains on the
    /// measured angle, clamps the command to the joint's speed, and marks the joint active.
    Emit { joint: u16, pos: Reg, vel: Reg, kp: Reg, ki: Reg, kd: Reg },
    /// A step-script move (eq. 6.3): the joint's current sub-target lies between `from` and
    /// `to` by the engine's sub-step counter; the joint is emitted with `kp = gain` and reports
    /// to the engine whether it is within `tol` (°) of its sub-target.
    Step { joint: u16, from: Reg, to: Reg, tol: Reg, gain: Reg },
    /// One leg of the omnidirectional walk (thesis §6.4, `ir::odw`): the CPG at the gait phase
    /// and controls in the [`ODW_ARGS`] registers from `args` (φ_gait, a_r, a_p, a_y, v_short,
    /// o_short, v_load, v_swing, o_swing), then the leg solution with the [`ODW_GEOM`] registers
    /// from `geom` (thigh length, thigh tilt, shank length, shank tilt), written as the
    /// [`ODW_OUT`] joint angles (°: hip yaw-pitch, hip roll, hip pitch, knee, ankle pitch, ankle
    /// roll) from `out`. `leg` is not a register: bit 0 the side (0 left, 1 right), bit 1 set
    /// when the leg trails (φ_leg = φ_gait + π/2, else − π/2).
    Odw { leg: u16, out: Reg, args: Reg, geom: Reg },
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

impl Func1 {
    /// The same meaning as `ir::Func::apply`.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func1::Sin => x.sin(),
            Func1::Cos => x.cos(),
            Func1::Tan => x.tan(),
            Func1::Asin => x.asin(),
            Func1::Acos => x.acos(),
            Func1::Atan => x.atan(),
            Func1::Sqrt => x.sqrt(),
            Func1::Abs => x.abs(),
            Func1::Exp => x.exp(),
            Func1::Ln => x.ln(),
        }
    }

    pub const ALL: [Func1; 10] = [Func1::Sin, Func1::Cos, Func1::Tan, Func1::Asin, Func1::Acos, Func1::Atan, Func1::Sqrt, Func1::Abs, Func1::Exp, Func1::Ln];

    pub fn name(self) -> &'static str {
        match self {
            Func1::Sin => "sin",
            Func1::Cos => "cos",
            Func1::Tan => "tan",
            Func1::Asin => "asin",
            Func1::Acos => "acos",
            Func1::Atan => "atan",
            Func1::Sqrt => "sqrt",
            Func1::Abs => "abs",
            Func1::Exp => "exp",
            Func1::Ln => "ln",
        }
    }
}

impl Func2 {
    /// The same meaning as `ir::Func::apply`.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Func2::Atan2 => a.atan2(b),
            Func2::Min => crate::math::min(a, b),
            Func2::Max => crate::math::max(a, b),
        }
    }

    pub const ALL: [Func2; 3] = [Func2::Atan2, Func2::Min, Func2::Max];

    pub fn name(self) -> &'static str {
        match self {
            Func2::Atan2 => "atan2",
            Func2::Min => "min",
            Func2::Max => "max",
        }
    }
}

impl fmt::Display for Func1 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Func2 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
