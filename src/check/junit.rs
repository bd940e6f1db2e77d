//! The JUnit XML report of a run.

use super::result::{CaseResult, CaseStatus};

/// A JUnit XML report of `results` (one test suite, one test case per case).
pub fn junit_report(results: &[CaseResult], total_seconds: f64) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;")
    };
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
        let detail = [r.actual.as_ref(), r.diff.as_ref()]
            .iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" ");
        match r.status {
            CaseStatus::Fail | CaseStatus::Missing => {
                s += &format!(
                    ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                    esc(&r.message),
                    esc(&detail)
                );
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
        let x = junit_report(&[r], 0.5);
        for part in [
            "name=\"a&lt;b\"",
            "failures=\"1\"",
            "message=\"3 pixels &quot;differ&quot;\"",
        ] {
            assert!(x.contains(part), "{part} not in {x}");
        }
    }
}
