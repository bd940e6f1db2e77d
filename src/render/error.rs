//! What can stop a preview, and what a preview draws around.

use crate::model::mesh::ImageSource;

use super::limits::{MAX_MARGIN, MAX_SIZE, MAX_SSAA};

/// Why a preview cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The image size is out of range.
    #[error(
        "image size {width}x{height} is out of range: each side must be 1 to {MAX_SIZE} pixels"
    )]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The supersampling factor is out of range.
    #[error("supersampling factor {0} is out of range: 1 to {MAX_SSAA}")]
    Ssaa(u32),
    /// The margin is out of range.
    #[error("margin {0} is out of range: 0 to {MAX_MARGIN}")]
    Margin(f32),
    /// The orbit angles or field of view are unusable.
    #[error("camera: {0}")]
    Orbit(&'static str),
    /// The file has no camera with this index.
    #[error("camera {index}: the file has {count} camera(s)")]
    NoCamera {
        /// Requested index.
        index: usize,
        /// Cameras in the file.
        count: usize,
    },
    /// No node places the camera.
    #[error("cameras[{index}]: no node uses the camera, so it has no position")]
    UnplacedCamera {
        /// The camera's index.
        index: usize,
    },
    /// The file's camera cannot be used.
    #[error("cameras[{index}]: {problem}")]
    BadCamera {
        /// The camera's index.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The pose does not belong to the rig.
    #[error("the pose has {pose} node transforms but the rig has {rig} nodes")]
    PoseMismatch {
        /// Nodes in the pose.
        pose: usize,
        /// Nodes in the rig.
        rig: usize,
    },
    /// A fixed camera that cannot be used.
    #[error("camera: {0}")]
    Fixed(#[source] Box<super::fixed::FixedCameraError>),
    /// A marker is not a finite point.
    #[error("markers[{0}]: the position is not finite")]
    Marker(usize),
    /// The grid's floor height is not finite.
    #[error("floor {0}: the grid's height must be finite")]
    Floor(f32),
    /// The rig's mesh instances draw more than
    /// [`MAX_DRAWN_GEOMETRY`](crate::MAX_DRAWN_GEOMETRY) vertices or triangles; the line says
    /// how many.
    #[error("{0}")]
    TooMuchGeometry(String),
}

/// Something a render drew around instead of failing.
#[derive(Debug, thiserror::Error)]
pub enum RenderWarning {
    /// A texture could not be read or decoded: the meshes that use it are drawn untextured.
    #[error(
        "images[{image}] ({}): drawn without this texture: {error}",
        describe(image_source)
    )]
    Texture {
        /// Index into the rig's images.
        image: usize,
        /// Where the image's bytes are.
        image_source: ImageSource,
        /// Why it could not be used.
        error: TextureError,
    },
    /// A texture extension's image could not be decoded: the texture's fallback `source` is
    /// drawn instead.
    #[error(
        "images[{image}] ({}): cannot use it, drawing the texture's fallback images[{fallback}] instead: {error}",
        describe(image_source)
    )]
    TextureFallback {
        /// Index into the rig's images: the extension's image.
        image: usize,
        /// Where its bytes are.
        image_source: ImageSource,
        /// The image drawn instead.
        fallback: usize,
        /// Why the extension's image could not be used.
        error: TextureError,
    },
}

fn describe(source: &ImageSource) -> String {
    match source {
        ImageSource::Embedded(bytes) => format!("embedded, {} bytes", bytes.len()),
        ImageSource::File(path) => path.display().to_string(),
        ImageSource::Unavailable(reason) => format!("unavailable: {reason}"),
        ImageSource::Skipped => "embedded, not read".into(),
    }
}

/// Why a texture cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The image file cannot be read.
    #[error("cannot read the file: {0}")]
    Read(#[source] std::io::Error),
    /// The bytes are not an image the decoder reads.
    #[error("cannot decode it: {0}")]
    Decode(#[source] crate::codec::CodecError),
    /// The image has no pixels.
    #[error("the image is empty")]
    Empty,
    /// The loader could not provide the image (a file outside the model's folder, a remote
    /// file, an unreadable buffer, or embedded bytes it was asked not to read); the reason says
    /// which.
    #[error("{0}")]
    Unavailable(String),
}
