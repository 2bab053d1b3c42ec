//! The wording of every diagnostic of the XML layer: the element tree, the DTD and entity
//! expansion, quick-xml's errors, and the readers of slot and Fourier files (the helpers of
//! `read.rs` and the few checks of `slot.rs` and `fourier.rs` of their own).

use super::entities::ExpandError;
use super::{Attr, Element, MAX_DEPTH, MAX_ENTITY_DEPTH, MAX_EXPANSION_BYTES, MAX_VALUE_BYTES};
use crate::diag::{did_you_mean, Diag};
use crate::span::Span;
use quick_xml::errors::{Error as QxError, IllFormedError, SyntaxError};
use quick_xml::events::attributes::AttrError;

pub const XML: &str = "mdl::syntax::xml";
pub const UNCLOSED: &str = "mdl::syntax::unclosed_element";
pub const MISMATCHED: &str = "mdl::syntax::mismatched_tag";
pub const AFTER_ROOT: &str = "mdl::syntax::content_after_root";
pub const NO_ROOT: &str = "mdl::syntax::no_root";
pub const TOO_DEEP: &str = "mdl::syntax::too_deep";
pub const DUPLICATE_ATTR: &str = "mdl::syntax::duplicate_attribute";
pub const EXTERNAL: &str = "mdl::syntax::external_entity";
pub const UNSUPPORTED_DTD: &str = "mdl::syntax::unsupported_dtd";
pub const RECURSIVE: &str = "mdl::syntax::recursive_entity";
pub const LIMIT: &str = "mdl::syntax::entity_expansion_limit";
/// An undeclared entity where no joint name may stand (text here; numeric attributes in the
/// readers of slot and Fourier files).
pub const UNKNOWN_ENTITY: &str = "mdl::syntax::unknown_entity";

pub const MISSING_ATTRIBUTE: &str = "mdl::syntax::missing_attribute";
pub const UNKNOWN_ELEMENT: &str = "mdl::syntax::unknown_element";
pub const IGNORED_ELEMENT: &str = "mdl::syntax::ignored_element";
pub const UNKNOWN_ATTRIBUTE: &str = "mdl::syntax::unknown_attribute";
pub const UNEXPECTED_TEXT: &str = "mdl::syntax::unexpected_text";
pub const UNEXPECTED_ROOT: &str = "mdl::syntax::unexpected_root";
pub const UNKNOWN_BEHAVIOR_TYPE: &str = "mdl::syntax::unknown_behavior_type";
pub const INVALID_PARAM_NAME: &str = "mdl::syntax::invalid_param_name";
pub const DUPLICATE_PARAM: &str = "mdl::syntax::duplicate_param";
pub const INVALID_FLAG: &str = "mdl::syntax::invalid_flag";
pub const EMPTY_EXPRESSION: &str = "mdl::syntax::empty_expression";
pub const CONFLICTING_ATTRIBUTES: &str = "mdl::syntax::conflicting_attributes";

// ---------------------------------------------------------------------------------------------
// The element tree

/// A quick-xml error in readable words.
pub fn quick_xml_error(e: &QxError, span: Span) -> Diag {
    let (message, label): (String, &str) = match e {
        QxError::Syntax(s) => match s {
            SyntaxError::InvalidBangMarkup => ("unknown markup after `<!`".into(), "expected `<!--`, `<![CDATA[` or `<!DOCTYPE`"),
            SyntaxError::UnclosedPI => ("processing instruction is never closed with `?>`".into(), "opened here"),
            SyntaxError::UnclosedXmlDecl => ("XML declaration is never closed with `?>`".into(), "opened here"),
            SyntaxError::UnclosedComment => ("comment is never closed with `-->`".into(), "opened here"),
            SyntaxError::UnclosedDoctype => ("DOCTYPE is never closed with `>`".into(), "opened here"),
            SyntaxError::UnclosedCData => ("CDATA section is never closed with `]]>`".into(), "opened here"),
            SyntaxError::UnclosedTag => ("tag is never closed with `>`".into(), "this tag"),
            SyntaxError::UnclosedSingleQuotedAttributeValue => ("attribute value is never closed with `'`".into(), "in this tag"),
            SyntaxError::UnclosedDoubleQuotedAttributeValue => ("attribute value is never closed with `\"`".into(), "in this tag"),
        },
        QxError::IllFormed(i) => match i {
            IllFormedError::UnclosedReference => ("`&` starts a reference that is never closed with `;`".into(), "here"),
            IllFormedError::MissingDeclVersion(_) => ("the XML declaration must start with `version`".into(), "here"),
            IllFormedError::UnknownVersion => ("unknown XML version; expected 1.0 or 1.1".into(), "here"),
            IllFormedError::MissingDoctypeName => ("the DOCTYPE has no root element name".into(), "expected a name"),
            other => (other.to_string(), "here"),
        },
        other => (other.to_string(), "here"),
    };
    Diag::error(XML, format!("malformed XML: {message}"), span, label)
}

/// A malformed attribute quick-xml reports (not a duplicate, reported by [`duplicate_attribute`]);
/// `span_at` gives the span of the offset in the tag that the error names.
pub fn attribute_error(err: &AttrError, span_at: impl FnOnce(usize) -> Span) -> Diag {
    let (message, at) = match *err {
        AttrError::ExpectedEq(at) => ("an attribute name must be followed by `=`", at),
        AttrError::ExpectedValue(at) => ("`=` must be followed by a quoted value", at),
        AttrError::UnquotedValue(at) => ("attribute values must be quoted with `\"` or `'`", at),
        AttrError::ExpectedQuote(at, _) => ("attribute value has no closing quote", at),
        AttrError::Duplicated(at, _) => ("attribute is given twice", at),
    };
    Diag::error(XML, format!("malformed XML: {message}"), span_at(at), "here")
}

pub fn decl_not_first(tag: Span) -> Diag {
    Diag::error(XML, "malformed XML: the XML declaration must be the very first thing in the file", tag, "not at the start")
        .with_help("move `<?xml ...?>` to the first line, before any comment or blank")
}

pub fn dashes_in_comment(tag: Span) -> Diag {
    Diag::error(XML, "malformed XML: a comment may not contain `--`", tag, "this comment")
        .with_help("XML comments end at the first `--`; write `-` or `- -` inside them")
}

pub fn misplaced_doctype(tag: Span) -> Diag {
    Diag::error(XML, "a DOCTYPE must come once, before the root element", tag, "misplaced DOCTYPE")
        .with_help("move the DOCTYPE to the top of the file, after `<?xml ...?>`")
}

pub fn too_deep(tag: Span) -> Diag {
    Diag::error(TOO_DEEP, format!("elements are nested more than {MAX_DEPTH} deep"), tag, "too deep here")
        .with_help("behavior files nest three or four elements; check for missing end tags")
}

/// The end tag `</name>` at `tag` does not match the innermost open element `<open>`, whose start
/// tag is at `open_tag`.
pub fn mismatched_end_tag(name: &str, open: &str, tag: Span, open_tag: Span) -> Diag {
    Diag::error(MISMATCHED, format!("end tag `</{name}>` does not match the open element `<{open}>`"), tag, format!("expected `</{open}>`"))
        .with_label(open_tag, format!("`<{open}>` is opened here"))
}

pub fn end_tag_without_start(name: &str, tag: Span) -> Diag {
    Diag::error(MISMATCHED, format!("end tag `</{name}>` has no start tag"), tag, "nothing to close here")
}

/// `<el>` (start tag at `start_tag`) is still open when the end tag `</name>` (at `end_tag`)
/// closes an element around it; `empty`: nothing is inside it.
pub fn unclosed_before(el: &str, empty: bool, start_tag: Span, name: &str, end_tag: Span) -> Diag {
    let help = if empty {
        format!("end this start tag with `/>`, or close it with `</{el}>` before `</{name}>`")
    } else {
        format!("close it with `</{el}>` before `</{name}>`")
    };
    Diag::error(UNCLOSED, format!("`<{el}>` is never closed"), start_tag, "this start tag has no end tag")
        .with_label(end_tag, format!("`</{name}>` comes while `<{el}>` is still open"))
        .with_help(help)
}

/// `<el>` is still open at the end of the file.
pub fn never_closed(el: &str, start_tag: Span) -> Diag {
    Diag::error(UNCLOSED, format!("`<{el}>` is never closed"), start_tag, "this start tag has no end tag").with_help(format!("add `</{el}>`"))
}

pub fn no_root(end: Span) -> Diag {
    Diag::error(NO_ROOT, "the file has no root element", end, "expected an element").with_help("a behavior file is one `<behavior>` element")
}

/// `what` (text, a reference) outside the root element, before it or `after` it.
pub fn outside_root(span: Span, what: &str, after: bool) -> Diag {
    let message = if after { format!("{what} after the root element") } else { format!("{what} before the root element") };
    Diag::error(AFTER_ROOT, message, span, "outside the root element").with_help("a document is one root element; put everything inside it")
}

pub fn second_root(name: &str, tag: Span) -> Diag {
    Diag::error(AFTER_ROOT, format!("element `<{name}>` after the root element"), tag, "a second root element")
        .with_help("a document is one root element; put everything inside it")
}

/// A `<` at `lt` inside the start tag of `<name>`, which runs from `unclosed` up to it.
pub fn lt_in_tag(name: &str, lt: Span, unclosed: Span) -> Diag {
    Diag::error(XML, "malformed XML: `<` inside a tag", lt, "a new tag starts here")
        .with_label(unclosed, format!("`<{name}>` is not closed with `>`"))
        .with_help("close the previous tag with `>` or `/>`")
}

pub fn no_blank_between_attributes(at: Span) -> Diag {
    Diag::error(XML, "malformed XML: no blank between two attributes", at, "expected a blank here")
        .with_help("separate attributes with a space: `id=\"1\" angle=\"5\"`")
}

pub fn duplicate_attribute(key: &str, again: Span, first: Span) -> Diag {
    Diag::error(DUPLICATE_ATTR, format!("attribute `{key}` is given twice"), again, "given again here")
        .with_label(first, "first given here")
        .with_help("remove one of them")
}

// ---------------------------------------------------------------------------------------------
// References and entities

/// A malformed reference; `message` says what is wrong with it.
pub fn bad_reference(message: &'static str, span: Span) -> Diag {
    Diag::error(XML, format!("malformed XML: {message}"), span, "here").with_help("write `&amp;` for a literal `&`")
}

/// The undeclared entity `&name;` in text at `tag`; `declared` are the declared ones.
pub fn undeclared_in_text<'a>(name: &str, tag: Span, declared: impl IntoIterator<Item = &'a str>) -> Diag {
    Diag::error(UNKNOWN_ENTITY, format!("entity `{name}` is not declared"), tag, "unknown entity").with_suggestion(did_you_mean(name, declared))
}

/// The undeclared entity `inner` in the value of `name`, referenced in text at `tag`.
pub fn undeclared_inside(inner: &str, name: &str, tag: Span) -> Diag {
    Diag::error(UNKNOWN_ENTITY, format!("entity `{inner}` used in the value of `{name}` is not declared"), tag, "expanded here")
}

/// The undeclared entity `name` referenced at `span` in an attribute value; `entities` are the
/// declared ones.
pub fn undeclared_in_value(name: &str, span: Span, entities: &[String]) -> Diag {
    let d = Diag::error(UNKNOWN_ENTITY, format!("entity `{name}` is not declared"), span, "unknown entity");
    match did_you_mean(name, entities.iter().map(String::as_str)) {
        Some(s) => d.with_suggested_fix(Some(s), span, |s| format!("&{s};")),
        None => d.with_help(format!("declare it: `<!DOCTYPE behavior [ <!ENTITY {name} \"...\"> ]>`")),
    }
}

/// `&name;` at `span`, `len` bytes long, makes its value longer than [`MAX_VALUE_BYTES`].
pub fn value_too_long(name: &str, len: usize, span: Span) -> Diag {
    Diag::error(LIMIT, format!("entity expansion makes this value longer than {MAX_VALUE_BYTES} bytes"), span, format!("`&{name};` expands to {len} bytes"))
        .with_help("entities here name joints or numbers; a value this long is a mistake or an attack")
}

pub fn document_expansion_limit(span: Span) -> Diag {
    Diag::error(LIMIT, format!("entity expansion in this file exceeds {MAX_EXPANSION_BYTES} bytes"), span, "the limit is reached here")
        .with_help("entities here name joints or numbers; this much expansion is a mistake or an attack")
}

/// Why the entity `name` referenced at `span` (declared at `decl`) cannot be expanded.
pub(super) fn expand_error(e: &ExpandError, name: &str, span: Span, decl: Option<Span>) -> Diag {
    let d = match e {
        ExpandError::Cycle(chain) => {
            let chain: Vec<String> = chain.iter().map(|n| format!("`{n}`")).collect();
            Diag::error(RECURSIVE, format!("entity `{name}` refers to itself"), span, "recursive entity")
                .with_help(format!("the chain {} never ends", chain.join(" → ")))
        }
        ExpandError::TooDeep => Diag::error(LIMIT, format!("entity `{name}` nests references more than {MAX_ENTITY_DEPTH} deep"), span, "nested too deep")
            .with_help("entities here name joints or numbers; define them directly"),
        ExpandError::TooLong => Diag::error(LIMIT, format!("entity `{name}` expands to more than {MAX_VALUE_BYTES} bytes"), span, "expands too much")
            .with_help("entities here name joints or numbers; an expansion this large is a mistake or an attack"),
    };
    match decl {
        Some(decl) => d.with_label(decl, format!("`{name}` is declared here")),
        None => d,
    }
}

// ---------------------------------------------------------------------------------------------
// The DTD

pub fn doctype_without_name(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: the DOCTYPE has no root element name", here, "expected a name")
}

/// `SYSTEM` or `PUBLIC` at `keyword` in the DOCTYPE.
pub fn external_dtd(keyword: Span) -> Diag {
    Diag::error(EXTERNAL, "external DTDs are not supported", keyword, "external DTD refused")
        .with_help("mdlc never reads files or URLs named in a document; declare the entities inside `[ ... ]`, or name a robot's entity file (`SYSTEM \"nao.ent\"`, from `mdlc robot nao --entities`), whose joints mdlc knows")
}

pub fn subset_not_closed(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: the DTD internal subset is not closed with `]`", here, "expected `]>`")
}

pub fn text_after_doctype(span: Span) -> Diag {
    Diag::error(XML, "malformed XML: unexpected text at the end of the DOCTYPE", span, "not part of a DOCTYPE")
}

/// A comment in the internal subset without its `-->`.
pub fn subset_comment_not_closed(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: comment is never closed with `-->`", here, "here")
}

/// A processing instruction in the internal subset without its `?>`.
pub fn subset_pi_not_closed(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: processing instruction is never closed with `?>`", here, "here")
}

/// An `<!ELEMENT`, `<!ATTLIST` or `<!NOTATION` without its `>`.
pub fn declaration_not_closed(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: declaration is never closed with `>`", here, "here")
}

/// `%name;` between the declarations of the internal subset.
pub fn parameter_reference_in_subset(span: Span) -> Diag {
    Diag::error(UNSUPPORTED_DTD, "parameter entity references are not supported", span, "not supported")
        .with_help("declare general entities directly: `<!ENTITY LKnee \" 8\">`")
}

/// Something at `here` in the internal subset that is no declaration; `gt`: it is a `>` (the
/// thesis's misprinted `>]` end).
pub fn unexpected_in_subset(here: Span, gt: bool) -> Diag {
    let d = Diag::error(XML, "malformed XML: unexpected text in the DTD internal subset", here, "not a declaration");
    if gt {
        d.with_help("the internal subset ends with `]>`, not `>]`")
    } else {
        d.with_help("the internal subset holds `<!ENTITY name \"value\">` declarations")
    }
}

/// `<!ENTITY % name ...>`.
pub fn parameter_entity(span: Span) -> Diag {
    Diag::error(UNSUPPORTED_DTD, "parameter entities are not supported", span, "parameter entity")
        .with_help("declare a general entity instead: `<!ENTITY name \"value\">`")
}

pub fn entity_without_name(here: Span) -> Diag {
    Diag::error(XML, "malformed XML: `<!ENTITY` must be followed by a name", here, "expected a name")
}

pub fn external_entity(name: &str, span: Span) -> Diag {
    Diag::error(EXTERNAL, format!("external entity `{name}` is refused"), span, "external entity")
        .with_help(format!("mdlc never reads files or URLs named in a document; declare the value inline: `<!ENTITY {name} \"...\">`"))
}

pub fn entity_without_value(name: &str, here: Span) -> Diag {
    Diag::error(XML, format!("malformed XML: entity `{name}` has no quoted value"), here, "expected `\"value\"`")
}

pub fn entity_decl_not_closed(name: &str, here: Span) -> Diag {
    Diag::error(XML, format!("malformed XML: the declaration of `{name}` is not closed with `>`"), here, "expected `>`")
}

/// A `%` (at `percent`) in the value of an entity declaration.
pub fn parameter_reference_in_value(percent: Span) -> Diag {
    Diag::error(UNSUPPORTED_DTD, "parameter entity references are not supported", percent, "here")
        .with_help("write the text itself, or `&#37;` for a literal `%`")
}

// ---------------------------------------------------------------------------------------------
// The readers of slot and Fourier files

pub fn unexpected_root(root: &Element) -> Diag {
    Diag::error(UNEXPECTED_ROOT, format!("the root element is `<{}>`, not `<behavior>`", root.name), root.name_span, "expected `behavior`")
        .with_suggestion(did_you_mean(&root.name, ["behavior"]))
}

/// The root's `type` is `t` (at `span`), none of `known`.
pub fn unknown_behavior_type(t: &str, span: Span, known: &[&str]) -> Diag {
    Diag::error(UNKNOWN_BEHAVIOR_TYPE, format!("unknown behavior type `{t}`"), span, "expected `slot`, `fourier` or `odw`")
        .with_suggestion(did_you_mean(t, known.iter().copied()))
}

/// The root's `mirror` is `other`, not a truth value.
pub fn invalid_mirror(other: &str, span: Span) -> Diag {
    Diag::error(INVALID_FLAG, format!("`mirror` must be `true` or `false`, not `{other}`"), span, "not true or false")
        .with_help("`mirror=\"true\"` runs the behavior mirrored, left and right swapped (the robot's mirror table)")
}

/// A `0`/`1` attribute `a` (FCP's `auto_head`) holds `other`.
pub fn invalid_bit_flag(a: &Attr, other: &str) -> Diag {
    Diag::error(INVALID_FLAG, format!("`{}` must be `0` or `1`, not `{other}`", a.name), a.value_span, "not 0 or 1")
        .with_help("`auto_head=\"1\"` lets the runtime move the head during the behavior")
}

/// The attribute `a` of `el` is none of `allowed`.
pub fn unknown_attribute(el: &Element, a: &Attr, allowed: &[&str]) -> Diag {
    let d = Diag::warning(UNKNOWN_ATTRIBUTE, format!("unknown attribute `{}` on `<{}>`", a.name, el.name), a.name_span, "ignored");
    match did_you_mean(&a.name, allowed.iter().copied()) {
        Some(s) => d.with_suggested_fix(Some(s), a.name_span, str::to_string),
        None if allowed.is_empty() => d.with_help(format!("`<{}>` takes no attributes", el.name)),
        None => d.with_help(format!("`<{}>` takes {}", el.name, backticked(allowed))),
    }
}

/// The child `c` of `el`, an element that holds none.
pub fn ignored_child(c: &Element, el: &Element) -> Diag {
    Diag::warning(IGNORED_ELEMENT, format!("element `<{}>` inside `<{}>` is ignored", c.name, el.name), c.name_span, "ignored")
        .with_help(format!("`<{}>` holds no elements; remove this one", el.name))
}

/// Text (its first words at `span`) inside `el`, which holds only elements.
pub fn ignored_text(el: &Element, span: Span) -> Diag {
    Diag::warning(UNEXPECTED_TEXT, format!("text inside `<{}>` is ignored", el.name), span, "ignored")
}

/// The child `el` of `<parent>` is none of `allowed`.
pub fn unknown_element(el: &Element, parent: &str, allowed: &[&str]) -> Diag {
    let d = Diag::error(UNKNOWN_ELEMENT, format!("unknown element `<{}>` in `<{parent}>`", el.name), el.name_span, "unknown element");
    match did_you_mean(&el.name, allowed.iter().copied()) {
        Some(s) => d.with_suggestion(Some(s)),
        None => d.with_help(format!("`<{parent}>` holds {}", backticked(allowed))),
    }
}

fn backticked(names: &[&str]) -> String {
    let names: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    names.join(", ")
}

/// `el` lacks the required attribute `name`; `help` says what to write.
pub fn missing_attribute(el: &Element, name: &str, help: &str) -> Diag {
    Diag::error(MISSING_ATTRIBUTE, format!("`<{}>` has no `{name}`", el.name), el.name_span, format!("needs `{name}`")).with_help(help)
}

/// `<el>` is empty where it should hold an expression; `what` says which.
pub fn empty_expression(el: &Element, what: &str) -> Diag {
    Diag::error(EMPTY_EXPRESSION, format!("`<{}>` is empty", el.name), el.span, "expected an expression inside").with_help(format!("write {what}"))
}

pub fn invalid_param_name(name: &str, span: Span) -> Diag {
    Diag::error(INVALID_PARAM_NAME, format!("`{name}` is not a parameter name"), span, "not an identifier")
        .with_help("a parameter name is letters, digits and `_`, not starting with a digit, like `A1`")
}

pub fn duplicate_param(name: &str, span: Span, first: Span) -> Diag {
    Diag::error(DUPLICATE_PARAM, format!("parameter `{name}` is declared twice"), span, "declared again here")
        .with_label(first, "first declared here")
        .with_help("remove one of them or rename it")
}

/// A `<fourier>` with both `joint` and `id`: `second` is the later of the two, `first` the other.
pub fn joint_given_twice(first: Span, second: Span) -> Diag {
    Diag::error(CONFLICTING_ATTRIBUTES, "`<fourier>` names its joint twice, with `joint` and `id`", second, "second joint attribute")
        .with_label(first, "first given here")
        .with_help("keep one: `joint` (as in the thesis's example) or `id` (as in its XSD)")
}

/// A `<fourier>` with neither `joint` nor `id`.
pub fn fourier_without_terms(el: &Element) -> Diag {
    Diag::error("mdl::syntax::no_terms", "`<fourier>` has no `<sine>` term", el.name_span, "a series of no terms").with_help(
        "a Fourier joint is the sum of its terms: add `<sine amplitude=\"...\" period=\"...\" />` (the schema asks for at least one), or remove the joint",
    )
}

pub fn fourier_without_joint(el: &Element) -> Diag {
    Diag::error(MISSING_ATTRIBUTE, "`<fourier>` has no `joint`", el.name_span, "needs `joint`")
        .with_help("add `joint=\"...\"` (or `id`): the joint this series drives")
}
