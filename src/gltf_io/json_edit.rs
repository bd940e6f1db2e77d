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

/// A set of edits over one text: span replacements, and member removals and additions that
/// are resolved per object when the edits are applied, so that any combination of removals
/// (first, middle, last, only member, several in a row) and additions leaves valid JSON with
/// the object's own separators and the rest's key order and whitespace.
#[derive(Debug, Default)]
pub struct Edits {
    list: Vec<(Range<usize>, String)>,
    objects: Vec<ObjectEdit>,
}

/// The member changes of one object, resolved by [`Edits::apply`].
#[derive(Debug)]
struct ObjectEdit {
    /// The object's span.
    span: Range<usize>,
    /// Each member's key, key span start and value span, in text order.
    members: Vec<(String, usize, Range<usize>)>,
    /// Whether each member is removed.
    removed: Vec<bool>,
    /// Members to add after the last kept one: key and value text.
    added: Vec<(String, String)>,
    /// The separator and colon text new members copy.
    separator: String,
    colon: String,
}

impl Edits {
    /// Whether there is nothing to change.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
            && self
                .objects
                .iter()
                .all(|o| o.added.is_empty() && !o.removed.contains(&true))
    }

    /// Replaces the text of `node`.
    pub fn replace(&mut self, node: &Node, text: String) {
        self.list.push((node.span.clone(), text));
    }

    /// The pending member changes of `object`.
    fn object(&mut self, text: &str, object: &Node) -> &mut ObjectEdit {
        if let Some(i) = self.objects.iter().position(|o| o.span == object.span) {
            return &mut self.objects[i];
        }
        let members = object.members();
        let (separator, colon) = match members.last() {
            None => (",".to_string(), ":".to_string()),
            Some(last) => (
                separator(text, object, members),
                text[last.key_end..last.value.span.start].to_string(),
            ),
        };
        self.objects.push(ObjectEdit {
            span: object.span.clone(),
            members: members
                .iter()
                .map(|m| (m.key.clone(), m.key_start, m.value.span.clone()))
                .collect(),
            removed: vec![false; members.len()],
            added: Vec::new(),
            separator,
            colon,
        });
        self.objects.last_mut().expect("just pushed")
    }

    /// Removes member `key` of `object` (with its separating comma), if present.
    pub fn remove_member(&mut self, text: &str, object: &Node, key: &str) {
        if object.member(key).is_none() && !self.objects.iter().any(|o| o.span == object.span) {
            return;
        }
        if let Some(m) = object.member(key) {
            // A value set earlier goes with its member.
            self.list.retain(|(r, _)| *r != m.value.span);
        }
        let o = self.object(text, object);
        o.added.retain(|(k, _)| k != key);
        for (i, (k, _, _)) in o.members.iter().enumerate() {
            if k == key {
                o.removed[i] = true;
            }
        }
    }

    /// Sets member `key` of `object` to `value`: replaces it if present, else appends it in the
    /// style of the object's existing members. Setting a member that was removed keeps it.
    pub fn set_member(&mut self, text: &str, object: &Node, key: &str, value: String) {
        let removed_here = self.objects.iter().any(|o| {
            o.span == object.span
                && o.members
                    .iter()
                    .zip(&o.removed)
                    .any(|(m, r)| *r && m.0 == key)
        });
        if let Some(m) = object.member(key) {
            if removed_here {
                let o = self.object(text, object);
                for (i, (k, _, _)) in o.members.iter().enumerate() {
                    if k == key {
                        o.removed[i] = false;
                    }
                }
            }
            self.list.retain(|(r, _)| *r != m.value.span);
            self.replace(&m.value, value);
            return;
        }
        let o = self.object(text, object);
        match o.added.iter_mut().find(|(k, _)| k == key) {
            Some(entry) => entry.1 = value,
            None => o.added.push((key.to_string(), value)),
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
        for (r, t) in self.resolved() {
            debug_assert!(r.start >= span.start && r.end <= span.end);
            shifted.list.push((r.start - start..r.end - start, t));
        }
        shifted.apply(&text[span])
    }

    /// Applies the edits to `text`; replaced spans must not overlap.
    pub fn apply(self, text: &str) -> String {
        let mut list = self.resolved();
        list.sort_by_key(|(r, _)| (r.start, r.end));
        let mut out = String::with_capacity(text.len() + 256);
        let mut at = 0;
        for (range, replacement) in list {
            debug_assert!(range.start >= at, "overlapping JSON edits");
            out.push_str(&text[at..range.start.max(at)]);
            out.push_str(&replacement);
            at = range.end.max(at);
        }
        out.push_str(&text[at..]);
        out
    }

    /// Every edit as a span replacement, the objects' member changes resolved.
    fn resolved(self) -> Vec<(Range<usize>, String)> {
        let mut list = self.list;
        for o in self.objects {
            o.resolve(&mut list);
        }
        list
    }
}

impl ObjectEdit {
    /// Turns the removals and additions into span replacements. Each run of removed members is
    /// cut with the separator after it when a kept member follows, else with the separator
    /// before it; additions go after the last kept member, or fill the emptied object.
    fn resolve(self, out: &mut Vec<(Range<usize>, String)>) {
        let n = self.members.len();
        let kept: Vec<usize> = (0..n).filter(|&i| !self.removed[i]).collect();
        let added: String = self
            .added
            .iter()
            .map(|(k, v)| {
                let key = serde_json::to_string(k).unwrap_or_default();
                format!("{key}{}{v}", self.colon)
            })
            .collect::<Vec<_>>()
            .join(&self.separator);
        if kept.is_empty() {
            // Nothing of the old members stays: the object's inside is the new members.
            let range = match (self.members.first(), self.members.last()) {
                (Some(first), Some(last)) => first.1..last.2.end,
                _ => self.span.start + 1..self.span.start + 1,
            };
            if n > 0 || !added.is_empty() {
                out.push((range, added));
            }
            return;
        }
        let mut i = 0;
        while i < n {
            if !self.removed[i] {
                i += 1;
                continue;
            }
            let a = i;
            while i < n && self.removed[i] {
                i += 1;
            }
            let b = i - 1;
            let range = if i < n {
                self.members[a].1..self.members[i].1
            } else {
                self.members[a - 1].2.end..self.members[b].2.end
            };
            out.push((range, String::new()));
        }
        if !added.is_empty() {
            let at = self.members[*kept.last().expect("not empty")].2.end;
            out.push((at..at, format!("{}{added}", self.separator)));
        }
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
            e.remove_member(text, &root, key);
            assert_eq!(e.apply(text), expect);
        }
    }

    #[test]
    fn adjacent_last_members_are_removed_without_a_trailing_comma() {
        // A baked node whose `skin` and `weights` are its last members.
        let text = "{\"children\":[1],\"mesh\":1, \"skin\":0,\"weights\":[0.5]}";
        let root = parse(text).unwrap();
        let mut e = Edits::default();
        e.remove_member(text, &root, "skin");
        e.remove_member(text, &root, "weights");
        e.set_member(text, &root, "mesh", "2".into());
        assert_eq!(e.apply(text), "{\"children\":[1],\"mesh\":2}");
        // An only member removed and new ones added (a `matrix` node rewritten as TRS).
        let text = "{\n  \"matrix\": [1]\n}";
        let root = parse(text).unwrap();
        let mut e = Edits::default();
        e.remove_member(text, &root, "matrix");
        e.set_member(text, &root, "rotation", "[0,0,0,1]".into());
        e.set_member(text, &root, "scale", "[2,2,2]".into());
        assert_eq!(
            e.apply(text),
            "{\n  \"rotation\": [0,0,0,1],\n  \"scale\": [2,2,2]\n}"
        );
        // Two members added to an empty object.
        let text = "{}";
        let root = parse(text).unwrap();
        let mut e = Edits::default();
        e.set_member(text, &root, "a", "1".into());
        e.set_member(text, &root, "b", "2".into());
        assert_eq!(e.apply(text), "{\"a\":1,\"b\":2}");
    }

    mod random_objects {
        use super::*;
        use proptest::prelude::*;

        /// An object's members after the edits: keys in order with their value texts.
        fn members_of(text: &str) -> Vec<(String, String)> {
            parse(text)
                .unwrap()
                .members()
                .iter()
                .map(|m| (m.key.clone(), text[m.value.span.clone()].to_string()))
                .collect()
        }

        /// `(remove, key, value)`: removes or sets member `k{key}`; keys past the object's
        /// members are new ones.
        fn op() -> impl Strategy<Value = (bool, usize, u8)> {
            (any::<bool>(), 0..9usize, any::<u8>())
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(500))]
            #[test]
            fn removals_and_additions_in_any_position_keep_valid_json_and_order(
                n in 0..7usize,
                style in 0..4usize,
                ops in proptest::collection::vec(op(), 0..10),
            ) {
                let (open, sep, colon, close) = [
                    ("{", ",", ":", "}"),
                    ("{ ", ", ", ": ", " }"),
                    ("{\n  ", ",\n  ", ": ", "\n}"),
                    ("{\t", " ,\t", " : ", "\t}"),
                ][style];
                let body: Vec<String> =
                    (0..n).map(|i| format!("\"k{i}\"{colon}[{i}]")).collect();
                let text = format!("{open}{}{close}", body.join(sep));
                let root = parse(&text).unwrap();
                // The model: the old members (kept or not, with their values), then the new
                // ones in the order they were first set since their last removal.
                let mut old: Vec<(bool, String)> = (0..n).map(|i| (true, format!("[{i}]"))).collect();
                let mut new: Vec<(usize, String)> = Vec::new();
                let mut e = Edits::default();
                for (remove, k, v) in ops {
                    let key = format!("k{k}");
                    if remove {
                        e.remove_member(&text, &root, &key);
                        match old.get_mut(k) {
                            Some(m) => m.0 = false,
                            None => new.retain(|(x, _)| *x != k),
                        }
                    } else {
                        e.set_member(&text, &root, &key, v.to_string());
                        match old.get_mut(k) {
                            Some(m) => *m = (true, v.to_string()),
                            None => match new.iter_mut().find(|(x, _)| *x == k) {
                                Some(m) => m.1 = v.to_string(),
                                None => new.push((k, v.to_string())),
                            },
                        }
                    }
                }
                let out = e.apply(&text);
                prop_assert!(serde_json::from_str::<serde_json::Value>(&out).is_ok(), "{:?}", out);
                let expect: Vec<(String, String)> = old
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| m.0)
                    .map(|(i, m)| (format!("k{i}"), m.1.clone()))
                    .chain(new.iter().map(|(k, v)| (format!("k{k}"), v.clone())))
                    .collect();
                prop_assert_eq!(members_of(&out), expect, "{:?}", out);
                // Whitespace around the members is the object's own.
                if n > 0 && !members_of(&out).is_empty() {
                    prop_assert!(out.starts_with(open) && out.ends_with(close), "{:?}", out);
                }
            }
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
