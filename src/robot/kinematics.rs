//! Kinematics of an MJCF model ([`super::mjcf::Model`]): forward kinematics, total mass and
//! centre of mass, the poses of bodies, sites and foot soles, and inverse kinematics of a joint
//! chain (a leg) by damped least squares.
//!
//! Frames and units: every pose is in the frame of the root body (the torso: x forward, y left,
//! z up for T1 and the MJCF NAO), in metres; the root's own free joint and placement in the world
//! do not enter (nor would hinges of the root body itself: they move nothing relative to it). Angles in the public API are degrees, indexed like [`Model::joints`] (the
//! hinges in document order); a hinge turns its body by `angle − ref` about its axis through its
//! anchor, as MuJoCo does.

use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

use super::mjcf::Model;

/// Why a kinematics query has no answer: a name the model does not have, a chain that does not
/// exist, or angles or a target that do not fit the model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// No hinge joint of this name.
    #[error("the model has no joint `{name}`")]
    NoJoint { name: String },
    /// No body of this name.
    #[error("the model has no body `{name}`")]
    NoBody { name: String },
    /// No body or site of this name (a chain's tip).
    #[error("the model has no body or site `{name}`")]
    NoBodyOrSite { name: String },
    /// The tip is not a descendant of the base.
    #[error("`{tip}` is not below `{base}`")]
    NotBelow { tip: String, base: String },
    /// The bodies from the base to the tip have no joints.
    #[error("no joint moves `{tip}` relative to `{base}`")]
    NoJointBetween { tip: String, base: String },
    /// A foot body without a geom that gives a sole.
    #[error("body `{body}` has no box, sphere, capsule, cylinder or ellipsoid geom")]
    NoSoleGeom { body: String },
    /// Another number of angles than the model has hinge joints.
    #[error("{given} joint angles given, the model has {joints} hinge joints")]
    AngleCount { given: usize, joints: usize },
    /// Angle `joint` (named `name`) is NaN or infinite.
    #[error("the angle of joint {joint} (`{name}`) is not finite")]
    AngleNotFinite { joint: usize, name: String },
    /// An output slice of another length than the angles.
    #[error("the output has room for {room} angles, the model has {joints}")]
    OutputLength { room: usize, joints: usize },
    /// The IK target has a NaN or infinite coordinate.
    #[error("the target is not finite")]
    TargetNotFinite,
}

/// The pose of every body, indexed like [`Model::bodies`], in the root body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Poses {
    pub bodies: Vec<Isometry3<f64>>,
}

impl Model {
    /// All angles 0 (degrees, joint order).
    pub fn zero_angles(&self) -> Vec<f64> {
        vec![0.0; self.joints.len()]
    }

    /// An angle vector (degrees, joint order) from `(joint name, degrees)` pairs; joints not
    /// named are 0.
    pub fn angles_by_name(&self, named: &[(&str, f64)]) -> Result<Vec<f64>, KinematicsError> {
        let mut q = self.zero_angles();
        for &(name, angle) in named {
            let j = self.joint(name).ok_or_else(|| KinematicsError::NoJoint { name: name.to_string() })?;
            q[j] = angle;
        }
        Ok(q)
    }

    /// Forward kinematics for joint angles in degrees, in joint order.
    pub fn forward(&self, angles_deg: &[f64]) -> Result<Poses, KinematicsError> {
        let mut poses = Poses { bodies: vec![Isometry3::identity(); self.bodies.len()] };
        self.forward_into(angles_deg, &mut poses)?;
        Ok(poses)
    }

    /// [`Model::forward`] into existing storage (no allocation once `poses` has the size).
    pub fn forward_into(&self, angles_deg: &[f64], poses: &mut Poses) -> Result<(), KinematicsError> {
        self.check_len(angles_deg)?;
        poses.bodies.resize(self.bodies.len(), Isometry3::identity());
        for (i, body) in self.bodies.iter().enumerate() {
            let Some(parent) = body.parent else {
                poses.bodies[i] = Isometry3::identity();
                continue;
            };
            let mut t = poses.bodies[parent] * body.offset;
            for &j in &body.joints {
                t *= self.hinge(j, angles_deg[j].to_radians());
            }
            poses.bodies[i] = t;
        }
        Ok(())
    }

    fn check_len(&self, angles: &[f64]) -> Result<(), KinematicsError> {
        if angles.len() != self.joints.len() {
            return Err(KinematicsError::AngleCount { given: angles.len(), joints: self.joints.len() });
        }
        if let Some(i) = angles.iter().position(|a| !a.is_finite()) {
            return Err(KinematicsError::AngleNotFinite { joint: i, name: self.joints[i].name.clone() });
        }
        Ok(())
    }

    /// The transform a hinge adds to its body's frame at `angle` radians.
    fn hinge(&self, j: usize, angle: f64) -> Isometry3<f64> {
        let joint = &self.joints[j];
        let r = UnitQuaternion::from_axis_angle(&joint.axis, angle - joint.reference);
        // Turning about the anchor: translate(pos) · rotate · translate(−pos).
        Isometry3::from_parts(Translation3::from(joint.pos - r * joint.pos), r)
    }

    /// The whole body's centre of mass in the root frame (the root's origin for a massless model).
    pub fn com(&self, poses: &Poses) -> Vector3<f64> {
        let mut moment = Vector3::zeros();
        let mut mass = 0.0;
        for (body, pose) in self.bodies.iter().zip(&poses.bodies) {
            moment += pose.transform_point(&body.com.into()).coords * body.mass;
            mass += body.mass;
        }
        if mass > 0.0 {
            moment / mass
        } else {
            Vector3::zeros()
        }
    }

    /// The pose of a body or, if no body has that name, a site.
    pub fn frame(&self, poses: &Poses, name: &str) -> Option<Isometry3<f64>> {
        if let Some(b) = self.body(name) {
            return Some(poses.bodies[b]);
        }
        self.site(name).map(|s| poses.bodies[self.sites[s].body] * self.sites[s].offset)
    }

    /// The point of a body's primitive geoms farthest along `down` (root frame), e.g. the
    /// lowest point of a foot for `down = −z`; `None` if the body has no such geom.
    pub fn lowest_point(&self, poses: &Poses, body: usize, down: &Vector3<f64>) -> Option<Vector3<f64>> {
        self.farthest(body, &poses.bodies[body], down)
    }

    /// The point of a body's primitive geoms farthest along `dir`, the body being at `pose`.
    fn farthest(&self, body: usize, pose: &Isometry3<f64>, dir: &Vector3<f64>) -> Option<Vector3<f64>> {
        let dir = dir.try_normalize(0.0)?;
        self.geoms
            .iter()
            .filter(|g| g.body == body)
            .map(|g| {
                let geom = pose * g.offset;
                let local = geom.rotation.inverse() * dir;
                geom.transform_point(&g.support_local(&local).into()).coords
            })
            .max_by(|a, b| a.dot(&dir).total_cmp(&b.dot(&dir)))
    }

    /// The sole of a foot body in the body's own frame: the body's orientation, placed at the
    /// lowest point of its primitive geoms along the body's −z (the centre of a flat face).
    pub fn sole_offset(&self, body: usize) -> Option<Isometry3<f64>> {
        let p = self.farthest(body, &Isometry3::identity(), &-Vector3::z())?;
        Some(Isometry3::from_parts(Translation3::from(p), UnitQuaternion::identity()))
    }

    /// The sole frame of a foot body in the root frame ([`Model::sole_offset`]).
    pub fn sole(&self, poses: &Poses, body: usize) -> Option<Isometry3<f64>> {
        self.sole_offset(body).map(|o| poses.bodies[body] * o)
    }

    /// The chain from body `base` to `tip` (a body or a site): the joints of the bodies below
    /// `base` on the way to the tip. Joints above, between the root and `base` (T1's waist),
    /// keep the angles they are given.
    pub fn chain(&self, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        let base_id = self.body(base).ok_or_else(|| KinematicsError::NoBody { name: base.to_string() })?;
        let (tip_body, tip_offset) = match (self.body(tip), self.site(tip)) {
            (Some(b), _) => (b, Isometry3::identity()),
            (None, Some(s)) => (self.sites[s].body, self.sites[s].offset),
            (None, None) => return Err(KinematicsError::NoBodyOrSite { name: tip.to_string() }),
        };
        // Bodies from the tip up to the root.
        let mut up = vec![tip_body];
        let mut at = tip_body;
        while let Some(p) = self.bodies[at].parent {
            up.push(p);
            at = p;
        }
        let Some(at) = up.iter().position(|&b| b == base_id) else {
            return Err(KinematicsError::NotBelow { tip: tip.to_string(), base: base.to_string() });
        };
        let joints: Vec<usize> = up[..at].iter().rev().flat_map(|&b| self.bodies[b].joints.iter().copied()).collect();
        if joints.is_empty() {
            return Err(KinematicsError::NoJointBetween { tip: tip.to_string(), base: base.to_string() });
        }
        // Without the root, which is the reference frame.
        up.pop();
        up.reverse();
        Ok(Chain { tip: tip_body, tip_offset, joints, path: up })
    }

    /// [`Model::chain`] to the sole of a foot body ([`Model::sole_offset`]).
    pub fn sole_chain(&self, base: &str, foot: &str) -> Result<Chain, KinematicsError> {
        let mut chain = self.chain(base, foot)?;
        let b = self.body(foot).ok_or_else(|| KinematicsError::NoBody { name: foot.to_string() })?;
        chain.tip_offset = self.sole_offset(b).ok_or_else(|| KinematicsError::NoSoleGeom { body: foot.to_string() })?;
        Ok(chain)
    }
}

/// A joint chain for inverse kinematics ([`Model::chain`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The body the tip is fixed to.
    pub tip: usize,
    /// The tip frame in that body's frame.
    pub tip_offset: Isometry3<f64>,
    /// The joints solved for, root side first (model joint indices).
    pub joints: Vec<usize>,
    /// Bodies from the root's child to the tip.
    path: Vec<usize>,
}

/// Where the tip should be, in the root frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub position: Vector3<f64>,
    /// `None`: position only.
    pub orientation: Option<UnitQuaternion<f64>>,
}

impl Target {
    pub fn pose(pose: &Isometry3<f64>) -> Target {
        Target { position: pose.translation.vector, orientation: Some(pose.rotation) }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Steps tried at most per start (accepted or not).
    pub max_iterations: usize,
    /// Converged when the position error is at most this (m) ...
    pub tolerance_m: f64,
    /// ... and the orientation error at most this (rad).
    pub tolerance_rad: f64,
    /// Metres that one radian of orientation error weighs against position error.
    pub rotation_weight: f64,
    /// The initial damping λ of the least-squares step (adapted while solving).
    pub damping: f64,
    /// Further starts from other angles when a solve stalls short of the target. Each costs
    /// up to `max_iterations` steps, so an unreachable target costs all of them: a controller
    /// that seeds every cycle with the last cycle's solution may want 0.
    pub restarts: usize,
}

impl Default for IkOptions {
    fn default() -> IkOptions {
        IkOptions { max_iterations: 60, tolerance_m: 1e-7, tolerance_rad: 1e-6, rotation_weight: 0.1, damping: 1e-3, restarts: 8 }
    }
}

/// How an inverse kinematics solve ended. The angles are written to the caller's vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkReport {
    pub converged: bool,
    /// Steps tried, over every start.
    pub iterations: usize,
    /// Remaining distance from the target position, m.
    pub position_error: f64,
    /// Remaining angle to the target orientation, rad (0 for a position-only target).
    pub rotation_error: f64,
}

/// Inverse kinematics of one chain: damped least squares on the geometric Jacobian with an
/// adaptive damping (a step that does not reduce the error is retried with more damping), the
/// joint ranges respected (a joint at its limit that a step pushes outward is held there). All
/// storage is allocated once, in [`IkSolver::new`].
pub struct IkSolver<'m> {
    model: &'m Model,
    chain: Chain,
    options: IkOptions,
    /// Every model joint in radians: the current and the trial angles.
    q: Vec<f64>,
    trial: Vec<f64>,
    /// Per chain joint: the Jacobian column, the step, whether held at a limit.
    jac: Vec<Vector6<f64>>,
    step: Vec<f64>,
    held: Vec<bool>,
}

/// The weighted error of a tip pose and its two norms.
struct Error {
    e: Vector6<f64>,
    position: f64,
    rotation: f64,
}

impl Error {
    fn cost(&self) -> f64 {
        self.e.norm_squared()
    }
}

impl<'m> IkSolver<'m> {
    pub fn new(model: &'m Model, chain: Chain, options: IkOptions) -> IkSolver<'m> {
        let n = chain.joints.len();
        IkSolver {
            model,
            chain,
            options,
            q: vec![0.0; model.joints.len()],
            trial: vec![0.0; model.joints.len()],
            jac: vec![Vector6::zeros(); n],
            step: vec![0.0; n],
            held: vec![false; n],
        }
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Solves for `target` from `seed` (degrees, every model joint; joints outside the chain
    /// keep their seed angle) and writes the angles (degrees) to `out`. When a solve from the
    /// seed stalls short of the target (a local minimum, often at a joint limit), it starts
    /// again from other angles of the chain's joints (their mid-range, then fixed pseudo-random
    /// ones: the result depends only on the arguments), up to [`IkOptions::restarts`] times, and
    /// keeps the best solution.
    pub fn solve(&mut self, target: &Target, seed_deg: &[f64], out_deg: &mut [f64]) -> Result<IkReport, KinematicsError> {
        self.model.check_len(seed_deg)?;
        if out_deg.len() != seed_deg.len() {
            return Err(KinematicsError::OutputLength { room: out_deg.len(), joints: seed_deg.len() });
        }
        if !target.position.iter().all(|v| v.is_finite()) || target.orientation.is_some_and(|r| !r.coords.iter().all(|v| v.is_finite())) {
            return Err(KinematicsError::TargetNotFinite);
        }
        let model = self.model;
        let mut rng: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut best: Option<(f64, IkReport)> = None;
        let mut iterations = 0;
        for attempt in 0..=self.options.restarts {
            for (q, &s) in self.q.iter_mut().zip(seed_deg) {
                *q = s.to_radians();
            }
            for &j in &self.chain.joints {
                let (lo, hi) = model.joints[j].range.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
                self.q[j] = match attempt {
                    0 => self.q[j].clamp(lo, hi),
                    1 => (lo + hi) / 2.0,
                    _ => {
                        // xorshift64: a fixed sequence of starting angles.
                        rng ^= rng << 13;
                        rng ^= rng >> 7;
                        rng ^= rng << 17;
                        lo + (hi - lo) * ((rng >> 11) as f64 / (1u64 << 53) as f64)
                    }
                };
            }
            let (err, used) = self.descend(target);
            iterations += used;
            let report = IkReport { converged: self.converged(&err), iterations, position_error: err.position, rotation_error: err.rotation };
            if best.is_none_or(|(cost, _)| err.cost() < cost) {
                best = Some((err.cost(), report));
                for (out, &q) in out_deg.iter_mut().zip(&self.q) {
                    *out = q.to_degrees();
                }
            }
            if report.converged {
                break;
            }
        }
        let (_, mut report) = best.expect("at least one attempt");
        report.iterations = iterations;
        Ok(report)
    }

    fn converged(&self, e: &Error) -> bool {
        e.position <= self.options.tolerance_m && e.rotation <= self.options.tolerance_rad
    }

    /// Damped least squares from the current angles: the final error and the steps tried.
    fn descend(&mut self, target: &Target) -> (Error, usize) {
        let model = self.model;
        let mut lambda = self.options.damping;
        let mut err = self.evaluate(target, false);
        let mut iterations = 0;
        while !self.converged(&err) && iterations < self.options.max_iterations {
            iterations += 1;
            // Jacobian at the current angles.
            self.evaluate(target, true);
            self.held.iter_mut().for_each(|h| *h = false);
            // Hold a joint at a limit that the step pushes outward, then solve again.
            let mut ok = true;
            for _ in 0..=self.chain.joints.len() {
                ok = self.solve_step(&err.e, lambda);
                if !ok || !self.hold_limits() {
                    break;
                }
            }
            if !ok {
                lambda *= 10.0;
                continue;
            }
            // Shorten the step so that it stops at the first limit it meets: the direction
            // stays the least-squares one, and that joint is held from the next step on.
            let mut scale: f64 = 1.0;
            for (k, &j) in self.chain.joints.iter().enumerate() {
                if let Some((lo, hi)) = model.joints[j].range {
                    let (q, s) = (self.q[j], self.step[k]);
                    if q + s > hi && s > 0.0 {
                        scale = scale.min((hi - q) / s);
                    } else if q + s < lo && s < 0.0 {
                        scale = scale.min((lo - q) / s);
                    }
                }
            }
            self.trial.copy_from_slice(&self.q);
            for (k, &j) in self.chain.joints.iter().enumerate() {
                let mut v = self.q[j] + self.step[k] * scale;
                if let Some((lo, hi)) = model.joints[j].range {
                    v = v.clamp(lo, hi);
                }
                self.trial[j] = v;
            }
            std::mem::swap(&mut self.q, &mut self.trial);
            let next = self.evaluate(target, false);
            if next.cost() < err.cost() {
                // A step that gains next to nothing: stalled in a local minimum (a target out
                // of reach), where more steps would only creep.
                let stalled = next.cost() > err.cost() * (1.0 - 1e-6);
                err = next;
                lambda = (lambda * 0.1).max(1e-12);
                if stalled {
                    break;
                }
            } else {
                std::mem::swap(&mut self.q, &mut self.trial);
                lambda *= 10.0;
                if lambda > 1e8 {
                    // No step helps: a local minimum (or an unreachable target).
                    break;
                }
            }
        }
        (err, iterations)
    }

    /// The tip's error at the current angles; with `jacobian`, also fills the Jacobian.
    fn evaluate(&mut self, target: &Target, jacobian: bool) -> Error {
        let model = self.model;
        let mut t = Isometry3::identity();
        let mut k = 0;
        // Anchors and axes of the chain joints, for the Jacobian once the tip is known.
        for &b in &self.chain.path {
            let body = &model.bodies[b];
            t *= body.offset;
            for &j in &body.joints {
                if jacobian && self.chain.joints.get(k) == Some(&j) {
                    let joint = &model.joints[j];
                    let anchor = t.transform_point(&joint.pos.into()).coords;
                    let axis = t.rotation * joint.axis.into_inner();
                    self.jac[k] = Vector6::new(anchor.x, anchor.y, anchor.z, axis.x, axis.y, axis.z);
                }
                if self.chain.joints.get(k) == Some(&j) {
                    k += 1;
                }
                t *= model.hinge(j, self.q[j]);
            }
        }
        let tip = t * self.chain.tip_offset;
        let p = tip.translation.vector;
        let w = self.options.rotation_weight;
        let dp = target.position - p;
        let dr = match target.orientation {
            Some(r) => (r * tip.rotation.inverse()).scaled_axis(),
            None => Vector3::zeros(),
        };
        if jacobian {
            let rows = if target.orientation.is_some() { w } else { 0.0 };
            for col in &mut self.jac {
                let anchor = Vector3::new(col[0], col[1], col[2]);
                let axis = Vector3::new(col[3], col[4], col[5]);
                let v = axis.cross(&(p - anchor));
                *col = Vector6::new(v.x, v.y, v.z, axis.x * rows, axis.y * rows, axis.z * rows);
            }
        }
        Error { e: Vector6::new(dp.x, dp.y, dp.z, dr.x * w, dr.y * w, dr.z * w), position: dp.norm(), rotation: dr.norm() }
    }

    /// step = Jᵀ (J Jᵀ + λ I)⁻¹ e over the joints not held; false if the system is singular.
    fn solve_step(&mut self, e: &Vector6<f64>, lambda: f64) -> bool {
        let mut a = Matrix6::identity() * lambda;
        for (col, &held) in self.jac.iter().zip(&self.held) {
            if !held {
                a += col * col.transpose();
            }
        }
        let Some(chol) = a.cholesky() else {
            return false;
        };
        let y = chol.solve(e);
        for ((s, col), &held) in self.step.iter_mut().zip(&self.jac).zip(&self.held) {
            *s = if held { 0.0 } else { col.dot(&y) };
        }
        true
    }

    /// Holds the joints at a limit that the step would push beyond it; true if any is new.
    fn hold_limits(&mut self) -> bool {
        let mut changed = false;
        for (k, &j) in self.chain.joints.iter().enumerate() {
            if self.held[k] {
                continue;
            }
            if let Some((lo, hi)) = self.model.joints[j].range {
                let q = self.q[j];
                let s = self.step[k];
                let eps = 1e-12;
                if (q <= lo + eps && s < 0.0) || (q >= hi - eps && s > 0.0) {
                    self.held[k] = true;
                    changed = true;
                }
            }
        }
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    const L1: f64 = 0.3;
    const L2: f64 = 0.25;

    /// A planar two-link leg: hip and knee pitch about +y, thigh 0.3 m, shank 0.25 m, a foot
    /// box below the ankle.
    const LEG: &str = r#"<mujoco model="two-link">
  <worldbody>
    <body name="torso" pos="0 0 1">
      <freejoint/>
      <geom type="sphere" size="0.1" mass="4"/>
      <body name="thigh">
        <joint name="hip" axis="0 1 0" range="-120 120"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03" mass="1"/>
        <body name="shank" pos="0 0 -0.3">
          <joint name="knee" axis="0 1 0" range="0 150"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.03" mass="0.5"/>
          <body name="foot" pos="0 0 -0.25">
            <site name="ankle"/>
            <geom type="box" size="0.08 0.04 0.01" pos="0.02 0 -0.02" mass="0.5"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"#;

    fn leg() -> Model {
        Model::parse(LEG).unwrap()
    }

    /// Where the ankle of the two-link leg is for hip `a` and knee `b` (radians).
    fn ankle(a: f64, b: f64) -> Vector3<f64> {
        -Vector3::new(L1 * a.sin() + L2 * (a + b).sin(), 0.0, L1 * a.cos() + L2 * (a + b).cos())
    }

    /// The analytic inverse: the hip and knee angles (radians, knee ≥ 0) that put the ankle at
    /// (x, 0, z).
    fn analytic(x: f64, z: f64) -> (f64, f64) {
        let d2 = x * x + z * z;
        let b = ((d2 - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)).clamp(-1.0, 1.0).acos();
        let a = (-x).atan2(-z) - (L2 * b.sin()).atan2(L1 + L2 * b.cos());
        (a, b)
    }

    #[test]
    fn forward_kinematics_of_the_two_link_leg_is_the_analytic_one() {
        let m = leg();
        let mut rng = Rng(7);
        for _ in 0..50 {
            let (a, b) = (rng.unit() * 200.0 - 100.0, rng.unit() * 150.0);
            let poses = m.forward(&[a, b]).unwrap();
            let got = m.frame(&poses, "ankle").unwrap().translation.vector;
            assert!((got - ankle(a.to_radians(), b.to_radians())).norm() < 1e-12);
            let foot = poses.bodies[m.body("foot").unwrap()];
            let turned = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), (a + b).to_radians());
            assert!(foot.rotation.angle_to(&turned) < 1e-12);
        }
        assert_eq!(m.forward(&[0.0]).unwrap_err().to_string(), "1 joint angles given, the model has 2 hinge joints");
        assert!(m.forward(&[f64::NAN, 0.0]).is_err());
    }

    #[test]
    fn joint_anchor_and_ref_move_the_pivot_and_the_zero() {
        let m = Model::parse(
            r#"<mujoco><worldbody><body name="r"><body name="arm" pos="1 0 0">
  <joint name="j" axis="0 0 1" pos="-1 0 0" ref="90"/>
  <site name="tip" pos="1 0 0"/>
</body></body></worldbody></mujoco>"#,
        )
        .unwrap();
        // At the ref angle the body has its written pose; 90° more swings it about (0, 0, 0).
        let at_ref = m.forward(&[90.0]).unwrap();
        assert!((m.frame(&at_ref, "tip").unwrap().translation.vector - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        let turned = m.forward(&[180.0]).unwrap();
        assert!((m.frame(&turned, "tip").unwrap().translation.vector - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
        assert!((turned.bodies[1].translation.vector - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn centre_of_mass_and_sole() {
        let m = leg();
        assert!((m.total_mass() - 6.0).abs() < 1e-12);
        let poses = m.forward(&m.zero_angles()).unwrap();
        // Torso 4 kg at 0, thigh 1 kg at −0.15, shank 0.5 at −0.425, foot 0.5 at (0.02, −0.57).
        let want = Vector3::new(0.01, 0.0, -0.15 - 0.2125 - 0.285) / 6.0;
        assert!((m.com(&poses) - want).norm() < 1e-12, "{}", m.com(&poses));
        let foot = m.body("foot").unwrap();
        let sole = m.sole(&poses, foot).unwrap().translation.vector;
        assert!((sole - Vector3::new(0.02, 0.0, -0.58)).norm() < 1e-12, "the face centre: {sole}");
        // A positive pitch turns the toes down: the front edge is lowest, at its centre.
        let tilted = m.forward(&[0.0, 20.0]).unwrap();
        let low = m.lowest_point(&tilted, foot, &-Vector3::z()).unwrap();
        let toe = tilted.bodies[foot].transform_point(&Vector3::new(0.1, 0.0, -0.03).into()).coords;
        assert!((low - toe).norm() < 1e-12, "{low} vs {toe}");
        assert!(m.lowest_point(&poses, 0, &Vector3::zeros()).is_none());
        assert_eq!(m.angles_by_name(&[("knee", 30.0)]).unwrap(), vec![0.0, 30.0]);
        assert!(m.angles_by_name(&[("elbow", 1.0)]).is_err());
    }

    #[test]
    fn ik_of_the_two_link_leg_finds_the_analytic_angles() {
        let m = leg();
        let chain = m.chain("torso", "ankle").unwrap();
        assert_eq!(chain.joints, [0, 1]);
        let mut ik = IkSolver::new(&m, chain, IkOptions::default());
        let mut rng = Rng(11);
        let mut out = [0.0; 2];
        for _ in 0..100 {
            let (a, b) = ((rng.unit() * 160.0 - 80.0).to_radians(), (5.0 + rng.unit() * 140.0).to_radians());
            let p = ankle(a, b);
            let report = ik.solve(&Target { position: p, orientation: None }, &[0.0, 30.0], &mut out).unwrap();
            assert!(report.converged, "{report:?} for {p}");
            let (wa, wb) = analytic(p.x, p.z);
            assert!((out[0].to_radians() - wa).abs() < 1e-5 && (out[1].to_radians() - wb).abs() < 1e-5, "{out:?} vs {wa} {wb}");
            assert!(report.position_error <= IkOptions::default().tolerance_m);
        }
    }

    #[test]
    fn ik_respects_limits_and_reports_unreachable_targets() {
        let m = leg();
        let mut ik = IkSolver::new(&m, m.chain("torso", "ankle").unwrap(), IkOptions::default());
        let mut out = [0.0; 2];
        // Too far: the leg stretches towards it and stops.
        let far = Vector3::new(0.0, 0.0, -1.0);
        let report = ik.solve(&Target { position: far, orientation: None }, &[10.0, 30.0], &mut out).unwrap();
        assert!(!report.converged);
        assert!((report.position_error - (1.0 - L1 - L2)).abs() < 1e-4, "{report:?}");
        assert!(report.iterations <= IkOptions::default().max_iterations * (1 + IkOptions::default().restarts));
        // Out of the plane: never reachable.
        let aside = Target { position: Vector3::new(0.1, 0.2, -0.4), orientation: None };
        let report = ik.solve(&aside, &[0.0, 30.0], &mut out).unwrap();
        assert!(!report.converged && report.position_error > 0.19, "{report:?}");
        // Reachable only with a negative knee, which its range forbids.
        let (a, b) = (0.2, -0.8);
        let report = ik.solve(&Target { position: ankle(a, b), orientation: None }, &[0.0, 30.0], &mut out).unwrap();
        assert!(out[1] >= 0.0 && out[1] <= 150.0 && out[0].abs() <= 120.0, "{out:?}");
        assert!(!report.converged || report.position_error <= IkOptions::default().tolerance_m);
        // An orientation the planar leg cannot take.
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.5);
        let report = ik.solve(&Target { position: ankle(0.1, 0.5), orientation: Some(tilt) }, &[0.0, 30.0], &mut out).unwrap();
        assert!(!report.converged && report.rotation_error > 0.3, "{report:?}");
        // Bad input is an error, not a panic.
        assert!(ik.solve(&aside, &[0.0], &mut out).is_err());
        assert!(ik.solve(&Target { position: Vector3::new(f64::NAN, 0.0, 0.0), orientation: None }, &[0.0, 0.0], &mut out).is_err());
        assert!(ik.solve(&aside, &[0.0, 0.0], &mut [0.0; 3]).is_err());
    }

    #[test]
    fn chains_take_the_joints_below_their_base() {
        let m = leg();
        assert_eq!(m.chain("thigh", "foot").unwrap().joints, [1]);
        assert_eq!(m.sole_chain("torso", "foot").unwrap().tip_offset.translation.vector, Vector3::new(0.02, 0.0, -0.03));
        assert_eq!(m.chain("shank", "foot").unwrap_err().to_string(), "no joint moves `foot` relative to `shank`");
        assert_eq!(m.chain("foot", "thigh").unwrap_err(), KinematicsError::NotBelow { tip: "thigh".into(), base: "foot".into() });
        assert_eq!(m.chain("foot", "thigh").unwrap_err().to_string(), "`thigh` is not below `foot`");
        assert_eq!(m.chain("torso", "toe").unwrap_err().to_string(), "the model has no body or site `toe`");
        assert!(m.sole_chain("torso", "ankle").is_err(), "a site is no foot body");
    }
}
