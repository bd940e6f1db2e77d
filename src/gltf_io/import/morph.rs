//! Morph targets: each primitive's `targets` (POSITION and NORMAL displacements; TANGENT ones
//! are not kept), the mesh's target names (`extras.targetNames`) and default `weights`, and
//! the nodes' `weights` that override them.
//!
//! The specification asks for the same number of targets in every primitive of a mesh and for
//! `weights` of that length. Files break both: the count of the first primitive is the mesh's,
//! a primitive with fewer targets has none for the rest, and weight lists of another length are
//! cut or padded with zeros, each with a warning. Target accessors may be sparse or have no
//! `bufferView` (zeros), and may be quantized (KHR_mesh_quantization); they are read like any
//! accessor.

use std::collections::HashMap;
use std::sync::Arc;

use glam::Vec3;

use super::importer::Importer;
use crate::gltf_io::accessor::{self, Dimensions};
use crate::gltf_io::document;
use crate::gltf_io::error::GltfError;
use crate::model::morph::{Deltas, MorphTarget, MorphWeights};
use crate::model::skeleton::Skeleton;

impl Importer<'_> {
    /// The target names and default weights of mesh `index`, from the document alone (no
    /// geometry is read).
    pub(super) fn mesh_morphs(
        &mut self,
        index: usize,
    ) -> Result<(Vec<String>, Vec<f32>), GltfError> {
        let mesh = &self.data.root.meshes[index];
        let count = mesh.primitives.first().map_or(0, |p| p.targets.len());
        let path = format!("meshes[{index}]");
        if let Some(p) = mesh
            .primitives
            .iter()
            .position(|p| p.targets.len() != count)
        {
            self.warn(
                &format!("{path}.primitives[{p}].targets"),
                format!(
                    "{} morph targets where the first primitive has {count}; the mesh has {count}",
                    mesh.primitives[p].targets.len()
                ),
            );
        }
        let names = mesh
            .extras
            .as_ref()
            .and_then(|e| e.get("targetNames"))
            .and_then(|n| n.as_array());
        let mut target_names: Vec<String> = (0..count)
            .map(|t| {
                names
                    .and_then(|n| n.get(t))
                    .and_then(|n| n.as_str())
                    .map_or_else(|| t.to_string(), str::to_string)
            })
            .collect();
        if names.is_some_and(|n| n.len() != count) {
            self.warn(
                &format!("{path}.extras.targetNames"),
                format!(
                    "{} names for {count} morph targets; unnamed targets go by their index",
                    names.map_or(0, Vec::len)
                ),
            );
        }
        // A name used twice cannot be told apart: the later ones go by index.
        for t in 0..target_names.len() {
            if target_names[..t].contains(&target_names[t]) {
                target_names[t] = t.to_string();
            }
        }
        let weights = match &mesh.weights {
            Some(w) => self.weights_for(&format!("{path}.weights"), w, count)?,
            None => vec![0.0; count],
        };
        Ok((target_names, weights))
    }

    /// `weights` checked to be finite and fitted to `count` targets (with a warning).
    fn weights_for(
        &mut self,
        path: &str,
        weights: &[f32],
        count: usize,
    ) -> Result<Vec<f32>, GltfError> {
        if let Some(bad) = weights.iter().position(|w| !w.is_finite()) {
            return Err(self.err(
                format!("{path}[{bad}]"),
                "a morph weight must be a finite number",
            ));
        }
        if weights.len() != count {
            self.warn(
                path,
                format!(
                    "{} weights for {count} morph targets; {}",
                    weights.len(),
                    if weights.len() > count {
                        "the extra ones are ignored"
                    } else {
                        "the missing ones are 0"
                    }
                ),
            );
        }
        let mut w = weights.to_vec();
        w.resize(count, 0.0);
        Ok(w)
    }

    /// The `weights` of the nodes that draw meshes with targets, by skeleton index.
    pub(super) fn node_weights(&mut self, skeleton: &Skeleton) -> Result<MorphWeights, GltfError> {
        let root = self.data.root;
        let mut out = MorphWeights::new();
        for (i, node) in root.nodes.iter().enumerate() {
            let (Some(weights), Some(mesh)) = (&node.weights, node.mesh) else {
                continue;
            };
            let count = root.meshes[mesh]
                .primitives
                .first()
                .map_or(0, |p| p.targets.len());
            let w = self.weights_for(&format!("nodes[{i}].weights"), weights, count)?;
            out.set(skeleton.from_source(i), w);
        }
        Ok(out)
    }

    /// The first `count` morph targets of `prim`, a primitive of `vertices` vertices.
    pub(super) fn targets(
        &self,
        path: &str,
        prim: &document::Primitive,
        count: usize,
        vertices: usize,
    ) -> Result<Vec<MorphTarget>, GltfError> {
        let mut targets = Vec::with_capacity(count);
        // Each accessor is decoded once, however many targets name it.
        let mut decoded: HashMap<usize, Arc<Deltas>> = HashMap::new();
        for (t, target) in prim.targets.iter().take(count).enumerate() {
            let mut read = |name: &str| -> Result<Arc<Deltas>, GltfError> {
                let Some(&index) = target.get(name) else {
                    return Ok(Arc::default());
                };
                if let Some(d) = decoded.get(&index) {
                    return Ok(Arc::clone(d));
                }
                let at = || format!("{path}.targets[{t}].{name}");
                let acc = &self.root().accessors[index];
                if accessor::kind_of(acc).map(|k| k.1) != Some(Dimensions::Vec3) {
                    return Err(self.err(at(), format!("accessor {index} is not VEC3")));
                }
                if acc.count != vertices {
                    return Err(self.err(
                        at(),
                        format!(
                            "accessor {index} has {} elements but POSITION has {vertices}",
                            acc.count
                        ),
                    ));
                }
                let values =
                    accessor::read_arrays::<3>(&self.data, index).map_err(|e| e.used_by(at))?;
                let d = Arc::new(Deltas::from_dense(
                    values.into_iter().map(Vec3::from_array).collect(),
                ));
                decoded.insert(index, Arc::clone(&d));
                Ok(d)
            };
            targets.push(MorphTarget {
                positions: read("POSITION")?,
                normals: read("NORMAL")?,
            });
        }
        targets.resize_with(count, MorphTarget::default);
        Ok(targets)
    }
}
