//! The helpers the slot and Fourier printers share: escaping, attributes, joint references and
//! the DOCTYPE declaring their entities, `<param>` lines; and, for tests, removing spans.

#[cfg(test)]
use crate::span::Span;
use crate::syntax::ast::{Expr, JointRef, ParamDecl};

/// Escapes `s` for a double-quoted attribute value or text.
pub(in crate::syntax) fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;")
}

/// An attribute ` name="value"` for the printers.
pub(in crate::syntax) fn print_attr(out: &mut String, name: &str, value: &str) {
    out.push_str(&format!(" {name}=\"{}\"", escape(value)));
}

/// ` name="expr"` when there is an expression.
pub(in crate::syntax) fn print_expr_attr(out: &mut String, name: &str, e: &Option<Expr>) {
    if let Some(e) = e {
        print_attr(out, name, &crate::syntax::expr::print(e));
    }
}

/// A joint reference as an attribute value: `&name;` for an entity, which is declared in the
/// DOCTYPE (see [`print_doctype`]) when it had a value.
pub(in crate::syntax) fn print_joint(out: &mut String, name: &str, j: &JointRef) {
    match &j.entity {
        Some(e) => out.push_str(&format!(" {name}=\"&{e};\"")),
        None => print_attr(out, name, &j.text),
    }
}

/// A DOCTYPE declaring the entities that `joints` were read through, if any had a value.
pub(in crate::syntax) fn print_doctype<'a>(joints: impl Iterator<Item = &'a JointRef>) -> String {
    let mut decls: Vec<(&str, &str)> = Vec::new();
    for j in joints {
        if let Some(e) = &j.entity {
            if *e != j.text && !decls.iter().any(|(n, _)| n == e) {
                decls.push((e, &j.text));
            }
        }
    }
    if decls.is_empty() {
        return String::new();
    }
    let mut out = String::from("<!DOCTYPE behavior [\n");
    for (name, value) in decls {
        out.push_str(&format!("  <!ENTITY {name} \"{}\">\n", escape(value).replace('%', "&#37;")));
    }
    out.push_str("]>\n");
    out
}

/// `<param .../>` lines.
pub(in crate::syntax) fn print_params(out: &mut String, params: &[ParamDecl]) {
    for p in params {
        out.push_str("  <param");
        print_attr(out, "name", &p.name);
        print_expr_attr(out, "value", &p.value);
        print_expr_attr(out, "min", &p.min);
        print_expr_attr(out, "max", &p.max);
        out.push_str("/>\n");
    }
}

/// `e` with every span set to the default, for comparing trees read from different text.
#[cfg(test)]
pub(in crate::syntax) fn unspan(e: &mut Expr) {
    use crate::syntax::ast::ExprKind;
    e.span = Span::default();
    match &mut e.kind {
        ExprKind::Neg(x) | ExprKind::Abs(x) => unspan(x),
        ExprKind::Binary(_, a, b) => {
            unspan(a);
            unspan(b);
        }
        ExprKind::Call { name_span, args, .. } => {
            *name_span = Span::default();
            args.iter_mut().for_each(unspan);
        }
        _ => {}
    }
}

#[cfg(test)]
pub(in crate::syntax) fn unspan_params(params: &mut [ParamDecl]) {
    for p in params {
        p.name_span = Span::default();
        p.span = Span::default();
        p.value.iter_mut().chain(&mut p.min).chain(&mut p.max).for_each(unspan);
    }
}
