//! Gauss–Newton with the pseudoinverse: δ = J⁺r in the JJᵀ form, J⁺ = Jᵀ(JJᵀ + εI)⁻¹.
//!
//! ε is tiny (1e-9 of the trace) so the step is the minimum-norm least-squares step away from
//! singularities and stays finite at them (full extension, aligned axes); a backtracking line
//! search and a per-unknown step cap keep it from overshooting where the linear model is poor.
//! Unlike [`super::dls`] there is no adaptive damping, so expect more jitter near singularities.

use super::dls::{cholesky_solve, clamp_step, jacobian};
use super::workspace::{apply_step, residuals, Workspace};
use super::{residuals_converged, trial_cost, IkParams, IkProblem, StopReason};
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Runs Gauss–Newton; returns (iterations, stop reason).
pub fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    forward_kinematics(skeleton, pose, &mut ws.world);
    let mut cost = residuals(problem, &ws.world, &mut ws.r);
    for it in 0..params.max_iterations {
        if residuals_converged(problem, params, &ws.world) {
            return (it, StopReason::Reached);
        }
        jacobian(skeleton, problem, params, pose, ws);
        ws.a_m.gemm(1.0, &ws.j, &ws.jt, 0.0);
        let eps = 1e-9 * (1.0 + ws.a_m.trace());
        for i in 0..ws.a_m.nrows() {
            ws.a_m[(i, i)] += eps;
        }
        ws.y.copy_from(&ws.r);
        if !cholesky_solve(&mut ws.a_m, &mut ws.y) {
            return (it + 1, StopReason::Stalled);
        }
        ws.delta.gemv(1.0, &ws.jt, &ws.y, 0.0);
        clamp_step(&mut ws.delta);
        let mut accepted = false;
        for attempt in 0..24 {
            if attempt == 12 {
                // The Gauss–Newton direction failed (a poor linear model near a singularity or
                // an unreachable goal): fall back to the steepest-descent direction Jᵀr.
                ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
                clamp_step(&mut ws.delta);
            }
            ws.trial.locals.clone_from(&pose.locals);
            apply_step(
                skeleton,
                problem,
                &ws.layout,
                &ws.world,
                &mut ws.trial,
                &ws.delta,
            );
            let trial = trial_cost(skeleton, problem, ws);
            if trial.is_finite() && trial < cost {
                ws.accept_trial(pose);
                cost = trial;
                accepted = true;
                break;
            }
            ws.delta *= 0.5;
        }
        if !accepted {
            return (it + 1, StopReason::Stalled);
        }
    }
    (params.max_iterations, StopReason::MaxIterations)
}
