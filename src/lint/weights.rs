//! Weights: sums other than 1 (as stored, before the loader renormalised them), vertices with
//! no weight, weights on joints far from the vertex, and more influences than engines take.

use std::collections::BTreeMap;

use glam::Vec3;

use super::context::SkinContext;
use super::finding::{Finding, LintOptions, Place, Severity};
use crate::gltf_io::GltfError;

pub(super) const NOT_NORMALIZED: &str = "weights-not-normalized";
pub(super) const UNWEIGHTED: &str = "weights-unweighted-vertices";
pub(super) const FAR_JOINT: &str = "weights-far-joint";
pub(super) const TOO_MANY_INFLUENCES: &str = "weights-too-many-influences";

/// Weight sums further than this from 1 are reported. A vertex 1 m from the origin is drawn
/// 1 cm off by a viewer that does not renormalise.
const SUM_TOLERANCE: f32 = 1e-2;
/// Weights below this are rounding noise, not negative weights.
const NEGATIVE_TOLERANCE: f32 = -1e-6;
/// A vertex further than this × the height from every bone of a joint it is weighted to, and
/// by this much further than from the nearest bone of the skin, is reported.
const FAR: f32 = 0.25;
/// Weights (renormalised) below this do not count as weighting a vertex to a far joint: they
/// move it less than 5% of what its joints do.
const FAR_WEIGHT: f32 = 0.05;
/// The influences most engines take (three.js reads `JOINTS_0`/`WEIGHTS_0` only).
const ENGINE_INFLUENCES: usize = 4;

/// Vertices weighted to one joint though far from it.
#[derive(Default)]
struct Far {
    vertices: usize,
    distance: f32,
    vertex: usize,
    accessor: usize,
    weight: f32,
}

/// Runs the weight checks on every primitive the skin draws.
pub(super) fn check(
    ctx: &SkinContext,
    options: &LintOptions,
    out: &mut Vec<Finding>,
) -> Result<(), GltfError> {
    let mut far: BTreeMap<usize, Far> = BTreeMap::new();
    for (mesh, prims) in &ctx.meshes {
        for (p, rest) in prims.iter().enumerate() {
            let prim = &ctx.rig.meshes[*mesh].primitives[p];
            let Some(infl) = &prim.influences else {
                continue;
            };
            let stored = ctx.file.stored_weights(*mesh, p)?;
            let Some(&(first, _)) = stored.first() else {
                continue;
            };
            sums(&stored, first, out);
            influences(&stored, options, out);
            // Far joints, on the renormalised weights and the skinned rest positions.
            for set in &infl.sets {
                for (v, (js, ws)) in set.joints.iter().zip(&set.weights).enumerate() {
                    for (&j, &w) in js.iter().zip(ws) {
                        let j = j as usize;
                        if w < FAR_WEIGHT || j >= ctx.joint_pos.len() {
                            continue;
                        }
                        let d = bone_distance(ctx, j, rest[v]);
                        // Far from this joint's bones, and that much further than from the
                        // nearest bone: a chibi's head top is far from the head joint, which
                        // is still its nearest, and a deep chest's belly far from the spine
                        // but not much nearer a leg.
                        if d > FAR * ctx.height && d - nearest_bone(ctx, rest[v]) > FAR * ctx.height
                        {
                            let f = far.entry(j).or_default();
                            f.vertices += 1;
                            f.weight = f.weight.max(w);
                            if d > f.distance {
                                (f.distance, f.vertex, f.accessor) = (d, v, first);
                            }
                        }
                    }
                }
            }
        }
    }
    for (k, f) in far {
        let node = ctx.joint_node(k);
        out.push(Finding {
            code: FAR_JOINT,
            severity: Severity::Warning,
            place: ctx.node_place(node),
            json_path: format!("/skins/{}/joints/{k}", ctx.skin),
            message: format!(
                "{} weighted to this joint (weights up to {:.2}) though up to {:.4} ({:.0}% of the height) from its bones, further than from others' (worst vertex {} of accessor {}): posing the joint drags them along",
                if f.vertices == 1 { "1 vertex is".to_string() } else { format!("{} vertices are", f.vertices) },
                f.weight,
                f.distance,
                ctx.percent(f.distance),
                f.vertex,
                f.accessor
            ),
        });
    }
    Ok(())
}

/// The distance from `p` to joint `k`'s bones: the segments from the joint to each child
/// joint, or the joint itself when it has none.
fn bone_distance(ctx: &SkinContext, k: usize, p: Vec3) -> f32 {
    let a = ctx.joint_pos[k];
    let point = (p - a).length();
    ctx.children[k]
        .iter()
        .map(|&c| {
            let b = ctx.joint_pos[c];
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (a + t * ab)).length()
        })
        .fold(point, f32::min)
}

/// The distance from `p` to the nearest bone of the skin.
fn nearest_bone(ctx: &SkinContext, p: Vec3) -> f32 {
    (0..ctx.joint_pos.len())
        .map(|k| bone_distance(ctx, k, p))
        .fold(f32::MAX, f32::min)
}

/// Sums other than 1, negative weights and vertices without weight, on the stored weights.
fn sums(stored: &[(usize, Vec<[f32; 4]>)], first: usize, out: &mut Vec<Finding>) {
    let n = stored[0].1.len();
    let (mut off, mut lo, mut hi, mut worst, mut worst_dev) = (0usize, f32::MAX, f32::MIN, 0, 0.0);
    let mut negative = 0usize;
    let mut unweighted = Vec::new();
    for v in 0..n {
        let weights = stored.iter().flat_map(|(_, w)| w[v]);
        let (mut sum, mut positive, mut neg) = (0.0f32, false, false);
        for w in weights {
            sum += w;
            positive |= w > 0.0;
            neg |= w < NEGATIVE_TOLERANCE;
        }
        if neg {
            negative += 1;
        }
        if !positive {
            unweighted.push(v);
            continue;
        }
        let dev = (sum - 1.0).abs();
        if dev > SUM_TOLERANCE || neg {
            off += 1;
            (lo, hi) = (lo.min(sum), hi.max(sum));
            if dev > worst_dev {
                (worst, worst_dev) = (v, dev);
            }
        }
    }
    if off > 0 {
        let (severity, negatives) = if negative > 0 {
            (
                Severity::Error,
                format!(
                    "; {negative} have negative weights, which renormalising viewers treat apart (rigpose drops them, three.js keeps them)"
                ),
            )
        } else {
            (Severity::Warning, String::new())
        };
        out.push(Finding {
            code: NOT_NORMALIZED,
            severity,
            place: Place::Accessor { accessor: first },
            json_path: format!("/accessors/{first}"),
            message: format!(
                "{off} of {n} vertices' weights sum to {lo:.3}..{hi:.3} (worst vertex {worst}){negatives}; rigpose and three.js renormalise them, viewers that do not draw those vertices pulled toward or away from the origin"
            ),
        });
    }
    if let Some(&v) = unweighted.first() {
        out.push(Finding {
            code: UNWEIGHTED,
            severity: Severity::Error,
            place: Place::Accessor { accessor: first },
            json_path: format!("/accessors/{first}"),
            message: format!(
                "{} of {n} vertices have no joint weight (first vertex {v}): rigpose draws them at their bind position, three.js binds them to the skin's first joint, and a plain linear-blend shader collapses them to the origin",
                unweighted.len()
            ),
        });
    }
}

/// More non-zero influences per vertex than `--max-influences`, or (without it) weights
/// beyond the first set of four, which engines that read `JOINTS_0`/`WEIGHTS_0` only drop.
fn influences(stored: &[(usize, Vec<[f32; 4]>)], options: &LintOptions, out: &mut Vec<Finding>) {
    let n = stored[0].1.len();
    let (mut over, mut most, mut worst, mut beyond) = (0usize, 0usize, 0usize, 0f32);
    for v in 0..n {
        let mut w: Vec<f32> = stored
            .iter()
            .flat_map(|(_, w)| w[v])
            .filter(|&w| w > 0.0)
            .collect();
        let total: f32 = w.iter().sum();
        // What the engine drops: past the first set, or the smallest past the limit.
        let dropped: f32 = match options.max_influences {
            None => stored[1..]
                .iter()
                .flat_map(|(_, w)| w[v])
                .filter(|&w| w > 0.0)
                .sum(),
            Some(limit) if w.len() > limit => {
                w.sort_by(|a, b| b.total_cmp(a));
                w[limit..].iter().sum()
            }
            Some(_) => 0.0,
        };
        if dropped <= 0.0 {
            continue;
        }
        over += 1;
        if w.len() > most {
            (most, worst) = (w.len(), v);
        }
        beyond = beyond.max(dropped / total);
    }
    if over == 0 {
        return;
    }
    let (severity, set, what) = match options.max_influences {
        Some(m) => (
            Severity::Error,
            (m / ENGINE_INFLUENCES).min(stored.len() - 1),
            format!(
                "more than {m} influences (--max-influences {m}): the engine drops the smallest"
            ),
        ),
        None => (
            Severity::Warning,
            1,
            format!(
                "weights past the first {ENGINE_INFLUENCES} influences (in JOINTS_1/WEIGHTS_1 or later): engines that read JOINTS_0/WEIGHTS_0 only, three.js among them, drop them"
            ),
        ),
    };
    let accessor = stored[set].0;
    out.push(Finding {
        code: TOO_MANY_INFLUENCES,
        severity,
        place: Place::Accessor { accessor },
        json_path: format!("/accessors/{accessor}"),
        message: format!(
            "{over} of {n} vertices have {what}, up to {:.0}% of a vertex's weight (up to {most} influences, vertex {worst})",
            100.0 * beyond
        ),
    });
}
