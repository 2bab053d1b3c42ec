//! XML reading with quick-xml: a small element tree with byte spans, the DTD internal subset and
//! its entities, expanded in attribute values and text with spans into the original file.
//!
//! What is accepted:
//! - one root element; comments, processing instructions, the XML declaration and CDATA anywhere;
//! - `<!DOCTYPE name [ ... ]>` before the root, whose internal subset may hold comments, PIs,
//!   `<!ENTITY name "value">` / `'value'` (the first declaration of a name wins, as in XML) and
//!   `<!ELEMENT`/`<!ATTLIST`/`<!NOTATION` declarations (skipped);
//! - in attribute values and text: `&lt; &gt; &amp; &apos; &quot;`, `&#38;`, `&#x26;` and
//!   references to declared entities, whose replacement text may itself hold references
//!   (expanded recursively). In attribute values tab, CR and LF become spaces (CRLF one space).
//!
//! What is refused, never read: external DTDs and external entities (`SYSTEM`/`PUBLIC`), and
//! parameter entities (`%name;`). Expansion is bounded before any text is built: nesting depth
//! [`MAX_ENTITY_DEPTH`], [`MAX_VALUE_BYTES`] per attribute value or text, [`MAX_EXPANSION_BYTES`]
//! per document; element nesting at most [`MAX_DEPTH`].
//!
//! References to undeclared entities stay in attribute values as `&name;` and are listed in
//! [`Attr::undeclared`]: joint attributes resolve such names against the robot (`&LKnee;` in a
//! file without a DTD). In text they are an error.
//!
//! The parts: `tree` reads quick-xml's events into the [`Element`] tree, `entities` expands
//! references against the entities `dtd` reads from the internal subset, `msg` words every
//! diagnostic of this layer and of the slot and Fourier readers, `read` holds the helpers those
//! readers share and `print` the ones their printers share.

mod dtd;
mod entities;
pub(super) mod msg;
mod print;
mod read;
pub mod schema;
#[cfg(test)]
mod tests;
mod tree;

use crate::diag::Diag;
use crate::span::{MappedText, Span};
use msg::{MISMATCHED, NO_ROOT, TOO_DEEP, UNCLOSED, XML};

pub use msg::UNKNOWN_ENTITY;
pub(super) use print::{escape, print_attr, print_doctype, print_expr_attr, print_joint, print_params};
#[cfg(test)]
pub(super) use print::{unspan, unspan_params};
pub(super) use read::{
    check_attrs, expr_attr, expr_of, joint_ref, no_children, no_content, no_text, read_header, read_param, required, text_expr, unknown_element,
};

#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub name: String,
    pub name_span: Span,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
    /// Character data directly inside this element (entities expanded), if any non-blank.
    pub text: Option<MappedText>,
    /// From `<` of the start tag to `>` of the end tag.
    pub span: Span,
    /// On the root element only: the names of the entities the DTD declares (for suggestions).
    pub entities: Vec<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Attr {
    pub name: String,
    pub name_span: Span,
    /// The value with entity and character references expanded, mapped to the file.
    pub value: MappedText,
    /// The value between the quotes, in the file.
    pub value_span: Span,
    /// The entity, when the whole value (ignoring blanks) is one reference like `&LKnee;`,
    /// declared or not.
    pub entity: Option<String>,
    /// References to entities that neither the DTD nor XML declares (`&LKnee;` in a file with no
    /// DTD): left unexpanded in `value` (as `&name;`), with the span of each reference. Joint
    /// attributes resolve such a name against the robot; anywhere else it is an error.
    pub undeclared: Vec<(String, Span)>,
    /// A reference in the value was malformed or could not be expanded (already reported): the
    /// value holds it verbatim and is not worth reading further.
    pub broken: bool,
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// Elements nested deeper than this are refused.
pub const MAX_DEPTH: usize = 64;
/// Entity references nested deeper than this (an entity whose value references an entity ...).
pub const MAX_ENTITY_DEPTH: usize = 16;
/// The largest attribute value or text after entity expansion.
pub const MAX_VALUE_BYTES: usize = 64 << 10;
/// The most text that entity expansion may produce in one document.
pub const MAX_EXPANSION_BYTES: usize = 1 << 20;

/// True for the errors after which the element tree is not the document the author wrote (the
/// language readers do not read such a tree, so as not to report what follows from it).
pub fn is_structural(code: &str) -> bool {
    [XML, MISMATCHED, UNCLOSED, TOO_DEEP, NO_ROOT].contains(&code)
}

/// Reads a whole document; `None` if no root element could be read.
pub fn parse(src: &str) -> (Option<Element>, Vec<Diag>) {
    let body = src.strip_prefix('\u{feff}').unwrap_or(src);
    tree::read(src, body)
}
