//! FCP's runtime rules (docs/semantics.md, "FCP slot behaviors"), each pinned on a hand-made
//! behavior and checked in the bytecode engine and the reference interpreter alike, with values
//! computed by hand from FCPCodebase's rules.

use crate::support::*;
use mdlc::bc::compile::compile;
use mdlc::bc::load::verify;
use mdlc::bc::Control;
use mdlc::driver::Options;
use mdlc::ir::reference::Reference;
use mdlc::vm::{Commands, Config, Engine, Sensors, CYCLE};

const HEAD1: usize = 0;
const HEAD2: usize = 1;
const LTHIGH2: usize = 6;

fn fcp(slots: &str) -> String {
    format!(r#"<behavior description="test" auto_head="0">{slots}</behavior>"#)
}

/// Runs an FCP behavior on the NAO in both interpreters, feeding `measured(tick)` as every
/// joint's angle map; returns the engine's commands per tick after checking the reference's
/// are the same.
fn run(src: &str, ticks: usize, measured: impl Fn(usize) -> Vec<(usize, f64)>) -> Vec<Commands> {
    let robot = nao();
    let checked = mdlc::driver::check(src.as_bytes(), &robot, &Options::default());
    assert!(!checked.diags.iter().any(|d| d.is_error()), "{:?}", checked.diags);
    let motion = checked.motion.expect("a motion");
    assert_eq!(motion.control, Control::FcpStep);
    let program = verify(compile(&motion, &robot).expect("compiles")).expect("verifies");
    let mut engine = Engine::new(program, None, Config::default());
    let mut reference = Reference::new(&motion, &robot, None, Config::default());
    (0..ticks)
        .map(|k| {
            let mut joints = vec![0.0; robot.joints.len()];
            for (j, v) in measured(k) {
                joints[j] = v;
            }
            let sensors = Sensors { time: k as f64 * CYCLE, joints, sensors: vec![0.0; robot.sensors.len()] };
            let want = reference.tick(&sensors);
            let got = engine.tick(&sensors).clone();
            for (j, (w, g)) in want.joints.iter().zip(&got.joints).enumerate() {
                let same = w.active == g.active && (w.target - g.target).abs() < 1e-9 && (w.command - g.command).abs() < 1e-9;
                assert!(same, "tick {k}, joint {j}: reference {w:?}, engine {g:?}");
            }
            got
        })
        .collect()
}

fn targets(out: &[Commands], j: usize) -> Vec<f64> {
    out.iter().map(|c| (c.joints[j].target * 1e6).round() / 1e6).collect()
}

#[test]
fn a_slot_starts_from_the_target_as_written_of_the_slot_before_it_unclipped() {
    // Slot 1 writes 265° on LThigh2, whose range ends at 100°; slot 2 moves it to 0° in four
    // cycles. FCP ramps slot 2 from 265: 198.75, 132.5, 66.25, 0 (clipped to 100, 100, 66.25, 0).
    // From the measured angle (0°, the joint never moves here) every target of slot 2 would be 0.
    let src = fcp(r#"<slot delta="0.04"><move id="6" angle="265"/></slot><slot delta="0.08"><move id="6" angle="0"/></slot>"#);
    let out = run(&src, 6, |_| vec![]);
    assert_eq!(targets(&out, LTHIGH2), [100.0, 100.0, 100.0, 100.0, 66.25, 0.0]);
}

#[test]
fn a_joint_first_named_in_a_later_slot_starts_from_its_angle_when_the_behavior_started() {
    // Head2 measures 10° at the start and 30° by the time slot 2 starts; slot 2 ramps it from 10.
    let src = fcp(r#"<slot delta="0.04"><move id="0" angle="20"/></slot><slot delta="0.04"><move id="1" angle="40"/></slot>"#);
    let out = run(&src, 4, |k| vec![(HEAD2, if k == 0 { 10.0 } else { 30.0 })]);
    assert_eq!(targets(&out, HEAD2)[2..], [25.0, 40.0]);
    assert!(!out[2].joints[HEAD1].active, "FCP slots leave the joints they do not name inactive");
}

#[test]
fn the_ramp_runs_on_past_its_target_on_a_last_cycle_beyond_delta() {
    // δ = 50 ms: progress (elapsed + 20)/50 = 0.4, 0.8, 1.2 on the three cycles before elapsed
    // reaches δ, so the last target is 12° for a 10° move from 0; the next slot starts from 10.
    let src = fcp(r#"<slot delta="0.05"><move id="0" angle="10"/></slot><slot delta="0.04"><move id="0" angle="20"/></slot>"#);
    let out = run(&src, 5, |_| vec![]);
    assert_eq!(targets(&out, HEAD1), [4.0, 8.0, 12.0, 15.0, 20.0]);
}

#[test]
fn the_step_rule_commands_the_remaining_error_less_the_predicted_move() {
    // FCPCodebase's own example: Head1 from 0° to 10°, the angle reported one cycle late.
    // Cycle 0: error 10, nothing predicted: 7.03 °/step (the most). Cycle 1: still reported 0,
    // 7.03 predicted: 2.97 °/step. Cycle 2: reported 7.03, 2.97 predicted: 0. Cycle 3: reported
    // 10 and nothing predicted: at rest. Commands are °/step × 0.87266463 rad/s, shown in °/s.
    let src = fcp(r#"<slot delta="0.02"><move id="0" angle="10"/></slot>"#);
    let reported = [0.0, 0.0, 7.03, 10.0];
    let out = run(&src, 4, |k| vec![(HEAD1, reported[k])]);
    let per_step = |c: &Commands| c.joints[HEAD1].command.to_radians() / 0.87266463;
    let steps: Vec<f64> = out.iter().map(|c| (per_step(c) * 1e4).round() / 1e4).collect();
    assert_eq!(steps, [7.03, 2.97, 0.0, 0.0]);
    // The command sent is FCP's: 7.03 × 0.87266463 rad/s.
    assert!((out[0].joints[HEAD1].command.to_radians() - 7.03 * 0.87266463).abs() < 1e-12);
}

#[test]
fn joints_rest_only_when_every_commanded_joint_has_settled() {
    // Head1 sits 0.005° off its target; Head2 is 5° off: Head1 still gets its small correction
    // (−0.005 °/step), because FCP leaves joints at rest only all together. Cycle 1: Head2 is
    // reported late (0°) with 5° predicted, so both corrections are 0 by the formula; cycle 2:
    // both within 0.012° with nothing predicted, so both rest.
    let src = fcp(r#"<slot delta="0.02"><move id="0" angle="10"/><move id="1" angle="5"/></slot>"#);
    let out = run(&src, 3, |k| vec![(HEAD1, 10.005), (HEAD2, if k < 2 { 0.0 } else { 5.005 })]);
    let per_step = |c: &Commands, j: usize| c.joints[j].command.to_radians() / 0.87266463;
    assert!((per_step(&out[0], HEAD1) + 0.005).abs() < 1e-9 && (per_step(&out[0], HEAD2) - 5.0).abs() < 1e-9);
    // (FCP's two constants multiply to 0.99999997, not 1: a remainder of 1.4e-7 °/step.)
    assert!(per_step(&out[1], HEAD2).abs() < 1e-6);
    assert_eq!([out[2].joints[HEAD1].command, out[2].joints[HEAD2].command], [0.0, 0.0]);
}

#[test]
fn the_control_law_is_carried_in_the_bytecode_file() {
    let robot = nao();
    let compiled = |src: &str| {
        let checked = mdlc::driver::check(src.as_bytes(), &robot, &Options::default());
        compile(&checked.motion.expect("a motion"), &robot).expect("compiles")
    };
    let fcp_program = compiled(&fcp(r#"<slot delta="0.02"><move id="0" angle="10"/></slot>"#));
    let seed_program = compiled(r#"<behavior name="b" type="slot"><slot name="s" delta="200"><move id="0" angle="10"/></slot></behavior>"#);
    for (program, control) in [(fcp_program, Control::FcpStep), (seed_program, Control::Pid)] {
        let bytes = mdlc::bc::encode::encode(&program, false);
        let loaded = mdlc::bc::load::load(&bytes, &robot).expect("loads");
        assert_eq!(loaded.program().control, control);
    }
}

/// FCP's slot engine and joint control as FCPCodebase writes them (`Slot_Engine.execute`,
/// `Robot.set_joints_target_position_direct`), in FCP's joint order and sign convention: a
/// third, plain reading of the rules, to hold `mdlc run` to on real angles.
struct FcpRuntime {
    /// Per slot: δ in ms, FCP ids, angles.
    slots: Vec<(f64, Vec<usize>, Vec<f64>)>,
    slot: usize,
    slot_start_ms: f64,
    start_angles: Vec<f64>,
    last_speed: Vec<f64>,
    /// Per FCP id: (min, max) in FCP's convention.
    limits: Vec<(f64, f64)>,
}

impl FcpRuntime {
    fn new(src: &str, limits: Vec<(f64, f64)>, angles: &[f64]) -> FcpRuntime {
        let attr = |tag: &str, name: &str| -> f64 {
            let at = tag.find(&format!("{name}=\"")).expect("the attribute") + name.len() + 2;
            tag[at..at + tag[at..].find('"').unwrap()].parse().expect("a number")
        };
        let mut slots = Vec::new();
        for slot in src.split("<slot ").skip(1) {
            let delta = attr(slot, "delta") * 1000.0;
            let moves: Vec<&str> = slot.split("<move ").skip(1).collect();
            let ids = moves.iter().map(|m| attr(m, "id") as usize).collect();
            slots.push((delta, ids, moves.iter().map(|m| attr(m, "angle")).collect()));
        }
        let n = limits.len();
        FcpRuntime { slots, slot: 0, slot_start_ms: 0.0, start_angles: angles.to_vec(), last_speed: vec![0.0; n], limits }
    }

    /// One step at local time `now_ms` with the reported angles: every joint's speed, rad/s, or
    /// `None` once the behavior has finished.
    fn step(&mut self, now_ms: f64, angles: &[f64]) -> Option<Vec<f64>> {
        let mut elapsed = now_ms - self.slot_start_ms;
        let (delta, ids, targets) = self.slots[self.slot].clone();
        let (mut delta, mut ids, mut targets) = (delta, ids, targets);
        if elapsed >= delta {
            for (&i, &a) in ids.iter().zip(&targets) {
                self.start_angles[i] = a;
            }
            if self.slot + 1 == self.slots.len() {
                return None;
            }
            self.slot += 1;
            elapsed = 0.0;
            self.slot_start_ms = now_ms;
            (delta, ids, targets) = self.slots[self.slot].clone();
        }
        let progress = (elapsed + 20.0) / delta;
        let values: Vec<f64> = ids
            .iter()
            .zip(&targets)
            .map(|(&i, &a)| {
                let v = (a - self.start_angles[i]) * progress + self.start_angles[i];
                v.clamp(self.limits[i].0, self.limits[i].1)
            })
            .collect();
        let mut speed = vec![0.0; self.limits.len()];
        let predicted: Vec<f64> = ids.iter().map(|&i| (self.last_speed[i] * 1.1459156).clamp(-7.03, 7.03)).collect();
        let reported: Vec<f64> = ids.iter().zip(&values).map(|(&i, v)| v - angles[i]).collect();
        let at_rest = reported.iter().all(|d| d.abs() < 0.012) && predicted.iter().all(|p| p.abs() < 0.012);
        if !at_rest {
            for (k, &i) in ids.iter().enumerate() {
                speed[i] = (reported[k] - predicted[k]).clamp(-7.03, 7.03) * 0.87266463;
            }
        }
        self.last_speed = speed.clone();
        Some(speed)
    }
}

/// Every joint angle of a SimSpark perception (°), by effector-perceptor name.
fn hinge_angles(msg: &str) -> std::collections::HashMap<String, f64> {
    msg.split("(HJ (n ")
        .skip(1)
        .map(|part| {
            let name = &part[..part.find(')').unwrap()];
            let at = part.find("(ax ").unwrap() + 4;
            (name.to_string(), part[at..at + part[at..].find(')').unwrap()].parse().unwrap())
        })
        .collect()
}

#[test]
fn fcps_kick_sends_what_fcps_runtime_sends_on_the_angles_of_a_real_simspark_session() {
    use crate::run::{against_fake, nao_options, nodes, server_messages};
    let nao = crate::support::nao_on_simspark();
    let path = "tests/data/fcpcodebase/r0/Kick_Motion.xml";
    let src = std::fs::read_to_string(root().join(path)).unwrap();
    // The recording's perceptions, replayed whatever the agent sends: real angles, with the
    // knees moving from cycle 50 on (the recorded agent bent them). Start the kick at cycle 40.
    let replies: Vec<String> = server_messages("simspark_nao_bend.jsonl");
    let (skip, cycles) = (40, 17);
    let mut replay = vec![replies[0].clone()];
    replay.extend(replies[1 + skip..].iter().cloned());
    let opts = mdlc::agent::Options { duration: Some(cycles as f64 * CYCLE), ..nao_options() };
    let (result, sent, _) = against_fake(&nao, path, replay.clone(), &opts);
    result.unwrap_or_else(|e| panic!("{e}"));

    // FCP's convention: by FCP id, re-signed where the robot file says so.
    let by_fcp: Vec<&mdlc::robot::Joint> = (0..22).map(|i| nao.fcp_joint(i).unwrap_or_else(|| panic!("no FCP id {i}"))).collect();
    let fcp_angles = |msg: &str| -> Vec<f64> {
        let raw = hinge_angles(msg);
        by_fcp.iter().map(|j| j.fcp_sign * raw[&j.perceptor]).collect()
    };
    let limits = by_fcp.iter().map(|j| if j.fcp_sign < 0.0 { (-j.max, -j.min) } else { (j.min, j.max) }).collect();
    let mut fcp = FcpRuntime::new(&src, limits, &fcp_angles(&replay[1]));
    let mut checked = 0;
    let mut moved = 0;
    for k in 0..cycles {
        let Some(want) = fcp.step(k as f64 * 20.0, &fcp_angles(&replay[1 + k])) else { break };
        // The agent's reply to that perception: one hinge velocity per effector, rad/s.
        let sent: std::collections::HashMap<String, f64> =
            nodes(&sent[2 + k]).into_iter().filter(|n| n.len() == 2).map(|n| (n[0].clone(), n[1].parse().unwrap())).collect();
        for (i, j) in by_fcp.iter().enumerate() {
            let got = sent[&j.effector];
            // FCP sends 5 decimals, mdlc 4: they agree within the rounding of the shorter.
            assert!((got - j.fcp_sign * want[i]).abs() <= 5.1e-5, "cycle {k}, FCP id {i} ({}): mdlc {got}, FCP {}", j.name, want[i]);
            moved += usize::from(want[i].abs() > 0.1);
        }
        checked += 1;
    }
    assert_eq!(checked, 17, "the kick's two slots last 11 + 6 cycles");
    assert!(moved > 50, "the kick moves its joints ({moved} joint-cycles above 0.1 rad/s)");
}

#[test]
fn the_trace_of_fcps_get_up_front_shows_each_slot_ramping_from_the_last_target_as_written() {
    // Get_Up_Front writes 265° and more on the hip pitches (range −25°..100°): the targets stay
    // clipped at 100° well into the slots that move the hips back, which ramp from those angles.
    let dir = std::env::temp_dir().join(format!("mdlc-fcp-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("get_up_front.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .args(["trace", "tests/data/fcpcodebase/r0/Get_Up_Front.xml", "--csv"])
        .arg(&csv)
        .current_dir(root())
        .output()
        .expect("mdlc runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let columns = ["time_s", "LThigh2_target_deg", "RThigh2_target_deg", "LKnee_target_deg", "LAnkle1_target_deg"];
    let at: Vec<usize> = columns.iter().map(|c| header.iter().position(|h| h == c).unwrap_or_else(|| panic!("no {c}"))).collect();
    let mut table = format!("{}\n", columns.join(" "));
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        table.push_str(&at.iter().map(|&i| format!("{:>9}", cells[i])).collect::<Vec<_>>().join(" "));
        table.push('\n');
    }
    insta::assert_snapshot!(table);
}
