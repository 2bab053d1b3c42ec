//! Reading robot files: the built-in ones embedded at build time, the TOML file's shape (the
//! format is in the module documentation of `robot`), its `server` entries and their checks.

use super::*;
use serde::Deserialize;
use std::path::Path;

/// A built-in model directory: its name and its `robot.xml`.
pub(super) type Mjcf = Option<(&'static str, &'static str)>;

/// The built-in robots: name, robot file, and the MJCF model beside it (robots/<dir>/).
pub(super) const BUILTINS: &[(&str, &str, Mjcf)] = &[
    ("nao", include_str!("../../robots/nao0/robot.toml"), NAO0),
    ("nao0", include_str!("../../robots/nao0/robot.toml"), NAO0),
    ("nao1", include_str!("../../robots/nao1/robot.toml"), NAO1),
    ("nao2", include_str!("../../robots/nao2/robot.toml"), NAO2),
    ("nao3", include_str!("../../robots/nao3/robot.toml"), NAO3),
    ("nao4", include_str!("../../robots/nao4/robot.toml"), NAO4),
    ("t1", include_str!("../../robots/t1.toml"), None),
    ("k1", include_str!("../../robots/k1.toml"), None),
];

pub(super) const NAO0: Mjcf = Some(("nao0", include_str!("../../robots/nao0/robot.xml")));
pub(super) const NAO1: Mjcf = Some(("nao1", include_str!("../../robots/nao1/robot.xml")));
pub(super) const NAO2: Mjcf = Some(("nao2", include_str!("../../robots/nao2/robot.xml")));
pub(super) const NAO3: Mjcf = Some(("nao3", include_str!("../../robots/nao3/robot.xml")));
pub(super) const NAO4: Mjcf = Some(("nao4", include_str!("../../robots/nao4/robot.xml")));

/// The rcssservermj `model` that names the MJCF file beside the robot file.
pub(super) const MJCF_BESIDE: &str = "robot.xml";

/// Where a robot file came from, which says what `model = "robot.xml"` is.
#[derive(Clone, Copy)]
pub(super) enum Origin<'a> {
    /// Built in, with its embedded model directory (name, MJCF text) if it has one.
    Builtin(Mjcf),
    /// Read from this file.
    File(&'a Path),
    /// Text with no place.
    Text,
}

pub(super) const BUILTIN_NAMES: &[&str] = &["nao", "nao0", "nao1", "nao2", "nao3", "nao4", "t1", "k1"];

/// The `server` entries of a robot file: one table or an array of them, at most one per
/// protocol, with `model = "robot.xml"` resolved for where the file came from.
pub(super) fn servers(value: &toml::Value, origin: Origin) -> Result<Vec<Server>, RobotError> {
    let entries = match value {
        toml::Value::Array(a) => a.iter().collect(),
        other => vec![other],
    };
    if entries.is_empty() {
        return Err(invalid("`server` is an empty list: name at least one server"));
    }
    let mut out: Vec<Server> = Vec::new();
    for (i, entry) in entries.into_iter().enumerate() {
        let here = if matches!(value, toml::Value::Array(_)) { format!("`server` {}", i + 1) } else { "`server`".to_string() };
        let f = ServerFile::deserialize(entry.clone()).map_err(|e| invalid(format!("{here}: {}", e.message().trim_end())))?;
        if out.iter().any(|s| s.protocol == f.protocol) {
            return Err(invalid(format!("{here}: a second server for protocol `{}`; give each protocol once", f.protocol.name())));
        }
        let rcssmj_only = |key: &str| format!("{here}: `{key}` is for rcssmj servers (SimSpark takes velocities only)");
        if f.protocol == Protocol::Simspark && f.control.is_some() {
            return Err(invalid(rcssmj_only("control")));
        }
        if f.protocol == Protocol::Simspark && f.velocity_gain.is_some() {
            return Err(invalid(rcssmj_only("velocity_gain")));
        }
        if let Some(g) = f.velocity_gain {
            if !g.is_finite() || g <= 0.0 {
                return Err(invalid(format!("{here}: `velocity_gain` must be a finite number > 0 (N·m·s/rad), got {g}")));
            }
        }
        let mut server = Server { protocol: f.protocol, model: f.model, mjcf: None, control: f.control.unwrap_or_default(), velocity_gain: f.velocity_gain };
        if server.protocol == Protocol::Rcssmj && server.model == MJCF_BESIDE {
            match origin {
                Origin::Builtin(Some((dir, mjcf))) => {
                    server.model = dir.to_string();
                    server.mjcf = Some(mjcf);
                }
                Origin::File(path) => {
                    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
                    let dir = dir.canonicalize().map_err(|e| invalid(format!("{here}: cannot resolve the directory of `{}`: {e}", path.display())))?;
                    if !dir.join(MJCF_BESIDE).is_file() {
                        return Err(invalid(format!(
                            "{here}: `model = \"{MJCF_BESIDE}\"` names the MJCF file beside the robot file, and `{}` has none",
                            dir.display()
                        )));
                    }
                    server.model = dir.to_string_lossy().into_owned();
                }
                Origin::Builtin(None) | Origin::Text => {
                    return Err(invalid(format!(
                        "{here}: `model = \"{MJCF_BESIDE}\"` names the MJCF file beside the robot file, and this robot file has no place (load it from a file)"
                    )));
                }
            }
        }
        out.push(server);
    }
    Ok(out)
}

pub(super) fn joint_label(j: Option<&Joint>) -> String {
    match j {
        Some(j) => format!("joint `{}` (id {})", j.name, j.id),
        None => "joint".to_string(),
    }
}

pub(super) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_') && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Parses the TOML text; errors read `line L, column C: <toml's message>`.
pub(super) fn parse(text: &str) -> Result<RobotFile, RobotError> {
    toml::from_str(text).map_err(|e: toml::de::Error| {
        let at = e.span().and_then(|span| text.get(..span.start)).map(|before| {
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (line, column)
        });
        RobotError::Toml { at, message: e.message().trim_end().to_string() }
    })
}

/// A robot file's value that breaks a rule of the schema.
pub(super) fn invalid(what: impl Into<String>) -> RobotError {
    RobotError::Invalid(what.into())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RobotFile {
    pub(super) name: String,
    pub(super) base: Option<String>,
    pub(super) description: Option<String>,
    pub(super) server: Option<toml::Value>,
    pub(super) gains: Option<GainsFile>,
    pub(super) torso_forward: Option<Axis>,
    pub(super) torso_height: Option<f64>,
    #[serde(default, rename = "joint")]
    pub(super) joints: Vec<JointFile>,
    #[serde(default, rename = "sensor")]
    pub(super) sensors: Vec<SensorFile>,
    #[serde(default, rename = "override")]
    pub(super) overrides: BTreeMap<String, OverrideFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ServerFile {
    pub(super) protocol: Protocol,
    pub(super) model: String,
    pub(super) control: Option<Control>,
    pub(super) velocity_gain: Option<f64>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct GainsFile {
    pub(super) kp: f64,
    pub(super) ki: f64,
    pub(super) kd: f64,
}

impl GainsFile {
    pub(super) fn to_gains(self) -> Gains {
        Gains { kp: self.kp, ki: self.ki, kd: self.kd }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct JointFile {
    pub(super) name: String,
    #[serde(default)]
    pub(super) aliases: Vec<String>,
    pub(super) perceptor: String,
    pub(super) effector: String,
    pub(super) min: f64,
    pub(super) max: f64,
    pub(super) max_speed: f64,
    pub(super) fcp_id: Option<u32>,
    pub(super) fcp_sign: Option<f64>,
    pub(super) pd: Option<PdGains>,
    pub(super) mirror: Option<String>,
    pub(super) mirror_sign: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SensorFile {
    pub(super) name: String,
    pub(super) unit: String,
    pub(super) min: f64,
    pub(super) max: f64,
    pub(super) doc: String,
    pub(super) mirror: Option<String>,
    pub(super) mirror_sign: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OverrideFile {
    pub(super) min: Option<f64>,
    pub(super) max: Option<f64>,
    pub(super) max_speed: Option<f64>,
}
