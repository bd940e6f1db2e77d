//! A rig case: the model compared as a rig with a golden `.glb` (an earlier export of it):
//! joints added, removed, renamed or re-parented, rest and inverse bind matrices, weights, and
//! the skinned surfaces under seeded random poses both rigs take ([`crate::rig_diff`]). Blessing
//! writes the model as a GLB over the golden (for a `.glb` model, its bytes unchanged).

use std::path::Path;

use super::manifest::{Case, Manifest};
use super::poses::{case_map, load_model, MAP_HINT};
use super::result::{CaseError, CaseResult, CaseStatus, CaseTolerance, MovedJoint, MovedJoints};
use super::settings::rig_options;
use crate::atomic::write_atomically;
use crate::gltf_io::{load, posed_bytes, ContainerKind, GltfFile};
use crate::humanoid::HumanoidMap;
use crate::model::fk::forward_kinematics;
use crate::model::geometry::posed_bounds;
use crate::model::pose::{Pose, WorldTransforms};
use crate::rig_diff::{diff_rigs, random_pose_pairs};

/// Random poses a rig case takes unless it says otherwise.
pub const DEFAULT_RANDOM_POSES: u32 = 8;

/// The seed of a rig case's random poses unless it says otherwise.
pub const DEFAULT_SEED: u64 = 1;

/// Writes `model` as a GLB at `golden` (creating its folder).
fn write_golden(model: &GltfFile, golden: &Path) -> Result<(), CaseError> {
    let (bytes, _) = posed_bytes(
        model,
        &Pose::rest(&model.rig.skeleton),
        ContainerKind::Glb,
        false,
    )
    .map_err(CaseError::Model)?;
    let io = |source| CaseError::Write {
        path: golden.to_path_buf(),
        source,
    };
    if let Some(dir) = golden.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    write_atomically(golden, &bytes).map_err(io)
}

/// Compares the rig case with its golden (see the module's documentation), blessing or
/// leaving evidence, into `r`.
pub(super) fn compare(
    manifest: &Manifest,
    case: &Case,
    golden: &Path,
    out: &Path,
    bless: bool,
    r: &mut CaseResult,
) -> Result<(), CaseError> {
    let options = rig_options(&manifest.defaults, &case.settings).map_err(CaseError::Settings)?;
    r.tolerance = Some(CaseTolerance::Rig {
        position: options.position_tolerance,
        rotation_deg: options.angle_tolerance_deg,
        weight: options.weight_tolerance,
    });
    let mut options = options;
    let model = load_model(manifest, case)?;
    let evidence = out.join(format!(
        "{}.rig-diff.txt",
        super::names::file_stem(&case.name)
    ));
    r.evidence_paths = vec![evidence.clone()];
    let bless_because = |r: &mut CaseResult, why: &str| -> Result<(), CaseError> {
        write_golden(&model, golden)?;
        r.status = CaseStatus::Blessed;
        r.message = format!("golden written ({why})");
        Ok(())
    };
    if !golden.exists() {
        if bless {
            return bless_because(r, "was missing");
        }
        r.missing_golden();
        return Ok(());
    }
    let expected = match load(golden) {
        Ok(f) => f,
        Err(_) if bless => return bless_because(r, "was not a readable model"),
        Err(e) => return Err(CaseError::GoldenModel(e)),
    };
    // Both rigs' humanoid maps, the case's map file over each, match renamed joints by bone.
    let mut warnings = Vec::new();
    let mut map_of = |file: &GltfFile| -> Result<Option<HumanoidMap>, CaseError> {
        if file.rig.skins.is_empty() {
            return Ok(None); // the diff says so
        }
        case_map(manifest, case, file, 0, &mut warnings).map(Some)
    };
    options.humanoid_a = map_of(&expected)?;
    options.humanoid_b = map_of(&model)?;
    let count = case.random_poses.unwrap_or(DEFAULT_RANDOM_POSES) as usize;
    let seed = case.seed.unwrap_or(DEFAULT_SEED);
    let diff_error = |source| CaseError::RigDiff {
        model: model.path.clone(),
        source,
    };
    let poses =
        random_pose_pairs(&expected.rig, &model.rig, &options, count, seed).map_err(diff_error)?;
    let diff = diff_rigs(&expected.rig, &model.rig, &options, &poses).map_err(diff_error)?;
    // The maps matched joints only when one of the golden's has no namesake in the model.
    if !diff.renamed.is_empty() || !diff.removed.is_empty() {
        for (map, file) in [
            (&options.humanoid_a, golden),
            (&options.humanoid_b, &model.path),
        ] {
            warnings.extend(map.as_ref().and_then(|m| m.gaps_line(file, MAP_HINT)));
        }
    }
    r.warnings.extend(warnings);
    if diff.equal {
        r.status = CaseStatus::Pass;
        r.message = format!(
            "the rig equals its golden within tolerance ({} joints, {} poses)",
            diff.joints[1], count
        );
    } else if bless {
        return bless_because(r, "differed");
    } else {
        let text = diff.to_text();
        let io = |source| CaseError::Write {
            path: evidence.clone(),
            source,
        };
        std::fs::create_dir_all(out).map_err(io)?;
        write_atomically(&evidence, text.as_bytes()).map_err(io)?;
        r.diff = Some(evidence);
        r.status = CaseStatus::Fail;
        r.message = format!("the rig differs from its golden: {}", summary(&diff));
    }
    if !diff.equal {
        let moved = diff
            .moved
            .iter()
            .map(|m| MovedJoint {
                joint: m.joint.clone(),
                frame: None,
                time: None,
                distance: m.distance,
                percent_of_height: 0.0,
                rotation_deg: m.rotation_deg,
            })
            .collect();
        r.moved = Some(MovedJoints::new(
            rest_height(&expected).unwrap_or(diff.size),
            moved,
        ));
    }
    r.rig = Some(diff);
    Ok(())
}

/// The height of `file`'s character in its rest pose: the extent of its bounds along Y.
fn rest_height(file: &GltfFile) -> Option<f32> {
    let rig = &file.rig;
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut world);
    posed_bounds(rig, &world).map(|b| b.max.y - b.min.y)
}

/// The kinds of change a diff found, in a few words each.
pub fn summary(d: &crate::rig_diff::RigDiff) -> String {
    let mut parts = Vec::new();
    let names = |v: &[String]| v.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if !d.renamed.is_empty() {
        let list: Vec<String> = d
            .renamed
            .iter()
            .take(5)
            .map(|x| format!("{} -> {}", x.from, x.to))
            .collect();
        parts.push(format!("renamed {}", list.join(", ")));
    }
    if !d.added.is_empty() {
        parts.push(format!("added {}", names(&d.added)));
    }
    if !d.removed.is_empty() {
        parts.push(format!("removed {}", names(&d.removed)));
    }
    if !d.reparented.is_empty() {
        let list: Vec<String> = d
            .reparented
            .iter()
            .take(5)
            .map(|x| {
                format!(
                    "{} ({} -> {})",
                    x.joint,
                    x.from.as_deref().unwrap_or("root"),
                    x.to.as_deref().unwrap_or("root")
                )
            })
            .collect();
        parts.push(format!("re-parented {}", list.join(", ")));
    }
    if !d.rest.is_empty() {
        let list: Vec<String> = d.rest.iter().take(5).map(|x| x.joint.clone()).collect();
        parts.push(format!("rest transform of {}", list.join(", ")));
    }
    if !d.bind.is_empty() {
        let list: Vec<String> = d.bind.iter().take(5).map(|x| x.joint.clone()).collect();
        parts.push(format!("inverse bind matrix of {}", list.join(", ")));
    }
    if !d.meshes.is_empty() {
        let list: Vec<String> = d
            .meshes
            .iter()
            .take(3)
            .map(|m| format!("{}: {}", m.mesh, m.problem))
            .collect();
        parts.push(format!("meshes: {}", list.join("; ")));
    }
    if d.weights.changed > 0 {
        let list: Vec<String> = d
            .weights
            .joints
            .iter()
            .take(5)
            .map(|j| j.joint.clone())
            .collect();
        parts.push(format!(
            "weights of {} vertices ({})",
            d.weights.changed,
            list.join(", ")
        ));
    }
    if let Some(p) = &d.poses {
        if let Some(worst) = p.regions.first() {
            parts.push(format!(
                "posed surface moves up to {:.6} (around {}, in {})",
                worst.displacement, worst.joint, worst.pose
            ));
        }
    }
    parts.join("; ")
}
