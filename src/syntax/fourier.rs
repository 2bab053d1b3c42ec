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
//! An unknown element in `<behavior>` or `<fourier>` is an error (the joint or sine it was meant
//! to be would be missing from the motion); other unknown content is warned about and ignored.

use super::ast::{Expr, FourierBehavior, FourierJoint, Sine};
use super::xml::{
    check_attrs, escape, expr_attr, expr_of, joint_ref, msg, no_children, no_content, no_text, print_attr, print_doctype, print_expr_attr, print_joint,
    print_params, read_header, read_param, required, schema, text_expr, unknown_element, Element,
};
use crate::diag::Diag;

const DELTA_HELP: &str = "the cycle duration in s, for example `<delta>0.4</delta>`";

pub fn read(root: &Element, diags: &mut Vec<Diag>) -> FourierBehavior {
    let mut b = FourierBehavior { name: None, robot: None, mirror: None, params: Vec::new(), deltas: Vec::new(), joints: Vec::new(), span: root.span };
    let Some(header) = read_header(root, &schema::ROOT, "name", diags) else { return b };
    (b.name, b.robot, b.mirror) = (header.name, header.robot, header.mirror);
    let entities = &root.entities;
    for child in &root.children {
        match child.name.as_str() {
            "fourier" => {
                if let Some(j) = read_joint(child, entities, &mut b.deltas, diags) {
                    b.joints.push(j);
                }
            }
            "delta" => read_delta(child, &mut b.deltas, diags),
            "param" => read_param(child, entities, &mut b.params, diags),
            _ => unknown_element(child, "behavior", &schema::FOURIER_BEHAVIOR_HOLDS, diags),
        }
    }
    b
}

fn read_delta(el: &Element, deltas: &mut Vec<Expr>, diags: &mut Vec<Diag>) {
    check_attrs(el, &[], diags);
    no_children(el, diags);
    if let Some(e) = text_expr(el, DELTA_HELP, diags) {
        deltas.push(e);
    }
}

fn read_joint(el: &Element, entities: &[String], deltas: &mut Vec<Expr>, diags: &mut Vec<Diag>) -> Option<FourierJoint> {
    check_attrs(el, &schema::FOURIER, diags);
    no_text(el, diags);
    let joint_attr = match (el.attr("joint"), el.attr("id")) {
        (Some(j), Some(i)) => {
            let (first, second) = if j.name_span < i.name_span { (j, i) } else { (i, j) };
            diags.push(msg::joint_given_twice(first.name_span, second.name_span));
            first
        }
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => {
            diags.push(msg::fourier_without_joint(el));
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
            _ => unknown_element(child, "fourier", &schema::FOURIER_HOLDS, diags),
        }
    }
    if !el.children.iter().any(|c| c.name == "sine") {
        diags.push(msg::fourier_without_terms(el));
    }
    Some(j)
}

fn read_sine(el: &Element, entities: &[String], diags: &mut Vec<Diag>) -> Sine {
    check_attrs(el, &schema::SINE, diags);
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
    out.push_str(" type=\"fourier\"");
    if let Some(r) = &b.robot {
        print_attr(&mut out, "robot", &r.name);
    }
    if let Some(f) = b.mirror {
        print_attr(&mut out, "mirror", if f.on { "true" } else { "false" });
    }
    out.push_str(">\n");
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::ast::ExprKind;
    use crate::syntax::xml::{parse, unspan, unspan_params};

    fn read_src(src: &str) -> (FourierBehavior, Vec<Diag>) {
        let (root, mut diags) = parse(src);
        let b = read(&root.expect("a root element"), &mut diags);
        (b, diags)
    }

    fn clean(src: &str) -> FourierBehavior {
        let (b, diags) = read_src(src);
        assert!(diags.is_empty(), "unexpected diagnostics: {diags:#?}");
        b
    }

    fn codes(src: &str) -> Vec<&'static str> {
        read_src(src).1.iter().map(|d| d.code).collect()
    }

    fn unspanned(mut b: FourierBehavior) -> FourierBehavior {
        b.span = Default::default();
        b.robot.iter_mut().for_each(|r| r.span = Default::default());
        b.mirror.iter_mut().for_each(|f| f.span = Default::default());
        unspan_params(&mut b.params);
        b.deltas.iter_mut().for_each(unspan);
        for j in &mut b.joints {
            j.span = Default::default();
            j.joint.span = Default::default();
            j.kp.iter_mut().chain(&mut j.ki).chain(&mut j.kd).for_each(unspan);
            for s in &mut j.sines {
                s.span = Default::default();
                s.amplitude.iter_mut().chain(&mut s.period).chain(&mut s.phase).chain(&mut s.offset).for_each(unspan);
            }
        }
        b
    }

    const EXAMPLE2: &str = r#"<behavior name="Example2" type="fourier">
    <delta>0.4</delta>
    <fourier joint="&LThigh2;" kd="0.2">
        <sine amplitude="6" period="0.4"
            phase="0" offset="30" />
    </fourier>
    <fourier joint="&LThigh2;" kd="0.2">
        <sine amplitude="-6" period="0.4"
            phase="pi" offset="30" />
    </fourier>
    <fourier id="&LKnee;">
        <delta> 2 * 0.2 </delta>
        <sine amplitude="-9.6" period="0.4"
            phase="0" offset="-50" />
        <sine amplitude="-1" period="0.2" />
    </fourier>
</behavior>"#;

    #[test]
    fn the_thesis_example2_reads() {
        let b = clean(EXAMPLE2);
        assert_eq!(b.name.as_deref(), Some("Example2"));
        assert_eq!(b.joints.len(), 3);
        assert_eq!(b.joints[0].joint.text, "LThigh2");
        assert!(b.joints[0].kd.is_some() && b.joints[2].kd.is_none());
        assert_eq!(b.joints[1].sines[0].phase.as_ref().unwrap().kind, ExprKind::Pi);
        let knee = &b.joints[2];
        assert_eq!(knee.joint.text, "LKnee");
        assert_eq!(knee.sines.len(), 2);
        assert_eq!(knee.sines[1].phase, None);
        assert_eq!(b.deltas.len(), 2);
        assert_eq!(&EXAMPLE2[b.deltas[1].span.range()], "2 * 0.2");
    }

    #[test]
    fn the_joint_may_be_given_as_joint_or_id_but_not_both() {
        let src = r#"<behavior type="fourier"><fourier joint="1" id="2"><sine amplitude="1" period="1"/></fourier></behavior>"#;
        let (b, diags) = read_src(src);
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].code, "mdl::syntax::conflicting_attributes");
        assert_eq!(&src[diags[0].labels[0].span.range()], "id");
        assert_eq!(&src[diags[0].labels[1].span.range()], "joint");
        assert_eq!(b.joints[0].joint.text, "1");
        let (b, diags) = read_src(r#"<behavior type="fourier"><fourier kp="1"/></behavior>"#);
        assert_eq!(diags.iter().map(|d| d.code).collect::<Vec<_>>(), ["mdl::syntax::missing_attribute"]);
        assert!(b.joints.is_empty());
    }

    #[test]
    fn sines_need_an_amplitude_and_a_period() {
        let src = r#"<behavior type="fourier"><fourier joint="1"><sine phase="1"/></fourier></behavior>"#;
        let (b, diags) = read_src(src);
        let got: Vec<_> = diags.iter().map(|d| (d.code, d.message.as_str())).collect();
        assert_eq!(got, [("mdl::syntax::missing_attribute", "`<sine>` has no `amplitude`"), ("mdl::syntax::missing_attribute", "`<sine>` has no `period`"),]);
        assert!(diags[1].help.as_deref().unwrap().contains(" s"));
        assert!(b.joints[0].sines[0].phase.is_some());
    }

    #[test]
    fn an_empty_delta_is_an_error() {
        let src = r#"<behavior type="fourier"><delta> </delta></behavior>"#;
        let (b, diags) = read_src(src);
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].code, "mdl::syntax::empty_expression");
        assert_eq!(&src[diags[0].span().range()], "<delta> </delta>");
        assert!(b.deltas.is_empty());
        assert_eq!(codes(r#"<behavior type="fourier"><delta>1 +</delta></behavior>"#), ["mdl::syntax::unexpected_end_of_expression"]);
    }

    #[test]
    fn unknown_elements_are_errors_and_unknown_attributes_warnings() {
        let src = r#"<behavior type="fourier"><fourier joint="1" kq="1"><sin/><sine amplitude="1" period="1" phse="0"/></fourier><slot/><delta unit="s">1<x/></delta></behavior>"#;
        let (_, diags) = read_src(src);
        let got: Vec<_> = diags.iter().map(|d| (d.code, d.is_error(), &src[d.span().range()])).collect();
        assert_eq!(
            got,
            [
                ("mdl::syntax::unknown_attribute", false, "kq"),
                ("mdl::syntax::unknown_element", true, "sin"),
                ("mdl::syntax::unknown_attribute", false, "phse"),
                ("mdl::syntax::unknown_element", true, "slot"),
                ("mdl::syntax::unknown_attribute", false, "unit"),
                ("mdl::syntax::ignored_element", false, "x"),
            ]
        );
        assert_eq!(diags[1].help.as_deref(), Some("did you mean `sine`?"));
        assert_eq!(diags[2].help.as_deref(), Some("did you mean `phase`?"));
    }

    #[test]
    fn the_root_is_checked() {
        assert_eq!(codes("<fourier/>"), ["mdl::syntax::unexpected_root"]);
        assert_eq!(codes(r#"<behavior type="furier"/>"#), ["mdl::syntax::unknown_behavior_type"]);
    }

    #[test]
    fn print_fourier_round_trips() {
        let src = r#"<!DOCTYPE b [<!ENTITY RKnee " 9">]>
<behavior name="w" type="fourier">
  <param name="A" value="6" min="0" max="10"/>
  <fourier joint="&RKnee;" kp="5" ki="0" kd="0.1">
    <delta>0.4</delta>
    <sine amplitude="-$A" period="0.4" phase="pi" offset="-50"/>
    <sine amplitude="-1" period="0.2"/>
  </fourier>
  <fourier id="&LKnee;"><sine amplitude="|gyro.x| * 2" period="0.4"/></fourier>
  <delta>2/5</delta>
</behavior>"#;
        let b = clean(src);
        assert_eq!(b.joints[0].joint.text, "9");
        for b in [b, clean(EXAMPLE2)] {
            let printed = print_fourier(&b);
            let (again, diags) = read_src(&printed);
            assert!(diags.is_empty(), "{diags:#?}\n{printed}");
            assert_eq!(unspanned(again), unspanned(b.clone()), "{printed}");
        }
    }
}
