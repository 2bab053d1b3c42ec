//! The measures of `mdlc eval` (thesis §7.9, Appendix B): what one run of a behavior achieved,
//! computed from its ground truth, and mean ± sd over runs. Pure functions of recorded samples,
//! so that they are tested without a server; docs/eval.md states every equation, window and
//! threshold.

use crate::metrics::{self, Fall, FallDetector, Oscillation};
use crate::net::trainer::RobotId;
use crate::robot::kinematics::Poses;
use crate::robot::mjcf::Model;
use crate::robot::{Axis, Robot};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// What is measured (named on the command line and in reports by [`Metric::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Average forward velocity (eq. B.1) once the gait is stable, m/s.
    #[value(help = "forward velocity (eq. B.1), m/s")]
    Walk,
    /// Average lateral velocity (eq. B.1), m/s, positive to the robot's left.
    #[value(help = "lateral velocity (eq. B.1), m/s, positive to the robot's left")]
    Side,
    /// Average angular velocity about the vertical, deg/s, positive counter-clockwise (left).
    #[value(help = "angular velocity, deg/s, positive counter-clockwise")]
    Turn,
    /// Distance the ball travelled from where it was placed to where it stopped, m.
    #[value(help = "distance the ball travels from the foot to where it stops, m")]
    Kick,
    /// Time from the start of the behavior to the fall (eq. 7.37), s.
    #[value(help = "time to fall (eq. 7.37), s")]
    Catch,
    /// Time from the start of the behavior, lying, to standing, s.
    #[value(help = "time from lying to standing, s")]
    Getup,
    /// The thesis's walking fitness (eq. 7.1, minimised): the distance to a ball placed ahead
    /// (m) plus the torso average oscillation (eq. B.2) in rad/s, both until the robot is
    /// within [`FITNESS_HALT`] of the ball (then the distance is that).
    #[value(help = "the thesis's eq. 7.1, lower is better: distance to a ball ahead plus the torso oscillation")]
    Fitness,
}

/// Where the ball waits for the fitness, m ahead of the robot's start (eq. 7.1 wants it "far
/// enough": a 0.47 m/s walk reaches it in about 8 s of a 12 s run).
pub const FITNESS_BALL: f64 = 4.0;
/// The fitness run halts this near the ball (m, torso centre to ball centre; eq. 7.1).
pub const FITNESS_HALT: f64 = 0.2;

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::Walk => "walk",
            Metric::Side => "side",
            Metric::Turn => "turn",
            Metric::Kick => "kick",
            Metric::Catch => "catch",
            Metric::Getup => "getup",
            Metric::Fitness => "fitness",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Metric::Walk | Metric::Side => "m/s",
            Metric::Turn => "deg/s",
            Metric::Kick | Metric::Fitness => "m",
            Metric::Catch | Metric::Getup => "s",
        }
    }

    /// The digits a value is printed with (mm/s, 0.1 deg/s, cm, cs).
    pub fn digits(self) -> usize {
        match self {
            Metric::Walk | Metric::Side | Metric::Fitness => 3,
            Metric::Turn => 1,
            Metric::Kick | Metric::Catch | Metric::Getup => 2,
        }
    }

    /// Whether more of it is better: a velocity, a distance, a time to fall; a time to stand and
    /// the thesis's fitness are better low.
    pub fn higher_is_better(self) -> bool {
        !matches!(self, Metric::Getup | Metric::Fitness)
    }

    /// Every metric, in the order of the docs.
    pub const ALL: [Metric; 7] = [Metric::Walk, Metric::Side, Metric::Turn, Metric::Kick, Metric::Catch, Metric::Getup, Metric::Fitness];

    /// The metric named `name` ([`Metric::name`]).
    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// What the value is, for a reader.
    pub fn what(self) -> &'static str {
        match self {
            Metric::Walk => "forward velocity",
            Metric::Side => "lateral velocity",
            Metric::Turn => "angular velocity",
            Metric::Kick => "ball distance",
            Metric::Catch => "time to fall",
            Metric::Getup => "time to stand",
            Metric::Fitness => "distance to the ball + oscillation (eq. 7.1)",
        }
    }

    /// How long a run lasts when `--duration` is not given, s of behavior time: the thesis's
    /// gait runs (velocity from 2 s to 12 s), long enough for a kicked ball to stop, for a
    /// catch to fall and for a get-up to stand.
    pub fn default_duration(self) -> f64 {
        match self {
            Metric::Walk | Metric::Side | Metric::Turn | Metric::Fitness => 12.0,
            Metric::Kick => 8.0,
            Metric::Catch => 5.0,
            Metric::Getup => 15.0,
        }
    }

    /// Gaits are measured from this time after the main behavior started (s): their first
    /// steps from the standing start are not their stable gait.
    pub fn default_stable_from(self) -> f64 {
        match self {
            Metric::Walk | Metric::Side | Metric::Turn => 2.0,
            _ => 0.0,
        }
    }
}

/// A torso pose from ground truth: position (m, world) and orientation (w, x, y, z) of the frame
/// its forward axis is given in (`Robot::torso_forward`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub pos: [f64; 3],
    pub quat: [f64; 4],
}

/// One cycle of a run, as recorded: what is known then.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time since the episode started, s.
    pub t: f64,
    pub torso: Option<Pose>,
    /// The whole body's centre of mass, world, m (from the joint angles and the torso pose).
    pub com: Option<[f64; 3]>,
    /// Torso angular velocity, deg/s.
    pub gyro: Option<[f64; 3]>,
    /// The ball's world position, m.
    pub ball: Option<[f64; 3]>,
    /// When `torso` was true, s since the episode started, where it is not `t`: a monitor's
    /// frames come in bursts (SimSpark's Nagle batching), so its poses are timed by their frame
    /// count (one frame every 0.04 s of simulation).
    pub torso_t: Option<f64>,
}

impl Sample {
    /// When `torso` was true, s since the episode started.
    pub fn pose_time(&self) -> f64 {
        self.torso_t.unwrap_or(self.t)
    }
}

/// A run as recorded, and what the measures need to know of the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Episode {
    pub samples: Vec<Sample>,
    /// When the main behavior started (after `--prep`), s.
    pub main_start: f64,
    pub forward: Axis,
    /// Torso height standing in the zero pose (m): the fall and stand thresholds scale with it.
    pub standing_height: f64,
}

/// A torso that stands: at least this share of the standing height (a crouched walking stance
/// counts: FCP's NAO get-up ends at 79 % of it, measured; kneeling upright, about 50 %, does
/// not)…
pub const STAND_HEIGHT_RATIO: f64 = 0.70;
/// …and tilted at most this much from upright (deg)…
pub const STAND_TILT_DEG: f64 = 15.0;
/// …for this long (s).
pub const STAND_HOLD_S: f64 = 0.5;
/// A ball that moves less than this over [`BALL_REST_S`] is at rest (m/s).
pub const BALL_REST_SPEED: f64 = 0.02;
pub const BALL_REST_S: f64 = 0.5;

/// A torso that moves more than [`JUMP_TORSO_M`] between two ground-truth samples, faster than
/// this, was moved by the server (SimSpark's referee), not by its legs: a falling NAO's torso
/// stays under 3 m/s (m/s).
pub const JUMP_TORSO_SPEED: f64 = 6.0;
pub const JUMP_TORSO_M: f64 = 0.3;
/// The same for the ball: a kick sends it at under 10 m/s; a referee's drop moves it metres at
/// once (m/s, m).
pub const JUMP_BALL_SPEED: f64 = 25.0;
pub const JUMP_BALL_M: f64 = 1.0;

/// What one run achieved.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    /// Why the run was not measured: the server moved the robot or the ball by itself
    /// ([`jump`]), or changed the play mode. A refused run has no value and no fall.
    pub refused: Option<String>,
    /// The metric's value; `None` with `note` saying why (no fall in a catch, never stood up…).
    pub value: Option<f64>,
    pub note: Option<String>,
    /// The measuring window, s since the episode started.
    pub window: (f64, f64),
    /// Average velocity over the window (eq. B.1), split along the heading the robot had when
    /// the main behavior started, standing still (a gait's heading swings with every step, so
    /// the heading at the window's start depends on the phase of the step), m/s.
    pub forward: Option<f64>,
    pub lateral: Option<f64>,
    /// Change of heading over the window per second, deg/s (a walk's curving; a turn's value).
    pub drift: Option<f64>,
    /// Torso average oscillation over the main behavior (eq. B.2), deg/s.
    pub oscillation: Option<f64>,
    /// When and how the robot fell (for a get-up: after it stood).
    pub fell: Option<(f64, Fall)>,
    /// A get-up that never stood: how near it came, from 0 (lying) to 1 (standing): the most,
    /// over the main behavior, of the torso's height as a share of standing height
    /// ([`STAND_HEIGHT_RATIO`] of it counts as 1) times how upright it was (the cosine of its
    /// tilt, 0 from horizontal on). What a search climbs where no candidate stands yet.
    pub progress: Option<f64>,
}

/// The orientation (w, x, y, z) of a torso whose forward, left and up axes point along the
/// given world directions, in the frame whose forward axis is `forward` (a SimSpark NAO's frame
/// has x right, y forward: `Axis::PlusY`).
pub fn quat_from_axes(f: [f64; 3], l: [f64; 3], u: [f64; 3], forward: Axis) -> [f64; 4] {
    let neg = |v: [f64; 3]| v.map(|c| -c);
    // The frame's x and y axes in world terms (z is up).
    let (x, y) = match forward {
        Axis::PlusX => (f, l),
        Axis::MinusX => (neg(f), neg(l)),
        Axis::PlusY => (neg(l), f),
        Axis::MinusY => (l, neg(f)),
    };
    let r = nalgebra::Matrix3::new(x[0], y[0], u[0], x[1], y[1], u[1], x[2], y[2], u[2]);
    let q = nalgebra::UnitQuaternion::from_matrix(&r);
    [q.w, q.i, q.j, q.k]
}

/// The whole body's centre of mass in the world, from the robot's MJCF model, its joint angles
/// and the torso's ground-truth pose (nalgebra forward kinematics, `robot::kinematics`).
pub struct Body {
    model: Model,
    /// Per robot joint id, the model's joint.
    joints: Vec<Option<usize>>,
    angles: Vec<f64>,
    poses: Poses,
    /// The model's root frame (x forward) in the frame the torso's orientation is given in.
    turn: UnitQuaternion<f64>,
}

impl Body {
    /// The body of `robot`, if one of its servers carries an MJCF model mdlc can read: a
    /// built-in one, or a model directory's `robot.xml`.
    pub fn of(robot: &Robot) -> Option<Body> {
        let model = robot.kinematic_model()?;
        let joints = robot.joints.iter().map(|j| j.in_model(&model)).collect();
        let turn = robot.torso_forward.model_turn();
        let (angles, poses) = (model.zero_angles(), model.forward(&model.zero_angles()).ok()?);
        Some(Body { model, joints, angles, poses, turn })
    }

    /// The centre of mass (world, m) for joint angles by robot joint id (degrees).
    pub fn com(&mut self, joints_deg: &[f64], torso: &Pose) -> Option<[f64; 3]> {
        for (&m, &a) in self.joints.iter().zip(joints_deg) {
            if let Some(m) = m {
                self.angles[m] = a;
            }
        }
        self.model.forward_into(&self.angles, &mut self.poses).ok()?;
        let local = self.model.com(&self.poses);
        let [w, x, y, z] = torso.quat;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)) * self.turn;
        let c = Vector3::from(torso.pos) + q * local;
        c.iter().all(|v| v.is_finite()).then(|| [c.x, c.y, c.z])
    }
}

/// The worst of a plan's runs by their outcomes, in order: one that fell (but for a catch,
/// which measures the fall), then one without a value, then the worst value; refused runs are
/// not counted. `None` when every run was refused.
pub fn worst<'a>(metric: Metric, outcomes: impl Iterator<Item = &'a Outcome>) -> Option<usize> {
    let badness = |o: &Outcome| {
        let fell = o.fell.is_some() && metric != Metric::Catch;
        let value = o.value.map_or(f64::INFINITY, |v| if metric.higher_is_better() { -v } else { v });
        (fell, o.value.is_none(), value)
    };
    outcomes
        .enumerate()
        .filter(|(_, o)| o.refused.is_none())
        .max_by(|(_, a), (_, b)| {
            let (a, b) = (badness(a), badness(b));
            (a.0, a.1).cmp(&(b.0, b.1)).then(a.2.total_cmp(&b.2))
        })
        .map(|(k, _)| k)
}

/// The torso's tilt from upright, degrees.
pub fn tilt(quat: [f64; 4]) -> f64 {
    let up = metrics::rotate(quat, [0.0, 0.0, 1.0]);
    up[2].clamp(-1.0, 1.0).acos().to_degrees()
}

/// Where the ground truth jumps: the torso or the ball moved between two consecutive samples
/// further and faster than anything on the field moves by itself ([`JUMP_TORSO_SPEED`],
/// [`JUMP_BALL_SPEED`]). Says what moved, where and when.
pub fn jump(run: &Episode) -> Option<String> {
    let mut torso: Option<(f64, [f64; 3])> = None;
    let mut ball: Option<(f64, [f64; 3])> = None;
    let far = |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt();
    for s in &run.samples {
        if let Some(p) = s.torso {
            let now = (s.pose_time(), p.pos);
            if let Some((t0, p0)) = torso {
                let (d, dt) = (far(p0, p.pos), (now.0 - t0).max(crate::runtime::CYCLE));
                if d > JUMP_TORSO_M && d / dt > JUMP_TORSO_SPEED {
                    return Some(format!(
                        "the server moved the robot: its torso went from ({:.2}, {:.2}) to ({:.2}, {:.2}) m between {t0:.2} and {:.2} s",
                        p0[0], p0[1], p.pos[0], p.pos[1], now.0
                    ));
                }
            }
            torso = Some(now);
        }
        if let Some(b) = s.ball {
            if let Some((t0, b0)) = ball {
                // The ball's samples are timed by the agent's cycle; the monitor's frames come in
                // bursts, so its interval is at least one frame.
                let (d, dt) = (far(b0, b), (s.t - t0).max(2.0 * crate::runtime::CYCLE));
                if d > JUMP_BALL_M && d / dt > JUMP_BALL_SPEED {
                    return Some(format!(
                        "the server moved the ball: from ({:.2}, {:.2}) to ({:.2}, {:.2}) m between {t0:.2} and {:.2} s",
                        b0[0], b0[1], b[0], b[1], s.t
                    ));
                }
            }
            ball = Some((s.t, b));
        }
    }
    None
}

/// A robot's ground truth over a span of time, from a monitor's frames (SimSpark's: they come in
/// bursts, so they are not sampled as they arrive but read afterwards from the monitor's
/// history), timed by the game clock the frames and the agent's perceptions share.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Truth {
    /// The torso's pose (and the ball) per frame; `t` and `torso_t` count from the span's start.
    pub frames: Vec<Sample>,
    /// When (s from the start) and to which play mode the server left PlayOn, if it did.
    pub left_play_on: Option<(f64, String)>,
}

impl Truth {
    /// The frames of `history` whose game time is in `[start, start + duration]`, for `robot`
    /// (whose torso's forward axis is `forward`).
    pub fn of(history: &[crate::net::monitor::Sample], robot: RobotId, forward: Axis, start: f64, duration: f64) -> Truth {
        let mut truth = Truth::default();
        for f in history {
            let Some(t) = f.play_time.map(|c| c - start).filter(|t| (-1e-6..=duration + 1e-6).contains(t)) else { continue };
            if truth.left_play_on.is_none() && f.play_mode.as_deref().is_some_and(|m| m != "PlayOn") {
                truth.left_play_on = Some((t, f.play_mode.clone().unwrap_or_default()));
            }
            let torso = f
                .torsos
                .iter()
                .find(|r| r.side == Some(robot.side) && r.unum == robot.unum)
                .map(|r| Pose { pos: r.pos, quat: quat_from_axes(r.forward, r.left, r.up, forward) });
            truth.frames.push(Sample { t, torso, ball: f.ball, torso_t: Some(t), ..Sample::default() });
        }
        truth
    }
}

/// Measures `metric` on `run`; gaits from `stable_from` s after the main behavior started. A
/// run whose ground truth jumps ([`jump`]) is refused, not measured.
pub fn measure(metric: Metric, run: &Episode, stable_from: f64) -> Outcome {
    let main: Vec<&Sample> = run.samples.iter().filter(|s| s.t >= run.main_start).collect();
    let mut out = Outcome::default();
    if let Some(why) = jump(run) {
        out.refused = Some(why);
        return out;
    }
    let mut osc = Oscillation::default();
    for g in main.iter().filter_map(|s| s.gyro) {
        osc.add(g);
    }
    out.oscillation = osc.value();
    let end = main.last().map_or(run.main_start, |s| s.t);
    out.window = (run.main_start, end);

    // Falls, from ground truth; a get-up counts only a fall after it stood.
    let stood = first_standing(&main, run.standing_height);
    let mut falls = FallDetector::with_standing(run.forward, run.standing_height);
    for s in &main {
        if let (Some(p), true) = (s.torso, metric != Metric::Getup || stood.is_some_and(|t| s.pose_time() >= t)) {
            falls.add_pose(p.pos[2], p.quat, s.pose_time());
        }
    }
    out.fell = falls.fell();

    match metric {
        Metric::Walk | Metric::Side | Metric::Turn => {
            let from = run.main_start + stable_from;
            let posed: Vec<(f64, Pose)> = main.iter().filter(|s| s.pose_time() >= from - 1e-9).filter_map(|s| s.torso.map(|p| (s.pose_time(), p))).collect();
            let heading = main.iter().find_map(|s| s.torso).map(|p| metrics::heading(p.quat, run.forward));
            match (posed.first(), posed.last(), heading) {
                (Some(&(t0, p0)), Some(&(t1, p1)), Some(h0)) if t1 - t0 > 0.0 => {
                    out.window = (t0, t1);
                    let dt = t1 - t0;
                    let (dx, dy) = (p1.pos[0] - p0.pos[0], p1.pos[1] - p0.pos[1]);
                    let (s, c) = h0.sin_cos();
                    out.forward = Some((c * dx + s * dy) / dt);
                    out.lateral = Some((-s * dx + c * dy) / dt);
                    // The heading's change, unwrapped cycle by cycle.
                    let mut turned = 0.0;
                    for w in posed.windows(2) {
                        let d = metrics::heading(w[1].1.quat, run.forward) - metrics::heading(w[0].1.quat, run.forward);
                        turned += metrics::wrapped(d);
                    }
                    out.drift = Some(turned.to_degrees() / dt);
                    out.value = match metric {
                        Metric::Walk => out.forward,
                        Metric::Side => out.lateral,
                        _ => out.drift,
                    };
                }
                _ => {
                    out.note = Some(format!("no torso pose after the gait's first {stable_from} s: give a longer --duration"));
                }
            }
        }
        Metric::Kick => {
            let balls: Vec<(f64, [f64; 3])> = main.iter().filter_map(|s| s.ball.map(|b| (s.t, b))).collect();
            match (balls.first(), balls.last()) {
                (Some(&(_, b0)), Some(&(t1, b1))) => {
                    out.value = Some((b1[0] - b0[0]).hypot(b1[1] - b0[1]));
                    // Still rolling at the end? The speed over the last BALL_REST_S.
                    if let Some(&(ta, ba)) = balls.iter().find(|(t, _)| *t >= t1 - BALL_REST_S) {
                        let dt = t1 - ta;
                        let speed = if dt > 0.0 { (b1[0] - ba[0]).hypot(b1[1] - ba[1]) / dt } else { 0.0 };
                        if speed > BALL_REST_SPEED {
                            out.note = Some(format!("the ball was still rolling at {speed:.2} m/s at the end: give a longer --duration"));
                        }
                    }
                }
                _ => out.note = Some("the ball was never seen (no monitor data)".to_string()),
            }
        }
        Metric::Catch => match out.fell {
            Some((t, _)) => out.value = Some(t - run.main_start),
            None => out.note = Some("the robot did not fall".to_string()),
        },
        Metric::Getup => match stood {
            Some(t) => out.value = Some(t - run.main_start),
            None => {
                out.progress = Some(progress(&main, run.standing_height));
                out.note = Some("the robot did not stand up".to_string());
            }
        },
        Metric::Fitness => {
            // Distance from the torso to the ball, until the first time it is within the halt.
            let mut distance = None;
            let mut halt = end;
            for s in &main {
                if let (Some(p), Some(b)) = (s.torso, s.ball) {
                    let d = (b[0] - p.pos[0]).hypot(b[1] - p.pos[1]);
                    distance = Some(d.max(FITNESS_HALT));
                    if d <= FITNESS_HALT {
                        halt = s.t;
                        break;
                    }
                }
            }
            let mut osc = Oscillation::default();
            for g in main.iter().filter(|s| s.t <= halt).filter_map(|s| s.gyro) {
                osc.add(g);
            }
            out.window = (run.main_start, halt);
            match (distance, osc.value()) {
                (Some(d), Some(o)) => out.value = Some(d + o.to_radians()),
                (None, _) => out.note = Some("the ball or the torso was never seen (no ground truth)".to_string()),
                (_, None) => out.note = Some("no gyroscope reading: the oscillation is unknown".to_string()),
            }
        }
    }
    out
}

/// The first time from which the torso stands ([`STAND_HEIGHT_RATIO`], [`STAND_TILT_DEG`]) for
/// [`STAND_HOLD_S`].
fn first_standing(samples: &[&Sample], standing_height: f64) -> Option<f64> {
    let mut since: Option<f64> = None;
    for s in samples {
        let Some(p) = s.torso else { continue };
        if p.pos[2] >= STAND_HEIGHT_RATIO * standing_height && tilt(p.quat) <= STAND_TILT_DEG {
            let t0 = *since.get_or_insert(s.pose_time());
            if s.pose_time() - t0 >= STAND_HOLD_S - 1e-9 {
                return Some(t0);
            }
        } else {
            since = None;
        }
    }
    None
}

/// How near to standing the torso came (see [`Outcome::progress`]).
fn progress(samples: &[&Sample], standing_height: f64) -> f64 {
    let near = |p: &Pose| {
        let height = (p.pos[2] / (STAND_HEIGHT_RATIO * standing_height)).clamp(0.0, 1.0);
        height * tilt(p.quat).to_radians().cos().max(0.0)
    };
    samples.iter().filter_map(|s| s.torso.as_ref()).map(near).filter(|v| v.is_finite()).fold(0.0, f64::max)
}

/// Mean and sample standard deviation (0 for one value), or `None` for none.
pub fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 { (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
    Some((mean, sd))
}

#[cfg(test)]
mod tests {
    use super::*;

    const UPRIGHT: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

    /// A quaternion turning by `deg` about the vertical.
    fn yawed(deg: f64) -> [f64; 4] {
        let h = deg.to_radians() / 2.0;
        [h.cos(), 0.0, 0.0, h.sin()]
    }

    fn episode(samples: Vec<Sample>) -> Episode {
        Episode { samples, main_start: 0.0, forward: Axis::PlusX, standing_height: 0.4 }
    }

    /// 50 Hz samples for `secs` s of a torso at `pose(t)`.
    fn moving(secs: f64, pose: impl Fn(f64) -> Pose) -> Vec<Sample> {
        (0..=(secs * 50.0).round() as usize)
            .map(|i| {
                let t = i as f64 * 0.02;
                Sample { t, torso: Some(pose(t)), gyro: Some([0.0; 3]), ..Sample::default() }
            })
            .collect()
    }

    #[test]
    fn a_walk_is_its_displacement_over_the_window_in_the_heading_at_its_start() {
        // Facing +y (yaw 90°), moving 0.5 m/s forward and 0.1 m/s to its left (−x) after a
        // 2 s start that moved it elsewhere.
        let run = episode(moving(12.0, |t| {
            let w = (t - 2.0).max(0.0);
            Pose { pos: [-0.1 * w + if t < 2.0 { 3.0 * t } else { 6.0 }, 0.5 * w, 0.38], quat: yawed(90.0) }
        }));
        let o = measure(Metric::Walk, &run, 2.0);
        assert_eq!(o.window, (2.0, 12.0));
        assert!((o.forward.unwrap() - 0.5).abs() < 1e-9, "{o:?}");
        assert!((o.lateral.unwrap() - 0.1).abs() < 1e-9, "{o:?}");
        assert!(o.drift.unwrap().abs() < 1e-9);
        assert_eq!(o.value, o.forward);
        assert_eq!(measure(Metric::Side, &run, 2.0).value, o.lateral);
        assert_eq!(o.fell, None);
    }

    #[test]
    fn a_turn_is_the_unwrapped_heading_change_per_second() {
        // 36 deg/s counter-clockwise through ±180°.
        let run = episode(moving(12.0, |t| Pose { pos: [0.0, 0.0, 0.38], quat: yawed(150.0 + 36.0 * t) }));
        let o = measure(Metric::Turn, &run, 2.0);
        assert!((o.value.unwrap() - 36.0).abs() < 1e-6, "{o:?}");
    }

    #[test]
    fn a_kick_is_the_balls_travel_to_where_it_stopped() {
        let mut samples = moving(8.0, |_| Pose { pos: [0.0, 0.0, 0.38], quat: UPRIGHT });
        for s in &mut samples {
            // Rolls 3 m along x and 4 m along y from 1 s to 3 s, then lies still.
            let f = ((s.t - 1.0) / 2.0).clamp(0.0, 1.0);
            s.ball = Some([1.0 + 3.0 * f, 4.0 * f, 0.11]);
        }
        let o = measure(Metric::Kick, &episode(samples.clone()), 0.0);
        assert!((o.value.unwrap() - 5.0).abs() < 1e-9, "{o:?}");
        assert_eq!(o.note, None);
        // Cut off while rolling: the value, and a note saying so.
        let o = measure(Metric::Kick, &episode(samples[..100].to_vec()), 0.0);
        assert!(o.note.unwrap().contains("still rolling"));
        // An untouched ball travels 0 m.
        let still: Vec<Sample> = samples.iter().map(|s| Sample { ball: Some([1.0, 0.0, 0.11]), ..*s }).collect();
        assert_eq!(measure(Metric::Kick, &episode(still), 0.0).value, Some(0.0));
    }

    #[test]
    fn the_fitness_is_the_distance_to_the_ball_plus_the_oscillation_in_rad_s_until_the_halt() {
        // Walks at 0.5 m/s towards a ball 4 m ahead; the gyro alternates ±57.3 deg/s about x
        // (an oscillation of 1 rad/s) until 6 s, then reads 0.
        let mut samples = moving(12.0, |t| Pose { pos: [0.5 * t, 0.0, 0.38], quat: UPRIGHT });
        for (i, s) in samples.iter_mut().enumerate() {
            s.ball = Some([4.0, 0.0, 0.11]);
            let g = if i % 2 == 0 { 1.0 } else { -1.0 } * 1f64.to_degrees();
            s.gyro = Some([if s.t <= 6.0 { g } else { 0.0 }, 0.0, 0.0]);
        }
        // Within 0.2 m of the ball at 7.6 s: the halt; the oscillation until then.
        let o = measure(Metric::Fitness, &episode(samples.clone()), 0.0);
        assert!((o.window.1 - 7.6).abs() < 1e-9, "{o:?}");
        let osc_until_halt = {
            let mut osc = Oscillation::default();
            samples.iter().filter(|s| s.t <= o.window.1).filter_map(|s| s.gyro).for_each(|g| osc.add(g));
            osc.value().unwrap().to_radians()
        };
        assert!((o.value.unwrap() - (FITNESS_HALT + osc_until_halt)).abs() < 1e-9, "{o:?}");
        assert!(osc_until_halt > 0.85 && osc_until_halt < 1.0, "{osc_until_halt}");
        // Not reached by the end: the distance left at the end.
        let short = &samples[..=250];
        let o = measure(Metric::Fitness, &episode(short.to_vec()), 0.0);
        assert!((o.value.unwrap() - (1.5 + 1.0)).abs() < 0.01, "{o:?}");
        // No ball seen: no value, and a note.
        let blind: Vec<Sample> = samples.iter().map(|s| Sample { ball: None, ..*s }).collect();
        assert!(measure(Metric::Fitness, &episode(blind), 0.0).value.is_none());
    }

    #[test]
    fn a_run_whose_ground_truth_jumps_is_refused_whatever_the_metric() {
        // SimSpark's referee put a walking robot back from x = −0.07 to −2.50 m between two
        // monitor frames (0.04 s).
        let walk = |t: f64| Pose { pos: [-3.0 + 0.5 * t - if t >= 6.0 { 2.43 } else { 0.0 }, 0.0, 0.38], quat: UPRIGHT };
        for metric in [Metric::Walk, Metric::Catch, Metric::Kick] {
            let o = measure(metric, &episode(moving(12.0, walk)), 2.0);
            let why = o.refused.as_deref().unwrap_or_default();
            assert!(
                why.starts_with("the server moved the robot: its torso went from (-0.01, 0.00) to (-2.43, 0.00) m between 5.98 and 6.00 s"),
                "{metric:?}: {o:?}"
            );
            assert_eq!((o.value, o.fell), (None, None));
        }
        // The ball dropped elsewhere: 3 m in a frame; a kicked ball (8 m/s) is no jump.
        let ball = |jump: f64| -> Vec<Sample> {
            moving(4.0, |_| Pose { pos: [0.0, 0.0, 0.38], quat: UPRIGHT })
                .into_iter()
                .map(|s| Sample { ball: Some([if s.t >= 2.0 { 8.0 * (s.t - 2.0).min(0.5) + jump } else { 0.0 }, 0.0, 0.04]), ..s })
                .collect()
        };
        assert!(measure(Metric::Kick, &episode(ball(3.0)), 0.0).refused.is_some_and(|w| w.starts_with("the server moved the ball")));
        let kicked = measure(Metric::Kick, &episode(ball(0.0)), 0.0);
        assert_eq!((kicked.refused, kicked.value), (None, Some(4.0)));
        // A fall is fast, but not that fast: 0.25 m down in 0.02 s is no jump.
        let fall = moving(2.0, |t| Pose { pos: [0.0, 0.0, if t < 1.0 { 0.38 } else { 0.13 }], quat: UPRIGHT });
        assert_eq!(jump(&episode(fall)), None);
    }

    #[test]
    fn a_catch_is_the_time_to_fall_and_a_getup_the_time_to_stand() {
        // Face down (pitched 90° forward about y) from 1.5 s, down from 0.4 m to 0.12 m (a drop
        // of less than 0.3 m between two samples: not a jump).
        let face_down = [std::f64::consts::FRAC_1_SQRT_2, 0.0, std::f64::consts::FRAC_1_SQRT_2, 0.0];
        let mut run =
            episode(moving(5.0, |t| if t < 1.5 { Pose { pos: [0.0, 0.0, 0.4], quat: UPRIGHT } } else { Pose { pos: [0.0, 0.0, 0.12], quat: face_down } }));
        run.main_start = 0.5;
        let o = measure(Metric::Catch, &run, 0.0);
        assert_eq!(o.fell, Some((1.5, Fall::Face)));
        assert!((o.value.unwrap() - 1.0).abs() < 1e-9);
        // Lying until 2 s, up at 3 s (height 0.36 ≥ 0.70 × 0.4 and upright; 0.2 before is kneeling height), standing on.
        let run = episode(moving(6.0, |t| match t {
            t if t < 2.0 => Pose { pos: [0.0, 0.0, 0.06], quat: face_down },
            t if t < 3.0 => Pose { pos: [0.0, 0.0, 0.2], quat: UPRIGHT },
            _ => Pose { pos: [0.0, 0.0, 0.36], quat: UPRIGHT },
        }));
        let o = measure(Metric::Getup, &run, 0.0);
        assert!((o.value.unwrap() - 3.0).abs() < 1e-9, "{o:?}");
        assert_eq!(o.fell, None, "lying at the start is no fall");
        let lying = episode(moving(6.0, |_| Pose { pos: [0.0, 0.0, 0.06], quat: face_down }));
        let o = measure(Metric::Getup, &lying, 0.0);
        assert_eq!((o.value, o.note.as_deref(), o.progress), (None, Some("the robot did not stand up"), Some(0.0)));
        // Kneeling upright at 0.2 m and no higher: progress 0.2 m of the 0.70 × 0.4 m that counts.
        let kneeling =
            episode(moving(6.0, |t| if t < 2.0 { Pose { pos: [0.0, 0.0, 0.06], quat: face_down } } else { Pose { pos: [0.0, 0.0, 0.2], quat: UPRIGHT } }));
        let o = measure(Metric::Getup, &kneeling, 0.0);
        assert!(o.value.is_none() && (o.progress.unwrap() - 0.2 / 0.28).abs() < 1e-9, "{o:?}");
        assert_eq!(measure(Metric::Getup, &run, 0.0).progress, None, "one that stood has its value");
        let o = measure(Metric::Catch, &lying, 0.0);
        assert_eq!(o.value, Some(0.0), "placed lying, fallen at once");
    }

    #[test]
    fn a_pose_from_axes_keeps_each_frames_forward_axis() {
        // Facing +y, upright: forward (0, 1, 0), left (−1, 0, 0), up (0, 0, 1).
        let (f, l, u) = ([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        for axis in [Axis::PlusX, Axis::MinusX, Axis::PlusY, Axis::MinusY] {
            let q = quat_from_axes(f, l, u, axis);
            let h = metrics::heading(q, axis).to_degrees();
            assert!((h - 90.0).abs() < 1e-9, "{axis:?}: {h}");
            assert!(tilt(q).abs() < 1e-6);
        }
    }

    #[test]
    fn the_naos_centre_of_mass_follows_its_torso_pose() {
        let nao = Robot::builtin("nao").unwrap();
        let mut body = Body::of(&nao).expect("the NAO embeds its model");
        // Upright, facing +x, torso at (1, 2, 0.385): the zero pose's centre of mass is 16.3 mm
        // ahead of the torso centre and 78.8 mm below it (docs/robots.md, MuJoCo).
        let facing_x = quat_from_axes([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], nao.torso_forward);
        let c = body.com(&vec![0.0; nao.joints.len()], &Pose { pos: [1.0, 2.0, 0.385], quat: facing_x }).unwrap();
        assert!((c[0] - 1.0163).abs() < 1e-3 && (c[1] - 2.0).abs() < 1e-6 && (c[2] - (0.385 - 0.0788)).abs() < 1e-3, "{c:?}");
        // Facing +y, the offset turns with it.
        let facing_y = quat_from_axes([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], nao.torso_forward);
        let c = body.com(&vec![0.0; nao.joints.len()], &Pose { pos: [0.0; 3], quat: facing_y }).unwrap();
        assert!(c[0].abs() < 1e-6 && (c[1] - 0.0163).abs() < 1e-3, "{c:?}");
        // The arms forward and up (+90° shoulder pitch) raise it.
        let mut q = vec![0.0; nao.joints.len()];
        for name in ["LShoulder1", "RShoulder1"] {
            q[nao.joint_by_name(name).unwrap().id as usize] = 90.0;
        }
        let up = body.com(&q, &Pose { pos: [0.0; 3], quat: facing_x }).unwrap();
        assert!(up[2] > -0.0788 + 0.01, "{up:?}");
        assert!(Body::of(&Robot::builtin("t1").unwrap()).is_none(), "the T1's model is the server's own");
    }

    #[test]
    fn mean_and_sample_sd() {
        assert_eq!(mean_sd(&[]), None);
        assert_eq!(mean_sd(&[2.0]), Some((2.0, 0.0)));
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(m, 2.5);
        assert!((sd - 1.290_994_448_735_805_6).abs() < 1e-12);
    }
}
