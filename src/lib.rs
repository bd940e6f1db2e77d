//! rigpose poses glTF skinned characters: forward kinematics, skinning, multi-target inverse
//! kinematics ([`ik`]), lossless posed glTF output ([`gltf_io`]), software-rendered previews
//! ([`render`]) and golden-image regression testing ([`diff`], [`check`], [`testing`]).
//!
//! The crate follows a Model/Data split: a [`Rig`] is built once from a file by [`gltf_io`] and
//! never changes; a [`Pose`], [`WorldTransforms`] and solver workspaces hold per-call state;
//! algorithms such as [`forward_kinematics`], [`skin_vertices`] and [`ik::solve`] are plain
//! functions of the two, so one rig can serve many threads.
#![warn(missing_docs)]

pub mod animation;
pub mod atomic;
pub mod check;
pub mod diff;
pub mod fk;
pub mod geometry;
pub mod gltf_io;
pub mod ik;
pub mod image_io;
pub mod inspect;
pub mod mesh;
pub mod pose;
pub mod pose_file;
pub mod render;
pub mod rig;
pub mod sample;
pub mod skeleton;
pub mod skin;
pub mod testing;
pub mod transform;

pub use fk::{forward_kinematics, forward_kinematics_subtree};
pub use pose::{Pose, WorldTransforms};
pub use rig::{Bounds, MeshInstance, Rig};
pub use skeleton::Skeleton;
pub use skin::{skin_vertices, Skin, SkinnedVertices};
pub use transform::Trs;
