//! What a case's run came to, and why a case could not run.

use std::path::PathBuf;

use super::manifest::CaseProblem;
use super::settings::SettingsError;
use crate::gltf_io::GltfError;
use crate::image::diff::DiffStats;
use crate::image::golden::GoldenError;
use crate::pose_file::PoseFileError;
use crate::posing::PosingError;
use crate::render::RenderError;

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

/// The result of one case.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Outcome.
    pub status: CaseStatus,
    /// A sentence about it.
    pub message: String,
    /// Comparison statistics, when a comparison ran.
    pub stats: Option<DiffStats>,
    /// The golden's path.
    pub golden: PathBuf,
    /// Where the render was written (failures only).
    pub actual: Option<PathBuf>,
    /// Where the diff image was written (failures only).
    pub diff: Option<PathBuf>,
    /// What the render drew around (a texture it could not read), one sentence each.
    pub warnings: Vec<String>,
    /// Wall time in milliseconds.
    pub time_ms: f64,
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
