//! Forward kinematics of a BVH frame, in the file's own units and axes.
//!
//! The course's recursion, in `f64`: Q_i = Q_parent·R_i and p_i = p_parent + Q_parent·l_i, where
//! R_i is the product of the joint's rotation channels in the order written (intrinsic, degrees:
//! `Zrotation Yrotation Xrotation` gives R = Rz·Ry·Rx) and l_i is the joint's translation:
//! its `OFFSET`, or its position channels when it has them. Position channels replace the
//! offset for every joint that has them, roots and non-roots alike, which is what Blender's
//! importer computes: it keys `location = channels − OFFSET` in the bone's rest frame, so the
//! posed head lands at p_parent + Q_parent·channels. A root's world position is thus its position
//! channels (or its `OFFSET` if it has none). An End Site sits at p_joint + Q_joint·offset.

use glam::{DQuat, DVec3};

use super::document::Bvh;
use super::error::FrameOutOfRange;

/// World positions and rotations of one frame (or of the rest pose).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BvhWorld {
    /// World position of each joint, in file order.
    pub positions: Vec<DVec3>,
    /// World rotation Q_i of each joint, in file order.
    pub rotations: Vec<DQuat>,
    /// World position of each End Site, in file order.
    pub end_sites: Vec<DVec3>,
}

impl Bvh {
    /// The joint's local rotation R_i in frame row `row` (identity without rotation channels).
    #[inline]
    pub fn local_rotation(&self, joint: usize, row: &[f64]) -> DQuat {
        match self.joints[joint].rotation {
            Some((axes, index)) => {
                axes[0].rotation(row[index[0]])
                    * axes[1].rotation(row[index[1]])
                    * axes[2].rotation(row[index[2]])
            }
            None => DQuat::IDENTITY,
        }
    }

    /// The joint's translation l_i in frame row `row`: its position channels, or its `OFFSET`.
    #[inline]
    pub fn local_translation(&self, joint: usize, row: &[f64]) -> DVec3 {
        let j = &self.joints[joint];
        match j.position {
            Some([x, y, z]) => DVec3::new(row[x], row[y], row[z]),
            None => j.offset,
        }
    }

    /// Forward kinematics of frame `frame` into `out` (resized as needed, so a reused `out`
    /// allocates nothing).
    pub fn world_into(&self, frame: usize, out: &mut BvhWorld) -> Result<(), FrameOutOfRange> {
        let row = self.frame(frame)?;
        self.fk(Some(row), out);
        Ok(())
    }

    /// Forward kinematics of frame `frame`.
    pub fn world(&self, frame: usize) -> Result<BvhWorld, FrameOutOfRange> {
        let mut out = BvhWorld::default();
        self.world_into(frame, &mut out)?;
        Ok(out)
    }

    /// The rest pose: `OFFSET`s only, every rotation the identity (what Blender's importer builds
    /// its armature from).
    pub fn rest_world(&self) -> BvhWorld {
        let mut out = BvhWorld::default();
        self.fk(None, &mut out);
        out
    }

    /// World position of every joint in frame `frame`, in file order.
    pub fn world_positions(&self, frame: usize) -> Result<Vec<DVec3>, FrameOutOfRange> {
        Ok(self.world(frame)?.positions)
    }

    /// World rotation Q_i of every joint in frame `frame`, in file order.
    pub fn world_rotations(&self, frame: usize) -> Result<Vec<DQuat>, FrameOutOfRange> {
        Ok(self.world(frame)?.rotations)
    }

    /// World position of every End Site in frame `frame`, in file order.
    pub fn end_site_positions(&self, frame: usize) -> Result<Vec<DVec3>, FrameOutOfRange> {
        Ok(self.world(frame)?.end_sites)
    }

    fn fk(&self, row: Option<&[f64]>, out: &mut BvhWorld) {
        let n = self.joints.len();
        out.positions.resize(n, DVec3::ZERO);
        out.rotations.resize(n, DQuat::IDENTITY);
        for (i, j) in self.joints.iter().enumerate() {
            let (l, r) = match row {
                Some(row) => (self.local_translation(i, row), self.local_rotation(i, row)),
                None => (j.offset, DQuat::IDENTITY),
            };
            // Parents precede children, so the parent's entries are final.
            let (p, q) = match j.parent {
                Some(parent) => {
                    let qp = out.rotations[parent];
                    (out.positions[parent] + qp * l, qp * r)
                }
                None => (l, r),
            };
            out.positions[i] = p;
            out.rotations[i] = q;
        }
        out.end_sites.clear();
        out.end_sites.extend(
            self.end_sites
                .iter()
                .map(|e| out.positions[e.parent] + out.rotations[e.parent] * e.offset),
        );
    }
}
