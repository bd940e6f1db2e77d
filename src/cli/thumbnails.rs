//! `rigpose thumbnails`: render every model found under some folders, in parallel, at rest or
//! in the pose the pose options give (applied to each model, `@bone` names through each one's
//! humanoid map, `--humanoid MAP.toml` over it).
//!
//! Files render on a local rayon pool of `--jobs` threads; a file that fails (it does not load,
//! or cannot be rendered or written) is reported on one line and the batch goes on; the summary
//! counts what was made, what failed and what was skipped, and only the exit code (2) says
//! that something failed. Output names are the models' file stems, made unique in
//! the (sorted, hence deterministic) order the files were found.

use std::collections::HashSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args as ClapArgs;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::edits::{read_map_file, MapFile, PoseArgs};
use super::render::{write_png, RenderArgs};
use super::{warn, CliError};
use rigpose::PoseEdits;
use rigpose::{load_with, LoadOptions};
use rigpose::{render, ErrorChain, RenderOptions};

/// Arguments of `rigpose thumbnails`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Models, or folders searched recursively for .gltf and .glb files.
    #[arg(required = true, value_name = "DIR_OR_FILE")]
    pub inputs: Vec<PathBuf>,
    /// Output folder (created if missing); each model becomes OUTDIR/<file stem>.png.
    #[arg(short, long, value_name = "OUTDIR")]
    pub output: PathBuf,
    #[command(flatten)]
    pub edits: PoseArgs,
    #[command(flatten)]
    pub render: RenderArgs,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
    /// Files rendered at once, at least 1 [default: the number of CPUs].
    #[arg(short, long, value_name = "N", value_parser = super::args::at_least_one)]
    pub jobs: Option<usize>,
    /// Print nothing but the failures.
    #[arg(short, long)]
    pub quiet: bool,
}

/// What became of one model.
struct Made {
    /// Warnings to print for it, in order.
    warnings: Vec<String>,
    /// Why it failed, if it did.
    error: Option<String>,
}

/// Runs `rigpose thumbnails`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let options = args.render.to_options(RenderOptions::THUMBNAIL_SIZE)?;
    let load_options = args.load.options();
    // The pose and the map file are read once and applied to every model.
    let posing = Posing {
        args: &args.edits,
        edits: args.edits.edits()?,
        map: args.edits.map_file().map(read_map_file).transpose()?,
        targets: args.render.targets,
    };
    let jobs = match args.jobs {
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let Found { files, skipped } = find_models(&args.inputs)?;
    for s in &skipped {
        warn(&format!("{}: not a regular file; skipped", s.display()));
    }
    if files.is_empty() {
        return Err("no .gltf or .glb files found".into());
    }
    std::fs::create_dir_all(&args.output)
        .map_err(|e| format!("{}: cannot create the folder: {e}", args.output.display()))?;
    let outputs: Vec<PathBuf> = output_names(&files)
        .into_iter()
        .map(|n| args.output.join(n))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} threads: {e}"))?;
    let bar = if !args.quiet && std::io::stderr().is_terminal() {
        let bar =
            ProgressBar::with_draw_target(Some(files.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {wide_msg}")
        {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let start = Instant::now();
    let results: Vec<Made> = pool.install(|| {
        files
            .par_iter()
            .zip(&outputs)
            .map(|(model, out)| {
                let made = thumbnail(model, out, &options, &load_options, &posing);
                bar.inc(1);
                made
            })
            .collect()
    });
    bar.finish_and_clear();
    // Printed in file order, whatever order the threads finished in.
    let mut failed = 0;
    for made in &results {
        for w in &made.warnings {
            warn(w);
        }
        if let Some(e) = &made.error {
            eprintln!("rigpose: error: {e}");
            failed += 1;
        }
    }
    if !args.quiet || failed > 0 {
        eprintln!(
            "thumbnails: made {}, failed {failed}, skipped {} ({} files found, {:.2} s)",
            files.len() - failed,
            skipped.len(),
            files.len() + skipped.len(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::EXIT_ERROR)
    })
}

/// The pose every model takes (the rest pose unless edits are given).
struct Posing<'a> {
    args: &'a PoseArgs,
    edits: PoseEdits,
    map: Option<MapFile>,
    /// Mark the IK targets (`--targets`).
    targets: bool,
}

/// Renders one model's pose to `out`; the messages name the model. A failure writes no PNG
/// (outputs are written whole, after the render succeeded).
fn thumbnail(
    model: &Path,
    out: &Path,
    options: &RenderOptions,
    load_options: &LoadOptions,
    posing: &Posing,
) -> Made {
    let mut warnings = Vec::new();
    let result = (|| -> Result<(), CliError> {
        let file = load_with(model, load_options)?;
        warnings.extend(file.warnings.iter().cloned());
        let (pose, ik) = posing.args.pose_collecting(
            posing.edits.clone(),
            &file,
            posing.map.as_ref(),
            &mut warnings,
        )?;
        let marked;
        let options = match (&ik, posing.targets) {
            (Some(ik), true) => {
                marked = RenderOptions {
                    markers: ik.markers(),
                    ..options.clone()
                };
                &marked
            }
            _ => options,
        };
        let rendered = render(&file.rig, &pose, options)
            .map_err(|e| format!("{}: {}", model.display(), ErrorChain(&e)))?;
        warnings.extend(
            rendered
                .warnings
                .iter()
                .map(|w| format!("{}: {w}", model.display())),
        );
        write_png(&rendered.pixmap, out)
    })();
    Made {
        warnings,
        error: result
            .err()
            .map(|e| format!("{}: {}", model.display(), ErrorChain(&*e.error)))
            .map(|line| dedupe_prefix(&line, model)),
    }
}

/// `line` without a doubled model name at its start (`m.glb: m.glb: ...`, `m.glb: posing
/// m.glb: ...` from an error that already names it).
fn dedupe_prefix(line: &str, model: &Path) -> String {
    let prefix = format!("{}: ", model.display());
    match line.strip_prefix(&prefix) {
        Some(rest)
            if rest.starts_with(&prefix) || rest.starts_with(&format!("posing {prefix}")) =>
        {
            rest.to_string()
        }
        _ => line.to_string(),
    }
}

fn is_model(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// What the inputs hold.
struct Found {
    /// The models to render, each once.
    files: Vec<PathBuf>,
    /// Entries with a model's extension that are not regular files (FIFOs, devices, broken
    /// links).
    skipped: Vec<PathBuf>,
}

/// The files named, and the models under the folders named (recursively, sorted), each once.
fn find_models(inputs: &[PathBuf]) -> Result<Found, CliError> {
    let mut found = Found {
        files: Vec::new(),
        skipped: Vec::new(),
    };
    for input in inputs {
        let meta = std::fs::metadata(input).map_err(|e| format!("{}: {e}", input.display()))?;
        if meta.is_dir() {
            let mut here = Found {
                files: Vec::new(),
                skipped: Vec::new(),
            };
            walk(input, &mut here).map_err(|e| format!("{}: cannot list: {e}", input.display()))?;
            here.files.sort();
            here.skipped.sort();
            found.files.extend(here.files);
            found.skipped.extend(here.skipped);
        } else if meta.is_file() {
            found.files.push(input.clone());
        } else {
            found.skipped.push(input.clone());
        }
    }
    let mut seen = HashSet::new();
    found.files.retain(|f| seen.insert(f.clone()));
    Ok(found)
}

/// Collects the models under `dir`; symbolic links to folders are not followed (no cycles).
fn walk(dir: &Path, out: &mut Found) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        let kind = entry.file_type()?;
        if kind.is_dir() {
            walk(&path, out)?;
        } else if is_model(&path) {
            // A link counts as what it points to; anything else that is not a file is skipped.
            if kind.is_file() || path.is_file() {
                out.files.push(path);
            } else {
                out.skipped.push(path);
            }
        }
    }
    Ok(())
}

/// `<stem>.png` for each file; a stem seen before gets the first free `<stem>-N.png` (N ≥ 2).
fn output_names(files: &[PathBuf]) -> Vec<String> {
    let stem = |f: &PathBuf| {
        f.file_stem()
            .map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned())
    };
    let plain: HashSet<String> = files.iter().map(stem).collect();
    let mut used = HashSet::new();
    files
        .iter()
        .map(|f| {
            let s = stem(f);
            let name = if used.contains(&s) {
                (2..)
                    .map(|n| format!("{s}-{n}"))
                    .find(|c| !used.contains(c) && !plain.contains(c))
                    .expect("an unused name")
            } else {
                s
            };
            used.insert(name.clone());
            format!("{name}.png")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicate_stems_get_numbered_names_that_no_other_file_takes() {
        let files: Vec<PathBuf> = [
            "a/hero.glb",
            "b/hero.gltf",
            "c/hero-2.glb",
            "d/hero.glb",
            "e/other.glb",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        assert_eq!(
            output_names(&files),
            [
                "hero.png",
                "hero-3.png",
                "hero-2.png",
                "hero-4.png",
                "other.png"
            ]
        );
    }
}
