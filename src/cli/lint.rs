//! `rigpose lint`: the rig problems no validator names (weights, joint scales, bind pose,
//! joint names and hierarchy, units, humanoid bones, symmetry), one line each or as JSON; exit
//! 1 when any is an error.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::edits::read_map_file;
use super::{warn, CliError};
use rigpose::{lint, load_with, ErrorChain, LintOptions, Severity};

/// Arguments of `rigpose lint`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    /// Print the findings as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Humanoid map file (TOML, `bone = "joint name"`) over the map detected from skin 0:
    /// the rig is linted as a humanoid with it (`--map` is the same option).
    #[arg(long = "humanoid", visible_alias = "map", value_name = "MAP.toml")]
    pub humanoid: Option<PathBuf>,
    /// The most influences per vertex the target engine takes (1 to 64): vertices with more
    /// are errors. Without it, influences beyond four are a warning.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub max_influences: Option<u32>,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
}

/// The JSON `rigpose lint --json` prints.
#[derive(serde::Serialize)]
struct Json<'a> {
    model: String,
    findings: &'a [rigpose::Finding],
    errors: usize,
    warnings: usize,
    info: usize,
}

/// Runs `rigpose lint`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let file = load_with(&args.model, &args.load.options())?;
    for w in &file.warnings {
        warn(w);
    }
    let map_file = args.humanoid.as_deref().map(read_map_file).transpose()?;
    let options = LintOptions {
        max_influences: args.max_influences.map(|n| n as usize),
        map_file: map_file.map(|m| (m.path, m.entries)),
    };
    let report = lint(&file, &options)
        .map_err(|e| format!("{}: {}", args.model.display(), ErrorChain(&e)))?;
    for w in &report.warnings {
        warn(w);
    }
    if args.json {
        let json = Json {
            model: args.model.display().to_string(),
            findings: &report.findings,
            errors: report.count(Severity::Error),
            warnings: report.count(Severity::Warning),
            info: report.count(Severity::Info),
        };
        outln!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        for f in &report.findings {
            outln!("{f}");
        }
        outln!("{}: {}", args.model.display(), report.summary());
    }
    Ok(ExitCode::from(u8::from(report.has_errors())))
}
