//! Command-line front end: one module per subcommand, each turning raw arguments into checked
//! library calls.

/// `println!` that ends the process quietly when stdout is closed early (`rigpose … | head`)
/// instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => { $crate::cli::write_stdout(format_args!($($t)*), true) };
}

/// `print!` with the same broken-pipe handling as `outln!`.
macro_rules! out {
    ($($t:tt)*) => { $crate::cli::write_stdout(format_args!($($t)*), false) };
}

mod args;
mod bench_ik;
mod check;
mod diff;
mod diff_rig;
mod edits;
mod export_bvh;
mod frames;
mod inspect;
mod inspect_bvh;
mod lint;
mod load;
mod motion;
mod pose;
#[cfg(test)]
mod reference;
mod render;
mod retarget;
mod sample;
mod snapshot;
mod thumbnails;

use std::path::Path;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use rigpose::humanoid::HumanoidMap;

/// Pose glTF skinned characters from the command line.
#[derive(Debug, Parser)]
#[command(name = "rigpose", version, about, max_term_width = 100, after_long_help = exit_codes_help())]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands. Each one's arguments are [`Deferred`]: only the one being run is built.
#[derive(Debug, Subcommand)]
enum Command {
    /// Pose a model with FK edits and write the posed glTF/GLB.
    Pose(Deferred<pose::Args>),
    /// Describe skins, joint trees, bind checks, meshes and animations.
    Inspect(Deferred<inspect::Args>),
    /// Write the project's generated sample rig.
    Sample(Deferred<sample::Args>),
    /// Compare two PNGs perceptually; exit 1 when they differ.
    Diff(Deferred<diff::Args>),
    /// Run a manifest of golden-image cases; exit 1 when any differs (--bless updates them).
    Check(Deferred<check::Args>),
    /// Benchmark the IK solvers on random reachable problems (TRAC-IK style).
    #[command(name = "bench-ik")]
    BenchIk(Deferred<bench_ik::Args>),
    /// Render a PNG preview of a posed model.
    Render(Deferred<render::Args>),
    /// Render PNG thumbnails of every model in some folders, in parallel.
    ///
    /// Every .gltf, .glb and .vrm file found under the inputs (and the .bvh takes, with
    /// --include-bvh) is rendered at rest, or in the pose the pose options give (applied to each
    /// model, `@bone` names through each one's humanoid map), into a tree under OUTDIR that
    /// mirrors the folders, with OUTDIR/index.json recording each input. A file that fails is
    /// reported on one line and the batch goes on; the exit code is 2 when any failed.
    /// --incremental renders only what changed since the index was written.
    Thumbnails(Deferred<thumbnails::Args>),
    /// Write a BVH take's or another rig's motion as a new animation on a model.
    ///
    /// The source (a .bvh take, or a glTF clip or pose) is matched to the model by the two
    /// humanoid maps (detected, or given with --humanoid and --source-map), scaled to the
    /// model's size, sampled at the source's frames (or --fps) and written as a new clip beside
    /// the model's own; --contacts feet holds planted feet with IK. A map with gaps is refused
    /// naming the missing bones.
    Retarget(Deferred<retarget::Args>),
    /// Write a model's skin, posed or playing a clip, as a BVH take.
    ///
    /// The skin's joints become the hierarchy; the rest pose, a pose file's pose (IK included)
    /// or a clip sampled at --fps becomes the motion. The take is read back before it is
    /// written, and the largest joint position error is reported.
    #[command(name = "export-bvh")]
    ExportBvh(Deferred<export_bvh::Args>),
    /// Write a joint golden: every joint's world transform and the posed bounds, as JSON.
    Snapshot(Deferred<snapshot::Args>),
    /// Show what changed between two versions of a rig; exit 1 when they differ.
    #[command(name = "diff-rig")]
    DiffRig(Deferred<diff_rig::Args>),
    /// Report rig problems validators do not name; exit 1 when any is an error.
    Lint(Deferred<lint::Args>),
}

/// An error to report on stderr as one line (the error and its causes, `a: b: c`), with the
/// exit code it ends the process with.
/// A subcommand's arguments, built only when that subcommand is parsed or its help is shown
/// (clap's `Command::defer`). Every subcommand's `Arg`s, help texts included, were built on
/// every run before the command line was read: a tenth of a 256² thumbnail's CPU time (perf,
/// 20 runs). Deferred, `rigpose --version` runs 0.68 M instructions instead of 1.68 M and the
/// thumbnail 26.3 M instead of 27.1 M (callgrind). The subcommands' one-line summaries are the
/// variants' doc comments, set without building their arguments, so every help text and
/// error message is unchanged.
#[derive(Debug)]
struct Deferred<T>(T);

impl<T: clap::FromArgMatches> clap::FromArgMatches for Deferred<T> {
    fn from_arg_matches(matches: &clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches(matches).map(Deferred)
    }

    fn from_arg_matches_mut(matches: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches_mut(matches).map(Deferred)
    }

    fn update_from_arg_matches(&mut self, matches: &clap::ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches(matches)
    }

    fn update_from_arg_matches_mut(
        &mut self,
        matches: &mut clap::ArgMatches,
    ) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches_mut(matches)
    }
}

impl<T: clap::Args> clap::Args for Deferred<T> {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.defer(build_args::<T>)
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        cmd.defer(build_args_for_update::<T>)
    }

    fn group_id() -> Option<clap::Id> {
        T::group_id()
    }
}

/// `T`'s arguments added to `cmd`, the subcommand being built, keeping the summary it had
/// before: the variant's doc comment. `Command`'s derive sets it after the arguments are added,
/// and so over what their own doc comments and flattened groups set; deferred, the arguments
/// come last and would set theirs.
fn build_args<T: clap::Args>(cmd: clap::Command) -> clap::Command {
    keeping_summary(cmd, T::augment_args)
}

/// [`build_args`] for [`clap::Args::augment_args_for_update`].
fn build_args_for_update<T: clap::Args>(cmd: clap::Command) -> clap::Command {
    keeping_summary(cmd, T::augment_args_for_update)
}

fn keeping_summary(
    cmd: clap::Command,
    augment: fn(clap::Command) -> clap::Command,
) -> clap::Command {
    use clap::builder::Resettable;
    let about = cmd
        .get_about()
        .cloned()
        .map_or(Resettable::Reset, Resettable::Value);
    let long_about = cmd
        .get_long_about()
        .cloned()
        .map_or(Resettable::Reset, Resettable::Value);
    augment(cmd).about(about).long_about(long_about)
}

#[derive(Debug)]
pub struct CliError {
    error: Box<dyn std::error::Error + Send + Sync>,
    code: u8,
}

/// Exit code of an error: bad arguments, input or output.
pub const EXIT_ERROR: u8 = 2;

/// Every exit code and what it means: `rigpose --help`'s closing lines, the man page and the
/// command reference say this.
pub const EXIT_CODES: &[(u8, &str)] = &[
    (0, "success"),
    (
        1,
        "a difference was found: `diff` images differ, a `check` case differs from its golden or \
         has none, `diff-rig` rigs differ; `lint` found an error; `check --unused` found unused \
         goldens",
    ),
    (
        EXIT_ERROR,
        "an error: bad arguments, a file that cannot be read or written, an invalid model, pose \
         file or manifest; `thumbnails`: a model failed (the others were made); `check`: a case \
         could not run (the others ran)",
    ),
    (
        pose::EXIT_UNREACHED,
        "`pose --strict`: IK did not reach every target (nothing was written)",
    ),
];

/// The exit codes as the closing paragraph of `rigpose --help`.
fn exit_codes_help() -> String {
    let mut text = String::from("Exit codes:");
    for (code, meaning) in EXIT_CODES {
        text += &format!("\n  {code}  {meaning}");
    }
    text
}

impl<E: Into<Box<dyn std::error::Error + Send + Sync>>> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError {
            error: e.into(),
            code: EXIT_ERROR,
        }
    }
}

impl CliError {
    /// `error` ending the process with exit code `code`.
    pub fn with_code(error: impl Into<Box<dyn std::error::Error + Send + Sync>>, code: u8) -> Self {
        CliError {
            error: error.into(),
            code,
        }
    }
}

/// Writes to stdout; a closed pipe ends the process with success (the reader has what it
/// wanted), any other write error with exit code 2.
pub fn write_stdout(args: std::fmt::Arguments, newline: bool) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let written = out.write_fmt(args).and_then(|_| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    if let Err(e) = written {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("rigpose: error: cannot write to standard output: {e}");
        std::process::exit(2);
    }
}

/// Prints a warning line.
pub fn warn(message: &str) {
    eprintln!("rigpose: warning: {message}");
}

/// A humanoid map's gaps (required bones missing or only guessed) as a line for the user
/// ([`HumanoidMap::gaps_line`]): `FILE: humanoid map: spine not found; name it with FLAG
/// MAP.toml`, or `None`.
fn map_gaps_line(map: &HumanoidMap, file: &Path, flag: &str) -> Option<String> {
    map.gaps_line(file, flag)
}

/// Warns about the gaps of `file`'s humanoid map, for a command that uses the map.
pub fn warn_map_gaps(map: &HumanoidMap, file: &Path, flag: &str) {
    if let Some(line) = map_gaps_line(map, file, flag) {
        warn(&line);
    }
}

/// A clap error as one line: its message up to the usage hint, lines joined.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let message: Vec<&str> = text
        .lines()
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    message.join(" ").trim_start_matches("error: ").to_string()
}

/// Runs the command line and returns the process exit code.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            eprintln!("rigpose: error: {}", one_line(&e));
            return ExitCode::from(EXIT_ERROR);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Command::Pose(Deferred(args)) => pose::run(args),
        Command::Inspect(Deferred(args)) => inspect::run(args),
        Command::Sample(Deferred(args)) => sample::run(args),
        Command::BenchIk(Deferred(args)) => bench_ik::run(args),
        Command::Diff(Deferred(args)) => diff::run(args),
        Command::Check(Deferred(args)) => check::run(args),
        Command::Render(Deferred(args)) => render::run(args),
        Command::Thumbnails(Deferred(args)) => thumbnails::run(args),
        Command::Retarget(Deferred(args)) => retarget::run(args),
        Command::ExportBvh(Deferred(args)) => export_bvh::run(args),
        Command::Snapshot(Deferred(args)) => snapshot::run(args),
        Command::DiffRig(Deferred(args)) => diff_rig::run(args),
        Command::Lint(Deferred(args)) => lint::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // One line: the library's messages name the file and the place, their causes follow.
            eprintln!("rigpose: error: {}", rigpose::ErrorChain(&*e.error));
            ExitCode::from(e.code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_well_formed_with_every_subcommand_built() {
        // Builds every deferred subcommand, then checks clap's invariants on all of them.
        Cli::command().debug_assert();
    }

    #[test]
    fn a_subcommand_is_built_only_when_asked_for_and_keeps_its_summary() {
        let mut cli = Cli::command();
        let names: Vec<String> = cli
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect();
        assert!(names.len() >= 13, "{names:?}");
        for name in names {
            let sub = cli.find_subcommand_mut(&name).unwrap();
            let summary = sub.get_about().map(|s| s.to_string());
            assert!(summary.is_some(), "{name}: no summary");
            assert_eq!(sub.get_arguments().count(), 0, "{name}: built up front");
            sub.build();
            assert!(
                sub.get_arguments().count() > 0,
                "{name}: no arguments once built"
            );
            // The variant's doc comment, not the arguments' own.
            assert_eq!(sub.get_about().map(|s| s.to_string()), summary, "{name}");
        }
    }
}
