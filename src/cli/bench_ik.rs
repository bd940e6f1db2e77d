//! `rigpose bench-ik`: the TRAC-IK style benchmark on a model.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::args::{self, Solvers};
use super::CliError;
use rigpose::{load_with, IkBenchmark, IkParams, SolverKind};

/// Arguments of `rigpose bench-ik`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    #[command(flatten)]
    pub load: super::load::LoadArgs,
    /// Number of random problems per solver, at least 1.
    #[arg(long, default_value_t = IkBenchmark::DEFAULT_COUNT, value_parser = args::at_least_one)]
    pub count: usize,
    /// Seed of the random problems.
    #[arg(long, default_value_t = IkBenchmark::DEFAULT_SEED)]
    pub seed: u64,
    /// Solvers to run: "all", or names separated by commas (dls, gauss-newton, jt, ccd,
    /// fabrik, two-bone).
    #[arg(long, default_value = "all", value_parser = args::solvers)]
    pub solvers: Solvers,
    /// Keep the root fixed (no root translation unknowns, no random root offset).
    #[arg(long)]
    pub fixed_root: bool,
    /// Iteration limit per problem.
    #[arg(long, default_value_t = IkParams::DEFAULT_MAX_ITERATIONS, value_parser = args::at_least_one)]
    pub max_iterations: usize,
}

/// Runs `rigpose bench-ik`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let file = load_with(&args.model, &args.load.options())?;
    if file.rig.skins.is_empty() {
        return Err(format!("{}: skins: the model has no skin", args.model.display()).into());
    }
    let rig = &file.rig;
    // Each solver moves the root unless the root is fixed or the solver cannot (two-bone).
    let moves_root = |s: SolverKind| !args.fixed_root && s.moves_root();
    let any_root = args.solvers.0.iter().any(|&s| moves_root(s));
    let all_root = args.solvers.0.iter().all(|&s| moves_root(s));
    let with_root = any_root
        .then(|| IkBenchmark::new(rig, 0, args.count, args.seed, true))
        .transpose()?;
    let fixed = (!all_root)
        .then(|| IkBenchmark::new(rig, 0, args.count, args.seed, false))
        .transpose()?;
    let effectors = with_root
        .as_ref()
        .or(fixed.as_ref())
        .map_or(&[][..], |b| b.effectors());
    let names: Vec<String> = effectors
        .iter()
        .map(|&e| match rig.skeleton.name(e) {
            "" => format!("node {}", rig.skeleton.source_index(e)),
            name => name.to_string(),
        })
        .collect();
    outln!(
        "{}: {} joints, targets {}{}, {} problems, seed {}",
        args.model.display(),
        rig.skins[0].joints.len(),
        names.join(", "),
        if any_root { " + root" } else { "" },
        args.count,
        args.seed
    );
    outln!("| solver | solved | median iterations | p95 iterations | median time | p95 time |");
    outln!("|---|---|---|---|---|---|");
    for &solver in &args.solvers.0 {
        let root = moves_root(solver);
        let bench = if root { &with_root } else { &fixed };
        let bench = bench
            .as_ref()
            .expect("made above for every solver it serves");
        let params = IkParams {
            solver,
            max_iterations: args.max_iterations,
            ..Default::default()
        };
        let r = bench.run(rig, &params);
        outln!(
            "| {}{} | {:.1}% | {} | {} | {:.1} µs | {:.1} µs |",
            solver.name(),
            // The header says "+ root"; a solver that does not move it says so.
            if any_root && !root {
                " (fixed root)"
            } else {
                ""
            },
            r.rate(),
            r.median_iterations,
            r.p95_iterations,
            r.median_us,
            r.p95_us
        );
    }
    Ok(ExitCode::SUCCESS)
}
