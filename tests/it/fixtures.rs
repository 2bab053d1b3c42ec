//! Fixtures: tests/fixtures/<lang>/{pass,fail}/<case>.*, found by walking the folder. Each states
//! the diagnostics it must produce in its `expect:` header; every fail fixture also has an insta
//! snapshot of its source and rendered diagnostics.

use crate::support::*;
use mdlc::driver::Options;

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

#[test]
fn fail_fixtures_render_as_snapshotted() {
    insta::glob!("../fixtures", "*/fail/*", |path| {
        let src = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
        let robot = expectation(&src).and_then(|e| e.robot).map_or_else(nao, |r| crate::support::named_robot(&r));
        let checked = check_file(path, &robot, &Options::default());
        let name = rel(path);
        insta::assert_snapshot!(format!("----- SOURCE\n{}\n----- DIAGNOSTICS\n{}", checked.src, render(&name, &checked.src, &checked.diags)));
    });
}
