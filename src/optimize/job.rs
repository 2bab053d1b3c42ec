//! What a search's job is, beside each candidate's parameters and seed: the behaviors it runs
//! (their copies in the search directory), the measure and the servers ([`JobSpec`], kept in
//! settings.json as `job`); the arguments of the `mdlc eval` that runs one on a cluster, and the
//! in-process evaluator of a search ([`JobSpec::local`]).

use super::local::{Local, Sources, Text};
use super::run::Job;
use crate::driver::{self, Options};
use crate::eval::{self, Metric, Plan, Servers};
use crate::robot::{Robot, RobotError};
use crate::server::{Kind, Pacing};
use std::path::{Path, PathBuf};

/// What a job needs beside its parameters and seed (kept in settings.json as `job`: its serde
/// form is that of the search directories already made, which must still resume).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct JobSpec {
    /// The behavior as named on the command line (for reports).
    pub file: String,
    /// The copy in the search directory that the jobs run.
    pub behavior: String,
    pub prep: Option<String>,
    #[serde(default)]
    pub then: Option<String>,
    pub metric: String,
    pub duration: Option<f64>,
    pub from: Option<f64>,
    /// How each run starts (`--start`; none: the metric's default, face down for a get-up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<eval::Start>,
    pub robot: Option<String>,
    /// The managed server each job starts (`rcssservermj`, `simspark`); none: the robot's own.
    /// (Searches made before `servers` existed; new ones leave it out.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub server: Option<String>,
    /// The managed servers each job runs on, one after the other; none: the robot's own.
    #[serde(default)]
    pub servers: Vec<String>,
    /// How many evaluations run at once, as `--jobs` said (none: one per core); a resumed
    /// search keeps it unless told again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jobs: Option<usize>,
}

/// Why a search's in-process evaluator could not be made.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A behavior of the search directory cannot be read.
    #[error("cannot read `{}`: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// The robot does not run on a server the job names.
    #[error("{0}")]
    Robot(#[from] RobotError),
    /// The behaviors, with the file's own values, make no program.
    #[error("`{file}`: {source}")]
    Build { file: String, source: driver::BuildError },
    /// The evaluation cannot run as planned.
    #[error("{0}")]
    Plan(#[from] eval::Error),
}

impl JobSpec {
    /// The servers each job runs on in turn (`None`: the robot's own).
    pub fn servers(&self) -> Vec<Option<String>> {
        match (&self.servers[..], &self.server) {
            ([], s) => vec![s.clone()],
            (all, _) => all.iter().cloned().map(Some).collect(),
        }
    }

    /// Where the jobs run, for a reader.
    pub fn servers_named(&self) -> String {
        let named: Vec<String> = self.servers().into_iter().flatten().collect();
        match &named[..] {
            [] => "the robot's own server".to_string(),
            [one] => one.clone(),
            all => format!("{} (the runs of both)", all.join(" and ")),
        }
    }

    /// The behaviors run with the searched one, each with its `mdlc eval` flag.
    pub fn others(&self) -> impl Iterator<Item = (&'static str, &String)> {
        [("--prep", &self.prep), ("--then", &self.then)].into_iter().filter_map(|(f, p)| p.as_ref().map(|p| (f, p)))
    }

    /// The in-process evaluator of a search: its behaviors read from the search directory
    /// `dir`, a plan per server each candidate is scored on (with `per_server` runs), `jobs`
    /// candidates at once. `given` is the robot of the job's `robot` (which the caller loads),
    /// `interrupted` what the evaluator asks during a candidate's runs (Ctrl-C).
    pub fn local(&self, dir: &Path, metric: Metric, per_server: u32, jobs: usize, given: Option<Robot>, interrupted: fn() -> bool) -> Result<Local, Error> {
        let read = |name: &str| {
            let path = dir.join(name);
            let bytes = std::fs::read(&path).map_err(|source| Error::Read { path, source })?;
            Ok::<_, Error>(Text { bytes, options: Options::default().for_file(name) })
        };
        let sources =
            Sources { main: read(&self.behavior)?, prep: self.prep.as_deref().map(read).transpose()?, then: self.then.as_deref().map(read).transpose()? };
        let robot = driver::preview(&sources.main.bytes, given.as_ref(), &sources.main.options).robot.into_owned();
        let mut plans = Vec::new();
        for on in self.servers() {
            let robot = match on.as_deref().and_then(Kind::from_name) {
                Some(kind) => robot.on(kind.protocol())?,
                None => robot.clone(),
            };
            // The file's own values: the plan's programs are each candidate's.
            let programs = sources.build(&robot, &[]).map_err(|source| Error::Build { file: self.file.clone(), source })?;
            let mut plan = Plan::new(self.file.clone(), robot, programs, metric);
            plan.runs = per_server;
            plan.duration = self.duration.unwrap_or(plan.duration);
            plan.from = self.from.unwrap_or(plan.from);
            plan.start = self.start.unwrap_or(plan.start);
            plan.servers = Servers::Managed { jobs: 1, pacing: Pacing::Fast };
            plan.check()?;
            plans.push(plan);
        }
        Ok(Local { sources, plans, jobs, interrupted })
    }
}

/// The arguments of every job's `mdlc eval`: the measure, `runs` runs, one at a time, a JSON
/// report, and the job's duration, start of measurement and robot.
pub fn shared_args(spec: &JobSpec, runs: u32) -> Vec<String> {
    let mut a: Vec<String> =
        ["--metric", &spec.metric, "--runs", &runs.to_string(), "--jobs", "1", "--format", "json", "--color", "never"].iter().map(|s| s.to_string()).collect();
    if let Some(d) = spec.duration {
        a.extend(["--duration".to_string(), d.to_string()]);
    }
    if let Some(f) = spec.from {
        a.extend(["--from".to_string(), f.to_string()]);
    }
    if let Some(s) = spec.start {
        a.extend(["--start".to_string(), s.name().to_string()]);
    }
    if let Some(r) = &spec.robot {
        a.extend(["--robot".to_string(), r.clone()]);
    }
    a
}

/// The arguments of one job's `mdlc eval`: its seed and its parameters (`--params JSON`).
pub fn job_args(job: &Job) -> Vec<String> {
    let params: serde_json::Map<String, serde_json::Value> = job.assignment.iter().map(|(n, v)| (n.clone(), serde_json::json!(v))).collect();
    vec!["--seed".into(), job.seed.to_string(), "--params".into(), serde_json::Value::Object(params).to_string()]
}

/// The name of `file`'s copy in the search directory: `stem` and its extension.
pub fn copy_name(stem: &str, file: &str) -> String {
    format!("{stem}.{}", Path::new(file).extension().map_or("xml".into(), |s| s.to_string_lossy().into_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_reads_and_writes_as_the_search_directories_keep_it() {
        // A search made before `servers` and `then`: one server, or none (the robot's own).
        let old: JobSpec = serde_json::from_str(
            r#"{"file": "w.xml", "behavior": "behavior.xml", "prep": null, "metric": "walk", "duration": null, "from": 2.0, "robot": "t1", "server": "simspark"}"#,
        )
        .unwrap();
        assert_eq!((old.servers(), old.servers_named()), (vec![Some("simspark".to_string())], "simspark".to_string()));
        let spec = JobSpec { server: None, servers: vec!["rcssservermj".into(), "simspark".into()], then: Some("then.xml".into()), ..old };
        assert_eq!(
            serde_json::to_string(&spec).unwrap(),
            r#"{"file":"w.xml","behavior":"behavior.xml","prep":null,"then":"then.xml","metric":"walk","duration":null,"from":2.0,"robot":"t1","servers":["rcssservermj","simspark"]}"#
        );
        assert_eq!(spec.servers_named(), "rcssservermj and simspark (the runs of both)");
        assert_eq!(spec.others().collect::<Vec<_>>(), [("--then", &"then.xml".to_string())]);
        assert_eq!(copy_name("prep", "dir/p.mdl"), "prep.mdl");
        assert_eq!(shared_args(&spec, 3).join(" "), "--metric walk --runs 3 --jobs 1 --format json --color never --from 2 --robot t1");
        // A get-up from the back says how its runs start; the job's JSON keeps it.
        let back = JobSpec { metric: "getup".into(), start: Some(eval::Start::FaceUp), ..spec };
        assert!(serde_json::to_string(&back).unwrap().contains(r#""start":"face-up""#));
        assert!(shared_args(&back, 1).join(" ").contains("--start face-up"));
    }
}
