//! `rigpose diff-rig`: what changed between two versions of a rig (joints, parents, rest
//! transforms, inverse bind matrices, weights, and the skinned surface under poses), as text or
//! JSON; exit 0 when equal within tolerance, 1 when different.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::edits::{read_map_file, MapFile};
use super::CliError;
use rigpose::humanoid::HumanoidMap;
use rigpose::{
    carried_pose_pairs, diff_rigs, humanoid_map, load_with, parse_pose, random_pose_pairs,
    ErrorChain, GltfFile, PoseEdits, PosePair, RigDiffOptions, DEFAULT_RANDOM_POSES, DEFAULT_SEED,
};

/// The most poses a diff takes (pose files or random poses).
const MAX_POSES: usize = 1000;

/// Arguments of `rigpose diff-rig`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The earlier version of the rig (.gltf or .glb).
    pub a: PathBuf,
    /// The later version.
    pub b: PathBuf,
    /// Pose both rigs with every pose file (*.json) in this folder: applied to A by joint name,
    /// carried over to B's matching joints (matched by name, humanoid bone or place).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["random", "seed"])]
    pub poses: Option<PathBuf>,
    /// Pose both rigs with N seeded random poses over the joints they share (0 to 1000; 0
    /// compares the rest pose only) [default: 8].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=MAX_POSES as i64))]
    pub random: Option<u32>,
    /// Seed of the random poses [default: 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Skin of A to compare (index) [default: 0].
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub skin_a: usize,
    /// Skin of B to compare (index) [default: 0].
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub skin_b: usize,
    /// Positions (rest translations, binds, skinned vertices) closer than this × the
    /// character's size are equal.
    #[arg(long, value_name = "X", default_value_t = RigDiffOptions::default().position_tolerance, value_parser = super::args::finite)]
    pub position_tolerance: f32,
    /// Rotations closer than this many degrees are equal.
    #[arg(long, value_name = "DEG", default_value_t = RigDiffOptions::default().angle_tolerance_deg, value_parser = super::args::finite)]
    pub rotation_tolerance_deg: f32,
    /// Per-vertex weight changes up to this are equal.
    #[arg(long, value_name = "W", default_value_t = RigDiffOptions::default().weight_tolerance, value_parser = super::args::finite)]
    pub weight_tolerance: f32,
    /// Print the difference as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Humanoid map file of A (TOML, `bone = "joint name"`): overrides and completes the map
    /// detected from A, which matches joints renamed from one naming convention to another by
    /// their bone and resolves `@bone` names in the --poses files; B's too, unless --humanoid-b
    /// is given (`--map` is the same option).
    #[arg(long = "humanoid", visible_alias = "map", value_name = "MAP.toml")]
    pub humanoid: Option<PathBuf>,
    /// Humanoid map file of B, when B names its joints otherwise than A (`--map-b` is the same
    /// option).
    #[arg(long = "humanoid-b", visible_alias = "map-b", value_name = "MAP.toml")]
    pub humanoid_b: Option<PathBuf>,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
}

/// The humanoid map of skin `skin` of `file` with `map_file` over it (`None` when the file has
/// no such skin: the diff says so); warnings about the file's VRM section are printed.
fn map_of(
    file: &GltfFile,
    skin: usize,
    map_file: Option<&MapFile>,
) -> Result<Option<HumanoidMap>, CliError> {
    if skin >= file.rig.skins.len() {
        return Ok(None);
    }
    let entries = map_file.map(|m| (m.path.as_path(), m.entries.as_slice()));
    // Two models: say which one the map file does not fit.
    let (map, warnings) = humanoid_map(file, skin, entries)
        .map_err(|e| format!("{}: {}", file.path.display(), ErrorChain(&e)))?;
    for w in &warnings {
        super::warn(w);
    }
    Ok(Some(map))
}

/// The pose files of `dir` (`*.json`, sorted by name), each applied to A by joint name (IK
/// targets solved, `@bone` names through A's humanoid map, as `rigpose pose` would) and
/// carried over to B's matching joints; and whether any of them uses the humanoid map.
fn pose_files(
    dir: &Path,
    a: &GltfFile,
    b: &GltfFile,
    options: &RigDiffOptions,
    map_file: Option<&MapFile>,
) -> Result<(Vec<PosePair>, bool), CliError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| format!("--poses {}: cannot read the folder: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|e| format!("--poses {}: cannot read the folder: {e}", dir.display()))?
            .path();
        let is_json = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if is_json && path.is_file() {
            files.push(path);
            if files.len() > MAX_POSES {
                return Err(format!(
                    "--poses {}: more than {MAX_POSES} pose files",
                    dir.display()
                )
                .into());
            }
        }
    }
    if files.is_empty() {
        return Err(format!(
            "--poses {}: no pose files (*.json) in the folder",
            dir.display()
        )
        .into());
    }
    files.sort();
    let mut uses_map = false;
    let poses = files
        .iter()
        .map(|path| {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            let edits = PoseEdits::from(parse_pose(&path.display().to_string(), &text)?);
            uses_map |= edits.uses_humanoid_map();
            // The map of the skin the pose names (A's compared one unless it says otherwise).
            let map = match edits.skin_index(&a.rig) {
                Ok(skin) if skin == options.skin_a => options.humanoid_a.clone(),
                Ok(skin) => map_of(a, skin, map_file)?,
                Err(_) => None,
            };
            let (pose, _) = edits
                .apply_with_ik_mapped(&a.rig, map.as_ref())
                .map_err(|e| {
                    CliError::from(format!(
                        "{}: does not apply to {}: {}",
                        path.display(),
                        a.path.display(),
                        ErrorChain(&e)
                    ))
                })?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            Ok((name, pose))
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    let pairs = carried_pose_pairs(&a.rig, &b.rig, options, poses).map_err(|e| {
        CliError::from(format!(
            "{} and {}: cannot compare: {e}",
            a.path.display(),
            b.path.display()
        ))
    })?;
    Ok((pairs, uses_map))
}

/// Runs `rigpose diff-rig`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    for (option, value) in [
        ("--position-tolerance", args.position_tolerance),
        ("--rotation-tolerance-deg", args.rotation_tolerance_deg),
        ("--weight-tolerance", args.weight_tolerance),
    ] {
        if value < 0.0 {
            return Err(format!("{option} {value}: must be >= 0").into());
        }
    }
    let mut options = RigDiffOptions {
        skin_a: args.skin_a,
        skin_b: args.skin_b,
        position_tolerance: args.position_tolerance,
        angle_tolerance_deg: args.rotation_tolerance_deg,
        weight_tolerance: args.weight_tolerance,
        ..RigDiffOptions::default()
    };
    let load = args.load.options();
    let a = load_with(&args.a, &load)?;
    let b = load_with(&args.b, &load)?;
    for w in a.warnings.iter().chain(&b.warnings) {
        super::warn(w);
    }
    let map_file_a = args.humanoid.as_deref().map(read_map_file).transpose()?;
    let (map_file_b, flag_b) = match &args.humanoid_b {
        Some(path) => (Some(read_map_file(path)?), "--humanoid-b"),
        None => (map_file_a.clone(), "--humanoid"),
    };
    options.humanoid_a = map_of(&a, args.skin_a, map_file_a.as_ref())?;
    options.humanoid_b = map_of(&b, args.skin_b, map_file_b.as_ref())?;
    let failed = |e: rigpose::RigDiffError| {
        CliError::from(format!(
            "{} and {}: cannot compare: {e}",
            args.a.display(),
            args.b.display()
        ))
    };
    let (poses, poses_use_map) = match &args.poses {
        Some(dir) => pose_files(dir, &a, &b, &options, map_file_a.as_ref())?,
        None => (
            random_pose_pairs(
                &a.rig,
                &b.rig,
                &options,
                args.random.unwrap_or(DEFAULT_RANDOM_POSES) as usize,
                args.seed.unwrap_or(DEFAULT_SEED),
            )
            .map_err(failed)?,
            false,
        ),
    };
    let diff = diff_rigs(&a.rig, &b.rig, &options, &poses).map_err(failed)?;
    // The maps matched joints when some joint of A has no namesake in B (it was renamed or
    // removed); then, or when a pose file names bones, their gaps are worth a warning.
    let matched_by_map = !diff.renamed.is_empty() || !diff.removed.is_empty();
    if let (Some(map), true) = (&options.humanoid_a, matched_by_map || poses_use_map) {
        super::warn_map_gaps(map, &args.a, "--humanoid");
    }
    if let (Some(map), true) = (&options.humanoid_b, matched_by_map) {
        super::warn_map_gaps(map, &args.b, flag_b);
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&diff)?);
    } else {
        out!("{}", diff.to_text());
    }
    Ok(ExitCode::from(u8::from(!diff.equal)))
}
