//! The record of a run: the one JSON document `mdlc view` reads (docs/viewer.md), made by
//! [`Recorder`] as a run goes, and read back and checked by [`Record::read`].

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::metrics::{Fall, TimedPose};
use crate::robot::mjcf::{self, Model, Shape};
use crate::robot::{Protocol, Robot};
use crate::runtime::Commands;

/// The `format` of every record.
pub const FORMAT: &str = "mdlc-record";
/// The version this mdlc writes and reads.
pub const VERSION: u32 = 1;

/// A run as `mdlc view` replays it. Every time is in seconds since the run's start; angles in
/// degrees; positions in metres, in the world frame (x along the field, z up); quaternions
/// `[w, x, y, z]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// What ran: the behavior files, in order.
    pub title: String,
    pub producer: Producer,
    /// `rcssservermj`, `simspark`, or `ideal plant` (`mdlc trace`).
    pub server: String,
    /// The robot's name (`nao`, `t1`).
    pub robot: String,
    /// The robot's kinematic model, if mdlc has one for it.
    pub model: Option<ModelOf>,
    /// The robot's joints, in the order of each frame's angles.
    pub joints: Vec<RecordJoint>,
    pub field: Field,
    pub frames: Frames,
    pub events: Vec<Event>,
}

/// Which command made the record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Producer {
    Run,
    Eval,
    Trace,
}

/// A kinematic model as the page poses it: the body tree, its hinges and primitive geoms, read
/// from the robot's MJCF ([`mjcf::Model`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelOf {
    /// Parents before children; `bodies[0]` is the root, the torso.
    pub bodies: Vec<ModelBody>,
    pub joints: Vec<ModelJoint>,
    pub geoms: Vec<ModelGeom>,
    /// The model's root frame in the frame the torso's orientation is recorded in (the NAO's
    /// torso frame has y forward, the model's x).
    pub root_turn: [f64; 4],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelBody {
    pub name: String,
    pub parent: Option<usize>,
    /// The body's frame in its parent's at zero joint angles.
    pub pos: [f64; 3],
    pub quat: [f64; 4],
    /// Its hinges (indices into [`ModelOf::joints`]), in the order they turn it.
    pub joints: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelJoint {
    pub name: String,
    /// Unit axis and anchor, in its body's frame.
    pub axis: [f64; 3],
    pub pos: [f64; 3],
    /// The angle at which the body has its offset pose, degrees.
    #[serde(rename = "ref")]
    pub reference: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelGeom {
    pub body: usize,
    /// `box`, `sphere`, `capsule`, `cylinder` or `ellipsoid`.
    pub shape: String,
    /// MuJoCo's size: radius or half-lengths.
    pub size: [f64; 3],
    /// The geom's frame in its body's (capsules and cylinders along z).
    pub pos: [f64; 3],
    pub quat: [f64; 4],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordJoint {
    pub name: String,
    /// The model's joint it is ([`ModelOf::joints`]), if the model has it.
    pub model: Option<usize>,
    /// Its range, degrees.
    pub min: f64,
    pub max: f64,
}

/// The field the run was on (m): the server's own dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Field {
    pub length: f64,
    pub width: f64,
    pub goal_width: f64,
    pub goal_depth: f64,
    pub goal_height: f64,
    pub penalty_length: f64,
    pub penalty_width: f64,
    pub center_radius: f64,
    pub ball_radius: f64,
}

impl Field {
    /// SimSpark rcssserver3d 0.7.3's NAO soccer field (naosoccersim.rb: 30 × 20 m, goals 2.1 m
    /// wide, the penalty area 1.8 m deep and 3.9 m wider than the goal; the ball 0.042 m).
    pub const SIMSPARK: Field = Field {
        length: 30.0,
        width: 20.0,
        goal_width: 2.1,
        goal_depth: 0.6,
        goal_height: 0.8,
        penalty_length: 1.8,
        penalty_width: 6.0,
        center_radius: 2.0,
        ball_radius: 0.042,
    };
    /// rcssservermj 0.2.1's default field (FIFA 7 vs 7: 55 × 36 m, goals 3.66 m wide, the
    /// penalty area 9 × 16.5 m; the ball 0.11 m).
    pub const RCSSSERVERMJ: Field = Field {
        length: 55.0,
        width: 36.0,
        goal_width: 3.66,
        goal_depth: 1.0,
        goal_height: 1.83,
        penalty_length: 9.0,
        penalty_width: 16.5,
        center_radius: 5.5,
        ball_radius: 0.11,
    };

    pub fn of(protocol: Protocol) -> Field {
        match protocol {
            Protocol::Simspark => Field::SIMSPARK,
            Protocol::Rcssmj => Field::RCSSSERVERMJ,
        }
    }
}

/// Per frame (one per control cycle) what was measured and commanded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Frames {
    pub t: Vec<f64>,
    /// The torso's world pose `[x, y, z, w, qx, qy, qz]`, where it is known.
    pub torso: Vec<Option<[f64; 7]>>,
    /// Measured angles, by [`Record::joints`].
    pub angles: Vec<Vec<Option<f64>>>,
    /// Targets where the joint was commanded; absent when nothing was commanded.
    pub targets: Option<Vec<Vec<Option<f64>>>>,
    /// The ball's centre; absent without a ball.
    pub ball: Option<Vec<Option<[f64; 3]>>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub t: f64,
    pub kind: EventKind,
    pub label: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// A behavior started.
    Behavior,
    /// A phase (slot, step sequence, wait, gait) started.
    Phase,
    /// The robot fell.
    Fall,
}

/// Why a file is not a record `mdlc view` can show.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error("cannot read `{path}`: {reason}")]
    Read { path: String, reason: String },
    #[error("`{path}` is not JSON: {reason}")]
    NotJson { path: String, reason: String },
    #[error(
        "`{path}` is not an mdlc record: {reason} (write one with `mdlc run --record FILE.json`, `mdlc eval --record DIR` or `mdlc trace --record FILE.json`)"
    )]
    NotRecord { path: String, reason: String },
    #[error("`{path}` is a record of version {version}; this mdlc reads version {VERSION}")]
    Version { path: String, version: u32 },
    #[error("`{path}`: {reason}")]
    Invalid { path: String, reason: String },
}

/// Rounds to `digits` decimals: what a record keeps (0.1 mm, 0.001°) and no more, which keeps
/// the page of a long run small.
fn round(v: f64, digits: i32) -> f64 {
    let k = 10f64.powi(digits);
    (v * k).round() / k
}

fn round_all<const N: usize>(v: [f64; N], digits: i32) -> [f64; N] {
    v.map(|c| round(c, digits))
}

/// Poses to 10 µm (and quaternions to 1e-5); angles to 0.001°; times to 0.1 ms.
const POSE_DIGITS: i32 = 5;
const ANGLE_DIGITS: i32 = 3;
const TIME_DIGITS: i32 = 4;

impl ModelOf {
    /// The model of `robot` mdlc can read, if it has one ([`Robot::kinematic_model`]), with
    /// the turn from its root frame into the torso frame `robot` records.
    pub fn of(robot: &Robot, model: &Model) -> ModelOf {
        let turn = robot.torso_forward.model_turn();
        let iso = |i: &Isometry3<f64>| (round_all(i.translation.vector.into(), 6), quat_array(&i.rotation));
        let bodies = model
            .bodies
            .iter()
            .map(|b| {
                let (pos, quat) = iso(&b.offset);
                ModelBody { name: b.name.clone(), parent: b.parent, pos, quat, joints: b.joints.clone() }
            })
            .collect();
        let joints = model
            .joints
            .iter()
            .map(|j| ModelJoint {
                name: j.name.clone(),
                axis: round_all(j.axis.into_inner().into(), 9),
                pos: round_all(j.pos.into(), 6),
                reference: round(j.reference.to_degrees(), 6),
            })
            .collect();
        let geoms = model
            .geoms
            .iter()
            .map(|g| {
                let (pos, quat) = iso(&g.offset);
                ModelGeom { body: g.body, shape: shape_name(g.shape).to_string(), size: round_all(g.size, 6), pos, quat }
            })
            .collect();
        ModelOf { bodies, joints, geoms, root_turn: quat_array(&turn) }
    }

    /// The model again as mdlc's kinematics takes it (no masses: nothing here weighs).
    pub fn to_model(&self) -> Result<Model, String> {
        let mut m = Model { name: String::new(), bodies: Vec::new(), joints: Vec::new(), sites: Vec::new(), geoms: Vec::new() };
        for (i, b) in self.bodies.iter().enumerate() {
            match b.parent {
                Some(p) if p >= i => return Err(format!("body {i} (`{}`) comes before its parent {p}", b.name)),
                None if i > 0 => return Err(format!("body {i} (`{}`) has no parent; only the first body is the root", b.name)),
                _ => {}
            }
            if let Some(&j) = b.joints.iter().find(|&&j| j >= self.joints.len()) {
                return Err(format!("body `{}` names joint {j}; the model has {}", b.name, self.joints.len()));
            }
            m.bodies.push(mjcf::Body {
                name: b.name.clone(),
                parent: b.parent,
                offset: isometry(b.pos, b.quat)?,
                joints: b.joints.clone(),
                mass: 0.0,
                com: Vector3::zeros(),
            });
        }
        for (i, j) in self.joints.iter().enumerate() {
            let body = self.bodies.iter().position(|b| b.joints.contains(&i)).ok_or_else(|| format!("no body has joint {i} (`{}`)", j.name))?;
            let axis = Unit::try_new(Vector3::from(j.axis), 1e-9).filter(|_| j.axis.iter().all(|c| c.is_finite()));
            let axis = axis.ok_or_else(|| format!("joint `{}` has no axis", j.name))?;
            if !j.pos.iter().chain([&j.reference]).all(|c| c.is_finite()) {
                return Err(format!("joint `{}` has a coordinate that is not a number", j.name));
            }
            m.joints.push(mjcf::Joint { name: j.name.clone(), body, axis, pos: j.pos.into(), range: None, reference: j.reference.to_radians(), line: 0 });
        }
        for g in &self.geoms {
            if g.body >= self.bodies.len() {
                return Err(format!("a geom is on body {}; the model has {}", g.body, self.bodies.len()));
            }
            let shape = shape_of(&g.shape).ok_or_else(|| format!("a geom has shape `{}`, not box, sphere, capsule, cylinder or ellipsoid", g.shape))?;
            if !g.size.iter().all(|c| c.is_finite() && *c >= 0.0) {
                return Err("a geom's size is negative or not a number".to_string());
            }
            m.geoms.push(mjcf::Geom { name: String::new(), body: g.body, shape, offset: isometry(g.pos, g.quat)?, size: g.size, mass: 0.0 });
        }
        unit_quaternion(self.root_turn).ok_or("root_turn is not a rotation")?;
        Ok(m)
    }
}

fn shape_name(s: Shape) -> &'static str {
    match s {
        Shape::Sphere => "sphere",
        Shape::Capsule => "capsule",
        Shape::Cylinder => "cylinder",
        Shape::Box => "box",
        Shape::Ellipsoid => "ellipsoid",
    }
}

fn shape_of(name: &str) -> Option<Shape> {
    [Shape::Sphere, Shape::Capsule, Shape::Cylinder, Shape::Box, Shape::Ellipsoid].into_iter().find(|&s| shape_name(s) == name)
}

fn quat_array(q: &UnitQuaternion<f64>) -> [f64; 4] {
    round_all([q.w, q.i, q.j, q.k], 9)
}

/// A unit quaternion from `[w, x, y, z]` that is one to within rounding (a server's, given to
/// three decimals, is up to 2e-3 off), normalised.
fn unit_quaternion([w, x, y, z]: [f64; 4]) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(w, x, y, z);
    let n = q.norm();
    (n.is_finite() && (n - 1.0).abs() < 1e-2).then(|| UnitQuaternion::from_quaternion(q))
}

fn isometry(pos: [f64; 3], quat: [f64; 4]) -> Result<Isometry3<f64>, String> {
    let r = unit_quaternion(quat).ok_or_else(|| format!("{quat:?} is not a rotation"))?;
    if !pos.iter().all(|c| c.is_finite()) {
        return Err("a position is not a number".to_string());
    }
    Ok(Isometry3::from_parts(Translation3::from(Vector3::from(pos)), r))
}

impl Record {
    /// Reads and checks a record file.
    pub fn read(path: &str) -> Result<Record, RecordError> {
        let text = std::fs::read_to_string(path).map_err(|e| RecordError::Read { path: path.to_string(), reason: e.to_string() })?;
        Record::parse(&text, path)
    }

    /// Reads and checks a record (`path` names it in errors).
    pub fn parse(text: &str, path: &str) -> Result<Record, RecordError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| RecordError::NotJson { path: path.to_string(), reason: e.to_string() })?;
        let not_record = |reason: String| RecordError::NotRecord { path: path.to_string(), reason };
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => return Err(not_record(format!("its format is `{other}`, not `{FORMAT}`"))),
            None => return Err(not_record(format!("it has no \"format\": \"{FORMAT}\""))),
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == u64::from(VERSION) => {}
            Some(v) => return Err(RecordError::Version { path: path.to_string(), version: u32::try_from(v).unwrap_or(u32::MAX) }),
            None => return Err(not_record("it has no version".to_string())),
        }
        let record: Record = serde_json::from_value(value).map_err(|e| RecordError::Invalid { path: path.to_string(), reason: e.to_string() })?;
        record.check().map_err(|reason| RecordError::Invalid { path: path.to_string(), reason })?;
        Ok(record)
    }

    /// Whether its parts fit each other: one entry per frame in every per-frame list, one angle
    /// per joint, times that increase, finite numbers, a model whose indices point at what it has.
    pub fn check(&self) -> Result<(), String> {
        let f = &self.frames;
        let n = f.t.len();
        let per_frame = |name: &str, len: usize| if len == n { Ok(()) } else { Err(format!("{n} frame times but {len} {name}")) };
        per_frame("torso poses", f.torso.len())?;
        per_frame("angle lists", f.angles.len())?;
        if let Some(t) = &f.targets {
            per_frame("target lists", t.len())?;
        }
        if let Some(b) = &f.ball {
            per_frame("ball positions", b.len())?;
        }
        if let Some(k) = f.t.iter().position(|t| !t.is_finite()) {
            return Err(format!("frame {k}'s time is not a number"));
        }
        if let Some(k) = f.t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!("frame {}'s time {} s is not after the one before ({} s)", k + 1, f.t[k + 1], f.t[k]));
        }
        let joints = self.joints.len();
        for (name, lists) in [("angles", Some(&f.angles)), ("targets", f.targets.as_ref())] {
            if let Some((k, l)) = lists.into_iter().flatten().enumerate().find(|(_, l)| l.len() != joints) {
                return Err(format!("frame {k} has {} {name}; the record has {joints} joints", l.len()));
            }
        }
        let finite = |v: &[f64]| v.iter().all(|c| c.is_finite());
        let values = f.angles.iter().chain(f.targets.iter().flatten()).flatten().flatten();
        if values.clone().any(|a| !a.is_finite()) {
            return Err("a joint angle or target is not a number".to_string());
        }
        if let Some(k) = f.torso.iter().position(|p| p.is_some_and(|p| !finite(&p) || unit_quaternion([p[3], p[4], p[5], p[6]]).is_none())) {
            return Err(format!("frame {k}'s torso pose is not a position and a unit quaternion"));
        }
        if f.ball.iter().flatten().flatten().any(|b| !finite(b)) {
            return Err("a ball position is not a number".to_string());
        }
        if self.events.iter().any(|e| !e.t.is_finite()) {
            return Err("an event's time is not a number".to_string());
        }
        if let Some(m) = &self.model {
            m.to_model().map_err(|e| format!("its model: {e}"))?;
            if let Some((j, k)) = self.joints.iter().find_map(|j| j.model.filter(|&k| k >= m.joints.len()).map(|k| (j, k))) {
                return Err(format!("joint `{}` is model joint {k}; the model has {}", j.name, m.joints.len()));
            }
        }
        Ok(())
    }

    /// The world position of every model body's origin at frame `k`, by mdlc's forward
    /// kinematics (`robot::kinematics`): what the page draws there. `None` without a model, a
    /// torso pose at or before `k`, or such a frame.
    pub fn bodies_at(&self, k: usize) -> Option<Vec<(String, [f64; 3])>> {
        let model = self.model.as_ref()?;
        let m = model.to_model().ok()?;
        let p = self.frames.torso.get(..=k)?.iter().rev().find_map(|p| *p).or_else(|| self.frames.torso.iter().find_map(|p| *p))?;
        let mut angles = m.zero_angles();
        for (j, a) in self.joints.iter().zip(&self.frames.angles[k]) {
            if let (Some(mj), Some(a)) = (j.model, a) {
                angles[mj] = *a;
            }
        }
        let poses = m.forward(&angles).ok()?;
        let torso = Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), unit_quaternion([p[3], p[4], p[5], p[6]])?);
        let root = torso * unit_quaternion(model.root_turn)?;
        let world = |pose: &Isometry3<f64>| (root * pose).transform_point(&Point3::origin());
        Some(m.bodies.iter().zip(&poses.bodies).map(|(b, pose)| (b.name.clone(), world(pose).coords.into())).collect())
    }

    /// The record as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// Makes a [`Record`] as a run goes: a frame per cycle, the paths of the torso and ball given
/// as they are known (SimSpark's only after the run, from the monitor), events on the way.
pub struct Recorder {
    record: Record,
    /// Per behavior in the order they run: its name and each phase's label.
    behaviors: Vec<(String, Vec<String>)>,
    /// The stage and phase of the last frame.
    last: Option<(usize, usize)>,
}

impl Recorder {
    /// A record of `robot` running `behaviors` (name and phase labels, [`phase_labels`]) on
    /// `server`, the field of `robot`'s protocol, and the model `model` if given.
    pub fn new(producer: Producer, server: &str, robot: &Robot, model: Option<&Model>, behaviors: Vec<(String, Vec<String>)>) -> Recorder {
        let of = model.map(|m| ModelOf::of(robot, m));
        let joints =
            robot.joints.iter().map(|j| RecordJoint { name: j.name.clone(), model: model.and_then(|m| j.in_model(m)), min: j.min, max: j.max }).collect();
        let title = behaviors.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" then ");
        let record = Record {
            format: FORMAT.to_string(),
            version: VERSION,
            title,
            producer,
            server: server.to_string(),
            robot: robot.name.clone(),
            model: of,
            joints,
            field: Field::of(robot.server.protocol),
            frames: Frames::default(),
            events: Vec::new(),
        };
        Recorder { record, behaviors, last: None }
    }

    /// One cycle at `t`: the measured angles (by joint id) and what the engine commanded (its
    /// targets, and when a behavior or a phase started).
    pub fn cycle(&mut self, t: f64, angles: &[f64], c: &Commands) {
        let t = round(t, TIME_DIGITS);
        if !t.is_finite() || self.record.frames.t.last().is_some_and(|&last| t <= last) {
            return;
        }
        let f = &mut self.record.frames;
        f.t.push(t);
        f.torso.push(None);
        f.angles.push(angles.iter().map(|&a| a.is_finite().then(|| round(a, ANGLE_DIGITS))).collect());
        f.targets
            .get_or_insert_with(Vec::new)
            .push(c.joints.iter().map(|j| (j.active && j.target.is_finite()).then(|| round(j.target, ANGLE_DIGITS))).collect());
        let now = (c.stage, c.phase);
        if c.stage < self.behaviors.len() && self.last != Some(now) {
            let (name, phases) = &self.behaviors[c.stage];
            if self.last.is_none_or(|(s, _)| s != c.stage) {
                self.record.events.push(Event { t, kind: EventKind::Behavior, label: name.clone() });
            }
            let phase = phases.get(c.phase).cloned().unwrap_or_else(|| format!("phase {}", c.phase + 1));
            self.record.events.push(Event { t, kind: EventKind::Phase, label: format!("{phase} of {}", file_name(name)) });
        }
        self.last = Some(now);
    }

    /// Frames every cycle until `end` (s) in which the robot holds the last frame's angles and
    /// targets (after its behaviors ended, while the ball rolls on).
    pub fn hold_until(&mut self, end: f64) {
        let f = &mut self.record.frames;
        let (Some(&last), Some(angles)) = (f.t.last(), f.angles.last().cloned()) else { return };
        let targets = f.targets.as_ref().and_then(|t| t.last().cloned());
        let mut t = last;
        while t + crate::runtime::CYCLE <= end + 1e-9 {
            t = round(t + crate::runtime::CYCLE, TIME_DIGITS);
            f.t.push(t);
            f.torso.push(None);
            f.angles.push(angles.clone());
            if let (Some(all), Some(row)) = (f.targets.as_mut(), &targets) {
                all.push(row.clone());
            }
        }
    }

    /// The torso's path: each frame gets the last pose at or before it (within a cycle).
    pub fn torso_path(&mut self, poses: &[TimedPose]) {
        let f = &mut self.record.frames;
        // A pose that is not one (a damaged perception) is left out, not written.
        let pose = |&(t, p, q): &TimedPose| {
            let q = unit_quaternion(q).filter(|_| p.iter().all(|c| c.is_finite()))?;
            Some((t, round_all([p[0], p[1], p[2], q.w, q.i, q.j, q.k], POSE_DIGITS)))
        };
        fill(&f.t, &mut f.torso, poses.iter().filter_map(pose));
    }

    /// The torso held at one pose throughout (the ideal plant's robot, which does not move).
    pub fn torso_fixed(&mut self, pos: [f64; 3], quat: [f64; 4]) {
        let p = [pos[0], pos[1], pos[2], quat[0], quat[1], quat[2], quat[3]];
        self.record.frames.torso.iter_mut().for_each(|t| *t = Some(p));
    }

    /// The ball's path, as [`Recorder::torso_path`].
    pub fn ball_path(&mut self, balls: &[(f64, [f64; 3])]) {
        if balls.is_empty() {
            return;
        }
        let f = &mut self.record.frames;
        let ball = f.ball.get_or_insert_with(|| vec![None; f.t.len()]);
        fill(&f.t, ball, balls.iter().filter(|(_, b)| b.iter().all(|c| c.is_finite())).map(|&(t, b)| (t, round_all(b, POSE_DIGITS))));
    }

    /// The robot fell at `t`.
    pub fn fall(&mut self, t: f64, how: Fall) {
        self.record.events.push(Event { t: round(t, TIME_DIGITS), kind: EventKind::Fall, label: format!("fell {}", how.name()) });
    }

    pub fn finish(mut self) -> Record {
        self.record.events.sort_by(|a, b| a.t.total_cmp(&b.t));
        self.record
    }
}

/// The labels of a program's phases: `slot 3`, `steps 1`, counted per kind.
pub fn phase_labels(program: &crate::bc::Program) -> Vec<String> {
    use crate::bc::PhaseKind;
    let mut counts = [0usize; 4];
    program
        .phases
        .iter()
        .map(|p| {
            let (k, name) = match p.kind {
                PhaseKind::Slot { .. } => (0, "slot"),
                PhaseKind::Steps => (1, "steps"),
                PhaseKind::Wait => (2, "wait"),
                PhaseKind::Periodic => (3, "gait"),
            };
            counts[k] += 1;
            format!("{name} {}", counts[k])
        })
        .collect()
}

fn file_name(path: &str) -> &str {
    std::path::Path::new(path).file_name().and_then(|n| n.to_str()).unwrap_or(path)
}

/// Each frame at time `times[k]` gets the last of `path` (time-ordered) at or before it, within
/// half a cycle after: a sample taken in the same cycle counts.
fn fill<T: Copy>(times: &[f64], out: &mut [Option<T>], path: impl Iterator<Item = (f64, T)>) {
    let mut path = path.peekable();
    let mut last = None;
    for (t, slot) in times.iter().zip(out.iter_mut()) {
        while let Some(&(pt, v)) = path.peek() {
            if pt > t + crate::runtime::CYCLE / 2.0 {
                break;
            }
            last = Some(v);
            path.next();
        }
        if last.is_some() {
            *slot = last;
        }
    }
}
