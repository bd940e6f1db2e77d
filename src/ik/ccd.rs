//! Cyclic coordinate descent for several goals at once.
//!
//! Each sweep visits the moving joints from the leaves toward the root and turns each one, about
//! its own origin, by the rotation that best brings the position goals below it (those whose
//! chain holds it) onto their targets: the shortest arc for one goal, the best-fit rotation of
//! all their directions (Kabsch, weighted) where chains meet, so the spine is turned for both
//! hands at once rather than for one and then the other. A joint turns in its own frame and is
//! projected onto its limit at once, which keeps limits exact. After the sweep the root, with
//! root translation, moves by the weighted mean remaining error (the best translation for the
//! goals as they stand), and each goal's own joint turns onto its rotation goal and its aim.
//!
//! Straight chains pointing at a goal they overshoot are a fixed point of CCD (no joint can aim
//! better); a stalled sweep bends each unmet chain a little and goes on, a few times.
//!
//! Where chains meet, plain CCD converges slowly (each sweep moves the trunk a little further the
//! same way); every sweep is followed by an Anderson-accelerated step ([`super::accelerate`]),
//! kept only when it lowers the goals' cost.

use glam::{Quat, Vec3};

use super::accelerate::Anderson;
use super::chains::Chains;
use super::fabrik::best_fit;
use super::params::{IkParams, StopReason};
use super::problem::IkProblem;
use super::residual::{converged, goal_met};
use super::step::{
    match_rotation_goal, mean_error, rotate_joint_world, translate_root, NO_PROGRESS,
};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::rotation::rotation_arc;
use crate::model::skeleton::Skeleton;

/// The angle (radians) by which a stalled chain is bent to leave the straight-chain fixed point.
const KICK_ANGLE: f32 = 0.05;

/// How often a stalled CCD bends its chains before giving up.
const MAX_KICKS: usize = 20;

/// Runs CCD; returns (iterations, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    let chains = Chains::new(problem);
    forward_kinematics(skeleton, pose, &mut ws.world);
    let mut previous = f32::INFINITY;
    let mut kicks = 0;
    let mut relax = Anderson::new(problem, pose);
    for it in 0..params.max_iterations {
        if converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        relax.begin(problem, pose);
        sweep(skeleton, problem, &chains, pose, ws);
        if problem.root.is_some() {
            let offset = mean_error(problem, ws);
            translate_root(skeleton, problem, pose, &mut ws.world, offset);
        }
        for t in &problem.targets {
            match_rotation_goal(skeleton, problem, pose, &mut ws.world, t);
        }
        relax.accelerate(skeleton, problem, pose, ws);
        let total = total_error(problem, ws);
        if (previous - total).abs() <= NO_PROGRESS * problem.size {
            if kicks == MAX_KICKS {
                return (it + 1, StopReason::Stalled);
            }
            bend_unmet_chains(skeleton, problem, params, &chains, pose, ws, kicks);
            kicks += 1;
        }
        previous = total;
    }
    if converged(problem, params, &ws.world) {
        (params.max_iterations, StopReason::Reached)
    } else {
        (params.max_iterations, StopReason::MaxIterations)
    }
}

/// One sweep: every moving joint, leaves first, turned for the position goals below it.
fn sweep(
    skeleton: &Skeleton,
    problem: &IkProblem,
    chains: &Chains,
    pose: &mut Pose,
    ws: &mut Workspace,
) {
    let layout = &problem.layout;
    for k in (0..layout.nodes.len()).rev() {
        let j = layout.nodes[k];
        let pj = Vec3::from(ws.world.matrices[j].translation);
        let mut count = 0;
        let mut only = None;
        for pair in pairs(problem, chains, ws, k, pj) {
            count += 1;
            only = Some(pair);
        }
        let q = match (count, only) {
            (0, _) => continue,
            (1, Some((from, to, _))) => {
                let (from, to) = (from.normalize_or_zero(), to.normalize_or_zero());
                if from == Vec3::ZERO || to == Vec3::ZERO {
                    continue;
                }
                rotation_arc(from, to)
            }
            _ => best_fit(pairs(problem, chains, ws, k, pj).map(|(from, to, w)| (from * w, to))),
        };
        rotate_joint_world(skeleton, problem, pose, &mut ws.world, j, q);
    }
}

/// For the `k`-th moving joint, at `pj`: each position goal below it as (joint to node, joint
/// to goal, weight).
fn pairs<'a>(
    problem: &'a IkProblem,
    chains: &'a Chains,
    ws: &'a Workspace,
    k: usize,
    pj: Vec3,
) -> impl Iterator<Item = (Vec3, Vec3, f32)> + 'a {
    chains.goals_of(k).filter_map(move |g| {
        let t = &problem.targets[g];
        let goal = t.position?;
        let pe = Vec3::from(ws.world.matrices[t.node].translation);
        Some((pe - pj, goal - pj, t.weight))
    })
}

/// The summed distance of the position goals from their targets.
fn total_error(problem: &IkProblem, ws: &Workspace) -> f32 {
    problem
        .targets
        .iter()
        .map(|t| {
            let m = &ws.world.matrices[t.node];
            t.position
                .map_or(0.0, |g| (g - Vec3::from(m.translation)).length())
        })
        .sum()
}

/// Turns one joint of each unmet chain (the `kick`-th joint of its chain above the node's
/// parent, cycling) by a small angle about an axis across the chain, breaking the
/// straight-chain fixed point.
fn bend_unmet_chains(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    chains: &Chains,
    pose: &mut Pose,
    ws: &mut Workspace,
    kick: usize,
) {
    for (g, t) in problem.targets.iter().enumerate() {
        if t.position.is_none() || goal_met(problem, params, &ws.world, t) {
            continue;
        }
        let pe = Vec3::from(ws.world.matrices[t.node].translation);
        let chain = || chains.chain(g).filter(|&j| j != t.node).skip(1);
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
