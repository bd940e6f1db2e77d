//! Golden-image assertions for Rust test suites.
//!
//! ```no_run
//! # let pixmap = tiny_skia::Pixmap::new(8, 8).unwrap();
//! use rigpose::{assert_golden, Tolerance};
//! assert_golden(&pixmap, "tests/golden/x.png", Tolerance::default());
//! ```
//! On a mismatch the assertion writes `x.actual.png` (and, when pixels differ, `x.diff.png`)
//! beside the golden, creating its folder if needed, and fails naming them; with
//! `RIGPOSE_BLESS=1` in the environment it writes the golden instead (only when it is missing
//! or differs).

use std::path::{Path, PathBuf};

use crate::error_chain::ErrorChain;
use crate::image::diff::Tolerance;
use crate::image::golden::{compare, Evidence, Outcome};
use crate::image::io::Rgba;

/// The sibling of `golden` with `suffix` in place of `.png` (`x.png` → `x.actual.png`).
fn sibling(golden: &Path, suffix: &str) -> PathBuf {
    let stem = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    golden.with_file_name(format!("{stem}.{suffix}.png"))
}

/// Whether `RIGPOSE_BLESS=1` asks to update goldens.
fn bless_requested() -> bool {
    std::env::var_os("RIGPOSE_BLESS").is_some_and(|v| v == "1")
}

/// Compares `image` with the PNG at `golden` within `tolerance`, as described above; panics
/// with the reason and the paths of the images written when they do not match.
#[track_caller]
pub fn assert_golden(image: &tiny_skia::Pixmap, golden: impl AsRef<Path>, tolerance: Tolerance) {
    let golden = golden.as_ref();
    let evidence = Evidence {
        actual: sibling(golden, "actual"),
        diff: sibling(golden, "diff"),
    };
    let actual = Rgba::from_pixmap(image);
    let outcome = match compare(
        &actual,
        golden,
        &tolerance,
        None,
        bless_requested(),
        &evidence,
        None,
    ) {
        Ok(outcome) => outcome,
        Err(e) => panic!("{}: {}", golden.display(), ErrorChain(&e)),
    };
    let (g, a, d) = (
        golden.display(),
        evidence.actual.display(),
        evidence.diff.display(),
    );
    match outcome {
        Outcome::Pass(_) | Outcome::Blessed(_) => {}
        Outcome::Missing => {
            panic!("no golden at {g}; the render is at {a} (RIGPOSE_BLESS=1 writes the golden)")
        }
        Outcome::OtherSize {
            golden: (gw, gh),
            actual: (aw, ah),
        } => {
            panic!("{g}: the golden is {gw}x{gh} but the render is {aw}x{ah}; the render is at {a}")
        }
        Outcome::Differs(s, regions) => panic!(
            "{g}: {} pixels differ ({:.3}%), {} anti-aliased{}; actual {a}, diff {d}",
            s.diff_pixels,
            s.diff_percent,
            s.aa_pixels,
            crate::image::regions::describe(&regions)
        ),
    }
}
