//! The IK report written by `rigpose pose --report`/`--json`: solver statistics, each goal's
//! errors in their own units (scene units for positions, degrees for rotations and aims), the
//! stretch ratios chosen, and the joints as `inspect` reports them.

use serde::Serialize;

use super::outcome::IkOutcome;
use crate::ik::StopReason;
use crate::inspect::{joints_in_pose, JointReport};
use crate::model::pose::Pose;
use crate::model::rig::Rig;

/// One goal's result in the report.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// Joint name.
    pub joint: String,
    /// `target`, `pin`, or `soft pin` (a humanoid default, not counted in `converged`).
    pub kind: &'static str,
    /// Goal position, when the goal has one.
    pub target: Option<[f32; 3]>,
    /// Reached position of the joint.
    pub achieved: [f32; 3],
    /// Distance to the goal position in scene units, when the goal has one.
    pub error: Option<f32>,
    /// Rotation error in degrees, when the goal has a rotation.
    pub rotation_error_deg: Option<f32>,
    /// Angle between the aimed axis and the point, in degrees, for an aim.
    pub aim_error_deg: Option<f32>,
    /// Angle between the aim's up axis and its goal, in degrees, for an aim with one.
    pub up_error_deg: Option<f32>,
    /// Every part of the goal within tolerance.
    pub reached: bool,
}

/// A stretched bone in the report.
#[derive(Debug, Clone, Serialize)]
pub struct StretchReport {
    /// The joint whose bone (to its children) stretched.
    pub joint: String,
    /// Its length over its rest length.
    pub ratio: f32,
}

/// The IK report written by `rigpose pose --report`/`--json`: solver statistics, per-goal
/// errors measured on the final pose, and the joints as `inspect` reports them.
#[derive(Debug, Clone, Serialize)]
pub struct IkReport {
    /// Solver name.
    pub solver: &'static str,
    /// Iterations run.
    pub iterations: usize,
    /// Every goal within tolerance (soft pins aside).
    pub converged: bool,
    /// Why the solver stopped.
    pub stop_reason: StopReason,
    /// Solve time in microseconds.
    pub time_us: f64,
    /// The character's size: the largest side of its bounds in the pose IK started from, the
    /// unit of the relative tolerance.
    pub size: f32,
    /// The same value as `size`, under the name earlier versions gave it; kept in the JSON for
    /// scripts that read it.
    pub height: f32,
    /// Tolerance in scene units.
    pub tolerance: f32,
    /// Per goal: the section's targets, then the pins.
    pub targets: Vec<TargetReport>,
    /// The ratios of the bones that could stretch.
    pub stretch: Vec<StretchReport>,
    /// Joints of the solved skin in the final pose.
    pub joints: Vec<JointReport>,
}

/// The report of `outcome`, whose final pose is `pose`.
pub fn ik_report(rig: &Rig, outcome: &IkOutcome, pose: &Pose) -> IkReport {
    let r = &outcome.report;
    let name = |node: usize| rig.skeleton.name(node).to_string();
    IkReport {
        solver: outcome.params.solver.name(),
        iterations: r.iterations,
        converged: r.converged,
        stop_reason: r.stop_reason,
        time_us: r.time_us,
        size: outcome.problem.size(),
        height: outcome.problem.size(),
        tolerance: outcome.tolerance(),
        targets: outcome
            .problem
            .targets()
            .iter()
            .zip(&r.targets)
            .enumerate()
            .map(|(k, (t, res))| TargetReport {
                joint: name(t.node),
                kind: outcome.goals.get(k).map_or("target", |g| g.kind),
                target: t.position.map(|p| p.to_array()),
                achieved: res.achieved.to_array(),
                error: res.error,
                rotation_error_deg: res.rotation_error_deg,
                aim_error_deg: res.aim_error_deg,
                up_error_deg: res.up_error_deg,
                reached: res.met,
            })
            .collect(),
        stretch: r
            .stretch
            .iter()
            .map(|&(node, ratio)| StretchReport {
                joint: name(node),
                ratio,
            })
            .collect(),
        joints: joints_in_pose(rig, outcome.skin, pose),
    }
}
