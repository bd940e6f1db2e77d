//! A finding, its severity and place, and what a lint is asked and can fail with.

use std::fmt;
use std::path::PathBuf;

use serde::Serialize;

use crate::gltf_io::GltfError;
use crate::humanoid::MapFileEntry;
use crate::posing::HumanoidMapError;

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Worth knowing; nothing draws or poses wrongly because of it.
    Info,
    /// Tools that pose, retarget or re-export the rig go wrong, or some viewers do.
    Warning,
    /// Viewers draw the file otherwise than its author saw it: `rigpose lint` exits 1.
    Error,
}

impl Severity {
    /// `error`, `warning` or `info`.
    pub fn name(self) -> &'static str {
        match self {
            Severity::Info => "info",
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a finding is about.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum Place {
    /// A node (a joint, or the root above one), by its glTF index and name.
    Node {
        /// glTF node index.
        node: usize,
        /// The node's name (empty when it has none).
        name: String,
    },
    /// An accessor (the weights of a primitive).
    Accessor {
        /// glTF accessor index.
        accessor: usize,
    },
    /// A skin as a whole.
    Skin {
        /// glTF skin index.
        skin: usize,
    },
    /// A humanoid bone a skin lacks.
    Bone {
        /// glTF skin index.
        skin: usize,
        /// The VRM 1.0 bone name (`leftHand`).
        bone: &'static str,
    },
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Node { node, name } if name.is_empty() => write!(f, "node {node}"),
            Place::Node { node, name } => write!(f, "node {node} {name:?}"),
            Place::Accessor { accessor } => write!(f, "accessor {accessor}"),
            Place::Skin { skin } => write!(f, "skin {skin}"),
            Place::Bone { skin, bone } => write!(f, "skin {skin} @{bone}"),
        }
    }
}

/// One problem of a rig.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// What kind of problem (a row of [`CODES`]): `weights-not-normalized`.
    pub code: &'static str,
    /// How bad it is.
    pub severity: Severity,
    /// What it is about.
    pub place: Place,
    /// A JSON pointer (RFC 6901) to where the file holds it: `/nodes/12/scale`.
    pub json_path: String,
    /// What is wrong, with the numbers, in one sentence.
    pub message: String,
}

impl Finding {
    /// The finding's identity in a blessed list: `code json_path`, and ` @bone` for a missing
    /// humanoid bone (the one place a JSON pointer cannot name). Messages (with their numbers)
    /// and severities are not part of it.
    pub fn key(&self) -> String {
        match &self.place {
            Place::Bone { bone, .. } => format!("{} {} @{bone}", self.code, self.json_path),
            _ => format!("{} {}", self.code, self.json_path),
        }
    }
}

impl fmt::Display for Finding {
    /// `error[weights-not-normalized] /accessors/7: 312 vertices' weights sum to …`; a node's
    /// name follows its path in quotes, a missing bone as `@bone`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}[{}] {}", self.severity, self.code, self.json_path)?;
        match &self.place {
            Place::Node { name, .. } if !name.is_empty() => write!(f, " {name:?}")?,
            Place::Bone { bone, .. } => write!(f, " @{bone}")?,
            _ => {}
        }
        write!(f, ": {}", self.message)
    }
}

/// What a lint looks for beyond its defaults.
#[derive(Debug, Clone, Default)]
pub struct LintOptions {
    /// The most influences per vertex the target engine takes: vertices with more are errors.
    /// Without it, influences beyond the first four (`JOINTS_1`/`WEIGHTS_1` and later) are a
    /// warning.
    pub max_influences: Option<usize>,
    /// A humanoid map file (its path and entries) over skin 0's detected map; a rig is linted
    /// as a humanoid when one is given.
    pub map_file: Option<(PathBuf, Vec<MapFileEntry>)>,
}

/// Why a lint could not run.
#[derive(Debug, thiserror::Error)]
pub enum LintError {
    /// The file's data cannot be read (a buffer that went missing since loading).
    #[error(transparent)]
    Gltf(#[from] GltfError),
    /// The humanoid map file names joints the rig lacks.
    #[error("humanoid map")]
    Humanoid(#[source] Box<HumanoidMapError>),
}
