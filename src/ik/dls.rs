//! Damped least squares (Levenberg–Marquardt) over all targets at once.
//!
//! Each iteration solves (J·Jᵀ + μI)·y = r and steps δ = Jᵀ·y (the m × m form: a few targets,
//! many joints). μ adapts: a step that lowers the cost is accepted and μ halves; one that does
//! not is rejected and μ quadruples, which is the field's fix for jitter near full extension and
//! for unreachable targets (the limb straightens toward the goal instead of oscillating).
//!
//! Regularisation toward the starting pose θ_ref acts, by default, in the null space of the
//! targets' Jacobian: z = −β·(θ − θ_ref) is projected by (I − Jᵀ(JJᵀ + εI)⁻¹J), so it moves the
//! redundant joints only and never keeps a reachable target from being reached. In
//! Started from θ_ref, the damped steps Jᵀy already lie in J's row space, so the solution is
//! close to the least-change one and the pull mostly undoes drift from clamped steps and
//! limits; stiffness (the column scaling) is what shapes which joints move. In
//! [`Regularization::Penalty`] mode the course's trade-off is solved instead:
//! (JᵀJ + λI + μI)·δ = Jᵀr − λ(θ − θ_ref), in coordinates scaled by 1/√stiffness so W = I.
//! Limits are projected after every step. Nothing is allocated inside the loop: the Cholesky
//! factor reuses the workspace matrix (`Cholesky::new` takes it, `unpack` gives it back).

use nalgebra::{linalg::Cholesky, DMatrix, DVector, Dyn};

use super::problem::{Layout, Regularization};
use super::workspace::{
    analytic_jacobian, apply_step_raw, finite_difference_jacobian, project_limits_tracking,
    residuals, zero_frozen_columns, Workspace,
};
use super::{residuals_converged, trial_cost, IkParams, IkProblem, JacobianKind, StopReason};
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

const MU_MIN: f64 = 1e-9;
const MU_MAX: f64 = 1e8;
/// Largest rotation (radians) or root move (heights) of one step along one unknown.
const MAX_STEP: f64 = 0.5;

/// Solves `A·x = b` in place (`b` becomes `x`) with a Cholesky factorisation that borrows `A`'s
/// storage; false if `A` is not positive definite.
pub(crate) fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let (rows, cols) = a.shape();
    match Cholesky::<f64, Dyn>::new(std::mem::take(a)) {
        Some(chol) => {
            chol.solve_mut(b);
            *a = chol.unpack();
            true
        }
        None => {
            // The matrix was consumed; this path (never taken with μ > 0) allocates anew.
            *a = DMatrix::zeros(rows, cols);
            false
        }
    }
}

/// Fills the Jacobian of the current pose (whose FK is in `ws.world`).
pub(crate) fn jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &Pose,
    ws: &mut Workspace,
) {
    match params.jacobian {
        JacobianKind::Analytic => analytic_jacobian(skeleton, problem, pose, ws),
        JacobianKind::FiniteDifference => finite_difference_jacobian(skeleton, problem, pose, ws),
    }
}

/// Caps every component of `delta` at `MAX_STEP`, keeping its direction.
pub(crate) fn clamp_step(delta: &mut DVector<f64>) {
    let largest = delta.amax();
    if largest > MAX_STEP {
        *delta *= MAX_STEP / largest;
    }
}

/// Runs DLS; returns (iterations, stop reason).
pub fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    let lambda = params.regularization.max(0.0) as f64;
    let penalty = params.mode == Regularization::Penalty && lambda > 0.0;
    // Null-space pull per iteration: strong enough to matter, never above a full step back.
    let beta = (10.0 * lambda).min(1.0);
    let mut mu = (params.damping as f64).powi(2).max(MU_MIN);
    let mut pull = 1.0f64;
    forward_kinematics(skeleton, pose, &mut ws.world);
    let mut cost = residuals(problem, &ws.world, &mut ws.r);
    if penalty {
        cost += penalty_cost(
            problem,
            &ws.layout,
            pose,
            &ws.reference,
            &mut ws.offsets_trial,
            lambda,
        );
    }
    let mut iterations = 0;
    let mut need_jacobian = true;
    while iterations < params.max_iterations {
        if residuals_converged(problem, params, &ws.world) {
            return (iterations, StopReason::Reached);
        }
        iterations += 1;
        if need_jacobian {
            jacobian(skeleton, problem, params, pose, ws);
            zero_frozen_columns(ws);
            problem.offset_from_reference(&ws.layout, pose, &ws.reference, &mut ws.offsets);
            for (o, s) in ws.offsets.iter_mut().zip(&ws.layout.scale) {
                *o /= *s as f64;
            }
        }
        let solved = if penalty {
            penalty_step(ws, lambda, mu)
        } else {
            task_step(ws, mu) && {
                if beta > 0.0 {
                    null_space_pull(ws, beta * pull);
                }
                true
            }
        };
        if !solved {
            mu = (mu * 4.0).min(MU_MAX);
            need_jacobian = false;
            continue;
        }
        clamp_step(&mut ws.delta);
        ws.trial.locals.clone_from(&pose.locals);
        apply_step_raw(
            skeleton,
            problem,
            &ws.layout,
            &ws.world,
            &mut ws.trial,
            &ws.delta,
        );
        project_limits_tracking(problem, &ws.layout, &mut ws.trial, &mut ws.blocked);
        let mut trial = trial_cost(skeleton, problem, ws);
        if penalty {
            trial += penalty_cost(
                problem,
                &ws.layout,
                &ws.trial,
                &ws.reference,
                &mut ws.offsets_trial,
                lambda,
            );
        }
        if trial.is_finite() && trial < cost {
            let gain = cost - trial;
            ws.accept_trial(pose);
            cost = trial;
            mu = (mu * 0.5).max(MU_MIN);
            pull = 1.0;
            need_jacobian = true;
            ws.frozen.iter_mut().for_each(|f| *f = false);
            if gain <= 1e-14 * (1.0 + cost) && ws.delta.amax() < 1e-7 {
                return (iterations, StopReason::Stalled);
            }
        } else if freeze_blocked(ws) {
            // The limits cut the step: retry without the joints that sit at their limits
            // (an active set), at the same damping.
            need_jacobian = false;
        } else {
            mu *= 4.0;
            pull *= 0.5;
            need_jacobian = false;
            if mu > MU_MAX {
                return (iterations, StopReason::Stalled);
            }
        }
    }
    if residuals_converged(problem, params, &ws.world) {
        (iterations, StopReason::Reached)
    } else {
        (iterations, StopReason::MaxIterations)
    }
}

/// ‖θ − θ_ref‖² in scaled coordinates.
fn offset_norm(
    problem: &IkProblem,
    layout: &Layout,
    pose: &Pose,
    reference: &Pose,
    buf: &mut [f64],
) -> f64 {
    problem.offset_from_reference(layout, pose, reference, buf);
    buf.iter()
        .zip(&layout.scale)
        .map(|(o, s)| (o / *s as f64).powi(2))
        .sum()
}

/// Freezes the joints whose limits cut the last trial step and drops their columns; false if
/// there were none to freeze.
fn freeze_blocked(ws: &mut Workspace) -> bool {
    let mut any = false;
    for k in 0..ws.frozen.len() {
        if ws.blocked[k] && !ws.frozen[k] {
            ws.frozen[k] = true;
            any = true;
        }
    }
    if any {
        zero_frozen_columns(ws);
    }
    any
}

/// y = (JJᵀ + μI)⁻¹ r, δ = Jᵀ y. Leaves the undamped JJᵀ in `a_m2` for the null-space pull.
fn task_step(ws: &mut Workspace, mu: f64) -> bool {
    ws.a_m2.gemm(1.0, &ws.j, &ws.jt, 0.0);
    ws.a_m.copy_from(&ws.a_m2);
    for i in 0..ws.a_m.nrows() {
        ws.a_m[(i, i)] += mu;
    }
    ws.y.copy_from(&ws.r);
    if !cholesky_solve(&mut ws.a_m, &mut ws.y) {
        return false;
    }
    ws.delta.gemv(1.0, &ws.jt, &ws.y, 0.0);
    true
}

/// δ += (I − Jᵀ(JJᵀ + εI)⁻¹J)·(−β·(θ − θ_ref)); expects JJᵀ in `a_m2` (from [`task_step`]).
fn null_space_pull(ws: &mut Workspace, beta: f64) {
    for (z, o) in ws.z.iter_mut().zip(&ws.offsets) {
        *z = -beta * o;
    }
    let eps = 1e-9 * (1.0 + ws.a_m2.trace());
    for i in 0..ws.a_m2.nrows() {
        ws.a_m2[(i, i)] += eps;
    }
    ws.y2.gemv(1.0, &ws.j, &ws.z, 0.0);
    if cholesky_solve(&mut ws.a_m2, &mut ws.y2) {
        ws.z2.gemv(1.0, &ws.jt, &ws.y2, 0.0);
        ws.z -= &ws.z2;
        ws.delta += &ws.z;
    }
}

/// (JᵀJ + (λ + μ)I)·δ = Jᵀr − λ(θ − θ_ref).
fn penalty_step(ws: &mut Workspace, lambda: f64, mu: f64) -> bool {
    ws.a_n.gemm(1.0, &ws.jt, &ws.j, 0.0);
    for i in 0..ws.a_n.nrows() {
        ws.a_n[(i, i)] += lambda + mu;
    }
    ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
    for (d, o) in ws.delta.iter_mut().zip(&ws.offsets) {
        *d -= lambda * o;
    }
    cholesky_solve(&mut ws.a_n, &mut ws.delta)
}

/// (λ/2)‖θ − θ_ref‖² in scaled coordinates.
fn penalty_cost(
    problem: &IkProblem,
    layout: &Layout,
    pose: &Pose,
    reference: &Pose,
    buf: &mut [f64],
    lambda: f64,
) -> f64 {
    offset_norm(problem, layout, pose, reference, buf) * 0.5 * lambda
}
