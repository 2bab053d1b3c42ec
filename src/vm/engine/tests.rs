//! Hand-built programs (the compiler is tested separately) checked against the thesis equations.

use super::*;
use crate::bc::op::{Func, Info, Kind, Reg, INSTRUCTIONS};
use crate::bc::program::Phase;
use crate::test_rng::Rng;
use std::f64::consts::PI;

const MAX_SPEED: f64 = 351.77;

fn joints() -> Vec<JointInfo> {
    [("j0", -120.0, 120.0), ("j1", -90.0, 90.0), ("j2", -45.0, 45.0)]
        .iter()
        .map(|&(name, min, max)| JointInfo { name: name.into(), min, max, max_speed: MAX_SPEED })
        .collect()
}

/// Builds a program with symbolic registers (`0x1000 + i` an input, `0x2000 + i` a constant,
/// `0x3000 + i` a temporary), laid out as `bc::op` says when built.
struct B {
    inputs: Vec<Input>,
    consts: Vec<f64>,
    temps: u16,
    code: Vec<Op>,
    phases: Vec<Phase>,
    sensors: usize,
    control: Control,
    repeat: Option<crate::ir::Repeat>,
}

const IN: Reg = 0x1000;
const CONST: Reg = 0x2000;
const TEMP: Reg = 0x3000;
const GAINS: [f64; 3] = [3.0, 0.0, 0.1];

/// Fourier terms `(amplitude, period, phase, offset)`.
type Terms<'a> = &'a [(f64, f64, f64, f64)];

impl B {
    fn new() -> B {
        B { inputs: vec![], consts: vec![], temps: 0, code: vec![], phases: vec![], sensors: 2, control: Control::Pid, repeat: None }
    }

    fn c(&mut self, v: f64) -> Reg {
        let i = self.consts.iter().position(|c| c.to_bits() == v.to_bits()).unwrap_or_else(|| {
            self.consts.push(v);
            self.consts.len() - 1
        });
        CONST + i as Reg
    }

    fn input(&mut self, input: Input) -> Reg {
        let i = self.inputs.iter().position(|x| *x == input).unwrap_or_else(|| {
            self.inputs.push(input);
            self.inputs.len() - 1
        });
        IN + i as Reg
    }

    fn temp(&mut self) -> Reg {
        self.temps += 1;
        TEMP + self.temps - 1
    }

    fn op(&mut self, op: Op) {
        self.code.push(op);
    }

    /// A temporary holding `v`, written by the current block.
    fn set(&mut self, v: f64) -> Reg {
        let (a, dst) = (self.c(v), self.temp());
        self.op(Op::Mov { dst, a });
        dst
    }

    fn phase(&mut self, kind: PhaseKind, init: impl FnOnce(&mut B) -> (Reg, Option<Reg>), tick: impl FnOnce(&mut B, Reg)) {
        let start = self.code.len() as u32;
        let (duration, substeps) = init(self);
        let mid = self.code.len() as u32;
        tick(self, duration);
        let end = self.code.len() as u32;
        self.phases.push(Phase { kind, init: start..mid, tick: mid..end, duration, substeps });
    }

    /// A slot of `delta` seconds moving each `(joint, target)` by sine or linear interpolation.
    fn slot(&mut self, hold: bool, delta: f64, moves: &[(u16, f64)]) {
        self.phase(
            PhaseKind::Slot { hold },
            |b| (b.set(delta), None),
            |b, d| {
                for &(joint, target) in moves {
                    let (from, to) = (b.input(Input::StartAngle(joint)), b.c(target));
                    let (pos, vel) = (b.temp(), b.temp());
                    if hold {
                        let (phasei, phasef) = (b.c(-PI / 2.0), b.c(PI / 2.0));
                        b.op(Op::SineInterp { pos, vel, from, to, phasei, phasef, duration: d });
                    } else {
                        b.op(Op::LinearInterp { pos, vel, from, to, duration: d });
                    }
                    b.emit(joint, pos, vel);
                }
            },
        );
    }

    fn emit(&mut self, joint: u16, pos: Reg, vel: Reg) {
        let [kp, ki, kd] = GAINS.map(|g| self.c(g));
        self.op(Op::Emit { joint, pos, vel, kp, ki, kd });
    }

    fn steps(&mut self, n: f64, gain: f64, moves: &[(u16, f64, f64)]) {
        self.phase(
            PhaseKind::Steps,
            |b| (b.c(0.0), Some(b.set(n))),
            |b, _| {
                for &(joint, target, tol) in moves {
                    let (from, to, tol, gain) = (b.input(Input::StartAngle(joint)), b.c(target), b.c(tol), b.c(gain));
                    b.op(Op::Step { joint, from, to, tol, gain });
                }
            },
        );
    }

    fn wait(&mut self, cycles: f64) {
        self.phase(PhaseKind::Wait, |b| (b.set(cycles), None), |_, _| {});
    }

    /// A periodic phase of `cycle` seconds: per joint, terms `(amplitude, period, phase, offset)`.
    fn periodic(&mut self, cycle: f64, joints: &[(u16, Terms)]) {
        self.phase(
            PhaseKind::Periodic,
            |b| (b.set(cycle), None),
            |b, _| {
                for &(joint, terms) in joints {
                    let (pos, vel) = (b.set(0.0), b.set(0.0));
                    for &(a, t, p, c) in terms {
                        let (amp, omega, phase, offset) = (b.c(a), b.c(2.0 * PI / t), b.c(p), b.c(c));
                        b.op(Op::FourierTerm { pos, vel, amp, omega, phase, offset });
                    }
                    b.emit(joint, pos, vel);
                }
            },
        );
    }

    fn build(self) -> Verified {
        let (ni, nc) = (self.inputs.len() as Reg, self.consts.len() as Reg);
        let map = |r: Reg| match r {
            0 => 0,
            r if r >= TEMP => r - TEMP + 1 + ni + nc,
            r if r >= CONST => r - CONST + 1 + ni,
            r => r - IN + 1,
        };
        let code = self.code.into_iter().map(|op| remap(op, map)).collect();
        let phases = self.phases.into_iter().map(|p| Phase { duration: map(p.duration), substeps: p.substeps.map(map), ..p }).collect();
        crate::bc::load::verify(Program {
            robot: "test".into(),
            joints: joints(),
            sensors: (0..self.sensors).map(|i| format!("s{i}")).collect(),
            params: vec![("p0".into(), 7.0)],
            default_gains: GAINS,
            control: self.control,
            step_timeout: crate::ir::DEFAULT_STEP_TIMEOUT,
            repeat: self.repeat,
            inputs: self.inputs,
            consts: self.consts,
            registers: 1 + ni + nc + self.temps,
            code,
            phases,
            spans: vec![],
        })
        .unwrap_or_else(|e| panic!("the test program does not verify: {e}"))
    }
}

fn remap(op: Op, m: impl Fn(Reg) -> Reg) -> Op {
    match op {
        Op::Mov { dst, a } => Op::Mov { dst: m(dst), a: m(a) },
        Op::Neg { dst, a } => Op::Neg { dst: m(dst), a: m(a) },
        Op::Add { dst, a, b } => Op::Add { dst: m(dst), a: m(a), b: m(b) },
        Op::Sub { dst, a, b } => Op::Sub { dst: m(dst), a: m(a), b: m(b) },
        Op::Mul { dst, a, b } => Op::Mul { dst: m(dst), a: m(a), b: m(b) },
        Op::Div { dst, a, b } => Op::Div { dst: m(dst), a: m(a), b: m(b) },
        Op::Pow { dst, a, b } => Op::Pow { dst: m(dst), a: m(a), b: m(b) },
        Op::Call1 { f, dst, a } => Op::Call1 { f, dst: m(dst), a: m(a) },
        Op::Call2 { f, dst, a, b } => Op::Call2 { f, dst: m(dst), a: m(a), b: m(b) },
        Op::Clamp { dst, x, lo, hi } => Op::Clamp { dst: m(dst), x: m(x), lo: m(lo), hi: m(hi) },
        Op::FourierTerm { pos, vel, amp, omega, phase, offset } => {
            Op::FourierTerm { pos: m(pos), vel: m(vel), amp: m(amp), omega: m(omega), phase: m(phase), offset: m(offset) }
        }
        Op::SineInterp { pos, vel, from, to, phasei, phasef, duration } => {
            Op::SineInterp { pos: m(pos), vel: m(vel), from: m(from), to: m(to), phasei: m(phasei), phasef: m(phasef), duration: m(duration) }
        }
        Op::LinearInterp { pos, vel, from, to, duration } => Op::LinearInterp { pos: m(pos), vel: m(vel), from: m(from), to: m(to), duration: m(duration) },
        Op::Emit { joint, pos, vel, kp, ki, kd } => Op::Emit { joint, pos: m(pos), vel: m(vel), kp: m(kp), ki: m(ki), kd: m(kd) },
        Op::Step { joint, from, to, tol, gain } => Op::Step { joint, from: m(from), to: m(to), tol: m(tol), gain: m(gain) },
        Op::Odw { leg, out, args, geom } => Op::Odw { leg, out: m(out), args: m(args), geom: m(geom) },
    }
}

/// Server time at tick `k` (starting at an awkward 12.34 s, as a server would).
fn time(k: usize) -> f64 {
    12.34 + k as f64 * CYCLE
}

fn at(k: usize, joints: &[f64]) -> Sensors {
    Sensors { time: time(k), joints: joints.to_vec(), sensors: vec![0.0, 0.0] }
}

/// Ticks with constant measured angles; returns the commands of every tick.
fn run(engine: &mut Engine, ticks: usize, measured: &[f64]) -> Vec<Commands> {
    (0..ticks).map(|k| engine.tick(&at(k, measured)).clone()).collect()
}

/// The simple joint plant of `mdlc trace`: each joint follows its command for one cycle, within
/// its range. Returns the commands and the angles measured at each tick.
fn run_plant(engine: &mut Engine, ticks: usize) -> Vec<(Commands, Vec<f64>)> {
    let mut angles = vec![0.0; 3];
    let limits = joints();
    (0..ticks)
        .map(|k| {
            let c = engine.tick(&at(k, &angles)).clone();
            let seen = angles.clone();
            for ((a, j), l) in angles.iter_mut().zip(&c.joints).zip(&limits) {
                if j.active {
                    *a = (*a + j.command * CYCLE).clamp(l.min, l.max);
                }
            }
            (c, seen)
        })
        .collect()
}

fn engine(b: B) -> Engine {
    Engine::new(b.build(), None, Config::default())
}

#[test]
fn a_sine_slot_reaches_its_target_exactly_at_its_last_tick() {
    let mut b = B::new();
    b.slot(true, 0.2, &[(0, -60.0)]);
    let out = run(&mut engine(b), 12, &[0.0, 0.0, 0.0]);
    // A = (−60 − 0)/(sin π/2 − sin −π/2) = −30, α = 0 − A·sin(−π/2) = −30 (eq. 6.5, 6.6).
    for (k, c) in out.iter().take(10).enumerate() {
        let s = (k + 1) as f64 * CYCLE;
        let x = PI / 0.2 * s - PI / 2.0;
        let j = c.joints[0];
        assert!((j.target - (-30.0 * x.sin() - 30.0)).abs() < 1e-9, "tick {k}: {}", j.target);
        assert!((j.velocity - (-30.0 * PI / 0.2 * x.cos())).abs() < 1e-9, "tick {k}: {}", j.velocity);
        assert!(j.active);
        assert_eq!(c.finished, k == 9, "tick {k}");
    }
    assert_eq!(out[9].joints[0].target, -60.0);
    assert!(out[9].joints[0].velocity.abs() < 1e-9);
    let held = out[11].joints[0];
    assert_eq!((held.target, held.velocity, held.active), (-60.0, 0.0, true));
    assert!(out[11].finished);
    assert!(!out[0].joints[1].active && !out[0].joints[2].active);
}

#[test]
fn sine_interpolation_starts_at_the_start_angle_with_zero_velocity() {
    let mut b = B::new();
    b.slot(true, 0.2, &[(0, -60.0)]);
    let mut e = engine(b);
    let prog = &mut e.progs[0];
    prog.regs.fill(0.0);
    let first = prog.program.const_reg(0) as usize;
    let consts = prog.program.consts.clone();
    prog.regs[first..first + consts.len()].copy_from_slice(&consts);
    let (init, tick) = (prog.program.phases[0].init.clone(), prog.program.phases[0].tick.clone());
    let mut cx = Cx { joints: &mut e.joints, measured: &[], fraction: 1.0, within: true, worst: None };
    prog.run(init, &mut cx);
    prog.regs[1] = 25.0; // θi
    prog.regs[0] = 0.0; // s
    prog.run(tick, &mut cx);
    assert!((cx.joints[0].target - 25.0).abs() < 1e-12);
    assert!(cx.joints[0].velocity.abs() < 1e-12);
}

#[test]
fn a_linear_slot_progresses_by_t_plus_t_over_delta_and_leaves_other_joints_inactive() {
    let mut b = B::new();
    b.slot(false, 0.1, &[(0, 30.0)]);
    let out = run(&mut engine(b), 6, &[10.0, 0.0, 0.0]);
    for (k, c) in out.iter().take(5).enumerate() {
        let progress = ((k + 1) as f64 * CYCLE / 0.1).min(1.0);
        let j = c.joints[0];
        assert!((j.target - (10.0 + 20.0 * progress)).abs() < 1e-9, "tick {k}: {}", j.target);
        // The slope on every tick of the ramp, its last cycle (tick 4) included.
        assert_eq!(j.velocity, 200.0, "tick {k}");
        assert!(j.active && !c.joints[1].active);
        assert_eq!(c.finished, k == 4);
    }
    assert_eq!(out[4].joints[0].target, 30.0);
    // After the end the joint holds, with velocity 0.
    assert_eq!((out[5].joints[0].target, out[5].joints[0].velocity), (30.0, 0.0));
}

#[test]
fn a_step_sequence_with_two_substeps_converges_on_the_plant() {
    let mut b = B::new();
    b.steps(2.0, 10.0, &[(0, 40.0, 1.0), (1, -20.0, 1.0)]);
    let out = run_plant(&mut engine(b), 200);
    // Eq. 6.3: ω = γ(θt − θc), with γ in (rad/s)/rad, so in °/s it is γ times the error in °.
    assert_eq!(out[0].0.joints[0].target, 20.0);
    assert_eq!(out[0].0.joints[1].target, -10.0);
    assert!((out[0].0.joints[0].command - 200.0).abs() < 1e-9);
    assert!((out[0].0.joints[1].command + 100.0).abs() < 1e-9);
    assert_eq!(out[0].0.joints[0].velocity, 0.0);
    let second = out.iter().position(|(c, _)| c.joints[0].target == 40.0).unwrap();
    let (_, seen) = &out[second - 1];
    assert!((seen[0] - 20.0).abs() <= 1.0 && (seen[1] + 10.0).abs() <= 1.0, "{seen:?}");
    assert_eq!(out[second].0.joints[1].target, -20.0);
    let end = out.iter().position(|(c, _)| c.finished).unwrap();
    let (_, seen) = &out[end];
    assert!((seen[0] - 40.0).abs() <= 1.0 && (seen[1] + 20.0).abs() <= 1.0, "{seen:?}");
    assert!(!out[end - 1].0.finished);
    assert!(end < 50, "{end}");
}

#[test]
fn a_step_sequence_that_never_converges_ends_at_its_timeout() {
    let mut b = B::new();
    b.steps(1.0, 10.0, &[(0, 40.0, 1.0)]);
    let mut e = Engine::new(b.build(), None, Config { step_timeout: Some(0.5), ..Config::default() });
    let out = run(&mut e, 30, &[0.0, 0.0, 0.0]);
    assert_eq!(out.iter().position(|c| c.finished), Some(24));
}

#[test]
fn the_programs_step_timeout_ends_a_sequence_and_each_timeout_is_recorded_once() {
    let mut b = B::new();
    b.steps(1.0, 10.0, &[(0, 40.0, 1.0), (1, -20.0, 30.0)]);
    b.wait(2.0);
    b.steps(1.0, 10.0, &[(1, -20.0, 1.0), (2, 5.0, 1.0)]);
    let mut p = b.build().into_program();
    p.step_timeout = 0.5;
    let p = crate::bc::load::verify(p).unwrap();
    let mut e = Engine::new(p, None, Config { repeat: Some(2), ..Config::default() });
    let out = run(&mut e, 120, &[0.0, 0.0, 0.0]);
    // Each sequence ends at its 25th tick (t + T = 0.5 s), the wait after 2: 25 + 2 + 25 ticks.
    let timed_out: Vec<usize> = out.iter().enumerate().filter(|(_, c)| c.timed_out).map(|(k, _)| k).collect();
    assert_eq!(timed_out, [24, 51, 76, 103]);
    assert_eq!(out.iter().position(|c| c.finished), Some(103));
    let records: Vec<Timeout> = e.timeouts().copied().collect();
    assert_eq!(records.len(), 2);
    let [first, second] = [records[0], records[1]];
    assert_eq!((first.role, first.phase, first.worst, first.times), (Role::Main, 0, Some((0, 40.0)), 2));
    assert_eq!((second.phase, second.worst, second.times), (2, Some((1, 20.0)), 2));
    assert!((first.after - 0.5).abs() < 1e-9 && (second.after - 0.5).abs() < 1e-9, "{records:?}");
}

#[test]
fn a_sequence_that_converges_does_not_time_out() {
    let mut b = B::new();
    b.steps(1.0, 10.0, &[(0, 0.0, 1.0)]);
    let mut e = engine(b);
    let out = run(&mut e, 5, &[0.0, 0.0, 0.0]);
    assert!(out.iter().all(|c| !c.timed_out) && out[0].finished);
    assert_eq!(e.timeouts().count(), 0);
}

#[test]
fn a_wait_lasts_its_cycles_and_holds_the_targets() {
    let mut b = B::new();
    b.slot(true, 0.04, &[(0, 30.0)]);
    b.wait(3.0);
    let out = run(&mut engine(b), 7, &[0.0, 0.0, 0.0]);
    assert_eq!(out.iter().map(|c| c.phase).collect::<Vec<_>>(), [0, 0, 1, 1, 1, 1, 1]);
    assert_eq!(out.iter().position(|c| c.finished), Some(4));
    for c in &out[2..] {
        assert_eq!((c.joints[0].target, c.joints[0].velocity, c.joints[0].active), (30.0, 0.0, true));
    }
}

#[test]
fn a_periodic_phase_sums_its_terms_and_finishes_after_one_cycle_but_goes_on() {
    let mut b = B::new();
    let terms = [(10.0, 0.4, 0.0, 2.0), (5.0, 0.2, 1.0, -1.0)];
    b.periodic(0.4, &[(1, &terms)]);
    let out = run(&mut engine(b), 60, &[0.0, 0.0, 0.0]);
    for (k, c) in out.iter().enumerate() {
        let s = (k + 1) as f64 * CYCLE;
        let (mut pos, mut vel) = (0.0, 0.0);
        for (a, t, p, o) in terms {
            let w = 2.0 * PI / t;
            pos += a * (w * s + p).sin() + o;
            vel += a * w * (w * s + p).cos();
        }
        assert!((c.joints[1].target - pos).abs() < 1e-9, "tick {k}");
        assert!((c.joints[1].velocity - vel).abs() < 1e-9, "tick {k}");
        assert_eq!(c.finished, k >= 19, "tick {k}");
    }
}

#[test]
fn a_programs_own_repeat_count_applies_unless_the_run_gives_one() {
    use crate::ir::Repeat;
    let program = |repeat| {
        let mut b = B::new();
        b.wait(2.0);
        b.repeat = repeat;
        b.build()
    };
    let finished_at = |repeat, config: Config| {
        let mut e = Engine::new(program(repeat), None, config);
        (run(&mut e, 40, &[0.0, 0.0, 0.0]).iter().position(|c| c.finished), e.runs_until_stopped())
    };
    // A wait of 2 cycles: once ends at tick 1, three times at tick 5, forever never.
    assert_eq!(finished_at(None, Config::default()), (Some(1), false));
    assert_eq!(finished_at(Some(Repeat::Times(3)), Config::default()), (Some(5), false));
    assert_eq!(finished_at(Some(Repeat::Forever), Config::default()), (None, true));
    assert_eq!(finished_at(Some(Repeat::Forever), Config { repeat: Some(2), ..Config::default() }), (Some(3), false));
    let mut e = Engine::new(program(Some(Repeat::Forever)), None, Config { duration: Some(0.5), ..Config::default() });
    assert_eq!(run(&mut e, 40, &[0.0, 0.0, 0.0]).iter().position(|c| c.finished), Some(24));
}

#[test]
fn a_periodic_phase_repeats_continuously_and_ends_after_repeat_cycles() {
    let mut b = B::new();
    b.periodic(0.1, &[(0, &[(10.0, 0.3, 0.0, 0.0)])]);
    let mut e = Engine::new(b.build(), None, Config { repeat: Some(3), ..Config::default() });
    let out = run(&mut e, 20, &[0.0, 0.0, 0.0]);
    // Continuous time: the target at tick k is f((k + 1)·T) across cycle boundaries.
    for (k, c) in out.iter().enumerate().take(15) {
        let s = (k + 1) as f64 * CYCLE;
        assert!((c.joints[0].target - 10.0 * (2.0 * PI / 0.3 * s).sin()).abs() < 1e-9, "tick {k}");
    }
    assert_eq!(out[14].phase, 0);
    assert!(out[15..].iter().all(|c| c.joints[0].target == out[14].joints[0].target && c.joints[0].velocity == 0.0));
    assert!(out[4].finished);
}

#[test]
fn a_preparation_runs_first_and_the_main_behavior_starts_at_the_next_tick() {
    let mut prep = B::new();
    prep.slot(true, 0.04, &[(0, 20.0)]);
    let mut main = B::new();
    main.slot(true, 0.04, &[(1, 10.0)]);
    let mut e = Engine::new(main.build(), Some(prep.build()), Config::default());
    let out = run_plant(&mut e, 6);
    assert_eq!(out.iter().map(|(c, _)| c.finished).collect::<Vec<_>>(), [false, false, false, true, true, true]);
    assert_eq!(out[1].0.joints[0].target, 20.0);
    assert!(!out[1].0.joints[1].active);
    // The main slot starts from the angle measured at its first tick and holds joint 0.
    assert_eq!(out[3].0.joints[1].target, 10.0);
    assert_eq!((out[3].0.joints[0].target, out[3].0.joints[0].velocity), (20.0, 0.0));
    assert!(out[3].0.joints[0].active);
}

#[test]
fn a_behavior_that_follows_takes_over_at_the_next_tick_from_where_the_main_one_left_the_robot() {
    let mut main = B::new();
    main.slot(true, 0.04, &[(0, 20.0)]);
    let mut then = B::new();
    then.slot(true, 0.06, &[(1, 10.0)]);
    let mut e = Engine::sequence(None, main.build(), vec![then.build()], Config::default());
    assert!(!e.runs_until_stopped() && !e.then_never_starts());
    let out = run_plant(&mut e, 8);
    // The main behavior is finished when it ends (tick 1), though the one after it runs on.
    assert_eq!(out.iter().map(|(c, _)| c.finished).collect::<Vec<_>>(), [false, true, true, true, true, true, true, true]);
    assert_eq!(out[1].0.joints[0].target, 20.0);
    assert!(!out[1].0.joints[1].active);
    // Ticks 2–4: the slot that follows, from the angle measured at its first tick, holding joint 0.
    let theta_i = out[2].1[1];
    let a = (10.0 - theta_i) / 2.0;
    let x = PI / 0.06 * CYCLE - PI / 2.0;
    assert!((out[2].0.joints[1].target - (a * x.sin() + theta_i + a)).abs() < 1e-9);
    assert_eq!((out[2].0.joints[0].target, out[2].0.joints[0].velocity, out[2].0.joints[0].active), (20.0, 0.0, true));
    assert_eq!(out[4].0.joints[1].target, 10.0);
    assert!(e.ended());
}

/// A program of one slot (`slot`: it moves joint 0) or one gait of a 1 s cycle (joint 1).
fn one(slot: bool) -> Verified {
    let mut b = B::new();
    if slot {
        b.slot(true, 0.04, &[(0, 20.0)]);
    } else {
        b.periodic(1.0, &[(1, &[(10.0, 1.0, 0.0, 0.0)])]);
    }
    b.build()
}

#[test]
fn the_duration_limit_counts_from_the_main_behaviors_start_and_stops_the_one_after_it() {
    // A gait after it runs until stopped.
    let e = Engine::sequence(None, one(true), vec![one(false)], Config::default());
    assert!(e.runs_until_stopped() && !e.then_never_starts());
    let mut e = Engine::sequence(None, one(true), vec![one(false)], Config { duration: Some(0.2), ..Config::default() });
    let out = run_plant(&mut e, 12);
    // Ticks 2–9 run the gait; at tick 9, 0.2 s after the main behavior started, everything stops.
    assert!(out[2].0.joints[1].active && out[2].0.joints[1].velocity != 0.0);
    assert!(out[10].0.joints[1].velocity == 0.0 && out[10].0.joints[1].target == out[9].0.joints[1].target);
    assert!(e.ended());
}

#[test]
fn a_behavior_after_a_gait_that_runs_until_stopped_never_starts() {
    let e = Engine::sequence(None, one(false), vec![one(true)], Config::default());
    assert!(e.then_never_starts());
    // With a count of cycles the gait ends, and the slot runs after it.
    let mut e = Engine::sequence(None, one(false), vec![one(true)], Config { repeat: Some(1), ..Config::default() });
    assert!(!e.then_never_starts() && !e.runs_until_stopped());
    let out = run_plant(&mut e, 55);
    assert!(!out[49].0.joints[0].active && out[51].0.joints[0].active);
    assert_eq!(out[51].0.joints[0].target, 20.0);
}

#[test]
fn switch_after_hands_a_gait_over_to_the_next_behavior_and_each_tick_says_which_ran() {
    // A gait (1 s cycle), then a slot, then the gait again: after 0.1 s each hands over.
    let config = Config { switch_after: Some(0.1), ..Config::default() };
    let mut e = Engine::sequence(None, one(false), vec![one(true), one(false)], config);
    assert!(!e.then_never_starts() && e.never_started().is_none());
    // The last one is a gait, which nothing hands over: the run goes on until stopped.
    assert!(e.runs_until_stopped());
    let out = run_plant(&mut e, 14);
    let stages: Vec<usize> = out.iter().map(|(c, _)| c.stage).collect();
    // Ticks 0–4 the gait (5 ticks of 0.02 s), 5–6 the slot (0.04 s, it ends by itself before
    // 0.1 s), then the gait again.
    assert_eq!(stages, [0, 0, 0, 0, 0, 1, 1, 2, 2, 2, 2, 2, 2, 2]);
    // The main behavior is finished at its last tick.
    assert!(!out[3].0.finished && out[4].0.finished);
    assert_eq!(out[6].0.joints[0].target, 20.0);
    // The gait's joint holds while the slot runs, and moves again after it.
    assert!(out[5].0.joints[1].active && out[5].0.joints[1].velocity == 0.0 && out[8].0.joints[1].velocity != 0.0);
    // Without switch_after the slot never starts: the first behavior that does not is named.
    let e = Engine::sequence(None, one(false), vec![one(true), one(false)], Config::default());
    assert_eq!(e.never_started(), Some(1));
    // With a preparation, it is stage 0 and the main one stage 1.
    let mut e = Engine::sequence(Some(one(true)), one(true), vec![], Config::default());
    let stages: Vec<usize> = run_plant(&mut e, 6).iter().map(|(c, _)| c.stage).collect();
    assert_eq!(stages, [0, 0, 1, 1, 2, 2]);
}

#[test]
fn a_slot_behavior_repeats_from_its_first_phase_capturing_the_start_angles_anew() {
    let mut b = B::new();
    b.slot(true, 0.06, &[(0, 30.0)]);
    let mut e = Engine::new(b.build(), None, Config { repeat: Some(3), ..Config::default() });
    let out = run_plant(&mut e, 10);
    assert_eq!(out.iter().position(|(c, _)| c.finished), Some(8));
    // Second repetition: from the angle measured at tick 3 back to 30 over 0.06 s.
    let theta_i = out[3].1[0];
    let a = (30.0 - theta_i) / 2.0;
    let x = PI / 0.06 * CYCLE - PI / 2.0;
    assert!((out[3].0.joints[0].target - (a * x.sin() + theta_i + a)).abs() < 1e-9);
    assert_eq!(out[5].0.joints[0].target, 30.0);
}

#[test]
fn the_duration_limit_stops_the_behavior_and_holds_the_targets() {
    let mut b = B::new();
    b.periodic(1.0, &[(0, &[(10.0, 1.0, 0.0, 0.0)])]);
    let mut e = Engine::new(b.build(), None, Config { duration: Some(0.1), ..Config::default() });
    let out = run(&mut e, 8, &[0.0, 0.0, 0.0]);
    assert_eq!(out.iter().map(|c| c.finished).collect::<Vec<_>>(), [false, false, false, false, true, true, true, true]);
    assert!(out[5..].iter().all(|c| c.joints[0].target == out[4].joints[0].target && c.joints[0].active));
}

#[test]
fn seed_slots_hold_joints_they_do_not_move_and_fcp_slots_leave_them_inactive() {
    for hold in [true, false] {
        let mut b = B::new();
        b.slot(hold, 0.04, &[(0, 30.0)]);
        b.slot(hold, 0.04, &[(1, 15.0)]);
        let out = run(&mut engine(b), 5, &[0.0, 0.0, 0.0]);
        let j0 = out[2].joints[0];
        assert_eq!(j0.active, hold);
        assert_eq!((j0.target, j0.velocity), (30.0, 0.0));
        assert!(out[2].joints[1].active && !out[2].joints[2].active);
        // An inactive joint is not commanded.
        assert!(hold || out[2].joints[0].command == 0.0);
        // After the end every commanded joint holds, also those an FCP slot left inactive.
        assert!(out[4].joints[0].active && out[4].joints[1].active && !out[4].joints[2].active);
        assert_eq!(out[4].joints[0].target, 30.0);
    }
}

#[test]
fn an_inactive_joint_is_not_commanded_and_its_pid_starts_afresh() {
    let mut b = B::new();
    b.slot(false, 0.04, &[(0, 30.0)]);
    b.slot(false, 0.04, &[(1, 15.0)]);
    b.slot(false, 0.04, &[(0, 60.0)]);
    let out = run(&mut engine(b), 6, &[0.0, 0.0, 0.0]);
    // Ticks 2 and 3: joint 0 is inactive, with command 0 (its measured angle is off target).
    for c in &out[2..4] {
        assert!(!c.joints[0].active);
        assert_eq!((c.joints[0].target, c.joints[0].velocity, c.joints[0].command), (30.0, 0.0, 0.0));
    }
    // Tick 4: active again, target 45° (halfway from the 30° slot 1 left to 60°): no derivative
    // from the error it had at tick 1 (30°), so u = kp·e = 3·45 (with it, 3·45 + 0.1·15/0.02).
    assert!(out[4].joints[0].active);
    assert!((out[4].joints[0].command - 135.0).abs() < 1e-9, "{}", out[4].joints[0].command);
}

#[test]
fn a_target_outside_the_range_is_clamped_with_zero_velocity() {
    let mut b = B::new();
    b.slot(false, 0.1, &[(2, 90.0)]);
    let out = run(&mut engine(b), 5, &[0.0, 0.0, 0.0]);
    // 0 + 90·0.2 = 18°, 36° in range; 54°, 72°, 90° beyond the 45° limit.
    let targets: Vec<f64> = out.iter().map(|c| c.joints[2].target).collect();
    assert!((targets[1] - 36.0).abs() < 1e-9, "{targets:?}");
    assert_eq!([targets[0], targets[2], targets[3], targets[4]], [18.0, 45.0, 45.0, 45.0]);
    assert_eq!(out.iter().map(|c| c.joints[2].velocity).collect::<Vec<_>>(), [900.0, 900.0, 0.0, 0.0, 0.0]);
    assert!(out.iter().all(|c| c.joints[2].command.abs() <= MAX_SPEED));
}

#[test]
fn a_nan_target_holds_the_last_good_value_and_is_counted() {
    // Joint 0 targets the sensor s0; its gain kp is sensor s1.
    let mut b = B::new();
    b.phase(
        PhaseKind::Slot { hold: true },
        |b| (b.set(1.0), None),
        |b, _| {
            let (pos, vel, kp, z) = (b.input(Input::Sensor(0)), b.c(0.0), b.input(Input::Sensor(1)), b.c(0.0));
            b.op(Op::Emit { joint: 0, pos, vel, kp, ki: z, kd: z });
        },
    );
    let mut e = engine(b);
    let s = |s0: f64, s1: f64| Sensors { time: 0.0, joints: vec![5.0, 0.0, 0.0], sensors: vec![s0, s1] };
    // Before any good value: the angle measured at the first tick and the robot's default gains.
    let c = e.tick(&s(f64::NAN, f64::INFINITY)).clone();
    assert_eq!(c.joints[0].target, 5.0);
    assert_eq!(c.held[0], 1);
    assert_eq!(e.joints[0].gains[0], GAINS[0]);
    let c = e.tick(&s(20.0, 1.0)).clone();
    assert_eq!(c.joints[0].target, 20.0);
    assert!((c.joints[0].command - 15.0).abs() < 1e-9, "{}", c.joints[0].command);
    let c = e.tick(&s(f64::NEG_INFINITY, f64::NAN)).clone();
    assert_eq!(c.joints[0].target, 20.0);
    assert!((c.joints[0].command - 15.0).abs() < 1e-9);
    assert_eq!(c.held, [2, 0, 0]);
}

#[test]
fn missing_sensor_values_read_as_nan_and_never_index_out_of_bounds() {
    let mut b = B::new();
    b.slot(true, 0.1, &[(0, 30.0), (2, -30.0)]);
    let mut e = engine(b);
    let c = e.tick(&Sensors::default()).clone();
    // The measured angles are missing: θi is the last target (0°, the fallback when the first
    // measurement is missing), so the slot interpolates from 0° (eq. 6.4: 15 − 15·cos(π·s/δ)).
    let expected = 15.0 - 15.0 * (std::f64::consts::PI * 0.2).cos();
    assert!((c.joints[0].target - expected).abs() < 1e-12, "{}", c.joints[0].target);
    // The PID of each moved joint has no measured angle: its command is held and counted; the
    // inactive joint 1 is not commanded, so nothing of it is counted.
    assert_eq!(c.held, [1, 0, 1]);
    assert_eq!(c.joints[1].command, 0.0);
    let c = e.tick(&Sensors { time: 0.02, joints: vec![1.0], sensors: vec![] }).clone();
    assert!(c.joints.iter().all(|j| j.target.is_finite() && j.command.is_finite()));
    assert_eq!(c.held, [1, 0, 2]);
}

#[test]
fn the_clock_advances_by_one_cycle_when_server_time_is_nan_or_goes_backwards() {
    let mut b = B::new();
    b.slot(true, 0.1, &[(0, 30.0)]);
    let mut e = engine(b);
    let times = [5.0, f64::NAN, 1.0, f64::INFINITY, 5.02];
    let finished: Vec<bool> = times.iter().map(|&time| e.tick(&Sensors { time, joints: vec![0.0; 3], sensors: vec![] }).finished).collect();
    assert_eq!(finished, [false, false, false, false, true]);
}

#[test]
fn functions_and_arithmetic_follow_the_ir_meaning() {
    // Joint 1's target: clamp(max(|s0|, p0) ^ 2 / 10 − cos(0), 0, 80) with s0 = −8, p0 = 7.
    let mut b = B::new();
    b.phase(
        PhaseKind::Slot { hold: true },
        |b| (b.set(1.0), None),
        |b, _| {
            let (s0, p0, two, ten, zero, hi) = (b.input(Input::Sensor(0)), b.input(Input::Param(0)), b.c(2.0), b.c(10.0), b.c(0.0), b.c(80.0));
            let t: Vec<Reg> = (0..7).map(|_| b.temp()).collect();
            b.op(Op::Call1 { f: Func::Abs, dst: t[0], a: s0 });
            b.op(Op::Call2 { f: Func::Max, dst: t[1], a: t[0], b: p0 });
            b.op(Op::Pow { dst: t[2], a: t[1], b: two });
            b.op(Op::Div { dst: t[3], a: t[2], b: ten });
            b.op(Op::Call1 { f: Func::Cos, dst: t[4], a: zero });
            b.op(Op::Sub { dst: t[5], a: t[3], b: t[4] });
            b.op(Op::Clamp { dst: t[6], x: t[5], lo: zero, hi });
            b.emit(1, t[6], zero);
        },
    );
    let mut e = engine(b);
    let c = e.tick(&Sensors { time: 0.0, joints: vec![0.0; 3], sensors: vec![-8.0] });
    assert!((c.joints[1].target - 5.4).abs() < 1e-12, "{}", c.joints[1].target);
}

impl Rng {
    /// A value that is often awkward: NaN, ±inf, huge, tiny, zero, or ordinary.
    fn value(&mut self) -> f64 {
        match self.below(10) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => f64::MAX * if self.below(2) == 0 { 1.0 } else { -1.0 },
            4 => 1e-300,
            5 => 0.0,
            _ => (self.next() % 2_000_000) as f64 / 1000.0 - 1000.0,
        }
    }
}

/// `len` random instructions, of every kind the table has: `commands`: the block may command
/// joints (a tick block; an init block may not, the verifier says), and `steps`: by `step` (a
/// steps phase's) as well as `emit`. Operands come from `bc::op::INSTRUCTIONS`: a read is of a
/// register already defined, an accumulator and a block read are first filled by `mov`s, a
/// write is to a fresh temporary, which later instructions may read.
fn random_block(b: &mut B, readable: &mut Vec<Reg>, r: &mut Rng, len: usize, commands: bool, steps: bool) {
    let allowed: Vec<&Info> =
        INSTRUCTIONS.iter().filter(|i| commands || !i.operands.iter().any(|o| o.kind == Kind::Joint)).filter(|i| steps || i.variant != "Step").collect();
    for _ in 0..len {
        let info = allowed[r.below(allowed.len())];
        let mut x = Vec::new();
        let mut written = Vec::new();
        for o in info.operands {
            let pick = |r: &mut Rng| readable[r.below(readable.len())];
            let fresh = |b: &mut B, n: u16| {
                let base = b.temp();
                for _ in 1..n {
                    b.temp();
                }
                base
            };
            x.push(match o.kind {
                Kind::Read => pick(r),
                Kind::Write => fresh(b, 1),
                Kind::WriteBlock(n) => fresh(b, n),
                Kind::Update | Kind::ReadBlock(_) => {
                    let n = if let Kind::ReadBlock(n) = o.kind { n } else { 1 };
                    let base = fresh(b, n);
                    for k in 0..n {
                        let a = pick(r);
                        b.op(Op::Mov { dst: base + k, a });
                    }
                    base
                }
                Kind::Joint => r.below(3) as u16,
                Kind::Func1 => r.below(Func::UNARY.len()) as u16,
                Kind::Func2 => r.below(Func::BINARY.len()) as u16,
                Kind::Leg => r.below(4) as u16,
            });
            if let Kind::Write | Kind::Update = o.kind {
                written.push(*x.last().unwrap());
            }
            if let Kind::WriteBlock(n) = o.kind {
                written.extend(crate::bc::op::block(*x.last().unwrap(), n));
            }
        }
        b.op(Op::from_operands(info.opcode, &x).expect("valid operands"));
        readable.extend(written);
    }
}

/// A random program of valid ops: every read is of r0, an input, a constant or a temporary the
/// block (or its phase's init block) wrote.
fn random_program(r: &mut Rng) -> Verified {
    let mut b = B::new();
    for _ in 0..1 + r.below(4) {
        let kind = match r.below(5) {
            0 => PhaseKind::Slot { hold: true },
            1 => PhaseKind::Slot { hold: false },
            2 => PhaseKind::Steps,
            3 => PhaseKind::Wait,
            _ => PhaseKind::Periodic,
        };
        let mut readable: Vec<Reg> = vec![0];
        for _ in 0..4 {
            // The verifier admits only finite constants: the awkward values come from the
            // sensors and from the arithmetic (a division by 0, an overflow).
            let v = if r.below(3) == 0 { r.value() } else { (r.below(300) as f64) / 100.0 };
            readable.push(b.c(if v.is_finite() { v } else { f64::MAX }));
        }
        for input in [Input::Sensor(r.below(2) as u16), Input::Joint(r.below(3) as u16), Input::StartAngle(r.below(3) as u16), Input::Param(0)] {
            readable.push(b.input(input));
        }
        let start = b.code.len() as u32;
        let len = r.below(4);
        random_block(&mut b, &mut readable, r, len, false, false);
        // Only a steps phase has a sub-step register.
        let (duration, substeps) = (readable[r.below(readable.len())], (kind == PhaseKind::Steps).then(|| readable[r.below(readable.len())]));
        let mid = b.code.len() as u32;
        let len = 1 + r.below(12);
        random_block(&mut b, &mut readable, r, len, true, kind == PhaseKind::Steps);
        b.phases.push(Phase { kind, init: start..mid, tick: mid..b.code.len() as u32, duration, substeps });
    }
    b.build()
}

#[test]
fn random_programs_and_sensors_never_emit_nan_out_of_range_or_over_speed() {
    let limits = joints();
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    for case in 0..400 {
        let prep = (r.below(3) == 0).then(|| random_program(&mut r));
        let main = random_program(&mut r);
        let then = (0..r.below(3)).map(|_| random_program(&mut r)).collect();
        let config = Config {
            repeat: [None, Some(0), Some(2)][r.below(3)],
            duration: [None, Some(0.3), Some(f64::NAN)][r.below(3)],
            step_timeout: [None, Some(0.1), Some(f64::NAN)][r.below(3)],
            start: [Start::Measured, Start::Target][r.below(2)],
            switch_after: [None, Some(0.1), Some(f64::NAN)][r.below(3)],
        };
        let mut e = Engine::sequence(prep, main, then, config);
        let mut time = 0.0;
        for tick in 0..150 {
            time = match r.below(8) {
                0 => r.value(),
                1 => time - 0.5,
                _ => time + CYCLE,
            };
            let joints = (0..r.below(5)).map(|_| if r.below(4) == 0 { r.value() } else { r.value() / 10.0 }).collect();
            let sensors = (0..r.below(3)).map(|_| r.value()).collect();
            let c = e.tick(&Sensors { time, joints, sensors });
            for (j, (out, l)) in c.joints.iter().zip(&limits).enumerate() {
                let ok = out.target.is_finite()
                    && out.velocity.is_finite()
                    && out.command.is_finite()
                    && (l.min..=l.max).contains(&out.target)
                    && out.command.abs() <= l.max_speed;
                assert!(ok, "case {case}, tick {tick}, joint {j}: {out:?}");
            }
        }
    }
}

#[test]
fn the_same_sensor_sequence_gives_the_same_commands() {
    let mut r = Rng(7);
    let program = random_program(&mut r);
    let sensors: Vec<Sensors> =
        (0..100).map(|k| Sensors { time: k as f64 * CYCLE, joints: (0..3).map(|_| r.value()).collect(), sensors: vec![r.value(), r.value()] }).collect();
    let mut a = Engine::new(program.clone(), None, Config::default());
    let mut b = Engine::new(program, None, Config::default());
    for s in &sensors {
        let ca = a.tick(s).clone();
        assert_eq!(format!("{ca:?}"), format!("{:?}", b.tick(s)));
    }
}
