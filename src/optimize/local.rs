//! Candidates evaluated in this process: each one's runs an `eval::Plan` on managed servers of
//! its own (one after the other when it is scored on two servers), `jobs` candidates at once.
//! A server that dies is started again by the evaluation itself (`eval::runner::RESTARTS`).

use super::objective::RunValue;
use super::run::{Done, Evaluator, Job, Stop, StopWhen};
use crate::driver::{self, Options};
use crate::eval::{self, Plan, Report};
use crate::lower::Given;
use crate::robot::Robot;
use crate::vm::Programs;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Mutex};

/// A behavior's text and the options it is read with (its file name among them: a `.xml`
/// name is read as XML).
#[derive(Clone, Debug)]
pub struct Text {
    pub bytes: Vec<u8>,
    pub options: Options,
}

/// The behaviors a candidate runs: the searched one and those run with it. Each is built again
/// with the candidate's parameters.
#[derive(Clone, Debug)]
pub struct Sources {
    pub main: Text,
    pub prep: Option<Text>,
    pub then: Option<Text>,
}

impl Sources {
    /// The three built for `robot` with `params`.
    pub fn build(&self, robot: &Robot, params: &[(String, f64)]) -> Result<Programs, driver::BuildError> {
        let params: Vec<Given> = params.iter().map(|(name, value)| Given { name: name.clone(), value: *value }).collect();
        let one = |t: &Text| driver::build(&t.bytes, robot, &Options { params: params.clone(), ..t.options.clone() });
        Ok(Programs { prep: self.prep.as_ref().map(one).transpose()?, main: one(&self.main)?, then: self.then.iter().map(one).collect::<Result<_, _>>()? })
    }
}

/// `jobs` candidates at once, each evaluated by the plans in turn (one per server it is scored
/// on; their programs are replaced by the candidate's and their seed by its seed).
pub struct Local {
    pub sources: Sources,
    pub plans: Vec<Plan>,
    pub jobs: usize,
    /// Asked during a candidate's runs: true cuts them short (Ctrl-C), and the search stops.
    pub interrupted: fn() -> bool,
}

/// A candidate's runs, read from its evaluations' reports.
pub fn run_values(report: &Report) -> Vec<RunValue> {
    report.details.iter().map(|d| RunValue { value: d.value, fell: d.fell.is_some(), progress: d.progress }).collect()
}

impl Local {
    fn one(&self, job: &Job) -> Result<Vec<RunValue>, Stop> {
        let mut runs = Vec::new();
        for template in &self.plans {
            let programs = self.sources.build(&template.robot, &job.assignment).map_err(|e| Stop::Failed(format!("evaluation {}: {e}", job.index + 1)))?;
            let plan = Plan { programs, seed: job.seed, ..template.clone() };
            let evaluation = eval::run(&plan, &self.interrupted, &mut |_| {});
            match &evaluation.failure {
                None => {}
                Some(eval::Error::Interrupted) => return Err(Stop::Interrupted),
                Some(e) => return Err(Stop::Failed(format!("evaluation {}: {e}", job.index + 1))),
            }
            runs.extend(run_values(&Report::of(&plan, &evaluation)));
        }
        Ok(runs)
    }
}

impl Evaluator for Local {
    fn evaluate(&mut self, jobs: Vec<Job>, stop: &StopWhen, done: &mut Done) -> Result<(), Stop> {
        let queue = Mutex::new(VecDeque::from(jobs));
        let abort = AtomicBool::new(false);
        let (tx, rx) = mpsc::channel::<(Job, Result<Vec<RunValue>, Stop>)>();
        let mut result = Ok(());
        std::thread::scope(|scope| {
            for _ in 0..self.jobs.max(1) {
                let tx = tx.clone();
                let (queue, abort, this) = (&queue, &abort, &*self);
                scope.spawn(move || loop {
                    if stop() || abort.load(Ordering::SeqCst) {
                        return;
                    }
                    let Some(job) = queue.lock().ok().and_then(|mut q| q.pop_front()) else { return };
                    let end = this.one(&job);
                    if tx.send((job, end)).is_err() {
                        return;
                    }
                });
            }
            drop(tx);
            for (job, end) in rx {
                if result.is_err() {
                    continue;
                }
                if let Err(e) = end.and_then(|runs| done(&job, runs).map_err(Stop::Failed)) {
                    abort.store(true, Ordering::SeqCst);
                    result = Err(e);
                }
            }
        });
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_behavior_is_read_by_its_own_name_and_built_with_the_candidates_values() {
        let read = |name: &str| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
            Text { bytes: std::fs::read(&path).unwrap(), options: Options::default().for_file(name) }
        };
        // A step script run before an XML behavior: read as a step script, not as XML by the
        // main file's name.
        let sources = Sources { main: read("examples/nao/side_walk_left.xml"), prep: Some(read("examples/nao/bend_stretch.step")), then: None };
        let robot = Robot::builtin("nao").unwrap();
        let defaults = sources.build(&robot, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(defaults.prep.is_some() && defaults.then.is_empty());
        // The candidate's values reach the program: another value, another program.
        let other = sources.build(&robot, &[("kp".to_string(), 4.0)]).unwrap_or_else(|e| panic!("{e}"));
        assert_ne!(other.main, defaults.main);
    }
}
