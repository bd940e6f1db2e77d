//! Per-call pose state, kept apart from the immutable rig (Pinocchio's Model/Data split).

use glam::{Affine3A, Vec3, Vec3A};

use crate::model::morph::MorphWeights;
use crate::model::skeleton::Skeleton;
use crate::model::transform::Trs;

/// The local transform of every node of a skeleton, in skeleton order, and the morph weights
/// the pose sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// `parent_from_node` for each node.
    pub locals: Vec<Trs>,
    /// Morph weights of the nodes the pose sets them for; every other node keeps the file's
    /// (see [`crate::Rig::morph_weights`]).
    pub morphs: MorphWeights,
}

impl Pose {
    /// The rest pose: every node's own transform from the file, the file's morph weights.
    pub fn rest(skeleton: &Skeleton) -> Pose {
        Pose::from_locals(skeleton.rest().to_vec())
    }

    /// A pose of these local transforms, with the file's morph weights.
    pub fn from_locals(locals: Vec<Trs>) -> Pose {
        Pose {
            locals,
            morphs: MorphWeights::new(),
        }
    }

    /// The nodes whose local transform differs from the rest pose, in skeleton order.
    pub fn moved_nodes<'a>(&'a self, skeleton: &'a Skeleton) -> impl Iterator<Item = usize> + 'a {
        self.locals
            .iter()
            .zip(skeleton.rest())
            .enumerate()
            .filter(|(_, (a, b))| a != b)
            .map(|(i, _)| i)
    }
}

/// World transforms (`scene_from_node`) of every node, the output of forward kinematics.
#[derive(Debug, Clone)]
pub struct WorldTransforms {
    /// `scene_from_node` for each node, in skeleton order.
    pub matrices: Vec<Affine3A>,
}

impl WorldTransforms {
    /// Storage for `skeleton`, filled with identities.
    pub fn new(skeleton: &Skeleton) -> WorldTransforms {
        WorldTransforms {
            matrices: vec![Affine3A::IDENTITY; skeleton.len()],
        }
    }
}

/// A linear map whose determinant is at most this (in absolute value) counts as singular: it has
/// no usable inverse.
pub const SINGULAR_DETERMINANT: f32 = 1e-20;

impl WorldTransforms {
    /// `offset`, a vector in world space, expressed in the frame of `node`'s parent (the frame of
    /// the node's local translation); `None` when the parent's transform is singular.
    pub fn offset_in_parent_frame(
        &self,
        skeleton: &Skeleton,
        node: usize,
        offset: Vec3,
    ) -> Option<Vec3> {
        match skeleton.parent(node) {
            None => Some(offset),
            Some(p) => {
                let m = self.matrices[p].matrix3;
                (m.determinant().abs() > SINGULAR_DETERMINANT)
                    .then(|| Vec3::from(m.inverse() * Vec3A::from(offset)))
            }
        }
    }
}
