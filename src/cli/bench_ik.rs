//! `rigpose bench-ik`: the TRAC-IK style benchmark on a model.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args as ClapArgs;

use super::CliError;
use rigpose::load;
use rigpose::{IkBenchmark, IkParams, SolverKind};

/// Arguments of `rigpose bench-ik`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The model (.gltf or .glb).
    pub model: PathBuf,
    /// Number of random problems per solver.
    #[arg(long, default_value_t = 500)]
    pub count: usize,
    /// Seed of the random problems.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Solvers to run (comma-separated names, or "all").
    #[arg(long, default_value = "all")]
    pub solvers: String,
    /// Keep the root fixed (no root translation unknowns, no random root offset).
    #[arg(long)]
    pub fixed_root: bool,
    /// Iteration limit per problem.
    #[arg(long, default_value_t = IkParams::DEFAULT_MAX_ITERATIONS)]
    pub max_iterations: usize,
}

/// Runs `rigpose bench-ik`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let file = load(&args.model)?;
    if file.rig.skins.is_empty() {
        return Err(format!("{}: skins: the model has no skin", args.model.display()).into());
    }
    let solvers: Vec<SolverKind> = if args.solvers == "all" {
        SolverKind::ALL.to_vec()
    } else {
        args.solvers
            .split(',')
            .map(|s| {
                SolverKind::from_name(s.trim())
                    .ok_or_else(|| CliError::from(format!("--solvers: unknown solver {s:?}")))
            })
            .collect::<Result<_, _>>()?
    };
    let with_root = IkBenchmark::new(&file.rig, 0, args.count, args.seed, !args.fixed_root)?;
    let fixed_root = if args.fixed_root {
        None
    } else {
        Some(IkBenchmark::new(
            &file.rig, 0, args.count, args.seed, false,
        )?)
    };
    let names: Vec<String> = with_root
        .effectors()
        .iter()
        .map(|&e| match file.rig.skeleton.name(e) {
            "" => format!("node {}", file.rig.skeleton.source_index(e)),
            name => name.to_string(),
        })
        .collect();
    outln!(
        "{}: {} joints, targets {}{}, {} problems, seed {}",
        args.model.display(),
        file.rig.skins[0].joints.len(),
        names.join(", "),
        if args.fixed_root { "" } else { " + root" },
        args.count,
        args.seed
    );
    outln!("| solver | solved | median iterations | p95 iterations | median time | p95 time |");
    outln!("|---|---|---|---|---|---|");
    for solver in solvers {
        // The analytic two-bone solver cannot move the root.
        let root = !args.fixed_root && solver != SolverKind::TwoBone;
        let params = IkParams {
            solver,
            max_iterations: args.max_iterations,
            ..Default::default()
        };
        let bench = if root {
            &with_root
        } else {
            fixed_root.as_ref().unwrap_or(&with_root)
        };
        let r = bench.run(&file.rig, &params);
        outln!(
            "| {}{} | {:.1}% | {} | {} | {:.1} µs | {:.1} µs |",
            solver.name(),
            if root || args.fixed_root {
                ""
            } else {
                " (fixed root)"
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
