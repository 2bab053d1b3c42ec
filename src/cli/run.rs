//! `mdlc run`: a behavior against a simulation server, on a managed local rcssservermj by default.

use super::{report, say, Behaviors, Error, Format};
use mdlc::agent::{self, Cycle, Summary};
use mdlc::eval;
use mdlc::metrics::{self, AverageVelocity, FallDetector};
use mdlc::net::monitor::{MonitorClient, MonitorOptions};
use mdlc::net::trainer::RobotId;
use mdlc::offline::Trace;
use mdlc::robot::{Protocol, Robot};
use mdlc::server::{self, ManagedServer, Pacing, ServerOptions};
use mdlc::view;
use mdlc::vm::{Config, Engine};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

pub struct Args {
    pub server: Option<String>,
    /// SimSpark's monitor port, for ground truth from a server you run.
    pub monitor: Option<String>,
    pub realtime: bool,
    pub repeat: Option<u32>,
    pub duration: Option<f64>,
    pub options: agent::Options,
    pub record: Option<String>,
    /// `--view FILE.html`.
    pub view: Option<String>,
    pub plot: Option<String>,
    pub format: Format,
    /// `--joints`: the plot's panels (default: every joint that moves).
    pub joints: Vec<String>,
    /// `--switch-after`: seconds each behavior runs before the next takes over.
    pub switch_after: Option<f64>,
    /// `--ball [FORWARD LEFT]`: a ball placed in the robot's frame at its start (none given:
    /// where a kick wants it).
    pub ball: Option<Vec<f64>>,
}

/// Without `--duration`, a gait (which never ends by itself) runs this long.
const GAIT_DEFAULT_DURATION: f64 = 10.0;

/// A run checked and ready: everything a bad command line or file can refuse is refused before
/// a server starts.
struct Ready {
    engine: Engine,
    options: agent::Options,
    recorder: Option<Recorder>,
    /// The record `mdlc view` shows (`--record FILE.json`) and its page (`--view`).
    outputs: super::view::Outputs,
    replay: Option<view::Recorder>,
    plot: Option<(String, File)>,
    /// `--joints`, the plot's panels.
    chosen: Option<Vec<usize>>,
    /// With `--ball`, where the robot and the ball are placed.
    kickoff: Option<Kickoff>,
}

/// `--ball`: the robot placed standing at `at` (x, y m, heading °) and the ball `ball` m
/// (forward, left) in its frame there, through the monitor port, as eval starts a kick.
#[derive(Clone, Copy)]
struct Kickoff {
    at: [f64; 3],
    ball: [f64; 2],
    standing: f64,
}

impl Kickoff {
    /// Where the ball is placed, world, m.
    fn ball_world(&self, protocol: Protocol) -> [f64; 3] {
        eval::ball_at(self.at, self.ball, protocol)
    }
}

/// Refused with the reason, or ready to run.
fn ready(behaviors: &Behaviors, args: &Args) -> Result<Ready, Error> {
    let robot = &behaviors.main.robot;
    let protocol = robot.server.protocol;
    // Usage errors first, before the file's diagnostics and before any server starts.
    let ball = match args.ball.as_deref() {
        None => None,
        Some([]) => Some(eval::plan::default_ball(eval::Metric::Kick, protocol)),
        Some(&[f, l]) if f.is_finite() && l.is_finite() => Some([f, l]),
        Some(_) => return Err(Error::Usage("--ball takes FORWARD LEFT (m, in the robot's frame at its start), or nothing for where a kick wants it".into())),
    };
    if args.monitor.is_some() && protocol != Protocol::Simspark && ball.is_none() {
        return Err(Error::Usage(
            "--monitor gives the ground truth of a SimSpark you run, or places the --ball; rcssservermj's agent perceives its own pose".into(),
        ));
    }
    if ball.is_some() && args.server.is_some() && args.monitor.is_none() {
        return Err(Error::Usage("--ball is placed through the server's monitor port: give --monitor HOST:PORT too".into()));
    }
    let mut options = args.options.clone();
    // With a ball, the robot is placed through the monitor port (anywhere on the field, as eval
    // places it; a beam keeps to the own half) at --at, else where eval starts it.
    let kickoff = match ball {
        None => None,
        Some(ball) => {
            let at = options.beam.take().map_or(eval::plan::AT, |b| [b.x, b.y, b.theta]);
            let standing = robot
                .torso_height
                .ok_or_else(|| Error::Usage(format!("--ball places the robot standing at its torso_height, which robot `{}` does not give", robot.name)))?;
            Some(Kickoff { at, ball, standing })
        }
    };
    options.check(robot).map_err(|e| Error::Usage(e.to_string()))?;
    let chosen = super::joint_ids(robot, &args.joints)?;
    if args.plot.is_none() && chosen.is_some() {
        return Err(Error::Usage("--joints chooses the panels of --plot: give --plot FILE.svg too".into()));
    }
    behaviors.check_params()?;
    // Output files are made first, so that a path that cannot be written is said before the
    // file's diagnostics and costs no run.
    let replay_file = args.record.as_deref().filter(|p| p.ends_with(".json"));
    let recorder = args.record.as_deref().filter(|_| replay_file.is_none()).map(|p| Recorder::create(p, robot)).transpose().map_err(Error::Usage)?;
    let outputs = super::view::Outputs::create(replay_file, args.view.as_deref())?;
    let plot = args.plot.as_deref().map(create_plot).transpose().map_err(Error::Usage)?;
    let programs = behaviors.verified()?;
    let replay = outputs.wanted().then(|| {
        let server = server::Kind::of(protocol).name();
        view::Recorder::new(view::Producer::Run, server, robot, view::model_for(robot).as_ref(), behaviors.labelled(&programs))
    });
    let start = agent::start_for(robot.server.protocol);
    let config = Config { repeat: args.repeat, duration: args.duration, start, switch_after: args.switch_after, ..Config::default() };
    let engine = programs.engine(config);
    behaviors.check_then(&engine, true, true)?;
    options.duration = args.duration;
    if let (None, Some(k)) = (options.duration, engine.until_stopped()) {
        options.duration = Some(GAIT_DEFAULT_DURATION);
        let name = behaviors.in_order().get(k).map_or(&behaviors.main.name, |(_, s)| &s.name);
        say(&format!("`{name}` runs until stopped: running {GAIT_DEFAULT_DURATION} s (give --duration or --repeat)"));
    }
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    Ok(Ready { engine, options, recorder, outputs, replay, plot, chosen, kickoff })
}

/// Runs `behaviors` once on the server and prints what the robot did.
pub fn run(behaviors: &Behaviors, args: Args) -> Result<(), Error> {
    let Ready { mut engine, options, recorder, outputs, replay, plot, chosen, kickoff } = ready(behaviors, &args)?;
    let robot = &behaviors.main.robot;

    // The managed server lives until the end of this function (its Drop stops it by pid).
    let (mut managed, addr) = server_for(&args, server::Kind::of(robot.server.protocol))?;
    let mut scratch = None;
    let on_server = server::robot_for(robot, managed.as_ref(), &mut scratch)?;
    let robot = &on_server;
    let stream =
        TcpStream::connect_timeout(&addr, Duration::from_secs(5)).map_err(|e| Error::Server(format!("cannot connect to the server at {addr}: {e}")))?;

    let names: Vec<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
    let mut watch = Watch {
        trace: args.plot.is_some().then(Trace::default),
        recorder,
        record_error: None,
        replay,
        progress: Progress::new(),
        parts: Parts { behaviors: behaviors.in_order().len(), settled_from: if options.beam.is_some() { agent::BEAM_SHOWS } else { 0 }, ..Parts::default() },
    };
    // CPU from here to the end of the run: mdlc's own (not the Python set-up or any other child)
    // and the server's.
    let agent_cpu_start = self_cpu();
    let server_cpu_start = managed.as_ref().and_then(|s| process_cpu(s.pid()));
    let mut truth = Ground::connect(robot, managed.as_ref(), &args, kickoff).map_err(Error::Server)?;
    let result = agent::Session::connect(stream, robot, &options).map_err(Error::from).and_then(|mut session| {
        if let (Some(k), Some(g)) = (kickoff, truth.as_mut()) {
            g.kick_off(&mut session, robot, k, options.unum)?;
        }
        let mut summary = session.episode(&mut engine, options.duration, &server::interrupted, &mut |c| {
            watch.cycle(c);
            if let Some(g) = truth.as_mut() {
                g.cycle(c);
            }
        })?;
        if let Some(g) = truth.as_mut() {
            // After the behaviors ended by themselves the ball rolls on: it is followed until it
            // stops.
            if summary.ended {
                g.follow_ball(&mut session, summary.time)?;
            }
            if let Err(e) = g.finish(&mut session, robot, &mut summary, &mut watch) {
                report(&format!("no ground truth from the monitor port: {e}"));
            }
        }
        Ok(summary)
    });
    let cpu = Cpu {
        agent_ms: agent_cpu_start.zip(self_cpu()).map(|(a, b)| (b - a) * 1e3),
        server_ms: server_cpu_start.zip(managed.as_ref().and_then(|s| process_cpu(s.pid()))).map(|(a, b)| (b - a) * 1e3),
    };
    let (trace, record_error, replay, watch_parts) = watch.finish();
    let server_died = managed.as_mut().and_then(|s| {
        let died = s.check_running().err();
        if let Err(e) = s.stop() {
            report(&format!("stopping the server: {e}"));
        }
        died
    });
    let mut output_failed = record_error.is_some();
    if let Some(e) = record_error {
        report(&e);
    }
    let summary = match (result, server_died) {
        (Ok(summary), _) => summary,
        (Err(e), None) => return Err(e),
        // The run's error as it came, then why: the server died (the exit status is the run's).
        (Err(e), Some(died)) => {
            report(&e.to_string());
            return Err(match e {
                Error::Usage(_) => Error::Usage(died.to_string()),
                _ => Error::Server(died.to_string()),
            });
        }
    };
    let order: Vec<&str> = behaviors.in_order().iter().map(|(_, s)| s.name.as_str()).collect();
    let parts = metrics::parts(&watch_parts.starts, watch_parts.ended_at.unwrap_or(summary.time), &watch_parts.poses, &watch_parts.balls, robot.torso_forward);
    let ball =
        kickoff.zip(truth.as_ref()).map(|(k, g)| Ball { placed: k.ball_world(robot.server.protocol), followed: g.rolled, referee: g.referee_mode.clone() });
    let replay = replay.map(|mut r| {
        // While the ball was followed, the robot held its last pose.
        r.hold_until(summary.time + ball.as_ref().map_or(0.0, |b| b.followed));
        r.torso_path(&watch_parts.poses);
        r.ball_path(&watch_parts.balls);
        if let Some((t, how)) = summary.fell {
            r.fall(t, how);
        }
        r.finish()
    });
    let done = Done { names: &order, summary: &summary, cpu: &cpu, joints: &names, parts: &parts, ball: ball.as_ref() };
    let text = match args.format {
        Format::Human => human_summary(robot, &done),
        Format::Json => format!("{}\n", json_summary(robot, &done)),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    super::timeouts::print(&engine, &names, &order);
    if let (Some((path, mut file)), Some(trace)) = (plot, trace) {
        let panels = mdlc::plot::Panels::choose(&trace, chosen.as_deref());
        let written = mdlc::plot::svg(&trace, &names, &behaviors.main.name, &panels, "measured")
            .map_err(|e| format!("cannot draw `{path}`: {e}"))
            .and_then(|svg| file.write_all(svg.as_bytes()).map_err(|e| format!("cannot write `{path}`: {e}")));
        if let Err(e) = written {
            report(&e);
            output_failed = true;
        }
    }
    if let Some(Err(e)) = replay.map(|r| outputs.write(&r)) {
        report(&e);
        output_failed = true;
    }
    // The summary says the run was stopped, and each output that failed was said as it did.
    if summary.interrupted {
        Err(Error::InterruptedSaid)
    } else if output_failed {
        Err(Error::UsageSaid)
    } else {
        Ok(())
    }
}

/// What `mdlc run` keeps of each cycle: the trace for `--plot`, the `--record` file, the
/// progress line, what each behavior did.
struct Watch {
    trace: Option<Trace>,
    recorder: Option<Recorder>,
    /// The first error writing the record; the run goes on.
    record_error: Option<String>,
    /// What `mdlc view` shows, with `--record FILE.json` or `--view`.
    replay: Option<view::Recorder>,
    progress: Progress,
    parts: Parts,
}

/// When each behavior ran, and the torso's and the ball's path, for [`metrics::parts`].
#[derive(Default)]
struct Parts {
    /// How many behaviors the run has.
    behaviors: usize,
    /// The cycles before a beam shows the robot where it was put (`agent::BEAM_SHOWS`).
    settled_from: u64,
    cycles: u64,
    /// Each behavior's stage and first time, in order; when the last one ended.
    starts: Vec<(usize, f64)>,
    ended_at: Option<f64>,
    poses: Vec<metrics::TimedPose>,
    balls: Vec<(f64, [f64; 3])>,
}

impl Parts {
    fn cycle(&mut self, c: &Cycle) {
        let stage = c.commands.stage;
        if stage >= self.behaviors {
            self.ended_at.get_or_insert(c.time);
        } else if self.starts.last().is_none_or(|&(s, _)| s != stage) {
            self.starts.push((stage, c.time));
        }
        // rcssservermj's agent perceives its own pose (SimSpark's comes from the monitor).
        if let (Some(p), Some(q), true) = (c.perception.pos, c.perception.quat, self.cycles >= self.settled_from) {
            self.poses.push((c.time, p, q));
        }
        self.cycles += 1;
    }
}

impl Watch {
    fn cycle(&mut self, c: &Cycle) {
        if let Some(trace) = self.trace.as_mut() {
            trace.time.push(c.time);
            trace.active.push(c.commands.joints.iter().map(|j| j.active).collect());
            trace.target.push(c.commands.joints.iter().map(|j| j.target).collect());
            trace.command.push(c.commands.joints.iter().map(|j| j.command).collect());
            trace.actual.push(c.sensors.joints.clone());
        }
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.cycle(c) {
                self.record_error.get_or_insert(e);
            }
        }
        if let Some(r) = self.replay.as_mut() {
            r.cycle(c.time, &c.sensors.joints, c.commands);
        }
        self.parts.cycle(c);
        self.progress.cycle(c);
    }

    /// The trace, the first error writing the record (which is closed here), what `mdlc view`
    /// shows, and the parts.
    fn finish(mut self) -> (Option<Trace>, Option<String>, Option<view::Recorder>, Parts) {
        self.progress.clear();
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.finish() {
                self.record_error.get_or_insert(e);
            }
        }
        (self.trace, self.record_error, self.replay, self.parts)
    }
}

/// The server to run on: the one `--server` names, or a managed local server of `kind`,
/// started here (and stopped by its Drop, by pid).
fn server_for(args: &Args, kind: server::Kind) -> Result<(Option<ManagedServer>, SocketAddr), Error> {
    if let Some(spec) = &args.server {
        return resolve(spec).map(|a| (None, a)).map_err(Error::Usage);
    }
    let s = start_managed(kind, args.realtime)?;
    say(&format!("started {} (pid {}, {}) on {}", kind.name(), s.pid(), if args.realtime { "real time" } else { "sync, as fast as it goes" }, s.agent_addr()));
    let addr = s.agent_addr();
    Ok((Some(s), addr))
}

/// `mdlc server KIND`: a managed server until Ctrl-C or its exit; one line on standard output
/// says where it listens.
pub fn serve(kind: server::Kind, realtime: bool) -> Result<(), Error> {
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    let mut s = start_managed(kind, realtime)?;
    let pacing = if realtime { "real time" } else { "sync, as fast as it goes" };
    println!("{} (pid {}, {pacing}): agents {}, monitors {}", kind.name(), s.pid(), s.agent_addr(), s.monitor_addr());
    let _ = std::io::stdout().flush();
    while !server::interrupted() {
        s.check_running()?;
        std::thread::sleep(Duration::from_millis(100));
    }
    s.stop().map_err(|e| Error::Server(format!("stopping the server: {e}")))?;
    Ok(())
}

/// Whether a managed server of `kind` can start: rcssservermj is installed (the first time, by
/// scripts/setup-python, run here), SimSpark is built (by scripts/setup-simspark, which takes
/// minutes and Debian packages, so it is only named); the error says why not.
pub(super) fn installed(kind: server::Kind) -> Result<(), Error> {
    match server::locate(kind) {
        Ok(_) => Ok(()),
        Err(e @ server::ServerError::NotInstalled { kind: server::Kind::Rcssservermj, .. }) => set_up_python(&e),
        Err(e) => Err(e.into()),
    }
}

/// Starts a managed server of `kind`, installing rcssservermj first if it must.
pub(super) fn start_managed(kind: server::Kind, realtime: bool) -> Result<ManagedServer, Error> {
    installed(kind)?;
    let pacing = if realtime { Pacing::RealTime } else { Pacing::Fast };
    Ok(ManagedServer::start(&ServerOptions { kind, pacing, ..ServerOptions::default() })?)
}

/// The monitor port for `mdlc run`: SimSpark's ground truth (the managed server's, or
/// `--monitor`): the torso's path, height and falls in place of what the agent can only
/// estimate (SimSpark's agent perceives no pose, and the accelerometer misses falls, e.g. a NAO
/// that went down on its side); and on either server the robot and the `--ball`, placed as eval
/// places them, the ball followed, and a goal. On the managed SimSpark the play mode is set to
/// PlayOn once the agent's beam has shown (before kick-off the referee moves a player that
/// crosses into the other half and keeps the ball at the centre, and the game clock, which times
/// the monitor's frames, stands still).
struct Ground {
    monitor: MonitorClient,
    simspark: bool,
    play_on: bool,
    /// Where the ball was placed (world, m), once it was.
    placed: Option<[f64; 3]>,
    /// The monitor's frames read before the behavior started.
    frames_before: u64,
    /// Seconds the ball was followed after the behaviors ended ([`Ground::follow_ball`]).
    rolled: f64,
    /// The play mode the server went to after the start, if it did (`Goal_Left`, `KickIn_Right`).
    referee_mode: Option<String>,
    /// rcssservermj: the ball each cycle (SimSpark's comes with the truth, afterwards).
    balls: Vec<(f64, [f64; 3])>,
    /// The first failure of the monitor port during the run.
    error: Option<String>,
    /// The robot, once its perceptions said which it is.
    me: Option<RobotId>,
    /// Run time minus game time, once the game clock runs; the game time it ran from.
    offset: Option<(f64, f64)>,
    last_game_time: Option<f64>,
}

/// When the managed SimSpark is set to PlayOn: after the beam (sent with the first action) has
/// shown, s.
const PLAY_ON_AT: f64 = 0.1;
/// After the behaviors end, the ball is followed until it has moved less than `BALL_STILL` m
/// over `BALL_STILL_FRAMES` monitor frames (0.48 s), for at most `BALL_WAIT` s.
const BALL_STILL: f64 = 0.005;
const BALL_STILL_FRAMES: usize = 12;
const BALL_WAIT: f64 = 8.0;

impl Ground {
    fn connect(robot: &Robot, managed: Option<&ManagedServer>, args: &Args, kickoff: Option<Kickoff>) -> Result<Option<Ground>, String> {
        let simspark = robot.server.protocol == Protocol::Simspark;
        if !simspark && kickoff.is_none() {
            return Ok(None);
        }
        let addr = match (managed, &args.monitor) {
            (Some(s), _) => s.monitor_addr(),
            (None, Some(m)) => resolve(m)?,
            (None, None) => return Ok(None),
        };
        let seconds = args.options.duration.unwrap_or(GAIT_DEFAULT_DURATION) + 20.0 + BALL_WAIT;
        let opts = MonitorOptions { history: (seconds / (2.0 * mdlc::vm::CYCLE)) as usize, ..MonitorOptions::default() };
        let monitor = MonitorClient::connect(addr, robot.server.protocol, &opts).map_err(|e| format!("cannot use the monitor port at {addr}: {e}"))?;
        Ok(Some(Ground {
            monitor,
            simspark,
            // Placing the robot sets the play mode first.
            play_on: simspark && managed.is_some() && kickoff.is_none(),
            placed: None,
            frames_before: 0,
            rolled: 0.0,
            referee_mode: None,
            balls: Vec::new(),
            error: None,
            me: None,
            offset: None,
            last_game_time: None,
        }))
    }

    fn cycle(&mut self, c: &Cycle) {
        let p = c.perception;
        if self.me.is_none() {
            self.me = p.side.zip(p.unum).map(|(side, unum)| RobotId { side, unum });
        }
        if let (Some(g), Some(last)) = (p.game_time, self.last_game_time) {
            if self.offset.is_none() && g > last {
                self.offset = Some((c.time - g, last));
            }
        }
        self.last_game_time = p.game_time.or(self.last_game_time);
        if self.play_on && c.time >= PLAY_ON_AT {
            self.play_on = false;
            if let Err(e) = self.monitor.play_on() {
                self.error.get_or_insert(format!("cannot set the play mode: {e}"));
            }
        }
        if !self.simspark && self.placed.is_some() {
            match self.monitor.with_scene(|s| s.ball) {
                Ok(Some(b)) => self.balls.push((c.time, b)),
                Ok(None) => {}
                Err(e) => {
                    self.error.get_or_insert(format!("the monitor port failed: {e}"));
                }
            }
        }
    }

    /// Joins, places the robot standing and the ball (as eval starts a kick: on SimSpark in
    /// play mode PlayOn, posed in the air and put down), and has it stand [`eval::SETTLE`] cycles.
    fn kick_off(&mut self, session: &mut agent::Session, robot: &Robot, k: Kickoff, unum: u32) -> Result<(), Error> {
        let me = eval::join(session, &self.monitor, robot.server.protocol, unum)?;
        // The perceptions that say which robot is ours came while joining.
        self.me = Some(me);
        let placer = eval::Placer { robot, at: k.at, start: eval::Start::Stand, ball: k.ball, standing: k.standing, me };
        placer.place(session, &self.monitor, k.at[2], eval::SETTLE)?;
        let placed = k.ball_world(robot.server.protocol);
        self.placed = Some(placed);
        self.balls.push((0.0, placed));
        self.frames_before = self.monitor.frames().map_err(|e| Error::Server(format!("the monitor port failed: {e}")))?;
        Ok(())
    }

    /// Holds the robot while the ball rolls on, from `start` (s), until it stops, the referee
    /// takes it, or [`BALL_WAIT`] has passed (`rolled`: how long that took).
    fn follow_ball(&mut self, session: &mut agent::Session, start: f64) -> Result<(), agent::RunError> {
        if self.placed.is_none() {
            return Ok(());
        }
        let step = 10;
        while self.rolled < BALL_WAIT {
            session.hold(step, 0, &mut |_| {})?;
            self.rolled += step as f64 * mdlc::vm::CYCLE;
            // rcssservermj's ball is read as it goes (SimSpark's comes with the truth).
            if let (false, Ok(Some(b))) = (self.simspark, self.monitor.with_scene(|s| s.ball)) {
                self.balls.push((start + self.rolled, b));
            }
            let Ok(history) = self.monitor.history() else { break };
            let last: Vec<[f64; 3]> = history.iter().rev().take(BALL_STILL_FRAMES).filter_map(|f| f.ball).collect();
            let still = last.len() == BALL_STILL_FRAMES && last.iter().all(|b| (b[0] - last[0][0]).hypot(b[1] - last[0][1]) < BALL_STILL);
            // After a goal, or the ball out of the field, the referee puts the ball elsewhere.
            if still || self.referee(&history).is_some() {
                break;
            }
        }
        Ok(())
    }

    /// SimSpark: holds the robot until the monitor's frames up to the run's end have come, then
    /// puts their measures into `summary`, and the torso's and ball's path into `watch`. Either
    /// server: the ball's last position, where it stopped.
    fn finish(&mut self, session: &mut agent::Session, robot: &Robot, summary: &mut Summary, watch: &mut Watch) -> Result<(), String> {
        let rolled = self.rolled;
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let parts = &mut watch.parts;
        let history = self.monitor.history().map_err(|e| format!("the monitor port failed: {e}"))?;
        let referee = self.referee(&history);
        if let Some((_, _, mode)) = &referee {
            self.referee_mode = Some(mode.clone());
        }
        if !self.simspark {
            // Where the ball was when the referee took over, else where it stopped.
            let last = match referee {
                Some((_, ball, _)) => ball,
                None => self.monitor.with_scene(|s| s.ball).map_err(|e| format!("the monitor port failed: {e}"))?,
            };
            if let Some(b) = last {
                self.balls.push((summary.time + rolled, b));
            }
            parts.balls = std::mem::take(&mut self.balls);
            return Ok(());
        }
        let (Some(me), Some((offset, from))) = (self.me, self.offset) else {
            return Err("the game clock did not run (give the server play mode PlayOn)".into());
        };
        let end = summary.time + rolled - offset;
        // Frames that have not come by then are left out of the measures.
        eval::frames_reach(session, &self.monitor, end).map_err(|e| e.to_string())?;
        let history = self.monitor.history().map_err(|e| format!("the monitor port failed: {e}"))?;
        let truth = eval::Truth::of(&history, me, robot.torso_forward, from + 1e-6, end - from);
        let mut velocity = AverageVelocity::default();
        let mut falls = robot.torso_height.map_or_else(|| FallDetector::new(robot.torso_forward), |h| FallDetector::with_standing(robot.torso_forward, h));
        let mut height: Option<(f64, f64)> = None;
        parts.balls = std::mem::take(&mut self.balls);
        // The ball's path ends where the referee took over (a goal, the ball out).
        let ball_until = truth.left_play_on.as_ref().map_or(f64::INFINITY, |(t, _)| t + from + offset);
        for f in &truth.frames {
            let t = f.t + from + offset;
            if let (Some(b), Some(_), true) = (f.ball, self.placed, t < ball_until) {
                parts.balls.push((t, b));
            }
            // The torso's measures end with the run; the ball is followed on.
            let Some(p) = f.torso.filter(|_| t <= summary.time + 1e-6) else { continue };
            velocity.add(p.pos, metrics::heading(p.quat, robot.torso_forward), t);
            falls.add_pose(p.pos[2], p.quat, t);
            parts.poses.push((t, p.pos, p.quat));
            if t >= metrics::TRACKING_SETTLE {
                height = Some(height.map_or((p.pos[2], p.pos[2]), |(lo, hi)| (lo.min(p.pos[2]), hi.max(p.pos[2]))));
            }
        }
        if parts.poses.is_empty() {
            return Err(format!("no frame showed the robot ({:?} {})", me.side, me.unum));
        }
        summary.velocity = velocity.value();
        summary.height = height;
        summary.fell = falls.fell();
        summary.fall_estimated = false;
        Ok(())
    }

    /// The first frame since the behavior started in which the server's play mode changed (a
    /// goal, the ball out of the field: its referee then moves the ball), with the ball just
    /// before, and the new mode; only with a placed ball.
    fn referee(&self, history: &[mdlc::net::monitor::Sample]) -> Option<(u64, Option<[f64; 3]>, String)> {
        self.placed?;
        let frames: Vec<&mdlc::net::monitor::Sample> = history.iter().filter(|f| f.frame >= self.frames_before).collect();
        let start = frames.first()?.play_mode.clone();
        let k = frames.iter().position(|f| f.play_mode.is_some() && f.play_mode != start)?;
        let before = frames[..k].iter().rev().find_map(|f| f.ball);
        Some((frames[k].frame, before, frames[k].play_mode.clone().unwrap_or_default()))
    }
}

/// The progress line: simulated time, cycles, whether the robot fell. Its text is made at most
/// every 100 ms of wall time, not every cycle.
struct Progress {
    line: super::progress::Progress,
    cycles: u64,
    last: Option<std::time::Instant>,
}

impl Progress {
    fn new() -> Progress {
        Progress { line: super::progress::Progress::new(), cycles: 0, last: None }
    }

    fn cycle(&mut self, c: &Cycle) {
        self.cycles += 1;
        if !self.line.drawn() || self.last.is_some_and(|t| t.elapsed() < Duration::from_millis(100)) {
            return;
        }
        self.last = Some(std::time::Instant::now());
        let fell = match c.fell {
            Some((t, how)) => format!("fell {} at {t:.2} s", how.name()),
            None => "no fall".to_string(),
        };
        self.line.show(format!("running: {:.2} s simulated, cycle {}, {fell}", c.time, self.cycles));
    }

    /// Removes the line before anything else is printed.
    fn clear(&mut self) {
        self.line.clear();
    }
}

/// CPU time spent during the run (from the connection to the end), ms.
struct Cpu {
    agent_ms: Option<f64>,
    server_ms: Option<f64>,
}

/// User + system CPU seconds of this process (every thread, no children): getrusage(RUSAGE_SELF).
fn self_cpu() -> Option<f64> {
    // SAFETY: `rusage` is plain data, for which all zero bytes are a valid value.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct it is given, which lives across the call, and
    // has no other effect.
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) } != 0 {
        return None;
    }
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Some(secs(usage.ru_utime) + secs(usage.ru_stime))
}

/// `--plot FILE.svg`, created (empty) before the run.
pub(super) fn create_plot(path: &str) -> Result<(String, File), String> {
    if !path.ends_with(".svg") {
        return Err(format!("`--plot {path}`: the file must end in .svg"));
    }
    let file = File::create(path).map_err(|e| format!("cannot create `{path}`: {e}"))?;
    Ok((path.to_string(), file))
}

/// The first `mdlc run` on a machine: creates the project's Python environment with the pinned
/// server (scripts/setup-python, from the source tree mdlc was built from), as the README's
/// set-up promises. Says what it does; the error says why it cannot.
pub(super) fn set_up_python(missing: &server::ServerError) -> Result<(), Error> {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/setup-python");
    if !script.is_file() {
        return Err(Error::Server(missing.to_string()));
    }
    say("rcssservermj is not installed yet: creating the project's Python environment (.venv, rcsssmj 0.2.1; once, about 180 MB from PyPI)");
    match std::process::Command::new("bash").arg(&script).status() {
        Ok(status) if status.success() => Ok(()),
        Ok(status) => Err(Error::Server(format!("scripts/setup-python failed ({status}); run it yourself to see why"))),
        Err(e) => Err(Error::Server(format!("cannot run scripts/setup-python: {e}"))),
    }
}

pub(super) fn resolve(spec: &str) -> Result<SocketAddr, String> {
    let mut addrs = spec.to_socket_addrs().map_err(|e| format!("`{spec}` is not a server address HOST:PORT: {e}"))?;
    addrs.next().ok_or_else(|| format!("`{spec}` names no address"))
}

fn how_it_ended(s: &Summary) -> &'static str {
    if s.interrupted {
        "stopped by Ctrl-C"
    } else if s.ended {
        "behavior ended"
    } else {
        "duration reached"
    }
}

/// What rounds to zero in three decimals is shown as 0.000, not -0.000.
fn shown(v: f64) -> f64 {
    if v.abs() < 5e-4 {
        0.0
    } else {
        v
    }
}

/// What a run did, for its summary.
struct Done<'a> {
    /// The behaviors, in the order they ran.
    names: &'a [&'a str],
    summary: &'a Summary,
    cpu: &'a Cpu,
    /// The robot's joints, by id.
    joints: &'a [String],
    parts: &'a [metrics::Part],
    ball: Option<&'a Ball>,
}

/// What became of the `--ball`.
struct Ball {
    /// Where it was placed, world, m.
    placed: [f64; 3],
    /// How long it was followed after the behaviors ended, s.
    followed: f64,
    /// The play mode the server went to, if its referee took the ball (a goal, the ball out).
    referee: Option<String>,
}

impl Ball {
    /// The goal, if the ball went into one (`Goal_Left`, `Goal_Right`).
    fn goal(&self) -> Option<&str> {
        self.referee.as_deref().filter(|m| m.starts_with("Goal_"))
    }
}

impl Done<'_> {
    fn name(&self, stage: usize) -> &str {
        self.names.get(stage).copied().unwrap_or("?")
    }
}

fn human_summary(robot: &Robot, d: &Done) -> String {
    let s = d.summary;
    let mut out = format!("ran {} on `{}`: {} cycles, {:.2} s of behavior time ({})\n", d.names.join(", then "), robot.name, s.cycles, s.time, how_it_ended(s));
    let mut line = |l: String| {
        out.push_str("  ");
        out.push_str(&l);
        out.push('\n');
    };
    line(format!("cycles missed {}, late {}, malformed perceptions {}, non-finite values held {}", s.missed, s.late, s.malformed, s.held));
    // After --prep, times count from the preparation's start: say so, and when the main began.
    let after_prep = s.main_start.filter(|&m| m > 0.0);
    if let Some(m) = after_prep {
        line(format!("times count from the start of --prep; the main behavior started at {m:.2} s"));
    }
    // Without ground truth the time is the accelerometer's estimate.
    let (about, how_known) = if s.fall_estimated { ("about ", "judged from the accelerometer, an estimate") } else { ("", "eq. 7.37") };
    // With several behaviors, the one it fell in is named.
    let during = |t: f64| match d.parts.iter().rev().find(|p| p.from <= t + 1e-9) {
        Some(p) if d.names.len() > 1 => format!(", during {}", d.name(p.stage)),
        _ => String::new(),
    };
    line(match (s.fell, after_prep) {
        (Some((t, how)), Some(m)) if t >= m => {
            format!("the robot fell {} at {about}{t:.2} s, {:.2} s into the main behavior ({how_known}){}", how.name(), t - m, during(t))
        }
        (Some((t, how)), Some(_)) => format!("the robot fell {} at {about}{t:.2} s, during --prep ({how_known})", how.name()),
        (Some((t, how)), None) => format!("the robot fell {} at {about}{t:.2} s ({how_known}){}", how.name(), during(t)),
        (None, _) => "the robot did not fall".to_string(),
    });
    if let Some((lo, hi)) = s.height {
        line(format!("torso height after {} s: {lo:.3}–{hi:.3} m", metrics::TRACKING_SETTLE));
    }
    if let Some((f, l)) = s.velocity {
        line(format!("average velocity {:.3} m/s forward, {:.3} m/s lateral (eq. B.1)", shown(f), shown(l)));
    }
    if let Some(o) = s.oscillation {
        line(format!("torso average oscillation {o:.2} deg/s (eq. B.2)"));
    }
    let settle = metrics::TRACKING_SETTLE;
    match (s.tracking_rms, s.tracking) {
        (Some(rms), Some((e, j, t))) => {
            let (word, why) = metrics::tracking_judgment(rms);
            let why = if why.is_empty() { String::new() } else { format!(": {why}") };
            line(format!(
                "tracking error after {settle} s: RMS {rms:.2}°, max {e:.2}° ({} at {t:.2} s), {word}{why}",
                d.joints.get(j).map_or("?", String::as_str)
            ))
        }
        _ => line(format!("tracking error: no commanded joint after {settle} s")),
    }
    // What each behavior did, when there are several; the ball's path with --ball.
    if d.names.len() > 1 || d.ball.is_some() {
        for p in d.parts {
            let mut l = format!("{} {:.2}–{:.2} s", d.name(p.stage), p.from, p.to);
            if let Some([f, left]) = p.moved {
                l.push_str(&format!(": moved {:.3} m forward, {:.3} m left", shown(f), shown(left)));
            }
            if let (Some(b), Some(_)) = (p.ball, d.ball) {
                l.push_str(&format!("{} the ball went {b:.3} m", if p.moved.is_some() { ";" } else { ":" }));
            }
            line(l);
        }
    }
    if let Some(b) = d.ball {
        let until = match (b.goal(), &b.referee) {
            (Some(_), _) => "it went into the goal",
            (None, Some(_)) => "the referee took it",
            (None, None) => "it stopped",
        };
        let followed = if b.followed > 0.0 { format!("; followed {:.2} s after the behaviors ended, until {until}", b.followed) } else { String::new() };
        line(format!("ball placed at ({:.3}, {:.3}) m{followed}", b.placed[0], b.placed[1]));
        match (b.goal(), &b.referee) {
            (Some(mode), _) => line(format!("GOAL: the ball went into a goal (the server's play mode is {mode})")),
            (None, Some(mode)) => line(format!("the server's referee took the ball (play mode {mode}): its path ends there")),
            (None, None) => {}
        }
    }
    line(format!("per cycle: mean {:.1} µs, max {:.1} µs from perception to action", s.cycle_cost_us.0, s.cycle_cost_us.1));
    if let Some(ms) = d.cpu.agent_ms {
        line(format!("CPU agent (mdlc) {ms:.1} ms"));
    }
    if let Some(ms) = d.cpu.server_ms {
        line(format!("CPU server {ms:.0} ms"));
    }
    out
}

/// The summary as one JSON object; every field is described in docs/servers.md.
fn json_summary(robot: &Robot, d: &Done) -> serde_json::Value {
    let s = d.summary;
    let end = if s.interrupted {
        "interrupted"
    } else if s.ended {
        "ended"
    } else {
        "duration"
    };
    serde_json::json!({
        "file": d.names.first(),
        "files": d.names,
        "robot": robot.name,
        "cycles": s.cycles,
        "time_s": s.time,
        "main_start_s": s.main_start,
        "end": end,
        "missed": s.missed,
        "late": s.late,
        "malformed": s.malformed,
        "held": s.held,
        "fell": s.fell.map(|(t, how)| serde_json::json!({
            "time_s": t,
            "how": how.short(),
            "estimate": s.fall_estimated,
        })),
        "torso_height_m": s.height.map(|(lo, hi)| serde_json::json!({ "min": lo, "max": hi })),
        "velocity_m_s": s.velocity.map(|(f, l)| serde_json::json!({ "forward": shown(f), "lateral": shown(l) })),
        "oscillation_deg_s": s.oscillation,
        "tracking": s.tracking.zip(s.tracking_rms).map(|((e, j, t), rms)| serde_json::json!({
            "after_s": metrics::TRACKING_SETTLE,
            "rms_deg": rms,
            "max_deg": e,
            "joint": d.joints.get(j),
            "at_s": t,
            "judgment": metrics::tracking_judgment(rms).0,
        })),
        "parts": d.parts.iter().map(|p| serde_json::json!({
            "file": d.name(p.stage),
            "from_s": p.from,
            "to_s": p.to,
            "moved_m": p.moved.map(|[f, l]| serde_json::json!({ "forward": shown(f), "left": shown(l) })),
            "ball_m": p.ball.filter(|_| d.ball.is_some()),
        })).collect::<Vec<_>>(),
        "ball": d.ball.map(|b| serde_json::json!({
            "placed_m": b.placed,
            "distance_m": d.parts.iter().filter_map(|p| p.ball).sum::<f64>(),
            "followed_s": b.followed,
            "goal": b.goal(),
            "play_mode": b.referee,
        })),
        "cycle_us": { "mean": s.cycle_cost_us.0, "max": s.cycle_cost_us.1 },
        // Whole microseconds: the server's figure comes in clock ticks (10 ms), and a float's
        // last digits would only be noise.
        "cpu_agent_ms": d.cpu.agent_ms.map(|v| (v * 1e3).round() / 1e3),
        "cpu_server_ms": d.cpu.server_ms.map(|v| (v * 1e3).round() / 1e3),
    })
}

/// User + system CPU seconds of a process (Linux `/proc`), if readable.
fn process_cpu(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which may hold spaces, in parentheses): state is field 3,
    // utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    (hz > 0).then(|| ticks / hz as f64)
}

/// `--record`: one line per cycle, CSV or JSON lines by the file's extension.
struct Recorder {
    out: BufWriter<File>,
    path: String,
    json: bool,
    names: Vec<String>,
}

impl Recorder {
    fn create(path: &str, robot: &Robot) -> Result<Recorder, String> {
        let json = if path.ends_with(".jsonl") {
            true
        } else if path.ends_with(".csv") {
            false
        } else {
            return Err(format!("`--record {path}`: the file must end in .csv or .jsonl (every cycle's numbers), or .json (the record `mdlc view` shows)"));
        };
        let file = File::create(path).map_err(|e| format!("cannot create `{path}`: {e}"))?;
        let names: Vec<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
        let mut r = Recorder { out: BufWriter::with_capacity(1 << 16, file), path: path.to_string(), json, names };
        if !json {
            let mut header = String::from("time_s");
            for n in &r.names {
                header.push_str(&format!(",{n}_target_deg,{n}_actual_deg,{n}_command_deg_s"));
            }
            header.push_str(",gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z,pos_x,pos_y,pos_z,quat_w,quat_x,quat_y,quat_z,foot_left_n,foot_right_n\n");
            r.write(header.as_bytes())?;
        }
        Ok(r)
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.out.write_all(bytes).map_err(|e| format!("cannot write `{}`: {e}", self.path))
    }

    fn cycle(&mut self, c: &Cycle) -> Result<(), String> {
        let p = c.perception;
        let feet = [p.touch.left.or(p.frp.left.map(|f| f.f[2])), p.touch.right.or(p.frp.right.map(|f| f.f[2]))];
        let line = if self.json {
            let joints: serde_json::Map<String, serde_json::Value> = self
                .names
                .iter()
                .zip(&c.commands.joints)
                .zip(&c.sensors.joints)
                .map(|((n, j), a)| (n.clone(), serde_json::json!({ "active": j.active, "target": j.target, "actual": a, "command": j.command })))
                .collect();
            let v = serde_json::json!({
                "time": c.time,
                "server_time": p.time,
                "joints": joints,
                "gyro": p.gyro, "acc": p.acc, "pos": p.pos, "quat": p.quat,
                "foot_force": feet,
            });
            format!("{v}\n")
        } else {
            let mut s = format!("{:.3}", c.time);
            for (j, a) in c.commands.joints.iter().zip(&c.sensors.joints) {
                s.push_str(&format!(",{:.4},{a:.4},{:.4}", j.target, j.command));
            }
            let cells = |s: &mut String, v: Option<&[f64]>, n: usize| {
                for k in 0..n {
                    match v {
                        Some(v) => s.push_str(&format!(",{}", v[k])),
                        None => s.push(','),
                    }
                }
            };
            cells(&mut s, p.gyro.as_ref().map(|v| &v[..]), 3);
            cells(&mut s, p.acc.as_ref().map(|v| &v[..]), 3);
            cells(&mut s, p.pos.as_ref().map(|v| &v[..]), 3);
            cells(&mut s, p.quat.as_ref().map(|v| &v[..]), 4);
            for f in feet {
                match f {
                    Some(f) => s.push_str(&format!(",{f}")),
                    None => s.push(','),
                }
            }
            s.push('\n');
            s
        };
        self.write(line.as_bytes())
    }

    fn finish(&mut self) -> Result<(), String> {
        self.out.flush().map_err(|e| format!("cannot write `{}`: {e}", self.path))
    }
}
