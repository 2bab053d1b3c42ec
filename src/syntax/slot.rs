//! The slot XML (seed C.2) and the FCP dialect: element tree → `ast::SlotBehavior`. STUB.

use super::ast::{Dialect, SlotBehavior};
use super::xml::Element;
use crate::diag::Diag;

pub fn detect_dialect(root: &Element) -> Dialect {
    if root.attr("type").is_none() && (root.attr("auto_head").is_some() || root.attr("description").is_some()) {
        Dialect::Fcp
    } else {
        Dialect::Seed
    }
}

pub fn read(root: &Element, dialect: Dialect, diags: &mut Vec<Diag>) -> SlotBehavior {
    let _ = (root, dialect, diags);
    todo!("slot reader")
}
