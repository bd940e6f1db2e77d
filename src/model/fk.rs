//! Forward kinematics: local transforms to world (scene) transforms.
//!
//! The course writes FK as Q_i = Q_parent·R_i and p_i = p_parent + Q_parent·l_i. glTF nodes also
//! carry scale, so the same recursion runs on affine matrices: `world_i = world_parent · local_i`
//! with `local_i = T·R·S`. With unit scales the rotation part of `world_i` is exactly Q_i and its
//! translation exactly p_i. Because the skeleton is sorted parent-before-child the recursion is
//! one forward loop.

use glam::Affine3A;

use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skeleton::{Skeleton, NO_PARENT};

/// Computes every node's world transform from `pose`.
pub fn forward_kinematics(skeleton: &Skeleton, pose: &Pose, world: &mut WorldTransforms) {
    update_range(skeleton, pose, &mut world.matrices, 0..skeleton.len());
}

/// Recomputes the world transforms of node `root` and its descendants only, assuming every other
/// node is up to date (cheap after a solver touched one joint).
pub fn forward_kinematics_subtree(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
    root: usize,
) {
    update_range(
        skeleton,
        pose,
        &mut world.matrices,
        root..skeleton.subtree_end(root),
    );
}

#[inline]
fn update_range(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut [Affine3A],
    range: std::ops::Range<usize>,
) {
    let parents = skeleton.parents();
    assert!(pose.locals.len() == parents.len() && world.len() == parents.len());
    for i in range {
        let local = pose.locals[i].to_affine();
        let p = parents[i];
        world[i] = if p == NO_PARENT {
            local
        } else {
            // Parents precede children, so world[p] is final.
            world[p as usize] * local
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;
    use crate::model::skeleton::RawNode;
    use crate::model::transform::Trs;
    use glam::{Quat, Vec3};
    use std::f32::consts::FRAC_PI_2;

    /// The course's 5-joint planar chain: unit links along x, each joint rotating about z.
    fn chain(angles: [f32; 5]) -> (Skeleton, Pose) {
        let raw: Vec<RawNode> = (0..5)
            .map(|i| RawNode {
                name: format!("j{i}"),
                children: if i < 4 { vec![i + 1] } else { vec![] },
                rest: Trs {
                    translation: if i == 0 { Vec3::ZERO } else { Vec3::X },
                    rotation: Quat::from_rotation_z(angles[i]),
                    scale: Vec3::ONE,
                },
            })
            .collect();
        let s = Skeleton::build(&raw).unwrap();
        let p = Pose::rest(&s);
        (s, p)
    }

    #[test]
    fn five_joint_chain_matches_hand_derived_positions() {
        // θ = (90°, -90°, 90°, 0, -90°): p1 = (0,1), p2 = (1,1), p3 = (1,2), p4 = (1,3).
        let (s, p) = chain([FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0, -FRAC_PI_2]);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        let expected = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]];
        for (m, e) in w.matrices.iter().zip(expected) {
            let t = m.translation;
            assert!(
                (t.x - e[0]).abs() < 1e-6 && (t.y - e[1]).abs() < 1e-6,
                "{t} vs {e:?}"
            );
        }
        // Q_4 is the sum of all angles about z: 0°, so the last frame's x axis is world x.
        let x4 = w.matrices[4].transform_vector3(Vec3::X);
        assert!((x4 - Vec3::X).length() < 1e-6, "{x4}");
        // The end effector one link further along lies at (2, 3).
        let tip = w.matrices[4].transform_point3(Vec3::X);
        assert!((tip - Vec3::new(2.0, 3.0, 0.0)).length() < 1e-6, "{tip}");
    }

    #[test]
    fn general_chain_matches_the_course_recursion() {
        // Q_i = Q_parent·R_i, p_i = p_parent + Q_parent·l_i, written out independently.
        let angles = [0.3f32, -1.1, 0.7, 2.0, -0.4];
        let (s, p) = chain(angles);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        let (mut q, mut pos) = (Quat::IDENTITY, Vec3::ZERO);
        for (i, angle) in angles.iter().enumerate() {
            let l = if i == 0 { Vec3::ZERO } else { Vec3::X };
            pos += q * l;
            q *= Quat::from_rotation_z(*angle);
            let p = Vec3::from(w.matrices[i].translation);
            assert_approx_eq(p, pos, 1e-5, format!("p_{i} = p_parent + Q_parent·l_{i}"));
            let (_, rot, _) = w.matrices[i].to_scale_rotation_translation();
            assert_approx_eq(rot, q, 3e-3, format!("Q_{i} = Q_parent·R_{i}"));
        }
    }

    #[test]
    fn subtree_update_equals_full_update() {
        let (s, mut p) = chain([0.1, 0.2, 0.3, 0.4, 0.5]);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        p.locals[2].rotation = Quat::from_rotation_y(0.9);
        forward_kinematics_subtree(&s, &p, &mut w, 2);
        let mut full = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut full);
        assert_eq!(w.matrices, full.matrices);
    }
}
