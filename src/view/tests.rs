use super::*;
use crate::runtime::{Commands, JointCommand};

/// The NAO's recorded torso orientation (its frame has y forward) of a robot facing +x.
fn facing_x() -> [f64; 4] {
    let q = crate::robot::Axis::PlusY.model_turn().inverse();
    [q.w, q.i, q.j, q.k]
}

/// A NAO record of `frames` cycles: standing upright at (1, 2) facing +x, the right knee
/// (`RKnee`) bending 1° per cycle, one slot then another.
fn nao_record(frames: usize) -> Record {
    let robot = crate::robot::Robot::builtin("nao").unwrap();
    let model = model_for(&robot).expect("the NAO has a model");
    let knee = robot.joints.iter().position(|j| j.name == "RKnee").unwrap();
    let mut rec = Recorder::new(Producer::Run, "rcssservermj", &robot, Some(&model), vec![("kick.xml".into(), vec!["slot 1".into(), "slot 2".into()])]);
    let mut commands = Commands { joints: vec![JointCommand::default(); robot.joints.len()], ..Commands::default() };
    let mut poses = Vec::new();
    for k in 0..frames {
        let mut angles = vec![0.0; robot.joints.len()];
        angles[knee] = -(k as f64);
        commands.joints[knee] = JointCommand { active: true, target: -(k as f64) - 2.0, ..JointCommand::default() };
        commands.phase = usize::from(k >= frames / 2);
        let t = k as f64 * crate::runtime::CYCLE;
        rec.cycle(t, &angles, &commands);
        poses.push((t, [1.0, 2.0, 0.386], facing_x()));
    }
    rec.torso_path(&poses);
    rec.fall(0.03, crate::metrics::Fall::Back);
    rec.finish()
}

#[test]
fn a_standing_nao_has_its_feet_on_the_ground_below_its_torso() {
    let r = nao_record(2);
    let bodies = r.bodies_at(0).unwrap();
    let at = |name: &str| bodies.iter().find(|(n, _)| n == name).unwrap().1;
    let torso = at("torso");
    assert!((torso[0] - 1.0).abs() < 1e-9 && (torso[1] - 2.0).abs() < 1e-9 && (torso[2] - 0.386).abs() < 1e-9, "{torso:?}");
    // The feet's origins are 0.011 m up (the sole 0.01 m below them), left of the torso at +y.
    for (foot, side) in [("lfoot", 1.0), ("rfoot", -1.0)] {
        let p = at(foot);
        assert!((p[2] - 0.011).abs() < 1e-6, "{foot} {p:?}");
        assert!((p[1] - 2.0 - side * 0.055).abs() < 1e-6, "{foot} {p:?}");
    }
    // The head is up, and the model's x (its face) along world +x: the toes are ahead.
    assert!(at("head")[2] > 0.5);
    assert!(at("lfoot")[0] > 1.0);
}

#[test]
fn a_bent_knee_moves_the_foot_back_and_up() {
    let r = nao_record(40);
    let bodies = |k| r.bodies_at(k).unwrap().into_iter().find(|(n, _)| n == "rfoot").unwrap().1;
    let (straight, bent) = (bodies(0), bodies(39));
    assert!(bent[2] > straight[2] + 0.01, "{straight:?} {bent:?}");
    assert!(bent[0] < straight[0], "{straight:?} {bent:?}");
    // The left leg did not move.
    let left = |k| r.bodies_at(k).unwrap().into_iter().find(|(n, _)| n == "lfoot").unwrap().1;
    assert_eq!(left(0), left(39));
}

#[test]
fn events_say_the_behavior_its_phases_and_the_fall_in_time_order() {
    let r = nao_record(4);
    let shown: Vec<String> = r.events.iter().map(|e| format!("{:.2} {:?} {}", e.t, e.kind, e.label)).collect();
    insta::assert_snapshot!(shown.join("\n"), @r"
    0.00 Behavior kick.xml
    0.00 Phase slot 1 of kick.xml
    0.03 Fall fell on its back
    0.04 Phase slot 2 of kick.xml
    ");
}

#[test]
fn a_record_reads_back_as_it_was_written() {
    let r = nao_record(5);
    let back = Record::parse(&r.to_json(), "r.json").unwrap();
    assert_eq!(back, r);
    // Targets are kept where a joint was commanded, and only there.
    let targets = r.frames.targets.as_ref().unwrap();
    assert_eq!(targets[3].iter().filter(|t| t.is_some()).count(), 1);
}

#[test]
fn what_is_not_a_record_is_refused_saying_why() {
    let good = nao_record(3);
    let json = |r: &Record| r.to_json();
    let mut cases: Vec<(&str, String)> = vec![
        ("not json", "{".into()),
        ("another format", r#"{"format": "svg", "version": 1}"#.into()),
        ("no format", "[1, 2]".into()),
        ("a newer version", json(&good).replace(r#""version":1"#, r#""version":2"#)),
        ("a field missing", json(&good).replace(r#""robot":"nao","#, "")),
    ];
    let mut broken = |name: &'static str, f: &dyn Fn(&mut Record)| {
        let mut r = good.clone();
        f(&mut r);
        cases.push((name, json(&r)));
    };
    broken("a frame without a pose", &|r| {
        r.frames.torso.pop();
    });
    broken("time going back", &|r| r.frames.t[2] = 0.0);
    broken("an angle too few", &|r| {
        r.frames.angles[1].pop();
    });
    broken("a bad quaternion", &|r| r.frames.torso[0] = Some([0.0, 0.0, 0.3, 2.0, 0.0, 0.0, 0.0]));
    broken("a joint outside the model", &|r| r.joints[0].model = Some(999));
    broken("a child before its parent", &|r| r.model.as_mut().unwrap().bodies[1].parent = Some(5));
    broken("an unknown shape", &|r| r.model.as_mut().unwrap().geoms[0].shape = "mesh".into());
    let said: Vec<String> = cases.iter().map(|(name, text)| format!("{name}: {}", Record::parse(text, "r.json").unwrap_err())).collect();
    insta::assert_snapshot!(said.join("\n"));
}

#[test]
fn the_page_carries_the_record_and_its_script_inline() {
    let mut r = nao_record(2);
    r.title = "a </script> & <b>".into();
    let html = page(&r);
    assert!(!html.contains("{{"), "a marker was left");
    // The title is escaped, and the record cannot end its script element early.
    assert!(html.contains("a &lt;/script&gt; &amp; &lt;b&gt;"));
    assert_eq!(html.matches("</script>").count(), html.matches("<script").count());
    let start = html.find(r#"id="mdlc-record">"#).unwrap() + r#"id="mdlc-record">"#.len();
    let json = &html[start..start + html[start..].find("</script>").unwrap()];
    assert_eq!(Record::parse(json, "page").unwrap(), r);
    // Nothing is fetched when it opens.
    for external in ["src=\"http", "href=\"http", "@import", "url(http"] {
        assert!(!html.contains(external), "{external}");
    }
}
