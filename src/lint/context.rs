//! What every check of one skin needs, computed once: the rest pose, the joint tree, the
//! skinned rest geometry of the meshes the skin draws, the humanoid map, and the height every
//! distance is judged against.

use glam::Vec3;

use super::finding::{LintError, LintOptions, Place};
use crate::gltf_io::GltfFile;
use crate::humanoid::{HumanBone, HumanoidMap};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::{character_size, instance_geometry, GeometryScratch};
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::{Bounds, Rig};
use crate::posing::humanoid_map;

/// A rig with at least this many of the 15 required humanoid bones mapped is linted as a
/// humanoid (a creature whose joints happen to be called `Head` and `Spine` is not).
const HUMANOID_BONES: usize = 8;

/// One skin of a file, ready to be checked.
pub(super) struct SkinContext<'a> {
    pub file: &'a GltfFile,
    pub rig: &'a Rig,
    /// The skin's index.
    pub skin: usize,
    /// Rest world transform of every node (skeleton order).
    pub rest: WorldTransforms,
    /// Rest world position of each joint, in `skin.joints` order.
    pub joint_pos: Vec<Vec3>,
    /// Each joint's nearest joint ancestor (index in `skin.joints`).
    pub parents: Vec<Option<usize>>,
    /// Each joint's number of joint ancestors.
    pub depths: Vec<usize>,
    /// Each joint's child joints (indices in `skin.joints`).
    pub children: Vec<Vec<usize>>,
    /// The meshes drawn with this skin, once each: the mesh index and, per primitive, the
    /// skinned positions in the rest pose (empty for a primitive without weights).
    pub meshes: Vec<(usize, Vec<Vec<Vec3>>)>,
    /// The humanoid map, when the skin is linted as a humanoid.
    pub map: Option<HumanoidMap>,
    /// What distances are judged against: a humanoid's extent along `up`, else the largest
    /// side of the rest bounds (1 without extent).
    pub height: f32,
}

impl<'a> SkinContext<'a> {
    pub fn new(
        file: &'a GltfFile,
        skin: usize,
        options: &LintOptions,
        warnings: &mut Vec<String>,
    ) -> Result<SkinContext<'a>, LintError> {
        let rig = &file.rig;
        let s = &rig.skeleton;
        let mut rest = WorldTransforms::new(s);
        forward_kinematics(s, &Pose::rest(s), &mut rest);
        let joints = &rig.skins[skin].joints;
        let joint_pos: Vec<Vec3> = joints
            .iter()
            .map(|&j| Vec3::from(rest.matrices[j].translation))
            .collect();
        let tree = rig.skins[skin].joint_tree(s);
        let mut children = vec![Vec::new(); joints.len()];
        for (k, p) in tree.parents.iter().enumerate() {
            if let Some(p) = *p {
                children[p].push(k);
            }
        }
        let mut meshes: Vec<(usize, Vec<Vec<Vec3>>)> = Vec::new();
        let mut scratch = GeometryScratch::default();
        for inst in rig.instances.iter().filter(|i| i.skin == Some(skin)) {
            if meshes.iter().any(|(m, _)| *m == inst.mesh) {
                continue;
            }
            let mut out = Vec::new();
            instance_geometry(rig, &rest, inst, &mut scratch, &mut out);
            let prims = rig.meshes[inst.mesh]
                .primitives
                .iter()
                .zip(out)
                .map(|(p, v)| {
                    if p.influences.is_some() {
                        v.positions
                    } else {
                        Vec::new()
                    }
                })
                .collect();
            meshes.push((inst.mesh, prims));
        }
        let entries = match (&options.map_file, skin) {
            (Some((path, entries)), 0) => Some((path.as_path(), entries.as_slice())),
            _ => None,
        };
        let (map, found) =
            humanoid_map(file, skin, entries).map_err(|e| LintError::Humanoid(Box::new(e)))?;
        warnings.extend(found);
        let required = HumanBone::ALL
            .iter()
            .filter(|b| b.required() && map.get(**b).is_some())
            .count();
        let map = (entries.is_some() || required >= HUMANOID_BONES).then_some(map);
        // Vertices without weights stay in bind space, wherever that is: not part of the body.
        let mut points: Vec<Vec3> = Vec::new();
        for (mesh, prims) in &meshes {
            for (prim, rest) in rig.meshes[*mesh].primitives.iter().zip(prims) {
                let unweighted = prim.influences.as_ref().map_or(&[][..], |i| &i.unweighted);
                points.extend(
                    rest.iter()
                        .enumerate()
                        .filter(|(v, _)| unweighted.binary_search(&(*v as u32)).is_err())
                        .map(|(_, p)| *p),
                );
            }
        }
        let points = if points.is_empty() {
            joint_pos.clone()
        } else {
            points
        };
        let position = |b: HumanBone| {
            let map = map.as_ref()?;
            let k = joints.iter().position(|&j| Some(j) == map.get(b))?;
            Some(joint_pos[k])
        };
        let up = match (position(HumanBone::Hips), position(HumanBone::Head)) {
            (Some(h), Some(t)) => (t - h).try_normalize().unwrap_or(Vec3::Y),
            _ => Vec3::Y,
        };
        let height = if map.is_some() {
            let (lo, hi) = points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
                let d = p.dot(up);
                (lo.min(d), hi.max(d))
            });
            Some(hi - lo)
                .filter(|h| h.is_finite() && *h > 0.0)
                .unwrap_or(1.0)
        } else {
            character_size(Bounds::of(points.iter().copied()))
        };
        Ok(SkinContext {
            file,
            rig,
            skin,
            rest,
            joint_pos,
            parents: tree.parents,
            depths: tree.depths,
            children,
            meshes,
            map,
            height,
        })
    }

    /// The skeleton node of joint `k`.
    pub fn joint_node(&self, k: usize) -> usize {
        self.rig.skins[self.skin].joints[k]
    }

    /// The place of skeleton node `node`: its glTF index and name.
    pub fn node_place(&self, node: usize) -> Place {
        Place::Node {
            node: self.rig.skeleton.source_index(node),
            name: self.rig.skeleton.name(node).to_string(),
        }
    }

    /// The glTF index of skeleton node `node`.
    pub fn source(&self, node: usize) -> usize {
        self.rig.skeleton.source_index(node)
    }

    /// `d` in percent of the height.
    pub fn percent(&self, d: f32) -> f32 {
        100.0 * d / self.height
    }

    /// The index in `skin.joints` of humanoid bone `bone`, when it is mapped.
    pub fn bone_joint(&self, bone: HumanBone) -> Option<usize> {
        let node = self.map.as_ref()?.get(bone)?;
        self.rig.skins[self.skin]
            .joints
            .iter()
            .position(|&j| j == node)
    }
}
