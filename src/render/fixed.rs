//! A camera fixed in the scene (eye, target, up, lens, near and far planes) and its one-line
//! text form, the form `render --camera` reads and golden PNGs record.
//!
//! The text is `;`-separated `key=value` items: `eye=X,Y,Z;target=X,Y,Z;up=X,Y,Z;fov=DEG;
//! near=N;far=F`, with `ortho=H` (the view's height in scene units) instead of `fov` for an
//! orthographic camera. `eye` and `target` are needed; `up` defaults to `0,1,0`, the lens to
//! `fov=30`, `near` to a thousandth of the eye–target distance (0 for orthographic), `far` to
//! none. Numbers are written as the shortest decimals that read back as the same `f32`, so a
//! camera survives the round trip through text bit for bit, and so does a render made with it.

use glam::{Vec2, Vec3};

use super::camera::Projection;

/// How a fixed camera projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lens {
    /// Perspective with this vertical field of view in degrees (more than 0, less than 180).
    Perspective {
        /// Vertical field of view in degrees.
        fov_deg: f32,
    },
    /// Orthographic, showing this height of the scene (scene units, more than 0).
    Orthographic {
        /// The height of the view, in scene units.
        height: f32,
    },
}

/// A camera placed in the scene: it looks from `eye` toward `target`, `up` tilting it (only
/// its part across the line of sight counts). The image's aspect ratio sets the width of the
/// view, as for every camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedCamera {
    /// Where the camera is.
    pub eye: Vec3,
    /// A point it looks at (the centre of the image).
    pub target: Vec3,
    /// Which way is up in the image.
    pub up: Vec3,
    /// The projection.
    pub lens: Lens,
    /// Distance of the near plane: nothing nearer is drawn (more than 0 for perspective,
    /// 0 or more for orthographic).
    pub near: f32,
    /// Distance of the far plane: nothing farther is drawn; `None` for no far plane.
    pub far: Option<f32>,
}

/// A fixed camera, or its text, that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FixedCameraError {
    /// An item that is not `key=value`.
    #[error("{0:?}: expected KEY=VALUE (eye=X,Y,Z;target=X,Y,Z;…)")]
    Item(String),
    /// A key the text does not have.
    #[error("unknown key {0:?} (eye, target, up, fov, ortho, near, far)")]
    Key(String),
    /// A key given twice.
    #[error("{0} is given twice")]
    Twice(&'static str),
    /// A value that is not what the key takes.
    #[error("{key}={value}: expected {expected}")]
    Value {
        /// The key.
        key: &'static str,
        /// The value as written.
        value: String,
        /// What it takes.
        expected: &'static str,
    },
    /// A key that must be given.
    #[error("{0} is missing")]
    Missing(&'static str),
    /// Values that together place no camera.
    #[error("{0}")]
    Geometry(&'static str),
}

/// The keys of the text, in the order they are written.
const KEYS: [&str; 7] = ["eye", "target", "up", "fov", "ortho", "near", "far"];

impl FixedCamera {
    /// The keyword of the PNG `tEXt` chunk that records the camera a golden was drawn with.
    pub const PNG_KEYWORD: &'static str = "rigpose:camera";

    /// A camera looking from `eye` at `target` with +Y up and the default near plane, no far
    /// plane.
    pub fn look_at(eye: Vec3, target: Vec3, lens: Lens) -> FixedCamera {
        FixedCamera {
            eye,
            target,
            up: Vec3::Y,
            lens,
            near: default_near(eye, target, lens),
            far: None,
        }
    }

    /// The unit direction the camera looks in.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize()
    }

    /// Checks that the camera can be used: finite values, a target apart from the eye, an up
    /// across the line of sight, a lens and planes in range.
    pub fn check(&self) -> Result<(), FixedCameraError> {
        let bad = |what| Err(FixedCameraError::Geometry(what));
        if !(self.eye.is_finite() && self.target.is_finite() && self.up.is_finite()) {
            return bad("eye, target and up must be finite");
        }
        let forward = self.forward();
        if !forward.is_finite() || self.target == self.eye {
            return bad("the target must lie apart from the eye");
        }
        if forward.cross(self.up.normalize_or_zero()).length() < 1e-3 {
            return bad("up must not lie along the line from the eye to the target");
        }
        match self.lens {
            Lens::Perspective { fov_deg } if !(fov_deg > 0.0 && fov_deg < 180.0) => {
                return bad("fov must be more than 0 and less than 180 degrees")
            }
            Lens::Orthographic { height } if !(height > 0.0 && height.is_finite()) => {
                return bad("ortho (the view's height) must be a finite number more than 0")
            }
            _ => {}
        }
        let perspective = matches!(self.lens, Lens::Perspective { .. });
        if !self.near.is_finite() || self.near < 0.0 || (perspective && self.near == 0.0) {
            return bad(if perspective {
                "near must be a finite number more than 0"
            } else {
                "near must be a finite number of 0 or more"
            });
        }
        if let Some(far) = self.far {
            if !(far > self.near && far.is_finite()) {
                return bad("far must be a finite number more than near");
            }
        }
        Ok(())
    }

    /// The camera as one line of text (see the module's documentation); [`FixedCamera::parse`]
    /// reads back the same camera.
    pub fn to_text(&self) -> String {
        let v = |p: Vec3| format!("{},{},{}", p.x, p.y, p.z);
        let lens = match self.lens {
            Lens::Perspective { fov_deg } => format!("fov={fov_deg}"),
            Lens::Orthographic { height } => format!("ortho={height}"),
        };
        let mut text = format!(
            "eye={};target={};up={};{lens};near={}",
            v(self.eye),
            v(self.target),
            v(self.up),
            self.near
        );
        if let Some(far) = self.far {
            text += &format!(";far={far}");
        }
        text
    }

    /// Reads a camera's text (see the module's documentation) and checks it.
    pub fn parse(text: &str) -> Result<FixedCamera, FixedCameraError> {
        let mut values: [Option<&str>; KEYS.len()] = [None; KEYS.len()];
        for item in text.split(';').map(str::trim).filter(|i| !i.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| FixedCameraError::Item(item.to_string()))?;
            let key = key.trim();
            let k = KEYS
                .iter()
                .position(|&k| k == key)
                .ok_or_else(|| FixedCameraError::Key(key.to_string()))?;
            if values[k].replace(value.trim()).is_some() {
                return Err(FixedCameraError::Twice(KEYS[k]));
            }
        }
        let [eye, target, up, fov, ortho, near, far] = values;
        let point = |key: &'static str, value: &str| -> Result<Vec3, FixedCameraError> {
            let bad = || FixedCameraError::Value {
                key,
                value: value.to_string(),
                expected: "three finite numbers X,Y,Z",
            };
            let n: Vec<f32> = value
                .split(',')
                .map(|x| x.trim().parse::<f32>().ok().filter(|x| x.is_finite()))
                .collect::<Option<_>>()
                .ok_or_else(bad)?;
            match n[..] {
                [x, y, z] => Ok(Vec3::new(x, y, z)),
                _ => Err(bad()),
            }
        };
        let number = |key: &'static str, value: &str| -> Result<f32, FixedCameraError> {
            value
                .parse::<f32>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| FixedCameraError::Value {
                    key,
                    value: value.to_string(),
                    expected: "a finite number",
                })
        };
        let eye = point("eye", eye.ok_or(FixedCameraError::Missing("eye"))?)?;
        let target = point("target", target.ok_or(FixedCameraError::Missing("target"))?)?;
        let up = up.map_or(Ok(Vec3::Y), |u| point("up", u))?;
        let lens = match (fov, ortho) {
            (Some(_), Some(_)) => {
                return Err(FixedCameraError::Geometry(
                    "fov and ortho cannot both be given",
                ))
            }
            (_, Some(h)) => Lens::Orthographic {
                height: number("ortho", h)?,
            },
            (f, None) => Lens::Perspective {
                fov_deg: f.map_or(Ok(Projection::DEFAULT_FOV_DEG), |f| number("fov", f))?,
            },
        };
        let camera = FixedCamera {
            eye,
            target,
            up,
            lens,
            near: match near {
                Some(n) => number("near", n)?,
                None => default_near(eye, target, lens),
            },
            far: far.map(|f| number("far", f)).transpose()?,
        };
        camera.check()?;
        Ok(camera)
    }

    /// Where world point `p` lands in a `width × height` image drawn by this camera: pixel
    /// coordinates, x to the right and y down from the image's top-left corner (pixel `(i, j)`
    /// spans `i..i+1`, `j..j+1`); `None` for a point not in front of the camera. Checked
    /// cameras only.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<Vec2> {
        let forward = self.forward();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        let d = p - self.eye;
        let depth = d.dot(forward);
        let half_h = match self.lens {
            Lens::Perspective { fov_deg } => {
                if depth <= 0.0 {
                    return None;
                }
                (fov_deg.to_radians() * 0.5).tan() * depth
            }
            Lens::Orthographic { height } => height * 0.5,
        };
        let aspect = width as f32 / height as f32;
        let (x, y) = (d.dot(right) / (half_h * aspect), d.dot(up) / half_h);
        Some(Vec2::new(
            (x * 0.5 + 0.5) * width as f32,
            (0.5 - y * 0.5) * height as f32,
        ))
    }
}

/// The near plane a camera gets when none is given: a thousandth of the eye–target distance
/// for perspective, 0 for orthographic.
fn default_near(eye: Vec3, target: Vec3, lens: Lens) -> f32 {
    match lens {
        Lens::Perspective { .. } => 1e-3 * eye.distance(target),
        Lens::Orthographic { .. } => 0.0,
    }
}

impl std::fmt::Display for FixedCamera {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(&self.to_text())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trips_bit_for_bit_and_defaults_fill_what_is_left_out() {
        let c = FixedCamera {
            eye: Vec3::new(0.1, 1.0 / 3.0, -7.123_457e-5),
            target: Vec3::new(1e-7, 0.9, 0.0),
            up: Vec3::new(0.0, 1.0, 0.25),
            lens: Lens::Perspective {
                fov_deg: 29.999_998,
            },
            near: 0.012_345_678,
            far: Some(12.5),
        };
        let text = c.to_text();
        assert_eq!(FixedCamera::parse(&text), Ok(c), "{text}");
        let o = FixedCamera::parse(" eye = 0,1,5 ; target=0,1,0;ortho=2.5; ").unwrap();
        assert_eq!(o.lens, Lens::Orthographic { height: 2.5 });
        assert_eq!((o.up, o.near, o.far), (Vec3::Y, 0.0, None));
        assert_eq!(FixedCamera::parse(&o.to_text()), Ok(o));
        let p = FixedCamera::parse("eye=0,0,4;target=0,0,0").unwrap();
        assert_eq!(p.lens, Lens::Perspective { fov_deg: 30.0 });
        assert!((p.near - 0.004).abs() < 1e-9, "{}", p.near);
    }

    #[test]
    fn bad_text_names_what_is_wrong() {
        for (text, needle) in [
            ("eye=0,0,1", "target is missing"),
            ("target=0,0,0", "eye is missing"),
            ("eye=0,0,1;target=0,0,0;fov=30;ortho=2", "cannot both"),
            ("eye=0,0,1;target=0,0,0;eye=1,1,1", "eye is given twice"),
            (
                "eye=0,0,1;target=0,0",
                "target=0,0: expected three finite numbers",
            ),
            ("eye=0,0,nan;target=0,0,0", "eye=0,0,nan: expected three"),
            ("eye=0,0,1;target=0,0,0;lens=2", "unknown key \"lens\""),
            ("eye=0,0,1;target", "\"target\": expected KEY=VALUE"),
            ("eye=0,0,1;target=0,0,1", "apart from the eye"),
            ("eye=0,0,1;target=0,0,0;up=0,0,2", "up must not lie along"),
            ("eye=0,0,1;target=0,0,0;fov=180", "fov must be more than 0"),
            (
                "eye=0,0,1;target=0,0,0;ortho=0",
                "ortho (the view's height)",
            ),
            (
                "eye=0,0,1;target=0,0,0;near=0",
                "near must be a finite number more than 0",
            ),
            ("eye=0,0,1;target=0,0,0;near=1;far=1", "far must be"),
            (
                "eye=0,0,1;target=0,0,0;far=x",
                "far=x: expected a finite number",
            ),
        ] {
            let e = FixedCamera::parse(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn projection_puts_the_target_in_the_centre_and_up_at_the_top() {
        for lens in [
            Lens::Perspective { fov_deg: 40.0 },
            Lens::Orthographic { height: 2.0 },
        ] {
            let c = FixedCamera::look_at(Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, 1.0, 0.0), lens);
            let centre = c.project(c.target, 100, 50).unwrap();
            assert!((centre - Vec2::new(50.0, 25.0)).length() < 1e-4, "{centre}");
            let above = c.project(Vec3::new(0.0, 1.5, 0.0), 100, 50).unwrap();
            let right = c.project(Vec3::new(0.5, 1.0, 0.0), 100, 50).unwrap();
            assert!(above.y < 25.0 && (above.x - 50.0).abs() < 1e-4, "{above}");
            assert!(right.x > 50.0 && (right.y - 25.0).abs() < 1e-4, "{right}");
            // Square pixels: a unit up and a unit right are as many pixels.
            assert!(((25.0 - above.y) - (right.x - 50.0)).abs() < 1e-3);
        }
        let c = FixedCamera::look_at(Vec3::Z, Vec3::ZERO, Lens::Perspective { fov_deg: 30.0 });
        assert_eq!(c.project(Vec3::new(0.0, 0.0, 2.0), 10, 10), None);
    }
}
