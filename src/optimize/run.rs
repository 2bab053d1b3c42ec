//! The optimization loop, its record and its checkpoint.
//!
//! The directory of a search holds `settings.json` (everything the search is a function of),
//! `evals.csv` (every evaluation, appended and flushed as it completes: its parameters, each
//! run's value, its score), `state.json` (progress and the best so far, rewritten whole after
//! every evaluation) and `fitness.svg` (best and mean score per generation).
//!
//! Resuming replays: the algorithm starts again from its seed and is told, generation by
//! generation, the scores recorded in `evals.csv`; a candidate it asks for that is recorded is not
//! evaluated again (its parameters must be the recorded ones, to the bit), one that is not is
//! evaluated. A search is a pure function of its seed and its scores (`algo`), so the resumed
//! search is the uninterrupted one: no evaluation lost, none repeated.

use super::algo::{self, Kind, Search, Settings};
use super::objective::{Objective, RunValue};
use super::space::Space;
use crate::rng;
use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The format of the directory; a directory of another is refused.
pub const FORMAT: u32 = 1;

/// Everything a search is a function of, as `settings.json` keeps it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    pub format: u32,
    pub algorithm: Kind,
    pub settings: Settings,
    pub seed: u64,
    /// Runs per candidate.
    pub runs: u32,
    pub objective: Objective,
    pub space: Space,
    /// Evaluations in all (None: until stopped, or the algorithm's default generations).
    pub budget: Option<u64>,
    /// What the caller needs to evaluate (the command line's own settings), kept as given.
    pub job: serde_json::Value,
}

impl Config {
    /// The evaluations this search stops after, if any.
    pub fn limit(&self) -> Option<u64> {
        self.budget.or_else(|| self.algorithm.default_generations().map(|g| g * self.generation_size() as u64))
    }

    /// Candidates per generation.
    pub fn generation_size(&self) -> usize {
        let n = self.space.dims.len();
        match self.algorithm {
            Kind::Hc => self.settings.neighbours + 1,
            Kind::Ga => self.settings.population,
            Kind::Cmaes if self.settings.lambda >= 2 => self.settings.lambda,
            Kind::Cmaes => 4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize,
        }
    }
}

/// One evaluation to make.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Its number, from 0, in the order the algorithm asks.
    pub index: u64,
    pub generation: u64,
    /// The seed of its runs (run k has seed + k − 1).
    pub seed: u64,
    /// The searched parameters' values, in the space's order.
    pub values: Vec<f64>,
    /// Every parameter the behavior is run with: the searched ones and the fixed ones.
    pub assignment: Vec<(String, f64)>,
}

/// One recorded evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub index: u64,
    pub generation: u64,
    pub seed: u64,
    pub values: Vec<f64>,
    pub runs: Vec<RunValue>,
    pub score: f64,
}

/// Why an evaluator stopped before it had evaluated every job.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// Ctrl-C (or the stop condition): what was done is recorded.
    Interrupted,
    Failed(String),
}

/// Called with each evaluation as it completes; an error (the record cannot be written) stops the
/// evaluator.
pub type Done<'a> = dyn FnMut(&Job, Vec<RunValue>) -> Result<(), String> + 'a;
/// Whether to start no more evaluations.
pub type StopWhen<'a> = dyn Fn() -> bool + Sync + 'a;

/// What evaluates candidates: on servers, on a cluster, or an analytic function in tests.
pub trait Evaluator {
    /// Evaluates `jobs` (in parallel, in any order), calling `done` as each completes; starts no
    /// new job once `stop()` is true, and returns then (Ok) when those under way are done. A job
    /// that could not be evaluated is an error; one cut short by Ctrl-C is `Interrupted` and is
    /// not passed to `done`.
    fn evaluate(&mut self, jobs: Vec<Job>, stop: &StopWhen, done: &mut Done) -> Result<(), Stop>;
}

/// Progress, for the progress line.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    pub generation: u64,
    pub evaluations: u64,
    /// Made in this invocation (not replayed).
    pub evaluated_now: u64,
    pub limit: Option<u64>,
    pub best: Option<Record>,
    pub elapsed: Duration,
}

/// Why a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    Budget,
    Time,
    Interrupted,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub ended: Ended,
    pub evaluations: u64,
    /// Generations completed.
    pub generations: u64,
    pub best: Option<Record>,
    /// Per completed generation: its lowest and its mean score.
    pub history: Vec<(f64, f64)>,
}

/// A search directory's error.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The directory is not one this can start or resume.
    #[error("{0}")]
    Dir(String),
    #[error("cannot write `{0}`: {1}")]
    Io(PathBuf, std::io::Error),
    /// The evaluator failed.
    #[error("{0}")]
    Eval(String),
}

/// A search directory, made or resumed.
pub struct Optimizer {
    dir: PathBuf,
    pub config: Config,
    records: BTreeMap<u64, Record>,
    /// Elapsed before this invocation.
    elapsed_before: Duration,
    /// The title of `fitness.svg`, and what a score is.
    pub figure: (String, String),
}

pub const SETTINGS: &str = "settings.json";
pub const EVALS: &str = "evals.csv";
pub const STATE: &str = "state.json";
pub const FIGURE: &str = "fitness.svg";

fn default_figure() -> (String, String) {
    ("mdlc optimize".into(), "score".into())
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(path.to_path_buf(), e)
}

/// Writes `text` to `path` whole: to a temporary file, then renamed over it.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), RunError> {
    let tmp = path.with_extension("tmp");
    fs::write(&tmp, text).map_err(io(&tmp))?;
    fs::rename(&tmp, path).map_err(io(path))
}

fn header(config: &Config) -> String {
    let mut cols = vec!["eval".to_string(), "generation".into(), "seed".into()];
    cols.extend(config.space.dims.iter().map(|d| d.name.clone()));
    cols.extend((1..=config.runs).map(|k| format!("run{k}")));
    cols.push("falls".into());
    cols.push("score".into());
    cols.join(",")
}

fn row(r: &Record) -> String {
    let mut cols = vec![r.index.to_string(), r.generation.to_string(), r.seed.to_string()];
    cols.extend(r.values.iter().map(|v| v.to_string()));
    cols.extend(r.runs.iter().map(|x| x.value.map_or(String::new(), |v| v.to_string())));
    cols.push(r.runs.iter().filter(|x| x.fell).count().to_string());
    cols.push(r.score.to_string());
    cols.join(",")
}

/// Reads one row (None: not a row of this search's columns).
fn parse_row(line: &str, config: &Config) -> Option<Record> {
    let cols: Vec<&str> = line.split(',').collect();
    let (d, n) = (config.space.dims.len(), config.runs as usize);
    if cols.len() != 3 + d + n + 2 {
        return None;
    }
    let values: Option<Vec<f64>> = cols[3..3 + d].iter().map(|c| c.parse().ok()).collect();
    let raw: Option<Vec<Option<f64>>> = cols[3 + d..3 + d + n].iter().map(|c| if c.is_empty() { Some(None) } else { c.parse().ok().map(Some) }).collect();
    let falls: usize = cols[3 + d + n].parse().ok()?;
    // Which runs fell is not kept, only how many; the score is.
    let runs = raw?.into_iter().enumerate().map(|(k, value)| RunValue { value, fell: k < falls, progress: None }).collect();
    Some(Record {
        index: cols[0].parse().ok()?,
        generation: cols[1].parse().ok()?,
        seed: cols[2].parse().ok()?,
        values: values?,
        runs,
        score: cols[3 + d + n + 1].parse().ok()?,
    })
}

/// The seed of evaluation `index`'s runs: drawn from the search's seed (below 10⁹, to read).
pub fn job_seed(seed: u64, index: u64) -> u64 {
    rng::mix(rng::mix(seed) ^ index.wrapping_add(1)) % 1_000_000_000
}

impl Optimizer {
    /// Makes a new search directory (which must not exist, or be empty).
    pub fn create(dir: &Path, config: Config) -> Result<Optimizer, RunError> {
        if dir.exists() {
            let empty = fs::read_dir(dir).map_err(io(dir))?.next().is_none();
            if !empty {
                return Err(RunError::Dir(format!(
                    "`{}` exists and is not empty: give a new directory with --dir, or continue that search with --resume {}",
                    dir.display(),
                    dir.display()
                )));
            }
        }
        fs::create_dir_all(dir).map_err(io(dir))?;
        let text = serde_json::to_string_pretty(&config).map_err(|e| RunError::Dir(e.to_string()))?;
        write_atomic(&dir.join(SETTINGS), &format!("{text}\n"))?;
        let evals = dir.join(EVALS);
        fs::write(&evals, format!("{}\n", header(&config))).map_err(io(&evals))?;
        Ok(Optimizer { dir: dir.to_path_buf(), config, records: BTreeMap::new(), elapsed_before: Duration::ZERO, figure: default_figure() })
    }

    /// Opens a search directory to continue it.
    pub fn resume(dir: &Path) -> Result<Optimizer, RunError> {
        let not = |why: String| RunError::Dir(format!("`{}` is not a search directory of mdlc optimize: {why}", dir.display()));
        let settings = dir.join(SETTINGS);
        let text = fs::read_to_string(&settings).map_err(|e| not(format!("cannot read {SETTINGS}: {e}")))?;
        let format = serde_json::from_str::<serde_json::Value>(&text).ok().and_then(|v| v.get("format").and_then(|f| f.as_u64()));
        if format.is_some_and(|f| f != u64::from(FORMAT)) {
            return Err(not(format!("its format is {}, this mdlc reads {FORMAT}", format.unwrap_or_default())));
        }
        let config: Config = serde_json::from_str(&text).map_err(|e| not(format!("{SETTINGS} is damaged: {e}")))?;
        let evals = dir.join(EVALS);
        let text = fs::read_to_string(&evals).map_err(|e| not(format!("cannot read {EVALS}: {e}")))?;
        let mut lines = text.split_inclusive('\n');
        let head = lines.next().unwrap_or_default();
        if head.trim_end() != header(&config) {
            return Err(not(format!("the columns of {EVALS} are not those of its {SETTINGS}")));
        }
        let mut records = BTreeMap::new();
        let mut kept = head.len();
        for (n, line) in lines.enumerate() {
            if !line.ends_with('\n') {
                // Cut off by a crash while it was written: dropped, and evaluated again.
                break;
            }
            let Some(r) = parse_row(line.trim_end(), &config) else {
                return Err(not(format!("line {} of {EVALS} is not an evaluation of this search", n + 2)));
            };
            if records.insert(r.index, r).is_some() {
                return Err(not(format!("line {} of {EVALS} repeats an evaluation", n + 2)));
            }
            kept += line.len();
        }
        if kept < text.len() {
            fs::write(&evals, &text[..kept]).map_err(io(&evals))?;
        }
        let elapsed_before = fs::read_to_string(dir.join(STATE))
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
            .and_then(|v| v.get("elapsed_s").and_then(|e| e.as_f64()))
            .filter(|s| s.is_finite() && *s >= 0.0)
            .map_or(Duration::ZERO, Duration::from_secs_f64);
        Ok(Optimizer { dir: dir.to_path_buf(), config, records, elapsed_before, figure: default_figure() })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The evaluations recorded so far.
    pub fn records(&self) -> impl Iterator<Item = &Record> {
        self.records.values()
    }

    /// Runs the search until its budget, `time` (this invocation's wall time) or Ctrl-C
    /// (`interrupted`), evaluating what is not recorded yet with `evaluator`.
    pub fn run(
        &mut self,
        evaluator: &mut dyn Evaluator,
        time: Option<Duration>,
        interrupted: &(dyn Fn() -> bool + Sync),
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<Outcome, RunError> {
        let started = Instant::now();
        let config = self.config.clone();
        let limit = config.limit();
        let mut search: Box<dyn Search + Send> =
            algo::new(config.algorithm, &config.settings, config.space.start(), rng::mix(config.seed ^ 0x6f70_7469_6d69_7a65));
        let mut index = 0u64;
        let mut generation = 0u64;
        let mut history = Vec::new();
        let mut evaluated_now = 0u64;
        let late = || time.is_some_and(|t| started.elapsed() >= t);
        let stop = || interrupted() || late();
        let ended = loop {
            if limit.is_some_and(|l| index >= l) {
                break Ended::Budget;
            }
            let asked = search.ask();
            let mut jobs = Vec::new();
            for (k, x) in asked.iter().enumerate() {
                let i = index + k as u64;
                if limit.is_some_and(|l| i >= l) {
                    break;
                }
                let values = config.space.values(x);
                let job = Job { index: i, generation, seed: job_seed(config.seed, i), assignment: config.space.assignment(&values), values };
                if let Some(r) = self.records.get(&i) {
                    if r.values != job.values || r.seed != job.seed || r.generation != generation {
                        return Err(RunError::Dir(format!(
                            "evaluation {i} in `{}` is not the one this search asks for: the directory was made by another version of mdlc, or edited",
                            self.dir.join(EVALS).display()
                        )));
                    }
                }
                jobs.push(job);
            }
            let whole = jobs.len() == asked.len();
            let todo: Vec<Job> = jobs.iter().filter(|j| !self.records.contains_key(&j.index)).cloned().collect();
            if !todo.is_empty() {
                if stop() {
                    break if interrupted() { Ended::Interrupted } else { Ended::Time };
                }
                let evals_path = self.dir.join(EVALS);
                let mut file = fs::OpenOptions::new().append(true).open(&evals_path).map_err(io(&evals_path))?;
                let mut failed_io = None;
                let objective = config.objective;
                let result = {
                    let records = &mut self.records;
                    let dir = &self.dir;
                    let elapsed_before = self.elapsed_before;
                    let mut done = |job: &Job, runs: Vec<RunValue>| -> Result<(), String> {
                        let r = Record {
                            index: job.index,
                            generation: job.generation,
                            seed: job.seed,
                            values: job.values.clone(),
                            score: objective.score(&runs),
                            runs,
                        };
                        let line = row(&r);
                        if let Err(e) = writeln!(file, "{line}").and_then(|_| file.flush()) {
                            let m = format!("cannot write `{}`: {e}", evals_path.display());
                            failed_io.get_or_insert(m.clone());
                            return Err(m);
                        }
                        records.insert(r.index, r);
                        evaluated_now += 1;
                        let best = best_of(records.values());
                        let elapsed = elapsed_before + started.elapsed();
                        let p = Progress { generation, evaluations: records.len() as u64, evaluated_now, limit, best, elapsed };
                        write_state(dir, &p).map_err(|e| e.to_string())?;
                        progress(&p);
                        Ok(())
                    };
                    evaluator.evaluate(todo, &stop, &mut done)
                };
                if let Some(m) = failed_io {
                    return Err(RunError::Eval(m));
                }
                match result {
                    Ok(()) => {}
                    Err(Stop::Interrupted) => break Ended::Interrupted,
                    Err(Stop::Failed(m)) => return Err(RunError::Eval(m)),
                }
                if jobs.iter().any(|j| !self.records.contains_key(&j.index)) {
                    break if interrupted() { Ended::Interrupted } else { Ended::Time };
                }
            }
            if !whole {
                break Ended::Budget;
            }
            let scores: Vec<f64> = jobs.iter().map(|j| self.records[&j.index].score).collect();
            let low = scores.iter().copied().fold(f64::INFINITY, f64::min);
            history.push((low, scores.iter().sum::<f64>() / scores.len() as f64));
            search.tell(&scores);
            index += asked.len() as u64;
            generation += 1;
            if let Ok(svg) = super::figure::fitness_svg(&history, &self.figure.0, &self.figure.1) {
                write_atomic(&self.dir.join(FIGURE), &svg)?;
            }
        };
        let best = best_of(self.records.values());
        let p = Progress {
            generation,
            evaluations: self.records.len() as u64,
            evaluated_now,
            limit,
            best: best.clone(),
            elapsed: self.elapsed_before + started.elapsed(),
        };
        write_state(&self.dir, &p)?;
        Ok(Outcome { ended, evaluations: self.records.len() as u64, generations: generation, best, history })
    }
}

/// The lowest score (the earliest of equal ones).
pub fn best_of<'a>(records: impl Iterator<Item = &'a Record>) -> Option<Record> {
    let mut best: Option<&Record> = None;
    for r in records {
        if best.is_none_or(|b| r.score < b.score || (r.score == b.score && r.index < b.index)) {
            best = Some(r);
        }
    }
    best.cloned()
}

fn write_state(dir: &Path, p: &Progress) -> Result<(), RunError> {
    let best =
        p.best.as_ref().map(|b| serde_json::json!({ "eval": b.index, "generation": b.generation, "seed": b.seed, "score": b.score, "values": b.values }));
    let state = serde_json::json!({
        "evaluations": p.evaluations,
        "generation": p.generation,
        "limit": p.limit,
        "best": best,
        "elapsed_s": p.elapsed.as_secs_f64(),
    });
    write_atomic(&dir.join(STATE), &format!("{}\n", serde_json::to_string_pretty(&state).unwrap_or_default()))
}

/// An evaluator of a function, one job after the other (for analytic objectives).
pub struct Function<F>(pub F);

impl<F: FnMut(&Job) -> Result<Vec<RunValue>, Stop>> Evaluator for Function<F> {
    fn evaluate(&mut self, jobs: Vec<Job>, stop: &StopWhen, done: &mut Done) -> Result<(), Stop> {
        for job in jobs {
            if stop() {
                return Ok(());
            }
            let runs = (self.0)(&job)?;
            done(&job, runs).map_err(Stop::Failed)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_searchs_settings_read_back_to_the_bit() {
        // A start value that serde_json's fast float parser read one ulp off (resume then found
        // evaluation 0 "not the one this search asks for"): settings.json must give back every
        // number exactly.
        for x in [-1.8850602308800535_f64, 0.1 + 0.2, std::f64::consts::PI, 5e-324, 1.7976931348623157e308] {
            let back: f64 = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:e}");
        }
    }
    use crate::optimize::objective::{Aggregate, Goal};
    use crate::optimize::space::Dim;

    fn config(kind: Kind, budget: u64) -> Config {
        Config {
            format: FORMAT,
            algorithm: kind,
            settings: Settings { neighbours: 4, population: 6, elite: 1, ..Settings::default() },
            seed: 7,
            runs: 2,
            objective: Objective { goal: Goal::Min, aggregate: Aggregate::Worst, fall_penalty: 1.0, missing: 100.0 },
            space: Space {
                dims: vec![Dim { name: "a".into(), lo: -2.0, hi: 2.0, start: 1.5 }, Dim { name: "b".into(), lo: 0.0, hi: 10.0, start: 9.0 }],
                fixed: vec![("c".into(), 1.0)],
            },
            budget: Some(budget),
            job: serde_json::json!({ "what": "a test" }),
        }
    }

    /// Sphere-like runs: the second run is a bit worse, and a run falls where `a` > 1.9.
    fn runs(job: &Job) -> Vec<RunValue> {
        let f = job.values[0].powi(2) + (job.values[1] - 3.0).powi(2) / 10.0;
        vec![RunValue { value: Some(f), fell: false, progress: None }, RunValue { value: Some(f * 1.01), fell: job.values[0] > 1.9, progress: None }]
    }

    fn never() -> bool {
        false
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mdlc-optimize-test-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_resumed_search_is_the_uninterrupted_one() {
        for kind in [Kind::Hc, Kind::Ga, Kind::Cmaes] {
            let whole = dir(&format!("whole-{}", kind.name()));
            let mut o = Optimizer::create(&whole, config(kind, 23)).unwrap();
            let all = o.run(&mut Function(|j: &Job| Ok(runs(j))), None, &never, &mut |_| {}).unwrap();
            assert_eq!((all.ended, all.evaluations), (Ended::Budget, 23));
            // Stopped after k evaluations (a crash: the k + 1st fails), then resumed, twice.
            let cut = dir(&format!("cut-{}", kind.name()));
            let mut o = Optimizer::create(&cut, config(kind, 23)).unwrap();
            let mut n = 0;
            let crash = o.run(
                &mut Function(|j: &Job| {
                    n += 1;
                    if n > 8 {
                        Err(Stop::Failed("the server died".into()))
                    } else {
                        Ok(runs(j))
                    }
                }),
                None,
                &never,
                &mut |_| {},
            );
            assert!(matches!(crash, Err(RunError::Eval(_))));
            // A half-written last line, as a crash may leave.
            let mut f = fs::OpenOptions::new().append(true).open(cut.join(EVALS)).unwrap();
            write!(f, "8,1,12").unwrap();
            drop(f);
            let mut o = Optimizer::resume(&cut).unwrap();
            assert_eq!(o.records().count(), 8);
            let stop = std::sync::atomic::AtomicBool::new(false);
            let mut m = 0;
            let part = o
                .run(
                    &mut Function(|j: &Job| {
                        m += 1;
                        if m == 5 {
                            stop.store(true, std::sync::atomic::Ordering::SeqCst);
                        }
                        Ok(runs(j))
                    }),
                    None,
                    &|| stop.load(std::sync::atomic::Ordering::SeqCst),
                    &mut |_| {},
                )
                .unwrap();
            assert_eq!((part.ended, part.evaluations), (Ended::Interrupted, 13));
            let mut evaluated = Vec::new();
            let rest = Optimizer::resume(&cut)
                .unwrap()
                .run(
                    &mut Function(|j: &Job| {
                        evaluated.push(j.index);
                        Ok(runs(j))
                    }),
                    None,
                    &never,
                    &mut |_| {},
                )
                .unwrap();
            assert_eq!(evaluated, (13..23).collect::<Vec<_>>(), "{kind:?}: only what was not recorded is evaluated");
            assert_eq!(rest, all, "{kind:?}");
            assert_eq!(fs::read_to_string(cut.join(EVALS)).unwrap(), fs::read_to_string(whole.join(EVALS)).unwrap(), "{kind:?}");
            assert_eq!(fs::read_to_string(cut.join(FIGURE)).unwrap(), fs::read_to_string(whole.join(FIGURE)).unwrap());
            let _ = fs::remove_dir_all(&whole);
            let _ = fs::remove_dir_all(&cut);
        }
    }

    #[test]
    fn the_record_holds_every_evaluation_once_and_a_larger_budget_goes_on() {
        let d = dir("record");
        let mut o = Optimizer::create(&d, config(Kind::Hc, 7)).unwrap();
        let first = o.run(&mut Function(|j: &Job| Ok(runs(j))), None, &never, &mut |_| {}).unwrap();
        assert_eq!(first.generations, 1);
        // More budget on resume: the same search, further.
        let mut settings: serde_json::Value = serde_json::from_str(&fs::read_to_string(d.join(SETTINGS)).unwrap()).unwrap();
        settings["budget"] = 20.into();
        fs::write(d.join(SETTINGS), settings.to_string()).unwrap();
        let more = Optimizer::resume(&d).unwrap().run(&mut Function(|j: &Job| Ok(runs(j))), None, &never, &mut |_| {}).unwrap();
        assert_eq!((more.evaluations, more.generations), (20, 4));
        let text = fs::read_to_string(d.join(EVALS)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "eval,generation,seed,a,b,run1,run2,falls,score");
        let indexes: Vec<u64> = lines[1..].iter().map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
        assert_eq!(indexes, (0..20).collect::<Vec<_>>());
        // The first candidate is the file's start; the best is the lowest score.
        assert!(lines[1].starts_with(&format!("0,0,{},1.5,9,", job_seed(7, 0))), "{}", lines[1]);
        let best = more.best.unwrap();
        assert!(lines[1..].iter().all(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap() >= best.score));
        let state: serde_json::Value = serde_json::from_str(&fs::read_to_string(d.join(STATE)).unwrap()).unwrap();
        assert_eq!(state["evaluations"], 20);
        assert_eq!(state["best"]["score"].as_f64(), Some(best.score));
        // A search directory is not made twice, and a directory that is none is not resumed.
        assert!(matches!(Optimizer::create(&d, config(Kind::Hc, 7)), Err(RunError::Dir(_))));
        fs::write(d.join(EVALS), "eval,generation\n").unwrap();
        assert!(matches!(Optimizer::resume(&d), Err(RunError::Dir(_))));
        assert!(matches!(Optimizer::resume(&d.join("nothing")), Err(RunError::Dir(_))));
        let _ = fs::remove_dir_all(&d);
    }
}
