//! Trainer commands for the monitor port of both servers, written from one API in world terms
//! (x forward along the field, y left, z up, metres; yaw in degrees, 0 = facing +x, 90 = facing
//! +y) into each server's dialect:
//!
//! | command | SimSpark (simspark.md §8.3) | rcssservermj (rcssservermj.md §11.2) |
//! |---|---|---|
//! | [`Trainer::robot_pos`] | `(agent (unum N) (team Left) (pos x y z))`, keeps the orientation | same text; sets the orientation to yaw 0 and zeroes the joints |
//! | [`Trainer::robot_move`] | `(move x y z YAW)` with YAW = yaw − 90 (raw model frame: −90 faces +x) | `(move x y z yaw)` |
//! | [`Trainer::robot_move3d`] | refused ([`TrainerError::Unsupported`]) | `(move3d x y z qw qx qy qz)`, the quaternion normalised |
//! | [`Trainer::ball`] | `(ball (pos x y z) (vel vx vy vz))` (not in BeforeKickOff) | same, any play mode |
//! | [`Trainer::request_full_state`] | `(reqfullstate)` | refused (the server sends a full scene every 250 frames and after every join or leave) |
//! | [`Trainer::kick_off`] | `(kickOff Left)` | same |
//! | [`Trainer::play_on`] | `(playMode PlayOn)` | refused (kick-off ends BeforeKickOff for good) |
//! | [`Trainer::game_time`] | `(time t)`, t ≥ 0: the game clock | refused |
//!
//! Every argument is checked before a byte is written: numbers finite and within
//! [`MAX_POSITION`] / [`MAX_SPEED`], a quaternion with a usable norm, a uniform number the server
//! accepts (SimSpark 1..=11, rcssservermj 1..=99), the team as `Left` / `Right` (both servers
//! accept these). Numbers are written in fixed point with up to six decimals and at least one
//! (`-10.0`, `0.4`), never an exponent; items are separated by single spaces (rcssservermj reads
//! tabs and newlines as part of a token, rcssservermj.md §7). A refused command writes nothing.

use super::action::write_number;
use super::perception::Side;
use crate::robot::Protocol;

/// The largest position coordinate accepted, metres (the fields are at most 105 × 68 m).
pub const MAX_POSITION: f64 = 1000.0;

/// The largest ball speed component accepted, m/s.
pub const MAX_SPEED: f64 = 100.0;

/// A robot on the field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotId {
    pub side: Side,
    pub unum: u32,
}

/// A command the trainer refused to write.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrainerError {
    /// A NaN or infinite argument.
    #[error("the {what} is not a finite number")]
    NotFinite { what: &'static str },
    /// An argument outside its range.
    #[error("the {what} {value} is outside ±{max}")]
    OutOfRange { what: &'static str, value: f64, max: f64 },
    /// A uniform number the server does not accept.
    #[error("uniform number {unum} is outside {min}..={max}")]
    BadUnum { unum: u32, min: u32, max: u32 },
    /// A quaternion too close to zero to give an orientation.
    #[error("the orientation quaternion has (nearly) zero length")]
    ZeroQuaternion,
    /// The server has no such command.
    #[error("{} has no trainer command `{command}`", server_name(*.server))]
    Unsupported { command: &'static str, server: Protocol },
}

/// The server of `protocol`, as [`TrainerError::Unsupported`] names it.
fn server_name(protocol: Protocol) -> &'static str {
    match protocol {
        Protocol::Simspark => "SimSpark",
        Protocol::Rcssmj => "rcssservermj",
    }
}

/// Writes trainer commands into one reused buffer.
#[derive(Clone, Debug)]
pub struct Trainer {
    server: Protocol,
    buf: Vec<u8>,
}

impl Trainer {
    pub fn new(server: Protocol) -> Trainer {
        Trainer { server, buf: Vec::with_capacity(128) }
    }

    pub fn server(&self) -> Protocol {
        self.server
    }

    /// Moves a robot's torso to `pos` (see the module table for what happens to its orientation).
    pub fn robot_pos(&mut self, robot: RobotId, pos: [f64; 3]) -> Result<&[u8], TrainerError> {
        self.check_robot(robot)?;
        check_position(pos)?;
        self.agent_head(robot);
        self.buf.extend_from_slice(b" (pos");
        numbers(&mut self.buf, &pos);
        self.buf.extend_from_slice(b"))");
        Ok(&self.buf)
    }

    /// Moves a robot's torso to `pos`, upright, facing `yaw_deg` (world terms: 0 = +x).
    pub fn robot_move(&mut self, robot: RobotId, pos: [f64; 3], yaw_deg: f64) -> Result<&[u8], TrainerError> {
        self.check_robot(robot)?;
        check_position(pos)?;
        let yaw = check(yaw_deg, "yaw", 1e6)?;
        let raw = match self.server {
            // The raw model frame has forward = +y: −90 faces +x (simspark.md §8.3).
            Protocol::Simspark => wrap_deg(yaw - 90.0),
            Protocol::Rcssmj => wrap_deg(yaw),
        };
        self.agent_head(robot);
        self.buf.extend_from_slice(b" (move");
        numbers(&mut self.buf, &[pos[0], pos[1], pos[2], raw]);
        self.buf.extend_from_slice(b"))");
        Ok(&self.buf)
    }

    /// A command that only `server` takes is refused on the other.
    fn only_on(&self, server: Protocol, command: &'static str) -> Result<(), TrainerError> {
        if self.server == server {
            Ok(())
        } else {
            Err(TrainerError::Unsupported { command, server: self.server })
        }
    }

    /// rcssservermj only: moves a robot's torso to `pos` with the orientation `quat` = (w, x, y,
    /// z) of the torso body in the world (normalised here), e.g. lying face up for a get-up test.
    pub fn robot_move3d(&mut self, robot: RobotId, pos: [f64; 3], quat: [f64; 4]) -> Result<&[u8], TrainerError> {
        self.only_on(Protocol::Rcssmj, "move3d")?;
        self.check_robot(robot)?;
        check_position(pos)?;
        for q in quat {
            check(q, "quaternion component", 1e6)?;
        }
        let n = quat.iter().map(|q| q * q).sum::<f64>().sqrt();
        // Quaternion components are checked finite above, so `n` is a number.
        if n <= 1e-6 {
            return Err(TrainerError::ZeroQuaternion);
        }
        let q = quat.map(|c| c / n);
        self.agent_head(robot);
        self.buf.extend_from_slice(b" (move3d");
        numbers(&mut self.buf, &[pos[0], pos[1], pos[2], q[0], q[1], q[2], q[3]]);
        self.buf.extend_from_slice(b"))");
        Ok(&self.buf)
    }

    /// Places the ball's centre at `pos`, with a linear velocity when given (the angular velocity
    /// becomes zero). SimSpark ignores it in BeforeKickOff (simspark.md §8.3).
    pub fn ball(&mut self, pos: [f64; 3], vel: Option<[f64; 3]>) -> Result<&[u8], TrainerError> {
        check_position(pos)?;
        if let Some(v) = vel {
            for c in v {
                check(c, "ball velocity component", MAX_SPEED)?;
            }
        }
        self.buf.clear();
        self.buf.extend_from_slice(b"(ball (pos");
        numbers(&mut self.buf, &pos);
        self.buf.push(b')');
        if let Some(v) = vel {
            self.buf.extend_from_slice(b" (vel");
            numbers(&mut self.buf, &v);
            self.buf.push(b')');
        }
        self.buf.push(b')');
        Ok(&self.buf)
    }

    /// SimSpark only: asks for a full scene in one of the next frames.
    pub fn request_full_state(&mut self) -> Result<&[u8], TrainerError> {
        self.only_on(Protocol::Simspark, "reqfullstate")?;
        self.buf.clear();
        self.buf.extend_from_slice(b"(reqfullstate)");
        Ok(&self.buf)
    }

    /// Kick-off for a side: `KickOff_<side>`, then PlayOn (both servers). On rcssservermj it ends
    /// BeforeKickOff for good (the play clock runs; rcssservermj.md §12).
    pub fn kick_off(&mut self, side: Side) -> Result<&[u8], TrainerError> {
        self.buf.clear();
        self.buf.extend_from_slice(b"(kickOff ");
        self.buf.extend_from_slice(side_name(side));
        self.buf.push(b')');
        Ok(&self.buf)
    }

    /// SimSpark only: play mode PlayOn, in which the referee moves no player that keeps the
    /// rules and the ball can be placed (simspark.md §8.3).
    pub fn play_on(&mut self) -> Result<&[u8], TrainerError> {
        self.only_on(Protocol::Simspark, "playMode")?;
        self.buf.clear();
        self.buf.extend_from_slice(b"(playMode PlayOn)");
        Ok(&self.buf)
    }

    /// SimSpark only: sets the game clock to `secs` (≥ 0), e.g. back to 0 before the half's
    /// end (300 s) would change the play mode.
    pub fn game_time(&mut self, secs: f64) -> Result<&[u8], TrainerError> {
        self.only_on(Protocol::Simspark, "time")?;
        let t = check(secs, "game time", 1e6)?;
        if t < 0.0 {
            return Err(TrainerError::OutOfRange { what: "game time", value: t, max: 1e6 });
        }
        self.buf.clear();
        self.buf.extend_from_slice(b"(time");
        numbers(&mut self.buf, &[t]);
        self.buf.push(b')');
        Ok(&self.buf)
    }

    fn check_robot(&self, robot: RobotId) -> Result<(), TrainerError> {
        let max = match self.server {
            Protocol::Simspark => 11,
            Protocol::Rcssmj => 99,
        };
        if !(1..=max).contains(&robot.unum) {
            return Err(TrainerError::BadUnum { unum: robot.unum, min: 1, max });
        }
        Ok(())
    }

    /// `(agent (unum N) (team Left)`.
    fn agent_head(&mut self, robot: RobotId) {
        self.buf.clear();
        self.buf.extend_from_slice(b"(agent (unum ");
        self.buf.extend_from_slice(robot.unum.to_string().as_bytes());
        self.buf.extend_from_slice(b") (team ");
        self.buf.extend_from_slice(side_name(robot.side));
        self.buf.push(b')');
    }
}

fn side_name(side: Side) -> &'static [u8] {
    match side {
        Side::Left => b"Left",
        Side::Right => b"Right",
    }
}

fn check(v: f64, what: &'static str, max: f64) -> Result<f64, TrainerError> {
    if !v.is_finite() {
        return Err(TrainerError::NotFinite { what });
    }
    if v.abs() > max {
        return Err(TrainerError::OutOfRange { what, value: v, max });
    }
    Ok(v)
}

fn check_position(pos: [f64; 3]) -> Result<(), TrainerError> {
    for c in pos {
        check(c, "position coordinate", MAX_POSITION)?;
    }
    Ok(())
}

/// An angle in degrees wrapped to (−180, 180].
fn wrap_deg(a: f64) -> f64 {
    let r = a.rem_euclid(360.0);
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}

/// Each value after a space, in fixed point with at most six decimals and at least one.
fn numbers(out: &mut Vec<u8>, values: &[f64]) {
    for &v in values {
        out.push(b' ');
        let start = out.len();
        // Checked finite and far below write_number's limit by the callers.
        if write_number(out, v, 6, true).is_err() {
            out.push(b'0');
        }
        if !out[start..].contains(&b'.') {
            out.extend_from_slice(b".0");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(r: Result<&[u8], TrainerError>) -> String {
        String::from_utf8(r.unwrap().to_vec()).unwrap()
    }

    #[test]
    fn the_recorded_simspark_placement_is_written_byte_for_byte() {
        let mut t = Trainer::new(Protocol::Simspark);
        let left1 = RobotId { side: Side::Left, unum: 1 };
        assert_eq!(text(t.robot_pos(left1, [-10.0, 0.0, 0.4])), "(agent (unum 1) (team Left) (pos -10.0 0.0 0.4))");
        assert_eq!(text(t.request_full_state()), "(reqfullstate)");
    }

    #[test]
    fn yaw_is_converted_to_each_servers_convention() {
        let r = RobotId { side: Side::Right, unum: 7 };
        let mut ss = Trainer::new(Protocol::Simspark);
        let mut mj = Trainer::new(Protocol::Rcssmj);
        assert_eq!(text(ss.robot_move(r, [-2.0, 1.0, 0.385], 0.0)), "(agent (unum 7) (team Right) (move -2.0 1.0 0.385 -90.0))");
        assert_eq!(text(ss.robot_move(r, [0.0, 0.0, 0.385], 180.0)), "(agent (unum 7) (team Right) (move 0.0 0.0 0.385 90.0))");
        assert_eq!(text(ss.robot_move(r, [0.0, 0.0, 0.385], -90.0)), "(agent (unum 7) (team Right) (move 0.0 0.0 0.385 180.0))");
        assert_eq!(text(mj.robot_move(r, [-2.0, 1.0, 0.6735], 90.0)), "(agent (unum 7) (team Right) (move -2.0 1.0 0.6735 90.0))");
        assert_eq!(text(mj.robot_move(r, [0.0, 0.0, 0.6735], 450.0)), "(agent (unum 7) (team Right) (move 0.0 0.0 0.6735 90.0))");
        assert_eq!(
            text(mj.robot_move3d(r, [-6.0, 1.0, 0.25], [2.0, 0.0, -2.0, 0.0])),
            "(agent (unum 7) (team Right) (move3d -6.0 1.0 0.25 0.707107 0.0 -0.707107 0.0))"
        );
        assert_eq!(text(mj.ball([1.0, 2.0, 0.11], Some([5.0, 0.0, -0.0]))), "(ball (pos 1.0 2.0 0.11) (vel 5.0 0.0 0.0))");
        assert_eq!(text(mj.kick_off(Side::Left)), "(kickOff Left)");
    }

    #[test]
    fn play_on_and_the_game_clock_are_simsparks_alone() {
        let mut t = Trainer::new(Protocol::Simspark);
        assert_eq!(text(t.play_on()), "(playMode PlayOn)");
        assert_eq!(text(t.game_time(0.0)), "(time 0.0)");
        assert!(matches!(t.game_time(-1.0), Err(TrainerError::OutOfRange { .. })));
        assert!(matches!(t.game_time(f64::NAN), Err(TrainerError::NotFinite { .. })));
        let mut m = Trainer::new(Protocol::Rcssmj);
        assert!(matches!(m.play_on(), Err(TrainerError::Unsupported { command: "playMode", .. })));
        assert!(matches!(m.game_time(0.0), Err(TrainerError::Unsupported { command: "time", .. })));
    }

    #[test]
    fn bad_arguments_write_nothing() {
        let mut ss = Trainer::new(Protocol::Simspark);
        let mut mj = Trainer::new(Protocol::Rcssmj);
        let l = |unum| RobotId { side: Side::Left, unum };
        assert_eq!(ss.robot_pos(l(12), [0.0; 3]).unwrap_err(), TrainerError::BadUnum { unum: 12, min: 1, max: 11 });
        assert_eq!(mj.robot_pos(l(0), [0.0; 3]).unwrap_err(), TrainerError::BadUnum { unum: 0, min: 1, max: 99 });
        assert!(mj.robot_pos(l(99), [0.0; 3]).is_ok());
        assert_eq!(mj.robot_pos(l(1), [f64::NAN, 0.0, 0.0]).unwrap_err(), TrainerError::NotFinite { what: "position coordinate" });
        assert!(matches!(mj.ball([1e300, 0.0, 0.0], None), Err(TrainerError::OutOfRange { .. })));
        assert!(matches!(mj.ball([0.0; 3], Some([0.0, f64::INFINITY, 0.0])), Err(TrainerError::NotFinite { .. })));
        assert!(matches!(mj.robot_move(l(1), [0.0; 3], f64::NAN), Err(TrainerError::NotFinite { .. })));
        assert_eq!(mj.robot_move3d(l(1), [0.0; 3], [0.0; 4]).unwrap_err(), TrainerError::ZeroQuaternion);
        assert!(matches!(ss.robot_move3d(l(1), [0.0; 3], [1.0, 0.0, 0.0, 0.0]), Err(TrainerError::Unsupported { .. })));
        assert!(matches!(mj.request_full_state(), Err(TrainerError::Unsupported { .. })));
        assert_eq!(ss.robot_move3d(l(1), [0.0; 3], [1.0, 0.0, 0.0, 0.0]).unwrap_err().to_string(), "SimSpark has no trainer command `move3d`");
    }

    #[test]
    fn numbers_never_have_an_exponent_or_a_negative_zero() {
        let mut out = Vec::new();
        numbers(&mut out, &[1e-7, -1e-7, 123.456789, 999.9999999, -0.0]);
        assert_eq!(String::from_utf8(out).unwrap(), " 0.0 0.0 123.456789 1000.0 0.0");
    }
}
