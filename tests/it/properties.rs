//! Properties of every tick (docs/semantics.md, "Limits and undefined values"), on every example
//! and corpus file, for the bytecode engine and the reference interpreter alike, with random
//! sensor values, random clocks and hostile values (NaN, ±∞, huge):
//!
//! - every `target`, `velocity` and `command` is finite;
//! - every `target` is within `[min, max]` of its joint;
//! - every `command` is within `[−max_speed, max_speed]` of its joint (the analytic `velocity`
//!   describes the target and is not bounded by the speed);
//! - an inactive joint's `command` and `velocity` are 0;
//! - the `held` counters never decrease, and `finished` stays set once set.

use crate::support::*;
use mdlc::bc::compile::compile;
use mdlc::bc::load::verify;
use mdlc::ir::reference::Reference;
use mdlc::ir::Motion;
use mdlc::robot::Robot;
use mdlc::vm::{Commands, Config, Engine, Sensors, CYCLE};

trait Hostile {
    fn hostile(&mut self) -> f64;
}

impl Hostile for Rng {
    /// A hostile value: not finite, huge, tiny or merely far out of range.
    fn hostile(&mut self) -> f64 {
        self.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX, 1e300, -1e300, 1e-310, 1e6, -1e6])
    }
}

fn engine(main: &Motion, prep: Option<&Motion>, robot: &Robot, config: Config) -> (Engine, Vec<usize>) {
    let load = |m: &Motion| verify(compile(m, robot).expect("it compiles")).expect("it verifies");
    let program = load(main);
    // The engine reads sensors in `Program::sensors` order, the reference in the robot's.
    let order = program.program().sensors.iter().map(|s| robot.sensors.iter().position(|d| d.name == *s).expect("a sensor of the robot")).collect();
    (Engine::new(program, prep.map(load), config), order)
}

/// How the clock and the sensors misbehave in one run.
#[derive(Clone, Copy, Debug)]
enum Weather {
    /// Whole cycles, sensors within their declared ranges, the plant's angles.
    Fair,
    /// Random steps (stalls, skips, jumps back, NaN, ±∞, huge), random and hostile sensors,
    /// measured angles anywhere, sometimes hostile.
    Storm,
    /// Every value hostile at every tick.
    Hurricane,
}

/// The first violated property in `c`, if any; `last` is the previous tick's commands.
fn violation(robot: &Robot, c: &Commands, last: Option<&Commands>) -> Option<String> {
    if c.joints.len() != robot.joints.len() || c.held.len() != robot.joints.len() {
        return Some(format!("{} joints, {} counters for {} joints", c.joints.len(), c.held.len(), robot.joints.len()));
    }
    for (jc, joint) in c.joints.iter().zip(&robot.joints) {
        let bad = |what: &str| Some(format!("{} {what}: {jc:?}", joint.name));
        if !(jc.target.is_finite() && jc.velocity.is_finite() && jc.command.is_finite()) {
            return bad("emits a value that is not finite");
        }
        if jc.target < joint.min || jc.target > joint.max {
            return bad(&format!("target outside [{}, {}]", joint.min, joint.max));
        }
        if jc.command.abs() > joint.max_speed {
            return bad(&format!("command above the maximum speed {}", joint.max_speed));
        }
        if !jc.active && (jc.command != 0.0 || jc.velocity != 0.0) {
            return bad("is inactive but commanded");
        }
    }
    if let Some(last) = last {
        if last.finished && !c.finished {
            return Some("finished was cleared".into());
        }
        if c.held.iter().zip(&last.held).any(|(now, before)| now < before) {
            return Some(format!("a held counter decreased: {:?} after {:?}", c.held, last.held));
        }
    }
    None
}

/// Runs `main` (after `prep`) in the engine and the reference for `ticks` ticks; the first
/// violation, if any. Also returns the total of the engine's held counters at the end.
fn run(b: &Behavior, prep: Option<&Motion>, config: Config, weather: Weather, seed: u64, ticks: usize) -> Result<u32, String> {
    let robot = &b.robot;
    let (mut engine, order) = engine(&b.motion, prep, robot, config.clone());
    let mut reference = Reference::new(&b.motion, robot, prep, config);
    let mut rng = Rng(seed ^ b.name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, c| (h ^ u64::from(c)).wrapping_mul(0x100_0000_01b3)));
    let mut q: Vec<f64> = robot.joints.iter().map(|j| rng.range(j.min, j.max)).collect();
    let mut time = match weather {
        Weather::Fair => 0.0,
        _ => rng.range(-10.0, 1e4),
    };
    let (mut last_engine, mut last_reference): (Option<Commands>, Option<Commands>) = (None, None);
    for k in 0..ticks {
        let mut sensors: Vec<f64> = robot.sensors.iter().map(|s| rng.range(s.min, s.max)).collect();
        let mut joints = q.clone();
        let mut server_time = time;
        match weather {
            Weather::Fair => {}
            Weather::Storm => {
                if rng.one_in(8) {
                    server_time = rng.hostile();
                }
                for (v, j) in joints.iter_mut().zip(&robot.joints) {
                    if rng.one_in(10) {
                        *v = rng.range(j.min - 360.0, j.max + 360.0);
                    }
                }
                for v in sensors.iter_mut().chain(joints.iter_mut()) {
                    if rng.one_in(15) {
                        *v = rng.hostile();
                    } else if rng.one_in(15) {
                        *v = rng.range(-1e4, 1e4);
                    }
                }
            }
            Weather::Hurricane => {
                server_time = rng.hostile();
                for v in sensors.iter_mut().chain(joints.iter_mut()) {
                    *v = rng.hostile();
                }
            }
        }
        let for_engine = Sensors { time: server_time, joints: joints.clone(), sensors: order.iter().map(|&i| sensors[i]).collect() };
        let got = engine.tick(&for_engine).clone();
        let want = reference.tick(&Sensors { time: server_time, joints, sensors });
        let at = |who: &str, server: &str| format!("{} ({weather:?}, seed {seed}), {who}, tick {k}, server time {server}", b.name, server = server);
        if let Some(v) = violation(robot, &got, last_engine.as_ref()) {
            return Err(format!("{}: {v}", at("engine", &server_time.to_string())));
        }
        if let Some(v) = violation(robot, &want, last_reference.as_ref()) {
            return Err(format!("{}: {v}", at("reference", &server_time.to_string())));
        }
        // The plant follows the engine's commands, within range and speed.
        for ((angle, c), joint) in q.iter_mut().zip(&got.joints).zip(&robot.joints) {
            if c.active {
                *angle = (*angle + c.command * CYCLE).clamp(joint.min, joint.max);
            }
        }
        time += match weather {
            Weather::Fair => CYCLE,
            _ => rng.pick(&[CYCLE, CYCLE, CYCLE, CYCLE, 0.0, 2.0 * CYCLE, -0.05, 1e-9, 7.0]),
        };
        last_engine = Some(got);
        last_reference = Some(want);
    }
    Ok(last_engine.map_or(0, |c| c.held.iter().sum()))
}

fn assert_none(failures: Vec<String>) {
    assert!(failures.is_empty(), "{} violation(s):\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn every_tick_is_finite_within_range_and_within_speed_in_fair_weather() {
    let mut failures = Vec::new();
    for b in &behaviors() {
        for seed in 0..2 {
            if let Err(e) = run(b, None, Config::default(), Weather::Fair, seed, 300) {
                failures.push(e);
            }
        }
    }
    assert_none(failures);
}

#[test]
fn every_tick_is_finite_within_range_and_within_speed_with_hostile_sensors_and_clocks() {
    let mut failures = Vec::new();
    let mut held = 0;
    for b in &behaviors() {
        for (seed, weather) in [(1, Weather::Storm), (2, Weather::Storm), (3, Weather::Hurricane)] {
            match run(b, None, Config::default(), weather, seed, 300) {
                Ok(h) => held += h,
                Err(e) => failures.push(e),
            }
        }
    }
    assert_none(failures);
    assert!(held > 0, "the hostile values were exercised: some values were held");
}

#[test]
fn every_tick_is_finite_within_range_and_within_speed_under_any_configuration() {
    let all = behaviors();
    let configs = [
        Config { repeat: Some(3), ..Config::default() },
        Config { repeat: Some(0), duration: Some(0.5), ..Config::default() },
        Config { duration: Some(f64::NAN), ..Config::default() },
        Config { duration: Some(f64::INFINITY), step_timeout: Some(f64::NAN), ..Config::default() },
        Config { repeat: Some(u32::MAX), duration: Some(-1.0), step_timeout: Some(0.0), start: mdlc::vm::Start::Target, switch_after: Some(-1.0) },
    ];
    let mut failures = Vec::new();
    for (i, b) in all.iter().enumerate() {
        // Each behavior also runs after another (of the same robot) as its preparation.
        let prep = all.iter().skip(i + 1).chain(&all[..i]).find(|p| p.robot.name == b.robot.name);
        for (c, config) in configs.iter().enumerate() {
            let prep = prep.filter(|_| c % 2 == 0).map(|p| &p.motion);
            for weather in [Weather::Fair, Weather::Storm] {
                if let Err(e) = run(b, prep, config.clone(), weather, 10 + c as u64, 200) {
                    failures.push(format!("[config {c}] {e}"));
                }
            }
        }
    }
    assert_none(failures);
}
