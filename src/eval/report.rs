//! What an evaluation measured, as one typed value: `mdlc eval --format json` prints it,
//! `mdlc optimize` reads each candidate's from it (in-process, or from a cluster's `mdlc eval`),
//! and the human table is drawn from it. Its fields are docs/eval.md's "Output" table.

use super::measure::{mean_sd, Metric};
use super::plan::{Plan, Start};
use super::runner::{Evaluation, Run};
use crate::metrics::Fall;
use crate::vm::CYCLE;
use serde::{Deserialize, Serialize};

/// An evaluation's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The behavior, as named on the command line.
    pub file: String,
    pub robot: String,
    pub protocol: String,
    pub metric: Metric,
    pub unit: String,
    /// How every run started.
    pub start: Start,
    /// Runs done (fewer than asked when the evaluation stopped early: `stopped`).
    pub runs: usize,
    /// Runs asked for.
    pub asked: u32,
    pub duration_s: f64,
    pub from_s: f64,
    /// Over the runs with a value; `None` if none has one.
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    /// Runs in which the robot fell (refused runs not counted).
    pub falls: usize,
    /// Runs not measured because the server moved the robot or the ball by itself.
    pub refused: usize,
    /// Every value, in run order (runs without one left out).
    pub values: Vec<f64>,
    pub details: Vec<RunReport>,
    /// Each time a server was started again, and why (its run was done again).
    #[serde(default)]
    pub restarts: Vec<String>,
    /// Why the evaluation ended before every run was done (`interrupted`, or the error).
    #[serde(default)]
    pub stopped: Option<String>,
}

/// One run's line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// From 1.
    pub run: u32,
    pub seed: u64,
    pub start: StartReport,
    pub value: Option<f64>,
    /// Why there is no value (no fall in a catch, never stood up, …).
    pub note: Option<String>,
    /// A get-up that never stood: how near it came, 0 to 1 (`eval::Outcome::progress`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub progress: Option<f64>,
    /// Why the run was not measured, if it was not.
    pub refused: Option<String>,
    /// The measuring window, s since the episode started.
    pub window_s: [f64; 2],
    pub forward_m_s: Option<f64>,
    pub lateral_m_s: Option<f64>,
    pub drift_deg_s: Option<f64>,
    pub oscillation_deg_s: Option<f64>,
    pub fell: Option<FellReport>,
    /// From ground truth; `None` without it.
    pub torso_height_m: Option<Range>,
    pub main_start_s: f64,
    /// SimSpark: the game clock at the run's start; `None` elsewhere.
    pub game_time_s: Option<f64>,
    pub cycles: u64,
    pub missed: u64,
}

/// Where and how a run started.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartReport {
    pub x: f64,
    pub y: f64,
    pub yaw_deg: f64,
    pub pose: Start,
    /// How long the robot stood before the behavior.
    pub settle_s: f64,
}

/// When and how the robot fell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FellReport {
    pub time_s: f64,
    pub how: Fall,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Range {
    pub min: f64,
    pub max: f64,
}

impl RunReport {
    pub fn of(plan: &Plan, r: &Run) -> RunReport {
        let o = &r.outcome;
        RunReport {
            run: r.index + 1,
            seed: r.jitter.seed,
            start: StartReport { x: r.start[0], y: r.start[1], yaw_deg: r.start[2], pose: plan.start, settle_s: r.jitter.settle as f64 * CYCLE },
            value: o.value,
            note: o.note.clone(),
            progress: o.progress,
            refused: o.refused.clone(),
            window_s: [o.window.0, o.window.1],
            forward_m_s: o.forward,
            lateral_m_s: o.lateral,
            drift_deg_s: o.drift,
            oscillation_deg_s: o.oscillation,
            fell: o.fell.map(|(time_s, how)| FellReport { time_s, how }),
            torso_height_m: r.summary.height.map(|(min, max)| Range { min, max }),
            main_start_s: r.episode.main_start,
            game_time_s: r.clock_start,
            cycles: r.summary.cycles,
            missed: r.summary.missed,
        }
    }
}

impl Report {
    /// The report of `eval`, the runs of `plan`.
    pub fn of(plan: &Plan, eval: &Evaluation) -> Report {
        let details: Vec<RunReport> = eval.runs.iter().map(|r| RunReport::of(plan, r)).collect();
        let values: Vec<f64> = details.iter().filter_map(|d| d.value).collect();
        let stats = mean_sd(&values);
        Report {
            file: plan.name.clone(),
            robot: plan.robot.name.clone(),
            protocol: plan.robot.server.protocol.name().to_string(),
            metric: plan.metric,
            unit: plan.metric.unit().to_string(),
            start: plan.start,
            runs: details.len(),
            asked: plan.runs,
            duration_s: plan.duration,
            from_s: plan.from,
            mean: stats.map(|s| s.0),
            sd: stats.map(|s| s.1),
            falls: details.iter().filter(|d| d.fell.is_some()).count(),
            refused: details.iter().filter(|d| d.refused.is_some()).count(),
            values,
            details,
            restarts: eval.restarts.clone(),
            stopped: eval.failure.as_ref().map(|e| e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_reads_back_as_it_was_written() {
        let run = RunReport {
            run: 1,
            seed: 7,
            start: StartReport { x: -2.0, y: 0.0, yaw_deg: 1.25, pose: Start::FaceDown, settle_s: 0.6 },
            value: Some(0.5),
            note: None,
            progress: Some(0.25),
            refused: None,
            window_s: [2.0, 12.0],
            forward_m_s: Some(0.5),
            lateral_m_s: Some(-0.01),
            drift_deg_s: Some(0.3),
            oscillation_deg_s: Some(40.0),
            fell: Some(FellReport { time_s: 3.5, how: Fall::Face }),
            torso_height_m: Some(Range { min: 0.3, max: 0.4 }),
            main_start_s: 0.0,
            game_time_s: None,
            cycles: 601,
            missed: 0,
        };
        let report = Report {
            file: "walk.xml".into(),
            robot: "nao".into(),
            protocol: "simspark".into(),
            metric: Metric::Getup,
            unit: "s".into(),
            start: Start::FaceDown,
            runs: 1,
            asked: 2,
            duration_s: 12.0,
            from_s: 2.0,
            mean: Some(0.5),
            sd: Some(0.0),
            falls: 1,
            refused: 0,
            values: vec![0.5],
            details: vec![run],
            restarts: vec!["the server closed the connection".into()],
            stopped: Some("interrupted".into()),
        };
        let text = serde_json::to_string(&report).unwrap();
        // The names docs/eval.md gives.
        for field in
            ["\"metric\":\"getup\"", "\"pose\":\"face-down\"", "\"how\":\"face\"", "\"torso_height_m\":{\"min\":0.3,\"max\":0.4}", "\"window_s\":[2.0,12.0]"]
        {
            assert!(text.contains(field), "{field} in {text}");
        }
        assert_eq!(serde_json::from_str::<Report>(&text).unwrap(), report);
    }
}
