//! Jacobian transpose: gradient descent on ½‖r‖² along Jᵀr with an Armijo line search.
//!
//! Each step starts from the step length that is optimal for the linear model,
//! α = ‖Jᵀr‖² / ‖JJᵀr‖² (Buss 2004), and halves it until the cost falls by at least a tenth of
//! the predicted decrease. Cheap per iteration but slow to converge (the FABRIK paper reports
//! over a thousand iterations on a 10-joint chain), so it is here for comparison.

use super::dls::{clamp_step, jacobian};
use super::workspace::{apply_step, residuals, Workspace};
use super::{residuals_converged, trial_cost, IkParams, IkProblem, StopReason};
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Runs Jacobian transpose; returns (iterations, stop reason).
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
        // g = Jᵀr, and JJᵀr for the optimal linear step length.
        ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
        ws.y.gemv(1.0, &ws.j, &ws.delta, 0.0);
        let g2 = ws.delta.norm_squared();
        let jg2 = ws.y.norm_squared();
        if g2 < 1e-30 || jg2 < 1e-30 {
            return (it + 1, StopReason::Stalled);
        }
        let mut alpha = g2 / jg2;
        ws.delta *= alpha;
        clamp_step(&mut ws.delta);
        alpha = ws.delta.norm() / g2.sqrt();
        let mut accepted = false;
        for _ in 0..20 {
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
            if trial.is_finite() && trial <= cost - 0.1 * alpha * g2 {
                ws.accept_trial(pose);
                cost = trial;
                accepted = true;
                break;
            }
            alpha *= 0.5;
            ws.delta *= 0.5;
        }
        if !accepted {
            return (it + 1, StopReason::Stalled);
        }
    }
    (params.max_iterations, StopReason::MaxIterations)
}
