//! What `mdlc view` shows: a run's [`Record`] (its joint angles and targets, the torso's and the
//! ball's paths, its events, and the robot's kinematic model), written by `mdlc run --record`,
//! `mdlc eval --record` and `mdlc trace --record` as one JSON document, and the self-contained
//! HTML page that replays it in 3D ([`page`]). The page poses the robot by forward kinematics of
//! the model it carries, as [`Record::bodies_at`] does here; the browser test holds the two to
//! each other. The format: docs/viewer.md.

mod page;
mod record;

pub use page::page;
pub use record::{
    phase_labels, Event, EventKind, Field, Frames, ModelBody, ModelGeom, ModelJoint, ModelOf, Producer, Record, RecordError, RecordJoint, Recorder, FORMAT,
    VERSION,
};

use crate::robot::{mjcf::Model, Robot};

/// The kinematic model a record of `robot` carries: its own ([`Robot::kinematic_model`]), else
/// the installed rcssservermj's model of that name (the T1, the K1).
pub fn model_for(robot: &Robot) -> Option<Model> {
    robot.kinematic_model().or_else(|| {
        let path = robot
            .servers
            .iter()
            .filter(|s| s.mjcf.is_none() && s.protocol == crate::robot::Protocol::Rcssmj)
            .find_map(|s| crate::server::own_model(&s.model))?;
        Model::load(&path).ok()
    })
}

/// The record of one of an evaluation's runs (`plan.record` set, so that it kept every cycle):
/// `behaviors` are the plan's, named and labelled as [`Recorder::new`] takes them.
pub fn of_eval_run(plan: &crate::eval::Plan, run: &crate::eval::Run, behaviors: Vec<(String, Vec<String>)>) -> Record {
    let robot = &plan.robot;
    let server = crate::server::Kind::of(robot.server.protocol).name();
    let mut r = Recorder::new(Producer::Eval, server, robot, model_for(robot).as_ref(), behaviors);
    let track = &run.track;
    for (k, (&t, angles)) in track.times.iter().zip(&track.angles).enumerate() {
        if let Some((c, _)) = run.commands.get(k) {
            r.cycle(t, angles, c);
        }
    }
    let poses: Vec<crate::metrics::TimedPose> = track.torsos.iter().map(|(t, p)| (*t, p.pos, p.quat)).collect();
    r.torso_path(&poses);
    // The samples are in time order (SimSpark's monitor frames sorted in among the cycles).
    let balls: Vec<(f64, [f64; 3])> = run.episode.samples.iter().filter_map(|s| s.ball.map(|b| (s.pose_time(), b))).collect();
    r.ball_path(&balls);
    if let Some((t, how)) = run.outcome.fell {
        r.fall(t, how);
    }
    let mut record = r.finish();
    record.title = format!("{} (run {} of {}, seed {})", record.title, run.index + 1, plan.runs, run.jitter.seed);
    record
}

#[cfg(test)]
mod tests;
