//! `rigpose render`: a PNG preview of a posed model; and the render options every command that
//! makes previews shares ([`RenderArgs`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args as ClapArgs;
use tiny_skia::{Color, Pixmap};

use super::args::{self, ProjectionArg, ViewArg};
use super::edits::PoseArgs;
use super::{warn, CliError};
use rigpose::load_with;
use rigpose::IkOutcome;
use rigpose::{render, CameraSpec, Marker, MarkerKind, Projection, RenderOptions, View};

/// Options of every command that renders previews.
#[derive(Debug, Clone, ClapArgs)]
pub struct RenderArgs {
    /// Image size in pixels, each side 1 to 8192 [default: 512x512; thumbnails: 256x256].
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
    /// Use camera N of the file (`cameras[N]`) instead of framing the character.
    #[arg(long, value_name = "N", conflicts_with_all = ["view", "yaw", "pitch", "fov", "ortho", "projection"])]
    pub camera: Option<usize>,
    /// Background colour [default: d3d3d3].
    #[arg(long, value_name = "RRGGBB|transparent", value_parser = args::background)]
    pub background: Option<Color>,
    /// Supersampling: N×N samples per pixel, 1 to 8.
    #[arg(long, value_name = "N", default_value_t = RenderOptions::DEFAULT_SSAA, value_parser = args::ssaa)]
    pub ssaa: u32,
    /// Draw the skeleton: bones as lines, joints as dots.
    #[arg(long)]
    pub skeleton: bool,
    /// Draw a ground grid under the character.
    #[arg(long)]
    pub grid: bool,
    /// Mark IK targets (rings) and the positions reached (dots).
    #[arg(long)]
    pub targets: bool,
}

impl RenderArgs {
    /// The render options; `default_size` is the side of the image when `--size` is not given.
    pub fn to_options(&self, default_size: u32) -> Result<RenderOptions, CliError> {
        let (width, height) = self.size.unwrap_or((default_size, default_size));
        let camera = match self.camera {
            Some(n) => CameraSpec::File(n),
            None => {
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
            ..RenderOptions::default()
        };
        // Every field was checked while parsing; this is the library's own last word.
        options.validate()?;
        Ok(options)
    }
}

/// Encodes `pixmap` as PNG and writes it atomically to `path`.
pub fn write_png(pixmap: &Pixmap, path: &Path) -> Result<(), CliError> {
    let bytes = pixmap
        .encode_png()
        .map_err(|e| format!("{}: cannot encode the PNG: {e}", path.display()))?;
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

/// Markers for an IK solve: each target as a ring, the position reached as a dot (green when
/// within tolerance, red when not).
pub fn ik_markers(outcome: &IkOutcome) -> Vec<Marker> {
    let tol = outcome.tolerance();
    let mut markers = Vec::new();
    for (t, r) in outcome
        .problem
        .targets()
        .iter()
        .zip(&outcome.report.targets)
    {
        // Goals without a position (rotations, aims) have no point to mark.
        let (Some(goal), Some(error)) = (t.position, r.error) else {
            continue;
        };
        let reached = error <= tol;
        markers.push(Marker {
            position: goal,
            color: Color::from_rgba8(40, 90, 220, 255),
            kind: MarkerKind::Target,
        });
        let color = if reached {
            Color::from_rgba8(30, 160, 60, 255)
        } else {
            Color::from_rgba8(220, 40, 40, 255)
        };
        markers.push(Marker {
            position: r.achieved,
            color,
            kind: MarkerKind::Achieved,
        });
    }
    markers
}

/// Arguments of `rigpose render`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    #[command(flatten)]
    pub edits: PoseArgs,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
    /// Output image (.png).
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub render: RenderArgs,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `rigpose render`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    check_png_path(&args.output)?;
    let options = args.render.to_options(RenderOptions::DEFAULT_SIZE)?;
    let file = load_with(&args.model, &args.load.options())?;
    for w in &file.warnings {
        warn(w);
    }
    let (pose, ik) = args.edits.pose(&file)?;
    let mut options = options;
    if args.render.targets {
        options.markers = ik.as_ref().map(ik_markers).unwrap_or_default();
    }
    let rendered =
        render(&file.rig, &pose, &options).map_err(|e| format!("{}: {e}", args.model.display()))?;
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
