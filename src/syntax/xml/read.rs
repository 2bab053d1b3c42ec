//! The helpers the slot, Fourier and ODW readers share to read an element tree into their ASTs: the
//! root, the attributes and content an element may have, required attributes, expressions and
//! joint references in attributes, `<param>`.

use super::msg;
use super::{Attr, Element};
use crate::diag::Diag;
use crate::span::{MappedText, Span};
use crate::syntax::ast::{Expr, Flag, JointRef, ParamDecl, RobotName};

/// The behavior types a root's `type` may name.
const BEHAVIOR_TYPES: [&str; 3] = ["slot", "fourier", "odw"];

/// What a behavior's root says of itself, whatever its language.
pub(in crate::syntax) struct Header {
    /// The attribute that names the behavior (`name`, FCP's `description`), as written.
    pub name: Option<String>,
    pub robot: Option<RobotName>,
    pub mirror: Option<Flag>,
}

/// Reads the root of a behavior: checks that it is one ([`check_root`]; `None` if not, and
/// nothing more is read), that it has no attribute outside `allowed` and no text, and reads its
/// name (attribute `name_attr`), `robot` and `mirror`.
pub(in crate::syntax) fn read_header(root: &Element, allowed: &[&str], name_attr: &str, diags: &mut Vec<Diag>) -> Option<Header> {
    if !check_root(root, diags) {
        return None;
    }
    check_attrs(root, allowed, diags);
    no_text(root, diags);
    let name = root.attr(name_attr).map(|a| a.value.text.clone());
    Some(Header { name, robot: robot_attr(root), mirror: mirror_attr(root, diags) })
}

/// Checks that the root is `<behavior>` and that its `type`, if any, is one of [`BEHAVIOR_TYPES`].
/// False if the root is something else (nothing more is read).
fn check_root(root: &Element, diags: &mut Vec<Diag>) -> bool {
    if root.name != "behavior" {
        diags.push(msg::unexpected_root(root));
        return false;
    }
    if let Some(ty) = root.attr("type") {
        let t = ty.value.text.trim();
        if !BEHAVIOR_TYPES.contains(&t) {
            diags.push(msg::unknown_behavior_type(t, ty.value_span, &BEHAVIOR_TYPES));
        }
    }
    true
}

/// The root's `robot="NAME"`, the robot the behavior is written for (checked when lowering).
fn robot_attr(root: &Element) -> Option<RobotName> {
    root.attr("robot").map(|a| RobotName { name: a.value.text.trim().to_string(), span: a.value_span })
}

/// The root's `mirror="true|false"`; another value is an error.
fn mirror_attr(root: &Element, diags: &mut Vec<Diag>) -> Option<Flag> {
    let a = root.attr("mirror")?;
    let on = match a.value.text.trim() {
        "true" | "1" => true,
        "false" | "0" => false,
        other => {
            diags.push(msg::invalid_mirror(other, a.value_span));
            return None;
        }
    };
    Some(Flag { on, span: a.value_span })
}

/// Warns about each attribute of `el` that is not in `allowed`.
pub(in crate::syntax) fn check_attrs(el: &Element, allowed: &[&str], diags: &mut Vec<Diag>) {
    for a in el.attrs.iter().filter(|a| !allowed.contains(&a.name.as_str())) {
        diags.push(msg::unknown_attribute(el, a, allowed));
    }
}

/// Warns about text inside `el`, which takes none, and about its children, which it takes none of.
pub(in crate::syntax) fn no_content(el: &Element, diags: &mut Vec<Diag>) {
    no_text(el, diags);
    no_children(el, diags);
}

/// Warns about each child of `el`, an element that holds none: nothing of the motion is lost by
/// ignoring it (unlike [`unknown_element`]).
pub(in crate::syntax) fn no_children(el: &Element, diags: &mut Vec<Diag>) {
    for c in &el.children {
        diags.push(msg::ignored_child(c, el));
    }
}

/// Warns about text inside `el`, which holds only elements.
pub(in crate::syntax) fn no_text(el: &Element, diags: &mut Vec<Diag>) {
    if let Some(text) = &el.text {
        diags.push(msg::ignored_text(el, first_words(text)));
    }
}

/// The span of the first non-blank line of `text` (text between child elements spans them all).
fn first_words(text: &MappedText) -> Span {
    let t = &text.text;
    let start = t.len() - t.trim_start().len();
    let line = t[start..].find('\n').map_or(t.len(), |i| start + i);
    let end = start + t[start..line].trim_end().len();
    text.span(start..end)
}

/// The child `el` of `parent` is not one of `allowed`: an error, since what it was meant to be (a
/// move, a slot, a sine) would be missing from the motion, which would run without it.
pub(in crate::syntax) fn unknown_element(el: &Element, parent: &str, allowed: &[&str], diags: &mut Vec<Diag>) {
    diags.push(msg::unknown_element(el, parent, allowed));
}

/// The attribute `name` of `el`, or an error saying it is required (`help` says what to write).
pub(in crate::syntax) fn required<'a>(el: &'a Element, name: &str, help: &str, diags: &mut Vec<Diag>) -> Option<&'a Attr> {
    let a = el.attr(name);
    if a.is_none() {
        diags.push(msg::missing_attribute(el, name, help));
    }
    a
}

/// The expression in `attr`; references to undeclared entities are errors (did you mean one of
/// `entities`, the declared ones).
pub(in crate::syntax) fn expr_of(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> Option<Expr> {
    if !undeclared_errors(attr, entities, diags) || attr.broken {
        return None;
    }
    let (e, d) = crate::syntax::expr::parse(&attr.value);
    diags.extend(d);
    e
}

/// Reports each undeclared entity in `attr`; true if there were none.
fn undeclared_errors(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> bool {
    for (name, span) in &attr.undeclared {
        diags.push(msg::undeclared_in_value(name, *span, entities));
    }
    attr.undeclared.is_empty()
}

/// The expression in the optional attribute `name` of `el`.
pub(in crate::syntax) fn expr_attr(el: &Element, name: &str, entities: &[String], diags: &mut Vec<Diag>) -> Option<Expr> {
    el.attr(name).and_then(|a| expr_of(a, entities, diags))
}

/// The expression written as the text of `el` (`<delta>0.4</delta>`); `what` says what it is.
pub(in crate::syntax) fn text_expr(el: &Element, what: &str, diags: &mut Vec<Diag>) -> Option<Expr> {
    let Some(text) = &el.text else {
        diags.push(msg::empty_expression(el, what));
        return None;
    };
    let (e, d) = crate::syntax::expr::parse(text);
    diags.extend(d);
    e
}

/// A joint reference: the trimmed value, or the entity name for a whole-value reference to an
/// entity the DTD does not declare (resolved against the robot later). Undeclared entities in a
/// longer value are errors.
pub(in crate::syntax) fn joint_ref(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> JointRef {
    if let (Some(name), [(_, span)]) = (&attr.entity, attr.undeclared.as_slice()) {
        return JointRef { text: name.clone(), span: *span, entity: Some(name.clone()) };
    }
    undeclared_errors(attr, entities, diags);
    let text = &attr.value.text;
    let start = text.len() - text.trim_start().len();
    let end = text.trim_end().len().max(start);
    let span = if start < end { attr.value.span(start..end) } else { attr.value_span };
    JointRef { text: text[start..end].to_string(), span, entity: attr.entity.clone() }
}

/// Reads `<param name="A1" value="57.18" min="45" max="60"/>` into `params`.
pub(in crate::syntax) fn read_param(el: &Element, entities: &[String], params: &mut Vec<ParamDecl>, diags: &mut Vec<Diag>) {
    check_attrs(el, &super::schema::PARAM, diags);
    no_content(el, diags);
    let Some(name_attr) = required(el, "name", "add `name=\"A1\"`: the parameter is then `$A1`", diags) else { return };
    let value_attr = required(el, "value", "add `value=\"...\"`: the parameter's default", diags);
    let name = name_attr.value.text.trim();
    let name_span = joint_ref(name_attr, entities, diags).span;
    let mut chars = name.chars();
    let is_ident = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !is_ident {
        diags.push(msg::invalid_param_name(name, name_span));
        return;
    }
    if let Some(first) = params.iter().find(|p| p.name == name) {
        diags.push(msg::duplicate_param(name, name_span, first.name_span));
        return;
    }
    params.push(ParamDecl {
        name: name.to_string(),
        name_span,
        value: value_attr.and_then(|a| expr_of(a, entities, diags)),
        min: expr_attr(el, "min", entities, diags),
        max: expr_attr(el, "max", entities, diags),
        span: el.span,
    });
}
