//! New data appended to a file being written (baked meshes, new animation clips), leaving every
//! existing byte where it was.
//!
//! A `.glb` output grows its BIN chunk (buffer 0): the new bytes go after the old ones, 4-byte
//! aligned, and buffer 0's `byteLength` grows. A `.gltf` output gets one new buffer holding the
//! new bytes as a base64 data URI, so existing buffers (external `.bin` files included) are not
//! rewritten. New accessors, buffer views and other elements are appended to their arrays, so
//! every existing index stays valid.

use base64::Engine as _;

use super::super::container::ContainerKind;
use super::super::json_edit::{float_array, Edits, Node};

/// `bufferView.target` for vertex attributes.
pub(super) const ARRAY_BUFFER: u32 = 34962;
/// `bufferView.target` for indices.
pub(super) const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Accumulates appended bytes and JSON elements; [`Appender::finish`] turns them into edits.
pub(super) struct Appender {
    kind: ContainerKind,
    buffer_index: usize,
    data: Vec<u8>,
    /// Where the appended bytes start in `data` (after the existing BIN chunk).
    base: usize,
    /// Length of each array before appending, and the elements to append, by key, in the order
    /// the keys were first used.
    arrays: Vec<(&'static str, usize, Vec<String>)>,
}

impl Appender {
    /// Starts appending to `root` (the input's JSON) for an output of container `kind`; for a
    /// `.glb` output the BIN chunk is taken from `bin` (it is given back by [`Appender::finish`]).
    pub(super) fn new(root: &Node, kind: ContainerKind, bin: &mut Option<Vec<u8>>) -> Appender {
        let array_len = |key: &str| root.member(key).map_or(0, |m| m.value.elements().len());
        let (buffer_index, data, base) = match kind {
            ContainerKind::Glb => {
                let mut data = bin.take().unwrap_or_default();
                data.resize(data.len().div_ceil(4) * 4, 0);
                let base = data.len();
                (0, data, base)
            }
            ContainerKind::Json => (array_len("buffers"), Vec::new(), 0),
        };
        let arrays = ["accessors", "bufferViews", "meshes", "animations"]
            .into_iter()
            .map(|k| (k, array_len(k), Vec::new()))
            .collect();
        Appender {
            kind,
            buffer_index,
            data,
            base,
            arrays,
        }
    }

    fn array(&mut self, key: &'static str) -> &mut (&'static str, usize, Vec<String>) {
        let i = self
            .arrays
            .iter()
            .position(|(k, _, _)| *k == key)
            .expect("Appender knows every array it appends to");
        &mut self.arrays[i]
    }

    /// Appends `json` to the top-level array `key` ("meshes", "animations", …) and returns its
    /// index in the written file.
    pub(super) fn push_element(&mut self, key: &'static str, json: String) -> usize {
        let (_, before, items) = self.array(key);
        items.push(json);
        *before + items.len() - 1
    }

    /// Appends a float accessor of `type_` ("SCALAR", "VEC3", "VEC4") over `values` (a multiple of
    /// the type's component count) in a buffer view of its own, with `min`/`max` when asked (as
    /// POSITION and animation inputs need); returns the accessor's index.
    pub(super) fn push_floats(
        &mut self,
        values: &[f32],
        type_: &str,
        components: usize,
        target: Option<u32>,
        with_bounds: bool,
    ) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.push_view(&bytes, None, target);
        let count = values.len() / components.max(1);
        let bounds = if with_bounds && count > 0 {
            let (lo, hi) = bounds(values, components);
            format!(",\"min\":{},\"max\":{}", float_array(&lo), float_array(&hi))
        } else {
            String::new()
        };
        self.push_element(
            "accessors",
            format!(
                "{{\"bufferView\":{view},\"componentType\":5126,\"count\":{count},\"type\":\"{type_}\"{bounds}}}"
            ),
        )
    }

    /// Appends `bytes` (4-byte aligned) as a buffer view of its own, elements `stride` apart
    /// when given; returns the view's index.
    pub(super) fn push_view(
        &mut self,
        bytes: &[u8],
        stride: Option<usize>,
        target: Option<u32>,
    ) -> usize {
        self.data.resize(self.data.len().div_ceil(4) * 4, 0);
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        let stride = stride.map_or(String::new(), |s| format!(",\"byteStride\":{s}"));
        let target = target.map_or(String::new(), |t| format!(",\"target\":{t}"));
        self.push_element(
            "bufferViews",
            format!(
                "{{\"buffer\":{},\"byteOffset\":{offset},\"byteLength\":{}{stride}{target}}}",
                self.buffer_index,
                bytes.len()
            ),
        )
    }

    /// Appends accessor `json` (a copy of one of the file's) pointed at `view`, its own offset
    /// and sparse data dropped; returns its index.
    fn push_accessor(&mut self, mut json: serde_json::Value, view: usize) -> usize {
        if let Some(object) = json.as_object_mut() {
            object.remove("byteOffset");
            object.remove("sparse");
            object.insert("bufferView".into(), view.into());
        }
        self.push_element("accessors", json.to_string())
    }

    /// An accessor like `json` (a copy of the file's, which had no data of its own, as with a
    /// Draco attribute) holding `packed`, tightly packed elements as a decoder returned them;
    /// vertex attributes whose elements are not a multiple of 4 bytes are padded to a stride
    /// that is.
    pub(super) fn push_raw(
        &mut self,
        json: serde_json::Value,
        packed: &[u8],
        target: Option<u32>,
    ) -> usize {
        let count = json["count"].as_u64().unwrap_or(0) as usize;
        let elem = packed.len().checked_div(count).unwrap_or(0);
        // The copied bounds were the compressed stream's; write the decoded data's own (floats)
        // or none (integer types, where bounds are optional outside POSITION).
        let mut json = json;
        if json.get("min").is_some() || json.get("max").is_some() {
            let components = elem / 4;
            match json.as_object_mut() {
                Some(object) if json_float(object) && components > 0 && count > 0 => {
                    let values: Vec<f32> = packed
                        .chunks_exact(4)
                        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                        .collect();
                    let (lo, hi) = bounds(&values, components);
                    object.insert("min".into(), serde_json::json!(lo));
                    object.insert("max".into(), serde_json::json!(hi));
                }
                Some(object) => {
                    object.remove("min");
                    object.remove("max");
                }
                None => {}
            }
        }
        let stride = elem.div_ceil(4) * 4;
        let view = if stride == elem || elem == 0 {
            self.push_view(packed, None, target)
        } else {
            let mut padded = Vec::with_capacity(count * stride);
            for e in packed.chunks_exact(elem) {
                padded.extend_from_slice(e);
                padded.resize(padded.len() + stride - elem, 0);
            }
            self.push_view(&padded, Some(stride), target)
        };
        self.push_accessor(json, view)
    }

    /// An indices accessor like `json` holding `indices` of a primitive of `vertices`
    /// vertices, in the file's component type when the indices fit it, else UNSIGNED_INT.
    pub(super) fn push_indices(
        &mut self,
        mut json: serde_json::Value,
        indices: &[u32],
        vertices: usize,
    ) -> usize {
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
        let view = self.push_view(&bytes, None, Some(ELEMENT_ARRAY_BUFFER));
        self.push_accessor(json, view)
    }

    /// Whether anything was appended.
    pub(super) fn is_empty(&self) -> bool {
        self.arrays.iter().all(|(_, _, items)| items.is_empty())
    }

    /// Writes the appended elements and bytes as edits of `text`; for a `.glb` output puts the
    /// (grown) BIN chunk back into `bin`. `write_buffer_length` is false when another step
    /// rewrites the `buffers` array afterwards (a `.gltf` input packed into a `.glb`).
    pub(super) fn finish(
        self,
        text: &str,
        root: &Node,
        edits: &mut Edits,
        bin: &mut Option<Vec<u8>>,
        write_buffer_length: bool,
    ) {
        if self.is_empty() {
            if self.kind == ContainerKind::Glb {
                let mut data = self.data;
                data.truncate(self.base);
                *bin = Some(data).filter(|d| !d.is_empty());
            }
            return;
        }
        for (key, _, items) in &self.arrays {
            if items.is_empty() {
                continue;
            }
            match root.member(key) {
                Some(m) => edits.append_elements(text, &m.value, items),
                None => edits.set_member(text, root, key, format!("[{}]", items.join(","))),
            }
        }
        match self.kind {
            ContainerKind::Glb => {
                let buffer0 = root.member("buffers").and_then(|b| b.value.element(0));
                match buffer0 {
                    Some(_) if !write_buffer_length => {}
                    Some(b0) => {
                        edits.set_member(text, b0, "byteLength", self.data.len().to_string())
                    }
                    None => edits.set_member(
                        text,
                        root,
                        "buffers",
                        format!("[{{\"byteLength\":{}}}]", self.data.len()),
                    ),
                }
                *bin = Some(self.data);
            }
            ContainerKind::Json => {
                let buffer = format!(
                    "{{\"byteLength\":{},\"uri\":\"data:application/octet-stream;base64,{}\"}}",
                    self.data.len(),
                    base64::engine::general_purpose::STANDARD.encode(&self.data)
                );
                match root.member("buffers") {
                    Some(m) => edits.append_elements(text, &m.value, &[buffer]),
                    None => edits.set_member(text, root, "buffers", format!("[{buffer}]")),
                }
            }
        }
    }
}

/// Whether an accessor's JSON says its components are floats.
fn json_float(object: &serde_json::Map<String, serde_json::Value>) -> bool {
    object.get("componentType").and_then(|c| c.as_u64()) == Some(5126)
}

/// The per-component minimum and maximum of `values`, elements of `components`.
fn bounds(values: &[f32], components: usize) -> (Vec<f32>, Vec<f32>) {
    let mut lo = vec![f32::INFINITY; components];
    let mut hi = vec![f32::NEG_INFINITY; components];
    for element in values.chunks_exact(components) {
        for (k, &v) in element.iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    (lo, hi)
}
