//! glTF at the edge: reading files into rigs, and writing posed files that keep every byte the
//! pose did not change.
//!
//! Reading goes bytes → [`Container`] (JSON or GLB) → typed document (`document`, tolerant as
//! the specification allows) → `validate` (indices, enums, required extensions, each problem
//! named by its JSON path) → `import` (skeleton, skins, meshes, materials, animations,
//! cameras), which reads binary data through `resources` and `accessor` with every count checked
//! against the bytes before anything is allocated. File and URI input lives in `uri`, shared
//! with the writer. Writing edits the original JSON text in place (`json_edit`, `write`).
//!
//! Nothing here panics on any input: each problem is a [`GltfError`] naming the file, the place
//! and what is wrong, or a warning in [`GltfFile::warnings`] when loading can go on.

mod accessor;
mod container;
mod document;
mod error;
mod extensions;
mod import;
mod json_edit;
mod options;
mod resources;
mod uri;
mod validate;
mod write;

pub use container::{write_glb, Container, ContainerKind};
pub(crate) use document::without_position;
pub use error::{GltfError, Location};
pub use import::{load, load_bytes, load_bytes_with, load_with, GltfFile};
pub use options::{Geometry, LoadOptions};
pub(crate) use uri::{read_image_file, read_regular, referenced_files};
pub use write::{
    kind_for_path, posed_bytes, posed_bytes_with_clips, write_posed, write_posed_with_clips,
    WriteOptions, WriteSummary,
};
