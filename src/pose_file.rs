//! The pose file (JSON, version 1) and the edits it describes.
//!
//! A pose starts from a base (the rest pose, or an animation sampled at a time), then applies
//! per-joint edits in the joint's own local frame (`rotate`: R_local = R_base·ΔR, as a DCC's pose
//! mode does; `set`: R_local = R), then offsets the skeleton root in world space. Command-line
//! edits are the same operations appended after the file's, so both share one code path.
//!
//! ```json
//! { "version": 1, "skin": 0,
//!   "base": { "animation": "Walk", "time": 0.5 },
//!   "root": { "translation": [0.0, 0.1, 0.0] },
//!   "joints": { "upper_arm.L": { "rotate": { "euler_deg": [0, 0, -60], "order": "XYZ" } } } }
//! ```

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use serde::Deserialize;

use crate::ik::spec::IkSpec;
use crate::ik::{self, IkParams, IkProblem, SolveReport, Workspace};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::{EulerOrder, EulerOrderError};

/// A problem with a pose file or a command-line edit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{source_name}: {location}: {problem}")]
pub struct PoseError {
    /// The pose file's path, `<stdin>`, or the command-line option.
    pub source_name: String,
    /// Where: `line L, column C` or a path such as `joints."head".rotate`.
    pub location: String,
    /// What is wrong.
    pub problem: String,
}

/// A skin or animation named by index or by name.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum NameOrIndex {
    /// Position in the file's array.
    Index(usize),
    /// The object's `name`.
    Name(String),
}

impl std::fmt::Display for NameOrIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NameOrIndex::Index(i) => write!(f, "{i}"),
            NameOrIndex::Name(n) => write!(f, "{n:?}"),
        }
    }
}

/// `base`: start from an animation sampled at `time` seconds.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// The animation, by name or index.
    pub animation: NameOrIndex,
    /// Seconds from the start; clamped to the clip. Default 0.
    #[serde(default)]
    pub time: f32,
}

/// `root`: move the skeleton root.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootSpec {
    /// Offset in world (scene) space added to the root's position.
    pub translation: [f32; 3],
}

/// A rotation in one of three notations; exactly one must be given.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    /// Quaternion `[x, y, z, w]` (normalised on use).
    pub quat: Option<[f32; 4]>,
    /// Euler angles `[x, y, z]` in degrees.
    pub euler_deg: Option<[f32; 3]>,
    /// Euler order: "XYZ" (default) means R = Rx·Ry·Rz; any permutation of X, Y, Z.
    pub order: Option<String>,
    /// Rotation axis (normalised on use).
    pub axis: Option<[f32; 3]>,
    /// Angle about `axis`, in degrees.
    pub angle_deg: Option<f32>,
}

/// Edits of one joint.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Replace the local rotation (applied first).
    pub set: Option<RotationSpec>,
    /// Compose a delta on the right of the local rotation.
    pub rotate: Option<RotationSpec>,
}

/// The pose file as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Format version; only 1 exists.
    pub version: Option<u32>,
    /// Which skin the joint names refer to (default 0).
    pub skin: Option<NameOrIndex>,
    /// Starting pose; the rest pose when absent.
    pub base: Option<BaseSpec>,
    /// Root offset.
    pub root: Option<RootSpec>,
    /// Per-joint edits by joint (node) name.
    #[serde(default)]
    pub joints: BTreeMap<String, JointSpec>,
    /// Inverse kinematics, applied after `base` and the joint edits.
    pub ik: Option<IkSpec>,
}

/// One edit of a joint's local rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointOp {
    /// R_local = q.
    Set(Quat),
    /// R_local = R_local·q.
    Rotate(Quat),
}

/// Pose edits with joints still named, ready to be resolved against a rig.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseEdits {
    /// Which skin names refer to.
    pub skin: Option<NameOrIndex>,
    /// Starting animation and time.
    pub base: Option<(NameOrIndex, f32)>,
    /// World-space root offset (summed over all sources).
    pub root_offset: Vec3,
    /// Joint edits in application order, each with where it came from (for messages).
    pub joints: Vec<NamedOp>,
    /// Where the edits came from, for messages about `skin` and `base`.
    pub source_name: String,
    /// Inverse kinematics to run after the edits, with the name of its source.
    pub ik: Option<(IkSpec, String)>,
}

/// The result of the IK step of a pose.
#[derive(Debug, Clone)]
pub struct IkOutcome {
    /// The resolved problem.
    pub problem: IkProblem,
    /// The settings used.
    pub params: IkParams,
    /// The skin whose joints the targets name.
    pub skin: usize,
    /// What the solver did.
    pub report: SolveReport,
}

/// A joint edit with the joint's name and the place that asked for it.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedOp {
    /// The joint's name.
    pub joint: String,
    /// The edit.
    pub op: JointOp,
    /// Source and location, e.g. (`pose.json`, `joints."head".rotate`).
    pub origin: (String, String),
}

/// Parses a pose file's text; `source_name` names it in errors.
pub fn parse_pose(source_name: &str, text: &str) -> Result<PoseSpec, PoseError> {
    serde_json::from_str(text).map_err(|e| PoseError {
        source_name: source_name.to_string(),
        location: format!("line {}, column {}", e.line(), e.column()),
        problem: format!(
            "invalid pose file: {}",
            crate::gltf_io::without_position(&e)
        ),
    })
}

impl PoseSpec {
    /// Converts the file into edits, checking rotations and the version.
    pub fn to_edits(&self, source_name: &str) -> Result<PoseEdits, PoseError> {
        let err = |location: String, problem: String| PoseError {
            source_name: source_name.to_string(),
            location,
            problem,
        };
        if let Some(v) = self.version.filter(|&v| v != 1) {
            return Err(err(
                "version".into(),
                format!("pose file version {v} is not supported (this rigpose reads version 1)"),
            ));
        }
        let mut joints = Vec::new();
        for (name, spec) in &self.joints {
            for (kind, rot) in [("set", &spec.set), ("rotate", &spec.rotate)] {
                let Some(rot) = rot else { continue };
                let location = format!("joints.{name:?}.{kind}");
                let q = rot.to_quat().map_err(|p| err(location.clone(), p))?;
                joints.push(NamedOp {
                    joint: name.clone(),
                    op: if kind == "set" {
                        JointOp::Set(q)
                    } else {
                        JointOp::Rotate(q)
                    },
                    origin: (source_name.to_string(), location),
                });
            }
        }
        let root_offset = match &self.root {
            Some(r) => finite3(r.translation)
                .ok_or_else(|| err("root.translation".into(), "non-finite value".into()))?,
            None => Vec3::ZERO,
        };
        if let Some(b) = &self.base {
            if !b.time.is_finite() {
                return Err(err("base.time".into(), "non-finite time".into()));
            }
        }
        Ok(PoseEdits {
            skin: self.skin.clone(),
            base: self.base.as_ref().map(|b| (b.animation.clone(), b.time)),
            root_offset,
            joints,
            source_name: source_name.to_string(),
            ik: self.ik.clone().map(|ik| (ik, source_name.to_string())),
        })
    }
}

fn finite3(v: [f32; 3]) -> Option<Vec3> {
    let v = Vec3::from(v);
    v.is_finite().then_some(v)
}

impl RotationSpec {
    /// The rotation as a unit quaternion, or why it is not one.
    pub fn to_quat(&self) -> Result<Quat, String> {
        let forms = [
            self.quat.is_some(),
            self.euler_deg.is_some(),
            self.axis.is_some() || self.angle_deg.is_some(),
        ];
        if forms.iter().filter(|&&f| f).count() != 1 {
            return Err(
                "give exactly one of \"quat\", \"euler_deg\" or \"axis\" with \"angle_deg\"".into(),
            );
        }
        if self.order.is_some() && self.euler_deg.is_none() {
            return Err("\"order\" goes with \"euler_deg\"".into());
        }
        if let Some(q) = self.quat {
            let q = Quat::from_array(q);
            if !q.is_finite() || q.length_squared() < 1e-12 {
                return Err("the quaternion must be finite and non-zero".into());
            }
            return Ok(q.normalize());
        }
        if let Some(e) = self.euler_deg {
            return euler_deg(e, self.order.as_deref().unwrap_or("XYZ"));
        }
        let (Some(axis), Some(angle)) = (self.axis, self.angle_deg) else {
            return Err("\"axis\" and \"angle_deg\" go together".into());
        };
        let axis = Vec3::from(axis);
        if !axis.is_finite() || axis.length_squared() < 1e-12 || !angle.is_finite() {
            return Err("the axis must be finite and non-zero, the angle finite".into());
        }
        Ok(Quat::from_axis_angle(axis.normalize(), angle.to_radians()))
    }
}

/// Euler angles `[x, y, z]` in degrees composed in `order`: "XYZ" gives R = Rx·Ry·Rz (the
/// course's R_ix·R_iy·R_iz: applied to a vector, Z acts first).
pub fn euler_deg(angles: [f32; 3], order: &str) -> Result<Quat, String> {
    let v = Vec3::from(angles);
    if !v.is_finite() {
        return Err("non-finite Euler angle".into());
    }
    let order: EulerOrder = order.parse().map_err(|e: EulerOrderError| e.to_string())?;
    Ok(order.to_quat(v.map(f32::to_radians)))
}

impl PoseEdits {
    /// Appends `other` after these edits: its joint edits apply afterwards, its root offset adds,
    /// and its skin and base replace these when given.
    pub fn then(mut self, other: PoseEdits) -> PoseEdits {
        if other.skin.is_some() {
            self.skin = other.skin;
        }
        if other.base.is_some() {
            self.base = other.base;
        }
        self.root_offset += other.root_offset;
        self.joints.extend(other.joints);
        if let Some((extra, source)) = other.ik {
            self.ik = Some(match self.ik.take() {
                None => (extra, source),
                Some((mut ik, first)) => {
                    ik.targets.extend(extra.targets);
                    ik.solver = extra.solver.or(ik.solver);
                    ik.jacobian = extra.jacobian.or(ik.jacobian);
                    (ik, first)
                }
            });
        }
        self
    }

    /// Builds the pose on `rig` and then runs the IK section, if any.
    pub fn apply_with_ik(&self, rig: &Rig) -> Result<(Pose, Option<IkOutcome>), PoseError> {
        let mut pose = self.apply(rig)?;
        let Some((spec, source)) = &self.ik else {
            return Ok((pose, None));
        };
        let skin = self.skin_index(rig)?;
        let (problem, params) = spec.resolve(rig, skin, &pose, source)?;
        let mut ws = Workspace::new(&rig.skeleton, &problem);
        let report =
            ik::solve(&rig.skeleton, &problem, &params, &mut pose, &mut ws).map_err(|e| {
                PoseError {
                    source_name: source.clone(),
                    location: "ik".into(),
                    problem: e.to_string(),
                }
            })?;
        Ok((
            pose,
            Some(IkOutcome {
                problem,
                params,
                skin,
                report,
            }),
        ))
    }

    /// The skin the edits refer to.
    pub fn skin_index(&self, rig: &Rig) -> Result<usize, PoseError> {
        let err = |problem: String| PoseError {
            source_name: self.source_name.clone(),
            location: "skin".into(),
            problem,
        };
        if rig.skins.is_empty() {
            return Err(err("the model has no skin to pose".into()));
        }
        match &self.skin {
            None => Ok(0),
            Some(NameOrIndex::Index(i)) if *i < rig.skins.len() => Ok(*i),
            Some(s) => {
                let names: Vec<String> = rig
                    .skins
                    .iter()
                    .enumerate()
                    .map(|(i, s)| format!("{i} {:?}", s.name))
                    .collect();
                let found = match s {
                    NameOrIndex::Name(n) => rig.skins.iter().position(|k| &k.name == n),
                    NameOrIndex::Index(_) => None,
                };
                found
                    .ok_or_else(|| err(format!("no skin {s}; the model has: {}", names.join(", "))))
            }
        }
    }

    /// Builds the pose these edits describe on `rig`.
    pub fn apply(&self, rig: &Rig) -> Result<Pose, PoseError> {
        let err = |location: &str, problem: String| PoseError {
            source_name: self.source_name.clone(),
            location: location.to_string(),
            problem,
        };
        let skin_index = self.skin_index(rig)?;
        let skin = &rig.skins[skin_index];
        let mut pose = Pose::rest(&rig.skeleton);
        if let Some((anim, time)) = &self.base {
            let index = match anim {
                NameOrIndex::Index(i) => (*i < rig.animations.len()).then_some(*i),
                NameOrIndex::Name(n) => rig.animations.iter().position(|a| &a.name == n),
            };
            let index = index.ok_or_else(|| {
                let names: Vec<String> = rig
                    .animations
                    .iter()
                    .enumerate()
                    .map(|(i, a)| format!("{i} {:?}", a.name))
                    .collect();
                let have = if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                };
                err(
                    "base.animation",
                    format!("no animation {anim}; the model has: {have}"),
                )
            })?;
            rig.animations[index].sample_into(*time, &mut pose);
        }
        for op in &self.joints {
            let node = find_joint(rig, skin_index, &op.joint).map_err(|problem| PoseError {
                source_name: op.origin.0.clone(),
                location: op.origin.1.clone(),
                problem,
            })?;
            let local = &mut pose.locals[node];
            local.rotation = match op.op {
                JointOp::Set(q) => q,
                JointOp::Rotate(q) => (local.rotation * q).normalize(),
            };
        }
        if self.root_offset != Vec3::ZERO {
            let Some(root) = skin.root else {
                return Err(err(
                    "root",
                    format!("skin {skin_index} has no common root to move"),
                ));
            };
            let delta = match rig.skeleton.parent(root) {
                None => self.root_offset,
                Some(parent) => {
                    let mut world = WorldTransforms::new(&rig.skeleton);
                    forward_kinematics(&rig.skeleton, &pose, &mut world);
                    let m = world.matrices[parent].matrix3;
                    if m.determinant().abs() < 1e-12 {
                        return Err(err(
                            "root",
                            "the root's parent has a singular transform".into(),
                        ));
                    }
                    Vec3::from(m.inverse() * glam::Vec3A::from(self.root_offset))
                }
            };
            pose.locals[root].translation += delta;
        }
        Ok(pose)
    }
}

/// The skeleton index of the joint called `name` in skin `skin`, or a message listing the
/// closest names.
pub fn find_joint(rig: &Rig, skin: usize, name: &str) -> Result<usize, String> {
    let joints = &rig.skins[skin].joints;
    let matches: Vec<usize> = joints
        .iter()
        .copied()
        .filter(|&j| rig.skeleton.name(j) == name)
        .collect();
    match matches.as_slice() {
        [one] => Ok(*one),
        [] => {
            let names: Vec<&str> = joints.iter().map(|&j| rig.skeleton.name(j)).collect();
            let close = closest(name, &names, 3);
            let other = (0..rig.skeleton.len()).any(|i| rig.skeleton.name(i) == name);
            Err(if other {
                format!("node {name:?} is not a joint of skin {skin}")
            } else {
                format!(
                    "unknown joint {name:?} in skin {skin}; closest: {}",
                    close.join(", ")
                )
            })
        }
        _ => Err(format!(
            "{} joints of skin {skin} are named {name:?}; rename them to pose them by name",
            matches.len()
        )),
    }
}

/// The `n` candidates nearest to `name` by edit distance (case-insensitive).
pub fn closest<'a>(name: &str, candidates: &[&'a str], n: usize) -> Vec<&'a str> {
    let mut scored: Vec<(usize, &str)> = candidates
        .iter()
        .map(|c| (edit_distance(&name.to_lowercase(), &c.to_lowercase()), *c))
        .collect();
    scored.sort();
    scored.dedup_by_key(|s| s.1);
    scored.into_iter().take(n).map(|s| s.1).collect()
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + (ca != cb) as usize).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same_rotation(a: Quat, b: Quat) -> bool {
        a.dot(b).abs() > 1.0 - 1e-6
    }

    #[test]
    fn euler_xyz_is_rx_ry_rz() {
        let q = euler_deg([30.0, 40.0, 50.0], "XYZ").unwrap();
        let expect = Quat::from_rotation_x(30f32.to_radians())
            * Quat::from_rotation_y(40f32.to_radians())
            * Quat::from_rotation_z(50f32.to_radians());
        assert!(same_rotation(q, expect));
        let zyx = euler_deg([30.0, 40.0, 50.0], "zyx").unwrap();
        let expect = Quat::from_rotation_z(50f32.to_radians())
            * Quat::from_rotation_y(40f32.to_radians())
            * Quat::from_rotation_x(30f32.to_radians());
        assert!(same_rotation(zyx, expect));
        assert!(euler_deg([0.0; 3], "XXY").is_err());
    }

    #[test]
    fn rotation_forms_are_exclusive_and_checked() {
        let both = RotationSpec {
            quat: Some([0.0, 0.0, 0.0, 1.0]),
            euler_deg: Some([0.0; 3]),
            ..Default::default()
        };
        assert!(both.to_quat().is_err());
        let zero = RotationSpec {
            quat: Some([0.0; 4]),
            ..Default::default()
        };
        assert!(zero.to_quat().is_err());
        let aa = RotationSpec {
            axis: Some([0.0, 2.0, 0.0]),
            angle_deg: Some(90.0),
            ..Default::default()
        };
        assert!(same_rotation(
            aa.to_quat().unwrap(),
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)
        ));
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let e = parse_pose(
            "p.json",
            "{\n  \"joints\": {\n    \"a\": { \"rotat\": {} } } }",
        )
        .unwrap_err();
        assert_eq!(e.location, "line 3, column 18");
        assert!(e.problem.contains("unknown field `rotat`"), "{}", e.problem);
    }

    #[test]
    fn closest_names_rank_by_edit_distance() {
        let names = ["upper_arm.L", "upper_arm.R", "forearm.L", "head"];
        assert_eq!(
            closest("uper_arm.L", &names, 2),
            vec!["upper_arm.L", "upper_arm.R"]
        );
    }
}
