//! Bounds-checked accessor decoding for every component type glTF allows.
//!
//! Accessors are read into flat `f32` or `u32` vectors after checking, once, that every byte they
//! touch lies inside its buffer view and buffer, and before anything is allocated: a declared
//! count is believed only once the bytes that hold it are known to exist. An accessor without a
//! `bufferView` reads as zeros (within a budget, since its size costs the file nothing), and
//! `sparse` substitutions apply on top. Normalised integers are dequantised with the
//! specification's formulas and non-finite floats are rejected, so nothing past this module
//! ever sees a malformed number or an out-of-range read.

use super::document;
use super::error::GltfError;
use super::resources::Data;

/// A glTF `componentType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DataType {
    I8,
    U8,
    I16,
    U16,
    U32,
    F32,
}

impl DataType {
    /// The type for a `componentType` code, if it is one glTF allows.
    pub fn from_code(code: usize) -> Option<DataType> {
        Some(match code {
            5120 => DataType::I8,
            5121 => DataType::U8,
            5122 => DataType::I16,
            5123 => DataType::U16,
            5125 => DataType::U32,
            5126 => DataType::F32,
            _ => return None,
        })
    }
}

/// A glTF accessor `type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dimensions {
    Scalar,
    Vec2,
    Vec3,
    Vec4,
    Mat2,
    Mat3,
    Mat4,
}

impl Dimensions {
    /// The dimensions for a `type` string, if it is one glTF allows.
    pub fn from_name(name: &str) -> Option<Dimensions> {
        Some(match name {
            "SCALAR" => Dimensions::Scalar,
            "VEC2" => Dimensions::Vec2,
            "VEC3" => Dimensions::Vec3,
            "VEC4" => Dimensions::Vec4,
            "MAT2" => Dimensions::Mat2,
            "MAT3" => Dimensions::Mat3,
            "MAT4" => Dimensions::Mat4,
            _ => return None,
        })
    }

    /// The name the file uses.
    pub fn name(self) -> &'static str {
        match self {
            Dimensions::Scalar => "SCALAR",
            Dimensions::Vec2 => "VEC2",
            Dimensions::Vec3 => "VEC3",
            Dimensions::Vec4 => "VEC4",
            Dimensions::Mat2 => "MAT2",
            Dimensions::Mat3 => "MAT3",
            Dimensions::Mat4 => "MAT4",
        }
    }
}

/// Number of components of an accessor type.
pub(crate) fn component_count(d: Dimensions) -> usize {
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
    let column_stride = if columns == 1 {
        rows * size
    } else {
        (rows * size).div_ceil(4) * 4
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

/// A checked window onto the bytes of one accessor (or one sparse part): `count` elements of
/// `elem` bytes, `stride` apart, all inside `bytes`.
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

/// Checks, against the sizes the document declares (nothing is read), that `count` elements of
/// `elem` bytes at `offset` in view `view_index` fit inside the view, and the view inside its
/// buffer; returns the stride.
fn declared_window(
    data: &Data,
    (accessor, part): (usize, &'static str),
    view_index: usize,
    offset: usize,
    count: usize,
    elem: usize,
    allow_stride: bool,
) -> Result<usize, GltfError> {
    // The JSON path is only formatted for an error: loading reads hundreds of accessors.
    let path = || format!("accessors[{accessor}]{part}");
    let view = data.root.buffer_views.get(view_index).ok_or_else(|| {
        GltfError::at(
            data.file,
            path(),
            format!("bufferView {view_index} does not exist"),
        )
    })?;
    let stride = match view.byte_stride {
        Some(s) if allow_stride => {
            if s < elem {
                return Err(GltfError::at(
                    data.file,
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
        offset
    } else {
        stride
            .checked_mul(count - 1)
            .and_then(|n| n.checked_add(elem))
            .and_then(|n| n.checked_add(offset))
            .unwrap_or(usize::MAX)
    };
    if needed > view.byte_length {
        return Err(GltfError::at(
            data.file,
            path(),
            format!(
                "out of range: {count} elements from byte offset {offset} need {needed} bytes but bufferView {view_index} has {}",
                view.byte_length
            ),
        ));
    }
    let end = view.byte_offset.saturating_add(view.byte_length);
    match data.root.buffers.get(view.buffer) {
        Some(buffer) if end > buffer.byte_length => Err(GltfError::at(
            data.file,
            format!("bufferViews[{view_index}]"),
            format!(
                "bytes {}..{end} lie outside buffer {} ({} bytes)",
                view.byte_offset, view.buffer, buffer.byte_length
            ),
        )),
        _ => Ok(stride),
    }
}

/// Checks that `count` elements of `elem` bytes at `offset` in view `view_index` fit, and
/// returns the window.
fn window<'b>(
    data: &Data<'b>,
    at: (usize, &'static str),
    view_index: usize,
    offset: usize,
    count: usize,
    elem: usize,
    allow_stride: bool,
) -> Result<Window<'b>, GltfError> {
    let stride = declared_window(data, at, view_index, offset, count, elem, allow_stride)?;
    let bytes = data.view(view_index)?;
    Ok(Window {
        bytes: &bytes[offset..],
        stride,
        count,
    })
}

/// An accessor looked up by index, with the layout of its elements.
struct Layout<'a> {
    accessor: &'a document::Accessor,
    t: DataType,
    /// Components per element.
    n: usize,
    /// Byte offset of each component inside an element.
    offsets: Vec<usize>,
    /// Bytes per element.
    elem: usize,
    count: usize,
}

/// The accessor's component type and dimensions (checked by validation, so never `None` for a
/// validated document).
pub(crate) fn kind_of(accessor: &document::Accessor) -> Option<(DataType, Dimensions)> {
    Some((
        DataType::from_code(accessor.component_type)?,
        Dimensions::from_name(&accessor.kind)?,
    ))
}

fn layout<'a>(data: &Data<'a>, index: usize) -> Result<Layout<'a>, GltfError> {
    let accessor = data.root.accessors.get(index).ok_or_else(|| {
        GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            "the accessor does not exist",
        )
    })?;
    let (t, d) = kind_of(accessor).ok_or_else(|| {
        GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            "invalid componentType or type",
        )
    })?;
    Ok(Layout {
        t,
        n: component_count(d),
        offsets: component_offsets(d, t),
        elem: element_size(d, t),
        count: accessor.count,
        accessor,
    })
}

/// The checked window of an accessor's own elements, or `None` without a `bufferView` (after
/// reserving the zeros it reads as). Called before the output is allocated.
fn main_window<'b>(
    data: &Data<'b>,
    index: usize,
    l: &Layout,
    out_bytes: usize,
) -> Result<Option<Window<'b>>, GltfError> {
    match l.accessor.buffer_view {
        Some(view) => window(
            data,
            (index, ""),
            view,
            l.accessor.byte_offset,
            l.count,
            l.elem,
            true,
        )
        .map(Some),
        None => {
            data.reserve_unbacked(index, out_bytes)?;
            Ok(None)
        }
    }
}

/// The sparse part's index type, after checking its count against the accessor's.
fn sparse_index_type(
    data: &Data,
    index: usize,
    sparse: &document::Sparse,
    count: usize,
) -> Result<DataType, GltfError> {
    let path = || format!("accessors[{index}].sparse");
    if sparse.count > count {
        return Err(GltfError::at(
            data.file,
            format!("{}.count", path()),
            format!(
                "{} sparse elements for an accessor of {count}",
                sparse.count
            ),
        ));
    }
    match DataType::from_code(sparse.indices.component_type) {
        Some(t @ (DataType::U8 | DataType::U16 | DataType::U32)) => Ok(t),
        _ => Err(GltfError::at(
            data.file,
            format!("{}.indices.componentType", path()),
            "sparse indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
        )),
    }
}

/// Where a part of an accessor lies: (accessor, part name), view, byte offset, count, element
/// size, and whether the view's stride applies.
type Part = ((usize, &'static str), usize, usize, usize, usize, bool);

/// The sparse part of an accessor, each of its indices and values opened by `open`.
fn sparse_parts<T>(
    data: &Data,
    index: usize,
    l: &Layout,
    open: impl Fn(Part) -> Result<T, GltfError>,
) -> Result<Option<(T, DataType, T)>, GltfError> {
    let Some(sparse) = &l.accessor.sparse else {
        return Ok(None);
    };
    let index_type = sparse_index_type(data, index, sparse, l.count)?;
    let (i, v) = (&sparse.indices, &sparse.values);
    let indices = open((
        (index, ".sparse.indices"),
        i.buffer_view,
        i.byte_offset,
        sparse.count,
        component_size(index_type),
        false,
    ))?;
    let values = open((
        (index, ".sparse.values"),
        v.buffer_view,
        v.byte_offset,
        sparse.count,
        l.elem,
        false,
    ))?;
    Ok(Some((indices, index_type, values)))
}

/// The sparse part of an accessor: checked windows of its indices and values.
fn sparse_windows<'b>(
    data: &Data<'b>,
    index: usize,
    l: &Layout,
) -> Result<Option<(Window<'b>, DataType, Window<'b>)>, GltfError> {
    sparse_parts(
        data,
        index,
        l,
        |(at, view, offset, count, elem, strided)| {
            window(data, at, view, offset, count, elem, strided)
        },
    )
}

/// Checks accessor `index` against the sizes the document declares, reading no data: its
/// elements (and sparse parts) lie inside their buffer views and those inside their buffers.
/// For files loaded without geometry, whose mesh accessors are otherwise never looked at.
pub(crate) fn check_declared(data: &Data, index: usize) -> Result<(), GltfError> {
    let l = layout(data, index)?;
    let declared = |(at, view, offset, count, elem, strided): Part| {
        declared_window(data, at, view, offset, count, elem, strided).map(|_| ())
    };
    if let Some(view) = l.accessor.buffer_view {
        declared((
            (index, ""),
            view,
            l.accessor.byte_offset,
            l.count,
            l.elem,
            true,
        ))?;
    }
    sparse_parts(data, index, &l, declared)?;
    Ok(())
}

/// Decodes the elements of `w` into `rows` (one row of `offsets.len()` floats per element)
/// with `decode`, which reads one component.
#[inline(always)]
fn decode_rows(w: &Window, offsets: &[usize], rows: &mut [f32], decode: impl Fn(&[u8]) -> f32) {
    let n = offsets.len();
    for (i, row) in rows.chunks_exact_mut(n).enumerate() {
        let e = w.element(i);
        for (dst, &o) in row.iter_mut().zip(offsets) {
            *dst = decode(&e[o..]);
        }
    }
}

/// Applies an accessor's sparse values to `out` (`n` values an element): checks each index of
/// `indices` (a window and its component type) against the element count, then `write(k,
/// row)` puts sparse value `k` into the row it names. `path` names the accessor in errors.
fn apply_sparse<T>(
    data: &Data,
    path: &str,
    (indices, index_type): (&Window, DataType),
    n: usize,
    out: &mut [T],
    mut write: impl FnMut(usize, &mut [T]),
) -> Result<(), GltfError> {
    let count = out.len() / n.max(1);
    for k in 0..indices.count {
        let target = decode_u32(indices.element(k), index_type).unwrap_or(u32::MAX) as usize;
        if target >= count {
            return Err(GltfError::at(
                data.file,
                format!("{path}.sparse.indices"),
                format!("sparse index {target} at position {k} is out of range (count {count})"),
            ));
        }
        write(k, &mut out[target * n..(target + 1) * n]);
    }
    Ok(())
}

/// Reads accessor `index` as `count × components` floats (row of components per element,
/// matrices column-major), dequantising normalised integers and applying sparse values.
pub(crate) fn read_f32(data: &Data, index: usize) -> Result<Vec<f32>, GltfError> {
    let path = || format!("accessors[{index}]");
    let l = layout(data, index)?;
    let (t, n, count, elem) = (l.t, l.n, l.count, l.elem);
    let len = count.saturating_mul(n);
    let main = main_window(data, index, &l, len.saturating_mul(4))?;
    let sparse = sparse_windows(data, index, &l)?;
    // Every byte this allocation stands for has been checked to exist (or was budgeted).
    let mut out = vec![0.0f32; len];
    let normalized = l.accessor.normalized;
    let offsets = &l.offsets;
    let decode_into = |w: &Window, dst: &mut [f32], i: usize| {
        let e = w.element(i);
        for (c, &o) in offsets.iter().enumerate() {
            dst[c] = decode_f32(&e[o..], t, normalized);
        }
    };
    if let Some(w) = main {
        if t == DataType::F32 && w.stride == elem {
            // Tightly packed floats (the usual layout): one straight, vectorisable copy.
            let bytes = &w.bytes[..count * elem];
            for (dst, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                *dst = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
        } else {
            // One loop per type, so the component type is not matched per component
            // (quantized attributes, KHR_mesh_quantization, are read this way).
            use DataType::*;
            let rows = &mut out[..w.count * n];
            match (t, normalized) {
                (U8, true) => decode_rows(&w, offsets, rows, |b| decode_f32(b, U8, true)),
                (U8, false) => decode_rows(&w, offsets, rows, |b| decode_f32(b, U8, false)),
                (I8, true) => decode_rows(&w, offsets, rows, |b| decode_f32(b, I8, true)),
                (I8, false) => decode_rows(&w, offsets, rows, |b| decode_f32(b, I8, false)),
                (U16, true) => decode_rows(&w, offsets, rows, |b| decode_f32(b, U16, true)),
                (U16, false) => decode_rows(&w, offsets, rows, |b| decode_f32(b, U16, false)),
                (I16, true) => decode_rows(&w, offsets, rows, |b| decode_f32(b, I16, true)),
                (I16, false) => decode_rows(&w, offsets, rows, |b| decode_f32(b, I16, false)),
                (t, normalized) => decode_rows(&w, offsets, rows, |b| decode_f32(b, t, normalized)),
            }
        }
    }
    if let Some((iw, index_type, vw)) = sparse {
        apply_sparse(data, &path(), (&iw, index_type), n, &mut out, |k, row| {
            decode_into(&vw, row, k)
        })?;
    }
    if let Some(bad) = out.iter().position(|v| !v.is_finite()) {
        return Err(GltfError::at(
            data.file,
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

/// Reads accessor `index`, of `N` components per element, as one array per element.
///
/// Tightly packed floats (the usual layout) decode straight from the bytes into the output, with
/// no zero-filled intermediate; every other layout goes through [`read_f32`].
pub(crate) fn read_arrays<const N: usize>(
    data: &Data,
    index: usize,
) -> Result<Vec<[f32; N]>, GltfError> {
    let l = layout(data, index)?;
    if l.n != N {
        return Err(GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            format!("expected {N} components per element, found {}", l.n),
        ));
    }
    if l.t == DataType::F32 && l.accessor.sparse.is_none() {
        if let Some(w) = main_window(data, index, &l, 0)?.filter(|w| w.stride == l.elem) {
            let bytes = &w.bytes[..l.count * l.elem];
            let out: Vec<[f32; N]> = bytes
                .chunks_exact(4 * N)
                .map(|e| std::array::from_fn(|c| f32_at(e, 4 * c)))
                .collect();
            if let Some(bad) = out.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
                return Err(GltfError::at(
                    data.file,
                    format!("accessors[{index}]"),
                    format!("element {bad} holds a non-finite value ({:?})", out[bad]),
                ));
            }
            return Ok(out);
        }
    }
    let flat = read_f32(data, index)?;
    Ok(flat
        .chunks_exact(N)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect())
}

/// The layout of accessor `index` for `packed`, tightly packed elements that a decoder wrote
/// in place of the accessor's own data (Draco): checked to hold exactly `count` of them.
fn packed_layout<'a>(
    data: &Data<'a>,
    index: usize,
    packed: &[u8],
) -> Result<Layout<'a>, GltfError> {
    let l = layout(data, index)?;
    let elem = l.n * component_size(l.t);
    if elem != l.elem || packed.len() != l.count.saturating_mul(elem) {
        return Err(GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            format!(
                "the decoded data holds {} bytes, not the {} elements of {} bytes the accessor declares",
                packed.len(),
                l.count,
                elem
            ),
        ));
    }
    Ok(l)
}

/// Reads `packed` (see [`packed_layout`]) as accessor `index`'s floats, dequantising
/// normalised integers and refusing non-finite values as [`read_f32`] does.
pub(crate) fn read_packed_f32(
    data: &Data,
    index: usize,
    packed: &[u8],
) -> Result<Vec<f32>, GltfError> {
    let l = packed_layout(data, index, packed)?;
    let size = component_size(l.t);
    let normalized = l.accessor.normalized;
    let out: Vec<f32> = packed
        .chunks_exact(size)
        .map(|c| decode_f32(c, l.t, normalized))
        .collect();
    if let Some(bad) = out.iter().position(|v| !v.is_finite()) {
        return Err(GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            format!(
                "element {} holds a non-finite value ({})",
                bad / l.n,
                out[bad]
            ),
        ));
    }
    Ok(out)
}

/// Reads `packed` (see [`packed_layout`]) as accessor `index`'s unsigned integers.
pub(crate) fn read_packed_u32(
    data: &Data,
    index: usize,
    packed: &[u8],
) -> Result<Vec<u32>, GltfError> {
    let l = packed_layout(data, index, packed)?;
    if !matches!(l.t, DataType::U8 | DataType::U16 | DataType::U32) || l.accessor.normalized {
        return Err(GltfError::at(
            data.file,
            format!("accessors[{index}].componentType"),
            "expected a non-normalized unsigned integer type",
        ));
    }
    let size = component_size(l.t);
    Ok(packed
        .chunks_exact(size)
        .map(|c| decode_u32(c, l.t).unwrap_or(0))
        .collect())
}

#[inline(always)]
fn f32_at(bytes: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// Reads an accessor of unsigned integers (indices, joint indices) as `u32`.
pub(crate) fn read_u32(data: &Data, index: usize) -> Result<Vec<u32>, GltfError> {
    let path = || format!("accessors[{index}]");
    let l = layout(data, index)?;
    let (t, n, count, elem) = (l.t, l.n, l.count, l.elem);
    if !matches!(t, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(GltfError::at(
            data.file,
            format!("{}.componentType", path()),
            format!("expected an unsigned integer type, found {t:?}"),
        ));
    }
    if l.accessor.normalized {
        return Err(GltfError::at(
            data.file,
            format!("{}.normalized", path()),
            "integer indices must not be normalized",
        ));
    }
    let len = count.saturating_mul(n);
    let main = main_window(data, index, &l, len.saturating_mul(4))?;
    let sparse = sparse_windows(data, index, &l)?;
    // Integer values decode exactly through f32 only up to 2^24; decode them directly instead.
    let mut out = vec![0u32; len];
    if let Some(w) = main {
        let size = component_size(t);
        if w.stride == elem && l.offsets.len() * size == elem {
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
                for (c, &o) in l.offsets.iter().enumerate() {
                    out[i * n + c] = decode_u32(&e[o..], t).unwrap_or(0);
                }
            }
        }
    }
    if let Some((iw, index_type, vw)) = sparse {
        apply_sparse(data, &path(), (&iw, index_type), n, &mut out, |k, row| {
            let e = vw.element(k);
            for (dst, &o) in row.iter_mut().zip(&l.offsets) {
                *dst = decode_u32(&e[o..], t).unwrap_or(0);
            }
        })?;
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
