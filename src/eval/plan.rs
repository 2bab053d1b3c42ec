//! What an evaluation runs: the behaviors, the robot, the measure, how each run starts and on
//! which servers ([`Plan`]), with the defaults of docs/eval.md in one place.

use super::measure::{Metric, FITNESS_BALL};
use super::Error;
use crate::agent;
use crate::bc::Control;
use crate::robot::{Protocol, Robot};
use crate::server::Pacing;
use crate::vm::{Commands, Programs};
use std::net::SocketAddr;

/// How a run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// Standing in the zero pose.
    Stand,
    /// Lying on its front (on SimSpark laid down by a fall, docs/eval.md).
    FaceDown,
    /// Lying on its back (on SimSpark laid down by a fall).
    FaceUp,
}

impl Start {
    pub fn name(self) -> &'static str {
        match self {
            Start::Stand => "stand",
            Start::FaceDown => "face-down",
            Start::FaceUp => "face-up",
        }
    }

    /// How a run for `metric` starts unless told: lying face down for a get-up, standing else.
    pub fn default_for(metric: Metric) -> Start {
        if metric == Metric::Getup {
            Start::FaceDown
        } else {
            Start::Stand
        }
    }
}

/// Where the runs run.
#[derive(Clone, Debug, PartialEq)]
pub enum Servers {
    /// Servers of the robot's protocol that the evaluation starts, `jobs` at once, each for as
    /// many runs as it takes (and started again if it dies).
    Managed { jobs: usize, pacing: Pacing },
    /// One server someone else runs: its agent port and its monitor port.
    Given { agent: SocketAddr, monitor: SocketAddr },
}

/// An earlier run's commands, sent again cycle by cycle instead of running the behaviors
/// (`mdlc compare`), and the cycle at which its main behavior began.
#[derive(Clone, Debug, Default)]
pub struct Replayed {
    pub commands: Vec<(Commands, Control)>,
    pub main_from: usize,
}

/// Everything an evaluation needs. [`Plan::new`] fills in docs/eval.md's defaults.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The behavior's name, for reports.
    pub name: String,
    /// The robot, as the server runs it (`Robot::on` its protocol).
    pub robot: Robot,
    pub programs: Programs,
    pub metric: Metric,
    pub start: Start,
    pub runs: u32,
    /// The first run's seed; run k (from 0) has `seed + k`.
    pub seed: u64,
    /// Seconds of behavior time per run, from the main behavior's start.
    pub duration: f64,
    /// Gaits are measured from this many seconds into the main behavior.
    pub from: f64,
    /// Where the robot starts: x, y (m, world) and yaw (deg).
    pub at: [f64; 3],
    /// Where the ball starts, in the robot's frame at its start: forward, left (m); for a kick
    /// and the fitness (otherwise it waits out of the way).
    pub ball: [f64; 2],
    /// How the agent joins and drives the robot.
    pub options: agent::Options,
    pub servers: Servers,
    /// Keep each run's whole track and commands (`mdlc compare`); eval's own runs keep only what
    /// they are measured by.
    pub record: bool,
    /// Send these commands again in every run instead of running `programs`.
    pub replay: Option<Replayed>,
}

/// Where the robot starts unless told: 2 m behind the centre spot, facing the opponent's goal.
pub const AT: [f64; 3] = [-2.0, 0.0, 0.0];
/// How many runs unless told.
pub const RUNS: u32 = 5;

/// Where the ball starts for a kick unless told, in the robot's frame: before the NAO's right
/// foot. The balls differ (rcssservermj.md §6: radius 0.11 m; SimSpark 0.042 m), and so does
/// how far ahead of the torso centre the ball touches the foot. For the fitness, 4 m ahead.
pub fn default_ball(metric: Metric, protocol: Protocol) -> [f64; 2] {
    match (metric, protocol) {
        (Metric::Fitness, _) => [FITNESS_BALL, 0.0],
        (_, Protocol::Simspark) => [0.17, -0.055],
        (_, Protocol::Rcssmj) => [0.24, -0.055],
    }
}

impl Plan {
    /// A plan with every default of docs/eval.md: [`RUNS`] runs from seed 1 on one managed
    /// server per core, the metric's duration, start and window, at [`AT`], the ball where
    /// [`default_ball`] puts it.
    pub fn new(name: impl Into<String>, robot: Robot, programs: Programs, metric: Metric) -> Plan {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Plan {
            name: name.into(),
            ball: default_ball(metric, robot.server.protocol),
            robot,
            programs,
            metric,
            start: Start::default_for(metric),
            runs: RUNS,
            seed: 1,
            duration: metric.default_duration(),
            from: metric.default_stable_from(),
            at: AT,
            options: agent::Options::default(),
            servers: Servers::Managed { jobs: cores, pacing: Pacing::Fast },
            record: false,
            replay: None,
        }
    }

    /// The standing torso height the robot is placed at, by which falls are judged.
    pub fn standing_height(&self) -> Result<f64, Error> {
        self.robot.torso_height.ok_or_else(|| {
            Error::Setup(format!(
                "robot `{}` has no `torso_height`: eval places the robot standing at that height and judges falls by it; give it in the robot file",
                self.robot.name
            ))
        })
    }

    /// Why the plan cannot run, found before any server starts.
    pub fn check(&self) -> Result<(), Error> {
        self.standing_height()?;
        if self.runs == 0 {
            return Err(Error::Setup("an evaluation of 0 runs measures nothing".to_string()));
        }
        let setup = |e: agent::SetupError| Error::Setup(e.to_string());
        self.options.check(&self.robot).map_err(setup)?;
        agent::fit_for_control(&self.robot, self.options.control(&self.robot)).map_err(setup)?;
        if !self.duration.is_finite() || self.duration <= 0.0 || !self.from.is_finite() || self.from < 0.0 {
            return Err(Error::Setup(format!("a run lasts a positive time and is measured from a time ≥ 0 (not {} s from {} s)", self.duration, self.from)));
        }
        Ok(())
    }

    /// How many servers run at once.
    pub fn jobs(&self) -> usize {
        match self.servers {
            Servers::Managed { jobs, .. } => jobs.clamp(1, self.runs.max(1) as usize),
            Servers::Given { .. } => 1,
        }
    }
}
