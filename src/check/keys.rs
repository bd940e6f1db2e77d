//! Every key a manifest takes, in one table: where it may be written (a case only, or also
//! `[defaults]`) and which kinds of case it goes with. The manifest is checked against the table
//! before it is deserialised, so a mistyped key is reported where it is written, with the
//! closest known keys, and a key of another kind of case is refused at its line.
//!
//! A new key is a field of [`super::manifest::Case`] or [`super::settings::CaseSettings`] and one
//! line here (a unit test checks that every key of the table is one the types read).

use std::fmt;

use super::locate::{KeyAt, Locator};
use super::manifest::CaseKind;
use crate::closest::typo_distance;

/// The kinds of case a key goes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Kinds(u8);

impl Kinds {
    const IMAGE: Kinds = Kinds(1);
    const JOINTS: Kinds = Kinds(2);
    const RIG: Kinds = Kinds(4);
    const LINT: Kinds = Kinds(8);
    /// Joint and rig cases.
    const NUMERIC: Kinds = Kinds(2 | 4);
    /// Image and joint cases (what poses).
    const POSED: Kinds = Kinds(1 | 2);
    const ALL: Kinds = Kinds(1 | 2 | 4 | 8);

    fn has(self, kind: CaseKind) -> bool {
        let bit = match kind {
            CaseKind::Image => Self::IMAGE.0,
            CaseKind::Joints => Self::JOINTS.0,
            CaseKind::Rig => Self::RIG.0,
            CaseKind::Lint => Self::LINT.0,
        };
        self.0 & bit != 0
    }

    /// The kinds in words, for messages: `image`, `joints and rig`.
    pub(super) fn describe(self) -> &'static str {
        match self.0 {
            1 => "image",
            2 => "joints",
            4 => "rig",
            3 => "image and joints",
            5 => "image and rig",
            6 => "joints and rig",
            7 => "image, joints and rig",
            8 => "lint",
            _ => "all",
        }
    }
}

/// One key of a manifest.
#[derive(Debug, Clone, Copy)]
pub(super) struct Key {
    /// The key as written.
    pub name: &'static str,
    /// Whether `[defaults]` may give it for every case (settings), or only a case (its own).
    pub in_defaults: bool,
    /// The kinds of case it goes with (`[defaults]` may hold keys of every kind).
    pub kinds: Kinds,
}

const fn own(name: &'static str, kinds: Kinds) -> Key {
    Key {
        name,
        in_defaults: false,
        kinds,
    }
}

const fn setting(name: &'static str, kinds: Kinds) -> Key {
    Key {
        name,
        in_defaults: true,
        kinds,
    }
}

/// Every key of a case, and of `[defaults]` (the settings).
pub(super) const KEYS: &[Key] = &[
    // A case's own keys.
    own("name", Kinds::ALL),
    own("kind", Kinds::ALL),
    own("model", Kinds::ALL),
    own("golden", Kinds::ALL),
    own("pose", Kinds::POSED),
    own("animation", Kinds::POSED),
    own("frames", Kinds::POSED),
    own("every", Kinds::POSED),
    own("sheet", Kinds::IMAGE),
    own("columns", Kinds::IMAGE),
    own("ignore", Kinds::IMAGE),
    own("mask", Kinds::IMAGE),
    own("random_poses", Kinds::RIG),
    own("seed", Kinds::RIG),
    // Settings, in a case or in [defaults]: the view (as `rigpose render` takes it)...
    setting("size", Kinds::IMAGE),
    setting("view", Kinds::IMAGE),
    setting("yaw", Kinds::IMAGE),
    setting("pitch", Kinds::IMAGE),
    setting("ortho", Kinds::IMAGE),
    setting("fov", Kinds::IMAGE),
    setting("ssaa", Kinds::IMAGE),
    setting("background", Kinds::IMAGE),
    setting("grid", Kinds::IMAGE),
    setting("skeleton", Kinds::IMAGE),
    setting("framing", Kinds::IMAGE),
    setting("camera", Kinds::IMAGE),
    setting("targets", Kinds::IMAGE),
    setting("humanoid", Kinds::ALL),
    // ...and the comparison.
    setting("threshold", Kinds::IMAGE),
    setting("max_diff_pixels", Kinds::IMAGE),
    setting("max_diff_percent", Kinds::IMAGE),
    setting("include_aa", Kinds::IMAGE),
    setting("max_channel_delta", Kinds::IMAGE),
    setting("position_tolerance", Kinds::NUMERIC),
    setting("rotation_tolerance_deg", Kinds::NUMERIC),
    setting("weight_tolerance", Kinds::RIG),
    setting("max_influences", Kinds::LINT),
];

/// The top-level keys.
const TOP_KEYS: &[&str] = &["defaults", "case"];

/// The key named `name`, if the table has it.
fn key(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.name == name)
}

/// Where a key was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeyPlace {
    /// The top level.
    Top,
    /// `[defaults]`.
    Defaults,
    /// A case, by its name (or `case[N]` when it has none).
    Case(String),
}

impl fmt::Display for KeyPlace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KeyPlace::Top => Ok(()),
            KeyPlace::Defaults => f.write_str(" in [defaults]"),
            KeyPlace::Case(name) => write!(f, " in {name}"),
        }
    }
}

/// A key the manifest does not take there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownKey {
    /// The key as written.
    pub key: String,
    /// Where.
    pub place: KeyPlace,
    /// Line and column of the key.
    pub at: Option<(usize, usize)>,
    /// The closest known keys, nearest first.
    pub closest: Vec<&'static str>,
    /// Whether the closest keys are near enough to be what was meant.
    pub near: bool,
}

impl fmt::Display for UnknownKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.place == KeyPlace::Defaults && key(&self.key).is_some() {
            return write!(
                f,
                "{:?} goes in a [[case]], not in [defaults] (it is a case's own key)",
                self.key
            );
        }
        write!(f, "unknown key {:?}{}", self.key, self.place)?;
        let quoted: Vec<String> = self.closest.iter().map(|k| format!("{k:?}")).collect();
        match (self.near, quoted.len()) {
            (_, 0) => Ok(()),
            (true, _) => write!(f, "; did you mean {}?", quoted.join(" or ")),
            (false, _) => write!(f, "; closest: {}", self.closest.join(", ")),
        }
    }
}

/// The first key of the manifest that is not in the table for its place (the top level,
/// `[defaults]`, a case), in the order written. `None` when the text is no TOML (the
/// deserialiser reports that).
pub(super) fn unknown_key(locator: &Locator) -> Option<UnknownKey> {
    let unknown = |k: &KeyAt, place: KeyPlace, candidates: Vec<&'static str>| {
        let (closest, near) = closest_keys(&k.key, &candidates);
        UnknownKey {
            key: k.key.clone(),
            place,
            at: k.at,
            closest,
            near,
        }
    };
    for k in locator.top_keys() {
        if !TOP_KEYS.contains(&k.key.as_str()) {
            return Some(unknown(&k, KeyPlace::Top, TOP_KEYS.to_vec()));
        }
    }
    let settings: Vec<&'static str> = KEYS
        .iter()
        .filter(|k| k.in_defaults)
        .map(|k| k.name)
        .collect();
    for k in locator.defaults_keys() {
        if !settings.contains(&k.key.as_str()) {
            return Some(unknown(&k, KeyPlace::Defaults, settings));
        }
    }
    let all: Vec<&'static str> = KEYS.iter().map(|k| k.name).collect();
    for (index, case) in locator.cases().into_iter().enumerate() {
        let name = case
            .name
            .map_or_else(|| format!("case[{index}]"), |n| format!("case {n:?}"));
        if let Some(k) = case.keys.iter().find(|k| key(&k.key).is_none()) {
            return Some(unknown(k, KeyPlace::Case(name), all));
        }
    }
    None
}

/// The first key of case `index` that does not go with its kind, and the kinds it goes with.
pub(super) fn key_of_another_kind(
    locator: &Locator,
    index: usize,
    kind: CaseKind,
) -> Option<(&'static str, Kinds)> {
    let cases = locator.cases();
    let case = cases.get(index)?;
    case.keys
        .iter()
        .filter_map(|k| key(&k.key))
        .find(|k| !k.kinds.has(kind))
        .map(|k| (k.name, k.kinds))
}

/// The known keys closest to `name` (by edit distance, a swap of neighbours one edit, ignoring
/// case), and whether they are
/// near enough to be a typo of it: the nearest ones (up to three, ties included) when within a
/// third of the name's length (at least 1), else the three nearest.
fn closest_keys(name: &str, candidates: &[&'static str]) -> (Vec<&'static str>, bool) {
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, &'static str)> = candidates
        .iter()
        .map(|c| (typo_distance(&lower, c), *c))
        .collect();
    scored.sort();
    let Some(&(best, _)) = scored.first() else {
        return (Vec::new(), false);
    };
    if best <= (name.chars().count() / 3).max(1) {
        let near = scored.iter().take_while(|s| s.0 == best).take(3);
        (near.map(|s| s.1).collect(), true)
    } else {
        (scored.iter().take(3).map(|s| s.1).collect(), false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_unknown(text: &str) -> Option<String> {
        unknown_key(&Locator::new(text)).map(|u| {
            let (l, c) = u.at.unwrap();
            format!("{l}:{c}: {u}")
        })
    }

    #[test]
    fn unknown_keys_are_found_where_written_with_the_closest_known_keys() {
        let case = "[[case]]\nname = \"wave\"\nmodel = \"m.glb\"\ngolden = \"g.png\"\n";
        assert_eq!(
            first_unknown(&format!("{case}yew = 30\n")).as_deref(),
            Some("5:1: unknown key \"yew\" in case \"wave\"; did you mean \"yaw\"?")
        );
        assert_eq!(
            first_unknown("[default]\nsize = [1, 1]\n").as_deref(),
            Some("1:2: unknown key \"default\"; did you mean \"defaults\"?")
        );
        assert_eq!(
            first_unknown("[defaults]\n  Skeleton = true\n").as_deref(),
            Some("2:3: unknown key \"Skeleton\" in [defaults]; did you mean \"skeleton\"?")
        );
        assert_eq!(
            first_unknown("[defaults]\nname = \"x\"\n").as_deref(),
            Some("2:1: \"name\" goes in a [[case]], not in [defaults] (it is a case's own key)")
        );
        // Far from every key: the three closest, not a guess.
        let far = first_unknown(&format!("{case}colour_scheme = 1\n")).unwrap();
        assert!(
            far.starts_with("5:1: unknown key \"colour_scheme\" in case \"wave\"; closest: "),
            "{far}"
        );
        // Inline tables, dotted keys and a case without a name.
        assert_eq!(
            first_unknown("case = [{ name = \"a\" }, { model = \"m\", gird = true }]\n").as_deref(),
            Some("1:40: unknown key \"gird\" in case[1]; did you mean \"grid\"?")
        );
        let dotted = first_unknown(&format!("{case}colour.red = 1\n")).unwrap();
        assert!(
            dotted.starts_with("5:1: unknown key \"colour\" in case \"wave\""),
            "{dotted}"
        );
        for ok in [
            case.to_string(),
            format!("[defaults]\nhumanoid = \"m.toml\"\n{case}"),
        ] {
            assert_eq!(first_unknown(&ok), None, "{ok}");
        }
    }

    #[test]
    fn every_key_of_the_table_is_read_by_the_manifest_types() {
        // A key the types did not read would be refused as unknown by serde; a value of the
        // wrong type instead says what it expected.
        let base = [
            ("name", "\"a\""),
            ("model", "\"m.glb\""),
            ("golden", "\"g.png\""),
        ];
        for k in KEYS {
            let mut case = String::from("[[case]]\n");
            for (b, v) in base.iter().filter(|(b, _)| *b != k.name) {
                case += &format!("{b} = {v}\n");
            }
            let text = format!("{case}{} = [1, \"a\"]\n", k.name);
            let e = toml::from_str::<super::super::Manifest>(&text).unwrap_err();
            assert!(!e.message().contains("unknown field"), "{}: {e}", k.name);
            if k.in_defaults {
                let text = format!("[defaults]\n{} = [1, \"a\"]\n", k.name);
                let e = toml::from_str::<super::super::Manifest>(&text).unwrap_err();
                assert!(!e.message().contains("unknown field"), "{}: {e}", k.name);
            }
        }
    }
}
