//! PNG in and out for comparisons: straight (not premultiplied) RGBA8 buffers.

use std::path::{Path, PathBuf};

use super::diff::ImageView;

/// An image that cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file cannot be opened or read.
    #[error("{}: cannot read", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The bytes are not an image the decoder reads.
    #[error("{}: not a readable image", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: ::image::ImageError,
    },
    /// The file cannot be written.
    #[error("{}: cannot write", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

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
    /// A `width × height` image filled with `color`.
    pub fn solid(width: u32, height: u32, color: [u8; 4]) -> Rgba {
        Rgba {
            width,
            height,
            pixels: color
                .iter()
                .copied()
                .cycle()
                .take(width as usize * height as usize * 4)
                .collect(),
        }
    }

    /// A borrowed view for [`super::diff::diff`].
    pub fn view(&self) -> ImageView<'_> {
        ImageView {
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
    pub fn read(path: &Path) -> Result<Rgba, ImageError> {
        let reader = ::image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|source| ImageError::Read {
                path: path.to_path_buf(),
                source,
            })?;
        let img = reader
            .decode()
            .map_err(|source| ImageError::Decode {
                path: path.to_path_buf(),
                source,
            })?
            .into_rgba8();
        Ok(Rgba {
            width: img.width(),
            height: img.height(),
            pixels: img.into_raw(),
        })
    }

    /// The width and height of an image file, from its header (nothing is decoded).
    pub fn dimensions(path: &Path) -> Result<(u32, u32), ImageError> {
        ::image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map_err(|source| ImageError::Read {
                path: path.to_path_buf(),
                source,
            })?
            .into_dimensions()
            .map_err(|source| ImageError::Decode {
                path: path.to_path_buf(),
                source,
            })
    }

    /// Encodes as PNG.
    pub fn encode_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let encoder = ::image::codecs::png::PngEncoder::new(&mut bytes);
        ::image::ImageEncoder::write_image(
            encoder,
            &self.pixels,
            self.width,
            self.height,
            ::image::ExtendedColorType::Rgba8,
        )
        .expect("encoding a well-formed RGBA buffer to memory cannot fail");
        bytes
    }

    /// Encodes as PNG and writes atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), ImageError> {
        self.write_png_with_text(path, None)
    }

    /// Encodes as PNG with a `tEXt` chunk `(keyword, text)` when given (after `IHDR`; a
    /// keyword that is not 1 to 79 printable characters, or text that is not ASCII without
    /// NUL, is left out), and writes atomically.
    pub fn write_png_with_text(
        &self,
        path: &Path,
        text: Option<(&str, &str)>,
    ) -> Result<(), ImageError> {
        let plain = self.encode_png();
        let bytes = text
            .and_then(|(keyword, text)| super::png_text::insert_text(&plain, keyword, text))
            .unwrap_or(plain);
        crate::atomic::write_atomically(path, &bytes).map_err(|source| ImageError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The text of the `tEXt` chunk `keyword` of the PNG at `path`, `None` when it has none
    /// (or is not a PNG).
    pub fn read_text(path: &Path, keyword: &str) -> Result<Option<String>, ImageError> {
        let bytes = std::fs::read(path).map_err(|source| ImageError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(super::png_text::read_text(&bytes, keyword))
    }
}
