//! Putting the robot where a run starts, and the ball, through the monitor port: rcssservermj
//! places a robot with its joints reset; on SimSpark the robot is posed in the air, put down
//! and, for a lying start, laid down by a fall (docs/eval.md, "On SimSpark").

use super::measure::Metric;
use super::plan::{Plan, Start};
use super::Error;
use crate::agent::Session;
use crate::net::monitor::MonitorClient;
use crate::net::scene::Scene;
use crate::net::trainer::RobotId;
use crate::robot::{Protocol, Robot};
use crate::vm::CYCLE;
use nalgebra::{UnitQuaternion, Vector3};

/// Cycles that hold every joint still after a placement: the monitor's command shows within 1–4
/// cycles (docs/servers.md), and the perceptions just after it still show the old posture.
pub(super) const STILL: u64 = 5;
/// Cycles the robot stands before the behavior starts: this, plus up to `SETTLE_JITTER` more
/// (the run's seed's).
pub const SETTLE: u64 = 25;
pub(super) const SETTLE_JITTER: u64 = 10;
/// A placement shows when the torso is where it was placed and every joint within this of 0 (°).
const PLACED_JOINT_DEG: f64 = 5.0;
/// The most cycles a placement may take to show, and how many times it is sent.
const PLACEMENT_WAIT: u64 = 50;
const PLACEMENT_ATTEMPTS: u32 = 3;
/// SimSpark: how high above its standing height the robot hangs while its joints go to 0 (m),
/// how close to 0 every joint is brought there (°), the most cycles that may take (from lying
/// bent: about 1.2 s at Kp 3), and how upright, at what height, it must stand after it was put
/// down (°, m).
const HANG: f64 = 0.2;
const POSED_DEG: f64 = 0.5;
const POSE_WAIT: u64 = 100;
const PLACED_TILT_DEG: f64 = 5.0;
const PLACED_HEIGHT_M: f64 = 0.03;
/// Where the ball waits when the metric is not a kick: this far to the robot's left at its
/// start (m).
const BALL_AWAY: f64 = 8.0;
/// SimSpark: the most cycles the robot is held while the monitor's frames (which come in
/// bursts) catch up with the agent's clock.
pub(super) const CATCH_UP: u64 = 150;
/// Simulation time between two monitor frames on both servers (every second cycle), s.
pub(super) const MONITOR_FRAME: f64 = 2.0 * CYCLE;

/// The NAO's joint angles (degrees, by name) that tip it over from standing in the zero pose:
/// forward, hips flexed over toes lifted (face down); backward, knees folded under a hip
/// stretched back over toes pressed down (face up). Joints not named go to 0. Lying, the arms
/// lie along the body (shoulder pitch −90°; in the zero pose they point forward, and lying face
/// down on them props the torso 0.18 m up, measured), every other joint at 0.
const LYING: [(&str, f64); 2] = [("LShoulder1", -90.0), ("RShoulder1", -90.0)];
const FALL_FORWARD: [(&str, f64); 4] = [("LThigh2", 90.0), ("RThigh2", 90.0), ("LAnkle1", 30.0), ("RAnkle1", 30.0)];
const FALL_BACKWARD: [(&str, f64); 6] = [("LThigh2", -25.0), ("RThigh2", -25.0), ("LKnee", -120.0), ("RKnee", -120.0), ("LAnkle1", -45.0), ("RAnkle1", -45.0)];
/// The most cycles a fall may take, and how the torso lies: tilted this much at least, its
/// forward axis this far below (face down) or above (face up) the horizontal (°, share).
const FALL_WAIT: u64 = 100;
const LYING_TILT_DEG: f64 = 60.0;
const LYING_FORWARD_Z: f64 = 0.5;

/// Where the ball rests (world, m) when it is `ball` (m forward, left) in the frame of a robot
/// at `at` (x, y m, heading °): on the ground, its centre at its radius (SimSpark's ball 0.042 m,
/// rcssservermj's 0.11 m).
pub fn ball_at(at: [f64; 3], ball: [f64; 2], protocol: Protocol) -> [f64; 3] {
    let z = if protocol == Protocol::Simspark { 0.042 } else { 0.11 };
    let (s, c) = at[2].to_radians().sin_cos();
    let [f, l] = ball;
    [at[0] + c * f - s * l, at[1] + s * f + c * l, z]
}

/// What placing needs: the robot, where it starts and how (`at`: x, y m and a heading °, which
/// [`Placer::place`] is given), where the ball goes in its frame there (m forward, left), its
/// standing height, and which robot is ours.
pub struct Placer<'a> {
    pub robot: &'a Robot,
    pub at: [f64; 3],
    pub start: Start,
    pub ball: [f64; 2],
    pub standing: f64,
    pub me: RobotId,
}

fn placing(e: impl std::fmt::Display) -> Error {
    Error::Placement(format!("cannot place the robot: {e}"))
}

impl<'a> Placer<'a> {
    /// A worker's placer for `plan`'s runs: the ball at the foot for a kick (and the fitness's
    /// ball ahead), otherwise out of the way (it starts at the centre, and a walk from the
    /// default start would trip over it), 8 m to the left of the start.
    pub(super) fn of(plan: &'a Plan, standing: f64, me: RobotId) -> Placer<'a> {
        let ball = if matches!(plan.metric, Metric::Kick | Metric::Fitness) { plan.ball } else { [0.0, BALL_AWAY] };
        Placer { robot: &plan.robot, at: plan.at, start: plan.start, ball, standing, me }
    }

    /// Places the robot facing `yaw` (deg) and the ball, and has it stand `settle` cycles: on
    /// rcssservermj from when the placement shows in the agent's own pose (the monitor's command
    /// takes 1–4 cycles, with the load on the machine), so that a run's start is its seed's; on
    /// SimSpark, whose agent has no pose to see it by, from the command.
    pub fn place(&self, session: &mut Session, monitor: &MonitorClient, yaw: f64, settle: u64) -> Result<(), Error> {
        if self.robot.server.protocol == Protocol::Simspark {
            return self.place_on_simspark(session, monitor, yaw, settle);
        }
        // A placement that does not show (the robot fell again before a perception showed it,
        // on a loaded machine) is sent again.
        for _ in 0..PLACEMENT_ATTEMPTS {
            self.place_on_rcssservermj(monitor, yaw)?;
            if self.placement_shows(session)? {
                session.hold(STILL + settle, STILL, &mut |_| {})?;
                return Ok(());
            }
        }
        Err(Error::Placement(format!("the robot's placement did not show within {PLACEMENT_WAIT} cycles, {PLACEMENT_ATTEMPTS} times")))
    }

    /// rcssservermj: places the robot (standing, or lying as the plan starts), and the ball.
    fn place_on_rcssservermj(&self, monitor: &MonitorClient, yaw: f64) -> Result<(), Error> {
        let [x, y, _] = self.at;
        match self.start {
            Start::Stand => monitor.place_robot(self.me, [x, y, self.standing + 0.002], yaw),
            lying => {
                // Turned by the yaw, then pitched 90° about the torso's left axis: forward down
                // (face down) or up (face up); rcssservermj's models are built x forward, y left
                // (rcssservermj.md §13.2). The torso is 0.1 m thick at most: placed 0.15 m up.
                let pitch: f64 = if lying == Start::FaceDown { 90.0 } else { -90.0 };
                let q = lying_orientation(yaw, pitch);
                monitor.place_robot_3d(self.me, [x, y, 0.15], [q.w, q.i, q.j, q.k])
            }
        }
        .map_err(placing)?;
        self.place_ball(monitor, yaw)
    }

    /// Places the ball, resting on the ground ([`ball_at`]).
    fn place_ball(&self, monitor: &MonitorClient, yaw: f64) -> Result<(), Error> {
        let ball = ball_at([self.at[0], self.at[1], yaw], self.ball, self.robot.server.protocol);
        monitor.place_ball(ball, Some([0.0; 3])).map_err(|e| Error::Placement(format!("cannot place the ball: {e}")))
    }

    /// Whether a placement shows in the agent's perceptions within [`PLACEMENT_WAIT`] cycles:
    /// rcssservermj resets every joint to 0 where it places the robot, and the perception that
    /// shows it has them within a degree or two (measured: up to 1.6°), sagging after.
    fn placement_shows(&self, session: &mut Session) -> Result<bool, Error> {
        let at = self.at;
        for _ in 0..PLACEMENT_WAIT {
            let mut shown = false;
            session.hold(1, 1, &mut |p| {
                shown = p.pos.is_some_and(|pos| near(pos, at)) && p.joints.iter().all(|j| j.angle.is_some_and(|a| a.abs() < PLACED_JOINT_DEG))
            })?;
            if shown {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// SimSpark: places the robot standing in the zero pose at the start, and the ball, then lets
    /// it stand `settle` cycles, and checks from the monitor's ground truth that it stands there.
    ///
    /// SimSpark's `move` turns the whole robot rigidly so that its torso is upright where it is
    /// put, and keeps every joint's angle (simspark.md §8.3): a robot placed straight from the end
    /// of the last run, bent or lying, would stand on folded legs or fall at once. So the robot is
    /// first held in the air above the start (moved there again every cycle, which also stops it)
    /// while the agent drives its joints to 0, then put down upright at its standing height. The
    /// game clock is set back to 0 on the way, so that the half never ends (300 s).
    fn place_on_simspark(&self, session: &mut Session, monitor: &MonitorClient, yaw: f64, settle: u64) -> Result<(), Error> {
        let zero = vec![0.0; self.robot.joints.len()];
        let [x, y, _] = self.at;
        for _ in 0..PLACEMENT_ATTEMPTS {
            reset_clock(session, monitor)?;
            let mut error = None;
            let posed = session.pose(&zero, POSE_WAIT, POSED_DEG, &mut |_| {
                if let Err(e) = monitor.place_robot(self.me, [x, y, self.standing + HANG], yaw) {
                    error.get_or_insert(e);
                }
            })?;
            if let Some(e) = error {
                return Err(placing(e));
            }
            if !posed {
                continue;
            }
            // At its standing height exactly: 1 mm higher or lower, more of the walks that follow
            // curve (measured, docs/eval.md).
            monitor.place_robot(self.me, [x, y, self.standing], yaw).map_err(placing)?;
            self.place_ball(monitor, yaw)?;
            if self.start != Start::Stand {
                if self.lay_down(session, monitor)? {
                    return Ok(());
                }
                continue;
            }
            // Held in the zero pose by the P law: SimSpark's motors at zero velocity alone (`hold`)
            // let more of the walks that follow curve (measured: 3 of 10 runs curved more than 15°/s,
            // against none).
            session.pose(&zero, STILL + settle, 0.0, &mut |_| {})?;
            let me = self.me;
            let stands = when_seen(session, monitor, &zero, |s| {
                s.robot(me.side, me.unum)
                    .is_some_and(|r| near(r.pos, self.at) && r.tilt_deg() <= PLACED_TILT_DEG && (r.pos[2] - self.standing).abs() <= PLACED_HEIGHT_M)
            })?;
            if stands {
                return Ok(());
            }
        }
        Err(Error::Placement(format!("the robot did not stand where it was placed, {PLACEMENT_ATTEMPTS} times (the monitor's ground truth)")))
    }

    /// SimSpark: from standing at the start, lays the robot down as the plan starts, by a fall
    /// (no trainer command turns it over: `move` sets it upright, `pos` keeps its orientation), in
    /// the lying posture afterwards, and puts it back at the start, lying. True when the monitor's
    /// ground truth shows it lying there as asked.
    fn lay_down(&self, session: &mut Session, monitor: &MonitorClient) -> Result<bool, Error> {
        let face_down = self.start == Start::FaceDown;
        let robot = self.robot;
        let posture = |angles: &[(&str, f64)]| {
            let mut pose = vec![0.0; robot.joints.len()];
            for (name, angle) in angles {
                let Some(j) = robot.joint_by_name(name) else {
                    return Err(Error::Setup(format!("robot `{}` has no joint `{name}`: eval on SimSpark lays only a NAO down (docs/eval.md)", robot.name)));
                };
                pose[j.id as usize] = *angle;
            }
            Ok(pose)
        };
        let pose = posture(if face_down { &FALL_FORWARD } else { &FALL_BACKWARD })?;
        let rest = posture(&LYING)?;
        let me = self.me;
        let lying = |s: &Scene| {
            s.robot(me.side, me.unum)
                .filter(|r| r.tilt_deg() >= LYING_TILT_DEG && if face_down { r.forward[2] <= -LYING_FORWARD_Z } else { r.forward[2] >= LYING_FORWARD_Z })
                .map(|r| r.pos)
        };
        let mut fell = false;
        for _ in 0..FALL_WAIT {
            session.pose(&pose, 1, 0.0, &mut |_| {})?;
            // The latest frames may be a burst behind: the fall is checked again below.
            if monitor.with_scene(lying)?.is_some() {
                fell = true;
                break;
            }
        }
        if !fell {
            return Ok(false);
        }
        session.pose(&rest, POSE_WAIT, PLACED_JOINT_DEG / 2.0, &mut |_| {})?;
        let Some(at) = when_seen(session, monitor, &rest, lying)? else { return Ok(false) };
        monitor.place_robot_pos(me, [self.at[0], self.at[1], at[2] + 0.02]).map_err(placing)?;
        session.pose(&rest, STILL + SETTLE, 0.0, &mut |_| {})?;
        Ok(when_seen(session, monitor, &rest, lying)?.is_some_and(|pos| near(pos, self.at)))
    }
}

/// The orientation of a torso lying at heading `yaw`, pitched by `pitch` (both degrees) about
/// its left axis: turned by the yaw about the vertical, then pitched about the turned left axis.
fn lying_orientation(yaw: f64, pitch: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw.to_radians()) * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch.to_radians())
}

/// SimSpark: sets the game clock back to 0 and waits until the agent's perceptions show it:
/// SimSpark applies a trainer command a cycle or two after it came (measured: the second
/// perception after the command showed the clock set back), and a clock set back during a run
/// would cut it in two.
pub(super) fn reset_clock(session: &mut Session, monitor: &MonitorClient) -> Result<(), Error> {
    monitor.set_game_time(0.0).map_err(|e| Error::Server(format!("cannot set the game clock: {e}")))?;
    // The clock runs (PlayOn), so the reset shows as the first reading below the one before.
    let mut last: Option<f64> = None;
    for _ in 0..CATCH_UP {
        let mut shown = false;
        session.hold(1, 0, &mut |p| {
            shown = p.game_time.zip(last).is_some_and(|(t, before)| t < before - 1e-9);
            last = p.game_time.or(last);
        })?;
        if shown {
            return Ok(());
        }
    }
    Err(Error::Server(format!("the server did not set its game clock back within {CATCH_UP} cycles")))
}

/// SimSpark: `f` of the monitor's scene once its frames have caught up with the agent's game
/// clock as it is now (they come in bursts, up to about 0.6 s of simulation behind), the robot
/// held in `pose` meanwhile.
fn when_seen<T>(session: &mut Session, monitor: &MonitorClient, pose: &[f64], f: impl Fn(&Scene) -> T) -> Result<T, Error> {
    let mut target = None;
    for _ in 0..CATCH_UP {
        session.pose(pose, 1, 0.0, &mut |p| target = target.or(p.game_time))?;
        let seen = monitor.with_scene(|s| s.play_time.zip(target).is_some_and(|(shown, target)| shown >= target - 1e-6).then(|| f(s)))?;
        if let Some(v) = seen {
            return Ok(v);
        }
    }
    Err(Error::Server(format!("the monitor's frames did not reach the agent's game time {target:?} within {CATCH_UP} cycles")))
}

/// SimSpark: holds the robot still until the monitor's frames (which come in bursts) have
/// reached game time `until`, for at most `CATCH_UP` (150) cycles; whether they did.
pub fn frames_reach(session: &mut Session, monitor: &MonitorClient, until: f64) -> Result<bool, Error> {
    let reached = || monitor.with_scene(|s| s.play_time.is_some_and(|t| t >= until - 1e-6));
    for _ in 0..CATCH_UP {
        if reached()? {
            return Ok(true);
        }
        session.hold(1, 0, &mut |_| {})?;
    }
    Ok(reached()?)
}

/// Whether a torso at `pos` stands where `at` (x, y, yaw) places it: within 5 cm.
fn near(pos: [f64; 3], at: [f64; 3]) -> bool {
    (pos[0] - at[0]).hypot(pos[1] - at[1]) < 0.05
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lying_is_the_torso_pitched_about_its_left_axis_after_its_heading() {
        // Face down, facing +x: the torso's forward axis (x) points down, its left axis stays.
        let q = lying_orientation(0.0, 90.0);
        let (f, l) = (q * Vector3::x(), q * Vector3::y());
        assert!((f - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12 && (l - Vector3::y()).norm() < 1e-12, "{f} {l}");
        // Face up, heading 90° (facing +y): forward points up, left points to −x.
        let q = lying_orientation(90.0, -90.0);
        let (f, l) = (q * Vector3::x(), q * Vector3::y());
        assert!((f - Vector3::z()).norm() < 1e-12 && (l - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12, "{f} {l}");
        // Lying on the front at a heading of 30°: the torso's up axis points along the heading.
        let u = lying_orientation(30.0, 90.0) * Vector3::z();
        let h = 30f64.to_radians();
        assert!((u - Vector3::new(h.cos(), h.sin(), 0.0)).norm() < 1e-12, "{u}");
    }
}
