//! A motion mirrored through the robot's sagittal plane, by its mirror table (`Joint::mirror`,
//! `Joint::mirror_sign`; `SensorDecl::mirror`): what the left leg did the right leg does.
//!
//! In the raw convention of the IR a joint's target goes to its mirror joint times the pair's
//! sign; so does every value that stands for an angle of that joint (a Fourier term's amplitude
//! and offset). Expressions read the mirrored world: the measured angle of a joint becomes its
//! mirror's times the sign, a sensor its mirror's times the sensor's sign. Durations, phases,
//! gains and tolerances are not angles of a joint and stay as written.

use super::{Expr, ExprKind, Motion, Oscillator, Phase, SlotMove, StepTarget, Steps};
use crate::robot::Robot;

/// `m` mirrored on `robot` (whose mirror table the caller has checked exists).
pub fn mirror(m: &Motion, robot: &Robot) -> Motion {
    let mx = Mirror { robot, fcp: m.limits == super::LimitPolicy::Clamp };
    let phases = m.phases.iter().map(|p| mx.phase(p)).collect();
    Motion { phases, ..m.clone() }
}

struct Mirror<'r> {
    robot: &'r Robot,
    /// FCP motions word diagnostics in FCP's re-signed convention (`SlotMove::shown_sign`).
    fcp: bool,
}

impl Mirror<'_> {
    /// The mirror joint of `j` and the pair's sign.
    fn joint(&self, j: u32) -> (u32, f64) {
        self.robot.joint(j).map_or((j, 1.0), |j| (j.mirror, j.mirror_sign))
    }

    fn phase(&self, p: &Phase) -> Phase {
        match p {
            Phase::Steps(Steps::Moves { targets, gain, substeps, span }) => Phase::Steps(Steps::Moves {
                targets: targets.iter().map(|t| self.step_target(t)).collect(),
                gain: gain.as_ref().map(|e| self.expr(e)),
                substeps: substeps.as_ref().map(|e| self.expr(e)),
                span: *span,
            }),
            Phase::Steps(Steps::Wait { cycles, span }) => Phase::Steps(Steps::Wait { cycles: self.expr(cycles), span: *span }),
            Phase::Slot(s) => {
                let mut s = s.clone();
                s.duration = self.expr(&s.duration);
                s.moves = s.moves.iter().map(|mv| self.slot_move(mv)).collect();
                Phase::Slot(s)
            }
            Phase::Periodic(p) => {
                let mut p = p.clone();
                p.cycle = p.cycle.as_ref().map(|e| self.expr(e));
                p.oscillators = p.oscillators.iter().map(|o| self.oscillator(o)).collect();
                Phase::Periodic(p)
            }
            // The other side: the sideways and turning amplitudes negated, the other leg leading
            // (the joints stay: each leg is solved as itself).
            Phase::Walk(w) => {
                let mut w = w.clone();
                w.ar = signed(-1.0, self.expr(&w.ar));
                w.ay = signed(-1.0, self.expr(&w.ay));
                for e in [&mut w.ap, &mut w.psi, &mut w.vshort, &mut w.oshort, &mut w.vload, &mut w.vswing, &mut w.oswing, &mut w.phase] {
                    *e = self.expr(e);
                }
                w.gains = self.gains(&w.gains);
                w.lead = match w.lead {
                    super::odw::Side::Left => super::odw::Side::Right,
                    super::odw::Side::Right => super::odw::Side::Left,
                };
                Phase::Walk(w)
            }
        }
    }

    fn step_target(&self, t: &StepTarget) -> StepTarget {
        let (joint, sign) = self.joint(t.joint);
        StepTarget { joint, angle: signed(sign, self.expr(&t.angle)), tolerance: self.expr(&t.tolerance), span: t.span }
    }

    fn slot_move(&self, mv: &SlotMove) -> SlotMove {
        let (joint, sign) = self.joint(mv.joint);
        let shown_sign = if self.fcp { self.robot.joint(joint).map_or(1.0, |j| j.fcp_sign) } else { mv.shown_sign };
        SlotMove {
            joint,
            target: signed(sign, self.expr(&mv.target)),
            phasei: self.expr(&mv.phasei),
            phasef: self.expr(&mv.phasef),
            gains: self.gains(&mv.gains),
            shown_sign,
            span: mv.span,
        }
    }

    fn oscillator(&self, o: &Oscillator) -> Oscillator {
        let (joint, sign) = self.joint(o.joint);
        let terms = o
            .terms
            .iter()
            .map(|t| super::Term {
                amplitude: signed(sign, self.expr(&t.amplitude)),
                period: self.expr(&t.period),
                phase: self.expr(&t.phase),
                offset: signed(sign, self.expr(&t.offset)),
                span: t.span,
            })
            .collect();
        Oscillator { joint, joint_span: o.joint_span, terms, gains: self.gains(&o.gains), span: o.span }
    }

    fn gains(&self, g: &super::Gains) -> super::Gains {
        let f = |e: &Option<Expr>| e.as_ref().map(|e| self.expr(e));
        super::Gains { kp: f(&g.kp), ki: f(&g.ki), kd: f(&g.kd) }
    }

    /// `e` read in the mirrored world.
    fn expr(&self, e: &Expr) -> Expr {
        let kind = match &e.kind {
            ExprKind::JointAngle(j) => {
                let (m, sign) = self.joint(*j);
                return signed(sign, Expr { kind: ExprKind::JointAngle(m), span: e.span });
            }
            ExprKind::Sensor(k) => {
                let (m, sign) = self.robot.sensors.get(*k as usize).map_or((*k, 1.0), |s| (s.mirror, s.mirror_sign));
                return signed(sign, Expr { kind: ExprKind::Sensor(m), span: e.span });
            }
            // Through `signed`, so that a mirrored negation of a negated read folds away.
            ExprKind::Neg(a) => return Expr { span: e.span, ..signed(-1.0, self.expr(a)) },
            ExprKind::Binary(op, a, b) => ExprKind::Binary(*op, Box::new(self.expr(a)), Box::new(self.expr(b))),
            ExprKind::Call(f, args) => ExprKind::Call(*f, args.iter().map(|a| self.expr(a)).collect()),
            k @ (ExprKind::Const(_) | ExprKind::Time | ExprKind::Param(_)) => k.clone(),
        };
        Expr { kind, span: e.span }
    }
}

/// `sign × e`: `e` itself, or negated (a constant folded, a negation undone).
fn signed(sign: f64, e: Expr) -> Expr {
    if sign > 0.0 {
        return e;
    }
    match e.kind {
        ExprKind::Const(v) => Expr::constant(-v, e.span),
        ExprKind::Neg(inner) => *inner,
        kind => {
            let span = e.span;
            Expr { kind: ExprKind::Neg(Box::new(Expr { kind, span })), span }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver;

    fn motion(src: &str, robot: &Robot) -> Motion {
        let checked = driver::check(src.as_bytes(), robot, &driver::Options::default());
        checked.motion.expect("the file lowers")
    }

    #[test]
    fn twice_mirrored_is_the_motion() {
        let nao = Robot::builtin("nao").unwrap();
        let src = r#"<behavior name="b" type="slot"><slot name="a" delta="500">
            <move id="LThigh1" angle="10 + gyro.y / 4 - joint.RKnee" kp="3"/><move id="Head1" angle="-20"/><move id="RKnee" angle="-40"/>
        </slot></behavior>"#;
        let m = motion(src, &nao);
        let once = mirror(&m, &nao);
        assert_ne!(once, m);
        assert_eq!(mirror(&once, &nao), m);
        let Phase::Slot(s) = &once.phases[0] else { panic!() };
        // LThigh1 → RThigh1 negated: −(10 + (−gyro.y)/4 − joint.LKnee); Head1 → itself negated;
        // RKnee → LKnee as it is.
        let names: Vec<&str> = s.moves.iter().map(|mv| nao.joints[mv.joint as usize].name.as_str()).collect();
        assert_eq!(names, ["RThigh1", "Head1", "LKnee"]);
        assert_eq!(s.moves[1].target.as_const(), Some(20.0));
        assert_eq!(s.moves[2].target.as_const(), Some(-40.0));
        let pretty = crate::ir::pretty::print(&once, &nao);
        assert!(pretty.contains("RThigh1"), "{pretty}");
    }
}
