//! The humanoid map file (`--humanoid MAP.toml`): the user's word on which joint is which bone.
//!
//! ```toml
//! # VRM 1.0 bone = joint name
//! hips = "Root_Pelvis"
//! leftUpperArm = "Arm_Upper.L"
//! leftToes = false          # this rig's toes are not a humanoid bone
//! ```
//!
//! The file overrides what detection found and completes what it missed; `false` removes a
//! detected bone. A `[humanoid]` table holding the same keys is accepted too, so the map can live
//! in a larger TOML file. Joint names are resolved by the caller, which knows the rig's names
//! (and can suggest the closest ones).

use std::path::{Path, PathBuf};

use super::bones::HumanBone;
use crate::closest::edit_distance;

/// One line of a map file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MapFileEntry {
    /// The bone.
    pub bone: HumanBone,
    /// The joint's name, or `None` to remove the bone from the map.
    pub joint: Option<String>,
    /// 1-based line of the entry.
    pub line: usize,
    /// 1-based column of the entry's value.
    pub column: usize,
}

/// A map file that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{column}: {problem}", file.display())]
pub struct MapFileError {
    /// The map file.
    pub file: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub problem: String,
}

/// Parses a map file's text; `file` names it in errors.
pub fn parse_map_file(file: &Path, text: &str) -> Result<Vec<MapFileEntry>, MapFileError> {
    let err = |offset: usize, problem: String| {
        let (line, column) = line_column(text, offset);
        MapFileError {
            file: file.to_path_buf(),
            line,
            column,
            problem,
        }
    };
    let table: toml::Spanned<SpannedTable> = toml::from_str(text).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        err(at, e.message().to_string())
    })?;
    let mut members = table.into_inner().0;
    if let Some(pos) = members.iter().position(|(k, _)| k.get_ref() == "humanoid") {
        let (key, value) = members.remove(pos);
        if !members.is_empty() {
            let (k, _) = &members[0];
            return Err(err(
                k.span().start,
                format!(
                    "{:?}: put every bone either in [humanoid] or at the top level, not both",
                    k.get_ref()
                ),
            ));
        }
        match value.into_inner() {
            Member::Table(t) => members = t.0,
            _ => return Err(err(key.span().start, "`humanoid` must be a table".into())),
        }
    }
    let mut out: Vec<MapFileEntry> = Vec::new();
    for (key, value) in members {
        let name = key.get_ref().as_str();
        let bone = HumanBone::from_name(name).ok_or_else(|| {
            err(
                key.span().start,
                format!(
                    "{name:?} is not a VRM 1.0 humanoid bone{}",
                    closest_bone(name).map_or(String::new(), |c| format!(" (did you mean {c:?}?)"))
                ),
            )
        })?;
        let at = value.span().start;
        let joint = match value.into_inner() {
            Member::Name(s) if !s.is_empty() => Some(s),
            Member::Flag(false) => None,
            _ => {
                return Err(err(
                    at,
                    format!("{name}: the value must be a joint name in quotes, or false"),
                ))
            }
        };
        if out.iter().any(|e| e.bone == bone) {
            return Err(err(key.span().start, format!("{name} is given twice")));
        }
        let (line, column) = line_column(text, at);
        out.push(MapFileEntry {
            bone,
            joint,
            line,
            column,
        });
    }
    Ok(out)
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The bone name closest to `name` (case-insensitive edit distance), if reasonably close.
fn closest_bone(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    HumanBone::ALL
        .iter()
        .map(|b| {
            (
                edit_distance(&lower, &b.name().to_ascii_lowercase()),
                b.name(),
            )
        })
        .filter(|&(d, _)| d <= 3.max(name.len() / 3))
        .min()
        .map(|(_, n)| n)
}

/// A TOML table whose keys and values keep their spans, in file order.
struct SpannedTable(Vec<(toml::Spanned<String>, toml::Spanned<Member>)>);

enum Member {
    Name(String),
    Flag(bool),
    Table(SpannedTable),
    Other,
}

impl<'de> serde::Deserialize<'de> for SpannedTable {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = SpannedTable;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of bone = \"joint name\"")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<SpannedTable, A::Error> {
                let mut out = Vec::new();
                while let Some(k) = m.next_key::<toml::Spanned<String>>()? {
                    out.push((k, m.next_value::<toml::Spanned<Member>>()?));
                }
                Ok(SpannedTable(out))
            }
        }
        d.deserialize_map(V)
    }
}

impl<'de> serde::Deserialize<'de> for Member {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Member;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a joint name, false, or a table")
            }
            fn visit_str<E>(self, s: &str) -> Result<Member, E> {
                Ok(Member::Name(s.to_string()))
            }
            fn visit_bool<E>(self, b: bool) -> Result<Member, E> {
                Ok(Member::Flag(b))
            }
            fn visit_i64<E>(self, _: i64) -> Result<Member, E> {
                Ok(Member::Other)
            }
            fn visit_u64<E>(self, _: u64) -> Result<Member, E> {
                Ok(Member::Other)
            }
            fn visit_f64<E>(self, _: f64) -> Result<Member, E> {
                Ok(Member::Other)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<Member, A::Error> {
                while s.next_element::<serde::de::IgnoredAny>()?.is_some() {}
                Ok(Member::Other)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<Member, A::Error> {
                let t = <SpannedTable as serde::Deserialize>::deserialize(
                    serde::de::value::MapAccessDeserializer::new(m),
                )?;
                Ok(Member::Table(t))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<MapFileEntry>, MapFileError> {
        parse_map_file(Path::new("map.toml"), text)
    }

    #[test]
    fn entries_keep_their_lines_and_false_removes_a_bone() {
        let e = parse("# map\nhips = \"Root\"\nleftToes = false\n").unwrap();
        assert_eq!(
            e,
            [
                MapFileEntry {
                    bone: HumanBone::Hips,
                    joint: Some("Root".into()),
                    line: 2,
                    column: 8
                },
                MapFileEntry {
                    bone: HumanBone::LeftToes,
                    joint: None,
                    line: 3,
                    column: 12
                }
            ]
        );
        let t = parse("[humanoid]\nhead = \"Kopf\"\n").unwrap();
        assert_eq!(t[0].bone, HumanBone::Head);
        assert_eq!(t[0].line, 2);
    }

    #[test]
    fn mistakes_are_located_and_explained() {
        let e = parse("hips = \"a\"\nleftUperArm = \"b\"\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 1));
        assert!(e.problem.contains("\"leftUpperArm\""), "{}", e.problem);
        let e = parse("hips = 3\n").unwrap_err();
        assert_eq!((e.line, e.column), (1, 8));
        let e = parse("hips = \"a\"\nhips = \"b\"\n").unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        let e = parse("hips = \n").unwrap_err();
        assert_eq!(e.line, 1, "{e}");
        assert!(e.to_string().starts_with("map.toml:1:"), "{e}");
    }
}
