//! Fixtures: tests/fixtures/<lang>/{pass,fail}/<case>.*, found by walking the folder. Each states
//! the diagnostics it must produce in its `expect:` header; every fail fixture also has an insta
//! snapshot of its source and rendered diagnostics. The space files of tests/fixtures/space/fail/
//! (`mdlc optimize --space`) are read against tests/fixtures/space/pass/params.xml.

use crate::support::*;
use mdlc::driver::Options;
use std::path::Path;

const EXTS: &[&str] = &["xml", "step"];

#[test]
fn every_fixture_produces_exactly_its_expected_diagnostics() {
    let all = files(&root().join("tests/fixtures"), EXTS);
    assert!(all.len() >= 20, "expected the fixture folders to hold fixtures, found {}", all.len());
    let mut failures = Vec::new();
    for path in &all {
        let src = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
        // An empty file has no room for a header: it expects the one error an empty file gives.
        let empty = src.trim_start_matches('\u{feff}').trim().is_empty();
        let expect = if empty { Some(Expect { codes: vec!["error mdl::syntax::empty_file".into()], robot: None }) } else { expectation(&src) };
        let Some(expect) = expect else {
            failures.push(format!("{}: no `expect:` header", rel(path)));
            continue;
        };
        let robot = expect.robot.as_deref().map_or_else(nao, crate::support::named_robot);
        let checked = check_file(path, &robot, &Options::default());
        let got = codes(&checked.diags);
        let in_pass = rel(path).contains("/pass/");
        if in_pass && got.iter().any(|c| c.starts_with("error")) {
            failures.push(format!("{}: a pass fixture has errors: {got:?}", rel(path)));
        }
        if !in_pass && !got.iter().any(|c| c.starts_with("error")) && !expect.codes.iter().any(|c| c.starts_with("warning")) {
            failures.push(format!("{}: a fail fixture produced no error", rel(path)));
        }
        if got != expect.codes {
            failures.push(format!("{}: expected {:?}, got {:?}\n{}", rel(path), expect.codes, got, render(&rel(path), &checked.src, &checked.diags)));
        }
    }
    assert!(failures.is_empty(), "{} fixture(s) wrong:\n{}", failures.len(), failures.join("\n"));
}

/// A space file's diagnostics against tests/fixtures/space/pass/params.xml, and their
/// rendering (the behavior's, then the space file's), as `mdlc optimize --space` shows them.
fn space_file(path: &Path) -> (Vec<String>, String) {
    let behavior = root().join("tests/fixtures/space/pass/params.xml");
    let bytes = std::fs::read(&behavior).unwrap();
    let params = mdlc::driver::preview(&bytes, Some(&nao()), &Options::default()).params.expect("params.xml declares parameters");
    let text = std::fs::read_to_string(path).unwrap();
    let e = mdlc::optimize::space::build(&params, Some(&text)).expect_err("a fail fixture's space cannot be built");
    let all: Vec<_> = e.behavior.iter().chain(&e.space_file).cloned().collect();
    let shown = render(&rel(&behavior), &String::from_utf8_lossy(&bytes), &e.behavior) + &render(&rel(path), &text, &e.space_file);
    (codes(&all), shown)
}

#[test]
fn every_space_fixture_produces_exactly_its_expected_diagnostics() {
    let all = files(&root().join("tests/fixtures/space/fail"), &["toml"]);
    assert!(all.len() >= 8, "expected a space fixture per mdl::space code, found {}", all.len());
    for path in &all {
        let src = std::fs::read_to_string(path).unwrap();
        let expect = expectation(&src).unwrap_or_else(|| panic!("{}: no `expect:` header", rel(path)));
        let (got, shown) = space_file(path);
        assert_eq!(got, expect.codes, "{}:\n{shown}", rel(path));
    }
}

#[test]
fn fail_fixtures_render_as_snapshotted() {
    insta::glob!("../fixtures", "*/fail/*", |path| {
        if path.extension().is_some_and(|e| e == "toml") {
            let (_, shown) = space_file(path);
            insta::assert_snapshot!(format!("----- SOURCE\n{}\n----- DIAGNOSTICS\n{shown}", std::fs::read_to_string(path).unwrap()));
            return;
        }
        let src = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
        let robot = expectation(&src).and_then(|e| e.robot).map_or_else(nao, |r| crate::support::named_robot(&r));
        let checked = check_file(path, &robot, &Options::default());
        let name = rel(path);
        insta::assert_snapshot!(format!("----- SOURCE\n{}\n----- DIAGNOSTICS\n{}", checked.src, render(&name, &checked.src, &checked.diags)));
    });
}
