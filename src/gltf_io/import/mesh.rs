//! Meshes: one at a time, each primitive's attributes decoded to floats, influences normalised,
//! indices checked and assembled into triangles; then the nodes that draw them, with joint
//! indices checked against every skin that uses a mesh.
//!
//! A primitive is decoded from its accessors by [`Importer::primitive`]. Geometry compression
//! plugs in there: a primitive carrying `KHR_draco_mesh_compression` has the attributes and
//! indices its extension maps decoded from the Draco stream (`draco.rs`), and those values are
//! read in place of the accessors' own; meshopt-compressed buffer views are decoded below the
//! accessors (`resources`), so they need nothing here.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3, Vec4};

use super::draco::Decoded;
use super::importer::Importer;
use crate::gltf_io::accessor::{self, DataType, Dimensions};
use crate::gltf_io::document;
use crate::gltf_io::error::GltfError;
use crate::model::mesh::{InfluenceSet, Influences, Mesh, Primitive, Topology};
use crate::model::rig::MeshInstance;
use crate::model::skeleton::Skeleton;
use crate::model::skin::Skin;

/// A skinned node that draws a mesh, and the size of its skin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SkinUser {
    pub node: usize,
    pub skin: usize,
    pub joints: usize,
}

/// Vertices from which a primitive's influences and triangles are decoded on a second thread,
/// beside its other attributes (below, a thread costs more than it saves).
const PARALLEL_DECODE_VERTICES: usize = 1 << 16;

impl SkinUser {
    /// The node with the smallest skin among those that draw mesh `mesh`.
    pub(crate) fn smallest(root: &document::Root, skins: &[Skin], mesh: usize) -> Option<SkinUser> {
        root.nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| n.mesh == Some(mesh))
            .filter_map(|(node, n)| {
                let skin = n.skin?;
                Some(SkinUser {
                    node,
                    skin,
                    joints: skins.get(skin)?.joints.len(),
                })
            })
            .min_by_key(|u| u.joints)
    }
}

/// Weight sums further than this from 1 are reported (they are renormalised either way).
const WEIGHT_SUM_TOLERANCE: f32 = 1e-3;

impl Importer<'_> {
    /// Decodes mesh `index` (which validation checked exists).
    pub(crate) fn mesh(&mut self, index: usize) -> Result<Mesh, GltfError> {
        let root = self.data.root;
        let mesh = &root.meshes[index];
        let (target_names, weights) = self.mesh_morphs(index)?;
        let mut primitives = Vec::with_capacity(mesh.primitives.len());
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let path = format!("meshes[{index}].primitives[{p}]");
            primitives.push(self.primitive(&path, prim, weights.len())?);
        }
        Ok(Mesh {
            name: mesh.name.clone().unwrap_or_default(),
            primitives,
            target_names,
            weights,
        })
    }

    /// Mesh `index` without its geometry (for [`Geometry::Skip`](crate::Geometry::Skip)):
    /// every accessor its primitives name is checked against the sizes the document declares,
    /// so a malformed file is still refused, but no data is read or decoded.
    pub(crate) fn skipped_mesh(&mut self, index: usize) -> Result<Mesh, GltfError> {
        let mesh = &self.data.root.meshes[index];
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let accessors = prim
                .attributes
                .iter()
                .chain(prim.targets.iter().flatten())
                .map(|(_, &a)| a)
                .chain(prim.indices);
            for a in accessors {
                accessor::check_declared(&self.data, a)
                    .map_err(|e| e.used_by(|| format!("meshes[{index}].primitives[{p}]")))?;
            }
        }
        let (target_names, weights) = self.mesh_morphs(index)?;
        Ok(Mesh {
            name: mesh.name.clone().unwrap_or_default(),
            primitives: Vec::new(),
            target_names,
            weights,
        })
    }

    /// The accessor of attribute `name`, after checking its type and vertex count.
    fn checked_attribute(
        &self,
        path: &str,
        attributes: &BTreeMap<String, usize>,
        name: &str,
        dims: &[Dimensions],
        vertices: Option<usize>,
    ) -> Result<Option<(usize, Dimensions)>, GltfError> {
        let Some(&index) = attributes.get(name) else {
            return Ok(None);
        };
        let apath = || format!("{path}.attributes.{name}");
        let acc = &self.root().accessors[index];
        let (_, d) = accessor::kind_of(acc).ok_or_else(|| self.err(apath(), "invalid accessor"))?;
        if !dims.contains(&d) {
            let names: Vec<&str> = dims.iter().map(|d| d.name()).collect();
            return Err(self.err(
                apath(),
                format!(
                    "accessor {index} is {}, expected {}",
                    d.name(),
                    names.join(" or ")
                ),
            ));
        }
        if let Some(n) = vertices {
            if acc.count != n {
                return Err(self.err(
                    apath(),
                    format!(
                        "accessor {index} has {} elements but POSITION has {n}",
                        acc.count
                    ),
                ));
            }
        }
        Ok(Some((index, d)))
    }

    /// Reads attribute `name` of `N` components (type and count checked) as arrays, from the
    /// decoder's output when it supplies the attribute.
    fn attribute<const N: usize>(
        &self,
        path: &str,
        (attributes, decoded): (&BTreeMap<String, usize>, &Decoded),
        name: &str,
        dims: &[Dimensions],
        vertices: Option<usize>,
    ) -> Result<Option<Vec<[f32; N]>>, GltfError> {
        let Some((index, _)) = self.checked_attribute(path, attributes, name, dims, vertices)?
        else {
            return Ok(None);
        };
        self.arrays::<N>(index, decoded.attribute(name))
            .map(Some)
            .map_err(|e| e.used_by(|| format!("{path}.attributes.{name}")))
    }

    /// Accessor `index` as arrays of `N` floats: its own data, or `packed` when a decoder
    /// supplied it.
    fn arrays<const N: usize>(
        &self,
        index: usize,
        packed: Option<&[u8]>,
    ) -> Result<Vec<[f32; N]>, GltfError> {
        match packed {
            None => accessor::read_arrays::<N>(&self.data, index),
            Some(bytes) => {
                let flat = accessor::read_packed_f32(&self.data, index, bytes)?;
                if flat.len() % N != 0 {
                    return Err(self.err(
                        format!("accessors[{index}]"),
                        format!("expected {N} components per element"),
                    ));
                }
                Ok(flat
                    .chunks_exact(N)
                    .map(|c| std::array::from_fn(|k| c[k]))
                    .collect())
            }
        }
    }

    /// Joint accessor `index` (VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT, checked) as rows of
    /// four `u16`: decoded straight into them from the accessor's own data, or narrowed from
    /// `packed` when a decoder supplied it.
    fn joint_rows(&self, index: usize, packed: Option<&[u8]>) -> Result<Vec<[u16; 4]>, GltfError> {
        match packed {
            None => Ok(accessor::read_uint_rows::<u16, 4>(&self.data, index)?
                .expect("a VEC4 accessor splits into rows of four")),
            Some(bytes) => Ok(accessor::read_packed_u32(&self.data, index, bytes)?
                .chunks_exact(4)
                .map(|c| [c[0] as u16, c[1] as u16, c[2] as u16, c[3] as u16])
                .collect()),
        }
    }

    /// Decodes a primitive of a mesh with `targets` morph targets.
    pub(super) fn primitive(
        &mut self,
        path: &str,
        prim: &document::Primitive,
        targets: usize,
    ) -> Result<Primitive, GltfError> {
        let decoded = self.draco(path, prim)?;
        let a = (&prim.attributes, &decoded);
        let Some(positions) =
            self.attribute::<3>(path, a, "POSITION", &[Dimensions::Vec3], None)?
        else {
            // glTF 2.0, section 3.7.2.1: without positions a client skips the primitive.
            self.warn(path, "no POSITION attribute; the primitive is skipped");
            return Ok(Primitive {
                material: prim.material,
                ..Primitive::triangles(Vec::new(), Vec::new())
            });
        };
        // Same size and alignment: these collects reuse the arrays' allocation.
        let positions: Vec<Vec3> = positions.into_iter().map(Vec3::from_array).collect();
        let n = Some(positions.len());
        if self.shape_only {
            self.check_unread_attributes(path, prim, n)?;
            let influences = self.influences(path, a, positions.len())?;
            let (triangles, topology) = self.triangles(path, prim, &decoded, positions.len())?;
            let targets = self.targets(path, prim, targets, positions.len())?;
            return Ok(Primitive {
                influences,
                triangles,
                topology,
                material: prim.material,
                targets,
                ..Primitive::triangles(positions, Vec::new())
            });
        }
        let surface = || -> Result<_, GltfError> {
            let normals = self
                .attribute::<3>(path, a, "NORMAL", &[Dimensions::Vec3], n)?
                .map(|v| {
                    v.into_iter()
                        .map(|c| {
                            crate::model::rotation::unit_vec3(Vec3::from_array(c))
                                .unwrap_or(Vec3::ZERO)
                        })
                        .collect()
                });
            let tangents = self
                .attribute::<4>(path, a, "TANGENT", &[Dimensions::Vec4], n)?
                .map(|v| v.into_iter().map(Vec4::from_array).collect());
            let uv0 = self
                .attribute::<2>(path, a, "TEXCOORD_0", &[Dimensions::Vec2], n)?
                .map(|v| v.into_iter().map(Vec2::from_array).collect());
            let uv1 = self
                .attribute::<2>(path, a, "TEXCOORD_1", &[Dimensions::Vec2], n)?
                .map(|v| v.into_iter().map(Vec2::from_array).collect());
            let cpath = || format!("{path}.attributes.COLOR_0");
            let packed = decoded.attribute("COLOR_0");
            let colors = match self.checked_attribute(
                path,
                a.0,
                "COLOR_0",
                &[Dimensions::Vec3, Dimensions::Vec4],
                n,
            )? {
                None => None,
                Some((index, Dimensions::Vec4)) => Some(
                    self.arrays::<4>(index, packed)
                        .map_err(|e| e.used_by(cpath))?
                        .into_iter()
                        .map(Vec4::from_array)
                        .collect(),
                ),
                Some((index, _)) => Some(
                    self.arrays::<3>(index, packed)
                        .map_err(|e| e.used_by(cpath))?
                        .into_iter()
                        .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
                        .collect(),
                ),
            };
            Ok((normals, tangents, uv0, uv1, colors))
        };
        let vertices = positions.len();
        let skin_and_triangles = || {
            let triangles = self.triangles(path, prim, &decoded, vertices);
            (self.influence_sets(path, a, vertices), triangles)
        };
        // A large primitive's influences and triangles are decoded on a second thread while
        // this one decodes its other attributes: pure reads of the file's bytes, whose
        // results (and first error, in the order below) are those of decoding them in turn.
        let (surface, (sets, triangles)) = if vertices >= PARALLEL_DECODE_VERTICES {
            std::thread::scope(|scope| {
                let other = scope.spawn(skin_and_triangles);
                let surface = surface();
                let rest = other
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                (surface, rest)
            })
        } else {
            (surface(), skin_and_triangles())
        };
        let (normals, tangents, uv0, uv1, colors) = surface?;
        let influences = self.influences_of(path, sets?, vertices);
        let (triangles, topology) = triangles?;
        let targets = self.targets(path, prim, targets, positions.len())?;
        Ok(Primitive {
            positions,
            normals,
            tangents,
            uv0,
            uv1,
            colors,
            influences,
            triangles,
            topology,
            material: prim.material,
            targets,
        })
    }

    /// For [`Geometry::Shape`](crate::Geometry::Shape): the attributes a shape does not need
    /// (normals, tangents, texture coordinates, colours) get the checks of their types, counts
    /// and declared sizes that decoding them makes first, and are not read.
    fn check_unread_attributes(
        &self,
        path: &str,
        prim: &document::Primitive,
        n: Option<usize>,
    ) -> Result<(), GltfError> {
        let checks: [(&str, &[Dimensions]); 5] = [
            ("NORMAL", &[Dimensions::Vec3]),
            ("TANGENT", &[Dimensions::Vec4]),
            ("TEXCOORD_0", &[Dimensions::Vec2]),
            ("TEXCOORD_1", &[Dimensions::Vec2]),
            ("COLOR_0", &[Dimensions::Vec3, Dimensions::Vec4]),
        ];
        for (name, dims) in checks {
            if let Some((index, _)) =
                self.checked_attribute(path, &prim.attributes, name, dims, n)?
            {
                accessor::check_declared(&self.data, index)
                    .map_err(|e| e.used_by(|| format!("{path}.attributes.{name}")))?;
            }
        }
        Ok(())
    }

    fn influences(
        &mut self,
        path: &str,
        a: (&BTreeMap<String, usize>, &Decoded),
        n: usize,
    ) -> Result<Option<Influences>, GltfError> {
        let sets = self.influence_sets(path, a, n)?;
        Ok(self.influences_of(path, sets, n))
    }

    /// The `JOINTS_n`/`WEIGHTS_n` sets of a primitive of `n` vertices, checked, as the file
    /// stores them (see [`Importer::influences`]).
    fn influence_sets(
        &self,
        path: &str,
        (a, decoded): (&BTreeMap<String, usize>, &Decoded),
        n: usize,
    ) -> Result<Vec<InfluenceSet>, GltfError> {
        let mut sets = Vec::new();
        for set in 0usize.. {
            let (jname, wname) = (format!("JOINTS_{set}"), format!("WEIGHTS_{set}"));
            match (a.get(&jname), a.get(&wname)) {
                (None, None) => break,
                (Some(_), None) | (None, Some(_)) => {
                    return Err(self.err(
                        format!("{path}.attributes"),
                        format!("{jname} and {wname} must come in pairs"),
                    ))
                }
                (Some(&j), Some(_)) => {
                    let jpath = || format!("{path}.attributes.{jname}");
                    let acc = &self.root().accessors[j];
                    if !matches!(
                        accessor::kind_of(acc),
                        Some((DataType::U8 | DataType::U16, Dimensions::Vec4))
                    ) {
                        return Err(self.err(
                            jpath(),
                            "JOINTS must be VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT",
                        ));
                    }
                    if acc.count != n {
                        return Err(self.err(
                            jpath(),
                            format!("{} elements but POSITION has {n}", acc.count),
                        ));
                    }
                    let joints = self
                        .joint_rows(j, decoded.attribute(&jname))
                        .map_err(|e| e.used_by(jpath))?;
                    let weights = self
                        .attribute::<4>(path, (a, decoded), &wname, &[Dimensions::Vec4], Some(n))?
                        .unwrap_or_default();
                    sets.push(InfluenceSet { joints, weights });
                }
            }
        }
        Ok(sets)
    }

    /// The influences of `sets` (none when empty), their weights normalised.
    fn influences_of(
        &mut self,
        path: &str,
        sets: Vec<InfluenceSet>,
        n: usize,
    ) -> Option<Influences> {
        if sets.is_empty() {
            return None;
        }
        let mut infl = Influences {
            sets,
            unweighted: Vec::new(),
        };
        self.normalise_weights(path, &mut infl, n);
        Some(infl)
    }

    /// The `WEIGHTS_n` sets of `prim` as the file stores them (normalised integers
    /// dequantised, negative and unnormalised weights kept), each with its accessor, in set
    /// order; empty without weights. The loader checked their types and counts.
    pub(crate) fn stored_weights(
        &self,
        path: &str,
        prim: &document::Primitive,
    ) -> Result<super::StoredWeights, GltfError> {
        let decoded = self.draco(path, prim)?;
        let mut sets = Vec::new();
        for set in 0usize.. {
            let name = format!("WEIGHTS_{set}");
            let Some(&index) = prim.attributes.get(&name) else {
                break;
            };
            let weights = self
                .arrays::<4>(index, decoded.attribute(&name))
                .map_err(|e| e.used_by(|| format!("{path}.attributes.{name}")))?;
            sets.push((index, weights));
        }
        Ok(sets)
    }

    /// Makes every vertex's weights non-negative and sum to 1; warns once per primitive.
    fn normalise_weights(&mut self, path: &str, infl: &mut Influences, n: usize) {
        let (mut off, mut negative, mut worst) = (0usize, 0usize, 0f32);
        for v in 0..n {
            let mut sum = 0.0;
            for set in &mut infl.sets {
                for w in &mut set.weights[v] {
                    if *w < 0.0 {
                        negative += 1;
                        *w = 0.0;
                    }
                    sum += *w;
                }
            }
            if sum == 0.0 {
                infl.unweighted.push(v as u32);
                continue;
            }
            let deviation = (sum - 1.0).abs();
            if deviation > WEIGHT_SUM_TOLERANCE {
                off += 1;
                worst = worst.max(deviation);
            }
            if sum != 1.0 {
                for set in &mut infl.sets {
                    for w in &mut set.weights[v] {
                        *w /= sum;
                    }
                }
            }
        }
        if off > 0 || negative > 0 {
            self.warn(
                path,
                format!("{off} of {n} vertices have weights not summing to 1 (worst off by {worst:.3}){}; renormalised",
                    if negative > 0 { format!(", {negative} negative weights set to 0") } else { String::new() }),
            );
        }
        if !infl.unweighted.is_empty() {
            let count = infl.unweighted.len();
            self.warn(
                path,
                format!("{count} vertices have no joint weights; they keep their bind position"),
            );
        }
    }

    /// The primitive's triangles and topology; for [`Geometry::Shape`](crate::Geometry::Shape)
    /// a triangle list is checked and counted ([`Topology::CountedTriangles`]), not kept.
    fn triangles(
        &self,
        path: &str,
        prim: &document::Primitive,
        decoded: &Decoded,
        n: usize,
    ) -> Result<(Vec<[u32; 3]>, Topology), GltfError> {
        let (tris, topology) = self.triangle_list(path, prim, decoded, n)?;
        if self.shape_only && topology == Topology::Triangles {
            return Ok((Vec::new(), Topology::CountedTriangles(tris.len())));
        }
        Ok((tris, topology))
    }

    fn triangle_list(
        &self,
        path: &str,
        prim: &document::Primitive,
        decoded: &Decoded,
        n: usize,
    ) -> Result<(Vec<[u32; 3]>, Topology), GltfError> {
        let mode = prim.mode.unwrap_or(4);
        let bad_index = |index: usize, (k, bad): (usize, u32)| {
            self.err(
                format!("accessors[{index}]"),
                format!("index {bad} at position {k} is out of range: the primitive has {n} vertices (read for {path}.indices)"),
            )
        };
        let out_of_range = |index: usize, idx: &[u32]| {
            idx.iter()
                .enumerate()
                .find(|(_, &i)| i as usize >= n)
                .map(|(k, &bad)| bad_index(index, (k, bad)))
        };
        if let (None, Some(index), 4) = (&decoded.indices, prim.indices, mode) {
            // Triangle lists, the common case, are decoded straight into triangles.
            let acc = &self.root().accessors[index];
            if accessor::kind_of(acc).map(|k| k.1) != Some(Dimensions::Scalar) {
                return Err(self.err(format!("{path}.indices"), "indices must be SCALAR"));
            }
            if self.shape_only {
                // Only counted: the indices are checked where they lie, with the checks and
                // messages of decoding them (whole triangles, a partial one dropped).
                let scan = accessor::scan_uints(&self.data, index, n)
                    .map_err(|e| e.used_by(|| format!("{path}.indices")))?;
                if let Some((count, bad)) = scan {
                    if let Some(bad) = bad {
                        return Err(bad_index(index, bad));
                    }
                    return Ok((Vec::new(), Topology::CountedTriangles(count / 3)));
                }
            }
            let tris = accessor::read_u32_rows::<3>(&self.data, index)
                .map_err(|e| e.used_by(|| format!("{path}.indices")))?;
            if let Some(tris) = tris {
                if let Some(e) = out_of_range(index, tris.as_flattened()) {
                    return Err(e);
                }
                return Ok((tris, Topology::Triangles));
            }
        }
        let indices: Vec<u32> = match (&decoded.indices, prim.indices) {
            // A Draco stream's faces, checked against its points by the decoder.
            (Some(faces), _) => faces.clone(),
            (None, Some(index)) => {
                let ipath = || format!("{path}.indices");
                let acc = &self.root().accessors[index];
                if accessor::kind_of(acc).map(|k| k.1) != Some(Dimensions::Scalar) {
                    return Err(self.err(ipath(), "indices must be SCALAR"));
                }
                let idx = accessor::read_u32(&self.data, index).map_err(|e| e.used_by(ipath))?;
                if let Some(e) = out_of_range(index, &idx) {
                    return Err(e);
                }
                idx
            }
            (None, None) => (0..n as u32).collect(),
        };
        // glTF 2.0, section 3.7.2.1: strips alternate winding, fans share vertex 0.
        let tris = match mode {
            4 => indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
            5 => (0..indices.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i + 1], indices[i], indices[i + 2]]
                    }
                })
                .collect(),
            6 => (1..indices.len().saturating_sub(1))
                .map(|i| [indices[i], indices[i + 1], indices[0]])
                .collect(),
            _ => return Ok((Vec::new(), Topology::PointsOrLines)),
        };
        Ok((tris, Topology::Triangles))
    }

    /// The nodes that draw meshes, in skeleton order. A skinned node's mesh has its joint
    /// indices checked against the skin (see [`Importer::check_joints`]).
    pub(super) fn instances(
        &mut self,
        skeleton: &Skeleton,
        skins: &[Skin],
        meshes: &mut [Mesh],
    ) -> Result<Vec<MeshInstance>, GltfError> {
        let mut instances = Vec::new();
        for (i, node) in self.data.root.nodes.iter().enumerate() {
            let Some(mesh) = node.mesh else { continue };
            let mut skin = node.skin;
            let decoded = !self.data.root.meshes[mesh].primitives.is_empty()
                && !meshes[mesh].primitives.is_empty();
            if skin.is_some()
                && decoded
                && meshes[mesh]
                    .primitives
                    .iter()
                    .all(|p| p.influences.is_none())
            {
                self.warn(
                    &format!("nodes[{i}].skin"),
                    format!("mesh {mesh} has no JOINTS/WEIGHTS; it is drawn unskinned"),
                );
                skin = None;
            }
            instances.push(MeshInstance {
                node: skeleton.from_source(i),
                mesh,
                skin,
            });
        }
        // The smallest skin drawing each mesh: one pass over the nodes, whatever their number.
        let mut smallest: Vec<Option<SkinUser>> = vec![None; meshes.len()];
        for (i, node) in self.data.root.nodes.iter().enumerate() {
            if let (Some(mesh), Some(skin)) = (node.mesh, node.skin) {
                let user = SkinUser {
                    node: i,
                    skin,
                    joints: skins[skin].joints.len(),
                };
                if smallest[mesh].is_none_or(|u| u.joints > user.joints) {
                    smallest[mesh] = Some(user);
                }
            }
        }
        for (index, (mesh, user)) in meshes.iter_mut().zip(smallest).enumerate() {
            if let Some(user) = user {
                self.check_joints(index, mesh, user)?;
            }
        }
        instances.sort_by_key(|i| i.node);
        Ok(instances)
    }

    /// Checks that every joint index of mesh `index` with a non-zero weight lies inside every
    /// skin of a node that draws the mesh. Indices with zero weight that lie outside (the
    /// specification forbids them, but they change nothing) are set to 0, with a warning, so
    /// skinning never reads past a skin's joint matrices.
    pub(crate) fn check_joints(
        &mut self,
        index: usize,
        mesh: &mut Mesh,
        user: SkinUser,
    ) -> Result<(), GltfError> {
        let SkinUser { node, skin, joints } = user;
        let mut cleared = 0usize;
        for (p, prim) in mesh.primitives.iter_mut().enumerate() {
            let Some(infl) = &mut prim.influences else {
                continue;
            };
            for (s, set) in infl.sets.iter_mut().enumerate() {
                // The usual case, every index in range, costs one vectorisable pass.
                let max = set.joints.iter().flatten().copied().max().unwrap_or(0);
                if (max as usize) < joints {
                    continue;
                }
                for (v, (j, w)) in set.joints.iter_mut().zip(&set.weights).enumerate() {
                    for (k, (j, &w)) in j.iter_mut().zip(w).enumerate() {
                        if (*j as usize) < joints {
                            continue;
                        }
                        if w > 0.0 {
                            return Err(self.err(
                                format!("meshes[{index}].primitives[{p}].attributes.JOINTS_{s}"),
                                format!("vertex {v} component {k}: joint index {j} is out of range for skin {skin} used by node {node}, which has {joints} joints"),
                            ));
                        }
                        *j = 0;
                        cleared += 1;
                    }
                }
            }
        }
        if cleared > 0 {
            self.warn(
                &format!("meshes[{index}]"),
                format!("{cleared} joint indices with zero weight lie outside skin {skin} ({joints} joints); they are ignored"),
            );
        }
        Ok(())
    }
}
