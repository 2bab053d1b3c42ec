//! The FCPCodebase corpus (tests/data/fcpcodebase): every file must check without errors.

use crate::support::*;
use mdlc::driver::Options;

#[test]
fn every_corpus_file_checks_without_errors() {
    let all = files(&corpus(), &["xml"]);
    assert_eq!(all.len(), 19, "the corpus has 19 files");
    for path in all {
        let robot = robot_for(&path);
        let checked = check_file(&path, &robot, &Options::default());
        let errors: Vec<_> = checked.diags.iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{}:\n{}", path.display(), render(&rel(&path), &checked.src, &checked.diags));
        let motion = checked.motion.expect("a motion");
        assert!(!motion.phases.is_empty(), "{} has slots", path.display());
    }
}

#[test]
fn out_of_range_get_up_angles_are_clamped_with_a_warning() {
    // r0/Get_Up_Front.xml line 35 moves id 6 (left leg pitch, -25..100 degrees) to 265.17767.
    // One warning per target with --verbose (by default, one for the file: tests/it/cli_lints.rs).
    let path = corpus().join("r0/Get_Up_Front.xml");
    let checked = check_file(&path, &nao(), &Options { verbose: true, ..Options::default() });
    let line35 = checked.src.lines().take(34).map(|l| l.len() + 1).sum::<usize>();
    let d = checked.diags.iter().find(|d| d.code == "mdl::check::joint_limit_clamped" && d.span().start > line35).expect("a clamp warning on line 35");
    assert_eq!(mdlc::diag::line_col(&checked.src, d.span().start).0, 35);
    assert_eq!(d.message, "target 265.18° of `LThigh2` will be clamped to 100°");
}
