//! ArithExpression: logos lexer + lalrpop parser (grammar/expr.lalrpop). STUB, being written.

use super::ast::Expr;
use crate::diag::Diag;
use crate::span::MappedText;

/// Parses one expression; spans in the result and in the diagnostics point into the file through
/// `text`'s map. `None` when the text is not an expression (the diagnostics say why).
pub fn parse(text: &MappedText) -> (Option<Expr>, Vec<Diag>) {
    let _ = text;
    todo!("expression parser")
}
