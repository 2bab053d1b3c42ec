//! The omnidirectional walk's cost (issue 11): one leg's joints from its pose by the analytic
//! solution mdlc uses (`ir::odw::solve`), against the damped-least-squares leg IK of
//! `robot::kinematics` on the same MJCF model and the same foot pose (the native numeric
//! alternative), warm-started from the last cycle's solution as a walk would; the CPG of one leg;
//! and one whole engine tick of examples/nao/odw_forward.xml (both legs' CPG and solution, the PID
//! of the twelve leg joints). Before measuring, checks that the solution and the tick allocate
//! nothing and that both IKs agree.

use criterion::{criterion_group, criterion_main, Criterion};
use mdlc::bc::{compile::compile, load::verify};
use mdlc::driver::{self, Options};
use mdlc::ir::odw::{self, Controls, LegPose, Side};
use mdlc::robot::kinematics::{IkOptions, IkSolver, Target};
use mdlc::robot::mjcf::Model;
use mdlc::robot::Robot;
use mdlc::vm::{Config, Engine, Sensors, CYCLE};
use std::hint::black_box;

#[path = "../tests/common/counting.rs"]
mod counting;
use counting::allocations_during;

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("nao").expect("the built-in NAO");
    let model = Model::parse(robot.servers.iter().find_map(|s| s.mjcf).expect("an MJCF model")).expect("it reads");
    let legs = odw::legs(&robot).expect("NAO legs");
    let g = legs[0].1;
    let forward = Controls { ap: 0.25, ..Controls::BEHNKE };
    // A pose of the forward walk mid-swing.
    let pose = odw::leg(Side::Left, 0.3, &forward);
    assert_eq!(
        allocations_during(|| {
            black_box(odw::solve(Side::Left, &pose, &g));
        }),
        0,
        "the leg solution allocates"
    );

    // The same ankle and foot as a target for the DLS solver: from the analytic angles' FK.
    let q = odw::solve(Side::Left, &pose, &g);
    let mut angles = model.zero_angles();
    for (i, name) in odw::NAO_LEG[0].iter().enumerate() {
        angles[model.joint(name).expect("a leg joint")] = q[i];
    }
    let chain = model.chain("torso", "lfoot").expect("the left leg");
    let tip = chain.tip;
    let target = Target::pose(&(model.forward(&angles).expect("FK").bodies[tip] * chain.tip_offset));
    let mut ik = IkSolver::new(&model, chain, IkOptions { restarts: 0, ..IkOptions::default() });
    let mut out = model.zero_angles();
    // Warm: from the solution of a pose one cycle earlier.
    let before = odw::solve(Side::Left, &odw::leg(Side::Left, 0.3 - 0.1, &forward), &g);
    let mut seed = model.zero_angles();
    for (i, name) in odw::NAO_LEG[0].iter().enumerate() {
        seed[model.joint(name).expect("a leg joint")] = before[i];
    }
    let report = ik.solve(&target, &seed, &mut out).expect("IK");
    assert!(report.converged, "{report:?}");
    for (i, name) in odw::NAO_LEG[0].iter().enumerate() {
        let k = model.joint(name).expect("a leg joint");
        assert!((out[k] - q[i]).abs() < 1e-3, "{name}: DLS {} analytic {}", out[k], q[i]);
    }
    eprintln!("DLS from the last cycle's solution: {} steps", report.iterations);

    let mut group = c.benchmark_group("odw");
    let mut n = 0u64;
    group.bench_function("leg_solution/analytic", |b| {
        b.iter(|| {
            n += 1;
            let p = LegPose { pitch: pose.pitch + (n % 16) as f64 * 1e-4, ..pose };
            black_box(odw::solve(Side::Left, black_box(&p), &g))
        })
    });
    group.bench_function("leg_solution/dls_native", |b| b.iter(|| ik.solve(black_box(&target), &seed, &mut out).expect("IK")));
    group.bench_function("cpg_one_leg", |b| {
        b.iter(|| {
            n += 1;
            black_box(odw::leg(Side::Left, black_box((n % 628) as f64 * 0.01), &forward))
        })
    });

    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/nao/odw_forward.xml");
    let checked = driver::check(&std::fs::read(path).expect("the walk"), &robot, &Options::default());
    let program = verify(compile(&checked.motion.expect("it lowers"), &robot).expect("compiles")).expect("verifies");
    let mut engine = Engine::new(program, None, Config::default());
    let mut sensors = Sensors { time: 0.0, joints: vec![0.0; robot.joints.len()], sensors: vec![0.0; robot.sensors.len()] };
    engine.tick(&sensors);
    assert_eq!(
        allocations_during(|| {
            black_box(engine.tick(&sensors));
        }),
        0,
        "a walk tick allocates"
    );
    group.bench_function("tick_odw_forward_12_pid/vm", |b| {
        b.iter(|| {
            n += 1;
            sensors.time = n as f64 * CYCLE;
            for (k, q) in sensors.joints.iter_mut().enumerate() {
                *q = ((n + k as u64) % 64) as f64 * 0.5;
            }
            black_box(engine.tick(black_box(&sensors)));
        })
    });
    // The native counterpart of that tick: both legs by `ir::odw` called directly, clamped to
    // the joints' ranges, and the PID of the twelve joints.
    let legs_ids: Vec<[u32; 6]> = legs.iter().map(|l| l.0).collect();
    let limits: Vec<(f64, f64, f64)> = robot.joints.iter().map(|j| (j.min, j.max, j.max_speed)).collect();
    let mut pids = vec![mdlc::vm::pid::Pid::default(); robot.joints.len()];
    let mut commands = vec![0.0; robot.joints.len()];
    let (kp, kd) = (8.0, 0.1);
    group.bench_function("tick_odw_forward_12_pid/native", |b| {
        b.iter(|| {
            n += 1;
            sensors.time = n as f64 * CYCLE;
            for (k, q) in sensors.joints.iter_mut().enumerate() {
                *q = ((n + k as u64) % 64) as f64 * 0.5;
            }
            let phi = odw::DEFAULT_PHASE + 0.1 * (black_box(sensors.time) / CYCLE);
            for (k, side) in Side::BOTH.into_iter().enumerate() {
                let q = odw::leg_angles(side, side == Side::Left, phi, &forward, &legs[k].1);
                for (i, &j) in legs_ids[k].iter().enumerate() {
                    let (lo, hi, speed) = limits[j as usize];
                    let target = q[i].clamp(lo, hi);
                    if let Some(u) = pids[j as usize].step(target, sensors.joints[j as usize], [kp, 0.0, kd], speed) {
                        commands[j as usize] = u;
                    }
                }
            }
            black_box(&commands);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
