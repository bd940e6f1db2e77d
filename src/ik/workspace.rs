//! Per-solve state shared by the solvers: world transforms, residuals, Jacobians and scratch
//! vectors, allocated once before the iteration loop (no allocation inside it).
//!
//! The normal equations are solved in the smaller of their two forms: with m residual rows and n
//! unknowns, (J·Jᵀ + μI)·y = r, δ = Jᵀ·y when m ≤ n (a few targets on a long skeleton, the usual
//! case), and the equivalent (Jᵀ·J + μI)·δ = Jᵀ·r when m > n (many targets on few joints). The
//! workspace holds the k × k system matrices of its form, k = min(m, n), so neither memory nor
//! time grows with the square of the larger side.

use nalgebra::{DMatrix, DVector};

use super::normal::Block;
use super::problem::IkProblem;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skeleton::Skeleton;

/// Which form of the normal equations a workspace solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Form {
    /// m × m: J·Jᵀ (rows ≤ unknowns).
    Rows,
    /// n × n: Jᵀ·J (rows > unknowns).
    Unknowns,
}

/// The sizes a workspace is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shape {
    /// Skeleton nodes.
    nodes: usize,
    /// Unknowns n.
    dofs: usize,
    /// Residual rows m.
    rows: usize,
    /// Joints with at least one unknown.
    moving: usize,
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} nodes, {} unknowns, {} residual rows, {} moving joints",
            self.nodes, self.dofs, self.rows, self.moving
        )
    }
}

fn shape(skeleton: &Skeleton, problem: &IkProblem) -> Shape {
    Shape {
        nodes: skeleton.len(),
        dofs: problem.layout.dofs.len(),
        rows: problem.layout.rows,
        moving: problem.layout.nodes.len(),
    }
}

/// Buffers reused across iterations and across solves of problems of the same shape (same
/// skeleton, unknowns and residual rows). Create one with [`Workspace::new`] and pass it to
/// [`super::solve`].
#[derive(Debug, Clone)]
pub struct Workspace {
    shape: Shape,
    /// The form of the normal equations.
    pub(crate) form: Form,
    /// World transforms of the current pose.
    pub(crate) world: WorldTransforms,
    /// A trial pose (step candidates, finite differences).
    pub(crate) trial: Pose,
    /// World transforms of the trial pose.
    pub(crate) trial_world: WorldTransforms,
    /// The reference pose θ_ref (the starting pose).
    pub(crate) reference: Pose,
    /// Jacobian of f, transposed: n × m (one column per residual row).
    pub(crate) jt: DMatrix<f64>,
    /// The unknowns of each target's block of the Jacobian (rows form), see `blocks`.
    pub(crate) pattern: Vec<usize>,
    /// The targets' nodes and their ancestors (and the root's), in skeleton order: what the
    /// trials' FK computes (filled by `normal::prepare`).
    pub(crate) chain_nodes: Vec<usize>,
    /// Per skeleton node, scratch marks.
    pub(crate) marks: Vec<bool>,
    /// Per target, its block of the Jacobian (rows form; filled by `normal::prepare`).
    pub(crate) blocks: Vec<Block>,
    /// k × k system matrix (damped, consumed by the factorisation).
    pub(crate) system: DMatrix<f64>,
    /// k × k undamped Gram matrix (J·Jᵀ or Jᵀ·J).
    pub(crate) gram: DMatrix<f64>,
    /// The Tikhonov term of `gram` while it matches the current Jacobian, else `None`.
    pub(crate) gram_eps: Option<f64>,
    /// Residuals of the current pose (m).
    pub(crate) r: DVector<f64>,
    /// Residuals of the trial pose (m).
    pub(crate) r_trial: DVector<f64>,
    /// Scratch of length m.
    pub(crate) y: DVector<f64>,
    /// Scratch of length m.
    pub(crate) y2: DVector<f64>,
    /// Step (n).
    pub(crate) delta: DVector<f64>,
    /// Scratch of length n.
    pub(crate) z: DVector<f64>,
    /// Scratch of length n.
    pub(crate) z2: DVector<f64>,
    /// θ − θ_ref per DoF (n), scaled.
    pub(crate) offsets: Vec<f64>,
    /// θ − θ_ref of a trial pose (n).
    pub(crate) offsets_trial: Vec<f64>,
    /// World direction of each rotation unknown's axis (n).
    pub(crate) axes: Vec<glam::Vec3>,
    /// Column indices of one target's non-zero Jacobian entries (n).
    pub(crate) nonzero: Vec<usize>,
    /// Those entries of the target's rows, gathered (6n).
    pub(crate) block: Vec<f64>,
    /// Per moving joint: the last trial step was cut by the joint's limit.
    pub(crate) blocked: Vec<bool>,
    /// Per moving joint: the joint sits at its limit and is left out of the step.
    pub(crate) frozen: Vec<bool>,
}

impl Workspace {
    /// Buffers for `problem` on `skeleton`.
    pub fn new(skeleton: &Skeleton, problem: &IkProblem) -> Workspace {
        let shape = shape(skeleton, problem);
        let (n, m) = (shape.dofs, shape.rows);
        let (form, k) = if m <= n {
            (Form::Rows, m)
        } else {
            (Form::Unknowns, n)
        };
        Workspace {
            shape,
            form,
            world: WorldTransforms::new(skeleton),
            trial: Pose::rest(skeleton),
            trial_world: WorldTransforms::new(skeleton),
            reference: Pose::rest(skeleton),
            jt: DMatrix::zeros(n, m),
            // Each target's chain holds at most n unknowns, and a target has 3 rows or more.
            pattern: Vec::with_capacity(if form == Form::Rows { (m / 3) * n } else { 0 }),
            blocks: Vec::with_capacity(m / 3),
            chain_nodes: Vec::with_capacity(shape.nodes),
            marks: vec![false; shape.nodes],
            system: DMatrix::zeros(k, k),
            gram: DMatrix::zeros(k, k),
            gram_eps: None,
            r: DVector::zeros(m),
            r_trial: DVector::zeros(m),
            y: DVector::zeros(m),
            y2: DVector::zeros(m),
            delta: DVector::zeros(n),
            z: DVector::zeros(n),
            z2: DVector::zeros(n),
            offsets: vec![0.0; n],
            offsets_trial: vec![0.0; n],
            axes: vec![glam::Vec3::ZERO; n],
            nonzero: Vec::with_capacity(n),
            block: Vec::with_capacity(6 * n),
            blocked: vec![false; shape.moving],
            frozen: vec![false; shape.moving],
        }
    }

    /// Whether this workspace fits `problem` on `skeleton`; `Err` names both shapes.
    pub(crate) fn check_fits(
        &self,
        skeleton: &Skeleton,
        problem: &IkProblem,
    ) -> Result<(), (String, String)> {
        let wanted = shape(skeleton, problem);
        if wanted == self.shape {
            Ok(())
        } else {
            Err((self.shape.to_string(), wanted.to_string()))
        }
    }

    /// The side of the square system the solver factorises: min(residual rows, unknowns).
    pub fn system_size(&self) -> usize {
        self.system.nrows()
    }

    /// Makes the trial pose (with its FK and residuals) the current one, by swapping buffers.
    pub(crate) fn accept_trial(&mut self, pose: &mut Pose) {
        std::mem::swap(pose, &mut self.trial);
        std::mem::swap(&mut self.world, &mut self.trial_world);
        std::mem::swap(&mut self.r, &mut self.r_trial);
    }

    /// Number of unknowns.
    pub(crate) fn dofs(&self) -> usize {
        self.shape.dofs
    }
}
