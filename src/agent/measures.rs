//! What an episode measures as it goes, for its [`Summary`](super::Summary).

use super::Summary;
use crate::metrics::{AverageVelocity, FallDetector, Oscillation, TrackingError};
use crate::net::Perception;
use crate::vm::{Commands, Sensors, CYCLE};

/// What an episode measures as it goes (`crate::metrics`), written into its [`Summary`] at the
/// end.
pub(super) struct Measures {
    velocity: AverageVelocity,
    oscillation: Oscillation,
    pub(super) falls: FallDetector,
    tracking: TrackingError,
    /// The torso's forward axis in its own frame (`Robot::torso_forward`), for the heading.
    forward: crate::robot::Axis,
    /// The agent's own cost per cycle, summed (s).
    cost_sum: f64,
}

impl Measures {
    pub(super) fn new(torso_forward: crate::robot::Axis) -> Measures {
        Measures {
            velocity: AverageVelocity::default(),
            oscillation: Oscillation::default(),
            falls: FallDetector::new(torso_forward),
            tracking: TrackingError::default(),
            forward: torso_forward,
            cost_sum: 0.0,
        }
    }

    /// One cycle's cost: from the perception's arrival to the action sent (s).
    pub(super) fn cost(&mut self, summary: &mut Summary, cost: f64) {
        self.cost_sum += cost;
        summary.cycle_cost_us.1 = summary.cycle_cost_us.1.max(cost * 1e6);
        if cost > CYCLE / 2.0 {
            summary.late += 1;
        }
    }

    /// One cycle's perception and commands; `settled`: the pose is this episode's (a beam has
    /// shown).
    pub(super) fn add(&mut self, perception: &Perception, sensors: &Sensors, commands: &Commands, time: f64, settled: bool, summary: &mut Summary) {
        if settled {
            if let (Some(p), Some(q)) = (perception.pos, perception.quat) {
                self.velocity.add(p, crate::metrics::heading(q, self.forward), time);
                self.falls.add_pose(p[2], q, time);
                // From when the robot stands where the server put it (a spawn in the air
                // drops it onto its feet first).
                if time >= crate::metrics::TRACKING_SETTLE {
                    let (lo, hi) = summary.height.unwrap_or((p[2], p[2]));
                    summary.height = Some((lo.min(p[2]), hi.max(p[2])));
                }
            } else if let Some(a) = perception.acc {
                self.falls.add_acc(a, time);
            }
        }
        if let Some(g) = perception.gyro {
            self.oscillation.add(g);
        }
        for (j, c) in commands.joints.iter().enumerate() {
            if c.active {
                self.tracking.add(j, c.target, sensors.joints[j], time);
            }
        }
    }

    pub(super) fn finish(self, summary: &mut Summary) {
        summary.velocity = self.velocity.value();
        summary.oscillation = self.oscillation.value();
        summary.fell = self.falls.fell();
        summary.fall_estimated = self.falls.estimated();
        summary.tracking = self.tracking.worst();
        summary.tracking_rms = self.tracking.rms();
        if summary.cycles > 0 {
            summary.cycle_cost_us.0 = self.cost_sum / summary.cycles as f64 * 1e6;
        }
    }
}
