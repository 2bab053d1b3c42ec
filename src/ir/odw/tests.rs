use super::*;
use crate::robot::Robot;
use nalgebra::UnitQuaternion;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

const FORWARD: Controls = Controls { ap: 0.25, ..Controls::BEHNKE };

#[test]
fn the_corrected_swing_is_continuous_at_both_ends_of_its_sine_and_across_the_cycle() {
    let eps = 1e-9;
    for v in [2.0, 1.5, 3.0] {
        // At ±π/2 the sine meets the reverse lines (eq. 6.15; eq. 6.14 jumps by 2 there).
        assert!(close(swing(FRAC_PI_2 - eps, v), swing(FRAC_PI_2, v), 1e-8), "{v}");
        assert!(close(swing(-FRAC_PI_2 - eps, v), swing(-FRAC_PI_2, v), 1e-8), "{v}");
        assert_eq!(swing(FRAC_PI_2, v), 1.0);
        assert!(close(swing(-FRAC_PI_2 - eps, v), -1.0, 1e-8));
    }
    // With v_swing = 2 and φ_leg in −π..π the swing phase runs from −π + 2·o_swing to 3π +
    // 2·o_swing: both ends give 1 − 2/(3π)·(5π/2 + 2·o_swing) = −(1/3 + 2·o_swing·2/(3π))... the
    // same value, so a leg's swing is continuous where its phase wraps.
    let c = Controls::BEHNKE;
    let at = |phi_leg: f64| swing(c.vswing * (phi_leg + FRAC_PI_2 + c.oswing), c.vswing);
    assert!(close(at(-PI), at(PI - 1e-12), 1e-9), "{} {}", at(-PI), at(PI));
    let b = -2.0 / (3.0 * PI);
    assert!(close(at(-PI), b * (-PI + 2.0 * c.oswing + FRAC_PI_2) - 1.0, 1e-12));
}

#[test]
fn the_forward_walk_at_gait_phase_zero_matches_the_equations_by_hand() {
    // Left leg: φ_leg = −π/2. ‖(a_r, a_p)‖ = 0.25.
    let p = leg(Side::Left, 0.0, &FORWARD);
    // a_shift = 0.12 + 0.08·0.25 = 0.14, θ_shift = −0.14; θ_legbalance^r = 0.01, outwards.
    // φ_swing = 2·(−0.15) = −0.3: θ_swing = sin(−0.3); θ_leg^p = 0.25·sin(−0.3).
    assert!(close(p.roll, -0.14 - 0.01, 1e-12), "{p:?}");
    assert!(close(p.pitch, 0.25 * (-0.3f64).sin(), 1e-12), "{p:?}");
    assert_eq!(p.yaw, 0.0);
    // φ_short = 3·(−0.05): γ_short = −(0.2 + 0.5)·½(cos 0.15 + 1); θ_footshort = 0.25·½(cos 0.15 + 1).
    // φ_load = 3·norm(−π/3 − 0.05) − π < −π: no loading.
    let short = 0.5 * ((0.15f64).cos() + 1.0);
    assert!(close(p.gamma, -0.7 * short, 1e-12), "{p:?}");
    // θ_foot^r = −0.5·θ_shift; θ_foot^p = 0.25·0.25·sin(−0.3) + 0.25·short + 0.02 + 0.02 − 0.01·cos(−π + 0.7).
    assert!(close(p.foot_roll, 0.07, 1e-12), "{p:?}");
    let fp = 0.0625 * (-0.3f64).sin() + 0.25 * short + 0.04 - 0.01 * (-PI + 0.7).cos();
    assert!(close(p.foot_pitch, fp, 1e-12), "{p:?}");
    // Right leg: φ_leg = π/2, supporting: shifted the other way, extended except for loading.
    let r = leg(Side::Right, 0.0, &FORWARD);
    assert!(close(r.roll, 0.14 - 0.01, 1e-12), "{r:?}");
    // φ_load = 3·norm(π − π/3 − 0.05) − π = 3·(2π/3 − 0.05) − π = π − 0.15.
    // a_load = 0.025 + ½(1 − cos 0.25) (the thesis prints 1 + cos).
    let a_load = 0.025 + 0.5 * (1.0 - 0.25f64.cos());
    assert!(close(r.gamma, -a_load * 0.5 * ((PI - 0.15).cos() + 1.0), 1e-12), "{r:?}");
}

#[test]
fn with_no_sideways_or_turning_amplitude_the_legs_are_the_same_half_a_cycle_apart() {
    for k in 0..64 {
        let phi = -PI + TAU * f64::from(k) / 64.0;
        let l = leg(Side::Left, phi + PI, &FORWARD);
        let r = leg(Side::Right, phi, &FORWARD);
        for (a, b) in [(l.roll, r.roll), (l.pitch, r.pitch), (l.yaw, r.yaw), (l.foot_roll, r.foot_roll), (l.foot_pitch, r.foot_pitch), (l.gamma, r.gamma)] {
            assert!(close(a, b, 1e-12), "{phi}: {l:?} {r:?}");
        }
    }
}

#[test]
fn gamma_stays_in_its_range_and_the_swing_leg_is_the_shortened_one() {
    for &c in &[FORWARD, Controls { ar: -0.07, ..Controls::BEHNKE }, Controls { ay: 0.25, ..Controls::BEHNKE }] {
        for k in 0..256 {
            let phi = -PI + TAU * f64::from(k) / 256.0;
            for side in Side::BOTH {
                let p = leg(side, phi, &c);
                // γ_short ≥ −a_short, γ_load ≥ −a_load, never both at once.
                let a_short = 0.2 + 2.0 * c.ar.hypot(c.ap);
                let a_load = 0.025 + 0.5 * (1.0 - c.ap.abs().cos());
                assert!(p.gamma <= 0.0 && p.gamma >= -a_short.max(a_load) - 1e-12, "{phi} {side:?} {p:?}");
            }
        }
        // At φ_gait = 0 the left leg is shortened (φ_leg = −π/2) and rolled outwards by the
        // shift, the right one extended and rolled inwards: the body is over the right foot.
        let (l, r) = (leg(Side::Left, 0.0, &c), leg(Side::Right, 0.0, &c));
        assert!(l.gamma < -0.15 && r.gamma > -0.15, "{l:?} {r:?}");
        let a_shift = 0.12 + 0.08 * c.ar.hypot(c.ap) + 0.7 * c.ar.abs();
        assert!(l.roll < -a_shift + 0.2 && r.roll > a_shift - 0.2, "{l:?} {r:?}");
    }
}

#[test]
fn normalize_gives_minus_pi_to_pi() {
    assert_eq!(normalize(PI), -PI);
    assert_eq!(normalize(-PI), -PI);
    assert!(close(normalize(3.0 * PI + 0.5), -PI + 0.5, 1e-12));
    assert!(normalize(f64::NAN).is_nan());
}

fn nao() -> (Robot, Model, [([u32; LEG_JOINTS], Geometry); 2]) {
    let robot = Robot::builtin("nao").unwrap();
    let model = Model::parse(robot.servers.iter().find_map(|s| s.mjcf).unwrap()).unwrap();
    let legs = legs(&robot).unwrap();
    (robot, model, legs)
}

#[test]
fn the_nao_legs_are_read_from_its_model() {
    let (_, _, legs) = nao();
    for (_, g) in legs {
        assert!(close(g.thigh, (0.12f64).hypot(0.005), 1e-9), "{g:?}");
        assert!(close(g.thigh_tilt, (0.005f64).atan2(0.12), 1e-9), "{g:?}");
        assert!(close(g.shank, 0.1, 1e-9) && close(g.shank_tilt, 0.0, 1e-12), "{g:?}");
    }
    assert_eq!(legs[0].0, [2, 4, 6, 8, 10, 12]);
    assert_eq!(legs[1].0, [3, 5, 7, 9, 11, 13]);
    for n in 1..=4 {
        let r = Robot::builtin(&format!("nao{n}")).unwrap();
        assert!(super::legs(&r).is_ok(), "nao{n}");
    }
    let t1 = Robot::builtin("t1").unwrap();
    assert!(super::legs(&t1).unwrap_err().to_string().contains("t1"));
}

#[test]
fn the_zero_pose_solves_to_zero_angles() {
    let (_, _, legs) = nao();
    for (k, side) in Side::BOTH.into_iter().enumerate() {
        let q = solve(side, &LegPose::default(), &legs[k].1);
        assert!(q.iter().all(|a| a.abs() < 1e-9), "{side:?} {q:?}");
    }
}

/// Forward kinematics of the MJCF model (`robot::kinematics`) on the solved angles puts the ankle
/// and the foot where the leg pose asks, for poses over the walks' range.
#[test]
fn the_solved_angles_put_the_foot_where_the_leg_pose_asks_by_the_models_forward_kinematics() {
    let (_, model, legs) = nao();
    let mut rng: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |lo: f64, hi: f64| {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        lo + (hi - lo) * ((rng >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..500 {
        let p = LegPose {
            roll: next(-0.2, 0.3),
            pitch: next(-0.4, 0.4),
            yaw: next(0.0, 0.4),
            foot_roll: next(-0.15, 0.15),
            foot_pitch: next(-0.2, 0.3),
            gamma: next(-1.0, 0.0),
        };
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let (ids, g) = legs[k];
            let q = solve(side, &p, &g);
            let mut angles = model.zero_angles();
            for (i, name) in NAO_LEG[k].iter().enumerate() {
                angles[model.joint(name).unwrap()] = q[i];
            }
            let _ = ids;
            let poses = model.forward(&angles).unwrap();
            let joint = |name: &str| {
                let j = &model.joints[model.joint(name).unwrap()];
                (poses.bodies[j.body] * nalgebra::Point3::from(j.pos), poses.bodies[j.body].rotation)
            };
            let (hip, _) = joint(NAO_LEG[k][0]);
            let (ankle, _) = joint(NAO_LEG[k][4]);
            let (_, foot) = joint(NAO_LEG[k][5]);
            // The wanted ankle and foot, as `solve` defines them.
            let sigma = if side == Side::Left { 1.0 } else { -1.0 };
            let zero = Vector3::new(g.thigh_tilt.sin() * g.thigh, 0.0, -g.thigh_tilt.cos() * g.thigh - g.shank);
            let eta = 1.0 + (1.0 - ETA_MIN) * p.gamma;
            let want = roll(-sigma * p.roll) * pitch(p.pitch) * zero * eta;
            let want_foot = UnitQuaternion::from_rotation_matrix(
                &(roll(-sigma * p.foot_roll) * pitch(p.foot_pitch) * Rotation3::from_axis_angle(&Vector3::z_axis(), sigma * p.yaw)),
            );
            let pos_err = ((ankle - hip) - want).norm();
            let rot_err = foot.angle_to(&want_foot);
            worst = (worst.0.max(pos_err), worst.1.max(rot_err));
        }
    }
    assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "worst position error {} m, rotation {} rad", worst.0, worst.1);
}

#[test]
fn a_nan_pose_gives_nan_angles_and_never_panics() {
    let (_, _, legs) = nao();
    let p = leg(Side::Left, f64::NAN, &FORWARD);
    assert!(p.roll.is_nan());
    let q = solve(Side::Left, &p, &legs[0].1);
    assert!(q.iter().any(|a| a.is_nan()));
    let inf = LegPose { gamma: f64::INFINITY, pitch: f64::INFINITY, ..LegPose::default() };
    let _ = solve(Side::Right, &inf, &legs[1].1);
}

/// The three example walks (Table 7.14's modes).
const EXAMPLES: [Controls; 3] = [FORWARD, Controls { ar: -0.07, ..Controls::BEHNKE }, Controls { ay: 0.25, ..Controls::BEHNKE }];

/// How far the legs are from the zero pose at gait phase `phi` (sum of squared angles, °²).
fn away(phi: f64, legs: &[([u32; LEG_JOINTS], Geometry); 2]) -> f64 {
    EXAMPLES
        .iter()
        .flat_map(|c| Side::BOTH.into_iter().zip(legs).map(move |(side, (_, g))| leg_angles(side, side == Side::Left, phi, c, g)))
        .flatten()
        .map(|a| a * a)
        .sum()
}

#[test]
fn the_default_phase_is_where_the_example_walks_are_closest_to_standing() {
    let (_, _, legs) = nao();
    let best = (0..628).map(|k| f64::from(k) / 100.0 - PI).min_by(|a, b| away(*a, &legs).total_cmp(&away(*b, &legs))).unwrap();
    eprintln!("best phase {best}: {} (default {})", away(best, &legs), away(DEFAULT_PHASE, &legs));
    assert!(away(DEFAULT_PHASE, &legs) <= away(best, &legs) * 1.001, "the best phase is {best}");
}
