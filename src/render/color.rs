//! sRGB encoding and decoding by table: textures are sRGB-encoded and decoded to linear light
//! for filtering and shading; the image is encoded back to sRGB.

use std::sync::LazyLock;

/// sRGB 8-bit code to linear intensity.
pub(crate) static SRGB_TO_LINEAR: LazyLock<[f32; 256]> = LazyLock::new(|| {
    std::array::from_fn(|i| {
        let c = i as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    })
});

/// Entries of the linear-to-sRGB table: fine enough that neighbouring entries never skip an
/// 8-bit code.
pub(crate) const ENCODE_STEPS: usize = 4096;

/// Linear intensity in steps of 1/[`ENCODE_STEPS`] to an sRGB 8-bit code.
pub(crate) static LINEAR_TO_SRGB: LazyLock<Vec<u8>> = LazyLock::new(|| {
    (0..=ENCODE_STEPS)
        .map(|i| {
            let l = i as f32 / ENCODE_STEPS as f32;
            let c = if l <= 0.003_130_8 {
                l * 12.92
            } else {
                1.055 * l.powf(1.0 / 2.4) - 0.055
            };
            (c * 255.0 + 0.5) as u8
        })
        .collect()
});

/// Linear intensity (clamped to [0, 1]) to an sRGB 8-bit code.
#[inline]
pub(crate) fn linear_to_srgb8(l: f32) -> u8 {
    LINEAR_TO_SRGB[(l.clamp(0.0, 1.0) * ENCODE_STEPS as f32 + 0.5) as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_tables_round_trip_every_code() {
        for i in 0..=255u8 {
            assert_eq!(linear_to_srgb8(SRGB_TO_LINEAR[i as usize]), i);
        }
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(7.0), 255);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
    }
}
