//! What the decoders share: their error and the decoded image, with the pixel-budget check every
//! image decoder runs before allocating.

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
