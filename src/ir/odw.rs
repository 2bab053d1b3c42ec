//! The Omnidirectional Walking CPG (thesis §6.4, after Behnke): the one definition of its
//! equations (6.8–6.31) and of its leg kinematics interface (6.32 and the joint solution), used by
//! both the bytecode engine (`vm::engine`, the `odw` instruction) and the reference interpreter
//! (`ir::reference`), as `Func::apply` is for the functions.
//!
//! Conventions (docs/semantics.md, "The omnidirectional walk"): every angle is in radians; per
//! leg, roll is positive **inwards** (towards the other leg), pitch positive **forwards** (the
//! foot ahead of the hip; for the foot, toes up), yaw positive **outwards** (toes out). The
//! leg side λ is +1 for the left leg and −1 for the right (the thesis prints the opposite; see
//! [`Side::lambda`]).
//!
//! The leg kinematics is analytic, for legs built like the NAO's: a hip yaw-pitch joint whose
//! axis lies at 45° in the hip's y-z plane, then hip roll (x), hip pitch, knee and ankle pitch
//! (all about −y), ankle roll (x), the three hip axes meeting in one point. The thigh and shank
//! vectors come from the robot's MJCF model ([`Geometry::of`]). It allocates nothing, has no
//! loop and no state: the same inputs give the same angles.

use crate::robot::kinematics::KinematicsError;
use crate::robot::mjcf::Model;
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

/// η_min (§6.4.1, "Output of the walking engine"): the relative leg length at γ = −1.
pub const ETA_MIN: f64 = 0.775;

/// φ₀ when a walk gives no `phase`: the gait phase at which every joint is closest to the zero
/// pose, so that the walk starts from standing (measured over the three example walks with
/// `ir::odw` itself; the thesis does not say where its gait starts).
pub const DEFAULT_PHASE: f64 = 1.33;

/// Which leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// The bytecode operand (0 left, 1 right).
    pub fn code(self) -> u16 {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    pub fn from_code(c: u16) -> Option<Side> {
        match c {
            0 => Some(Side::Left),
            1 => Some(Side::Right),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// λ of eq. 6.16–6.25. The thesis gives −1 for the left leg; with its shift (eq. 6.8, which
    /// must put the centre of mass over the support foot) that walks to the left for a_r > 0 and
    /// turns right for a_y > 0, against §7.2.2 and §7.2.3. +1 for the left leg makes both
    /// sections hold.
    pub fn lambda(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// σ: +1 for the left leg (on the robot's +y side), −1 for the right.
    fn sigma(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// φ_leg − φ_gait: −π/2 for the left leg, +π/2 for the right (§6.4.1).
    pub fn phase_offset(self) -> f64 {
        match self {
            Side::Left => -FRAC_PI_2,
            Side::Right => FRAC_PI_2,
        }
    }
}

/// The walk's control variables (Table 7.7), radians; the amplitudes a = (a_r, a_p, a_y) and
/// the shape of the stages (Table 7.8's values are [`Controls::BEHNKE`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controls {
    pub ar: f64,
    pub ap: f64,
    pub ay: f64,
    pub vshort: f64,
    pub oshort: f64,
    pub vload: f64,
    pub vswing: f64,
    pub oswing: f64,
}

impl Controls {
    /// Table 7.8, with zero amplitudes.
    pub const BEHNKE: Controls = Controls { ar: 0.0, ap: 0.0, ay: 0.0, vshort: 3.0, oshort: -0.05, vload: 3.0, vswing: 2.0, oswing: -0.15 };
}

/// The engine's output for one leg (eq. 6.26–6.31): θ_leg = (roll, pitch, yaw), θ_foot = (roll,
/// pitch), radians, and the extension γ (0 extended, −1 shortened to η_min).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LegPose {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub foot_roll: f64,
    pub foot_pitch: f64,
    pub gamma: f64,
}

/// An angle in −π ≤ x < π (`GetNormalizedAngleRad`); NaN stays NaN.
pub fn normalize(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(TAU) - PI;
    // rem_euclid can round up to TAU itself.
    if y >= PI {
        y - TAU
    } else {
        y
    }
}

/// The swing trajectory θ_swing of eq. 6.15 (the thesis's corrected form, continuous at ±π/2).
pub fn swing(phi_swing: f64, vswing: f64) -> f64 {
    let b = -2.0 / (2.0 * PI * vswing - PI);
    if (-FRAC_PI_2..FRAC_PI_2).contains(&phi_swing) {
        phi_swing.sin()
    } else if phi_swing >= FRAC_PI_2 {
        b * (phi_swing - FRAC_PI_2) + 1.0
    } else {
        b * (phi_swing + FRAC_PI_2) - 1.0
    }
}

/// ½(cos φ + 1) inside −π ≤ φ < π, else 0: the bump of eq. 6.11, 6.12 and 6.22.
fn bump(phi: f64) -> f64 {
    if (-PI..PI).contains(&phi) {
        0.5 * (phi.cos() + 1.0)
    } else {
        0.0
    }
}

/// φ_leg: φ_gait − π/2 for the leg that leads (the thesis's left), + π/2 for the other, in
/// −π ≤ φ_leg < π.
pub fn leg_phase(phi_gait: f64, leads: bool) -> f64 {
    normalize(phi_gait + if leads { -FRAC_PI_2 } else { FRAC_PI_2 })
}

/// One leg's joint angles (°) at gait phase `phi_gait`: the CPG, then the leg solution.
pub fn leg_angles(side: Side, leads: bool, phi_gait: f64, c: &Controls, g: &Geometry) -> LegAngles {
    solve(side, &leg_at(side, leg_phase(phi_gait, leads), c), g)
}

/// One leg's pattern at gait phase `phi_gait` (eq. 6.8–6.31), the left leg leading.
pub fn leg(side: Side, phi_gait: f64, c: &Controls) -> LegPose {
    leg_at(side, normalize(phi_gait + side.phase_offset()), c)
}

/// One leg's pattern at its leg phase φ_leg (−π ≤ φ_leg < π).
pub fn leg_at(side: Side, phi: f64, c: &Controls) -> LegPose {
    let lambda = side.lambda();
    let norm = c.ar.hypot(c.ap);

    // Shifting (6.8–6.10).
    let a_shift = 0.12 + 0.08 * norm + 0.7 * c.ar.abs();
    let shift = a_shift * phi.sin();

    // Shortening (6.11, 6.12).
    let phi_short = c.vshort * (phi + FRAC_PI_2 + c.oshort);
    let a_short = 0.2 + 2.0 * norm;
    let short = bump(phi_short);
    let gamma_short = -a_short * short;
    let foot_short = c.ap * short;

    // Swinging (6.13, 6.15–6.20).
    let phi_swing = c.vswing * (phi + FRAC_PI_2 + c.oswing);
    let s = swing(phi_swing, c.vswing);

    // Loading (6.21, 6.22).
    let phi_load = c.vload * normalize(phi + FRAC_PI_2 - PI / c.vshort + c.oshort) - PI;
    // 1 − cos where the thesis prints 1 + cos (docs/semantics.md).
    let a_load = 0.025 + 0.5 * (1.0 - c.ap.abs().cos());
    let gamma_load = -a_load * bump(phi_load);

    // Balance (6.23–6.25); 0.1·|a_y| where the thesis prints 0.1·a_y, and the leg's balance
    // roll outwards, spreading the legs (docs/semantics.md).
    let foot_balance_r = 0.5 * lambda * c.ar * (phi + 0.35).cos();
    let foot_balance_p = 0.02 + 0.08 * c.ap - 0.04 * c.ap * (2.0 * phi + 0.7).cos();
    let leg_balance_r = -(0.01 + lambda * c.ar + c.ar.abs() + 0.1 * c.ay.abs());

    // The output (6.26–6.31).
    LegPose {
        roll: lambda * c.ar * s + shift + leg_balance_r,
        pitch: c.ap * s,
        yaw: lambda * c.ay * s,
        foot_roll: lambda * 0.25 * c.ar * s - 0.5 * shift + foot_balance_r,
        foot_pitch: 0.25 * c.ap * s + foot_short + foot_balance_p,
        gamma: gamma_short + gamma_load,
    }
}

/// The leg's dimensions, from the robot's model: the thigh (hip point → knee axis) and the shank
/// (knee axis → ankle pitch axis) in the zero pose, each a length (m) and a forward tilt (rad,
/// positive: the lower end ahead of the upper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    pub thigh: f64,
    pub thigh_tilt: f64,
    pub shank: f64,
    pub shank_tilt: f64,
}

/// Why a robot has no legs the walk can drive ([`legs`], [`Geometry::of`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LegError {
    /// The robot has no built-in MJCF model.
    #[error("robot `{robot}` has no MJCF model, from which the walk takes its leg dimensions")]
    NoModel { robot: String },
    /// Its MJCF model does not read (the reader's message).
    #[error("robot `{robot}`'s MJCF model does not read: {message}")]
    ModelUnread { robot: String, message: String },
    /// The robot has no joint of a NAO leg's name.
    #[error("robot `{robot}` has no joint `{joint}` (the {} leg of a NAO)", .side.name())]
    NoJoint { robot: String, joint: String, side: Side },
    /// The model has no hinge of a NAO leg's name.
    #[error("the model has no hinge `{name}`")]
    NoHinge { name: String },
    /// Forward kinematics of the zero pose failed.
    #[error(transparent)]
    Kinematics(KinematicsError),
    /// A joint turns about another axis (torso frame, zero pose) than a NAO leg's.
    #[error("the {} leg's joint `{joint}` turns about {}, not {} as a NAO leg's", .side.name(), xyz(.axis), xyz(.want))]
    Axis { side: Side, joint: String, axis: [f64; 3], want: [f64; 3] },
    /// The three hip axes do not meet in one point.
    #[error("the {} hip's axes do not meet in one point (`{joint}`)", .side.name())]
    HipAxesApart { side: Side, joint: String },
    /// The leg has a sideways offset below the hip, or a segment that does not point down.
    #[error("the {} leg does not hang straight down in the zero pose", .side.name())]
    NotHanging { side: Side },
}

/// An axis as [`LegError::Axis`] writes it: `(x, y, z)`, to 3 decimals.
fn xyz([x, y, z]: &[f64; 3]) -> String {
    format!("({x:.3}, {y:.3}, {z:.3})")
}

/// The model joints of one leg, hip first, as [`Geometry::of`] found them.
pub const LEG_JOINTS: usize = 6;

impl Geometry {
    /// The geometry of one leg of `model`, whose joints are named `names` (hip yaw-pitch, hip
    /// roll, hip pitch, knee, ankle pitch, ankle roll), checked to be a leg of the kind the
    /// analytic solution assumes. Errors say what is missing or different.
    pub fn of(model: &Model, side: Side, names: [&str; LEG_JOINTS]) -> Result<Geometry, LegError> {
        let mut ids = [0usize; LEG_JOINTS];
        for (k, name) in names.iter().enumerate() {
            ids[k] = model.joint(name).ok_or_else(|| LegError::NoHinge { name: name.to_string() })?;
        }
        let poses = model.forward(&model.zero_angles()).map_err(LegError::Kinematics)?;
        // Each joint's anchor and axis in the torso frame at zero angles.
        let at = |k: usize| {
            let j = &model.joints[ids[k]];
            let pose = poses.bodies[j.body];
            (pose * nalgebra::Point3::from(j.pos), pose.rotation * j.axis.into_inner())
        };
        let sigma = side.sigma();
        let hyp_axis = Vector3::new(0.0, FRAC_PI_4.cos(), -sigma * FRAC_PI_4.sin());
        let x = Vector3::x();
        let minus_y = -Vector3::y();
        let expected = [hyp_axis, x, minus_y, minus_y, minus_y, x];
        for (k, want) in expected.iter().enumerate() {
            let (_, axis) = at(k);
            if (axis - want).norm() > 1e-6 {
                return Err(LegError::Axis { side, joint: names[k].to_string(), axis: axis.into(), want: (*want).into() });
            }
        }
        let (hip, _) = at(0);
        for (k, name) in names.iter().enumerate().take(3).skip(1) {
            if (at(k).0 - hip).norm() > 1e-6 {
                return Err(LegError::HipAxesApart { side, joint: name.to_string() });
            }
        }
        let (knee, _) = at(3);
        let (ankle, _) = at(4);
        let thigh = knee - hip;
        let shank = ankle - knee;
        // The legs lie in their x-z plane (no sideways offset below the hip).
        if thigh.y.abs() > 1e-6 || shank.y.abs() > 1e-6 || thigh.z >= 0.0 || shank.z >= 0.0 {
            return Err(LegError::NotHanging { side });
        }
        Ok(Geometry { thigh: thigh.norm(), thigh_tilt: thigh.x.atan2(-thigh.z), shank: shank.norm(), shank_tilt: shank.x.atan2(-shank.z) })
    }

    /// The hip–ankle vector in the zero pose (torso frame, leg plane).
    fn zero_leg(&self) -> Vector3<f64> {
        down(self.thigh_tilt) * self.thigh + down(self.shank_tilt) * self.shank
    }
}

/// (sin θ, 0, −cos θ): straight down turned forward by θ.
fn down(theta: f64) -> Vector3<f64> {
    Vector3::new(theta.sin(), 0.0, -theta.cos())
}

/// Rotation by θ about −y (the sense of the NAO's pitch joints: positive moves the foot forward).
fn pitch(theta: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), -theta)
}

fn roll(theta: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), theta)
}

/// The six joint angles of one leg (degrees, the model's and the server's raw convention): hip
/// yaw-pitch, hip roll, hip pitch, knee, ankle pitch, ankle roll.
pub type LegAngles = [f64; LEG_JOINTS];

/// The leg kinematics interface: a leg pose → joint angles (degrees).
///
/// The relative leg length is η = 1 + (1 − η_min)·γ (eq. 6.32, γ clamped to [−1, 0]) of the
/// hip–ankle distance in the zero pose; the ankle is there along the leg direction, the zero
/// pose's turned by the leg roll about x and the leg pitch about −y (in the torso's axes); the
/// foot is turned by the leg yaw about z, then the foot pitch and the foot roll (the torso's
/// axes). For the NAO's legs (thigh ≠ shank, the yaw-pitch hip) the joints are solved exactly
/// (the knee by the law of cosines, the ankle from the hip seen from the foot, the hip as a
/// Y-X-Y rotation about its 45° axis) instead of by the thesis's rotate formula, which assumes an
/// ideal leg with a pure yaw joint. NaN in gives NaN out.
pub fn solve(side: Side, p: &LegPose, g: &Geometry) -> LegAngles {
    let sigma = side.sigma();
    let gamma = crate::math::clamp(p.gamma, -1.0, 0.0);
    let eta = 1.0 + (1.0 - ETA_MIN) * gamma;
    let zero = g.zero_leg();
    let d0 = zero.norm();
    let length = eta * d0;
    // Roll positive inwards: the left foot moves to −y, that is about x by −θ.
    let leg_dir = roll(-sigma * p.roll) * pitch(p.pitch) * (zero / d0);
    let ankle = leg_dir * length;
    let foot = roll(-sigma * p.foot_roll) * pitch(p.foot_pitch) * Rotation3::from_axis_angle(&Vector3::z_axis(), sigma * p.yaw);

    // The hip seen from the ankle, in the foot's frame: the ankle roll, then the leg plane.
    let v = foot.inverse() * (-ankle);
    let ankle_roll = v.y.atan2(v.z);
    let h = v.y.hypot(v.z);
    // Knee: |thigh turned by −knee + shank| = length.
    let (l1, l2) = (g.thigh, g.shank);
    let c = crate::math::clamp((length * length - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
    let knee = g.thigh_tilt - g.shank_tilt - c.acos();
    // Ankle pitch: the hip–ankle vector in the shank's frame, turned into the foot's.
    let u = down(g.thigh_tilt - knee) * l1 + down(g.shank_tilt) * l2;
    let ankle_pitch = normalize((-v.x).atan2(-h) - u.x.atan2(u.z));
    // Hip: R_hyp · R_x(roll) · R_−y(pitch) = M, with R_hyp = R_x(−σπ/4) R_y(q) R_x(σπ/4).
    let m = foot * roll(-ankle_roll) * pitch(-(knee + ankle_pitch));
    let n = roll(sigma * FRAC_PI_4) * m;
    let n = n.matrix();
    let beta = sigma * crate::math::clamp(n[(1, 1)], -1.0, 1.0).acos();
    let hyp = (sigma * n[(0, 1)]).atan2(sigma * n[(2, 1)]);
    let gamma_y = (sigma * n[(1, 0)]).atan2(-sigma * n[(1, 2)]);
    let hip_roll = beta - sigma * FRAC_PI_4;
    let hip_pitch = -gamma_y;
    [hyp, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll].map(f64::to_degrees)
}

/// The NAO's leg joints by their perceptor names (hip yaw-pitch … ankle roll), which are also
/// the hinge names of its MJCF model.
pub const NAO_LEG: [[&str; LEG_JOINTS]; 2] = [["llj1", "llj2", "llj3", "llj4", "llj5", "llj6"], ["rlj1", "rlj2", "rlj3", "rlj4", "rlj5", "rlj6"]];

/// What the walk needs of a robot: per leg, its six joint ids (as [`NAO_LEG`]) and its geometry,
/// read from the robot's MJCF model. Errors say what is missing.
pub fn legs(robot: &crate::robot::Robot) -> Result<[([u32; LEG_JOINTS], Geometry); 2], LegError> {
    let Some(mjcf) = robot.servers.iter().find_map(|s| s.mjcf) else {
        return Err(LegError::NoModel { robot: robot.name.clone() });
    };
    let model = Model::parse(mjcf).map_err(|e| LegError::ModelUnread { robot: robot.name.clone(), message: e.message })?;
    let mut out = [([0u32; LEG_JOINTS], Geometry { thigh: 0.0, thigh_tilt: 0.0, shank: 0.0, shank_tilt: 0.0 }); 2];
    for (k, side) in Side::BOTH.into_iter().enumerate() {
        let names = NAO_LEG[k];
        for (i, name) in names.iter().enumerate() {
            let joint = robot.joint_by_name(name).ok_or_else(|| LegError::NoJoint { robot: robot.name.clone(), joint: name.to_string(), side })?;
            out[k].0[i] = joint.id;
        }
        out[k].1 = Geometry::of(&model, side, names)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
