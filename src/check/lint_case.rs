//! A lint case: the model's `rigpose lint` findings against a golden list of the known ones
//! (`code json-path` a line). A finding the list does not hold fails the case, so old problems
//! are known and new ones fail; a listed finding that is gone is a note. Blessing writes the
//! list of the current findings.

use std::path::Path;

use super::manifest::{Case, Manifest};
use super::poses::load_model;
use super::result::{CaseError, CaseResult, CaseStatus, LintComparison};
use super::settings::max_influences;
use crate::atomic::write_atomically;
use crate::lint::{blessed_list, lint, parse_blessed, LintOptions, LintReport};

/// Writes `report`'s list at `golden` (creating its folder).
fn write_list(report: &LintReport, golden: &Path) -> Result<(), CaseError> {
    let io = |source| CaseError::Write {
        path: golden.to_path_buf(),
        source,
    };
    if let Some(dir) = golden.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    write_atomically(golden, blessed_list(report).as_bytes()).map_err(io)
}

/// Lints the case's model and compares the findings with the golden list (see the module's
/// documentation), blessing or leaving evidence, into `r`.
pub(super) fn compare(
    manifest: &Manifest,
    case: &Case,
    golden: &Path,
    out: &Path,
    bless: bool,
    r: &mut CaseResult,
) -> Result<(), CaseError> {
    let max_influences =
        max_influences(&manifest.defaults, &case.settings).map_err(CaseError::Settings)?;
    let model = load_model(manifest, case)?;
    let options = LintOptions {
        max_influences,
        map_file: manifest.map_file(case).map_err(CaseError::Settings)?,
    };
    let report = lint(&model, &options).map_err(|e| CaseError::Lint {
        model: model.path.clone(),
        source: Box::new(e),
    })?;
    r.warnings.extend(report.warnings.iter().cloned());
    let evidence = out.join(format!("{}.lint.txt", super::names::file_stem(&case.name)));
    r.evidence_paths = vec![evidence.clone()];
    let bless_because = |r: &mut CaseResult, why: &str| -> Result<(), CaseError> {
        write_list(&report, golden)?;
        r.status = CaseStatus::Blessed;
        r.message = format!("golden written ({why})");
        Ok(())
    };
    if !golden.exists() {
        if bless {
            return bless_because(r, "was missing");
        }
        r.missing_golden();
        return Ok(());
    }
    let text = match std::fs::read(golden).map(String::from_utf8) {
        Ok(Ok(text)) => text,
        Ok(Err(_)) | Err(_) if bless => return bless_because(r, "was not a readable list"),
        Ok(Err(_)) => {
            return Err(CaseError::GoldenRead {
                path: golden.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"),
            })
        }
        Err(source) => {
            return Err(CaseError::GoldenRead {
                path: golden.to_path_buf(),
                source,
            })
        }
    };
    let blessed = parse_blessed(&text);
    let keys: std::collections::BTreeSet<String> =
        report.findings.iter().map(|f| f.key()).collect();
    let comparison = LintComparison {
        new: report
            .findings
            .iter()
            .filter(|f| !blessed.contains(&f.key()))
            .cloned()
            .collect(),
        known: keys.intersection(&blessed).count(),
        fixed: blessed.difference(&keys).cloned().collect(),
    };
    let (new, fixed) = (comparison.new.len(), comparison.fixed.len());
    r.lint = Some(comparison);
    if new == 0 && fixed == 0 {
        r.status = CaseStatus::Pass;
        r.message = format!("the {} findings are all known", keys.len());
        return Ok(());
    }
    if bless {
        return bless_because(r, "the findings changed");
    }
    if new == 0 {
        r.status = CaseStatus::Pass;
        r.message = format!(
            "no new findings; {fixed} known finding(s) are gone (--bless drops them from the list)"
        );
        return Ok(());
    }
    let comparison = r.lint.as_ref().expect("set above");
    let mut text = String::new();
    for f in &comparison.new {
        text += &format!("new {f}\n");
    }
    for k in &comparison.fixed {
        text += &format!("gone {k}\n");
    }
    text += &format!("{} known\n", comparison.known);
    let io = |source| CaseError::Write {
        path: evidence.clone(),
        source,
    };
    std::fs::create_dir_all(out).map_err(io)?;
    write_atomically(&evidence, text.as_bytes()).map_err(io)?;
    let first: Vec<String> = comparison
        .new
        .iter()
        .take(3)
        .map(|f| format!("{}[{}] {}", f.severity, f.code, f.json_path))
        .collect();
    r.diff = Some(evidence);
    r.status = CaseStatus::Fail;
    r.message = format!(
        "{new} new lint finding(s) not in the golden list: {}{}",
        first.join(", "),
        if new > 3 { ", …" } else { "" }
    );
    Ok(())
}
