//! Joint snapshot files: pretty JSON with a format version, read and written atomically.

use std::path::Path;

use crate::atomic::write_atomically;
use crate::snapshot::{JointSnapshot, SNAPSHOT_VERSION};

/// Why a joint golden cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotFileError {
    /// The file cannot be read or written.
    #[error("{}: {what}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// `cannot read` or `cannot write`.
        what: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Not a snapshot.
    #[error("{}: not a joint snapshot", path.display())]
    Json {
        /// The file.
        path: std::path::PathBuf,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// A snapshot of another format version.
    #[error("{}: snapshot version {version}; this rigpose reads version {SNAPSHOT_VERSION}", path.display())]
    Version {
        /// The file.
        path: std::path::PathBuf,
        /// Its version.
        version: u32,
    },
}

/// Reads a joint snapshot file.
pub fn read_snapshot(path: &Path) -> Result<JointSnapshot, SnapshotFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| SnapshotFileError::Io {
        path: path.to_path_buf(),
        what: "cannot read",
        source,
    })?;
    let snapshot: JointSnapshot =
        serde_json::from_str(&text).map_err(|source| SnapshotFileError::Json {
            path: path.to_path_buf(),
            source,
        })?;
    if snapshot.version != SNAPSHOT_VERSION {
        return Err(SnapshotFileError::Version {
            path: path.to_path_buf(),
            version: snapshot.version,
        });
    }
    Ok(snapshot)
}

/// The snapshot as its file holds it: pretty JSON, keys sorted, a final newline.
pub fn snapshot_json(snapshot: &JointSnapshot) -> String {
    let mut text = serde_json::to_string_pretty(snapshot)
        .expect("a snapshot of finite or non-finite floats serialises");
    text.push('\n');
    text
}

/// Writes a snapshot file atomically (creating its folder).
pub fn write_snapshot(snapshot: &JointSnapshot, path: &Path) -> Result<(), SnapshotFileError> {
    let io = |what, source| SnapshotFileError::Io {
        path: path.to_path_buf(),
        what,
        source,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io("cannot create the folder", e))?;
    }
    write_atomically(path, snapshot_json(snapshot).as_bytes()).map_err(|e| io("cannot write", e))
}
