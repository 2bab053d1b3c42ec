//! `mdlc run`, the acceptance tests of issue 4: the T1 examples on real rcssservermj servers
//! (each test starts its own, on loopback ports, and they run one at a time), the `mdlc` binary
//! end to end (managed server, `--record`, `--plot`, a server killed mid-run), and the agent
//! against fake SimSpark and rcssservermj servers that replay the recorded sessions of
//! tests/data/recordings and check every message the agent sends. The real-server tests need
//! `scripts/setup-python` (they fail, never skip, when the server is missing).

use super::support::{one_server_at_a_time, read_frame, recordings, root, send_frame, Scratch};
use mdlc::agent::{self, Control, Cycle, Options, RunError, Summary};
use mdlc::bc::Verified;
use mdlc::robot::Robot;
use mdlc::server::{ManagedServer, ServerOptions};
use mdlc::vm::{Config, Engine, CYCLE};
use std::io::Read;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

// ---- behaviors and robots ----

pub(crate) fn robot(name: &str) -> Robot {
    Robot::builtin(name).unwrap_or_else(|| panic!("no built-in robot {name}"))
}

/// A behavior file of the repository, checked, compiled and verified for `robot`.
fn program(rel: &str, robot: &Robot) -> Verified {
    let (rel, params) = rel.split_once(' ').unwrap_or((rel, ""));
    let params = params
        .split_whitespace()
        .map(|p| {
            let (name, value) = p.split_once('=').expect("NAME=VALUE");
            mdlc::lower::Given { name: name.into(), value: value.parse().expect("a number") }
        })
        .collect();
    let bytes = std::fs::read(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let checked = mdlc::driver::check(&bytes, robot, &mdlc::driver::Options { params, ..Default::default() });
    assert!(!checked.diags.iter().any(|d| d.is_error()), "{rel} has errors: {:?}", checked.diags);
    let motion = checked.motion.unwrap_or_else(|| panic!("{rel}: no motion"));
    let p = mdlc::bc::compile::compile(&motion, robot).unwrap_or_else(|e| panic!("{rel}: {e}"));
    mdlc::bc::load::verify(p).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The engine as `mdlc run` configures it for the robot's server.
fn engine(main: &str, prep: Option<&str>, robot: &Robot) -> Engine {
    let config = Config { start: agent::start_for(robot.server.protocol), ..Config::default() };
    Engine::new(program(main, robot), prep.map(|p| program(p, robot)), config)
}

fn joint(robot: &Robot, name: &str) -> usize {
    robot.joints.iter().position(|j| j.name == name).unwrap_or_else(|| panic!("no joint {name}"))
}

// ---- what the observer keeps of a run ----

#[derive(Default)]
struct Trace {
    time: Vec<f64>,
    /// The server's time stamp.
    stamp: Vec<f64>,
    /// Ground-truth torso height, m.
    z: Vec<f64>,
    /// Torso up axis, z component (1 upright).
    up: Vec<f64>,
    angle: Vec<Vec<f64>>,
    target: Vec<Vec<f64>>,
    active: Vec<Vec<bool>>,
}

impl Trace {
    fn add(&mut self, c: &Cycle) {
        self.time.push(c.time);
        self.stamp.push(c.perception.time.unwrap_or(f64::NAN));
        self.z.push(c.perception.pos.map_or(f64::NAN, |p| p[2]));
        self.up.push(c.perception.quat.map_or(f64::NAN, |[_, x, y, _]| 1.0 - 2.0 * (x * x + y * y)));
        self.angle.push(c.sensors.joints.clone());
        self.target.push(c.commands.joints.iter().map(|j| j.target).collect());
        self.active.push(c.commands.joints.iter().map(|j| j.active).collect());
    }

    /// Cycle indices with `from ≤ time ≤ to`.
    fn between(&self, from: f64, to: f64) -> impl Iterator<Item = usize> + '_ {
        (0..self.time.len()).filter(move |&i| self.time[i] >= from - 1e-9 && self.time[i] <= to + 1e-9)
    }

    fn at(&self, t: f64) -> usize {
        self.between(t, f64::INFINITY).next().unwrap_or_else(|| panic!("no cycle at {t} s"))
    }

    fn min_z(&self, from: f64, to: f64) -> (f64, f64) {
        self.between(from, to).map(|i| (self.z[i], self.time[i])).fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
    }
}

// ---- real servers ----

fn start_server() -> ManagedServer {
    ManagedServer::start(&ServerOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn t1_options(control: Control, duration: Option<f64>) -> Options {
    Options {
        team: "MdlcRun".into(),
        unum: 1,
        beam: None,
        control: Some(control),
        duration,
        // A server that stops answering fails the run after this long: no test hangs.
        timeout: Duration::from_secs(10),
    }
}

/// `main` (after `prep`) on the T1 on a fresh real rcssservermj, the whole run observed.
fn on_real_server(main: &str, prep: Option<&str>, control: Control, duration: Option<f64>) -> (Summary, Trace) {
    on_real_server_as("t1", main, prep, control, duration)
}

/// `main` (after `prep`) on the built-in robot `name` on a fresh real rcssservermj.
fn on_real_server_as(name: &str, main: &str, prep: Option<&str>, control: Control, duration: Option<f64>) -> (Summary, Trace) {
    let _one = one_server_at_a_time();
    let t1 = robot(name);
    let mut engine = engine(main, prep, &t1);
    let mut server = start_server();
    let stream = TcpStream::connect_timeout(&server.agent_addr(), Duration::from_secs(5)).expect("connect to the agent port");
    let mut trace = Trace::default();
    let wall = Instant::now();
    let summary = agent::run(stream, &t1, &mut engine, &t1_options(control, duration), &|| false, &mut |c| trace.add(c))
        .unwrap_or_else(|e| panic!("{main}: {e}\n{}", server.log_tail(20)));
    let wall = wall.elapsed().as_secs_f64();
    server.check_running().unwrap_or_else(|e| panic!("the server died during {main}: {e}"));
    eprintln!(
        "{main} ({control:?}): {} cycles in {wall:.2} s wall ({:.1}x real time), missed {} late {} malformed {}; height {:?} m; fell {:?}; tracking {:?}; cost per cycle mean {:.0} µs max {:.0} µs",
        summary.cycles,
        summary.time / wall,
        summary.missed,
        summary.late,
        summary.malformed,
        summary.height,
        summary.fell,
        summary.tracking,
        summary.cycle_cost_us.0,
        summary.cycle_cost_us.1
    );
    assert!(server.stop().unwrap_or_else(|e| panic!("{e}")).success(), "a clean shutdown");
    // Every perception was answered with a tick; the sync server never stepped without us.
    assert_eq!(trace.time.len() as u64, summary.cycles);
    let jumps: Vec<(usize, f64, f64)> = (1..trace.stamp.len())
        .filter(|&i| (trace.stamp[i] - trace.stamp[i - 1] - CYCLE).abs() > 0.005)
        .map(|i| (i, trace.stamp[i - 1], trace.stamp[i]))
        .collect();
    assert_eq!((summary.missed, summary.malformed, summary.held), (0, 0, 0), "{summary:?}; stamp steps other than 0.02 s: {jumps:?}");
    for (i, t) in trace.time.iter().enumerate() {
        assert!((t - i as f64 * CYCLE).abs() < 1e-9, "cycle {i} at {t} s");
    }
    (summary, trace)
}

/// Stand: 10 s of simulated time, the torso never below 0.6 m, upright at the end.
#[test]
fn the_t1_stands_for_ten_simulated_seconds_on_the_real_server() {
    let (s, tr) = on_real_server("examples/t1/stand.xml", None, Control::Position, Some(10.0));
    assert_eq!(s.cycles, 501, "0 to 10 s at 20 ms");
    assert!((s.time - 10.0).abs() < 1e-9 && !s.ended && !s.interrupted, "{s:?}");
    assert_eq!(s.fell, None, "the summary says it fell");
    let (lo, at) = tr.min_z(0.0, 10.0);
    eprintln!("stand: torso z {:.3} at 0 s, lowest {lo:.3} at {at:.2} s, {:.3} at 10 s; up_z at 10 s {:.4}", tr.z[0], tr.z[500], tr.up[500]);
    assert!(lo > 0.6, "the torso went down to {lo} m at {at} s");
    // The summary's range is the observed one from 0.5 s on (the spawn's drop left out).
    let (slo, shi) = s.height.expect("rcssservermj gives the torso height");
    let settled = tr.between(0.5, 10.0).map(|i| tr.z[i]);
    let (olo, ohi) = settled.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
    assert!((slo - olo).abs() < 1e-12 && (shi - ohi).abs() < 1e-12, "the summary's range {slo}..{shi} is not the observed {olo}..{ohi}");
    // Still, upright, at the standing height of rcssservermj.md §10.1 for the last 5 s.
    let last: Vec<f64> = tr.between(5.0, 10.0).map(|i| tr.z[i]).collect();
    let spread = last.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - last.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread < 0.005 && (0.63..0.67).contains(&tr.z[500]), "torso {:.3} m, moved {spread:.4} m in the last 5 s", tr.z[500]);
    assert!(tr.up[500] > 5f64.to_radians().cos(), "tilted: up_z {}", tr.up[500]);
    let t1 = robot("t1");
    for knee in ["LKnee", "RKnee"] {
        let a = tr.angle[500][joint(&t1, knee)];
        assert!((a - 22.9).abs() < 3.0, "{knee} at {a}° for 22.9°");
    }
}

/// Largest |target − angle| of joint `j` over `cycles`, comparing the angle `lag` cycles later
/// with the target (rcssservermj's parallel loop shows an action two perceptions later, §6).
fn worst_error(tr: &Trace, j: usize, cycles: impl Iterator<Item = usize>, lag: usize) -> (f64, f64) {
    cycles.filter(|&i| i + lag < tr.time.len()).map(|i| ((tr.target[i][j] - tr.angle[i + lag][j]).abs(), tr.time[i])).fold((0.0, 0.0), |a, b| {
        if b.0 > a.0 {
            b
        } else {
            a
        }
    })
}

/// Squat after stand, in position control: the knee follows its target, the torso goes down
/// and back up, and the T1 stays on its feet (each slot starts from the last targets:
/// `agent::start_for`; from the measured, sagged angles it fell on its back at 4.3 s).
#[test]
fn the_t1_squats_down_and_up_and_stays_on_its_feet() {
    let (s, tr) = on_real_server("examples/t1/squat.xml", Some("examples/t1/stand.xml"), Control::Position, Some(6.0));
    let t1 = robot("t1");
    let knee = joint(&t1, "LKnee");
    // The squat's down slot ends at 3 s on the knee's target 52.9°, the up slot at 4 s on 22.9°.
    let bottom = tr.at(2.98);
    assert!((tr.target[bottom][knee] - 52.9).abs() < 0.5, "the knee's target at 2.98 s is {}", tr.target[bottom][knee]);
    assert!((tr.target[tr.at(4.0)][knee] - 22.9).abs() < 1e-6);
    // Tracking over the squat: raw, and two cycles late (an action shows in the perception two
    // cycles later, rcssservermj.md §6).
    let (raw, raw_at) = worst_error(&tr, knee, tr.between(2.3, 5.0), 0);
    let (lagged, lagged_at) = worst_error(&tr, knee, tr.between(2.3, 5.0), 2);
    eprintln!("squat: LKnee worst |target − angle| 2.3–5 s: {raw:.2}° at {raw_at:.2} s; against the target 2 cycles earlier {lagged:.2}° at {lagged_at:.2} s");
    assert!(lagged < 13.0 && raw < 15.0, "the knee does not follow: {raw}°, lagged {lagged}°");
    // Down and up.
    let z0 = tr.z[tr.at(2.0)];
    let (zmin, zmin_at) = tr.min_z(2.0, 3.5);
    let (up, _) = tr.min_z(5.0, 6.0);
    eprintln!("squat: torso {z0:.3} m at 2 s, lowest {zmin:.3} m at {zmin_at:.2} s, at least {up:.3} m over 5–6 s");
    assert!(z0 - zmin > 0.04, "the torso went down only {:.3} m", z0 - zmin);
    assert!(up - zmin > 0.03 && up > 0.63, "the torso did not come back up: {zmin} → {up} m");
    assert_eq!(s.fell, None, "the T1 fell");
}

/// Wave after stand: the elbow swings by about its ±30° amplitude and the T1 keeps standing.
#[test]
fn the_t1_waves_on_the_real_server_and_the_elbow_really_swings() {
    let (s, tr) = on_real_server("examples/t1/wave.xml", Some("examples/t1/stand.xml"), Control::Position, Some(5.0));
    assert_eq!(s.fell, None);
    let (lowest, _) = tr.min_z(0.0, 5.0);
    assert!(lowest > 0.6, "torso down to {lowest} m");
    let t1 = robot("t1");
    let elbow = joint(&t1, "RElbowYaw");
    let span = |v: Vec<f64>| (v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    // Two whole periods after the arm came up (the wave starts at 2 s).
    let (tlo, thi) = span(tr.between(3.0, 5.0).map(|i| tr.target[i][elbow]).collect());
    let (lo, hi) = span(tr.between(3.0, 5.0).map(|i| tr.angle[i][elbow]).collect());
    let (lagged, _) = worst_error(&tr, elbow, tr.between(3.0, 5.0), 2);
    eprintln!(
        "wave: RElbowYaw target {tlo:.2}..{thi:.2}°, measured {lo:.2}..{hi:.2}° (peak-to-peak {:.2}° of 60°), worst error two cycles late {lagged:.2}°",
        hi - lo
    );
    assert!(thi - tlo > 59.0, "the target swings {tlo}..{thi}");
    assert!((0.9 * 60.0..1.15 * 60.0).contains(&(hi - lo)), "measured peak-to-peak {}° for ±30°", hi - lo);
    assert!((lo + hi) / 2.0 > 85.0 && (lo + hi) / 2.0 < 95.0, "centred on 90°: {lo}..{hi}");
    assert!(lagged < 4.0, "{lagged}°");
}

/// Velocity control (`kp = 0`, `dq = ω` of the agent's PID, the server's gain pd.kp / Kp) holds
/// the T1 up as position control does: stand for 5 s, then the squat.
#[test]
fn velocity_control_stands_and_squats_the_t1() {
    let (s, tr) = on_real_server("examples/t1/squat.xml", Some("examples/t1/stand.xml"), Control::Velocity, Some(6.0));
    let t1 = robot("t1");
    let knee = joint(&t1, "LKnee");
    // The commands reach the joints: the knees bend towards their target from the spawn's 0°.
    let half = tr.at(0.5);
    eprintln!("velocity: at 0.5 s knee {:.2}° for {:.2}°; summary fell {:?}, height {:?}", tr.angle[half][knee], tr.target[half][knee], s.fell, s.height);
    assert!(tr.angle[half][knee] > 2.0, "the knee has not moved: {}", tr.angle[half][knee]);
    let (lagged, at) = worst_error(&tr, knee, tr.between(1.5, 5.0), 2);
    eprintln!("velocity: LKnee worst error two cycles late over 1.5–5 s: {lagged:.2}° at {at:.2} s");
    assert!(lagged < 15.0, "the knee does not follow: {lagged}°");
    assert_eq!(s.fell, None, "the T1 fell");
    let (lo, _) = s.height.unwrap();
    assert!(lo > 0.55, "the torso went down to {lo} m");
}

/// The K1 stands on its measured `pd` gains (robots/k1.toml): it spawns with the torso at
/// 1.00 m, drops onto its feet within 1 s, and from then on the torso stays above 0.52 m (it
/// settles at 0.542 m), upright, the knees near their target.
#[test]
fn the_k1_stands_for_ten_simulated_seconds_on_its_measured_gains() {
    let (s, tr) = on_real_server_as("k1", "examples/k1/stand.xml", None, Control::Position, Some(10.0));
    assert_eq!(s.cycles, 501, "0 to 10 s at 20 ms");
    assert_eq!(s.fell, None, "the summary says it fell");
    let (lo, at) = tr.min_z(1.0, 10.0);
    eprintln!("k1 stand: torso z {:.3} at 0 s, lowest {lo:.3} at {at:.2} s over 1–10 s, {:.3} at 10 s; up_z at 10 s {:.4}", tr.z[0], tr.z[500], tr.up[500]);
    assert!(lo > 0.52, "the torso went down to {lo} m at {at} s");
    assert!(tr.up[500] > 3f64.to_radians().cos(), "tilted: up_z {}", tr.up[500]);
    let k1 = robot("k1");
    for knee in ["LKnee", "RKnee"] {
        let a = tr.angle[500][joint(&k1, knee)];
        assert!((a - 22.9).abs() < 3.0, "{knee} at {a}° for 22.9°");
    }
}

/// The K1 squats after the stand: over the squat (2–5 s) the knee is never more than 5° from its
/// target (measured: 3.4°), the torso goes down at least 3 cm and comes back, and it does not fall.
#[test]
fn the_k1_squats_and_its_knee_follows_the_target_within_5_degrees() {
    let (s, tr) = on_real_server_as("k1", "examples/k1/squat.xml", Some("examples/k1/stand.xml"), Control::Position, Some(6.0));
    let k1 = robot("k1");
    let knee = joint(&k1, "LKnee");
    assert!((tr.target[tr.at(2.98)][knee] - 52.9).abs() < 0.5, "the knee's target at 2.98 s is {}", tr.target[tr.at(2.98)][knee]);
    let (raw, raw_at) = worst_error(&tr, knee, tr.between(2.0, 5.0), 0);
    let z0 = tr.z[tr.at(2.0)];
    let (zmin, zmin_at) = tr.min_z(2.0, 4.0);
    let (up, _) = tr.min_z(5.0, 6.0);
    eprintln!("k1 squat: LKnee worst |target − angle| 2–5 s {raw:.2}° at {raw_at:.2} s; torso {z0:.3} m at 2 s, lowest {zmin:.3} m at {zmin_at:.2} s, at least {up:.3} m over 5–6 s");
    assert!(raw < 5.0, "the knee is {raw}° off its target at {raw_at} s");
    assert!(z0 - zmin > 0.03, "the torso went down only {:.3} m", z0 - zmin);
    assert!(up - zmin > 0.03, "the torso did not come back up: {zmin} → {up} m");
    assert_eq!(s.fell, None, "the K1 fell");
}

// ---- the binary ----

fn mdlc_run(args: &[&str], dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .arg("run")
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mdlc starts")
}

/// Waits at most `limit` for `child`; kills it (by its own handle) and fails if it is still running.
fn wait_bounded(child: &mut Child, limit: Duration, what: &str) -> (ExitStatus, Duration) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for mdlc") {
            return (status, start.elapsed());
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: mdlc still running after {limit:?}");
        }
        thread::sleep(Duration::from_millis(10));
    }
}

fn output(child: &mut Child) -> (String, String) {
    let (mut out, mut err) = (String::new(), String::new());
    child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    (out, err)
}

/// `mdlc run stand.xml --duration 2 --record out.csv --plot out.svg` on the managed server.
#[test]
fn mdlc_run_on_the_managed_server_prints_the_summary_and_writes_the_record_and_the_plot() {
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-cli");
    let stand = root().join("examples/t1/stand.xml");
    let mut child = mdlc_run(&[stand.to_str().unwrap(), "--duration", "2", "--record", "out.csv", "--plot", "out.svg"], &dir.0);
    let (status, took) = wait_bounded(&mut child, Duration::from_secs(60), "a 2 s stand");
    let (out, err) = output(&mut child);
    eprintln!("mdlc run (took {:.2} s):\n{out}{err}", took.as_secs_f64());
    assert_eq!(status.code(), Some(0), "{err}");
    // Standard error: the server's start only (no progress line: it is not a terminal).
    let err_lines: Vec<&str> = err.lines().collect();
    assert_eq!(err_lines.len(), 1, "{err}");
    assert!(err_lines[0].starts_with("started rcssservermj (pid "), "{err}");
    // Standard output: the summary, line by line.
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 10, "{out}");
    assert!(lines[0].starts_with("ran ") && lines[0].ends_with(": 101 cycles, 2.00 s of behavior time (duration reached)"), "{out}");
    // Late cycles (an action more than 10 ms after its perception) depend on the machine's load.
    let late = lines[1].strip_prefix("  cycles missed 0, late ").and_then(|r| r.strip_suffix(", malformed perceptions 0, non-finite values held 0"));
    assert!(late.is_some_and(|n| n.parse::<u64>().is_ok()), "{out}");
    assert_eq!(lines[2], "  the robot did not fall");
    assert!(lines[3].starts_with("  torso height after 0.5 s: 0.6") && lines[3].ends_with(" m"), "{out}");
    assert!(lines[6].starts_with("  tracking error after 0.5 s: RMS ") && lines[6].contains("°, max "), "{out}");
    assert!(lines[7].starts_with("  per cycle: mean "), "{out}");
    let ms = |line: &str, prefix: &str| -> f64 {
        let v = line.strip_prefix(prefix).and_then(|r| r.strip_suffix(" ms")).unwrap_or_else(|| panic!("`{line}`"));
        v.parse().unwrap_or_else(|_| panic!("`{line}`"))
    };
    // mdlc's own CPU over 101 cycles: a few ms per hundred cycles in a debug build, far from
    // the seconds of the Python set-up or the server.
    let agent = ms(lines[8], "  CPU agent (mdlc) ");
    let server = ms(lines[9], "  CPU server ");
    assert!(agent > 0.0 && agent < 1000.0, "{out}");
    assert!(server > agent, "{out}");

    let csv = std::fs::read_to_string(dir.0.join("out.csv")).expect("the record");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let t1 = robot("t1");
    assert_eq!(header.len(), 1 + 3 * t1.joints.len() + 15, "{header:?}");
    assert_eq!(header[0], "time_s");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 101, "one row per cycle, 0 to 2 s");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (z, knee_t, knee_a) = (col("pos_z"), col("LKnee_target_deg"), col("LKnee_actual_deg"));
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len(), "row {i}");
        let num = |k: usize| r[k].parse::<f64>().unwrap_or_else(|_| panic!("row {i} column {}: `{}`", header[k], r[k]));
        assert!((num(0) - i as f64 * CYCLE).abs() < 1e-9, "row {i} at {}", r[0]);
        assert!(num(z) > 0.6, "row {i}: torso at {} m", r[z]);
        assert!(num(knee_t).is_finite() && num(knee_a).is_finite());
    }
    let last = &rows[100];
    let knee = last[knee_a].parse::<f64>().unwrap();
    assert!((knee - 22.9).abs() < 3.0, "the knee at 2 s: {knee}°");

    let svg = std::fs::read_to_string(dir.0.join("out.svg")).expect("the plot");
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"), "{}", &svg[..svg.len().min(200)]);
    // One panel per joint the stand moves (12 of 23), and a note naming the 11 it holds still.
    let panels: Vec<&str> = t1.joints.iter().map(|j| j.name.as_str()).filter(|n| svg.contains(&format!("\n{n}\n"))).collect();
    assert_eq!(
        panels,
        [
            "LShoulderPitch",
            "LShoulderRoll",
            "LElbowYaw",
            "RShoulderPitch",
            "RShoulderRoll",
            "RElbowYaw",
            "LHipPitch",
            "LKnee",
            "LAnklePitch",
            "RHipPitch",
            "RKnee",
            "RAnklePitch"
        ]
    );
    assert!(svg.contains("11 panels left out (commanded but held still): HeadYaw, HeadPitch,"), "the note");
}

/// `mdlc run --robot k1 --format json`: the summary is one JSON object on standard output, with
/// every field docs/servers.md describes, and the K1 stands.
#[test]
fn mdlc_run_format_json_prints_one_object_and_the_k1_runs_from_the_command_line() {
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-json");
    let stand = root().join("examples/k1/stand.xml");
    let mut child = mdlc_run(&[stand.to_str().unwrap(), "--robot", "k1", "--duration", "3", "--format", "json"], &dir.0);
    let (status, _) = wait_bounded(&mut child, Duration::from_secs(60), "a 3 s K1 stand");
    let (out, err) = output(&mut child);
    eprintln!("mdlc run --format json:\n{out}{err}");
    assert_eq!(status.code(), Some(0), "{err}");
    assert_eq!(out.lines().count(), 1, "one line: {out}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    let keys: Vec<&str> = v.as_object().expect("an object").keys().map(String::as_str).collect();
    let mut want = vec![
        "file",
        "files",
        "robot",
        "cycles",
        "time_s",
        "main_start_s",
        "end",
        "missed",
        "late",
        "malformed",
        "held",
        "fell",
        "torso_height_m",
        "velocity_m_s",
        "oscillation_deg_s",
        "tracking",
        "parts",
        "ball",
        "cycle_us",
        "cpu_agent_ms",
        "cpu_server_ms",
    ];
    want.sort_unstable();
    assert_eq!(keys, want, "the fields (serde_json keeps them sorted)");
    assert_eq!((v["robot"].as_str(), v["cycles"].as_u64(), v["end"].as_str()), (Some("k1"), Some(151), Some("duration")), "{v}");
    assert_eq!((v["missed"].as_u64(), v["malformed"].as_u64()), (Some(0), Some(0)), "{v}");
    assert!(v["main_start_s"].is_number(), "no --prep: the main behavior starts with the run: {v}");
    assert!(v["fell"].is_null(), "the K1 fell: {v}");
    // Standing at about 0.54 m: the spawn at 1.00 m, before the robot landed, is left out.
    let (lo, hi) = (v["torso_height_m"]["min"].as_f64().unwrap(), v["torso_height_m"]["max"].as_f64().unwrap());
    assert!(lo > 0.52 && lo < 0.56 && hi < 0.58, "{v}");
    // One behavior, one part; no ball.
    assert_eq!(v["files"].as_array().map(Vec::len), Some(1), "{v}");
    assert_eq!((v["parts"][0]["file"].as_str(), v["parts"][0]["from_s"].as_f64()), (v["file"].as_str(), Some(0.0)), "{v}");
    assert!(v["ball"].is_null() && v["parts"][0]["ball_m"].is_null(), "{v}");
    let tr = &v["tracking"];
    assert_eq!(tr["after_s"].as_f64(), Some(0.5), "{v}");
    let (rms, max) = (tr["rms_deg"].as_f64().unwrap(), tr["max_deg"].as_f64().unwrap());
    assert!(rms > 0.0 && rms <= max && max < 15.0 && tr["at_s"].as_f64().unwrap() >= 0.5, "{v}");
    assert!(tr["joint"].is_string(), "{v}");
    assert_eq!(
        tr["judgment"].as_str(),
        Some(if rms < 2.0 {
            "close"
        } else if rms < 6.0 {
            "fair"
        } else {
            "loose"
        }),
        "{v}"
    );
    let agent = v["cpu_agent_ms"].as_f64().unwrap();
    assert!(agent > 0.0 && agent < 1000.0 && v["cpu_server_ms"].as_f64().unwrap() > agent, "{v}");
}

/// `mdlc run walk.xml kick.xml --switch-after 3 --ball F L`: the walk hands over to the kick
/// after 3 s, and the summary says what each did and where the ball went.
#[test]
fn mdlc_run_walks_then_kicks_and_says_what_each_did_and_how_far_the_ball_went() {
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-walk-kick");
    let (walk, kick) = (root().join("examples/nao/pfs_forward_walk.xml"), root().join("examples/nao/kick.xml"));
    let (walk, kick) = (walk.to_str().unwrap(), kick.to_str().unwrap());
    let mut child = mdlc_run(&[walk, kick, "--switch-after", "3", "--ball", "4", "0", "--format", "json"], &dir.0);
    let (status, _) = wait_bounded(&mut child, Duration::from_secs(120), "a walk then a kick");
    let (out, err) = output(&mut child);
    eprintln!("mdlc run walk kick:\n{out}{err}");
    assert_eq!(status.code(), Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    assert_eq!(v["files"], serde_json::json!([walk, kick]), "{v}");
    assert_eq!(v["end"].as_str(), Some("ended"), "the kick ends by itself: {v}");
    let parts = v["parts"].as_array().expect("parts");
    assert_eq!(parts.len(), 2, "{v}");
    let num = |p: &serde_json::Value, k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    // The walk from 0 to 3 s, the kick from then to the run's end, which lasts about 2.1 s.
    assert_eq!((parts[0]["file"].as_str(), num(&parts[0], "from_s")), (Some(walk), 0.0), "{v}");
    assert!((num(&parts[0], "to_s") - 3.0).abs() < 1e-6 && num(&parts[1], "from_s") == num(&parts[0], "to_s"), "{v}");
    assert!((num(&parts[1], "to_s") - num(&parts[1], "from_s") - 2.1).abs() < 0.2, "{v}");
    // The walk goes forward (about 1.9 m in 3 s), the kick stays near where it began.
    assert!(num(&parts[0]["moved_m"], "forward") > 1.0, "{v}");
    assert!(num(&parts[1]["moved_m"], "forward").abs() < num(&parts[0]["moved_m"], "forward"), "{v}");
    // The ball, 4 m ahead, is placed there: 2 m from the start at x = -2, beside the y axis.
    let placed: Vec<f64> = v["ball"]["placed_m"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((placed[0] - 2.0).abs() < 1e-9 && placed[1].abs() < 1e-9 && (placed[2] - 0.11).abs() < 1e-9, "{v}");
    // Each part says how far the ball went, and their sum is the ball's distance.
    let sum: f64 = parts.iter().map(|p| num(p, "ball_m")).sum();
    assert!((sum - num(&v["ball"], "distance_m")).abs() < 1e-9, "{v}");
}

/// `mdlc run kick.xml --ball`: the ball is placed at the kicking foot, followed until it stops,
/// and goes as far as eval measures (docs/behaviors.md: 4.3 m on rcssservermj).
#[test]
fn mdlc_run_ball_places_the_ball_at_the_foot_and_follows_it_until_it_stops() {
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-kick-ball");
    let kick = root().join("examples/nao/kick.xml");
    let mut child = mdlc_run(&[kick.to_str().unwrap(), "--ball"], &dir.0);
    let (status, _) = wait_bounded(&mut child, Duration::from_secs(120), "a kick with a ball");
    let (out, err) = output(&mut child);
    eprintln!("mdlc run kick --ball:\n{out}{err}");
    assert_eq!(status.code(), Some(0), "{err}");
    let line = |prefix: &str| out.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}`: {out}"));
    let part = line(&format!("  {} 0.00–", kick.display()));
    let went: f64 = part.rsplit_once("the ball went ").and_then(|(_, r)| r.strip_suffix(" m")).and_then(|d| d.parse().ok()).unwrap_or_else(|| panic!("{part}"));
    assert!((3.8..5.0).contains(&went), "{out}");
    let placed = line("  ball placed at (-1.760, -0.055) m; followed ");
    assert!(placed.ends_with(" s after the behaviors ended, until it stopped"), "{out}");
    // The judgment of the tracking error comes with it.
    assert!(line("  tracking error after 0.5 s: RMS ").contains(", loose: the joints lag their targets"), "{out}");
}

#[test]
fn every_nao_type_runs_by_name_on_the_managed_server() {
    // From a scratch directory: the built-in model is written out by mdlc, not read from the
    // checkout. The corrected side walk at kp 10 steps right on every type.
    let walk = root().join("examples/nao/side_walk_right.xml");
    for robot in ["nao", "nao1", "nao2", "nao3", "nao4"] {
        let _one = one_server_at_a_time();
        let dir = Scratch::new(robot);
        let mut child = mdlc_run(&[walk.to_str().unwrap(), "--robot", robot, "--duration", "2", "--param", "kp=10", "--format", "json"], &dir.0);
        let (status, _) = wait_bounded(&mut child, Duration::from_secs(60), "a 2 s NAO side walk");
        let (out, err) = output(&mut child);
        assert_eq!(status.code(), Some(0), "{robot}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
        assert_eq!((v["robot"].as_str(), v["cycles"].as_u64(), v["missed"].as_u64()), (Some(robot), Some(101), Some(0)), "{v}");
        assert!(v["fell"].is_null(), "{robot} fell: {v}");
        let lateral = v["velocity_m_s"]["lateral"].as_f64().unwrap();
        assert!((-0.25..-0.05).contains(&lateral), "{robot}: {v}");
    }
}

/// On a terminal (standard error a pseudo-terminal here) the run shows a progress line, rewritten
/// in place, and erases it before the summary, which goes to standard output.
#[test]
fn on_a_terminal_mdlc_run_shows_a_progress_line_and_erases_it() {
    use std::os::fd::{FromRawFd, OwnedFd};
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-tty");
    let (mut master, mut slave) = (0, 0);
    // SAFETY: openpty writes two new descriptors into the given ints; no name, no settings.
    let r = unsafe { libc::openpty(&mut master, &mut slave, std::ptr::null_mut(), std::ptr::null(), std::ptr::null()) };
    assert_eq!(r, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors are fresh and owned by nothing else.
    let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    let stand = root().join("examples/t1/stand.xml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .args(["run", stand.to_str().unwrap(), "--duration", "3"])
        .current_dir(&dir.0)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::from(slave))
        .spawn()
        .expect("mdlc starts");
    // The terminal's side, read until mdlc (the only holder of the other side) exits.
    let reader = thread::spawn(move || {
        let mut tty = std::fs::File::from(master);
        let mut got = Vec::new();
        let mut buf = [0u8; 4096];
        // Reading fails with EIO once the other side is closed.
        while let Ok(n) = tty.read(&mut buf) {
            if n == 0 {
                break;
            }
            got.extend_from_slice(&buf[..n]);
        }
        String::from_utf8_lossy(&got).into_owned()
    });
    let (status, _) = wait_bounded(&mut child, Duration::from_secs(60), "a 3 s stand on a terminal");
    let mut out = String::new();
    child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
    let err = reader.join().expect("the terminal reader");
    eprintln!("terminal: {err:?}");
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(out.starts_with("ran ") && out.contains("151 cycles"), "the summary on stdout: {out}");
    // Each redraw goes back to the line's start and erases it (indicatif pads the line to the
    // terminal's width).
    let updates: Vec<&str> = err.split("\r\x1b[2K").map(|p| p.trim_end_matches([' ', '\r'])).filter(|p| p.starts_with("running: ")).collect();
    assert!(!updates.is_empty(), "no progress line: {err:?}");
    for u in &updates {
        assert!(u.contains(" s simulated, cycle ") && u.ends_with("no fall"), "{u:?}");
    }
    assert!(err.trim_end_matches(['\r', '\n']).ends_with("\r\x1b[2K"), "the line is erased at the end: {err:?}");
}

/// A server killed in the middle of a run: mdlc exits with 3 at once and says why.
#[test]
fn a_server_killed_mid_run_makes_mdlc_exit_3_promptly() {
    let _one = one_server_at_a_time();
    let dir = Scratch::new("run-kill");
    let mut server = start_server();
    let addr = server.agent_addr().to_string();
    let stand = root().join("examples/t1/stand.xml");
    let mut child = mdlc_run(&[stand.to_str().unwrap(), "--server", &addr, "--duration", "3600"], &dir.0);
    // Wait until the robot is in the game and a few hundred cycles have run.
    let console = server.workdir().join("console.log");
    let joined = Instant::now();
    while !std::fs::read_to_string(&console).unwrap_or_default().contains("Player mdlc #1 joined the game.") {
        assert!(joined.elapsed() < Duration::from_secs(20), "mdlc never joined:\n{}", server.log_tail(20));
        assert!(child.try_wait().unwrap().is_none(), "mdlc ended early: {:?}", output(&mut child));
        thread::sleep(Duration::from_millis(20));
    }
    thread::sleep(Duration::from_millis(500));
    assert!(child.try_wait().unwrap().is_none(), "mdlc must still be running: {:?}", output(&mut child));
    let pid = libc::pid_t::try_from(server.pid()).unwrap();
    // SAFETY: kill(2) on the pid of the server this test started and has not reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGKILL) }, 0);
    let (status, took) = wait_bounded(&mut child, Duration::from_secs(15), "after the server was killed");
    let (_, err) = output(&mut child);
    eprintln!("mdlc exited {:?} {:.3} s after the SIGKILL:\n{err}", status.code(), took.as_secs_f64());
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(took < Duration::from_secs(2), "took {took:?}");
    assert!(err.contains("error: the connection to the server failed"), "{err}");
    assert!(!err.contains("ran "), "no summary after a lost server: {err}");
    // The server is gone (the socket closes a moment before the process can be reaped).
    let status = server.stop().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(std::os::unix::process::ExitStatusExt::signal(&status), Some(libc::SIGKILL), "{status}");
}

// ---- fake servers replaying the recorded sessions ----

/// The server's messages of a recording, in order.
pub(crate) fn server_messages(name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(recordings().join(name)).expect("the recording is readable");
    text.lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("one JSON object per line"))
        .filter(|v| v["dir"] == "server")
        .map(|v| v["msg"].as_str().expect("a msg string").to_string())
        .collect()
}

/// A fake server on 127.0.0.1: for each message the agent sends it answers with the next of
/// `replies`, and closes the connection after the agent's message that follows the last one.
/// The thread returns every message the agent sent.
fn fake_server(replies: Vec<String>) -> (SocketAddr, JoinHandle<Vec<String>>) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    let addr = listener.local_addr().unwrap();
    let handle = thread::spawn(move || {
        let (mut sock, _) = listener.accept().expect("the agent connects");
        sock.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let mut got = Vec::new();
        let mut replies = replies.into_iter();
        while let Some(msg) = read_frame(&mut sock) {
            assert!(!msg.is_empty(), "the agent sent an empty frame");
            got.push(String::from_utf8(msg).expect("agent messages are ASCII"));
            let Some(reply) = replies.next() else { break };
            if send_frame(&mut sock, reply.as_bytes()).is_err() {
                break;
            }
        }
        got
    });
    (addr, handle)
}

/// The agent against a fake server: its result, what it sent, the observed cycles.
pub(crate) fn against_fake(robot: &Robot, main: &str, replies: Vec<String>, opts: &Options) -> (Result<Summary, RunError>, Vec<String>, usize) {
    let (result, sent, times) = against_fake_after(robot, None, main, replies, opts);
    (result, sent, times.len())
}

/// [`against_fake`] with a preparation behavior; the time of every observed cycle.
fn against_fake_after(
    robot: &Robot,
    prep: Option<&str>,
    main: &str,
    replies: Vec<String>,
    opts: &Options,
) -> (Result<Summary, RunError>, Vec<String>, Vec<f64>) {
    let mut engine = engine(main, prep, robot);
    let (addr, server) = fake_server(replies);
    let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(5)).expect("connect to the fake server");
    let mut times = Vec::new();
    let result = agent::run(stream, robot, &mut engine, opts, &|| false, &mut |c| times.push(c.time));
    let sent = server.join().expect("the fake server ran");
    (result, sent, times)
}

#[test]
fn the_summary_says_when_the_main_behavior_started_after_its_preparation() {
    let nao = crate::support::nao_on_simspark();
    let replies = server_messages("simspark_nao_bend.jsonl");
    // Without --prep the main behavior starts at the run's first cycle.
    let (result, _, times) = against_fake_after(&nao, None, BEND, replies.clone(), &nao_options());
    assert_eq!(result.unwrap_or_else(|e| panic!("{e}")).main_start, Some(times[0]));
    // FCP's Flip as the preparation: two 0.30 s slots, 15 cycles each; the main behavior's first
    // tick is the 31st.
    let flip = "tests/data/fcpcodebase/common/Flip.xml";
    let (result, _, times) = against_fake_after(&nao, Some(flip), BEND, replies, &nao_options());
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.main_start, Some(times[30]), "{:?}", &times[..32]);
    assert!((times[30] - times[0] - 0.6).abs() < 1e-9);
}

/// The nodes of an agent message, each as its tokens (no nesting in actions except `init`).
pub(crate) fn nodes(msg: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut depth = 0;
    let mut current = String::new();
    for c in msg.chars() {
        match c {
            '(' if depth == 0 => {
                depth = 1;
                current.clear();
            }
            '(' => {
                depth += 1;
                current.push(' ');
            }
            ')' if depth == 1 => {
                depth = 0;
                out.push(current.split(' ').filter(|t| !t.is_empty()).map(String::from).collect());
            }
            ')' => {
                depth -= 1;
                current.push(' ');
            }
            c if depth > 0 => current.push(c),
            c => panic!("`{c}` outside a node in {msg}"),
        }
    }
    assert_eq!(depth, 0, "unbalanced: {msg}");
    out
}

pub(crate) fn nao_options() -> Options {
    Options { team: "MdlcFake".into(), unum: 3, beam: None, control: Some(Control::Position), duration: Some(3.0), timeout: Duration::from_secs(10) }
}

const BEND: &str = "examples/nao/bend_stretch.step";

/// Every message after the handshake: a hinge velocity for each of the 22 NAO joints, in the
/// robot file's order, finite and within its speed in rad/s, then `(syn)`.
fn check_simspark_cycle(nao: &Robot, msg: &str) -> Vec<f64> {
    let nodes = nodes(msg);
    assert_eq!(nodes.len(), nao.joints.len() + 1, "{msg}");
    assert_eq!(nodes.last().unwrap(), &["syn"], "{msg}");
    nao.joints
        .iter()
        .zip(&nodes)
        .map(|(j, n)| {
            assert_eq!((n.len(), n[0].as_str()), (2, j.effector.as_str()), "{msg}");
            let w: f64 = n[1].parse().unwrap_or_else(|_| panic!("`{}` in {msg}", n[1]));
            // 351.77°/s = 6.13955 rad/s, written with 4 decimals.
            assert!(w.is_finite() && w.abs() <= j.max_speed.to_radians() + 5e-5, "{} at {w} rad/s", j.effector);
            w
        })
        .collect()
}

#[test]
fn the_nao_runs_bend_stretch_against_a_fake_simspark_replaying_the_recording() {
    let nao = crate::support::nao_on_simspark();
    let replies = server_messages("simspark_nao_bend.jsonl");
    assert_eq!(replies.len(), 201);
    let (result, sent, ticks) = against_fake(&nao, BEND, replies, &nao_options());
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    // Handshake: the robot file's scene, then after the first perception the team.
    assert_eq!(nao.server.model, "rsg/agent/nao/nao_hetero.rsg 0");
    assert_eq!(sent[0], "(scene rsg/agent/nao/nao_hetero.rsg 0)");
    assert_eq!(sent[1], "(init (unum 3)(teamname MdlcFake))(syn)");
    // 3 s: 151 ticks, one message each; the recording's clock steps by exactly 0.02 s.
    assert_eq!((s.cycles, ticks, sent.len()), (151, 151, 153), "{s:?}");
    assert_eq!((s.missed, s.malformed, s.late), (0, 0, 0), "{s:?}");
    assert!((s.time - 3.0).abs() < 1e-9);
    let first = check_simspark_cycle(&nao, &sent[2]);
    for m in &sent[3..] {
        check_simspark_cycle(&nao, m);
    }
    // The bend moves only hip pitch, knee and ankle pitch (ids 6–11), with the script's sign:
    // thigh forward +, knee bending −, toes up +; every other joint is inactive (0).
    for (j, w) in first.iter().enumerate() {
        match j {
            6 | 7 | 10 | 11 => assert!(*w > 0.1, "joint {j}: {w}"),
            8 | 9 => assert!(*w < -0.1, "joint {j}: {w}"),
            _ => assert_eq!(*w, 0.0, "joint {j}"),
        }
    }
}

/// A perception the parser refuses (cut in half) in the middle of the run.
#[test]
fn a_malformed_perception_is_counted_and_answered_with_the_last_action_without_a_tick() {
    let nao = crate::support::nao_on_simspark();
    let mut replies = server_messages("simspark_nao_bend.jsonl");
    // Reply k answers agent message k: the scene (0), the init (1), then tick k − 1's action.
    let bad = 60;
    let cut = replies[bad].len() / 2;
    replies[bad].truncate(cut);
    let (result, sent, ticks) = against_fake(&nao, BEND, replies, &nao_options());
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.malformed, 1);
    assert_eq!(s.missed, 0, "the server stepped; no cycle was missed");
    // The same 3 s of server time, one perception without a tick.
    assert_eq!((s.cycles, ticks, sent.len()), (150, 150, 153), "{s:?}");
    assert_eq!(sent[bad + 1], sent[bad], "the answer to the malformed perception is the last action again");
    assert_ne!(sent[bad], sent[bad - 1], "(the actions around it differ, so the repeat is not a coincidence)");
    for m in &sent[2..] {
        check_simspark_cycle(&nao, m);
    }
}

/// The first perception lacks the left knee: the robot is not the robot file's.
#[test]
fn a_perception_missing_a_joint_at_the_start_is_a_robot_mismatch_before_any_command() {
    let nao = crate::support::nao_on_simspark();
    let mut replies = server_messages("simspark_nao_bend.jsonl");
    let knee = "(HJ (n llj4) (ax -0.00))";
    assert!(replies[0].contains(knee));
    replies[0] = replies[0].replace(knee, "");
    let (result, sent, ticks) = against_fake(&nao, BEND, replies, &nao_options());
    match result {
        Err(RunError::RobotMismatch(m)) => assert!(m.contains("LKnee (perceptor `llj4`)"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(ticks, 0);
    assert_eq!(sent, ["(scene rsg/agent/nao/nao_hetero.rsg 0)"], "nothing but the scene was sent");
}

#[test]
fn the_server_closing_the_connection_is_server_gone() {
    let nao = crate::support::nao_on_simspark();
    let replies: Vec<String> = server_messages("simspark_nao_bend.jsonl").into_iter().take(40).collect();
    let start = Instant::now();
    let (result, sent, ticks) = against_fake(&nao, BEND, replies, &nao_options());
    match result {
        Err(RunError::ServerGone(m)) => assert!(m.contains("the server closed the connection"), "{m}"),
        other => panic!("{other:?}"),
    }
    // 40 perceptions: the init's and 39 ticks; then the close, seen at once.
    assert_eq!((ticks, sent.len()), (39, 41));
    assert!(start.elapsed() < Duration::from_secs(5));
}

/// The agent against a fake rcssservermj replaying the recorded T1 squat.
#[test]
fn the_t1_agent_sends_init_then_one_full_joint_action_per_perception_to_a_fake_rcssservermj() {
    let t1 = robot("t1");
    let replies = server_messages("rcssservermj_t1_squat.jsonl");
    assert_eq!(replies.len(), 250);
    let opts = Options { duration: Some(4.0), ..t1_options(Control::Position, None) };
    let (result, sent, ticks) = against_fake(&t1, "examples/t1/squat.xml", replies, &opts);
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sent[0], "(init T1 MdlcRun 1)");
    assert_eq!((s.cycles, ticks, sent.len()), (201, 201, 202), "{s:?}");
    assert_eq!((s.missed, s.malformed), (0, 0), "the recording's truncated stamps are not missed cycles");
    let effectors: Vec<&str> = t1.joints.iter().map(|j| j.effector.as_str()).collect();
    for (k, msg) in sent[1..].iter().enumerate() {
        assert!(!msg.is_empty(), "an empty frame at cycle {k}");
        let nodes = nodes(msg);
        // Exactly the 23 effectors, once each, in order; every node is a 6-element joint action.
        let heads: Vec<&str> = nodes.iter().map(|n| n[0].as_str()).collect();
        assert_eq!(heads, effectors, "cycle {k}: {msg}");
        for (n, j) in nodes.iter().zip(&t1.joints) {
            assert_eq!(n.len(), 6, "cycle {k}: {n:?}");
            let v: Vec<f64> = n[1..].iter().map(|x| x.parse().unwrap_or_else(|_| panic!("cycle {k}: `{x}`"))).collect();
            assert!(v.iter().all(|x| x.is_finite()), "cycle {k}: {n:?}");
            let pd = j.pd.unwrap();
            assert_eq!((v[2], v[3], v[4]), (pd.kp, pd.kd, 0.0), "cycle {k}: the robot file's gains, no torque: {n:?}");
            assert!(v[0] >= j.min - 1e-3 && v[0] <= j.max + 1e-3, "cycle {k}: {n:?} outside {}..{}", j.min, j.max);
        }
    }
}

/// A malformed first perception on rcssservermj: in sync mode the server needs one message per
/// cycle, so the agent answers `(syn)` (there is no action yet), then runs normally.
#[test]
fn a_malformed_first_perception_is_answered_with_syn() {
    let t1 = robot("t1");
    let mut replies = server_messages("rcssservermj_t1_squat.jsonl");
    replies[0] = "(time (now 817.15))(GS (t 0.0)(pm BeforeKickOff)(HJ (n q_hj1)(ax".into();
    let opts = Options { duration: Some(1.0), ..t1_options(Control::Position, None) };
    let (result, sent, ticks) = against_fake(&t1, "examples/t1/stand.xml", replies, &opts);
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(&sent[..2], ["(init T1 MdlcRun 1)", "(syn)"]);
    assert_eq!((s.malformed, s.missed, s.cycles, ticks), (1, 0, 51, 51), "{s:?}");
    assert!(sent[2..].iter().all(|m| nodes(m).len() == t1.joints.len()));
}

#[test]
fn without_ground_truth_a_fall_is_dated_from_its_first_tilted_cycle_and_called_an_estimate() {
    // The recorded NAO session, lying face down from the 80th perception on: SimSpark's torso
    // frame has y forward, so its accelerometer reads −g along y (docs/robots/nao.md).
    let nao = crate::support::nao_on_simspark();
    let mut replies = server_messages("simspark_nao_bend.jsonl");
    let acc = |m: &str| m.find("(ACC (n torso) (a ").map(|i| (i, i + m[i..].find("))").unwrap() + 2));
    for r in replies.iter_mut().skip(80) {
        if let Some((a, b)) = acc(r) {
            r.replace_range(a..b, "(ACC (n torso) (a 0.10 -9.70 0.40))");
        }
    }
    let (result, _, times) = against_fake_after(&nao, None, BEND, replies, &nao_options());
    let s = result.unwrap_or_else(|e| panic!("{e}"));
    let (t, how) = s.fell.expect("a fall");
    assert_eq!(how, mdlc::metrics::Fall::Face);
    assert!(s.fall_estimated);
    // Perception 80 is observed cycle 79 (perception 0 is answered by joining the team): the fall
    // is dated there, not ten cycles later when it is sure.
    assert!((t - times[79]).abs() < 1e-9, "fell at {t}, tilted from {}", times[79]);
}
