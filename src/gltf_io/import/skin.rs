//! Skins: joints as skeleton indices, inverse bind matrices (identity when absent), and the
//! skeleton root. Every step is linear in the joints: duplicates are found with one table, the
//! root with one walk up the sorted skeleton.

use glam::{Affine3A, Mat4, Vec4};

use super::importer::Importer;
use crate::gltf_io::accessor::{self, DataType, Dimensions};
use crate::gltf_io::error::GltfError;
use crate::model::skeleton::Skeleton;
use crate::model::skin::Skin;

impl Importer<'_> {
    pub(super) fn skins(&mut self, skeleton: &Skeleton) -> Result<Vec<Skin>, GltfError> {
        let mut skins = Vec::with_capacity(self.root().skins.len());
        let mut seen = vec![usize::MAX; skeleton.len()];
        for (s, skin) in self.data.root.skins.iter().enumerate() {
            let path = format!("skins[{s}]");
            if skin.joints.is_empty() {
                return Err(self.err(format!("{path}.joints"), "the skin has no joints"));
            }
            for (k, &j) in skin.joints.iter().enumerate() {
                if seen[j] == s {
                    return Err(self.err(
                        format!("{path}.joints[{k}]"),
                        format!("node {j} is listed twice"),
                    ));
                }
                seen[j] = s;
            }
            let joints: Vec<usize> = skin
                .joints
                .iter()
                .map(|&j| skeleton.from_source(j))
                .collect();
            let inverse_bind = match skin.inverse_bind_matrices {
                None => vec![Affine3A::IDENTITY; joints.len()],
                Some(acc) => self
                    .inverse_binds(acc, joints.len())
                    .map_err(|e| e.used_by(|| format!("{path}.inverseBindMatrices")))?,
            };
            let root = match skin.skeleton {
                Some(node) => {
                    let r = skeleton.from_source(node);
                    if !joints.iter().all(|&j| skeleton.is_ancestor_or_self(r, j)) {
                        self.warn(
                            &format!("{path}.skeleton"),
                            format!(
                                "node {node} is not a common root of the joints; using it anyway"
                            ),
                        );
                    }
                    Some(r)
                }
                None => {
                    let lca = skeleton.common_ancestor(&joints);
                    if lca.is_none() {
                        self.warn(&path, "the joints do not share a common root (the specification requires one)");
                    }
                    lca
                }
            };
            skins.push(Skin {
                name: skin.name.clone().unwrap_or_default(),
                joints,
                inverse_bind,
                root,
            });
        }
        Ok(skins)
    }

    fn inverse_binds(&self, index: usize, joints: usize) -> Result<Vec<Affine3A>, GltfError> {
        let acc = &self.root().accessors[index];
        if accessor::kind_of(acc) != Some((DataType::F32, Dimensions::Mat4)) {
            return Err(self.err(
                format!("accessors[{index}]"),
                "inverse bind matrices must be MAT4 of FLOAT",
            ));
        }
        if acc.count < joints {
            return Err(self.err(
                format!("accessors[{index}].count"),
                format!(
                    "accessor {index} has {} matrices for {joints} joints",
                    acc.count
                ),
            ));
        }
        let data = accessor::read_f32(&self.data, index)?;
        data.chunks_exact(16)
            .take(joints)
            .enumerate()
            .map(|(k, c)| {
                let m = Mat4::from_cols_slice(c);
                let row = m.row(3);
                if (row - Vec4::W).abs().max_element() > 1e-5 {
                    return Err(self.err(
                        format!("accessors[{index}]"),
                        format!(
                            "matrix {k} is not affine: last row is {row}, expected (0, 0, 0, 1)"
                        ),
                    ));
                }
                Ok(Affine3A::from_mat4(m))
            })
            .collect()
    }
}
