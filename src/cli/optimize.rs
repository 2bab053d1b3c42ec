//! `mdlc optimize`: a search over a behavior's parameters (`mdlc::optimize`), each candidate
//! measured by `mdlc::eval`: in this process, K candidates at once, each on managed servers of
//! its own (`optimize::local`), or as `mdlc eval` jobs on a Ray cluster through
//! `scripts/ray_executor.py`, whose JSON `Report` is read back (docs/optimize.md).

use super::{exit, report, say, Error, Source};
use mdlc::eval::{Metric, Plan, Report, Servers};
use mdlc::optimize::algo::{Init, Kind, Settings};
use mdlc::optimize::local::{self, Local, Sources, Text};
use mdlc::optimize::objective::{Aggregate, Goal, Objective, RunValue};
use mdlc::optimize::run::{self, Config, Ended, Evaluator, Job, Optimizer, Progress, Record, Stop};
use mdlc::optimize::space;
use mdlc::server::{self, Pacing};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A run that measured nothing scores this (before a fall's penalty).
const MISSING: f64 = 100.0;
/// How many times a cluster's job whose server died is run again before the search stops.
const RETRIES: u32 = 2;

/// `mdlc optimize`'s command line.
#[derive(clap::Args)]
pub struct Args {
    /// The behavior whose parameters are searched (not needed with --resume).
    #[arg(value_name = "FILE", required_unless_present = "resume")]
    pub file: Option<String>,
    /// What to optimize: a measure of `mdlc eval`, or the thesis's fitness (eq. 7.1).
    #[arg(long, value_enum, required_unless_present = "resume", conflicts_with = "resume")]
    pub metric: Option<Metric>,
    /// The search algorithm.
    #[arg(long, value_enum, required_unless_present = "resume", conflicts_with = "resume")]
    pub algorithm: Option<Kind>,
    /// Evaluations in all (with --resume: a new total for the same search).
    #[arg(long, value_name = "EVALS", value_parser = parse_budget)]
    pub budget: Option<u64>,
    /// Stop after this much wall time (seconds, or 90s, 30m, 2h, 1h30m); what is under way finishes.
    #[arg(long, value_name = "DURATION", value_parser = parse_duration)]
    pub time: Option<std::time::Duration>,
    #[command(flatten)]
    pub runs: super::args::Runs,
    /// The search's seed: the same seed, the same search.
    #[arg(long, default_value_t = 1, conflicts_with = "resume")]
    pub seed: u64,
    /// Write the best behavior here: the file with the found values and a provenance comment.
    #[arg(long, value_name = "FILE")]
    pub out: Option<String>,
    /// The search directory (default: FILE's stem + `.optimize`); it must be new or empty.
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    pub dir: Option<String>,
    /// Continue the search in DIR (its settings are DIR's; --budget, --time, --jobs, --out
    /// and --cluster may be given).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<String>,
    /// A TOML file that narrows ranges (`kp = [2, 6]`), fixes values (`kd = 0.1`) or chooses
    /// the searched parameters (`search = ["kp"]`); docs/optimize.md.
    #[arg(long, value_name = "FILE.toml", conflicts_with = "resume")]
    pub space: Option<String>,
    /// How a candidate's runs make its score.
    #[arg(long, value_enum, default_value_t = Aggregate::Worst, conflicts_with = "resume")]
    pub aggregate: Aggregate,
    /// Whether the measure is better high or low (default: low for getup and fitness).
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub goal: Option<Goal>,
    /// Added to a run's score when the robot fell (default 1; catch 0).
    #[arg(long, value_name = "X", allow_negative_numbers = true, conflicts_with = "resume")]
    pub fall_penalty: Option<f64>,
    /// The GA's population (default 100, Tables 7.5 and 7.10).
    #[arg(long, value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(2..=100000), conflicts_with = "resume")]
    pub population: Option<usize>,
    /// Where the GA's first population is drawn: uniformly in the ranges (Table 7.5), or
    /// the file's values and neighbours of them (each parameter within ±10 % of its range).
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub init: Option<Init>,
    /// CMA-ES's initial step size, as a share of every range (default 0.3; 0.05–0.1 for a
    /// behavior that works and lives in a narrow basin, such as a walk).
    #[arg(long, value_name = "S", value_parser = super::args::parse_share, conflicts_with = "resume")]
    pub sigma: Option<f64>,
    /// Seconds of behavior time per run (as `mdlc eval --duration`).
    #[arg(long, value_name = "S", value_parser = super::args::parse_seconds, conflicts_with = "resume")]
    pub duration: Option<f64>,
    /// Gaits are measured from this many seconds into the behavior (as `mdlc eval --from`).
    #[arg(long, value_name = "S", value_parser = super::args::parse_nonnegative_seconds, conflicts_with = "resume")]
    pub from: Option<f64>,
    #[command(flatten)]
    pub sequence: super::args::Sequence,
    /// The robot (as `mdlc check --robot`).
    #[arg(long, value_name = "ROBOT", conflicts_with = "resume")]
    pub robot: Option<String>,
    /// The server each evaluation starts: rcssservermj, or simspark (the NAO's; built by
    /// scripts/setup-simspark), or both (`rcssservermj,simspark`): each candidate is then run on
    /// each and scored over the runs of both (with the default `--aggregate worst`, its worst).
    /// Default: the robot's own (every built-in robot: rcssservermj).
    #[arg(long, value_enum, value_delimiter = ',', value_name = "SERVER[,SERVER]", conflicts_with = "resume")]
    pub server: Vec<server::Kind>,
    /// Run the evaluations on a Ray cluster (ray://HOST:PORT) through scripts/ray_executor.py.
    #[arg(long, value_name = "ray://HOST:PORT")]
    pub cluster: Option<String>,
    /// Hold a parameter at a value for the whole search (`NAME=VALUE`, as `mdlc eval --param`):
    /// it is not searched, and it is written back with the best values.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = super::args::parse_param, conflicts_with = "resume")]
    pub params: Vec<mdlc::lower::Given>,
    /// How to print the result on standard output: lines, or one JSON object (its fields in
    /// docs/optimize.md).
    #[arg(long, value_enum, default_value_t = super::Format::Human)]
    pub format: super::Format,
    /// When to color diagnostics (auto: when standard error is a terminal and NO_COLOR is unset).
    #[arg(long, value_enum, default_value_t = super::check::Color::Auto)]
    pub color: super::check::Color,
}

/// What a job needs beside its parameters and seed (kept in settings.json as `job`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct JobSpec {
    /// The behavior as named on the command line (for reports).
    file: String,
    /// The copy in the search directory that the jobs run.
    behavior: String,
    prep: Option<String>,
    #[serde(default)]
    then: Option<String>,
    metric: String,
    duration: Option<f64>,
    from: Option<f64>,
    robot: Option<String>,
    /// The managed server each job starts (`rcssservermj`, `simspark`); none: the robot's own.
    /// (Searches made before `servers` existed; new ones leave it out.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    server: Option<String>,
    /// The managed servers each job runs on, one after the other; none: the robot's own.
    #[serde(default)]
    servers: Vec<String>,
}

/// Whether more of the metric is better.
fn default_goal(m: Metric) -> Goal {
    if m.higher_is_better() {
        Goal::Max
    } else {
        Goal::Min
    }
}

/// Why a search on two servers cannot run on a cluster.
const ONE_SERVER_ON_A_CLUSTER: &str = "--cluster runs each evaluation on the cluster's server: score on two servers locally, without --cluster";

pub fn run(args: Args) -> Result<(), Error> {
    if args.server.len() > 1 && args.cluster.is_some() {
        return Err(Error::Usage(ONE_SERVER_ON_A_CLUSTER.to_string()));
    }
    let resumed = args.resume.is_some();
    if resumed && (args.runs.runs.is_some() || args.sequence.prep.is_some() || args.sequence.then.is_some()) {
        return Err(Error::Usage("--runs, --prep and --then are the search's own: a resumed search keeps them (leave them out with --resume)".to_string()));
    }
    let mut opt = match &args.resume {
        Some(dir) => resume(dir, &args)?,
        None => create(&args)?,
    };
    let spec: JobSpec = serde_json::from_value(opt.config.job.clone())
        .map_err(|e| Error::Usage(format!("`{}` is not a search directory of this mdlc: its job settings: {e}", opt.dir().display())))?;
    if let (true, Some(f)) = (resumed, &args.file) {
        if *f != spec.file {
            return Err(Error::Usage(format!("`{}` is a search of `{}`, not `{f}`: leave FILE out with --resume", opt.dir().display(), spec.file)));
        }
    }
    let Some(metric) = Metric::from_name(&spec.metric) else {
        return Err(Error::Usage(format!("`{}`: unknown metric `{}`", opt.dir().display(), spec.metric)));
    };
    let dir = opt.dir().to_path_buf();
    // The write-back must work before the search starts, not after it.
    let behavior_text =
        std::fs::read_to_string(dir.join(&spec.behavior)).map_err(|e| Error::Usage(format!("cannot read `{}`: {e}", dir.join(&spec.behavior).display())))?;
    if let Some(out) = &args.out {
        let start = opt.config.space.assignment(&opt.config.space.dims.iter().map(|d| d.start).collect::<Vec<_>>());
        mdlc::optimize::writeback::write_back(&behavior_text, &start, &[])
            .map_err(|e| Error::Usage(format!("--out {out}: cannot write the values back into `{}`: {e}", spec.file)))?;
    }
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    let exe = std::env::current_exe().map_err(|e| Error::Usage(format!("cannot find the mdlc executable to run the evaluations: {e}")))?;
    let servers = spec.servers();
    if servers.len() > 1 && args.cluster.is_some() {
        return Err(Error::Usage(ONE_SERVER_ON_A_CLUSTER.to_string()));
    }
    // The evaluations start their own servers: SimSpark must be built, rcssservermj installed.
    let on = |kind: server::Kind| servers.iter().any(|s| s.as_deref() == Some(kind.name()));
    if on(server::Kind::Simspark) && args.cluster.is_none() {
        super::run::installed(server::Kind::Simspark)?;
    }
    let server_exe = match server::locate_executable() {
        _ if !servers.iter().any(|s| s.as_deref() != Some(server::Kind::Simspark.name())) => None,
        Ok(p) => Some(p),
        Err(e @ server::ServerError::NotInstalled { .. }) if args.cluster.is_none() => {
            super::run::set_up_python(&e)?;
            server::locate_executable().ok()
        }
        Err(_) => None,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = args.runs.jobs.unwrap_or(cores).max(1);
    let unit = metric.unit();
    opt.figure = (format!("{}: {} by {}, seed {}", spec.file, metric.name(), opt.config.algorithm.what(), opt.config.seed), unit.to_string());
    // A candidate's runs are those on each server in turn (docs/optimize.md).
    let per_server = (opt.config.runs / servers.len() as u32).max(1);
    let mut evaluator: Box<dyn Evaluator> = match &args.cluster {
        None => Box::new(local_evaluator(&spec, &dir, metric, per_server, jobs)?),
        Some(address) => Box::new(Ray::start(address, &exe, server_exe.as_deref(), &spec, &dir, opt.config.runs, jobs).map_err(Error::Server)?),
    };
    say(&format!(
        "optimize: {} {} of `{}` by {} ({}), {} run{} per candidate ({}), {} at once{}{}",
        if resumed { "resuming the search" } else { "searching" },
        opt.config.space.dims.iter().map(|d| format!("`{}`", d.name)).collect::<Vec<_>>().join(", "),
        spec.file,
        opt.config.algorithm.what(),
        opt.config.algorithm.name(),
        opt.config.runs,
        if opt.config.runs == 1 { "" } else { "s" },
        opt.config.objective.aggregate.name(),
        jobs,
        args.cluster.as_deref().map_or(String::new(), |c| format!(" on {c}")),
        if resumed { format!(", {} evaluations recorded", opt.records().count()) } else { String::new() },
    ));
    let mut line = ProgressLine::new(metric, opt.config.objective);
    let outcome = opt.run(evaluator.as_mut(), args.time, &server::interrupted, &mut |p| line.show(p));
    line.clear();
    drop(evaluator);
    let outcome = outcome.map_err(|e| {
        let kept = format!("\nthe search so far is in `{}`: continue it with --resume {}", dir.display(), dir.display());
        match e {
            run::RunError::Eval(m) => Error::Server(m).kept(kept),
            e => Error::Usage(e.to_string()).kept(kept),
        }
    })?;
    let mut text = match args.format {
        super::Format::Human => summary(&spec, metric, &opt, &outcome, &dir),
        super::Format::Json => String::new(),
    };
    let mut unwritten = false;
    if let (Some(out), Some(best)) = (&args.out, &outcome.best) {
        let values = opt.config.space.assignment(&best.values);
        let lines = provenance(&spec, metric, &opt.config, best, outcome.evaluations);
        let written = mdlc::optimize::writeback::write_back(&behavior_text, &values, &lines)
            .map_err(|e| e.to_string())
            .and_then(|t| std::fs::write(out, t).map_err(|e| e.to_string()));
        match written {
            Ok(()) if args.format == super::Format::Human => text.push_str(&format!("wrote {out}: `{}` with the best values\n", spec.file)),
            Ok(()) => {}
            Err(e) => {
                report(&format!("cannot write `{out}`: {e}"));
                unwritten = true;
            }
        }
    }
    if args.format == super::Format::Json {
        text = format!("{}\n", summary_json(&spec, metric, &opt, &outcome, &dir, args.out.as_deref().filter(|_| !unwritten)));
    }
    let _ = std::io::stdout().write_all(text.as_bytes());
    let interrupted = (outcome.ended == Ended::Interrupted).then(|| Error::Interrupted.kept(format!(": continue the search with --resume {}", dir.display())));
    match (interrupted, unwritten) {
        (Some(e), false) => Err(e),
        // Both: the way to resume is said too, and the exit status is that of the --out that
        // could not be written (said above).
        (Some(e), true) => {
            report(&e.to_string());
            Err(Error::UsageSaid)
        }
        (None, true) => Err(Error::UsageSaid),
        (None, false) => Ok(()),
    }
}

/// A new search: the file, its space, the directory.
fn create(args: &Args) -> Result<Optimizer, Error> {
    let Some(file) = &args.file else { return Err(Error::Usage("give the behavior to optimize (FILE), or a search to continue with --resume DIR".into())) };
    let Some(metric) = args.metric else {
        return Err(Error::Usage("give the measure to optimize with --metric walk|side|turn|kick|catch|getup|fitness".into()));
    };
    let Some(algorithm) = args.algorithm else { return Err(Error::Usage("give the algorithm with --algorithm hc|ga|cmaes".into())) };
    if args.fall_penalty.is_some_and(|p| !p.is_finite() || p < 0.0) {
        return Err(Error::Usage("--fall-penalty is a finite number ≥ 0".into()));
    }
    if file == "-" {
        return Err(Error::Usage("a search reads its behavior again on resume: give a file, not standard input".into()));
    }
    let robot = args.robot.as_deref().map(super::load_robot).transpose()?;
    let source = Source::read(file, robot.clone(), mdlc::driver::Options::default(), args.color)?;
    if source.is_bytecode() {
        return Err(Error::Usage(format!("`{file}` is bytecode, with its parameters fixed: optimize its source")));
    }
    // The file must check clean (its diagnostics are shown) before anything is searched.
    source.compile()?;
    let text = source.text();
    let preview = mdlc::driver::preview(&source.bytes, robot.as_ref(), &source.options);
    let params = preview.params.unwrap_or_default();
    let space_text = match &args.space {
        Some(p) => Some(std::fs::read_to_string(p).map_err(|e| Error::Usage(format!("cannot read `{p}`: {e}")))?),
        None => None,
    };
    if let Some(e) = super::misfit_param(&args.params, [Some(params.clone())]) {
        return Err(Error::Usage(format!("{e} (`{file}`)")));
    }
    let mut space = space::build(&params, space_text.as_deref()).map_err(|e| {
        // Shown as diagnostics, each in its file: the behavior's, then the space file's.
        let render = mdlc::diag::RenderOptions { color: super::check::stderr_color(args.color), ..Default::default() };
        let mut out = mdlc::diag::render_human(file, &text, &e.behavior, render);
        out += &mdlc::diag::render_human(args.space.as_deref().unwrap_or_default(), space_text.as_deref().unwrap_or_default(), &e.space_file, render);
        let _ = std::io::stderr().write_all(out.as_bytes());
        Error::UsageSaid
    })?;
    // A `--param` holds its parameter: out of the searched ones, into the fixed ones.
    for g in &args.params {
        space.dims.retain(|d| d.name != g.name);
        space.fixed.retain(|(n, _)| *n != g.name);
        space.fixed.push((g.name.clone(), g.value));
    }
    if space.dims.is_empty() {
        return Err(Error::Usage(format!("--param holds every parameter the search would vary: nothing of `{file}` is left to search")));
    }
    let mut settings = Settings::default();
    if let Some(p) = args.population {
        settings.population = p;
        settings.elite = settings.elite.min(p.saturating_sub(1));
    }
    if let Some(i) = args.init {
        settings.init = i;
    }
    if let Some(s) = args.sigma {
        settings.sigma = s;
    }
    settings.check(algorithm).map_err(|e| Error::Usage(e.to_string()))?;
    for p in args.sequence.prep.iter().chain(&args.sequence.then) {
        Source::read(p, Some(source.robot.clone()), mdlc::driver::Options::default(), args.color)?.compile()?;
    }
    let stem = Path::new(file).file_stem().map_or("behavior".into(), |s| s.to_string_lossy().into_owned());
    let dir = PathBuf::from(args.dir.clone().unwrap_or_else(|| format!("{stem}.optimize")));
    let ext = Path::new(file).extension().map_or("xml".into(), |s| s.to_string_lossy().into_owned());
    let behavior = format!("behavior.{ext}");
    let spec = JobSpec {
        file: file.clone(),
        behavior: behavior.clone(),
        prep: args.sequence.prep.as_ref().map(|p| copy_name("prep", p)),
        then: args.sequence.then.as_ref().map(|p| copy_name("then", p)),
        metric: metric.name().to_string(),
        duration: args.duration,
        from: args.from,
        robot: args.robot.clone(),
        server: None,
        servers: args.server.iter().map(|s| s.name().to_string()).fold(Vec::new(), |mut all, s| {
            if !all.contains(&s) {
                all.push(s);
            }
            all
        }),
    };
    let goal = args.goal.unwrap_or(default_goal(metric));
    let fall_penalty = args.fall_penalty.unwrap_or(if metric == Metric::Catch { 0.0 } else { 1.0 });
    let config = Config {
        format: run::FORMAT,
        algorithm,
        settings,
        seed: args.seed,
        runs: args.runs.runs.unwrap_or(1) * spec.servers().len() as u32,
        objective: Objective { goal, aggregate: args.aggregate, fall_penalty, missing: MISSING },
        space,
        budget: args.budget,
        job: serde_json::to_value(&spec).unwrap_or_default(),
    };
    let opt = Optimizer::create(&dir, config).map_err(|e| Error::Usage(e.to_string()))?;
    let copy = |from: &str, to: &str| {
        std::fs::copy(from, dir.join(to)).map(|_| ()).map_err(|e| Error::Usage(format!("cannot copy `{from}` into `{}`: {e}", dir.display())))
    };
    copy(file, &behavior)?;
    for (from, to) in [(&args.sequence.prep, &spec.prep), (&args.sequence.then, &spec.then)] {
        if let (Some(p), Some(to)) = (from, to) {
            copy(p, to)?;
        }
    }
    Ok(opt)
}

fn resume(dir: &str, args: &Args) -> Result<Optimizer, Error> {
    let mut opt = Optimizer::resume(Path::new(dir)).map_err(|e| Error::Usage(e.to_string()))?;
    if let Some(b) = args.budget {
        // A new budget: the same search, stopped elsewhere.
        opt.config.budget = Some(b);
        let path = opt.dir().join(run::SETTINGS);
        let text = serde_json::to_string_pretty(&opt.config).unwrap_or_default();
        run::write_atomic(&path, &format!("{text}\n")).map_err(|e| Error::Usage(e.to_string()))?;
    }
    Ok(opt)
}

/// The in-process evaluator of a search: its behaviors read from the search directory, a plan
/// per server each candidate is scored on (with `per_server` runs), `jobs` candidates at once.
fn local_evaluator(spec: &JobSpec, dir: &Path, metric: Metric, per_server: u32, jobs: usize) -> Result<Local, Error> {
    let read = |name: &str| {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).map_err(|e| Error::Usage(format!("cannot read `{}`: {e}", path.display())))?;
        Ok::<_, Error>(Text { bytes, options: mdlc::driver::Options::default().for_file(name) })
    };
    let sources = Sources { main: read(&spec.behavior)?, prep: spec.prep.as_deref().map(read).transpose()?, then: spec.then.as_deref().map(read).transpose()? };
    let given = spec.robot.as_deref().map(super::load_robot).transpose()?;
    let robot = mdlc::driver::preview(&sources.main.bytes, given.as_ref(), &sources.main.options).robot.into_owned();
    let mut plans = Vec::new();
    for on in spec.servers() {
        let robot = match on.as_deref().and_then(server::Kind::from_name) {
            Some(kind) => robot.on(kind.protocol()).map_err(|e| Error::Usage(e.to_string()))?,
            None => robot.clone(),
        };
        // The file's own values: the plan's programs are each candidate's.
        let programs = sources.build(&robot, &[]).map_err(|e| Error::Usage(format!("`{}`: {e}", spec.file)))?;
        let mut plan = Plan::new(spec.file.clone(), robot, programs, metric);
        plan.runs = per_server;
        plan.duration = spec.duration.unwrap_or(plan.duration);
        plan.from = spec.from.unwrap_or(plan.from);
        plan.servers = Servers::Managed { jobs: 1, pacing: Pacing::Fast };
        plan.check().map_err(|e| Error::Usage(e.to_string()))?;
        plans.push(plan);
    }
    Ok(Local { sources, plans, jobs, interrupted: server::interrupted })
}

/// The name of `file`'s copy in the search directory: `stem` and its extension.
fn copy_name(stem: &str, file: &str) -> String {
    format!("{stem}.{}", Path::new(file).extension().map_or("xml".into(), |s| s.to_string_lossy().into_owned()))
}

impl JobSpec {
    /// The behaviors run with the searched one, each with its `mdlc eval` flag.
    fn others(&self) -> impl Iterator<Item = (&'static str, &String)> {
        [("--prep", &self.prep), ("--then", &self.then)].into_iter().filter_map(|(f, p)| p.as_ref().map(|p| (f, p)))
    }
}

fn shared_args(spec: &JobSpec, runs: u32) -> Vec<String> {
    let mut a: Vec<String> =
        ["--metric", &spec.metric, "--runs", &runs.to_string(), "--jobs", "1", "--format", "json", "--color", "never"].iter().map(|s| s.to_string()).collect();
    if let Some(d) = spec.duration {
        a.extend(["--duration".to_string(), d.to_string()]);
    }
    if let Some(f) = spec.from {
        a.extend(["--from".to_string(), f.to_string()]);
    }
    if let Some(r) = &spec.robot {
        a.extend(["--robot".to_string(), r.clone()]);
    }
    a
}

impl JobSpec {
    /// The servers each job runs on in turn (`None`: the robot's own).
    fn servers(&self) -> Vec<Option<String>> {
        match (&self.servers[..], &self.server) {
            ([], s) => vec![s.clone()],
            (all, _) => all.iter().cloned().map(Some).collect(),
        }
    }

    /// Where the jobs run, for a reader.
    fn servers_named(&self) -> String {
        let named: Vec<String> = self.servers().into_iter().flatten().collect();
        match &named[..] {
            [] => "the robot's own server".to_string(),
            [one] => one.clone(),
            all => format!("{} (the runs of both)", all.join(" and ")),
        }
    }
}

fn job_args(job: &Job) -> Vec<String> {
    let params: serde_json::Map<String, serde_json::Value> = job.assignment.iter().map(|(n, v)| (n.clone(), serde_json::json!(v))).collect();
    vec!["--seed".into(), job.seed.to_string(), "--params".into(), serde_json::Value::Object(params).to_string()]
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
/// and output; docs/optimize.md).
struct Ray {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    lines: std::io::Lines<BufReader<std::process::ChildStdout>>,
    files: serde_json::Value,
    args: Vec<String>,
    jobs: usize,
}

/// The executor, beside this project's sources.
fn executor_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/ray_executor.py")
}

fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("MDLC_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    if venv.exists() {
        venv
    } else {
        PathBuf::from("python3")
    }
}

impl Ray {
    fn start(address: &str, exe: &Path, server_exe: Option<&Path>, spec: &JobSpec, dir: &Path, runs: u32, jobs: usize) -> Result<Ray, String> {
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).map_err(|e| format!("cannot read `{}`: {e}", dir.join(name).display()));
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
        let mut cmd = Command::new(python());
        cmd.arg(executor_script())
            .arg("--address")
            .arg(address)
            .arg("--mdlc")
            .arg(std::env::var_os("MDLC_RAY_MDLC").unwrap_or_else(|| exe.as_os_str().to_owned()));
        if let Some(s) = std::env::var_os("MDLC_RAY_RCSSSERVERMJ").or_else(|| server_exe.map(|s| s.as_os_str().to_owned())) {
            cmd.arg("--rcssservermj").arg(s);
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| format!("cannot start the Ray executor ({}): {e}", executor_script().display()))?;
        let stdin = child.stdin.take().ok_or("the Ray executor has no standard input")?;
        let stdout = child.stdout.take().ok_or("the Ray executor has no standard output")?;
        let mut lines = BufReader::new(stdout).lines();
        // Its first line says it is connected.
        match lines.next() {
            Some(Ok(l)) if serde_json::from_str::<serde_json::Value>(&l).ok().and_then(|v| v.get("ready").and_then(|r| r.as_bool())) == Some(true) => {}
            other => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "the Ray executor could not connect to `{address}`{}",
                    match other {
                        Some(Ok(l)) => format!(": {l}"),
                        _ => " (see its messages above)".to_string(),
                    }
                ));
            }
        }
        Ok(Ray { child, stdin: Some(stdin), lines, files: serde_json::Value::Object(files), args, jobs })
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
    fn evaluate(&mut self, jobs: Vec<Job>, stop: &run::StopWhen, done: &mut run::Done) -> Result<(), Stop> {
        let mut pending: std::collections::VecDeque<Job> = jobs.into();
        let mut running: std::collections::HashMap<u64, (Job, u32)> = std::collections::HashMap::new();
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
                _ if server::interrupted() => return Err(Stop::Interrupted),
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
                JobEnd::Server(_) if tries < RETRIES && !server::interrupted() => {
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

/// The progress line: on a terminal, one line redrawn; otherwise a line per generation.
struct ProgressLine {
    line: super::progress::Progress,
    metric: Metric,
    objective: Objective,
    generation: Option<u64>,
}

impl ProgressLine {
    fn new(metric: Metric, objective: Objective) -> ProgressLine {
        ProgressLine { line: super::progress::Progress::new(), metric, objective, generation: None }
    }

    fn show(&mut self, p: &Progress) {
        let secs = p.elapsed.as_secs_f64();
        let rate = if secs > 0.0 { p.evaluated_now as f64 / secs * 60.0 } else { 0.0 };
        let best = p.best.as_ref().map_or("-".to_string(), |b| format!("{:.4} ({})", b.score, shown(self.metric, &self.objective, b)));
        let total = p.limit.map_or(String::new(), |l| format!("/{l}"));
        let text =
            format!("optimize: generation {}, {}{total} evaluations, best {best}, {}, {rate:.1} evaluations/min", p.generation + 1, p.evaluations, clock(secs));
        if self.line.drawn() {
            self.line.show(text);
        } else if self.generation.is_some_and(|g| g != p.generation) {
            say(&text);
        }
        self.generation = Some(p.generation);
    }

    fn clear(&self) {
        self.line.clear();
    }
}

fn clock(secs: f64) -> String {
    let s = secs as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// What a record's score stands for: the measure of its worst (or mean) run.
fn shown(metric: Metric, o: &Objective, r: &Record) -> String {
    let falls = r.runs.iter().filter(|x| x.fell).count();
    let values: Vec<f64> = r.runs.iter().filter_map(|x| x.value).collect();
    let worst = match o.goal {
        Goal::Max => values.iter().copied().fold(f64::INFINITY, f64::min),
        Goal::Min => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    };
    let measure = if values.is_empty() {
        "no value".to_string()
    } else if o.aggregate == Aggregate::Mean {
        format!("{} {:.4} {} mean", metric.name(), values.iter().sum::<f64>() / values.len() as f64, metric.unit())
    } else {
        format!("{} {:.4} {} worst", metric.name(), worst, metric.unit())
    };
    format!("{measure}, {falls} fall{}", if falls == 1 { "" } else { "s" })
}

fn summary(spec: &JobSpec, metric: Metric, opt: &Optimizer, o: &run::Outcome, dir: &Path) -> String {
    let c = &opt.config;
    let goal = match c.objective.goal {
        Goal::Max => "maximised",
        Goal::Min => "minimised",
    };
    let mut out = format!(
        "optimized {}: {} ({}, {}), {goal}, {} of {} run{} per candidate, falls +{}\n",
        spec.file,
        metric.name(),
        metric.what(),
        metric.unit(),
        c.objective.aggregate.name(),
        c.runs,
        if c.runs == 1 { "" } else { "s" },
        c.objective.fall_penalty
    );
    let ended = match o.ended {
        Ended::Budget => "the budget is spent",
        Ended::Time => "the time is up",
        Ended::Interrupted => "interrupted",
    };
    out.push_str(&format!(
        "{} ({}), seed {}: {} evaluation{}, {} generation{} complete ({ended})\n",
        c.algorithm.what(),
        c.algorithm.name(),
        c.seed,
        o.evaluations,
        if o.evaluations == 1 { "" } else { "s" },
        o.generations,
        if o.generations == 1 { "" } else { "s" }
    ));
    match &o.best {
        Some(b) => {
            out.push_str(&format!(
                "best: evaluation {} (generation {}), score {}: {}\n",
                b.index + 1,
                b.generation + 1,
                b.score,
                shown(metric, &c.objective, b)
            ));
            for (d, v) in c.space.dims.iter().zip(&b.values) {
                out.push_str(&format!("  {} = {} (range {} to {}, started at {})\n", d.name, v, d.lo, d.hi, d.start));
            }
            for (n, v) in &c.space.fixed {
                out.push_str(&format!("  {n} = {v} (fixed)\n"));
            }
        }
        None => out.push_str("best: none yet\n"),
    }
    out.push_str(&format!("the search is in {}: {}, {}, {}\n", dir.display(), run::EVALS, run::STATE, run::FIGURE));
    out
}

/// The result as one JSON object (docs/optimize.md, "Output").
fn summary_json(spec: &JobSpec, metric: Metric, opt: &Optimizer, o: &run::Outcome, dir: &Path, written: Option<&str>) -> serde_json::Value {
    let c = &opt.config;
    let best = o.best.as_ref().map(|b| {
        let values: serde_json::Map<String, serde_json::Value> = c.space.assignment(&b.values).into_iter().map(|(n, v)| (n, serde_json::json!(v))).collect();
        serde_json::json!({
            "evaluation": b.index + 1,
            "generation": b.generation + 1,
            "seed": b.seed,
            "score": b.score,
            "runs": b.runs.iter().map(|r| serde_json::json!({ "value": r.value, "fell": r.fell })).collect::<Vec<_>>(),
            "values": values,
        })
    });
    serde_json::json!({
        "file": spec.file,
        "metric": metric,
        "unit": metric.unit(),
        "goal": c.objective.goal,
        "aggregate": c.objective.aggregate,
        "fall_penalty": c.objective.fall_penalty,
        "runs": c.runs,
        "algorithm": c.algorithm,
        "seed": c.seed,
        "evaluations": o.evaluations,
        "generations": o.generations,
        "ended": match o.ended {
            Ended::Budget => "budget",
            Ended::Time => "time",
            Ended::Interrupted => "interrupted",
        },
        "best": best,
        "dir": dir.display().to_string(),
        "out": written,
    })
}

/// The header comment of a written-back behavior.
fn provenance(spec: &JobSpec, metric: Metric, c: &Config, best: &Record, evaluations: u64) -> Vec<String> {
    let budget = c.budget.map_or("none".to_string(), |b| format!("{b} evaluations"));
    vec![
        format!("Parameters found by mdlc optimize for {}.", spec.file),
        format!(
            "Objective: {} ({}, {}), {}, {} of {} run{} per candidate (fall penalty {}).",
            metric.name(),
            metric.what(),
            metric.unit(),
            match c.objective.goal {
                Goal::Max => "maximised",
                Goal::Min => "minimised",
            },
            c.objective.aggregate.name(),
            c.runs,
            if c.runs == 1 { "" } else { "s" },
            c.objective.fall_penalty
        ),
        format!("Algorithm: {} ({}{}), seed {}, budget {budget}, {evaluations} evaluations made.", c.algorithm.what(), c.algorithm.name(), settings(c), c.seed),
        format!(
            "Measured on {}: score {} at evaluation {} (run seed {}): {}.",
            spec.servers_named(),
            best.score,
            best.index + 1,
            best.seed,
            shown(metric, &c.objective, best)
        ),
        format!("Searched: {}.", c.space.dims.iter().map(|d| format!("{} in [{}, {}]", d.name, d.lo, d.hi)).collect::<Vec<_>>().join(", ")),
    ]
}

/// The algorithm's settings that a reader needs to repeat the search.
fn settings(c: &Config) -> String {
    let s = &c.settings;
    match c.algorithm {
        Kind::Hc => format!(": {} neighbours, step {}", s.neighbours, s.step),
        Kind::Ga => format!(
            ": population {}, elite {}, crossover {}, mutation {}, first population {}",
            s.population,
            s.elite,
            s.crossover,
            s.mutation,
            match s.init {
                Init::Random => "random",
                Init::Start => "from the start",
            }
        ),
        Kind::Cmaes => format!(": initial step {} of every range", s.sigma),
    }
}

/// Parses `--budget`: a whole number of evaluations, at least 1.
pub fn parse_budget(s: &str) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(0) => Err("a budget of 0 evaluations searches nothing: give at least 1".to_string()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{s}` is not a number of evaluations")),
    }
}

/// Parses `--time`: seconds, or a duration humantime reads (`90s`, `30m`, `2h`, `1h30m`, `1h 30min`).
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let bad = || format!("`{s}` is not a duration: give seconds, or e.g. 90s, 30m, 2h, 1h30m");
    let t = s.trim();
    let d = match t.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Duration::from_secs_f64(v.min(1e8)),
        Ok(_) => return Err(bad()),
        Err(_) => humantime::parse_duration(t).map_err(|_| bad())?,
    };
    if d.is_zero() || d.as_secs_f64() > 1e7 {
        return Err(bad());
    }
    Ok(d)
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
            JobEnd::Done(runs) => assert_eq!(runs, vec![RunValue { value: Some(0.25), fell: false }, RunValue { value: None, fell: true }]),
            _ => panic!("not done"),
        }
        assert!(matches!(judge(Some(0), "not json", ""), JobEnd::Failed(_)));
        // Something else's JSON is not a report.
        assert!(matches!(judge(Some(0), r#"{"details": [{"value": 0.25, "fell": null}]}"#, ""), JobEnd::Failed(_)));
        // A server that could not start or died: run again.
        assert!(matches!(judge(Some(3), "", "started rcssservermj (pid 1)\nerror: the server died"), JobEnd::Server(w) if w == "error: the server died"));
        assert!(matches!(judge(Some(130), "", ""), JobEnd::Interrupted));
        assert!(matches!(judge(None, "", ""), JobEnd::Interrupted));
        assert!(matches!(judge(Some(2), "", "error: bad"), JobEnd::Failed(w) if w.contains("exit 2") && w.contains("error: bad")));
    }

    #[test]
    fn durations_and_budgets_parse_as_documented() {
        assert_eq!(parse_duration("90").unwrap(), Duration::from_secs(90));
        assert_eq!(parse_duration("1h30m").unwrap(), Duration::from_secs(5400));
        assert_eq!(parse_duration("2h").unwrap(), Duration::from_secs(7200));
        assert_eq!(parse_duration("1h 30min").unwrap(), Duration::from_secs(5400));
        assert_eq!(parse_duration("0.5").unwrap(), Duration::from_millis(500));
        assert_eq!(parse_duration("1500ms").unwrap(), Duration::from_millis(1500));
        for bad in ["", "0", "0s", "-1", "soon", "5x", "1h30", "nan", "inf", "200d"] {
            assert!(parse_duration(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_budget("42"), Ok(42));
        assert!(parse_budget("0").is_err() && parse_budget("-3").is_err() && parse_budget("many").is_err());
    }
}
