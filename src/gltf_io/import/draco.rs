//! `KHR_draco_mesh_compression`: a primitive's attributes and indices decoded from its Draco
//! stream, to be read in place of the accessors the primitive names (which, in a compressed
//! file, have no `bufferView`).
//!
//! The extension maps glTF attribute names to Draco unique ids; each attribute's accessor gives
//! the component type and count the values are returned as, as the specification asks (a
//! `JOINTS_0` accessor of UNSIGNED_BYTE gets bytes, a normalized `WEIGHTS_0` gets normalized
//! integers). Every accessor's `count` must equal the decoded vertex count, and the indices
//! accessor's `count` the number of decoded indices. Attributes the extension does not map are
//! read from their own accessors.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::importer::Importer;
use crate::codec::draco::{self, AttributeRequest, ComponentType};
use crate::gltf_io::accessor::{self, component_count};
use crate::gltf_io::document::{self, uint};
use crate::gltf_io::error::GltfError;

/// The extension's name.
pub(crate) const DRACO: &str = "KHR_draco_mesh_compression";

/// The extension object as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct DracoSpec {
    #[serde(deserialize_with = "uint")]
    buffer_view: usize,
    attributes: BTreeMap<String, serde_json::Value>,
}

/// Values a primitive's accessors read from a decoder instead of their own data.
#[derive(Debug, Default)]
pub(crate) struct Decoded {
    /// Tightly packed little-endian values of each decoded attribute, by attribute name, in the
    /// accessor's component type.
    pub attributes: BTreeMap<String, Vec<u8>>,
    /// The decoded triangle list.
    pub indices: Option<Vec<u32>>,
}

impl Decoded {
    /// The decoded bytes of attribute `name`, if the decoder supplies it.
    pub fn attribute(&self, name: &str) -> Option<&[u8]> {
        self.attributes.get(name).map(Vec::as_slice)
    }
}

impl Importer<'_> {
    /// Decodes the Draco stream of `prim`, or returns an empty [`Decoded`] when the primitive
    /// has no Draco extension.
    pub(super) fn draco(
        &self,
        path: &str,
        prim: &document::Primitive,
    ) -> Result<Decoded, GltfError> {
        let Some(ext) = prim.extensions.get(DRACO) else {
            return Ok(Decoded::default());
        };
        let at = format!("{path}.extensions.{DRACO}");
        let spec = DracoSpec::deserialize(ext).map_err(|e| self.err(&at, e.to_string()))?;
        let root = self.root();
        if spec.buffer_view >= root.buffer_views.len() {
            return Err(self.err(
                format!("{at}.bufferView"),
                format!(
                    "index {} is out of range: the file has {} buffer views",
                    spec.buffer_view,
                    root.buffer_views.len()
                ),
            ));
        }
        let mut requests = Vec::with_capacity(spec.attributes.len());
        for (name, id) in &spec.attributes {
            let id_at = || format!("{at}.attributes.{name}");
            let unique_id = id
                .as_f64()
                .filter(|v| *v >= 0.0 && v.fract() == 0.0 && *v <= u32::MAX as f64)
                .ok_or_else(|| {
                    self.err(id_at(), "a Draco attribute id is a non-negative integer")
                })? as u32;
            let &index = prim.attributes.get(name).ok_or_else(|| {
                self.err(
                    id_at(),
                    format!("the primitive has no {name} attribute for this Draco attribute"),
                )
            })?;
            let acc = &root.accessors[index];
            let (_, dims) = accessor::kind_of(acc)
                .ok_or_else(|| self.err(format!("accessors[{index}]"), "invalid accessor"))?;
            let component_type =
                ComponentType::from_gltf(acc.component_type as u32).map_err(|e| {
                    self.err(format!("accessors[{index}].componentType"), e.to_string())
                })?;
            requests.push(AttributeRequest {
                semantic: name,
                unique_id,
                component_type,
                components: component_count(dims),
            });
        }
        let bytes = self.data.view(spec.buffer_view)?;
        let decoded = draco::decode(bytes, &requests, self.data.decoded_budget())
            .map_err(|e| self.err(&at, e.to_string()))?;
        let mut out = Decoded::default();
        let mut total = decoded.indices.len() * 4;
        for attribute in decoded.attributes {
            let index = prim.attributes[&attribute.semantic];
            let count = root.accessors[index].count;
            if count != decoded.vertex_count {
                return Err(self.err(
                    format!("{path}.attributes.{}", attribute.semantic),
                    format!(
                        "accessor {index} has {count} elements but the Draco stream decodes {} vertices",
                        decoded.vertex_count
                    ),
                ));
            }
            let bytes = attribute.data.to_le_bytes();
            total += bytes.len();
            out.attributes.insert(attribute.semantic, bytes);
        }
        if let Some(index) = prim.indices {
            let count = root.accessors[index].count;
            if count != decoded.indices.len() {
                return Err(self.err(
                    format!("{path}.indices"),
                    format!(
                        "accessor {index} has {count} elements but the Draco stream decodes {} indices",
                        decoded.indices.len()
                    ),
                ));
            }
        }
        self.data.reserve_decoded(&at, total)?;
        out.indices = Some(decoded.indices);
        Ok(out)
    }
}
