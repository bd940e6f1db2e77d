//! Contact sheets: frames of the same size laid out in a grid, in reading order (left to right,
//! then top to bottom), so a whole clip can be reviewed, or compared with one golden, as one
//! image.

use super::io::Rgba;

/// The largest side of a contact sheet, in pixels.
pub const MAX_SHEET_SIDE: u32 = 16384;

/// The grid of a contact sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SheetLayout {
    /// Cells per row.
    pub columns: u32,
    /// Rows.
    pub rows: u32,
}

impl SheetLayout {
    /// The grid for `frames` frames: `columns` when given (at least 1, at most `frames`),
    /// else the smallest square that holds them (⌈√frames⌉ columns).
    pub fn for_frames(frames: usize, columns: Option<u32>) -> SheetLayout {
        let n = frames.max(1) as u32;
        let columns = match columns {
            Some(c) => c.clamp(1, n),
            None => (1..=n).find(|c| c * c >= n).unwrap_or(n),
        };
        SheetLayout {
            columns,
            rows: n.div_ceil(columns),
        }
    }
}

/// A sheet of `frames` (all of the first frame's size) in `layout`, empty cells filled with
/// `background`. `None` when there are no frames, the frames differ in size, or a side of the
/// sheet would be more than [`MAX_SHEET_SIDE`].
pub fn contact_sheet(frames: &[Rgba], layout: SheetLayout, background: [u8; 4]) -> Option<Rgba> {
    let first = frames.first()?;
    let (fw, fh) = (first.width, first.height);
    if frames
        .iter()
        .any(|f| (f.width, f.height) != (fw, fh) || f.pixels.len() != (fw * fh * 4) as usize)
    {
        return None;
    }
    let width = fw.checked_mul(layout.columns)?;
    let height = fh.checked_mul(layout.rows)?;
    if width > MAX_SHEET_SIDE || height > MAX_SHEET_SIDE {
        return None;
    }
    let mut sheet = Rgba::solid(width, height, background);
    let row_bytes = fw as usize * 4;
    for (k, frame) in frames.iter().enumerate() {
        let (cx, cy) = (k as u32 % layout.columns, k as u32 / layout.columns);
        if cy >= layout.rows {
            break;
        }
        for y in 0..fh {
            let src = y as usize * row_bytes;
            let dst = (((cy * fh + y) * width + cx * fw) * 4) as usize;
            sheet.pixels[dst..dst + row_bytes].copy_from_slice(&frame.pixels[src..src + row_bytes]);
        }
    }
    Some(sheet)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_fill_the_grid_in_reading_order() {
        assert_eq!(
            SheetLayout::for_frames(5, None),
            SheetLayout {
                columns: 3,
                rows: 2
            }
        );
        assert_eq!(
            SheetLayout::for_frames(4, None),
            SheetLayout {
                columns: 2,
                rows: 2
            }
        );
        assert_eq!(
            SheetLayout::for_frames(3, Some(10)),
            SheetLayout {
                columns: 3,
                rows: 1
            }
        );
        let frames: Vec<Rgba> = (0..5)
            .map(|k| Rgba::solid(4, 3, [k * 40, 0, 0, 255]))
            .collect();
        let layout = SheetLayout::for_frames(frames.len(), None);
        let sheet = contact_sheet(&frames, layout, [9, 9, 9, 255]).unwrap();
        assert_eq!((sheet.width, sheet.height), (12, 6));
        let at = |x: u32, y: u32| &sheet.pixels[((y * 12 + x) * 4) as usize..][..4];
        // Frame k sits in column k % 3, row k / 3; its every pixel is there.
        for k in 0..5u32 {
            for y in 0..3 {
                for x in 0..4 {
                    assert_eq!(at((k % 3) * 4 + x, (k / 3) * 3 + y)[0], k as u8 * 40);
                }
            }
        }
        assert_eq!(at(11, 5), [9, 9, 9, 255], "the empty sixth cell");
        assert!(contact_sheet(&[], layout, [0; 4]).is_none());
        let mixed = [Rgba::solid(4, 3, [0; 4]), Rgba::solid(3, 3, [0; 4])];
        assert!(contact_sheet(&mixed, layout, [0; 4]).is_none());
    }
}
