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
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActionError {
    /// The message belongs to the other server's protocol.
    #[error("`{message}` is not a message of the robot's protocol ({robot:?})")]
    WrongProtocol { message: &'static str, robot: Protocol },
    /// A cycle gave `got` joint values for a robot with `expected` joints.
    #[error("a cycle needs a value for each of the robot's {expected} joints, got {got}")]
    WrongCount { expected: usize, got: usize },
    /// A value that is NaN, infinite, too large, or a negative gain. `joint` is the joint id.
    #[error("{what}{} is {value}: {reason}", match .joint { Some(j) => format!(" of joint {j}"), None => String::new() })]
    BadValue { what: &'static str, joint: Option<usize>, value: f64, reason: &'static str },
    /// A team name, model or effector name that the server would not read as one token.
    #[error("{what} `{name}` {reason}")]
    BadName { what: &'static str, name: String, reason: &'static str },
    /// A uniform number outside what the server accepts.
    #[error("uniform number {unum} is outside {min}..={max}")]
    BadUnum { unum: u32, min: u32, max: u32 },
}

/// Appends `v` in fixed point with `decimals` (at most 6) digits after the point, rounded half
/// away from zero (up to the float error of scaling); with `trim`, trailing zeros (and a bare
/// point) are dropped. Never writes `-0`, an exponent, NaN or infinity: those and magnitudes of at
/// least [`MAX_MAGNITUDE`] are refused and nothing is appended.
#[inline]
pub fn write_number(out: &mut Vec<u8>, v: f64, decimals: usize, trim: bool) -> Result<(), NumberError> {
    let mut text = [0u8; TEXT_MAX];
    let len = format_number(&mut text, 0, v, decimals, trim, false)?;
    out.extend_from_slice(&text[..len]);
    Ok(())
}

/// Room for the longest number text: a space, a sign, ten integer digits (a value just below
/// [`MAX_MAGNITUDE`] can round up to 10⁹), a point and six decimals, with spare bytes.
const TEXT_MAX: usize = 24;

/// [`write_number`] into `out` at `at`, after a space if `space`; returns where the text ends.
/// `out` has room for [`TEXT_MAX`] bytes from `at`.
fn format_number(out: &mut [u8], at: usize, v: f64, decimals: usize, trim: bool, space: bool) -> Result<usize, NumberError> {
    if !v.is_finite() {
        return Err(NumberError::NotFinite);
    }
    if v.abs() >= MAX_MAGNITUDE {
        return Err(NumberError::TooLarge);
    }
    // One instance per precision, so the divisions are by constants.
    Ok(match decimals {
        0 => fixed::<0, 1>(out, at, v, trim, space),
        1 => fixed::<1, 10>(out, at, v, trim, space),
        2 => fixed::<2, 100>(out, at, v, trim, space),
        3 => fixed::<3, 1_000>(out, at, v, trim, space),
        4 => fixed::<4, 10_000>(out, at, v, trim, space),
        5 => fixed::<5, 100_000>(out, at, v, trim, space),
        _ => fixed::<6, 1_000_000>(out, at, v, trim, space),
    })
}

/// The general writer behind [`format_number`], for a finite `v` with |v| < [`MAX_MAGNITUDE`].
fn fixed<const D: usize, const SCALE: u64>(out: &mut [u8], at: usize, v: f64, trim: bool, space: bool) -> usize {
    // |v|·SCALE < 1e15 < 2^53. Adding ½ and truncating rounds half up without a libm call.
    let n = (v.abs() * SCALE as f64 + 0.5) as u64;
    let (mut int, mut frac) = (n / SCALE, n % SCALE);
    let mut pos = at;
    if space {
        out[pos] = b' ';
        pos += 1;
    }
    if n != 0 && v < 0.0 {
        out[pos] = b'-';
        pos += 1;
    }
    let mut digits = [0u8; 10];
    let mut k = 0;
    loop {
        digits[k] = b'0' + (int % 10) as u8;
        int /= 10;
        k += 1;
        if int == 0 || k == digits.len() {
            break;
        }
    }
    for &d in digits[..k].iter().rev() {
        out[pos] = d;
        pos += 1;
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
            out[pos] = b'.';
            out[pos + 1..pos + 1 + flen].copy_from_slice(&fd[..flen]);
            pos += 1 + flen;
        }
    }
    pos
}

/// The two ASCII digits of 0..=99, first digit in the low byte.
static PAIRS: [u16; 100] = {
    let mut t = [0u16; 100];
    let mut i = 0;
    while i < 100 {
        t[i] = (b'0' + (i / 10) as u8) as u16 | ((b'0' + (i % 10) as u8) as u16) << 8;
        i += 1;
    }
    t
};

/// Magnitudes below this take the fast writers ([`mj_fast`], [`ss_fast`]): at most three
/// integer digits after rounding.
const FAST_LIMIT: f64 = 999.0;

/// 0..=999 as text without leading zeros in the low three bytes (first digit lowest), and the
/// digit count in the top byte.
static INT3: [u32; 1000] = {
    let mut t = [0u32; 1000];
    let mut i = 0;
    while i < 1000 {
        let (a, b, c) = ((b'0' + (i / 100) as u8) as u32, (b'0' + (i / 10 % 10) as u8) as u32, (b'0' + (i % 10) as u8) as u32);
        t[i] = if i >= 100 {
            a | b << 8 | c << 16 | 3 << 24
        } else if i >= 10 {
            b | c << 8 | 2 << 24
        } else {
            c | 1 << 24
        };
        i += 1;
    }
    t
};

/// Three decimals 0..=999 as `.ddd` with trailing zeros dropped (bytes past the length are
/// digits, overwritten by what follows), and the length (0 for none: no point either).
static FRAC3: [(u32, u8); 1000] = {
    let mut t = [(0u32, 0u8); 1000];
    let mut i = 0;
    while i < 1000 {
        let text = b'.' as u32 | ((b'0' + (i / 100) as u8) as u32) << 8 | ((b'0' + (i / 10 % 10) as u8) as u32) << 16 | ((b'0' + (i % 10) as u8) as u32) << 24;
        let len = if i == 0 {
            0
        } else if i % 100 == 0 {
            2
        } else if i % 10 == 0 {
            3
        } else {
            4
        };
        t[i] = (text, len);
        i += 1;
    }
    t
};

/// `fixed::<3, 1000>` with `trim` and `space` for |v| < [`FAST_LIMIT`] (the same text): the
/// integer and the decimals from tables, joined in a register and stored as one word. Returns
/// the end; writes at most 10 bytes from `at`.
#[inline(always)]
fn mj_fast(out: &mut [u8], at: usize, v: f64) -> usize {
    let n = (v.abs() * 1000.0 + 0.5) as u32;
    let (int, frac) = (n / 1000, n % 1000);
    out[at..at + 2].copy_from_slice(b" -");
    let pos = at + 1 + usize::from(n != 0 && v < 0.0);
    let i = INT3[(int as usize).min(999)];
    let k = (i >> 24) as usize;
    let (f, flen) = FRAC3[frac as usize];
    let w = u64::from(i & 0xff_ffff) | u64::from(f) << (8 * k);
    out[pos..pos + 8].copy_from_slice(&w.to_le_bytes());
    pos + k + usize::from(flen)
}

/// `fixed::<4, 10000>` without `trim`, after a space, for |v| < [`FAST_LIMIT`] (the same text).
/// Writes at most 10 bytes from `at`.
#[inline(always)]
fn ss_fast(out: &mut [u8], at: usize, v: f64) -> usize {
    let n = (v.abs() * 10_000.0 + 0.5) as u32;
    let (int, frac) = (n / 10_000, n % 10_000);
    out[at..at + 2].copy_from_slice(b" -");
    let pos = at + 1 + usize::from(n != 0 && v < 0.0);
    let i = INT3[(int as usize).min(999)];
    let k = (i >> 24) as usize;
    let f = u64::from(b'.') | u64::from(PAIRS[(frac / 100) as usize]) << 8 | u64::from(PAIRS[(frac % 100) as usize]) << 24;
    let w = u64::from(i & 0xff_ffff) | f << (8 * k);
    out[pos..pos + 8].copy_from_slice(&w.to_le_bytes());
    pos + k + 5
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
    /// Handshakes and `(syn)`.
    buf: Vec<u8>,
    /// Cycle messages, written in place: sized once for the longest cycle message of this robot
    /// (every effector's longest node, a beam, `(syn)`) and spare bytes for word stores.
    cycle: Box<[u8]>,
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
                return Err(ActionError::BadName { what: "effector", name: j.effector.clone(), reason: "is the name of a server command" });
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
        // Per effector: the head (16 bytes stored even when shorter), five numbers and `)`; then
        // a beam, `(syn)` and room for the widest store past the end.
        let node = |e: &Effector| e.head_len.max(16) + 5 * TEXT_MAX + 1;
        let longest = effectors.iter().map(node).sum::<usize>() + 6 + 3 * TEXT_MAX + 3 + 5 + 16;
        let cycle = vec![0u8; longest].into_boxed_slice();
        Ok(ActionEncoder { protocol, model: robot.server.model.as_str().into(), effectors, buf, cycle })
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
        let len = self.write_rcssmj(targets, beam)?;
        Ok(&self.cycle[..len])
    }

    /// One SimSpark cycle: a hinge velocity for every effector (`omega` by joint id, in deg/s,
    /// sent in rad/s), then `beam` if given, then `(syn)`.
    pub fn simspark(&mut self, omega: &[f64], beam: Option<Beam>) -> Result<&[u8], ActionError> {
        self.need(Protocol::Simspark, "hinge velocity")?;
        let len = self.write_simspark(omega, beam)?;
        Ok(&self.cycle[..len])
    }

    /// Writes the message into `cycle` and returns its length (`cycle` is sized for it).
    fn write_rcssmj(&mut self, targets: &[PdTarget], beam: Option<Beam>) -> Result<usize, ActionError> {
        if targets.len() != self.effectors.len() {
            return Err(ActionError::WrongCount { expected: self.effectors.len(), got: targets.len() });
        }
        let out = &mut self.cycle[..];
        let mut pos = 0;
        for (id, (e, t)) in self.effectors.iter().zip(targets).enumerate() {
            let q = t.q.clamp(e.min, e.max);
            let dq = t.dq.clamp(-e.max_speed, e.max_speed);
            let small = |v: f64| v.abs() < FAST_LIMIT;
            // Every check of the general path at once (false for NaN), and short enough for the
            // fast writer: then the same text, written without loops.
            let fast = t.q.is_finite()
                & t.dq.is_finite()
                & (t.kp >= 0.0)
                & (t.kd >= 0.0)
                & small(q)
                & small(dq)
                & small(t.kp)
                & small(t.kd)
                & small(t.tau)
                & (e.head_len <= e.head.len());
            if fast {
                out[pos..pos + 16].copy_from_slice(&e.head);
                pos += e.head_len;
                for v in [q, dq, t.kp, t.kd, t.tau] {
                    pos = mj_fast(out, pos, v);
                }
                out[pos] = b')';
                pos += 1;
            } else {
                pos = rcssmj_node(out, pos, e, t, id)?;
            }
        }
        if let Some(b) = beam {
            pos = write_beam(out, pos, b, RCSSMJ_DECIMALS, true)?;
        }
        Ok(pos)
    }

    fn write_simspark(&mut self, omega: &[f64], beam: Option<Beam>) -> Result<usize, ActionError> {
        if omega.len() != self.effectors.len() {
            return Err(ActionError::WrongCount { expected: self.effectors.len(), got: omega.len() });
        }
        let out = &mut self.cycle[..];
        let mut pos = 0;
        for (id, (e, &w)) in self.effectors.iter().zip(omega).enumerate() {
            finite(w, "the hinge velocity", id)?;
            pos = e.write_head(out, pos);
            let rad = w.clamp(-e.max_speed, e.max_speed).to_radians();
            pos = if rad.abs() < FAST_LIMIT {
                ss_fast(out, pos, rad)
            } else {
                num(out, pos, rad, SIMSPARK_DECIMALS, false, true, "the hinge velocity", Some(id))?
            };
            out[pos] = b')';
            pos += 1;
        }
        if let Some(b) = beam {
            pos = write_beam(out, pos, b, SIMSPARK_DECIMALS, false)?;
        }
        out[pos..pos + 5].copy_from_slice(b"(syn)");
        Ok(pos + 5)
    }
}

impl Effector {
    /// `(<name>` at `at`; returns the end.
    #[inline(always)]
    fn write_head(&self, out: &mut [u8], at: usize) -> usize {
        if self.head_len <= self.head.len() {
            out[at..at + 16].copy_from_slice(&self.head);
        } else {
            out[at] = b'(';
            out[at + 1..at + self.head_len].copy_from_slice(&self.name);
        }
        at + self.head_len
    }
}

/// One rcssservermj joint action node, with every check and the general number writer: the
/// path of values the fast one does not take (errors among them).
#[cold]
fn rcssmj_node(out: &mut [u8], at: usize, e: &Effector, t: &PdTarget, id: usize) -> Result<usize, ActionError> {
    for (what, v) in [("the gain kp", t.kp), ("the gain kd", t.kd)] {
        if v < 0.0 {
            return Err(ActionError::BadValue { what, joint: Some(id), value: v, reason: "a gain must be ≥ 0" });
        }
    }
    for (what, v) in [("the target angle", t.q), ("the target velocity", t.dq)] {
        finite(v, what, id)?;
    }
    let mut pos = e.write_head(out, at);
    let fields = [
        ("the target angle", t.q.clamp(e.min, e.max)),
        ("the target velocity", t.dq.clamp(-e.max_speed, e.max_speed)),
        ("the gain kp", t.kp),
        ("the gain kd", t.kd),
        ("the torque", t.tau),
    ];
    for (what, v) in fields {
        pos = num(out, pos, v, RCSSMJ_DECIMALS, true, true, what, Some(id))?;
    }
    out[pos] = b')';
    Ok(pos + 1)
}

/// [`format_number`] with the error told as which value of which joint.
#[allow(clippy::too_many_arguments)]
fn num(out: &mut [u8], at: usize, v: f64, decimals: usize, trim: bool, space: bool, what: &'static str, joint: Option<usize>) -> Result<usize, ActionError> {
    format_number(out, at, v, decimals, trim, space).map_err(|e| ActionError::BadValue {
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

fn write_beam(out: &mut [u8], at: usize, b: Beam, decimals: usize, trim: bool) -> Result<usize, ActionError> {
    out[at..at + 5].copy_from_slice(b"(beam");
    let mut pos = at + 5;
    for (what, v) in [("the beam x", b.x), ("the beam y", b.y), ("the beam angle", b.theta)] {
        pos = num(out, pos, v, decimals, trim, true, what, None)?;
    }
    out[pos] = b')';
    Ok(pos + 1)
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
    use crate::test_rng::Rng;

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
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20_000 {
            let x = rng.next();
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
    fn the_fast_writers_write_what_the_general_one_does() {
        let general = |v: f64, d: usize, trim: bool| {
            let mut out = [0u8; TEXT_MAX];
            let len = format_number(&mut out, 0, v, d, trim, true).unwrap();
            out[..len].to_vec()
        };
        let fast = |f: fn(&mut [u8], usize, f64) -> usize, v: f64| {
            let mut out = [0u8; TEXT_MAX];
            let len = f(&mut out, 0, v);
            out[..len].to_vec()
        };
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let mut values = vec![0.0, -0.0, 0.0004, -0.0004, -0.0005, 0.0005, 9.9995, -9.9995, 99.99951, 998.9996, -998.99951];
        for _ in 0..200_000 {
            let x = rng.next();
            let scale = 10f64.powi((x % 4) as i32);
            values.push((x as f64 / u64::MAX as f64 - 0.5) * 2.0 * scale);
            // Values on and next to the rounding boundaries of both precisions.
            let k = (x >> 20) % 4_000_000;
            let base = (k as f64 - 2_000_000.0) / 2000.0 + 0.00005;
            values.extend([base, f64::from_bits(base.to_bits() + 1), f64::from_bits(base.to_bits() - 1)]);
        }
        for v in values.into_iter().filter(|v| v.abs() < FAST_LIMIT) {
            assert_eq!(fast(mj_fast, v), general(v, 3, true), "{v}");
            assert_eq!(fast(ss_fast, v), general(v, 4, false), "{v}");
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
        let nao = Robot::builtin("nao").unwrap().on(crate::robot::Protocol::Simspark).unwrap();
        let mut enc = ActionEncoder::new(&nao).unwrap();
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
