//! The element tree: quick-xml's events read into [`Element`]s with byte spans into the file,
//! end tags matched here (to label both tags and recover), text and references collected into
//! each element's text.

use super::entities::{is_name_char, Entities};
use super::msg::{self, MISMATCHED, XML};
use super::{Attr, Element, MAX_DEPTH};
use crate::diag::Diag;
use crate::span::{MappedText, Span};
use quick_xml::events::attributes::AttrError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

/// Reads the document `src`, whose text after a byte order mark is `body`.
pub(super) fn read(src: &str, body: &str) -> (Option<Element>, Vec<Diag>) {
    let mut p = Parser { src, base: src.len() - body.len(), diags: Vec::new(), entities: Entities::default() };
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

/// The elements read so far.
#[derive(Default)]
struct Tree {
    /// The elements open, outermost first.
    stack: Vec<Open>,
    /// The elements closed at the top level (one, unless the document is wrong).
    roots: Vec<Element>,
    seen_doctype: bool,
}

impl Tree {
    /// Whether an element starting now would be a second root.
    fn after_root(&self) -> bool {
        self.stack.is_empty() && !self.roots.is_empty()
    }

    /// Finishes `open` at byte `end` and attaches it to its parent or to the roots.
    fn close(&mut self, mut open: Open, end: usize) {
        open.el.span = Span::new(open.start_tag.start, end.max(open.start_tag.start));
        if !open.text.text.trim().is_empty() {
            open.el.text = Some(open.text);
        }
        match self.stack.last_mut() {
            Some(parent) => parent.el.children.push(open.el),
            None => self.roots.push(open.el),
        }
    }
}

/// What the event loop does after an event.
enum Next {
    Read,
    /// Stop reading, and report what is left open.
    Finish,
    /// Stop reading: nothing of the document can be trusted.
    Abandon,
}

struct Parser<'s> {
    src: &'s str,
    /// Length of a byte order mark, which quick-xml positions do not count.
    base: usize,
    diags: Vec<Diag>,
    entities: Entities,
}

impl<'s> Parser<'s> {
    fn run(&mut self, body: &'s str) -> Option<Element> {
        let mut reader = Reader::from_str(body);
        // End tags are matched here, to label both tags and to recover.
        reader.config_mut().check_end_names = false;
        reader.config_mut().allow_unmatched_ends = true;
        let mut tree = Tree::default();
        let mut clean_eof = false;
        loop {
            let before = self.base + reader.buffer_position() as usize;
            let event = match reader.read_event() {
                Ok(e) => e,
                Err(e) => {
                    let at = self.base + reader.error_position() as usize;
                    self.diags.push(msg::quick_xml_error(&e, self.char_span(at)));
                    break;
                }
            };
            let after = self.base + reader.buffer_position() as usize;
            let tag = Span::new(before, after.max(before));
            if let Event::Eof = event {
                clean_eof = true;
                break;
            }
            match self.event(event, before, tag, &mut tree) {
                Next::Read => {}
                Next::Finish => break,
                Next::Abandon => return None,
            }
        }
        self.finish(tree, clean_eof)
    }

    /// One event (not the end of the file) that starts at `before` and spans `tag`.
    fn event(&mut self, event: Event<'s>, before: usize, tag: Span, tree: &mut Tree) -> Next {
        match event {
            Event::Eof => return Next::Finish,
            Event::Decl(_) if before != self.base => self.diags.push(msg::decl_not_first(tag)),
            Event::Comment(c) if c.contains("--") || c.ends_with('-') => self.diags.push(msg::dashes_in_comment(tag)),
            Event::Decl(_) | Event::PI(_) | Event::Comment(_) => {}
            Event::DocType(d) => return self.doctype(&d, before, tag, tree),
            Event::Start(_) | Event::Empty(_) if tree.stack.len() >= MAX_DEPTH => {
                self.diags.push(msg::too_deep(tag));
                return Next::Finish;
            }
            Event::Start(e) => {
                let open = self.open(&e, tag, tree.after_root());
                tree.stack.push(open);
            }
            Event::Empty(e) => {
                let open = self.open(&e, tag, tree.after_root());
                tree.close(open, tag.end);
            }
            Event::End(e) => {
                let name: &str = e.name().0;
                return self.end_tag(name, tag, tree);
            }
            Event::Text(t) => self.text(&t, before, tree),
            Event::CData(c) => {
                let at = self.offset(&c, before);
                match tree.stack.last_mut() {
                    Some(top) => top.text.push_verbatim(&c, at),
                    None => self.diags.push(msg::outside_root(tag, "text", !tree.roots.is_empty())),
                }
            }
            Event::GeneralRef(_) => self.reference(tag, tree),
        }
        Next::Read
    }

    /// After the last event: the elements left open are reported and closed; the root, if any.
    fn finish(&mut self, mut tree: Tree, clean_eof: bool) -> Option<Element> {
        // After malformed XML or a wrong end tag, unclosed elements are usually its consequence.
        if clean_eof && !self.diags.iter().any(|d| d.code == XML || d.code == MISMATCHED) {
            for open in tree.stack.iter().rev() {
                self.diags.push(msg::never_closed(&open.el.name, open.start_tag));
            }
        }
        while let Some(open) = tree.stack.pop() {
            tree.close(open, self.src.len());
        }
        if tree.roots.is_empty() && clean_eof {
            self.diags.push(msg::no_root(Span::point(self.src.len())));
        }
        tree.roots.into_iter().next()
    }

    /// The DOCTYPE content `d` (after `<!DOCTYPE`), in the event at `before` spanning `tag`.
    fn doctype(&mut self, d: &str, before: usize, tag: Span, tree: &mut Tree) -> Next {
        if tree.seen_doctype || !tree.roots.is_empty() || !tree.stack.is_empty() {
            self.diags.push(msg::misplaced_doctype(tag));
            return Next::Read;
        }
        tree.seen_doctype = true;
        let at = self.offset(d, before);
        if self.entities.read_doctype(d, at, &mut self.diags) {
            Next::Read
        } else {
            Next::Abandon
        }
    }

    /// The end tag `</name>` at `tag`: closes the elements up to and including the one it names.
    fn end_tag(&mut self, name: &str, tag: Span, tree: &mut Tree) -> Next {
        match tree.stack.last() {
            Some(top) if top.el.name == name => {}
            _ if tree.stack.iter().any(|o| o.el.name == name) => {
                // `</behavior>` while `<slot>` is open: the mistake is the `<slot>`
                // never closed (every element opened after the one this end tag
                // names), reported where it was opened.
                let from = tree.stack.iter().rposition(|o| o.el.name == name).map_or(0, |i| i + 1);
                for (i, open) in tree.stack.iter().enumerate().skip(from) {
                    let innermost = i + 1 == tree.stack.len();
                    let empty = innermost && open.el.children.is_empty() && open.text.text.trim().is_empty();
                    self.diags.push(msg::unclosed_before(&open.el.name, empty, open.start_tag, name, tag));
                }
                return Next::Finish;
            }
            _ => {
                let d = match tree.stack.last() {
                    Some(top) => msg::mismatched_end_tag(name, &top.el.name, tag, top.start_tag),
                    None => msg::end_tag_without_start(name, tag),
                };
                self.diags.push(d);
                // Whatever follows a wrong end tag is mostly its consequence.
                return Next::Finish;
            }
        }
        // Close up to and including the element this end tag names.
        while let Some(open) = tree.stack.pop() {
            let done = open.el.name == name;
            tree.close(open, tag.end);
            if done {
                break;
            }
        }
        Next::Read
    }

    /// Character data `t` of the event at `before`.
    fn text(&mut self, t: &str, before: usize, tree: &mut Tree) {
        let at = self.offset(t, before);
        match tree.stack.last_mut() {
            Some(top) => top.text.push_verbatim(t, at),
            None => {
                let lead = t.len() - t.trim_start().len();
                if lead < t.len() {
                    let end = at + t.trim_end().len();
                    self.diags.push(msg::outside_root(Span::new(at + lead, end), "text", !tree.roots.is_empty()));
                }
            }
        }
    }

    /// A reference in text, at `tag`.
    fn reference(&mut self, tag: Span, tree: &mut Tree) {
        if tree.stack.is_empty() {
            self.diags.push(msg::outside_root(tag, "a reference", !tree.roots.is_empty()));
            return;
        }
        let text = self.entities.expand_text(&self.src[tag.range()], tag, &mut self.diags);
        if let (Some(top), Some(text)) = (tree.stack.last_mut(), text) {
            top.text.push_replacement(&text, tag);
        }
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

    /// The start tag `e` at `tag`, with its attributes; `after_root`: a second root element.
    fn open(&mut self, e: &BytesStart<'_>, tag: Span, after_root: bool) -> Open {
        let name: &str = e.name().0;
        let name_at = self.offset(name, tag.start + 1);
        if after_root {
            self.diags.push(msg::second_root(name, tag));
        }
        let mut attrs = Vec::new();
        let raw = e.attributes_raw();
        if let Some(lt) = unquoted_lt(raw) {
            let at = self.offset(raw, name_at + name.len()) + lt;
            self.diags.push(msg::lt_in_tag(name, self.char_span(at), Span::new(tag.start, at)));
            return Open { el: bare_element(name, name_at, tag), start_tag: tag, text: MappedText::default() };
        }
        for a in e.attributes() {
            match a {
                Ok(a) => {
                    let key: &str = a.key.0;
                    let attr = self.attribute(key, &a.value, name_at);
                    attrs.push(attr);
                }
                Err(AttrError::Duplicated(again, first)) => {
                    let again = self.name_span_at(name_at + again);
                    let first = self.name_span_at(name_at + first);
                    let src = self.src;
                    let key = &src[again.range()];
                    self.diags.push(msg::duplicate_attribute(key, again, first));
                }
                Err(err) => {
                    let d = msg::attribute_error(&err, |at| self.char_span(name_at + at));
                    self.diags.push(d);
                    break;
                }
            }
        }
        let el = Element { attrs, ..bare_element(name, name_at, tag) };
        Open { el, start_tag: tag, text: MappedText::default() }
    }

    /// The attribute `key="raw"` of the tag whose name starts at `name_at`.
    fn attribute(&mut self, key: &str, raw: &str, name_at: usize) -> Attr {
        let key_at = self.offset(key, name_at);
        let value_at = self.offset(raw, key_at + key.len());
        // After the closing quote comes a blank, `/` or `>` (XML 1.0 §3.1).
        let after = value_at + raw.len() + 1;
        if self.src.as_bytes().get(after).is_some_and(|b| !b" \t\r\n/>".contains(b)) {
            self.diags.push(msg::no_blank_between_attributes(self.char_span(after)));
        }
        let errors = self.diags.len();
        let (value, entity, undeclared) = self.entities.attr_value(raw, value_at, &mut self.diags);
        let broken = self.diags.len() > errors;
        Attr {
            name: key.to_string(),
            name_span: Span::new(key_at, key_at + key.len()),
            value,
            value_span: Span::new(value_at, value_at + raw.len()),
            entity,
            undeclared,
            broken,
        }
    }

    /// The span of the XML name starting at `at`.
    fn name_span_at(&self, at: usize) -> Span {
        let at = at.min(self.src.len());
        let len = self.src.get(at..).map_or(0, |rest| rest.find(|c: char| !is_name_char(c)).unwrap_or(rest.len()));
        Span::new(at, at + len)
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
