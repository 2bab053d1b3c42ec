//! Every file in examples/ checks with exactly the diagnostics its header expects (warnings only:
//! `mdlc check` exits 0 on every example).

use crate::support::*;
use mdlc::driver::Options;
use mdlc::robot::Robot;

#[test]
fn every_example_checks_with_exactly_the_warnings_its_header_expects() {
    let all = files(&root().join("examples"), &["xml", "step"]);
    assert!(all.len() >= 7, "examples/ holds the thesis examples, the walks and the kick; found {}", all.len());
    for path in all {
        let src = std::fs::read_to_string(&path).unwrap();
        let expect = expectation(&src).unwrap_or_else(|| panic!("{}: no `expect:` header", rel(&path)));
        assert!(expect.codes.iter().all(|c| c.starts_with("warning")), "{}: an example may only expect warnings", rel(&path));
        let robot = expect.robot.as_deref().map_or_else(nao, |r| Robot::builtin(r).expect("example robot"));
        let checked = check_file(&path, &robot, &Options::default());
        assert_eq!(codes(&checked.diags), expect.codes, "{}:\n{}", rel(&path), render(&rel(&path), &checked.src, &checked.diags));
    }
}
