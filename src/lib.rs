//! rigpose poses glTF skinned characters: forward kinematics, skinning, multi-target inverse
//! kinematics ([`ik`]), lossless posed glTF output ([`gltf_io`]), software-rendered previews
//! ([`render`]) and golden-image regression testing ([`diff`], [`check`], [`testing`]); BVH motion
//! files are read, posed by FK and written by [`bvh`].
//!
//! The crate follows a Model/Data split: a [`Rig`] is built once from a file by [`gltf_io`] and
//! never changes; a [`Pose`], [`WorldTransforms`] and solver workspaces hold per-call state;
//! algorithms such as [`forward_kinematics`], [`skin_vertices`] and [`ik::solve`] are plain
//! functions of the two, so one rig can serve many threads.
#![warn(missing_docs)]

pub mod atomic;
pub mod bvh;
pub mod check;
pub mod codec;
pub mod diff;
pub mod gltf_io;
pub mod humanoid;
pub mod ik;
pub mod image_io;
pub mod inspect;
pub mod model;
pub mod pose_file;
pub mod render;
pub mod retarget;
pub mod rig_diff;
pub mod sample;
pub mod snapshot;
pub mod testing;

pub use model::{
    forward_kinematics, forward_kinematics_subtree, skin_vertices, Bounds, MeshInstance, Pose, Rig,
    Skeleton, Skin, SkinnedVertices, Trs, WorldTransforms,
};
