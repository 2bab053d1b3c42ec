//! The `.mdlb` file format (docs/bytecode.md): round trips, the checked-in golden file, every
//! rejection of the loader and verifier, and garbage that must be refused without a panic.

use crate::support::Rng;
use mdlc::bc::encode::{crc32, encode, FLAG_SPANS, HEADER_LEN, SECTIONS, SECTION_ENTRY_LEN, VERSION};
use mdlc::bc::load::{load, verify, LoadError};
use mdlc::bc::{Func1, Func2, Input, JointInfo, Op, Phase, PhaseKind, Program};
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

fn joint(name: &str, min: f64, max: f64) -> JointInfo {
    JointInfo { name: name.into(), min, max, max_speed: 351.77 }
}

/// A small but complete program: every instruction, every phase kind, every input kind, a span
/// table. Built by hand so that it does not depend on the compiler.
fn sample() -> Program {
    let gains = |joint| Op::Emit { joint, pos: t(1), vel: t(2), kp: c(4), ki: c(5), kd: c(6) };
    let code = vec![
        // phase 0, a seed slot: init 0..1, tick 1..12
        Op::Mov { dst: t(0), a: c(0) },
        Op::Call1 { f: Func1::Abs, dst: t(3), a: inp(0) },
        Op::Add { dst: t(4), a: c(1), b: t(3) },
        Op::Pow { dst: t(5), a: inp(5), b: c(13) },
        Op::Div { dst: t(6), a: t(5), b: c(12) },
        Op::Sub { dst: t(7), a: t(4), b: t(6) },
        Op::Mul { dst: t(7), a: t(7), b: c(11) },
        Op::Neg { dst: t(8), a: c(14) },
        Op::Call2 { f: Func2::Min, dst: t(9), a: t(7), b: t(8) },
        Op::Clamp { dst: t(9), x: t(9), lo: c(14), hi: c(15) },
        Op::SineInterp { pos: t(1), vel: t(2), from: inp(2), to: t(9), phasei: c(2), phasef: c(3), duration: t(0) },
        gains(0),
        // phase 1, an FCP slot: init 12..12, tick 12..14
        Op::LinearInterp { pos: t(1), vel: t(2), from: inp(3), to: c(14), duration: c(0) },
        gains(1),
        // phase 2, a step sequence: init 14..15, tick 15..18
        Op::Mov { dst: t(0), a: c(10) },
        Op::Step { joint: 1, from: inp(3), to: c(1), tol: c(11), gain: c(4) },
        Op::Call2 { f: Func2::Atan2, dst: t(1), a: c(11), b: inp(1) },
        Op::Step { joint: 2, from: inp(4), to: t(1), tol: c(11), gain: c(4) },
        // phase 3, a wait: no code; phase 4, periodic: init 18..19, tick 19..24
        Op::Mov { dst: t(0), a: c(12) },
        Op::Mov { dst: t(1), a: c(5) },
        Op::Mov { dst: t(2), a: c(5) },
        Op::FourierTerm { pos: t(1), vel: t(2), amp: inp(5), omega: c(7), phase: c(8), offset: c(5) },
        Op::FourierTerm { pos: t(1), vel: t(2), amp: c(1), omega: c(7), phase: c(2), offset: c(8) },
        gains(2),
    ];
    let phase = |kind, init: std::ops::Range<u32>, tick: std::ops::Range<u32>, duration, substeps| Phase { kind, init, tick, duration, substeps };
    Program {
        robot: "nao".into(),
        joints: vec![joint("HeadYaw", -119.5, 119.5), joint("LKneePitch", -5.29, 121.04), joint("RKneePitch", -5.9, 121.47)],
        sensors: vec!["gyro.x".into(), "gyro.y".into()],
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
        ],
        spans: vec![(0, Span::new(10, 14)), (1, Span::new(20, 31)), (10, Span::new(5, 60)), (21, Span::new(100, 140))],
    }
}

/// `sample()` with version 3's instruction: a sixth phase, periodic, whose tick block runs one
/// `odw` (the right leg, trailing) on constant blocks and emits its hip yaw-pitch.
fn sample_v3() -> Program {
    let mut p = sample();
    p.code.push(Op::Odw { leg: 3, out: t(0), args: c(0), geom: c(9) });
    p.code.push(Op::Emit { joint: 0, pos: t(0), vel: c(5), kp: c(4), ki: c(5), kd: c(6) });
    p.phases.push(Phase { kind: PhaseKind::Periodic, init: 24..24, tick: 24..26, duration: c(0), substeps: None });
    p
}

fn stripped() -> Program {
    Program { spans: vec![], ..sample() }
}

fn empty() -> Program {
    Program {
        robot: String::new(),
        joints: vec![],
        sensors: vec![],
        params: vec![],
        default_gains: [0.0; 3],
        control: mdlc::bc::Control::Pid,
        step_timeout: 2.0,
        repeat: None,
        inputs: vec![],
        consts: vec![],
        registers: 1,
        code: vec![],
        phases: vec![],
        spans: vec![],
    }
}

/// The file's sections, as the section table cuts it, and its flags.
fn split(bytes: &[u8]) -> (u16, Vec<Vec<u8>>) {
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    let count = u16_at(8) as usize;
    let sections = (0..count)
        .map(|i| {
            let e = HEADER_LEN + SECTION_ENTRY_LEN * i;
            assert_eq!(u16_at(e) as usize, i + 1);
            bytes[u32_at(e + 2)..u32_at(e + 2) + u32_at(e + 6)].to_vec()
        })
        .collect();
    (u16_at(6), sections)
}

/// A file of the current version made of these sections, with a correct table and checksum.
fn join(flags: u16, sections: &[Vec<u8>]) -> Vec<u8> {
    let mut out = b"MDLB".to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&flags.to_le_bytes());
    out.extend_from_slice(&(sections.len() as u16).to_le_bytes());
    let mut offset = HEADER_LEN + SECTION_ENTRY_LEN * sections.len();
    for (i, s) in sections.iter().enumerate() {
        out.extend_from_slice(&(i as u16 + 1).to_le_bytes());
        out.extend_from_slice(&(offset as u32).to_le_bytes());
        out.extend_from_slice(&(s.len() as u32).to_le_bytes());
        offset += s.len();
    }
    for s in sections {
        out.extend_from_slice(s);
    }
    out.extend_from_slice(&[0; 4]);
    reseal(out)
}

/// Recomputes the checksum of a file whose bytes were edited.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let body = bytes.len() - 4;
    let crc = crc32(&bytes[..body]);
    bytes[body..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

fn section(name: &str) -> usize {
    SECTIONS.iter().position(|s| *s == name).unwrap()
}

/// The sample file with one section edited.
fn edit(name: &str, f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let (flags, mut sections) = split(&encode(&sample()));
    f(&mut sections[section(name)]);
    join(flags, &sections)
}

/// Byte offset of instruction `pc` in the code section (registers u16, count u32, records).
fn op_at(pc: usize) -> usize {
    6 + 16 * pc
}

fn refused(bytes: &[u8]) -> LoadError {
    match load(bytes) {
        Ok(_) => panic!("the loader accepted a bad file"),
        Err(e) => e,
    }
}

/// `p` is refused by `verify` and, written to a file, by `load`, with the same error.
fn rejected(p: Program) -> LoadError {
    let from_file = refused(&encode(&p));
    let e = verify(p).expect_err("the verifier accepted a bad program");
    // compared as text: a NaN in an error is not equal to itself
    assert_eq!(format!("{e:?}"), format!("{from_file:?}"));
    e
}

#[test]
fn the_sample_program_is_valid() {
    verify(sample()).unwrap();
    verify(stripped()).unwrap();
    verify(empty()).unwrap();
}

#[test]
fn encode_then_load_gives_the_same_program() {
    for p in [sample(), stripped(), empty()] {
        let loaded = load(&encode(&p)).unwrap();
        assert_eq!(loaded.program(), &p);
    }
}

#[test]
fn the_span_flag_says_whether_the_span_table_is_there() {
    let (flags, sections) = split(&encode(&sample()));
    assert_eq!((flags, sections.len()), (FLAG_SPANS, 10));
    let (flags, sections) = split(&encode(&stripped()));
    assert_eq!((flags, sections.len()), (0, 9));
}

#[test]
fn encoding_is_deterministic_and_matches_the_documented_layout() {
    let bytes = encode(&sample());
    assert_eq!(bytes, encode(&sample().clone()));
    let (flags, sections) = split(&bytes);
    assert_eq!(join(flags, &sections), bytes);
    assert_eq!(&bytes[..6], b"MDLB\x03\x00");
    // version 2: the robot section has the step timeout; version 3: then the repeat count
    let robot = &sections[section("robot")];
    assert_eq!((robot.len(), &robot[28..36], &robot[36..]), (40, &2.5f64.to_le_bytes()[..], &4u32.to_le_bytes()[..]));
    let code = &sections[section("code")];
    assert_eq!(code.len(), 6 + 16 * sample().code.len());
    // SineInterp at pc 10: opcode 12, no function, its seven register operands
    let rec = &code[op_at(10)..op_at(11)];
    let ops: Vec<u16> = rec[2..].chunks(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
    assert_eq!(rec[..2], [12, 0]);
    assert_eq!(ops, [t(1), t(2), inp(2), t(9), c(2), c(3), t(0)]);
}

const GOLDEN: &str = "tests/golden/v3.mdlb";
/// The last version-2 golden file (before the repeat count and `odw`).
const GOLDEN_V2: &str = "tests/golden/v2.mdlb";
/// The version 1 file, never regenerated: what mdlc before the step timeout wrote.
const GOLDEN_V1: &str = "tests/golden/v1.mdlb";

/// The checked-in file pins version 3's bytes. If this fails, the encoding changed: that is a
/// new format version (bump `encode::VERSION`, describe it in docs/bytecode.md, and add
/// `tests/golden/v<N>.mdlb`). Regenerate on purpose with `MDLC_BLESS_GOLDEN=1 cargo test`.
#[test]
fn the_golden_file_has_the_bytes_of_version_3() {
    let path = crate::support::root().join(GOLDEN);
    let bytes = encode(&sample_v3());
    if std::env::var_os("MDLC_BLESS_GOLDEN").is_some_and(|v| v == "1") {
        std::fs::write(&path, &bytes).unwrap();
    }
    let golden = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {GOLDEN}: {e}"));
    assert!(
        golden == bytes,
        "encode(sample_v3()) no longer gives the bytes of {GOLDEN}. A change to the bytes is a new format \
         version: bump encode::VERSION and document it in docs/bytecode.md; only then regenerate with \
         MDLC_BLESS_GOLDEN=1 cargo test"
    );
}

#[test]
fn the_golden_file_loads_as_the_sample_program() {
    let golden = std::fs::read(crate::support::root().join(GOLDEN)).unwrap();
    assert_eq!(load(&golden).unwrap().program(), &sample_v3());
}

/// `odw` is version 3's: in a file that says version 2 it is an unknown opcode.
#[test]
fn a_version_2_file_with_odw_is_refused() {
    // Version 2's robot section ends after the step timeout, before version 3's repeat count.
    let (flags, mut sections) = split(&encode(&Program { repeat: None, ..sample_v3() }));
    sections[section("robot")].truncate(36);
    let mut bytes = join(flags, &sections);
    bytes[4..6].copy_from_slice(&2u16.to_le_bytes());
    let e = refused(&reseal(bytes));
    assert!(matches!(e, LoadError::UnknownOpcode { pc: 24, opcode: 16, .. }), "{e}");
}

/// The verifier checks `odw`'s operands: the leg, every register of its three blocks against
/// the register count, and its writes against the reserved registers.
#[test]
fn the_verifier_checks_the_operands_of_odw() {
    let with = |op: Op| {
        let mut p = sample_v3();
        p.code[24] = op;
        p
    };
    let e = rejected(with(Op::Odw { leg: 4, out: t(0), args: c(0), geom: c(9) }));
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

/// Version 1 has no step timeout; its files still load, with the 2 s every engine used then.
#[test]
fn the_version_1_golden_file_still_loads_with_the_default_step_timeout() {
    let golden = std::fs::read(crate::support::root().join(GOLDEN_V1)).unwrap();
    assert_eq!(&golden[4..6], &[1, 0]);
    assert_eq!(load(&golden).unwrap().program(), &Program { step_timeout: 2.0, repeat: None, ..sample() });
}

/// Version 2 has no repeat count; its files still load, running once as they did then.
#[test]
fn the_version_2_golden_file_still_loads_without_a_repeat_count() {
    let golden = std::fs::read(crate::support::root().join(GOLDEN_V2)).unwrap();
    assert_eq!(&golden[4..6], &[2, 0]);
    assert_eq!(load(&golden).unwrap().program(), &Program { repeat: None, ..sample() });
}

#[test]
fn every_repeat_count_round_trips() {
    use mdlc::bc::program::Repeat;
    for repeat in [None, Some(Repeat::Times(1)), Some(Repeat::Times(u32::MAX - 1)), Some(Repeat::Forever)] {
        let p = Program { repeat, ..sample() };
        assert_eq!(load(&encode(&p)).unwrap().program(), &p);
    }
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
    let mut bytes = encode(&sample());
    bytes[0] = b'X';
    assert_eq!(refused(&bytes), LoadError::BadMagic { found: b"XDLB".to_vec() });
    assert!(refused(b"<behavior/>").to_string().starts_with("not a .mdlb file"));
}

#[test]
fn another_version_is_refused_with_the_supported_one() {
    for v in [0u16, 4, 0xFFFF] {
        let mut bytes = encode(&sample());
        bytes[4..6].copy_from_slice(&v.to_le_bytes());
        let e = refused(&reseal(bytes));
        assert_eq!(e, LoadError::UnsupportedVersion { found: v });
        assert!(e.to_string().contains(&format!("format version {v} is not supported")), "{e}");
        assert!(e.to_string().contains("reads versions 1 to 3"), "{e}");
    }
}

#[test]
fn a_damaged_byte_fails_the_checksum() {
    let mut bytes = encode(&sample());
    let n = bytes.len();
    bytes[n / 2] ^= 0x10;
    assert!(matches!(refused(&bytes), LoadError::ChecksumMismatch { .. }));
    let mut bytes = encode(&sample());
    bytes[n - 1] ^= 1;
    assert!(refused(&bytes).to_string().starts_with("checksum mismatch"));
}

#[test]
fn a_truncated_file_is_refused() {
    let bytes = encode(&sample());
    for len in [5, 6, 9, 13] {
        assert!(matches!(refused(&bytes[..len]), LoadError::Truncated { section: "header", .. }), "{len}");
    }
    // cut inside the section table, resealed so that the checksum passes
    let cut = reseal(bytes[..HEADER_LEN + 5 + 4].to_vec());
    assert!(matches!(refused(&cut), LoadError::Truncated { section: "section table", .. }));
    // cut anywhere else: the checksum no longer matches
    assert!(matches!(refused(&bytes[..bytes.len() - 1]), LoadError::ChecksumMismatch { .. }));
}

#[test]
fn unknown_header_flags_are_refused() {
    let mut bytes = encode(&sample());
    bytes[6] |= 0b100;
    assert_eq!(refused(&reseal(bytes)), LoadError::UnknownFlags { flags: 0b101 });
}

#[test]
fn the_fcp_control_flag_is_version_2s_and_a_version_1_file_with_it_is_refused() {
    let mut fcp = encode(&Program { control: mdlc::bc::Control::FcpStep, ..sample() });
    assert_eq!(fcp[6], 0b11, "spans and FCP's step control");
    assert_eq!(load(&fcp).unwrap().program().control, mdlc::bc::Control::FcpStep);
    let mut v1 = std::fs::read(crate::support::root().join("tests/golden/v1.mdlb")).unwrap();
    v1[6] |= 0b10;
    assert_eq!(refused(&reseal(v1)), LoadError::UnknownFlags { flags: 0b11 });
    // Without the flag, version 2 is the PID.
    fcp[6] &= !0b10;
    assert_eq!(load(&reseal(fcp)).unwrap().program().control, mdlc::bc::Control::Pid);
}

#[test]
fn the_span_flag_and_the_section_count_must_agree() {
    let (_, sections) = split(&encode(&sample()));
    assert!(matches!(refused(&join(0, &sections)), LoadError::SectionTable { offset: 8, .. }));
    let (_, sections) = split(&encode(&stripped()));
    assert!(matches!(refused(&join(FLAG_SPANS, &sections)), LoadError::SectionTable { offset: 8, .. }));
}

#[test]
fn a_section_table_with_a_gap_a_wrong_id_or_a_section_past_the_end_is_refused() {
    let bytes = encode(&sample());
    let entry = |i: usize| HEADER_LEN + SECTION_ENTRY_LEN * i;

    let mut b = bytes.clone();
    b[entry(3)] = 7;
    let e = refused(&reseal(b));
    assert!(matches!(e, LoadError::SectionTable { offset, .. } if offset == entry(3)), "{e}");
    assert!(e.to_string().contains("expected 4 (`sensors`)"), "{e}");

    let mut b = bytes.clone();
    b[entry(2) + 2] = b[entry(2) + 2].wrapping_add(1);
    assert!(matches!(refused(&reseal(b)), LoadError::SectionTable { .. }));

    // the last section claims more than the file has
    let mut b = bytes.clone();
    b[entry(9) + 6] += 1;
    assert!(matches!(refused(&reseal(b)), LoadError::Truncated { section: "spans", .. }));

    // bytes between the last section and the checksum
    let mut b = bytes.clone();
    b.insert(bytes.len() - 4, 0);
    let e = refused(&reseal(b));
    assert!(matches!(e, LoadError::SectionTable { offset, .. } if offset == bytes.len() - 4), "{e}");
}

#[test]
fn a_record_running_past_its_section_is_truncated() {
    // the last string claims one byte more than the strings section holds
    let bytes = edit("strings", |s| {
        let last = s.len() - "amp".len() - 4;
        s[last] += 1;
    });
    assert!(matches!(refused(&bytes), LoadError::Truncated { section: "strings", needed: 4, available: 3, .. }));
    let bytes = edit("robot", |s| s.truncate(s.len() - 1));
    assert!(matches!(refused(&bytes), LoadError::Truncated { section: "robot", .. }));
}

#[test]
fn a_section_longer_than_its_records_is_overlong() {
    for name in SECTIONS {
        let bytes = edit(name, |s| s.push(0));
        let e = refused(&bytes);
        assert!(matches!(e, LoadError::Overlong { section, extra: 1, .. } if section == name), "{name}: {e}");
    }
}

#[test]
fn a_count_larger_than_the_section_is_refused_before_allocating() {
    for (name, at) in [("strings", 0), ("joints", 0), ("sensors", 0), ("params", 0), ("inputs", 0), ("consts", 0), ("code", 2), ("phases", 0), ("spans", 0)] {
        let bytes = edit(name, |s| s[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes()));
        let e = refused(&bytes);
        assert!(matches!(e, LoadError::Count { section, count: u32::MAX, .. } if section == name), "{name}: {e}");
    }
    // a huge string length in a small file
    let bytes = edit("strings", |s| s[4..8].copy_from_slice(&u32::MAX.to_le_bytes()));
    assert!(matches!(refused(&bytes), LoadError::Truncated { section: "strings", .. }));
}

#[test]
fn a_name_that_is_not_utf8_is_refused() {
    // the strings section: count, then "nao" with its length at offset 4
    let bytes = edit("strings", |s| s[8] = 0xFF);
    let e = refused(&bytes);
    assert!(matches!(e, LoadError::InvalidUtf8 { index: 0, .. }), "{e}");
    assert!(e.to_string().contains("not valid UTF-8"));
}

#[test]
fn a_name_must_use_a_string_of_its_own_that_exists() {
    let bytes = edit("robot", |s| s[..4].copy_from_slice(&99u32.to_le_bytes()));
    assert!(matches!(refused(&bytes), LoadError::StringIndex { section: "robot", index: 99, .. }));
    // sensor 1 names the string of sensor 0
    let bytes = edit("sensors", |s| s[8] = s[4]);
    let e = refused(&bytes);
    assert!(matches!(e, LoadError::StringIndex { section: "sensors", .. }), "{e}");
    assert!(e.to_string().contains("another name already uses"), "{e}");
}

#[test]
fn an_unknown_opcode_is_refused_with_its_pc() {
    for opcode in [0u8, 17, 255] {
        let bytes = edit("code", |s| s[op_at(3)] = opcode);
        let e = refused(&bytes);
        assert!(matches!(e, LoadError::UnknownOpcode { pc: 3, opcode: o, .. } if o == opcode), "{e}");
        assert!(e.to_string().contains("at pc 3"), "{e}");
    }
}

#[test]
fn an_unknown_function_id_is_refused() {
    // pc 1 is Call1 (10 functions), pc 8 is Call2 (3 functions)
    let e = refused(&edit("code", |s| s[op_at(1) + 1] = 10));
    assert!(matches!(e, LoadError::UnknownFunction { pc: 1, id: 10, .. }), "{e}");
    let e = refused(&edit("code", |s| s[op_at(8) + 1] = 3));
    assert!(matches!(e, LoadError::UnknownFunction { pc: 8, id: 3, .. }), "{e}");
}

#[test]
fn unused_bytes_of_a_record_must_be_zero() {
    // pc 0 is Mov: no function, operands 3..7 unused
    let e = refused(&edit("code", |s| s[op_at(0) + 1] = 1));
    assert!(matches!(e, LoadError::BadField { section: "code", .. }), "{e}");
    let e = refused(&edit("code", |s| s[op_at(0) + 2 + 2 * 6] = 1));
    assert!(matches!(e, LoadError::BadField { section: "code", value: 1, .. }), "{e}");
}

#[test]
fn unknown_input_and_phase_kinds_and_phase_flags_are_refused() {
    let e = refused(&edit("inputs", |s| s[4] = 4));
    assert!(matches!(e, LoadError::BadField { section: "inputs", offset: _, what: "input kind", value: 4 }), "{e}");
    let e = refused(&edit("phases", |s| s[4] = 4));
    assert!(matches!(e, LoadError::BadField { section: "phases", what: "phase kind", value: 4, .. }), "{e}");
    // phase 2 is a step phase: the hold flag is for slots only
    let e = refused(&edit("phases", |s| s[4 + 22 * 2 + 1] |= 1));
    assert!(matches!(e, LoadError::BadField { section: "phases", what: "phase flags", .. }), "{e}");
    // phase 0 has no sub-steps, so its sub-step field must be zero
    let e = refused(&edit("phases", |s| s[4 + 4] = 1));
    assert!(matches!(e, LoadError::BadField { section: "phases", value: 1, .. }), "{e}");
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
    for (i, bad, kind) in [
        (0, Input::Sensor(2), "sensor"),
        (1, Input::Joint(3), "joint"),
        (2, Input::StartAngle(3), "the start angle of joint"),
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
    p.code[23] = Op::Emit { joint: 3, pos: t(1), vel: t(2), kp: c(4), ki: c(5), kd: c(6) };
    assert_eq!(rejected(p), LoadError::JointIndex { pc: 23, joint: 3, joints: 3 });
    let mut p = sample();
    p.code[15] = Op::Step { joint: 7, from: inp(3), to: c(1), tol: c(11), gain: c(4) };
    assert_eq!(rejected(p), LoadError::JointIndex { pc: 15, joint: 7, joints: 3 });
}

#[test]
fn phase_code_ranges_are_in_bounds_forwards_and_disjoint() {
    let mut p = sample();
    p.phases[4].tick = 19..25;
    assert_eq!(rejected(p), LoadError::PhaseRange { phase: 4, block: "tick", start: 19, end: 25, code: 24 });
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
        let mut p = sample();
        p.joints[1].min = bad;
        let e = rejected(p);
        assert!(matches!(&e, LoadError::NonFinite { what, .. } if what == "the minimum of joint `LKneePitch`"), "{e}");
        let mut p = sample();
        p.joints[2].max = bad;
        assert!(matches!(rejected(p), LoadError::NonFinite { .. }));
        let mut p = sample();
        p.joints[0].max_speed = bad;
        assert!(matches!(rejected(p), LoadError::NonFinite { .. }));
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
    p.joints[0].min = 120.0;
    let e = rejected(p);
    assert_eq!(e, LoadError::JointRange { joint: "HeadYaw".into(), min: 120.0, max: 119.5 });
    assert_eq!(e.to_string(), "joint `HeadYaw` has its minimum 120° above its maximum 119.5°");
    for speed in [0.0, -1.0] {
        let mut p = sample();
        p.joints[1].max_speed = speed;
        assert!(matches!(rejected(p), LoadError::MaxSpeed { .. }));
    }
}

#[test]
fn spans_are_for_existing_pcs_in_increasing_order() {
    let mut p = sample();
    p.spans.push((24, Span::new(0, 1)));
    assert_eq!(rejected(p), LoadError::SpanPc { index: 4, pc: 24, code: 24 });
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
    match load(bytes) {
        Ok(v) => {
            let again = load(&encode(v.program())).expect("a loaded program encodes to a loadable file");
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
    for i in 0..3000 {
        let len = rng.below(300);
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        // a third start like a real file, and a third of those are resealed to pass the checksum
        if i % 3 == 0 && len >= 14 {
            bytes[..6].copy_from_slice(b"MDLB\x01\x00");
            if i % 9 == 0 {
                bytes = reseal(bytes);
            }
        }
        assert!(!load_or_refuse(&bytes), "random bytes loaded: {bytes:?}");
    }
}

#[test]
fn every_single_byte_corruption_is_refused_by_the_checksum() {
    let good = encode(&sample());
    let mut rng = Rng(12345);
    for at in 0..good.len() {
        let mut bytes = good.clone();
        bytes[at] ^= 1 + rng.below(255) as u8;
        assert!(load(&bytes).is_err(), "corrupted byte {at} was accepted");
    }
}

#[test]
fn resealed_single_byte_corruptions_load_or_are_refused_without_a_panic() {
    let good = encode(&sample());
    let mut rng = Rng(0xDEAD_BEEF);
    let mut loaded = 0;
    for at in 0..good.len() - 4 {
        for _ in 0..8 {
            let mut bytes = good.clone();
            bytes[at] = match rng.below(4) {
                0 => 0,
                1 => 0xFF,
                2 => bytes[at].wrapping_add(1),
                _ => rng.next() as u8,
            };
            if bytes[at] != good[at] && load_or_refuse(&reseal(bytes)) {
                loaded += 1;
            }
        }
    }
    // values (constants, limits, names, spans) can change and still load; structure cannot
    assert!(loaded > 0 && loaded < (good.len() - 4) * 8 / 2, "{loaded} corruptions loaded");
}
