//! Which glTF extensions rigpose honours, and how textures name images through extensions.
//!
//! A file may list an extension in `extensionsRequired` only if a reader cannot load it
//! correctly without it. rigpose loads a file that requires an extension when its effect is
//! either implemented or harmless to posing and previews: quantized attributes are read by the
//! accessor decoder, meshopt-compressed buffer views are decoded when read (`resources`), Draco
//! primitives when their mesh is (`import::draco`),
//! material and lighting extensions change only shading the preview does not do, and
//! texture-format extensions fall back to the texture's `source` or to no texture, with a
//! warning. Anything else required is refused by name.

use super::document::Extensions;

/// Extensions that may be required and still load.
const SUPPORTED: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_draco_mesh_compression",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
    "MSFT_texture_dds",
    "KHR_lights_punctual",
    "EXT_lights_image_based",
    "KHR_animation_pointer",
    "KHR_xmp_json_ld",
    "KHR_node_visibility",
];

/// Whether a file that requires `name` can be loaded.
pub(crate) fn is_supported(name: &str) -> bool {
    SUPPORTED.contains(&name) || name.starts_with("KHR_materials_")
}

/// Texture extensions that name an image in a format other than PNG or JPEG, in the order a
/// reader that supports them should prefer them.
pub(crate) const TEXTURE_IMAGE_EXTENSIONS: &[&str] = &[
    "EXT_texture_webp",
    "KHR_texture_basisu",
    "EXT_texture_avif",
    "MSFT_texture_dds",
];

/// The images a texture's extensions name: `(extension, image index)` in preference order.
/// Entries whose `source` is not a non-negative integer are skipped.
pub(crate) fn texture_images(extensions: &Extensions) -> Vec<(&'static str, Option<usize>)> {
    TEXTURE_IMAGE_EXTENSIONS
        .iter()
        .filter_map(|&name| {
            let ext = extensions.get(name)?;
            let source = ext
                .get("source")
                .and_then(|s| s.as_f64())
                .filter(|s| *s >= 0.0 && s.fract() == 0.0 && *s < 4294967296.0)
                .map(|s| s as usize);
            Some((name, source))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn materials_textures_and_compression_load_unknown_extensions_do_not() {
        for name in [
            "KHR_mesh_quantization",
            "EXT_meshopt_compression",
            "KHR_meshopt_compression",
            "KHR_draco_mesh_compression",
            "KHR_materials_unlit",
            "KHR_materials_emissive_strength",
            "EXT_texture_webp",
            "KHR_texture_basisu",
        ] {
            assert!(is_supported(name), "{name}");
        }
        for name in ["EXT_mesh_gpu_instancing", "VENDOR_unknown"] {
            assert!(!is_supported(name), "{name}");
        }
    }
}
