//! `rigpose diff`: compare two PNGs perceptually (pixelmatch's measure).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::CliError;
use rigpose::diff::{diff, DiffOptions, Tolerance};
use rigpose::image_io::Rgba;

/// Arguments of `rigpose diff`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The expected (golden) image.
    pub expected: PathBuf,
    /// The actual image.
    pub actual: PathBuf,
    /// Write the diff image here (differences red, anti-aliasing yellow, the rest faded grey).
    #[arg(short, long, value_name = "DIFF.png")]
    pub output: Option<PathBuf>,
    /// Per-pixel colour threshold in [0, 1]; smaller is stricter.
    #[arg(long, default_value_t = 0.1)]
    pub threshold: f64,
    /// Count anti-aliased pixels as differences.
    #[arg(long)]
    pub include_aa: bool,
    /// Most differing pixels that still match.
    #[arg(long, default_value_t = 0)]
    pub max_diff_pixels: u64,
    /// Most differing pixels that still match, in percent of the image.
    #[arg(long)]
    pub max_diff_percent: Option<f64>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `rigpose diff`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    if !(0.0..=1.0).contains(&args.threshold) {
        return Err(format!("--threshold {}: must be between 0 and 1", args.threshold).into());
    }
    let (a, b) = rayon::join(|| Rgba::read(&args.expected), || Rgba::read(&args.actual));
    let (a, b) = (a?, b?);
    if (a.width, a.height) != (b.width, b.height) {
        let message = format!(
            "images differ in size: {} is {}x{}, {} is {}x{}",
            args.expected.display(),
            a.width,
            a.height,
            args.actual.display(),
            b.width,
            b.height
        );
        if args.json {
            outln!(
                "{}",
                serde_json::json!({ "match": false, "reason": message })
            );
        } else {
            outln!("{message}");
        }
        return Ok(ExitCode::from(1));
    }
    let tolerance = Tolerance {
        options: DiffOptions {
            threshold: args.threshold,
            include_aa: args.include_aa,
        },
        max_diff_pixels: args.max_diff_pixels,
        max_diff_percent: args.max_diff_percent,
    };
    let mut out = args.output.as_ref().map(|_| vec![0u8; a.pixels.len()]);
    let stats = diff(&a.view(), &b.view(), &tolerance.options, out.as_deref_mut());
    let matched = tolerance.accepts(&stats);
    if let (Some(path), Some(pixels)) = (&args.output, out) {
        Rgba {
            width: a.width,
            height: a.height,
            pixels,
        }
        .write_png(path)?;
    }
    if args.json {
        let mut v = serde_json::to_value(stats)?;
        v["match"] = matched.into();
        outln!("{v}");
    } else {
        outln!(
            "{}: {} of {} pixels differ ({:.4}%), {} anti-aliased, max delta {:.4}",
            if matched { "match" } else { "differ" },
            stats.diff_pixels,
            stats.width as u64 * stats.height as u64,
            stats.diff_percent,
            stats.aa_pixels,
            stats.max_delta
        );
    }
    Ok(ExitCode::from(if matched { 0 } else { 1 }))
}
