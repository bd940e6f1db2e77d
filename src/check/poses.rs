//! What a case poses: its model, its pose file's edits, and the pose of each frame (one pose
//! when the case takes no frames of a clip). Shared by image and joint cases.

use crate::frames::{clip_poses_mapped, find_clip, FrameError};
use crate::gltf_io::GltfFile;
use crate::humanoid::HumanoidMap;
use crate::model::pose::Pose;
use crate::pose_file::parse_pose;
use crate::posing::{humanoid_map, IkOutcome, PoseEdits};

use super::manifest::{Case, Manifest};
use super::result::CaseError;

/// The case's model, loaded with the default (folder-bound) rules.
pub(super) fn load_model(manifest: &Manifest, case: &Case) -> Result<GltfFile, CaseError> {
    crate::gltf_io::load(&manifest.dir.join(&case.model)).map_err(CaseError::Model)
}

/// What a case poses.
pub(super) struct CasePoses {
    /// The pose of each frame, with its time (`None` for a case of one pose).
    pub poses: Vec<(Option<f32>, Pose)>,
    /// What IK did, for a case of one pose whose pose file has an IK section.
    pub ik: Option<IkOutcome>,
    /// Warnings about the model's humanoid map (its VRM section; its gaps, when the pose uses
    /// the map).
    pub warnings: Vec<String>,
}

/// How the gap warnings tell the user to settle a bone.
pub(super) const MAP_HINT: &str = "humanoid =";

/// The humanoid map of skin `skin` of the case's model: the model's own (its VRM section, else
/// its names and shape), the case's `humanoid` map file over it, as `rigpose render
/// --humanoid` takes it. Warnings about the VRM section are added to `warnings`.
pub(super) fn case_map(
    manifest: &Manifest,
    case: &Case,
    file: &GltfFile,
    skin: usize,
    warnings: &mut Vec<String>,
) -> Result<HumanoidMap, CaseError> {
    let map_file = manifest.map_file(case).map_err(CaseError::Settings)?;
    let entries = map_file.as_ref().map(|(p, e)| (p.as_path(), e.as_slice()));
    let (map, found) = humanoid_map(file, skin, entries).map_err(|source| CaseError::Humanoid {
        model: file.path.clone(),
        source: Box::new(source),
    })?;
    warnings.extend(found);
    Ok(map)
}

/// The pose of each of the case's frames, with its time (`None` for a case of one pose).
pub(super) fn case_poses(
    manifest: &Manifest,
    case: &Case,
    file: &GltfFile,
) -> Result<CasePoses, CaseError> {
    let edits = match &case.pose {
        None => PoseEdits::new(case.name.clone()),
        Some(p) => {
            let path = manifest.dir.join(p);
            let text = std::fs::read_to_string(&path).map_err(|source| CaseError::PoseRead {
                path: path.clone(),
                source,
            })?;
            let name = path.display().to_string();
            PoseEdits::from(parse_pose(&name, &text).map_err(CaseError::PoseFile)?)
        }
    };
    let posing = |source| CaseError::Posing {
        model: file.path.clone(),
        source: Box::new(source),
    };
    let mut warnings = Vec::new();
    let map = match case.pose {
        None => None,
        Some(_) => {
            let skin = edits.skin_index(&file.rig).map_err(posing)?;
            Some(case_map(manifest, case, file, skin, &mut warnings)?)
        }
    };
    let posed = |poses, ik, mut warnings: Vec<String>| {
        if let (Some(map), true) = (&map, edits.uses_humanoid_map()) {
            warnings.extend(map.gaps_line(&file.path, MAP_HINT));
        }
        CasePoses {
            poses,
            ik,
            warnings,
        }
    };
    let (Some(times), Some(animation)) = (case.frame_times(), &case.animation) else {
        let (pose, ik) = if case.pose.is_none() {
            (Pose::rest(&file.rig.skeleton), None)
        } else {
            edits
                .apply_with_ik_mapped(&file.rig, map.as_ref())
                .map_err(posing)?
        };
        return Ok(posed(vec![(None, pose)], ik, warnings));
    };
    let frames = |source: FrameError| CaseError::Frames {
        model: file.path.clone(),
        source,
    };
    let clip = find_clip(&file.rig, animation).map_err(frames)?;
    let times = times
        .resolve(file.rig.animations[clip].duration())
        .map_err(frames)?;
    if !case.is_sheet() {
        crate::frames::check_distinct(&times).map_err(frames)?;
    }
    let poses =
        clip_poses_mapped(&file.rig, &edits, animation, &times, map.as_ref()).map_err(posing)?;
    Ok(posed(
        times.into_iter().map(Some).zip(poses).collect(),
        None,
        warnings,
    ))
}
