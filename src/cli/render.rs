//! `rigpose render`: a PNG preview of a posed model; and the render options every command that
//! makes previews shares ([`RenderArgs`]).

use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args as ClapArgs;
use tiny_skia::Pixmap;

use super::args::{self, ProjectionArg, ViewArg};
use super::edits::PoseArgs;
use super::frames::{check_animation_needs_time, frame_poses, FrameArgs};
use super::retarget::RetargetArgs;
use super::{warn, CliError};
use rigpose::retarget::SourceSpec;
use rigpose::{
    frame_delays_ms, frame_label, load_with, render_owned, render_sheet, stage_frame_pngs,
    take_floor, write_apng, write_gif, Background, CameraSpec, ClipOutputError, ClipRender,
    ErrorChain, FixedCamera, FrameTimes, Framing, IkOutcome, LoadOptions, OutputSet, PreviewFloor,
    Projection, RenderOptions, Rgba, SheetLayout, View, MAX_FRAMES,
};

/// Options of every command that renders previews.
#[derive(Debug, Clone, ClapArgs)]
pub struct RenderArgs {
    /// Image size in pixels, WxH or N for a square, each side 1 to 8192 [default: 512x512;
    /// thumbnails: 256x256].
    #[arg(long, value_name = "WxH", value_parser = args::size)]
    pub size: Option<(u32, u32)>,
    /// Preset view direction (glTF's front faces +Z) [default: three-quarter].
    #[arg(long, value_enum, value_name = "VIEW")]
    pub view: Option<ViewArg>,
    /// Camera yaw in degrees, from the front (+Z) toward the right (+X); replaces the view's.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = args::finite)]
    pub yaw: Option<f32>,
    /// Camera pitch in degrees above the horizon; replaces the view's.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = args::finite)]
    pub pitch: Option<f32>,
    /// Vertical field of view of the perspective camera in degrees, more than 0 and less than
    /// 180 [default: 30].
    #[arg(long, value_name = "DEG", value_parser = args::fov)]
    pub fov: Option<f32>,
    /// Projection [default: perspective].
    #[arg(long, value_enum, value_name = "KIND")]
    pub projection: Option<ProjectionArg>,
    /// Orthographic projection (the same as --projection orthographic).
    #[arg(long, conflicts_with_all = ["fov", "projection"])]
    pub ortho: bool,
    /// Use camera N of the file (`cameras[N]`), or a camera placed in the scene
    /// ('eye=X,Y,Z;target=X,Y,Z[;up=X,Y,Z][;fov=DEG|ortho=H][;near=N][;far=F]', the form a
    /// golden records), instead of framing the character.
    #[arg(long, value_name = "N|eye=X,Y,Z;target=…", value_parser = args::camera, conflicts_with_all = ["view", "yaw", "pitch", "fov", "ortho", "projection"])]
    pub camera: Option<args::CameraArg>,
    /// Use the camera a golden PNG records (`rigpose check --bless` writes it), at the
    /// golden's size unless --size is given.
    #[arg(long, value_name = "GOLDEN.png", conflicts_with_all = ["camera", "view", "yaw", "pitch", "fov", "ortho", "projection"])]
    pub camera_from: Option<PathBuf>,
    /// Background: auto (dark slate behind a light character, light grey behind a dark one,
    /// for at least 3:1 contrast), a colour, or transparent [default: auto].
    #[arg(long, value_name = "auto|RRGGBB|transparent", value_parser = args::background)]
    pub background: Option<Background>,
    /// Supersampling: N×N samples per pixel, 1 to 8.
    #[arg(long, value_name = "N", default_value_t = RenderOptions::DEFAULT_SSAA, value_parser = args::ssaa)]
    pub ssaa: u32,
    /// Draw the skeleton: bones as lines, joints as dots.
    #[arg(long)]
    pub skeleton: bool,
    /// Draw a ground grid under the character.
    #[arg(long)]
    pub grid: bool,
    /// Leave out the soft contact shadow the grid has under the feet.
    #[arg(long, requires = "grid")]
    pub no_shadow: bool,
    /// Where the grid lies: the lowest point of the rest pose (rest; a .bvh take's floor
    /// estimated from its feet), y = 0 (origin), or the lowest point of the pose drawn (pose)
    /// [default: rest].
    #[arg(long, value_enum, value_name = "FLOOR", requires = "grid")]
    pub floor: Option<FloorArg>,
    /// Mark IK targets (rings) and the positions reached (dots).
    #[arg(long)]
    pub targets: bool,
}

/// Where `--grid` lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FloorArg {
    /// The lowest point of the rest pose.
    Rest,
    /// y = 0.
    Origin,
    /// The lowest point of the pose drawn.
    Pose,
}

impl RenderArgs {
    /// The render options; `default_size` is the side of the image when `--size` is not given.
    pub fn to_options(&self, default_size: u32) -> Result<RenderOptions, CliError> {
        let (mut width, mut height) = self.size.unwrap_or((default_size, default_size));
        let camera = match (self.camera, &self.camera_from) {
            (Some(args::CameraArg::File(n)), _) => CameraSpec::File(n),
            (Some(args::CameraArg::Fixed(c)), _) => CameraSpec::Fixed(c),
            (None, Some(golden)) => {
                let (camera, size) = recorded_camera(golden)?;
                if self.size.is_none() {
                    (width, height) = size;
                }
                CameraSpec::Fixed(camera)
            }
            (None, None) => {
                let view = self.view.map_or(View::ThreeQuarter, |v| v.0);
                let (yaw, pitch) = view.yaw_pitch_deg();
                let orthographic =
                    self.ortho || self.projection == Some(ProjectionArg::Orthographic);
                if orthographic && self.fov.is_some() {
                    return Err("--fov goes with the perspective projection".into());
                }
                CameraSpec::Orbit {
                    yaw_deg: self.yaw.unwrap_or(yaw),
                    pitch_deg: self.pitch.unwrap_or(pitch),
                    projection: if orthographic {
                        Projection::Orthographic
                    } else {
                        Projection::Perspective {
                            fov_deg: self.fov.unwrap_or(Projection::DEFAULT_FOV_DEG),
                        }
                    },
                }
            }
        };
        let options = RenderOptions {
            width,
            height,
            camera,
            background: self
                .background
                .unwrap_or_else(RenderOptions::default_background),
            ssaa: self.ssaa,
            skeleton: self.skeleton,
            grid: self.grid,
            shadow: !self.no_shadow,
            floor: match self.floor {
                None => RenderOptions::default().floor,
                Some(FloorArg::Rest) => PreviewFloor::Rest,
                Some(FloorArg::Origin) => PreviewFloor::Origin,
                Some(FloorArg::Pose) => PreviewFloor::Pose,
            },
            ..RenderOptions::default()
        };
        // Every field was checked while parsing; this is the library's own last word.
        options.validate()?;
        Ok(options)
    }
}

/// The camera a golden PNG records, and the golden's width and height.
fn recorded_camera(golden: &Path) -> Result<(FixedCamera, (u32, u32)), CliError> {
    let at = |e: &dyn std::fmt::Display| format!("--camera-from {}: {e}", golden.display());
    let size = Rgba::dimensions(golden).map_err(|e| at(&ErrorChain(&e)))?;
    let text = Rgba::read_text(golden, FixedCamera::PNG_KEYWORD)
        .map_err(|e| at(&ErrorChain(&e)))?
        .ok_or_else(|| {
            at(&format!(
                "records no camera (no {} text chunk; re-bless the golden to record one)",
                FixedCamera::PNG_KEYWORD
            ))
        })?;
    let camera =
        FixedCamera::parse(&text).map_err(|e| at(&format!("{}: {e}", FixedCamera::PNG_KEYWORD)))?;
    Ok((camera, size))
}

/// Encodes `pixmap` as PNG and writes it atomically to `path`.
pub fn write_png(pixmap: &Pixmap, path: &Path) -> Result<(), CliError> {
    let bytes = rigpose::encode_preview_png(pixmap);
    rigpose::write_atomically(path, &bytes)
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    Ok(())
}

/// Checks that an output path names a PNG file.
pub fn check_png_path(path: &Path) -> Result<(), CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(()),
        _ => Err(format!("{}: the output must be a .png file", path.display()).into()),
    }
}

/// How `render --frames` frames the clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FramingArg {
    /// One camera for the whole clip.
    Clip,
    /// Each frame framed on its own.
    Frame,
    /// One camera size for the clip, moved across to keep the character in the middle.
    Follow,
}

/// Arguments of `rigpose render`.
#[derive(Debug, ClapArgs)]
// The pose options' --animation requires --time; with --frames or --times it does not. And
// --frames and --times take the frames of --animation, of a .bvh take, or of a --from retarget
// (checked in `run`).
#[command(
    mut_arg("animation", |a| a.requires(clap::builder::Resettable::<clap::Id>::Reset)),
    mut_arg("frames", |a| a.requires(clap::builder::Resettable::<clap::Id>::Reset)),
    mut_arg("times", |a| a.requires(clap::builder::Resettable::<clap::Id>::Reset)),
    mut_arg("source_map", |a| a.requires("from")),
    mut_arg("fps", |a| a.requires("from")),
    mut_arg("range", |a| a.requires("from")),
    mut_arg("contacts", |a| a.requires("from")),
    mut_arg("root", |a| a.requires("from"))
)]
pub struct Args {
    /// The model (.gltf or .glb), or a .bvh take (drawn as its skeleton).
    pub model: PathBuf,
    #[command(flatten)]
    pub edits: PoseArgs,
    #[command(flatten)]
    pub frames: FrameArgs,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
    /// Output image (.png; .gif with --gif; .png or .apng with --apng). With --frames or
    /// --times and none of --sheet, --gif, --apng: one PNG a frame, OUT-000.png, OUT-001.png, …
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Lay the frames out in one contact sheet (a grid, in reading order; at most 16384x16384
    /// pixels).
    #[arg(long, requires = "frame_choice", conflicts_with_all = ["gif", "apng"])]
    pub sheet: bool,
    /// Leave the contact sheet's cells unlabelled (by default each cell of 96 pixels or more
    /// shows its frame's time in its bottom-left corner).
    #[arg(long, requires = "sheet")]
    pub no_labels: bool,
    /// Cells per row of the contact sheet [default: the smallest square grid].
    #[arg(long, value_name = "C", requires = "sheet", value_parser = super::args::at_least_one)]
    pub columns: Option<usize>,
    /// Write the frames as a looping animated GIF.
    #[arg(long, requires = "frame_choice", conflicts_with = "apng")]
    pub gif: bool,
    /// Write the frames as a looping animated PNG (lossless).
    #[arg(long, requires = "frame_choice")]
    pub apng: bool,
    /// Frame the clip with one camera (clip), each frame on its own as `check` does (frame), or
    /// with one camera size that follows the character across (follow).
    #[arg(
        long,
        value_enum,
        value_name = "HOW",
        default_value = "clip",
        requires = "frame_choice"
    )]
    pub framing: FramingArg,
    #[command(flatten)]
    pub render: RenderArgs,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    pub quiet: bool,
    /// The frame to draw (from 0) of a .bvh file (default 0), or of the --from take.
    #[arg(long, value_name = "N", conflicts_with_all = ["frames", "times", "time"])]
    pub frame: Option<usize>,
    /// Preview a retarget: the model posed like this motion (a .bvh take, or a .gltf/.glb rig
    /// with --animation or --pose) exactly as `retarget` writes it, without writing it.
    /// --frame and --time then count in the source; --frames and --times sample the clip.
    #[arg(long, value_name = "SOURCE")]
    pub from: Option<PathBuf>,
    #[command(flatten)]
    pub retarget: RetargetArgs,
}

/// What `render` draws: a rig, and one pose (no times) or the poses of the frames at their
/// times.
struct Drawn<'a> {
    rig: std::borrow::Cow<'a, rigpose::Rig>,
    times: Option<Vec<f32>>,
    poses: Vec<rigpose::Pose>,
}

/// Runs `rigpose render`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let bvh = super::motion::is_bvh(&args.model);
    let spec = args.frames.spec();
    if bvh {
        check_bvh_args(&args)?;
    }
    if args.from.is_none() {
        check_animation_needs_time(&args.edits, &args.frames)?;
    }
    if spec.is_some() && !bvh && args.from.is_none() && args.edits.animation.is_none() {
        return Err(format!(
            "{}: {} takes the frames of a clip: give --animation NAME, or --from SOURCE to preview a retarget",
            args.model.display(),
            args.frames.option()
        )
        .into());
    }
    match &spec {
        Some(_) => check_frames_output(&args)?,
        None => check_png_path(&args.output)?,
    }
    if args.render.targets && spec.is_some() {
        return Err(
            "--targets marks the IK goals of one pose; it does not go with --frames or --times"
                .into(),
        );
    }
    let mut options = args.render.to_options(RenderOptions::DEFAULT_SIZE)?;
    // A sheet too large is refused before the model is read (a count out of range is the
    // frame options' own error, below).
    if let Some(n) = spec
        .as_ref()
        .and_then(FrameTimes::count)
        .filter(|n| (1..=MAX_FRAMES).contains(n))
    {
        if args.sheet {
            sheet_layout(&args, n, &options)?;
        }
    }
    if bvh {
        let take_floor = options.grid && options.floor == PreviewFloor::Rest;
        let (drawn, floor) = bvh_frames(&args, spec.as_ref(), take_floor)?;
        options.skeleton = true;
        if let Some(h) = floor {
            options.floor = PreviewFloor::At(h);
        }
        return output(&args, drawn, &options);
    }
    if args.frame.is_some() && args.from.is_none() {
        return Err(
            "--frame is for .bvh files and --from takes; a glTF clip is sampled with --animation NAME --time T"
                .into(),
        );
    }
    // The BIN chunk stays in the file (mapped): it is decoded from there, not copied first.
    let load = LoadOptions {
        bin_on_disk: true,
        ..args.load.options()
    };
    let mut file = load_with(&args.model, &load)?;
    for w in &file.warnings {
        warn(w);
    }
    let (times, poses, ik) = match (&args.from, &spec) {
        (Some(from), _) => retarget_frames(&args, from, &mut file, spec.as_ref())?,
        (None, Some(spec)) => {
            let (times, poses) = frame_poses(&file, &args.edits, &args.frames, spec)?;
            (Some(times), poses, None)
        }
        (None, None) => {
            let (pose, ik) = args.edits.pose(&file)?;
            (None, vec![pose], ik)
        }
    };
    if args.render.targets {
        options.markers = ik.as_ref().map(IkOutcome::markers).unwrap_or_default();
    }
    // Drawing needs the rig alone: the file's bytes (a GLB's whole BIN chunk), its document
    // and buffers are let go first, so that they and the frame's buffers are never alive
    // together.
    let drawn = Drawn {
        rig: std::borrow::Cow::Owned({
            let file = file;
            file.rig
        }),
        times,
        poses,
    };
    output(&args, drawn, &options)
}

/// Refuses the options a .bvh take cannot honour: it has no mesh, skin map, cameras or clips.
fn check_bvh_args(args: &Args) -> Result<(), CliError> {
    let model = args.model.display();
    if args.from.is_some() {
        return Err(format!(
            "{model}: --from retargets a motion onto a glTF model; give a .gltf/.glb model to preview a retarget, or leave --from out to draw the take"
        )
        .into());
    }
    if args.render.camera.is_some() {
        return Err(format!(
            "{model}: --camera names a glTF file's camera and a .bvh take has none; choose a view with --view, --yaw and --pitch"
        )
        .into());
    }
    if args.render.targets {
        return Err(format!(
            "{model}: --targets marks IK goals on a glTF model; a .bvh take is drawn as it is"
        )
        .into());
    }
    if !args.edits.edits_nothing() {
        return Err(format!(
            "{model}: pose edits apply to glTF models; choose the take's frame with --frame, --time, --frames or --times"
        )
        .into());
    }
    Ok(())
}

/// A .bvh take as bones: the frame of `--frame` (default 0) or `--time`, or the frames of
/// `spec`; and, for the grid, the take's floor.
fn bvh_frames(
    args: &Args,
    spec: Option<&FrameTimes>,
    grid: bool,
) -> Result<(Drawn<'static>, Option<f32>), CliError> {
    let path = &args.model;
    let take = super::motion::read_bvh(path)?;
    let bs = take.to_skeleton();
    let pose_at = |t: f32| {
        let mut pose = rigpose::Pose::rest(&bs.skeleton);
        take.pose_at(&bs, t, &mut pose);
        pose
    };
    let (times, poses) = match (spec, args.frame, args.edits.time) {
        (Some(spec), _, _) => {
            let times = spec
                .resolve(take.duration() as f32)
                .map_err(|e| format!("{}: {e}", args.frames.option()))?;
            let poses = times.iter().map(|&t| pose_at(t)).collect();
            (Some(times), poses)
        }
        (None, None, Some(t)) => (None, vec![pose_at(t)]),
        (None, frame, _) => {
            let frame = frame.unwrap_or(0);
            let pose = if take.frame_count() == 0 && frame == 0 {
                rigpose::Pose::rest(&bs.skeleton)
            } else {
                take.pose(&bs, frame)
                    .map_err(|e| format!("{}: --frame {frame}: {e}", path.display()))?
            };
            (None, vec![pose])
        }
    };
    // The grid stands where a retarget grounds the take: its feet's floor over every frame.
    let floor = grid
        .then(|| {
            let map = rigpose::detect_map(&bs.skeleton, &bs.joint_nodes);
            let motion = rigpose::Motion {
                skeleton: &bs.skeleton,
                map: &map,
                frames: rigpose::MotionFrames::Bvh(&take, &bs),
            };
            take_floor(&motion, glam::Vec3::Y)
        })
        .flatten();
    let drawn = Drawn {
        rig: std::borrow::Cow::Owned(bs.to_rig()),
        times,
        poses,
    };
    Ok((drawn, floor))
}

/// `render MODEL --from SOURCE`: the source retargeted onto the model as `retarget` does it,
/// the clip `retarget` would write added to `file`'s rig, and the pose (or the frames) taken
/// from that clip as `render` takes them from the written file's.
#[allow(clippy::type_complexity)]
fn retarget_frames(
    args: &Args,
    from: &Path,
    file: &mut rigpose::GltfFile,
    spec: Option<&FrameTimes>,
) -> Result<(Option<Vec<f32>>, Vec<rigpose::Pose>, Option<IkOutcome>), CliError> {
    let e = &args.edits;
    let bvh = super::motion::is_bvh(from);
    if !bvh && args.frame.is_some() {
        return Err(
            "--frame counts BVH frames; a glTF source takes --animation NAME --time T".into(),
        );
    }
    let skin = super::motion::chosen_skin(file, &args.model, e.skin.as_deref(), "to animate")?;
    let source = SourceSpec {
        from,
        animation: e.animation.as_deref(),
        pose: e.pose.as_deref(),
        map: None,
    };
    let load = args.load.options();
    // The source's frame of --frame, checked before the take is retargeted.
    let mut frame_time = None;
    let check = |motion: &rigpose::Motion, times: &[f32]| -> Result<(), CliError> {
        let Some(f) = args.frame else {
            return Ok(());
        };
        let native = motion.native_times();
        let t = *native.get(f).ok_or_else(|| -> CliError {
            format!(
                "--frame {f}: {} has {} frames (0 to {})",
                from.display(),
                native.len(),
                native.len().saturating_sub(1)
            )
            .into()
        })?;
        let (t0, t1) = (times[0], times[times.len() - 1]);
        if t < t0 - 1e-6 || t > t1 + 1e-6 {
            let range = args.retarget.range.as_deref();
            return Err(format!(
                "--frame {f}: {} at {t:.3} s is outside the {t0:.3} to {t1:.3} s retargeted{}",
                from.display(),
                range.map_or(String::new(), |r| format!(" (--range {r})"))
            )
            .into());
        }
        frame_time = Some(t);
        Ok(())
    };
    let done = args.retarget.retarget_checked(
        &args.model,
        file,
        skin,
        e.map_file(),
        source,
        &load,
        check,
    )?;
    let t0 = done.times[0];
    let name = rigpose::retarget::default_clip_name(from);
    let clip = done.clip(&name, &file.rig.skeleton);
    // Seconds of the source to seconds of the clip, which starts at the first time sampled.
    let clip_time = |t: f32| (t - t0).max(0.0);
    let single = match spec {
        Some(_) => None,
        None => Some(frame_time.or(e.time).unwrap_or(t0)),
    };
    drop(done);
    file.rig.animations.push(clip);
    // The model's own edits apply on top of the clip, as on the file `retarget` writes.
    let mut edits = e.clone();
    edits.pose = None;
    edits.animation = Some((file.rig.animations.len() - 1).to_string());
    match (spec, single) {
        (Some(spec), _) => {
            let spec = match spec {
                FrameTimes::List(times) => {
                    FrameTimes::List(times.iter().map(|&t| clip_time(t)).collect())
                }
                other => other.clone(),
            };
            edits.time = None;
            let (times, poses) = frame_poses(file, &edits, &args.frames, &spec)?;
            Ok((Some(times), poses, None))
        }
        (None, t) => {
            edits.time = Some(clip_time(t.unwrap_or(t0)));
            let (pose, ik) = edits.pose(file)?;
            Ok((None, vec![pose], ik))
        }
    }
}

/// Renders what `render` draws and writes it: one PNG, or the frames.
fn output(args: &Args, drawn: Drawn, options: &RenderOptions) -> Result<ExitCode, CliError> {
    main_thread_in_pool();
    match &drawn.times {
        Some(times) => write_frames(args, &drawn.rig, times, &drawn.poses, options),
        // One image: the rig is handed over, so that its bind-pose vertices are let go once
        // posed, before the frame's triangles are set up.
        None => finish(args, drawn.rig.into_owned(), &drawn.poses[0], options),
    }
}

/// Makes this (the main) thread one of the threads of rayon's global pool, which then starts
/// one thread fewer (none under `RAYON_NUM_THREADS=1`). Without it the main thread hands every
/// parallel pass to the pool and sleeps until it is done; as a worker it takes its share of
/// the bands itself, and the process starts, wakes and tears down one thread less: on the
/// 256×256 thumbnail of the sample, a thread spawn and its malloc arena's fresh pages out of a
/// process of about 10 ms. Output bytes do not change: every parallel pass of a render is a
/// pure function of its part, whatever thread runs it. Called once the model is loaded, so the
/// pool's other thread does not spin beside the load; it is an error only when the global pool
/// already exists, which then does the work as before.
fn main_thread_in_pool() {
    let _ = rayon::ThreadPoolBuilder::new()
        .use_current_thread()
        .build_global();
}

/// Renders `pose` of `rig` and writes the PNG.
fn finish(
    args: &Args,
    rig: rigpose::Rig,
    pose: &rigpose::Pose,
    options: &RenderOptions,
) -> Result<ExitCode, CliError> {
    let rendered =
        render_owned(rig, pose, options).map_err(|e| format!("{}: {e}", args.model.display()))?;
    for w in &rendered.warnings {
        warn(&format!("{}: {w}", args.model.display()));
    }
    write_png(&rendered.pixmap, &args.output)?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({}x{})",
            args.output.display(),
            options.width,
            options.height
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `OUT-000.png` … for frame `k` of `OUT.png`.
fn frame_path(output: &Path, k: usize) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = output
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "png".into());
    output.with_file_name(format!("{stem}-{k:03}.{ext}"))
}

/// Checks the output's extension against what is written.
fn check_frames_output(args: &Args) -> Result<(), CliError> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let ok = match ext.as_deref() {
        Some("gif") => args.gif,
        Some("apng") => args.apng,
        Some("png") => !args.gif,
        _ => false,
    };
    if ok {
        return Ok(());
    }
    let wanted = if args.gif {
        "a .gif file with --gif"
    } else if args.apng {
        "a .png or .apng file with --apng"
    } else {
        "a .png file"
    };
    Err(format!("{}: the output must be {wanted}", args.output.display()).into())
}

/// The grid of `render --sheet` for `frames` frames, refused when the sheet would be over the
/// size limit.
fn sheet_layout(
    args: &Args,
    frames: usize,
    options: &RenderOptions,
) -> Result<SheetLayout, CliError> {
    let layout = SheetLayout::for_frames(
        frames,
        args.columns.map(|c| c.min(u32::MAX as usize) as u32),
    );
    layout
        .sheet_size(options.width, options.height)
        .map_err(|e| format!("--sheet: {e}; use a smaller --size or fewer frames"))?;
    Ok(layout)
}

/// `render --frames/--times`: the clip's frames rendered in parallel, a bounded window at a
/// time, and written as they are rendered: one PNG a frame, a contact sheet, a GIF or an APNG;
/// all files or none (each is staged beside its target and renamed once every frame is done).
fn write_frames(
    args: &Args,
    rig: &rigpose::Rig,
    times: &[f32],
    poses: &[rigpose::Pose],
    options: &RenderOptions,
) -> Result<ExitCode, CliError> {
    let model = args.model.display().to_string();
    let framing = match args.framing {
        FramingArg::Clip => Framing::Clip,
        FramingArg::Frame => Framing::Frame,
        FramingArg::Follow => Framing::Follow,
    };
    let clip =
        ClipRender::new(rig, poses, options, framing).map_err(|e| format!("{model}: {e}"))?;
    let count = clip.len();
    let (width, height) = (options.width, options.height);
    let output = args.output.display();
    // Every frame draws around the same texture: each distinct warning is printed once.
    let mut warned = std::collections::BTreeSet::new();
    let mut on_warning = |_: usize, w: &rigpose::RenderWarning| {
        let w = w.to_string();
        if !warned.contains(&w) {
            warn(&format!("{model}: {w}"));
            warned.insert(w);
        }
    };
    let failed = |e: ClipOutputError| -> CliError {
        match e {
            ClipOutputError::Render { source, .. } => format!("{model}: {source}").into(),
            ClipOutputError::Png { frame, message } => format!(
                "{}: cannot encode the PNG: {message}",
                frame_path(&args.output, frame).display()
            )
            .into(),
            ClipOutputError::Output(e) => e.into(),
            e => format!("{output}: {}", ErrorChain(&e)).into(),
        }
    };
    let mut set = OutputSet::new();
    set.protect(&args.model);
    let written = if args.sheet {
        let layout = sheet_layout(args, count, options)?;
        let bg = match clip.options().background {
            Background::Solid(c) => c,
            // Only a clip of no frames keeps it unsettled: the light one, as for nothing drawn.
            Background::Contrast => Background::for_luminance(0.0),
        }
        .to_color_u8();
        let background = [bg.red(), bg.green(), bg.blue(), bg.alpha()];
        // Each cell is labelled with its frame's time (seconds into the clip).
        let labels: Vec<String> = if args.no_labels {
            Vec::new()
        } else {
            times
                .iter()
                .map(|&t| format!("{}s", frame_label(t)))
                .collect()
        };
        let sheet =
            render_sheet(&clip, layout, background, &labels, &mut on_warning).map_err(failed)?;
        set.stage(&args.output, &sheet.encode_png())?;
        format!(
            "{output} ({count} frames on a {}x{} sheet, {}x{})",
            layout.columns, layout.rows, sheet.width, sheet.height
        )
    } else if args.gif || args.apng {
        let delays = frame_delays_ms(times);
        let mut file = set.create(&args.output)?;
        let w = BufWriter::new(&mut file);
        if args.gif {
            write_gif(&clip, &delays, w, &mut on_warning)
                .map_err(failed)?
                .into_inner()
                .map_err(|e| format!("{output}: cannot write: {}", e.error()))?;
        } else {
            write_apng(&clip, &delays, w, &mut on_warning).map_err(failed)?;
        }
        set.add(file)?;
        format!("{output} ({count} frames, {width}x{height})")
    } else {
        stage_frame_pngs(
            &clip,
            &mut set,
            |k| frame_path(&args.output, k),
            &mut on_warning,
        )
        .map_err(failed)?;
        format!(
            "{} … {} ({count} frames, {width}x{height})",
            frame_path(&args.output, 0).display(),
            frame_path(&args.output, count - 1).display(),
        )
    };
    set.commit()?;
    if !args.quiet {
        eprintln!("wrote {written}");
    }
    Ok(ExitCode::SUCCESS)
}
