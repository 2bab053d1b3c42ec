//! `mdlc compare`: one run of a behavior on one server, its commands sent again, cycle by cycle,
//! on the other from the same start, and the two robots' joints and torsos compared over time
//! (`mdlc::compare`). Both runs are `mdlc::eval`'s: its placement, its seed.

use super::{say, Behaviors, Error, Format};
use mdlc::compare::{compare, Window};
use mdlc::eval::{self, Metric, Plan, Replayed, Run, Servers, Start};
use mdlc::server::{self, Kind, Pacing};
use mdlc::vm::CYCLE;
use std::io::Write;

/// How the runs start and how they are compared.
pub struct Settings {
    pub start: Start,
    /// Where the robot starts: x, y (m, world) and yaw (deg).
    pub at: [f64; 3],
    /// Eval's seed of the start (its yaw and standing time).
    pub seed: u64,
    /// The windows' length, s.
    pub window: f64,
    pub format: Format,
}

/// The other of the two servers.
fn other(kind: Kind) -> Kind {
    match kind {
        Kind::Rcssservermj => Kind::Simspark,
        Kind::Simspark => Kind::Rcssservermj,
    }
}

/// Runs `behaviors` on `from` for `duration` s and its commands again on the other server.
pub fn run(behaviors: &Behaviors, from: Kind, options: mdlc::agent::Options, duration: f64, settings: Settings) -> Result<(), Error> {
    let to = other(from);
    // `behaviors` are for the robot on `from`; the same robot on the other server.
    let second_robot = behaviors.main.robot.on(to.protocol()).map_err(|e| Error::Usage(format!("{e}: `mdlc compare` runs the robot on both servers")))?;
    behaviors.check_params()?;
    // The same programs on both: only the robot's server differs.
    let programs = behaviors.verified()?;
    // The metric counts falls from the start; nothing else of it is used.
    let mut plan = Plan::new(behaviors.main.name.clone(), behaviors.main.robot.clone(), programs, Metric::Walk);
    plan.runs = 1;
    plan.seed = settings.seed;
    plan.start = settings.start;
    plan.at = settings.at;
    plan.duration = duration;
    plan.options = options;
    plan.servers = Servers::Managed { jobs: 1, pacing: Pacing::Fast };
    plan.record = true;
    let mut second = Plan { robot: second_robot, ..plan.clone() };
    for p in [&plan, &second] {
        p.check().map_err(|e| Error::Usage(e.to_string()))?;
    }
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    for kind in [from, to] {
        super::run::installed(kind)?;
    }
    say(&format!("compare: {} on {}, then its commands sent again on {}", behaviors.main.name, from.name(), to.name()));
    let first = once(&plan)?;
    let main_from = (first.summary.main_start.unwrap_or(0.0) / CYCLE).round() as usize;
    second.replay = Some(Replayed { commands: first.commands.clone(), main_from });
    let second = once(&second)?;
    let windows = compare(&first.track, &second.track, settings.window);
    let joints: Vec<String> = behaviors.main.robot.joints.iter().map(|j| j.name.clone()).collect();
    let text = match settings.format {
        Format::Human => human(&behaviors.main.name, [from, to], [&first, &second], &windows, &joints),
        Format::Json => format!("{}\n", json(&behaviors.main.name, [from, to], [&first, &second], &windows, &joints)),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    Ok(())
}

/// The plan's one run, or why there is none.
fn once(plan: &Plan) -> Result<Run, Error> {
    let mut evaluation = eval::run(plan, &server::interrupted, &mut |_| {});
    match (evaluation.runs.pop(), evaluation.failure) {
        (Some(r), _) => Ok(r),
        (None, Some(e)) => Err(e.into()),
        (None, None) => Err(Error::Interrupted),
    }
}

/// Whether, when and how the robot fell, in words.
fn fell_line(r: &Run) -> String {
    match r.outcome.fell {
        Some((t, how)) => format!("fell {} at {t:.2} s", how.name()),
        None => "did not fall".to_string(),
    }
}

fn human(name: &str, kinds: [Kind; 2], runs: [&Run; 2], windows: &[Window], joints: &[String]) -> String {
    let mut out = format!(
        "compare {name}: its commands on {} sent again on {}, cycle by cycle (differences: {} − {})\n",
        kinds[0].name(),
        kinds[1].name(),
        kinds[1].name(),
        kinds[0].name()
    );
    for (kind, r) in kinds.iter().zip(runs) {
        out += &format!("  on {:<12} {}\n", kind.name(), fell_line(r));
    }
    out += " window s      joints RMS°  worst joint (RMS°)     Δ height m  Δ tilt°  apart m\n";
    for w in windows {
        let worst = w.worst_joint.map_or("-".to_string(), |(j, d)| format!("{} ({d:.1})", joints.get(j).map_or("?", String::as_str)));
        out += &format!(
            " {:>5.2}–{:<5.2}  {:>11}  {:<21}  {:>10}  {:>7}  {:>7}\n",
            w.from_s,
            w.to_s,
            super::eval::fmt_opt(w.joints_rms_deg, 2),
            worst,
            super::eval::fmt_opt(w.height_m, 3),
            super::eval::fmt_opt(w.tilt_deg, 1),
            super::eval::fmt_opt(w.distance_m, 3)
        );
    }
    out
}

fn json(name: &str, kinds: [Kind; 2], runs: [&Run; 2], windows: &[Window], joints: &[String]) -> serde_json::Value {
    let windows: Vec<serde_json::Value> = windows
        .iter()
        .map(|w| {
            let mut v = serde_json::to_value(w).unwrap_or_default();
            v["worst_joint"] = w.worst_joint.map_or(serde_json::Value::Null, |(j, d)| serde_json::json!({ "joint": joints.get(j), "rms_deg": d }));
            v
        })
        .collect();
    serde_json::json!({
        "file": name,
        "from": kinds[0].name(),
        "to": kinds[1].name(),
        "runs": kinds.iter().zip(runs).map(|(k, r)| serde_json::json!({ "server": k.name(), "fell": r.outcome.fell.map(|(time_s, how)| eval::report::FellReport { time_s, how }) })).collect::<Vec<_>>(),
        "windows": windows,
    })
}
