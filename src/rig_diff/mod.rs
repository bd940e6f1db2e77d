//! What changed between two versions of a rig: joints added, removed, renamed or re-parented,
//! rest transforms and inverse bind matrices, skin weights, and how far the skinned surface
//! moves apart under a set of poses.
//!
//! An image diff of a thumbnail misses a 2 mm joint move or a changed IBM; a byte diff of the
//! files reports every re-export. This compares what the rig means: joints are matched by name,
//! humanoid bone, or place ([`matching`]), then each matched pair is compared in its own terms
//! (local rest TRS, IBM, bind error, per-vertex weights), and finally both rigs are posed alike
//! and skinned, so a change that only shows in motion (weights collapsing at a bent elbow) is
//! found and located by joint region. Lengths are reported in scene units and tolerances are
//! relative to the character's size (the largest side of A's rest bounds).

pub mod matching;
mod poses;
mod text;

use glam::{Affine3A, Quat, Vec3};
use serde::Serialize;

use crate::humanoid::JointTree;
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use matching::{match_joints, JointMatching, MatchedBy};
pub use poses::{random_pose_pairs, PosePair};

/// Tolerances and choices of a rig diff.
#[derive(Debug, Clone)]
pub struct RigDiffOptions {
    /// Skin of A to compare. Default: 0.
    pub skin_a: usize,
    /// Skin of B to compare. Default: 0.
    pub skin_b: usize,
    /// Positions (rest translations, IBM translations, skinned vertices) closer than this
    /// × size are equal. Default: 1e-5.
    pub position_tolerance: f32,
    /// Rotations closer than this many degrees are equal. Default: 0.01.
    pub angle_tolerance_deg: f32,
    /// Scale factors and IBM linear parts closer than this are equal. Default: 1e-5.
    pub linear_tolerance: f32,
    /// Per-vertex weight changes up to this are equal (a re-export that requantises weights to
    /// 8 bits changes them by up to 1/510). Default: 0.002.
    pub weight_tolerance: f32,
    /// Unmatched joints closer than this × size are the same joint renamed. Default: 1e-3.
    pub match_tolerance: f32,
}

impl Default for RigDiffOptions {
    fn default() -> Self {
        RigDiffOptions {
            skin_a: 0,
            skin_b: 0,
            position_tolerance: 1e-5,
            angle_tolerance_deg: 0.01,
            linear_tolerance: 1e-5,
            weight_tolerance: 0.002,
            match_tolerance: 1e-3,
        }
    }
}

/// Why two rigs cannot be compared at all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RigDiffError {
    /// A rig has no skin of that index.
    #[error("rig {rig} has no skin {skin} (it has {count})")]
    NoSkin {
        /// `"A"` or `"B"`.
        rig: &'static str,
        /// The requested skin.
        skin: usize,
        /// How many skins the rig has.
        count: usize,
    },
}

/// The difference between two rigs. Empty lists mean "no difference of that kind".
#[derive(Debug, Clone, Serialize)]
pub struct RigDiff {
    /// Whether the rigs are equal within the tolerances.
    pub equal: bool,
    /// The character's size (largest side of A's rest bounds), the unit of relative tolerances.
    pub size: f32,
    /// Joints in A's and B's skin.
    pub joints: [usize; 2],
    /// Joints matched by a means other than their name.
    pub renamed: Vec<Renamed>,
    /// Joints of B with no counterpart in A.
    pub added: Vec<String>,
    /// Joints of A with no counterpart in B.
    pub removed: Vec<String>,
    /// Matched joints whose parent joint changed.
    pub reparented: Vec<Reparented>,
    /// Matched joints whose rest (local) transform changed.
    pub rest: Vec<RestChange>,
    /// Matched joints whose inverse bind matrix changed.
    pub bind: Vec<BindChange>,
    /// Skinned meshes that could not be paired, or whose bind geometry changed.
    pub meshes: Vec<MeshChange>,
    /// Per-vertex weight changes over the paired meshes.
    pub weights: WeightChanges,
    /// Skinned-vertex (or joint) displacement under poses, when poses were given.
    pub poses: Option<PoseDisplacement>,
}

/// A joint matched by humanoid bone or by place.
#[derive(Debug, Clone, Serialize)]
pub struct Renamed {
    /// Its name in A.
    pub from: String,
    /// Its name in B.
    pub to: String,
    /// How the pair was found.
    pub matched_by: MatchedBy,
}

/// A joint whose parent changed.
#[derive(Debug, Clone, Serialize)]
pub struct Reparented {
    /// The joint (B's name).
    pub joint: String,
    /// Its parent joint in A (A's name), `None` for a root.
    pub from: Option<String>,
    /// Its parent joint in B (B's name).
    pub to: Option<String>,
}

/// A change of a joint's rest transform (relative to its parent node).
#[derive(Debug, Clone, Serialize)]
pub struct RestChange {
    /// The joint (B's name).
    pub joint: String,
    /// How far the rest translation moved, in scene units.
    pub translation: f32,
    /// The angle between the rest rotations, in degrees.
    pub rotation_deg: f32,
    /// The largest change of a scale factor.
    pub scale: f32,
}

/// A change of a joint's inverse bind matrix.
#[derive(Debug, Clone, Serialize)]
pub struct BindChange {
    /// The joint (B's name).
    pub joint: String,
    /// The largest change of an element of the linear part.
    pub linear: f32,
    /// The change of the translation, in scene units.
    pub translation: f32,
    /// How far A's rest pose is from its bind pose (|world·IBM − I|, translations / size).
    pub bind_error_a: f32,
    /// The same for B.
    pub bind_error_b: f32,
}

/// A skinned mesh that differs beyond its weights.
#[derive(Debug, Clone, Serialize)]
pub struct MeshChange {
    /// The mesh (A's name, or B's when A has none).
    pub mesh: String,
    /// What differs.
    pub problem: String,
}

/// Weight changes over the paired meshes.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WeightChanges {
    /// Vertices compared.
    pub vertices: usize,
    /// Vertices whose weights changed beyond the tolerance.
    pub changed: usize,
    /// The largest change of one weight.
    pub largest: f32,
    /// The joints whose weights changed, most changed vertices first.
    pub joints: Vec<JointWeightChange>,
}

/// The weight changes of one joint.
#[derive(Debug, Clone, Serialize)]
pub struct JointWeightChange {
    /// The joint (B's name, or A's for a removed joint).
    pub joint: String,
    /// Vertices whose weight for this joint changed.
    pub vertices: usize,
    /// The largest change of this joint's weight.
    pub largest: f32,
}

/// How far the two rigs' skinned surfaces move apart under a set of poses.
#[derive(Debug, Clone, Serialize)]
pub struct PoseDisplacement {
    /// Poses applied.
    pub poses: usize,
    /// `"vertices"` when paired meshes were skinned, `"joints"` when only joints compare.
    pub compared: &'static str,
    /// The largest displacement, in scene units.
    pub largest: f32,
    /// Per joint region (vertices are in the region of the joint with their largest weight in
    /// A), the largest displacement and the pose that gives it; regions above tolerance only,
    /// worst first.
    pub regions: Vec<RegionDisplacement>,
}

/// The worst displacement in one joint region.
#[derive(Debug, Clone, Serialize)]
pub struct RegionDisplacement {
    /// The region's joint (A's name).
    pub joint: String,
    /// The largest displacement, in scene units.
    pub displacement: f32,
    /// The pose that gives it.
    pub pose: String,
}

/// Compares two rigs' skins, and, when `poses` are given, their skinned surfaces under each.
pub fn diff_rigs(
    a: &Rig,
    b: &Rig,
    options: &RigDiffOptions,
    poses: &[PosePair],
) -> Result<RigDiff, RigDiffError> {
    for (rig, r, skin) in [("A", a, options.skin_a), ("B", b, options.skin_b)] {
        if skin >= r.skins.len() {
            return Err(RigDiffError::NoSkin {
                rig,
                skin,
                count: r.skins.len(),
            });
        }
    }
    let (ta, tb) = (
        JointTree::from_skin(a, options.skin_a),
        JointTree::from_skin(b, options.skin_b),
    );
    let size = rest_size(a);
    let matching = match_joints(&ta, &tb, size, options.match_tolerance);
    let name_a = |i: usize| ta.names[i].clone();
    let name_b = |j: usize| tb.names[j].clone();
    let mut diff = RigDiff {
        equal: false,
        size,
        joints: [ta.len(), tb.len()],
        renamed: matching
            .pairs
            .iter()
            .filter(|&&(i, j, _)| ta.names[i] != tb.names[j])
            .map(|&(i, j, by)| Renamed {
                from: name_a(i),
                to: name_b(j),
                matched_by: by,
            })
            .collect(),
        added: matching.added.iter().map(|&j| name_b(j)).collect(),
        removed: matching.removed.iter().map(|&i| name_a(i)).collect(),
        reparented: Vec::new(),
        rest: Vec::new(),
        bind: Vec::new(),
        meshes: Vec::new(),
        weights: WeightChanges::default(),
        poses: None,
    };
    structure(a, b, &ta, &tb, &matching, options, size, &mut diff);
    let meshes = pair_meshes(a, b, options, size, &mut diff.meshes);
    diff.weights = weights(a, b, &ta, &tb, &matching, &meshes, options);
    if !poses.is_empty() {
        diff.poses = Some(poses::displacement(
            a, b, &ta, &tb, &matching, &meshes, poses, options, size,
        ));
    }
    let tol = options.position_tolerance * size;
    diff.equal = diff.renamed.is_empty()
        && diff.added.is_empty()
        && diff.removed.is_empty()
        && diff.reparented.is_empty()
        && diff.rest.is_empty()
        && diff.bind.is_empty()
        && diff.meshes.is_empty()
        && diff.weights.changed == 0
        && diff.poses.as_ref().is_none_or(|p| p.largest <= tol);
    Ok(diff)
}

fn rest_size(rig: &Rig) -> f32 {
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut world);
    character_size(posed_bounds(rig, &world))
}

/// Parents, rest transforms and inverse bind matrices of matched joints.
#[allow(clippy::too_many_arguments)]
fn structure(
    a: &Rig,
    b: &Rig,
    ta: &JointTree,
    tb: &JointTree,
    m: &JointMatching,
    o: &RigDiffOptions,
    size: f32,
    diff: &mut RigDiff,
) {
    let rest_world = |r: &Rig| {
        let mut w = WorldTransforms::new(&r.skeleton);
        forward_kinematics(&r.skeleton, &Pose::rest(&r.skeleton), &mut w);
        w
    };
    let (wa, wb) = (rest_world(a), rest_world(b));
    let (sa, sb) = (&a.skins[o.skin_a], &b.skins[o.skin_b]);
    for &(i, j, _) in &m.pairs {
        let parent_a_in_b = ta.parents[i].map(|p| m.b_of(p));
        let moved = match (parent_a_in_b, tb.parents[j]) {
            (None, None) => false,
            (Some(pa), pb) => pa != pb,
            (None, Some(_)) => true,
        };
        if moved {
            diff.reparented.push(Reparented {
                joint: tb.names[j].clone(),
                from: ta.parents[i].map(|p| ta.names[p].clone()),
                to: tb.parents[j].map(|p| tb.names[p].clone()),
            });
        }
        let (ra, rb) = (a.skeleton.rest()[ta.ids[i]], b.skeleton.rest()[tb.ids[j]]);
        let translation = (ra.translation - rb.translation).length();
        let rotation_deg = angle_deg(ra.rotation, rb.rotation);
        let scale = (ra.scale - rb.scale).abs().max_element();
        if translation > o.position_tolerance * size
            || rotation_deg > o.angle_tolerance_deg
            || scale > o.linear_tolerance
        {
            diff.rest.push(RestChange {
                joint: tb.names[j].clone(),
                translation,
                rotation_deg,
                scale,
            });
        }
        let (ia, ib) = (sa.inverse_bind[i], sb.inverse_bind[j]);
        let linear = (ia.matrix3 - ib.matrix3)
            .to_cols_array()
            .iter()
            .fold(0.0f32, |x, v| x.max(v.abs()));
        let translation = (Vec3::from(ia.translation) - Vec3::from(ib.translation)).length();
        if linear > o.linear_tolerance || translation > o.position_tolerance * size {
            diff.bind.push(BindChange {
                joint: tb.names[j].clone(),
                linear,
                translation,
                bind_error_a: bind_error(&(wa.matrices[ta.ids[i]] * ia), size),
                bind_error_b: bind_error(&(wb.matrices[tb.ids[j]] * ib), size),
            });
        }
    }
}

/// The angle between two rotations, in degrees. atan2 of the relative rotation's parts stays
/// exact near zero, where acos of a dot product rounds 1 − ε to a 0.04° angle.
fn angle_deg(a: Quat, b: Quat) -> f32 {
    let rel = a.normalize().inverse() * b.normalize();
    (2.0 * rel.xyz().length().atan2(rel.w.abs())).to_degrees()
}

fn bind_error(m: &Affine3A, size: f32) -> f32 {
    let linear = (m.matrix3 - glam::Mat3A::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0f32, |x, v| x.max(v.abs()));
    linear.max(m.translation.abs().max_element() / size)
}

/// A skinned mesh instance of A paired with one of B (indices into `Rig::instances`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeshPair {
    pub a: usize,
    pub b: usize,
}

/// Pairs the skinned meshes of both skins by name (then by order), and keeps the pairs whose
/// primitives and vertex counts agree; the others, and bind geometry that moved, are changes.
fn pair_meshes(
    a: &Rig,
    b: &Rig,
    o: &RigDiffOptions,
    size: f32,
    changes: &mut Vec<MeshChange>,
) -> Vec<MeshPair> {
    let skinned = |r: &Rig, skin: usize| -> Vec<usize> {
        (0..r.instances.len())
            .filter(|&k| r.instances[k].skin == Some(skin))
            .collect::<Vec<usize>>()
    };
    let mesh_a = |k: usize| &a.meshes[a.instances[k].mesh];
    let mesh_b = |k: usize| &b.meshes[b.instances[k].mesh];
    let (ma, mut mb) = (skinned(a, o.skin_a), skinned(b, o.skin_b));
    let mut pairs = Vec::new();
    let mut unpaired = Vec::new();
    // By name first, then what is left in order.
    for &x in &ma {
        let name = &mesh_a(x).name;
        match mb
            .iter()
            .position(|&y| !name.is_empty() && mesh_b(y).name == *name)
        {
            Some(k) => pairs.push(MeshPair {
                a: x,
                b: mb.remove(k),
            }),
            None => unpaired.push(x),
        }
    }
    let mut unpaired_a = Vec::new();
    for x in unpaired {
        if mb.is_empty() {
            unpaired_a.push(x);
        } else {
            pairs.push(MeshPair {
                a: x,
                b: mb.remove(0),
            });
        }
    }
    for x in unpaired_a {
        changes.push(MeshChange {
            mesh: mesh_a(x).name.clone(),
            problem: "skinned in A, no skinned mesh of B to pair it with".into(),
        });
    }
    for y in mb {
        changes.push(MeshChange {
            mesh: mesh_b(y).name.clone(),
            problem: "skinned in B, no skinned mesh of A to pair it with".into(),
        });
    }
    let tol = o.position_tolerance * size;
    pairs.retain(|p| {
        let (pa, pb) = (mesh_a(p.a), mesh_b(p.b));
        let name = if pa.name.is_empty() { pb.name.clone() } else { pa.name.clone() };
        if pa.primitives.len() != pb.primitives.len() {
            changes.push(MeshChange {
                mesh: name,
                problem: format!("{} primitives in A, {} in B", pa.primitives.len(), pb.primitives.len()),
            });
            return false;
        }
        for (k, (x, y)) in pa.primitives.iter().zip(&pb.primitives).enumerate() {
            if x.positions.len() != y.positions.len() {
                changes.push(MeshChange {
                    mesh: name,
                    problem: format!(
                        "primitive {k}: {} vertices in A, {} in B (weights and poses are not compared)",
                        x.positions.len(),
                        y.positions.len()
                    ),
                });
                return false;
            }
            let moved = x
                .positions
                .iter()
                .zip(&y.positions)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0f32, f32::max);
            if moved > tol {
                changes.push(MeshChange {
                    mesh: name.clone(),
                    problem: format!("primitive {k}: bind positions moved by up to {moved}"),
                });
            }
        }
        true
    });
    pairs
}

/// Per-vertex weight changes, with A's joints mapped to B's through the matching.
fn weights(
    a: &Rig,
    b: &Rig,
    ta: &JointTree,
    tb: &JointTree,
    m: &JointMatching,
    meshes: &[MeshPair],
    o: &RigDiffOptions,
) -> WeightChanges {
    // Weights are keyed by B's joint index; A's removed joints get keys past B's joints.
    let key_of_a = |i: usize| m.b_of(i).unwrap_or(tb.len() + i);
    let name_of_key = |k: usize| {
        if k < tb.len() {
            tb.names[k].clone()
        } else {
            ta.names[k - tb.len()].clone()
        }
    };
    let mut out = WeightChanges::default();
    let mut per_joint: std::collections::BTreeMap<usize, (usize, f32)> = Default::default();
    let mut wa: Vec<(usize, f32)> = Vec::new();
    let mut wb: Vec<(usize, f32)> = Vec::new();
    for p in meshes {
        let (ma, mb) = (
            &a.meshes[a.instances[p.a].mesh],
            &b.meshes[b.instances[p.b].mesh],
        );
        for (x, y) in ma.primitives.iter().zip(&mb.primitives) {
            let (Some(ia), Some(ib)) = (&x.influences, &y.influences) else {
                continue;
            };
            for v in 0..x.positions.len() {
                gather(ia, v, &mut wa, key_of_a);
                gather(ib, v, &mut wb, |j| j);
                out.vertices += 1;
                let mut changed = false;
                // Both lists are sorted by key; walk them together.
                let (mut s, mut t) = (0, 0);
                while s < wa.len() || t < wb.len() {
                    let (key, d) = match (wa.get(s), wb.get(t)) {
                        (Some(&(ka, x)), Some(&(kb, y))) if ka == kb => {
                            s += 1;
                            t += 1;
                            (ka, (x - y).abs())
                        }
                        (Some(&(ka, x)), Some(&(kb, _))) if ka < kb => {
                            s += 1;
                            (ka, x)
                        }
                        (Some(&(ka, x)), None) => {
                            s += 1;
                            (ka, x)
                        }
                        (_, Some(&(kb, y))) => {
                            t += 1;
                            (kb, y)
                        }
                        (None, None) => break,
                    };
                    if d > o.weight_tolerance {
                        changed = true;
                        let e = per_joint.entry(key).or_default();
                        e.0 += 1;
                        e.1 = e.1.max(d);
                    }
                    out.largest = out.largest.max(d);
                }
                out.changed += usize::from(changed);
            }
        }
    }
    let mut joints: Vec<JointWeightChange> = per_joint
        .into_iter()
        .map(|(k, (vertices, largest))| JointWeightChange {
            joint: name_of_key(k),
            vertices,
            largest,
        })
        .collect();
    joints.sort_by(|x, y| y.vertices.cmp(&x.vertices).then(x.joint.cmp(&y.joint)));
    out.joints = joints;
    out
}

/// The non-zero weights of vertex `v`, keyed by `key(joint)`, summed per key and sorted.
fn gather(
    infl: &crate::model::mesh::Influences,
    v: usize,
    out: &mut Vec<(usize, f32)>,
    key: impl Fn(usize) -> usize,
) {
    out.clear();
    for set in &infl.sets {
        for (&j, &w) in set.joints[v].iter().zip(&set.weights[v]) {
            if w > 0.0 {
                out.push((key(j as usize), w));
            }
        }
    }
    out.sort_by_key(|&(k, _)| k);
    out.dedup_by(|next, kept| {
        if next.0 == kept.0 {
            kept.1 += next.1;
            true
        } else {
            false
        }
    });
}

#[cfg(test)]
mod tests;
