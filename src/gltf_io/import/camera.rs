//! Cameras and the first node (in file order) that places each one.

use super::importer::Importer;
use crate::model::rig::{CameraInfo, CameraProjection};
use crate::model::skeleton::Skeleton;

impl Importer<'_> {
    pub(super) fn cameras(&self, skeleton: &Skeleton) -> Vec<CameraInfo> {
        let root = self.data.root;
        let mut first_node = vec![None; root.cameras.len()];
        for (i, node) in root.nodes.iter().enumerate() {
            if let Some(c) = node.camera {
                first_node[c].get_or_insert(skeleton.from_source(i));
            }
        }
        root.cameras
            .iter()
            .zip(first_node)
            .map(|(camera, node)| CameraInfo {
                name: camera.name.clone().unwrap_or_default(),
                node,
                // Validation checked that the member named by `type` is there.
                projection: match (&camera.perspective, &camera.orthographic) {
                    (Some(p), _) if camera.kind == "perspective" => CameraProjection::Perspective {
                        yfov: p.yfov,
                        aspect_ratio: p.aspect_ratio,
                        znear: p.znear,
                        zfar: p.zfar,
                    },
                    (_, Some(o)) => CameraProjection::Orthographic {
                        xmag: o.xmag,
                        ymag: o.ymag,
                        znear: o.znear,
                        zfar: o.zfar,
                    },
                    (Some(p), None) => CameraProjection::Perspective {
                        yfov: p.yfov,
                        aspect_ratio: p.aspect_ratio,
                        znear: p.znear,
                        zfar: p.zfar,
                    },
                    (None, None) => CameraProjection::Perspective {
                        yfov: 0.8,
                        aspect_ratio: None,
                        znear: 0.01,
                        zfar: None,
                    },
                },
            })
            .collect()
    }
}
