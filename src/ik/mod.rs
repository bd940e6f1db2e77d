//! Inverse kinematics: given world-space goals for several joints, find the pose.
//!
//! The problem is the course's min over θ = (t0, R0, R1, …) of
//! ½ Σ w_i‖f_i(θ) − x̃_i‖² + (λ/2)(θ − θ_ref)ᵀW(θ − θ_ref). Solvers share the problem, the
//! Jacobian and the workspace and differ only in the step they take:
//!
//! | solver | step |
//! |---|---|
//! | `dls` (default) | damped least squares / Levenberg–Marquardt over all targets, adaptive damping with step acceptance, regularisation in the null space |
//! | `gauss-newton` | pseudoinverse J⁺ in the JJᵀ form with a tiny Tikhonov term, backtracking |
//! | `jt` | gradient descent along Jᵀr with an Armijo line search |
//! | `ccd` | cyclic coordinate descent over every target's chain, Anderson-accelerated |
//! | `fabrik` | FABRIK with sub-bases for several end effectors (Aristidou & Lasenby 2011), Anderson-accelerated; under limits the hinged limb ends are units and the trunk turns for the limbs' roots |
//! | `two-bone` | the analytic two-joint solution (law of cosines) with a pole vector |
//!
//! Not converging is a report, not an error: unreachable targets end with the best compromise
//! and `converged: false`. Only an invalid problem or call is an error.
//!
//! The rooms: `problem` (what to solve, built and checked once), `params` (how), `solve` (the
//! entry), `workspace` (per-solve buffers), `residual` (r and J), `normal` (the normal
//! equations in their smaller form), `step` (how a pose changes: the one limit projection and
//! the one root move), `line_search` (the loop of Gauss–Newton and Jacobian transpose),
//! `accelerate` (the Anderson step after each CCD or FABRIK iteration), one file per solver,
//! `pole`, `limits`, and the benchmark with its random problems.

mod accelerate;
mod aim;
mod benchmark;
mod ccd;
mod chains;
mod dls;
mod error;
mod fabrik;
mod gauss_newton;
mod jacobian_transpose;
mod limits;
mod line_search;
mod normal;
mod params;
mod pole;
mod problem;
mod random;
mod residual;
mod solve;
mod step;
mod two_bone;
mod workspace;

pub use benchmark::{BenchResult, BenchSpec, IkBenchmark};
pub use error::{IkError, LimitProblem, NodeRole, PoseProblem};
pub use limits::JointLimit;
pub use params::{IkParams, JacobianKind, Regularization, SolverKind, StopReason};
pub use problem::{Aim, IkProblem, IkProblemBuilder, IkTarget, Stretch};
pub use solve::{solve, SolveReport, TargetResult};
pub use workspace::Workspace;
