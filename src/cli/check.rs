//! `rigpose check`: run a manifest of golden-image cases; `--bless` updates the goldens.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args as ClapArgs;
use rayon::prelude::*;

use super::CliError;
use rigpose::{
    attachment_path, html_report, junit_report, load_manifest, rebless_command,
    remove_stale_evidence, run_case, select_cases, unused_goldens, CaseResult, CaseStatus,
    Manifest, Partition, ReportContext,
};

/// Arguments of `rigpose check`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The manifest (TOML).
    pub manifest: PathBuf,
    /// Write the goldens of the failing or missing cases instead of failing.
    #[arg(long)]
    pub bless: bool,
    /// Run only cases whose name contains this.
    #[arg(long, value_name = "SUBSTR")]
    pub filter: Option<String>,
    /// Run one share of the cases: hash:K/N (stable under edits) or count:K/N.
    #[arg(long, value_name = "hash:K/N|count:K/N")]
    pub partition: Option<Partition>,
    /// Parallel jobs, at least 1 [default: one per core].
    #[arg(long, value_name = "N", value_parser = super::args::at_least_one)]
    pub jobs: Option<usize>,
    /// Where ACTUAL and DIFF images of failing cases go.
    #[arg(long, value_name = "DIR", default_value = "target/rigpose-check")]
    pub out: PathBuf,
    /// Write a JUnit XML report.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write an HTML review report (one self-contained file: images inlined).
    #[arg(long, value_name = "FILE.html", conflicts_with = "unused")]
    pub report: Option<PathBuf>,
    /// Attachment paths in the JUnit report (and `attachments` in --json) relative to this
    /// folder (GitLab: "$CI_PROJECT_DIR") instead of absolute (Jenkins).
    #[arg(long, value_name = "DIR")]
    pub attachments_relative_to: Option<PathBuf>,
    /// Print the results as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run only the case with exactly this name (repeatable).
    #[arg(long = "case", value_name = "NAME")]
    pub cases: Vec<String>,
    /// Run no case: list the goldens under the manifest's golden folders that no case uses;
    /// exit 1 if there are any.
    #[arg(long, conflicts_with_all = ["bless", "junit"])]
    pub unused: bool,
    /// Print only the failing cases (FAIL and ERROR lines) and the summary line: no progress
    /// bar, no `blessed` lines, no warnings. The exit code is the same.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `rigpose check`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    let manifest = load_manifest(&args.manifest)?;
    if args.unused {
        return unused(&args, &manifest);
    }
    for name in &args.cases {
        if !manifest.cases.iter().any(|c| &c.name == name) {
            return Err(format!(
                "--case {name}: {} has no case of that name",
                args.manifest.display()
            )
            .into());
        }
    }
    let mut cases = select_cases(&manifest.cases, args.filter.as_deref(), args.partition);
    if !args.cases.is_empty() {
        cases.retain(|c| args.cases.contains(&c.name));
    }
    if let (Some(filter), true) = (&args.filter, cases.is_empty()) {
        if select_cases(&manifest.cases, Some(filter), None).is_empty() {
            return Err(format!(
                "--filter {filter}: matches none of the {} case(s) of {}",
                manifest.cases.len(),
                args.manifest.display()
            )
            .into());
        }
    }
    let jobs = args.jobs.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let bar = if std::io::stderr().is_terminal() && !args.json && !args.quiet {
        let bar = indicatif::ProgressBar::new(cases.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let start = Instant::now();
    let per_case: Vec<Vec<CaseResult>> = pool.install(|| {
        cases
            .par_iter()
            .map(|case| {
                let r = run_case(&manifest, case, &args.out, args.bless);
                if let Some(bar) = &bar {
                    bar.set_message(case.name.clone());
                    bar.inc(1);
                }
                r
            })
            .collect()
    });
    let results: Vec<CaseResult> = per_case.into_iter().flatten().collect();
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    // A pass makes the evidence an earlier failing run left for it stale.
    let (_, unremoved) = remove_stale_evidence(&results);
    if !args.quiet {
        // Each warning once (the frames of a case share their model's).
        let mut seen = std::collections::HashSet::new();
        for w in results.iter().flat_map(|r| &r.warnings).chain(&unremoved) {
            if seen.insert(w) {
                super::warn(w);
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let base = args.attachments_relative_to.as_deref();
    // The reports are written together, or (one failing) neither.
    let mut reports = rigpose::OutputSet::new();
    reports.protect(&args.manifest);
    if let Some(path) = &args.junit {
        reports.stage(path, junit_report(&results, seconds, base).as_bytes())?;
    }
    if let Some(path) = &args.report {
        let context = ReportContext {
            manifest: &args.manifest,
            report: path,
        };
        reports.stage(path, html_report(&results, &context).as_bytes())?;
    }
    reports.commit()?;
    let count = |s: CaseStatus| results.iter().filter(|r| r.status == s).count();
    let (passed, failed, missing, blessed, errors) = (
        count(CaseStatus::Pass),
        count(CaseStatus::Fail),
        count(CaseStatus::Missing),
        count(CaseStatus::Blessed),
        count(CaseStatus::Error),
    );
    if args.json {
        let cases: Vec<serde_json::Value> = results
            .iter()
            .map(|r| {
                let mut v = serde_json::to_value(r).unwrap_or_default();
                let files: Vec<String> = r
                    .evidence()
                    .iter()
                    .map(|p| attachment_path(p, base).display().to_string())
                    .collect();
                v["attachments"] = files.into();
                v
            })
            .collect();
        let v = serde_json::json!({
            "cases": cases, "passed": passed, "failed": failed, "missing": missing,
            "blessed": blessed, "errors": errors, "seconds": seconds,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        // A note is said once a case (the frames of a clip share theirs), with the command
        // that re-blesses the case.
        let mut noted = std::collections::BTreeSet::new();
        for r in results.iter().filter(|_| !args.quiet) {
            for n in &r.notes {
                if noted.insert((r.case.as_str(), n.as_str())) {
                    outln!(
                        "note {}: {n} ({})",
                        r.case,
                        rebless_command(&args.manifest, &r.case)
                    );
                }
            }
        }
        for r in &results {
            match r.status {
                CaseStatus::Pass => {}
                CaseStatus::Blessed if args.quiet => {}
                CaseStatus::Blessed => outln!("blessed {}: {}", r.name, r.message),
                _ => {
                    let files = [r.actual.as_ref(), r.diff.as_ref()]
                        .iter()
                        .flatten()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>();
                    let files = if files.is_empty() {
                        String::new()
                    } else {
                        format!(" [{}]", files.join(", "))
                    };
                    let tag = if r.status == CaseStatus::Error {
                        "ERROR"
                    } else {
                        "FAIL"
                    };
                    outln!("{tag} {}: {}{files}", r.name, r.message);
                }
            }
        }
        outln!(
            "{} case(s) in {seconds:.2} s: {passed} passed, {} failed, {errors} error(s){}",
            results.len(),
            failed + missing,
            if args.bless {
                format!(", {blessed} blessed")
            } else {
                String::new()
            }
        );
    }
    // 2 when a case could not run, else 1 when a case differs or has no golden.
    Ok(ExitCode::from(if errors > 0 {
        super::EXIT_ERROR
    } else if failed + missing > 0 {
        1
    } else {
        0
    }))
}

/// `check --unused`: the goldens no case uses, one a line (or as JSON); exit 1 if any.
fn unused(args: &Args, manifest: &Manifest) -> Result<ExitCode, CliError> {
    let found = unused_goldens(manifest, Some(&args.out)).map_err(|e| {
        CliError::from(format!(
            "{}: {}",
            args.manifest.display(),
            rigpose::ErrorChain(&e)
        ))
    })?;
    // Paths as the user wrote the manifest's: under its folder as given, else absolute.
    let dir = manifest
        .dir
        .canonicalize()
        .unwrap_or_else(|_| manifest.dir.clone());
    let shown: Vec<String> = found
        .iter()
        .map(|p| match p.strip_prefix(&dir) {
            Ok(rel) => manifest.dir.join(rel).display().to_string(),
            Err(_) => p.display().to_string(),
        })
        .collect();
    if args.json {
        outln!("{}", serde_json::json!({ "unused": shown }));
    } else {
        for p in &shown {
            outln!("unused {p}");
        }
        outln!("{} unused golden(s)", shown.len());
    }
    Ok(ExitCode::from(u8::from(!shown.is_empty())))
}
