//! Robot models as data: joints (ids, names, perceptor/effector names, limits, max speed, the FCP
//! id and sign), declared sensor ranges, default gains and the servers the robot runs on.
//! Built-in models are the TOML files in robots/ (`t1.toml`, `k1.toml`) and the NAO's model
//! directories `robots/naoN/` (`robot.toml`, and the MJCF `robot.xml` rcssservermj loads), all
//! embedded at build time; `--robot <path>` loads another such file or model directory.
//!
//! # The robot file (TOML)
//!
//! Its format, every key with its type and meaning, and a small custom robot are in
//! docs/robots.md ("robot.toml"); the errors below name the rule a file breaks.

mod file;
pub mod kinematics;
pub mod mjcf;

use file::*;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// A robot model.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Short name: `nao`, `nao2`, `t1`, `k1`.
    pub name: String,
    pub description: String,
    /// How to reach and spawn this robot on the server it runs on now: one of `servers`, the
    /// first unless [`Robot::on`] chose another.
    pub server: Server,
    /// Every server the robot runs on, the default first; one per protocol.
    pub servers: Vec<Server>,
    pub joints: Vec<Joint>,
    /// Variables an expression may read besides time and parameters, with declared ranges.
    pub sensors: Vec<SensorDecl>,
    /// PID gains used where a behavior gives none.
    pub default_gains: Gains,
    /// The torso's forward axis in the frame its accelerometer, gyroscope and pose are given
    /// in (`torso_forward`; the NAO on SimSpark: `+y`, the T1 and K1: `+x`, the default).
    pub torso_forward: Axis,
    /// The torso centre's height standing in the zero pose, m (`torso_height`), if known.
    pub torso_height: Option<f64>,
    /// Whether the robot file gives a mirror table (`Joint::mirror`), so that behaviors can run
    /// mirrored.
    pub mirror_table: bool,
}

/// An axis of the torso frame, with its direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
pub enum Axis {
    #[default]
    #[serde(rename = "+x")]
    PlusX,
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+y")]
    PlusY,
    #[serde(rename = "-y")]
    MinusY,
}

impl Axis {
    /// The unit vector along it, in the torso frame (x, y, z).
    pub fn unit(self) -> [f64; 3] {
        match self {
            Axis::PlusX => [1.0, 0.0, 0.0],
            Axis::MinusX => [-1.0, 0.0, 0.0],
            Axis::PlusY => [0.0, 1.0, 0.0],
            Axis::MinusY => [0.0, -1.0, 0.0],
        }
    }

    /// An MJCF model's root frame (x forward) in the torso frame whose forward axis this is:
    /// a turn about z.
    pub fn model_turn(self) -> nalgebra::UnitQuaternion<f64> {
        let angle: f64 = match self {
            Axis::PlusX => 0.0,
            Axis::PlusY => 90.0,
            Axis::MinusX => 180.0,
            Axis::MinusY => -90.0,
        };
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), angle.to_radians())
    }

    pub fn name(self) -> &'static str {
        match self {
            Axis::PlusX => "+x",
            Axis::MinusX => "-x",
            Axis::PlusY => "+y",
            Axis::MinusY => "-y",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Server {
    pub protocol: Protocol,
    /// `rsg/agent/nao/nao_hetero.rsg N` for SimSpark's `(scene ...)`; `T1` or a model
    /// directory's absolute path for rcssservermj's `(init <model> ...)`. With `mjcf` set, the
    /// name of the built-in model directory (`nao0`), which [`Server::init_model`] writes out.
    pub model: String,
    /// The MJCF text of a built-in model (`robots/<name>/robot.xml`, embedded at build time).
    pub mjcf: Option<&'static str>,
    /// How joints are driven on rcssservermj when the command line does not say.
    pub control: Control,
    /// The velocity servo gain of velocity control (N·m·s/rad) for every joint, if the robot
    /// file gives one.
    pub velocity_gain: Option<f64>,
}

/// Why a robot could not be had: its file, or the server it should run on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The robot file cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    Read { path: PathBuf, reason: String },
    /// The robot file is not valid TOML, or its tables, keys or types are not the schema's (the
    /// module docs): toml's message, and where (line, column; 1-based) if it says.
    #[error("{}{message}", match .at { Some((line, column)) => format!("line {line}, column {column}: "), None => String::new() })]
    Toml { at: Option<(usize, usize)>, message: String },
    /// A value in the robot file breaks a rule of the schema (docs/robots.md, "robot.toml"); the text says
    /// where and what.
    #[error("{0}")]
    Invalid(String),
    /// `base` names no built-in robot.
    #[error("unknown `base` robot `{base}`; built-in robots are {}", BUILTIN_NAMES.join(", "))]
    UnknownBase { base: String },
    /// `base` names a built-in robot that has a `base` itself.
    #[error("`base` robot `{base}` has a `base` itself; name a robot without one")]
    BaseHasBase { base: String },
    /// An error in the built-in robot that `base` names (a build defect).
    #[error("base `{base}`: {error}")]
    Base { base: String, error: Box<RobotError> },
    /// An error in the robot file at `path`.
    #[error("`{path}`: {error}")]
    InFile { path: PathBuf, error: Box<RobotError> },
    /// The robot does not run on the server of this protocol.
    #[error("robot `{robot}` does not run on {} (its robot file names {})", .protocol.name(), protocol_names(.runs_on))]
    NoServer { robot: String, protocol: Protocol, runs_on: Vec<Protocol> },
    /// The robot's built-in model cannot be written where the server reads it.
    #[error("{0}")]
    Model(String),
}

/// Protocols by name, as [`RobotError::NoServer`] lists them.
fn protocol_names(protocols: &[Protocol]) -> String {
    protocols.iter().map(|p| p.name()).collect::<Vec<_>>().join(" and ")
}

impl Server {
    /// The model argument of rcssservermj's `(init …)`: the name or path as given, or for a
    /// built-in MJCF model the absolute path of a copy written to `dir/<model>/robot.xml`.
    /// The server reads the path as an S-expression token, so it may hold no space or
    /// parenthesis.
    pub fn init_model(&self, dir: &Path) -> Result<String, RobotError> {
        let Some(mjcf) = self.mjcf else { return Ok(self.model.clone()) };
        let here = dir.join(&self.model);
        let write = std::fs::create_dir_all(&here).and_then(|()| std::fs::write(here.join("robot.xml"), mjcf));
        write.map_err(|e| RobotError::Model(format!("cannot write the robot model to `{}`: {e}", here.display())))?;
        let path = here.canonicalize().map_err(|e| RobotError::Model(format!("cannot resolve `{}`: {e}", here.display())))?;
        let path = path.to_string_lossy().into_owned();
        if path.contains([' ', '(', ')']) || path.chars().any(char::is_control) {
            return Err(RobotError::Model(format!(
                "the robot model's path `{path}` holds a space or a parenthesis, which rcssservermj cannot read in `(init …)`: set TMPDIR to a directory without them"
            )));
        }
        Ok(path)
    }
}

/// How joint commands reach rcssservermj (SimSpark takes velocities only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Control {
    /// The target angle and its analytic velocity, tracked by the server's PD loop at 200 Hz
    /// with the robot file's per-joint gains.
    #[default]
    #[value(help = "the server's PD tracks the target and its velocity")]
    Position,
    /// The thesis's PID output ω (eq. 5.8) as the target velocity with `kp = 0`, into a velocity
    /// servo: the server's `velocity_gain`, or else the joint's `pd.kp` over the agent's default
    /// Kp, so that the loop is as stiff as position control.
    #[value(help = "the agent's PID (eq. 5.8) output as the target velocity")]
    Velocity,
}

impl Control {
    pub fn name(self) -> &'static str {
        match self {
            Control::Position => "position",
            Control::Velocity => "velocity",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// SimSpark rcssserver3d: hinge velocities in rad/s (docs/protocols/simspark.md).
    #[value(help = "SimSpark rcssserver3d: the NAOs")]
    Simspark,
    /// rcssservermj: `(eff q dq kp kd tau)` with the PD inside MuJoCo
    /// (docs/protocols/rcssservermj.md).
    #[value(help = "rcssservermj (MuJoCo): every built-in robot")]
    Rcssmj,
}

impl Protocol {
    /// As in robot files and `--protocol`.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Simspark => "simspark",
            Protocol::Rcssmj => "rcssmj",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Id in the seed languages (slot, Fourier and step script): the index in `Robot::joints`.
    pub id: u32,
    /// Canonical name, also the seed entity name for the NAO (`LKnee`).
    pub name: String,
    /// Other names that resolve to this joint (perceptor, FCP XML name, MJCF joint name).
    pub aliases: Vec<String>,
    pub perceptor: String,
    pub effector: String,
    /// Range in degrees, raw server sign convention.
    pub min: f64,
    pub max: f64,
    /// Maximum speed in degrees per second.
    pub max_speed: f64,
    /// Id in the FCPCodebase dialect, if the joint has one.
    pub fcp_id: Option<u32>,
    /// +1 or −1: FCP angle = `fcp_sign` × raw angle.
    pub fcp_sign: f64,
    /// Server-side PD gains for rcssservermj position mode, if known.
    pub pd: Option<PdGains>,
    /// The joint this one becomes in a mirrored behavior, by id (itself without a mirror table).
    pub mirror: u32,
    /// +1 or −1: the mirrored angle of `mirror` is `mirror_sign` × this joint's angle.
    pub mirror_sign: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SensorDecl {
    /// As written in expressions: `gyro.x`.
    pub name: String,
    pub unit: String,
    pub min: f64,
    pub max: f64,
    pub doc: String,
    /// The sensor this one reads in a mirrored behavior, by index, and the sign it takes.
    pub mirror: u32,
    pub mirror_sign: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

/// Gains of rcssservermj's in-physics PD: kp in N·m/rad, kd in N·m·s/rad.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdGains {
    pub kp: f64,
    pub kd: f64,
}

impl Robot {
    /// The robot's kinematic model, if one of its servers carries an MJCF model mdlc can
    /// read: a built-in one, or a model directory's `robot.xml` (not a server's own models,
    /// which are named, not given).
    pub fn kinematic_model(&self) -> Option<mjcf::Model> {
        self.servers.iter().find_map(|s| match s.mjcf {
            Some(text) => mjcf::Model::parse(text).ok(),
            None => {
                let dir = Path::new(&s.model);
                dir.is_absolute().then(|| mjcf::Model::load(&dir.join("robot.xml")).ok()).flatten()
            }
        })
    }

    /// A built-in model by name (ASCII case ignored), or `None`.
    pub fn builtin(name: &str) -> Option<Robot> {
        // The embedded files are validated by the tests, so a failure here is a build defect.
        let (_, text, mjcf) = BUILTINS.iter().find(|(n, _, _)| n.eq_ignore_ascii_case(name))?;
        Robot::from_file(parse(text).ok()?, Origin::Builtin(*mjcf)).ok()
    }

    /// The names `builtin` accepts.
    pub fn builtin_names() -> &'static [&'static str] {
        BUILTIN_NAMES
    }

    /// Parses and validates a robot TOML file (schema in docs/robots.md, "robot.toml").
    pub fn from_toml(text: &str) -> Result<Robot, RobotError> {
        parse(text).and_then(|file| Robot::from_file(file, Origin::Text))
    }

    /// Reads and parses a robot TOML file.
    pub fn load(path: &Path) -> Result<Robot, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Read { path: path.to_path_buf(), reason: e.to_string() })?;
        parse(&text)
            .and_then(|file| Robot::from_file(file, Origin::File(path)))
            .map_err(|e| RobotError::InFile { path: path.to_path_buf(), error: Box::new(e) })
    }

    /// This robot on the server of `protocol`, if it runs on one.
    pub fn on(&self, protocol: Protocol) -> Result<Robot, RobotError> {
        let Some(server) = self.servers.iter().find(|s| s.protocol == protocol) else {
            return Err(RobotError::NoServer { robot: self.name.clone(), protocol, runs_on: self.servers.iter().map(|s| s.protocol).collect() });
        };
        Ok(Robot { server: server.clone(), ..self.clone() })
    }

    /// The joint with this seed id.
    pub fn joint(&self, id: u32) -> Option<&Joint> {
        self.joints.get(usize::try_from(id).ok()?)
    }

    /// The joint with this FCPCodebase id.
    pub fn fcp_joint(&self, fcp_id: u32) -> Option<&Joint> {
        self.joints.iter().find(|j| j.fcp_id == Some(fcp_id))
    }

    /// The joint with this canonical name or alias: exact match first, then ignoring ASCII case.
    pub fn joint_by_name(&self, name: &str) -> Option<&Joint> {
        let names = |j: &&Joint| -> bool { j.name == name || j.aliases.iter().any(|a| a == name) };
        self.joints
            .iter()
            .find(names)
            .or_else(|| self.joints.iter().find(|j| j.name.eq_ignore_ascii_case(name) || j.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))))
    }

    /// Every canonical joint name and alias, in joint order (candidates for "did you mean").
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().flat_map(|j| std::iter::once(j.name.as_str()).chain(j.aliases.iter().map(String::as_str)))
    }

    /// The robot's joints as XML general entities, one per name of a joint, each its id
    /// (`<!ENTITY LKnee "9">`, the seed's entities): a DTD that behavior files may name in their DOCTYPE
    /// (`<!DOCTYPE behavior SYSTEM "nao.ent">`) for XML editors and tools without mdlc, which knows
    /// the joints itself and never reads it (docs/editors.md).
    pub fn entities(&self) -> String {
        let mut out = format!(
            "<!-- The joints of robot `{}` as XML entities, each its joint id, for XML tools and editors\n     without mdlc: name this file in a behavior's DOCTYPE, <!DOCTYPE behavior SYSTEM \"{}.ent\">.\n     mdlc knows the joints itself and does not read it. Written by mdlc robot {} (entities). -->\n",
            self.name, self.name, self.name
        );
        // Every name mdlc resolves (the canonical one, then the aliases), as XML names allow.
        let xml_name =
            |n: &str| n.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') && n.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
        for j in &self.joints {
            for name in std::iter::once(&j.name).chain(&j.aliases).filter(|n| xml_name(n)) {
                out.push_str(&format!("<!ENTITY {name} \"{}\">\n", j.id));
            }
        }
        out
    }

    /// The declared sensor variable with this name (exact match).
    pub fn sensor(&self, name: &str) -> Option<&SensorDecl> {
        self.sensors.iter().find(|s| s.name == name)
    }

    fn from_file(file: RobotFile, origin: Origin) -> Result<Robot, RobotError> {
        let servers = match &file.server {
            Some(s) => Some(servers(s, origin)?),
            None => None,
        };
        let mut robot = match &file.base {
            Some(base) => {
                let Some((_, text, mjcf)) = BUILTINS.iter().find(|(n, _, _)| n.eq_ignore_ascii_case(base)) else {
                    return Err(RobotError::UnknownBase { base: base.clone() });
                };
                let in_base = |e: RobotError| RobotError::Base { base: base.clone(), error: Box::new(e) };
                let base_file = parse(text).map_err(in_base)?;
                if base_file.base.is_some() {
                    return Err(RobotError::BaseHasBase { base: base.clone() });
                }
                Robot::from_file(base_file, Origin::Builtin(*mjcf)).map_err(in_base)?
            }
            None => {
                let missing = |key: &str| invalid(format!("`{key}` is missing (required unless `base` is given)"));
                Robot {
                    name: String::new(),
                    description: file.description.clone().ok_or_else(|| missing("description"))?,
                    server: servers.as_ref().and_then(|s| s.first().cloned()).ok_or_else(|| missing("server"))?,
                    servers: Vec::new(),
                    joints: Vec::new(),
                    sensors: Vec::new(),
                    default_gains: file.gains.map(GainsFile::to_gains).ok_or_else(|| missing("gains"))?,
                    torso_forward: Axis::default(),
                    torso_height: None,
                    mirror_table: false,
                }
            }
        };
        robot.name = file.name;
        if let Some(d) = file.description {
            robot.description = d;
        }
        if let Some(s) = servers {
            robot.server = s[0].clone();
            robot.servers = s;
        } else if robot.servers.is_empty() {
            robot.servers = vec![robot.server.clone()];
        }
        if let Some(g) = file.gains {
            robot.default_gains = g.to_gains();
        }
        if let Some(a) = file.torso_forward {
            robot.torso_forward = a;
        }
        if let Some(h) = file.torso_height {
            if !h.is_finite() || h <= 0.0 {
                return Err(invalid(format!("`torso_height` must be a finite number > 0 (m), got {h}")));
            }
            robot.torso_height = Some(h);
        }
        if !file.overrides.is_empty() && file.base.is_none() {
            return Err(invalid("`override` needs a `base` robot whose joints it changes"));
        }
        for (name, o) in file.overrides {
            let Some(joint) = robot.joints.iter_mut().find(|j| j.name.eq_ignore_ascii_case(&name) || j.aliases.iter().any(|a| a.eq_ignore_ascii_case(&name)))
            else {
                return Err(invalid(format!("`override.{name}`: the base robot has no joint `{name}`")));
            };
            if let Some(v) = o.min {
                joint.min = v;
            }
            if let Some(v) = o.max {
                joint.max = v;
            }
            if let Some(v) = o.max_speed {
                joint.max_speed = v;
            }
        }
        let first_new = robot.joints.len();
        let mut mirrors: Vec<Option<String>> = Vec::new();
        for j in file.joints {
            let id = u32::try_from(robot.joints.len()).map_err(|_| invalid("too many joints"))?;
            robot.mirror_table |= j.mirror.is_some() || j.mirror_sign.is_some();
            mirrors.push(j.mirror);
            robot.joints.push(Joint {
                id,
                name: j.name,
                aliases: j.aliases,
                perceptor: j.perceptor,
                effector: j.effector,
                min: j.min,
                max: j.max,
                max_speed: j.max_speed,
                fcp_id: j.fcp_id,
                fcp_sign: j.fcp_sign.unwrap_or(1.0),
                pd: j.pd,
                mirror: id,
                mirror_sign: j.mirror_sign.unwrap_or(1.0),
            });
            if j.fcp_sign.is_some() && j.fcp_id.is_none() {
                return Err(invalid(format!("{}: `fcp_sign` is given without `fcp_id`", joint_label(robot.joints.last()))));
            }
        }
        // Mirror names resolve once every joint is known (a left joint names the right one after it).
        for (k, name) in mirrors.into_iter().enumerate() {
            let Some(name) = name else { continue };
            let i = first_new + k;
            let Some(m) = robot.joint_by_name(&name).map(|m| m.id) else {
                return Err(invalid(format!("{}: `mirror` names no joint of the robot: `{name}`", joint_label(robot.joints.get(i)))));
            };
            robot.joints[i].mirror = m;
        }
        let first_sensor = robot.sensors.len();
        let mut sensor_mirrors = Vec::new();
        for s in file.sensors {
            robot.mirror_table |= s.mirror.is_some() || s.mirror_sign.is_some();
            let index = u32::try_from(robot.sensors.len()).map_err(|_| invalid("too many sensors"))?;
            sensor_mirrors.push(s.mirror);
            robot.sensors.push(SensorDecl {
                name: s.name,
                unit: s.unit,
                min: s.min,
                max: s.max,
                doc: s.doc,
                mirror: index,
                mirror_sign: s.mirror_sign.unwrap_or(1.0),
            });
        }
        for (k, name) in sensor_mirrors.into_iter().enumerate() {
            let Some(name) = name else { continue };
            let i = first_sensor + k;
            let Some(m) = robot.sensors.iter().position(|s| s.name == name) else {
                return Err(invalid(format!("sensor `{}`: `mirror` names no sensor of the robot: `{name}`", robot.sensors[i].name)));
            };
            robot.sensors[i].mirror = m as u32;
        }
        robot.validate()?;
        Ok(robot)
    }

    fn validate(&self) -> Result<(), RobotError> {
        if !is_identifier(&self.name) {
            return Err(invalid(format!("`name` `{}` is not an identifier (letters, digits, `_`)", self.name)));
        }
        for server in &self.servers {
            let model = &server.model;
            if model.trim().is_empty() || model.contains(['(', ')']) || model.chars().any(char::is_control) {
                return Err(invalid(format!("`server.model` `{model}` must be non-empty and contain no parentheses or control characters")));
            }
        }
        let g = self.default_gains;
        for (key, v) in [("kp", g.kp), ("ki", g.ki), ("kd", g.kd)] {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid(format!("`gains.{key}` must be a finite number ≥ 0, got {v}")));
            }
        }
        if self.joints.is_empty() {
            return Err(invalid("the robot has no joints"));
        }

        // Lower-cased name or alias → index of the joint that declares it.
        let mut names: HashMap<String, usize> = HashMap::new();
        let mut perceptors: HashMap<&str, usize> = HashMap::new();
        let mut effectors: HashMap<&str, usize> = HashMap::new();
        let mut fcp_ids: HashMap<u32, usize> = HashMap::new();
        for (i, j) in self.joints.iter().enumerate() {
            let here = joint_label(Some(j));
            let other = |k: usize| joint_label(self.joints.get(k));
            for (field, name) in std::iter::once(("name", &j.name)).chain(j.aliases.iter().map(|a| ("alias", a))) {
                if !is_identifier(name) {
                    return Err(invalid(format!("{here}: {field} `{name}` is not an identifier (letters, digits, `_`)")));
                }
                if let Some(&k) = names.get(&name.to_ascii_lowercase()) {
                    return Err(invalid(format!("{here}: {field} `{name}` is already a name of {} (case is ignored)", other(k))));
                }
                names.insert(name.to_ascii_lowercase(), i);
            }
            for (field, value, seen) in [("perceptor", j.perceptor.as_str(), &mut perceptors), ("effector", j.effector.as_str(), &mut effectors)] {
                if !is_identifier(value) {
                    return Err(invalid(format!("{here}: `{field}` `{value}` is not an identifier (letters, digits, `_`)")));
                }
                if let Some(&k) = seen.get(value) {
                    return Err(invalid(format!("{here}: `{field}` `{value}` is already used by {}", other(k))));
                }
                seen.insert(value, i);
            }
            for (field, v) in [("min", j.min), ("max", j.max), ("max_speed", j.max_speed)] {
                if !v.is_finite() {
                    return Err(invalid(format!("{here}: `{field}` must be a finite number, got {v}")));
                }
            }
            if j.min > j.max {
                return Err(invalid(format!("{here}: `min` {}° is greater than `max` {}°", j.min, j.max)));
            }
            if j.max_speed <= 0.0 {
                return Err(invalid(format!("{here}: `max_speed` must be > 0 deg/s, got {} deg/s", j.max_speed)));
            }
            if j.fcp_sign != 1.0 && j.fcp_sign != -1.0 {
                return Err(invalid(format!("{here}: `fcp_sign` must be 1 or -1, got {}", j.fcp_sign)));
            }
            if let Some(id) = j.fcp_id {
                if let Some(&k) = fcp_ids.get(&id) {
                    return Err(invalid(format!("{here}: `fcp_id` {id} is already used by {}", other(k))));
                }
                fcp_ids.insert(id, i);
            }
            if let Some(pd) = j.pd {
                for (field, v) in [("kp", pd.kp), ("kd", pd.kd)] {
                    if !v.is_finite() || v < 0.0 {
                        return Err(invalid(format!("{here}: `pd.{field}` must be a finite number ≥ 0, got {v}")));
                    }
                }
            }
        }

        let mut sensors: HashMap<String, &str> = HashMap::new();
        for s in &self.sensors {
            let here = format!("sensor `{}`", s.name);
            if s.name.is_empty() || !s.name.split('.').all(is_identifier) {
                return Err(invalid(format!("{here}: the name must be identifiers joined by `.` (like `gyro.x`)")));
            }
            if let Some(first) = sensors.get(&s.name.to_ascii_lowercase()) {
                return Err(invalid(format!("{here}: the name is already declared as sensor `{first}` (case is ignored)")));
            }
            sensors.insert(s.name.to_ascii_lowercase(), &s.name);
            for (field, v) in [("min", s.min), ("max", s.max)] {
                if !v.is_finite() {
                    return Err(invalid(format!("{here}: `{field}` must be a finite number, got {v}")));
                }
            }
            if s.min > s.max {
                return Err(invalid(format!("{here}: `min` {0} {1} is greater than `max` {2} {1}", s.min, s.unit, s.max)));
            }
        }
        self.validate_mirror()
    }

    /// Each joint and its mirror name each other with one sign, ±1; so do sensors.
    fn validate_mirror(&self) -> Result<(), RobotError> {
        let pairs = self.joints.iter().map(|j| (joint_label(Some(j)), j.id, j.mirror, j.mirror_sign, "joint"));
        let sensors = self.sensors.iter().enumerate().map(|(i, s)| (format!("sensor `{}`", s.name), i as u32, s.mirror, s.mirror_sign, "sensor"));
        let back = |kind: &str, m: u32| -> (u32, f64, String) {
            if kind == "joint" {
                let j = &self.joints[m as usize];
                (j.mirror, j.mirror_sign, joint_label(Some(j)))
            } else {
                let s = &self.sensors[m as usize];
                (s.mirror, s.mirror_sign, format!("sensor `{}`", s.name))
            }
        };
        for (here, i, m, sign, kind) in pairs.chain(sensors) {
            if sign != 1.0 && sign != -1.0 {
                return Err(invalid(format!("{here}: `mirror_sign` must be 1 or -1, got {sign}")));
            }
            let (m_back, m_sign, there) = back(kind, m);
            if m_back != i {
                return Err(invalid(format!("{here}: its `mirror` is {there}, whose `mirror` is not it: a mirror pair names each other")));
            }
            if m_sign != sign {
                return Err(invalid(format!("{here}: `mirror_sign` {sign} differs from its mirror {there}'s {m_sign}: a pair has one sign")));
            }
        }
        Ok(())
    }
}

impl Joint {
    /// This joint in an MJCF model: the model's joint named like its perceptor, its name or
    /// an alias.
    pub fn in_model(&self, model: &mjcf::Model) -> Option<usize> {
        std::iter::once(&self.perceptor).chain(std::iter::once(&self.name)).chain(&self.aliases).find_map(|n| model.joint(n))
    }

    /// The range in degrees in the FCP convention: the raw range times `fcp_sign`, reordered.
    pub fn fcp_range(&self) -> (f64, f64) {
        if self.fcp_sign < 0.0 {
            (-self.max, -self.min)
        } else {
            (self.min, self.max)
        }
    }
}

#[cfg(test)]
fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _, _)| n.eq_ignore_ascii_case(name)).map(|(_, text, _)| *text)
}

#[cfg(test)]
mod tests;
