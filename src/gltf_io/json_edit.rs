//! Span-preserving edits of a JSON text.
//!
//! A posed file must differ from its input only where the pose changed it, down to the byte:
//! re-serialising a parsed document would reorder keys, reformat numbers and drop whitespace.
//! So the original text is scanned once into a tree of byte spans, edits are expressed as
//! replacements of spans, and everything between them is copied verbatim. New members copy the
//! separator style (`", "` or `",\n    "`) of their neighbours.
//!
//! The scanner recurses once per nesting level, so nesting is limited to [`MAX_DEPTH`] levels
//! (a clear error past that, never a stack overflow); the loader's own parser already stops at
//! 128, so no file that loads comes near it.

use std::ops::Range;

/// A JSON value with the byte span it occupies.
#[derive(Debug, Clone)]
pub struct Node {
    /// Bytes of the value in the text.
    pub span: Range<usize>,
    /// Its structure.
    pub kind: Kind,
}

/// The structure of a [`Node`].
#[derive(Debug, Clone)]
pub enum Kind {
    /// An object: members in text order.
    Object(Vec<Member>),
    /// An array: elements in text order.
    Array(Vec<Node>),
    /// A string, number, boolean or null.
    Scalar,
}

/// One `"key": value` member of an object.
#[derive(Debug, Clone)]
pub struct Member {
    /// The decoded key.
    pub key: String,
    /// Where the key's opening quote is.
    pub key_start: usize,
    /// Where the key's closing quote ends.
    pub key_end: usize,
    /// The value.
    pub value: Node,
}

/// A syntax error at a byte offset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// Byte offset of the problem.
    pub offset: usize,
    /// What was expected.
    pub expected: &'static str,
}

impl Node {
    /// The member `key` of an object.
    pub fn member(&self, key: &str) -> Option<&Member> {
        match &self.kind {
            Kind::Object(members) => members.iter().find(|m| m.key == key),
            _ => None,
        }
    }

    /// Element `i` of an array.
    pub fn element(&self, i: usize) -> Option<&Node> {
        match &self.kind {
            Kind::Array(items) => items.get(i),
            _ => None,
        }
    }

    /// The members, if this is an object.
    pub fn members(&self) -> &[Member] {
        match &self.kind {
            Kind::Object(m) => m,
            _ => &[],
        }
    }

    /// The elements, if this is an array.
    pub fn elements(&self) -> &[Node] {
        match &self.kind {
            Kind::Array(a) => a,
            _ => &[],
        }
    }
}

/// Deepest nesting of arrays and objects [`parse`] accepts.
pub const MAX_DEPTH: usize = 512;

/// Scans `text` into a span tree.
pub fn parse(text: &str) -> Result<Node, SyntaxError> {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
        depth: 0,
    };
    p.ws();
    let node = p.value()?;
    p.ws();
    if p.i != p.s.len() {
        return Err(SyntaxError {
            offset: p.i,
            expected: "end of text",
        });
    }
    Ok(node)
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    depth: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\t' | b'\n' | b'\r') {
            self.i += 1;
        }
    }

    fn fail<T>(&self, expected: &'static str) -> Result<T, SyntaxError> {
        Err(SyntaxError {
            offset: self.i,
            expected,
        })
    }

    fn eat(&mut self, c: u8, expected: &'static str) -> Result<(), SyntaxError> {
        if self.s.get(self.i) == Some(&c) {
            self.i += 1;
            Ok(())
        } else {
            self.fail(expected)
        }
    }

    fn value(&mut self) -> Result<Node, SyntaxError> {
        let start = self.i;
        let kind = match self.s.get(self.i) {
            Some(b'{' | b'[') if self.depth >= MAX_DEPTH => {
                return self.fail("at most 512 levels of nesting")
            }
            Some(b'{') => {
                self.depth += 1;
                let kind = self.object()?;
                self.depth -= 1;
                kind
            }
            Some(b'[') => {
                self.depth += 1;
                let kind = self.array()?;
                self.depth -= 1;
                kind
            }
            Some(b'"') => {
                self.string()?;
                Kind::Scalar
            }
            Some(_) => {
                let s = self.i;
                while self.i < self.s.len()
                    && !matches!(
                        self.s[self.i],
                        b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r'
                    )
                {
                    self.i += 1;
                }
                if self.i == s {
                    return self.fail("a value");
                }
                Kind::Scalar
            }
            None => return self.fail("a value"),
        };
        Ok(Node {
            span: start..self.i,
            kind,
        })
    }

    fn object(&mut self) -> Result<Kind, SyntaxError> {
        self.i += 1;
        let mut members = Vec::new();
        self.ws();
        if self.s.get(self.i) == Some(&b'}') {
            self.i += 1;
            return Ok(Kind::Object(members));
        }
        loop {
            self.ws();
            let key_start = self.i;
            let key = self.string()?;
            let key_end = self.i;
            self.ws();
            self.eat(b':', "':'")?;
            self.ws();
            let value = self.value()?;
            members.push(Member {
                key,
                key_start,
                key_end,
                value,
            });
            self.ws();
            match self.s.get(self.i) {
                Some(b',') => self.i += 1,
                Some(b'}') => {
                    self.i += 1;
                    return Ok(Kind::Object(members));
                }
                _ => return self.fail("',' or '}'"),
            }
        }
    }

    fn array(&mut self) -> Result<Kind, SyntaxError> {
        self.i += 1;
        let mut items = Vec::new();
        self.ws();
        if self.s.get(self.i) == Some(&b']') {
            self.i += 1;
            return Ok(Kind::Array(items));
        }
        loop {
            self.ws();
            items.push(self.value()?);
            self.ws();
            match self.s.get(self.i) {
                Some(b',') => self.i += 1,
                Some(b']') => {
                    self.i += 1;
                    return Ok(Kind::Array(items));
                }
                _ => return self.fail("',' or ']'"),
            }
        }
    }

    /// Scans a string and returns it decoded.
    fn string(&mut self) -> Result<String, SyntaxError> {
        self.eat(b'"', "a string")?;
        let start = self.i;
        let mut simple = true;
        while let Some(&c) = self.s.get(self.i) {
            match c {
                b'"' => {
                    let raw = &self.s[start..self.i];
                    self.i += 1;
                    let raw = std::str::from_utf8(raw).unwrap_or("");
                    return Ok(if simple {
                        raw.to_string()
                    } else {
                        serde_json::from_str(&format!("\"{raw}\"")).unwrap_or_default()
                    });
                }
                b'\\' => {
                    simple = false;
                    self.i = (self.i + 2).min(self.s.len());
                }
                _ => self.i += 1,
            }
        }
        self.fail("a closing '\"'")
    }
}

/// A set of span replacements over one text.
#[derive(Debug, Default)]
pub struct Edits {
    list: Vec<(Range<usize>, String)>,
}

impl Edits {
    /// Whether there is nothing to change.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Replaces the text of `node`.
    pub fn replace(&mut self, node: &Node, text: String) {
        self.list.push((node.span.clone(), text));
    }

    /// Removes member `key` of `object` (with its separating comma), if present.
    pub fn remove_member(&mut self, object: &Node, key: &str) {
        let members = object.members();
        let Some(k) = members.iter().position(|m| m.key == key) else {
            return;
        };
        let range = if k + 1 < members.len() {
            members[k].key_start..members[k + 1].key_start
        } else if k > 0 {
            members[k - 1].value.span.end..members[k].value.span.end
        } else {
            members[k].key_start..members[k].value.span.end
        };
        self.list.push((range, String::new()));
    }

    /// Sets member `key` of `object` to `value`: replaces it if present, else appends it in the
    /// style of the object's existing members.
    pub fn set_member(&mut self, text: &str, object: &Node, key: &str, value: String) {
        if let Some(m) = object.member(key) {
            self.replace(&m.value, value);
            return;
        }
        let members = object.members();
        let key_json = serde_json::to_string(key).unwrap_or_default();
        match members.last() {
            None => {
                let at = object.span.start + 1;
                self.list.push((at..at, format!("{key_json}:{value}")));
            }
            Some(last) => {
                let sep = separator(text, object, members);
                let colon = &text[last.key_end..last.value.span.start];
                let at = last.value.span.end;
                self.list
                    .push((at..at, format!("{sep}{key_json}{colon}{value}")));
            }
        }
    }

    /// Appends `values` to `array`.
    pub fn append_elements(&mut self, text: &str, array: &Node, values: &[String]) {
        if values.is_empty() {
            return;
        }
        let items = array.elements();
        // Copy the separator between the last two elements (",\n    "), else a plain comma.
        let sep = match items {
            [.., a, b] => text[a.span.end..b.span.start].to_string(),
            _ => ",".to_string(),
        };
        let (at, mut s) = match items.last() {
            None => (array.span.start + 1, String::new()),
            Some(last) => (last.span.end, sep.clone()),
        };
        s.push_str(&values.join(&sep));
        self.list.push((at..at, s));
    }

    /// Applies the edits, which must all lie inside `span`, to that part of `text` alone.
    pub fn apply_within(self, text: &str, span: Range<usize>) -> String {
        let start = span.start;
        let mut shifted = Edits::default();
        for (r, t) in self.list {
            debug_assert!(r.start >= span.start && r.end <= span.end);
            shifted.list.push((r.start - start..r.end - start, t));
        }
        shifted.apply(&text[span])
    }

    /// Applies the edits to `text`; spans must not overlap.
    pub fn apply(mut self, text: &str) -> String {
        self.list.sort_by_key(|(r, _)| (r.start, r.end));
        let mut out = String::with_capacity(text.len() + 256);
        let mut at = 0;
        for (range, replacement) in self.list {
            debug_assert!(range.start >= at, "overlapping JSON edits");
            out.push_str(&text[at..range.start.max(at)]);
            out.push_str(&replacement);
            at = range.end.max(at);
        }
        out.push_str(&text[at..]);
        out
    }
}

/// The separator between members, copied from the object (`,` plus the line break and
/// indentation it uses).
fn separator(text: &str, object: &Node, members: &[Member]) -> String {
    if members.len() >= 2 {
        let a = &members[members.len() - 2];
        let b = &members[members.len() - 1];
        return text[a.value.span.end..b.key_start].to_string();
    }
    let lead = &text[object.span.start + 1..members[0].key_start];
    format!(",{lead}")
}

/// Formats floats as a compact JSON array; each value round-trips exactly as f32.
pub fn float_array(values: &[f32]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format_f32(*v)).collect();
    format!("[{}]", parts.join(","))
}

/// The shortest text that reads back as exactly `v` (finite values only).
pub fn format_f32(v: f32) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untouched_text_survives_and_members_are_replaced_in_place() {
        let text = "{\n  \"nodes\": [ {\"name\":\"a\", \"rotation\": [0, 0, 0, 1] , \"x\":1}, {} ],\n  \"z\" : 1.50\n}";
        let root = parse(text).unwrap();
        let nodes = &root.member("nodes").unwrap().value;
        let mut e = Edits::default();
        let a = nodes.element(0).unwrap();
        e.set_member(text, a, "rotation", float_array(&[0.5, 0.5, 0.5, 0.5]));
        e.set_member(text, a, "translation", float_array(&[1.0, 2.0, 3.0]));
        e.set_member(
            text,
            nodes.element(1).unwrap(),
            "scale",
            float_array(&[2.0, 2.0, 2.0]),
        );
        let out = e.apply(text);
        assert_eq!(
            out,
            "{\n  \"nodes\": [ {\"name\":\"a\", \"rotation\": [0.5,0.5,0.5,0.5] , \"x\":1 , \"translation\":[1,2,3]}, {\"scale\":[2,2,2]} ],\n  \"z\" : 1.50\n}"
        );
        serde_json::from_str::<serde_json::Value>(&out).unwrap();
    }

    #[test]
    fn members_are_removed_with_their_commas() {
        for (text, key, expect) in [
            (
                "{\"a\":1,\"matrix\":[1],\"b\":2}",
                "matrix",
                "{\"a\":1,\"b\":2}",
            ),
            ("{\"a\":1, \"matrix\":[1]}", "matrix", "{\"a\":1}"),
            ("{ \"matrix\":[1] }", "matrix", "{  }"),
        ] {
            let root = parse(text).unwrap();
            let mut e = Edits::default();
            e.remove_member(&root, key);
            assert_eq!(e.apply(text), expect);
        }
    }

    #[test]
    fn appended_elements_follow_the_array_style() {
        let text = "[\n  1,\n  2\n]";
        let root = parse(text).unwrap();
        let mut e = Edits::default();
        e.append_elements(text, &root, &["3".into(), "4".into()]);
        assert_eq!(e.apply(text), "[\n  1,\n  2,\n  3,\n  4\n]");
        let text = "[]";
        let mut e = Edits::default();
        e.append_elements(text, &parse(text).unwrap(), &["{}".into()]);
        assert_eq!(e.apply(text), "[{}]");
    }

    #[test]
    fn floats_round_trip_exactly() {
        for v in [0.1f32, 1.0, -0.0, 1e-30, 123456.79, f32::MAX, 0.70710677] {
            let s = format_f32(v);
            assert_eq!(
                s.parse::<f32>().unwrap(),
                if v == 0.0 { 0.0 } else { v },
                "{s}"
            );
        }
        assert_eq!(format_f32(1.0), "1");
        assert_eq!(format_f32(-0.0), "0");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
        let e = parse(&deep).unwrap_err();
        assert_eq!(e.offset, MAX_DEPTH);
        let ok = format!("{}{}", "[".repeat(MAX_DEPTH), "]".repeat(MAX_DEPTH));
        assert!(parse(&ok).is_ok());
    }

    #[test]
    fn malformed_text_is_rejected_with_an_offset() {
        assert_eq!(parse("{\"a\" 1}").unwrap_err().offset, 5);
        assert!(parse("[1,2").is_err());
        assert!(parse("{\"a\":\"x}").is_err());
    }
}
