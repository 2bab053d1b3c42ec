//! Every file in examples/ checks clean, with no diagnostic at all (`mdlc check examples/`
//! prints 0 warnings; a warning a file accepts is allowed in the file, with the reason beside
//! it), names its robot, and carries no test header.

use crate::support::*;
use mdlc::driver::Options;

#[test]
fn every_example_checks_clean_and_names_its_robot() {
    let all = files(&root().join("examples"), &["xml", "step"]);
    assert!(all.len() >= 7, "examples/ holds the thesis examples, the walks and the kick; found {}", all.len());
    for path in all {
        let src = std::fs::read_to_string(&path).unwrap();
        assert!(!src.contains("expect:"), "{}: a shipped example carries no test header", rel(&path));
        // As `mdlc check FILE` does: for the robot the file names, which every example must.
        let bytes = std::fs::read(&path).unwrap();
        let (checked, robot) = mdlc::driver::check_for(&bytes, None, &Options::default());
        let (file, _) = mdlc::syntax::parse_file(&checked.src, None, None);
        let declared = mdlc::target::declared(file.as_ref(), &checked.directives, None, &mut Vec::new());
        assert_eq!(declared.map(|d| d.name), Some(robot.name.clone()), "{}: an example names its robot", rel(&path));
        assert!(checked.diags.is_empty(), "{}:\n{}", rel(&path), render(&rel(&path), &checked.src, &checked.diags));
        // What it allows, it says why on the next line.
        for allow in src.lines().enumerate().filter(|(_, l)| l.contains("mdlc: allow(")) {
            let next = src.lines().nth(allow.0 + 1).unwrap_or("");
            assert!(next.contains("Allowed:"), "{}: `{}` without its reason beside it", rel(&path), allow.1);
        }
    }
}
