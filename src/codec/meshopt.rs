//! `EXT_meshopt_compression` and `KHR_meshopt_compression`: one compressed bufferView back to
//! its `count · byteStride` uncompressed bytes, through meshoptimizer's own decoder (the `meshopt`
//! crate's FFI) and its in-place filters.

use super::error::CodecError;
use std::os::raw::c_void;

/// The extension's `mode`: which of meshoptimizer's codecs made the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// `"ATTRIBUTES"`: vertex codec (versions 0 and 1), elements of `byteStride` bytes.
    Attributes,
    /// `"TRIANGLES"`: index codec for triangle lists, 2- or 4-byte indices.
    Triangles,
    /// `"INDICES"`: index sequence codec, 2- or 4-byte indices.
    Indices,
}

impl Mode {
    /// Parses the extension's `mode` string.
    pub fn from_gltf(name: &str) -> Result<Mode, CodecError> {
        match name {
            "ATTRIBUTES" => Ok(Mode::Attributes),
            "TRIANGLES" => Ok(Mode::Triangles),
            "INDICES" => Ok(Mode::Indices),
            other => Err(CodecError::Invalid(format!(
                "meshopt mode \"{other}\" is not ATTRIBUTES, TRIANGLES or INDICES"
            ))),
        }
    }

    /// The most decoded bytes one compressed byte can yield in this mode, so that a stream
    /// declaring more is refused before anything is allocated. Vertex codec v1 codes a whole
    /// 256-vertex block of one byte channel as zero with 2 control bits (1024×); the triangle
    /// codec spends at least one code byte per triangle (≤ 12 index bytes); the index sequence
    /// codec at least one byte per index (≤ 4).
    fn max_expansion(self) -> usize {
        match self {
            Mode::Attributes => 1024,
            Mode::Triangles => 12,
            Mode::Indices => 4,
        }
    }
}

/// The extension's `filter`, applied to `"ATTRIBUTES"` data after decoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    /// `"NONE"` (also the default when `filter` is absent).
    None,
    /// `"OCTAHEDRAL"`: unit vectors in 4- or 8-byte octahedral encoding.
    Octahedral,
    /// `"QUATERNION"`: rotations as 8-byte max-component encoding.
    Quaternion,
    /// `"EXPONENTIAL"`: floats as 8-bit exponent and 24-bit mantissa.
    Exponential,
    /// `"COLOR"` (KHR_meshopt_compression): RGBA from YCoCg, 4- or 8-byte elements.
    Color,
}

impl Filter {
    /// Parses the extension's `filter` string; `None` (absent) means `"NONE"`.
    pub fn from_gltf(name: Option<&str>) -> Result<Filter, CodecError> {
        match name.unwrap_or("NONE") {
            "NONE" => Ok(Filter::None),
            "OCTAHEDRAL" => Ok(Filter::Octahedral),
            "QUATERNION" => Ok(Filter::Quaternion),
            "EXPONENTIAL" => Ok(Filter::Exponential),
            "COLOR" => Ok(Filter::Color),
            other => Err(CodecError::Invalid(format!(
                "meshopt filter \"{other}\" is not NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR"
            ))),
        }
    }
}

/// One compressed bufferView, as the extension object and its parent bufferView describe it.
#[derive(Debug, Clone, Copy)]
pub struct MeshoptView<'a> {
    /// The whole buffer the extension's `buffer` names.
    pub buffer: &'a [u8],
    /// The extension's `byteOffset` into `buffer` (default 0).
    pub byte_offset: usize,
    /// The extension's `byteLength`: the compressed size.
    pub byte_length: usize,
    /// The extension's `byteStride`: the size of one decoded element.
    pub byte_stride: usize,
    /// The extension's `count`: the number of decoded elements.
    pub count: usize,
    /// The extension's `mode`.
    pub mode: Mode,
    /// The extension's `filter`.
    pub filter: Filter,
    /// The parent bufferView's `byteLength`, which the specification requires to equal
    /// `count · byteStride`.
    pub view_byte_length: usize,
}

impl MeshoptView<'_> {
    /// The compressed bytes, or an error when `byteOffset + byteLength` leaves the buffer.
    pub fn compressed(&self) -> Result<&[u8], CodecError> {
        self.byte_offset
            .checked_add(self.byte_length)
            .and_then(|end| self.buffer.get(self.byte_offset..end))
            .ok_or_else(|| {
                CodecError::Invalid(format!(
                    "meshopt byteOffset {} + byteLength {} is past the end of a {}-byte buffer",
                    self.byte_offset,
                    self.byte_length,
                    self.buffer.len()
                ))
            })
    }

    /// The decoded size, `count · byteStride`, after every rule of the specification and the
    /// codec's expansion bound have been checked, and `max_bytes` (the caller's budget).
    pub fn decoded_len(&self, max_bytes: usize) -> Result<usize, CodecError> {
        let stride = self.byte_stride;
        let invalid = |what: String| Err(CodecError::Invalid(what));
        match self.mode {
            Mode::Attributes if stride == 0 || !stride.is_multiple_of(4) || stride > 256 => {
                return invalid(format!(
                    "meshopt ATTRIBUTES byteStride {stride} is not a multiple of 4 in 4..=256"
                ))
            }
            Mode::Triangles | Mode::Indices if stride != 2 && stride != 4 => {
                return invalid(format!(
                    "meshopt {:?} byteStride {stride} is not 2 or 4",
                    self.mode
                ))
            }
            Mode::Triangles if !self.count.is_multiple_of(3) => {
                return invalid(format!(
                    "meshopt TRIANGLES count {} is not a multiple of 3",
                    self.count
                ))
            }
            Mode::Triangles | Mode::Indices if self.filter != Filter::None => {
                return invalid(format!(
                    "meshopt filter {:?} is only allowed with ATTRIBUTES",
                    self.filter
                ))
            }
            _ => {}
        }
        let filter_ok = match self.filter {
            Filter::None => true,
            Filter::Octahedral | Filter::Color => stride == 4 || stride == 8,
            Filter::Quaternion => stride == 8,
            Filter::Exponential => stride.is_multiple_of(4),
        };
        if !filter_ok {
            return invalid(format!(
                "meshopt filter {:?} does not allow byteStride {stride}",
                self.filter
            ));
        }
        let Some(len) = self.count.checked_mul(stride) else {
            return invalid(format!(
                "meshopt count {} × byteStride {stride} overflows",
                self.count
            ));
        };
        if len != self.view_byte_length {
            return invalid(format!(
                "meshopt count {} × byteStride {stride} = {len} bytes, but the bufferView's byteLength is {}",
                self.count, self.view_byte_length
            ));
        }
        let bound = self.byte_length.saturating_mul(self.mode.max_expansion());
        if len > bound {
            return invalid(format!(
                "meshopt stream of {} bytes cannot decode to {len} bytes in {:?} mode",
                self.byte_length, self.mode
            ));
        }
        if len > max_bytes {
            return Err(CodecError::TooLarge(format!(
                "meshopt bufferView decodes to {len} bytes, over the limit of {max_bytes}"
            )));
        }
        Ok(len)
    }
}

/// Decodes one compressed bufferView into its `count · byteStride` bytes, filter applied.
///
/// Everything the stream declares is checked before any allocation (stride rules, the parent
/// `byteLength`, the codec's expansion bound, `max_bytes`); a malformed stream is an error,
/// never a panic nor an out-of-bounds access (the reference decoder checks every read against
/// the end of the stream).
pub fn decode(view: &MeshoptView<'_>, max_bytes: usize) -> Result<Vec<u8>, CodecError> {
    let len = view.decoded_len(max_bytes)?;
    let data = view.compressed()?;
    let mut out = vec![0u8; len];
    if len == 0 {
        return Ok(out);
    }
    // The filters read 2- and 4-byte integers through typed pointers: give them an aligned
    // buffer (the allocator's usual alignment makes this the common path).
    if out.as_ptr().align_offset(8) == 0 {
        decode_into(view, data, &mut out)?;
    } else {
        let mut aligned = vec![0u64; len.div_ceil(8)];
        // SAFETY: a u64 buffer of ≥ len bytes, viewed as bytes.
        let bytes =
            unsafe { std::slice::from_raw_parts_mut(aligned.as_mut_ptr().cast::<u8>(), len) };
        decode_into(view, data, bytes)?;
        out.copy_from_slice(bytes);
    }
    Ok(out)
}

/// Decodes into `out` (exactly `count · byteStride` bytes, 8-byte aligned, rules checked).
fn decode_into(view: &MeshoptView<'_>, data: &[u8], out: &mut [u8]) -> Result<(), CodecError> {
    let (count, stride) = (view.count, view.byte_stride);
    let dst = out.as_mut_ptr().cast::<c_void>();
    // SAFETY: `out` holds count · stride bytes; the decoders write at most that many and read
    // `data` only within `data.len()`. Their preconditions (stride 4..=256 and a multiple of 4 for
    // vertices; 2 or 4 bytes and count % 3 == 0 for triangles) were checked by `decoded_len`, so
    // none of their debug assertions can fire.
    let rc = unsafe {
        match view.mode {
            Mode::Attributes => ::meshopt::ffi::meshopt_decodeVertexBuffer(
                dst,
                count,
                stride,
                data.as_ptr(),
                data.len(),
            ),
            Mode::Triangles => ::meshopt::ffi::meshopt_decodeIndexBuffer(
                dst,
                count,
                stride,
                data.as_ptr(),
                data.len(),
            ),
            Mode::Indices => ::meshopt::ffi::meshopt_decodeIndexSequence(
                dst,
                count,
                stride,
                data.as_ptr(),
                data.len(),
            ),
        }
    };
    if rc != 0 {
        let why = match rc {
            -1 => "unsupported header or version",
            -2 => "truncated or malformed data",
            -3 => "trailing data after the stream",
            _ => "malformed data",
        };
        return Err(CodecError::Invalid(format!(
            "meshopt {:?} stream of {} bytes does not decode ({why}, code {rc})",
            view.mode,
            data.len()
        )));
    }
    // SAFETY: in place over count elements of `stride` bytes inside `out`, stride checked for
    // each filter by `decoded_len`, buffer 8-byte aligned. The two 8-bit filters are done here
    // instead (see `octahedral8`).
    unsafe {
        match view.filter {
            Filter::None => {}
            Filter::Octahedral if stride == 4 => octahedral8(out),
            Filter::Octahedral => ::meshopt::ffi::meshopt_decodeFilterOct(dst, count, stride),
            Filter::Quaternion => ::meshopt::ffi::meshopt_decodeFilterQuat(dst, count, stride),
            Filter::Exponential => ::meshopt::ffi::meshopt_decodeFilterExp(dst, count, stride),
            Filter::Color if stride == 4 => color8(out),
            Filter::Color => ::meshopt::ffi::meshopt_decodeFilterColor(dst, count, stride),
        }
    }
    Ok(())
}

/// meshoptimizer's x86 build decodes the 8-bit octahedral and colour filters with the SSE
/// approximations `rsqrtps` and `rcpps`, whose results depend on the processor (they differ from
/// the exactly rounded `sqrt` and division of the WebAssembly build that three.js and
/// glTF-Transform run, by one unit in some components). These two are therefore computed here
/// with the WebAssembly build's operations, in the same order, in IEEE single precision, so that
/// the result is the same on every machine and equals meshoptimizer's JavaScript decoder.
const SNAP: f32 = (3 << 22) as f32;

/// The low byte of `v` rounded to nearest, ties to even (meshoptimizer's `fsnap` trick).
fn snap(v: f32) -> u32 {
    (v + SNAP).to_bits() & 0xff
}

/// `OCTAHEDRAL` filter with 4-byte elements: 8-bit x, y (signed) and z (encoding 1.0), w kept.
fn octahedral8(data: &mut [u8]) {
    for e in data.chunks_exact_mut(4) {
        let x = f32::from(e[0] as i8);
        let y = f32::from(e[1] as i8);
        let z = f32::from(e[2] as i8) - (x.abs() + y.abs());
        // t = min(z, 0) on the bit patterns, as the reference does (keeps -0.0).
        let t = if (z.to_bits() as i32) < 0 { z } else { 0.0 };
        let x = x + f32::from_bits(t.to_bits() ^ (x.to_bits() & 0x8000_0000));
        let y = y + f32::from_bits(t.to_bits() ^ (y.to_bits() & 0x8000_0000));
        let ll = x * x + (y * y + z * z);
        let s = 127.0 / ll.sqrt();
        e[0] = snap(x * s) as u8;
        e[1] = snap(y * s) as u8;
        e[2] = snap(z * s) as u8;
    }
}

/// `COLOR` filter with 4-byte elements: 8-bit Y, Co, Cg and a 7-bit alpha whose top set bit
/// gives the component precision.
fn color8(data: &mut [u8]) {
    for e in data.chunks_exact_mut(4) {
        let y = i32::from(e[0]);
        let co = i32::from(e[1] as i8);
        let cg = i32::from(e[2] as i8);
        let mut a = i32::from(e[3]);
        let mut scale = a;
        scale |= scale >> 1;
        scale |= scale >> 2;
        scale |= scale >> 4;
        a = ((a << 1) & scale) | (a & 1);
        let ss = 255.0 / scale as f32;
        let r = y + (co - cg);
        let g = y + cg;
        let b = y - (co + cg);
        e[0] = snap(r as f32 * ss) as u8;
        e[1] = snap(g as f32 * ss) as u8;
        e[2] = snap(b as f32 * ss) as u8;
        e[3] = snap(a as f32 * ss) as u8;
    }
}
