//! The IK report written by `rigpose pose --report`/`--json`: solver statistics, per-target
//! errors measured on the final pose, and the joints as `inspect` reports them.

use serde::Serialize;

use crate::inspect::{joints_in_pose, JointReport};
use crate::model::pose::Pose;
use crate::model::rig::Rig;
use crate::pose_file::IkOutcome;

/// One target's result.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// Joint name.
    pub joint: String,
    /// Goal position.
    pub target: [f32; 3],
    /// Reached position.
    pub achieved: [f32; 3],
    /// Distance in scene units.
    pub error: f32,
    /// Rotation error in degrees, when the target has a rotation.
    pub rotation_error_deg: Option<f32>,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct IkReport {
    /// Solver name.
    pub solver: &'static str,
    /// Iterations run.
    pub iterations: usize,
    /// Every target within tolerance.
    pub converged: bool,
    /// Why the solver stopped.
    pub stop_reason: super::StopReason,
    /// Solve time in microseconds.
    pub time_us: f64,
    /// The character's height (unit of the relative tolerance).
    pub height: f32,
    /// Tolerance in scene units.
    pub tolerance: f32,
    /// Per target.
    pub targets: Vec<TargetReport>,
    /// Joints of the solved skin in the final pose.
    pub joints: Vec<JointReport>,
}

/// Builds the report for `outcome` whose final pose is `pose`.
pub fn build(rig: &Rig, outcome: &IkOutcome, pose: &Pose) -> IkReport {
    let r = &outcome.report;
    IkReport {
        solver: outcome.params.solver.name(),
        iterations: r.iterations,
        converged: r.converged,
        stop_reason: r.stop_reason,
        time_us: r.time_us,
        height: outcome.problem.height,
        tolerance: outcome.params.tolerance * outcome.problem.height,
        targets: outcome
            .problem
            .targets
            .iter()
            .zip(&r.targets)
            .map(|(t, res)| TargetReport {
                joint: rig.skeleton.name(t.node).to_string(),
                target: t.position.to_array(),
                achieved: res.achieved.to_array(),
                error: res.error,
                rotation_error_deg: res.rotation_error_deg,
            })
            .collect(),
        joints: joints_in_pose(rig, outcome.skin, pose),
    }
}
