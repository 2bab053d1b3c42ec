//! Snapshot tests of compiled behaviors: the IR pretty print and the disassembly of every example
//! and every corpus file, and the compiler's own invariants (register bounds, no read before
//! write, a deduplicated pool, shared and folded values).

use crate::support::*;
use mdlc::bc::compile::{compile, CompileError};
use mdlc::bc::disasm::disasm;
use mdlc::bc::{Func, Input, Op, PhaseKind, Program, Reg};
use mdlc::driver::{self, Options};
use mdlc::ir::{self, BinOp, Expr, ExprKind, Motion};
use mdlc::robot::Robot;
use mdlc::span::Span;
use std::collections::HashSet;
use std::path::Path;

/// The motion of a file that checks without errors.
fn motion(src: &str, robot: &Robot, name: &str) -> Motion {
    let checked = driver::check(src.as_bytes(), robot, &Options::default());
    let errors: Vec<_> = checked.diags.iter().filter(|d| d.is_error()).cloned().collect();
    assert!(errors.is_empty(), "{name}:\n{}", render(name, &checked.src, &errors));
    checked.motion.expect("a motion")
}

fn compiled(src: &str, robot: &Robot, name: &str) -> Program {
    let p = compile(&motion(src, robot, name), robot).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_invariants(&p, name);
    p
}

/// What the verifier will check, checked here directly.
fn assert_invariants(p: &Program, name: &str) {
    let first_temp = p.first_temp();
    let registers = p.registers as usize;
    assert!(first_temp <= registers, "{name}: the layout exceeds the register count");
    let mut bits: Vec<u64> = p.consts.iter().map(|c| c.to_bits()).collect();
    bits.sort_unstable();
    bits.dedup();
    assert_eq!(bits.len(), p.consts.len(), "{name}: a constant is in the pool twice");
    for (i, input) in p.inputs.iter().enumerate() {
        assert!(!p.inputs[..i].contains(input), "{name}: input {input:?} twice");
    }
    assert_eq!(p.spans.len(), p.code.len(), "{name}: every instruction has a span");
    assert!(p.spans.iter().enumerate().all(|(i, (pc, _))| *pc as usize == i), "{name}: spans sorted by pc");
    let mut next = 0;
    for (k, phase) in p.phases.iter().enumerate() {
        assert_eq!((phase.init.start, phase.init.end, phase.tick.end), (next, phase.tick.start, phase.tick.end.max(phase.tick.start)));
        next = phase.tick.end;
        let mut written: HashSet<Reg> = HashSet::new();
        for (block, range) in [("init", &phase.init), ("tick", &phase.tick)] {
            for pc in range.clone() {
                let op = &p.code[pc as usize];
                for r in op.reads() {
                    assert!((r as usize) < registers, "{name}: pc {pc} reads r{r} of {registers}");
                    assert!((r as usize) < first_temp || written.contains(&r), "{name}: phase {k} {block} pc {pc} reads r{r} before writing it");
                    assert!(!(block == "init" && r == Program::TIME), "{name}: an init block reads the time");
                }
                for w in op.writes() {
                    assert!((w as usize) >= first_temp && (w as usize) < registers, "{name}: pc {pc} writes r{w}");
                    written.insert(w);
                }
                if let Some(joint) = op.joint() {
                    assert!((joint as usize) < p.joints.len(), "{name}: pc {pc} emits joint {joint}");
                }
            }
            if block == "init" {
                for r in [Some(phase.duration), phase.substeps].into_iter().flatten() {
                    assert!((r as usize) < first_temp || written.contains(&r), "{name}: phase {k}'s duration r{r} is not written by its init block");
                }
            }
        }
    }
    assert_eq!(next as usize, p.code.len(), "{name}: the phases cover the code");
}

fn snapshot_both(path: &Path, what: &str) {
    let src = std::fs::read_to_string(path).unwrap();
    let robot = robot_for(path);
    let name = rel(path);
    let m = motion(&src, &robot, &name);
    let p = compile(&m, &robot).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_invariants(&p, &name);
    insta::assert_snapshot!(format!("{what}_ir"), ir::pretty::print(&m, &robot));
    insta::assert_snapshot!(format!("{what}_bytecode"), disasm(&p, Some(&src)));
}

#[test]
fn every_example_compiles_to_the_snapshotted_ir_and_bytecode() {
    insta::glob!("../../examples", "**/*.{xml,step}", |path| snapshot_both(path, "example"));
}

#[test]
fn every_corpus_file_compiles_to_the_snapshotted_ir_and_bytecode() {
    insta::glob!("../../tests/data/fcpcodebase", "*/*.xml", |path| snapshot_both(path, "corpus"));
}

/// The size targets of docs/bytecode.md ("Size"): the 19 FCPCodebase files in at most 12 KB
/// stripped and 20 KB with their source tables, and every example smaller than its source.
#[test]
fn the_bytecode_is_compact() {
    let size = |path: &Path, strip: bool| {
        let src = std::fs::read_to_string(path).unwrap();
        let robot = robot_for(path);
        let p = compiled(&src, &robot, &rel(path));
        let bytes = mdlc::bc::encode::encode(&p, strip);
        assert_eq!(mdlc::bc::load::load(&bytes, &robot).expect("loads").program(), &Program { spans: if strip { vec![] } else { p.spans.clone() }, ..p });
        (bytes.len(), src.len())
    };
    let corpus = files(&root().join("tests/data/fcpcodebase"), &["xml"]);
    assert_eq!(corpus.len(), 19);
    let stripped: usize = corpus.iter().map(|f| size(f, true).0).sum();
    let full: usize = corpus.iter().map(|f| size(f, false).0).sum();
    assert!(stripped <= 12 * 1024, "the corpus takes {stripped} bytes stripped");
    assert!(full <= 20 * 1024, "the corpus takes {full} bytes with its source tables");
    for f in files(&root().join("examples"), &["xml", "step"]) {
        let (bytes, source) = size(&f, false);
        assert!(bytes < source, "{}: {bytes} bytes of bytecode for {source} of source", rel(&f));
    }
}

fn count(p: &Program, range: std::ops::Range<u32>, pred: impl Fn(&Op) -> bool) -> usize {
    p.code[range.start as usize..range.end as usize].iter().filter(|op| pred(op)).count()
}

#[test]
fn the_pfs_walk_computes_its_shared_omega_once_per_phase_and_its_tick_is_fused() {
    let src = std::fs::read_to_string(root().join("examples/nao/pfs_forward_walk.xml")).unwrap();
    let p = compiled(&src, &nao(), "pfs_forward_walk.xml");
    let [phase] = p.phases.as_slice() else { panic!("one periodic phase") };
    assert_eq!(phase.kind, PhaseKind::Periodic);
    let tick = phase.tick.clone();
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::FourierTerm { .. })), 12);
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Emit { .. })), 12);
    // The rest of the tick zeroes the twelve position and velocity accumulators and ramps the
    // gain, `$kp0 + ($kp - $kp0) * min(t / $ramp, 1)`, once for all twelve joints: a division,
    // a minimum, a product and a sum (the difference is a constant of the phase's init).
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Mov { .. })), 24);
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Call2 { f: Func::Min, .. })), 1);
    assert_eq!(tick.len(), 48 + 4);
    // 2π/$T once, `$phi + pi` once per distinct phase and the ramp's `$kp - $kp0`, all in the
    // init block.
    assert_eq!(count(&p, phase.init.clone(), |op| matches!(op, Op::Div { .. })), 1);
    assert_eq!(count(&p, phase.init.clone(), |op| matches!(op, Op::Add { .. })), 4);
    assert_eq!(count(&p, phase.init.clone(), |op| matches!(op, Op::Sub { .. })), 1);
    assert_eq!(phase.init.len(), 6);
    let omegas: HashSet<Reg> = p.code[tick.start as usize..tick.end as usize]
        .iter()
        .filter_map(|op| match *op {
            Op::FourierTerm { omega, .. } => Some(omega),
            _ => None,
        })
        .collect();
    assert_eq!(omegas.len(), 1, "every term shares one omega register");
    // The parameters stay inputs (a run may override them); the cycle is the period $T itself.
    let t = p.params.iter().position(|(n, _)| n == "T").unwrap() as u16;
    let t_reg = p.input_reg(p.inputs.iter().position(|i| *i == Input::Param(t)).unwrap());
    assert_eq!(phase.duration, t_reg);
}

#[test]
fn a_value_many_joints_use_is_computed_once_per_tick() {
    let src = r#"<behavior name="Sway" type="slot">
        <slot name="a" delta="400">
            <move id="&LAnkle1;" angle="10*sin(2*pi/0.4*t) + |gyro.x|/10" />
            <move id="&RAnkle1;" angle="10*sin(2*pi/0.4*t) + |gyro.x|/10" />
            <move id="&LKnee;" angle="-20 - 10*sin(2*pi/0.4*t)" />
        </slot>
    </behavior>"#;
    let p = compiled(src, &nao(), "sway.xml");
    let tick = p.phases[0].tick.clone();
    // t·(2π/0.4), its sine, ·10, |gyro.x|, /10, the sum; then -20 - ... for the knee.
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Mul { .. })), 2);
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Call1 { .. })), 2);
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::Div { .. } | Op::Add { .. } | Op::Sub { .. })), 3);
    assert_eq!(count(&p, tick.clone(), |op| matches!(op, Op::SineInterp { .. })), 3);
    assert!(p.phases[0].init.is_empty(), "nothing to compute once: the duration is the constant 0.4 s");
    assert!(p.consts.contains(&(std::f64::consts::TAU / 0.4)), "2*pi/0.4 is folded");
}

fn num(v: f64) -> Box<Expr> {
    Box::new(Expr::constant(v, Span::default()))
}

fn bin(op: BinOp, a: Box<Expr>, b: Box<Expr>) -> Box<Expr> {
    Box::new(Expr { kind: ExprKind::Binary(op, a, b), span: Span::default() })
}

/// A one-slot motion moving LKnee to `target` over 0.4 s.
fn slot_motion(target: Expr) -> Motion {
    let mv = ir::SlotMove {
        joint: 8,
        target,
        phasei: *num(-std::f64::consts::FRAC_PI_2),
        phasef: *num(std::f64::consts::FRAC_PI_2),
        gains: ir::Gains::default(),
        shown_sign: 1.0,
        span: Span::default(),
    };
    let slot = ir::Slot { name: None, duration: *num(0.4), interp: ir::Interp::Sine, moves: vec![mv], span: Span::default() };
    Motion {
        robot: "nao".into(),
        params: vec![],
        phases: vec![ir::Phase::Slot(slot)],
        limits: ir::LimitPolicy::Reject,
        control: ir::Control::Pid,
        step_timeout: ir::DEFAULT_STEP_TIMEOUT,
        repeat: None,
        span: Span::default(),
    }
}

#[test]
fn a_constant_expression_folds_into_one_pool_entry() {
    // (1 - 2^4)*5, unfolded (the lowering folds it too; this checks the compiler on its own).
    let e = bin(BinOp::Mul, bin(BinOp::Sub, num(1.0), bin(BinOp::Pow, num(2.0), num(4.0))), num(5.0));
    let p = compile(&slot_motion(*e), &nao()).unwrap();
    assert_invariants(&p, "folded");
    assert!(p.consts.contains(&-75.0));
    assert!(!p.consts.contains(&16.0) && !p.consts.contains(&-15.0), "no intermediate value is kept: {:?}", p.consts);
    assert_eq!(p.code.len(), 2, "one sine interpolation and one emit: {:?}", p.code);
    let Op::SineInterp { to, .. } = p.code[0] else { panic!("{:?}", p.code[0]) };
    assert_eq!(p.consts[to as usize - 1 - p.inputs.len()], -75.0);
}

#[test]
fn equal_constants_share_one_register_but_minus_zero_is_its_own() {
    // A −0 made by hand (`Expr::constant` makes it 0): the compiler's pool tells them apart.
    let minus_zero = Box::new(Expr { kind: ExprKind::Const(-0.0), span: Span::default() });
    let e = bin(BinOp::Add, bin(BinOp::Mul, num(0.4), Box::new(Expr { kind: ExprKind::Time, span: Span::default() })), minus_zero);
    let p = compile(&slot_motion(*e), &nao()).unwrap();
    assert_invariants(&p, "constants");
    // 0.4 is both the duration and a factor; -0 differs from the accumulator-free pool's 0 gains.
    assert_eq!(p.consts.iter().filter(|c| **c == 0.4).count(), 1);
    assert!(p.consts.iter().any(|c| c.to_bits() == (-0.0f64).to_bits()));
    assert_eq!(p.phases[0].duration, p.const_reg(p.consts.iter().position(|c| *c == 0.4).unwrap()));
}

#[test]
fn a_duration_read_from_a_sensor_is_frozen_by_the_init_block() {
    let src = r#"<behavior name="Wait" type="slot">
        <slot name="a" delta="200 + |gyro.x|"><move id="&LKnee;" angle="-10" /></slot>
    </behavior>"#;
    let p = compiled(src, &nao(), "frozen.xml");
    let phase = &p.phases[0];
    assert!(phase.duration as usize >= p.first_temp(), "the duration is a register the init block writes");
    assert_eq!(phase.init.len(), 3, "|gyro.x|, + 200, ms → s: {}", disasm(&p, Some(src)));
    let Op::SineInterp { duration, .. } = p.code[phase.tick.start as usize] else { panic!("a sine interpolation") };
    assert_eq!(duration, phase.duration);
}

#[test]
fn a_step_script_compiles_to_step_moves_from_the_start_angles_and_a_wait() {
    let src = "j8 -60 2 j9 -60 2 g4 N3\nw10\nj8 0 2\n";
    let robot = nao();
    let p = compiled(src, &robot, "bend.step");
    let kinds: Vec<PhaseKind> = p.phases.iter().map(|ph| ph.kind).collect();
    assert_eq!(kinds, [PhaseKind::Steps, PhaseKind::Wait, PhaseKind::Steps]);
    let value = |r: Reg| p.consts[r as usize - 1 - p.inputs.len()];
    assert_eq!(p.phases[0].substeps.map(value), Some(3.0));
    assert_eq!(p.phases[2].substeps.map(value), Some(1.0));
    assert_eq!(value(p.phases[1].duration), 10.0);
    assert!(p.phases[1].tick.is_empty());
    let Op::Step { joint, from, gain, .. } = p.code[p.phases[2].tick.start as usize] else { panic!("a step") };
    assert_eq!(joint, 8);
    assert_eq!(p.inputs[from as usize - 1], Input::StartAngle(8));
    assert_eq!(value(gain), robot.default_gains.kp, "no `g`: the robot's default kp");
}

#[test]
fn a_motion_is_compiled_only_for_the_robot_it_was_resolved_against() {
    let m = slot_motion(*num(10.0));
    let t1 = Robot::builtin("t1").unwrap();
    assert_eq!(compile(&m, &t1).unwrap_err().to_string(), "the motion was resolved against robot `nao`, not `t1`");
}

fn leaf(kind: ExprKind) -> Box<Expr> {
    Box::new(Expr { kind, span: Span::default() })
}

#[test]
fn the_ir_printer_writes_the_fewest_parentheses_and_names_what_expressions_read() {
    let robot = nao();
    let gyro = robot.sensors.iter().position(|s| s.name == "gyro.x").unwrap() as u32;
    // -(|gyro.x| + joint.LKnee)^2 * (t - $A) / 3*pi/2
    let sum = bin(BinOp::Add, leaf(ExprKind::Call(ir::Func::Abs, vec![*leaf(ExprKind::Sensor(gyro))])), leaf(ExprKind::JointAngle(8)));
    let neg = leaf(ExprKind::Neg(bin(BinOp::Pow, sum, num(2.0))));
    let diff = bin(BinOp::Sub, leaf(ExprKind::Time), leaf(ExprKind::Param(0)));
    let e = bin(BinOp::Div, bin(BinOp::Mul, neg, diff), num(3.0 * std::f64::consts::PI / 2.0));
    let mut m = slot_motion(*e);
    m.params.push(ir::Param { name: "A".into(), value: Some(0.5), range: None, span: Span::default(), used_at: None });
    let text = ir::pretty::print(&m, &robot);
    assert!(text.contains("LKnee -> -(|gyro.x| + joint.LKnee)^2*(t - $A)/(3*pi/2) °"), "{text}");
    assert!(text.contains("param $A = 0.5"), "{text}");
    // (a^3)^2 needs them, a^3^2 would not; a + (t - (a - 1)) keeps both pairs: `+ -` are
    // left-associative.
    let pow = bin(BinOp::Pow, bin(BinOp::Pow, leaf(ExprKind::Param(0)), num(3.0)), num(2.0));
    let sub = bin(BinOp::Sub, leaf(ExprKind::Time), bin(BinOp::Sub, leaf(ExprKind::Param(0)), num(1.0)));
    let mut m2 = slot_motion(*bin(BinOp::Add, pow, sub));
    m2.params = m.params.clone();
    assert!(ir::pretty::print(&m2, &robot).contains("LKnee -> ($A^3)^2 + (t - ($A - 1)) °"));
}

#[test]
fn a_motion_the_checker_would_refuse_is_an_error_not_a_panic() {
    let robot = nao();
    let cases = [
        (ExprKind::Sensor(999), "sensor index 999 is not a sensor of `nao`"),
        (ExprKind::JointAngle(999), "joint id 999 is not a joint of `nao`"),
        (ExprKind::Param(0), "parameter index 0 is not a parameter of the motion"),
    ];
    for (kind, message) in cases {
        let e = compile(&slot_motion(*leaf(kind)), &robot).unwrap_err();
        assert!(!e.is_limit(), "{e:?}");
        assert_eq!(e.to_string(), message);
    }
    let mut m = slot_motion(*leaf(ExprKind::Param(0)));
    m.params.push(ir::Param { name: "p3".into(), value: None, range: None, span: Span::default(), used_at: None });
    assert_eq!(compile(&m, &robot).unwrap_err(), CompileError::ParamWithoutValue { name: "p3".into() });
    assert_eq!(compile(&m, &robot).unwrap_err().to_string(), "parameter `p3` has no value");
}

#[test]
fn a_wait_read_from_a_sensor_and_the_time_in_a_duration_are_fixed_at_the_phase_start() {
    let robot = nao();
    let gyro = robot.sensors.iter().position(|s| s.name == "gyro.x").unwrap() as u32;
    let wait = ir::Steps::Wait { cycles: *leaf(ExprKind::Sensor(gyro)), span: Span::default() };
    let mut m = slot_motion(*num(1.0));
    m.phases = vec![ir::Phase::Steps(wait)];
    let p = compile(&m, &robot).unwrap();
    assert_invariants(&p, "wait");
    // The sensor is copied once, so the cycle count does not follow it tick by tick.
    let phase = &p.phases[0];
    assert!(matches!(p.code[phase.init.start as usize], Op::Mov { .. }));
    assert_eq!((phase.init.len(), phase.tick.len()), (1, 0));
    // `t` in a duration is the phase's local time at its start, 0: 0.4 + t is 0.4.
    let duration = bin(BinOp::Add, num(0.4), leaf(ExprKind::Time));
    let mut m = slot_motion(*num(1.0));
    let ir::Phase::Slot(s) = &mut m.phases[0] else { panic!("a slot") };
    s.duration = *duration;
    let p = compile(&m, &robot).unwrap();
    assert_eq!(p.phases[0].duration, p.const_reg(p.consts.iter().position(|c| *c == 0.4).unwrap()));
}
