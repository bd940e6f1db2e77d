//! What a rig diff compares and how strictly, and why it may not run.

use crate::humanoid::HumanoidMap;
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// Tolerances and choices of a rig diff.
#[derive(Debug, Clone)]
pub struct RigDiffOptions {
    /// Skin of A to compare. Default: 0.
    pub skin_a: usize,
    /// Skin of B to compare. Default: 0.
    pub skin_b: usize,
    /// Positions (rest translations, IBM translations, skinned vertices) closer than this
    /// × size are equal. Default: 1e-5.
    pub position_tolerance: f32,
    /// Rotations closer than this many degrees are equal. Default: 0.01.
    pub angle_tolerance_deg: f32,
    /// Scale factors and IBM linear parts closer than this are equal. Default: 1e-5.
    pub linear_tolerance: f32,
    /// Per-vertex weight changes up to this are equal (a re-export that requantises weights to
    /// 8 bits changes them by up to 1/510). Default: 0.002.
    pub weight_tolerance: f32,
    /// Unmatched joints closer than this × size are the same joint renamed. Default: 1e-3.
    pub match_tolerance: f32,
    /// The humanoid map of A's compared skin, which matches joints renamed from one convention
    /// to another by their bone (joints are skeleton node indices, as
    /// [`crate::humanoid_map`] gives them). Default: `None`, detected from the skin's joint
    /// names and shape.
    pub humanoid_a: Option<HumanoidMap>,
    /// The humanoid map of B's compared skin. Default: `None`, detected.
    pub humanoid_b: Option<HumanoidMap>,
}

impl Default for RigDiffOptions {
    fn default() -> Self {
        RigDiffOptions {
            skin_a: 0,
            skin_b: 0,
            position_tolerance: 1e-5,
            angle_tolerance_deg: 0.01,
            linear_tolerance: 1e-5,
            weight_tolerance: 0.002,
            match_tolerance: 1e-3,
            humanoid_a: None,
            humanoid_b: None,
        }
    }
}

impl RigDiffOptions {
    /// The maps given for A and B.
    pub(super) fn maps(&self) -> (Option<&HumanoidMap>, Option<&HumanoidMap>) {
        (self.humanoid_a.as_ref(), self.humanoid_b.as_ref())
    }
}

/// Why two rigs cannot be compared at all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RigDiffError {
    /// A rig has no skin of that index.
    #[error("rig {rig} has no skin {skin} (it has {count})")]
    NoSkin {
        /// `"A"` or `"B"`.
        rig: &'static str,
        /// The requested skin.
        skin: usize,
        /// How many skins the rig has.
        count: usize,
    },
}

/// The character's size: the largest side of `rig`'s rest bounds.
pub(super) fn rest_size(rig: &Rig) -> f32 {
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut world);
    character_size(posed_bounds(rig, &world))
}
