//! The immutable rig built once from a file: skeleton, skins, meshes, materials, animations.
//!
//! Nothing here knows about glTF types; [`crate::gltf_io`] builds a `Rig` and every algorithm
//! takes `&Rig` plus explicit per-call state, so one rig can serve many threads.

use glam::Vec3;

use crate::model::animation::Animation;
use crate::model::mesh::{ImageData, Material, Mesh};
use crate::model::morph::MorphWeights;
use crate::model::skeleton::Skeleton;
use crate::model::skin::Skin;

/// A node that draws a mesh, possibly skinned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshInstance {
    /// Skeleton index of the node.
    pub node: usize,
    /// Index into [`Rig::meshes`].
    pub mesh: usize,
    /// Index into [`Rig::skins`] when the node is skinned.
    pub skin: Option<usize>,
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Bounds {
    /// The box around `points`, or `None` if there are none.
    pub fn of(points: impl IntoIterator<Item = Vec3>) -> Option<Bounds> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let (min, max) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Bounds { min, max })
    }

    /// The union of two boxes.
    pub fn union(self, other: Bounds) -> Bounds {
        Bounds {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The largest side of the box.
    pub fn max_extent(&self) -> f32 {
        (self.max - self.min).max_element()
    }
}

/// A loaded character: everything that does not change while posing.
#[derive(Debug, Clone)]
pub struct Rig {
    /// Every node of the file, parent before child.
    pub skeleton: Skeleton,
    /// Skins in file order; for a file without skins, one skin of every node (see
    /// [`Rig::node_hierarchy`]).
    pub skins: Vec<Skin>,
    /// Meshes in file order.
    pub meshes: Vec<Mesh>,
    /// The nodes that draw meshes, in skeleton order.
    pub instances: Vec<MeshInstance>,
    /// Materials in file order.
    pub materials: Vec<Material>,
    /// Images in file order (encoded).
    pub images: Vec<ImageData>,
    /// Animations in file order.
    pub animations: Vec<Animation>,
    /// Cameras in file order.
    pub cameras: Vec<CameraInfo>,
    /// The morph weights nodes set in the file (`node.weights`, which override their mesh's).
    pub node_weights: MorphWeights,
    /// Whether `skins[0]` is not the file's but the node hierarchy: the file has no skin (an
    /// animated prop, a face mesh with morph targets, a node hierarchy), so every node is a
    /// joint of skin 0 with an identity inverse bind matrix, and posing, IK, animations and
    /// inspection work on the nodes as they do on joints. Written files gain no skin.
    pub node_hierarchy: bool,
}

/// A glTF camera and the node that places it (the camera looks down the node's -Z, +Y up).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraInfo {
    /// The camera's name, empty when none.
    pub name: String,
    /// Skeleton index of the first node (in file order) that uses the camera; `None` if none does.
    pub node: Option<usize>,
    /// The projection as the file states it (unchecked: a renderer validates what it uses).
    pub projection: CameraProjection,
}

/// A glTF camera projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraProjection {
    /// `camera.perspective`.
    Perspective {
        /// Vertical field of view in radians.
        yfov: f32,
        /// Width over height, when the file states it.
        aspect_ratio: Option<f32>,
        /// Distance of the near plane.
        znear: f32,
        /// Distance of the far plane; `None` for an infinite projection.
        zfar: Option<f32>,
    },
    /// `camera.orthographic`.
    Orthographic {
        /// Half the view's width.
        xmag: f32,
        /// Half the view's height.
        ymag: f32,
        /// Distance of the near plane.
        znear: f32,
        /// Distance of the far plane.
        zfar: f32,
    },
}

/// The most vertices, and the most triangles, that drawing or baking every mesh instance of a
/// rig may take: 2²⁴ each (16.7 million; the 1.19M-triangle test character draws a fourteenth
/// of it, in 90 MB). A mesh is decoded once however many nodes instance it, so without a limit
/// a 2.4 MB file whose 40,000 nodes each instance one 14,656-triangle mesh asked for 586 million
/// triangles' worth of posed vertices and triangle records, and the allocation aborted the
/// process.
pub const MAX_DRAWN_GEOMETRY: usize = 1 << 24;

/// Vertices and triangles summed over a rig's mesh instances (each instance counted once per
/// node that draws it), for [`Rig::drawn_geometry`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrawnGeometry {
    /// Mesh instances.
    pub instances: usize,
    /// Vertices over every instance's primitives.
    pub vertices: usize,
    /// Triangles over every instance's primitives.
    pub triangles: usize,
}

impl DrawnGeometry {
    /// The line that says why a rig of this geometry is not drawn or baked, when it is more
    /// than [`MAX_DRAWN_GEOMETRY`] vertices or triangles; `None` when it is within.
    pub fn over_limit(&self) -> Option<String> {
        (self.vertices > MAX_DRAWN_GEOMETRY || self.triangles > MAX_DRAWN_GEOMETRY).then(|| {
            format!(
                "its {} mesh instance(s) draw {} vertices and {} triangles, past rigpose's limit of {} of each; instance fewer nodes or split the file",
                self.instances, self.vertices, self.triangles, MAX_DRAWN_GEOMETRY
            )
        })
    }
}

impl Rig {
    /// What drawing every mesh instance takes (see [`MAX_DRAWN_GEOMETRY`]). Saturates rather
    /// than overflows.
    pub fn drawn_geometry(&self) -> DrawnGeometry {
        let mut g = DrawnGeometry {
            instances: self.instances.len(),
            ..DrawnGeometry::default()
        };
        for inst in &self.instances {
            let Some(mesh) = self.meshes.get(inst.mesh) else {
                continue;
            };
            for prim in &mesh.primitives {
                g.vertices = g.vertices.saturating_add(prim.positions.len());
                g.triangles = g.triangles.saturating_add(prim.triangle_count());
            }
        }
        g
    }

    /// The skin with the most joints (the character's body, in files with several skins; the
    /// first of equals), or 0 when there is none.
    pub fn main_skin(&self) -> usize {
        (0..self.skins.len())
            .max_by_key(|&s| (self.skins[s].joints.len(), std::cmp::Reverse(s)))
            .unwrap_or(0)
    }

    /// A rig of `skeleton` alone: no skins, meshes, materials, images, animations or cameras
    /// (add what a use needs; IK, for one, needs only skins).
    pub fn from_skeleton(skeleton: Skeleton) -> Rig {
        Rig {
            skeleton,
            skins: Vec::new(),
            meshes: Vec::new(),
            instances: Vec::new(),
            materials: Vec::new(),
            images: Vec::new(),
            animations: Vec::new(),
            cameras: Vec::new(),
            node_weights: MorphWeights::new(),
            node_hierarchy: false,
        }
    }

    /// Makes `skins[0]` the node hierarchy when the rig has no skin (see
    /// [`Rig::node_hierarchy`]); the skeleton root is the one root node, if there is one.
    pub fn add_node_hierarchy_skin(&mut self) {
        if !self.skins.is_empty() || self.skeleton.is_empty() {
            return;
        }
        let n = self.skeleton.len();
        let mut roots = (0..n).filter(|&i| self.skeleton.parent(i).is_none());
        let root = match (roots.next(), roots.next()) {
            (Some(r), None) => Some(r),
            _ => None,
        };
        self.skins.push(Skin {
            name: String::new(),
            joints: (0..n).collect(),
            inverse_bind: vec![glam::Affine3A::IDENTITY; n],
            root,
        });
        self.node_hierarchy = true;
    }

    /// The morph weights `instance` is drawn with under pose weights `morphs`: the pose's for
    /// its node, else the file's `node.weights`, else its mesh's default `weights`.
    pub fn morph_weights<'a>(
        &'a self,
        morphs: &'a MorphWeights,
        instance: &MeshInstance,
    ) -> &'a [f32] {
        morphs
            .get(instance.node)
            .or_else(|| self.node_weights.get(instance.node))
            .unwrap_or(&self.meshes[instance.mesh].weights)
    }

    /// The default morph weights of `instance` (the file's), as [`Rig::morph_weights`] gives
    /// them without pose weights.
    pub fn default_morph_weights(&self, instance: &MeshInstance) -> &[f32] {
        self.node_weights
            .get(instance.node)
            .unwrap_or(&self.meshes[instance.mesh].weights)
    }

    /// The index of the skin called `name`, or with index `name` when it is a number.
    pub fn find_skin(&self, name: &str) -> Option<usize> {
        if let Ok(i) = name.parse::<usize>() {
            return (i < self.skins.len()).then_some(i);
        }
        self.skins.iter().position(|s| s.name == name)
    }

    /// The index of the animation called `name`, or with index `name` when it is a number.
    pub fn find_animation(&self, name: &str) -> Option<usize> {
        if let Ok(i) = name.parse::<usize>() {
            return (i < self.animations.len()).then_some(i);
        }
        self.animations.iter().position(|a| a.name == name)
    }
}
