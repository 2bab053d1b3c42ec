//! The omnidirectional walk (`type="odw"`, thesis §6.4): what `mdlc` says about bad walks (CLI
//! snapshots), the commands that take a walk (check, build, disasm of the `.mdlb`, eval JSON), the
//! mirrored walk being the walk's mirror image joint for joint, and the forward walk on the real
//! server.

use crate::support::*;
use mdlc::ir::reference::Reference;
use mdlc::robot::Robot;
use mdlc::vm::{Config, Sensors, CYCLE};

/// `mdlc check -` of `src`: exit status and what it printed.
fn check(src: &str, extra: &[&str]) -> String {
    shown(&[&["check", "-", "--color", "never"][..], extra].concat(), Some(src.as_bytes()))
}

#[test]
fn bad_walks_are_reported_with_their_place_in_the_file() {
    let cases = [
        ("unknown_attribute", r#"<behavior type="odw"><walk psi="0.1" ap="0.25" aq="0.1"/></behavior>"#, &[][..]),
        ("missing_psi", r#"<behavior type="odw"><walk ap="0.25"/></behavior>"#, &[]),
        ("no_walk", r#"<behavior type="odw"><param name="A" value="1"/></behavior>"#, &[]),
        ("t1", r#"<behavior type="odw"><walk psi="0.1" ap="0.25"/></behavior>"#, &["--robot", "t1"]),
        ("psi_per_second", r#"<behavior type="odw"><walk psi="5" ap="0.25"/></behavior>"#, &[]),
        ("psi_zero", r#"<behavior type="odw"><walk psi="0" ap="0.25"/></behavior>"#, &[]),
        ("steered_too_far", r#"<behavior type="odw"><walk psi="0.1" ay="gyro.z / 100"/></behavior>"#, &[]),
        ("unknown_sensor", r#"<behavior type="odw"><walk psi="0.1" ay="gyro.w"/></behavior>"#, &[]),
    ];
    for (name, src, extra) in cases {
        insta::assert_snapshot!(format!("odw_{name}"), check(src, extra));
    }
}

#[test]
fn a_walk_checks_builds_and_disassembles_from_its_mdlb() {
    let dir = std::env::temp_dir().join(format!("mdlc-odw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("forward.mdlb");
    let o = mdlc(&["build", "examples/nao/odw_forward.xml", "-o", out.to_str().unwrap()], None);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..6], b"MDLB\x04\x00");
    let o = mdlc(&["disasm", out.to_str().unwrap()], None);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(o.status.code(), Some(0));
    let listing = String::from_utf8_lossy(&o.stdout);
    let odw: Vec<&str> = listing.lines().filter(|l| l.contains(": odw ")).map(|l| l.split_once(": ").unwrap().1).collect();
    insta::assert_snapshot!("odw_forward_mdlb_odw_lines", odw.join("\n"));
}

/// Commands of a motion over `ticks` cycles, every joint measured at its last target.
fn commands(motion: &mdlc::ir::Motion, robot: &Robot, ticks: usize) -> Vec<Vec<f64>> {
    let mut r = Reference::new(motion, robot, None, Config::default());
    let mut joints = vec![0.0; robot.joints.len()];
    (0..ticks)
        .map(|k| {
            let c = r.tick(&Sensors { time: k as f64 * CYCLE, joints: joints.clone(), sensors: vec![0.0; robot.sensors.len()] });
            joints = c.joints.iter().map(|j| j.target).collect();
            joints.clone()
        })
        .collect()
}

/// `mdlc mirror`'s text of a walk runs, joint for joint, the mirror image of the walk: each
/// joint's target is its mirror joint's times the pair's sign (a_r and a_y negated, the other leg
/// leading, |a_y| in eq. 6.25).
#[test]
fn the_mirrored_walk_is_the_walks_mirror_image_joint_for_joint() {
    let robot = Robot::builtin("nao").unwrap();
    for file in ["examples/nao/odw_side_left.xml", "examples/nao/odw_turn_left.xml", "tests/fixtures/odw/pass/steered.xml"] {
        let src = std::fs::read_to_string(root().join(file)).unwrap();
        let o = mdlc(&["mirror", file], None);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let mirrored_src = String::from_utf8(o.stdout).unwrap();
        let lower = |s: &str| {
            let c = mdlc::driver::check(s.as_bytes(), &robot, &mdlc::driver::Options::default());
            c.motion.expect("the walk lowers")
        };
        let (a, b) = (commands(&lower(&src), &robot, 150), commands(&lower(&mirrored_src), &robot, 150));
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            for joint in &robot.joints[2..14] {
                let (want, got) = (joint.mirror_sign * x[joint.id as usize], y[joint.mirror as usize]);
                assert!((want - got).abs() < 1e-9, "{file} tick {k}: {} {want} mirrors to {} {got}", joint.name, robot.joints[joint.mirror as usize].name);
            }
        }
    }
}

/// The forward walk on the real server (rcssservermj, managed by mdlc): one run moves the torso
/// forward at least 80 % of its 10-run figure, 0.102 m/s (the example's header), without falling.
#[test]
fn the_forward_walk_walks_forward_on_the_server() {
    server_executable();
    let _one = one_server_at_a_time();
    let o = mdlc(&["eval", "examples/nao/odw_forward.xml", "--metric", "walk", "--runs", "1", "--jobs", "1", "--format", "json"], None);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
    let speed = v["values"][0].as_f64().expect("a velocity");
    assert!(speed >= 0.8 * 0.102, "{speed} m/s: {v}");
}
