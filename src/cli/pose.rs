//! `rigpose pose`: apply a pose and write the posed glTF.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::edits::PoseArgs;
use super::render::{check_png_path, ik_markers, write_png, RenderArgs};
use super::{warn, CliError};
use rigpose::{load, write_posed, WriteOptions};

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
    /// Write the IK report (JSON) to this file.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Print the IK report (JSON) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Exit with code 3 when IK does not reach every target.
    #[arg(long)]
    pub strict: bool,
    /// Also render a PNG preview of the pose (same options as `rigpose render`).
    #[arg(long, value_name = "OUT.png")]
    pub preview: Option<PathBuf>,
    #[command(flatten)]
    pub render: RenderArgs,
}

/// Exit code when `--strict` and a target was not reached.
const EXIT_UNREACHED: u8 = 3;

/// Runs `rigpose pose`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    if let Some(p) = &args.preview {
        check_png_path(p)?;
    }
    let render_options = args
        .preview
        .as_ref()
        .map(|_| args.render.to_options((512, 512)))
        .transpose()?;
    let file = load(&args.model)?;
    if file.rig.skins.is_empty() {
        return Err(format!(
            "{}: skins: the model has no skin; rigpose poses skinned characters",
            args.model.display()
        )
        .into());
    }
    for w in &file.warnings {
        warn(w);
    }
    let (pose, ik) = args.edits.pose(&file)?;
    if (args.report.is_some() || args.json) && ik.is_none() {
        return Err(
            "--report and --json describe an IK solve: give --target or an \"ik\" section".into(),
        );
    }
    let options = WriteOptions {
        bake: args.bake,
        force: args.force,
    };
    // Render before writing anything, so a failed preview leaves no output behind.
    let preview = match (&args.preview, render_options) {
        (Some(path), Some(mut render_options)) => {
            if args.render.targets {
                render_options.markers = ik.as_ref().map(ik_markers).unwrap_or_default();
            }
            let rendered = rigpose::render(&file.rig, &pose, &render_options)
                .map_err(|e| format!("{}: {e}", args.model.display()))?;
            for w in &rendered.warnings {
                warn(&format!("{}: {w}", args.model.display()));
            }
            Some((path, rendered.pixmap))
        }
        _ => None,
    };
    let summary = write_posed(&file, &pose, &args.output, options)?;
    if let Some((path, pixmap)) = &preview {
        write_png(pixmap, path)?;
        if !args.quiet {
            eprintln!("wrote {}", path.display());
        }
    }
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
    let Some(outcome) = ik else {
        return Ok(ExitCode::SUCCESS);
    };
    let report = rigpose::ik_report(&file.rig, &outcome, &pose);
    let text = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &args.report {
        rigpose::write_atomically(path, format!("{text}\n").as_bytes())
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    }
    if args.json {
        outln!("{text}");
    }
    let r = &outcome.report;
    if !r.converged {
        let worst = report
            .targets
            .iter()
            .max_by(|a, b| a.error.total_cmp(&b.error));
        let detail = worst.map_or(String::new(), |t| {
            format!(
                "; worst {} off by {:.3e} (tolerance {:.3e})",
                t.joint, t.error, report.tolerance
            )
        });
        warn(&format!(
            "IK did not converge after {} iterations: {}{detail}",
            r.iterations,
            r.stop_reason.describe()
        ));
        if args.strict {
            return Ok(ExitCode::from(EXIT_UNREACHED));
        }
    } else if !args.quiet {
        eprintln!(
            "IK ({}) reached {} target(s) in {} iterations, {:.0} µs",
            report.solver,
            report.targets.len(),
            r.iterations,
            r.time_us
        );
    }
    Ok(ExitCode::SUCCESS)
}
