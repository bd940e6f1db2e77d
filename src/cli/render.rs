//! `rigpose render`: a PNG preview of a posed model; and the render options every command that
//! makes previews shares ([`RenderArgs`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args as ClapArgs, ValueEnum};
use tiny_skia::{Color, Pixmap};

use super::edits::PoseArgs;
use super::{warn, CliError};
use rigpose::load;
use rigpose::IkOutcome;
use rigpose::{render, CameraSpec, Marker, MarkerKind, Projection, RenderOptions, View};

/// A preset view, as the command line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ViewArg {
    /// From +Z, facing the character.
    Front,
    /// From -Z.
    Back,
    /// From -X.
    Left,
    /// From +X.
    Right,
    /// From above.
    Top,
    /// From the front-right, a little above (yaw 30, pitch 15).
    ThreeQuarter,
}

impl From<ViewArg> for View {
    fn from(v: ViewArg) -> View {
        match v {
            ViewArg::Front => View::Front,
            ViewArg::Back => View::Back,
            ViewArg::Left => View::Left,
            ViewArg::Right => View::Right,
            ViewArg::Top => View::Top,
            ViewArg::ThreeQuarter => View::ThreeQuarter,
        }
    }
}

/// Options of every command that renders previews.
#[derive(Debug, Clone, ClapArgs)]
pub struct RenderArgs {
    /// Image size in pixels [default: 512x512; thumbnails: 256x256].
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Preset view direction (glTF's front faces +Z) [default: three-quarter].
    #[arg(long, value_enum, value_name = "VIEW")]
    pub view: Option<ViewArg>,
    /// Camera yaw in degrees, from the front (+Z) toward the right (+X); replaces the view's.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub yaw: Option<f32>,
    /// Camera pitch in degrees above the horizon; replaces the view's.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub pitch: Option<f32>,
    /// Vertical field of view in degrees [default: 30].
    #[arg(long, value_name = "DEG")]
    pub fov: Option<f32>,
    /// Orthographic projection.
    #[arg(long, conflicts_with = "fov")]
    pub ortho: bool,
    /// Use camera N of the file (`cameras[N]`) instead of framing the character.
    #[arg(long, value_name = "N", conflicts_with_all = ["view", "yaw", "pitch", "fov", "ortho"])]
    pub camera: Option<usize>,
    /// Background colour [default: d3d3d3].
    #[arg(long, value_name = "RRGGBB|transparent")]
    pub background: Option<String>,
    /// Supersampling: N×N samples per pixel, 1 to 8.
    #[arg(long, value_name = "N", default_value_t = RenderOptions::DEFAULT_SSAA)]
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
    /// The checked render options; `default_size` applies when `--size` is not given.
    pub fn to_options(&self, default_size: (u32, u32)) -> Result<RenderOptions, CliError> {
        let (width, height) = match &self.size {
            Some(s) => parse_size(s)?,
            None => default_size,
        };
        let camera = match self.camera {
            Some(n) => CameraSpec::File(n),
            None => {
                let (yaw, pitch) =
                    View::from(self.view.unwrap_or(ViewArg::ThreeQuarter)).yaw_pitch_deg();
                let fov_deg = self.fov.unwrap_or(Projection::DEFAULT_FOV_DEG);
                if !(fov_deg > 0.0 && fov_deg < 180.0) {
                    return Err(format!("--fov {fov_deg}: the field of view must be more than 0 and less than 180 degrees").into());
                }
                for (option, value) in [("--yaw", self.yaw), ("--pitch", self.pitch)] {
                    if value.is_some_and(|v| !v.is_finite()) {
                        return Err(format!("{option}: the angle must be finite").into());
                    }
                }
                CameraSpec::Orbit {
                    yaw_deg: self.yaw.unwrap_or(yaw),
                    pitch_deg: self.pitch.unwrap_or(pitch),
                    projection: if self.ortho {
                        Projection::Orthographic
                    } else {
                        Projection::Perspective { fov_deg }
                    },
                }
            }
        };
        if !(1..=RenderOptions::MAX_SSAA).contains(&self.ssaa) {
            return Err(format!(
                "--ssaa {}: expected 1 to {}",
                self.ssaa,
                RenderOptions::MAX_SSAA
            )
            .into());
        }
        let background = match &self.background {
            Some(s) => parse_background(s)?,
            None => RenderOptions::default_background(),
        };
        let options = RenderOptions {
            width,
            height,
            camera,
            background,
            ssaa: self.ssaa,
            skeleton: self.skeleton,
            grid: self.grid,
            ..RenderOptions::default()
        };
        options.validate()?;
        Ok(options)
    }
}

/// Parses `WxH`.
fn parse_size(text: &str) -> Result<(u32, u32), CliError> {
    let bad = || {
        CliError::from(format!(
            "--size {text}: expected WIDTHxHEIGHT in pixels, e.g. 512x512"
        ))
    };
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(1..=RenderOptions::MAX_SIZE).contains(&w) || !(1..=RenderOptions::MAX_SIZE).contains(&h) {
        return Err(format!(
            "--size {text}: each side must be 1 to {} pixels",
            RenderOptions::MAX_SIZE
        )
        .into());
    }
    Ok((w, h))
}

/// Parses `RRGGBB` (optionally with `#`, or `RRGGBBAA`) or `transparent`.
fn parse_background(text: &str) -> Result<Color, CliError> {
    if text.eq_ignore_ascii_case("transparent") {
        return Ok(Color::TRANSPARENT);
    }
    let hex = text.strip_prefix('#').unwrap_or(text);
    let bad = || {
        CliError::from(format!(
            "--background {text}: expected RRGGBB, RRGGBBAA or transparent"
        ))
    };
    if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    let alpha = if hex.len() == 8 { byte(6)? } else { 255 };
    Ok(Color::from_rgba8(byte(0)?, byte(2)?, byte(4)?, alpha))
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
        let reached = r.error <= tol;
        markers.push(Marker {
            position: t.position,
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
    let options = args.render.to_options((512, 512))?;
    let file = load(&args.model)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_backgrounds_parse_or_are_refused() {
        assert_eq!(parse_size("256x128").unwrap(), (256, 128));
        assert_eq!(parse_size("8192X1").unwrap(), (8192, 1));
        for bad in ["0x0", "8193x8", "512", "ax5", "-1x5", "5x"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        assert_eq!(
            parse_background("#ff8000").unwrap(),
            Color::from_rgba8(255, 128, 0, 255)
        );
        assert_eq!(parse_background("Transparent").unwrap(), Color::TRANSPARENT);
        assert_eq!(
            parse_background("00000080").unwrap(),
            Color::from_rgba8(0, 0, 0, 128)
        );
        for bad in ["fff", "gg0000", "ff00001", ""] {
            assert!(parse_background(bad).is_err(), "{bad}");
        }
    }
}
