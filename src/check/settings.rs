//! A case's render options and tolerance: its own settings over the manifest's defaults.

use serde::Deserialize;

use crate::image::diff::{DiffOptions, Tolerance, ToleranceError};
use crate::render::RenderError;
use crate::render::{CameraSpec, Projection, RenderOptions, View};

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
    /// A pixel counts only when a channel differs by more than this (0 to 255; default 0).
    pub max_channel_delta: Option<i64>,
    /// Draw the skeleton.
    pub skeleton: Option<bool>,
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
    /// A channel delta outside 0 to 255.
    #[error("max_channel_delta {0} must be a whole number from 0 to 255")]
    ChannelDelta(i64),
}

impl SettingsError {
    /// The manifest key the problem is about.
    pub fn key(&self) -> &'static str {
        match self {
            SettingsError::Size(_) => "size",
            SettingsError::View(_) => "view",
            SettingsError::Render(RenderError::Size { .. }) => "size",
            SettingsError::Render(RenderError::Ssaa(_)) => "ssaa",
            SettingsError::Render(_) => "fov",
            SettingsError::Tolerance(ToleranceError::Threshold(_)) => "threshold",
            SettingsError::Tolerance(ToleranceError::Percent(_)) => "max_diff_percent",
            SettingsError::ChannelDelta(_) => "max_channel_delta",
        }
    }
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
    let channel = case
        .max_channel_delta
        .or(defaults.max_channel_delta)
        .unwrap_or(0);
    let max_channel_delta =
        u8::try_from(channel).map_err(|_| SettingsError::ChannelDelta(channel))?;
    let tolerance = Tolerance {
        options: DiffOptions {
            threshold,
            include_aa: case.include_aa.or(defaults.include_aa).unwrap_or(false),
            max_channel_delta,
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
