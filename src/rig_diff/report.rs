//! The result of a rig diff: one list per kind of change (empty when there is none).

use serde::Serialize;

use super::matching::MatchedBy;

/// The difference between two rigs. Empty lists mean "no difference of that kind".
#[derive(Debug, Clone, Serialize)]
pub struct RigDiff {
    /// Whether the rigs are equal within the tolerances.
    pub equal: bool,
    /// The character's size (largest side of A's rest bounds), the unit of relative tolerances.
    pub size: f32,
    /// Joints in A's and B's skin.
    pub joints: [usize; 2],
    /// Joints matched by a means other than their name.
    pub renamed: Vec<Renamed>,
    /// Joints of B with no counterpart in A.
    pub added: Vec<String>,
    /// Joints of A with no counterpart in B.
    pub removed: Vec<String>,
    /// Matched joints whose parent joint changed.
    pub reparented: Vec<Reparented>,
    /// Matched joints whose rest (local) transform changed.
    pub rest: Vec<RestChange>,
    /// Matched joints whose inverse bind matrix changed.
    pub bind: Vec<BindChange>,
    /// Matched joints that stand elsewhere in the rest pose (world position or rotation beyond
    /// tolerance), farthest first: where a rest change shows, on the joint and below it. It
    /// says where the rest changes put the joints and decides nothing on its own.
    pub moved: Vec<JointMove>,
    /// Skinned meshes that could not be paired, or whose bind geometry changed.
    pub meshes: Vec<MeshChange>,
    /// Per-vertex weight changes over the paired meshes.
    pub weights: WeightChanges,
    /// Skinned-vertex (or joint) displacement under poses, when poses were given.
    pub poses: Option<PoseDisplacement>,
}

/// A joint matched by humanoid bone or by place.
#[derive(Debug, Clone, Serialize)]
pub struct Renamed {
    /// Its name in A.
    pub from: String,
    /// Its name in B.
    pub to: String,
    /// How the pair was found.
    pub matched_by: MatchedBy,
}

/// A joint whose parent changed.
#[derive(Debug, Clone, Serialize)]
pub struct Reparented {
    /// The joint (B's name).
    pub joint: String,
    /// Its parent joint in A (A's name), `None` for a root.
    pub from: Option<String>,
    /// Its parent joint in B (B's name).
    pub to: Option<String>,
}

/// A change of a joint's rest transform (relative to its parent node).
#[derive(Debug, Clone, Serialize)]
pub struct RestChange {
    /// The joint (B's name).
    pub joint: String,
    /// How far the rest translation moved, in scene units.
    pub translation: f32,
    /// The angle between the rest rotations, in degrees.
    pub rotation_deg: f32,
    /// The largest change of a scale factor.
    pub scale: f32,
}

/// A joint that stands elsewhere in the rest pose (in world space).
#[derive(Debug, Clone, Serialize)]
pub struct JointMove {
    /// The joint (B's name).
    pub joint: String,
    /// How far its rest world position moved, in scene units.
    pub distance: f32,
    /// The angle between its rest world rotations, in degrees.
    pub rotation_deg: f32,
}

/// A change of a joint's inverse bind matrix.
#[derive(Debug, Clone, Serialize)]
pub struct BindChange {
    /// The joint (B's name).
    pub joint: String,
    /// The largest change of an element of the linear part.
    pub linear: f32,
    /// The change of the translation, in scene units.
    pub translation: f32,
    /// How far A's rest pose is from its bind pose (|world·IBM − I|, translations / size).
    pub bind_error_a: f32,
    /// The same for B.
    pub bind_error_b: f32,
}

/// A skinned mesh that differs beyond its weights.
#[derive(Debug, Clone, Serialize)]
pub struct MeshChange {
    /// The mesh (A's name, or B's when A has none).
    pub mesh: String,
    /// What differs.
    pub problem: String,
}

/// Weight changes over the paired meshes.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WeightChanges {
    /// Vertices compared.
    pub vertices: usize,
    /// Vertices whose weights changed beyond the tolerance.
    pub changed: usize,
    /// The largest change of one weight.
    pub largest: f32,
    /// The joints whose weights changed, most changed vertices first.
    pub joints: Vec<JointWeightChange>,
}

/// The weight changes of one joint.
#[derive(Debug, Clone, Serialize)]
pub struct JointWeightChange {
    /// The joint (B's name, or A's for a removed joint).
    pub joint: String,
    /// Vertices whose weight for this joint changed.
    pub vertices: usize,
    /// The largest change of this joint's weight.
    pub largest: f32,
}

/// How far the two rigs' skinned surfaces move apart under a set of poses.
#[derive(Debug, Clone, Serialize)]
pub struct PoseDisplacement {
    /// Poses applied.
    pub poses: usize,
    /// `"vertices"` when paired meshes were skinned, `"joints"` when only joints compare.
    pub compared: &'static str,
    /// The largest displacement, in scene units.
    pub largest: f32,
    /// Per joint region (vertices are in the region of the joint with their largest weight in
    /// A), the largest displacement and the pose that gives it; regions above tolerance only,
    /// worst first.
    pub regions: Vec<RegionDisplacement>,
}

/// The worst displacement in one joint region.
#[derive(Debug, Clone, Serialize)]
pub struct RegionDisplacement {
    /// The region's joint (A's name).
    pub joint: String,
    /// The largest displacement, in scene units.
    pub displacement: f32,
    /// The pose that gives it.
    pub pose: String,
}
