//! An image case: render the case's pose (or each frame of its clip), compare it with its
//! golden PNG (each frame with its own, or all frames as one contact sheet), bless or leave
//! evidence.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use super::manifest::{frame_golden, ignore_rects, mask_path, Case, CaseProblem, Manifest};
use super::names::file_stem;
use super::poses::{case_poses, load_model};
use super::result::{CaseError, CaseResult, CaseStatus, CaseTolerance};
use super::settings::{marks_targets, settings};
use crate::error_chain::ErrorChain;
use crate::frames::{frame_label, frame_window, in_order};
use crate::gltf_io::GltfFile;
use crate::image::diff::Tolerance;
use crate::image::golden::{self, Evidence, Outcome};
use crate::image::io::Rgba;
use crate::image::mask::Mask;
use crate::image::sheet::{ContactSheet, SheetLayout};
use crate::model::pose::Pose;
use crate::posing::IkOutcome;
use crate::render::{render, RenderOptions};

/// Everything an image case needs before it renders.
struct Prepared {
    options: RenderOptions,
    tolerance: Tolerance,
    mask: Option<Mask>,
    file: GltfFile,
    poses: Vec<(Option<f32>, Pose)>,
    /// Warnings about the pose (the humanoid map), for every result of the case.
    warnings: Vec<String>,
}

fn prepare(manifest: &Manifest, case: &Case) -> Result<Prepared, CaseError> {
    // Each frame is framed on its own (no `framing`): a frame's image depends on its pose
    // alone, so a changed keyframe fails the frames it changes and no others.
    let (mut options, tolerance) =
        settings(&manifest.defaults, &case.settings).map_err(CaseError::Settings)?;
    let mask = case_mask(manifest, case, options.width, options.height)?;
    let file = load_model(manifest, case)?;
    let posed = case_poses(manifest, case, &file)?;
    // `targets` goes with a single pose (the manifest refuses it with frames), as `render`'s.
    if marks_targets(&manifest.defaults, &case.settings) {
        options.markers = posed
            .ik
            .as_ref()
            .map(IkOutcome::markers)
            .unwrap_or_default();
    }
    Ok(Prepared {
        options,
        tolerance,
        mask,
        file,
        poses: posed.poses,
        warnings: posed.warnings,
    })
}

/// Runs an image case: one result, or one a frame for a case that takes frames of a clip
/// without `sheet`.
pub(super) fn run_image_case(
    manifest: &Manifest,
    case: &Case,
    out: &Path,
    bless: bool,
) -> Vec<CaseResult> {
    let start = Instant::now();
    let golden = manifest.dir.join(&case.golden);
    let p = match prepare(manifest, case) {
        Ok(p) => p,
        Err(e) => {
            let mut r = CaseResult::new(&case.name, case.name.clone(), None, golden);
            r.message = ErrorChain(&e).to_string();
            r.time_ms = start.elapsed().as_secs_f64() * 1e3;
            return vec![r];
        }
    };
    let safe = file_stem(&case.name);
    if case.is_sheet() {
        let mut r = CaseResult::new(&case.name, case.name.clone(), None, golden.clone());
        r.tolerance = Some(CaseTolerance::image(&p.tolerance));
        r.warnings.clone_from(&p.warnings);
        let evidence = evidence(out, &safe, &mut r);
        if let Err(e) = compare_sheet(case, &p, &golden, &evidence, bless, &mut r) {
            r.status = CaseStatus::Error;
            r.message = ErrorChain(&e).to_string();
        }
        r.time_ms = start.elapsed().as_secs_f64() * 1e3;
        return vec![r];
    }
    let shared_ms = start.elapsed().as_secs_f64() * 1e3 / p.poses.len() as f64;
    p.poses
        .par_iter()
        .map(|(time, pose)| {
            let start = Instant::now();
            let (name, golden, stem) = match time {
                None => (case.name.clone(), golden.clone(), safe.clone()),
                Some(t) => (
                    format!("{}@{}", case.name, frame_label(*t)),
                    frame_golden(&golden, *t),
                    format!("{safe}@{}", frame_label(*t)),
                ),
            };
            let mut r = CaseResult::new(&case.name, name, *time, golden.clone());
            r.tolerance = Some(CaseTolerance::image(&p.tolerance));
            r.warnings.clone_from(&p.warnings);
            let evidence = evidence(out, &stem, &mut r);
            let compared = render_pose(&p, pose, &mut r.warnings).and_then(|actual| {
                let mask = p.mask.as_ref();
                compare_golden(
                    &actual,
                    &golden,
                    &p.tolerance,
                    mask,
                    bless,
                    &evidence,
                    &mut r,
                )
            });
            if let Err(e) = compared {
                r.status = CaseStatus::Error;
                r.message = ErrorChain(&e).to_string();
            }
            r.time_ms = shared_ms + start.elapsed().as_secs_f64() * 1e3;
            r
        })
        .collect()
}

/// Where a failing result named `stem` leaves its render and diff image under `out`, noted in
/// `r`.
fn evidence(out: &Path, stem: &str, r: &mut CaseResult) -> Evidence {
    let evidence = Evidence {
        actual: out.join(format!("{stem}.actual.png")),
        diff: out.join(format!("{stem}.diff.png")),
    };
    r.evidence_paths = vec![evidence.actual.clone(), evidence.diff.clone()];
    evidence
}

/// Renders one pose of a prepared case.
fn render_pose(p: &Prepared, pose: &Pose, warnings: &mut Vec<String>) -> Result<Rgba, CaseError> {
    let rendered = render(&p.file.rig, pose, &p.options).map_err(|source| CaseError::Render {
        model: p.file.path.clone(),
        source,
    })?;
    warnings.extend(
        rendered
            .warnings
            .iter()
            .map(|w| format!("{}: {w}", p.file.path.display())),
    );
    Ok(Rgba::from_pixmap(&rendered.pixmap))
}

/// Renders every frame, lays them out in a contact sheet and compares it with the golden. The
/// sheet's size is checked before anything is rendered, and each frame is drawn into it as it
/// is rendered (a bounded window of frames at a time).
fn compare_sheet(
    case: &Case,
    p: &Prepared,
    golden: &Path,
    evidence: &Evidence,
    bless: bool,
    result: &mut CaseResult,
) -> Result<(), CaseError> {
    let layout = SheetLayout::for_frames(p.poses.len(), case.columns);
    let bg = p.options.background.to_color_u8();
    let mut sheet = ContactSheet::new(
        layout,
        p.options.width,
        p.options.height,
        [bg.red(), bg.green(), bg.blue(), bg.alpha()],
    )
    .map_err(|_| CaseError::Sheet {
        frames: p.poses.len(),
        columns: layout.columns,
    })?;
    in_order(
        p.poses.len(),
        frame_window(),
        |k| {
            let mut warnings = Vec::new();
            render_pose(p, &p.poses[k].1, &mut warnings).map(|frame| (frame, warnings))
        },
        |k, (frame, warnings)| {
            // Every frame is of the options' size, and the grid holds them all.
            let _ = sheet.place(k, &frame);
            for w in warnings {
                if !result.warnings.contains(&w) {
                    result.warnings.push(w);
                }
            }
            Ok(())
        },
    )?;
    let sheet = sheet.into_image();
    let tiled = p
        .mask
        .as_ref()
        .map(|m| m.tiled(layout.columns, layout.rows));
    let mask = tiled.as_ref();
    compare_golden(&sheet, golden, &p.tolerance, mask, bless, evidence, result)
}

fn compare_golden(
    actual: &Rgba,
    golden: &Path,
    tolerance: &Tolerance,
    mask: Option<&Mask>,
    bless: bool,
    evidence: &Evidence,
    result: &mut CaseResult,
) -> Result<(), CaseError> {
    let outcome =
        golden::compare(actual, golden, tolerance, mask, bless, evidence).map_err(|source| {
            CaseError::Golden {
                golden: golden.to_path_buf(),
                source,
            }
        })?;
    let evidence = evidence.clone();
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
            result.actual = Some(evidence.actual.clone());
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
            result.actual = Some(evidence.actual.clone());
            (
                CaseStatus::Fail,
                format!("size differs: golden {gw}x{gh}, render {aw}x{ah}"),
            )
        }
        Outcome::Differs(stats) => {
            result.stats = Some(stats);
            result.actual = Some(evidence.actual.clone());
            result.diff = Some(evidence.diff.clone());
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
