//! One server message → a [`Perception`], for both servers with one parser: the perceptors the
//! two servers send differ in which appear (FRP only on SimSpark, TCH, `pos`, `quat` and joint
//! velocities only on rcssservermj), not in how a shared one is written, and the parser reads
//! every part by its tag, never by position (the order differs: simspark.md §4).
//!
//! Units are the servers' own, the same on both (simspark.md §4, rcssservermj.md §4): joint
//! angles in degrees and joint velocities in deg/s in the raw server convention (the engine's
//! `vm::Sensors::joints` unit), gyro in deg/s, accelerometer in m/s², position in m, quaternion
//! (w, x, y, z), forces in N, times in s. The frame of gyro and accelerometer is the torso
//! sensor's (NAO on SimSpark: x right, y forward; T1: x forward, y left).
//!
//! What is read:
//!
//! | part | shape | into |
//! |---|---|---|
//! | `time` | `(time (now 73.4))` | [`Perception::time`] |
//! | `GS` | `(GS (t ..)(pm ..)(tl ..)(tr ..)(sl ..)(sr ..)(unum ..)(team left))`, any subset, any order | game time, play mode, scores, unum, side |
//! | `HJ` | `(HJ (n <perceptor>)(ax <deg>)[(vx <deg/s>)])` | [`Perception::joints`] by joint id |
//! | `GYR`, `ACC` | `(GYR (n ..) (rt x y z))`, `(ACC (n ..) (a x y z))` | the first of each (by tag; names differ between servers) |
//! | `pos`, `quat` | `(pos (n ..) (p x y z))`, `(quat (n ..) (q w x y z))` | ground truth (rcssservermj) |
//! | `FRP` | `(FRP (n lf) (c x y z) (f x y z))` | [`Perception::frp`]; absent = no contact |
//! | `TCH` | `(TCH n lf val 154)` (flat) | [`Perception::touch`] |
//! | `(error)` | rcssservermj's "encoding failed" message | an error |
//!
//! Everything else (`See`, `MIC`, `hear`, `(syn)`, unknown parts and unknown sub-nodes) is
//! skipped, after checking that its parentheses balance. An `HJ` naming a perceptor the robot does
//! not have is counted in [`Perception::unknown_joints`] and skipped; FRP/TCH names other than
//! `lf`, `rf`, `lf1`, `rf1` are skipped.
//!
//! Two readers give one result: a one-pass reader of the layout the servers print (parts back to
//! back, one space or none between sub-nodes, known joints), which runs every cycle, and the
//! token-by-token [`PerceptionParser::parse_general`], which reads any layout and reports errors;
//! the second takes over from the first at the first byte outside that layout.
//!
//! Errors: malformed syntax, a number that does not read or is not finite (`nan`, `inf`,
//! `1e999`), a known part of the wrong shape (`(GYR (rt 1 2))`), a joint or foot reported twice.
//! After an error the perception is cleared (every field absent), so no value of a broken message
//! reaches the caller.

mod exact;
mod general;
mod types;

pub use types::*;

use super::sexp;
use crate::robot::Robot;

/// Perceptor name → joint id, built once from the robot: atoms of at most 7 bytes by their
/// [`key`] in an open-addressing table with a multiplier chosen so that every name sits in its
/// home slot (one probe), longer ones by a list.
#[derive(Clone, Debug)]
struct NameTable {
    /// (key, joint id) per slot; key 0 (no atom has it) is empty.
    slots: Vec<(u64, u32)>,
    /// `slots.len()` is `1 << (64 - shift)`.
    shift: u32,
    mul: u64,
    /// The other names (over 7 bytes, empty, or not an atom), with their joint ids.
    long: Vec<(Box<[u8]>, usize)>,
    count: usize,
}

impl NameTable {
    fn new<'n>(names: impl Iterator<Item = &'n str>) -> NameTable {
        let names: Vec<&[u8]> = names.map(str::as_bytes).collect();
        let short: Vec<(u64, usize)> = names.iter().enumerate().filter(|(_, n)| held_by_key(n)).map(|(id, n)| (key(n), id)).collect();
        let long = names.iter().enumerate().filter(|(_, n)| !held_by_key(n)).map(|(id, &n)| (n.into(), id)).collect();
        let size = (short.len() * 4).next_power_of_two().max(16);
        let shift = 64 - size.trailing_zeros();
        let build = |mul: u64| {
            let mut slots = vec![(0u64, 0u32); size];
            let mut displaced = 0;
            for &(k, id) in &short {
                let mut i = (k.wrapping_mul(mul) >> shift) as usize;
                // A name given twice keeps its first joint (the first one found).
                while slots[i].0 != 0 && slots[i].0 != k {
                    i = (i + 1) & (size - 1);
                    displaced += 1;
                }
                if slots[i].0 == 0 {
                    slots[i] = (k, u32::try_from(id).unwrap_or(u32::MAX));
                }
            }
            (displaced, slots)
        };
        // A few odd multipliers from a fixed sequence; the first that displaces nothing, or the
        // best one.
        let mut best = None;
        let mut mul: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..64 {
            let (displaced, slots) = build(mul);
            if best.as_ref().is_none_or(|(d, _, _)| displaced < *d) {
                best = Some((displaced, mul, slots));
            }
            if displaced == 0 {
                break;
            }
            mul = mul.wrapping_mul(0x5851_f42d_4c95_7f2d).wrapping_add(0x1405_7b7e_f767_814f) | 1;
        }
        let (_, mul, slots) = best.unwrap_or_else(|| (0, 1, vec![(0, 0); size]));
        NameTable { slots, shift, mul, long, count: names.len() }
    }

    fn get(&self, name: &[u8]) -> Option<usize> {
        if held_by_key(name) {
            self.get_short(key(name))
        } else {
            self.long.iter().find(|(n, _)| **n == *name).map(|&(_, id)| id)
        }
    }

    /// The joint of the name whose [`key`] is `k`, if the table holds it by key; `None` for any
    /// other key, also for 0 and `u64::MAX`.
    #[inline(always)]
    fn get_short(&self, k: u64) -> Option<usize> {
        let mask = self.slots.len() - 1;
        let mut i = (k.wrapping_mul(self.mul) >> self.shift) as usize;
        loop {
            let (sk, id) = *self.slots.get(i)?;
            if sk == 0 {
                return None;
            }
            if sk == k {
                return Some(id as usize);
            }
            i = (i + 1) & mask;
        }
    }
}

/// Whether [`NameTable`] holds `name` by its key: an atom of 1 to 7 bytes. So a key found in the
/// table is always an atom's (what [`Exact::hinge`] relies on).
fn held_by_key(name: &[u8]) -> bool {
    (1..=7).contains(&name.len()) && name.iter().all(|&b| sexp::is_atom_byte(b))
}

/// Parses perceptions of one robot. Built once; parsing allocates nothing.
#[derive(Clone, Debug)]
pub struct PerceptionParser {
    table: NameTable,
    team: Box<[u8]>,
}

impl PerceptionParser {
    /// A parser resolving `HJ` names through `robot`'s `Joint::perceptor`s. `team` is the agent's
    /// team name, matched against rcssservermj's `tl`/`tr` to find the side (empty: never).
    pub fn new(robot: &Robot, team: &str) -> PerceptionParser {
        PerceptionParser { table: NameTable::new(robot.joints.iter().map(|j| j.perceptor.as_str())), team: team.as_bytes().into() }
    }

    /// An empty perception sized for the robot (the one allocation).
    pub fn perception(&self) -> Perception {
        Perception { joints: vec![JointReading::default(); self.table.count], ..Perception::default() }
    }

    /// The joint id whose perceptor is `name`.
    pub fn joint_of(&self, name: &str) -> Option<usize> {
        self.table.get(name.as_bytes())
    }

    /// Fills `out` from one message (the payload of one frame). On error `out` is cleared.
    /// `out` must come from [`PerceptionParser::perception`] of this parser (its joint table is
    /// resized otherwise, which allocates).
    ///
    /// A message in the exact layout the servers print is read in one pass over its bytes, a word
    /// at a time. At the first byte that differs from that layout (other spacing, an unknown
    /// joint, a duplicate, a malformed part) the message is read again from the start by
    /// [`PerceptionParser::parse_general`], which gives the same result for every message the
    /// one-pass reader accepts, accepts every spacing and says what is wrong and where.
    pub fn parse(&self, msg: &[u8], out: &mut Perception) -> Result<(), PerceptionError> {
        self.reset(out);
        if exact::read(self, msg, out).is_some() {
            return Ok(());
        }
        self.parse_general(msg, out)
    }

    /// [`PerceptionParser::parse`] token by token, for any layout: the reading that defines the
    /// result, and the one that reports errors.
    pub fn parse_general(&self, msg: &[u8], out: &mut Perception) -> Result<(), PerceptionError> {
        self.reset(out);
        let r = general::read(self, msg, out);
        if r.is_err() {
            out.clear();
        }
        r
    }

    fn reset(&self, out: &mut Perception) {
        out.clear();
        if out.joints.len() != self.table.count {
            out.joints.resize(self.table.count, JointReading::default());
        }
    }
}

use sexp::atom_key as key;

pub(super) const HJ: u64 = key(b"HJ");
pub(super) const TIME: u64 = key(b"time");
pub(super) const GS: u64 = key(b"GS");
pub(super) const GYR: u64 = key(b"GYR");
pub(super) const ACC: u64 = key(b"ACC");
pub(super) const POS: u64 = key(b"pos");
pub(super) const QUAT: u64 = key(b"quat");
pub(super) const FRP: u64 = key(b"FRP");
pub(super) const TCH: u64 = key(b"TCH");
pub(super) const ERROR: u64 = key(b"error");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::net::sexp::SexpErrorKind;

    fn t1() -> (PerceptionParser, Perception) {
        let p = PerceptionParser::new(&Robot::builtin("t1").unwrap(), "Recorder");
        let out = p.perception();
        (p, out)
    }

    const T1_MSG: &str = "(time (now 817.15))(GS (t 0.0)(pm BeforeKickOff)(tl Recorder)(sl 0)(sr 0))\
        (quat (n torso_quat) (q 0.707 0.0 0.0 -0.707))(pos (n torso_pos) (p -7.0 21.0 0.673))\
        (GYR (n torso_gyro) (rt 0.0 1.61 0.0))(ACC (n torso_acc) (a 0.29 0.0 9.8))\
        (HJ (n q_llj4)(ax 25.03)(vx -0.59))(TCH n lf val 154)(TCH n rf val 155)\
        (MIC hear (89 aGkgQQ==))(See (B (pol 1.33 0.0 -48.12)))";

    #[test]
    fn an_rcssservermj_perception_fills_every_field_it_carries() {
        let (p, mut out) = t1();
        p.parse(T1_MSG.as_bytes(), &mut out).unwrap();
        assert_eq!(out.time, Some(817.15));
        assert_eq!(out.game_time, Some(0.0));
        assert_eq!(out.play_mode, Some(PlayMode::BeforeKickOff));
        assert_eq!((out.score_left, out.score_right), (Some(0), Some(0)));
        assert_eq!(out.side, Some(Side::Left));
        assert_eq!(out.quat, Some([0.707, 0.0, 0.0, -0.707]));
        assert_eq!(out.pos, Some([-7.0, 21.0, 0.673]));
        assert_eq!(out.gyro, Some([0.0, 1.61, 0.0]));
        assert_eq!(out.acc, Some([0.29, 0.0, 9.8]));
        let knee = p.joint_of("q_llj4").unwrap();
        assert_eq!(out.joints[knee], JointReading { angle: Some(25.03), velocity: Some(-0.59) });
        assert_eq!(out.missing_joints(), 22);
        assert_eq!((out.touch.left, out.touch.right), (Some(154.0), Some(155.0)));
        assert_eq!(out.frp, Feet::default());
        assert_eq!(out.unum, None);
    }

    #[test]
    fn a_simspark_perception_fills_frp_unum_and_side() {
        let p = PerceptionParser::new(&Robot::builtin("nao").unwrap(), "Recorder");
        let mut out = p.perception();
        let msg = b"(time (now 28.84))(GS (unum 3) (team right) (sl 1) (sr 2) (t 12.50) (pm PlayOn))\
            (GYR (n torso) (rt -0.11 -0.09 -0.13))(ACC (n torso) (a 0.00 0.00 9.81))(HJ (n hj1) (ax 17.19))\
            (FRP (n lf) (c 0.00 -0.01 -0.01) (f 0.00 -0.10 106.87))(hear Recorder 12.3 self hi)";
        p.parse(msg, &mut out).unwrap();
        assert_eq!(out.time, Some(28.84));
        assert_eq!((out.unum, out.side), (Some(3), Some(Side::Right)));
        assert_eq!((out.score_left, out.score_right, out.game_time), (Some(1), Some(2), Some(12.5)));
        assert_eq!(out.play_mode, Some(PlayMode::PlayOn));
        assert_eq!(out.joints[p.joint_of("hj1").unwrap()], JointReading { angle: Some(17.19), velocity: None });
        assert_eq!(out.frp.left, Some(Frp { c: [0.0, -0.01, -0.01], f: [0.0, -0.1, 106.87] }));
        assert_eq!(out.frp.right, None);
        assert_eq!((out.pos, out.quat), (None, None));
    }

    #[test]
    fn unknown_perceptors_are_skipped_and_counted() {
        let (p, mut out) = t1();
        p.parse(b"(HJ (n hj1) (ax 3))(XYZ (a b) c)(HJ (n q_hj1)(ax 1)(extra 2 3))(syn)", &mut out).unwrap();
        assert_eq!(out.unknown_joints, 1);
        assert_eq!(out.joints[0].angle, Some(1.0));
    }

    #[test]
    fn the_side_comes_from_the_own_team_name() {
        let (p, mut out) = t1();
        p.parse(b"(GS (tl Other)(tr Recorder))", &mut out).unwrap();
        assert_eq!(out.side, Some(Side::Right));
        p.parse(b"(GS (tl Other)(tr Third))", &mut out).unwrap();
        assert_eq!(out.side, None);
    }

    #[test]
    fn malformed_values_are_errors_and_clear_the_perception() {
        let (p, mut out) = t1();
        let cases: [(&[u8], PerceptionErrorKind); 11] = [
            (b"(HJ (n q_hj1)(ax nan))", PerceptionErrorKind::BadNumber("the angle `ax` of `HJ`")),
            (b"(HJ (n q_hj1)(ax 1)(vx inf))", PerceptionErrorKind::BadNumber("the velocity `vx` of `HJ`")),
            (b"(GYR (n torso_gyro) (rt 0.0 1e999 0.0))", PerceptionErrorKind::BadNumber("`(rt x y z)` in `GYR`")),
            (b"(GYR (n torso_gyro) (rt 0.0 1.0))", PerceptionErrorKind::Expected("`(rt x y z)` in `GYR`")),
            (b"(ACC (n a) (a 1 2 3 4))", PerceptionErrorKind::Expected("`(a x y z)` in `ACC`")),
            (b"(HJ (n q_hj1))", PerceptionErrorKind::Expected("`(ax <degrees>)` in `HJ`")),
            (b"(HJ (n q_hj1)(ax 1))(HJ (n q_hj1)(ax 2))", PerceptionErrorKind::Duplicate("this joint's `HJ`")),
            (b"(GS (sl -1))", PerceptionErrorKind::BadNumber("the score `sl` of `GS`")),
            (b"(TCH n lf val x)", PerceptionErrorKind::BadNumber("the force after `val` in `TCH`")),
            (b"(error)", PerceptionErrorKind::ServerError),
            (b"(time (now 1.0)", PerceptionErrorKind::Syntax(SexpErrorKind::Unclosed)),
        ];
        for (msg, kind) in cases {
            p.parse(b"(time (now 5))(HJ (n q_hj2)(ax 4))", &mut out).unwrap();
            let e = p.parse(msg, &mut out).unwrap_err();
            assert_eq!(e.kind, kind, "{}", String::from_utf8_lossy(msg));
            assert_eq!(out, p.perception(), "cleared after {}", String::from_utf8_lossy(msg));
        }
        let e = p.parse(b"(time (now 1.0))(HJ (n q_hj1)(ax 1.2.3))", &mut out).unwrap_err();
        assert_eq!(e.offset, 33);
        assert_eq!(e.to_string(), "byte 33: the angle `ax` of `HJ` is not a finite number");
    }

    #[test]
    fn the_exact_layouts_and_any_other_spacing_read_the_same() {
        let nao = PerceptionParser::new(&Robot::builtin("nao").unwrap(), "Recorder");
        let exact = "(time (now 28.84))(GS (unum 3) (team right) (sl 1) (sr 2) (t 12.50) (pm PlayOn))\
            (GYR (n torso) (rt -0.11 -0.09 -0.13))(ACC (n torso) (a 0.00 0.00 9.81))(HJ (n hj1) (ax 17.19))\
            (FRP (n lf) (c 0.00 -0.01 -0.01) (f 0.00 -0.10 106.87))(HJ (n hj2) (ax -0.5))";
        let (t1, _) = t1();
        for (p, msg) in [(&nao, exact), (&t1, T1_MSG)] {
            let mut want = p.perception();
            p.parse(msg.as_bytes(), &mut want).unwrap();
            // The general reading: tabs and doubled spaces everywhere a space may be.
            let spaced = msg.replace(' ', " \t ").replace(")(", ")  (");
            let mut got = p.perception();
            p.parse(spaced.as_bytes(), &mut got).unwrap();
            assert_eq!(got, want, "{spaced}");
            assert!(want.time.is_some() && want.gyro.is_some() && want.missing_joints() < want.joints.len());
        }
        // A part cut short inside a word-at-a-time read is an error, never a value.
        for cut in [20, 41, 60, 120, 200] {
            let mut out = nao.perception();
            assert!(nao.parse(&exact.as_bytes()[..cut], &mut out).is_err(), "{cut}");
            assert_eq!(out, nao.perception());
        }
    }

    /// Reads `msg` with the one-pass reader alone; where it accepts, the general reading must give
    /// the same perception. Returns whether it accepted.
    fn one_pass_agrees(p: &PerceptionParser, msg: &[u8]) -> bool {
        let (mut fast, mut general) = (p.perception(), p.perception());
        let taken = exact::read(p, msg, &mut fast).is_some();
        if taken {
            p.parse_general(msg, &mut general).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(msg)));
            assert_eq!(fast, general, "{}", String::from_utf8_lossy(msg));
        }
        taken
    }

    #[test]
    fn the_servers_layouts_take_the_one_pass_reading_and_odd_ones_the_general() {
        let (t1, _) = t1();
        let nao = PerceptionParser::new(&Robot::builtin("nao").unwrap(), "Recorder");
        let taken: [(&PerceptionParser, &[u8]); 7] = [
            (&t1, T1_MSG.as_bytes()),
            (&t1, b"(time (now 12345.678))(HJ (n q_hj1)(ax 10000.25)(vx 1e2))(syn)"),
            (&t1, b"(GS (tr Recorder)(pm PlayOn))(TCH n lf val 1)(TCH n rf1 val 2)(TCH n xx val 3)"),
            (&nao, b"(GS (unum 3) (team right) (t 0.00) (pm BeforeKickOff))(hear 1.5 self hi)"),
            (&nao, b"(FRP (n lf) (c 0.00 -0.01 -0.01) (f -0.00 0.02 22.72))(FRP (n xx) (c 1 2 3) (f 4 5 6))"),
            (&nao, b"(See (G1L (pol 1 2 3)) (P (team a) (id 1) (head (pol 4 5 6))))(HJ (n hj1) (ax -0.5))"),
            (&nao, b""),
        ];
        for (p, msg) in taken {
            assert!(one_pass_agrees(p, msg), "{}", String::from_utf8_lossy(msg));
        }
        let general: [(&PerceptionParser, &[u8]); 14] = [
            // Other spacing.
            (&t1, b"(HJ  (n q_hj1)(ax 1))"),
            (&t1, b"( time (now 1))"),
            (&t1, b"(time (now 1)) (GS (t 1))"),
            (&t1, b"(GYR (n torso_gyro)(rt 1 2 3 ))"),
            // Not what the one-pass reader takes, or errors the general one reports.
            (&t1, b"(HJ (n hj1)(ax 1))"),
            (&t1, b"(HJ (n q_hj1)(ax 1))(HJ (n q_hj1)(ax 2))"),
            (&t1, b"(TCH n lf val 1)(TCH n lf val 2)"),
            (&t1, b"(GS (t 1)(xx 2))"),
            (&t1, b"(HJ (n q_hj1)(ax 1)(vx nan))"),
            (&t1, b"(error)"),
            (&t1, b"()"),
            (&t1, b"(See (B (pol 1 2 3))"),
            (&nao, b"(FRP (n lf) (c 1 2 3) (f 4 5 6))(FRP (n lf) (c 1 2 3) (f 4 5 6))"),
            (&nao, b"(HJ (n hj1) (ax 1) (ax 2))"),
        ];
        for (p, msg) in general {
            assert!(!one_pass_agrees(p, msg), "{}", String::from_utf8_lossy(msg));
        }
    }

    #[test]
    fn every_recorded_server_message_takes_the_one_pass_reading() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/recordings");
        for (robot, file, count) in [("t1", "rcssservermj_t1_squat.jsonl", 250), ("nao", "simspark_nao_bend.jsonl", 201)] {
            let p = PerceptionParser::new(&Robot::builtin(robot).unwrap(), "Recorder");
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            let server: Vec<String> = text
                .lines()
                .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
                .filter(|v| v["dir"] == "server")
                .map(|v| v["msg"].as_str().unwrap().to_string())
                .collect();
            assert_eq!(server.len(), count, "{file}");
            for (i, msg) in server.iter().enumerate() {
                assert!(one_pass_agrees(&p, msg.as_bytes()), "{file}, server message {i}: {msg}");
            }
        }
    }

    #[test]
    fn play_mode_names_round_trip() {
        for (name, mode) in PLAY_MODES {
            assert_eq!(PlayMode::from_name(name.as_bytes()), mode);
            assert_eq!(mode.name(), name);
        }
        assert_eq!(PlayMode::from_name(b"beforekickoff"), PlayMode::Unknown);
        assert!(PlayMode::BeforeKickOff.allows_beam() && !PlayMode::PlayOn.allows_beam());
    }
}
