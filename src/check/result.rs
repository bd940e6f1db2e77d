//! What a case's run came to, and why a case could not run.

use std::path::PathBuf;

use super::manifest::CaseProblem;
use super::settings::SettingsError;
use crate::frames::FrameError;
use crate::gltf_io::GltfError;
use crate::image::diff::{DiffStats, Tolerance};
use crate::image::golden::GoldenError;
use crate::image::regions::ChangedRegions;
use crate::lint::{Finding, LintError};
use crate::pose_file::PoseFileError;
use crate::posing::{HumanoidMapError, PosingError};
use crate::render::RenderError;
use crate::rig_diff::{RigDiff, RigDiffError};
use crate::snapshot::SnapshotComparison;

/// How a case ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    /// Within tolerance.
    Pass,
    /// Differs from the golden (or the sizes differ).
    Fail,
    /// No golden yet.
    Missing,
    /// The golden was written (it was missing or differed).
    Blessed,
    /// The case could not run (bad model or pose file).
    Error,
}

/// The result of one case, or of one frame of a case that takes frames of a clip.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseResult {
    /// The result's name: the case's name, or `NAME@0.500` for the frame at 0.5 s.
    pub name: String,
    /// The manifest case it belongs to (what `--case` selects).
    pub case: String,
    /// The frame's time in seconds, for a frame of a clip.
    pub frame: Option<f32>,
    /// Outcome.
    pub status: CaseStatus,
    /// A sentence about it.
    pub message: String,
    /// Comparison statistics, when a comparison ran.
    pub stats: Option<DiffStats>,
    /// What the comparison allowed, when settings could be read.
    pub tolerance: Option<CaseTolerance>,
    /// The golden's path.
    pub golden: PathBuf,
    /// Where the render was written (failures only).
    pub actual: Option<PathBuf>,
    /// Where the diff image was written (failures only).
    pub diff: Option<PathBuf>,
    /// Image cases that differ: the boxes of the changed regions, largest first.
    pub regions: Option<ChangedRegions>,
    /// Joint cases: the comparison with the golden snapshot.
    pub joints: Option<SnapshotComparison>,
    /// Rig cases: the difference from the golden rig.
    pub rig: Option<RigDiff>,
    /// Lint cases: the findings against the blessed list.
    pub lint: Option<LintComparison>,
    /// Joint and rig cases that differ: the joints that moved beyond tolerance, farthest
    /// first.
    pub moved: Option<MovedJoints>,
    /// What the render drew around (a texture it could not read), one sentence each.
    pub warnings: Vec<String>,
    /// What the run did otherwise than the golden asks, such as framing a golden that records
    /// no camera, one sentence each (not a failure).
    pub notes: Vec<String>,
    /// Wall time in milliseconds.
    pub time_ms: f64,
    /// The evidence files this result writes under `--out` when it fails (written or not): a
    /// pass leaves those of an earlier failing run stale.
    #[serde(skip)]
    pub(super) evidence_paths: Vec<PathBuf>,
}

impl CaseResult {
    /// An error result (until the run says otherwise) of the case `case` named `name`.
    pub(super) fn new(case: &str, name: String, frame: Option<f32>, golden: PathBuf) -> CaseResult {
        CaseResult {
            name,
            case: case.to_string(),
            frame,
            status: CaseStatus::Error,
            message: String::new(),
            stats: None,
            tolerance: None,
            golden,
            actual: None,
            diff: None,
            regions: None,
            joints: None,
            rig: None,
            lint: None,
            moved: None,
            warnings: Vec::new(),
            notes: Vec::new(),
            time_ms: 0.0,
            evidence_paths: Vec::new(),
        }
    }

    /// The one result of case `case` comparing with `golden` by `compare`, timed; an error
    /// result (the error and its causes) when `compare` fails.
    pub(super) fn of_comparison(
        case: &str,
        golden: PathBuf,
        compare: impl FnOnce(&mut CaseResult) -> Result<(), CaseError>,
    ) -> CaseResult {
        let start = std::time::Instant::now();
        let mut r = CaseResult::new(case, case.to_string(), None, golden);
        if let Err(e) = compare(&mut r) {
            r.status = CaseStatus::Error;
            r.message = crate::error_chain::ErrorChain(&e).to_string();
        }
        r.time_ms = start.elapsed().as_secs_f64() * 1e3;
        r
    }

    /// Marks the result as having no golden, with the hint to bless.
    pub(super) fn missing_golden(&mut self) {
        self.status = CaseStatus::Missing;
        self.message = format!(
            "no golden at {}; run with --bless to create it",
            self.golden.display()
        );
    }

    /// The files a failing result left to look at (its render and diff image), in that order.
    pub fn evidence(&self) -> Vec<&PathBuf> {
        [self.actual.as_ref(), self.diff.as_ref()]
            .into_iter()
            .flatten()
            .collect()
    }
}

/// A lint case's findings against its blessed list.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LintComparison {
    /// Findings whose key the list does not hold (what fails the case).
    pub new: Vec<Finding>,
    /// How many findings the list holds already.
    pub known: usize,
    /// Keys of the list that no finding has any more (fixed; `--bless` drops them).
    pub fixed: Vec<String>,
}

/// At most this many moved joints are listed (farthest first); the count says how many moved.
pub const MOVED_LISTED: usize = 20;

/// The joints of a joint or rig case that moved beyond tolerance.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MovedJoints {
    /// The golden character's height: the extent of its bounds along Y (glTF's up), of the
    /// snapshot's first frame or the golden rig's rest pose; the character's size (its
    /// largest side) when there are no bounds.
    pub height: f32,
    /// Joints beyond tolerance in all.
    pub count: usize,
    /// The farthest moved, farthest first (then the larger rotation, then by name); at most
    /// [`MOVED_LISTED`].
    pub joints: Vec<MovedJoint>,
}

/// One joint that moved beyond tolerance.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MovedJoint {
    /// The joint's name (the model's; `#N` for a joint without a name of its own).
    pub joint: String,
    /// For the frames of a clip: the frame (from 0) where it is farthest from its golden place.
    pub frame: Option<usize>,
    /// That frame's animation time in seconds, when the snapshot records one.
    pub time: Option<f32>,
    /// How far it moved, in the model's units.
    pub distance: f32,
    /// `distance` in percent of [`MovedJoints::height`].
    pub percent_of_height: f32,
    /// How far it turned, in degrees.
    pub rotation_deg: f32,
}

impl MovedJoints {
    /// The list of `moved` (every joint beyond tolerance, in any order) against a character
    /// `height` tall.
    pub(super) fn new(height: f32, mut moved: Vec<MovedJoint>) -> MovedJoints {
        let percent = |d: f32| {
            if height > 0.0 && height.is_finite() {
                100.0 * d / height
            } else {
                f32::NAN
            }
        };
        for m in &mut moved {
            m.percent_of_height = percent(m.distance);
        }
        moved.sort_by(|x, y| {
            y.distance
                .total_cmp(&x.distance)
                .then(y.rotation_deg.total_cmp(&x.rotation_deg))
                .then(x.joint.cmp(&y.joint))
        });
        let count = moved.len();
        moved.truncate(MOVED_LISTED);
        MovedJoints {
            height,
            count,
            joints: moved,
        }
    }
}

/// What a comparison allowed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum CaseTolerance {
    /// An image comparison.
    Image {
        /// The perceptual threshold.
        threshold: f64,
        /// Whether anti-aliased pixels count.
        include_aa: bool,
        /// A pixel counts only when a channel differs by more than this.
        max_channel_delta: u8,
        /// Most differing pixels.
        max_diff_pixels: u64,
        /// Most differing pixels in percent.
        max_diff_percent: Option<f64>,
    },
    /// A rig comparison.
    Rig {
        /// Positions (rest, binds, posed vertices) may differ by this × the character's size.
        position: f32,
        /// Rest rotations may differ by this many degrees.
        rotation_deg: f32,
        /// Weights may differ by this.
        weight: f32,
    },
    /// A joint snapshot comparison.
    Joints {
        /// Positions may differ by this × the character's size.
        position: f32,
        /// Rotations may differ by this many degrees.
        rotation_deg: f32,
    },
}

impl CaseTolerance {
    /// The tolerance of an image comparison.
    pub(super) fn image(t: &Tolerance) -> CaseTolerance {
        CaseTolerance::Image {
            threshold: t.options.threshold,
            include_aa: t.options.include_aa,
            max_channel_delta: t.options.max_channel_delta,
            max_diff_pixels: t.max_diff_pixels,
            max_diff_percent: t.max_diff_percent,
        }
    }

    /// The tolerance in words, for people.
    pub fn describe(&self) -> String {
        match self {
            CaseTolerance::Image {
                threshold,
                include_aa,
                max_channel_delta,
                max_diff_pixels,
                max_diff_percent,
            } => {
                let mut s = format!("at most {max_diff_pixels} pixels");
                if let Some(p) = max_diff_percent {
                    s += &format!(" or {p}%");
                }
                s += &format!(" beyond threshold {threshold}");
                if *max_channel_delta > 0 {
                    s += &format!(" and a channel delta of {max_channel_delta}");
                }
                if *include_aa {
                    s += ", anti-aliasing counted";
                }
                s
            }
            CaseTolerance::Joints {
                position,
                rotation_deg,
            } => format!("joints within {position:e} × size and {rotation_deg}°"),
            CaseTolerance::Rig {
                position,
                rotation_deg,
                weight,
            } => format!(
                "rigs equal within {position:e} × size, {rotation_deg}° and weights {weight}"
            ),
        }
    }
}

/// Why a case could not run.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// Its settings are out of range.
    #[error("settings")]
    Settings(#[source] SettingsError),
    /// The model does not load.
    #[error("the model does not load")]
    Model(#[source] GltfError),
    /// The pose file cannot be read.
    #[error("{}: cannot read", path.display())]
    PoseRead {
        /// The pose file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The pose file is not valid.
    #[error("the pose file is not valid")]
    PoseFile(#[source] PoseFileError),
    /// The pose does not apply to the model.
    #[error("the pose does not apply to {}", model.display())]
    Posing {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: Box<PosingError>,
    },
    /// The humanoid map file does not fit the model.
    #[error("{}: humanoid map", model.display())]
    Humanoid {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: Box<HumanoidMapError>,
    },
    /// The case's frames cannot be taken.
    #[error("{}: frames", model.display())]
    Frames {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: FrameError,
    },
    /// The contact sheet would be too large.
    #[error("a contact sheet of {frames} frames in {columns} columns would be more than {} pixels a side", crate::image::sheet::MAX_SHEET_SIDE)]
    Sheet {
        /// Frames.
        frames: usize,
        /// Columns.
        columns: u32,
    },
    /// The render failed.
    #[error("{}: cannot render", model.display())]
    Render {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: RenderError,
    },
    /// The case's own keys cannot be used (a case not checked by `load_manifest`, or a mask
    /// changed since).
    #[error("case keys")]
    Keys(#[source] CaseProblem),
    /// The golden rig does not load.
    #[error("the golden rig does not load")]
    GoldenModel(#[source] GltfError),
    /// The rigs cannot be compared.
    #[error("{}: cannot compare with the golden rig", model.display())]
    RigDiff {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: RigDiffError,
    },
    /// A golden or evidence file cannot be written.
    #[error("{}: cannot write", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A golden list cannot be read.
    #[error("{}: cannot read", path.display())]
    GoldenRead {
        /// The golden.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The lint cannot run.
    #[error("{}: cannot lint", model.display())]
    Lint {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: Box<LintError>,
    },
    /// A joint snapshot cannot be read or written.
    #[error("joint snapshot")]
    Snapshot(#[source] Box<super::snapshot_file::SnapshotFileError>),
    /// The comparison failed.
    #[error("golden {}", golden.display())]
    Golden {
        /// The golden.
        golden: PathBuf,
        /// Why.
        #[source]
        source: GoldenError,
    },
}

/// Removes what earlier failing runs left under `--out` for the results that now pass or were
/// blessed (their golden now matches): each one's render and diff image, joint snapshot or rig
/// diff, and nothing else. A file that a result of this run that did not pass also names (two
/// case names can make one file name) is kept. Returns the files removed, and a warning for
/// each that could not be removed.
pub fn remove_stale_evidence(results: &[CaseResult]) -> (Vec<PathBuf>, Vec<String>) {
    let settled = |r: &CaseResult| matches!(r.status, CaseStatus::Pass | CaseStatus::Blessed);
    let kept: std::collections::HashSet<&PathBuf> = results
        .iter()
        .filter(|r| !settled(r))
        .flat_map(|r| &r.evidence_paths)
        .collect();
    let (mut removed, mut warnings) = (Vec::new(), Vec::new());
    for path in results
        .iter()
        .filter(|r| settled(r))
        .flat_map(|r| &r.evidence_paths)
        .filter(|p| !kept.contains(p))
    {
        match std::fs::remove_file(path) {
            Ok(()) => removed.push(path.clone()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => warnings.push(format!(
                "{}: cannot remove the stale evidence of an earlier run: {e}",
                path.display()
            )),
        }
    }
    (removed, warnings)
}
