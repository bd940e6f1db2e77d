//! What the caller decides about loading: how far URIs may reach, and how much geometry to
//! decode up front.

/// How to load a glTF file. `LoadOptions::default()` is what every command uses unless told
/// otherwise.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Read buffers and images that lie outside the model's folder: absolute paths, `file:`
    /// URIs, and relative paths that climb out of the folder (`../x.bin`, or a symbolic link
    /// that leads out). Default: `false`, so a model from an upload reads nothing but itself
    /// and the files beside it. Remote URIs (`http:`) are never fetched.
    pub allow_external: bool,
    /// Which mesh geometry to decode while loading. Default: [`Geometry::Decode`].
    pub geometry: Geometry,
    /// Leave a GLB's BIN chunk in the file even when [`Geometry::Decode`] decodes every mesh:
    /// the file is mapped, or each buffer view read, when an accessor or an image needs it,
    /// rather than read whole into memory first. The rig is the same; the file's
    /// [`GltfFile::container`](crate::GltfFile::container) holds only the header and the JSON
    /// chunk, and the mapping lives as long as the file. For callers that keep the rig and let
    /// the file go (`rigpose render`): loading a 46 MB character this way skips copying its
    /// 46 MB into fresh memory. [`Geometry::Skip`] and [`Geometry::Shape`] leave the chunk on
    /// disk whatever this says. With [`Geometry::Decode`], the accessors are read from the
    /// file a 256 kB piece at a time (`pread`) as they are decoded, so that the file's bytes
    /// and the decoded copy are not both resident (the 46 MB character's load peaks at 55 MB
    /// instead of 86 MB). Default: `false`.
    pub bin_on_disk: bool,
}

/// Whether mesh geometry is decoded while loading.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Geometry {
    /// Decode every mesh (vertices, influences, triangles) while loading, so the rig is ready
    /// for skinning, bounds, rendering and baking.
    #[default]
    Decode,
    /// Decode no mesh: `rig.meshes` keep their names but no primitives, and nothing a mesh
    /// alone needs is read or decompressed (a meshopt or Draco mesh stays compressed), nor any
    /// embedded image (`rig.images` hold [`ImageSource::Skipped`](crate::ImageSource::Skipped)
    /// for them; image files are located as always, never read); its
    /// accessors are only checked against the sizes the document declares. `rig.instances`
    /// keep each node's skin as the file states it (the check that a skinned mesh has
    /// JOINTS/WEIGHTS needs its geometry). For callers that only pose and write (FK needs no
    /// geometry; `rigpose pose` loads this way unless it bakes, previews or runs IK, whose
    /// tolerance is relative to the posed geometry's size);
    /// [`crate::gltf_io::GltfFile::decode_mesh`] decodes one mesh later, on demand, with the
    /// same checks. Baking needs the geometry and refuses a file loaded this way.
    Skip,
    /// Decode what a mesh's shape and skinning need, and nothing else: `POSITION`, the
    /// `JOINTS_n`/`WEIGHTS_n` sets and morph targets, with every check [`Geometry::Decode`]
    /// makes on them. Indices get the same checks (every index inside the primitive's
    /// vertices) but triangle lists are counted, not kept: such a primitive's `triangles` is
    /// empty and its topology [`Topology::CountedTriangles`](crate::Topology) says how many
    /// ([`Primitive::triangle_count`](crate::Primitive::triangle_count)). Normals, tangents,
    /// texture coordinates and colours are checked against the sizes the document declares,
    /// never read (the primitives hold `None` for them), and embedded images are not read.
    /// For callers that report counts, influences and skinned bounds (`rigpose inspect`); a
    /// GLB's BIN chunk stays on disk as with [`Geometry::Skip`], each buffer view read (or
    /// mapped) when an accessor needs it. Counted primitives are not drawn, and baking refuses
    /// a file loaded this way.
    Shape,
}
