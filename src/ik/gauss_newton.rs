//! Gauss–Newton with the pseudoinverse: δ = J⁺r in the JJᵀ form, J⁺ = Jᵀ(JJᵀ + εI)⁻¹.
//!
//! ε is tiny (1e-9 of the trace) so the step is the minimum-norm least-squares step away from
//! singularities and stays finite at them (full extension, aligned axes); a backtracking line
//! search and a per-unknown step cap keep it from overshooting where the linear model is poor.
//! Unlike [`super::dls`] there is no adaptive damping, so expect more jitter near singularities.

use super::line_search::{descend, Direction};
use super::normal::{damped_step, gram};
use super::params::{IkParams, StopReason};
use super::problem::IkProblem;
use super::step::clamp_step;
use super::workspace::Workspace;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Halvings of the Gauss–Newton step tried before falling back on steepest descent...
const NEWTON_HALVINGS: usize = 12;
/// ...and halvings of the steepest-descent step after it.
const DESCENT_HALVINGS: usize = 12;

/// Runs Gauss–Newton; returns (iterations, stop reason).
pub(crate) fn solve(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    ws: &mut Workspace,
) -> (usize, StopReason) {
    descend(skeleton, problem, params, pose, ws, |ws, _cost, attempt| {
        if attempt == 0 {
            let eps = gram(problem, ws);
            if !damped_step(ws, eps) {
                return Direction::None;
            }
            clamp_step(&mut ws.delta);
        } else if attempt == NEWTON_HALVINGS {
            // The Gauss–Newton direction failed (a poor linear model near a singularity or
            // an unreachable goal): fall back to the steepest-descent direction Jᵀr.
            ws.delta.gemv(1.0, &ws.jt, &ws.r, 0.0);
            clamp_step(&mut ws.delta);
        } else if attempt == NEWTON_HALVINGS + DESCENT_HALVINGS {
            return Direction::None;
        } else {
            ws.delta *= 0.5;
        }
        Direction::Try { accept_below: None }
    })
}
