//! What is at a place of a file: the syntax tree's joints, parameters, variables and calls, each
//! with its span, found by walking the tree `mdlc check` made.

use crate::span::Span;
use crate::syntax::ast::{Expr, ExprKind, File, JointRef, ParamDecl};

/// A name in a behavior that means something.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// A joint by name or entity (`&LKnee;`, `LKnee`), or by id (a step script's `j7`).
    Joint { name: Option<String>, id: Option<u32>, entity: bool },
    /// `$name`, used or declared.
    Param(String),
    /// A variable of an expression: `t`, a sensor (`gyro.x`) or `joint.<name>`.
    Var(String),
    /// A function of an expression (`sin`).
    Function(String),
}

/// Every named thing of `file` with its span, in no particular order.
pub fn items(file: &File) -> Vec<(Span, Item)> {
    let mut out = Vec::new();
    let mut exprs: Vec<&Expr> = Vec::new();
    match file {
        File::Step(s) => {
            for seq in &s.sequences {
                match seq {
                    crate::syntax::ast::Sequence::Wait { cycles, .. } => exprs.push(cycles),
                    crate::syntax::ast::Sequence::Moves { moves, gain, substeps, .. } => {
                        for m in moves {
                            out.push((m.joint_span, Item::Joint { name: None, id: Some(m.joint), entity: false }));
                            exprs.extend([&m.angle, &m.tolerance]);
                            if let Some((a, t)) = &m.second {
                                exprs.extend([a, t]);
                            }
                        }
                        exprs.extend(gain.iter().chain(substeps));
                    }
                }
            }
        }
        File::Slot(b) => {
            params(&b.params, &mut out, &mut exprs);
            for slot in &b.slots {
                exprs.extend(&slot.delta);
                for m in &slot.moves {
                    out.push(named_joint(&m.joint));
                    exprs.extend(m.angle.iter().chain(&m.phasei).chain(&m.phasef).chain(&m.kp).chain(&m.ki).chain(&m.kd));
                }
            }
        }
        File::Fourier(b) => {
            params(&b.params, &mut out, &mut exprs);
            exprs.extend(&b.deltas);
            for fj in &b.joints {
                out.push(named_joint(&fj.joint));
                exprs.extend(fj.kp.iter().chain(&fj.ki).chain(&fj.kd));
                for s in &fj.sines {
                    exprs.extend(s.amplitude.iter().chain(&s.period).chain(&s.phase).chain(&s.offset));
                }
            }
        }
        File::Odw(b) => {
            params(&b.params, &mut out, &mut exprs);
            for w in &b.walks {
                let all = [&w.ar, &w.ap, &w.ay, &w.psi, &w.vshort, &w.oshort, &w.vload, &w.vswing, &w.oswing, &w.phase, &w.kp, &w.ki, &w.kd];
                exprs.extend(all.into_iter().flatten());
            }
        }
    }
    // Expressions are at most 256 nodes deep (the parser's bound): an explicit stack.
    while let Some(e) = exprs.pop() {
        match &e.kind {
            ExprKind::Var(name) => out.push((e.span, Item::Var(name.clone()))),
            ExprKind::NamedParam(name) => out.push((e.span, Item::Param(name.clone()))),
            ExprKind::Call { name, name_span, args } => {
                out.push((*name_span, Item::Function(name.clone())));
                exprs.extend(args);
            }
            ExprKind::Neg(a) | ExprKind::Abs(a) => exprs.push(a),
            ExprKind::Binary(_, a, b) => exprs.extend([a.as_ref(), b.as_ref()]),
            ExprKind::Number(_) | ExprKind::Pi | ExprKind::PosParam(_) => {}
        }
    }
    out
}

/// A joint an XML attribute names, by entity (`&LKnee;`) or by its text.
fn named_joint(j: &JointRef) -> (Span, Item) {
    (j.span, Item::Joint { name: Some(j.entity.clone().unwrap_or_else(|| j.text.clone())), id: None, entity: j.entity.is_some() })
}

/// The declared parameters' names, and their values' expressions.
fn params<'a>(ps: &'a [ParamDecl], out: &mut Vec<(Span, Item)>, exprs: &mut Vec<&'a Expr>) {
    for p in ps {
        out.push((p.name_span, Item::Param(p.name.clone())));
        exprs.extend(p.value.iter().chain(&p.min).chain(&p.max));
    }
}

/// The item whose span holds `offset` (the innermost: the shortest span).
pub fn at(file: &File, offset: usize) -> Option<(Span, Item)> {
    items(file).into_iter().filter(|(s, _)| s.start <= offset && offset <= s.end).min_by_key(|(s, _)| s.end - s.start)
}

/// Where `$name` is declared (`<param name="...">`), if it is.
pub fn param_decl(file: &File, name: &str) -> Option<Span> {
    let params = match file {
        File::Step(_) => return None,
        File::Slot(b) => &b.params,
        File::Fourier(b) => &b.params,
        File::Odw(b) => &b.params,
    };
    params.iter().find(|p| p.name == name).map(|p| p.name_span)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(src: &str) -> File {
        crate::syntax::parse_file(src, None, None).0.expect("it parses")
    }

    #[test]
    fn the_item_at_a_place_is_the_innermost_name_there() {
        let src = r#"<behavior name="k" type="slot"><param name="a" value="1"/><slot name="s" delta="500"><move id="&LKnee;" angle="$a * sin(gyro.x)"/></slot></behavior>"#;
        let f = file(src);
        let at_text = |needle: &str| at(&f, src.find(needle).expect(needle) + 1).map(|(_, i)| i);
        assert_eq!(at_text("&LKnee;"), Some(Item::Joint { name: Some("LKnee".into()), id: None, entity: true }));
        assert_eq!(at_text("$a"), Some(Item::Param("a".into())));
        assert_eq!(at_text("sin("), Some(Item::Function("sin".into())));
        assert_eq!(at_text("gyro.x"), Some(Item::Var("gyro.x".into())));
        assert_eq!(at_text("\"a\""), Some(Item::Param("a".into())));
        assert_eq!(at(&f, 0), None);
        let decl = param_decl(&f, "a").expect("declared");
        assert_eq!(&src[decl.start..decl.end], "a");
        // A step script's joint is its `j<id>`.
        let step = file("j7 30 2\n");
        assert_eq!(at(&step, 1).map(|(_, i)| i), Some(Item::Joint { name: None, id: Some(7), entity: false }));
    }
}
