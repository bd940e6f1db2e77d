//! Goldens that no case uses any more: the files under the manifest's golden folders (every
//! folder that holds a golden, searched recursively) that look like goldens (`.png`, `.json`,
//! `.glb`, `.gltf`) and that no case names, frames expanded.
//!
//! Whatever a case reads counts as used (its model, pose file and mask too), so a model or pose
//! kept beside the goldens is never listed. Hidden files and folders, and the `--out` folder of
//! evidence, are skipped; symbolic links are not followed.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::manifest::{frame_golden, Case, CaseKind, Manifest};
use crate::frames::{find_clip, FrameError, FrameTimes};
use crate::gltf_io::{load_with, Geometry, GltfError, LoadOptions};

/// Folders nested deeper than this below a golden folder are not searched.
const MAX_DEPTH: usize = 32;

/// The extensions of files that can be goldens.
const GOLDEN_EXTENSIONS: [&str; 4] = ["png", "json", "glb", "gltf"];

/// Why the goldens in use cannot be listed.
#[derive(Debug, thiserror::Error)]
pub enum UnusedError {
    /// A case takes frames `every` so often, and its model does not load to tell how long its
    /// clip is.
    #[error("case {case:?}: the model does not load to expand its frames")]
    Model {
        /// The case.
        case: String,
        /// Why.
        #[source]
        source: GltfError,
    },
    /// A case's frames cannot be expanded.
    #[error("case {case:?}: frames")]
    Frames {
        /// The case.
        case: String,
        /// Why.
        #[source]
        source: FrameError,
    },
    /// A golden folder cannot be read.
    #[error("{}: cannot read the folder", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// Every golden file `case` uses (one per frame of an image case over a clip without `sheet`;
/// a joint case keeps all its frames in one snapshot).
pub fn case_goldens(manifest: &Manifest, case: &Case) -> Result<Vec<PathBuf>, UnusedError> {
    let golden = manifest.dir.join(&case.golden);
    let (Some(spec), Some(animation)) = (case.frame_times(), &case.animation) else {
        return Ok(vec![golden]);
    };
    if case.is_sheet() || case.kind != CaseKind::Image {
        return Ok(vec![golden]);
    }
    let frames = |source| UnusedError::Frames {
        case: case.name.clone(),
        source,
    };
    let times = match &spec {
        FrameTimes::List(_) => spec.resolve(0.0).map_err(frames)?,
        _ => {
            let options = LoadOptions {
                geometry: Geometry::Skip,
                ..LoadOptions::default()
            };
            let file = load_with(&manifest.dir.join(&case.model), &options).map_err(|source| {
                UnusedError::Model {
                    case: case.name.clone(),
                    source,
                }
            })?;
            let clip = find_clip(&file.rig, animation).map_err(frames)?;
            spec.resolve(file.rig.animations[clip].duration())
                .map_err(frames)?
        }
    };
    Ok(times.iter().map(|&t| frame_golden(&golden, t)).collect())
}

/// A path made absolute and resolved through links when it exists, for comparing.
fn key(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// The golden-like files under the manifest's golden folders that no case uses, sorted.
/// `out` (the evidence folder) is skipped.
pub fn unused_goldens(
    manifest: &Manifest,
    out: Option<&Path>,
) -> Result<Vec<PathBuf>, UnusedError> {
    let mut used = BTreeSet::new();
    let mut folders = BTreeSet::new();
    for case in &manifest.cases {
        for g in case_goldens(manifest, case)? {
            if let Some(parent) = g.parent() {
                folders.insert(key(if parent.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    parent
                }));
            }
            used.insert(key(&g));
        }
        for input in [Some(&case.model), case.pose.as_ref(), case.mask.as_ref()]
            .into_iter()
            .flatten()
        {
            used.insert(key(&manifest.dir.join(input)));
        }
    }
    // A folder inside another golden folder is searched with it.
    let roots: Vec<&PathBuf> = folders
        .iter()
        .filter(|f| !folders.iter().any(|o| o != *f && f.starts_with(o)))
        .collect();
    let skip = out.map(key);
    let mut unused = Vec::new();
    for root in roots {
        walk(root, 0, skip.as_deref(), &used, &mut unused)?;
    }
    unused.sort();
    Ok(unused)
}

fn walk(
    dir: &Path,
    depth: usize,
    skip: Option<&Path>,
    used: &BTreeSet<PathBuf>,
    unused: &mut Vec<PathBuf>,
) -> Result<(), UnusedError> {
    if depth > MAX_DEPTH || skip == Some(dir) {
        return Ok(());
    }
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        // A golden folder that does not exist yet holds nothing unused.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(UnusedError::Folder {
                path: dir.to_path_buf(),
                source,
            })
        }
    };
    let mut paths: Vec<(PathBuf, std::fs::FileType)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| UnusedError::Folder {
            path: dir.to_path_buf(),
            source,
        })?;
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        if let Ok(kind) = entry.file_type() {
            paths.push((entry.path(), kind));
        }
    }
    paths.sort_by(|a, b| a.0.cmp(&b.0));
    for (path, kind) in paths {
        if kind.is_dir() {
            walk(&path, depth + 1, skip, used, unused)?;
        } else if kind.is_file() && is_golden_like(&path) && !used.contains(&key(&path)) {
            unused.push(path);
        }
    }
    Ok(())
}

/// Lint lists are text files: only those named like one (`NAME.lint.txt`) look like goldens,
/// not every note.
const LINT_SUFFIX: &str = ".lint.txt";

fn is_golden_like(path: &Path) -> bool {
    let lint = path
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.to_ascii_lowercase().ends_with(LINT_SUFFIX));
    lint || path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| GOLDEN_EXTENSIONS.iter().any(|g| e.eq_ignore_ascii_case(g)))
}
