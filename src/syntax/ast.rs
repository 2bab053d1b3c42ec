//! Surface syntax trees of the three languages and the FCP dialect. Every node keeps its span into
//! the file; nothing here is resolved against a robot (that is `lower`'s job).

use crate::span::Span;

// ---------------------------------------------------------------------------------------------
// ArithExpression (seed Appendix C.2)

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal, already converted; never infinite or NaN (the parser reports `1e400`).
    Number(f64),
    /// `pi`.
    Pi,
    /// A variable, possibly dotted: `t`, `gyro.x`, `joint.LKnee`.
    Var(String),
    /// `p<i>`: the i-th positional parameter.
    PosParam(u32),
    /// `$name`: a named parameter.
    NamedParam(String),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `|x|`.
    Abs(Box<Expr>),
    /// `name(args)`; the name is checked against the function table when lowering.
    Call {
        name: String,
        name_span: Span,
        args: Vec<Expr>,
    },
}

pub use crate::vocab::BinOp;

// ---------------------------------------------------------------------------------------------
// Step script (seed Appendix C.1)

#[derive(Clone, Debug, PartialEq, Default)]
pub struct StepScript {
    pub sequences: Vec<Sequence>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Sequence {
    /// `w<cycles>`: wait this many 20 ms cycles.
    Wait { cycles: Expr, span: Span },
    /// One line of `j<id> ...` moves run in parallel, with the optional `g<gain>` and `N<steps>`.
    Moves { moves: Vec<StepMove>, gain: Option<Expr>, substeps: Option<Expr>, span: Span },
}

impl Sequence {
    pub fn span(&self) -> Span {
        match self {
            Sequence::Wait { span, .. } | Sequence::Moves { span, .. } => *span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct StepMove {
    /// The joint id after `j`.
    pub joint: u32,
    /// The span of `j<id>`.
    pub joint_span: Span,
    pub angle: Expr,
    pub tolerance: Expr,
    /// The second degree of freedom of a universal joint: angle and tolerance.
    pub second: Option<(Expr, Expr)>,
    pub span: Span,
}

// ---------------------------------------------------------------------------------------------
// XML languages (seed C.2, C.3, and the FCP dialect)

/// Which slot language a `<behavior>` of slots is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Dialect {
    /// the thesis's slot XML: delta in ms, sine interpolation (seed joint ids, the raw server
    /// sign convention)
    Seed,
    /// FCPCodebase: delta in s, FCP joint ids, linear interpolation (ids 0..23, FCP's sign
    /// convention)
    Fcp,
}

/// A joint as written in an `id` or `joint` attribute, after entity expansion and trimming.
#[derive(Clone, Debug, PartialEq)]
pub struct JointRef {
    pub text: String,
    pub span: Span,
    /// The entity it came from (`&LKnee;` → `LKnee`), if the whole value was one reference.
    pub entity: Option<String>,
}

/// `<param name="A1" value="57.18" min="45" max="60"/>`: an mdlc extension declaring a named
/// parameter `$A1` with its default and optional range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamDecl {
    pub name: String,
    pub name_span: Span,
    pub value: Option<Expr>,
    pub min: Option<Expr>,
    pub max: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SlotBehavior {
    pub dialect: Dialect,
    pub name: Option<String>,
    /// `robot="t1"` on the root: the robot the behavior is written for.
    pub robot: Option<RobotName>,
    /// FCP dialect: `auto_head="1"` lets the runtime turn the head on its own during the behavior.
    pub auto_head: Option<bool>,
    /// `mirror="true"`: the behavior runs mirrored left ↔ right.
    pub mirror: Option<Flag>,
    pub params: Vec<ParamDecl>,
    pub slots: Vec<Slot>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    pub name: Option<String>,
    /// Duration: ms in the seed dialect, s in the FCP dialect. `None` when missing (reported).
    pub delta: Option<Expr>,
    pub moves: Vec<Move>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Move {
    pub joint: JointRef,
    pub angle: Option<Expr>,
    pub phasei: Option<Expr>,
    pub phasef: Option<Expr>,
    pub kp: Option<Expr>,
    pub ki: Option<Expr>,
    pub kd: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FourierBehavior {
    pub name: Option<String>,
    /// `robot="t1"` on the root: the robot the behavior is written for.
    pub robot: Option<RobotName>,
    /// `mirror="true"`: the behavior runs mirrored left ↔ right.
    pub mirror: Option<Flag>,
    pub params: Vec<ParamDecl>,
    /// The cycle duration `<delta>` (s), wherever it was written; each occurrence is kept so the
    /// checker can report disagreeing ones.
    pub deltas: Vec<Expr>,
    pub joints: Vec<FourierJoint>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FourierJoint {
    pub joint: JointRef,
    pub kp: Option<Expr>,
    pub ki: Option<Expr>,
    pub kd: Option<Expr>,
    pub sines: Vec<Sine>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sine {
    pub amplitude: Option<Expr>,
    pub period: Option<Expr>,
    pub phase: Option<Expr>,
    pub offset: Option<Expr>,
    pub span: Span,
}

/// An omnidirectional walk (`type="odw"`, thesis §6.4 and §7.2).
#[derive(Clone, Debug, PartialEq)]
pub struct OdwBehavior {
    pub name: Option<String>,
    pub robot: Option<RobotName>,
    pub mirror: Option<Flag>,
    pub params: Vec<ParamDecl>,
    pub walks: Vec<Walk>,
    pub span: Span,
}

/// One `<walk>`: its attributes as written (`None` where not given).
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    pub ar: Option<Expr>,
    pub ap: Option<Expr>,
    pub ay: Option<Expr>,
    pub psi: Option<Expr>,
    pub vshort: Option<Expr>,
    pub oshort: Option<Expr>,
    pub vload: Option<Expr>,
    pub vswing: Option<Expr>,
    pub oswing: Option<Expr>,
    pub phase: Option<Expr>,
    /// `lead="left|right"`: the leg that swings first, with the span of its value.
    pub lead: Option<(String, Span)>,
    pub kp: Option<Expr>,
    pub ki: Option<Expr>,
    pub kd: Option<Expr>,
    /// Where `<walk` ends: a mirrored file inserts `lead` there.
    pub name_span: Span,
    pub span: Span,
}

/// A root element's boolean attribute (`mirror="true"`), with its place in the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flag {
    pub on: bool,
    pub span: Span,
}

/// The value of a root element's `robot` attribute, with its place in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotName {
    pub name: String,
    pub span: Span,
}

/// A parsed file of any of the languages.
#[derive(Clone, Debug, PartialEq)]
pub enum File {
    Step(StepScript),
    Slot(SlotBehavior),
    Fourier(FourierBehavior),
    Odw(OdwBehavior),
}

impl File {
    /// Whether the root element asks to run the behavior mirrored (`mirror="true"`; XML files
    /// only).
    pub fn mirror(&self) -> Option<Flag> {
        match self {
            File::Step(_) => None,
            File::Slot(b) => b.mirror,
            File::Fourier(b) => b.mirror,
            File::Odw(b) => b.mirror,
        }
    }

    /// The robot the root element names (`robot="t1"`; XML files only).
    pub fn robot(&self) -> Option<&RobotName> {
        match self {
            File::Step(_) => None,
            File::Slot(b) => b.robot.as_ref(),
            File::Fourier(b) => b.robot.as_ref(),
            File::Odw(b) => b.robot.as_ref(),
        }
    }
}
