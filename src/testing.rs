//! Golden-image assertions for Rust test suites.
//!
//! ```no_run
//! # let pixmap = tiny_skia::Pixmap::new(8, 8).unwrap();
//! use rigpose::testing::{assert_golden, Tolerance};
//! assert_golden(&pixmap, "tests/golden/x.png", Tolerance::default());
//! ```
//! On a mismatch the assertion writes `x.actual.png` and `x.diff.png` beside the golden and
//! fails naming them; with `RIGPOSE_BLESS=1` in the environment it writes the golden instead.

use std::path::{Path, PathBuf};

use crate::diff::diff;
pub use crate::diff::Tolerance;
use crate::image_io::Rgba;

/// The sibling of `golden` with `suffix` in place of `.png` (`x.png` → `x.actual.png`).
pub fn sibling(golden: &Path, suffix: &str) -> PathBuf {
    let stem = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    golden.with_file_name(format!("{stem}.{suffix}.png"))
}

/// Whether `RIGPOSE_BLESS=1` asks to update goldens.
pub fn bless_requested() -> bool {
    std::env::var_os("RIGPOSE_BLESS").is_some_and(|v| v == "1")
}

/// Compares `image` with the PNG at `golden` within `tolerance`, as described above.
#[track_caller]
pub fn assert_golden(image: &tiny_skia::Pixmap, golden: impl AsRef<Path>, tolerance: Tolerance) {
    if let Err(message) = check_golden(
        &Rgba::from_pixmap(image),
        golden.as_ref(),
        tolerance,
        bless_requested(),
    ) {
        panic!("{message}");
    }
}

/// The assertion's logic, returning the failure message instead of panicking.
pub fn check_golden(
    actual: &Rgba,
    golden: &Path,
    tolerance: Tolerance,
    bless: bool,
) -> Result<(), String> {
    if bless {
        if let Some(dir) = golden.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        }
        return actual.write_png(golden);
    }
    let actual_path = sibling(golden, "actual");
    let expected = match Rgba::read(golden) {
        Ok(e) => e,
        Err(e) => {
            actual.write_png(&actual_path)?;
            return Err(format!(
                "{e}; the render is at {} (RIGPOSE_BLESS=1 writes the golden)",
                actual_path.display()
            ));
        }
    };
    if (expected.width, expected.height) != (actual.width, actual.height) {
        actual.write_png(&actual_path)?;
        return Err(format!(
            "{}: the golden is {}x{} but the render is {}x{}; the render is at {}",
            golden.display(),
            expected.width,
            expected.height,
            actual.width,
            actual.height,
            actual_path.display()
        ));
    }
    let mut out = vec![0u8; actual.pixels.len()];
    let stats = diff(
        &expected.view(),
        &actual.view(),
        &tolerance.options,
        Some(&mut out),
    );
    if tolerance.accepts(&stats) {
        return Ok(());
    }
    let diff_path = sibling(golden, "diff");
    actual.write_png(&actual_path)?;
    Rgba {
        width: actual.width,
        height: actual.height,
        pixels: out,
    }
    .write_png(&diff_path)?;
    Err(format!(
        "{}: {} pixels differ ({:.3}%), {} anti-aliased; actual {}, diff {}",
        golden.display(),
        stats.diff_pixels,
        stats.diff_percent,
        stats.aa_pixels,
        actual_path.display(),
        diff_path.display()
    ))
}
