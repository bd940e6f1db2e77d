//! An image case's camera: the `framing` and `camera` keys.
//!
//! By default a golden owns its camera: `--bless` frames the character once (a clip's frames
//! around the whole clip) and records the camera in the PNG, and every later run draws with
//! that camera, so a character that grows, shrinks or moves fails instead of being framed
//! again. `framing = "frame"` frames each frame of a clip on its own (still recorded);
//! `framing = "auto"` frames every render anew and records nothing (what `check` did before
//! goldens recorded cameras). A `camera` table places the camera itself:
//!
//! ```toml
//! camera = { eye = [0.5, 1.2, 4], target = [0, 0.9, 0], up = [0, 1, 0], fov = 30 }
//! camera = { eye = [0, 1, 10], target = [0, 1, 0], ortho = 2.2 }   # view 2.2 units high
//! ```

use serde::Deserialize;

use super::settings::{CaseSettings, SettingsError};
use crate::render::{FixedCamera, Lens, Projection};

/// A `camera` table as written.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraTable {
    /// Where the camera is, `[x, y, z]`.
    pub eye: Vec<f32>,
    /// What it looks at, `[x, y, z]`.
    pub target: Vec<f32>,
    /// Up in the image (default `[0, 1, 0]`).
    pub up: Option<Vec<f32>>,
    /// Perspective field of view in degrees (default 30).
    pub fov: Option<f32>,
    /// Orthographic: the height of the view in scene units.
    pub ortho: Option<f32>,
    /// Distance of the near plane.
    pub near: Option<f32>,
    /// Distance of the far plane.
    pub far: Option<f32>,
}

/// How an image case's camera is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CaseFraming {
    /// Framed once at bless around the pose (a clip's frames: around the whole clip), and
    /// recorded in the golden.
    Clip,
    /// Each frame framed on its own at bless, and recorded in its golden.
    Frame,
    /// Framed at every render; nothing recorded.
    Auto,
}

/// Where an image case's camera comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CaseCamera {
    /// Framed by the renderer as `CaseFraming` says.
    Framed(CaseFraming),
    /// Placed by the manifest.
    Fixed(FixedCamera),
}

impl CameraTable {
    fn to_camera(&self) -> Result<FixedCamera, SettingsError> {
        let point = |key: &str, v: &[f32]| match v {
            [x, y, z] => Ok(glam::Vec3::new(*x, *y, *z)),
            _ => Err(SettingsError::Camera(format!(
                "{key} must be [x, y, z]: three numbers, not {}",
                v.len()
            ))),
        };
        let lens = match (self.fov, self.ortho) {
            (Some(_), Some(_)) => {
                return Err(SettingsError::Camera(
                    "fov and ortho cannot both be given".into(),
                ))
            }
            (_, Some(height)) => Lens::Orthographic { height },
            (fov, None) => Lens::Perspective {
                fov_deg: fov.unwrap_or(Projection::DEFAULT_FOV_DEG),
            },
        };
        let mut camera = FixedCamera::look_at(
            point("eye", &self.eye)?,
            point("target", &self.target)?,
            lens,
        );
        if let Some(up) = &self.up {
            camera.up = point("up", up)?;
        }
        if let Some(near) = self.near {
            camera.near = near;
        }
        camera.far = self.far;
        camera
            .check()
            .map_err(|e| SettingsError::Camera(e.to_string()))?;
        Ok(camera)
    }
}

/// The camera of one level of settings (a case, or the defaults), `None` when it says nothing.
fn level(s: &CaseSettings) -> Result<Option<CaseCamera>, SettingsError> {
    if let Some(table) = &s.camera {
        if s.framing.is_some() {
            return Err(SettingsError::Framing(
                "a camera table places the camera itself; leave out framing".into(),
            ));
        }
        let replaced = [
            ("view", s.view.is_some()),
            ("fov", s.fov.is_some()),
            ("ortho", s.ortho.is_some()),
        ];
        if let Some((key, _)) = replaced.iter().find(|(_, set)| *set) {
            return Err(SettingsError::Camera(format!(
                "the table places the camera; leave out {key} (give fov or ortho in the table)"
            )));
        }
        return Ok(Some(CaseCamera::Fixed(table.to_camera()?)));
    }
    let framing = match s.framing.as_deref() {
        None => return Ok(None),
        Some("clip") => CaseFraming::Clip,
        Some("frame") => CaseFraming::Frame,
        Some("auto") => CaseFraming::Auto,
        Some(other) => {
            return Err(SettingsError::Framing(format!(
                "unknown framing {other:?} (clip, frame, auto)"
            )))
        }
    };
    Ok(Some(CaseCamera::Framed(framing)))
}

/// The camera of a case: its own `camera` or `framing`, else the defaults', else framed once
/// and recorded (`clip`).
pub(crate) fn case_camera(
    defaults: &CaseSettings,
    case: &CaseSettings,
) -> Result<CaseCamera, SettingsError> {
    // Both levels are checked, so a bad default is refused whatever the cases say.
    let (defaults, case) = (level(defaults)?, level(case)?);
    Ok(case
        .or(defaults)
        .unwrap_or(CaseCamera::Framed(CaseFraming::Clip)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> CaseSettings {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn a_case_key_wins_over_the_defaults_and_bad_tables_are_refused() {
        let none = CaseSettings::default();
        assert_eq!(
            case_camera(&none, &none),
            Ok(CaseCamera::Framed(CaseFraming::Clip))
        );
        let auto = table("framing = \"auto\"");
        let fixed = table("camera = { eye = [0, 1, 4], target = [0, 1, 0], ortho = 2 }");
        assert_eq!(
            case_camera(&auto, &none),
            Ok(CaseCamera::Framed(CaseFraming::Auto))
        );
        let Ok(CaseCamera::Fixed(c)) = case_camera(&auto, &fixed) else {
            panic!("the case's camera wins");
        };
        assert_eq!(c.lens, Lens::Orthographic { height: 2.0 });
        assert_eq!(c.eye, glam::Vec3::new(0.0, 1.0, 4.0));
        assert_eq!(
            case_camera(&fixed, &table("framing = \"frame\"")),
            Ok(CaseCamera::Framed(CaseFraming::Frame))
        );
        for (text, needle) in [
            ("framing = \"tight\"", "unknown framing \"tight\""),
            (
                "framing = \"auto\"\ncamera = { eye = [0, 1, 4], target = [0, 1, 0] }",
                "leave out framing",
            ),
            (
                "view = \"front\"\ncamera = { eye = [0, 1, 4], target = [0, 1, 0] }",
                "leave out view",
            ),
            (
                "camera = { eye = [0, 1], target = [0, 1, 0] }",
                "eye must be [x, y, z]",
            ),
            (
                "camera = { eye = [0, 1, 0], target = [0, 1, 0] }",
                "apart from the eye",
            ),
            (
                "camera = { eye = [0, 1, 4], target = [0, 1, 0], fov = 30, ortho = 1 }",
                "cannot both",
            ),
        ] {
            let e = case_camera(&none, &table(text)).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
            let e = case_camera(&table(text), &none).unwrap_err().to_string();
            assert!(e.contains(needle), "defaults {text}: {e}");
        }
    }
}
