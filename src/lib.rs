//! mdlc: the motion description languages of the FC Portugal 3D thesis, checked against a robot
//! model. See docs/ARCHITECTURE.md for the map.

pub mod diag;
pub mod robot;
pub mod span;
pub mod vocab;
pub mod syntax;
pub mod ir;
pub mod lower;
pub mod lint;
pub mod target;
pub mod driver;
pub mod bc;
pub mod math;
pub mod runtime;
pub mod vm;
pub mod agent;
pub mod metrics;
pub mod eval;
pub mod net;
pub mod offline;
pub mod optimize;
pub mod plot;
pub mod server;
#[cfg(test)]
mod test_rng;
