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
use crate::humanoid::HumanoidMap;
use crate::model::fk::forward_kinematics;
use crate::model::pose::WorldTransforms;
use crate::model::rig::Rig;
use crate::model::rotation::world_rotation;

/// The humanoid frame of one skin: F and the T-pose world rotation of every node.
#[derive(Debug, Clone)]
pub(crate) struct NormalizedFrame {
    /// Normalised axes to world.
    axes: Quat,
    /// World rotation of every node in the T-pose.
    t_world: Vec<Quat>,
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
        NormalizedFrame { axes, t_world }
    }

    /// The local rotation that gives `node` the rotation `delta` from its T-pose, about the
    /// character's axes (left, up, front).
    pub fn local(&self, rig: &Rig, node: usize, delta: Quat) -> Quat {
        let t_parent = rig
            .skeleton
            .parent(node)
            .map_or(Quat::IDENTITY, |p| self.t_world[p]);
        let turn = self.axes * delta * self.axes.inverse();
        (t_parent.inverse() * turn * self.t_world[node]).normalize()
    }
}
