//! `EXT_texture_webp`: a WebP image (lossy or lossless, with or without alpha) decoded to RGBA8
//! by the `image` crate's WebP decoder (`image-webp`, pure Rust). An animated WebP gives its
//! first frame.

use super::error::{check_pixels, CodecError, Rgba8Image};
use image::ImageDecoder;
use std::io::Cursor;

/// True when `data` is a RIFF container holding WebP.
pub fn is_webp(data: &[u8]) -> bool {
    data.len() >= 12 && &data[..4] == b"RIFF" && &data[8..12] == b"WEBP"
}

/// Decodes a WebP image to RGBA8, refusing images of more than `max_pixels` pixels once the
/// header is read and before the pixels are allocated.
pub fn decode(data: &[u8], max_pixels: u64) -> Result<Rgba8Image, CodecError> {
    let bad = |e: image::ImageError| CodecError::Invalid(format!("WebP: {e}"));
    let decoder = image::codecs::webp::WebPDecoder::new(Cursor::new(data)).map_err(bad)?;
    let (width, height) = decoder.dimensions();
    check_pixels("WebP", width, height, max_pixels)?;
    let pixels = image::DynamicImage::from_decoder(decoder)
        .map_err(bad)?
        .into_rgba8()
        .into_raw();
    Ok(Rgba8Image {
        width,
        height,
        pixels,
    })
}
