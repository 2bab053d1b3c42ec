//! mdlc: the motion description languages of the FC Portugal 3D thesis, checked against a robot
//! model. See docs/ARCHITECTURE.md for the map.

// Outside tests a failure is an error value or a diagnostic, never an unwrap (Cargo.toml's
// [lints] hold the rest of the project's hygiene).
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod agent;
pub mod bc;
pub mod compare;
pub mod diag;
pub mod driver;
pub mod embed;
pub mod eval;
pub mod explain;
pub mod ir;
pub mod lint;
pub mod lower;
pub mod lsp;
pub mod math;
pub mod metrics;
pub mod net;
pub mod offline;
pub mod optimize;
pub mod plot;
pub mod rng;
pub mod robot;
pub mod runtime;
pub mod server;
pub mod span;
pub mod syntax;
pub mod target;
#[cfg(test)]
mod test_rng;
pub mod view;
pub mod vm;
pub mod vocab;
pub mod watch;
