//! `mdlc eval`: a behavior run N times from a defined start, measured from ground truth
//! (`mdlc::eval`), on managed rcssservermj servers in parallel or on a server you run.
//!
//! Each worker owns one server, one agent connection and one monitor connection for all its
//! runs (a join or leave disturbs the server, rcssservermj.md §5.3). A run: the monitor places
//! the robot (and the ball), the agent holds still while the placement shows and then stands in
//! the zero pose for a moment, the behavior runs as an episode, and the measures are taken from
//! what was recorded.

use super::{exit, report, say, Source};
use mdlc::agent::{self, RunError, Session, Summary};
use mdlc::bc::Verified;
use mdlc::eval::{self, Episode, Metric, Outcome, Pose, Sample};
use mdlc::net::monitor::{MonitorClient, MonitorOptions};
use mdlc::net::perception::Side;
use mdlc::net::trainer::RobotId;
use mdlc::robot::{Protocol, Robot};
use mdlc::server::{self, ManagedServer, Pacing, ServerOptions};
use mdlc::vm::{Config, Engine, CYCLE};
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
    /// Lying on its front (rcssservermj only).
    FaceDown,
    /// Lying on its back (rcssservermj only).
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
const PLACEMENT_ATTEMPTS: u32 = 3;
/// Simulation time between two monitor frames on both servers (every second cycle), s.
const MONITOR_FRAME: f64 = 2.0 * CYCLE;
/// Where the ball waits when the metric is not a kick: this far to the robot's left at its
/// start (m).
const BALL_AWAY: f64 = 8.0;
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
struct RunResult {
    index: u32,
    jitter: Jitter,
    start: [f64; 3],
    episode: Episode,
    summary: Summary,
    outcome: Outcome,
}

/// What every worker shares.
struct Plan<'a> {
    robot: &'a Robot,
    main: &'a Verified,
    prep: Option<&'a Verified>,
    args: &'a Args,
    start: Start,
    duration: f64,
    from: f64,
    standing: f64,
}

pub fn run(source: &Source, prep: Option<&Source>, args: Args) -> i32 {
    let robot = &source.robot;
    let protocol = robot.server.protocol;
    let start = args.start.unwrap_or(if args.metric == Metric::Getup { Start::FaceDown } else { Start::Stand });
    // Usage errors first, before any server starts.
    let usage = |m: String| {
        report(&m);
        exit::USAGE
    };
    if protocol == Protocol::Simspark && (args.server.is_none() || args.monitor.is_none()) {
        return usage(format!(
            "robot `{}` on SimSpark: give the server you run with --server HOST:3100 and its monitor port with --monitor HOST:3200 (placement and ground truth come from it; docs/eval.md)",
            robot.name
        ));
    }
    if protocol == Protocol::Simspark && start != Start::Stand {
        let why = if args.start.is_some() { format!("--start {}", start.name()) } else { format!("--metric getup starts the robot lying ({})", start.name()) };
        return usage(format!("{why}: SimSpark's monitor cannot place a robot lying; give --start stand and a --prep behavior that falls (docs/eval.md)"));
    }
    if args.server.is_some() && args.jobs.is_some_and(|j| j > 1) {
        return usage("--jobs runs servers that mdlc starts: with --server there is one server, so one job".to_string());
    }
    if args.server.is_some() && protocol == Protocol::Rcssmj && args.monitor.is_none() {
        return usage("with --server, give the server's monitor port with --monitor HOST:PORT: it places the robot between runs (docs/eval.md)".to_string());
    }
    let Some(standing) = robot.torso_height else {
        return usage(format!(
            "robot `{}` has no `torso_height`: eval places the robot standing at that height and judges falls by it; give it in the robot file",
            robot.name
        ));
    };
    if let Err(e) = args.options.check(robot) {
        return usage(e.to_string());
    }
    if let Err(e) = agent::fit_for_control(robot, args.options.control(robot)) {
        return usage(e.to_string());
    }
    let sources: Vec<&Source> = std::iter::once(source).chain(prep).collect();
    if let Err(code) = super::check_params(&sources) {
        return code;
    }
    let plot = match args.plot.as_deref().map(super::run::create_plot).transpose() {
        Ok(p) => p,
        Err(e) => return usage(e),
    };
    let (main, prep) = match super::verified(source, prep) {
        Ok(v) => v,
        Err(code) => return code,
    };
    if let Err(e) = server::install_interrupt_handler() {
        return usage(e.to_string());
    }
    if args.server.is_none() {
        if let Err(e @ server::ServerError::NotInstalled { .. }) = server::locate_executable() {
            if !super::run::set_up_python(&e) {
                return exit::SERVER;
            }
        }
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = if args.server.is_some() { 1 } else { args.jobs.unwrap_or(cores).clamp(1, args.runs as usize) };
    let plan = Plan {
        robot,
        main: &main,
        prep: prep.as_ref(),
        args: &args,
        start,
        duration: args.duration.unwrap_or(args.metric.default_duration()),
        from: args.from.unwrap_or(args.metric.default_stable_from()),
        standing,
    };
    say(&format!(
        "eval: {} runs of {}, {} s each, on {} {}",
        args.runs,
        source.name,
        plan.duration,
        if args.server.is_some() { "the server at".to_string() } else { format!("{jobs} rcssservermj server{}", if jobs == 1 { "" } else { "s" }) },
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
        Format::Human => human(&source.name, &plan, &results),
        Format::Json => format!("{}\n", json(&source.name, &plan, &results)),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    if let Some((path, mut file)) = plot {
        let episodes: Vec<(&Episode, &Outcome)> = results.iter().map(|r| (&r.episode, &r.outcome)).collect();
        let title = format!("{}: {} ({}), {} runs", source.name, args.metric.what(), args.metric.name(), results.len());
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
            let s = ManagedServer::start(&ServerOptions { pacing, ..ServerOptions::default() }).map_err(|e| e.to_string())?;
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
    let monitor = MonitorClient::connect(monitor_addr, protocol, &MonitorOptions::default())
        .map_err(|e| format!("cannot use the monitor port at {monitor_addr}: {e}"))?;
    // Join, and learn which side the team plays on.
    let mut side = None;
    session.hold(JOIN, JOIN, &mut |p| side = side.or(p.side)).map_err(gone)?;
    let me = RobotId { side: side.unwrap_or(Side::Left), unum: args.options.unum };
    if protocol == Protocol::Simspark && args.metric == Metric::Kick {
        // SimSpark keeps the ball at the centre before kick-off (simspark.md §8.3).
        monitor.kick_off(me.side).map_err(|e| e.to_string())?;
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

/// Places the robot for a run (standing, or lying as the plan starts), and the ball: at the foot
/// for a kick, otherwise out of the way (it starts at the centre, and a walk from the default
/// start would trip over it), 8 m to the left of the start.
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
    let mut attempts = 0;
    loop {
        place(plan, monitor, me, yaw)?;
        if protocol != Protocol::Rcssmj || placement_shows(session, args.at)? {
            break;
        }
        attempts += 1;
        if attempts == PLACEMENT_ATTEMPTS {
            return Err(format!("the robot's placement did not show within {PLACEMENT_WAIT} cycles, {PLACEMENT_ATTEMPTS} times"));
        }
    }
    session.hold(STILL + jitter.settle, STILL, &mut |_| {}).map_err(gone)?;

    let config = Config { duration: Some(plan.duration), start: agent::start_for(protocol), ..Config::default() };
    let mut engine = Engine::new(plan.main.clone(), plan.prep.cloned(), config);
    let mut samples: Vec<Sample> = Vec::with_capacity((plan.duration / CYCLE) as usize + 2);
    let mut monitor_error = None;
    let mut first_frame = None;
    let summary = session
        .episode(&mut engine, Some(plan.duration), &server::interrupted, &mut |c| {
            let seen = monitor.with_scene(|s| (s.ball, s.frames, s.robot(me.side, me.unum).map(|r| (r.pos, r.forward, r.left, r.up))));
            let (ball, frames, truth) = match seen {
                Ok(x) => x,
                Err(e) => {
                    monitor_error.get_or_insert(e);
                    (None, 0, None)
                }
            };
            let (torso, torso_t) = match (c.perception.pos, c.perception.quat) {
                (Some(pos), Some(quat)) => (Some(Pose { pos, quat }), None),
                _ => {
                    let first = *first_frame.get_or_insert(frames);
                    let t = frames.saturating_sub(first) as f64 * MONITOR_FRAME;
                    (truth.map(|(pos, f, l, u)| Pose { pos, quat: eval::quat_from_axes(f, l, u, robot.torso_forward) }), Some(t))
                }
            };
            let com = body.as_mut().zip(torso).and_then(|(b, p)| b.com(&c.sensors.joints, &p));
            samples.push(Sample { t: c.time, torso, com, gyro: c.perception.gyro, ball, torso_t });
        })
        .map_err(gone)?;
    if let Some(e) = monitor_error {
        return Err(format!("the monitor port failed: {e}"));
    }
    let episode = Episode { samples, main_start: summary.main_start.unwrap_or(0.0), forward: robot.torso_forward, standing_height: plan.standing };
    let outcome = eval::measure(args.metric, &episode, plan.from);
    Ok(RunResult { index, jitter, start, episode, summary, outcome })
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
                "window_s": [o.window.0, o.window.1],
                "forward_m_s": o.forward,
                "lateral_m_s": o.lateral,
                "drift_deg_s": o.drift,
                "oscillation_deg_s": o.oscillation,
                "fell": o.fell.map(|(t, how)| serde_json::json!({ "time_s": t, "how": how.short() })),
                "torso_height_m": r.summary.height.map(|(lo, hi)| serde_json::json!({ "min": lo, "max": hi })),
                "main_start_s": r.episode.main_start,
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
