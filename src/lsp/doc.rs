//! An open document: its text, what `mdlc check` makes of it, and the translation between byte
//! offsets and the editor's positions (lines and UTF-16 code units, LSP's default encoding).

use crate::driver::{self, Checked};
use crate::robot::Robot;
use crate::span::Span;
use lsp_types::{Position, Range};

/// A document as the editor has it, checked.
pub struct Document {
    /// The file's name, which says its language (`.step`, `.xml`).
    pub name: String,
    pub version: i32,
    pub text: String,
    /// The check of `text`, on the same document model as `mdlc check`.
    pub checked: Checked,
    /// The robot it was checked against: the editor's setting, else the one the file names, else
    /// the NAO.
    pub robot: Robot,
    lines: Vec<usize>,
}

impl Document {
    /// `text` checked as `mdlc check` checks a file named `name`.
    pub fn new(name: &str, version: i32, text: String, robot: Option<&Robot>) -> Document {
        let opts = driver::Options::default().for_file(name);
        let (checked, chosen) = driver::check_for(text.as_bytes(), robot, &opts);
        let robot = chosen.into_owned();
        let lines = std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect();
        Document { name: name.to_string(), version, text, checked, robot, lines }
    }

    /// The editor's position of byte `offset` (clamped to the text, and to a char boundary).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.lines.partition_point(|&s| s <= offset) - 1;
        let col: usize = self.text[self.lines[line]..offset].chars().map(char::len_utf16).sum();
        Position { line: line as u32, character: col as u32 }
    }

    /// The byte offset of an editor's position (past the end of a line: its end).
    pub fn offset(&self, p: Position) -> usize {
        let Some(&start) = self.lines.get(p.line as usize) else { return self.text.len() };
        let end = self.lines.get(p.line as usize + 1).map_or(self.text.len(), |&e| e);
        let mut units = 0;
        for (i, c) in self.text[start..end].char_indices() {
            if units >= p.character as usize || c == '\n' {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }

    /// Whether the document is a behavior: a step script, or XML whose root is `<behavior>` (an
    /// editor hands the server every XML file; the others are not mdlc's to judge).
    pub fn is_behavior(&self) -> bool {
        let text = self.text.trim_start_matches('\u{feff}').trim_start();
        if !text.starts_with('<') {
            return true;
        }
        let mut rest = text;
        // Past the prolog: declarations, comments and processing instructions.
        while let Some(after) = rest.strip_prefix('<') {
            if after.starts_with('?') || after.starts_with('!') {
                let close = if after.starts_with("!--") { rest.find("-->").map(|i| i + 3) } else { rest.find('>').map(|i| i + 1) };
                let Some(close) = close else { return true };
                rest = rest[close..].trim_start();
            } else {
                return after.starts_with("behavior") && !after["behavior".len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_' || c == '-');
            }
        }
        true
    }

    pub fn range(&self, span: Span) -> Range {
        Range { start: self.position(span.start), end: self.position(span.end) }
    }

    pub fn span(&self, r: Range) -> Span {
        Span::new(self.offset(r.start), self.offset(r.end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units_and_round_trip() {
        // `°` is one UTF-16 unit (two bytes), `𝜃` two (four bytes).
        let d = Document::new("a.step", 0, "j1 30°\nw𝜃 5\n".into(), None);
        assert_eq!(d.position(0), Position { line: 0, character: 0 });
        assert_eq!(d.position(7), Position { line: 0, character: 6 });
        assert_eq!(d.position(8), Position { line: 1, character: 0 });
        // After `𝜃` (bytes 9..13), three units in.
        assert_eq!(d.position(13), Position { line: 1, character: 3 });
        for off in [0, 3, 5, 7, 8, 9, 13, 14, 15, 16] {
            assert_eq!(d.offset(d.position(off)), off, "{off}");
        }
        // Inside a char: its start; past the end: the end.
        assert_eq!(d.position(6), Position { line: 0, character: 5 });
        assert_eq!(d.offset(Position { line: 0, character: 99 }), 7);
        assert_eq!(d.offset(Position { line: 9, character: 0 }), d.text.len());
    }

    #[test]
    fn xml_whose_root_is_not_a_behavior_is_not_ours() {
        let is = |text: &str| Document::new("a.xml", 0, text.into(), None).is_behavior();
        assert!(is("<?xml version=\"1.0\"?>\n<!-- a kick -->\n<!DOCTYPE behavior>\n<behavior type=\"slot\"/>"));
        assert!(is("j1 30 2\n") && !is("<behaviour>"));
        assert!(!is("<project><modelVersion/></project>") && !is("<behaviors/>"));
        // Broken XML is still checked, and so said.
        assert!(is("<!-- unclosed"));
    }
}
