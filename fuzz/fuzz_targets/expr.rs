//! ArithExpression: parse arbitrary text; the printed tree must parse back to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mdlc::syntax::expr;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else { return };
    let (tree, diags) = expr::parse_str(src);
    assert!(diags.iter().all(|d| d.code != mdlc::diag::INTERNAL));
    if let Some(tree) = tree {
        let printed = expr::print(&tree);
        let (again, diags) = expr::parse_str(&printed);
        assert!(diags.is_empty(), "printed form `{printed}` does not parse");
        assert_eq!(expr::print(&again.expect("a tree")), printed);
    }
});
