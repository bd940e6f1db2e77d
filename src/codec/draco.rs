//! `KHR_draco_mesh_compression`: one Draco-compressed primitive back to its vertex attributes and
//! triangle indices, through the pure-Rust `draco-core` decoder.
//!
//! The primitive's extension maps each glTF attribute name to a Draco attribute *unique id*; the
//! accessor the primitive names for that attribute gives the type the values are returned as.
//! Values are converted from the stream's own type the way the reference decoder's
//! `GetAttributeDataArrayForAllPoints` does (Draco's `ConvertValue`), in Draco's point order,
//! which is the order the glTF accessors describe.

use super::error::CodecError;
use draco_core::{
    DataType, DecodeLimits, DecoderBuffer, Mesh, MeshDecoder, PointAttribute, PointIndex,
};

/// A glTF accessor component type, the type a decoded attribute is returned as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComponentType {
    /// 5120 `BYTE`.
    I8,
    /// 5121 `UNSIGNED_BYTE`.
    U8,
    /// 5122 `SHORT`.
    I16,
    /// 5123 `UNSIGNED_SHORT`.
    U16,
    /// 5125 `UNSIGNED_INT`.
    U32,
    /// 5126 `FLOAT`.
    F32,
}

impl ComponentType {
    /// From an accessor's `componentType`.
    pub fn from_gltf(code: u32) -> Result<ComponentType, CodecError> {
        Ok(match code {
            5120 => ComponentType::I8,
            5121 => ComponentType::U8,
            5122 => ComponentType::I16,
            5123 => ComponentType::U16,
            5125 => ComponentType::U32,
            5126 => ComponentType::F32,
            other => {
                return Err(CodecError::Invalid(format!(
                    "accessor componentType {other} is not a glTF component type"
                )))
            }
        })
    }

    /// Bytes per component.
    pub fn size(self) -> usize {
        match self {
            ComponentType::I8 | ComponentType::U8 => 1,
            ComponentType::I16 | ComponentType::U16 => 2,
            ComponentType::U32 | ComponentType::F32 => 4,
        }
    }
}

/// One attribute to take out of the Draco geometry.
#[derive(Debug, Clone, Copy)]
pub struct AttributeRequest<'a> {
    /// The glTF attribute name (`POSITION`, `JOINTS_0`, …), kept with the result.
    pub semantic: &'a str,
    /// The Draco unique id the extension's `attributes` map gives for it.
    pub unique_id: u32,
    /// The accessor's `componentType`.
    pub component_type: ComponentType,
    /// The accessor's component count (`VEC3` → 3); the Draco attribute must have as many.
    pub components: usize,
}

/// Decoded values of one attribute, `vertex_count · components` of them, in point order.
#[derive(Debug, Clone, PartialEq)]
pub enum AttributeData {
    /// `BYTE`.
    I8(Vec<i8>),
    /// `UNSIGNED_BYTE`.
    U8(Vec<u8>),
    /// `SHORT`.
    I16(Vec<i16>),
    /// `UNSIGNED_SHORT`.
    U16(Vec<u16>),
    /// `UNSIGNED_INT`.
    U32(Vec<u32>),
    /// `FLOAT`.
    F32(Vec<f32>),
}

impl AttributeData {
    /// The values as little-endian bytes, laid out as a tightly packed glTF accessor.
    pub fn to_le_bytes(&self) -> Vec<u8> {
        match self {
            AttributeData::I8(v) => v.iter().map(|&x| x as u8).collect(),
            AttributeData::U8(v) => v.clone(),
            AttributeData::I16(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            AttributeData::U16(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            AttributeData::U32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            AttributeData::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// One decoded attribute with the name it was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedAttribute {
    /// The requested glTF attribute name.
    pub semantic: String,
    /// Components per vertex.
    pub components: usize,
    /// The values.
    pub data: AttributeData,
}

/// A decoded Draco primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct DracoPrimitive {
    /// Number of decoded points: the `count` every attribute accessor must have.
    pub vertex_count: usize,
    /// Triangle list, three indices per face, each `< vertex_count`.
    pub indices: Vec<u32>,
    /// The requested attributes, in request order.
    pub attributes: Vec<DecodedAttribute>,
}

/// Decodes one `KHR_draco_mesh_compression` bufferView.
///
/// `max_bytes` bounds what the decode may hold: the decoder's own attribute storage (checked by
/// `draco-core` against the counts the stream declares, before it allocates) and the returned
/// attributes and indices (checked here before they are allocated). A malformed or hostile
/// stream is an error, never a panic.
pub fn decode(
    data: &[u8],
    requests: &[AttributeRequest<'_>],
    max_bytes: usize,
) -> Result<DracoPrimitive, CodecError> {
    // The header: "DRACO", major, minor, geometry type (1 = triangular mesh).
    match data.get(..8) {
        Some(head) if &head[..5] == b"DRACO" && head[7] == 1 => {}
        Some(head) if &head[..5] == b"DRACO" => {
            return Err(CodecError::Unsupported(format!(
                "Draco geometry type {} is not a triangle mesh (glTF primitives must be TRIANGLES or TRIANGLE_STRIP)",
                head[7]
            )))
        }
        _ => {
            return Err(CodecError::Invalid(
                "Draco data does not start with the DRACO header".into(),
            ))
        }
    }
    let limit = max_bytes as u64;
    let limits = DecodeLimits::default()
        .with_max_points(limit)
        .with_max_faces(limit / 12)
        .with_max_decoded_bytes(limit);
    let mut buffer = DecoderBuffer::new(data).with_limits(limits);
    let mut mesh = Mesh::new();
    MeshDecoder::new()
        .decode(&mut buffer, &mut mesh)
        .map_err(|e| match e.kind() {
            draco_core::ErrorKind::LimitExceeded => CodecError::TooLarge(format!(
                "Draco stream is over the limit of {max_bytes} bytes: {e}"
            )),
            _ => CodecError::Invalid(format!("Draco stream does not decode: {e}")),
        })?;

    let vertex_count = mesh.num_points();
    let faces = mesh.faces();
    let mut need = (faces.len() as u128) * 12;
    for r in requests {
        need += (vertex_count as u128) * (r.components as u128) * (r.component_type.size() as u128);
    }
    if need > max_bytes as u128 {
        return Err(CodecError::TooLarge(format!(
            "Draco primitive decodes to {need} bytes ({vertex_count} points, {} faces), over the limit of {max_bytes}",
            faces.len()
        )));
    }
    let mut indices = Vec::with_capacity(faces.len() * 3);
    for face in faces {
        for p in face {
            if p.0 as usize >= vertex_count {
                return Err(CodecError::Invalid(format!(
                    "Draco face refers to point {} of {vertex_count}",
                    p.0
                )));
            }
            indices.push(p.0);
        }
    }
    let mut attributes = Vec::with_capacity(requests.len());
    for r in requests {
        let attribute = mesh.attribute_by_unique_id(r.unique_id).ok_or_else(|| {
            CodecError::Invalid(format!(
                "{}: the Draco stream has no attribute with unique id {}",
                r.semantic, r.unique_id
            ))
        })?;
        attributes.push(DecodedAttribute {
            semantic: r.semantic.to_string(),
            components: r.components,
            data: convert_attribute(attribute, vertex_count, r)?,
        });
    }
    Ok(DracoPrimitive {
        vertex_count,
        indices,
        attributes,
    })
}

/// A Draco scalar as read from the attribute's storage.
#[derive(Clone, Copy)]
enum Scalar {
    Signed(i64),
    Unsigned(u64),
    Float(f64),
}

fn read_scalar(t: DataType, b: &[u8]) -> Scalar {
    let word = |n: usize| {
        let mut w = [0u8; 8];
        w[..n].copy_from_slice(&b[..n]);
        u64::from_le_bytes(w)
    };
    match t {
        DataType::Int8 => Scalar::Signed(b[0] as i8 as i64),
        DataType::Int16 => Scalar::Signed(word(2) as u16 as i16 as i64),
        DataType::Int32 => Scalar::Signed(word(4) as u32 as i32 as i64),
        DataType::Int64 => Scalar::Signed(word(8) as i64),
        DataType::Uint8 | DataType::Bool => Scalar::Unsigned(b[0] as u64),
        DataType::Uint16 => Scalar::Unsigned(word(2)),
        DataType::Uint32 => Scalar::Unsigned(word(4)),
        DataType::Uint64 => Scalar::Unsigned(word(8)),
        DataType::Float32 => Scalar::Float(f32::from_bits(word(4) as u32) as f64),
        _ => Scalar::Float(f64::from_bits(word(8))),
    }
}

/// Draco's `ConvertComponentValue` into an integer type with range `[min, max]`: integers must
/// fit; floats must be finite and in range, and are rounded to nearest when the attribute is
/// normalised (then only `[0, 1]` is accepted), truncated otherwise.
fn to_int(v: Scalar, normalized: bool, min: i64, max: i64) -> Option<i64> {
    match v {
        Scalar::Signed(i) => (i >= min && i <= max).then_some(i),
        Scalar::Unsigned(u) => (u <= max as u64).then_some(u as i64),
        Scalar::Float(f) => {
            if !f.is_finite() || f < min as f64 || f >= max as f64 {
                return None;
            }
            if normalized {
                if !(0.0..=1.0).contains(&f) {
                    return None;
                }
                Some((f * max as f64 + 0.5).floor() as i64)
            } else {
                Some(f as i64)
            }
        }
    }
}

/// Draco's `ConvertComponentValue` into `float`: an integer of a normalised attribute is divided
/// by its type's maximum, in float arithmetic as the reference does.
fn to_f32(v: Scalar, normalized: bool, source: DataType) -> f32 {
    let max = match source {
        DataType::Int8 => i8::MAX as f32,
        DataType::Uint8 => u8::MAX as f32,
        DataType::Int16 => i16::MAX as f32,
        DataType::Uint16 => u16::MAX as f32,
        DataType::Int32 => i32::MAX as f32,
        DataType::Uint32 => u32::MAX as f32,
        DataType::Int64 => i64::MAX as f32,
        DataType::Uint64 => u64::MAX as f32,
        _ => 1.0,
    };
    match v {
        Scalar::Float(f) => f as f32,
        Scalar::Signed(i) if normalized => i as f32 / max,
        Scalar::Unsigned(u) if normalized => u as f32 / max,
        Scalar::Signed(i) => i as f32,
        Scalar::Unsigned(u) => u as f32,
    }
}

fn convert_attribute(
    attribute: &PointAttribute,
    vertex_count: usize,
    r: &AttributeRequest<'_>,
) -> Result<AttributeData, CodecError> {
    let source = attribute.data_type();
    let width = source.byte_length();
    let components = attribute.num_components() as usize;
    if components != r.components {
        return Err(CodecError::Invalid(format!(
            "{}: the Draco attribute has {components} components, the accessor {}",
            r.semantic, r.components
        )));
    }
    if width == 0 {
        return Err(CodecError::Invalid(format!(
            "{}: the Draco attribute has no data type",
            r.semantic
        )));
    }
    let stride = attribute.byte_stride();
    let value_len = components * width;
    if stride < value_len as i64 {
        return Err(CodecError::Invalid(format!(
            "{}: Draco attribute stride {stride} is shorter than its values",
            r.semantic
        )));
    }
    let stride = stride as usize;
    let storage = attribute.buffer().data();
    let normalized = attribute.normalized();
    let bad = |point: usize| {
        CodecError::Invalid(format!(
            "{}: point {point} has no value, or one that does not convert to the accessor's type",
            r.semantic
        ))
    };
    // Visits every point's value bytes in point order.
    let each_value = |f: &mut dyn FnMut(&[u8]) -> Option<()>| -> Result<(), CodecError> {
        for point in 0..vertex_count {
            let index = attribute.mapped_index(PointIndex(point as u32)).0 as usize;
            let bytes = index
                .checked_mul(stride)
                .and_then(|start| storage.get(start..start.checked_add(value_len)?))
                .ok_or_else(|| bad(point))?;
            f(bytes).ok_or_else(|| bad(point))?;
        }
        Ok(())
    };
    let n = vertex_count * components;
    macro_rules! ints {
        ($variant:ident, $t:ty) => {{
            let mut out: Vec<$t> = Vec::with_capacity(n);
            each_value(&mut |bytes| {
                for c in bytes.chunks_exact(width) {
                    let v = to_int(
                        read_scalar(source, c),
                        normalized,
                        <$t>::MIN as i64,
                        <$t>::MAX as i64,
                    )?;
                    out.push(v as $t);
                }
                Some(())
            })?;
            AttributeData::$variant(out)
        }};
    }
    Ok(match r.component_type {
        ComponentType::I8 => ints!(I8, i8),
        ComponentType::U8 => ints!(U8, u8),
        ComponentType::I16 => ints!(I16, i16),
        ComponentType::U16 => ints!(U16, u16),
        ComponentType::U32 => ints!(U32, u32),
        ComponentType::F32 => {
            let mut out: Vec<f32> = Vec::with_capacity(n);
            if source == DataType::Float32 {
                each_value(&mut |bytes| {
                    out.extend(
                        bytes
                            .chunks_exact(4)
                            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
                    );
                    Some(())
                })?;
            } else {
                each_value(&mut |bytes| {
                    out.extend(
                        bytes
                            .chunks_exact(width)
                            .map(|c| to_f32(read_scalar(source, c), normalized, source)),
                    );
                    Some(())
                })?;
            }
            AttributeData::F32(out)
        }
    })
}
