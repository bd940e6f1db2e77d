//! A BVH file as rigpose's runtime model: a [`Skeleton`] and one [`Pose`] per frame, so code
//! written for glTF rigs (drawing bones, retargeting, FK) runs on BVH motion unchanged.
//!
//! Every joint becomes a node whose rest transform is its `OFFSET` (identity rotation, unit
//! scale), and every End Site becomes a leaf node named `<joint>_end` (Blender's name for the tip
//! objects it creates), so the last bone of each chain has a direction. A frame's pose sets each
//! joint's local translation to l_i (position channels or `OFFSET`) and its rotation to R_i, so
//! [`forward_kinematics`](crate::forward_kinematics) gives the same world positions as the BVH's
//! own FK, in `f32`.

use glam::{DVec3, Quat};

use super::document::Bvh;
use super::error::FrameOutOfRange;
use crate::model::pose::Pose;
use crate::model::rig::Rig;
use crate::model::skeleton::{RawNode, Skeleton};
use crate::model::skin::Skin;
use crate::model::transform::Trs;

/// A BVH hierarchy as a rigpose skeleton, with the node of each joint and End Site.
#[derive(Debug, Clone)]
pub struct BvhSkeleton {
    /// The nodes: joints and End Sites.
    pub skeleton: Skeleton,
    /// Skeleton index of each BVH joint, in file order.
    pub joint_nodes: Vec<usize>,
    /// Skeleton index of each End Site, in file order.
    pub end_site_nodes: Vec<usize>,
}

fn trs(translation: DVec3) -> Trs {
    Trs {
        translation: translation.as_vec3(),
        ..Trs::IDENTITY
    }
}

impl Bvh {
    /// The hierarchy as a [`Skeleton`] whose rest pose is the BVH rest pose (`OFFSET`s).
    pub fn to_skeleton(&self) -> BvhSkeleton {
        let n = self.joints.len();
        let mut raw: Vec<RawNode> = self
            .joints
            .iter()
            .map(|j| RawNode {
                name: j.name.clone(),
                children: Vec::new(),
                rest: trs(j.offset),
            })
            .collect();
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                raw[p].children.push(i);
            }
        }
        for (k, e) in self.end_sites.iter().enumerate() {
            raw[e.parent].children.push(n + k);
            raw.push(RawNode {
                name: format!("{}_end", self.joints[e.parent].name),
                children: Vec::new(),
                rest: trs(e.offset),
            });
        }
        // Parents are always earlier joints and every node has one parent: a forest.
        let skeleton = Skeleton::build(&raw).expect("a BVH hierarchy is a forest");
        BvhSkeleton {
            joint_nodes: (0..n).map(|i| skeleton.from_source(i)).collect(),
            end_site_nodes: (0..self.end_sites.len())
                .map(|k| skeleton.from_source(n + k))
                .collect(),
            skeleton,
        }
    }

    /// Frame `frame` as a pose of `skeleton` (which must come from this file's
    /// [`to_skeleton`](Bvh::to_skeleton)); `pose` is resized to fit.
    pub fn pose_into(
        &self,
        skeleton: &BvhSkeleton,
        frame: usize,
        pose: &mut Pose,
    ) -> Result<(), FrameOutOfRange> {
        let row = self.frame(frame)?;
        pose.locals.clear();
        pose.locals.extend_from_slice(skeleton.skeleton.rest());
        for (i, &node) in skeleton
            .joint_nodes
            .iter()
            .enumerate()
            .take(self.joints.len())
        {
            pose.locals[node] = Trs {
                translation: self.local_translation(i, row).as_vec3(),
                rotation: self.local_rotation(i, row).as_quat().normalize(),
                scale: glam::Vec3::ONE,
            };
        }
        Ok(())
    }

    /// Frame `frame` as a pose of `skeleton` (from this file's [`to_skeleton`](Bvh::to_skeleton)).
    pub fn pose(&self, skeleton: &BvhSkeleton, frame: usize) -> Result<Pose, FrameOutOfRange> {
        let mut pose = Pose::from_locals(Vec::new());
        self.pose_into(skeleton, frame, &mut pose)?;
        Ok(pose)
    }

    /// The pose at `time` seconds into `out` (resized to fit): frame `time / frame_time`,
    /// clamped to the take, and between two frames their local transforms interpolated
    /// (translations linearly, rotations by slerp). A take without frames is its rest pose.
    pub fn pose_at(&self, skeleton: &BvhSkeleton, time: f32, out: &mut Pose) {
        let n = self.frame_count();
        if n == 0 {
            *out = Pose::rest(&skeleton.skeleton);
            return;
        }
        let x = (time as f64 / self.frame_time()).clamp(0.0, (n - 1) as f64);
        let (f0, frac) = (x.floor() as usize, (x - x.floor()) as f32);
        // Frames exist: 0 <= f0 <= n-1.
        let _ = self.pose_into(skeleton, f0, out);
        if frac > 1e-6 && f0 + 1 < n {
            if let Ok(next) = self.pose(skeleton, f0 + 1) {
                blend(out, &next, frac);
            }
        }
    }
}

/// `a` ← lerp/slerp(a, b, t) per local transform.
fn blend(a: &mut Pose, b: &Pose, t: f32) {
    for (x, y) in a.locals.iter_mut().zip(&b.locals) {
        x.translation = x.translation.lerp(y.translation, t);
        x.scale = x.scale.lerp(y.scale, t);
        let q: Quat = if x.rotation.dot(y.rotation) < 0.0 {
            -y.rotation
        } else {
            y.rotation
        };
        x.rotation = x.rotation.slerp(q, t).normalize();
    }
}

impl BvhSkeleton {
    /// The take as a rig of bones to draw: this skeleton and one skin over every joint and End
    /// Site (identity inverse binds), no meshes.
    pub fn to_rig(&self) -> Rig {
        let joints: Vec<usize> = (0..self.skeleton.len()).collect();
        let mut rig = Rig::from_skeleton(self.skeleton.clone());
        rig.skins.push(Skin {
            name: "bvh".into(),
            inverse_bind: vec![glam::Affine3A::IDENTITY; joints.len()],
            root: rig.skeleton.common_ancestor(&joints),
            joints,
        });
        rig
    }
}
