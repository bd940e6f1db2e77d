//! Morph weight edits (from the pose file's `morphs` section and `--morph`), resolved against
//! a rig's names and applied to a pose.
//!
//! A weight names the node that draws the mesh, or the mesh itself when exactly one node draws
//! it, and a target by its name (`extras.targetNames`) or index. A name that resolves to
//! nothing lists the closest names there are; the caller supplies the ranking (the one joint
//! names use), so this module depends on the model alone.

use crate::model::pose::Pose;
use crate::model::rig::{MeshInstance, Rig};
use crate::pose_file::MorphEdit;

/// A morph weight edit with its names and the place that asked for it.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMorph {
    /// The node (or mesh) name.
    pub node: String,
    /// The target name or index.
    pub target: String,
    /// The weight.
    pub weight: f32,
    /// Source and location, e.g. (`pose.json`, `morphs."Face"."Smile"`) or (`command line`,
    /// `--morph Face:Smile=0.8`).
    pub origin: (String, String),
}

impl NamedMorph {
    /// A pose file's edit, from `source`.
    pub fn from_file(edit: MorphEdit, source: &str) -> NamedMorph {
        NamedMorph {
            node: edit.node,
            target: edit.target,
            weight: edit.weight,
            origin: (source.to_string(), edit.location),
        }
    }
}

/// Why a morph edit does not resolve.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MorphLookupError {
    /// No node or mesh with morph targets has the name.
    #[error(
        "no node or mesh with morph targets is named {name:?}; closest: {}",
        list(closest)
    )]
    UnknownNode {
        /// The name asked for.
        name: String,
        /// The closest names of nodes and meshes with targets, nearest first.
        closest: Vec<String>,
    },
    /// The node (or mesh) exists but draws no morph targets.
    #[error("{name:?} draws a mesh without morph targets")]
    NoTargets {
        /// The name asked for.
        name: String,
    },
    /// Several nodes have the name, or several nodes draw the mesh of that name.
    #[error("{count} nodes answer to {name:?}; name the node that draws the mesh, uniquely")]
    Ambiguous {
        /// The name asked for.
        name: String,
        /// How many nodes it could mean.
        count: usize,
    },
    /// The mesh has no target of that name or index.
    #[error(
        "the mesh of {node:?} has no morph target {name:?}; closest: {}",
        list(closest)
    )]
    UnknownTarget {
        /// The node (or mesh) name.
        node: String,
        /// The target asked for.
        name: String,
        /// The closest target names, nearest first.
        closest: Vec<String>,
    },
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Ranks candidate names by closeness to a name, keeping the best few.
pub(crate) type Closest<'a> = &'a dyn Fn(&str, &[&str]) -> Vec<String>;

/// The instance a node or mesh name means.
fn instance_named<'a>(
    rig: &'a Rig,
    name: &str,
    closest: Closest,
) -> Result<&'a MeshInstance, MorphLookupError> {
    let by_node: Vec<&MeshInstance> = rig
        .instances
        .iter()
        .filter(|i| rig.skeleton.name(i.node) == name)
        .collect();
    let by_mesh: Vec<&MeshInstance> = rig
        .instances
        .iter()
        .filter(|i| rig.meshes[i.mesh].name == name)
        .collect();
    let found = match (by_node.as_slice(), by_mesh.as_slice()) {
        ([one], _) | ([], [one]) => *one,
        ([], []) => {
            let with_targets = rig
                .instances
                .iter()
                .filter(|i| !rig.meshes[i.mesh].weights.is_empty());
            let mut names: Vec<&str> = with_targets
                .flat_map(|i| [rig.skeleton.name(i.node), rig.meshes[i.mesh].name.as_str()])
                .filter(|n| !n.is_empty())
                .collect();
            names.sort_unstable();
            names.dedup();
            return Err(MorphLookupError::UnknownNode {
                name: name.to_string(),
                closest: closest(name, &names),
            });
        }
        ([], many) | (many, _) => {
            return Err(MorphLookupError::Ambiguous {
                name: name.to_string(),
                count: many.len(),
            })
        }
    };
    if rig.meshes[found.mesh].weights.is_empty() {
        return Err(MorphLookupError::NoTargets {
            name: name.to_string(),
        });
    }
    Ok(found)
}

/// The index of target `name` (a name, or an index) in `names`.
fn target_named(
    node: &str,
    names: &[String],
    name: &str,
    closest: Closest,
) -> Result<usize, MorphLookupError> {
    if let Some(t) = names.iter().position(|n| n == name) {
        return Ok(t);
    }
    if let Some(t) = name.parse::<usize>().ok().filter(|&t| t < names.len()) {
        return Ok(t);
    }
    let candidates: Vec<&str> = names.iter().map(String::as_str).collect();
    Err(MorphLookupError::UnknownTarget {
        node: node.to_string(),
        name: name.to_string(),
        closest: closest(name, &candidates),
    })
}

/// Sets every weight of `edits`, in order, in `pose` (on top of the weights the pose already
/// has, or the file's). Returns the first edit that does not resolve, with its error.
pub(crate) fn apply_morph_edits<'e>(
    rig: &Rig,
    edits: &'e [NamedMorph],
    pose: &mut Pose,
    closest: Closest,
) -> Result<(), (&'e NamedMorph, MorphLookupError)> {
    for edit in edits {
        let instance = instance_named(rig, &edit.node, closest).map_err(|e| (edit, e))?;
        let mesh = &rig.meshes[instance.mesh];
        let t = target_named(&edit.node, &mesh.target_names, &edit.target, closest)
            .map_err(|e| (edit, e))?;
        let defaults = rig.default_morph_weights(instance);
        let weights = pose.morphs.get_or_insert(instance.node, defaults);
        weights.resize(defaults.len(), 0.0);
        weights[t] = edit.weight;
    }
    Ok(())
}
