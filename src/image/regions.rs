//! The changed regions of a comparison: where the differing pixels are, as boxes a reviewer can
//! find one changed pixel by.
//!
//! Differing pixels that touch (8-connectivity) form one region, and so do pixels with at most
//! [`REGION_GAP`] unchanged pixels between them; regions whose boxes come within
//! [`REGION_GAP`] pixels of each other (or overlap) merge, until no two do. The result does not
//! depend on the order anything is visited in (merging only grows boxes, so every pair that
//! could merge still can), and the regions are listed largest first (most pixels; then top to
//! bottom, left to right), at most [`MAX_REGIONS`] of them, with the count of all.
//!
//! The work is linear in the image's pixels (a dilation and a run-length labelling), then the
//! merging of boxes by a sweep over x.

use serde::Serialize;

/// Changed pixels (and boxes) with at most this many unchanged pixels between them belong to
/// one region.
pub const REGION_GAP: u32 = 4;

/// At most this many regions are listed (largest first); the count says how many there are.
pub const MAX_REGIONS: usize = 20;

/// One changed region: its box in image pixels and how many changed pixels it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ChangedRegion {
    /// Left column of the box.
    pub x: u32,
    /// Top row of the box.
    pub y: u32,
    /// Width of the box in pixels (at least 1).
    pub width: u32,
    /// Height of the box in pixels (at least 1).
    pub height: u32,
    /// Changed pixels in the region.
    pub pixels: u64,
}

impl ChangedRegion {
    /// Whether pixel (x, y) lies in the box.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x..self.x + self.width).contains(&x) && (self.y..self.y + self.height).contains(&y)
    }
}

/// The changed regions of an image.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct ChangedRegions {
    /// Regions found in all.
    pub count: usize,
    /// The largest regions, largest first (at most [`MAX_REGIONS`]).
    pub largest: Vec<ChangedRegion>,
}

impl ChangedRegions {
    /// Regions found but not listed.
    pub fn more(&self) -> usize {
        self.count - self.largest.len()
    }
}

/// Where the changes are, for a failure's one line: `", in 1 region at 37,23 1x1"` or `", in 3
/// regions, the largest at 40,30 7x4 (28 pixels)"` (empty when there is none).
pub fn describe(regions: &ChangedRegions) -> String {
    let Some(b) = regions.largest.first() else {
        return String::new();
    };
    let at = format!("at {},{} {}x{}", b.x, b.y, b.width, b.height);
    if regions.count == 1 {
        format!(", in 1 region {at}")
    } else {
        format!(
            ", in {} regions, the largest {at} ({} pixels)",
            regions.count, b.pixels
        )
    }
}

/// A box with inclusive corners while regions are being merged.
#[derive(Debug, Clone, Copy)]
struct Box2 {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
    pixels: u64,
}

impl Box2 {
    fn near(&self, o: &Box2) -> bool {
        let g = REGION_GAP + 1;
        o.x0 <= self.x1.saturating_add(g)
            && self.x0 <= o.x1.saturating_add(g)
            && o.y0 <= self.y1.saturating_add(g)
            && self.y0 <= o.y1.saturating_add(g)
    }

    fn join(&mut self, o: &Box2) {
        self.x0 = self.x0.min(o.x0);
        self.y0 = self.y0.min(o.y0);
        self.x1 = self.x1.max(o.x1);
        self.y1 = self.y1.max(o.y1);
        self.pixels += o.pixels;
    }
}

/// Union-find over indices, the smaller index the root (so roots are deterministic).
struct Sets(Vec<u32>);

impl Sets {
    fn new(n: usize) -> Sets {
        Sets((0..n as u32).collect())
    }

    fn find(&mut self, mut i: u32) -> u32 {
        while self.0[i as usize] != i {
            let up = self.0[self.0[i as usize] as usize];
            self.0[i as usize] = up;
            i = up;
        }
        i
    }

    fn union(&mut self, a: u32, b: u32) -> bool {
        let (a, b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        let (lo, hi) = (a.min(b), a.max(b));
        self.0[hi as usize] = lo;
        true
    }
}

/// `changed` (one flag a pixel, row-major) dilated by `r` pixels in x and y (a square), and
/// whether each row of it has a lit pixel. Rows far from any change cost one scan.
fn dilate(changed: &[bool], width: usize, height: usize, r: usize) -> (Vec<bool>, Vec<bool>) {
    let mut rows = vec![false; changed.len()];
    let mut row_lit = vec![false; height];
    for y in 0..height {
        let row = &changed[y * width..(y + 1) * width];
        if !row.contains(&true) {
            continue;
        }
        row_lit[y] = true;
        let out = &mut rows[y * width..(y + 1) * width];
        // The last changed pixel seen so far lights the next r pixels; the next one ahead the r
        // pixels before it.
        let mut last: Option<usize> = None;
        for x in 0..width {
            if row[x] {
                last = Some(x);
            }
            if last.is_some_and(|l| x - l <= r) {
                out[x] = true;
            }
        }
        let mut next: Option<usize> = None;
        for x in (0..width).rev() {
            if row[x] {
                next = Some(x);
            }
            if next.is_some_and(|n| n - x <= r) {
                out[x] = true;
            }
        }
    }
    // Columns: a running count of lit pixels in the window of rows y − r ..= y + r (and of the
    // lit rows in it, so that a window of unlit rows is skipped).
    let mut out = vec![false; changed.len()];
    let mut out_lit = vec![false; height];
    let mut count = vec![0u32; width];
    let mut lit_rows = 0usize;
    for y in 0..height + r {
        if y < height && row_lit[y] {
            lit_rows += 1;
            for x in 0..width {
                count[x] += rows[y * width + x] as u32;
            }
        }
        if y > 2 * r && row_lit[y - (2 * r + 1)] {
            let gone = y - (2 * r + 1);
            lit_rows -= 1;
            for x in 0..width {
                count[x] -= rows[gone * width + x] as u32;
            }
        }
        if y >= r && lit_rows > 0 {
            let at = y - r;
            out_lit[at] = true;
            for x in 0..width {
                out[at * width + x] = count[x] > 0;
            }
        }
    }
    (out, out_lit)
}

/// The changed regions of a `width` × `height` image whose changed pixels are `changed` (one
/// flag a pixel, row-major). See the module's documentation.
///
/// Panics if `changed` is not `width · height` long.
pub fn changed_regions(width: u32, height: u32, changed: &[bool]) -> ChangedRegions {
    let (w, h) = (width as usize, height as usize);
    assert_eq!(changed.len(), w * h, "one flag a pixel");
    if !changed.contains(&true) {
        return ChangedRegions::default();
    }
    // Pixels with at most 2r unchanged pixels between them touch once dilated by r.
    let r = (REGION_GAP / 2) as usize;
    let (lit, row_lit) = dilate(changed, w, h, r);
    // Runs of lit pixels, row by row, joined with the runs of the row above they touch.
    let mut runs: Vec<(u32, u32, u32)> = Vec::new(); // (y, x0, x1 inclusive)
    let mut row_start = vec![0usize; h + 1];
    for y in 0..h {
        row_start[y] = runs.len();
        if !row_lit[y] {
            continue;
        }
        let row = &lit[y * w..(y + 1) * w];
        let mut x = 0;
        while x < w {
            if row[x] {
                let x0 = x;
                while x < w && row[x] {
                    x += 1;
                }
                runs.push((y as u32, x0 as u32, x as u32 - 1));
            } else {
                x += 1;
            }
        }
    }
    row_start[h] = runs.len();
    let mut sets = Sets::new(runs.len());
    for y in 1..h {
        let (above, here) = (
            row_start[y - 1]..row_start[y],
            row_start[y]..row_start[y + 1],
        );
        let mut k = above.start;
        for i in here {
            let (_, x0, x1) = runs[i];
            // Runs above ending before x0 − 1 touch no later run of this row either.
            while k < above.end && runs[k].2 + 1 < x0 {
                k += 1;
            }
            let mut j = k;
            while j < above.end && runs[j].1 <= x1 + 1 {
                sets.union(i as u32, j as u32);
                j += 1;
            }
        }
    }
    // Each component's box and count, over its changed pixels only.
    let mut boxes: Vec<Option<Box2>> = vec![None; runs.len()];
    for (i, &(y, x0, x1)) in runs.iter().enumerate() {
        let root = sets.find(i as u32) as usize;
        let row = &changed[y as usize * w..(y as usize + 1) * w];
        for x in x0..=x1 {
            if row[x as usize] {
                let b = Box2 {
                    x0: x,
                    y0: y,
                    x1: x,
                    y1: y,
                    pixels: 1,
                };
                match &mut boxes[root] {
                    Some(a) => a.join(&b),
                    slot => *slot = Some(b),
                }
            }
        }
    }
    let mut regions: Vec<Box2> = boxes.into_iter().flatten().collect();
    merge_near(&mut regions);
    regions.sort_by(|a, b| {
        b.pixels
            .cmp(&a.pixels)
            .then(a.y0.cmp(&b.y0))
            .then(a.x0.cmp(&b.x0))
    });
    ChangedRegions {
        count: regions.len(),
        largest: regions
            .iter()
            .take(MAX_REGIONS)
            .map(|b| ChangedRegion {
                x: b.x0,
                y: b.y0,
                width: b.x1 - b.x0 + 1,
                height: b.y1 - b.y0 + 1,
                pixels: b.pixels,
            })
            .collect(),
    }
}

/// Merges boxes that come within [`REGION_GAP`] of each other until no two do.
fn merge_near(boxes: &mut Vec<Box2>) {
    loop {
        // Sweep over x: each box against the boxes that start before it and may still reach it.
        let mut order: Vec<usize> = (0..boxes.len()).collect();
        order.sort_by_key(|&i| (boxes[i].x0, boxes[i].y0));
        let mut sets = Sets::new(boxes.len());
        let mut active: Vec<usize> = Vec::new();
        let mut merged = false;
        for &i in &order {
            let b = boxes[i];
            active.retain(|&j| boxes[j].x1.saturating_add(REGION_GAP + 1) >= b.x0);
            for &j in &active {
                if boxes[j].near(&b) {
                    merged |= sets.union(i as u32, j as u32);
                }
            }
            active.push(i);
        }
        if !merged {
            return;
        }
        let mut joined: Vec<Option<Box2>> = vec![None; boxes.len()];
        for (i, b) in boxes.iter().enumerate() {
            let root = sets.find(i as u32) as usize;
            match &mut joined[root] {
                Some(a) => a.join(b),
                slot => *slot = Some(*b),
            }
        }
        *boxes = joined.into_iter().flatten().collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(w: u32, h: u32, on: &[(u32, u32)]) -> Vec<bool> {
        let mut m = vec![false; (w * h) as usize];
        for &(x, y) in on {
            m[(y * w + x) as usize] = true;
        }
        m
    }

    fn block(x0: u32, y0: u32, w: u32, h: u32) -> Vec<(u32, u32)> {
        (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| (x, y)))
            .collect()
    }

    #[test]
    fn one_pixel_is_one_box_of_one_pixel() {
        for &(x, y) in &[(37, 23), (0, 0), (63, 47), (0, 47)] {
            let r = changed_regions(64, 48, &mask(64, 48, &[(x, y)]));
            assert_eq!(r.count, 1);
            assert_eq!(
                r.largest,
                vec![ChangedRegion {
                    x,
                    y,
                    width: 1,
                    height: 1,
                    pixels: 1
                }]
            );
        }
        assert_eq!(
            changed_regions(8, 8, &[false; 64]),
            ChangedRegions::default()
        );
    }

    #[test]
    fn two_blobs_apart_are_two_boxes_largest_first_and_near_ones_merge() {
        // A 7×4 block and an L of 5 pixels far from it.
        let mut on = block(40, 30, 7, 4);
        on.extend([(3, 5), (3, 6), (3, 7), (4, 7), (5, 7)]);
        let r = changed_regions(64, 48, &mask(64, 48, &on));
        assert_eq!(r.count, 2);
        assert_eq!(
            r.largest,
            vec![
                ChangedRegion {
                    x: 40,
                    y: 30,
                    width: 7,
                    height: 4,
                    pixels: 28
                },
                ChangedRegion {
                    x: 3,
                    y: 5,
                    width: 3,
                    height: 3,
                    pixels: 5
                },
            ]
        );
        // Diagonal neighbours touch; REGION_GAP unchanged pixels between still merge, one more
        // does not.
        let diagonal = changed_regions(16, 16, &mask(16, 16, &[(2, 2), (3, 3), (4, 4)]));
        assert_eq!(diagonal.count, 1);
        let g = REGION_GAP;
        let near = changed_regions(32, 8, &mask(32, 8, &[(1, 1), (2 + g, 1)]));
        assert_eq!(near.count, 1, "{near:?}");
        assert_eq!((near.largest[0].width, near.largest[0].pixels), (g + 2, 2));
        let far = changed_regions(32, 8, &mask(32, 8, &[(1, 1), (3 + g, 1)]));
        assert_eq!(far.count, 2, "{far:?}");
        // Boxes that come near merge even when no two of their pixels are: an L's box and a
        // pixel inside its corner's reach.
        let mut l = block(0, 0, 1, 12);
        l.extend(block(0, 11, 12, 1));
        l.push((10, 1)); // 10 from the vertical bar, 9 above the horizontal one
        let r = changed_regions(16, 16, &mask(16, 16, &l));
        assert_eq!(r.count, 1, "{r:?}");
        assert_eq!(r.largest[0].pixels, 24);
    }

    /// The rule itself, slowly: every changed pixel its own box, any two boxes within
    /// REGION_GAP merged until none are.
    fn by_the_rule(w: u32, h: u32, m: &[bool]) -> Vec<ChangedRegion> {
        let mut boxes: Vec<Box2> = (0..w * h)
            .filter(|&i| m[i as usize])
            .map(|i| Box2 {
                x0: i % w,
                y0: i / w,
                x1: i % w,
                y1: i / w,
                pixels: 1,
            })
            .collect();
        'again: loop {
            for i in 0..boxes.len() {
                for j in i + 1..boxes.len() {
                    if boxes[i].near(&boxes[j]) {
                        let b = boxes.swap_remove(j);
                        boxes[i].join(&b);
                        continue 'again;
                    }
                }
            }
            break;
        }
        let mut out: Vec<ChangedRegion> = boxes
            .iter()
            .map(|b| ChangedRegion {
                x: b.x0,
                y: b.y0,
                width: b.x1 - b.x0 + 1,
                height: b.y1 - b.y0 + 1,
                pixels: b.pixels,
            })
            .collect();
        out.sort_by_key(|r| (std::cmp::Reverse(r.pixels), r.y, r.x));
        out
    }

    #[test]
    fn random_masks_give_the_regions_of_the_rule() {
        let mut rng = crate::rng::SplitMix64::new(11);
        let (w, h) = (48, 32);
        for round in 0..60 {
            let density = [0.002, 0.01, 0.03, 0.1][round % 4];
            let m: Vec<bool> = (0..w * h).map(|_| rng.unit() < density).collect();
            let fast = changed_regions(w, h, &m);
            let slow = by_the_rule(w, h, &m);
            assert_eq!(fast.count, slow.len(), "round {round}");
            let listed: Vec<ChangedRegion> = slow.into_iter().take(MAX_REGIONS).collect();
            assert_eq!(fast.largest, listed, "round {round}");
        }
    }

    #[test]
    fn many_regions_are_capped_with_their_count() {
        let (w, h) = (200, 60);
        let on: Vec<(u32, u32)> = (0..30)
            .map(|k| ((k % 15) * 13 + 1, (k / 15) * 20 + 5))
            .collect();
        let r = changed_regions(w, h, &mask(w, h, &on));
        assert_eq!(r.count, 30);
        assert_eq!(r.largest.len(), MAX_REGIONS);
        assert_eq!(r.more(), 30 - MAX_REGIONS);
        // Equal sizes list top to bottom, left to right.
        assert_eq!((r.largest[0].x, r.largest[0].y), (1, 5));
        assert_eq!((r.largest[1].x, r.largest[1].y), (14, 5));
        assert_eq!((r.largest[15].x, r.largest[15].y), (1, 25));
    }
}
