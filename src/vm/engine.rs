//! The engine: runs a verified program tick by tick, exactly as docs/semantics.md says.
//!
//! Each tick:
//! 1. advance the clock (the server's time, or the last one plus `CYCLE` when the server's is
//!    not finite or goes backwards);
//! 2. if a phase starts, capture θi (the measured angles; the last target where one is not
//!    finite), fill the inputs and run its init block (with `r0 = T`, the time the phase's first
//!    tick sees);
//! 3. set `r0 = s` (`t + T`, clamped to a slot's δ), fill the inputs and run its tick block, whose
//!    `Emit`/`Step` ops guard, clamp and store each moved joint's target, velocity and gains;
//! 4. decide by the phase's kind whether it ends (the next phase, repetition or program starts
//!    at the next tick), and whether the behavior has finished;
//! 5. run the PID of every active joint on its target (the emitted one, or the held last one),
//!    reset the PID of every inactive one, and fill `Commands`.
//!
//! Every time limit is tested as `(t + T) + TIME_EPS ≥ limit` (docs/semantics.md, "Time limits"),
//! like a slot's δ: the step timeout, a periodic phase's cycles, and `Config::duration` (on
//! behavior time), so that server times such as 12.34 − 12.16 still end a 0.2 s slot after 10
//! cycles.

use super::fuse::{fuse, Inst};
use super::pid::{fcp, Pid};
use super::{Commands, Config, JointCommand, Role, Sensors, Start, Timeout, CYCLE, TIME_EPS};
use crate::bc::op::Op;
use crate::bc::program::{Control, Input, JointInfo, PhaseKind, Program, Repeat, Verified};
use crate::ir::odw::{self, Controls, Geometry, Side};

/// The most sub-steps a step sequence has.
const MAX_SUBSTEPS: f64 = 1e9;

/// True when `s` has reached `limit` (always, for a NaN limit; never for +∞).
fn reached(s: f64, limit: f64) -> bool {
    limit.is_nan() || s + TIME_EPS >= limit
}

pub struct Engine {
    /// The preparation behavior (if any), the main one, and the one that follows it (if any);
    /// `stage` indexes it.
    progs: Vec<Loaded>,
    stage: usize,
    config: Config,
    joints: Vec<Joint>,
    start_angles: Vec<f64>,
    commands: Commands,
    /// The engine's clock (s) and whether it has ticked yet.
    clock: f64,
    started: bool,
    main_start: f64,
    /// When the running behavior started (for `Config::switch_after`).
    stage_start: f64,
    /// The running phase: its index, whether it starts at the next tick, and what its init
    /// block gave.
    phase: usize,
    starting: bool,
    phase_start: f64,
    duration: f64,
    substeps: f64,
    /// The current sub-step (1-based) of a step phase, or the ticks run by a wait.
    count: f64,
    /// Repetitions of the running program completed.
    rep: u32,
    /// The control law of the program that ran last.
    control: Control,
    /// The main behavior has run a tick (the preparation, if any, is over).
    main_begun: bool,
}

struct Loaded {
    program: Program,
    /// The program's code as the interpreter runs it, and per phase its init and tick blocks
    /// in it (`fuse`).
    code: Vec<Inst>,
    blocks: Vec<Blocks>,
    regs: Vec<f64>,
    /// How many times the program runs, `None` until stopped (periodic programs run once and
    /// repeat in their phase).
    repeat: Option<u32>,
    /// How many cycles a periodic phase runs (infinite: until stopped).
    cycles: f64,
    role: Role,
    /// Per phase: its timeouts so far (made with the program, so a timeout allocates nothing).
    timeouts: Vec<Option<Timeout>>,
}

/// One joint's state. `target`, `velocity` and `gains` are the last good values.
pub(super) struct Joint {
    min: f64,
    max: f64,
    max_speed: f64,
    target: f64,
    /// The last good target and velocity before the clamp to the range: an FCP slot's target as
    /// written and its ramp's slope at its last tick (docs/semantics.md).
    raw: f64,
    slope: f64,
    velocity: f64,
    gains: [f64; 3],
    command: f64,
    pid: Pid,
    /// Commanded since the engine started; moved at this tick.
    commanded: bool,
    moved: bool,
    /// A value was NaN or infinite at this tick.
    bad: bool,
}

/// Which joints are active at a tick.
#[derive(Clone, Copy, PartialEq)]
enum Activity {
    /// Every joint commanded so far (holding those not moved).
    Commanded,
    /// Only the joints moved at this tick (a linear, FCP slot).
    Moved,
}

/// What `Emit` and `Step` see while a block runs.
pub(super) struct Cx<'a> {
    pub(super) joints: &'a mut [Joint],
    pub(super) measured: &'a [f64],
    /// j/N for a step phase's sub-step j.
    pub(super) fraction: f64,
    /// Every `Step` joint so far is within its tolerance.
    pub(super) within: bool,
    /// The `Step` joint so far furthest from its target, of those not within their tolerance,
    /// and how far (°).
    pub(super) worst: Option<(u16, f64)>,
}

/// The behaviors of one run, verified: the main one, the one run before it (`--prep`) and those
/// that follow it, in order, each when the one before it ends (`--then`; `mdlc run A B`).
#[derive(Clone, Debug)]
pub struct Programs {
    pub prep: Option<Verified>,
    pub main: Verified,
    pub then: Vec<Verified>,
}

impl Programs {
    /// Every program in the order they run ([`Commands::stage`]).
    pub fn in_order(&self) -> Vec<&Verified> {
        self.prep.iter().chain(std::iter::once(&self.main)).chain(&self.then).collect()
    }

    /// An engine that runs them in turn ([`Engine::sequence`]).
    pub fn engine(self, config: Config) -> Engine {
        Engine::sequence(self.prep, self.main, self.then, config)
    }
}

impl Engine {
    /// An engine running `main`, after `prep` if given. Both must be for the same robot (the
    /// joint table is the main program's, completed by the preparation's).
    pub fn new(main: Verified, prep: Option<Verified>, config: Config) -> Engine {
        Engine::sequence(prep, main, Vec::new(), config)
    }

    /// An engine running `prep` (if given), then `main`, then each of `then` in turn, each when
    /// the one before it ends by itself or after [`Config::switch_after`]. All must be for the
    /// same robot (the joint table is the main program's, completed by the others').
    pub fn sequence(prep: Option<Verified>, main: Verified, then: Vec<Verified>, config: Config) -> Engine {
        let repeat = config.repeat;
        let main_at = usize::from(prep.is_some());
        let progs: Vec<Loaded> = [(prep, Role::Prep), (Some(main), Role::Main)]
            .into_iter()
            .chain(then.into_iter().map(|t| (Some(t), Role::Then)))
            .filter_map(|(v, role)| v.map(|v| Loaded::new(v.into_program(), role, if role == Role::Main { repeat } else { None })))
            .collect();
        let main = &progs[main_at].program;
        let n = progs.iter().map(|p| p.program.joints.len()).max().unwrap_or(0);
        let gains = main.default_gains.map(|g| if g.is_finite() { g } else { 0.0 });
        let control = main.control;
        let joints = (0..n)
            .map(|j| {
                let info = main.joints.get(j).or_else(|| progs.iter().find_map(|p| p.program.joints.get(j)));
                Joint::new(info, gains)
            })
            .collect();
        Engine {
            progs,
            stage: 0,
            config,
            joints,
            start_angles: vec![f64::NAN; n],
            commands: Commands { joints: vec![JointCommand::default(); n], phase: 0, finished: false, held: vec![0; n], timed_out: false, stage: 0 },
            clock: 0.0,
            started: false,
            main_start: 0.0,
            stage_start: 0.0,
            phase: 0,
            starting: true,
            phase_start: 0.0,
            duration: 0.0,
            substeps: 1.0,
            count: 0.0,
            rep: 0,
            control,
            main_begun: false,
        }
    }

    /// Whether the behavior is over (its last phase ran, or a limit stopped it); the engine then
    /// holds every commanded joint. A gait (periodic phase) is over only by its repeat count or
    /// the duration limit; its `finished` flag says when its first cycle ended.
    pub fn ended(&self) -> bool {
        self.started && self.stage >= self.progs.len()
    }

    /// Whether the run goes on until stopped: a behavior after the preparation is a gait
    /// (periodic phase) without a count or repeats forever (`mdlc: repeat(forever)`), and
    /// [`Config::switch_after`] does not hand it over to another.
    pub fn runs_until_stopped(&self) -> bool {
        self.until_stopped().is_some()
    }

    /// The behavior (in run order, [`Commands::stage`]) that keeps the run going until stopped,
    /// if one does ([`Engine::runs_until_stopped`]).
    pub fn until_stopped(&self) -> Option<usize> {
        let last = self.progs.len() - 1;
        self.progs.iter().enumerate().position(|(k, p)| p.role != Role::Prep && p.until_stopped() && (k == last || self.config.switch_after.is_none()))
    }

    /// Whether a behavior follows one that runs until stopped, so that it never starts.
    pub fn then_never_starts(&self) -> bool {
        self.never_started().is_some()
    }

    /// The first behavior (in run order, [`Commands::stage`]) that never starts, as the one
    /// before it runs until stopped.
    pub fn never_started(&self) -> Option<usize> {
        if self.config.switch_after.is_some() {
            return None;
        }
        let first = self.progs.iter().position(|p| p.role != Role::Prep && p.until_stopped())?;
        (first + 1 < self.progs.len()).then_some(first + 1)
    }

    /// The control law of the program that ran at the last tick (the main program's before the
    /// first): how its `command`s were made.
    pub fn control(&self) -> Control {
        self.control
    }

    /// Whether the main behavior has run a tick yet (the preparation behavior, if any, is over).
    pub fn main_begun(&self) -> bool {
        self.main_begun
    }

    /// Every step sequence that ended by its timeout so far, once each (with how many times it
    /// did), the preparation's first, then in phase order.
    pub fn timeouts(&self) -> impl Iterator<Item = &Timeout> + '_ {
        self.progs.iter().flat_map(|p| p.timeouts.iter().flatten())
    }

    /// The commands of the last tick (all joints inactive before the first).
    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    /// One cycle: reads the sensors, advances the behavior, returns the commands.
    pub fn tick(&mut self, sensors: &Sensors) -> &Commands {
        let measured = |j: usize| sensors.joints.get(j).copied().unwrap_or(f64::NAN);
        if !self.started {
            self.started = true;
            self.clock = if sensors.time.is_finite() { sensors.time } else { 0.0 };
            for (j, joint) in self.joints.iter_mut().enumerate() {
                let m = measured(j);
                let m = if m.is_finite() { m } else { 0.0 };
                joint.target = m.clamp(joint.min, joint.max);
            }
        } else if sensors.time.is_finite() && sensors.time >= self.clock {
            self.clock = sensors.time;
        } else {
            self.clock += CYCLE;
        }
        self.commands.timed_out = false;
        // After the end every commanded joint holds (docs/semantics.md, "Life cycle").
        let activity = if self.stage < self.progs.len() {
            self.run(sensors)
        } else {
            self.commands.stage = self.progs.len();
            Activity::Commanded
        };
        let is_active = |joint: &Joint| match activity {
            Activity::Commanded => joint.commanded,
            Activity::Moved => joint.moved,
        };
        // FCP's rule leaves every joint at rest when all of them have settled (docs/semantics.md).
        let at_rest = self.control == Control::FcpStep
            && self
                .joints
                .iter()
                .enumerate()
                .filter(|(_, joint)| is_active(joint))
                .all(|(j, joint)| fcp::settled(joint.target - measured(j), fcp::predicted(joint.command)));
        for (j, (joint, out)) in self.joints.iter_mut().zip(&mut self.commands.joints).enumerate() {
            let active = is_active(joint);
            if !joint.moved || !active {
                joint.velocity = 0.0;
            }
            if active {
                let command = match self.control {
                    Control::Pid => joint.pid.step(joint.target, measured(j), joint.gains, joint.max_speed),
                    Control::FcpStep if at_rest => Some(0.0),
                    Control::FcpStep => {
                        fcp::command(joint.target - measured(j), fcp::predicted(joint.command)).map(|u| u.clamp(-joint.max_speed, joint.max_speed))
                    }
                };
                match command {
                    Some(u) => joint.command = u,
                    None => joint.bad = true,
                }
            } else {
                // An inactive joint is not commanded, and its PID starts afresh when it is again.
                joint.pid = Pid::default();
                joint.command = 0.0;
                joint.bad = false;
            }
            *out = JointCommand { active, target: joint.target, velocity: joint.velocity, command: joint.command };
            if joint.bad {
                self.commands.held[j] = self.commands.held[j].saturating_add(1);
            }
            joint.moved = false;
            joint.bad = false;
        }
        &self.commands
    }

    /// Steps 2–4 of the loop for the running program; says which joints are active.
    fn run(&mut self, sensors: &Sensors) -> Activity {
        self.commands.stage = self.stage;
        let prog = &mut self.progs[self.stage];
        self.control = prog.program.control;
        self.main_begun |= prog.role == Role::Main;
        let Some(phase) = prog.program.phases.get(self.phase).cloned() else {
            // A program without phases ends at its first tick.
            self.end_program();
            return Activity::Commanded;
        };
        if self.starting {
            self.starting = false;
            if self.phase == 0 && self.rep == 0 {
                self.stage_start = self.clock;
                if prog.role == Role::Main {
                    self.main_start = self.clock;
                }
            }
            self.phase_start = self.clock;
            // θi: the measured angle, or the last target where that is not finite (or where the
            // configuration starts commanded joints from their targets). An FCP slot after the
            // first starts from the chain its predecessors left in `start_angles` instead.
            let chained = phase.kind == (PhaseKind::Slot { hold: false }) && self.phase > 0;
            if !chained {
                let from_target = self.config.start == Start::Target;
                for (j, (a, joint)) in self.start_angles.iter_mut().zip(&self.joints).enumerate() {
                    let m = sensors.joints.get(j).copied().unwrap_or(f64::NAN);
                    *a = if m.is_finite() && !(from_target && joint.commanded) { m } else { joint.target };
                }
            }
            // What a phase evaluates once sees the time of its first tick, s = T.
            prog.fill_inputs(sensors, &self.start_angles, CYCLE);
            let init = prog.blocks[self.phase].0.clone();
            prog.run(init, &mut Cx { joints: &mut self.joints, measured: &sensors.joints, fraction: 1.0, within: true, worst: None });
            self.duration = prog.regs[phase.duration as usize];
            let n = phase.substeps.map_or(1.0, |r| prog.regs[r as usize]);
            self.substeps = if n.is_finite() && n >= 1.0 { n.min(MAX_SUBSTEPS).floor() } else { 1.0 };
            self.count = if phase.kind == PhaseKind::Steps { 1.0 } else { 0.0 };
        }
        let kind = phase.kind;
        let s = self.clock - self.phase_start + CYCLE;
        let r0 = match kind {
            PhaseKind::Slot { .. } if reached(s, self.duration) => self.duration,
            _ => s,
        };
        prog.fill_inputs(sensors, &self.start_angles, r0);
        let mut cx = Cx { joints: &mut self.joints, measured: &sensors.joints, fraction: self.count / self.substeps, within: true, worst: None };
        let tick = prog.blocks[self.phase].1.clone();
        prog.run(tick, &mut cx);
        let (within, worst) = (cx.within, cx.worst);
        self.commands.phase = self.phase;
        let ended = match kind {
            PhaseKind::Slot { .. } => reached(s, self.duration),
            PhaseKind::Steps => {
                if within {
                    self.count += 1.0;
                }
                let converged = self.count > self.substeps;
                let timed_out = !converged && reached(s, self.config.step_timeout.unwrap_or(prog.program.step_timeout));
                if timed_out {
                    self.commands.timed_out = true;
                    let record = &mut prog.timeouts[self.phase];
                    match record {
                        Some(t) => t.times = t.times.saturating_add(1),
                        None => *record = Some(Timeout { role: prog.role, stage: self.stage, phase: self.phase, after: s, worst, times: 1 }),
                    }
                }
                converged || timed_out
            }
            PhaseKind::Wait => {
                self.count += 1.0;
                self.duration.is_nan() || self.count >= self.duration
            }
            PhaseKind::Periodic => {
                if prog.role == Role::Main && reached(s, self.duration) {
                    self.commands.finished = true;
                }
                prog.cycles.is_finite() && reached(s, prog.cycles * self.duration)
            }
        };
        let linear = kind == (PhaseKind::Slot { hold: false });
        let activity = if linear { Activity::Moved } else { Activity::Commanded };
        if ended && linear {
            // FCP's ramp runs on past θf on a last tick that passes δ; the next FCP slot starts
            // each joint this one moved from its target as written (docs/semantics.md).
            let past = s - self.duration;
            for (a, joint) in self.start_angles.iter_mut().zip(&mut self.joints).filter(|(_, joint)| joint.moved) {
                if past > TIME_EPS {
                    joint.overshoot(past);
                }
                *a = joint.raw;
            }
        }
        if ended {
            self.starting = true;
            self.phase += 1;
            if self.phase == self.progs[self.stage].program.phases.len() {
                self.end_program();
            }
        }
        // A behavior that another follows hands over at `switch_after` of its own time.
        if let Some(after) = self.config.switch_after {
            let role = self.progs.get(self.stage).map(|p| p.role);
            if role.is_some_and(|r| r != Role::Prep) && self.stage + 1 < self.progs.len() && reached(self.clock - self.stage_start + CYCLE, after) {
                self.next_program();
            }
        }
        // The limit counts from the main behavior's start and stops the one after it too.
        if let Some(limit) = self.config.duration {
            if self.main_begun && self.stage < self.progs.len() && reached(self.clock - self.main_start + CYCLE, limit) {
                self.finish();
            }
        }
        activity
    }

    /// The running program has run its last phase: repeat it, or go on to the next one.
    fn end_program(&mut self) {
        self.phase = 0;
        self.starting = true;
        self.rep += 1;
        if self.progs[self.stage].repeat.is_some_and(|n| self.rep >= n) {
            self.next_program();
        }
    }

    /// The running program hands over to the next one (from its next tick), or the run ends.
    fn next_program(&mut self) {
        // The main behavior is finished when it ends, whatever follows it.
        self.commands.finished |= self.progs[self.stage].role == Role::Main;
        self.phase = 0;
        self.starting = true;
        self.rep = 0;
        self.stage += 1;
        if self.stage == self.progs.len() {
            self.finish();
        }
    }

    fn finish(&mut self) {
        self.stage = self.progs.len();
        self.commands.finished = true;
    }
}

impl Loaded {
    /// `repeat`: the run's count (the main behavior's), which comes before the program's own.
    fn new(program: Program, role: Role, repeat: Option<u32>) -> Loaded {
        let mut regs = vec![0.0; program.registers as usize];
        let first = program.const_reg(0) as usize;
        regs[first..first + program.consts.len()].copy_from_slice(&program.consts);
        let periodic = program.phases.iter().any(|p| p.kind == PhaseKind::Periodic);
        // The run's count first, else the program's own (its `repeat` directive).
        let asked = repeat.map(|n| Repeat::Times(n.max(1))).or(program.repeat);
        let (repeat, cycles) = match (role == Role::Prep, periodic, asked) {
            (true, _, _) => (Some(1), 1.0),
            (false, false, None) => (Some(1), 1.0),
            (false, false, Some(Repeat::Times(n))) => (Some(n.max(1)), 1.0),
            (false, false, Some(Repeat::Forever)) => (None, 1.0),
            (false, true, Some(Repeat::Times(n))) => (Some(1), f64::from(n.max(1))),
            (false, true, _) => (Some(1), f64::INFINITY),
        };
        let (code, blocks) = translate(&program);
        let timeouts = vec![None; program.phases.len()];
        Loaded { program, code, blocks, regs, repeat, cycles, role, timeouts }
    }

    fn until_stopped(&self) -> bool {
        self.repeat.is_none() || self.cycles.is_infinite()
    }

    fn fill_inputs(&mut self, sensors: &Sensors, start_angles: &[f64], r0: f64) {
        let get = |xs: &[f64], i: u16| xs.get(i as usize).copied().unwrap_or(f64::NAN);
        self.regs[0] = r0;
        for (r, input) in self.regs[1..].iter_mut().zip(&self.program.inputs) {
            *r = match *input {
                Input::Sensor(i) => get(&sensors.sensors, i),
                Input::Joint(j) => get(&sensors.joints, j),
                Input::StartAngle(j) => get(start_angles, j),
                Input::Param(i) => self.program.params.get(i as usize).map_or(f64::NAN, |p| p.1),
            };
        }
    }

    fn run(&mut self, block: std::ops::Range<u32>, cx: &mut Cx) {
        // SAFETY: `self.code` is the translation of this verified program's blocks and
        // `self.regs` its register file, sized to its register count when it was loaded.
        unsafe { exec(&self.code[block.start as usize..block.end as usize], &mut self.regs, cx) };
    }
}

/// A phase's init and tick blocks, as ranges of the translated code.
pub(super) type Blocks = (std::ops::Range<u32>, std::ops::Range<u32>);

/// The program's code with superinstructions, and each phase's blocks in it.
pub(super) fn translate(p: &Program) -> (Vec<Inst>, Vec<Blocks>) {
    let mut code = Vec::with_capacity(p.code.len());
    let block = |r: &std::ops::Range<u32>, code: &mut Vec<Inst>| {
        let start = code.len() as u32;
        fuse(&p.code[r.start as usize..r.end as usize], code);
        start..code.len() as u32
    };
    let blocks = p.phases.iter().map(|ph| (block(&ph.init, &mut code), block(&ph.tick, &mut code))).collect();
    (code, blocks)
}

/// Runs straight-line code on a register file: the interpreter proper.
///
/// # Safety
///
/// Registers are read and written without bounds checks, so every register operand of `code`
/// must be below `r.len()`: `code` must be the translation of blocks of a verified program (the
/// verifier proved each operand below the program's register count) and `r` that program's
/// register file, whose length is that count. Both callers (`Loaded::run`,
/// `Expression::eval`) hold the two together. Joint operands are checked against `cx`.
pub(super) unsafe fn exec(code: &[Inst], r: &mut [f64], cx: &mut Cx) {
    macro_rules! g {
        ($i:expr) => {{
            let i = $i as usize;
            debug_assert!(i < r.len());
            // SAFETY: `i` is a register operand of `code`, below `r.len()` by `exec`'s contract;
            // checked in debug builds.
            unsafe { *r.get_unchecked(i) }
        }};
    }
    macro_rules! w {
        ($i:expr) => {{
            let i = $i as usize;
            debug_assert!(i < r.len());
            // SAFETY: as for `g`: a register operand, below `r.len()` by the contract.
            unsafe { r.get_unchecked_mut(i) }
        }};
    }
    for inst in code {
        let op = match *inst {
            Inst::Op(op) => op,
            Inst::MulAdd { t, d, a, b, c } => {
                let p = g!(a) * g!(b);
                *w!(t) = p;
                *w!(d) = p + g!(c);
                continue;
            }
            Inst::CallMul { t, d, f, x, k } => {
                let v = f.apply1(g!(x));
                *w!(t) = v;
                *w!(d) = g!(k) * v;
                continue;
            }
        };
        match op {
            Op::Mov { dst, a } => *w!(dst) = g!(a),
            Op::Neg { dst, a } => *w!(dst) = -g!(a),
            Op::Add { dst, a, b } => *w!(dst) = g!(a) + g!(b),
            Op::Sub { dst, a, b } => *w!(dst) = g!(a) - g!(b),
            Op::Mul { dst, a, b } => *w!(dst) = g!(a) * g!(b),
            Op::Div { dst, a, b } => *w!(dst) = g!(a) / g!(b),
            Op::Pow { dst, a, b } => *w!(dst) = g!(a).powf(g!(b)),
            Op::Call1 { f, dst, a } => *w!(dst) = f.apply1(g!(a)),
            Op::Call2 { f, dst, a, b } => *w!(dst) = f.apply2(g!(a), g!(b)),
            Op::Clamp { dst, x, lo, hi } => *w!(dst) = crate::math::clamp(g!(x), g!(lo), g!(hi)),
            Op::FourierTerm { pos, vel, amp, omega, phase, offset } => {
                let (a, w) = (g!(amp), g!(omega));
                let x = w * g!(0) + g!(phase);
                *w!(pos) += a * x.sin() + g!(offset);
                *w!(vel) += a * w * x.cos();
            }
            Op::SineInterp { pos, vel, from, to, phasei, phasef, duration } => {
                let (from, to, pi, pf, d) = (g!(from), g!(to), g!(phasei), g!(phasef), g!(duration));
                let a = (to - from) / (pf.sin() - pi.sin());
                let w = (pf - pi) / d;
                let x = w * g!(0) + pi;
                // At the slot's last tick (s = δ) the formula gives θf up to rounding; emit it
                // exactly (also for a δ that is NaN, when every tick is the last).
                *w!(pos) = if g!(0) >= d || d.is_nan() { to } else { a * x.sin() + (from - a * pi.sin()) };
                *w!(vel) = a * w * x.cos();
            }
            Op::LinearInterp { pos, vel, from, to, duration } => {
                let (from, to, d) = (g!(from), g!(to), g!(duration));
                // p = 1 at the slot's last tick (s = δ, or a δ that is NaN), where the target is
                // exactly θf; the velocity is the ramp's slope on every tick of the slot.
                let p = if g!(0) < d { crate::math::min(1.0, g!(0) / d) } else { 1.0 };
                *w!(pos) = lerp(from, to, p);
                *w!(vel) = (to - from) / d;
            }
            Op::Emit { joint, pos, vel, kp, ki, kd } => {
                let gains = [g!(kp), g!(ki), g!(kd)];
                cx.joints[joint as usize].emit(g!(pos), g!(vel), gains);
            }
            Op::Odw { leg, out, args, geom } => {
                let side = if leg & 1 == 0 { Side::Left } else { Side::Right };
                let c = Controls {
                    ar: g!(args + 1),
                    ap: g!(args + 2),
                    ay: g!(args + 3),
                    vshort: g!(args + 4),
                    oshort: g!(args + 5),
                    vload: g!(args + 6),
                    vswing: g!(args + 7),
                    oswing: g!(args + 8),
                };
                let dims = Geometry { thigh: g!(geom), thigh_tilt: g!(geom + 1), shank: g!(geom + 2), shank_tilt: g!(geom + 3) };
                let q = odw::leg_angles(side, leg & 2 == 0, g!(args), &c, &dims);
                for (k, a) in q.into_iter().enumerate() {
                    *w!(out + k as u16) = a;
                }
            }
            Op::Step { joint, from, to, tol, gain } => {
                let j = &mut cx.joints[joint as usize];
                j.emit(lerp(g!(from), g!(to), cx.fraction), 0.0, [g!(gain), 0.0, 0.0]);
                let m = cx.measured.get(joint as usize).copied().unwrap_or(f64::NAN);
                let off = (m - j.target).abs();
                // Within only when both are numbers: a NaN is never within its tolerance.
                let within = off <= g!(tol);
                if !within {
                    cx.within = false;
                    if !cx.worst.is_some_and(|(_, w)| w >= off) {
                        cx.worst = Some((joint, off));
                    }
                }
            }
        }
    }
}

/// `from + (to − from)·p`, exactly `to` from `p = 1` on.
fn lerp(from: f64, to: f64, p: f64) -> f64 {
    if p >= 1.0 {
        to
    } else {
        from + (to - from) * p
    }
}

impl Joint {
    fn new(info: Option<&JointInfo>, gains: [f64; 3]) -> Joint {
        // The verifier checks the joint table; this only keeps `f64::clamp` from panicking.
        let (min, max, max_speed) = match info {
            Some(i) if i.min <= i.max && i.min.is_finite() && i.max.is_finite() => (i.min, i.max, i.max_speed),
            _ => (0.0, 0.0, 0.0),
        };
        let max_speed = if max_speed >= 0.0 && max_speed.is_finite() { max_speed } else { 0.0 };
        Joint {
            min,
            max,
            max_speed,
            target: 0.0,
            raw: 0.0,
            slope: 0.0,
            velocity: 0.0,
            gains,
            command: 0.0,
            pid: Pid::default(),
            commanded: false,
            moved: false,
            bad: false,
        }
    }

    /// Stores a moved joint's values: each NaN or infinite one is replaced by its last good
    /// value, and a target outside the range is clamped (with velocity 0).
    fn emit(&mut self, pos: f64, vel: f64, gains: [f64; 3]) {
        let mut good = |v: f64, last: f64| {
            if v.is_finite() {
                v
            } else {
                self.bad = true;
                last
            }
        };
        let (pos, mut vel) = (good(pos, self.target), good(vel, self.velocity));
        let gains = [good(gains[0], self.gains[0]), good(gains[1], self.gains[1]), good(gains[2], self.gains[2])];
        (self.raw, self.slope) = (pos, vel);
        if pos < self.min || pos > self.max {
            vel = 0.0;
        }
        self.target = pos.clamp(self.min, self.max);
        self.velocity = vel;
        self.gains = gains;
        self.moved = true;
        self.commanded = true;
    }

    /// FCP's ramp `past` seconds beyond the end of its slot: the target moves on along the slope
    /// (clamped to the range, with velocity 0 where it is clamped).
    fn overshoot(&mut self, past: f64) {
        let pos = self.raw + self.slope * past;
        if pos.is_finite() {
            self.target = pos.clamp(self.min, self.max);
            self.velocity = if self.target == pos { self.slope } else { 0.0 };
        }
    }
}

#[cfg(test)]
mod tests;
