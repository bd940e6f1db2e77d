//! A whole motion retargeted onto a rig and written as a glTF animation clip.
//!
//! The target's poses are computed at the chosen times (the source's own frame times, or a
//! fixed rate), then turned into one LINEAR sampler per animated property: a rotation channel
//! for every node whose local rotation changes anywhere in the motion, and a translation
//! channel for the hips. Consecutive rotation keys are put on the same hemisphere (q and −q
//! are the same rotation, but a player interpolating between them would spin the long way), so
//! every player's slerp follows the same path.

use glam::Quat;

use super::motion::Motion;
use super::{RetargetError, RetargetScratch, Retargeter};
use crate::model::animation::{Animation, Channel, Interpolation, Property};
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Rotations closer than this (quaternion components) to their rest value all through the clip
/// get no channel.
const UNCHANGED: f32 = 1e-6;

/// The target poses at `times` (seconds of the source motion).
pub fn retarget_times(
    retargeter: &Retargeter,
    source: &Motion,
    target: &Skeleton,
    times: &[f32],
) -> Result<Vec<Pose>, RetargetError> {
    let mut scratch = RetargetScratch::default();
    let mut source_pose = Pose::rest(source.skeleton);
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        source.pose_at(t, &mut source_pose);
        let mut pose = Pose::rest(target);
        retargeter.retarget_into(
            source.skeleton,
            target,
            &source_pose,
            &mut scratch,
            &mut pose,
        )?;
        out.push(pose);
    }
    Ok(out)
}

/// The clip that plays `poses` at `times` (shifted to start at 0) on `skeleton`: rotation
/// channels for the nodes whose rotation changes, translation for the hips (`hips`).
pub fn clip_from_poses(
    name: &str,
    skeleton: &Skeleton,
    hips: Option<usize>,
    times: &[f32],
    poses: &[Pose],
) -> Animation {
    let t0 = times.first().copied().unwrap_or(0.0);
    let keys: Vec<f32> = times.iter().map(|t| t - t0).collect();
    let rest = skeleton.rest();
    let mut channels = Vec::new();
    for (node, rest) in rest.iter().enumerate() {
        let changes = poses.iter().any(|p| {
            let (a, b) = (p.locals[node].rotation, rest.rotation);
            let (a, b) = (glam::Vec4::from(a), glam::Vec4::from(b));
            (a - b).abs().max_element() > UNCHANGED && (a + b).abs().max_element() > UNCHANGED
        });
        if changes {
            let mut values = Vec::with_capacity(poses.len() * 4);
            let mut previous = Quat::IDENTITY;
            for (k, p) in poses.iter().enumerate() {
                let mut q = p.locals[node].rotation;
                if k > 0 && q.dot(previous) < 0.0 {
                    q = -q;
                }
                previous = q;
                values.extend_from_slice(&q.to_array());
            }
            channels.push(Channel {
                node,
                property: Property::Rotation,
                interpolation: Interpolation::Linear,
                times: keys.clone(),
                values,
            });
        }
    }
    if let Some(h) = hips {
        let values: Vec<f32> = poses
            .iter()
            .flat_map(|p| p.locals[h].translation.to_array())
            .collect();
        channels.push(Channel {
            node: h,
            property: Property::Translation,
            interpolation: Interpolation::Linear,
            times: keys,
            values,
        });
    }
    Animation {
        name: name.to_string(),
        channels,
        // Morph weights are not retargeted: targets are per mesh and rarely shared.
        morph_channels: Vec::new(),
        unsampled_channels: 0,
        unsampled_end: 0.0,
    }
}

/// The most frames one clip is sampled at: an hour at 240 fps is under it, so only a file or a
/// rate that claims more than it holds reaches it.
pub const MAX_SAMPLES: usize = 1_000_000;

/// A sampling that would exceed [`MAX_SAMPLES`] frames.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("sampling {seconds} s at {fps} fps gives more than {MAX_SAMPLES} frames")]
pub struct TooManyFrames {
    /// The length sampled, in seconds.
    pub seconds: f32,
    /// The rate asked for.
    pub fps: f32,
}

/// Times `a, a + 1/fps, …` up to `b` (inclusive, within 1e-4 of a frame), at most
/// [`MAX_SAMPLES`] of them. `fps` must be positive and finite.
pub fn uniform_times(a: f32, b: f32, fps: f32) -> Result<Vec<f32>, TooManyFrames> {
    let frames = ((b - a) as f64 * fps as f64 + 1e-4).floor().max(0.0);
    if frames.is_nan() || frames >= MAX_SAMPLES as f64 {
        return Err(TooManyFrames {
            seconds: b - a,
            fps,
        });
    }
    let step = 1.0 / fps as f64;
    Ok((0..=frames as usize)
        .map(|k| (a as f64 + k as f64 * step) as f32)
        .collect())
}

/// The times to sample `source` at: its own frames within `range` (seconds, inclusive), or a
/// fixed `fps` from the range's start to its end.
pub fn sample_times(
    source: &Motion,
    range: Option<(f32, f32)>,
    fps: Option<f32>,
) -> Result<Vec<f32>, TooManyFrames> {
    let native = source.native_times();
    let first = native.first().copied().unwrap_or(0.0);
    let last = native.last().copied().unwrap_or(0.0);
    let (a, b) = range.unwrap_or((first, last));
    let (a, b) = (a.max(first), b.min(last));
    match fps {
        Some(fps) if fps > 0.0 && fps.is_finite() => uniform_times(a, b, fps),
        _ => Ok(native
            .into_iter()
            .filter(|&t| t >= a - 1e-6 && t <= b + 1e-6)
            .collect()),
    }
}
