//! FABRIK with several end effectors and constraints (Aristidou & Lasenby 2011).
//!
//! The position goals' chains form a tree (a node's tree parent is the next joint of a chain
//! through it). Each iteration runs the paper's two stages. Forward, from the effectors (placed
//! on their goals) toward the tops, on virtual positions: each parent is placed at its bone
//! length from its child, toward where it stands; where chains meet (a sub-base such as the
//! chest) it goes to the centroid of its children's proposals. Backward, from the tops (which
//! stay, or follow the forward stage with root translation) out to the effectors, on the
//! skeleton itself: each joint, parents first, turns about its own origin so that its tree
//! children point at their forward-stage positions (the shortest arc for one child, which keeps
//! the bone's twist; the best-fit rotation of all their directions at a sub-base), and the FK
//! of its subtree is refreshed before its children turn. The backward stage is thus made of
//! real rotations: rigid sub-bases (two shoulders hanging off one chest) and limits (projected
//! on every turn) hold exactly, and the next forward stage starts from a pose the skeleton can
//! take. Rotation and aim goals turn their own joint last.
//!
//! A joint whose tree child is limited (a hinged elbow or knee) also twists about its new bone
//! so that the grandchild's side faces the grandchild's forward position: the shortest arc
//! would keep the twist, and with it a hinge plane the chain cannot bend in. Each iteration is
//! followed by an Anderson-accelerated step ([`super::accelerate`]), kept only when it lowers
//! the goals' cost.

use glam::{Mat3, Quat, Vec3};
use nalgebra::Matrix3;

use super::accelerate::Anderson;
use super::chains::Chains;
use super::params::{IkParams, StopReason};
use super::problem::IkProblem;
use super::residual::converged;
use super::step::{match_rotation_goal, mean_error, rotate_joint_world, translate_root};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::rotation::rotation_arc;
use crate::model::skeleton::Skeleton;

const NONE: usize = usize::MAX;

/// The pull of a best-fit rotation toward no rotation, relative to the fitted pairs' size.
const FIT_BIAS: f32 = 1e-3;

/// An iteration that lowers the summed position error by less than this share of it has
/// stalled (after [`PATIENCE`] such iterations in a row).
const STALL_GAIN: f32 = 1e-4;
/// Stalled iterations in a row before FABRIK gives up.
const PATIENCE: usize = 40;

/// Runs FABRIK; returns (iterations, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    let n = skeleton.len();
    let chains = Chains::new(problem);
    // The tree: position goals' nodes and their chains; a node's tree parent is the nearest of
    // the next joints of the chains through it.
    let mut in_tree = vec![false; n];
    let mut tree_parent = vec![NONE; n];
    let mut goal = vec![None; n];
    for (g, t) in problem.targets.iter().enumerate() {
        let Some(position) = t.position else { continue };
        in_tree[t.node] = true;
        goal[t.node] = Some(position);
        let mut below = t.node;
        for j in chains.chain(g).filter(|&j| j != t.node) {
            in_tree[j] = true;
            if tree_parent[below] == NONE || j > tree_parent[below] {
                tree_parent[below] = j;
            }
            below = j;
        }
    }
    let nodes: Vec<usize> = (0..n).filter(|&i| in_tree[i]).collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &i in &nodes {
        if tree_parent[i] != NONE {
            children[tree_parent[i]].push(i);
        }
    }
    let mut length = vec![0.0f32; n];
    let mut forward = vec![Vec3::ZERO; n];
    let mut fit_rotation = vec![Quat::IDENTITY; n];
    forward_kinematics(skeleton, pose, &mut ws.world);
    let pos = |ws: &Workspace, i: usize| Vec3::from(ws.world.matrices[i].translation);
    for &i in &nodes {
        if tree_parent[i] != NONE {
            length[i] = (pos(ws, i) - pos(ws, tree_parent[i])).length();
        }
    }
    let root_in_tree = problem.root.is_some_and(|r| in_tree[r]);
    let mut previous = f32::INFINITY;
    let mut stalled = 0;
    let mut relax = Anderson::new(problem, pose);
    for it in 0..params.max_iterations {
        if converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        relax.begin(problem, pose);
        // Forward stage: effectors to goals, then each parent at bone length from its child, or
        // where its children, as the rigid body it makes with them, fit their positions best.
        for &i in nodes.iter().rev() {
            if let Some(g) = goal[i] {
                forward[i] = g;
                continue;
            }
            forward[i] = match children[i][..] {
                [] => pos(ws, i),
                [c] => {
                    let dir = (pos(ws, i) - forward[c]).normalize_or_zero();
                    forward[c] + dir * length[c]
                }
                _ => {
                    let (fit, offset) =
                        rigid_fit(&children[i], |c| pos(ws, c) - pos(ws, i), &forward);
                    fit_rotation[i] = fit;
                    offset
                }
            };
        }
        // The root follows the forward stage (or, outside the tree, the mean error).
        if let Some(root) = problem.root {
            let offset = if root_in_tree {
                forward[root] - pos(ws, root)
            } else {
                mean_error(problem, ws)
            };
            translate_root(skeleton, problem, pose, &mut ws.world, offset);
        }
        // Backward stage, on the skeleton: parents first, each joint turns its tree children
        // toward their forward positions.
        for &i in &nodes {
            if children[i].is_empty() || !problem.is_free(i) {
                continue;
            }
            let pi = pos(ws, i);
            let q = if let [c] = children[i][..] {
                let (from, to) = (
                    (pos(ws, c) - pi).normalize_or_zero(),
                    (forward[c] - pi).normalize_or_zero(),
                );
                if from == Vec3::ZERO || to == Vec3::ZERO {
                    continue;
                }
                let aim = rotation_arc(from, to);
                match children[c][..] {
                    [g] if problem.limits[c].is_some() => {
                        // The child's limit lets it bend only some ways: twist about the new
                        // bone so that the grandchild's side of it faces its forward position.
                        let a = aim * (pos(ws, g) - pi);
                        let b = forward[g] - pi;
                        let (a, b) = (a - to * a.dot(to), b - to * b.dot(to));
                        let (a, b) = (a.normalize_or_zero(), b.normalize_or_zero());
                        if a == Vec3::ZERO || b == Vec3::ZERO {
                            aim
                        } else {
                            rotation_arc(a, b) * aim
                        }
                    }
                    _ => aim,
                }
            } else {
                // The sub-base turns as the rigid fit of its children says (their offsets are
                // fixed in its frame), wherever its parents put it.
                rigid_fit(&children[i], |c| pos(ws, c) - pi, &forward).0
            };
            rotate_joint_world(skeleton, problem, pose, &mut ws.world, i, q);
        }
        for t in &problem.targets {
            match_rotation_goal(skeleton, problem, pose, &mut ws.world, t);
        }
        relax.accelerate(skeleton, problem, pose, ws);
        let total: f32 = problem
            .targets
            .iter()
            .filter_map(|t| Some((t.position? - pos(ws, t.node)).length()))
            .sum();
        stalled = if previous - total <= STALL_GAIN * total {
            stalled + 1
        } else {
            0
        };
        if stalled == PATIENCE {
            return (it + 1, StopReason::Stalled);
        }
        previous = previous.min(total);
    }
    if converged(problem, params, &ws.world) {
        (params.max_iterations, StopReason::Reached)
    } else {
        (params.max_iterations, StopReason::MaxIterations)
    }
}

/// The rigid motion that best carries a sub-base and its children (at `offset(c)` from it)
/// onto the children's forward positions: its rotation (Kabsch on the centred sets) and where
/// it puts the sub-base, Σ(f_c − R·o_c)/n. No allocation: two passes over the children.
fn rigid_fit(children: &[usize], offset: impl Fn(usize) -> Vec3, forward: &[Vec3]) -> (Quat, Vec3) {
    let n = children.len() as f32;
    let (mut o_mean, mut f_mean) = (Vec3::ZERO, Vec3::ZERO);
    for &c in children {
        o_mean += offset(c);
        f_mean += forward[c];
    }
    let (o_mean, f_mean) = (o_mean / n, f_mean / n);
    let q = best_fit(
        children
            .iter()
            .map(|&c| (offset(c) - o_mean, forward[c] - f_mean)),
    );
    (q, f_mean - q * o_mean)
}

/// The rotation that best maps each `from` onto its `to` (Kabsch; a proper rotation).
pub(crate) fn best_fit(pairs: impl Iterator<Item = (Vec3, Vec3)>) -> Quat {
    let mut h = Matrix3::<f32>::zeros();
    let mut scale = 0.0;
    for (f, t) in pairs {
        h += nalgebra::Vector3::new(f.x, f.y, f.z)
            * nalgebra::Vector3::new(t.x, t.y, t.z).transpose();
        scale += f.length() * t.length();
    }
    // Two centred points (a chest's two shoulders) fix no roll about the line through them:
    // the fit is then any rotation about it. A small pull toward no rotation (trace(R) is
    // largest at R = I) picks the least one; at a solution, where no rotation is needed, it
    // changes nothing.
    h += Matrix3::identity() * (FIT_BIAS * scale);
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
