//! Posing a rig: pose edits (from pose files and the command line) resolved against a rig's
//! names, applied in order, then inverse kinematics, and the report of what IK reached.
//!
//! Edits keep the joint names and the place each came from until they meet a rig, so every
//! error names the pose file (or the option) and the place in it: an unknown joint lists the
//! closest names of the skin. Command-line edits are the same operations appended after the
//! file's, so both share one code path.

mod humanoid;
mod lookup;

use glam::{Quat, Vec3};
use serde::Serialize;

pub use humanoid::{humanoid_map, HumanoidMapError, HumanoidReport};
use lookup::Joints;
pub use lookup::{detect_humanoid, find_joint, JointLookupError};

use crate::humanoid::HumanoidMap;
use crate::ik::{self, IkError, IkParams, IkProblem, NodeRole, SolveReport, StopReason, Workspace};
use crate::inspect::{joints_in_pose, JointReport};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::world_rotation;
use crate::pose_file::{Frame, IkSection, JointOp, NameOrIndex, Named, PoseFile};

/// A joint edit with the joint's name and the place that asked for it.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedOp {
    /// The joint's name.
    pub joint: String,
    /// The edit.
    pub op: JointOp,
    /// Source and location, e.g. (`pose.json`, `joints."head".rotate`) or (`command line`,
    /// `--rotate head=0,30,0`).
    pub origin: (String, String),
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
    /// Joint edits in application order, each with where it came from.
    pub joints: Vec<NamedOp>,
    /// Where the edits came from, for messages about `skin`, `base` and `root`.
    pub source_name: String,
    /// Inverse kinematics to run after the edits, with the name of its source.
    pub ik: Option<(IkSection, String)>,
}

impl From<PoseFile> for PoseEdits {
    fn from(file: PoseFile) -> PoseEdits {
        let source = file.source_name;
        PoseEdits {
            skin: file.skin,
            base: file.base,
            root_offset: file.root_offset,
            joints: file
                .joints
                .into_iter()
                .map(|e| NamedOp {
                    joint: e.joint,
                    op: e.op,
                    origin: (source.clone(), e.location),
                })
                .collect(),
            ik: file.ik.map(|ik| (ik, source.clone())),
            source_name: source,
        }
    }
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

impl IkOutcome {
    /// The position tolerance in scene units.
    pub fn tolerance(&self) -> f32 {
        self.params.tolerance * self.problem.size()
    }
}

/// Why edits cannot be applied to a rig.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PosingError {
    /// The rig has no skin.
    #[error("{source_name}: skin: the model has no skin to pose")]
    NoSkin {
        /// Where the edits came from.
        source_name: String,
    },
    /// The named skin does not exist.
    #[error("{source_name}: skin: no skin {skin}; the model has: {available}")]
    UnknownSkin {
        /// Where the edits came from.
        source_name: String,
        /// The skin asked for.
        skin: NameOrIndex,
        /// The skins there are, as `index "name"`.
        available: String,
    },
    /// The named animation does not exist.
    #[error("{source_name}: base.animation: no animation {animation}; the model has: {available}")]
    UnknownAnimation {
        /// Where the edits came from.
        source_name: String,
        /// The animation asked for.
        animation: NameOrIndex,
        /// The animations there are, as `index "name"`, or `none`.
        available: String,
    },
    /// The animation time is not a finite number.
    #[error("{source_name}: base.time: {time} is not a finite number of seconds")]
    BadTime {
        /// Where the edits came from.
        source_name: String,
        /// The time given.
        time: f32,
    },
    /// A joint name does not name one joint of the skin.
    #[error("{source_name}: {location}")]
    Joint {
        /// The pose file or `command line`.
        source_name: String,
        /// The place that names the joint.
        location: String,
        /// Why the name does not resolve.
        #[source]
        error: JointLookupError,
    },
    /// The root offset is not finite.
    #[error("{source_name}: root.translation: the offset is not finite")]
    BadRootOffset {
        /// Where the edits came from.
        source_name: String,
    },
    /// The root offset cannot be applied.
    #[error("{source_name}: root: {problem}")]
    Root {
        /// Where the edits came from.
        source_name: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// The IK section has no targets.
    #[error("{source_name}: ik.targets: the IK section has no targets")]
    NoTargets {
        /// Where the IK section came from.
        source_name: String,
    },
    /// The IK problem or settings are invalid.
    #[error("{source_name}: {location}")]
    Ik {
        /// Where the IK section came from.
        source_name: String,
        /// The place in it, as far as the error names one.
        location: String,
        /// What the solver refused.
        #[source]
        error: IkError,
    },
}

/// `index "name"` for each item, or `none`.
fn listing<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let list: Vec<String> = names
        .enumerate()
        .map(|(i, n)| format!("{i} {n:?}"))
        .collect();
    if list.is_empty() {
        "none".into()
    } else {
        list.join(", ")
    }
}

impl PoseEdits {
    /// No edits yet, from `source_name` (the rest pose).
    pub fn new(source_name: impl Into<String>) -> PoseEdits {
        PoseEdits {
            source_name: source_name.into(),
            ..Default::default()
        }
    }

    /// Appends `other` after these edits: its joint edits apply afterwards, its root offset adds,
    /// its skin and base replace these when given, its IK targets join these (its solver and
    /// Jacobian, when given, replace these).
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
                    ik.merge(extra);
                    (ik, first)
                }
            });
        }
        self
    }

    /// The skin the edits refer to.
    pub fn skin_index(&self, rig: &Rig) -> Result<usize, PosingError> {
        if rig.skins.is_empty() {
            return Err(PosingError::NoSkin {
                source_name: self.source_name.clone(),
            });
        }
        let found = match &self.skin {
            None => Some(0),
            Some(NameOrIndex::Index(i)) => (*i < rig.skins.len()).then_some(*i),
            Some(NameOrIndex::Name(n)) => rig.find_skin(n),
        };
        found.ok_or_else(|| PosingError::UnknownSkin {
            source_name: self.source_name.clone(),
            skin: self.skin.clone().unwrap_or(NameOrIndex::Index(0)),
            available: listing(rig.skins.iter().map(|s| s.name.as_str())),
        })
    }

    /// Builds the pose these edits describe on `rig` (IK not run); `@bone` names use the
    /// humanoid map detected from the skin's names and shape.
    pub fn apply(&self, rig: &Rig) -> Result<Pose, PosingError> {
        self.apply_mapped(rig, None)
    }

    /// As [`PoseEdits::apply`], with `@bone` names looked up in `map` (from [`humanoid_map`]),
    /// or in the detected map when `None`.
    pub fn apply_mapped(&self, rig: &Rig, map: Option<&HumanoidMap>) -> Result<Pose, PosingError> {
        let skin_index = self.skin_index(rig)?;
        let names = Joints::new(rig, skin_index, map);
        self.apply_named(&names)
    }

    fn apply_named(&self, names: &Joints) -> Result<Pose, PosingError> {
        let (rig, skin_index) = (names.rig, names.skin);
        let mut pose = Pose::rest(&rig.skeleton);
        if let Some((anim, time)) = &self.base {
            if !time.is_finite() {
                return Err(PosingError::BadTime {
                    source_name: self.source_name.clone(),
                    time: *time,
                });
            }
            let index = match anim {
                NameOrIndex::Index(i) => (*i < rig.animations.len()).then_some(*i),
                NameOrIndex::Name(n) => rig.find_animation(n),
            };
            let index = index.ok_or_else(|| PosingError::UnknownAnimation {
                source_name: self.source_name.clone(),
                animation: anim.clone(),
                available: listing(rig.animations.iter().map(|a| a.name.as_str())),
            })?;
            rig.animations[index]
                .sample_into(*time, &mut pose)
                .map_err(|_| PosingError::BadTime {
                    source_name: self.source_name.clone(),
                    time: *time,
                })?;
        }
        let mut ops = Vec::with_capacity(self.joints.len());
        for op in &self.joints {
            let node = names.find(&op.joint).map_err(|error| PosingError::Joint {
                source_name: op.origin.0.clone(),
                location: op.origin.1.clone(),
                error,
            })?;
            ops.push((node, op));
        }
        // Each source's edits apply parents first (a stable sort keeps one joint's edits in
        // their order), so a world rotation is the joint's world rotation after its parents'
        // edits, whatever the order of the names; later sources still apply after earlier ones.
        let mut world = WorldTransforms::new(&rig.skeleton);
        let mut world_valid = false;
        for group in ops.chunk_by_mut(|a, b| a.1.origin.0 == b.1.origin.0) {
            group.sort_by_key(|&(node, _)| node);
            for &(node, op) in group.iter() {
                apply_op(rig, &mut pose, &mut world, &mut world_valid, node, op.op);
            }
        }
        if self.root_offset != Vec3::ZERO {
            self.move_root(rig, skin_index, &mut pose)?;
        }
        Ok(pose)
    }

    fn move_root(&self, rig: &Rig, skin: usize, pose: &mut Pose) -> Result<(), PosingError> {
        let root_error = |problem| PosingError::Root {
            source_name: self.source_name.clone(),
            problem,
        };
        if !self.root_offset.is_finite() {
            return Err(PosingError::BadRootOffset {
                source_name: self.source_name.clone(),
            });
        }
        let root = rig.skins[skin]
            .root
            .ok_or_else(|| root_error("the skin's joints have no common root to move"))?;
        let mut world = WorldTransforms::new(&rig.skeleton);
        forward_kinematics(&rig.skeleton, pose, &mut world);
        let delta = world
            .offset_in_parent_frame(&rig.skeleton, root, self.root_offset)
            .ok_or_else(|| root_error("the root's parent has a singular transform"))?;
        pose.locals[root].translation += delta;
        Ok(())
    }

    /// Builds the pose on `rig` and then runs the IK section, if any.
    pub fn apply_with_ik(&self, rig: &Rig) -> Result<(Pose, Option<IkOutcome>), PosingError> {
        self.apply_with_ik_mapped(rig, None)
    }

    /// As [`PoseEdits::apply_with_ik`], with `@bone` names looked up in `map` (from
    /// [`humanoid_map`]), or in the detected map when `None`.
    pub fn apply_with_ik_mapped(
        &self,
        rig: &Rig,
        map: Option<&HumanoidMap>,
    ) -> Result<(Pose, Option<IkOutcome>), PosingError> {
        let skin = self.skin_index(rig)?;
        let names = Joints::new(rig, skin, map);
        let mut pose = self.apply_named(&names)?;
        let Some((section, source)) = &self.ik else {
            return Ok((pose, None));
        };
        let outcome = solve_section(&names, section, source, &mut pose)?;
        Ok((pose, Some(outcome)))
    }
}

/// Applies one joint edit to `pose`; `world` holds the pose's FK when `world_valid` (refreshed
/// here when a world-frame edit needs it, and marked stale by every edit).
fn apply_op(
    rig: &Rig,
    pose: &mut Pose,
    world: &mut WorldTransforms,
    world_valid: &mut bool,
    node: usize,
    op: JointOp,
) {
    let s = &rig.skeleton;
    let mut parent_rotation = || {
        if !*world_valid {
            forward_kinematics(s, pose, world);
            *world_valid = true;
        }
        s.parent(node)
            .map_or(Quat::IDENTITY, |p| world_rotation(&world.matrices[p]))
    };
    let rotation = pose.locals[node].rotation;
    let new = match op {
        JointOp::Set(q, Frame::Local | Frame::Parent) => q,
        JointOp::Set(q, Frame::World) => parent_rotation().inverse() * q,
        JointOp::Rotate(q, Frame::Local) => rotation * q,
        JointOp::Rotate(q, Frame::Parent) => q * rotation,
        JointOp::Rotate(q, Frame::World) => {
            let qp = parent_rotation();
            qp.inverse() * q * qp * rotation
        }
        JointOp::Stretch(ratio) => {
            for child in (node + 1..s.subtree_end(node)).filter(|&c| s.parent(c) == Some(node)) {
                pose.locals[child].translation *= ratio;
            }
            *world_valid = false;
            return;
        }
    };
    pose.locals[node].rotation = new.normalize();
    *world_valid = false;
}

/// Resolves `section` against skin `skin` of `rig` and solves it from `pose` (left solved).
/// Lengths are relative to the size of the character in `pose`.
fn solve_section(
    names: &Joints,
    section: &IkSection,
    source: &str,
    pose: &mut Pose,
) -> Result<IkOutcome, PosingError> {
    if section.targets.is_empty() {
        return Err(PosingError::NoTargets {
            source_name: source.to_string(),
        });
    }
    let (rig, skin) = (names.rig, names.skin);
    let joint = |name: &str, location: &str| {
        names.find(name).map_err(|error| PosingError::Joint {
            source_name: source.to_string(),
            location: location.to_string(),
            error,
        })
    };
    let s = &rig.skeleton;
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, pose, &mut world);
    let mut builder = IkProblem::builder(rig, skin)
        .root_translation(section.root_translation)
        .size(character_size(posed_bounds(rig, &world)));
    for t in &section.targets {
        builder = builder.target(
            t.value
                .on(joint(&t.joint, &format!("{}.joint", t.location))?),
        );
    }
    for k in &section.stiffness {
        builder = builder.stiffness(joint(&k.joint, &k.location)?, k.value);
    }
    for l in &section.locked {
        builder = builder.lock(joint(&l.joint, &l.location)?);
    }
    for l in &section.limits {
        builder = builder.limit(joint(&l.joint, &l.location)?, l.value);
    }
    for p in &section.poles {
        builder = builder.pole(joint(&p.joint, &p.location)?, p.value);
    }
    let ik_error = |error: IkError| PosingError::Ik {
        source_name: source.to_string(),
        location: locate(section, names, &error),
        error,
    };
    let problem = builder.build().map_err(ik_error)?;
    let params = section.params();
    let mut ws = Workspace::new(s, &problem);
    let report = ik::solve(s, &problem, &params, pose, &mut ws).map_err(ik_error)?;
    Ok(IkOutcome {
        problem,
        params,
        skin,
        report,
    })
}

/// The place in the section that an IK error is about.
fn locate(section: &IkSection, names: &Joints, error: &IkError) -> String {
    let found = match *error {
        IkError::NonFiniteTarget { target }
        | IkError::BadTargetRotation { target }
        | IkError::BadWeight { target, .. }
        | IkError::NodeOutOfRange {
            role: NodeRole::Target(target),
            ..
        } => section.targets.get(target).map(|t| t.location.clone()),
        IkError::BadLimit { node, .. } => named_in(&section.limits, names, node),
        IkError::BadStiffness { node, .. } => named_in(&section.stiffness, names, node),
        IkError::BadPole { node, .. } => named_in(&section.poles, names, node),
        IkError::NoRoot { .. } => Some("ik.root_translation".into()),
        IkError::BadParameter { name, .. } => Some(IkSection::location_of_parameter(name)),
        _ => None,
    };
    found.unwrap_or_else(|| "ik".into())
}

/// The location of the entry of `list` that names `node`.
fn named_in<T>(list: &[Named<T>], names: &Joints, node: usize) -> Option<String> {
    list.iter()
        .find(|n| names.find(&n.joint) == Ok(node))
        .map(|n| n.location.clone())
}

/// One target's result in the report.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// Joint name.
    pub joint: String,
    /// Goal position.
    pub target: [f32; 3],
    /// Reached position.
    pub achieved: [f32; 3],
    /// Distance in scene units.
    pub error: f32,
    /// Rotation error in degrees, when the target has a rotation.
    pub rotation_error_deg: Option<f32>,
}

/// The IK report written by `rigpose pose --report`/`--json`: solver statistics, per-target
/// errors measured on the final pose, and the joints as `inspect` reports them.
#[derive(Debug, Clone, Serialize)]
pub struct IkReport {
    /// Solver name.
    pub solver: &'static str,
    /// Iterations run.
    pub iterations: usize,
    /// Every target within tolerance.
    pub converged: bool,
    /// Why the solver stopped.
    pub stop_reason: StopReason,
    /// Solve time in microseconds.
    pub time_us: f64,
    /// The character's size: the largest side of its bounds in the pose IK started from, the
    /// unit of the relative tolerance.
    pub size: f32,
    /// The same value as `size`, under the name earlier versions gave it; kept in the JSON for
    /// scripts that read it.
    pub height: f32,
    /// Tolerance in scene units.
    pub tolerance: f32,
    /// Per target.
    pub targets: Vec<TargetReport>,
    /// Joints of the solved skin in the final pose.
    pub joints: Vec<JointReport>,
}

/// The report of `outcome`, whose final pose is `pose`.
pub fn ik_report(rig: &Rig, outcome: &IkOutcome, pose: &Pose) -> IkReport {
    let r = &outcome.report;
    IkReport {
        solver: outcome.params.solver.name(),
        iterations: r.iterations,
        converged: r.converged,
        stop_reason: r.stop_reason,
        time_us: r.time_us,
        size: outcome.problem.size(),
        height: outcome.problem.size(),
        tolerance: outcome.tolerance(),
        targets: outcome
            .problem
            .targets()
            .iter()
            .zip(&r.targets)
            .map(|(t, res)| TargetReport {
                joint: rig.skeleton.name(t.node).to_string(),
                target: t.position.to_array(),
                achieved: res.achieved.to_array(),
                error: res.error,
                rotation_error_deg: res.rotation_error_deg,
            })
            .collect(),
        joints: joints_in_pose(rig, outcome.skin, pose),
    }
}
