//! The monitor port: the scene trackers on the real SimSpark monitor recording (checked against an
//! independent reader of the same text), a fake SimSpark monitor port on 127.0.0.1 replaying the
//! recording to a `MonitorClient` (what the client sends is checked against the recording's
//! monitor lines), the real rcssservermj with a T1 agent and the client (ball and robot
//! placement read back, the monitor's torso against the agent's own `pos`), and hostile streams.

use super::support::{one_server_at_a_time, recordings, server_executable, Rng};
use mdlc::net::frame::{FrameReader, FrameWriter};
use mdlc::net::monitor::{MonitorClient, MonitorError, MonitorOptions};
use mdlc::net::perception::Side;
use mdlc::net::scene::{FrameKind, SceneErrorKind, SceneTracker};
use mdlc::net::trainer::RobotId;
use mdlc::robot::{Protocol, Robot};
use mdlc::server::{ManagedServer, ServerOptions};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

struct Line {
    from_server: bool,
    msg: String,
}

fn monitor_recording() -> Vec<Line> {
    let text = std::fs::read_to_string(recordings().join("simspark_monitor_nao_walk.jsonl")).expect("the recording");
    text.lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("one JSON object per line");
            let msg = v["msg"].as_str().expect("msg").to_string();
            match v["dir"].as_str() {
                Some("server") => Line { from_server: true, msg },
                Some("monitor") => Line { from_server: false, msg },
                other => panic!("unexpected dir {other:?}"),
            }
        })
        .collect()
}

fn server_frames() -> Vec<String> {
    monitor_recording().into_iter().filter(|l| l.from_server).map(|l| l.msg).collect()
}

// ---- an independent reader: owned trees, nothing from mdlc::net ----

#[derive(Debug)]
enum Tree {
    Atom(String),
    List(Vec<Tree>),
}

fn tree(text: &str) -> Vec<Tree> {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    let mut stack: Vec<Vec<Tree>> = vec![Vec::new()];
    for tok in spaced.split_whitespace() {
        match tok {
            "(" => stack.push(Vec::new()),
            ")" => {
                let list = stack.pop().unwrap();
                stack.last_mut().unwrap().push(Tree::List(list));
            }
            a => stack.last_mut().unwrap().push(Tree::Atom(a.to_string())),
        }
    }
    stack.pop().unwrap()
}

impl Tree {
    fn items(&self) -> &[Tree] {
        match self {
            Tree::List(v) => v,
            Tree::Atom(_) => &[],
        }
    }
    fn head(&self) -> Option<&str> {
        match self.items().first() {
            Some(Tree::Atom(a)) => Some(a),
            _ => None,
        }
    }
}

/// The `nd` nodes of a SimSpark scene list in depth-first order: (SLT if any, text of the `load`
/// attribute's first argument if any).
fn nodes_of(scene: &Tree, out: &mut Vec<(Option<Vec<f64>>, Option<String>)>) {
    for item in scene.items() {
        if item.head() == Some("nd") {
            let slt = item.items().iter().find(|i| i.head() == Some("SLT")).map(|s| {
                s.items()[1..]
                    .iter()
                    .map(|a| match a {
                        Tree::Atom(a) => a.parse::<f64>().unwrap(),
                        Tree::List(_) => panic!("SLT of lists"),
                    })
                    .collect()
            });
            let load = item.items().iter().find(|i| i.head() == Some("load")).and_then(|l| match l.items().get(1) {
                Some(Tree::Atom(a)) => Some(a.clone()),
                _ => None,
            });
            out.push((slt, load));
            nodes_of(item, out);
        }
    }
}

/// The scene list of a SimSpark frame (the list after `(RSG 0 1)` / `(RDS 0 1)`).
fn scene_list(frame: &str) -> Tree {
    let top = tree(frame);
    let at = top.iter().position(|t| matches!(t.head(), Some("RSG" | "RDS"))).expect("a scene header");
    top.into_iter().nth(at + 1).expect("the scene list")
}

/// The torso translation in every frame after the first full scene, by the independent reader:
/// the torso is the node two above the `naobody` mesh (its parents are identities in this
/// recording), a diff keeps the last value where the node has no SLT.
fn independent_torso_track(frames: &[String]) -> Vec<[f64; 3]> {
    let full = &frames[1];
    let mut nodes = Vec::new();
    nodes_of(&scene_list(full), &mut nodes);
    let body = nodes.iter().position(|(_, l)| l.as_deref().is_some_and(|l| l.starts_with("models/naobody"))).unwrap();
    // Depth first: the mesh's parent TRF is just before it, the torso just before that.
    let torso = body - 2;
    let mut last = nodes[torso].0.clone().unwrap();
    let mut track = vec![[last[12], last[13], last[14]]];
    for f in &frames[2..] {
        let mut n = Vec::new();
        nodes_of(&scene_list(f), &mut n);
        assert_eq!(n.len(), nodes.len(), "every diff repeats the structure");
        if let Some(slt) = &n[torso].0 {
            last = slt.clone();
        }
        track.push([last[12], last[13], last[14]]);
    }
    track
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn the_simspark_tracker_follows_the_recorded_walk_and_placement() {
    let frames = server_frames();
    let mut t = SceneTracker::new(Protocol::Simspark);
    // The connect header carries a field-only full scene: no robot yet, the ball at the centre.
    assert_eq!(t.apply(frames[0].as_bytes()).unwrap(), FrameKind::Full);
    assert!(t.scene().robots.is_empty());
    assert_eq!(t.scene().play_mode_name(), Some("BeforeKickOff"));
    assert_eq!(t.scene().play_modes.len(), 21);
    // The full scene after (reqfullstate): one NAO, left team, number 1.
    assert_eq!(t.apply(frames[1].as_bytes()).unwrap(), FrameKind::Full);
    let s = t.scene();
    assert_eq!(s.team_left.as_deref(), Some("mdlc"));
    assert_eq!(s.play_time, Some(0.0));
    assert_eq!(s.sim_time, None);
    assert_eq!(s.robots.len(), 1);
    let r = &s.robots[0];
    assert_eq!((r.side, r.unum), (Some(Side::Left), 1));
    assert!(close(r.pos, [-14.201, 9.1999, 0.38952], 1e-9), "{:?}", r.pos);
    // It faces +x (the torso's second column is forward), upright.
    assert!(r.yaw_deg().abs() < 1.0 && r.tilt_deg() < 1.0, "yaw {} tilt {}", r.yaw_deg(), r.tilt_deg());
    let ball = s.ball.unwrap();
    assert!(close(ball, [0.0, 0.0, 0.0417605], 1e-9), "{ball:?}");

    let expected = independent_torso_track(&frames);
    let mut xs = vec![r.pos[0]];
    for (i, f) in frames[2..].iter().enumerate() {
        assert_eq!(t.apply(f.as_bytes()).unwrap(), FrameKind::Diff, "frame {}", i + 2);
        let r = &t.scene().robots[0];
        assert!(close(r.pos, expected[i + 1], 1e-9), "frame {}: {:?} vs {:?}", i + 2, r.pos, expected[i + 1]);
        xs.push(r.pos[0]);
        assert!(close(t.scene().ball.unwrap(), [0.0, 0.0, 0.0417605], 0.002), "the ball stays at the centre");
    }
    assert_eq!(t.scene().frames, frames.len() as u64);
    // xs[i] is server frame i + 1. The placement went out after server frame 60 (recording
    // line 62); the robot walked forward until then.
    let (x0, x60) = (xs[0], xs[59]);
    eprintln!("walked {:.3} m along x in 59 frames ({:.2} s): x {x0:.4} → {x60:.4}", x60 - x0, 59.0 * 0.04);
    assert!(xs[..60].windows(10).all(|w| w[9] > w[0]), "x grows over every 10 frames");
    assert!(x60 - x0 > 1.0, "the NAO walks forward: x {x0:.4} → {x60:.4}");
    // The placement shows 6 frames (0.24 s) after it was sent: at (−10, 0), dropping from 0.4 m.
    let placed = 1 + xs.iter().position(|&x| (x + 10.0).abs() < 0.05).expect("the placement shows");
    assert_eq!(placed, 66);
    assert!((xs[placed - 2] + 12.9992).abs() < 1e-9, "the frame before still shows the walk");
    let mut t2 = SceneTracker::new(Protocol::Simspark);
    for f in &frames[..=placed] {
        t2.apply(f.as_bytes()).unwrap();
    }
    let p = t2.scene().robots[0].pos;
    assert!(close(p, [-9.99989, 0.000409361, 0.388949], 1e-9), "{p:?}");
    // `pos` keeps the orientation: it walks on along +x from there.
    let end = t.scene().robots[0].pos;
    eprintln!("after the placement: {p:?}, at the end of the recording: {end:?}");
    assert!(end[0] > -9.2 && end[1].abs() < 0.05, "{end:?}");
}

// ---- a fake SimSpark monitor port replaying the recording ----

fn send_frame(sock: &mut TcpStream, payload: &[u8]) {
    let mut f = (payload.len() as u32).to_be_bytes().to_vec();
    f.extend_from_slice(payload);
    sock.write_all(&f).expect("the client is reading");
}

fn read_frame(sock: &mut TcpStream) -> Option<String> {
    let mut len = [0u8; 4];
    sock.read_exact(&mut len).ok()?;
    let mut body = vec![0u8; u32::from_be_bytes(len) as usize];
    sock.read_exact(&mut body).ok()?;
    Some(String::from_utf8(body).expect("the client writes text"))
}

#[test]
fn a_monitor_client_on_a_fake_simspark_port_tracks_the_recording_and_sends_what_the_recorded_monitor_sent() {
    let lines = monitor_recording();
    let expected_sent: Vec<String> = lines.iter().filter(|l| !l.from_server).map(|l| l.msg.clone()).collect();
    assert_eq!(expected_sent, ["(reqfullstate)", "(agent (unum 1) (team Left) (pos -10.0 0.0 0.4))"]);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let (go_close, close_now) = std::sync::mpsc::channel::<()>();
    let server = std::thread::spawn(move || {
        let (mut sock, _) = listener.accept().unwrap();
        sock.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        // Replay in the recorded order: a monitor line is awaited where the recording has it.
        let mut got = Vec::new();
        for l in &lines {
            if l.from_server {
                send_frame(&mut sock, l.msg.as_bytes());
            } else {
                got.push(read_frame(&mut sock).expect("the client sends what the recorded monitor sent here"));
            }
        }
        close_now.recv_timeout(Duration::from_secs(30)).unwrap();
        sock.shutdown(std::net::Shutdown::Write).unwrap();
        // Whatever else the client sends until it closes.
        while let Some(extra) = read_frame(&mut sock) {
            got.push(extra);
        }
        got
    });

    let client = MonitorClient::connect(addr, Protocol::Simspark, &MonitorOptions::default()).unwrap();
    let frames = server_frames();
    let total = frames.len() as u64;
    // After server frame 60 (61 frames), place the robot as the recorded monitor did.
    let s = client.wait_for(Duration::from_secs(20), |s| s.frames == 61).unwrap();
    assert!((s.robots[0].pos[0] + 13.1104).abs() < 1e-9, "{:?}", s.robots[0].pos);
    client.place_robot_pos(RobotId { side: Side::Left, unum: 1 }, [-10.0, 0.0, 0.4]).unwrap();
    let s = client.wait_for(Duration::from_secs(20), |s| s.frames == total).unwrap();
    assert_eq!(s.full_scenes, 2);
    assert_eq!(client.frame_errors().unwrap(), (0, None));

    // The history: one sample per frame with a scene, numbered as the server frames.
    let h = client.history().unwrap();
    assert_eq!(h.len(), frames.len());
    assert!(h.windows(2).all(|w| w[1].frame == w[0].frame + 1 && w[1].received >= w[0].received));
    assert!(h[0].torsos.is_empty(), "the header's scene has no robot");
    let start = h[1].torsos[0];
    assert_eq!((start.side, start.unum), (Some(Side::Left), 1));
    assert!(close(start.pos, [-14.201, 9.1999, 0.38952], 1e-9));
    assert!(h.iter().all(|s| s.sim_time.is_none() && close(s.ball.unwrap(), [0.0, 0.0, 0.0417605], 0.002)));
    let walked = h[60].torsos[0].pos[0] - h[1].torsos[0].pos[0];
    assert!(walked > 1.0, "walked {walked} m");
    assert!((h[65].torsos[0].pos[0] + 12.9992).abs() < 1e-9);
    assert!(close(h[66].torsos[0].pos, [-9.99989, 0.000409361, 0.388949], 1e-9));

    // The server closes: every method reports it.
    go_close.send(()).unwrap();
    let e = client.wait_for(Duration::from_secs(10), |_| false).unwrap_err();
    assert_eq!(e, MonitorError::Closed);
    assert_eq!(client.scene().unwrap_err(), MonitorError::Closed);
    assert_eq!(client.place_ball([0.0, 0.0, 0.042], None).unwrap_err(), MonitorError::Closed);
    drop(client);
    let sent = server.join().unwrap();
    assert_eq!(sent, expected_sent, "byte for byte, and nothing more");
}
