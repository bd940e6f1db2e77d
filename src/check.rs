//! Golden-image regression runs: a TOML manifest of cases (model, pose, view, golden,
//! tolerance), each rendered and compared with its golden; `bless` writes the goldens that are
//! missing or differ.
//!
//! ```toml
//! [defaults]
//! size = [256, 256]
//! view = "three-quarter"
//! threshold = 0.1
//! max_diff_pixels = 0
//!
//! [[case]]
//! name = "humanoid-wave"
//! model = "samples/humanoid.glb"
//! pose = "poses/wave.json"
//! golden = "golden/humanoid-wave.png"
//! view = "front"
//! max_diff_percent = 0.05
//! ```
//! Paths are relative to the manifest. Cases run in parallel; results come back in manifest
//! order and depend only on the inputs.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Deserialize;

use crate::diff::{diff, DiffOptions, DiffStats, Tolerance};
use crate::image_io::Rgba;
use crate::model::pose::Pose;
use crate::render::{render, CameraSpec, Projection, RenderOptions, View, DEFAULT_FOV_DEG};

/// Settings a case may give, and `[defaults]` may give for all.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSettings {
    /// Image size `[w, h]` (default 256×256).
    pub size: Option<[u32; 2]>,
    /// View name: front, back, left, right, top, three-quarter (default three-quarter).
    pub view: Option<String>,
    /// Orthographic projection.
    pub ortho: Option<bool>,
    /// Field of view in degrees.
    pub fov: Option<f32>,
    /// Supersampling factor.
    pub ssaa: Option<u32>,
    /// Colour threshold (default 0.1).
    pub threshold: Option<f64>,
    /// Most differing pixels (default 0).
    pub max_diff_pixels: Option<u64>,
    /// Most differing pixels in percent.
    pub max_diff_percent: Option<f64>,
    /// Count anti-aliased pixels.
    pub include_aa: Option<bool>,
    /// Draw the skeleton.
    pub skeleton: Option<bool>,
}

/// One case as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Unique name.
    pub name: String,
    /// Model path.
    pub model: PathBuf,
    /// Pose file path (default: the rest pose).
    pub pose: Option<PathBuf>,
    /// Golden PNG path.
    pub golden: PathBuf,
    /// Per-case settings over the defaults.
    #[serde(flatten)]
    pub settings: CaseSettings,
}

/// The manifest file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Settings for every case.
    #[serde(default)]
    pub defaults: CaseSettings,
    /// The cases.
    #[serde(rename = "case", default)]
    pub cases: Vec<Case>,
    /// The manifest's folder (paths are relative to it).
    #[serde(skip)]
    pub dir: PathBuf,
}

/// Reads and checks a manifest; errors name the line and column.
pub fn load_manifest(path: &Path) -> Result<Manifest, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut manifest: Manifest = toml::from_str(&text).map_err(|e| {
        let at = e
            .span()
            .map(|s| line_column(&text, s.start))
            .map_or(String::new(), |(l, c)| format!("line {l}, column {c}: "));
        format!("{}: {at}{}", path.display(), e.message())
    })?;
    manifest.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut seen = std::collections::HashSet::new();
    for (i, c) in manifest.cases.iter().enumerate() {
        if !seen.insert(c.name.as_str()) {
            return Err(format!(
                "{}: case[{i}]: the name {:?} is used twice",
                path.display(),
                c.name
            ));
        }
        if let Err(e) = settings(&manifest.defaults, &c.settings) {
            return Err(format!("{}: case {:?}: {e}", path.display(), c.name));
        }
    }
    if let Err(e) = settings(&manifest.defaults, &CaseSettings::default()) {
        return Err(format!("{}: defaults: {e}", path.display()));
    }
    Ok(manifest)
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Render options and tolerance from defaults overlaid by a case.
pub fn settings(
    defaults: &CaseSettings,
    case: &CaseSettings,
) -> Result<(RenderOptions, Tolerance), String> {
    let pick = |a: &Option<_>, b: &Option<_>| a.clone().or(b.clone());
    let [width, height] = case.size.or(defaults.size).unwrap_or([256, 256]);
    let view = match pick(&case.view, &defaults.view) {
        None => View::ThreeQuarter,
        Some(name) => View::from_name(&name).ok_or_else(|| {
            let names: Vec<&str> = View::ALL.iter().map(|v| v.name()).collect();
            format!("unknown view {name:?} ({})", names.join(", "))
        })?,
    };
    let projection = if case.ortho.or(defaults.ortho).unwrap_or(false) {
        Projection::Orthographic
    } else {
        Projection::Perspective {
            fov_deg: case.fov.or(defaults.fov).unwrap_or(DEFAULT_FOV_DEG),
        }
    };
    let mut options = RenderOptions {
        width,
        height,
        camera: CameraSpec::view(view, projection),
        ..Default::default()
    };
    if let Some(s) = case.ssaa.or(defaults.ssaa) {
        options.ssaa = s;
    }
    options.skeleton = case.skeleton.or(defaults.skeleton).unwrap_or(false);
    options.validate().map_err(|e| e.to_string())?;
    let threshold = case.threshold.or(defaults.threshold).unwrap_or(0.1);
    if !(0.0..=1.0).contains(&threshold) {
        return Err(format!("threshold {threshold} must be between 0 and 1"));
    }
    let tolerance = Tolerance {
        options: DiffOptions {
            threshold,
            include_aa: case.include_aa.or(defaults.include_aa).unwrap_or(false),
        },
        max_diff_pixels: case
            .max_diff_pixels
            .or(defaults.max_diff_pixels)
            .unwrap_or(0),
        max_diff_percent: case.max_diff_percent.or(defaults.max_diff_percent),
    };
    Ok((options, tolerance))
}

/// Which share of the cases to run (for splitting a suite across CI machines).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partition {
    /// Case `i` (in manifest order, after filtering) runs in part `i mod n`.
    Count {
        /// 1-based part.
        k: u32,
        /// Number of parts.
        n: u32,
    },
    /// A case runs in part `hash(name) mod n`: stable when cases are added or removed.
    Hash {
        /// 1-based part.
        k: u32,
        /// Number of parts.
        n: u32,
    },
}

impl std::str::FromStr for Partition {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("partition {s:?} must be hash:K/N or count:K/N with 1 <= K <= N");
        let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
        let (k, n) = rest.split_once('/').ok_or_else(bad)?;
        let (k, n): (u32, u32) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        match kind {
            "hash" => Ok(Partition::Hash { k, n }),
            "count" => Ok(Partition::Count { k, n }),
            _ => Err(bad()),
        }
    }
}

/// FNV-1a, a fixed hash so partitions agree across machines and versions.
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The cases to run: those whose name contains `filter`, then the partition's share.
pub fn select<'a>(
    cases: &'a [Case],
    filter: Option<&str>,
    partition: Option<Partition>,
) -> Vec<&'a Case> {
    cases
        .iter()
        .filter(|c| filter.is_none_or(|f| c.name.contains(f)))
        .enumerate()
        .filter(|(i, c)| match partition {
            None => true,
            Some(Partition::Count { k, n }) => (*i as u64 % n as u64) == (k - 1) as u64,
            Some(Partition::Hash { k, n }) => fnv1a(&c.name) % n as u64 == (k - 1) as u64,
        })
        .map(|(_, c)| c)
        .collect()
}

/// How a case ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within tolerance.
    Pass,
    /// Differs from the golden (or the sizes differ).
    Fail,
    /// No golden yet.
    Missing,
    /// The golden was written (it was missing or differed).
    Blessed,
    /// The case could not run (bad model or pose file).
    Error,
}

/// The result of one case.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Outcome.
    pub status: Status,
    /// A sentence about it.
    pub message: String,
    /// Comparison statistics, when a comparison ran.
    pub stats: Option<DiffStats>,
    /// The golden's path.
    pub golden: PathBuf,
    /// Where the render was written (failures only).
    pub actual: Option<PathBuf>,
    /// Where the diff image was written (failures only).
    pub diff: Option<PathBuf>,
    /// Wall time in milliseconds.
    pub time_ms: f64,
}

/// Runs one case: render, compare, and write ACTUAL/DIFF under `out` on failure; with `bless`
/// write the golden when it is missing or differs.
pub fn run_case(manifest: &Manifest, case: &Case, out: &Path, bless: bool) -> CaseResult {
    let start = Instant::now();
    let golden = manifest.dir.join(&case.golden);
    let mut result = CaseResult {
        name: case.name.clone(),
        status: Status::Error,
        message: String::new(),
        stats: None,
        golden: golden.clone(),
        actual: None,
        diff: None,
        time_ms: 0.0,
    };
    let outcome = (|| -> Result<(), String> {
        let (options, tolerance) = settings(&manifest.defaults, &case.settings)?;
        let actual = render_case(manifest, case, &options)?;
        let expected = match golden.exists() {
            true => Some(Rgba::read(&golden)?),
            false => None,
        };
        let safe = sanitize(&case.name);
        let (actual_path, diff_path) = (
            out.join(format!("{safe}.actual.png")),
            out.join(format!("{safe}.diff.png")),
        );
        let write_failure =
            |result: &mut CaseResult, diff_image: Option<Rgba>| -> Result<(), String> {
                std::fs::create_dir_all(out)
                    .map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
                actual.write_png(&actual_path)?;
                result.actual = Some(actual_path.clone());
                if let Some(d) = diff_image {
                    d.write_png(&diff_path)?;
                    result.diff = Some(diff_path.clone());
                }
                Ok(())
            };
        let Some(expected) = expected else {
            if bless {
                return bless_golden(&mut result, &actual, &golden, "was missing");
            }
            result.status = Status::Missing;
            result.message = format!(
                "no golden at {}; run with --bless to create it",
                golden.display()
            );
            return write_failure(&mut result, None);
        };
        if (expected.width, expected.height) != (actual.width, actual.height) {
            if bless {
                return bless_golden(&mut result, &actual, &golden, "had another size");
            }
            result.status = Status::Fail;
            result.message = format!(
                "size differs: golden {}x{}, render {}x{}",
                expected.width, expected.height, actual.width, actual.height
            );
            return write_failure(&mut result, None);
        }
        let mut pixels = vec![0u8; actual.pixels.len()];
        let stats = diff(
            &expected.view(),
            &actual.view(),
            &tolerance.options,
            Some(&mut pixels),
        );
        result.stats = Some(stats);
        if tolerance.accepts(&stats) {
            result.status = Status::Pass;
            result.message = format!(
                "{} pixels differ ({:.3}%)",
                stats.diff_pixels, stats.diff_percent
            );
            return Ok(());
        }
        if bless {
            return bless_golden(&mut result, &actual, &golden, "differed");
        }
        result.status = Status::Fail;
        result.message = format!(
            "{} pixels differ ({:.3}%), {} anti-aliased; allowed {}{}",
            stats.diff_pixels,
            stats.diff_percent,
            stats.aa_pixels,
            tolerance.max_diff_pixels,
            tolerance
                .max_diff_percent
                .map_or(String::new(), |p| format!(" or {p}%"))
        );
        write_failure(
            &mut result,
            Some(Rgba {
                width: actual.width,
                height: actual.height,
                pixels,
            }),
        )
    })();
    if let Err(e) = outcome {
        result.status = Status::Error;
        result.message = e;
    }
    result.time_ms = start.elapsed().as_secs_f64() * 1e3;
    result
}

fn bless_golden(
    result: &mut CaseResult,
    actual: &Rgba,
    golden: &Path,
    why: &str,
) -> Result<(), String> {
    if let Some(dir) = golden.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    }
    actual.write_png(golden)?;
    result.status = Status::Blessed;
    result.message = format!("golden written ({why})");
    Ok(())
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

fn render_case(manifest: &Manifest, case: &Case, options: &RenderOptions) -> Result<Rgba, String> {
    let model = manifest.dir.join(&case.model);
    let file = crate::gltf_io::load(&model).map_err(|e| e.to_string())?;
    let pose = match &case.pose {
        None => Pose::rest(&file.rig.skeleton),
        Some(p) => {
            let path = manifest.dir.join(p);
            let name = path.display().to_string();
            let text =
                std::fs::read_to_string(&path).map_err(|e| format!("{name}: cannot read: {e}"))?;
            let edits = crate::posing::PoseEdits::from(
                crate::pose_file::parse_pose(&name, &text).map_err(|e| e.to_string())?,
            );
            edits
                .apply_with_ik(&file.rig)
                .map_err(|e| crate::ErrorChain(&e).to_string())?
                .0
        }
    };
    let rendered =
        render(&file.rig, &pose, options).map_err(|e| format!("{}: {e}", model.display()))?;
    Ok(Rgba::from_pixmap(&rendered.pixmap))
}

/// A JUnit XML report of `results` (one test suite, one test case per case).
pub fn junit(results: &[CaseResult], total_seconds: f64) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
    let failures = results
        .iter()
        .filter(|r| matches!(r.status, Status::Fail | Status::Missing))
        .count();
    let errors = results.iter().filter(|r| r.status == Status::Error).count();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s += &format!(
        "<testsuites tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total_seconds:.3}\">\n  <testsuite name=\"rigpose check\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total_seconds:.3}\">\n",
        results.len(),
        results.len()
    );
    for r in results {
        s += &format!(
            "    <testcase classname=\"rigpose.check\" name=\"{}\" time=\"{:.3}\"",
            esc(&r.name),
            r.time_ms / 1e3
        );
        let detail = [r.actual.as_ref(), r.diff.as_ref()]
            .iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" ");
        match r.status {
            Status::Fail | Status::Missing => {
                s += &format!(
                    ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                    esc(&r.message),
                    esc(&detail)
                );
            }
            Status::Error => {
                s += &format!(
                    ">\n      <error message=\"{}\"/>\n    </testcase>\n",
                    esc(&r.message)
                )
            }
            _ => s += "/>\n",
        }
    }
    s += "  </testsuite>\n</testsuites>\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cases(n: usize) -> Vec<Case> {
        (0..n)
            .map(|i| Case {
                name: format!("case-{i}"),
                model: "m.glb".into(),
                pose: None,
                golden: format!("g{i}.png").into(),
                settings: CaseSettings::default(),
            })
            .collect()
    }

    #[test]
    fn partitions_cover_every_case_exactly_once() {
        let all = cases(37);
        for n in [1u32, 2, 3, 5] {
            for make in [
                |k, n| Partition::Hash { k, n },
                |k, n| Partition::Count { k, n },
            ] {
                let mut seen: Vec<&str> = (1..=n)
                    .flat_map(|k| select(&all, None, Some(make(k, n))))
                    .map(|c| c.name.as_str())
                    .collect();
                seen.sort();
                let mut expected: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                expected.sort();
                assert_eq!(seen, expected, "n = {n}");
            }
        }
        assert_eq!(
            select(&all, Some("case-3"), None).len(),
            8,
            "case-3 and case-30..36"
        );
        assert!("hash:0/2".parse::<Partition>().is_err());
        assert!("count:3/2".parse::<Partition>().is_err());
        assert_eq!(
            "hash:2/3".parse::<Partition>(),
            Ok(Partition::Hash { k: 2, n: 3 })
        );
    }

    #[test]
    fn junit_escapes_and_counts() {
        let r = CaseResult {
            name: "a<b".into(),
            status: Status::Fail,
            message: "3 pixels \"differ\"".into(),
            stats: None,
            golden: "g.png".into(),
            actual: Some("out/a.actual.png".into()),
            diff: None,
            time_ms: 12.0,
        };
        let x = junit(&[r], 0.5);
        assert!(x.contains("name=\"a&lt;b\""));
        assert!(x.contains("failures=\"1\""));
        assert!(x.contains("message=\"3 pixels &quot;differ&quot;\""));
    }
}
