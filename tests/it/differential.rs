//! Differential: the bytecode engine (`vm::Engine` on a compiled, verified program) against the
//! reference interpreter (`ir::reference::Reference`), on every example and corpus file, tick by
//! tick, on a simple joint plant with pseudo-random sensor values fed to both. Every joint
//! command, the phase, `finished` and the held counters must agree at every tick.

use crate::support::*;
use mdlc::bc::compile::compile;
use mdlc::bc::load::verify;
use mdlc::bc::Verified;
use mdlc::ir::reference::Reference;
use mdlc::ir::Motion;
use mdlc::robot::Robot;
use mdlc::vm::{Commands, Config, Engine, Sensors, Start, CYCLE};

/// How the sensors misbehave.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Noise {
    /// A clock of whole cycles from 0, finite sensor values in their declared ranges, the
    /// measured angles exactly the plant's.
    Clean,
    /// A clock from a random start that skips cycles, stalls, goes backwards or is NaN; sensors
    /// and measured angles that are sometimes NaN, infinite or huge.
    Hostile,
}

fn find<'a>(all: &'a [Behavior], name: &str) -> &'a Behavior {
    all.iter().find(|b| b.name.ends_with(name)).unwrap_or_else(|| panic!("no behavior {name}"))
}

fn verified(motion: &Motion, robot: &Robot, name: &str) -> Verified {
    let program = compile(motion, robot).unwrap_or_else(|e| panic!("{name}: does not compile: {e}"));
    verify(program).unwrap_or_else(|e| panic!("{name}: the compiled program does not verify: {e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs() + 1e-9
}

/// The first disagreement between the reference's commands and the engine's, if any.
fn disagreement(robot: &Robot, want: &Commands, got: &Commands) -> Option<String> {
    if want.phase != got.phase || want.finished != got.finished || want.timed_out != got.timed_out {
        return Some(format!(
            "phase/finished/timed out: reference {}/{}/{}, engine {}/{}/{}",
            want.phase, want.finished, want.timed_out, got.phase, got.finished, got.timed_out
        ));
    }
    if want.joints.len() != got.joints.len() {
        return Some(format!("{} joints in the reference, {} in the engine", want.joints.len(), got.joints.len()));
    }
    for (j, (w, g)) in want.joints.iter().zip(&got.joints).enumerate() {
        let same = w.active == g.active && close(g.target, w.target) && close(g.velocity, w.velocity) && close(g.command, w.command);
        if !same {
            return Some(format!("joint {} ({}): reference {w:?}, engine {g:?}", j, robot.joints[j].name));
        }
    }
    if want.held != got.held {
        return Some(format!("held: reference {:?}, engine {:?}", want.held, got.held));
    }
    None
}

/// Runs `main` (after `prep`) in both for `seconds` of ticks; the first disagreement, if any.
fn compare(name: &str, robot: &Robot, main: &Motion, prep: Option<&Motion>, config: Config, noise: Noise, seconds: f64) -> Option<String> {
    compare_sequence(name, robot, [prep, Some(main), None], config, noise, seconds)
}

/// The same for a preparation, a main motion and one that follows it (`--then`).
fn compare_sequence(name: &str, robot: &Robot, [prep, main, then]: [Option<&Motion>; 3], config: Config, noise: Noise, seconds: f64) -> Option<String> {
    let main = main.expect("a main motion");
    let mut reference = Reference::new(main, robot, prep, config.clone());
    if let Some(t) = then {
        reference = reference.then(t);
    }
    let program = verified(main, robot, name);
    // The engine reads sensors in `Program::sensors` order, the reference in the robot's.
    let order: Vec<usize> = program
        .program()
        .sensors
        .iter()
        .map(|s| robot.sensors.iter().position(|d| d.name == *s).unwrap_or_else(|| panic!("{name}: unknown sensor {s}")))
        .collect();
    let mut engine = Engine::sequence(prep.map(|p| verified(p, robot, name)), program, then.map(|t| verified(t, robot, name)).into_iter().collect(), config);

    let seed = name.bytes().fold(0x9e37_79b9_7f4a_7c15u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
    let mut rng = Rng(seed | 1);
    let mut q: Vec<f64> = robot.joints.iter().map(|j| 0.0f64.clamp(j.min, j.max)).collect();
    let mut time = match noise {
        Noise::Clean => 0.0,
        Noise::Hostile => rng.range(0.0, 1000.0),
    };
    let ticks = (seconds / CYCLE).round() as usize;
    for k in 0..ticks {
        let mut server_time = time;
        let mut sensors: Vec<f64> = robot.sensors.iter().map(|s| rng.range(s.min, s.max)).collect();
        let mut joints = q.clone();
        if noise == Noise::Hostile {
            if rng.one_in(20) {
                server_time = f64::NAN;
            } else if rng.one_in(20) {
                server_time = time - rng.range(0.0, 0.1);
            }
            for v in sensors.iter_mut().chain(joints.iter_mut()) {
                if rng.one_in(40) {
                    *v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -f64::MAX][(rng.next() % 5) as usize];
                }
            }
        }
        let for_reference = Sensors { time: server_time, joints: joints.clone(), sensors: sensors.clone() };
        let for_engine = Sensors { time: server_time, joints, sensors: order.iter().map(|&i| sensors[i]).collect() };
        let want = reference.tick(&for_reference);
        let got = engine.tick(&for_engine);
        if let Some(d) = disagreement(robot, &want, got) {
            return Some(format!("{name} ({noise:?}), tick {k}, server time {server_time}: {d}"));
        }
        // The plant: each active joint follows its velocity command within its range and speed.
        for ((angle, c), joint) in q.iter_mut().zip(&want.joints).zip(&robot.joints) {
            if c.active {
                let omega = c.command.clamp(-joint.max_speed, joint.max_speed);
                *angle = (*angle + omega * CYCLE).clamp(joint.min, joint.max);
            }
        }
        time += match noise {
            Noise::Clean => CYCLE,
            Noise::Hostile if rng.one_in(10) => CYCLE * (1 + rng.next() % 3) as f64,
            Noise::Hostile if rng.one_in(30) => 0.0,
            Noise::Hostile => CYCLE,
        };
    }
    None
}

fn assert_none(failures: Vec<String>) {
    assert!(failures.is_empty(), "{} disagreement(s):\n{}", failures.len(), failures.join("\n"));
}

/// Every example and corpus file for 6 s under `noise`, with the default configuration.
fn every_file(noise: Noise) {
    let failures = behaviors().iter().filter_map(|b| compare(&b.name, &b.robot, &b.motion, None, Config::default(), noise, 6.0)).collect();
    assert_none(failures);
}

#[test]
fn the_engine_agrees_with_the_reference_on_every_example_and_corpus_file() {
    every_file(Noise::Clean);
}

#[test]
fn the_engine_agrees_with_the_reference_on_hostile_sensors_and_clocks() {
    every_file(Noise::Hostile);
}

#[test]
fn the_engine_agrees_with_the_reference_under_repeat_and_duration_limits() {
    let all = behaviors();
    let configs = [
        Config { repeat: Some(2), ..Config::default() },
        Config { repeat: Some(3), duration: Some(1.5), ..Config::default() },
        Config { duration: Some(0.7), step_timeout: Some(0.5), ..Config::default() },
        Config { repeat: Some(2), start: Start::Target, ..Config::default() },
    ];
    let mut failures = Vec::new();
    for b in &all {
        for (i, config) in configs.iter().enumerate() {
            let name = format!("{} [config {i}]", b.name);
            failures.extend(compare(&name, &b.robot, &b.motion, None, config.clone(), Noise::Clean, 5.0));
        }
    }
    assert_none(failures);
}

/// A step script whose sequences time out by its own `timeout` directive (tolerance 0 on the
/// plant, which approaches a target without reaching it), after and before a preparation with the
/// default timeout: each program's sequences end by that program's timeout, in both engines.
#[test]
fn the_engine_agrees_with_the_reference_on_a_scripts_own_step_timeout() {
    let robot = Robot::builtin("nao").unwrap();
    let lower = |src: &str| {
        let checked = mdlc::driver::check(src.as_bytes(), &robot, &mdlc::driver::Options::default());
        assert!(!checked.diags.iter().any(|d| d.is_error()), "{src}: {:?}", checked.diags);
        checked.motion.unwrap()
    };
    let own = lower("# mdlc: timeout(0.3)\nj8 -60 0 g2\nw3\nj8 -20 0 j9 -30 0.001 g1 N3\nj8 0 90\n");
    let default = lower("j9 -40 0 g8\nj9 0 0 g8\n");
    assert_eq!((own.step_timeout, default.step_timeout), (0.3, 2.0));
    let mut failures = Vec::new();
    for (noise, repeat) in [(Noise::Clean, 1), (Noise::Clean, 3), (Noise::Hostile, 2)] {
        let config = Config { repeat: Some(repeat), ..Config::default() };
        failures.extend(compare("timeout(0.3)", &robot, &own, None, config.clone(), noise, 6.0));
        failures.extend(compare("timeout(0.3) after the default", &robot, &own, Some(&default), config.clone(), noise, 8.0));
        failures.extend(compare("the default after timeout(0.3)", &robot, &default, Some(&own), config, noise, 8.0));
    }
    assert_none(failures);
}

#[test]
fn the_engine_agrees_with_the_reference_after_a_preparation_behavior() {
    let all = behaviors();
    let pairs = [
        ("examples/nao/kick.xml", "examples/nao/example1.xml"),
        ("examples/nao/pfs_forward_walk.xml", "examples/nao/bend_stretch.step"),
        ("examples/nao/example2.xml", "examples/nao/kick.xml"),
        ("r0/Kick_Motion.xml", "r0/Get_Up_Front.xml"),
    ];
    let mut failures = Vec::new();
    for (main, prep) in pairs {
        let (m, p) = (find(&all, main), find(&all, prep));
        let name = format!("{} after {}", m.name, p.name);
        for (noise, start) in [(Noise::Clean, Start::Measured), (Noise::Hostile, Start::Measured), (Noise::Hostile, Start::Target)] {
            let config = Config { repeat: Some(2), start, ..Config::default() };
            failures.extend(compare(&name, &m.robot, &m.motion, Some(&p.motion), config, noise, 8.0));
        }
    }
    assert_none(failures);
}

/// A behavior that follows the main one (`--then`): a stand after FCP's get-ups (a change of
/// control law at the hand-over), a gait after a kick (it runs until the duration ends it), a
/// step script between a preparation and a slot behavior, under repeat and duration limits.
#[test]
fn the_engine_agrees_with_the_reference_when_a_behavior_follows_the_main_one() {
    let all = behaviors();
    let sequences = [
        (None, "r0/Get_Up_Back.xml", "examples/nao/stand.xml"),
        (None, "r0/Get_Up_Front.xml", "r0/Kick_Motion.xml"),
        (None, "examples/nao/kick.xml", "examples/nao/pfs_forward_walk.xml"),
        (Some("examples/nao/example1.xml"), "examples/nao/bend_stretch.step", "examples/nao/kick.xml"),
        (None, "examples/nao/example2.xml", "examples/nao/odw_forward.xml"),
    ];
    let configs = [
        Config::default(),
        Config { repeat: Some(2), ..Config::default() },
        Config { duration: Some(1.5), ..Config::default() },
        Config { repeat: Some(2), start: Start::Target, ..Config::default() },
    ];
    let mut failures = Vec::new();
    for (prep, main, then) in sequences {
        let (p, m, t) = (prep.map(|p| find(&all, p)), find(&all, main), find(&all, then));
        let name = format!("{} then {}", m.name, t.name);
        for (i, config) in configs.iter().enumerate() {
            for noise in [Noise::Clean, Noise::Hostile] {
                let name = format!("{name} [config {i}]");
                failures.extend(compare_sequence(&name, &m.robot, [p.map(|p| &p.motion), Some(&m.motion), Some(&t.motion)], config.clone(), noise, 10.0));
            }
        }
    }
    assert_none(failures);
}
