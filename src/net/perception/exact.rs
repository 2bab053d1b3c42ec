//! The one-pass reader of [`PerceptionParser::parse`](super::PerceptionParser::parse): the
//! layout the servers print, read a word at a time.

use super::super::sexp;
use super::*;

/// Reads `msg` into `out` if it is in the servers' exact layout (`None` at the first byte that
/// is not).
pub(super) fn read(p: &PerceptionParser, msg: &[u8], out: &mut Perception) -> Option<()> {
    Exact { src: msg, pos: 0, p }.message(out)
}

/// The one-pass reader of [`PerceptionParser::parse`]: each step checks fixed bytes or reads one
/// token a word at a time, and gives `None` where the bytes differ from the layout the servers
/// print (one space or none where rcssservermj and SimSpark differ, parts back to back, known
/// joints, no duplicates). It accepts nothing that
/// [`general::Reader`](super::general) refuses and stores exactly what [`general::Reader`](super::general) would.
struct Exact<'a, 'p> {
    src: &'a [u8],
    pos: usize,
    p: &'p PerceptionParser,
}

impl<'a> Exact<'a, '_> {
    #[inline(always)]
    fn word(&self) -> u64 {
        sexp::word_at(self.src, self.pos)
    }

    /// Exactly the bytes `l` (at most 8, none of them 0).
    #[inline(always)]
    fn lit(&mut self, l: &[u8]) -> Option<()> {
        let mut want = 0u64;
        for (i, &b) in l.iter().enumerate().take(8) {
            want |= u64::from(b) << (8 * i);
        }
        // Bytes past the end read as 0, which no literal holds.
        (l.len() <= 8 && self.word() & sexp::below(l.len() as u32) == want).then(|| self.pos += l.len())
    }

    /// One space, if there is one.
    #[inline(always)]
    fn space(&mut self) {
        if self.src.get(self.pos) == Some(&b' ') {
            self.pos += 1;
        }
    }

    /// An atom ended by the byte `end` (a space or `)`), and that byte.
    #[inline(always)]
    fn atom_then(&mut self, end: u8) -> Option<&'a [u8]> {
        let atom = atom_ended(self.src, self.pos, end)?;
        self.pos += atom.len() + 1;
        Some(atom)
    }

    /// A number followed by exactly the byte `end`, which is consumed.
    #[inline(always)]
    fn num(&mut self, end: u8) -> Option<f64> {
        let (v, n) = match sexp::short_decimal(self.word(), end) {
            Some(read) => read,
            None => long_number(self.src, self.pos, end)?,
        };
        self.pos += n + 1;
        Some(v)
    }

    /// `[ ](<tag> x y ..)` with `N` numbers.
    #[inline(always)]
    fn vector<const N: usize>(&mut self, tag: &[u8]) -> Option<[f64; N]> {
        self.space();
        self.lit(b"(")?;
        self.lit(tag)?;
        self.lit(b" ")?;
        let mut v = [0.0; N];
        for (i, x) in v.iter_mut().enumerate() {
            *x = self.num(if i + 1 == N { b')' } else { b' ' })?;
        }
        Some(v)
    }

    /// ` (n <name>)`, then `[ ](<tag> x y ..)` with `N` numbers.
    #[inline(always)]
    fn named<const N: usize>(&mut self, tag: &[u8]) -> Option<(&'a [u8], [f64; N])> {
        self.lit(b" (n ")?;
        let name = self.atom_then(b')')?;
        let v = self.vector::<N>(tag)?;
        Some((name, v))
    }

    /// [`Exact::named`] and the `)` closing the part.
    #[inline(always)]
    fn sensor<const N: usize>(&mut self, tag: &[u8]) -> Option<[f64; N]> {
        let (_, v) = self.named::<N>(tag)?;
        self.lit(b")")?;
        Some(v)
    }

    // Inlined into `parse`, so that the cursor lives in registers.
    #[inline(always)]
    fn message(&mut self, out: &mut Perception) -> Option<()> {
        while self.pos < self.src.len() {
            let w = self.word();
            if w & 0x00ff_ffff_ffff_ffff == u64::from_le_bytes(*b"(HJ (n \0") {
                self.pos += 7;
                self.hinge(out)?;
                continue;
            }
            // `(` and a head (the first 7 bytes of it: every known head is shorter).
            let head = w >> 8;
            let len = sexp::non_atom_bytes(head).trailing_zeros() / 8;
            if w as u8 != b'(' || len == 0 {
                return None;
            }
            let start = self.pos;
            self.pos += 1 + len as usize;
            match sexp::key_of_word(head, len) {
                TIME => {
                    self.lit(b" (now ")?;
                    out.time = Some(self.num(b')')?);
                    self.lit(b")")?;
                }
                GS => self.game_state(out)?,
                GYR => out.gyro = out.gyro.or(Some(self.sensor::<3>(b"rt")?)),
                ACC => out.acc = out.acc.or(Some(self.sensor::<3>(b"a")?)),
                POS => out.pos = out.pos.or(Some(self.sensor::<3>(b"p")?)),
                QUAT => out.quat = out.quat.or(Some(self.sensor::<4>(b"q")?)),
                FRP => self.frp(out)?,
                TCH => self.touch(out)?,
                // Not in the exact layout (`HJ`), or an error to report.
                HJ | ERROR => return None,
                _ => self.pos = sexp::list_end(self.src, start)?,
            }
        }
        Some(())
    }

    /// After `(HJ (n `: `<name>)(ax <deg>)(vx <deg/s>))` (rcssservermj) or `<name>) (ax <deg>))`
    /// (SimSpark), the name one of the robot's perceptors.
    #[inline(always)]
    fn hinge(&mut self, out: &mut Perception) -> Option<()> {
        let w = self.word();
        let len = sexp::first_equal(w, b')').trailing_zeros() / 8;
        // Only atoms are in the table, so a name found is an atom.
        let id = self.p.table.get_short(sexp::key_of_word(w, len))?;
        self.pos += len as usize + 1;
        self.space();
        self.lit(b"(ax ")?;
        let angle = self.num(b')')?;
        let velocity = if self.lit(b")").is_some() {
            None
        } else {
            self.lit(b"(vx ")?;
            let v = self.num(b')')?;
            self.lit(b")")?;
            Some(v)
        };
        out.joints.get_mut(id)?.set_once(angle, velocity).then_some(())
    }

    /// After `(GS`: sub-nodes `(<tag> <atom>)` of known tags, one space or none between them.
    #[inline(always)]
    fn game_state(&mut self, out: &mut Perception) -> Option<()> {
        loop {
            self.space();
            if self.lit(b")").is_some() {
                return Some(());
            }
            self.lit(b"(")?;
            let tag = self.atom_then(b' ')?;
            let value = self.atom_then(b')')?;
            match tag {
                b"t" => out.game_time = Some(sexp::number(value)?),
                b"pm" => out.play_mode = Some(PlayMode::from_name(value)),
                b"sl" => out.score_left = Some(sexp::integer(value)?),
                b"sr" => out.score_right = Some(sexp::integer(value)?),
                b"unum" => out.unum = Some(sexp::integer(value)?),
                b"team" => {
                    out.side = Some(match value {
                        b"left" => Side::Left,
                        b"right" => Side::Right,
                        _ => return None,
                    })
                }
                b"tl" | b"tr" => {
                    if !self.p.team.is_empty() && value == &*self.p.team {
                        out.side = Some(if tag == b"tl" { Side::Left } else { Side::Right });
                    }
                }
                _ => return None,
            }
        }
    }

    /// After `(FRP`: ` (n <foot>) (c x y z) (f x y z))`.
    #[inline(always)]
    fn frp(&mut self, out: &mut Perception) -> Option<()> {
        let (name, c) = self.named::<3>(b"c")?;
        let f = self.vector::<3>(b"f")?;
        self.lit(b")")?;
        out.frp.set_once(name, Frp { c, f }).then_some(())
    }

    /// After `(TCH`: ` n <name> val <newtons>)`.
    #[inline(always)]
    fn touch(&mut self, out: &mut Perception) -> Option<()> {
        self.lit(b" n ")?;
        let name = self.atom_then(b' ')?;
        self.lit(b"val ")?;
        let val = self.num(b')')?;
        out.touch.set_once(name, val).then_some(())
    }
}

/// The atom at `start` if the byte `end` ends it, read a word at a time.
#[inline(always)]
fn atom_ended(src: &[u8], start: usize, end: u8) -> Option<&[u8]> {
    let mut p = start;
    loop {
        let w = sexp::word_at(src, p);
        let close = sexp::first_equal(w, end);
        let bad = sexp::non_atom_bytes(w);
        if close != 0 {
            let len = close.trailing_zeros() / 8;
            if bad & sexp::below(len) != 0 {
                return None;
            }
            p += len as usize;
            break;
        }
        // The end of the input reads as 0 bytes, which are never atom bytes.
        if bad != 0 {
            return None;
        }
        p += 8;
    }
    if p == start {
        return None;
    }
    src.get(start..p)
}

/// A number of more than 7 bytes (`10000.00`) or with an exponent at `at`, ended by the byte `end`:
/// its value and length.
#[inline(never)]
fn long_number(src: &[u8], at: usize, end: u8) -> Option<(f64, usize)> {
    let atom = atom_ended(src, at, end)?;
    Some((sexp::number(atom)?, atom.len()))
}
