//! `mdlc eval`: every metric on the real rcssservermj with a known outcome (a standing robot
//! walks, sidesteps and turns at 0, an untouched ball travels 0 m, a robot placed lying has
//! fallen at once and does not stand up by standing still), the SimSpark path against a fake
//! SimSpark whose monitor port replays a recorded stream, and the usage errors.

use crate::run::server_messages;
use crate::support::{mdlc, one_server_at_a_time, read_frame, recordings, send_frame, server_executable, shown};
use serde_json::Value;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::mpsc;
use std::thread::{self, JoinHandle};
use std::time::Duration;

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
fn a_placed_ball_that_is_not_touched_travels_zero() {
    let v = eval_json(&[STAND, "--metric", "kick", "--runs", "1", "--duration", "2", "--ball", "1", "0"]);
    assert_eq!(v["unit"].as_str(), Some("m"));
    let got = values(&v);
    assert_eq!(got.len(), 1, "{v}");
    assert!(got[0] < 0.01, "{v}");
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

// ---- SimSpark: a fake server and a fake monitor port, replaying recordings ----

fn send(sock: &mut TcpStream, msg: &[u8]) -> bool {
    send_frame(sock, msg).is_ok()
}

fn receive(sock: &mut TcpStream) -> Option<String> {
    read_frame(sock).map(|b| String::from_utf8_lossy(&b).into_owned())
}

/// A fake SimSpark agent port answering each agent message with the next recorded perception,
/// and a fake monitor port that sends the recorded monitor stream, its header at once and then
/// one frame every second agent cycle (as SimSpark does). The monitor thread returns what the
/// monitor client sent.
fn fake_simspark() -> (SocketAddr, SocketAddr, JoinHandle<()>, JoinHandle<Vec<String>>) {
    let agent = TcpListener::bind("127.0.0.1:0").unwrap();
    let monitor = TcpListener::bind("127.0.0.1:0").unwrap();
    let (agent_addr, monitor_addr) = (agent.local_addr().unwrap(), monitor.local_addr().unwrap());
    // The recorded NAO is number 3 of its team; the monitor's robot is number 1.
    let perceptions: Vec<String> = server_messages("simspark_nao_bend.jsonl").into_iter().map(|m| m.replace("(unum 3)", "(unum 1)")).collect();
    let stream: Vec<String> = server_messages("simspark_monitor_nao_walk.jsonl");
    assert!(recordings().join("simspark_monitor_nao_walk.jsonl").exists());
    let (tick, ticks) = mpsc::channel::<()>();
    let agent_side = thread::spawn(move || {
        let (mut sock, _) = agent.accept().expect("the agent connects");
        sock.set_nodelay(true).unwrap();
        sock.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        for (i, p) in perceptions.iter().enumerate() {
            if receive(&mut sock).is_none() || !send(&mut sock, p.as_bytes()) {
                return;
            }
            if i % 2 == 1 && tick.send(()).is_err() {
                return;
            }
        }
    });
    let monitor_side = thread::spawn(move || {
        let (mut sock, _) = monitor.accept().expect("the monitor connects");
        sock.set_nodelay(true).unwrap();
        let mut reader = sock.try_clone().unwrap();
        let sent = thread::spawn(move || {
            let mut got = Vec::new();
            while let Some(m) = receive(&mut reader) {
                got.push(m);
            }
            got
        });
        let mut frames = stream.into_iter();
        if let Some(header) = frames.next() {
            send(&mut sock, header.as_bytes());
        }
        for frame in frames {
            if ticks.recv().is_err() || !send(&mut sock, frame.as_bytes()) {
                break;
            }
        }
        // The agent side is done: let the client's reader see the end.
        let _ = sock.shutdown(std::net::Shutdown::Both);
        sent.join().unwrap()
    });
    (agent_addr, monitor_addr, agent_side, monitor_side)
}

#[test]
fn on_simspark_eval_measures_a_walk_from_the_monitors_scene_graph() {
    let (agent, monitor, agent_side, monitor_side) = fake_simspark();
    let (agent, monitor) = (agent.to_string(), monitor.to_string());
    // Measured from the start: the recorded stream places the robot elsewhere about 2.6 s in.
    let args = [
        "eval",
        "examples/nao/pfs_forward_walk.xml",
        "--metric",
        "walk",
        "--protocol",
        "simspark",
        "--server",
        &agent,
        "--monitor",
        &monitor,
        "--runs",
        "1",
        "--duration",
        "1",
        "--from",
        "0",
        "--format",
        "json",
    ];
    let o = mdlc(&args, None);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    agent_side.join().unwrap();
    let sent = monitor_side.join().unwrap();
    // The recorded torso walks 1.091 m in 59 frames (2.36 s), 0.46 m/s, facing +x. The fake plays
    // the frames in real time, so the measured window (1.0–1.4 s seen) depends on the machine's
    // load, and the walk's speed over a window that short varies with it (0.525 m/s seen in CI).
    let forward = values(&v);
    assert!(forward.len() == 1 && (0.38..0.58).contains(&forward[0]), "{v}");
    assert_eq!((v["protocol"].as_str(), v["falls"].as_u64()), (Some("simspark"), Some(0)), "{v}");
    let lateral = v["details"][0]["lateral_m_s"].as_f64().unwrap();
    assert!(lateral.abs() < 0.05, "{v}");
    // The client asked for the full scene (from its reader thread, when the header came), and
    // the run placed the robot facing +x (SimSpark's −90) and the ball 8 m to its left.
    assert_eq!(sent.len(), 3, "{sent:?}");
    assert!(sent.contains(&"(reqfullstate)".to_string()), "{sent:?}");
    let placed: Vec<&String> = sent.iter().filter(|m| *m != "(reqfullstate)").collect();
    assert!(placed[0].starts_with("(agent (unum 1) (team Left) (move -2.0 0.0 0.387 -89."), "{sent:?}");
    assert!(placed[1].starts_with("(ball (pos -2.0"), "{sent:?}");
}

#[test]
fn usage_errors_come_before_any_server_starts() {
    let walk = "examples/nao/pfs_forward_walk.xml";
    insta::assert_snapshot!("simspark_without_monitor", shown(&["eval", walk, "--metric", "walk", "--protocol", "simspark", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!(
        "simspark_lying",
        shown(&["eval", walk, "--metric", "getup", "--protocol", "simspark", "--server", "127.0.0.1:1", "--monitor", "127.0.0.1:2"], None)
    );
    insta::assert_snapshot!(
        "jobs_with_server",
        shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1", "--monitor", "127.0.0.1:2", "--jobs", "2"], None)
    );
    insta::assert_snapshot!("server_without_monitor", shown(&["eval", walk, "--metric", "walk", "--server", "127.0.0.1:1"], None));
    insta::assert_snapshot!("no_metric", shown(&["eval", walk], None));
    insta::assert_snapshot!("bad_from", shown(&["eval", walk, "--metric", "walk", "--from", "-1"], None));
}
