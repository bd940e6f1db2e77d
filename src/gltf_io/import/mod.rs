//! Turns a glTF file into a [`Rig`]: bytes → container → typed document → validation → import.
//!
//! Everything is checked here, once, so the runtime needs no further checks: JSON syntax (with
//! line and column), the document's own validity (index ranges, enum values, with a JSON path),
//! buffer and accessor bounds before any allocation, attribute types and counts, index ranges,
//! joint indices against every skin that uses a mesh, finite numbers. Problems that do not stop
//! loading (an image that cannot be found, a channel that animates through an extension) become
//! warnings.
//!
//! Import is split by what it builds (skeleton, skins, meshes, materials, animations, cameras).
//! Meshes are imported one at a time through [`GltfFile::decode_mesh`]'s entry, so a caller
//! that needs no geometry can skip it ([`Geometry::Skip`]) and decoders of compressed geometry
//! plug in per primitive (see `mesh.rs`).

mod animation;
mod camera;
mod draco;
mod importer;
mod material;
mod mesh;
mod morph;
mod skeleton;
mod skin;

use std::path::{Path, PathBuf};

use super::container::Container;
use super::document::{self, Root};
use super::error::GltfError;
use super::options::{Geometry, LoadOptions};
use super::resources::{Data, Store};
use super::uri;
use super::validate::validate;
use crate::model::mesh::Mesh;
use crate::model::rig::Rig;
pub(crate) use draco::{Decoded, DRACO};
use importer::Importer;

/// The `WEIGHTS_n` sets of a primitive as the file stores them: each set's accessor index and
/// its weights, in set order.
pub(crate) type StoredWeights = Vec<(usize, Vec<[f32; 4]>)>;

/// A glTF file loaded for posing: the rig plus what a lossless writer needs.
#[derive(Debug)]
pub struct GltfFile {
    /// The path it was read from.
    pub path: PathBuf,
    /// The original bytes (without a GLB's BIN chunk when it was left on disk).
    pub container: Container,
    /// The rig built from it.
    pub rig: Rig,
    /// Problems that did not stop loading (one line each, file name included).
    pub warnings: Vec<String>,
    /// The validated document, kept for the writer (resource URIs) and for deferred decoding.
    pub(crate) document: Root,
    /// Buffers read so far.
    pub(crate) store: Store,
    /// The options it was loaded with.
    pub(crate) options: LoadOptions,
}

/// Reads and validates `path` with the default [`LoadOptions`].
pub fn load(path: &Path) -> Result<GltfFile, GltfError> {
    load_with(path, &LoadOptions::default())
}

/// Reads and validates `path`.
///
/// Only a regular file is read, and a GLB only up to the length its header declares. With
/// [`Geometry::Skip`] or [`Geometry::Shape`], or with [`LoadOptions::bin_on_disk`], a GLB's BIN
/// chunk is left in the file: the loader reads (or maps) the buffer views the accessors it
/// decodes need, and the writer copies the chunk from the input file
/// ([`Container::bin_on_disk`]).
pub fn load_with(path: &Path, options: &LoadOptions) -> Result<GltfFile, GltfError> {
    let bin_on_disk = options.bin_on_disk || options.geometry != Geometry::Decode;
    match uri::open_model(path, bin_on_disk)? {
        uri::Model::Bytes(bytes) => load_bytes_with(path, bytes, options),
        uri::Model::Glb(mut container) => {
            // A caller that asked for the chunk on disk and decodes it all keeps the rig and
            // lets the file go: the accessors are read in pieces, never mapped in whole.
            container.read_pieces(options.bin_on_disk && options.geometry == Geometry::Decode);
            load_container(path, container, options)
        }
    }
}

/// Loads a file whose bytes are already in memory, with the default [`LoadOptions`]; `path`
/// names it in messages and resolves relative URIs.
pub fn load_bytes(path: &Path, bytes: Vec<u8>) -> Result<GltfFile, GltfError> {
    load_bytes_with(path, bytes, &LoadOptions::default())
}

/// Loads a file whose bytes are already in memory; `path` names it in messages and resolves
/// relative URIs.
pub fn load_bytes_with(
    path: &Path,
    bytes: Vec<u8>,
    options: &LoadOptions,
) -> Result<GltfFile, GltfError> {
    let container = Container::parse(path, bytes)?;
    load_container(path, container, options)
}

fn load_container(
    path: &Path,
    container: Container,
    options: &LoadOptions,
) -> Result<GltfFile, GltfError> {
    let document = document::parse(path, container.json_bytes())?;
    validate(path, &document)?;
    let store = Store::new(&document);
    let (rig, warnings) = {
        let data = Data {
            file: path,
            root: &document,
            container: &container,
            store: &store,
            allow_external: options.allow_external,
        };
        let mut importer = Importer {
            data,
            warnings: Vec::new(),
            shape_only: false,
        };
        let rig = importer.import(options.geometry)?;
        (rig, importer.warnings)
    };
    Ok(GltfFile {
        path: path.to_path_buf(),
        container,
        rig,
        warnings,
        document,
        store,
        options: options.clone(),
    })
}

impl GltfFile {
    /// Decodes mesh `index` (as [`Geometry::Decode`] would have while loading), checking its
    /// joint indices against the skins of the nodes that draw it. Returns the mesh and the
    /// warnings its decoding raised. For files loaded with [`Geometry::Skip`].
    pub fn decode_mesh(&self, index: usize) -> Result<(Mesh, Vec<String>), GltfError> {
        let mut importer = Importer {
            data: self.data(),
            warnings: Vec::new(),
            shape_only: false,
        };
        if index >= self.document.meshes.len() {
            return Err(GltfError::at(
                &self.path,
                format!("meshes[{index}]"),
                "the mesh does not exist",
            ));
        }
        let mut mesh = importer.mesh(index)?;
        if let Some(user) = mesh::SkinUser::smallest(&self.document, &self.rig.skins, index) {
            importer.check_joints(index, &mut mesh, user)?;
        }
        Ok((mesh, importer.warnings))
    }

    /// The values the Draco stream of primitive `prim` of mesh `mesh` holds (empty when the
    /// primitive is not Draco-compressed), decoded again for a writer that needs them raw.
    pub(crate) fn draco_values(&self, mesh: usize, prim: usize) -> Result<Decoded, GltfError> {
        let importer = Importer {
            data: self.data(),
            warnings: Vec::new(),
            shape_only: false,
        };
        let path = format!("meshes[{mesh}].primitives[{prim}]");
        importer.draco(&path, &self.document.meshes[mesh].primitives[prim])
    }

    /// The `WEIGHTS_n` sets of primitive `prim` of mesh `mesh` as the file stores them, before
    /// the loader renormalised them (normalised integers dequantised; negative weights and
    /// sums other than 1 kept), each with its accessor index; empty when the primitive has no
    /// weights or does not exist.
    pub(crate) fn stored_weights(
        &self,
        mesh: usize,
        prim: usize,
    ) -> Result<StoredWeights, GltfError> {
        let Some(p) = self
            .document
            .meshes
            .get(mesh)
            .and_then(|m| m.primitives.get(prim))
        else {
            return Ok(Vec::new());
        };
        let importer = Importer {
            data: self.data(),
            warnings: Vec::new(),
            shape_only: false,
        };
        importer.stored_weights(&format!("meshes[{mesh}].primitives[{prim}]"), p)
    }

    /// The accessor of `WEIGHTS_0` of primitive `prim` of mesh `mesh`, if it has one.
    pub(crate) fn weights_accessor(&self, mesh: usize, prim: usize) -> Option<usize> {
        let p = self.document.meshes.get(mesh)?.primitives.get(prim)?;
        p.attributes.get("WEIGHTS_0").copied()
    }

    /// The skin's `skeleton` property as the file sets it (a glTF node index), if it does.
    pub(crate) fn skin_skeleton(&self, skin: usize) -> Option<usize> {
        self.document.skins.get(skin).and_then(|s| s.skeleton)
    }

    /// The accessor of skin `skin`'s inverse bind matrices, if the file gives one.
    pub(crate) fn skin_inverse_binds(&self, skin: usize) -> Option<usize> {
        self.document
            .skins
            .get(skin)
            .and_then(|s| s.inverse_bind_matrices)
    }

    /// Whether glTF node `node` gives its transform as a `matrix` (rather than TRS).
    pub(crate) fn node_has_matrix(&self, node: usize) -> bool {
        self.document
            .nodes
            .get(node)
            .is_some_and(|n| n.matrix.is_some())
    }

    /// The document's root-level `extensions` (extension name to its JSON, unparsed): the
    /// sections no importer reads, such as a VRM model's humanoid map (`VRMC_vrm`, `VRM`).
    pub fn root_extensions(&self) -> &std::collections::BTreeMap<String, serde_json::Value> {
        &self.document.extensions
    }

    /// Whether every mesh's geometry was decoded while loading.
    pub fn geometry_decoded(&self) -> bool {
        self.options.geometry == Geometry::Decode
    }

    pub(crate) fn data(&self) -> Data<'_> {
        Data {
            file: &self.path,
            root: &self.document,
            container: &self.container,
            store: &self.store,
            allow_external: self.options.allow_external,
        }
    }
}
