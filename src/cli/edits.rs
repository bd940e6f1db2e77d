//! Pose edits shared by `pose` and `inspect`: a pose file and the quick command-line forms.

use std::io::Read;
use std::path::PathBuf;

use clap::Args as ClapArgs;
use glam::Vec3;

use super::args::{self, JacobianArg, SolverArg};
use super::CliError;
use rigpose::{
    euler_deg, parse_pose, quaternion, EulerOrder, GltfFile, IkOutcome, IkSection, IkTarget,
    JointOp, NameOrIndex, Named, NamedMorph, NamedOp, NamedTarget, Pose, PoseEdits, PosingError,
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
    /// Move the skeleton root by this world-space offset.
    #[arg(long = "root-offset", value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub root_offset: Option<String>,
    /// Start from this animation (name or index) sampled at --time, instead of the rest pose.
    #[arg(long, value_name = "NAME", requires = "time")]
    pub animation: Option<String>,
    /// Time in seconds at which to sample --animation (clamped to the clip); with `pose --from`
    /// a BVH source, the time in the take.
    #[arg(long, value_name = "T", allow_negative_numbers = true, value_parser = args::finite)]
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
    /// Set a morph target's weight: NODE is the node that draws the mesh (or the mesh, when
    /// one node draws it), TARGET a target name or index; split at the last ':'. Repeatable;
    /// applied after the pose file's.
    #[arg(long, value_name = "NODE:TARGET=W", allow_hyphen_values = true)]
    pub morph: Vec<String>,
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
            && self.root_offset.is_none()
            && self.animation.is_none()
            && self.target.is_empty()
            && self.morph.is_empty()
    }

    /// Collects the file's and the command line's edits, file first.
    pub fn edits(&self) -> Result<PoseEdits, CliError> {
        if self.time.is_some() && self.animation.is_none() {
            return Err("--time samples an animation: give --animation NAME".into());
        }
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
        for r in &self.rotate {
            let (joint, values) = joint_and_values("--rotate", r)?;
            let q = euler_deg(numbers::<3>("--rotate", r, values)?, EulerOrder::XYZ)?;
            cli.joints
                .push(named(joint, JointOp::Rotate(q), "--rotate", r));
        }
        for r in &self.set_rotation {
            let (joint, values) = joint_and_values("--set-rotation", r)?;
            let q = quaternion(numbers::<4>("--set-rotation", r, values)?)
                .map_err(|e| format!("--set-rotation {r}: {e}"))?;
            cli.joints
                .push(named(joint, JointOp::Set(q), "--set-rotation", r));
        }
        if let Some(o) = &self.root_offset {
            cli.root_offset = Vec3::from(numbers::<3>("--root-offset", o, o)?);
        }
        if let Some(a) = &self.animation {
            cli.base = Some((NameOrIndex::parse(a), self.time.unwrap_or(0.0)));
        }
        for m in &self.morph {
            cli.morphs.push(morph_edit(m)?);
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

    /// Builds the pose for a loaded file, running IK when the edits ask for it.
    pub fn pose(&self, file: &GltfFile) -> Result<(Pose, Option<IkOutcome>), CliError> {
        if self.is_rest() {
            return Ok((Pose::rest(&file.rig.skeleton), None));
        }
        self.pose_from(self.edits()?, file)
    }

    /// Whether the arguments ask for the rest pose and nothing else.
    fn is_rest(&self) -> bool {
        self.is_empty() && self.skin.is_none() && self.solver.is_none()
    }

    /// [`PoseArgs::pose`] with the edits already collected by [`PoseArgs::edits`] (a pose file
    /// on standard input can be read only once).
    pub fn pose_from(
        &self,
        edits: PoseEdits,
        file: &GltfFile,
    ) -> Result<(Pose, Option<IkOutcome>), CliError> {
        if self.is_rest() {
            return Ok((Pose::rest(&file.rig.skeleton), None));
        }
        edits.apply_with_ik(&file.rig).map_err(|source| {
            // A pose file error names the pose file; say which model it was applied to.
            CliError::from(Posing {
                model: file.path.clone(),
                source,
            })
        })
    }
}

/// `--morph NODE:TARGET=W`.
fn morph_edit(text: &str) -> Result<NamedMorph, CliError> {
    let bad = || CliError::from(format!("--morph {text}: expected NODE:TARGET=WEIGHT"));
    let (key, weight) = text.rsplit_once('=').ok_or_else(bad)?;
    let (node, target) = key
        .rsplit_once(':')
        .filter(|(n, t)| !n.is_empty() && !t.is_empty())
        .ok_or_else(bad)?;
    let [weight] = numbers::<1>("--morph", text, weight)?;
    Ok(NamedMorph {
        node: node.to_string(),
        target: target.to_string(),
        weight,
        origin: ("command line".into(), format!("--morph {text}")),
    })
}

fn named(joint: &str, op: JointOp, option: &str, text: &str) -> NamedOp {
    NamedOp {
        joint: joint.to_string(),
        op,
        origin: ("command line".into(), format!("{option} {text}")),
    }
}
