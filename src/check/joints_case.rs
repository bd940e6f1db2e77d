//! A joint case: every joint's world position and rotation, and the posed bounds, of the case's
//! pose (or each frame of its clip), compared with a golden JSON snapshot within a tolerance in
//! × the character's size and in degrees. A thumbnail cannot show a joint that moved 1 mm; this
//! can, and it names the joints that moved most.

use std::path::Path;

use super::manifest::{Case, Manifest};
use super::poses::{case_poses, load_model};
use super::result::{CaseError, CaseResult, CaseStatus, CaseTolerance, MovedJoint, MovedJoints};
use super::settings::joint_tolerance;
use super::snapshot_file::{read_snapshot, write_snapshot};
use crate::snapshot::{JointSnapshot, SnapshotComparison};

/// A one-line summary of a failed comparison: the joints beyond tolerance, worst first.
fn describe_failure(c: &SnapshotComparison, size: f32) -> String {
    let mut parts: Vec<String> = c.mismatches.iter().take(3).cloned().collect();
    for e in &c.worst {
        parts.push(format!(
            "{}{} moved {:.6} ({:.1e} × size {size:.3}), turned {:.4}°",
            e.joint,
            if c.worst.iter().any(|x| x.frame != 0) || e.frame != 0 {
                format!(" (frame {})", e.frame)
            } else {
                String::new()
            },
            e.position,
            e.position_relative,
            e.rotation_deg
        ));
    }
    format!(
        "joints differ: worst position {:.2e} × size, worst rotation {:.4}°; {}",
        c.worst_position,
        c.worst_rotation_deg,
        parts.join("; ")
    )
}

/// Compares the joint case with its golden (see the module's documentation), blessing or
/// leaving evidence, into `r`.
pub(super) fn compare(
    manifest: &Manifest,
    case: &Case,
    golden: &Path,
    out: &Path,
    bless: bool,
    r: &mut CaseResult,
) -> Result<(), CaseError> {
    let tolerance =
        joint_tolerance(&manifest.defaults, &case.settings).map_err(CaseError::Settings)?;
    r.tolerance = Some(CaseTolerance::Joints {
        position: tolerance.position,
        rotation_deg: tolerance.rotation_deg,
    });
    let file = load_model(manifest, case)?;
    let posed = case_poses(manifest, case, &file)?;
    r.warnings.extend(posed.warnings);
    let actual = JointSnapshot::of(&file.rig, &posed.poses);
    let snapshot_error = |source| CaseError::Snapshot(Box::new(source));
    let bless_because = |r: &mut CaseResult, why: &str| -> Result<(), CaseError> {
        write_snapshot(&actual, golden).map_err(snapshot_error)?;
        r.status = CaseStatus::Blessed;
        r.message = format!("golden written ({why})");
        Ok(())
    };
    let evidence = out.join(format!(
        "{}.actual.joints.json",
        super::names::file_stem(&case.name)
    ));
    r.evidence_paths = vec![evidence.clone()];
    let leave_evidence = |r: &mut CaseResult| -> Result<(), CaseError> {
        write_snapshot(&actual, &evidence).map_err(snapshot_error)?;
        r.actual = Some(evidence.clone());
        Ok(())
    };
    if !golden.exists() {
        if bless {
            return bless_because(r, "was missing");
        }
        leave_evidence(r)?;
        r.missing_golden();
        return Ok(());
    }
    let expected = match read_snapshot(golden) {
        Ok(s) => s,
        Err(_) if bless => return bless_because(r, "was not a readable snapshot"),
        Err(e) => return Err(snapshot_error(e)),
    };
    let comparison = actual.compare(&expected, tolerance);
    let passed = comparison.passed;
    r.message = if passed {
        format!(
            "{} joint transforms within tolerance (worst {:.2e} × size, {:.4}°)",
            comparison.compared, comparison.worst_position, comparison.worst_rotation_deg
        )
    } else {
        describe_failure(&comparison, expected.size)
    };
    if !passed {
        let height = expected
            .frames
            .first()
            .and_then(|f| f.bounds)
            .map_or(expected.size, |[min, max]| max[1] - min[1]);
        let clip = expected.frames.len() > 1;
        let moved = comparison
            .moved
            .iter()
            .map(|e| MovedJoint {
                joint: e.joint.clone(),
                frame: clip.then_some(e.frame),
                time: expected.frames.get(e.frame).and_then(|f| f.time),
                distance: e.position,
                percent_of_height: 0.0,
                rotation_deg: e.rotation_deg,
            })
            .collect();
        r.moved = Some(MovedJoints::new(height, moved));
    }
    r.joints = Some(comparison);
    if passed {
        r.status = CaseStatus::Pass;
    } else if bless {
        return bless_because(r, "differed");
    } else {
        leave_evidence(r)?;
        r.status = CaseStatus::Fail;
    }
    Ok(())
}
