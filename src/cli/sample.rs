//! `rigpose sample`: write the project's generated sample rig.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::CliError;

/// Arguments of `rigpose sample`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Output file (.glb).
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
    let bytes = rigpose::sample::humanoid_glb();
    rigpose::atomic::write_atomically(&args.output, &bytes)
        .map_err(|e| format!("{}: cannot write: {e}", args.output.display()))?;
    eprintln!("wrote {} ({} bytes)", args.output.display(), bytes.len());
    Ok(ExitCode::SUCCESS)
}
