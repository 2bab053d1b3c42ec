//! Candidates evaluated on a Ray cluster: each job an `mdlc eval --params --format json` there,
//! sent through `scripts/ray_executor.py` (JSON lines on its standard input and output;
//! docs/optimize.md), whose `Report` is read back. What to start (the interpreter, the script,
//! the executables the cluster runs) is the caller's: a [`Launch`].

use super::job::{job_args, shared_args, JobSpec};
use super::local;
use super::objective::RunValue;
use super::run::{Done, Evaluator, Job, Stop, StopWhen};
use crate::eval::Report;
use std::collections::{HashMap, VecDeque};
use std::ffi::OsString;
use std::io::{BufRead, BufReader, Lines, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

/// How many times a job whose server died is run again before the search stops.
pub const RETRIES: u32 = 2;

/// The exit statuses of `mdlc` that a cluster job's end is read from (the CLI's `exit` uses
/// these); any other is a failure.
pub mod exit {
    /// The runs were made: the report is on standard output.
    pub const OK: i32 = 0;
    /// The server could not be started or reached, died, or stopped answering.
    pub const SERVER: i32 = 3;
    /// Stopped by Ctrl-C.
    pub const INTERRUPTED: i32 = crate::server::EXIT_INTERRUPTED;
}

/// What the executor is started with: the caller's to find.
#[derive(Clone, Debug)]
pub struct Launch {
    /// The Python interpreter that runs the executor.
    pub python: PathBuf,
    /// The executor, `scripts/ray_executor.py`.
    pub script: PathBuf,
    /// The mdlc executable the cluster's jobs run (`--mdlc`).
    pub mdlc: OsString,
    /// The rcssservermj executable the cluster's jobs start (`--rcssservermj`), if one is given.
    pub rcssservermj: Option<OsString>,
    /// Asked when the executor stops answering or a job's server failed: true means Ctrl-C,
    /// and the search stops as interrupted.
    pub interrupted: fn() -> bool,
}

/// Why the executor could not be started.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A behavior of the search directory cannot be read.
    #[error("cannot read `{}`: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// The executor could not be started.
    #[error("cannot start the Ray executor ({}): {source}", .script.display())]
    Start { script: PathBuf, source: std::io::Error },
    /// The executor was started without a pipe to it.
    #[error("the Ray executor has no standard {0}")]
    Pipe(&'static str),
    /// The executor did not say it is connected: what it said instead, if anything.
    #[error("the Ray executor could not connect to `{address}`{}", match .said { Some(l) => format!(": {l}"), None => " (see its messages above)".to_string() })]
    Connect { address: String, said: Option<String> },
}

/// How one cluster job (`mdlc eval` there) ended.
enum JobEnd {
    Done(Vec<RunValue>),
    /// The server could not be started or died: run it again.
    Server(String),
    Interrupted,
    Failed(String),
}

/// What the cluster's `mdlc eval` said, from its exit status, standard output (its `Report`)
/// and standard error.
fn judge(code: Option<i32>, stdout: &str, stderr: &str) -> JobEnd {
    let why = || {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("started rcssservermj") && !l.starts_with("eval:")).collect();
        lines.join("\n")
    };
    match code {
        Some(exit::OK) => match serde_json::from_str::<Report>(stdout.trim()) {
            Ok(r) => JobEnd::Done(local::run_values(&r)),
            Err(e) => JobEnd::Failed(format!("mdlc eval printed no report it could read ({e}): {}", stdout.lines().next().unwrap_or(""))),
        },
        Some(exit::SERVER) => JobEnd::Server(why()),
        Some(exit::INTERRUPTED) | None => JobEnd::Interrupted,
        Some(c) => JobEnd::Failed(format!("mdlc eval failed (exit {c}): {}", why())),
    }
}

/// Jobs on a Ray cluster, through `scripts/ray_executor.py` (JSON lines on its standard input
/// and output; docs/optimize.md), `jobs` at once.
pub struct Ray {
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Lines<BufReader<ChildStdout>>,
    files: serde_json::Value,
    args: Vec<String>,
    jobs: usize,
    interrupted: fn() -> bool,
}

impl Ray {
    /// The executor started by `launch` and connected to the cluster at `address`, for the
    /// jobs of `spec` (its behaviors read from the search directory `dir`), `runs` runs each.
    pub fn start(address: &str, launch: Launch, spec: &JobSpec, dir: &Path, runs: u32, jobs: usize) -> Result<Ray, Error> {
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).map_err(|source| Error::Read { path: dir.join(name), source });
        let mut files = serde_json::Map::new();
        files.insert(spec.behavior.clone(), read(&spec.behavior)?.into());
        let mut args = vec![spec.behavior.clone()];
        args.extend(shared_args(spec, runs));
        if let Some(Some(s)) = spec.servers().first() {
            args.extend(["--server".to_string(), s.clone()]);
        }
        for (flag, p) in spec.others() {
            files.insert(p.clone(), read(p)?.into());
            args.extend([flag.to_string(), p.clone()]);
        }
        let mut cmd = Command::new(&launch.python);
        cmd.arg(&launch.script).arg("--address").arg(address).arg("--mdlc").arg(&launch.mdlc);
        if let Some(s) = &launch.rcssservermj {
            cmd.arg("--rcssservermj").arg(s);
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|source| Error::Start { script: launch.script.clone(), source })?;
        let stdin = child.stdin.take().ok_or(Error::Pipe("input"))?;
        let stdout = child.stdout.take().ok_or(Error::Pipe("output"))?;
        let mut lines = BufReader::new(stdout).lines();
        // Its first line says it is connected.
        match lines.next() {
            Some(Ok(l)) if serde_json::from_str::<serde_json::Value>(&l).ok().and_then(|v| v.get("ready").and_then(|r| r.as_bool())) == Some(true) => {}
            other => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(Error::Connect {
                    address: address.to_string(),
                    said: match other {
                        Some(Ok(l)) => Some(l),
                        _ => None,
                    },
                });
            }
        }
        Ok(Ray { child, stdin: Some(stdin), lines, files: serde_json::Value::Object(files), args, jobs, interrupted: launch.interrupted })
    }

    fn submit(&mut self, job: &Job) -> Result<(), String> {
        let mut args = self.args.clone();
        args.extend(job_args(job));
        let line = serde_json::json!({ "id": job.index, "args": args, "files": self.files });
        let Some(stdin) = self.stdin.as_mut() else { return Err("the Ray executor is closed".into()) };
        writeln!(stdin, "{line}").and_then(|_| stdin.flush()).map_err(|e| format!("the Ray executor stopped: {e}"))
    }
}

impl Evaluator for Ray {
    fn evaluate(&mut self, jobs: Vec<Job>, stop: &StopWhen, done: &mut Done) -> Result<(), Stop> {
        let mut pending: VecDeque<Job> = jobs.into();
        let mut running: HashMap<u64, (Job, u32)> = HashMap::new();
        loop {
            while running.len() < self.jobs && !stop() {
                let Some(job) = pending.pop_front() else { break };
                self.submit(&job).map_err(Stop::Failed)?;
                running.insert(job.index, (job, 0));
            }
            if running.is_empty() {
                return Ok(());
            }
            let line = match self.lines.next() {
                Some(Ok(l)) => l,
                _ if (self.interrupted)() => return Err(Stop::Interrupted),
                _ => return Err(Stop::Failed("the Ray executor stopped (see its messages above)".into())),
            };
            let v: serde_json::Value =
                serde_json::from_str(&line).map_err(|e| Stop::Failed(format!("the Ray executor said something unreadable: {e}: {line}")))?;
            let id = v.get("id").and_then(|i| i.as_u64());
            let Some((job, tries)) = id.and_then(|id| running.remove(&id)) else {
                return Err(Stop::Failed(format!("the Ray executor answered a job it was not given: {line}")));
            };
            let text = |k: &str| v.get(k).and_then(|s| s.as_str()).unwrap_or("").to_string();
            let code = v.get("code").and_then(|c| c.as_i64()).map(|c| c as i32);
            match judge(code, &text("stdout"), &text("stderr")) {
                JobEnd::Done(runs) => done(&job, runs).map_err(Stop::Failed)?,
                JobEnd::Server(_) if tries < RETRIES && !(self.interrupted)() => {
                    self.submit(&job).map_err(Stop::Failed)?;
                    running.insert(job.index, (job, tries + 1));
                }
                JobEnd::Server(why) => return Err(Stop::Failed(format!("evaluation {}: the server failed {} times: {why}", job.index, RETRIES + 1))),
                JobEnd::Interrupted => return Err(Stop::Interrupted),
                JobEnd::Failed(why) => return Err(Stop::Failed(format!("evaluation {}: {why}", job.index))),
            }
        }
    }
}

impl Drop for Ray {
    fn drop(&mut self) {
        // End of input: the executor disconnects and exits.
        drop(self.stdin.take());
        let _ = self.child.wait();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_jobs_end_is_read_from_its_exit_status_and_output() {
        // A cluster's `mdlc eval --format json`: its report, read whole.
        let run = |value: &str, fell: &str| {
            format!(
                r#"{{"run": 1, "seed": 5, "start": {{"x": -2.0, "y": 0.0, "yaw_deg": 0.5, "pose": "stand", "settle_s": 0.6}}, "value": {value}, "note": null, "refused": null, "window_s": [2.0, 12.0], "forward_m_s": null, "lateral_m_s": null, "drift_deg_s": null, "oscillation_deg_s": null, "fell": {fell}, "torso_height_m": null, "main_start_s": 0.0, "game_time_s": null, "cycles": 600, "missed": 0}}"#
            )
        };
        let out = format!(
            r#"{{"file": "w.xml", "robot": "nao", "protocol": "rcssmj", "metric": "walk", "unit": "m/s", "start": "stand", "runs": 2, "asked": 2, "duration_s": 12.0, "from_s": 2.0, "mean": 0.25, "sd": 0.0, "falls": 1, "refused": 0, "values": [0.25], "details": [{}, {}]}}"#,
            run("0.25", "null"),
            run("null", r#"{"time_s": 3.0, "how": "face"}"#)
        );
        match judge(Some(0), &out, "") {
            JobEnd::Done(runs) => {
                assert_eq!(runs, vec![RunValue { value: Some(0.25), fell: false, progress: None }, RunValue { value: None, fell: true, progress: None }])
            }
            _ => panic!("not done"),
        }
        assert!(matches!(judge(Some(0), "not json", ""), JobEnd::Failed(_)));
        // Something else's JSON is not a report.
        assert!(matches!(judge(Some(0), r#"{"details": [{"value": 0.25, "fell": null}]}"#, ""), JobEnd::Failed(_)));
        // A server that could not start or died: run again.
        assert!(matches!(judge(Some(3), "", "started rcssservermj (pid 1)\nerror: the server died"), JobEnd::Server(w) if w == "error: the server died"));
        assert!(matches!(judge(Some(exit::INTERRUPTED), "", ""), JobEnd::Interrupted));
        assert!(matches!(judge(None, "", ""), JobEnd::Interrupted));
        assert!(matches!(judge(Some(2), "", "error: bad"), JobEnd::Failed(w) if w.contains("exit 2") && w.contains("error: bad")));
    }
}
