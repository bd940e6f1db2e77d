//! Mirroring a pose across the character's plane of symmetry: each joint takes its partner's
//! pose reflected (`leftHand` does what `rightHand` did, seen in a mirror).
//!
//! With M the reflection and, for each joint, Q⁰ its rest world rotation and Q its posed one,
//! the world-space change D = Q·Q⁰⁻¹ of a joint becomes M·D·M for its partner (a rotation again:
//! its axis reflected and negated, its angle kept), so the partner's world rotation is
//! M·D·M·Q⁰_partner and its local rotation follows from its parent's, parents first. A joint's
//! change of local translation (a root offset, a stretched bone) is carried to the partner's
//! parent frame through the rest frames of the two parents and the reflection; an unchanged
//! translation stays the partner's rest translation exactly, so a mirrored pose writes as few
//! numbers as the pose did. On a symmetric rig every joint then sits at the mirror image of its
//! partner's position.

use glam::{Mat3A, Quat, Vec3, Vec3A};

use super::frame::CharacterFrame;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms, SINGULAR_DETERMINANT};
use crate::model::rig::Rig;
use crate::model::rotation::world_rotation;

/// `pose` mirrored across `frame`'s plane, for the joints of skin `skin` (other nodes keep
/// their pose).
pub(crate) fn mirror_pose(rig: &Rig, skin: usize, frame: &CharacterFrame, pose: &Pose) -> Pose {
    let s = &rig.skeleton;
    let mut rest_world = WorldTransforms::new(s);
    forward_kinematics(s, &Pose::rest(s), &mut rest_world);
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, pose, &mut world);
    // M·R·M for a rotation R = (v, w): (−M·v, w).
    let reflect = |q: Quat| {
        let v = frame.reflect_vector(Vec3::new(q.x, q.y, q.z));
        Quat::from_xyzw(-v.x, -v.y, -v.z, q.w)
    };
    let mut joint = vec![false; s.len()];
    for &j in &rig.skins[skin].joints {
        joint[j] = true;
    }
    let rest = s.rest();
    let linear = |w: &WorldTransforms, p: Option<usize>| {
        p.map_or(Mat3A::IDENTITY, |p| w.matrices[p].matrix3)
    };
    let mut out = pose.clone();
    // World rotations of the mirrored pose, filled parents first.
    let mut mirrored = vec![Quat::IDENTITY; s.len()];
    for i in 0..s.len() {
        let parent_rotation = s.parent(i).map_or(Quat::IDENTITY, |p| mirrored[p]);
        if !joint[i] {
            mirrored[i] = (parent_rotation * out.locals[i].rotation).normalize();
            continue;
        }
        let source = frame.partner[i];
        let delta = world_rotation(&world.matrices[source])
            * world_rotation(&rest_world.matrices[source]).inverse();
        let q = (reflect(delta) * world_rotation(&rest_world.matrices[i])).normalize();
        mirrored[i] = q;
        out.locals[i].rotation = (parent_rotation.inverse() * q).normalize();
        let moved = pose.locals[source].translation - rest[source].translation;
        out.locals[i].translation = if moved == Vec3::ZERO {
            rest[i].translation
        } else {
            let to_world = linear(&rest_world, s.parent(source));
            let from_world = linear(&rest_world, s.parent(i));
            let carried = if from_world.determinant().abs() > SINGULAR_DETERMINANT {
                from_world.inverse()
                    * Vec3A::from(frame.reflect_vector(Vec3::from(to_world * Vec3A::from(moved))))
            } else {
                Vec3A::from(moved)
            };
            rest[i].translation + Vec3::from(carried)
        };
    }
    out
}
