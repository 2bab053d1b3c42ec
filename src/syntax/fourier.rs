//! The Fourier XML (seed C.3): element tree → `ast::FourierBehavior`. STUB.

use super::ast::FourierBehavior;
use super::xml::Element;
use crate::diag::Diag;

pub fn read(root: &Element, diags: &mut Vec<Diag>) -> FourierBehavior {
    let _ = (root, diags);
    todo!("fourier reader")
}
