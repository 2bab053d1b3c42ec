//! The MJCF models of the SimSpark NAO for rcssservermj, `robots/nao0` … `robots/nao4`
//! (docs/robots.md): each directory's `robot.xml` (for the server; mdlc embeds it in the
//! built-in naoN, whose robot file is the `robot.toml` beside it) is generated here from one
//! table of docs/robots/nao.md (§1–3 bodies, masses, joints and
//! hetero types, §5 the MJCF checklist, §6 the dynamics that make it move like SimSpark's NAO).
//! The first test fails when a checked-in file differs from what the table gives and rewrites
//! them all with `MDLC_BLESS_MODELS=1`. The others load every type on the real server, stand
//! type 0 in the zero pose, and ask MuJoCo itself for each model's mass and centre of mass
//! (scripts/nao-model).
//!
//! The table is written in SimSpark's model frame (x right, y forward, z up; nao.md §1–3) for
//! the right side and mirrored (x → −x) for the left; every position, axis and box extent is
//! converted to MuJoCo's frame (x forward, y left, z up) by (x, y, z) → (y, −x, z) (§5.1).
//! Joint ranges come from the built-in robot files (robots/nao0/robot.toml, robots/nao4/robot.toml),
//! so the two descriptions of a joint cannot drift apart.

use crate::support::{one_server_at_a_time, python_env, read_frame, root, send_frame, server_executable, tree, Tree};
use mdlc::robot::Robot;
use mdlc::server::{ManagedServer, ServerOptions};
use std::fmt::Write as _;
use std::net::TcpStream;
use std::path::PathBuf;
use std::time::Duration;

/// What differs between the hetero types (nao.md §3), SimSpark frame, m.
struct Type {
    n: u32,
    description: &'static str,
    /// Hip1RelTorso_X (the hip's lateral offset).
    hip_x: f64,
    /// ThighRelHip2_Z.
    thigh_z: f64,
    /// AnkleRelShank_Z.
    ankle_z: f64,
    /// ElbowRelUpperArm_Y.
    elbow_y: f64,
    toes: bool,
}

const TYPES: [Type; 5] = [
    Type { n: 0, description: "standard", hip_x: 0.055, thigh_z: -0.04, ankle_z: -0.055, elbow_y: 0.07, toes: false },
    Type { n: 1, description: "longer legs and arms", hip_x: 0.055, thigh_z: -0.05832, ankle_z: -0.07332, elbow_y: 0.10664, toes: false },
    Type { n: 2, description: "faster ankle pitch, slower ankle roll", hip_x: 0.055, thigh_z: -0.04, ankle_z: -0.055, elbow_y: 0.07, toes: false },
    Type { n: 3, description: "longer limbs, wider hips", hip_x: 0.072954143, thigh_z: -0.067868424, ankle_z: -0.082868424, elbow_y: 0.125736848, toes: false },
    Type { n: 4, description: "toes", hip_x: 0.055, thigh_z: -0.04, ankle_z: -0.055, elbow_y: 0.07, toes: true },
];

/// Type 4's toe length (naolegtoe.rsg, nao.md §3).
const TOE_LENGTH: f64 = 0.035517656;
/// The whole foot's length, heel to toe tip, in every type.
const FOOT_LENGTH: f64 = 0.16;
/// The foot's mass in types 0–3; type 4 splits it between foot and toe (nao.md §3).
const FOOT_MASS: f64 = 0.2;
/// Clearance of the soles above the ground at spawn (nao.md §5.3 item 2: at most 1–2 mm).
const CLEARANCE: f64 = 0.001;
/// How far the touch zones reach beyond the sole's edges: a box resting on the ground touches it
/// at its corners, exactly on the edges of a zone of the sole's size, where a contact counts or
/// not by rounding (measured: 11 N and 22 N on a standing NAO's feet instead of about 22 N each).
const TOUCH_MARGIN: f64 = 0.002;

/// The dynamics of nao.md §6 and the motor limit of §2 (FMax 10 N·m).
const ARMATURE: f64 = 0.05;
const FORCE_LIMIT: f64 = 10.0;
/// Sliding, torsional, rolling friction with condim 4 (nao.md §6).
const FRICTION: &str = "1 0.05 0.0001";

#[derive(Clone, Copy)]
enum Shape {
    /// Full edge lengths, SimSpark frame.
    Box([f64; 3]),
    Sphere(f64),
    /// Radius and half-length of the cylinder part, along z.
    Capsule(f64, f64),
}

struct JointSpec {
    /// The SimSpark perceptor name, also the MJCF joint and `jointpos` sensor name.
    perceptor: String,
    /// SimSpark frame.
    axis: [f64; 3],
    /// The pivot relative to the child's centre (SimSpark's anchor), SimSpark frame.
    anchor: [f64; 3],
}

struct Part {
    body: String,
    parent: String,
    /// Centre relative to the parent's centre, SimSpark frame.
    pos: [f64; 3],
    shape: Shape,
    geom: String,
    mass: f64,
    /// A collision geom (else the body is a joint sphere carrying mass only).
    collides: bool,
    joint: JointSpec,
    /// Extra XML lines inside the body (sites).
    sites: Vec<String>,
}

/// (x, y, z) in SimSpark's frame → MuJoCo's (nao.md §5.1).
fn mj([x, y, z]: [f64; 3]) -> [f64; 3] {
    [y, -x, z]
}

/// A number as the files write it: at most nine decimals, no trailing zeros, no `-0`.
fn num(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn vec3(v: [f64; 3]) -> String {
    v.map(num).join(" ")
}

fn joint(perceptor: impl Into<String>, axis: [f64; 3], anchor: [f64; 3]) -> JointSpec {
    JointSpec { perceptor: perceptor.into(), axis, anchor }
}

/// Every body but the torso, parents first (nao.md §1–3, §5.2).
fn parts(t: &Type) -> Vec<Part> {
    let sphere = |body: &str, parent: &str, pos, mass, joint| Part {
        body: body.into(),
        parent: parent.into(),
        pos,
        shape: Shape::Sphere(0.01),
        geom: body.into(),
        mass,
        collides: false,
        joint,
        sites: vec![],
    };
    let solid = |body: &str, parent: &str, pos, shape, mass, joint| Part {
        body: body.into(),
        parent: parent.into(),
        pos,
        shape,
        geom: body.into(),
        mass,
        collides: true,
        joint,
        sites: vec![],
    };
    let mut out = vec![
        solid("neck", "torso", [0.0, 0.0, 0.09], Shape::Capsule(0.015, 0.04), 0.05, joint("hj1", [0.0, 0.0, 1.0], [0.0; 3])),
        Part {
            sites: vec![
                // The vision origin and frame: the head centre, unrotated (§5.3 item 4).
                r#"<site name="camera" pos="0 0 0"/>"#.into(),
                r#"<site name="head-vismarker" pos="0 0 0"/>"#.into(),
                r#"<site name="say_a-speaker" pos="0 0 0"/>"#.into(),
                r#"<site name="hear_a-micro" pos="0 0 0"/>"#.into(),
            ],
            ..solid("head", "neck", [0.0, 0.0, 0.065], Shape::Sphere(0.065), 0.35, joint("hj2", [1.0, 0.0, 0.0], [0.0, 0.0, -0.005]))
        },
    ];
    let (foot_length, foot_mass, toe_mass) = if t.toes {
        let share = TOE_LENGTH / FOOT_LENGTH * 0.5;
        (FOOT_LENGTH - TOE_LENGTH, (1.0 - share) * FOOT_MASS, share * FOOT_MASS)
    } else {
        (FOOT_LENGTH, FOOT_MASS, 0.0)
    };
    // s: the sign of SimSpark's x on this side (right +x).
    for (side, s) in [("r", 1.0), ("l", -1.0)] {
        let n = |part: &str| format!("{side}{part}");
        let m = |[x, y, z]: [f64; 3]| [s * x, y, z];
        // SimSpark's (−0.7071, 0, ±0.7071), unit length.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let hip_yaw_pitch = if s > 0.0 { [-h, 0.0, h] } else { [-h, 0.0, -h] };
        let pitch = [1.0, 0.0, 0.0];
        let (roll, up) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        out.extend([
            sphere(&n("shoulder"), "torso", m([0.098, 0.0, 0.075]), 0.07, joint(n("aj1"), pitch, [0.0; 3])),
            solid(&n("upperarm"), &n("shoulder"), m([0.01, 0.02, 0.0]), Shape::Box([0.07, 0.08, 0.06]), 0.15, joint(n("aj2"), up, m([-0.01, -0.02, 0.0]))),
            sphere(&n("elbow"), &n("upperarm"), m([-0.01, t.elbow_y, 0.009]), 0.035, joint(n("aj3"), roll, [0.0; 3])),
            Part {
                geom: n("forearm"),
                sites: vec![format!(r#"<site name="{side}lowerarm-vismarker" pos="0 0 0"/>"#)],
                ..solid(&n("lowerarm"), &n("elbow"), [0.0, 0.05, 0.0], Shape::Box([0.05, 0.11, 0.05]), 0.2, joint(n("aj4"), up, [0.0, -0.05, 0.0]))
            },
            sphere(&n("hip1"), "torso", m([t.hip_x, -0.01, -0.115]), 0.09, joint(n("lj1"), hip_yaw_pitch, [0.0; 3])),
            sphere(&n("hip2"), &n("hip1"), [0.0; 3], 0.125, joint(n("lj2"), roll, [0.0; 3])),
            // The hip pitch pivot stays at the hip2 centre: anchor = −ThighRelHip2.
            solid(&n("thigh"), &n("hip2"), [0.0, 0.01, t.thigh_z], Shape::Box([0.07, 0.07, 0.14]), 0.275, joint(n("lj3"), pitch, [0.0, -0.01, -t.thigh_z])),
            solid(&n("shank"), &n("thigh"), [0.0, 0.005, -0.125], Shape::Box([0.08, 0.07, 0.11]), 0.225, joint(n("lj4"), pitch, [0.0, -0.01, 0.045])),
            sphere(&n("ankle"), &n("shank"), [0.0, -0.01, t.ankle_z], 0.125, joint(n("lj5"), pitch, [0.0; 3])),
            Part {
                sites: vec![
                    // The FRP substitute: a touch zone over the whole sole (§5.3 item 11).
                    format!(
                        r#"<site name="{side}f" type="box" pos="0 0 -0.01" size="{}"/>"#,
                        vec3(mj([0.04 + TOUCH_MARGIN, foot_length / 2.0 + TOUCH_MARGIN, 0.005]).map(f64::abs))
                    ),
                    format!(r#"<site name="{side}foot-vismarker" pos="0 0 0"/>"#),
                ],
                // FootRelAnkle_Y = foot length / 2 − 0.05 (0.03 with the whole foot).
                ..solid(
                    &n("foot"),
                    &n("ankle"),
                    [0.0, foot_length / 2.0 - 0.05, -0.04],
                    Shape::Box([0.08, foot_length, 0.02]),
                    foot_mass,
                    joint(n("lj6"), roll, [0.0, -0.03, 0.035]),
                )
            },
        ]);
        if t.toes {
            out.push(Part {
                sites: vec![format!(
                    r#"<site name="{side}f1" type="box" pos="0 0 -0.005" size="{}"/>"#,
                    vec3(mj([0.04 + TOUCH_MARGIN, TOE_LENGTH / 2.0 + TOUCH_MARGIN, 0.005]).map(f64::abs))
                )],
                // In front of the foot, its bottom on the sole plane; the pivot is the foot's
                // front edge on the sole plane.
                ..solid(
                    &n("toe"),
                    &n("foot"),
                    [0.0, (foot_length + TOE_LENGTH) / 2.0, -0.005],
                    Shape::Box([0.08, TOE_LENGTH, 0.01]),
                    toe_mass,
                    joint(n("lj7"), pitch, [0.0, -TOE_LENGTH / 2.0, -0.005]),
                )
            });
        }
    }
    out
}

/// The sole's height below the torso centre in the zero pose (nao.md §3: 0.385, 0.42164,
/// 0.440737), from the chain torso → hip1 → thigh → shank → ankle → foot → sole.
fn sole_depth(t: &Type) -> f64 {
    -(-0.115 + t.thigh_z - 0.125 + t.ankle_z - 0.04 - 0.01)
}

fn builtin(t: &Type) -> Robot {
    Robot::builtin(&format!("nao{}", t.n)).expect("nao0 … nao4 are built in")
}

fn geom(part: &Part) -> String {
    let (kind, size) = match part.shape {
        Shape::Box(full) => ("box", vec3(mj(full).map(|e| e.abs() / 2.0))),
        Shape::Sphere(r) => ("sphere", num(r)),
        Shape::Capsule(r, half) => ("capsule", format!("{} {}", num(r), num(half))),
    };
    let contact = if part.collides { format!(r#"condim="4" friction="{FRICTION}""#) } else { r#"contype="0" conaffinity="0""#.to_string() };
    let material = if part.collides { "shell" } else { "joint" };
    format!(r#"<geom name="{}" type="{kind}" size="{size}" mass="{}" material="{material}" {contact}/>"#, part.geom, num(part.mass))
}

fn body_xml(out: &mut String, parts: &[Part], part: &Part, robot: &Robot, depth: usize) {
    let pad = "  ".repeat(depth);
    let j = &part.joint;
    let decl = robot.joints.iter().find(|d| d.perceptor == j.perceptor).unwrap_or_else(|| panic!("{} has no joint {}", robot.name, j.perceptor));
    let _ = writeln!(out, r#"{pad}<body name="{}" pos="{}">"#, part.body, vec3(mj(part.pos)));
    let _ = writeln!(
        out,
        r#"{pad}  <joint name="{}" type="hinge" pos="{}" axis="{}" range="{} {}" armature="{}" actuatorfrcrange="{} {}"/>"#,
        j.perceptor,
        vec3(mj(j.anchor)),
        vec3(mj(j.axis)),
        num(decl.min),
        num(decl.max),
        num(ARMATURE),
        num(-FORCE_LIMIT),
        num(FORCE_LIMIT)
    );
    let _ = writeln!(out, "{pad}  {}", geom(part));
    for site in &part.sites {
        let _ = writeln!(out, "{pad}  {site}");
    }
    for child in parts.iter().filter(|c| c.parent == part.body) {
        body_xml(out, parts, child, robot, depth + 1);
    }
    let _ = writeln!(out, "{pad}</body>");
}

/// robot.xml of hetero type `t`.
fn model_xml(t: &Type) -> String {
    let robot = builtin(t);
    let parts = parts(t);
    let spawn = sole_depth(t) + CLEARANCE;
    let mut x = String::new();
    let _ = writeln!(x, "<!-- The SimSpark NAO, hetero type {} ({}), for rcssservermj.", t.n, t.description);
    x.push_str(
        "     Generated by tests/it/nao_model.rs from docs/robots/nao.md; do not edit (MDLC_BLESS_MODELS=1\n     rewrites it). The choices are explained in docs/robots.md. -->\n",
    );
    let _ = writeln!(x, r#"<mujoco model="nao{}">"#, t.n);
    x.push_str("  <compiler angle=\"degree\"/>\n");
    x.push_str("  <asset>\n");
    x.push_str("    <material name=\"team\" rgba=\"0.4 0.4 0.4 1\"/>\n");
    x.push_str("    <material name=\"shell\" rgba=\"0.85 0.85 0.8 1\"/>\n");
    x.push_str("    <material name=\"joint\" rgba=\"0.3 0.3 0.3 1\"/>\n");
    x.push_str("  </asset>\n");
    x.push_str("  <worldbody>\n");
    let _ = writeln!(x, r#"    <body name="torso" pos="0 0 {}">"#, num(spawn));
    x.push_str("      <freejoint name=\"root\"/>\n");
    let _ = writeln!(x, r#"      <geom name="torso" type="box" size="0.05 0.05 0.09" mass="1.2171" material="team" condim="4" friction="{FRICTION}"/>"#);
    x.push_str("      <site name=\"torso\" pos=\"0 0 0\"/>\n");
    x.push_str("      <site name=\"imu\" pos=\"0 0 0\" euler=\"0 0 -90\"/>\n");
    for child in parts.iter().filter(|c| c.parent == "torso") {
        body_xml(&mut x, &parts, child, &robot, 3);
    }
    x.push_str("    </body>\n  </worldbody>\n");

    // SimSpark has no self-collision: exclude every pair of the robot's colliding bodies.
    let mut solids: Vec<&str> = vec!["torso"];
    solids.extend(parts.iter().filter(|p| p.collides).map(|p| p.body.as_str()));
    x.push_str("  <contact>\n");
    for (i, a) in solids.iter().enumerate() {
        for b in &solids[i + 1..] {
            let _ = writeln!(x, r#"    <exclude body1="{a}" body2="{b}"/>"#);
        }
    }
    x.push_str("  </contact>\n");

    x.push_str("  <actuator>\n");
    for j in &robot.joints {
        for (kind, suffix) in [("motor", "tau"), ("position", "pos"), ("velocity", "vel")] {
            let _ = writeln!(x, r#"    <{kind} name="{}_{suffix}" joint="{}"/>"#, j.effector, j.perceptor);
        }
    }
    x.push_str("  </actuator>\n");

    x.push_str("  <sensor>\n");
    // The pose in the frame of GYR and ACC (torso_forward = "+y", as on SimSpark).
    x.push_str("    <framequat name=\"torso_quat\" objtype=\"site\" objname=\"imu\"/>\n");
    x.push_str("    <framepos name=\"torso_pos\" objtype=\"site\" objname=\"torso\"/>\n");
    x.push_str("    <gyro name=\"torso\" site=\"imu\"/>\n");
    x.push_str("    <accelerometer name=\"torso_acc\" site=\"imu\"/>\n");
    let feet: &[&str] = if t.toes { &["lf", "rf", "lf1", "rf1"] } else { &["lf", "rf"] };
    for f in feet {
        let _ = writeln!(x, r#"    <touch name="{f}" site="{f}"/>"#);
    }
    for j in &robot.joints {
        let _ = writeln!(x, r#"    <jointpos name="{0}" joint="{0}"/>"#, j.perceptor);
    }
    for j in &robot.joints {
        let _ = writeln!(x, r#"    <jointvel name="dq_{0}" joint="{0}"/>"#, j.perceptor);
    }
    x.push_str("  </sensor>\n</mujoco>\n");
    x
}

fn model_dir(t: &Type) -> PathBuf {
    root().join(format!("robots/nao{}", t.n))
}

#[test]
fn the_five_nao_models_are_generated_from_one_table() {
    let bless = std::env::var_os("MDLC_BLESS_MODELS").is_some_and(|v| v == "1");
    let mut stale = vec![];
    for t in &TYPES {
        let dir = model_dir(t);
        for (file, text) in [("robot.xml", model_xml(t))] {
            let path = dir.join(file);
            if std::fs::read_to_string(&path).ok().as_deref() == Some(text.as_str()) {
                continue;
            }
            if bless {
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(&path, text).unwrap();
            } else {
                stale.push(format!("robots/nao{}/{file}", t.n));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "{} differ from what tests/it/nao_model.rs generates; if the generator's change is intended, run `MDLC_BLESS_MODELS=1 cargo test --test it nao_model::` to rewrite them: {stale:?}",
        stale.len()
    );
    // The built-in naoN runs this file on rcssservermj (embedded at build time), and so does its
    // model directory.
    for t in &TYPES {
        let text = std::fs::read_to_string(model_dir(t).join("robot.xml")).unwrap();
        let robot = builtin(t);
        assert_eq!(robot.server.mjcf, Some(text.as_str()), "nao{}", t.n);
        let dir = Robot::load(&model_dir(t).join("robot.toml")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(std::path::Path::new(&dir.server.model), model_dir(t).canonicalize().unwrap());
        assert_eq!(dir.joints, robot.joints, "nao{}", t.n);
    }
}

#[test]
fn the_table_gives_simspark_s_sole_heights_and_the_type_4_mass_split() {
    let depths: Vec<String> = TYPES.iter().map(|t| format!("{:.6}", sole_depth(t))).collect();
    assert_eq!(depths, ["0.385000", "0.421640", "0.385000", "0.440737", "0.385000"]);
    let total = |t: &Type| 1.2171 + parts(t).iter().map(|p| p.mass).sum::<f64>();
    for t in &TYPES {
        assert!((total(t) - 4.6071).abs() < 1e-9, "type {}: {}", t.n, total(t));
    }
    let toe = parts(&TYPES[4]).into_iter().find(|p| p.body == "ltoe").unwrap();
    assert_eq!(num(toe.mass), "0.022198535");
}

#[test]
fn mujoco_gives_each_model_simspark_s_mass_and_type_0_s_centre_of_mass() {
    let python = python_env().join("bin/python");
    let dirs: Vec<PathBuf> = TYPES.iter().map(model_dir).collect();
    let out = std::process::Command::new(&python).arg(root().join("scripts/nao-model")).arg("check").args(&dirs).output().expect("python runs");
    assert!(out.status.success(), "scripts/nao-model check: {}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 5);
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    for (t, m) in TYPES.iter().zip(&lines) {
        // 4.6071 kg in every type: type 4 moves 0.022199 kg of each foot into its toe.
        assert!((f(&m["mass"]) - 4.6071).abs() < 1e-9, "nao{}: {m}", t.n);
        // The soles touch z = 0 in the zero pose, 1 mm below the spawn.
        assert!((f(&m["lowest"]) + sole_depth(t)).abs() < 1e-6, "nao{}: {m}", t.n);
        assert!((f(&m["spawn_z"]) - sole_depth(t) - CLEARANCE).abs() < 1e-6, "nao{}: {m}", t.n);
        let joints = if t.toes { 24 } else { 22 };
        assert_eq!((m["hinges"].as_u64(), m["actuators"].as_u64()), (Some(joints), Some(3 * joints)), "nao{}", t.n);
    }
    // nao.md §1: (0, +0.016, −0.079) in SimSpark's frame; §5.3 measured (0.0163, 0, −0.0788).
    let com: Vec<f64> = lines[0]["com"].as_array().unwrap().iter().map(f).collect();
    assert!((com[0] - 0.0163).abs() < 5e-5 && com[1].abs() < 1e-9 && (com[2] + 0.0788).abs() < 5e-5, "{com:?}");
    assert_eq!(lines[2]["com"], lines[0]["com"], "type 2 differs from type 0 in motor speeds only");
}

fn send(sock: &mut TcpStream, msg: &str) {
    send_frame(sock, msg.as_bytes()).expect("send to rcssservermj");
}

fn recv(sock: &mut TcpStream) -> Vec<Tree> {
    tree(&String::from_utf8(read_frame(sock).expect("a perception from rcssservermj")).expect("perceptions are UTF-8"))
}

fn node<'a>(p: &'a [Tree], head: &str) -> &'a Tree {
    p.iter().find(|n| n.head() == head).unwrap_or_else(|| panic!("no `{head}` in {p:?}"))
}

/// The flat `(TCH n lf val 17)` items, as (name, newtons).
fn touches(p: &[Tree]) -> Vec<(String, f64)> {
    p.iter().filter(|n| n.head() == "TCH").map(|n| (n.atom_at(2).to_string(), n.atom_at(4).parse().unwrap())).collect()
}

fn start() -> ManagedServer {
    ManagedServer::start(&ServerOptions { executable: Some(server_executable()), ..ServerOptions::default() }).unwrap_or_else(|e| panic!("{e}"))
}

/// Joins with the model directory of type `t` (its absolute path, rcssservermj.md §13.1).
fn join(server: &ManagedServer, t: &Type, unum: u32) -> (TcpStream, Vec<Tree>) {
    let mut sock = TcpStream::connect(server.agent_addr()).expect("connect to the agent port");
    sock.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    sock.set_nodelay(true).unwrap();
    let dir = model_dir(t).canonicalize().unwrap();
    send(&mut sock, &format!("(init {} NaoTest {unum})", dir.display()));
    let first = recv(&mut sock);
    (sock, first)
}

/// Every effector of `robot` held at 0° with kp 20, kd 0.3 (nao.md §5.3's standing test).
fn zero_pose(robot: &Robot) -> String {
    robot.joints.iter().map(|j| format!("({} 0 0 20 0.3 0)", j.effector)).collect()
}

#[test]
fn every_nao_type_joins_the_real_server_with_its_perceptors_in_order_and_stands() {
    let _one = one_server_at_a_time();
    let mut server = start();
    for t in &TYPES {
        let robot = Robot::load(&model_dir(t).join("robot.toml")).unwrap();
        let unum = t.n + 1;
        let (mut sock, first) = join(&server, t, unum);
        // time, GS, the model's sensors in MJCF order, every HJ in the robot file's order, See.
        let heads: Vec<&str> = first.iter().map(Tree::head).collect();
        let mut expected = vec!["time", "GS", "quat", "pos", "GYR", "ACC", "TCH", "TCH"];
        if t.toes {
            expected.extend(["TCH", "TCH"]);
        }
        expected.extend(std::iter::repeat_n("HJ", robot.joints.len()));
        assert_eq!(heads[..expected.len()], expected[..], "nao{}: {heads:?}", t.n);
        assert!(heads[expected.len()..].iter().all(|h| *h == "See"), "nao{}: {heads:?}", t.n);
        let hj: Vec<&str> = first.iter().filter(|n| n.head() == "HJ").map(|n| n.get("n").atom_at(1)).collect();
        let perceptors: Vec<&str> = robot.joints.iter().map(|j| j.perceptor.as_str()).collect();
        assert_eq!(hj, perceptors, "nao{}", t.n);
        assert_eq!(node(&first, "GYR").get("n").atom_at(1), "torso");
        assert_eq!(node(&first, "ACC").get("n").atom_at(1), "torso_acc");
        let names: Vec<String> = touches(&first).into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, if t.toes { vec!["lf", "rf", "lf1", "rf1"] } else { vec!["lf", "rf"] });
        // Spawn (rcssservermj.md §3): x = −(2·unum + 1), y = 21, z = the torso's pos z.
        let p = node(&first, "pos").get("p").nums();
        assert!((p[0] + f64::from(2 * unum + 1)).abs() < 0.01 && (p[1] - 21.0).abs() < 0.01, "nao{}: {p:?}", t.n);
        assert!((p[2] - sole_depth(t) - CLEARANCE).abs() < 0.002, "nao{}: {p:?}", t.n);
        assert_eq!(node(&first, "quat").get("q").nums().len(), 4);
        // A 6-element node naming an effector the model lacks kills the server (§7): a server that
        // keeps cycling has all three actuators of every effector.
        // And every type stands in the zero pose: 1 s later the torso is 2–4 mm below its spawn
        // height and the soles (and type 4's toes) carry the weight.
        let action = zero_pose(&robot);
        let mut last = first;
        for _ in 0..50 {
            send(&mut sock, &action);
            last = recv(&mut sock);
            assert_eq!(last.iter().filter(|n| n.head() == "HJ").count(), robot.joints.len());
        }
        server.check_running().unwrap_or_else(|e| panic!("nao{}: {e}", t.n));
        let z = node(&last, "pos").get("p").nums()[2];
        let total: f64 = touches(&last).iter().map(|(_, n)| n).sum();
        assert!((sole_depth(t) + CLEARANCE - z - 0.003).abs() <= 0.0015, "nao{}: torso at {z} m", t.n);
        // Each reading is truncated to whole newtons.
        let (weight, sensors) = (4.6071 * 9.81, touches(&last).len() as f64);
        assert!(total <= weight + 1.0 && total >= weight - sensors - 1.0, "nao{}: {:?}", t.n, touches(&last));
        if t.toes {
            // The toe joints move: both toes bent up 30° (range −1 .. 70°); kd 0.3 damps the
            // light toe slowly, so give it 1 s.
            let action = action.replace("(lle7 0 ", "(lle7 30 ").replace("(rle7 0 ", "(rle7 30 ");
            for _ in 0..50 {
                send(&mut sock, &action);
                last = recv(&mut sock);
            }
            for toe in ["llj7", "rlj7"] {
                let hj = last.iter().find(|n| n.head() == "HJ" && n.get("n").atom_at(1) == toe).unwrap();
                let a = hj.get("ax").nums()[0];
                assert!((a - 30.0).abs() < 5.0, "{toe} at {a}° for 30°");
            }
        }
        drop(sock);
    }
    // The server writes its console log as it goes: on a loaded machine the last lines may come
    // a little after the agents' last perception, so it is read until they are there (5 s at most).
    let joined = |console: &str| (1..=5).all(|unum| console.contains(&format!("Player NaoTest #{unum} joined the game.")));
    let mut console = String::new();
    for _ in 0..50 {
        console = std::fs::read_to_string(server.workdir().join("console.log")).unwrap();
        if joined(&console) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(joined(&console), "{console}");
    assert!(server.stop().unwrap().success());
}

#[test]
fn type_0_stands_in_the_zero_pose_on_the_real_server() {
    let _one = one_server_at_a_time();
    let t = &TYPES[0];
    let robot = Robot::load(&model_dir(t).join("robot.toml")).unwrap();
    let mut server = start();
    let (mut sock, _) = join(&server, t, 1);
    let action = zero_pose(&robot);
    let mut last = vec![];
    let mut lowest = f64::INFINITY;
    for _ in 0..100 {
        // 2 s
        send(&mut sock, &action);
        last = recv(&mut sock);
        lowest = lowest.min(node(&last, "pos").get("p").nums()[2]);
    }
    // nao.md §5.3: torso z 0.383 m, TCH 16–22 N per foot (measured here: 22 N each, since the
    // touch zones reach 2 mm beyond the soles).
    let z = node(&last, "pos").get("p").nums()[2];
    assert!((z - 0.383).abs() < 0.002 && lowest > 0.378, "torso at {z} m after 2 s, lowest {lowest} m");
    for (foot, n) in touches(&last) {
        assert!((18.0..=23.0).contains(&n), "{foot}: {n} N");
    }
    let total: f64 = touches(&last).iter().map(|(_, n)| n).sum();
    // Each reading is truncated to whole newtons.
    assert!((total - 4.6071 * 9.81).abs() < 3.0, "both feet carry the weight: {total} N");
    // Upright, in SimSpark's torso frame: gravity's reaction on +z.
    let acc = node(&last, "ACC").get("a").nums();
    assert!((9.5..10.1).contains(&acc[2]) && acc[0].abs() < 1.0 && acc[1].abs() < 1.5, "{acc:?}");
    for j in &robot.joints {
        let hj = last.iter().find(|n| n.head() == "HJ" && n.get("n").atom_at(1) == j.perceptor).unwrap();
        let a = hj.get("ax").nums()[0];
        assert!(a.abs() < 3.0, "{} at {a}°", j.perceptor);
    }
    drop(sock);
    assert!(server.stop().unwrap().success());
}
