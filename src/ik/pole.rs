//! Pole vectors: swivel a two-joint chain about the line from its root to its end effector so
//! that the middle joint lies in the plane through the root, the effector and the pole.
//!
//! The swivel is a rigid rotation about an axis through the root and the effector, so the
//! effector does not move: it can run before a solver (as a seed that picks the elbow's side)
//! and after it (so the bend direction follows the pole whatever the solver did).

use glam::{Quat, Vec3};

use super::problem::IkProblem;
use super::workspace::world_rotation;
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skeleton::Skeleton;

/// The end effector of the chain bent at `mid`: the first target at or below it.
pub fn chain_end(skeleton: &Skeleton, problem: &IkProblem, mid: usize) -> Option<usize> {
    problem
        .targets
        .iter()
        .map(|t| t.node)
        .filter(|&n| n != mid && skeleton.is_ancestor_or_self(mid, n))
        .min_by_key(|&n| skeleton.depth(n))
}

/// Applies every pole of `problem` to `pose`; `world` is scratch.
pub fn apply_poles(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    world: &mut WorldTransforms,
) {
    for &(mid, pole) in &problem.poles {
        let (Some(upper), Some(end)) = (skeleton.parent(mid), chain_end(skeleton, problem, mid))
        else {
            continue;
        };
        if problem.locked[upper] || !problem.movable[upper] {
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
        let local = &mut pose.locals[upper].rotation;
        *local = (qp.inverse() * q * qp * *local).normalize();
        if let Some(limit) = &problem.limits[upper] {
            let rest = problem.rest_rotations[upper];
            *local = rest * limit.project(rest.inverse() * *local);
        }
    }
}

/// The rotation about the axis root→effector that brings `mid` into the plane of `pole`.
pub fn swivel(root: Vec3, mid: Vec3, end: Vec3, pole: Vec3) -> Quat {
    let axis = (end - root).normalize_or_zero();
    if axis == Vec3::ZERO {
        return Quat::IDENTITY;
    }
    let flat = |v: Vec3| (v - axis * v.dot(axis)).normalize_or_zero();
    let (from, to) = (flat(mid - root), flat(pole - root));
    if from == Vec3::ZERO || to == Vec3::ZERO {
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
        assert!((q * end - end).length() < 1e-6);
        assert!(m.y > 0.29 && m.z.abs() < 1e-5, "{m}");
    }
}
