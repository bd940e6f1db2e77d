//! The humanoid map: which joint of a rig is each VRM 1.0 humanoid bone.
//!
//! One vocabulary for every humanoid rig lets pose files say `@leftUpperArm` instead of
//! `mixamorig:LeftArm`, lets retargeting match bones between a BVH take and a glTF character,
//! and lets mirroring swap left and right. The map comes, in order of trust, from
//! - a map file the user gives (`--humanoid MAP.toml`), which overrides or completes the rest;
//! - the file's own VRM humanoid section (`VRMC_vrm`, or the VRM 0.x `VRM` extension);
//! - joint names (Mixamo, Rigify, Unreal, VRoid, Biped, Daz, CC, assimp, CMU BVH);
//! - the skeleton's shape (the mirror-symmetric chains below the hips) when names say nothing.
//!
//! Bones settled by structure rather than by a name or a file are listed as guessed.

mod bones;
mod detect;
mod map_file;
mod names;
mod tree;
mod vrm;

use std::collections::{BTreeMap, BTreeSet};

pub use bones::{Finger, HumanBone, Limb, Side};
pub use map_file::{parse_map_file, MapFileEntry, MapFileError};
pub use names::{mirror_name, words as name_words};
pub use tree::JointTree;
pub use vrm::{vrm_humanoid, vrm_humanoid_in, VrmBone, VrmVersion};

/// Where a humanoid map came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MapSource {
    /// The file's VRM humanoid section.
    Vrm,
    /// Joint names.
    Names,
    /// The skeleton's symmetry (names said nothing).
    Shape,
    /// A map file given by the user.
    File,
}

impl MapSource {
    /// The name used in reports (`"vrm"`, `"names"`, `"shape"`, `"file"`).
    pub fn as_str(self) -> &'static str {
        match self {
            MapSource::Vrm => "vrm",
            MapSource::Names => "names",
            MapSource::Shape => "shape",
            MapSource::File => "file",
        }
    }
}

/// Which joint is each humanoid bone; joints are the caller's ids (skeleton node indices for a
/// rig, joint indices for a BVH).
#[derive(Debug, Clone, PartialEq)]
pub struct HumanoidMap {
    bones: BTreeMap<HumanBone, usize>,
    guessed: BTreeSet<HumanBone>,
    source: MapSource,
}

impl HumanoidMap {
    /// An empty map.
    pub fn empty(source: MapSource) -> HumanoidMap {
        HumanoidMap {
            bones: BTreeMap::new(),
            guessed: BTreeSet::new(),
            source,
        }
    }

    /// Detects the map of `tree` from names, falling back on shape.
    pub fn detect(tree: &JointTree) -> HumanoidMap {
        let found = detect::detect(tree);
        HumanoidMap {
            bones: found
                .bones
                .iter()
                .map(|(&b, &j)| (b, tree.ids[j]))
                .collect(),
            guessed: found.guessed,
            source: if found.by_shape {
                MapSource::Shape
            } else {
                MapSource::Names
            },
        }
    }

    /// The map a VRM file declares, with `node_to_id` turning glTF node indices into the
    /// caller's ids. Bones the VRM section does not list are completed from `detected`
    /// (and reported as coming from there by [`HumanoidMap::guessed`] when they were guessed).
    pub fn from_vrm(
        declared: &[VrmBone],
        node_to_id: impl Fn(usize) -> Option<usize>,
        detected: Option<&HumanoidMap>,
    ) -> HumanoidMap {
        let mut map = HumanoidMap::empty(MapSource::Vrm);
        for b in declared {
            if let Some(id) = node_to_id(b.node) {
                map.bones.insert(b.bone, id);
            }
        }
        if let Some(d) = detected {
            map.complete_from(d);
        }
        map
    }

    /// Adds the bones of `other` that this map lacks, and their guessed flags.
    pub fn complete_from(&mut self, other: &HumanoidMap) {
        let used: BTreeSet<usize> = self.bones.values().copied().collect();
        for (&b, &j) in &other.bones {
            if !self.bones.contains_key(&b) && !used.contains(&j) {
                self.bones.insert(b, j);
                if other.guessed.contains(&b) {
                    self.guessed.insert(b);
                }
            }
        }
    }

    /// Sets `bone` to `joint` (a user's override: no longer guessed). A joint can stand for one
    /// bone only, so another bone mapped to the same joint is dropped.
    pub fn set(&mut self, bone: HumanBone, joint: usize) {
        self.bones.retain(|_, j| *j != joint);
        self.bones.insert(bone, joint);
        self.guessed.remove(&bone);
    }

    /// Removes `bone` from the map.
    pub fn remove(&mut self, bone: HumanBone) {
        self.bones.remove(&bone);
        self.guessed.remove(&bone);
    }

    /// Marks where the map came from.
    pub fn with_source(mut self, source: MapSource) -> HumanoidMap {
        self.source = source;
        self
    }

    /// The joint of `bone`, if mapped.
    pub fn get(&self, bone: HumanBone) -> Option<usize> {
        self.bones.get(&bone).copied()
    }

    /// The bone a joint stands for, if any.
    pub fn bone_of(&self, joint: usize) -> Option<HumanBone> {
        self.bones
            .iter()
            .find_map(|(&b, &j)| (j == joint).then_some(b))
    }

    /// Mapped bones in VRM order.
    pub fn iter(&self) -> impl Iterator<Item = (HumanBone, usize)> + '_ {
        self.bones.iter().map(|(&b, &j)| (b, j))
    }

    /// Number of mapped bones.
    pub fn len(&self) -> usize {
        self.bones.len()
    }

    /// Whether nothing is mapped.
    pub fn is_empty(&self) -> bool {
        self.bones.is_empty()
    }

    /// Bones settled by structure rather than by a name, the VRM section or a file.
    pub fn guessed(&self) -> impl Iterator<Item = HumanBone> + '_ {
        self.guessed.iter().copied()
    }

    /// Whether `bone` was guessed.
    pub fn is_guessed(&self, bone: HumanBone) -> bool {
        self.guessed.contains(&bone)
    }

    /// VRM bones the map lacks, in VRM order.
    pub fn missing(&self) -> impl Iterator<Item = HumanBone> + '_ {
        HumanBone::ALL
            .iter()
            .copied()
            .filter(|b| !self.bones.contains_key(b))
    }

    /// Required VRM bones the map lacks.
    pub fn missing_required(&self) -> Vec<HumanBone> {
        self.missing().filter(|b| b.required()).collect()
    }

    /// Where the map came from.
    pub fn source(&self) -> MapSource {
        self.source
    }
}

#[cfg(test)]
mod tests;
