//! The frame readers of both dialects: SimSpark's `RSG`/`RDS` scene graphs and rcssservermj's
//! `RSMP` list, full scenes (which teach the structure) and diffs (which replace transforms).

use super::*;
use crate::net::perception::Side;
use crate::net::sexp::{self, Scanner, Token};

impl SceneTracker {
    // ---- SimSpark ----

    pub(super) fn read_simspark(&mut self, sc: &mut Scanner<'_>) -> Result<(FrameKind, Option<Building>), SceneError> {
        let mut kind = None;
        let mut built = None;
        let mut any = false;
        loop {
            match sc.next_token()? {
                Token::End => break,
                Token::Open => {}
                _ => return Err(unexpected(sc, "`(` of an environment list or of `(RSG 0 1)` / `(RDS 0 1)`")),
            }
            any = true;
            match sc.next_token()? {
                Token::Open => {
                    // The environment list: `((FieldLength 30)…(play_mode 0))`, its first item
                    // opened already.
                    self.read_pairs(sc, true)?;
                }
                Token::Atom(a @ (b"RSG" | b"RDS")) => {
                    if kind.is_some() {
                        return Err(unexpected(sc, "one scene per frame"));
                    }
                    let full = a == b"RSG";
                    sc.skip_list()?;
                    if sc.next_token()? != Token::Open {
                        return Err(unexpected(sc, "the scene's node list after the scene header"));
                    }
                    let open = sc.last_offset();
                    if full {
                        built = Some(self.full_root(sc, open, "`(nd …)` in the scene")?);
                        kind = Some(FrameKind::Full);
                    } else {
                        self.diff_root(sc, open)?;
                        kind = Some(FrameKind::Diff);
                    }
                }
                _ => return Err(unexpected(sc, "an environment list or a scene header `(RSG 0 1)` / `(RDS 0 1)`")),
            }
        }
        if !any {
            return Err(unexpected(sc, "a monitor frame"));
        }
        Ok((kind.unwrap_or(FrameKind::StateOnly), built))
    }

    // ---- rcssservermj ----

    pub(super) fn read_rcssmj(&mut self, sc: &mut Scanner<'_>) -> Result<(FrameKind, Option<Building>), SceneError> {
        if sc.next_token()? != Token::Open || sc.next_token()? != Token::Open || sc.next_token()? != Token::Atom(b"RSMP") {
            return Err(unexpected(sc, "`((RSMP 1 0)…)`"));
        }
        sc.skip_list()?;
        let mut kind = FrameKind::StateOnly;
        let mut built = None;
        loop {
            match sc.next_token()? {
                Token::Close => break,
                Token::Open => {}
                _ => return Err(unexpected(sc, "a part `((<tag> 1 0) …)`")),
            }
            if sc.next_token()? != Token::Open {
                return Err(unexpected(sc, "a part's header `(<tag> 1 0)`"));
            }
            let tag = match sc.next_token()? {
                Token::Atom(a) => a,
                _ => return Err(unexpected(sc, "a part's tag")),
            };
            sc.skip_list()?;
            match tag {
                b"gt" => {
                    let t = number_token(sc)?;
                    self.staged.sim_time = Some(t);
                    close(sc)?;
                }
                b"sg" => {
                    if kind != FrameKind::StateOnly {
                        return Err(unexpected(sc, "one scene graph per frame"));
                    }
                    let full = match sc.next_token()? {
                        Token::Atom(b"full") => true,
                        Token::Atom(b"diff") => false,
                        _ => return Err(unexpected(sc, "`full` or `diff`")),
                    };
                    let open = sc.offset();
                    if full {
                        built = Some(self.full_root(sc, open, "`(nd …)` in the scene graph")?);
                        kind = FrameKind::Full;
                    } else {
                        // The root's children run to the part's close.
                        self.diff_root(sc, open)?;
                        kind = FrameKind::Diff;
                    }
                }
                b"gs" | b"ge" => {
                    self.read_pairs(sc, false)?;
                }
                _ => sc.skip_list()?,
            }
        }
        if sc.next_token()? != Token::End {
            return Err(unexpected(sc, "the end of the frame after the RSMP list"));
        }
        Ok((kind, built))
    }

    // ---- shared ----

    /// Reads `(key values…)` items up to the close of the list holding them. With `first_open`,
    /// the first item's `(` has been read.
    fn read_pairs(&mut self, sc: &mut Scanner<'_>, mut first_open: bool) -> Result<(), SceneError> {
        loop {
            if !first_open {
                match sc.next_token()? {
                    Token::Open => {}
                    Token::Close => return Ok(()),
                    _ => return Err(unexpected(sc, "`(<key> <value>…)`")),
                }
            }
            first_open = false;
            let key = match sc.next_token()? {
                Token::Atom(a) => a,
                _ => return Err(unexpected(sc, "a key")),
            };
            match key {
                b"time" => self.staged.play_time = Some(number_token(sc)?),
                b"play_mode" => self.staged.play_mode = Some(integer_token(sc)?),
                b"score_left" => self.staged.score_left = Some(integer_token(sc)?),
                b"score_right" => self.staged.score_right = Some(integer_token(sc)?),
                b"team_left" | b"team_right" => {
                    let name = match sc.next_token()? {
                        Token::Atom(a) => String::from_utf8_lossy(a).into_owned(),
                        // An empty name (no team yet) reads as `(team_left)`.
                        Token::Close => {
                            continue;
                        }
                        _ => return Err(unexpected(sc, "a team name")),
                    };
                    let known = if key == b"team_left" { &self.scene.team_left } else { &self.scene.team_right };
                    if known.as_deref() != Some(name.as_str()) {
                        if key == b"team_left" {
                            self.staged.team_left = Some(name);
                        } else {
                            self.staged.team_right = Some(name);
                        }
                    }
                }
                b"play_modes" => {
                    let mut names = Vec::new();
                    loop {
                        match sc.next_token()? {
                            Token::Atom(a) => names.push(String::from_utf8_lossy(a).into_owned()),
                            Token::Close => break,
                            _ => return Err(unexpected(sc, "play-mode names")),
                        }
                    }
                    if names != self.scene.play_modes {
                        self.staged.play_modes = Some(names);
                    }
                    continue;
                }
                _ => {
                    sc.skip_list()?;
                    continue;
                }
            }
            sc.skip_list()?;
        }
    }

    /// A node of a full scene, its `(` read: `nd`, an optional type, attributes and children.
    /// A full scene: the root (opened at `open`), its children, then its close.
    fn full_root(&self, sc: &mut Scanner<'_>, open: usize, what: &'static str) -> Result<Building, SceneError> {
        let mut b = Building::default();
        b.push(NO_PARENT, open)?;
        loop {
            match sc.next_token()? {
                Token::Open => self.full_child(sc, &mut b, 0)?,
                Token::Close => return Ok(b),
                _ => return Err(unexpected(sc, what)),
            }
        }
    }

    fn full_child(&self, sc: &mut Scanner<'_>, b: &mut Building, parent: u32) -> Result<(), SceneError> {
        let open = sc.last_offset();
        if sc.next_token()? != Token::Atom(b"nd") {
            return Err(unexpected(sc, "`nd`"));
        }
        let me = b.push(parent, open)?;
        self.full_body(sc, b, me)
    }

    /// The rest of a node whose `(nd` was read by its parent and which is already pushed.
    fn full_body(&self, sc: &mut Scanner<'_>, b: &mut Building, me: u32) -> Result<(), SceneError> {
        let mut first = true;
        let mut dsc = false;
        loop {
            match sc.next_token()? {
                Token::Close => return Ok(()),
                Token::Atom(t) if first => dsc = t == b"DSC",
                Token::Atom(_) => return Err(unexpected(sc, "`(` or `)` after the node type")),
                Token::Open => self.full_item(sc, b, me, dsc)?,
                Token::End => return Err(unexpected(sc, "`)`")),
            }
            first = false;
        }
    }

    fn full_item(&self, sc: &mut Scanner<'_>, b: &mut Building, me: u32, dsc: bool) -> Result<(), SceneError> {
        let item_open = sc.last_offset();
        match sc.next_token()? {
            Token::Atom(b"nd") => {
                let child = b.push(me, item_open)?;
                self.full_body(sc, b, child)
            }
            Token::Atom(b"SLT") => {
                b.local[me as usize] = read_slt(sc)?;
                Ok(())
            }
            Token::Atom(b"load") => {
                match sc.next_token()? {
                    Token::Atom(path) => {
                        if path == b"models/soccerball.obj" {
                            b.roles[me as usize] = Role::BallMesh;
                        } else if path.starts_with(b"models/naobody") && path.ends_with(b".obj") {
                            // `load` comes before `resetMaterials` in the servers' output.
                            b.roles[me as usize] = Role::NaoBody { unum: None, side: None };
                        }
                        sc.skip_list()?;
                    }
                    Token::Close => {}
                    _ => return Err(unexpected(sc, "a mesh name")),
                }
                Ok(())
            }
            Token::Atom(b"resetMaterials") => {
                let (mut unum, mut side) = (None, None);
                loop {
                    match sc.next_token()? {
                        Token::Atom(b"matLeft") => side = Some(Side::Left),
                        Token::Atom(b"matRight") => side = Some(Side::Right),
                        Token::Atom(m) if m.starts_with(b"matNum") => unum = sexp::integer(&m[6..]),
                        Token::Atom(_) => {}
                        Token::Close => break,
                        _ => return Err(unexpected(sc, "material names")),
                    }
                }
                b.materials(me, unum, side);
                Ok(())
            }
            Token::Atom(b"ball") if dsc => {
                b.roles[me as usize] = Role::BallDsc;
                sc.skip_list()?;
                Ok(())
            }
            Token::Atom(b"agent") if dsc => {
                let team = match sc.next_token()? {
                    Token::Atom(a) => String::from_utf8_lossy(a).into_owned(),
                    _ => return Err(unexpected(sc, "a team name in `(agent <team> <unum>)`")),
                };
                let unum = integer_token(sc)?;
                close(sc)?;
                b.roles[me as usize] = Role::AgentDsc { team, unum };
                Ok(())
            }
            Token::Atom(_) => {
                sc.skip_list()?;
                Ok(())
            }
            _ => Err(unexpected(sc, "an attribute or `(nd …)`")),
        }
    }

    /// Reads a diff against the learnt structure into `pending`. The root's `(` (SimSpark's node
    /// list) or the part's `full|diff` atom (rcssservermj) has been read.
    fn diff_root(&mut self, sc: &mut Scanner<'_>, open: usize) -> Result<(), SceneError> {
        if self.parent.is_empty() {
            return Err(SceneError { offset: open, kind: SceneErrorKind::DiffBeforeFull });
        }
        let nodes = self.parent.len();
        let mut next: usize = 1;
        self.stack.clear();
        self.stack.push(0);
        let mismatch = |sc: &Scanner<'_>, at: usize| SceneError { offset: sc.last_offset(), kind: SceneErrorKind::StructureMismatch { at, nodes } };
        // Inside a node (or the root): items until its close.
        let mut first = false;
        loop {
            match sc.next_token()? {
                Token::Close => {
                    self.stack.pop();
                    if self.stack.is_empty() {
                        break;
                    }
                    first = false;
                }
                Token::Atom(_) if first => first = false,
                Token::Atom(_) => return Err(unexpected(sc, "`(` or `)` in a diff node")),
                Token::Open => {
                    first = false;
                    let top = *self.stack.last().unwrap_or(&0);
                    match sc.next_token()? {
                        Token::Atom(b"nd") => {
                            if next >= nodes || self.parent[next] != top {
                                return Err(mismatch(sc, next));
                            }
                            self.stack.push(next as u32);
                            next += 1;
                            first = true;
                        }
                        Token::Atom(b"SLT") if self.stack.len() > 1 => {
                            let m = read_slt(sc)?;
                            self.pending.push((top, m));
                        }
                        Token::Atom(_) if self.stack.len() > 1 => sc.skip_list()?,
                        _ => return Err(unexpected(sc, "`(nd …)` or an attribute")),
                    }
                }
                Token::End => return Err(unexpected(sc, "`)`")),
            }
        }
        if next != nodes {
            return Err(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::StructureMismatch { at: next, nodes } });
        }
        Ok(())
    }
}

impl Building {
    fn push(&mut self, parent: u32, open: usize) -> Result<u32, SceneError> {
        if self.parent.len() >= MAX_NODES {
            return Err(SceneError { offset: open, kind: SceneErrorKind::TooManyNodes });
        }
        let me = self.parent.len() as u32;
        if parent != NO_PARENT && self.first_child[parent as usize] == NO_PARENT {
            self.first_child[parent as usize] = me;
        }
        self.parent.push(parent);
        self.local.push(IDENTITY);
        self.roles.push(Role::Plain);
        self.first_child.push(NO_PARENT);
        Ok(me)
    }

    fn materials(&mut self, me: u32, unum: Option<u32>, side: Option<Side>) {
        if let Role::NaoBody { unum: u, side: s } = &mut self.roles[me as usize] {
            *u = unum.or(*u);
            *s = side.or(*s);
        }
    }
}

fn unexpected(sc: &Scanner<'_>, what: &'static str) -> SceneError {
    SceneError { offset: sc.last_offset(), kind: SceneErrorKind::Unexpected(what) }
}

fn close(sc: &mut Scanner<'_>) -> Result<(), SceneError> {
    match sc.next_token()? {
        Token::Close => Ok(()),
        _ => Err(unexpected(sc, "`)`")),
    }
}

fn number_token(sc: &mut Scanner<'_>) -> Result<f64, SceneError> {
    match sc.next_token()? {
        Token::Atom(a) => match sexp::number(a) {
            Some(v) if v.abs() <= MAX_COORD => Ok(v),
            _ => Err(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::BadNumber }),
        },
        _ => Err(unexpected(sc, "a number")),
    }
}

fn integer_token(sc: &mut Scanner<'_>) -> Result<u32, SceneError> {
    match sc.next_token()? {
        Token::Atom(a) => sexp::integer(a).ok_or(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::BadNumber }),
        _ => Err(unexpected(sc, "a whole number")),
    }
}

/// The 16 numbers of `(SLT …)` and its close, `SLT` read.
fn read_slt(sc: &mut Scanner<'_>) -> Result<[f64; 16], SceneError> {
    let mut m = [0.0; 16];
    for v in &mut m {
        match sc.next_token()? {
            Token::Atom(a) => match sexp::number(a) {
                Some(x) if x.abs() <= MAX_COORD => *v = x,
                _ => return Err(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::BadNumber }),
            },
            _ => return Err(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::BadTransform }),
        }
    }
    match sc.next_token()? {
        Token::Close => Ok(m),
        _ => Err(SceneError { offset: sc.last_offset(), kind: SceneErrorKind::BadTransform }),
    }
}
