//! KTX2 / Basis Universal and WebP textures against Binomial's transcoder and libwebp.

use super::*;

/// Decodes a PNG reference written by make-variants.mjs.
fn reference_png(name: &str) -> (u32, u32, Vec<u8>) {
    let image = image::open(variants().join(name)).unwrap().to_rgba8();
    (image.width(), image.height(), image.into_raw())
}

fn assert_same_pixels(name: &str, decoded: &codec::Rgba8Image, reference: &str) {
    let (w, h, pixels) = reference_png(reference);
    assert_eq!((decoded.width, decoded.height), (w, h), "{name}: size");
    let differing = decoded
        .pixels
        .iter()
        .zip(&pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing,
        0,
        "{name}: {differing} of {} bytes differ from {reference}",
        pixels.len()
    );
}

#[test]
fn ktx2_equals_binomials_transcoder() {
    for (name, codec_name) in [
        ("checker_quad.ktx2-etc1s", "ETC1S"),
        ("checker_quad.ktx2-uastc", "UASTC"),
    ] {
        let glb = Glb::read(&format!("{name}.glb"));
        assert_eq!(glb.json["images"][0]["mimeType"], "image/ktx2");
        assert!(glb.json["textures"][0]["extensions"]["KHR_texture_basisu"].is_object());
        let data = glb.image(0);
        assert_eq!(ImageFormat::sniff(data), Some(ImageFormat::Ktx2));
        let image =
            ktx2::decode(data, codec::DEFAULT_MAX_PIXELS).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_same_pixels(codec_name, &image, &format!("{name}.image0.png"));
        assert_eq!(
            codec::decode_image(data, codec::DEFAULT_MAX_PIXELS).unwrap(),
            image
        );
    }
    // The UASTC variant is Zstandard-supercompressed, the ETC1S one BasisLZ.
    let scheme = |name: &str| {
        let glb = Glb::read(name);
        u32::from_le_bytes(glb.image(0)[44..48].try_into().unwrap())
    };
    assert_eq!(
        (
            scheme("checker_quad.ktx2-etc1s.glb"),
            scheme("checker_quad.ktx2-uastc.glb")
        ),
        (1, 2)
    );
}

#[test]
fn webp_equals_libwebp() {
    for name in ["checker_quad.gt-webp", "checker_quad.gt-webp-lossless"] {
        let glb = Glb::read(&format!("{name}.glb"));
        assert_eq!(glb.json["images"][0]["mimeType"], "image/webp");
        let data = glb.image(0);
        assert_eq!(ImageFormat::sniff(data), Some(ImageFormat::WebP));
        let image =
            webp::decode(data, codec::DEFAULT_MAX_PIXELS).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_same_pixels(name, &image, &format!("{name}.image0.png"));
        assert_eq!(
            codec::decode_image(data, codec::DEFAULT_MAX_PIXELS).unwrap(),
            image
        );
    }
}

#[test]
fn image_decoders_refuse_images_over_the_pixel_budget() {
    let ktx = Glb::read("checker_quad.ktx2-etc1s.glb");
    let webp_glb = Glb::read("checker_quad.gt-webp.glb");
    let png_glb = Glb::read("checker_quad.glb");
    let budget = 256 * 256 - 1;
    for (what, data) in [
        ("KTX2", ktx.image(0)),
        ("WebP", webp_glb.image(0)),
        ("PNG", png_glb.image(0)),
    ] {
        match codec::decode_image(data, budget) {
            Err(CodecError::TooLarge(m)) => {
                assert!(m.contains("256×256") && m.contains(what), "{m}")
            }
            other => panic!("{what}: {other:?}"),
        }
        assert!(codec::decode_image(data, 256 * 256).is_ok(), "{what}");
    }
    // A KTX2 header claiming 65536² is refused from the header alone.
    let mut huge = ktx.image(0).to_vec();
    huge[20..24].copy_from_slice(&65536u32.to_le_bytes());
    huge[24..28].copy_from_slice(&65536u32.to_le_bytes());
    assert!(matches!(
        ktx2::decode(&huge, codec::DEFAULT_MAX_PIXELS),
        Err(CodecError::TooLarge(_))
    ));
    // A Zstandard level claiming to inflate past its blocks is refused before inflating.
    let uastc = Glb::read("checker_quad.ktx2-uastc.glb");
    let mut inflated = uastc.image(0).to_vec();
    inflated[96..104].copy_from_slice(&(1u64 << 40).to_le_bytes());
    assert!(
        matches!(ktx2::decode(&inflated, u64::MAX), Err(CodecError::Invalid(m)) if m.contains("inflates"))
    );
    let mut cube = ktx.image(0).to_vec();
    cube[36..40].copy_from_slice(&6u32.to_le_bytes());
    assert!(matches!(
        ktx2::decode(&cube, u64::MAX),
        Err(CodecError::Unsupported(_))
    ));
    assert!(matches!(
        codec::decode_image(b"GIF89a......", 100),
        Err(CodecError::Unsupported(_))
    ));
}

#[test]
fn hostile_textures_are_errors_never_panics() {
    for (name, cases) in [
        ("checker_quad.ktx2-etc1s.glb", 800),
        ("checker_quad.ktx2-uastc.glb", 400),
        ("checker_quad.gt-webp.glb", 600),
        ("checker_quad.gt-webp-lossless.glb", 600),
    ] {
        let glb = Glb::read(name);
        let (ok, err) = mutations(glb.image(0), cases, 0x7E57, |m| {
            codec::decode_image(m, 1 << 20)
        });
        assert!(err > cases / 4, "{name}: {ok} decoded, only {err} refused");
    }
}
