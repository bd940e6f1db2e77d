//! The `ik` section of a pose file: goals and solver settings with joints still named.
//!
//! ```json
//! "ik": { "solver": "dls",
//!   "targets": [ { "joint": "hand.L", "position": [0.4, 1.3, 0.25], "weight": 1.0 },
//!                { "joint": "foot.R", "position": [0.1, 0.0, 0.05], "rotation": { "quat": [0, 0, 0, 1] } } ],
//!   "root_translation": true, "regularization": 0.01, "damping": 0.1,
//!   "max_iterations": 100, "tolerance": 0.0001,
//!   "stiffness": { "spine": 4.0 }, "locked": ["head"],
//!   "limits": { "forearm.L": { "hinge": { "axis": [1, 0, 0], "min_deg": 0, "max_deg": 150 } } },
//!   "poles": { "forearm.L": [0.3, 1.0, -0.5] } }
//! ```
//!
//! Reading checks the format (one limit kind, known names, rotation forms); the ranges of the
//! numbers (weights, stiffness, limits, tolerances) are checked where every IK problem is, by
//! [`crate::ik::IkProblemBuilder`] and [`crate::ik::IkParams::validate`].

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use serde::Deserialize;

use super::error::ValueProblem;
use super::rotation::RotationSpec;
use crate::ik::{IkParams, IkTarget, JacobianKind, JointLimit, Regularization, SolverKind};
use crate::model::rotation::EulerOrder;

/// One target as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Joint name.
    pub joint: String,
    /// World position.
    pub position: [f32; 3],
    /// Weight (default [`IkTarget::DEFAULT_WEIGHT`]).
    pub weight: Option<f32>,
    /// Optional world rotation goal.
    pub rotation: Option<RotationSpec>,
    /// Weight of the rotation goal (default [`IkTarget::DEFAULT_ROTATION_WEIGHT`]).
    pub rotation_weight: Option<f32>,
}

/// A hinge as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeSpec {
    /// Axis in the joint's frame (normalised on use).
    pub axis: [f32; 3],
    /// Smallest angle, degrees.
    pub min_deg: f32,
    /// Largest angle, degrees.
    pub max_deg: f32,
}

/// A cone (swing–twist) limit as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConeSpec {
    /// Twist axis in the joint's frame (normalised on use).
    pub axis: [f32; 3],
    /// Largest swing, degrees.
    pub max_deg: f32,
    /// Smallest twist, degrees (default −180).
    pub twist_min_deg: Option<f32>,
    /// Largest twist, degrees (default 180).
    pub twist_max_deg: Option<f32>,
}

/// An Euler box as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EulerSpec {
    /// Order, default "XYZ".
    pub order: Option<String>,
    /// Smallest angles (x, y, z), degrees.
    pub min_deg: [f32; 3],
    /// Largest angles (x, y, z), degrees.
    pub max_deg: [f32; 3],
}

/// One limit: exactly one of the three kinds.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    /// 1-DoF hinge.
    pub hinge: Option<HingeSpec>,
    /// Swing cone with twist range.
    pub cone: Option<ConeSpec>,
    /// Euler angle box.
    pub euler: Option<EulerSpec>,
}

/// The `ik` section as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct IkSpec {
    /// Solver name (default "dls").
    pub solver: Option<String>,
    /// Goals.
    #[serde(default)]
    pub targets: Vec<TargetSpec>,
    /// Let the skeleton root translate (default false).
    pub root_translation: Option<bool>,
    /// λ (default 0.01).
    pub regularization: Option<f32>,
    /// "nullspace" (default) or "penalty".
    pub regularization_mode: Option<String>,
    /// Initial damping (default 0.1).
    pub damping: Option<f32>,
    /// Iteration limit (default 100).
    pub max_iterations: Option<usize>,
    /// Tolerance relative to the character's size (default 1e-4).
    pub tolerance: Option<f32>,
    /// Rotation tolerance in degrees (default 0.057).
    pub rotation_tolerance_deg: Option<f32>,
    /// Per-joint stiffness (default 1).
    #[serde(default)]
    pub stiffness: BTreeMap<String, f32>,
    /// Joints that must not move.
    #[serde(default)]
    pub locked: Vec<String>,
    /// Per-joint limits.
    #[serde(default)]
    pub limits: BTreeMap<String, LimitSpec>,
    /// Pole positions by middle joint.
    #[serde(default)]
    pub poles: BTreeMap<String, [f32; 3]>,
    /// "analytic" (default) or "fd".
    pub jacobian: Option<String>,
}

/// Something the section names a joint for, with where it stands in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T> {
    /// The joint's name.
    pub joint: String,
    /// Where in the file, e.g. `ik.targets[0].joint` or `ik.limits."spine"`.
    pub location: String,
    /// The value.
    pub value: T,
}

/// A target with its joint still named.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NamedTarget {
    /// World position.
    pub position: Vec3,
    /// Optional world rotation goal.
    pub rotation: Option<Quat>,
    /// Weight of the position goal.
    pub weight: f32,
    /// Weight of the rotation goal.
    pub rotation_weight: f32,
}

impl NamedTarget {
    /// The solver's target on `node`.
    pub fn on(&self, node: usize) -> IkTarget {
        IkTarget {
            node,
            position: self.position,
            rotation: self.rotation,
            weight: self.weight,
            rotation_weight: self.rotation_weight,
        }
    }
}

/// The `ik` section read and checked for its format, joints still named. Settings left out
/// are `None` (the solver's defaults apply), so a later source can override what an earlier
/// one set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IkSection {
    /// The solver, when given.
    pub solver: Option<SolverKind>,
    /// The Jacobian, when given.
    pub jacobian: Option<JacobianKind>,
    /// The regularisation mode, when given.
    pub mode: Option<Regularization>,
    /// λ, when given.
    pub regularization: Option<f32>,
    /// Initial damping, when given.
    pub damping: Option<f32>,
    /// Iteration limit, when given.
    pub max_iterations: Option<usize>,
    /// Position tolerance (× the character's size), when given.
    pub tolerance: Option<f32>,
    /// Rotation tolerance in radians, when given.
    pub rotation_tolerance: Option<f32>,
    /// Whether the root translates.
    pub root_translation: bool,
    /// Goals.
    pub targets: Vec<Named<NamedTarget>>,
    /// Stiffness by joint.
    pub stiffness: Vec<Named<f32>>,
    /// Locked joints.
    pub locked: Vec<Named<()>>,
    /// Limits by joint.
    pub limits: Vec<Named<JointLimit>>,
    /// Poles by middle joint.
    pub poles: Vec<Named<Vec3>>,
}

impl IkSection {
    /// The solver settings: the given ones over the defaults.
    pub fn params(&self) -> IkParams {
        let d = IkParams::default();
        IkParams {
            solver: self.solver.unwrap_or(d.solver),
            max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
            tolerance: self.tolerance.unwrap_or(d.tolerance),
            rotation_tolerance: self.rotation_tolerance.unwrap_or(d.rotation_tolerance),
            damping: self.damping.unwrap_or(d.damping),
            regularization: self.regularization.unwrap_or(d.regularization),
            mode: self.mode.unwrap_or(d.mode),
            jacobian: self.jacobian.unwrap_or(d.jacobian),
        }
    }

    /// Where in the file a solver setting was given, by [`IkParams`] field name.
    pub fn location_of_parameter(name: &str) -> String {
        match name {
            "rotation_tolerance" => "ik.rotation_tolerance_deg".into(),
            other => format!("ik.{other}"),
        }
    }

    /// Appends `other`'s targets, and takes its solver and Jacobian when it names them.
    pub fn merge(&mut self, other: IkSection) {
        self.targets.extend(other.targets);
        self.solver = other.solver.or(self.solver);
        self.jacobian = other.jacobian.or(self.jacobian);
    }
}

/// A name from a fixed set, or the problem naming the choices.
fn choose<T: Copy>(
    given: Option<&str>,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<Option<T>, ValueProblem> {
    let Some(given) = given else { return Ok(None) };
    all.iter()
        .copied()
        .find(|&k| name(k) == given)
        .map(Some)
        .ok_or_else(|| ValueProblem::UnknownName {
            given: given.to_string(),
            choices: all.iter().map(|&k| name(k)).collect::<Vec<_>>().join(", "),
        })
}

/// `v` normalised, or unchanged when it cannot be (the IK checks then refuse it).
fn normalised(v: [f32; 3]) -> Vec3 {
    let v = Vec3::from(v);
    if v.is_finite() && v.length_squared() > 1e-12 {
        v.normalize()
    } else {
        v
    }
}

impl LimitSpec {
    fn to_limit(&self) -> Result<JointLimit, ValueProblem> {
        let r = |d: f32| d.to_radians();
        match (&self.hinge, &self.cone, &self.euler) {
            (Some(h), None, None) => Ok(JointLimit::Hinge {
                axis: normalised(h.axis),
                min: r(h.min_deg),
                max: r(h.max_deg),
            }),
            (None, Some(c), None) => Ok(JointLimit::Cone {
                axis: normalised(c.axis),
                max_swing: r(c.max_deg),
                twist_min: r(c.twist_min_deg.unwrap_or(-180.0)),
                twist_max: r(c.twist_max_deg.unwrap_or(180.0)),
            }),
            (None, None, Some(e)) => {
                let order: EulerOrder = e
                    .order
                    .as_deref()
                    .unwrap_or("XYZ")
                    .parse()
                    .map_err(ValueProblem::Order)?;
                Ok(JointLimit::Euler {
                    order,
                    min: Vec3::from(e.min_deg) * std::f32::consts::PI / 180.0,
                    max: Vec3::from(e.max_deg) * std::f32::consts::PI / 180.0,
                })
            }
            _ => Err(ValueProblem::Limit(
                "give exactly one of \"hinge\", \"cone\" or \"euler\"",
            )),
        }
    }
}

impl IkSpec {
    /// Checks the section's format; errors carry their location in the file.
    pub fn to_section(&self) -> Result<IkSection, (String, ValueProblem)> {
        fn at(location: &str) -> impl FnOnce(ValueProblem) -> (String, ValueProblem) + '_ {
            move |p| (location.to_string(), p)
        }
        let mut targets = Vec::new();
        for (k, t) in self.targets.iter().enumerate() {
            let location = format!("ik.targets[{k}]");
            let rotation = match &t.rotation {
                Some(r) => Some(
                    r.goal_quat()
                        .map_err(|e| (format!("{location}.rotation"), e.into()))?,
                ),
                None => None,
            };
            targets.push(Named {
                joint: t.joint.clone(),
                location,
                value: NamedTarget {
                    position: Vec3::from(t.position),
                    rotation,
                    weight: t.weight.unwrap_or(IkTarget::DEFAULT_WEIGHT),
                    rotation_weight: t
                        .rotation_weight
                        .unwrap_or(IkTarget::DEFAULT_ROTATION_WEIGHT),
                },
            });
        }
        let mut limits = Vec::new();
        for (name, spec) in &self.limits {
            let location = format!("ik.limits.{name:?}");
            limits.push(Named {
                joint: name.clone(),
                value: spec.to_limit().map_err(at(&location))?,
                location,
            });
        }
        Ok(IkSection {
            solver: choose(self.solver.as_deref(), &SolverKind::ALL, SolverKind::name)
                .map_err(at("ik.solver"))?,
            jacobian: choose(
                self.jacobian.as_deref(),
                &JacobianKind::ALL,
                JacobianKind::name,
            )
            .map_err(at("ik.jacobian"))?,
            mode: choose(
                self.regularization_mode.as_deref(),
                &Regularization::ALL,
                Regularization::name,
            )
            .map_err(at("ik.regularization_mode"))?,
            regularization: self.regularization,
            damping: self.damping,
            max_iterations: self.max_iterations,
            tolerance: self.tolerance,
            rotation_tolerance: self.rotation_tolerance_deg.map(f32::to_radians),
            root_translation: self.root_translation.unwrap_or(false),
            targets,
            stiffness: self
                .stiffness
                .iter()
                .map(|(name, &k)| Named {
                    joint: name.clone(),
                    location: format!("ik.stiffness.{name:?}"),
                    value: k,
                })
                .collect(),
            locked: self
                .locked
                .iter()
                .enumerate()
                .map(|(k, name)| Named {
                    joint: name.clone(),
                    location: format!("ik.locked[{k}]"),
                    value: (),
                })
                .collect(),
            limits,
            poles: self
                .poles
                .iter()
                .map(|(name, &p)| Named {
                    joint: name.clone(),
                    location: format!("ik.poles.{name:?}"),
                    value: Vec3::from(p),
                })
                .collect(),
        })
    }
}
