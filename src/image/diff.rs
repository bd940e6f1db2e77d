//! Perceptual image comparison, compatible with pixelmatch (mapbox/pixelmatch).
//!
//! Two pixels differ when their YIQ colour distance (alpha blended over white) exceeds
//! `35215 · threshold²` — the same measure, constants and anti-aliasing detector as pixelmatch,
//! so counts agree with it on the same images. A differing pixel is counted as anti-aliasing
//! (and not as a difference, unless `include_aa`) when it looks like an edge pixel in either
//! image: few identical neighbours, and darkest and brightest neighbours that each have many
//! identical siblings in both images (Vyšniauskas 2009).
//!
//! Two refinements over pixelmatch, both off by default: a [`Mask`] leaves pixels out (drawn
//! hatched in the diff image and counted apart), and `max_channel_delta` counts a pixel only
//! when one of its channels differs by more than that many levels (as Filament's golden tests
//! do), on top of the perceptual threshold.
//!
//! Rows are compared in parallel; every row's result depends only on the inputs, so counts and
//! the diff image are identical whatever the thread count.

use rayon::prelude::*;

use super::mask::Mask;

/// Largest possible YIQ delta (black against white), pixelmatch's normaliser.
const MAX_YIQ_DELTA: f64 = 35215.0;

/// Comparison settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffOptions {
    /// Matching threshold in [0, 1]; smaller is stricter. Default
    /// [`DiffOptions::DEFAULT_THRESHOLD`].
    pub threshold: f64,
    /// Count anti-aliased pixels as differences. Default off.
    pub include_aa: bool,
    /// A pixel counts only when one of its channels (R, G, B or A, 0–255) differs by more than
    /// this, whatever the threshold says. Default 0: any channel difference may count.
    pub max_channel_delta: u8,
}

impl DiffOptions {
    /// 0.1, pixelmatch's default.
    pub const DEFAULT_THRESHOLD: f64 = 0.1;
}

impl Default for DiffOptions {
    fn default() -> Self {
        DiffOptions {
            threshold: Self::DEFAULT_THRESHOLD,
            include_aa: false,
            max_channel_delta: 0,
        }
    }
}

/// What a comparison found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DiffStats {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Pixels that differ (anti-aliasing excluded unless asked).
    pub diff_pixels: u64,
    /// Differing pixels classified as anti-aliasing.
    pub aa_pixels: u64,
    /// Pixels left out by the mask (not compared).
    pub ignored_pixels: u64,
    /// `diff_pixels` as a percentage of the compared (not ignored) pixels.
    pub diff_percent: f64,
    /// The largest colour distance found among compared pixels, normalised to [0, 1] like the
    /// threshold.
    pub max_delta: f64,
}

/// RGBA8 pixels, row-major.
#[derive(Debug, Clone, Copy)]
pub struct ImageView<'a> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 4` bytes.
    pub rgba: &'a [u8],
}

#[inline]
fn blend(c: f64, a: f64) -> f64 {
    255.0 + (c - 255.0) * a
}

#[inline]
fn rgb2y(r: f64, g: f64, b: f64) -> f64 {
    r * 0.298_895_31 + g * 0.586_622_47 + b * 0.114_482_23
}

#[inline]
fn rgb2i(r: f64, g: f64, b: f64) -> f64 {
    r * 0.595_977_99 - g * 0.274_176_10 - b * 0.321_801_89
}

#[inline]
fn rgb2q(r: f64, g: f64, b: f64) -> f64 {
    r * 0.211_470_17 - g * 0.522_617_11 + b * 0.311_146_94
}

#[inline]
fn pixel(img: &[u8], i: usize) -> [u8; 4] {
    [img[i], img[i + 1], img[i + 2], img[i + 3]]
}

/// pixelmatch's `colorDelta`: signed squared YIQ distance (negative when the first is brighter),
/// or only the brightness difference with `y_only`.
fn color_delta(a: [u8; 4], b: [u8; 4], y_only: bool) -> f64 {
    if a == b {
        return 0.0;
    }
    let unpremultiply = |p: [u8; 4]| {
        let (r, g, b, al) = (p[0] as f64, p[1] as f64, p[2] as f64, p[3] as f64);
        if al < 255.0 {
            let al = al / 255.0;
            (blend(r, al), blend(g, al), blend(b, al))
        } else {
            (r, g, b)
        }
    };
    let (r1, g1, b1) = unpremultiply(a);
    let (r2, g2, b2) = unpremultiply(b);
    let y1 = rgb2y(r1, g1, b1);
    let y2 = rgb2y(r2, g2, b2);
    let y = y1 - y2;
    if y_only {
        return y;
    }
    let i = rgb2i(r1, g1, b1) - rgb2i(r2, g2, b2);
    let q = rgb2q(r1, g1, b1) - rgb2q(r2, g2, b2);
    let delta = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
    if y1 > y2 {
        -delta
    } else {
        delta
    }
}

/// The 3×3 neighbourhood bounds of (x, y), clipped to the image.
fn neighbourhood(x: u32, y: u32, w: u32, h: u32) -> (u32, u32, u32, u32) {
    (
        x.saturating_sub(1),
        y.saturating_sub(1),
        (x + 1).min(w - 1),
        (y + 1).min(h - 1),
    )
}

/// Whether (x1, y1) has more than two identical neighbours.
fn has_many_siblings(img: &ImageView, x1: u32, y1: u32) -> bool {
    let (w, h) = (img.width, img.height);
    let (x0, y0, x2, y2) = neighbourhood(x1, y1, w, h);
    let me = pixel(img.rgba, ((y1 * w + x1) * 4) as usize);
    let mut zeroes = (x1 == x0 || x1 == x2 || y1 == y0 || y1 == y2) as u32;
    for x in x0..=x2 {
        for y in y0..=y2 {
            if x == x1 && y == y1 {
                continue;
            }
            if pixel(img.rgba, ((y * w + x) * 4) as usize) == me {
                zeroes += 1;
            }
            if zeroes > 2 {
                return true;
            }
        }
    }
    false
}

/// pixelmatch's anti-aliasing test for pixel (x1, y1) of `img` against `other`.
fn antialiased(img: &ImageView, x1: u32, y1: u32, other: &ImageView) -> bool {
    let (w, h) = (img.width, img.height);
    let (x0, y0, x2, y2) = neighbourhood(x1, y1, w, h);
    let me = pixel(img.rgba, ((y1 * w + x1) * 4) as usize);
    let mut zeroes = (x1 == x0 || x1 == x2 || y1 == y0 || y1 == y2) as u32;
    let (mut min, mut max) = (0.0f64, 0.0f64);
    let (mut min_at, mut max_at) = ((0, 0), (0, 0));
    for x in x0..=x2 {
        for y in y0..=y2 {
            if x == x1 && y == y1 {
                continue;
            }
            let delta = color_delta(me, pixel(img.rgba, ((y * w + x) * 4) as usize), true);
            if delta == 0.0 {
                zeroes += 1;
                if zeroes > 2 {
                    return false;
                }
            } else if delta < min {
                min = delta;
                min_at = (x, y);
            } else if delta > max {
                max = delta;
                max_at = (x, y);
            }
        }
    }
    if min == 0.0 || max == 0.0 {
        return false;
    }
    (has_many_siblings(img, min_at.0, min_at.1) && has_many_siblings(other, min_at.0, min_at.1))
        || (has_many_siblings(img, max_at.0, max_at.1)
            && has_many_siblings(other, max_at.0, max_at.1))
}

/// pixelmatch's faded grey copy of a pixel (alpha 0.1).
fn gray(p: [u8; 4]) -> [u8; 4] {
    let v = blend(
        rgb2y(p[0] as f64, p[1] as f64, p[2] as f64),
        0.1 * p[3] as f64 / 255.0,
    );
    let v = v.round().clamp(0.0, 255.0) as u8;
    [v, v, v, 255]
}

/// The colour of a differing (counted) pixel in the diff image; no other pixel of a diff image
/// has it, so the changed pixels can be read back from one ([`changed_pixels`]).
pub const DIFF_COLOR: [u8; 4] = [255, 0, 0, 255];

/// The colour of an anti-aliased pixel (not counted unless `include_aa`) in the diff image.
pub const AA_COLOR: [u8; 4] = [255, 255, 0, 255];

/// The changed pixels of a diff image written by [`diff`]: one flag a pixel, row-major.
pub fn changed_pixels(diff_image: &ImageView) -> Vec<bool> {
    diff_image
        .rgba
        .chunks_exact(4)
        .map(|p| p == DIFF_COLOR)
        .collect()
}

/// The colour ignored pixels are hatched with in the diff image (stripes over the faded copy).
pub const HATCH: [u8; 4] = [70, 130, 230, 255];

/// Whether pixel (x, y) of the diff image is on a hatch stripe (45° stripes, 3 of every 6
/// pixels along a row).
#[inline]
pub fn on_hatch_stripe(x: u32, y: u32) -> bool {
    (x + y) % 6 < 3
}

#[inline]
fn channel_delta(a: [u8; 4], b: [u8; 4]) -> u8 {
    (0..4).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// Compares two images of the same size; writes the diff image (red differences, yellow
/// anti-aliasing, grey copy of `expected` elsewhere) into `output` when given.
///
/// Panics if the sizes differ or a buffer is not `width · height · 4` long (check first with
/// [`ImageView::same_size`]).
pub fn diff(
    expected: &ImageView,
    actual: &ImageView,
    options: &DiffOptions,
    output: Option<&mut [u8]>,
) -> DiffStats {
    diff_masked(expected, actual, options, None, output)
}

/// [`diff`], leaving out the pixels `mask` ignores: they are not compared, count in
/// [`DiffStats::ignored_pixels`] and are drawn hatched ([`HATCH`] stripes) in the diff image.
///
/// Panics as [`diff`] does, and if the mask has another size than the images.
pub fn diff_masked(
    expected: &ImageView,
    actual: &ImageView,
    options: &DiffOptions,
    mask: Option<&Mask>,
    output: Option<&mut [u8]>,
) -> DiffStats {
    assert!(expected.same_size(actual), "images must have the same size");
    let (w, h) = (expected.width, expected.height);
    if let Some(m) = mask {
        assert!(
            (m.width(), m.height()) == (w, h),
            "the mask must have the images' size"
        );
    }
    let row_bytes = (w * 4) as usize;
    let max_delta = MAX_YIQ_DELTA * options.threshold * options.threshold;
    let compare_row = |y: u32, out: Option<&mut [u8]>| -> RowCounts {
        let mut counts = RowCounts::default();
        let mut out = out;
        let ignored = mask.map(|m| m.row(y));
        // A row that is the same bytes in both counts nothing: with no diff image to draw and
        // no mask to count, it needs no pixel visited (most rows of a passing golden).
        let row = (y as usize * row_bytes)..((y as usize + 1) * row_bytes);
        if out.is_none() && ignored.is_none() && expected.rgba[row.clone()] == actual.rgba[row] {
            return counts;
        }
        for x in 0..w {
            let i = ((y * w + x) * 4) as usize;
            let (a, b) = (pixel(expected.rgba, i), pixel(actual.rgba, i));
            let color = if ignored.is_some_and(|r| r[x as usize]) {
                counts.ignored += 1;
                if on_hatch_stripe(x, y) {
                    HATCH
                } else {
                    gray(a)
                }
            } else if a == b {
                gray(a)
            } else {
                let delta = color_delta(a, b, false);
                counts.worst = counts.worst.max(delta.abs());
                if delta.abs() > max_delta && channel_delta(a, b) > options.max_channel_delta {
                    if !options.include_aa
                        && (antialiased(expected, x, y, actual)
                            || antialiased(actual, x, y, expected))
                    {
                        counts.aa += 1;
                        AA_COLOR
                    } else {
                        counts.diff += 1;
                        DIFF_COLOR
                    }
                } else {
                    gray(a)
                }
            };
            if let Some(out) = out.as_deref_mut() {
                let o = x as usize * 4;
                out[o..o + 4].copy_from_slice(&color);
            }
        }
        counts
    };
    let rows: Vec<RowCounts> = match output {
        Some(out) => out
            .par_chunks_mut(row_bytes)
            .enumerate()
            .map(|(y, row)| compare_row(y as u32, Some(row)))
            .collect(),
        None => (0..h)
            .into_par_iter()
            .map(|y| compare_row(y, None))
            .collect(),
    };
    let total = rows.iter().fold(RowCounts::default(), |t, r| RowCounts {
        diff: t.diff + r.diff,
        aa: t.aa + r.aa,
        ignored: t.ignored + r.ignored,
        worst: t.worst.max(r.worst),
    });
    let compared = (w as u64 * h as u64 - total.ignored).max(1);
    DiffStats {
        width: w,
        height: h,
        diff_pixels: total.diff,
        aa_pixels: total.aa,
        ignored_pixels: total.ignored,
        diff_percent: 100.0 * total.diff as f64 / compared as f64,
        max_delta: (total.worst / MAX_YIQ_DELTA).sqrt(),
    }
}

/// What one row of a comparison found.
#[derive(Debug, Clone, Copy, Default)]
struct RowCounts {
    diff: u64,
    aa: u64,
    ignored: u64,
    worst: f64,
}

impl ImageView<'_> {
    /// Whether `self` and `other` have the same non-zero dimensions and buffers of
    /// `width · height · 4` bytes: what [`diff`] needs.
    pub fn same_size(&self, other: &ImageView) -> bool {
        let len = |i: &ImageView| i.width as usize * i.height as usize * 4;
        self.width == other.width
            && self.height == other.height
            && self.rgba.len() == len(self)
            && other.rgba.len() == len(other)
            && self.width > 0
            && self.height > 0
    }
}

/// When two images count as matching.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tolerance {
    /// The per-pixel comparison.
    pub options: DiffOptions,
    /// Most differing pixels allowed. Default 0.
    pub max_diff_pixels: u64,
    /// Most differing pixels allowed, in percent of the image (finite, ≥ 0). Default: none.
    pub max_diff_percent: Option<f64>,
}

/// A tolerance that cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ToleranceError {
    /// The threshold is outside [0, 1] (or NaN).
    #[error("threshold {0} must be between 0 and 1")]
    Threshold(f64),
    /// The percentage is negative or not finite.
    #[error("max_diff_percent {0} must be a finite number >= 0")]
    Percent(f64),
}

impl Tolerance {
    /// Checks the threshold and the percentage.
    pub fn validate(&self) -> Result<(), ToleranceError> {
        let t = self.options.threshold;
        if !(0.0..=1.0).contains(&t) {
            return Err(ToleranceError::Threshold(t));
        }
        if let Some(p) = self.max_diff_percent {
            if !(p.is_finite() && p >= 0.0) {
                return Err(ToleranceError::Percent(p));
            }
        }
        Ok(())
    }

    /// Whether `stats` are within this tolerance.
    pub fn accepts(&self, stats: &DiffStats) -> bool {
        stats.diff_pixels <= self.max_diff_pixels
            || self
                .max_diff_percent
                .is_some_and(|p| stats.diff_percent <= p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::io::Rgba;

    fn canvas(w: u32, h: u32, c: [u8; 4]) -> Vec<u8> {
        c.iter()
            .copied()
            .cycle()
            .take((w * h * 4) as usize)
            .collect()
    }

    fn view(w: u32, h: u32, rgba: &[u8]) -> ImageView<'_> {
        ImageView {
            width: w,
            height: h,
            rgba,
        }
    }

    fn set(img: &mut [u8], w: u32, x: u32, y: u32, c: [u8; 4]) {
        let i = ((y * w + x) * 4) as usize;
        img[i..i + 4].copy_from_slice(&c);
    }

    #[test]
    fn a_block_of_changed_pixels_is_counted_exactly() {
        let (w, h) = (32, 24);
        let a = canvas(w, h, [255, 255, 255, 255]);
        let mut b = a.clone();
        for y in 5..9 {
            for x in 10..17 {
                set(&mut b, w, x, y, [0, 0, 0, 255]);
            }
        }
        let (ia, ib) = (view(w, h, &a), view(w, h, &b));
        let mut out = vec![0; a.len()];
        let s = diff(&ia, &ib, &DiffOptions::default(), Some(&mut out));
        assert_eq!(s.diff_pixels, 28);
        assert_eq!(s.aa_pixels, 0);
        // Black on white is 0.966 of the largest YIQ distance (35215).
        assert!((s.max_delta - 0.9659).abs() < 1e-3, "{}", s.max_delta);
        assert_eq!(&out[((6 * w + 12) * 4) as usize..][..4], &[255, 0, 0, 255]);
        // Unchanged white becomes pixelmatch's faded grey: blend(255, 0.1) = 255.
        assert_eq!(&out[..4], &[255, 255, 255, 255]);
        assert!(!Tolerance::default().accepts(&s), "{s:?}");
        let allowing = Tolerance {
            max_diff_pixels: 28,
            ..Default::default()
        };
        assert!(allowing.accepts(&s), "{s:?}");
    }

    #[test]
    fn small_colour_changes_stay_under_the_threshold() {
        let (w, h) = (8, 8);
        let a = canvas(w, h, [100, 120, 140, 255]);
        let b = canvas(w, h, [103, 121, 140, 255]);
        let s = diff(
            &view(w, h, &a),
            &view(w, h, &b),
            &DiffOptions::default(),
            None,
        );
        assert_eq!(s.diff_pixels, 0);
        assert!(s.max_delta > 0.0 && s.max_delta < 0.1, "{}", s.max_delta);
        let strict = DiffOptions {
            threshold: 0.005,
            ..Default::default()
        };
        let s = diff(&view(w, h, &a), &view(w, h, &b), &strict, None);
        assert_eq!(s.diff_pixels, 64);
    }

    #[test]
    fn transparent_pixels_are_compared_over_white() {
        let (w, h) = (4, 4);
        let a = canvas(w, h, [0, 0, 0, 0]);
        let b = canvas(w, h, [255, 255, 255, 255]);
        let s = diff(
            &view(w, h, &a),
            &view(w, h, &b),
            &DiffOptions::default(),
            None,
        );
        assert_eq!(s.diff_pixels, 0, "transparent black over white is white");
    }

    #[test]
    fn a_shifted_anti_aliased_edge_is_classified_as_aa() {
        // A vertical edge black | grey ramp | white, moved by one pixel: the ramp pixels are
        // anti-aliasing, not differences.
        let (w, h) = (16, 16);
        let edge = |shift: u32| {
            let mut img = canvas(w, h, [255, 255, 255, 255]);
            for y in 0..h {
                for x in 0..w {
                    let c = if x < 6 + shift {
                        0
                    } else if x == 6 + shift {
                        128
                    } else {
                        255
                    };
                    set(&mut img, w, x, y, [c, c, c, 255]);
                }
            }
            img
        };
        let (a, b) = (edge(0), edge(1));
        let (ia, ib) = (view(w, h, &a), view(w, h, &b));
        let s = diff(&ia, &ib, &DiffOptions::default(), None);
        assert_eq!(s.diff_pixels + s.aa_pixels, 2 * h as u64);
        assert!(s.aa_pixels > 0, "{s:?}");
        let all = diff(
            &ia,
            &ib,
            &DiffOptions {
                include_aa: true,
                ..Default::default()
            },
            None,
        );
        assert_eq!(all.diff_pixels, 2 * h as u64);
        assert_eq!(all.aa_pixels, 0);
    }

    #[test]
    fn equal_rows_skipped_without_a_diff_image_count_the_same() {
        // Rows 3 and 9 differ (an edge moved, a block recoloured); the others are equal bytes.
        let (w, h) = (16, 12);
        let a = canvas(w, h, [255, 255, 255, 255]);
        let mut b = a.clone();
        for x in 2..9 {
            set(&mut b, w, x, 3, [0, 0, 0, 255]);
        }
        set(&mut b, w, 5, 9, [200, 10, 10, 255]);
        let (ia, ib) = (view(w, h, &a), view(w, h, &b));
        let mut image = vec![0u8; a.len()];
        let drawn = diff(&ia, &ib, &DiffOptions::default(), Some(&mut image));
        let counted = diff(&ia, &ib, &DiffOptions::default(), None);
        assert_eq!(drawn, counted);
        assert_eq!(counted.diff_pixels + counted.aa_pixels, 8, "{counted:?}");
        assert_eq!(diff(&ia, &ia, &DiffOptions::default(), None).max_delta, 0.0);
    }

    #[test]
    fn a_mask_hides_exactly_its_pixels_and_draws_them_hatched() {
        use crate::image::mask::{Mask, Rect};
        let (w, h) = (40, 30);
        let a = canvas(w, h, [255, 255, 255, 255]);
        // Every pixel changes, uniformly, so none looks like anti-aliasing.
        let b = canvas(w, h, [20, 40, 60, 255]);
        let rect = Rect {
            x: 7,
            y: 5,
            width: 11,
            height: 9,
        };
        let mut mask = Mask::none(w, h);
        mask.ignore(rect).unwrap();
        let mut out = vec![0; a.len()];
        let s = diff_masked(
            &view(w, h, &a),
            &view(w, h, &b),
            &DiffOptions::default(),
            Some(&mask),
            Some(&mut out),
        );
        let area = (rect.width * rect.height) as u64;
        assert_eq!(s.ignored_pixels, area);
        assert_eq!(s.diff_pixels, (w * h) as u64 - area);
        assert_eq!(s.aa_pixels, 0);
        assert!((s.diff_percent - 100.0).abs() < 1e-12, "{s:?}");
        // Pixel by pixel: inside the rectangle hatched stripes over the faded copy, outside red.
        for y in 0..h {
            for x in 0..w {
                let p = &out[((y * w + x) * 4) as usize..][..4];
                let inside = (7..18).contains(&x) && (5..14).contains(&y);
                let expected = match (inside, on_hatch_stripe(x, y)) {
                    (false, _) => [255, 0, 0, 255],
                    (true, true) => HATCH,
                    (true, false) => [255, 255, 255, 255],
                };
                assert_eq!(p, expected, "({x}, {y})");
            }
        }
        // A transparent-pixel mask ignoring the same rectangle gives the same result.
        let mut image = Rgba::solid(w, h, [0, 0, 0, 255]);
        for y in 5..14 {
            for x in 7..18 {
                image.pixels[((y * w + x) * 4 + 3) as usize] = 0;
            }
        }
        let mut from_image = Mask::none(w, h);
        from_image.ignore_transparent(w, h, &image.pixels).unwrap();
        assert_eq!(from_image, mask);
    }

    #[test]
    fn max_channel_delta_counts_only_larger_channel_changes() {
        let (w, h) = (8, 8);
        let a = canvas(w, h, [100, 100, 100, 255]);
        let mut b = a.clone();
        // 16 pixels change by 3 levels of red, 16 by 9 levels: both beyond a tiny threshold.
        for k in 0..16 {
            b[k * 4] = 103;
            b[(k + 32) * 4] = 109;
        }
        let strict = |max_channel_delta| DiffOptions {
            threshold: 0.001,
            include_aa: true,
            max_channel_delta,
        };
        let count = |o: DiffOptions| diff(&view(w, h, &a), &view(w, h, &b), &o, None).diff_pixels;
        assert_eq!(count(strict(0)), 32);
        assert_eq!(count(strict(2)), 32);
        assert_eq!(
            count(strict(3)),
            16,
            "a change of exactly 3 is not more than 3"
        );
        assert_eq!(count(strict(8)), 16);
        assert_eq!(count(strict(9)), 0);
        // Combined with the threshold: a large channel delta under the threshold is not counted.
        let lenient = DiffOptions {
            threshold: 0.5,
            ..strict(0)
        };
        assert_eq!(count(lenient), 0);
    }
}
