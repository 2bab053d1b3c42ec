//! `mdlc eval`: a behavior run N times from a defined start, measured from ground truth
//! (`mdlc::eval`), on managed rcssservermj or SimSpark servers in parallel or on a server you run.
//!
//! Each worker owns one server, one agent connection and one monitor connection for all its
//! runs (a join or leave disturbs the server, rcssservermj.md §5.3). A run: the monitor places
//! the robot (and the ball), the agent holds still while the placement shows and then stands in
//! the zero pose for a moment, the behavior runs as an episode, and the measures are taken from
//! what was recorded (on SimSpark, afterwards from the monitor's history: `simspark_truth`).

use super::{exit, report, say, Behaviors, Programs};
use mdlc::agent::{self, Drive, Replay, RunError, Session, Summary};
use mdlc::bc::Control;
use mdlc::compare::Track;
use mdlc::eval::{self, Episode, Metric, Outcome, Pose, Sample};
use mdlc::net::monitor::{MonitorClient, MonitorOptions};
use mdlc::net::perception::{PlayMode, Side};
use mdlc::net::scene::Scene;
use mdlc::net::trainer::RobotId;
use mdlc::robot::{Protocol, Robot};
use mdlc::server::{self, ManagedServer, Pacing, ServerOptions};
use mdlc::vm::{Commands, Config, CYCLE};
use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How a run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Start {
    /// Standing in the zero pose.
    Stand,
    /// Lying on its front (on SimSpark laid down by a fall, docs/eval.md).
    FaceDown,
    /// Lying on its back (on SimSpark laid down by a fall).
    FaceUp,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Start::Stand => "stand",
            Start::FaceDown => "face-down",
            Start::FaceUp => "face-up",
        }
    }
}

/// How the result is printed on standard output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Human,
    Json,
}

pub struct Args {
    pub metric: Metric,
    pub runs: u32,
    pub jobs: Option<usize>,
    pub server: Option<String>,
    pub monitor: Option<String>,
    pub realtime: bool,
    pub options: agent::Options,
    pub duration: Option<f64>,
    pub from: Option<f64>,
    pub start: Option<Start>,
    /// Where the robot starts: x, y (m, world) and yaw (deg).
    pub at: [f64; 3],
    /// Where the ball starts for a kick, in the robot's frame at its start: forward, left (m).
    pub ball: [f64; 2],
    pub seed: u64,
    pub format: Format,
    pub plot: Option<String>,
}

/// A run's start, drawn from the seed: the yaw offset (deg) and the cycles the robot stands in
/// the zero pose before the behavior, so that runs on a deterministic simulator still differ.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Jitter {
    seed: u64,
    yaw: f64,
    settle: u64,
}

/// The largest yaw offset of a run's start, degrees.
const YAW_JITTER: f64 = 2.0;
/// Cycles the robot stands before the behavior starts: this, plus up to `SETTLE_JITTER` more.
const SETTLE: u64 = 25;
const SETTLE_JITTER: u64 = 10;
/// Cycles that hold every joint still after a placement: the monitor's command shows within 1–4
/// cycles (docs/servers.md), and the perceptions just after it still show the old posture.
const STILL: u64 = 5;
/// A placement shows when the torso is where it was placed and every joint within this of 0 (°).
const PLACED_JOINT_DEG: f64 = 5.0;
/// The most cycles a placement may take to show, and how many times it is sent.
const PLACEMENT_WAIT: u64 = 50;
/// SimSpark: how high above its standing height the robot hangs while its joints go to 0 (m),
/// the most cycles that may take (from lying bent: about 1.2 s at Kp 3), and how upright, at
/// what height, it must stand after it was put down (°, m).
const HANG: f64 = 0.2;
/// How close to 0 every joint is brought in the air (°).
const POSED_DEG: f64 = 0.5;
const POSE_WAIT: u64 = 100;
const PLACED_TILT_DEG: f64 = 5.0;
const PLACED_HEIGHT_M: f64 = 0.03;
const PLACEMENT_ATTEMPTS: u32 = 3;
/// Simulation time between two monitor frames on both servers (every second cycle), s.
const MONITOR_FRAME: f64 = 2.0 * CYCLE;
/// Where the ball waits when the metric is not a kick: this far to the robot's left at its
/// start (m).
const BALL_AWAY: f64 = 8.0;
/// SimSpark: the most cycles the robot is held after an episode while the monitor's frames of
/// it come in.
const CATCH_UP: u64 = 150;
/// Cycles before the first run, while the robot joins and the monitor learns the scene.
const JOIN: u64 = 10;

fn jitter(seed: u64) -> Jitter {
    // SplitMix64: two draws from the run's seed.
    let mut x = seed;
    let mut next = || {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
    let settle = SETTLE + next() % (SETTLE_JITTER + 1);
    Jitter { seed, yaw: (2.0 * unit - 1.0) * YAW_JITTER, settle }
}

/// One run's record and what it measured.
pub(super) struct RunResult {
    index: u32,
    jitter: Jitter,
    start: [f64; 3],
    episode: Episode,
    summary: Summary,
    outcome: Outcome,
    /// SimSpark: the game clock at the run's first perception (s), by which its monitor frames
    /// are timed; with it, any other monitor client's record of the run can be cut the same way.
    clock_start: Option<f64>,
    /// Every cycle's joint angles and commands, and the torso's ground truth (`mdlc compare`;
    /// only the angles without [`Plan::record`], and only on SimSpark, for the centre of mass).
    pub(super) track: Track,
    /// With [`Plan::record`]: every cycle's commands and the law that made them, to send again
    /// (`agent::Replay`).
    pub(super) commands: Vec<(Commands, Control)>,
}

impl RunResult {
    /// When the main behavior started, s since the run's start.
    pub(super) fn summary_main_start(&self) -> f64 {
        self.summary.main_start.unwrap_or(0.0)
    }

    /// Whether, when and how the robot fell, in words.
    pub(super) fn fell_line(&self) -> String {
        match self.outcome.fell {
            Some((t, how)) => format!("fell {} at {t:.2} s", how.name()),
            None => "did not fall".to_string(),
        }
    }

    /// The same as JSON: `{"how", "time_s"}` or null.
    pub(super) fn fell_json(&self) -> serde_json::Value {
        self.outcome.fell.map_or(serde_json::Value::Null, |(t, how)| serde_json::json!({ "time_s": t, "how": how.short() }))
    }
}

/// What every worker shares.
struct Plan<'a> {
    robot: &'a Robot,
    programs: &'a Programs,
    args: &'a Args,
    start: Start,
    duration: f64,
    from: f64,
    standing: f64,
    /// Each run sends these commands again instead of running the behavior (`mdlc compare`),
    /// the main behavior beginning at the given cycle.
    replay: Option<(&'a [(Commands, Control)], usize)>,
    /// Keep each run's whole track and commands (`mdlc compare`); eval's own runs keep only what
    /// they measure by.
    record: bool,
}

/// How a run starts: as `--start` says, else lying face down for a get-up, standing for the rest.
fn start_of(args: &Args) -> Start {
    args.start.unwrap_or(if args.metric == Metric::Getup { Start::FaceDown } else { Start::Stand })
}

/// The standing torso height eval places `robot` at, or why it has none.
fn standing_height(robot: &Robot) -> Result<f64, String> {
    robot.torso_height.ok_or_else(|| {
        format!("robot `{}` has no `torso_height`: eval places the robot standing at that height and judges falls by it; give it in the robot file", robot.name)
    })
}

/// One run of `programs` on `robot` (on the server `args` names, or a managed one of the
/// robot's), from eval's start for `args.seed`, its whole track and commands kept; or, with
/// `replay`, the commands of an earlier run sent again from the same start (`mdlc compare`, which
/// has checked the command line).
pub(super) fn once(robot: &Robot, programs: &Programs, args: &Args, replay: Option<(&[(Commands, Control)], usize)>) -> Result<RunResult, String> {
    let standing = standing_height(robot)?;
    let plan = Plan {
        robot,
        programs,
        args,
        start: start_of(args),
        duration: args.duration.unwrap_or(args.metric.default_duration()),
        from: args.from.unwrap_or(args.metric.default_stable_from()),
        standing,
        replay,
        record: true,
    };
    let next = AtomicU32::new(0);
    let (tx, rx) = mpsc::channel::<Result<RunResult, String>>();
    worker(&plan, &next, &tx)?;
    drop(tx);
    rx.into_iter().next().unwrap_or_else(|| Err("the run was interrupted".to_string()))
}

pub fn run(behaviors: &Behaviors, args: Args) -> i32 {
    let robot = &behaviors.main.robot;
    let protocol = robot.server.protocol;
    let start = start_of(&args);
    // Usage errors first, before any server starts.
    let usage = |m: String| {
        report(&m);
        exit::USAGE
    };
    if args.server.is_some() && args.jobs.is_some_and(|j| j > 1) {
        return usage("--jobs runs servers that mdlc starts: with --server there is one server, so one job".to_string());
    }
    if args.server.is_some() && args.monitor.is_none() {
        let port = if protocol == Protocol::Simspark { "3200" } else { "PORT" };
        return usage(format!("with --server, give the server's monitor port with --monitor HOST:{port}: it places the robot between runs, and its ground truth measures them (docs/eval.md)"));
    }
    let standing = match standing_height(robot) {
        Ok(h) => h,
        Err(e) => return usage(e),
    };
    if let Err(e) = args.options.check(robot) {
        return usage(e.to_string());
    }
    if let Err(e) = agent::fit_for_control(robot, args.options.control(robot)) {
        return usage(e.to_string());
    }
    if let Err(code) = behaviors.check_params() {
        return code;
    }
    let plot = match args.plot.as_deref().map(super::run::create_plot).transpose() {
        Ok(p) => p,
        Err(e) => return usage(e),
    };
    let programs = match behaviors.verified() {
        Ok(v) => v,
        Err(code) => return code,
    };
    let probe = programs.clone().engine(Config { repeat: None, ..Config::default() });
    if let Err(e) = behaviors.check_then(&probe, false) {
        return usage(e);
    }
    if let Err(e) = server::install_interrupt_handler() {
        return usage(e.to_string());
    }
    let kind = server::Kind::of(protocol);
    if args.server.is_none() && !super::run::installed(kind) {
        return exit::SERVER;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = if args.server.is_some() { 1 } else { args.jobs.unwrap_or(cores).clamp(1, args.runs as usize) };
    let plan = Plan {
        robot,
        programs: &programs,
        args: &args,
        start,
        duration: args.duration.unwrap_or(args.metric.default_duration()),
        from: args.from.unwrap_or(args.metric.default_stable_from()),
        standing,
        replay: None,
        record: false,
    };
    say(&format!(
        "eval: {} runs of {}, {} s each, on {} {}",
        args.runs,
        behaviors.main.name,
        plan.duration,
        if args.server.is_some() { "the server at".to_string() } else { format!("{jobs} {} server{}", kind.name(), if jobs == 1 { "" } else { "s" }) },
        args.server.as_deref().unwrap_or("that mdlc starts")
    ));

    let next = AtomicU32::new(0);
    let (tx, rx) = mpsc::channel::<Result<RunResult, String>>();
    let mut results: Vec<RunResult> = Vec::new();
    let mut failure: Option<String> = None;
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (plan, next) = (&plan, &next);
            scope.spawn(move || {
                if let Err(e) = worker(plan, next, &tx) {
                    let _ = tx.send(Err(e));
                }
            });
        }
        drop(tx);
        let mut progress = Progress::new(args.runs);
        for r in rx {
            match r {
                Ok(r) => {
                    progress.done(&r);
                    results.push(r);
                }
                Err(e) => {
                    failure.get_or_insert(e);
                    // The others stop at their next run.
                    next.store(args.runs, Ordering::SeqCst);
                }
            }
        }
        progress.clear();
    });
    if let Some(e) = failure {
        report(&e);
        return exit::SERVER;
    }
    if server::interrupted() {
        report("interrupted");
        return 130;
    }
    results.sort_by_key(|r| r.index);
    let text = match args.format {
        Format::Human => human(&behaviors.main.name, &plan, &results),
        Format::Json => format!("{}\n", json(&behaviors.main.name, &plan, &results)),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    if let Some((path, mut file)) = plot {
        let episodes: Vec<(&Episode, &Outcome)> = results.iter().map(|r| (&r.episode, &r.outcome)).collect();
        let title = format!("{}: {} ({}), {} runs", behaviors.main.name, args.metric.what(), args.metric.name(), results.len());
        let written = mdlc::plot::eval_svg(args.metric, &episodes, &title)
            .map_err(|e| format!("cannot draw `{path}`: {e}"))
            .and_then(|svg| file.write_all(svg.as_bytes()).map_err(|e| format!("cannot write `{path}`: {e}")));
        if let Err(e) = written {
            report(&e);
            return exit::USAGE;
        }
    }
    exit::OK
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

/// One server (started here, or the one given), one agent and one monitor, running runs until
/// none are left.
fn worker(plan: &Plan, next: &AtomicU32, tx: &mpsc::Sender<Result<RunResult, String>>) -> Result<(), String> {
    let args = plan.args;
    let mut managed = None;
    let mut scratch = None;
    let (agent_addr, monitor_addr) = match &args.server {
        Some(spec) => {
            let a = super::run::resolve(spec)?;
            let m = super::run::resolve(args.monitor.as_deref().unwrap_or_default())?;
            (a, m)
        }
        None => {
            let pacing = if args.realtime { Pacing::RealTime } else { Pacing::Fast };
            let kind = server::Kind::of(plan.robot.server.protocol);
            let s = ManagedServer::start(&ServerOptions { kind, pacing, ..ServerOptions::default() }).map_err(|e| e.to_string())?;
            let addrs = (s.agent_addr(), s.monitor_addr());
            managed = Some(s);
            addrs
        }
    };
    let robot = super::on_server(plan.robot, managed.as_ref(), &mut scratch)?;
    let result = runs(plan, &robot, agent_addr, monitor_addr, next, tx);
    if let Some(s) = managed.as_mut() {
        let died = s.check_running().err();
        let _ = s.stop();
        if let (Err(e), Some(d)) = (&result, died) {
            return Err(format!("{e}\n{d}"));
        }
    }
    drop(scratch);
    result
}

fn connect(addr: SocketAddr) -> Result<TcpStream, String> {
    TcpStream::connect_timeout(&addr, Duration::from_secs(5)).map_err(|e| format!("cannot connect to the server at {addr}: {e}"))
}

fn gone(e: RunError) -> String {
    e.to_string()
}

fn runs(
    plan: &Plan,
    robot: &Robot,
    agent_addr: SocketAddr,
    monitor_addr: SocketAddr,
    next: &AtomicU32,
    tx: &mpsc::Sender<Result<RunResult, String>>,
) -> Result<(), String> {
    let args = plan.args;
    let protocol = robot.server.protocol;
    let mut session = Session::connect(connect(agent_addr)?, robot, &args.options).map_err(gone)?;
    // Every frame of a run, with the placement before it (SimSpark's truth is read afterwards).
    let history = ((plan.duration + 20.0) / MONITOR_FRAME) as usize;
    let monitor = MonitorClient::connect(monitor_addr, protocol, &MonitorOptions { history, ..MonitorOptions::default() })
        .map_err(|e| format!("cannot use the monitor port at {monitor_addr}: {e}"))?;
    // Join, and learn which side the team plays on.
    let mut side = None;
    session.hold(JOIN, JOIN, &mut |p| side = side.or(p.side)).map_err(gone)?;
    let me = RobotId { side: side.unwrap_or(Side::Left), unum: args.options.unum };
    if protocol == Protocol::Simspark {
        // Before kick-off SimSpark's referee moves a player that enters the other half back
        // into its own, and keeps the ball at the centre (simspark.md §8.3); in PlayOn it moves
        // nobody who keeps the rules, and the ball can be placed.
        monitor.play_on().map_err(|e| format!("cannot set the play mode: {e}"))?;
        let mut on = false;
        for _ in 0..CATCH_UP {
            session.hold(1, 0, &mut |p| on = p.play_mode == Some(PlayMode::PlayOn)).map_err(gone)?;
            if on {
                break;
            }
        }
        if !on {
            return Err(format!("the server did not take play mode PlayOn within {CATCH_UP} cycles"));
        }
        // Let the clock run a little, so that setting it back to 0 shows (`reset_clock`).
        session.hold(STILL, 0, &mut |_| {}).map_err(gone)?;
    }
    // The MJCF model is read once for all of this worker's runs.
    let mut body = eval::Body::of(robot);
    loop {
        let index = next.fetch_add(1, Ordering::SeqCst);
        if index >= args.runs || server::interrupted() {
            return Ok(());
        }
        let r = one_run(plan, robot, &mut session, &monitor, me, &mut body, index)?;
        if tx.send(Ok(r)).is_err() {
            return Ok(());
        }
    }
}

/// rcssservermj: places the robot for a run (standing, or lying as the plan starts), and the
/// ball ([`place_ball`]).
fn place(plan: &Plan, monitor: &MonitorClient, me: RobotId, yaw: f64) -> Result<(), String> {
    let args = plan.args;
    match plan.start {
        Start::Stand => monitor.place_robot(me, [args.at[0], args.at[1], plan.standing + 0.002], yaw),
        lying => {
            // Turned by the yaw, then pitched 90° about the torso's left axis: forward down
            // (face down) or up (face up). The torso is 0.1 m thick at most: placed 0.15 m up.
            let pitch: f64 = if lying == Start::FaceDown { 90.0 } else { -90.0 };
            let (h, p) = (yaw.to_radians() / 2.0, pitch.to_radians() / 2.0);
            let yaw_q = [h.cos(), 0.0, 0.0, h.sin()];
            let pitch_q = [p.cos(), 0.0, p.sin(), 0.0];
            // rcssservermj's models are built x forward, y left (rcssservermj.md §13.2).
            monitor.place_robot_3d(me, [args.at[0], args.at[1], 0.15], quat_mul(yaw_q, pitch_q))
        }
    }
    .map_err(|e| format!("cannot place the robot: {e}"))?;
    place_ball(plan, monitor, yaw)
}

/// Places the ball, resting on the ground (SimSpark's has a radius of 0.042 m, rcssservermj's
/// 0.11 m): at the foot for a kick, otherwise out of the way (it starts at the centre, and a walk
/// from the default start would trip over it), 8 m to the left of the start.
fn place_ball(plan: &Plan, monitor: &MonitorClient, yaw: f64) -> Result<(), String> {
    let args = plan.args;
    let z = if plan.robot.server.protocol == Protocol::Simspark { 0.042 } else { 0.11 };
    let (s, c) = yaw.to_radians().sin_cos();
    let [f, l] = if matches!(args.metric, Metric::Kick | Metric::Fitness) { args.ball } else { [0.0, BALL_AWAY] };
    let ball = [args.at[0] + c * f - s * l, args.at[1] + s * f + c * l, z];
    monitor.place_ball(ball, Some([0.0; 3])).map_err(|e| format!("cannot place the ball: {e}"))
}

/// Whether a placement at `at` shows in the agent's perceptions within [`PLACEMENT_WAIT`] cycles:
/// rcssservermj resets every joint to 0 where it places the robot, and the perception that shows
/// it has them within a degree or two (measured: up to 1.6°), sagging after.
fn placement_shows(session: &mut Session, at: [f64; 3]) -> Result<bool, String> {
    for _ in 0..PLACEMENT_WAIT {
        let mut shown = false;
        session
            .hold(1, 1, &mut |p| shown = p.pos.is_some_and(|pos| near(pos, at)) && p.joints.iter().all(|j| j.angle.is_some_and(|a| a.abs() < PLACED_JOINT_DEG)))
            .map_err(gone)?;
        if shown {
            return Ok(true);
        }
    }
    Ok(false)
}

/// SimSpark: places the robot standing in the zero pose at the start, and the ball, then lets
/// it stand `settle` cycles, and checks from the monitor's ground truth that it stands there.
///
/// SimSpark's `move` turns the whole robot rigidly so that its torso is upright where it is
/// put, and keeps every joint's angle (simspark.md §8.3): a robot placed straight from the end
/// of the last run, bent or lying, would stand on folded legs or fall at once. So the robot is
/// first held in the air above the start (moved there again every cycle, which also stops it)
/// while the agent drives its joints to 0, then put down upright at its standing height. The
/// game clock is set back to 0 on the way, so that the half never ends (300 s).
fn place_on_simspark(plan: &Plan, session: &mut Session, monitor: &MonitorClient, me: RobotId, yaw: f64, settle: u64) -> Result<(), String> {
    let args = plan.args;
    let zero = vec![0.0; plan.robot.joints.len()];
    let [x, y] = [args.at[0], args.at[1]];
    let placing = |e| format!("cannot place the robot: {e}");
    for _ in 0..PLACEMENT_ATTEMPTS {
        reset_clock(session, monitor)?;
        let mut error = None;
        let posed = session
            .pose(&zero, POSE_WAIT, POSED_DEG, &mut |_| {
                if let Err(e) = monitor.place_robot(me, [x, y, plan.standing + HANG], yaw) {
                    error.get_or_insert(e);
                }
            })
            .map_err(gone)?;
        if let Some(e) = error {
            return Err(placing(e));
        }
        if !posed {
            continue;
        }
        // At its standing height exactly: 1 mm higher or lower, more of the walks that follow
        // curve (measured, docs/eval.md).
        monitor.place_robot(me, [x, y, plan.standing], yaw).map_err(placing)?;
        place_ball(plan, monitor, yaw)?;
        if plan.start != Start::Stand {
            if lay_down(plan, session, monitor, me)? {
                return Ok(());
            }
            continue;
        }
        // Held in the zero pose by the P law: SimSpark's motors at zero velocity alone (`hold`)
        // let more of the walks that follow curve (measured: 3 of 10 runs curved more than 15°/s,
        // against none).
        session.pose(&zero, STILL + settle, 0.0, &mut |_| {}).map_err(gone)?;
        let stands = when_seen(session, monitor, &zero, |s| {
            s.robot(me.side, me.unum)
                .is_some_and(|r| near(r.pos, args.at) && r.tilt_deg() <= PLACED_TILT_DEG && (r.pos[2] - plan.standing).abs() <= PLACED_HEIGHT_M)
        })?;
        if stands {
            return Ok(());
        }
    }
    Err(format!("the robot did not stand where it was placed, {PLACEMENT_ATTEMPTS} times (the monitor's ground truth)"))
}

/// The NAO's joint angles (degrees, by name) that tip it over from standing in the zero pose:
/// forward, hips flexed over toes lifted (face down); backward, knees folded under a hip
/// stretched back over toes pressed down (face up). Joints not named go to 0. Lying, the arms
/// lie along the body (shoulder pitch −90°; in the zero pose they point forward, and lying face
/// down on them props the torso 0.18 m up, measured), every other joint at 0.
const LYING: [(&str, f64); 2] = [("LShoulder1", -90.0), ("RShoulder1", -90.0)];
const FALL_FORWARD: [(&str, f64); 4] = [("LThigh2", 90.0), ("RThigh2", 90.0), ("LAnkle1", 30.0), ("RAnkle1", 30.0)];
const FALL_BACKWARD: [(&str, f64); 6] = [("LThigh2", -25.0), ("RThigh2", -25.0), ("LKnee", -120.0), ("RKnee", -120.0), ("LAnkle1", -45.0), ("RAnkle1", -45.0)];
/// The most cycles a fall may take, and how the torso lies: tilted this much at least, its
/// forward axis this far below (face down) or above (face up) the horizontal (° , share).
const FALL_WAIT: u64 = 100;
const LYING_TILT_DEG: f64 = 60.0;
const LYING_FORWARD_Z: f64 = 0.5;

/// SimSpark: from standing at the start, lays the robot down as the plan starts, by a fall
/// (no trainer command turns it over: `move` sets it upright, `pos` keeps its orientation), in
/// the lying posture afterwards, and puts it back at the start, lying. True when the monitor's
/// ground truth shows it lying there as asked.
fn lay_down(plan: &Plan, session: &mut Session, monitor: &MonitorClient, me: RobotId) -> Result<bool, String> {
    let face_down = plan.start == Start::FaceDown;
    let robot = plan.robot;
    let posture = |angles: &[(&str, f64)]| {
        let mut pose = vec![0.0; robot.joints.len()];
        for (name, angle) in angles {
            let Some(j) = robot.joint_by_name(name) else {
                return Err(format!("robot `{}` has no joint `{name}`: eval on SimSpark lays only a NAO down (docs/eval.md)", robot.name));
            };
            pose[j.id as usize] = *angle;
        }
        Ok(pose)
    };
    let pose = posture(if face_down { &FALL_FORWARD } else { &FALL_BACKWARD })?;
    let rest = posture(&LYING)?;
    let lying = |s: &Scene| {
        s.robot(me.side, me.unum)
            .filter(|r| r.tilt_deg() >= LYING_TILT_DEG && if face_down { r.forward[2] <= -LYING_FORWARD_Z } else { r.forward[2] >= LYING_FORWARD_Z })
            .map(|r| r.pos)
    };
    let mut fell = false;
    for _ in 0..FALL_WAIT {
        session.pose(&pose, 1, 0.0, &mut |_| {}).map_err(gone)?;
        // The latest frames may be a burst behind: the fall is checked again below.
        if monitor.with_scene(lying).map_err(|e| format!("the monitor port failed: {e}"))?.is_some() {
            fell = true;
            break;
        }
    }
    if !fell {
        return Ok(false);
    }
    session.pose(&rest, POSE_WAIT, PLACED_JOINT_DEG / 2.0, &mut |_| {}).map_err(gone)?;
    let Some(at) = when_seen(session, monitor, &rest, lying)? else { return Ok(false) };
    let args = plan.args;
    monitor.place_robot_pos(me, [args.at[0], args.at[1], at[2] + 0.02]).map_err(|e| format!("cannot place the robot: {e}"))?;
    session.pose(&rest, STILL + SETTLE, 0.0, &mut |_| {}).map_err(gone)?;
    Ok(when_seen(session, monitor, &rest, lying)?.is_some_and(|pos| near(pos, args.at)))
}

/// SimSpark: sets the game clock back to 0 and waits until the agent's perceptions show it:
/// SimSpark applies a trainer command a cycle or two after it came (measured: the second
/// perception after the command showed the clock set back), and a clock set back during a run
/// would cut it in two.
fn reset_clock(session: &mut Session, monitor: &MonitorClient) -> Result<(), String> {
    monitor.set_game_time(0.0).map_err(|e| format!("cannot set the game clock: {e}"))?;
    // The clock runs (PlayOn), so the reset shows as the first reading below the one before.
    let mut last: Option<f64> = None;
    for _ in 0..CATCH_UP {
        let mut shown = false;
        session
            .hold(1, 0, &mut |p| {
                shown = p.game_time.zip(last).is_some_and(|(t, before)| t < before - 1e-9);
                last = p.game_time.or(last);
            })
            .map_err(gone)?;
        if shown {
            return Ok(());
        }
    }
    Err(format!("the server did not set its game clock back within {CATCH_UP} cycles"))
}

/// SimSpark: `f` of the monitor's scene once its frames have caught up with the agent's game
/// clock as it is now (they come in bursts, up to about 0.6 s of simulation behind), the robot
/// held in `pose` meanwhile.
fn when_seen<T>(session: &mut Session, monitor: &MonitorClient, pose: &[f64], f: impl Fn(&Scene) -> T) -> Result<T, String> {
    let mut target = None;
    for _ in 0..CATCH_UP {
        session.pose(pose, 1, 0.0, &mut |p| target = target.or(p.game_time)).map_err(gone)?;
        let seen = monitor.with_scene(|s| s.play_time.zip(target).is_some_and(|(shown, target)| shown >= target - 1e-6).then(|| f(s)));
        if let Some(v) = seen.map_err(|e| format!("the monitor port failed: {e}"))? {
            return Ok(v);
        }
    }
    Err(format!("the monitor's frames did not reach the agent's game time {target:?} within {CATCH_UP} cycles"))
}

/// One run; `body` is the robot's kinematic model for the centre of mass, if it has one.
fn one_run(
    plan: &Plan,
    robot: &Robot,
    session: &mut Session,
    monitor: &MonitorClient,
    me: RobotId,
    body: &mut Option<eval::Body>,
    index: u32,
) -> Result<RunResult, String> {
    let args = plan.args;
    let protocol = robot.server.protocol;
    let jitter = jitter(args.seed.wrapping_add(u64::from(index)));
    let yaw = args.at[2] + jitter.yaw;
    let start = [args.at[0], args.at[1], yaw];
    // On rcssservermj settling counts from when the placement shows in the agent's own pose,
    // not from when it was sent (the monitor's command takes 1–4 cycles, with the load on the
    // machine), so that a run's start is its seed's; a placement that does not show (the robot
    // fell again before a perception showed it, on a loaded machine) is sent again. SimSpark's
    // agent has no pose to see it by; there the settling counts from the command.
    if protocol == Protocol::Simspark {
        place_on_simspark(plan, session, monitor, me, yaw, jitter.settle)?;
    } else {
        let mut attempts = 0;
        loop {
            place(plan, monitor, me, yaw)?;
            if placement_shows(session, args.at)? {
                break;
            }
            attempts += 1;
            if attempts == PLACEMENT_ATTEMPTS {
                return Err(format!("the robot's placement did not show within {PLACEMENT_WAIT} cycles, {PLACEMENT_ATTEMPTS} times"));
            }
        }
        session.hold(STILL + jitter.settle, STILL, &mut |_| {}).map_err(gone)?;
    }

    let config = Config { duration: Some(plan.duration), start: agent::start_for(protocol), ..Config::default() };
    let mut driver: Box<dyn Drive> = match plan.replay {
        Some((commands, main_from)) => Box::new(Replay::new(commands.to_vec(), main_from)),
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
    let frames_before = monitor.frames().map_err(|e| format!("the monitor port failed: {e}"))?;
    let summary = session
        .episode(driver.as_mut(), Some(plan.duration), &server::interrupted, &mut |c| {
            if keep_angles {
                track.angles.push(c.sensors.joints.clone());
            }
            if plan.record {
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
        })
        .map_err(gone)?;
    if let Some(e) = monitor_error {
        return Err(format!("the monitor port failed: {e}"));
    }
    let mut refused = None;
    if protocol == Protocol::Simspark {
        let Some(clock_start) = clock_start else {
            return Err("SimSpark's perceptions carry no game time (GS t): the monitor's frames cannot be timed".to_string());
        };
        let end = samples.last().map_or(0.0, |s| s.t);
        let truth = simspark_truth(session, monitor, robot, me, frames_before, (clock_start, end))?;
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
    let episode = Episode { samples, main_start: summary.main_start.unwrap_or(0.0), forward: robot.torso_forward, standing_height: plan.standing };
    let mut outcome = eval::measure(args.metric, &episode, plan.from);
    if let (None, Some(why)) = (&outcome.refused, refused) {
        outcome = Outcome { refused: Some(why), ..Outcome::default() };
    }
    Ok(RunResult { index, jitter, start, episode, summary, outcome, clock_start, track, commands })
}

/// Collects [`eval::Truth`] for the episode that began at game time `clock.0` and lasted `clock.1`
/// s: SimSpark sends its monitor frames in bursts (about 0.6 s of simulation at once when it
/// runs as fast as it goes), so the robot is held still until the frames up to the episode's
/// end have come, then they are taken from the monitor's history (those read after
/// `frames_before`; the game clock was set back to 0 for this run, so earlier runs' frames
/// could have the same times).
fn simspark_truth(
    session: &mut Session,
    monitor: &MonitorClient,
    robot: &Robot,
    me: RobotId,
    frames_before: u64,
    clock: (f64, f64),
) -> Result<eval::Truth, String> {
    let (start, duration) = clock;
    if !frames_reach(session, monitor, start + duration)? {
        return Err(format!("the monitor's frames did not reach the episode's end within {CATCH_UP} cycles after it"));
    }
    let history = monitor.history().map_err(|e| format!("the monitor port failed: {e}"))?;
    let after = history.iter().position(|f| f.frame >= frames_before).unwrap_or(history.len());
    Ok(eval::Truth::of(&history[after..], me, robot.torso_forward, start, duration))
}

/// SimSpark: holds the robot still until the monitor's frames (which come in bursts) have
/// reached game time `until`, for at most [`CATCH_UP`] cycles; whether they did.
pub(super) fn frames_reach(session: &mut Session, monitor: &MonitorClient, until: f64) -> Result<bool, String> {
    let failed = |e| format!("the monitor port failed: {e}");
    let reached = || monitor.with_scene(|s| s.play_time.is_some_and(|t| t >= until - 1e-6)).map_err(failed);
    for _ in 0..CATCH_UP {
        if reached()? {
            return Ok(true);
        }
        session.hold(1, 0, &mut |_| {}).map_err(gone)?;
    }
    reached()
}

/// Whether a torso at `pos` stands where `at` (x, y, yaw) places it: within 5 cm.
fn near(pos: [f64; 3], at: [f64; 3]) -> bool {
    (pos[0] - at[0]).hypot(pos[1] - at[1]) < 0.05
}

/// The Hamilton product a·b (w, x, y, z).
fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]
}

/// The progress line on a terminal's standard error.
struct Progress {
    on: bool,
    total: u32,
    done: u32,
    falls: u32,
}

impl Progress {
    fn new(total: u32) -> Progress {
        use std::io::IsTerminal;
        Progress { on: std::io::stderr().is_terminal(), total, done: 0, falls: 0 }
    }

    fn done(&mut self, r: &RunResult) {
        self.done += 1;
        self.falls += u32::from(r.outcome.fell.is_some());
        if self.on {
            let _ = write!(std::io::stderr(), "\r\x1b[Keval: {}/{} runs done, {} fell", self.done, self.total, self.falls);
        }
    }

    fn clear(&self) {
        if self.on {
            let _ = write!(std::io::stderr(), "\r\x1b[K");
        }
    }
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{:.*}", digits, if v.abs() < 0.5 * 10f64.powi(-(digits as i32)) { 0.0 } else { v }))
}

fn digits(metric: Metric) -> usize {
    match metric {
        Metric::Walk | Metric::Side => 3,
        Metric::Turn => 1,
        Metric::Kick | Metric::Catch | Metric::Getup => 2,
        Metric::Fitness => 3,
    }
}

fn values(results: &[RunResult]) -> Vec<f64> {
    results.iter().filter_map(|r| r.outcome.value).collect()
}

fn human(name: &str, plan: &Plan, results: &[RunResult]) -> String {
    let metric = plan.args.metric;
    let d = digits(metric);
    let mut out = format!(
        "eval {name} on `{}` ({}): {} ({}, {}), {} runs of {} s from `{}`",
        plan.robot.name,
        plan.robot.server.protocol.name(),
        metric.name(),
        metric.what(),
        metric.unit(),
        results.len(),
        plan.duration,
        plan.start.name()
    );
    if matches!(metric, Metric::Walk | Metric::Side | Metric::Turn) {
        out.push_str(&format!(", measured from {} s into the behavior", plan.from));
    }
    out.push('\n');
    out.push_str(" run        seed     x      y    yaw°    value  forward  lateral  drift°/s  osc°/s  fell\n");
    for r in results {
        let fell = match r.outcome.fell {
            Some((t, how)) => format!("{} at {t:.2} s", how.name()),
            None => "-".to_string(),
        };
        out.push_str(&format!(
            "{:>4} {:>11} {:>5.2} {:>6.2} {:>7.2} {:>8} {:>8} {:>8} {:>9} {:>7}  {fell}\n",
            r.index + 1,
            r.jitter.seed,
            r.start[0],
            r.start[1],
            r.start[2],
            fmt_opt(r.outcome.value, d),
            fmt_opt(r.outcome.forward, 3),
            fmt_opt(r.outcome.lateral, 3),
            fmt_opt(r.outcome.drift, 1),
            fmt_opt(r.outcome.oscillation, 1),
        ));
        if let Some(n) = &r.outcome.note {
            out.push_str(&format!("      note: {n}\n"));
        }
        if let Some(n) = &r.outcome.refused {
            out.push_str(&format!("      refused, not measured: {n}\n"));
        }
    }
    let falls = results.iter().filter(|r| r.outcome.fell.is_some()).count();
    let v = values(results);
    match eval::mean_sd(&v) {
        Some((m, sd)) => out.push_str(&format!(
            "{}: {} ± {} {} (mean ± sd of {} run{}), falls {falls} of {}\n",
            metric.what(),
            fmt_opt(Some(m), d),
            fmt_opt(Some(sd), d),
            metric.unit(),
            v.len(),
            if v.len() == 1 { "" } else { "s" },
            results.len()
        )),
        None => out.push_str(&format!("{}: no run gave a value, falls {falls} of {}\n", metric.what(), results.len())),
    }
    if let Some((m, sd)) = eval::mean_sd(&results.iter().filter_map(|r| r.outcome.oscillation).collect::<Vec<_>>()) {
        out.push_str(&format!("torso average oscillation: {m:.1} ± {sd:.1} deg/s (eq. B.2)\n"));
    }
    let refused = results.iter().filter(|r| r.outcome.refused.is_some()).count();
    if refused > 0 {
        out.push_str(&format!(
            "refused: {refused} of {} runs, in which the server moved the robot or the ball by itself (not in the figures above)\n",
            results.len()
        ));
    }
    let missed: u64 = results.iter().map(|r| r.summary.missed).sum();
    if missed > 0 {
        out.push_str(&format!("cycles missed: {missed} over all runs (the server stepped without the agent)\n"));
    }
    out
}

fn json(name: &str, plan: &Plan, results: &[RunResult]) -> serde_json::Value {
    let metric = plan.args.metric;
    let v = values(results);
    let stats = eval::mean_sd(&v);
    let details: Vec<serde_json::Value> = results
        .iter()
        .map(|r| {
            let o = &r.outcome;
            serde_json::json!({
                "run": r.index + 1,
                "seed": r.jitter.seed,
                "start": { "x": r.start[0], "y": r.start[1], "yaw_deg": r.start[2], "pose": plan.start.name(), "settle_s": r.jitter.settle as f64 * CYCLE },
                "value": o.value,
                "note": o.note,
                "refused": o.refused,
                "window_s": [o.window.0, o.window.1],
                "forward_m_s": o.forward,
                "lateral_m_s": o.lateral,
                "drift_deg_s": o.drift,
                "oscillation_deg_s": o.oscillation,
                "fell": o.fell.map(|(t, how)| serde_json::json!({ "time_s": t, "how": how.short() })),
                "torso_height_m": r.summary.height.map(|(lo, hi)| serde_json::json!({ "min": lo, "max": hi })),
                "main_start_s": r.episode.main_start,
                "game_time_s": r.clock_start,
                "cycles": r.summary.cycles,
                "missed": r.summary.missed,
            })
        })
        .collect();
    serde_json::json!({
        "file": name,
        "robot": plan.robot.name,
        "protocol": plan.robot.server.protocol.name(),
        "metric": metric.name(),
        "unit": metric.unit(),
        "runs": results.len(),
        "duration_s": plan.duration,
        "from_s": plan.from,
        "mean": stats.map(|s| s.0),
        "sd": stats.map(|s| s.1),
        "falls": results.iter().filter(|r| r.outcome.fell.is_some()).count(),
        "refused": results.iter().filter(|r| r.outcome.refused.is_some()).count(),
        "values": v,
        "details": details,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runs_jitter_is_its_seeds_and_within_bounds() {
        let a = jitter(7);
        assert_eq!(a, jitter(7));
        assert_ne!(a, jitter(8));
        for seed in 0..1000 {
            let j = jitter(seed);
            assert!(j.yaw.abs() <= YAW_JITTER && (SETTLE..=SETTLE + SETTLE_JITTER).contains(&j.settle), "{j:?}");
        }
    }

    #[test]
    fn lying_is_the_torso_pitched_about_its_left_axis() {
        // Face down, facing +x: the torso's forward axis (x) points down.
        let p = std::f64::consts::FRAC_PI_4;
        let q = quat_mul([1.0, 0.0, 0.0, 0.0], [p.cos(), 0.0, p.sin(), 0.0]);
        let f = mdlc::metrics::rotate(q, [1.0, 0.0, 0.0]);
        assert!((f[2] + 1.0).abs() < 1e-12, "{f:?}");
    }
}
