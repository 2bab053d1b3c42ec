//! `mdlc eval`: the command line of `mdlc::eval` (a behavior run N times from a defined start,
//! measured from ground truth) and its printing: the table, the JSON report, the SVG.

use super::progress::Progress;
use super::{say, Behaviors, Error, Format};
use mdlc::eval::{self, Event, Metric, Plan, Report, Servers, Start};
use mdlc::robot::Protocol;
use mdlc::server::{self, Pacing};
use std::io::Write;

/// `mdlc eval`'s settings, as parsed.
pub struct Args {
    pub metric: Metric,
    pub runs: u32,
    pub jobs: Option<usize>,
    /// `--server HOST:PORT` (a managed server is the behavior's robot's protocol).
    pub server: Option<String>,
    pub monitor: Option<String>,
    pub realtime: bool,
    pub options: mdlc::agent::Options,
    pub duration: Option<f64>,
    pub from: Option<f64>,
    pub start: Option<Start>,
    pub at: [f64; 3],
    pub ball: Option<[f64; 2]>,
    pub seed: u64,
    pub format: Format,
    pub plot: Option<String>,
    /// `--record DIR`: each run's record for `mdlc view`.
    pub record: Option<String>,
    /// `--view FILE.html`: the worst run's page.
    pub view: Option<String>,
}

/// The plan of `args` for `behaviors` (verified as `programs`): docs/eval.md's defaults where
/// the command line is silent.
pub(super) fn plan(behaviors: &Behaviors, programs: mdlc::vm::Programs, args: &Args) -> Result<Plan, String> {
    let robot = behaviors.main.robot.clone();
    let mut plan = Plan::new(behaviors.main.name.clone(), robot, programs, args.metric);
    plan.runs = args.runs;
    plan.seed = args.seed;
    plan.at = args.at;
    plan.options = args.options.clone();
    plan.start = args.start.unwrap_or(plan.start);
    plan.duration = args.duration.unwrap_or(plan.duration);
    plan.from = args.from.unwrap_or(plan.from);
    plan.ball = args.ball.unwrap_or(plan.ball);
    match (&args.server, &args.monitor, &mut plan.servers) {
        (Some(agent), Some(monitor), _) => plan.servers = Servers::Given { agent: super::run::resolve(agent)?, monitor: super::run::resolve(monitor)? },
        (_, _, Servers::Managed { jobs, pacing }) => {
            *jobs = args.jobs.unwrap_or(*jobs);
            *pacing = if args.realtime { Pacing::RealTime } else { Pacing::Fast };
        }
        (_, _, Servers::Given { .. }) => {}
    }
    Ok(plan)
}

pub fn run(behaviors: &Behaviors, args: Args) -> Result<(), Error> {
    let protocol = behaviors.main.robot.server.protocol;
    // Usage errors first, before any server starts.
    if args.server.is_some() && args.jobs.is_some_and(|j| j > 1) {
        return Err(Error::Usage("--jobs runs servers that mdlc starts: with --server there is one server, so one job".to_string()));
    }
    if args.server.is_some() && args.monitor.is_none() {
        let port = if protocol == Protocol::Simspark { "3200" } else { "PORT" };
        return Err(Error::Usage(format!(
            "with --server, give the server's monitor port with --monitor HOST:{port}: it places the robot between runs, and its ground truth measures them (docs/eval.md)"
        )));
    }
    behaviors.check_params()?;
    let plot = args.plot.as_deref().map(super::run::create_plot).transpose().map_err(Error::Usage)?;
    if let Some(dir) = &args.record {
        std::fs::create_dir_all(dir).map_err(|e| Error::Usage(format!("cannot make the directory `{dir}`: {e}")))?;
    }
    let page = super::view::Outputs::create(None, args.view.as_deref())?;
    let programs = behaviors.verified()?;
    let labels = behaviors.labelled(&programs);
    let probe = programs.clone().engine(mdlc::vm::Config { repeat: None, ..mdlc::vm::Config::default() });
    behaviors.check_then(&probe, false, false)?;
    let mut plan = plan(behaviors, programs, &args).map_err(Error::Usage)?;
    // A record needs every cycle's angles and commands.
    plan.record |= args.record.is_some() || page.wanted();
    plan.check().map_err(|e| Error::Usage(e.to_string()))?;
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    let kind = server::Kind::of(protocol);
    if args.server.is_none() {
        super::run::installed(kind)?;
    }
    let jobs = plan.jobs();
    say(&format!(
        "eval: {} of {}, {} s each, on {} {}",
        runs(plan.runs as usize),
        plan.name,
        plan.duration,
        if args.server.is_some() { "the server at".to_string() } else { format!("{jobs} {} server{}", kind.name(), if jobs == 1 { "" } else { "s" }) },
        args.server.as_deref().unwrap_or("that mdlc starts")
    ));
    let progress = Progress::new();
    let (mut done, mut falls) = (0, 0);
    let evaluation = eval::run(&plan, &server::interrupted, &mut |e| match e {
        Event::Started { kind, pid, agent } => {
            let pacing = if args.realtime { "real time" } else { "sync, as fast as it goes" };
            progress.println(format!("started {} (pid {pid}, {pacing}) on {agent}", kind.name()))
        }
        Event::Restarted(why) => progress.println(format!("error: a server failed and was started again, its run done again: {why}")),
        Event::Finished(r) => {
            done += 1;
            falls += u32::from(r.outcome.fell.is_some());
            progress.show(format!("eval: {done}/{} runs done, {falls} fell", plan.runs));
        }
    });
    progress.clear();
    let report_ = Report::of(&plan, &evaluation);
    let text = match args.format {
        Format::Human => human(&report_),
        Format::Json => format!("{}\n", serde_json::to_string(&report_).unwrap_or_default()),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    if let Some((path, mut file)) = plot {
        let episodes: Vec<(&eval::Episode, &eval::Outcome)> = evaluation.runs.iter().map(|r| (&r.episode, &r.outcome)).collect();
        let title = format!("{}: {} ({}), {} runs", plan.name, plan.metric.what(), plan.metric.name(), evaluation.runs.len());
        let svg = mdlc::plot::eval_svg(plan.metric, &episodes, &title).map_err(|e| Error::Usage(format!("cannot draw `{path}`: {e}")))?;
        file.write_all(svg.as_bytes()).map_err(|e| Error::Usage(format!("cannot write `{path}`: {e}")))?;
    }
    let recorded = write_records(&plan, &evaluation, labels, args.record.as_deref(), page);
    match (evaluation.failure, recorded) {
        (None, recorded) => recorded,
        (Some(e), _) => Err(ended(e, evaluation.runs.len())),
    }
}

/// `--record DIR` and `--view`: each run's record into `dir` as `run-NN.json`, and the worst
/// run's page; says which run is the worst.
fn write_records(
    plan: &Plan,
    evaluation: &eval::Evaluation,
    labels: Vec<(String, Vec<String>)>,
    dir: Option<&str>,
    page: super::view::Outputs,
) -> Result<(), Error> {
    if dir.is_none() && !page.wanted() {
        return Ok(());
    }
    let records: Vec<mdlc::view::Record> = evaluation.runs.iter().map(|r| mdlc::view::of_eval_run(plan, r, labels.clone())).collect();
    let worst = eval::worst(plan.metric, evaluation.runs.iter().map(|r| &r.outcome));
    let name = |k: usize| format!("run-{:02}.json", evaluation.runs[k].index + 1);
    if let Some(dir) = dir {
        for (k, record) in records.iter().enumerate() {
            let path = std::path::Path::new(dir).join(name(k));
            std::fs::write(&path, format!("{}\n", record.to_json())).map_err(|e| Error::Usage(format!("cannot write `{}`: {e}", path.display())))?;
        }
        let worst = worst.map_or(String::new(), |k| format!("; the worst run's: {}", name(k)));
        say(&format!("wrote {} record{} into {dir}{worst} (`mdlc view` shows one)", records.len(), if records.len() == 1 { "" } else { "s" }));
    }
    match worst {
        Some(k) => page.write(&records[k]).map_err(Error::Usage),
        None if page.wanted() => Err(Error::Usage("no run was recorded: there is no page to write".to_string())),
        None => Ok(()),
    }
}

/// The error of an evaluation that stopped early with `e`, with how many runs were measured
/// (they are printed above it).
fn ended(e: eval::Error, measured: usize) -> Error {
    let e = Error::from(e);
    match measured {
        0 => e,
        1 => e.kept(" (1 run measured, above)".to_string()),
        n => e.kept(format!(" ({n} runs measured, above)")),
    }
}

/// `v` with `digits` decimals (a negative zero shown as 0), or `-`.
pub(super) fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{:.*}", digits, if v.abs() < 0.5 * 10f64.powi(-(digits as i32)) { 0.0 } else { v }))
}

/// `1 run`, `2 runs`.
fn runs(n: usize) -> String {
    format!("{n} run{}", if n == 1 { "" } else { "s" })
}

fn human(r: &Report) -> String {
    let metric = r.metric;
    let d = metric.digits();
    let mut out = format!(
        "eval {} on `{}` ({}): {} ({}, {}), {} of {} s from `{}`",
        r.file,
        r.robot,
        r.protocol,
        metric.name(),
        metric.what(),
        metric.unit(),
        runs(r.runs),
        r.duration_s,
        r.start.name()
    );
    if matches!(metric, Metric::Walk | Metric::Side | Metric::Turn) {
        out.push_str(&format!(", measured from {} s into the behavior", r.from_s));
    }
    out.push('\n');
    out.push_str(" run        seed     x      y    yaw°    value  forward  lateral  drift°/s  osc°/s  fell\n");
    for x in &r.details {
        let fell = x.fell.as_ref().map_or_else(|| "-".to_string(), |f| format!("{} at {:.2} s", f.how.name(), f.time_s));
        out.push_str(&format!(
            "{:>4} {:>11} {:>5.2} {:>6.2} {:>7.2} {:>8} {:>8} {:>8} {:>9} {:>7}  {fell}\n",
            x.run,
            x.seed,
            x.start.x,
            x.start.y,
            x.start.yaw_deg,
            fmt_opt(x.value, d),
            fmt_opt(x.forward_m_s, 3),
            fmt_opt(x.lateral_m_s, 3),
            fmt_opt(x.drift_deg_s, 1),
            fmt_opt(x.oscillation_deg_s, 1),
        ));
        if let Some(n) = &x.note {
            out.push_str(&format!("      note: {n}\n"));
        }
        if let Some(n) = &x.refused {
            out.push_str(&format!("      refused, not measured: {n}\n"));
        }
    }
    match (r.mean, r.sd) {
        // One value has no spread to show.
        (Some(m), _) if r.values.len() == 1 => {
            out.push_str(&format!("{}: {} {} (1 run), falls {} of {}\n", metric.what(), fmt_opt(Some(m), d), metric.unit(), r.falls, r.runs));
        }
        (Some(m), Some(sd)) => out.push_str(&format!(
            "{}: {} ± {} {} (mean ± sd of {}), falls {} of {}\n",
            metric.what(),
            fmt_opt(Some(m), d),
            fmt_opt(Some(sd), d),
            metric.unit(),
            runs(r.values.len()),
            r.falls,
            r.runs
        )),
        _ => out.push_str(&format!("{}: no run gave a value, falls {} of {}\n", metric.what(), r.falls, r.runs)),
    }
    let oscillations: Vec<f64> = r.details.iter().filter_map(|x| x.oscillation_deg_s).collect();
    match (&oscillations[..], eval::mean_sd(&oscillations)) {
        ([one], _) => out.push_str(&format!("torso average oscillation: {one:.1} deg/s (eq. B.2)\n")),
        (_, Some((m, sd))) => out.push_str(&format!("torso average oscillation: {m:.1} ± {sd:.1} deg/s (eq. B.2)\n")),
        _ => {}
    }
    if r.refused > 0 {
        out.push_str(&format!(
            "refused: {} of {}, in which the server moved the robot or the ball by itself (not in the figures above)\n",
            r.refused,
            runs(r.runs)
        ));
    }
    let missed: u64 = r.details.iter().map(|x| x.missed).sum();
    if missed > 0 {
        out.push_str(&format!("cycles missed: {missed} over all runs (the server stepped without the agent)\n"));
    }
    if !r.restarts.is_empty() {
        out.push_str(&format!("servers started again: {} (their runs done again)\n", r.restarts.len()));
    }
    if let Some(why) = &r.stopped {
        out.push_str(&format!("stopped after {} of {} runs: {why}\n", r.runs, r.asked));
    }
    out
}

/// The parameters of `--params JSON`: an object of names and finite numbers, none of them also
/// in `given` (the `--param`s).
pub fn params_json(json: &str, given: &[mdlc::lower::Given]) -> Result<Vec<mdlc::lower::Given>, String> {
    let value: serde_json::Value = serde_json::from_str(json).map_err(|e| format!("--params: not JSON: {e}"))?;
    let serde_json::Value::Object(map) = value else {
        return Err("--params: give an object of parameter values, like '{\"kp\": 4.5}'".to_string());
    };
    let mut out = Vec::new();
    for (name, v) in map {
        let Some(v) = v.as_f64().filter(|v| v.is_finite()) else {
            return Err(format!("--params: the value of `{name}` is not a finite number"));
        };
        if given.iter().any(|g| g.name == name) {
            return Err(format!("--params: `{name}` is also given by --param"));
        }
        out.push(mdlc::lower::Given { name, value: v });
    }
    Ok(out)
}
