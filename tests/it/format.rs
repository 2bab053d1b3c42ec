//! The `.mdlb` file format (docs/bytecode.md): round trips, the checked-in golden file, every
//! rejection of the loader and verifier, and garbage that must be refused without a panic.

use crate::support::Rng;
use mdlc::bc::encode::{crc32, encode, seal, FLAG_FCP_STEP, FLAG_SOURCES, HEADER_LEN, VERSION};
use mdlc::bc::load::{header, load, verify, LoadError, MAX_BODY};
use mdlc::bc::program::joint_table;
use mdlc::bc::{Func, Input, Op, Phase, PhaseKind, Program};
use mdlc::robot::Robot;
use mdlc::span::Span;
use std::f64::consts::{FRAC_PI_2, PI};

const INPUTS: usize = 6;
const CONSTS: usize = 16;

/// Input register `i`.
fn inp(i: usize) -> u16 {
    (1 + i) as u16
}

/// Constant register `i`.
fn c(i: usize) -> u16 {
    (1 + INPUTS + i) as u16
}

/// Temporary `i`.
fn t(i: usize) -> u16 {
    (1 + INPUTS + CONSTS + i) as u16
}

fn nao() -> Robot {
    Robot::builtin("nao").unwrap()
}

/// A small but complete program for the NAO: every instruction, every phase kind, every input
/// kind, a source table. Built by hand so that it does not depend on the compiler.
fn sample() -> Program {
    let gains = |joint| Op::Emit { joint, pos: t(1), vel: t(2), kp: c(4), ki: c(5), kd: c(6) };
    let code = vec![
        // phase 0, a seed slot: init 0..1, tick 1..12
        Op::Mov { dst: t(0), a: c(0) },
        Op::Call1 { f: Func::Abs, dst: t(3), a: inp(0) },
        Op::Add { dst: t(4), a: c(1), b: t(3) },
        Op::Pow { dst: t(5), a: inp(5), b: c(13) },
        Op::Div { dst: t(6), a: t(5), b: c(12) },
        Op::Sub { dst: t(7), a: t(4), b: t(6) },
        Op::Mul { dst: t(7), a: t(7), b: c(11) },
        Op::Neg { dst: t(8), a: c(14) },
        Op::Call2 { f: Func::Min, dst: t(9), a: t(7), b: t(8) },
        Op::Clamp { dst: t(9), x: t(9), lo: c(14), hi: c(15) },
        Op::SineInterp { pos: t(1), vel: t(2), from: inp(2), to: t(9), phasei: c(2), phasef: c(3), duration: t(0) },
        gains(0),
        // phase 1, an FCP slot: init 12..12, tick 12..14
        Op::LinearInterp { pos: t(1), vel: t(2), from: inp(3), to: c(14), duration: c(0) },
        gains(1),
        // phase 2, a step sequence: init 14..15, tick 15..18
        Op::Mov { dst: t(0), a: c(10) },
        Op::Step { joint: 1, from: inp(3), to: c(1), tol: c(11), gain: c(4) },
        Op::Call2 { f: Func::Atan2, dst: t(1), a: c(11), b: inp(1) },
        Op::Step { joint: 2, from: inp(4), to: t(1), tol: c(11), gain: c(4) },
        // phase 3, a wait: no code; phase 4, periodic: init 18..19, tick 19..24
        Op::Mov { dst: t(0), a: c(12) },
        Op::Mov { dst: t(1), a: c(5) },
        Op::Mov { dst: t(2), a: c(5) },
        Op::FourierTerm { pos: t(1), vel: t(2), amp: inp(5), omega: c(7), phase: c(8), offset: c(5) },
        Op::FourierTerm { pos: t(1), vel: t(2), amp: c(1), omega: c(7), phase: c(2), offset: c(8) },
        gains(2),
        // phase 5, periodic: one `odw` (the right leg, trailing) on constant blocks
        Op::Odw { leg: 3, out: t(0), args: c(0), geom: c(9) },
        Op::Emit { joint: 0, pos: t(0), vel: c(5), kp: c(4), ki: c(5), kd: c(6) },
    ];
    let phase = |kind, init: std::ops::Range<u32>, tick: std::ops::Range<u32>, duration, substeps| Phase { kind, init, tick, duration, substeps };
    let robot = nao();
    Program {
        robot: "nao".into(),
        joints: joint_table(&robot),
        sensors: robot.sensors.iter().map(|s| s.name.clone()).collect(),
        params: vec![("amp".into(), 10.0)],
        default_gains: [8.0, 0.0, 0.05],
        control: mdlc::bc::Control::Pid,
        step_timeout: 2.5,
        repeat: Some(mdlc::bc::program::Repeat::Times(4)),
        inputs: vec![Input::Sensor(0), Input::Joint(1), Input::StartAngle(0), Input::StartAngle(1), Input::StartAngle(2), Input::Param(0)],
        consts: vec![0.5, 30.0, -FRAC_PI_2, FRAC_PI_2, 8.0, 0.0, 0.05, 2.0 * PI / 0.4, 0.25, 5.0, 2.0, 1.0, 0.4, 2.0, -45.0, 45.0],
        registers: t(10),
        code,
        phases: vec![
            phase(PhaseKind::Slot { hold: true }, 0..1, 1..12, t(0), None),
            phase(PhaseKind::Slot { hold: false }, 12..12, 12..14, c(0), None),
            phase(PhaseKind::Steps, 14..15, 15..18, c(0), Some(t(0))),
            phase(PhaseKind::Wait, 18..18, 18..18, c(9), None),
            phase(PhaseKind::Periodic, 18..19, 19..24, t(0), None),
            phase(PhaseKind::Periodic, 24..24, 24..26, c(0), None),
        ],
        spans: vec![(0, Span::new(10, 14)), (1, Span::new(20, 31)), (10, Span::new(5, 60)), (21, Span::new(100, 140))],
    }
}

fn stripped() -> Program {
    Program { spans: vec![], ..sample() }
}

fn empty() -> Program {
    Program {
        params: vec![],
        default_gains: [0.0; 3],
        step_timeout: 2.0,
        repeat: None,
        inputs: vec![],
        consts: vec![],
        registers: 1,
        code: vec![],
        phases: vec![],
        spans: vec![],
        ..sample()
    }
}

fn loads(bytes: &[u8]) -> Result<Program, LoadError> {
    load(bytes, &nao()).map(|v| v.program().clone())
}

fn refused(bytes: &[u8]) -> LoadError {
    match load(bytes, &nao()) {
        Ok(_) => panic!("the loader accepted a bad file"),
        Err(e) => e,
    }
}

/// `p` is refused by `verify` and, written to a file, by `load`, with the same error.
fn rejected(p: Program) -> LoadError {
    let from_file = refused(&encode(&p, false));
    let e = verify(p).expect_err("the verifier accepted a bad program");
    // compared as text: a NaN in an error is not equal to itself
    assert_eq!(format!("{e:?}"), format!("{from_file:?}"));
    e
}

/// Recomputes the checksum of a file whose bytes were edited.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let end = bytes.len() - 4;
    let crc = crc32(&bytes[..end]);
    bytes[end..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

/// The body of a file, inflated.
fn body_of(bytes: &[u8]) -> Vec<u8> {
    let h = header(bytes).unwrap();
    miniz_oxide::inflate::decompress_to_vec(&bytes[h.body_at..bytes.len() - 4]).unwrap()
}

/// The file `bytes` with its body replaced by `body` (declared with its length).
fn with_body(bytes: &[u8], body: &[u8]) -> Vec<u8> {
    let h = header(bytes).unwrap();
    seal(h.flags, &h.robot, h.digest, body)
}

/// The sample file with its body edited.
fn edit(f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let bytes = encode(&sample(), false);
    let mut body = body_of(&bytes);
    f(&mut body);
    with_body(&bytes, &body)
}

/// Where the sample's body parts start (docs/bytecode.md, "The body"), checked against the
/// bytes they must hold there.
struct Layout;

impl Layout {
    /// The parameter count: after the gains 8, 0, 0.05 (2 bytes each), the step timeout 2.5 (2)
    /// and the repeat count 4 (1, as 6).
    const PARAMS: usize = 9;
    /// The input count: after the 1 parameter, `amp` (1 + 3 bytes) = 10 (2 bytes: 1e1).
    const INPUTS: usize = Layout::PARAMS + 1 + 4 + 2;
    /// The first instruction's opcode: after the 6 inputs (1 byte each), the 16 constants, the
    /// register count and the instruction count.
    fn code(body: &[u8]) -> usize {
        let consts = Layout::INPUTS + 1 + INPUTS;
        assert_eq!(body[consts], CONSTS as u8);
        // 0.5, 30, -pi/2, pi/2, 8, 0, 0.05, 2pi/0.4, 0.25, 5, 2, 1, 0.4, 2, -45, 45: each 2
        // bytes as a decimal, but the three that are not short decimals (9 bytes as f64)
        let registers = consts + 1 + 13 * 2 + 3 * 9;
        assert_eq!((body[registers], body[registers + 1]), (t(10) as u8, 26));
        registers + 2
    }
}

#[test]
fn the_sample_program_is_valid() {
    verify(sample()).unwrap();
    verify(stripped()).unwrap();
    verify(empty()).unwrap();
}

#[test]
fn encode_then_load_gives_the_same_program() {
    for p in [sample(), stripped(), empty(), Program { control: mdlc::bc::Control::FcpStep, ..sample() }] {
        assert_eq!(loads(&encode(&p, false)).unwrap(), p);
    }
    assert_eq!(loads(&encode(&sample(), true)).unwrap(), stripped());
}

#[test]
fn the_source_flag_says_whether_the_source_table_is_there() {
    let flags = |b: &[u8]| header(b).unwrap().flags;
    assert_eq!(flags(&encode(&sample(), false)), FLAG_SOURCES);
    assert_eq!(flags(&encode(&sample(), true)), 0);
    assert_eq!(flags(&encode(&stripped(), false)), 0);
    assert_eq!(flags(&encode(&Program { control: mdlc::bc::Control::FcpStep, ..sample() }, false)), FLAG_SOURCES | FLAG_FCP_STEP);
    assert!(encode(&sample(), true).len() < encode(&sample(), false).len());
}

#[test]
fn encoding_is_deterministic_and_matches_the_documented_layout() {
    let bytes = encode(&sample(), false);
    assert_eq!(bytes, encode(&sample().clone(), false));
    // header: magic, version 4, flags, the robot's name (length 3), digest, body length
    assert_eq!(&bytes[..HEADER_LEN], b"MDLB\x04\x00\x01\x00");
    assert_eq!(&bytes[HEADER_LEN..HEADER_LEN + 4], b"\x03nao");
    let h = header(&bytes).unwrap();
    assert_eq!((h.robot.as_str(), h.digest, h.body_at), ("nao", sample().digest(), HEADER_LEN + 4 + 8 + 4));
    let body = body_of(&bytes);
    assert_eq!(body.len(), h.body_len as usize);
    // gains 8 (decimal 8e0), 0, 0.05 (5e-2), the step timeout 2.5 (25e-1), the repeat count 4 (as 4 + 2)
    assert_eq!(body[..Layout::PARAMS], [0, 16, 0, 0, 12, 10, 4, 50, 6]);
    assert_eq!(body[Layout::PARAMS..Layout::INPUTS], [1, 3, b'a', b'm', b'p', 8, 2]);
    // inputs: index << 2 | kind
    assert_eq!(body[Layout::INPUTS..Layout::INPUTS + 7], [6, 0, 1 << 2 | 1, 2, 1 << 2 | 2, 2 << 2 | 2, 3]);
    // pc 0, mov t0, c0: opcode 1, then each operand as its difference from 0
    let code = Layout::code(&body);
    assert_eq!(body[code..code + 3], [1, 2 * t(0) as u8, 2 * c(0) as u8]);
}

const GOLDEN: &str = "tests/golden/v4.mdlb";

/// The checked-in file pins version 4's bytes. If this fails, the encoding changed: that is a
/// new format version (bump `encode::VERSION`, describe it in docs/bytecode.md, and add
/// `tests/golden/v<N>.mdlb`). Regenerate on purpose with `MDLC_BLESS_GOLDEN=1 cargo test`.
#[test]
fn the_golden_file_has_the_bytes_of_version_4() {
    let path = crate::support::root().join(GOLDEN);
    let bytes = encode(&sample(), false);
    if std::env::var_os("MDLC_BLESS_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::write(&path, &bytes).unwrap();
    }
    let golden = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {GOLDEN}: {e}"));
    assert!(
        golden == bytes,
        "encode(sample()) no longer gives the bytes of {GOLDEN}. A change to the bytes is a new format \
         version: bump encode::VERSION and document it in docs/bytecode.md; only then regenerate with \
         MDLC_BLESS_GOLDEN=1 cargo test"
    );
    assert_eq!(loads(&golden).unwrap(), sample());
}

/// Versions 1 to 3 embedded the joint table and used fixed-size records; they are refused with
/// a message that says to rebuild (their golden files stay, to show it).
#[test]
fn the_files_of_versions_1_to_3_are_refused_with_a_rebuild() {
    for v in 1..=3u16 {
        let golden = std::fs::read(crate::support::root().join(format!("tests/golden/v{v}.mdlb"))).unwrap();
        let e = refused(&golden);
        assert_eq!(e, LoadError::UnsupportedVersion { found: v });
        assert!(e.to_string().ends_with("rebuild the file from its source with `mdlc build`"), "{e}");
    }
}

/// The verifier checks `odw`'s operands: the leg, every register of its three blocks against
/// the register count, and its writes against the reserved registers.
#[test]
fn the_verifier_checks_the_operands_of_odw() {
    let with = |op: Op| {
        let mut p = sample();
        p.code[24] = op;
        p
    };
    let e = verify(with(Op::Odw { leg: 4, out: t(0), args: c(0), geom: c(9) })).unwrap_err();
    assert_eq!(e, LoadError::OdwLeg { pc: 24, leg: 4 });
    // out t(5)..t(10): t(10) is the register count.
    let e = rejected(with(Op::Odw { leg: 0, out: t(5), args: c(0), geom: c(9) }));
    assert_eq!(e, LoadError::RegisterOutOfRange { pc: 24, reg: t(10), registers: t(10) });
    // args from t(2): t(2)..t(10) reaches past the count too, and reads unwritten temporaries.
    let e = rejected(with(Op::Odw { leg: 0, out: t(0), args: t(2), geom: c(9) }));
    assert_eq!(e, LoadError::RegisterOutOfRange { pc: 24, reg: t(10), registers: t(10) });
    let e = rejected(with(Op::Odw { leg: 0, out: t(0), args: c(0), geom: t(6) }));
    assert!(matches!(e, LoadError::Uninitialized { pc: 24, reg, .. } if reg == t(6)), "{e:?}");
    // out from c(12): writes constants.
    let e = rejected(with(Op::Odw { leg: 0, out: c(12), args: c(0), geom: c(9) }));
    assert!(matches!(e, LoadError::WritesReserved { pc: 24, .. }), "{e:?}");
    let e = rejected(with(Op::Odw { leg: 0, out: 0xFFFE, args: c(0), geom: c(9) }));
    assert!(matches!(e, LoadError::RegisterOutOfRange { pc: 24, .. }), "{e:?}");
    assert!(LoadError::OdwLeg { pc: 24, leg: 4 }.to_string().contains("not 4"));
}

#[test]
fn every_repeat_count_round_trips() {
    use mdlc::bc::program::Repeat;
    for repeat in [None, Some(Repeat::Times(0)), Some(Repeat::Times(1)), Some(Repeat::Times(u32::MAX)), Some(Repeat::Forever)] {
        let p = Program { repeat, ..sample() };
        assert_eq!(loads(&encode(&p, false)).unwrap(), p);
    }
    // the repeat count at offset 8 as 2^32 + 2 times: more than a u32
    let e = refused(&edit(|b| drop(b.splice(8..9, [0x82, 0x80, 0x80, 0x80, 0x10]))));
    assert!(matches!(e, LoadError::BadField { part: "settings", offset: 8, what: "repeat count", .. }), "{e}");
}

#[test]
fn every_number_round_trips_bit_for_bit() {
    let mut rng = Rng(7);
    let mut consts = vec![0.0, -0.0, 1e-300, 5e-324, f64::MAX, -f64::MIN_POSITIVE, 0.1, 1.0 / 3.0, 0.1f32 as f64, -35.454876, 123456789.0];
    consts.extend((0..200).map(|_| f64::from_bits(rng.next() >> 2)));
    consts.retain(|x| x.is_finite());
    let n = consts.len();
    let p = Program { consts, registers: (1 + INPUTS + n) as u16, code: vec![], phases: vec![], spans: vec![], ..sample() };
    let back = loads(&encode(&p, false)).unwrap();
    assert_eq!(back.consts.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), p.consts.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
}

#[test]
fn a_step_timeout_that_is_not_a_positive_number_is_refused() {
    for value in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = rejected(Program { step_timeout: value, ..sample() });
        assert_eq!(format!("{e:?}"), format!("{:?}", LoadError::StepTimeout { value }));
    }
    assert!(rejected(Program { step_timeout: 0.0, ..sample() }).to_string().contains("the step timeout is 0 s"));
}

// ---- the file

#[test]
fn a_file_without_the_magic_is_refused() {
    let mut bytes = encode(&sample(), false);
    bytes[0] = b'X';
    assert_eq!(refused(&bytes), LoadError::BadMagic { found: b"XDLB".to_vec() });
    assert!(refused(b"<behavior/>").to_string().starts_with("not a .mdlb file"));
}

#[test]
fn another_version_is_refused_with_the_supported_one() {
    for v in [0u16, 3, 5, 0xFFFF] {
        let mut bytes = encode(&sample(), false);
        bytes[4..6].copy_from_slice(&v.to_le_bytes());
        let e = refused(&reseal(bytes));
        assert_eq!(e, LoadError::UnsupportedVersion { found: v });
        assert!(e.to_string().contains(&format!("format version {v} is not read by this mdlc, which reads version {VERSION}")), "{e}");
    }
}

#[test]
fn a_damaged_byte_fails_the_checksum() {
    let mut bytes = encode(&sample(), false);
    let n = bytes.len();
    bytes[n / 2] ^= 0x10;
    assert!(matches!(refused(&bytes), LoadError::ChecksumMismatch { .. }));
    let mut bytes = encode(&sample(), false);
    bytes[n - 1] ^= 1;
    assert!(refused(&bytes).to_string().starts_with("checksum mismatch"));
}

#[test]
fn a_truncated_file_is_refused() {
    let bytes = encode(&sample(), false);
    for len in [5, 6, 9, 11] {
        assert!(matches!(refused(&bytes[..len]), LoadError::Truncated { part: "header", .. }), "{len}");
    }
    // cut inside the header's digest, resealed so that the checksum passes
    let cut = reseal(bytes[..HEADER_LEN + 4 + 3 + 4].to_vec());
    assert!(matches!(refused(&cut), LoadError::Truncated { part: "header", .. }));
    // cut anywhere else: the checksum no longer matches
    assert!(matches!(refused(&bytes[..bytes.len() - 1]), LoadError::ChecksumMismatch { .. }));
}

#[test]
fn unknown_header_flags_are_refused() {
    let mut bytes = encode(&sample(), false);
    bytes[6] |= 0b100;
    assert_eq!(refused(&reseal(bytes)), LoadError::UnknownFlags { flags: 0b101 });
}

#[test]
fn a_file_loads_only_for_the_robot_it_was_built_for() {
    let bytes = encode(&sample(), false);
    let e = load(&bytes, &Robot::builtin("t1").unwrap()).unwrap_err();
    assert_eq!(e, LoadError::WrongRobot { built_for: "nao".into(), given: "t1".into() });
    // the same name, other joints: the digest tells
    let mut other = nao();
    other.joints[3].max += 1.0;
    let e = load(&bytes, &other).unwrap_err();
    assert!(matches!(e, LoadError::RobotDigest { ref robot, stored, computed } if robot == "nao" && stored == sample().digest() && computed != stored), "{e}");
    assert!(e.to_string().ends_with("rebuild it from its source with `mdlc build`"), "{e}");
    let mut other = nao();
    other.sensors.pop();
    assert!(matches!(load(&bytes, &other).unwrap_err(), LoadError::RobotDigest { .. }));
}

#[test]
fn the_body_must_inflate_to_its_declared_length() {
    let bytes = encode(&sample(), false);
    let h = header(&bytes).unwrap();
    let declare = |n: u32| {
        let mut b = bytes.clone();
        b[h.body_at - 4..h.body_at].copy_from_slice(&n.to_le_bytes());
        reseal(b)
    };
    assert_eq!(refused(&declare(h.body_len + 1)), LoadError::BodyLength { declared: h.body_len + 1, actual: Some(h.body_len as usize) });
    assert_eq!(refused(&declare(h.body_len - 1)), LoadError::BodyLength { declared: h.body_len - 1, actual: Some(h.body_len as usize) });
    // a declared length over the limit is refused before anything is inflated
    assert_eq!(refused(&declare(MAX_BODY + 1)), LoadError::BodyLength { declared: MAX_BODY + 1, actual: None });
    // a stream that is not DEFLATE
    let mut b = bytes[..h.body_at].to_vec();
    b.extend_from_slice(&[0xff; 16]);
    b.extend_from_slice(&[0; 4]);
    assert!(matches!(refused(&reseal(b)), LoadError::Inflate { .. }));
}

#[test]
fn a_body_longer_than_its_parts_is_overlong() {
    let e = refused(&edit(|b| b.push(0)));
    assert!(matches!(e, LoadError::Overlong { extra: 1, .. }), "{e}");
    let e = refused(&with_body(&encode(&sample(), true), &[body_of(&encode(&sample(), true)), vec![7, 7]].concat()));
    assert!(matches!(e, LoadError::Overlong { extra: 2, .. }), "{e}");
}

#[test]
fn a_body_cut_short_is_truncated() {
    for cut in [1, 5, 40] {
        let e = refused(&edit(|b| b.truncate(b.len() - cut)));
        assert!(matches!(e, LoadError::Truncated { .. } | LoadError::SpanPc { .. }), "{cut}: {e}");
    }
    let e = refused(&edit(|b| b.truncate(Layout::PARAMS)));
    assert!(matches!(e, LoadError::Truncated { part: "params", offset: 9, .. }), "{e}");
}

#[test]
fn a_count_larger_than_what_is_left_is_refused_before_allocating() {
    for (at, part) in [(Layout::PARAMS, "params"), (Layout::INPUTS, "inputs")] {
        let e = refused(&edit(|b| drop(b.splice(at..at + 1, [0xff, 0xff, 0xff, 0xff, 0x0f]))));
        assert!(matches!(e, LoadError::Count { part: p, count: 0xffff_ffff, .. } if p == part), "{e}");
    }
    // a parameter name longer than the body
    let e = refused(&edit(|b| drop(b.splice(Layout::PARAMS + 1..Layout::PARAMS + 2, [0xff, 0x7f]))));
    assert!(matches!(e, LoadError::Count { part: "params", count: 0x3fff, .. }), "{e}");
}

#[test]
fn a_parameter_name_that_is_not_utf8_is_refused() {
    let e = refused(&edit(|b| b[Layout::PARAMS + 2] = 0xFF));
    assert!(matches!(e, LoadError::InvalidUtf8 { index: 0, .. }), "{e}");
    assert!(e.to_string().contains("not valid UTF-8"));
}

#[test]
fn an_unknown_opcode_is_refused_with_its_pc() {
    for opcode in [0u8, 17, 255] {
        let e = refused(&edit(|b| {
            let at = Layout::code(b);
            b[at] = opcode;
        }));
        assert!(matches!(e, LoadError::UnknownOpcode { pc: 0, opcode: o, .. } if o == opcode), "{e}");
        assert!(e.to_string().contains("at pc 0"), "{e}");
    }
}

#[test]
fn an_unknown_function_id_is_refused() {
    // pc 1 is Call1 (10 functions): opcode 8, then its function id as a difference from 0
    let e = refused(&edit(|b| {
        let at = Layout::code(b) + 3;
        assert_eq!(b[at..at + 2], [8, 2 * Func::Abs.id().unwrap() as u8]);
        b[at + 1] = 20;
    }));
    assert!(matches!(e, LoadError::UnknownFunction { pc: 1, id: 10, .. }), "{e}");
}

#[test]
fn a_function_is_called_with_its_arity() {
    let mut p = sample();
    p.code[1] = Op::Call1 { f: Func::Min, dst: t(3), a: inp(0) };
    let e = verify(p.clone()).unwrap_err();
    assert_eq!(e, LoadError::FunctionArity { pc: 1, function: "min", given: 1, arity: 2 });
    assert_eq!(e.to_string(), "pc 1 calls `min` with 1 argument(s), but it takes 2");
    // written to a file, it has no id among the one-argument functions
    assert!(matches!(refused(&encode(&p, false)), LoadError::UnknownFunction { pc: 1, id: u16::MAX, .. }));
    p.code[1] = Op::Call2 { f: Func::Clamp, dst: t(3), a: inp(0), b: c(0) };
    assert!(matches!(verify(p).unwrap_err(), LoadError::FunctionArity { pc: 1, given: 2, arity: 3, .. }));
}

#[test]
fn an_operand_beyond_sixteen_bits_is_refused() {
    let e = refused(&edit(|b| {
        let at = Layout::code(b) + 1;
        b.splice(at..at + 1, [0xfe, 0xff, 0x07]);
    }));
    assert!(matches!(e, LoadError::BadField { part: "code", what: "operand (beyond 0..=65535)", .. }), "{e}");
    let e = refused(&edit(|b| {
        let at = Layout::code(b) + 1;
        b.splice(at..at + 1, [0x80; 11]);
    }));
    assert!(matches!(e, LoadError::BadField { what: "integer (over 64 bits)", .. }), "{e}");
}

#[test]
fn unknown_number_forms_and_phase_flags_are_refused() {
    let e = refused(&edit(|b| b[0] = 3));
    assert!(matches!(e, LoadError::BadField { part: "settings", offset: 0, what: "number form", value: 3 }), "{e}");
    let e = refused(&edit(|b| b[0] = 1 << 2 | 1));
    assert!(matches!(e, LoadError::BadField { what: "number form", .. }), "{e}");
    // the last phase (periodic, kind 3): the hold flag is for slots only
    let mut stripped_body = body_of(&encode(&stripped(), false));
    let last = stripped_body.len() - 6;
    assert_eq!(stripped_body[last], 3);
    stripped_body[last] |= 4;
    let e = refused(&with_body(&encode(&stripped(), false), &stripped_body));
    assert!(matches!(e, LoadError::BadField { part: "phases", what: "phase kind and flags", value: 7, .. }), "{e}");
}

// ---- the verifier

#[test]
fn registers_must_cover_time_inputs_and_constants() {
    let e = rejected(Program { registers: t(0) - 1, code: vec![], phases: vec![], spans: vec![], ..sample() });
    assert_eq!(e, LoadError::TooFewRegisters { registers: t(0) - 1, needed: t(0) as usize });
}

#[test]
fn every_register_operand_is_below_registers() {
    let regs = sample().registers;
    for pc in 0..sample().code.len() {
        // replace each instruction by one whose last read register is out of range
        let mut p = sample();
        p.code[pc] = Op::Add { dst: t(0), a: c(0), b: regs };
        assert_eq!(rejected(p), LoadError::RegisterOutOfRange { pc, reg: regs, registers: regs });
    }
    let mut p = sample();
    p.code[11] = Op::Emit { joint: 0, pos: t(1), vel: t(2), kp: c(4), ki: c(5), kd: u16::MAX };
    assert!(matches!(rejected(p), LoadError::RegisterOutOfRange { pc: 11, reg: u16::MAX, .. }));
    let mut p = sample();
    p.code[21] = Op::FourierTerm { pos: regs, vel: t(2), amp: inp(5), omega: c(7), phase: c(8), offset: c(5) };
    assert!(matches!(rejected(p), LoadError::RegisterOutOfRange { pc: 21, .. }));
}

#[test]
fn no_instruction_writes_time_an_input_or_a_constant() {
    for reg in [0, inp(0), c(3)] {
        let mut p = sample();
        p.code[2] = Op::Add { dst: reg, a: c(1), b: t(3) };
        assert_eq!(rejected(p), LoadError::WritesReserved { pc: 2, reg, first_temp: t(0) as usize });
    }
}

#[test]
fn input_indices_are_checked_against_sensors_joints_and_params() {
    let (sensors, joints) = (sample().sensors.len() as u16, sample().joints.len() as u16);
    for (i, bad, kind) in [
        (0, Input::Sensor(sensors), "sensor"),
        (1, Input::Joint(joints), "joint"),
        (2, Input::StartAngle(joints), "the start angle of joint"),
        (5, Input::Param(1), "parameter"),
    ] {
        let mut p = sample();
        p.inputs[i] = bad;
        let e = rejected(p);
        assert!(matches!(e, LoadError::InputIndex { input, kind: k, .. } if input == i && k == kind), "{e}");
    }
}

#[test]
fn emit_and_step_command_joints_that_exist() {
    let mut p = sample();
    let joints = sample().joints.len();
    p.code[23] = Op::Emit { joint: joints as u16, pos: t(1), vel: t(2), kp: c(4), ki: c(5), kd: c(6) };
    assert_eq!(rejected(p), LoadError::JointIndex { pc: 23, joint: joints as u16, joints });
    let mut p = sample();
    p.code[15] = Op::Step { joint: 700, from: inp(3), to: c(1), tol: c(11), gain: c(4) };
    assert_eq!(rejected(p), LoadError::JointIndex { pc: 15, joint: 700, joints });
}

#[test]
fn phase_code_ranges_are_in_bounds_forwards_and_disjoint() {
    let mut p = sample();
    p.phases[4].tick = 19..27;
    assert_eq!(rejected(p), LoadError::PhaseRange { phase: 4, block: "tick", start: 19, end: 27, code: 26 });
    let mut p = sample();
    p.phases[0].init = std::ops::Range { start: 1, end: 0 };
    let e = rejected(p);
    assert!(matches!(e, LoadError::PhaseRange { phase: 0, block: "init", .. }), "{e}");
    assert!(e.to_string().contains("backwards"), "{e}");
    let mut p = sample();
    p.phases[1].tick = 11..14;
    assert_eq!(rejected(p), LoadError::PhaseOverlap { phase: 1, block: "tick", other_phase: 0, other_block: "tick" });
    let mut p = sample();
    p.phases[2].init = 14..16;
    assert!(matches!(rejected(p), LoadError::PhaseOverlap { .. }));
    // the same code shared by two phases overlaps too
    let mut p = sample();
    p.phases[3].tick = 19..24;
    assert!(matches!(rejected(p), LoadError::PhaseOverlap { .. }));
}

#[test]
fn duration_and_substep_registers_are_in_range_and_written_by_init() {
    let regs = sample().registers;
    let mut p = sample();
    p.phases[3].duration = regs;
    assert_eq!(rejected(p), LoadError::PhaseRegister { phase: 3, what: "duration", reg: regs, registers: regs });
    let mut p = sample();
    p.phases[2].substeps = Some(regs + 5);
    assert!(matches!(rejected(p), LoadError::PhaseRegister { phase: 2, what: "sub-step count", .. }));
    let mut p = sample();
    p.phases[4].duration = t(5);
    assert_eq!(rejected(p), LoadError::PhaseRegisterUnwritten { phase: 4, what: "duration", reg: t(5) });
}

#[test]
fn only_step_phases_have_a_substep_register() {
    let mut p = sample();
    p.phases[2].substeps = None;
    assert_eq!(rejected(p), LoadError::Substeps { phase: 2, kind: PhaseKind::Steps });
    let mut p = sample();
    p.phases[3].substeps = Some(c(10));
    assert_eq!(rejected(p), LoadError::Substeps { phase: 3, kind: PhaseKind::Wait });
}

#[test]
fn a_block_never_reads_a_temporary_it_has_not_written() {
    // the tick block of phase 0 reads t0 (written by its init block) and t3 (written at pc 1)
    let mut p = sample();
    p.phases[0].init = 0..0;
    p.phases[0].duration = c(0);
    let e = rejected(p);
    assert_eq!(e, LoadError::Uninitialized { pc: 10, reg: t(0), phase: 0, block: "tick" });
    assert!(e.to_string().contains("reads r"), "{e}");
    let mut p = sample();
    p.code.swap(1, 2);
    assert_eq!(rejected(p), LoadError::Uninitialized { pc: 1, reg: t(3), phase: 0, block: "tick" });
    // phase 1 reads t9, which only phase 0 writes
    let mut p = sample();
    p.code[12] = Op::LinearInterp { pos: t(1), vel: t(2), from: inp(3), to: t(9), duration: c(0) };
    assert_eq!(rejected(p), LoadError::Uninitialized { pc: 12, reg: t(9), phase: 1, block: "tick" });
    // a Fourier term accumulates: it reads its pos and vel
    let mut p = sample();
    p.code[19] = Op::Mov { dst: t(3), a: c(5) };
    assert_eq!(rejected(p), LoadError::Uninitialized { pc: 21, reg: t(1), phase: 4, block: "tick" });
}

#[test]
fn emit_and_step_belong_in_tick_blocks_and_step_in_step_phases() {
    let mut p = sample();
    p.phases[0].init = 0..1;
    p.code[0] = Op::Emit { joint: 0, pos: c(0), vel: c(0), kp: c(4), ki: c(5), kd: c(6) };
    p.phases[0].duration = c(0);
    p.code[10] = Op::SineInterp { pos: t(1), vel: t(2), from: inp(2), to: t(9), phasei: c(2), phasef: c(3), duration: c(0) };
    assert!(matches!(rejected(p), LoadError::Misplaced { pc: 0, phase: 0, .. }));
    let mut p = sample();
    p.code[13] = Op::Step { joint: 1, from: inp(3), to: c(1), tol: c(11), gain: c(4) };
    let e = rejected(p);
    assert!(matches!(e, LoadError::Misplaced { pc: 13, phase: 1, .. }), "{e}");
}

#[test]
fn constants_params_gains_and_joint_limits_are_finite() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut p = sample();
        p.consts[7] = bad;
        let e = rejected(p);
        assert!(matches!(&e, LoadError::NonFinite { what, .. } if what == "constant 7"), "{e}");
        // The joint table comes from the robot, not the file: only `verify` sees these.
        let mut p = sample();
        p.joints[1].min = bad;
        let e = verify(p).unwrap_err();
        assert!(matches!(&e, LoadError::NonFinite { what, .. } if what == "the minimum of joint `Head2`"), "{e}");
        let mut p = sample();
        p.joints[2].max = bad;
        assert!(matches!(verify(p).unwrap_err(), LoadError::NonFinite { .. }));
        let mut p = sample();
        p.joints[0].max_speed = bad;
        assert!(matches!(verify(p).unwrap_err(), LoadError::NonFinite { .. }));
        let mut p = sample();
        p.params[0].1 = bad;
        assert!(matches!(&rejected(p), LoadError::NonFinite { what, .. } if what == "parameter `amp`"));
        let mut p = sample();
        p.default_gains[2] = bad;
        assert!(matches!(rejected(p), LoadError::NonFinite { .. }));
    }
}

#[test]
fn a_joint_range_is_not_reversed_and_its_speed_is_positive() {
    let mut p = sample();
    p.joints[0].min = 121.0;
    let e = verify(p).unwrap_err();
    assert_eq!(e, LoadError::JointRange { joint: "Head1".into(), min: 121.0, max: 120.0 });
    assert_eq!(e.to_string(), "joint `Head1` has its minimum 121° above its maximum 120°");
    for speed in [0.0, -1.0] {
        let mut p = sample();
        p.joints[1].max_speed = speed;
        assert!(matches!(verify(p).unwrap_err(), LoadError::MaxSpeed { .. }));
    }
}

#[test]
fn spans_are_for_existing_pcs_in_increasing_order() {
    let mut p = sample();
    p.spans.push((26, Span::new(0, 1)));
    assert_eq!(rejected(p), LoadError::SpanPc { index: 4, pc: 26, code: 26 });
    let mut p = sample();
    p.spans.swap(1, 2);
    assert_eq!(rejected(p), LoadError::SpanOrder { index: 2, pc: 1, previous: 10 });
    let mut p = sample();
    p.spans[1].0 = 0;
    assert!(matches!(rejected(p), LoadError::SpanOrder { index: 1, .. }));
    let mut p = sample();
    p.spans[0].1 = Span { start: 9, end: 3 };
    assert!(matches!(rejected(p), LoadError::SpanReversed { index: 0, .. }));
}

// ---- garbage

/// Loads `bytes`; if they load, their program must survive another round trip.
fn load_or_refuse(bytes: &[u8]) -> bool {
    match load(bytes, &nao()) {
        Ok(v) => {
            let again = load(&encode(v.program(), false), &nao()).expect("a loaded program encodes to a loadable file");
            assert_eq!(again, v);
            true
        }
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
    }
}

#[test]
fn random_bytes_are_refused_without_a_panic() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let good = encode(&sample(), false);
    let body_at = header(&good).unwrap().body_at;
    for i in 0..3000 {
        let len = rng.below(300);
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        // a third start like a real file, and a third of those are resealed to pass the checksum
        if i % 3 == 0 && len >= body_at + 4 {
            bytes[..body_at].copy_from_slice(&good[..body_at]);
            if i % 9 == 0 {
                bytes = reseal(bytes);
            }
        }
        assert!(!load_or_refuse(&bytes), "random bytes loaded: {bytes:?}");
    }
}

#[test]
fn random_bodies_load_or_are_refused_without_a_panic() {
    let mut rng = Rng(0xC0FF_EE00);
    let good = encode(&sample(), false);
    let body = body_of(&good);
    let mut loaded = 0;
    for _ in 0..3000 {
        let mut b = body.clone();
        for _ in 0..1 + rng.below(3) {
            let at = rng.below(b.len());
            b[at] = rng.next() as u8;
        }
        if load_or_refuse(&with_body(&good, &b)) {
            loaded += 1;
        }
    }
    // values (constants, registers, spans) can change and still load; most changes cannot
    assert!(loaded > 0 && loaded < 3000 / 2, "{loaded} corrupted bodies loaded");
}

#[test]
fn every_single_byte_corruption_is_refused_by_the_checksum() {
    let good = encode(&sample(), false);
    let mut rng = Rng(12345);
    for at in 0..good.len() {
        let mut bytes = good.clone();
        bytes[at] ^= 1 + rng.below(255) as u8;
        assert!(load(&bytes, &nao()).is_err(), "corrupted byte {at} was accepted");
    }
}
