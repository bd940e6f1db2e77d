//! What a case poses: its model, its pose file's edits, and the pose of each frame (one pose
//! when the case takes no frames of a clip). Shared by image and joint cases.

use crate::frames::{clip_poses, find_clip, FrameError};
use crate::gltf_io::GltfFile;
use crate::model::pose::Pose;
use crate::pose_file::parse_pose;
use crate::posing::PoseEdits;

use super::manifest::{Case, Manifest};
use super::result::CaseError;

/// The case's model, loaded with the default (folder-bound) rules.
pub(super) fn load_model(manifest: &Manifest, case: &Case) -> Result<GltfFile, CaseError> {
    crate::gltf_io::load(&manifest.dir.join(&case.model)).map_err(CaseError::Model)
}

/// The pose of each of the case's frames, with its time (`None` for a case of one pose).
pub(super) fn case_poses(
    manifest: &Manifest,
    case: &Case,
    file: &GltfFile,
) -> Result<Vec<(Option<f32>, Pose)>, CaseError> {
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
    let (Some(times), Some(animation)) = (case.frame_times(), &case.animation) else {
        let pose = if case.pose.is_none() {
            Pose::rest(&file.rig.skeleton)
        } else {
            edits.apply_with_ik(&file.rig).map_err(posing)?.0
        };
        return Ok(vec![(None, pose)]);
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
    let poses = clip_poses(&file.rig, &edits, animation, &times).map_err(posing)?;
    Ok(times.into_iter().map(Some).zip(poses).collect())
}
