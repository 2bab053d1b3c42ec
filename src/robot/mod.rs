//! Robot models as data: joints (ids, names, perceptor/effector names, limits, max speed, the FCP
//! id and sign), declared sensor ranges and default gains. Built-in models are the TOML files in
//! robots/ (embedded at build time); `--robot <path>` loads another such file. STUB.

/// A robot model.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Short name: `nao`, `nao2`, `t1`, `k1`.
    pub name: String,
    pub description: String,
    pub joints: Vec<Joint>,
    /// Variables an expression may read besides time and parameters, with declared ranges.
    pub sensors: Vec<SensorDecl>,
    /// PID gains used where a behavior gives none.
    pub default_gains: Gains,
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
}

#[derive(Clone, Debug, PartialEq)]
pub struct SensorDecl {
    /// As written in expressions: `gyro.x`.
    pub name: String,
    pub unit: String,
    pub min: f64,
    pub max: f64,
    pub doc: String,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

impl Robot {
    /// A built-in model by name, or `None`.
    pub fn builtin(name: &str) -> Option<Robot> {
        let _ = name;
        todo!("robot data")
    }

    /// The names `builtin` accepts.
    pub fn builtin_names() -> &'static [&'static str] {
        todo!("robot data")
    }

    /// Parses a robot TOML file.
    pub fn from_toml(text: &str) -> Result<Robot, String> {
        let _ = text;
        todo!("robot data")
    }
}
