//! The TRAC-IK style benchmark: N random reachable problems (four end effectors and the root),
//! each solved from the rest pose; solve rate, median and 95th-percentile iterations and time.

use super::random::{end_effectors, random_problem, RandomSettings, SplitMix64};
use super::spec::open_problem;
use super::{solve, IkParams, SolverKind, Workspace};
use crate::model::pose::Pose;
use crate::model::rig::Rig;

/// Results for one solver.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchResult {
    /// The solver.
    pub solver: SolverKind,
    /// Problems run.
    pub problems: usize,
    /// Problems solved to tolerance.
    pub solved: usize,
    /// Median iterations.
    pub median_iterations: usize,
    /// 95th-percentile iterations.
    pub p95_iterations: usize,
    /// Median solve time, µs.
    pub median_us: f64,
    /// 95th-percentile solve time, µs.
    pub p95_us: f64,
}

impl BenchResult {
    /// Solved fraction in percent.
    pub fn rate(&self) -> f64 {
        100.0 * self.solved as f64 / self.problems.max(1) as f64
    }
}

fn percentile<T: Copy + PartialOrd>(sorted: &[T], p: f64) -> T {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Runs `count` random problems on skin `skin` with `params` (its solver), seeded by `seed`.
/// With `root` the root translates (three more unknowns and a random root offset).
pub fn run(
    rig: &Rig,
    skin: usize,
    params: &IkParams,
    count: usize,
    seed: u64,
    root: bool,
) -> BenchResult {
    let base = open_problem(rig, skin, root);
    let effectors = end_effectors(rig, skin);
    let settings = RandomSettings {
        root_offset: if root { 0.1 } else { 0.0 },
        ..Default::default()
    };
    let mut rng = SplitMix64::new(seed);
    let rest = Pose::rest(&rig.skeleton);
    let mut ws: Option<Workspace> = None;
    let mut iterations = Vec::with_capacity(count);
    let mut times = Vec::with_capacity(count);
    let mut solved = 0;
    for _ in 0..count {
        let (problem, _) = random_problem(rig, skin, &effectors, &base, settings, &mut rng);
        let ws = ws.get_or_insert_with(|| Workspace::new(&rig.skeleton, &problem));
        let mut pose = rest.clone();
        match solve(&rig.skeleton, &problem, params, &mut pose, ws) {
            Ok(report) => {
                solved += report.converged as usize;
                iterations.push(report.iterations);
                times.push(report.time_us);
            }
            Err(_) => {
                iterations.push(params.max_iterations);
                times.push(f64::NAN);
            }
        }
    }
    iterations.sort_unstable();
    times.retain(|t| t.is_finite());
    times.sort_by(f64::total_cmp);
    let (median_us, p95_us) = if times.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        (percentile(&times, 0.5), percentile(&times, 0.95))
    };
    BenchResult {
        solver: params.solver,
        problems: count,
        solved,
        median_iterations: percentile(&iterations, 0.5),
        p95_iterations: percentile(&iterations, 0.95),
        median_us,
        p95_us,
    }
}
