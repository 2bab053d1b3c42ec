//! The token-by-token reader of
//! [`PerceptionParser::parse_general`](super::PerceptionParser::parse_general): any layout, and
//! every error said with its place.

use super::super::sexp::{Scanner, Token};
use super::*;

/// Reads `msg` into `out`, or says what is wrong and where.
pub(super) fn read(p: &PerceptionParser, msg: &[u8], out: &mut Perception) -> Result<(), PerceptionError> {
    Reader { s: Scanner::new(msg), p }.message(out)
}

/// The token-by-token reader of [`PerceptionParser::parse_general`].
struct Reader<'a, 'p> {
    s: Scanner<'a>,
    p: &'p PerceptionParser,
}

type R<T> = Result<T, PerceptionError>;

impl<'a> Reader<'a, '_> {
    fn at(&self, kind: PerceptionErrorKind) -> PerceptionError {
        PerceptionError { offset: self.s.last_offset(), kind }
    }

    fn expected(&self, what: &'static str) -> PerceptionError {
        self.at(PerceptionErrorKind::Expected(what))
    }

    fn atom(&mut self, what: &'static str) -> R<&'a [u8]> {
        match self.s.next_token()? {
            Token::Atom(a) => Ok(a),
            _ => Err(self.expected(what)),
        }
    }

    fn close(&mut self, what: &'static str) -> R<()> {
        match self.s.next_token()? {
            Token::Close => Ok(()),
            _ => Err(self.expected(what)),
        }
    }

    /// After a part's head: `true` at the `(` of a sub-node, `false` at the part's `)`.
    fn sub_node(&mut self, what: &'static str) -> R<bool> {
        match self.s.next_token()? {
            Token::Open => Ok(true),
            Token::Close => Ok(false),
            _ => Err(self.expected(what)),
        }
    }

    fn number(&mut self, what: &'static str) -> R<f64> {
        let a = self.atom(what)?;
        sexp::number(a).ok_or_else(|| self.at(PerceptionErrorKind::BadNumber(what)))
    }

    fn integer(&mut self, what: &'static str) -> R<u32> {
        let a = self.atom(what)?;
        sexp::integer(a).ok_or_else(|| self.at(PerceptionErrorKind::BadNumber(what)))
    }

    /// `N` numbers then the `)` of their sub-node.
    fn numbers<const N: usize>(&mut self, what: &'static str) -> R<[f64; N]> {
        let mut v = [0.0; N];
        for x in &mut v {
            *x = self.number(what)?;
        }
        self.close(what)?;
        Ok(v)
    }

    fn message(&mut self, out: &mut Perception) -> R<()> {
        loop {
            match self.s.next_token()? {
                Token::End => return Ok(()),
                Token::Open => {}
                _ => return Err(self.expected("`(` starting a perceptor")),
            }
            match key(self.atom("a perceptor name after `(`")?) {
                HJ => self.hinge(out)?,
                TIME => self.time(out)?,
                GS => self.game_state(out)?,
                GYR => {
                    let v = self.named_vector::<3>(b"rt", "`(rt x y z)` in `GYR`")?;
                    out.gyro = out.gyro.or(Some(v));
                }
                ACC => {
                    let v = self.named_vector::<3>(b"a", "`(a x y z)` in `ACC`")?;
                    out.acc = out.acc.or(Some(v));
                }
                POS => {
                    let v = self.named_vector::<3>(b"p", "`(p x y z)` in `pos`")?;
                    out.pos = out.pos.or(Some(v));
                }
                QUAT => {
                    let v = self.named_vector::<4>(b"q", "`(q w x y z)` in `quat`")?;
                    out.quat = out.quat.or(Some(v));
                }
                FRP => self.frp(out)?,
                TCH => self.touch(out)?,
                ERROR => return Err(self.at(PerceptionErrorKind::ServerError)),
                _ => self.s.skip_list()?,
            }
        }
    }

    fn hinge(&mut self, out: &mut Perception) -> R<()> {
        let start = self.s.last_offset();
        let (mut name, mut angle, mut velocity) = (None, None, None);
        while self.sub_node("a sub-node `(n ..)`, `(ax ..)` or `(vx ..)` in `HJ`")? {
            match self.atom("a sub-node name in `HJ`")? {
                b"n" => {
                    name = Some(self.atom("a perceptor name in `(n ..)` of `HJ`")?);
                    self.close("`)` after the name in `HJ`")?;
                }
                b"ax" => angle = Some(self.numbers::<1>("the angle `ax` of `HJ`")?[0]),
                b"vx" => velocity = Some(self.numbers::<1>("the velocity `vx` of `HJ`")?[0]),
                _ => self.s.skip_list()?,
            }
        }
        let err = |kind| PerceptionError { offset: start, kind };
        let name = name.ok_or(err(PerceptionErrorKind::Expected("`(n <name>)` in `HJ`")))?;
        let angle = angle.ok_or(err(PerceptionErrorKind::Expected("`(ax <degrees>)` in `HJ`")))?;
        match self.p.table.get(name) {
            Some(id) => {
                if !out.joints[id].set_once(angle, velocity) {
                    return Err(err(PerceptionErrorKind::Duplicate("this joint's `HJ`")));
                }
            }
            None => out.unknown_joints = out.unknown_joints.saturating_add(1),
        }
        Ok(())
    }

    fn time(&mut self, out: &mut Perception) -> R<()> {
        while self.sub_node("a sub-node `(now ..)` in `time`")? {
            match self.atom("a sub-node name in `time`")? {
                b"now" => out.time = Some(self.numbers::<1>("the time `now`")?[0]),
                _ => self.s.skip_list()?,
            }
        }
        Ok(())
    }

    fn game_state(&mut self, out: &mut Perception) -> R<()> {
        while self.sub_node("a sub-node in `GS`")? {
            match self.atom("a sub-node name in `GS`")? {
                b"t" => out.game_time = Some(self.numbers::<1>("the game time `t` of `GS`")?[0]),
                b"pm" => {
                    out.play_mode = Some(PlayMode::from_name(self.atom("a play mode name in `(pm ..)`")?));
                    self.close("`)` after the play mode")?;
                }
                b"sl" => {
                    out.score_left = Some(self.integer("the score `sl` of `GS`")?);
                    self.close("`)` after the score")?;
                }
                b"sr" => {
                    out.score_right = Some(self.integer("the score `sr` of `GS`")?);
                    self.close("`)` after the score")?;
                }
                b"unum" => {
                    out.unum = Some(self.integer("the uniform number `unum` of `GS`")?);
                    self.close("`)` after the uniform number")?;
                }
                b"team" => {
                    out.side = Some(match self.atom("`left` or `right` in `(team ..)`")? {
                        b"left" => Side::Left,
                        b"right" => Side::Right,
                        _ => return Err(self.expected("`left` or `right` in `(team ..)`")),
                    });
                    self.close("`)` after the side")?;
                }
                tag @ (b"tl" | b"tr") => {
                    let name = self.atom("a team name")?;
                    if !self.p.team.is_empty() && name == &*self.p.team {
                        out.side = Some(if tag == b"tl" { Side::Left } else { Side::Right });
                    }
                    self.close("`)` after the team name")?;
                }
                _ => self.s.skip_list()?,
            }
        }
        Ok(())
    }

    /// `(<head> (n <name>) (<tag> x y z ..))` with exactly `N` numbers; other sub-nodes skipped.
    fn named_vector<const N: usize>(&mut self, tag: &[u8], what: &'static str) -> R<[f64; N]> {
        let start = self.s.last_offset();
        let mut v = None;
        while self.sub_node(what)? {
            let t = self.atom(what)?;
            if t == tag {
                v = Some(self.numbers::<N>(what)?);
            } else {
                self.s.skip_list()?;
            }
        }
        v.ok_or(PerceptionError { offset: start, kind: PerceptionErrorKind::Expected(what) })
    }

    fn frp(&mut self, out: &mut Perception) -> R<()> {
        let start = self.s.last_offset();
        let (mut name, mut c, mut f) = (None, None, None);
        while self.sub_node("a sub-node `(n ..)`, `(c ..)` or `(f ..)` in `FRP`")? {
            match self.atom("a sub-node name in `FRP`")? {
                b"n" => {
                    name = Some(self.atom("a foot name in `(n ..)` of `FRP`")?);
                    self.close("`)` after the foot name in `FRP`")?;
                }
                b"c" => c = Some(self.numbers::<3>("the centre of pressure `(c x y z)` of `FRP`")?),
                b"f" => f = Some(self.numbers::<3>("the force `(f x y z)` of `FRP`")?),
                _ => self.s.skip_list()?,
            }
        }
        let err = |what| PerceptionError { offset: start, kind: PerceptionErrorKind::Expected(what) };
        let name = name.ok_or(err("`(n <foot>)` in `FRP`"))?;
        let c = c.ok_or(err("`(c x y z)` in `FRP`"))?;
        let f = f.ok_or(err("`(f x y z)` in `FRP`"))?;
        if !out.frp.set_once(name, Frp { c, f }) {
            return Err(PerceptionError { offset: start, kind: PerceptionErrorKind::Duplicate("this foot's `FRP`") });
        }
        Ok(())
    }

    /// The flat `(TCH n <name> val <newtons>)`.
    fn touch(&mut self, out: &mut Perception) -> R<()> {
        let start = self.s.last_offset();
        let (mut name, mut val) = (None, None);
        loop {
            match self.s.next_token()? {
                Token::Close => break,
                Token::Atom(b"n") => name = Some(self.atom("a sensor name after `n` in `TCH`")?),
                Token::Atom(b"val") => val = Some(self.number("the force after `val` in `TCH`")?),
                Token::Atom(_) => return Err(self.expected("`n` or `val` in `TCH`")),
                Token::Open => self.s.skip_list()?,
                Token::End => return Err(self.expected("`)` closing `TCH`")),
            }
        }
        let err = |what| PerceptionError { offset: start, kind: PerceptionErrorKind::Expected(what) };
        let name = name.ok_or(err("`n <name>` in `TCH`"))?;
        let val = val.ok_or(err("`val <newtons>` in `TCH`"))?;
        if !out.touch.set_once(name, val) {
            return Err(PerceptionError { offset: start, kind: PerceptionErrorKind::Duplicate("this touch sensor's `TCH`") });
        }
        Ok(())
    }
}
