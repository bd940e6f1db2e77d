//! Damped least squares (Levenberg–Marquardt) over all targets at once.
//!
//! Each iteration solves (J·Jᵀ + μI)·y = r and steps δ = Jᵀ·y, in the smaller of the m × m and
//! n × n forms (see [`super::normal`]). μ adapts: a step that lowers the cost is accepted and μ
//! falls tenfold; one that does not is rejected and μ doubles, which is the field's fix for jitter
//! near full extension and for unreachable targets (the limb straightens toward the goal instead
//! of oscillating).
//!
//! Regularisation toward the starting pose θ_ref acts, by default, in the null space of the
//! targets' Jacobian: the step minimises ‖r − Jδ‖² + μ‖δ − z‖² for z = −β·(θ − θ_ref), that is
//! δ = z + Jᵀ(JJᵀ + μI)⁻¹(r − Jz): the damped step plus z projected by (I − Jᵀ(JJᵀ + μI)⁻¹J),
//! one Cholesky factorisation for both. The projection is damped like the step, so z moves
//! the redundant joints and, along directions J barely sees (σ² ≲ μ), a little of the goals;
//! μ falls tenfold with every accepted step, so near a solution it is the exact null-space
//! projection and never keeps a reachable target from being reached. Started from θ_ref, the
//! damped steps Jᵀy already lie in J's row space, so the solution is close to the least-change
//! one and the pull mostly undoes drift from clamped steps and limits; stiffness
//! (the column scaling) is what shapes which joints move. In [`Regularization::Penalty`] mode
//! the course's trade-off is solved instead: (JᵀJ + λI + μI)·δ = Jᵀr − λ(θ − θ_ref), in
//! coordinates scaled by 1/√stiffness so W = I. Limits are projected after every step, and a
//! joint whose limit cuts a step leaves the next attempt (an active set). Nothing is allocated
//! inside the loop.

use super::normal::{damped_step, damped_step_toward, gradient, gram, regularized_step};
use super::params::{IkParams, Regularization, StopReason};
use super::problem::IkProblem;
use super::residual::{converged, jacobian, residuals, trial_cost_chains};
use super::step::{apply_step_raw, clamp_step, project_limits_tracking, zero_frozen_columns};
use super::workspace::Workspace;
use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Smallest Levenberg–Marquardt μ.
const MU_MIN: f64 = 1e-9;
/// Largest μ: beyond it the step is negligible and the solve has stalled.
const MU_MAX: f64 = 1e8;
/// μ grows by this factor after a rejected step, and shrinks by [`MU_SHRINK`] after an
/// accepted one. A doubling and a tenth (they were four times and a half): the damping falls
/// fast once steps succeed, so a solve turns into Gauss–Newton within two or three steps, and
/// a rejection backs off gently rather than jumping past the damping that would have worked.
/// On `bench-ik` of the 63-joint VRoid rig (500 problems) the median fell from 6 to 5
/// iterations, and the solve rate of the rigs with long spines went up: cc_base 56.8% →
/// 99.9%, unreal_mannequin 62.1% → 99.7%, biped_max 81.4% → 99.8% (1000 problems each,
/// seed 1).
const MU_GROW: f64 = 2.0;
/// μ shrinks by this factor after an accepted step (see [`MU_GROW`]).
const MU_SHRINK: f64 = 0.1;
/// An accepted step that lowers the cost by at most this relative amount...
const STALL_GAIN: f64 = 1e-14;
/// ...while moving no unknown by more than this has stalled.
const STALL_STEP: f64 = 1e-7;
/// The null-space pull per iteration is this times λ (capped at a full step back).
const PULL_GAIN: f64 = 10.0;

/// Runs DLS; returns (iterations, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    let lambda = params.regularization.max(0.0) as f64;
    let penalty = params.mode == Regularization::Penalty && lambda > 0.0;
    // Null-space pull per iteration: strong enough to matter, never above a full step back.
    let beta = (PULL_GAIN * lambda).min(1.0);
    let mut mu = (params.damping as f64).powi(2).max(MU_MIN);
    let mut pull = 1.0f64;
    forward_kinematics(skeleton, pose, &mut ws.world);
    let mut cost = residuals(problem, &ws.world, &mut ws.r);
    if penalty {
        cost += penalty_cost(problem, pose, &ws.reference, &mut ws.offsets_trial, lambda);
    }
    let mut iterations = 0;
    let mut need_jacobian = true;
    while iterations < params.max_iterations {
        if converged(problem, params, &ws.world) {
            return (iterations, StopReason::Reached);
        }
        iterations += 1;
        if need_jacobian {
            jacobian(skeleton, problem, params, pose, ws);
            zero_frozen_columns(problem, ws);
            problem.offset_from_reference(pose, &ws.reference, &mut ws.offsets);
            for (o, s) in ws.offsets.iter_mut().zip(&problem.layout.scale) {
                *o /= *s as f64;
            }
        }
        let solved = if penalty {
            penalty_step(problem, ws, lambda, mu)
        } else {
            task_step(problem, ws, mu, beta * pull)
        };
        if !solved {
            mu = (mu * MU_GROW).min(MU_MAX);
            need_jacobian = false;
            continue;
        }
        clamp_step(&mut ws.delta);
        ws.trial.locals.clone_from(&pose.locals);
        apply_step_raw(skeleton, problem, &ws.world, &mut ws.trial, &ws.delta);
        project_limits_tracking(problem, &mut ws.trial, &mut ws.blocked);
        let mut trial = trial_cost_chains(skeleton, problem, ws);
        if penalty {
            trial += penalty_cost(
                problem,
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
            mu = (mu * MU_SHRINK).max(MU_MIN);
            pull = 1.0;
            need_jacobian = true;
            ws.frozen.iter_mut().for_each(|f| *f = false);
            if gain <= STALL_GAIN * (1.0 + cost) && ws.delta.amax() < STALL_STEP {
                return (iterations, StopReason::Stalled);
            }
        } else if freeze_blocked(problem, ws) {
            // The limits cut the step: retry without the joints that sit at their limits
            // (an active set), at the same damping.
            need_jacobian = false;
        } else {
            mu *= MU_GROW;
            pull *= 0.5;
            need_jacobian = false;
            if mu > MU_MAX {
                return (iterations, StopReason::Stalled);
            }
        }
    }
    if converged(problem, params, &ws.world) {
        (iterations, StopReason::Reached)
    } else {
        (iterations, StopReason::MaxIterations)
    }
}

/// ‖θ − θ_ref‖² in scaled coordinates.
fn offset_norm(problem: &IkProblem, pose: &Pose, reference: &Pose, buf: &mut [f64]) -> f64 {
    problem.offset_from_reference(pose, reference, buf);
    buf.iter()
        .zip(&problem.layout.scale)
        .map(|(o, s)| (o / *s as f64).powi(2))
        .sum()
}

/// Freezes the joints whose limits cut the last trial step and drops their columns; false if
/// there were none to freeze.
fn freeze_blocked(problem: &IkProblem, ws: &mut Workspace) -> bool {
    let mut any = false;
    for k in 0..ws.frozen.len() {
        if ws.blocked[k] && !ws.frozen[k] {
            ws.frozen[k] = true;
            any = true;
        }
    }
    if any {
        zero_frozen_columns(problem, ws);
    }
    any
}

/// δ = Jᵀ(JJᵀ + μI)⁻¹r, plus the pull z = −β·(θ − θ_ref) projected (at the same damping) so
/// that it leaves the targets alone: δ = z + Jᵀ(JJᵀ + μI)⁻¹(r − Jz) (just the step when β = 0).
fn task_step(problem: &IkProblem, ws: &mut Workspace, mu: f64, beta: f64) -> bool {
    gram(problem, ws);
    if beta > 0.0 {
        pull_motion(problem, ws, beta);
        damped_step_toward(ws, mu)
    } else {
        damped_step(ws, mu)
    }
}

/// z = −β·(θ − θ_ref), without the joints that are frozen or were blocked by their limits.
fn pull_motion(problem: &IkProblem, ws: &mut Workspace, beta: f64) {
    for (z, o) in ws.z.iter_mut().zip(&ws.offsets) {
        *z = -beta * o;
    }
    for (k, range) in problem.layout.node_dofs.iter().enumerate() {
        if ws.frozen[k] || ws.blocked[k] {
            for c in range.clone() {
                ws.z[c] = 0.0;
            }
        }
    }
}

/// (JᵀJ + (λ + μ)I)·δ = Jᵀr − λ(θ − θ_ref).
fn penalty_step(problem: &IkProblem, ws: &mut Workspace, lambda: f64, mu: f64) -> bool {
    gram(problem, ws);
    gradient(ws);
    for (d, o) in ws.delta.iter_mut().zip(&ws.offsets) {
        *d -= lambda * o;
    }
    regularized_step(ws, lambda + mu)
}

/// (λ/2)‖θ − θ_ref‖² in scaled coordinates.
fn penalty_cost(
    problem: &IkProblem,
    pose: &Pose,
    reference: &Pose,
    buf: &mut [f64],
    lambda: f64,
) -> f64 {
    offset_norm(problem, pose, reference, buf) * 0.5 * lambda
}

#[cfg(test)]
mod tests {
    use crate::ik::{IkBenchmark, IkParams, SolverKind};

    #[test]
    fn dls_solves_the_vroid_benchmark_as_often_as_gauss_newton() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/corpus/vroid_avatar.glb");
        let rig = crate::gltf_io::load(&path).unwrap().rig;
        let bench = IkBenchmark::new(&rig, 0, 200, 9, true).unwrap();
        let dls = bench.run(&rig, &IkParams::default());
        let gn = bench.run(
            &rig,
            &IkParams {
                solver: SolverKind::GaussNewton,
                ..IkParams::default()
            },
        );
        assert_eq!(dls.solved, dls.problems, "{dls:?}");
        assert!(dls.solved >= gn.solved, "{dls:?} vs {gn:?}");
        assert!(dls.median_iterations <= 6, "{dls:?}");
    }
}
