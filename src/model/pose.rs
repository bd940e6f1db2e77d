//! Per-call pose state, kept apart from the immutable rig (Pinocchio's Model/Data split).

use glam::Affine3A;

use crate::model::skeleton::Skeleton;
use crate::model::transform::Trs;

/// The local transform of every node of a skeleton, in skeleton order.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// `parent_from_node` for each node.
    pub locals: Vec<Trs>,
}

impl Pose {
    /// The rest pose: every node's own transform from the file.
    pub fn rest(skeleton: &Skeleton) -> Pose {
        Pose {
            locals: skeleton.rest().to_vec(),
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
