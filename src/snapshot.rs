//! Numeric joint goldens: every joint's world position and rotation, and the posed bounds, for
//! one pose or for frames of a clip, stored as JSON and compared with tolerances.
//!
//! A 256² thumbnail cannot show a joint that moved 1 mm; a joint golden can. Positions are
//! compared relative to the character's size (the largest side of the posed bounds in the
//! golden), rotations by the angle between them, and a failure names the worst joints.

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// The format version written in every snapshot.
pub const SNAPSHOT_VERSION: u32 = 1;

/// Failures list at most this many joints.
const WORST_LISTED: usize = 5;

/// A joint golden: frames of joint world transforms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointSnapshot {
    /// [`SNAPSHOT_VERSION`].
    pub version: u32,
    /// The character's size in the first frame (largest side of its posed bounds), the unit of
    /// position tolerances.
    pub size: f32,
    /// One entry per pose or sampled time.
    pub frames: Vec<SnapshotFrame>,
}

/// The joints of one pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotFrame {
    /// The animation time the frame was sampled at, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f32>,
    /// The posed bounds: `[min, max]`.
    pub bounds: Option<[[f32; 3]; 2]>,
    /// Joints by name (`#N` for a joint whose name is empty or repeated: N is its glTF node).
    pub joints: BTreeMap<String, SnapshotJoint>,
}

/// One joint's world transform.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SnapshotJoint {
    /// World position.
    pub position: [f32; 3],
    /// World rotation (x, y, z, w), w ≥ 0.
    pub rotation: [f32; 4],
}

/// Tolerances of a snapshot comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapshotTolerance {
    /// Positions may differ by this × size. Default: 1e-4 (0.18 mm on a 1.8 m character).
    pub position: f32,
    /// Rotations may differ by this many degrees. Default: 0.01.
    pub rotation_deg: f32,
}

impl Default for SnapshotTolerance {
    fn default() -> Self {
        SnapshotTolerance {
            position: 1e-4,
            rotation_deg: 0.01,
        }
    }
}

/// One joint's error in a comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointError {
    /// Frame index.
    pub frame: usize,
    /// The joint.
    pub joint: String,
    /// Position error in scene units.
    pub position: f32,
    /// Position error relative to size.
    pub position_relative: f32,
    /// Rotation error in degrees.
    pub rotation_deg: f32,
}

/// The outcome of comparing an actual snapshot with its golden.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SnapshotComparison {
    /// Whether every joint of every frame is within tolerance and the structure matches.
    pub passed: bool,
    /// Joints compared (over all frames).
    pub compared: usize,
    /// The largest position error relative to size.
    pub worst_position: f32,
    /// The largest rotation error in degrees.
    pub worst_rotation_deg: f32,
    /// The worst joints beyond tolerance, worst first (at most five).
    pub worst: Vec<JointError>,
    /// Structural mismatches: frame counts, joints missing or added.
    pub mismatches: Vec<String>,
    /// Every joint beyond tolerance once, at the frame where it is farthest from its golden
    /// place (of the frames where it is beyond tolerance), farthest first (then the larger
    /// rotation, then by name).
    #[serde(skip)]
    pub moved: Vec<JointError>,
}

impl JointSnapshot {
    /// Snapshots `rig` in each of `poses` (with their animation times, if any).
    pub fn of(rig: &Rig, poses: &[(Option<f32>, Pose)]) -> JointSnapshot {
        let names = joint_keys(rig);
        let mut world = WorldTransforms::new(&rig.skeleton);
        let mut size = None;
        let frames = poses
            .iter()
            .map(|(time, pose)| {
                forward_kinematics(&rig.skeleton, pose, &mut world);
                let bounds = posed_bounds(rig, &world);
                size.get_or_insert(character_size(bounds));
                SnapshotFrame {
                    time: *time,
                    bounds: bounds.map(|b| [b.min.to_array(), b.max.to_array()]),
                    joints: names
                        .iter()
                        .map(|(node, key)| {
                            let (_, r, t) = world.matrices[*node].to_scale_rotation_translation();
                            let r = if r.w < 0.0 { -r } else { r };
                            (
                                key.clone(),
                                SnapshotJoint {
                                    position: t.to_array(),
                                    rotation: r.to_array(),
                                },
                            )
                        })
                        .collect(),
                }
            })
            .collect();
        JointSnapshot {
            version: SNAPSHOT_VERSION,
            size: size.unwrap_or(1.0),
            frames,
        }
    }

    /// Compares `self` (the actual snapshot) with `golden`.
    pub fn compare(&self, golden: &JointSnapshot, tol: SnapshotTolerance) -> SnapshotComparison {
        let size = if golden.size > 0.0 && golden.size.is_finite() {
            golden.size
        } else {
            1.0
        };
        let mut mismatches = Vec::new();
        if self.frames.len() != golden.frames.len() {
            mismatches.push(format!(
                "{} frames, the golden has {}",
                self.frames.len(),
                golden.frames.len()
            ));
        }
        let mut errors: Vec<JointError> = Vec::new();
        let (mut worst_position, mut worst_rotation_deg) = (0.0f32, 0.0f32);
        for (f, (actual, expected)) in self.frames.iter().zip(&golden.frames).enumerate() {
            for name in expected.joints.keys() {
                if !actual.joints.contains_key(name) {
                    mismatches.push(format!("frame {f}: joint {name:?} is missing"));
                }
            }
            for (name, a) in &actual.joints {
                let Some(e) = expected.joints.get(name) else {
                    mismatches.push(format!("frame {f}: joint {name:?} is not in the golden"));
                    continue;
                };
                let position = (Vec3::from(a.position) - Vec3::from(e.position)).length();
                let (qa, qe) = (Quat::from_array(a.rotation), Quat::from_array(e.rotation));
                let unit = |q| crate::model::rotation::unit_quat(q).unwrap_or(Quat::IDENTITY);
                let rel = unit(qe).inverse() * unit(qa);
                let rotation_deg = (2.0 * rel.xyz().length().atan2(rel.w.abs())).to_degrees();
                let err = JointError {
                    frame: f,
                    joint: name.clone(),
                    position,
                    position_relative: position / size,
                    rotation_deg,
                };
                // NaN never passes.
                let ok = err.position_relative <= tol.position && rotation_deg <= tol.rotation_deg;
                worst_position = worst_position.max(err.position_relative);
                worst_rotation_deg = worst_rotation_deg.max(rotation_deg);
                if !ok {
                    errors.push(err);
                }
            }
        }
        let compared = self
            .frames
            .iter()
            .zip(&golden.frames)
            .map(|(a, _)| a.joints.len())
            .sum();
        errors.sort_by(|x, y| {
            let kx = (x.position_relative / tol.position.max(f32::MIN_POSITIVE))
                .max(x.rotation_deg / tol.rotation_deg.max(f32::MIN_POSITIVE));
            let ky = (y.position_relative / tol.position.max(f32::MIN_POSITIVE))
                .max(y.rotation_deg / tol.rotation_deg.max(f32::MIN_POSITIVE));
            ky.total_cmp(&kx).then(x.joint.cmp(&y.joint))
        });
        let passed = errors.is_empty() && mismatches.is_empty();
        let mut farthest: BTreeMap<&str, &JointError> = BTreeMap::new();
        for e in &errors {
            let slot = farthest.entry(e.joint.as_str()).or_insert(e);
            let further = e.position.total_cmp(&slot.position).then(
                e.rotation_deg
                    .total_cmp(&slot.rotation_deg)
                    .then(slot.frame.cmp(&e.frame)),
            );
            if further.is_gt() {
                *slot = e;
            }
        }
        let mut moved: Vec<JointError> = farthest.into_values().cloned().collect();
        moved.sort_by(|x, y| {
            y.position
                .total_cmp(&x.position)
                .then(y.rotation_deg.total_cmp(&x.rotation_deg))
                .then(x.joint.cmp(&y.joint))
        });
        errors.truncate(WORST_LISTED);
        SnapshotComparison {
            passed,
            compared,
            worst_position,
            worst_rotation_deg,
            worst: errors,
            mismatches,
            moved,
        }
    }
}

/// Every skin joint once (in skeleton order), keyed by name, or `#N` (glTF node N) when the
/// name is empty or shared.
fn joint_keys(rig: &Rig) -> Vec<(usize, String)> {
    let s = &rig.skeleton;
    let mut nodes: Vec<usize> = rig
        .skins
        .iter()
        .flat_map(|k| k.joints.iter().copied())
        .collect();
    if nodes.is_empty() {
        nodes = (0..s.len()).collect();
    }
    nodes.sort_unstable();
    nodes.dedup();
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for &n in &nodes {
        *count.entry(s.name(n)).or_default() += 1;
    }
    nodes
        .iter()
        .map(|&n| {
            let name = s.name(n);
            let key = if name.is_empty() || count[name] > 1 {
                format!("#{}", s.source_index(n))
            } else {
                name.to_string()
            };
            (n, key)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn rig() -> Rig {
        let p =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
        crate::gltf_io::load(&p).unwrap().rig
    }

    #[test]
    fn a_one_millimetre_move_fails_and_names_the_joint() {
        let rig = rig();
        let rest = Pose::rest(&rig.skeleton);
        let golden = JointSnapshot::of(&rig, &[(None, rest.clone())]);
        assert!(golden.compare(&golden, SnapshotTolerance::default()).passed);
        let text = serde_json::to_string(&golden).unwrap();
        let reread: JointSnapshot = serde_json::from_str(&text).unwrap();
        let c = reread.compare(&golden, SnapshotTolerance::default());
        assert!(c.passed, "{c:?}");
        assert_eq!(c.compared, 29);
        let mut moved = rest.clone();
        let shin = (0..rig.skeleton.len())
            .find(|&i| rig.skeleton.name(i) == "shin.L")
            .unwrap();
        moved.locals[shin].translation += Vec3::new(0.001, 0.0, 0.0);
        let actual = JointSnapshot::of(&rig, &[(None, moved)]);
        let c = actual.compare(&golden, SnapshotTolerance::default());
        assert!(!c.passed);
        // shin.L and everything below it moved by 1 mm.
        assert!(
            c.worst.iter().all(|e| (e.position - 0.001).abs() < 1e-5),
            "{c:?}"
        );
        assert!(c.worst.iter().any(|e| e.joint == "shin.L"));
        assert!(c.mismatches.is_empty());
        // Over two frames (1 mm, then 3 mm): each joint once, at its farthest frame.
        let mut farther = rest.clone();
        farther.locals[shin].translation += Vec3::new(0.003, 0.0, 0.0);
        let (m1, m3) = (
            actual.frames[0].clone(),
            JointSnapshot::of(&rig, &[(None, farther)]),
        );
        let clip = JointSnapshot {
            frames: vec![m1, m3.frames[0].clone()],
            ..actual.clone()
        };
        let golden2 = JointSnapshot {
            frames: vec![golden.frames[0].clone(), golden.frames[0].clone()],
            ..golden.clone()
        };
        let c2 = clip.compare(&golden2, SnapshotTolerance::default());
        let names: Vec<&str> = c.moved.iter().map(|e| e.joint.as_str()).collect();
        let names2: Vec<&str> = c2.moved.iter().map(|e| e.joint.as_str()).collect();
        assert!(names.contains(&"shin.L") && names.len() >= 2, "{names:?}");
        let mut sorted = (names.clone(), names2.clone());
        sorted.0.sort_unstable();
        sorted.1.sort_unstable();
        assert_eq!(sorted.0, sorted.1, "the same joints, once each");
        for e in &c2.moved {
            assert_eq!(e.frame, 1, "{e:?}");
            assert!((e.position - 0.003).abs() < 1e-5, "{e:?}");
        }
    }

    #[test]
    fn structure_mismatches_fail() {
        let rig = rig();
        let rest = Pose::rest(&rig.skeleton);
        let golden = JointSnapshot::of(
            &rig,
            &[(Some(0.0), rest.clone()), (Some(0.5), rest.clone())],
        );
        let mut actual = JointSnapshot::of(&rig, &[(Some(0.0), rest)]);
        actual.frames[0].joints.remove("hand.L");
        let c = actual.compare(&golden, SnapshotTolerance::default());
        assert!(!c.passed);
        assert_eq!(c.mismatches.len(), 2, "{:?}", c.mismatches);
    }
}
