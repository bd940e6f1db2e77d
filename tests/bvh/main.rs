//! BVH tests: reading (layouts real files use, error positions), FK against Blender's importer
//! and a hand-written FK, writing and reading back (ours and Blender's), and a seeded mutation
//! test of the reader. Everything read comes from `tests/fixtures`, so a bare clone passes.

mod blender;
mod errors;
#[path = "../../fuzz/exercise.rs"]
mod exercise;
mod fuzz;
mod read;
mod write;

use std::path::{Path, PathBuf};

use glam::DVec3;
use rigpose::bvh::{self, Bvh};

/// A file of `tests/fixtures/bvh`.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bvh")
        .join(name)
}

/// Reads a BVH fixture, which must read without warnings.
pub fn read_fixture(name: &str) -> Bvh {
    let path = fixture(name);
    let file = bvh::read(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(file.warnings.is_empty(), "{name}: {:?}", file.warnings);
    file.bvh
}

/// Parses BVH text named `test.bvh`, panicking with the message on failure or on a warning.
pub fn parse(text: &str) -> Bvh {
    parse_named(text, "test.bvh")
}

/// Parses BVH text named `name`, panicking with the message on failure or on a warning.
pub fn parse_named(text: &str, name: &str) -> Bvh {
    let file = bvh::parse(text, Path::new(name)).unwrap_or_else(|e| panic!("{e}"));
    assert!(file.warnings.is_empty(), "{name}: {:?}", file.warnings);
    file.bvh
}

/// The largest distance between two equally long lists of points.
pub fn worst_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f64::max)
}
