//! Reading a VRM file's own humanoid section.
//!
//! VRM 1.0 (`extensions.VRMC_vrm.humanoid.humanBones`) is an object from bone name to
//! `{"node": i}`. VRM 0.x (`extensions.VRM.humanoid.humanBones`) is an array of
//! `{"bone": name, "node": i}` whose names are VRM 1.0's except the thumb, which VRM 1.0 renamed
//! one segment down (0.x `thumbProximal` is 1.0 `thumbMetacarpal`, `thumbIntermediate` is
//! `thumbProximal`), as the VRM 1.0 migration guide specifies.

use serde_json::Value;

use super::bones::HumanBone;

/// Which VRM extension a map came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrmVersion {
    /// `VRMC_vrm` (VRM 1.0).
    V1,
    /// `VRM` (VRM 0.x).
    V0,
}

/// One bone a VRM file declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VrmBone {
    /// The bone, in VRM 1.0 terms.
    pub bone: HumanBone,
    /// The glTF node index the file gives.
    pub node: usize,
}

/// The humanoid section of a glTF document (`root` is the whole JSON document), if it has one.
/// Entries that cannot be used (an unknown bone name, a node that is not an index) are returned
/// as warnings with their JSON path, not errors: the rest of the map still serves.
pub fn vrm_humanoid(root: &Value) -> Option<(VrmVersion, Vec<VrmBone>, Vec<String>)> {
    let ext = root.get("extensions")?;
    vrm_humanoid_in(|name| ext.get(name))
}

/// The humanoid section among a document's root-level extensions, `extension(name)` giving the
/// raw JSON of each (as [`crate::GltfFile::root_extensions`] holds them); as [`vrm_humanoid`].
pub fn vrm_humanoid_in<'a>(
    extension: impl Fn(&str) -> Option<&'a Value>,
) -> Option<(VrmVersion, Vec<VrmBone>, Vec<String>)> {
    let mut warnings = Vec::new();
    if let Some(bones) = extension("VRMC_vrm")
        .and_then(|v| v.get("humanoid"))
        .and_then(|h| h.get("humanBones"))
    {
        let mut out = Vec::new();
        if let Some(obj) = bones.as_object() {
            for (name, entry) in obj {
                let path = format!("extensions.VRMC_vrm.humanoid.humanBones.{name}");
                match (HumanBone::from_name(name), node_index(entry)) {
                    (Some(bone), Some(node)) => out.push(VrmBone { bone, node }),
                    (None, _) => warnings.push(format!("{path}: not a VRM 1.0 bone name")),
                    (_, None) => warnings.push(format!("{path}.node: not a node index")),
                }
            }
        } else {
            warnings.push("extensions.VRMC_vrm.humanoid.humanBones: not an object".into());
        }
        return Some((VrmVersion::V1, out, warnings));
    }
    let bones = extension("VRM")
        .and_then(|v| v.get("humanoid"))
        .and_then(|h| h.get("humanBones"))?;
    let mut out = Vec::new();
    for (i, entry) in bones.as_array().into_iter().flatten().enumerate() {
        let path = format!("extensions.VRM.humanoid.humanBones[{i}]");
        let name = entry.get("bone").and_then(Value::as_str).unwrap_or("");
        match (v0_bone(name), node_index(entry)) {
            (Some(bone), Some(node)) => out.push(VrmBone { bone, node }),
            (None, _) => warnings.push(format!("{path}.bone: {name:?} is not a VRM 0.x bone name")),
            (_, None) => warnings.push(format!("{path}.node: not a node index")),
        }
    }
    Some((VrmVersion::V0, out, warnings))
}

fn node_index(entry: &Value) -> Option<usize> {
    let n = entry.get("node")?;
    n.as_u64()
        .or_else(|| {
            n.as_f64()
                .filter(|f| f.fract() == 0.0 && *f >= 0.0)
                .map(|f| f as u64)
        })
        .and_then(|n| usize::try_from(n).ok())
}

/// A VRM 0.x bone name in VRM 1.0 terms.
fn v0_bone(name: &str) -> Option<HumanBone> {
    let renamed = match name {
        "leftThumbProximal" => "leftThumbMetacarpal",
        "leftThumbIntermediate" => "leftThumbProximal",
        "rightThumbProximal" => "rightThumbMetacarpal",
        "rightThumbIntermediate" => "rightThumbProximal",
        other => other,
    };
    HumanBone::from_name(renamed).filter(|b| b.name() == renamed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn vrm1_and_vrm0_sections_are_read_with_the_thumb_renaming() {
        let v1 = json!({"extensions": {"VRMC_vrm": {"humanoid": {"humanBones": {
            "hips": {"node": 3}, "leftThumbMetacarpal": {"node": 9}, "tail": {"node": 1},
            "head": {"node": -1}
        }}}}});
        let (version, bones, warnings) = vrm_humanoid(&v1).unwrap();
        assert_eq!(version, VrmVersion::V1);
        assert_eq!(
            bones,
            [
                VrmBone {
                    bone: HumanBone::Hips,
                    node: 3
                },
                VrmBone {
                    bone: HumanBone::LeftThumbMetacarpal,
                    node: 9
                }
            ]
        );
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        let v0 = json!({"extensions": {"VRM": {"humanoid": {"humanBones": [
            {"bone": "leftThumbProximal", "node": 4}, {"bone": "leftThumbIntermediate", "node": 5},
            {"bone": "spine", "node": 2.0}
        ]}}}});
        let (version, bones, warnings) = vrm_humanoid(&v0).unwrap();
        assert_eq!(version, VrmVersion::V0);
        assert!(warnings.is_empty());
        assert_eq!(
            bones,
            [
                VrmBone {
                    bone: HumanBone::LeftThumbMetacarpal,
                    node: 4
                },
                VrmBone {
                    bone: HumanBone::LeftThumbProximal,
                    node: 5
                },
                VrmBone {
                    bone: HumanBone::Spine,
                    node: 2
                }
            ]
        );
        assert!(vrm_humanoid(&json!({"asset": {}})).is_none());
    }
}
