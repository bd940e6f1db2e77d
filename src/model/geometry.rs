//! World-space geometry of every mesh instance in a pose: morph targets applied first, then
//! skinned where the node has a skin, otherwise the node's world transform applied to the mesh.

use glam::{Affine3A, Vec3};

use crate::model::morph::{active_targets, apply_morphs, MorphWeights, MorphedVertices};
use crate::model::pose::WorldTransforms;
use crate::model::rig::{Bounds, MeshInstance, Rig};
use crate::model::skin::{
    skin_vertices_in_place, skin_vertices_morphed, skinned_bounds, transform_normal,
    SkinnedVertices,
};

/// Reusable buffers for [`instance_geometry`].
#[derive(Debug, Default)]
pub struct GeometryScratch {
    joint_matrices: Vec<Affine3A>,
    morphed: MorphedVertices,
}

/// Fills `out` (one entry per primitive) with the instance's world-space positions and normals,
/// with the file's morph weights (see [`instance_geometry_morphed`] for a pose's).
pub fn instance_geometry(
    rig: &Rig,
    world: &WorldTransforms,
    instance: &MeshInstance,
    scratch: &mut GeometryScratch,
    out: &mut Vec<SkinnedVertices>,
) {
    instance_geometry_morphed(rig, world, &MorphWeights::new(), instance, scratch, out);
}

/// Fills `out` (one entry per primitive) with the instance's world-space positions and normals
/// under the pose's morph weights `morphs` (nodes it does not set keep the file's weights):
/// targets displace the vertices, then the skin (or the node) transforms them.
pub fn instance_geometry_morphed(
    rig: &Rig,
    world: &WorldTransforms,
    morphs: &MorphWeights,
    instance: &MeshInstance,
    scratch: &mut GeometryScratch,
    out: &mut Vec<SkinnedVertices>,
) {
    let mesh = &rig.meshes[instance.mesh];
    let weights = rig.morph_weights(morphs, instance);
    out.resize_with(mesh.primitives.len(), SkinnedVertices::default);
    if let Some(skin) = instance.skin {
        rig.skins[skin].joint_matrices(world, &mut scratch.joint_matrices);
    }
    let node_world = world.matrices[instance.node];
    for (prim, dst) in mesh.primitives.iter().zip(out.iter_mut()) {
        let morphed = &mut scratch.morphed;
        if let (Some(infl), Some(_)) = (&prim.influences, instance.skin) {
            skin_vertices_morphed(
                infl,
                &scratch.joint_matrices,
                (&prim.positions, prim.normals.as_deref()),
                (&prim.targets, weights),
                morphed,
                dst,
            );
            continue;
        }
        let (positions, normals) = if apply_morphs(
            &prim.positions,
            prim.normals.as_deref(),
            &prim.targets,
            weights,
            morphed,
        ) {
            let normals = prim.normals.as_ref().map(|_| morphed.normals.as_slice());
            (morphed.positions.as_slice(), normals)
        } else {
            (prim.positions.as_slice(), prim.normals.as_deref())
        };
        dst.positions.clear();
        dst.positions
            .extend(positions.iter().map(|&p| node_world.transform_point3(p)));
        dst.normals.clear();
        if let Some(normals) = normals {
            dst.normals.extend(
                normals
                    .iter()
                    .map(|&n| transform_normal(&node_world.matrix3, n)),
            );
        }
    }
}

/// [`instance_geometry_morphed`] of an instance with no active morph target, in place: `out`
/// holds, one entry per primitive, the bind-pose positions and normals (moved out of the rig
/// by a caller that needs them no more), and on return the world-space ones, to the bit.
pub fn instance_geometry_in_place(
    rig: &Rig,
    world: &WorldTransforms,
    instance: &MeshInstance,
    scratch: &mut GeometryScratch,
    out: &mut [SkinnedVertices],
) {
    let mesh = &rig.meshes[instance.mesh];
    if let Some(skin) = instance.skin {
        rig.skins[skin].joint_matrices(world, &mut scratch.joint_matrices);
    }
    let node_world = world.matrices[instance.node];
    for (prim, dst) in mesh.primitives.iter().zip(out.iter_mut()) {
        if let (Some(infl), Some(_)) = (&prim.influences, instance.skin) {
            skin_vertices_in_place(infl, &scratch.joint_matrices, dst);
            continue;
        }
        for p in &mut dst.positions {
            *p = node_world.transform_point3(*p);
        }
        for n in &mut dst.normals {
            *n = transform_normal(&node_world.matrix3, *n);
        }
    }
}

/// Whether any primitive of `instance`'s mesh has a morph target of non-zero weight under
/// `morphs` (see [`instance_geometry_morphed`]).
pub fn instance_is_morphed(rig: &Rig, morphs: &MorphWeights, instance: &MeshInstance) -> bool {
    let weights = rig.morph_weights(morphs, instance);
    rig.meshes[instance.mesh]
        .primitives
        .iter()
        .any(|p| active_targets(&p.targets, weights).next().is_some())
}

/// The bounds of every mesh instance in the pose, or of the nodes when there is no geometry,
/// with the file's morph weights (see [`posed_bounds_morphed`] for a pose's).
pub fn posed_bounds(rig: &Rig, world: &WorldTransforms) -> Option<Bounds> {
    posed_bounds_morphed(rig, world, &MorphWeights::new())
}

/// [`posed_bounds`] under the pose's morph weights `morphs`.
pub fn posed_bounds_morphed(
    rig: &Rig,
    world: &WorldTransforms,
    morphs: &MorphWeights,
) -> Option<Bounds> {
    let mut scratch = GeometryScratch::default();
    let mut prims = Vec::new();
    let mut bounds: Option<Bounds> = None;
    let mut add = |b: Option<Bounds>| {
        if let Some(b) = b {
            bounds = Some(bounds.map_or(b, |a| a.union(b)));
        }
    };
    for inst in &rig.instances {
        let mesh = &rig.meshes[inst.mesh];
        let weights = rig.morph_weights(morphs, inst);
        let morphed = mesh
            .primitives
            .iter()
            .any(|p| active_targets(&p.targets, weights).next().is_some());
        if morphed {
            instance_geometry_morphed(rig, world, morphs, inst, &mut scratch, &mut prims);
            for p in &prims {
                add(Bounds::of(p.positions.iter().copied()));
            }
            continue;
        }
        // Without active morph targets the bounds need no posed copy of the vertices (and
        // never their normals): the same positions, folded as they are computed.
        if let Some(skin) = inst.skin {
            rig.skins[skin].joint_matrices(world, &mut scratch.joint_matrices);
        }
        let node_world = world.matrices[inst.node];
        for prim in &mesh.primitives {
            add(match (&prim.influences, inst.skin) {
                (Some(infl), Some(_)) => {
                    skinned_bounds(infl, &scratch.joint_matrices, &prim.positions)
                }
                _ => Bounds::of(
                    prim.positions
                        .iter()
                        .map(|&p| node_world.transform_point3(p)),
                ),
            });
        }
    }
    bounds.or_else(|| Bounds::of(world.matrices.iter().map(|m| Vec3::from(m.translation))))
}

/// [`character_size`] of a set of points (joint positions, say): the largest side of their
/// bounding box, 1 when they have no extent.
pub(crate) fn points_size(points: &[Vec3]) -> f32 {
    character_size(Bounds::of(points.iter().copied()))
}

/// The character's size used for relative tolerances: the largest side of its posed bounds
/// (1 when the rig has no extent at all).
pub fn character_size(bounds: Option<Bounds>) -> f32 {
    bounds
        .map(|b| b.max_extent())
        .filter(|&h| h > 0.0 && h.is_finite())
        .unwrap_or(1.0)
}
