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
    pub plot: Option<String>,
    pub format: Format,
    /// `--joints`: the plot's panels (default: every joint that moves).
    pub joints: Vec<String>,
}

/// Without `--duration`, a gait (which never ends by itself) runs this long.
const GAIT_DEFAULT_DURATION: f64 = 10.0;

/// A run checked and ready: everything a bad command line or file can refuse is refused before
/// a server starts.
struct Ready {
    engine: Engine,
    options: agent::Options,
    recorder: Option<Recorder>,
    plot: Option<(String, File)>,
    /// `--joints`, the plot's panels.
    chosen: Option<Vec<usize>>,
}

/// Refused with the reason, or ready to run.
fn ready(behaviors: &Behaviors, args: &Args) -> Result<Ready, Error> {
    let robot = &behaviors.main.robot;
    // Usage errors first, before the file's diagnostics and before any server starts.
    if args.monitor.is_some() && robot.server.protocol != Protocol::Simspark {
        return Err(Error::Usage("--monitor gives the ground truth of a SimSpark you run; rcssservermj's agent perceives its own pose".into()));
    }
    args.options.check(robot).map_err(|e| Error::Usage(e.to_string()))?;
    let chosen = super::joint_ids(robot, &args.joints)?;
    if args.plot.is_none() && chosen.is_some() {
        return Err(Error::Usage("--joints chooses the panels of --plot: give --plot FILE.svg too".into()));
    }
    behaviors.check_params()?;
    // Output files are made first, so that a path that cannot be written is said before the
    // file's diagnostics and costs no run.
    let recorder = args.record.as_deref().map(|p| Recorder::create(p, robot)).transpose().map_err(Error::Usage)?;
    let plot = args.plot.as_deref().map(create_plot).transpose().map_err(Error::Usage)?;
    let programs = behaviors.verified()?;
    let start = agent::start_for(robot.server.protocol);
    let config = Config { repeat: args.repeat, duration: args.duration, start, ..Config::default() };
    let engine = programs.engine(config);
    behaviors.check_then(&engine, true)?;
    let mut options = args.options.clone();
    options.duration = args.duration;
    if options.duration.is_none() && engine.runs_until_stopped() {
        options.duration = Some(GAIT_DEFAULT_DURATION);
        say(&format!("`{}` runs until stopped: running {GAIT_DEFAULT_DURATION} s of it (give --duration or --repeat)", behaviors.main.name));
    }
    server::install_interrupt_handler().map_err(|e| Error::Usage(e.to_string()))?;
    Ok(Ready { engine, options, recorder, plot, chosen })
}

/// Runs `behaviors` once on the server and prints what the robot did.
pub fn run(behaviors: &Behaviors, args: Args) -> Result<(), Error> {
    let Ready { mut engine, options, recorder, plot, chosen } = ready(behaviors, &args)?;
    let robot = &behaviors.main.robot;

    // The managed server lives until the end of this function (its Drop stops it by pid).
    let (mut managed, addr) = server_for(&args, server::Kind::of(robot.server.protocol))?;
    let mut scratch = None;
    let on_server = server::robot_for(robot, managed.as_ref(), &mut scratch)?;
    let robot = &on_server;
    let stream =
        TcpStream::connect_timeout(&addr, Duration::from_secs(5)).map_err(|e| Error::Server(format!("cannot connect to the server at {addr}: {e}")))?;

    let names: Vec<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
    let mut watch = Watch { trace: args.plot.is_some().then(Trace::default), recorder, record_error: None, progress: Progress::new() };
    // CPU from here to the end of the run: mdlc's own (not the Python set-up or any other child)
    // and the server's.
    let agent_cpu_start = self_cpu();
    let server_cpu_start = managed.as_ref().and_then(|s| process_cpu(s.pid()));
    let mut truth = Ground::connect(robot, managed.as_ref(), &args).map_err(Error::Server)?;
    let result = agent::Session::connect(stream, robot, &options).and_then(|mut session| {
        let mut summary = session.episode(&mut engine, options.duration, &server::interrupted, &mut |c| {
            watch.cycle(c);
            if let Some(g) = truth.as_mut() {
                g.cycle(c);
            }
        })?;
        if let Some(g) = truth.as_mut() {
            if let Err(e) = g.finish(&mut session, robot, &mut summary) {
                report(&format!("no ground truth from the monitor port: {e}"));
            }
        }
        Ok(summary)
    });
    let cpu = Cpu {
        agent_ms: agent_cpu_start.zip(self_cpu()).map(|(a, b)| (b - a) * 1e3),
        server_ms: server_cpu_start.zip(managed.as_ref().and_then(|s| process_cpu(s.pid()))).map(|(a, b)| (b - a) * 1e3),
    };
    let (trace, record_error) = watch.finish();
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
        (Err(e), None) => return Err(e.into()),
        // The run's error as it came, then why: the server died (the exit status is the run's).
        (Err(e), Some(died)) => {
            let e = Error::from(e);
            report(&e.to_string());
            return Err(match e {
                Error::Usage(_) => Error::Usage(died.to_string()),
                _ => Error::Server(died.to_string()),
            });
        }
    };
    let text = match args.format {
        Format::Human => human_summary(&behaviors.main.name, robot, &summary, &cpu, &names),
        Format::Json => format!("{}\n", json_summary(&behaviors.main.name, robot, &summary, &cpu, &names)),
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    super::timeouts::print(&engine, &names);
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
/// progress line.
struct Watch {
    trace: Option<Trace>,
    recorder: Option<Recorder>,
    /// The first error writing the record; the run goes on.
    record_error: Option<String>,
    progress: Progress,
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
        self.progress.cycle(c);
    }

    /// The trace, and the first error writing the record (which is closed here).
    fn finish(mut self) -> (Option<Trace>, Option<String>) {
        self.progress.clear();
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.finish() {
                self.record_error.get_or_insert(e);
            }
        }
        (self.trace, self.record_error)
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

/// SimSpark's ground truth for `mdlc run`, from its monitor port (the managed server's, or
/// `--monitor`): the torso's path, height and falls in place of what the agent can only
/// estimate (SimSpark's agent perceives no pose, and the accelerometer misses falls, e.g. a NAO
/// that went down on its side). On the managed server the play mode is set to PlayOn once the
/// agent's beam has shown (before kick-off the referee moves a player that crosses into the
/// other half, and the game clock, which times the monitor's frames, stands still).
struct Ground {
    monitor: MonitorClient,
    play_on: bool,
    /// The robot, once its perceptions said which it is.
    me: Option<RobotId>,
    /// Run time minus game time, once the game clock runs; the game time it ran from.
    offset: Option<(f64, f64)>,
    last_game_time: Option<f64>,
}

/// When the managed SimSpark is set to PlayOn: after the beam (sent with the first action) has
/// shown, s.
const PLAY_ON_AT: f64 = 0.1;

impl Ground {
    fn connect(robot: &Robot, managed: Option<&ManagedServer>, args: &Args) -> Result<Option<Ground>, String> {
        if robot.server.protocol != Protocol::Simspark {
            return Ok(None);
        }
        let addr = match (managed, &args.monitor) {
            (Some(s), _) => s.monitor_addr(),
            (None, Some(m)) => resolve(m)?,
            (None, None) => return Ok(None),
        };
        let seconds = args.options.duration.unwrap_or(GAIT_DEFAULT_DURATION) + 20.0;
        let opts = MonitorOptions { history: (seconds / (2.0 * mdlc::vm::CYCLE)) as usize, ..MonitorOptions::default() };
        let monitor = MonitorClient::connect(addr, Protocol::Simspark, &opts).map_err(|e| format!("cannot use the monitor port at {addr}: {e}"))?;
        Ok(Some(Ground { monitor, play_on: managed.is_some(), me: None, offset: None, last_game_time: None }))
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
            // A failure shows when the truth is read.
            let _ = self.monitor.play_on();
        }
    }

    /// Holds the robot until the monitor's frames up to the run's end have come, then puts
    /// their measures into `summary`.
    fn finish(&self, session: &mut agent::Session, robot: &Robot, summary: &mut Summary) -> Result<(), String> {
        let (Some(me), Some((offset, from))) = (self.me, self.offset) else {
            return Err("the game clock did not run (give the server play mode PlayOn)".into());
        };
        let end = summary.time - offset;
        // Frames that have not come by then are left out of the measures.
        eval::frames_reach(session, &self.monitor, end).map_err(|e| e.to_string())?;
        let history = self.monitor.history().map_err(|e| format!("the monitor port failed: {e}"))?;
        let truth = eval::Truth::of(&history, me, robot.torso_forward, from + 1e-6, end - from);
        let mut velocity = AverageVelocity::default();
        let mut falls = robot.torso_height.map_or_else(|| FallDetector::new(robot.torso_forward), |h| FallDetector::with_standing(robot.torso_forward, h));
        let mut height: Option<(f64, f64)> = None;
        for f in &truth.frames {
            let Some(p) = f.torso else { continue };
            let t = f.t + from + offset;
            velocity.add(p.pos, metrics::heading(p.quat, robot.torso_forward), t);
            falls.add_pose(p.pos[2], p.quat, t);
            height = Some(height.map_or((p.pos[2], p.pos[2]), |(lo, hi)| (lo.min(p.pos[2]), hi.max(p.pos[2]))));
        }
        if height.is_none() {
            return Err(format!("no frame showed the robot ({:?} {})", me.side, me.unum));
        }
        summary.velocity = velocity.value();
        summary.height = height;
        summary.fell = falls.fell();
        summary.fall_estimated = false;
        Ok(())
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

fn human_summary(name: &str, robot: &Robot, s: &Summary, cpu: &Cpu, names: &[String]) -> String {
    let mut out = format!("ran {name} on `{}`: {} cycles, {:.2} s of behavior time ({})\n", robot.name, s.cycles, s.time, how_it_ended(s));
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
    line(match (s.fell, after_prep) {
        (Some((t, how)), Some(m)) if t >= m => {
            format!("the robot fell {} at {about}{t:.2} s, {:.2} s into the main behavior ({how_known})", how.name(), t - m)
        }
        (Some((t, how)), Some(_)) => format!("the robot fell {} at {about}{t:.2} s, during --prep ({how_known})", how.name()),
        (Some((t, how)), None) => format!("the robot fell {} at {about}{t:.2} s ({how_known})", how.name()),
        (None, _) => "the robot did not fall".to_string(),
    });
    if let Some((lo, hi)) = s.height {
        line(format!("torso height {lo:.3}–{hi:.3} m"));
    }
    if let Some((f, l)) = s.velocity {
        line(format!("average velocity {:.3} m/s forward, {:.3} m/s lateral (eq. B.1)", shown(f), shown(l)));
    }
    if let Some(o) = s.oscillation {
        line(format!("torso average oscillation {o:.2} deg/s (eq. B.2)"));
    }
    let settle = mdlc::metrics::TRACKING_SETTLE;
    match (s.tracking_rms, s.tracking) {
        (Some(rms), Some((e, j, t))) => {
            line(format!("tracking error after {settle} s: RMS {rms:.2}°, max {e:.2}° ({} at {t:.2} s)", names.get(j).map_or("?", String::as_str)))
        }
        _ => line(format!("tracking error: no commanded joint after {settle} s")),
    }
    line(format!("per cycle: mean {:.1} µs, max {:.1} µs from perception to action", s.cycle_cost_us.0, s.cycle_cost_us.1));
    if let Some(ms) = cpu.agent_ms {
        line(format!("CPU agent (mdlc) {ms:.1} ms"));
    }
    if let Some(ms) = cpu.server_ms {
        line(format!("CPU server {ms:.0} ms"));
    }
    out
}

/// The summary as one JSON object; every field is described in docs/servers.md.
fn json_summary(name: &str, robot: &Robot, s: &Summary, cpu: &Cpu, names: &[String]) -> serde_json::Value {
    let end = if s.interrupted {
        "interrupted"
    } else if s.ended {
        "ended"
    } else {
        "duration"
    };
    serde_json::json!({
        "file": name,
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
            "after_s": mdlc::metrics::TRACKING_SETTLE,
            "rms_deg": rms,
            "max_deg": e,
            "joint": names.get(j),
            "at_s": t,
        })),
        "cycle_us": { "mean": s.cycle_cost_us.0, "max": s.cycle_cost_us.1 },
        // Whole microseconds: the server's figure comes in clock ticks (10 ms), and a float's
        // last digits would only be noise.
        "cpu_agent_ms": cpu.agent_ms.map(|v| (v * 1e3).round() / 1e3),
        "cpu_server_ms": cpu.server_ms.map(|v| (v * 1e3).round() / 1e3),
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
            return Err(format!("`--record {path}`: the file must end in .csv or .jsonl"));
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
