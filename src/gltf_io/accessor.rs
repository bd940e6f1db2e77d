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

/// Decodes one component to `f32`, dequantising when `normalized` is set. Inlined so that a
/// call with a constant type compiles to that type's formula alone.
#[inline(always)]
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

/// About how many bytes of a window [`in_pieces`] decodes at a time.
const PIECE_BYTES: usize = 1 << 18;

thread_local! {
    /// The bytes of the piece [`in_pieces`] is decoding, when it reads them from the file: one
    /// buffer a thread, reused for every piece of every accessor.
    static PIECE: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Calls `f(first, piece)` on consecutive windows of `w`'s elements, `first` the index of the
/// piece's first element, each piece about [`PIECE_BYTES`] long. When the load reads pieces
/// from the file (see [`Container::read_pieces`](crate::gltf_io::container::Container::read_pieces),
/// a render's load), each piece's bytes are read into a small buffer and decoded from there,
/// and `w`'s own bytes (the map's) are never touched: a 1.19M-triangle character's 46 MB of
/// views never enter the process's memory beside the 49 MB decoded from them. A piece that
/// cannot be read (the file shrank after it was opened) is the load's error.
fn in_pieces(
    data: &Data,
    w: &Window<'_>,
    mut f: impl FnMut(usize, &Window<'_>),
) -> Result<(), GltfError> {
    let per = (PIECE_BYTES / w.stride.max(1)).max(1);
    PIECE.with_borrow_mut(|buf| {
        let mut first = 0;
        while first < w.count {
            let n = per.min(w.count - first);
            let from = first * w.stride;
            // The piece's elements: the last one may end before its stride does, where the
            // window ends.
            let span = &w.bytes[from..((first + n) * w.stride).min(w.bytes.len())];
            let bytes = match data.container.read_piece(span, buf) {
                None => span,
                Some(read) => read.map_err(|e| GltfError::io(data.file, "cannot read", e))?,
            };
            f(
                first,
                &Window {
                    bytes,
                    stride: w.stride,
                    count: n,
                },
            );
            first += n;
        }
        Ok(())
    })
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

/// The window of accessor `index`'s own elements in buffer view `view`.
fn view_window<'b>(
    data: &Data<'b>,
    index: usize,
    l: &Layout,
    view: usize,
) -> Result<Window<'b>, GltfError> {
    window(
        data,
        (index, ""),
        view,
        l.accessor.byte_offset,
        l.count,
        l.elem,
        true,
    )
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
        Some(view) => view_window(data, index, l, view).map(Some),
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

/// Decodes the elements of `w` into `rows` (one row of `offsets.len()` values per element)
/// with `decode`, which reads one component.
#[inline(always)]
fn decode_rows<T>(w: &Window, offsets: &[usize], rows: &mut [T], decode: impl Fn(&[u8]) -> T) {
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

/// Whether the components of an element lie back to back, `n` of them from its first byte:
/// every accessor type except the matrices whose columns carry padding (MAT2 of 1-byte, MAT3
/// of 1- and 2-byte components).
fn back_to_back(l: &Layout) -> bool {
    l.elem == l.n * component_size(l.t)
}

/// Reads accessor `index` as `count × components` floats (row of components per element,
/// matrices column-major), dequantising normalised integers and applying sparse values.
pub(crate) fn read_f32(data: &Data, index: usize) -> Result<Vec<f32>, GltfError> {
    let l = layout(data, index)?;
    if !back_to_back(&l) {
        return read_f32_generic(data, index, &l);
    }
    let out = match l.n {
        1 => read_elements::<1>(data, index, &l)?.into_flattened(),
        2 => read_elements::<2>(data, index, &l)?.into_flattened(),
        3 => read_elements::<3>(data, index, &l)?.into_flattened(),
        4 => read_elements::<4>(data, index, &l)?.into_flattened(),
        16 => read_elements::<16>(data, index, &l)?.into_flattened(),
        // MAT3 of floats: rare enough for the per-component loop.
        _ => return read_f32_generic(data, index, &l),
    };
    if l.t == DataType::F32 {
        check_finite(data, index, &out, l.n)?;
    }
    Ok(out)
}

/// Refuses the first non-finite value of `values` (`n` an element) of accessor `index`.
fn check_finite(data: &Data, index: usize, values: &[f32], n: usize) -> Result<(), GltfError> {
    // A value is not finite when its exponent bits are all set. Tested first a block at a time
    // with no early exit (a loop the compiler vectorises: this check was a sixth of loading a
    // 46 MB character), then, only when some value fails, again for the first of them.
    const EXPONENT: u32 = 0x7f80_0000;
    let all_finite = values.chunks(256).all(|block| {
        block.iter().fold(0u32, |bad, v| {
            bad | (v.to_bits() & EXPONENT == EXPONENT) as u32
        }) == 0
    });
    if all_finite {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(bad) => Err(GltfError::at(
            data.file,
            format!("accessors[{index}]"),
            format!(
                "element {} holds a non-finite value ({})",
                bad / n,
                values[bad]
            ),
        )),
    }
}

/// [`read_f32`] for any layout, one component at a time through its byte offset: the padded
/// matrices need it, and it is the reference the faster [`read_elements`] is tested against.
fn read_f32_generic(data: &Data, index: usize, l: &Layout) -> Result<Vec<f32>, GltfError> {
    let path = || format!("accessors[{index}]");
    let (t, n, count) = (l.t, l.n, l.count);
    let len = count.saturating_mul(n);
    let main = main_window(data, index, l, len.saturating_mul(4))?;
    let sparse = sparse_windows(data, index, l)?;
    // Every byte this allocation stands for has been checked to exist (or was budgeted).
    let mut out = vec![0.0f32; len];
    let normalized = l.accessor.normalized;
    let offsets = &l.offsets;
    if let Some(w) = main {
        // One loop per type, so the component type is not matched per component.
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
    if let Some((iw, index_type, vw)) = sparse {
        apply_sparse(data, &path(), (&iw, index_type), n, &mut out, |k, row| {
            sparse_row(&vw, offsets, t, normalized, k, row)
        })?;
    }
    // Integers dequantise to finite values; only floats can hold anything else.
    if t == DataType::F32 {
        check_finite(data, index, &out, n)?;
    }
    Ok(out)
}

/// Decodes element `k` of `w` (a sparse part's values) into `row`, one component per offset.
fn sparse_row(
    w: &Window,
    offsets: &[usize],
    t: DataType,
    normalized: bool,
    k: usize,
    row: &mut [f32],
) {
    let e = w.element(k);
    for (dst, &o) in row.iter_mut().zip(offsets) {
        *dst = decode_f32(&e[o..], t, normalized);
    }
}

/// Reads accessor `index` (laid out by `l`, `N` components back to back, see
/// [`back_to_back`]) as one array per element, sparse values applied; non-finite floats are
/// left to the caller to refuse, in the words it uses.
///
/// This is the fast path of every usual layout (floats and the quantized integers of
/// `KHR_mesh_quantization`, packed or strided): the component type is matched once per
/// accessor, not per component, and each element is decoded from one slice of `N`
/// components straight into the output, which is allocated once and never zero-filled.
fn read_elements<const N: usize>(
    data: &Data,
    index: usize,
    l: &Layout,
) -> Result<Vec<[f32; N]>, GltfError> {
    debug_assert!(l.n == N && back_to_back(l));
    let main = main_window(data, index, l, l.count.saturating_mul(4 * N))?;
    let sparse = sparse_windows(data, index, l)?;
    // Every byte these allocations stand for has been checked to exist (or was budgeted).
    let normalized = l.accessor.normalized;
    let mut out = match main {
        Some(w) => {
            let mut out = crate::huge_pages::vec_with_capacity(w.count);
            in_pieces(data, &w, |_, piece| {
                decode_elements_into::<N>(piece, l.t, normalized, &mut out)
            })?;
            out
        }
        None => vec![[0.0; N]; l.count],
    };
    if let Some((iw, index_type, vw)) = sparse {
        let path = format!("accessors[{index}]");
        let flat = out.as_flattened_mut();
        apply_sparse(data, &path, (&iw, index_type), N, flat, |k, row| {
            sparse_row(&vw, &l.offsets, l.t, normalized, k, row)
        })?;
    }
    Ok(out)
}

/// [`decode_elements_into`] a new list.
#[cfg(test)]
fn decode_elements<const N: usize>(w: &Window, t: DataType, normalized: bool) -> Vec<[f32; N]> {
    let mut out = Vec::with_capacity(w.count);
    decode_elements_into::<N>(w, t, normalized, &mut out);
    out
}

/// Decodes the `w.count` elements of `w`, each `N` components of type `t` back to back, onto
/// the end of `out`, with one loop specialised for the type and normalisation.
fn decode_elements_into<const N: usize>(
    w: &Window,
    t: DataType,
    normalized: bool,
    out: &mut Vec<[f32; N]>,
) {
    use DataType::*;
    match (t, normalized) {
        (F32, _) => decode_packed::<N, 4>(w, |b| decode_f32(&b, F32, false), out),
        (U8, true) => decode_packed::<N, 1>(w, |b| decode_f32(&b, U8, true), out),
        (U8, false) => decode_packed::<N, 1>(w, |b| decode_f32(&b, U8, false), out),
        (I8, true) => decode_packed::<N, 1>(w, |b| decode_f32(&b, I8, true), out),
        (I8, false) => decode_packed::<N, 1>(w, |b| decode_f32(&b, I8, false), out),
        (U16, true) => decode_packed::<N, 2>(w, |b| decode_f32(&b, U16, true), out),
        (U16, false) => decode_packed::<N, 2>(w, |b| decode_f32(&b, U16, false), out),
        (I16, true) => decode_packed::<N, 2>(w, |b| decode_f32(&b, I16, true), out),
        (I16, false) => decode_packed::<N, 2>(w, |b| decode_f32(&b, I16, false), out),
        (U32, _) => decode_packed::<N, 4>(w, |b| decode_f32(&b, U32, false), out),
    }
}

/// Decodes the `w.count` elements of `w`, `N` components of `S` bytes each from the element's
/// first byte, with `decode` (one component's bytes to its value). The bytes are viewed as
/// arrays of components (and, tightly packed, of elements), so every component decodes with
/// no further bounds check and the loop unrolls over `N`; the window was checked to hold all
/// the elements.
#[inline(always)]
fn decode_packed<const N: usize, const S: usize>(
    w: &Window,
    decode: impl Fn([u8; S]) -> f32,
    out: &mut Vec<[f32; N]>,
) {
    let elem = N * S;
    if w.stride == elem {
        let (components, _) = w.bytes[..w.count * elem].as_chunks::<S>();
        let (elements, _) = components.as_chunks::<N>();
        out.extend(elements.iter().map(|e| e.map(&decode)));
    } else if N == 3 && w.stride >= 4 * S && w.count > 0 {
        // Three components padded to four (quantized positions and normals: u16 in 8 bytes,
        // i8 in 4): every element but the last is decoded as four lanes at once, the fourth
        // dropped. The last element's padding may lie past the window, so it is decoded alone.
        let decode3 = |e: &[u8]| -> [f32; N] {
            let (components, _) = e[..elem].as_chunks::<S>();
            std::array::from_fn(|c| decode(components[c]))
        };
        out.extend(w.bytes.chunks(w.stride).take(w.count - 1).map(|e| {
            let (components, _) = e[..4 * S].as_chunks::<S>();
            let lanes: [f32; 4] = std::array::from_fn(|c| decode(components[c]));
            std::array::from_fn(|c| lanes[c])
        }));
        out.push(decode3(&w.bytes[(w.count - 1) * w.stride..]));
    } else {
        out.extend(w.bytes.chunks(w.stride).take(w.count).map(|e| {
            let (components, _) = e[..elem].as_chunks::<S>();
            std::array::from_fn(|c| decode(components[c]))
        }));
    }
}

/// Reads accessor `index`, of `N` components per element, as one array per element.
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
    if !back_to_back(&l) {
        let flat = read_f32_generic(data, index, &l)?;
        return Ok(flat
            .chunks_exact(N)
            .map(|c| std::array::from_fn(|k| c[k]))
            .collect());
    }
    let out = read_elements::<N>(data, index, &l)?;
    if l.t == DataType::F32 {
        // Tightly packed floats without sparse values name the whole element when one is not
        // finite; every other layout names the value (the two messages loading has given).
        let packed = l.accessor.sparse.is_none()
            && l.accessor.buffer_view.is_some_and(|v| {
                data.root
                    .buffer_views
                    .get(v)
                    .is_some_and(|bv| bv.byte_stride.is_none_or(|s| s == l.elem))
            });
        if !packed {
            check_finite(data, index, out.as_flattened(), N)?;
        } else if let Some(bad) = out.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(GltfError::at(
                data.file,
                format!("accessors[{index}]"),
                format!("element {bad} holds a non-finite value ({:?})", out[bad]),
            ));
        }
    }
    Ok(out)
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

/// The unsigned integer types accessors of integers are read into: `u32` for indices, `u16`
/// for joint indices (whose accessors are `UNSIGNED_BYTE` or `UNSIGNED_SHORT`, so nothing is
/// lost; a wider value keeps its low 16 bits, as narrowing a `u32` did).
pub(crate) trait Unsigned: Copy + Default {
    /// `v` as this type.
    fn from_u32(v: u32) -> Self;
}

impl Unsigned for u32 {
    #[inline(always)]
    fn from_u32(v: u32) -> u32 {
        v
    }
}

impl Unsigned for u16 {
    #[inline(always)]
    fn from_u32(v: u32) -> u16 {
        v as u16
    }
}

/// Unsigned integers of type `t` (U8, U16 or U32) packed back to back in `bytes`, converted
/// into `out` (as many as it holds).
fn packed_uints<T: Unsigned>(bytes: &[u8], t: DataType, out: &mut [T]) {
    match t {
        DataType::U8 => out
            .iter_mut()
            .zip(bytes)
            .for_each(|(o, &b)| *o = T::from_u32(u32::from(b))),
        DataType::U16 => {
            let (values, _) = bytes.as_chunks::<2>();
            for (o, &b) in out.iter_mut().zip(values) {
                *o = T::from_u32(u32::from(u16::from_le_bytes(b)));
            }
        }
        _ => {
            let (values, _) = bytes.as_chunks::<4>();
            for (o, &b) in out.iter_mut().zip(values) {
                *o = T::from_u32(u32::from_le_bytes(b));
            }
        }
    }
}

/// Reads an accessor of unsigned integers (indices, joint indices) as `u32`.
pub(crate) fn read_u32(data: &Data, index: usize) -> Result<Vec<u32>, GltfError> {
    read_u32_rows::<1>(data, index).map(|rows| rows.expect("one value a row").into_flattened())
}

/// Reads an accessor of unsigned integers as rows of `N` values, decoded straight into them
/// (a mesh's triangles need no list of loose indices beside them); `None` when its values do
/// not split into whole rows.
pub(crate) fn read_u32_rows<const N: usize>(
    data: &Data,
    index: usize,
) -> Result<Option<Vec<[u32; N]>>, GltfError> {
    read_uint_rows::<u32, N>(data, index)
}

/// The accessor's components are unsigned integers, not normalized: what an index or joint
/// list must be ([`read_uint_rows`] and [`scan_uints`] both refuse anything else).
fn unsigned_indices(data: &Data, index: usize, l: &Layout<'_>) -> Result<(), GltfError> {
    let path = || format!("accessors[{index}]");
    let t = l.t;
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
    Ok(())
}

/// [`read_u32_rows`] into any [`Unsigned`] type: joint indices are decoded straight into the
/// `u16` rows skinning reads, without a list of `u32` between.
pub(crate) fn read_uint_rows<T: Unsigned, const N: usize>(
    data: &Data,
    index: usize,
) -> Result<Option<Vec<[T; N]>>, GltfError> {
    let path = || format!("accessors[{index}]");
    let l = layout(data, index)?;
    let (t, n, count, elem) = (l.t, l.n, l.count, l.elem);
    unsigned_indices(data, index, &l)?;
    let len = count.saturating_mul(n);
    let main = main_window(data, index, &l, len.saturating_mul(4))?;
    let sparse = sparse_windows(data, index, &l)?;
    if len % N != 0 {
        return Ok(None);
    }
    // Integer values decode exactly through f32 only up to 2^24; decode them directly instead.
    let size = component_size(t);
    let mut rows = vec![[T::default(); N]; len / N];
    // Zeroed by the kernel, not yet written: the rows' writes fault it in, 2 MiB at a time.
    crate::huge_pages::advise(&mut rows);
    let out = rows.as_flattened_mut();
    match main {
        // Tightly packed (indices, most joint indices): decoded straight from the bytes.
        Some(w) if w.stride == elem && l.offsets.len() * size == elem => {
            in_pieces(data, &w, |first, piece| {
                let out = &mut out[first * n..(first + piece.count) * n];
                packed_uints(&piece.bytes[..piece.count * elem], t, out)
            })?
        }
        main => {
            if let Some(w) = main {
                // Strided (interleaved vertex buffers): one loop per type, not a match per
                // component.
                let offsets = &l.offsets;
                in_pieces(data, &w, |first, w| {
                    let rows = &mut out[first * n..(first + w.count) * n];
                    match t {
                        DataType::U8 => {
                            decode_rows(w, offsets, rows, |b| T::from_u32(u32::from(b[0])))
                        }
                        DataType::U16 => decode_rows(w, offsets, rows, |b| {
                            T::from_u32(u32::from(u16::from_le_bytes([b[0], b[1]])))
                        }),
                        _ => decode_rows(w, offsets, rows, |b| {
                            T::from_u32(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                        }),
                    }
                })?
            }
        }
    }
    if let Some((iw, index_type, vw)) = sparse {
        apply_sparse(data, &path(), (&iw, index_type), n, out, |k, row| {
            let e = vw.element(k);
            for (dst, &o) in row.iter_mut().zip(&l.offsets) {
                *dst = T::from_u32(decode_u32(&e[o..], t).unwrap_or(0));
            }
        })?;
    }
    Ok(Some(rows))
}

/// What [`scan_uints`] finds: how many values, and the first one at or above the limit with
/// its position.
pub(crate) type Scan = (usize, Option<(usize, u32)>);

/// For a SCALAR accessor of unsigned integers with data of its own and no sparse values (every
/// index list a usual file has): the checks [`read_u32_rows`] makes, then its value count and
/// the first value not below `limit` with its position, read in place and never decoded into
/// memory. `None`, before any check, for the accessors this does not cover (no `bufferView`,
/// sparse values, several components): the caller reads those.
pub(crate) fn scan_uints(
    data: &Data,
    index: usize,
    limit: usize,
) -> Result<Option<Scan>, GltfError> {
    let l = layout(data, index)?;
    if l.n != 1 || l.accessor.sparse.is_some() || l.accessor.buffer_view.is_none() {
        return Ok(None);
    }
    let (t, count, elem) = (l.t, l.count, l.elem);
    unsigned_indices(data, index, &l)?;
    let Some(w) = main_window(data, index, &l, count.saturating_mul(4))? else {
        return Ok(None);
    };
    let value = |e: &[u8]| match t {
        DataType::U8 => u32::from(e[0]),
        DataType::U16 => u32::from(u16::from_le_bytes([e[0], e[1]])),
        _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
    };
    // One pass for the largest value (it vectorises), a second only when one is out of range.
    let max = if w.stride == elem {
        let bytes = &w.bytes[..count * elem];
        match t {
            DataType::U8 => bytes.iter().copied().max().map(u32::from),
            DataType::U16 => bytes
                .as_chunks::<2>()
                .0
                .iter()
                .map(|&b| u16::from_le_bytes(b))
                .max()
                .map(u32::from),
            _ => bytes
                .as_chunks::<4>()
                .0
                .iter()
                .map(|&b| u32::from_le_bytes(b))
                .max(),
        }
    } else {
        (0..count).map(|i| value(w.element(i))).max()
    };
    if max.is_none_or(|m| (m as usize) < limit) {
        return Ok(Some((count, None)));
    }
    let bad = (0..count)
        .map(|i| value(w.element(i)))
        .enumerate()
        .find(|&(_, v)| v as usize >= limit);
    Ok(Some((count, bad)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf_io::container::{write_glb, Container};
    use crate::gltf_io::resources::Store;
    use crate::rng::SplitMix64;
    use std::path::Path;

    const TYPES: [DataType; 6] = [
        DataType::I8,
        DataType::U8,
        DataType::I16,
        DataType::U16,
        DataType::U32,
        DataType::F32,
    ];

    /// Component values worth meeting: each type's extremes (-128, -32768, the maxima), their
    /// neighbours, zero and -1, and non-finite floats and a subnormal.
    fn edge_components(t: DataType) -> Vec<Vec<u8>> {
        match t {
            DataType::I8 => [-128i8, -127, -1, 0, 1, 126, 127]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
            DataType::U8 => [0u8, 1, 127, 128, 254, 255]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
            DataType::I16 => [-32768i16, -32767, -1, 0, 1, 16384, 32766, 32767]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
            DataType::U16 => [0u16, 1, 32767, 32768, 65534, 65535]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
            DataType::U32 => [0u32, 1, 16_777_217, u32::MAX]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
            DataType::F32 => [0.0f32, -0.0, 1.5, -2.25e-3, f32::MAX, 1e-45, f32::NAN]
                .iter()
                .map(|v| v.to_le_bytes().to_vec())
                .collect(),
        }
    }

    /// `len` bytes in which every component slot of `size` bytes holds an edge value of `t`
    /// or random bits (so the padding between strided elements is random too).
    fn test_bytes(rng: &mut SplitMix64, t: DataType, len: usize) -> Vec<u8> {
        let edges = edge_components(t);
        let size = component_size(t);
        let mut bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
        for slot in bytes.chunks_exact_mut(size) {
            if rng.next_u64() & 1 == 0 {
                let e = &edges[(rng.next_u64() % edges.len() as u64) as usize];
                slot.copy_from_slice(e);
            }
        }
        bytes
    }

    /// The generic decoder on the same bytes: one component at a time through its offset.
    fn generic_rows(w: &Window, d: Dimensions, t: DataType, normalized: bool) -> Vec<f32> {
        let offsets = component_offsets(d, t);
        let mut out = vec![0.0; w.count * offsets.len()];
        decode_rows(w, &offsets, &mut out, |b| decode_f32(b, t, normalized));
        out
    }

    fn same_bits(a: &[f32], b: &[f32]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Checks [`decode_elements`] against the generic decoder for `N` components of every type,
    /// normalised or not, tightly packed and strided (odd strides included), starting at byte
    /// offsets that are not aligned to the component size.
    fn fast_matches_generic<const N: usize>(d: Dimensions) {
        let mut rng = SplitMix64::new(0x5eed_0000 + N as u64);
        for t in TYPES {
            let elem = element_size(d, t);
            assert_eq!(elem, N * component_size(t), "{d:?} {t:?} is back to back");
            for normalized in [false, true] {
                for stride in [elem, elem + 1, elem + 3, elem.div_ceil(4) * 4 + 4] {
                    for offset in [0, 1, 3] {
                        // The bytes end right after the last element (no padding after it)
                        // or a little further.
                        for (count, slack) in [(0, 0), (1, 0), (2, 0), (37, 0), (1, 5), (37, 5)] {
                            let len =
                                offset + (stride * count + elem).saturating_sub(stride) + slack;
                            let bytes = test_bytes(&mut rng, t, len);
                            let w = Window {
                                bytes: &bytes[offset..],
                                stride,
                                count,
                            };
                            let fast = decode_elements::<N>(&w, t, normalized);
                            let generic = generic_rows(&w, d, t, normalized);
                            assert!(
                                same_bits(fast.as_flattened(), &generic),
                                "{d:?} {t:?} normalized {normalized} stride {stride} offset {offset} count {count} slack {slack}:\n fast {:?}\n generic {generic:?}",
                                fast.as_flattened()
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn fast_scalar_decoding_matches_the_generic_decoder() {
        fast_matches_generic::<1>(Dimensions::Scalar);
    }

    #[test]
    fn fast_vec2_decoding_matches_the_generic_decoder() {
        fast_matches_generic::<2>(Dimensions::Vec2);
    }

    #[test]
    fn fast_vec3_decoding_matches_the_generic_decoder() {
        fast_matches_generic::<3>(Dimensions::Vec3);
    }

    #[test]
    fn fast_vec4_decoding_matches_the_generic_decoder() {
        fast_matches_generic::<4>(Dimensions::Vec4);
    }

    #[test]
    fn fast_mat4_decoding_matches_the_generic_decoder() {
        fast_matches_generic::<16>(Dimensions::Mat4);
    }

    #[test]
    fn normalized_extremes_decode_to_minus_one_and_one_on_the_fast_path() {
        let cases: [(DataType, Vec<u8>, [f32; 2]); 4] = [
            (DataType::I8, vec![0x80, 0x7f], [-1.0, 1.0]),
            (DataType::I8, vec![0x81, 0x00], [-1.0, 0.0]),
            (
                DataType::I16,
                [0x00, 0x80, 0xff, 0x7f].to_vec(),
                [-1.0, 1.0],
            ),
            (DataType::U16, [0x00, 0x00, 0xff, 0xff].to_vec(), [0.0, 1.0]),
        ];
        for (t, bytes, want) in cases {
            let w = Window {
                bytes: &bytes,
                stride: 2 * component_size(t),
                count: 1,
            };
            assert_eq!(decode_elements::<2>(&w, t, true), vec![want], "{t:?}");
        }
    }

    /// One accessor of a test document: its JSON and where its bytes start in the buffer.
    struct TestAccessor {
        json: String,
        view: Option<usize>,
    }

    /// A GLB holding `bin` and one buffer view per entry of `views` (offset, length, stride),
    /// with `accessors`; returns what [`Data`] needs, parsed.
    fn document(
        bin: &[u8],
        views: &[(usize, usize, Option<usize>)],
        accessors: &[TestAccessor],
    ) -> (Container, document::Root) {
        let views: Vec<String> = views
            .iter()
            .map(|&(offset, length, stride)| {
                let stride = stride.map_or(String::new(), |s| format!(r#","byteStride":{s}"#));
                format!(r#"{{"buffer":0,"byteOffset":{offset},"byteLength":{length}{stride}}}"#)
            })
            .collect();
        let accessors: Vec<&str> = accessors.iter().map(|a| a.json.as_str()).collect();
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{}}}],"bufferViews":[{}],"accessors":[{}]}}"#,
            bin.len(),
            views.join(","),
            accessors.join(",")
        );
        let file = Path::new("t.glb");
        let container = Container::parse(file, write_glb(json.as_bytes(), Some(bin))).unwrap();
        let root = document::parse(file, container.json_bytes()).unwrap();
        (container, root)
    }

    fn accessor(
        view: Option<usize>,
        offset: usize,
        t: DataType,
        kind: &str,
        count: usize,
        normalized: bool,
        sparse: Option<&str>,
    ) -> TestAccessor {
        let code = match t {
            DataType::I8 => 5120,
            DataType::U8 => 5121,
            DataType::I16 => 5122,
            DataType::U16 => 5123,
            DataType::U32 => 5125,
            DataType::F32 => 5126,
        };
        let view_json = view.map_or(String::new(), |v| format!(r#""bufferView":{v},"#));
        let sparse = sparse.map_or(String::new(), |s| format!(r#","sparse":{s}"#));
        TestAccessor {
            json: format!(
                r#"{{{view_json}"byteOffset":{offset},"componentType":{code},"type":"{kind}","count":{count},"normalized":{normalized}{sparse}}}"#
            ),
            view,
        }
    }

    /// Reads every accessor of a document through `read_f32` and `read_arrays` (the fast paths
    /// for their layouts) and through the generic reader, and checks that all agree bit for bit.
    fn check_reads_agree(
        bin: &[u8],
        views: &[(usize, usize, Option<usize>)],
        accessors: &[TestAccessor],
    ) -> usize {
        let mut read = 0;
        let (container, root) = document(bin, views, accessors);
        let store = Store::new(&root);
        let data = Data {
            file: Path::new("t.glb"),
            root: &root,
            container: &container,
            store: &store,
            allow_external: false,
        };
        for (index, a) in accessors.iter().enumerate() {
            let l = layout(&data, index).unwrap();
            let generic = read_f32_generic(&data, index, &l);
            let fast = read_f32(&data, index);
            let what = format!("accessor {index} (view {:?}): {}", a.view, a.json);
            match (&fast, &generic) {
                (Ok(f), Ok(g)) => {
                    assert!(same_bits(f, g), "{what}\n fast {f:?}\n generic {g:?}");
                    read += 1;
                }
                (Err(f), Err(g)) => assert_eq!(f.to_string(), g.to_string(), "{what}"),
                _ => panic!("{what}: fast {fast:?}, generic {generic:?}"),
            }
            let arrays = match l.n {
                1 => read_arrays::<1>(&data, index).map(|v| v.into_flattened()),
                2 => read_arrays::<2>(&data, index).map(|v| v.into_flattened()),
                3 => read_arrays::<3>(&data, index).map(|v| v.into_flattened()),
                4 => read_arrays::<4>(&data, index).map(|v| v.into_flattened()),
                16 => read_arrays::<16>(&data, index).map(|v| v.into_flattened()),
                n => panic!("no array width {n}"),
            };
            match (&arrays, &generic) {
                (Ok(f), Ok(g)) => assert!(same_bits(f, g), "{what}\n arrays {f:?}\n generic {g:?}"),
                (Err(_), Err(_)) => {}
                _ => panic!("{what}: arrays {arrays:?}, generic {generic:?}"),
            }
        }
        read
    }

    #[test]
    fn fast_reads_match_the_generic_reader_on_strided_sparse_and_unaligned_accessors() {
        let mut rng = SplitMix64::new(7);
        for t in TYPES {
            let size = component_size(t);
            // View 0: packed; view 1: strided (stride 19, odd); view 2: sparse indices (u16,
            // then u8 at an odd offset); view 3: sparse values at an odd offset.
            let mut bin = test_bytes(&mut rng, t, 1024);
            if t == DataType::F32 {
                // Finite floats at every alignment (bit 6 of each byte clear, so no exponent is
                // all ones): the reads succeed and their values are compared. The refusal of
                // non-finite ones is tested on its own.
                bin.iter_mut().for_each(|b| *b &= 0xbf);
            }
            let mut indices = Vec::new();
            for i in [5u16, 0, 9, 5] {
                indices.extend_from_slice(&i.to_le_bytes());
            }
            indices.extend_from_slice(&[0, 3, 8, 1]);
            bin[512..512 + indices.len()].copy_from_slice(&indices);
            let views = [
                (0, 400, None),
                (1, 500, Some(19)),
                (512, 16, None),
                (601, 300, None),
            ];
            let sparse_u16 = r#"{"count":4,"indices":{"bufferView":2,"componentType":5123},"values":{"bufferView":3,"byteOffset":1}}"#;
            let sparse_u8 = r#"{"count":3,"indices":{"bufferView":2,"byteOffset":9,"componentType":5121},"values":{"bufferView":3}}"#;
            let mut accessors = Vec::new();
            for normalized in [false, true] {
                for kind in ["SCALAR", "VEC2", "VEC3", "VEC4"] {
                    let n = component_count(Dimensions::from_name(kind).unwrap());
                    let tight = 400 / (n * size);
                    accessors.push(accessor(
                        Some(0),
                        0,
                        t,
                        kind,
                        tight.min(10),
                        normalized,
                        None,
                    ));
                    accessors.push(accessor(Some(0), 1, t, kind, 10, normalized, None));
                    accessors.push(accessor(
                        Some(0),
                        3,
                        t,
                        kind,
                        10,
                        normalized,
                        Some(sparse_u16),
                    ));
                    accessors.push(accessor(Some(1), 0, t, kind, 20, normalized, None));
                    accessors.push(accessor(
                        Some(1),
                        2,
                        t,
                        kind,
                        20,
                        normalized,
                        Some(sparse_u8),
                    ));
                    accessors.push(accessor(None, 0, t, kind, 12, normalized, Some(sparse_u16)));
                }
                accessors.push(accessor(Some(0), 1, t, "MAT4", 3, normalized, None));
                accessors.push(accessor(
                    Some(0),
                    0,
                    t,
                    "MAT4",
                    2,
                    normalized,
                    Some(sparse_u8),
                ));
            }
            let read = check_reads_agree(&bin, &views, &accessors);
            // Only the MAT4 read with sparse index 8 of 2 elements is refused.
            assert_eq!(read, accessors.len() - 2, "{t:?}");
            // The padded matrices (and MAT3 of floats) keep the generic reader.
            for kind in ["MAT2", "MAT3"] {
                let a = [accessor(Some(0), 1, t, kind, 4, false, None)];
                let (container, root) = document(&bin, &views, &a);
                let store = Store::new(&root);
                let data = Data {
                    file: Path::new("t.glb"),
                    root: &root,
                    container: &container,
                    store: &store,
                    allow_external: false,
                };
                let l = layout(&data, 0).unwrap();
                let generic = read_f32_generic(&data, 0, &l);
                match (read_f32(&data, 0), generic) {
                    (Ok(f), Ok(g)) => assert!(same_bits(&f, &g), "{t:?} {kind}"),
                    (Err(f), Err(g)) => assert_eq!(f.to_string(), g.to_string()),
                    (f, g) => panic!("{t:?} {kind}: {f:?} vs {g:?}"),
                }
            }
        }
    }

    #[test]
    fn packed_unsigned_integers_read_as_the_per_component_decoder_reads_them() {
        let mut rng = SplitMix64::new(11);
        for t in [DataType::U8, DataType::U16, DataType::U32] {
            let bin = test_bytes(&mut rng, t, 256);
            let size = component_size(t);
            let views = [(0, 200, None), (0, 200, Some(4 * size + 3))];
            let mut accessors = Vec::new();
            let mut expected = Vec::new();
            for (view, offset) in [(0, 0), (0, 1), (0, 3), (1, 1)] {
                for kind in ["SCALAR", "VEC4"] {
                    let n = component_count(Dimensions::from_name(kind).unwrap());
                    let stride = if view == 1 { 4 * size + 3 } else { n * size };
                    let count = 9;
                    accessors.push(accessor(Some(view), offset, t, kind, count, false, None));
                    let values: Vec<u32> = (0..count * n)
                        .map(|k| {
                            let at = offset + (k / n) * stride + (k % n) * size;
                            decode_u32(&bin[at..], t).unwrap()
                        })
                        .collect();
                    expected.push(values);
                }
            }
            let (container, root) = document(&bin, &views, &accessors);
            let store = Store::new(&root);
            let data = Data {
                file: Path::new("t.glb"),
                root: &root,
                container: &container,
                store: &store,
                allow_external: false,
            };
            for (index, want) in expected.iter().enumerate() {
                let got = read_u32(&data, index).unwrap();
                assert_eq!(
                    &got, want,
                    "{t:?} accessor {index}: {}",
                    accessors[index].json
                );
                // Rows (a mesh's triangles) hold the same values, and none come of a count
                // that does not split into whole rows (9 scalars into fours).
                let triples = read_u32_rows::<3>(&data, index)
                    .unwrap()
                    .expect("9 or 36 values");
                assert_eq!(
                    triples.as_flattened(),
                    &want[..],
                    "{t:?} accessor {index} in threes"
                );
                let fours = read_u32_rows::<4>(&data, index).unwrap();
                assert_eq!(
                    fours.as_ref().map(|r| r.as_flattened()),
                    (want.len() % 4 == 0).then_some(&want[..]),
                    "{t:?} accessor {index} in fours"
                );
                // Joint indices: u16 rows hold the values narrowed, as `as u16` did.
                let narrow = read_uint_rows::<u16, 4>(&data, index).unwrap();
                let narrowed: Vec<u16> = want.iter().map(|&v| v as u16).collect();
                assert_eq!(
                    narrow.as_ref().map(|r| r.as_flattened()),
                    (want.len() % 4 == 0).then_some(&narrowed[..]),
                    "{t:?} accessor {index} as u16 fours"
                );
                // Scanning in place finds what decoding finds: the count, and the first value
                // at or above the limit, for limits below, at and above the values.
                let scalar = accessors[index].json.contains("SCALAR");
                let mut limits: Vec<usize> = want.iter().map(|&v| v as usize).collect();
                limits.extend([0, 1, usize::MAX]);
                for limit in limits {
                    let scan = scan_uints(&data, index, limit).unwrap();
                    let first = want
                        .iter()
                        .enumerate()
                        .find(|&(_, &v)| v as usize >= limit)
                        .map(|(k, &v)| (k, v));
                    assert_eq!(
                        scan,
                        scalar.then_some((want.len(), first)),
                        "{t:?} accessor {index} scanned below {limit}"
                    );
                }
            }
        }
    }

    #[test]
    fn non_finite_floats_are_refused_in_the_words_loading_has_always_used() {
        let mut bin = Vec::new();
        let inf = f32::INFINITY;
        for v in [
            0.0f32, 1.0, 2.0, 3.0, inf, 5.0, inf, 7.0, 8.0, 9.0, 10.0, 11.0,
        ] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        // Packed, the infinities are in elements 2 and 3; strided by 12 bytes, in 1 and 2.
        let views = [(0, 32, None), (0, 48, Some(12))];
        let accessors = [
            accessor(Some(0), 0, DataType::F32, "VEC2", 4, false, None),
            accessor(Some(1), 0, DataType::F32, "VEC2", 4, false, None),
        ];
        let (container, root) = document(&bin, &views, &accessors);
        let store = Store::new(&root);
        let data = Data {
            file: Path::new("t.glb"),
            root: &root,
            container: &container,
            store: &store,
            allow_external: false,
        };
        let message = |e: GltfError| e.to_string();
        // Packed floats read as arrays name the element; other reads name the value.
        let packed = message(read_arrays::<2>(&data, 0).unwrap_err());
        assert!(
            packed.contains("element 2 holds a non-finite value ([inf, 5.0])"),
            "{packed}"
        );
        let flat = message(read_f32(&data, 0).unwrap_err());
        assert!(
            flat.contains("element 2 holds a non-finite value (inf)"),
            "{flat}"
        );
        let strided = message(read_arrays::<2>(&data, 1).unwrap_err());
        assert!(
            strided.contains("element 1 holds a non-finite value (inf)"),
            "{strided}"
        );
    }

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
