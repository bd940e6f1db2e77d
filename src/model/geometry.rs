//! World-space geometry of every mesh instance in a pose: skinned where the node has a skin,
//! otherwise the node's world transform applied to the mesh.

use glam::{Affine3A, Vec3};

use crate::model::pose::WorldTransforms;
use crate::model::rig::{Bounds, MeshInstance, Rig};
use crate::model::skin::{skin_vertices, transform_normal, SkinnedVertices};

/// Reusable buffers for [`instance_geometry`].
#[derive(Debug, Default)]
pub struct GeometryScratch {
    joint_matrices: Vec<Affine3A>,
}

/// Fills `out` (one entry per primitive) with the instance's world-space positions and normals.
pub fn instance_geometry(
    rig: &Rig,
    world: &WorldTransforms,
    instance: &MeshInstance,
    scratch: &mut GeometryScratch,
    out: &mut Vec<SkinnedVertices>,
) {
    let mesh = &rig.meshes[instance.mesh];
    out.resize_with(mesh.primitives.len(), SkinnedVertices::default);
    if let Some(skin) = instance.skin {
        rig.skins[skin].joint_matrices(world, &mut scratch.joint_matrices);
    }
    let node_world = world.matrices[instance.node];
    for (prim, dst) in mesh.primitives.iter().zip(out.iter_mut()) {
        match (&prim.influences, instance.skin) {
            (Some(infl), Some(_)) => skin_vertices(
                infl,
                &scratch.joint_matrices,
                &prim.positions,
                prim.normals.as_deref(),
                dst,
            ),
            _ => {
                dst.positions.clear();
                dst.positions.extend(
                    prim.positions
                        .iter()
                        .map(|&p| node_world.transform_point3(p)),
                );
                dst.normals.clear();
                if let Some(normals) = &prim.normals {
                    dst.normals.extend(
                        normals
                            .iter()
                            .map(|&n| transform_normal(&node_world.matrix3, n)),
                    );
                }
            }
        }
    }
}

/// The bounds of every mesh instance in the pose, or of the nodes when there is no geometry.
pub fn posed_bounds(rig: &Rig, world: &WorldTransforms) -> Option<Bounds> {
    let mut scratch = GeometryScratch::default();
    let mut prims = Vec::new();
    let mut bounds: Option<Bounds> = None;
    for inst in &rig.instances {
        instance_geometry(rig, world, inst, &mut scratch, &mut prims);
        for p in &prims {
            if let Some(b) = Bounds::of(p.positions.iter().copied()) {
                bounds = Some(bounds.map_or(b, |a| a.union(b)));
            }
        }
    }
    bounds.or_else(|| Bounds::of(world.matrices.iter().map(|m| Vec3::from(m.translation))))
}

/// The character's size used for relative tolerances: the largest side of its posed bounds
/// (1 when the rig has no extent at all).
pub fn character_size(bounds: Option<Bounds>) -> f32 {
    bounds
        .map(|b| b.max_extent())
        .filter(|&h| h > 0.0 && h.is_finite())
        .unwrap_or(1.0)
}
