//! Inverse kinematics: given world-space goals for several joints, find the pose.
//!
//! The problem is the course's min over θ = (t0, R0, R1, …) of
//! ½ Σ w_i‖f_i(θ) − x̃_i‖² + (λ/2)(θ − θ_ref)ᵀW(θ − θ_ref). Solvers share the problem, the
//! Jacobian and the workspace and differ only in the step they take:
//!
//! | solver | step |
//! |---|---|
//! | [`dls`] (default) | damped least squares / Levenberg–Marquardt over all targets, adaptive damping with step acceptance, regularisation in the null space |
//! | [`gauss_newton`] | pseudoinverse J⁺ in the JJᵀ form with a tiny Tikhonov term, backtracking |
//! | [`jacobian_transpose`] | gradient descent along Jᵀr with an Armijo line search |
//! | [`ccd`] | cyclic coordinate descent over every target's chain |
//! | [`fabrik`] | FABRIK with sub-bases for several end effectors (Aristidou & Lasenby 2011) |
//! | [`two_bone`] | the analytic two-joint solution (law of cosines) with a pole vector |
//!
//! Not converging is a report, not an error: unreachable targets end with the best compromise
//! and `converged: false`. Only an invalid problem is an error.

pub mod bench;
pub mod ccd;
pub mod dls;
pub mod fabrik;
pub mod gauss_newton;
pub mod jacobian_transpose;
pub mod limits;
pub mod pole;
pub mod problem;
pub mod random;
pub mod report;
pub mod spec;
pub mod two_bone;
pub mod workspace;

use std::time::Instant;

use glam::Vec3;
use serde::Serialize;

pub use problem::{Dof, IkProblem, Layout, Limit, Regularization, Target};
pub use workspace::Workspace;

use crate::model::fk::forward_kinematics;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;
use workspace::{residuals, world_rotation};

/// Which solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Damped least squares (Levenberg–Marquardt).
    Dls,
    /// Gauss–Newton with the pseudoinverse.
    GaussNewton,
    /// Jacobian transpose with a line search.
    Jt,
    /// Cyclic coordinate descent.
    Ccd,
    /// FABRIK.
    Fabrik,
    /// Analytic two-bone.
    TwoBone,
}

impl SolverKind {
    /// All solvers, in documentation order.
    pub const ALL: [SolverKind; 6] = [
        SolverKind::Dls,
        SolverKind::GaussNewton,
        SolverKind::Jt,
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::TwoBone,
    ];

    /// The name used in pose files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Dls => "dls",
            SolverKind::GaussNewton => "gauss-newton",
            SolverKind::Jt => "jt",
            SolverKind::Ccd => "ccd",
            SolverKind::Fabrik => "fabrik",
            SolverKind::TwoBone => "two-bone",
        }
    }

    /// Parses a solver name.
    pub fn from_name(name: &str) -> Option<SolverKind> {
        SolverKind::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// How the Jacobian is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianKind {
    /// a × r for positions, a for orientations.
    Analytic,
    /// Central finite differences (for tests of the analytic one).
    FiniteDifference,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkParams {
    /// The solver.
    pub solver: SolverKind,
    /// Iteration limit. Default [`IkParams::DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Position tolerance relative to the character's height. Default
    /// [`IkParams::DEFAULT_TOLERANCE`].
    pub tolerance: f32,
    /// Rotation tolerance in radians. Default [`IkParams::DEFAULT_ROTATION_TOLERANCE`].
    pub rotation_tolerance: f32,
    /// Initial damping (DLS); its square is the Levenberg–Marquardt μ. Default
    /// [`IkParams::DEFAULT_DAMPING`].
    pub damping: f32,
    /// λ, the pull toward the starting pose. Default [`IkParams::DEFAULT_REGULARIZATION`].
    pub regularization: f32,
    /// Where the regularisation acts.
    pub mode: Regularization,
    /// Analytic or finite-difference Jacobian.
    pub jacobian: JacobianKind,
}

impl IkParams {
    /// 100 iterations.
    pub const DEFAULT_MAX_ITERATIONS: usize = 100;
    /// 1e-4 × height.
    pub const DEFAULT_TOLERANCE: f32 = 1e-4;
    /// 1e-3 rad (0.057°).
    pub const DEFAULT_ROTATION_TOLERANCE: f32 = 1e-3;
    /// 0.1.
    pub const DEFAULT_DAMPING: f32 = 0.1;
    /// 0.01.
    pub const DEFAULT_REGULARIZATION: f32 = 0.01;
}

impl Default for IkParams {
    fn default() -> Self {
        IkParams {
            solver: SolverKind::Dls,
            max_iterations: Self::DEFAULT_MAX_ITERATIONS,
            tolerance: Self::DEFAULT_TOLERANCE,
            rotation_tolerance: Self::DEFAULT_ROTATION_TOLERANCE,
            damping: Self::DEFAULT_DAMPING,
            regularization: Self::DEFAULT_REGULARIZATION,
            mode: Regularization::NullSpace,
            jacobian: JacobianKind::Analytic,
        }
    }
}

/// Why a solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every target within tolerance.
    Reached,
    /// The iteration limit was hit.
    MaxIterations,
    /// No step improves the fit any more: the targets are out of reach, conflicting, or
    /// blocked by limits.
    Stalled,
}

impl StopReason {
    /// A sentence for messages.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Reached => "all targets reached",
            StopReason::MaxIterations => "iteration limit reached before the targets",
            StopReason::Stalled => {
                "no further progress: targets out of reach, conflicting or blocked by limits"
            }
        }
    }
}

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
    /// Wall time of the solve in microseconds.
    pub time_us: f64,
    /// Per target, in problem order, measured on the final pose.
    pub targets: Vec<TargetResult>,
}

/// Errors that make a problem unsolvable by the chosen solver.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IkError {
    /// The problem has no targets.
    #[error("the IK problem has no targets")]
    NoTargets,
    /// Nothing can move.
    #[error("no joint can move toward the targets (all locked, or targets on the root)")]
    NothingToMove,
    /// The two-bone solver needs two moving joints above each target.
    #[error("two-bone needs two moving joints above target {node}: {why}")]
    NotTwoBone {
        /// Skeleton index of the target node.
        node: usize,
        /// What is missing.
        why: &'static str,
    },
}

/// Solves `problem` starting from (and regularised toward) `pose`, leaving the solution in
/// `pose`.
pub fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> Result<SolveReport, IkError> {
    if problem.targets.is_empty() {
        return Err(IkError::NoTargets);
    }
    if ws.dofs() == 0 && params.solver != SolverKind::TwoBone {
        return Err(IkError::NothingToMove);
    }
    let start = Instant::now();
    ws.reference.locals.clone_from(&pose.locals);
    workspace::project_limits(problem, &ws.layout, pose);
    pole::apply_poles(skeleton, problem, pose, &mut ws.world);
    let (iterations, stop) = match params.solver {
        SolverKind::Dls => dls::solve(skeleton, problem, params, pose, ws),
        SolverKind::GaussNewton => gauss_newton::solve(skeleton, problem, params, pose, ws),
        SolverKind::Jt => jacobian_transpose::solve(skeleton, problem, params, pose, ws),
        SolverKind::Ccd => ccd::solve(skeleton, problem, params, pose, ws),
        SolverKind::Fabrik => fabrik::solve(skeleton, problem, params, pose, ws),
        SolverKind::TwoBone => two_bone::solve(skeleton, problem, params, pose, ws)?,
    };
    // The pole swivel turns a chain about its root–effector axis, so it keeps the effector.
    pole::apply_poles(skeleton, problem, pose, &mut ws.world);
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

/// Per-target errors of the pose whose world transforms are `world`.
pub fn evaluate(
    problem: &IkProblem,
    world: &crate::model::pose::WorldTransforms,
) -> Vec<TargetResult> {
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
pub fn within_tolerance(problem: &IkProblem, params: &IkParams, results: &[TargetResult]) -> bool {
    let tol = params.tolerance * problem.height;
    results.iter().all(|r| {
        r.error <= tol
            && r.rotation_error_deg
                .is_none_or(|d| d.to_radians() <= params.rotation_tolerance)
    })
}

/// Whether every target is within tolerance, from the residual vector (no allocation).
pub(crate) fn residuals_converged(
    problem: &IkProblem,
    params: &IkParams,
    world: &crate::model::pose::WorldTransforms,
) -> bool {
    let tol = params.tolerance * problem.height;
    problem.targets.iter().all(|t| {
        let m = &world.matrices[t.node];
        let ok = (Vec3::from(m.translation) - t.position).length() <= tol;
        ok && t
            .rotation
            .is_none_or(|goal| goal.angle_between(world_rotation(m)) <= params.rotation_tolerance)
    })
}

/// ½‖r‖² of `pose` (runs FK into the trial buffers).
pub(crate) fn trial_cost(skeleton: &Skeleton, problem: &IkProblem, ws: &mut Workspace) -> f64 {
    forward_kinematics(skeleton, &ws.trial, &mut ws.trial_world);
    residuals(problem, &ws.trial_world, &mut ws.r_trial)
}
