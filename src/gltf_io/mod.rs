//! glTF at the edge: reading files into rigs, and writing posed files that keep every byte the
//! pose did not change.

mod accessor;
mod container;
mod error;
mod load;

pub use container::{write_glb, Container, ContainerKind};
pub use error::{GltfError, Location};
pub use load::{load, load_bytes, GltfFile};
