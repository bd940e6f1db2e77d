//! What the rasteriser and the shader consume: one posed primitive with its material resolved
//! (a draw list built by [`super::scene`]).

use glam::{Vec2, Vec3, Vec4};

use super::texture::Texture;
use crate::model::mesh::{AlphaMode, TexelFilter, Wrap};

/// Which vertices of a primitive are mirrored by their transform.
#[derive(Debug, Clone)]
pub(crate) enum Mirror {
    /// All or none.
    Uniform(bool),
    /// Per vertex.
    PerVertex(Vec<bool>),
}

impl Mirror {
    /// Whether a triangle is mirrored: the majority of its vertices decides.
    #[inline]
    pub fn triangle(&self, [a, b, c]: [u32; 3]) -> bool {
        match self {
            Mirror::Uniform(m) => *m,
            Mirror::PerVertex(v) => {
                (v[a as usize] as u8 + v[b as usize] as u8 + v[c as usize] as u8) >= 2
            }
        }
    }
}

/// A base colour texture as a draw samples it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TextureUse<'a> {
    pub texture: &'a Texture,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// Texel filter when magnified.
    pub magnify: TexelFilter,
    /// Texel filter within a mip level when minified.
    pub minify: TexelFilter,
}

/// A primitive ready to rasterise and shade.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Draw<'a> {
    /// World-space positions.
    pub positions: &'a [Vec3],
    /// World-space unit normals (flat shading without them).
    pub normals: Option<&'a [Vec3]>,
    /// The base colour texture's coordinates (`TEXCOORD_0` or `_1`, after the texture's
    /// `KHR_texture_transform`).
    pub uv: Option<&'a [Vec2]>,
    /// `COLOR_0` (linear RGBA).
    pub colors: Option<&'a [Vec4]>,
    /// The triangles.
    pub triangles: &'a [[u32; 3]],
    /// Which vertices are mirrored.
    pub mirror: &'a Mirror,
    /// `baseColorFactor`.
    pub base_color: Vec4,
    /// `baseColorTexture` when the primitive has the coordinate set it reads.
    pub texture: Option<TextureUse<'a>>,
    /// Alpha mode.
    pub alpha: AlphaMode,
    /// Whether back faces are drawn.
    pub double_sided: bool,
}
