//! Frames of a clip on the command line (`--frames N`, `--times T,T,…` with `--animation`),
//! shared by `render` and `snapshot`: the times resolved against the model's clip, and the pose
//! at each.

use clap::Args as ClapArgs;

use super::edits::PoseArgs;
use super::CliError;
use rigpose::{clip_poses_mapped, find_clip, ErrorChain, FrameTimes, GltfFile, NameOrIndex, Pose};

/// Which frames of `--animation` to take.
#[derive(Debug, Clone, ClapArgs)]
#[group(id = "frame_choice", multiple = false)]
pub struct FrameArgs {
    /// Take N frames of --animation (with `render`, also of a .bvh take or a --from
    /// retarget), evenly spaced from its start to its end (1 to 1000).
    #[arg(long, value_name = "N", requires = "animation", conflicts_with_all = ["times", "time"])]
    pub frames: Option<usize>,
    /// Take --animation (with `render`, also a .bvh take or a --from retarget) at these times
    /// in seconds (comma-separated, each finite and >= 0).
    #[arg(long, value_name = "T,T,…", value_delimiter = ',', requires = "animation",
          conflicts_with = "time", value_parser = super::args::finite)]
    pub times: Option<Vec<f32>>,
}

impl FrameArgs {
    /// The frames asked for, if any.
    pub fn spec(&self) -> Option<FrameTimes> {
        match (&self.frames, &self.times) {
            (Some(n), _) => Some(FrameTimes::Count(*n)),
            (None, Some(t)) => Some(FrameTimes::List(t.clone())),
            (None, None) => None,
        }
    }

    /// The option that asked for the frames, for messages.
    pub fn option(&self) -> &'static str {
        if self.frames.is_some() {
            "--frames"
        } else {
            "--times"
        }
    }
}

/// `--animation` without `--time` needs `--frames` or `--times` (the pose options' own
/// `--animation` requires `--time`; commands that take frames lift that and check here).
pub fn check_animation_needs_time(pose: &PoseArgs, frames: &FrameArgs) -> Result<(), CliError> {
    if pose.animation.is_some() && pose.time.is_none() && frames.spec().is_none() {
        return Err("--animation needs --time T (one pose), or --frames N or --times T,T,… (frames of the clip)".into());
    }
    Ok(())
}

/// The sampled times and the pose at each, for `file` (the clip named by `--animation`).
pub fn frame_poses(
    file: &GltfFile,
    pose: &PoseArgs,
    frames: &FrameArgs,
    spec: &FrameTimes,
) -> Result<(Vec<f32>, Vec<Pose>), CliError> {
    let model = file.path.display();
    let animation = NameOrIndex::parse(
        pose.animation
            .as_deref()
            .ok_or("--frames and --times need --animation")?,
    );
    let clip =
        find_clip(&file.rig, &animation).map_err(|e| format!("{model}: --animation: {e}"))?;
    let times = spec
        .resolve(file.rig.animations[clip].duration())
        .map_err(|e| format!("{}: {e}", frames.option()))?;
    let edits = pose.edits()?;
    // The same map as a single pose takes: `--humanoid MAP.toml` over the file's own.
    let map = pose.humanoid(file, pose.map_file())?;
    let poses = clip_poses_mapped(&file.rig, &edits, &animation, &times, map.as_ref())
        .map_err(|e| format!("posing {model}: {}", ErrorChain(&e)))?;
    if let (Some(map), true) = (&map, edits.uses_humanoid_map()) {
        super::warn_map_gaps(map, &file.path, "--humanoid");
    }
    Ok((times, poses))
}
