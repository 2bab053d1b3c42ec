//! Tests of the MJCF reader: bodies, joints, sites, orientations, masses, default classes, limits and errors.

use std::f64::consts::PI;

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::{LoadError, MjcfError, Model, Shape};

fn parse(src: &str) -> Model {
    Model::parse(src).unwrap_or_else(|e| panic!("{e}"))
}

fn error(src: &str) -> MjcfError {
    match Model::parse(src) {
        Ok(_) => panic!("parsed without error"),
        Err(e) => e,
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn reads_bodies_joints_and_sites_in_order_with_degrees_by_default() {
    let m = parse(
        r#"<mujoco model="leg">
  <worldbody>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom type="box" size="0.1 0.1 0.1" mass="2"/>
      <body name="thigh" pos="0 0.1 -0.1">
        <joint name="hip" axis="0 2 0" pos="0 0 0.05" range="-90 45"/>
        <geom type="sphere" size="0.05" mass="1" pos="0 0 -0.1"/>
        <site name="knee" pos="0 0 -0.3"/>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
    );
    assert_eq!(m.name, "leg");
    assert_eq!(m.bodies.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(), ["torso", "thigh"]);
    assert_eq!(m.bodies[1].parent, Some(0));
    assert_eq!(m.bodies[0].offset.translation.vector, Vector3::new(0.0, 0.0, 1.0));
    assert_eq!(m.joints.len(), 1, "the free joint is not a hinge");
    let hip = &m.joints[0];
    assert_eq!((hip.name.as_str(), hip.body, hip.line), ("hip", 1, 7));
    assert_eq!(hip.axis.into_inner(), Vector3::y(), "axes are normalised");
    assert_eq!(hip.pos, Vector3::new(0.0, 0.0, 0.05));
    let (lo, hi) = hip.range_deg().unwrap();
    assert!(close(lo, -90.0) && close(hi, 45.0));
    assert!(close(hip.range.unwrap().0, -PI / 2.0));
    assert_eq!(m.sites[0].name, "knee");
    assert_eq!(m.sites[0].body, 1);
    assert!(close(m.total_mass(), 3.0));
    assert_eq!(m.bodies[1].com, Vector3::new(0.0, 0.0, -0.1));
}

#[test]
fn radians_eulerseq_and_every_orientation_form() {
    let m = parse(
        r#"<mujoco>
  <compiler angle="radian" eulerseq="zyx"/>
  <worldbody>
    <body name="r">
      <body name="q" quat="0 0 0 2"/>
      <body name="aa" axisangle="0 0 1 1.5707963267948966"/>
      <body name="eu" euler="0.3 0.2 0.1"/>
      <body name="xy" xyaxes="0 1 0 -1 0 0"/>
      <body name="za" zaxis="1 0 0"/>
    </body>
  </worldbody>
</mujoco>"#,
    );
    let rot = |name: &str| m.bodies[m.body(name).unwrap()].offset.rotation;
    let angle = |a: UnitQuaternion<f64>, b: UnitQuaternion<f64>| a.angle_to(&b);
    let z = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
    let y = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a);
    let x = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a);
    assert!(angle(rot("q"), z(PI)) < 1e-12);
    assert!(angle(rot("aa"), z(PI / 2.0)) < 1e-12);
    // Lower case: intrinsic, each rotation about the axes already turned.
    assert!(angle(rot("eu"), z(0.3) * y(0.2) * x(0.1)) < 1e-12);
    assert!(angle(rot("xy"), z(PI / 2.0)) < 1e-12);
    assert!(angle(rot("za"), y(PI / 2.0)) < 1e-12);
}

#[test]
fn extrinsic_euler_axes_multiply_from_the_left() {
    let m = parse(r#"<mujoco><compiler eulerseq="XYZ"/><worldbody><body name="r" euler="10 20 30"/></worldbody></mujoco>"#);
    let q = |axis: Unit<Vector3<f64>>, deg: f64| UnitQuaternion::from_axis_angle(&axis, f64::to_radians(deg));
    let want = q(Vector3::z_axis(), 30.0) * q(Vector3::y_axis(), 20.0) * q(Vector3::x_axis(), 10.0);
    assert!(m.bodies[0].offset.rotation.angle_to(&want) < 1e-12);
}

#[test]
fn masses_from_density_and_volume_for_each_shape() {
    let m = parse(
        r#"<mujoco>
  <worldbody>
    <body name="r">
      <body name="sphere"><geom type="sphere" size="0.1"/></body>
      <body name="box"><geom type="box" size="0.1 0.2 0.3" density="500" pos="1 2 3"/></body>
      <body name="capsule"><geom type="capsule" size="0.1 0.2"/></body>
      <body name="cylinder"><geom type="cylinder" fromto="0 0 0 0 0 0.4" size="0.1"/></body>
      <body name="ellipsoid"><geom type="ellipsoid" size="0.1 0.2 0.3"/></body>
      <body name="two">
        <geom type="sphere" size="0.1" mass="1" pos="0 0 0"/>
        <geom type="capsule" fromto="1 0 0 3 0 0" size="0.1" mass="3"/>
      </body>
      <body name="ghost"><geom type="sphere" size="0.1" contype="0" conaffinity="0" mass="0.5"/></body>
    </body>
  </worldbody>
</mujoco>"#,
    );
    let mass = |name: &str| m.bodies[m.body(name).unwrap()].mass;
    let com = |name: &str| m.bodies[m.body(name).unwrap()].com;
    let sphere = 4.0 / 3.0 * PI * 1e-3;
    assert!(close(mass("sphere"), 1000.0 * sphere));
    assert!(close(mass("box"), 500.0 * 8.0 * 0.006));
    assert_eq!(com("box"), Vector3::new(1.0, 2.0, 3.0));
    assert!(close(mass("capsule"), 1000.0 * (PI * 0.01 * 0.4 + sphere)));
    assert!(close(mass("cylinder"), 1000.0 * PI * 0.01 * 0.4));
    assert!((com("cylinder") - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-12);
    assert!(close(mass("ellipsoid"), 1000.0 * 4.0 / 3.0 * PI * 0.006));
    assert!(close(mass("two"), 4.0));
    assert!((com("two") - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
    assert!(close(mass("ghost"), 0.5), "geoms that do not collide weigh too");
    let cyl = m.geoms.iter().find(|g| g.shape == Shape::Cylinder).unwrap();
    assert!(close(cyl.size[1], 0.2), "fromto sets the half-length");
}

#[test]
fn inertial_wins_over_geoms_unless_inertiafromgeom_is_true() {
    let src = |compiler: &str| {
        format!(
            r#"<mujoco>{compiler}<worldbody><body name="r">
  <inertial mass="2" pos="0 0 0.5" diaginertia="1 1 1"/>
  <geom type="sphere" size="0.1" mass="7"/>
  <geom type="mesh" mesh="shell"/>
</body></worldbody></mujoco>"#
        )
    };
    let m = parse(&src(""));
    assert!(close(m.bodies[0].mass, 2.0));
    assert_eq!(m.bodies[0].com, Vector3::new(0.0, 0.0, 0.5));
    let e = error(&src(r#"<compiler inertiafromgeom="true"/>"#));
    assert_eq!(e.line, 4, "the mesh would weigh: {e}");
    let ok = src(r#"<compiler inertiafromgeom="true"/>"#).replace(r#"mesh="shell""#, r#"mesh="shell" density="0""#);
    assert!(close(parse(&ok).bodies[0].mass, 7.0));
}

#[test]
fn default_classes_inherit_and_childclass_applies_below() {
    let m = parse(
        r#"<mujoco>
  <default>
    <joint axis="0 1 0" range="-10 10"/>
    <geom type="box" size="0.1 0.1 0.1" density="0"/>
    <default class="heavy">
      <geom mass="2"/>
      <default class="heavier"><geom mass="5"/><joint range="-20 20"/></default>
    </default>
    <default class="roll"><joint axis="1 0 0"/></default>
  </default>
  <worldbody>
    <body name="r">
      <geom/>
      <body name="a" childclass="heavy">
        <joint name="ja"/>
        <geom/>
        <body name="b">
          <joint name="jb" class="roll"/>
          <geom class="heavier"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#,
    );
    assert!(close(m.bodies[0].mass, 0.0));
    assert!(close(m.bodies[1].mass, 2.0));
    assert!(close(m.bodies[2].mass, 5.0));
    assert_eq!(m.joints[0].axis.into_inner(), Vector3::y());
    assert_eq!(m.joints[1].axis.into_inner(), Vector3::x(), "class roll");
    assert!(close(m.joints[0].range_deg().unwrap().1, 10.0));
    assert!(close(m.joints[1].range_deg().unwrap().1, 10.0), "roll inherits the main range");
}

#[test]
fn limits_follow_limited_and_autolimits() {
    let m = parse(
        r#"<mujoco><worldbody><body name="r">
  <body><joint name="a" range="-1 1"/></body>
  <body><joint name="b" range="-1 1" limited="false"/></body>
  <body><joint name="c"/></body>
</body></worldbody></mujoco>"#,
    );
    assert!(m.joints[0].range.is_some());
    assert!(m.joints[1].range.is_none());
    assert!(m.joints[2].range.is_none());
}

#[test]
fn errors_name_the_element_and_line() {
    let cases: &[(&str, usize, &str)] = &[
        ("<mujoco><worldbody>\n<body name=\"r\">\n</worldbody></mujoco>", 2, "never closed"),
        ("<robot/>", 1, "not `<mujoco>`"),
        ("<mujoco><worldbody/></mujoco>", 1, "no body"),
        ("<mujoco><worldbody><body/>\n<body/></worldbody></mujoco>", 2, "second top-level body"),
        ("<mujoco><worldbody><body>\n<body><joint type=\"ball\"/></body></body></worldbody></mujoco>", 2, "joint type `ball`"),
        ("<mujoco><worldbody><body>\n<body><freejoint/></body></body></worldbody></mujoco>", 2, "only on the root"),
        ("<mujoco><worldbody><body>\n\n<geom type=\"mesh\" mesh=\"m\"/></body></worldbody></mujoco>", 3, "`mesh` geom"),
        ("<mujoco><worldbody><body><geom type=\"torus\" size=\"1\"/></body></worldbody></mujoco>", 1, "unknown geom type"),
        ("<mujoco><worldbody><body>\n<geom type=\"box\" size=\"1 1\"/></body></worldbody></mujoco>", 2, "size needs 3 numbers"),
        ("<mujoco><worldbody><body pos=\"0 x 0\"/></worldbody></mujoco>", 1, "`x` in pos"),
        ("<mujoco><worldbody><body quat=\"1 0 0 0\" euler=\"0 0 0\"/></worldbody></mujoco>", 1, "both give the orientation"),
        ("<mujoco><worldbody><body><joint class=\"nope\"/></body></worldbody></mujoco>", 1, "unknown default class"),
        ("<mujoco><worldbody><body><joint range=\"2 1\"/></body></worldbody></mujoco>", 1, "lower limit"),
        ("<mujoco><worldbody><body><joint axis=\"0 0 0\"/></body></worldbody></mujoco>", 1, "axis is zero"),
        ("<mujoco><worldbody>\n<frame><body/></frame></worldbody></mujoco>", 2, "`<frame>` is not supported"),
        ("<mujoco><include file=\"x.xml\"/><worldbody><body/></worldbody></mujoco>", 1, "`<include>`"),
        ("<mujoco><compiler angle=\"grad\"/><worldbody><body/></worldbody></mujoco>", 1, "angle must be"),
        ("<mujoco><worldbody><body><inertial pos=\"0 0 0\"/></body></worldbody></mujoco>", 1, "needs `mass`"),
        ("<mujoco><worldbody><body name=\"a\"><body name=\"a\"/></body></worldbody></mujoco>", 1, "defined twice"),
    ];
    for &(src, line, words) in cases {
        let e = error(src);
        assert_eq!(e.line, line, "{src}: {e}");
        assert!(e.message.contains(words), "{src}: `{e}` should say `{words}`");
        assert!(e.span.end <= src.len());
    }
}

#[test]
fn load_names_the_file_line_and_column() {
    let dir = std::env::temp_dir().join(format!("mdlc-mjcf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("robot.xml");
    std::fs::write(&path, "<mujoco><worldbody>\n  <body><joint type=\"slide\"/></body></worldbody></mujoco>").unwrap();
    let e = Model::load(&path).unwrap_err();
    let missing = Model::load(&dir.join("none.xml")).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(&e, LoadError::Invalid { error, .. } if error.line == 2), "{e:?}");
    assert!(matches!(&missing, LoadError::Read { .. }), "{missing:?}");
    let (e, missing) = (e.to_string(), missing.to_string());
    let shown = e.replace(&path.display().to_string(), "robot.xml");
    assert_eq!(shown, "robot.xml:2:22: joint type `slide` is not supported for kinematics (only hinge joints and the root's free joint are read)");
    assert!(missing.contains("none.xml"), "{missing}");
}

#[test]
fn hostile_input_never_panics() {
    let base = r#"<mujoco><default><geom size="0.1"/></default><worldbody><body name="t" pos="0 0 1"><geom type="capsule" fromto="0 0 0 0 0 1" size="0.1"/><body><joint axis="1 0 0" range="0 1"/></body></body></worldbody></mujoco>"#;
    let mut rng = crate::test_rng::Rng(0x5eed);
    for _ in 0..2000 {
        let mut bytes = base.as_bytes().to_vec();
        for _ in 0..1 + rng.below(4) {
            let i = rng.below(bytes.len());
            match rng.below(3) {
                0 => {
                    bytes.remove(i);
                }
                1 => bytes.insert(i, b"<>\"= 0-e"[rng.below(8)]),
                _ => bytes[i] = b"0123456789 .-e"[rng.below(14)],
            }
        }
        if let Ok(src) = std::str::from_utf8(&bytes) {
            let _ = Model::parse(src);
        }
    }
}
