//! glTF at the edge: reading files into rigs, and writing posed files that keep every byte the
//! pose did not change.

mod accessor;
mod container;
mod error;
mod json_edit;
mod load;
mod write;

pub use container::{write_glb, Container, ContainerKind};
pub use error::{GltfError, Location};
pub(crate) use load::without_position;
pub use load::{load, load_bytes, GltfFile};
pub use write::{kind_for_path, posed_bytes, write_posed, WriteOptions, WriteSummary};
