//! Decoders for the compressed data characters are shipped with: geometry compressed by
//! meshopt or Draco, textures in WebP or KTX2 / Basis Universal. Each is a pure function from the
//! bytes a glTF file holds to decoded data; none knows about rigs or the loader, which decides
//! what to decode and when (lazily, per mesh).
//!
//! | extension | function | accepts | crate, and why |
//! |---|---|---|---|
//! | `EXT_meshopt_compression`, `KHR_meshopt_compression` | [`meshopt::decode`] | modes ATTRIBUTES (vertex codec v0 and v1), TRIANGLES, INDICES; filters NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL, COLOR | `meshopt` 0.7, binding meshoptimizer 1.3's own decoder and filters (the reference; SIMD, several GB/s) |
//! | `KHR_draco_mesh_compression` | [`draco::decode`] | triangle-mesh streams (edgebreaker and sequential), attributes by unique id, returned as the accessor's component type | `draco-core` 2.3, pure Rust; decodes bit for bit what Google's decoder does, vertex order included (see the commit that added it for the comparison) |
//! | `KHR_texture_basisu` | [`ktx2::decode`] | 2D KTX2 with ETC1S/BasisLZ or UASTC (none or Zstandard); level 0 to RGBA8 | `basisu` 0.1, pure Rust port of Binomial's transcoder, byte-identical to it on the test textures |
//! | `EXT_texture_webp` | [`webp::decode`] | lossy and lossless WebP, with alpha | `image` 0.25's `webp` feature (`image-webp`, pure Rust) |
//! | core PNG and JPEG, and the above | [`decode_image`] | picks the decoder from the bytes | `image` 0.25 for PNG and JPEG |
//!
//! Every input may be hostile. Each decoder checks what the data declares against a caller's
//! budget before it allocates: meshopt and Draco take a byte budget (`max_bytes`), and meshopt
//! also refuses a stream declaring more output than its codec can produce from its size (1024×
//! for vertex data); image decoders take a pixel budget (`max_pixels`, see
//! [`DEFAULT_MAX_PIXELS`]). Malformed data is a [`CodecError`], never a panic: the tests run
//! thousands of truncated and bit-flipped streams through each decoder.

pub mod draco;
mod error;
mod image;
pub mod ktx2;
pub mod meshopt;
pub mod webp;

pub use error::{CodecError, Rgba8Image, DEFAULT_MAX_PIXELS};
pub use image::{decode_image, ImageFormat};
