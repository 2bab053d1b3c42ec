//! `mdlc eval`: every metric on the real rcssservermj with a known outcome (a standing robot
//! walks, sidesteps and turns at 0, an untouched ball travels 0 m, a robot placed lying has
//! fallen at once and does not stand up by standing still), and the usage errors. The real
//! SimSpark's are in simspark.rs.

use crate::support::{mdlc, one_server_at_a_time, root, server_executable, shown};
use serde_json::Value;
use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// `mdlc eval ARGS --format json` on the managed server: its result object.
fn eval_json(args: &[&str]) -> Value {
    server_executable();
    let _one = one_server_at_a_time();
    let o = mdlc(&[&["eval"][..], args, &["--format", "json", "--jobs", "1"]].concat(), None);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "mdlc eval {args:?}: {stderr}");
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not one JSON object ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn values(v: &Value) -> Vec<f64> {
    v["values"].as_array().expect("values").iter().map(|x| x.as_f64().expect("a number")).collect()
}

const STAND: &str = "examples/t1/stand.xml";

#[test]
fn a_standing_robot_walks_sidesteps_and_turns_at_zero() {
    for (metric, limit) in [("walk", 0.01), ("side", 0.01), ("turn", 0.5)] {
        let v = eval_json(&[STAND, "--metric", metric, "--runs", "2", "--duration", "5"]);
        assert_eq!((v["metric"].as_str(), v["runs"].as_u64(), v["falls"].as_u64()), (Some(metric), Some(2), Some(0)), "{v}");
        let got = values(&v);
        assert_eq!(got.len(), 2, "{v}");
        assert!(got.iter().all(|x| x.abs() < limit), "{metric}: {got:?}");
        // The window is from 2 s to the end, the runs' seeds 1 and 2.
        let d = &v["details"][1];
        assert_eq!((d["seed"].as_u64(), d["window_s"][0].as_f64()), (Some(2), Some(2.0)), "{v}");
        assert!(d["oscillation_deg_s"].as_f64().is_some_and(|o| o < 20.0), "{d}");
    }
}

#[test]
fn a_placed_ball_that_is_not_touched_travels_zero_and_a_kicked_one_metres() {
    let v = eval_json(&[STAND, "--metric", "kick", "--runs", "1", "--duration", "2", "--ball", "1", "0"]);
    assert_eq!(v["unit"].as_str(), Some("m"));
    let got = values(&v);
    assert_eq!(got.len(), 1, "{v}");
    assert!(got[0] < 0.01, "{v}");
    // The same measure of a real kick from the ball's default place (docs/behaviors.md: 4.35 m),
    // so that a measure that is always 0 fails.
    let v = eval_json(&["examples/nao/kick.xml", "--metric", "kick", "--runs", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] > 2.0, "{v}");
}

/// `mdlc eval ARGS --format json` started, its standard error read line by line into `lines`.
fn eval_child(args: &[&str]) -> (Child, Arc<Mutex<Vec<String>>>) {
    server_executable();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .args([&["eval"][..], args, &["--format", "json"]].concat())
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mdlc starts");
    let lines = Arc::new(Mutex::new(Vec::new()));
    let (err, seen) = (child.stderr.take().unwrap(), lines.clone());
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            seen.lock().unwrap().push(line);
        }
    });
    (child, lines)
}

/// Waits at most `limit` for `child`; its exit code and standard output (read after it ended).
fn finish(child: &mut Child, limit: Duration) -> (Option<i32>, String) {
    let began = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if began.elapsed() > limit {
            let _ = child.kill();
            panic!("mdlc eval did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut out = String::new();
    child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
    (status.code(), out)
}

/// The pids of the servers mdlc said it started (`started rcssservermj (pid N, …`).
fn server_pids(lines: &Mutex<Vec<String>>) -> Vec<i32> {
    let lines = lines.lock().unwrap();
    lines.iter().filter_map(|l| l.strip_prefix("started rcssservermj (pid ")?.split(',').next()?.parse().ok()).collect()
}

#[test]
fn a_server_killed_during_an_eval_is_started_again_and_no_run_is_lost() {
    let _one = one_server_at_a_time();
    let (mut child, lines) = eval_child(&["examples/nao/side_walk_left.xml", "--metric", "side", "--runs", "16", "--jobs", "2"]);
    let began = Instant::now();
    while server_pids(&lines).len() < 2 {
        assert!(began.elapsed() < Duration::from_secs(60) && child.try_wait().unwrap().is_none(), "two servers: {:?}", lines.lock().unwrap());
        std::thread::sleep(Duration::from_millis(50));
    }
    // Two seconds in, runs are under way on both: a run of 12 s takes about 1.5 s of wall time
    // here, so the 8 runs each server has keep it busy well past the kill on a faster machine.
    std::thread::sleep(Duration::from_secs(2));
    let pid = server_pids(&lines)[0];
    // SAFETY: kill(2) on a server the mdlc this test started started, and has not reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGKILL) }, 0, "server {pid} still running: {:?}", lines.lock().unwrap());
    let (code, out) = finish(&mut child, Duration::from_secs(300));
    let err = lines.lock().unwrap().join("\n");
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
    assert_eq!((v["runs"].as_u64(), v["asked"].as_u64(), v["stopped"].as_str()), (Some(16), Some(16), None), "{v}");
    assert_eq!(v["restarts"].as_array().map(Vec::len), Some(1), "{v}");
    // Every run is measured once, seeds 1 to 16 in order.
    let seeds: Vec<u64> = v["details"].as_array().unwrap().iter().map(|d| d["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds, (1..=16).collect::<Vec<_>>(), "{v}");
    assert_eq!(values(&v).len(), 16, "{v}");
    assert!(err.contains("a server failed and was started again"), "{err}");
    assert_eq!(server_pids(&lines).len(), 3, "a third server: {err}");
}

#[test]
fn ctrl_c_during_an_eval_prints_the_runs_that_were_measured() {
    let _one = one_server_at_a_time();
    let (mut child, lines) = eval_child(&[STAND, "--metric", "walk", "--runs", "50", "--jobs", "1", "--duration", "2", "--from", "0"]);
    let began = Instant::now();
    while server_pids(&lines).is_empty() {
        assert!(began.elapsed() < Duration::from_secs(60) && child.try_wait().unwrap().is_none(), "a server: {:?}", lines.lock().unwrap());
        std::thread::sleep(Duration::from_millis(50));
    }
    // A 2 s run takes well under a second of wall time here; after 10 s some have finished.
    std::thread::sleep(Duration::from_secs(10));
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: kill(2) on the mdlc this test started, which has not been reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let (code, out) = finish(&mut child, Duration::from_secs(60));
    let err = lines.lock().unwrap().join("\n");
    assert_eq!(code, Some(130), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
    let runs = v["runs"].as_u64().unwrap();
    assert!((1..50).contains(&runs), "{v}");
    assert_eq!((v["stopped"].as_str(), values(&v).len() as u64), (Some("interrupted"), runs), "{v}");
    assert!(err.contains("error: interrupted"), "{err}");
}

#[test]
fn a_robot_placed_lying_has_fallen_at_once_and_standing_still_does_not_get_it_up() {
    let v = eval_json(&[STAND, "--metric", "catch", "--start", "face-down", "--runs", "1", "--duration", "1"]);
    let got = values(&v);
    assert!(got.len() == 1 && got[0] <= 0.1, "{v}");
    assert_eq!(v["details"][0]["fell"]["how"].as_str(), Some("face"), "{v}");
    let v = eval_json(&[STAND, "--metric", "getup", "--start", "face-up", "--runs", "1", "--duration", "2"]);
    assert_eq!(values(&v), Vec::<f64>::new(), "{v}");
    assert_eq!(v["details"][0]["note"].as_str(), Some("the robot did not stand up"), "{v}");
    assert_eq!(v["mean"], Value::Null);
}

#[test]
fn the_nao_walks_forward_and_sideways_as_measured() {
    // docs/eval.md: 0.474 ± 0.002 m/s over 10 runs at the NAO file's gains; the corrected side
    // walk −0.138 m/s at kp 10 (SimSpark: 0.495 and 0.14).
    let v = eval_json(&["examples/nao/pfs_forward_walk.xml", "--metric", "walk", "--runs", "1", "--param", "kp=3"]);
    assert_eq!((v["robot"].as_str(), v["falls"].as_u64()), (Some("nao"), Some(0)), "{v}");
    assert!((0.42..0.53).contains(&values(&v)[0]), "{v}");
    let v = eval_json(&["examples/nao/side_walk_right.xml", "--metric", "side", "--runs", "1", "--param", "kp=10"]);
    assert_eq!(v["falls"].as_u64(), Some(0), "{v}");
    assert!((-0.16..-0.12).contains(&values(&v)[0]), "{v}");
}

#[test]
fn fcps_front_get_up_stands_the_nao_in_under_a_second() {
    // docs/eval.md: 0.92 ± 0.01 s over 4 runs, to FCP's crouched stance.
    let v = eval_json(&["tests/data/fcpcodebase/r0/Get_Up_Front.xml", "--metric", "getup", "--runs", "1", "--duration", "4"]);
    let got = values(&v);
    assert!(got.len() == 1 && (0.5..1.5).contains(&got[0]), "{v}");
    let h = &v["details"][0]["torso_height_m"];
    assert!(h["min"].as_f64().unwrap() < 0.2 && h["max"].as_f64().unwrap() > 0.27, "{v}");
}

#[test]
fn usage_errors_come_before_any_server_starts() {
    let walk = "examples/nao/pfs_forward_walk.xml";
    insta::assert_snapshot!("simspark_without_monitor", shown(&["eval", walk, "--metric", "walk", "--protocol", "simspark", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!(
        "managed_server_and_protocol_disagree",
        shown(&["eval", walk, "--metric", "walk", "--server", "simspark", "--protocol", "rcssmj"], None)
    );
    insta::assert_snapshot!(
        "jobs_with_server",
        shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1", "--monitor", "127.0.0.1:2", "--jobs", "2"], None)
    );
    insta::assert_snapshot!("server_without_monitor", shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!("no_metric", shown(&["eval", walk], None));
    insta::assert_snapshot!("bad_from", shown(&["eval", walk, "--metric", "walk", "--from", "-1"], None));
}

#[test]
fn one_run_is_said_as_one_with_no_spread() {
    let _one = one_server_at_a_time();
    server_executable();
    let o = mdlc(&["eval", STAND, "--metric", "walk", "--runs", "1", "--duration", "4"], None);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("eval: 1 run of ") && out.contains(", 1 run of 4 s from"), "{err}{out}");
    let summary = out.lines().find(|l| l.starts_with("forward velocity:")).unwrap_or_default();
    assert!(summary.contains("m/s (1 run), falls 0 of 1") && !summary.contains('±'), "{out}");
}
