//! The managed rcssservermj against the real server: a minimal T1 agent (framing and
//! S-expression reading written here, independent of the runtime) stands for 3 s of simulated
//! time and checks what the server sends against robots/t1.toml and
//! docs/protocols/rcssservermj.md. Creates the project's Python environment when it is missing
//! (`support::server_executable`).

use crate::support::{one_server_at_a_time, read_frame, send_frame, server_executable, t1_standing_angle};
use mdlc::robot::Robot;
use mdlc::server::{ManagedServer, ServerOptions};
use std::net::TcpStream;
use std::time::Duration;

/// A node of an S-expression: an atom or a list.
#[derive(Debug)]
enum Sx {
    Atom(String),
    List(Vec<Sx>),
}

impl Sx {
    fn head(&self) -> &str {
        match self {
            Sx::List(items) => match items.first() {
                Some(Sx::Atom(a)) => a,
                _ => "",
            },
            Sx::Atom(_) => "",
        }
    }

    fn items(&self) -> &[Sx] {
        match self {
            Sx::List(items) => items,
            Sx::Atom(_) => &[],
        }
    }

    /// The sub-list with this head, e.g. `(n q_hj1)` in `(HJ (n q_hj1)(ax 0.0)(vx 0.0))`.
    fn get(&self, head: &str) -> Option<&Sx> {
        self.items().iter().find(|i| i.head() == head)
    }

    /// The atoms after the head, as numbers.
    fn nums(&self) -> Vec<f64> {
        self.items()[1..]
            .iter()
            .map(|i| match i {
                Sx::Atom(a) => a.parse().unwrap_or_else(|_| panic!("not a number: {a}")),
                Sx::List(_) => panic!("not a number: {i:?}"),
            })
            .collect()
    }

    fn atom(&self, i: usize) -> &str {
        match &self.items()[i] {
            Sx::Atom(a) => a,
            other => panic!("not an atom: {other:?}"),
        }
    }
}

/// The top-level nodes of one perception (the server concatenates them without separators).
fn parse(text: &str) -> Vec<Sx> {
    let mut stack: Vec<Vec<Sx>> = vec![Vec::new()];
    let mut atom = String::new();
    let flush = |atom: &mut String, stack: &mut Vec<Vec<Sx>>| {
        if !atom.is_empty() {
            stack.last_mut().unwrap().push(Sx::Atom(std::mem::take(atom)));
        }
    };
    for c in text.chars() {
        match c {
            '(' => {
                flush(&mut atom, &mut stack);
                stack.push(Vec::new());
            }
            ')' => {
                flush(&mut atom, &mut stack);
                let done = stack.pop().unwrap();
                assert!(!stack.is_empty(), "unbalanced `)` in {text}");
                stack.last_mut().unwrap().push(Sx::List(done));
            }
            ' ' => flush(&mut atom, &mut stack),
            c => atom.push(c),
        }
    }
    assert_eq!(stack.len(), 1, "unclosed `(` in {text}");
    stack.pop().unwrap()
}

fn send(sock: &mut TcpStream, msg: &str) {
    send_frame(sock, msg.as_bytes()).expect("send to rcssservermj");
}

fn recv(sock: &mut TcpStream) -> String {
    String::from_utf8(read_frame(sock).expect("a perception from rcssservermj")).expect("perceptions are UTF-8")
}

/// One HJ angle (degrees) by perceptor name.
fn joint_angle(perception: &[Sx], perceptor: &str) -> f64 {
    let hj = perception.iter().filter(|n| n.head() == "HJ");
    let node = hj.into_iter().find(|n| n.get("n").is_some_and(|n| n.atom(1) == perceptor));
    node.and_then(|n| n.get("ax")).unwrap_or_else(|| panic!("no HJ {perceptor}")).nums()[0]
}

fn node<'a>(perception: &'a [Sx], head: &str) -> &'a Sx {
    perception.iter().find(|n| n.head() == head).unwrap_or_else(|| panic!("no `{head}` in the perception"))
}

fn start() -> ManagedServer {
    let exe = server_executable();
    ManagedServer::start(&ServerOptions { executable: Some(exe), ..ServerOptions::default() }).unwrap_or_else(|e| panic!("{e}"))
}

/// Connects and sends the handshake, which must be the first message; the first perception is
/// the only acknowledgement.
fn join(server: &ManagedServer, init: &str) -> (TcpStream, Vec<Sx>) {
    let mut sock = TcpStream::connect(server.agent_addr()).expect("connect to the agent port");
    sock.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    sock.set_nodelay(true).unwrap();
    send(&mut sock, init);
    let first = parse(&recv(&mut sock));
    (sock, first)
}

fn hj_names(perception: &[Sx]) -> Vec<&str> {
    perception.iter().filter(|n| n.head() == "HJ").map(|n| n.get("n").unwrap().atom(1)).collect()
}

#[test]
fn a_t1_holding_the_standing_gains_stands_for_three_simulated_seconds_on_the_real_server() {
    let _one = one_server_at_a_time();
    let robot = Robot::builtin("t1").unwrap();
    let mut server = start();
    let (mut sock, first) = join(&server, "(init T1 MdlcTest 3)");

    // Order of a frame: time, GS, the model's sensors (quat, pos, GYR, ACC), every HJ, See.
    let heads: Vec<&str> = first.iter().map(Sx::head).collect();
    let mut expected = vec!["time", "GS", "quat", "pos", "GYR", "ACC"];
    expected.extend(std::iter::repeat_n("HJ", robot.joints.len()));
    assert_eq!(heads[..expected.len()], expected[..], "{heads:?}");
    assert!(heads[expected.len()..].iter().all(|h| *h == "See"), "{heads:?}");

    // HJ lists every T1 joint of robots/t1.toml by its perceptor name, in the file's order.
    let perceptors: Vec<&str> = robot.joints.iter().map(|j| j.perceptor.as_str()).collect();
    assert_eq!(hj_names(&first), perceptors);

    let gs = node(&first, "GS");
    assert_eq!(gs.get("pm").unwrap().atom(1), "BeforeKickOff");
    assert_eq!(gs.get("tl").unwrap().atom(1), "MdlcTest", "the first team is the left one");
    // Spawn (§3): x = −(2·unum + 1), y = field width / 2 + 3 m, z = robot.xml's torso z.
    let spawn = node(&first, "pos").get("p").unwrap().nums();
    assert!((spawn[0] + 7.0).abs() < 0.01 && (spawn[1] - 21.0).abs() < 0.01, "{spawn:?}");
    assert!((spawn[2] - 0.6735).abs() < 0.002, "{spawn:?}");

    // Every effector, every cycle, with the standing gains of robots/t1.toml.
    let mut action = String::new();
    for j in &robot.joints {
        let pd = j.pd.expect("t1.toml gives every joint its standing gains");
        action.push_str(&format!("({} {} 0 {} {} 0)", j.effector, t1_standing_angle(&j.effector), pd.kp, pd.kd));
    }

    let time = |p: &[Sx]| node(p, "time").get("now").unwrap().nums()[0];
    let t0 = time(&first);
    let cycles = 150; // 3 s at 20 ms
    let (mut prev_t, mut lowest_z, mut with_vision) = (t0, f64::INFINITY, 0);
    let mut last = first;
    for i in 1..=cycles {
        send(&mut sock, &action);
        let p = parse(&recv(&mut sock));
        let t = time(&p);
        // Time is truncated to 0.01 s, so a step reads 0.01, 0.02 or 0.03 (§4).
        assert!((0.005..0.035).contains(&(t - prev_t)), "cycle {i}: time {prev_t} → {t}");
        prev_t = t;
        lowest_z = lowest_z.min(node(&p, "pos").get("p").unwrap().nums()[2]);
        with_vision += usize::from(p.iter().any(|n| n.head() == "See"));
        last = p;
    }
    let elapsed = prev_t - t0;
    assert!((elapsed - 0.02 * cycles as f64).abs() < 0.015, "{cycles} cycles took {elapsed} s of server time");
    assert!((cycles / 2..=cycles / 2 + 1).contains(&with_vision), "See every second cycle: {with_vision} of {cycles}");

    // It stood: the torso stays high, upright, at rest, and the knees hold near their target.
    assert!(lowest_z > 0.6, "the torso went down to {lowest_z} m");
    let z = node(&last, "pos").get("p").unwrap().nums()[2];
    assert!((0.62..0.67).contains(&z), "torso at {z} m after 3 s");
    let q = node(&last, "quat").get("q").unwrap().nums(); // w x y z
    let up_z = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]);
    assert!(up_z > 10f64.to_radians().cos(), "tilted: {q:?}");
    let acc = node(&last, "ACC").get("a").unwrap().nums();
    assert!((9.3..10.3).contains(&acc[2]), "specific force at rest is about g: {acc:?}");
    for knee in ["q_llj4", "q_rlj4"] {
        let a = joint_angle(&last, knee);
        assert!((a - 22.9).abs() < 4.0, "{knee} at {a}° for a 22.9° target");
    }

    // The server logs into its own scratch directory, which stop() removes.
    let workdir = server.workdir().to_path_buf();
    let console = std::fs::read_to_string(workdir.join("console.log")).unwrap();
    assert!(console.contains("Player MdlcTest #3 joined the game."), "{console}");
    drop(sock);
    let status = server.stop().unwrap();
    assert!(status.success(), "a SIGINT shutdown is clean: {status}");
    assert!(!workdir.exists());
    assert!(server.check_running().is_err(), "the server has exited");
}

#[test]
fn the_k1_file_names_every_joint_as_the_real_server_does() {
    let _one = one_server_at_a_time();
    let robot = Robot::builtin("k1").unwrap();
    let mut server = start();
    let (mut sock, first) = join(&server, "(init K1 MdlcTest 2)");
    let perceptors: Vec<&str> = robot.joints.iter().map(|j| j.perceptor.as_str()).collect();
    assert_eq!(hj_names(&first), perceptors);
    // A 6-element node for an effector the model lacks kills the server (rcssservermj.md §7), so
    // a server that keeps cycling has accepted every effector name. Limp gains: names only.
    let action: String = robot.joints.iter().map(|j| format!("({} 0 0 0 0 0)", j.effector)).collect();
    for _ in 0..10 {
        send(&mut sock, &action);
        let p = parse(&recv(&mut sock));
        assert_eq!(hj_names(&p).len(), robot.joints.len());
    }
    server.check_running().unwrap_or_else(|e| panic!("{e}"));
    drop(sock);
    assert!(server.stop().unwrap().success());
}
