//! A motion to retarget from: a skeleton with its humanoid map and poses over time, whether it
//! came from a BVH take or from a glTF rig's animation or pose.
//!
//! BVH motion is sampled between frames by interpolating the joints' local transforms
//! (translations linearly, rotations by slerp), so resampling at another rate reads the motion,
//! not the nearest frame. glTF clips are sampled with their own interpolation.

use crate::bvh::{Bvh, BvhSkeleton};
use crate::humanoid::HumanoidMap;
use crate::model::animation::Animation;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Where the poses of a [`Motion`] come from.
#[derive(Debug, Clone, Copy)]
pub enum MotionFrames<'a> {
    /// BVH frames.
    Bvh(&'a Bvh, &'a BvhSkeleton),
    /// A glTF animation of the motion's skeleton.
    Clip(&'a Animation),
    /// One fixed pose.
    Still(&'a Pose),
}

/// A source motion: skeleton, humanoid map (skeleton indices) and frames.
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a> {
    /// The source skeleton (its rest pose is the source's rest).
    pub skeleton: &'a Skeleton,
    /// The source's humanoid map.
    pub map: &'a HumanoidMap,
    /// The frames.
    pub frames: MotionFrames<'a>,
}

impl Motion<'_> {
    /// The source's own key times: BVH frame times, the clip's key times (merged over its
    /// channels), or `[0]` for a still pose.
    pub fn native_times(&self) -> Vec<f32> {
        match self.frames {
            MotionFrames::Bvh(bvh, _) => (0..bvh.frame_count())
                .map(|f| (f as f64 * bvh.frame_time()) as f32)
                .collect(),
            MotionFrames::Clip(clip) => {
                let mut t: Vec<f32> = clip
                    .channels
                    .iter()
                    .flat_map(|c| c.times.iter().copied())
                    .filter(|t| t.is_finite())
                    .collect();
                t.sort_by(f32::total_cmp);
                t.dedup_by(|a, b| (*a - *b).abs() <= 1e-6);
                if t.is_empty() {
                    t.push(0.0);
                }
                t
            }
            MotionFrames::Still(_) => vec![0.0],
        }
    }

    /// The seconds between source frames (BVH), or `None` when the source has no fixed rate.
    pub fn frame_time(&self) -> Option<f32> {
        match self.frames {
            MotionFrames::Bvh(bvh, _) => Some(bvh.frame_time() as f32),
            _ => None,
        }
    }

    /// The source's pose at `time` seconds into `out` (resized to the skeleton).
    pub fn pose_at(&self, time: f32, out: &mut Pose) {
        match self.frames {
            MotionFrames::Bvh(bvh, bs) => bvh.pose_at(bs, time, out),
            MotionFrames::Clip(clip) => {
                *out = Pose::rest(self.skeleton);
                // Times come from native_times or a checked rate: finite.
                let _ = clip.sample_into(time, out);
            }
            MotionFrames::Still(pose) => out.clone_from(pose),
        }
    }
}
