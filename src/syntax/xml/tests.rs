//! Tests of the element tree, the DTD and entity expansion.

use super::msg::*;
use super::*;
use std::time::{Duration, Instant};

fn codes(diags: &[Diag]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

fn ok(src: &str) -> Element {
    let (root, diags) = parse(src);
    assert!(diags.is_empty(), "unexpected diagnostics: {diags:#?}");
    root.expect("a root element")
}

fn only_error(src: &str) -> Diag {
    let (_, diags) = parse(src);
    assert_eq!(diags.len(), 1, "expected one diagnostic: {diags:#?}");
    diags.into_iter().next().unwrap()
}

const JOINTS_DTD: &str = r#"<!DOCTYPE joints [
  <!ENTITY Head1      " 0" >
  <!ENTITY Head2      " 1" >
  <!ENTITY LHip        " 2" >
  <!ENTITY RHip        " 3" >
  <!ENTITY LThigh1     " 4" >
  <!ENTITY RThigh1     " 5" >
  <!ENTITY LThigh2     " 6" >
  <!ENTITY RThigh2     " 7" >
  <!ENTITY LKnee       " 8" >
  <!ENTITY RKnee       " 9" >
  <!ENTITY LAnkle1     "10">
  <!ENTITY RAnkle1     "11">
  <!ENTITY LAnkle2     "12">
  <!ENTITY RAnkle2     "13">
  <!ENTITY LShoulder1  "14">
  <!ENTITY RShoulder1  "15">
  <!ENTITY LShoulder2  "16">
  <!ENTITY RShoulder2  "17">
  <!ENTITY LUpperArm   "18">
  <!ENTITY RUpperArm   "19">
  <!ENTITY LElbow       "20">
  <!ENTITY RElbow       "21">
]>
"#;

#[test]
fn elements_attributes_and_names_carry_exact_spans() {
    let src = r#"<?xml version="1.0"?>
<behavior name="Example1" type='slot'>
  <slot delta="200"><move id="3" angle="30 + |gyro.x|"/></slot>
</behavior>"#;
    let root = ok(src);
    assert_eq!(&src[root.name_span.range()], "behavior");
    assert_eq!(&src[root.span.range()], &src[src.find("<behavior").unwrap()..]);
    let ty = root.attr("type").unwrap();
    assert_eq!(&src[ty.name_span.range()], "type");
    assert_eq!(&src[ty.value_span.range()], "slot");
    assert_eq!(ty.value.text, "slot");
    let slot = &root.children[0];
    assert_eq!(&src[slot.span.range()], r#"<slot delta="200"><move id="3" angle="30 + |gyro.x|"/></slot>"#);
    let angle = slot.children[0].attr("angle").unwrap();
    assert_eq!(angle.value.text, "30 + |gyro.x|");
    assert_eq!(&src[angle.value.span(5..13).range()], "|gyro.x|");
    assert_eq!(root.text, None);
}

#[test]
fn a_byte_order_mark_does_not_shift_spans() {
    let src = "\u{feff}<behavior name=\"x\"/>";
    let root = ok(src);
    assert_eq!(&src[root.attr("name").unwrap().value_span.range()], "x");
    let (_, diags) = parse("\u{feff}<a");
    assert_eq!(diags[0].span().start, 3);
}

#[test]
fn the_thesis_joint_entities_expand_and_map_back_to_their_reference() {
    let src = format!("{JOINTS_DTD}<behavior><move id=\"&LKnee;\" angle=\"&RElbow; * 2\"/></behavior>");
    let root = ok(&src);
    let mv = &root.children[0];
    let id = mv.attr("id").unwrap();
    assert_eq!(id.value.text, " 8");
    assert_eq!(id.entity.as_deref(), Some("LKnee"));
    assert!(id.undeclared.is_empty());
    assert_eq!(&src[id.value.span(1..2).range()], "&LKnee;");
    let angle = mv.attr("angle").unwrap();
    assert_eq!(angle.value.text, "21 * 2");
    assert_eq!(angle.entity, None);
    assert_eq!(&src[angle.value.span(0..2).range()], "&RElbow;");
    assert_eq!(&src[angle.value.span(3..4).range()], "*");
    assert_eq!(&src[angle.value.whole().range()], "&RElbow; * 2");
}

#[test]
fn undeclared_entities_stay_as_references_and_are_listed() {
    let src = r#"<behavior><move id=" &LKnee; " angle="&A;+&B;"/></behavior>"#;
    let root = ok(src);
    let id = root.children[0].attr("id").unwrap();
    assert_eq!(id.value.text, " &LKnee; ");
    assert_eq!(id.entity.as_deref(), Some("LKnee"));
    assert_eq!(id.undeclared.len(), 1);
    assert_eq!(id.undeclared[0].0, "LKnee");
    assert_eq!(&src[id.undeclared[0].1.range()], "&LKnee;");
    let angle = root.children[0].attr("angle").unwrap();
    assert_eq!(angle.entity, None);
    let names: Vec<_> = angle.undeclared.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["A", "B"]);
}

#[test]
fn predefined_and_character_references_expand() {
    let src = r#"<a v="&lt;&gt;&amp;&apos;&quot;|&#38;&#x26;&#xe9;"/>"#;
    let root = ok(src);
    let v = root.attr("v").unwrap();
    assert_eq!(v.value.text, "<>&'\"|&&é");
    assert_eq!(&src[v.value.span(0..1).range()], "&lt;");
    assert_eq!(&src[v.value.span(6..7).range()], "&#38;");
    assert_eq!(&src[v.value.span(8..10).range()], "&#xe9;");
    assert!(v.undeclared.is_empty());
}

#[test]
fn blanks_in_attribute_values_become_spaces() {
    let src = "<a v=\"1\t+\r\n2\n\"/>";
    let v = ok(src).attr("v").unwrap().value.clone();
    assert_eq!(v.text, "1 + 2 ");
    assert_eq!(&src[v.span(4..5).range()], "2");
    assert_eq!(&src[v.span(3..4).range()], "\r\n");
}

#[test]
fn entities_may_reference_entities_and_the_first_declaration_wins() {
    let src = r#"<!DOCTYPE b [
  <!-- a comment --> <?pi x?>
  <!ELEMENT b ANY> <!ATTLIST b v CDATA "x>y">
  <!ENTITY half "0.5"> <!ENTITY t '&half; * &two;'> <!ENTITY two "2"> <!ENTITY two "3">
  <!ENTITY amp2 "&#38;#38;">
]><b v="&t;" w="&amp2;"/>"#;
    let root = ok(src);
    assert_eq!(root.attr("v").unwrap().value.text, "0.5 * 2");
    assert_eq!(root.attr("w").unwrap().value.text, "&");
}

#[test]
fn text_content_is_kept_with_entities_expanded() {
    let src = r#"<!DOCTYPE b [<!ENTITY T "0.4">]><b><delta> &T; * 2 </delta><x><![CDATA[1<2]]></x><y> </y></b>"#;
    let root = ok(src);
    let delta = root.children[0].text.as_ref().unwrap();
    assert_eq!(delta.text, " 0.4 * 2 ");
    assert_eq!(&src[delta.span(1..4).range()], "&T;");
    assert_eq!(&src[delta.span(5..6).range()], "*");
    assert_eq!(root.children[1].text.as_ref().unwrap().text, "1<2");
    assert_eq!(root.children[2].text, None);
    assert_eq!(root.text, None);
}

#[test]
fn an_undeclared_entity_in_text_is_an_error_with_a_suggestion() {
    let d = only_error(r#"<!DOCTYPE b [<!ENTITY period "0.4">]><b><delta>&perod;</delta></b>"#);
    assert_eq!(d.code, UNKNOWN_ENTITY);
    assert_eq!(d.help.as_deref(), Some("did you mean `period`?"));
}

#[test]
fn malformed_xml_is_reported_with_its_position() {
    let src = "<behavior>\n  <slot delta=\"1\"\n</behavior>";
    let d = only_error(src);
    assert_eq!(d.code, XML);
    assert_eq!(d.message, "malformed XML: `<` inside a tag");
    assert_eq!(d.span(), Span::new(29, 30));
    let d = only_error("<behavior>\n  <slot delta=\"1\"");
    assert_eq!(d.message, "malformed XML: tag is never closed with `>`");
    assert_eq!(d.span(), Span::new(13, 14));
    let d = only_error("<behavior>\n  <slot delta=\"1");
    assert_eq!(d.message, "malformed XML: attribute value is never closed with `\"`");
    let (root, _) = parse("<a>&b</a>");
    assert_eq!(root.map(|r| r.name).as_deref(), Some("a"));
    let d = only_error("<a>&b</a>");
    assert_eq!((d.code, d.span().start), (XML, 3));
    assert_eq!(only_error("<a v=1/>").code, XML);
    assert_eq!(only_error(r#"<a v="&1;"/>"#).code, XML);
    assert_eq!(only_error(r#"<a v="&#0;"/>"#).code, XML);
    assert_eq!(only_error(r#"<a v="a & b"/>"#).code, XML);
}

#[test]
fn a_duplicate_attribute_labels_both() {
    let src = r#"<a v="1" v="2"/>"#;
    let d = only_error(src);
    assert_eq!(d.code, DUPLICATE_ATTR);
    assert_eq!(d.labels.len(), 2);
    assert_eq!(d.labels[0].span, Span::new(9, 10));
    assert_eq!(d.labels[1].span, Span::new(3, 4));
}

#[test]
fn an_element_never_closed_is_labelled_at_its_start_tag() {
    let src = "<behavior>\n  <slot delta=\"1\">\n    <move id=\"1\"/>\n";
    let (root, diags) = parse(src);
    assert_eq!(codes(&diags), [UNCLOSED, UNCLOSED]);
    assert_eq!(diags[0].message, "`<slot>` is never closed");
    assert_eq!(&src[diags[0].span().range()], "<slot delta=\"1\">");
    assert_eq!(diags[1].message, "`<behavior>` is never closed");
    let root = root.unwrap();
    assert_eq!(root.children[0].children.len(), 1);
}

#[test]
fn a_mismatched_end_tag_labels_both_tags_and_recovers() {
    let src = "<behavior><slot></slto></behavior>";
    let (root, diags) = parse(src);
    assert_eq!(codes(&diags), [MISMATCHED]);
    assert_eq!(&src[diags[0].labels[0].span.range()], "</slto>");
    assert_eq!(&src[diags[0].labels[1].span.range()], "<slot>");
    assert_eq!(root.unwrap().children.len(), 1);
    let (root, diags) = parse("<behavior></slot></behavior>");
    assert_eq!(codes(&diags), [MISMATCHED]);
    assert!(root.is_some());
}

#[test]
fn an_end_tag_of_an_outer_element_is_reported_at_the_elements_left_open() {
    let src = "<behavior>\n  <slot delta=\"1\">\n    <move id=\"1\"/>\n</behavior>";
    let (root, diags) = parse(src);
    assert_eq!(codes(&diags), [UNCLOSED]);
    let d = &diags[0];
    assert_eq!(d.message, "`<slot>` is never closed");
    assert_eq!(&src[d.labels[0].span.range()], "<slot delta=\"1\">");
    assert_eq!(&src[d.labels[1].span.range()], "</behavior>");
    assert_eq!(d.labels[1].message, "`</behavior>` comes while `<slot>` is still open");
    assert_eq!(d.help.as_deref(), Some("close it with `</slot>` before `</behavior>`"));
    assert_eq!(root.unwrap().children[0].children.len(), 1);
    // A `<move>` missing its `/`, and every element opened after the one the end tag names.
    let src = "<behavior><slot><move id=\"1\"></behavior>";
    let (_, diags) = parse(src);
    let got: Vec<_> = diags.iter().map(|d| (d.code, &src[d.span().range()], d.help.as_deref().unwrap())).collect();
    assert_eq!(
        got,
        [
            (UNCLOSED, "<slot>", "close it with `</slot>` before `</behavior>`"),
            (UNCLOSED, "<move id=\"1\">", "end this start tag with `/>`, or close it with `</move>` before `</behavior>`"),
        ]
    );
}

#[test]
fn content_after_the_root_and_a_missing_root_are_errors() {
    assert_eq!(only_error("<a/><b/>").code, AFTER_ROOT);
    assert_eq!(only_error("<a/> x").code, AFTER_ROOT);
    assert_eq!(only_error("x <a/>").code, AFTER_ROOT);
    assert_eq!(only_error("<a/></a>").code, MISMATCHED);
    let (root, diags) = parse("<?xml version=\"1.0\"?>\n<!-- nothing -->\n");
    assert!(root.is_none());
    assert_eq!(codes(&diags), [NO_ROOT]);
    let (root, diags) = parse("<a/><b/>");
    assert_eq!(root.unwrap().name, "a");
    assert_eq!(diags.len(), 1);
}

#[test]
fn nesting_deeper_than_the_limit_is_refused() {
    let ok_depth = "<a>".repeat(MAX_DEPTH) + &"</a>".repeat(MAX_DEPTH);
    assert!(parse(&ok_depth).1.is_empty());
    let deep = "<a>".repeat(100_000);
    let (root, diags) = parse(&deep);
    assert_eq!(codes(&diags), [TOO_DEEP]);
    assert!(root.is_some());
}

#[test]
fn external_dtds_and_entities_are_refused() {
    let d = only_error(r#"<!DOCTYPE b SYSTEM "file:///etc/passwd"><b/>"#);
    assert_eq!(d.code, EXTERNAL);
    let src = r#"<!DOCTYPE b [<!ENTITY x SYSTEM "file:///etc/passwd">]><b v="&x;"/>"#;
    let (root, diags) = parse(src);
    assert_eq!(codes(&diags), [EXTERNAL]);
    let v = root.unwrap().attrs[0].clone();
    assert_eq!(v.value.text, "&x;");
    assert_eq!(v.undeclared.len(), 1);
    let d = only_error(r#"<!DOCTYPE b PUBLIC "-//x//y" "http://example.com/x.dtd"><b/>"#);
    assert_eq!(d.code, EXTERNAL);
    // A robot's entity file is named, not read: no diagnostic, and its entities stay undeclared
    // (the joints are resolved by name, later); any other name is refused.
    let (root, diags) = parse(r#"<!DOCTYPE behavior SYSTEM "../../docs/schema/nao.ent"><behavior v="&LKnee;"/>"#);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(root.unwrap().attrs[0].undeclared.len(), 1);
    assert_eq!(only_error(r#"<!DOCTYPE b SYSTEM "nao.dtd"><b/>"#).code, EXTERNAL);
    assert_eq!(only_error(r#"<!DOCTYPE b PUBLIC "x" "nao.ent"><b/>"#).code, EXTERNAL);
}

#[test]
fn parameter_entities_are_unsupported() {
    let (_, diags) = parse(r#"<!DOCTYPE b [<!ENTITY % p "x"> %p;]><b/>"#);
    assert_eq!(codes(&diags), [UNSUPPORTED_DTD, UNSUPPORTED_DTD]);
    assert_eq!(only_error(r#"<!DOCTYPE b [<!ENTITY e "%p;">]><b/>"#).code, UNSUPPORTED_DTD);
}

#[test]
fn a_recursive_entity_is_reported_with_its_chain() {
    let src = r#"<!DOCTYPE b [<!ENTITY a "x&b;"><!ENTITY b "&a;">]><b v="&a;"/>"#;
    let d = only_error(src);
    assert_eq!(d.code, RECURSIVE);
    assert_eq!(d.help.as_deref(), Some("the chain `a` → `b` → `a` never ends"));
    assert_eq!(&src[d.labels[1].span.range()], "a");
    assert_eq!(only_error(r#"<!DOCTYPE b [<!ENTITY a "&a;">]><b v="&a;"/>"#).code, RECURSIVE);
}

#[test]
fn entity_nesting_is_limited_to_sixteen() {
    let chain = |n: usize| {
        let mut dtd = String::from("<!DOCTYPE b [<!ENTITY e0 \"1\">");
        for i in 1..n {
            dtd.push_str(&format!("<!ENTITY e{i} \"&e{};\">", i - 1));
        }
        format!("{dtd}]><b v=\"&e{};\"/>", n - 1)
    };
    let (root, diags) = parse(&chain(MAX_ENTITY_DEPTH));
    assert!(diags.is_empty(), "{diags:#?}");
    assert_eq!(root.unwrap().attrs[0].value.text, "1");
    assert_eq!(only_error(&chain(MAX_ENTITY_DEPTH + 1)).code, LIMIT);
}

#[test]
fn a_billion_laughs_bomb_fails_fast() {
    let mut dtd = String::from("<!DOCTYPE lolz [<!ENTITY lol \"lol\">");
    for i in 1..10 {
        let prev = if i == 1 { "lol".to_string() } else { format!("lol{}", i - 1) };
        dtd.push_str(&format!("<!ENTITY lol{i} \"{}\">", format!("&{prev};").repeat(10)));
    }
    let src = format!("{dtd}]><lolz v=\"&lol9;\">&lol9;</lolz>");
    let started = Instant::now();
    let (root, diags) = parse(&src);
    assert!(started.elapsed() < Duration::from_secs(1));
    assert_eq!(codes(&diags), [LIMIT, LIMIT]);
    assert!(root.unwrap().attrs[0].value.text.len() < 100);
}

#[test]
fn a_fan_of_empty_entities_is_bounded_too() {
    let mut dtd = String::from("<!DOCTYPE b [<!ENTITY z \"\">");
    for i in 1..8 {
        let prev = if i == 1 { "z".to_string() } else { format!("z{}", i - 1) };
        dtd.push_str(&format!("<!ENTITY z{i} \"{}\">", format!("&{prev};").repeat(100)));
    }
    let src = format!("{dtd}]><b v=\"&z7;\"/>");
    let started = Instant::now();
    assert_eq!(only_error(&src).code, LIMIT);
    assert!(started.elapsed() < Duration::from_secs(1));
}

#[test]
fn the_document_expansion_budget_is_shared_by_all_values() {
    let big = "x".repeat(60 << 10);
    let uses = "<m v=\"&big;\"/>".repeat(20);
    let src = format!("<!DOCTYPE b [<!ENTITY big \"{big}\">]><b>{uses}</b>");
    let (root, diags) = parse(&src);
    assert_eq!(codes(&diags), [LIMIT]);
    let expanded = root.unwrap().children.iter().filter(|m| m.attrs[0].value.text.len() > 1000).count();
    assert_eq!(expanded, MAX_EXPANSION_BYTES / (60 << 10));
}

#[test]
fn the_thesis_misprinted_internal_subset_end_gets_a_hint() {
    let src = "<!DOCTYPE joints [\n  <!ENTITY LKnee \" 8\" >\n>]\n<behavior/>";
    let (root, diags) = parse(src);
    assert!(root.is_none());
    assert_eq!(codes(&diags), [XML]);
    assert_eq!(diags[0].help.as_deref(), Some("the internal subset ends with `]>`, not `>]`"));
}

#[test]
fn a_doctype_after_the_root_is_an_error() {
    assert_eq!(only_error("<a><!DOCTYPE a></a>").code, XML);
}

fn corpus(path: &str) -> String {
    let file = format!("{}/tests/data/fcpcodebase/{path}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("reading {file}: {e}"))
}

#[test]
fn a_corpus_file_reads_cleanly() {
    let src = corpus("r0/Kick_Motion.xml");
    let root = ok(&src);
    assert_eq!(root.name, "behavior");
    assert_eq!(root.children.len(), 2);
    assert_eq!(root.children[0].children.len(), 7);
    assert_eq!(&src[root.children[1].children[0].attr("angle").unwrap().value_span.range()], "-45");
}

#[test]
fn every_truncation_of_a_corpus_file_gives_diagnostics_not_panics() {
    let src = corpus("r0/Kick_Motion.xml");
    for end in (0..src.len()).filter(|&e| src.is_char_boundary(e)) {
        let (_, diags) = parse(&src[..end]);
        if end > 0 && !src[..end].trim_end().ends_with("</behavior>") {
            assert!(diags.iter().any(Diag::is_error), "no error for a file cut at byte {end}");
        }
        for d in &diags {
            assert!(d.span().end <= end, "span {:?} past the end {end}", d.span());
        }
    }
}
