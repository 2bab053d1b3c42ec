//! Hostile input: every case gets an error diagnostic and returns (no panic, no stack overflow).

use crate::support::*;
use mdlc::driver::{self, Options};

fn errors_of(bytes: &[u8]) -> Vec<String> {
    let checked = driver::check(bytes, &nao(), &Options::default());
    assert!(checked.diags.iter().all(|d| d.code != mdlc::diag::INTERNAL), "internal error on input");
    checked.diags.iter().filter(|d| d.is_error()).map(|d| d.code.to_string()).collect()
}

fn slot_with_angle(angle: &str) -> String {
    format!(r#"<behavior name="x" type="slot"><slot name="a" delta="200"><move id="8" angle="{angle}"/></slot></behavior>"#)
}

#[test]
fn truncating_a_behavior_anywhere_gives_diagnostics_not_panics() {
    let src = std::fs::read(root().join("examples/nao/kick.xml")).unwrap();
    for cut in 0..src.len() {
        let _ = errors_of(&src[..cut]);
    }
    assert!(!errors_of(&src[..src.len() / 2]).is_empty());
}

#[test]
fn malformed_and_unclosed_xml_is_an_error() {
    assert!(errors_of(b"<behavior type=\"slot\"><slot delta=\"1\">").contains(&"mdl::syntax::unclosed_element".to_string()));
    assert!(!errors_of(b"<behavior type=\"slot\"><slot delta=\"1\"></move></behavior>").is_empty());
    assert!(!errors_of(b"<behavior type=\"slot\" <slot>").is_empty());
    assert!(!errors_of(b"<").is_empty());
}

#[test]
fn invalid_utf8_is_reported_at_its_byte() {
    let mut src = slot_with_angle("1").into_bytes();
    src.insert(10, 0xff);
    let checked = driver::check(&src, &nao(), &Options::default());
    let d = checked.diags.iter().find(|d| d.code == "mdl::syntax::invalid_utf8").expect("invalid_utf8");
    assert_eq!(d.span().start, 10);
}

#[test]
fn a_literal_beyond_f64_is_an_error() {
    assert_eq!(errors_of(slot_with_angle("1e400").as_bytes()), ["mdl::syntax::number_out_of_range"]);
}

#[test]
fn ten_thousand_nested_parentheses_are_refused_without_overflowing_the_stack() {
    let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
    assert_eq!(errors_of(slot_with_angle(&deep).as_bytes()), ["mdl::syntax::expression_too_deep"]);
    let bars = format!("{}1{}", "|".repeat(10_000), "|".repeat(10_000));
    assert!(!errors_of(slot_with_angle(&bars).as_bytes()).is_empty());
    let long = vec!["1"; 10_000].join("+");
    assert_eq!(errors_of(slot_with_angle(&long).as_bytes()), ["mdl::syntax::expression_too_deep"]);
}

#[test]
fn a_fifty_megabyte_file_is_refused_up_front() {
    let mut big = slot_with_angle("1").into_bytes();
    big.resize(50 << 20, b' ');
    assert_eq!(errors_of(&big), ["mdl::syntax::file_too_large"]);
}

#[test]
fn entity_bombs_fail_fast() {
    let mut dtd = String::from("<!DOCTYPE b [<!ENTITY a0 \"1\">");
    for i in 1..12 {
        let prev = format!("&a{};", i - 1);
        dtd.push_str(&format!("<!ENTITY a{i} \"{}\">", prev.repeat(10)));
    }
    dtd.push_str("]>");
    let src = format!("{dtd}{}", slot_with_angle("&a11;"));
    assert!(errors_of(src.as_bytes()).contains(&"mdl::syntax::entity_expansion_limit".to_string()));
}

#[test]
fn external_entities_are_refused() {
    let src = format!("<!DOCTYPE b [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>{}", slot_with_angle("&x;"));
    assert!(errors_of(src.as_bytes()).contains(&"mdl::syntax::external_entity".to_string()));
}

#[test]
fn a_hundred_thousand_line_step_script_with_garbage_checks() {
    let mut s = String::new();
    for i in 0..100_000 {
        s.push_str(if i % 7 == 0 { "j8 -30 2 @@\n" } else { "j8 -30 2 j9 -30 2 g0.5\n" });
    }
    assert!(!errors_of(s.as_bytes()).is_empty());
}
