//! The binary data behind a document: buffers and buffer views, read when first needed.
//!
//! A buffer is read only when an accessor or image needs it, so a buffer that nothing reads may
//! be absent (the specification allows a buffer without data). Each buffer is read at most once
//! and never beyond its `byteLength`. Buffer views are the one place bytes are handed to the
//! accessor reader, which makes them the hook for view-level decoders
//! (`EXT_meshopt_compression` decodes a view's bytes; see issue 9).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use super::container::{Container, ContainerKind};
use super::document::Root;
use super::error::GltfError;
use super::uri::{read_resource, Resolver, Target};

/// Bytes of zero-filled data (accessors without `bufferView`) one accessor may ask for.
pub(crate) const MAX_UNBACKED_ACCESSOR_BYTES: usize = 32 << 20;
/// Bytes of zero-filled data a whole file may ask for.
pub(crate) const MAX_UNBACKED_FILE_BYTES: usize = 512 << 20;

/// Buffer contents read so far, indexed like `buffers`.
#[derive(Debug, Default)]
pub(crate) struct Store {
    buffers: Vec<OnceLock<Vec<u8>>>,
    unbacked: AtomicUsize,
}

impl Store {
    /// Storage for `count` buffers, none read yet.
    pub fn new(count: usize) -> Store {
        Store {
            buffers: (0..count).map(|_| OnceLock::new()).collect(),
            unbacked: AtomicUsize::new(0),
        }
    }
}

/// Everything needed to reach the bytes of a document.
#[derive(Clone, Copy)]
pub(crate) struct Data<'a> {
    /// The model file, for messages and relative URIs.
    pub file: &'a Path,
    pub root: &'a Root,
    pub container: &'a Container,
    pub store: &'a Store,
    pub allow_external: bool,
}

impl<'a> Data<'a> {
    /// The bytes of buffer `index`, exactly `byteLength` long (the caller checked the index).
    pub fn buffer(&self, index: usize) -> Result<&'a [u8], GltfError> {
        let buffer = &self.root.buffers[index];
        let at = || format!("buffers[{index}]");
        if let Some(bytes) = self.store.buffers[index].get() {
            return Ok(bytes);
        }
        let bytes = match &buffer.uri {
            None => {
                let bin = match self.container.kind {
                    ContainerKind::Glb if index == 0 => self.container.bin_bytes(),
                    _ => None,
                };
                let Some(bin) = bin else {
                    return Err(GltfError::at(
                        self.file,
                        at(),
                        "the buffer has no data: it has no uri and is not the GLB's BIN chunk",
                    ));
                };
                // The BIN chunk may carry up to 3 bytes of padding beyond byteLength.
                return bin.get(..buffer.byte_length).ok_or_else(|| {
                    GltfError::at(
                        self.file,
                        format!("{}.byteLength", at()),
                        format!(
                            "the buffer declares {} bytes but the BIN chunk has only {}",
                            buffer.byte_length,
                            bin.len()
                        ),
                    )
                });
            }
            Some(uri) => {
                let uri_at = format!("{}.uri", at());
                let resolver = Resolver {
                    model: self.file,
                    allow_external: self.allow_external,
                };
                match resolver.resolve(&uri_at, uri)? {
                    Target::Data(mut bytes) => {
                        if bytes.len() < buffer.byte_length {
                            return Err(GltfError::at(
                                self.file,
                                format!("{}.byteLength", at()),
                                format!(
                                    "the buffer declares {} bytes but its data URI holds only {}",
                                    buffer.byte_length,
                                    bytes.len()
                                ),
                            ));
                        }
                        bytes.truncate(buffer.byte_length);
                        bytes
                    }
                    Target::File(path) => {
                        read_resource(self.file, &uri_at, &path, buffer.byte_length as u64)?
                    }
                }
            }
        };
        Ok(self.store.buffers[index].get_or_init(|| bytes))
    }

    /// The bytes of buffer view `index`, checked to lie inside its buffer.
    pub fn view(&self, index: usize) -> Result<&'a [u8], GltfError> {
        let view = &self.root.buffer_views[index];
        // Issue 9: a view with EXT_meshopt_compression is decoded here (once, cached like a
        // buffer) from its compressed source; its own buffer is only a fallback.
        let data = self.buffer(view.buffer)?;
        let range = view.byte_offset..view.byte_offset.saturating_add(view.byte_length);
        data.get(range).ok_or_else(|| {
            GltfError::at(
                self.file,
                format!("bufferViews[{index}]"),
                format!(
                    "bytes {}..{} lie outside buffer {} ({} bytes)",
                    view.byte_offset,
                    view.byte_offset.saturating_add(view.byte_length),
                    view.buffer,
                    data.len()
                ),
            )
        })
    }

    /// Accounts for `bytes` of zero-filled accessor data, refusing more than the limits allow:
    /// such data costs the file nothing, so it must not cost the machine much either.
    pub fn reserve_unbacked(&self, accessor: usize, bytes: usize) -> Result<(), GltfError> {
        let total = self.store.unbacked.fetch_add(bytes, Ordering::Relaxed);
        if bytes > MAX_UNBACKED_ACCESSOR_BYTES
            || total.saturating_add(bytes) > MAX_UNBACKED_FILE_BYTES
        {
            return Err(GltfError::at(
                self.file,
                format!("accessors[{accessor}]"),
                format!(
                    "the accessor has no bufferView and would need {bytes} bytes of zeros; rigpose allows {} MiB per accessor and {} MiB per file",
                    MAX_UNBACKED_ACCESSOR_BYTES >> 20,
                    MAX_UNBACKED_FILE_BYTES >> 20
                ),
            ));
        }
        Ok(())
    }
}
