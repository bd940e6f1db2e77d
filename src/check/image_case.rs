//! An image case: render the case's pose, compare it with its golden PNG, bless or leave
//! evidence.

use std::path::Path;
use std::time::Instant;

use super::manifest::{ignore_rects, mask_path, Case, CaseProblem, Manifest};
use super::result::{CaseError, CaseResult, CaseStatus};
use super::settings::settings;
use crate::error_chain::ErrorChain;
use crate::image::golden::{self, Evidence, Outcome};
use crate::image::io::Rgba;
use crate::image::mask::Mask;
use crate::model::pose::Pose;
use crate::pose_file::parse_pose;
use crate::posing::PoseEdits;
use crate::render::{render, RenderOptions};

/// Runs one case: render, compare, and write ACTUAL/DIFF under `out` on failure; with `bless`
/// write the golden when it is missing or differs. Never fails: a case that cannot run is an
/// error case.
pub fn run_case(manifest: &Manifest, case: &Case, out: &Path, bless: bool) -> CaseResult {
    let start = Instant::now();
    let golden = manifest.dir.join(&case.golden);
    let mut result = CaseResult {
        name: case.name.clone(),
        status: CaseStatus::Error,
        message: String::new(),
        stats: None,
        golden: golden.clone(),
        actual: None,
        diff: None,
        warnings: Vec::new(),
        time_ms: 0.0,
    };
    if let Err(e) = compare_case(manifest, case, &golden, out, bless, &mut result) {
        result.status = CaseStatus::Error;
        result.message = ErrorChain(&e).to_string();
    }
    result.time_ms = start.elapsed().as_secs_f64() * 1e3;
    result
}

fn compare_case(
    manifest: &Manifest,
    case: &Case,
    golden: &Path,
    out: &Path,
    bless: bool,
    result: &mut CaseResult,
) -> Result<(), CaseError> {
    let (options, tolerance) =
        settings(&manifest.defaults, &case.settings).map_err(CaseError::Settings)?;
    let actual = render_case(manifest, case, &options, &mut result.warnings)?;
    let safe = sanitize(&case.name);
    let evidence = Evidence {
        actual: out.join(format!("{safe}.actual.png")),
        diff: out.join(format!("{safe}.diff.png")),
    };
    let mask = case_mask(manifest, case, options.width, options.height)?;
    let outcome = golden::compare(&actual, golden, &tolerance, mask.as_ref(), bless, &evidence)
        .map_err(|source| CaseError::Golden {
            golden: golden.to_path_buf(),
            source,
        })?;
    let (status, message) = match outcome {
        Outcome::Pass(stats) => {
            result.stats = Some(stats);
            (
                CaseStatus::Pass,
                format!(
                    "{} pixels differ ({:.3}%)",
                    stats.diff_pixels, stats.diff_percent
                ),
            )
        }
        Outcome::Blessed(why) => (
            CaseStatus::Blessed,
            format!("golden written ({})", why.describe()),
        ),
        Outcome::Missing => {
            result.actual = Some(evidence.actual);
            (
                CaseStatus::Missing,
                format!(
                    "no golden at {}; run with --bless to create it",
                    golden.display()
                ),
            )
        }
        Outcome::OtherSize {
            golden: (gw, gh),
            actual: (aw, ah),
        } => {
            result.actual = Some(evidence.actual);
            (
                CaseStatus::Fail,
                format!("size differs: golden {gw}x{gh}, render {aw}x{ah}"),
            )
        }
        Outcome::Differs(stats) => {
            result.stats = Some(stats);
            result.actual = Some(evidence.actual);
            result.diff = Some(evidence.diff);
            (
                CaseStatus::Fail,
                format!(
                    "{} pixels differ ({:.3}%), {} anti-aliased; allowed {}{}",
                    stats.diff_pixels,
                    stats.diff_percent,
                    stats.aa_pixels,
                    tolerance.max_diff_pixels,
                    tolerance
                        .max_diff_percent
                        .map_or(String::new(), |p| format!(" or {p}%"))
                ),
            )
        }
    };
    result.status = status;
    result.message = message;
    Ok(())
}

/// The pixels a case leaves out (its `ignore` rectangles and its mask image), or `None`.
fn case_mask(
    manifest: &Manifest,
    case: &Case,
    width: u32,
    height: u32,
) -> Result<Option<Mask>, CaseError> {
    let rects = ignore_rects(case, width, height).map_err(CaseError::Keys)?;
    let file = mask_path(&manifest.dir, case).map_err(CaseError::Keys)?;
    if rects.is_empty() && file.is_none() {
        return Ok(None);
    }
    let mut mask = Mask::none(width, height);
    for (index, rect) in rects.into_iter().enumerate() {
        mask.ignore(rect)
            .map_err(|problem| CaseError::Keys(CaseProblem::IgnoreRect { index, problem }))?;
    }
    if let Some(file) = file {
        let image = Rgba::read(&file).map_err(|e| CaseError::Keys(CaseProblem::MaskRead(e)))?;
        mask.ignore_transparent(image.width, image.height, &image.pixels)
            .map_err(|problem| {
                CaseError::Keys(CaseProblem::MaskSize {
                    mask: file.clone(),
                    problem,
                })
            })?;
    }
    Ok(Some(mask))
}

/// A file-name-safe version of a case name.
fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn render_case(
    manifest: &Manifest,
    case: &Case,
    options: &RenderOptions,
    warnings: &mut Vec<String>,
) -> Result<Rgba, CaseError> {
    let model = manifest.dir.join(&case.model);
    let file = crate::gltf_io::load(&model).map_err(CaseError::Model)?;
    let pose = match &case.pose {
        None => Pose::rest(&file.rig.skeleton),
        Some(p) => {
            let path = manifest.dir.join(p);
            let name = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|source| CaseError::PoseRead {
                path: path.clone(),
                source,
            })?;
            let edits = PoseEdits::from(parse_pose(&name, &text).map_err(CaseError::PoseFile)?);
            edits
                .apply_with_ik(&file.rig)
                .map_err(|source| CaseError::Posing {
                    model: model.clone(),
                    source: Box::new(source),
                })?
                .0
        }
    };
    let rendered = render(&file.rig, &pose, options).map_err(|source| CaseError::Render {
        model: model.clone(),
        source,
    })?;
    warnings.extend(
        rendered
            .warnings
            .iter()
            .map(|w| format!("{}: {w}", model.display())),
    );
    Ok(Rgba::from_pixmap(&rendered.pixmap))
}
