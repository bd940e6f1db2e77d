//! The analytic two-bone solver: for a chain upper → middle → end with exactly two moving joints,
//! the law of cosines gives the middle joint's bend, and the pole (or the chain's current bend
//! plane when there is none) fixes the plane.
//!
//! The target distance is clamped to [|a − b|, a + b] (bone lengths a, b), so an unreachable goal
//! straightens the limb toward it instead of failing. Each joint then turns by the shortest arc
//! onto its new bone direction, keeping its twist. Targets are solved one after another.

use crate::model::rotation::rotation_arc;
use glam::Vec3;

use super::error::IkError;
use super::params::{SolverKind, StopReason};
use super::problem::IkProblem;
use super::step::{match_rotation_goal, rotate_joint_world};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Runs the analytic solver; returns (iterations = 1, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> Result<(usize, StopReason), IkError> {
    if problem.root.is_some() {
        return Err(IkError::NotTwoBone {
            node: problem.targets[0].node,
            why: "the analytic solver does not move the root; disable root_translation",
        });
    }
    if !problem.layout.stretches.is_empty() {
        return Err(IkError::Unsupported {
            solver: SolverKind::TwoBone.name(),
            what: "stretching bones",
            instead: "use dls, gauss-newton or jt",
        });
    }
    let moving = |j: usize| problem.is_free(j);
    for t in &problem.targets {
        let Some(position) = t.position else {
            return Err(IkError::Unsupported {
                solver: SolverKind::TwoBone.name(),
                what: "goals without a position (rotation-only and aim goals)",
                instead: "use dls, ccd or fabrik",
            });
        };
        if t.chain_length.is_some_and(|l| l < 2) {
            return Err(IkError::Unsupported {
                solver: SolverKind::TwoBone.name(),
                what: "a chain_length below 2 (it always moves the two joints above the goal)",
                instead: "use dls, ccd or fabrik",
            });
        }
        let mid = skeleton
            .parent(t.node)
            .filter(|&m| moving(m))
            .ok_or(IkError::NotTwoBone {
                node: t.node,
                why: "its parent is not a moving joint",
            })?;
        let upper = skeleton
            .parent(mid)
            .filter(|&u| moving(u))
            .ok_or(IkError::NotTwoBone {
                node: t.node,
                why: "its grandparent is not a moving joint",
            })?;
        forward_kinematics(skeleton, pose, &mut ws.world);
        let p = |ws: &Workspace, i: usize| Vec3::from(ws.world.matrices[i].translation);
        let (pu, pm, pe) = (p(ws, upper), p(ws, mid), p(ws, t.node));
        let (a, b) = ((pm - pu).length(), (pe - pm).length());
        let to_goal = position - pu;
        let d = to_goal
            .length()
            .clamp((a - b).abs() + 1e-6 * (a + b), (a + b) * (1.0 - 1e-6));
        let dir = to_goal.normalize_or_zero();
        if dir == Vec3::ZERO || a <= 0.0 || b <= 0.0 {
            continue;
        }
        // The bend plane: from the pole if given, else the current middle joint.
        let hint = problem
            .poles
            .iter()
            .find(|(m, _)| *m == mid)
            .map_or(pm, |(_, pole)| *pole);
        let mut side = (hint - pu) - dir * (hint - pu).dot(dir);
        if side.length_squared() < 1e-12 {
            side = dir.any_orthonormal_vector();
        }
        let side = side.normalize();
        // Law of cosines: angle at the upper joint between the goal line and the upper bone.
        let cos_alpha = ((a * a + d * d - b * b) / (2.0 * a * d)).clamp(-1.0, 1.0);
        let alpha = cos_alpha.acos();
        let new_mid = pu + (dir * alpha.cos() + side * alpha.sin()) * a;
        let new_end = pu + dir * d;
        rotate_joint_world(
            skeleton,
            problem,
            pose,
            &mut ws.world,
            upper,
            rotation_arc((pm - pu) / a, (new_mid - pu) / a),
        );
        let (pm, pe) = (p(ws, mid), p(ws, t.node));
        let (from, to) = (
            (pe - pm).normalize_or_zero(),
            (new_end - pm).normalize_or_zero(),
        );
        if from != Vec3::ZERO && to != Vec3::ZERO {
            rotate_joint_world(
                skeleton,
                problem,
                pose,
                &mut ws.world,
                mid,
                rotation_arc(from, to),
            );
        }
        match_rotation_goal(skeleton, problem, pose, &mut ws.world, t);
    }
    Ok((1, StopReason::Reached))
}
