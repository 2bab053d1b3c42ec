//! The DOCTYPE: its internal subset read into the document's [`Entities`] (general entities;
//! comments, PIs and other declarations skipped), external DTDs and entities and parameter
//! entities refused, but for a reference to a robot's entity file (`SYSTEM "nao.ent"`), which is
//! accepted and not read.

use super::entities::{is_name_char, pieces, Entities, Entity, Piece};
use super::msg;
use crate::diag::Diag;
use crate::span::Span;
use std::ops::Range;

impl Entities {
    /// Reads the DOCTYPE content `d` (after `<!DOCTYPE`, before the final `>`) at file offset
    /// `at`. Returns false after a syntax error that makes the rest of the file unreadable.
    pub(super) fn read_doctype(&mut self, d: &str, at: usize, diags: &mut Vec<Diag>) -> bool {
        let mut c = Cursor { s: d, pos: 0, at };
        let name = c.name();
        if name.is_empty() {
            diags.push(msg::doctype_without_name(c.here()));
            return false;
        }
        c.skip_ws();
        if c.starts_with("SYSTEM") || c.starts_with("PUBLIC") {
            let kw = c.span(c.pos..c.pos + 6);
            let system = c.starts_with("SYSTEM");
            c.pos += 6;
            let mut literals = Vec::new();
            while c.skip_ws() || c.quoted().map(|l| literals.push(l)).is_some() {}
            // A robot's entity file (`mdlc robot nao --entities`, docs/schema/nao.ent) declares
            // the joints mdlc builds in: named for XML tools, never read here.
            let entity_file = system && literals.len() == 1 && literals[0].ends_with(".ent");
            if !entity_file {
                diags.push(msg::external_dtd(kw));
            }
        }
        if c.eat("[") {
            if !self.internal_subset(&mut c, diags) {
                return false;
            }
            if !c.eat("]") {
                diags.push(msg::subset_not_closed(c.here()));
                return false;
            }
        }
        c.skip_ws();
        if c.pos < d.len() {
            let span = c.span(c.pos..d.len());
            diags.push(msg::text_after_doctype(span));
            return false;
        }
        true
    }

    fn internal_subset(&mut self, c: &mut Cursor<'_>, diags: &mut Vec<Diag>) -> bool {
        loop {
            c.skip_ws();
            if c.pos >= c.s.len() || c.starts_with("]") {
                return true;
            }
            if c.eat("<!--") {
                if !c.skip_past("-->") {
                    diags.push(msg::subset_comment_not_closed(c.here()));
                    return false;
                }
            } else if c.eat("<?") {
                if !c.skip_past("?>") {
                    diags.push(msg::subset_pi_not_closed(c.here()));
                    return false;
                }
            } else if c.starts_with("<!ENTITY") {
                let start = c.pos;
                c.pos += 8;
                if !self.entity_decl(c, start, diags) {
                    return false;
                }
            } else if c.starts_with("<!ELEMENT") || c.starts_with("<!ATTLIST") || c.starts_with("<!NOTATION") {
                if !c.skip_decl() {
                    diags.push(msg::declaration_not_closed(c.here()));
                    return false;
                }
            } else if c.starts_with("%") {
                let start = c.pos;
                let end = c.s[start..].find(';').map_or(c.s.len(), |i| start + i + 1);
                diags.push(msg::parameter_reference_in_subset(c.span(start..end)));
                c.pos = end;
            } else {
                let here = c.span(c.pos..c.pos + c.s[c.pos..].chars().next().map_or(0, char::len_utf8));
                diags.push(msg::unexpected_in_subset(here, c.starts_with(">")));
                return false;
            }
        }
    }

    /// `<!ENTITY` has been read (at `start`); reads the rest of the declaration.
    fn entity_decl(&mut self, c: &mut Cursor<'_>, start: usize, diags: &mut Vec<Diag>) -> bool {
        c.skip_ws();
        if c.starts_with("%") {
            let end = c.decl_end();
            diags.push(msg::parameter_entity(c.span(start..end)));
            c.pos = end;
            return true;
        }
        let name_start = c.pos;
        let name = c.name();
        let name_span = c.span(name_start..c.pos);
        if name.is_empty() {
            diags.push(msg::entity_without_name(c.here()));
            return false;
        }
        c.skip_ws();
        if c.starts_with("SYSTEM") || c.starts_with("PUBLIC") {
            let end = c.decl_end();
            diags.push(msg::external_entity(name, c.span(start..end)));
            c.pos = end;
            return true;
        }
        let value_start = c.pos + 1;
        let Some(raw) = c.quoted() else {
            diags.push(msg::entity_without_value(name, c.here()));
            return false;
        };
        c.skip_ws();
        if !c.eat(">") {
            diags.push(msg::entity_decl_not_closed(name, c.here()));
            return false;
        }
        let value_at = c.at + value_start;
        if let Some(i) = raw.find('%') {
            diags.push(msg::parameter_reference_in_value(Span::new(value_at + i, value_at + i + 1)));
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
                    diags.push(msg::bad_reference(message, Span::new(value_at + r.start, value_at + r.end)));
                    return true;
                }
            }
        }
        self.decls.entry(name.to_string()).or_insert(Entity { value, name_span });
        true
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
