//! Base colour textures: decoding, a mip chain, and bilinear sampling with glTF's wrap modes.
//!
//! Texels stay sRGB-encoded 8-bit RGBA (a quarter of the memory of linear floats); a 256-entry
//! table decodes the four texels of a bilinear fetch, so filtering happens in linear light as
//! it should. Mip levels are box-filtered in linear light once per decode. A level is chosen
//! per triangle from the ratio of its texel area to its sample area (see
//! [`super::raster::Tri::levels`]): cheaper than per-sample derivatives and, for a supersampled
//! preview, free of visible aliasing.

use glam::{Vec2, Vec4};

use super::color::{linear_to_srgb8, SRGB_TO_LINEAR};
use super::error::TextureError;
use crate::model::mesh::{ImageData, ImageSource, Wrap};

/// Largest image file read for a texture (regular files only, never a device or FIFO).
const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// One mip level.
#[derive(Debug, Clone)]
struct Level {
    width: u32,
    height: u32,
    /// Row-major sRGB RGBA with straight alpha.
    texels: Vec<[u8; 4]>,
}

/// A decoded texture with its mip chain (level 0 first, down to 1×1).
#[derive(Debug, Clone)]
pub(crate) struct Texture {
    levels: Vec<Level>,
}

impl Texture {
    /// Decodes `image` (PNG, JPEG, WebP or KTX2 with Basis Universal, told from its bytes;
    /// embedded or an external file) under the codecs' pixel budget.
    pub fn decode(image: &ImageData) -> Result<Texture, TextureError> {
        let read;
        let bytes: &[u8] = match &image.source {
            ImageSource::Embedded(bytes) => bytes,
            ImageSource::File(path) => {
                read = crate::gltf_io::read_image_file(path, MAX_IMAGE_FILE_BYTES)
                    .map_err(TextureError::Read)?;
                &read
            }
            ImageSource::Unavailable(reason) => {
                return Err(TextureError::Unavailable(reason.clone()))
            }
            ImageSource::Skipped => {
                return Err(TextureError::Unavailable(
                    "not read: the file was loaded without geometry (Geometry::Skip)".into(),
                ))
            }
        };
        let decoded = crate::codec::decode_image(bytes, crate::codec::DEFAULT_MAX_PIXELS)
            .map_err(TextureError::Decode)?;
        let (width, height) = (decoded.width, decoded.height);
        if width == 0 || height == 0 {
            return Err(TextureError::Empty);
        }
        let texels = decoded
            .pixels
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        Ok(Texture::from_level(width, height, texels))
    }

    /// A texture from level-0 texels (sRGB RGBA, row-major); builds the mip chain.
    pub fn from_level(width: u32, height: u32, texels: Vec<[u8; 4]>) -> Texture {
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            levels.push(downsample(last));
        }
        Texture { levels }
    }

    /// Width and height of level 0.
    pub fn size(&self) -> (u32, u32) {
        (self.levels[0].width, self.levels[0].height)
    }

    /// The level to use for a level-of-detail (log2 of texels per sample).
    pub fn level_for(&self, lod: f32) -> u8 {
        let max = (self.levels.len() - 1) as f32;
        (lod + 0.5).floor().clamp(0.0, max) as u8
    }

    /// The texel of `level` nearest to `uv`: linear RGB, alpha.
    #[inline]
    pub fn sample_nearest(&self, level: u8, uv: Vec2, wrap_s: Wrap, wrap_t: Wrap) -> Vec4 {
        let l = &self.levels[level as usize];
        let x = nearest(uv.x, l.width, wrap_s);
        let y = nearest(uv.y, l.height, wrap_t);
        linear(l.texels[y * l.width as usize + x])
    }

    /// Bilinear sample of `level` at `uv`: linear RGB, alpha.
    #[inline]
    pub fn sample(&self, level: u8, uv: Vec2, wrap_s: Wrap, wrap_t: Wrap) -> Vec4 {
        let l = &self.levels[level as usize];
        let (x0, x1, fx) = taps(uv.x, l.width, wrap_s);
        let (y0, y1, fy) = taps(uv.y, l.height, wrap_t);
        let w = l.width as usize;
        let fetch = |x: usize, y: usize| linear(l.texels[y * w + x]);
        let top = fetch(x0, y0).lerp(fetch(x1, y0), fx);
        let bottom = fetch(x0, y1).lerp(fetch(x1, y1), fx);
        top.lerp(bottom, fy)
    }
}

/// The two texel indices a bilinear fetch blends along one axis, and the weight of the second.
#[inline]
fn taps(coord: f32, size: u32, wrap: Wrap) -> (usize, usize, f32) {
    let n = size as i64;
    // Reduce first so that huge coordinates cannot overflow the integer texel index.
    let coord = match wrap {
        Wrap::Repeat => coord - coord.floor(),
        Wrap::MirroredRepeat => coord - 2.0 * (coord * 0.5).floor(),
        Wrap::ClampToEdge => coord.clamp(0.0, 1.0),
    };
    let x = coord * size as f32 - 0.5;
    let base = x.floor();
    let frac = x - base;
    let i = base as i64;
    (wrap_index(i, n, wrap), wrap_index(i + 1, n, wrap), frac)
}

/// An sRGB texel as linear RGB and alpha.
#[inline(always)]
fn linear([r, g, b, a]: [u8; 4]) -> Vec4 {
    Vec4::new(
        SRGB_TO_LINEAR[r as usize],
        SRGB_TO_LINEAR[g as usize],
        SRGB_TO_LINEAR[b as usize],
        a as f32 * (1.0 / 255.0),
    )
}

/// The index of the texel holding `coord` along one axis.
#[inline]
fn nearest(coord: f32, size: u32, wrap: Wrap) -> usize {
    let (i0, i1, frac) = taps(coord, size, wrap);
    if frac < 0.5 {
        i0
    } else {
        i1
    }
}

/// Texel index `i` of a row of `n` texels under `wrap`.
#[inline]
fn wrap_index(i: i64, n: i64, wrap: Wrap) -> usize {
    (match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
    }) as usize
}

/// The next mip level: each texel the linear-light mean of (up to) 2×2 texels.
fn downsample(l: &Level) -> Level {
    let (width, height) = ((l.width / 2).max(1), (l.height / 2).max(1));
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let mut sum = Vec4::ZERO;
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let sx = (2 * x + dx).min(l.width - 1);
                let sy = (2 * y + dy).min(l.height - 1);
                let [r, g, b, a] = l.texels[(sy * l.width + sx) as usize];
                let a = a as f32 / 255.0;
                // Premultiplied, so transparent texels do not bleed their colour.
                sum += Vec4::new(
                    SRGB_TO_LINEAR[r as usize] * a,
                    SRGB_TO_LINEAR[g as usize] * a,
                    SRGB_TO_LINEAR[b as usize] * a,
                    a,
                );
            }
            let m = sum * 0.25;
            let rgb = if m.w > 0.0 {
                m.truncate() / m.w
            } else {
                m.truncate()
            };
            texels.push([
                linear_to_srgb8(rgb.x),
                linear_to_srgb8(rgb.y),
                linear_to_srgb8(rgb.z),
                (m.w * 255.0 + 0.5) as u8,
            ]);
        }
    }
    Level {
        width,
        height,
        texels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4×1 texture with texels of red 0, 85, 170, 255 (sRGB).
    fn ramp() -> Texture {
        Texture::from_level(
            4,
            1,
            [0u8, 85, 170, 255]
                .iter()
                .map(|&r| [r, 0, 0, 255])
                .collect(),
        )
    }

    /// The sRGB red of a sample at `u` (v in the middle of the only row).
    fn red_at(t: &Texture, u: f32, wrap: Wrap) -> u8 {
        linear_to_srgb8(t.sample(0, Vec2::new(u, 0.5), wrap, wrap).x)
    }

    #[test]
    fn wrap_modes_pick_the_gltf_texels() {
        let t = ramp();
        let centre = |i: f32| (i + 0.5) / 4.0;
        // Texel centres map back exactly.
        for (i, r) in [0u8, 85, 170, 255].into_iter().enumerate() {
            assert_eq!(red_at(&t, centre(i as f32), Wrap::Repeat), r);
        }
        // One period to the right: repeat starts over, mirror runs backwards, clamp holds.
        assert_eq!(red_at(&t, centre(4.0), Wrap::Repeat), 0);
        assert_eq!(red_at(&t, centre(4.0), Wrap::MirroredRepeat), 255);
        assert_eq!(red_at(&t, centre(5.0), Wrap::MirroredRepeat), 170);
        assert_eq!(red_at(&t, centre(5.0), Wrap::ClampToEdge), 255);
        // Negative coordinates.
        assert_eq!(red_at(&t, centre(-1.0), Wrap::Repeat), 255);
        assert_eq!(red_at(&t, centre(-1.0), Wrap::MirroredRepeat), 0);
        assert_eq!(red_at(&t, centre(-1.0), Wrap::ClampToEdge), 0);
        // Far away, still exact and in range.
        assert_eq!(red_at(&t, 1.0e6 + centre(2.0), Wrap::Repeat), 170);
        assert_eq!(red_at(&t, -1.0e6, Wrap::ClampToEdge), 0);
    }

    #[test]
    fn the_edge_of_a_repeating_texture_blends_its_two_ends() {
        let t = ramp();
        // u = 0 lies halfway between the last and the first texel.
        let mid = t
            .sample(0, Vec2::new(0.0, 0.5), Wrap::Repeat, Wrap::Repeat)
            .x;
        assert!((mid - 0.5).abs() < 1e-6, "{mid}");
        let clamped = t
            .sample(0, Vec2::new(0.0, 0.5), Wrap::ClampToEdge, Wrap::ClampToEdge)
            .x;
        assert_eq!(clamped, 0.0);
    }

    #[test]
    fn mip_levels_average_in_linear_light_down_to_one_texel() {
        let t = Texture::from_level(
            2,
            2,
            vec![
                [0, 0, 0, 255],
                [255, 255, 255, 255],
                [0, 0, 0, 255],
                [255, 255, 255, 255],
            ],
        );
        assert_eq!(t.levels.len(), 2);
        // Half black, half white is linear 0.5: sRGB 188, not 128.
        assert_eq!(t.levels[1].texels[0], [188, 188, 188, 255]);
        assert_eq!(t.level_for(-3.0), 0);
        assert_eq!(t.level_for(0.7), 1);
        assert_eq!(t.level_for(9.0), 1);
    }
}
