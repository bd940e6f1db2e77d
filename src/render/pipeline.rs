//! The preview pipeline: FK, the posed scene, a camera framing it, rasterised meshes, then the
//! vector overlays.

use std::borrow::Cow;

use glam::Vec3;
use tiny_skia::Pixmap;

use super::camera::Camera;
use super::color::SRGB_TO_LINEAR;
use super::error::{RenderError, RenderWarning};
use super::fixed::FixedCamera;
use super::frame::{composite_layer, composite_under, draw_meshes};
use super::options::{Background, PreviewFloor, RenderOptions};
use super::overlay::{contact_shadow, grid, markers, skeleton};
use super::scene::Scene;
use crate::model::fk::forward_kinematics;
use crate::model::geometry::posed_bounds;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::{Bounds, Rig};

/// A rendered preview and what it had to draw around.
#[derive(Debug)]
pub struct Rendered {
    /// The image (premultiplied RGBA).
    pub pixmap: Pixmap,
    /// Problems drawn around, such as a texture that could not be read (one per image).
    pub warnings: Vec<RenderWarning>,
    /// The camera that drew the image, as a fixed camera: rendering again with
    /// [`CameraSpec::Fixed`](super::CameraSpec::Fixed) of it draws the same scene from the same place (to float rounding
    /// for a framed camera; bit for bit for a fixed one).
    pub camera: FixedCamera,
    /// What filled the image behind the character: the options' colour, or the one
    /// [`Background::Contrast`] picked.
    pub background: tiny_skia::Color,
}

/// Renders `rig` in `pose`. Errors only on options out of range, a pose of another rig, or a
/// file camera that cannot be used; a texture that cannot be read or decoded is left out with
/// a warning in [`Rendered::warnings`].
pub fn render(rig: &Rig, pose: &Pose, options: &RenderOptions) -> Result<Rendered, RenderError> {
    render_rig(Cow::Borrowed(rig), pose, options)
}

/// [`render`], consuming the rig: once the scene is posed and framed, the rig's bind-pose
/// vertex data (positions, normals, tangents, joint influences and morph targets) is let go
/// before the triangles are set up, so that on a big model it, its posed copy and the frame's
/// triangles are not all alive at once (on a 1.19M-triangle character, 30 MB of the peak). The
/// same image as [`render`] of the same rig, to the byte.
pub fn render_owned(
    rig: Rig,
    pose: &Pose,
    options: &RenderOptions,
) -> Result<Rendered, RenderError> {
    render_rig(Cow::Owned(rig), pose, options)
}

fn render_rig(
    mut rig: Cow<'_, Rig>,
    pose: &Pose,
    options: &RenderOptions,
) -> Result<Rendered, RenderError> {
    let world = posed_world(&rig, pose, options)?;
    // The floor first: the rest pose's floor reads the bind pose, which an owned rig gives up
    // to the scene, posed in place.
    let floor = grid_floor(&rig, options);
    let taken = match &mut rig {
        Cow::Owned(rig) => Scene::take_bind_pose(rig, &pose.morphs),
        Cow::Borrowed(_) => Vec::new(),
    };
    let (scene, warnings) = Scene::build_from(&rig, &world, &pose.morphs, true, taken);
    let (camera, points) = frame(&rig, &world, &scene, options, floor)?;
    if let Cow::Owned(rig) = &mut rig {
        let_go_of_bind_pose(rig);
    }
    let rig = &*rig;
    let draws = scene.draws(rig);
    let (width, height) = (options.width, options.height);
    let new_pixmap = || Pixmap::new(width, height).ok_or(RenderError::Size { width, height });
    // With a contrasting background, the character is drawn alone first, for its median colour,
    // then put over the background and floor in linear light as if drawn on them.
    let (background, layer) = match options.background {
        Background::Solid(c) => (c, None),
        Background::Contrast => {
            let mut layer = new_pixmap()?;
            draw_meshes(&draws, &camera, options.ssaa, &mut layer);
            let c = median_luminance(&layer)
                .map_or_else(|| Background::for_luminance(1.0), Background::for_luminance);
            (c, Some(layer))
        }
    };
    let mut pixmap = match layer {
        // Nothing to draw between the background and the character: the background goes
        // under the layer in place, the same bytes without a second pixmap.
        Some(mut layer) if !options.grid => {
            composite_under(&mut layer, background);
            layer
        }
        layer => {
            let mut pixmap = new_pixmap()?;
            pixmap.fill(background);
            if options.grid {
                draw_grid(
                    &mut pixmap,
                    &camera,
                    &scene,
                    &points,
                    floor,
                    background,
                    options,
                );
            }
            match layer {
                Some(layer) => composite_layer(&mut pixmap, &layer),
                None => draw_meshes(&draws, &camera, options.ssaa, &mut pixmap),
            }
            pixmap
        }
    };
    if options.skeleton {
        skeleton(&mut pixmap, &camera, rig, &world);
    }
    markers(&mut pixmap, &camera, &options.markers);
    Ok(Rendered {
        pixmap,
        warnings,
        camera: camera.fixed,
        background,
    })
}

/// Frees what drawing a posed scene no longer reads from the rig: every primitive's bind-pose
/// vertex data (the scene holds the posed positions and normals; the draws read the rig's
/// triangles, texture coordinates and colours, the overlays its skeleton).
fn let_go_of_bind_pose(rig: &mut Rig) {
    for prim in rig.meshes.iter_mut().flat_map(|m| m.primitives.iter_mut()) {
        prim.positions = Vec::new();
        prim.normals = None;
        prim.tangents = None;
        prim.influences = None;
        prim.targets = Vec::new();
    }
}

/// The ground grid at `floor` (else under what is drawn), and its contact shadow when the
/// options ask for it.
fn draw_grid(
    pixmap: &mut Pixmap,
    camera: &Camera,
    scene: &Scene,
    points: &[Vec3],
    floor: Option<f32>,
    background: tiny_skia::Color,
    options: &RenderOptions,
) {
    let geometry = Bounds::of(scene.positions()).or_else(|| Bounds::of(points.iter().copied()));
    if let Some(bounds) = geometry {
        let y = floor.unwrap_or(bounds.min.y);
        let on_dark =
            background.alpha() > 0.5 && super::options::relative_luminance(background) < 0.18;
        grid(pixmap, camera, &bounds, y, on_dark);
        if options.shadow {
            if scene.positions().next().is_some() {
                contact_shadow(pixmap, camera, || scene.positions(), y, on_dark);
            } else {
                contact_shadow(pixmap, camera, || points.iter().copied(), y, on_dark);
            }
        }
    }
}

/// The median relative luminance (0 to 1) of the pixels `pixmap` shows fully covered (alpha
/// 255), or of its partly covered ones unpremultiplied when none is, in 1/4096 steps; `None`
/// when it is empty. What [`Background::Contrast`] judges a character's colour by.
pub fn median_luminance(pixmap: &Pixmap) -> Option<f32> {
    const BINS: usize = 4096;
    let mut histogram = vec![0u32; BINS];
    let lin = &*SRGB_TO_LINEAR;
    let mut count = |opaque_only: bool| {
        let mut n = 0u64;
        for p in pixmap.pixels() {
            let a = p.alpha();
            if a == 0 || (opaque_only && a < 255) {
                continue;
            }
            let c = p.demultiply();
            let y = 0.2126 * lin[c.red() as usize]
                + 0.7152 * lin[c.green() as usize]
                + 0.0722 * lin[c.blue() as usize];
            histogram[((y.clamp(0.0, 1.0) * (BINS - 1) as f32) + 0.5) as usize] += 1;
            n += 1;
        }
        n
    };
    let mut n = count(true);
    if n == 0 {
        n = count(false);
    }
    if n == 0 {
        return None;
    }
    let half = n.div_ceil(2);
    let mut seen = 0u64;
    let bin = histogram
        .iter()
        .position(|&h| {
            seen += h as u64;
            seen >= half
        })
        .unwrap_or(BINS - 1);
    Some(bin as f32 / (BINS - 1) as f32)
}

/// The camera [`render`] would draw `pose` with, as a fixed camera, without drawing anything
/// (no texture is decoded): what a golden records for the next renders to use.
pub fn frame_camera(
    rig: &Rig,
    pose: &Pose,
    options: &RenderOptions,
) -> Result<FixedCamera, RenderError> {
    let (world, scene, _) = pose_scene(rig, pose, options, false)?;
    let floor = grid_floor(rig, options);
    Ok(frame(rig, &world, &scene, options, floor)?.0.fixed)
}

/// The height of `floor` for `rig`; `None` for [`PreviewFloor::Pose`] (the lowest point of what is
/// drawn, known once it is posed) and for a rig with nothing to stand on.
pub(crate) fn floor_height(rig: &Rig, floor: PreviewFloor) -> Option<f32> {
    match floor {
        PreviewFloor::Rest => rest_floor(rig),
        PreviewFloor::Origin => Some(0.0),
        PreviewFloor::Pose => None,
        PreviewFloor::At(h) => Some(h),
    }
}

/// The height of the grid's floor when the options draw the grid.
fn grid_floor(rig: &Rig, options: &RenderOptions) -> Option<f32> {
    options
        .grid
        .then(|| floor_height(rig, options.floor))
        .flatten()
}

/// The lowest point (world Y) of `rig` in its rest pose: of its skinned, morphed rest
/// geometry, or of its nodes when it has none.
pub fn rest_floor(rig: &Rig) -> Option<f32> {
    let pose = Pose::rest(&rig.skeleton);
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &pose, &mut world);
    posed_bounds(rig, &world)
        .map(|b| b.min.y)
        .filter(|h| h.is_finite())
}

/// Checks the options and the pose, runs FK and poses the scene.
fn pose_scene(
    rig: &Rig,
    pose: &Pose,
    options: &RenderOptions,
    decode_textures: bool,
) -> Result<(WorldTransforms, Scene, Vec<RenderWarning>), RenderError> {
    let world = posed_world(rig, pose, options)?;
    let (scene, warnings) = Scene::build(rig, &world, &pose.morphs, decode_textures);
    Ok((world, scene, warnings))
}

/// Checks the options and the pose, and runs FK.
fn posed_world(
    rig: &Rig,
    pose: &Pose,
    options: &RenderOptions,
) -> Result<WorldTransforms, RenderError> {
    options.validate()?;
    if let Some(line) = rig.drawn_geometry().over_limit() {
        return Err(RenderError::TooMuchGeometry(line));
    }
    if pose.locals.len() != rig.skeleton.len() {
        return Err(RenderError::PoseMismatch {
            pose: pose.locals.len(),
            rig: rig.skeleton.len(),
        });
    }
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    Ok(world)
}

/// The camera of the options for the posed scene, and the points it framed besides the
/// scene's positions (all of them when it frames no geometry).
fn frame(
    rig: &Rig,
    world: &WorldTransforms,
    scene: &Scene,
    options: &RenderOptions,
    floor: Option<f32>,
) -> Result<(Camera, Vec<Vec3>), RenderError> {
    // Frame the box asked for, else what is drawn: the geometry, or the joints (or nodes)
    // when there is none. The geometry's positions are framed where they are, not copied.
    let geometry: Vec<&[Vec3]> = match options.framing {
        Some(_) => Vec::new(),
        None => scene.position_lists().filter(|p| !p.is_empty()).collect(),
    };
    let mut points: Vec<Vec3> = match options.framing {
        Some(b) => (0..8)
            .map(|k| {
                Vec3::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                )
            })
            .collect(),
        None => Vec::new(),
    };
    let node = |i: usize| Vec3::from(world.matrices[i].translation);
    if (points.is_empty() && geometry.is_empty()) || (options.skeleton && options.framing.is_none())
    {
        points.extend(
            rig.skins
                .iter()
                .flat_map(|s| s.joints.iter().map(|&j| node(j))),
        );
    }
    if points.is_empty() && geometry.is_empty() {
        points.extend((0..rig.skeleton.len()).map(node));
    }
    points.extend(options.markers.iter().map(|m| m.position));
    points.retain(|p| p.is_finite());
    // The grid's floor is in the picture, under what is drawn.
    if let (Some(h), None) = (floor, options.framing) {
        let finite = geometry
            .iter()
            .flat_map(|g| g.iter().copied().filter(|p| p.is_finite()));
        if let Some(b) = Bounds::of(finite.chain(points.iter().copied())) {
            let centre = (b.min + b.max) * 0.5;
            points.push(Vec3::new(centre.x, h, centre.z));
        }
    }
    let aspect = options.width as f32 / options.height as f32;
    let mut lists = geometry;
    lists.push(&points);
    let camera = Camera::new(&options.camera, rig, world, &lists, aspect, options.margin)?;
    Ok((camera, points))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::{AlphaMode, Material, Mesh, Primitive};
    use crate::model::rig::{CameraInfo, CameraProjection, MeshInstance};
    use crate::model::skeleton::{RawNode, Skeleton};
    use crate::model::transform::Trs;
    use crate::render::camera::{CameraSpec, Projection, View};
    use crate::render::options::{Marker, MarkerKind};
    use glam::{Quat, Vec4};
    use tiny_skia::Color;

    /// A square of side `2·half` in the plane z = `z`, counter-clockwise seen from +Z unless
    /// `clockwise`.
    fn square(half: f32, z: f32, clockwise: bool, material: usize) -> Primitive {
        let positions = vec![
            Vec3::new(-half, -half, z),
            Vec3::new(half, -half, z),
            Vec3::new(half, half, z),
            Vec3::new(-half, half, z),
        ];
        let mut triangles = vec![[0, 1, 2], [0, 2, 3]];
        if clockwise {
            triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        Primitive {
            material: Some(material),
            ..Primitive::triangles(positions, triangles)
        }
    }

    fn material(rgba: [f32; 4], alpha_mode: AlphaMode, double_sided: bool) -> Material {
        Material {
            name: String::new(),
            base_color: Vec4::from(rgba),
            base_color_texture: None,
            alpha_mode,
            double_sided,
        }
    }

    /// A static rig: one node with transform `node`, one mesh of `primitives`.
    fn rig(primitives: Vec<Primitive>, materials: Vec<Material>, node: Trs) -> Rig {
        let skeleton = Skeleton::build(&[RawNode {
            name: "node".into(),
            children: vec![],
            rest: node,
        }])
        .unwrap();
        let mut rig = Rig::from_skeleton(skeleton);
        rig.meshes.push(Mesh::new("", primitives));
        rig.instances.push(MeshInstance {
            node: 0,
            mesh: 0,
            skin: None,
        });
        rig.materials = materials;
        rig
    }

    fn red() -> Material {
        material([1.0, 0.0, 0.0, 1.0], AlphaMode::Opaque, false)
    }

    fn blue() -> Material {
        material([0.0, 0.0, 1.0, 1.0], AlphaMode::Opaque, false)
    }

    fn front_ortho(size: u32) -> RenderOptions {
        RenderOptions {
            width: size,
            height: size,
            camera: CameraSpec::view(View::Front, Projection::Orthographic),
            ..RenderOptions::default()
        }
    }

    /// The pixel at (x, y) as premultiplied RGBA.
    fn pixel(p: &Pixmap, x: u32, y: u32) -> [u8; 4] {
        let c = p.pixel(x, y).unwrap();
        [c.red(), c.green(), c.blue(), c.alpha()]
    }

    /// The rest pose drawn with `options`, on [`background`] unless they give another colour
    /// (so "not drawn" is one known colour whatever the contrasting default would pick).
    fn draw(rig: &Rig, options: &RenderOptions) -> Pixmap {
        let mut options = options.clone();
        if options.background == Background::Contrast {
            let [r, g, b, a] = background();
            options.background = Background::Solid(Color::from_rgba8(r, g, b, a));
        }
        render(rig, &Pose::rest(&rig.skeleton), &options)
            .unwrap()
            .pixmap
    }

    fn background() -> [u8; 4] {
        [0xd3, 0xd3, 0xd3, 0xff]
    }

    #[test]
    fn a_fixed_camera_draws_nothing_beyond_its_far_plane_and_reports_itself() {
        let r = rig(vec![square(1.0, 0.0, false, 0)], vec![red()], Trs::IDENTITY);
        let camera = |far| {
            let mut c = FixedCamera::look_at(
                Vec3::new(0.0, 0.0, 4.0),
                Vec3::ZERO,
                crate::render::Lens::Perspective { fov_deg: 60.0 },
            );
            c.far = far;
            c
        };
        for (far, drawn) in [(None, true), (Some(5.0), true), (Some(3.5), false)] {
            let options = RenderOptions {
                width: 16,
                height: 16,
                camera: CameraSpec::Fixed(camera(far)),
                background: Background::Solid(Color::from_rgba8(0xd3, 0xd3, 0xd3, 0xff)),
                ..RenderOptions::default()
            };
            let rendered = render(&r, &Pose::rest(&r.skeleton), &options).unwrap();
            assert_eq!(rendered.camera, camera(far));
            assert_eq!(
                pixel(&rendered.pixmap, 8, 8) != background(),
                drawn,
                "far {far:?}"
            );
        }
        let mut bad = camera(None);
        bad.target = bad.eye;
        let options = RenderOptions {
            camera: CameraSpec::Fixed(bad),
            ..RenderOptions::default()
        };
        let e = render(&r, &Pose::rest(&r.skeleton), &options).unwrap_err();
        assert!(e.to_string().contains("apart from the eye"), "{e}");
    }

    #[test]
    fn the_nearer_of_two_overlapping_squares_wins_in_either_draw_order() {
        for near_first in [false, true] {
            // Red is nearer (+Z faces the front camera), blue behind and larger.
            let (near, far) = (square(0.5, 0.5, false, 0), square(1.0, -0.5, false, 1));
            let prims = if near_first {
                vec![near, far]
            } else {
                vec![far, near]
            };
            let p = draw(
                &rig(prims, vec![red(), blue()], Trs::IDENTITY),
                &front_ortho(32),
            );
            let [r, _, b, _] = pixel(&p, 16, 16);
            assert!(
                r > 100 && b == 0,
                "centre {:?} (near first: {near_first})",
                pixel(&p, 16, 16)
            );
            let [r, _, b, _] = pixel(&p, 3, 16);
            assert!(
                b > 100 && r == 0,
                "edge {:?} (near first: {near_first})",
                pixel(&p, 3, 16)
            );
        }
    }

    #[test]
    fn back_faces_are_culled_unless_double_sided_and_mirrors_flip_the_winding() {
        let centre = |prim: Primitive, m: Material, node: Trs| {
            pixel(
                &draw(&rig(vec![prim], vec![m], node), &front_ortho(16)),
                8,
                8,
            )
        };
        let mirror = Trs {
            scale: Vec3::new(-1.0, 1.0, 1.0),
            ..Trs::IDENTITY
        };
        assert_ne!(
            centre(square(1.0, 0.0, false, 0), red(), Trs::IDENTITY),
            background(),
            "front face"
        );
        assert_eq!(
            centre(square(1.0, 0.0, true, 0), red(), Trs::IDENTITY),
            background(),
            "back face"
        );
        let two_sided = material([1.0, 0.0, 0.0, 1.0], AlphaMode::Opaque, true);
        let lit_back = centre(square(1.0, 0.0, true, 0), two_sided, Trs::IDENTITY);
        assert!(
            lit_back[0] > 150,
            "a double-sided back face is drawn and lit from its visible side: {lit_back:?}"
        );
        assert_ne!(
            centre(square(1.0, 0.0, false, 0), red(), mirror),
            background(),
            "mirrored front face"
        );
        assert_eq!(
            centre(square(1.0, 0.0, true, 0), red(), mirror),
            background(),
            "mirrored back face"
        );
        // Turned half round, the back face is the one facing the camera.
        let turned = Trs {
            rotation: Quat::from_rotation_y(std::f32::consts::PI),
            ..Trs::IDENTITY
        };
        assert_ne!(
            centre(square(1.0, 0.0, true, 0), red(), turned),
            background(),
            "turned back face"
        );
    }

    #[test]
    fn alpha_masks_cut_and_blending_mixes_over_what_is_behind() {
        let behind = square(1.0, -0.5, false, 0);
        let masked = material([0.0, 0.0, 1.0, 0.4], AlphaMode::Mask(0.5), false);
        let p = draw(
            &rig(
                vec![behind.clone(), square(0.5, 0.5, false, 1)],
                vec![red(), masked],
                Trs::IDENTITY,
            ),
            &front_ortho(32),
        );
        assert_eq!(pixel(&p, 16, 16)[2], 0, "alpha 0.4 is below the cutoff 0.5");
        let kept = material([0.0, 0.0, 1.0, 0.6], AlphaMode::Mask(0.5), false);
        let p = draw(
            &rig(
                vec![behind.clone(), square(0.5, 0.5, false, 1)],
                vec![red(), kept],
                Trs::IDENTITY,
            ),
            &front_ortho(32),
        );
        assert_eq!(
            pixel(&p, 16, 16)[0],
            0,
            "alpha 0.6 passes the cutoff and hides red"
        );
        let glass = material([0.0, 0.0, 1.0, 0.5], AlphaMode::Blend, false);
        // Blended first in the file, still drawn over the opaque square behind it.
        let p = draw(
            &rig(
                vec![square(0.5, 0.5, false, 1), behind],
                vec![red(), glass],
                Trs::IDENTITY,
            ),
            &front_ortho(32),
        );
        let [r, _, b, a] = pixel(&p, 16, 16);
        assert!(
            r > 60 && b > 60 && a == 255,
            "a mix of red and blue: {:?}",
            [r, b, a]
        );
    }

    #[test]
    fn a_transparent_background_leaves_uncovered_pixels_clear_and_edges_partial() {
        let options = RenderOptions {
            background: Background::Solid(Color::TRANSPARENT),
            ssaa: 4,
            ..front_ortho(32)
        };
        let tri = Primitive {
            triangles: vec![[0, 1, 2]],
            ..square(1.0, 0.0, false, 0)
        };
        let p = draw(&rig(vec![tri], vec![red()], Trs::IDENTITY), &options);
        // The triangle is the lower right half of the image, below the rising diagonal.
        assert_eq!(pixel(&p, 3, 3), [0, 0, 0, 0], "above the diagonal");
        assert_eq!(pixel(&p, 28, 28)[3], 255, "inside");
        let partial = (0..32)
            .filter(|&i| (1..255).contains(&pixel(&p, i, 31 - i)[3]))
            .count();
        assert!(
            partial > 20,
            "the diagonal edge is anti-aliased: {partial} partial pixels"
        );
    }

    #[test]
    fn invalid_options_are_rejected() {
        let r = rig(vec![square(1.0, 0.0, false, 0)], vec![red()], Trs::IDENTITY);
        let pose = Pose::rest(&r.skeleton);
        let orbit = |yaw_deg: f32, fov_deg: f32| CameraSpec::Orbit {
            yaw_deg,
            pitch_deg: 0.0,
            projection: Projection::Perspective { fov_deg },
        };
        let marker = Marker {
            position: Vec3::new(f32::NAN, 0.0, 0.0),
            color: Color::BLACK,
            kind: MarkerKind::Target,
        };
        let cases: Vec<(RenderOptions, RenderError)> = vec![
            (
                RenderOptions {
                    width: 0,
                    ..Default::default()
                },
                RenderError::Size {
                    width: 0,
                    height: 512,
                },
            ),
            (
                RenderOptions {
                    height: 8193,
                    ..Default::default()
                },
                RenderError::Size {
                    width: 512,
                    height: 8193,
                },
            ),
            (
                RenderOptions {
                    ssaa: 0,
                    ..Default::default()
                },
                RenderError::Ssaa(0),
            ),
            (
                RenderOptions {
                    ssaa: 9,
                    ..Default::default()
                },
                RenderError::Ssaa(9),
            ),
            (
                RenderOptions {
                    margin: 0.5,
                    ..Default::default()
                },
                RenderError::Margin(0.5),
            ),
            (
                RenderOptions {
                    camera: orbit(f32::NAN, 30.0),
                    ..Default::default()
                },
                RenderError::Orbit("yaw and pitch must be finite"),
            ),
            (
                RenderOptions {
                    camera: orbit(0.0, 180.0),
                    ..Default::default()
                },
                RenderError::Orbit("the field of view must be more than 0° and less than 180°"),
            ),
            (
                RenderOptions {
                    camera: CameraSpec::File(0),
                    ..Default::default()
                },
                RenderError::NoCamera { index: 0, count: 0 },
            ),
            (
                RenderOptions {
                    markers: vec![marker],
                    ..Default::default()
                },
                RenderError::Marker(0),
            ),
            (
                RenderOptions {
                    floor: PreviewFloor::At(f32::INFINITY),
                    ..Default::default()
                },
                RenderError::Floor(f32::INFINITY),
            ),
        ];
        for (options, error) in cases {
            assert_eq!(render(&r, &pose, &options).unwrap_err(), error);
        }
        let wrong_pose = Pose::from_locals(vec![]);
        assert_eq!(
            render(&r, &wrong_pose, &RenderOptions::default()).unwrap_err(),
            RenderError::PoseMismatch { pose: 0, rig: 1 }
        );
    }

    #[test]
    fn a_file_camera_looks_down_its_node_minus_z_and_bad_ones_are_refused() {
        // Two nodes: the square, and a camera 5 units in front of it looking back at it.
        let skeleton = Skeleton::build(&[
            RawNode {
                name: "square".into(),
                children: vec![],
                rest: Trs::IDENTITY,
            },
            RawNode {
                name: "camera".into(),
                children: vec![],
                rest: Trs {
                    translation: Vec3::new(0.0, 0.0, 5.0),
                    ..Trs::IDENTITY
                },
            },
        ])
        .unwrap();
        let perspective = |yfov: f32| CameraProjection::Perspective {
            yfov,
            aspect_ratio: None,
            znear: 0.1,
            zfar: None,
        };
        let mut r = rig(vec![square(1.0, 0.0, false, 0)], vec![red()], Trs::IDENTITY);
        r.skeleton = skeleton;
        r.cameras = vec![
            CameraInfo {
                name: "view".into(),
                node: Some(1),
                projection: perspective(0.5),
            },
            CameraInfo {
                name: "unplaced".into(),
                node: None,
                projection: perspective(0.5),
            },
            CameraInfo {
                name: "flat".into(),
                node: Some(1),
                projection: perspective(0.0),
            },
        ];
        let options = |n| RenderOptions {
            width: 32,
            height: 32,
            camera: CameraSpec::File(n),
            ..RenderOptions::default()
        };
        let p = draw(&r, &options(0));
        // tan(0.25)·5 ≈ 1.28 > 1: the square fills most of the image but not its corners.
        assert!(pixel(&p, 16, 16)[0] > 100, "{:?}", pixel(&p, 16, 16));
        assert_eq!(pixel(&p, 0, 0), background());
        let pose = Pose::rest(&r.skeleton);
        assert_eq!(
            render(&r, &pose, &options(1)).unwrap_err(),
            RenderError::UnplacedCamera { index: 1 }
        );
        let e = render(&r, &pose, &options(2)).unwrap_err();
        assert!(
            matches!(e, RenderError::BadCamera { index: 2, .. }),
            "{e:?}"
        );
    }

    /// Draws every case at once and in slabs of bands (one a band that holds triangles), and
    /// checks the pixels are the same: textured, supersampled, grid and skeleton, blended,
    /// masked, clipped by a camera among the triangles, mirrored and Z-up rigs.
    #[test]
    fn a_frame_drawn_in_slabs_of_bands_is_the_frame_drawn_at_once() {
        use crate::render::frame::SLABS_FOR_TEST;
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let load = |p: &str| crate::load(&root.join(p)).unwrap().rig;
        let size = |width, height| RenderOptions {
            width,
            height,
            ..RenderOptions::default()
        };
        let textured = load("tests/fixtures/models/humanoid_basic.glb");
        let sample = load("samples/humanoid.glb");
        let with_alpha = |rig: &Rig, alpha_mode: AlphaMode| {
            let mut rig = rig.clone();
            for m in &mut rig.materials {
                m.alpha_mode = alpha_mode;
                m.base_color.w = 0.55;
            }
            rig
        };
        let inside = RenderOptions {
            camera: CameraSpec::Fixed(FixedCamera::look_at(
                Vec3::new(0.05, 1.2, 0.3),
                Vec3::new(0.0, 1.0, -1.0),
                crate::render::Lens::Perspective { fov_deg: 100.0 },
            )),
            ..size(160, 144)
        };
        let cases = [
            (textured.clone(), size(256, 256)),
            (
                sample.clone(),
                RenderOptions {
                    ssaa: 3,
                    grid: true,
                    skeleton: true,
                    camera: CameraSpec::view(View::Left, Projection::Perspective { fov_deg: 30.0 }),
                    ..size(200, 300)
                },
            ),
            (with_alpha(&textured, AlphaMode::Blend), size(128, 200)),
            (with_alpha(&sample, AlphaMode::Mask(0.5)), size(128, 200)),
            (sample.clone(), inside.clone()),
            (with_alpha(&sample, AlphaMode::Blend), inside),
            (load("tests/fixtures/corpus/biped_max.glb"), size(96, 128)),
            (
                load("tests/fixtures/corpus/lowpoly_chibi.glb"),
                size(96, 128),
            ),
        ];
        for (k, (rig, options)) in cases.iter().enumerate() {
            let pose = Pose::rest(&rig.skeleton);
            SLABS_FOR_TEST.set((None, 0));
            let whole = render(rig, &pose, options).unwrap();
            assert_eq!(SLABS_FOR_TEST.get().1, 1, "case {k}: one slab");
            SLABS_FOR_TEST.set((Some(0), 0));
            let slabs = render(rig, &pose, options).unwrap();
            let count = SLABS_FOR_TEST.get().1;
            SLABS_FOR_TEST.set((None, 0));
            assert!(count > 3, "case {k}: {count} slabs");
            assert!(
                whole.pixmap.data() == slabs.pixmap.data(),
                "case {k}: the {count} slabs drew other pixels"
            );
            let pixels = whole.pixmap.pixels();
            assert!(
                pixels.iter().any(|p| *p != pixels[0]),
                "case {k} draws something"
            );
        }
    }

    #[test]
    fn geometry_behind_the_camera_and_far_off_screen_is_clipped_not_drawn_wild() {
        // A camera at the origin looking down -Z; a floor-like square reaching from behind the
        // camera to far in front, and a huge wall in front (both need clipping).
        let skeleton = Skeleton::build(&[
            RawNode {
                name: "mesh".into(),
                children: vec![],
                rest: Trs::IDENTITY,
            },
            RawNode {
                name: "camera".into(),
                children: vec![],
                rest: Trs::IDENTITY,
            },
        ])
        .unwrap();
        let floor = Primitive {
            positions: vec![
                Vec3::new(-1.0, -1.0, 5.0),
                Vec3::new(1.0, -1.0, 5.0),
                Vec3::new(1.0, -1.0, -50.0),
                Vec3::new(-1.0, -1.0, -50.0),
            ],
            // Counter-clockwise seen from above (+Y).
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..square(1.0, 0.0, false, 0)
        };
        let mut r = rig(
            vec![floor, square(1.0e4, -100.0, false, 1)],
            vec![red(), blue()],
            Trs::IDENTITY,
        );
        r.skeleton = skeleton;
        r.cameras = vec![CameraInfo {
            name: String::new(),
            node: Some(1),
            projection: CameraProjection::Perspective {
                yfov: 1.0,
                aspect_ratio: None,
                znear: 0.1,
                zfar: None,
            },
        }];
        let options = RenderOptions {
            width: 32,
            height: 32,
            camera: CameraSpec::File(0),
            ..RenderOptions::default()
        };
        let p = draw(&r, &options);
        // The floor fills the bottom of the image up to its horizon, the wall the rest.
        let [_, _, b, _] = pixel(&p, 16, 2);
        assert!(b > 100, "wall at the top: {:?}", pixel(&p, 16, 2));
        for y in [20, 31] {
            let [red, _, blue, _] = pixel(&p, 16, y);
            assert!(
                red > 30 && blue == 0,
                "floor at row {y}: {:?}",
                pixel(&p, 16, y)
            );
        }
    }
}
