//! Materials, textures and images, as far as a preview needs them.
//!
//! Images are never decoded here (the renderer decodes what it draws) and no image ever fails a
//! load: `pose` needs no image at all. An image file is only located (inside the model's folder
//! unless external resources are allowed), never opened; an embedded one is copied out of its
//! buffer view or data URI, unless the file is loaded without geometry (then nothing of it is
//! read: [`ImageSource::Skipped`]); one whose bytes cannot be had (a URI outside the folder
//! without `allow_external`, a remote URI, a malformed data URI, an unreadable buffer) is kept
//! as [`ImageSource::Unavailable`] with the reason, warned once. A texture whose image comes
//! from an extension uses that image when rigpose can decode its format, else the texture's
//! `source`, else the material is drawn without it, with a warning.

use glam::{Vec2, Vec4};

use super::importer::Importer;
use crate::gltf_io::document;
use crate::gltf_io::extensions::texture_images;
use crate::gltf_io::uri::{Resolver, Target};
use crate::model::mesh::{
    AlphaMode, ExtensionImage, ImageData, ImageSource, Material, TexelFilter, TextureRef,
    UvTransform, Wrap,
};

/// Image formats the renderer can decode from a texture extension ([`crate::codec`]).
fn decodable(extension: &str) -> bool {
    matches!(extension, "EXT_texture_webp" | "KHR_texture_basisu")
}

impl Importer<'_> {
    pub(super) fn materials(&mut self) -> Vec<Material> {
        let root = self.data.root;
        let mut materials = Vec::with_capacity(root.materials.len());
        for (i, m) in root.materials.iter().enumerate() {
            let pbr = m.pbr_metallic_roughness.as_ref();
            let base_color_texture =
                pbr.and_then(|p| p.base_color_texture.as_ref())
                    .and_then(|info| {
                        let path = format!("materials[{i}].pbrMetallicRoughness.baseColorTexture");
                        self.texture(&path, info)
                    });
            materials.push(Material {
                name: m.name.clone().unwrap_or_default(),
                base_color: Vec4::from(pbr.and_then(|p| p.base_color_factor).unwrap_or([1.0; 4])),
                base_color_texture,
                alpha_mode: match m.alpha_mode.as_deref() {
                    Some("MASK") => AlphaMode::Mask(m.alpha_cutoff.unwrap_or(0.5)),
                    Some("BLEND") => AlphaMode::Blend,
                    _ => AlphaMode::Opaque,
                },
                double_sided: m.double_sided,
            });
        }
        materials
    }

    /// The texture a material's texture info (at `info_path`) points at, or `None` (with a
    /// warning) when it has no image rigpose can use.
    fn texture(&mut self, info_path: &str, info: &document::TextureInfo) -> Option<TextureRef> {
        let root = self.data.root;
        let path = format!("textures[{}]", info.index);
        let texture = &root.textures[info.index];
        let mut extension_image = None;
        for (extension, source) in texture_images(&texture.extensions) {
            match source.filter(|&s| s < root.images.len()) {
                // The first image rigpose decodes, else the first named.
                Some(image)
                    if extension_image.as_ref().is_none_or(|e: &ExtensionImage| {
                        !decodable(&e.extension) && decodable(extension)
                    }) =>
                {
                    extension_image = Some(ExtensionImage {
                        extension: extension.to_string(),
                        image,
                    })
                }
                Some(_) => {}
                None => self.warn(
                    &format!("{path}.extensions.{extension}.source"),
                    "missing or out of range; ignored",
                ),
            }
        }
        let mut fallback = None;
        let image = match (&extension_image, texture.source) {
            (Some(e), source) if decodable(&e.extension) => {
                fallback = source.filter(|&s| s != e.image);
                e.image
            }
            (_, Some(source)) => source,
            (Some(e), None) => {
                self.warn(
                    &path,
                    format!(
                        "its image (images[{}]) comes from {}, which rigpose cannot decode yet, and it has no fallback source; drawn without it",
                        e.image, e.extension
                    ),
                );
                return None;
            }
            (None, None) => {
                self.warn(
                    &path,
                    "the texture has no image rigpose can use; drawn without it",
                );
                return None;
            }
        };
        let sampler = texture.sampler.map(|s| &root.samplers[s]);
        let wrap = |w: Option<usize>| match w {
            Some(33071) => Wrap::ClampToEdge,
            Some(33648) => Wrap::MirroredRepeat,
            _ => Wrap::Repeat,
        };
        let (transform, tex_coord) = match info.extensions.get("KHR_texture_transform") {
            Some(t) => match texture_transform(t) {
                Ok(t) => t,
                Err(problem) => {
                    self.warn(
                        &format!("{info_path}.extensions.KHR_texture_transform"),
                        format!("{problem}; the texture is drawn untransformed"),
                    );
                    (None, None)
                }
            },
            None => (None, None),
        };
        let magnify = match sampler.and_then(|s| s.mag_filter) {
            Some(9728) => TexelFilter::Nearest,
            _ => TexelFilter::Linear,
        };
        let minify = match sampler.and_then(|s| s.min_filter) {
            Some(9728 | 9984 | 9986) => TexelFilter::Nearest,
            _ => TexelFilter::Linear,
        };
        Some(TextureRef {
            image,
            fallback,
            magnify,
            minify,
            tex_coord: u32::try_from(tex_coord.unwrap_or(info.tex_coord)).unwrap_or(u32::MAX),
            transform,
            wrap_s: wrap(sampler.and_then(|s| s.wrap_s)),
            wrap_t: wrap(sampler.and_then(|s| s.wrap_t)),
            extension_image,
        })
    }

    /// The images: files located, never opened; embedded bytes copied out (a data URI decoded)
    /// only with `read_embedded` (false for a file loaded without geometry, for posing).
    pub(super) fn images(&mut self, read_embedded: bool) -> Vec<ImageData> {
        let root = self.data.root;
        let mut images = Vec::with_capacity(root.images.len());
        for (i, image) in root.images.iter().enumerate() {
            let path = format!("images[{i}]");
            let source = match (&image.uri, image.buffer_view) {
                (Some(uri), _) if uri.starts_with("data:") && !read_embedded => {
                    ImageSource::Skipped
                }
                (Some(uri), _) => {
                    let resolver = Resolver {
                        model: self.data.file,
                        allow_external: self.data.allow_external,
                    };
                    // Nothing needs an image to pose, so an image that cannot be had (outside
                    // the folder, remote, a malformed data URI) only costs the image; buffers,
                    // which geometry and skins need, stay errors.
                    match resolver.resolve(&format!("{path}.uri"), uri) {
                        Ok(Target::Data(bytes)) => ImageSource::Embedded(bytes),
                        Ok(Target::File(file)) => ImageSource::File(file),
                        Err(e) => self.unavailable(&e.in_file()),
                    }
                }
                (None, Some(_)) if !read_embedded => ImageSource::Skipped,
                (None, Some(view)) => match self.data.view(view) {
                    Ok(bytes) => ImageSource::Embedded(bytes.to_vec()),
                    Err(e) => self.unavailable(&format!("{path}: {}", e.in_file())),
                },
                (None, None) => {
                    self.unavailable(&format!("{path}: the image has neither uri nor bufferView"))
                }
            };
            images.push(ImageData {
                mime_type: image.mime_type.clone(),
                source,
            });
        }
        images
    }

    /// An image whose bytes cannot be had: warned once here, with `reason` (which starts with
    /// the JSON path), and kept as [`ImageSource::Unavailable`] so a renderer draws around it.
    fn unavailable(&mut self, reason: &str) -> ImageSource {
        self.warnings.push(format!(
            "{}: {reason}; textures using it are drawn without it",
            self.data.file.display()
        ));
        ImageSource::Unavailable(reason.to_string())
    }
}

/// A `KHR_texture_transform` object: the transform (`None` when it is the identity) and the
/// `texCoord` override, or what is wrong with it.
fn texture_transform(
    t: &serde_json::Value,
) -> Result<(Option<UvTransform>, Option<usize>), String> {
    let t = t.as_object().ok_or("not an object")?;
    let number = |v: &serde_json::Value, what: &str| {
        v.as_f64()
            .map(|x| x as f32)
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{what} is not a finite number"))
    };
    let pair = |key: &str, default: Vec2| match t.get(key) {
        None => Ok(default),
        Some(v) => match v.as_array().map(Vec::as_slice) {
            Some([x, y]) => Ok(Vec2::new(number(x, key)?, number(y, key)?)),
            _ => Err(format!("{key} is not an array of two numbers")),
        },
    };
    let transform = UvTransform {
        offset: pair("offset", Vec2::ZERO)?,
        rotation: t
            .get("rotation")
            .map_or(Ok(0.0), |r| number(r, "rotation"))?,
        scale: pair("scale", Vec2::ONE)?,
    };
    let tex_coord = match t.get("texCoord") {
        None => None,
        Some(v) => Some(
            v.as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or("texCoord is not a non-negative integer")?,
        ),
    };
    let identity =
        transform.offset == Vec2::ZERO && transform.rotation == 0.0 && transform.scale == Vec2::ONE;
    Ok(((!identity).then_some(transform), tex_coord))
}
