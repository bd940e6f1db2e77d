//! Retargeting: posing one character like another, bone by bone, through the humanoid map.
//!
//! The source (a BVH take, or another glTF rig) and the target rarely share a rest pose: a BVH
//! often rests in a T-pose, a glTF character in an A-pose, and the two may use different up and
//! forward axes. Copying local rotations would carry those differences into the result. So,
//! for every humanoid bone both sides map:
//!
//! 1. **Frames.** `C` turns the source's world axes into the target's: it is the rotation that
//!    takes the source's rest (left, up) directions onto the target's, snapped to the nearest
//!    axis-aligned rotation (facing and up-axis differences are quarter turns; a slightly
//!    crooked rest pose must not tilt the whole result).
//! 2. **Rest alignment.** `A_b` is the shortest-arc rotation that takes the target bone's rest
//!    direction (joint → its mapped child) onto the source bone's rest direction (in target axes).
//!    Being a pure swing, it keeps the target's own twist about the bone.
//! 3. **Motion.** The source bone's world rotation change from its rest, `ΔS_b = S_b·S0_b⁻¹`, is
//!    carried over in target axes: the target bone's world rotation is
//!    `T_b = (C·ΔS_b·C⁻¹)·A_b·T0_b`, so the bone points where the source bone points.
//! 4. **Locals.** Walking the target parent-before-child, `R_local = Q_parent⁻¹·T_b` for mapped
//!    bones (course Q1); unmapped bones keep their rest rotation.
//! 5. **Root.** The hips move by the source hips' displacement from rest, in target axes,
//!    scaled by the ratio of the hip heights (hips above the feet in the rest poses).
//!
//! Limits: world rotations are composed from local rotations, which is exact for uniform,
//! positive scales (what rigs use); under non-uniform or negative joint scale the directions
//! are approximate. Bones that have no mapped child (hands without fingers, the head) get no
//! rest alignment, only the carried motion. Fingers are retargeted when both sides map them.

pub mod clip;
pub mod contacts;
pub mod hold;
pub mod motion;

use crate::model::rotation::rotation_arc;
use glam::{Mat3, Quat, Vec3};

use crate::humanoid::{HumanBone, HumanoidMap, JointTree};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::points_size;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skeleton::Skeleton;

/// Bones a retarget needs on both sides: without them nothing sensible can be carried.
const NEEDED: &[HumanBone] = &[
    HumanBone::Hips,
    HumanBone::LeftUpperLeg,
    HumanBone::RightUpperLeg,
];

/// Directions shorter than this (in units of the character's size) are no bone.
const MIN_BONE_LENGTH: f32 = 1e-4;

/// A character to retarget from or to: its skeleton, the joints its humanoid map uses, and the
/// map (ids are skeleton indices).
#[derive(Debug, Clone, Copy)]
pub struct Character<'a> {
    /// The skeleton (rest pose = the character's rest).
    pub skeleton: &'a Skeleton,
    /// The humanoid map, in skeleton indices.
    pub map: &'a HumanoidMap,
}

/// Why two characters cannot be retargeted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RetargetError {
    /// A bone retargeting needs is not mapped on one side.
    #[error("the {side}'s humanoid map lacks {}", bones.iter().map(|b| b.name()).collect::<Vec<_>>().join(", "))]
    MissingBones {
        /// `"source"` or `"target"`.
        side: &'static str,
        /// The bones it lacks.
        bones: Vec<HumanBone>,
    },
    /// A pose does not fit its skeleton.
    #[error("the {side} pose has {got} nodes, its skeleton {want}")]
    PoseSize {
        /// `"source"` or `"target"`.
        side: &'static str,
        /// Nodes in the pose.
        got: usize,
        /// Nodes in the skeleton.
        want: usize,
    },
}

/// One bone both sides map.
#[derive(Debug, Clone, Copy)]
struct BonePair {
    source: usize,
    /// Source rest world rotation S0⁻¹ (precomputed inverse).
    source_rest_inv: Quat,
    /// A_b·T0_b: the target's aligned rest world rotation.
    aligned_rest: Quat,
}

/// A prepared source → target retarget: everything that does not depend on the frame.
#[derive(Debug, Clone)]
pub struct Retargeter {
    pairs: Vec<BonePair>,
    /// For each target node, the index into `pairs` of its bone, or `usize::MAX`.
    pair_of_target: Vec<usize>,
    frame: Quat,
    source_hips: usize,
    target_hips: usize,
    source_rest_hips: Vec3,
    target_rest_hips: Vec3,
    hip_scale: f32,
    target_rest: Pose,
    target_nodes: usize,
    source_nodes: usize,
}

/// Per-call buffers of [`Retargeter::retarget_into`], reused across frames.
#[derive(Debug, Default, Clone)]
pub struct RetargetScratch {
    source_world: Option<WorldTransforms>,
    target_rotations: Vec<Quat>,
    target_world: Option<WorldTransforms>,
}

impl Retargeter {
    /// Prepares retargeting from `source` to `target`, both in their rest poses.
    pub fn new(source: Character, target: Character) -> Result<Retargeter, RetargetError> {
        for (side, c) in [("source", &source), ("target", &target)] {
            let missing: Vec<HumanBone> = NEEDED
                .iter()
                .copied()
                .filter(|&b| c.map.get(b).is_none())
                .collect();
            if !missing.is_empty() {
                return Err(RetargetError::MissingBones {
                    side,
                    bones: missing,
                });
            }
        }
        let (sw, tw) = (rest_world(source.skeleton), rest_world(target.skeleton));
        let pos = |w: &WorldTransforms, n: usize| Vec3::from(w.matrices[n].translation);
        let rot = |w: &WorldTransforms, n: usize| w.matrices[n].to_scale_rotation_translation().1;
        let frame = axes_frame(&source, &sw).map_or(Quat::IDENTITY, |s| {
            axes_frame(&target, &tw).map_or(Quat::IDENTITY, |t| snap_to_axes(t * s.inverse()))
        });
        let size = |c: &Character, w: &WorldTransforms| {
            let pts: Vec<Vec3> = c.map.iter().map(|(_, n)| pos(w, n)).collect();
            points_size(&pts)
        };
        let (ssize, tsize) = (size(&source, &sw), size(&target, &tw));
        let mut pairs = Vec::new();
        let mut pair_of_target = vec![usize::MAX; target.skeleton.len()];
        for (bone, t) in target.map.iter() {
            let Some(s) = source.map.get(bone) else {
                continue;
            };
            // The bone's direction: towards the first mapped child bone both sides have.
            let child = HumanBone::ALL.iter().copied().find(|c| {
                c.parent() == Some(bone)
                    && source.map.get(*c).is_some()
                    && target.map.get(*c).is_some()
            });
            let align = child
                .and_then(|c| {
                    let ds = pos(&sw, source.map.get(c)?) - pos(&sw, s);
                    let dt = pos(&tw, target.map.get(c)?) - pos(&tw, t);
                    (ds.length() > MIN_BONE_LENGTH * ssize && dt.length() > MIN_BONE_LENGTH * tsize)
                        .then(|| rotation_arc(dt.normalize(), (frame * ds).normalize()))
                })
                .unwrap_or(Quat::IDENTITY);
            pair_of_target[t] = pairs.len();
            pairs.push(BonePair {
                source: s,
                source_rest_inv: rot(&sw, s).inverse(),
                aligned_rest: (align * rot(&tw, t)).normalize(),
            });
        }
        let (sh, th) = (
            source.map.get(HumanBone::Hips).unwrap_or(0),
            target.map.get(HumanBone::Hips).unwrap_or(0),
        );
        let hip_height = |c: &Character, w: &WorldTransforms, up: Vec3| -> f32 {
            let hips = pos(w, c.map.get(HumanBone::Hips).unwrap_or(0));
            let lowest = [
                HumanBone::LeftFoot,
                HumanBone::RightFoot,
                HumanBone::LeftToes,
                HumanBone::RightToes,
                HumanBone::LeftLowerLeg,
                HumanBone::RightLowerLeg,
            ]
            .iter()
            .filter_map(|&b| c.map.get(b))
            .map(|n| pos(w, n).dot(up))
            .fold(f32::INFINITY, f32::min);
            if lowest.is_finite() {
                hips.dot(up) - lowest
            } else {
                0.0
            }
        };
        let up_t = axes_frame(&target, &tw).map_or(Vec3::Y, |q| q * Vec3::Y);
        let up_s = frame.inverse() * up_t;
        let (hs, ht) = (
            hip_height(&source, &sw, up_s),
            hip_height(&target, &tw, up_t),
        );
        let hip_scale = if hs > MIN_BONE_LENGTH * ssize && ht > MIN_BONE_LENGTH * tsize {
            ht / hs
        } else if ssize > 0.0 {
            tsize / ssize
        } else {
            1.0
        };
        Ok(Retargeter {
            pairs,
            pair_of_target,
            frame,
            source_hips: sh,
            target_hips: th,
            source_rest_hips: pos(&sw, sh),
            target_rest_hips: pos(&tw, th),
            hip_scale,
            target_rest: Pose::rest(target.skeleton),
            target_nodes: target.skeleton.len(),
            source_nodes: source.skeleton.len(),
        })
    }

    /// The rotation taking source world axes to target world axes.
    pub fn frame(&self) -> Quat {
        self.frame
    }

    /// The factor applied to the hips' displacement.
    pub fn hip_scale(&self) -> f32 {
        self.hip_scale
    }

    /// Humanoid bones carried over (mapped on both sides).
    pub fn bone_count(&self) -> usize {
        self.pairs.len()
    }

    /// The target pose that makes `target` look like `source` in `source_pose`.
    pub fn retarget(
        &self,
        source: &Skeleton,
        target: &Skeleton,
        source_pose: &Pose,
    ) -> Result<Pose, RetargetError> {
        let mut out = self.target_rest.clone();
        self.retarget_into(
            source,
            target,
            source_pose,
            &mut RetargetScratch::default(),
            &mut out,
        )?;
        Ok(out)
    }

    /// [`Retargeter::retarget`] into `out`, reusing `scratch` (no allocation after the first
    /// frame).
    pub fn retarget_into(
        &self,
        source: &Skeleton,
        target: &Skeleton,
        source_pose: &Pose,
        scratch: &mut RetargetScratch,
        out: &mut Pose,
    ) -> Result<(), RetargetError> {
        if source_pose.locals.len() != self.source_nodes || source.len() != self.source_nodes {
            return Err(RetargetError::PoseSize {
                side: "source",
                got: source_pose.locals.len(),
                want: self.source_nodes,
            });
        }
        if target.len() != self.target_nodes {
            return Err(RetargetError::PoseSize {
                side: "target",
                got: target.len(),
                want: self.target_nodes,
            });
        }
        let sw = scratch
            .source_world
            .get_or_insert_with(|| WorldTransforms::new(source));
        sw.matrices.resize(source.len(), glam::Affine3A::IDENTITY);
        forward_kinematics(source, source_pose, sw);
        out.locals.clear();
        out.locals.extend_from_slice(&self.target_rest.locals);
        // World rotations of the target, composed parent-before-child.
        let rots = &mut scratch.target_rotations;
        rots.clear();
        rots.resize(target.len(), Quat::IDENTITY);
        let c = self.frame;
        for i in 0..target.len() {
            let parent = target.parent(i).map_or(Quat::IDENTITY, |p| rots[p]);
            let k = self.pair_of_target[i];
            if k == usize::MAX {
                rots[i] = (parent * out.locals[i].rotation).normalize();
                continue;
            }
            let pair = &self.pairs[k];
            let s_now = sw.matrices[pair.source].to_scale_rotation_translation().1;
            let delta = s_now * pair.source_rest_inv;
            let world = (c * delta * c.inverse() * pair.aligned_rest).normalize();
            let mut local = (parent.inverse() * world).normalize();
            if local.dot(self.target_rest.locals[i].rotation) < 0.0 {
                local = -local;
            }
            out.locals[i].rotation = local;
            rots[i] = world;
        }
        // The hips' displacement, in target axes and scale.
        let source_hips = Vec3::from(sw.matrices[self.source_hips].translation);
        let want =
            self.target_rest_hips + c * ((source_hips - self.source_rest_hips) * self.hip_scale);
        let tw = scratch
            .target_world
            .get_or_insert_with(|| WorldTransforms::new(target));
        tw.matrices.resize(target.len(), glam::Affine3A::IDENTITY);
        forward_kinematics(target, out, tw);
        let parent_world = target
            .parent(self.target_hips)
            .map_or(glam::Affine3A::IDENTITY, |p| tw.matrices[p]);
        if parent_world.matrix3.determinant().abs() > f32::EPSILON {
            out.locals[self.target_hips].translation =
                parent_world.inverse().transform_point3(want);
        }
        Ok(())
    }
}

fn rest_world(skeleton: &Skeleton) -> WorldTransforms {
    let mut w = WorldTransforms::new(skeleton);
    forward_kinematics(skeleton, &Pose::rest(skeleton), &mut w);
    w
}

/// The character's rest axes as a rotation taking (X = its left, Y = its up) to world: left from
/// the right to the left upper leg, up from the hips towards the head (or away from the feet).
fn axes_frame(c: &Character, w: &WorldTransforms) -> Option<Quat> {
    let pos = |b: HumanBone| c.map.get(b).map(|n| Vec3::from(w.matrices[n].translation));
    let left = pos(HumanBone::LeftUpperLeg)? - pos(HumanBone::RightUpperLeg)?;
    let hips = pos(HumanBone::Hips)?;
    let up = [
        HumanBone::Head,
        HumanBone::Neck,
        HumanBone::UpperChest,
        HumanBone::Chest,
        HumanBone::Spine,
    ]
    .iter()
    .find_map(|&b| pos(b).map(|p| p - hips).filter(|d| d.length() > 0.0))
    .or_else(|| {
        let feet = (pos(HumanBone::LeftFoot)? + pos(HumanBone::RightFoot)?) * 0.5;
        Some(hips - feet)
    })?;
    let left = left.normalize_or_zero();
    let up = (up - left * up.dot(left)).normalize_or_zero();
    if left == Vec3::ZERO || up == Vec3::ZERO {
        return None;
    }
    let forward = left.cross(up);
    Some(Quat::from_mat3(&Mat3::from_cols(left, up, forward)).normalize())
}

/// The axis-aligned rotation (one of 24) nearest to `q`; `q` itself when rounding its columns
/// does not give a rotation.
fn snap_to_axes(q: Quat) -> Quat {
    let m = Mat3::from_quat(q);
    let snap = |v: Vec3| {
        let a = v.abs();
        if a.x >= a.y && a.x >= a.z {
            Vec3::new(v.x.signum(), 0.0, 0.0)
        } else if a.y >= a.z {
            Vec3::new(0.0, v.y.signum(), 0.0)
        } else {
            Vec3::new(0.0, 0.0, v.z.signum())
        }
    };
    let (x, y) = (snap(m.x_axis), snap(m.y_axis));
    if x.dot(y) != 0.0 {
        return q;
    }
    Quat::from_mat3(&Mat3::from_cols(x, y, x.cross(y))).normalize()
}

/// The humanoid map and joint tree of a skeleton's joints, for retargeting a character whose
/// map is detected (not given).
pub fn detect_map(skeleton: &Skeleton, joints: &[usize]) -> HumanoidMap {
    HumanoidMap::detect(&JointTree::from_nodes(skeleton, joints))
}

#[cfg(test)]
mod tests;
