//! Shading of one point: perspective-correct attributes, material colour and lighting.
//!
//! The rasteriser only finds which triangle is nearest at each sample (a visibility buffer);
//! shading runs afterwards on what is visible (see [`super::frame`] for where), so hidden
//! surfaces cost nothing to shade. Attributes come from planes that are affine in screen space
//! (the barycentric coordinates divided by w) and one division, which a normal, needing only a
//! direction, does without.
//!
//! Lighting is a preview's, not a physically based renderer's: a key light from just above and
//! to the left of the camera (Lambert), a rim light from behind and above on the other side
//! (Lambert, so only edges turned away from the camera catch it), and a sky/ground hemisphere
//! ambient, so the form reads from any view and its outline parts from the background. Everything is computed in
//! linear light: glTF's factors and vertex colours are linear, textures are sRGB-encoded and
//! decoded by [`super::color`]'s table; the image is encoded back to sRGB there too.

use glam::{Vec3, Vec3A, Vec4};

use super::draw::Draw;
use super::frame::Triangles;
use super::raster::Tri;
use crate::model::mesh::AlphaMode;

/// The key light's strength.
const KEY: f32 = 0.62;
/// Ambient light from above (a normal pointing up receives this much).
const SKY: f32 = 0.28;
/// Ambient light from below.
const GROUND: f32 = 0.08;
/// The rim light's strength.
const RIM: f32 = 0.5;

/// The area a shading result stands for, which picks the texture's mip level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Footprint {
    /// One sample.
    Sample = 0,
    /// A whole pixel (`ssaa`² samples).
    Pixel = 1,
}

/// Shades the samples of a frame's triangles.
pub(crate) struct Shader<'a> {
    /// The frame's draws.
    pub draws: &'a [Draw<'a>],
    /// The frame's triangles, in segments (see [`Triangles::get`] for their ids).
    pub segments: &'a [Triangles],
    /// Unit direction toward the key light, world space.
    pub light: Vec3A,
    /// Unit direction toward the rim light, world space.
    pub rim: Vec3A,
}

impl Shader<'_> {
    /// Perspective-correct weights of the triangle's source vertices at sample-space `(x, y)`,
    /// scaled by a positive factor q (they sum to q), and q: a direction needs no division.
    #[inline(always)]
    fn scaled_weights(&self, tri: &Tri, corners: &[[Vec3; 3]], x: f32, y: f32) -> (Vec3A, f32) {
        let origin = tri.origin();
        let dx = x - origin[0];
        let dy = y - origin[1];
        // Stored unpadded (the record is 12 bytes shorter), computed in SIMD lanes as before.
        let p = Vec3A::new(tri.persp_q, 0.0, 0.0)
            + Vec3A::from(tri.persp_dx) * dx
            + Vec3A::from(tri.persp_dy) * dy;
        let w = Vec3A::new(p.x - p.y - p.z, p.y, p.z);
        let w = match corners.get(tri.corners as usize) {
            Some([c0, c1, c2]) => {
                Vec3A::from(*c0) * w.x + Vec3A::from(*c1) * w.y + Vec3A::from(*c2) * w.z
            }
            None => w,
        };
        (w, p.x)
    }

    /// Base colour (linear RGB, alpha) of draw `d` at scaled weights `(w, q)`.
    #[inline(always)]
    fn base_color(&self, d: &Draw, tri: &Tri, (w, q): (Vec3A, f32), footprint: Footprint) -> Vec4 {
        let mut color = d.base_color;
        if d.texture.is_none() && d.colors.is_none() {
            return color;
        }
        let [a, b, c] = tri.verts.map(|v| v as usize);
        let w = w * (1.0 / q);
        if let (Some(t), Some(uv)) = (&d.texture, d.uv) {
            let st = uv[a] * w.x + uv[b] * w.y + uv[c] * w.z;
            let (level, f) = (tri.levels[footprint as usize], footprint as usize);
            color *= if tri.nearest[f] {
                t.texture.sample_nearest(level, st, t.wrap_s, t.wrap_t)
            } else {
                t.texture.sample(level, st, t.wrap_s, t.wrap_t)
            };
        }
        if let Some(colors) = d.colors {
            color *= colors[a] * w.x + colors[b] * w.y + colors[c] * w.z;
        }
        color
    }

    /// The material's alpha at sample-space `(x, y)` (for alpha masks).
    #[inline]
    pub fn alpha(&self, t: u32, x: f32, y: f32) -> f32 {
        let (tri, corners) = Triangles::get(self.segments, t);
        let d = &self.draws[tri.draw as usize];
        self.base_color(
            d,
            tri,
            self.scaled_weights(tri, corners, x, y),
            Footprint::Sample,
        )
        .w
    }

    /// The lit colour of triangle `t` at sample-space `(x, y)`, texture filtered for
    /// `footprint`: linear RGB premultiplied by alpha (alpha is 1 except for blended materials).
    #[inline(always)]
    pub fn shade(&self, t: u32, x: f32, y: f32, footprint: Footprint) -> Vec4 {
        let (tri, corners) = Triangles::get(self.segments, t);
        let d = &self.draws[tri.draw as usize];
        let weights = self.scaled_weights(tri, corners, x, y);
        let w = weights.0;
        let [a, b, c] = tri.verts.map(|v| v as usize);
        let normal = match d.normals {
            Some(n) => Vec3A::from(n[a]) * w.x + Vec3A::from(n[b]) * w.y + Vec3A::from(n[c]) * w.z,
            None => {
                let p = d.positions;
                Vec3A::from(p[b] - p[a]).cross(Vec3A::from(p[c] - p[a]))
            }
        } * tri.normal_sign;
        let base = self.base_color(d, tri, weights, footprint);
        let rgb = base.truncate() * light(normal, self.light, self.rim);
        match d.alpha {
            AlphaMode::Blend => {
                let alpha = base.w.clamp(0.0, 1.0);
                (rgb * alpha).extend(alpha)
            }
            AlphaMode::Opaque | AlphaMode::Mask(_) => rgb.extend(1.0),
        }
    }
}

/// The light reaching a surface with normal direction `n` (any length; a zero normal gets the
/// mean ambient).
#[inline(always)]
fn light(n: Vec3A, key: Vec3A, rim: Vec3A) -> f32 {
    let length2 = n.length_squared();
    let inv = if length2 > 0.0 {
        1.0 / length2.sqrt()
    } else {
        0.0
    };
    let hemisphere = 0.5 + 0.5 * n.y * inv;
    GROUND
        + (SKY - GROUND) * hemisphere
        + KEY * (n.dot(key) * inv).max(0.0)
        + RIM * (n.dot(rim) * inv).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surfaces_facing_the_key_light_are_brightest_and_none_are_black() {
        let key = Vec3A::Z;
        // A rim light from behind (-Z) and above.
        let rim = Vec3A::new(0.0, 0.6, -0.8);
        let light = |n| light(n, key, rim);
        let facing = light(key * 3.0);
        let side = light(Vec3A::X);
        let away = light(-key);
        // The back catches the rim light, but less than the front catches the key.
        assert!(
            facing > side && facing > away && side > 0.1 && away > 0.1,
            "{facing} {side} {away}"
        );
        let (up, down) = (light(Vec3A::Y), light(Vec3A::NEG_Y));
        assert!(up > down, "sky {up} brighter than ground {down}");
        assert_eq!(light(Vec3A::ZERO), GROUND + 0.5 * (SKY - GROUND));
        // A silhouette edge turned up and away from the camera catches the rim light; the same
        // edge turned down does not.
        let (edge_up, edge_down) = (
            light(Vec3A::new(0.0, 0.7, -0.7)),
            light(Vec3A::new(0.0, -0.7, -0.7)),
        );
        assert!(
            edge_up > edge_down + 0.3 * RIM,
            "rim {edge_up} vs {edge_down}"
        );
    }
}
