//! Ground truth from a server's monitor stream: a scene-graph tracker per server dialect, fed one
//! frame (one length-prefixed payload) at a time.
//!
//! - SimSpark (docs/protocols/simspark.md §8): an environment list (the header on connect and
//!   before every full scene, `((time 0))` before a diff), then `(RSG 0 1)(<nodes>)` for a full
//!   scene or `(RDS 0 1)(<nodes>)` for a diff. A diff repeats the node structure depth first, with
//!   `(nd)` or `(nd <Type>)` for unchanged nodes and `(nd (SLT …))` for a changed transform.
//!   The ball is the transform holding the mesh `models/soccerball.obj`; a torso is the transform
//!   above the one holding `models/naobody<type>.obj`, whose `resetMaterials` carries
//!   `matNum<unum>` and `matLeft` / `matRight`.
//! - rcssservermj (docs/protocols/rcssservermj.md §11): one list
//!   `((RSMP 1 0)((gt 1 0)<t>)((sg 1 0)full|diff <root node>)((gs 1 0)…)[((ge 1 0)…)])`; the ball
//!   is the child of `(nd DSC(ball) …)`, a torso the child of `(nd DSC(agent <team> <unum>) …)`.
//!
//! A full scene teaches the tracker the structure (nodes in depth-first order, each with its
//! parent and its local column-major 4 × 4 transform); a diff must have exactly that structure and
//! only replaces transforms. A frame is applied whole or not at all: on any error the tracked
//! state is the one before the frame. A diff allocates nothing once the buffers are warm.
//!
//! Poses are given in world terms, one convention for both servers: x forward along the field
//! towards the right team's goal, y left, z up; a robot's orientation as the world directions of
//! its own forward, left and up axes (SimSpark's torso frame is x right, y forward, z up,
//! simspark.md §9; rcssservermj's T1 torso frame is x forward, y left, z up).

use super::perception::{Side, PLAY_MODES};
use super::sexp::{self, Scanner, SexpError, SexpErrorKind};
use crate::robot::Protocol;

mod read;
mod transform;

use transform::{mul, normalise};

/// The most nodes a full scene may have (SimSpark with one NAO has 61, rcssservermj with one T1
/// about 80; 22 robots stay far below).
pub const MAX_NODES: usize = 1 << 16;

/// The largest magnitude accepted in a transform: anything larger is a broken stream, not a
/// position on a field.
pub const MAX_COORD: f64 = 1e6;

/// The play modes both servers number alike: the first 19 of [`PLAY_MODES`], `BeforeKickOff`
/// (0) to `direct_free_kick_right` (18).
const SHARED_PLAY_MODES: usize = 19;

/// The play modes of SimSpark, in index order (simspark.md §8.2), used until the header names
/// them: the shared ones, then `pass_left`, `pass_right`.
pub const SIMSPARK_PLAY_MODES: [&str; 21] = numbering(19..21);

/// The play modes of rcssservermj, in index order (rcssservermj.md §11.3), used until a `ge`
/// part names them: the shared ones, then `penalty_kick_*` and `penalty_shoot_*`.
pub const RCSSMJ_PLAY_MODES: [&str; 23] = numbering(21..25);

/// A server's numbering of the play modes: the shared ones, then the names of `PLAY_MODES[own]`.
const fn numbering<const N: usize>(own: std::ops::Range<usize>) -> [&'static str; N] {
    assert!(N == SHARED_PLAY_MODES + (own.end - own.start));
    let mut out = [""; N];
    let mut k = 0;
    while k < N {
        out[k] = PLAY_MODES[if k < SHARED_PLAY_MODES { k } else { own.start + k - SHARED_PLAY_MODES }].0;
        k += 1;
    }
    out
}

/// A frame the tracker refused: what and at which byte. The tracked state is unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("byte {offset}: {}", .kind.message())]
pub struct SceneError {
    pub offset: usize,
    pub kind: SceneErrorKind,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SceneErrorKind {
    /// Not a well-formed S-expression.
    Sexp(SexpErrorKind),
    /// A diff arrived before any full scene.
    DiffBeforeFull,
    /// A diff whose node structure is not the one learnt from the last full scene: `at` is the
    /// depth-first index of the first node that differs, `nodes` the count in the full scene.
    StructureMismatch { at: usize, nodes: usize },
    /// A number that does not parse, is not finite, or exceeds [`MAX_COORD`].
    BadNumber,
    /// A transform without exactly 16 numbers.
    BadTransform,
    /// More than [`MAX_NODES`] nodes.
    TooManyNodes,
    /// Not the dialect's layout; says what was expected.
    Unexpected(&'static str),
}

impl SceneError {
    /// True when a fresh full scene would resynchronise the tracker (on SimSpark, send
    /// `(reqfullstate)`; rcssservermj sends one every 250 frames and after every join or leave).
    pub fn needs_full_scene(&self) -> bool {
        matches!(self.kind, SceneErrorKind::DiffBeforeFull | SceneErrorKind::StructureMismatch { .. })
    }
}

impl SceneErrorKind {
    /// What is wrong, as the error's message says it after the byte.
    fn message(&self) -> String {
        match self {
            SceneErrorKind::Sexp(k) => k.message(),
            SceneErrorKind::DiffBeforeFull => "a scene diff before any full scene".to_string(),
            SceneErrorKind::StructureMismatch { at, nodes } => {
                format!("the diff's node {at} does not match the structure of the last full scene ({nodes} nodes)")
            }
            SceneErrorKind::BadNumber => format!("not a finite number within ±{MAX_COORD}"),
            SceneErrorKind::BadTransform => "a transform needs exactly 16 numbers".to_string(),
            SceneErrorKind::TooManyNodes => format!("more than {MAX_NODES} scene nodes"),
            SceneErrorKind::Unexpected(what) => format!("expected {what}"),
        }
    }
}

impl From<SexpError> for SceneError {
    fn from(e: SexpError) -> SceneError {
        SceneError { offset: e.offset, kind: SceneErrorKind::Sexp(e.kind) }
    }
}

/// What a frame held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A full scene: the structure was (re)learnt.
    Full,
    /// A diff applied to the known structure.
    Diff,
    /// Only game state (no scene graph).
    StateOnly,
}

/// One robot's torso in world terms.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotPose {
    /// From `matLeft` / `matRight` (SimSpark) or the team name against `team_left` /
    /// `team_right` (rcssservermj); `None` while unknown.
    pub side: Option<Side>,
    /// rcssservermj's team name (empty on SimSpark, which names no team in the scene).
    pub team: String,
    pub unum: u32,
    /// The torso's world position, metres.
    pub pos: [f64; 3],
    /// The world directions of the robot's forward, left and up axes (unit vectors).
    pub forward: [f64; 3],
    pub left: [f64; 3],
    pub up: [f64; 3],
}

impl RobotPose {
    /// Heading in degrees, (−180, 180]: 0 faces +x, 90 faces +y (world terms, both servers).
    pub fn yaw_deg(&self) -> f64 {
        self.forward[1].atan2(self.forward[0]).to_degrees()
    }

    /// The angle between the torso's up axis and the world's, degrees (0 upright, 90 lying).
    pub fn tilt_deg(&self) -> f64 {
        self.up[2].clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// The tracked state after the last frame applied.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Frames applied (full scenes, diffs and state-only frames).
    pub frames: u64,
    /// Full scenes applied.
    pub full_scenes: u64,
    /// rcssservermj's simulation time `gt` (SimSpark's monitor stream gives none).
    pub sim_time: Option<f64>,
    /// The game clock (`time`; frozen in BeforeKickOff on both servers).
    pub play_time: Option<f64>,
    /// The play mode's index into [`Scene::play_modes`].
    pub play_mode: Option<u32>,
    /// The play-mode names in index order: from the stream, else the dialect's documented list.
    pub play_modes: Vec<String>,
    pub team_left: Option<String>,
    pub team_right: Option<String>,
    pub score_left: Option<u32>,
    pub score_right: Option<u32>,
    /// The ball's centre in world coordinates, once a full scene has shown it.
    pub ball: Option<[f64; 3]>,
    /// Every robot of the last full scene, in scene order.
    pub robots: Vec<RobotPose>,
}

impl Scene {
    /// The play mode's name, when its index is in the list.
    pub fn play_mode_name(&self) -> Option<&str> {
        self.play_modes.get(self.play_mode? as usize).map(String::as_str)
    }

    /// The robot with this side and uniform number.
    pub fn robot(&self, side: Side, unum: u32) -> Option<&RobotPose> {
        self.robots.iter().find(|r| r.side == Some(side) && r.unum == unum)
    }
}

const IDENTITY: [f64; 16] = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];

/// No parent: the scene's virtual root, node 0.
const NO_PARENT: u32 = u32::MAX;

/// What a node is, learnt from a full scene.
#[derive(Clone, Debug, PartialEq)]
enum Role {
    Plain,
    /// A mesh `models/soccerball.obj` (SimSpark).
    BallMesh,
    /// A mesh `models/naobody<type>.obj` with its materials (SimSpark).
    NaoBody {
        unum: Option<u32>,
        side: Option<Side>,
    },
    /// `(nd DSC(ball) …)` (rcssservermj).
    BallDsc,
    /// `(nd DSC(agent <team> <unum>) …)` (rcssservermj).
    AgentDsc {
        team: String,
        unum: u32,
    },
}

/// A tracked robot: the node of its torso transform.
#[derive(Clone, Debug)]
struct Tracked {
    node: u32,
    /// SimSpark's torso frame is x right, y forward: columns reorder.
    simspark_axes: bool,
}

/// The staged game state of one frame, applied only when the whole frame is good.
#[derive(Clone, Debug, Default)]
struct StagedState {
    sim_time: Option<f64>,
    play_time: Option<f64>,
    play_mode: Option<u32>,
    score_left: Option<u32>,
    score_right: Option<u32>,
    play_modes: Option<Vec<String>>,
    team_left: Option<String>,
    team_right: Option<String>,
}

/// A full scene being read.
#[derive(Debug, Default)]
struct Building {
    parent: Vec<u32>,
    local: Vec<[f64; 16]>,
    roles: Vec<Role>,
    /// Each node's first child, for the DSC nodes of rcssservermj.
    first_child: Vec<u32>,
}

/// Tracks one server's monitor stream. See the module documentation.
#[derive(Clone, Debug)]
pub struct SceneTracker {
    dialect: Protocol,
    /// Learnt structure: parent of each node (depth-first order; node 0 is the virtual root).
    parent: Vec<u32>,
    local: Vec<[f64; 16]>,
    ball: Option<u32>,
    tracked: Vec<Tracked>,
    /// A diff's new transforms, committed when the whole diff is good.
    pending: Vec<(u32, [f64; 16])>,
    /// The open nodes while reading a diff.
    stack: Vec<u32>,
    staged: StagedState,
    scene: Scene,
}

impl SceneTracker {
    pub fn new(dialect: Protocol) -> SceneTracker {
        let modes: &[&str] = match dialect {
            Protocol::Simspark => &SIMSPARK_PLAY_MODES,
            Protocol::Rcssmj => &RCSSMJ_PLAY_MODES,
        };
        SceneTracker {
            dialect,
            parent: Vec::new(),
            local: Vec::new(),
            ball: None,
            tracked: Vec::new(),
            pending: Vec::new(),
            stack: Vec::new(),
            staged: StagedState::default(),
            scene: Scene { play_modes: modes.iter().map(|m| m.to_string()).collect(), ..Scene::default() },
        }
    }

    pub fn dialect(&self) -> Protocol {
        self.dialect
    }

    /// The state after the last frame applied.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Whether a full scene has been learnt (diffs can be applied).
    pub fn has_structure(&self) -> bool {
        !self.parent.is_empty()
    }

    /// Applies one frame's payload. On error nothing changes.
    pub fn apply(&mut self, frame: &[u8]) -> Result<FrameKind, SceneError> {
        self.staged = StagedState::default();
        self.pending.clear();
        let mut sc = Scanner::new(frame);
        let result = match self.dialect {
            Protocol::Simspark => self.read_simspark(&mut sc),
            Protocol::Rcssmj => self.read_rcssmj(&mut sc),
        };
        let (kind, built) = result?;
        // Commit.
        match built {
            Some(b) => self.learn(b),
            None => {
                for (i, m) in self.pending.drain(..) {
                    self.local[i as usize] = m;
                }
            }
        }
        let st = std::mem::take(&mut self.staged);
        let s = &mut self.scene;
        s.frames += 1;
        if kind == FrameKind::Full {
            s.full_scenes += 1;
        }
        if st.sim_time.is_some() {
            s.sim_time = st.sim_time;
        }
        if st.play_time.is_some() {
            s.play_time = st.play_time;
        }
        if st.play_mode.is_some() {
            s.play_mode = st.play_mode;
        }
        if st.score_left.is_some() {
            s.score_left = st.score_left;
        }
        if st.score_right.is_some() {
            s.score_right = st.score_right;
        }
        if let Some(m) = st.play_modes {
            s.play_modes = m;
        }
        if st.team_left.is_some() {
            s.team_left = st.team_left;
        }
        if st.team_right.is_some() {
            s.team_right = st.team_right;
        }
        if kind != FrameKind::StateOnly {
            self.update_poses();
        }
        if kind == FrameKind::Full {
            self.resolve_sides();
        }
        Ok(kind)
    }

    fn learn(&mut self, b: Building) {
        self.parent = b.parent;
        self.local = b.local;
        self.ball = None;
        self.tracked.clear();
        self.scene.robots.clear();
        for (i, role) in b.roles.iter().enumerate() {
            match role {
                Role::Plain => {}
                Role::BallMesh => self.ball = Some(i as u32),
                Role::BallDsc => {
                    if b.first_child[i] != NO_PARENT {
                        self.ball = Some(b.first_child[i]);
                    }
                }
                Role::NaoBody { unum, side } => {
                    // The mesh's transform, then the torso above it.
                    let p = self.parent[i];
                    let torso = if p == NO_PARENT { NO_PARENT } else { self.parent[p as usize] };
                    if torso != NO_PARENT && torso != 0 {
                        self.tracked.push(Tracked { node: torso, simspark_axes: true });
                        self.scene.robots.push(RobotPose {
                            side: *side,
                            team: String::new(),
                            unum: unum.unwrap_or(0),
                            pos: [0.0; 3],
                            forward: [0.0; 3],
                            left: [0.0; 3],
                            up: [0.0; 3],
                        });
                    }
                }
                Role::AgentDsc { team, unum } => {
                    let c = b.first_child[i];
                    if c != NO_PARENT {
                        self.tracked.push(Tracked { node: c, simspark_axes: false });
                        self.scene.robots.push(RobotPose {
                            side: None,
                            team: team.clone(),
                            unum: *unum,
                            pos: [0.0; 3],
                            forward: [0.0; 3],
                            left: [0.0; 3],
                            up: [0.0; 3],
                        });
                    }
                }
            }
        }
        if self.ball.is_none() {
            self.scene.ball = None;
        }
    }

    fn resolve_sides(&mut self) {
        let (l, r) = (self.scene.team_left.clone(), self.scene.team_right.clone());
        for robot in &mut self.scene.robots {
            if robot.team.is_empty() {
                continue;
            }
            robot.side = if robot.team == "Left" || l.as_deref() == Some(robot.team.as_str()) {
                Some(Side::Left)
            } else if robot.team == "Right" || r.as_deref() == Some(robot.team.as_str()) {
                Some(Side::Right)
            } else {
                None
            };
        }
    }

    /// The world transform of node `i`: the product of the local transforms from the root down.
    fn world(&self, i: u32) -> [f64; 16] {
        let mut chain = [0u32; sexp::MAX_DEPTH + 1];
        let mut n = 0;
        let mut at = i;
        while at != NO_PARENT && n < chain.len() {
            chain[n] = at;
            n += 1;
            at = self.parent[at as usize];
        }
        let mut m = IDENTITY;
        for &c in chain[..n].iter().rev() {
            m = mul(&m, &self.local[c as usize]);
        }
        m
    }

    fn update_poses(&mut self) {
        if let Some(b) = self.ball {
            let w = self.world(b);
            self.scene.ball = Some([w[12], w[13], w[14]]);
        }
        for k in 0..self.tracked.len() {
            let t = &self.tracked[k];
            let w = self.world(t.node);
            let col = |c: usize| normalise([w[4 * c], w[4 * c + 1], w[4 * c + 2]]);
            let (forward, left) = if t.simspark_axes {
                let right = col(0);
                (col(1), [-right[0], -right[1], -right[2]])
            } else {
                (col(0), col(1))
            };
            let r = &mut self.scene.robots[k];
            r.pos = [w[12], w[13], w[14]];
            r.forward = forward;
            r.left = left;
            r.up = col(2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The seed scenes of the `monitor` fuzz target (fuzz/fuzz_targets/monitor.rs).
    const SIMSPARK_FULL: &[u8] = b"((time 0)(play_mode 0))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0.042 1)(nd StaticMesh (load models/soccerball.obj)))(nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd TRF (SLT 0 -1 0 0 1 0 0 0 0 0 1 0 -3 1 0.38 1)(nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd StaticMesh (load models/naobody0.obj) (resetMaterials matNum2 matLeft))))))";
    const RCSSMJ_FULL: &[u8] = b"((RSMP 1 0)((gt 1 0)1.00)((sg 1 0)full(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd DSC(ball)(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0.11 1)))(nd DSC(agent A 1)(nd TRF(SLT 1 0 0 0 0 1 0 0 0 0 1 0 -2 1 0.67 1)(nd)))))((gs 1 0)(time 0)(play_mode 0)(team_left A)(team_right B)))";

    #[test]
    fn each_server_numbers_the_shared_play_modes_alike_then_its_own() {
        assert_eq!(SIMSPARK_PLAY_MODES[..SHARED_PLAY_MODES], RCSSMJ_PLAY_MODES[..SHARED_PLAY_MODES]);
        assert_eq!((SIMSPARK_PLAY_MODES[3], SIMSPARK_PLAY_MODES[12], SIMSPARK_PLAY_MODES[18]), ("PlayOn", "GameOver", "direct_free_kick_right"));
        assert_eq!(SIMSPARK_PLAY_MODES[SHARED_PLAY_MODES..], ["pass_left", "pass_right"]);
        assert_eq!(RCSSMJ_PLAY_MODES[SHARED_PLAY_MODES..], ["penalty_kick_left", "penalty_kick_right", "penalty_shoot_left", "penalty_shoot_right"]);
    }

    #[test]
    fn simspark_torso_axes_are_read_as_right_forward_up() {
        let mut t = SceneTracker::new(Protocol::Simspark);
        assert_eq!(t.apply(SIMSPARK_FULL).unwrap(), FrameKind::Full);
        let r = &t.scene().robots[0];
        assert_eq!((r.side, r.unum), (Some(Side::Left), 2));
        assert_eq!(r.pos, [-3.0, 1.0, 0.38]);
        // Column 0 (the model's right) is −y, column 1 (forward) is +x: facing +x, left is +y.
        assert_eq!((r.forward, r.left, r.up), ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]));
        assert_eq!(r.yaw_deg(), 0.0);
        assert_eq!(t.scene().ball, Some([0.0, 0.0, 0.042]));
    }

    #[test]
    fn rcssservermj_seed_scene_resolves_the_side_from_the_team_name() {
        let mut t = SceneTracker::new(Protocol::Rcssmj);
        assert_eq!(t.apply(RCSSMJ_FULL).unwrap(), FrameKind::Full);
        let s = t.scene();
        assert_eq!(s.robot(Side::Left, 1).map(|r| r.pos), Some([-2.0, 1.0, 0.67]));
        assert_eq!(s.ball, Some([0.0, 0.0, 0.11]));
        assert_eq!((s.sim_time, s.play_mode_name()), (Some(1.0), Some("BeforeKickOff")));
        assert_eq!(t.parent.len(), 7, "the root and six nodes");
    }

    #[test]
    fn matrices_compose_column_major() {
        // A translation by (1, 2, 3) after a rotation of 90° about z: (1, 0, 0) → (1, 3, 3).
        let shift = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 3.0, 1.0];
        let rot = [0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let point = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let m = mul(&mul(&shift, &rot), &point);
        assert_eq!([m[12], m[13], m[14]], [1.0, 3.0, 3.0]);
    }
}
