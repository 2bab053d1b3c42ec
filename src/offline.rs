//! Running a behavior without a server: a simple joint plant (each joint turns at the commanded
//! speed, within its range and maximum speed, from the zero pose), and the trace of a run.

use crate::vm::{Commands, Engine, JointCommand, Sensors, CYCLE};

/// The joints of an ideal robot: each follows its velocity command exactly, within its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    /// Degrees, by joint id.
    pub angles: Vec<f64>,
    limits: Vec<(f64, f64, f64)>,
}

impl Plant {
    /// A plant in the zero pose (each angle clamped into its range); `limits` are
    /// `(min °, max °, max speed °/s)` by joint id.
    pub fn new(limits: Vec<(f64, f64, f64)>) -> Plant {
        let angles = limits.iter().map(|&(lo, hi, _)| 0f64.clamp(lo, hi)).collect();
        Plant { angles, limits }
    }

    /// One cycle: every active joint turns at its command for `CYCLE` seconds.
    pub fn step(&mut self, commands: &Commands) {
        for ((angle, &(lo, hi, speed)), c) in self.angles.iter_mut().zip(&self.limits).zip(&commands.joints) {
            if c.active && c.command.is_finite() {
                *angle = (*angle + c.command.clamp(-speed, speed) * CYCLE).clamp(lo, hi);
            }
        }
    }
}

/// Per tick of a run: time, and per joint (by id) whether it was active, its target and its angle.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Trace {
    pub time: Vec<f64>,
    pub active: Vec<Vec<bool>>,
    pub target: Vec<Vec<f64>>,
    pub actual: Vec<Vec<f64>>,
    pub command: Vec<Vec<f64>>,
    /// The phase run at each tick (`Commands::phase`).
    #[serde(skip)]
    pub phase: Vec<usize>,
}

/// Runs `engine` against `plant` for `duration` seconds (or until the behavior finishes, if
/// `until_finished`), with every sensor reading zero.
pub fn run(engine: &mut Engine, plant: &mut Plant, sensors: usize, duration: f64, until_finished: bool) -> Trace {
    let mut trace = Trace::default();
    let mut input = Sensors { time: 0.0, joints: plant.angles.clone(), sensors: vec![0.0; sensors] };
    let ticks = (duration / CYCLE).round() as usize;
    for n in 0..=ticks {
        input.time = n as f64 * CYCLE;
        input.joints.copy_from_slice(&plant.angles);
        let commands = engine.tick(&input);
        trace.time.push(input.time);
        trace.active.push(commands.joints.iter().map(|c| c.active).collect());
        trace.target.push(commands.joints.iter().map(|c| c.target).collect());
        trace.command.push(commands.joints.iter().map(|c| c.command).collect());
        trace.actual.push(plant.angles.clone());
        trace.phase.push(commands.phase);
        let finished = commands.finished;
        plant.step(commands);
        if until_finished && finished {
            break;
        }
    }
    trace
}

impl Trace {
    /// What the engine commanded at tick `k` (its joints and phase), as far as the trace keeps it.
    pub fn commands(&self, k: usize) -> Commands {
        let joints = (0..self.target[k].len())
            .map(|j| JointCommand { active: self.active[k][j], target: self.target[k][j], velocity: 0.0, command: self.command[k][j] })
            .collect();
        Commands { joints, phase: self.phase.get(k).copied().unwrap_or(0), ..Commands::default() }
    }

    /// Joint ids active at some tick.
    pub fn active_joints(&self) -> Vec<usize> {
        let n = self.active.first().map_or(0, Vec::len);
        (0..n).filter(|&j| self.active.iter().any(|a| a[j])).collect()
    }

    /// CSV: `time_s`, then `<joint>_target_deg,<joint>_actual_deg,<joint>_command_deg_s` for every
    /// joint that was active (empty cells while inactive).
    pub fn csv(&self, names: &[String]) -> String {
        let joints = self.active_joints();
        let mut out = String::from("time_s");
        for &j in &joints {
            let n = &names[j];
            out.push_str(&format!(",{n}_target_deg,{n}_actual_deg,{n}_command_deg_s"));
        }
        out.push('\n');
        for (i, t) in self.time.iter().enumerate() {
            out.push_str(&format!("{t:.3}"));
            for &j in &joints {
                if self.active[i][j] {
                    out.push_str(&format!(",{:.4},{:.4},{:.4}", self.target[i][j], self.actual[i][j], self.command[i][j]));
                } else {
                    out.push_str(&format!(",,{:.4},", self.actual[i][j]));
                }
            }
            out.push('\n');
        }
        out
    }
}
