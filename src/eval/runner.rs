//! The runs of an evaluation: each worker owns one server, one agent connection and one
//! monitor connection for all its runs (a join or leave disturbs the server, rcssservermj.md
//! §5.3). A run: the monitor places the robot (and the ball), the agent holds still while the
//! placement shows and then stands for a moment, the behavior runs as an episode, and the
//! measures are taken from what was recorded (on SimSpark, afterwards from the monitor's
//! history). A managed server that dies is started again and the run it had under way done
//! again, a bounded number of times; the runs that finished are always kept.

use super::measure::{self, Episode, Outcome, Pose, Sample, Truth};
use super::place::{self, Placer, CATCH_UP, MONITOR_FRAME, SETTLE, SETTLE_JITTER, STILL};
use super::plan::{Plan, Servers};
use super::Error;
use crate::agent::{self, Drive, Replay, Session, Summary};
use crate::bc::Control;
use crate::net::monitor::{MonitorClient, MonitorOptions};
use crate::net::perception::{PlayMode, Side};
use crate::net::trainer::RobotId;
use crate::robot::{Protocol, Robot};
use crate::server::{self, ManagedServer, ServerOptions};
use crate::vm::{Commands, Config, CYCLE};
use std::net::{SocketAddr, TcpStream};
use std::sync::{mpsc, Mutex};
use std::time::Duration;

/// How many times in all an evaluation starts a managed server again after one died (or would
/// not place the robot) before it gives up; the report says each time and why.
pub const RESTARTS: usize = 3;
/// The largest yaw offset of a run's start, degrees.
pub const YAW_JITTER: f64 = 2.0;
/// Cycles before the first run, while the robot joins and the monitor learns the scene.
const JOIN: u64 = 10;

/// A run's start, drawn from its seed: the yaw offset (deg) and the cycles the robot stands in
/// the zero pose before the behavior, so that runs on a deterministic simulator still differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    pub seed: u64,
    pub yaw: f64,
    pub settle: u64,
}

impl Jitter {
    pub fn of(seed: u64) -> Jitter {
        let mut rng = crate::rng::SplitMix64::new(seed);
        let unit = rng.unit();
        let settle = SETTLE + rng.next_u64() % (SETTLE_JITTER + 1);
        Jitter { seed, yaw: (2.0 * unit - 1.0) * YAW_JITTER, settle }
    }
}

/// What a comparison or a record reads of one run: every cycle's measured joint angles and
/// which joints were commanded (by joint id, degrees), and the torso's ground-truth poses (s
/// since the run's start, pose).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track {
    /// Each cycle's time (s since the run's start), with [`Plan::record`].
    pub times: Vec<f64>,
    pub angles: Vec<Vec<f64>>,
    pub active: Vec<Vec<bool>>,
    pub torsos: Vec<(f64, Pose)>,
}

/// One run's record and what it measured.
#[derive(Clone, Debug)]
pub struct Run {
    /// Its place among the plan's runs, from 0.
    pub index: u32,
    pub jitter: Jitter,
    /// Where it started: x, y (m) and yaw (deg).
    pub start: [f64; 3],
    pub episode: Episode,
    pub summary: Summary,
    pub outcome: Outcome,
    /// SimSpark: the game clock at the run's first perception (s), by which its monitor frames
    /// are timed; with it, any other monitor client's record of the run can be cut the same way.
    pub clock_start: Option<f64>,
    /// Every cycle's joint angles and commands, and the torso's ground truth (only the angles
    /// without [`Plan::record`], and only on SimSpark, for the centre of mass).
    pub track: Track,
    /// With [`Plan::record`]: every cycle's commands and the law that made them, to send again
    /// (`agent::Replay`).
    pub commands: Vec<(Commands, Control)>,
}

/// What happens during an evaluation, told to its caller as it happens (on the calling thread).
#[derive(Debug)]
pub enum Event<'a> {
    /// A managed server was started: which, its pid and its agent port.
    Started { kind: server::Kind, pid: u32, agent: SocketAddr },
    /// A run finished.
    Finished(&'a Run),
    /// A server failed (`why`); a new one is started and its run done again.
    Restarted(&'a str),
}

/// What the workers send the calling thread.
enum Message {
    Started { kind: server::Kind, pid: u32, agent: SocketAddr },
    Finished(Box<Run>),
    Restarted(String),
}

/// What an evaluation did: the runs that finished (in run order), the servers started again
/// and why, and why it stopped early, if it did.
#[derive(Debug, Default)]
pub struct Evaluation {
    pub runs: Vec<Run>,
    pub restarts: Vec<String>,
    /// The error that ended it before every run was done (not retryable, or once
    /// [`RESTARTS`] were spent); [`Error::Interrupted`] when the caller stopped it.
    pub failure: Option<Error>,
}

/// The runs to do and what has happened, shared by the workers.
struct Queue {
    next: u32,
    /// Runs to do again: their server died under them.
    again: Vec<u32>,
    restarts: Vec<String>,
    failure: Option<Error>,
}

struct Shared<'a> {
    plan: &'a Plan,
    standing: f64,
    queue: Mutex<Queue>,
    stop: &'a (dyn Fn() -> bool + Sync),
}

impl Shared<'_> {
    fn queue(&self) -> std::sync::MutexGuard<'_, Queue> {
        // A worker that panicked holding the lock leaves a queue that is still consistent.
        self.queue.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The next run to do, if any is left and nothing has stopped the evaluation.
    fn take(&self) -> Option<u32> {
        if (self.stop)() {
            self.queue().failure.get_or_insert(Error::Interrupted);
            return None;
        }
        let mut q = self.queue();
        if q.failure.is_some() {
            return None;
        }
        if let Some(i) = q.again.pop() {
            return Some(i);
        }
        (q.next < self.plan.runs).then(|| {
            q.next += 1;
            q.next - 1
        })
    }

    /// Whether every run has been handed out (or the evaluation stopped).
    fn finished(&self) -> bool {
        let q = self.queue();
        q.failure.is_some() || (q.next >= self.plan.runs && q.again.is_empty())
    }

    /// A worker's server failed with `e` while `run` was under way: the run goes back to the
    /// queue, and whether the worker may start a new server is decided (a managed one, within
    /// [`RESTARTS`]); if not, the evaluation ends with `e`.
    fn failed(&self, e: Error, run: Option<u32>, tx: &mpsc::Sender<Message>) -> bool {
        let mut q = self.queue();
        q.again.extend(run);
        let managed = matches!(self.plan.servers, Servers::Managed { .. });
        if q.failure.is_none() && e.retryable() && managed && q.restarts.len() < RESTARTS && !(self.stop)() {
            q.restarts.push(e.to_string());
            let _ = tx.send(Message::Restarted(e.to_string()));
            return true;
        }
        q.failure.get_or_insert(if (self.stop)() { Error::Interrupted } else { e });
        false
    }
}

/// Runs `plan` ([`Plan::check`] first), `plan.jobs()` servers at once, telling `progress` what
/// happens (on the calling thread). `stop` is asked before each run and during it; once it is
/// true the runs under way are dropped and what finished is returned.
pub fn run(plan: &Plan, stop: &(dyn Fn() -> bool + Sync), progress: &mut dyn FnMut(Event)) -> Evaluation {
    let standing = match plan.check().and_then(|()| plan.standing_height()) {
        Ok(h) => h,
        Err(e) => return Evaluation { failure: Some(e), ..Evaluation::default() },
    };
    let shared = Shared { plan, standing, queue: Mutex::new(Queue { next: 0, again: Vec::new(), restarts: Vec::new(), failure: None }), stop };
    let (tx, rx) = mpsc::channel::<Message>();
    let mut runs = Vec::new();
    std::thread::scope(|scope| {
        for _ in 0..plan.jobs() {
            let (tx, shared) = (tx.clone(), &shared);
            scope.spawn(move || worker(shared, &tx));
        }
        drop(tx);
        for m in rx {
            match m {
                Message::Started { kind, pid, agent } => progress(Event::Started { kind, pid, agent }),
                Message::Restarted(why) => progress(Event::Restarted(&why)),
                Message::Finished(r) => {
                    progress(Event::Finished(&r));
                    runs.push(*r);
                }
            }
        }
    });
    runs.sort_by_key(|r| r.index);
    let q = shared.queue.into_inner().unwrap_or_else(|e| e.into_inner());
    let failure = q.failure.filter(|_| runs.len() < plan.runs as usize);
    Evaluation { runs, restarts: q.restarts, failure }
}

/// Servers one after the other (a new one when the last died), until no run is left.
fn worker(shared: &Shared, tx: &mpsc::Sender<Message>) {
    while !shared.finished() {
        let mut current = None;
        match serve(shared, tx, &mut current) {
            Ok(()) => return,
            Err(e) => {
                if !shared.failed(e, current, tx) {
                    return;
                }
            }
        }
    }
}

/// One server (started here, or the one given), one agent and one monitor, running runs until
/// none are left; `current` is the run under way.
fn serve(shared: &Shared, tx: &mpsc::Sender<Message>, current: &mut Option<u32>) -> Result<(), Error> {
    let plan = shared.plan;
    let mut managed = None;
    let mut scratch = None;
    let (agent_addr, monitor_addr) = match plan.servers {
        Servers::Given { agent, monitor } => (agent, monitor),
        Servers::Managed { pacing, .. } => {
            let kind = server::Kind::of(plan.robot.server.protocol);
            let s = ManagedServer::start(&ServerOptions { kind, pacing, ..ServerOptions::default() }).map_err(|e| Error::Server(e.to_string()))?;
            let addrs = (s.agent_addr(), s.monitor_addr());
            let _ = tx.send(Message::Started { kind, pid: s.pid(), agent: s.agent_addr() });
            managed = Some(s);
            addrs
        }
    };
    let robot = server::robot_for(&plan.robot, managed.as_ref(), &mut scratch).map_err(|e| Error::Setup(e.to_string()))?;
    let result = runs(shared, &robot, agent_addr, monitor_addr, tx, current);
    if let Some(s) = managed.as_mut() {
        let died = s.check_running().err();
        let _ = s.stop();
        if let (Err(Error::Server(e)), Some(d)) = (&result, died) {
            return Err(Error::Server(format!("{e}\n{d}")));
        }
    }
    drop(scratch);
    result
}

fn connect(addr: SocketAddr) -> Result<TcpStream, Error> {
    TcpStream::connect_timeout(&addr, Duration::from_secs(5)).map_err(|e| Error::Server(format!("cannot connect to the server at {addr}: {e}")))
}

fn runs(
    shared: &Shared,
    robot: &Robot,
    agent_addr: SocketAddr,
    monitor_addr: SocketAddr,
    tx: &mpsc::Sender<Message>,
    current: &mut Option<u32>,
) -> Result<(), Error> {
    let plan = shared.plan;
    let protocol = robot.server.protocol;
    let mut session = Session::connect(connect(agent_addr)?, robot, &plan.options)?;
    // Every frame of a run, with the placement before it (SimSpark's truth is read afterwards).
    let history = ((plan.duration + 20.0) / MONITOR_FRAME) as usize;
    let monitor = MonitorClient::connect(monitor_addr, protocol, &MonitorOptions { history, ..MonitorOptions::default() })
        .map_err(|e| Error::Server(format!("cannot use the monitor port at {monitor_addr}: {e}")))?;
    let me = join(&mut session, &monitor, protocol, plan.options.unum)?;
    // The MJCF model is read once for all of this worker's runs.
    let mut body = measure::Body::of(robot);
    let placer = Placer::of(plan, shared.standing, me);
    while let Some(index) = shared.take() {
        *current = Some(index);
        let r = one_run(shared, &placer, robot, &mut session, &monitor, &mut body, index)?;
        *current = None;
        if tx.send(Message::Finished(Box::new(r))).is_err() {
            return Ok(());
        }
    }
    Ok(())
}

/// Joins the game and learns which side the team plays on; on SimSpark sets the play mode to
/// PlayOn: before kick-off its referee moves a player that enters the other half back into its
/// own, and keeps the ball at the centre (simspark.md §8.3); in PlayOn it moves nobody who keeps
/// the rules, and the ball can be placed. What the robot is, for the monitor.
pub fn join(session: &mut Session, monitor: &MonitorClient, protocol: Protocol, unum: u32) -> Result<RobotId, Error> {
    let mut side = None;
    session.hold(JOIN, JOIN, &mut |p| side = side.or(p.side))?;
    let me = RobotId { side: side.unwrap_or(Side::Left), unum };
    if protocol == Protocol::Simspark {
        monitor.play_on().map_err(|e| Error::Server(format!("cannot set the play mode: {e}")))?;
        let mut on = false;
        for _ in 0..CATCH_UP {
            session.hold(1, 0, &mut |p| on = p.play_mode == Some(PlayMode::PlayOn))?;
            if on {
                break;
            }
        }
        if !on {
            return Err(Error::Server(format!("the server did not take play mode PlayOn within {CATCH_UP} cycles")));
        }
        // Let the clock run a little, so that setting it back to 0 shows (`reset_clock`).
        session.hold(STILL, 0, &mut |_| {})?;
    }
    Ok(me)
}

/// One run; `body` is the robot's kinematic model for the centre of mass, if it has one.
fn one_run(
    shared: &Shared,
    placer: &Placer,
    robot: &Robot,
    session: &mut Session,
    monitor: &MonitorClient,
    body: &mut Option<measure::Body>,
    index: u32,
) -> Result<Run, Error> {
    let plan = shared.plan;
    let protocol = robot.server.protocol;
    let jitter = Jitter::of(plan.seed.wrapping_add(u64::from(index)));
    let yaw = plan.at[2] + jitter.yaw;
    let start = [plan.at[0], plan.at[1], yaw];
    placer.place(session, monitor, yaw, jitter.settle)?;

    let config = Config { duration: Some(plan.duration), start: agent::start_for(protocol), ..Config::default() };
    let mut driver: Box<dyn Drive> = match &plan.replay {
        Some(r) => Box::new(Replay::new(r.commands.clone(), r.main_from)),
        None => Box::new(plan.programs.clone().engine(config)),
    };
    let cycles = (plan.duration / CYCLE) as usize + 2;
    let keep_angles = plan.record || protocol == Protocol::Simspark;
    let mut track = Track { angles: Vec::with_capacity(if keep_angles { cycles } else { 0 }), ..Track::default() };
    let mut commands = Vec::with_capacity(if plan.record { cycles } else { 0 });
    let mut samples: Vec<Sample> = Vec::with_capacity(cycles);
    let mut monitor_error = None;
    // SimSpark: the game clock at the episode's first perception, and the frames read by then
    // (the centre of mass at the monitor's frames comes from the track's joint angles).
    let mut clock_start = None;
    let frames_before = monitor.frames()?;
    let summary = session.episode(driver.as_mut(), Some(plan.duration), shared.stop, &mut |c| {
        if keep_angles {
            track.angles.push(c.sensors.joints.clone());
        }
        if plan.record {
            track.times.push(c.time);
            track.active.push(c.commands.joints.iter().map(|j| j.active).collect());
            commands.push((c.commands.clone(), c.control));
        }
        if protocol == Protocol::Simspark {
            // The ground truth comes afterwards, frame by frame (`simspark_truth`).
            clock_start = clock_start.or(c.perception.game_time);
            samples.push(Sample { t: c.time, gyro: c.perception.gyro, ..Sample::default() });
            return;
        }
        let ball = match monitor.with_scene(|s| s.ball) {
            Ok(b) => b,
            Err(e) => {
                monitor_error.get_or_insert(e);
                None
            }
        };
        let torso = c.perception.pos.zip(c.perception.quat).map(|(pos, quat)| Pose { pos, quat });
        let com = body.as_mut().zip(torso).and_then(|(b, p)| b.com(&c.sensors.joints, &p));
        samples.push(Sample { t: c.time, torso, com, gyro: c.perception.gyro, ball, torso_t: None });
    })?;
    if (shared.stop)() {
        // A run cut short is not measured.
        return Err(Error::Interrupted);
    }
    if let Some(e) = monitor_error {
        return Err(e.into());
    }
    let mut refused = None;
    if protocol == Protocol::Simspark {
        let Some(clock_start) = clock_start else {
            return Err(Error::Setup("SimSpark's perceptions carry no game time (GS t): the monitor's frames cannot be timed".to_string()));
        };
        let end = samples.last().map_or(0.0, |s| s.t);
        let truth = simspark_truth(session, monitor, robot, placer.me, frames_before, (clock_start, end))?;
        for f in &truth.frames {
            let cycle = ((f.t / CYCLE).round() as usize).min(track.angles.len().saturating_sub(1));
            let com = body.as_mut().zip(f.torso).zip(track.angles.get(cycle)).and_then(|((b, p), q)| b.com(q, &p));
            samples.push(Sample { com, ..*f });
        }
        samples.sort_by(|a, b| a.t.total_cmp(&b.t));
        refused = truth
            .left_play_on
            .map(|(t, mode)| format!("the server changed the play mode to {mode} at {t:.2} s, in which its referee moves players and the ball"));
    }
    if plan.record {
        track.torsos = samples.iter().filter_map(|s| s.torso.map(|p| (s.pose_time(), p))).collect();
    }
    let episode = Episode { samples, main_start: summary.main_start.unwrap_or(0.0), forward: robot.torso_forward, standing_height: placer.standing };
    let mut outcome = measure::measure(plan.metric, &episode, plan.from);
    if let (None, Some(why)) = (&outcome.refused, refused) {
        outcome = Outcome { refused: Some(why), ..Outcome::default() };
    }
    Ok(Run { index, jitter, start, episode, summary, outcome, clock_start, track, commands })
}

/// Collects [`Truth`] for the episode that began at game time `clock.0` and lasted `clock.1`
/// s: SimSpark sends its monitor frames in bursts (about 0.6 s of simulation at once when it
/// runs as fast as it goes), so the robot is held still until the frames up to the episode's
/// end have come, then they are taken from the monitor's history (those read after
/// `frames_before`; the game clock was set back to 0 for this run, so earlier runs' frames
/// could have the same times).
fn simspark_truth(session: &mut Session, monitor: &MonitorClient, robot: &Robot, me: RobotId, frames_before: u64, clock: (f64, f64)) -> Result<Truth, Error> {
    let (start, duration) = clock;
    if !place::frames_reach(session, monitor, start + duration)? {
        return Err(Error::Server(format!("the monitor's frames did not reach the episode's end within {CATCH_UP} cycles after it")));
    }
    let history = monitor.history()?;
    let after = history.iter().position(|f| f.frame >= frames_before).unwrap_or(history.len());
    Ok(Truth::of(&history[after..], me, robot.torso_forward, start, duration))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runs_jitter_is_its_seeds_and_within_bounds() {
        let a = Jitter::of(7);
        assert_eq!(a, Jitter::of(7));
        assert_ne!(a, Jitter::of(8));
        for seed in 0..1000 {
            let j = Jitter::of(seed);
            assert!(j.yaw.abs() <= YAW_JITTER && (SETTLE..=SETTLE + SETTLE_JITTER).contains(&j.settle), "{j:?}");
        }
    }

    #[test]
    fn a_runs_jitter_keeps_the_stream_that_recorded_searches_were_measured_with() {
        // Seed 1's draws as eval made them before the generator moved to `rng`: the seeds in
        // evals.csv of earlier searches start the same runs.
        let j = Jitter::of(1);
        assert_eq!(j.settle, SETTLE + (0xbeeb_8da1_658e_ec67 % (SETTLE_JITTER + 1)));
        assert_eq!(j.yaw, (2.0 * ((0x910a_2dec_8902_5cc1_u64 >> 11) as f64 / (1u64 << 53) as f64) - 1.0) * YAW_JITTER);
    }
}
