//! The JUnit XML report of a run.
//!
//! A failing case lists its evidence (the render and the diff image) as `[[ATTACHMENT|path]]`
//! lines in its `<system-out>`, the convention Jenkins' JUnit Attachments plugin, GitLab and
//! Azure DevOps read. Paths are absolute by default (what the Jenkins plugin documents); GitLab
//! wants them relative to the project folder (`$CI_PROJECT_DIR`), which
//! [`attachment_path`] gives when asked for a base folder.

use std::path::{Component, Path, PathBuf};

use super::result::{CaseResult, CaseStatus};

/// Text safe inside an XML attribute or element: markup escaped, and the control characters
/// XML 1.0 cannot hold dropped.
fn esc(s: &str) -> String {
    s.chars()
        .filter(|&c| c >= ' ' || matches!(c, '\t' | '\n' | '\r'))
        .collect::<String>()
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `path` as an attachment: absolute, or relative to `base` when it is given (both resolved
/// through symbolic links when they exist).
pub fn attachment_path(path: &Path, base: Option<&Path>) -> PathBuf {
    let absolute = |p: &Path| {
        p.canonicalize().unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|d| d.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let target = absolute(path);
    let Some(base) = base else {
        return target;
    };
    let base = absolute(base);
    let (t, b): (Vec<Component>, Vec<Component>) =
        (target.components().collect(), base.components().collect());
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return target;
    }
    let mut rel = PathBuf::new();
    for _ in common..b.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    rel
}

/// A JUnit XML report of `results` (one test suite, one test case per result); attachment
/// paths are relative to `attachments_base` when given, else absolute.
pub fn junit_report(
    results: &[CaseResult],
    total_seconds: f64,
    attachments_base: Option<&Path>,
) -> String {
    let failures = results
        .iter()
        .filter(|r| matches!(r.status, CaseStatus::Fail | CaseStatus::Missing))
        .count();
    let errors = results
        .iter()
        .filter(|r| r.status == CaseStatus::Error)
        .count();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s += &format!(
        "<testsuites tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total_seconds:.3}\">\n  <testsuite name=\"rigpose check\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{total_seconds:.3}\">\n",
        results.len(),
        results.len()
    );
    for r in results {
        s += &format!(
            "    <testcase classname=\"rigpose.check\" name=\"{}\" time=\"{:.3}\"",
            esc(&r.name),
            r.time_ms / 1e3
        );
        let evidence = r.evidence();
        let detail = evidence
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" ");
        match r.status {
            CaseStatus::Fail | CaseStatus::Missing => {
                s += &format!(
                    ">\n      <failure message=\"{}\">{}</failure>\n",
                    esc(&r.message),
                    esc(&detail)
                );
                if !evidence.is_empty() {
                    s += "      <system-out>\n";
                    for p in &evidence {
                        let path = attachment_path(p, attachments_base);
                        s += &format!("[[ATTACHMENT|{}]]\n", esc(&path.display().to_string()));
                    }
                    s += "      </system-out>\n";
                }
                s += "    </testcase>\n";
            }
            CaseStatus::Error => {
                s += &format!(
                    ">\n      <error message=\"{}\"/>\n    </testcase>\n",
                    esc(&r.message)
                )
            }
            _ => s += "/>\n",
        }
    }
    s += "  </testsuite>\n</testsuites>\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn junit_escapes_and_counts() {
        let mut r = CaseResult::new("a<b", "a<b".into(), None, "g.png".into());
        r.status = CaseStatus::Fail;
        r.message = "3 pixels \"differ\"".into();
        r.actual = Some("out/a.actual.png".into());
        r.time_ms = 12.0;
        let x = junit_report(&[r], 0.5, None);
        for part in [
            "name=\"a&lt;b\"",
            "failures=\"1\"",
            "message=\"3 pixels &quot;differ&quot;\"",
        ] {
            assert!(x.contains(part), "{part} not in {x}");
        }
    }

    #[test]
    fn attachments_are_absolute_or_relative_to_a_base() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("out/a.png");
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        std::fs::write(&file, b"x").unwrap();
        let abs = attachment_path(&file, None);
        assert!(abs.is_absolute() && abs.exists(), "{}", abs.display());
        assert_eq!(
            attachment_path(&file, Some(dir.path())),
            Path::new("out/a.png")
        );
        let other = dir.path().join("reports");
        std::fs::create_dir_all(&other).unwrap();
        let rel = attachment_path(&file, Some(&other));
        assert_eq!(rel, Path::new("../out/a.png"));
        assert!(other.join(&rel).exists());
        let mut r = CaseResult::new("c", "c\u{1}".into(), None, "g.png".into());
        r.status = CaseStatus::Fail;
        r.actual = Some(file.clone());
        let x = junit_report(&[r], 0.1, Some(dir.path()));
        assert!(
            x.contains("<system-out>\n[[ATTACHMENT|out/a.png]]\n      </system-out>"),
            "{x}"
        );
        assert!(
            x.contains("name=\"c\""),
            "control characters are dropped: {x}"
        );
    }
}
