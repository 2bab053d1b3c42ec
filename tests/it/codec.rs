//! The network codec on the real transcripts in tests/data/recordings: every perception parses to
//! the values an independent reader finds in the text, hand-checked values at a few cycles,
//! actions re-encoded from the recorded agent messages read back to the same numbers, frames
//! round-trip through a dribbling reader, and damaged messages give errors, never panics.

use super::support::{recordings, tree, Rng};
use mdlc::net::action::{ActionEncoder, Beam, PdTarget};
use mdlc::net::frame::{FrameError, FrameReader, FrameWriter};
use mdlc::net::perception::{Frp, Perception, PerceptionErrorKind, PerceptionParser, PlayMode, Side};
use mdlc::robot::Robot;
use std::io::{Cursor, Read};

struct Recording {
    server: Vec<String>,
    agent: Vec<String>,
}

fn recording(name: &str) -> Recording {
    let text = std::fs::read_to_string(recordings().join(name)).expect("the recording is readable");
    let mut r = Recording { server: Vec::new(), agent: Vec::new() };
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("one JSON object per line");
        let msg = v["msg"].as_str().expect("a msg string").to_string();
        match v["dir"].as_str() {
            Some("server") => r.server.push(msg),
            Some("agent") => r.agent.push(msg),
            other => panic!("unexpected dir {other:?}"),
        }
    }
    r
}

fn t1_squat() -> Recording {
    recording("rcssservermj_t1_squat.jsonl")
}

fn nao_bend() -> Recording {
    recording("simspark_nao_bend.jsonl")
}

/// What the independent reader expects the codec to give for one message.
fn expected(robot: &Robot, team: &str, msg: &str) -> Perception {
    let parser = PerceptionParser::new(robot, team);
    let mut p = parser.perception();
    for part in tree(msg) {
        match part.head() {
            "time" => p.time = part.sub("now").map(|v| v[0]),
            "GS" => {
                p.game_time = part.sub("t").map(|v| v[0]);
                p.play_mode = part.sub_atom("pm").map(|m| PlayMode::from_name(m.as_bytes()));
                p.score_left = part.sub_atom("sl").map(|s| s.parse().unwrap());
                p.score_right = part.sub_atom("sr").map(|s| s.parse().unwrap());
                p.unum = part.sub_atom("unum").map(|s| s.parse().unwrap());
                if let Some(side) = part.sub_atom("team") {
                    p.side = Some(if side == "left" { Side::Left } else { Side::Right });
                }
                if part.sub_atom("tl") == Some(team) {
                    p.side = Some(Side::Left);
                }
                if part.sub_atom("tr") == Some(team) {
                    p.side = Some(Side::Right);
                }
            }
            "GYR" => p.gyro = part.sub("rt").map(|v| [v[0], v[1], v[2]]),
            "ACC" => p.acc = part.sub("a").map(|v| [v[0], v[1], v[2]]),
            "pos" => p.pos = part.sub("p").map(|v| [v[0], v[1], v[2]]),
            "quat" => p.quat = part.sub("q").map(|v| [v[0], v[1], v[2], v[3]]),
            "HJ" => {
                let name = part.sub_atom("n").unwrap();
                let id = robot.joints.iter().position(|j| j.perceptor == name).expect("every recorded joint is known");
                p.joints[id].angle = part.sub("ax").map(|v| v[0]);
                p.joints[id].velocity = part.sub("vx").map(|v| v[0]);
            }
            "FRP" => {
                let frp = Some(Frp { c: part.sub("c").unwrap().try_into().unwrap(), f: part.sub("f").unwrap().try_into().unwrap() });
                match part.sub_atom("n").unwrap() {
                    "lf" => p.frp.left = frp,
                    "rf" => p.frp.right = frp,
                    other => panic!("foot {other}"),
                }
            }
            "See" => {}
            other => panic!("the recordings hold no `{other}`"),
        }
    }
    p
}

/// Every message parsed, also token by token (`parse_general`), which must agree.
fn parse_all(robot: &Robot, team: &str, msgs: &[String]) -> Vec<Perception> {
    let parser = PerceptionParser::new(robot, team);
    let (mut p, mut general) = (parser.perception(), parser.perception());
    msgs.iter()
        .enumerate()
        .map(|(i, m)| {
            parser.parse(m.as_bytes(), &mut p).unwrap_or_else(|e| panic!("message {i}: {e}"));
            parser.parse_general(m.as_bytes(), &mut general).unwrap_or_else(|e| panic!("message {i}: {e}"));
            assert_eq!(p, general, "message {i}");
            p.clone()
        })
        .collect()
}

#[test]
fn every_t1_perception_matches_an_independent_reading() {
    let t1 = Robot::builtin("t1").unwrap();
    let rec = t1_squat();
    assert_eq!(rec.server.len(), 250);
    for (i, (got, msg)) in parse_all(&t1, "Recorder", &rec.server).iter().zip(&rec.server).enumerate() {
        assert_eq!(*got, expected(&t1, "Recorder", msg), "message {i}");
        assert_eq!(got.missing_joints(), 0, "message {i}");
        assert!(got.joints.iter().all(|j| j.velocity.is_some()), "message {i}");
        assert!(got.time.is_some() && got.gyro.is_some() && got.acc.is_some() && got.pos.is_some() && got.quat.is_some());
    }
}

#[test]
fn every_nao_perception_matches_an_independent_reading() {
    let nao = crate::support::nao_on_simspark();
    let rec = nao_bend();
    assert_eq!(rec.server.len(), 201);
    for (i, (got, msg)) in parse_all(&nao, "Recorder", &rec.server).iter().zip(&rec.server).enumerate() {
        assert_eq!(*got, expected(&nao, "Recorder", msg), "message {i}");
        assert_eq!(got.missing_joints(), 0, "message {i}");
        assert!(got.joints.iter().all(|j| j.velocity.is_none()));
        assert_eq!((got.pos, got.quat), (None, None));
    }
}

#[test]
fn t1_values_at_hand_checked_cycles() {
    let t1 = Robot::builtin("t1").unwrap();
    let all = parse_all(&t1, "Recorder", &t1_squat().server);
    let id = |name: &str| t1.joints.iter().position(|j| j.perceptor == name).unwrap();
    let first = &all[0];
    assert_eq!(first.time, Some(817.15));
    assert_eq!((first.game_time, first.play_mode, first.side), (Some(0.0), Some(PlayMode::BeforeKickOff), Some(Side::Left)));
    assert_eq!((first.score_left, first.score_right, first.unum), (Some(0), Some(0), None));
    assert_eq!(first.pos, Some([-7.0, 21.0, 0.673]));
    assert_eq!(first.quat, Some([0.707, 0.0, 0.0, -0.707]));
    let c = &all[100];
    assert_eq!(c.time, Some(819.15));
    assert_eq!(c.joints[id("q_llj4")].angle, Some(46.81));
    assert_eq!(c.joints[id("q_llj4")].velocity, Some(6.34));
    assert_eq!(c.joints[id("q_llj1")].angle, Some(-20.72));
    assert_eq!(c.joints[id("q_llj1")].velocity, Some(-2.62));
    assert_eq!(c.joints[id("q_laj2")].angle, Some(-78.58));
    assert_eq!(c.pos, Some([-7.0, 21.002, 0.625]));
    assert_eq!(c.quat, Some([0.706, -0.019, -0.019, -0.706]));
    assert_eq!(c.gyro, Some([0.0, -1.37, 0.0]));
    assert_eq!(c.acc, Some([0.51, 0.0, 10.01]));
    assert_eq!(all[149].joints[id("q_llj4")].angle, Some(26.08));
    assert_eq!(all[249].time, Some(822.13));
    assert_eq!(all[249].pos.map(|p| p[2]), Some(0.651));
    // The squat of the README: torso 0.673 → lowest → 0.651 m; knee 26 → 41+ → 26 degrees.
    let z: Vec<f64> = all.iter().map(|p| p.pos.unwrap()[2]).collect();
    let low = z.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((0.62..0.64).contains(&low), "lowest torso z {low}");
}

#[test]
fn nao_values_at_hand_checked_cycles() {
    let nao = crate::support::nao_on_simspark();
    let all = parse_all(&nao, "Recorder", &nao_bend().server);
    let id = |name: &str| nao.joints.iter().position(|j| j.perceptor == name).unwrap();
    assert_eq!(all[0].time, Some(1900.29));
    assert_eq!((all[0].unum, all[0].side), (None, None));
    // The unum and side appear once, in the third perception.
    assert_eq!((all[2].unum, all[2].side), (Some(3), Some(Side::Left)));
    assert_eq!(all.iter().filter(|p| p.unum.is_some()).count(), 1);
    assert_eq!(all[2].acc, Some([-0.0, -0.0, 29.42]));
    assert_eq!(all[10].time, Some(1900.49));
    assert_eq!(all[10].frp.right, Some(Frp { c: [-0.0, -0.01, -0.01], f: [0.0, -0.0, 21.69] }));
    assert_eq!(all[10].frp.left, Some(Frp { c: [0.0, -0.01, -0.01], f: [-0.0, -0.0, 21.69] }));
    assert_eq!((all[4].frp.left, all[4].frp.right), (None, None), "no FRP before the robot lands");
    assert_eq!(all[120].joints[id("rlj4")].angle, Some(-21.21));
    assert_eq!(all[120].joints[id("llj3")].angle, Some(10.6));
    assert_eq!(all[120].acc, Some([0.0, 0.02, 9.82]));
    assert_eq!(all[200].time, Some(1904.3));
    assert_eq!(all[200].joints[id("llj4")].angle, Some(-29.0));
    assert_eq!(all[200].frp.left.map(|f| f.f[2]), Some(22.72));
    // The clock advances by one 20 ms cycle per message, except once (178 → 179: 0.03 s in this
    // recording, although simspark.md §6 says exactly 0.02): counting cycles is the rule.
    let steps: Vec<f64> = all.windows(2).map(|w| w[1].time.unwrap() - w[0].time.unwrap()).collect();
    assert_eq!(steps.iter().filter(|s| (**s - 0.02).abs() > 1e-6).count(), 1);
    assert!((steps[178] - 0.03).abs() < 1e-6);
}

// ---- actions ----

/// `(name n1 n2 ..)` nodes of an agent message, via the independent reader.
fn nodes(msg: &str) -> Vec<(String, Vec<f64>)> {
    tree(msg).iter().map(|t| (t.head().to_string(), t.items()[1..].iter().map(|a| a.atom().parse().unwrap()).collect())).collect()
}

#[test]
fn recorded_t1_actions_re_encode_to_the_same_numbers() {
    let t1 = Robot::builtin("t1").unwrap();
    let mut enc = ActionEncoder::new(&t1).unwrap();
    let rec = t1_squat();
    assert_eq!(enc.init("Recorder", 3).unwrap(), rec.agent[0].as_bytes());
    for (i, msg) in rec.agent[1..].iter().enumerate() {
        let recorded = nodes(msg);
        assert_eq!(recorded.len(), 23, "message {i}");
        let targets: Vec<PdTarget> = t1
            .joints
            .iter()
            .map(|j| {
                let (_, v) = recorded.iter().find(|(n, _)| *n == j.effector).expect("every effector is recorded");
                PdTarget { q: v[0], dq: v[1], kp: v[2], kd: v[3], tau: v[4] }
            })
            .collect();
        let ours = std::str::from_utf8(enc.rcssmj(&targets, None).unwrap()).unwrap().to_string();
        assert!(!ours.contains(['\t', '\n']) && !ours.contains("  "));
        let back = nodes(&ours);
        // Same effectors in the same order (the robot's), same numbers (all within range).
        assert_eq!(back, recorded, "message {i}");
    }
}

#[test]
fn recorded_nao_actions_re_encode_to_the_same_velocities() {
    let nao = crate::support::nao_on_simspark();
    let mut enc = ActionEncoder::new(&nao).unwrap();
    let rec = nao_bend();
    assert_eq!(enc.scene().unwrap(), b"(scene rsg/agent/nao/nao_hetero.rsg 0)");
    assert_eq!(enc.init("Recorder", 3).unwrap(), rec.agent[1].as_bytes());
    for (i, msg) in rec.agent[2..].iter().enumerate() {
        let recorded = nodes(msg);
        assert_eq!(recorded.last().map(|n| n.0.as_str()), Some("syn"));
        let mut omega = vec![0.0; nao.joints.len()];
        for (name, v) in &recorded[..recorded.len() - 1] {
            let id = nao.joints.iter().position(|j| j.effector == *name).unwrap();
            omega[id] = v[0].to_degrees();
        }
        let ours = std::str::from_utf8(enc.simspark(&omega, None).unwrap()).unwrap().to_string();
        let back = nodes(&ours);
        assert_eq!(back.len(), nao.joints.len() + 1);
        assert_eq!(back.last().unwrap().0, "syn");
        for (name, v) in &back[..back.len() - 1] {
            let want = recorded.iter().find(|(n, _)| n == name).map_or(0.0, |(_, r)| r[0]);
            assert!((v[0] - want).abs() < 0.5e-4 + 1e-12, "message {i}: {name} {} vs {want}", v[0]);
        }
    }
}

#[test]
fn our_actions_read_back_through_the_perception_scanner_shape() {
    // Every node the encoder writes has the shape the servers dispatch on: six elements exactly
    // for joints, four for the beam and init, one for syn (rcssservermj.md §5).
    let t1 = Robot::builtin("t1").unwrap();
    let mut enc = ActionEncoder::new(&t1).unwrap();
    let t: Vec<PdTarget> = (0..23).map(|i| PdTarget { q: i as f64 * 3.3 - 30.0, dq: -7.25, kp: 150.0, kd: 3.0, tau: -0.5 }).collect();
    let msg = std::str::from_utf8(enc.rcssmj(&t, Some(Beam { x: -2.5, y: 1.0, theta: 90.0 })).unwrap()).unwrap().to_string();
    let n = nodes(&msg);
    assert_eq!(n.len(), 24);
    for (k, (name, v)) in n.iter().enumerate() {
        if k < 23 {
            assert_eq!(*name, t1.joints[k].effector);
            assert_eq!(v.len(), 5);
            assert!((v[0] - t[k].q.clamp(t1.joints[k].min, t1.joints[k].max)).abs() <= 0.5e-3);
            assert_eq!(&v[1..], &[-7.25, 150.0, 3.0, -0.5]);
        } else {
            assert_eq!((name.as_str(), v.as_slice()), ("beam", &[-2.5, 1.0, 90.0][..]));
        }
    }
}

// ---- frames ----

struct Dribble<'a> {
    data: &'a [u8],
    step: usize,
}

impl Read for Dribble<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        self.step = self.step % 7 + 1;
        let n = self.step.min(out.len()).min(self.data.len());
        out[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        Ok(n)
    }
}

#[test]
fn recordings_round_trip_through_frames_read_in_dribbles() {
    for rec in [t1_squat(), nao_bend()] {
        let mut w = FrameWriter::new(Vec::new());
        for m in rec.server.iter().chain(&rec.agent) {
            w.write_frame(m.as_bytes()).unwrap();
        }
        let bytes = w.into_inner();
        let mut r = FrameReader::new(Dribble { data: &bytes, step: 0 }, 4096);
        for m in rec.server.iter().chain(&rec.agent) {
            assert_eq!(r.read_frame().unwrap(), m.as_bytes());
        }
        assert!(matches!(r.read_frame(), Err(FrameError::Closed)));
        // Cut anywhere inside the stream, the reader reports a truncated frame, never a panic.
        for cut in [1, 3, 4, 5, bytes.len() / 2, bytes.len() - 1] {
            let mut r = FrameReader::new(Cursor::new(&bytes[..cut]), 4096);
            let err = loop {
                match r.read_frame() {
                    Ok(_) => {}
                    Err(e) => break e,
                }
            };
            assert!(matches!(err, FrameError::Truncated { .. }), "cut {cut}: {err}");
        }
    }
}

// ---- damaged messages ----

/// Every present value of `part` equals the same field of `full` (a truncated message read up to
/// a part boundary holds a prefix of the parts).
fn is_subset(part: &Perception, full: &Perception) -> bool {
    fn sub<T: PartialEq>(a: &Option<T>, b: &Option<T>) -> bool {
        a.is_none() || a == b
    }
    sub(&part.time, &full.time)
        && sub(&part.game_time, &full.game_time)
        && sub(&part.play_mode, &full.play_mode)
        && sub(&part.side, &full.side)
        && sub(&part.gyro, &full.gyro)
        && sub(&part.acc, &full.acc)
        && sub(&part.pos, &full.pos)
        && sub(&part.quat, &full.quat)
        && sub(&part.frp.left, &full.frp.left)
        && sub(&part.frp.right, &full.frp.right)
        && part.joints.iter().zip(&full.joints).all(|(a, b)| sub(&a.angle, &b.angle) && sub(&a.velocity, &b.velocity))
}

fn all_finite(p: &Perception) -> bool {
    let f = |v: &[f64]| v.iter().all(|x| x.is_finite());
    [p.time, p.game_time].iter().flatten().all(|x| x.is_finite())
        && [p.gyro, p.acc, p.pos].iter().flatten().all(|v| f(v))
        && p.quat.iter().all(|v| f(v))
        && p.joints.iter().all(|j| j.angle.iter().chain(&j.velocity).all(|x| x.is_finite()))
        && [p.frp.left, p.frp.right, p.frp.left_toe, p.frp.right_toe].iter().flatten().all(|r| f(&r.c) && f(&r.f))
}

#[test]
fn every_truncation_of_real_messages_is_an_error_or_a_prefix_of_parts() {
    for (robot, rec, picks) in [("t1", t1_squat(), [0usize, 100, 249]), ("nao", nao_bend(), [2, 120, 200])] {
        let robot = Robot::builtin(robot).unwrap();
        let parser = PerceptionParser::new(&robot, "Recorder");
        let (mut full, mut part) = (parser.perception(), parser.perception());
        for &i in &picks {
            let msg = rec.server[i].as_bytes();
            parser.parse(msg, &mut full).unwrap();
            let mut depth = 0i32;
            for cut in 0..msg.len() {
                let r = parser.parse(&msg[..cut], &mut part);
                if depth > 0 {
                    // Mostly an unclosed list; a cut inside a number or name can fail first
                    // (`-`, `(team le`).
                    let e = r.expect_err("a cut inside a part is an error");
                    assert!(e.offset < cut, "the error points into the message");
                    assert_eq!(part, parser.perception(), "cleared on error");
                } else {
                    r.unwrap_or_else(|e| panic!("cut {cut} at a part boundary: {e}"));
                    assert!(is_subset(&part, &full), "cut {cut}");
                }
                depth += i32::from(msg[cut] == b'(') - i32::from(msg[cut] == b')');
            }
        }
    }
}

#[test]
fn a_bad_number_anywhere_in_a_known_part_is_an_error_at_its_offset() {
    let t1 = Robot::builtin("t1").unwrap();
    let parser = PerceptionParser::new(&t1, "Recorder");
    let mut p = parser.perception();
    let msg = &t1_squat().server[100];
    // Every number outside `See` (which is skipped) is read: replace each in turn.
    let see = msg.find("(See").unwrap_or(msg.len());
    let mut checked = 0;
    let bytes = msg.as_bytes();
    let mut i = 0;
    while i < see {
        let starts = (bytes[i] == b'-' || bytes[i].is_ascii_digit()) && bytes[i - 1] == b' ';
        if !starts {
            i += 1;
            continue;
        }
        let end = i + bytes[i..].iter().position(|&b| b == b')' || b == b' ').unwrap();
        for bad in ["nan", "inf", "-inf", "1e999", "1.2.3", "--1", "0x1", "NaN"] {
            let damaged = format!("{}{bad}{}", &msg[..i], &msg[end..]);
            let e = parser.parse(damaged.as_bytes(), &mut p).expect_err(&damaged[i.saturating_sub(20)..i + 8]);
            assert!(matches!(e.kind, PerceptionErrorKind::BadNumber(_)), "{e}");
            assert_eq!(e.offset, i, "{e}");
            assert!(all_finite(&p) && p == parser.perception());
        }
        checked += 1;
        i = end;
    }
    // time; GS t, sl, sr; quat 4, pos 3, GYR 3, ACC 3; 23 joints × (ax, vx).
    assert_eq!(checked, 1 + 3 + 4 + 3 + 3 + 3 + 46);
}

#[test]
fn random_damage_to_real_messages_never_panics_nor_leaks_non_finite_values() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let damage: &[&[u8]] = &[b"(", b")", b" ", b"x", b"\0", b"-", b".", b"9", b"e", b"\xff", b"nan", b"(HJ", b"(n q_hj1)", b"1e999"];
    for (robot, rec) in [("t1", t1_squat()), ("nao", nao_bend())] {
        let robot = Robot::builtin(robot).unwrap();
        let parser = PerceptionParser::new(&robot, "Recorder");
        let (mut p, mut general) = (parser.perception(), parser.perception());
        let (mut ok, mut err) = (0, 0);
        for round in 0..4000 {
            let mut msg = rec.server[round % rec.server.len()].as_bytes().to_vec();
            for _ in 0..1 + rng.next() % 3 {
                let at = (rng.next() as usize) % (msg.len() + 1);
                match rng.next() % 4 {
                    0 => {
                        let d = damage[(rng.next() as usize) % damage.len()];
                        msg.splice(at..at, d.iter().copied());
                    }
                    1 if at < msg.len() => {
                        msg.remove(at);
                    }
                    2 if at < msg.len() => msg[at] = rng.next() as u8,
                    _ => {
                        let len = (rng.next() as usize) % 40;
                        let end = (at + len).min(msg.len());
                        let copy = msg[at..end].to_vec();
                        msg.splice(at..at, copy);
                    }
                }
            }
            let r = parser.parse(&msg, &mut p);
            // The one-pass reading, where it accepts, and the token-by-token one agree.
            assert_eq!(r, parser.parse_general(&msg, &mut general));
            assert_eq!(p, general);
            match r {
                Ok(()) => {
                    ok += 1;
                    assert!(all_finite(&p));
                }
                Err(e) => {
                    err += 1;
                    assert!(e.offset <= msg.len());
                    assert_eq!(p, parser.perception());
                    assert!(!e.to_string().is_empty());
                }
            }
        }
        // Both outcomes occur: the loop exercises the error paths and the tolerant ones.
        assert!(ok > 100 && err > 100, "ok {ok}, err {err}");
    }
}
