//! Length-prefixed frames, the transport of both servers (simspark.md §2, rcssservermj.md §2): a
//! 4-byte big-endian unsigned payload length, then the payload. No terminator.
//!
//! [`FrameReader`] keeps one buffer for the payload and grows it to the largest frame seen, so a
//! warm reader allocates nothing. Reads are resumable: a short read is completed by the next
//! `read`, and an `Interrupted` error is retried; a `WouldBlock` or `TimedOut` error (a socket
//! with a read timeout) is returned as [`FrameError::Io`] with the bytes read so far kept, so the
//! next [`FrameReader::read_frame`] continues the same frame.
//!
//! [`FrameWriter`] never sends a zero-length frame: rcssservermj reads one as "fill the whole
//! receive buffer" and loses the stream (rcssservermj.md §7).

use std::io::{self, ErrorKind, Read, Write};

/// A frame size limit that no perception of either server comes near (the largest seen in the
/// recordings is under 2 KiB; a full SimSpark vision message with 22 players is about 10 KiB).
pub const DEFAULT_MAX_FRAME: usize = 1 << 20;

/// Why a frame could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The underlying reader or writer failed. After `WouldBlock` / `TimedOut` / `Interrupted` the
    /// reader can be called again and resumes the frame; other errors end the stream.
    #[error("socket error: {0}")]
    Io(#[from] io::Error),
    /// The peer closed the connection between two frames.
    #[error("the server closed the connection")]
    Closed,
    /// The peer closed the connection inside a frame: `got` of `expected` bytes of the length
    /// prefix (when `in_header`) or of the payload arrived.
    #[error("the connection closed inside a frame{} ({got} of {expected} bytes)", if *.in_header { "'s length prefix" } else { "" })]
    Truncated { in_header: bool, got: usize, expected: usize },
    /// The length prefix announces more than the reader's limit. The stream cannot be resynced:
    /// the reader refuses every later call with the same error.
    #[error("a frame announces {len} bytes, more than the limit of {max} bytes")]
    TooLarge { len: usize, max: usize },
    /// A frame with no payload: refused when read (the stream stays in sync, the next frame can
    /// be read) and never written.
    #[error("a zero-length frame")]
    Empty,
}

impl FrameError {
    /// True if the stream is unusable after this error (the connection should be closed).
    pub fn is_fatal(&self) -> bool {
        match self {
            FrameError::Io(e) => !is_retry(e.kind()),
            FrameError::Empty => false,
            FrameError::Closed | FrameError::Truncated { .. } | FrameError::TooLarge { .. } => true,
        }
    }
}

fn is_retry(kind: ErrorKind) -> bool {
    matches!(kind, ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted)
}

/// Reads length-prefixed frames from `R` into one reused buffer.
#[derive(Debug)]
pub struct FrameReader<R> {
    inner: R,
    max: usize,
    header: [u8; 4],
    /// Bytes of `header` read so far (0..=4).
    header_got: usize,
    /// Payload length once the header is complete.
    len: usize,
    /// Bytes of the payload read so far.
    got: usize,
    buf: Vec<u8>,
    /// Set after `TooLarge`: the stream position is lost.
    poisoned: Option<usize>,
}

impl<R: Read> FrameReader<R> {
    /// A reader refusing frames longer than `max` bytes (see [`DEFAULT_MAX_FRAME`]).
    pub fn new(inner: R, max: usize) -> FrameReader<R> {
        FrameReader { inner, max, header: [0; 4], header_got: 0, len: 0, got: 0, buf: Vec::new(), poisoned: None }
    }

    /// Reads the next frame and returns its payload, valid until the next call. Blocks (or
    /// returns a retryable [`FrameError::Io`]) until the whole frame has arrived.
    pub fn read_frame(&mut self) -> Result<&[u8], FrameError> {
        if let Some(len) = self.poisoned {
            return Err(FrameError::TooLarge { len, max: self.max });
        }
        while self.header_got < 4 {
            match self.inner.read(&mut self.header[self.header_got..]) {
                Ok(0) if self.header_got == 0 => return Err(FrameError::Closed),
                Ok(0) => return Err(FrameError::Truncated { in_header: true, got: self.header_got, expected: 4 }),
                Ok(n) => {
                    self.header_got += n;
                    if self.header_got == 4 {
                        let len = u32::from_be_bytes(self.header) as usize;
                        if len > self.max {
                            self.poisoned = Some(len);
                            return Err(FrameError::TooLarge { len, max: self.max });
                        }
                        if len == 0 {
                            self.header_got = 0;
                            return Err(FrameError::Empty);
                        }
                        self.len = len;
                        self.got = 0;
                        if self.buf.len() < len {
                            self.buf.resize(len, 0);
                        }
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(FrameError::Io(e)),
            }
        }
        while self.got < self.len {
            match self.inner.read(&mut self.buf[self.got..self.len]) {
                Ok(0) => {
                    let (got, expected) = (self.got, self.len);
                    self.header_got = 0;
                    return Err(FrameError::Truncated { in_header: false, got, expected });
                }
                Ok(n) => self.got += n,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(FrameError::Io(e)),
            }
        }
        self.header_got = 0;
        Ok(&self.buf[..self.len])
    }

    /// The frame size limit in bytes.
    pub fn max(&self) -> usize {
        self.max
    }

    pub fn get_ref(&self) -> &R {
        &self.inner
    }

    pub fn get_mut(&mut self) -> &mut R {
        &mut self.inner
    }

    pub fn into_inner(self) -> R {
        self.inner
    }
}

/// Writes length-prefixed frames to `W`, the prefix and payload in one `write_all` (one TCP
/// segment with `TCP_NODELAY`), through one reused buffer.
#[derive(Debug)]
pub struct FrameWriter<W> {
    inner: W,
    buf: Vec<u8>,
}

impl<W: Write> FrameWriter<W> {
    pub fn new(inner: W) -> FrameWriter<W> {
        FrameWriter { inner, buf: Vec::new() }
    }

    /// Sends one frame and flushes. Refuses an empty payload ([`FrameError::Empty`]) and one
    /// longer than `u32::MAX` bytes ([`FrameError::TooLarge`]); nothing is written then.
    pub fn write_frame(&mut self, payload: &[u8]) -> Result<(), FrameError> {
        if payload.is_empty() {
            return Err(FrameError::Empty);
        }
        let len = u32::try_from(payload.len()).map_err(|_| FrameError::TooLarge { len: payload.len(), max: u32::MAX as usize })?;
        self.buf.clear();
        self.buf.extend_from_slice(&len.to_be_bytes());
        self.buf.extend_from_slice(payload);
        self.inner.write_all(&self.buf)?;
        self.inner.flush()?;
        Ok(())
    }

    pub fn get_ref(&self) -> &W {
        &self.inner
    }

    pub fn get_mut(&mut self) -> &mut W {
        &mut self.inner
    }

    pub fn into_inner(self) -> W {
        self.inner
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn framed(payloads: &[&[u8]]) -> Vec<u8> {
        let mut out = Vec::new();
        for p in payloads {
            out.extend_from_slice(&(p.len() as u32).to_be_bytes());
            out.extend_from_slice(p);
        }
        out
    }

    /// Returns at most `chunk` bytes per read, and `WouldBlock` every other call when `stall`.
    struct Dribble {
        data: Vec<u8>,
        pos: usize,
        chunk: usize,
        stall: bool,
        calls: usize,
    }

    impl Read for Dribble {
        fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
            self.calls += 1;
            if self.stall && self.calls % 2 == 0 {
                return Err(io::Error::new(ErrorKind::WouldBlock, "not yet"));
            }
            if self.calls % 5 == 0 {
                return Err(io::Error::new(ErrorKind::Interrupted, "signal"));
            }
            let n = self.chunk.min(out.len()).min(self.data.len() - self.pos);
            out[..n].copy_from_slice(&self.data[self.pos..self.pos + n]);
            self.pos += n;
            Ok(n)
        }
    }

    #[test]
    fn frames_are_read_back_in_order_then_closed() {
        let mut r = FrameReader::new(Cursor::new(framed(&[b"(syn)", b"(time (now 1.0))"])), 64);
        assert_eq!(r.read_frame().unwrap(), b"(syn)");
        assert_eq!(r.read_frame().unwrap(), b"(time (now 1.0))");
        assert!(matches!(r.read_frame(), Err(FrameError::Closed)));
    }

    #[test]
    fn short_reads_and_would_block_resume_the_same_frame() {
        let data = framed(&[b"(GYR (n torso) (rt 0.00 0.01 0.02))", b"(x)"]);
        for chunk in 1..6 {
            let mut r = FrameReader::new(Dribble { data: data.clone(), pos: 0, chunk, stall: true, calls: 0 }, 64);
            let mut frames = Vec::new();
            loop {
                match r.read_frame() {
                    Ok(f) => frames.push(f.to_vec()),
                    Err(FrameError::Io(e)) if e.kind() == ErrorKind::WouldBlock => continue,
                    Err(FrameError::Closed) => break,
                    Err(e) => panic!("unexpected {e}"),
                }
            }
            assert_eq!(frames, vec![b"(GYR (n torso) (rt 0.00 0.01 0.02))".to_vec(), b"(x)".to_vec()]);
        }
    }

    #[test]
    fn a_zero_length_frame_is_refused_and_the_stream_stays_in_sync() {
        let mut r = FrameReader::new(Cursor::new(framed(&[b"", b"(a)"])), 64);
        let e = r.read_frame().unwrap_err();
        assert!(matches!(e, FrameError::Empty) && !e.is_fatal());
        assert_eq!(r.read_frame().unwrap(), b"(a)");
    }

    #[test]
    fn an_oversized_frame_poisons_the_reader() {
        let mut r = FrameReader::new(Cursor::new(framed(&[&[b'x'; 65], b"(a)"])), 64);
        assert!(matches!(r.read_frame(), Err(FrameError::TooLarge { len: 65, max: 64 })));
        assert!(matches!(r.read_frame(), Err(FrameError::TooLarge { len: 65, max: 64 })));
        // A length prefix that is really text (a desynced stream) is refused the same way.
        let mut r = FrameReader::new(Cursor::new(b"(time (now 1))".to_vec()), DEFAULT_MAX_FRAME);
        assert!(matches!(r.read_frame(), Err(FrameError::TooLarge { len: 0x2874_696d, .. })));
    }

    #[test]
    fn a_connection_closed_inside_a_frame_is_truncated() {
        let mut data = framed(&[b"(abcdef)"]);
        data.truncate(7);
        let mut r = FrameReader::new(Cursor::new(data), 64);
        assert!(matches!(r.read_frame(), Err(FrameError::Truncated { in_header: false, got: 3, expected: 8 })));
        let mut r = FrameReader::new(Cursor::new(vec![0, 0]), 64);
        assert!(matches!(r.read_frame(), Err(FrameError::Truncated { in_header: true, got: 2, expected: 4 })));
    }

    #[test]
    fn the_writer_prefixes_the_length_and_refuses_empty_frames() {
        let mut w = FrameWriter::new(Vec::new());
        w.write_frame(b"(syn)").unwrap();
        assert!(matches!(w.write_frame(b""), Err(FrameError::Empty)));
        assert_eq!(w.get_ref().as_slice(), &framed(&[b"(syn)"])[..]);
        let mut r = FrameReader::new(Cursor::new(w.into_inner()), 64);
        assert_eq!(r.read_frame().unwrap(), b"(syn)");
    }
}
