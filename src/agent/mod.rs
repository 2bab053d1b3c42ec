//! The agent of `mdlc run` and `mdlc eval`: one engine tick per perception, against rcssservermj
//! or SimSpark. A [`Session`] is one connection; it runs episodes (`run` runs one) and holds the
//! robot between them while a monitor places it.
//!
//! Each cycle: read one frame (the only wait), parse it in place, turn it into the engine's
//! [`Sensors`], tick, turn the commands into the server's action, send it. Nothing else blocks
//! and nothing allocates once the first cycle ran (the observer, which records and plots, is the
//! caller's). What the servers need, from docs/protocols/:
//! - rcssservermj: `(init …)` straight after connecting; from the first perception on, every
//!   effector with its gains every cycle (a join or leave anywhere resets gains); one message per
//!   perception in sync mode, also when a perception was malformed (the last action again).
//! - SimSpark: `(scene …)`, then `(init …)` after the first perception; hinge velocities within
//!   the joint's speed and `(syn)` every cycle.
//!
//! The behavior clock counts cycles (rcssservermj truncates its time stamps): a cycle the server
//! stepped without us, seen as a jump of the stamp against the count, is counted missed and
//! advances the clock. The stamps are quantised to 0.01 s, half a cycle (rcssservermj
//! truncates, SimSpark rounds): `StampClock` tells a missed cycle from a stamp that crossed a
//! 0.01 s step.

mod clock;
mod drive;
mod measures;
mod options;
mod sensors;

pub use drive::{Drive, Replay};
pub use options::{fit_for_control, start_for, Control, Options, SetupError};

use clock::StampClock;
use measures::Measures;
use sensors::{read_sensors, sources, Source};

use crate::metrics::Fall;
use crate::net::{ActionEncoder, Beam, FrameError, FrameReader, FrameWriter, PdTarget, Perception, PerceptionParser};
use crate::robot::{Protocol, Robot};
use crate::vm::{Commands, Engine, JointCommand, Sensors, CYCLE};
use std::net::TcpStream;
use std::time::Instant;

/// What went wrong, by what the user can do about it.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The connection failed or closed, or the server stopped sending (`mdlc run` exits 3).
    #[error("{0}")]
    ServerGone(String),
    /// The server's robot is not the robot file's: found before the first command.
    #[error("{0}")]
    RobotMismatch(String),
    /// The robot file cannot be driven as asked (names, gains), or the stream is unusable.
    #[error("{0}")]
    Setup(String),
}

/// One cycle as the observer sees it.
pub struct Cycle<'a> {
    /// Behavior time, s.
    pub time: f64,
    pub perception: &'a Perception,
    pub sensors: &'a Sensors,
    pub commands: &'a Commands,
    /// The control law `commands` were made by.
    pub control: crate::bc::Control,
    /// When and how the robot fell, once it has.
    pub fell: Option<(f64, Fall)>,
}

/// The measures of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Perceptions answered with an engine tick.
    pub cycles: u64,
    /// Cycles the server stepped without a perception reaching us.
    pub missed: u64,
    /// Cycles whose action left more than half a cycle after their perception arrived.
    pub late: u64,
    /// Perceptions that did not parse (no tick; the last action was sent again, `(syn)` before
    /// the first; the clock still advanced by their cycle, which is not counted missed).
    pub malformed: u64,
    /// Non-finite values the engine replaced by the last good one.
    pub held: u64,
    /// Behavior time at the end, s. Every time here counts from the start of the run, which
    /// with `--prep` is the preparation's start.
    pub time: f64,
    /// When the main behavior started (s), if it did: after a preparation behavior, later than 0.
    pub main_start: Option<f64>,
    /// The run stopped because the behavior ended (not at `--duration` or by the user).
    pub ended: bool,
    /// Stopped by the caller (Ctrl-C).
    pub interrupted: bool,
    /// (forward, lateral) m/s, eq. B.1; where the server gives the torso position.
    pub velocity: Option<(f64, f64)>,
    /// Torso average oscillation, deg/s (eq. B.2).
    pub oscillation: Option<f64>,
    pub fell: Option<(f64, Fall)>,
    /// The fall was judged from the accelerometer, without ground truth: its time is an
    /// estimate ([`crate::metrics::FallDetector::estimated`]).
    pub fall_estimated: bool,
    /// Torso height range (m) where the server gives it.
    pub height: Option<(f64, f64)>,
    /// (error °, joint id, time s) of the worst tracking error of an active joint, from
    /// [`crate::metrics::TRACKING_SETTLE`] on (the start-up jump from the spawn pose left out).
    pub tracking: Option<(f64, usize, f64)>,
    /// Root mean square tracking error (°) over the active joints and cycles counted there.
    pub tracking_rms: Option<f64>,
    /// Time from a perception's arrival to its action's departure: mean and max, µs.
    pub cycle_cost_us: (f64, f64),
}

fn gone(e: FrameError) -> RunError {
    RunError::ServerGone(match e {
        FrameError::Io(ref io) if matches!(io.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
            "the server sent nothing for too long; it stopped or froze".to_string()
        }
        e => format!("the connection to the server failed: {e}"),
    })
}

/// Runs `engine` against the server at the other end of `stream` until the behavior ends (or
/// `opts.duration` passes, or `stop` says so), calling `observe` after every tick.
pub fn run(
    stream: TcpStream,
    robot: &Robot,
    engine: &mut Engine,
    opts: &Options,
    stop: &dyn Fn() -> bool,
    observe: &mut dyn FnMut(&Cycle),
) -> Result<Summary, RunError> {
    Session::connect(stream, robot, opts)?.episode(engine, opts.duration, stop, observe)
}

/// Perceptions after the one a beam answers before the beamed pose shows (two on rcssservermj,
/// measured, docs/robots/nao.md §6), plus the one answered.
pub const BEAM_SHOWS: u64 = 3;

/// One agent on a server, for as many episodes as the caller runs (`mdlc eval` runs several on
/// one connection: every join or leave disturbs the server, rcssservermj.md §5.3). Between
/// episodes [`Session::hold`] keeps the server's cycle going while the robot is placed.
pub struct Session {
    robot: Robot,
    team: String,
    unum: u32,
    control: Control,
    beam: Option<Beam>,
    reader: FrameReader<TcpStream>,
    writer: FrameWriter<TcpStream>,
    encoder: ActionEncoder,
    parser: PerceptionParser,
    perception: Perception,
    /// Per joint (kp, kd) for position control and the velocity gain for velocity control.
    pd: Vec<(f64, f64, f64)>,
    sources: Vec<Source>,
    sensors: Sensors,
    targets: Vec<PdTarget>,
    omega: Vec<f64>,
    /// What an inactive joint holds on rcssservermj: its last target, or where it was at first.
    hold: Vec<f64>,
    last_action: Vec<u8>,
    clock: StampClock,
    /// Perceptions answered, cycles missed, and malformed perceptions since the first stamp.
    seen: u64,
    missed: u64,
    skipped: u64,
    checked: bool,
    initialised: bool,
}

/// What one read of the server gave.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Read {
    /// A perception to answer with an action, after this many missed cycles.
    Perception { missed: u64 },
    /// Did not parse: answered with the last action.
    Malformed,
    /// SimSpark's first perception: answered by joining the team.
    Joined,
}

impl Session {
    /// Says hello to the server at the other end of `stream` (`(init …)` or SimSpark's
    /// `(scene …)`); the robot joins with the first perception.
    pub fn connect(stream: TcpStream, robot: &Robot, opts: &Options) -> Result<Session, RunError> {
        let protocol = robot.server.protocol;
        let control = opts.control(robot);
        fit_for_control(robot, control).map_err(|e| RunError::Setup(e.to_string()))?;
        // Per joint (kp, kd) for position control, and the velocity gain for velocity control:
        // the robot file's servo gain, or kd = kp / Kp, which gives the loop the stiffness of
        // position control (kd·Kp = kp) with the robot's default Kp (eq. 5.8: ω = Kp·e).
        let agent_kp = robot.default_gains.kp;
        let pd: Vec<(f64, f64, f64)> = match protocol {
            Protocol::Rcssmj => robot
                .joints
                .iter()
                .map(|j| {
                    let (kp, kd) = j.pd.map_or((0.0, 0.0), |g| (g.kp, g.kd));
                    let kv = match robot.server.velocity_gain {
                        Some(g) => g,
                        None if agent_kp > 0.0 => kp / agent_kp,
                        None => kd,
                    };
                    (kp, kd, kv)
                })
                .collect(),
            Protocol::Simspark => Vec::new(),
        };
        let sources = sources(robot)?;
        let setup = |e: std::io::Error| RunError::Setup(format!("cannot use the connection: {e}"));
        stream.set_read_timeout(Some(opts.timeout)).map_err(setup)?;
        stream.set_write_timeout(Some(opts.timeout)).map_err(setup)?;
        stream.set_nodelay(true).map_err(setup)?;
        let reader = FrameReader::new(stream.try_clone().map_err(setup)?, crate::net::frame::DEFAULT_MAX_FRAME);
        let mut writer = FrameWriter::new(stream);
        let mut encoder = ActionEncoder::new(robot).map_err(|e| RunError::Setup(format!("robot `{}`: {e}", robot.name)))?;
        let parser = PerceptionParser::new(robot, &opts.team);
        let perception = parser.perception();
        let hello = match protocol {
            Protocol::Rcssmj => encoder.init(&opts.team, opts.unum),
            Protocol::Simspark => encoder.scene(),
        }
        .map_err(|e| RunError::Setup(e.to_string()))?;
        writer.write_frame(hello).map_err(gone)?;
        let n = robot.joints.len();
        Ok(Session {
            robot: robot.clone(),
            team: opts.team.clone(),
            unum: opts.unum,
            control,
            beam: opts.beam,
            reader,
            writer,
            encoder,
            parser,
            perception,
            pd,
            sources,
            sensors: Sensors { time: 0.0, joints: vec![0.0; n], sensors: vec![0.0; robot.sensors.len()] },
            targets: vec![PdTarget::default(); n],
            omega: vec![0.0; n],
            hold: vec![f64::NAN; n],
            last_action: Vec::with_capacity(64 + 48 * n),
            clock: StampClock::default(),
            seen: 0,
            missed: 0,
            skipped: 0,
            checked: false,
            initialised: protocol == Protocol::Rcssmj,
        })
    }

    /// Cycles since the first stamped perception: answered, missed and malformed.
    fn counted(&self) -> u64 {
        self.seen + self.missed + self.skipped
    }

    /// Reads the next frame into `self.perception`, and answers it here when it needs no action
    /// from the caller.
    fn read(&mut self) -> Result<Read, RunError> {
        let frame = self.reader.read_frame().map_err(gone)?;
        self.perception.clear();
        if self.parser.parse(frame, &mut self.perception).is_err() {
            // The server stepped: the clock moves on, but the cycle is not a missed one.
            if self.clock.started() {
                self.skipped += 1;
            }
            // Keep the server's cycle: the last action again, or before the first a bare
            // `(syn)` (any frame counts on rcssservermj; SimSpark in sync mode waits for it).
            let answer: &[u8] = if self.last_action.is_empty() { b"(syn)" } else { &self.last_action };
            self.writer.write_frame(answer).map_err(gone)?;
            return Ok(Read::Malformed);
        }
        if !self.checked {
            // Before anything is said to the robot (SimSpark: before joining a team).
            check_joints(&self.robot, &self.perception)?;
            self.checked = true;
        }
        if !self.initialised {
            // SimSpark: the robot exists now; join a team, then command from the next cycle.
            let mut msg = self.encoder.init(&self.team, self.unum).map_err(|e| RunError::Setup(e.to_string()))?.to_vec();
            msg.extend_from_slice(b"(syn)");
            self.writer.write_frame(&msg).map_err(gone)?;
            self.initialised = true;
            return Ok(Read::Joined);
        }
        // The clock: cycles counted, plus those the server stepped without us, plus the
        // malformed perceptions since the first stamp.
        let mut missed = 0;
        if let Some(now) = self.perception.time {
            missed = self.clock.behind(now, self.counted());
            self.missed += missed;
        }
        self.seen += 1;
        for (q, r) in self.sensors.joints.iter_mut().zip(&self.perception.joints) {
            if let Some(a) = r.angle {
                *q = a;
            }
        }
        read_sensors(&self.perception, &self.sources, &mut self.sensors.sensors);
        Ok(Read::Perception { missed })
    }

    /// Sends the action for `joints` under `control`; with `limp`, idle joints are only damped
    /// instead of held.
    fn act(&mut self, joints: &[JointCommand], control: Control, limp: bool) -> Result<(), RunError> {
        let action = match self.robot.server.protocol {
            Protocol::Rcssmj => {
                for (j, c) in joints.iter().enumerate() {
                    if limp && !c.active {
                        let (_, kd, kv) = self.pd[j];
                        let damping = if control == Control::Velocity { kv } else { kd };
                        self.targets[j] = PdTarget { q: 0.0, dq: 0.0, kp: 0.0, kd: damping, tau: 0.0 };
                        continue;
                    }
                    if self.hold[j].is_nan() {
                        self.hold[j] = self.sensors.joints[j];
                    }
                    let (kp, kd, kv) = self.pd[j];
                    self.targets[j] = match (c.active, control) {
                        (true, Control::Position) => {
                            self.hold[j] = c.target;
                            PdTarget { q: c.target, dq: c.velocity, kp, kd, tau: 0.0 }
                        }
                        (true, Control::Velocity) => {
                            self.hold[j] = c.target;
                            PdTarget { q: 0.0, dq: c.command, kp: 0.0, kd: kv, tau: 0.0 }
                        }
                        (false, Control::Position) => PdTarget { q: self.hold[j], dq: 0.0, kp, kd, tau: 0.0 },
                        // SimSpark's motor at zero velocity holds its joint (up to its torque
                        // limit); a velocity servo only damps, and a joint under load drifts
                        // (a NAO's idle hip yaw-pitch turned its walk, measured). So an idle
                        // joint holds its last target: the agent's P law ω = Kp·(hold − q) run
                        // by the server's PD (kp = Kp·kv, kd = kv) at every physics step.
                        (false, Control::Velocity) => PdTarget { q: self.hold[j], dq: 0.0, kp: self.robot.default_gains.kp * kv, kd: kv, tau: 0.0 },
                    };
                }
                self.encoder.rcssmj(&self.targets, self.beam.take())
            }
            Protocol::Simspark => {
                for (w, c) in self.omega.iter_mut().zip(joints) {
                    *w = if c.active { c.command } else { 0.0 };
                }
                self.encoder.simspark(&self.omega, self.beam.take())
            }
        }
        .map_err(|e| RunError::Setup(format!("refused to send a command: {e} (this is a bug in mdlc; please report it)")))?;
        self.last_action.clear();
        self.last_action.extend_from_slice(action);
        self.writer.write_frame(&self.last_action).map_err(gone)
    }

    /// Keeps the server's cycle for `cycles` perceptions without a behavior, calling `each`
    /// after every answered one (where the caller places robot and ball by the monitor port).
    /// The first `still` cycles every joint is only damped: a placement resets the joints, and
    /// the perceptions right after it still show the old posture, which holding would pull
    /// back to (docs/robots/nao.md §6). Then every joint holds the angle it has.
    pub fn hold(&mut self, cycles: u64, still: u64, each: &mut dyn FnMut(&Perception)) -> Result<(), RunError> {
        let idle = vec![JointCommand::default(); self.robot.joints.len()];
        let mut answered = 0;
        while answered < cycles {
            let Read::Perception { .. } = self.read()? else { continue };
            if answered <= still {
                // Where the joints are when the damping ends is what they hold from then on.
                self.hold.copy_from_slice(&self.sensors.joints);
            }
            self.act(&idle, self.control, answered < still)?;
            answered += 1;
            each(&self.perception);
        }
        Ok(())
    }

    /// Drives every joint towards `angles` (degrees, by joint id; within each joint's range)
    /// for up to `cycles` perceptions, by a P law with the robot's default Kp (the PID of eq.
    /// 5.8 without I and D, within each joint's speed), calling `each` after every answered
    /// one. Returns early, true, once every joint is nearer than `within` degrees to its angle
    /// (never with `within` 0: the pose is held `cycles` cycles).
    /// SimSpark's `move` keeps the joints' angles (simspark.md §8.3): eval brings them to the
    /// zero pose with this before it places the robot standing.
    pub fn pose(&mut self, angles: &[f64], cycles: u64, within: f64, each: &mut dyn FnMut(&Perception)) -> Result<bool, RunError> {
        let kp = self.robot.default_gains.kp;
        let mut commands = vec![JointCommand::default(); self.robot.joints.len()];
        let mut answered = 0;
        while answered < cycles {
            let Read::Perception { .. } = self.read()? else { continue };
            let mut reached = true;
            for (j, c) in commands.iter_mut().enumerate() {
                let joint = &self.robot.joints[j];
                let target = angles.get(j).copied().unwrap_or(0.0).clamp(joint.min, joint.max);
                let error = target - self.sensors.joints[j];
                reached &= error.abs() < within;
                *c = JointCommand { active: true, target, velocity: 0.0, command: (kp * error).clamp(-joint.max_speed, joint.max_speed) };
            }
            // Every perception is answered (a sync server waits for it), the last one too.
            self.act(&commands, self.control, false)?;
            answered += 1;
            each(&self.perception);
            if reached {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Runs `engine` until the behavior ends (or `duration` passes, or `stop` says so), calling
    /// `observe` after every tick. Times count from this episode's first perception.
    pub fn episode(
        &mut self,
        engine: &mut dyn Drive,
        duration: Option<f64>,
        stop: &dyn Fn() -> bool,
        observe: &mut dyn FnMut(&Cycle),
    ) -> Result<Summary, RunError> {
        let mut summary = Summary::default();
        let mut measures = Measures::new(self.robot.torso_forward);
        let limit = duration.unwrap_or(f64::INFINITY);
        // A beam goes with the first action, and the perceptions just after it still show the
        // old pose (docs/robots/nao.md §6): the pose measures start once it shows.
        let settled_from = if self.beam.is_some() { BEAM_SHOWS } else { 0 };
        // The cycle index of the episode's first perception.
        let mut first: Option<u64> = None;
        loop {
            if stop() {
                summary.interrupted = true;
                break;
            }
            let read = self.read()?;
            let arrived = Instant::now();
            let missed = match read {
                Read::Perception { missed } => missed,
                Read::Malformed => {
                    summary.malformed += 1;
                    continue;
                }
                Read::Joined => continue,
            };
            let index = self.counted() - 1;
            if first.is_some() {
                summary.missed += missed;
            }
            let time = (index - *first.get_or_insert(index)) as f64 * CYCLE;
            self.sensors.time = time;
            engine.tick(&self.sensors);
            // FCP's step rule is a velocity law: its commands go to the velocity servo, whatever
            // --control says for PID behaviors (docs/servers.md).
            let law = engine.control();
            let control = match law {
                crate::bc::Control::FcpStep => Control::Velocity,
                crate::bc::Control::Pid => self.control,
            };
            let commands = engine.commands();
            self.act(&commands.joints, control, false)?;
            measures.cost(&mut summary, arrived.elapsed().as_secs_f64());

            let perception = &self.perception;
            // The pose before a beam showed is not this run's.
            measures.add(perception, &self.sensors, commands, time, summary.cycles >= settled_from, &mut summary);
            summary.cycles += 1;
            summary.time = time;
            if summary.main_start.is_none() && engine.main_begun() {
                summary.main_start = Some(time);
            }
            summary.held = commands.held.iter().map(|&h| u64::from(h)).sum();
            observe(&Cycle { time, perception, sensors: &self.sensors, commands, control: law, fell: measures.falls.fell() });
            if time + CYCLE > limit + 1e-9 {
                break;
            }
            if duration.is_none() && engine.ended() {
                summary.ended = true;
                break;
            }
        }
        measures.finish(&mut summary);
        Ok(summary)
    }
}

/// The first perception must report every joint of the robot file and no other.
fn check_joints(robot: &Robot, p: &Perception) -> Result<(), RunError> {
    let missing: Vec<String> =
        robot.joints.iter().zip(&p.joints).filter(|(_, r)| r.angle.is_none()).map(|(j, _)| format!("{} (perceptor `{}`)", j.name, j.perceptor)).collect();
    if !missing.is_empty() || p.unknown_joints > 0 {
        let mut m = format!("the server's robot is not `{}`:", robot.name);
        if !missing.is_empty() {
            m.push_str(&format!(" it reports no angle for {}", missing.join(", ")));
        }
        if p.unknown_joints > 0 {
            if !missing.is_empty() {
                m.push(';');
            }
            m.push_str(&format!(" it reports {} joints the robot file does not have", p.unknown_joints));
        }
        m.push_str("; choose the robot the server runs with --robot");
        return Err(RunError::RobotMismatch(m));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Drive, Replay, StampClock};
    use crate::bc::Control;
    use crate::vm::{Commands, JointCommand, Sensors};

    #[test]
    fn a_replay_gives_the_recorded_commands_in_turn_and_then_leaves_every_joint_inactive() {
        let one =
            |w: f64| Commands { joints: vec![JointCommand { active: true, target: 1.0, velocity: 0.0, command: w }], held: vec![0], ..Commands::default() };
        let mut r = Replay::new(vec![(one(5.0), Control::FcpStep), (one(-3.0), Control::Pid)], 1);
        let s = Sensors::default();
        assert!(!r.main_begun() && !r.ended());
        assert_eq!((r.tick(&s).joints[0].command, r.control()), (5.0, Control::FcpStep));
        assert!(!r.main_begun());
        assert_eq!((r.tick(&s).joints[0].command, r.control()), (-3.0, Control::Pid));
        assert!(r.main_begun() && r.ended());
        let after = r.tick(&s);
        assert!(!after.joints[0].active && after.finished);
    }

    /// Which perceptions the clock finds missed cycles before, for stamps in 0.01 s units.
    fn misses(stamps: &[i64]) -> Vec<u64> {
        let mut clock = StampClock::default();
        let mut counted = 0;
        stamps
            .iter()
            .map(|&c| {
                let m = clock.behind(c as f64 / 100.0 + 1800.0, counted);
                counted += 1 + m;
                m
            })
            .collect()
    }

    #[test]
    fn a_stamp_crossing_a_truncation_step_is_not_a_missed_cycle() {
        // rcssservermj: 36.05 then 36.08 as the clock's drift crosses a 0.01 s step (measured),
        // and back; and a first stamp just under a step, the upper value showing up later.
        assert_eq!(misses(&[3, 5, 8, 10, 12, 13, 16]), [0; 7]);
        assert_eq!(misses(&[4, 6, 7, 10, 12]), [0; 5]);
    }

    #[test]
    fn missed_cycles_are_counted_whatever_the_truncation() {
        // 2 cycles missed before the fourth perception, one before the sixth.
        assert_eq!(misses(&[0, 2, 4, 10, 12, 16]), [0, 0, 0, 2, 0, 1]);
        // Both on-time residuals seen (0 and 1), then a miss from the lower one: one step above
        // the window, like a drift, until the residual climbs again two cycles later.
        assert_eq!(misses(&[0, 3, 4, 8, 10, 13]), [0, 0, 0, 0, 0, 1]);
        // SimSpark's exact stamps.
        assert_eq!(misses(&[0, 2, 4, 6, 10]), [0, 0, 0, 0, 1]);
    }

    /// SimSpark's stamps, 0.02 s a cycle, gaining 0.01 s every `every` cycles, with cycles
    /// missed before the perceptions at `missed` (indices into the perceptions).
    fn drifting(n: usize, every: usize, missed: &[usize]) -> Vec<i64> {
        let mut cycle = 0;
        (0..n)
            .map(|i| {
                cycle += 1 + usize::from(missed.contains(&i));
                (2 * cycle + cycle / every) as i64
            })
            .collect()
    }

    #[test]
    fn a_clock_that_drifts_is_not_a_missed_cycle() {
        // Drifting twice and more (0.01 s at cycles 512, 1024, 1536): nothing missed.
        assert_eq!(misses(&drifting(2000, 512, &[])), vec![0; 2000]);
        // Missed cycles between and right after the drift steps are still counted, once each.
        let stamps = drifting(2000, 512, &[300, 513, 1030, 1600]);
        let found: Vec<usize> = misses(&stamps).iter().enumerate().filter(|(_, &m)| m > 0).map(|(i, _)| i).collect();
        assert_eq!(found, [300, 513, 1030, 1600]);
        assert_eq!(misses(&stamps).iter().sum::<u64>(), 4);
    }
}
