//! A parsed BVH file: the hierarchy (joints, End Sites) and the motion (one row of channel
//! values per frame).
//!
//! Joints are kept in file order, which is depth-first with every parent before its children, so
//! forward kinematics is one forward loop. End Sites are not joints (they have no name and no
//! channels) and live in a list of their own, each naming its joint: they give the direction of
//! the last bone of a chain. The motion is one flat `Vec<f64>`, frame-major, so a frame is a
//! slice and no frame costs an allocation. Every value was checked when the file was read
//! (finite, within ±1e10), so nothing downstream needs to check again.

use glam::DVec3;

use super::channel::{Axis, Channel};
use super::error::FrameOutOfRange;

/// A `ROOT` or `JOINT` of the hierarchy.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) parent: Option<usize>,
    pub(crate) offset: DVec3,
    pub(crate) channels: Vec<Channel>,
    pub(crate) first_channel: usize,
    /// Indices in a frame row of the x, y and z position channels.
    pub(crate) position: Option<[usize; 3]>,
    /// Rotation axes in written order and the indices of their values in a frame row.
    pub(crate) rotation: Option<([Axis; 3], [usize; 3])>,
}

impl Joint {
    /// The name as written (several words are joined with `_`, as Blender's importer does).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The parent joint's index, `None` for a `ROOT`.
    pub fn parent(&self) -> Option<usize> {
        self.parent
    }

    /// `OFFSET`: the joint's rest position in its parent's frame, in the file's units.
    pub fn offset(&self) -> DVec3 {
        self.offset
    }

    /// The joint's channels in written order.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Where the joint's values start in a frame row.
    pub fn first_channel(&self) -> usize {
        self.first_channel
    }

    /// Whether the joint has position channels (then they, not `OFFSET`, place it in a frame).
    pub fn has_position(&self) -> bool {
        self.position.is_some()
    }

    /// The rotation axes in written order, if the joint has rotation channels.
    pub fn rotation_axes(&self) -> Option<[Axis; 3]> {
        self.rotation.map(|(axes, _)| axes)
    }
}

/// An `End Site`: the tip of the last bone of a chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndSite {
    pub(crate) parent: usize,
    pub(crate) offset: DVec3,
}

impl EndSite {
    /// The joint whose block holds the End Site.
    pub fn parent(&self) -> usize {
        self.parent
    }

    /// The tip's position in that joint's frame.
    pub fn offset(&self) -> DVec3 {
        self.offset
    }
}

/// A BVH file: skeleton and motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    pub(crate) joints: Vec<Joint>,
    pub(crate) end_sites: Vec<EndSite>,
    pub(crate) channel_count: usize,
    pub(crate) frame_count: usize,
    pub(crate) frame_time: f64,
    pub(crate) values: Vec<f64>,
}

impl Bvh {
    /// The joints in file order (parents before children).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The End Sites in file order.
    pub fn end_sites(&self) -> &[EndSite] {
        &self.end_sites
    }

    /// The index of the first joint called `name` (exact match).
    pub fn find_joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The indices of the `ROOT` joints.
    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.parent.is_none())
            .map(|(i, _)| i)
    }

    /// The number of values in each frame (all joints' channels).
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    /// The number of frames.
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// Seconds between frames (`Frame Time:`), always positive.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// The time of the last frame, (frames − 1) × frame time, as a clip keyed at the frame times
    /// would report it; 0 without frames.
    pub fn duration(&self) -> f64 {
        self.frame_count.saturating_sub(1) as f64 * self.frame_time
    }

    /// The channel values of frame `frame`, in the order the joints declare their channels
    /// (positions in file units, rotations in degrees).
    pub fn frame(&self, frame: usize) -> Result<&[f64], FrameOutOfRange> {
        if frame >= self.frame_count {
            return Err(FrameOutOfRange {
                frame,
                frames: self.frame_count,
            });
        }
        let n = self.channel_count;
        Ok(&self.values[frame * n..(frame + 1) * n])
    }

    /// The rest position of every joint (`OFFSET`s accumulated, no channel applied), in file
    /// order.
    pub fn rest_positions(&self) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = Vec::with_capacity(self.joints.len());
        for j in &self.joints {
            let base = j.parent.map_or(DVec3::ZERO, |p| out[p]);
            out.push(base + j.offset);
        }
        out
    }

    /// The skeleton's size: the largest side of the box around the rest positions of joints and
    /// End Sites; 1 when that box is a point. Tolerances scale with it.
    pub fn size(&self) -> f64 {
        let rest = self.rest_positions();
        let ends = self.end_sites.iter().map(|e| rest[e.parent] + e.offset);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in rest.iter().copied().chain(ends) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let side = (hi - lo).max_element();
        if side > 0.0 && side.is_finite() {
            side
        } else {
            1.0
        }
    }
}
