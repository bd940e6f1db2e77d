//! Pose edits shared by `pose` and `inspect`: a pose file and the quick command-line forms.

use std::io::Read;
use std::path::{Path, PathBuf};

use clap::Args as ClapArgs;
use glam::Vec3;

use super::args::{self, JacobianArg, SolverArg};
use super::warn;
use super::CliError;
use rigpose::humanoid::{parse_map_file, HumanoidMap};
use rigpose::{
    euler_deg, humanoid_map, parse_pose, quaternion, EulerOrder, Frame, GltfFile, IkOutcome,
    IkSection, IkTarget, JointOp, NameOrIndex, Named, NamedOp, NamedTarget, Pose, PoseEdits,
    PosingError,
};

/// Edits that do not apply to the model they were given for.
#[derive(Debug, thiserror::Error)]
#[error("posing {}", model.display())]
struct Posing {
    model: PathBuf,
    #[source]
    source: PosingError,
}

/// Where a pose comes from.
#[derive(Debug, Clone, ClapArgs)]
pub struct PoseArgs {
    /// Pose file (JSON, version 1); `-` reads standard input.
    #[arg(long, value_name = "FILE")]
    pub pose: Option<PathBuf>,
    /// Rotate a joint in its local frame by Euler XYZ degrees (R = R_base·Rx·Ry·Rz). Repeatable.
    #[arg(long, value_name = "JOINT=RX,RY,RZ")]
    pub rotate: Vec<String>,
    /// Replace a joint's local rotation by a quaternion. Repeatable.
    #[arg(long = "set-rotation", value_name = "JOINT=X,Y,Z,W")]
    pub set_rotation: Vec<String>,
    /// Give a joint this world rotation (quaternion): R_local = Q_parent⁻¹·Q. Repeatable.
    #[arg(long = "set-world-rotation", value_name = "JOINT=X,Y,Z,W")]
    pub set_world_rotation: Vec<String>,
    /// Rotate a joint about the world axes by Euler XYZ degrees: Q_world = Rx·Ry·Rz·Q_world.
    /// Repeatable.
    #[arg(long = "rotate-world", value_name = "JOINT=RX,RY,RZ")]
    pub rotate_world: Vec<String>,
    /// Move the skeleton root by this world-space offset.
    #[arg(long = "root-offset", value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub root_offset: Option<String>,
    /// Start from this animation (name or index) sampled at --time, instead of the rest pose.
    #[arg(long, value_name = "NAME", requires = "time")]
    pub animation: Option<String>,
    /// Time in seconds at which to sample --animation (clamped to the clip).
    #[arg(long, value_name = "T", requires = "animation", allow_negative_numbers = true, value_parser = args::finite)]
    pub time: Option<f32>,
    /// Skin whose joints the names refer to (name or index; default 0).
    #[arg(long, value_name = "SKIN")]
    pub skin: Option<String>,
    /// IK target: move a joint to this world position (repeatable; adds to the file's targets).
    #[arg(long, value_name = "JOINT=X,Y,Z", allow_hyphen_values = true)]
    pub target: Vec<String>,
    /// IK solver [default: dls].
    #[arg(long, value_enum, value_name = "NAME")]
    pub solver: Option<SolverArg>,
    /// Jacobian of the Jacobian solvers: analytic, or fd (finite differences) [default:
    /// analytic].
    #[arg(long, value_enum, value_name = "KIND")]
    pub jacobian: Option<JacobianArg>,
}

fn numbers<const N: usize>(option: &str, text: &str, values: &str) -> Result<[f32; N], CliError> {
    let values: Vec<f32> = values
        .split(',')
        .map(|s| s.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            CliError::from(format!(
                "{option} {text}: expected {N} comma-separated numbers"
            ))
        })?;
    let array: [f32; N] = values.try_into().map_err(|_| {
        CliError::from(format!(
            "{option} {text}: expected {N} comma-separated numbers"
        ))
    })?;
    if array.iter().any(|v| !v.is_finite()) {
        return Err(format!("{option} {text}: numbers must be finite").into());
    }
    Ok(array)
}

fn joint_and_values<'a>(option: &str, text: &'a str) -> Result<(&'a str, &'a str), CliError> {
    text.rsplit_once('=')
        .filter(|(j, _)| !j.is_empty())
        .ok_or_else(|| format!("{option} {text}: expected JOINT=values").into())
}

impl PoseArgs {
    /// Whether any edit was given.
    pub fn is_empty(&self) -> bool {
        self.pose.is_none()
            && self.rotate.is_empty()
            && self.set_rotation.is_empty()
            && self.set_world_rotation.is_empty()
            && self.rotate_world.is_empty()
            && self.root_offset.is_none()
            && self.animation.is_none()
            && self.target.is_empty()
    }

    /// Collects the file's and the command line's edits, file first.
    pub fn edits(&self) -> Result<PoseEdits, CliError> {
        let mut edits = match &self.pose {
            Some(path) => {
                let (name, text) = if path.as_os_str() == "-" {
                    let mut s = String::new();
                    std::io::stdin()
                        .read_to_string(&mut s)
                        .map_err(|e| format!("<stdin>: cannot read the pose: {e}"))?;
                    ("<stdin>".to_string(), s)
                } else {
                    let text = std::fs::read_to_string(path)
                        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
                    (path.display().to_string(), text)
                };
                PoseEdits::from(parse_pose(&name, &text)?)
            }
            None => PoseEdits::new("command line"),
        };
        let mut cli = PoseEdits::new("command line");
        // Within the command line, one joint's edits apply in this order of options; joints
        // apply parents first.
        let options = [
            ("--rotate", &self.rotate, Frame::Local, false),
            ("--set-rotation", &self.set_rotation, Frame::Local, true),
            (
                "--set-world-rotation",
                &self.set_world_rotation,
                Frame::World,
                true,
            ),
            ("--rotate-world", &self.rotate_world, Frame::World, false),
        ];
        for (option, list, frame, set) in options {
            for r in list {
                let (joint, values) = joint_and_values(option, r)?;
                let op = if set {
                    let q = quaternion(numbers::<4>(option, r, values)?)
                        .map_err(|e| format!("{option} {r}: {e}"))?;
                    JointOp::Set(q, frame)
                } else {
                    JointOp::Rotate(
                        euler_deg(numbers::<3>(option, r, values)?, EulerOrder::XYZ)?,
                        frame,
                    )
                };
                cli.joints.push(named(joint, op, option, r));
            }
        }
        if let Some(o) = &self.root_offset {
            cli.root_offset = Vec3::from(numbers::<3>("--root-offset", o, o)?);
        }
        if let Some(a) = &self.animation {
            cli.base = Some((NameOrIndex::parse(a), self.time.unwrap_or(0.0)));
        }
        cli.skin = self.skin.as_deref().map(NameOrIndex::parse);
        if !self.target.is_empty() || self.solver.is_some() || self.jacobian.is_some() {
            let mut ik = IkSection {
                solver: self.solver.map(|s| s.0),
                jacobian: self.jacobian.map(|j| j.0),
                ..Default::default()
            };
            for t in &self.target {
                let (joint, values) = joint_and_values("--target", t)?;
                ik.targets.push(Named {
                    joint: joint.to_string(),
                    location: format!("--target {t}"),
                    value: NamedTarget {
                        position: Vec3::from(numbers::<3>("--target", t, values)?),
                        rotation: None,
                        weight: IkTarget::DEFAULT_WEIGHT,
                        rotation_weight: IkTarget::DEFAULT_ROTATION_WEIGHT,
                    },
                });
            }
            cli.ik = Some((ik, "command line".into()));
        }
        edits = edits.then(cli);
        Ok(edits)
    }

    /// Builds the pose for a loaded file, running IK when the edits ask for it; humanoid bones
    /// (`@leftHand`) come from the file's own map (VRM section, names, shape).
    pub fn pose(&self, file: &GltfFile) -> Result<(Pose, Option<IkOutcome>), CliError> {
        self.pose_with_map(file, None)
    }

    /// As [`PoseArgs::pose`], with the humanoid map file `map_file` (`--humanoid`) applied
    /// over the file's own map.
    pub fn pose_with_map(
        &self,
        file: &GltfFile,
        map_file: Option<&Path>,
    ) -> Result<(Pose, Option<IkOutcome>), CliError> {
        if self.is_empty() && self.skin.is_none() && self.solver.is_none() {
            return Ok((Pose::rest(&file.rig.skeleton), None));
        }
        let edits = self.edits()?;
        let map = self.humanoid(file, map_file)?;
        edits
            .apply_with_ik_mapped(&file.rig, map.as_ref())
            .map_err(|source| {
                // A pose file error names the pose file; say which model it was applied to.
                CliError::from(Posing {
                    model: file.path.clone(),
                    source,
                })
            })
    }
}

impl PoseArgs {
    /// The humanoid map of the skin the edits name (`None` when the model has no skin), with
    /// `map_file` over it; warnings about the file's VRM section are printed.
    pub fn humanoid(
        &self,
        file: &GltfFile,
        map_file: Option<&Path>,
    ) -> Result<Option<HumanoidMap>, CliError> {
        if file.rig.skins.is_empty() {
            return Ok(None);
        }
        let skin = PoseEdits {
            skin: self.skin.as_deref().map(NameOrIndex::parse),
            ..PoseEdits::new("command line")
        }
        .skin_index(&file.rig)?;
        let entries = match map_file {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
                Some(parse_map_file(path, &text)?)
            }
            None => None,
        };
        let (map, warnings) = humanoid_map(file, skin, map_file.zip(entries.as_deref()))?;
        for w in &warnings {
            warn(w);
        }
        Ok(Some(map))
    }
}

fn named(joint: &str, op: JointOp, option: &str, text: &str) -> NamedOp {
    NamedOp {
        joint: joint.to_string(),
        op,
        origin: ("command line".into(), format!("{option} {text}")),
    }
}
