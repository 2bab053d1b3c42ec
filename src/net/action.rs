//! Agent → server messages, written into one reused buffer: the handshakes, one cycle's effector
//! commands for every joint of the robot, `(beam ..)` and `(syn)`.
//!
//! | server | cycle message | units |
//! |---|---|---|
//! | rcssservermj | `(<eff> <q> <dq> <kp> <kd> <tau>)` for every effector, then an optional `(beam x y θ)` | q in deg (clamped to the joint's range), dq in deg/s (clamped to ± the joint's maximum speed), kp N·m/rad, kd N·m·s/rad, tau N·m (rcssservermj.md §5, §5.1) |
//! | SimSpark | `(<eff> <ω>)` for every hinge, an optional `(beam x y θ)`, then `(syn)` | ω given in deg/s, clamped to ± the joint's maximum speed and sent in rad/s (simspark.md §5.1) |
//!
//! rcssservermj needs every effector with its gains in every cycle (§5.3: a join or leave
//! anywhere resets gains and can leave garbage targets); SimSpark's velocities persist, and
//! sending all of them every cycle means no stale velocity survives a behavior change.
//!
//! What cannot be sent, by construction (rcssservermj.md §7, simspark.md §5):
//! - a NaN or infinite number, or one too large for the fixed-precision writer ([`write_number`]
//!   refuses them; the whole message is refused, nothing partial is left in the buffer);
//! - an effector the robot model does not name, or a model effector named like a command
//!   (`beam`, `syn`, `SPK`, `init`, `scene`, `say`, `pass`: `(SPK ..)` with five arguments would be
//!   read as speech, `(beam ..)` as a beam);
//! - a six-element node other than a joint action (a beam has four elements, init four);
//! - a negative gain, a wrong number of joints, an empty message, a tab or newline (only ASCII
//!   spaces separate tokens), a team name or model that would split into more tokens.

use crate::robot::{Protocol, Robot};
use std::fmt;

/// The largest magnitude [`write_number`] writes.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Decimals written for rcssservermj numbers (trailing zeros dropped: `150`, `-11.5`).
pub const RCSSMJ_DECIMALS: usize = 3;
/// Decimals written for SimSpark numbers (kept: `0.1927`, `0.0000`, as in the recording).
pub const SIMSPARK_DECIMALS: usize = 4;

const RESERVED: [&str; 7] = ["beam", "syn", "SPK", "init", "scene", "say", "pass"];

/// One rcssservermj joint action: the server applies `kp·(q − q̂) + kd·(dq − dq̂) + tau`, clamped to
/// the joint's torque limit, at every 5 ms substep (rcssservermj.md §5.1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PdTarget {
    /// Target angle, degrees.
    pub q: f64,
    /// Target velocity, deg/s.
    pub dq: f64,
    /// N·m/rad (per radian although angles travel in degrees).
    pub kp: f64,
    /// N·m·s/rad.
    pub kd: f64,
    /// Feed-forward torque, N·m.
    pub tau: f64,
}

/// A `(beam x y θ)`: metres and degrees, team-relative on SimSpark (§5.2); accepted by both servers
/// only in `BeforeKickOff`, `Goal_Left`, `Goal_Right` (`PlayMode::allows_beam`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Beam {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// Why a number could not be written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumberError {
    NotFinite,
    /// Magnitude at least [`MAX_MAGNITUDE`].
    TooLarge,
}

/// Why a message was refused. Nothing is left in the encoder's buffer then.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionError {
    /// The message belongs to the other server's protocol.
    WrongProtocol { message: &'static str, robot: Protocol },
    /// A cycle gave `got` joint values for a robot with `expected` joints.
    WrongCount { expected: usize, got: usize },
    /// A value that is NaN, infinite, too large, or a negative gain. `joint` is the joint id.
    BadValue { what: &'static str, joint: Option<usize>, value: f64, reason: &'static str },
    /// A team name, model or effector name that the server would not read as one token.
    BadName { what: &'static str, name: String, reason: &'static str },
    /// A uniform number outside what the server accepts.
    BadUnum { unum: u32, min: u32, max: u32 },
}

impl fmt::Display for ActionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ActionError::WrongProtocol { message, robot } => {
                write!(f, "`{message}` is not a message of the robot's protocol ({robot:?})")
            }
            ActionError::WrongCount { expected, got } => {
                write!(f, "a cycle needs a value for each of the robot's {expected} joints, got {got}")
            }
            ActionError::BadValue { what, joint: Some(j), value, reason } => {
                write!(f, "{what} of joint {j} is {value}: {reason}")
            }
            ActionError::BadValue { what, joint: None, value, reason } => write!(f, "{what} is {value}: {reason}"),
            ActionError::BadName { what, name, reason } => write!(f, "{what} `{name}` {reason}"),
            ActionError::BadUnum { unum, min, max } => {
                write!(f, "uniform number {unum} is outside {min}..={max}")
            }
        }
    }
}

impl std::error::Error for ActionError {}

/// Appends `v` in fixed point with `decimals` (at most 6) digits after the point, rounded half
/// away from zero (up to the float error of scaling); with `trim`, trailing zeros (and a bare
/// point) are dropped. Never writes `-0`, an exponent, NaN or infinity: those and magnitudes of at
/// least [`MAX_MAGNITUDE`] are refused and nothing is appended.
#[inline]
pub fn write_number(out: &mut Vec<u8>, v: f64, decimals: usize, trim: bool) -> Result<(), NumberError> {
    if !v.is_finite() {
        return Err(NumberError::NotFinite);
    }
    if v.abs() >= MAX_MAGNITUDE {
        return Err(NumberError::TooLarge);
    }
    // One instance per precision, so the divisions are by constants.
    match decimals {
        0 => fixed::<0, 1>(out, v, trim, false),
        1 => fixed::<1, 10>(out, v, trim, false),
        2 => fixed::<2, 100>(out, v, trim, false),
        3 => fixed::<3, 1_000>(out, v, trim, false),
        4 => fixed::<4, 10_000>(out, v, trim, false),
        5 => fixed::<5, 100_000>(out, v, trim, false),
        _ => fixed::<6, 1_000_000>(out, v, trim, false),
    }
    Ok(())
}

/// `write_number` for a finite `v` with |v| < [`MAX_MAGNITUDE`], after a space if `space`.
#[inline(always)]
fn fixed<const D: usize, const SCALE: u64>(out: &mut Vec<u8>, v: f64, trim: bool, space: bool) {
    // |v|·SCALE < 1e15 < 2^53. Adding ½ and truncating rounds half up without a libm call.
    let n = (v.abs() * SCALE as f64 + 0.5) as u64;
    // The text is built last character first in a 16-byte register (each new character shifts
    // the others up), so it is stored with one write, not byte by byte.
    let (mut int, mut frac) = (n / SCALE, n % SCALE);
    let (mut acc, mut len) = (0u128, 0usize);
    let mut put = |acc: &mut u128, c: u8| {
        *acc = *acc << 8 | u128::from(c);
        len += 1;
    };
    if D > 0 {
        let mut digits = D;
        if trim {
            while digits > 0 && frac % 10 == 0 {
                frac /= 10;
                digits -= 1;
            }
        }
        if digits > 0 {
            for _ in 0..digits {
                put(&mut acc, b'0' + (frac % 10) as u8);
                frac /= 10;
            }
            put(&mut acc, b'.');
        }
    }
    loop {
        put(&mut acc, b'0' + (int % 10) as u8);
        int /= 10;
        if int == 0 {
            break;
        }
    }
    if n != 0 && v < 0.0 {
        put(&mut acc, b'-');
    }
    if space {
        put(&mut acc, b' ');
    }
    if len <= 16 {
        let end = out.len() + len;
        out.extend_from_slice(&acc.to_le_bytes());
        out.truncate(end);
    } else {
        fixed_long::<D, SCALE>(out, v, n, trim, space);
    }
}

/// `fixed` for texts over 16 bytes (nine integer digits and six decimals).
#[cold]
fn fixed_long<const D: usize, const SCALE: u64>(out: &mut Vec<u8>, v: f64, n: u64, trim: bool, space: bool) {
    let mut buf = [0u8; 24];
    let mut len = usize::from(space);
    buf[0] = b' ';
    if n != 0 && v < 0.0 {
        buf[len] = b'-';
        len += 1;
    }
    let (mut int, mut frac) = (n / SCALE, n % SCALE);
    let mut digits = [0u8; 10];
    let mut k = 0;
    loop {
        digits[k] = b'0' + (int % 10) as u8;
        int /= 10;
        k += 1;
        if int == 0 {
            break;
        }
    }
    for i in (0..k).rev() {
        buf[len] = digits[i];
        len += 1;
    }
    if D > 0 {
        let mut fd = [b'0'; 6];
        for i in (0..D).rev() {
            fd[i] = b'0' + (frac % 10) as u8;
            frac /= 10;
        }
        let mut flen = D;
        if trim {
            while flen > 0 && fd[flen - 1] == b'0' {
                flen -= 1;
            }
        }
        if flen > 0 {
            buf[len] = b'.';
            buf[len + 1..len + 1 + flen].copy_from_slice(&fd[..flen]);
            len += 1 + flen;
        }
    }
    // A fixed-size copy (two moves) and a truncate: cheaper than a variable-length copy.
    let end = out.len() + len;
    out.extend_from_slice(&buf);
    out.truncate(end);
}

#[derive(Clone, Debug)]
struct Effector {
    /// `(<name>` padded to 16 bytes (names up to 15 bytes), and its length.
    head: [u8; 16],
    head_len: usize,
    name: Box<[u8]>,
    min: f64,
    max: f64,
    /// deg/s.
    max_speed: f64,
}

/// Writes one robot's messages for its server's protocol (`Robot::server.protocol`).
#[derive(Clone, Debug)]
pub struct ActionEncoder {
    protocol: Protocol,
    model: Box<str>,
    effectors: Vec<Effector>,
    buf: Vec<u8>,
}

fn check_token(what: &'static str, name: &str, allow_space: bool) -> Result<(), ActionError> {
    let bad = |reason| Err(ActionError::BadName { what, name: name.to_string(), reason });
    if name.is_empty() || name.len() > 255 {
        return bad("must have 1 to 255 bytes");
    }
    if name.starts_with(' ') || name.ends_with(' ') || name.contains("  ") {
        return bad("must not start or end with a space or hold two in a row");
    }
    let ok = |b: u8| (b.is_ascii_graphic() && b != b'(' && b != b')') || (allow_space && b == b' ');
    if !name.bytes().all(ok) {
        return bad(if allow_space {
            "may hold only printable ASCII without parentheses"
        } else {
            "may hold only printable ASCII without spaces or parentheses"
        });
    }
    Ok(())
}

impl ActionEncoder {
    /// An encoder for `robot`, checking its effector names and server model once.
    pub fn new(robot: &Robot) -> Result<ActionEncoder, ActionError> {
        let protocol = robot.server.protocol;
        // SimSpark's scene argument is `<file> <type>`; rcssservermj's model is one token.
        check_token("the server model", &robot.server.model, protocol == Protocol::Simspark)?;
        let mut effectors = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            check_token("effector", &j.effector, false)?;
            if RESERVED.contains(&j.effector.as_str()) {
                return Err(ActionError::BadName {
                    what: "effector",
                    name: j.effector.clone(),
                    reason: "is the name of a server command",
                });
            }
            let mut head = [0u8; 16];
            let head_len = 1 + j.effector.len();
            if head_len <= head.len() {
                head[0] = b'(';
                head[1..head_len].copy_from_slice(j.effector.as_bytes());
            }
            let name = j.effector.as_bytes().into();
            effectors.push(Effector { head, head_len, name, min: j.min, max: j.max, max_speed: j.max_speed });
        }
        let buf = Vec::with_capacity(64 + 48 * effectors.len());
        Ok(ActionEncoder { protocol, model: robot.server.model.as_str().into(), effectors, buf })
    }

    pub fn protocol(&self) -> Protocol {
        self.protocol
    }

    /// How many values a cycle message takes: the robot's joints, in joint id order.
    pub fn joint_count(&self) -> usize {
        self.effectors.len()
    }

    fn need(&self, protocol: Protocol, message: &'static str) -> Result<(), ActionError> {
        if self.protocol == protocol {
            Ok(())
        } else {
            Err(ActionError::WrongProtocol { message, robot: self.protocol })
        }
    }

    /// SimSpark's first message: `(scene <model>)`.
    pub fn scene(&mut self) -> Result<&[u8], ActionError> {
        self.need(Protocol::Simspark, "scene")?;
        self.buf.clear();
        self.buf.extend_from_slice(b"(scene ");
        self.buf.extend_from_slice(self.model.as_bytes());
        self.buf.push(b')');
        Ok(&self.buf)
    }

    /// Joining a team: rcssservermj's first message `(init <model> <team> <unum>)` (unum 1..=99),
    /// or SimSpark's `(init (unum N)(teamname T))` after the first perception (unum 0..=11, 0 lets
    /// the server choose).
    pub fn init(&mut self, team: &str, unum: u32) -> Result<&[u8], ActionError> {
        check_token("team name", team, false)?;
        self.buf.clear();
        match self.protocol {
            Protocol::Rcssmj => {
                if !(1..=99).contains(&unum) {
                    return Err(ActionError::BadUnum { unum, min: 1, max: 99 });
                }
                self.buf.extend_from_slice(b"(init ");
                self.buf.extend_from_slice(self.model.as_bytes());
                self.buf.push(b' ');
                self.buf.extend_from_slice(team.as_bytes());
                self.buf.push(b' ');
                push_uint(&mut self.buf, unum);
                self.buf.push(b')');
            }
            Protocol::Simspark => {
                if unum > 11 {
                    return Err(ActionError::BadUnum { unum, min: 0, max: 11 });
                }
                self.buf.extend_from_slice(b"(init (unum ");
                push_uint(&mut self.buf, unum);
                self.buf.extend_from_slice(b")(teamname ");
                self.buf.extend_from_slice(team.as_bytes());
                self.buf.extend_from_slice(b"))");
            }
        }
        Ok(&self.buf)
    }

    /// `(syn)` alone: SimSpark's end of a cycle with no command (any frame counts on
    /// rcssservermj, which ignores it).
    pub fn syn(&mut self) -> &[u8] {
        self.buf.clear();
        self.buf.extend_from_slice(b"(syn)");
        &self.buf
    }

    /// One rcssservermj cycle: a joint action for every effector (`targets` by joint id), then
    /// `beam` if given.
    pub fn rcssmj(&mut self, targets: &[PdTarget], beam: Option<Beam>) -> Result<&[u8], ActionError> {
        self.need(Protocol::Rcssmj, "joint action")?;
        self.buf.clear();
        let r = self.write_rcssmj(targets, beam);
        self.finish(r)
    }

    /// One SimSpark cycle: a hinge velocity for every effector (`omega` by joint id, in deg/s,
    /// sent in rad/s), then `beam` if given, then `(syn)`.
    pub fn simspark(&mut self, omega: &[f64], beam: Option<Beam>) -> Result<&[u8], ActionError> {
        self.need(Protocol::Simspark, "hinge velocity")?;
        self.buf.clear();
        let r = self.write_simspark(omega, beam);
        self.finish(r)
    }

    fn finish(&mut self, r: Result<(), ActionError>) -> Result<&[u8], ActionError> {
        match r {
            Ok(()) => Ok(&self.buf),
            Err(e) => {
                self.buf.clear();
                Err(e)
            }
        }
    }

    fn write_rcssmj(&mut self, targets: &[PdTarget], beam: Option<Beam>) -> Result<(), ActionError> {
        if targets.len() != self.effectors.len() {
            return Err(ActionError::WrongCount { expected: self.effectors.len(), got: targets.len() });
        }
        let buf = &mut self.buf;
        for (id, (e, t)) in self.effectors.iter().zip(targets).enumerate() {
            for (what, v) in [("the gain kp", t.kp), ("the gain kd", t.kd)] {
                if v < 0.0 {
                    return Err(ActionError::BadValue { what, joint: Some(id), value: v, reason: "a gain must be ≥ 0" });
                }
            }
            for (what, v) in [("the target angle", t.q), ("the target velocity", t.dq)] {
                finite(v, what, id)?;
            }
            e.write_head(buf);
            let fields = [
                ("the target angle", t.q.clamp(e.min, e.max)),
                ("the target velocity", t.dq.clamp(-e.max_speed, e.max_speed)),
                ("the gain kp", t.kp),
                ("the gain kd", t.kd),
                ("the torque", t.tau),
            ];
            for (what, v) in fields {
                rcssmj_num(buf, v, what, id)?;
            }
            buf.push(b')');
        }
        if let Some(b) = beam {
            write_beam(buf, b, RCSSMJ_DECIMALS, true)?;
        }
        Ok(())
    }

    fn write_simspark(&mut self, omega: &[f64], beam: Option<Beam>) -> Result<(), ActionError> {
        if omega.len() != self.effectors.len() {
            return Err(ActionError::WrongCount { expected: self.effectors.len(), got: omega.len() });
        }
        let buf = &mut self.buf;
        for (id, (e, &w)) in self.effectors.iter().zip(omega).enumerate() {
            finite(w, "the hinge velocity", id)?;
            e.write_head(buf);
            buf.push(b' ');
            let rad = w.clamp(-e.max_speed, e.max_speed).to_radians();
            if rad.abs() < MAX_MAGNITUDE {
                fixed::<SIMSPARK_DECIMALS, 10_000>(buf, rad, false, false);
            } else {
                num(buf, rad, SIMSPARK_DECIMALS, false, "the hinge velocity", Some(id))?;
            }
            buf.push(b')');
        }
        if let Some(b) = beam {
            write_beam(buf, b, SIMSPARK_DECIMALS, false)?;
        }
        buf.extend_from_slice(b"(syn)");
        Ok(())
    }
}

impl Effector {
    #[inline(always)]
    fn write_head(&self, buf: &mut Vec<u8>) {
        if self.head_len <= self.head.len() {
            let end = buf.len() + self.head_len;
            buf.extend_from_slice(&self.head);
            buf.truncate(end);
        } else {
            buf.push(b'(');
            buf.extend_from_slice(&self.name);
        }
    }
}

/// A space and an rcssservermj number ([`RCSSMJ_DECIMALS`], trimmed).
#[inline(always)]
fn rcssmj_num(buf: &mut Vec<u8>, v: f64, what: &'static str, joint: usize) -> Result<(), ActionError> {
    if v.is_finite() && v.abs() < MAX_MAGNITUDE {
        fixed::<RCSSMJ_DECIMALS, 1_000>(buf, v, true, true);
        Ok(())
    } else {
        num(buf, v, RCSSMJ_DECIMALS, true, what, Some(joint))
    }
}

#[cold]
fn num(buf: &mut Vec<u8>, v: f64, decimals: usize, trim: bool, what: &'static str, joint: Option<usize>) -> Result<(), ActionError> {
    write_number(buf, v, decimals, trim).map_err(|e| ActionError::BadValue {
        what,
        joint,
        value: v,
        reason: match e {
            NumberError::NotFinite => "not a finite number",
            NumberError::TooLarge => "too large to send (at least 1e9)",
        },
    })
}

/// Refuses a value before it is clamped (clamping would turn an infinity into a limit).
fn finite(v: f64, what: &'static str, joint: usize) -> Result<(), ActionError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ActionError::BadValue { what, joint: Some(joint), value: v, reason: "not a finite number" })
    }
}

fn write_beam(buf: &mut Vec<u8>, b: Beam, decimals: usize, trim: bool) -> Result<(), ActionError> {
    buf.extend_from_slice(b"(beam ");
    num(buf, b.x, decimals, trim, "the beam x", None)?;
    buf.push(b' ');
    num(buf, b.y, decimals, trim, "the beam y", None)?;
    buf.push(b' ');
    num(buf, b.theta, decimals, trim, "the beam angle", None)?;
    buf.push(b')');
    Ok(())
}

fn push_uint(buf: &mut Vec<u8>, n: u32) {
    let mut digits = [0u8; 10];
    let (mut n, mut k) = (n, 0);
    loop {
        digits[k] = b'0' + (n % 10) as u8;
        n /= 10;
        k += 1;
        if n == 0 {
            break;
        }
    }
    buf.extend(digits[..k].iter().rev());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(v: f64, d: usize, trim: bool) -> Result<String, NumberError> {
        let mut out = Vec::new();
        write_number(&mut out, v, d, trim).map(|()| String::from_utf8(out).unwrap())
    }

    #[test]
    fn numbers_are_fixed_point_without_negative_zero() {
        assert_eq!(text(-11.5, 3, false).unwrap(), "-11.500");
        assert_eq!(text(-11.5, 3, true).unwrap(), "-11.5");
        assert_eq!(text(150.0, 3, true).unwrap(), "150");
        assert_eq!(text(0.3, 3, true).unwrap(), "0.3");
        assert_eq!(text(-0.0, 4, false).unwrap(), "0.0000");
        assert_eq!(text(-0.00004, 4, false).unwrap(), "0.0000");
        assert_eq!(text(-0.00005, 4, false).unwrap(), "-0.0001");
        assert_eq!(text(0.19268, 4, false).unwrap(), "0.1927");
        assert_eq!(text(6.139_51, 4, false).unwrap(), "6.1395");
        assert_eq!(text(999_999_999.0, 0, false).unwrap(), "999999999");
        assert_eq!(text(0.5, 0, false).unwrap(), "1");
        assert_eq!(text(f64::NAN, 3, true), Err(NumberError::NotFinite));
        assert_eq!(text(f64::NEG_INFINITY, 3, true), Err(NumberError::NotFinite));
        assert_eq!(text(1e9, 3, true), Err(NumberError::TooLarge));
        assert_eq!(text(-1e300, 3, true), Err(NumberError::TooLarge));
    }

    #[test]
    fn written_numbers_read_back_within_half_a_unit_of_the_last_digit() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = (x as f64 / u64::MAX as f64 - 0.5) * 2.0 * 10f64.powi((x % 9) as i32);
            for d in 0..=6 {
                let s = text(v, d, x % 2 == 0).unwrap();
                let back: f64 = s.parse().unwrap();
                assert!((back - v).abs() <= 0.5 * 10f64.powi(-(d as i32)) * (1.0 + 1e-9) + v.abs() * 1e-15, "{v} {d} {s}");
                assert!(!s.contains('e'), "{s}");
                assert!(back != 0.0 || !s.starts_with('-'), "{s}");
            }
        }
    }

    #[test]
    fn reserved_and_odd_names_are_refused() {
        let mut robot = Robot::builtin("t1").unwrap();
        robot.joints[3].effector = "SPK".to_string();
        assert!(matches!(ActionEncoder::new(&robot), Err(ActionError::BadName { what: "effector", .. })));
        let mut robot = Robot::builtin("t1").unwrap();
        robot.server.model = "/path with space/t1".to_string();
        assert!(matches!(ActionEncoder::new(&robot), Err(ActionError::BadName { what: "the server model", .. })));
        let mut enc = ActionEncoder::new(&Robot::builtin("t1").unwrap()).unwrap();
        for team in ["", "two words", "a(b", "tab\tx", "é"] {
            assert!(matches!(enc.init(team, 1), Err(ActionError::BadName { what: "team name", .. })), "{team:?}");
        }
        assert_eq!(enc.init("T", 0), Err(ActionError::BadUnum { unum: 0, min: 1, max: 99 }));
        assert_eq!(enc.init("Recorder", 3).unwrap(), b"(init T1 Recorder 3)");
        assert!(matches!(enc.scene(), Err(ActionError::WrongProtocol { .. })));
        assert!(matches!(enc.simspark(&[0.0; 23], None), Err(ActionError::WrongProtocol { .. })));
    }

    #[test]
    fn simspark_handshake_and_cycle() {
        let mut enc = ActionEncoder::new(&Robot::builtin("nao").unwrap()).unwrap();
        assert_eq!(enc.scene().unwrap(), b"(scene rsg/agent/nao/nao_hetero.rsg 0)");
        assert_eq!(enc.init("Recorder", 3).unwrap(), b"(init (unum 3)(teamname Recorder))");
        assert_eq!(enc.init("Recorder", 12), Err(ActionError::BadUnum { unum: 12, min: 0, max: 11 }));
        let mut omega = vec![0.0; 22];
        omega[0] = 57.295_779_513_082_32; // 1 rad/s
        omega[1] = -1e6; // clamped to 351.77 deg/s = 6.1395 rad/s
        let msg = enc.simspark(&omega, Some(Beam { x: -3.0, y: 1.25, theta: 0.0 })).unwrap();
        let msg = std::str::from_utf8(msg).unwrap();
        assert!(msg.starts_with("(he1 1.0000)(he2 -6.1395)(lle1 0.0000)"), "{msg}");
        assert!(msg.ends_with("(beam -3.0000 1.2500 0.0000)(syn)"), "{msg}");
        assert_eq!(msg.matches('(').count(), 22 + 2);
        omega[5] = f64::NAN;
        assert!(matches!(enc.simspark(&omega, None), Err(ActionError::BadValue { joint: Some(5), .. })));
        omega[5] = f64::INFINITY;
        assert!(matches!(enc.simspark(&omega, None), Err(ActionError::BadValue { joint: Some(5), .. })));
        assert!(enc.simspark(&omega, None).is_err() && enc.syn() == b"(syn)");
        assert!(matches!(enc.simspark(&omega[..21], None), Err(ActionError::WrongCount { expected: 22, got: 21 })));
    }

    #[test]
    fn an_rcssmj_cycle_clamps_targets_and_refuses_bad_values_whole() {
        let robot = Robot::builtin("t1").unwrap();
        let mut enc = ActionEncoder::new(&robot).unwrap();
        let mut t = vec![PdTarget { q: 0.0, dq: 0.0, kp: 10.0, kd: 0.3, tau: 0.0 }; 23];
        t[14] = PdTarget { q: 500.0, dq: -1000.0, kp: 150.0, kd: 3.0, tau: 0.25 }; // lle4, knee 0..134.07
        let msg = String::from_utf8(enc.rcssmj(&t, None).unwrap().to_vec()).unwrap();
        assert!(msg.starts_with("(he1 0 0 10 0.3 0)(he2 0 0 10 0.3 0)"), "{msg}");
        assert!(msg.contains("(lle4 134.07 -351.77 150 3 0.25)"), "{msg}");
        assert_eq!(msg.matches('(').count(), 23);
        for bad in [
            PdTarget { q: f64::NAN, ..t[0] },
            PdTarget { dq: f64::INFINITY, ..t[0] },
            PdTarget { kp: -1.0, ..t[0] },
            PdTarget { kd: f64::NAN, ..t[0] },
            PdTarget { tau: 1e12, ..t[0] },
        ] {
            let mut t2 = t.clone();
            t2[22] = bad;
            assert!(matches!(enc.rcssmj(&t2, None), Err(ActionError::BadValue { joint: Some(22), .. })), "{bad:?}");
        }
        let beam = Beam { x: f64::NAN, y: 0.0, theta: 0.0 };
        assert!(matches!(enc.rcssmj(&t, Some(beam)), Err(ActionError::BadValue { what: "the beam x", .. })));
        let ok = enc.rcssmj(&t, Some(Beam { x: -2.0, y: 1.0, theta: 45.0 })).unwrap();
        assert!(ok.ends_with(b"(beam -2 1 45)"));
    }
}
