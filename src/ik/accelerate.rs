//! Anderson acceleration of the geometric solvers' iterations (CCD, FABRIK).
//!
//! Both solvers are fixed-point maps x ↦ F(x) on the pose. They converge linearly, and slowly
//! where chains meet or run nearly straight (two outstretched arms on one chest, both feet and
//! both hands on the hips): each iteration then moves the pose a little further much the same
//! way. Anderson acceleration (Anderson 1965; Walker & Ni 2011) keeps the last few iterations
//! and, after each, moves to the combination of their images that best cancels the
//! fixed-point residual g = F(x) − x:
//!
//! γ = argmin ‖g_k − ΔG·γ‖,  x_{k+1} = F(x_k) − ΔF·γ,
//!
//! with ΔG, ΔF the differences of successive residuals and images. The pose is read in one
//! chart fixed for the solve: per moving joint the rotation vector of its local rotation
//! relative to where the solve started, and the translations of the root and of stretched
//! bones' children in character sizes. The accelerated pose is projected on the limits and kept
//! only when it lowers the goals' cost ½‖r‖² below that of F(x_k); otherwise the plain
//! iteration stands and the history restarts. The solver's own iteration is unchanged, so
//! limits, locks, pins and chain lengths hold as they do in it.

use glam::Vec3;
use nalgebra::{SMatrix, SVector};

use super::problem::IkProblem;
use super::residual::{residuals, trial_cost};
use super::step::project_limits;
use super::workspace::Workspace;
use crate::model::pose::Pose;
use crate::model::rotation::{from_rotation_vector, rotation_vector};
use crate::model::skeleton::Skeleton;

/// How many past iterations the acceleration combines.
const DEPTH: usize = 5;

/// Tikhonov term of the small least-squares problem, relative to its diagonal.
const RIDGE: f64 = 1e-10;

/// The state of one accelerated solve; every buffer is allocated by [`Anderson::new`], before
/// the iteration loop.
#[derive(Debug, Clone)]
pub(crate) struct Anderson {
    /// The pose the chart is centred on (where the solve started).
    origin: Pose,
    /// Nodes whose translation is an unknown (the root, stretched bones' children).
    translated: Vec<usize>,
    /// x_k, the chart point of the pose the current iteration started from.
    x: Vec<f32>,
    /// F(x_k) and g_k of the previous iteration.
    f_prev: Vec<f32>,
    g_prev: Vec<f32>,
    /// The chart point of the current F(x_k), and its residual.
    f: Vec<f32>,
    g: Vec<f32>,
    /// Ring buffers of ΔF and ΔG columns, `DEPTH` × dimension.
    df: Vec<f32>,
    dg: Vec<f32>,
    /// Columns held, and the slot the next one goes in.
    held: usize,
    next: usize,
    /// Whether `f_prev`/`g_prev` hold the previous iteration.
    has_prev: bool,
}

impl Anderson {
    /// The accelerator of a solve of `problem` starting at `pose`.
    pub fn new(problem: &IkProblem, pose: &Pose) -> Anderson {
        let layout = &problem.layout;
        let translated: Vec<usize> = problem
            .root
            .into_iter()
            .chain(
                layout
                    .stretches
                    .iter()
                    .flat_map(|s| s.children.iter().copied()),
            )
            .collect();
        let dim = 3 * (layout.nodes.len() + translated.len());
        Anderson {
            origin: pose.clone(),
            translated,
            x: vec![0.0; dim],
            f_prev: vec![0.0; dim],
            g_prev: vec![0.0; dim],
            f: vec![0.0; dim],
            g: vec![0.0; dim],
            df: vec![0.0; DEPTH * dim],
            dg: vec![0.0; DEPTH * dim],
            held: 0,
            next: 0,
            has_prev: false,
        }
    }

    /// Records the pose an iteration starts from.
    pub fn begin(&mut self, problem: &IkProblem, pose: &Pose) {
        let mut x = std::mem::take(&mut self.x);
        self.read(problem, pose, &mut x);
        self.x = x;
    }

    /// After the iteration took the recorded pose to `pose` (whose FK is in `ws.world`): moves
    /// `pose` to the accelerated point when that lowers the cost; true when it did.
    pub fn accelerate(
        &mut self,
        skeleton: &Skeleton,
        problem: &IkProblem,
        pose: &mut Pose,
        ws: &mut Workspace,
    ) -> bool {
        let mut f = std::mem::take(&mut self.f);
        self.read(problem, pose, &mut f);
        self.f = f;
        for k in 0..self.g.len() {
            self.g[k] = self.f[k] - self.x[k];
        }
        if self.has_prev {
            let dim = self.g.len();
            let slot = self.next * dim;
            for k in 0..dim {
                self.df[slot + k] = self.f[k] - self.f_prev[k];
                self.dg[slot + k] = self.g[k] - self.g_prev[k];
            }
            self.next = (self.next + 1) % DEPTH;
            self.held = (self.held + 1).min(DEPTH);
        }
        self.f_prev.copy_from_slice(&self.f);
        self.g_prev.copy_from_slice(&self.g);
        self.has_prev = true;
        if self.held == 0 {
            return false;
        }
        let gamma = self.combination();
        // x_{k+1} = F(x_k) − ΔF·γ, into the trial pose.
        let dim = self.g.len();
        let mut point = std::mem::take(&mut self.x);
        point.copy_from_slice(&self.f);
        for (c, &weight) in gamma.iter().enumerate().take(self.held) {
            let column = &self.df[c * dim..(c + 1) * dim];
            for k in 0..dim {
                point[k] -= weight as f32 * column[k];
            }
        }
        ws.trial.locals.clone_from_slice(&pose.locals);
        self.write(problem, &point, &mut ws.trial);
        self.x = point;
        project_limits(problem, &mut ws.trial);
        let plain = residuals(problem, &ws.world, &mut ws.r);
        if trial_cost(skeleton, problem, ws) < plain {
            ws.accept_trial(pose);
            true
        } else {
            self.held = 0;
            self.next = 0;
            false
        }
    }

    /// γ = argmin ‖g − ΔG·γ‖ over the held columns, by the normal equations (ridge-regularised;
    /// the columns not held get γ = 0).
    fn combination(&self) -> SVector<f64, DEPTH> {
        let dim = self.g.len();
        let column = |c: usize| &self.dg[c * dim..(c + 1) * dim];
        let mut a = SMatrix::<f64, DEPTH, DEPTH>::identity();
        let mut b = SVector::<f64, DEPTH>::zeros();
        for i in 0..self.held {
            for j in 0..=i {
                let dot: f64 = column(i)
                    .iter()
                    .zip(column(j))
                    .map(|(&p, &q)| p as f64 * q as f64)
                    .sum();
                a[(i, j)] = dot;
                a[(j, i)] = dot;
            }
            b[i] = column(i)
                .iter()
                .zip(&self.g)
                .map(|(&p, &q)| p as f64 * q as f64)
                .sum();
        }
        let scale = (0..self.held).map(|i| a[(i, i)]).fold(0.0, f64::max);
        for i in 0..self.held {
            a[(i, i)] += RIDGE * scale.max(f64::MIN_POSITIVE);
        }
        a.cholesky().map_or(SVector::zeros(), |c| c.solve(&b))
    }

    /// The chart point of `pose`.
    fn read(&self, problem: &IkProblem, pose: &Pose, out: &mut [f32]) {
        let mut k = 0;
        let mut put = |v: Vec3| {
            out[k..k + 3].copy_from_slice(&v.to_array());
            k += 3;
        };
        for &j in &problem.layout.nodes {
            let from = self.origin.locals[j].rotation;
            put(rotation_vector(from.inverse() * pose.locals[j].rotation));
        }
        for &i in &self.translated {
            put(pose.locals[i].translation / problem.size);
        }
    }

    /// Sets the unknowns of `pose` to chart point `point`.
    fn write(&self, problem: &IkProblem, point: &[f32], pose: &mut Pose) {
        let at = |k: usize| Vec3::from_slice(&point[3 * k..3 * k + 3]);
        let nodes = &problem.layout.nodes;
        for (k, &j) in nodes.iter().enumerate() {
            let from = self.origin.locals[j].rotation;
            pose.locals[j].rotation = (from * from_rotation_vector(at(k))).normalize();
        }
        for (k, &i) in self.translated.iter().enumerate() {
            pose.locals[i].translation = at(nodes.len() + k) * problem.size;
        }
    }
}
