//! Skins and linear blend skinning.
//!
//! glTF defines the skinned position of a vertex as Σ wᵢ · (world(jointᵢ) · IBMᵢ) · v: only the
//! joints' world transforms count, never the transform of the node that instantiates the mesh.
//! Normals use the inverse transpose of the blended matrix, so non-uniform scale keeps them
//! perpendicular to the surface.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use crate::model::mesh::Influences;
use crate::model::morph::{active_targets, displace, MorphTarget, MorphedVertices};
use crate::model::pose::WorldTransforms;
use crate::model::rig::Bounds;
use crate::model::skeleton::Skeleton;

/// A glTF skin: joints (skeleton node indices) and their inverse bind matrices.
#[derive(Debug, Clone)]
pub struct Skin {
    /// The skin's name, empty when none.
    pub name: String,
    /// Skeleton node index of each joint, in the file's `skin.joints` order.
    pub joints: Vec<usize>,
    /// `joint_from_bind` for each joint: identity when the file has no IBM accessor.
    pub inverse_bind: Vec<Affine3A>,
    /// The skeleton root: the `skeleton` node if the file sets it, otherwise the lowest common
    /// ancestor of the joints (possibly a non-joint node); `None` if the joints share no root.
    pub root: Option<usize>,
}

impl Skin {
    /// Fills `out` with the joint matrices world(joint)·IBM.
    pub fn joint_matrices(&self, world: &WorldTransforms, out: &mut Vec<Affine3A>) {
        out.clear();
        out.extend(
            self.joints
                .iter()
                .zip(&self.inverse_bind)
                .map(|(&j, ibm)| world.matrices[j] * *ibm),
        );
    }
}

/// The joints of one skin as a tree of their own: for each joint (in `skin.joints` order) the
/// nearest ancestor that is a joint of the same skin, and how many joint ancestors it has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointTree {
    /// Index in `skin.joints` of each joint's nearest joint ancestor.
    pub parents: Vec<Option<usize>>,
    /// Number of joint ancestors of each joint.
    pub depths: Vec<usize>,
}

impl Skin {
    /// The skin's joint tree, in time linear in the skeleton's nodes: the skeleton is sorted
    /// parent-before-child, so one forward pass carries each node's nearest joint ancestor and
    /// joint depth down to its children (a 10 000-joint chain costs what 10 000 leaves do).
    pub fn joint_tree(&self, skeleton: &Skeleton) -> JointTree {
        const NONE: u32 = u32::MAX;
        let n = skeleton.len();
        let mut joint_of = vec![NONE; n];
        for (k, &node) in self.joints.iter().enumerate() {
            joint_of[node] = k as u32;
        }
        // For every node: its nearest joint ancestor-or-self, and joint ancestors-or-self.
        let mut nearest = vec![NONE; n];
        let mut depth = vec![0u32; n];
        for i in 0..n {
            let (up, up_depth) = match skeleton.parent(i) {
                Some(p) => (nearest[p], depth[p]),
                None => (NONE, 0),
            };
            if joint_of[i] != NONE {
                nearest[i] = joint_of[i];
                depth[i] = up_depth + 1;
            } else {
                nearest[i] = up;
                depth[i] = up_depth;
            }
        }
        let (mut parents, mut depths) = (Vec::new(), Vec::new());
        for &node in &self.joints {
            match skeleton.parent(node) {
                Some(p) => {
                    parents.push((nearest[p] != NONE).then_some(nearest[p] as usize));
                    depths.push(depth[p] as usize);
                }
                None => {
                    parents.push(None);
                    depths.push(0);
                }
            }
        }
        JointTree { parents, depths }
    }
}

/// Vertices displaced and skinned at a time when morph targets are active: the displaced
/// block stays in cache between the two steps (48 KiB of positions and normals).
const MORPH_BLOCK: usize = 2048;

/// Vertex count from which skinning splits its work over rayon's threads. Each vertex is
/// computed alone, so the result is the same bytes whatever the thread count.
const PARALLEL_VERTICES: usize = 16_384;
/// Vertices a thread takes at a time when skinning in parallel (a multiple of [`MORPH_BLOCK`]).
const PARALLEL_CHUNK: usize = 4 * MORPH_BLOCK;

/// Runs `f(start, positions, normals, scratch)` over the output: in one call for few
/// vertices (with `scratch`), else over chunks of [`PARALLEL_CHUNK`] vertices on rayon's
/// threads, each thread with a scratch of its own. `normals` is empty when `has_normals` is
/// false.
fn for_each_chunk<S: Default + Send>(
    out: &mut SkinnedVertices,
    has_normals: bool,
    scratch: &mut S,
    f: impl Fn(usize, &mut [Vec3], &mut [Vec3], &mut S) + Sync,
) {
    use rayon::prelude::*;
    if out.positions.len() < PARALLEL_VERTICES {
        return f(0, &mut out.positions, &mut out.normals, scratch);
    }
    let positions = out.positions.par_chunks_mut(PARALLEL_CHUNK).enumerate();
    if has_normals {
        positions
            .zip(out.normals.par_chunks_mut(PARALLEL_CHUNK))
            .for_each_init(S::default, |s, ((i, p), n)| f(i * PARALLEL_CHUNK, p, n, s));
    } else {
        positions.for_each_init(S::default, |s, (i, p)| f(i * PARALLEL_CHUNK, p, &mut [], s));
    }
}

/// Output buffers of [`skin_vertices`].
#[derive(Debug, Clone, Default)]
pub struct SkinnedVertices {
    /// Skinned positions in world (scene) space.
    pub positions: Vec<Vec3>,
    /// Skinned unit normals, empty when the input had none.
    pub normals: Vec<Vec3>,
}

/// Linear blend skinning of positions (and normals, if given) with any number of influence sets.
///
/// `joint_matrices` must cover every joint index in `influences` (the loader checks this).
/// Vertices with no weights keep their bind-space position, as the loader warned.
pub fn skin_vertices(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    out: &mut SkinnedVertices,
) {
    let n = positions.len();
    out.positions.resize(n, Vec3::ZERO);
    out.normals.resize(normals.map_or(0, |_| n), Vec3::ZERO);
    for_each_chunk(out, normals.is_some(), &mut (), |start, out_p, out_n, _| {
        let end = start + out_p.len();
        skin_range(
            influences,
            joint_matrices,
            start,
            &positions[start..end],
            normals.map(|n| &n[start..end]),
            (out_p, out_n),
        );
    });
    for &v in &influences.unweighted {
        let v = v as usize;
        out.positions[v] = positions[v];
        if let Some(normals) = normals {
            out.normals[v] = normals[v];
        }
    }
}

/// [`skin_vertices`] of `vertices` in place: on entry they hold the bind-pose positions and
/// normals (normals empty for none), on return what [`skin_vertices`] would write, to the bit
/// (each vertex reads only itself). For a caller that owns the bind pose and needs it no
/// more, so that it and a posed copy are not both in memory (15 MB of a 600k-vertex
/// character).
pub fn skin_vertices_in_place(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    vertices: &mut SkinnedVertices,
) {
    let has_normals = !vertices.normals.is_empty();
    debug_assert!(!has_normals || vertices.normals.len() == vertices.positions.len());
    // Unweighted vertices keep their bind position: kept aside, and put back over what the
    // pass writes for them.
    let kept: Vec<(usize, Vec3, Option<Vec3>)> = influences
        .unweighted
        .iter()
        .map(|&v| {
            let v = v as usize;
            let normal = has_normals.then(|| vertices.normals[v]);
            (v, vertices.positions[v], normal)
        })
        .collect();
    for_each_chunk(vertices, has_normals, &mut (), |start, p, n, _| {
        skin_range_in_place(influences, joint_matrices, start, (p, n));
    });
    for (v, position, normal) in kept {
        vertices.positions[v] = position;
        if let Some(normal) = normal {
            vertices.normals[v] = normal;
        }
    }
}

/// [`skin_range`] reading each vertex's position and normal from the slices it writes.
fn skin_range_in_place(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    start: usize,
    (positions, normals): (&mut [Vec3], &mut [Vec3]),
) {
    let end = start + positions.len();
    match influences.sets.as_slice() {
        [set] => {
            let (joints, weights) = (&set.joints[start..end], &set.weights[start..end]);
            let sources = joints.iter().zip(weights);
            if normals.is_empty() {
                for (p, (j, w)) in positions.iter_mut().zip(sources) {
                    *p = blend4(joint_matrices, j, w).transform_point3(*p);
                }
            } else {
                let targets = positions.iter_mut().zip(normals.iter_mut());
                for ((p, n), (j, w)) in targets.zip(sources) {
                    let m = blend4(joint_matrices, j, w);
                    *p = m.transform_point3(*p);
                    *n = transform_normal(&m.matrix3, *n);
                }
            }
        }
        _ => {
            for (k, v) in (start..end).enumerate() {
                let m = blend(influences, joint_matrices, v);
                positions[k] = m.transform_point3(positions[k]);
                if !normals.is_empty() {
                    normals[k] = transform_normal(&m.matrix3, normals[k]);
                }
            }
        }
    }
}

/// The bounds of the positions [`skin_vertices`] would write (no normals), computed chunk by
/// chunk into a small buffer that is folded and reused, so the skinned positions never exist
/// all at once (7 MB for a 600k-vertex character, each page fresh memory the kernel zeroes).
/// Chunks are skinned on rayon's threads and their boxes joined in vertex order: a box is the
/// componentwise minimum and maximum, the first value met winning a tie (`+0.0` against
/// `-0.0`), so the result is the one of a single pass over all the vertices, whatever the
/// thread count.
pub fn skinned_bounds(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    positions: &[Vec3],
) -> Option<Bounds> {
    use rayon::prelude::*;
    let unweighted = &influences.unweighted;
    if !unweighted.is_sorted() {
        // The loader lists them in order; a hand-made list takes the full pass.
        let mut out = SkinnedVertices::default();
        skin_vertices(influences, joint_matrices, positions, None, &mut out);
        return Bounds::of(out.positions);
    }
    let n = positions.len();
    let chunk = |start: usize, buffer: &mut Vec<Vec3>| {
        let end = (start + PARALLEL_CHUNK).min(n);
        buffer.resize(end - start, Vec3::ZERO);
        skin_range(
            influences,
            joint_matrices,
            start,
            &positions[start..end],
            None,
            (buffer, &mut []),
        );
        let first = unweighted.partition_point(|&v| (v as usize) < start);
        let last = unweighted.partition_point(|&v| (v as usize) < end);
        for &v in &unweighted[first..last] {
            buffer[v as usize - start] = positions[v as usize];
        }
        Bounds::of(buffer.iter().copied())
    };
    let join = |a: Option<Bounds>, b: Option<Bounds>| match (a, b) {
        (Some(a), Some(b)) => Some(a.union(b)),
        (a, b) => a.or(b),
    };
    if n < PARALLEL_VERTICES {
        return (0..n)
            .step_by(PARALLEL_CHUNK)
            .map(|start| chunk(start, &mut Vec::new()))
            .fold(None, join);
    }
    let boxes: Vec<Option<Bounds>> = (0..n.div_ceil(PARALLEL_CHUNK))
        .into_par_iter()
        .map_init(Vec::new, |buffer, k| chunk(k * PARALLEL_CHUNK, buffer))
        .collect();
    boxes.into_iter().fold(None, join)
}

/// Skins vertices `start..start + positions.len()` (whose positions and normals are given)
/// into the two output slices of the same length. Unweighted vertices are the caller's.
pub(crate) fn skin_range(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    start: usize,
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    (out_positions, out_normals): (&mut [Vec3], &mut [Vec3]),
) {
    let end = start + positions.len();
    match (influences.sets.as_slice(), normals) {
        // The common case, one set of four: iterators let the compiler drop bounds checks.
        ([set], None) => {
            let (joints, weights) = (&set.joints[start..end], &set.weights[start..end]);
            let sources = positions.iter().zip(joints.iter().zip(weights));
            for (dst, (&p, (j, w))) in out_positions.iter_mut().zip(sources) {
                *dst = blend4(joint_matrices, j, w).transform_point3(p);
            }
        }
        ([set], Some(normals)) => {
            let (joints, weights) = (&set.joints[start..end], &set.weights[start..end]);
            let sources = positions
                .iter()
                .zip(normals)
                .zip(joints.iter().zip(weights));
            let targets = out_positions.iter_mut().zip(out_normals.iter_mut());
            for ((dp, dn), ((&p, &nrm), (j, w))) in targets.zip(sources) {
                let m = blend4(joint_matrices, j, w);
                *dp = m.transform_point3(p);
                *dn = transform_normal(&m.matrix3, nrm);
            }
        }
        _ => {
            for (k, v) in (start..end).enumerate() {
                let m = blend(influences, joint_matrices, v);
                out_positions[k] = m.transform_point3(positions[k]);
                if let Some(normals) = normals {
                    out_normals[k] = transform_normal(&m.matrix3, normals[k]);
                }
            }
        }
    }
}

/// Linear blend skinning of vertices displaced by morph targets first, as glTF orders: the
/// same result as [`crate::morph::apply`] then [`skin_vertices`], computed block by block (see
/// [`MORPH_BLOCK`]) so the displaced vertices never make a pass through memory. Targets of
/// weight 0 cost nothing; with none active this is [`skin_vertices`].
pub fn skin_vertices_morphed(
    influences: &Influences,
    joint_matrices: &[Affine3A],
    (positions, normals): (&[Vec3], Option<&[Vec3]>),
    (targets, weights): (&[MorphTarget], &[f32]),
    block: &mut MorphedVertices,
    out: &mut SkinnedVertices,
) {
    let active = active_targets(targets, weights);
    if active.clone().next().is_none() {
        return skin_vertices(influences, joint_matrices, positions, normals, out);
    }
    let base = positions;
    let n = base.len();
    out.positions.resize(n, Vec3::ZERO);
    out.normals.resize(normals.map_or(0, |_| n), Vec3::ZERO);
    let has_normals = normals.is_some();
    for_each_chunk(out, has_normals, block, |first, out_p, out_n, block| {
        for from in (0..out_p.len()).step_by(MORPH_BLOCK) {
            let to = (from + MORPH_BLOCK).min(out_p.len());
            let (start, end) = (first + from, first + to);
            let positions = active.clone().map(|(t, w)| (&*t.positions, w));
            displace(&base[start..end], start, positions, &mut block.positions);
            block.normals.clear();
            if let Some(normals) = normals {
                let deltas = active.clone().map(|(t, w)| (&*t.normals, w));
                displace(&normals[start..end], start, deltas, &mut block.normals);
            }
            let out_n = if has_normals {
                &mut out_n[from..to]
            } else {
                &mut out_n[..]
            };
            skin_range(
                influences,
                joint_matrices,
                start,
                &block.positions,
                normals.map(|_| block.normals.as_slice()),
                (&mut out_p[from..to], out_n),
            );
        }
    });
    // Unweighted vertices keep their displaced bind position.
    for &v in &influences.unweighted {
        let v = v as usize;
        let positions = active.clone().map(|(t, w)| (&*t.positions, w));
        displace(&base[v..v + 1], v, positions, &mut block.positions);
        out.positions[v] = block.positions[0];
        if let Some(normals) = normals {
            let deltas = active.clone().map(|(t, w)| (&*t.normals, w));
            displace(&normals[v..v + 1], v, deltas, &mut block.normals);
            out.normals[v] = block.normals[0];
        }
    }
}

/// The weighted sum of four joint matrices.
#[inline(always)]
fn blend4(joint_matrices: &[Affine3A], joints: &[u16; 4], weights: &[f32; 4]) -> Affine3A {
    let m = [
        &joint_matrices[joints[0] as usize],
        &joint_matrices[joints[1] as usize],
        &joint_matrices[joints[2] as usize],
        &joint_matrices[joints[3] as usize],
    ];
    let [w0, w1, w2, w3] = *weights;
    let col = |f: fn(&Affine3A) -> Vec3A| f(m[0]) * w0 + f(m[1]) * w1 + f(m[2]) * w2 + f(m[3]) * w3;
    Affine3A {
        matrix3: Mat3A::from_cols(
            col(|a| a.matrix3.x_axis),
            col(|a| a.matrix3.y_axis),
            col(|a| a.matrix3.z_axis),
        ),
        translation: col(|a| a.translation),
    }
}

/// The weighted sum of a vertex's joint matrices over any number of sets.
#[inline(always)]
fn blend(influences: &Influences, joint_matrices: &[Affine3A], v: usize) -> Affine3A {
    let mut acc = Affine3A {
        matrix3: Mat3A::ZERO,
        translation: Vec3A::ZERO,
    };
    for set in &influences.sets {
        let m = blend4(joint_matrices, &set.joints[v], &set.weights[v]);
        acc.matrix3 += m.matrix3;
        acc.translation += m.translation;
    }
    acc
}

/// Transforms a normal by the inverse transpose of `m`, computed from its cofactors (no
/// division, so a singular blend gives a zero normal instead of NaN), and renormalises.
#[inline(always)]
pub fn transform_normal(m: &Mat3A, n: Vec3) -> Vec3 {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let (bc, ca, ab) = (b.cross(c), c.cross(a), a.cross(b));
    // Columns of det·M⁻ᵀ; the determinant's sign keeps mirrored normals pointing outward.
    let sign = a.dot(bc).signum();
    let r = (bc * n.x + ca * n.y + ab * n.z) * sign;
    // `normalize_or_zero` with its overflow taken care of: a plain norm of a normal whose
    // blend holds huge (finite) values overflows to a zero normal.
    if (1e-30..1e30).contains(&r.length_squared()) {
        return Vec3::from(r.normalize_or_zero());
    }
    crate::model::rotation::unit_vec3(Vec3::from(r)).unwrap_or(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;
    use crate::model::mesh::InfluenceSet;
    use glam::Quat;

    #[test]
    fn joint_tree_skips_non_joint_nodes_and_counts_joint_ancestors() {
        use crate::model::skeleton::RawNode;
        use crate::model::transform::Trs;
        // 0 → 1 → 2 → 3, and 1 → 4; joints are 3, 0, 4, 1 (child first), node 2 is no joint.
        let children: [&[usize]; 5] = [&[1], &[2, 4], &[3], &[], &[]];
        let raw: Vec<RawNode> = children
            .iter()
            .map(|c| RawNode {
                name: String::new(),
                children: c.to_vec(),
                rest: Trs::IDENTITY,
            })
            .collect();
        let s = Skeleton::build(&raw).unwrap();
        let skin = Skin {
            name: String::new(),
            joints: [3, 0, 4, 1].iter().map(|&j| s.from_source(j)).collect(),
            inverse_bind: vec![Affine3A::IDENTITY; 4],
            root: None,
        };
        let tree = skin.joint_tree(&s);
        assert_eq!(tree.parents, vec![Some(3), None, Some(3), Some(1)]);
        assert_eq!(tree.depths, vec![2, 0, 2, 1]);
    }

    #[test]
    fn normals_follow_the_inverse_transpose_under_non_uniform_scale() {
        // Scaling x by 2 tilts a 45° normal toward y: M⁻ᵀ n ∝ (0.5, 1, 0).
        let m = Mat3A::from_diagonal(Vec3::new(2.0, 1.0, 1.0));
        let n = transform_normal(&m, Vec3::new(1.0, 1.0, 0.0).normalize());
        assert!(
            (n - Vec3::new(0.5, 1.0, 0.0).normalize()).length() < 1e-6,
            "{n}"
        );
        // A mirror keeps the normal on the mirrored surface's outside.
        let mirror = Mat3A::from_diagonal(Vec3::new(-1.0, 1.0, 1.0));
        let n = transform_normal(&mirror, Vec3::X);
        assert!((n - Vec3::NEG_X).length() < 1e-6, "{n}");
    }

    #[test]
    fn blend_of_two_joints_interpolates_and_unweighted_vertices_stay() {
        let joints = [
            Affine3A::from_translation(Vec3::new(1.0, 0.0, 0.0)),
            Affine3A::from_quat(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        ];
        let infl = Influences {
            sets: vec![InfluenceSet {
                joints: vec![[0, 1, 0, 0], [0, 0, 0, 0]],
                weights: vec![[0.25, 0.75, 0.0, 0.0], [0.0; 4]],
            }],
            unweighted: vec![1],
        };
        let pos = [Vec3::X, Vec3::new(5.0, 5.0, 5.0)];
        let mut out = SkinnedVertices::default();
        skin_vertices(&infl, &joints, &pos, Some(&[Vec3::Z, Vec3::Y]), &mut out);
        // 0.25·(2,0,0) + 0.75·(0,1,0)
        assert_approx_eq(out.positions[0], Vec3::new(0.5, 0.75, 0.0), 1e-6, "blend");
        assert_eq!(out.positions[1], pos[1]);
        assert_approx_eq(out.normals[0], Vec3::Z, 1e-6, "blended normal");
        assert_eq!(out.normals[1], Vec3::Y);
    }

    /// `sets` influence sets over `n` vertices of joints 0–2 (weights 0.5, `step`·(v mod
    /// `period`) and the rest, split over the sets), with vertices 0, 5, n/2 and n − 1
    /// unweighted.
    fn influences_with_unweighted(n: usize, sets: usize, period: usize, step: f32) -> Influences {
        let set = |k: usize| InfluenceSet {
            joints: (0..n).map(|v| [((v + k) % 3) as u16, 1, 2, 0]).collect(),
            weights: (0..n)
                .map(|v| {
                    let w = step * (v % period) as f32;
                    [0.5, w, 0.5 - w, 0.0]
                })
                .map(|w| w.map(|x| x / sets as f32))
                .collect(),
        };
        let mut infl = Influences {
            sets: (0..sets).map(set).collect(),
            unweighted: vec![0, 5, (n / 2) as u32, (n - 1) as u32],
        };
        for &v in &infl.unweighted.clone() {
            for s in &mut infl.sets {
                s.weights[v as usize] = [0.0; 4];
            }
        }
        infl
    }

    #[test]
    fn skinned_bounds_are_the_bounds_of_the_skinned_vertices_bit_for_bit() {
        // Few vertices (one pass), many (parallel chunks, unweighted ones in several), two
        // sets, and skinned values of both zero signs at the box's edges.
        for (n, sets) in [
            (37, 1),
            (PARALLEL_VERTICES + 3 * PARALLEL_CHUNK + 5, 1),
            (9000, 2),
        ] {
            let joints = [
                Affine3A::from_translation(Vec3::new(1.0, 0.0, 0.0)),
                Affine3A::from_quat(Quat::from_rotation_z(0.7)),
                Affine3A::from_scale(Vec3::new(-1.0, 1.0, 0.0)),
            ];
            let infl = influences_with_unweighted(n, sets, 2, 0.25);
            let pos: Vec<Vec3> = (0..n)
                .map(|v| match v % 4 {
                    0 => Vec3::new(0.0, -0.0, 0.0),
                    1 => Vec3::new(-0.0, 0.0, -0.0),
                    _ => Vec3::new((v as f32 * 1e-3).sin(), (v as f32).cos(), 1e-3 * v as f32),
                })
                .collect();
            let mut out = SkinnedVertices::default();
            skin_vertices(&infl, &joints, &pos, None, &mut out);
            let want = Bounds::of(out.positions.iter().copied()).unwrap();
            let got = skinned_bounds(&infl, &joints, &pos).unwrap();
            let bits =
                |b: Bounds| [b.min.to_array(), b.max.to_array()].map(|v| v.map(f32::to_bits));
            assert_eq!(bits(got), bits(want), "{n} vertices, {sets} sets");
        }
    }

    #[test]
    fn skinning_in_place_equals_skinning_into_new_lists_bit_for_bit() {
        // One pass and parallel chunks, one and two sets, with and without normals, and
        // unweighted vertices (whose all-zero blend must not be written over them) first,
        // last and inside chunks.
        let joints = [
            Affine3A::from_translation(Vec3::new(1.0, 0.0, 0.0)),
            Affine3A::from_quat(Quat::from_rotation_z(0.7)),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(-1.0, 2.0, 0.5),
                Quat::from_rotation_x(0.3),
                Vec3::new(0.0, 0.2, -1.0),
            ),
        ];
        for (n, sets) in [
            (37, 1),
            (PARALLEL_VERTICES + 3 * PARALLEL_CHUNK + 5, 1),
            (20_000, 2),
        ] {
            let infl = influences_with_unweighted(n, sets, 3, 0.125);
            let f = |v: usize| v as f32;
            let pos: Vec<Vec3> = (0..n)
                .map(|v| Vec3::new((f(v) * 1e-3).sin(), f(v).cos(), 1e-3 * f(v)))
                .collect();
            let nrm: Vec<Vec3> = (0..n)
                .map(|v| Vec3::new(f(v).sin(), 1.0, f(v).cos()).normalize())
                .collect();
            for normals in [false, true] {
                let mut want = SkinnedVertices::default();
                skin_vertices(&infl, &joints, &pos, normals.then_some(&nrm[..]), &mut want);
                let mut got = SkinnedVertices {
                    positions: pos.clone(),
                    normals: if normals { nrm.clone() } else { Vec::new() },
                };
                skin_vertices_in_place(&infl, &joints, &mut got);
                let bits = |v: &[Vec3]| -> Vec<[u32; 3]> {
                    v.iter().map(|p| p.to_array().map(f32::to_bits)).collect()
                };
                let case = format!("{n} vertices, {sets} sets, normals {normals}");
                assert!(bits(&got.positions) == bits(&want.positions), "{case}");
                assert!(bits(&got.normals) == bits(&want.normals), "{case}");
                assert_eq!(got.positions[5], pos[5], "{case}: unweighted kept");
                assert_ne!(got.positions[1], pos[1], "{case}: weighted moved");
            }
        }
    }

    #[test]
    fn skinning_displaced_blocks_equals_displacing_then_skinning() {
        use crate::model::morph::{apply_morphs, Deltas, MorphTarget, MorphedVertices};
        // More vertices than a block (and, the second time, enough to run in parallel
        // chunks), two influence layouts, dense and sparse targets, one unweighted vertex.
        for n in [
            2 * MORPH_BLOCK + 37,
            PARALLEL_VERTICES + PARALLEL_CHUNK + 37,
        ] {
            let joints = [
                Affine3A::from_translation(Vec3::new(1.0, 0.0, 0.0)),
                Affine3A::from_quat(Quat::from_rotation_z(0.7)),
            ];
            let mut infl = Influences {
                sets: vec![InfluenceSet {
                    joints: (0..n).map(|v| [(v % 2) as u16, 1, 0, 0]).collect(),
                    weights: (0..n)
                        .map(|v| {
                            [
                                0.3 + 0.4 * (v % 3) as f32 / 3.0,
                                0.7 - 0.4 * (v % 3) as f32 / 3.0,
                                0.0,
                                0.0,
                            ]
                        })
                        .collect(),
                }],
                unweighted: vec![5],
            };
            infl.sets[0].weights[5] = [0.0; 4];
            let pos: Vec<Vec3> = (0..n)
                .map(|v| Vec3::new(v as f32 * 1e-3, 1.0, 0.0))
                .collect();
            let nrm: Vec<Vec3> = (0..n).map(|_| Vec3::Y).collect();
            let dense = Deltas::Dense(
                (0..n)
                    .map(|v| Vec3::new(0.0, 0.0, v as f32 * 1e-4))
                    .collect(),
            );
            let mut moved = vec![Vec3::ZERO; n];
            for v in [5, MORPH_BLOCK - 1, MORPH_BLOCK, n - 1] {
                moved[v] = Vec3::new(0.5, 0.25, 0.0);
            }
            let sparse = Deltas::from_dense(moved);
            assert!(matches!(sparse, Deltas::Sparse { .. }));
            let targets = [
                MorphTarget {
                    positions: std::sync::Arc::new(dense.clone()),
                    normals: std::sync::Arc::new(dense),
                },
                MorphTarget::default(),
                MorphTarget {
                    positions: std::sync::Arc::new(sparse.clone()),
                    normals: std::sync::Arc::new(sparse),
                },
            ];
            let weights = [0.5, 1.0, -0.75];
            for normals in [None, Some(nrm.as_slice())] {
                let mut displaced = MorphedVertices::default();
                assert!(apply_morphs(
                    &pos,
                    normals,
                    &targets,
                    &weights,
                    &mut displaced
                ));
                let mut expected = SkinnedVertices::default();
                let dn = normals.map(|_| displaced.normals.as_slice());
                skin_vertices(&infl, &joints, &displaced.positions, dn, &mut expected);
                // Against one sequential pass over every vertex (the parallel chunks change
                // nothing).
                let mut whole = SkinnedVertices {
                    positions: vec![Vec3::ZERO; n],
                    normals: vec![Vec3::ZERO; dn.map_or(0, |_| n)],
                };
                skin_range(
                    &infl,
                    &joints,
                    0,
                    &displaced.positions,
                    dn,
                    (&mut whole.positions, &mut whole.normals),
                );
                whole.positions[5] = displaced.positions[5];
                if let Some(dn) = dn {
                    whole.normals[5] = dn[5];
                }
                assert_eq!(whole.positions, expected.positions);
                assert_eq!(whole.normals, expected.normals);
                let mut got = SkinnedVertices::default();
                let mut block = MorphedVertices::default();
                skin_vertices_morphed(
                    &infl,
                    &joints,
                    (&pos, normals),
                    (&targets, &weights),
                    &mut block,
                    &mut got,
                );
                assert_eq!(got.positions, expected.positions);
                assert_eq!(got.normals, expected.normals);
                assert_eq!(
                    got.positions[5], displaced.positions[5],
                    "unweighted keeps its displaced bind position"
                );
            }
        }
    }
}
