//! The runtime model: an immutable [`Rig`] (skeleton, skins, meshes, animations) and the per-call
//! state algorithms work on ([`Pose`], [`WorldTransforms`]), kept apart as in Pinocchio's
//! Model/Data split. Nothing here knows about file formats.

pub mod animation;
pub mod fk;
pub mod geometry;
pub mod mesh;
pub mod pose;
pub mod rig;
pub mod rotation;
pub mod skeleton;
pub mod skin;
pub mod transform;

pub use fk::{forward_kinematics, forward_kinematics_subtree};
pub use pose::{Pose, WorldTransforms};
pub use rig::{Bounds, MeshInstance, Rig};
pub use skeleton::Skeleton;
pub use skin::{skin_vertices, Skin, SkinnedVertices};
pub use transform::Trs;
