//! The TRAC-IK style benchmark: N random reachable problems (four end effectors, and the root
//! with root translation), each solved from the rest pose; solve rate, median and
//! 95th-percentile iterations and time.
//!
//! The problems are random joint rotations (up to 0.6 rad per joint) and a random root offset
//! (up to a tenth of the character's size) turned into targets by FK, so some pose is known to
//! reach them; a seeded SplitMix64 makes them the same on every machine.

use super::error::IkError;
use super::params::{IkParams, SolverKind};
use super::problem::{IkProblem, IkTarget};
use super::random::{end_effectors, random_problem, RandomSettings, SplitMix64, ROOT_OFFSET};
use super::solve::solve;
use super::workspace::Workspace;
use crate::model::pose::Pose;
use crate::model::rig::Rig;

/// A set of random reachable problems on one skin of a rig.
#[derive(Debug, Clone)]
pub struct IkBenchmark {
    /// The problem every case shares (no targets).
    base: IkProblem,
    /// The targets of each case.
    cases: Vec<Vec<IkTarget>>,
    effectors: Vec<usize>,
}

/// A set of random problems other than the four limbs of [`IkBenchmark::new`]: any base problem
/// (its limits, stiffness and locks are kept, and the random poses respect the limits), any
/// effectors, only some joints turned at random, aim goals, and goals every case shares.
#[derive(Debug, Clone)]
pub struct BenchSpec<'a> {
    /// The problem every case shares; its targets are replaced.
    pub base: IkProblem,
    /// The nodes that get a goal where the random pose puts them.
    pub effectors: Vec<usize>,
    /// The joints turned at random (`None`: every free joint of the skin).
    pub moving: Option<&'a [usize]>,
    /// Each effector's goal adds an aim: its local X axis at a point one size along it.
    pub aim: bool,
    /// Goals added to every case after the effectors' (pins).
    pub shared: Vec<IkTarget>,
}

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
    /// Median solve time, µs (NaN when every solve was refused).
    pub median_us: f64,
    /// 95th-percentile solve time, µs (NaN when every solve was refused).
    pub p95_us: f64,
}

impl BenchResult {
    /// Solved fraction in percent.
    pub fn rate(&self) -> f64 {
        100.0 * self.solved as f64 / self.problems.max(1) as f64
    }
}

/// The value at fraction `p` of a sorted, non-empty slice.
fn percentile<T: Copy>(sorted: &[T], p: f64) -> T {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

impl IkBenchmark {
    /// The default number of problems.
    pub const DEFAULT_COUNT: usize = 500;
    /// The default seed.
    pub const DEFAULT_SEED: u64 = 1;

    /// `count` (≥ 1) random problems on skin `skin` of `rig`, seeded by `seed`, with the root
    /// translating (and offset at random) when `root_translation` is set.
    pub fn new(
        rig: &Rig,
        skin: usize,
        count: usize,
        seed: u64,
        root_translation: bool,
    ) -> Result<IkBenchmark, IkError> {
        let base = IkProblem::builder(rig, skin)
            .root_translation(root_translation)
            .build()?;
        let spec = BenchSpec {
            base,
            effectors: end_effectors(rig, skin),
            moving: None,
            aim: false,
            shared: Vec::new(),
        };
        IkBenchmark::from_spec(rig, skin, spec, count, seed)
    }

    /// `count` (≥ 1) random problems on skin `skin` of `rig` as `spec` says, seeded by `seed`;
    /// the root is offset at random when `spec.base` translates it.
    pub fn from_spec(
        rig: &Rig,
        skin: usize,
        spec: BenchSpec,
        count: usize,
        seed: u64,
    ) -> Result<IkBenchmark, IkError> {
        if count == 0 {
            return Err(IkError::NoProblems);
        }
        let settings = RandomSettings {
            root_offset: if spec.base.root().is_some() {
                ROOT_OFFSET
            } else {
                0.0
            },
            moving: spec.moving,
            aim: spec.aim,
            ..Default::default()
        };
        let mut rng = SplitMix64::new(seed);
        let cases = (0..count)
            .map(|_| {
                random_problem(rig, skin, &spec.effectors, &spec.base, settings, &mut rng).map(
                    |(p, _)| {
                        let mut targets = p.targets().to_vec();
                        targets.extend_from_slice(&spec.shared);
                        targets
                    },
                )
            })
            .collect::<Result<_, _>>()?;
        Ok(IkBenchmark {
            base: spec.base,
            cases,
            effectors: spec.effectors,
        })
    }

    /// The targeted nodes: the hands and feet when the rig names exactly four, otherwise the
    /// four leaf joints farthest from the root.
    pub fn effectors(&self) -> &[usize] {
        &self.effectors
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.cases.len()
    }

    /// Whether there are no problems (never, by construction).
    pub fn is_empty(&self) -> bool {
        self.cases.is_empty()
    }

    /// Problem `k` (to be solved from the rest pose).
    pub fn problem(&self, k: usize) -> Result<IkProblem, IkError> {
        self.base.with_targets(self.cases[k].iter().copied())
    }

    /// Solves every problem from the rest pose of `rig` with `params`.
    pub fn run(&self, rig: &Rig, params: &IkParams) -> BenchResult {
        let count = self.cases.len();
        let rest = Pose::rest(&rig.skeleton);
        let mut ws: Option<Workspace> = None;
        let mut iterations = Vec::with_capacity(count);
        let mut times = Vec::with_capacity(count);
        let mut solved = 0;
        for k in 0..count {
            let outcome = self.problem(k).and_then(|problem| {
                let ws = ws.get_or_insert_with(|| Workspace::new(&rig.skeleton, &problem));
                let mut pose = rest.clone();
                solve(&rig.skeleton, &problem, params, &mut pose, ws)
            });
            match outcome {
                Ok(report) => {
                    solved += report.converged as usize;
                    iterations.push(report.iterations);
                    times.push(report.time_us);
                }
                Err(_) => iterations.push(params.max_iterations),
            }
        }
        iterations.sort_unstable();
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
}
