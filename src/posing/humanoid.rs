//! The humanoid map of a loaded file: its own VRM section, else detection from names and shape,
//! then the user's map file on top. The map file names joints as pose files do, so its
//! mistakes get the same closest-name hints.

use std::path::{Path, PathBuf};

use serde::ser::{Serialize, SerializeMap, SerializeStruct, Serializer};

use super::lookup::{detect_humanoid, resolve, JointLookupError};
use crate::gltf_io::GltfFile;
use crate::humanoid::{vrm_humanoid_in, Evidence, HumanBone, HumanoidMap, MapFileEntry, MapSource};
use crate::model::rig::Rig;

/// A map file entry that names no joint of the skin.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{column}: {bone}", file.display())]
pub struct HumanoidMapError {
    /// The map file.
    pub file: PathBuf,
    /// 1-based line of the entry's value.
    pub line: usize,
    /// 1-based column of the entry's value.
    pub column: usize,
    /// The bone the entry maps.
    pub bone: HumanBone,
    /// Why its joint name does not resolve.
    #[source]
    pub error: JointLookupError,
}

/// The humanoid map of skin `skin` of `file`: the file's VRM humanoid section (`VRMC_vrm`, or
/// VRM 0.x's `VRM`) when it has one, completed from the joint names; otherwise the map detected
/// from names and shape. `map_file` (its path and entries) then overrides and completes it, and
/// the map's source becomes [`MapSource::File`]. Returns the map and the warnings about VRM
/// entries that could not be used (each with its JSON path).
pub fn humanoid_map(
    file: &GltfFile,
    skin: usize,
    map_file: Option<(&Path, &[MapFileEntry])>,
) -> Result<(HumanoidMap, Vec<String>), HumanoidMapError> {
    let rig = &file.rig;
    let detected = detect_humanoid(rig, skin);
    let mut warnings = Vec::new();
    let mut map = match vrm_humanoid_in(|name| file.root_extensions().get(name)) {
        Some((_, declared, problems)) => {
            for b in &declared {
                if node_of(rig, skin, b.node).is_none() {
                    warnings.push(format!(
                        "{}: VRM humanoid bone {}: node {} is not a joint of skin {skin}; the bone is left to detection",
                        file.path.display(),
                        b.bone,
                        b.node
                    ));
                }
            }
            warnings.extend(
                problems
                    .into_iter()
                    .map(|p| format!("{}: {p}", file.path.display())),
            );
            HumanoidMap::from_vrm(&declared, |n| node_of(rig, skin, n), Some(&detected))
        }
        None => detected,
    };
    if let Some((path, entries)) = map_file {
        apply_map_file(rig, skin, &mut map, path, entries)?;
        map = map.with_source(MapSource::File);
    }
    Ok((map, warnings))
}

/// The skeleton index of glTF node `node` when it is a joint of skin `skin`.
fn node_of(rig: &Rig, skin: usize, node: usize) -> Option<usize> {
    let s = &rig.skeleton;
    (node < s.len())
        .then(|| s.from_source(node))
        .filter(|i| rig.skins[skin].joints.contains(i))
}

/// Applies a map file's entries: each names a joint (overriding the map) or removes the bone.
fn apply_map_file(
    rig: &Rig,
    skin: usize,
    map: &mut HumanoidMap,
    path: &Path,
    entries: &[MapFileEntry],
) -> Result<(), HumanoidMapError> {
    for e in entries {
        match &e.joint {
            None => map.remove(e.bone),
            Some(name) => {
                let joint =
                    resolve(rig, skin, Some(map), name).map_err(|error| HumanoidMapError {
                        file: path.to_path_buf(),
                        line: e.line,
                        column: e.column,
                        bone: e.bone,
                        error,
                    })?;
                map.set(e.bone, joint);
            }
        }
    }
    Ok(())
}

/// A humanoid map with joint names, as `rigpose inspect --humanoid --json` prints it:
/// `{"humanoid": {"hips": "JOINT", …}, "evidence": {"hips": "shape", …}, "guessed": […],
/// "missing": […], "source": "names"}`, bones in VRM order.
#[derive(Debug, Clone)]
pub struct HumanoidReport {
    /// (bone, joint name) in VRM order.
    pub bones: Vec<(HumanBone, String)>,
    /// (bone, what settled it) in VRM order, for every mapped bone.
    pub evidence: Vec<(HumanBone, Evidence)>,
    /// Bones settled by structure rather than by a name, the VRM section or a file.
    pub guessed: Vec<HumanBone>,
    /// VRM bones without a joint, in VRM order.
    pub missing: Vec<HumanBone>,
    /// Where the map came from.
    pub source: MapSource,
}

impl HumanoidReport {
    /// The report of `map` on `rig`.
    pub fn new(rig: &Rig, map: &HumanoidMap) -> HumanoidReport {
        HumanoidReport {
            bones: map
                .iter()
                .map(|(b, j)| (b, rig.skeleton.name(j).to_string()))
                .collect(),
            evidence: map
                .iter()
                .filter_map(|(b, _)| map.evidence(b).map(|e| (b, e)))
                .collect(),
            guessed: map.guessed().collect(),
            missing: map.missing().collect(),
            source: map.source(),
        }
    }
}

struct Bones<'a>(&'a [(HumanBone, String)]);

impl Serialize for Bones<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (b, name) in self.0 {
            m.serialize_entry(b.name(), name)?;
        }
        m.end()
    }
}

struct EvidenceMap<'a>(&'a [(HumanBone, Evidence)]);

impl Serialize for EvidenceMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (b, e) in self.0 {
            m.serialize_entry(b.name(), e.as_str())?;
        }
        m.end()
    }
}

impl Serialize for HumanoidReport {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let names = |bones: &[HumanBone]| bones.iter().map(|b| b.name()).collect::<Vec<_>>();
        let mut r = s.serialize_struct("HumanoidReport", 5)?;
        r.serialize_field("humanoid", &Bones(&self.bones))?;
        r.serialize_field("evidence", &EvidenceMap(&self.evidence))?;
        r.serialize_field("guessed", &names(&self.guessed))?;
        r.serialize_field("missing", &names(&self.missing))?;
        r.serialize_field("source", self.source.as_str())?;
        r.end()
    }
}
