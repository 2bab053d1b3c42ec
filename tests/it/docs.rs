//! The docs stay true to the code: every diagnostic code the sources can emit is documented in
//! docs/diagnostics.md and has a fail fixture named after it, and the docs list no code that
//! does not exist.

use crate::support::*;
use std::collections::BTreeSet;

/// Every `"mdl::stage::name"` string literal in `text`.
fn codes_in(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("mdl::") {
        let tail = &rest[i..];
        let end = tail.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).unwrap_or(tail.len());
        let code = tail[..end].trim_end_matches(':');
        if code.matches("::").count() == 2 {
            out.insert(code.to_string());
        }
        rest = &tail[end..];
    }
    out
}

fn source_codes() -> BTreeSet<String> {
    let mut all = BTreeSet::new();
    for f in files(&root().join("src"), &["rs"]) {
        let text = std::fs::read_to_string(&f).unwrap();
        // Only string literals count: a code in a doc comment is not an emitted code.
        for code in codes_in(&text) {
            if text.contains(&format!("\"{code}\"")) {
                all.insert(code);
            }
        }
    }
    all
}

#[test]
fn every_emitted_code_is_documented_and_every_documented_code_exists() {
    let src = source_codes();
    assert!(src.len() > 50, "found only {} codes", src.len());
    let doc = codes_in(&std::fs::read_to_string(root().join("docs/diagnostics.md")).unwrap());
    let undocumented: Vec<_> = src.difference(&doc).collect();
    let stale: Vec<_> = doc.difference(&src).collect();
    assert!(undocumented.is_empty(), "codes missing from docs/diagnostics.md: {undocumented:?}");
    assert!(stale.is_empty(), "docs/diagnostics.md lists codes the sources never emit: {stale:?}");
}

#[test]
fn every_code_has_a_fail_fixture_named_after_it() {
    // A bug report and a file too large to keep as a fixture have none.
    let exempt = ["mdl::internal", "mdl::syntax::file_too_large"];
    let fixtures: BTreeSet<String> = files(&root().join("tests/fixtures"), &["xml", "step"])
        .iter()
        .filter(|p| rel(p).contains("/fail/"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let missing: Vec<_> = source_codes()
        .into_iter()
        .filter(|c| !exempt.contains(&c.as_str()))
        .filter(|c| !fixtures.contains(c.rsplit("::").next().unwrap()))
        .collect();
    assert!(missing.is_empty(), "codes without a fail fixture: {missing:?}");
}
