//! Left and right, once: a behavior with `mirror="true"` runs mirrored by the robot's mirror
//! table. FCP's own files prove the table (Dive_Left mirrored is Dive_Right), and the real
//! server shows it (the side walk mirrored walks the other way as fast).

use crate::support::{corpus, mdlc, nao, one_server_at_a_time, server_executable, shown};
use mdlc::driver::{self, Options};
use mdlc::ir::{Motion, Phase};

fn motion(src: &str) -> Motion {
    let checked = driver::check(src.as_bytes(), &nao(), &Options::default());
    let errors: Vec<_> = checked.diags.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    checked.motion.expect("a motion")
}

/// A slot's duration and its moves as (joint, constant target), in joint order.
type Pose = (Option<f64>, Vec<(u32, Option<f64>)>);

/// Each slot as a [`Pose`].
fn poses(m: &Motion) -> Vec<Pose> {
    m.phases
        .iter()
        .map(|p| match p {
            Phase::Slot(s) => {
                let mut moves: Vec<(u32, Option<f64>)> = s.moves.iter().map(|mv| (mv.joint, mv.target.as_const())).collect();
                moves.sort_by_key(|m| m.0);
                (s.duration.as_const(), moves)
            }
            other => panic!("not a slot: {other:?}"),
        })
        .collect()
}

#[test]
fn fcps_dive_left_mirrored_is_its_dive_right() {
    let left = std::fs::read_to_string(corpus().join("common/Dive_Left.xml")).unwrap();
    let right = std::fs::read_to_string(corpus().join("common/Dive_Right.xml")).unwrap();
    let mirrored = left.replacen("<behavior ", "<behavior mirror=\"true\" ", 1);
    assert_ne!(mirrored, left);
    assert_eq!(poses(&motion(&mirrored)), poses(&motion(&right)));
    assert_ne!(poses(&motion(&left)), poses(&motion(&right)));
    // And back.
    let twice = right.replacen("<behavior ", "<behavior mirror=\"true\" ", 1);
    assert_eq!(poses(&motion(&twice)), poses(&motion(&left)));
}

/// The library's side walk to the right is `mdlc mirror` of the one to the left
/// (tests/it/library.rs): on the server it walks the other way as fast.
#[test]
fn the_side_walk_mirrored_walks_the_other_way_as_fast() {
    server_executable();
    let lateral = |path: &str| {
        let _one = one_server_at_a_time();
        let o = mdlc(&["eval", path, "--metric", "side", "--runs", "1", "--jobs", "1", "--param", "kp=10", "--format", "json"], None);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
        v["values"][0].as_f64().unwrap()
    };
    let (left, right) = (lateral("examples/nao/side_walk_left.xml"), lateral("examples/nao/side_walk_right.xml"));
    assert!(left > 0.12 && right < -0.12, "left {left}, right {right}");
    assert!((left + right).abs() < 0.02, "as fast: left {left}, right {right}");
}

/// `mdlc mirror`'s text, lowered, is the original lowered and mirrored: for every example, the
/// corpus and the pass fixtures. (The IR printed, which leaves spans out.)
#[test]
fn mirrored_text_lowers_to_the_mirrored_motion() {
    use crate::support::{behavior_files, robot_for};
    let mut checked = 0;
    for path in behavior_files() {
        let robot = robot_for(&path);
        let src = std::fs::read_to_string(&path).unwrap();
        let (file, diags) = mdlc::syntax::parse_file(&src, None, None);
        let Some(file) = file.filter(|_| !diags.iter().any(|d| d.is_error())) else { continue };
        if file.mirror().is_some_and(|f| f.on) {
            continue;
        }
        let text = mdlc::lower::mirror::mirror_text(&src, &file, &robot).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let lowered = |s: &str| {
            let c = driver::check(s.as_bytes(), &robot, &Options::default());
            assert!(!c.diags.iter().any(|d| d.is_error()), "{}: {:?}\n{s}", path.display(), c.diags);
            c.motion.unwrap()
        };
        let want = mdlc::ir::mirror::mirror(&lowered(&src), &robot);
        let got = lowered(&text);
        let print = |m: &Motion| mdlc::ir::pretty::print(m, &robot);
        assert_eq!(print(&got), print(&want), "{}:\n{text}", path.display());
        // Twice is the file itself.
        let (back, _) = mdlc::syntax::parse_file(&text, None, None);
        assert_eq!(mdlc::lower::mirror::mirror_text(&text, &back.unwrap(), &robot).unwrap(), src, "{}", path.display());
        checked += 1;
    }
    assert!(checked > 30, "{checked} files");
}

#[test]
fn mdlc_mirror_prints_the_file_mirrored_and_refuses_what_it_cannot_mirror() {
    insta::assert_snapshot!("side_walk", shown(&["mirror", "examples/nao/side_walk_left.xml"], None));
    insta::assert_snapshot!("step_script", shown(&["mirror", "examples/nao/bend_stretch.step"], None));
    insta::assert_snapshot!("already_mirrored", shown(&["mirror", "tests/fixtures/slot/pass/mirrored.xml"], None));
    let bend = br#"<behavior name="Bend" type="slot"><slot name="down" delta="400"><move id="LKnee" angle="-40"/></slot></behavior>"#;
    insta::assert_snapshot!("no_table", shown(&["mirror", "-", "--robot", "tests/fixtures/robots/no_mirror.toml"], Some(bend)));
    insta::assert_snapshot!("errors_first", shown(&["mirror", "tests/fixtures/slot/fail/joint_limit.xml"], None));
}
