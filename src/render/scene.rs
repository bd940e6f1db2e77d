//! The posed scene: world-space geometry of every drawn primitive, its material resolved and
//! its textures decoded (lazily: only images a drawn material uses, each once per render).
//!
//! Culling needs to know which way a triangle faces after posing. glTF's front faces wind
//! counter-clockwise, and a transform with a negative determinant (a mirror) flips that. For a
//! static mesh the transform is the node's world matrix; for a skinned one it is each vertex's
//! blended joint matrix, which [`Mirror`] records only when some joint matrix actually mirrors
//! (otherwise every blend of positive-determinant matrices is taken as positive, the usual case).

use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec4};

use super::texture::Texture;
use super::RenderError;
use crate::model::geometry::{instance_geometry, GeometryScratch};
use crate::model::mesh::{AlphaMode, Influences, Primitive, Topology, Wrap};
use crate::model::pose::WorldTransforms;
use crate::model::rig::Rig;
use crate::model::skin::SkinnedVertices;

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

/// One drawn primitive's posed geometry.
#[derive(Debug)]
struct Part {
    instance: usize,
    primitive: usize,
    geometry: SkinnedVertices,
    mirror: Mirror,
}

/// The posed geometry of every triangle primitive and the textures its materials use.
#[derive(Debug)]
pub(crate) struct Scene {
    parts: Vec<Part>,
    /// Decoded images, by index into `rig.images`; `None` when no drawn material uses one.
    textures: Vec<Option<Texture>>,
}

/// A base colour texture as a draw samples it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TextureUse<'a> {
    pub texture: &'a Texture,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
}

/// A primitive ready to rasterise and shade.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Draw<'a> {
    /// World-space positions.
    pub positions: &'a [Vec3],
    /// World-space unit normals (flat shading without them).
    pub normals: Option<&'a [Vec3]>,
    /// `TEXCOORD_0`.
    pub uv: Option<&'a [Vec2]>,
    /// `COLOR_0` (linear RGBA).
    pub colors: Option<&'a [Vec4]>,
    /// The triangles.
    pub triangles: &'a [[u32; 3]],
    /// Which vertices are mirrored.
    pub mirror: &'a Mirror,
    /// `baseColorFactor`.
    pub base_color: Vec4,
    /// `baseColorTexture` when it reads `TEXCOORD_0` and the primitive has it.
    pub texture: Option<TextureUse<'a>>,
    /// Alpha mode.
    pub alpha: AlphaMode,
    /// Whether back faces are drawn.
    pub double_sided: bool,
}

impl Scene {
    /// Poses every mesh instance of `rig` and decodes the textures its materials use.
    pub fn build(rig: &Rig, world: &WorldTransforms) -> Result<Scene, RenderError> {
        let mut scratch = GeometryScratch::default();
        let mut joints = Vec::new();
        let mut parts = Vec::new();
        let mut textures: Vec<Option<Texture>> = vec![None; rig.images.len()];
        for (i, inst) in rig.instances.iter().enumerate() {
            let mut geometry = Vec::new();
            instance_geometry(rig, world, inst, &mut scratch, &mut geometry);
            if let Some(s) = inst.skin {
                rig.skins[s].joint_matrices(world, &mut joints);
            }
            let node_mirrored = world.matrices[inst.node].matrix3.determinant() < 0.0;
            let mesh = &rig.meshes[inst.mesh];
            for (p, (prim, geometry)) in mesh.primitives.iter().zip(geometry).enumerate() {
                if prim.topology != Topology::Triangles || prim.triangles.is_empty() {
                    continue;
                }
                let mirror = match (inst.skin, &prim.influences) {
                    (Some(_), Some(infl)) => skinned_mirror(infl, &joints, prim.positions.len()),
                    _ => Mirror::Uniform(node_mirrored),
                };
                if let Some(t) = texture_of(rig, prim) {
                    if textures[t].is_none() {
                        let texture = Texture::decode(&rig.images[t])
                            .map_err(|message| RenderError::Image { index: t, message })?;
                        textures[t] = Some(texture);
                    }
                }
                parts.push(Part {
                    instance: i,
                    primitive: p,
                    geometry,
                    mirror,
                });
            }
        }
        Ok(Scene { parts, textures })
    }

    /// Every posed vertex position.
    pub fn positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.parts
            .iter()
            .flat_map(|p| p.geometry.positions.iter().copied())
    }

    /// The draws, in instance and primitive order.
    pub fn draws<'a>(&'a self, rig: &'a Rig) -> Vec<Draw<'a>> {
        self.parts
            .iter()
            .map(|part| {
                let prim =
                    &rig.meshes[rig.instances[part.instance].mesh].primitives[part.primitive];
                let material = prim.material.and_then(|m| rig.materials.get(m));
                let texture = texture_of(rig, prim).and_then(|t| {
                    let r = material?.base_color_texture.as_ref()?;
                    Some(TextureUse {
                        texture: self.textures[t].as_ref()?,
                        wrap_s: r.wrap_s,
                        wrap_t: r.wrap_t,
                    })
                });
                let g = &part.geometry;
                Draw {
                    positions: &g.positions,
                    normals: (!g.normals.is_empty()).then_some(g.normals.as_slice()),
                    uv: prim.uv0.as_deref(),
                    colors: prim.colors.as_deref(),
                    triangles: &prim.triangles,
                    mirror: &part.mirror,
                    // glTF's default material: white, opaque, single-sided.
                    base_color: material.map_or(Vec4::ONE, |m| m.base_color),
                    texture,
                    alpha: material.map_or(AlphaMode::Opaque, |m| m.alpha_mode),
                    double_sided: material.is_some_and(|m| m.double_sided),
                }
            })
            .collect()
    }
}

/// The image a primitive's base colour texture samples, if it can be drawn: the texture reads
/// `TEXCOORD_0` (the only set the loader keeps) and the primitive has it.
fn texture_of(rig: &Rig, prim: &Primitive) -> Option<usize> {
    let material = rig.materials.get(prim.material?)?;
    let t = material.base_color_texture.as_ref()?;
    (t.tex_coord == 0 && prim.uv0.is_some() && t.image < rig.images.len()).then_some(t.image)
}

/// Which vertices the skin mirrors: the sign of the determinant of each vertex's blended joint
/// matrix, computed only when some joint matrix has a negative determinant.
fn skinned_mirror(infl: &Influences, joints: &[Affine3A], vertices: usize) -> Mirror {
    if joints.iter().all(|m| m.matrix3.determinant() >= 0.0) {
        return Mirror::Uniform(false);
    }
    let mut flags: Vec<bool> = (0..vertices)
        .map(|v| {
            let mut m = Mat3A::ZERO;
            for set in &infl.sets {
                for (&j, &w) in set.joints[v].iter().zip(&set.weights[v]) {
                    m += joints[j as usize].matrix3 * w;
                }
            }
            m.determinant() < 0.0
        })
        .collect();
    // Unweighted vertices keep their bind position: not mirrored.
    for &v in &infl.unweighted {
        flags[v as usize] = false;
    }
    Mirror::PerVertex(flags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::InfluenceSet;

    #[test]
    fn a_skin_mirrors_the_vertices_its_mirroring_joints_dominate() {
        let joints = [
            Affine3A::IDENTITY,
            Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
        ];
        let infl = Influences {
            sets: vec![InfluenceSet {
                joints: vec![[0, 1, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0]],
                weights: vec![[0.9, 0.1, 0.0, 0.0], [0.2, 0.8, 0.0, 0.0], [0.0; 4]],
            }],
            unweighted: vec![2],
        };
        let Mirror::PerVertex(flags) = skinned_mirror(&infl, &joints, 3) else {
            panic!("mixed joints need per-vertex flags");
        };
        assert_eq!(flags, vec![false, true, false]);
        assert!(matches!(
            skinned_mirror(&infl, &joints[..1], 3),
            Mirror::Uniform(false)
        ));
        assert!(Mirror::PerVertex(vec![true, true, false]).triangle([0, 1, 2]));
        assert!(!Mirror::PerVertex(vec![true, false, false]).triangle([0, 1, 2]));
    }
}
