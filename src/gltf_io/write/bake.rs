//! `--bake`: the posed, skinned geometry appended as static meshes (new accessors, buffer views
//! and meshes) and the skinned nodes pointed at them, their skin detached.
//!
//! A baked mesh has the pose's morph weights applied and keeps no morph targets (nor `weights`,
//! nor `extras.targetNames`; its node loses `weights`). A baked primitive is plain glTF: a
//! Draco-compressed one gets every attribute its stream
//! held (decoded again, in the accessors' own types) and its indices written uncompressed, and
//! loses the extension; a meshopt-compressed one keeps pointing at the accessors it shares with
//! the original, whose views stay compressed (so the file still requires the extension, as it
//! does for the original mesh, which stays in the file).

use glam::Affine3A;

use super::super::error::GltfError;
use super::super::import::{GltfFile, DRACO};
use super::super::json_edit::{Edits, Node};
use super::append::{Appender, ARRAY_BUFFER};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{instance_geometry_morphed, GeometryScratch};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skin::SkinnedVertices;

/// Appends baked static copies of every skinned or morphed mesh instance to `out`; returns how many.
pub(super) fn bake_into(
    file: &GltfFile,
    pose: &Pose,
    text: &str,
    root: &Node,
    edits: &mut Edits,
    out: &mut Appender,
) -> Result<usize, GltfError> {
    let rig = &file.rig;
    if let Some(line) = rig.drawn_geometry().over_limit() {
        return Err(GltfError::at(
            &file.path,
            "nodes",
            format!("cannot bake: {line}"),
        ));
    }
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    let nodes = root.member("nodes").map(|m| &m.value);
    let json_meshes = root.member("meshes").map(|m| &m.value);
    let json_accessors = root.member("accessors").map(|m| &m.value);
    let accessor_json = |index: usize| -> serde_json::Value {
        json_accessors
            .and_then(|a| a.element(index))
            .and_then(|n| serde_json::from_str(&text[n.span.clone()]).ok())
            .unwrap_or_default()
    };
    let mut scratch = GeometryScratch::default();
    let mut prims: Vec<SkinnedVertices> = Vec::new();
    let mut baked = 0;
    for inst in rig.instances.iter().filter(|i| is_baked(rig, i)) {
        let source_node = rig.skeleton.source_index(inst.node);
        let node_world = world.matrices[inst.node];
        let det = node_world.matrix3.determinant();
        if det.abs() < 1e-20 {
            return Err(GltfError::at(
                &file.path,
                format!("nodes[{source_node}]"),
                "the mesh node's transform is singular, so its geometry cannot be baked under it",
            ));
        }
        let local_from_world: Affine3A = node_world.inverse();
        if !det.is_finite() || !node_world.is_finite() || !local_from_world.is_finite() {
            return Err(GltfError::at(
                &file.path,
                format!("nodes[{source_node}]"),
                "the mesh node's transform overflows (its scale or translation is too large for 32-bit floats), so its geometry cannot be baked under it",
            ));
        }
        instance_geometry_morphed(rig, &world, &pose.morphs, inst, &mut scratch, &mut prims);
        let overflow = |what: &str| {
            let weights = rig.morph_weights(&pose.morphs, inst);
            let cause = if weights.iter().any(|w| w.abs() > 1e3) {
                format!("under the morph weights {weights:?}; use smaller morph weights")
            } else {
                "under this pose's joint transforms".to_string()
            };
            GltfError::at(
                &file.path,
                format!("meshes[{}] drawn by nodes[{source_node}]", inst.mesh),
                format!("the baked {what} overflow 32-bit floats {cause}"),
            )
        };
        let mesh_text = json_meshes
            .and_then(|m| m.element(inst.mesh))
            .map(|n| &text[n.span.clone()])
            .unwrap_or("{}");
        let mut mesh: serde_json::Value = serde_json::from_str(mesh_text).unwrap_or_default();
        if let Some(m) = mesh.as_object_mut() {
            m.remove("weights");
            if let Some(extras) = m.get_mut("extras").and_then(|e| e.as_object_mut()) {
                extras.remove("targetNames");
            }
        }
        let Some(json_prims) = mesh.get_mut("primitives").and_then(|p| p.as_array_mut()) else {
            continue;
        };
        for (p, geometry) in prims.iter().enumerate() {
            let Some(jp) = json_prims.get_mut(p).and_then(|jp| jp.as_object_mut()) else {
                continue;
            };
            jp.remove("targets");
            let draco = jp
                .get_mut("extensions")
                .and_then(|e| e.as_object_mut())
                .and_then(|e| e.remove(DRACO))
                .is_some();
            if jp
                .get("extensions")
                .and_then(|e| e.as_object())
                .is_some_and(|e| e.is_empty())
            {
                jp.remove("extensions");
            }
            if draco {
                // The stream's other attributes and its indices, written out plain.
                let decoded = file.draco_values(inst.mesh, p)?;
                let attributes = jp.get("attributes").and_then(|a| a.as_object());
                let mut written = Vec::new();
                for (name, bytes) in &decoded.attributes {
                    let Some(index) = attributes
                        .and_then(|a| a.get(name))
                        .and_then(|i| i.as_u64())
                        .filter(|_| !is_replaced(name))
                    else {
                        continue;
                    };
                    let json = accessor_json(index as usize);
                    written.push((name.clone(), out.push_raw(json, bytes, Some(ARRAY_BUFFER))));
                }
                if let Some(indices) = &decoded.indices {
                    let json = jp
                        .get("indices")
                        .and_then(|i| i.as_u64())
                        .map(|i| accessor_json(i as usize))
                        .unwrap_or_else(|| serde_json::json!({"type": "SCALAR"}));
                    let index = out.push_indices(json, indices, geometry.positions.len());
                    jp.insert("indices".into(), index.into());
                }
                if let Some(attributes) = jp.get_mut("attributes").and_then(|a| a.as_object_mut()) {
                    for (name, index) in written {
                        attributes.insert(name, index.into());
                    }
                }
            }
            let Some(attributes) = jp.get_mut("attributes").and_then(|a| a.as_object_mut()) else {
                continue;
            };
            let positions: Vec<f32> = geometry
                .positions
                .iter()
                .flat_map(|&v| local_from_world.transform_point3(v).to_array())
                .collect();
            if !positions.iter().all(|v| v.is_finite()) {
                return Err(overflow("positions"));
            }
            let position = out.push_floats(&positions, "VEC3", 3, Some(ARRAY_BUFFER), true);
            attributes.insert("POSITION".into(), position.into());
            if !geometry.normals.is_empty() {
                // A vertex whose joints collapse (a zero scale) has no normal; it keeps its
                // bind normal so the attribute stays unit, as the specification requires.
                let source = rig.meshes[inst.mesh]
                    .primitives
                    .get(p)
                    .and_then(|prim| prim.normals.as_deref())
                    .unwrap_or(&[]);
                let normals: Vec<f32> = geometry
                    .normals
                    .iter()
                    .enumerate()
                    .flat_map(|(v, &n)| {
                        let n = crate::model::skin::transform_normal(&local_from_world.matrix3, n);
                        if n != glam::Vec3::ZERO {
                            return n.to_array();
                        }
                        source
                            .get(v)
                            .and_then(|&b| crate::model::rotation::unit_vec3(b))
                            .unwrap_or(glam::Vec3::Y)
                            .to_array()
                    })
                    .collect();
                let normal = out.push_floats(&normals, "VEC3", 3, Some(ARRAY_BUFFER), false);
                attributes.insert("NORMAL".into(), normal.into());
            }
            // Skin attributes no longer apply; tangents are regenerated by viewers (the
            // specification asks for MikkTSpace when TANGENT is absent).
            attributes.retain(|k, _| !(is_skin(k) || k == "TANGENT"));
        }
        let new_mesh = out.push_element("meshes", mesh.to_string());
        if let Some(node) = nodes.and_then(|n| n.element(source_node)) {
            edits.remove_member(text, node, "skin");
            edits.remove_member(text, node, "weights");
            edits.set_member(text, node, "mesh", new_mesh.to_string());
        }
        baked += 1;
    }
    Ok(baked)
}

/// Whether `--bake` replaces the mesh `inst` draws: a skinned mesh, or one with morph targets
/// (a face without a skin bakes with its weights).
pub(super) fn is_baked(
    rig: &crate::model::rig::Rig,
    inst: &crate::model::rig::MeshInstance,
) -> bool {
    inst.skin.is_some()
        || rig.meshes[inst.mesh]
            .primitives
            .iter()
            .any(|p| !p.targets.is_empty())
}

/// Whether attribute `name` is a skin attribute, which a baked mesh drops.
fn is_skin(name: &str) -> bool {
    name.starts_with("JOINTS_") || name.starts_with("WEIGHTS_")
}

/// Whether the bake writes attribute `name` from the skinned geometry (or drops it) rather
/// than copying the file's values.
fn is_replaced(name: &str) -> bool {
    is_skin(name) || matches!(name, "POSITION" | "NORMAL" | "TANGENT")
}
