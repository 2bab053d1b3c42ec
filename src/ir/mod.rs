//! The Motion IR: one representation for every surface language, resolved against a robot.
//! Units are normalised here: angles in degrees in the raw server sign convention, phases in
//! radians, durations and periods in seconds, time `t` in seconds since the phase began.
//!
//! Architecture invariant: after `lower`, nothing branches on which surface language a motion
//! came from. (`SlotMove::shown_sign` and `Interp` are facts of the motion, not of its syntax.)

pub mod check;
pub mod eval;
pub mod interval;
pub mod mirror;
pub mod odw;
pub mod pretty;
pub mod reference;

use crate::span::Span;

pub use crate::vocab::BinOp;

/// A behavior, resolved: its parameters and its phases, run in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The robot it was resolved against (`Robot::name`).
    pub robot: String,
    pub params: Vec<Param>,
    pub phases: Vec<Phase>,
    /// What a constant target outside its joint's range means.
    pub limits: LimitPolicy,
    /// How the run-time turns a target into a joint command.
    pub control: Control,
    /// Seconds after which a step sequence that has not converged ends anyway (Table 6.1's
    /// timeout; a step script's `mdlc: timeout(SECONDS)`, else [`DEFAULT_STEP_TIMEOUT`]).
    pub step_timeout: f64,
    /// How many times the behavior runs when the run does not say (the file's `mdlc: repeat`).
    pub repeat: Option<Repeat>,
    /// The span of the whole behavior (for diagnostics about it as a whole).
    pub span: Span,
}

/// The step timeout when a file gives none: 2 s, our choice (the thesis names the timeout but
/// gives no value).
pub const DEFAULT_STEP_TIMEOUT: f64 = 2.0;

/// How many times a behavior runs: a slot or step behavior's repetitions of all its phases, a
/// periodic one's gait cycles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repeat {
    Times(u32),
    /// Until stopped.
    Forever,
}

/// What a constant target outside its joint's range means for a motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitPolicy {
    /// An error: the author asked for an angle the joint cannot reach (the seed languages).
    Reject,
    /// Clamped to the range at run time, with a warning (the FCPCodebase runtime does this, and
    /// its shipped files rely on it).
    Clamp,
}

/// The joint control law of a motion: how a target becomes a velocity command each cycle
/// (docs/semantics.md). A property of the language, chosen by `lower`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Control {
    /// The thesis's PID (eq. 5.8), with the gains of each move, joint or sequence.
    #[default]
    Pid,
    /// FCP's runtime rule (FCPCodebase `set_joints_target_position_direct`): the whole remaining
    /// error in one cycle, corrected for the reported angle's one-cycle delay, at most 7.03°
    /// per cycle; no gains.
    FcpStep,
}

/// A parameter: positional (`p3`, name `p3`) or named (`$A1`, name `A1`).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    /// Its value, from the command line or a `<param value=...>` default; `None` if not given.
    pub value: Option<f64>,
    /// The range it may take (from `<param min max>`), used by interval analysis.
    pub range: Option<(f64, f64)>,
    /// Where it was declared, or first used.
    pub span: Span,
    /// Where it was first used, if it was used.
    pub used_at: Option<Span>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Phase {
    Steps(Steps),
    Slot(Slot),
    Periodic(Periodic),
    Walk(Box<Walk>),
}

/// One step-script sequence (seed §6.1): move joints towards targets with ω = γ(θt − θc) until
/// every joint is within tolerance, or wait.
#[derive(Clone, Debug, PartialEq)]
pub enum Steps {
    Moves {
        targets: Vec<StepTarget>,
        gain: Option<Expr>,
        substeps: Option<Expr>,
        span: Span,
    },
    /// Wait a number of 20 ms cycles.
    Wait {
        cycles: Expr,
        span: Span,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct StepTarget {
    pub joint: u32,
    pub angle: Expr,
    pub tolerance: Expr,
    pub span: Span,
}

/// How a slot moves from the angle at its start to its target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interp {
    /// Sine interpolation (seed §6.2, eq. 6.4–6.6).
    Sine,
    /// Linear interpolation with a one-cycle look-ahead (FCPCodebase).
    Linear,
}

/// A key pose reached over `duration` (seed §6.2).
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    pub name: Option<String>,
    /// Seconds.
    pub duration: Expr,
    pub interp: Interp,
    pub moves: Vec<SlotMove>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SlotMove {
    pub joint: u32,
    /// Target angle, degrees, raw server convention.
    pub target: Expr,
    /// Initial and final phase of the sine (radians); −π/2 and π/2 when not written.
    pub phasei: Expr,
    pub phasef: Expr,
    pub gains: Gains,
    /// +1, or −1 where the author's convention re-signs this joint (FCP): the angle the author
    /// wrote is `shown_sign × target`. Used only to word diagnostics in the author's terms.
    pub shown_sign: f64,
    pub span: Span,
}

/// PID gains written for a move or joint; `None` means the robot's default.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Gains {
    pub kp: Option<Expr>,
    pub ki: Option<Expr>,
    pub kd: Option<Expr>,
}

/// Partial Fourier series per joint (seed §6.3, eq. 6.7).
#[derive(Clone, Debug, PartialEq)]
pub struct Periodic {
    /// Cycle duration in seconds (`<delta>`), if written.
    pub cycle: Option<Expr>,
    pub oscillators: Vec<Oscillator>,
    pub span: Span,
}

/// f(t) = Σ Aₖ·sin(2π/Tₖ·t + φₖ) + cₖ for one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Oscillator {
    pub joint: u32,
    /// Where the joint is named (`joint="&LKnee;"`).
    pub joint_span: Span,
    pub terms: Vec<Term>,
    pub gains: Gains,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// Degrees.
    pub amplitude: Expr,
    /// Seconds.
    pub period: Expr,
    /// Radians.
    pub phase: Expr,
    /// Degrees.
    pub offset: Expr,
    pub span: Span,
}

/// The omnidirectional walk (thesis §6.4, `type="odw"`): a gait phase φ_gait = φ₀ + Ψ·s/T and
/// the CPG of `ir::odw` driving both legs through their analytic leg solution. Every expression
/// is evaluated at every tick; the gait cycle, 2π·T/Ψ, is taken from Ψ at the phase's start.
/// Angles in radians; Ψ in radians per 20 ms cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    pub ar: Expr,
    pub ap: Expr,
    pub ay: Expr,
    pub psi: Expr,
    pub vshort: Expr,
    pub oshort: Expr,
    pub vload: Expr,
    pub vswing: Expr,
    pub oswing: Expr,
    /// φ₀, the gait phase at s = 0.
    pub phase: Expr,
    /// The leg that swings first: its φ_leg is φ_gait − π/2.
    pub lead: odw::Side,
    /// The gains of every leg joint.
    pub gains: Gains,
    /// Left, then right: the six joints (hip yaw-pitch … ankle roll) and the dimensions.
    pub legs: [WalkLeg; 2],
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkLeg {
    pub joints: [u32; odw::LEG_JOINTS],
    pub geometry: odw::Geometry,
}

impl Walk {
    /// The control expressions by their attribute names, in the order of `odw` operands.
    pub fn controls(&self) -> [(&'static str, &Expr); 9] {
        [
            ("ar", &self.ar),
            ("ap", &self.ap),
            ("ay", &self.ay),
            ("vshort", &self.vshort),
            ("oshort", &self.oshort),
            ("vload", &self.vload),
            ("vswing", &self.vswing),
            ("oswing", &self.oswing),
            ("psi", &self.psi),
        ]
    }

    /// The φ_leg − φ_gait of a leg: −π/2 for the lead leg, +π/2 for the other.
    pub fn leg_offset(&self, side: odw::Side) -> f64 {
        if side == self.lead {
            -std::f64::consts::FRAC_PI_2
        } else {
            std::f64::consts::FRAC_PI_2
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Const(f64),
    /// Seconds since the phase began.
    Time,
    /// A robot sensor, by index into `Robot::sensors`.
    Sensor(u32),
    /// The measured angle of a joint in degrees (raw convention), by joint id.
    JointAngle(u32),
    /// A parameter, by index into `Motion::params`.
    Param(u32),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

impl Expr {
    /// A constant; −0 becomes 0 (`x + 0.0`), so that a re-signed or folded zero (FCP's
    /// `fcp_sign × 0`, a mirrored 0) is the one zero, as the printer and the bytecode show it.
    pub fn constant(value: f64, span: Span) -> Expr {
        Expr { kind: ExprKind::Const(value + 0.0), span }
    }

    pub fn as_const(&self) -> Option<f64> {
        match self.kind {
            ExprKind::Const(v) => Some(v),
            _ => None,
        }
    }
}

/// The built-in functions of ArithExpression. Trigonometric functions take and give radians.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sqrt,
    Abs,
    Min,
    Max,
    Clamp,
    Exp,
    Ln,
}

impl Func {
    pub const ALL: [Func; 14] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Atan2,
        Func::Sqrt,
        Func::Abs,
        Func::Min,
        Func::Max,
        Func::Clamp,
        Func::Exp,
        Func::Ln,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Atan2 => "atan2",
            Func::Sqrt => "sqrt",
            Func::Abs => "abs",
            Func::Min => "min",
            Func::Max => "max",
            Func::Clamp => "clamp",
            Func::Exp => "exp",
            Func::Ln => "ln",
        }
    }

    /// The one-argument functions, in the order of their ids in the bytecode (`call1`).
    pub const UNARY: [Func; 10] = [Func::Sin, Func::Cos, Func::Tan, Func::Asin, Func::Acos, Func::Atan, Func::Sqrt, Func::Abs, Func::Exp, Func::Ln];
    /// The two-argument functions, in the order of their ids in the bytecode (`call2`).
    pub const BINARY: [Func; 3] = [Func::Atan2, Func::Min, Func::Max];

    /// Its id in the bytecode: its index in [`Func::UNARY`] or [`Func::BINARY`] (`clamp`, the
    /// one three-argument function, is an instruction of its own and has none).
    pub fn id(self) -> Option<u16> {
        let list: &[Func] = if self.arity() == 1 { &Func::UNARY } else { &Func::BINARY };
        list.iter().position(|&f| f == self).map(|i| i as u16)
    }

    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Min | Func::Max => 2,
            Func::Clamp => 3,
            _ => 1,
        }
    }

    /// Applies the function to plain numbers (as many as its arity; missing ones are NaN).
    pub fn apply(self, a: &[f64]) -> f64 {
        let x = |i: usize| a.get(i).copied().unwrap_or(f64::NAN);
        match self.arity() {
            1 => self.apply1(x(0)),
            2 => self.apply2(x(0), x(1)),
            _ => crate::math::clamp(x(0), x(1), x(2)),
        }
    }

    /// A one-argument function's value: the one definition of each function's meaning (NaN
    /// propagates everywhere, see `crate::math`), shared by the reference interpreter and the
    /// engine. NaN for a function of another arity.
    #[inline]
    pub fn apply1(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sqrt => x.sqrt(),
            Func::Abs => x.abs(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Atan2 | Func::Min | Func::Max | Func::Clamp => f64::NAN,
        }
    }

    /// A two-argument function's value; NaN for a function of another arity.
    #[inline]
    pub fn apply2(self, a: f64, b: f64) -> f64 {
        match self {
            Func::Atan2 => a.atan2(b),
            Func::Min => crate::math::min(a, b),
            Func::Max => crate::math::max(a, b),
            _ => f64::NAN,
        }
    }
}

/// Applies a binary operator to plain numbers.
pub fn apply_binary(op: BinOp, a: f64, b: f64) -> f64 {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powf(b),
    }
}
