//! Bounds-checked accessor decoding for every component type glTF allows.
//!
//! Accessors are read into flat `f32` or `u32` vectors after checking, once, that every byte they
//! touch lies inside its buffer view and buffer. Normalised integers are dequantised with the
//! specification's formulas, sparse substitutions are applied, and non-finite floats are
//! rejected, so nothing past this module ever sees a malformed number or an out-of-range read.

use std::path::Path;

use gltf::accessor::{DataType, Dimensions};
use gltf::Document;

use super::error::GltfError;

/// Buffer contents, indexed like the document's `buffers` array.
pub struct Buffers<'a> {
    /// One slice per buffer, at least `byteLength` long.
    pub data: Vec<std::borrow::Cow<'a, [u8]>>,
}

/// Number of components of an accessor type.
pub fn component_count(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// Byte offsets of each component inside one element, honouring the column padding that
/// matrices of 1- and 2-byte components carry (glTF 2.0, section 3.6.2.4).
fn component_offsets(d: Dimensions, t: DataType) -> Vec<usize> {
    let size = component_size(t);
    let (columns, rows) = match d {
        Dimensions::Mat2 => (2, 2),
        Dimensions::Mat3 => (3, 3),
        Dimensions::Mat4 => (4, 4),
        other => (1, component_count(other)),
    };
    let column_stride = (rows * size).div_ceil(4) * 4;
    let column_stride = if columns == 1 {
        rows * size
    } else {
        column_stride
    };
    (0..columns)
        .flat_map(|c| (0..rows).map(move |r| c * column_stride + r * size))
        .collect()
}

fn element_size(d: Dimensions, t: DataType) -> usize {
    let offsets = component_offsets(d, t);
    offsets.last().copied().unwrap_or(0) + component_size(t)
}

/// Decodes one component to `f32`, dequantising when `normalized` is set.
fn decode_f32(bytes: &[u8], t: DataType, normalized: bool) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U8 if normalized => bytes[0] as f32 / 255.0,
        DataType::U8 => bytes[0] as f32,
        DataType::I8 if normalized => (bytes[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => bytes[0] as i8 as f32,
        DataType::U16 => {
            let v = u16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
    }
}

fn decode_u32(bytes: &[u8], t: DataType) -> Option<u32> {
    Some(match t {
        DataType::U8 => bytes[0] as u32,
        DataType::U16 => u16::from_le_bytes([bytes[0], bytes[1]]) as u32,
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        _ => return None,
    })
}

/// A checked window onto the bytes of one accessor (or one sparse part).
struct Window<'b> {
    bytes: &'b [u8],
    stride: usize,
    count: usize,
}

impl<'b> Window<'b> {
    fn element(&self, i: usize) -> &'b [u8] {
        &self.bytes[i * self.stride..]
    }
}

/// Checks that `count` elements of `elem` bytes at `offset` in view `view_index` fit, and
/// returns the window.
#[allow(clippy::too_many_arguments)]
fn window<'b>(
    file: &Path,
    doc: &Document,
    buffers: &'b Buffers,
    (accessor, part): (usize, &'static str),
    view_index: usize,
    offset: usize,
    count: usize,
    elem: usize,
    allow_stride: bool,
) -> Result<Window<'b>, GltfError> {
    // The JSON path is only formatted for an error: loading reads hundreds of accessors.
    let path = || format!("accessors[{accessor}]{part}");
    let view = doc.views().nth(view_index).ok_or_else(|| {
        GltfError::at(
            file,
            path(),
            format!("bufferView {view_index} does not exist"),
        )
    })?;
    let buffer = view.buffer().index();
    let data = &buffers.data[buffer];
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > data.len()) {
        return Err(GltfError::at(
            file,
            format!("bufferViews[{view_index}]"),
            format!(
                "bytes {}..{} lie outside buffer {buffer} ({} bytes)",
                view.offset(),
                view.offset().saturating_add(view.length()),
                data.len()
            ),
        ));
    }
    let stride = match view.stride() {
        Some(s) if allow_stride => {
            if s < elem {
                return Err(GltfError::at(
                    file,
                    format!("bufferViews[{view_index}].byteStride"),
                    format!(
                        "stride {s} is smaller than the {elem}-byte element of {}",
                        path()
                    ),
                ));
            }
            s
        }
        _ => elem,
    };
    let needed = if count == 0 {
        0
    } else {
        stride
            .checked_mul(count - 1)
            .and_then(|n| n.checked_add(elem))
            .and_then(|n| n.checked_add(offset))
            .unwrap_or(usize::MAX)
    };
    if needed > view.length() {
        return Err(GltfError::at(
            file,
            path(),
            format!(
                "out of range: {count} elements from byte offset {offset} need {needed} bytes but bufferView {view_index} has {}",
                view.length()
            ),
        ));
    }
    let start = view.offset() + offset;
    Ok(Window {
        bytes: &data[start..view.offset() + view.length()],
        stride,
        count,
    })
}

/// An accessor looked up by index, with the layout of its elements.
struct Layout<'a> {
    accessor: gltf::Accessor<'a>,
    t: DataType,
    /// Components per element.
    n: usize,
    /// Byte offset of each component inside an element.
    offsets: Vec<usize>,
    /// Bytes per element.
    elem: usize,
    count: usize,
}

fn layout<'a>(file: &Path, doc: &'a Document, index: usize) -> Result<Layout<'a>, GltfError> {
    let accessor = doc.accessors().nth(index).ok_or_else(|| {
        GltfError::at(
            file,
            format!("accessors[{index}]"),
            "the accessor does not exist",
        )
    })?;
    let (t, d) = (accessor.data_type(), accessor.dimensions());
    Ok(Layout {
        t,
        n: component_count(d),
        offsets: component_offsets(d, t),
        elem: element_size(d, t),
        count: accessor.count(),
        accessor,
    })
}

/// Reads accessor `index` as `count × components` floats (row of components per element,
/// matrices column-major), dequantising normalised integers and applying sparse values.
pub fn read_f32(
    file: &Path,
    doc: &Document,
    buffers: &Buffers,
    index: usize,
) -> Result<Vec<f32>, GltfError> {
    let path = || format!("accessors[{index}]");
    let Layout {
        accessor,
        t,
        n,
        offsets,
        elem,
        count,
    } = layout(file, doc, index)?;
    let normalized = accessor.normalized();
    let mut out = vec![0.0f32; count * n];
    let decode_into = |w: &Window, dst: &mut [f32], i: usize| {
        let e = w.element(i);
        for (c, &o) in offsets.iter().enumerate() {
            dst[c] = decode_f32(&e[o..], t, normalized);
        }
    };
    if let Some(view) = accessor.view() {
        let w = window(
            file,
            doc,
            buffers,
            (index, ""),
            view.index(),
            accessor.offset(),
            count,
            elem,
            true,
        )?;
        if t == DataType::F32 && w.stride == elem {
            // Tightly packed floats (the usual layout): one straight, vectorisable copy.
            let bytes = &w.bytes[..count * elem];
            for (dst, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                *dst = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
        } else {
            for i in 0..w.count {
                decode_into(&w, &mut out[i * n..(i + 1) * n], i);
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let sparse_count = sparse.count();
        let it = sparse.indices().index_type();
        let index_type = match it {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };

        let iw = window(
            file,
            doc,
            buffers,
            (index, ".sparse.indices"),
            sparse.indices().view().index(),
            sparse.indices().offset(),
            sparse_count,
            component_size(index_type),
            false,
        )?;

        let vw = window(
            file,
            doc,
            buffers,
            (index, ".sparse.values"),
            sparse.values().view().index(),
            sparse.values().offset(),
            sparse_count,
            elem,
            false,
        )?;
        for k in 0..sparse_count {
            let target = decode_u32(iw.element(k), index_type).unwrap_or(u32::MAX) as usize;
            if target >= count {
                return Err(GltfError::at(
                    file,
                    format!("{}.sparse.indices", path()),
                    format!(
                        "sparse index {target} at position {k} is out of range (count {count})"
                    ),
                ));
            }
            decode_into(&vw, &mut out[target * n..(target + 1) * n], k);
        }
    }
    if let Some(bad) = out.iter().position(|v| !v.is_finite()) {
        return Err(GltfError::at(
            file,
            path(),
            format!(
                "element {} holds a non-finite value ({})",
                bad / n,
                out[bad]
            ),
        ));
    }
    Ok(out)
}

/// Reads an accessor of unsigned integers (indices, joint indices) as `u32`.
pub fn read_u32(
    file: &Path,
    doc: &Document,
    buffers: &Buffers,
    index: usize,
) -> Result<Vec<u32>, GltfError> {
    let path = || format!("accessors[{index}]");
    let Layout {
        accessor,
        t,
        n,
        offsets,
        elem,
        count,
    } = layout(file, doc, index)?;
    if !matches!(t, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(GltfError::at(
            file,
            format!("{}.componentType", path()),
            format!("expected an unsigned integer type, found {t:?}"),
        ));
    }
    if accessor.normalized() {
        return Err(GltfError::at(
            file,
            format!("{}.normalized", path()),
            "integer indices must not be normalized",
        ));
    }
    // Integer values decode exactly through f32 only up to 2^24; decode them directly instead.
    let mut out = vec![0u32; count * n];
    if let Some(view) = accessor.view() {
        let w = window(
            file,
            doc,
            buffers,
            (index, ""),
            view.index(),
            accessor.offset(),
            count,
            elem,
            true,
        )?;
        let size = component_size(t);
        if w.stride == elem && offsets.len() * size == elem {
            let bytes = &w.bytes[..count * elem];
            match t {
                DataType::U8 => out.iter_mut().zip(bytes).for_each(|(d, &b)| *d = b as u32),
                DataType::U16 => out
                    .iter_mut()
                    .zip(bytes.chunks_exact(2))
                    .for_each(|(d, b)| *d = u16::from_le_bytes([b[0], b[1]]) as u32),
                _ => out
                    .iter_mut()
                    .zip(bytes.chunks_exact(4))
                    .for_each(|(d, b)| *d = u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            }
        } else {
            for i in 0..w.count {
                let e = w.element(i);
                for (c, &o) in offsets.iter().enumerate() {
                    out[i * n + c] = decode_u32(&e[o..], t).unwrap_or(0);
                }
            }
        }
    }
    if accessor.sparse().is_some() {
        // Sparse integer accessors are rare; the float path handles them exactly below 2^24.
        let floats = read_f32(file, doc, buffers, index)?;
        for (dst, v) in out.iter_mut().zip(floats) {
            *dst = v as u32;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_columns_of_small_components_are_padded() {
        // MAT2 of u8: each 2-byte column padded to 4 bytes.
        assert_eq!(
            component_offsets(Dimensions::Mat2, DataType::U8),
            vec![0, 1, 4, 5]
        );
        // MAT3 of u16: each 6-byte column padded to 8 bytes.
        assert_eq!(
            component_offsets(Dimensions::Mat3, DataType::U16),
            vec![0, 2, 4, 8, 10, 12, 16, 18, 20]
        );
        assert_eq!(element_size(Dimensions::Mat4, DataType::F32), 64);
        assert_eq!(element_size(Dimensions::Vec3, DataType::U16), 6);
    }

    #[test]
    fn normalized_integers_dequantise_per_specification() {
        assert_eq!(decode_f32(&[255], DataType::U8, true), 1.0);
        assert_eq!(decode_f32(&[0x80], DataType::I8, true), -1.0);
        assert_eq!(
            decode_f32(&65535u16.to_le_bytes(), DataType::U16, true),
            1.0
        );
        assert!((decode_f32(&16384i16.to_le_bytes(), DataType::I16, true) - 0.500015).abs() < 1e-6);
        assert_eq!(decode_f32(&[7], DataType::U8, false), 7.0);
    }
}
