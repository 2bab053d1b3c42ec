//! The Fourier XML (seed C.3): element tree → `ast::FourierBehavior`.
//!
//! ```text
//! <behavior name="..." type="fourier">
//!   <param name="A1" value="..." min="..." max="..."/>     (mdlc extension, any number)
//!   <delta>S</delta>                                       (cycle duration in s; here or in a <fourier>)
//!   <fourier joint="JOINT" kp="" ki="" kd="">              (`joint`, or `id` as in the XSD: one of them)
//!     <delta>S</delta>
//!     <sine amplitude="DEG" period="S" phase="RAD" offset="DEG"/>   (amplitude, period required)
//!   </fourier> ...
//! </behavior>
//! ```
//! Every `<delta>` is kept, in document order, so the checker can report disagreeing ones.
//! Anything else is warned about and ignored.

use super::ast::{Expr, FourierBehavior, FourierJoint, Sine};
use super::xml::{
    check_attrs, check_root, expr_attr, expr_of, joint_ref, print_attr, print_doctype, print_expr_attr, print_joint,
    print_params, read_param, required, text_expr, unknown_element, no_content, no_text, escape, Element, MISSING_ATTRIBUTE,
};
use crate::diag::Diag;

const DELTA_HELP: &str = "write the cycle duration in s, for example `<delta>0.4</delta>`";

pub fn read(root: &Element, diags: &mut Vec<Diag>) -> FourierBehavior {
    let mut b = FourierBehavior { name: None, params: Vec::new(), deltas: Vec::new(), joints: Vec::new(), span: root.span };
    if !check_root(root, diags) {
        return b;
    }
    let entities = &root.entities;
    check_attrs(root, &["name", "type"], diags);
    no_text(root, diags);
    b.name = root.attr("name").map(|a| a.value.text.clone());
    for child in &root.children {
        match child.name.as_str() {
            "fourier" => {
                if let Some(j) = read_joint(child, entities, &mut b.deltas, diags) {
                    b.joints.push(j);
                }
            }
            "delta" => read_delta(child, &mut b.deltas, diags),
            "param" => read_param(child, entities, &mut b.params, diags),
            _ => unknown_element(child, "behavior", &["fourier", "delta", "param"], diags),
        }
    }
    b
}

fn read_delta(el: &Element, deltas: &mut Vec<Expr>, diags: &mut Vec<Diag>) {
    check_attrs(el, &[], diags);
    for c in &el.children {
        unknown_element(c, "delta", &[], diags);
    }
    if let Some(e) = text_expr(el, DELTA_HELP, diags) {
        deltas.push(e);
    }
}

fn read_joint(
    el: &Element,
    entities: &[String],
    deltas: &mut Vec<Expr>,
    diags: &mut Vec<Diag>,
) -> Option<FourierJoint> {
    check_attrs(el, &["joint", "id", "kp", "ki", "kd"], diags);
    no_text(el, diags);
    let joint_attr = match (el.attr("joint"), el.attr("id")) {
        (Some(j), Some(i)) => {
            let (first, second) = if j.name_span < i.name_span { (j, i) } else { (i, j) };
            diags.push(
                Diag::error(
                    "mdl::syntax::conflicting_attributes",
                    "`<fourier>` names its joint twice, with `joint` and `id`",
                    second.name_span,
                    "second joint attribute",
                )
                .with_label(first.name_span, "first given here")
                .with_help("keep one: `joint` (as in the thesis's example) or `id` (as in its XSD)"),
            );
            first
        }
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => {
            diags.push(
                Diag::error(MISSING_ATTRIBUTE, "`<fourier>` has no `joint`", el.name_span, "needs `joint`")
                    .with_help("add `joint=\"...\"` (or `id`): the joint this series drives"),
            );
            return None;
        }
    };
    let mut j = FourierJoint {
        joint: joint_ref(joint_attr, entities, diags),
        kp: expr_attr(el, "kp", entities, diags),
        ki: expr_attr(el, "ki", entities, diags),
        kd: expr_attr(el, "kd", entities, diags),
        sines: Vec::new(),
        span: el.span,
    };
    for child in &el.children {
        match child.name.as_str() {
            "sine" => j.sines.push(read_sine(child, entities, diags)),
            "delta" => read_delta(child, deltas, diags),
            _ => unknown_element(child, "fourier", &["sine", "delta"], diags),
        }
    }
    Some(j)
}

fn read_sine(el: &Element, entities: &[String], diags: &mut Vec<Diag>) -> Sine {
    check_attrs(el, &["amplitude", "period", "phase", "offset"], diags);
    no_content(el, diags);
    let amplitude = required(el, "amplitude", "add `amplitude=\"...\"`: the amplitude in degrees", diags);
    let period = required(el, "period", "add `period=\"...\"`: the period in s", diags);
    Sine {
        amplitude: amplitude.and_then(|a| expr_of(a, entities, diags)),
        period: period.and_then(|a| expr_of(a, entities, diags)),
        phase: expr_attr(el, "phase", entities, diags),
        offset: expr_attr(el, "offset", entities, diags),
        span: el.span,
    }
}

/// Prints `b` as XML that reads back to the same tree (spans aside): every `<delta>` goes at the
/// top of the behavior, joints use `joint`, and joints read through a declared entity get a
/// DOCTYPE declaring it.
pub fn print_fourier(b: &FourierBehavior) -> String {
    let mut out = print_doctype(b.joints.iter().map(|j| &j.joint));
    out.push_str("<behavior");
    if let Some(name) = &b.name {
        print_attr(&mut out, "name", name);
    }
    out.push_str(" type=\"fourier\">\n");
    print_params(&mut out, &b.params);
    for d in &b.deltas {
        out.push_str(&format!("  <delta>{}</delta>\n", escape(&super::expr::print(d))));
    }
    for j in &b.joints {
        out.push_str("  <fourier");
        print_joint(&mut out, "joint", &j.joint);
        print_expr_attr(&mut out, "kp", &j.kp);
        print_expr_attr(&mut out, "ki", &j.ki);
        print_expr_attr(&mut out, "kd", &j.kd);
        out.push_str(">\n");
        for s in &j.sines {
            out.push_str("    <sine");
            print_expr_attr(&mut out, "amplitude", &s.amplitude);
            print_expr_attr(&mut out, "period", &s.period);
            print_expr_attr(&mut out, "phase", &s.phase);
            print_expr_attr(&mut out, "offset", &s.offset);
            out.push_str("/>\n");
        }
        out.push_str("  </fourier>\n");
    }
    out.push_str("</behavior>\n");
    out
}
