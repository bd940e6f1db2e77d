//! The manifest's TOML shape, and its checks when it is read.

use std::path::{Component, Path, PathBuf};

use serde::Deserialize;

use super::settings::{settings, CaseSettings, SettingsError};

/// One case as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Unique name.
    pub name: String,
    /// Model path.
    pub model: PathBuf,
    /// Pose file path (default: the rest pose).
    pub pose: Option<PathBuf>,
    /// Golden PNG path.
    pub golden: PathBuf,
    /// Per-case settings over the defaults.
    #[serde(flatten)]
    pub settings: CaseSettings,
}

/// The manifest file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Settings for every case.
    #[serde(default)]
    pub defaults: CaseSettings,
    /// The cases.
    #[serde(rename = "case", default)]
    pub cases: Vec<Case>,
    /// The manifest's folder (paths are relative to it).
    #[serde(skip)]
    pub dir: PathBuf,
}

/// A manifest that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file cannot be read.
    #[error("{}: cannot read", path.display())]
    Read {
        /// The manifest.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML, or not a manifest's shape.
    #[error("{}: {}{message}", path.display(), at.map_or(String::new(), |(l, c)| format!("line {l}, column {c}: ")))]
    Syntax {
        /// The manifest.
        path: PathBuf,
        /// Line and column, when the parser knows them.
        at: Option<(usize, usize)>,
        /// What is wrong.
        message: String,
    },
    /// No `[[case]]`.
    #[error("{}: the manifest has no [[case]]", path.display())]
    NoCases {
        /// The manifest.
        path: PathBuf,
    },
    /// Two cases share a name.
    #[error("{}: case[{index}]: the name {name:?} is used twice", path.display())]
    DuplicateName {
        /// The manifest.
        path: PathBuf,
        /// The second case's position.
        index: usize,
        /// The name.
        name: String,
    },
    /// A golden outside the manifest's folder.
    #[error("{}: case {case:?}: golden {}: must be a relative path inside the manifest's folder (no leading / and no ..)", path.display(), golden.display())]
    GoldenOutside {
        /// The manifest.
        path: PathBuf,
        /// The case.
        case: String,
        /// The golden as written.
        golden: PathBuf,
    },
    /// Settings that cannot be used, in `[defaults]` (`case` is `None`) or a case.
    #[error("{}: {}", path.display(), case.as_ref().map_or("defaults".to_string(), |c| format!("case {c:?}")))]
    Settings {
        /// The manifest.
        path: PathBuf,
        /// The case, or `None` for `[defaults]`.
        case: Option<String>,
        /// What is wrong.
        #[source]
        problem: SettingsError,
    },
}

/// Whether `golden` is a relative path that stays inside its base folder.
fn stays_inside(golden: &Path) -> bool {
    golden
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
        && golden
            .components()
            .any(|c| matches!(c, Component::Normal(_)))
}

/// Reads and checks a manifest; errors name the line and column, or the case and key.
pub fn load_manifest(path: &Path) -> Result<Manifest, ManifestError> {
    let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut manifest: Manifest = toml::from_str(&text).map_err(|e| ManifestError::Syntax {
        path: path.to_path_buf(),
        at: e.span().map(|s| line_column(&text, s.start)),
        message: e.message().to_string(),
    })?;
    manifest.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let bad_settings = |case: Option<&Case>, problem| ManifestError::Settings {
        path: path.to_path_buf(),
        case: case.map(|c| c.name.clone()),
        problem,
    };
    settings(&manifest.defaults, &CaseSettings::default()).map_err(|p| bad_settings(None, p))?;
    if manifest.cases.is_empty() {
        return Err(ManifestError::NoCases {
            path: path.to_path_buf(),
        });
    }
    let mut seen = std::collections::HashSet::new();
    for (i, c) in manifest.cases.iter().enumerate() {
        if !seen.insert(c.name.as_str()) {
            return Err(ManifestError::DuplicateName {
                path: path.to_path_buf(),
                index: i,
                name: c.name.clone(),
            });
        }
        if !stays_inside(&c.golden) {
            return Err(ManifestError::GoldenOutside {
                path: path.to_path_buf(),
                case: c.name.clone(),
                golden: c.golden.clone(),
            });
        }
        settings(&manifest.defaults, &c.settings).map_err(|p| bad_settings(Some(c), p))?;
    }
    Ok(manifest)
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goldens_must_stay_inside_the_manifests_folder() {
        for ok in ["g.png", "golden/g.png", "./golden/g.png"] {
            assert!(stays_inside(Path::new(ok)), "{ok}");
        }
        for bad in ["/tmp/g.png", "../g.png", "golden/../../g.png", "", "."] {
            assert!(!stays_inside(Path::new(bad)), "{bad}");
        }
    }
}
