//! Errors raised while reading or writing glTF files.
//!
//! Every error names the file, where in it the problem is (a JSON pointer-like path such as
//! `accessors[3].bufferView`, a GLB chunk, or a line and column) and what is wrong, so the CLI can
//! print it as one line.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with a glTF input or output file.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// The file (or a resource it references) could not be read or written.
    #[error("{}: {action}: {source}", file.display())]
    Io {
        /// The file concerned.
        file: PathBuf,
        /// What was being done ("cannot read", "cannot write", ...).
        action: &'static str,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A file the glTF names (a buffer or image) could not be read.
    #[error("{}: {location}: cannot read {}: {source}", file.display(), resource.display())]
    Resource {
        /// The glTF file.
        file: PathBuf,
        /// Where the file names the resource (`buffers[1].uri`).
        location: Location,
        /// The resource's path.
        resource: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid glTF, or uses something rigpose cannot handle.
    #[error("{}: {location}: {problem}", file.display())]
    Invalid {
        /// The file concerned.
        file: PathBuf,
        /// Where in the file: a JSON path, a GLB chunk, or a line and column.
        location: Location,
        /// What is wrong, in plain words.
        problem: String,
    },
}

/// Where in a glTF file a problem lies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A path into the glTF JSON, such as `accessors[3].bufferView`.
    Json(String),
    /// A line and column in the JSON text.
    Text {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A part of the binary container, such as `GLB header`.
    Container(&'static str),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Json(path) => f.write_str(path),
            Location::Text { line, column } => write!(f, "line {line}, column {column}"),
            Location::Container(part) => f.write_str(part),
        }
    }
}

impl GltfError {
    /// The file the error is about.
    pub fn file(&self) -> &Path {
        match self {
            GltfError::Io { file, .. }
            | GltfError::Resource { file, .. }
            | GltfError::Invalid { file, .. } => file,
        }
    }

    /// An invalid-file error at a JSON path.
    pub fn at(file: &Path, path: impl Into<String>, problem: impl Into<String>) -> Self {
        GltfError::Invalid {
            file: file.to_path_buf(),
            location: Location::Json(path.into()),
            problem: problem.into(),
        }
    }

    /// An invalid-file error in a part of the binary container.
    pub fn container(file: &Path, part: &'static str, problem: impl Into<String>) -> Self {
        GltfError::Invalid {
            file: file.to_path_buf(),
            location: Location::Container(part),
            problem: problem.into(),
        }
    }

    /// The message without the file name in front: for a warning already about that file.
    pub(crate) fn in_file(&self) -> String {
        match self {
            GltfError::Io { action, source, .. } => format!("{action}: {source}"),
            GltfError::Resource {
                location,
                resource,
                source,
                ..
            } => format!("{location}: cannot read {}: {source}", resource.display()),
            GltfError::Invalid {
                location, problem, ..
            } => format!("{location}: {problem}"),
        }
    }

    /// Adds which part of the file read the faulty data (`meshes[0].primitives[1].attributes.POSITION`)
    /// to an accessor problem, so the message says who uses the accessor as well as what is
    /// wrong with it.
    pub(crate) fn used_by(self, user: impl FnOnce() -> String) -> Self {
        match self {
            GltfError::Invalid {
                file,
                location,
                problem,
            } => {
                let user = user();
                let problem = if location == Location::Json(user.clone()) {
                    problem
                } else {
                    format!("{problem} (read for {user})")
                };
                GltfError::Invalid {
                    file,
                    location,
                    problem,
                }
            }
            other => other,
        }
    }

    /// An I/O error on `file`.
    pub fn io(file: &Path, action: &'static str, source: std::io::Error) -> Self {
        GltfError::Io {
            file: file.to_path_buf(),
            action,
            source,
        }
    }
}
