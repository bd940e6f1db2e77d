//! The pose file's `morphs` section: morph target weights by node (or mesh) name, then target
//! name (or index).
//!
//! ```json
//! { "morphs": { "Face": { "Smile": 0.8, "Blink_L": 1.0 }, "Body": { "0": 0.5 } } }
//! ```

use std::collections::BTreeMap;

use super::error::{PoseFileError, ValueProblem};

/// One weight of the `morphs` section, still named.
#[derive(Debug, Clone, PartialEq)]
pub struct MorphEdit {
    /// The node that draws the mesh, or the mesh when one node draws it.
    pub node: String,
    /// The target's name (`extras.targetNames`) or index.
    pub target: String,
    /// The weight.
    pub weight: f32,
    /// Where in the file, e.g. `morphs."Face"."Smile"`.
    pub location: String,
}

/// The section's weights in name order, each checked to be finite.
pub(super) fn morph_edits(
    source_name: &str,
    section: &BTreeMap<String, BTreeMap<String, f32>>,
) -> Result<Vec<MorphEdit>, PoseFileError> {
    let mut edits = Vec::new();
    for (node, targets) in section {
        for (target, &weight) in targets {
            let location = format!("morphs.{node:?}.{target:?}");
            if !weight.is_finite() {
                return Err(PoseFileError::Value {
                    source_name: source_name.to_string(),
                    location,
                    problem: ValueProblem::MorphWeight,
                });
            }
            edits.push(MorphEdit {
                node: node.clone(),
                target: target.clone(),
                weight,
                location,
            });
        }
    }
    Ok(edits)
}
