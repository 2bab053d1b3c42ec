//! Byte spans into a source file, and text cut out of a file that remembers where it came from.

use std::ops::Range;

/// A half-open byte range `[start, end)` into one source file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        debug_assert!(start <= end, "span {start}..{end} is reversed");
        Span { start, end }
    }

    /// An empty span at `at`, for "expected something here".
    pub fn point(at: usize) -> Span {
        Span { start: at, end: at }
    }

    pub fn len(self) -> usize {
        self.end - self.start
    }

    pub fn is_empty(self) -> bool {
        self.start == self.end
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span { start: self.start.min(other.start), end: self.end.max(other.end) }
    }

    pub fn range(self) -> Range<usize> {
        self.start..self.end
    }
}

impl From<Range<usize>> for Span {
    fn from(r: Range<usize>) -> Span {
        Span::new(r.start, r.end)
    }
}

impl From<Span> for miette::SourceSpan {
    fn from(s: Span) -> miette::SourceSpan {
        (s.start, s.len()).into()
    }
}

/// Text taken from a file, possibly rewritten (XML entities expanded), that maps every byte of
/// `text` back to a span of the file. Expression spans computed on `text` are mapped through
/// [`MappedText::span`] so that diagnostics point into the original file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MappedText {
    pub text: String,
    segments: Vec<Segment>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    /// Offset of this segment in `text`.
    text_start: usize,
    /// Where it came from in the file.
    file: Span,
    /// Copied byte for byte (offsets inside map 1:1), or a replacement (an entity expansion,
    /// whose bytes all map to the whole reference).
    verbatim: bool,
}

impl MappedText {
    /// `text` copied unchanged from the file at `file_offset`.
    pub fn verbatim(text: &str, file_offset: usize) -> MappedText {
        let mut m = MappedText::default();
        m.push_verbatim(text, file_offset);
        m
    }

    /// Appends `s`, copied unchanged from the file at `file_offset`.
    pub fn push_verbatim(&mut self, s: &str, file_offset: usize) {
        // An empty first piece is kept, so that empty text still knows where it was.
        if s.is_empty() && !self.segments.is_empty() {
            return;
        }
        self.push_segment(Segment { text_start: self.text.len(), file: Span::new(file_offset, file_offset + s.len()), verbatim: true });
        self.text.push_str(s);
    }

    /// Appends `s`, which replaces the file bytes `file` (for example `&LKnee;` expanded to ` 8`).
    pub fn push_replacement(&mut self, s: &str, file: Span) {
        if s.is_empty() {
            return;
        }
        self.push_segment(Segment { text_start: self.text.len(), file, verbatim: false });
        self.text.push_str(s);
    }

    /// Appends a segment; a previous empty one (kept only to remember a position) gives way.
    fn push_segment(&mut self, seg: Segment) {
        if self.segments.last().is_some_and(|last| last.text_start == self.text.len()) {
            self.segments.pop();
        }
        self.segments.push(seg);
    }

    /// The file span of the bytes `r` of `text`.
    pub fn span(&self, r: Range<usize>) -> Span {
        let start = self.file_offset(r.start, false);
        let end = self.file_offset(r.end, true).max(start);
        Span::new(start, end)
    }

    /// The file span covered by the whole text (empty text: an empty span where it was).
    pub fn whole(&self) -> Span {
        self.span(0..self.text.len())
    }

    fn file_offset(&self, at: usize, is_end: bool) -> usize {
        if self.segments.is_empty() {
            return 0;
        }
        // The segment holding byte `at` (for an end offset, the byte just before it).
        let probe = if is_end && at > 0 { at - 1 } else { at };
        let i = match self.segments.binary_search_by(|s| s.text_start.cmp(&probe)) {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => i - 1,
        };
        let seg = self.segments[i];
        if seg.verbatim {
            (seg.file.start + (at - seg.text_start)).min(seg.file.end).max(seg.file.start)
        } else if is_end {
            seg.file.end
        } else {
            seg.file.start
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verbatim_offsets_map_one_to_one() {
        let m = MappedText::verbatim("30 + |gyro.x|", 100);
        assert_eq!(m.span(5..13), Span::new(105, 113));
        assert_eq!(m.whole(), Span::new(100, 113));
    }

    #[test]
    fn empty_text_still_points_where_it_was() {
        assert_eq!(MappedText::verbatim("", 42).whole(), Span::point(42));
        let mut m = MappedText::verbatim("", 42);
        m.push_verbatim("ab", 42);
        assert_eq!(m.span(1..2), Span::new(43, 44));
    }

    #[test]
    fn a_range_inside_an_entity_expansion_maps_to_the_whole_reference() {
        let mut m = MappedText::default();
        m.push_verbatim("1+", 10);
        m.push_replacement(" 8", Span::new(12, 19));
        m.push_verbatim("*2", 19);
        assert_eq!(m.text, "1+ 8*2");
        assert_eq!(m.span(3..4), Span::new(12, 19));
        assert_eq!(m.span(0..2), Span::new(10, 12));
        assert_eq!(m.span(4..6), Span::new(19, 21));
        assert_eq!(m.span(0..6), Span::new(10, 21));
    }
}
