//! Cameras: where the preview looks from, how it projects, and automatic framing.
//!
//! An orbit camera is a yaw and a pitch around the character (glTF's front faces +Z, +Y is up).
//! For that fixed view direction the framing solves exactly for the camera position that fits
//! every posed vertex into the frustum shrunk by the margin: per image axis, the two planes of
//! the frustum through the extreme points meet at the tightest apex, so the character fills the
//! image as much as its silhouette allows (a bounding sphere would leave a thin figure small).
//! Orthographic framing centres the extents of the projected points.
//!
//! A camera from the file uses its node's world transform (scale removed) and its projection;
//! the image's aspect ratio wins over the file's `aspectRatio`, so the picture is never
//! stretched, and the far plane is ignored (depth needs no far plane, see [`super::raster`]).
//!
//! A fixed camera ([`FixedCamera`]) is placed as given, whatever is drawn: what a golden
//! records, so a character that grows or moves shows it. Every camera reports itself as a
//! fixed camera ([`Camera::fixed`]), the one [`super::Rendered::camera`] returns.
//!
//! Clip coordinates are `(x, y, d, w)`: `x/w` and `y/w` in [-1, 1] span the image, `d` is the
//! distance in front of the camera (what the near plane clips), `w = d` for perspective and 1 for
//! orthographic projections.

use glam::{Affine3A, Mat3A, Quat, Vec3, Vec4};
use rayon::prelude::*;

use crate::model::pose::WorldTransforms;
use crate::model::rig::{CameraProjection, Rig};

use super::error::RenderError;
use super::fixed::{FixedCamera, Lens};

/// A preset view direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// From +Z, looking at the character's front.
    Front,
    /// From -Z.
    Back,
    /// From -X (the viewer's left in the front view; the character's right side).
    Left,
    /// From +X (the viewer's right in the front view; the character's left side).
    Right,
    /// From +Y, looking down, the character's front toward the bottom of the image.
    Top,
    /// From the front-right and a little above: yaw 30°, pitch 15°.
    ThreeQuarter,
}

impl View {
    /// Every view, in documentation order.
    pub const ALL: [View; 6] = [
        View::Front,
        View::Back,
        View::Left,
        View::Right,
        View::Top,
        View::ThreeQuarter,
    ];

    /// The name used on the command line and in manifests, such as `three-quarter`.
    pub fn name(self) -> &'static str {
        match self {
            View::Front => "front",
            View::Back => "back",
            View::Left => "left",
            View::Right => "right",
            View::Top => "top",
            View::ThreeQuarter => "three-quarter",
        }
    }

    /// Parses a view's name.
    pub fn from_name(name: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.name() == name)
    }

    /// The view's (yaw, pitch) in degrees: yaw turns the camera from +Z toward +X around +Y,
    /// pitch raises it above the horizon.
    pub fn yaw_pitch_deg(self) -> (f32, f32) {
        match self {
            View::Front => (0.0, 0.0),
            View::Back => (180.0, 0.0),
            View::Left => (-90.0, 0.0),
            View::Right => (90.0, 0.0),
            View::Top => (0.0, 90.0),
            View::ThreeQuarter => (30.0, 15.0),
        }
    }
}

/// How an orbit camera projects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with this vertical field of view in degrees (more than 0, less than 180).
    Perspective {
        /// Vertical field of view in degrees.
        fov_deg: f32,
    },
    /// Orthographic (parallel) projection.
    Orthographic,
}

/// Which camera renders the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraSpec {
    /// A camera orbiting the character, framed automatically on the posed geometry.
    Orbit {
        /// Degrees from +Z toward +X around +Y.
        yaw_deg: f32,
        /// Degrees above the horizon (90 looks straight down).
        pitch_deg: f32,
        /// The projection.
        projection: Projection,
    },
    /// Camera `n` of the file (`cameras[n]`), placed by the first node that uses it.
    File(usize),
    /// A camera placed in the scene, whatever is drawn.
    Fixed(FixedCamera),
}

impl Projection {
    /// The default perspective field of view, degrees.
    pub const DEFAULT_FOV_DEG: f32 = 30.0;
}

impl CameraSpec {
    /// An orbit camera from a preset view.
    pub fn view(view: View, projection: Projection) -> CameraSpec {
        let (yaw_deg, pitch_deg) = view.yaw_pitch_deg();
        CameraSpec::Orbit {
            yaw_deg,
            pitch_deg,
            projection,
        }
    }
}

impl CameraSpec {
    /// Whether `fixed` could be this camera: for an orbit, the same projection (and field of
    /// view) looking in the orbit's direction with its up (within 0.05°), wherever it stands;
    /// for a fixed camera, that camera. A file's camera agrees with none.
    pub fn agrees_with(&self, fixed: &FixedCamera) -> bool {
        match *self {
            CameraSpec::Orbit {
                yaw_deg,
                pitch_deg,
                projection,
            } => {
                let lens_agrees = match (projection, fixed.lens) {
                    (Projection::Perspective { fov_deg }, Lens::Perspective { fov_deg: f }) => {
                        (fov_deg - f).abs() <= 1e-4 * fov_deg
                    }
                    (Projection::Orthographic, Lens::Orthographic { .. }) => true,
                    _ => false,
                };
                let rotation = orbit_rotation(yaw_deg, pitch_deg);
                let forward = fixed.forward();
                let up = forward.cross(fixed.up).normalize().cross(forward);
                let close = |a: Vec3, b: Vec3| a.dot(b) >= 0.05f32.to_radians().cos();
                lens_agrees
                    && close(forward, -Vec3::from(rotation.z_axis))
                    && close(up, Vec3::from(rotation.y_axis))
            }
            CameraSpec::File(_) => false,
            CameraSpec::Fixed(f) => f == *fixed,
        }
    }
}

/// The rotation `world_from_camera` of an orbit camera: on +Z looking at -Z, raised by pitch,
/// turned by yaw.
fn orbit_rotation(yaw_deg: f32, pitch_deg: f32) -> Mat3A {
    Mat3A::from_quat(
        Quat::from_rotation_y(yaw_deg.to_radians())
            * Quat::from_rotation_x(-pitch_deg.to_radians()),
    )
}

/// The key light's direction toward the light in camera space: above and to the left of the
/// camera, so forms read without the flatness of a pure headlight.
const KEY_LIGHT_CAMERA: Vec3 = Vec3::new(-0.35, 0.45, 1.0);

/// The rim light's direction toward the light in camera space: behind the character, above it
/// and to the right (across from the key), so the silhouette's upper edges catch a rim that
/// parts the figure from the background.
const RIM_LIGHT_CAMERA: Vec3 = Vec3::new(0.45, 0.75, -1.0);

/// A camera ready to project world points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Camera {
    /// `camera_from_world`, rigid; the camera looks down its -Z with +Y up.
    camera_from_world: Affine3A,
    /// Clip x = camera x · `scale.x` (and y likewise).
    scale: [f32; 2],
    /// Whether `w = d` (perspective) rather than 1.
    pub perspective: bool,
    /// Distance of the near plane.
    pub near: f32,
    /// Distance of the far plane (infinite for none).
    pub far: f32,
    /// Unit direction toward the key light, in world space.
    pub light: Vec3,
    /// Unit direction toward the rim light, in world space.
    pub rim: Vec3,
    /// The camera as a fixed camera: what drew the image, to record or draw again.
    pub fixed: FixedCamera,
}

impl Camera {
    /// Builds the camera of `spec` for an image of `aspect` = width / height; `points` are the
    /// world positions to frame (orbit cameras; the finite ones of the lists, in order),
    /// `margin` the fraction of the image left free on each side.
    pub fn new(
        spec: &CameraSpec,
        rig: &Rig,
        world: &WorldTransforms,
        points: &[&[Vec3]],
        aspect: f32,
        margin: f32,
    ) -> Result<Camera, RenderError> {
        match *spec {
            CameraSpec::Orbit {
                yaw_deg,
                pitch_deg,
                projection,
            } => Ok(orbit_framing(
                yaw_deg, pitch_deg, projection, points, aspect, margin,
            )),
            CameraSpec::File(index) => from_file(rig, world, index, aspect),
            CameraSpec::Fixed(fixed) => {
                fixed.check().map_err(|e| RenderError::Fixed(Box::new(e)))?;
                Ok(placed(&fixed, aspect))
            }
        }
    }

    /// The clip coordinates `(x, y, d, w)` of world point `p`.
    #[inline]
    pub fn clip(&self, p: Vec3) -> Vec4 {
        let c = self.camera_from_world.transform_point3(p);
        let d = -c.z;
        let w = if self.perspective { d } else { 1.0 };
        Vec4::new(c.x * self.scale[0], c.y * self.scale[1], d, w)
    }
}

fn with_light(
    camera_from_world: Affine3A,
    scale: [f32; 2],
    perspective: bool,
    near: f32,
    fixed: FixedCamera,
) -> Camera {
    let world_from_camera = camera_from_world.matrix3.transpose();
    Camera {
        camera_from_world,
        scale,
        perspective,
        near,
        far: f32::INFINITY,
        light: (world_from_camera * KEY_LIGHT_CAMERA.normalize()).normalize(),
        rim: (world_from_camera * RIM_LIGHT_CAMERA.normalize()).normalize(),
        fixed,
    }
}

/// A rigid `world_from_camera` as the fixed camera at its origin looking down its -Z, the
/// target `distance` ahead.
fn as_fixed(world_from_camera: &Affine3A, distance: f32, lens: Lens, near: f32) -> FixedCamera {
    let eye = Vec3::from(world_from_camera.translation);
    let forward = -Vec3::from(world_from_camera.matrix3.z_axis);
    FixedCamera {
        eye,
        target: eye + forward * distance,
        up: Vec3::from(world_from_camera.matrix3.y_axis),
        lens,
        near,
        far: None,
    }
}

/// The camera `fixed` places (checked), for an image of `aspect` = width / height.
fn placed(fixed: &FixedCamera, aspect: f32) -> Camera {
    let forward = fixed.forward();
    let right = forward.cross(fixed.up).normalize();
    let up = right.cross(forward);
    let world_from_camera =
        Affine3A::from_mat3_translation(glam::Mat3::from_cols(right, up, -forward), fixed.eye);
    let (half_h, perspective) = match fixed.lens {
        Lens::Perspective { fov_deg } => ((fov_deg.to_radians() * 0.5).tan(), true),
        Lens::Orthographic { height } => (height * 0.5, false),
    };
    let mut camera = with_light(
        world_from_camera.inverse(),
        [1.0 / (half_h * aspect), 1.0 / half_h],
        perspective,
        fixed.near,
        *fixed,
    );
    camera.far = fixed.far.unwrap_or(f32::INFINITY);
    camera
}

/// Points per task of the framing's passes.
const FRAMING_CHUNK: usize = 16 * 1024;

/// The finite points of `points` (in order) folded with `fold` from `init`, in parallel: each
/// chunk of [`FRAMING_CHUNK`] points is folded from `init`, and the chunks' results are
/// combined into the running one in their order. For the minima, maxima and counts the framing
/// takes, that is the sequential fold's value on any number of threads (the chunks do not
/// depend on the thread count, and the combination never reorders).
fn fold_finite<A: Copy + Send + Sync>(
    points: &[&[Vec3]],
    init: A,
    fold: impl Fn(A, Vec3) -> A + Sync,
    combine: impl Fn(A, A) -> A,
) -> A {
    let mut acc = init;
    for list in points {
        let chunks: Vec<A> = list
            .par_chunks(FRAMING_CHUNK)
            .map(|c| {
                c.iter()
                    .filter(|p| p.is_finite())
                    .fold(init, |a, &p| fold(a, p))
            })
            .collect();
        acc = chunks.into_iter().fold(acc, &combine);
    }
    acc
}

/// The orbit camera framing the finite points of `points`.
#[cfg(test)]
fn orbit(
    yaw_deg: f32,
    pitch_deg: f32,
    projection: Projection,
    points: &[Vec3],
    aspect: f32,
    margin: f32,
) -> Camera {
    orbit_framing(yaw_deg, pitch_deg, projection, &[points], aspect, margin)
}

fn orbit_framing(
    yaw_deg: f32,
    pitch_deg: f32,
    projection: Projection,
    points: &[&[Vec3]],
    aspect: f32,
    margin: f32,
) -> Camera {
    let rotation = orbit_rotation(yaw_deg, pitch_deg);
    let to_camera_axes = rotation.transpose();
    let fill = 1.0 - 2.0 * margin;
    // The perspective fit's slopes (per image axis, the frustum's shrunk by the margin).
    let slopes = match projection {
        Projection::Perspective { fov_deg } => {
            let ty = (fov_deg.to_radians() * 0.5).tan();
            Some((ty * aspect, ty))
        }
        Projection::Orthographic => None,
    };
    let (ftx, fty) = slopes.map_or((1.0, 1.0), |(tx, ty)| (tx * fill, ty * fill));
    // One pass over the points in the camera's axes (origin not yet chosen): their extents,
    // their count and, for perspective, both axes' apex fits (below).
    #[derive(Clone, Copy)]
    struct Extents {
        lo: Vec3,
        hi: Vec3,
        n: usize,
        fit_x: (f32, f32),
        fit_y: (f32, f32),
    }
    let perspective = slopes.is_some();
    let extents = fold_finite(
        points,
        Extents {
            lo: Vec3::splat(f32::MAX),
            hi: Vec3::splat(f32::MIN),
            n: 0,
            fit_x: (f32::MIN, f32::MIN),
            fit_y: (f32::MIN, f32::MIN),
        },
        |e, p| {
            let p = to_camera_axes * p;
            let (fit_x, fit_y) = if perspective {
                (
                    (
                        e.fit_x.0.max(p.z + p.x / ftx),
                        e.fit_x.1.max(p.z - p.x / ftx),
                    ),
                    (
                        e.fit_y.0.max(p.z + p.y / fty),
                        e.fit_y.1.max(p.z - p.y / fty),
                    ),
                )
            } else {
                (e.fit_x, e.fit_y)
            };
            Extents {
                lo: e.lo.min(p),
                hi: e.hi.max(p),
                n: e.n + 1,
                fit_x,
                fit_y,
            }
        },
        |a, b| Extents {
            lo: a.lo.min(b.lo),
            hi: a.hi.max(b.hi),
            n: a.n + b.n,
            fit_x: (a.fit_x.0.max(b.fit_x.0), a.fit_x.1.max(b.fit_x.1)),
            fit_y: (a.fit_y.0.max(b.fit_y.0), a.fit_y.1.max(b.fit_y.1)),
        },
    );
    let (lo, hi) = if extents.n == 0 {
        (Vec3::splat(-0.5), Vec3::splat(0.5))
    } else {
        (extents.lo, extents.hi)
    };
    let size = (hi - lo).max_element();
    let size = if size > 0.0 && size.is_finite() {
        size
    } else {
        1.0
    };
    let (eye, scale, perspective, near, lens) = match projection {
        Projection::Perspective { fov_deg } => {
            let (tx, ty) = slopes.expect("a perspective projection's slopes");
            // Per axis: the apex c with |p - c| <= t·(c_z - p_z) for every point, lowest c_z.
            let fit = |t: f32, (a, b): (f32, f32)| ((a + b) * 0.5, t * (a - b) * 0.5);
            let (zx, cx) = fit(ftx, extents.fit_x);
            let (zy, cy) = fit(fty, extents.fit_y);
            // Never closer than a little in front of the nearest point (a degenerate point set).
            let cz = zx.max(zy).max(hi.z + 0.05 * size);
            let nearest = fold_finite(
                points,
                f32::MAX,
                |m, p| m.min(cz - (to_camera_axes * p).z),
                f32::min,
            );
            let near = (0.5 * nearest).max(1e-4 * size);
            let lens = Lens::Perspective { fov_deg };
            (
                Vec3::new(cx, cy, cz),
                [1.0 / tx, 1.0 / ty],
                true,
                near,
                lens,
            )
        }
        Projection::Orthographic => {
            let half = (hi - lo) * 0.5;
            let half_h = half.y.max(half.x / aspect).max(1e-3 * size) / fill;
            let centre = (lo + hi) * 0.5;
            let eye = Vec3::new(centre.x, centre.y, hi.z + size);
            let lens = Lens::Orthographic {
                height: 2.0 * half_h,
            };
            (
                eye,
                [1.0 / (half_h * aspect), 1.0 / half_h],
                false,
                0.5 * size,
                lens,
            )
        }
    };
    let world_from_camera = Affine3A::from_mat3_translation(rotation.into(), rotation * eye);
    // The target is the framed points' centre; the far plane, twice the farthest one.
    let distance = eye.z - (lo.z + hi.z) * 0.5;
    let distance = if distance > 0.0 && distance.is_finite() {
        distance
    } else {
        size
    };
    let mut fixed = as_fixed(&world_from_camera, distance, lens, near);
    fixed.far = Some(2.0 * (eye.z - lo.z)).filter(|&f| f > near && f.is_finite());
    with_light(world_from_camera.inverse(), scale, perspective, near, fixed)
}

fn from_file(
    rig: &Rig,
    world: &WorldTransforms,
    index: usize,
    aspect: f32,
) -> Result<Camera, RenderError> {
    let info = rig.cameras.get(index).ok_or(RenderError::NoCamera {
        index,
        count: rig.cameras.len(),
    })?;
    let node = info.node.ok_or(RenderError::UnplacedCamera { index })?;
    let bad = |problem: &str| RenderError::BadCamera {
        index,
        problem: problem.to_string(),
    };
    let (_, rotation, translation) = world.matrices[node].to_scale_rotation_translation();
    if !(rotation.is_finite() && translation.is_finite()) || rotation.length_squared() < 1e-12 {
        return Err(bad("its node's world transform is degenerate"));
    }
    let world_from_camera = Affine3A::from_rotation_translation(rotation.normalize(), translation);
    let camera_from_world = world_from_camera.inverse();
    match info.projection {
        CameraProjection::Perspective { yfov, znear, .. } => {
            if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                return Err(bad("perspective.yfov must be more than 0 and less than π"));
            }
            if !(znear > 0.0 && znear.is_finite()) {
                return Err(bad("perspective.znear must be positive"));
            }
            let ty = (yfov * 0.5).tan();
            let lens = Lens::Perspective {
                fov_deg: yfov.to_degrees(),
            };
            Ok(with_light(
                camera_from_world,
                [1.0 / (ty * aspect), 1.0 / ty],
                true,
                znear,
                as_fixed(&world_from_camera, 1.0, lens, znear),
            ))
        }
        CameraProjection::Orthographic { ymag, znear, .. } => {
            let ymag = ymag.abs();
            if !(ymag > 0.0 && ymag.is_finite()) {
                return Err(bad("orthographic.ymag must be non-zero"));
            }
            if !(znear >= 0.0 && znear.is_finite()) {
                return Err(bad("orthographic.znear must not be negative"));
            }
            let lens = Lens::Orthographic { height: 2.0 * ymag };
            Ok(with_light(
                camera_from_world,
                [1.0 / (ymag * aspect), 1.0 / ymag],
                false,
                znear,
                as_fixed(&world_from_camera, 1.0, lens, znear),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ndc(c: &Camera, p: Vec3) -> (f32, f32) {
        let q = c.clip(p);
        (q.x / q.w, q.y / q.w)
    }

    fn box_corners(lo: Vec3, hi: Vec3) -> Vec<Vec3> {
        (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect()
    }

    #[test]
    fn framing_touches_the_margin_on_the_tight_axis_and_keeps_every_point_inside() {
        // A tall, thin box in centimetres, far from the origin.
        let points = box_corners(Vec3::new(900.0, 0.0, -40.0), Vec3::new(960.0, 180.0, 40.0));
        for projection in [
            Projection::Perspective { fov_deg: 30.0 },
            Projection::Orthographic,
        ] {
            for (yaw, pitch) in [(0.0, 0.0), (30.0, 15.0), (0.0, 90.0), (-135.0, -20.0)] {
                let c = orbit(yaw, pitch, projection, &points, 1.0, 0.05);
                let (mut max_x, mut max_y) = (0f32, 0f32);
                for &p in &points {
                    let (x, y) = ndc(&c, p);
                    assert!(
                        c.clip(p).z > c.near,
                        "{projection:?} {yaw} {pitch}: behind the near plane"
                    );
                    max_x = max_x.max(x.abs());
                    max_y = max_y.max(y.abs());
                }
                let widest = max_x.max(max_y);
                assert!(
                    (widest - 0.9).abs() < 1e-3,
                    "{projection:?} {yaw} {pitch}: widest {widest}"
                );
            }
        }
    }

    #[test]
    fn a_framed_camera_placed_again_as_its_fixed_camera_projects_the_same() {
        let points = box_corners(Vec3::new(-0.4, 0.0, -0.2), Vec3::new(0.5, 1.8, 0.3));
        for projection in [
            Projection::Perspective { fov_deg: 30.0 },
            Projection::Orthographic,
        ] {
            for (yaw, pitch) in [(0.0, 0.0), (30.0, 15.0), (0.0, 90.0), (-135.0, -20.0)] {
                let framed = orbit(yaw, pitch, projection, &points, 1.5, 0.05);
                let fixed = framed.fixed;
                let spec = CameraSpec::Orbit {
                    yaw_deg: yaw,
                    pitch_deg: pitch,
                    projection,
                };
                assert!(spec.agrees_with(&fixed), "{spec:?} {fixed:?}");
                let turned = CameraSpec::Orbit {
                    yaw_deg: yaw + 1.0,
                    pitch_deg: pitch,
                    projection,
                };
                assert!(!turned.agrees_with(&fixed), "{turned:?}");
                let text = FixedCamera::parse(&fixed.to_text()).unwrap();
                assert_eq!(text, fixed);
                let placed = placed(&fixed, 1.5);
                assert_eq!(placed.near, framed.near);
                assert!(fixed.far.unwrap() > framed.near);
                for &p in &points {
                    let (a, b) = (ndc(&framed, p), ndc(&placed, p));
                    assert!(
                        (a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5,
                        "{projection:?} {yaw} {pitch}: {a:?} {b:?}"
                    );
                    // FixedCamera::project is the same projection, in pixels.
                    let px = fixed.project(p, 150, 100).unwrap();
                    let expected = ((a.0 * 0.5 + 0.5) * 150.0, (0.5 - a.1 * 0.5) * 100.0);
                    assert!(
                        (px.x - expected.0).abs() < 1e-3 && (px.y - expected.1).abs() < 1e-3,
                        "{px} {expected:?}"
                    );
                    assert!(placed.clip(p).z < placed.far, "inside the far plane");
                }
            }
        }
    }

    #[test]
    fn front_view_looks_down_minus_z_with_x_to_the_right() {
        let points = box_corners(Vec3::splat(-1.0), Vec3::splat(1.0));
        let c = orbit(0.0, 0.0, Projection::Orthographic, &points, 1.0, 0.0);
        let (x, y) = (ndc(&c, Vec3::X), ndc(&c, Vec3::Y));
        assert!(x.0 > 0.5, "+X is to the right: {x:?}");
        assert!(y.1 > 0.5, "+Y is up: {y:?}");
        // +Z is toward the camera: closer, so a smaller distance.
        let (near, far) = (c.clip(Vec3::Z).z, c.clip(Vec3::NEG_Z).z);
        assert!(near < far, "+Z at {near}, -Z at {far}");
        let right = orbit(90.0, 0.0, Projection::Orthographic, &points, 1.0, 0.0);
        assert!(
            right.clip(Vec3::X).z < right.clip(Vec3::NEG_X).z,
            "the right view is on +X"
        );
        let top = orbit(0.0, 90.0, Projection::Orthographic, &points, 1.0, 0.0);
        let (near, far) = (top.clip(Vec3::Y).z, top.clip(Vec3::NEG_Y).z);
        assert!(
            near < far,
            "the top view looks down: +Y at {near}, -Y at {far}"
        );
        assert!(
            ndc(&top, Vec3::Z).1 < -0.5,
            "the front is at the bottom of the top view"
        );
    }
}
