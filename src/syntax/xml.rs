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

use super::ast::{Expr, JointRef, ParamDecl};
use crate::diag::{did_you_mean, Diag};
use crate::span::{MappedText, Span};
use quick_xml::errors::{Error as QxError, IllFormedError, SyntaxError};
use quick_xml::events::attributes::AttrError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;
use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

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

const XML: &str = "mdl::syntax::xml";
const UNCLOSED: &str = "mdl::syntax::unclosed_element";
const MISMATCHED: &str = "mdl::syntax::mismatched_tag";
const AFTER_ROOT: &str = "mdl::syntax::content_after_root";
const NO_ROOT: &str = "mdl::syntax::no_root";
const TOO_DEEP: &str = "mdl::syntax::too_deep";
const DUPLICATE_ATTR: &str = "mdl::syntax::duplicate_attribute";
const EXTERNAL: &str = "mdl::syntax::external_entity";
const UNSUPPORTED_DTD: &str = "mdl::syntax::unsupported_dtd";
const RECURSIVE: &str = "mdl::syntax::recursive_entity";
const LIMIT: &str = "mdl::syntax::entity_expansion_limit";
/// An undeclared entity where no joint name may stand (text here; numeric attributes in the
/// readers of slot and Fourier files).
pub const UNKNOWN_ENTITY: &str = "mdl::syntax::unknown_entity";

/// True for the errors after which the element tree is not the document the author wrote (the
/// language readers do not read such a tree, so as not to report what follows from it).
pub fn is_structural(code: &str) -> bool {
    [XML, MISMATCHED, UNCLOSED, TOO_DEEP, NO_ROOT].contains(&code)
}

/// Reads a whole document; `None` if no root element could be read.
pub fn parse(src: &str) -> (Option<Element>, Vec<Diag>) {
    let body = src.strip_prefix('\u{feff}').unwrap_or(src);
    let mut p = Parser {
        src,
        base: src.len() - body.len(),
        diags: Vec::new(),
        entities: Entities::default(),
        expanded: 0,
        budget_reported: false,
    };
    let mut root = p.run(body);
    if let Some(root) = &mut root {
        root.entities = p.entities.decls.keys().cloned().collect();
    }
    (root, p.diags)
}

/// An element whose end tag has not been read yet.
struct Open {
    el: Element,
    start_tag: Span,
    text: MappedText,
}

struct Parser<'s> {
    src: &'s str,
    /// Length of a byte order mark, which quick-xml positions do not count.
    base: usize,
    diags: Vec<Diag>,
    entities: Entities,
    /// Bytes produced by entity expansion so far in this document.
    expanded: usize,
    budget_reported: bool,
}

impl<'s> Parser<'s> {
    fn run(&mut self, body: &'s str) -> Option<Element> {
        let mut reader = Reader::from_str(body);
        // End tags are matched here, to label both tags and to recover.
        reader.config_mut().check_end_names = false;
        reader.config_mut().allow_unmatched_ends = true;
        let mut stack: Vec<Open> = Vec::new();
        let mut roots: Vec<Element> = Vec::new();
        let mut seen_doctype = false;
        let mut clean_eof = false;
        loop {
            let before = self.base + reader.buffer_position() as usize;
            let event = match reader.read_event() {
                Ok(e) => e,
                Err(e) => {
                    let at = self.base + reader.error_position() as usize;
                    self.diags.push(quick_xml_error(&e, self.char_span(at)));
                    break;
                }
            };
            let after = self.base + reader.buffer_position() as usize;
            let tag = Span::new(before, after.max(before));
            match event {
                Event::Eof => {
                    clean_eof = true;
                    break;
                }
                Event::Decl(_) if before != self.base => {
                    self.diags.push(
                        Diag::error(XML, "malformed XML: the XML declaration must be the very first thing in the file", tag, "not at the start")
                            .with_help("move `<?xml ...?>` to the first line, before any comment or blank"),
                    );
                }
                Event::Comment(c) if c.contains("--") || c.ends_with('-') => {
                    self.diags.push(
                        Diag::error(XML, "malformed XML: a comment may not contain `--`", tag, "this comment")
                            .with_help("XML comments end at the first `--`; write `-` or `- -` inside them"),
                    );
                }
                Event::Decl(_) | Event::PI(_) | Event::Comment(_) => {}
                Event::DocType(d) => {
                    if seen_doctype || !roots.is_empty() || !stack.is_empty() {
                        self.diags.push(
                            Diag::error(XML, "a DOCTYPE must come once, before the root element", tag, "misplaced DOCTYPE")
                                .with_help("move the DOCTYPE to the top of the file, after `<?xml ...?>`"),
                        );
                        continue;
                    }
                    seen_doctype = true;
                    let at = self.offset(&d, before);
                    if !self.read_doctype(&d, at) {
                        return None;
                    }
                }
                Event::Start(_) | Event::Empty(_) if stack.len() >= MAX_DEPTH => {
                    self.diags.push(
                        Diag::error(TOO_DEEP, format!("elements are nested more than {MAX_DEPTH} deep"), tag, "too deep here")
                            .with_help("behavior files nest three or four elements; check for missing end tags"),
                    );
                    break;
                }
                Event::Start(e) => {
                    let open = self.open(&e, tag, stack.is_empty() && !roots.is_empty());
                    stack.push(open);
                }
                Event::Empty(e) => {
                    let open = self.open(&e, tag, stack.is_empty() && !roots.is_empty());
                    close(open, tag.end, &mut stack, &mut roots);
                }
                Event::End(e) => {
                    let name: &str = e.name().0;
                    match stack.last() {
                        Some(top) if top.el.name == name => {}
                        _ if stack.iter().any(|o| o.el.name == name) => {
                            // `</behavior>` while `<slot>` is open: the mistake is the `<slot>`
                            // never closed (every element opened after the one this end tag
                            // names), reported where it was opened.
                            let from = stack.iter().rposition(|o| o.el.name == name).map_or(0, |i| i + 1);
                            for (i, open) in stack.iter().enumerate().skip(from) {
                                self.diags.push(unclosed_before(open, i + 1 == stack.len(), name, tag));
                            }
                            break;
                        }
                        _ => {
                            let d = match stack.last() {
                                Some(top) => Diag::error(
                                    MISMATCHED,
                                    format!("end tag `</{name}>` does not match the open element `<{}>`", top.el.name),
                                    tag,
                                    format!("expected `</{}>`", top.el.name),
                                )
                                .with_label(top.start_tag, format!("`<{}>` is opened here", top.el.name)),
                                None => Diag::error(
                                    MISMATCHED,
                                    format!("end tag `</{name}>` has no start tag"),
                                    tag,
                                    "nothing to close here",
                                ),
                            };
                            self.diags.push(d);
                            // Whatever follows a wrong end tag is mostly its consequence.
                            break;
                        }
                    }
                    // Close up to and including the element this end tag names.
                    while let Some(open) = stack.pop() {
                        let done = open.el.name == name;
                        close(open, tag.end, &mut stack, &mut roots);
                        if done {
                            break;
                        }
                    }
                }
                Event::Text(t) => {
                    let at = self.offset(&t, before);
                    match stack.last_mut() {
                        Some(top) => top.text.push_verbatim(&t, at),
                        None => {
                            let lead = t.len() - t.trim_start().len();
                            if lead < t.len() {
                                let end = at + t.trim_end().len();
                                self.outside_root(Span::new(at + lead, end), "text", !roots.is_empty());
                            }
                        }
                    }
                }
                Event::CData(c) => {
                    let at = self.offset(&c, before);
                    match stack.last_mut() {
                        Some(top) => top.text.push_verbatim(&c, at),
                        None => self.outside_root(tag, "text", !roots.is_empty()),
                    }
                }
                Event::GeneralRef(_) => {
                    if stack.is_empty() {
                        self.outside_root(tag, "a reference", !roots.is_empty());
                        continue;
                    }
                    let text = self.expand_text(tag);
                    if let (Some(top), Some(text)) = (stack.last_mut(), text) {
                        top.text.push_replacement(&text, tag);
                    }
                }
            }
        }
        // After malformed XML or a wrong end tag, unclosed elements are usually its consequence.
        if clean_eof && !self.diags.iter().any(|d| d.code == XML || d.code == MISMATCHED) {
            for open in stack.iter().rev() {
                self.diags.push(Diag::error(
                    UNCLOSED,
                    format!("`<{}>` is never closed", open.el.name),
                    open.start_tag,
                    "this start tag has no end tag",
                ).with_help(format!("add `</{}>`", open.el.name)));
            }
        }
        while let Some(open) = stack.pop() {
            close(open, self.src.len(), &mut stack, &mut roots);
        }
        if roots.is_empty() && clean_eof {
            self.diags.push(
                Diag::error(NO_ROOT, "the file has no root element", Span::point(self.src.len()), "expected an element")
                    .with_help("a behavior file is one `<behavior>` element"),
            );
        }
        roots.into_iter().next()
    }

    fn outside_root(&mut self, span: Span, what: &str, after: bool) {
        let message = if after {
            format!("{what} after the root element")
        } else {
            format!("{what} before the root element")
        };
        self.diags.push(
            Diag::error(AFTER_ROOT, message, span, "outside the root element")
                .with_help("a document is one root element; put everything inside it"),
        );
    }

    /// The byte offset of `s`, a slice quick-xml borrowed from the source. (Reading from a `&str`
    /// it always borrows; `fallback` is only for safety.)
    fn offset(&self, s: &str, fallback: usize) -> usize {
        let base = self.src.as_ptr() as usize;
        let p = s.as_ptr() as usize;
        if p >= base && p + s.len() <= base + self.src.len() {
            p - base
        } else {
            fallback
        }
    }

    /// One character at `at` (for a point error), or an empty span at the end.
    fn char_span(&self, at: usize) -> Span {
        let at = at.min(self.src.len());
        let end = (at + 1..=self.src.len()).find(|&e| self.src.is_char_boundary(e)).unwrap_or(at);
        Span::new(at, end)
    }

    fn open(&mut self, e: &BytesStart<'_>, tag: Span, after_root: bool) -> Open {
        let name: &str = e.name().0;
        let name_at = self.offset(name, tag.start + 1);
        if after_root {
            self.diags.push(
                Diag::error(AFTER_ROOT, format!("element `<{name}>` after the root element"), tag, "a second root element")
                    .with_help("a document is one root element; put everything inside it"),
            );
        }
        let mut attrs = Vec::new();
        let raw = e.attributes_raw();
        if let Some(lt) = unquoted_lt(raw) {
            let at = self.offset(raw, name_at + name.len()) + lt;
            self.diags.push(
                Diag::error(XML, "malformed XML: `<` inside a tag", self.char_span(at), "a new tag starts here")
                    .with_label(Span::new(tag.start, at), format!("`<{name}>` is not closed with `>`"))
                    .with_help("close the previous tag with `>` or `/>`"),
            );
            return Open { el: bare_element(name, name_at, tag), start_tag: tag, text: MappedText::default() };
        }
        for a in e.attributes() {
            match a {
                Ok(a) => {
                    let key: &str = a.key.0;
                    let key_at = self.offset(key, name_at);
                    let value_at = self.offset(&a.value, key_at + key.len());
                    // After the closing quote comes a blank, `/` or `>` (XML 1.0 §3.1).
                    let after = value_at + a.value.len() + 1;
                    if self.src.as_bytes().get(after).is_some_and(|b| !b" \t\r\n/>".contains(b)) {
                        self.diags.push(
                            Diag::error(XML, "malformed XML: no blank between two attributes", self.char_span(after), "expected a blank here")
                                .with_help("separate attributes with a space: `id=\"1\" angle=\"5\"`"),
                        );
                    }
                    let errors = self.diags.len();
                    let (value, entity, undeclared) = self.attr_value(&a.value, value_at);
                    let broken = self.diags.len() > errors;
                    attrs.push(Attr {
                        name: key.to_string(),
                        name_span: Span::new(key_at, key_at + key.len()),
                        value,
                        value_span: Span::new(value_at, value_at + a.value.len()),
                        entity,
                        undeclared,
                        broken,
                    });
                }
                Err(AttrError::Duplicated(again, first)) => {
                    let again = self.name_span_at(name_at + again);
                    let first = self.name_span_at(name_at + first);
                    let src = self.src;
                    let key = &src[again.range()];
                    self.diags.push(
                        Diag::error(DUPLICATE_ATTR, format!("attribute `{key}` is given twice"), again, "given again here")
                            .with_label(first, "first given here")
                            .with_help("remove one of them"),
                    );
                }
                Err(err) => {
                    let (message, at) = match err {
                        AttrError::ExpectedEq(at) => ("an attribute name must be followed by `=`", at),
                        AttrError::ExpectedValue(at) => ("`=` must be followed by a quoted value", at),
                        AttrError::UnquotedValue(at) => ("attribute values must be quoted with `\"` or `'`", at),
                        AttrError::ExpectedQuote(at, _) => ("attribute value has no closing quote", at),
                        AttrError::Duplicated(at, _) => ("attribute is given twice", at),
                    };
                    let span = self.char_span(name_at + at);
                    self.diags.push(Diag::error(XML, format!("malformed XML: {message}"), span, "here"));
                    break;
                }
            }
        }
        let el = Element { attrs, ..bare_element(name, name_at, tag) };
        Open { el, start_tag: tag, text: MappedText::default() }
    }

    /// The span of the XML name starting at `at`.
    fn name_span_at(&self, at: usize) -> Span {
        let at = at.min(self.src.len());
        let len = self.src.get(at..).map_or(0, |rest| rest.find(|c: char| !is_name_char(c)).unwrap_or(rest.len()));
        Span::new(at, at + len)
    }

    // -----------------------------------------------------------------------------------------
    // References

    /// Expands the raw attribute value `raw` found at file offset `at`.
    fn attr_value(&mut self, raw: &str, at: usize) -> (MappedText, Option<String>, Vec<(String, Span)>) {
        let pieces = pieces(raw);
        // Starts with an empty piece at `at`, so an empty value still points between its quotes.
        let mut out = MappedText::verbatim("", at);
        let mut undeclared = Vec::new();
        let mut value_len = 0usize;
        for (r, piece) in &pieces {
            let span = Span::new(at + r.start, at + r.end);
            match *piece {
                Piece::Text(t) => push_normalized(&mut out, t, at + r.start),
                Piece::Char(c) => out.push_replacement(c.encode_utf8(&mut [0; 4]), span),
                Piece::Entity(name) => {
                    if let Some(s) = predefined(name) {
                        out.push_replacement(s, span);
                    } else if self.entities.decls.contains_key(name) {
                        match self.expand(name, span, &mut value_len, true, &mut undeclared) {
                            Some(s) => out.push_replacement(&s, span),
                            None => out.push_verbatim(&raw[r.clone()], span.start),
                        }
                    } else {
                        out.push_verbatim(&raw[r.clone()], span.start);
                        undeclared.push((name.to_string(), span));
                    }
                }
                Piece::Bad(message) => {
                    self.diags.push(bad_reference(message, span));
                    out.push_verbatim(&raw[r.clone()], span.start);
                }
            }
        }
        let mut significant = pieces.iter().filter(|(_, p)| !matches!(p, Piece::Text(t) if t.trim().is_empty()));
        let entity = match (significant.next(), significant.next()) {
            (Some((_, Piece::Entity(name))), None) => Some(name.to_string()),
            _ => None,
        };
        (out, entity, undeclared)
    }

    /// Expands the reference `&name;` or `&#..;` in text at `tag` (its span in the file).
    fn expand_text(&mut self, tag: Span) -> Option<String> {
        let src = self.src;
        let raw = &src[tag.range()];
        let (_, piece) = pieces(raw).into_iter().next()?;
        match piece {
            Piece::Char(c) => Some(c.to_string()),
            Piece::Entity(name) => {
                if let Some(s) = predefined(name) {
                    return Some(s.to_string());
                }
                if !self.entities.decls.contains_key(name) {
                    let suggestion = did_you_mean(name, self.entities.decls.keys().map(String::as_str));
                    self.diags.push(
                        Diag::error(UNKNOWN_ENTITY, format!("entity `{name}` is not declared"), tag, "unknown entity")
                            .with_suggestion(suggestion),
                    );
                    return None;
                }
                let mut undeclared = Vec::new();
                let mut len = 0;
                let s = self.expand(name, tag, &mut len, false, &mut undeclared)?;
                for (inner, _) in undeclared {
                    self.diags.push(Diag::error(
                        UNKNOWN_ENTITY,
                        format!("entity `{inner}` used in the value of `{name}` is not declared"),
                        tag,
                        "expanded here",
                    ));
                }
                Some(s)
            }
            Piece::Bad(message) => {
                self.diags.push(bad_reference(message, tag));
                None
            }
            Piece::Text(_) => None,
        }
    }

    /// The replacement text of the declared entity `name` referenced at `span`, after checking
    /// the budgets (`value_len`: bytes expanded so far in this value). `None` after a diagnostic.
    fn expand(
        &mut self,
        name: &str,
        span: Span,
        value_len: &mut usize,
        normalize: bool,
        undeclared: &mut Vec<(String, Span)>,
    ) -> Option<String> {
        let len = match self.entities.measure(name, &mut Vec::new()) {
            Ok((len, _)) => len,
            Err(e) => {
                let decl = self.entities.decls.get(name).map(|e| e.name_span);
                self.diags.push(e.diag(name, span, decl));
                return None;
            }
        };
        *value_len += len;
        if *value_len > MAX_VALUE_BYTES {
            self.diags.push(
                Diag::error(
                    LIMIT,
                    format!("entity expansion makes this value longer than {MAX_VALUE_BYTES} bytes"),
                    span,
                    format!("`&{name};` expands to {len} bytes"),
                )
                .with_help("entities here name joints or numbers; a value this long is a mistake or an attack"),
            );
            return None;
        }
        if self.expanded + len > MAX_EXPANSION_BYTES {
            if !self.budget_reported {
                self.budget_reported = true;
                self.diags.push(
                    Diag::error(
                        LIMIT,
                        format!("entity expansion in this file exceeds {MAX_EXPANSION_BYTES} bytes"),
                        span,
                        "the limit is reached here",
                    )
                    .with_help("entities here name joints or numbers; this much expansion is a mistake or an attack"),
                );
            }
            return None;
        }
        self.expanded += len;
        let mut out = String::with_capacity(len);
        let mut inner = Vec::new();
        self.entities.expand_into(name, normalize, &mut out, &mut inner);
        undeclared.extend(inner.into_iter().map(|n| (n, span)));
        Some(out)
    }

    // -----------------------------------------------------------------------------------------
    // DTD

    /// Reads the DOCTYPE content `d` (after `<!DOCTYPE`, before the final `>`) at file offset
    /// `at`. Returns false after a syntax error that makes the rest of the file unreadable.
    fn read_doctype(&mut self, d: &str, at: usize) -> bool {
        let mut c = Cursor { s: d, pos: 0, at };
        let name = c.name();
        if name.is_empty() {
            self.diags.push(Diag::error(XML, "malformed XML: the DOCTYPE has no root element name", c.here(), "expected a name"));
            return false;
        }
        c.skip_ws();
        if c.starts_with("SYSTEM") || c.starts_with("PUBLIC") {
            let kw = c.span(c.pos..c.pos + 6);
            self.diags.push(
                Diag::error(EXTERNAL, "external DTDs are not supported", kw, "external DTD refused")
                    .with_help("mdlc never reads files or URLs named in a document; declare the entities inside `[ ... ]`"),
            );
            c.pos += 6;
            while c.skip_ws() || c.quoted().is_some() {}
        }
        if c.eat("[") {
            if !self.internal_subset(&mut c) {
                return false;
            }
            if !c.eat("]") {
                self.diags.push(Diag::error(XML, "malformed XML: the DTD internal subset is not closed with `]`", c.here(), "expected `]>`"));
                return false;
            }
        }
        c.skip_ws();
        if c.pos < d.len() {
            let span = c.span(c.pos..d.len());
            self.diags.push(Diag::error(XML, "malformed XML: unexpected text at the end of the DOCTYPE", span, "not part of a DOCTYPE"));
            return false;
        }
        true
    }

    fn internal_subset(&mut self, c: &mut Cursor<'_>) -> bool {
        loop {
            c.skip_ws();
            if c.pos >= c.s.len() || c.starts_with("]") {
                return true;
            }
            if c.eat("<!--") {
                if !c.skip_past("-->") {
                    self.diags.push(Diag::error(XML, "malformed XML: comment is never closed with `-->`", c.here(), "here"));
                    return false;
                }
            } else if c.eat("<?") {
                if !c.skip_past("?>") {
                    self.diags.push(Diag::error(XML, "malformed XML: processing instruction is never closed with `?>`", c.here(), "here"));
                    return false;
                }
            } else if c.starts_with("<!ENTITY") {
                let start = c.pos;
                c.pos += 8;
                if !self.entity_decl(c, start) {
                    return false;
                }
            } else if c.starts_with("<!ELEMENT") || c.starts_with("<!ATTLIST") || c.starts_with("<!NOTATION") {
                if !c.skip_decl() {
                    self.diags.push(Diag::error(XML, "malformed XML: declaration is never closed with `>`", c.here(), "here"));
                    return false;
                }
            } else if c.starts_with("%") {
                let start = c.pos;
                let end = c.s[start..].find(';').map_or(c.s.len(), |i| start + i + 1);
                self.diags.push(
                    Diag::error(UNSUPPORTED_DTD, "parameter entity references are not supported", c.span(start..end), "not supported")
                        .with_help("declare general entities directly: `<!ENTITY LKnee \" 8\">`"),
                );
                c.pos = end;
            } else {
                let here = c.span(c.pos..c.pos + c.s[c.pos..].chars().next().map_or(0, char::len_utf8));
                let mut d = Diag::error(XML, "malformed XML: unexpected text in the DTD internal subset", here, "not a declaration");
                d = if c.starts_with(">") {
                    d.with_help("the internal subset ends with `]>`, not `>]`")
                } else {
                    d.with_help("the internal subset holds `<!ENTITY name \"value\">` declarations")
                };
                self.diags.push(d);
                return false;
            }
        }
    }

    /// `<!ENTITY` has been read (at `start`); reads the rest of the declaration.
    fn entity_decl(&mut self, c: &mut Cursor<'_>, start: usize) -> bool {
        c.skip_ws();
        if c.starts_with("%") {
            let end = c.decl_end();
            self.diags.push(
                Diag::error(UNSUPPORTED_DTD, "parameter entities are not supported", c.span(start..end), "parameter entity")
                    .with_help("declare a general entity instead: `<!ENTITY name \"value\">`"),
            );
            c.pos = end;
            return true;
        }
        let name_start = c.pos;
        let name = c.name();
        let name_span = c.span(name_start..c.pos);
        if name.is_empty() {
            self.diags.push(Diag::error(XML, "malformed XML: `<!ENTITY` must be followed by a name", c.here(), "expected a name"));
            return false;
        }
        c.skip_ws();
        if c.starts_with("SYSTEM") || c.starts_with("PUBLIC") {
            let end = c.decl_end();
            self.diags.push(
                Diag::error(EXTERNAL, format!("external entity `{name}` is refused"), c.span(start..end), "external entity")
                    .with_help(format!("mdlc never reads files or URLs named in a document; declare the value inline: `<!ENTITY {name} \"...\">`")),
            );
            c.pos = end;
            return true;
        }
        let value_start = c.pos + 1;
        let Some(raw) = c.quoted() else {
            self.diags.push(Diag::error(XML, format!("malformed XML: entity `{name}` has no quoted value"), c.here(), "expected `\"value\"`"));
            return false;
        };
        c.skip_ws();
        if !c.eat(">") {
            self.diags.push(Diag::error(XML, format!("malformed XML: the declaration of `{name}` is not closed with `>`"), c.here(), "expected `>`"));
            return false;
        }
        let value_at = c.at + value_start;
        if let Some(i) = raw.find('%') {
            self.diags.push(
                Diag::error(UNSUPPORTED_DTD, "parameter entity references are not supported", Span::new(value_at + i, value_at + i + 1), "here")
                    .with_help("write the text itself, or `&#37;` for a literal `%`"),
            );
            return true;
        }
        // Replacement text: line ends normalized, character references replaced; references to
        // general entities are kept and expanded where the entity is used.
        let mut value = String::new();
        for (r, piece) in pieces(raw) {
            match piece {
                Piece::Text(t) => value.push_str(&t.replace("\r\n", "\n").replace('\r', "\n")),
                Piece::Char(ch) => value.push(ch),
                Piece::Entity(_) => value.push_str(&raw[r]),
                Piece::Bad(message) => {
                    self.diags.push(bad_reference(message, Span::new(value_at + r.start, value_at + r.end)));
                    return true;
                }
            }
        }
        self.entities.decls.entry(name.to_string()).or_insert(Entity { value, name_span });
        true
    }
}

fn bare_element(name: &str, name_at: usize, tag: Span) -> Element {
    Element {
        name: name.to_string(),
        name_span: Span::new(name_at, name_at + name.len()),
        attrs: Vec::new(),
        children: Vec::new(),
        text: None,
        span: tag,
        entities: Vec::new(),
    }
}

/// The offset of a `<` outside quotes in the attribute part of a tag.
fn unquoted_lt(raw: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in raw.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '<') => return Some(i),
            _ => {}
        }
    }
    None
}

/// Finishes `open` at byte `end` and attaches it to its parent or to the roots.
fn close(mut open: Open, end: usize, stack: &mut [Open], roots: &mut Vec<Element>) {
    open.el.span = Span::new(open.start_tag.start, end.max(open.start_tag.start));
    if !open.text.text.trim().is_empty() {
        open.el.text = Some(open.text);
    }
    match stack.last_mut() {
        Some(parent) => parent.el.children.push(open.el),
        None => roots.push(open.el),
    }
}

/// `open` is still open when the end tag `</name>` (at `end_tag`) closes an element around it;
/// `innermost`: nothing is open inside it.
fn unclosed_before(open: &Open, innermost: bool, name: &str, end_tag: Span) -> Diag {
    let el = &open.el.name;
    let empty = innermost && open.el.children.is_empty() && open.text.text.trim().is_empty();
    let help = if empty {
        format!("end this start tag with `/>`, or close it with `</{el}>` before `</{name}>`")
    } else {
        format!("close it with `</{el}>` before `</{name}>`")
    };
    Diag::error(UNCLOSED, format!("`<{el}>` is never closed"), open.start_tag, "this start tag has no end tag")
        .with_label(end_tag, format!("`</{name}>` comes while `<{el}>` is still open"))
        .with_help(help)
}

/// Appends verbatim attribute text with tab, CR and LF as spaces (CRLF as one space).
fn push_normalized(out: &mut MappedText, t: &str, at: usize) {
    let mut run_start = 0;
    let bytes = t.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'\r' && bytes.get(i + 1) == Some(&b'\n') {
            out.push_verbatim(&normalize_ws(&t[run_start..i]), at + run_start);
            out.push_replacement(" ", Span::new(at + i, at + i + 2));
            i += 2;
            run_start = i;
        } else {
            i += 1;
        }
    }
    out.push_verbatim(&normalize_ws(&t[run_start..]), at + run_start);
}

fn normalize_ws(s: &str) -> String {
    s.replace(['\t', '\r', '\n'], " ")
}

fn predefined(name: &str) -> Option<&'static str> {
    Some(match name {
        "lt" => "<",
        "gt" => ">",
        "amp" => "&",
        "apos" => "'",
        "quot" => "\"",
        _ => return None,
    })
}

fn bad_reference(message: &'static str, span: Span) -> Diag {
    Diag::error(XML, format!("malformed XML: {message}"), span, "here").with_help("write `&amp;` for a literal `&`")
}

/// A piece of text that may hold references.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece<'a> {
    Text(&'a str),
    Char(char),
    /// `&name;` (the name).
    Entity(&'a str),
    /// A malformed reference, with what is wrong.
    Bad(&'static str),
}

/// Splits `s` into text and references, with their byte ranges in `s`.
fn pieces(s: &str) -> Vec<(Range<usize>, Piece<'_>)> {
    let mut out = Vec::new();
    let mut text_start = 0;
    let mut i = 0;
    while let Some(rel) = s[i..].find('&') {
        let amp = i + rel;
        if amp > text_start {
            out.push((text_start..amp, Piece::Text(&s[text_start..amp])));
        }
        let (end, piece) = reference(s, amp);
        out.push((amp..end, piece));
        i = end;
        text_start = end;
    }
    if text_start < s.len() {
        out.push((text_start..s.len(), Piece::Text(&s[text_start..])));
    }
    out
}

/// The reference starting with the `&` at `amp`: its end and what it is.
fn reference(s: &str, amp: usize) -> (usize, Piece<'_>) {
    let rest = &s[amp + 1..];
    let body_len = rest.find(|c: char| c == ';' || c == '&' || c.is_whitespace() || c == '<' || c == '"' || c == '\'');
    let Some(body_len) = body_len.filter(|&n| rest.as_bytes().get(n) == Some(&b';')) else {
        return (amp + 1, Piece::Bad("`&` does not start a reference like `&name;`"));
    };
    let body = &rest[..body_len];
    let end = amp + 1 + body_len + 1;
    if let Some(num) = body.strip_prefix('#') {
        let code = match num.strip_prefix('x') {
            Some(hex) if !hex.is_empty() && hex.bytes().all(|b| b.is_ascii_hexdigit()) => u32::from_str_radix(hex, 16).ok(),
            None if !num.is_empty() && num.bytes().all(|b| b.is_ascii_digit()) => num.parse().ok(),
            _ => None,
        };
        return match code.and_then(char::from_u32).filter(|&c| is_xml_char(c)) {
            Some(c) => (end, Piece::Char(c)),
            None => (end, Piece::Bad("invalid character reference")),
        };
    }
    let mut chars = body.chars();
    match chars.next() {
        Some(first) if is_name_start(first) && chars.all(is_name_char) => (end, Piece::Entity(body)),
        _ => (end, Piece::Bad("invalid entity name in reference")),
    }
}

fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..)
}

fn is_name_start(c: char) -> bool {
    c.is_alphabetic() || c == '_' || c == ':'
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | ':' | '-' | '.')
}

// ---------------------------------------------------------------------------------------------
// Entities

struct Entity {
    /// Replacement text (character references already replaced).
    value: String,
    name_span: Span,
}

#[derive(Default)]
struct Entities {
    decls: BTreeMap<String, Entity>,
    /// Size and nesting height of the entities measured so far.
    measured: HashMap<String, (usize, usize)>,
}

#[derive(Debug)]
enum ExpandError {
    /// The chain of entities that leads back to its first.
    Cycle(Vec<String>),
    TooDeep,
    TooLong,
}

impl ExpandError {
    fn diag(&self, name: &str, span: Span, decl: Option<Span>) -> Diag {
        let d = match self {
            ExpandError::Cycle(chain) => {
                let chain: Vec<String> = chain.iter().map(|n| format!("`{n}`")).collect();
                Diag::error(RECURSIVE, format!("entity `{name}` refers to itself"), span, "recursive entity")
                    .with_help(format!("the chain {} never ends", chain.join(" → ")))
            }
            ExpandError::TooDeep => Diag::error(
                LIMIT,
                format!("entity `{name}` nests references more than {MAX_ENTITY_DEPTH} deep"),
                span,
                "nested too deep",
            )
            .with_help("entities here name joints or numbers; define them directly"),
            ExpandError::TooLong => Diag::error(
                LIMIT,
                format!("entity `{name}` expands to more than {MAX_VALUE_BYTES} bytes"),
                span,
                "expands too much",
            )
            .with_help("entities here name joints or numbers; an expansion this large is a mistake or an attack"),
        };
        match decl {
            Some(decl) => d.with_label(decl, format!("`{name}` is declared here")),
            None => d,
        }
    }
}

impl Entities {
    /// The size of the expansion of declared entity `name` and how deep its references nest,
    /// computed without expanding (so a billion-laughs document costs the size of its DTD). The
    /// size counts the bytes produced plus one per reference expanded, so that a fan of
    /// references to empty entities is bounded too. `stack` holds the entities being measured
    /// that lead here.
    fn measure(&mut self, name: &str, stack: &mut Vec<String>) -> Result<(usize, usize), ExpandError> {
        if let Some(&m) = self.measured.get(name) {
            return if stack.len() + m.1 > MAX_ENTITY_DEPTH { Err(ExpandError::TooDeep) } else { Ok(m) };
        }
        if let Some(i) = stack.iter().position(|n| n == name) {
            let mut chain = stack[i..].to_vec();
            chain.push(name.to_string());
            return Err(ExpandError::Cycle(chain));
        }
        if stack.len() >= MAX_ENTITY_DEPTH {
            return Err(ExpandError::TooDeep);
        }
        let Some(entity) = self.decls.get(name) else { return Ok((name.len() + 2, 0)) };
        let value = entity.value.clone();
        stack.push(name.to_string());
        let mut len = 0usize;
        let mut height = 1;
        for (r, piece) in pieces(&value) {
            let n = match piece {
                Piece::Char(c) => c.len_utf8(),
                Piece::Entity(e) if predefined(e).is_some() => 1,
                Piece::Entity(e) if self.decls.contains_key(e) => {
                    let (n, h) = self.measure(e, stack)?;
                    height = height.max(h + 1);
                    n.saturating_add(1)
                }
                _ => r.len(),
            };
            len = len.saturating_add(n);
            if len > MAX_VALUE_BYTES {
                return Err(ExpandError::TooLong);
            }
        }
        stack.pop();
        self.measured.insert(name.to_string(), (len, height));
        Ok((len, height))
    }

    /// Appends the expansion of `name` (already measured, so bounded); names of undeclared
    /// entities met inside are added to `undeclared`.
    fn expand_into(&self, name: &str, normalize: bool, out: &mut String, undeclared: &mut Vec<String>) {
        let Some(entity) = self.decls.get(name) else { return };
        for (r, piece) in pieces(&entity.value) {
            match piece {
                Piece::Text(t) if normalize => out.push_str(&normalize_ws(t)),
                Piece::Char(c) => out.push(c),
                Piece::Entity(e) => match predefined(e) {
                    Some(s) => out.push_str(s),
                    None if self.decls.contains_key(e) => self.expand_into(e, normalize, out, undeclared),
                    None => {
                        out.push_str(&entity.value[r]);
                        undeclared.push(e.to_string());
                    }
                },
                _ => out.push_str(&entity.value[r]),
            }
        }
    }
}

/// A position in the DOCTYPE content `s`, which starts at file offset `at`.
struct Cursor<'a> {
    s: &'a str,
    pos: usize,
    at: usize,
}

impl<'a> Cursor<'a> {
    fn span(&self, r: Range<usize>) -> Span {
        Span::new(self.at + r.start, self.at + r.end.min(self.s.len()))
    }

    fn here(&self) -> Span {
        self.span(self.pos..self.pos)
    }

    fn starts_with(&self, p: &str) -> bool {
        self.s[self.pos..].starts_with(p)
    }

    fn eat(&mut self, p: &str) -> bool {
        let yes = self.starts_with(p);
        if yes {
            self.pos += p.len();
        }
        yes
    }

    /// Skips blanks; true if there were any.
    fn skip_ws(&mut self) -> bool {
        let rest = &self.s[self.pos..];
        let n = rest.len() - rest.trim_start().len();
        self.pos += n;
        n > 0
    }

    fn name(&mut self) -> &'a str {
        let rest = &self.s[self.pos..];
        let n = rest.find(|c: char| !is_name_char(c)).unwrap_or(rest.len());
        self.pos += n;
        &rest[..n]
    }

    /// A `"..."` or `'...'` literal: its content.
    fn quoted(&mut self) -> Option<&'a str> {
        let q = self.s[self.pos..].chars().next().filter(|&c| c == '"' || c == '\'')?;
        let start = self.pos + 1;
        let len = self.s[start..].find(q)?;
        self.pos = start + len + 1;
        Some(&self.s[start..start + len])
    }

    fn skip_past(&mut self, end: &str) -> bool {
        match self.s[self.pos..].find(end) {
            Some(i) => {
                self.pos += i + end.len();
                true
            }
            None => false,
        }
    }

    /// The offset just after the `>` that ends the declaration here (quotes respected).
    fn decl_end(&self) -> usize {
        let mut quote = None;
        for (i, c) in self.s[self.pos..].char_indices() {
            match (quote, c) {
                (None, '"' | '\'') => quote = Some(c),
                (Some(q), _) if c == q => quote = None,
                (None, '>') => return self.pos + i + 1,
                _ => {}
            }
        }
        self.s.len()
    }

    fn skip_decl(&mut self) -> bool {
        let end = self.decl_end();
        let closed = self.s[..end].ends_with('>') && end > self.pos;
        self.pos = end;
        closed
    }
}

/// A quick-xml error in readable words.
fn quick_xml_error(e: &QxError, span: Span) -> Diag {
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

// ---------------------------------------------------------------------------------------------
// Reading an element tree into an AST: helpers shared by the slot and Fourier readers.

pub(super) const MISSING_ATTRIBUTE: &str = "mdl::syntax::missing_attribute";
const UNKNOWN_ELEMENT: &str = "mdl::syntax::unknown_element";
const IGNORED_ELEMENT: &str = "mdl::syntax::ignored_element";
const UNKNOWN_ATTRIBUTE: &str = "mdl::syntax::unknown_attribute";
const UNEXPECTED_TEXT: &str = "mdl::syntax::unexpected_text";
const UNEXPECTED_ROOT: &str = "mdl::syntax::unexpected_root";
const UNKNOWN_BEHAVIOR_TYPE: &str = "mdl::syntax::unknown_behavior_type";
const INVALID_PARAM_NAME: &str = "mdl::syntax::invalid_param_name";
const DUPLICATE_PARAM: &str = "mdl::syntax::duplicate_param";

/// Checks that the root is `<behavior>` and that its `type`, if any, is `slot`, `fourier` or
/// `odw`.
/// False if the root is something else (nothing more is read).
pub(super) fn check_root(root: &Element, diags: &mut Vec<Diag>) -> bool {
    if root.name != "behavior" {
        diags.push(
            Diag::error(UNEXPECTED_ROOT, format!("the root element is `<{}>`, not `<behavior>`", root.name), root.name_span, "expected `behavior`")
                .with_suggestion(did_you_mean(&root.name, ["behavior"])),
        );
        return false;
    }
    if let Some(ty) = root.attr("type") {
        let t = ty.value.text.trim();
        if t != "slot" && t != "fourier" && t != "odw" {
            diags.push(
                Diag::error(UNKNOWN_BEHAVIOR_TYPE, format!("unknown behavior type `{t}`"), ty.value_span, "expected `slot`, `fourier` or `odw`")
                    .with_suggestion(did_you_mean(t, ["slot", "fourier", "odw"])),
            );
        }
    }
    true
}

/// The root's `robot="NAME"`, the robot the behavior is written for (checked when lowering).
pub(super) fn robot_attr(root: &Element) -> Option<super::ast::RobotName> {
    root.attr("robot").map(|a| super::ast::RobotName { name: a.value.text.trim().to_string(), span: a.value_span })
}

/// The root's `mirror="true|false"`; another value is an error.
pub(super) fn mirror_attr(root: &Element, diags: &mut Vec<Diag>) -> Option<super::ast::Flag> {
    let a = root.attr("mirror")?;
    let on = match a.value.text.trim() {
        "true" | "1" => true,
        "false" | "0" => false,
        other => {
            diags.push(
                Diag::error("mdl::syntax::invalid_flag", format!("`mirror` must be `true` or `false`, not `{other}`"), a.value_span, "not true or false")
                    .with_help("`mirror=\"true\"` runs the behavior mirrored, left and right swapped (the robot's mirror table)"),
            );
            return None;
        }
    };
    Some(super::ast::Flag { on, span: a.value_span })
}

/// Warns about each attribute of `el` that is not in `allowed`.
pub(super) fn check_attrs(el: &Element, allowed: &[&str], diags: &mut Vec<Diag>) {
    for a in el.attrs.iter().filter(|a| !allowed.contains(&a.name.as_str())) {
        let d = Diag::warning(
            UNKNOWN_ATTRIBUTE,
            format!("unknown attribute `{}` on `<{}>`", a.name, el.name),
            a.name_span,
            "ignored",
        );
        diags.push(match did_you_mean(&a.name, allowed.iter().copied()) {
            Some(s) => d.with_suggestion(Some(s)),
            None if allowed.is_empty() => d.with_help(format!("`<{}>` takes no attributes", el.name)),
            None => d.with_help(format!("`<{}>` takes {}", el.name, backticked(allowed))),
        });
    }
}

/// Warns about text inside `el`, which takes none, and about its children, which it takes none of.
pub(super) fn no_content(el: &Element, diags: &mut Vec<Diag>) {
    no_text(el, diags);
    no_children(el, diags);
}

/// Warns about each child of `el`, an element that holds none: nothing of the motion is lost by
/// ignoring it (unlike [`unknown_element`]).
pub(super) fn no_children(el: &Element, diags: &mut Vec<Diag>) {
    for c in &el.children {
        let d = Diag::warning(IGNORED_ELEMENT, format!("element `<{}>` inside `<{}>` is ignored", c.name, el.name), c.name_span, "ignored");
        diags.push(d.with_help(format!("`<{}>` holds no elements; remove this one", el.name)));
    }
}

/// Warns about text inside `el`, which holds only elements.
pub(super) fn no_text(el: &Element, diags: &mut Vec<Diag>) {
    if let Some(text) = &el.text {
        diags.push(Diag::warning(UNEXPECTED_TEXT, format!("text inside `<{}>` is ignored", el.name), first_words(text), "ignored"));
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
pub(super) fn unknown_element(el: &Element, parent: &str, allowed: &[&str], diags: &mut Vec<Diag>) {
    let d = Diag::error(UNKNOWN_ELEMENT, format!("unknown element `<{}>` in `<{parent}>`", el.name), el.name_span, "unknown element");
    diags.push(match did_you_mean(&el.name, allowed.iter().copied()) {
        Some(s) => d.with_suggestion(Some(s)),
        None => d.with_help(format!("`<{parent}>` holds {}", backticked(allowed))),
    });
}

fn backticked(names: &[&str]) -> String {
    let names: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    names.join(", ")
}

/// The attribute `name` of `el`, or an error saying it is required (`help` says what to write).
pub(super) fn required<'a>(el: &'a Element, name: &str, help: &str, diags: &mut Vec<Diag>) -> Option<&'a Attr> {
    let a = el.attr(name);
    if a.is_none() {
        diags.push(
            Diag::error(MISSING_ATTRIBUTE, format!("`<{}>` has no `{name}`", el.name), el.name_span, format!("needs `{name}`"))
                .with_help(help),
        );
    }
    a
}

/// The expression in `attr`; references to undeclared entities are errors (did you mean one of
/// `entities`, the declared ones).
pub(super) fn expr_of(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> Option<Expr> {
    if !undeclared_errors(attr, entities, diags) || attr.broken {
        return None;
    }
    let (e, d) = super::expr::parse(&attr.value);
    diags.extend(d);
    e
}

/// Reports each undeclared entity in `attr`; true if there were none.
fn undeclared_errors(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> bool {
    for (name, span) in &attr.undeclared {
        let d = Diag::error(UNKNOWN_ENTITY, format!("entity `{name}` is not declared"), *span, "unknown entity");
        diags.push(match did_you_mean(name, entities.iter().map(String::as_str)) {
            Some(s) => d.with_suggestion(Some(s)),
            None => d.with_help(format!("declare it: `<!DOCTYPE behavior [ <!ENTITY {name} \"...\"> ]>`")),
        });
    }
    attr.undeclared.is_empty()
}

/// The expression in the optional attribute `name` of `el`.
pub(super) fn expr_attr(el: &Element, name: &str, entities: &[String], diags: &mut Vec<Diag>) -> Option<Expr> {
    el.attr(name).and_then(|a| expr_of(a, entities, diags))
}

/// The expression written as the text of `el` (`<delta>0.4</delta>`); `what` says what it is.
pub(super) fn text_expr(el: &Element, what: &str, diags: &mut Vec<Diag>) -> Option<Expr> {
    let Some(text) = &el.text else {
        diags.push(
            Diag::error("mdl::syntax::empty_expression", format!("`<{}>` is empty", el.name), el.span, "expected an expression inside")
                .with_help(format!("write {what}")),
        );
        return None;
    };
    let (e, d) = super::expr::parse(text);
    diags.extend(d);
    e
}

/// A joint reference: the trimmed value, or the entity name for a whole-value reference to an
/// entity the DTD does not declare (resolved against the robot later). Undeclared entities in a
/// longer value are errors.
pub(super) fn joint_ref(attr: &Attr, entities: &[String], diags: &mut Vec<Diag>) -> JointRef {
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
pub(super) fn read_param(el: &Element, entities: &[String], params: &mut Vec<ParamDecl>, diags: &mut Vec<Diag>) {
    check_attrs(el, &["name", "value", "min", "max"], diags);
    no_content(el, diags);
    let Some(name_attr) = required(el, "name", "add `name=\"A1\"`: the parameter is then `$A1`", diags) else { return };
    let value_attr = required(el, "value", "add `value=\"...\"`: the parameter's default", diags);
    let name = name_attr.value.text.trim();
    let name_span = joint_ref(name_attr, entities, diags).span;
    let mut chars = name.chars();
    let is_ident = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !is_ident {
        diags.push(
            Diag::error(INVALID_PARAM_NAME, format!("`{name}` is not a parameter name"), name_span, "not an identifier")
                .with_help("a parameter name is letters, digits and `_`, not starting with a digit, like `A1`"),
        );
        return;
    }
    if let Some(first) = params.iter().find(|p| p.name == name) {
        diags.push(
            Diag::error(DUPLICATE_PARAM, format!("parameter `{name}` is declared twice"), name_span, "declared again here")
                .with_label(first.name_span, "first declared here")
                .with_help("remove one of them or rename it"),
        );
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

/// Escapes `s` for a double-quoted attribute value or text.
pub(super) fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;")
}

/// An attribute ` name="value"` for the printers.
pub(super) fn print_attr(out: &mut String, name: &str, value: &str) {
    out.push_str(&format!(" {name}=\"{}\"", escape(value)));
}

/// ` name="expr"` when there is an expression.
pub(super) fn print_expr_attr(out: &mut String, name: &str, e: &Option<Expr>) {
    if let Some(e) = e {
        print_attr(out, name, &super::expr::print(e));
    }
}

/// A joint reference as an attribute value: `&name;` for an entity, which is declared in the
/// DOCTYPE (see [`print_doctype`]) when it had a value.
pub(super) fn print_joint(out: &mut String, name: &str, j: &JointRef) {
    match &j.entity {
        Some(e) => out.push_str(&format!(" {name}=\"&{e};\"")),
        None => print_attr(out, name, &j.text),
    }
}

/// A DOCTYPE declaring the entities that `joints` were read through, if any had a value.
pub(super) fn print_doctype<'a>(joints: impl Iterator<Item = &'a JointRef>) -> String {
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
pub(super) fn print_params(out: &mut String, params: &[ParamDecl]) {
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
pub(super) fn unspan(e: &mut Expr) {
    use super::ast::ExprKind;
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
pub(super) fn unspan_params(params: &mut [ParamDecl]) {
    for p in params {
        p.name_span = Span::default();
        p.span = Span::default();
        p.value.iter_mut().chain(&mut p.min).chain(&mut p.max).for_each(unspan);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn codes(diags: &[Diag]) -> Vec<&'static str> {
        diags.iter().map(|d| d.code).collect()
    }

    fn ok(src: &str) -> Element {
        let (root, diags) = parse(src);
        assert!(diags.is_empty(), "unexpected diagnostics: {diags:#?}");
        root.expect("a root element")
    }

    fn only_error(src: &str) -> Diag {
        let (_, diags) = parse(src);
        assert_eq!(diags.len(), 1, "expected one diagnostic: {diags:#?}");
        diags.into_iter().next().unwrap()
    }

    const JOINTS_DTD: &str = r#"<!DOCTYPE joints [
  <!ENTITY Head1      " 0" >
  <!ENTITY Head2      " 1" >
  <!ENTITY LHip        " 2" >
  <!ENTITY RHip        " 3" >
  <!ENTITY LThigh1     " 4" >
  <!ENTITY RThigh1     " 5" >
  <!ENTITY LThigh2     " 6" >
  <!ENTITY RThigh2     " 7" >
  <!ENTITY LKnee       " 8" >
  <!ENTITY RKnee       " 9" >
  <!ENTITY LAnkle1     "10">
  <!ENTITY RAnkle1     "11">
  <!ENTITY LAnkle2     "12">
  <!ENTITY RAnkle2     "13">
  <!ENTITY LShoulder1  "14">
  <!ENTITY RShoulder1  "15">
  <!ENTITY LShoulder2  "16">
  <!ENTITY RShoulder2  "17">
  <!ENTITY LUpperArm   "18">
  <!ENTITY RUpperArm   "19">
  <!ENTITY LElbow       "20">
  <!ENTITY RElbow       "21">
]>
"#;

    #[test]
    fn elements_attributes_and_names_carry_exact_spans() {
        let src = r#"<?xml version="1.0"?>
<behavior name="Example1" type='slot'>
  <slot delta="200"><move id="3" angle="30 + |gyro.x|"/></slot>
</behavior>"#;
        let root = ok(src);
        assert_eq!(&src[root.name_span.range()], "behavior");
        assert_eq!(&src[root.span.range()], &src[src.find("<behavior").unwrap()..]);
        let ty = root.attr("type").unwrap();
        assert_eq!(&src[ty.name_span.range()], "type");
        assert_eq!(&src[ty.value_span.range()], "slot");
        assert_eq!(ty.value.text, "slot");
        let slot = &root.children[0];
        assert_eq!(&src[slot.span.range()], r#"<slot delta="200"><move id="3" angle="30 + |gyro.x|"/></slot>"#);
        let angle = slot.children[0].attr("angle").unwrap();
        assert_eq!(angle.value.text, "30 + |gyro.x|");
        assert_eq!(&src[angle.value.span(5..13).range()], "|gyro.x|");
        assert_eq!(root.text, None);
    }

    #[test]
    fn a_byte_order_mark_does_not_shift_spans() {
        let src = "\u{feff}<behavior name=\"x\"/>";
        let root = ok(src);
        assert_eq!(&src[root.attr("name").unwrap().value_span.range()], "x");
        let (_, diags) = parse("\u{feff}<a");
        assert_eq!(diags[0].span().start, 3);
    }

    #[test]
    fn the_thesis_joint_entities_expand_and_map_back_to_their_reference() {
        let src = format!("{JOINTS_DTD}<behavior><move id=\"&LKnee;\" angle=\"&RElbow; * 2\"/></behavior>");
        let root = ok(&src);
        let mv = &root.children[0];
        let id = mv.attr("id").unwrap();
        assert_eq!(id.value.text, " 8");
        assert_eq!(id.entity.as_deref(), Some("LKnee"));
        assert!(id.undeclared.is_empty());
        assert_eq!(&src[id.value.span(1..2).range()], "&LKnee;");
        let angle = mv.attr("angle").unwrap();
        assert_eq!(angle.value.text, "21 * 2");
        assert_eq!(angle.entity, None);
        assert_eq!(&src[angle.value.span(0..2).range()], "&RElbow;");
        assert_eq!(&src[angle.value.span(3..4).range()], "*");
        assert_eq!(&src[angle.value.whole().range()], "&RElbow; * 2");
    }

    #[test]
    fn undeclared_entities_stay_as_references_and_are_listed() {
        let src = r#"<behavior><move id=" &LKnee; " angle="&A;+&B;"/></behavior>"#;
        let root = ok(src);
        let id = root.children[0].attr("id").unwrap();
        assert_eq!(id.value.text, " &LKnee; ");
        assert_eq!(id.entity.as_deref(), Some("LKnee"));
        assert_eq!(id.undeclared.len(), 1);
        assert_eq!(id.undeclared[0].0, "LKnee");
        assert_eq!(&src[id.undeclared[0].1.range()], "&LKnee;");
        let angle = root.children[0].attr("angle").unwrap();
        assert_eq!(angle.entity, None);
        let names: Vec<_> = angle.undeclared.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["A", "B"]);
    }

    #[test]
    fn predefined_and_character_references_expand() {
        let src = r#"<a v="&lt;&gt;&amp;&apos;&quot;|&#38;&#x26;&#xe9;"/>"#;
        let root = ok(src);
        let v = root.attr("v").unwrap();
        assert_eq!(v.value.text, "<>&'\"|&&é");
        assert_eq!(&src[v.value.span(0..1).range()], "&lt;");
        assert_eq!(&src[v.value.span(6..7).range()], "&#38;");
        assert_eq!(&src[v.value.span(8..10).range()], "&#xe9;");
        assert!(v.undeclared.is_empty());
    }

    #[test]
    fn blanks_in_attribute_values_become_spaces() {
        let src = "<a v=\"1\t+\r\n2\n\"/>";
        let v = ok(src).attr("v").unwrap().value.clone();
        assert_eq!(v.text, "1 + 2 ");
        assert_eq!(&src[v.span(4..5).range()], "2");
        assert_eq!(&src[v.span(3..4).range()], "\r\n");
    }

    #[test]
    fn entities_may_reference_entities_and_the_first_declaration_wins() {
        let src = r#"<!DOCTYPE b [
  <!-- a comment --> <?pi x?>
  <!ELEMENT b ANY> <!ATTLIST b v CDATA "x>y">
  <!ENTITY half "0.5"> <!ENTITY t '&half; * &two;'> <!ENTITY two "2"> <!ENTITY two "3">
  <!ENTITY amp2 "&#38;#38;">
]><b v="&t;" w="&amp2;"/>"#;
        let root = ok(src);
        assert_eq!(root.attr("v").unwrap().value.text, "0.5 * 2");
        assert_eq!(root.attr("w").unwrap().value.text, "&");
    }

    #[test]
    fn text_content_is_kept_with_entities_expanded() {
        let src = r#"<!DOCTYPE b [<!ENTITY T "0.4">]><b><delta> &T; * 2 </delta><x><![CDATA[1<2]]></x><y> </y></b>"#;
        let root = ok(src);
        let delta = root.children[0].text.as_ref().unwrap();
        assert_eq!(delta.text, " 0.4 * 2 ");
        assert_eq!(&src[delta.span(1..4).range()], "&T;");
        assert_eq!(&src[delta.span(5..6).range()], "*");
        assert_eq!(root.children[1].text.as_ref().unwrap().text, "1<2");
        assert_eq!(root.children[2].text, None);
        assert_eq!(root.text, None);
    }

    #[test]
    fn an_undeclared_entity_in_text_is_an_error_with_a_suggestion() {
        let d = only_error(r#"<!DOCTYPE b [<!ENTITY period "0.4">]><b><delta>&perod;</delta></b>"#);
        assert_eq!(d.code, UNKNOWN_ENTITY);
        assert_eq!(d.help.as_deref(), Some("did you mean `period`?"));
    }

    #[test]
    fn malformed_xml_is_reported_with_its_position() {
        let src = "<behavior>\n  <slot delta=\"1\"\n</behavior>";
        let d = only_error(src);
        assert_eq!(d.code, XML);
        assert_eq!(d.message, "malformed XML: `<` inside a tag");
        assert_eq!(d.span(), Span::new(29, 30));
        let d = only_error("<behavior>\n  <slot delta=\"1\"");
        assert_eq!(d.message, "malformed XML: tag is never closed with `>`");
        assert_eq!(d.span(), Span::new(13, 14));
        let d = only_error("<behavior>\n  <slot delta=\"1");
        assert_eq!(d.message, "malformed XML: attribute value is never closed with `\"`");
        let (root, _) = parse("<a>&b</a>");
        assert_eq!(root.map(|r| r.name).as_deref(), Some("a"));
        let d = only_error("<a>&b</a>");
        assert_eq!((d.code, d.span().start), (XML, 3));
        assert_eq!(only_error("<a v=1/>").code, XML);
        assert_eq!(only_error(r#"<a v="&1;"/>"#).code, XML);
        assert_eq!(only_error(r#"<a v="&#0;"/>"#).code, XML);
        assert_eq!(only_error(r#"<a v="a & b"/>"#).code, XML);
    }

    #[test]
    fn a_duplicate_attribute_labels_both() {
        let src = r#"<a v="1" v="2"/>"#;
        let d = only_error(src);
        assert_eq!(d.code, DUPLICATE_ATTR);
        assert_eq!(d.labels.len(), 2);
        assert_eq!(d.labels[0].span, Span::new(9, 10));
        assert_eq!(d.labels[1].span, Span::new(3, 4));
    }

    #[test]
    fn an_element_never_closed_is_labelled_at_its_start_tag() {
        let src = "<behavior>\n  <slot delta=\"1\">\n    <move id=\"1\"/>\n";
        let (root, diags) = parse(src);
        assert_eq!(codes(&diags), [UNCLOSED, UNCLOSED]);
        assert_eq!(diags[0].message, "`<slot>` is never closed");
        assert_eq!(&src[diags[0].span().range()], "<slot delta=\"1\">");
        assert_eq!(diags[1].message, "`<behavior>` is never closed");
        let root = root.unwrap();
        assert_eq!(root.children[0].children.len(), 1);
    }

    #[test]
    fn a_mismatched_end_tag_labels_both_tags_and_recovers() {
        let src = "<behavior><slot></slto></behavior>";
        let (root, diags) = parse(src);
        assert_eq!(codes(&diags), [MISMATCHED]);
        assert_eq!(&src[diags[0].labels[0].span.range()], "</slto>");
        assert_eq!(&src[diags[0].labels[1].span.range()], "<slot>");
        assert_eq!(root.unwrap().children.len(), 1);
        let (root, diags) = parse("<behavior></slot></behavior>");
        assert_eq!(codes(&diags), [MISMATCHED]);
        assert!(root.is_some());
    }

    #[test]
    fn an_end_tag_of_an_outer_element_is_reported_at_the_elements_left_open() {
        let src = "<behavior>\n  <slot delta=\"1\">\n    <move id=\"1\"/>\n</behavior>";
        let (root, diags) = parse(src);
        assert_eq!(codes(&diags), [UNCLOSED]);
        let d = &diags[0];
        assert_eq!(d.message, "`<slot>` is never closed");
        assert_eq!(&src[d.labels[0].span.range()], "<slot delta=\"1\">");
        assert_eq!(&src[d.labels[1].span.range()], "</behavior>");
        assert_eq!(d.labels[1].message, "`</behavior>` comes while `<slot>` is still open");
        assert_eq!(d.help.as_deref(), Some("close it with `</slot>` before `</behavior>`"));
        assert_eq!(root.unwrap().children[0].children.len(), 1);
        // A `<move>` missing its `/`, and every element opened after the one the end tag names.
        let src = "<behavior><slot><move id=\"1\"></behavior>";
        let (_, diags) = parse(src);
        let got: Vec<_> = diags.iter().map(|d| (d.code, &src[d.span().range()], d.help.as_deref().unwrap())).collect();
        assert_eq!(
            got,
            [
                (UNCLOSED, "<slot>", "close it with `</slot>` before `</behavior>`"),
                (UNCLOSED, "<move id=\"1\">", "end this start tag with `/>`, or close it with `</move>` before `</behavior>`"),
            ]
        );
    }

    #[test]
    fn content_after_the_root_and_a_missing_root_are_errors() {
        assert_eq!(only_error("<a/><b/>").code, AFTER_ROOT);
        assert_eq!(only_error("<a/> x").code, AFTER_ROOT);
        assert_eq!(only_error("x <a/>").code, AFTER_ROOT);
        assert_eq!(only_error("<a/></a>").code, MISMATCHED);
        let (root, diags) = parse("<?xml version=\"1.0\"?>\n<!-- nothing -->\n");
        assert!(root.is_none());
        assert_eq!(codes(&diags), [NO_ROOT]);
        let (root, diags) = parse("<a/><b/>");
        assert_eq!(root.unwrap().name, "a");
        assert_eq!(diags.len(), 1);
    }

    #[test]
    fn nesting_deeper_than_the_limit_is_refused() {
        let ok_depth = "<a>".repeat(MAX_DEPTH) + &"</a>".repeat(MAX_DEPTH);
        assert!(parse(&ok_depth).1.is_empty());
        let deep = "<a>".repeat(100_000);
        let (root, diags) = parse(&deep);
        assert_eq!(codes(&diags), [TOO_DEEP]);
        assert!(root.is_some());
    }

    #[test]
    fn external_dtds_and_entities_are_refused() {
        let d = only_error(r#"<!DOCTYPE b SYSTEM "file:///etc/passwd"><b/>"#);
        assert_eq!(d.code, EXTERNAL);
        let src = r#"<!DOCTYPE b [<!ENTITY x SYSTEM "file:///etc/passwd">]><b v="&x;"/>"#;
        let (root, diags) = parse(src);
        assert_eq!(codes(&diags), [EXTERNAL]);
        let v = root.unwrap().attrs[0].clone();
        assert_eq!(v.value.text, "&x;");
        assert_eq!(v.undeclared.len(), 1);
        let d = only_error(r#"<!DOCTYPE b PUBLIC "-//x//y" "http://example.com/x.dtd"><b/>"#);
        assert_eq!(d.code, EXTERNAL);
    }

    #[test]
    fn parameter_entities_are_unsupported() {
        let (_, diags) = parse(r#"<!DOCTYPE b [<!ENTITY % p "x"> %p;]><b/>"#);
        assert_eq!(codes(&diags), [UNSUPPORTED_DTD, UNSUPPORTED_DTD]);
        assert_eq!(only_error(r#"<!DOCTYPE b [<!ENTITY e "%p;">]><b/>"#).code, UNSUPPORTED_DTD);
    }

    #[test]
    fn a_recursive_entity_is_reported_with_its_chain() {
        let src = r#"<!DOCTYPE b [<!ENTITY a "x&b;"><!ENTITY b "&a;">]><b v="&a;"/>"#;
        let d = only_error(src);
        assert_eq!(d.code, RECURSIVE);
        assert_eq!(d.help.as_deref(), Some("the chain `a` → `b` → `a` never ends"));
        assert_eq!(&src[d.labels[1].span.range()], "a");
        assert_eq!(only_error(r#"<!DOCTYPE b [<!ENTITY a "&a;">]><b v="&a;"/>"#).code, RECURSIVE);
    }

    #[test]
    fn entity_nesting_is_limited_to_sixteen() {
        let chain = |n: usize| {
            let mut dtd = String::from("<!DOCTYPE b [<!ENTITY e0 \"1\">");
            for i in 1..n {
                dtd.push_str(&format!("<!ENTITY e{i} \"&e{};\">", i - 1));
            }
            format!("{dtd}]><b v=\"&e{};\"/>", n - 1)
        };
        let (root, diags) = parse(&chain(MAX_ENTITY_DEPTH));
        assert!(diags.is_empty(), "{diags:#?}");
        assert_eq!(root.unwrap().attrs[0].value.text, "1");
        assert_eq!(only_error(&chain(MAX_ENTITY_DEPTH + 1)).code, LIMIT);
    }

    #[test]
    fn a_billion_laughs_bomb_fails_fast() {
        let mut dtd = String::from("<!DOCTYPE lolz [<!ENTITY lol \"lol\">");
        for i in 1..10 {
            let prev = if i == 1 { "lol".to_string() } else { format!("lol{}", i - 1) };
            dtd.push_str(&format!("<!ENTITY lol{i} \"{}\">", format!("&{prev};").repeat(10)));
        }
        let src = format!("{dtd}]><lolz v=\"&lol9;\">&lol9;</lolz>");
        let started = Instant::now();
        let (root, diags) = parse(&src);
        assert!(started.elapsed() < Duration::from_secs(1));
        assert_eq!(codes(&diags), [LIMIT, LIMIT]);
        assert!(root.unwrap().attrs[0].value.text.len() < 100);
    }

    #[test]
    fn a_fan_of_empty_entities_is_bounded_too() {
        let mut dtd = String::from("<!DOCTYPE b [<!ENTITY z \"\">");
        for i in 1..8 {
            let prev = if i == 1 { "z".to_string() } else { format!("z{}", i - 1) };
            dtd.push_str(&format!("<!ENTITY z{i} \"{}\">", format!("&{prev};").repeat(100)));
        }
        let src = format!("{dtd}]><b v=\"&z7;\"/>");
        let started = Instant::now();
        assert_eq!(only_error(&src).code, LIMIT);
        assert!(started.elapsed() < Duration::from_secs(1));
    }

    #[test]
    fn the_document_expansion_budget_is_shared_by_all_values() {
        let big = "x".repeat(60 << 10);
        let uses = "<m v=\"&big;\"/>".repeat(20);
        let src = format!("<!DOCTYPE b [<!ENTITY big \"{big}\">]><b>{uses}</b>");
        let (root, diags) = parse(&src);
        assert_eq!(codes(&diags), [LIMIT]);
        let expanded = root.unwrap().children.iter().filter(|m| m.attrs[0].value.text.len() > 1000).count();
        assert_eq!(expanded, MAX_EXPANSION_BYTES / (60 << 10));
    }

    #[test]
    fn the_thesis_misprinted_internal_subset_end_gets_a_hint() {
        let src = "<!DOCTYPE joints [\n  <!ENTITY LKnee \" 8\" >\n>]\n<behavior/>";
        let (root, diags) = parse(src);
        assert!(root.is_none());
        assert_eq!(codes(&diags), [XML]);
        assert_eq!(diags[0].help.as_deref(), Some("the internal subset ends with `]>`, not `>]`"));
    }

    #[test]
    fn a_doctype_after_the_root_is_an_error() {
        assert_eq!(only_error("<a><!DOCTYPE a></a>").code, XML);
    }

    fn corpus(path: &str) -> String {
        let file = format!("{}/tests/data/fcpcodebase/{path}", env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("reading {file}: {e}"))
    }

    #[test]
    fn a_corpus_file_reads_cleanly() {
        let src = corpus("r0/Kick_Motion.xml");
        let root = ok(&src);
        assert_eq!(root.name, "behavior");
        assert_eq!(root.children.len(), 2);
        assert_eq!(root.children[0].children.len(), 7);
        assert_eq!(&src[root.children[1].children[0].attr("angle").unwrap().value_span.range()], "-45");
    }

    #[test]
    fn every_truncation_of_a_corpus_file_gives_diagnostics_not_panics() {
        let src = corpus("r0/Kick_Motion.xml");
        for end in (0..src.len()).filter(|&e| src.is_char_boundary(e)) {
            let (_, diags) = parse(&src[..end]);
            if end > 0 && !src[..end].trim_end().ends_with("</behavior>") {
                assert!(diags.iter().any(Diag::is_error), "no error for a file cut at byte {end}");
            }
            for d in &diags {
                assert!(d.span().end <= end, "span {:?} past the end {end}", d.span());
            }
        }
    }
}
