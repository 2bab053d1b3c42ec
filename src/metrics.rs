//! The measures of a run (seed Appendix B and §7.7): average velocity (eq. B.1), torso average
//! oscillation (eq. B.2, B.3), falls (eq. 7.37) and joint tracking error. Each is fed one cycle
//! at a time and allocates nothing.

use crate::robot::Axis;

/// Average velocity (eq. B.1): the torso's displacement from where the behavior started over the
/// time since then, split into forward and lateral components in the robot's initial heading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AverageVelocity {
    start: Option<([f64; 3], f64, f64)>,
    last: Option<([f64; 3], f64)>,
}

impl AverageVelocity {
    /// A torso position (m) at time `t` (s), and its heading (yaw, rad) the first time.
    pub fn add(&mut self, pos: [f64; 3], yaw: f64, t: f64) {
        if !(pos.iter().all(|v| v.is_finite()) && t.is_finite()) {
            return;
        }
        if self.start.is_none() && yaw.is_finite() {
            self.start = Some((pos, yaw, t));
        }
        self.last = Some((pos, t));
    }

    /// `(forward, lateral)` in m/s (lateral positive to the robot's left), once time has passed.
    pub fn value(&self) -> Option<(f64, f64)> {
        let ((p0, yaw, t0), (p1, t1)) = (self.start?, self.last?);
        let dt = t1 - t0;
        if dt <= 0.0 {
            return None;
        }
        let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
        let (s, c) = yaw.sin_cos();
        Some(((c * dx + s * dy) / dt, (-s * dx + c * dy) / dt))
    }

    /// Distance over ground from the start, m.
    pub fn distance(&self) -> Option<f64> {
        let ((p0, _, _), (p1, _)) = (self.start?, self.last?);
        Some((p1[0] - p0[0]).hypot(p1[1] - p0[1]))
    }
}

/// Torso average oscillation (eq. B.2, B.3): the root of the summed variances of the three
/// gyroscope axes over the run, in the gyroscope's unit (deg/s on both servers). Welford's
/// running mean and variance, so a long run loses no precision.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Oscillation {
    n: u64,
    mean: [f64; 3],
    m2: [f64; 3],
}

impl Oscillation {
    pub fn add(&mut self, gyro: [f64; 3]) {
        if !gyro.iter().all(|v| v.is_finite()) {
            return;
        }
        self.n += 1;
        let n = self.n as f64;
        for ((&x, mean), m2) in gyro.iter().zip(&mut self.mean).zip(&mut self.m2) {
            let d = x - *mean;
            *mean += d / n;
            *m2 += d * (x - *mean);
        }
    }

    /// θ̄ of eq. B.2, or `None` before the first reading.
    pub fn value(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.m2.iter().sum::<f64>() / self.n as f64).sqrt())
    }
}

/// Which way a fallen robot lies (eq. 7.37); in JSON by its [`Fall::short`] name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fall {
    Face,
    Back,
    /// On its side: the thesis's rule names only face and back.
    Side,
}

impl Fall {
    /// One word, as in JSON output: `face`, `back`, `side`.
    pub fn short(self) -> &'static str {
        match self {
            Fall::Face => "face",
            Fall::Back => "back",
            Fall::Side => "side",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Fall::Face => "on its face",
            Fall::Back => "on its back",
            Fall::Side => "on its side",
        }
    }
}

/// Fall detection. With ground truth (rcssservermj) it is eq. 7.37 — height below a threshold,
/// and the direction by the sign of the torso's up axis along its forward axis — with the
/// thesis's 0.15 m for the NAO scaled to the robot's standing torso height (0.15 m is 43 % of
/// the NAO's): fallen below 43 % of the height at the start. Without ground truth (SimSpark)
/// the accelerometer stands in: fallen when gravity's component along the torso's up axis stays
/// under half of g (the torso tilted beyond 60°) for 10 cycles in a row, from the first of them.
/// That time is an estimate ([`FallDetector::estimated`]): on SimSpark it came 0.12–0.28 s after
/// the torso's height fell below 0.2 m, measured from the monitor's ground truth when the fall
/// time was the streak's last cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FallDetector {
    /// The torso's forward axis in its own frame (`Robot::torso_forward`).
    forward: [f64; 3],
    standing: Option<f64>,
    tilted_cycles: u32,
    /// When the current streak of tilted cycles began.
    tilted_since: f64,
    fell: Option<(f64, Fall)>,
    estimated: bool,
}

/// The share of the standing torso height below which a robot has fallen.
pub const FALL_HEIGHT_RATIO: f64 = 0.15 / 0.35;
/// Cycles the accelerometer must say "tilted" before the robot counts as fallen.
pub const TILT_CYCLES: u32 = 10;
const G: f64 = 9.81;

/// `q` (w, x, y, z) applied to the vector `v`.
pub fn rotate([w, x, y, z]: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    // v + 2w(u × v) + 2u × (u × v), u = (x, y, z).
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [v[0] + w * t[0] + ut[0], v[1] + w * t[1] + ut[1], v[2] + w * t[2] + ut[2]]
}

/// The heading (rad, counter-clockwise from world +x) of a torso oriented `q` whose forward axis
/// is `forward` in its own frame.
pub fn heading(q: [f64; 4], forward: Axis) -> f64 {
    let f = rotate(q, forward.unit());
    f[1].atan2(f[0])
}

/// An angle difference (rad) wrapped into [−π, π): how far a heading turned between two
/// readings, across ±π.
pub fn wrapped(d: f64) -> f64 {
    (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl FallDetector {
    /// A detector for a torso whose forward axis is `forward`.
    pub fn new(forward: Axis) -> FallDetector {
        FallDetector { forward: forward.unit(), standing: None, tilted_cycles: 0, tilted_since: 0.0, fell: None, estimated: false }
    }

    /// A detector that knows the standing torso height (m) instead of taking the first pose's.
    pub fn with_standing(forward: Axis, height: f64) -> FallDetector {
        FallDetector { standing: (height.is_finite() && height > 0.0).then_some(height), ..FallDetector::new(forward) }
    }

    /// The torso axis to its left: up × forward.
    fn left(&self) -> [f64; 3] {
        let f = self.forward;
        [-f[1], f[0], 0.0]
    }

    /// Ground truth: torso height (m) and orientation (w, x, y, z) at time `t`.
    pub fn add_pose(&mut self, height: f64, quat: [f64; 4], t: f64) {
        if self.fell.is_some() || !height.is_finite() || !quat.iter().all(|v| v.is_finite()) {
            return;
        }
        let standing = *self.standing.get_or_insert(height);
        if height < FALL_HEIGHT_RATIO * standing {
            // The torso's up axis (its local z) in world coordinates, and its forward axis.
            let up = rotate(quat, [0.0, 0.0, 1.0]);
            let forward = rotate(quat, self.forward);
            // N·forward > 0: the ground's normal points along the torso's front, so it lies on its
            // back; < 0 on its face (eq. 7.37's N_x in the torso frame).
            let n_forward = forward[2];
            let kind = if n_forward.abs() < 0.5 && up[2].abs() < 0.5 {
                Fall::Side
            } else if n_forward > 0.0 {
                Fall::Back
            } else {
                Fall::Face
            };
            self.fell = Some((t, kind));
        }
    }

    /// No ground truth: the accelerometer (m/s², torso frame, about +g on z when upright).
    pub fn add_acc(&mut self, acc: [f64; 3], t: f64) {
        if self.fell.is_some() || !acc.iter().all(|v| v.is_finite()) {
            return;
        }
        if acc[2] < 0.5 * G {
            if self.tilted_cycles == 0 {
                self.tilted_since = t;
            }
            self.tilted_cycles += 1;
        } else {
            self.tilted_cycles = 0;
        }
        if self.tilted_cycles >= TILT_CYCLES {
            // Lying on its back the torso's forward axis points up, so the reaction to gravity
            // reads +g along it; on its face −g; on its side it reads along the lateral axis.
            let (forward, lateral) = (dot(acc, self.forward), dot(acc, self.left()));
            let kind = if forward.abs() < lateral.abs() {
                Fall::Side
            } else if forward > 0.0 {
                Fall::Back
            } else {
                Fall::Face
            };
            self.fell = Some((self.tilted_since, kind));
            self.estimated = true;
        }
    }

    /// When and how the robot fell, if it did.
    pub fn fell(&self) -> Option<(f64, Fall)> {
        self.fell
    }

    /// Whether the fall was judged from the accelerometer (an estimate of its time) rather than
    /// from ground truth.
    pub fn estimated(&self) -> bool {
        self.estimated
    }
}

/// Behavior time (s) before which the tracking error is not counted: the start-up jump from the
/// spawn pose (all joints at 0) to the behavior's first targets is not a tracking error.
pub const TRACKING_SETTLE: f64 = 0.5;

/// The difference between a joint's target and its measured angle over the active cycles of a
/// run from [`TRACKING_SETTLE`] on: its root mean square, and the worst cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingError {
    worst: Option<(f64, usize, f64)>,
    sum_sq: f64,
    n: u64,
}

impl TrackingError {
    /// Joint `joint`'s target and measured angle (°) at time `t`.
    pub fn add(&mut self, joint: usize, target: f64, actual: f64, t: f64) {
        if t < TRACKING_SETTLE - 1e-9 {
            return;
        }
        let e = (target - actual).abs();
        if !e.is_finite() {
            return;
        }
        self.sum_sq += e * e;
        self.n += 1;
        if self.worst.is_none_or(|(w, _, _)| e > w) {
            self.worst = Some((e, joint, t));
        }
    }

    /// `(error °, joint id, time s)` of the worst cycle.
    pub fn worst(&self) -> Option<(f64, usize, f64)> {
        self.worst
    }

    /// The root mean square error (°) over every counted joint and cycle.
    pub fn rms(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sum_sq / self.n as f64).sqrt())
    }
}

/// How closely the joints followed their targets, judged by the RMS tracking error (°): a word
/// for the summary, and what to look at when it is not close.
pub fn tracking_judgment(rms: f64) -> (&'static str, &'static str) {
    if rms < TRACKING_CLOSE {
        ("close", "")
    } else if rms < TRACKING_LOOSE {
        ("fair", "the joints follow with some lag")
    } else {
        ("loose", "the joints lag their targets: targets that move faster than a joint turns (mdlc check warns of them), or gains too low for the load")
    }
}

/// RMS tracking errors (°) below which the joints follow closely, and from which loosely: a
/// stand on either server tracks within 1°, the shipped walks within 2–4°, a kick's swing
/// 8° (measured with `mdlc run`).
pub const TRACKING_CLOSE: f64 = 2.0;
pub const TRACKING_LOOSE: f64 = 6.0;

/// What one behavior of a run did (`mdlc run A B`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Part {
    /// Which behavior, in the order they run (`vm::Commands::stage`).
    pub stage: usize,
    /// When it ran, s.
    pub from: f64,
    pub to: f64,
    /// How far the torso went over the ground, m: forward and to the left in the heading it had
    /// when the behavior started.
    pub moved: Option<[f64; 2]>,
    /// How far the ball went, m (over the ground).
    pub ball: Option<f64>,
}

/// A torso pose at a time: (s, position m, orientation w x y z).
pub type TimedPose = (f64, [f64; 3], [f64; 4]);

/// The parts of a run: `starts` gives each behavior's stage and first time, in order, and `end`
/// the run's last; `poses` and `balls` (the ball's position, m) are samples in time order. A
/// part ends where the next one starts; the last one at `end`, but the ball is followed to its
/// last sample, as it rolls on after a kick.
pub fn parts(starts: &[(usize, f64)], end: f64, poses: &[TimedPose], balls: &[(f64, [f64; 3])], forward: Axis) -> Vec<Part> {
    let from = |t: f64| poses.iter().find(|p| p.0 >= t - 1e-9).or(poses.last());
    let until = |t: f64| poses.iter().rev().find(|p| p.0 <= t + 1e-9).or(poses.first());
    let ball = |t: f64| balls.iter().find(|b| b.0 >= t - 1e-9).or(balls.last()).map(|b| b.1);
    starts
        .iter()
        .enumerate()
        .map(|(k, &(stage, t0))| {
            let next = starts.get(k + 1).map(|s| s.1);
            let t1 = next.unwrap_or(end);
            let moved = from(t0).zip(next.map_or_else(|| until(end), from)).map(|(a, b)| {
                let (dx, dy) = (b.1[0] - a.1[0], b.1[1] - a.1[1]);
                let (s, c) = heading(a.2, forward).sin_cos();
                [c * dx + s * dy, -s * dx + c * dy]
            });
            let ball_end = match next {
                Some(t) => ball(t),
                None => balls.last().map(|b| b.1),
            };
            let ball = ball(t0).zip(ball_end).map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]));
            Part { stage, from: t0, to: t1, moved, ball }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_average_velocity_is_displacement_over_time_in_the_initial_heading() {
        let mut v = AverageVelocity::default();
        // Facing −y (yaw −90°, the rcssservermj spawn), +x is on the robot's left: 0.3 m towards
        // −y and 0.1 m towards +x in 2 s is 0.15 m/s forward and 0.05 m/s to the left.
        v.add([1.0, 21.0, 0.6], -std::f64::consts::FRAC_PI_2, 10.0);
        v.add([1.1, 20.7, 0.6], f64::NAN, 12.0);
        let (fwd, lat) = v.value().unwrap();
        assert!((fwd - 0.15).abs() < 1e-12, "{fwd}");
        assert!((lat - 0.05).abs() < 1e-12, "{lat}");
        assert!((v.distance().unwrap() - 0.1f64.hypot(0.3)).abs() < 1e-12);
        assert_eq!(AverageVelocity::default().value(), None);
    }

    #[test]
    fn the_oscillation_is_the_root_of_the_summed_gyro_variances() {
        let mut o = Oscillation::default();
        assert_eq!(o.value(), None);
        // x alternates ±3 (variance 9), y is constant (0), z is 0, 4 (variance 4): θ̄ = √13.
        for g in [[3.0, 5.0, 0.0], [-3.0, 5.0, 4.0]].iter().cycle().take(100) {
            o.add(*g);
        }
        assert!((o.value().unwrap() - 13f64.sqrt()).abs() < 1e-12);
        o.add([f64::NAN, 0.0, 0.0]);
        assert!((o.value().unwrap() - 13f64.sqrt()).abs() < 1e-12, "a NaN reading is skipped");
    }

    #[test]
    fn a_fall_is_a_low_torso_and_its_direction_is_the_torso_tilt() {
        let upright = [1.0, 0.0, 0.0, 0.0];
        // Pitched forward by 90° about y (nose down): on its face.
        let h = std::f64::consts::FRAC_PI_4;
        let face = [h.cos(), 0.0, h.sin(), 0.0];
        let back = [h.cos(), 0.0, -h.sin(), 0.0];
        let mut d = FallDetector::new(Axis::PlusX);
        d.add_pose(0.65, upright, 0.0);
        d.add_pose(0.40, face, 1.0);
        assert_eq!(d.fell(), None, "0.40 m is above 43 % of 0.65 m");
        d.add_pose(0.12, face, 2.0);
        assert_eq!(d.fell(), Some((2.0, Fall::Face)));
        d.add_pose(0.12, back, 3.0);
        assert_eq!(d.fell(), Some((2.0, Fall::Face)), "the first fall is kept");
        let mut d = FallDetector::new(Axis::PlusX);
        d.add_pose(0.65, upright, 0.0);
        d.add_pose(0.1, back, 1.0);
        assert_eq!(d.fell(), Some((1.0, Fall::Back)));
        assert!(!d.estimated(), "ground truth");
    }

    #[test]
    fn without_ground_truth_the_accelerometer_must_say_tilted_for_ten_cycles() {
        let mut d = FallDetector::new(Axis::PlusX);
        for i in 0..9 {
            d.add_acc([-9.8, 0.0, 0.5], f64::from(i) * 0.02);
        }
        d.add_acc([0.0, 0.0, 9.8], 0.18);
        assert_eq!(d.fell(), None, "a jolt is not a fall");
        for i in 0..10 {
            d.add_acc([-9.8, 0.0, 0.5], 1.0 + f64::from(i) * 0.02);
        }
        // Fallen since the streak's first cycle, not its tenth; and said to be an estimate.
        assert_eq!(d.fell(), Some((1.0, Fall::Face)));
        assert!(d.estimated());
    }

    /// Whether a robot lying as `acc` says, read for ten cycles, fell on its face, back or side.
    fn lying(forward: Axis, acc: [f64; 3]) -> Option<Fall> {
        let mut d = FallDetector::new(forward);
        for i in 0..10 {
            d.add_acc(acc, f64::from(i) * 0.02);
        }
        d.fell().map(|f| f.1)
    }

    #[test]
    fn each_robot_falls_along_its_own_forward_axis() {
        let axis = |name: &str| crate::robot::Robot::builtin(name).expect("built in").torso_forward;
        // The NAO's torso frame on SimSpark is x right, y forward: lying face down it read
        // acc.y = −9.5 (measured), which the x-forward reading took for a fall on its side.
        assert_eq!(axis("nao"), Axis::PlusY);
        assert_eq!(axis("nao3"), Axis::PlusY, "the hetero types keep the base's frame");
        assert_eq!(lying(axis("nao"), [0.4, -9.5, 1.0]), Some(Fall::Face));
        assert_eq!(lying(axis("nao"), [-0.3, 9.5, 1.0]), Some(Fall::Back));
        assert_eq!(lying(axis("nao"), [9.5, 0.4, 1.0]), Some(Fall::Side));
        // The T1 and K1: x forward, y left.
        for robot in ["t1", "k1"] {
            assert_eq!(axis(robot), Axis::PlusX);
            assert_eq!(lying(axis(robot), [-9.5, 0.4, 1.0]), Some(Fall::Face), "{robot}");
            assert_eq!(lying(axis(robot), [9.5, -0.3, 1.0]), Some(Fall::Back), "{robot}");
            assert_eq!(lying(axis(robot), [0.4, 9.5, 1.0]), Some(Fall::Side), "{robot}");
        }
    }

    #[test]
    fn ground_truth_falls_are_judged_along_the_robots_forward_axis() {
        let h = std::f64::consts::FRAC_PI_4;
        // Turned 90° about x: a y-forward torso then faces down (face) or up (back), while an
        // x-forward torso lies on its side either way.
        let about_x = |s: f64| [h.cos(), s * h.sin(), 0.0, 0.0];
        let fell = |forward: Axis, q: [f64; 4]| {
            let mut d = FallDetector::new(forward);
            d.add_pose(0.5, [1.0, 0.0, 0.0, 0.0], 0.0);
            d.add_pose(0.1, q, 1.0);
            d.fell().map(|f| f.1)
        };
        assert_eq!(fell(Axis::PlusY, about_x(-1.0)), Some(Fall::Face));
        assert_eq!(fell(Axis::PlusY, about_x(1.0)), Some(Fall::Back));
        assert_eq!(fell(Axis::PlusX, about_x(-1.0)), Some(Fall::Side));
        assert_eq!(fell(Axis::MinusY, about_x(-1.0)), Some(Fall::Back));
    }

    #[test]
    fn the_tracking_error_keeps_the_worst_cycle_and_the_rms_after_the_start() {
        let mut e = TrackingError::default();
        e.add(2, 0.0, 80.0, 0.0);
        e.add(2, 0.0, 40.0, 0.48);
        assert_eq!((e.worst(), e.rms()), (None, None), "the first 0.5 s is the start-up jump");
        e.add(3, 10.0, 7.0, 0.5);
        e.add(4, -20.0, -10.0, 0.52);
        e.add(5, 1.0, f64::NAN, 0.54);
        e.add(3, 10.0, 10.0, 0.56);
        assert_eq!(e.worst(), Some((10.0, 4, 0.52)));
        // (9 + 100 + 0) / 3
        assert!((e.rms().unwrap() - (109f64 / 3.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn each_part_of_a_run_says_how_far_the_torso_and_the_ball_went_in_its_own_start_heading() {
        // Facing +y (yaw 90°): a walk of 1 m towards +y is 1 m forward; then, turned to face
        // +x (yaw 0), a kick that moves the torso 0.1 m towards −y (to its right) and the ball
        // 2 m, which rolls on after the run's last cycle.
        let q = |yaw: f64| [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()];
        let fwd = Axis::PlusX;
        let poses = [
            (0.0, [0.0, 0.0, 0.3], q(std::f64::consts::FRAC_PI_2)),
            (2.0, [0.0, 1.0, 0.3], q(0.0)),
            (3.0, [0.0, 0.9, 0.3], q(0.0)),
            (4.0, [5.0, 5.0, 0.3], q(0.0)),
        ];
        let balls = [(0.0, [0.2, 1.0, 0.04]), (2.5, [0.2, 1.0, 0.04]), (3.5, [2.2, 1.0, 0.04])];
        let p = parts(&[(0, 0.0), (1, 2.0)], 3.0, &poses, &balls, fwd);
        assert_eq!(p.len(), 2);
        let [f, l] = p[0].moved.unwrap();
        assert!((f - 1.0).abs() < 1e-12 && l.abs() < 1e-12, "{f} {l}");
        assert_eq!((p[0].from, p[0].to, p[0].ball), (0.0, 2.0, Some(0.0)));
        let [f, l] = p[1].moved.unwrap();
        assert!(f.abs() < 1e-12 && (l + 0.1).abs() < 1e-12, "{f} {l}");
        assert_eq!((p[1].to, p[1].ball), (3.0, Some(2.0)));
        // Without samples there is nothing to say.
        assert_eq!(parts(&[(0, 0.0)], 1.0, &[], &[], fwd)[0], Part { stage: 0, from: 0.0, to: 1.0, moved: None, ball: None });
    }

    #[test]
    fn the_tracking_judgment_grows_with_the_error() {
        assert_eq!(tracking_judgment(0.8).0, "close");
        assert_eq!(tracking_judgment(3.0).0, "fair");
        let (word, why) = tracking_judgment(8.17);
        assert!(word == "loose" && why.contains("mdlc check"));
    }
}
