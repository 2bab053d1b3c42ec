//! The integration tests, one binary (one link) with a module per concern.

mod cli;
mod cli_frontend;
mod cli_lints;
mod cli_robot;
mod cli_run;
mod codec;
mod compiled;
mod corpus;
mod differential;
mod docs;
mod eval;
mod examples;
mod fcp;
mod fixtures;
mod mirror;
mod monitor;
mod format;
mod hostile;
mod kinematics;
mod nao_model;
mod odw;
mod properties;
mod run;
mod schema;
mod server;
mod support;
