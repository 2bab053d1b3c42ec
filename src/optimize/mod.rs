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
//! How candidates are evaluated (servers, a cluster) is the caller's `run::Evaluator`.

pub mod algo;
pub mod figure;
pub mod objective;
pub mod rng;
pub mod run;
pub mod space;
pub mod writeback;
