//! rigpose poses glTF skinned characters: forward kinematics, skinning, multi-target inverse
//! kinematics ([`ik`]), lossless posed glTF output ([`gltf_io`]), software-rendered previews
//! ([`render`]) and golden-image regression testing ([`diff`], [`check`], [`testing`]).
//!
//! The crate follows a Model/Data split: a [`Rig`] is built once from a file by [`gltf_io`] and
//! never changes; a [`Pose`], [`WorldTransforms`] and solver workspaces hold per-call state;
//! algorithms such as [`forward_kinematics`], [`skin_vertices`] and [`ik::solve`] are plain
//! functions of the two, so one rig can serve many threads.
#![warn(missing_docs)]

#[cfg(test)]
#[path = "../tests/common/approx.rs"]
mod approx;

pub mod atomic;
pub mod check;
pub mod gltf_io;
pub mod ik;
pub mod image;
pub mod inspect;
pub mod model;
pub mod pose_file;
pub mod posing;
pub mod render;
pub mod sample;
pub mod testing;

pub use model::{
    forward_kinematics, forward_kinematics_subtree, skin_vertices, Bounds, MeshInstance, Pose, Rig,
    Skeleton, Skin, SkinnedVertices, Trs, WorldTransforms,
};

/// Displays an error with its causes on one line, `error: cause: cause of the cause`, leaving
/// out a cause whose text the line already holds (some errors repeat their source's message).
#[derive(Debug, Clone, Copy)]
pub struct ErrorChain<'a>(pub &'a (dyn std::error::Error + 'static));

impl std::fmt::Display for ErrorChain<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut line = self.0.to_string();
        let mut cause = self.0.source();
        while let Some(e) = cause {
            let text = e.to_string();
            if !line.contains(&text) {
                line.push_str(": ");
                line.push_str(&text);
            }
            cause = e.source();
        }
        f.write_str(&line.replace('\n', " "))
    }
}
