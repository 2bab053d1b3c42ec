//! The reference evaluator: plain recursion over the tree, written to be obviously right. The
//! checker uses it for constant folding; later stages test faster evaluators against it.

use super::{apply_binary, Expr, ExprKind};

/// Values of everything an expression can read.
#[derive(Clone, Copy, Debug, Default)]
pub struct Env<'a> {
    /// Seconds since the phase began.
    pub time: f64,
    /// By sensor index (`Robot::sensors`).
    pub sensors: &'a [f64],
    /// Measured joint angles in degrees, by joint id.
    pub joints: &'a [f64],
    /// By parameter index (`Motion::params`).
    pub params: &'a [f64],
}

/// Evaluates `e`. A read past the end of a slice gives NaN (the checker never builds such reads).
pub fn eval(e: &Expr, env: &Env) -> f64 {
    let read = |xs: &[f64], i: u32| xs.get(i as usize).copied().unwrap_or(f64::NAN);
    match &e.kind {
        ExprKind::Const(v) => *v,
        ExprKind::Time => env.time,
        ExprKind::Sensor(i) => read(env.sensors, *i),
        ExprKind::JointAngle(i) => read(env.joints, *i),
        ExprKind::Param(i) => read(env.params, *i),
        ExprKind::Neg(a) => -eval(a, env),
        ExprKind::Binary(op, a, b) => apply_binary(*op, eval(a, env), eval(b, env)),
        ExprKind::Call(f, args) => {
            let mut vals = [0.0; 3];
            for (v, a) in vals.iter_mut().zip(args) {
                *v = eval(a, env);
            }
            f.apply(&vals[..args.len().min(3)])
        }
    }
}

/// What an expression reads, beyond constants.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reads {
    pub time: bool,
    pub sensors: bool,
    pub joints: bool,
    pub params: bool,
}

impl Reads {
    /// True when the value is the same at every instant (it may still depend on parameters).
    pub fn is_static(self) -> bool {
        !(self.time || self.sensors || self.joints)
    }
}

pub fn reads(e: &Expr) -> Reads {
    let mut r = Reads::default();
    visit(e, &mut |e| match e.kind {
        ExprKind::Time => r.time = true,
        ExprKind::Sensor(_) => r.sensors = true,
        ExprKind::JointAngle(_) => r.joints = true,
        ExprKind::Param(_) => r.params = true,
        _ => {}
    });
    r
}

/// Calls `f` on every node, parents before children.
pub fn visit<'e>(e: &'e Expr, f: &mut impl FnMut(&'e Expr)) {
    f(e);
    match &e.kind {
        ExprKind::Neg(a) => visit(a, f),
        ExprKind::Binary(_, a, b) => {
            visit(a, f);
            visit(b, f);
        }
        ExprKind::Call(_, args) => args.iter().for_each(|a| visit(a, f)),
        _ => {}
    }
}
