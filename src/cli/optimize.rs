//! `mdlc optimize`: a search over a behavior's parameters (`mdlc::optimize`), each candidate
//! measured by `mdlc::eval`: in this process, K candidates at once, each on managed servers of
//! its own (`optimize::local`), or as `mdlc eval` jobs on a Ray cluster through
//! `scripts/ray_executor.py`, whose JSON `Report` is read back (`optimize::cluster`;
//! docs/optimize.md). The CLI finds what the cluster's executor is started with.

use super::{report, say, Error, Source};
use mdlc::eval::Metric;
use mdlc::optimize::algo::{Init, Kind, Settings};
use mdlc::optimize::cluster::{Launch, Ray};
use mdlc::optimize::job::{copy_name, JobSpec};
use mdlc::optimize::objective::{Aggregate, Goal, Objective};
use mdlc::optimize::run::{self, Config, Ended, Evaluator, Optimizer, Progress, Record};
use mdlc::optimize::space;
use mdlc::server;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A run that measured nothing scores this (before a fall's penalty).
const MISSING: f64 = 100.0;

// The cluster reads a job's end from the exit status of this mdlc's `eval`.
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
    /// How each run starts, as `mdlc eval --start` (a get-up from the back: face-up) [default:
    /// stand; for getup, face-down].
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub start: Option<mdlc::eval::Start>,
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
    let jobs = args.runs.jobs.or(spec.jobs).unwrap_or(cores).max(1);
    let unit = metric.unit();
    opt.figure = (format!("{}: {} by {}, seed {}", spec.file, metric.name(), opt.config.algorithm.what(), opt.config.seed), unit.to_string());
    // A candidate's runs are those on each server in turn (docs/optimize.md).
    let per_server = (opt.config.runs / servers.len() as u32).max(1);
    let mut evaluator: Box<dyn Evaluator> = match &args.cluster {
        None => {
            let given = spec.robot.as_deref().map(super::load_robot).transpose()?;
            Box::new(spec.local(&dir, metric, per_server, jobs, given, server::interrupted).map_err(|e| Error::Usage(e.to_string()))?)
        }
        Some(address) => {
            let launch = Launch {
                python: python(),
                script: executor_script(),
                mdlc: std::env::var_os("MDLC_RAY_MDLC").unwrap_or_else(|| exe.as_os_str().to_owned()),
                rcssservermj: std::env::var_os("MDLC_RAY_RCSSSERVERMJ").or_else(|| server_exe.as_ref().map(|s| s.as_os_str().to_owned())),
                interrupted: server::interrupted,
            };
            Box::new(Ray::start(address, launch, &spec, &dir, opt.config.runs, jobs).map_err(|e| Error::Server(e.to_string()))?)
        }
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
        start: args.start,
        robot: args.robot.clone(),
        server: None,
        servers: args.server.iter().map(|s| s.name().to_string()).fold(Vec::new(), |mut all, s| {
            if !all.contains(&s) {
                all.push(s);
            }
            all
        }),
        jobs: args.runs.jobs,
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

/// The executor, beside this project's sources.
fn executor_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/ray_executor.py")
}

/// The interpreter that runs the executor: MDLC_PYTHON, else the project's `.venv`, else `python3`.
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
            format!("optimize: generation {}, {}{total} evaluations, best {best}, {}, {rate:.1} evaluations/min", p.generation, p.evaluations, clock(secs));
        if self.line.drawn() {
            self.line.show(text);
        } else if self.generation != Some(p.generation) {
            // Off a terminal: a line when the first evaluation is in, then one per generation.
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
                "best: evaluation {} (generation {}; numbered as in {}, from 0), score {}: {}\n",
                b.index,
                b.generation,
                run::EVALS,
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
    // The figure is drawn once a generation is complete.
    let figure = if dir.join(run::FIGURE).exists() { format!(", {}", run::FIGURE) } else { String::new() };
    out.push_str(&format!("the search is in {}: {}, {}{figure}\n", dir.display(), run::EVALS, run::STATE));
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
            "Measured on {}: score {} at evaluation {} of {} (run seed {}): {}.",
            spec.servers_named(),
            best.score,
            best.index,
            run::EVALS,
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
