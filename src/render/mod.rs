//! Preview rendering: the posed, skinned mesh software-rasterised into a tiny-skia [`Pixmap`],
//! with vector overlays (skeleton, markers, ground grid).
//!
//! The pipeline (`pipeline`), one module a stage: `scene` poses the geometry and decodes
//! textures into a draw list (`draw`), `camera` frames it (or places a `fixed` camera), `frame` sets up triangles and renders
//! bands of rows (`raster`: exact fixed-point edge functions and a z-buffer; `shade`:
//! perspective-correct attributes, material and lighting; `texture`: sampling; `color`: sRGB
//! tables), `overlay` draws with tiny-skia paths. `options` and `error` hold what callers pass
//! and get back.
//!
//! Why a rasteriser of our own rather than tiny-skia's paths for the mesh: paths have no depth,
//! and painter's sorting fails on intersecting limbs. Anti-aliasing is supersampling (`ssaa`²
//! coverage and depth samples a pixel, box-filtered; shading once per pixel where a single
//! triangle covers it), which has no seams between triangles, unlike per-path anti-aliasing.
//! The output depends only on the inputs: the same rig, pose and options give the same pixels
//! whatever the thread count.

mod camera;
mod color;
mod draw;
mod error;
mod fixed;
mod frame;
mod limits;
mod options;
mod overlay;
mod pipeline;
mod raster;
mod scene;
mod shade;
mod texture;

pub use camera::{CameraSpec, Projection, View};
pub use error::{RenderError, RenderWarning, TextureError};
pub use fixed::{FixedCamera, FixedCameraError, Lens};
pub use options::{
    contrast_ratio, relative_luminance, Background, Marker, MarkerKind, PreviewFloor, RenderOptions,
};
pub use overlay::{CENTRE_BONE, LEFT_BONE, RIGHT_BONE};
pub(crate) use pipeline::floor_height;
pub use pipeline::{frame_camera, median_luminance, render, render_owned, rest_floor, Rendered};
