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
//! Paths are relative to the manifest; a golden must lie inside the manifest's folder (a
//! relative path without `..`), so blessing never writes elsewhere. Cases run in parallel;
//! results come back in manifest order and depend only on the inputs. A case that cannot run
//! (a model that does not load, a bad pose file) is an error case and the others still run.

use std::path::{Component, Path, PathBuf};
use std::time::Instant;

use serde::Deserialize;

use crate::error_chain::ErrorChain;
use crate::gltf_io::GltfError;
use crate::image::diff::{DiffOptions, DiffStats, Tolerance, ToleranceError};
use crate::image::golden::{self, Evidence, GoldenError, Outcome};
use crate::image::io::Rgba;
use crate::model::pose::Pose;
use crate::pose_file::{parse_pose, PoseFileError};
use crate::posing::{PoseEdits, PosingError};
use crate::render::{render, CameraSpec, Projection, RenderError, RenderOptions, View};

/// Settings a case may give, and `[defaults]` may give for all.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSettings {
    /// Image size `[w, h]`: exactly two numbers (default 256×256).
    pub size: Option<Vec<u32>>,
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

/// A manifest that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file cannot be read.
    #[error("{}: cannot read", path.display())]
    Read {
        /// The manifest.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML, or not a manifest's shape.
    #[error("{}: {}{message}", path.display(), at.map_or(String::new(), |(l, c)| format!("line {l}, column {c}: ")))]
    Syntax {
        /// The manifest.
        path: PathBuf,
        /// Line and column, when the parser knows them.
        at: Option<(usize, usize)>,
        /// What is wrong.
        message: String,
    },
    /// No `[[case]]`.
    #[error("{}: the manifest has no [[case]]", path.display())]
    NoCases {
        /// The manifest.
        path: PathBuf,
    },
    /// Two cases share a name.
    #[error("{}: case[{index}]: the name {name:?} is used twice", path.display())]
    DuplicateName {
        /// The manifest.
        path: PathBuf,
        /// The second case's position.
        index: usize,
        /// The name.
        name: String,
    },
    /// A golden outside the manifest's folder.
    #[error("{}: case {case:?}: golden {}: must be a relative path inside the manifest's folder (no leading / and no ..)", path.display(), golden.display())]
    GoldenOutside {
        /// The manifest.
        path: PathBuf,
        /// The case.
        case: String,
        /// The golden as written.
        golden: PathBuf,
    },
    /// Settings that cannot be used, in `[defaults]` (`case` is `None`) or a case.
    #[error("{}: {}", path.display(), case.as_ref().map_or("defaults".to_string(), |c| format!("case {c:?}")))]
    Settings {
        /// The manifest.
        path: PathBuf,
        /// The case, or `None` for `[defaults]`.
        case: Option<String>,
        /// What is wrong.
        #[source]
        problem: SettingsError,
    },
}

/// Render or comparison settings that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A size that is not two numbers.
    #[error("size must be [width, height]: two numbers, not {0}")]
    Size(usize),
    /// An unknown view name.
    #[error("unknown view {0:?} ({names})", names = View::ALL.map(View::name).join(", "))]
    View(String),
    /// A render option out of range.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A tolerance out of range.
    #[error(transparent)]
    Tolerance(#[from] ToleranceError),
}

/// Whether `golden` is a relative path that stays inside its base folder.
fn stays_inside(golden: &Path) -> bool {
    golden
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
        && golden
            .components()
            .any(|c| matches!(c, Component::Normal(_)))
}

/// Reads and checks a manifest; errors name the line and column, or the case and key.
pub fn load_manifest(path: &Path) -> Result<Manifest, ManifestError> {
    let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut manifest: Manifest = toml::from_str(&text).map_err(|e| ManifestError::Syntax {
        path: path.to_path_buf(),
        at: e.span().map(|s| line_column(&text, s.start)),
        message: e.message().to_string(),
    })?;
    manifest.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let bad_settings = |case: Option<&Case>, problem| ManifestError::Settings {
        path: path.to_path_buf(),
        case: case.map(|c| c.name.clone()),
        problem,
    };
    settings(&manifest.defaults, &CaseSettings::default()).map_err(|p| bad_settings(None, p))?;
    if manifest.cases.is_empty() {
        return Err(ManifestError::NoCases {
            path: path.to_path_buf(),
        });
    }
    let mut seen = std::collections::HashSet::new();
    for (i, c) in manifest.cases.iter().enumerate() {
        if !seen.insert(c.name.as_str()) {
            return Err(ManifestError::DuplicateName {
                path: path.to_path_buf(),
                index: i,
                name: c.name.clone(),
            });
        }
        if !stays_inside(&c.golden) {
            return Err(ManifestError::GoldenOutside {
                path: path.to_path_buf(),
                case: c.name.clone(),
                golden: c.golden.clone(),
            });
        }
        settings(&manifest.defaults, &c.settings).map_err(|p| bad_settings(Some(c), p))?;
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
pub(crate) fn settings(
    defaults: &CaseSettings,
    case: &CaseSettings,
) -> Result<(RenderOptions, Tolerance), SettingsError> {
    let pick = |a: &Option<_>, b: &Option<_>| a.clone().or(b.clone());
    let (width, height) = match case.size.as_ref().or(defaults.size.as_ref()) {
        None => (RenderOptions::THUMBNAIL_SIZE, RenderOptions::THUMBNAIL_SIZE),
        Some(size) => match size[..] {
            [w, h] => (w, h),
            _ => return Err(SettingsError::Size(size.len())),
        },
    };
    let view = match pick(&case.view, &defaults.view) {
        None => View::ThreeQuarter,
        Some(name) => View::from_name(&name).ok_or(SettingsError::View(name))?,
    };
    let projection = if case.ortho.or(defaults.ortho).unwrap_or(false) {
        Projection::Orthographic
    } else {
        Projection::Perspective {
            fov_deg: case
                .fov
                .or(defaults.fov)
                .unwrap_or(Projection::DEFAULT_FOV_DEG),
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
    options.validate()?;
    let threshold = case
        .threshold
        .or(defaults.threshold)
        .unwrap_or(DiffOptions::DEFAULT_THRESHOLD);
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
    tolerance.validate()?;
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

/// A partition that is not `hash:K/N` or `count:K/N` with 1 ≤ K ≤ N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("partition {0:?} must be hash:K/N or count:K/N with 1 <= K <= N")]
pub struct PartitionError(pub String);

impl std::str::FromStr for Partition {
    type Err = PartitionError;
    fn from_str(s: &str) -> Result<Self, PartitionError> {
        let bad = || PartitionError(s.to_string());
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
pub fn select_cases<'a>(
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
pub enum CaseStatus {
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
    pub status: CaseStatus,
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
    /// What the render drew around (a texture it could not read), one sentence each.
    pub warnings: Vec<String>,
    /// Wall time in milliseconds.
    pub time_ms: f64,
}

/// Why a case could not run.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// Its settings are out of range.
    #[error("settings")]
    Settings(#[source] SettingsError),
    /// The model does not load.
    #[error("the model does not load")]
    Model(#[source] GltfError),
    /// The pose file cannot be read.
    #[error("{}: cannot read", path.display())]
    PoseRead {
        /// The pose file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The pose file is not valid.
    #[error("the pose file is not valid")]
    PoseFile(#[source] PoseFileError),
    /// The pose does not apply to the model.
    #[error("the pose does not apply to {}", model.display())]
    Posing {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: Box<PosingError>,
    },
    /// The render failed.
    #[error("{}: cannot render", model.display())]
    Render {
        /// The model.
        model: PathBuf,
        /// Why.
        #[source]
        source: RenderError,
    },
    /// The comparison failed.
    #[error("golden {}", golden.display())]
    Golden {
        /// The golden.
        golden: PathBuf,
        /// Why.
        #[source]
        source: GoldenError,
    },
}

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
    let outcome =
        golden::compare(&actual, golden, &tolerance, bless, &evidence).map_err(|source| {
            CaseError::Golden {
                golden: golden.to_path_buf(),
                source,
            }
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

/// A JUnit XML report of `results` (one test suite, one test case per case).
pub fn junit_report(results: &[CaseResult], total_seconds: f64) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
    let failures = results
        .iter()
        .filter(|r| matches!(r.status, CaseStatus::Fail | CaseStatus::Missing))
        .count();
    let errors = results
        .iter()
        .filter(|r| r.status == CaseStatus::Error)
        .count();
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
            CaseStatus::Fail | CaseStatus::Missing => {
                s += &format!(
                    ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                    esc(&r.message),
                    esc(&detail)
                );
            }
            CaseStatus::Error => {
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
                    .flat_map(|k| select_cases(&all, None, Some(make(k, n))))
                    .map(|c| c.name.as_str())
                    .collect();
                seen.sort();
                let mut expected: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                expected.sort();
                assert_eq!(seen, expected, "n = {n}");
            }
        }
        assert_eq!(
            select_cases(&all, Some("case-3"), None).len(),
            8,
            "case-3 and case-30..36"
        );
        for bad in ["hash:0/2", "count:3/2", "hash:1", "size:1/2"] {
            assert_eq!(
                bad.parse::<Partition>(),
                Err(PartitionError(bad.to_string())),
                "{bad}"
            );
        }
        assert_eq!(
            "hash:2/3".parse::<Partition>(),
            Ok(Partition::Hash { k: 2, n: 3 })
        );
    }

    #[test]
    fn goldens_must_stay_inside_the_manifests_folder() {
        for ok in ["g.png", "golden/g.png", "./golden/g.png"] {
            assert!(stays_inside(Path::new(ok)), "{ok}");
        }
        for bad in ["/tmp/g.png", "../g.png", "golden/../../g.png", "", "."] {
            assert!(!stays_inside(Path::new(bad)), "{bad}");
        }
    }

    #[test]
    fn junit_escapes_and_counts() {
        let r = CaseResult {
            name: "a<b".into(),
            status: CaseStatus::Fail,
            message: "3 pixels \"differ\"".into(),
            stats: None,
            golden: "g.png".into(),
            actual: Some("out/a.actual.png".into()),
            diff: None,
            warnings: Vec::new(),
            time_ms: 12.0,
        };
        let x = junit_report(&[r], 0.5);
        for part in [
            "name=\"a&lt;b\"",
            "failures=\"1\"",
            "message=\"3 pixels &quot;differ&quot;\"",
        ] {
            assert!(x.contains(part), "{part} not in {x}");
        }
    }
}
