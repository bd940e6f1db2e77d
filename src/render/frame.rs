//! One frame: triangle setup for every draw, then bands of image rows rendered independently.
//!
//! Triangles are set up once (projected, clipped, culled, snapped) and listed in every band of
//! [`BAND_ROWS`] pixel rows they touch; a frame of many triangles is set up and drawn a slab of
//! bands at a time (see [`Plan`]), so that its triangle records are never all in memory. Each
//! band then runs its own small pipeline on buffers that fit in cache: a visibility pass (depth
//! and triangle id per sample, opaque and alpha-mask triangles in draw order, the first of
//! equal depths winning), shading of the visible samples, blended triangles back to front over
//! them (tested against, but not writing, depth), and the box downsample composited over the
//! image. A band depends on nothing but its own rows and every sample is a pure function of its
//! coordinates, so bands run in parallel (rayon) and the bytes never depend on the thread count
//! or the schedule.
//!
//! Coverage and depth are always resolved per sample, which is what removes jagged edges. The
//! shading rate adapts: a pixel whose samples all see the same triangle is shaded once, at its
//! centre, with the texture's mip level for a whole pixel. Only pixels on silhouettes and
//! triangle edges pay for every sample, so 2×2 or 3×3 supersampling costs little more than
//! coverage (a 3× to 4× saving on a full frame). The trade-off, measured on the sample and the
//! shared rigs at 3×3: smooth shading matches per-sample shading within 2 levels of 8 bits on
//! all but about 0.01% of pixels; textures come out as the pixel's mip level rather than the
//! mean of finer ones, a difference of a few levels on about 0.5% of a textured rig's pixels.

use glam::{Vec3, Vec4};
use rayon::prelude::*;
use tiny_skia::Pixmap;

use super::camera::Camera;
use super::color::{ENCODE_STEPS, LINEAR_TO_SRGB, SRGB_TO_LINEAR};
use super::draw::Draw;
use super::raster::{snap, ClipVertex, Culled, Snapped, Tri, Viewport, NOT_CLIPPED};
use super::shade::{Footprint, Shader};
use crate::model::mesh::{AlphaMode, TexelFilter};

/// Pixel rows per band.
const BAND_ROWS: u32 = 16;

/// Vertices per task of the setup's vertex passes.
const VERTEX_CHUNK: usize = 4096;

/// Triangles per task of the setup.
const TRIANGLE_CHUNK: usize = 4096;

/// Triangles set up in parallel before their lists join the frame's.
const TRIANGLE_WAVE: usize = 16 * TRIANGLE_CHUNK;

/// No triangle at this sample.
const EMPTY: u32 = u32::MAX;

/// Triangles of a frame, set up and binned.
#[derive(Debug, Default)]
struct Setup {
    /// The triangles, in draw and triangle order: a chunk's list as its task set it up, kept
    /// where it was written rather than copied into one list (see [`Triangles::get`]).
    segments: Vec<Triangles>,
    /// Per band of the slab being drawn: opaque and masked triangles in draw order.
    opaque: Vec<Vec<u32>>,
    /// Per band of the slab: blended triangles, farthest first.
    blended: Vec<Vec<u32>>,
    /// The slab's first band: `opaque[0]` and `blended[0]` are its lists.
    first_band: usize,
    /// Emptied record buffers of the slab before, for the next chunks.
    pool: Vec<Triangles>,
}

/// Triangles of some draws set up, and the corners of the clipped ones (their
/// [`Tri::corners`] index this list).
#[derive(Debug, Default)]
pub(crate) struct Triangles {
    tris: Vec<Tri>,
    corners: Vec<[Vec3; 3]>,
}

/// Bits of a triangle's id that number it within its segment: a segment holds the triangles of
/// at most [`TRIANGLE_CHUNK`] source triangles, each clipped into at most 7, so fewer than
/// 2^15.
const SEGMENT_BITS: u32 = 15;

/// Segments a frame can have: ids stay below [`EMPTY`].
const MAX_SEGMENTS: usize = (EMPTY >> SEGMENT_BITS) as usize;

/// A chunk's list shorter than this joins the segment before it (when it fits) instead of
/// starting its own, so that many small draws do not use up the ids.
const SEGMENT_MIN: usize = 64;

impl Triangles {
    /// Triangle `t` of a frame's `segments` and its segment's corner table. An id is the
    /// segment's index above [`SEGMENT_BITS`] bits of place in it, so ids grow in draw and
    /// triangle order as the indices of one joined list would.
    #[inline(always)]
    pub(crate) fn get(segments: &[Triangles], t: u32) -> (&Tri, &[[Vec3; 3]]) {
        let s = &segments[(t >> SEGMENT_BITS) as usize];
        (
            &s.tris[(t & ((1 << SEGMENT_BITS) - 1)) as usize],
            &s.corners,
        )
    }
}

/// The id of triangle `local` of segment `segment` (see [`Triangles::get`]).
#[inline]
fn triangle_id(segment: usize, local: usize) -> u32 {
    ((segment as u32) << SEGMENT_BITS) | local as u32
}

/// Per-vertex scratch of the setup, reused across draws: each vertex's outcode and, inside
/// every plane, its snapped sample-space position. The clip coordinates are not kept: the few
/// triangles that need clipping compute them again from the positions (the same function of
/// the same inputs, so the same bits).
#[derive(Debug, Default)]
struct VertexScratch {
    outcode: Vec<u8>,
    screen: Vec<SnappedVertex>,
}

/// [`VertexScratch::outcode`] bit of a vertex inside every plane whose snapped position does
/// not fit [`SnappedVertex`] (only non-finite positions can do that): its triangles snap it
/// again from its position, at full width.
const WIDE: u8 = 1 << 7;

/// A vertex inside every plane, snapped to the fixed-point sample grid once for all the
/// triangles that share it (by [`snap`], as [`Tri::new`] would).
#[derive(Debug, Clone, Copy, Default)]
struct SnappedVertex {
    x: i32,
    y: i32,
    z: f32,
    inv_w: f32,
}

/// Per-band sample buffers.
#[derive(Debug, Default)]
struct BandScratch {
    depth: Vec<f32>,
    ids: Vec<u32>,
    color: Vec<Vec4>,
    /// Per sample row: the columns the opaque triangles' spans reach, `start..end`.
    extent: Vec<(u32, u32)>,
}

/// Above this many source triangles, a frame is planned in slabs (see [`Plan`]); the largest
/// number of kept triangles a slab of more than one band sets up at once. 65,536 records are
/// 7.6 MB.
const SLAB_TRIANGLES: usize = 1 << 16;

#[cfg(test)]
thread_local! {
    /// For tests: a slab size in place of [`SLAB_TRIANGLES`] on this thread (0 plans every
    /// frame, one slab for each band that holds triangles), and how many slabs the last frame
    /// drawn on it had.
    pub(crate) static SLABS_FOR_TEST: std::cell::Cell<(Option<usize>, usize)> =
        const { std::cell::Cell::new((None, 0)) };
}

/// [`SLAB_TRIANGLES`], or a test's own.
fn slab_triangles() -> usize {
    #[cfg(test)]
    if let (Some(n), _) = SLABS_FOR_TEST.get() {
        return n;
    }
    SLAB_TRIANGLES
}

/// A source triangle that the setup keeps, found by a first, cheap look at every triangle (see
/// [`Plan`]): its index in its draw, and the first and last bands that its pieces touch.
#[derive(Debug, Clone, Copy)]
struct Kept {
    index: u32,
    bands: [u16; 2],
}

/// How a frame's bands are grouped into slabs, each set up and drawn before the next.
///
/// A million-triangle character at 512² keeps about 425,000 triangles of 116 bytes: set up all
/// at once, they were half of the render's peak memory, and a fifth of the setup's time went
/// to faulting in their fresh pages. A frame of more than [`SLAB_TRIANGLES`] source triangles
/// is therefore looked at first: each triangle's cull (clipping, winding, area, coverage) and
/// the bands it touches, with the setup's code but not its planes. The bands are then grouped
/// top to bottom into slabs of at most [`SLAB_TRIANGLES`] kept triangles (a band holding more
/// is a slab of its own), and each slab sets up only the kept triangles that touch it, in
/// their order, into the record buffers the slab before it used (a whole triangle without
/// testing its coverage again; a clipped one's pieces that miss the slab's rows are dropped).
/// A band's lists are the same triangles in the same order as one setup of the whole frame
/// gives, so every pixel is the same.
#[derive(Debug)]
struct Plan {
    /// Per slab, per draw: the kept triangles that touch the slab, in order; `None` when the
    /// frame is one slab of every triangle.
    picks: Option<Vec<Vec<Vec<u32>>>>,
    slabs: Vec<std::ops::Range<usize>>,
}

impl Plan {
    fn new(draws: &[Draw], vertices: &[VertexScratch], at: &View, bands: usize) -> Plan {
        let total: usize = draws.iter().map(|d| d.triangles.len()).sum();
        let limit = slab_triangles();
        if total <= limit || bands > u16::MAX as usize {
            return Plan {
                picks: None,
                slabs: std::iter::once(0..bands).collect(),
            };
        }
        let band_samples = BAND_ROWS * at.ssaa;
        // Per draw, per chunk of its triangles (a task each): the kept ones.
        let kept: Vec<Vec<Vec<Kept>>> = draws
            .iter()
            .zip(vertices)
            .enumerate()
            .map(|(d, (draw, v))| {
                let target = at.target(draw, d, None);
                draw.triangles
                    .par_chunks(TRIANGLE_CHUNK)
                    .enumerate()
                    .map(|(c, triangles)| {
                        let mut out = Vec::new();
                        for (k, &verts) in triangles.iter().enumerate() {
                            if let Some(rows) = target.rows(v, verts) {
                                let band = |row: u32| (row / band_samples) as u16;
                                out.push(Kept {
                                    index: (c * TRIANGLE_CHUNK + k) as u32,
                                    bands: [band(rows.0), band(rows.1 - 1)],
                                });
                            }
                        }
                        out
                    })
                    .collect()
            })
            .collect();
        let mut counts = vec![0usize; bands];
        for t in kept.iter().flatten().flatten() {
            for c in &mut counts[t.bands[0] as usize..=t.bands[1] as usize] {
                *c += 1;
            }
        }
        let mut slabs = Vec::new();
        let (mut start, mut held) = (0, 0);
        for (b, &n) in counts.iter().enumerate() {
            if held > 0 && held + n > limit {
                slabs.push(start..b);
                (start, held) = (b, 0);
            }
            held += n;
        }
        slabs.push(start..bands);
        // Each kept triangle in the list of every slab it touches (nearly always one).
        let mut slab_of = vec![0u32; bands];
        for (k, slab) in slabs.iter().enumerate() {
            slab_of[slab.clone()].fill(k as u32);
        }
        let mut picks = vec![vec![Vec::new(); draws.len()]; slabs.len()];
        for (d, kept) in kept.iter().enumerate() {
            for t in kept.iter().flatten() {
                let first = slab_of[t.bands[0] as usize] as usize;
                let last = slab_of[t.bands[1] as usize] as usize;
                for slab in &mut picks[first..=last] {
                    slab[d].push(t.index);
                }
            }
        }
        Plan {
            picks: Some(picks),
            slabs,
        }
    }
}

/// What every draw of a frame is set up for.
struct View<'a> {
    camera: &'a Camera,
    viewport: &'a Viewport,
    ssaa: u32,
}

impl<'a> View<'a> {
    /// Where draw `index`'s triangles go; with `rows`, only pieces that can cover one of
    /// those sample rows are kept.
    fn target(&self, draw: &'a Draw<'a>, index: usize, rows: Option<(u32, u32)>) -> Target<'a> {
        Target {
            draw,
            index: index as u32,
            camera: self.camera,
            viewport: self.viewport,
            ssaa_lod: (self.ssaa as f32).log2(),
            rows,
        }
    }
}

/// Draws `draws` seen by `camera` into `pixmap` with `ssaa`×`ssaa` samples per pixel,
/// composited over what the pixmap holds.
pub(crate) fn draw_meshes(draws: &[Draw], camera: &Camera, ssaa: u32, pixmap: &mut Pixmap) {
    let (width, height) = (pixmap.width(), pixmap.height());
    let viewport = Viewport {
        width: width * ssaa,
        height: height * ssaa,
        perspective: camera.perspective,
        near: camera.near,
        far: camera.far,
    };
    let at = View {
        camera,
        viewport: &viewport,
        ssaa,
    };
    let bands = height.div_ceil(BAND_ROWS) as usize;
    let vertices: Vec<VertexScratch> = draws
        .iter()
        .map(|d| VertexScratch::of(d, camera, &viewport))
        .collect();
    let plan = Plan::new(draws, &vertices, &at, bands);
    #[cfg(test)]
    SLABS_FOR_TEST.set((SLABS_FOR_TEST.get().0, plan.slabs.len()));
    let band_bytes = (BAND_ROWS * width * 4) as usize;
    let data = pixmap.data_mut();
    let mut setup = Setup::default();
    for (k, slab) in plan.slabs.iter().enumerate() {
        let picks = plan.picks.as_ref().map(|p| &p[k][..]);
        setup.set_up(draws, &vertices, picks, &at, slab.clone());
        let shader = Shader {
            draws,
            segments: &setup.segments,
            light: camera.light.into(),
            rim: camera.rim.into(),
        };
        let rows = slab.start * band_bytes..(slab.end * band_bytes).min(data.len());
        data[rows]
            .par_chunks_mut(band_bytes)
            .enumerate()
            .for_each_init(BandScratch::default, |scratch, (k, rows)| {
                render_band(&shader, &setup, slab.start + k, rows, width, ssaa, scratch);
            });
        setup.recycle();
    }
}

impl VertexScratch {
    /// One pass a vertex of `draw`: clip coordinates, outcode, projection and snapping, in
    /// parallel (each vertex a pure function of its inputs).
    fn of(draw: &Draw, camera: &Camera, viewport: &Viewport) -> VertexScratch {
        let mut v = VertexScratch {
            screen: crate::huge_pages::vec_with_capacity(draw.positions.len()),
            ..Default::default()
        };
        draw.positions
            .par_iter()
            .with_min_len(VERTEX_CHUNK)
            .map(|&p| {
                let c = camera.clip(p);
                let o = viewport.outcode(c);
                if o != 0 {
                    return (SnappedVertex::default(), o);
                }
                let s = viewport.project(c);
                match (i32::try_from(snap(s.x)), i32::try_from(snap(s.y))) {
                    (Ok(x), Ok(y)) => (
                        SnappedVertex {
                            x,
                            y,
                            z: s.z,
                            inv_w: s.inv_w,
                        },
                        0,
                    ),
                    _ => (SnappedVertex::default(), WIDE),
                }
            })
            .unzip_into_vecs(&mut v.screen, &mut v.outcode);
        v
    }
}

impl Setup {
    /// Sets up the triangles of `draws` that touch bands `slab` (`picks`, the plan's kept
    /// triangles of each draw that touch it, or every triangle) and bins them into the slab's
    /// bands.
    fn set_up(
        &mut self,
        draws: &[Draw],
        vertices: &[VertexScratch],
        picks: Option<&[Vec<u32>]>,
        at: &View,
        slab: std::ops::Range<usize>,
    ) {
        let band_samples = BAND_ROWS * at.ssaa;
        self.first_band = slab.start;
        self.opaque.resize_with(slab.len(), Vec::new);
        self.blended.resize_with(slab.len(), Vec::new);
        // Sample rows of the slab: a piece of a clipped triangle outside them is left out.
        let rows = picks.map(|_| {
            (
                slab.start as u32 * band_samples,
                slab.end as u32 * band_samples,
            )
        });
        let mut lists: Vec<Triangles> = Vec::new();
        let mut blended: Vec<(f32, u32)> = Vec::new();
        for (d, (draw, v)) in draws.iter().zip(vertices).enumerate() {
            // Where this draw's triangles start: the end of the last segment.
            let first = self
                .segments
                .len()
                .checked_sub(1)
                .map_or((0, 0), |last| (last, self.segments[last].tris.len()));
            let target = at.target(draw, d, rows);
            let picked: Option<&[u32]> = picks.map(|p| &p[d][..]);
            let count = picked.map_or(draw.triangles.len(), |p| p.len());
            let source = |i: usize| match picked {
                None => draw.triangles[i],
                Some(p) => draw.triangles[p[i] as usize],
            };
            // Triangles in parallel: each is a pure function of its inputs, and the chunks'
            // triangles are joined in their order, so the list is the same on any number of
            // threads. In waves, so that the chunks' lists alive at once stay small beside the
            // frame's. Each chunk's list becomes a segment of the frame's triangles where it
            // was written (copied into one list, every kept triangle was written twice, the
            // second time into fresh pages: a third of a million-triangle render's page faults
            // and a copy of its largest buffer); only short ones join the segment before them.
            for wave in (0..count).step_by(TRIANGLE_WAVE) {
                let end = (wave + TRIANGLE_WAVE).min(count);
                let n = (end - wave).div_ceil(TRIANGLE_CHUNK);
                let pool = &mut self.pool;
                lists.resize_with(n, || pool.pop().unwrap_or_default());
                lists.par_iter_mut().enumerate().for_each(|(c, out)| {
                    let from = wave + c * TRIANGLE_CHUNK;
                    let to = (from + TRIANGLE_CHUNK).min(end);
                    out.tris.reserve_exact(to - from);
                    for i in from..to {
                        target.triangle(out, v, source(i));
                    }
                });
                for chunk in lists.drain(..) {
                    self.join(chunk);
                }
            }
            if draw.alpha == AlphaMode::Blend {
                for (k, seg) in self.segments.iter().enumerate().skip(first.0) {
                    let from = if k == first.0 { first.1 } else { 0 };
                    blended.extend(
                        (from..seg.tris.len())
                            .map(|i| (seg.tris[i].depth_key(), triangle_id(k, i))),
                    );
                }
            }
        }
        // Bin: opaque triangles in draw order, blended ones farthest (smallest key) first.
        let bands_of = |tri: &Tri| {
            let first = ((tri.rows.0 / band_samples) as usize).max(slab.start);
            let last = (((tri.rows.1 - 1) / band_samples) as usize).min(slab.end - 1);
            first - slab.start..=last - slab.start
        };
        for (k, seg) in self.segments.iter().enumerate() {
            for (i, tri) in seg.tris.iter().enumerate() {
                if draws[tri.draw as usize].alpha != AlphaMode::Blend {
                    for b in bands_of(tri) {
                        self.opaque[b].push(triangle_id(k, i));
                    }
                }
            }
        }
        blended.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, t) in &blended {
            for b in bands_of(Triangles::get(&self.segments, t).0) {
                self.blended[b].push(t);
            }
        }
    }

    /// Empties the setup for the next slab, keeping its record buffers (their pages are
    /// already the process's) for the slab's chunks to write into.
    fn recycle(&mut self) {
        for mut seg in self.segments.drain(..) {
            seg.tris.clear();
            seg.corners.clear();
            self.pool.push(seg);
        }
        self.opaque.iter_mut().for_each(Vec::clear);
        self.blended.iter_mut().for_each(Vec::clear);
    }

    /// Appends a chunk's triangles: as a segment of its own, or, when it is short (or the ids
    /// are running out) and fits, at the end of the last segment.
    fn join(&mut self, chunk: Triangles) {
        if chunk.tris.is_empty() {
            self.pool.push(chunk);
            return;
        }
        let room = 1usize << SEGMENT_BITS;
        let short = chunk.tris.len() < SEGMENT_MIN || self.segments_full();
        if let Some(last) = self.segments.last_mut() {
            if short && last.tris.len() + chunk.tris.len() <= room {
                let base = last.corners.len() as u32;
                last.tris.extend(chunk.tris.iter().map(|&tri| {
                    let mut tri = tri;
                    if tri.corners != NOT_CLIPPED {
                        tri.corners += base;
                    }
                    tri
                }));
                last.corners.extend_from_slice(&chunk.corners);
                let mut chunk = chunk;
                chunk.tris.clear();
                chunk.corners.clear();
                self.pool.push(chunk);
                return;
            }
        }
        assert!(
            self.segments.len() < MAX_SEGMENTS,
            "a frame's triangles are numbered by u32"
        );
        self.segments.push(chunk);
    }

    /// Whether one more segment would leave none for the chunks to come.
    fn segments_full(&self) -> bool {
        self.segments.len() + 1 >= MAX_SEGMENTS
    }
}

/// Where the triangles of one draw go.
struct Target<'a> {
    draw: &'a Draw<'a>,
    /// The draw's index.
    index: u32,
    camera: &'a Camera,
    viewport: &'a Viewport,
    /// The level of detail that `ssaa`×`ssaa` samples a pixel add: log2 of `ssaa`.
    ssaa_lod: f32,
    /// Sample rows `start..end`: a piece that cannot cover one of them is left out.
    rows: Option<(u32, u32)>,
}

impl Target<'_> {
    /// Sets up triangle `verts` of the draw (clipped into pieces if it crosses a plane) into
    /// `out`, unless it lies outside one plane or is culled.
    fn triangle(&self, out: &mut Triangles, v: &VertexScratch, verts: [u32; 3]) {
        let mirrored = self.draw.mirror.triangle(verts);
        self.pieces(v, verts, |screen, corners| {
            self.push(out, screen, verts, mirrored, corners)
        });
    }

    /// The sample rows that the pieces of triangle `verts` which [`Target::triangle`] keeps
    /// can cover (`first..end`, the union of theirs), or `None` when it keeps none: the cull
    /// without the costly half of the setup, the planes.
    #[inline]
    fn rows(&self, v: &VertexScratch, verts: [u32; 3]) -> Option<(u32, u32)> {
        let mirrored = self.draw.mirror.triangle(verts);
        let keep = self.keep(mirrored);
        let mut rows: Option<(u32, u32)> = None;
        self.pieces(v, verts, |screen, _| {
            let viewport = self.viewport;
            if let Some(c) = Culled::of(screen, verts, viewport.width, viewport.height, keep) {
                rows = Some(match rows {
                    None => c.rows,
                    Some(r) => (r.0.min(c.rows.0), r.1.max(c.rows.1)),
                });
            }
        });
        rows
    }

    /// Whether a triangle whose vertices are counter-clockwise (or not) is kept: glTF's front
    /// is counter-clockwise, unless the transform mirrors.
    fn keep(&self, mirrored: bool) -> impl Fn(bool) -> bool + Copy {
        let double_sided = self.draw.double_sided;
        move |counter_clockwise: bool| double_sided || counter_clockwise != mirrored
    }

    /// Calls `f(snapped, corners)` for triangle `verts` snapped, or for each piece of it
    /// clipped (with its corners' barycentric coordinates in it), unless it lies outside one
    /// plane.
    #[inline]
    fn pieces(
        &self,
        v: &VertexScratch,
        verts: [u32; 3],
        mut f: impl FnMut(Snapped, Option<[Vec3; 3]>),
    ) {
        let viewport = self.viewport;
        let [a, b, c] = verts.map(|i| i as usize);
        let codes = [v.outcode[a], v.outcode[b], v.outcode[c]];
        if codes[0] & codes[1] & codes[2] & !WIDE != 0 {
            return;
        }
        let any = codes[0] | codes[1] | codes[2];
        if any == 0 {
            let s = [v.screen[a], v.screen[b], v.screen[c]];
            let snapped = Snapped {
                x: s.map(|p| p.x as i64),
                y: s.map(|p| p.y as i64),
                z: s.map(|p| p.z),
                inv_w: s.map(|p| p.inv_w),
            };
            f(snapped, None);
            return;
        }
        let clip = |i: usize| self.camera.clip(self.draw.positions[i]);
        if any == WIDE {
            let screen = [a, b, c].map(|i| viewport.project(clip(i)));
            f(Snapped::of(screen), None);
            return;
        }
        let source = [
            ClipVertex {
                clip: clip(a),
                bary: Vec3::X,
            },
            ClipVertex {
                clip: clip(b),
                bary: Vec3::Y,
            },
            ClipVertex {
                clip: clip(c),
                bary: Vec3::Z,
            },
        ];
        let mut poly = [source[0]; 9];
        let n = viewport.clip(source, any & !WIDE, &mut poly);
        for k in 1..n.saturating_sub(1) {
            let corners = [poly[0], poly[k], poly[k + 1]];
            let screen = corners.map(|p| viewport.project(p.clip));
            f(Snapped::of(screen), Some(corners.map(|p| p.bary)));
        }
    }

    /// Sets up one triangle of the draw, or a part of one clipped (`corners`: barycentric
    /// coordinates of its corners in the `source` triangle), and keeps it unless it is culled.
    fn push(
        &self,
        s: &mut Triangles,
        screen: Snapped,
        source: [u32; 3],
        mirrored: bool,
        corners: Option<[Vec3; 3]>,
    ) {
        let (draw, viewport) = (self.draw, self.viewport);
        let keep = self.keep(mirrored);
        // A whole triangle of a slab's picks was kept by the plan's look at the same vertices:
        // its coverage need not be tested again.
        let test_coverage = self.rows.is_none() || corners.is_some();
        let (width, height) = (viewport.width, viewport.height);
        let Some(culled) = Culled::tested(screen, source, width, height, keep, test_coverage)
        else {
            return;
        };
        if let Some(rows) = self.rows {
            if culled.rows.1 <= rows.0 || culled.rows.0 >= rows.1 {
                return;
            }
        }
        let (mut tri, counter_clockwise) = culled.set_up();
        let front = counter_clockwise != mirrored;
        tri.draw = self.index;
        // The vertices the weights refer to: swapped with the corners, or the source's own.
        let swapped = counter_clockwise && corners.is_none();
        if let Some(mut c) = corners {
            if counter_clockwise {
                c.swap(1, 2);
            }
            tri.verts = source;
            tri.corners = s.corners.len() as u32;
            s.corners.push(c);
        }
        let sign = |flip: bool| if flip { -1.0 } else { 1.0 };
        tri.normal_sign = if draw.normals.is_some() {
            // Vertex normals already point outward (skinning keeps them so under mirrors).
            sign(!front)
        } else {
            // The geometric normal of the vertices in stored order, turned outward, then visible.
            sign(swapped) * sign(mirrored) * sign(!front)
        };
        if let (Some(t), Some(uv)) = (&draw.texture, draw.uv) {
            let at = |k: usize| match corners {
                Some(c) => {
                    uv[source[0] as usize] * c[k].x
                        + uv[source[1] as usize] * c[k].y
                        + uv[source[2] as usize] * c[k].z
                }
                None => uv[tri.verts[k] as usize],
            };
            let (w, h) = t.texture.size();
            let texels = (at(1) - at(0)).perp_dot(at(2) - at(0)).abs() * w as f32 * h as f32;
            let lod = 0.5 * (texels / tri.area()).max(f32::MIN_POSITIVE).log2();
            let pixel_lod = lod + self.ssaa_lod;
            tri.levels = [t.texture.level_for(lod), t.texture.level_for(pixel_lod)];
            let filter = |lod: f32| if lod > 0.0 { t.minify } else { t.magnify };
            tri.nearest = [lod, pixel_lod].map(|l| filter(l) == TexelFilter::Nearest);
        }
        s.tris.push(tri);
    }
}

fn render_band(
    shader: &Shader,
    setup: &Setup,
    band: usize,
    out: &mut [u8],
    width: u32,
    ssaa: u32,
    s: &mut BandScratch,
) {
    let row_samples = (width * ssaa) as usize;
    let pixel_rows = out.len() as u32 / (width * 4);
    let y0 = band as u32 * BAND_ROWS * ssaa;
    let rows = y0..y0 + pixel_rows * ssaa;
    let count = row_samples * (pixel_rows * ssaa) as usize;
    s.depth.clear();
    s.depth.resize(count, f32::NEG_INFINITY);
    s.ids.clear();
    s.ids.resize(count, EMPTY);
    s.extent.clear();
    s.extent.resize((pixel_rows * ssaa) as usize, (u32::MAX, 0));
    let (depth, ids, extent) = (&mut s.depth, &mut s.ids, &mut s.extent);
    let slab_band = band - setup.first_band;
    for &t in &setup.opaque[slab_band] {
        let tri = Triangles::get(&setup.segments, t).0;
        let cutoff = match shader.draws[tri.draw as usize].alpha {
            AlphaMode::Mask(cutoff) => Some(cutoff),
            _ => None,
        };
        tri.spans(rows.clone(), |y, span| {
            let row = tri.row_depth(y);
            let e = &mut extent[(y - y0) as usize];
            *e = (e.0.min(span.start), e.1.max(span.end));
            let start = (y - y0) as usize * row_samples;
            let range = start + span.start as usize..start + span.end as usize;
            let samples = depth[range.clone()].iter_mut().zip(&mut ids[range]);
            for (x, (d, id)) in span.zip(samples) {
                let z = row.at(x);
                if z > *d
                    && cutoff.is_none_or(|c| shader.alpha(t, x as f32 + 0.5, y as f32 + 0.5) >= c)
                {
                    *d = z;
                    *id = t;
                }
            }
        });
    }
    let ids = &s.ids[..];
    let covered = |py: usize| pixel_extent(&s.extent, py, ssaa, width);
    let encode: &[u8] = &LINEAR_TO_SRGB;
    let scale = 1.0 / (ssaa * ssaa) as f32;
    if setup.blended[slab_band].is_empty() {
        for (py, row) in out.chunks_exact_mut(width as usize * 4).enumerate() {
            // Pixels beyond every span of their rows see no triangle: left as they are.
            let columns = covered(py);
            let pixels = row[columns.start * 4..columns.end * 4].chunks_exact_mut(4);
            for (px, pixel) in (columns.start..).zip(pixels) {
                let sum =
                    match shade_pixel(shader, ids, row_samples, ssaa, px as u32, py as u32, y0) {
                        Pixel::Empty => continue,
                        Pixel::Uniform(c) => c,
                        Pixel::Mixed => {
                            let mut sum = Vec4::ZERO;
                            for_samples(row_samples, ssaa, px as u32, py as u32, y0, |i, x, y| {
                                if ids[i] != EMPTY {
                                    sum += shader.shade(
                                        ids[i],
                                        x as f32 + 0.5,
                                        y as f32 + 0.5,
                                        Footprint::Sample,
                                    );
                                }
                            });
                            sum * scale
                        }
                    };
                composite(pixel, sum, encode);
            }
        }
        return;
    }
    s.color.clear();
    s.color.resize(count, Vec4::ZERO);
    let color = &mut s.color;
    for py in 0..pixel_rows {
        for px in covered(py as usize).map(|px| px as u32) {
            let uniform = match shade_pixel(shader, ids, row_samples, ssaa, px, py, y0) {
                Pixel::Empty => continue,
                Pixel::Uniform(c) => Some(c),
                Pixel::Mixed => None,
            };
            for_samples(row_samples, ssaa, px, py, y0, |i, x, y| {
                color[i] = match (uniform, ids[i]) {
                    (Some(c), _) => c,
                    (None, EMPTY) => Vec4::ZERO,
                    (None, t) => shader.shade(t, x as f32 + 0.5, y as f32 + 0.5, Footprint::Sample),
                };
            });
        }
    }
    for &t in &setup.blended[slab_band] {
        Triangles::get(&setup.segments, t)
            .0
            .raster(rows.clone(), |x, y, z| {
                let i = (y - y0) as usize * row_samples + x as usize;
                if z > depth[i] {
                    let c = shader.shade(t, x as f32 + 0.5, y as f32 + 0.5, Footprint::Sample);
                    color[i] = c + color[i] * (1.0 - c.w);
                }
            });
    }
    for (py, row) in out.chunks_exact_mut(width as usize * 4).enumerate() {
        for (px, pixel) in row.chunks_exact_mut(4).enumerate() {
            let mut sum = Vec4::ZERO;
            for_samples(row_samples, ssaa, px as u32, py as u32, y0, |i, _, _| {
                sum += color[i]
            });
            if sum.w > 0.0 {
                composite(pixel, sum * scale, encode);
            }
        }
    }
}

/// The pixels of band row `py` that the opaque triangles' spans reach (empty when none does),
/// from the sample rows' `extent`: the others are empty of opaque triangles.
fn pixel_extent(extent: &[(u32, u32)], py: usize, ssaa: u32, width: u32) -> std::ops::Range<usize> {
    let n = ssaa as usize;
    let (lo, hi) = extent[py * n..(py + 1) * n]
        .iter()
        .fold((u32::MAX, 0), |(lo, hi), &(a, b)| (lo.min(a), hi.max(b)));
    if lo >= hi {
        return 0..0;
    }
    (lo / ssaa) as usize..hi.div_ceil(ssaa).min(width) as usize
}

/// What the opaque samples of a pixel show.
enum Pixel {
    /// No triangle.
    Empty,
    /// One triangle covers every sample: its colour at the pixel's centre.
    Uniform(Vec4),
    /// Several triangles or some background: shade each sample.
    Mixed,
}

/// Shades pixel `(px, py)` of the band (rows from sample row `y0`) once if one triangle covers
/// all its samples.
#[inline]
fn shade_pixel(
    shader: &Shader,
    ids: &[u32],
    row_samples: usize,
    ssaa: u32,
    px: u32,
    py: u32,
    y0: u32,
) -> Pixel {
    // Row slices of the pixel's samples, compared with an early exit: most pixels of a
    // thumbnail are background or inside one triangle, and this test runs for every pixel.
    let n = ssaa as usize;
    let base = (py * ssaa) as usize * row_samples + (px * ssaa) as usize;
    let first = ids[base];
    let uniform = (0..n).all(|j| {
        let start = base + j * row_samples;
        ids[start..start + n].iter().all(|&id| id == first)
    });
    match (uniform, first) {
        (true, EMPTY) => Pixel::Empty,
        (true, t) => {
            let n = ssaa as f32;
            Pixel::Uniform(shader.shade(
                t,
                (px as f32 + 0.5) * n,
                y0 as f32 + (py as f32 + 0.5) * n,
                Footprint::Pixel,
            ))
        }
        (false, _) => Pixel::Mixed,
    }
}

/// Calls `f(index, x, y)` for the samples of pixel `(px, py)` of a band starting at sample row
/// `y0` (`py` counts from the band's first pixel row; `x`, `y` are image sample coordinates).
#[inline(always)]
fn for_samples(
    row_samples: usize,
    ssaa: u32,
    px: u32,
    py: u32,
    y0: u32,
    mut f: impl FnMut(usize, u32, u32),
) {
    for j in 0..ssaa {
        let y = py * ssaa + j;
        for i in 0..ssaa {
            let x = px * ssaa + i;
            f(y as usize * row_samples + x as usize, x, y0 + y);
        }
    }
}

/// Puts premultiplied linear colour `c` over the premultiplied sRGB pixel `dst`.
#[inline(always)]
fn composite(dst: &mut [u8], c: Vec4, encode: &[u8]) {
    let srgb = |v: f32| encode[(v.clamp(0.0, 1.0) * ENCODE_STEPS as f32 + 0.5) as usize];
    if c.w >= 1.0 {
        dst.copy_from_slice(&[srgb(c.x), srgb(c.y), srgb(c.z), 255]);
        return;
    }
    let bg = if dst[3] == 0 {
        Vec4::ZERO
    } else {
        // Unpremultiply, decode, premultiply in linear light.
        let a = dst[3] as u32;
        let lin = |v: u8| SRGB_TO_LINEAR[((v as u32 * 255 + a / 2) / a).min(255) as usize];
        let bg_a = a as f32 / 255.0;
        Vec4::new(
            lin(dst[0]) * bg_a,
            lin(dst[1]) * bg_a,
            lin(dst[2]) * bg_a,
            bg_a,
        )
    };
    let out = c + bg * (1.0 - c.w);
    let alpha = (out.w.min(1.0) * 255.0 + 0.5) as u8;
    if alpha == 0 {
        dst.copy_from_slice(&[0, 0, 0, 0]);
        return;
    }
    let straight = out.truncate() / out.w;
    let premultiply = |v: f32| ((srgb(v) as u32 * alpha as u32 + 127) / 255) as u8;
    dst.copy_from_slice(&[
        premultiply(straight.x),
        premultiply(straight.y),
        premultiply(straight.z),
        alpha,
    ]);
}

/// Puts `layer` (premultiplied sRGB, as [`draw_meshes`] leaves it on a transparent pixmap) over
/// `pixmap` of the same size in linear light, as drawing it there directly would: covered
/// pixels are copied, edges blended as [`composite`] blends them.
pub(crate) fn composite_layer(pixmap: &mut Pixmap, layer: &Pixmap) {
    let encode: &[u8] = &LINEAR_TO_SRGB;
    let lin = &*SRGB_TO_LINEAR;
    for (dst, src) in pixmap
        .data_mut()
        .chunks_exact_mut(4)
        .zip(layer.data().chunks_exact(4))
    {
        match src[3] {
            0 => {}
            255 => dst.copy_from_slice(src),
            _ => composite(dst, linear(src, lin), encode),
        }
    }
}

/// Puts `background` under `layer` in place: the bytes [`composite_layer`] gives for `layer`
/// over a pixmap filled with `background`, without that second pixmap and its pass.
pub(crate) fn composite_under(layer: &mut Pixmap, background: tiny_skia::Color) {
    let mut filled = Pixmap::new(1, 1).expect("a 1×1 pixmap");
    filled.fill(background);
    let bg: [u8; 4] = filled.data()[..4].try_into().expect("one pixel");
    let encode: &[u8] = &LINEAR_TO_SRGB;
    let lin = &*SRGB_TO_LINEAR;
    for px in layer.data_mut().chunks_exact_mut(4) {
        match px[3] {
            0 => px.copy_from_slice(&bg),
            255 => {}
            _ => {
                let c = linear(px, lin);
                px.copy_from_slice(&bg);
                composite(px, c, encode);
            }
        }
    }
}

/// The premultiplied sRGB pixel `src` (partly covered) as premultiplied linear colour.
#[inline(always)]
fn linear(src: &[u8], lin: &[f32; 256]) -> Vec4 {
    let a = src[3];
    let alpha = a as f32 / 255.0;
    let straight = |v: u8| lin[((v as u32 * 255 + a as u32 / 2) / a as u32).min(255) as usize];
    Vec4::new(
        straight(src[0]) * alpha,
        straight(src[1]) * alpha,
        straight(src[2]) * alpha,
        alpha,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::raster::ScreenVertex;

    /// A chunk's list of `n` small triangles from column `first` on (each names its place in the
    /// frame as its first vertex), triangle k
    /// clipped (with a corner table entry marking it) when `clipped(k)`.
    fn chunk(first: u32, n: u32, clipped: impl Fn(u32) -> bool) -> Triangles {
        let mut out = Triangles::default();
        for k in 0..n {
            let x = (first + k) as f32;
            let v = |dx: f32, dy: f32| ScreenVertex {
                x: x + dx,
                y: dy,
                z: 0.5,
                inv_w: 1.0,
            };
            let (mut tri, _) = Tri::new(
                [v(0.0, 0.0), v(4.0, 0.0), v(0.0, 4.0)],
                [first + k, 0, 0],
                1 << 20,
                8,
                |_| true,
            )
            .unwrap();
            if clipped(k) {
                tri.corners = out.corners.len() as u32;
                out.corners.push([Vec3::splat((first + k) as f32); 3]);
            }
            out.tris.push(tri);
        }
        out
    }

    #[test]
    fn triangle_ids_follow_the_joined_order_and_find_their_own_corners() {
        let mut s = Setup::default();
        // A long chunk becomes a segment; short ones join the one before them; an empty one
        // adds nothing; a long one after starts the next.
        let sizes = [
            (0, 300),
            (300, 10),
            (310, 0),
            (310, 5),
            (315, 200),
            (515, 3),
        ];
        for &(first, n) in &sizes {
            s.join(chunk(first, n, |k| k % 3 == 1));
        }
        assert_eq!(s.segments.len(), 2);
        let mut ids = Vec::new();
        for (k, seg) in s.segments.iter().enumerate() {
            ids.extend((0..seg.tris.len()).map(|i| triangle_id(k, i)));
        }
        assert!(ids.windows(2).all(|w| w[0] < w[1]), "ids grow in order");
        for (source, &t) in ids.iter().enumerate() {
            let (tri, corners) = Triangles::get(&s.segments, t);
            assert_eq!(tri.verts[0], source as u32);
            match corners.get(tri.corners as usize) {
                Some(c) => assert_eq!(c[0], Vec3::splat(source as f32), "triangle {source}"),
                None => assert_eq!(tri.corners, NOT_CLIPPED),
            }
        }
        assert_eq!(ids.len(), 518);
    }
}
