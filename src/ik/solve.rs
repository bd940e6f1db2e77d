//! The public entry: check the call, seed with the poles, run the chosen solver, measure what it
//! reached.

use std::time::Instant;

use glam::Vec3;

use super::error::{IkError, PoseProblem};
use super::params::{IkParams, SolverKind, StopReason};
use super::pole::apply_poles;
use super::problem::IkProblem;
use super::step::project_limits;
use super::workspace::Workspace;
use super::{ccd, dls, fabrik, gauss_newton, jacobian_transpose, two_bone};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rotation::world_rotation;
use crate::model::skeleton::Skeleton;

/// How close one target came.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetResult {
    /// Where the node ended up (world).
    pub achieved: Vec3,
    /// Distance to the goal, scene units.
    pub error: f32,
    /// Angle to the goal rotation in degrees, when there is one.
    pub rotation_error_deg: Option<f32>,
}

/// What a solve did.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// The solver.
    pub solver: SolverKind,
    /// Iterations run.
    pub iterations: usize,
    /// Every target within tolerance.
    pub converged: bool,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Wall time of the call in microseconds (checks included).
    pub time_us: f64,
    /// Per target, in problem order, measured on the final pose.
    pub targets: Vec<TargetResult>,
}

/// Solves `problem` starting from (and regularised toward) `pose`, leaving the solution in
/// `pose`. Checks first that the problem was built for `skeleton`, that `ws` was made for a
/// problem of this shape, that `pose` fits the skeleton and is finite, and that `params` are
/// in range; any of these, no targets, or nothing free to move is an [`IkError`] (never a
/// panic). Not reaching the targets is not an error: see [`SolveReport::converged`].
pub fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> Result<SolveReport, IkError> {
    let start = Instant::now();
    check(skeleton, problem, params, pose, ws)?;
    ws.reference.locals.clone_from(&pose.locals);
    project_limits(problem, pose);
    apply_poles(skeleton, problem, pose, &mut ws.world);
    let (iterations, stop) = match params.solver {
        SolverKind::Dls => dls::solve(skeleton, problem, params, pose, ws),
        SolverKind::GaussNewton => gauss_newton::solve(skeleton, problem, params, pose, ws),
        SolverKind::Jt => jacobian_transpose::solve(skeleton, problem, params, pose, ws),
        SolverKind::Ccd => ccd::solve(skeleton, problem, params, pose, ws),
        SolverKind::Fabrik => fabrik::solve(skeleton, problem, params, pose, ws),
        SolverKind::TwoBone => two_bone::solve(skeleton, problem, pose, ws)?,
    };
    // The pole swivel turns a chain about its root–effector axis, so it keeps the effector.
    apply_poles(skeleton, problem, pose, &mut ws.world);
    forward_kinematics(skeleton, pose, &mut ws.world);
    let targets = evaluate(problem, &ws.world);
    let converged = within_tolerance(problem, params, &targets);
    let stop_reason = if converged {
        StopReason::Reached
    } else if stop == StopReason::Reached {
        StopReason::Stalled
    } else {
        stop
    };
    Ok(SolveReport {
        solver: params.solver,
        iterations,
        converged,
        stop_reason,
        time_us: start.elapsed().as_secs_f64() * 1e6,
        targets,
    })
}

fn check(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &Pose,
    ws: &Workspace,
) -> Result<(), IkError> {
    problem.validate(skeleton)?;
    params.validate()?;
    if pose.locals.len() != skeleton.len() {
        return Err(IkError::BadPose(PoseProblem::Length {
            pose: pose.locals.len(),
            nodes: skeleton.len(),
        }));
    }
    if let Some(node) = pose
        .locals
        .iter()
        .position(|t| !(t.translation.is_finite() && t.rotation.is_finite() && t.scale.is_finite()))
    {
        return Err(IkError::BadPose(PoseProblem::NotFinite { node }));
    }
    ws.check_fits(skeleton, problem)
        .map_err(|(workspace, problem)| IkError::WorkspaceMismatch { workspace, problem })?;
    if problem.targets.is_empty() {
        return Err(IkError::NoTargets);
    }
    if ws.dofs() == 0 && params.solver != SolverKind::TwoBone {
        return Err(IkError::NothingToMove);
    }
    Ok(())
}

/// Per-target errors of the pose whose world transforms are `world`.
fn evaluate(problem: &IkProblem, world: &WorldTransforms) -> Vec<TargetResult> {
    problem
        .targets
        .iter()
        .map(|t| {
            let m = &world.matrices[t.node];
            let achieved = Vec3::from(m.translation);
            TargetResult {
                achieved,
                error: (achieved - t.position).length(),
                rotation_error_deg: t
                    .rotation
                    .map(|goal| goal.angle_between(world_rotation(m)).to_degrees()),
            }
        })
        .collect()
}

/// Whether every target is within tolerance.
fn within_tolerance(problem: &IkProblem, params: &IkParams, results: &[TargetResult]) -> bool {
    let tol = params.tolerance * problem.size;
    results.iter().all(|r| {
        r.error <= tol
            && r.rotation_error_deg
                .is_none_or(|d| d.to_radians() <= params.rotation_tolerance)
    })
}
