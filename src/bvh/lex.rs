//! Splitting BVH text into words, with positions for messages.
//!
//! BVH is whitespace-separated words; braces are words of their own even when written against
//! another word (`Hips{`). Lines matter in two places only (a joint's name is the rest of its
//! line; each frame of the motion is one line), so the cursor tracks the line it is on. A line
//! ends at `\n`, at `\r\n`, or at a lone `\r` (old Mac files). Columns count characters, not
//! bytes, and are computed only when a message needs one.

use std::path::Path;

use super::error::{BvhError, Found, Problem};

/// Where a word starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pos {
    /// Byte offset in the text.
    pub offset: usize,
    /// 1-based line.
    pub line: usize,
    /// Byte offset of the start of that line.
    pub line_start: usize,
}

/// A word of the file.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Token<'a> {
    /// The word.
    pub text: &'a str,
    /// Where it starts.
    pub pos: Pos,
}

impl Token<'_> {
    /// Whether the word is `keyword`, ignoring ASCII case.
    pub fn is(&self, keyword: &str) -> bool {
        self.text.eq_ignore_ascii_case(keyword)
    }
}

/// A cursor over BVH text.
pub(crate) struct Lexer<'a> {
    text: &'a str,
    path: &'a Path,
    pos: usize,
    line: usize,
    line_start: usize,
}

#[inline]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\x0b' | b'\x0c')
}

#[inline]
fn is_word_end(b: u8) -> bool {
    matches!(
        b,
        b' ' | b'\t' | b'\x0b' | b'\x0c' | b'\n' | b'\r' | b'{' | b'}'
    )
}

impl<'a> Lexer<'a> {
    /// A cursor at the start of `text`; `path` names the file in errors.
    pub fn new(text: &'a str, path: &'a Path) -> Lexer<'a> {
        Lexer {
            text,
            path,
            pos: 0,
            line: 1,
            line_start: 0,
        }
    }

    /// The current position.
    pub fn here(&self) -> Pos {
        Pos {
            offset: self.pos,
            line: self.line,
            line_start: self.line_start,
        }
    }

    /// An error at `pos`.
    pub fn error(&self, pos: Pos, problem: Problem) -> BvhError {
        let column = self.text[pos.line_start..pos.offset].chars().count() + 1;
        BvhError::Syntax {
            file: self.path.to_path_buf(),
            line: pos.line,
            column,
            problem,
        }
    }

    /// Steps over one line break at the cursor, if there is one.
    #[inline]
    fn newline(&mut self) -> bool {
        let bytes = self.text.as_bytes();
        match bytes.get(self.pos) {
            Some(b'\n') => self.pos += 1,
            Some(b'\r') => {
                self.pos += 1;
                if bytes.get(self.pos) == Some(&b'\n') {
                    self.pos += 1;
                }
            }
            _ => return false,
        }
        self.line += 1;
        self.line_start = self.pos;
        true
    }

    /// Skips spaces and tabs, not line breaks.
    #[inline]
    pub fn skip_spaces(&mut self) {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && is_space(bytes[self.pos]) {
            self.pos += 1;
        }
    }

    /// Skips all whitespace, line breaks included.
    pub fn skip_whitespace(&mut self) {
        loop {
            self.skip_spaces();
            if !self.newline() {
                return;
            }
        }
    }

    /// Bytes left after the cursor.
    pub fn remaining(&self) -> usize {
        self.text.len() - self.pos
    }

    /// Whether the cursor is at the end of the text.
    pub fn at_end(&self) -> bool {
        self.pos >= self.text.len()
    }

    /// The next word on the current line, without crossing a line break.
    #[inline]
    pub fn word_on_line(&mut self) -> Option<Token<'a>> {
        self.skip_spaces();
        self.word()
    }

    /// The next word, across line breaks.
    pub fn next_word(&mut self) -> Option<Token<'a>> {
        self.skip_whitespace();
        self.word()
    }

    /// The word at the cursor (which is not on whitespace), if any.
    #[inline]
    fn word(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        let start = self.pos;
        match bytes.get(start) {
            None | Some(b'\n' | b'\r') => return None,
            Some(b'{' | b'}') => self.pos += 1,
            Some(_) => {
                while self.pos < bytes.len() && !is_word_end(bytes[self.pos]) {
                    self.pos += 1;
                }
            }
        }
        Some(Token {
            // Word boundaries are ASCII bytes, so both ends lie on character boundaries.
            text: &self.text[start..self.pos],
            pos: Pos {
                offset: start,
                line: self.line,
                line_start: self.line_start,
            },
        })
    }

    /// The next word, or an error saying `expected` was wanted at the end of the file.
    pub fn expect_word(&mut self, expected: &'static str) -> Result<Token<'a>, BvhError> {
        match self.next_word() {
            Some(t) => Ok(t),
            None => Err(self.error(
                self.here(),
                Problem::Expected {
                    expected,
                    found: Found::EndOfFile,
                },
            )),
        }
    }

    /// Reads the keyword `keyword` (any case); `expected` is how a message names it.
    pub fn expect_keyword(
        &mut self,
        keyword: &str,
        expected: &'static str,
    ) -> Result<Token<'a>, BvhError> {
        let t = self.expect_word(expected)?;
        if t.is(keyword) {
            Ok(t)
        } else {
            Err(self.error(
                t.pos,
                Problem::Expected {
                    expected,
                    found: Found::token(t.text),
                },
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<(String, usize)> {
        let path = Path::new("t.bvh");
        let mut lx = Lexer::new(text, path);
        let mut out = Vec::new();
        while let Some(t) = lx.next_word() {
            out.push((t.text.to_string(), t.pos.line));
        }
        out
    }

    #[test]
    fn braces_are_words_and_every_line_break_style_counts() {
        let w = words("ROOT Hips{\r\n\tOFFSET 1 2 3}\rEnd\n\n  Site");
        let expected = [
            ("ROOT", 1),
            ("Hips", 1),
            ("{", 1),
            ("OFFSET", 2),
            ("1", 2),
            ("2", 2),
            ("3", 2),
            ("}", 2),
            ("End", 3),
            ("Site", 5),
        ];
        let got: Vec<(&str, usize)> = w.iter().map(|(s, l)| (s.as_str(), *l)).collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn columns_count_characters() {
        let path = Path::new("t.bvh");
        let text = "ROOT Hüfte\n\tÄ x";
        let mut lx = Lexer::new(text, path);
        let mut last = None;
        while let Some(t) = lx.next_word() {
            last = Some(t);
        }
        let t = last.unwrap();
        assert_eq!(t.text, "x");
        let e = lx.error(
            t.pos,
            Problem::NotANumber {
                found: Found::token(t.text),
            },
        );
        assert_eq!(e.line_column(), Some((2, 4)));
    }
}
