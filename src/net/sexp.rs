//! A zero-copy S-expression scanner over one message's bytes: [`Scanner::next_token`] yields `(`,
//! `)` and atoms that borrow the input. It allocates nothing, keeps its open-parenthesis stack in
//! a fixed array ([`MAX_DEPTH`]), and never panics.
//!
//! What it accepts, from the protocol docs and the recordings in tests/data/recordings:
//! - Several top-level expressions back to back, with or without separators: rcssservermj
//!   concatenates its parts with none (rcssservermj.md §4), SimSpark likewise.
//! - Sub-expressions with or without a space between them: `(HJ (n q_llj4)(ax 25.03)(vx -0.59))`
//!   (rcssservermj) and `(HJ (n hj1) (ax 17.19))` (SimSpark).
//! - Any ASCII whitespace (space, tab, CR, LF) between tokens. The servers emit only spaces;
//!   rcssservermj's own parser treats tabs and newlines as part of a token (§2), which matters for
//!   what the agent writes (`action` writes only spaces), not for what it reads.
//! - Atoms are runs of any other bytes except control bytes: numbers (`73.4`, `-0.0`, `0.00`,
//!   `154`), names (`torso_gyro`, `BeforeKickOff`), base64 payloads (`aGkgQQ==`), and bytes
//!   ≥ 0x80 (a UTF-8 team name).
//!
//! What it refuses, with the byte offset: a `)` with no open list, a list still open at the end
//! of the message (a truncated frame; rcssservermj's parser tolerates that in what it reads, the
//! agent does not), nesting deeper than [`MAX_DEPTH`], and control bytes (NUL, DEL, …).

/// The deepest nesting accepted. Perceptions nest at most 4 deep (`(See (P (head (pol …))))`).
pub const MAX_DEPTH: usize = 32;

/// One token. Atoms borrow the scanned message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Token<'a> {
    Open,
    Close,
    Atom(&'a [u8]),
    /// The end of the message (every list closed).
    End,
}

/// A malformed message: what and at which byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {}", .kind.message())]
pub struct SexpError {
    /// Byte offset into the message.
    pub offset: usize,
    pub kind: SexpErrorKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SexpErrorKind {
    /// A `)` that closes nothing.
    UnexpectedClose,
    /// The message ends inside the list opened at `offset`.
    Unclosed,
    /// Nesting deeper than [`MAX_DEPTH`].
    TooDeep,
    /// A control byte (below 0x20 other than tab, LF, CR; or 0x7F).
    ControlByte(u8),
}

impl SexpErrorKind {
    /// What is wrong, as the error's message says it after the byte.
    pub(crate) fn message(self) -> String {
        match self {
            SexpErrorKind::UnexpectedClose => "`)` closes no list".to_string(),
            SexpErrorKind::Unclosed => "this `(` is never closed (truncated message?)".to_string(),
            SexpErrorKind::TooDeep => format!("lists nest deeper than {MAX_DEPTH}"),
            SexpErrorKind::ControlByte(b) => format!("control byte 0x{b:02x}"),
        }
    }
}

const WS: u8 = 1;
const OPEN: u8 = 2;
const CLOSE: u8 = 3;
const CTRL: u8 = 4;
// 0: an atom byte.

static CLASS: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 0x20 {
        t[i] = CTRL;
        i += 1;
    }
    t[0x7f] = CTRL;
    t[b' ' as usize] = WS;
    t[b'\t' as usize] = WS;
    t[b'\n' as usize] = WS;
    t[b'\r' as usize] = WS;
    t[b'(' as usize] = OPEN;
    t[b')' as usize] = CLOSE;
    t
};

const ONES: u64 = 0x0101_0101_0101_0101;
const HIGHS: u64 = 0x8080_8080_8080_8080;

/// Whether any byte of `v` is zero (exact).
#[inline(always)]
fn zero_byte_in(v: u64) -> bool {
    v.wrapping_sub(ONES) & !v & HIGHS != 0
}

/// Whether any byte of the word `x` may be `(`, `)`, below 0x20 or 0x7F: never false when one
/// is (the caller then looks at each byte).
#[inline(always)]
fn special_in(x: u64) -> bool {
    // `(` and `)` are 0x28 and 0x29: equal to 0x28 once the low bit is cleared.
    let parens = zero_byte_in((x ^ (0x28 * ONES)) & (0xfe * ONES));
    let del = zero_byte_in(x ^ (0x7f * ONES));
    // A byte below 0x20 borrows in `x − 0x20…`; bytes ≥ 0x80 are excluded by `!x`.
    let control = x.wrapping_sub(0x20 * ONES) & !x & HIGHS != 0;
    parens | del | control
}

/// Whether `b` may be part of an atom.
pub(crate) fn is_atom_byte(b: u8) -> bool {
    CLASS[b as usize] == 0
}

/// A cursor over one message.
#[derive(Clone, Debug)]
pub struct Scanner<'a> {
    src: &'a [u8],
    pos: usize,
    depth: usize,
    /// Offset of each open `(`, for `Unclosed` errors.
    opened: [u32; MAX_DEPTH],
    /// Offset where the last token started.
    last: usize,
}

impl<'a> Scanner<'a> {
    pub fn new(src: &'a [u8]) -> Scanner<'a> {
        Scanner { src, pos: 0, depth: 0, opened: [0; MAX_DEPTH], last: 0 }
    }

    /// How many lists are open.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The offset where the last token returned by [`Scanner::next_token`] started.
    pub fn last_offset(&self) -> usize {
        self.last
    }

    /// The offset of the next unread byte.
    pub fn offset(&self) -> usize {
        self.pos
    }

    fn err(&self, offset: usize, kind: SexpErrorKind) -> SexpError {
        SexpError { offset, kind }
    }

    fn unclosed(&self) -> SexpError {
        let open = self.opened[self.depth.saturating_sub(1).min(MAX_DEPTH - 1)] as usize;
        self.err(open, SexpErrorKind::Unclosed)
    }

    /// The next token. After an error the scanner should not be used further.
    #[inline]
    pub fn next_token(&mut self) -> Result<Token<'a>, SexpError> {
        let src = self.src;
        let mut pos = self.pos;
        while pos < src.len() {
            let b = src[pos];
            match CLASS[b as usize] {
                WS => pos += 1,
                OPEN => {
                    self.last = pos;
                    if self.depth == MAX_DEPTH {
                        self.pos = pos;
                        return Err(self.err(pos, SexpErrorKind::TooDeep));
                    }
                    // Offsets beyond u32 only occur in messages far over any frame limit; they
                    // saturate, which only blurs an error offset.
                    self.opened[self.depth] = u32::try_from(pos).unwrap_or(u32::MAX);
                    self.depth += 1;
                    self.pos = pos + 1;
                    return Ok(Token::Open);
                }
                CLOSE => {
                    self.last = pos;
                    self.pos = pos;
                    if self.depth == 0 {
                        return Err(self.err(pos, SexpErrorKind::UnexpectedClose));
                    }
                    self.depth -= 1;
                    self.pos = pos + 1;
                    return Ok(Token::Close);
                }
                CTRL => {
                    self.pos = pos;
                    return Err(self.err(pos, SexpErrorKind::ControlByte(b)));
                }
                _ => {
                    let start = pos;
                    pos += 1;
                    while pos < src.len() && CLASS[src[pos] as usize] == 0 {
                        pos += 1;
                    }
                    self.last = start;
                    self.pos = pos;
                    return Ok(Token::Atom(&src[start..pos]));
                }
            }
        }
        self.pos = pos;
        self.last = pos;
        if self.depth > 0 {
            return Err(self.unclosed());
        }
        Ok(Token::End)
    }

    /// Skips to just after the `)` that closes the innermost open list. Looks only at
    /// parentheses and control bytes, so it is the fast path for parts nobody reads (`See`).
    pub fn skip_list(&mut self) -> Result<(), SexpError> {
        if self.depth == 0 {
            return Ok(());
        }
        let target = self.depth - 1;
        let src = self.src;
        let mut pos = self.pos;
        // Bytes before `plain` hold no parenthesis or control byte (checked eight at a time).
        let mut plain = pos;
        while pos < src.len() {
            if pos >= plain {
                if let Some(word) = src.get(pos..pos + 8) {
                    let x = u64::from_le_bytes([word[0], word[1], word[2], word[3], word[4], word[5], word[6], word[7]]);
                    if !special_in(x) {
                        pos += 8;
                        plain = pos;
                        continue;
                    }
                    // Look at these eight one by one before testing a word again.
                    plain = pos + 8;
                }
            }
            let b = src[pos];
            match CLASS[b as usize] {
                OPEN => {
                    if self.depth == MAX_DEPTH {
                        self.pos = pos;
                        return Err(self.err(pos, SexpErrorKind::TooDeep));
                    }
                    self.opened[self.depth] = u32::try_from(pos).unwrap_or(u32::MAX);
                    self.depth += 1;
                }
                CLOSE => {
                    self.depth -= 1;
                    if self.depth == target {
                        self.pos = pos + 1;
                        self.last = pos;
                        return Ok(());
                    }
                }
                CTRL => {
                    self.pos = pos;
                    return Err(self.err(pos, SexpErrorKind::ControlByte(b)));
                }
                _ => {}
            }
            pos += 1;
        }
        self.pos = pos;
        Err(self.unclosed())
    }
}

/// The end of the list whose `(` is at `open` (just after its `)`), if it is well-formed: every
/// list closed, nesting within [`MAX_DEPTH`], no control byte. `None` otherwise (a [`Scanner`]
/// over the same bytes says what is wrong and where). Looks only at parentheses and control
/// bytes, eight bytes at a time.
pub(crate) fn list_end(src: &[u8], open: usize) -> Option<usize> {
    if src.get(open) != Some(&b'(') {
        return None;
    }
    let mut s = Scanner::new(src);
    s.pos = open + 1;
    s.depth = 1;
    s.skip_list().ok()?;
    Some(s.pos)
}

const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];

/// The eight bytes of `src` from `at`, little-endian (first byte lowest); bytes past the end read
/// as 0 (a control byte, which no token holds).
#[inline(always)]
pub(crate) fn word_at(src: &[u8], at: usize) -> u64 {
    match src.get(at..at.wrapping_add(8)) {
        Some(b) => <[u8; 8]>::try_from(b).map_or(0, u64::from_le_bytes),
        None => word_at_end(src, at),
    }
}

#[cold]
fn word_at_end(src: &[u8], at: usize) -> u64 {
    let rest = src.get(at..).unwrap_or(&[]);
    let mut b = [0u8; 8];
    for (d, &s) in b.iter_mut().zip(rest) {
        *d = s;
    }
    u64::from_le_bytes(b)
}

/// The high bit of each byte of `w` that is below 0x80 and, in 7 bits, at least `lo` (exact per
/// byte: no carry crosses a byte).
#[inline(always)]
fn at_least(w: u64, lo: u8) -> u64 {
    ((w & (0x7f * ONES)) + u64::from(0x80 - lo) * ONES) & !w & HIGHS
}

/// The high bit of each byte of `w` equal to `b` (< 0x80; exact per byte).
#[inline(always)]
fn equal(w: u64, b: u8) -> u64 {
    let t = w ^ (u64::from(b) * ONES);
    !(((t & (0x7f * ONES)) + 0x7f * ONES) | t) & HIGHS
}

/// The high bit of each byte of `w` that cannot be inside an atom: ASCII whitespace or another
/// control byte, a space, `(`, `)` or DEL (exact per byte, the same set as [`CLASS`] ≠ 0).
#[inline(always)]
pub(crate) fn non_atom_bytes(w: u64) -> u64 {
    let low = !at_least(w, 0x21) & !w & HIGHS;
    low | equal(w, b'(') | equal(w, b')') | equal(w, 0x7f)
}

/// The high bit of the first byte of `w` equal to `b` (exact); bits above it may be set too.
#[inline(always)]
pub(crate) fn first_equal(w: u64, b: u8) -> u64 {
    let v = w ^ (u64::from(b) * ONES);
    v.wrapping_sub(ONES) & !v & HIGHS
}

/// A plain decimal `[-]ddd[.ddd]` at the start of the word `w` (bytes from the lowest), ended by
/// the byte `end` within the word (so at most 7 bytes of sign, digits and point): its value
/// (exactly `str::parse`'s) and length. `None` for anything else; the caller then reads the atom
/// the general way.
///
/// Branch-free but for the checks: the digits, the point and the end are found with a few
/// operations on the word, and the digits are combined pairwise in three multiplies.
#[inline(always)]
pub(crate) fn short_decimal(w: u64, end: u8) -> Option<(f64, usize)> {
    // The end first: it is all that the next token waits for.
    let len = first_equal(w, end).trailing_zeros() / 8;
    let neg = u32::from(w as u8 == b'-');
    let n = len.wrapping_sub(neg);
    if len >= 8 || n == 0 {
        return None;
    }
    // The body after the sign: digits become 0..=9, every other byte is ≥ 10 and gets its high
    // bit set in `other`, which must be one point at most.
    let x = (w >> (8 * neg)) ^ (0x30 * ONES);
    let other = (((x & (0x7f * ONES)) + 0x76 * ONES) | x) & HIGHS & below(n);
    let point = u32::from(other != 0);
    // Digits before the point (all of them without one).
    let a = (other | 0x80 << (8 * n)).trailing_zeros() / 8;
    let count = n - point;
    if other & other.wrapping_sub(1) != 0 || (point != 0 && (x >> (8 * a)) as u8 != b'.' ^ 0x30) || count == 0 {
        return None;
    }
    // The digit values with the point squeezed out, most significant first, moved to the top
    // bytes (leading zeros below, the bytes after the number shifted out), combined pairwise.
    let below_point = (1u64 << (8 * a)) - 1;
    let digits = (x & below_point) | ((x >> 8) & !below_point);
    let mut v = digits << (8 * (8 - count));
    v = v.wrapping_mul(10 * 256 + 1) >> 8;
    v = (v & 0x00ff_00ff_00ff_00ff).wrapping_mul(100 * 65_536 + 1) >> 16;
    v = (v & 0x0000_ffff_0000_ffff).wrapping_mul(10_000 * (1 << 32) + 1) >> 32;
    // At most 7 decimals (the mask only spares a bounds check).
    let x = v as f64 / POW10[(count - a) as usize & 15];
    // The sign as a bit, not a branch: half the servers' numbers are negative, at random.
    Some((f64::from_bits(x.to_bits() | u64::from(neg) << 63), len as usize))
}

/// The low `n` bytes (0..=8) set.
#[inline(always)]
pub(crate) fn below(n: u32) -> u64 {
    if n == 0 {
        0
    } else {
        u64::MAX >> (64 - 8 * n.min(8))
    }
}

/// An atom of at most 7 bytes as one integer (bytes from the lowest, the length in the top byte),
/// `u64::MAX` for longer ones: equal keys are equal atoms.
pub(crate) const fn atom_key(atom: &[u8]) -> u64 {
    if atom.len() > 7 {
        return u64::MAX;
    }
    let mut k = (atom.len() as u64) << 56;
    let mut i = 0;
    while i < atom.len() {
        k |= (atom[i] as u64) << (8 * i);
        i += 1;
    }
    k
}

/// The atom of `len` bytes (1..=8) at the start of the word `w`, as [`atom_key`].
#[inline(always)]
pub(crate) fn key_of_word(w: u64, len: u32) -> u64 {
    if len > 7 {
        return u64::MAX;
    }
    (w & ((1u64 << (8 * len)) - 1)) | u64::from(len) << 56
}

/// Reads a decimal number atom (`73.4`, `-0.0`, `154`, `1e-3`): `None` if it is not one or is not
/// finite (`nan`, `inf`, `1e999`). Gives exactly the value of `str::parse::<f64>`: the common form
/// (at most 19 digits, no exponent) is computed as one correctly rounded division of two exactly
/// representable numbers when the digits fit in 53 bits and the decimals in 22 (the fast path
/// every server number takes); anything else goes to `str::parse`.
#[inline]
pub fn number(atom: &[u8]) -> Option<f64> {
    let (neg, digits) = match atom.first() {
        Some(b'-') => (true, &atom[1..]),
        Some(b'+') => (false, &atom[1..]),
        _ => (false, atom),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0u32;
    let mut decimals = 0usize;
    let mut dot = false;
    for &b in digits {
        if b.is_ascii_digit() {
            if count == 19 {
                return number_slow(atom);
            }
            mantissa = mantissa * 10 + u64::from(b - b'0');
            count += 1;
            decimals += usize::from(dot);
        } else if b == b'.' && !dot {
            dot = true;
        } else {
            return number_slow(atom);
        }
    }
    if count == 0 {
        return None;
    }
    if mantissa > 1 << 53 || decimals >= POW10.len() {
        return number_slow(atom);
    }
    let v = mantissa as f64 / POW10[decimals];
    Some(if neg { -v } else { v })
}

#[cold]
fn number_slow(atom: &[u8]) -> Option<f64> {
    // `str::parse` also reads `inf`, `NaN` and `infinity`: only digits, signs, dots and
    // exponents may reach it.
    if !atom.iter().all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E')) {
        return None;
    }
    let v: f64 = std::str::from_utf8(atom).ok()?.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Reads a non-negative integer atom (`0`, `154`; also an integral decimal like `3.0`), up to
/// `u32::MAX`.
pub fn integer(atom: &[u8]) -> Option<u32> {
    if !atom.is_empty() && atom.len() <= 9 && atom.iter().all(u8::is_ascii_digit) {
        return Some(atom.iter().fold(0u32, |n, &b| n * 10 + u32::from(b - b'0')));
    }
    let v = number(atom)?;
    (v >= 0.0 && v <= f64::from(u32::MAX) && v.fract() == 0.0).then_some(v as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    fn tokens(src: &[u8]) -> Result<Vec<String>, SexpError> {
        let mut s = Scanner::new(src);
        let mut out = Vec::new();
        loop {
            match s.next_token()? {
                Token::Open => out.push("(".to_string()),
                Token::Close => out.push(")".to_string()),
                Token::Atom(a) => out.push(String::from_utf8_lossy(a).into_owned()),
                Token::End => return Ok(out),
            }
        }
    }

    #[test]
    fn both_servers_spacing_gives_the_same_tokens() {
        let mj = tokens(b"(HJ (n q_llj4)(ax 25.03)(vx -0.59))(time (now 1))").unwrap();
        let ss = tokens(b"(HJ  (n q_llj4) (ax 25.03)\t(vx -0.59) ) (time (now 1))").unwrap();
        assert_eq!(mj, ss);
        assert_eq!(mj[..6], ["(", "HJ", "(", "n", "q_llj4", ")"]);
    }

    #[test]
    fn atoms_keep_base64_signs_and_utf8() {
        let t = tokens("(MIC hear (89 aGkgQQ==)) (GS (tl Équipe) (x -0.0))".as_bytes()).unwrap();
        assert!(t.contains(&"aGkgQQ==".to_string()));
        assert!(t.contains(&"Équipe".to_string()));
        assert!(t.contains(&"-0.0".to_string()));
    }

    #[test]
    fn errors_say_what_and_where() {
        let e = tokens(b"(a (b c)").unwrap_err();
        assert_eq!(e, SexpError { offset: 0, kind: SexpErrorKind::Unclosed });
        let e = tokens(b"(a) b)").unwrap_err();
        assert_eq!(e, SexpError { offset: 5, kind: SexpErrorKind::UnexpectedClose });
        let e = tokens(b"(a\x00)").unwrap_err();
        assert_eq!(e, SexpError { offset: 2, kind: SexpErrorKind::ControlByte(0) });
        assert_eq!(e.to_string(), "byte 2: control byte 0x00");
        let deep = [b'('; MAX_DEPTH + 1];
        let e = tokens(&deep).unwrap_err();
        assert_eq!(e, SexpError { offset: MAX_DEPTH, kind: SexpErrorKind::TooDeep });
        let ok = [&[b'('; MAX_DEPTH][..], &[b')'; MAX_DEPTH][..]].concat();
        assert_eq!(tokens(&ok).unwrap().len(), 2 * MAX_DEPTH);
    }

    #[test]
    fn skip_list_resumes_after_the_matching_close() {
        let src = b"(See (B (pol 1 2 3)) (L (pol 1 2 3) (pol 4 5 6)))(time (now 2))";
        let mut s = Scanner::new(src);
        assert_eq!(s.next_token().unwrap(), Token::Open);
        assert_eq!(s.next_token().unwrap(), Token::Atom(b"See"));
        s.skip_list().unwrap();
        assert_eq!(s.depth(), 0);
        assert_eq!(s.next_token().unwrap(), Token::Open);
        assert_eq!(s.next_token().unwrap(), Token::Atom(b"time"));
        let mut s = Scanner::new(b"(See (B (pol 1 2 3)");
        s.next_token().unwrap();
        s.next_token().unwrap();
        assert_eq!(s.skip_list().unwrap_err(), SexpError { offset: 5, kind: SexpErrorKind::Unclosed });
        let mut s = Scanner::new(b"(See (B\x01))");
        s.next_token().unwrap();
        assert_eq!(s.skip_list().unwrap_err().kind, SexpErrorKind::ControlByte(1));
    }

    #[test]
    fn every_byte_string_of_a_small_alphabet_scans_without_panicking() {
        // All strings up to length 6 over an alphabet with every token class.
        let alphabet = [b'(', b')', b' ', b'a', 0u8, b'\n'];
        let mut buf = Vec::new();
        for len in 0..=6u32 {
            for mut n in 0..alphabet.len().pow(len) {
                buf.clear();
                for _ in 0..len {
                    buf.push(alphabet[n % alphabet.len()]);
                    n /= alphabet.len();
                }
                let balanced = {
                    let mut d = 0i32;
                    buf.iter().all(|&b| {
                        d += i32::from(b == b'(') - i32::from(b == b')');
                        d >= 0
                    }) && d == 0
                };
                let ok = tokens(&buf).is_ok();
                assert_eq!(ok, balanced && !buf.contains(&0), "{buf:?}");
            }
        }
    }

    #[test]
    fn numbers_match_the_standard_parser_exactly() {
        let cases = [
            "0",
            "0.0",
            "-0.0",
            "73.4",
            "817.15",
            "-11.500",
            "0.999",
            "-0.015",
            "154",
            "9.8",
            "29.42",
            "106.87",
            "1900.29",
            "0.1927",
            "-0.3854",
            "12345678901234567",
            "123456789012345678901",
            "0.0000000000000000000000001",
            "1e-3",
            "2.5E+2",
            ".5",
            "5.",
            "+7",
            "-90",
            "9007199254740993",
        ];
        for c in cases {
            let want: f64 = c.parse().unwrap();
            let got = number(c.as_bytes()).unwrap_or_else(|| panic!("{c} refused"));
            assert_eq!(got.to_bits(), want.to_bits(), "{c}");
        }
        // Every value with 2 or 3 decimals that the servers print in a range that covers them.
        for i in -200_000i64..200_000 {
            for text in [format!("{}.{:02}", i / 100, (i % 100).abs()), format!("{:.3}", i as f64 / 997.0)] {
                let text = if i < 0 && i > -100 && !text.starts_with('-') { format!("-{text}") } else { text };
                assert_eq!(number(text.as_bytes()).map(f64::to_bits), Some(text.parse::<f64>().unwrap().to_bits()), "{text}");
            }
        }
        for bad in ["", "-", ".", "nan", "NaN", "inf", "-inf", "infinity", "1e999", "-1e400", "1.2.3", "1-2", "0x10", "1,5", "--1", "e5", "1e"] {
            assert_eq!(number(bad.as_bytes()), None, "{bad}");
        }
        assert_eq!(integer(b"154"), Some(154));
        assert_eq!(integer(b"3.0"), Some(3));
        assert_eq!(integer(b"4294967295"), Some(u32::MAX));
        for bad in ["-1", "1.5", "4294967296", "x", ""] {
            assert_eq!(integer(bad.as_bytes()), None, "{bad}");
        }
    }

    #[test]
    fn the_word_at_a_time_decimal_reader_matches_the_standard_parser() {
        let mut texts: Vec<String> = ["0", "-0", "0.0", "-0.0", ".5", "5.", "-.5", "12345678", "1234567.8", "-1.2345678", "0.0000001", "99999999"]
            .iter()
            .map(|t| t.to_string())
            .collect();
        for i in -200_000i64..200_000 {
            texts.push(format!("{}.{:02}", i / 100, (i % 100).abs()));
            texts.push(format!("{:.3}", i as f64 / 997.0));
            texts.push(format!("{:.1}", i as f64 / 7.0));
            texts.push(i.to_string());
        }
        for t in &texts {
            for end in [" 1.0)", ")))))))))", ")(vx 1)"] {
                let src = format!("{t}{end}");
                let want: f64 = t.parse().unwrap();
                let (w, term) = (word_at(src.as_bytes(), 0), end.as_bytes()[0]);
                // Ended by anything but the expected byte: not the number.
                assert_eq!(short_decimal(w, if term == b' ' { b')' } else { b' ' }), None, "{src}");
                match short_decimal(w, term) {
                    Some((v, len)) => {
                        assert_eq!(v.to_bits(), want.to_bits(), "{src}");
                        assert_eq!(len, t.len(), "{src}");
                    }
                    // Only when the number and its end do not fit in one word.
                    None => assert!(t.len() > 7, "{src} refused"),
                }
            }
        }
        // Not plain decimals, or not ended by a space or `)`: left to the general reading.
        for bad in
            ["-)        ", ".)        ", "1.2.3)    ", "1e5)      ", "--1)      ", "+1)       ", "1(        ", "12\t)      ", "1a)       ", "123456789)", "1.5"]
        {
            for end in [b' ', b')'] {
                assert_eq!(short_decimal(word_at(bad.as_bytes(), 0), end), None, "{bad}");
            }
        }
        // Every byte after a digit and before the end.
        for b in 0..=255u8 {
            let w = u64::from_le_bytes([b'7', b, b'1', b')', b' ', b' ', b' ', b' ']);
            let want = match b {
                b'0'..=b'9' => Some((f64::from(u32::from(b - b'0') * 10 + 701), 3)),
                b'.' => Some((7.1, 3)),
                b')' => Some((7.0, 1)),
                _ => None,
            };
            assert_eq!(short_decimal(w, b')'), want, "{b:#x}");
            assert_eq!(short_decimal(w, b' '), (b == b' ').then_some((7.0, 1)), "{b:#x}");
        }
    }

    #[test]
    fn list_end_finds_the_close_of_well_formed_lists_only() {
        let src = b"(See (B (pol 1 2 3)) (L (pol 1 2 3)))(time (now 2))";
        assert_eq!(list_end(src, 0), Some(37));
        assert_eq!(list_end(src, 37), Some(src.len()));
        assert_eq!(list_end(src, 5), Some(20));
        for bad in [&b"(See (B"[..], b"(See\x01)", b"See)", b""] {
            assert_eq!(list_end(bad, 0), None, "{bad:?}");
        }
        let deep = [&[b'('; MAX_DEPTH + 1][..], &[b')'; MAX_DEPTH + 1][..]].concat();
        assert_eq!(list_end(&deep, 0), None);
        assert_eq!(list_end(&deep, 1), Some(2 * MAX_DEPTH + 1));
    }

    #[test]
    fn the_word_test_never_misses_a_special_byte() {
        let special = |b: u8| b < 0x20 || b == 0x7f || b == b'(' || b == b')';
        // Every byte value at every position, among fillers that are not special.
        for filler in [b' ', b'a', 0x80, 0xff, b'9'] {
            for b in 0..=255u8 {
                for at in 0..8 {
                    let mut w = [filler; 8];
                    w[at] = b;
                    let x = u64::from_le_bytes(w);
                    if special(b) {
                        assert!(special_in(x), "{b:#x} at {at} among {filler:#x}");
                    }
                    if !special(b) {
                        assert!(!special_in(x), "{b:#x} at {at} among {filler:#x} flagged");
                    }
                }
            }
        }
    }

    #[test]
    fn skipping_a_list_agrees_with_scanning_it() {
        let alphabet = [b'(', b')', b' ', b'a', b'1', 0u8, b'\n', 0x7f, 0xc3];
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for _ in 0..20_000 {
            let x = rng.next();
            let len = (x % 48) as usize;
            let mut src = b"(s ".to_vec();
            let mut y = x;
            for _ in 0..len {
                y = y.rotate_left(7) ^ 0x9e37_79b9_7f4a_7c15;
                // Mostly atom bytes, so that whole words without specials occur.
                let b = if y % 3 == 0 { alphabet[(y >> 8) as usize % alphabet.len()] } else { b'a' };
                src.push(b);
            }
            let mut s = Scanner::new(&src);
            let skipped = (|| {
                s.next_token()?;
                s.next_token()?;
                s.skip_list()?;
                while s.next_token()? != Token::End {}
                Ok::<(), SexpError>(())
            })();
            assert_eq!(skipped.is_ok(), tokens(&src).is_ok(), "{src:?}");
        }
    }
}
