//! Nodes → [`Skeleton`]: every node's rest transform, checked finite, and the hierarchy sorted
//! parent-before-child (without recursion, so a 100 000-node chain is no deeper than a star).

use glam::{Affine3A, Mat4, Quat, Vec3};

use super::importer::Importer;
use crate::gltf_io::error::GltfError;
use crate::model::skeleton::{BuildError, RawNode, Skeleton};
use crate::model::transform::Trs;

impl Importer<'_> {
    pub(super) fn skeleton(&self) -> Result<Skeleton, GltfError> {
        let nodes = &self.root().nodes;
        let mut raw = Vec::with_capacity(nodes.len());
        for (i, node) in nodes.iter().enumerate() {
            let rest = match node.matrix {
                Some(matrix) => {
                    let m = Mat4::from_cols_array(&matrix);
                    if !m.is_finite() {
                        return Err(self.err(format!("nodes[{i}].matrix"), "non-finite value"));
                    }
                    Trs::from_affine(&Affine3A::from_mat4(m))
                }
                None => {
                    let t = Vec3::from(node.translation.unwrap_or([0.0; 3]));
                    let q = Quat::from_array(node.rotation.unwrap_or([0.0, 0.0, 0.0, 1.0]));
                    let s = Vec3::from(node.scale.unwrap_or([1.0; 3]));
                    if !(t.is_finite() && q.is_finite() && s.is_finite()) {
                        return Err(self.err(
                            format!("nodes[{i}]"),
                            "non-finite value in translation, rotation or scale",
                        ));
                    }
                    let Some(rotation) = crate::model::rotation::unit_quat(q) else {
                        return Err(
                            self.err(format!("nodes[{i}].rotation"), "zero-length quaternion")
                        );
                    };
                    Trs {
                        translation: t,
                        rotation,
                        scale: s,
                    }
                }
            };
            raw.push(RawNode {
                name: node.name.clone().unwrap_or_default(),
                children: node.children.clone(),
                rest,
            });
        }
        Skeleton::build(&raw).map_err(|e| match e {
            BuildError::MissingChild { parent, child } => self.err(
                format!("nodes[{parent}].children"),
                format!("node {child} does not exist"),
            ),
            BuildError::TwoParents {
                child,
                first,
                second,
            } => self.err(
                format!("nodes[{child}]"),
                format!(
                    "the node has two parents ({first} and {second}); glTF nodes form a forest"
                ),
            ),
            BuildError::Cycle { node } => self.err(
                format!("nodes[{node}]"),
                "the node is its own ancestor (the hierarchy has a cycle)",
            ),
        })
    }
}
