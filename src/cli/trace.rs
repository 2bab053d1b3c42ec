//! `mdlc trace`: run a behavior offline on the ideal joint plant and write what it did.

use super::{say, Error, Source};
use mdlc::offline::{self, Plant};
use mdlc::vm::{Config, Engine};

pub struct Args {
    pub duration: Option<f64>,
    pub repeat: Option<u32>,
    /// `--record`: a `.csv` of every tick, or a `.json` record for `mdlc view`.
    pub record: Option<String>,
    /// `--view FILE.html`.
    pub view: Option<String>,
    pub svg: Option<String>,
    /// `--joints`: the joints of the figure and the table (default: every joint that moves).
    pub joints: Vec<String>,
    pub format: super::Format,
}

/// How long a run without `--duration` may last before it is cut off.
const UNTIL_FINISHED_LIMIT: f64 = 10.0;

pub fn run(source: &Source, args: &Args) -> Result<(), Error> {
    let chosen = super::joint_ids(&source.robot, &args.joints)?;
    let replay_file = args.record.as_deref().filter(|p| p.ends_with(".json"));
    let csv = args.record.as_deref().filter(|_| replay_file.is_none());
    if let Some(p) = csv.filter(|p| !p.ends_with(".csv")) {
        return Err(Error::Usage(format!("`--record {p}`: the file must end in .csv (every tick's numbers) or .json (the record `mdlc view` shows)")));
    }
    let outputs = super::view::Outputs::create(replay_file, args.view.as_deref())?;
    super::check_params(source, &[])?;
    let verified = source.verified()?;
    let labels = mdlc::view::phase_labels(verified.program());
    let program = verified.program();
    let names: Vec<String> = program.joints.iter().map(|j| j.name.clone()).collect();
    let limits = program.joints.iter().map(|j| (j.min, j.max, j.max_speed)).collect();
    let sensors = program.sensors.len();
    let mut plant = Plant::new(limits);
    let config = Config { repeat: args.repeat, duration: args.duration, ..Config::default() };
    let mut engine = Engine::new(verified, None, config);
    let (duration, until_finished) = match args.duration {
        Some(d) => (d, false),
        None => (UNTIL_FINISHED_LIMIT, true),
    };
    let trace = offline::run(&mut engine, &mut plant, sensors, duration, until_finished);
    let last = trace.time.last().copied().unwrap_or(0.0);
    let held: u32 = engine.commands().held.iter().sum();
    let ticks = trace.time.len();
    let mut summary = format!("{}: {ticks} tick{}, {last:.2} s", source.name, if ticks == 1 { "" } else { "s" });
    if until_finished && !engine.commands().finished {
        summary.push_str(&format!(" (not finished after {UNTIL_FINISHED_LIMIT} s; give --duration to run longer)"));
    }
    if held > 0 {
        summary.push_str(&format!(", {held} non-finite values held"));
    }
    say(&summary);
    super::timeouts::print(&engine, &names, &[source.name.as_str()]);
    let out = match args.format {
        super::Format::Json => format!("{}\n", serde_json::json!({ "file": source.name, "robot": source.robot.name, "joints": names, "trace": trace })),
        super::Format::Human if args.record.is_none() && args.svg.is_none() && args.view.is_none() => table(&trace, &names, chosen.as_deref()),
        super::Format::Human => String::new(),
    };
    let _ = std::io::Write::write_all(&mut std::io::stdout(), out.as_bytes());
    if let Some(path) = csv {
        write(path, trace.csv(&names).as_bytes())?;
    }
    if outputs.wanted() {
        outputs.write(&replay(source, labels, &trace)).map_err(Error::Usage)?;
    }
    if let Some(path) = &args.svg {
        let title = std::path::Path::new(&source.name).file_name().map_or(source.name.clone(), |n| n.to_string_lossy().into_owned());
        let panels = mdlc::plot::Panels::choose(&trace, chosen.as_deref());
        let svg = mdlc::plot::svg(&trace, &names, &title, &panels, "actual (ideal plant)").map_err(|e| Error::Usage(format!("cannot draw `{path}`: {e}")))?;
        write(path, svg.as_bytes())?;
    }
    Ok(())
}

/// The record of an ideal-plant run: the torso held upright at the robot's standing height
/// (the plant has joints only) at the field's centre, facing +x.
fn replay(source: &Source, labels: Vec<String>, trace: &offline::Trace) -> mdlc::view::Record {
    let robot = &source.robot;
    let model = mdlc::view::model_for(robot);
    let mut r = mdlc::view::Recorder::new(mdlc::view::Producer::Trace, "ideal plant", robot, model.as_ref(), vec![(source.name.clone(), labels)]);
    for (k, &t) in trace.time.iter().enumerate() {
        r.cycle(t, &trace.actual[k], &trace.commands(k));
    }
    let upright = robot.torso_forward.model_turn().inverse();
    r.torso_fixed([0.0, 0.0, robot.torso_height.unwrap_or(0.5)], [upright.w, upright.i, upright.j, upright.k]);
    r.finish()
}

fn write(path: &str, bytes: &[u8]) -> Result<(), Error> {
    std::fs::write(path, bytes).map_err(|e| Error::Usage(format!("cannot write `{path}`: {e}")))
}

/// Per joint (those chosen, else every joint the behavior commands) its target over the run:
/// lowest and highest, fastest change and last value.
fn table(trace: &offline::Trace, names: &[String], chosen: Option<&[usize]>) -> String {
    let joints = match chosen {
        Some(c) => c.to_vec(),
        None => trace.active_joints(),
    };
    if joints.is_empty() {
        return "no joint is commanded\n".to_string();
    }
    let width = joints.iter().map(|&j| names[j].len()).max().unwrap_or(5).max(5);
    let mut out = format!("{:<width$}  {:>9}  {:>9}  {:>17}  {:>9}\n", "joint", "min (°)", "max (°)", "target rate (°/s)", "final (°)");
    for &j in &joints {
        let mut active = trace.time.iter().zip(&trace.target).zip(&trace.active).filter(|(_, a)| a[j]).map(|((&t, v), _)| (t, v[j]));
        let Some(first) = active.next() else {
            out.push_str(&format!("{:<width$}  {:>9}  {:>9}  {:>17}  {:>9}\n", names[j], "-", "-", "-", "-"));
            continue;
        };
        let (mut lo, mut hi, mut speed, mut last) = (first.1, first.1, 0.0f64, first);
        for (t, v) in active {
            lo = lo.min(v);
            hi = hi.max(v);
            if t > last.0 {
                speed = speed.max((v - last.1).abs() / (t - last.0));
            }
            last = (t, v);
        }
        // What rounds to zero is shown as 0.00, not -0.00.
        let z = |v: f64| if v.abs() < 5e-3 { 0.0 } else { v };
        out.push_str(&format!("{:<width$}  {:>9.2}  {:>9.2}  {:>17.1}  {:>9.2}\n", names[j], z(lo), z(hi), z(speed), z(last.1)));
    }
    out
}
