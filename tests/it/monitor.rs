//! The monitor port: the scene trackers on the real SimSpark monitor recording (checked against an
//! independent reader of the same text), a fake SimSpark monitor port on 127.0.0.1 replaying the
//! recording to a `MonitorClient` (what the client sends is checked against the recording's
//! monitor lines), the real rcssservermj with a T1 agent and the client (ball and robot
//! placement read back, the monitor's torso against the agent's own `pos`), and hostile streams.

use super::support::{one_server_at_a_time, read_frame, recordings, send_frame, server_executable, t1_standing_angle, tree, Rng, Tree};
use mdlc::net::monitor::{MonitorClient, MonitorError, MonitorOptions};
use mdlc::net::perception::Side;
use mdlc::net::scene::{FrameKind, SceneErrorKind, SceneTracker};
use mdlc::net::trainer::RobotId;
use mdlc::robot::{Protocol, Robot};
use mdlc::server::{ManagedServer, ServerOptions};
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::time::Duration;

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

fn nodes_of(scene: &Tree, out: &mut Vec<(Option<Vec<f64>>, Option<String>)>) {
    for item in scene.items() {
        if item.head() == "nd" {
            let slt = item.items().iter().find(|i| i.head() == "SLT").map(|s| {
                s.items()[1..]
                    .iter()
                    .map(|a| match a {
                        Tree::Atom(a) => a.parse::<f64>().unwrap(),
                        Tree::List(_) => panic!("SLT of lists"),
                    })
                    .collect()
            });
            let load = item.items().iter().find(|i| i.head() == "load").and_then(|l| match l.items().get(1) {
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
    let at = top.iter().position(|t| matches!(t.head(), "RSG" | "RDS")).expect("a scene header");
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

fn read_text(sock: &mut TcpStream) -> Option<String> {
    read_frame(sock).map(|b| String::from_utf8(b).expect("the client writes text"))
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
                send_frame(&mut sock, l.msg.as_bytes()).expect("the client is reading");
            } else {
                got.push(read_text(&mut sock).expect("the client sends what the recorded monitor sent here"));
            }
        }
        close_now.recv_timeout(Duration::from_secs(30)).unwrap();
        sock.shutdown(std::net::Shutdown::Write).unwrap();
        // Whatever else the client sends until it closes.
        while let Some(extra) = read_text(&mut sock) {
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

// ---- the real rcssservermj ----

/// The numbers after `key` up to the next `)`, e.g. `(p ` → x y z.
fn numbers_after(text: &str, key: &str) -> Vec<f64> {
    let at = text.find(key).unwrap_or_else(|| panic!("no `{key}` in {text}")) + key.len();
    text[at..].split(')').next().unwrap().split(' ').filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect()
}

/// A minimal T1 agent: every effector with the standing gains every cycle (rcssservermj.md §7).
struct Agent {
    sock: TcpStream,
    action: Vec<u8>,
    /// (server time, torso ground truth) of every perception.
    seen: Vec<(f64, [f64; 3])>,
}

impl Agent {
    fn join(server: &ManagedServer) -> Agent {
        let robot = Robot::builtin("t1").unwrap();
        let mut sock = TcpStream::connect(server.agent_addr()).unwrap();
        sock.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        sock.set_nodelay(true).unwrap();
        send_frame(&mut sock, b"(init T1 MdlcMon 1)").expect("rcssservermj is reading");
        let mut action = String::new();
        for j in &robot.joints {
            let pd = j.pd.expect("standing gains");
            action.push_str(&format!("({} {} 0 {} {} 0)", j.effector, t1_standing_angle(&j.effector), pd.kp, pd.kd));
        }
        let mut a = Agent { sock, action: action.into_bytes(), seen: Vec::new() };
        a.perceive();
        a
    }

    fn perceive(&mut self) {
        let p = read_text(&mut self.sock).expect("a perception");
        let t = numbers_after(&p, "(now ")[0];
        let pos = numbers_after(&p[p.find("(pos").unwrap()..], "(p ");
        self.seen.push((t, [pos[0], pos[1], pos[2]]));
    }

    /// One cycle: the action, then the next perception.
    fn cycle(&mut self) -> [f64; 3] {
        let action = std::mem::take(&mut self.action);
        send_frame(&mut self.sock, &action).expect("rcssservermj is reading");
        self.action = action;
        self.perceive();
        self.seen.last().unwrap().1
    }

    /// The torso ground truth of the perception stamped nearest to `t`.
    fn pos_at(&self, t: f64) -> (f64, [f64; 3]) {
        *self.seen.iter().min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs())).unwrap()
    }
}

/// Cycles the agent until `done` holds for the monitor's latest scene; the number of cycles.
fn cycle_until(agent: &mut Agent, mon: &MonitorClient, max: usize, done: impl Fn(&mdlc::net::scene::Scene) -> bool) -> Option<usize> {
    for i in 0..max {
        if mon.with_scene(&done).unwrap() {
            return Some(i);
        }
        agent.cycle();
        // The monitor's reader thread runs beside the agent; give it the frame of this cycle.
        std::thread::yield_now();
    }
    None
}

#[test]
fn on_the_real_rcssservermj_the_monitor_places_the_ball_and_a_t1_and_reads_them_back() {
    let _one = one_server_at_a_time();
    let exe = server_executable();
    let mut server = ManagedServer::start(&ServerOptions { executable: Some(exe), ..ServerOptions::default() }).unwrap_or_else(|e| panic!("{e}"));
    let mon = MonitorClient::connect(server.monitor_addr(), Protocol::Rcssmj, &MonitorOptions::default()).unwrap();
    let mut agent = Agent::join(&server);
    let me = RobotId { side: Side::Left, unum: 1 };

    // The robot appears in a full scene after the join (a recompile): team, side, number.
    let n = cycle_until(&mut agent, &mon, 200, |s| s.robot(Side::Left, 1).is_some()).expect("the robot shows");
    let s = mon.scene().unwrap();
    eprintln!("robot in the monitor after {n} cycles; play mode {:?}, gt {:?}", s.play_mode_name(), s.sim_time);
    assert_eq!(s.play_mode_name(), Some("BeforeKickOff"));
    assert_eq!(s.team_left.as_deref(), Some("MdlcMon"));
    assert_eq!(s.robots.len(), 1);
    assert_eq!(s.robots[0].team, "MdlcMon");
    assert!(s.sim_time.is_some() && s.ball.is_some());

    // The ball: placed at (1, 2, 0.11) at rest, read back within 1 cm.
    mon.place_ball([1.0, 2.0, 0.11], Some([0.0; 3])).unwrap();
    let want = [1.0, 2.0, 0.11];
    let n = cycle_until(&mut agent, &mon, 100, |s| s.ball.is_some_and(|b| close(b, want, 0.01))).expect("the ball shows where it was placed");
    for _ in 0..25 {
        agent.cycle();
    }
    let ball = mon.scene().unwrap().ball.unwrap();
    eprintln!("ball placed: seen after {n} cycles, {ball:?} half a second later");
    assert!(close(ball, want, 0.01), "{ball:?}");

    // The robot: `move` to (−2, 1, 0.6735) facing +y, then settle for 1.5 s.
    mon.place_robot(me, [-2.0, 1.0, 0.6735], 90.0).unwrap();
    let n = cycle_until(&mut agent, &mon, 100, |s| s.robot(Side::Left, 1).is_some_and(|r| (r.pos[0] + 2.0).abs() < 0.05)).expect("the placement shows");
    eprintln!("move shows in the monitor after {n} cycles");
    for _ in 0..75 {
        agent.cycle();
    }
    // Monitor against the agent's own ground truth at the same server time, over 0.5 s.
    let mut worst: f64 = 0.0;
    for _ in 0..25 {
        agent.cycle();
        let s = mon.scene().unwrap();
        let r = s.robot(Side::Left, 1).unwrap();
        let (t, p) = agent.pos_at(s.sim_time.unwrap());
        assert!((t - s.sim_time.unwrap()).abs() < 0.025, "no perception near gt {:?}", s.sim_time);
        let d = ((r.pos[0] - p[0]).powi(2) + (r.pos[1] - p[1]).powi(2) + (r.pos[2] - p[2]).powi(2)).sqrt();
        worst = worst.max(d);
        assert!((r.yaw_deg() - 90.0).abs() < 5.0 && r.tilt_deg() < 10.0, "yaw {} tilt {}", r.yaw_deg(), r.tilt_deg());
    }
    let r = mon.scene().unwrap().robot(Side::Left, 1).unwrap().clone();
    eprintln!("settled at {:?}, yaw {:.1}°; monitor vs agent pos: at most {:.1} mm", r.pos, r.yaw_deg(), worst * 1000.0);
    assert!(worst < 0.005, "monitor and agent differ by {worst} m");
    assert!(close(r.pos, [-2.0, 1.0, 0.65], 0.05), "{:?}", r.pos);

    // `move3d` lying face up (the torso's forward axis to the sky): torso below 0.2 m.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    mon.place_robot_3d(me, [-4.0, 1.0, 0.25], [h, 0.0, -h, 0.0]).unwrap();
    cycle_until(&mut agent, &mon, 100, |s| s.robot(Side::Left, 1).is_some_and(|r| (r.pos[0] + 4.0).abs() < 0.1)).expect("the placement shows");
    for _ in 0..50 {
        agent.cycle();
    }
    let r = mon.scene().unwrap().robot(Side::Left, 1).unwrap().clone();
    let own = agent.seen.last().unwrap().1;
    eprintln!("lying: monitor torso {:?} (forward {:?}, tilt {:.0}°), agent pos {own:?}", r.pos, r.forward, r.tilt_deg());
    assert!(r.pos[2] < 0.2 && own[2] < 0.2, "{:?} / {own:?}", r.pos);
    assert!(r.forward[2] > 0.8 && r.tilt_deg() > 70.0, "face up: {:?}", r.forward);

    let (errors, last) = mon.frame_errors().unwrap();
    assert_eq!(errors, 0, "{last:?}");
    server.check_running().unwrap_or_else(|e| panic!("{e}"));
    drop(agent);
    drop(mon);
    assert!(server.stop().unwrap().success());
}

// ---- rcssservermj frames by hand: composition, sides, diffs ----

/// A world rotated 90° about z and shifted by (1, 0, 0); under it the ball at local (0, 2, 0.11)
/// and a T1 torso at local (1, 0, 0.6), unrotated (so facing world +y).
const MJ_FULL: &str = "((RSMP 1 0)((gt 1 0)12.34)((sg 1 0)full(nd TRF(SLT 0.0000 1.0000 0.0000 0.0000 -1.0000 0.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 1.0000 0.0000 0.0000 1.0000)(nd SMN (setVisible 1)(load StdUnitBox)(sMat grass))(nd DSC(ball)(nd TRF(SLT 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 2.0000 0.1100 1.0000)(nd SMN (setVisible 1)(load StdUnitSphere)(sMat ball))))(nd DSC(agent Blue 7)(nd TRF(SLT 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 1.0000 0.0000 0.6000 1.0000)(nd TRF(SLT 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.2000 1.0000))))))((gs 1 0)(time 0)(half 1)(score_left 0)(score_right 2)(play_mode 3)(team_left Red)(team_right Blue))((ge 1 0)(FieldLength 55)(play_modes BeforeKickOff KickOff_Left KickOff_Right PlayOn)))";

/// The same structure; only the torso moved (local (1, 0.5, 0.3)).
const MJ_DIFF: &str = "((RSMP 1 0)((gt 1 0)12.38)((sg 1 0)diff(nd(nd)(nd(nd(nd)))(nd(nd TRF(SLT 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000 0.0000 1.0000 0.5000 0.3000 1.0000)(nd)))))((gs 1 0)(time 0)(half 1)(score_left 0)(score_right 2)(play_mode 0)))";

#[test]
fn the_rcssservermj_tracker_composes_transforms_and_applies_diffs() {
    let mut t = SceneTracker::new(Protocol::Rcssmj);
    assert_eq!(t.scene().play_modes.len(), 23, "the documented list until the stream names them");
    assert_eq!(t.apply(MJ_FULL.as_bytes()).unwrap(), FrameKind::Full);
    let s = t.scene();
    assert_eq!(s.sim_time, Some(12.34));
    assert_eq!(s.play_mode_name(), Some("PlayOn"));
    assert_eq!(s.play_modes.len(), 4, "the stream's list");
    assert_eq!((s.score_left, s.score_right), (Some(0), Some(2)));
    // World = shift(1, 0, 0) · rot90z · local: (0, 2, 0.11) → (−1, 0, 0.11).
    assert!(close(s.ball.unwrap(), [-1.0, 0.0, 0.11], 1e-12), "{:?}", s.ball);
    let r = &s.robots[0];
    assert_eq!((r.side, r.team.as_str(), r.unum), (Some(Side::Right), "Blue", 7));
    assert!(close(r.pos, [1.0, 1.0, 0.6], 1e-12), "{:?}", r.pos);
    assert!((r.yaw_deg() - 90.0).abs() < 1e-9 && r.tilt_deg().abs() < 1e-9);
    assert!(close(r.left, [-1.0, 0.0, 0.0], 1e-12) && close(r.up, [0.0, 0.0, 1.0], 1e-12));
    assert!(t.scene().robot(Side::Right, 7).is_some() && t.scene().robot(Side::Left, 7).is_none());

    assert_eq!(t.apply(MJ_DIFF.as_bytes()).unwrap(), FrameKind::Diff);
    let s = t.scene();
    assert_eq!(s.sim_time, Some(12.38));
    assert_eq!(s.play_mode_name(), Some("BeforeKickOff"));
    assert!(close(s.robots[0].pos, [0.5, 1.0, 0.3], 1e-12), "{:?}", s.robots[0].pos);
    assert!(close(s.ball.unwrap(), [-1.0, 0.0, 0.11], 1e-12), "unchanged");
    assert_eq!(s.robots[0].team, "Blue", "names survive diffs");
}

// ---- hostile streams ----

fn learnt_simspark() -> (SceneTracker, Vec<String>) {
    let frames = server_frames();
    let mut t = SceneTracker::new(Protocol::Simspark);
    t.apply(frames[0].as_bytes()).unwrap();
    t.apply(frames[1].as_bytes()).unwrap();
    (t, frames)
}

/// Applies `bad`, expects an error, and checks that nothing changed.
fn refused(t: &mut SceneTracker, bad: &[u8]) -> SceneErrorKind {
    let before = t.scene().clone();
    let e = t.apply(bad).expect_err("a hostile frame is refused");
    assert_eq!(t.scene(), &before, "a refused frame changes nothing ({e})");
    e.kind
}

#[test]
fn a_diff_before_any_full_scene_asks_for_one() {
    let frames = server_frames();
    let mut t = SceneTracker::new(Protocol::Simspark);
    let e = t.apply(frames[2].as_bytes()).unwrap_err();
    assert_eq!(e.kind, SceneErrorKind::DiffBeforeFull);
    assert!(e.needs_full_scene());
    assert!(e.to_string().contains("before any full scene"), "{e}");
    let mut t = SceneTracker::new(Protocol::Rcssmj);
    assert_eq!(t.apply(MJ_DIFF.as_bytes()).unwrap_err().kind, SceneErrorKind::DiffBeforeFull);
    // Then a full scene and the same diff work.
    t.apply(MJ_FULL.as_bytes()).unwrap();
    t.apply(MJ_DIFF.as_bytes()).unwrap();
}

#[test]
fn a_diff_with_another_structure_is_a_mismatch_and_changes_nothing() {
    let (mut t, frames) = learnt_simspark();
    let diff = &frames[2];
    let one = diff.find("(nd)").unwrap();
    let fewer = format!("{}{}", &diff[..one], &diff[one + 4..]);
    let more = format!("{}(nd){}", &diff[..one], &diff[one..]);
    let nested = format!("{}(nd(nd)){}", &diff[..one], &diff[one + 4..]);
    for bad in [&fewer, &more, &nested] {
        let k = refused(&mut t, bad.as_bytes());
        assert!(matches!(k, SceneErrorKind::StructureMismatch { nodes: 113, .. }), "{k:?}");
    }
    // The field-only scene of the header, then a diff with the robot: a mismatch, as after a join.
    let mut t = SceneTracker::new(Protocol::Simspark);
    t.apply(frames[0].as_bytes()).unwrap();
    let e = t.apply(diff.as_bytes()).unwrap_err();
    assert!(e.needs_full_scene(), "{e}");
    // A good diff still applies after the refusals.
    let (mut t, _) = learnt_simspark();
    refused(&mut t, fewer.as_bytes());
    assert_eq!(t.apply(diff.as_bytes()).unwrap(), FrameKind::Diff);
}

#[test]
fn truncated_frames_huge_numbers_and_garbage_are_errors() {
    let (mut t, frames) = learnt_simspark();
    for f in [&frames[1], &frames[2]] {
        // Cut anywhere after the scene header: inside the scene list.
        let scene = f.find("(R").unwrap() + 10;
        for cut in (scene..f.len()).step_by(37) {
            refused(&mut t, &f.as_bytes()[..cut]);
        }
    }
    let diff = &frames[2];
    for number in ["1e300", "-1e7", "nan", "inf", "1e999", "--1", "0x10"] {
        let bad = diff.replacen("-14.2 ", &format!("{number} "), 1);
        assert_ne!(&bad, diff);
        assert_eq!(refused(&mut t, bad.as_bytes()), SceneErrorKind::BadNumber, "{number}");
    }
    let short = diff.replacen("-14.2 9.19812 0.380765 1)", "-14.2 9.19812 0.380765)", 1);
    assert_eq!(refused(&mut t, short.as_bytes()), SceneErrorKind::BadTransform);
    let long = diff.replacen("-14.2 9.19812 0.380765 1)", "-14.2 9.19812 0.380765 1 1)", 1);
    assert_eq!(refused(&mut t, long.as_bytes()), SceneErrorKind::BadTransform);
    for garbage in [&b""[..], b"   ", b"hello", b"(RDS 0 1)", b"(RDS 0 1)x", b")(", b"((time 0)", b"(nd)", b"\x00\x01\x02", &[0xff; 64]] {
        refused(&mut t, garbage);
    }
    let mut mj = SceneTracker::new(Protocol::Rcssmj);
    mj.apply(MJ_FULL.as_bytes()).unwrap();
    for bad in ["", "(RSMP 1 0)", "((RSMP 1 0)((sg 1 0)half(nd)))", "((RSMP 1 0)((gt 1 0)nan))", "((RSMP 1 0)((gt 1 0)1)", "((RSMP 1 0))x"] {
        refused(&mut mj, bad.as_bytes());
    }
    // Too deep for the scanner: an error, no stack overflow.
    let deep = format!("(RSG 0 1)({}{})", "(nd ".repeat(100), ")".repeat(100));
    refused(&mut t, deep.as_bytes());
}

#[test]
fn randomly_damaged_recorded_frames_never_panic_and_leave_no_partial_state() {
    let (learnt, frames) = learnt_simspark();
    let mut mj = SceneTracker::new(Protocol::Rcssmj);
    mj.apply(MJ_FULL.as_bytes()).unwrap();
    let mut sources: Vec<(bool, Vec<u8>)> = frames.iter().map(|f| (true, f.clone().into_bytes())).collect();
    sources.push((false, MJ_FULL.as_bytes().to_vec()));
    sources.push((false, MJ_DIFF.as_bytes().to_vec()));
    let pieces: [&[u8]; 12] = [b"(", b")", b"(nd)", b"(nd ", b"(SLT ", b"1e308 ", b"nan", b" ", b"\x00", b"(RSG 0 1)", b"(RDS 0 1)", b"((sg 1 0)full"];
    let mut rng = Rng(0x006d_6f6e_6974_6f72);
    let (mut ok, mut refused_count) = (0, 0);
    for _ in 0..3000 {
        let (simspark, src) = &sources[rng.below(sources.len())];
        let mut bytes = src.clone();
        for _ in 0..1 + rng.below(4) {
            let at = rng.below(bytes.len() + 1);
            match rng.below(4) {
                0 if at < bytes.len() => bytes[at] = rng.next() as u8,
                1 => {
                    let end = (at + rng.below(40)).min(bytes.len());
                    bytes.drain(at..end);
                }
                2 => {
                    let p = rng.pick(&pieces);
                    bytes.splice(at..at, p.iter().copied());
                }
                _ => bytes.truncate(at),
            }
        }
        let mut t = if *simspark { learnt.clone() } else { mj.clone() };
        let before = t.scene().clone();
        match t.apply(&bytes) {
            Ok(_) => {
                ok += 1;
                let s = t.scene();
                let finite = s.ball.iter().flatten().chain(s.robots.iter().flat_map(|r| r.pos.iter().chain(&r.forward).chain(&r.up))).all(|v| v.is_finite());
                assert!(finite, "{}", String::from_utf8_lossy(&bytes));
            }
            Err(_) => {
                refused_count += 1;
                assert_eq!(t.scene(), &before);
            }
        }
    }
    eprintln!("damaged frames: {ok} still applied, {refused_count} refused");
    assert!(refused_count > 1000 && ok > 30, "{ok} / {refused_count}");
}

/// A fake monitor port that sends `stream` (raw bytes, framing included) to the client, closes
/// its sending side, and returns what the client sent until it closed.
fn fake_port(stream: Vec<u8>) -> (std::net::SocketAddr, std::thread::JoinHandle<Vec<String>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let t = std::thread::spawn(move || {
        let (mut sock, _) = listener.accept().unwrap();
        sock.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        sock.write_all(&stream).unwrap();
        sock.shutdown(std::net::Shutdown::Write).unwrap();
        let mut got = Vec::new();
        while let Some(m) = read_text(&mut sock) {
            got.push(m);
        }
        got
    });
    (addr, t)
}

fn framed(payloads: &[&[u8]]) -> Vec<u8> {
    let mut out = Vec::new();
    for p in payloads {
        out.extend_from_slice(&(p.len() as u32).to_be_bytes());
        out.extend_from_slice(p);
    }
    out
}

#[test]
fn a_monitor_client_reports_broken_streams_and_asks_simspark_again_after_a_mismatch() {
    let frames = server_frames();
    let opts = MonitorOptions { max_frame: 1 << 16, ..MonitorOptions::default() };

    // A frame announcing more than the limit: the stream is broken, the methods say so.
    let mut stream = framed(&[frames[0].as_bytes()]);
    stream.extend_from_slice(&(1u32 << 20).to_be_bytes());
    let (addr, port) = fake_port(stream);
    let mon = MonitorClient::connect(addr, Protocol::Simspark, &opts).unwrap();
    let e = mon.wait_for(Duration::from_secs(10), |_| false).unwrap_err();
    assert!(matches!(&e, MonitorError::BadStream(m) if m.contains("1048576")), "{e}");
    assert_eq!(mon.place_robot(RobotId { side: Side::Left, unum: 1 }, [0.0; 3], 0.0).unwrap_err(), e);
    drop(mon);
    assert_eq!(port.join().unwrap(), ["(reqfullstate)"]);

    // Garbage frames in a row: skipped and counted up to the limit, then the stream is broken.
    let opts3 = MonitorOptions { max_bad_frames: 3, ..opts.clone() };
    let (addr, port) = fake_port(framed(&[b"(RDS 0 1)((nd))", b"((RSMP 1 0)", b"\x00", b"(x", b"y)"]));
    let mon = MonitorClient::connect(addr, Protocol::Rcssmj, &opts3).unwrap();
    let e = mon.wait_for(Duration::from_secs(10), |_| false).unwrap_err();
    assert!(matches!(&e, MonitorError::BadStream(m) if m.contains("4 malformed frames in a row")), "{e}");
    drop(mon);
    assert!(port.join().unwrap().is_empty(), "nothing is sent to rcssservermj unasked");

    // The header's field-only scene, then diffs with the robot: a mismatch each, so the client
    // asks for a full scene (once per 25 frames); the full scene then resyncs it. Then the
    // connection closes inside a frame.
    let mut payloads: Vec<&[u8]> = vec![frames[0].as_bytes()];
    payloads.extend(frames[2..32].iter().map(|f| f.as_bytes()));
    payloads.push(frames[1].as_bytes());
    payloads.extend(frames[2..5].iter().map(|f| f.as_bytes()));
    let mut stream = framed(&payloads);
    stream.extend_from_slice(&framed(&[frames[5].as_bytes()])[..100]);
    let (addr, port) = fake_port(stream);
    let mon = MonitorClient::connect(addr, Protocol::Simspark, &MonitorOptions { max_bad_frames: 40, ..opts }).unwrap();
    let e = mon.wait_for(Duration::from_secs(10), |_| false).unwrap_err();
    assert!(matches!(&e, MonitorError::BadStream(m) if m.contains("inside a frame")), "{e}");
    drop(mon);
    // After the first frame (frame 0), then at a mismatch 25 frames later (frame 25): the
    // mismatches of frames 1–24 wait for the answer to the first request.
    assert_eq!(port.join().unwrap(), ["(reqfullstate)", "(reqfullstate)"]);
}
