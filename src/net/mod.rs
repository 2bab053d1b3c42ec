//! The network codec of `mdlc run`: what crosses the socket between the agent and a RoboCup 3D
//! server (SimSpark rcssserver3d, docs/protocols/simspark.md; rcssservermj,
//! docs/protocols/rcssservermj.md). Four codec layers, each usable alone, and the monitor port on
//! top of them:
//!
//! | module | does |
//! |---|---|
//! | [`frame`] | 4-byte big-endian length-prefixed frames over any `Read`/`Write`, one reused buffer |
//! | [`sexp`] | a zero-copy S-expression scanner over `&[u8]`: tokens borrow the message |
//! | [`perception`] | one server message → a [`Perception`] filled in place (both servers, one parser) |
//! | [`action`] | effector commands, handshakes and beams → bytes in a reused buffer |
//! | [`scene`] | a monitor frame of either server → ball and torso world poses, play mode, time |
//! | [`trainer`] | placements and other trainer commands, one API in world terms, both dialects |
//! | [`monitor`] | [`MonitorClient`]: a monitor-port connection with a reader thread and history |
//!
//! Architecture invariant: once warm (buffers grown to the largest message seen), reading a frame,
//! parsing a perception and encoding an action allocate nothing (checked by `tests/alloc.rs`).
//!
//! Architecture invariant: no input panics. Every malformed frame or message is an error value
//! with a byte offset; a perception that fails leaves no stale or non-finite value behind (the
//! caller counts it and skips the cycle).
//!
//! Architecture invariant: the action encoder can only write what the servers accept. Effector
//! names come from the robot model and are checked once; numbers are written by a fixed-precision
//! writer that refuses NaN and infinities; joint-action nodes are the only six-element nodes; no
//! message is empty; only ASCII spaces separate tokens (rcssservermj.md §7 lists what crashes the
//! server otherwise).

pub mod action;
pub mod frame;
pub mod monitor;
pub mod perception;
pub mod scene;
pub mod sexp;
pub mod trainer;

pub use action::{write_number, ActionEncoder, ActionError, Beam, NumberError, PdTarget};
pub use frame::{FrameError, FrameReader, FrameWriter, DEFAULT_MAX_FRAME};
pub use monitor::{MonitorClient, MonitorError, MonitorOptions, Sample, TorsoSample};
pub use perception::{Feet, Frp, JointReading, Perception, PerceptionError, PerceptionErrorKind, PerceptionParser, PlayMode, Side};
pub use scene::{FrameKind, RobotPose, Scene, SceneError, SceneErrorKind, SceneTracker};
pub use sexp::{Scanner, SexpError, SexpErrorKind, Token};
pub use trainer::{RobotId, Trainer, TrainerError};
