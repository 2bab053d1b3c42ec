//! `mdlc mirror`: a behavior's text rewritten to do, left for right, what it did (the robot's
//! mirror table, as `mirror="true"` runs it, `ir::mirror`). Only the places that change are
//! edited (joint references, the angles of re-signed pairs, joint and sensor reads in
//! expressions), so comments, layout, parameters and entities stay as written. (Parameter
//! declarations are constants, which read nothing.)
//!
//! In the raw convention the target of joint j goes to its mirror m times the pair's sign s. An
//! FCP angle is the raw one times the joint's `fcp_sign`, so there the text of m's angle is j's
//! times `fcp_sign(m)·s·fcp_sign(j)` (+1 for every NAO pair but the head yaw: FCP mirrors by
//! swapping ids). Reads of joints and sensors in expressions are raw in every language and take
//! the mirror's reading times its sign.

use crate::robot::{Joint, Robot};
use crate::syntax::ast::{self, Dialect, Expr, ExprKind, JointRef};

use super::expr::JOINT_PREFIX;

/// Why a text cannot be mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MirrorError {
    /// The robot file gives no `mirror` and `mirror_sign`.
    #[error("robot `{robot}` has no mirror table (`mirror` and `mirror_sign` in its robot file)")]
    NoMirrorTable { robot: String },
    /// The behavior says `mirror="true"`.
    #[error("the behavior already runs mirrored (`mirror=\"true\"`): remove the attribute to run it as the other side")]
    AlreadyMirrored,
    /// A step script's joint id that is not the robot's.
    #[error("robot `{robot}` has no joint {id}")]
    NoJointId { robot: String, id: u32 },
    /// A joint reference (name, alias, entity or id) that is not the robot's.
    #[error("robot `{robot}` has no joint `{name}`")]
    NoJoint { robot: String, name: String },
}

/// One replacement of a stretch of the source.
struct Edit {
    start: usize,
    end: usize,
    text: String,
}

/// The `name` of the root element starting at `at`, its sides swapped (`Left` ↔ `Right`, in
/// any case), when it names one.
fn renamed(src: &str, at: usize) -> Option<Edit> {
    let tag = &src[at..at + src[at..].find('>')?];
    let start = at + tag.find(" name=\"").or_else(|| tag.find("\tname=\""))? + " name=\"".len();
    let end = start + src[start..].find('"')?;
    let name = &src[start..end];
    let swapped: String = swap_sides(name);
    (swapped != name).then_some(Edit { start, end, text: swapped })
}

/// `text` with each `left` and `right` (as `Left`, `left` or `LEFT`) made the other.
fn swap_sides(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    'scan: while !rest.is_empty() {
        for (from, to) in [("Left", "Right"), ("Right", "Left"), ("left", "right"), ("right", "left"), ("LEFT", "RIGHT"), ("RIGHT", "LEFT")] {
            if let Some(after) = rest.strip_prefix(from) {
                out.push_str(to);
                rest = after;
                continue 'scan;
            }
        }
        let c = rest.chars().next().unwrap_or_default();
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// The mirrored text of `src`, parsed as `file`, on `robot`; or why it cannot be mirrored.
pub fn mirror_text(src: &str, file: &ast::File, robot: &Robot) -> Result<String, MirrorError> {
    if !robot.mirror_table {
        return Err(MirrorError::NoMirrorTable { robot: robot.name.clone() });
    }
    if file.mirror().is_some_and(|f| f.on) {
        return Err(MirrorError::AlreadyMirrored);
    }
    let mx = Rewrite { src, robot };
    let mut edits = Vec::new();
    match file {
        ast::File::Step(s) => {
            for seq in &s.sequences {
                match seq {
                    ast::Sequence::Wait { cycles, .. } => edits.extend(mx.reads(cycles)),
                    ast::Sequence::Moves { moves, gain, substeps, .. } => {
                        for m in moves {
                            let (mirror, sign) = mx.joint_by_id(m.joint)?;
                            let id_text = &src[m.joint_span.start..m.joint_span.end];
                            // `j8` (or `J8`): keep the letter, change the number.
                            let prefix: String = id_text.chars().take_while(|c| !c.is_ascii_digit()).collect();
                            edits.push(Edit { start: m.joint_span.start, end: m.joint_span.end, text: format!("{prefix}{}", mirror.id) });
                            edits.push(mx.value(&m.angle, sign));
                            edits.extend(mx.reads(&m.tolerance));
                            if let Some((a, t)) = &m.second {
                                edits.push(mx.value(a, sign));
                                edits.extend(mx.reads(t));
                            }
                        }
                        for e in gain.iter().chain(substeps) {
                            edits.extend(mx.reads(e));
                        }
                    }
                }
            }
        }
        ast::File::Slot(b) => {
            for slot in &b.slots {
                edits.extend(slot.delta.iter().flat_map(|e| mx.reads(e)));
                for m in &slot.moves {
                    let (j, mirror, sign) = mx.joint_ref(&m.joint, b.dialect)?;
                    edits.push(mx.reference(&m.joint, j, mirror, b.dialect));
                    let shown = |x: &Joint| if b.dialect == Dialect::Fcp { x.fcp_sign } else { 1.0 };
                    if let Some(a) = &m.angle {
                        edits.push(mx.value(a, shown(mirror) * sign * shown(j)));
                    }
                    for e in [&m.phasei, &m.phasef, &m.kp, &m.ki, &m.kd].into_iter().flatten() {
                        edits.extend(mx.reads(e));
                    }
                }
            }
        }
        ast::File::Fourier(b) => {
            for d in &b.deltas {
                edits.extend(mx.reads(d));
            }
            for fj in &b.joints {
                let (j, mirror, sign) = mx.joint_ref(&fj.joint, Dialect::Seed)?;
                edits.push(mx.reference(&fj.joint, j, mirror, Dialect::Seed));
                for e in [&fj.kp, &fj.ki, &fj.kd].into_iter().flatten() {
                    edits.extend(mx.reads(e));
                }
                for s in &fj.sines {
                    for e in [&s.amplitude, &s.offset].into_iter().flatten() {
                        edits.push(mx.value(e, sign));
                    }
                    for e in [&s.period, &s.phase].into_iter().flatten() {
                        edits.extend(mx.reads(e));
                    }
                }
            }
        }
        ast::File::Odw(b) => {
            for w in &b.walks {
                for e in [&w.ar, &w.ay].into_iter().flatten() {
                    edits.push(mx.value(e, -1.0));
                }
                for e in [&w.ap, &w.psi, &w.vshort, &w.oshort, &w.vload, &w.vswing, &w.oswing, &w.phase, &w.kp, &w.ki, &w.kd].into_iter().flatten() {
                    edits.extend(mx.reads(e));
                }
                // The other leg leads: the left by default, so `lead="right"` is written for the
                // mirror and taken out again (with the blank before it) to mirror back.
                match &w.lead {
                    Some((lead, span)) if lead == "right" => {
                        let attr = src[..span.start].rfind("lead").unwrap_or(span.start);
                        let start = src[..attr].trim_end().len();
                        edits.push(Edit { start, end: span.end + 1, text: String::new() });
                    }
                    Some((_, span)) => edits.push(Edit { start: span.start, end: span.end, text: "right".to_string() }),
                    None => edits.push(Edit { start: w.name_span.end, end: w.name_span.end, text: " lead=\"right\"".to_string() }),
                }
            }
        }
    }
    // The behavior's own name says its side too: `KickRight` mirrored is `KickLeft`.
    let root = match file {
        ast::File::Slot(b) => Some(b.span.start),
        ast::File::Fourier(b) => Some(b.span.start),
        ast::File::Odw(b) => Some(b.span.start),
        ast::File::Step(_) => None,
    };
    edits.extend(root.and_then(|at| renamed(src, at)));
    // Edits never overlap (each is one attribute value, one joint token, or one read outside
    // the values that are rewritten whole); apply them from the end.
    edits.sort_by_key(|e| std::cmp::Reverse(e.start));
    let mut out = src.to_string();
    for e in edits {
        out.replace_range(e.start..e.end, &e.text);
    }
    Ok(out)
}

struct Rewrite<'a> {
    src: &'a str,
    robot: &'a Robot,
}

impl<'a> Rewrite<'a> {
    fn joint_by_id(&self, id: u32) -> Result<(&'a Joint, f64), MirrorError> {
        let j = self.robot.joint(id).ok_or_else(|| MirrorError::NoJointId { robot: self.robot.name.clone(), id })?;
        Ok((&self.robot.joints[j.mirror as usize], j.mirror_sign))
    }

    /// The joint a reference names, as `lower` resolves it, its mirror and the pair's sign.
    fn joint_ref(&self, r: &JointRef, dialect: Dialect) -> Result<(&'a Joint, &'a Joint, f64), MirrorError> {
        let j = super::resolve_joint(self.robot, r, dialect).map_err(|_| MirrorError::NoJoint { robot: self.robot.name.clone(), name: r.text.clone() })?;
        Ok((j, &self.robot.joints[j.mirror as usize], j.mirror_sign))
    }

    /// The reference to `mirror` written as `r` names `j`: an entity, a name or alias of the
    /// same kind, or an id of the same numbering.
    fn reference(&self, r: &JointRef, j: &Joint, mirror: &Joint, dialect: Dialect) -> Edit {
        let name_like = |text: &str| -> String {
            if text.eq_ignore_ascii_case(&j.name) {
                return mirror.name.clone();
            }
            // The same alias slot (perceptor, FCP name, …) on the other side, if it has one.
            j.aliases.iter().position(|a| a.eq_ignore_ascii_case(text)).and_then(|k| mirror.aliases.get(k)).cloned().unwrap_or_else(|| mirror.name.clone())
        };
        let text = match (&r.entity, r.text.parse::<u32>()) {
            (Some(e), _) => format!("&{};", name_like(e)),
            (None, Ok(_)) => match dialect {
                Dialect::Seed => mirror.id.to_string(),
                Dialect::Fcp => mirror.fcp_id.unwrap_or(mirror.id).to_string(),
            },
            (None, Err(_)) => name_like(&r.text),
        };
        Edit { start: r.span.start, end: r.span.end, text }
    }

    /// The whole of `e` rewritten: its reads mirrored, and the value times `sign`.
    fn value(&self, e: &Expr, sign: f64) -> Edit {
        let inner = self.text_of(e);
        let text = if sign > 0.0 {
            inner
        } else if let ExprKind::Number(v) = e.kind {
            if v == 0.0 {
                return Edit { start: e.span.start, end: e.span.end, text: inner };
            }
            // A literal negated as a literal: `60` ↔ `-60`.
            match inner.strip_prefix('-') {
                Some(rest) => rest.to_string(),
                None => format!("-{inner}"),
            }
        } else if let ExprKind::Neg(a) = &e.kind {
            // `-(x)` ↔ `x`: the operand is the whole value now, so it needs no parentheses.
            unparenthesized(&self.text_of(a)).to_string()
        } else if matches!(e.kind, ExprKind::NamedParam(_) | ExprKind::PosParam(_) | ExprKind::Pi | ExprKind::Var(_) | ExprKind::Call { .. } | ExprKind::Abs(_))
        {
            // An atom takes the minus without parentheses: `$A1` ↔ `-$A1`.
            format!("-{inner}")
        } else {
            format!("-({inner})")
        };
        Edit { start: e.span.start, end: e.span.end, text }
    }

    /// Edits for the joint and sensor reads inside `e` (its other text stays).
    fn reads(&self, e: &Expr) -> Vec<Edit> {
        let mut out = Vec::new();
        self.collect(e, &mut out);
        out
    }

    fn collect(&self, e: &Expr, out: &mut Vec<Edit>) {
        match &e.kind {
            ExprKind::Var(name) => {
                if let Some(text) = self.read(name) {
                    out.push(Edit { start: e.span.start, end: e.span.end, text });
                }
            }
            ExprKind::Neg(a) | ExprKind::Abs(a) => self.collect(a, out),
            ExprKind::Binary(_, a, b) => {
                self.collect(a, out);
                self.collect(b, out);
            }
            ExprKind::Call { args, .. } => args.iter().for_each(|a| self.collect(a, out)),
            ExprKind::Number(_) | ExprKind::Pi | ExprKind::PosParam(_) | ExprKind::NamedParam(_) => {}
        }
    }

    /// The mirrored reading of a variable, if it reads a joint or a sensor.
    fn read(&self, name: &str) -> Option<String> {
        let (text, sign) = if let Some(s) = self.robot.sensors.iter().find(|s| s.name == name) {
            (self.robot.sensors[s.mirror as usize].name.clone(), s.mirror_sign)
        } else {
            let j = self.robot.joint_by_name(name.strip_prefix(JOINT_PREFIX)?)?;
            (format!("{JOINT_PREFIX}{}", self.robot.joints[j.mirror as usize].name), j.mirror_sign)
        };
        Some(if sign < 0.0 { format!("(-{text})") } else { text })
    }

    /// `e`'s text with its reads mirrored.
    fn text_of(&self, e: &Expr) -> String {
        let mut edits = self.reads(e);
        edits.sort_by_key(|x| std::cmp::Reverse(x.start));
        let mut text = self.src[e.span.start..e.span.end].to_string();
        for x in edits {
            text.replace_range(x.start - e.span.start..x.end - e.span.start, &x.text);
        }
        text
    }
}

/// `text` without one pair of parentheses around the whole of it, if it has them.
fn unparenthesized(text: &str) -> &str {
    let t = text.trim();
    let Some(inner) = t.strip_prefix('(').and_then(|r| r.strip_suffix(')')) else { return text };
    // The first `(` must close at the very end: `(a) + (b)` keeps its parentheses.
    let mut depth = 0usize;
    for c in inner.chars() {
        match c {
            '(' => depth += 1,
            ')' if depth == 0 => return text,
            ')' => depth -= 1,
            _ => {}
        }
    }
    inner
}
