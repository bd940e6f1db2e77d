//! Per-solve state shared by the solvers: world transforms, residuals, Jacobians and scratch
//! vectors, allocated once before the iteration loop (no allocation inside it).
//!
//! Residuals are r = x̃ − f(θ): for each target three position rows √w·(x̃ − p)/h and, with a
//! goal rotation, three rows √w_r·log(R̃·R⁻¹). Lengths are divided by the character's height h so
//! damping, tolerances and the root-translation unknowns are scale-free (assimp rigs measure in
//! centimetres with scales of 100).

use glam::Vec3;
use nalgebra::{DMatrix, DVector};

use super::problem::{Dof, IkProblem, Layout};
use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
pub(crate) use crate::model::rotation::world_rotation;
use crate::model::rotation::{from_rotation_vector, rotation_vector};
use crate::model::skeleton::Skeleton;

/// Buffers reused across iterations and solves.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The unknowns.
    pub layout: Layout,
    /// World transforms of the current pose.
    pub world: WorldTransforms,
    /// A trial pose (step candidates, finite differences).
    pub trial: Pose,
    /// World transforms of the trial pose.
    pub trial_world: WorldTransforms,
    /// Jacobian of f, transposed: n × m (one column per residual row).
    pub jt: DMatrix<f64>,
    /// Jacobian of f: m × n.
    pub j: DMatrix<f64>,
    /// m × m system matrix (damped J·Jᵀ).
    pub a_m: DMatrix<f64>,
    /// Second m × m matrix (the null-space projector's J·Jᵀ).
    pub a_m2: DMatrix<f64>,
    /// n × n system matrix (penalty mode's JᵀJ + λI + μI).
    pub a_n: DMatrix<f64>,
    /// The reference pose θ_ref (the starting pose).
    pub reference: Pose,

    /// Residuals of the current pose (m).
    pub r: DVector<f64>,
    /// Residuals of the trial pose (m).
    pub r_trial: DVector<f64>,
    /// Scratch of length m.
    pub y: DVector<f64>,
    /// Scratch of length m.
    pub y2: DVector<f64>,
    /// Step (n).
    pub delta: DVector<f64>,
    /// Scratch of length n.
    pub z: DVector<f64>,
    /// Scratch of length n.
    pub z2: DVector<f64>,
    /// θ − θ_ref per DoF (n), scaled.
    pub offsets: Vec<f64>,
    /// θ − θ_ref of a trial pose (n).
    pub offsets_trial: Vec<f64>,
    /// Per entry of `layout.nodes`: the last trial step was cut by the joint's limit.
    pub blocked: Vec<bool>,
    /// Per entry of `layout.nodes`: the joint sits at its limit and is left out of the step.
    pub frozen: Vec<bool>,
}

impl Workspace {
    /// Buffers for `problem` on `skeleton`.
    pub fn new(skeleton: &Skeleton, problem: &IkProblem) -> Workspace {
        let layout = problem.layout(skeleton);
        let n = layout.dofs.len();
        let nodes = layout.nodes.len();
        let m = residual_count(problem);
        Workspace {
            layout,
            world: WorldTransforms::new(skeleton),
            trial: Pose::rest(skeleton),
            trial_world: WorldTransforms::new(skeleton),
            jt: DMatrix::zeros(n, m),
            j: DMatrix::zeros(m, n),
            a_m: DMatrix::zeros(m, m),
            a_m2: DMatrix::zeros(m, m),
            a_n: DMatrix::zeros(n, n),
            reference: Pose::rest(skeleton),

            r: DVector::zeros(m),
            r_trial: DVector::zeros(m),
            y: DVector::zeros(m),
            y2: DVector::zeros(m),
            delta: DVector::zeros(n),
            z: DVector::zeros(n),
            z2: DVector::zeros(n),
            offsets: vec![0.0; n],
            offsets_trial: vec![0.0; n],
            blocked: vec![false; nodes],
            frozen: vec![false; nodes],
        }
    }

    /// Makes the trial pose (with its FK and residuals) the current one, by swapping buffers.
    pub fn accept_trial(&mut self, pose: &mut Pose) {
        std::mem::swap(pose, &mut self.trial);
        std::mem::swap(&mut self.world, &mut self.trial_world);
        std::mem::swap(&mut self.r, &mut self.r_trial);
    }

    /// Number of unknowns.
    pub fn dofs(&self) -> usize {
        self.layout.dofs.len()
    }
}

/// Rows of the residual vector.
pub fn residual_count(problem: &IkProblem) -> usize {
    problem
        .targets
        .iter()
        .map(|t| if t.rotation.is_some() { 6 } else { 3 })
        .sum()
}

/// Fills `out` with r = x̃ − f(θ) for the pose whose world transforms are `world`; returns ½‖r‖².
pub fn residuals(problem: &IkProblem, world: &WorldTransforms, out: &mut DVector<f64>) -> f64 {
    let mut row = 0;
    let h = problem.height;
    for t in &problem.targets {
        let m = &world.matrices[t.node];
        let p = Vec3::from(m.translation);
        let w = t.weight.sqrt();
        let e = (t.position - p) * (w / h);
        out[row] = e.x as f64;
        out[row + 1] = e.y as f64;
        out[row + 2] = e.z as f64;
        row += 3;
        if let Some(goal) = t.rotation {
            let e = rotation_vector(goal * world_rotation(m).inverse()) * t.rotation_weight.sqrt();
            out[row] = e.x as f64;
            out[row + 1] = e.y as f64;
            out[row + 2] = e.z as f64;
            row += 3;
        }
    }
    0.5 * out.norm_squared()
}

/// The world direction of a rotation axis of `node` (its own frame, after its local rotation).
#[inline]
pub fn world_axis(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &WorldTransforms,
    node: usize,
    axis: Vec3,
) -> Vec3 {
    let local = pose.locals[node].rotation * axis;
    let a = match skeleton.parent(node) {
        Some(p) => world.matrices[p].transform_vector3(local),
        None => local,
    };
    a.normalize_or_zero()
}

/// J_r⁻¹(φ)·v, the inverse right Jacobian of SO(3) at rotation vector φ applied to v:
/// v + ½ φ×v + (1/θ² − (1 + cos θ)/(2θ sin θ)) φ×(φ×v).
pub fn right_jacobian_inverse(phi: Vec3, v: Vec3) -> Vec3 {
    let theta = phi.length();
    let c = if theta < 1e-4 {
        1.0 / 12.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let pv = phi.cross(v);
    v + 0.5 * pv + c * phi.cross(pv)
}

/// The analytic Jacobian of f (column-scaled by 1/√stiffness) into `ws.jt` and `ws.j`:
/// a × (p − p_j) for positions, a for rotations, the unit axes for the root translation.
pub fn analytic_jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &Pose,
    ws: &mut Workspace,
) {
    let h = problem.height;
    let Workspace {
        layout, world, jt, ..
    } = ws;
    jt.fill(0.0);
    for (c, dof) in layout.dofs.iter().enumerate() {
        let s = layout.scale[c];
        let mut row = 0;
        match *dof {
            Dof::RootTranslation(axis) => {
                for t in &problem.targets {
                    let w = t.weight.sqrt() * s;
                    jt[(c, row + axis)] = w as f64;
                    row += if t.rotation.is_some() { 6 } else { 3 };
                }
            }
            Dof::Rotation { node, axis } => {
                let a = world_axis(skeleton, pose, world, node, axis);
                let pj = Vec3::from(world.matrices[node].translation);
                for t in &problem.targets {
                    if skeleton.is_ancestor_or_self(node, t.node) {
                        let p = Vec3::from(world.matrices[t.node].translation);
                        let d = a.cross(p - pj) * (t.weight.sqrt() * s / h);
                        jt[(c, row)] = d.x as f64;
                        jt[(c, row + 1)] = d.y as f64;
                        jt[(c, row + 2)] = d.z as f64;
                        if let Some(goal) = t.rotation {
                            // The residual is log(R̃·R⁻¹); turning R by δ about a changes it by
                            // −J_r⁻¹(φ)·a·δ (exact, so large rotation errors converge too).
                            let phi = rotation_vector(
                                goal * world_rotation(&world.matrices[t.node]).inverse(),
                            );
                            let d = right_jacobian_inverse(phi, a) * (t.rotation_weight.sqrt() * s);
                            jt[(c, row + 3)] = d.x as f64;
                            jt[(c, row + 4)] = d.y as f64;
                            jt[(c, row + 5)] = d.z as f64;
                        }
                    }
                    row += if t.rotation.is_some() { 6 } else { 3 };
                }
            }
        }
    }
    ws.jt.transpose_to(&mut ws.j);
}

/// The Jacobian by central finite differences (for checking the analytic one), same layout.
pub fn finite_difference_jacobian(
    skeleton: &Skeleton,
    problem: &IkProblem,
    pose: &Pose,
    ws: &mut Workspace,
) {
    let n = ws.dofs();
    let eps = 1e-3f64;
    let m = ws.r.len();
    for c in 0..n {
        for (sign, target) in [(1.0, 0usize), (-1.0, 1)] {
            ws.delta.fill(0.0);
            ws.delta[c] = sign * eps;
            ws.trial.locals.clone_from(&pose.locals);
            apply_step_raw(
                skeleton,
                problem,
                &ws.layout,
                &ws.world,
                &mut ws.trial,
                &ws.delta,
            );
            forward_kinematics(skeleton, &ws.trial, &mut ws.trial_world);
            let buf = if target == 0 { &mut ws.y } else { &mut ws.y2 };
            residuals(problem, &ws.trial_world, buf);
        }
        for r in 0..m {
            // f = x̃ − r, so ∂f = −∂r.
            ws.jt[(c, r)] = -(ws.y[r] - ws.y2[r]) / (2.0 * eps);
        }
    }
    ws.jt.transpose_to(&mut ws.j);
}

/// Applies step `delta` (in scaled coordinates) to `pose` without limits: root translation in
/// world space converted to the root's parent frame, rotations R ← R·exp(Σ δ_k·s_k·axis_k).
pub fn apply_step_raw(
    skeleton: &Skeleton,
    problem: &IkProblem,
    layout: &Layout,
    world: &WorldTransforms,
    pose: &mut Pose,
    delta: &DVector<f64>,
) {
    if let Some(root) = problem.root {
        let d = Vec3::new(delta[0] as f32, delta[1] as f32, delta[2] as f32) * problem.height;
        let local = match skeleton.parent(root) {
            Some(p) => {
                let m = world.matrices[p].matrix3;
                if m.determinant().abs() > 1e-20 {
                    Vec3::from(m.inverse() * glam::Vec3A::from(d))
                } else {
                    Vec3::ZERO
                }
            }
            None => d,
        };
        pose.locals[root].translation += local;
    }
    for (node, range) in layout.nodes.iter().zip(&layout.node_dofs) {
        let mut v = Vec3::ZERO;
        for c in range.clone() {
            if let Dof::Rotation { axis, .. } = layout.dofs[c] {
                v += axis * (delta[c] as f32 * layout.scale[c]);
            }
        }
        let r = &mut pose.locals[*node].rotation;
        *r = (*r * from_rotation_vector(v)).normalize();
    }
}

/// Applies `delta` and then projects every limited joint onto its limit.
pub fn apply_step(
    skeleton: &Skeleton,
    problem: &IkProblem,
    layout: &Layout,
    world: &WorldTransforms,
    pose: &mut Pose,
    delta: &DVector<f64>,
) {
    apply_step_raw(skeleton, problem, layout, world, pose, delta);
    project_limits(problem, layout, pose);
}

/// Projects the moving joints onto their limits and records, per layout node, whether the
/// projection cut the rotation (the step pushed the joint against its limit).
pub fn project_limits_tracking(
    problem: &IkProblem,
    layout: &Layout,
    pose: &mut Pose,
    blocked: &mut [bool],
) {
    for (k, &node) in layout.nodes.iter().enumerate() {
        blocked[k] = false;
        if let Some(limit) = &problem.limits[node] {
            let rest = problem.rest_rotations[node];
            let offset = rest.inverse() * pose.locals[node].rotation;
            let projected = limit.project(offset);
            blocked[k] = projected.dot(offset).abs() < 1.0 - 1e-9;
            pose.locals[node].rotation = (rest * projected).normalize();
        }
    }
}

/// Zeroes the Jacobian columns of the frozen joints (their DoFs take no part in the step).
pub fn zero_frozen_columns(ws: &mut Workspace) {
    for (k, range) in ws.layout.node_dofs.iter().enumerate() {
        if ws.frozen[k] {
            for c in range.clone() {
                ws.jt.row_mut(c).fill(0.0);
                ws.j.column_mut(c).fill(0.0);
            }
        }
    }
}

/// Projects the moving joints onto their limits.
pub fn project_limits(problem: &IkProblem, layout: &Layout, pose: &mut Pose) {
    for &node in &layout.nodes {
        if let Some(limit) = &problem.limits[node] {
            let rest = problem.rest_rotations[node];
            let offset = rest.inverse() * pose.locals[node].rotation;
            pose.locals[node].rotation = (rest * limit.project(offset)).normalize();
        }
    }
}
