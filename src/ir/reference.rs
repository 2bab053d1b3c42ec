//! The reference engine: a slow, plainly written interpreter of a [`Motion`] that implements
//! docs/semantics.md tick by tick, with the same interface as `vm::Engine`. It walks the IR with
//! [`eval`] and allocates freely; the differential tests hold the bytecode engine to it. It shares
//! nothing with `vm::engine` but the types of `vm` (and `crate::math`, `Func::apply`): two
//! independent implementations of one page.
//!
//! Where docs/semantics.md names a rule, the code below says which (the page is the spec; the
//! readings this file first made were written into it). Sensor values come in `Robot::sensors`
//! order (the IR's `Sensor(i)`), not `Program::sensors`.

use super::eval::{eval, Env};
use super::{Control, Expr, Gains, Interp, Motion, Periodic, Phase, Repeat, Slot, Steps};
use crate::robot::Robot;
use crate::runtime::{Commands, Config, JointCommand, Sensors, CYCLE, TIME_EPS};

/// The reference engine for one motion (after an optional preparation motion, and before an
/// optional one that follows it).
pub struct Reference {
    prep: Option<Behavior>,
    main: Behavior,
    then: Option<Behavior>,
    config: Config,
    limits: Vec<Limits>,
    /// The robot's default gains (kp, ki, kd).
    defaults: [f64; 3],
    stage: Stage,
    /// The phase to run next (or running) in the current stage's behavior.
    phase: usize,
    /// How many times the running behavior (the main one, or the one after it) has started.
    repetition: u32,
    running: Option<Running>,
    /// The engine's clock (s): the server's time, or its own when the server's is unusable.
    clock: Option<f64>,
    main_start: Option<f64>,
    joints: Vec<JointState>,
    /// The phase reported (the last one run).
    shown_phase: usize,
    /// The main behavior, periodic, has completed a gait cycle (Figure 6.1: it is finished).
    cycled: bool,
    /// Where an FCP slot after the first starts each joint: the angles measured when the
    /// behavior started, each replaced by the target as written of the last slot that named it.
    chain: Vec<f64>,
}

/// "Time limits": a limit is reached at the first tick where `(t + T) + ε ≥ limit`, with
/// ε = `TIME_EPS`; a limit that is NaN is reached at once, +∞ never.
fn reached(s: f64, limit: f64) -> bool {
    if limit.is_nan() {
        return true;
    }
    s + TIME_EPS >= limit
}

struct Behavior {
    motion: Motion,
    /// Parameter values by index; a parameter without a value reads as NaN.
    params: Vec<f64>,
    periodic: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Prep,
    Main,
    Then,
    Done,
}

#[derive(Clone, Copy)]
struct Limits {
    min: f64,
    max: f64,
    max_speed: f64,
}

/// A phase that has started.
struct Running {
    /// τstart (s).
    start: f64,
    /// θi: every joint's measured angle at the phase's first tick (°).
    theta_i: Vec<f64>,
    /// Ticks run so far, this one included.
    ticks: u32,
    init: Init,
}

/// What a phase evaluated once, at its first tick.
enum Init {
    /// δ (s).
    Slot { delta: f64 },
    /// N, and the sub-step j being run (1..=N).
    Steps { substeps: u32, sub: u32 },
    /// n (cycles).
    Wait { cycles: f64 },
    /// One gait cycle (s).
    Periodic { cycle: f64 },
}

/// What drives one joint at this tick.
#[derive(Clone, Copy)]
enum Drive {
    /// A computed target (°), its analytic velocity (°/s) and the PID gains.
    Move {
        pos: f64,
        vel: f64,
        gains: [f64; 3],
    },
    /// Keep the last target, velocity 0.
    Hold,
    Inactive,
}

/// Per joint: whether it was ever commanded, its last good output, and its PID state.
#[derive(Clone)]
struct JointState {
    commanded: bool,
    target: f64,
    velocity: f64,
    command: f64,
    gains: [f64; 3],
    /// The last moved target as written (guarded, not clamped).
    written: f64,
    /// I[n−1], in rad·s.
    integral: f64,
    /// e[n−1], in rad; `None` before the joint's first PID tick.
    error: Option<f64>,
    held: u32,
}

impl Reference {
    /// A reference engine running `motion` on `robot`, after `prep` if given.
    pub fn new(motion: &Motion, robot: &Robot, prep: Option<&Motion>, config: Config) -> Reference {
        let g = robot.default_gains;
        Reference {
            prep: prep.map(Behavior::new),
            main: Behavior::new(motion),
            then: None,
            config,
            limits: robot.joints.iter().map(|j| Limits { min: j.min, max: j.max, max_speed: j.max_speed }).collect(),
            defaults: [g.kp, g.ki, g.kd],
            stage: if prep.is_some() { Stage::Prep } else { Stage::Main },
            phase: 0,
            repetition: 0,
            running: None,
            clock: None,
            main_start: None,
            joints: Vec::new(),
            shown_phase: 0,
            cycled: false,
            chain: Vec::new(),
        }
    }

    /// The same, with `next` taking over when the main motion ends by itself ("Life cycle").
    pub fn then(mut self, next: &Motion) -> Reference {
        self.then = Some(Behavior::new(next));
        self
    }

    /// One cycle: reads the sensors, advances the behavior, returns the commands.
    pub fn tick(&mut self, sensors: &Sensors) -> Commands {
        let now = self.advance_clock(sensors.time);
        let measured: Vec<f64> = (0..self.limits.len()).map(|j| sensors.joints.get(j).copied().unwrap_or(f64::NAN)).collect();
        if self.joints.is_empty() {
            self.init_joints(&measured);
        }

        // Which behavior runs at this tick, in run order (`Commands::stage`).
        let before = usize::from(self.prep.is_some());
        let stage = match self.stage {
            Stage::Prep => 0,
            Stage::Main => before,
            Stage::Then => before + 1,
            Stage::Done => before + 1 + usize::from(self.then.is_some()),
        };
        let (drives, ended, past, timed_out) = match self.stage {
            Stage::Done => (self.holds(), false, 0.0, false),
            Stage::Prep | Stage::Main | Stage::Then => self.run_phase(now, sensors, &measured),
        };
        let linear = self.stage != Stage::Done && matches!(self.behavior().motion.phases.get(self.phase), Some(Phase::Slot(s)) if s.interp == Interp::Linear);
        let control = self.behavior().motion.control;

        // Every joint's target first, then the commands (FCP's rule looks at all of them).
        let set: Vec<(bool, bool)> = drives.iter().enumerate().map(|(j, &drive)| self.set_target(j, drive, past)).collect();
        let at_rest = set.iter().enumerate().filter(|(_, &(active, _))| active).all(|(j, _)| {
            // All of them within 0.012° of their targets, with predicted moves below 0.012°.
            let state = &self.joints[j];
            (state.target - measured[j]).abs() < 0.012 && fcp_predicted(state.command).abs() < 0.012
        });
        let mut out = Commands { joints: Vec::new(), phase: self.shown_phase, finished: false, held: Vec::new(), timed_out, stage };
        for (j, &(active, replaced)) in set.iter().enumerate() {
            let state = &self.joints[j];
            let (target, velocity) = (state.target, state.velocity);
            let (command, held) = if active { self.command(j, measured[j], control, at_rest) } else { (0.0, false) };
            if replaced || held {
                self.joints[j].held += 1;
            }
            out.joints.push(JointCommand { active, target, velocity, command });
        }
        if ended && linear {
            // The next FCP slot starts each joint this one moved from its target as written.
            for (j, drive) in drives.iter().enumerate() {
                if matches!(drive, Drive::Move { .. }) {
                    if let Some(c) = self.chain.get_mut(j) {
                        *c = self.joints[j].written;
                    }
                }
            }
        }

        if ended {
            self.end_phase();
        }
        // The limit counts from the main motion's start and stops the one after it too.
        if let (Some(limit), Some(start), Stage::Main | Stage::Then) = (self.config.duration, self.main_start, self.stage) {
            if reached((now - start) + CYCLE, limit) {
                self.stage = Stage::Done;
            }
        }
        // The main motion is finished once it has ended, whatever follows it.
        out.finished = matches!(self.stage, Stage::Then | Stage::Done) || self.cycled;
        out.held = self.joints.iter().map(|s| s.held).collect();
        out
    }

    /// The server's time τ when it is finite and not behind the engine's clock; otherwise the
    /// clock advances by T (docs/semantics.md, "Time and phases").
    fn advance_clock(&mut self, time: f64) -> f64 {
        let now = match self.clock {
            None if time.is_finite() => time,
            None => 0.0,
            Some(c) if time.is_finite() && time >= c => time,
            Some(c) => c + CYCLE,
        };
        self.clock = Some(now);
        now
    }

    /// Before its first good value, a joint's last good target is its measured angle at the first
    /// tick (within its range), with the robot's default gains.
    fn init_joints(&mut self, measured: &[f64]) {
        self.joints = measured
            .iter()
            .zip(&self.limits)
            .map(|(&m, l)| JointState {
                commanded: false,
                target: crate::math::clamp(if m.is_finite() { m } else { 0.0 }, l.min, l.max),
                velocity: 0.0,
                command: 0.0,
                gains: self.defaults,
                written: 0.0,
                integral: 0.0,
                error: None,
                held: 0,
            })
            .collect();
    }

    /// Every commanded joint holds; the others are inactive.
    fn holds(&self) -> Vec<Drive> {
        self.joints.iter().map(|s| if s.commanded { Drive::Hold } else { Drive::Inactive }).collect()
    }

    /// The running behavior; after the end, the one that ran last.
    fn behavior(&self) -> &Behavior {
        match self.stage {
            Stage::Prep => self.prep.as_ref().unwrap_or(&self.main),
            Stage::Main => &self.main,
            Stage::Then | Stage::Done => self.then.as_ref().unwrap_or(&self.main),
        }
    }

    /// Runs (starting it if needed) the current phase: what drives each joint, and whether the
    /// phase ended at this tick.
    /// Also says how far beyond δ the last tick of a linear slot is (else 0), and whether it
    /// ended by the step timeout.
    fn run_phase(&mut self, now: f64, sensors: &Sensors, measured: &[f64]) -> (Vec<Drive>, bool, f64, bool) {
        if self.stage == Stage::Main && self.main_start.is_none() {
            self.main_start = Some(now);
            self.repetition = 1;
        }
        if self.behavior().motion.phases.is_empty() {
            return (self.holds(), true, 0.0, false);
        }
        self.shown_phase = self.phase;
        let mut running = match self.running.take() {
            Some(r) => r,
            None => {
                // θi: the measured angle, or the joint's last target where it is not finite (or
                // where the configuration starts commanded joints from their targets).
                let from_target = self.config.start == crate::runtime::Start::Target;
                let chained = self.phase > 0 && matches!(&self.behavior().motion.phases[self.phase], Phase::Slot(s) if s.interp == Interp::Linear);
                if !chained {
                    self.chain =
                        measured.iter().zip(&self.joints).map(|(&m, st)| if m.is_finite() && !(from_target && st.commanded) { m } else { st.target }).collect();
                }
                // An FCP slot after the first starts from the chain its predecessors left.
                let theta_i = self.chain.clone();
                Running { start: now, theta_i, ticks: 0, init: self.start_phase(sensors) }
            }
        };
        running.ticks = running.ticks.saturating_add(1);
        let t = now - running.start;
        let b = self.behavior();
        let mut drives = self.holds();
        let env = |time: f64| Env { time, sensors: &sensors.sensors, joints: &sensors.joints, params: &b.params };
        let mut past = 0.0;
        let mut timed_out = false;
        let ended = match (&b.motion.phases[self.phase], &mut running.init) {
            (Phase::Slot(slot), Init::Slot { delta }) => {
                let delta = *delta;
                // A slot ends at the first tick where t + T reaches δ; every timed target is
                // computed for the end of this cycle, s = t + T, and s = δ at that last tick.
                let last = reached(t + CYCLE, delta);
                if last && slot.interp == Interp::Linear {
                    // FCP's ramp runs on past θf by t + T − δ on that tick.
                    past = t + CYCLE - delta;
                }
                let s = if last { delta } else { t + CYCLE };
                let env = env(s);
                if slot.interp == Interp::Linear {
                    // Joints the FCP slot does not name are inactive during it.
                    drives = vec![Drive::Inactive; drives.len()];
                }
                for mv in &slot.moves {
                    let j = mv.joint as usize;
                    let theta_i = running.theta_i.get(j).copied().unwrap_or(f64::NAN);
                    let theta_f = eval(&mv.target, &env);
                    let (pos, vel) = match slot.interp {
                        Interp::Sine => sine(theta_i, theta_f, eval(&mv.phasei, &env), eval(&mv.phasef, &env), delta, s),
                        Interp::Linear => linear(theta_i, theta_f, delta, s),
                    };
                    // The last tick emits θf exactly (the formulas give it up to rounding).
                    let pos = if last { theta_f } else { pos };
                    set(&mut drives, j, Drive::Move { pos, vel, gains: self.gains(&mv.gains, &env) });
                }
                last
            }
            (Phase::Steps(Steps::Moves { targets, gain, .. }), Init::Steps { substeps, sub }) => {
                let env = env(t + CYCLE);
                // γ: the sequence gain, or the robot's default kp.
                let gamma = gain.as_ref().map_or(self.defaults[0], |g| eval(g, &env));
                let mut converged = true;
                for st in targets {
                    let j = st.joint as usize;
                    let theta_i = running.theta_i.get(j).copied().unwrap_or(f64::NAN);
                    let theta_t = eval(&st.angle, &env);
                    // Sub-step j of N targets θi + (θt − θi)·j/N, exactly θt at j = N.
                    let target = if *sub >= *substeps { theta_t } else { theta_i + (theta_t - theta_i) * (f64::from(*sub) / f64::from(*substeps)) };
                    let tolerance = eval(&st.tolerance, &env);
                    // Converged: within the tolerance of the sub-target as emitted (guarded, clamped).
                    let emitted = self.emitted_target(j, target);
                    converged &= (measured.get(j).copied().unwrap_or(f64::NAN) - emitted).abs() <= tolerance;
                    // Eq. 6.3, ω = γ(θtarget − θcurrent): a P controller with kp = γ.
                    set(&mut drives, j, Drive::Move { pos: target, vel: 0.0, gains: [gamma, 0.0, 0.0] });
                }
                let last = converged && *sub >= *substeps;
                if converged && !last {
                    *sub += 1;
                }
                // The timeout (Table 6.1) ends a sequence that never converges.
                let timeout = self.config.step_timeout.unwrap_or(b.motion.step_timeout);
                timed_out = !last && reached(t + CYCLE, timeout);
                last || timed_out
            }
            // A wait of n cycles ends at its k-th tick when k ≥ n (at once when n is NaN).
            (Phase::Steps(Steps::Wait { .. }), Init::Wait { cycles }) => cycles.is_nan() || f64::from(running.ticks) >= *cycles,
            (Phase::Periodic(p), Init::Periodic { cycle }) => {
                let s = t + CYCLE;
                let env = env(s);
                for osc in &p.oscillators {
                    let mut pos = 0.0;
                    let mut vel = 0.0;
                    for term in &osc.terms {
                        let (f, df) = fourier_term(eval(&term.amplitude, &env), eval(&term.period, &env), eval(&term.phase, &env), eval(&term.offset, &env), s);
                        pos += f;
                        vel += df;
                    }
                    set(&mut drives, osc.joint as usize, Drive::Move { pos, vel, gains: self.gains(&osc.gains, &env) });
                }
                let repeat = match self.repeat() {
                    Some(Repeat::Times(n)) => Some(n),
                    _ => None,
                };
                // The main behavior is finished once it has completed its first gait cycle.
                if self.stage == Stage::Main && reached(s, *cycle) {
                    self.cycled = true;
                }
                // Continuous time; ends at the first tick where t + T reaches repeat × cycle.
                repeat.is_some_and(|n| reached(s, f64::from(n) * *cycle))
            }
            (Phase::Walk(w), Init::Periodic { cycle }) => {
                // docs/semantics.md, "The omnidirectional walk": φ_gait = φ₀ + Ψ·(s/T), every
                // control evaluated at this tick, each leg by the CPG and its leg solution.
                let s = t + CYCLE;
                let env = env(s);
                let phi = eval(&w.phase, &env) + eval(&w.psi, &env) * (s / CYCLE);
                let c = super::odw::Controls {
                    ar: eval(&w.ar, &env),
                    ap: eval(&w.ap, &env),
                    ay: eval(&w.ay, &env),
                    vshort: eval(&w.vshort, &env),
                    oshort: eval(&w.oshort, &env),
                    vload: eval(&w.vload, &env),
                    vswing: eval(&w.vswing, &env),
                    oswing: eval(&w.oswing, &env),
                };
                let gains = self.gains(&w.gains, &env);
                for (side, leg) in super::odw::Side::BOTH.into_iter().zip(&w.legs) {
                    let angles = super::odw::leg_angles(side, side == w.lead, phi, &c, &leg.geometry);
                    for (&j, &pos) in leg.joints.iter().zip(&angles) {
                        set(&mut drives, j as usize, Drive::Move { pos, vel: 0.0, gains });
                    }
                }
                let repeat = match self.stage {
                    Stage::Prep => Some(1),
                    Stage::Then => match b.motion.repeat {
                        Some(Repeat::Times(n)) => Some(n.max(1)),
                        _ => None,
                    },
                    _ => self.config.repeat.map(|n| n.max(1)),
                };
                if self.stage == Stage::Main && reached(s, *cycle) {
                    self.cycled = true;
                }
                repeat.is_some_and(|n| reached(s, f64::from(n) * *cycle))
            }
            _ => unreachable!("a phase's init matches its kind"),
        };
        self.running = Some(running);
        (drives, ended, past, timed_out)
    }

    /// What a phase evaluates once, at its first tick (time s = T).
    fn start_phase(&self, sensors: &Sensors) -> Init {
        let b = self.behavior();
        let env = Env { time: CYCLE, sensors: &sensors.sensors, joints: &sensors.joints, params: &b.params };
        match &b.motion.phases[self.phase] {
            Phase::Slot(Slot { duration, .. }) => Init::Slot { delta: eval(duration, &env) },
            Phase::Steps(Steps::Moves { substeps, .. }) => {
                let n = substeps.as_ref().map_or(1.0, |n| eval(n, &env));
                // N = ⌊N⌋ when finite and at least 1 (at most 10⁹), else 1.
                let substeps = if n.is_finite() && n >= 1.0 { n.min(1e9).floor() as u32 } else { 1 };
                Init::Steps { substeps, sub: 1 }
            }
            Phase::Steps(Steps::Wait { cycles, .. }) => Init::Wait { cycles: eval(cycles, &env) },
            Phase::Periodic(Periodic { cycle, oscillators, .. }) => {
                // The behavior's `<delta>`, else the longest period of its terms.
                let cycle = match cycle {
                    Some(c) => eval(c, &env),
                    None => oscillators.iter().flat_map(|o| &o.terms).fold(0.0, |longest, term| crate::math::max(longest, eval(&term.period, &env))),
                };
                Init::Periodic { cycle }
            }
            // The gait cycle 2π·T/Ψ, from Ψ at the phase's start.
            Phase::Walk(w) => Init::Periodic { cycle: (std::f64::consts::TAU * CYCLE) / eval(&w.psi, &env) },
        }
    }

    /// A move's or joint's gains, each the robot's default where not written.
    fn gains(&self, g: &Gains, env: &Env) -> [f64; 3] {
        let pick = |e: &Option<Expr>, default: f64| e.as_ref().map_or(default, |e| eval(e, env));
        [pick(&g.kp, self.defaults[0]), pick(&g.ki, self.defaults[1]), pick(&g.kd, self.defaults[2])]
    }

    /// How many times the running behavior runs: a preparation once; the main one by the run's
    /// count, else its own; the one after it by its own.
    fn repeat(&self) -> Option<Repeat> {
        match self.stage {
            Stage::Prep => Some(Repeat::Times(1)),
            Stage::Main => self.config.repeat.map(|n| Repeat::Times(n.max(1))).or(self.main.motion.repeat),
            Stage::Then | Stage::Done => self.behavior().motion.repeat,
        }
    }

    /// The phase ended at this tick: the next one starts at the next tick.
    fn end_phase(&mut self) {
        self.running = None;
        self.phase += 1;
        if self.phase < self.behavior().motion.phases.len() {
            return;
        }
        self.phase = 0;
        match self.stage {
            Stage::Prep => self.stage = Stage::Main,
            Stage::Main | Stage::Then => {
                // A periodic behavior repeats inside its phase (continuous time).
                let repeats = match (self.behavior().periodic, self.repeat()) {
                    (true, _) | (false, None) => Some(1),
                    (false, Some(Repeat::Times(n))) => Some(n),
                    (false, Some(Repeat::Forever)) => None,
                };
                if repeats.is_none_or(|n| self.repetition < n) {
                    self.repetition += 1;
                } else if self.stage == Stage::Main && self.then.is_some() {
                    self.stage = Stage::Then;
                    self.repetition = 1;
                } else {
                    self.stage = Stage::Done;
                }
            }
            Stage::Done => {}
        }
    }

    /// The target joint `j` emits for `pos`: the last good target when `pos` is not finite, else
    /// `pos` clamped to the joint's range.
    fn emitted_target(&self, j: usize, pos: f64) -> f64 {
        match (self.joints.get(j), self.limits.get(j)) {
            (Some(state), _) if !pos.is_finite() => state.target,
            (_, Some(l)) => crate::math::clamp(pos, l.min, l.max),
            _ => pos,
        }
    }

    /// Guards, clamps and stores one joint's target (docs/semantics.md, "Limits and undefined
    /// values"); `past` is how far an FCP ramp runs on beyond its slot's end. Returns whether
    /// the joint is active and whether a value was replaced.
    fn set_target(&mut self, j: usize, drive: Drive, past: f64) -> (bool, bool) {
        let limits = self.limits[j];
        let state = &mut self.joints[j];
        let (pos, vel, gains) = match drive {
            Drive::Inactive => {
                // An inactive joint is not commanded; its PID starts afresh when it is again.
                state.velocity = 0.0;
                state.command = 0.0;
                state.integral = 0.0;
                state.error = None;
                return (false, false);
            }
            Drive::Hold => (state.target, 0.0, state.gains),
            Drive::Move { pos, vel, gains } => (pos, vel, gains),
        };
        state.commanded = true;
        let mut replaced = false;

        // A value that is not finite is never used: the last good one is held instead, value by
        // value (the target, the velocity, each gain).
        let mut good = |v: f64, last: f64| {
            if v.is_finite() {
                v
            } else {
                replaced = true;
                last
            }
        };
        let pos = good(pos, state.target);
        let vel = good(vel, state.velocity);
        let gains = [good(gains[0], state.gains[0]), good(gains[1], state.gains[1]), good(gains[2], state.gains[2])];
        // The target as written, where the next FCP slot starts this joint from.
        state.written = pos;
        // FCP's ramp runs on along its slope on a last tick that passes the slot's end.
        let pos = if past > TIME_EPS && (pos + vel * past).is_finite() { pos + vel * past } else { pos };
        // Then the target is clamped to the joint's range, with velocity 0 where it is clamped.
        let target = crate::math::clamp(pos, limits.min, limits.max);
        state.velocity = if target != pos { 0.0 } else { vel };
        state.target = target;
        state.gains = gains;
        (true, replaced)
    }

    /// The command of an active joint by the motion's control law (docs/semantics.md, "PID" and
    /// "FCP's step rule"); `at_rest`: FCP's rule leaves every joint at rest this tick.
    fn command(&mut self, j: usize, measured: f64, control: Control, at_rest: bool) -> (f64, bool) {
        let limits = self.limits[j];
        let state = &mut self.joints[j];
        let command = match control {
            Control::Pid => pid(state, limits, measured),
            Control::FcpStep if at_rest => Some(0.0),
            Control::FcpStep => {
                // deg_per_step = (target − measured) − predicted, within ±7.03 °/step, sent as
                // deg_per_step × 0.87266463 rad/s.
                let step = crate::math::clamp((state.target - measured) - fcp_predicted(state.command), -7.03, 7.03);
                let command = (step * 0.87266463).to_degrees();
                command.is_finite().then(|| crate::math::clamp(command, -limits.max_speed, limits.max_speed))
            }
        };
        match command {
            Some(c) => {
                state.command = c;
                (c, false)
            }
            // No command can be computed: the last one is held.
            None => (state.command, true),
        }
    }
}

/// FCP's predicted move (°/step) from the last command (°/s): in rad/s × 1.1459156, within ±7.03.
fn fcp_predicted(last_command: f64) -> f64 {
    crate::math::clamp(last_command.to_radians() * 1.1459156, -7.03, 7.03)
}

/// One PID step (eq. 5.8, T = 0.02 s, the error in rad and the output in rad/s) on the joint's
/// stored target and gains; `None` (the state left as it was) when it cannot be computed.
fn pid(state: &mut JointState, limits: Limits, measured: f64) -> Option<f64> {
    let [kp, ki, kd] = state.gains;
    let vmax = limits.max_speed.to_radians();
    // e[n] = target − measured
    let e = (state.target - measured).to_radians();
    // D[n] = (e[n] − e[n−1]) / T, 0 on the joint's first active tick (no derivative kick)
    let d = state.error.map_or(0.0, |prev| (e - prev) / CYCLE);
    // Anti-windup: the integral is not accumulated on a tick whose output before
    // integrating is beyond the speed limit in the direction of the error ...
    let before = kp * e + ki * state.integral + kd * d;
    let saturated = (e > 0.0 && before > vmax) || (e < 0.0 && before < -vmax);
    // I[n] = I[n−1] + T·e[n] (kept at I[n−1] when saturated, or when the sum overflows)
    let sum = state.integral + CYCLE * e;
    let integral = if saturated || !sum.is_finite() { state.integral } else { sum };
    // ... and Ki·|I| never exceeds the maximum speed.
    let integral = if ki != 0.0 && (ki * integral).abs() > vmax { (vmax / ki.abs()).copysign(integral) } else { integral };
    // u[n] = Kp·P[n] + Ki·I[n] + Kd·D[n], P[n] = e[n]
    let command = (kp * e + ki * integral + kd * d).to_degrees();
    if !(e.is_finite() && command.is_finite()) {
        return None;
    }
    state.integral = integral;
    state.error = Some(e);
    // Commands are clamped to ± the joint's maximum speed.
    Some(crate::math::clamp(command, -limits.max_speed, limits.max_speed))
}

/// Drives joint `j` (a motion lowered against another robot may name joints this one lacks).
fn set(drives: &mut [Drive], j: usize, drive: Drive) {
    if let Some(d) = drives.get_mut(j) {
        *d = drive;
    }
}

impl Behavior {
    fn new(motion: &Motion) -> Behavior {
        Behavior {
            motion: motion.clone(),
            params: motion.params.iter().map(|p| p.value.unwrap_or(f64::NAN)).collect(),
            periodic: motion.phases.iter().any(|p| matches!(p, Phase::Periodic(_) | Phase::Walk(_))),
        }
    }
}

/// Sine interpolation from θi to θf over δ at s (seed §6.2): the target and its derivative.
pub fn sine(theta_i: f64, theta_f: f64, phase_i: f64, phase_f: f64, delta: f64, s: f64) -> (f64, f64) {
    // A = (θf − θi) / (sin φf − sin φi)                       (6.5)
    let a = (theta_f - theta_i) / (phase_f.sin() - phase_i.sin());
    // α = θi − A·sin φi                                        (6.6)
    let alpha = theta_i - a * phase_i.sin();
    // f(s) = A·sin((φf − φi)/δ · s + φi) + α                   (6.4)
    let w = (phase_f - phase_i) / delta;
    let f = a * (w * s + phase_i).sin() + alpha;
    // f'(s) = A·(φf − φi)/δ · cos((φf − φi)/δ · s + φi)
    let df = a * w * (w * s + phase_i).cos();
    (f, df)
}

/// Linear interpolation from θi to θf over δ at s = min(t + T, δ) (FCPCodebase): the target and
/// the ramp's slope, its velocity on every tick of the slot.
pub fn linear(theta_i: f64, theta_f: f64, delta: f64, s: f64) -> (f64, f64) {
    // progress = min(1, s / δ)
    let progress = crate::math::min(1.0, s / delta);
    // f = θi + (θf − θi)·progress,  f' = (θf − θi)/δ
    let f = theta_i + (theta_f - theta_i) * progress;
    (f, (theta_f - theta_i) / delta)
}

/// One term of a partial Fourier series at s (seed §6.3, eq. 6.7): A·sin(2π/T·s + φ) + c and its
/// derivative A·2π/T·cos(2π/T·s + φ).
pub fn fourier_term(amplitude: f64, period: f64, phase: f64, offset: f64, s: f64) -> (f64, f64) {
    let omega = 2.0 * std::f64::consts::PI / period;
    (amplitude * (omega * s + phase).sin() + offset, amplitude * omega * (omega * s + phase).cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::{check, Options};
    use std::f64::consts::{FRAC_PI_2, PI};

    const HEAD1: usize = 0;
    const LANKLE1: usize = 10;
    const LKNEE: usize = 8;
    const RKNEE: usize = 9;
    const MAX_SPEED: f64 = 351.77;

    fn nao() -> Robot {
        Robot::builtin("nao").expect("the NAO is built in")
    }

    fn lower(text: &str) -> Motion {
        let checked = check(text.as_bytes(), &nao(), &Options::default());
        let errors: Vec<&str> = checked.diags.iter().filter(|d| d.is_error()).map(|d| d.message.as_str()).collect();
        assert!(errors.is_empty(), "{errors:?}");
        checked.motion.expect("a motion")
    }

    fn slot(moves: &str) -> String {
        format!(r#"<behavior name="b" type="slot">{moves}</behavior>"#)
    }

    fn reference(text: &str, config: Config) -> Reference {
        Reference::new(&lower(text), &nao(), None, config)
    }

    /// The sensors at tick `k` of a clock of whole cycles from 0, with these measured angles.
    fn at(k: usize, joints: &[f64]) -> Sensors {
        Sensors { time: k as f64 * CYCLE, joints: joints.to_vec(), sensors: vec![0.0; 8] }
    }

    fn still(k: usize) -> Sensors {
        at(k, &[0.0; 22])
    }

    /// Runs `ticks` ticks on the simple plant (each active joint follows its command within its
    /// range, from the zero pose): the measured angles and the commands of every tick.
    fn on_plant(r: &mut Reference, ticks: usize) -> Vec<(Vec<f64>, Commands)> {
        let robot = nao();
        let mut q = vec![0.0; 22];
        let mut out = Vec::new();
        for k in 0..ticks {
            let c = r.tick(&at(k, &q));
            out.push((q.clone(), c.clone()));
            for (j, jc) in c.joints.iter().enumerate() {
                if jc.active {
                    let joint = &robot.joints[j];
                    q[j] = (q[j] + jc.command * CYCLE).clamp(joint.min, joint.max);
                }
            }
        }
        out
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * (1.0 + b.abs())
    }

    const BEND: &str = r#"<slot name="bend" delta="200"><move id="&LKnee;" angle="-60"/></slot>"#;

    #[test]
    fn a_sine_slot_from_0_to_minus_60_emits_minus_60_exactly_at_its_last_tick() {
        let mut r = reference(&slot(BEND), Config::default());
        let ticks: Vec<Commands> = (0..12).map(|k| r.tick(&still(k))).collect();
        let last = ticks.iter().position(|c| c.finished).expect("the slot ends");
        assert_eq!(ticks[last].joints[LKNEE].target, -60.0);
        assert!(ticks[..last].windows(2).all(|w| w[1].joints[LKNEE].target <= w[0].joints[LKNEE].target));
        // Eq. 6.4 with φi = −π/2, φf = π/2, θi = 0: f(s) = 30·cos(π·s/δ) − 30, s = min(t + T, δ).
        for (k, c) in ticks[..=last].iter().enumerate() {
            let s = (k as f64 * CYCLE + CYCLE).min(0.2);
            assert!(close(c.joints[LKNEE].target, 30.0 * (PI * s / 0.2).cos() - 30.0), "tick {k}");
            assert!(close(c.joints[LKNEE].velocity, -30.0 * PI / 0.2 * (PI * s / 0.2).sin()), "tick {k}");
        }
    }

    #[test]
    fn sine_interpolation_with_the_default_phases_has_zero_velocity_at_both_ends() {
        let (f0, v0) = sine(0.0, -60.0, -FRAC_PI_2, FRAC_PI_2, 0.2, 0.0);
        let (f1, v1) = sine(0.0, -60.0, -FRAC_PI_2, FRAC_PI_2, 0.2, 0.2);
        assert_eq!((f0, f1), (0.0, -60.0));
        assert!(v0.abs() < 1e-12 && v1.abs() < 1e-12, "{v0} {v1}");
        // Halfway it moves fastest: A·(φf − φi)/δ = −30·π/0.2 °/s.
        let (fm, vm) = sine(0.0, -60.0, -FRAC_PI_2, FRAC_PI_2, 0.2, 0.1);
        assert!(close(fm, -30.0) && close(vm, -30.0 * PI / 0.2));
    }

    #[test]
    fn a_200_ms_slot_lasts_ten_ticks_on_a_clock_of_whole_cycles() {
        // On the clock k·0.02 s, 9·0.02 + 0.02 = 0.19999999999999998 < 0.2: the slot still ends
        // at its 10th tick (δ rounded up to whole cycles) because a limit allows TIME_EPS.
        let mut r = reference(&slot(BEND), Config::default());
        let ticks: Vec<Commands> = (0..12).map(|k| r.tick(&still(k))).collect();
        assert_eq!(ticks.iter().position(|c| c.finished), Some(9));
        assert_eq!(ticks[9].joints[LKNEE].target, -60.0);
        // A clock that is a microsecond late still ends it there; two microseconds do not.
        for (late, end) in [(0.9e-6, 9), (2e-6, 10)] {
            let mut r = reference(&slot(BEND), Config::default());
            let ticks: Vec<Commands> = (0..12).map(|k| r.tick(&Sensors { time: if k == 0 { 0.0 } else { k as f64 * CYCLE - late }, ..still(k) })).collect();
            assert_eq!(ticks.iter().position(|c| c.finished), Some(end), "{late}");
        }
    }

    #[test]
    fn example2_knee_target_is_its_two_sine_terms_at_the_look_ahead_time() {
        let text = include_str!("../../examples/nao/example2.xml");
        let mut r = reference(text, Config::default());
        for k in 0..100 {
            let c = r.tick(&still(k));
            let s = k as f64 * CYCLE + CYCLE;
            let w = 2.0 * PI / 0.4;
            let knee = -9.6 * (w * s).sin() - 50.0 - (2.0 * w * s).sin();
            let knee_velocity = -9.6 * w * (w * s).cos() - 2.0 * w * (2.0 * w * s).cos();
            assert!(close(c.joints[LKNEE].target, knee), "tick {k}");
            assert!(close(c.joints[LKNEE].velocity, knee_velocity), "tick {k}");
            // The right knee is half a period behind.
            let right = -9.6 * (w * s + PI).sin() - 50.0 - (2.0 * w * s).sin();
            assert!(close(c.joints[RKNEE].target, right), "tick {k}");
            // Finished once a gait cycle (0.4 s) is complete, at t + T = 0.4 s; it goes on.
            assert_eq!(c.finished, k >= 19, "tick {k}");
        }
    }

    #[test]
    fn a_periodic_behavior_repeats_in_continuous_time_and_ends_after_its_cycles() {
        let text = include_str!("../../examples/nao/example2.xml");
        let mut r = reference(text, Config { repeat: Some(2), ..Config::default() });
        let ticks: Vec<Commands> = (0..45).map(|k| r.tick(&still(k))).collect();
        // One cycle is the longest period, 0.4 s: finished after the first, at t = 0.38 s.
        assert_eq!(ticks.iter().position(|c| c.finished), Some(19));
        assert!(ticks[19..].iter().all(|c| c.finished));
        // Two end where t + T ≥ 0.8 s, at t = 0.78 s: the targets move until then, then hold.
        assert_ne!(ticks[38].joints[LKNEE].target, ticks[39].joints[LKNEE].target);
        assert!(ticks[40..].iter().all(|c| c.joints[LKNEE].target == ticks[39].joints[LKNEE].target));
        // Local time is not reset after the first cycle: tick 25 is at s = 0.52 s.
        let w = 2.0 * PI / 0.4;
        let s = 25.0 * CYCLE + CYCLE;
        assert!(close(ticks[25].joints[LKNEE].target, -9.6 * (w * s).sin() - 50.0 - (2.0 * w * s).sin()));
        // After the end the last targets are held, with velocity 0.
        assert_eq!(ticks[44].joints[LKNEE].target, ticks[39].joints[LKNEE].target);
        assert_eq!(ticks[44].joints[LKNEE].velocity, 0.0);
    }

    const FCP: &str = r#"<behavior description="d" auto_head="1">
        <slot delta="0.5"><move id="8" angle="-50"/></slot>
        <slot delta="0.1"><move id="9" angle="-20"/></slot>
    </behavior>"#;

    #[test]
    fn an_fcp_slot_interpolates_linearly_with_progress_t_plus_t_over_delta() {
        let mut r = reference(FCP, Config::default());
        let ticks: Vec<Commands> = (0..40).map(|k| r.tick(&still(k))).collect();
        for (k, c) in ticks[..25].iter().enumerate() {
            let progress = (k as f64 * CYCLE + CYCLE) / 0.5;
            assert!(close(c.joints[LKNEE].target, -50.0 * progress), "tick {k}");
            // The ramp's slope on every tick of the slot, its last one included.
            assert_eq!(c.joints[LKNEE].velocity, -100.0, "tick {k}");
            assert!(!c.joints[RKNEE].active && !c.joints[HEAD1].active, "joints not named are inactive");
            assert_eq!(c.phase, 0);
        }
        // The first slot ends at t = 0.48 s with its final target; the second starts at 0.5 s,
        // where the first slot's knee is not named and so inactive.
        assert_eq!(ticks[24].joints[LKNEE].target, -50.0);
        assert_eq!(ticks[25].phase, 1);
        assert!(!ticks[25].joints[LKNEE].active && ticks[25].joints[RKNEE].active);
        assert!(close(ticks[25].joints[RKNEE].target, -20.0 * 0.02 / 0.1));
        // Finished one cycle before the last target is reached, then both knees hold.
        let end = ticks.iter().position(|c| c.finished).expect("it ends");
        assert_eq!(ticks[end].joints[RKNEE].target, -20.0);
        assert!(ticks[..end].iter().all(|c| c.joints[RKNEE].target > -20.0));
        let after = &ticks[end + 1].joints;
        assert!(after[LKNEE].active && after[RKNEE].active && !after[HEAD1].active);
        assert_eq!((after[LKNEE].target, after[RKNEE].target), (-50.0, -20.0));
    }

    #[test]
    fn a_step_sequence_converges_on_a_simple_plant() {
        let mut r = reference("j8 -60 2 g4\n", Config::default());
        let run = on_plant(&mut r, 120);
        let end = run.iter().position(|(_, c)| c.finished).expect("it converges");
        assert!(end < 99, "before the timeout, at tick {end}");
        for (k, (q, c)) in run[..=end].iter().enumerate() {
            // Eq. 6.3: ω = γ(θtarget − θcurrent), in °/s, within the joint's speed.
            let omega = (4.0 * (-60.0 - q[LKNEE])).clamp(-MAX_SPEED, MAX_SPEED);
            assert!(close(c.joints[LKNEE].command, omega), "tick {k}");
            assert_eq!(c.joints[LKNEE].target, -60.0);
            assert_eq!(c.joints[LKNEE].velocity, 0.0);
            let within = (q[LKNEE] + 60.0).abs() <= 2.0;
            assert_eq!(within, k == end, "tick {k}: the sequence ends when the knee is within 2°");
        }
    }

    #[test]
    fn sub_steps_target_equal_fractions_of_the_move_in_order() {
        let mut r = reference("j8 -60 2 g4 N4\n", Config::default());
        let run = on_plant(&mut r, 300);
        let end = run.iter().position(|(_, c)| c.finished).expect("it converges");
        let mut targets: Vec<f64> = run[..=end].iter().map(|(_, c)| c.joints[LKNEE].target).collect();
        targets.dedup();
        assert_eq!(targets, [-15.0, -30.0, -45.0, -60.0]);
    }

    #[test]
    fn a_step_sequence_that_never_converges_ends_at_its_timeout() {
        let mut r = reference("j8 -60 2 g4\nj9 -10 1\n", Config::default());
        let ticks: Vec<Commands> = (0..210).map(|k| r.tick(&still(k))).collect();
        // Measured stays 0: the first sequence ends where t + T ≥ 2 s (t = 1.98 s, tick 99).
        assert!(ticks[..100].iter().all(|c| c.phase == 0));
        assert_eq!(ticks[100].phase, 1);
        assert_eq!(ticks[100].joints[RKNEE].target, -10.0);
        // The default gain is the robot's kp (3): 3·(−10°) = −30 °/s.
        assert!(close(ticks[100].joints[RKNEE].command, -30.0));
        // The second never converges either and ends 2 s after it started.
        let end = ticks.iter().position(|c| c.finished).expect("it times out");
        let t = |k: usize| k as f64 * CYCLE;
        assert!((t(end) - t(100)) + CYCLE >= 2.0 && (t(end - 1) - t(100)) + CYCLE < 2.0, "at tick {end}");
    }

    #[test]
    fn a_scripts_timeout_directive_sets_when_its_sequences_time_out() {
        let mut r = reference("# mdlc: timeout(0.5)\nj8 -60 2 g4\nj8 -60 80\n", Config::default());
        let ticks: Vec<Commands> = (0..40).map(|k| r.tick(&still(k))).collect();
        // t + T reaches 0.5 s at tick 24; the second sequence converges at once (tolerance 80°).
        let timed_out: Vec<usize> = (0..40).filter(|&k| ticks[k].timed_out).collect();
        assert_eq!(timed_out, [24]);
        assert_eq!((ticks[24].phase, ticks[25].phase), (0, 1));
        assert_eq!(ticks.iter().position(|c| c.finished), Some(25));
        // The configuration overrides the file's timeout.
        let mut r = reference("# mdlc: timeout(0.5)\nj8 -60 2 g4\n", Config { step_timeout: Some(0.1), ..Config::default() });
        let first = (0..40).find(|&k| r.tick(&still(k)).timed_out);
        assert_eq!(first, Some(4));
    }

    #[test]
    fn a_wait_lasts_its_cycles_and_holds_the_targets() {
        let mut r = reference("j8 -60 60 g4\nw3\nj8 0 60\n", Config::default());
        let ticks: Vec<Commands> = (0..6).map(|k| r.tick(&still(k))).collect();
        // Tolerance 60°: the first sequence converges at once; the wait runs ticks 1..=3.
        let phases: Vec<usize> = ticks.iter().map(|c| c.phase).collect();
        assert_eq!(phases, [0, 1, 1, 1, 2, 2]);
        for c in &ticks[1..4] {
            assert_eq!((c.joints[LKNEE].target, c.joints[LKNEE].velocity), (-60.0, 0.0));
            assert!(close(c.joints[LKNEE].command, -240.0), "the held joint keeps its gain γ = 4");
        }
        assert!(ticks[4].finished);
    }

    /// A constant target of −30° with these gains.
    fn hold_at_minus_30(kp: f64, ki: f64, kd: f64) -> Reference {
        let text = format!(
            r#"<behavior name="p" type="fourier"><fourier joint="&LKnee;" kp="{kp}" ki="{ki}" kd="{kd}">
               <sine amplitude="0" period="1" offset="-30"/></fourier></behavior>"#
        );
        reference(&text, Config::default())
    }

    fn knee(k: usize, measured: f64) -> Sensors {
        let mut q = [0.0; 22];
        q[LKNEE] = measured;
        at(k, &q)
    }

    #[test]
    fn the_pid_gives_the_hand_computed_commands() {
        // Eq. 5.8 is linear, so in degrees: u = 2·e + 1·I + 0.5·D.
        let mut r = hold_at_minus_30(2.0, 1.0, 0.5);
        let commands: Vec<f64> = [0.0, -10.0, -10.0].iter().enumerate().map(|(k, &m)| r.tick(&knee(k, m)).joints[LKNEE].command).collect();
        // e = −30, I = −0.6, D = 0 (first tick): −60 − 0.6
        // e = −20, I = −1.0, D = (−20 + 30)/0.02 = 500: −40 − 1 + 250
        // e = −20, I = −1.4, D = 0: −40 − 1.4
        for (got, want) in commands.iter().zip([-60.6, 209.0, -41.4]) {
            assert!(close(*got, want), "{commands:?}");
        }
    }

    #[test]
    fn the_integral_does_not_wind_up_while_the_output_saturates() {
        let mut r = hold_at_minus_30(10.0, 100.0, 0.0);
        let commands: Vec<f64> = [0.0, 0.0, -29.0].iter().enumerate().map(|(k, &m)| r.tick(&knee(k, m)).joints[LKNEE].command).collect();
        // Tick 0: −300 before integrating, I = −0.6, u = −360 → −351.77.
        // Tick 1: −300 − 60 saturates with the error: I stays −0.6.
        // Tick 2: e = −1, I = −0.62: −10 − 62 (−132 had the integral wound up).
        for (got, want) in commands.iter().zip([-MAX_SPEED, -MAX_SPEED, -72.0]) {
            assert!(close(*got, want), "{commands:?}");
        }
    }

    #[test]
    fn the_integral_term_never_exceeds_the_maximum_speed() {
        let mut r = hold_at_minus_30(0.0, 1000.0, 0.0);
        let first = r.tick(&knee(0, 0.0)).joints[LKNEE].command;
        // I is bounded at −351.77/1000; then the error flips: I = −0.35177 + 0.6.
        let second = r.tick(&knee(1, -60.0)).joints[LKNEE].command;
        assert!(close(first, -MAX_SPEED) && close(second, 1000.0 * (0.6 - MAX_SPEED / 1000.0)), "{first} {second}");
    }

    #[test]
    fn targets_are_clamped_to_the_range_with_zero_velocity_and_commands_to_the_speed() {
        let text = slot(r#"<slot name="s" delta="1000"><move id="&LAnkle1;" angle="30 + |gyro.x|" kp="50" ki="0" kd="0"/></slot>"#);
        let mut r = reference(&text, Config::default());
        for k in 0..10 {
            let mut s = still(k);
            s.sensors[0] = 500.0;
            let c = &r.tick(&s).joints[LANKLE1];
            // 0 → 530° over 1 s: past 75° from t + T = 0.16 s on.
            let raw = sine(0.0, 530.0, -FRAC_PI_2, FRAC_PI_2, 1.0, k as f64 * CYCLE + CYCLE).0;
            assert_eq!(c.target, raw.min(75.0), "tick {k}");
            assert_eq!(c.velocity == 0.0, raw > 75.0, "tick {k}");
            assert!(close(c.command, (50.0 * c.target).min(MAX_SPEED)), "tick {k}");
        }
    }

    #[test]
    fn nan_and_infinite_sensors_never_give_nan_commands() {
        let robot = nao();
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
        let files = [
            "nao/example1.xml",
            "nao/example2.xml",
            "nao/bend_stretch.step",
            "nao/kick.xml",
            "nao/pfs_forward_walk.xml",
            "nao/odw_forward.xml",
            "../tests/fixtures/odw/pass/steered.xml",
        ];
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308];
        let mut total_held = 0;
        for file in files {
            let text = std::fs::read_to_string(format!("{dir}/{file}")).expect("the example exists");
            let mut r = reference(&text, Config::default());
            for k in 0..300 {
                let pick = |i: usize| if (k + i) % 3 == 0 { bad[(k + i) % 4] } else { ((k * 7 + i * 13) % 90) as f64 - 45.0 };
                let s = Sensors {
                    time: if k % 5 == 0 { f64::NAN } else { k as f64 * CYCLE },
                    joints: (0..22).map(pick).collect(),
                    sensors: (0..8).map(|i| pick(i + 22)).collect(),
                };
                let c = r.tick(&s);
                for (j, jc) in c.joints.iter().enumerate() {
                    let joint = &robot.joints[j];
                    assert!(jc.target.is_finite() && jc.velocity.is_finite() && jc.command.is_finite(), "{file} tick {k}: {jc:?}");
                    assert!(jc.target >= joint.min && jc.target <= joint.max, "{file} tick {k}: {jc:?}");
                    assert!(jc.command.abs() <= joint.max_speed, "{file} tick {k}: {jc:?}");
                }
                if k == 299 {
                    total_held += c.held.iter().sum::<u32>();
                }
            }
        }
        assert!(total_held > 0, "the guard was exercised");
    }

    #[test]
    fn joints_moved_earlier_hold_and_joints_never_moved_are_inactive() {
        let text = slot(concat!(
            r#"<slot name="a" delta="100"><move id="&LKnee;" angle="-40"/><move id="&RKnee;" angle="-60"/></slot>"#,
            r#"<slot name="b" delta="100"><move id="&LKnee;" angle="0"/></slot>"#,
            r#"<slot name="c" delta="100"/>"#,
        ));
        let mut r = reference(&text, Config::default());
        let ticks: Vec<Commands> = (0..20).map(|k| r.tick(&still(k))).collect();
        let b = ticks.iter().position(|c| c.phase == 1).expect("slot b runs");
        for c in &ticks[b..] {
            assert!(c.joints[RKNEE].active);
            assert_eq!((c.joints[RKNEE].target, c.joints[RKNEE].velocity), (-60.0, 0.0));
            assert!(!c.joints[HEAD1].active);
            assert_eq!((c.joints[HEAD1].target, c.joints[HEAD1].command), (0.0, 0.0));
        }
        let c = ticks.iter().position(|c| c.phase == 2).expect("the empty slot runs");
        assert_eq!(ticks[c].joints[LKNEE].target, 0.0, "an empty slot holds the pose");
        assert!(ticks[c].joints[LKNEE].active);
    }

    #[test]
    fn the_preparation_runs_first_then_the_main_behavior_from_the_angles_it_left() {
        let prep = lower(&slot(r#"<slot name="p" delta="100"><move id="&LKnee;" angle="-20"/></slot>"#));
        let main = lower(&slot(r#"<slot name="m" delta="100"><move id="&RKnee;" angle="-30"/></slot>"#));
        let mut r = Reference::new(&main, &nao(), Some(&prep), Config::default());
        let run = on_plant(&mut r, 15);
        // The preparation ends at t + T ≥ 0.1 s (tick 4), unfinished; the main one starts at tick 5.
        assert!(run[..5].iter().all(|(_, c)| !c.finished && !c.joints[RKNEE].active));
        let (q, c) = &run[5];
        assert!(c.joints[LKNEE].active && c.joints[LKNEE].target == -20.0, "the prepared joint holds");
        assert_eq!(c.joints[RKNEE].target, sine(q[RKNEE], -30.0, -FRAC_PI_2, FRAC_PI_2, 0.1, CYCLE).0);
        assert!(run.iter().any(|(_, c)| c.finished));
    }

    #[test]
    fn a_repeated_slot_behavior_restarts_capturing_the_start_angle_anew() {
        let text = slot(r#"<slot name="s" delta="100"><move id="&LKnee;" angle="-20"/></slot>"#);
        let mut r = reference(&text, Config { repeat: Some(2), ..Config::default() });
        let run = on_plant(&mut r, 20);
        assert!(!run[4].1.finished, "the first run ends at tick 4 and the behavior goes on");
        let (q, c) = &run[5];
        assert!(q[LKNEE] < -1.0, "the plant has moved");
        assert_eq!(c.joints[LKNEE].target, sine(q[LKNEE], -20.0, -FRAC_PI_2, FRAC_PI_2, 0.1, CYCLE).0);
        assert!(run.iter().any(|(_, c)| c.finished));
    }

    #[test]
    fn the_duration_limit_stops_the_behavior_and_holds_the_last_targets() {
        // A 3 s slot stopped after 1 s: at the first tick where t + T reaches 1 s, t = 0.98 s.
        let text = slot(r#"<slot name="long" delta="3000"><move id="&LKnee;" angle="-60"/></slot>"#);
        let mut r = reference(&text, Config { duration: Some(1.0), ..Config::default() });
        let ticks: Vec<Commands> = (0..60).map(|k| r.tick(&still(k))).collect();
        let end = ticks.iter().position(|c| c.finished).expect("it stops");
        assert_eq!(end, 49);
        assert!(ticks[end].joints[LKNEE].target < ticks[end - 1].joints[LKNEE].target, "it moved until then");
        for c in &ticks[end + 1..] {
            assert!(c.finished);
            assert_eq!(c.joints[LKNEE].target, ticks[end].joints[LKNEE].target);
            assert_eq!(c.joints[LKNEE].velocity, 0.0);
        }
    }

    #[test]
    fn a_clock_that_is_not_finite_or_goes_backwards_advances_by_one_cycle() {
        let text = r#"<behavior description="d" auto_head="1"><slot delta="1"><move id="8" angle="-50"/></slot></behavior>"#;
        let mut r = reference(text, Config::default());
        let times = [0.0, 0.02, f64::NAN, 0.01, 0.08, f64::INFINITY];
        let clock = [0.0, 0.02, 0.04, 0.06, 0.08, 0.1];
        for (k, (&time, &c)) in times.iter().zip(&clock).enumerate() {
            let target = r.tick(&Sensors { time, ..still(k) }).joints[LKNEE].target;
            assert!(close(target, -50.0 * (c + CYCLE)), "tick {k}: {target}");
        }
    }
}
