//! The IK problem in solver terms: targets on skeleton nodes, the degrees of freedom that may
//! move, joint limits, stiffness, and the reference pose the regularisation pulls toward.
//!
//! The unknowns θ = (t0, R0, R1, …) of the course are laid out as a flat list of [`Dof`]s: three
//! world-space root translations (when enabled), then one rotation axis per free axis of each
//! joint on a path from a target up to the skin root. A ball joint has three axes, a hinge one,
//! an Euler limit with a fixed axis two (a universal joint); locked joints have none. Rotation
//! increments are applied in the joint's own frame, R_local ← R_local·exp(δ), so there is no
//! Euler parameterisation and no gimbal lock.

use glam::{Quat, Vec3};

use crate::model::pose::Pose;
use crate::model::rotation::{rotation_vector, EulerOrder};
use crate::model::skeleton::Skeleton;

/// A world-space goal for one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Skeleton index of the node whose origin should reach `position`.
    pub node: usize,
    /// Goal position in world (scene) space.
    pub position: Vec3,
    /// Optional goal world rotation.
    pub rotation: Option<Quat>,
    /// Weight w_i of the position residual (default 1).
    pub weight: f32,
    /// Weight of the rotation residual, in height units per radian (default 0.1).
    pub rotation_weight: f32,
}

/// A joint limit, relative to the joint's rest rotation: R_local = R_rest·R_offset, with
/// R_offset constrained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// One degree of freedom about `axis` (joint frame), angle in [min, max] radians.
    Hinge {
        /// Unit axis in the joint's frame.
        axis: Vec3,
        /// Smallest angle, radians.
        min: f32,
        /// Largest angle, radians.
        max: f32,
    },
    /// Swing of `axis` within a cone of `max_swing`, twist about `axis` in [twist_min, twist_max].
    Cone {
        /// Unit twist axis in the joint's frame (usually the bone direction).
        axis: Vec3,
        /// Largest swing angle, radians.
        max_swing: f32,
        /// Smallest twist, radians.
        twist_min: f32,
        /// Largest twist, radians.
        twist_max: f32,
    },
    /// Euler angles in `order` within a box (radians); an axis with min == max is fixed, so
    /// two free axes make a universal joint.
    Euler {
        /// Composition order (first axis applied leftmost: XYZ is Rx·Ry·Rz).
        order: EulerOrder,
        /// Smallest angle per axis x, y, z.
        min: Vec3,
        /// Largest angle per axis x, y, z.
        max: Vec3,
    },
}

/// How the regularisation toward the reference pose acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regularization {
    /// In the null space of the targets' Jacobian: it never keeps a reachable target from being
    /// reached (task-priority behaviour). The default.
    NullSpace,
    /// The course's plain penalty (λ/2)(θ−θ_ref)ᵀW(θ−θ_ref): a trade-off of accuracy against
    /// staying close.
    Penalty,
}

/// One scalar unknown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dof {
    /// World-space translation of the root along axis 0, 1 or 2 (in units of height).
    RootTranslation(usize),
    /// Rotation of `node` about `axis` in the node's own frame.
    Rotation {
        /// Skeleton index.
        node: usize,
        /// Unit axis in the node's frame.
        axis: Vec3,
    },
}

/// A validated IK problem.
#[derive(Debug, Clone)]
pub struct IkProblem {
    /// The goals.
    pub targets: Vec<Target>,
    /// The node translated when root translation is enabled.
    pub root: Option<usize>,
    /// Per node: joint limit, if any.
    pub limits: Vec<Option<Limit>>,
    /// Per node: stiffness (≥ 1e-6; 1 is neutral; larger moves less).
    pub stiffness: Vec<f32>,
    /// Per node: locked (never moves).
    pub locked: Vec<bool>,
    /// Pole targets: (middle node, world position) for two-joint chains.
    pub poles: Vec<(usize, Vec3)>,
    /// Nodes that may rotate (joints of the skin), per node.
    pub movable: Vec<bool>,
    /// Rest rotations, the reference of the limits.
    pub rest_rotations: Vec<Quat>,
    /// The character's height: the unit of lengths and tolerances.
    pub height: f32,
}

/// The unknowns of a problem, in solver order.
#[derive(Debug, Clone)]
pub struct Layout {
    /// All degrees of freedom.
    pub dofs: Vec<Dof>,
    /// Nodes with at least one rotation DoF, parent before child.
    pub nodes: Vec<usize>,
    /// For each entry of `nodes`, its DoF index range.
    pub node_dofs: Vec<std::ops::Range<usize>>,
    /// Column scale 1/sqrt(stiffness) per DoF.
    pub scale: Vec<f32>,
}

impl IkProblem {
    /// The joints that can influence some target: ancestors of each target node (the node
    /// itself too when it has a rotation goal) that are movable and not locked.
    pub fn layout(&self, skeleton: &Skeleton) -> Layout {
        let n = skeleton.len();
        let mut active = vec![false; n];
        for t in &self.targets {
            let mut node = if t.rotation.is_some() {
                Some(t.node)
            } else {
                skeleton.parent(t.node)
            };
            while let Some(j) = node {
                if self.movable[j] && !self.locked[j] {
                    active[j] = true;
                }
                node = skeleton.parent(j);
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
        for j in (0..n).filter(|&j| active[j]) {
            let start = dofs.len();
            for axis in free_axes(self.limits[j].as_ref()) {
                dofs.push(Dof::Rotation { node: j, axis });
                scale.push(1.0 / self.stiffness[j].max(1e-6).sqrt());
            }
            if dofs.len() > start {
                nodes.push(j);
                node_dofs.push(start..dofs.len());
            }
        }
        Layout {
            dofs,
            nodes,
            node_dofs,
            scale,
        }
    }

    /// The reference pose offset of every DoF: `θ − θ_ref` in the solver's coordinates, as the
    /// rotation vector log(R_ref⁻¹·R) projected on each axis and the root offset over height.
    pub fn offset_from_reference(
        &self,
        layout: &Layout,
        pose: &Pose,
        reference: &Pose,
        out: &mut [f64],
    ) {
        for (k, dof) in layout.dofs.iter().enumerate() {
            out[k] = match *dof {
                Dof::RootTranslation(axis) => {
                    let root = self.root.unwrap_or(0);
                    ((pose.locals[root].translation - reference.locals[root].translation)[axis]
                        / self.height) as f64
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
fn free_axes(limit: Option<&Limit>) -> Vec<Vec3> {
    match limit {
        Some(Limit::Hinge { axis, .. }) => vec![*axis],
        Some(Limit::Euler { min, max, .. }) => (0..3)
            .filter(|&k| max[k] > min[k])
            .map(|k| [Vec3::X, Vec3::Y, Vec3::Z][k])
            .collect(),
        _ => vec![Vec3::X, Vec3::Y, Vec3::Z],
    }
}
