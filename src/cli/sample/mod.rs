//! `rigpose sample`: write the project's generated sample rig.

mod humanoid;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::CliError;
use rigpose::{kind_for_path, load_bytes, posed_bytes, write_atomically, ContainerKind, Pose};

/// Arguments of `rigpose sample`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Output file: .glb, or .gltf (the binary data embedded as a data URI).
    #[arg(
        short,
        long,
        value_name = "OUT",
        default_value = "samples/humanoid.glb"
    )]
    pub output: PathBuf,
}

/// Runs `rigpose sample`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let glb = humanoid::humanoid_glb();
    let bytes = match kind_for_path(&args.output) {
        Some(ContainerKind::Glb) => glb,
        Some(ContainerKind::Json) => {
            let file = load_bytes(&args.output, glb)?;
            posed_bytes(
                &file,
                &Pose::rest(&file.rig.skeleton),
                ContainerKind::Json,
                false,
            )?
            .0
        }
        None => {
            return Err(format!(
                "{}: the output must end in .glb or .gltf",
                args.output.display()
            )
            .into())
        }
    };
    write_atomically(&args.output, &bytes)
        .map_err(|e| format!("{}: cannot write: {e}", args.output.display()))?;
    eprintln!("wrote {} ({} bytes)", args.output.display(), bytes.len());
    Ok(ExitCode::SUCCESS)
}
