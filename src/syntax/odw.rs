//! The omnidirectional walk XML (mdlc's language for thesis §6.4, which had none): element tree
//! → `ast::OdwBehavior`.
//!
//! ```text
//! <behavior name="..." type="odw" robot="nao">
//!   <param name="A" value="..." min="..." max="..."/>        (any number)
//!   <walk psi="RAD/CYCLE" ar="RAD" ap="RAD" ay="RAD"          (psi required; the rest optional)
//!         vshort="" oshort="" vload="" vswing="" oswing=""     (Table 7.8 by default)
//!         phase="RAD" lead="left|right" kp="" ki="" kd=""/>
//! </behavior>
//! ```
//! Every value but `lead` is an ArithExpression. One `<walk>` per behavior (the checker says so
//! when there is none or more than one).

use super::ast::{OdwBehavior, Walk};
use super::xml::{check_attrs, expr_attr, no_content, read_header, read_param, required, schema, unknown_element, Element};
use crate::diag::Diag;

pub fn read(root: &Element, diags: &mut Vec<Diag>) -> OdwBehavior {
    let mut b = OdwBehavior { name: None, robot: None, mirror: None, params: Vec::new(), walks: Vec::new(), span: root.span };
    let Some(header) = read_header(root, &schema::ROOT, "name", diags) else { return b };
    (b.name, b.robot, b.mirror) = (header.name, header.robot, header.mirror);
    let entities = &root.entities;
    for child in &root.children {
        match child.name.as_str() {
            "walk" => b.walks.push(read_walk(child, entities, diags)),
            "param" => read_param(child, entities, &mut b.params, diags),
            _ => unknown_element(child, "behavior", &schema::ODW_BEHAVIOR_HOLDS, diags),
        }
    }
    if b.walks.is_empty() && !diags.iter().any(|d| d.is_error()) {
        diags.push(
            Diag::error("mdl::odw::walk_count", "the omnidirectional walk has no `<walk>`", root.name_span, "no `<walk>` in here")
                .with_help("add `<walk psi=\"0.1\" ap=\"0.25\"/>`: the gait's control variables (Table 7.7)"),
        );
    }
    if let [first, second, ..] = b.walks.as_slice() {
        diags.push(
            Diag::error("mdl::odw::walk_count", "an omnidirectional walk has one `<walk>`", second.name_span, "a second `<walk>`")
                .with_label(first.name_span, "the first")
                .with_help("steer one walk by expressions instead (for example `ay=\"...\"` reading a sensor, or `ap=\"0.25*min(1, t)\"` to start slowly)"),
        );
    }
    b
}

fn read_walk(el: &Element, entities: &[String], diags: &mut Vec<Diag>) -> Walk {
    check_attrs(el, &schema::WALK, diags);
    no_content(el, diags);
    required(el, "psi", "add `psi=\"...\"`: the gait phase's increment per 20 ms cycle in radians (Ψ; the thesis walks with 0.1 and 0.15)", diags);
    let e = |name: &str, diags: &mut Vec<Diag>| expr_attr(el, name, entities, diags);
    let lead = el.attr("lead").and_then(|a| {
        let v = a.value.text.trim();
        if v == "left" || v == "right" {
            Some((v.to_string(), a.value_span))
        } else {
            diags.push(
                Diag::error("mdl::odw::lead", format!("`lead` is `left` or `right`, not `{v}`"), a.value_span, "not a leg")
                    .with_help("the leg that swings first: `lead=\"left\"` (the default) or `lead=\"right\"`"),
            );
            None
        }
    });
    Walk {
        psi: e("psi", diags),
        ar: e("ar", diags),
        ap: e("ap", diags),
        ay: e("ay", diags),
        vshort: e("vshort", diags),
        oshort: e("oshort", diags),
        vload: e("vload", diags),
        vswing: e("vswing", diags),
        oswing: e("oswing", diags),
        phase: e("phase", diags),
        lead,
        kp: e("kp", diags),
        ki: e("ki", diags),
        kd: e("kd", diags),
        name_span: el.name_span,
        span: el.span,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::xml::parse;

    fn read_src(src: &str) -> (OdwBehavior, Vec<Diag>) {
        let (root, mut diags) = parse(src);
        let b = read(&root.expect("a root element"), &mut diags);
        (b, diags)
    }

    #[test]
    fn a_walk_reads_its_expressions() {
        let (b, diags) =
            read_src(r#"<behavior name="w" type="odw"><param name="A" value="0.2"/><walk psi="0.1" ap="$A * min(1, t)" lead="right"/></behavior>"#);
        assert!(diags.is_empty(), "{diags:#?}");
        assert_eq!(b.walks.len(), 1);
        let w = &b.walks[0];
        assert!(w.psi.is_some() && w.ap.is_some() && w.ar.is_none());
        assert_eq!(w.lead.as_ref().map(|l| l.0.as_str()), Some("right"));
        assert_eq!(b.params.len(), 1);
    }

    #[test]
    fn a_missing_psi_two_walks_and_a_bad_lead_are_errors_and_an_unknown_attribute_a_warning() {
        let codes = |src: &str| read_src(src).1.iter().map(|d| d.code).collect::<Vec<_>>();
        assert_eq!(codes(r#"<behavior type="odw"><walk ap="0.2"/></behavior>"#), ["mdl::syntax::missing_attribute"]);
        assert_eq!(codes(r#"<behavior type="odw"><walk psi="0.1"/><walk psi="0.1"/></behavior>"#), ["mdl::odw::walk_count"]);
        assert_eq!(codes(r#"<behavior type="odw"></behavior>"#), ["mdl::odw::walk_count"]);
        assert_eq!(codes(r#"<behavior type="odw"><walk psi="0.1" lead="up"/></behavior>"#), ["mdl::odw::lead"]);
        assert_eq!(codes(r#"<behavior type="odw"><walk psi="0.1" aq="1"/></behavior>"#), ["mdl::syntax::unknown_attribute"]);
    }
}
