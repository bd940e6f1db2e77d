//! The one compare-and-bless of a render against its golden PNG, used by `rigpose check` and by
//! [`crate::testing::assert_golden`].
//!
//! Without bless, a render that does not match (or has no golden) leaves its evidence: the
//! render as ACTUAL, and for a pixel difference the diff image as DIFF, at the paths the caller
//! chooses (beside the golden for tests, under `--out` for `check`). With bless, the golden is
//! written only when it is missing, unreadable, of another size or different, so blessing a
//! passing suite changes no file.

use std::path::{Path, PathBuf};

use super::diff::{changed_pixels, diff_masked, DiffStats, Tolerance};
use super::io::{ImageError, Rgba};
use super::mask::Mask;
use super::regions::{changed_regions, ChangedRegions};

/// Where a failing comparison writes its images.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Evidence {
    /// The render.
    pub actual: PathBuf,
    /// The diff image.
    pub diff: PathBuf,
}

/// Why a golden was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BlessReason {
    Missing,
    Unreadable,
    OtherSize,
    Differed,
    /// The pixels matched but the golden did not record what it was drawn with.
    Unrecorded,
    /// The pixels matched but the golden recorded something else.
    OtherRecord,
}

impl BlessReason {
    pub fn describe(self) -> &'static str {
        match self {
            BlessReason::Missing => "was missing",
            BlessReason::Unreadable => "was not a readable image",
            BlessReason::OtherSize => "had another size",
            BlessReason::Differed => "differed",
            BlessReason::Unrecorded => "had no recorded camera",
            BlessReason::OtherRecord => "recorded another camera",
        }
    }
}

/// How a comparison came out.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outcome {
    /// Within tolerance.
    Pass(DiffStats),
    /// The golden was written.
    Blessed(BlessReason),
    /// No golden; the render was written as ACTUAL.
    Missing,
    /// Sizes differ; the render was written as ACTUAL.
    OtherSize {
        /// The golden's width and height.
        golden: (u32, u32),
        /// The render's width and height.
        actual: (u32, u32),
    },
    /// Pixels differ beyond the tolerance; ACTUAL and DIFF were written. With the regions the
    /// differing pixels make.
    Differs(DiffStats, ChangedRegions),
}

/// A comparison that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    /// The golden exists but cannot be read (bless replaces it).
    #[error("the golden cannot be used")]
    Golden(#[source] ImageError),
    /// A folder for the golden or the evidence cannot be created.
    #[error("{}: cannot create the folder", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The golden or the evidence cannot be written.
    #[error("cannot write an image")]
    Write(#[source] ImageError),
    /// The mask has another size than the render.
    #[error("the mask is {mask:?}, the render {render:?} (width, height)")]
    MaskSize {
        /// The mask's width and height.
        mask: (u32, u32),
        /// The render's width and height.
        render: (u32, u32),
    },
}

fn write(image: &Rgba, path: &Path, record: Option<(&str, &str)>) -> Result<(), GoldenError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| GoldenError::Folder {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    image
        .write_png_with_text(path, record)
        .map_err(GoldenError::Write)
}

/// Compares `actual` with the PNG at `golden` within `tolerance`, leaving out the pixels `mask`
/// ignores; with `bless` writes the golden when it does not match, otherwise writes the
/// evidence of a mismatch. `record` is a PNG `tEXt` chunk (keyword, text) saying what drew
/// `actual`: the golden and ACTUAL are written with it, and bless also rewrites a matching
/// golden that does not record the same.
pub(crate) fn compare(
    actual: &Rgba,
    golden: &Path,
    tolerance: &Tolerance,
    mask: Option<&Mask>,
    bless: bool,
    evidence: &Evidence,
    record: Option<(&str, &str)>,
) -> Result<Outcome, GoldenError> {
    if let Some(m) = mask.filter(|m| (m.width(), m.height()) != (actual.width, actual.height)) {
        return Err(GoldenError::MaskSize {
            mask: (m.width(), m.height()),
            render: (actual.width, actual.height),
        });
    }
    let bless_because = |reason| write(actual, golden, record).map(|()| Outcome::Blessed(reason));
    if !golden.exists() {
        if bless {
            return bless_because(BlessReason::Missing);
        }
        write(actual, &evidence.actual, record)?;
        return Ok(Outcome::Missing);
    }
    let expected = match Rgba::read(golden) {
        Ok(e) => e,
        Err(_) if bless => return bless_because(BlessReason::Unreadable),
        Err(e) => return Err(GoldenError::Golden(e)),
    };
    if (expected.width, expected.height) != (actual.width, actual.height) {
        if bless {
            return bless_because(BlessReason::OtherSize);
        }
        write(actual, &evidence.actual, record)?;
        return Ok(Outcome::OtherSize {
            golden: (expected.width, expected.height),
            actual: (actual.width, actual.height),
        });
    }
    // Equal pixels need no diff image (and an equal row costs one comparison); otherwise the
    // image is drawn as the differences are counted, for the evidence of a failure (equal
    // pixels count no difference, which every tolerance accepts: they never get there).
    let identical = expected.pixels == actual.pixels;
    let mut pixels = if identical {
        Vec::new()
    } else {
        vec![0u8; actual.pixels.len()]
    };
    let stats = diff_masked(
        &expected.view(),
        &actual.view(),
        &tolerance.options,
        mask,
        (!identical).then_some(&mut pixels[..]),
    );
    if tolerance.accepts(&stats) {
        if let Some((keyword, text)) = record.filter(|_| bless) {
            // A golden that cannot be read again is unreadable, as above.
            match Rgba::read_text(golden, keyword) {
                Ok(Some(t)) if t == text => {}
                Ok(Some(_)) => return bless_because(BlessReason::OtherRecord),
                Ok(None) => return bless_because(BlessReason::Unrecorded),
                Err(_) => return bless_because(BlessReason::Unreadable),
            }
        }
        return Ok(Outcome::Pass(stats));
    }
    if bless {
        return bless_because(BlessReason::Differed);
    }
    write(actual, &evidence.actual, record)?;
    let diff_image = Rgba {
        width: actual.width,
        height: actual.height,
        pixels,
    };
    write(&diff_image, &evidence.diff, None)?;
    let regions = changed_regions(
        diff_image.width,
        diff_image.height,
        &changed_pixels(&diff_image.view()),
    );
    Ok(Outcome::Differs(stats, regions))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(c: [u8; 4]) -> Rgba {
        Rgba {
            width: 8,
            height: 4,
            pixels: c.iter().copied().cycle().take(8 * 4 * 4).collect(),
        }
    }

    #[test]
    fn bless_writes_only_what_does_not_match_and_failures_leave_evidence() {
        let dir = tempfile::tempdir().unwrap();
        let golden = dir.path().join("new/folder/g.png");
        let evidence = Evidence {
            actual: dir.path().join("out/g.actual.png"),
            diff: dir.path().join("out/g.diff.png"),
        };
        let white = solid([255; 4]);
        let t = Tolerance::default();
        // Missing: evidence into a folder that does not exist yet, then bless creates its own.
        let o = compare(&white, &golden, &t, None, false, &evidence, None).unwrap();
        assert_eq!(o, Outcome::Missing);
        assert!(evidence.actual.exists(), "{evidence:?}");
        assert!(!golden.exists(), "{}", golden.display());
        let o = compare(&white, &golden, &t, None, true, &evidence, None).unwrap();
        assert_eq!(o, Outcome::Blessed(BlessReason::Missing));
        let written = std::fs::metadata(&golden).unwrap().modified().unwrap();
        // Passing: bless touches nothing.
        let o = compare(&white, &golden, &t, None, true, &evidence, None).unwrap();
        assert!(matches!(o, Outcome::Pass(_)), "{o:?}");
        assert_eq!(
            std::fs::metadata(&golden).unwrap().modified().unwrap(),
            written
        );
        // Differing: ACTUAL and DIFF.
        std::fs::remove_file(&evidence.actual).unwrap();
        let red = solid([255, 0, 0, 255]);
        let o = compare(&red, &golden, &t, None, false, &evidence, None).unwrap();
        assert!(
            matches!(&o, Outcome::Differs(s, r) if s.diff_pixels == 32
                && r.count == 1 && r.largest[0].pixels == 32 && r.largest[0].width == 8),
            "{o:?}"
        );
        assert!(
            evidence.actual.exists() && evidence.diff.exists(),
            "{evidence:?}"
        );
        // Another size.
        let small = Rgba {
            width: 2,
            height: 2,
            pixels: vec![255; 16],
        };
        let o = compare(&small, &golden, &t, None, false, &evidence, None).unwrap();
        assert_eq!(
            o,
            Outcome::OtherSize {
                golden: (8, 4),
                actual: (2, 2)
            }
        );
        // An unreadable golden is an error, and bless replaces it.
        std::fs::write(&golden, b"not a png").unwrap();
        let e = compare(&white, &golden, &t, None, false, &evidence, None);
        assert!(matches!(e, Err(GoldenError::Golden(_))), "{e:?}");
        let o = compare(&white, &golden, &t, None, true, &evidence, None).unwrap();
        assert_eq!(o, Outcome::Blessed(BlessReason::Unreadable));
        assert_eq!(Rgba::read(&golden).unwrap(), white);
    }

    #[test]
    fn bless_records_what_drew_the_golden_and_only_bless_minds_a_record() {
        let dir = tempfile::tempdir().unwrap();
        let golden = dir.path().join("g.png");
        let evidence = Evidence {
            actual: dir.path().join("g.actual.png"),
            diff: dir.path().join("g.diff.png"),
        };
        let (white, t) = (solid([255; 4]), Tolerance::default());
        let text = |p: &Path| Rgba::read_text(p, "k").unwrap();
        let compare_with =
            |record, bless| compare(&white, &golden, &t, None, bless, &evidence, record).unwrap();
        // Missing: the evidence records it too.
        assert_eq!(compare_with(Some(("k", "a")), false), Outcome::Missing);
        assert_eq!(text(&evidence.actual).as_deref(), Some("a"));
        // A golden without the record: checking passes, blessing writes it in.
        white.write_png(&golden).unwrap();
        assert!(matches!(
            compare_with(Some(("k", "a")), false),
            Outcome::Pass(_)
        ));
        assert_eq!(text(&golden), None);
        assert_eq!(
            compare_with(Some(("k", "a")), true),
            Outcome::Blessed(BlessReason::Unrecorded)
        );
        assert_eq!(text(&golden).as_deref(), Some("a"));
        assert!(matches!(
            compare_with(Some(("k", "a")), true),
            Outcome::Pass(_)
        ));
        assert_eq!(
            compare_with(Some(("k", "b")), true),
            Outcome::Blessed(BlessReason::OtherRecord)
        );
        assert_eq!(text(&golden).as_deref(), Some("b"));
        assert_eq!(Rgba::read(&golden).unwrap(), white);
        // Nothing to record: the record is left as it is.
        assert!(matches!(compare_with(None, true), Outcome::Pass(_)));
        assert_eq!(text(&golden).as_deref(), Some("b"));
    }
}
