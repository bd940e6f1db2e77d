//! The humanoid T-pose of a skeleton: its rest pose with the limbs turned to the T directions of
//! VRM 1.0's normalised humanoid bones (X = the character's left, Y up, Z front): upper and
//! lower arms and hands along ±X, upper and lower legs along −Y. It is the rest of the humanoid
//! frame (`@bone` rotations) and the common space retargeting goes through, so a rotation means
//! the same on every rig whatever its rest pose ([`HumanoidMap::t_pose`](super::HumanoidMap::t_pose)).
//!
//! Each limb is turned, parents first, by the shortest arc from its direction (joint → the
//! bone its T direction points at) to its T direction. A rig whose rest is a T-pose is
//! unchanged; an A-pose or arms-down rest gets its arms raised. Only directions are set: a
//! bone's roll about itself stays the rig's, carried by that shortest arc.

use glam::{Quat, Vec3};

use super::bones::HumanBone;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rotation::{rotation_arc, unit_vec3, world_rotation};
use crate::model::skeleton::Skeleton;

/// Each limb bone turned to its T direction, the bone its direction points at, and that
/// direction in normalised axes (left, up, front). Parents come before their children.
const T_DIRECTIONS: [(HumanBone, HumanBone, Vec3); 10] = [
    (
        HumanBone::LeftUpperLeg,
        HumanBone::LeftLowerLeg,
        Vec3::NEG_Y,
    ),
    (HumanBone::LeftLowerLeg, HumanBone::LeftFoot, Vec3::NEG_Y),
    (
        HumanBone::RightUpperLeg,
        HumanBone::RightLowerLeg,
        Vec3::NEG_Y,
    ),
    (HumanBone::RightLowerLeg, HumanBone::RightFoot, Vec3::NEG_Y),
    (HumanBone::LeftUpperArm, HumanBone::LeftLowerArm, Vec3::X),
    (HumanBone::LeftLowerArm, HumanBone::LeftHand, Vec3::X),
    (HumanBone::LeftHand, HumanBone::LeftMiddleProximal, Vec3::X),
    (
        HumanBone::RightUpperArm,
        HumanBone::RightLowerArm,
        Vec3::NEG_X,
    ),
    (HumanBone::RightLowerArm, HumanBone::RightHand, Vec3::NEG_X),
    (
        HumanBone::RightHand,
        HumanBone::RightMiddleProximal,
        Vec3::NEG_X,
    ),
];

/// The bone `bone`'s T direction points at and that direction in normalised axes, when `bone`
/// is a limb the T-pose turns.
pub fn t_direction(bone: HumanBone) -> Option<(HumanBone, Vec3)> {
    T_DIRECTIONS
        .iter()
        .find(|(b, _, _)| *b == bone)
        .map(|&(_, toward, d)| (toward, d))
}

/// The T-pose of `skeleton` whose humanoid bones are at the nodes `joint` gives, and whose
/// normalised axes are `axes` (the rotation taking left, up, front to the world's): the rest
/// pose with each mapped limb turned to its T direction (module documentation).
pub(super) fn t_pose(
    skeleton: &Skeleton,
    joint: impl Fn(HumanBone) -> Option<usize>,
    axes: Quat,
) -> Pose {
    let mut pose = Pose::rest(skeleton);
    let mut world = WorldTransforms::new(skeleton);
    for (bone, toward, direction) in T_DIRECTIONS {
        let (Some(b), Some(c)) = (joint(bone), joint(toward)) else {
            continue;
        };
        forward_kinematics(skeleton, &pose, &mut world);
        let at = |n: usize| Vec3::from(world.matrices[n].translation);
        let Some(now) = unit_vec3(at(c) - at(b)) else {
            continue;
        };
        let turn = rotation_arc(now, axes * direction);
        let w = world_rotation(&world.matrices[b]);
        let parent = skeleton
            .parent(b)
            .map_or(Quat::IDENTITY, |p| world_rotation(&world.matrices[p]));
        pose.locals[b].rotation = (parent.inverse() * turn * w).normalize();
    }
    pose
}
