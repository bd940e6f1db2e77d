//! rigpose poses glTF skinned characters: forward kinematics, skinning, multi-target inverse
//! kinematics ([`ik::solve`]), lossless posed glTF output ([`write_posed`]), software-rendered
//! previews ([`render`]) and golden-image regression testing ([`golden::diff`], [`run_case`],
//! [`assert_golden`]); BVH motion is read, posed and written by [`bvh`]; the humanoid map
//! ([`humanoid`]) gives every humanoid rig one bone vocabulary, used to retarget motion
//! ([`Retargeter`]) and to compare rig versions ([`diff_rigs`]).
//!
//! Start with [`api`]: `Rig::load(path)?.pose().rotate("@leftUpperArm", ..).target("@leftHand",
//! ..).solve()?` then `.write(path)` or `.render(&options)`, the same edits and the same bytes
//! as `rigpose pose`. The rest of the crate is what it is built from.
//!
//! The crate follows a Model/Data split: a [`Rig`] is built once from a file by [`load`] and
//! never changes; a [`Pose`], [`WorldTransforms`] and solver workspaces ([`ik::Workspace`]) hold
//! per-call state; algorithms such as [`forward_kinematics`], [`skin_vertices`] and
//! [`ik::solve`] are plain functions of the two, so one rig can serve many threads.
//!
//! ```no_run
//! use rigpose::{forward_kinematics, load, write_posed, Pose, WorldTransforms};
//!
//! let file = load("samples/humanoid.glb".as_ref())?;
//! let rig = &file.rig;                                  // immutable model
//! let mut pose = Pose::rest(&rig.skeleton);             // per-call state
//! let mut world = WorldTransforms::new(&rig.skeleton);
//! forward_kinematics(&rig.skeleton, &pose, &mut world); // scene_from_node for every node
//! write_posed(&file, &pose, "out.glb".as_ref(), Default::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Inside, one module a concern (all private; this list is the supported API): `model` (the rig
//! and per-call state; no file formats), `gltf_io` (the only code that knows glTF), `pose_file`
//! (the pose file's format), `posing` (edits applied to a rig, IK run, its report), `morphing`
//! (morph weight edits resolved against a rig; with the targets, also [`morph`]), `ik`
//! (problem, checks, solvers), `inspect`, `render`, `image` (PNG, diff, golden), `check` (golden
//! manifests), `testing` (the golden assertion for test suites), `atomic` (outputs), `frames` and
//! `clip_output` (a clip's frames: sampled, rendered, written in bounded memory),
//! `rig_diff` (what changed between two rig
//! versions), `snapshot` (numeric joint goldens), `lint` (rig problems validators do not name). Public namespaces group names that would
//! collide at the root: [`api`] (the high-level builder), [`ik`] (problems, solvers, workspace,
//! benchmark), [`lint`], [`golden`] (image comparison), [`retarget`] (posing one character like
//! another, and the retarget of files as the CLI does it), `bvh` (the motion format), `humanoid`
//! (the VRM bone vocabulary and its detection) and `codec` (decoders for compressed glTF data:
//! meshopt, Draco, KTX2, WebP). The crates whose types are in the API are re-exported:
//! [`glam`], [`tiny_skia`], [`serde_json`], [`png`] and [`gif`].
#![warn(missing_docs)]
// std APIs newer than `rust-version` in Cargo.toml are refused (clippy reads the MSRV from there).
#![warn(clippy::incompatible_msrv)]

#[cfg(test)]
#[path = "../tests/common/approx.rs"]
mod approx;

pub mod api;
mod atomic;
pub mod bvh;
mod check;
mod clip_output;
mod closest;
pub mod codec;
mod error_chain;
mod frames;
mod gltf_io;
mod huge_pages;
pub mod humanoid;
pub mod ik;
mod image;
mod inspect;
mod key_doc;
pub mod lint;
mod model;
mod morphing;
mod pose_file;
mod posing;
mod render;
pub mod retarget;
mod rig_diff;
mod rng;
mod snapshot;
mod testing;
mod thumbnails;

// Crates whose types appear in the API, re-exported so that users build against the same
// versions: glam (vectors, quaternions, matrices), tiny_skia (the rendered `Pixmap`),
// serde_json (`GltfFile::root_extensions`, snapshot errors), png and gif (encoding errors).
pub use gif;
pub use glam;
pub use png;
pub use serde_json;
pub use tiny_skia;

// The runtime model (Model/Data): the immutable rig and the per-call state.
pub use model::animation::{Animation, Channel, Interpolation, MorphChannel, Property};
pub use model::fk::{forward_kinematics, forward_kinematics_subtree};
pub use model::geometry::{
    character_size, instance_geometry, instance_geometry_morphed, posed_bounds,
    posed_bounds_morphed, GeometryScratch,
};
pub use model::mesh::{
    AlphaMode, ImageData, ImageSource, InfluenceSet, Influences, Material, Mesh, Primitive,
    TexelFilter, TextureRef, Topology, UvTransform, Wrap,
};
pub use model::morph::{Deltas, MorphTarget, MorphWeights, MorphedVertices};

/// Displaces vertices by the active morph targets.
#[deprecated(since = "0.1.0", note = "use rigpose::morph::apply")]
pub fn apply_morphs(
    positions: &[glam::Vec3],
    normals: Option<&[glam::Vec3]>,
    targets: &[MorphTarget],
    weights: &[f32],
    out: &mut MorphedVertices,
) -> bool {
    morph::apply(positions, normals, targets, weights, out)
}

/// Morph targets: the displacements a mesh's targets hold, the weights a pose gives them
/// ([`MorphWeights`], per node), [`apply`](morph::apply) displacing vertices by them, and the
/// named weight edits of pose files ([`NamedMorph`](morph::NamedMorph)).
///
/// ```
/// use rigpose::glam::Vec3;
/// use rigpose::morph::{apply, Deltas, MorphTarget, MorphedVertices};
///
/// let target = MorphTarget {
///     positions: Deltas::Dense(vec![Vec3::Y]).into(),
///     normals: Deltas::default().into(),
/// };
/// let mut out = MorphedVertices::default();
/// assert!(apply(&[Vec3::ZERO], None, &[target], &[0.5], &mut out));
/// assert_eq!(out.positions, [Vec3::new(0.0, 0.5, 0.0)]);
/// ```
pub mod morph {
    pub use crate::model::morph::{
        apply_morphs as apply, Deltas, MorphTarget, MorphWeights, MorphedVertices,
    };
    pub use crate::morphing::{MorphLookupError, NamedMorph};
}
pub use model::pose::{Pose, WorldTransforms, SINGULAR_DETERMINANT};
pub use model::rig::{
    Bounds, CameraInfo, CameraProjection, DrawnGeometry, MeshInstance, Rig, MAX_DRAWN_GEOMETRY,
};
pub use model::rotation::{
    from_rotation_vector, rotation_vector, unit_quat, unit_vec3, world_rotation, EulerOrder,
    EulerOrderError,
};
pub use model::skeleton::{BuildError, RawNode, Skeleton, NO_PARENT};
pub use model::skin::{
    skin_vertices, skin_vertices_morphed, transform_normal, Skin, SkinnedVertices,
};
pub use model::transform::Trs;

// glTF in and out.
pub use gltf_io::{
    kind_for_path, load, load_bytes, load_bytes_with, load_with, posed_bytes,
    posed_bytes_with_clips, write_glb, write_posed, write_posed_with_clips, Container,
    ContainerKind, Geometry, GltfError, GltfFile, LoadOptions, Location, WriteOptions,
    WriteSummary,
};

// Pose files and posing.
pub use closest::closest as closest_names;
pub use key_doc::KeyDoc;
pub use morphing::{MorphLookupError, NamedMorph};
pub use pose_file::pose_file_key_docs;
pub use pose_file::{
    euler_deg, parse_pose, quaternion, AimAxes, Frame, IkSection, JointEdit, JointOp, MorphEdit,
    NameOrIndex, Named, NamedAim, NamedPin, NamedTarget, PoseFile, PoseFileError, RotationError,
    ValueProblem,
};
pub use posing::{
    detect_humanoid, find_joint, humanoid_benchmark, humanoid_map, ik_report, GoalOrigin,
    HumanoidBench, HumanoidMapError, HumanoidReport, IkOutcome, IkReport, JointLookupError,
    NamedOp, PoseEdits, PosingError, StretchReport, TargetReport, HIPS_STIFFNESS, SOFT_PIN_WEIGHT,
    SPINE_STIFFNESS,
};

// Inverse kinematics (the whole of it is also `rigpose::ik`).
pub use ik::{
    Aim, IkBenchmark, IkError, IkParams, IkProblem, IkProblemBuilder, IkTarget, JacobianKind,
    JointLimit, LimitProblem, NodeRole, PoseProblem, Regularization, SolveReport, SolverKind,
    StopReason, Stretch, TargetResult,
};

/// Solves an IK problem.
#[deprecated(since = "0.1.0", note = "use rigpose::ik::solve")]
pub fn solve_ik(
    skeleton: &Skeleton,
    problem: &IkProblem,
    params: &IkParams,
    pose: &mut Pose,
    workspace: &mut ik::Workspace,
) -> Result<SolveReport, IkError> {
    ik::solve(skeleton, problem, params, pose, workspace)
}
/// Per-solve buffers of the IK solvers.
#[deprecated(since = "0.1.0", note = "use rigpose::ik::Workspace")]
pub type IkWorkspace = ik::Workspace;
/// What an IK benchmark measured.
#[deprecated(since = "0.1.0", note = "use rigpose::ik::BenchResult")]
pub type IkBenchResult = ik::BenchResult;
/// An IK benchmark's problems.
#[deprecated(since = "0.1.0", note = "use rigpose::ik::BenchSpec")]
pub type IkBenchSpec<'a> = ik::BenchSpec<'a>;

// Reports.
pub use inspect::{
    inspect, joints_in_pose, AnimationReport, BoundsReport, InspectReport, InstanceReport,
    JointReport, MeshReport, MorphTargetReport, SkinReport, BIND_ERROR_FLAG,
};

// Lint (the whole of it is also `rigpose::lint`).
pub use lint::{
    blessed_list, lint, parse_blessed, CodeInfo, Finding, LintError, LintOptions, LintReport,
    Place, Severity,
};
/// Every lint code with its severity and fix.
#[deprecated(since = "0.1.0", note = "use rigpose::lint::CODES")]
pub const LINT_CODES: &[CodeInfo] = lint::CODES;

// Previews, and frames of a clip.
pub use clip_output::{
    render_sheet, stage_frame_pngs, write_apng, write_gif, ClipOutputError, OnWarning,
};
pub use frames::{
    check_distinct, clip_bounds, clip_poses, clip_poses_mapped, find_clip, follow_centre,
    frame_label, frame_window, in_order, render_poses, ClipRender, FrameError, FrameTimes, Framing,
    MAX_FRAMES,
};
pub use render::{
    contrast_ratio, frame_camera, median_luminance, relative_luminance, render, render_owned,
    rest_floor, Background, CameraSpec, FixedCamera, FixedCameraError, Lens, Marker, MarkerKind,
    PreviewFloor, Projection, RenderError, RenderOptions, RenderWarning, Rendered, TextureError,
    View, CENTRE_BONE, LEFT_BONE, RIGHT_BONE,
};

// Golden-image regression testing.
pub use check::{
    attachment_path, case_goldens, frame_golden, html_report, junit_report, load_manifest,
    manifest_key_docs, read_snapshot, rebless_command, remove_stale_evidence, run_case,
    select_cases, shell_word, snapshot_json, unused_goldens, write_snapshot, CameraTable, Case,
    CaseError, CaseKind, CaseProblem, CaseResult, CaseSettings, CaseStatus, CaseTolerance,
    KeyPlace, LintComparison, Manifest, ManifestError, ManifestKeyDoc, MovedJoint, MovedJoints,
    Partition, PartitionError, ReportContext, SettingsError, SnapshotFileError, UnknownKey,
    UnusedError, DEFAULT_RANDOM_POSES, DEFAULT_SEED, INLINE_BUDGET, MOVED_LISTED,
};
pub use image::animated::{
    encode_apng, encode_gif, frame_delays_ms, AnimatedError, ApngWriter, GifFrame, GifWriter,
};
pub use image::diff::{
    changed_pixels, DiffOptions, DiffStats, ImageView, Tolerance, ToleranceError,
};
pub use image::font::{draw_text, glyph, read_text, text_width, GLYPHS};

/// Compares two images pixel by pixel (pixelmatch's perceptual metric).
#[deprecated(since = "0.1.0", note = "use rigpose::golden::diff")]
pub fn diff_images(
    a: &ImageView,
    b: &ImageView,
    options: &DiffOptions,
    diff_image: Option<&mut [u8]>,
) -> DiffStats {
    image::diff::diff(a, b, options, diff_image)
}
/// [`diff_images`] leaving out the pixels a mask ignores.
#[deprecated(since = "0.1.0", note = "use rigpose::golden::diff_masked")]
pub fn diff_images_masked(
    a: &ImageView,
    b: &ImageView,
    options: &DiffOptions,
    mask: Option<&Mask>,
    diff_image: Option<&mut [u8]>,
) -> DiffStats {
    image::diff::diff_masked(a, b, options, mask, diff_image)
}

/// Golden-image testing: comparing a rendered image with a blessed one, pixelmatch's metric
/// with a tolerance, regions left out by a mask, and the boxes of what changed.
///
/// ```
/// use rigpose::golden::{diff, DiffOptions, Tolerance};
/// use rigpose::Rgba;
///
/// let a = Rgba::solid(8, 8, [255, 255, 255, 255]);
/// let mut b = a.clone();
/// b.pixels[0..4].copy_from_slice(&[0, 0, 0, 255]);
/// let stats = diff(&a.view(), &b.view(), &DiffOptions::default(), None);
/// assert_eq!(stats.diff_pixels, 1);
/// assert!(Tolerance { max_diff_pixels: 1, ..Tolerance::default() }.accepts(&stats));
/// ```
pub mod golden {
    pub use crate::image::diff::{
        changed_pixels, diff, diff_masked, DiffOptions, DiffStats, ImageView, Tolerance,
        ToleranceError,
    };
    pub use crate::image::golden::GoldenError;
    pub use crate::image::io::{ImageError, Rgba};
    pub use crate::image::mask::{Mask, MaskError, Rect};
    pub use crate::image::regions::{changed_regions, ChangedRegion, ChangedRegions};
    pub use crate::testing::assert_golden;
}
pub use image::golden::GoldenError;
pub use image::io::{ImageError, Rgba};
pub use image::mask::{Mask, MaskError, Rect};
pub use image::preview_png::{encode_preview_png, PreviewPng};
pub use image::regions::{changed_regions, ChangedRegion, ChangedRegions, MAX_REGIONS, REGION_GAP};
pub use image::sheet::{
    contact_sheet, label_place, ContactSheet, SheetLayout, SheetTooLarge, LABEL_STRIP, LABEL_TEXT,
    MAX_SHEET_SIDE, MIN_LABELLED_SIDE,
};
pub use testing::assert_golden;

// Motion between characters, and rig versions compared.
// (The whole of it, and the retarget of files, is `rigpose::retarget`.)
pub use retarget::{
    clip_from_poses, detect_contacts, detect_map, ground_report, hold_feet, retarget_times,
    sample_times, take_floor, uniform_times, Character, Contact, ContactReport, Floor, FloorFrom,
    GroundReport, HeldContact, Motion, MotionFrames, RetargetError, RetargetScratch, Retargeter,
    RootMode, SourceGround, TooManyFrames, FLOOR_PERCENTILE, MAX_SAMPLES, TOUCH_FRACTION,
};
pub use rig_diff::matching::MatchedBy;
pub use rig_diff::{
    carried_pose_pairs, diff_rigs, random_pose_pairs, BindChange, JointMove, JointWeightChange,
    MeshChange, PoseDisplacement, PosePair, RegionDisplacement, Renamed, Reparented, RestChange,
    RigDiff, RigDiffError, RigDiffOptions, WeightChanges,
};
pub use snapshot::{
    JointError, JointSnapshot, SnapshotComparison, SnapshotFrame, SnapshotJoint, SnapshotTolerance,
    SNAPSHOT_VERSION,
};

// Files and errors.
pub use atomic::{write_atomically, OutputError, OutputSet, StagedFile};
pub use error_chain::ErrorChain;
pub use thumbnails::{
    content_hash, find_inputs, input_kind, options_fingerprint, output_clashes, output_name,
    BoundsEntry, Coverage, EntryStatus, FoundInputs, IndexEntry, InputKind, LibraryIndex,
    LibraryInput, ModelFacts, INDEX_FILE, INDEX_VERSION,
};

/// The book's library chapter, compiled and run as doctests by `cargo test --doc`, from the
/// repository root (so `samples/humanoid.glb` resolves as it does for a reader in a checkout)
/// and with the crate linked as a user's build links it. `mdbook test` skips the chapters
/// included here (tools/docs/book.sh). Only under `cfg(doctest)`: the packaged crate, which has
/// no docs folder, never reads the file.
#[cfg(doctest)]
#[doc = include_str!("../docs/src/guide/library.md")]
struct GuideLibrary;
