//! Joint names resolved against a skin: a node's own name, or a humanoid bone written
//! `@leftUpperArm` (VRM 1.0 names) and looked up in the rig's humanoid map. A name that matches
//! nothing lists the closest names, so a typo is fixed from the message alone.

use crate::closest::closest;
use crate::humanoid::{Evidence, HumanBone, HumanoidMap, JointTree};
use crate::model::rig::Rig;

/// Why a joint name does not resolve in a skin.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JointLookupError {
    /// No joint of the skin has the name.
    #[error("unknown joint {name:?} in skin {skin}; closest: {}", closest.join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The skin searched.
        skin: usize,
        /// The closest joint names, nearest first.
        closest: Vec<String>,
    },
    /// A node has the name, but it is not a joint of the skin.
    #[error("node {name:?} is not a joint of skin {skin}")]
    NotAJoint {
        /// The name asked for.
        name: String,
        /// The skin searched.
        skin: usize,
    },
    /// Several joints share the name.
    #[error("{count} joints of skin {skin} are named {name:?}; rename them to pose them by name")]
    Ambiguous {
        /// The name asked for.
        name: String,
        /// The skin searched.
        skin: usize,
        /// How many joints have it.
        count: usize,
    },
    /// `@name` names no VRM 1.0 humanoid bone.
    #[error("\"@{name}\" is not a VRM humanoid bone; closest: {}", closest.join(", "))]
    NotABone {
        /// The name after `@`.
        name: String,
        /// The closest bone names, nearest first.
        closest: Vec<String>,
    },
    /// The humanoid bone has no joint in the rig's map.
    #[error("humanoid map: {bone} not found in skin {skin}; name it with --humanoid MAP.toml")]
    Unmapped {
        /// The bone.
        bone: HumanBone,
        /// The skin.
        skin: usize,
    },
    /// The humanoid bone's joint is only a guess (see [`crate::humanoid::Evidence::Guessed`]).
    #[error("humanoid map: {bone} only guessed in skin {skin} (joint {joint:?}); name it with --humanoid MAP.toml")]
    Guessed {
        /// The bone.
        bone: HumanBone,
        /// The skin.
        skin: usize,
        /// The guessed joint's name.
        joint: String,
    },
}

/// How many close names an unknown-name error lists.
const CLOSEST_NAMES: usize = 3;

/// The names of `names` closest to `name`, as unknown-name errors list them.
pub(super) fn closest_hints(name: &str, names: &[&str]) -> Vec<String> {
    closest(name, names, CLOSEST_NAMES)
        .into_iter()
        .map(str::to_string)
        .collect()
}

/// The skeleton index of the joint called `name` in skin `skin`: a node name, or `@bone` for a
/// humanoid bone of the map detected from the skin's names and shape.
pub fn find_joint(rig: &Rig, skin: usize, name: &str) -> Result<usize, JointLookupError> {
    resolve(rig, skin, None, name)
}

/// As [`find_joint`], with `@bone` names looked up in `map` (detected when `None`).
pub(crate) fn resolve(
    rig: &Rig,
    skin: usize,
    map: Option<&HumanoidMap>,
    name: &str,
) -> Result<usize, JointLookupError> {
    Joints::new(rig, skin, map).find(name)
}

/// Names resolved against one skin; the humanoid map, when none is given, is detected on first
/// need (an `@bone` name, or a default that depends on it) and kept.
pub(crate) struct Joints<'a> {
    /// The rig.
    pub rig: &'a Rig,
    /// The skin whose joints names refer to.
    pub skin: usize,
    given: Option<&'a HumanoidMap>,
    detected: std::cell::OnceCell<HumanoidMap>,
}

impl<'a> Joints<'a> {
    /// Names of skin `skin` of `rig`, humanoid bones from `map` (detected when `None`).
    pub fn new(rig: &'a Rig, skin: usize, map: Option<&'a HumanoidMap>) -> Joints<'a> {
        Joints {
            rig,
            skin,
            given: map,
            detected: std::cell::OnceCell::new(),
        }
    }

    /// The humanoid map.
    pub fn map(&self) -> &HumanoidMap {
        match self.given {
            Some(m) => m,
            None => self
                .detected
                .get_or_init(|| detect_humanoid(self.rig, self.skin)),
        }
    }

    /// The skeleton index of the joint `name` names.
    pub fn find(&self, name: &str) -> Result<usize, JointLookupError> {
        match name.strip_prefix('@') {
            Some(bone) => {
                let joint = humanoid_joint(self.map(), self.skin, bone)?;
                match HumanBone::from_name(bone) {
                    // A guess is not good enough to pose by: the user names the joint.
                    Some(b) if self.map().evidence(b) == Some(Evidence::Guessed) => {
                        Err(JointLookupError::Guessed {
                            bone: b,
                            skin: self.skin,
                            joint: self.rig.skeleton.name(joint).to_string(),
                        })
                    }
                    _ => Ok(joint),
                }
            }
            None => node_named(self.rig, self.skin, name),
        }
    }
}

/// The humanoid map of skin `skin` from its joints' names and the skeleton's shape.
pub fn detect_humanoid(rig: &Rig, skin: usize) -> HumanoidMap {
    HumanoidMap::detect(&JointTree::from_skin(rig, skin))
}

/// The joint of humanoid bone `bone` (its VRM 1.0 name, any case) in `map`.
fn humanoid_joint(map: &HumanoidMap, skin: usize, bone: &str) -> Result<usize, JointLookupError> {
    let Some(b) = HumanBone::from_name(bone) else {
        let names: Vec<&str> = HumanBone::ALL.iter().map(|b| b.name()).collect();
        return Err(JointLookupError::NotABone {
            name: bone.to_string(),
            closest: closest(bone, &names, CLOSEST_NAMES)
                .into_iter()
                .map(str::to_string)
                .collect(),
        });
    };
    map.get(b)
        .ok_or(JointLookupError::Unmapped { bone: b, skin })
}

/// The joint of skin `skin` whose node name is `name`.
fn node_named(rig: &Rig, skin: usize, name: &str) -> Result<usize, JointLookupError> {
    let joints = &rig.skins[skin].joints;
    let mut matches = joints
        .iter()
        .copied()
        .filter(|&j| rig.skeleton.name(j) == name);
    match (matches.next(), matches.count()) {
        (Some(one), 0) => Ok(one),
        (Some(_), more) => Err(JointLookupError::Ambiguous {
            name: name.to_string(),
            skin,
            count: more + 1,
        }),
        (None, _) => {
            if (0..rig.skeleton.len()).any(|i| rig.skeleton.name(i) == name) {
                return Err(JointLookupError::NotAJoint {
                    name: name.to_string(),
                    skin,
                });
            }
            let names: Vec<&str> = joints.iter().map(|&j| rig.skeleton.name(j)).collect();
            Err(JointLookupError::Unknown {
                name: name.to_string(),
                skin,
                closest: closest(name, &names, CLOSEST_NAMES)
                    .into_iter()
                    .map(str::to_string)
                    .collect(),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn humanoid_bones_resolve_through_the_map_and_say_why_not() {
        let mut map = HumanoidMap::empty(crate::humanoid::MapSource::File);
        map.set(HumanBone::LeftHand, 7);
        assert_eq!(humanoid_joint(&map, 0, "leftHand"), Ok(7));
        assert_eq!(humanoid_joint(&map, 0, "LEFTHAND"), Ok(7));
        assert_eq!(
            humanoid_joint(&map, 0, "rightHand"),
            Err(JointLookupError::Unmapped {
                bone: HumanBone::RightHand,
                skin: 0
            })
        );
        let e = humanoid_joint(&map, 0, "leftHnd").unwrap_err();
        assert!(
            matches!(&e, JointLookupError::NotABone { closest, .. } if closest[0] == "leftHand"),
            "{e}"
        );
        assert!(
            e.to_string().starts_with("\"@leftHnd\" is not a VRM"),
            "{e}"
        );
    }
}
