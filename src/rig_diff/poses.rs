//! Both rigs posed alike: seeded random poses over the matched joints, and the displacement of
//! the skinned surfaces (or of the joints, when no meshes pair) per joint region.

use glam::{Affine3A, Quat, Vec3};
use rayon::prelude::*;

use super::matching::{match_joints, JointMatching};
use super::meshes::MeshPair;
use super::options::{rest_size, RigDiffError, RigDiffOptions};
use super::report::{PoseDisplacement, RegionDisplacement};
use crate::humanoid::JointTree;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::skin::{skin_vertices, SkinnedVertices};
use crate::rng::SplitMix64;

/// Largest rotation of a joint in a random pose, in degrees.
const RANDOM_POSE_MAX_ANGLE_DEG: f32 = 40.0;

/// The same pose for both rigs.
#[derive(Debug, Clone)]
pub struct PosePair {
    /// The pose's name in reports (a pose file's name, or `random-N`).
    pub name: String,
    /// The pose of rig A.
    pub a: Pose,
    /// The pose of rig B.
    pub b: Pose,
}

/// The matched joints of A's and B's skins (skeleton node indices), in A's order; an error
/// when a rig has no skin of the requested index.
fn matched_nodes(
    a: &Rig,
    b: &Rig,
    options: &RigDiffOptions,
) -> Result<Vec<(usize, usize)>, RigDiffError> {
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
    let matching = match_joints(
        &ta,
        &tb,
        options.maps(),
        rest_size(a),
        options.match_tolerance,
    );
    Ok(matching
        .pairs
        .iter()
        .map(|&(i, j, _)| (ta.ids[i], tb.ids[j]))
        .collect())
}

/// `count` seeded random poses that both rigs can take: each matched joint turns by the same
/// random rotation (up to 40°) in its own frame, in A and in B.
pub fn random_pose_pairs(
    a: &Rig,
    b: &Rig,
    options: &RigDiffOptions,
    count: usize,
    seed: u64,
) -> Result<Vec<PosePair>, RigDiffError> {
    let pairs = matched_nodes(a, b, options)?;
    let mut rng = SplitMix64::new(seed);
    Ok((0..count)
        .map(|k| {
            let (mut pa, mut pb) = (Pose::rest(&a.skeleton), Pose::rest(&b.skeleton));
            for &(na, nb) in &pairs {
                let axis = rng.direction();
                let angle = rng.range(0.0, RANDOM_POSE_MAX_ANGLE_DEG).to_radians();
                let delta = Quat::from_axis_angle(axis, angle);
                pa.locals[na].rotation = (pa.locals[na].rotation * delta).normalize();
                pb.locals[nb].rotation = (pb.locals[nb].rotation * delta).normalize();
            }
            PosePair {
                name: format!("random-{k}"),
                a: pa,
                b: pb,
            }
        })
        .collect())
}

/// Poses of A carried over to B: every joint of B matched to one of A (by name, humanoid bone
/// or place), and every other node of B named as a node of A, takes the change from rest that
/// its counterpart takes (the rotation in its own frame, the translation), so a pose written for
/// A poses a renamed B alike. B's other nodes stay at rest.
pub fn carried_pose_pairs(
    a: &Rig,
    b: &Rig,
    options: &RigDiffOptions,
    poses: Vec<(String, Pose)>,
) -> Result<Vec<PosePair>, RigDiffError> {
    let mut pairs = matched_nodes(a, b, options)?;
    let (sa, sb) = (&a.skeleton, &b.skeleton);
    let mut taken = vec![false; sb.len()];
    for &(_, nb) in &pairs {
        taken[nb] = true;
    }
    let mut by_name: std::collections::HashMap<&str, Option<usize>> = Default::default();
    for n in 0..sa.len() {
        by_name
            .entry(sa.name(n))
            .and_modify(|e| *e = None)
            .or_insert(Some(n));
    }
    for nb in (0..sb.len()).filter(|&n| !taken[n] && !sb.name(n).is_empty()) {
        if let Some(&Some(na)) = by_name.get(sb.name(nb)) {
            pairs.push((na, nb));
        }
    }
    let (rest_a, rest_b) = (Pose::rest(sa), Pose::rest(sb));
    Ok(poses
        .into_iter()
        .map(|(name, pa)| {
            let mut pb = rest_b.clone();
            for &(na, nb) in &pairs {
                let (ra, posed) = (&rest_a.locals[na], &pa.locals[na]);
                let turn = ra.rotation.inverse() * posed.rotation;
                let t = &mut pb.locals[nb];
                t.rotation = (t.rotation * turn).normalize();
                t.translation += posed.translation - ra.translation;
            }
            PosePair { name, a: pa, b: pb }
        })
        .collect())
}

/// The largest displacement per joint region over `poses`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn displacement(
    a: &Rig,
    b: &Rig,
    ta: &JointTree,
    tb: &JointTree,
    m: &JointMatching,
    meshes: &[MeshPair],
    poses: &[PosePair],
    o: &RigDiffOptions,
    size: f32,
) -> PoseDisplacement {
    // The region of every compared point: the joint (tree index of A) with the largest weight.
    let mut regions: Vec<usize> = Vec::new();
    for p in meshes {
        for prim in &a.meshes[a.instances[p.a].mesh].primitives {
            let Some(infl) = &prim.influences else {
                regions.extend(std::iter::repeat_n(usize::MAX, prim.positions.len()));
                continue;
            };
            for v in 0..prim.positions.len() {
                let mut best = (usize::MAX, 0.0f32);
                for set in &infl.sets {
                    for (&j, &w) in set.joints[v].iter().zip(&set.weights[v]) {
                        if w > best.1 {
                            best = (j as usize, w);
                        }
                    }
                }
                regions.push(best.0);
            }
        }
    }
    let by_vertices = !regions.is_empty();
    // Per pose: the displacement of every point (vertices, or matched joints).
    let per_pose: Vec<Vec<f32>> = poses
        .par_iter()
        .map(|pose| {
            let (wa, wb) = (world(a, &pose.a), world(b, &pose.b));
            if by_vertices {
                let mut out = Vec::with_capacity(regions.len());
                let (mut ja, mut jb) = (Vec::new(), Vec::new());
                a.skins[o.skin_a].joint_matrices(&wa, &mut ja);
                b.skins[o.skin_b].joint_matrices(&wb, &mut jb);
                let (mut sa, mut sb) = (SkinnedVertices::default(), SkinnedVertices::default());
                for p in meshes {
                    let (ia, ib) = (&a.instances[p.a], &b.instances[p.b]);
                    for (x, y) in a.meshes[ia.mesh]
                        .primitives
                        .iter()
                        .zip(&b.meshes[ib.mesh].primitives)
                    {
                        place(x, &ja, &wa.matrices[ia.node], &mut sa);
                        place(y, &jb, &wb.matrices[ib.node], &mut sb);
                        out.extend(
                            sa.positions
                                .iter()
                                .zip(&sb.positions)
                                .map(|(p, q)| (*p - *q).length()),
                        );
                    }
                }
                out
            } else {
                m.pairs
                    .iter()
                    .map(|&(i, j, _)| {
                        let pa = Vec3::from(wa.matrices[ta.ids[i]].translation);
                        let pb = Vec3::from(wb.matrices[tb.ids[j]].translation);
                        (pa - pb).length()
                    })
                    .collect()
            }
        })
        .collect();
    // Per region: the worst displacement and its pose, reduced in pose order (deterministic).
    let region_of = |k: usize| -> usize {
        if by_vertices {
            regions[k]
        } else {
            m.pairs[k].0
        }
    };
    let mut worst: std::collections::BTreeMap<usize, (f32, usize)> = Default::default();
    let mut largest = 0.0f32;
    for (pi, d) in per_pose.iter().enumerate() {
        for (k, &dist) in d.iter().enumerate() {
            largest = largest.max(dist);
            let e = worst.entry(region_of(k)).or_insert((0.0, pi));
            if dist > e.0 {
                *e = (dist, pi);
            }
        }
    }
    let tol = o.position_tolerance * size;
    let mut regions: Vec<RegionDisplacement> = worst
        .into_iter()
        .filter(|&(_, (d, _))| d > tol)
        .map(|(r, (d, pi))| RegionDisplacement {
            joint: if r == usize::MAX {
                "(unweighted)".into()
            } else {
                ta.names[r].clone()
            },
            displacement: d,
            pose: poses[pi].name.clone(),
        })
        .collect();
    regions.sort_by(|x, y| {
        y.displacement
            .total_cmp(&x.displacement)
            .then(x.joint.cmp(&y.joint))
    });
    PoseDisplacement {
        poses: poses.len(),
        compared: if by_vertices { "vertices" } else { "joints" },
        largest,
        regions,
    }
}

fn world(rig: &Rig, pose: &Pose) -> WorldTransforms {
    let mut w = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut w);
    w
}

/// Skinned positions of a primitive (or its node's transform when it has no influences).
fn place(
    prim: &crate::model::mesh::Primitive,
    joints: &[Affine3A],
    node: &Affine3A,
    out: &mut SkinnedVertices,
) {
    match &prim.influences {
        Some(infl) => skin_vertices(infl, joints, &prim.positions, None, out),
        None => {
            out.positions.clear();
            out.positions
                .extend(prim.positions.iter().map(|&p| node.transform_point3(p)));
        }
    }
}
