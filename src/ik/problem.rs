//! The IK problem in solver terms: targets on skeleton nodes, the degrees of freedom that may
//! move, joint limits, stiffness, and the character size that scales lengths.
//!
//! A problem is built once through [`IkProblemBuilder`], which checks every input (node indices,
//! finite targets and weights, limits with min ≤ max and unit axes, positive stiffness, poles
//! that have a chain to bend), so the solvers can trust it. Its per-node tables are private and
//! always the skeleton's length.
//!
//! The unknowns θ = (t0, R0, R1, …) of the course are laid out as a flat list of [`Dof`]s: three
//! world-space root translations (when enabled), then one rotation axis per free axis of each
//! joint on a path from a target up to the skin root. A ball joint has three axes, a hinge one,
//! an Euler limit with a fixed axis two (a universal joint); locked joints have none. Rotation
//! increments are applied in the joint's own frame, R_local ← R_local·exp(δ), so there is no
//! Euler parameterisation and no gimbal lock.

use glam::{Quat, Vec3};

use super::error::{IkError, NodeRole};
use super::limits::JointLimit;
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, posed_bounds};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::rotation::rotation_vector;
use crate::model::skeleton::Skeleton;

/// A world-space goal for one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkTarget {
    /// Skeleton index of the node whose origin should reach `position`.
    pub node: usize,
    /// Goal position in world (scene) space.
    pub position: Vec3,
    /// Optional goal world rotation (normalised by the builder).
    pub rotation: Option<Quat>,
    /// Weight w_i of the position residual. Default [`IkTarget::DEFAULT_WEIGHT`]; finite, ≥ 0.
    pub weight: f32,
    /// Weight of the rotation residual, in character sizes per radian. Default
    /// [`IkTarget::DEFAULT_ROTATION_WEIGHT`]; finite, ≥ 0.
    pub rotation_weight: f32,
}

impl IkTarget {
    /// 1.
    pub const DEFAULT_WEIGHT: f32 = 1.0;
    /// 0.1: one radian of rotation error counts as a tenth of the character's size.
    pub const DEFAULT_ROTATION_WEIGHT: f32 = 0.1;

    /// A position goal with the default weights and no rotation goal.
    pub fn new(node: usize, position: Vec3) -> IkTarget {
        IkTarget {
            node,
            position,
            rotation: None,
            weight: Self::DEFAULT_WEIGHT,
            rotation_weight: Self::DEFAULT_ROTATION_WEIGHT,
        }
    }
}

/// One scalar unknown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Dof {
    /// World-space translation of the root along axis 0, 1 or 2 (in units of the size).
    RootTranslation(usize),
    /// Rotation of `node` about `axis` in the node's own frame.
    Rotation {
        /// Skeleton index.
        node: usize,
        /// Unit axis in the node's frame.
        axis: Vec3,
    },
}

/// The unknowns of a problem, in solver order.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    /// All degrees of freedom.
    pub dofs: Vec<Dof>,
    /// Nodes with at least one rotation DoF, parent before child.
    pub nodes: Vec<usize>,
    /// For each entry of `nodes`, its DoF index range.
    pub node_dofs: Vec<std::ops::Range<usize>>,
    /// Per skeleton node, its position in `nodes` ([`Layout::NOT_MOVING`] when it has no DoF).
    pub position: Vec<u32>,
    /// Column scale 1/sqrt(stiffness) per DoF.
    pub scale: Vec<f32>,
    /// Rows of the residual vector: three per target, six with a goal rotation.
    pub rows: usize,
}

impl Layout {
    /// A node without DoFs in [`Layout::position`].
    pub const NOT_MOVING: u32 = u32::MAX;
}

/// A validated IK problem, built by [`IkProblem::builder`].
#[derive(Debug, Clone)]
pub struct IkProblem {
    pub(super) targets: Vec<IkTarget>,
    /// The node translated when root translation is enabled.
    pub(super) root: Option<usize>,
    /// Per node: joint limit, if any.
    pub(super) limits: Vec<Option<JointLimit>>,
    /// Per node: stiffness (> 0; 1 is neutral; larger moves less).
    pub(super) stiffness: Vec<f32>,
    /// Per node: may rotate (a joint of the skin, not locked).
    pub(super) free: Vec<bool>,
    /// Pole targets: (middle node, world position) for two-joint chains.
    pub(super) poles: Vec<(usize, Vec3)>,
    /// Rest rotations, the reference of the limits.
    pub(super) rest_rotations: Vec<Quat>,
    /// The character's size: the unit of lengths and tolerances.
    pub(super) size: f32,
    /// The unknowns, derived from the above.
    pub(super) layout: Layout,
    /// The parent of every node of the skeleton the problem was built for.
    parents: Vec<u32>,
}

impl IkProblem {
    /// A builder for a problem on the joints of skin `skin` of `rig`: unlimited ball joints, unit
    /// stiffness, nothing locked, the root fixed, and the character size of the rest pose.
    pub fn builder(rig: &Rig, skin: usize) -> IkProblemBuilder<'_> {
        IkProblemBuilder {
            rig,
            skin,
            root_translation: false,
            targets: Vec::new(),
            limits: Vec::new(),
            stiffness: Vec::new(),
            locked: Vec::new(),
            poles: Vec::new(),
            size: None,
        }
    }

    /// The goals, in the order given (rotations normalised).
    pub fn targets(&self) -> &[IkTarget] {
        &self.targets
    }

    /// The node that translates when root translation is on.
    pub fn root(&self) -> Option<usize> {
        self.root
    }

    /// The character's size, the unit of lengths and relative tolerances.
    pub fn size(&self) -> f32 {
        self.size
    }

    /// The limit of `node`, if any.
    pub fn limit(&self, node: usize) -> Option<&JointLimit> {
        self.limits.get(node)?.as_ref()
    }

    /// Every limited node with its limit, in skeleton order.
    pub fn limits(&self) -> impl Iterator<Item = (usize, &JointLimit)> {
        self.limits
            .iter()
            .enumerate()
            .filter_map(|(i, l)| Some((i, l.as_ref()?)))
    }

    /// The rest rotation of `node`, which its limit is relative to.
    pub fn rest_rotation(&self, node: usize) -> Quat {
        self.rest_rotations[node]
    }

    /// The pole positions by middle node.
    pub fn poles(&self) -> &[(usize, Vec3)] {
        &self.poles
    }

    /// The same problem with other targets (same rig, root, limits, stiffness, locks, poles and
    /// size), checked as the builder checks them.
    pub fn with_targets(
        &self,
        targets: impl IntoIterator<Item = IkTarget>,
    ) -> Result<IkProblem, IkError> {
        let mut problem = IkProblem {
            targets: check_targets(targets.into_iter().collect(), self.parents.len())?,
            ..self.clone()
        };
        check_poles(&problem)?;
        problem.layout = problem.compute_layout();
        Ok(problem)
    }

    /// Checks that the problem was built for `skeleton` (the same hierarchy).
    pub fn validate(&self, skeleton: &Skeleton) -> Result<(), IkError> {
        if skeleton.parents() != self.parents.as_slice() {
            return Err(IkError::WrongSkeleton {
                expected: self.parents.len(),
                found: skeleton.len(),
            });
        }
        Ok(())
    }

    /// Whether the joint at `node` may rotate (a joint of the skin that is not locked).
    pub(crate) fn is_free(&self, node: usize) -> bool {
        self.free[node]
    }

    fn parent(&self, node: usize) -> Option<usize> {
        match self.parents[node] {
            crate::model::skeleton::NO_PARENT => None,
            p => Some(p as usize),
        }
    }

    /// `node` and its ancestors, upward.
    fn up_from(&self, node: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(Some(node), |&j| self.parent(j))
    }

    /// The joints that can influence some target: ancestors of each target node (the node
    /// itself too when it has a rotation goal) that are free.
    fn compute_layout(&self) -> Layout {
        let n = self.parents.len();
        let mut active = vec![false; n];
        for t in &self.targets {
            let first = if t.rotation.is_some() {
                Some(t.node)
            } else {
                self.parent(t.node)
            };
            for j in first.into_iter().flat_map(|f| self.up_from(f)) {
                if active[j] {
                    // An earlier walk passed here and marked every free joint above.
                    break;
                }
                // A joint that may not move does not stop its ancestors from moving.
                active[j] = self.free[j];
            }
        }
        let mut dofs = Vec::new();
        let mut scale = Vec::new();
        if self.root.is_some() {
            for k in 0..3 {
                dofs.push(Dof::RootTranslation(k));
                scale.push(1.0);
            }
        }
        let mut nodes = Vec::new();
        let mut node_dofs = Vec::new();
        let mut position = vec![Layout::NOT_MOVING; n];
        for j in (0..n).filter(|&j| active[j]) {
            let start = dofs.len();
            for axis in free_axes(self.limits[j].as_ref()) {
                dofs.push(Dof::Rotation { node: j, axis });
                scale.push(1.0 / self.stiffness[j].max(1e-6).sqrt());
            }
            if dofs.len() > start {
                position[j] = nodes.len() as u32;
                nodes.push(j);
                node_dofs.push(start..dofs.len());
            }
        }
        let rows = self
            .targets
            .iter()
            .map(|t| if t.rotation.is_some() { 6 } else { 3 })
            .sum();
        Layout {
            dofs,
            nodes,
            node_dofs,
            position,
            scale,
            rows,
        }
    }

    /// The reference pose offset of every DoF: `θ − θ_ref` in the solver's coordinates, as the
    /// rotation vector log(R_ref⁻¹·R) projected on each axis and the root offset over the size.
    pub(crate) fn offset_from_reference(&self, pose: &Pose, reference: &Pose, out: &mut [f64]) {
        for (k, dof) in self.layout.dofs.iter().enumerate() {
            out[k] = match *dof {
                Dof::RootTranslation(axis) => {
                    let root = self.root.unwrap_or(0);
                    ((pose.locals[root].translation - reference.locals[root].translation)[axis]
                        / self.size) as f64
                }
                Dof::Rotation { node, axis } => {
                    let d = reference.locals[node].rotation.inverse() * pose.locals[node].rotation;
                    rotation_vector(d).dot(axis) as f64
                }
            };
        }
    }
}

/// The free rotation axes of a joint under `limit`, in the joint's frame.
fn free_axes(limit: Option<&JointLimit>) -> Vec<Vec3> {
    match limit {
        Some(JointLimit::Hinge { axis, .. }) => vec![*axis],
        Some(JointLimit::Euler { min, max, .. }) => (0..3)
            .filter(|&k| max[k] > min[k])
            .map(|k| [Vec3::X, Vec3::Y, Vec3::Z][k])
            .collect(),
        _ => vec![Vec3::X, Vec3::Y, Vec3::Z],
    }
}

/// Checks node indices, positions, rotations and weights; normalises goal rotations.
fn check_targets(mut targets: Vec<IkTarget>, nodes: usize) -> Result<Vec<IkTarget>, IkError> {
    for (k, t) in targets.iter_mut().enumerate() {
        if t.node >= nodes {
            return Err(IkError::NodeOutOfRange {
                role: NodeRole::Target(k),
                node: t.node,
                nodes,
            });
        }
        if !t.position.is_finite() {
            return Err(IkError::NonFiniteTarget { target: k });
        }
        if let Some(q) = t.rotation {
            if !q.is_finite() || q.length_squared() < 1e-12 {
                return Err(IkError::BadTargetRotation { target: k });
            }
            t.rotation = Some(q.normalize());
        }
        for (what, value) in [("weight", t.weight), ("rotation_weight", t.rotation_weight)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(IkError::BadWeight {
                    target: k,
                    what,
                    value,
                });
            }
        }
    }
    Ok(targets)
}

/// Checks that every pole has a parent joint above it and a target below it.
fn check_poles(problem: &IkProblem) -> Result<(), IkError> {
    for &(mid, position) in &problem.poles {
        if !position.is_finite() {
            return Err(IkError::BadPole {
                node: mid,
                why: "the pole position is not finite",
            });
        }
        if problem.parent(mid).is_none() {
            return Err(IkError::BadPole {
                node: mid,
                why: "a pole needs a parent joint above its middle joint",
            });
        }
        if !problem.targets.is_empty() && problem.chain_end(mid).is_none() {
            return Err(IkError::BadPole {
                node: mid,
                why: "a pole needs a target below its middle joint",
            });
        }
    }
    Ok(())
}

impl IkProblem {
    /// The end effector of the chain bent at `mid`: the nearest target strictly below it.
    pub(crate) fn chain_end(&self, mid: usize) -> Option<usize> {
        self.targets
            .iter()
            .map(|t| t.node)
            .filter(|&n| n != mid && self.up_from(n).any(|a| a == mid))
            .min_by_key(|&n| self.up_from(n).count())
    }
}

/// Collects the parts of an [`IkProblem`]; [`IkProblemBuilder::build`] checks them.
#[derive(Debug, Clone)]
pub struct IkProblemBuilder<'a> {
    rig: &'a Rig,
    skin: usize,
    root_translation: bool,
    targets: Vec<IkTarget>,
    limits: Vec<(usize, JointLimit)>,
    stiffness: Vec<(usize, f32)>,
    locked: Vec<usize>,
    poles: Vec<(usize, Vec3)>,
    size: Option<f32>,
}

impl IkProblemBuilder<'_> {
    /// Lets the skin's root translate (three more unknowns). Default off.
    pub fn root_translation(mut self, on: bool) -> Self {
        self.root_translation = on;
        self
    }

    /// Adds a goal.
    pub fn target(mut self, target: IkTarget) -> Self {
        self.targets.push(target);
        self
    }

    /// Adds goals.
    pub fn targets(mut self, targets: impl IntoIterator<Item = IkTarget>) -> Self {
        self.targets.extend(targets);
        self
    }

    /// Limits joint `node` (a later limit of the same node replaces an earlier one).
    pub fn limit(mut self, node: usize, limit: JointLimit) -> Self {
        self.limits.push((node, limit));
        self
    }

    /// Makes joint `node` stiffer (k > 1 moves less) or more willing (k < 1). Default 1.
    pub fn stiffness(mut self, node: usize, k: f32) -> Self {
        self.stiffness.push((node, k));
        self
    }

    /// Keeps joint `node` from moving.
    pub fn lock(mut self, node: usize) -> Self {
        self.locked.push(node);
        self
    }

    /// Bends the two-joint chain whose middle joint is `middle` toward a world point.
    pub fn pole(mut self, middle: usize, position: Vec3) -> Self {
        self.poles.push((middle, position));
        self
    }

    /// The character size that scales lengths and tolerances. Default: the largest side of the
    /// rest pose's bounds.
    pub fn size(mut self, size: f32) -> Self {
        self.size = Some(size);
        self
    }

    /// Checks everything and builds the problem.
    pub fn build(self) -> Result<IkProblem, IkError> {
        let rig = self.rig;
        let s = &rig.skeleton;
        let n = s.len();
        let skin = rig.skins.get(self.skin).ok_or(IkError::NoSuchSkin {
            skin: self.skin,
            skins: rig.skins.len(),
        })?;
        let in_range = |role: NodeRole, node: usize| {
            if node < n {
                Ok(node)
            } else {
                Err(IkError::NodeOutOfRange {
                    role,
                    node,
                    nodes: n,
                })
            }
        };
        let mut free = vec![false; n];
        for &j in &skin.joints {
            free[j] = true;
        }
        for &j in &self.locked {
            free[in_range(NodeRole::Locked, j)?] = false;
        }
        let mut limits = vec![None; n];
        for &(j, limit) in &self.limits {
            let j = in_range(NodeRole::Limit, j)?;
            limit
                .validate()
                .map_err(|problem| IkError::BadLimit { node: j, problem })?;
            limits[j] = Some(limit);
        }
        let mut stiffness = vec![1.0f32; n];
        for &(j, k) in &self.stiffness {
            let j = in_range(NodeRole::Stiffness, j)?;
            if !(k.is_finite() && k > 0.0) {
                return Err(IkError::BadStiffness { node: j, value: k });
            }
            stiffness[j] = k;
        }
        for &(j, _) in &self.poles {
            in_range(NodeRole::Pole, j)?;
        }
        let root = if self.root_translation {
            Some(skin.root.ok_or(IkError::NoRoot { skin: self.skin })?)
        } else {
            None
        };
        let size = match self.size {
            Some(size) => size,
            None => {
                let mut world = WorldTransforms::new(s);
                forward_kinematics(s, &Pose::rest(s), &mut world);
                character_size(posed_bounds(rig, &world))
            }
        };
        if !(size.is_finite() && size > 0.0) {
            return Err(IkError::BadSize(size));
        }
        let mut problem = IkProblem {
            targets: check_targets(self.targets, n)?,
            root,
            limits,
            stiffness,
            free,
            poles: self.poles,
            rest_rotations: s.rest().iter().map(|t| t.rotation).collect(),
            size,
            layout: Layout {
                dofs: Vec::new(),
                nodes: Vec::new(),
                node_dofs: Vec::new(),
                position: Vec::new(),
                scale: Vec::new(),
                rows: 0,
            },
            parents: s.parents().to_vec(),
        };
        check_poles(&problem)?;
        problem.layout = problem.compute_layout();
        Ok(problem)
    }
}
