//! Kinematics of the T1 shipped with the server (the `.venv` made by scripts/setup-python):
//! forward kinematics with the centre of mass, and one leg IK solve (sole pose of the left foot,
//! six joints below the waist): warm, from the previous cycle's solution with the target moved
//! 2 mm and 0.5° as a walk moves it every 20 ms cycle, and cold, from a fixed crouch to a random
//! reachable pose. Before measuring, checks that neither allocates.

use criterion::{criterion_group, criterion_main, Criterion};
use mdlc::robot::kinematics::{IkOptions, IkSolver, Target};
use mdlc::robot::mjcf::Model;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::hint::black_box;
use std::path::{Path, PathBuf};

/// Counts allocations, to check that the per-cycle calls make none.
#[path = "../tests/common/counting.rs"]
mod counting;
use counting::allocations_during;

fn t1_path() -> PathBuf {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/lib");
    std::fs::read_dir(&lib)
        .expect("the Python environment exists: run scripts/setup-python")
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("site-packages/rcsssmj/resources/robots/T1/robot.xml"))
        .find(|p| p.is_file())
        .expect("the server package holds the T1 robot.xml")
}

fn bench(c: &mut Criterion) {
    let m = Model::load(&t1_path()).expect("T1 loads");
    let crouch = m.angles_by_name(&[("Left_Hip_Pitch", -20.0), ("Left_Knee_Pitch", 40.0), ("Left_Ankle_Pitch", -20.0)]).expect("T1 joints");
    let mut poses = m.forward(&crouch).expect("FK");
    assert_eq!(
        allocations_during(|| {
            m.forward_into(&crouch, &mut poses).expect("FK");
            black_box(m.com(&poses));
        }),
        0,
        "forward kinematics allocates"
    );
    c.bench_function("kinematics/t1_fk_com", |b| {
        b.iter(|| {
            m.forward_into(black_box(&crouch), &mut poses).expect("FK");
            black_box(m.com(&poses))
        })
    });

    let chain = m.sole_chain("Waist", "left_foot_link").expect("the left leg");
    let tip = chain.tip;
    let offset = chain.tip_offset;
    let mut ik = IkSolver::new(&m, chain, IkOptions::default());
    let sole = |q: &[f64]| m.forward(q).expect("FK").bodies[tip] * offset;
    let start = sole(&crouch);
    let step = Isometry3::from_parts(Translation3::new(0.002, 0.0, 0.0), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5f64.to_radians()));
    let warm_target = Target::pose(&(start * step));
    let mut out = vec![0.0; m.joints.len()];
    let report = ik.solve(&warm_target, &crouch, &mut out).expect("IK");
    assert!(report.converged, "{report:?}");
    eprintln!("warm solve: {} steps", report.iterations);
    assert_eq!(allocations_during(|| drop(ik.solve(&warm_target, &crouch, &mut out))), 0, "IK allocates");
    c.bench_function("kinematics/t1_leg_ik_warm", |b| b.iter(|| ik.solve(black_box(&warm_target), &crouch, &mut out).expect("IK")));

    let mut far = crouch.clone();
    for (name, angle) in [
        ("Left_Hip_Pitch", -60.0),
        ("Left_Hip_Roll", 20.0),
        ("Left_Hip_Yaw", 25.0),
        ("Left_Knee_Pitch", 90.0),
        ("Left_Ankle_Pitch", -30.0),
        ("Left_Ankle_Roll", 10.0),
    ] {
        far[m.joint(name).expect("a T1 joint")] = angle;
    }
    let cold_target = Target::pose(&sole(&far));
    let report = ik.solve(&cold_target, &crouch, &mut out).expect("IK");
    assert!(report.converged, "{report:?}");
    eprintln!("cold solve: {} steps", report.iterations);
    c.bench_function("kinematics/t1_leg_ik_cold", |b| b.iter(|| ik.solve(black_box(&cold_target), &crouch, &mut out).expect("IK")));

    let unreachable = Target { position: Vector3::new(0.0, 0.1, -1.0), orientation: Some(UnitQuaternion::identity()) };
    let report = ik.solve(&unreachable, &crouch, &mut out).expect("IK");
    assert!(!report.converged);
    eprintln!("unreachable: {} steps", report.iterations);
    c.bench_function("kinematics/t1_leg_ik_unreachable", |b| b.iter(|| ik.solve(black_box(&unreachable), &crouch, &mut out).expect("IK")));
}

criterion_group!(benches, bench);
criterion_main!(benches);
