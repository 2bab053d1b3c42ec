//! What a perception holds: the types [`PerceptionParser`](super::PerceptionParser) fills.

use super::super::sexp::{SexpError, SexpErrorKind};

/// Which team the agent plays on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// The play modes of both servers (simspark.md §8.2 and rcssservermj.md §11.3, same names and
/// spelling; `pass_*` only on SimSpark, `penalty_*` only on rcssservermj).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(non_camel_case_types)]
pub enum PlayMode {
    BeforeKickOff,
    KickOff_Left,
    KickOff_Right,
    PlayOn,
    KickIn_Left,
    KickIn_Right,
    corner_kick_left,
    corner_kick_right,
    goal_kick_left,
    goal_kick_right,
    offside_left,
    offside_right,
    GameOver,
    Goal_Left,
    Goal_Right,
    free_kick_left,
    free_kick_right,
    direct_free_kick_left,
    direct_free_kick_right,
    pass_left,
    pass_right,
    penalty_kick_left,
    penalty_kick_right,
    penalty_shoot_left,
    penalty_shoot_right,
    /// A name neither server documents.
    Unknown,
}

/// Every play mode by name, those both servers have first, in their numbering; then SimSpark's
/// `pass_*`, then rcssservermj's `penalty_*` (`net::scene` numbers each server's from this).
pub(in crate::net) const PLAY_MODES: [(&str, PlayMode); 25] = {
    use PlayMode::*;
    [
        ("BeforeKickOff", BeforeKickOff),
        ("KickOff_Left", KickOff_Left),
        ("KickOff_Right", KickOff_Right),
        ("PlayOn", PlayOn),
        ("KickIn_Left", KickIn_Left),
        ("KickIn_Right", KickIn_Right),
        ("corner_kick_left", corner_kick_left),
        ("corner_kick_right", corner_kick_right),
        ("goal_kick_left", goal_kick_left),
        ("goal_kick_right", goal_kick_right),
        ("offside_left", offside_left),
        ("offside_right", offside_right),
        ("GameOver", GameOver),
        ("Goal_Left", Goal_Left),
        ("Goal_Right", Goal_Right),
        ("free_kick_left", free_kick_left),
        ("free_kick_right", free_kick_right),
        ("direct_free_kick_left", direct_free_kick_left),
        ("direct_free_kick_right", direct_free_kick_right),
        ("pass_left", pass_left),
        ("pass_right", pass_right),
        ("penalty_kick_left", penalty_kick_left),
        ("penalty_kick_right", penalty_kick_right),
        ("penalty_shoot_left", penalty_shoot_left),
        ("penalty_shoot_right", penalty_shoot_right),
    ]
};

impl PlayMode {
    /// The mode with this exact name, or `Unknown`.
    pub fn from_name(name: &[u8]) -> PlayMode {
        PLAY_MODES.iter().find(|(n, _)| n.as_bytes() == name).map_or(PlayMode::Unknown, |&(_, m)| m)
    }

    /// The name as the servers write it (`"?"` for `Unknown`).
    pub fn name(self) -> &'static str {
        PLAY_MODES.iter().find(|&&(_, m)| m == self).map_or("?", |(n, _)| n)
    }

    /// Whether both servers accept `beam` in this mode (simspark.md §5.2, rcssservermj.md §5).
    pub fn allows_beam(self) -> bool {
        matches!(self, PlayMode::BeforeKickOff | PlayMode::Goal_Left | PlayMode::Goal_Right)
    }
}

/// One value per foot sensor: `lf`, `rf` and the NAO type 4 toes `lf1`, `rf1`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Feet<T> {
    pub left: T,
    pub right: T,
    pub left_toe: T,
    pub right_toe: T,
}

impl<T> Feet<T> {
    pub(super) fn by_name(&mut self, name: &[u8]) -> Option<&mut T> {
        match name {
            b"lf" => Some(&mut self.left),
            b"rf" => Some(&mut self.right),
            b"lf1" => Some(&mut self.left_toe),
            b"rf1" => Some(&mut self.right_toe),
            _ => None,
        }
    }
}

impl<T> Feet<Option<T>> {
    /// Stores `v` for the foot sensor `name`: `false` if that one already holds a value. Other
    /// names are no foot sensor of the robots and are ignored.
    pub(super) fn set_once(&mut self, name: &[u8], v: T) -> bool {
        match self.by_name(name) {
            Some(Some(_)) => false,
            Some(slot) => {
                *slot = Some(v);
                true
            }
            None => true,
        }
    }
}

/// A SimSpark foot pressure reading.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frp {
    /// Centre of pressure in the foot frame, m.
    pub c: [f64; 3],
    /// Force, N (z ≈ the weight on this foot standing).
    pub f: [f64; 3],
}

/// One joint's reading. Absent when the message had no `HJ` for it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointReading {
    /// Degrees, raw server convention.
    pub angle: Option<f64>,
    /// Degrees per second (rcssservermj only; SimSpark sends no joint velocity).
    pub velocity: Option<f64>,
}

impl JointReading {
    /// Stores this message's reading: `false` if the joint already has one.
    pub(super) fn set_once(&mut self, angle: f64, velocity: Option<f64>) -> bool {
        let first = self.angle.is_none();
        if first {
            *self = JointReading { angle: Some(angle), velocity };
        }
        first
    }
}

/// Everything read from one message. Each field is `Some` exactly when the message carried it;
/// every `f64` in it is finite. Made by [`super::PerceptionParser::perception`] (sized for the robot)
/// and refilled in place by [`super::PerceptionParser::parse`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Perception {
    /// Server simulation time, s (`time now`). Count cycles rather than differencing it: rcssservermj
    /// truncates it (rcssservermj.md §4).
    pub time: Option<f64>,
    /// Game time, s (`GS t`).
    pub game_time: Option<f64>,
    pub play_mode: Option<PlayMode>,
    pub score_left: Option<u32>,
    pub score_right: Option<u32>,
    /// The agent's uniform number (SimSpark sends it once, shortly after init).
    pub unum: Option<u32>,
    /// The agent's side: SimSpark's `(team left|right)` (once), or rcssservermj's `tl`/`tr` equal
    /// to the team name the parser was made with.
    pub side: Option<Side>,
    /// Torso angular velocity, deg/s.
    pub gyro: Option<[f64; 3]>,
    /// Torso specific force, m/s².
    pub acc: Option<[f64; 3]>,
    /// Ground-truth torso position, m (rcssservermj).
    pub pos: Option<[f64; 3]>,
    /// Ground-truth torso orientation (w, x, y, z) (rcssservermj).
    pub quat: Option<[f64; 4]>,
    /// By joint id (`Robot::joints` order).
    pub joints: Vec<JointReading>,
    /// `HJ` parts naming a perceptor the robot does not have.
    pub unknown_joints: u32,
    /// rcssservermj touch sensors, N (the server truncates to whole newtons).
    pub touch: Feet<Option<f64>>,
    /// SimSpark foot pressure; absent while the foot is off the ground.
    pub frp: Feet<Option<Frp>>,
}

impl Perception {
    /// Marks every field absent, keeping the joint table's size (no allocation).
    pub fn clear(&mut self) {
        let Perception { time, game_time, play_mode, score_left, score_right, unum, side, gyro, acc, pos, quat, joints, unknown_joints, touch, frp } = self;
        (*time, *game_time, *play_mode, *score_left, *score_right, *unum, *side) = (None, None, None, None, None, None, None);
        (*gyro, *acc, *pos, *quat) = (None, None, None, None);
        joints.iter_mut().for_each(|j| *j = JointReading::default());
        *unknown_joints = 0;
        *touch = Feet::default();
        *frp = Feet::default();
    }

    /// How many of the robot's joints had no angle in this message.
    pub fn missing_joints(&self) -> usize {
        self.joints.iter().filter(|j| j.angle.is_none()).count()
    }
}

/// Why a message is not a perception. `offset` is a byte offset into the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {}", .kind.message())]
pub struct PerceptionError {
    pub offset: usize,
    pub kind: PerceptionErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PerceptionErrorKind {
    /// Not well-formed S-expressions.
    Syntax(SexpErrorKind),
    /// Something else than what a known part must hold here: the text says what was expected.
    Expected(&'static str),
    /// An atom that must be a finite number is not (or a count that must be a whole number ≥ 0).
    BadNumber(&'static str),
    /// A joint or foot reported twice in one message.
    Duplicate(&'static str),
    /// rcssservermj's `(error)`: the server failed to encode this cycle's perception.
    ServerError,
}

impl PerceptionErrorKind {
    /// What is wrong, as the error's message says it after the byte.
    fn message(self) -> String {
        match self {
            PerceptionErrorKind::Syntax(kind) => kind.message(),
            PerceptionErrorKind::Expected(what) => format!("expected {what}"),
            PerceptionErrorKind::BadNumber(what) => format!("{what} is not a finite number"),
            PerceptionErrorKind::Duplicate(what) => format!("{what} appears twice"),
            PerceptionErrorKind::ServerError => "the server sent `(error)` instead of a perception".to_string(),
        }
    }
}

impl From<SexpError> for PerceptionError {
    fn from(e: SexpError) -> PerceptionError {
        PerceptionError { offset: e.offset, kind: PerceptionErrorKind::Syntax(e.kind) }
    }
}
