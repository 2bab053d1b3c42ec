//! `mdlc optimize`: a search for the values of a behavior's parameters that do best by a measure
//! of `mdlc eval` or the thesis's fitness (eq. 7.1), by hill climbing, a genetic algorithm or
//! CMA-ES (thesis §7.1.3, §7.3.3; docs/optimize.md).
//!
//! - `space`: the searched parameters and their ranges;
//! - `algo`: the algorithms, as ask/tell state machines over the unit cube;
//! - `objective`: from each run's value to a candidate's score;
//! - `run`: the loop, the record (`evals.csv`), the checkpoint and resume by replay;
//! - `writeback`: the best values written into the behavior's text;
//! - `figure`: best and mean score per generation as SVG.
//!
//! - `job`: what a search's job is beside its parameters and seed (`JobSpec`, kept in
//!   settings.json), the arguments of its `mdlc eval`, and the in-process evaluator it makes;
//! - `local`: candidates evaluated in this process, on managed servers (`mdlc::eval`);
//! - `cluster`: candidates evaluated as `mdlc eval` jobs on a Ray cluster, through
//!   `scripts/ray_executor.py` (what it is started with is the caller's).
//!
//! How candidates are evaluated is a `run::Evaluator`: `local`, `cluster`, or the caller's.

pub mod algo;
pub mod cluster;
pub mod figure;
pub mod job;
pub mod local;
pub mod objective;
pub mod run;
pub mod space;
pub mod writeback;
