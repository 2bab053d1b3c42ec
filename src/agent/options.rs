//! How the agent joins and drives a robot ([`Options`]), and what it refuses before a run
//! starts ([`SetupError`]).

use crate::net::{ActionEncoder, ActionError, Beam, PdTarget};
use crate::robot::{Protocol, Robot};
use std::time::Duration;

/// Where phases start joints from on a server (`vm::Start`). On rcssservermj, whose stiff
/// position loop (or the velocity loop made as stiff) lags its targets under load, from the last
/// target: starting from the lagging angle makes each phase's target jump back, and a T1 squat
/// then falls (measured). On SimSpark, as in the thesis, from the measured angle.
pub fn start_for(protocol: Protocol) -> crate::vm::Start {
    match protocol {
        Protocol::Rcssmj => crate::vm::Start::Target,
        Protocol::Simspark => crate::vm::Start::Measured,
    }
}

pub use crate::robot::Control;

#[derive(Clone, Debug)]
pub struct Options {
    pub team: String,
    pub unum: u32,
    /// Sent with the first action (the servers take it only before kick-off).
    pub beam: Option<Beam>,
    /// `None`: the robot's server says (`control` in the robot file).
    pub control: Option<Control>,
    /// Stop after this much behavior time (s), holding the final pose after the behavior
    /// ended; `None`: stop when the behavior ends.
    pub duration: Option<f64>,
    /// No perception for this long means the server is gone.
    pub timeout: Duration,
}

impl Options {
    /// How joints are driven on `robot`'s server: as asked, or as its robot file says.
    pub fn control(&self, robot: &Robot) -> Control {
        self.control.unwrap_or(robot.server.control)
    }

    /// What [`super::run`] would refuse to send, found without a server: a team name, uniform number or
    /// beam that `robot`'s server cannot take.
    pub fn check(&self, robot: &Robot) -> Result<(), SetupError> {
        fit_for_control(robot, self.control(robot))?;
        let mut encoder = ActionEncoder::new(robot).map_err(|error| SetupError::Robot { robot: robot.name.clone(), error })?;
        encoder.init(&self.team, self.unum).map_err(SetupError::Init)?;
        if let Some(beam) = self.beam {
            let n = robot.joints.len();
            match robot.server.protocol {
                Protocol::Rcssmj => encoder.rcssmj(&vec![PdTarget::default(); n], Some(beam)).map(drop),
                Protocol::Simspark => encoder.simspark(&vec![0.0; n], Some(beam)).map(drop),
            }
            .map_err(SetupError::Beam)?;
        }
        Ok(())
    }
}

/// Whether `robot` has what `control` needs on its server: on rcssservermj every joint's `pd`
/// gains (position control sends kp and kd, velocity control kd = kp over the agent's `[gains]`
/// kp). SimSpark takes velocities from the agent's PID only, whose `[gains]` every robot has.
pub fn fit_for_control(robot: &Robot, control: Control) -> Result<(), SetupError> {
    if robot.server.protocol != Protocol::Rcssmj || (control == Control::Velocity && robot.server.velocity_gain.is_some()) {
        return Ok(());
    }
    let Some(j) = robot.joints.iter().find(|j| j.pd.is_none()) else { return Ok(()) };
    let others = robot.joints.iter().filter(|j| j.pd.is_none()).count() - 1;
    Err(SetupError::NoPdGains { joint: j.name.clone(), robot: robot.name.clone(), others, control })
}

/// What [`Options::check`] and [`fit_for_control`] refuse before a run starts.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A joint (and `others` more) without the `pd` gains that `control` needs on rcssservermj.
    #[error(
        "joint `{joint}` of robot `{robot}` has no `pd` gains{}: --control {} on rcssservermj needs {}; give the joint `pd = {{ kp = …, kd = … }}` in the robot file (robots/t1.toml and robots/k1.toml hold measured ones)",
        more_joints(*.others), .control.name(), gains_used(*.control)
    )]
    NoPdGains { joint: String, robot: String, others: usize, control: Control },
    /// The robot's effector names cannot be sent.
    #[error("robot `{robot}`: {error}")]
    Robot { robot: String, error: ActionError },
    /// The team name or uniform number cannot be sent.
    #[error(transparent)]
    Init(ActionError),
    /// The `--beam` cannot be sent.
    #[error("--beam: {0}")]
    Beam(ActionError),
}

/// How [`SetupError::NoPdGains`] counts the other joints without gains.
fn more_joints(others: usize) -> String {
    match others {
        0 => String::new(),
        1 => " (and 1 more joint)".to_string(),
        n => format!(" (and {n} more joints)"),
    }
}

/// What of a joint's `pd` gains `control` sends on rcssservermj.
fn gains_used(control: Control) -> &'static str {
    match control {
        Control::Position => "its kp and kd (sent every cycle)",
        Control::Velocity => "its kp (the velocity gain sent every cycle is pd.kp / [gains] kp)",
    }
}

impl Default for Options {
    fn default() -> Options {
        Options { team: "mdlc".into(), unum: 1, beam: None, control: None, duration: None, timeout: Duration::from_secs(10) }
    }
}
