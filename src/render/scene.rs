//! The posed scene: world-space geometry of every drawn primitive, its material resolved and
//! its textures decoded (lazily: only images a drawn material uses, each once per render).
//!
//! Culling needs to know which way a triangle faces after posing. glTF's front faces wind
//! counter-clockwise, and a transform with a negative determinant (a mirror) flips that. For a
//! static mesh the transform is the node's world matrix; for a skinned one it is each vertex's
//! blended joint matrix, which [`Mirror`] records only when some joint matrix actually mirrors
//! (otherwise every blend of positive-determinant matrices is taken as positive, the usual case).

use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec4};

use super::draw::{Draw, Mirror, TextureUse};
use super::error::RenderWarning;
use super::texture::Texture;
use crate::model::geometry::{
    instance_geometry_in_place, instance_geometry_morphed, instance_is_morphed, GeometryScratch,
};
use crate::model::mesh::{AlphaMode, ImageSource, Influences, Primitive, Topology, UvTransform};
use crate::model::morph::MorphWeights;
use crate::model::pose::WorldTransforms;
use crate::model::rig::Rig;
use crate::model::skin::SkinnedVertices;

/// One drawn primitive's posed geometry.
#[derive(Debug)]
struct Part {
    instance: usize,
    primitive: usize,
    geometry: SkinnedVertices,
    mirror: Mirror,
    /// The base colour texture's coordinates after its `KHR_texture_transform`, when it has one.
    transformed_uv: Option<Vec<Vec2>>,
    /// The image the base colour texture draws (its fallback when its own did not decode).
    image: Option<usize>,
}

/// The posed geometry of every triangle primitive and the textures its materials use.
#[derive(Debug)]
pub(crate) struct Scene {
    parts: Vec<Part>,
    /// Decoded images, by index into `rig.images`: `None` when no drawn material uses one,
    /// `Some(None)` when it could not be read or decoded (the mesh is drawn untextured).
    textures: Vec<Option<Option<Texture>>>,
}

impl Scene {
    /// Poses every mesh instance of `rig` (with the pose's morph weights `morphs`) and, with
    /// `decode_textures`, decodes the textures its materials use; a texture that cannot be read
    /// or decoded is left out with one warning. Without, the scene is geometry alone (what
    /// framing needs).
    pub fn build(
        rig: &Rig,
        world: &WorldTransforms,
        morphs: &MorphWeights,
        decode_textures: bool,
    ) -> (Scene, Vec<RenderWarning>) {
        Scene::build_from(rig, world, morphs, decode_textures, Vec::new())
    }

    /// Moves the bind-pose positions and normals out of every primitive of `rig` that
    /// [`Scene::build_from`] can pose in place: those of a mesh that one instance draws, with
    /// no morph target active under `morphs`. One entry per instance (`None` for the others).
    /// The rig is left without them: for a render that owns it and reads its bind pose no more.
    pub fn take_bind_pose(
        rig: &mut Rig,
        morphs: &MorphWeights,
    ) -> Vec<Option<Vec<SkinnedVertices>>> {
        let mut uses = vec![0usize; rig.meshes.len()];
        for inst in &rig.instances {
            if let Some(u) = uses.get_mut(inst.mesh) {
                *u += 1;
            }
        }
        let takes: Vec<bool> = rig
            .instances
            .iter()
            .map(|inst| uses[inst.mesh] == 1 && !instance_is_morphed(rig, morphs, inst))
            .collect();
        let mut taken = vec![None; rig.instances.len()];
        for (i, take) in takes.into_iter().enumerate() {
            if !take {
                continue;
            }
            let mesh = rig.instances[i].mesh;
            taken[i] = Some(
                rig.meshes[mesh]
                    .primitives
                    .iter_mut()
                    .map(|p| SkinnedVertices {
                        positions: std::mem::take(&mut p.positions),
                        normals: p.normals.take().unwrap_or_default(),
                    })
                    .collect(),
            );
        }
        taken
    }

    /// [`Scene::build`], posing in place the bind poses `taken` by [`Scene::take_bind_pose`]
    /// from this rig (empty for none): the same scene, without a second copy of them.
    pub fn build_from(
        rig: &Rig,
        world: &WorldTransforms,
        morphs: &MorphWeights,
        decode_textures: bool,
        mut taken: Vec<Option<Vec<SkinnedVertices>>>,
    ) -> (Scene, Vec<RenderWarning>) {
        let mut scratch = GeometryScratch::default();
        let mut joints = Vec::new();
        let mut parts = Vec::new();
        let mut textures: Vec<Option<Option<Texture>>> = vec![None; rig.images.len()];
        let mut warnings = Vec::new();
        for (i, inst) in rig.instances.iter().enumerate() {
            let geometry = match taken.get_mut(i).and_then(Option::take) {
                Some(mut geometry) => {
                    instance_geometry_in_place(rig, world, inst, &mut scratch, &mut geometry);
                    geometry
                }
                None => {
                    let mut geometry = Vec::new();
                    instance_geometry_morphed(
                        rig,
                        world,
                        morphs,
                        inst,
                        &mut scratch,
                        &mut geometry,
                    );
                    geometry
                }
            };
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
                    (Some(_), Some(infl)) => {
                        skinned_mirror(infl, &joints, geometry.positions.len())
                    }
                    _ => Mirror::Uniform(node_mirrored),
                };
                let (mut transformed_uv, mut image) = (None, None);
                if let Some((t, uv)) = texture_of(rig, prim).filter(|_| decode_textures) {
                    transformed_uv = base_color_transform(rig, prim)
                        .map(|transform| uv.iter().map(|&st| transform.apply(st)).collect());
                    let fallback = base_color_fallback(rig, prim);
                    // Decodes image `k` once; a failure is said once, as a fallback if the
                    // texture has one.
                    let mut decode = |k: usize, fallback: Option<usize>| {
                        if textures[k].is_none() {
                            textures[k] = Some(match Texture::decode(&rig.images[k]) {
                                Ok(texture) => Some(texture),
                                // The loader has said why an unavailable image is; drawn
                                // without it, it needs no second line.
                                Err(_)
                                    if fallback.is_none()
                                        && matches!(
                                            rig.images[k].source,
                                            ImageSource::Unavailable(_)
                                        ) =>
                                {
                                    None
                                }
                                Err(error) => {
                                    let image_source = rig.images[k].source.clone();
                                    warnings.push(match fallback {
                                        Some(fallback) => RenderWarning::TextureFallback {
                                            image: k,
                                            image_source,
                                            fallback,
                                            error,
                                        },
                                        None => RenderWarning::Texture {
                                            image: k,
                                            image_source,
                                            error,
                                        },
                                    });
                                    None
                                }
                            });
                        }
                        matches!(textures[k], Some(Some(_)))
                    };
                    image = if decode(t, fallback) {
                        Some(t)
                    } else {
                        fallback.filter(|&f| f < rig.images.len() && decode(f, None))
                    };
                }
                parts.push(Part {
                    instance: i,
                    primitive: p,
                    geometry,
                    mirror,
                    transformed_uv,
                    image,
                });
            }
        }
        (Scene { parts, textures }, warnings)
    }

    /// Every posed vertex position.
    pub fn positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.parts
            .iter()
            .flat_map(|p| p.geometry.positions.iter().copied())
    }

    /// Every part's posed vertex positions, one list a part.
    pub fn position_lists(&self) -> impl Iterator<Item = &[Vec3]> + '_ {
        self.parts.iter().map(|p| p.geometry.positions.as_slice())
    }

    /// The draws, in instance and primitive order.
    pub fn draws<'a>(&'a self, rig: &'a Rig) -> Vec<Draw<'a>> {
        self.parts
            .iter()
            .map(|part| {
                let prim =
                    &rig.meshes[rig.instances[part.instance].mesh].primitives[part.primitive];
                let material = prim.material.and_then(|m| rig.materials.get(m));
                let textured = texture_of(rig, prim);
                let uv = match (&part.transformed_uv, textured) {
                    (Some(uv), _) => Some(uv.as_slice()),
                    (None, Some((_, uv))) => Some(uv),
                    (None, None) => None,
                };
                let texture = part.image.and_then(|t| {
                    let r = material?.base_color_texture.as_ref()?;
                    Some(TextureUse {
                        texture: self.textures[t].as_ref()?.as_ref()?,
                        wrap_s: r.wrap_s,
                        wrap_t: r.wrap_t,
                        magnify: r.magnify,
                        minify: r.minify,
                    })
                });
                let g = &part.geometry;
                Draw {
                    positions: &g.positions,
                    normals: (!g.normals.is_empty()).then_some(g.normals.as_slice()),
                    uv,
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

/// The image a primitive's base colour texture samples and the coordinates it reads, if it
/// can be drawn: the texture reads `TEXCOORD_0` or `TEXCOORD_1` (the sets the loader keeps) and
/// the primitive has that set.
fn texture_of<'a>(rig: &Rig, prim: &'a Primitive) -> Option<(usize, &'a [Vec2])> {
    let material = rig.materials.get(prim.material?)?;
    let t = material.base_color_texture.as_ref()?;
    let uv = match t.tex_coord {
        0 => prim.uv0.as_deref()?,
        1 => prim.uv1.as_deref()?,
        _ => return None,
    };
    (t.image < rig.images.len()).then_some((t.image, uv))
}

/// The fallback image of a primitive's base colour texture, if it has one.
fn base_color_fallback(rig: &Rig, prim: &Primitive) -> Option<usize> {
    let material = rig.materials.get(prim.material?)?;
    material.base_color_texture.as_ref()?.fallback
}

/// The `KHR_texture_transform` of a primitive's base colour texture, if it has one.
fn base_color_transform(rig: &Rig, prim: &Primitive) -> Option<UvTransform> {
    let material = rig.materials.get(prim.material?)?;
    material.base_color_texture.as_ref()?.transform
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
        let m = skinned_mirror(&infl, &joints[..1], 3);
        assert!(matches!(m, Mirror::Uniform(false)), "{m:?}");
        assert!(
            Mirror::PerVertex(vec![true, true, false]).triangle([0, 1, 2]),
            "two of three mirrored vertices mirror the triangle"
        );
        assert!(
            !Mirror::PerVertex(vec![true, false, false]).triangle([0, 1, 2]),
            "one of three does not"
        );
    }
}
