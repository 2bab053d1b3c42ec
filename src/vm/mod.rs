//! The real-time engine: runs a verified program, one tick per 20 ms server cycle, and feeds each
//! joint's PID. Semantics: docs/semantics.md.
//!
//! Architecture invariant: the engine allocates nothing per tick, and never emits a NaN, an
//! infinite value, a target outside the joint's range or a command above its speed.

pub mod engine;
pub mod expr;
mod fuse;
pub mod pid;

pub use crate::runtime::{Commands, Config, JointCommand, Role, Sensors, Start, Timeout, CYCLE, TIME_EPS};
pub use engine::{Engine, Programs};
pub use expr::Expression;
