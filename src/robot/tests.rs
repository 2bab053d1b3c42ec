use super::*;

fn builtin(name: &str) -> Robot {
    match Robot::builtin(name) {
        Some(r) => r,
        None => panic!("built-in robot `{name}` does not load: {:?}", builtin_text(name).map(Robot::from_toml)),
    }
}

fn joint<'r>(robot: &'r Robot, name: &str) -> &'r Joint {
    robot.joint_by_name(name).unwrap_or_else(|| panic!("{} has no joint `{name}`", robot.name))
}

/// The seed's NAO entity names, which are the built-in NAO's joint names; the index is the joint
/// id (docs/language.md). Other tests take the names from the robot model, which this pins.
const SEED_NAMES: [&str; 22] = [
    "Head1",
    "Head2",
    "LHip",
    "RHip",
    "LThigh1",
    "RThigh1",
    "LThigh2",
    "RThigh2",
    "LKnee",
    "RKnee",
    "LAnkle1",
    "RAnkle1",
    "LAnkle2",
    "RAnkle2",
    "LShoulder1",
    "RShoulder1",
    "LShoulder2",
    "RShoulder2",
    "LUpperArm",
    "RUpperArm",
    "LElbow",
    "RElbow",
];

/// A valid two-joint robot; tests replace one line to make it invalid.
const MINIMAL: &str = r#"
name = "mini"
description = "two joints"
joint = [
  { name = "A", aliases = ["a1"], perceptor = "aj", effector = "ae", min = -10, max = 10, max_speed = 100, fcp_id = 0 },
  { name = "B", aliases = ["b1"], perceptor = "bj", effector = "be", min = -20, max = 20, max_speed = 100, fcp_id = 1, fcp_sign = -1 },
]
sensor = [
  { name = "gyro.x", unit = "deg/s", min = -180, max = 180, doc = "pitch rate" },
]
[server]
protocol = "simspark"
model = "rsg/agent/nao/nao_hetero.rsg 0"
[gains]
kp = 3
ki = 0
kd = 0.1
"#;

fn minimal_with(from: &str, to: &str) -> Result<Robot, RobotError> {
    assert!(MINIMAL.contains(from), "test fixture lacks `{from}`");
    Robot::from_toml(&MINIMAL.replacen(from, to, 1))
}

fn error_of(result: Result<Robot, RobotError>) -> String {
    match result {
        Ok(r) => panic!("expected an error, got robot `{}`", r.name),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_builtin_name_loads_and_validates() {
    let expected_joints = [22, 22, 22, 22, 22, 24, 23, 22];
    assert_eq!(Robot::builtin_names().len(), expected_joints.len());
    for (name, count) in Robot::builtin_names().iter().zip(expected_joints) {
        let robot = builtin(name);
        assert_eq!(robot.joints.len(), count, "{name}");
        for (i, j) in robot.joints.iter().enumerate() {
            assert_eq!(j.id as usize, i, "{name} {}", j.name);
        }
    }
}

#[test]
fn builtin_lookup_ignores_case_and_nao_is_nao0() {
    assert_eq!(builtin("NAO2").name, "nao2");
    assert_eq!(builtin("T1").name, "t1");
    assert_eq!(builtin("nao"), builtin("nao0"));
    assert!(Robot::builtin("nao5").is_none());
}

#[test]
fn nao_types_run_their_mjcf_model_by_default_and_their_hetero_scene_on_simspark() {
    for n in 0..5 {
        let robot = builtin(&format!("nao{n}"));
        let protocols: Vec<Protocol> = robot.servers.iter().map(|s| s.protocol).collect();
        assert_eq!(protocols, [Protocol::Rcssmj, Protocol::Simspark]);
        assert_eq!(robot.server, robot.servers[0]);
        let mj = &robot.servers[0];
        assert_eq!((mj.model.as_str(), mj.control, mj.velocity_gain), (format!("nao{n}").as_str(), Control::Velocity, Some(15.0)));
        let mjcf = mj.mjcf.unwrap_or_else(|| panic!("nao{n} embeds no MJCF model"));
        assert!(mjcf.contains(&format!("model=\"nao{n}\"")), "nao{n} embeds another model");
        let simspark = robot.on(Protocol::Simspark).unwrap();
        assert_eq!(simspark.server.model, format!("rsg/agent/nao/nao_hetero.rsg {n}"));
        assert_eq!(simspark.server.mjcf, None);
        assert_eq!(simspark.on(Protocol::Rcssmj).unwrap(), robot);
    }
    for (name, model) in [("t1", "T1"), ("k1", "K1")] {
        let robot = builtin(name);
        let server = Server { protocol: Protocol::Rcssmj, model: model.into(), mjcf: None, control: Control::Position, velocity_gain: None };
        assert_eq!(robot.servers, std::slice::from_ref(&server));
        assert_eq!(robot.server, server);
        assert_eq!(robot.on(Protocol::Simspark).unwrap_err().to_string(), format!("robot `{name}` does not run on simspark (its robot file names rcssmj)"));
    }
}

#[test]
fn an_mjcf_model_beside_a_robot_file_is_its_directory() {
    let dir = std::env::temp_dir().join(format!("mdlc-robot-mjcf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = MINIMAL.replacen(
        "[server]\nprotocol = \"simspark\"\nmodel = \"rsg/agent/nao/nao_hetero.rsg 0\"",
        "[server]\nprotocol = \"rcssmj\"\nmodel = \"robot.xml\"",
        1,
    );
    assert_ne!(text, MINIMAL, "the minimal robot file changed");
    std::fs::write(dir.join("robot.toml"), &text).unwrap();
    let e = error_of(Robot::load(&dir.join("robot.toml")));
    assert!(e.contains("names the MJCF file beside the robot file") && e.contains("has none"), "{e}");
    std::fs::write(dir.join("robot.xml"), "<mujoco/>").unwrap();
    let robot = Robot::load(&dir.join("robot.toml")).unwrap();
    assert_eq!(Path::new(&robot.server.model), dir.canonicalize().unwrap());
    assert_eq!(robot.server.mjcf, None);
    let e = error_of(Robot::from_toml(&text));
    assert!(e.contains("this robot file has no place"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_server_list_takes_each_protocol_once_and_its_keys_where_they_apply() {
    let two = |extra: &str| {
        MINIMAL.replacen(
            "[server]\nprotocol = \"simspark\"\nmodel = \"rsg/agent/nao/nao_hetero.rsg 0\"",
            &format!("[[server]]\nprotocol = \"rcssmj\"\nmodel = \"T1\"\n\n[[server]]\n{extra}"),
            1,
        )
    };
    assert_ne!(two(""), MINIMAL, "the minimal robot file changed");
    let e = error_of(Robot::from_toml(&two("protocol = \"rcssmj\"\nmodel = \"K1\"")));
    assert_eq!(e, "`server` 2: a second server for protocol `rcssmj`; give each protocol once");
    let e = error_of(Robot::from_toml(&two("protocol = \"simspark\"\nmodel = \"x\"\ncontrol = \"velocity\"")));
    assert_eq!(e, "`server` 2: `control` is for rcssmj servers (SimSpark takes velocities only)");
    let e = error_of(Robot::from_toml(&two("protocol = \"simspark\"\nmodel = \"x\"\nvelocity_gain = 3")));
    assert_eq!(e, "`server` 2: `velocity_gain` is for rcssmj servers (SimSpark takes velocities only)");
    let one = |extra: &str| {
        MINIMAL.replacen(
            "[server]\nprotocol = \"simspark\"\nmodel = \"rsg/agent/nao/nao_hetero.rsg 0\"",
            &format!("[server]\nprotocol = \"rcssmj\"\nmodel = \"T1\"\n{extra}"),
            1,
        )
    };
    let e = error_of(Robot::from_toml(&one("velocity_gain = -1")));
    assert_eq!(e, "`server`: `velocity_gain` must be a finite number > 0 (N·m·s/rad), got -1");
    let e = error_of(Robot::from_toml(&one("speed = 1")));
    assert!(e.starts_with("`server`: unknown field `speed`"), "{e}");
    let robot = Robot::from_toml(&two("protocol = \"simspark\"\nmodel = \"rsg/x\"")).unwrap();
    assert_eq!(robot.servers.len(), 2);
    assert_eq!(robot.server.model, "T1");
}

#[test]
fn nao_ids_are_the_seed_entity_order_and_equal_fcp_ids() {
    for n in 0..5 {
        let robot = builtin(&format!("nao{n}"));
        for (id, name) in SEED_NAMES.iter().enumerate() {
            let j = robot.joint(id as u32).unwrap_or_else(|| panic!("no joint {id}"));
            assert_eq!(j.name, *name);
            assert_eq!(j.fcp_id, Some(id as u32));
        }
        // All five types share limits and signs for ids 0–21 (nao.md §4).
        assert_eq!(
            robot.joints[..22].iter().map(|j| (j.min, j.max, j.fcp_sign)).collect::<Vec<_>>(),
            builtin("nao").joints[..22].iter().map(|j| (j.min, j.max, j.fcp_sign)).collect::<Vec<_>>()
        );
    }
}

#[test]
fn nao_knee_and_hip_roll_ranges_match_the_server() {
    let nao = builtin("nao");
    let knee = joint(&nao, "LKnee");
    assert_eq!((knee.min, knee.max), (-130.0, 1.0));
    assert_eq!((knee.perceptor.as_str(), knee.effector.as_str()), ("llj4", "lle4"));
    let roll = joint(&nao, "rlj2");
    assert_eq!(roll.name, "RThigh1");
    assert_eq!((roll.min, roll.max), (-45.0, 25.0));
    assert_eq!(roll.fcp_range(), (-25.0, 45.0));
    assert_eq!(joint(&nao, "LThigh1").fcp_range(), (-25.0, 45.0));
}

#[test]
fn fcp_sign_is_negative_exactly_on_the_fix_indices() {
    let nao = builtin("nao4");
    let negative: Vec<u32> = nao.joints.iter().filter(|j| j.fcp_sign < 0.0).filter_map(|j| j.fcp_id).collect();
    assert_eq!(negative, [5, 13, 17, 18, 20]);
    assert!(nao.joints.iter().all(|j| j.fcp_sign.abs() == 1.0));
}

#[test]
fn nao_speed_is_351_77_deg_per_s_except_type_2_ankles() {
    let deg = |rad_per_s: f64| rad_per_s.to_degrees();
    for name in ["nao", "nao1", "nao3", "nao4"] {
        assert!(builtin(name).joints.iter().all(|j| j.max_speed == 351.77), "{name}");
    }
    let nao2 = builtin("nao2");
    for (name, rad) in [("LAnkle1", 8.80667), ("RAnkle1", 8.80667), ("LAnkle2", 3.47234), ("RAnkle2", 3.47234)] {
        assert!((joint(&nao2, name).max_speed - deg(rad)).abs() < 1e-5, "{name}");
    }
    let unchanged = nao2.joints.iter().filter(|j| j.max_speed == 351.77).count();
    assert_eq!(unchanged, 18);
}

#[test]
fn nao_type_4_adds_toes_and_toe_force_sensors() {
    let nao4 = builtin("nao4");
    let ltoe = nao4.fcp_joint(22).map(|j| (j.id, j.name.as_str(), j.perceptor.as_str(), j.min, j.max));
    let rtoe = nao4.fcp_joint(23).map(|j| (j.id, j.name.as_str(), j.perceptor.as_str(), j.min, j.max));
    assert_eq!(ltoe, Some((22, "LToe", "llj7", -1.0, 70.0)));
    assert_eq!(rtoe, Some((23, "RToe", "rlj7", -1.0, 70.0)));
    assert!(nao4.sensor("frp.lf1").is_some() && nao4.sensor("frp.rf1").is_some());
    assert!(builtin("nao").sensor("frp.lf1").is_none());
    assert!(builtin("nao").fcp_joint(22).is_none());
}

#[test]
fn t1_has_a_waist_and_its_knee_range() {
    let t1 = builtin("t1");
    let knee = joint(&t1, "Left_Knee_Pitch");
    assert_eq!((knee.name.as_str(), knee.perceptor.as_str(), knee.effector.as_str()), ("LKnee", "q_llj4", "lle4"));
    assert_eq!((knee.min, knee.max), (0.0, 134.07));
    assert_eq!(joint(&t1, "Waist").effector, "te1");
    assert_eq!(joint(&t1, "LAnklePitch").pd, Some(PdGains { kp: 200.0, kd: 2.0 }));
    assert!(t1.joints.iter().all(|j| j.pd.is_some() && j.fcp_id.is_none()));
}

#[test]
fn k1_has_no_waist() {
    let k1 = builtin("k1");
    assert!(k1.joint_by_name("Waist").is_none());
    assert!(k1.joints.iter().all(|j| j.effector != "te1"));
    assert_eq!(joint(&k1, "ALeft_Shoulder_Pitch").name, "LShoulderPitch");
    assert_eq!((joint(&k1, "RKnee").min, joint(&k1, "RKnee").max), (0.0, 127.77));
}

#[test]
fn joint_lookup_accepts_aliases_and_ignores_case() {
    let nao = builtin("nao");
    for name in ["LKnee", "llj4", "lleg4", "lknee", "LLJ4", "LLEG4"] {
        assert_eq!(nao.joint_by_name(name).map(|j| j.id), Some(8), "{name}");
    }
    assert_eq!(nao.joint_by_name("head1").map(|j| j.id), Some(0));
    assert!(nao.joint_by_name("Knee").is_none());
    assert!(nao.joint_by_name("lle4").is_none(), "effectors are not names");
}

#[test]
fn names_lists_every_canonical_name_and_alias() {
    let nao = builtin("nao");
    let names: Vec<&str> = nao.names().collect();
    let expected = nao.joints.iter().map(|j| 1 + j.aliases.len()).sum::<usize>();
    assert_eq!(names.len(), expected);
    assert!(names.contains(&"RElbow") && names.contains(&"rarm4") && names.contains(&"raj4"));
}

#[test]
fn sensors_carry_the_server_units_and_declared_ranges() {
    let nao = builtin("nao");
    let gyro = nao.sensor("gyro.x").map(|s| (s.unit.as_str(), s.min, s.max));
    assert_eq!(gyro, Some(("deg/s", -180.0, 180.0)));
    assert_eq!(nao.sensor("acc.z").map(|s| s.unit.as_str()), Some("m/s²"));
    assert_eq!(nao.sensor("frp.rf").map(|s| (s.unit.as_str(), s.min)), Some(("N", 0.0)));
    let t1 = builtin("t1");
    assert_eq!(t1.sensor("gyro.y").map(|s| s.unit.as_str()), Some("deg/s"));
    assert!(t1.sensor("frp.lf").is_none());
}

#[test]
fn minimal_fixture_is_valid() {
    let robot = Robot::from_toml(MINIMAL).map_err(|e| e.to_string());
    assert_eq!(robot.map(|r| (r.joints.len(), r.joints[1].fcp_sign)), Ok((2, -1.0)));
}

#[test]
fn min_above_max_names_the_joint_and_field() {
    let e = error_of(minimal_with("min = -20, max = 20", "min = 30, max = 20"));
    assert_eq!(e, "joint `B` (id 1): `min` 30° is greater than `max` 20°");
}

#[test]
fn duplicate_names_are_found_ignoring_case() {
    let e = error_of(minimal_with(r#"name = "B", aliases = ["b1"]"#, r#"name = "a", aliases = ["b1"]"#));
    assert_eq!(e, "joint `a` (id 1): name `a` is already a name of joint `A` (id 0) (case is ignored)");
    let e = error_of(minimal_with(r#"aliases = ["b1"]"#, r#"aliases = ["A1"]"#));
    assert_eq!(e, "joint `B` (id 1): alias `A1` is already a name of joint `A` (id 0) (case is ignored)");
    let e = error_of(minimal_with(r#"aliases = ["b1"]"#, r#"aliases = ["b"]"#));
    assert!(e.contains("alias `b` is already a name of joint `B` (id 1)"), "{e}");
}

#[test]
fn duplicate_effectors_and_fcp_ids_are_rejected() {
    let e = error_of(minimal_with(r#"effector = "be""#, r#"effector = "ae""#));
    assert_eq!(e, "joint `B` (id 1): `effector` `ae` is already used by joint `A` (id 0)");
    let e = error_of(minimal_with("fcp_id = 1", "fcp_id = 0"));
    assert_eq!(e, "joint `B` (id 1): `fcp_id` 0 is already used by joint `A` (id 0)");
}

#[test]
fn fcp_sign_must_be_plus_or_minus_one_and_needs_an_fcp_id() {
    let e = error_of(minimal_with("fcp_sign = -1", "fcp_sign = 0.5"));
    assert_eq!(e, "joint `B` (id 1): `fcp_sign` must be 1 or -1, got 0.5");
    let e = error_of(minimal_with("fcp_id = 1, fcp_sign = -1", "fcp_sign = -1"));
    assert_eq!(e, "joint `B` (id 1): `fcp_sign` is given without `fcp_id`");
}

#[test]
fn non_finite_numbers_are_rejected() {
    let e = error_of(minimal_with("min = -10", "min = nan"));
    assert_eq!(e, "joint `A` (id 0): `min` must be a finite number, got NaN");
    let e = error_of(minimal_with("max_speed = 100, fcp_id = 0", "max_speed = inf, fcp_id = 0"));
    assert_eq!(e, "joint `A` (id 0): `max_speed` must be a finite number, got inf");
    let e = error_of(minimal_with("max = 180", "max = -inf"));
    assert_eq!(e, "sensor `gyro.x`: `max` must be a finite number, got -inf");
    let e = error_of(minimal_with("kd = 0.1", "kd = nan"));
    assert_eq!(e, "`gains.kd` must be a finite number ≥ 0, got NaN");
}

#[test]
fn speeds_must_be_positive_and_sensor_ranges_ordered() {
    let e = error_of(minimal_with("max_speed = 100, fcp_id = 0", "max_speed = 0, fcp_id = 0"));
    assert_eq!(e, "joint `A` (id 0): `max_speed` must be > 0 deg/s, got 0 deg/s");
    let e = error_of(minimal_with("min = -180", "min = 200"));
    assert_eq!(e, "sensor `gyro.x`: `min` 200 deg/s is greater than `max` 180 deg/s");
    let e = error_of(minimal_with(r#"name = "gyro.x""#, r#"name = "gyro..x""#));
    assert!(e.starts_with("sensor `gyro..x`: the name must be identifiers joined by `.`"), "{e}");
}

#[test]
fn unknown_fields_are_rejected_with_their_position() {
    let e = minimal_with("max_speed = 100, fcp_id = 1", "max_speed = 100, speed = 3, fcp_id = 1");
    assert!(matches!(&e, Err(RobotError::Toml { at: Some((6, _)), .. })), "{e:?}");
    let e = error_of(e);
    assert!(e.starts_with("line 6, column ") && e.contains("unknown field `speed`"), "{e}");
    let e = error_of(minimal_with("[gains]", "colour = \"red\"\n[gains]"));
    assert!(e.contains("unknown field `colour`"), "{e}");
    let e = error_of(minimal_with(r#"protocol = "simspark""#, r#"protocol = "sim""#));
    assert!(e.contains("unknown variant `sim`"), "{e}");
}

#[test]
fn names_must_be_identifiers() {
    let e = error_of(minimal_with(r#"aliases = ["a1"]"#, r#"aliases = ["a 1"]"#));
    assert_eq!(e, "joint `A` (id 0): alias `a 1` is not an identifier (letters, digits, `_`)");
    let e = error_of(minimal_with(r#"perceptor = "aj""#, r#"perceptor = "(aj)""#));
    assert!(e.starts_with("joint `A` (id 0): `perceptor` `(aj)` is not an identifier"), "{e}");
}

#[test]
fn a_file_without_base_needs_server_and_gains() {
    let e = error_of(minimal_with("[server]\nprotocol = \"simspark\"\nmodel = \"rsg/agent/nao/nao_hetero.rsg 0\"\n", ""));
    assert_eq!(e, "`server` is missing (required unless `base` is given)");
    let e = error_of(minimal_with("[gains]\nkp = 3\nki = 0\nkd = 0.1\n", ""));
    assert_eq!(e, "`gains` is missing (required unless `base` is given)");
}

#[test]
fn a_derived_file_inherits_and_overrides_its_base() {
    let text = r#"
name = "stiff"
base = "t1"
[override.left_knee_pitch]
max = 120
[gains]
kp = 5
ki = 0
kd = 0
"#;
    let robot = Robot::from_toml(text).map_err(|e| e.to_string());
    let robot = robot.as_ref().map(|r| (r.name.as_str(), r.joints.len(), joint(r, "LKnee").max, r.default_gains.kp));
    assert_eq!(robot, Ok(("stiff", 23, 120.0, 5.0)));
}

#[test]
fn base_and_override_errors_are_reported() {
    assert_eq!(Robot::from_toml("name = \"x\"\nbase = \"nao9\"").unwrap_err(), RobotError::UnknownBase { base: "nao9".into() });
    let e = error_of(Robot::from_toml("name = \"x\"\nbase = \"nao9\""));
    assert!(e.starts_with("unknown `base` robot `nao9`; built-in robots are nao, nao0"), "{e}");
    let e = error_of(Robot::from_toml("name = \"x\"\nbase = \"nao2\""));
    assert_eq!(e, "`base` robot `nao2` has a `base` itself; name a robot without one");
    let e = error_of(Robot::from_toml("name = \"x\"\nbase = \"nao\"\n[override.LFoot]\nmax = 3"));
    assert_eq!(e, "`override.LFoot`: the base robot has no joint `LFoot`");
    let e = error_of(Robot::from_toml("name = \"x\"\nbase = \"nao\"\n[override.LKnee]\nmin = 5"));
    assert_eq!(e, "joint `LKnee` (id 8): `min` 5° is greater than `max` 1°");
    let e = error_of(minimal_with("[gains]", "[override.A]\nmax = 3\n[gains]"));
    assert_eq!(e, "`override` needs a `base` robot whose joints it changes");
    let e = error_of(Robot::from_toml(
        "name = \"x\"\nbase = \"nao\"\njoint = [{ name = \"Extra\", perceptor = \"hj1\", effector = \"xe\", min = 0, max = 1, max_speed = 1 }]",
    ));
    assert_eq!(e, "joint `Extra` (id 22): `perceptor` `hj1` is already used by joint `Head1` (id 0)");
}

#[test]
fn load_reads_a_file_and_names_the_path_in_errors() {
    let dir = std::env::temp_dir().join(format!("mdlc-robot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string()).ok();
    let good = dir.join("good.toml");
    let bad = dir.join("bad.toml");
    std::fs::write(&good, MINIMAL).ok();
    std::fs::write(&bad, MINIMAL.replacen("max = 10", "max = -11", 1)).ok();
    assert_eq!(Robot::load(&good).map(|r| r.name), Ok("mini".to_string()));
    let e = error_of(Robot::load(&bad));
    assert!(e.starts_with(&format!("`{}`: joint `A` (id 0): `min`", bad.display())), "{e}");
    let e = error_of(Robot::load(&dir.join("missing.toml")));
    assert!(e.starts_with("cannot read `") && e.contains("missing.toml"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn deeply_nested_input_is_an_error_not_a_crash() {
    let text = format!("name = {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    let e = error_of(Robot::from_toml(&text));
    assert!(e.starts_with("line 1, column "), "{e}");
}

#[test]
fn every_built_in_robot_has_a_mirror_table_its_ranges_agree_with() {
    // A mirrored pose must be reachable: each joint's range is its mirror's, times the sign.
    for name in Robot::builtin_names() {
        let robot = builtin(name);
        assert!(robot.mirror_table, "{name}");
        for j in &robot.joints {
            let m = &robot.joints[j.mirror as usize];
            let (lo, hi) = if j.mirror_sign < 0.0 { (-m.max, -m.min) } else { (m.min, m.max) };
            assert_eq!((j.min, j.max), (lo, hi), "{name}: {} and its mirror {}", j.name, m.name);
            assert_eq!(j.name.starts_with('L'), m.name.starts_with('R'), "{name}: {} ↔ {}", j.name, m.name);
        }
        for s in &robot.sensors {
            let m = &robot.sensors[s.mirror as usize];
            assert_eq!((m.mirror as usize, m.mirror_sign), (robot.sensors.iter().position(|x| x == s).unwrap(), s.mirror_sign), "{name}: {}", s.name);
        }
    }
    let nao = builtin("nao");
    let sign = |n: &str| joint(&nao, n).mirror_sign;
    assert_eq!([sign("Head1"), sign("Head2"), sign("LHip"), sign("LThigh1"), sign("LKnee"), sign("RElbow")], [-1.0, 1.0, 1.0, -1.0, 1.0, -1.0]);
    assert_eq!(nao.joints[joint(&nao, "LKnee").mirror as usize].name, "RKnee");
    assert_eq!(nao.sensors[nao.sensor("frp.lf").unwrap().mirror as usize].name, "frp.rf");
}

#[test]
fn a_mirror_pair_names_each_other_with_one_sign() {
    let e = error_of(minimal_with("fcp_id = 0 }", "fcp_id = 0, mirror = \"Nope\" }"));
    assert_eq!(e, "joint `A` (id 0): `mirror` names no joint of the robot: `Nope`");
    let e = error_of(minimal_with("fcp_id = 0 }", "fcp_id = 0, mirror = \"B\" }"));
    assert!(e.contains("whose `mirror` is not it"), "{e}");
    let both =
        MINIMAL.replacen("fcp_id = 0 }", "fcp_id = 0, mirror = \"B\", mirror_sign = -1 }", 1).replacen("fcp_sign = -1 }", "fcp_sign = -1, mirror = \"A\" }", 1);
    let e = error_of(Robot::from_toml(&both));
    assert!(e.contains("`mirror_sign` -1 differs from its mirror"), "{e}");
    let e = error_of(minimal_with("fcp_id = 0 }", "fcp_id = 0, mirror_sign = 2 }"));
    assert_eq!(e, "joint `A` (id 0): `mirror_sign` must be 1 or -1, got 2");
    let fine = MINIMAL.replacen("fcp_id = 0 }", "fcp_id = 0, mirror = \"B\" }", 1).replacen("fcp_sign = -1 }", "fcp_sign = -1, mirror = \"A\" }", 1);
    let r = Robot::from_toml(&fine).unwrap();
    assert!(r.mirror_table && r.joints[0].mirror == 1 && r.joints[1].mirror == 0);
    assert!(!Robot::from_toml(MINIMAL).unwrap().mirror_table);
}
