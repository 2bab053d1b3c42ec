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

/// The behaviors a candidate runs, as text: the searched one and those run with it. Each is
/// built again with the candidate's parameters.
#[derive(Clone, Debug)]
pub struct Sources {
    pub main: Vec<u8>,
    pub prep: Option<Vec<u8>>,
    pub then: Option<Vec<u8>>,
    /// How they are read (the language, the lint levels); the parameters are the candidate's.
    pub options: Options,
}

impl Sources {
    /// The three built for `robot` with `params`.
    pub fn build(&self, robot: &Robot, params: &[(String, f64)]) -> Result<Programs, driver::BuildError> {
        let options = Options { params: params.iter().map(|(name, value)| Given { name: name.clone(), value: *value }).collect(), ..self.options.clone() };
        let one = |bytes: &[u8]| driver::build(bytes, robot, &options);
        Ok(Programs { prep: self.prep.as_deref().map(one).transpose()?, main: one(&self.main)?, then: self.then.as_deref().map(one).transpose()? })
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
    report.details.iter().map(|d| RunValue { value: d.value, fell: d.fell.is_some() }).collect()
}

impl Local {
    fn one(&self, job: &Job) -> Result<Vec<RunValue>, Stop> {
        let mut runs = Vec::new();
        for template in &self.plans {
            let programs = self.sources.build(&template.robot, &job.assignment).map_err(|e| Stop::Failed(format!("evaluation {}: {e}", job.index + 1)))?;
            let plan = Plan { programs, seed: job.seed, ..template.clone() };
            let stop = self.interrupted;
            let evaluation = eval::run(&plan, &move || stop(), &mut |_| {});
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
