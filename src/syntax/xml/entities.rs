//! Entity expansion: references (`&name;`, `&#38;`) split out of attribute values and text,
//! and expanded against the entities the DTD declares, bounded before any text is built
//! ([`MAX_ENTITY_DEPTH`], [`MAX_VALUE_BYTES`], [`MAX_EXPANSION_BYTES`]).

use super::msg;
use super::{MAX_ENTITY_DEPTH, MAX_EXPANSION_BYTES, MAX_VALUE_BYTES};
use crate::diag::Diag;
use crate::span::{MappedText, Span};
use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

/// A general entity the internal subset declares.
pub(super) struct Entity {
    /// Replacement text (character references already replaced).
    pub(super) value: String,
    pub(super) name_span: Span,
}

/// The entities of one document and what expanding them has cost so far.
#[derive(Default)]
pub(super) struct Entities {
    pub(super) decls: BTreeMap<String, Entity>,
    /// Size and nesting height of the entities measured so far.
    measured: HashMap<String, (usize, usize)>,
    /// Bytes produced by entity expansion so far in this document.
    expanded: usize,
    budget_reported: bool,
}

/// Why an entity cannot be expanded.
#[derive(Debug)]
pub(super) enum ExpandError {
    /// The chain of entities that leads back to its first.
    Cycle(Vec<String>),
    TooDeep,
    TooLong,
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

    /// Expands the raw attribute value `raw` found at file offset `at`.
    pub(super) fn attr_value(&mut self, raw: &str, at: usize, diags: &mut Vec<Diag>) -> (MappedText, Option<String>, Vec<(String, Span)>) {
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
                    } else if self.decls.contains_key(name) {
                        match self.expand(name, span, &mut value_len, true, &mut undeclared, diags) {
                            Some(s) => out.push_replacement(&s, span),
                            None => out.push_verbatim(&raw[r.clone()], span.start),
                        }
                    } else {
                        out.push_verbatim(&raw[r.clone()], span.start);
                        undeclared.push((name.to_string(), span));
                    }
                }
                Piece::Bad(message) => {
                    diags.push(msg::bad_reference(message, span));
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

    /// Expands the reference `&name;` or `&#..;` in text at `tag` (its span in the file);
    /// `raw` is its text.
    pub(super) fn expand_text(&mut self, raw: &str, tag: Span, diags: &mut Vec<Diag>) -> Option<String> {
        let (_, piece) = pieces(raw).into_iter().next()?;
        match piece {
            Piece::Char(c) => Some(c.to_string()),
            Piece::Entity(name) => {
                if let Some(s) = predefined(name) {
                    return Some(s.to_string());
                }
                if !self.decls.contains_key(name) {
                    diags.push(msg::undeclared_in_text(name, tag, self.decls.keys().map(String::as_str)));
                    return None;
                }
                let mut undeclared = Vec::new();
                let mut len = 0;
                let s = self.expand(name, tag, &mut len, false, &mut undeclared, diags)?;
                for (inner, _) in undeclared {
                    diags.push(msg::undeclared_inside(&inner, name, tag));
                }
                Some(s)
            }
            Piece::Bad(message) => {
                diags.push(msg::bad_reference(message, tag));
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
        diags: &mut Vec<Diag>,
    ) -> Option<String> {
        let len = match self.measure(name, &mut Vec::new()) {
            Ok((len, _)) => len,
            Err(e) => {
                let decl = self.decls.get(name).map(|e| e.name_span);
                diags.push(msg::expand_error(&e, name, span, decl));
                return None;
            }
        };
        *value_len += len;
        if *value_len > MAX_VALUE_BYTES {
            diags.push(msg::value_too_long(name, len, span));
            return None;
        }
        if self.expanded + len > MAX_EXPANSION_BYTES {
            if !self.budget_reported {
                self.budget_reported = true;
                diags.push(msg::document_expansion_limit(span));
            }
            return None;
        }
        self.expanded += len;
        let mut out = String::with_capacity(len);
        let mut inner = Vec::new();
        self.expand_into(name, normalize, &mut out, &mut inner);
        undeclared.extend(inner.into_iter().map(|n| (n, span)));
        Some(out)
    }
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

/// A piece of text that may hold references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Piece<'a> {
    Text(&'a str),
    Char(char),
    /// `&name;` (the name).
    Entity(&'a str),
    /// A malformed reference, with what is wrong.
    Bad(&'static str),
}

/// Splits `s` into text and references, with their byte ranges in `s`.
pub(super) fn pieces(s: &str) -> Vec<(Range<usize>, Piece<'_>)> {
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

pub(super) fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | ':' | '-' | '.')
}
