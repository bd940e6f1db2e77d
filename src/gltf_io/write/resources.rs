//! External resources beside the output: an output written to another folder than its input
//! gets copies of the buffer and image files it names, so it can find them.

use std::path::{Path, PathBuf};

use super::super::container::ContainerKind;
use super::super::error::{GltfError, Location};
use super::super::import::GltfFile;
use super::super::uri::{
    folder_of, percent_decode, read_image_file, read_regular, read_resource, Resolver, Target,
};
use crate::atomic::write_atomically;

/// Relative URIs of external buffers and images that the output must be able to find, with
/// how many bytes of each to copy at most.
fn external_uris(file: &GltfFile, kind: ContainerKind) -> Vec<(String, String, u64)> {
    let doc = &file.document;
    let mut uris = Vec::new();
    for (i, b) in doc.buffers.iter().enumerate() {
        if let Some(uri) = &b.uri {
            // Buffer 0 moves into the BIN chunk when writing a .glb.
            if !(i == 0 && kind == ContainerKind::Glb) {
                uris.push((
                    format!("buffers[{i}].uri"),
                    uri.clone(),
                    b.byte_length as u64,
                ));
            }
        }
    }
    for (i, image) in doc.images.iter().enumerate() {
        if let Some(uri) = &image.uri {
            uris.push((
                format!("images[{i}].uri"),
                uri.clone(),
                MAX_IMAGE_COPY_BYTES,
            ));
        }
    }
    uris.retain(|(_, u, _)| {
        !u.starts_with("data:") && !u.contains(':') && !Path::new(u).is_absolute()
    });
    uris
}

/// Largest image file copied beside an output.
const MAX_IMAGE_COPY_BYTES: u64 = 1 << 30;

/// Reads image file `src` (named at JSON path `at` of `model`) whole, up to `limit` bytes: an
/// image has no declared length, unlike a buffer.
fn read_image(model: &Path, at: &str, src: &Path, limit: u64) -> Result<Vec<u8>, GltfError> {
    read_image_file(src, limit).map_err(|source| GltfError::Resource {
        file: model.to_path_buf(),
        location: Location::Json(at.to_string()),
        resource: src.to_path_buf(),
        source,
    })
}

/// Copies external resources next to `output` when it lies in another folder than the input.
/// Buffers must be there; an image that is missing, unreadable, or outside the folder without
/// `allow_external` is skipped with a warning (posing never needs one).
pub(super) fn copy_resources(
    file: &GltfFile,
    output: &Path,
    kind: ContainerKind,
    force: bool,
    warnings: &mut Vec<String>,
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
    let resolver = Resolver {
        model: &file.path,
        allow_external: file.options.allow_external,
    };
    let mut copied = Vec::new();
    for (at, uri, limit) in external_uris(file, kind) {
        let image = at.starts_with("images");
        // An image that may not be read (outside the folder without `allow_external`) is not
        // copied either, with a warning; a buffer there is an error, as when loading.
        let src = match resolver.resolve(&at, &uri) {
            Ok(Target::File(src)) => src,
            Ok(Target::Data(_)) => continue,
            Err(e) if image => {
                warnings.push(format!("{e}; the output names it but it was not copied"));
                continue;
            }
            Err(e) => return Err(e),
        };
        let dst = folder_of(output).join(percent_decode(&uri));
        let read = if image {
            read_image(&file.path, &at, &src, limit)
        } else {
            read_resource(&file.path, &at, &src, limit)
        };
        let data = match read {
            Ok(data) => data,
            Err(e) if image => {
                warnings.push(format!("{e}; the output names it but it was not copied"));
                continue;
            }
            Err(e) => return Err(e),
        };
        if let Ok(existing) = read_regular(&dst, limit) {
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
