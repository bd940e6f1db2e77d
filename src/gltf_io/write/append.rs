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
        let offset = self.data.len();
        for v in values {
            self.data.extend_from_slice(&v.to_le_bytes());
        }
        let length = self.data.len() - offset;
        let target = target.map_or(String::new(), |t| format!(",\"target\":{t}"));
        let view = self.push_element(
            "bufferViews",
            format!(
                "{{\"buffer\":{},\"byteOffset\":{offset},\"byteLength\":{length}{target}}}",
                self.buffer_index
            ),
        );
        let count = values.len() / components.max(1);
        let bounds = if with_bounds && count > 0 {
            let mut lo = vec![f32::INFINITY; components];
            let mut hi = vec![f32::NEG_INFINITY; components];
            for element in values.chunks_exact(components) {
                for (k, &v) in element.iter().enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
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
