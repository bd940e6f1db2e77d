//! The `ik` section of a pose file, and its resolution against a rig into an [`IkProblem`].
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

use std::collections::BTreeMap;

use glam::Vec3;
use serde::Deserialize;

use super::problem::{IkProblem, Limit, Regularization, Target};
use super::{IkParams, JacobianKind, SolverKind};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_height, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::EulerOrder;
use crate::pose_file::{find_joint, PoseError, RotationSpec};

/// One target as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Joint name.
    pub joint: String,
    /// World position.
    pub position: [f32; 3],
    /// Weight (default 1).
    pub weight: Option<f32>,
    /// Optional world rotation goal.
    pub rotation: Option<RotationSpec>,
    /// Weight of the rotation goal (default 0.1: one radian counts as a tenth of the height).
    pub rotation_weight: Option<f32>,
}

/// A hinge as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HingeSpec {
    /// Axis in the joint's frame.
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
    /// Twist axis in the joint's frame.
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

/// The `ik` section.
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
    /// Tolerance relative to height (default 1e-4).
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

fn unit(v: [f32; 3]) -> Option<Vec3> {
    let v = Vec3::from(v);
    (v.is_finite() && v.length_squared() > 1e-12).then(|| v.normalize())
}

impl LimitSpec {
    fn to_limit(&self) -> Result<Limit, String> {
        let r = |d: f32| d.to_radians();
        match (&self.hinge, &self.cone, &self.euler) {
            (Some(h), None, None) => {
                let axis = unit(h.axis).ok_or("the hinge axis must be finite and non-zero")?;
                if h.min_deg.partial_cmp(&h.max_deg).is_none_or(|o| o.is_gt()) {
                    return Err("min_deg must not exceed max_deg".into());
                }
                Ok(Limit::Hinge {
                    axis,
                    min: r(h.min_deg),
                    max: r(h.max_deg),
                })
            }
            (None, Some(c), None) => {
                let axis = unit(c.axis).ok_or("the cone axis must be finite and non-zero")?;
                let (lo, hi) = (
                    c.twist_min_deg.unwrap_or(-180.0),
                    c.twist_max_deg.unwrap_or(180.0),
                );
                if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt())
                    || c.max_deg.is_nan()
                    || c.max_deg < 0.0
                {
                    return Err("need 0 <= max_deg and twist_min_deg <= twist_max_deg".into());
                }
                Ok(Limit::Cone {
                    axis,
                    max_swing: r(c.max_deg),
                    twist_min: r(lo),
                    twist_max: r(hi),
                })
            }
            (None, None, Some(e)) => {
                let order: EulerOrder = e
                    .order
                    .as_deref()
                    .unwrap_or("XYZ")
                    .parse()
                    .map_err(|e: crate::model::rotation::EulerOrderError| e.to_string())?;
                let (min, max) = (Vec3::from(e.min_deg), Vec3::from(e.max_deg));
                if !(min.cmple(max).all() && min.is_finite() && max.is_finite()) {
                    return Err("each min_deg must be finite and not exceed its max_deg".into());
                }
                Ok(Limit::Euler {
                    order,
                    min: min * std::f32::consts::PI / 180.0,
                    max: max * std::f32::consts::PI / 180.0,
                })
            }
            _ => Err("give exactly one of \"hinge\", \"cone\" or \"euler\"".into()),
        }
    }
}

impl IkSpec {
    /// Resolves names against skin `skin` of `rig`; `start` is the pose IK starts from (its FK
    /// sets the height used by relative tolerances).
    pub fn resolve(
        &self,
        rig: &Rig,
        skin: usize,
        start: &Pose,
        source: &str,
    ) -> Result<(IkProblem, IkParams), PoseError> {
        let err = |location: String, problem: String| PoseError {
            source_name: source.to_string(),
            location,
            problem,
        };
        let joint = |name: &str, location: String| {
            find_joint(rig, skin, name).map_err(|p| err(location, p))
        };
        let s = &rig.skeleton;
        let n = s.len();
        let mut world = WorldTransforms::new(s);
        forward_kinematics(s, start, &mut world);
        let height = character_height(posed_bounds(rig, &world));
        let mut params = IkParams::default();
        if let Some(name) = &self.solver {
            params.solver = SolverKind::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = SolverKind::ALL.iter().map(|k| k.name()).collect();
                err(
                    "ik.solver".into(),
                    format!(
                        "unknown solver {name:?}; choose one of {}",
                        names.join(", ")
                    ),
                )
            })?;
        }
        let positive = |v: Option<f32>, what: &str, default: f32| -> Result<f32, PoseError> {
            match v {
                None => Ok(default),
                Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
                Some(x) => Err(err(
                    format!("ik.{what}"),
                    format!("{x} must be a finite number >= 0"),
                )),
            }
        };
        params.regularization =
            positive(self.regularization, "regularization", params.regularization)?;
        params.damping = positive(self.damping, "damping", params.damping)?;
        params.tolerance = positive(self.tolerance, "tolerance", params.tolerance)?;
        params.rotation_tolerance = positive(
            self.rotation_tolerance_deg.map(f32::to_radians),
            "rotation_tolerance_deg",
            params.rotation_tolerance,
        )?;
        params.max_iterations = self.max_iterations.unwrap_or(params.max_iterations);
        params.mode = match self.regularization_mode.as_deref() {
            None | Some("nullspace") => Regularization::NullSpace,
            Some("penalty") => Regularization::Penalty,
            Some(other) => {
                return Err(err(
                    "ik.regularization_mode".into(),
                    format!("{other:?} must be \"nullspace\" or \"penalty\""),
                ))
            }
        };
        params.jacobian = match self.jacobian.as_deref() {
            None | Some("analytic") => JacobianKind::Analytic,
            Some("fd") => JacobianKind::FiniteDifference,
            Some(other) => {
                return Err(err(
                    "ik.jacobian".into(),
                    format!("{other:?} must be \"analytic\" or \"fd\""),
                ))
            }
        };
        let mut targets = Vec::new();
        for (k, t) in self.targets.iter().enumerate() {
            let at = format!("ik.targets[{k}]");
            let node = joint(&t.joint, format!("{at}.joint"))?;
            let position = Vec3::from(t.position);
            if !position.is_finite() {
                return Err(err(format!("{at}.position"), "non-finite value".into()));
            }
            let rotation = match &t.rotation {
                Some(r) => Some(r.to_quat().map_err(|p| err(format!("{at}.rotation"), p))?),
                None => None,
            };
            targets.push(Target {
                node,
                position,
                rotation,
                weight: positive(t.weight, &format!("targets[{k}].weight"), 1.0)?,
                rotation_weight: positive(
                    t.rotation_weight,
                    &format!("targets[{k}].rotation_weight"),
                    0.1,
                )?,
            });
        }
        if targets.is_empty() {
            return Err(err(
                "ik.targets".into(),
                "the IK section has no targets".into(),
            ));
        }
        let mut stiffness = vec![1.0f32; n];
        for (name, &w) in &self.stiffness {
            let j = joint(name, format!("ik.stiffness.{name:?}"))?;
            if !(w.is_finite() && w > 0.0) {
                return Err(err(
                    format!("ik.stiffness.{name:?}"),
                    format!("{w} must be a finite number > 0"),
                ));
            }
            stiffness[j] = w;
        }
        let mut locked = vec![false; n];
        for (k, name) in self.locked.iter().enumerate() {
            locked[joint(name, format!("ik.locked[{k}]"))?] = true;
        }
        let mut limits = vec![None; n];
        for (name, spec) in &self.limits {
            let at = format!("ik.limits.{name:?}");
            let j = joint(name, at.clone())?;
            limits[j] = Some(spec.to_limit().map_err(|p| err(at, p))?);
        }
        let mut poles = Vec::new();
        for (name, &p) in &self.poles {
            let at = format!("ik.poles.{name:?}");
            let j = joint(name, at.clone())?;
            let p = Vec3::from(p);
            if !p.is_finite() {
                return Err(err(at, "non-finite value".into()));
            }
            poles.push((j, p));
        }
        let skin_ref = &rig.skins[skin];
        let mut movable = vec![false; n];
        for &j in &skin_ref.joints {
            movable[j] = true;
        }
        let root = if self.root_translation.unwrap_or(false) {
            Some(skin_ref.root.ok_or_else(|| {
                err(
                    "ik.root_translation".into(),
                    format!("skin {skin} has no common root to translate"),
                )
            })?)
        } else {
            None
        };
        let problem = IkProblem {
            targets,
            root,
            limits,
            stiffness,
            locked,
            poles,
            movable,
            rest_rotations: s.rest().iter().map(|t| t.rotation).collect(),
            height,
        };
        for &(mid, _) in &problem.poles {
            if super::pole::chain_end(s, &problem, mid).is_none() || s.parent(mid).is_none() {
                return Err(err(
                    format!("ik.poles.{:?}", s.name(mid)),
                    "a pole needs a parent joint above it and a target below it".into(),
                ));
            }
        }
        Ok((problem, params))
    }
}

/// A problem with no targets yet for skin `skin` of `rig` (tests and benchmarks add targets):
/// unlimited ball joints, unit stiffness, nothing locked.
pub fn open_problem(rig: &Rig, skin: usize, root_translation: bool) -> IkProblem {
    let s = &rig.skeleton;
    let n = s.len();
    let mut movable = vec![false; n];
    for &j in &rig.skins[skin].joints {
        movable[j] = true;
    }
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, &Pose::rest(s), &mut world);
    IkProblem {
        targets: Vec::new(),
        root: if root_translation {
            rig.skins[skin].root
        } else {
            None
        },
        limits: vec![None; n],
        stiffness: vec![1.0; n],
        locked: vec![false; n],
        poles: Vec::new(),
        movable,
        rest_rotations: s.rest().iter().map(|t| t.rotation).collect(),
        height: character_height(posed_bounds(rig, &world)),
    }
}
