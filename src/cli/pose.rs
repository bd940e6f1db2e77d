//! `rigpose pose`: apply a pose and write the posed glTF.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::edits::PoseArgs;
use super::{warn, CliError};
use rigpose::gltf_io::{load, write_posed, WriteOptions};

/// Arguments of `rigpose pose`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    #[command(flatten)]
    pub edits: PoseArgs,
    /// Output file; .glb or .gltf decides the container.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Write the skinned result as static meshes (the skin detached from those nodes).
    #[arg(long)]
    pub bake: bool,
    /// Allow overwriting the input.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `rigpose pose`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let file = load(&args.model)?;
    if file.rig.skins.is_empty() {
        return Err(format!("{}: skins: the model has no skin; rigpose poses skinned characters", args.model.display()).into());
    }
    for w in &file.warnings {
        warn(w);
    }
    let pose = args.edits.pose(&file)?;
    let options = WriteOptions {
        bake: args.bake,
        force: args.force,
    };
    let summary = write_posed(&file, &pose, &args.output, options)?;
    if !args.quiet {
        let baked = if args.bake {
            format!(", {} mesh instance(s) baked", summary.baked_instances)
        } else {
            String::new()
        };
        eprintln!(
            "wrote {} ({} node(s) moved{baked})",
            args.output.display(),
            summary.moved_nodes
        );
        for c in &summary.copied_resources {
            eprintln!("copied {} beside the output", c.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
