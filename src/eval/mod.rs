//! `mdlc eval` as a library: a behavior run N times from a defined start on real servers and
//! measured from their ground truth (docs/eval.md).
//!
//! - [`mod@measure`]: the measures of one recorded run, pure functions of its samples;
//! - [`plan`]: what an evaluation runs ([`Plan`], with docs/eval.md's defaults);
//! - `place`: putting the robot (and the ball) where a run starts, on either server;
//! - [`runner`]: the runs on managed or given servers, servers that die started again;
//! - [`report`]: the typed [`Report`] that `--format json` prints and `mdlc optimize` reads.

pub mod measure;
mod place;
pub mod plan;
pub mod report;
pub mod runner;

pub use measure::*;
pub use place::{ball_at, frames_reach, Placer, SETTLE};
pub use plan::{Plan, Replayed, Servers, Start};
pub use report::{Report, RunReport};
pub use runner::{join, run, Evaluation, Event, Run, Track};

/// Why an evaluation (or a run of it) could not go on, by what can be done about it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// The plan cannot run as given (a robot without what eval needs, options the server
    /// cannot take, an address that does not resolve): nothing is retried.
    #[error("{0}")]
    Setup(String),
    /// The server could not be started or reached, died, closed a connection or stopped
    /// answering: a managed server is started again and the run done again.
    #[error("{0}")]
    Server(String),
    /// The robot could not be put where the run starts (a server that does not take the
    /// monitor's commands as it should): the run is done again on a new server.
    #[error("{0}")]
    Placement(String),
    /// Stopped by the caller (Ctrl-C): what was measured is kept.
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// Whether a new server may get past it.
    pub fn retryable(&self) -> bool {
        matches!(self, Error::Server(_) | Error::Placement(_))
    }
}

impl From<crate::agent::RunError> for Error {
    fn from(e: crate::agent::RunError) -> Error {
        match e {
            crate::agent::RunError::ServerGone(m) => Error::Server(m),
            crate::agent::RunError::RobotMismatch(m) | crate::agent::RunError::Setup(m) => Error::Setup(m),
        }
    }
}

impl From<crate::net::monitor::MonitorError> for Error {
    fn from(e: crate::net::monitor::MonitorError) -> Error {
        Error::Server(format!("the monitor port failed: {e}"))
    }
}
