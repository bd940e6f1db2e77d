//! `KHR_texture_basisu`: a KTX2 texture with Basis Universal payload (ETC1S with BasisLZ, UASTC
//! raw or with Zstandard) transcoded to RGBA8, through the pure-Rust `basisu` transcoder.
//!
//! Only what a glTF material may hold is accepted (the extension requires a 2D texture): one
//! face, no array layers, no depth, supercompression 0, 1 or 2. Mip level 0 is returned, rows
//! top to bottom (the extension requires `KTXorientation` "rd" or none).

use super::error::{check_pixels, CodecError, Rgba8Image};
use basisu::{DecodeFlags, TargetFormat, Transcoder};

const KTX2_MAGIC: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// True when `data` starts with the KTX2 file identifier.
pub fn is_ktx2(data: &[u8]) -> bool {
    data.starts_with(&KTX2_MAGIC)
}

fn u32_at(data: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]])
}

fn u64_at(data: &[u8], at: usize) -> u64 {
    u64::from(u32_at(data, at)) | (u64::from(u32_at(data, at + 4)) << 32)
}

/// Width and height of a KTX2 file's level 0, after the checks that keep the transcoder's
/// arithmetic and allocations within what the file can pay for: 2D only, every level and the
/// supercompression global data inside the file, and a Zstandard level no larger than its
/// blocks. Nothing is allocated.
pub fn dimensions(data: &[u8]) -> Result<(u32, u32), CodecError> {
    let invalid = |what: &str| Err(CodecError::Invalid(format!("KTX2: {what}")));
    if !is_ktx2(data) {
        return invalid("not a KTX2 file (bad identifier)");
    }
    if data.len() < 80 {
        return invalid("header is truncated");
    }
    let (width, height, depth) = (u32_at(data, 20), u32_at(data, 24), u32_at(data, 28));
    let (layers, faces, levels) = (u32_at(data, 32), u32_at(data, 36), u32_at(data, 40));
    let scheme = u32_at(data, 44);
    if width == 0 || height == 0 || depth != 0 || layers > 1 || faces != 1 {
        return Err(CodecError::Unsupported(format!(
            "KTX2: {width}×{height}×{depth}, {layers} layers, {faces} faces is not a 2D texture"
        )));
    }
    if scheme > 2 {
        return Err(CodecError::Unsupported(format!(
            "KTX2: supercompression scheme {scheme} is not none, BasisLZ or Zstandard"
        )));
    }
    if levels > 32 {
        return invalid("more than 32 mip levels");
    }
    let index_end = 80 + 24 * levels.max(1) as usize;
    if data.len() < index_end {
        return invalid("level index is truncated");
    }
    let inside = |offset: u64, length: u64| {
        offset
            .checked_add(length)
            .is_some_and(|end| end <= data.len() as u64)
    };
    for level in 0..levels.max(1) as usize {
        let at = 80 + 24 * level;
        if !inside(u64_at(data, at), u64_at(data, at + 8)) {
            return invalid(&format!("level {level} lies outside the file"));
        }
    }
    if !inside(u64_at(data, 64), u64_at(data, 72)) {
        return invalid("supercompression global data lies outside the file");
    }
    let blocks = u64::from(width.div_ceil(4)) * u64::from(height.div_ceil(4));
    if scheme == 2 && u64_at(data, 96) > blocks * 16 {
        return invalid("level 0 inflates to more bytes than its blocks hold");
    }
    Ok((width, height))
}

/// Transcodes mip level 0 of a KTX2 / Basis Universal file to RGBA8, refusing images of more
/// than `max_pixels` pixels before anything is allocated.
pub fn decode(data: &[u8], max_pixels: u64) -> Result<Rgba8Image, CodecError> {
    let (width, height) = dimensions(data)?;
    check_pixels("KTX2", width, height, max_pixels)?;
    let transcoder = Transcoder::new(data)
        .map_err(|e| CodecError::Invalid(format!("KTX2: not a Basis Universal texture ({e:?})")))?;
    if (width, height) != transcoder.base_dimensions() {
        return Err(CodecError::Invalid("KTX2: inconsistent dimensions".into()));
    }
    let pixels = transcoder
        .transcode(0, TargetFormat::Rgba32, DecodeFlags::NONE)
        .map_err(|e| CodecError::Invalid(format!("KTX2: level 0 does not transcode ({e:?})")))?;
    if pixels.len() as u64 != u64::from(width) * u64::from(height) * 4 {
        return Err(CodecError::Invalid(
            "KTX2: transcoded level 0 has the wrong size".into(),
        ));
    }
    Ok(Rgba8Image {
        width,
        height,
        pixels,
    })
}
