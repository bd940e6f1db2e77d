//! Cyclic coordinate descent: for each target in turn, walk its chain from the effector's parent
//! up to the root and turn each joint so the effector points at the goal.
//!
//! Several targets are handled by cycling over their chains every iteration (shared joints such
//! as the spine are then pulled by each limb in turn). A joint turns by the shortest arc, in its
//! own frame, and is projected onto its limit at once, which keeps limits exact but can make
//! CCD curl chains (the classic CCD artefact). With root translation enabled, the root moves by
//! half of the mean remaining position error after each sweep.

use glam::{Quat, Vec3};

use super::workspace::{world_rotation, Workspace};
use super::{residuals_converged, IkParams, IkProblem, StopReason, Target};
use crate::model::fk::{forward_kinematics, forward_kinematics_subtree};
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Turns joint `j` of `pose` by world rotation `q` (about the joint's origin), projects its
/// limit and refreshes the FK of its subtree.
pub(crate) fn rotate_joint_world(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    ws: &mut Workspace,
    j: usize,
    q: Quat,
) {
    let qp = skeleton
        .parent(j)
        .map_or(Quat::IDENTITY, |p| world_rotation(&ws.world.matrices[p]));
    let local = &mut pose.locals[j].rotation;
    *local = (qp.inverse() * q * qp * *local).normalize();
    if let Some(limit) = &problem.limits[j] {
        let rest = problem.rest_rotations[j];
        *local = (rest * limit.project(rest.inverse() * *local)).normalize();
    }
    forward_kinematics_subtree(skeleton, pose, &mut ws.world, j);
}

/// Turns a target's own joint onto its rotation goal, if it has one and may move.
pub(crate) fn match_rotation_goal(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    ws: &mut Workspace,
    t: &Target,
) {
    if let (Some(goal), true) = (t.rotation, movable(problem, t.node)) {
        let current = world_rotation(&ws.world.matrices[t.node]);
        rotate_joint_world(
            skeleton,
            problem,
            pose,
            ws,
            t.node,
            goal * current.inverse(),
        );
    }
}

/// Moves the root by a world offset and refreshes FK.
pub(crate) fn translate_root(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    ws: &mut Workspace,
    offset: Vec3,
) {
    let Some(root) = problem.root else { return };
    let local = match skeleton.parent(root) {
        Some(p) => {
            let m = ws.world.matrices[p].matrix3;
            if m.determinant().abs() < 1e-20 {
                return;
            }
            Vec3::from(m.inverse() * glam::Vec3A::from(offset))
        }
        None => offset,
    };
    pose.locals[root].translation += local;
    forward_kinematics(skeleton, pose, &mut ws.world);
}

fn movable(problem: &IkProblem, j: usize) -> bool {
    problem.movable[j] && !problem.locked[j]
}

/// How often a stalled CCD bends its chains before giving up.
const MAX_KICKS: usize = 20;

/// Turns one joint of each unmet chain (the `kick`-th moving joint above the effector's parent,
/// cycling) by a small angle about an axis across the chain, breaking the straight-chain fixed
/// point.
fn bend_unmet_chains(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
    kick: usize,
) {
    for t in &problem.targets {
        let pe = Vec3::from(ws.world.matrices[t.node].translation);
        if (pe - t.position).length() <= params.tolerance * problem.height {
            continue;
        }
        let chain = || {
            std::iter::successors(
                skeleton.parent(t.node).and_then(|p| skeleton.parent(p)),
                |&j| skeleton.parent(j),
            )
            .filter(|&j| movable(problem, j))
        };
        let length = chain().count();
        if let Some(j) = chain().nth(kick % length.max(1)) {
            let pj = Vec3::from(ws.world.matrices[j].translation);
            let axis = (pe - pj).normalize_or_zero().any_orthonormal_vector();
            rotate_joint_world(
                skeleton,
                problem,
                pose,
                ws,
                j,
                Quat::from_axis_angle(axis, 0.05),
            );
        }
    }
}

/// Runs CCD; returns (iterations, stop reason).
pub fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    forward_kinematics(skeleton, pose, &mut ws.world);
    let mut previous = f32::INFINITY;
    let mut kicks = 0;
    for it in 0..params.max_iterations {
        if residuals_converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        for t in &problem.targets {
            let mut joint = skeleton.parent(t.node);
            while let Some(j) = joint {
                if movable(problem, j) {
                    let pj = Vec3::from(ws.world.matrices[j].translation);
                    let pe = Vec3::from(ws.world.matrices[t.node].translation);
                    let (from, to) = (
                        (pe - pj).normalize_or_zero(),
                        (t.position - pj).normalize_or_zero(),
                    );
                    if from != Vec3::ZERO && to != Vec3::ZERO {
                        rotate_joint_world(
                            skeleton,
                            problem,
                            pose,
                            ws,
                            j,
                            Quat::from_rotation_arc(from, to),
                        );
                    }
                }
                joint = skeleton.parent(j);
            }
            match_rotation_goal(skeleton, problem, pose, ws, t);
        }
        let mut mean = Vec3::ZERO;
        let mut total = 0.0;
        for t in &problem.targets {
            let e = t.position - Vec3::from(ws.world.matrices[t.node].translation);
            mean += e * t.weight;
            total += e.length() * t.weight;
        }
        if problem.root.is_some() {
            translate_root(
                skeleton,
                problem,
                pose,
                ws,
                mean * (0.5 / problem.targets.len() as f32),
            );
        }
        if (previous - total).abs() <= 1e-9 * problem.height {
            // A straight chain pointing at a goal it overshoots is a fixed point of CCD: no
            // joint can aim better. Bend each unmet chain a little and go on.
            if kicks == MAX_KICKS {
                return (it + 1, StopReason::Stalled);
            }
            bend_unmet_chains(skeleton, problem, params, pose, ws, kicks);
            kicks += 1;
        }
        previous = total;
    }
    (params.max_iterations, StopReason::MaxIterations)
}
