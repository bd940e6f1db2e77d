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

use base64::Engine as _;
use glam::{Affine3A, Vec3};

use super::super::container::ContainerKind;
use super::super::error::GltfError;
use super::super::import::{GltfFile, DRACO};
use super::super::json_edit::{float_array, Edits, Node};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{instance_geometry_morphed, GeometryScratch};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Bounds;
use crate::model::skin::SkinnedVertices;

/// Appends baked static copies of every skinned mesh instance; returns how many.
#[allow(clippy::too_many_arguments)]
pub(super) fn bake_into(
    file: &GltfFile,
    pose: &Pose,
    text: &str,
    root: &Node,
    edits: &mut Edits,
    kind: ContainerKind,
    bin: &mut Option<Vec<u8>>,
    write_buffer_length: bool,
) -> Result<usize, GltfError> {
    let rig = &file.rig;
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    let array_len = |key: &str| root.member(key).map_or(0, |m| m.value.elements().len());
    let mut meshes = Vec::new();
    let n_meshes = array_len("meshes");
    // GLB output appends to the BIN chunk (buffer 0); .gltf output gets a new data-URI buffer.
    let (buffer, data, base) = match kind {
        ContainerKind::Glb => {
            let mut data = bin.take().unwrap_or_default();
            data.resize(data.len().div_ceil(4) * 4, 0);
            let base = data.len();
            (0usize, data, base)
        }
        ContainerKind::Json => (array_len("buffers"), Vec::new(), 0),
    };
    let mut out = Appender {
        data,
        accessors: Vec::new(),
        views: Vec::new(),
        first_accessor: array_len("accessors"),
        first_view: array_len("bufferViews"),
        buffer,
    };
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
    for inst in rig.instances.iter().filter(|i| i.skin.is_some()) {
        let source_node = rig.skeleton.source_index(inst.node);
        let node_world = world.matrices[inst.node];
        if node_world.matrix3.determinant().abs() < 1e-20 {
            return Err(GltfError::at(
                &file.path,
                format!("nodes[{source_node}]"),
                "the skinned mesh node's transform is singular, so its geometry cannot be baked under it",
            ));
        }
        let local_from_world: Affine3A = node_world.inverse();
        instance_geometry_morphed(rig, &world, &pose.morphs, inst, &mut scratch, &mut prims);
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
                    written.push((name.clone(), out.raw(json, bytes, Some(VERTEX_TARGET))));
                }
                if let Some(indices) = &decoded.indices {
                    let json = jp
                        .get("indices")
                        .and_then(|i| i.as_u64())
                        .map(|i| accessor_json(i as usize))
                        .unwrap_or_else(|| serde_json::json!({"type": "SCALAR"}));
                    let index = out.indices(json, indices, geometry.positions.len());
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
            let positions: Vec<Vec3> = geometry
                .positions
                .iter()
                .map(|&v| local_from_world.transform_point3(v))
                .collect();
            attributes.insert("POSITION".into(), out.vec3(&positions, true).into());
            if !geometry.normals.is_empty() {
                let normals: Vec<Vec3> = geometry
                    .normals
                    .iter()
                    .map(|&n| crate::model::skin::transform_normal(&local_from_world.matrix3, n))
                    .collect();
                attributes.insert("NORMAL".into(), out.vec3(&normals, false).into());
            }
            // Skin attributes no longer apply; tangents are regenerated by viewers (the
            // specification asks for MikkTSpace when TANGENT is absent).
            attributes.retain(|k, _| !(is_skin(k) || k == "TANGENT"));
        }
        let new_mesh = n_meshes + meshes.len();
        meshes.push(mesh.to_string());
        if let Some(node) = nodes.and_then(|n| n.element(source_node)) {
            edits.remove_member(node, "skin");
            edits.remove_member(node, "weights");
            edits.set_member(text, node, "mesh", new_mesh.to_string());
        }
        baked += 1;
    }
    let Appender {
        data,
        accessors,
        views,
        ..
    } = out;
    if baked == 0 {
        if kind == ContainerKind::Glb {
            *bin = Some(data[..base].to_vec())
                .filter(|d| !d.is_empty())
                .or(bin.take());
        }
        return Ok(0);
    }
    for (key, items) in [
        ("accessors", &accessors),
        ("bufferViews", &views),
        ("meshes", &meshes),
    ] {
        match root.member(key) {
            Some(m) => edits.append_elements(text, &m.value, items),
            None => edits.set_member(text, root, key, format!("[{}]", items.join(","))),
        }
    }
    match kind {
        ContainerKind::Glb => {
            let buffer0 = root.member("buffers").and_then(|b| b.value.element(0));
            match buffer0 {
                Some(_) if !write_buffer_length => {}
                Some(b0) => edits.set_member(text, b0, "byteLength", data.len().to_string()),
                None => edits.set_member(
                    text,
                    root,
                    "buffers",
                    format!("[{{\"byteLength\":{}}}]", data.len()),
                ),
            }
            *bin = Some(data);
        }
        ContainerKind::Json => {
            let buffer = format!(
                "{{\"byteLength\":{},\"uri\":\"data:application/octet-stream;base64,{}\"}}",
                data.len(),
                base64::engine::general_purpose::STANDARD.encode(&data)
            );
            match root.member("buffers") {
                Some(m) => edits.append_elements(text, &m.value, &[buffer]),
                None => edits.set_member(text, root, "buffers", format!("[{buffer}]")),
            }
        }
    }
    Ok(baked)
}

/// `target` of a buffer view holding vertex attributes.
const VERTEX_TARGET: u32 = 34962;
/// `target` of a buffer view holding indices.
const INDEX_TARGET: u32 = 34963;

/// Whether attribute `name` is a skin attribute, which a baked mesh drops.
fn is_skin(name: &str) -> bool {
    name.starts_with("JOINTS_") || name.starts_with("WEIGHTS_")
}

/// Whether the bake writes attribute `name` from the skinned geometry (or drops it) rather
/// than copying the file's values.
fn is_replaced(name: &str) -> bool {
    is_skin(name) || matches!(name, "POSITION" | "NORMAL" | "TANGENT")
}

/// New accessors and buffer views, their bytes appended to one buffer.
struct Appender {
    data: Vec<u8>,
    accessors: Vec<String>,
    views: Vec<String>,
    /// Index the first new accessor gets.
    first_accessor: usize,
    /// Index the first new view gets.
    first_view: usize,
    /// The buffer the views point at.
    buffer: usize,
}

impl Appender {
    /// Appends `bytes` (4-byte aligned) as a new view of elements `stride` apart; its index.
    fn view(&mut self, bytes: &[u8], stride: Option<usize>, target: Option<u32>) -> usize {
        self.data.resize(self.data.len().div_ceil(4) * 4, 0);
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        let mut view = format!(
            "{{\"buffer\":{},\"byteOffset\":{offset},\"byteLength\":{}",
            self.buffer,
            bytes.len()
        );
        if let Some(stride) = stride {
            view.push_str(&format!(",\"byteStride\":{stride}"));
        }
        if let Some(target) = target {
            view.push_str(&format!(",\"target\":{target}"));
        }
        view.push('}');
        self.views.push(view);
        self.first_view + self.views.len() - 1
    }

    /// Appends accessor `json` (its `bufferView` set); its index.
    fn accessor(&mut self, mut json: serde_json::Value, view: usize) -> usize {
        if let Some(object) = json.as_object_mut() {
            object.remove("byteOffset");
            object.remove("sparse");
            object.insert("bufferView".into(), view.into());
        }
        self.accessors.push(json.to_string());
        self.first_accessor + self.accessors.len() - 1
    }

    /// A VEC3 float accessor holding `values`, with `min`/`max` if `with_bounds`.
    fn vec3(&mut self, values: &[Vec3], with_bounds: bool) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| v.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let view = self.view(&bytes, None, Some(VERTEX_TARGET));
        let bounds = Bounds::of(values.iter().copied())
            .filter(|_| with_bounds)
            .map(|b| {
                format!(
                    ",\"min\":{},\"max\":{}",
                    float_array(&b.min.to_array()),
                    float_array(&b.max.to_array())
                )
            });
        self.accessors.push(format!(
            "{{\"bufferView\":{view},\"componentType\":5126,\"count\":{},\"type\":\"VEC3\"{}}}",
            values.len(),
            bounds.unwrap_or_default()
        ));
        self.first_accessor + self.accessors.len() - 1
    }

    /// An accessor like `json` (a copy of the file's, which had no data of its own) holding
    /// `packed`, tightly packed elements as a decoder returned them; vertex attributes of
    /// elements that are not a multiple of 4 bytes are padded to a stride that is.
    fn raw(&mut self, json: serde_json::Value, packed: &[u8], target: Option<u32>) -> usize {
        let count = json["count"].as_u64().unwrap_or(0) as usize;
        let elem = packed.len().checked_div(count).unwrap_or(0);
        let stride = elem.div_ceil(4) * 4;
        let view = if stride == elem || elem == 0 {
            self.view(packed, None, target)
        } else {
            let mut padded = Vec::with_capacity(count * stride);
            for e in packed.chunks_exact(elem) {
                padded.extend_from_slice(e);
                padded.resize(padded.len() + stride - elem, 0);
            }
            self.view(&padded, Some(stride), target)
        };
        self.accessor(json, view)
    }

    /// An indices accessor like `json` holding `indices` of a primitive of `vertices`
    /// vertices, in the file's component type when the indices fit it, else UNSIGNED_INT.
    fn indices(&mut self, mut json: serde_json::Value, indices: &[u32], vertices: usize) -> usize {
        let code = match json["componentType"].as_u64() {
            Some(5121) if vertices <= 0x100 => 5121,
            Some(5121 | 5123) if vertices <= 0x1_0000 => 5123,
            _ => 5125,
        };
        let bytes: Vec<u8> = match code {
            5121 => indices.iter().map(|&i| i as u8).collect(),
            5123 => indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect(),
            _ => indices.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        json["componentType"] = code.into();
        json["count"] = indices.len().into();
        if let Some(object) = json.as_object_mut() {
            object.remove("min");
            object.remove("max");
        }
        let view = self.view(&bytes, None, Some(INDEX_TARGET));
        self.accessor(json, view)
    }
}
