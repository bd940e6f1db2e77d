//! Any glTF image to RGBA8: the format is told from the bytes (a file's `mimeType` can lie), then
//! the one decoder for it runs under the pixel budget.

use super::error::{check_pixels, CodecError, Rgba8Image};
use super::{ktx2, webp};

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
