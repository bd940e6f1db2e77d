//! Morph targets: per-vertex displacements of positions and normals, blended by weights before
//! skinning, as glTF orders (displaced = base + Σ wᵢ·δᵢ, then skinned).
//!
//! Targets belong to the rig (a primitive's [`MorphTarget`]s, a mesh's default weights and
//! target names). Weights that a pose sets are per-call state: [`MorphWeights`], by node, kept
//! in [`crate::Pose::morphs`]. A node's weights are the pose's if it sets them, else the file's
//! `node.weights`, else the mesh's `weights` (see [`crate::Rig::morph_weights`]).
//!
//! Displacements are stored dense or sparse, whichever is smaller (faces and corrective shapes
//! move few vertices), and a target of weight 0 is skipped, so inactive targets cost nothing.

use std::sync::Arc;

use glam::Vec3;

/// The displacements of one attribute by one target.
#[derive(Debug, Clone, PartialEq)]
pub enum Deltas {
    /// One displacement per vertex.
    Dense(Vec<Vec3>),
    /// The vertices that move, in ascending order, and their displacements.
    Sparse {
        /// Vertex indices.
        indices: Vec<u32>,
        /// Displacement of each listed vertex.
        values: Vec<Vec3>,
    },
}

impl Default for Deltas {
    fn default() -> Deltas {
        Deltas::none()
    }
}

impl Deltas {
    /// No displacement.
    pub fn none() -> Deltas {
        Deltas::Sparse {
            indices: Vec::new(),
            values: Vec::new(),
        }
    }

    /// From one displacement per vertex, kept sparse when at most a third of them are not zero
    /// (a sparse entry costs 16 bytes, a dense one 12).
    pub fn from_dense(values: Vec<Vec3>) -> Deltas {
        let moving = values.iter().filter(|d| **d != Vec3::ZERO).count();
        if moving * 3 > values.len() {
            return Deltas::Dense(values);
        }
        let (indices, values) = values
            .iter()
            .enumerate()
            .filter(|(_, d)| **d != Vec3::ZERO)
            .map(|(i, d)| (i as u32, *d))
            .unzip();
        Deltas::Sparse { indices, values }
    }

    /// Whether no vertex moves.
    pub fn is_none(&self) -> bool {
        match self {
            Deltas::Dense(v) => v.iter().all(|d| *d == Vec3::ZERO),
            Deltas::Sparse { indices, .. } => indices.is_empty(),
        }
    }

    /// Adds `weight` times the displacements of vertices `start..start + out.len()` to `out`
    /// (indices beyond the vertices are ignored, which the loader never produces).
    #[inline]
    pub fn add_scaled(&self, weight: f32, start: usize, out: &mut [Vec3]) {
        match self {
            Deltas::Dense(d) => {
                let d = d.get(start..).unwrap_or(&[]);
                for (o, d) in out.iter_mut().zip(d) {
                    *o += *d * weight;
                }
            }
            Deltas::Sparse { indices, values } => {
                // Indices ascend: the range's entries are one run. Entries out of the range
                // (indices that do not ascend, in a target built by hand) are skipped.
                let end = start + out.len();
                let first = indices.partition_point(|&i| (i as usize) < start);
                let last = indices.partition_point(|&i| (i as usize) < end).max(first);
                let run = indices.get(first..last).unwrap_or(&[]);
                for (&i, d) in run.iter().zip(values.get(first..).unwrap_or(&[])) {
                    if let Some(o) = (i as usize).checked_sub(start).and_then(|k| out.get_mut(k)) {
                        *o += *d * weight;
                    }
                }
            }
        }
    }
}

/// One morph target of a primitive (`TANGENT` displacements are not kept: tangents are not
/// used by previews and are dropped by baking).
///
/// The displacements are shared: targets that name the same accessor (files do this, and a
/// hostile one can name one accessor from thousands of targets) hold one decoded copy.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MorphTarget {
    /// `POSITION` displacements.
    pub positions: Arc<Deltas>,
    /// `NORMAL` displacements.
    pub normals: Arc<Deltas>,
}

/// Morph weights a pose sets, by skeleton node (the node that draws the mesh); nodes not listed
/// keep the file's weights.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MorphWeights {
    /// `(node, weights)`, sorted by node, one entry per node.
    entries: Vec<(usize, Vec<f32>)>,
}

impl MorphWeights {
    /// No weights set.
    pub fn new() -> MorphWeights {
        MorphWeights::default()
    }

    /// Whether no node's weights are set.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The weights set for `node`.
    pub fn get(&self, node: usize) -> Option<&[f32]> {
        self.entries
            .binary_search_by_key(&node, |e| e.0)
            .ok()
            .map(|i| self.entries[i].1.as_slice())
    }

    /// Sets the weights of `node`.
    pub fn set(&mut self, node: usize, weights: Vec<f32>) {
        match self.entries.binary_search_by_key(&node, |e| e.0) {
            Ok(i) => self.entries[i].1 = weights,
            Err(i) => self.entries.insert(i, (node, weights)),
        }
    }

    /// The weights of `node` to edit: the ones set, or `default` copied in first.
    pub fn get_or_insert(&mut self, node: usize, default: &[f32]) -> &mut Vec<f32> {
        let i = match self.entries.binary_search_by_key(&node, |e| e.0) {
            Ok(i) => i,
            Err(i) => {
                self.entries.insert(i, (node, default.to_vec()));
                i
            }
        };
        &mut self.entries[i].1
    }

    /// Every `(node, weights)` set, by node.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &[f32])> + '_ {
        self.entries.iter().map(|(n, w)| (*n, w.as_slice()))
    }
}

/// Output buffers of [`apply_morphs`].
#[derive(Debug, Clone, Default)]
pub struct MorphedVertices {
    /// Displaced positions.
    pub positions: Vec<Vec3>,
    /// Displaced (not renormalised) normals, empty when the input had none.
    pub normals: Vec<Vec3>,
}

/// Displaces `positions` (and `normals`) by the targets whose weight is not zero, into `out`.
/// Returns `false`, leaving `out` untouched, when no target is active: the caller then uses the
/// undisplaced vertices as they are, at no cost. Weights beyond the targets are ignored and
/// missing weights count as zero.
pub fn apply_morphs(
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    targets: &[MorphTarget],
    weights: &[f32],
    out: &mut MorphedVertices,
) -> bool {
    let active = || active_targets(targets, weights);
    if active().next().is_none() {
        return false;
    }
    displace(
        positions,
        0,
        active().map(|(t, w)| (&*t.positions, w)),
        &mut out.positions,
    );
    out.normals.clear();
    if let Some(n) = normals {
        displace(
            n,
            0,
            active().map(|(t, w)| (&*t.normals, w)),
            &mut out.normals,
        );
    }
    true
}

/// The targets of `targets` whose weight in `weights` is not zero, with that weight.
pub(crate) fn active_targets<'a>(
    targets: &'a [MorphTarget],
    weights: &'a [f32],
) -> impl Iterator<Item = (&'a MorphTarget, f32)> + Clone + 'a {
    targets
        .iter()
        .zip(weights)
        .filter(|(_, &w)| w != 0.0 && w.is_finite())
        .map(|(t, &w)| (t, w))
}

/// Dense targets blended in one pass over the vertices.
const GROUP: usize = 4;

/// `out = base + Σ w·δ` for the vertices `start..start + base.len()` (`base` holds theirs).
/// Memory bandwidth is the cost, so dense displacements are summed with the copy of `base`, up
/// to [`GROUP`] per pass over the vertices, and sparse ones are scattered afterwards.
pub(crate) fn displace<'a>(
    base: &[Vec3],
    start: usize,
    deltas: impl Iterator<Item = (&'a Deltas, f32)> + Clone,
    out: &mut Vec<Vec3>,
) {
    let end = start + base.len();
    let dense_range = |d: &'a Deltas| match d {
        Deltas::Dense(values) => values.get(start..end),
        Deltas::Sparse { .. } => None,
    };
    let mut dense = deltas
        .clone()
        .filter_map(|(d, w)| dense_range(d).map(|values| (values, w)));
    let mut group: [(&[Vec3], f32); GROUP] = [(&[], 0.0); GROUP];
    let mut fill = |group: &mut [(&'a [Vec3], f32); GROUP]| {
        let mut k = 0;
        while k < GROUP {
            match dense.next() {
                Some(g) => group[k] = g,
                None => break,
            }
            k += 1;
        }
        k
    };
    let k = fill(&mut group);
    out.clear();
    out.extend(
        base.iter()
            .enumerate()
            .map(|(v, &p)| group[..k].iter().fold(p, |p, (d, w)| p + d[v] * *w)),
    );
    loop {
        let k = fill(&mut group);
        if k == 0 {
            break;
        }
        for (v, p) in out.iter_mut().enumerate() {
            *p = group[..k].iter().fold(*p, |p, (d, w)| p + d[v] * *w);
        }
    }
    for (d, w) in deltas {
        if dense_range(d).is_none() {
            d.add_scaled(w, start, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_and_dense_deltas_displace_alike_and_zero_weights_do_nothing() {
        let base = vec![Vec3::ZERO; 6];
        let mut moved = vec![Vec3::ZERO; 6];
        moved[4] = Vec3::new(1.0, 2.0, 3.0);
        let sparse = Deltas::from_dense(moved.clone());
        assert!(matches!(sparse, Deltas::Sparse { ref indices, .. } if indices == &[4]));
        let dense = Deltas::Dense(moved);
        let targets = [
            MorphTarget {
                positions: Arc::new(sparse),
                normals: Default::default(),
            },
            MorphTarget {
                positions: Arc::new(dense),
                normals: Default::default(),
            },
        ];
        let mut out = MorphedVertices::default();
        assert!(!apply_morphs(&base, None, &targets, &[0.0, 0.0], &mut out));
        assert!(!apply_morphs(&base, None, &targets, &[], &mut out));
        assert!(apply_morphs(&base, None, &targets, &[0.5, 0.25], &mut out));
        assert_eq!(out.positions[4], Vec3::new(0.75, 1.5, 2.25));
        assert_eq!(out.positions[3], Vec3::ZERO);
        // Weights of either kind give the same result alone.
        let (mut a, mut b) = (MorphedVertices::default(), MorphedVertices::default());
        apply_morphs(&base, None, &targets, &[0.3], &mut a);
        apply_morphs(&base, None, &targets, &[0.0, 0.3], &mut b);
        assert_eq!(a.positions, b.positions);
    }

    #[test]
    fn weights_by_node_stay_sorted_and_replace() {
        let mut w = MorphWeights::new();
        w.set(7, vec![1.0]);
        w.set(2, vec![0.5, 0.5]);
        w.get_or_insert(7, &[9.0])[0] = 0.25;
        w.get_or_insert(4, &[0.0, 1.0])[0] = 1.0;
        let all: Vec<(usize, Vec<f32>)> = w.iter().map(|(n, v)| (n, v.to_vec())).collect();
        assert_eq!(
            all,
            vec![(2, vec![0.5, 0.5]), (4, vec![1.0, 1.0]), (7, vec![0.25])]
        );
        assert_eq!(w.get(3), None);
    }
}
