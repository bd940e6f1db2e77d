//! Atomic file output: write a temporary file beside the target, then rename it over the
//! target, so a reader never sees a half-written file and a failure leaves the old file intact.
//!
//! [`OutputSet`] does this for several files that belong together (a posed model, its IK
//! report, its preview): every file is staged before any is renamed, so a failure in one part
//! (a report into a folder that does not exist) leaves none of them behind.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A temporary file beside `path`, readable like any other output once renamed.
fn temp_beside(path: &Path, bytes: &[u8]) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".rigpose-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    // Temporary files are private (0600); an output file should be readable like any other.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.as_file().sync_all()?;
    Ok(tmp)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    temp_beside(path, bytes)?
        .persist(path)
        .map_err(|e| e.error)?;
    Ok(())
}

/// Whether `a` and `b` name the same existing file.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// An output that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The temporary file beside the target cannot be written (a missing or read-only folder).
    #[error("{}: cannot write", path.display())]
    Stage {
        /// The target.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The target is a folder.
    #[error("{}: is a folder, not a file", path.display())]
    Folder {
        /// The target.
        path: PathBuf,
    },
    /// The target is one of the run's inputs.
    #[error("{}: refusing to overwrite an input; choose another output or pass --force", path.display())]
    Input {
        /// The target.
        path: PathBuf,
    },
    /// The staged file cannot be renamed over the target.
    #[error("{}: cannot replace", path.display())]
    Commit {
        /// The target.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// Files written together: each is staged as a temporary file beside its target, and
/// [`OutputSet::commit`] renames them all into place. Dropping the set without committing (an
/// error in any part of a run) removes the staged files and leaves the targets as they were.
#[derive(Debug, Default)]
pub struct OutputSet {
    staged: Vec<(tempfile::NamedTempFile, PathBuf)>,
    inputs: Vec<PathBuf>,
}

impl OutputSet {
    /// An empty set.
    pub fn new() -> OutputSet {
        OutputSet::default()
    }

    /// Refuses to stage `input` (or another name of it) as an output.
    pub fn protect(&mut self, input: &Path) {
        self.inputs.push(input.to_path_buf());
    }

    /// Stages `bytes` for `path`.
    pub fn stage(&mut self, path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
        if path.is_dir() {
            return Err(OutputError::Folder {
                path: path.to_path_buf(),
            });
        }
        if self.inputs.iter().any(|i| same_file(i, path)) {
            return Err(OutputError::Input {
                path: path.to_path_buf(),
            });
        }
        let tmp = temp_beside(path, bytes).map_err(|source| OutputError::Stage {
            path: path.to_path_buf(),
            source,
        })?;
        self.staged.push((tmp, path.to_path_buf()));
        Ok(())
    }

    /// Renames every staged file over its target, in the order staged.
    pub fn commit(self) -> Result<(), OutputError> {
        for (tmp, path) in self.staged {
            tmp.persist(&path).map_err(|e| OutputError::Commit {
                path,
                source: e.error,
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_set_writes_all_its_files_or_none() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
        let mut set = OutputSet::new();
        set.stage(&a, b"a").unwrap();
        // A second part into a folder that does not exist fails...
        let missing = dir.path().join("nodir/r.json");
        let e = set.stage(&missing, b"r");
        assert!(matches!(e, Err(OutputError::Stage { .. })), "{e:?}");
        // ...and dropping the set leaves nothing, temporary files included.
        drop(set);
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
        let mut set = OutputSet::new();
        set.stage(&a, b"a").unwrap();
        set.stage(&b, b"b").unwrap();
        assert!(!a.exists() && !b.exists(), "nothing in place before commit");
        set.commit().unwrap();
        assert_eq!(entries(dir.path()), ["a.txt", "b.txt"]);
        assert_eq!(std::fs::read(&b).unwrap(), b"b");
        let mut set = OutputSet::new();
        set.protect(&a);
        let e = set.stage(&a, b"x");
        assert!(matches!(e, Err(OutputError::Input { .. })), "{e:?}");
        let e = set.stage(dir.path(), b"x");
        assert!(matches!(e, Err(OutputError::Folder { .. })), "{e:?}");
    }
}
