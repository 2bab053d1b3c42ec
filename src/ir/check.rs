//! Semantic checks on a lowered motion: joints moved twice, durations and periods, degenerate sine
//! interpolations, joint limits (constant targets and, by interval analysis, expressions over
//! declared sensor ranges), joint speeds of oscillators, and values that cannot be computed.

use super::eval::{self, Reads};
use super::interval::{self, Interval, Ranges};
use super::*;
use crate::diag::Diag;
use crate::robot::{Joint, Robot};

/// The FCP dialect's clamp idiom: a constant target outside the joint's range.
pub const CLAMPED: &str = "mdl::check::joint_limit_clamped";

/// Runs every check; `src` is the file the motion was lowered from (for quoting expressions).
/// Clamped targets are one warning for the file unless `each_clamp` asks for one per target.
pub fn check(m: &Motion, robot: &Robot, src: &str, each_clamp: bool, diags: &mut Vec<Diag>) {
    let sensors: Vec<Interval> = robot.sensors.iter().map(|s| Interval::new(s.min, s.max)).collect();
    let joints: Vec<Interval> = robot.joints.iter().map(|j| Interval::new(j.min, j.max)).collect();
    let params: Vec<Interval> = m.params.iter().map(param_range).collect();
    let clamps = std::cell::RefCell::new(Vec::new());
    let cx = Check { m, robot, src, sensors, joints, params, clamps };
    // An empty behavior after errors is their consequence, not news.
    let had_errors = diags.iter().any(Diag::is_error);
    if !had_errors && (m.phases.is_empty() || m.phases.iter().all(Phase::is_empty)) {
        diags.push(msg::empty_behavior(m.span));
    }
    for phase in &m.phases {
        match phase {
            Phase::Steps(s) => cx.steps(s, diags),
            Phase::Slot(s) => cx.slot(s, diags),
            Phase::Periodic(p) => cx.periodic(p, diags),
            Phase::Walk(w) => cx.walk(w, diags),
        }
    }
    let mut clamps = cx.clamps.into_inner();
    clamps.sort_by_key(|c| c.span.start);
    match clamps.as_slice() {
        [] => {}
        [one] if !each_clamp => diags.push(one.diag()),
        _ if each_clamp => diags.extend(clamps.iter().map(Clamp::diag)),
        all => diags.push(msg::joint_limits_clamped(all)),
    }
}

/// A constant target the runtime will clamp to its joint's range, in the author's convention.
struct Clamp {
    joint: String,
    value: f64,
    clamped: f64,
    lo: f64,
    hi: f64,
    span: crate::span::Span,
}

impl Clamp {
    fn diag(&self) -> Diag {
        msg::joint_limit_clamped(&self.joint, self.value, self.clamped, self.lo, self.hi, self.span)
    }
}

impl Phase {
    fn is_empty(&self) -> bool {
        match self {
            Phase::Steps(Steps::Moves { targets, .. }) => targets.is_empty(),
            Phase::Steps(Steps::Wait { .. }) => false,
            Phase::Slot(_) => false,
            Phase::Periodic(p) => p.oscillators.is_empty(),
            Phase::Walk(_) => false,
        }
    }
}

fn param_range(p: &Param) -> Interval {
    match (p.value, p.range) {
        (Some(v), Some((lo, hi))) => Interval::new(lo.min(v), hi.max(v)),
        (None, Some((lo, hi))) => Interval::new(lo, hi),
        (Some(v), None) => Interval::point(v),
        (None, None) => Interval::ALL,
    }
}

struct Check<'a> {
    m: &'a Motion,
    robot: &'a Robot,
    src: &'a str,
    sensors: Vec<Interval>,
    joints: Vec<Interval>,
    params: Vec<Interval>,
    /// Clamped targets, reported together at the end.
    clamps: std::cell::RefCell<Vec<Clamp>>,
}

impl Check<'_> {
    fn range(&self, e: &Expr, time: Interval) -> Interval {
        let r = Ranges { time, sensors: &self.sensors, joints: &self.joints, params: &self.params };
        interval::range(e, &r)
    }

    /// The value of an expression that reads nothing that changes, if it has one.
    fn value(&self, e: &Expr) -> Option<f64> {
        let r = self.range(e, Interval::ALL);
        (r.is_point() && eval::reads(e).is_static()).then_some(r.lo)
    }

    fn reads_missing_param(&self, e: &Expr) -> bool {
        let mut missing = false;
        eval::visit(e, &mut |n| {
            if let ExprKind::Param(i) = n.kind {
                missing |= self.m.params.get(i as usize).is_none_or(|p| p.value.is_none());
            }
        });
        missing
    }

    fn joint(&self, id: u32) -> &Joint {
        &self.robot.joints[id as usize]
    }

    fn quote(&self, e: &Expr) -> &str {
        self.src.get(e.span.range()).map(str::trim).filter(|s| !s.is_empty() && s.len() <= 60).unwrap_or("this expression")
    }

    /// Every expression must be computable: `sqrt(-1)` or `ln(0)` written with constants.
    fn finite(&self, e: &Expr, diags: &mut Vec<Diag>) -> bool {
        let mut ok = true;
        eval::visit(e, &mut |n| {
            if ok && !matches!(n.kind, ExprKind::Const(_)) && eval::reads(n) == Reads::default() {
                let v = eval::eval(n, &eval::Env::default());
                if !v.is_finite() {
                    diags.push(msg::not_finite(n.span, v));
                    ok = false;
                }
            }
        });
        ok
    }

    fn duplicates(&self, joints: impl Iterator<Item = (u32, Span)>, what: &str, diags: &mut Vec<Diag>) {
        let mut seen: Vec<(u32, Span)> = Vec::new();
        for (j, span) in joints {
            match seen.iter().find(|(s, _)| *s == j) {
                Some(&(_, first)) => diags.push(msg::duplicate_joint(&self.joint(j).name, what, span, first)),
                None => seen.push((j, span)),
            }
        }
    }

    fn positive(&self, e: &Expr, what: &str, unit: &str, diags: &mut Vec<Diag>) {
        if self.reads_missing_param(e) || !self.finite(e, diags) {
            return;
        }
        let r = self.range(e, Interval::ALL);
        if r.hi <= 0.0 {
            diags.push(msg::not_positive(what, self.quote(e), r.hi, unit, e.span, r.is_point()));
        } else if r.lo <= 0.0 {
            diags.push(msg::maybe_not_positive(what, self.quote(e), r.lo, unit, e.span));
        }
    }

    fn gains(&self, g: &Gains, diags: &mut Vec<Diag>) {
        for (name, e) in [("kp", &g.kp), ("ki", &g.ki), ("kd", &g.kd)] {
            if let Some(e) = e {
                if self.finite(e, diags) && self.range(e, Interval::ALL).hi < 0.0 {
                    diags.push(msg::negative_gain(name, e.span));
                }
            }
        }
    }

    /// The target of `joint` over `r`: an error or a warning when it leaves the joint's range.
    fn limit(&self, joint: u32, target: &Expr, time: Interval, shown_sign: f64, diags: &mut Vec<Diag>) {
        if !self.finite(target, diags) {
            return;
        }
        if self.reads_missing_param(target) {
            return; // reported as a missing parameter
        }
        let j = self.joint(joint);
        let r = self.range(target, time);
        let (lo, hi) = (j.min, j.max);
        if r.lo >= lo && r.hi <= hi {
            return;
        }
        // Word everything in the author's sign convention.
        let shown = |v: f64| shown_sign * v;
        let (slo, shi) = if shown_sign < 0.0 { (-hi, -lo) } else { (lo, hi) };
        let reads = eval::reads(target);
        if r.is_point() && reads.is_static() {
            let v = shown(r.lo);
            let clamped = v.clamp(slo, shi);
            match self.m.limits {
                LimitPolicy::Reject => diags.push(msg::joint_limit(&j.name, v, slo, shi, target.span)),
                LimitPolicy::Clamp => {
                    let clamp = Clamp { joint: j.name.clone(), value: v, clamped, lo: slo, hi: shi, span: target.span };
                    self.clamps.borrow_mut().push(clamp);
                }
            }
        } else {
            let (a, b) = (shown(r.lo).min(shown(r.hi)), shown(r.lo).max(shown(r.hi)));
            let reach = if b > shi { b } else { a };
            let stop = if b > shi { shi } else { slo };
            diags.push(msg::may_exceed_limit(self.quote(target), &j.name, reach, stop, slo, shi, target.span, reads.sensors || reads.joints));
        }
    }

    fn steps(&self, s: &Steps, diags: &mut Vec<Diag>) {
        match s {
            Steps::Wait { cycles, .. } => self.whole(cycles, "wait", 0.0, "cycles", diags),
            Steps::Moves { targets, gain, substeps, .. } => {
                self.duplicates(targets.iter().map(|t| (t.joint, t.span)), "sequence", diags);
                for t in targets {
                    self.limit(t.joint, &t.angle, Interval::ALL, 1.0, diags);
                    if self.finite(&t.tolerance, diags) && self.range(&t.tolerance, Interval::ALL).hi < 0.0 {
                        diags.push(msg::negative_tolerance(t.tolerance.span));
                    }
                }
                if let Some(g) = gain {
                    self.positive(g, "gain", "", diags);
                }
                if let Some(n) = substeps {
                    self.whole(n, "sub-step count", 1.0, "steps", diags);
                }
            }
        }
    }

    /// A count: a whole number, at least `min`.
    fn whole(&self, e: &Expr, what: &str, min: f64, unit: &str, diags: &mut Vec<Diag>) {
        if !self.finite(e, diags) {
            return;
        }
        if let Some(v) = self.value(e) {
            if v < min || v.fract() != 0.0 {
                diags.push(msg::bad_count(what, v, min, unit, e.span));
            }
        }
    }

    fn slot(&self, s: &Slot, diags: &mut Vec<Diag>) {
        self.duplicates(s.moves.iter().map(|m| (m.joint, m.span)), "slot", diags);
        if s.duration.as_const().is_some_and(f64::is_nan) {
            return; // missing `delta`, reported by the reader
        }
        self.positive(&s.duration, "slot duration", "s", diags);
        let d = self.range(&s.duration, Interval::ALL);
        let time = Interval::new(0.0, if d.hi > 0.0 { d.hi } else { f64::INFINITY });
        for mv in &s.moves {
            self.limit(mv.joint, &mv.target, time, mv.shown_sign, diags);
            self.gains(&mv.gains, diags);
            if s.interp == Interp::Sine {
                self.sine_interpolation(mv, diags);
            }
        }
    }

    /// Eq. 6.5 divides by sin φf − sin φi.
    fn sine_interpolation(&self, mv: &SlotMove, diags: &mut Vec<Diag>) {
        if !(self.finite(&mv.phasei, diags) && self.finite(&mv.phasef, diags)) {
            return;
        }
        if let (Some(pi), Some(pf)) = (self.value(&mv.phasei), self.value(&mv.phasef)) {
            if (pf.sin() - pi.sin()).abs() < 1e-9 {
                diags.push(msg::degenerate_sine(pi, pf, mv.phasei.span, mv.phasef.span, mv.span));
            }
        }
    }

    fn periodic(&self, p: &Periodic, diags: &mut Vec<Diag>) {
        self.duplicates(p.oscillators.iter().map(|o| (o.joint, o.joint_span)), "Fourier behavior", diags);
        if let Some(c) = &p.cycle {
            self.positive(c, "cycle duration", "s", diags);
        }
        for o in &p.oscillators {
            self.gains(&o.gains, diags);
            let mut ok = true;
            for t in &o.terms {
                ok &= [&t.amplitude, &t.period, &t.phase, &t.offset].iter().all(|e| self.finite(e, diags));
                if ok {
                    self.positive(&t.period, "period", "s", diags);
                }
            }
            if ok && !o.terms.is_empty() {
                self.oscillator(o, diags);
            }
        }
    }

    /// An omnidirectional walk: every control computable; Ψ in (0, π) rad per cycle; the
    /// durations of the stages positive (they divide); the amplitudes within ±0.5 rad.
    fn walk(&self, w: &Walk, diags: &mut Vec<Diag>) {
        self.gains(&w.gains, diags);
        let all = w.controls();
        if !all.iter().map(|(_, e)| *e).chain([&w.phase]).all(|e| self.finite(e, diags)) {
            return;
        }
        let time = Interval::new(0.0, f64::INFINITY);
        self.positive(&w.psi, "gait phase increment Ψ", "rad per cycle", diags);
        if !self.reads_missing_param(&w.psi) {
            let r = self.range(&w.psi, time);
            if r.hi >= std::f64::consts::PI {
                diags.push(msg::psi_too_large(self.quote(&w.psi), r.hi, r.lo >= std::f64::consts::PI, w.psi.span));
            }
        }
        for (name, e) in [("vshort", &w.vshort), ("vload", &w.vload), ("vswing", &w.vswing)] {
            self.positive(e, &format!("stage duration `{name}`"), "", diags);
        }
        for (name, e) in [("ar", &w.ar), ("ap", &w.ap), ("ay", &w.ay)] {
            if self.reads_missing_param(e) {
                continue;
            }
            let r = self.range(e, time);
            let reach = if r.hi.abs() > r.lo.abs() { r.hi } else { r.lo };
            if reach.abs() > MAX_WALK_AMPLITUDE {
                diags.push(msg::walk_amplitude(name, self.quote(e), reach, r.is_point() && eval::reads(e).is_static(), e.span));
            }
        }
    }

    fn oscillator(&self, o: &Oscillator, diags: &mut Vec<Diag>) {
        let j = self.joint(o.joint);
        let sum = o
            .terms
            .iter()
            .skip(1)
            .fold(term_expr(&o.terms[0]), |acc, t| Expr { kind: ExprKind::Binary(BinOp::Add, Box::new(acc), Box::new(term_expr(t))), span: o.span });
        let consts: Option<Vec<[f64; 4]>> =
            o.terms.iter().map(|t| Some([self.value(&t.amplitude)?, self.value(&t.period)?, self.value(&t.phase)?, self.value(&t.offset)?])).collect();
        match consts {
            // Constant terms: the extremes are reached; find them by sampling two seconds finely,
            // long enough for every period the NAO can follow.
            Some(terms) if terms.iter().all(|t| t[1] > 0.0) => {
                let (lo, hi, speed) = sample(&terms);
                if lo < j.min || hi > j.max {
                    let (reach, stop) = if hi > j.max { (hi, j.max) } else { (lo, j.min) };
                    diags.push(msg::oscillator_limit(&j.name, reach, stop, j.min, j.max, o.joint_span));
                }
                if speed > j.max_speed * 1.0001 {
                    diags.push(msg::speed_limit(&j.name, speed, j.max_speed, o.joint_span));
                }
            }
            Some(_) => {}
            None => self.limit(o.joint, &sum, Interval::new(0.0, f64::INFINITY), 1.0, diags),
        }
    }
}

/// The largest swing amplitude a walk may command (rad): beyond it the hip and ankle rolls leave
/// the NAO's ranges (25° inwards) at the swing's extremes, and the joints are clamped.
const MAX_WALK_AMPLITUDE: f64 = 0.5;

/// The IR of A·sin(2π/T·t + φ) + c, for interval analysis.
fn term_expr(t: &Term) -> Expr {
    let s = t.span;
    let b = |op, a: Expr, b: Expr| Expr { kind: ExprKind::Binary(op, Box::new(a), Box::new(b)), span: s };
    let omega = b(BinOp::Div, Expr::constant(std::f64::consts::TAU, s), t.period.clone());
    let arg = b(BinOp::Add, b(BinOp::Mul, omega, Expr { kind: ExprKind::Time, span: s }), t.phase.clone());
    let sin = Expr { kind: ExprKind::Call(Func::Sin, vec![arg]), span: s };
    b(BinOp::Add, b(BinOp::Mul, t.amplitude.clone(), sin), t.offset.clone())
}

/// Minimum, maximum and largest |derivative| (°/s) of Σ A·sin(2π/T·t + φ) + c over 0..2 s.
fn sample(terms: &[[f64; 4]]) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut speed) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let steps = 20_000;
    for i in 0..=steps {
        let t = 2.0 * i as f64 / steps as f64;
        let (mut f, mut df) = (0.0, 0.0);
        for &[a, period, phase, c] in terms {
            let w = std::f64::consts::TAU / period;
            f += a * (w * t + phase).sin() + c;
            df += a * w * (w * t + phase).cos();
        }
        lo = lo.min(f);
        hi = hi.max(f);
        speed = speed.max(df.abs());
    }
    (lo, hi, speed)
}

/// A number for a message: at most two decimals, no trailing zeros, `-0` shown as `0`.
pub fn num(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "∞".into() } else { "-∞".into() };
    }
    let s = format!("{:.2}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

mod msg {
    //! The wording of every check diagnostic.
    use super::num;
    use crate::diag::Diag;
    use crate::span::Span;

    pub fn empty_behavior(span: Span) -> Diag {
        Diag::warning("mdl::check::empty_behavior", "this behavior moves no joint", span, "nothing to run")
    }

    pub fn not_finite(span: Span, v: f64) -> Diag {
        let what = if v.is_nan() { "is not a number" } else { "is infinite" };
        Diag::error("mdl::check::not_finite", format!("this value {what}"), span, format!("evaluates to {}", if v.is_nan() { "NaN".into() } else { num(v) }))
            .with_help("check the arguments of `sqrt`, `ln`, `asin`, `acos` and the exponents of `^`")
    }

    pub fn duplicate_joint(joint: &str, what: &str, span: Span, first: Span) -> Diag {
        let (verb, noun) = if what == "Fourier behavior" { ("defined", "oscillator") } else { ("moved", "target") };
        Diag::error("mdl::check::duplicate_joint", format!("`{joint}` is {verb} twice in one {what}"), span, format!("{verb} again here"))
            .with_label(first, format!("first {verb} here"))
            .with_help(format!("a joint takes one {noun} per {what}; remove one, or check the joint id"))
    }

    pub fn not_positive(what: &str, quoted: &str, v: f64, unit: &str, span: Span, exact: bool) -> Diag {
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        let label = if exact { format!("{}{unit}", num(v)) } else { format!("at most {}{unit}", num(v)) };
        Diag::error(code(what), format!("the {what} `{quoted}` is not positive"), span, label).with_help(format!("a {what} must be greater than zero"))
    }

    pub fn maybe_not_positive(what: &str, quoted: &str, v: f64, unit: &str, span: Span) -> Diag {
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        Diag::warning(code(what), format!("the {what} `{quoted}` can be as small as {}{unit}", num(v)), span, "may be zero or negative")
            .with_help(format!("a {what} must be greater than zero; narrow the ranges it depends on"))
    }

    fn code(what: &str) -> &'static str {
        match what {
            "period" => "mdl::check::nonpositive_period",
            "gain" => "mdl::check::nonpositive_gain",
            _ => "mdl::check::nonpositive_duration",
        }
    }

    pub fn psi_too_large(quoted: &str, hi: f64, always: bool, span: Span) -> Diag {
        let message = if always {
            format!("the gait phase increment Ψ `{quoted}` is {} rad per cycle, half a gait cycle or more", num(hi))
        } else {
            format!("the gait phase increment Ψ `{quoted}` can reach {} rad per cycle, half a gait cycle or more", num(hi))
        };
        let d = if always {
            Diag::error("mdl::odw::psi_range", message, span, "too large")
        } else {
            Diag::warning("mdl::odw::psi_range", message, span, "may be too large")
        };
        d.with_help(
            "Ψ is added to the gait phase every 20 ms cycle: at π or more a leg's stages are skipped between two cycles; the thesis walks with 0.1 and 0.15",
        )
    }

    pub fn walk_amplitude(name: &str, quoted: &str, reach: f64, constant: bool, span: Span) -> Diag {
        let message = if constant {
            format!("the walk's amplitude `{name}` is {} rad", num(reach))
        } else {
            format!("the walk's amplitude `{name}` = `{quoted}` can reach {} rad", num(reach))
        };
        Diag::warning("mdl::odw::amplitude", message, span, "beyond ±0.5 rad")
            .with_help("amplitudes are in radians: beyond ±0.5 rad (29°) the swing takes the hip and ankle rolls out of their ranges, where they are clamped; the thesis walks with 0.25 and 0.07")
    }

    pub fn negative_gain(name: &str, span: Span) -> Diag {
        Diag::warning("mdl::check::negative_gain", format!("the PID gain `{name}` is negative"), span, "negative gain")
            .with_help("a negative gain drives the joint away from its target")
    }

    pub fn negative_tolerance(span: Span) -> Diag {
        Diag::error("mdl::check::negative_tolerance", "a tolerance cannot be negative", span, "negative tolerance (°)")
            .with_help("the tolerance is how close (in degrees) the joint must get to its target")
    }

    pub fn bad_count(what: &str, v: f64, min: f64, unit: &str, span: Span) -> Diag {
        Diag::error("mdl::check::bad_count", format!("the {what} must be a whole number of {unit}, at least {}", num(min)), span, format!("{} {unit}", num(v)))
    }

    pub fn degenerate_sine(pi: f64, pf: f64, si: Span, sf: Span, mv: Span) -> Diag {
        let (label_span, other) = if si == mv || si.is_empty() { (sf, None) } else { (si, Some(sf)) };
        let d = Diag::error(
            "mdl::check::degenerate_sine",
            format!("sin φf = sin φi (φi = {} rad, φf = {} rad): the sine interpolation divides by zero", num(pi), num(pf)),
            label_span,
            "these phases have the same sine",
        );
        let d = match other {
            Some(sf) if sf != mv => d.with_label(sf, "final phase"),
            _ => d,
        };
        d.with_help("eq. 6.5 divides by sin φf − sin φi; the defaults φi = -π/2, φf = π/2 start and end at rest")
    }

    pub fn joint_limit(joint: &str, v: f64, lo: f64, hi: f64, span: Span) -> Diag {
        let side = if v > hi { format!("above the {}° limit", num(hi)) } else { format!("below the {}° limit", num(lo)) };
        Diag::error("mdl::check::joint_limit", format!("target {}° is outside the range of `{joint}`", num(v)), span, format!("{}° is {side}", num(v)))
            .with_help(format!("`{joint}` moves from {}° to {}°", num(lo), num(hi)))
    }

    pub fn joint_limit_clamped(joint: &str, v: f64, clamped: f64, lo: f64, hi: f64, span: Span) -> Diag {
        Diag::warning(super::CLAMPED, format!("target {}° of `{joint}` will be clamped to {}°", num(v), num(clamped)), span, "outside the joint's range")
            .with_help(format!("`{joint}` moves from {}° to {}°; the runtime clips targets to that range", num(lo), num(hi)))
    }

    /// Every clamped target of a file as one warning: how many, on which joints, the first one
    /// shown (and the others too when there are at most three).
    pub fn joint_limits_clamped(all: &[super::Clamp]) -> Diag {
        const SHOWN: usize = 3;
        let mut joints: Vec<&str> = Vec::new();
        for c in all {
            if !joints.contains(&c.joint.as_str()) {
                joints.push(&c.joint);
            }
        }
        let names = joints.iter().map(|j| format!("`{j}`")).collect::<Vec<_>>().join(", ");
        let label = |c: &super::Clamp| format!("`{}`: {}° clamped to {}°", c.joint, num(c.value), num(c.clamped));
        let first = &all[0];
        let d = if all.len() <= SHOWN {
            let mut d =
                Diag::warning(super::CLAMPED, format!("{} targets will be clamped to their joint's range (on {names})", all.len()), first.span, label(first));
            for c in &all[1..] {
                d = d.with_label(c.span, label(c));
            }
            d
        } else {
            let more = format!("{}, and {} more", label(first), all.len() - 1);
            Diag::warning(super::CLAMPED, format!("{} targets will be clamped to their joint's range (on {names})", all.len()), first.span, more)
        };
        d.with_help("the runtime clips targets to their joint's range, as the FCP get-ups rely on; `--verbose` lists each target, `mdlc: allow(joint_limit_clamped)` in the file hides this")
    }

    #[allow(clippy::too_many_arguments)]
    pub fn may_exceed_limit(quoted: &str, joint: &str, reach: f64, stop: f64, lo: f64, hi: f64, span: Span, from_sensors: bool) -> Diag {
        let why = if from_sensors { " over the declared sensor ranges" } else { "" };
        Diag::warning(
            "mdl::check::may_exceed_limit",
            format!("`{quoted}` can reach {}° but `{joint}` stops at {}°", num(reach), num(stop)),
            span,
            format!("can reach {}°{why}", num(reach)),
        )
        .with_help(format!("`{joint}` moves from {}° to {}°; the target is clamped there at run time", num(lo), num(hi)))
    }

    pub fn oscillator_limit(joint: &str, reach: f64, stop: f64, lo: f64, hi: f64, span: Span) -> Diag {
        Diag::warning(
            "mdl::check::may_exceed_limit",
            format!("the oscillator of `{joint}` reaches {}° but the joint stops at {}°", num(reach), num(stop)),
            span,
            format!("reaches {}°", num(reach)),
        )
        .with_help(format!("`{joint}` moves from {}° to {}°; the target is clamped there at run time", num(lo), num(hi)))
    }

    pub fn speed_limit(joint: &str, speed: f64, max: f64, span: Span) -> Diag {
        Diag::warning(
            "mdl::check::speed_limit",
            format!("the oscillator of `{joint}` needs {}°/s but the joint turns at most {}°/s", num(speed), num(max)),
            span,
            format!("peaks at {}°/s", num(speed)),
        )
        .with_help("the joint will lag its target; lower an amplitude or lengthen a period")
    }
}
