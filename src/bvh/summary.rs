//! What `rigpose inspect FILE.bvh` reports: joints (name, parent, offset, channels, world
//! position at one frame), End Sites, frame count, frame time and duration.
//!
//! The struct serialises to the JSON the issue specifies, `{"frames": N, "frame_time": s,
//! "joints": [{"name", "parent", "offset", "channels", "world_position"}]}`, plus `frame` (the
//! frame the positions are from), `duration` and `end_sites`. End Sites are a list of their own
//! rather than entries of `joints`, so every entry of `joints` is a real, named joint (a tool
//! matching joints by name against another reader, such as Blender's bones, meets no invented
//! names). Positions are in the file's own units and axes.

use serde::Serialize;

use super::channel::Channel;
use super::document::Bvh;
use super::error::FrameOutOfRange;

/// A BVH file's inspection report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Number of frames.
    pub frames: usize,
    /// Seconds between frames.
    pub frame_time: f64,
    /// Time of the last frame in seconds, (frames − 1) × frame time.
    pub duration: f64,
    /// The frame whose world positions are reported (0-based; with no frames, 0 means the rest
    /// pose).
    pub frame: usize,
    /// Every joint in file order.
    pub joints: Vec<JointSummary>,
    /// Every End Site in file order.
    pub end_sites: Vec<EndSiteSummary>,
}

/// One joint of a [`Summary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSummary {
    /// The joint's name.
    pub name: String,
    /// The parent's name; `None` (JSON `null`) for a root.
    pub parent: Option<String>,
    /// `OFFSET`.
    pub offset: [f64; 3],
    /// The channels in written order (`"Zrotation"`, …).
    pub channels: Vec<Channel>,
    /// World position at the summary's frame.
    pub world_position: [f64; 3],
}

/// One End Site of a [`Summary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EndSiteSummary {
    /// The name of the joint that holds it.
    pub parent: String,
    /// `OFFSET`.
    pub offset: [f64; 3],
    /// World position at the summary's frame.
    pub world_position: [f64; 3],
}

impl Bvh {
    /// The report with world positions of frame `frame`. A file without frames reports its rest
    /// pose for frame 0.
    pub fn summary(&self, frame: usize) -> Result<Summary, FrameOutOfRange> {
        let world = if self.frame_count == 0 && frame == 0 {
            self.rest_world()
        } else {
            self.world(frame)?
        };
        let joints = self
            .joints
            .iter()
            .zip(&world.positions)
            .map(|(j, p)| JointSummary {
                name: j.name.clone(),
                parent: j.parent.map(|p| self.joints[p].name.clone()),
                offset: j.offset.to_array(),
                channels: j.channels.clone(),
                world_position: p.to_array(),
            })
            .collect();
        let end_sites = self
            .end_sites
            .iter()
            .zip(&world.end_sites)
            .map(|(e, p)| EndSiteSummary {
                parent: self.joints[e.parent].name.clone(),
                offset: e.offset.to_array(),
                world_position: p.to_array(),
            })
            .collect();
        Ok(Summary {
            frames: self.frame_count,
            frame_time: self.frame_time,
            duration: self.duration(),
            frame,
            joints,
            end_sites,
        })
    }
}
