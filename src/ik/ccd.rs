//! Cyclic coordinate descent: for each target in turn, walk its chain from the effector's parent
//! up to the root and turn each joint so the effector points at the goal.
//!
//! Several targets are handled by cycling over their chains every iteration (shared joints such
//! as the spine are then pulled by each limb in turn). A joint turns by the shortest arc, in its
//! own frame, and is projected onto its limit at once, which keeps limits exact but can make
//! CCD curl chains (the classic CCD artefact). With root translation enabled, the root moves by
//! half of the mean remaining position error after each sweep.

use glam::{Quat, Vec3};

use super::params::{IkParams, StopReason};
use super::problem::IkProblem;
use super::residual::converged;
use super::step::{match_rotation_goal, rotate_joint_world, translate_root, NO_PROGRESS};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// The angle (radians) by which a stalled chain is bent to leave the straight-chain fixed point.
const KICK_ANGLE: f32 = 0.05;
/// Share of the mean remaining position error the root moves by after each sweep.
const ROOT_SHARE: f32 = 0.5;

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
        if (pe - t.position).length() <= params.tolerance * problem.size {
            continue;
        }
        let chain = || {
            std::iter::successors(
                skeleton.parent(t.node).and_then(|p| skeleton.parent(p)),
                |&j| skeleton.parent(j),
            )
            .filter(|&j| problem.is_free(j))
        };
        let length = chain().count();
        if let Some(j) = chain().nth(kick % length.max(1)) {
            let pj = Vec3::from(ws.world.matrices[j].translation);
            let axis = (pe - pj).normalize_or_zero().any_orthonormal_vector();
            rotate_joint_world(
                skeleton,
                problem,
                pose,
                &mut ws.world,
                j,
                Quat::from_axis_angle(axis, KICK_ANGLE),
            );
        }
    }
}

/// Runs CCD; returns (iterations, stop reason).
pub(crate) fn solve(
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
        if converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        for t in &problem.targets {
            let mut joint = skeleton.parent(t.node);
            while let Some(j) = joint {
                if problem.is_free(j) {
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
                            &mut ws.world,
                            j,
                            Quat::from_rotation_arc(from, to),
                        );
                    }
                }
                joint = skeleton.parent(j);
            }
            match_rotation_goal(skeleton, problem, pose, &mut ws.world, t);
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
                &mut ws.world,
                mean * (ROOT_SHARE / problem.targets.len() as f32),
            );
        }
        if (previous - total).abs() <= NO_PROGRESS * problem.size {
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
