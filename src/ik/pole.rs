//! Pole vectors: swivel a two-joint chain about the line from its root to its end effector so
//! that the middle joint lies in the plane through the root, the effector and the pole.
//!
//! The swivel is a rigid rotation about an axis through the root and the effector, so the
//! effector does not move: it can run before a solver (as a seed that picks the elbow's side)
//! and after it (so the bend direction follows the pole whatever the solver did).

use glam::{Quat, Vec3};

use super::problem::IkProblem;
use super::step::limit_rotation;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rotation::world_rotation;
use crate::model::skeleton::Skeleton;

/// Applies every pole of `problem` to `pose`; `world` is scratch.
pub(crate) fn apply_poles(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    world: &mut WorldTransforms,
) {
    for &(mid, pole) in &problem.poles {
        let (Some(upper), Some(end)) = (skeleton.parent(mid), problem.chain_end(mid)) else {
            continue;
        };
        if !problem.is_free(upper) {
            continue;
        }
        forward_kinematics(skeleton, pose, world);
        let p = |i: usize| Vec3::from(world.matrices[i].translation);
        let (pu, pm, pe) = (p(upper), p(mid), p(end));
        let q = swivel(pu, pm, pe, pole);
        if q == Quat::IDENTITY {
            continue;
        }
        // World rotation q at `upper` → local: R_local' = q_p⁻¹·q·q_p·R_local.
        let qp = skeleton
            .parent(upper)
            .map_or(Quat::IDENTITY, |pp| world_rotation(&world.matrices[pp]));
        let local = (qp.inverse() * q * qp * pose.locals[upper].rotation).normalize();
        pose.locals[upper].rotation = limit_rotation(problem, upper, local).0;
    }
}

/// A chain whose middle joint lies closer than this fraction of the upper bone's length to the
/// root–effector line is straight: it has no bend for the pole to orient (the direction of so
/// small an offset is rounding noise, and turning it onto the pole could twist the limb by up
/// to 180°).
const STRAIGHT: f32 = 1e-3;

/// The rotation about the axis root→effector that brings `mid` into the plane of `pole`; the
/// identity when the chain is straight or the pole lies on the axis.
fn swivel(root: Vec3, mid: Vec3, end: Vec3, pole: Vec3) -> Quat {
    let axis = (end - root).normalize_or_zero();
    if axis == Vec3::ZERO {
        return Quat::IDENTITY;
    }
    let off_axis = |v: Vec3| v - axis * v.dot(axis);
    let bend = off_axis(mid - root);
    if bend.length() <= STRAIGHT * (mid - root).length() {
        return Quat::IDENTITY;
    }
    let (from, to) = (bend.normalize(), off_axis(pole - root).normalize_or_zero());
    if to == Vec3::ZERO {
        return Quat::IDENTITY;
    }
    let angle = from.cross(to).dot(axis).atan2(from.dot(to));
    Quat::from_axis_angle(axis, angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swivel_moves_the_middle_into_the_pole_plane_and_keeps_the_end() {
        let (root, mid, end) = (
            Vec3::ZERO,
            Vec3::new(0.5, 0.0, 0.3),
            Vec3::new(1.0, 0.0, 0.0),
        );
        let pole = Vec3::new(0.5, 2.0, 0.0);
        let q = swivel(root, mid, end, pole);
        let m = q * mid;
        let moved = (q * end - end).length();
        assert!(moved < 1e-6, "the end moved by {moved}");
        assert!(m.y > 0.29 && m.z.abs() < 1e-5, "the middle is at {m}");
    }

    #[test]
    fn a_straight_chain_is_not_swivelled_by_rounding_noise() {
        // The middle joint 3e-5 off the line of a 0.84 m chain: no bend to orient.
        let (root, end) = (Vec3::ZERO, Vec3::new(0.0, -0.84, 0.0));
        let mid = Vec3::new(3e-5, -0.42, 0.0);
        let q = swivel(root, mid, end, Vec3::new(0.0, -0.4, 1.0));
        assert_eq!(q, Quat::IDENTITY, "swivel {q} of a straight chain");
        // A real bend is turned toward the pole.
        let bent = Vec3::new(0.05, -0.42, 0.0);
        let q = swivel(root, bent, end, Vec3::new(0.0, -0.4, 1.0));
        let angle = q.to_axis_angle().1;
        assert!(
            (angle - std::f32::consts::FRAC_PI_2).abs() < 1e-4,
            "angle {angle}"
        );
    }
}
