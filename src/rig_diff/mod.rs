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
mod meshes;
mod options;
mod poses;
mod report;
mod structure;
mod text;

use crate::humanoid::JointTree;
use crate::model::rig::Rig;
use matching::match_joints;
pub use options::{RigDiffError, RigDiffOptions};
pub use poses::{carried_pose_pairs, random_pose_pairs, PosePair};
pub use report::{
    BindChange, JointMove, JointWeightChange, MeshChange, PoseDisplacement, RegionDisplacement,
    Renamed, Reparented, RestChange, RigDiff, WeightChanges,
};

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
    let size = options::rest_size(a);
    let matching = match_joints(&ta, &tb, options.maps(), size, options.match_tolerance);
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
        moved: Vec::new(),
        meshes: Vec::new(),
        weights: WeightChanges::default(),
        poses: None,
    };
    structure::structure(a, b, &ta, &tb, &matching, options, size, &mut diff);
    let meshes = meshes::pair_meshes(a, b, options, size, &mut diff.meshes);
    diff.weights = meshes::weights(a, b, &ta, &tb, &matching, &meshes, options);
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

#[cfg(test)]
mod tests;
