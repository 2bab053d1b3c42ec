//! Step script (seed Appendix C.1): logos lexer + lalrpop parser (grammar/step.lalrpop). STUB.

use super::ast::StepScript;
use crate::diag::Diag;

pub fn parse(src: &str) -> (StepScript, Vec<Diag>) {
    let _ = src;
    todo!("step parser")
}
