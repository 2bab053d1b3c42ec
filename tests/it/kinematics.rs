//! Kinematics (src/robot/mjcf/, src/robot/kinematics.rs) on the models shipped with the server
//! (T1, K1, ant) and on a NAO-like leg built from docs/robots/nao.md §5.2: masses, the zero pose, forward
//! kinematics and the centre of mass against MuJoCo itself (scripts/mujoco_fk.py with the
//! project's Python environment), and inverse kinematics round trips.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use mdlc::robot::kinematics::{IkOptions, IkSolver, Poses, Target};
use mdlc::robot::mjcf::Model;
use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};

use crate::support::{python_env, root, Rng};

/// The T1 `robot.xml` of the server package, wherever the environment's Python version puts it.
fn t1_path() -> PathBuf {
    shipped("T1")
}

/// A robot model shipped with the server package (`T1`, `K1`, `ant`).
fn shipped(robot: &str) -> PathBuf {
    let lib = python_env().join("lib");
    let found: Vec<PathBuf> = std::fs::read_dir(&lib)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", lib.display()))
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .map(|e| e.path().join("site-packages/rcsssmj/resources/robots").join(robot).join("robot.xml"))
        .filter(|p| p.is_file())
        .collect();
    assert_eq!(found.len(), 1, "one {robot} robot.xml in the environment: {found:?}");
    found.into_iter().next().unwrap()
}

fn t1() -> Model {
    Model::load(&t1_path()).unwrap_or_else(|e| panic!("{e}"))
}

/// The left leg of the type-0 NAO as docs/robots/nao.md §5.2 gives it (MuJoCo frame, degrees,
/// masses of §1), with the torso; the hip yaw-pitch axis is (0, 0.7071, −0.7071).
const NAO_LEG: &str = r#"<mujoco model="nao-left-leg">
  <worldbody>
    <body name="torso" pos="0 0 0.385">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.05 0.05 0.09" mass="1.2171"/>
      <body name="lhip1" pos="-0.01 0.055 -0.115">
        <joint name="llj1" axis="0 0.7071 -0.7071" range="-90 1"/>
        <geom type="sphere" size="0.01" mass="0.09" contype="0" conaffinity="0"/>
        <body name="lhip2">
          <joint name="llj2" axis="1 0 0" range="-25 45"/>
          <geom type="sphere" size="0.01" mass="0.125" contype="0" conaffinity="0"/>
          <body name="lthigh" pos="0.01 0 -0.04">
            <joint name="llj3" axis="0 -1 0" pos="-0.01 0 0.04" range="-25 100"/>
            <geom type="box" size="0.035 0.035 0.07" mass="0.275"/>
            <body name="lshank" pos="0.005 0 -0.125">
              <joint name="llj4" axis="0 -1 0" pos="-0.01 0 0.045" range="-130 1"/>
              <geom type="box" size="0.035 0.04 0.055" mass="0.225"/>
              <body name="lankle" pos="-0.01 0 -0.055">
                <joint name="llj5" axis="0 -1 0" range="-45 75"/>
                <geom type="sphere" size="0.01" mass="0.125" contype="0" conaffinity="0"/>
                <body name="lfoot" pos="0.03 0 -0.04">
                  <joint name="llj6" axis="1 0 0" pos="-0.03 0 0.035" range="-45 25"/>
                  <geom name="lfoot" type="box" size="0.08 0.04 0.01" mass="0.2"/>
                  <site name="lf" pos="0 0 -0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#;

/// Every kind of content the reader understands, for the comparison with MuJoCo: masses from
/// geoms by density and `mass`, `fromto`, every orientation form, radians and an extrinsic euler
/// sequence, default classes with `childclass`, joint anchors and `ref`, visual-only geoms.
const FEATURES: &str = r#"<mujoco model="features">
  <compiler angle="radian" eulerseq="zXy"/>
  <default>
    <joint axis="0 1 0" limited="true" range="-2 2"/>
    <geom density="800"/>
    <default class="visual"><geom contype="0" conaffinity="0" density="0"/></default>
    <default class="arm"><joint axis="1 0 0"/><geom type="capsule" size="0.02"/></default>
  </default>
  <worldbody>
    <body name="base" pos="0.1 -0.2 0.5" euler="0.1 0.2 0.3">
      <geom type="box" size="0.1 0.08 0.05" pos="0.01 0 0.02" quat="0.9 0.1 0.2 0.3"/>
      <geom class="visual" type="sphere" size="0.3"/>
      <body name="a" pos="0 0.1 0" axisangle="1 1 0 0.4" childclass="arm">
        <joint name="ja" pos="0 0 0.03" ref="0.2"/>
        <geom fromto="0 0 0 0.05 0.2 -0.1"/>
        <body name="b" pos="0.05 0.2 -0.1" xyaxes="0 1 0 -1 0 0.2">
          <joint name="jb" axis="0 0 1" pos="0.01 0 0"/>
          <joint name="jc" axis="0 1 1"/>
          <geom type="cylinder" fromto="0 0 0 0 0 -0.15" size="0.03" mass="0.4"/>
          <geom type="ellipsoid" size="0.03 0.04 0.05" pos="0 0 -0.2" zaxis="1 1 0"/>
          <site name="tip" pos="0 0 -0.25" euler="0.3 0 0"/>
        </body>
      </body>
      <body name="c" pos="0 -0.1 -0.05">
        <inertial pos="0.01 0.02 -0.03" mass="0.7" diaginertia="0.001 0.001 0.001"/>
        <joint name="jd"/>
        <geom type="sphere" size="0.05" mass="100"/>
      </body>
    </body>
  </worldbody>
</mujoco>"#;

/// Writes a model to a file of its own for MuJoCo; removed on drop.
struct TempModel(PathBuf);

impl TempModel {
    fn new(name: &str, src: &str) -> TempModel {
        let dir = std::env::temp_dir().join(format!("mdlc-kinematics-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let path = dir.join("robot.xml");
        std::fs::write(&path, src).expect("the model is written");
        TempModel(path)
    }
}

impl Drop for TempModel {
    fn drop(&mut self) {
        if let Some(dir) = self.0.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

/// MuJoCo's answer for each pose (joint name → degrees): bodies, sites, the centre of mass in
/// the root frame, and the total mass.
struct Mujoco {
    mass: f64,
    poses: Vec<serde_json::Value>,
}

fn mujoco(model: &Path, poses: &[Vec<(String, f64)>]) -> Mujoco {
    let python = python_env().join("bin/python");
    let poses: Vec<serde_json::Map<String, serde_json::Value>> =
        poses.iter().map(|p| p.iter().map(|(n, a)| (n.clone(), serde_json::json!(a))).collect()).collect();
    let input = serde_json::json!({"model": model.to_string_lossy(), "poses": poses});
    let mut child = Command::new(&python)
        .arg(root().join("scripts/mujoco_fk.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    child.stdin.take().expect("stdin is piped").write_all(input.to_string().as_bytes()).expect("the script reads the poses");
    let out = child.wait_with_output().expect("the script runs");
    assert!(out.status.success(), "scripts/mujoco_fk.py failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the script writes JSON");
    Mujoco { mass: v["mass"].as_f64().expect("a mass"), poses: v["poses"].as_array().expect("poses").clone() }
}

fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    let a: Vec<f64> = v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect();
    Vector3::new(a[0], a[1], a[2])
}

fn quat(v: &serde_json::Value) -> UnitQuaternion<f64> {
    let a: Vec<f64> = v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect();
    UnitQuaternion::from_quaternion(Quaternion::new(a[0], a[1], a[2], a[3]))
}

/// Random angles (degrees) within every limited joint's range (±90° for unlimited ones).
fn random_pose(model: &Model, rng: &mut Rng) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = j.range_deg().unwrap_or((-90.0, 90.0));
            rng.range(lo, hi)
        })
        .collect()
}

/// Compares our forward kinematics with MuJoCo's for the zero pose and `n` random poses: every
/// body's position and orientation, every site, the centre of mass, the total mass.
fn compare_with_mujoco(model: &Model, path: &Path, n: usize, seed: u64) {
    let mut rng = Rng(seed);
    let mut poses = vec![model.zero_angles()];
    poses.extend((0..n).map(|_| random_pose(model, &mut rng)));
    let named: Vec<Vec<(String, f64)>> = poses.iter().map(|q| model.joints.iter().zip(q).map(|(j, &a)| (j.name.clone(), a)).collect()).collect();
    let theirs = mujoco(path, &named);
    assert!((theirs.mass - model.total_mass()).abs() < 1e-9, "mass {} vs MuJoCo {}", model.total_mass(), theirs.mass);
    for (q, want) in poses.iter().zip(&theirs.poses) {
        let ours: Poses = model.forward(q).unwrap();
        // Bodies and sites in MuJoCo's order, which is ours (depth first, document order).
        let bodies = want["bodies"].as_array().expect("bodies");
        assert_eq!(bodies.len(), model.bodies.len());
        for (i, b) in bodies.iter().enumerate() {
            let name = b["name"].as_str().expect("a name");
            assert_eq!(name, model.bodies[i].name);
            let pose = ours.bodies[i];
            let dp = (pose.translation.vector - vec3(&b["pos"])).norm();
            let dr = pose.rotation.angle_to(&quat(&b["quat"]));
            assert!(dp < 1e-6 && dr < 1e-6, "body {i} `{name}` at {q:?}: {dp} m, {dr} rad off");
        }
        let sites = want["sites"].as_array().expect("sites");
        assert_eq!(sites.len(), model.sites.len());
        for (site, s) in model.sites.iter().zip(sites) {
            assert_eq!(s["name"].as_str(), Some(site.name.as_str()));
            let at = (ours.bodies[site.body] * site.offset).translation.vector;
            assert!((at - vec3(&s["pos"])).norm() < 1e-6, "site `{}` at {q:?}", site.name);
        }
        let dc = (model.com(&ours) - vec3(&want["com"])).norm();
        assert!(dc < 1e-6, "centre of mass at {q:?}: {dc} m off");
    }
}

#[test]
fn t1_has_23_hinges_and_weighs_31_61_kg() {
    let m = t1();
    assert_eq!(m.name, "T1");
    assert_eq!(m.joints.len(), 23);
    assert_eq!(m.bodies.len(), 24);
    assert_eq!(m.bodies[0].name, "torso");
    assert!((m.total_mass() - 31.614357).abs() < 1e-9, "{}", m.total_mass());
    assert!((m.bodies[0].mass - 11.7).abs() < 1e-12, "the torso's inertial, not its collision box");
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(&names[..2], ["AAHead_yaw", "Head_pitch"]);
    assert_eq!(&names[11..17], ["Left_Hip_Pitch", "Left_Hip_Roll", "Left_Hip_Yaw", "Left_Knee_Pitch", "Left_Ankle_Pitch", "Left_Ankle_Roll"]);
    // The radian ranges of docs/protocols/rcssservermj.md §9.1.
    let knee = &m.joints[m.joint("Left_Knee_Pitch").unwrap()];
    let (lo, hi) = knee.range_deg().unwrap();
    assert!(lo == 0.0 && (hi - 134.07).abs() < 0.005, "{lo} {hi}");
    assert_eq!(knee.axis.into_inner(), Vector3::y());
    assert!(m.joints.iter().all(|j| j.range.is_some()), "limited by the main default");
}

#[test]
fn t1_zero_pose_stands_on_the_ground_at_the_spawn_height() {
    let m = t1();
    let poses = m.forward(&m.zero_angles()).unwrap();
    let spawn = m.bodies[0].offset.translation.vector.z;
    assert_eq!(spawn, 0.6735);
    for foot in ["left_foot_link", "right_foot_link"] {
        let b = m.body(foot).unwrap();
        // The foot box's bottom face: 0.6434 m of leg and 0.03 m of box below the torso origin.
        let sole = m.sole(&poses, b).unwrap().translation.vector;
        let lowest = m.lowest_point(&poses, b, &-Vector3::z()).unwrap();
        assert!((sole.z - -0.673354).abs() < 1e-9 && (lowest.z - sole.z).abs() < 1e-12, "{foot}: {sole}");
        assert!((sole.x - 0.0585).abs() < 1e-9, "{foot}: {sole}");
        // Spawned, the sole is 0.15 mm above the ground: the feet touch it (the visual foot
        // mesh reaches about 1 mm lower, measured with MuJoCo).
        let height = spawn + sole.z;
        assert!((0.0..0.0005).contains(&height), "{foot} sole at {height} m when spawned");
    }
    // The head sphere's top at 1.168 m (docs/protocols/rcssservermj.md §9).
    let top = m.lowest_point(&poses, m.body("H2").unwrap(), &Vector3::z()).unwrap();
    assert!((spawn + top.z - 1.168).abs() < 0.0005, "{}", spawn + top.z);
    // The centre of mass in the torso frame (MuJoCo's subtree_com at the spawn pose).
    let com = m.com(&poses);
    assert!((com - Vector3::new(0.055661, -0.000214, -0.068825)).norm() < 1e-6, "{com}");
}

#[test]
fn t1_forward_kinematics_and_centre_of_mass_match_mujoco() {
    let path = t1_path();
    compare_with_mujoco(&Model::load(&path).unwrap(), &path, 6, 0x71);
}

#[test]
fn k1_and_ant_match_mujoco() {
    // K1: inertials and unnamed mesh geoms; ant: every mass from capsules and a sphere
    // (`inertiafromgeom="true"`, `fromto`, degrees). docs/protocols/rcssservermj.md §9.
    for (robot, hinges, mass) in [("K1", 22, 19.67), ("ant", 8, 0.91)] {
        let path = shipped(robot);
        let model = Model::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.joints.len(), hinges, "{robot}");
        assert!((model.total_mass() - mass).abs() < 0.005, "{robot}: {}", model.total_mass());
        compare_with_mujoco(&model, &path, 4, 0x4b1);
    }
}

#[test]
fn nao_leg_fixture_and_every_feature_match_mujoco() {
    for (name, src) in [("nao-leg", NAO_LEG), ("features", FEATURES)] {
        let file = TempModel::new(name, src);
        let model = Model::parse(src).unwrap_or_else(|e| panic!("{name}: {e}"));
        compare_with_mujoco(&model, &file.0, 6, 0x4a0);
    }
}

#[test]
fn nao_leg_fixture_mass_and_sole() {
    let m = Model::parse(NAO_LEG).unwrap();
    assert!((m.total_mass() - (1.2171 + 0.09 + 0.125 + 0.275 + 0.225 + 0.125 + 0.2)).abs() < 1e-12);
    let poses = m.forward(&m.zero_angles()).unwrap();
    let foot = m.body("lfoot").unwrap();
    // docs/robots/nao.md §1: the sole 0.385 m below the torso centre; the foot centre at
    // (0.025, 0.055, −0.375) in the MuJoCo frame.
    assert!((m.sole(&poses, foot).unwrap().translation.vector - Vector3::new(0.025, 0.055, -0.385)).norm() < 1e-12);
    assert!((poses.bodies[foot].translation.vector - Vector3::new(0.025, 0.055, -0.375)).norm() < 1e-12);
}

/// IK round trips: targets are the tip poses of random in-range poses; FK of the solution must
/// reach them within 1e-6 m and 1e-5 rad, with every angle in range. Returns the iteration counts.
fn round_trips(model: &Model, base: &str, foot: &str, seed_deg: &[f64], n: usize, rng_seed: u64) -> Vec<usize> {
    let chain = model.sole_chain(base, foot).unwrap();
    let joints = chain.joints.clone();
    let tip_offset = chain.tip_offset;
    let tip = chain.tip;
    let mut ik = IkSolver::new(model, chain, IkOptions::default());
    let mut rng = Rng(rng_seed);
    let mut out = vec![0.0; model.joints.len()];
    let mut iterations = Vec::new();
    for _ in 0..n {
        let mut truth = seed_deg.to_vec();
        let random = random_pose(model, &mut rng);
        for &j in &joints {
            truth[j] = random[j];
        }
        let goal: Isometry3<f64> = model.forward(&truth).unwrap().bodies[tip] * tip_offset;
        let report = ik.solve(&Target::pose(&goal), seed_deg, &mut out).unwrap();
        assert!(report.converged, "{foot}: {report:?} for the pose {truth:?}");
        let reached = model.forward(&out).unwrap().bodies[tip] * tip_offset;
        let dp = (reached.translation.vector - goal.translation.vector).norm();
        let dr = reached.rotation.angle_to(&goal.rotation);
        assert!(dp < 1e-6 && dr < 1e-5, "{foot}: {dp} m, {dr} rad off for {truth:?}");
        for (j, joint) in model.joints.iter().enumerate() {
            let (lo, hi) = joint.range_deg().unwrap();
            assert!(out[j] >= lo - 1e-9 && out[j] <= hi + 1e-9, "{} at {} outside {lo}..{hi}", joint.name, out[j]);
            if !joints.contains(&j) {
                assert_eq!(out[j], seed_deg[j], "{} is not in the chain", joint.name);
            }
        }
        iterations.push(report.iterations);
    }
    iterations
}

fn median(mut xs: Vec<usize>) -> usize {
    xs.sort_unstable();
    xs[xs.len() / 2]
}

#[test]
fn t1_leg_ik_reaches_random_reachable_foot_poses() {
    let m = t1();
    // A slight crouch as the seed, the waist turned (it stays as seeded: the chain starts below it).
    let seed = m
        .angles_by_name(&[
            ("Waist", 10.0),
            ("Left_Hip_Pitch", -20.0),
            ("Left_Knee_Pitch", 40.0),
            ("Left_Ankle_Pitch", -20.0),
            ("Right_Hip_Pitch", -20.0),
            ("Right_Knee_Pitch", 40.0),
            ("Right_Ankle_Pitch", -20.0),
        ])
        .unwrap();
    let left = round_trips(&m, "Waist", "left_foot_link", &seed, 40, 1);
    let right = round_trips(&m, "Waist", "right_foot_link", &seed, 40, 2);
    let worst = left.iter().chain(&right).max().unwrap();
    let o = IkOptions::default();
    assert!(*worst <= o.max_iterations * (1 + o.restarts), "{worst}");
    eprintln!("T1 leg IK steps: median {}, worst {worst}", median(left.iter().chain(&right).copied().collect()));
}

#[test]
fn t1_leg_ik_from_the_torso_also_moves_the_waist() {
    let m = t1();
    let chain = m.sole_chain("torso", "left_foot_link").unwrap();
    assert_eq!(chain.joints[0], m.joint("Waist").unwrap(), "seven joints, the waist first");
    assert_eq!(chain.joints.len(), 7);
    let seed = m.angles_by_name(&[("Left_Hip_Pitch", -20.0), ("Left_Knee_Pitch", 40.0), ("Left_Ankle_Pitch", -20.0)]).unwrap();
    round_trips(&m, "torso", "left_foot_link", &seed, 20, 4);
}

#[test]
fn nao_leg_ik_handles_the_hip_yaw_pitch_joint() {
    let m = Model::parse(NAO_LEG).unwrap();
    let chain = m.sole_chain("torso", "lfoot").unwrap();
    assert_eq!(chain.joints, [0, 1, 2, 3, 4, 5], "six joints, the yaw-pitch first");
    let seed = m.angles_by_name(&[("llj3", 20.0), ("llj4", -40.0), ("llj5", 20.0)]).unwrap();
    let steps = round_trips(&m, "torso", "lfoot", &seed, 60, 3);
    eprintln!("NAO leg IK steps: median {}, worst {}", median(steps.clone()), steps.iter().max().unwrap());
}

#[test]
fn unreachable_foot_targets_are_reported_not_converged() {
    let m = t1();
    let chain = m.sole_chain("Waist", "left_foot_link").unwrap();
    let mut ik = IkSolver::new(&m, chain, IkOptions::default());
    let mut out = vec![0.0; m.joints.len()];
    let seed = m.zero_angles();
    let level = UnitQuaternion::identity();
    for (target, min_error) in [
        // A metre below the torso: the leg is 0.67 m long.
        (Vector3::new(0.0, 0.1, -1.0), 0.3),
        // Through the other leg and up to the head.
        (Vector3::new(0.0, -0.5, 0.3), 0.1),
    ] {
        let report = ik.solve(&Target { position: target, orientation: Some(level) }, &seed, &mut out).unwrap();
        assert!(!report.converged && report.position_error > min_error, "{target}: {report:?}");
        assert!(report.iterations <= IkOptions::default().max_iterations * (1 + IkOptions::default().restarts));
        assert!(out.iter().all(|a| a.is_finite()));
    }
}
