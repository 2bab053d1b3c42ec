//! Lowering: surface syntax → the Motion IR, resolving joints, variables, functions and
//! parameters against a robot and folding constants. Every surface language ends here; the IR
//! does not know which one a motion came from.

mod expr;
pub mod mirror;
pub mod settings;

pub use expr::{JOINT_PREFIX, TIME};

use crate::diag::{did_you_mean, Diag};
use crate::ir::{self, Control, Expr, ExprKind, Gains, Interp, LimitPolicy, Motion, Phase};
use crate::robot::{Joint, Robot};
use crate::span::Span;
use crate::syntax::ast::{self, Dialect};
use std::f64::consts::FRAC_PI_2;

/// A parameter value given from outside the file (`--param NAME=VALUE`). `name` is `p3` or `3`
/// for a positional parameter, `A1` or `$A1` for a named one.
#[derive(Clone, Debug, PartialEq)]
pub struct Given {
    pub name: String,
    pub value: f64,
}

/// Lowers a parsed file. Returns `None` only when nothing meaningful could be lowered; errors are
/// in `diags` either way.
pub fn lower(file: &ast::File, robot: &Robot, given: &[Given], diags: &mut Vec<Diag>) -> Motion {
    let mut cx = Lower { robot, given, params: Vec::new(), reported: Vec::new(), diags };
    let control = match file {
        ast::File::Slot(b) if b.dialect == Dialect::Fcp => Control::FcpStep,
        _ => Control::Pid,
    };
    let (phases, span, limits) = match file {
        ast::File::Step(s) => (cx.steps(s), s.sequences.first().map_or(Span::default(), |q| q.span()), LimitPolicy::Reject),
        ast::File::Slot(b) => {
            cx.declare(&b.params);
            let limits = match b.dialect {
                Dialect::Seed => LimitPolicy::Reject,
                Dialect::Fcp => LimitPolicy::Clamp,
            };
            (b.slots.iter().map(|s| Phase::Slot(cx.slot(s, b.dialect))).collect(), b.span, limits)
        }
        ast::File::Fourier(b) => {
            cx.declare(&b.params);
            (vec![Phase::Periodic(cx.periodic(b))], b.span, LimitPolicy::Reject)
        }
        ast::File::Odw(b) => {
            cx.declare(&b.params);
            (cx.walk(b).map(|w| Phase::Walk(Box::new(w))).into_iter().collect(), b.span, LimitPolicy::Reject)
        }
    };
    cx.report_missing_params();
    let motion = Motion { robot: robot.name.clone(), params: cx.params, phases, limits, control, step_timeout: ir::DEFAULT_STEP_TIMEOUT, repeat: None, span };
    match file.mirror() {
        Some(f) if f.on && !robot.mirror_table => {
            cx.diags.push(msg::no_mirror_table(robot, f.span));
            motion
        }
        Some(f) if f.on => ir::mirror::mirror(&motion, robot),
        _ => motion,
    }
}

/// Lowers one expression on its own (tools and benchmarks): variables resolve against `robot`,
/// parameters take their values from `given` and are numbered in order of first use. Errors are
/// in `diags`.
pub fn expression(e: &ast::Expr, robot: &Robot, given: &[Given], diags: &mut Vec<Diag>) -> (Option<Expr>, Vec<ir::Param>) {
    let mut cx = Lower { robot, given, params: Vec::new(), reported: Vec::new(), diags };
    let lowered = cx.expr(e);
    cx.report_missing_params();
    (lowered, cx.params)
}

struct Lower<'a> {
    robot: &'a Robot,
    given: &'a [Given],
    params: Vec<ir::Param>,
    /// Parameters whose declaration was already reported as wrong.
    reported: Vec<String>,
    diags: &'a mut Vec<Diag>,
}

impl<'a> Lower<'a> {
    fn steps(&mut self, s: &ast::StepScript) -> Vec<Phase> {
        let mut phases = Vec::new();
        for seq in &s.sequences {
            let phase = match seq {
                ast::Sequence::Wait { cycles, span } => {
                    let Some(cycles) = self.expr(cycles) else { continue };
                    ir::Steps::Wait { cycles, span: *span }
                }
                ast::Sequence::Moves { moves, gain, substeps, span } => {
                    let targets = moves.iter().filter_map(|m| self.step_move(m)).collect();
                    let gain = gain.as_ref().and_then(|g| self.expr(g));
                    let substeps = substeps.as_ref().and_then(|n| self.expr(n));
                    ir::Steps::Moves { targets, gain, substeps, span: *span }
                }
            };
            phases.push(Phase::Steps(phase));
        }
        phases
    }

    fn step_move(&mut self, m: &ast::StepMove) -> Option<ir::StepTarget> {
        let Some(joint) = self.robot.joint(m.joint) else {
            self.diags.push(msg::unknown_joint_id(self.robot, m.joint, m.joint_span, "j"));
            return None;
        };
        if let Some((a, tolerance)) = &m.second {
            self.diags.push(msg::not_universal(joint, a.span.to(tolerance.span)));
            return None;
        }
        let angle = self.expr(&m.angle)?;
        let tolerance = self.expr(&m.tolerance)?;
        Some(ir::StepTarget { joint: joint.id, angle, tolerance, span: m.span })
    }

    fn slot(&mut self, s: &ast::Slot, dialect: Dialect) -> ir::Slot {
        // The seed writes delta in milliseconds, FCP in seconds; the IR uses seconds.
        let duration = match (&s.delta, dialect) {
            (Some(d), Dialect::Seed) => self.expr(d).map(|d| scale(d, 1e-3)),
            (Some(d), Dialect::Fcp) => self.expr(d),
            (None, _) => None,
        };
        let duration = duration.unwrap_or_else(|| Expr::constant(f64::NAN, s.span));
        let moves = s.moves.iter().filter_map(|m| self.slot_move(m, dialect)).collect();
        let interp = match dialect {
            Dialect::Seed => Interp::Sine,
            Dialect::Fcp => Interp::Linear,
        };
        ir::Slot { name: s.name.clone(), duration, interp, moves, span: s.span }
    }

    fn slot_move(&mut self, m: &ast::Move, dialect: Dialect) -> Option<ir::SlotMove> {
        let joint = self.joint(&m.joint, dialect);
        let target = m.angle.as_ref().and_then(|a| self.expr(a));
        let phasei = self.expr_or(&m.phasei, -FRAC_PI_2, m.span);
        let phasef = self.expr_or(&m.phasef, FRAC_PI_2, m.span);
        let gains = self.gains(&m.kp, &m.ki, &m.kd);
        let (joint, target, phasei, phasef) = (joint?, target?, phasei?, phasef?);
        let sign = match dialect {
            Dialect::Seed => 1.0,
            Dialect::Fcp => joint.fcp_sign,
        };
        // The IR is in the raw server convention: an FCP angle is re-signed here, once.
        let target = scale(target, sign);
        Some(ir::SlotMove { joint: joint.id, target, phasei, phasef, gains, shown_sign: sign, span: m.span })
    }

    fn periodic(&mut self, b: &ast::FourierBehavior) -> ir::Periodic {
        let mut cycle: Option<Expr> = None;
        for d in &b.deltas {
            let Some(d) = self.expr(d) else { continue };
            match &cycle {
                Some(first) if first.as_const().zip(d.as_const()).is_some_and(|(a, b)| a != b) => {
                    self.diags.push(msg::conflicting_delta(first.span, d.span));
                }
                Some(_) => {}
                None => cycle = Some(d),
            }
        }
        let oscillators = b.joints.iter().filter_map(|j| self.oscillator(j)).collect();
        ir::Periodic { cycle, oscillators, span: b.span }
    }

    fn oscillator(&mut self, j: &ast::FourierJoint) -> Option<ir::Oscillator> {
        let joint = self.joint(&j.joint, Dialect::Seed);
        let gains = self.gains(&j.kp, &j.ki, &j.kd);
        let mut terms = Vec::new();
        for s in &j.sines {
            let amplitude = s.amplitude.as_ref().and_then(|a| self.expr(a));
            let period = s.period.as_ref().and_then(|p| self.expr(p));
            let phase = self.expr_or(&s.phase, 0.0, s.span);
            let offset = self.expr_or(&s.offset, 0.0, s.span);
            if let (Some(amplitude), Some(period), Some(phase), Some(offset)) = (amplitude, period, phase, offset) {
                terms.push(ir::Term { amplitude, period, phase, offset, span: s.span });
            }
        }
        Some(ir::Oscillator { joint: joint?.id, joint_span: j.joint.span, terms, gains, span: j.span })
    }

    /// The one `<walk>` of an omnidirectional walk (the reader reported none or several), with
    /// Table 7.8's values where not written and the robot's legs.
    fn walk(&mut self, b: &ast::OdwBehavior) -> Option<ir::Walk> {
        let [w] = b.walks.as_slice() else { return None };
        let legs = match ir::odw::legs(self.robot) {
            Ok(legs) => Some(legs),
            Err(why) => {
                self.diags.push(msg::no_legs(self.robot, &why.to_string(), b.robot.as_ref().map_or(w.name_span, |r| r.span)));
                None
            }
        };
        let d = ir::odw::Controls::BEHNKE;
        let mut get = |e: &Option<ast::Expr>, default: f64| self.expr_or(e, default, w.name_span);
        let ar = get(&w.ar, 0.0);
        let ap = get(&w.ap, 0.0);
        let ay = get(&w.ay, 0.0);
        let vshort = get(&w.vshort, d.vshort);
        let oshort = get(&w.oshort, d.oshort);
        let vload = get(&w.vload, d.vload);
        let vswing = get(&w.vswing, d.vswing);
        let oswing = get(&w.oswing, d.oswing);
        let phase = get(&w.phase, ir::odw::DEFAULT_PHASE);
        let psi = w.psi.as_ref().and_then(|e| self.expr(e));
        let gains = self.gains(&w.kp, &w.ki, &w.kd);
        let lead = match w.lead.as_ref().map(|l| l.0.as_str()) {
            Some("right") => ir::odw::Side::Right,
            _ => ir::odw::Side::Left,
        };
        let legs = legs?.map(|(joints, geometry)| ir::WalkLeg { joints, geometry });
        Some(ir::Walk {
            ar: ar?,
            ap: ap?,
            ay: ay?,
            psi: psi?,
            vshort: vshort?,
            oshort: oshort?,
            vload: vload?,
            vswing: vswing?,
            oswing: oswing?,
            phase: phase?,
            lead,
            gains,
            legs,
            span: w.span,
        })
    }

    fn gains(&mut self, kp: &Option<ast::Expr>, ki: &Option<ast::Expr>, kd: &Option<ast::Expr>) -> Gains {
        Gains { kp: kp.as_ref().and_then(|e| self.expr(e)), ki: ki.as_ref().and_then(|e| self.expr(e)), kd: kd.as_ref().and_then(|e| self.expr(e)) }
    }

    fn expr_or(&mut self, e: &Option<ast::Expr>, default: f64, span: Span) -> Option<Expr> {
        match e {
            Some(e) => self.expr(e),
            None => Some(Expr::constant(default, span)),
        }
    }

    /// Resolves a joint attribute: a number is an id (seed or FCP numbering by dialect), anything
    /// else a name or alias.
    fn joint(&mut self, r: &ast::JointRef, dialect: Dialect) -> Option<&'a Joint> {
        match resolve_joint(self.robot, r, dialect) {
            Ok(j) => Some(j),
            Err(d) => {
                self.diags.push(d);
                None
            }
        }
    }

    /// Declares the `<param>`s of a file; their value and range must be constants.
    fn declare(&mut self, decls: &[ast::ParamDecl]) {
        // The readers drop repeated declarations (`mdl::syntax::duplicate_param`).
        for d in decls {
            let errors = self.diags.len();
            let value = d.value.as_ref().and_then(|e| self.constant(e));
            let min = d.min.as_ref().and_then(|e| self.constant(e));
            let max = d.max.as_ref().and_then(|e| self.constant(e));
            let reported = self.diags.len() > errors;
            let range = match (min, max, &d.min, &d.max) {
                (Some(lo), Some(hi), _, _) if lo <= hi => Some((lo, hi)),
                (Some(lo), Some(hi), Some(a), Some(b)) => {
                    self.diags.push(msg::reversed_param_range(&d.name, lo, hi, a.span.to(b.span)));
                    None
                }
                (None, None, None, None) => None,
                _ if reported => None,
                (_, _, min, max) => {
                    let span = min.as_ref().or(max.as_ref()).map_or(d.span, |e| e.span);
                    self.diags.push(msg::half_param_range(&d.name, span));
                    None
                }
            };
            let given = self.given_value(&d.name);
            if reported && given.is_none() {
                // Its value was already reported; "has no value" later would say it twice.
                self.reported.push(d.name.clone());
            }
            let value = given.or(value);
            self.params.push(ir::Param { name: d.name.clone(), value, range, span: d.name_span, used_at: None });
        }
    }

    /// A parameter's value from the command line.
    fn given_value(&self, name: &str) -> Option<f64> {
        self.given.iter().rev().find(|g| param_key(&g.name) == param_key(name)).map(|g| g.value)
    }

    /// The index of parameter `name`, first used at `span`, creating it if it was not declared.
    fn param(&mut self, name: &str, span: Span) -> u32 {
        let i = match self.params.iter().position(|p| p.name == name) {
            Some(i) => i,
            None => {
                let value = self.given_value(name);
                self.params.push(ir::Param { name: name.to_string(), value, range: None, span, used_at: None });
                self.params.len() - 1
            }
        };
        self.params[i].used_at.get_or_insert(span);
        i as u32
    }

    fn report_missing_params(&mut self) {
        for p in self.params.iter().filter(|p| !self.reported.contains(&p.name)) {
            if let (None, Some(at)) = (p.value, p.used_at) {
                self.diags.push(msg::missing_param(&p.name, at));
            }
        }
    }
}

/// Whether `--param` `given` fits the parameters of the files it is given to: it names one, and
/// its value lies in that one's declared range. The error says why not.
pub fn check_given(given: &Given, params: &[ir::Param]) -> Result<(), GivenError> {
    let key = param_key(&given.name);
    let Some(p) = params.iter().find(|p| param_key(&p.name) == key) else {
        let params = params.iter().map(|p| shown_param(&p.name)).collect();
        return Err(GivenError::NoSuchParam { given: given.name.clone(), params });
    };
    match p.range {
        Some((lo, hi)) if !(lo..=hi).contains(&given.value) => {
            Err(GivenError::OutOfRange { given: given.name.clone(), value: given.value, param: shown_param(&p.name), range: (lo, hi) })
        }
        _ => Ok(()),
    }
}

/// Why a `--param` does not fit the files it is given to ([`check_given`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GivenError {
    /// It names none of the files' parameters (`params`: theirs, as the files write them).
    #[error("--param {given}: no such parameter (parameters: {})", if .params.is_empty() { "none".to_string() } else { .params.join(", ") })]
    NoSuchParam { given: String, params: Vec<String> },
    /// Its value lies outside the range the parameter `param` declares.
    #[error("--param {given}={value}: outside the range {} to {} declared for `{param}`", .range.0, .range.1)]
    OutOfRange { given: String, value: f64, param: String, range: (f64, f64) },
}

/// A parameter as a file writes it: `p3`, `$depth`.
fn shown_param(name: &str) -> String {
    let key = param_key(name);
    match key.strip_prefix('p').filter(|i| !i.is_empty() && i.bytes().all(|b| b.is_ascii_digit())) {
        Some(_) => key,
        None => format!("${key}"),
    }
}

/// Positional parameters may be given as `3`, `p3`; named ones as `A1` or `$A1`.
fn param_key(name: &str) -> String {
    let name = name.strip_prefix('$').unwrap_or(name);
    if name.bytes().all(|b| b.is_ascii_digit()) && !name.is_empty() {
        format!("p{name}")
    } else {
        name.to_string()
    }
}

/// The joint a reference names: a number is an id in the dialect's numbering (the seed's, or
/// FCP's), anything else a name or alias.
fn resolve_joint<'r>(robot: &'r Robot, r: &ast::JointRef, dialect: Dialect) -> Result<&'r Joint, Diag> {
    match r.text.parse::<u32>() {
        Ok(id) => match dialect {
            Dialect::Seed => robot.joint(id).ok_or_else(|| msg::unknown_joint_id(robot, id, r.span, "")),
            Dialect::Fcp => robot.fcp_joint(id).ok_or_else(|| msg::unknown_fcp_id(robot, id, r.span)),
        },
        Err(_) => robot.joint_by_name(&r.text).ok_or_else(|| msg::unknown_joint_name(robot, r)),
    }
}

fn scale(e: Expr, factor: f64) -> Expr {
    if factor == 1.0 {
        return e;
    }
    let span = e.span;
    expr::fold(ExprKind::Binary(ast::BinOp::Mul, Box::new(e), Box::new(Expr::constant(factor, span))), span)
}

mod msg {
    //! The wording of every lowering diagnostic.
    use super::*;
    use crate::ir::Func;

    fn id_range(ids: impl Iterator<Item = u32>) -> String {
        let ids: Vec<u32> = ids.collect();
        match (ids.iter().min(), ids.iter().max()) {
            (Some(lo), Some(hi)) => format!("ids run from {lo} to {hi}"),
            _ => "it has no joints".to_string(),
        }
    }

    pub fn unknown_joint_id(robot: &Robot, id: u32, span: Span, prefix: &str) -> Diag {
        Diag::error("mdl::lower::unknown_joint", format!("`{}` has no joint with id {id}", robot.name), span, format!("`{prefix}{id}` is not a joint"))
            .with_help(format!("on `{}` {}", robot.name, id_range(robot.joints.iter().map(|j| j.id))))
    }

    pub fn unknown_fcp_id(robot: &Robot, id: u32, span: Span) -> Diag {
        Diag::error("mdl::lower::unknown_joint", format!("`{}` has no joint with FCP id {id}", robot.name), span, "not an FCP joint id").with_help(format!(
            "in the FCP dialect {} on `{}` (toes 22 and 23 exist on `nao4` only)",
            id_range(robot.joints.iter().filter_map(|j| j.fcp_id)),
            robot.name
        ))
    }

    pub fn unknown_joint_name(robot: &Robot, r: &ast::JointRef) -> Diag {
        let what = if r.entity.is_some() { "entity" } else { "joint" };
        // An entity's fix keeps it an entity (`&LAnkle1;`); the span is the whole reference.
        let entity = r.entity.is_some();
        Diag::error("mdl::lower::unknown_joint", format!("`{}` has no joint named `{}`", robot.name, r.text), r.span, format!("unknown {what}"))
            .with_suggested_fix(did_you_mean(&r.text, robot.names()), r.span, |s| if entity { format!("&{s};") } else { s.to_string() })
    }

    pub fn not_universal(joint: &Joint, span: Span) -> Diag {
        Diag::error(
            "mdl::lower::not_universal",
            format!("`{}` is a hinge joint, but this move gives it a second degree of freedom", joint.name),
            span,
            "a universal joint's second angle and tolerance",
        )
        .with_help("a hinge move takes two arguments: the target angle and its tolerance, in degrees")
    }

    pub fn no_legs(robot: &Robot, why: &str, span: Span) -> Diag {
        Diag::error(
            "mdl::odw::no_legs",
            format!("the omnidirectional walk cannot drive the legs of robot `{}`", robot.name),
            span,
            "for this robot",
        )
        .with_help(format!(
            "{why}; the walk's leg kinematics needs NAO legs (joints `llj1` … `rlj6`: a 45° hip yaw-pitch, hip roll and pitch, knee, ankle pitch and roll) and the robot's MJCF model for their lengths: use `nao` … `nao4`"
        ))
    }

    pub fn no_mirror_table(robot: &Robot, span: Span) -> Diag {
        Diag::error(
            "mdl::lower::no_mirror_table",
            format!("robot `{}` has no mirror table, so the behavior cannot run mirrored", robot.name),
            span,
            "mirrored on which joints?",
        )
        .with_help("give the robot file's joints `mirror = \"<the other side's joint>\"` and `mirror_sign` (src/robot/mod.rs), as robots/nao0/robot.toml does, or leave `mirror` out")
    }

    pub fn conflicting_delta(first: Span, second: Span) -> Diag {
        Diag::error("mdl::lower::conflicting_delta", "the cycle duration `<delta>` is given twice with different values", second, "this differs")
            .with_label(first, "first given here")
            .with_help("a Fourier behavior has one cycle duration; keep one `<delta>`")
    }

    pub fn reversed_param_range(name: &str, lo: f64, hi: f64, span: Span) -> Diag {
        Diag::error(
            "mdl::lower::param_range",
            format!("parameter `${name}` has min {} above max {}", crate::ir::check::num(lo), crate::ir::check::num(hi)),
            span,
            "reversed range",
        )
    }

    pub fn half_param_range(name: &str, span: Span) -> Diag {
        Diag::error("mdl::lower::param_range", format!("parameter `${name}` has only one of `min` and `max`"), span, "incomplete range")
            .with_help("give both `min` and `max`, or neither")
    }

    pub fn missing_param(name: &str, at: Span) -> Diag {
        let (shown, how) = match name.strip_prefix('p').filter(|i| i.bytes().all(|b| b.is_ascii_digit())) {
            Some(i) => (format!("p{i}"), format!("pass `--param {i}=VALUE`")),
            None => (format!("${name}"), format!("declare `<param name=\"{name}\" value=\"...\"/>` or pass `--param {name}=VALUE`")),
        };
        Diag::error("mdl::lower::missing_param", format!("parameter `{shown}` is used but has no value"), at, "used here").with_help(how)
    }

    pub fn unknown_variable(name: &str, span: Span, robot: &str) -> Diag {
        let label = match name.strip_prefix(super::JOINT_PREFIX) {
            Some(joint) => format!("`{robot}` has no joint `{joint}`"),
            None => format!("`{robot}` has no such sensor"),
        };
        Diag::error("mdl::lower::unknown_variable", format!("unknown variable `{name}`"), span, label)
            .with_help("variables are `t` (s), the robot's sensors (`mdlc robot` lists them) and `joint.<name>` (°)")
    }

    pub fn unknown_function(name: &str, span: Span) -> Diag {
        let d = Diag::error("mdl::lower::unknown_function", format!("unknown function `{name}`"), span, "not a function");
        match did_you_mean(name, Func::ALL.iter().map(|f| f.name())) {
            Some(s) => d.with_suggested_fix(Some(s), span, str::to_string),
            None => d.with_help(format!("the functions are {}", Func::ALL.iter().map(|f| format!("`{}`", f.name())).collect::<Vec<_>>().join(", "))),
        }
    }

    pub fn wrong_arity(f: Func, given: usize, span: Span) -> Diag {
        let n = f.arity();
        Diag::error(
            "mdl::lower::wrong_arity",
            format!("`{}` takes {n} argument{}, but {given} {} given", f.name(), if n == 1 { "" } else { "s" }, if given == 1 { "was" } else { "were" }),
            span,
            format!("{given} argument{}", if given == 1 { "" } else { "s" }),
        )
        .with_help(format!("write `{}`", signature(f)))
    }

    fn signature(f: Func) -> String {
        let args = match f {
            Func::Atan2 => "y, x",
            Func::Min | Func::Max => "a, b",
            Func::Clamp => "x, lo, hi",
            _ => "x",
        };
        format!("{}({args})", f.name())
    }

    pub fn division_by_zero(span: Span) -> Diag {
        Diag::error("mdl::lower::division_by_zero", "division by zero", span, "this is always 0")
            .with_help("the divisor is a constant zero; the value would be infinite or NaN")
    }

    pub fn not_constant(span: Span) -> Diag {
        Diag::error("mdl::lower::not_constant", "a parameter's value and range must be constants", span, "this reads a sensor, the time or a parameter")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(name: &str, range: Option<(f64, f64)>) -> ir::Param {
        ir::Param { name: name.into(), value: None, range, span: Span::default(), used_at: None }
    }

    #[test]
    fn a_given_parameter_must_name_one_and_stay_in_its_range() {
        let params = [param("p3", None), param("depth", Some((0.0, 20.0)))];
        let given = |name: &str, value| Given { name: name.into(), value };
        for ok in [given("3", 1e6), given("p3", -1.0), given("depth", 0.0), given("$depth", 20.0)] {
            assert_eq!(check_given(&ok, &params), Ok(()), "{ok:?}");
        }
        let message = |g: &Given, params: &[ir::Param]| check_given(g, params).map_err(|e| e.to_string());
        assert_eq!(message(&given("dept", 1.0), &params), Err("--param dept: no such parameter (parameters: p3, $depth)".to_string()));
        assert_eq!(message(&given("depth", 20.5), &params), Err("--param depth=20.5: outside the range 0 to 20 declared for `$depth`".to_string()));
        assert!(matches!(check_given(&given("depth", 20.5), &params), Err(GivenError::OutOfRange { range: (0.0, 20.0), .. })));
        assert!(matches!(check_given(&given("p4", 1.0), &params), Err(GivenError::NoSuchParam { .. })));
        assert_eq!(message(&given("x", 1.0), &[]), Err("--param x: no such parameter (parameters: none)".to_string()));
    }
}
