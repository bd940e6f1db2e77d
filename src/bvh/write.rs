//! Writing BVH: a skeleton's joints and a sequence of poses as a `HIERARCHY` and a `MOTION`.
//!
//! The BVH lives in scene space. Its rest pose (all channels zero) has every joint at its rest
//! world position with the identity world rotation, so each `OFFSET` is the rest world position
//! of the joint minus that of its BVH parent, in scene units. In a frame, a joint's world
//! rotation Q_j is its world transform's change from rest, W_j(pose)·W_j(rest)⁻¹ (its linear
//! part, made orthonormal), and its rotation channels hold R_j = Q_parent⁻¹·Q_j as Euler angles
//! in the chosen order. Then p_child = p_j + Q_j·OFFSET_child reproduces the pose's world
//! positions exactly whenever the pose moves joints rigidly.
//!
//! Only the given joints (a skin's joints) become BVH joints; a joint's BVH parent is its nearest
//! ancestor among them, and joints without one become `ROOT`s. Nodes between joints (and above
//! the roots) are folded in: their rest translation, rotation and scale are all part of the rest
//! world positions the offsets come from, so the written positions are in scene space whatever
//! those nodes carry. What a BVH cannot hold is reported rather than hidden: a scale or shear in
//! a pose's world transforms (non-uniform scale on an ancestor, scale keys), or a translation of
//! a non-root joint away from its rest offset with only root position channels. The writer reads
//! its own output back, runs FK and reports the worst joint position error
//! ([`WrittenBvh::max_position_error`]); [`PositionChannels::All`] removes the second cause.
//!
//! Leaves get an `End Site` that continues the bone into the leaf by half its length (the
//! nearest non-zero bone above it, if the leaf's own bone has zero length); a leaf with no such
//! bone above it (a lone root) gets a zero End Site.
//!
//! World transforms are computed here in `f64` (the model's T·R·S recursion), so the file's
//! precision is not limited by `f32` rounding accumulated down a long chain. Numbers are written
//! with a fixed number of decimals and trailing zeros dropped: positions
//! and offsets with enough decimals that rounding moves a point by less than 1e-7 × the
//! skeleton's size, angles with 6 decimals of a degree. Euler angles are unwrapped from frame to
//! frame (multiples of 360° added) so curves stay continuous. Output is deterministic: same
//! inputs, same bytes.

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::Path;

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::channel::RotationOrder;
use super::error::{BvhError, MAX_ABS_VALUE};
use super::fk::BvhWorld;
use crate::model::pose::Pose;
use crate::model::skeleton::Skeleton;

/// Which joints get position channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PositionChannels {
    /// Only the roots (`CHANNELS 6`); other joints get rotations only (`CHANNELS 3`), as in CMU
    /// files. A non-root joint translated away from its rest offset cannot be reproduced.
    #[default]
    Roots,
    /// Every joint (`CHANNELS 6`): exact positions for poses that translate any joint.
    All,
    /// The roots, and every joint whose offset from its parent changes in some pose (a hips
    /// joint below a root, an animated prop): exact positions, and `CHANNELS 3` wherever a
    /// joint only turns.
    Moving,
}

/// How [`write()`] lays the file out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WriteOptions {
    /// The rotation channel order of every joint (default `ZXY`, as CMU).
    pub order: RotationOrder,
    /// Which joints get position channels (default the roots).
    pub position_channels: PositionChannels,
}

/// A written BVH file and what it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenBvh {
    /// The file's text.
    pub text: String,
    /// The skeleton node of each BVH joint, in file order.
    pub joints: Vec<usize>,
    /// The name written for each BVH joint (whitespace and braces become `_`, empty names
    /// `joint<node>`, repeated names get a `_2`, `_3`, … suffix).
    pub names: Vec<String>,
    /// The skeleton's size in scene units: the largest side of the box around the joints' rest
    /// positions (1 if that box is a point).
    pub size: f64,
    /// The worst distance, over all joints and frames, between a joint's world position in the
    /// poses and in the written file read back by [`parse`](super::parse) and FK.
    pub max_position_error: f64,
}

/// Why a skeleton and poses cannot be written as BVH.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// No joints were given.
    #[error("no joints to write")]
    NoJoints,
    /// A joint index past the skeleton's nodes.
    #[error("joint {joint} is not a node of the skeleton ({nodes} nodes)")]
    JointOutOfRange {
        /// The index given.
        joint: usize,
        /// The skeleton's node count.
        nodes: usize,
    },
    /// The same joint twice.
    #[error("joint {joint} is listed twice")]
    RepeatedJoint {
        /// The node index.
        joint: usize,
    },
    /// A pose for another skeleton.
    #[error("pose {pose} has {found} nodes, the skeleton {expected}")]
    PoseLength {
        /// Index of the pose.
        pose: usize,
        /// Its node count.
        found: usize,
        /// The skeleton's node count.
        expected: usize,
    },
    /// The frame time is not a positive number of seconds.
    #[error("the frame time must be positive and at most 1e10 s, got {0}")]
    BadFrameTime(f64),
    /// A joint whose rest world transform cannot be inverted (zero scale).
    #[error(
        "joint `{joint}` has a degenerate rest transform (zero scale): its rotation is undefined"
    )]
    DegenerateRest {
        /// The joint's name.
        joint: String,
    },
    /// The rest pose puts a joint, or its offset from its parent, beyond ±1e10 (or at a
    /// non-finite place).
    #[error("the rest pose puts joint `{joint}` out of range (non-finite or beyond ±1e10)")]
    RestOutOfRange {
        /// The joint's name.
        joint: String,
    },
    /// A pose puts a joint at a non-finite or too large (beyond ±1e10) place.
    #[error("pose {pose} puts joint `{joint}` out of range (non-finite or beyond ±1e10)")]
    OutOfRange {
        /// Index of the pose.
        pose: usize,
        /// The joint's name.
        joint: String,
    },
    /// The written text failed to read back (a bug in the writer).
    #[error("the written BVH does not read back: {0}")]
    Reread(#[source] BvhError),
}

/// Deepest indentation written: deeper joints stay at this indent, so a hierarchy thousands of
/// levels deep does not make the file grow with the square of its depth.
const MAX_INDENT: usize = 64;

/// Writes `poses` (one frame each, possibly none) of `skeleton`'s `joints` as BVH text, one frame
/// every `frame_time` seconds.
pub fn write(
    skeleton: &Skeleton,
    joints: &[usize],
    poses: &[Pose],
    frame_time: f64,
    options: &WriteOptions,
) -> Result<WrittenBvh, WriteError> {
    if !(frame_time > 0.0 && frame_time <= MAX_ABS_VALUE) {
        return Err(WriteError::BadFrameTime(frame_time));
    }
    let layout = Layout::new(skeleton, joints)?;
    for (i, p) in poses.iter().enumerate() {
        if p.locals.len() != skeleton.len() {
            return Err(WriteError::PoseLength {
                pose: i,
                found: p.locals.len(),
                expected: skeleton.len(),
            });
        }
    }
    let n = layout.nodes.len();
    let names = joint_names(skeleton, &layout.nodes);

    // Rest: world positions, and the inverse linear part each pose's change is measured from.
    let mut world = Vec::new();
    world_f64(skeleton, &Pose::rest(skeleton), &mut world);
    let mut rest_pos = Vec::with_capacity(n);
    let mut rest_inv = Vec::with_capacity(n);
    for (k, &node) in layout.nodes.iter().enumerate() {
        let m = world[node];
        let lin = m.matrix3;
        let det = lin.determinant();
        let p = m.translation;
        if !(det.is_finite() && det.abs() > 1e-30) {
            return Err(WriteError::DegenerateRest {
                joint: names[k].clone(),
            });
        }
        if !in_range(p) {
            return Err(WriteError::RestOutOfRange {
                joint: names[k].clone(),
            });
        }
        rest_pos.push(p);
        rest_inv.push(lin.inverse());
    }
    let offsets: Vec<DVec3> = (0..n)
        .map(|k| match layout.parent[k] {
            Some(p) => rest_pos[k] - rest_pos[p],
            None => rest_pos[k],
        })
        .collect();
    if let Some(k) = (0..n).find(|&k| !in_range(offsets[k])) {
        return Err(WriteError::RestOutOfRange {
            joint: names[k].clone(),
        });
    }
    let size = box_size(&rest_pos);
    let decimals = position_decimals(size);

    // Each joint's local translation and Euler angles in every frame, then the channels.
    let mut translations: Vec<DVec3> = Vec::with_capacity(n * poses.len());
    let mut all_angles: Vec<[f64; 3]> = Vec::with_capacity(n * poses.len());
    let mut targets: Vec<DVec3> = Vec::with_capacity(n * poses.len());
    let mut q = vec![DQuat::IDENTITY; n];
    let mut previous: Vec<[f64; 3]> = vec![[0.0; 3]; n];
    for (f, pose) in poses.iter().enumerate() {
        world_f64(skeleton, pose, &mut world);
        for (k, &node) in layout.nodes.iter().enumerate() {
            let m = world[node];
            let p = m.translation;
            let change = m.matrix3 * rest_inv[k];
            let Some(qk) = closest_rotation(&change) else {
                return Err(WriteError::OutOfRange {
                    pose: f,
                    joint: names[k].clone(),
                });
            };
            if !in_range(p) {
                return Err(WriteError::OutOfRange {
                    pose: f,
                    joint: names[k].clone(),
                });
            }
            q[k] = qk;
            targets.push(p);
            let (qp, pp) = match layout.parent[k] {
                Some(parent) => (q[parent], targets[f * n + parent]),
                None => (DQuat::IDENTITY, DVec3::ZERO),
            };
            let t = qp.inverse() * (p - pp);
            if !in_range(t) {
                return Err(WriteError::OutOfRange {
                    pose: f,
                    joint: names[k].clone(),
                });
            }
            translations.push(t);
            let local = qp.inverse() * qk;
            let (a, b, c) = local.to_euler(options.order.euler());
            let mut angles = [a.to_degrees(), b.to_degrees(), c.to_degrees()];
            if f > 0 {
                for (angle, prev) in angles.iter_mut().zip(previous[k]) {
                    *angle += 360.0 * ((prev - *angle) / 360.0).round();
                }
            }
            if !angles
                .iter()
                .all(|a| a.is_finite() && a.abs() <= MAX_ABS_VALUE)
            {
                return Err(WriteError::OutOfRange {
                    pose: f,
                    joint: names[k].clone(),
                });
            }
            previous[k] = angles;
            all_angles.push(angles);
        }
    }
    // A joint moves when its offset changes by more than the numbers' own rounding.
    let still = 10f64.powi(-(decimals as i32));
    let with_position: Vec<bool> = (0..n)
        .map(|k| {
            layout.parent[k].is_none()
                || match options.position_channels {
                    PositionChannels::Roots => false,
                    PositionChannels::All => true,
                    PositionChannels::Moving => (0..poses.len()).any(|f| {
                        (translations[f * n + k] - offsets[k]).abs().max_element() > still
                    }),
                }
        })
        .collect();
    let channel_count: usize = with_position.iter().map(|&p| if p { 6 } else { 3 }).sum();
    let mut values: Vec<f64> = Vec::with_capacity(channel_count * poses.len());
    for f in 0..poses.len() {
        for k in 0..n {
            if with_position[k] {
                values.extend_from_slice(&translations[f * n + k].to_array());
            }
            values.extend_from_slice(&all_angles[f * n + k]);
        }
    }

    let mut text = String::new();
    hierarchy(
        &mut text,
        &layout,
        &names,
        &offsets,
        &with_position,
        options,
        decimals,
    );
    let _ = writeln!(text, "MOTION");
    let _ = writeln!(text, "Frames: {}", poses.len());
    let _ = writeln!(text, "Frame Time: {frame_time}");
    for row in values.chunks(channel_count.max(1)) {
        let mut first = true;
        let mut k = 0;
        let mut in_joint = 0;
        for &v in row {
            if !first {
                text.push(' ');
            }
            first = false;
            // Positions come first in a joint's channels: 6-channel joints start with three.
            let is_position = with_position[k] && in_joint < 3;
            push_number(&mut text, v, if is_position { decimals } else { 6 });
            in_joint += 1;
            if in_joint == if with_position[k] { 6 } else { 3 } {
                in_joint = 0;
                k += 1;
            }
        }
        text.push('\n');
    }

    let max_position_error = reread_error(&text, n, poses.len(), &targets)?;
    Ok(WrittenBvh {
        text,
        joints: layout.nodes,
        names,
        size,
        max_position_error,
    })
}

/// The model's forward kinematics (world = parent world · T·R·S), in `f64` so the written
/// numbers are not limited by `f32` rounding accumulated down the hierarchy.
fn world_f64(skeleton: &Skeleton, pose: &Pose, out: &mut Vec<DAffine3>) {
    out.clear();
    for (i, t) in pose.locals.iter().enumerate() {
        let local = DAffine3::from_scale_rotation_translation(
            t.scale.as_dvec3(),
            t.rotation.as_dquat(),
            t.translation.as_dvec3(),
        );
        let world = match skeleton.parent(i) {
            // Parents precede children, so out[p] is final.
            Some(p) => out[p] * local,
            None => local,
        };
        out.push(world);
    }
}

/// Whether every coordinate is finite and within what a BVH reader accepts.
fn in_range(v: DVec3) -> bool {
    v.is_finite() && v.abs().max_element() <= MAX_ABS_VALUE
}

/// The joints in skeleton order (parents first) and each one's nearest joint ancestor.
struct Layout {
    nodes: Vec<usize>,
    parent: Vec<Option<usize>>,
    leaf: Vec<bool>,
}

impl Layout {
    fn new(skeleton: &Skeleton, joints: &[usize]) -> Result<Layout, WriteError> {
        if joints.is_empty() {
            return Err(WriteError::NoJoints);
        }
        let len = skeleton.len();
        let mut slot = vec![usize::MAX; len];
        for &j in joints {
            if j >= len {
                return Err(WriteError::JointOutOfRange {
                    joint: j,
                    nodes: len,
                });
            }
            if slot[j] != usize::MAX {
                return Err(WriteError::RepeatedJoint { joint: j });
            }
            slot[j] = 0;
        }
        // Skeleton order is depth-first, so the joints in that order are a depth-first order of
        // the joint forest too.
        let nodes: Vec<usize> = (0..len).filter(|&i| slot[i] != usize::MAX).collect();
        for (k, &node) in nodes.iter().enumerate() {
            slot[node] = k;
        }
        // The nearest joint at or above each node, in one forward pass.
        let mut nearest = vec![usize::MAX; len];
        for i in 0..len {
            nearest[i] = if slot[i] != usize::MAX {
                slot[i]
            } else {
                skeleton.parent(i).map_or(usize::MAX, |p| nearest[p])
            };
        }
        let parent: Vec<Option<usize>> = nodes
            .iter()
            .map(|&node| {
                skeleton
                    .parent(node)
                    .map(|p| nearest[p])
                    .filter(|&k| k != usize::MAX)
            })
            .collect();
        let mut leaf = vec![true; nodes.len()];
        for p in parent.iter().flatten() {
            leaf[*p] = false;
        }
        Ok(Layout {
            nodes,
            parent,
            leaf,
        })
    }
}

/// BVH-safe, unique joint names.
fn joint_names(skeleton: &Skeleton, nodes: &[usize]) -> Vec<String> {
    let mut seen = HashSet::new();
    nodes
        .iter()
        .map(|&node| {
            let raw = skeleton.name(node);
            let mut base: String = raw
                .chars()
                .map(|c| {
                    if c.is_whitespace() || c == '{' || c == '}' || c.is_control() {
                        '_'
                    } else {
                        c
                    }
                })
                .collect();
            if base.is_empty() {
                base = format!("joint{node}");
            }
            let mut name = base.clone();
            let mut k = 2;
            while !seen.insert(name.clone()) {
                name = format!("{base}_{k}");
                k += 1;
            }
            name
        })
        .collect()
}

/// The rotation nearest a rigid-looking linear map: Gram–Schmidt on its columns (exact for a
/// rotation times a uniform scale); `None` if the map is degenerate or not finite.
fn closest_rotation(m: &DMat3) -> Option<DQuat> {
    let x = m.x_axis.try_normalize()?;
    let y = (m.y_axis - x * x.dot(m.y_axis)).try_normalize()?;
    let z = x.cross(y);
    let q = DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize();
    q.is_finite().then_some(q)
}

fn box_size(points: &[DVec3]) -> f64 {
    let lo = points.iter().fold(DVec3::INFINITY, |a, &p| a.min(p));
    let hi = points.iter().fold(DVec3::NEG_INFINITY, |a, &p| a.max(p));
    let side = (hi - lo).max_element();
    if side > 0.0 && side.is_finite() {
        side
    } else {
        1.0
    }
}

/// Decimals that keep the rounding of a coordinate under 1e-7 × `size`.
fn position_decimals(size: f64) -> usize {
    (-(size * 1e-7).log10()).ceil().clamp(0.0, 15.0) as usize
}

/// Appends `v` with `decimals` decimals, trailing zeros (and a trailing point) dropped, `-0` as
/// `0`.
fn push_number(out: &mut String, v: f64, decimals: usize) {
    let start = out.len();
    let _ = write!(out, "{v:.decimals$}");
    if out[start..].contains('.') {
        let trimmed = out[start..]
            .trim_end_matches('0')
            .trim_end_matches('.')
            .len();
        out.truncate(start + trimmed);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

fn hierarchy(
    text: &mut String,
    layout: &Layout,
    names: &[String],
    offsets: &[DVec3],
    with_position: &[bool],
    options: &WriteOptions,
    decimals: usize,
) {
    let indent = |text: &mut String, depth: usize| {
        for _ in 0..depth.min(MAX_INDENT) {
            text.push('\t');
        }
    };
    let offset_line = |text: &mut String, depth: usize, o: DVec3| {
        indent(text, depth);
        text.push_str("OFFSET");
        for v in o.to_array() {
            text.push(' ');
            push_number(text, v, decimals);
        }
        text.push('\n');
    };
    let rotations: Vec<&str> = options
        .order
        .axes()
        .iter()
        .map(|a| ["Xrotation", "Yrotation", "Zrotation"][a.index()])
        .collect();
    let rotations = rotations.join(" ");
    let close = |text: &mut String, k: usize, depth: usize| {
        if layout.leaf[k] {
            indent(text, depth + 1);
            text.push_str("End Site\n");
            indent(text, depth + 1);
            text.push_str("{\n");
            offset_line(text, depth + 2, end_site_offset(layout, offsets, k));
            indent(text, depth + 1);
            text.push_str("}\n");
        }
        indent(text, depth);
        text.push_str("}\n");
    };
    text.push_str("HIERARCHY\n");
    let mut open: Vec<usize> = Vec::new();
    for k in 0..layout.nodes.len() {
        while let Some(&top) = open.last() {
            if Some(top) == layout.parent[k] {
                break;
            }
            open.pop();
            close(text, top, open.len());
        }
        let depth = open.len();
        indent(text, depth);
        let keyword = if layout.parent[k].is_some() {
            "JOINT"
        } else {
            "ROOT"
        };
        let _ = writeln!(text, "{keyword} {}", names[k]);
        indent(text, depth);
        text.push_str("{\n");
        offset_line(text, depth + 1, offsets[k]);
        indent(text, depth + 1);
        if with_position[k] {
            let _ = writeln!(text, "CHANNELS 6 Xposition Yposition Zposition {rotations}");
        } else {
            let _ = writeln!(text, "CHANNELS 3 {rotations}");
        }
        open.push(k);
    }
    while let Some(top) = open.pop() {
        close(text, top, open.len());
    }
}

/// A leaf's End Site: half the nearest non-zero bone at or above the leaf, continued.
fn end_site_offset(layout: &Layout, offsets: &[DVec3], leaf: usize) -> DVec3 {
    let mut k = leaf;
    while let Some(parent) = layout.parent[k] {
        if offsets[k].length_squared() > 0.0 {
            return offsets[k] * 0.5;
        }
        k = parent;
    }
    DVec3::ZERO
}

/// Reads `text` back and returns the worst joint position error against `targets` (frame-major,
/// `n` joints per frame); infinite if the file read back does not have `n` joints and `frames`
/// frames, or raises a warning (its `Frames:` would not match its lines).
fn reread_error(text: &str, n: usize, frames: usize, targets: &[DVec3]) -> Result<f64, WriteError> {
    let read = super::parse(text, Path::new("<written BVH>")).map_err(WriteError::Reread)?;
    let bvh = read.bvh;
    if bvh.joints().len() != n || bvh.frame_count() != frames || !read.warnings.is_empty() {
        return Ok(f64::INFINITY);
    }
    let mut world = BvhWorld::default();
    let mut worst: f64 = 0.0;
    for (f, expected) in targets.chunks_exact(n).enumerate() {
        if bvh.world_into(f, &mut world).is_err() {
            return Ok(f64::INFINITY);
        }
        for (p, t) in world.positions.iter().zip(expected) {
            worst = worst.max(p.distance(*t));
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_never_negative_zero() {
        let mut s = String::new();
        for (v, d) in [(1.5, 6), (-0.0000001, 6), (2.0, 6), (-3.25, 1), (1e-9, 12)] {
            push_number(&mut s, v, d);
            s.push(' ');
        }
        assert_eq!(s, "1.5 0 2 -3.2 0.000000001 ");
        assert_eq!(position_decimals(1.8), 7);
        assert_eq!(position_decimals(170.0), 5);
        assert_eq!(position_decimals(1e12), 0);
    }

    #[test]
    fn closest_rotation_undoes_uniform_scale() {
        let r = DQuat::from_euler(glam::EulerRot::ZXY, 0.3, -1.2, 2.0);
        let m = DMat3::from_quat(r) * 2.5;
        let q = closest_rotation(&m).unwrap();
        assert!(q.dot(r).abs() > 1.0 - 1e-12);
        assert!(closest_rotation(&DMat3::ZERO).is_none());
    }
}
