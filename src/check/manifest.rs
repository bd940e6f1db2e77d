//! The manifest's TOML shape, and its checks when it is read.
//!
//! Every check that can be made without rendering is made here, so a bad manifest fails at
//! once with the file, the line and column of the key, the case and what is wrong.

use std::path::{Component, Path, PathBuf};

use serde::Deserialize;

use std::collections::BTreeMap;

use super::camera_keys::case_camera;
use super::keys::{key_of_another_kind, unknown_key, UnknownKey};
use super::locate::Locator;
use super::settings::{
    humanoid_file, joint_tolerance, marks_targets, max_influences, rig_options, settings,
    CaseSettings, SettingsError,
};
use crate::frames::{check_distinct, FrameError, FrameTimes};
use crate::humanoid::{parse_map_file, MapFileEntry};
use crate::image::io::{ImageError, Rgba};
use crate::image::mask::{MaskError, Rect};
use crate::pose_file::NameOrIndex;

/// What a case compares.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseKind {
    /// A render against a golden PNG (the default).
    #[default]
    Image,
    /// Every joint's world transform and the posed bounds against a golden `.json` snapshot.
    Joints,
    /// The model against a golden `.glb` as a rig (joints, binds, weights, posed surface).
    Rig,
    /// The model's `rigpose lint` findings against a golden list of the known ones (`.txt`).
    Lint,
}

impl std::fmt::Display for CaseKind {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            CaseKind::Image => "image",
            CaseKind::Joints => "joints",
            CaseKind::Rig => "rig",
            CaseKind::Lint => "lint",
        })
    }
}

/// One case as written.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Unique name.
    pub name: String,
    /// What the case compares (default `image`).
    #[serde(default)]
    pub kind: CaseKind,
    /// Model path.
    pub model: PathBuf,
    /// Pose file path (default: the rest pose).
    pub pose: Option<PathBuf>,
    /// Golden PNG path. For frames of a clip (without `sheet`) each frame's golden is this
    /// path with `@TIME` before the extension (`walk@0.500.png`).
    pub golden: PathBuf,
    /// The clip to take frames of (name or index); needs `frames` or `every`.
    pub animation: Option<NameOrIndex>,
    /// The times of the frames, in seconds (each finite, ≥ 0, distinct to the millisecond).
    pub frames: Option<Vec<f64>>,
    /// A frame every this many seconds, from 0 to the clip's end (finite, > 0).
    pub every: Option<f64>,
    /// Compare the frames as one contact sheet against one golden (default false).
    pub sheet: Option<bool>,
    /// Cells per row of the contact sheet (≥ 1; default the smallest square grid).
    pub columns: Option<u32>,
    /// Rig cases: how many seeded random poses both rigs take (default 8; 0 compares the rest
    /// pose only).
    pub random_poses: Option<u32>,
    /// Rig cases: the seed of the random poses (default 1).
    pub seed: Option<u64>,
    /// Rectangles `[x, y, width, height]` (pixels of the case's size) left out of the
    /// comparison.
    #[serde(default)]
    pub ignore: Vec<Vec<i64>>,
    /// A mask image of the case's size, relative to the manifest and inside its folder: its
    /// transparent pixels (alpha 0) are left out of the comparison.
    pub mask: Option<PathBuf>,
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
    /// The humanoid map files the cases name (`humanoid`), by their path under `dir`, read and
    /// parsed when the manifest is loaded.
    #[serde(skip)]
    pub maps: BTreeMap<PathBuf, Vec<MapFileEntry>>,
}

/// `FILE:LINE:COLUMN` when the place is known, else `FILE`.
fn here(path: &Path, at: &Option<(usize, usize)>) -> String {
    match at {
        Some((l, c)) => format!("{}:{l}:{c}", path.display()),
        None => path.display().to_string(),
    }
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
    #[error("{}: {message}", here(path, at))]
    Syntax {
        /// The manifest.
        path: PathBuf,
        /// Line and column, when the parser knows them.
        at: Option<(usize, usize)>,
        /// What is wrong.
        message: String,
    },
    /// A key the manifest does not take where it is written.
    #[error("{}: {key}", here(path, &key.at))]
    UnknownKey {
        /// The manifest.
        path: PathBuf,
        /// The key, where it is and the closest known keys.
        key: Box<UnknownKey>,
    },
    /// No `[[case]]`.
    #[error("{}: the manifest has no [[case]]", path.display())]
    NoCases {
        /// The manifest.
        path: PathBuf,
    },
    /// Two cases share a name.
    #[error("{}: case[{index}]: the name {name:?} is used twice", here(path, at))]
    DuplicateName {
        /// The manifest.
        path: PathBuf,
        /// Line and column of the second case's name.
        at: Option<(usize, usize)>,
        /// The second case's position.
        index: usize,
        /// The name.
        name: String,
    },
    /// A golden outside the manifest's folder.
    #[error("{}: case {case:?}: golden {}: must be a relative path inside the manifest's folder (no leading / and no ..)", here(path, at), golden.display())]
    GoldenOutside {
        /// The manifest.
        path: PathBuf,
        /// Line and column of the golden.
        at: Option<(usize, usize)>,
        /// The case.
        case: String,
        /// The golden as written.
        golden: PathBuf,
    },
    /// Settings that cannot be used, in `[defaults]` (`case` is `None`) or a case.
    #[error("{}: {}", here(path, at), case.as_ref().map_or("defaults".to_string(), |c| format!("case {c:?}")))]
    Settings {
        /// The manifest.
        path: PathBuf,
        /// Line and column of the key.
        at: Option<(usize, usize)>,
        /// The case, or `None` for `[defaults]`.
        case: Option<String>,
        /// What is wrong.
        #[source]
        problem: SettingsError,
    },
    /// A case's own keys that cannot be used.
    #[error("{}: case {case:?}", here(path, at))]
    Case {
        /// The manifest.
        path: PathBuf,
        /// Line and column of the key.
        at: Option<(usize, usize)>,
        /// The case.
        case: String,
        /// What is wrong.
        #[source]
        problem: Box<CaseProblem>,
    },
}

/// What is wrong with a case's own keys.
#[derive(Debug, thiserror::Error)]
pub enum CaseProblem {
    /// An `ignore` entry that is not four whole numbers ≥ 0.
    #[error("ignore[{index}] must be [x, y, width, height]: four whole numbers >= 0")]
    IgnoreShape {
        /// The entry.
        index: usize,
    },
    /// An `ignore` rectangle with no area or outside the image.
    #[error("ignore[{index}]")]
    IgnoreRect {
        /// The entry.
        index: usize,
        /// Why.
        #[source]
        problem: MaskError,
    },
    /// A mask outside the manifest's folder.
    #[error("mask {}: must be a relative path inside the manifest's folder (no leading / and no ..)", mask.display())]
    MaskOutside {
        /// The mask as written.
        mask: PathBuf,
    },
    /// A mask image that cannot be read.
    #[error("mask")]
    MaskRead(#[source] ImageError),
    /// `frames` or `every` without `animation`, or `animation` without either.
    #[error("{0}")]
    Frames(&'static str),
    /// Frame times that cannot be used.
    #[error("{key}")]
    FrameTimes {
        /// `frames` or `every`.
        key: &'static str,
        /// Why.
        #[source]
        problem: FrameError,
    },
    /// `targets` on a case that takes frames of a clip.
    #[error("targets marks the IK goals of one pose; it does not go with frames or every")]
    TargetsOnFrames,
    /// A key that does not go with the case's kind.
    #[error("{key} goes with {goes_with} cases, not {kind} ones")]
    Kind {
        /// The key.
        key: &'static str,
        /// The kinds it goes with.
        goes_with: &'static str,
        /// The case's kind.
        kind: CaseKind,
    },
    /// A golden whose extension does not fit the case's kind.
    #[error("golden {}: a {kind} case's golden must end in .{extension}", golden.display())]
    GoldenExtension {
        /// The golden.
        golden: PathBuf,
        /// The case's kind.
        kind: CaseKind,
        /// The extension it needs.
        extension: &'static str,
    },
    /// A mask image of another size than the case's images.
    #[error("mask {}", mask.display())]
    MaskSize {
        /// The mask's path.
        mask: PathBuf,
        /// Why.
        #[source]
        problem: MaskError,
    },
}

/// Whether `path` is a relative path that stays inside its base folder.
pub(super) fn stays_inside(path: &Path) -> bool {
    path.components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
        && path.components().any(|c| matches!(c, Component::Normal(_)))
}

/// Reads and checks a manifest; errors name the line and column, the case and the key.
pub fn load_manifest(path: &Path) -> Result<Manifest, ManifestError> {
    let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let locator = Locator::new(&text);
    // Keys first: serde would report a mistyped key in a case at the case's start, and
    // without a hint.
    if let Some(key) = unknown_key(&locator) {
        return Err(ManifestError::UnknownKey {
            path: path.to_path_buf(),
            key: Box::new(key),
        });
    }
    let mut manifest: Manifest = toml::from_str(&text).map_err(|e| ManifestError::Syntax {
        path: path.to_path_buf(),
        at: e.span().map(|s| super::locate::line_column(&text, s.start)),
        message: e.message().to_string(),
    })?;
    manifest.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let bad_defaults = |problem: SettingsError| ManifestError::Settings {
        path: path.to_path_buf(),
        at: locator.defaults_key(problem.key()),
        case: None,
        problem,
    };
    settings(&manifest.defaults, &CaseSettings::default()).map_err(bad_defaults)?;
    case_camera(&manifest.defaults, &CaseSettings::default()).map_err(bad_defaults)?;
    if let Some(file) = &manifest.defaults.humanoid {
        read_map(&mut manifest.maps, &manifest.dir, file).map_err(bad_defaults)?;
    }
    if manifest.cases.is_empty() {
        return Err(ManifestError::NoCases {
            path: path.to_path_buf(),
        });
    }
    let mut seen = std::collections::HashSet::new();
    let mut maps = std::mem::take(&mut manifest.maps);
    for (i, c) in manifest.cases.iter().enumerate() {
        let at = |key: &str| locator.case_key(i, key);
        if !seen.insert(c.name.as_str()) {
            return Err(ManifestError::DuplicateName {
                path: path.to_path_buf(),
                at: at("name"),
                index: i,
                name: c.name.clone(),
            });
        }
        if !stays_inside(&c.golden) {
            return Err(ManifestError::GoldenOutside {
                path: path.to_path_buf(),
                at: at("golden"),
                case: c.name.clone(),
                golden: c.golden.clone(),
            });
        }
        let bad_case = |(key, problem): (&str, CaseProblem)| ManifestError::Case {
            path: path.to_path_buf(),
            at: at(key),
            case: c.name.clone(),
            problem: Box::new(problem),
        };
        if let Some((key, kinds)) = key_of_another_kind(&locator, i, c.kind) {
            let problem = CaseProblem::Kind {
                key,
                goes_with: kinds.describe(),
                kind: c.kind,
            };
            return Err(bad_case((key, problem)));
        }
        let bad_settings = |problem: SettingsError| ManifestError::Settings {
            path: path.to_path_buf(),
            at: at(problem.key()),
            case: Some(c.name.clone()),
            problem,
        };
        let (options, _) = settings(&manifest.defaults, &c.settings).map_err(bad_settings)?;
        joint_tolerance(&manifest.defaults, &c.settings).map_err(bad_settings)?;
        rig_options(&manifest.defaults, &c.settings).map_err(bad_settings)?;
        max_influences(&manifest.defaults, &c.settings).map_err(bad_settings)?;
        if let Some(file) = &c.settings.humanoid {
            read_map(&mut maps, &manifest.dir, file).map_err(bad_settings)?;
        }
        case_camera(&manifest.defaults, &c.settings).map_err(bad_settings)?;
        if c.kind == CaseKind::Image
            && marks_targets(&manifest.defaults, &c.settings)
            && c.frame_times().is_some()
        {
            return Err(bad_case(("targets", CaseProblem::TargetsOnFrames)));
        }
        check_case(&manifest.dir, c, (options.width, options.height)).map_err(bad_case)?;
    }
    manifest.maps = maps;
    Ok(manifest)
}

/// Reads and parses the map file `file` (relative to `dir`) into `maps`, once.
fn read_map(
    maps: &mut BTreeMap<PathBuf, Vec<MapFileEntry>>,
    dir: &Path,
    file: &Path,
) -> Result<(), SettingsError> {
    let path = dir.join(file);
    if maps.contains_key(&path) {
        return Ok(());
    }
    // A regular file only (a FIFO would block, a device never end), as much as it holds.
    let unreadable = |message: String| SettingsError::MapRead {
        path: path.clone(),
        message,
    };
    let bytes =
        crate::gltf_io::read_regular(&path, u64::MAX).map_err(|e| unreadable(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| unreadable("not UTF-8 text".into()))?;
    let entries = parse_map_file(&path, &text).map_err(|e| SettingsError::MapFile(Box::new(e)))?;
    maps.insert(path, entries);
    Ok(())
}

impl Manifest {
    /// The humanoid map file of `case` (its `humanoid`, else the defaults'), resolved under the
    /// manifest's folder, with its entries: parsed when the manifest was loaded, or now.
    pub(super) fn map_file(
        &self,
        case: &Case,
    ) -> Result<Option<(PathBuf, Vec<MapFileEntry>)>, SettingsError> {
        let Some(file) = humanoid_file(&self.defaults, &case.settings) else {
            return Ok(None);
        };
        let path = self.dir.join(file);
        if let Some(entries) = self.maps.get(&path) {
            return Ok(Some((path, entries.clone())));
        }
        let mut maps = BTreeMap::new();
        read_map(&mut maps, &self.dir, file)?;
        Ok(maps.pop_first())
    }
}

impl Case {
    /// The frames the case takes of its clip, or `None` for a single pose.
    pub fn frame_times(&self) -> Option<FrameTimes> {
        match (&self.frames, self.every) {
            (Some(t), _) => Some(FrameTimes::List(t.iter().map(|&x| x as f32).collect())),
            (None, Some(step)) => Some(FrameTimes::Every(step as f32)),
            (None, None) => None,
        }
    }

    /// Whether the case's frames are compared as one contact sheet.
    pub fn is_sheet(&self) -> bool {
        self.sheet.unwrap_or(false)
    }
}

/// The golden of the frame at `time` of a case whose golden is `golden`: `walk.png` →
/// `walk@0.500.png`.
pub fn frame_golden(golden: &Path, time: f32) -> PathBuf {
    let stem = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let label = crate::frames::frame_label(time);
    let name = match golden.extension() {
        Some(ext) => format!("{stem}@{label}.{}", ext.to_string_lossy()),
        None => format!("{stem}@{label}"),
    };
    golden.with_file_name(name)
}

/// The most random poses a rig case may take.
const MAX_RANDOM_POSES: u32 = 1000;

/// The number of random poses, and the golden's extension for the case's kind (the keys that
/// go with other kinds were refused from the manifest's text).
fn check_kind(c: &Case) -> Result<(), (&'static str, CaseProblem)> {
    if c.random_poses.is_some_and(|n| n > MAX_RANDOM_POSES) {
        return Err((
            "random_poses",
            CaseProblem::Frames("random_poses must be at most 1000"),
        ));
    }
    let extension = match c.kind {
        CaseKind::Image => return Ok(()),
        CaseKind::Joints => "json",
        CaseKind::Rig => "glb",
        CaseKind::Lint => "txt",
    };
    let fits = c
        .golden
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(extension));
    if fits {
        Ok(())
    } else {
        Err((
            "golden",
            CaseProblem::GoldenExtension {
                golden: c.golden.clone(),
                kind: c.kind,
                extension,
            },
        ))
    }
}

/// The checks of `animation`, `frames`, `every`, `sheet` and `columns`.
fn check_frames(c: &Case) -> Result<(), (&'static str, CaseProblem)> {
    let frames = c.frames.is_some() || c.every.is_some();
    match (&c.animation, frames) {
        (Some(_), false) => {
            return Err((
                "animation",
                CaseProblem::Frames("animation needs frames = [t, …] or every = seconds"),
            ))
        }
        (None, true) => {
            let key = if c.frames.is_some() {
                "frames"
            } else {
                "every"
            };
            return Err((key, CaseProblem::Frames("frames and every need animation")));
        }
        _ => {}
    }
    if c.frames.is_some() && c.every.is_some() {
        return Err((
            "every",
            CaseProblem::Frames("frames and every cannot both be given"),
        ));
    }
    if let Some(times) = &c.frames {
        // The times are checked as the clip will take them (f32 seconds).
        let listed = FrameTimes::List(times.iter().map(|&x| x as f32).collect());
        let bad = |problem| {
            (
                "frames",
                CaseProblem::FrameTimes {
                    key: "frames",
                    problem,
                },
            )
        };
        let times = listed.resolve(0.0).map_err(bad)?;
        if !c.is_sheet() {
            check_distinct(&times).map_err(bad)?;
        }
    }
    if let Some(step) = c.every {
        if !(step.is_finite() && step > 0.0) {
            let problem = FrameError::Step(step as f32);
            return Err((
                "every",
                CaseProblem::FrameTimes {
                    key: "every",
                    problem,
                },
            ));
        }
        // How many frames that makes depends on the clip's length: checked when the case runs.
    }
    if c.sheet.is_some() && !frames {
        return Err(("sheet", CaseProblem::Frames("sheet needs frames or every")));
    }
    if c.columns.is_some() && !c.is_sheet() {
        return Err(("columns", CaseProblem::Frames("columns needs sheet = true")));
    }
    if c.columns == Some(0) {
        return Err(("columns", CaseProblem::Frames("columns must be at least 1")));
    }
    Ok(())
}

/// The checks of a case's own keys; an error gives the key it is about.
fn check_case(
    dir: &Path,
    c: &Case,
    (width, height): (u32, u32),
) -> Result<(), (&'static str, CaseProblem)> {
    check_kind(c)?;
    check_frames(c)?;
    ignore_rects(c, width, height).map_err(|p| ("ignore", p))?;
    if let Some(file) = mask_path(dir, c).map_err(|p| ("mask", p))? {
        let (w, h) = Rgba::dimensions(&file).map_err(|e| ("mask", CaseProblem::MaskRead(e)))?;
        if (w, h) != (width, height) {
            let problem = MaskError::Size {
                mask_width: w,
                mask_height: h,
                image_width: width,
                image_height: height,
            };
            return Err((
                "mask",
                CaseProblem::MaskSize {
                    mask: file,
                    problem,
                },
            ));
        }
    }
    Ok(())
}

/// The case's `ignore` rectangles, each four numbers ≥ 0 lying inside a `width × height` image.
pub(super) fn ignore_rects(c: &Case, width: u32, height: u32) -> Result<Vec<Rect>, CaseProblem> {
    c.ignore
        .iter()
        .enumerate()
        .map(|(index, v)| {
            let n = |k: usize| v.get(k).and_then(|&x| u32::try_from(x).ok());
            let rect = match (v.len(), n(0), n(1), n(2), n(3)) {
                (4, Some(x), Some(y), Some(w), Some(h)) => Rect {
                    x,
                    y,
                    width: w,
                    height: h,
                },
                _ => return Err(CaseProblem::IgnoreShape { index }),
            };
            rect.check_inside(width, height)
                .map_err(|problem| CaseProblem::IgnoreRect { index, problem })?;
            Ok(rect)
        })
        .collect()
}

/// The case's mask image, resolved in the manifest's folder `dir` (it must stay inside).
pub(super) fn mask_path(dir: &Path, c: &Case) -> Result<Option<PathBuf>, CaseProblem> {
    match &c.mask {
        None => Ok(None),
        Some(m) if stays_inside(m) => Ok(Some(dir.join(m))),
        Some(m) => Err(CaseProblem::MaskOutside { mask: m.clone() }),
    }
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
