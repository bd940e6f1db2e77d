//! FABRIK with several end effectors and constraints (Aristidou & Lasenby 2011).
//!
//! The chains from every target up to the top-most moving joint form a tree. Each iteration
//! runs the paper's two stages on joint positions: forward, from the effectors (placed on their
//! goals) toward the top, each joint placed at its bone length from its child; where chains meet
//! (a sub-base such as the chest) the joint goes to the centroid of its children's proposals;
//! backward, from the fixed top (moved too, with root translation) out to the effectors. The
//! positions are then turned back into joint rotations, parent first: a joint with one child on
//! the tree turns by the shortest arc that maps its current bone direction onto the new one,
//! which keeps the bone's twist; a sub-base takes the best-fit (Kabsch) rotation of all its
//! child directions. Limits are projected on those rotations and the next iteration starts from
//! the resulting FK, so the constraints hold exactly in every output.

use glam::{Mat3, Quat, Vec3};
use nalgebra::Matrix3;

use super::params::{IkParams, StopReason};
use super::problem::IkProblem;
use super::residual::converged;
use super::step::{match_rotation_goal, rotate_joint_world, translate_root, NO_PROGRESS};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

const NONE: usize = usize::MAX;

/// Runs FABRIK; returns (iterations, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    let n = skeleton.len();
    // The tree: targets and their moving ancestors; tree parent = nearest moving ancestor.
    let mut in_tree = vec![false; n];
    let mut goal = vec![None; n];
    for t in &problem.targets {
        in_tree[t.node] = true;
        goal[t.node] = Some(t.position);
        let mut j = skeleton.parent(t.node);
        while let Some(a) = j {
            if problem.is_free(a) {
                in_tree[a] = true;
            }
            j = skeleton.parent(a);
        }
    }
    let tree_parent: Vec<usize> = (0..n)
        .map(|i| {
            let mut j = skeleton.parent(i);
            while let Some(a) = j {
                if in_tree[a] {
                    return a;
                }
                j = skeleton.parent(a);
            }
            NONE
        })
        .collect();
    let nodes: Vec<usize> = (0..n).filter(|&i| in_tree[i]).collect();
    let mut length = vec![0.0f32; n];
    let mut forward = vec![Vec3::ZERO; n];
    let mut backward = vec![Vec3::ZERO; n];
    let mut sum = vec![Vec3::ZERO; n];
    let mut count = vec![0u32; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &i in &nodes {
        if tree_parent[i] != NONE {
            children[tree_parent[i]].push(i);
        }
    }
    forward_kinematics(skeleton, pose, &mut ws.world);
    let pos = |ws: &Workspace, i: usize| Vec3::from(ws.world.matrices[i].translation);
    for &i in &nodes {
        if tree_parent[i] != NONE {
            length[i] = (pos(ws, i) - pos(ws, tree_parent[i])).length();
        }
    }
    let mut previous = f32::INFINITY;
    for it in 0..params.max_iterations {
        if converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        // Forward stage: effectors to goals, then each parent at bone length from its children.
        sum.iter_mut().for_each(|s| *s = Vec3::ZERO);
        count.iter_mut().for_each(|c| *c = 0);
        for &i in nodes.iter().rev() {
            forward[i] = match goal[i] {
                Some(g) => g,
                None if count[i] > 0 => sum[i] / count[i] as f32,
                None => pos(ws, i),
            };
            let p = tree_parent[i];
            if p != NONE {
                let dir = (pos(ws, p) - forward[i]).normalize_or_zero();
                sum[p] += forward[i] + dir * length[i];
                count[p] += 1;
            }
        }
        // Backward stage: tops stay put (or follow the forward stage with root translation).
        for &i in &nodes {
            let p = tree_parent[i];
            backward[i] = if p == NONE {
                if problem.root.is_some() {
                    forward[i]
                } else {
                    pos(ws, i)
                }
            } else {
                let dir = (forward[i] - backward[p]).normalize_or_zero();
                backward[p] + dir * length[i]
            };
        }
        // Positions back to rotations, parents first.
        for &i in &nodes {
            if tree_parent[i] == NONE && problem.root.is_some() {
                let offset = backward[i] - pos(ws, i);
                translate_root(skeleton, problem, pose, &mut ws.world, offset);
            }
            if children[i].is_empty() || !problem.is_free(i) {
                continue;
            }
            let pi = pos(ws, i);
            let q = if let [c] = children[i][..] {
                let (from, to) = (
                    (pos(ws, c) - pi).normalize_or_zero(),
                    (backward[c] - backward[i]).normalize_or_zero(),
                );
                if from == Vec3::ZERO || to == Vec3::ZERO {
                    Quat::IDENTITY
                } else {
                    Quat::from_rotation_arc(from, to)
                }
            } else {
                best_fit(
                    children[i]
                        .iter()
                        .map(|&c| (pos(ws, c) - pi, backward[c] - backward[i])),
                )
            };
            rotate_joint_world(skeleton, problem, pose, &mut ws.world, i, q);
        }
        for t in &problem.targets {
            match_rotation_goal(skeleton, problem, pose, &mut ws.world, t);
        }
        let total: f32 = problem
            .targets
            .iter()
            .map(|t| (t.position - pos(ws, t.node)).length())
            .sum();
        if (previous - total).abs() <= NO_PROGRESS * problem.size {
            return (it + 1, StopReason::Stalled);
        }
        previous = total;
    }
    (params.max_iterations, StopReason::MaxIterations)
}

/// The rotation that best maps each `from` onto its `to` (Kabsch; a proper rotation).
fn best_fit(pairs: impl Iterator<Item = (Vec3, Vec3)>) -> Quat {
    let mut h = Matrix3::<f32>::zeros();
    for (f, t) in pairs {
        h += nalgebra::Vector3::new(f.x, f.y, f.z)
            * nalgebra::Vector3::new(t.x, t.y, t.z).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Quat::IDENTITY;
    };
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, d)) * u.transpose();
    let m = Mat3::from_cols_array(&[
        r[(0, 0)],
        r[(1, 0)],
        r[(2, 0)],
        r[(0, 1)],
        r[(1, 1)],
        r[(2, 1)],
        r[(0, 2)],
        r[(1, 2)],
        r[(2, 2)],
    ]);
    let q = Quat::from_mat3(&m);
    if q.is_finite() {
        q.normalize()
    } else {
        Quat::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;

    #[test]
    fn best_fit_recovers_a_rotation() {
        let q = Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
        let dirs = [Vec3::X, Vec3::new(0.0, 1.0, 0.5), Vec3::new(-0.3, 0.2, 1.0)];
        let fit = best_fit(dirs.iter().map(|&d| (d, q * d)));
        assert_approx_eq(fit, q, 5e-3, "the best fit of rotated directions");
    }
}
