//! What the IK step of a pose did: the resolved problem, the settings, the solver's report,
//! and where each goal came from.

use crate::ik::{IkParams, IkProblem, SolveReport};

/// The result of the IK step of a pose.
#[derive(Debug, Clone)]
pub struct IkOutcome {
    /// The resolved problem: the section's targets, then its pins (or the default soft pins).
    pub problem: IkProblem,
    /// The settings used.
    pub params: IkParams,
    /// The skin whose joints the targets name.
    pub skin: usize,
    /// What the solver did.
    pub report: SolveReport,
    /// For each goal of `problem`, what it is and where it was asked for.
    pub goals: Vec<GoalOrigin>,
}

/// What a goal of an IK problem is, for reports and messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GoalOrigin {
    /// `target`, `pin`, or `soft pin` (a default of the humanoid map).
    pub kind: &'static str,
    /// Where it was asked for (`ik.targets[0]`, `--pin foot.L`), or `humanoid defaults`.
    pub location: String,
}

impl IkOutcome {
    /// The position tolerance in scene units.
    pub fn tolerance(&self) -> f32 {
        self.params.tolerance * self.problem.size()
    }
}
