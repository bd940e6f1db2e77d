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
pub mod ktx2;
pub mod meshopt;
pub mod webp;

/// The default image budget: 8192 × 8192 pixels (256 MiB of RGBA8).
pub const DEFAULT_MAX_PIXELS: u64 = 8192 * 8192;

/// Why data did not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CodecError {
    /// The data is malformed or breaks its extension's rules.
    #[error("{0}")]
    Invalid(String),
    /// The data is well-formed but uses something these decoders do not support.
    #[error("{0}")]
    Unsupported(String),
    /// The data declares more output than the caller's budget allows.
    #[error("{0}")]
    TooLarge(String),
}

/// Straight (not premultiplied) RGBA8 pixels, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rgba8Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 4` bytes.
    pub pixels: Vec<u8>,
}

/// Refuses a `width × height` image over `max_pixels`.
pub(crate) fn check_pixels(
    what: &str,
    width: u32,
    height: u32,
    max_pixels: u64,
) -> Result<(), CodecError> {
    let pixels = u64::from(width) * u64::from(height);
    if pixels > max_pixels {
        return Err(CodecError::TooLarge(format!(
            "{what} image is {width}×{height} = {pixels} pixels, over the limit of {max_pixels}"
        )));
    }
    Ok(())
}

/// An image file format, told from its first bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (core glTF).
    Png,
    /// JPEG (core glTF).
    Jpeg,
    /// WebP (`EXT_texture_webp`).
    WebP,
    /// KTX2 with Basis Universal (`KHR_texture_basisu`).
    Ktx2,
}

impl ImageFormat {
    /// The format of `data` by its signature, whatever `mimeType` the file claims.
    pub fn sniff(data: &[u8]) -> Option<ImageFormat> {
        if data.starts_with(b"\x89PNG\r\n\x1a\n") {
            Some(ImageFormat::Png)
        } else if data.starts_with(&[0xFF, 0xD8, 0xFF]) {
            Some(ImageFormat::Jpeg)
        } else if webp::is_webp(data) {
            Some(ImageFormat::WebP)
        } else if ktx2::is_ktx2(data) {
            Some(ImageFormat::Ktx2)
        } else {
            None
        }
    }
}

/// Decodes a glTF image (PNG, JPEG, WebP or KTX2, told from its bytes) to RGBA8, refusing
/// images of more than `max_pixels` pixels before their pixels are allocated.
pub fn decode_image(data: &[u8], max_pixels: u64) -> Result<Rgba8Image, CodecError> {
    let format = ImageFormat::sniff(data).ok_or_else(|| {
        CodecError::Unsupported("image is not PNG, JPEG, WebP or KTX2".to_string())
    })?;
    let (name, format) = match format {
        ImageFormat::WebP => return webp::decode(data, max_pixels),
        ImageFormat::Ktx2 => return ktx2::decode(data, max_pixels),
        ImageFormat::Png => ("PNG", image::ImageFormat::Png),
        ImageFormat::Jpeg => ("JPEG", image::ImageFormat::Jpeg),
    };
    let bad = |e: image::ImageError| CodecError::Invalid(format!("{name}: {e}"));
    let mut reader = image::ImageReader::with_format(std::io::Cursor::new(data), format);
    let (width, height) = image::ImageReader::with_format(std::io::Cursor::new(data), format)
        .into_dimensions()
        .map_err(bad)?;
    check_pixels(name, width, height, max_pixels)?;
    // Header dimensions checked; cap the decoder's own allocations to match.
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(max_pixels.saturating_mul(4).saturating_add(1 << 20));
    reader.limits(limits);
    let pixels = reader.decode().map_err(bad)?.into_rgba8().into_raw();
    Ok(Rgba8Image {
        width,
        height,
        pixels,
    })
}
