//! Writing a posed glTF that differs from its input only where the pose changed it.
//!
//! The input's JSON text is edited in place (see [`super::json_edit`]): the moved nodes get new
//! `translation`/`rotation`/`scale` members (a `matrix` node is rewritten as TRS, since animated
//! and posed nodes must not use `matrix`), and every other byte of the JSON and every buffer is
//! copied. Writing a `.glb` from a `.gltf` (or the reverse) moves buffer 0 into or out of the
//! BIN chunk and changes only that buffer's `uri`. `--bake` appends the skinned geometry as new
//! accessors and meshes and points the skinned nodes at them.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Affine3A, Vec3};

use super::container::{write_glb, ContainerKind};
use super::error::GltfError;
use super::json_edit::{self, float_array, Edits, Node};
use super::load::{read_uri, resolve_relative, GltfFile};
use crate::atomic::{same_file, write_atomically};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{instance_geometry, GeometryScratch};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Bounds;
use crate::model::skin::SkinnedVertices;
use crate::model::transform::Trs;

/// How to write a posed file.
#[derive(Debug, Clone, Copy, Default)]
pub struct WriteOptions {
    /// Replace skinned meshes by static meshes of the posed geometry.
    pub bake: bool,
    /// Allow overwriting the input file and differing resource files next to the output.
    pub force: bool,
}

/// What [`write_posed`] did.
#[derive(Debug, Clone, Default)]
pub struct WriteSummary {
    /// Number of nodes whose transform was written.
    pub moved_nodes: usize,
    /// Number of mesh instances baked.
    pub baked_instances: usize,
    /// External resources copied next to the output so it can find them.
    pub copied_resources: Vec<PathBuf>,
}

/// The container an output path asks for, from its extension.
pub fn kind_for_path(path: &Path) -> Option<ContainerKind> {
    match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
        "glb" => Some(ContainerKind::Glb),
        "gltf" => Some(ContainerKind::Json),
        _ => None,
    }
}

/// Writes `pose` of `file` to `output` atomically.
pub fn write_posed(
    file: &GltfFile,
    pose: &Pose,
    output: &Path,
    options: WriteOptions,
) -> Result<WriteSummary, GltfError> {
    let kind = kind_for_path(output).ok_or_else(|| {
        GltfError::container(
            output,
            "output name",
            "the output must end in .glb or .gltf",
        )
    })?;
    if !options.force && same_file(&file.path, output) {
        return Err(GltfError::container(
            output,
            "output name",
            "refusing to overwrite the input; choose another output or pass --force",
        ));
    }
    let (bytes, mut summary) = posed_bytes(file, pose, kind, options.bake)?;
    summary.copied_resources = copy_resources(file, output, kind, options.force)?;
    write_atomically(output, &bytes).map_err(|e| GltfError::io(output, "cannot write", e))?;
    Ok(summary)
}

/// The bytes of the posed file in container `kind`.
pub fn posed_bytes(
    file: &GltfFile,
    pose: &Pose,
    kind: ContainerKind,
    bake: bool,
) -> Result<(Vec<u8>, WriteSummary), GltfError> {
    let text = std::str::from_utf8(file.container.json_bytes())
        .map_err(|e| GltfError::at(&file.path, "JSON", format!("the JSON is not UTF-8: {e}")))?;
    let root = json_edit::parse(text).map_err(|e| {
        GltfError::at(
            &file.path,
            "JSON",
            format!("byte {}: expected {}", e.offset, e.expected),
        )
    })?;
    let mut edits = Edits::default();
    let mut summary = WriteSummary::default();
    let skeleton = &file.rig.skeleton;
    let nodes = root.member("nodes").map(|m| &m.value);
    for i in pose.moved_nodes(skeleton) {
        let node = nodes
            .and_then(|n| n.element(skeleton.source_index(i)))
            .ok_or_else(|| GltfError::at(&file.path, "nodes", "node missing from the JSON"))?;
        write_trs(&mut edits, text, node, &pose.locals[i], &skeleton.rest()[i]);
        summary.moved_nodes += 1;
    }
    let mut bin: Option<Vec<u8>> = file.container.bin_bytes().map(<[u8]>::to_vec);
    // Set when a .gltf becomes a .glb: the new `buffers` array, written once BIN is final.
    let mut packed: Option<PackedBuffers> = None;
    let buffers = root.member("buffers").map(|m| &m.value);
    let buffer0 = buffers.and_then(|b| b.element(0));
    match (file.container.kind, kind) {
        (ContainerKind::Glb, ContainerKind::Json) => {
            if let (Some(data), Some(b0)) = (&bin, buffer0) {
                if b0.member("uri").is_none() {
                    let len = declared_length(text, b0).min(data.len());
                    let uri = format!(
                        "\"data:application/octet-stream;base64,{}\"",
                        base64::engine::general_purpose::STANDARD.encode(&data[..len])
                    );
                    edits.set_member(text, b0, "uri", uri);
                }
            }
            bin = None;
        }
        (ContainerKind::Json, ContainerKind::Glb) => {
            if let Some(p) = pack_buffers_for_glb(file, text, &root, &mut edits)? {
                bin = Some(p.0);
                packed = Some(p.1);
            }
        }
        _ => {}
    }
    if bake {
        summary.baked_instances = bake_into(
            file,
            pose,
            text,
            &root,
            &mut edits,
            kind,
            &mut bin,
            packed.is_none(),
        )?;
    }
    if let (Some(p), Some(buffers)) = (packed, root.member("buffers")) {
        let len = bin.as_ref().map_or(0, Vec::len);
        edits.replace(&buffers.value, p.render(text, len));
    }
    let unchanged = edits.is_empty() && kind == file.container.kind;
    if unchanged {
        return Ok((file.container.bytes.clone(), summary));
    }
    let new_json = edits.apply(text);
    let bytes = match kind {
        ContainerKind::Glb => write_glb(new_json.as_bytes(), bin.as_deref()),
        ContainerKind::Json if file.container.kind == ContainerKind::Json => {
            // Keep anything around the JSON text (a byte-order mark, trailing whitespace).
            let c = &file.container;
            let mut out = c.bytes[..c.json.start].to_vec();
            out.extend_from_slice(new_json.as_bytes());
            out.extend_from_slice(&c.bytes[c.json.end..]);
            out
        }
        ContainerKind::Json => new_json.into_bytes(),
    };
    Ok((bytes, summary))
}

/// The `buffers` array of a .gltf turned .glb: buffer 0 (members kept, `uri` dropped) and the
/// external buffers that stay outside the BIN chunk.
struct PackedBuffers {
    first: Node,
    kept: Vec<String>,
}

impl PackedBuffers {
    /// The array's text once the BIN chunk is `bin_len` bytes long.
    fn render(&self, text: &str, bin_len: usize) -> String {
        let mut e = Edits::default();
        e.remove_member(&self.first, "uri");
        e.set_member(text, &self.first, "byteLength", bin_len.to_string());
        let span = self.first.span.clone();
        // The edits lie inside buffer 0's span, so applying them to that slice alone is enough.
        let shifted = e.apply_within(text, span);
        let mut list = vec![shifted];
        list.extend(self.kept.iter().cloned());
        format!("[{}]", list.join(","))
    }
}

/// For a .gltf written as .glb: buffer 0 and every data-URI buffer move into the BIN chunk (the
/// validator warns about data URIs inside a GLB), buffer views are re-pointed at the merged
/// buffer, and external buffers stay external.
fn pack_buffers_for_glb(
    file: &GltfFile,
    text: &str,
    root: &Node,
    edits: &mut Edits,
) -> Result<Option<(Vec<u8>, PackedBuffers)>, GltfError> {
    let Some(buffers) = root.member("buffers").map(|m| &m.value) else {
        return Ok(None);
    };
    let Some(first) = buffers.element(0) else {
        return Ok(None);
    };
    let uri_of = |b: &Node| -> Option<String> {
        b.member("uri")
            .and_then(|u| serde_json::from_str(&text[u.value.span.clone()]).ok())
    };
    let mut bin = Vec::new();
    // Old buffer index -> (new index, byte offset inside it).
    let mut map = Vec::new();
    let mut kept = Vec::new();
    for (i, b) in buffers.elements().iter().enumerate() {
        let uri = uri_of(b);
        let merge = i == 0 || uri.as_deref().is_some_and(|u| u.starts_with("data:"));
        if !merge {
            kept.push(text[b.span.clone()].to_string());
            map.push((kept.len(), 0));
            continue;
        }
        let data = match &uri {
            Some(u) => read_uri(&file.path, &format!("buffers[{i}].uri"), u)?,
            None => Vec::new(),
        };
        bin.resize(bin.len().div_ceil(16) * 16, 0);
        map.push((0, bin.len()));
        let len = declared_length(text, b).min(data.len());
        bin.extend_from_slice(&data[..len]);
    }
    if let Some(views) = root.member("bufferViews").map(|m| &m.value) {
        for view in views.elements() {
            let Some(b) = view.member("buffer") else {
                continue;
            };
            let old: usize = text[b.value.span.clone()].trim().parse().unwrap_or(0);
            let Some(&(new, offset)) = map.get(old) else {
                continue;
            };
            if new != old {
                edits.replace(&b.value, new.to_string());
            }
            if offset != 0 {
                let start: usize = view
                    .member("byteOffset")
                    .and_then(|m| text[m.value.span.clone()].trim().parse().ok())
                    .unwrap_or(0);
                edits.set_member(text, view, "byteOffset", (start + offset).to_string());
            }
        }
    }
    Ok(Some((
        bin,
        PackedBuffers {
            first: first.clone(),
            kept,
        },
    )))
}

fn declared_length(text: &str, buffer: &Node) -> usize {
    buffer
        .member("byteLength")
        .and_then(|m| text[m.value.span.clone()].trim().parse().ok())
        .unwrap_or(usize::MAX)
}

/// Writes the components of `new` that differ from `rest` into the node object.
fn write_trs(edits: &mut Edits, text: &str, node: &Node, new: &Trs, rest: &Trs) {
    if node.member("matrix").is_some() {
        edits.remove_member(node, "matrix");
        if new.translation != Vec3::ZERO {
            edits.set_member(
                text,
                node,
                "translation",
                float_array(&new.translation.to_array()),
            );
        }
        edits.set_member(
            text,
            node,
            "rotation",
            float_array(&new.rotation.to_array()),
        );
        if new.scale != Vec3::ONE {
            edits.set_member(text, node, "scale", float_array(&new.scale.to_array()));
        }
        return;
    }
    if new.translation != rest.translation {
        edits.set_member(
            text,
            node,
            "translation",
            float_array(&new.translation.to_array()),
        );
    }
    if new.rotation != rest.rotation {
        edits.set_member(
            text,
            node,
            "rotation",
            float_array(&new.rotation.to_array()),
        );
    }
    if new.scale != rest.scale {
        edits.set_member(text, node, "scale", float_array(&new.scale.to_array()));
    }
}

/// Relative URIs of external buffers and images that the output must be able to find.
fn external_uris(file: &GltfFile, kind: ContainerKind) -> Vec<(String, String)> {
    let doc = &file.document;
    let mut uris = Vec::new();
    for b in doc.buffers() {
        if let gltf::buffer::Source::Uri(uri) = b.source() {
            // Buffer 0 moves into the BIN chunk when writing a .glb.
            if !(b.index() == 0 && kind == ContainerKind::Glb) {
                uris.push((format!("buffers[{}].uri", b.index()), uri.to_string()));
            }
        }
    }
    for i in doc.images() {
        if let gltf::image::Source::Uri { uri, .. } = i.source() {
            uris.push((format!("images[{}].uri", i.index()), uri.to_string()));
        }
    }
    uris.retain(|(_, u)| {
        !u.starts_with("data:") && !u.contains("://") && !Path::new(u).is_absolute()
    });
    uris
}

/// Copies external resources next to `output` when it lies in another folder than the input.
fn copy_resources(
    file: &GltfFile,
    output: &Path,
    kind: ContainerKind,
    force: bool,
) -> Result<Vec<PathBuf>, GltfError> {
    let dir_of = |p: &Path| {
        let d = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        d.canonicalize().unwrap_or_else(|_| d.to_path_buf())
    };
    if dir_of(&file.path) == dir_of(output) {
        return Ok(Vec::new());
    }
    let mut copied = Vec::new();
    for (path, uri) in external_uris(file, kind) {
        let src = resolve_relative(&file.path, &uri);
        let dst = resolve_relative(output, &uri);
        let data = std::fs::read(&src).map_err(|e| {
            GltfError::at(
                &file.path,
                &path,
                format!("cannot read referenced file {}: {e}", src.display()),
            )
        })?;
        if let Ok(existing) = std::fs::read(&dst) {
            if existing == data {
                continue;
            }
            if !force {
                return Err(GltfError::container(
                    &dst,
                    "resource copy",
                    "a different file is already there; the output needs this resource; pass --force to replace it",
                ));
            }
        }
        if let Some(parent) = dst.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| GltfError::io(parent, "cannot create folder", e))?;
        }
        write_atomically(&dst, &data).map_err(|e| GltfError::io(&dst, "cannot write", e))?;
        copied.push(dst);
    }
    Ok(copied)
}

/// Appends baked static copies of every skinned mesh instance; returns how many.
#[allow(clippy::too_many_arguments)]
fn bake_into(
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
    let (mut accessors, mut views, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
    let (n_acc, n_views, n_meshes) = (
        array_len("accessors"),
        array_len("bufferViews"),
        array_len("meshes"),
    );
    // GLB output appends to the BIN chunk (buffer 0); .gltf output gets a new data-URI buffer.
    let (buffer_index, mut data, base) = match kind {
        ContainerKind::Glb => {
            let existing = bin.take().unwrap_or_default();
            let mut data = existing;
            data.resize(data.len().div_ceil(4) * 4, 0);
            let base = data.len();
            (0usize, data, base)
        }
        ContainerKind::Json => (array_len("buffers"), Vec::new(), 0),
    };
    let nodes = root.member("nodes").map(|m| &m.value);
    let json_meshes = root.member("meshes").map(|m| &m.value);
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
        instance_geometry(rig, &world, inst, &mut scratch, &mut prims);
        let mesh_text = json_meshes
            .and_then(|m| m.element(inst.mesh))
            .map(|n| &text[n.span.clone()])
            .unwrap_or("{}");
        let mut mesh: serde_json::Value = serde_json::from_str(mesh_text).unwrap_or_default();
        let Some(json_prims) = mesh.get_mut("primitives").and_then(|p| p.as_array_mut()) else {
            continue;
        };
        for (p, geometry) in prims.iter().enumerate() {
            let Some(attributes) = json_prims
                .get_mut(p)
                .and_then(|jp| jp.get_mut("attributes"))
                .and_then(|a| a.as_object_mut())
            else {
                continue;
            };
            let positions: Vec<Vec3> = geometry
                .positions
                .iter()
                .map(|&v| local_from_world.transform_point3(v))
                .collect();
            let position_accessor = n_acc + accessors.len();
            push_vec3_accessor(
                &mut data,
                &mut accessors,
                &mut views,
                n_views,
                buffer_index,
                &positions,
                true,
            );
            attributes.insert("POSITION".into(), position_accessor.into());
            if !geometry.normals.is_empty() {
                let normals: Vec<Vec3> = geometry
                    .normals
                    .iter()
                    .map(|&n| crate::model::skin::transform_normal(&local_from_world.matrix3, n))
                    .collect();
                let normal_accessor = n_acc + accessors.len();
                push_vec3_accessor(
                    &mut data,
                    &mut accessors,
                    &mut views,
                    n_views,
                    buffer_index,
                    &normals,
                    false,
                );
                attributes.insert("NORMAL".into(), normal_accessor.into());
            }
            // Skin attributes no longer apply; tangents are regenerated by viewers (the
            // specification asks for MikkTSpace when TANGENT is absent).
            attributes.retain(|k, _| {
                !(k.starts_with("JOINTS_") || k.starts_with("WEIGHTS_") || k == "TANGENT")
            });
        }
        let new_mesh = n_meshes + meshes.len();
        meshes.push(mesh.to_string());
        if let Some(node) = nodes.and_then(|n| n.element(source_node)) {
            edits.remove_member(node, "skin");
            edits.set_member(text, node, "mesh", new_mesh.to_string());
        }
        baked += 1;
    }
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

/// Appends a VEC3 float accessor (with its own buffer view) holding `values`.
#[allow(clippy::too_many_arguments)]
fn push_vec3_accessor(
    data: &mut Vec<u8>,
    accessors: &mut Vec<String>,
    views: &mut Vec<String>,
    first_view: usize,
    buffer: usize,
    values: &[Vec3],
    with_bounds: bool,
) {
    let offset = data.len();
    for v in values {
        for c in v.to_array() {
            data.extend_from_slice(&c.to_le_bytes());
        }
    }
    let length = data.len() - offset;
    views.push(format!(
        "{{\"buffer\":{buffer},\"byteOffset\":{offset},\"byteLength\":{length},\"target\":34962}}"
    ));
    let view = first_view + views.len() - 1;
    let bounds = if with_bounds {
        Bounds::of(values.iter().copied()).map(|b| {
            format!(
                ",\"min\":{},\"max\":{}",
                float_array(&b.min.to_array()),
                float_array(&b.max.to_array())
            )
        })
    } else {
        None
    };
    accessors.push(format!(
        "{{\"bufferView\":{view},\"componentType\":5126,\"count\":{},\"type\":\"VEC3\"{}}}",
        values.len(),
        bounds.unwrap_or_default()
    ));
}
