//! The runtime model: an immutable [`Rig`](rig::Rig) (skeleton, skins, meshes, animations) and the per-call
//! state algorithms work on ([`Pose`](pose::Pose), [`WorldTransforms`](pose::WorldTransforms)), kept apart as in Pinocchio's
//! Model/Data split. Nothing here knows about file formats.

pub mod animation;
pub mod fk;
pub mod geometry;
pub mod mesh;
pub mod morph;
pub mod pose;
pub mod rig;
pub mod rotation;
pub mod skeleton;
pub mod skin;
pub mod transform;
