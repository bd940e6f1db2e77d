//! Moving buffers between containers: a .gltf written as .glb gets buffer 0 and every
//! data-URI buffer merged into the BIN chunk (buffer views re-pointed); a .glb written as .gltf
//! gets its BIN chunk as a data URI. External buffers stay where they are.

use super::super::error::GltfError;
use super::super::import::GltfFile;
use super::super::json_edit::{Edits, Node};

/// The `buffers` array of a .gltf turned .glb: buffer 0 (members kept, `uri` dropped) and the
/// external buffers that stay outside the BIN chunk.
pub(super) struct PackedBuffers {
    first: Node,
    kept: Vec<String>,
}

impl PackedBuffers {
    /// The array's text once the BIN chunk is `bin_len` bytes long.
    pub(super) fn render(&self, text: &str, bin_len: usize) -> String {
        let mut e = Edits::default();
        e.remove_member(text, &self.first, "uri");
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
pub(super) fn pack_buffers_for_glb(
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
        // The loader's reading of the buffer: folder-bound, and never past its byteLength.
        let data: &[u8] = match (&uri, file.document.buffers.get(i)) {
            (Some(_), Some(_)) => file.data().buffer(i)?,
            _ => &[],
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

pub(super) fn declared_length(text: &str, buffer: &Node) -> usize {
    buffer
        .member("byteLength")
        .and_then(|m| text[m.value.span.clone()].trim().parse().ok())
        .unwrap_or(usize::MAX)
}
