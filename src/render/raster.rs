//! Triangle setup, clipping and scan conversion with exact edge functions.
//!
//! Vertices are snapped to a fixed-point grid of 1/256 sample and the three edge functions are
//! evaluated in 64-bit integers, so coverage is exact: with the top-left fill rule a sample on
//! an edge shared by two triangles belongs to exactly one of them, and a mesh has neither cracks
//! nor double-blended seams. Each row's covered span is solved from the edge functions directly
//! (one integer division per edge) instead of testing every sample of the bounding box.
//!
//! Sample space has its origin at the image's top-left corner, x right and y down, one unit per
//! sample; sample `(i, j)` is centred at `(i + ½, j + ½)`. The depth key is affine in screen
//! space and larger when nearer: 1/w for perspective, minus the distance for orthographic
//! projections; no far plane is needed (a fixed camera may set one). Triangles crossing the near
//! or far plane or a guard band of
//! [`GUARD_BAND`] times the image (which bounds the fixed-point range) are clipped in clip
//! space; an intersection on a shared edge is computed from the edge's endpoints in a canonical
//! order, so neighbours agree on it bit for bit.

use std::ops::Range;

use glam::{Vec3, Vec4};

/// Fractional bits of fixed-point sample coordinates.
const SUB_BITS: u32 = 8;
const ONE: i64 = 1 << SUB_BITS;
const HALF: i64 = ONE / 2;

/// How far outside the image (in image widths and heights from its centre, NDC units) geometry
/// is kept before clipping: large enough that clipping is rare, small enough that 8192 pixels
/// at 8× supersampling stay far inside 64-bit edge functions.
pub(crate) const GUARD_BAND: f32 = 4.0;

/// `Tri::corners` of a triangle that was not clipped.
pub(crate) const NOT_CLIPPED: u32 = u32::MAX;

/// A projected vertex in sample space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScreenVertex {
    /// Sample-space x.
    pub x: f32,
    /// Sample-space y (down).
    pub y: f32,
    /// Depth key (larger is nearer).
    pub z: f32,
    /// 1/w, for perspective-correct interpolation.
    pub inv_w: f32,
}

/// The sample grid and the projection's kind.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Viewport {
    /// Samples across.
    pub width: u32,
    /// Samples down.
    pub height: u32,
    /// Whether w is the distance (perspective) or 1 (orthographic).
    pub perspective: bool,
    /// Distance of the near plane.
    pub near: f32,
    /// Distance of the far plane (infinite for none).
    pub far: f32,
}

/// Planes a clip-space point can lie outside of, as [`Viewport::outcode`] bits.
const PLANES: usize = 6;

impl Viewport {
    /// Projects clip coordinates `(x, y, d, w)` (inside the near plane and guard band).
    #[inline]
    pub fn project(&self, c: Vec4) -> ScreenVertex {
        let inv_w = 1.0 / c.w;
        ScreenVertex {
            x: (c.x * inv_w * 0.5 + 0.5) * self.width as f32,
            y: (0.5 - c.y * inv_w * 0.5) * self.height as f32,
            z: if self.perspective { inv_w } else { -c.z },
            inv_w,
        }
    }

    /// Bit `k` set when `c` lies outside plane `k` (near, the guard band's four sides, far).
    #[inline]
    pub fn outcode(&self, c: Vec4) -> u8 {
        (0..PLANES).fold(0, |code, k| {
            code | (((self.distance(k, c) < 0.0) as u8) << k)
        })
    }

    /// Signed distance-like value of `c` to plane `k`, non-negative inside.
    #[inline]
    fn distance(&self, k: usize, c: Vec4) -> f32 {
        let g = GUARD_BAND * c.w;
        match k {
            0 => c.z - self.near,
            1 => g - c.x,
            2 => g + c.x,
            3 => g - c.y,
            4 => g + c.y,
            _ => self.far - c.z,
        }
    }

    /// Clips triangle `tri` (clip coordinates and barycentric coordinates in the source
    /// triangle) against the planes in `outside` into the convex polygon `out`; returns its
    /// vertex count (0, or 3 to 9).
    pub fn clip(&self, tri: [ClipVertex; 3], outside: u8, out: &mut [ClipVertex; 9]) -> usize {
        let mut scratch = [tri[0]; 9];
        out[..3].copy_from_slice(&tri);
        let mut n = 3;
        for k in (0..PLANES).filter(|k| outside & (1 << k) != 0) {
            scratch[..n].copy_from_slice(&out[..n]);
            let mut m = 0;
            for i in 0..n {
                let (p, q) = (scratch[i], scratch[(i + 1) % n]);
                let (dp, dq) = (self.distance(k, p.clip), self.distance(k, q.clip));
                if dp >= 0.0 {
                    out[m] = p;
                    m += 1;
                }
                if (dp >= 0.0) != (dq >= 0.0) {
                    out[m] = intersection(p, dp, q, dq);
                    m += 1;
                }
            }
            n = m;
            if n < 3 {
                return 0;
            }
        }
        n
    }
}

/// A sample-space coordinate in fixed point, rounded to the nearest step (halves up). Exact
/// in f64, and free of the library call `f32::round` makes without SSE4.1.
#[inline]
pub(crate) fn snap(c: f32) -> i64 {
    let v = c as f64 * ONE as f64 + 0.5;
    let t = v as i64;
    t - ((t as f64) > v) as i64
}

/// A triangle's vertices in sample space, snapped to the fixed-point grid (by [`snap`]), with
/// their depth keys and 1/w.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Snapped {
    pub x: [i64; 3],
    pub y: [i64; 3],
    pub z: [f32; 3],
    pub inv_w: [f32; 3],
}

impl Snapped {
    /// Vertices `v` snapped.
    #[inline]
    pub fn of(v: [ScreenVertex; 3]) -> Snapped {
        Snapped {
            x: v.map(|p| snap(p.x)),
            y: v.map(|p| snap(p.y)),
            z: v.map(|p| p.z),
            inv_w: v.map(|p| p.inv_w),
        }
    }
}

/// A vertex during clipping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClipVertex {
    /// Clip coordinates `(x, y, d, w)`.
    pub clip: Vec4,
    /// Barycentric coordinates in the source triangle.
    pub bary: Vec3,
}

/// Where edge `p`–`q` crosses a plane, computed from the endpoints in a fixed order so that
/// both triangles sharing the edge get the same point.
fn intersection(p: ClipVertex, dp: f32, q: ClipVertex, dq: f32) -> ClipVertex {
    let (a, da, b, db) = if p.clip.to_array() < q.clip.to_array() {
        (p, dp, q, dq)
    } else {
        (q, dq, p, dp)
    };
    let t = da / (da - db);
    ClipVertex {
        clip: a.clip + (b.clip - a.clip) * t,
        bary: a.bary + (b.bary - a.bary) * t,
    }
}

/// A triangle set up for scan conversion and shading. Its fixed-point vertices are ordered so
/// that the signed area is positive (clockwise on screen, y down).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tri {
    x: [i32; 3],
    y: [i32; 3],
    /// Sample columns that can be covered, clamped to the image.
    columns: (u32, u32),
    /// Sample rows that can be covered, clamped to the image.
    pub rows: (u32, u32),
    /// q at the origin, where q = Σ bᵢ/wᵢ over the screen-space barycentric coordinates bᵢ
    /// and uₖ = bₖ/wₖ: all affine in screen space, and the perspective-correct weight of
    /// vertex k is uₖ/q. At the origin (vertex 0) u1 and u2 are 0, so (q, u1, u2) there is
    /// `(persp_q, 0, 0)`: only q is stored (8 bytes less a record).
    pub persp_q: f32,
    /// d/dx of (q, u1, u2).
    pub persp_dx: Vec3,
    /// d/dy of (q, u1, u2).
    pub persp_dy: Vec3,
    /// Depth key at the origin and its gradient.
    z: [f32; 3],
    /// Range of the depth key over the triangle (interpolation never leaves it).
    z_range: [f32; 2],
    /// Source vertex indices: in the order of the planes, or the source triangle's own when
    /// clipped (then [`Tri::corners`] maps the planes to them).
    pub verts: [u32; 3],
    /// Index into the frame's draws.
    pub draw: u32,
    /// Index into the frame's clipped-corner table, or [`NOT_CLIPPED`].
    pub corners: u32,
    /// ±1: turns the interpolated or geometric normal toward the visible side.
    pub normal_sign: f32,
    /// Mip levels of the base colour texture for one sample's and one pixel's footprint.
    pub levels: [u8; 2],
    /// Whether those footprints sample the nearest texel (the sampler's filter for
    /// magnification or minification, whichever the footprint does).
    pub nearest: [bool; 2],
}

impl Tri {
    /// Snaps and sets up a triangle whose samples fall in a `width` × `height` sample grid.
    /// `keep(counter_clockwise)` decides, before the costly part, whether to go on: it learns
    /// whether the vertices are counter-clockwise in y-up terms (glTF's front winding, before
    /// any mirroring). Returns `None` when the triangle has no area, is not kept or covers no
    /// sample, otherwise the triangle (its vertices swapped into clockwise order
    /// if need be) and that winding.
    #[cfg(test)]
    pub fn new(
        v: [ScreenVertex; 3],
        verts: [u32; 3],
        width: u32,
        height: u32,
        keep: impl FnOnce(bool) -> bool,
    ) -> Option<(Tri, bool)> {
        Culled::of(Snapped::of(v), verts, width, height, keep).map(Culled::set_up)
    }
}

/// A triangle that the setup keeps, before its planes are made: the cheap half of the setup,
/// which decides whether a triangle is drawn and which sample rows it can cover. The setup's
/// vertex pass snaps each vertex once (rather than once for each of the six or so triangles
/// that share it), and [`Culled::of`] takes the snapped vertices.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Culled {
    x: [i64; 3],
    y: [i64; 3],
    z: [f32; 3],
    inv_w: [f32; 3],
    verts: [u32; 3],
    columns: (u32, u32),
    /// Sample rows that can be covered, clamped to the image.
    pub rows: (u32, u32),
    counter_clockwise: bool,
}

impl Culled {
    /// The triangle of snapped vertices `v`, unless it has no area, is not kept (see
    /// [`Tri::new`]) or covers no sample; its vertices swapped into clockwise order if need be.
    #[inline(always)]
    pub fn of(
        v: Snapped,
        verts: [u32; 3],
        width: u32,
        height: u32,
        keep: impl FnOnce(bool) -> bool,
    ) -> Option<Culled> {
        Culled::tested(v, verts, width, height, keep, true)
    }

    /// [`Culled::of`]; without `test_coverage`, a triangle small enough to miss every sample
    /// is taken to cover one (for vertices that [`Culled::of`] has already kept).
    #[inline(always)]
    pub fn tested(
        v: Snapped,
        mut verts: [u32; 3],
        width: u32,
        height: u32,
        keep: impl FnOnce(bool) -> bool,
        test_coverage: bool,
    ) -> Option<Culled> {
        let Snapped {
            mut x,
            mut y,
            mut z,
            mut inv_w,
        } = v;
        let area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        let counter_clockwise = area < 0;
        if area == 0 || !keep(counter_clockwise) {
            return None;
        }
        if counter_clockwise {
            z.swap(1, 2);
            inv_w.swap(1, 2);
            verts.swap(1, 2);
            x.swap(1, 2);
            y.swap(1, 2);
        }
        // A sample is a candidate if its centre lies within the vertices' extent.
        let first = |lo: i64| (lo - HALF + ONE - 1).div_euclid(ONE);
        let end = |hi: i64| (hi - HALF).div_euclid(ONE) + 1;
        let clamp = |s: i64, size: u32| s.clamp(0, size as i64) as u32;
        let columns = (
            clamp(first(x[0].min(x[1]).min(x[2])), width),
            clamp(end(x[0].max(x[1]).max(x[2])), width),
        );
        let rows = (
            clamp(first(y[0].min(y[1]).min(y[2])), height),
            clamp(end(y[0].max(y[1]).max(y[2])), height),
        );
        if columns.0 >= columns.1 || rows.0 >= rows.1 {
            return None;
        }
        // A triangle smaller than a sample often covers none, though its extent holds a
        // sample's centre: it would never be drawn, so it is not set up (a million-triangle
        // character at 512² drops most of its triangles here). The same test as `spans`, made
        // where the extent holds at most 2×2 samples: a larger triangle nearly always covers
        // one, and testing it would only repeat the rasteriser's first row. The extent's (at
        // most four) samples are tested against the edge functions one by one: `row_span`'s
        // answer without its divisions (a quarter of the setup's time, at 512² of a
        // million-triangle character, went to them).
        let small = test_coverage && rows.1 - rows.0 <= 2 && columns.1 - columns.0 <= 2;
        if small {
            let (xs, ys) = (x.map(|c| c as i32 as i64), y.map(|c| c as i32 as i64));
            if !covers_a_sample(&xs, &ys, columns, rows) {
                return None;
            }
        }
        Some(Culled {
            x,
            y,
            z,
            inv_w,
            verts,
            columns,
            rows,
            counter_clockwise,
        })
    }

    /// The triangle set up (its planes made), and whether its vertices were counter-clockwise
    /// in y-up terms.
    #[inline(always)]
    pub fn set_up(self) -> (Tri, bool) {
        let Culled {
            x,
            y,
            z,
            inv_w,
            verts,
            columns,
            rows,
            counter_clockwise,
        } = self;
        // Planes from the snapped positions, in f64 and relative to vertex 0.
        let unit = 1.0 / ONE as f64;
        let (e1x, e1y) = ((x[1] - x[0]) as f64 * unit, (y[1] - y[0]) as f64 * unit);
        let (e2x, e2y) = ((x[2] - x[0]) as f64 * unit, (y[2] - y[0]) as f64 * unit);
        let den = e1x * e2y - e1y * e2x;
        let l1 = [e2y / den, -e2x / den];
        let l2 = [-e1y / den, e1x / den];
        // A value with these vertex values, as (at the origin, d/dx, d/dy).
        let plane = |a: f64, b: f64, c: f64| {
            [
                a,
                l1[0] * (b - a) + l2[0] * (c - a),
                l1[1] * (b - a) + l2[1] * (c - a),
            ]
        };
        let zk = plane(z[0] as f64, z[1] as f64, z[2] as f64);
        let iw = inv_w.map(|w| w as f64);
        let q = plane(iw[0], iw[1], iw[2]);
        let u1 = plane(0.0, iw[1], 0.0);
        let u2 = plane(0.0, 0.0, iw[2]);
        let column = |k: usize| Vec3::new(q[k] as f32, u1[k] as f32, u2[k] as f32);
        (
            Tri {
                x: x.map(|c| c as i32),
                y: y.map(|c| c as i32),
                columns,
                rows,
                persp_q: q[0] as f32,
                persp_dx: column(1),
                persp_dy: column(2),
                z: zk.map(|c| c as f32),
                z_range: [z[0].min(z[1]).min(z[2]), z[0].max(z[1]).max(z[2])],
                verts,
                draw: 0,
                corners: NOT_CLIPPED,
                normal_sign: 1.0,
                levels: [0, 0],
                nearest: [false, false],
            },
            counter_clockwise,
        )
    }
}

impl Tri {
    /// Vertex 0 in sample space: the origin of the planes (computed from the snapped vertex
    /// rather than stored, 8 bytes less a record; an `i32` converts to the same `f32` as the
    /// `i64` it was snapped as).
    #[inline(always)]
    pub fn origin(&self) -> [f32; 2] {
        [self.x[0] as f32 / ONE as f32, self.y[0] as f32 / ONE as f32]
    }

    /// The triangle's area in samples².
    pub fn area(&self) -> f32 {
        let (x, y) = (self.x.map(|c| c as i64), self.y.map(|c| c as i64));
        let twice = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        (twice as f64 * 0.5 / (ONE * ONE) as f64) as f32
    }

    /// Mean depth key of the corners (for sorting blended triangles).
    pub fn depth_key(&self) -> f32 {
        0.5 * (self.z_range[0] + self.z_range[1])
    }

    /// Calls `f(y, x_start..x_end)` for the covered span of every row in `rows`, top to bottom.
    #[inline]
    pub fn spans(&self, rows: Range<u32>, mut f: impl FnMut(u32, Range<u32>)) {
        let (x, y) = (self.x.map(|c| c as i64), self.y.map(|c| c as i64));
        // The loop of `row_span`, written out: the rows of a large triangle are the hot loop
        // of drawing, and the compiler keeps its edges in registers this way.
        for sy in self.rows.0.max(rows.start)..self.rows.1.min(rows.end) {
            let py = sy as i64 * ONE + HALF;
            let (mut lo, mut hi) = (self.columns.0 as i64, self.columns.1 as i64);
            for e in 0..3 {
                let (ax, ay, bx, by) = (x[e], y[e], x[(e + 1) % 3], y[(e + 1) % 3]);
                let (dx, dy) = (bx - ax, by - ay);
                // Top-left rule: a sample exactly on a top or left edge is inside.
                let bias = if dy < 0 || (dy == 0 && dx > 0) { 0 } else { -1 };
                // Edge function at sample column s: base + step·s, inside when >= 0.
                let step = -dy * ONE;
                let base = -dy * (HALF - ax) + dx * (py - ay) + bias;
                if step > 0 {
                    lo = lo.max(-base.div_euclid(step));
                } else if step < 0 {
                    hi = hi.min(base.div_euclid(-step) + 1);
                } else if base < 0 {
                    hi = lo;
                }
            }
            if lo < hi {
                f(sy, lo as u32..hi as u32);
            }
        }
    }

    /// The depth key along row `sy`: `row.at(x)` for sample column x.
    #[inline]
    pub fn row_depth(&self, sy: u32) -> RowDepth {
        let origin = self.origin();
        let dy = sy as f32 + 0.5 - origin[1];
        RowDepth {
            base: self.z[0] + self.z[2] * dy,
            slope: self.z[1],
            origin: origin[0],
            range: self.z_range,
        }
    }

    /// Calls `f(x, y, depth)` for every covered sample in rows `rows`, row by row, left to right.
    #[inline]
    pub fn raster(&self, rows: Range<u32>, mut f: impl FnMut(u32, u32, f32)) {
        self.spans(rows, |sy, span| {
            let depth = self.row_depth(sy);
            for sx in span {
                f(sx, sy, depth.at(sx));
            }
        });
    }
}

/// The sample columns `lo..hi` of row `sy` inside the triangle with snapped vertices `x`, `y`
/// (clockwise in sample space), within `columns`; empty when `lo >= hi`. The same test as
/// [`Tri::spans`] (which keeps its own copy of the loop for speed), and the reference
/// `covers_a_sample` is tested against.
#[cfg(test)]
fn row_span(x: &[i64; 3], y: &[i64; 3], columns: (u32, u32), sy: u32) -> (i64, i64) {
    let py = sy as i64 * ONE + HALF;
    let (mut lo, mut hi) = (columns.0 as i64, columns.1 as i64);
    for e in 0..3 {
        let (ax, ay, bx, by) = (x[e], y[e], x[(e + 1) % 3], y[(e + 1) % 3]);
        let (dx, dy) = (bx - ax, by - ay);
        // Top-left rule: a sample exactly on a top or left edge is inside.
        let bias = if dy < 0 || (dy == 0 && dx > 0) { 0 } else { -1 };
        // Edge function at sample column s: base + step·s, inside when >= 0.
        let step = -dy * ONE;
        let base = -dy * (HALF - ax) + dx * (py - ay) + bias;
        if step > 0 {
            lo = lo.max(-base.div_euclid(step));
        } else if step < 0 {
            hi = hi.min(base.div_euclid(-step) + 1);
        } else if base < 0 {
            hi = lo;
        }
    }
    (lo, hi)
}

/// Whether the triangle with snapped vertices `x`, `y` (clockwise in sample space) covers a
/// sample of `columns` × `rows`: for some sample, every edge function (`row_span`'s, with its
/// top-left bias) is non-negative. The same answer as `row_span`'s `lo < hi` on some row, as
/// `row_span` solves each edge's inequality `base + step·s >= 0` for the integer columns `s`
/// exactly; tested here sample by sample, for extents of a few samples.
#[inline]
fn covers_a_sample(x: &[i64; 3], y: &[i64; 3], columns: (u32, u32), rows: (u32, u32)) -> bool {
    // Per edge: the edge function's value at column 0 of the sample row through y = 0, and its
    // steps per column and per row.
    let edges: [(i64, i64, i64); 3] = std::array::from_fn(|e| {
        let (ax, ay, bx, by) = (x[e], y[e], x[(e + 1) % 3], y[(e + 1) % 3]);
        let (dx, dy) = (bx - ax, by - ay);
        // Top-left rule: a sample exactly on a top or left edge is inside.
        let bias = if dy < 0 || (dy == 0 && dx > 0) { 0 } else { -1 };
        (dy, dx, ax, ay, bias)
    })
    .map(|(dy, dx, ax, ay, bias)| (-dy * (HALF - ax) - dx * ay + bias, -dy * ONE, dx));
    (rows.0..rows.1).any(|sy| {
        let py = sy as i64 * ONE + HALF;
        (columns.0..columns.1).any(|sx| {
            edges
                .iter()
                .all(|&(c, step, dx)| c + dx * py + step * sx as i64 >= 0)
        })
    })
}

/// The depth key along one row of a triangle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowDepth {
    base: f32,
    slope: f32,
    origin: f32,
    range: [f32; 2],
}

impl RowDepth {
    /// The depth key at sample column `sx`.
    #[inline(always)]
    pub fn at(&self, sx: u32) -> f32 {
        (self.base + self.slope * (sx as f32 + 0.5 - self.origin))
            .clamp(self.range[0], self.range[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;

    fn v(x: f32, y: f32, z: f32) -> ScreenVertex {
        ScreenVertex {
            x,
            y,
            z,
            inv_w: 1.0,
        }
    }

    fn tri(a: ScreenVertex, b: ScreenVertex, c: ScreenVertex) -> Tri {
        Tri::new([a, b, c], [0, 1, 2], 64, 64, |_| true)
            .expect("a visible triangle")
            .0
    }

    /// How many times each sample of a 64×64 grid is covered by `tris`.
    fn coverage(tris: &[Tri]) -> Vec<u32> {
        let mut count = vec![0u32; 64 * 64];
        for t in tris {
            t.raster(0..64, |x, y, _| count[(y * 64 + x) as usize] += 1);
        }
        count
    }

    #[test]
    fn a_right_triangle_covers_the_samples_strictly_inside_plus_its_top_left_edges() {
        // Legs of 8 along the axes: the 8 sample centres on the hypotenuse (a right edge) are
        // out, the 28 below it are in.
        let t = tri(v(0.0, 0.0, 0.0), v(8.0, 0.0, 0.0), v(0.0, 8.0, 0.0));
        assert_eq!(coverage(&[t]).iter().sum::<u32>(), 28);
        // The other half of the square gets the diagonal: 36.
        let u = tri(v(8.0, 0.0, 0.0), v(8.0, 8.0, 0.0), v(0.0, 8.0, 0.0));
        assert_eq!(coverage(&[u]).iter().sum::<u32>(), 36);
        // Shifted by half a sample, the legs pass through sample centres: the left and top
        // edges take them (8 + 7 + ... + 1 = 36), the hypotenuse does not.
        let w = tri(v(0.5, 0.5, 0.0), v(8.5, 0.5, 0.0), v(0.5, 8.5, 0.0));
        assert_eq!(coverage(&[w]).iter().sum::<u32>(), 36);
    }

    #[test]
    fn triangles_sharing_edges_cover_every_sample_exactly_once() {
        // A fan of awkward triangles around an off-grid centre, tiling an inner rectangle,
        // with edges through sample centres and at arbitrary slopes, in both windings.
        let c = v(31.5, 20.5, 0.0);
        let ring = [
            (3.0, 2.5),
            (20.25, 2.5),
            (60.5, 2.5),
            (60.5, 30.0),
            (60.5, 61.0),
            (33.3, 61.0),
            (3.0, 61.0),
            (3.0, 40.5),
        ]
        .map(|(x, y)| v(x, y, 0.0));
        let tris: Vec<Tri> = (0..ring.len())
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                if i % 2 == 0 {
                    tri(c, a, b)
                } else {
                    tri(c, b, a)
                }
            })
            .collect();
        let count = coverage(&tris);
        for sy in 0..64u32 {
            for sx in 0..64u32 {
                let (cx, cy) = (sx as f32 + 0.5, sy as f32 + 0.5);
                let inside = (3.0..60.5).contains(&cx) && (2.5..61.0).contains(&cy);
                assert_eq!(
                    count[(sy * 64 + sx) as usize],
                    inside as u32,
                    "sample ({sx}, {sy})"
                );
            }
        }
    }

    #[test]
    fn depth_interpolates_across_the_triangle_and_winding_is_reported() {
        let (t, ccw) = Tri::new(
            [v(0.0, 0.0, 1.0), v(16.0, 0.0, 1.0), v(0.0, 16.0, 0.0)],
            [0, 1, 2],
            64,
            64,
            |_| true,
        )
        .unwrap();
        assert!(
            !ccw,
            "clockwise on a y-down screen is clockwise in y-up terms"
        );
        let mut depth = vec![f32::NAN; 64 * 64];
        t.raster(0..64, |x, y, z| depth[(y * 64 + x) as usize] = z);
        // z falls from 1 at the top edge to 0 at the bottom vertex, following y.
        assert_approx_eq(depth[0], 1.0 - 0.5 / 16.0, 1e-6, "depth at the top");
        let d = depth[(10 * 64 + 2) as usize];
        assert_approx_eq(d, 1.0 - 10.5 / 16.0, 1e-6, "depth on row 10");
        let (u, ccw) = Tri::new(
            [v(0.0, 0.0, 1.0), v(0.0, 16.0, 0.0), v(16.0, 0.0, 1.0)],
            [0, 1, 2],
            64,
            64,
            |_| true,
        )
        .unwrap();
        assert!(ccw, "the triangle was counter-clockwise");
        assert_eq!(u.verts, [0, 2, 1], "swapped into clockwise order");
    }

    #[test]
    fn degenerate_and_off_screen_triangles_are_dropped() {
        let t = Tri::new(
            [v(0.0, 0.0, 0.0), v(5.0, 5.0, 0.0), v(10.0, 10.0, 0.0)],
            [0, 1, 2],
            64,
            64,
            |_| true,
        );
        assert!(t.is_none(), "{:?}", t.map(|(t, _)| t.verts));
        let t = Tri::new(
            [v(-9.0, 0.0, 0.0), v(-1.0, 0.0, 0.0), v(-5.0, 9.0, 0.0)],
            [0, 1, 2],
            64,
            64,
            |_| true,
        );
        assert!(t.is_none(), "{:?}", t.map(|(t, _)| t.verts));
        let t = Tri::new(
            [v(1.1, 1.1, 0.0), v(1.4, 1.1, 0.0), v(1.1, 1.4, 0.0)],
            [0, 1, 2],
            64,
            64,
            |_| true,
        );
        assert!(t.is_none(), "{:?}", t.map(|(t, _)| t.verts));
    }

    #[test]
    fn a_triangle_whose_extent_holds_a_sample_centre_but_covers_none_is_dropped() {
        // From (0.2, 0.2) to (1.0, 1.0): its extent holds the centre (0.5, 0.5), which lies
        // just outside its hypotenuse (y = x - 0.1 through the centre's row would need x = 0.6).
        let sliver = [v(0.2, 0.1, 0.0), v(1.0, 0.9, 0.0), v(1.0, 1.0, 0.0)];
        let tri = Tri::new(sliver, [0, 1, 2], 64, 64, |_| true);
        assert!(tri.is_none(), "{:?}", tri.map(|(t, _)| (t.rows, t.columns)));
        // Moved so that the centre (0.5, 0.5) falls inside, it is kept and covers that sample.
        let kept = [v(0.2, 0.1, 0.0), v(1.0, 0.9, 0.0), v(0.2, 1.0, 0.0)];
        let t = tri_of(kept);
        let mut covered = Vec::new();
        t.raster(0..64, |x, y, _| covered.push((x, y)));
        assert_eq!(covered, [(0, 0)]);
    }

    fn tri_of(v: [ScreenVertex; 3]) -> Tri {
        tri(v[0], v[1], v[2])
    }

    #[test]
    fn clipping_at_the_near_plane_keeps_the_part_in_front_and_agrees_on_shared_edges() {
        let vp = Viewport {
            width: 64,
            height: 64,
            perspective: true,
            near: 0.5,
            far: f32::INFINITY,
        };
        let cv = |x: f32, y: f32, d: f32, bary: Vec3| ClipVertex {
            clip: Vec4::new(x, y, d, d),
            bary,
        };
        let (a, b) = (cv(0.0, 0.0, 2.0, Vec3::X), cv(0.3, 0.0, -1.0, Vec3::Y));
        let c = cv(0.0, 0.3, 2.0, Vec3::Z);
        let mut out = [a; 9];
        let n = vp.clip([a, b, c], vp.outcode(b.clip), &mut out);
        assert_eq!(n, 4);
        for p in &out[..n] {
            assert!(
                p.clip.z >= 0.5 - 1e-6,
                "behind the near plane: {:?}",
                p.clip
            );
            let sum = p.bary.x + p.bary.y + p.bary.z;
            assert_approx_eq(sum, 1.0, 1e-6, "barycentric weights");
        }
        // The neighbour across a-b, listed the other way round, gets the same crossing point.
        let d = cv(0.3, 0.3, 2.0, Vec3::Z);
        let mut other = [a; 9];
        let m = vp.clip([b, a, d], vp.outcode(b.clip), &mut other);
        let crossing = |poly: &[ClipVertex]| {
            poly.iter()
                .find(|p| (p.clip.z - 0.5).abs() < 1e-6 && p.clip.y == 0.0)
                .map(|p| p.clip)
        };
        assert_eq!(crossing(&out[..n]), crossing(&other[..m]));
        // Entirely behind: nothing.
        let behind = [
            cv(0.0, 0.0, -1.0, Vec3::X),
            cv(1.0, 0.0, -1.0, Vec3::Y),
            cv(0.0, 1.0, -2.0, Vec3::Z),
        ];
        assert_eq!(vp.clip(behind, 1, &mut out), 0);
    }

    #[test]
    fn the_small_triangle_test_agrees_with_the_row_spans() {
        // Triangles within a few samples of each other, snapped to the grid: whether they
        // cover a sample of their (clamped) extent, sample by sample and by row spans.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |range: i64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % range as u64) as i64
        };
        let (mut covered, mut empty) = (0, 0);
        for _ in 0..200_000 {
            let x: [i64; 3] = std::array::from_fn(|_| next(3 * ONE) + 8 * ONE);
            let y: [i64; 3] = std::array::from_fn(|_| next(3 * ONE) + 8 * ONE);
            let columns = (next(12) as u32, 9 + next(4) as u32);
            let rows = (next(12) as u32, 9 + next(4) as u32);
            let area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
            let (x, y) = if area < 0 {
                ([x[0], x[2], x[1]], [y[0], y[2], y[1]])
            } else {
                (x, y)
            };
            let by_rows = (rows.0..rows.1).any(|sy| {
                let (lo, hi) = row_span(&x, &y, columns, sy);
                lo < hi
            });
            assert_eq!(
                covers_a_sample(&x, &y, columns, rows),
                by_rows,
                "{x:?} {y:?} {columns:?} {rows:?}"
            );
            if by_rows {
                covered += 1;
            } else {
                empty += 1;
            }
        }
        assert!(covered > 10_000 && empty > 10_000, "{covered} {empty}");
    }
}
