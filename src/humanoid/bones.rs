//! The humanoid vocabulary: the VRM 1.0 humanoid bone names.
//!
//! VRM 1.0 (`VRMC_vrm`, humanoid section) is the one published, widely used list of humanoid bones
//! with a fixed hierarchy; Unity's Mecanim uses the same set. Using it as rigpose's vocabulary
//! means a pose written against `@leftUpperArm` works on every rig whose map can be found, and a
//! VRM file's own map needs no translation.

use std::fmt;

macro_rules! human_bones {
    ($( $variant:ident = $name:literal, parent: $parent:expr, required: $req:literal; )*) => {
        /// One bone of the VRM 1.0 humanoid.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum HumanBone {
            $(
                #[doc = concat!("`", $name, "`")]
                $variant,
            )*
        }

        impl HumanBone {
            /// Every bone, parents before children.
            pub const ALL: &'static [HumanBone] = &[$(HumanBone::$variant),*];

            /// The VRM 1.0 name (`leftUpperArm`).
            pub fn name(self) -> &'static str {
                match self { $(HumanBone::$variant => $name),* }
            }

            /// The bone's parent in the VRM humanoid hierarchy (`None` for `hips`). An optional
            /// parent that a rig lacks is skipped over by [`HumanBone::mapped_parent`]-style
            /// walks in callers.
            pub fn parent(self) -> Option<HumanBone> {
                match self { $(HumanBone::$variant => $parent),* }
            }

            /// Whether VRM 1.0 requires the bone (15 bones: hips, spine, head, and the upper
            /// and lower arms and legs, hands and feet).
            pub fn required(self) -> bool {
                match self { $(HumanBone::$variant => $req),* }
            }
        }
    };
}

use HumanBone as B;

human_bones! {
    Hips = "hips", parent: None, required: true;
    Spine = "spine", parent: Some(B::Hips), required: true;
    Chest = "chest", parent: Some(B::Spine), required: false;
    UpperChest = "upperChest", parent: Some(B::Chest), required: false;
    Neck = "neck", parent: Some(B::UpperChest), required: false;
    Head = "head", parent: Some(B::Neck), required: true;
    LeftEye = "leftEye", parent: Some(B::Head), required: false;
    RightEye = "rightEye", parent: Some(B::Head), required: false;
    Jaw = "jaw", parent: Some(B::Head), required: false;
    LeftUpperLeg = "leftUpperLeg", parent: Some(B::Hips), required: true;
    LeftLowerLeg = "leftLowerLeg", parent: Some(B::LeftUpperLeg), required: true;
    LeftFoot = "leftFoot", parent: Some(B::LeftLowerLeg), required: true;
    LeftToes = "leftToes", parent: Some(B::LeftFoot), required: false;
    RightUpperLeg = "rightUpperLeg", parent: Some(B::Hips), required: true;
    RightLowerLeg = "rightLowerLeg", parent: Some(B::RightUpperLeg), required: true;
    RightFoot = "rightFoot", parent: Some(B::RightLowerLeg), required: true;
    RightToes = "rightToes", parent: Some(B::RightFoot), required: false;
    LeftShoulder = "leftShoulder", parent: Some(B::UpperChest), required: false;
    LeftUpperArm = "leftUpperArm", parent: Some(B::LeftShoulder), required: true;
    LeftLowerArm = "leftLowerArm", parent: Some(B::LeftUpperArm), required: true;
    LeftHand = "leftHand", parent: Some(B::LeftLowerArm), required: true;
    RightShoulder = "rightShoulder", parent: Some(B::UpperChest), required: false;
    RightUpperArm = "rightUpperArm", parent: Some(B::RightShoulder), required: true;
    RightLowerArm = "rightLowerArm", parent: Some(B::RightUpperArm), required: true;
    RightHand = "rightHand", parent: Some(B::RightLowerArm), required: true;
    LeftThumbMetacarpal = "leftThumbMetacarpal", parent: Some(B::LeftHand), required: false;
    LeftThumbProximal = "leftThumbProximal", parent: Some(B::LeftThumbMetacarpal), required: false;
    LeftThumbDistal = "leftThumbDistal", parent: Some(B::LeftThumbProximal), required: false;
    LeftIndexProximal = "leftIndexProximal", parent: Some(B::LeftHand), required: false;
    LeftIndexIntermediate = "leftIndexIntermediate", parent: Some(B::LeftIndexProximal), required: false;
    LeftIndexDistal = "leftIndexDistal", parent: Some(B::LeftIndexIntermediate), required: false;
    LeftMiddleProximal = "leftMiddleProximal", parent: Some(B::LeftHand), required: false;
    LeftMiddleIntermediate = "leftMiddleIntermediate", parent: Some(B::LeftMiddleProximal), required: false;
    LeftMiddleDistal = "leftMiddleDistal", parent: Some(B::LeftMiddleIntermediate), required: false;
    LeftRingProximal = "leftRingProximal", parent: Some(B::LeftHand), required: false;
    LeftRingIntermediate = "leftRingIntermediate", parent: Some(B::LeftRingProximal), required: false;
    LeftRingDistal = "leftRingDistal", parent: Some(B::LeftRingIntermediate), required: false;
    LeftLittleProximal = "leftLittleProximal", parent: Some(B::LeftHand), required: false;
    LeftLittleIntermediate = "leftLittleIntermediate", parent: Some(B::LeftLittleProximal), required: false;
    LeftLittleDistal = "leftLittleDistal", parent: Some(B::LeftLittleIntermediate), required: false;
    RightThumbMetacarpal = "rightThumbMetacarpal", parent: Some(B::RightHand), required: false;
    RightThumbProximal = "rightThumbProximal", parent: Some(B::RightThumbMetacarpal), required: false;
    RightThumbDistal = "rightThumbDistal", parent: Some(B::RightThumbProximal), required: false;
    RightIndexProximal = "rightIndexProximal", parent: Some(B::RightHand), required: false;
    RightIndexIntermediate = "rightIndexIntermediate", parent: Some(B::RightIndexProximal), required: false;
    RightIndexDistal = "rightIndexDistal", parent: Some(B::RightIndexIntermediate), required: false;
    RightMiddleProximal = "rightMiddleProximal", parent: Some(B::RightHand), required: false;
    RightMiddleIntermediate = "rightMiddleIntermediate", parent: Some(B::RightMiddleProximal), required: false;
    RightMiddleDistal = "rightMiddleDistal", parent: Some(B::RightMiddleIntermediate), required: false;
    RightRingProximal = "rightRingProximal", parent: Some(B::RightHand), required: false;
    RightRingIntermediate = "rightRingIntermediate", parent: Some(B::RightRingProximal), required: false;
    RightRingDistal = "rightRingDistal", parent: Some(B::RightRingIntermediate), required: false;
    RightLittleProximal = "rightLittleProximal", parent: Some(B::RightHand), required: false;
    RightLittleIntermediate = "rightLittleIntermediate", parent: Some(B::RightLittleProximal), required: false;
    RightLittleDistal = "rightLittleDistal", parent: Some(B::RightLittleIntermediate), required: false;
}

/// Which side of the body a bone is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The character's left (+X for a glTF character facing +Z).
    Left,
    /// The character's right.
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// A finger of the VRM hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Finger {
    /// Thumb: metacarpal, proximal, distal.
    Thumb,
    /// Index finger.
    Index,
    /// Middle finger.
    Middle,
    /// Ring finger.
    Ring,
    /// Little finger (pinky).
    Little,
}

impl Finger {
    /// Every finger.
    pub const ALL: [Finger; 5] = [
        Finger::Thumb,
        Finger::Index,
        Finger::Middle,
        Finger::Ring,
        Finger::Little,
    ];
}

impl HumanBone {
    /// Looks a bone up by its VRM 1.0 name (exact, case-sensitive as VRM writes it; a
    /// case-insensitive match is accepted too, since users type these).
    pub fn from_name(name: &str) -> Option<HumanBone> {
        HumanBone::ALL
            .iter()
            .copied()
            .find(|b| b.name() == name)
            .or_else(|| {
                HumanBone::ALL
                    .iter()
                    .copied()
                    .find(|b| b.name().eq_ignore_ascii_case(name))
            })
    }

    /// The side of a limb bone; `None` for the centre line (hips, spine, neck, head, jaw).
    pub fn side(self) -> Option<Side> {
        let n = self.name();
        if n.starts_with("left") {
            Some(Side::Left)
        } else if n.starts_with("right") {
            Some(Side::Right)
        } else {
            None
        }
    }

    /// The same bone on the other side (`leftHand` ↔ `rightHand`); centre bones map to
    /// themselves.
    pub fn mirror(self) -> HumanBone {
        let n = self.name();
        let other = if let Some(rest) = n.strip_prefix("left") {
            format!("right{rest}")
        } else if let Some(rest) = n.strip_prefix("right") {
            format!("left{rest}")
        } else {
            return self;
        };
        HumanBone::from_name(&other).unwrap_or(self)
    }

    /// The sided bone for a limb part: `sided(Side::Left, Limb::UpperArm)`.
    pub fn limb(side: Side, limb: Limb) -> HumanBone {
        use Limb as L;
        match (side, limb) {
            (Side::Left, L::Shoulder) => B::LeftShoulder,
            (Side::Left, L::UpperArm) => B::LeftUpperArm,
            (Side::Left, L::LowerArm) => B::LeftLowerArm,
            (Side::Left, L::Hand) => B::LeftHand,
            (Side::Left, L::UpperLeg) => B::LeftUpperLeg,
            (Side::Left, L::LowerLeg) => B::LeftLowerLeg,
            (Side::Left, L::Foot) => B::LeftFoot,
            (Side::Left, L::Toes) => B::LeftToes,
            (Side::Left, L::Eye) => B::LeftEye,
            (Side::Right, L::Shoulder) => B::RightShoulder,
            (Side::Right, L::UpperArm) => B::RightUpperArm,
            (Side::Right, L::LowerArm) => B::RightLowerArm,
            (Side::Right, L::Hand) => B::RightHand,
            (Side::Right, L::UpperLeg) => B::RightUpperLeg,
            (Side::Right, L::LowerLeg) => B::RightLowerLeg,
            (Side::Right, L::Foot) => B::RightFoot,
            (Side::Right, L::Toes) => B::RightToes,
            (Side::Right, L::Eye) => B::RightEye,
        }
    }

    /// The `segment`-th bone (0, 1, 2 from the hand outwards) of a finger.
    pub fn finger(side: Side, finger: Finger, segment: usize) -> Option<HumanBone> {
        let side = match side {
            Side::Left => "left",
            Side::Right => "right",
        };
        let (name, parts): (&str, [&str; 3]) = match finger {
            Finger::Thumb => ("Thumb", ["Metacarpal", "Proximal", "Distal"]),
            Finger::Index => ("Index", ["Proximal", "Intermediate", "Distal"]),
            Finger::Middle => ("Middle", ["Proximal", "Intermediate", "Distal"]),
            Finger::Ring => ("Ring", ["Proximal", "Intermediate", "Distal"]),
            Finger::Little => ("Little", ["Proximal", "Intermediate", "Distal"]),
        };
        let part = parts.get(segment)?;
        HumanBone::from_name(&format!("{side}{name}{part}"))
    }
}

/// A sided part of a limb (or the eyes), the unit name detection works with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Limb {
    /// Clavicle / collar bone.
    Shoulder,
    /// Humerus.
    UpperArm,
    /// Forearm.
    LowerArm,
    /// Wrist / hand.
    Hand,
    /// Thigh.
    UpperLeg,
    /// Shin / calf.
    LowerLeg,
    /// Ankle / foot.
    Foot,
    /// Toes / ball of the foot.
    Toes,
    /// Eye.
    Eye,
}

impl fmt::Display for HumanBone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vocabulary_is_vrm_1_0() {
        assert_eq!(HumanBone::ALL.len(), 55, "VRM 1.0 lists 55 humanoid bones");
        let required: Vec<&str> = HumanBone::ALL
            .iter()
            .filter(|b| b.required())
            .map(|b| b.name())
            .collect();
        assert_eq!(required.len(), 15, "{required:?}");
        for b in HumanBone::ALL {
            assert_eq!(HumanBone::from_name(b.name()), Some(*b));
            assert_eq!(b.mirror().mirror(), *b);
            if let Some(p) = b.parent() {
                let (pi, bi) = (
                    HumanBone::ALL.iter().position(|x| *x == p).unwrap(),
                    HumanBone::ALL.iter().position(|x| x == b).unwrap(),
                );
                assert!(pi < bi, "{p} is listed before its child {b}");
            }
        }
        assert_eq!(HumanBone::LeftHand.mirror(), HumanBone::RightHand);
        assert_eq!(HumanBone::Spine.mirror(), HumanBone::Spine);
        assert_eq!(HumanBone::from_name("LEFTHAND"), Some(HumanBone::LeftHand));
        assert_eq!(
            HumanBone::finger(Side::Right, Finger::Thumb, 0),
            Some(HumanBone::RightThumbMetacarpal)
        );
        assert_eq!(HumanBone::finger(Side::Left, Finger::Ring, 3), None);
    }
}

/// What settled one bone of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Evidence {
    /// The joint's name says it (`LeftForeArm`, `J_Bip_C_Head`, `Bip01 Pelvis`).
    #[serde(rename = "name")]
    Name,
    /// The skeleton's structure: the joint where the legs and the spine meet, the chain above
    /// it that carries the arms and reaches highest, the mirror-symmetric limb chains.
    #[serde(rename = "shape")]
    Shape,
    /// A guess: the joint sits where the bone would (next to named neighbours, or below a
    /// single leg), and nothing else says so.
    #[serde(rename = "guessed")]
    Guessed,
    /// The file's VRM humanoid section.
    #[serde(rename = "vrm")]
    Vrm,
    /// The user's map file.
    #[serde(rename = "map file")]
    MapFile,
}

impl Evidence {
    /// The name used in reports (`"name"`, `"shape"`, `"guessed"`, `"vrm"`, `"map file"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Evidence::Name => "name",
            Evidence::Shape => "shape",
            Evidence::Guessed => "guessed",
            Evidence::Vrm => "vrm",
            Evidence::MapFile => "map file",
        }
    }

    /// Whether the bone was settled by structure (shape or guess) rather than by a name, the
    /// VRM section or a map file.
    pub fn is_structural(self) -> bool {
        matches!(self, Evidence::Shape | Evidence::Guessed)
    }
}
