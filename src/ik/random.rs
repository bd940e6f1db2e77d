//! Random reachable IK problems in the TRAC-IK style: random joint rotations (within limits) and
//! a random root offset give, by FK, targets that some pose is known to reach; the solver then
//! starts from the rest pose.
//!
//! The seeded generator (`crate::rng`) keeps the problems identical on every machine and run (a
//! benchmark or a test failure can be replayed from its seed).

use glam::{Quat, Vec3};

use super::error::IkError;
use super::problem::{Aim, IkProblem, IkTarget};
use super::step::limit_rotation;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::world_rotation;
pub(crate) use crate::rng::SplitMix64;

/// The end effectors of skin `skin` used by random problems: the hands and feet when the rig
/// names exactly four (any naming with `hand`/`foot` in it), otherwise the four leaf joints
/// farthest from the root.
pub(crate) fn end_effectors(rig: &Rig, skin: usize) -> Vec<usize> {
    let s = &rig.skeleton;
    let joints = &rig.skins[skin].joints;
    // "hand.L", "LeftHand", "mixamorig:RightFoot", "foot_r": the topmost joint of each hand or
    // foot chain (a finger such as "LeftHandIndex1" has a hand above it and is skipped).
    let limb = |j: usize| {
        let n = s.name(j).to_ascii_lowercase();
        (n.contains("hand") || n.contains("foot")) && !n.contains("end") && !n.contains("ik")
    };
    let named: Vec<usize> = joints
        .iter()
        .copied()
        .filter(|&j| limb(j) && !s.parent(j).is_some_and(limb))
        .collect();
    if named.len() == 4 {
        return named;
    }
    let is_joint = |i: usize| joints.contains(&i);
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, &Pose::rest(s), &mut world);
    let root = rig.skins[skin].root.unwrap_or(joints[0]);
    let origin = Vec3::from(world.matrices[root].translation);
    let mut leaves: Vec<(f32, usize)> = joints
        .iter()
        .copied()
        .filter(|&j| !(j + 1..s.subtree_end(j)).any(is_joint))
        .map(|j| {
            (
                (Vec3::from(world.matrices[j].translation) - origin).length(),
                j,
            )
        })
        .collect();
    leaves.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    leaves.into_iter().take(4).map(|(_, j)| j).collect()
}

/// The default largest random rotation per joint: 0.6 rad (34°).
pub(crate) const MAX_ANGLE: f32 = 0.6;
/// The default largest random root offset: a tenth of the character's size.
pub(crate) const ROOT_OFFSET: f32 = 0.1;

/// Settings of random problems.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RandomSettings<'a> {
    /// Largest random rotation per joint, radians.
    pub max_angle: f32,
    /// Largest root offset, in character sizes (0 disables root translation).
    pub root_offset: f32,
    /// The joints turned at random (`None`: every free joint of the skin).
    pub moving: Option<&'a [usize]>,
    /// Each effector's goal adds an aim: its local X axis at a point one size along it.
    pub aim: bool,
}

impl Default for RandomSettings<'_> {
    fn default() -> Self {
        RandomSettings {
            max_angle: MAX_ANGLE,
            root_offset: ROOT_OFFSET,
            moving: None,
            aim: false,
        }
    }
}

/// A problem like `base` with one target per effector, from a random pose of the joints of
/// `skin` (within `base`'s limits and locks); also returns the pose that reaches the targets.
pub(crate) fn random_problem(
    rig: &Rig,
    skin: usize,
    effectors: &[usize],
    base: &IkProblem,
    settings: RandomSettings,
    rng: &mut SplitMix64,
) -> Result<(IkProblem, Pose), IkError> {
    let s = &rig.skeleton;
    let mut pose = Pose::rest(s);
    for &j in &rig.skins[skin].joints {
        if !base.is_free(j) || settings.moving.is_some_and(|m| !m.contains(&j)) {
            continue;
        }
        let q = Quat::from_axis_angle(rng.direction(), rng.range(0.0, settings.max_angle));
        pose.locals[j].rotation = limit_rotation(base, j, pose.locals[j].rotation * q).0;
    }
    let mut world = WorldTransforms::new(s);
    if let Some(root) = base.root() {
        let offset = rng.direction() * rng.range(0.0, settings.root_offset) * base.size();
        forward_kinematics(s, &pose, &mut world);
        if let Some(local) = world.offset_in_parent_frame(s, root, offset) {
            pose.locals[root].translation += local;
        }
    }
    forward_kinematics(s, &pose, &mut world);
    let problem = base.with_targets(effectors.iter().map(|&e| {
        let m = &world.matrices[e];
        let position = Vec3::from(m.translation);
        IkTarget {
            aim: settings.aim.then(|| {
                let along = world_rotation(m) * Vec3::X;
                Aim::new(Vec3::X, position + along * base.size())
            }),
            ..IkTarget::new(e, position)
        }
    }))?;
    Ok((problem, pose))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::{RawNode, Skeleton};
    use crate::model::transform::Trs;

    #[test]
    fn hands_and_feet_are_found_under_several_naming_schemes() {
        let names = [
            "Hips",
            "LeftUpLeg",
            "LeftFoot",
            "LeftToeBase",
            "RightFoot",
            "Spine",
            "LeftHand",
            "LeftHandIndex1",
            "RightHand",
            "RightHandThumb1",
        ];
        let parents = [
            None,
            Some(0),
            Some(1),
            Some(2),
            Some(0),
            Some(0),
            Some(5),
            Some(6),
            Some(5),
            Some(8),
        ];
        let mut raw: Vec<RawNode> = names
            .iter()
            .enumerate()
            .map(|(i, n)| RawNode {
                name: n.to_string(),
                children: vec![],
                rest: Trs {
                    translation: glam::Vec3::new(0.0, i as f32 * 0.1, 0.0),
                    ..Trs::IDENTITY
                },
            })
            .collect();
        for (i, p) in parents.iter().enumerate() {
            if let Some(p) = p {
                raw[*p].children.push(i);
            }
        }
        let skeleton = Skeleton::build(&raw).unwrap();
        let n = skeleton.len();
        let mut rig = Rig::from_skeleton(skeleton);
        rig.skins.push(crate::model::skin::Skin {
            name: String::new(),
            joints: (0..n).collect(),
            inverse_bind: vec![glam::Affine3A::IDENTITY; n],
            root: Some(0),
        });
        let mut found: Vec<&str> = end_effectors(&rig, 0)
            .iter()
            .map(|&j| rig.skeleton.name(j))
            .collect();
        found.sort();
        assert_eq!(
            found,
            vec!["LeftFoot", "LeftHand", "RightFoot", "RightHand"]
        );
    }
}
