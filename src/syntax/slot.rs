//! The slot XML (seed C.2) and the FCP dialect: element tree → `ast::SlotBehavior`.
//!
//! ```text
//! seed: <behavior name="..." type="slot">
//!         <param name="A1" value="..." min="..." max="..."/>      (mdlc extension, any number)
//!         <slot name="..." delta="MS">                             (delta required, ms)
//!           <move id="JOINT" angle="DEG" phasei="RAD" phasef="RAD" kp="" ki="" kd=""/>
//!         </slot> ...
//!       </behavior>
//! FCP:  <behavior description="..." auto_head="0|1">               (description becomes `name`)
//!         <param .../>
//!         <slot delta="S">                                         (delta required, s)
//!           <move id="FCP-ID" angle="DEG"/>
//!         </slot> ...
//!       </behavior>
//! ```
//! `id` and `angle` are required. Every numeric attribute is an ArithExpression; `id` is a joint
//! reference (a number, a name, or an entity, resolved against the robot when lowering).
//! An unknown element in `<behavior>` or `<slot>` is an error (the slot or move it was meant to
//! be would be missing from the motion); other unknown content is warned about and ignored.

use super::ast::{Dialect, Move, Slot, SlotBehavior};
use super::xml::{
    check_attrs, expr_attr, expr_of, joint_ref, msg, no_content, no_text, print_attr, print_doctype, print_expr_attr, print_joint, print_params, read_header,
    read_param, required, schema, unknown_element, Element,
};
use crate::diag::Diag;

pub fn detect_dialect(root: &Element) -> Dialect {
    if root.attr("type").is_none() && (root.attr("auto_head").is_some() || root.attr("description").is_some()) {
        Dialect::Fcp
    } else {
        Dialect::Seed
    }
}

pub fn read(root: &Element, dialect: Dialect, diags: &mut Vec<Diag>) -> SlotBehavior {
    let mut b = SlotBehavior { dialect, name: None, robot: None, auto_head: None, mirror: None, params: Vec::new(), slots: Vec::new(), span: root.span };
    let (root_attrs, name_attr) = match dialect {
        Dialect::Seed => (&schema::ROOT[..], "name"),
        Dialect::Fcp => (&schema::FCP_ROOT[..], "description"),
    };
    let Some(header) = read_header(root, root_attrs, name_attr, diags) else { return b };
    (b.name, b.robot, b.mirror) = (header.name, header.robot, header.mirror);
    if dialect == Dialect::Fcp {
        b.auto_head = root.attr("auto_head").and_then(|a| flag(a, diags));
    }
    for child in &root.children {
        match child.name.as_str() {
            "slot" => b.slots.push(read_slot(child, dialect, &root.entities, diags)),
            "param" => read_param(child, &root.entities, &mut b.params, diags),
            _ => unknown_element(child, "behavior", &schema::SLOT_BEHAVIOR_HOLDS, diags),
        }
    }
    b
}

fn read_slot(el: &Element, dialect: Dialect, entities: &[String], diags: &mut Vec<Diag>) -> Slot {
    let (attrs, delta_help) = match dialect {
        Dialect::Seed => (&schema::SLOT[..], "add `delta=\"200\"`: the slot's duration in ms"),
        Dialect::Fcp => (&schema::FCP_SLOT[..], "add `delta=\"0.2\"`: the slot's duration in s"),
    };
    check_attrs(el, attrs, diags);
    no_text(el, diags);
    let delta = required(el, "delta", delta_help, diags).and_then(|a| expr_of(a, entities, diags));
    let mut slot = Slot {
        name: match dialect {
            Dialect::Seed => el.attr("name").map(|a| a.value.text.clone()),
            Dialect::Fcp => None,
        },
        delta,
        moves: Vec::new(),
        span: el.span,
    };
    for child in &el.children {
        if child.name != "move" {
            unknown_element(child, "slot", &schema::SLOT_HOLDS, diags);
            continue;
        }
        if let Some(m) = read_move(child, dialect, entities, diags) {
            slot.moves.push(m);
        }
    }
    slot
}

fn read_move(el: &Element, dialect: Dialect, entities: &[String], diags: &mut Vec<Diag>) -> Option<Move> {
    check_attrs(el, if dialect == Dialect::Seed { &schema::MOVE } else { &schema::FCP_MOVE }, diags);
    no_content(el, diags);
    let id = required(el, "id", "add `id=\"...\"`: the joint to move", diags);
    let angle = required(el, "angle", "add `angle=\"...\"`: the target in degrees", diags);
    let joint = joint_ref(id?, entities, diags);
    let angle = angle.and_then(|a| expr_of(a, entities, diags));
    let mut m = Move { joint, angle, phasei: None, phasef: None, kp: None, ki: None, kd: None, span: el.span };
    if dialect == Dialect::Seed {
        m.phasei = expr_attr(el, "phasei", entities, diags);
        m.phasef = expr_attr(el, "phasef", entities, diags);
        m.kp = expr_attr(el, "kp", entities, diags);
        m.ki = expr_attr(el, "ki", entities, diags);
        m.kd = expr_attr(el, "kd", entities, diags);
    }
    Some(m)
}

/// `0` or `1` (FCP's `auto_head`).
fn flag(a: &super::xml::Attr, diags: &mut Vec<Diag>) -> Option<bool> {
    match a.value.text.trim() {
        "1" => Some(true),
        "0" => Some(false),
        other => {
            diags.push(msg::invalid_bit_flag(a, other));
            None
        }
    }
}

/// Prints `b` as XML that reads back to the same tree (spans aside). Joints read through a
/// declared entity get a DOCTYPE declaring it.
pub fn print_slot(b: &SlotBehavior) -> String {
    let joints = b.slots.iter().flat_map(|s| s.moves.iter().map(|m| &m.joint));
    let mut out = print_doctype(joints);
    out.push_str("<behavior");
    match b.dialect {
        Dialect::Seed => {
            if let Some(name) = &b.name {
                print_attr(&mut out, "name", name);
            }
            out.push_str(" type=\"slot\"");
        }
        Dialect::Fcp => {
            if let Some(name) = &b.name {
                print_attr(&mut out, "description", name);
            }
            if let Some(on) = b.auto_head {
                out.push_str(if on { " auto_head=\"1\"" } else { " auto_head=\"0\"" });
            }
        }
    }
    if let Some(r) = &b.robot {
        print_attr(&mut out, "robot", &r.name);
    }
    if let Some(f) = b.mirror {
        print_attr(&mut out, "mirror", if f.on { "true" } else { "false" });
    }
    out.push_str(">\n");
    print_params(&mut out, &b.params);
    for s in &b.slots {
        out.push_str("  <slot");
        if let Some(name) = &s.name {
            print_attr(&mut out, "name", name);
        }
        print_expr_attr(&mut out, "delta", &s.delta);
        out.push_str(">\n");
        for m in &s.moves {
            out.push_str("    <move");
            print_joint(&mut out, "id", &m.joint);
            print_expr_attr(&mut out, "angle", &m.angle);
            print_expr_attr(&mut out, "phasei", &m.phasei);
            print_expr_attr(&mut out, "phasef", &m.phasef);
            print_expr_attr(&mut out, "kp", &m.kp);
            print_expr_attr(&mut out, "ki", &m.ki);
            print_expr_attr(&mut out, "kd", &m.kd);
            out.push_str("/>\n");
        }
        out.push_str("  </slot>\n");
    }
    out.push_str("</behavior>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::ast::ExprKind;
    use crate::syntax::xml::{parse, unspan, unspan_params};

    fn read_src(src: &str, dialect: Option<Dialect>) -> (SlotBehavior, Vec<Diag>) {
        let (root, mut diags) = parse(src);
        let root = root.expect("a root element");
        let dialect = dialect.unwrap_or_else(|| detect_dialect(&root));
        let b = read(&root, dialect, &mut diags);
        (b, diags)
    }

    fn clean(src: &str) -> SlotBehavior {
        let (b, diags) = read_src(src, None);
        assert!(diags.is_empty(), "unexpected diagnostics: {diags:#?}");
        b
    }

    fn codes(src: &str) -> Vec<&'static str> {
        read_src(src, None).1.iter().map(|d| d.code).collect()
    }

    fn unspanned(mut b: SlotBehavior) -> SlotBehavior {
        b.span = Default::default();
        b.robot.iter_mut().for_each(|r| r.span = Default::default());
        b.mirror.iter_mut().for_each(|f| f.span = Default::default());
        unspan_params(&mut b.params);
        for s in &mut b.slots {
            s.span = Default::default();
            s.delta.iter_mut().for_each(unspan);
            for m in &mut s.moves {
                m.span = Default::default();
                m.joint.span = Default::default();
                for e in [&mut m.angle, &mut m.phasei, &mut m.phasef, &mut m.kp, &mut m.ki, &mut m.kd] {
                    e.iter_mut().for_each(unspan);
                }
            }
        }
        b
    }

    fn round_trips(b: &SlotBehavior) {
        let printed = print_slot(b);
        let (again, diags) = read_src(&printed, None);
        assert!(diags.is_empty(), "printed text has diagnostics: {diags:#?}\n{printed}");
        assert_eq!(unspanned(again), unspanned(b.clone()), "{printed}");
    }

    const EXAMPLE1: &str = r#"<!DOCTYPE joints [
  <!ENTITY LThigh1     " 4" >
  <!ENTITY RThigh1     " 5" >
  <!ENTITY LKnee       " 8" >
  <!ENTITY RKnee       " 9" >
  <!ENTITY LAnkle1     "10">
  <!ENTITY RAnkle1     "11">
]>
<behavior name="Example1" type="slot">
    <slot name="bend" delta="200">
        <move id="&LThigh1;" angle="30" kd="0.2" />
        <move id="&RThigh1;" angle="30" kd="0.2" />
        <move id="&LKnee;" angle="-60" />
        <move id="&RKnee;" angle="-60" />
        <move id="&LAnkle1;" angle="30 + |gyro.x|" />
        <move id="&RAnkle1;" angle="30 + |gyro.x|" />
    </slot>
    <slot name="stretch" delta="200">
        <move id="&LThigh1;" angle="0" />
        <move id="&RKnee;" angle="0" phasei="pi/2" phasef="pi" kp="$A1" ki="0" kd="p0"/>
    </slot>
</behavior>"#;

    #[test]
    fn the_thesis_example1_reads_with_its_entities() {
        let b = clean(EXAMPLE1);
        assert_eq!(b.dialect, Dialect::Seed);
        assert_eq!(b.name.as_deref(), Some("Example1"));
        assert_eq!(b.slots.len(), 2);
        let bend = &b.slots[0];
        assert_eq!(bend.name.as_deref(), Some("bend"));
        assert_eq!(bend.delta.as_ref().unwrap().kind, ExprKind::Number(200.0));
        let knee = &bend.moves[2];
        assert_eq!(knee.joint.text, "8");
        assert_eq!(knee.joint.entity.as_deref(), Some("LKnee"));
        assert_eq!(&EXAMPLE1[knee.joint.span.range()], "&LKnee;");
        assert!(bend.moves[0].kd.is_some() && bend.moves[2].kd.is_none());
        let stretch = &b.slots[1].moves[1];
        assert_eq!(stretch.kp.as_ref().unwrap().kind, ExprKind::NamedParam("A1".into()));
        assert_eq!(stretch.kd.as_ref().unwrap().kind, ExprKind::PosParam(0));
        assert!(stretch.phasei.is_some() && stretch.phasef.is_some() && stretch.ki.is_some());
    }

    #[test]
    fn expression_spans_point_into_the_file() {
        let b = clean(EXAMPLE1);
        let angle = b.slots[0].moves[4].angle.as_ref().unwrap();
        let ExprKind::Binary(_, _, abs) = &angle.kind else { panic!("not a sum: {angle:?}") };
        assert_eq!(&EXAMPLE1[abs.span.range()], "|gyro.x|");
        let src = r#"<!DOCTYPE b [<!ENTITY T "200">]><behavior type="slot"><slot delta="&T; / 2"/></behavior>"#;
        let b = clean(src);
        let ExprKind::Binary(_, t, _) = &b.slots[0].delta.as_ref().unwrap().kind else { panic!() };
        assert_eq!(&src[t.span.range()], "&T;");
    }

    #[test]
    fn joint_names_without_a_dtd_are_left_for_the_robot() {
        let src = r#"<behavior type="slot"><slot delta="200"><move id=" &LKnee; " angle="-60"/><move id=" 3 " angle="0"/></slot></behavior>"#;
        let b = clean(src);
        let j = &b.slots[0].moves[0].joint;
        assert_eq!((j.text.as_str(), j.entity.as_deref()), ("LKnee", Some("LKnee")));
        assert_eq!(&src[j.span.range()], "&LKnee;");
        let j = &b.slots[0].moves[1].joint;
        assert_eq!((j.text.as_str(), j.entity.as_deref()), ("3", None));
        assert_eq!(&src[j.span.range()], "3");
    }

    #[test]
    fn an_undeclared_entity_in_a_number_is_an_error_with_a_suggestion() {
        let src = r#"<!DOCTYPE b [<!ENTITY Half "0.5">]><behavior><slot delta="200"><move id="1" angle="&Hal; * 10"/></slot></behavior>"#;
        let (b, diags) = read_src(src, None);
        assert_eq!(diags.len(), 1, "{diags:#?}");
        assert_eq!(diags[0].code, "mdl::syntax::unknown_entity");
        assert_eq!(&src[diags[0].span().range()], "&Hal;");
        assert_eq!(diags[0].help.as_deref(), Some("did you mean `Half`?"));
        assert_eq!(b.slots[0].moves[0].angle, None);
    }

    #[test]
    fn every_fcp_corpus_file_reads_without_diagnostics() {
        let dir = format!("{}/tests/data/fcpcodebase", env!("CARGO_MANIFEST_DIR"));
        let mut files = 0;
        // The behaviors are in common/ and r0/..r4/; README, NOTES and LICENSE beside them.
        for sub in std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()) {
            for file in std::fs::read_dir(sub).unwrap() {
                let path = file.unwrap().path();
                let src = std::fs::read_to_string(&path).unwrap();
                let (b, diags) = read_src(&src, None);
                assert!(diags.is_empty(), "{}: {diags:#?}", path.display());
                assert_eq!(b.dialect, Dialect::Fcp);
                assert!(b.name.is_some() && !b.slots.is_empty(), "{}", path.display());
                assert!(b.slots.iter().all(|s| s.delta.is_some() && s.moves.iter().all(|m| m.angle.is_some())));
                round_trips(&b);
                files += 1;
            }
        }
        assert_eq!(files, 19);
    }

    #[test]
    fn every_truncation_of_a_corpus_file_reads_without_panicking() {
        let src = std::fs::read_to_string(format!("{}/tests/data/fcpcodebase/r0/Kick_Motion.xml", env!("CARGO_MANIFEST_DIR"))).unwrap();
        for end in (0..=src.len()).filter(|&e| src.is_char_boundary(e)) {
            let (root, mut diags) = parse(&src[..end]);
            if let Some(root) = root {
                read(&root, detect_dialect(&root), &mut diags);
            }
            if end < src.len() {
                assert!(diags.iter().any(Diag::is_error), "cut at {end} reads cleanly");
            }
        }
    }

    #[test]
    fn single_character_edits_of_a_file_with_a_dtd_never_panic() {
        for at in (0..EXAMPLE1.len()).filter(|&i| EXAMPLE1.is_char_boundary(i)) {
            for with in ["", "<", ">", "&", "\"", "'", ";", "%", "[", "]", "/", "é", "&#0;", "<!--"] {
                let src = format!("{}{with}{}", &EXAMPLE1[..at], &EXAMPLE1[at + 1..]);
                let (root, mut diags) = parse(&src);
                if let Some(root) = root {
                    read(&root, detect_dialect(&root), &mut diags);
                }
                for d in &diags {
                    assert!(d.labels.iter().all(|l| l.span.end <= src.len()), "{src}: {d:?}");
                }
            }
        }
    }

    #[test]
    fn the_fcp_dialect_reads_delta_and_angle_only() {
        let src = r#"<behavior description="kick" auto_head="1"><slot delta="0.2" name="x"><move id="5" angle="-10" kp="2"/></slot></behavior>"#;
        let (b, diags) = read_src(src, None);
        assert_eq!(b.dialect, Dialect::Fcp);
        assert_eq!(b.name.as_deref(), Some("kick"));
        let codes: Vec<_> = diags.iter().map(|d| (d.code, &src[d.span().range()])).collect();
        assert_eq!(codes, [("mdl::syntax::unknown_attribute", "name"), ("mdl::syntax::unknown_attribute", "kp")]);
        assert_eq!(b.slots[0].name, None);
        assert_eq!(b.slots[0].moves[0].kp, None);
    }

    #[test]
    fn required_attributes_are_reported() {
        let src = r#"<behavior type="slot"><slot><move angle="1"/><move id="2"/></slot></behavior>"#;
        let (b, diags) = read_src(src, None);
        let got: Vec<_> = diags.iter().map(|d| (d.code, d.message.as_str())).collect();
        assert_eq!(
            got,
            [
                ("mdl::syntax::missing_attribute", "`<slot>` has no `delta`"),
                ("mdl::syntax::missing_attribute", "`<move>` has no `id`"),
                ("mdl::syntax::missing_attribute", "`<move>` has no `angle`"),
            ]
        );
        assert!(diags[0].help.as_deref().unwrap().contains("ms"));
        assert_eq!(b.slots[0].moves.len(), 1);
        assert_eq!(b.slots[0].moves[0].angle, None);
    }

    #[test]
    fn unknown_elements_are_errors_and_unknown_attributes_warnings_with_suggestions() {
        let src = r#"<behavior type="slot" nam="x"><slott delta="1"/><slot delta="1"><move id="1" angl="2" angle="3"/>text</slot></behavior>"#;
        let (b, diags) = read_src(src, None);
        let got: Vec<_> = diags.iter().map(|d| (d.code, d.is_error(), d.help.as_deref())).collect();
        assert_eq!(
            got,
            [
                ("mdl::syntax::unknown_attribute", false, Some("did you mean `name`?")),
                ("mdl::syntax::unknown_element", true, Some("did you mean `slot`?")),
                ("mdl::syntax::unexpected_text", false, None),
                ("mdl::syntax::unknown_attribute", false, Some("did you mean `angle`?")),
            ]
        );
        assert_eq!(b.slots.len(), 1);
    }

    #[test]
    fn a_misspelled_move_is_an_error_and_a_child_of_a_move_a_warning() {
        let src = r#"<behavior type="slot"><slot delta="1"><mvoe id="&RKnee;" angle="-60"/><move id="1" angle="2"><kp/></move></slot></behavior>"#;
        let (b, diags) = read_src(src, None);
        let got: Vec<_> = diags.iter().map(|d| (d.code, d.is_error(), &src[d.span().range()], d.help.as_deref())).collect();
        assert_eq!(
            got,
            [
                ("mdl::syntax::unknown_element", true, "mvoe", Some("did you mean `move`?")),
                ("mdl::syntax::ignored_element", false, "kp", Some("`<move>` holds no elements; remove this one")),
            ]
        );
        assert_eq!(b.slots[0].moves.len(), 1);
    }

    #[test]
    fn the_root_must_be_a_behavior_of_a_known_type() {
        assert_eq!(codes("<behaviour/>"), ["mdl::syntax::unexpected_root"]);
        assert_eq!(codes(r#"<behavior type="slots"/>"#), ["mdl::syntax::unknown_behavior_type"]);
        let (_, diags) = read_src(r#"<behavior type="slots"/>"#, None);
        assert_eq!(diags[0].help.as_deref(), Some("did you mean `slot`?"));
    }

    #[test]
    fn a_value_whose_entity_cannot_expand_is_reported_once() {
        let src = r#"<!DOCTYPE b [<!ENTITY a "&a;">]><behavior><slot delta="&a;"/><slot delta="1 & 2"/></behavior>"#;
        assert_eq!(codes(src), ["mdl::syntax::recursive_entity", "mdl::syntax::xml"]);
    }

    #[test]
    fn params_are_declared_with_a_default_and_a_range() {
        let src = r#"<behavior type="slot">
  <param name="A1" value="57.18" min="45" max="60"/>
  <param name="A2" value="1"/>
  <param name="A1" value="2"/>
  <param name="2x" value="1"/>
  <param value="1"/>
  <param name="B"/>
</behavior>"#;
        let (b, diags) = read_src(src, None);
        let got: Vec<_> = diags.iter().map(|d| d.code).collect();
        assert_eq!(
            got,
            ["mdl::syntax::duplicate_param", "mdl::syntax::invalid_param_name", "mdl::syntax::missing_attribute", "mdl::syntax::missing_attribute",]
        );
        assert_eq!(diags[0].labels.len(), 2);
        let names: Vec<_> = b.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["A1", "A2", "B"]);
        assert_eq!(&src[b.params[0].name_span.range()], "A1");
        assert!(b.params[0].min.is_some() && b.params[0].max.is_some() && b.params[1].min.is_none());
        assert_eq!(b.params[2].value, None);
    }

    #[test]
    fn print_slot_round_trips_the_seed_dialect() {
        let b = clean(EXAMPLE1);
        round_trips(&b);
        let src = r#"<behavior name="a &amp; &lt;b&gt; &quot;c&quot;" type="slot"><param name="A1" value="57.18" min="45" max="-60"/><slot delta="200"><move id="&LKnee;" angle="-2^2 + $A1"/></slot></behavior>"#;
        let b = clean(src);
        assert_eq!(b.name.as_deref(), Some("a & <b> \"c\""));
        round_trips(&b);
    }
}
