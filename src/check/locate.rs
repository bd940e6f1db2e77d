//! Lines and columns of manifest keys, so that a value refused after parsing (a rectangle
//! outside the image, a mask of another size) is reported where it is written, as a syntax
//! error is.
//!
//! The manifest is deserialised by serde into its types, which keep no positions; this reads
//! the same text once more with `toml_edit`, which keeps the span of every key and table.

use toml_edit::{ImDocument, InlineTable, Item, Table};

/// A key as written, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct KeyAt {
    /// The key.
    pub key: String,
    /// Its line and column (1-based), when known.
    pub at: Option<(usize, usize)>,
}

/// A case's keys as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct CaseAt {
    /// Its `name`, when that is a string.
    pub name: Option<String>,
    /// Its keys, in the order written.
    pub keys: Vec<KeyAt>,
}

/// A table of the manifest, written as a table or inline.
enum AnyTable<'t> {
    Table(&'t Table),
    Inline(&'t InlineTable),
}

/// Finds keys of `[defaults]` and of `[[case]]` tables in a manifest's text.
pub(super) struct Locator<'a> {
    text: &'a str,
    doc: Option<ImDocument<&'a str>>,
}

impl<'a> Locator<'a> {
    /// A locator over `text` (which serde already parsed).
    pub fn new(text: &'a str) -> Locator<'a> {
        Locator {
            text,
            doc: ImDocument::parse(text).ok(),
        }
    }

    /// The line and column (1-based) of byte `offset`.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        line_column(self.text, offset)
    }

    /// The top-level keys, in the order written.
    pub fn top_keys(&self) -> Vec<KeyAt> {
        self.doc
            .as_ref()
            .map_or(Vec::new(), |d| self.keys(AnyTable::Table(d.as_table())))
    }

    /// The keys of `[defaults]`, in the order written (none when it is not a table).
    pub fn defaults_keys(&self) -> Vec<KeyAt> {
        let Some(defaults) = self.doc.as_ref().and_then(|d| d.as_table().get("defaults")) else {
            return Vec::new();
        };
        match defaults {
            Item::Table(t) => self.keys(AnyTable::Table(t)),
            Item::Value(v) => v
                .as_inline_table()
                .map_or(Vec::new(), |t| self.keys(AnyTable::Inline(t))),
            _ => Vec::new(),
        }
    }

    /// The keys of every case (those written as tables, `[[case]]` or inline), in order.
    pub fn cases(&self) -> Vec<CaseAt> {
        let Some(case) = self.doc.as_ref().and_then(|d| d.as_table().get("case")) else {
            return Vec::new();
        };
        let tables: Vec<AnyTable> = match case {
            Item::ArrayOfTables(cases) => cases.iter().map(AnyTable::Table).collect(),
            Item::Value(v) => v.as_array().map_or(Vec::new(), |a| {
                a.iter()
                    .filter_map(|v| v.as_inline_table().map(AnyTable::Inline))
                    .collect()
            }),
            _ => Vec::new(),
        };
        tables
            .into_iter()
            .map(|t| {
                let name = match &t {
                    AnyTable::Table(t) => t.get("name").and_then(Item::as_str),
                    AnyTable::Inline(t) => t.get("name").and_then(|v| v.as_str()),
                };
                CaseAt {
                    name: name.map(str::to_string),
                    keys: self.keys(t),
                }
            })
            .collect()
    }

    /// The keys of a table, in the order written, with where each is.
    fn keys(&self, table: AnyTable) -> Vec<KeyAt> {
        let at = |span: Option<std::ops::Range<usize>>| span.map(|s| self.line_column(s.start));
        match table {
            AnyTable::Table(t) => t
                .iter()
                .map(|(k, _)| KeyAt {
                    key: k.to_string(),
                    at: at(t.key(k).and_then(|k| k.span())),
                })
                .collect(),
            AnyTable::Inline(t) => t
                .iter()
                .map(|(k, _)| KeyAt {
                    key: k.to_string(),
                    at: at(t.key(k).and_then(|k| k.span())),
                })
                .collect(),
        }
    }

    /// Where `key` of case `index` is written, else where the case starts.
    pub fn case_key(&self, index: usize, key: &str) -> Option<(usize, usize)> {
        let case = self.doc.as_ref()?.as_table().get("case")?;
        let span = match case {
            Item::ArrayOfTables(cases) => table_key(cases.get(index)?, key),
            Item::Value(v) => {
                let table = v.as_array()?.get(index)?.as_inline_table()?;
                table
                    .key(key)
                    .and_then(|k| k.span())
                    .or_else(|| table.span())
            }
            _ => None,
        }?;
        Some(self.line_column(span.start))
    }

    /// Where `key` of `[defaults]` is written, else where the table starts.
    pub fn defaults_key(&self, key: &str) -> Option<(usize, usize)> {
        let defaults = self.doc.as_ref()?.as_table().get("defaults")?;
        let span = match defaults {
            Item::Table(t) => table_key(t, key),
            Item::Value(v) => {
                let t = v.as_inline_table()?;
                t.key(key).and_then(|k| k.span()).or_else(|| t.span())
            }
            _ => None,
        }?;
        Some(self.line_column(span.start))
    }
}

fn table_key(table: &Table, key: &str) -> Option<std::ops::Range<usize>> {
    table
        .key(key)
        .and_then(|k| k.span())
        .or_else(|| table.span())
}

/// The line and column (1-based, columns in characters) of byte `offset` of `text`.
pub(super) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_found_in_tables_and_inline_tables() {
        let text = "[defaults]\nsize = [64, 64]\n\n[[case]]\nname = \"a\"\n\n[[case]]\nname = \"b\"\n  mask = \"m.png\"\n";
        let l = Locator::new(text);
        assert_eq!(l.defaults_key("size"), Some((2, 1)));
        assert_eq!(l.case_key(1, "mask"), Some((9, 3)));
        // A key the case does not have: where the case's table starts.
        assert_eq!(l.case_key(0, "mask").map(|p| p.0), Some(4));
        assert_eq!(l.case_key(2, "mask"), None);
        let inline = "case = [{ name = \"a\", ignore = [[0, 0, 1, 1]] }]\n";
        assert_eq!(Locator::new(inline).case_key(0, "ignore"), Some((1, 23)));
        assert_eq!(line_column("aé\nb", 4), (2, 1));
    }
}
