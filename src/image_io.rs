//! PNG in and out for comparisons: straight (not premultiplied) RGBA8 buffers.

use std::path::Path;

/// Straight RGBA8 pixels with their size.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rgba {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 4` bytes, row-major.
    pub pixels: Vec<u8>,
}

impl Rgba {
    /// A borrowed view for [`crate::diff::diff`].
    pub fn view(&self) -> crate::diff::Image<'_> {
        crate::diff::Image {
            width: self.width,
            height: self.height,
            rgba: &self.pixels,
        }
    }

    /// The pixels of a rendered (premultiplied) pixmap, demultiplied.
    pub fn from_pixmap(pixmap: &tiny_skia::Pixmap) -> Rgba {
        let pixels = pixmap
            .pixels()
            .iter()
            .flat_map(|p| {
                let c = p.demultiply();
                [c.red(), c.green(), c.blue(), c.alpha()]
            })
            .collect();
        Rgba {
            width: pixmap.width(),
            height: pixmap.height(),
            pixels,
        }
    }

    /// Decodes an image file (PNG, or anything the `image` crate reads).
    pub fn read(path: &Path) -> Result<Rgba, String> {
        let reader = image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let img = reader
            .decode()
            .map_err(|e| format!("{}: not a readable image: {e}", path.display()))?
            .into_rgba8();
        Ok(Rgba {
            width: img.width(),
            height: img.height(),
            pixels: img.into_raw(),
        })
    }

    /// Encodes as PNG.
    pub fn encode_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
        image::ImageEncoder::write_image(
            encoder,
            &self.pixels,
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
        )
        .expect("encoding a well-formed RGBA buffer to memory cannot fail");
        bytes
    }

    /// Encodes as PNG and writes atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        crate::atomic::write_atomically(path, &self.encode_png())
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))
    }
}
