//! The humanoid frame: rotations given in a normalised T-pose space that is the same on every
//! rig, as VRM 1.0's normalised humanoid bones (and three-vrm's normalised rig) define it.
//!
//! In that space X is the character's left, Y its up and Z its front, and the rest is the
//! T-pose: arms straight out along ±X, legs straight down. A rotation ΔR of bone b in that space
//! turns b from its T-pose about the character's axes, so `@leftUpperArm` about Z by −60° lowers
//! the left arm whatever the rig's joint axes, rest pose or units.
//!
//! With F the rotation from the normalised axes to the world (the columns left, up, forward of
//! [`CharacterFrame`]) and T_n the world rotation of node n in the rig's T-pose, the normalised
//! world rotation of b is the parent's normalised world rotation times ΔR, and the raw bone's
//! world rotation is F·(normalised world)·F⁻¹·T_b. Its local rotation is then
//!
//!   R_b = T_p⁻¹ · (F·ΔR·F⁻¹) · T_b,
//!
//! with p the raw parent node: the parent's pose cancels, so the edit does not depend on what
//! the parents did, and ΔR = identity puts the bone in its T-pose relative to its parent.
//!
//! The T-pose is [`HumanoidMap::t_pose`](crate::humanoid::HumanoidMap::t_pose): the rest pose with the limbs turned, parents
//! first, by the shortest arc from their rest direction to the T direction (upper and lower arms
//! and hands along ±X, upper and lower legs along −Y). Retargeting goes through the same T-pose
//! ([`crate::retarget`]). Only directions are set; a bone's roll about itself stays the rig's,
//! and does not matter, since ΔR turns about the character's axes.

use glam::{Mat3, Quat};

use super::frame::CharacterFrame;
use crate::humanoid::{HumanBone, HumanoidMap};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::world_rotation;

/// The humanoid frame of one skin: F and the T-pose world rotation of every node.
#[derive(Debug, Clone)]
pub(crate) struct NormalizedFrame {
    /// Normalised axes to world.
    axes: Quat,
    /// World rotation of every node in the T-pose.
    t_world: Vec<Quat>,
    /// The T-pose: the rest pose with the limbs turned to the T directions.
    t_pose: Pose,
    /// For each mapped bone's node, the node of its humanoid parent (the nearest mapped bone
    /// up the VRM hierarchy: `hips` for a thigh, even when the rig hangs it under the spine).
    humanoid_parent: Vec<Option<usize>>,
}

impl NormalizedFrame {
    /// The frame of `rig` under `map`, whose character axes are `frame`'s.
    pub fn new(rig: &Rig, map: &HumanoidMap, frame: &CharacterFrame) -> NormalizedFrame {
        let s = &rig.skeleton;
        let axes = Quat::from_mat3(&Mat3::from_cols(frame.left, frame.up, frame.forward));
        let pose = map.t_pose(s, axes);
        let mut world = WorldTransforms::new(s);
        forward_kinematics(s, &pose, &mut world);
        let t_world = world.matrices.iter().map(world_rotation).collect();
        let mut humanoid_parent = vec![None; s.len()];
        for &bone in HumanBone::ALL {
            let Some(node) = map.get(bone) else { continue };
            let mut above = bone.parent();
            while let Some(a) = above {
                if let Some(hp) = map.get(a) {
                    humanoid_parent[node] = Some(hp);
                    break;
                }
                above = a.parent();
            }
        }
        NormalizedFrame {
            axes,
            t_world,
            t_pose: pose,
            humanoid_parent,
        }
    }

    /// The rig's T-pose, the rest of the humanoid frame.
    pub fn t_pose(&self) -> &Pose {
        &self.t_pose
    }

    /// The local rotation that gives `node` the rotation `delta` from its T-pose, about the
    /// character's axes (left, up, front), relative to its humanoid parent. `world` is the
    /// current pose's FK; it is read only when the node's raw parent is not its humanoid parent
    /// (a thigh under the spine): the rotation then undoes what the joints between them did,
    /// R_b = W_p⁻¹·W_h·T_h⁻¹·(F·ΔR·F⁻¹)·T_b, so that the bone follows the hips, not the spine.
    pub fn local(&self, rig: &Rig, node: usize, delta: Quat, world: &WorldTransforms) -> Quat {
        let parent = rig.skeleton.parent(node);
        let turn = self.axes * delta * self.axes.inverse();
        match (self.humanoid_parent[node], parent) {
            (Some(h), Some(p)) if h != p => {
                let w_h = world_rotation(&world.matrices[h]);
                let w_p = world_rotation(&world.matrices[p]);
                let w = w_h * self.t_world[h].inverse() * turn * self.t_world[node];
                (w_p.inverse() * w).normalize()
            }
            _ => {
                let t_parent = parent.map_or(Quat::IDENTITY, |p| self.t_world[p]);
                (t_parent.inverse() * turn * self.t_world[node]).normalize()
            }
        }
    }

    /// Whether [`NormalizedFrame::local`] of `node` reads the current pose's FK.
    pub fn needs_world(&self, rig: &Rig, node: usize) -> bool {
        matches!(
            (self.humanoid_parent[node], rig.skeleton.parent(node)),
            (Some(h), Some(p)) if h != p
        )
    }
}
