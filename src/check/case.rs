//! One case, whatever its kind: an image, a joint snapshot, a rig or a lint.

use std::path::Path;

use super::image_case::run_image_case;
use super::manifest::{Case, CaseKind, Manifest};
use super::result::CaseResult;
use super::{joints_case, lint_case, rig_case};

/// Runs one case: render or snapshot or diff, compare, and write evidence under `out` on
/// failure; with `bless` write the golden when it is missing or differs. One result, or one a
/// frame for an image case that takes frames of a clip without `sheet`. Never fails: a case that
/// cannot run gives one error result.
pub fn run_case(manifest: &Manifest, case: &Case, out: &Path, bless: bool) -> Vec<CaseResult> {
    let golden = manifest.dir.join(&case.golden);
    let compare = match case.kind {
        CaseKind::Image => return run_image_case(manifest, case, out, bless),
        CaseKind::Joints => joints_case::compare,
        CaseKind::Rig => rig_case::compare,
        CaseKind::Lint => lint_case::compare,
    };
    vec![CaseResult::of_comparison(&case.name, golden.clone(), |r| {
        compare(manifest, case, &golden, out, bless, r)
    })]
}
