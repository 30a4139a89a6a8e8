//! Splits a byte stream into lines (`\n`, an optional `\r` before it is dropped) with a
//! maximum length, so one huge or endless line cannot exhaust memory. Shared by the sync
//! and async readers; it holds the partial line, so a reader using it is cancel-safe.

/// Default maximum line length: 4 MiB. The largest message is the `start` of a 256 × 256
/// build-tile map: 1024 rows of 1024 walk tiles, ~1.1 MB; frames are a few kB.
pub const DEFAULT_MAX_LINE: usize = 4 << 20;

/// One line cut from the stream. Line numbers count from 1, every line (blank,
/// oversized, truncated) included, so an error can point at the peer's line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FramedLine {
    /// A complete line, without its `\n` (and `\r`).
    Line { number: u64, bytes: Vec<u8> },
    /// A line longer than the maximum; its bytes were skipped up to its newline.
    TooLong { number: u64, len: usize },
    /// The stream ended in the middle of a line (`len` bytes without a newline).
    Truncated { number: u64, len: usize },
}

/// Cuts lines out of chunks of bytes; holds at most `max_line` bytes of a partial line.
#[derive(Clone, Debug)]
pub struct LineFramer {
    max_line: usize,
    buf: Vec<u8>,
    /// Some(n): the current line is over the limit and n of its bytes were seen.
    skipping: Option<usize>,
    lines: u64,
}

impl LineFramer {
    /// A framer that accepts lines of at most `max_line` bytes (newline excluded).
    pub fn new(max_line: usize) -> Self {
        LineFramer {
            max_line,
            buf: Vec::new(),
            skipping: None,
            lines: 0,
        }
    }

    /// The maximum line length, bytes.
    pub fn max_line(&self) -> usize {
        self.max_line
    }

    /// Lines cut so far.
    pub fn lines(&self) -> u64 {
        self.lines
    }

    /// Takes bytes from `chunk` up to and including the first newline. Returns how many
    /// bytes were used and the line if one was completed; feed the rest of the chunk again.
    pub fn push(&mut self, chunk: &[u8]) -> (usize, Option<FramedLine>) {
        match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => {
                self.extend(&chunk[..i]);
                (i + 1, Some(self.take_line()))
            }
            None => {
                self.extend(chunk);
                (chunk.len(), None)
            }
        }
    }

    /// At the end of the stream: the unfinished line, if any.
    pub fn finish(&mut self) -> Option<FramedLine> {
        let len = match self.skipping.take() {
            Some(n) => n,
            None if self.buf.is_empty() => return None,
            None => self.buf.len(),
        };
        self.buf.clear();
        self.lines += 1;
        Some(FramedLine::Truncated {
            number: self.lines,
            len,
        })
    }

    fn extend(&mut self, bytes: &[u8]) {
        if let Some(n) = self.skipping.as_mut() {
            *n += bytes.len();
        } else if self.buf.len() + bytes.len() > self.max_line {
            self.skipping = Some(self.buf.len() + bytes.len());
            self.buf = Vec::new();
        } else {
            self.buf.extend_from_slice(bytes);
        }
    }

    fn take_line(&mut self) -> FramedLine {
        self.lines += 1;
        let number = self.lines;
        if let Some(len) = self.skipping.take() {
            return FramedLine::TooLong { number, len };
        }
        let mut bytes = std::mem::take(&mut self.buf);
        if bytes.last() == Some(&b'\r') {
            bytes.pop();
        }
        FramedLine::Line { number, bytes }
    }
}

impl Default for LineFramer {
    fn default() -> Self {
        LineFramer::new(DEFAULT_MAX_LINE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cut(framer: &mut LineFramer, mut data: &[u8]) -> Vec<FramedLine> {
        let mut out = Vec::new();
        while !data.is_empty() {
            let (n, ev) = framer.push(data);
            data = &data[n..];
            out.extend(ev);
        }
        out
    }

    #[test]
    fn lines_split_across_chunks_and_crlf() {
        let mut f = LineFramer::new(16);
        let mut out = cut(&mut f, b"ab");
        out.extend(cut(&mut f, b"c\r\nde\n\nf"));
        assert_eq!(
            out,
            vec![
                FramedLine::Line {
                    number: 1,
                    bytes: b"abc".to_vec()
                },
                FramedLine::Line {
                    number: 2,
                    bytes: b"de".to_vec()
                },
                FramedLine::Line {
                    number: 3,
                    bytes: vec![]
                },
            ]
        );
        assert_eq!(
            f.finish(),
            Some(FramedLine::Truncated { number: 4, len: 1 })
        );
        assert_eq!(f.finish(), None);
    }

    #[test]
    fn oversized_line_is_skipped_to_its_newline() {
        let mut f = LineFramer::new(4);
        let out = cut(&mut f, b"12345678\nok\n");
        assert_eq!(
            out,
            vec![
                FramedLine::TooLong { number: 1, len: 8 },
                FramedLine::Line {
                    number: 2,
                    bytes: b"ok".to_vec()
                }
            ]
        );
        // Exactly the maximum is accepted.
        assert_eq!(
            cut(&mut f, b"1234\n"),
            vec![FramedLine::Line {
                number: 3,
                bytes: b"1234".to_vec()
            }]
        );
    }
}
