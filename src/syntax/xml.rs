//! XML reading with quick-xml: a small element tree with byte spans, the DTD internal subset and
//! its entities, expanded in attribute values with spans into the original file. STUB.

use crate::diag::Diag;
use crate::span::{MappedText, Span};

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
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// Reads a whole document; `None` if no root element could be read.
pub fn parse(src: &str) -> (Option<Element>, Vec<Diag>) {
    let _ = src;
    todo!("xml reader")
}
