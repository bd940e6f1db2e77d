//! Pixels a comparison leaves out: rectangles (`ignore = [[x, y, w, h]]` in a manifest) or the
//! transparent pixels of a mask image (`mask = "masks/x.png"`, alpha 0 = ignored).
//!
//! Ignored pixels are not compared, not counted as differences and not part of the percentage;
//! the diff image draws them hatched and [`super::diff::DiffStats::ignored_pixels`] counts them.

/// A rectangle of pixels: `x`, `y` of its top-left pixel, then its width and height.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels (≥ 1).
    pub width: u32,
    /// Height in pixels (≥ 1).
    pub height: u32,
}

/// A mask that does not fit its image.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MaskError {
    /// A rectangle with no area, or that does not lie inside the image.
    #[error("[{x}, {y}, {width}, {height}] must have a positive width and height and lie inside the {image_width}x{image_height} image", x = rect.x, y = rect.y, width = rect.width, height = rect.height)]
    Rect {
        /// The rectangle.
        rect: Rect,
        /// The image's width.
        image_width: u32,
        /// The image's height.
        image_height: u32,
    },
    /// A mask image of another size than the images it masks.
    #[error("the mask is {mask_width}x{mask_height}, the images are {image_width}x{image_height}")]
    Size {
        /// The mask's width.
        mask_width: u32,
        /// The mask's height.
        mask_height: u32,
        /// The images' width.
        image_width: u32,
        /// The images' height.
        image_height: u32,
    },
}

/// Which pixels of a `width × height` image a comparison ignores.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    width: u32,
    height: u32,
    ignored: Vec<bool>,
}

impl Rect {
    /// Checks that the rectangle has an area and lies inside a `width × height` image.
    pub fn check_inside(&self, width: u32, height: u32) -> Result<(), MaskError> {
        let fits = |start: u32, len: u32, size: u32| {
            len > 0 && start.checked_add(len).is_some_and(|end| end <= size)
        };
        if fits(self.x, self.width, width) && fits(self.y, self.height, height) {
            Ok(())
        } else {
            Err(MaskError::Rect {
                rect: *self,
                image_width: width,
                image_height: height,
            })
        }
    }
}

impl Mask {
    /// A mask that ignores nothing.
    pub fn none(width: u32, height: u32) -> Mask {
        Mask {
            width,
            height,
            ignored: vec![false; width as usize * height as usize],
        }
    }

    /// Ignores the pixels of `rect`, which must lie inside the image.
    pub fn ignore(&mut self, rect: Rect) -> Result<(), MaskError> {
        rect.check_inside(self.width, self.height)?;
        for y in rect.y..rect.y + rect.height {
            let row = (y * self.width) as usize;
            self.ignored[row + rect.x as usize..row + (rect.x + rect.width) as usize].fill(true);
        }
        Ok(())
    }

    /// Ignores the pixels that are fully transparent (alpha 0) in a `width × height` RGBA8
    /// image, which must have the mask's size.
    pub fn ignore_transparent(
        &mut self,
        width: u32,
        height: u32,
        rgba: &[u8],
    ) -> Result<(), MaskError> {
        if (width, height) != (self.width, self.height) || rgba.len() != self.ignored.len() * 4 {
            return Err(MaskError::Size {
                mask_width: width,
                mask_height: height,
                image_width: self.width,
                image_height: self.height,
            });
        }
        for (flag, pixel) in self.ignored.iter_mut().zip(rgba.chunks_exact(4)) {
            *flag |= pixel[3] == 0;
        }
        Ok(())
    }

    /// The mask repeated over a grid of `columns × rows` cells (a contact sheet of frames).
    pub fn tiled(&self, columns: u32, rows: u32) -> Mask {
        let (w, h) = (self.width * columns, self.height * rows);
        let mut out = Mask::none(w, h);
        for y in 0..h {
            for x in 0..w {
                out.ignored[(y * w + x) as usize] =
                    self.is_ignored(x % self.width, y % self.height);
            }
        }
        out
    }

    /// Width of the masked images.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height of the masked images.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether pixel (x, y) is ignored.
    #[inline]
    pub fn is_ignored(&self, x: u32, y: u32) -> bool {
        self.ignored[(y * self.width + x) as usize]
    }

    /// How many pixels are ignored.
    pub fn count(&self) -> u64 {
        self.ignored.iter().filter(|&&i| i).count() as u64
    }

    /// The flags of row `y`.
    pub(crate) fn row(&self, y: u32) -> &[bool] {
        let w = self.width as usize;
        &self.ignored[y as usize * w..(y as usize + 1) * w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_must_have_an_area_and_lie_inside() {
        let r = |x, y, width, height| Rect {
            x,
            y,
            width,
            height,
        };
        assert!(r(0, 0, 10, 8).check_inside(10, 8).is_ok());
        for bad in [
            r(0, 0, 0, 1),
            r(0, 0, 1, 0),
            r(9, 0, 2, 1),
            r(0, 7, 1, 2),
            r(u32::MAX, 0, 2, 1),
        ] {
            assert!(bad.check_inside(10, 8).is_err(), "{bad:?}");
        }
        let mut m = Mask::none(10, 8);
        m.ignore(r(2, 3, 4, 2)).unwrap();
        assert_eq!(m.count(), 8);
        assert!(m.is_ignored(2, 3) && m.is_ignored(5, 4));
        assert!(!m.is_ignored(1, 3) && !m.is_ignored(6, 4) && !m.is_ignored(2, 5));
        let t = m.tiled(2, 3);
        assert_eq!((t.width(), t.height(), t.count()), (20, 24, 48));
        assert!(t.is_ignored(12, 19));
    }

    #[test]
    fn transparent_pixels_are_ignored_and_sizes_must_match() {
        let mut image = vec![255u8; 24];
        image[4 * 4 + 3] = 0; // (1, 1)
        image[3] = 1; // (0, 0): almost transparent is not ignored
        let mut m = Mask::none(3, 2);
        m.ignore_transparent(3, 2, &image).unwrap();
        assert_eq!(m.count(), 1);
        assert!(m.is_ignored(1, 1));
        assert!(Mask::none(2, 2).ignore_transparent(3, 2, &image).is_err());
    }
}
