//! The reference engine: a slow, plainly written interpreter of a [`Motion`] that implements
//! docs/semantics.md tick by tick, with the same interface as `vm::Engine`. It walks the IR with
//! [`eval`] and allocates freely; the differential tests hold the bytecode engine to it. It shares
//! nothing with `vm::engine` but the types of `vm` (and `crate::math`, `Func::apply`): two
//! independent implementations of one page.
//!
//! Readings of docs/semantics.md where the page leaves a choice (each is listed in the report
//! that introduced this file, so the page can be made to say it):
//! - Sensor values come in `Robot::sensors` order (the IR's `Sensor(i)`), not `Program::sensors`.
//! - Time `t` in every expression is the look-ahead `s` of the running phase: `min(t + T, δ)` in
//!   a slot, `t + T` in a periodic phase and a step sequence. What a phase evaluates once (δ, N,
//!   a wait's count, the cycle) is evaluated at its first tick with time `s = T`.
//! - Every time limit (slot δ, step timeout, periodic `repeat × cycle`, the `duration` limit)
//!   ends at the first tick where `t + T ≥ limit`, compared exactly; a NaN limit never ends.
//! - A wait `w n` ends at its k-th tick (k = 1, 2, ...) when `k ≥ n`: it lasts at least one tick.
//! - A sub-step count N is `floor(N)` when finite and at least 1, else 1. A joint converged when
//!   `|measured − sub-target| ≤ tolerance` with the unclamped sub-target; the check uses this
//!   tick's measured angle and the sub-target emitted at this tick, and the next sub-step starts
//!   at the next tick.
//! - `finished` is set when the main behavior ended: its last phase of its last repetition (for
//!   a periodic behavior, the phase end `t + T ≥ repeat × cycle`, so never without `repeat`), or
//!   the `duration` limit. A preparation behavior runs once (one cycle if periodic); `Config`'s
//!   repeat and duration apply to the main behavior only. `repeat = Some(0)` runs once.
//! - A behavior without phases lasts one tick, holding.
//! - NaN guard, per value: a target that is not finite is replaced by the joint's last emitted
//!   target; a velocity that is not finite by its last emitted velocity; a command that is not
//!   finite by its last emitted command (the PID state is then left as it was, and the gains are
//!   not recorded). The joint's `held` counter grows by one on a tick where any was replaced. A
//!   target is checked before it is clamped (an infinite target is held, not clamped).
//! - The PID runs only for active joints; its state (integral, previous error) persists while a
//!   joint is inactive, and D is 0 on a joint's first PID tick. An inactive joint reports its last
//!   target, velocity 0 and command 0. Held joints use the gains of their last good command.
//! - Anti-windup: the integral is first accumulated (and bounded so `|Ki·I|` ≤ max speed); if the
//!   output with it exceeds the speed limit with the sign of the error, the integral keeps its
//!   previous value and the output is computed again with that.
//! - Joints commanded by the preparation behavior stay active in the main one; after the end every
//!   commanded joint is active and holds (the linear slot's "inactive" applies only while one runs).
//! - `phase` is the index of the phase run at this tick in the running behavior; after the end, that
//!   of the last phase run. A measured angle at the first tick that is not finite counts as 0.
//! - The analytic velocity is not clamped to the joint's speed (only the command is).

use super::eval::{eval, Env};
use super::{Expr, Gains, Interp, Motion, Periodic, Phase, Slot, Steps};
use crate::robot::Robot;
use crate::vm::{Commands, Config, JointCommand, Sensors, CYCLE};

/// The reference engine for one motion (after an optional preparation motion).
pub struct Reference {
    prep: Option<Behavior>,
    main: Behavior,
    config: Config,
    limits: Vec<Limits>,
    /// The robot's default gains (kp, ki, kd).
    defaults: [f64; 3],
    stage: Stage,
    /// The phase to run next (or running) in the current stage's behavior.
    phase: usize,
    /// How many times the main behavior has started.
    repetition: u32,
    running: Option<Running>,
    /// The engine's clock (s): the server's time, or its own when the server's is unusable.
    clock: Option<f64>,
    main_start: Option<f64>,
    joints: Vec<JointState>,
    /// The phase reported (the last one run).
    shown_phase: usize,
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
    Move { pos: f64, vel: f64, gains: [f64; 3] },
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
        }
    }

    /// One cycle: reads the sensors, advances the behavior, returns the commands.
    pub fn tick(&mut self, sensors: &Sensors) -> Commands {
        let now = self.advance_clock(sensors.time);
        let measured: Vec<f64> = (0..self.limits.len()).map(|j| sensors.joints.get(j).copied().unwrap_or(f64::NAN)).collect();
        if self.joints.is_empty() {
            self.init_joints(&measured);
        }

        let (drives, ended) = match self.stage {
            Stage::Done => (self.holds(), false),
            Stage::Prep | Stage::Main => self.run_phase(now, sensors, &measured),
        };

        let mut out = Commands { joints: Vec::new(), phase: self.shown_phase, finished: false, held: Vec::new() };
        for (j, drive) in drives.into_iter().enumerate() {
            out.joints.push(self.emit(j, drive, measured[j]));
        }

        if ended {
            self.end_phase();
        }
        if let (Some(limit), Some(start), Stage::Main) = (self.config.duration, self.main_start, self.stage) {
            if (now - start) + CYCLE >= limit {
                self.stage = Stage::Done;
            }
        }
        out.finished = self.stage == Stage::Done;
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

    fn behavior(&self) -> &Behavior {
        match self.stage {
            Stage::Prep => self.prep.as_ref().unwrap_or(&self.main),
            _ => &self.main,
        }
    }

    /// Runs (starting it if needed) the current phase: what drives each joint, and whether the
    /// phase ended at this tick.
    fn run_phase(&mut self, now: f64, sensors: &Sensors, measured: &[f64]) -> (Vec<Drive>, bool) {
        if self.stage == Stage::Main && self.main_start.is_none() {
            self.main_start = Some(now);
            self.repetition = 1;
        }
        if self.behavior().motion.phases.is_empty() {
            return (self.holds(), true);
        }
        self.shown_phase = self.phase;
        let mut running = match self.running.take() {
            Some(r) => r,
            None => Running { start: now, theta_i: measured.to_vec(), ticks: 0, init: self.start_phase(sensors) },
        };
        running.ticks = running.ticks.saturating_add(1);
        let t = now - running.start;
        let b = self.behavior();
        let mut drives = self.holds();
        let env = |time: f64| Env { time, sensors: &sensors.sensors, joints: &sensors.joints, params: &b.params };
        let ended = match (&b.motion.phases[self.phase], &mut running.init) {
            (Phase::Slot(slot), Init::Slot { delta }) => {
                let delta = *delta;
                // s = min(t + T, δ): every timed target is computed for the end of this cycle.
                let s = crate::math::min(t + CYCLE, delta);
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
                        Interp::Linear => linear(theta_i, theta_f, delta, t),
                    };
                    set(&mut drives, j, Drive::Move { pos, vel, gains: self.gains(&mv.gains, &env) });
                }
                // A slot ends at the first tick where t + T ≥ δ.
                t + CYCLE >= delta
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
                    // Sub-step j of N targets θi + (θt − θi)·j/N.
                    let target = theta_i + (theta_t - theta_i) * f64::from(*sub) / f64::from(*substeps);
                    let tolerance = eval(&st.tolerance, &env);
                    converged &= (measured.get(j).copied().unwrap_or(f64::NAN) - target).abs() <= tolerance;
                    // Eq. 6.3, ω = γ(θtarget − θcurrent): a P controller with kp = γ.
                    set(&mut drives, j, Drive::Move { pos: target, vel: 0.0, gains: [gamma, 0.0, 0.0] });
                }
                let last = converged && *sub >= *substeps;
                if converged && !last {
                    *sub += 1;
                }
                // The timeout (Table 6.1) ends a sequence that never converges.
                last || t + CYCLE >= self.config.step_timeout
            }
            (Phase::Steps(Steps::Wait { .. }), Init::Wait { cycles }) => f64::from(running.ticks) >= *cycles,
            (Phase::Periodic(p), Init::Periodic { cycle }) => {
                let s = t + CYCLE;
                let env = env(s);
                for osc in &p.oscillators {
                    let mut pos = 0.0;
                    let mut vel = 0.0;
                    for term in &osc.terms {
                        let (f, df) = fourier_term(
                            eval(&term.amplitude, &env),
                            eval(&term.period, &env),
                            eval(&term.phase, &env),
                            eval(&term.offset, &env),
                            s,
                        );
                        pos += f;
                        vel += df;
                    }
                    set(&mut drives, osc.joint as usize, Drive::Move { pos, vel, gains: self.gains(&osc.gains, &env) });
                }
                let repeat = match self.stage {
                    Stage::Prep => Some(1),
                    _ => self.config.repeat.map(|n| n.max(1)),
                };
                // Continuous time; ends at the first tick where t + T ≥ repeat × cycle.
                repeat.is_some_and(|n| t + CYCLE >= f64::from(n) * *cycle)
            }
            _ => unreachable!("a phase's init matches its kind"),
        };
        self.running = Some(running);
        (drives, ended)
    }

    /// What a phase evaluates once, at its first tick (time s = T).
    fn start_phase(&self, sensors: &Sensors) -> Init {
        let b = self.behavior();
        let env = Env { time: CYCLE, sensors: &sensors.sensors, joints: &sensors.joints, params: &b.params };
        match &b.motion.phases[self.phase] {
            Phase::Slot(Slot { duration, .. }) => Init::Slot { delta: eval(duration, &env) },
            Phase::Steps(Steps::Moves { substeps, .. }) => {
                let n = substeps.as_ref().map_or(1.0, |n| eval(n, &env));
                let substeps = if n.is_finite() && n >= 1.0 { n.min(f64::from(u32::MAX)).floor() as u32 } else { 1 };
                Init::Steps { substeps, sub: 1 }
            }
            Phase::Steps(Steps::Wait { cycles, .. }) => Init::Wait { cycles: eval(cycles, &env) },
            Phase::Periodic(Periodic { cycle, oscillators, .. }) => {
                // The behavior's `<delta>`, else the longest period of its terms.
                let cycle = match cycle {
                    Some(c) => eval(c, &env),
                    None => oscillators
                        .iter()
                        .flat_map(|o| &o.terms)
                        .fold(0.0, |longest, term| crate::math::max(longest, eval(&term.period, &env))),
                };
                Init::Periodic { cycle }
            }
        }
    }

    /// A move's or joint's gains, each the robot's default where not written.
    fn gains(&self, g: &Gains, env: &Env) -> [f64; 3] {
        let pick = |e: &Option<Expr>, default: f64| e.as_ref().map_or(default, |e| eval(e, env));
        [pick(&g.kp, self.defaults[0]), pick(&g.ki, self.defaults[1]), pick(&g.kd, self.defaults[2])]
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
            Stage::Main => {
                // A periodic behavior repeats inside its phase (continuous time).
                let repeats = if self.main.periodic { 1 } else { self.config.repeat.unwrap_or(1).max(1) };
                if self.repetition < repeats {
                    self.repetition += 1;
                } else {
                    self.stage = Stage::Done;
                }
            }
            Stage::Done => {}
        }
    }

    /// Clamps, guards and runs the PID for one joint.
    fn emit(&mut self, j: usize, drive: Drive, measured: f64) -> JointCommand {
        let limits = self.limits[j];
        let state = &mut self.joints[j];
        let (pos, vel, gains) = match drive {
            Drive::Inactive => {
                return JointCommand { active: false, target: state.target, velocity: 0.0, command: 0.0 };
            }
            Drive::Hold => (state.target, 0.0, state.gains),
            Drive::Move { pos, vel, gains } => (pos, vel, gains),
        };
        state.commanded = true;
        let mut replaced = false;

        // Targets are clamped to the joint's range; the velocity is 0 where the target is clamped.
        // A value that is not finite is never emitted: the last good one is held.
        let (target, velocity) = if pos.is_finite() {
            let target = crate::math::clamp(pos, limits.min, limits.max);
            (target, if target != pos { 0.0 } else { vel })
        } else {
            replaced = true;
            (state.target, vel)
        };
        let velocity = if velocity.is_finite() {
            velocity
        } else {
            replaced = true;
            state.velocity
        };
        state.target = target;
        state.velocity = velocity;

        let (kp, ki, kd) = (gains[0], gains[1], gains[2]);
        // PID, eq. 5.8, T = 0.02 s, the error in rad and the output in rad/s.
        let vmax = limits.max_speed.to_radians();
        // e[n] = target − measured
        let e = (target - measured).to_radians();
        // D[n] = (e[n] − e[n−1]) / T, 0 on the first tick (no derivative kick)
        let d = state.error.map_or(0.0, |prev| (e - prev) / CYCLE);
        // Anti-windup: Ki·|I| never exceeds the maximum speed ...
        let bound = |i: f64| if (ki * i).abs() > vmax { (vmax / ki.abs()).copysign(i) } else { i };
        // I[n] = I[n−1] + T·e[n]
        let mut integral = bound(state.integral + CYCLE * e);
        // u[n] = Kp·P[n] + Ki·I[n] + Kd·D[n], P[n] = e[n]
        let u = kp * e + ki * integral + kd * d;
        // ... and the integral is not accumulated on a tick whose output saturates the speed limit
        // in the direction of the error.
        let u = if u.abs() > vmax && u * e > 0.0 {
            integral = bound(state.integral);
            kp * e + ki * integral + kd * d
        } else {
            u
        };
        let command = u.to_degrees();
        let command = if command.is_finite() {
            state.integral = integral;
            state.error = Some(e);
            state.gains = gains;
            // Commands are clamped to ± the joint's maximum speed.
            crate::math::clamp(command, -limits.max_speed, limits.max_speed)
        } else {
            replaced = true;
            state.command
        };
        state.command = command;
        if replaced {
            state.held += 1;
        }
        JointCommand { active: true, target, velocity, command }
    }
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
            periodic: motion.phases.iter().any(|p| matches!(p, Phase::Periodic(_))),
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

/// Linear interpolation from θi to θf over δ at local time t (FCPCodebase): target and derivative.
pub fn linear(theta_i: f64, theta_f: f64, delta: f64, t: f64) -> (f64, f64) {
    // progress = min(1, (t + T) / δ)
    let progress = crate::math::min(1.0, (t + CYCLE) / delta);
    // f = θi + (θf − θi)·progress,  f' = (θf − θi)/δ while progress < 1, else 0
    let f = theta_i + (theta_f - theta_i) * progress;
    let df = if progress < 1.0 { (theta_f - theta_i) / delta } else { 0.0 };
    (f, df)
}

/// One term of a partial Fourier series at s (seed §6.3, eq. 6.7): A·sin(2π/T·s + φ) + c and its
/// derivative A·2π/T·cos(2π/T·s + φ).
pub fn fourier_term(amplitude: f64, period: f64, phase: f64, offset: f64, s: f64) -> (f64, f64) {
    let omega = 2.0 * std::f64::consts::PI / period;
    (amplitude * (omega * s + phase).sin() + offset, amplitude * omega * (omega * s + phase).cos())
}

#[cfg(test)]
mod tests {
}
