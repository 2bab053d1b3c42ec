//! A readable text form of the Motion IR, stable for snapshots: one line per parameter, per
//! phase and per move, oscillator term or step target, joints by name, units written out.
//!
//! Expressions are printed with the fewest parentheses the ArithExpression precedence table
//! needs (`+ -` < `* /` < unary `-` < `^`, `^` right-associative), `t` for the time, sensors by
//! name (`gyro.x`), measured angles as `joint.LKnee`, parameters as `$A1` or `p3`, `abs` as
//! `|x|`. Numbers are printed so they read back as the same `f64`; an exact multiple of π such
//! as the folded `3*pi/2` is printed that way. Values equal to their defaults (sine phases −π/2
//! and π/2, robot gains) are not printed.

use super::{BinOp, Control, Expr, ExprKind, Func, Gains, Interp, LimitPolicy, Motion, Oscillator, Phase, Slot, Steps};
use crate::robot::Robot;
use std::f64::consts::FRAC_PI_2;
use std::fmt::Write;

pub fn print(m: &Motion, robot: &Robot) -> String {
    let p = Printer { m, robot };
    let mut out = String::new();
    let limits = match m.limits {
        LimitPolicy::Reject => "out-of-range constant targets are errors",
        LimitPolicy::Clamp => "out-of-range targets are clamped",
    };
    let control = match m.control {
        Control::Pid => "",
        Control::FcpStep => "; FCP's step control",
    };
    let _ = writeln!(out, "robot {}; {limits}{control}", m.robot);
    for param in &m.params {
        let _ = write!(out, "param {}", param_name(&param.name));
        match param.value {
            Some(v) => {
                let _ = write!(out, " = {}", num(v));
            }
            None => out.push_str(" (no value)"),
        }
        if let Some((lo, hi)) = param.range {
            let _ = write!(out, " in [{}, {}]", num(lo), num(hi));
        }
        out.push('\n');
    }
    for (i, phase) in m.phases.iter().enumerate() {
        let _ = write!(out, "phase {i}: ");
        match phase {
            Phase::Slot(s) => p.slot(&mut out, s),
            Phase::Steps(s) => p.steps(&mut out, s),
            Phase::Periodic(per) => {
                match &per.cycle {
                    Some(c) => {
                        let _ = writeln!(out, "periodic, cycle {} s", p.expr(c));
                    }
                    None => out.push_str("periodic, cycle = the longest period\n"),
                }
                for o in &per.oscillators {
                    p.oscillator(&mut out, o);
                }
            }
            Phase::Walk(w) => p.walk(&mut out, w),
        }
    }
    out
}

/// A parameter as written in expressions: `p3` for positional ones, `$name` for named ones.
pub fn param_name(name: &str) -> String {
    let positional = name.strip_prefix('p').is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()));
    if positional {
        name.to_string()
    } else {
        format!("${name}")
    }
}

/// A number as an expression that reads back as the same `f64`: `n*pi/d` when it is exactly
/// that (small n and d), else the shorter of plain and exponent notation.
pub fn num(v: f64) -> String {
    if let Some(form) = pi_multiple(v) {
        return form;
    }
    let (plain, exp) = (format!("{v}"), format!("{v:e}"));
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// `v` as `n*pi/d`, evaluated the way the expression reads: `(n·π)/d`.
fn pi_multiple(v: f64) -> Option<String> {
    for d in [1i32, 2, 3, 4, 6, 8, 12] {
        for n in (-48i32..=48).filter(|&n| n != 0 && gcd(n.unsigned_abs(), d.unsigned_abs()) == 1) {
            if (f64::from(n) * std::f64::consts::PI / f64::from(d)).to_bits() == v.to_bits() {
                let n = match n {
                    1 => "pi".to_string(),
                    -1 => "-pi".to_string(),
                    n => format!("{n}*pi"),
                };
                return Some(if d == 1 { n } else { format!("{n}/{d}") });
            }
        }
    }
    None
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

struct Printer<'a> {
    m: &'a Motion,
    robot: &'a Robot,
}

impl Printer<'_> {
    fn joint(&self, id: u32) -> String {
        self.robot.joint(id).map_or_else(|| format!("joint#{id}"), |j| j.name.clone())
    }

    fn walk(&self, out: &mut String, w: &super::Walk) {
        let _ = writeln!(out, "omnidirectional walk, gait phase {} + Ψ·s/0.02 rad, {} leg leads", self.expr(&w.phase), w.lead.name());
        for (name, e) in w.controls() {
            let unit = if name == "psi" {
                "rad per cycle"
            } else if name.starts_with('a') || name.starts_with('o') {
                "rad"
            } else {
                ""
            };
            let _ = writeln!(out, "  {name} = {}{}{unit}", self.expr(e), if unit.is_empty() { "" } else { " " });
        }
        for (side, leg) in super::odw::Side::BOTH.iter().zip(&w.legs) {
            let g = leg.geometry;
            let joints: Vec<String> = leg.joints.iter().map(|&j| self.joint(j)).collect();
            let _ = write!(
                out,
                "  {} leg {}: thigh {} m tilted {} rad, shank {} m tilted {} rad",
                side.name(),
                joints.join(" "),
                num(g.thigh),
                num(g.thigh_tilt),
                num(g.shank),
                num(g.shank_tilt)
            );
            self.gains(out, &w.gains);
            out.push('\n');
        }
    }

    fn slot(&self, out: &mut String, s: &Slot) {
        let name = s.name.as_ref().map(|n| format!(" {n:?}")).unwrap_or_default();
        let interp = match s.interp {
            Interp::Sine => "sine interpolation, unmoved joints hold",
            Interp::Linear => "linear interpolation, unmoved joints inactive",
        };
        let _ = writeln!(out, "slot{name} over {} s, {interp}", self.expr(&s.duration));
        for mv in &s.moves {
            let _ = write!(out, "  {} -> {} °", self.joint(mv.joint), self.expr(&mv.target));
            let default_phases = mv.phasei.as_const() == Some(-FRAC_PI_2) && mv.phasef.as_const() == Some(FRAC_PI_2);
            if s.interp == Interp::Sine && !default_phases {
                let _ = write!(out, ", phases {} .. {} rad", self.expr(&mv.phasei), self.expr(&mv.phasef));
            }
            if mv.shown_sign != 1.0 {
                let _ = write!(out, ", written ×{}", num(mv.shown_sign));
            }
            self.gains(out, &mv.gains);
            out.push('\n');
        }
    }

    fn steps(&self, out: &mut String, s: &Steps) {
        match s {
            Steps::Wait { cycles, .. } => {
                let _ = writeln!(out, "wait {} cycles", self.expr(cycles));
            }
            Steps::Moves { targets, gain, substeps, .. } => {
                out.push_str("steps");
                match gain {
                    Some(g) => {
                        let _ = write!(out, ", gain {} /s", self.expr(g));
                    }
                    None => out.push_str(", gain = default kp"),
                }
                if let Some(n) = substeps {
                    let _ = write!(out, ", {} sub-steps", self.expr(n));
                }
                out.push('\n');
                for t in targets {
                    let _ = writeln!(out, "  {} -> {} ° ± {} °", self.joint(t.joint), self.expr(&t.angle), self.expr(&t.tolerance));
                }
            }
        }
    }

    fn oscillator(&self, out: &mut String, o: &Oscillator) {
        let _ = write!(out, "  {} = sum of A·sin(2π/T·t + φ) + c", self.joint(o.joint));
        self.gains(out, &o.gains);
        out.push('\n');
        for t in &o.terms {
            let _ =
                writeln!(out, "    A {} °, T {} s, φ {} rad, c {} °", self.expr(&t.amplitude), self.expr(&t.period), self.expr(&t.phase), self.expr(&t.offset));
        }
    }

    fn gains(&self, out: &mut String, g: &Gains) {
        for (name, e) in [("kp", &g.kp), ("ki", &g.ki), ("kd", &g.kd)] {
            if let Some(e) = e {
                let _ = write!(out, ", {name} {}", self.expr(e));
            }
        }
    }

    fn expr(&self, e: &Expr) -> String {
        let mut out = String::new();
        self.write(&mut out, e, 1);
        out
    }

    /// Writes `e` where a node of precedence level `min` or tighter is expected.
    fn write(&self, out: &mut String, e: &Expr, min: u8) {
        if level(e) < min {
            out.push('(');
            self.write(out, e, 1);
            out.push(')');
            return;
        }
        match &e.kind {
            ExprKind::Const(v) => out.push_str(&num(*v)),
            ExprKind::Time => out.push('t'),
            ExprKind::Sensor(i) => match self.robot.sensors.get(*i as usize) {
                Some(s) => out.push_str(&s.name),
                None => {
                    let _ = write!(out, "sensor#{i}");
                }
            },
            ExprKind::JointAngle(j) => {
                let _ = write!(out, "{}{}", crate::vocab::JOINT_PREFIX, self.joint(*j));
            }
            ExprKind::Param(i) => match self.m.params.get(*i as usize) {
                Some(p) => out.push_str(&param_name(&p.name)),
                None => {
                    let _ = write!(out, "param#{i}");
                }
            },
            ExprKind::Neg(a) => {
                out.push('-');
                self.write(out, a, 3);
            }
            ExprKind::Binary(op, a, b) => {
                let (lmin, rmin) = match op {
                    BinOp::Add | BinOp::Sub => (1, 2),
                    BinOp::Mul | BinOp::Div => (2, 3),
                    BinOp::Pow => (5, 3),
                };
                self.write(out, a, lmin);
                match op {
                    BinOp::Add | BinOp::Sub => {
                        let _ = write!(out, " {} ", op.symbol());
                    }
                    _ => out.push_str(op.symbol()),
                }
                self.write(out, b, rmin);
            }
            ExprKind::Call(Func::Abs, args) if args.len() == 1 => {
                out.push('|');
                self.write(out, &args[0], 1);
                out.push('|');
            }
            ExprKind::Call(f, args) => {
                out.push_str(f.name());
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.write(out, a, 1);
                }
                out.push(')');
            }
        }
    }
}

/// The precedence level at which `e` is written: 1 `+ -`, 2 `* /` (and `n*pi/d`), 3 unary `-`
/// (and negative numbers, written with a sign), 4 `^`, 5 atoms.
fn level(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Binary(BinOp::Add | BinOp::Sub, ..) => 1,
        ExprKind::Binary(BinOp::Mul | BinOp::Div, ..) => 2,
        ExprKind::Neg(_) => 3,
        ExprKind::Const(v) if pi_multiple(*v).is_some_and(|f| f.contains('/') || f.contains('*')) => 2,
        ExprKind::Const(v) if v.is_sign_negative() => 3,
        ExprKind::Binary(BinOp::Pow, ..) => 4,
        _ => 5,
    }
}
