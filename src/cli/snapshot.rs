//! `rigpose snapshot`: a joint golden (every joint's world position and rotation, and the posed
//! bounds) of one pose or of frames of a clip, as JSON, for `kind = "joints"` check cases.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::edits::PoseArgs;
use super::frames::{check_animation_needs_time, frame_poses, FrameArgs};
use super::{warn, CliError};
use rigpose::{load_with, snapshot_json, JointSnapshot, OutputSet, Pose};

/// Arguments of `rigpose snapshot`.
#[derive(Debug, ClapArgs)]
// The pose options' --animation requires --time; with --frames or --times it does not.
#[command(mut_arg("animation", |a| a.requires(clap::builder::Resettable::<clap::Id>::Reset)))]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    #[command(flatten)]
    pub edits: PoseArgs,
    #[command(flatten)]
    pub frames: FrameArgs,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
    /// Output snapshot (.json; by convention NAME.joints.json).
    #[arg(short, long, value_name = "NAME.joints.json")]
    pub output: PathBuf,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `rigpose snapshot`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    check_animation_needs_time(&args.edits, &args.frames)?;
    let is_json = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if !is_json {
        return Err(format!("{}: the output must be a .json file", args.output.display()).into());
    }
    let file = load_with(&args.model, &args.load.options())?;
    for w in &file.warnings {
        warn(w);
    }
    let poses: Vec<(Option<f32>, Pose)> = match args.frames.spec() {
        Some(spec) => {
            let (times, poses) = frame_poses(&file, &args.edits, &args.frames, &spec)?;
            times.into_iter().map(Some).zip(poses).collect()
        }
        None => vec![(args.edits.time, args.edits.pose(&file)?.0)],
    };
    let snapshot = JointSnapshot::of(&file.rig, &poses);
    let mut set = OutputSet::new();
    set.protect(&args.model);
    if let Some(pose) = &args.edits.pose {
        set.protect(pose);
    }
    set.stage(&args.output, snapshot_json(&snapshot).as_bytes())?;
    set.commit()?;
    if !args.quiet {
        let joints = snapshot.frames.first().map_or(0, |f| f.joints.len());
        eprintln!(
            "wrote {} ({joints} joints, {} frame(s), size {:.4})",
            args.output.display(),
            snapshot.frames.len(),
            snapshot.size
        );
    }
    Ok(ExitCode::SUCCESS)
}
