//! The real SimSpark (rcssserver3d 0.7.3, built from third_party/simspark by
//! scripts/setup-simspark): the managed server's lifecycle, a run's handshake and sync, and
//! `mdlc eval`'s known outcomes on it (a standing NAO walks 0 m/s, an untouched ball travels
//! 0 m, a NAO laid down has fallen at once, the thesis's walk at kp 3), a run the referee
//! disturbs, refused; the library's behaviors tuned for SimSpark and FCP's get-ups (run as FCP's
//! runtime runs them) against Table 7.19 there; `mdlc compare` between SimSpark and the model.

use crate::support::{mdlc, one_server_at_a_time, read_frame, send_frame, simspark};
use mdlc::net::monitor::{MonitorClient, MonitorOptions};
use mdlc::net::perception::Side;
use mdlc::robot::Protocol;
use mdlc::server::{Kind, ManagedServer, ServerOptions};
use serde_json::Value;
use std::net::TcpStream;
use std::path::Path;
use std::time::Duration;

const STAND: &str = "examples/nao/stand.xml";
const WALK: &str = "examples/nao/pfs_forward_walk.xml";

fn start() -> ManagedServer {
    simspark();
    ManagedServer::start(&ServerOptions { kind: Kind::Simspark, ..ServerOptions::default() }).unwrap_or_else(|e| panic!("{e}"))
}

/// `mdlc ARGS --format json`: its one JSON object (exit 0 asserted).
fn json(args: &[&str]) -> Value {
    let o = mdlc(&[args, &["--format", "json"]].concat(), None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "mdlc {args:?}: {stderr}");
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not one JSON object ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

/// `mdlc eval ARGS` on one managed SimSpark.
fn eval(args: &[&str]) -> Value {
    simspark();
    let _one = one_server_at_a_time();
    json(&[&["eval"][..], args, &["--server", "simspark", "--jobs", "1"]].concat())
}

fn values(v: &Value) -> Vec<f64> {
    v["values"].as_array().expect("values").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn file(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn the_managed_simspark_runs_in_sync_from_its_scratch_home_and_stops_by_its_pid() {
    let _one = one_server_at_a_time();
    let mut server = start();
    let dir = server.workdir().to_path_buf();
    // Its own copies of the scripts, edited; the installed ones are untouched.
    let spark = file(&dir, "init/spark.rb");
    assert!(spark.contains("\n$agentSyncMode = true\n") && spark.contains("\n$threadedAgentControl = false\n"), "{spark}");
    assert!(spark.contains("\n$serverMultiThreadedMode = false\n"), "{spark}");
    assert!(file(&dir, "rcssserver3d.rb").contains("\n$enableRealTimeMode = false\n"));
    assert!(file(&dir, "naosoccersim.rb").contains("addSoccerVar('BeamNoiseXY',0.0)"));
    let installed = std::fs::read_to_string(simspark().prefix.join("share/simspark/spark.rb")).unwrap();
    assert!(installed.contains("\n$agentSyncMode = false\n"), "the installed spark.rb is not edited");
    // HOME is the scratch directory: the server copied its init script into ~/.simspark.
    assert!(dir.join(".simspark/spark.rb").is_file());
    assert!(server.agent_addr().ip().is_loopback() && server.monitor_addr().ip().is_loopback());
    // The monitor port speaks: its first frame is the game state and a full scene graph.
    let mut monitor = TcpStream::connect(server.monitor_addr()).unwrap();
    monitor.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let first = String::from_utf8(read_frame(&mut monitor).expect("a first frame")).unwrap();
    assert!(first.contains("(play_modes BeforeKickOff") && first.contains("(RSG"), "{}", &first[..first.len().min(300)]);
    let pid = server.pid();
    assert!(Path::new(&format!("/proc/{pid}")).exists());
    let status = server.stop().unwrap();
    assert!(status.code().is_some(), "ended by SIGINT, not killed: {status}");
    assert!(!Path::new(&format!("/proc/{pid}")).exists(), "the server's process is gone");
    assert!(!dir.exists(), "the scratch directory is removed");
}

#[test]
fn a_run_does_the_handshake_keeps_the_sync_and_measures_the_walk_from_the_monitor() {
    simspark();
    let _one = one_server_at_a_time();
    // As the thesis's walk was measured on SimSpark: beamed to (−10, 0), 12 s, kp 3 (the
    // thesis: 0.5055 m/s).
    let v = json(&["run", WALK, "--server", "simspark", "--param", "kp=3", "--duration", "12", "--beam", "-10", "0", "0"]);
    assert_eq!((v["cycles"].as_u64(), v["missed"].as_u64(), v["malformed"].as_u64()), (Some(601), Some(0), Some(0)), "{v}");
    assert_eq!(v["fell"], Value::Null, "{v}");
    let forward = v["velocity_m_s"]["forward"].as_f64().expect("a velocity from the monitor's ground truth");
    assert!((0.42..0.56).contains(&forward), "{v}");
    let h = &v["torso_height_m"];
    assert!(h["min"].as_f64().unwrap() > 0.3 && h["max"].as_f64().unwrap() < 0.42, "{v}");
}

#[test]
fn a_run_with_a_ball_kicks_it_as_far_as_eval_measures_and_a_walk_hands_over_to_the_kick() {
    simspark();
    let _one = one_server_at_a_time();
    // docs/behaviors.md: kick_simspark.xml's ball goes 4.020 ± 0.000 m under eval.
    let v = json(&["run", "examples/nao/kick_simspark.xml", "--server", "simspark", "--ball"]);
    let d = v["ball"]["distance_m"].as_f64().expect("the ball's distance");
    assert!((3.8..4.3).contains(&d), "{v}");
    // Placed at the right foot, 0.17 m ahead and 0.055 m right of the start at (-2, 0).
    assert_eq!(v["ball"]["placed_m"], serde_json::json!([-1.83, -0.055, 0.042]), "{v}");
    assert!(v["ball"]["followed_s"].as_f64().unwrap() > 0.0 && v["fell"].is_null(), "{v}");
    assert!(v["ball"]["goal"].is_null(), "{v}");
    // Placed 3 m before the opponents' goal line (x = 15), beyond the half a beam keeps to, it
    // scores.
    let v = json(&["run", "examples/nao/kick_simspark.xml", "--server", "simspark", "--ball", "--at", "12", "0", "0"]);
    assert_eq!(v["ball"]["goal"].as_str(), Some("Goal_Left"), "{v}");
    // A walk for 2 s, then the same kick: each part is measured from the monitor.
    let v = json(&["run", WALK, "examples/nao/kick_simspark.xml", "--server", "simspark", "--param", "kp=3", "--switch-after", "2"]);
    let parts = v["parts"].as_array().expect("parts");
    assert_eq!(parts.len(), 2, "{v}");
    let forward = |k: usize| parts[k]["moved_m"]["forward"].as_f64().unwrap_or_else(|| panic!("part {k}: {v}"));
    assert!(forward(0) > 0.3 && forward(1).abs() < forward(0), "{v}");
    assert_eq!((parts[1]["from_s"].as_f64(), parts[1]["file"].as_str()), (Some(2.0), Some("examples/nao/kick_simspark.xml")), "{v}");
}

#[test]
fn a_standing_nao_walks_zero_and_leaves_an_untouched_ball_where_it_lies() {
    let v = eval(&[STAND, "--metric", "walk", "--runs", "2", "--duration", "4"]);
    assert_eq!((v["protocol"].as_str(), v["falls"].as_u64(), v["refused"].as_u64()), (Some("simspark"), Some(0), Some(0)), "{v}");
    let got = values(&v);
    assert!(got.len() == 2 && got.iter().all(|x| x.abs() < 0.01), "{v}");
    let v = eval(&[STAND, "--metric", "kick", "--runs", "1", "--duration", "2", "--ball", "1", "0"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] < 0.01, "{v}");
}

#[test]
fn a_nao_laid_down_has_fallen_at_once_and_standing_still_does_not_get_it_up() {
    for (start, how) in [("face-down", "face"), ("face-up", "back")] {
        let v = eval(&[STAND, "--metric", "catch", "--start", start, "--runs", "1", "--duration", "1"]);
        let got = values(&v);
        assert!(got.len() == 1 && got[0] <= 0.1, "{start}: {v}");
        assert_eq!(v["details"][0]["fell"]["how"].as_str(), Some(how), "{v}");
    }
    let v = eval(&[STAND, "--metric", "getup", "--start", "face-up", "--runs", "1", "--duration", "2"]);
    assert_eq!(values(&v), Vec::<f64>::new(), "{v}");
    assert_eq!(v["details"][0]["note"].as_str(), Some("the robot did not stand up"), "{v}");
}

#[test]
fn the_thesis_walk_at_kp_3_is_measured_by_eval_as_by_a_run() {
    // docs/eval.md: 0.466 ± 0.034 m/s over 10 runs from eval's placement; the walk is chaotic
    // (runs curve by up to 6°/s either way, and in earlier measurements about one in five
    // curved more, at 0.3–0.4 m/s, or fell), so the best of five is checked.
    let v = eval(&[WALK, "--metric", "walk", "--runs", "5", "--param", "kp=3"]);
    assert_eq!(v["refused"].as_u64(), Some(0), "{v}");
    let got = values(&v);
    let best = got.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(got.len() == 5 && (0.42..0.56).contains(&best), "{v}");
}

#[test]
fn a_run_in_which_the_referee_moves_the_robot_is_refused() {
    simspark();
    let _one = one_server_at_a_time();
    let server = start();
    let (agent, monitor) = (server.agent_addr().to_string(), server.monitor_addr().to_string());
    // Walking along +x from half a metre before the centre line: the test's own monitor
    // connection sets the play mode back to BeforeKickOff while the robot crosses it, so the
    // referee moves it back into its own half, then sets PlayOn again.
    let args = ["eval", WALK, "--metric", "walk", "--protocol", "simspark", "--server", &agent, "--monitor", &monitor, "--runs", "1", "--duration", "6"];
    let args: Vec<String> = [&args[..], &["--param", "kp=3", "--at", "-0.5", "0", "0", "--format", "json"]].concat().iter().map(|a| a.to_string()).collect();
    let running = std::thread::spawn(move || mdlc(&args.iter().map(String::as_str).collect::<Vec<_>>(), None));
    let watch = MonitorClient::connect(server.monitor_addr(), Protocol::Simspark, &MonitorOptions::default()).unwrap();
    let crossed = watch.wait_for(Duration::from_secs(60), |s| s.play_time.is_some_and(|t| t > 1.0) && s.robot(Side::Left, 1).is_some_and(|r| r.pos[0] > 0.05));
    let mut trainer = TcpStream::connect(server.monitor_addr()).unwrap();
    assert!(crossed.is_ok(), "the robot did not cross the centre line: {crossed:?}");
    send_frame(&mut trainer, b"(playMode BeforeKickOff)").unwrap();
    let moved = watch.wait_for(Duration::from_secs(10), |s| s.robot(Side::Left, 1).is_some_and(|r| r.pos[0] < -0.5));
    send_frame(&mut trainer, b"(playMode PlayOn)").unwrap();
    assert!(moved.is_ok(), "the referee did not move the robot: {moved:?}");
    let o = running.join().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((v["refused"].as_u64(), v["mean"].as_f64()), (Some(1), None), "{v}");
    let why = v["details"][0]["refused"].as_str().unwrap_or_default();
    assert!(why.contains("the server moved the robot"), "{v}");
    drop(server);
}

#[test]
fn eval_agrees_with_a_ground_truth_computed_without_mdlc() {
    simspark();
    let _one = one_server_at_a_time();
    // scripts/simspark-eval-truth: eval on one SimSpark while scripts/simspark-truth (Python,
    // no code of mdlc's) records the same runs through a second monitor connection.
    for (args, within) in
        [(&["examples/nao/kick.xml", "--metric", "kick", "--runs", "2"][..], 0.1), (&[WALK, "--metric", "walk", "--runs", "2", "--param", "kp=3"][..], 0.02)]
    {
        let o = std::process::Command::new("bash")
            .arg(crate::support::root().join("scripts/simspark-eval-truth"))
            .args(args)
            .env("MDLC", env!("CARGO_BIN_EXE_mdlc"))
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{args:?}: {out}{}", String::from_utf8_lossy(&o.stderr));
        let last = out.lines().find(|l| l.starts_with("mean")).unwrap_or_else(|| panic!("no summary line: {out}"));
        let largest: f64 = last.split("largest difference ").nth(1).and_then(|r| r.split_whitespace().next()).and_then(|v| v.parse().ok()).unwrap();
        assert!(last.ends_with("over 2 runs") && largest <= within, "{args:?}: {out}");
    }
}

#[test]
fn a_simspark_that_is_not_built_gets_one_line_saying_how_to_build_it() {
    let missing = std::env::temp_dir().join(format!("mdlc-it-no-simspark-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .args(["run", STAND, "--server", "simspark"])
        .current_dir(crate::support::root())
        .env("MDLC_SIMSPARK", &missing)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let expected = format!(
        "error: SimSpark is not built: run `scripts/setup-simspark` in the repository root (once per machine, about 5 minutes), or set MDLC_SIMSPARK to its install prefix (looked at `{}`)\n",
        missing.display()
    );
    assert_eq!(stderr, expected);
}

#[test]
fn the_kick_tuned_on_simspark_beats_table_7_19_there() {
    // docs/behaviors.md: 4.020 ± 0.000 m, 0 falls in 10 runs; the thesis's kick went 2.92 m.
    let v = eval(&["examples/nao/kick_simspark.xml", "--metric", "kick", "--runs", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] >= 2.92, "{v}");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
}

#[test]
fn fcps_get_ups_stand_as_on_fcps_runtime_from_the_zero_pose_and_with_a_behavior_after_them() {
    // docs/behaviors.md: as FCP's Get_Up runs them, from its pose Zero; the back get-up with
    // Zero_Bent_Knees at once after it (FCP's agent goes on to its walk) stands in 10 of 10 at
    // 0.94 s and stays up; without a behavior after it, the robot tips over backwards (0 of 10).
    let back = "tests/data/fcpcodebase/r0/Get_Up_Back.xml";
    let common = ["--metric", "getup", "--runs", "2", "--prep", "examples/nao/fcp/zero.xml"];
    let dir = crate::support::Scratch::new("simspark-getup-records");
    let records = dir.0.join("runs");
    let records = records.to_str().unwrap();
    let v = eval(&[&[back, "--start", "face-up", "--then", "examples/nao/fcp/zero_bent_knees.xml", "--record", records][..], &common].concat());
    let got = values(&v);
    assert!(got.len() == 2 && got.iter().all(|t| *t <= 3.2), "{v}");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
    assert!(v["details"][0].get("progress").is_none(), "one that stood has its value: {v}");
    // Each run's record for `mdlc view`: SimSpark's ground truth nearly every frame, and the
    // three behaviors' starts in the order they ran.
    let record = mdlc::view::Record::read(&format!("{records}/run-01.json")).unwrap();
    let known = record.frames.torso.iter().filter(|p| p.is_some()).count();
    assert!(known + 3 >= record.frames.t.len(), "{known} of {} frames have the torso", record.frames.t.len());
    let started: Vec<&str> = record.events.iter().filter(|e| e.kind == mdlc::view::EventKind::Behavior).map(|e| e.label.as_str()).collect();
    assert_eq!(started, ["examples/nao/fcp/zero.xml", back, "examples/nao/fcp/zero_bent_knees.xml"]);
    let v = eval(&[&[back, "--start", "face-up"][..], &common].concat());
    assert_eq!(values(&v), Vec::<f64>::new(), "{v}");
    // It came up to a crouch before it tipped over: far from lying (0), short of standing (1).
    for d in v["details"].as_array().unwrap() {
        let p = d["progress"].as_f64().expect("how near it came");
        assert!((0.5..1.0).contains(&p), "progress {p}: {v}");
    }
    let v = eval(&[&["tests/data/fcpcodebase/r0/Get_Up_Front.xml", "--start", "face-down"][..], &common].concat());
    let got = values(&v);
    assert!(got.len() == 2 && got.iter().all(|t| *t <= 3.2), "{v}");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
}

#[test]
fn the_walk_searched_on_simspark_beats_table_7_19_there_in_a_straight_line() {
    // docs/behaviors.md: 0.900 ± 0.044 m/s, 0 falls in 10 runs (at least 0.81 in each), lateral
    // 0.163 m/s on average; the thesis's walk went 0.5055 m/s.
    let v = eval(&["examples/nao/pfs_forward_walk_simspark.xml", "--metric", "walk", "--runs", "2"]);
    let got = values(&v);
    assert!(got.len() == 2 && got.iter().all(|s| *s >= 0.5055), "{v}");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
    let lateral: f64 = v["details"].as_array().expect("details").iter().map(|d| d["lateral_m_s"].as_f64().expect("a lateral velocity")).sum::<f64>() / 2.0;
    assert!(lateral.abs() < got.iter().sum::<f64>() / 2.0 / 3.0, "{v}");
}

#[test]
fn the_catch_tuned_on_simspark_falls_on_its_side_in_table_7_19s_time_there() {
    // docs/behaviors.md: 0.564 ± 0.031 s, 10 of 10 on the side (the thesis: 0.6 s).
    let v = eval(&["examples/nao/catch_left_simspark.xml", "--metric", "catch", "--runs", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] <= 0.62, "{v}");
    assert_eq!(v["details"][0]["fell"]["how"].as_str(), Some("side"), "{v}");
}

#[test]
fn the_front_get_up_for_simspark_stands_there() {
    // docs/behaviors.md: 0.97 ± 0.01 s, stands in 10 of 10, none falls; at the model's kp 15 it
    // never stands on SimSpark.
    let v = eval(&["examples/nao/get_up_front_simspark.xml", "--metric", "getup", "--runs", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] <= 3.2, "{v}");
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
}

#[test]
fn compare_sends_one_servers_commands_again_on_the_other_and_says_how_far_apart_the_robots_are() {
    // docs/robots.md: standing, SimSpark's commands hold the NAO still there, and on the model
    // the same commands let its ankles drift (a velocity servo does not hold a joint at zero
    // velocity as SimSpark's motors do): apart by about 1.4° in the first 0.5 s, 2.8° by 1 s.
    simspark();
    crate::support::server_executable();
    let _one = one_server_at_a_time();
    let v = json(&["compare", STAND, "--duration", "1"]);
    assert_eq!((v["from"].as_str(), v["to"].as_str()), (Some("simspark"), Some("rcssservermj")), "{v}");
    assert!(v["runs"].as_array().expect("runs").iter().all(|r| r["fell"].is_null()), "{v}");
    let windows = v["windows"].as_array().expect("windows");
    assert_eq!(windows.iter().map(|w| w["from_s"].as_f64().unwrap()).collect::<Vec<_>>(), [0.0, 0.5, 1.0], "{v}");
    let rms: Vec<f64> = windows[..2].iter().map(|w| w["joints_rms_deg"].as_f64().expect("an RMS")).collect();
    assert!(rms[0] > 0.0 && rms[0] < 3.0 && rms[1] > rms[0], "{v}");
    assert!(windows[0]["height_m"].as_f64().is_some_and(|h| h.abs() < 0.02), "{v}");
}

#[test]
fn the_super_kick_tuned_on_simspark_beats_table_7_19_there() {
    // docs/behaviors.md: 6.073 ± 0.033 m in 10 runs (the robot falls, as the thesis's does); the
    // thesis's super kick went 5.47 m.
    let v = eval(&["examples/nao/super_kick_simspark.xml", "--metric", "kick", "--runs", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] >= 5.47, "{v}");
}
