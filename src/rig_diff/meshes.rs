//! Skinned meshes of the two rigs paired, and their per-vertex weights compared through the
//! joint matching.

use super::matching::JointMatching;
use super::options::RigDiffOptions;
use super::report::{JointWeightChange, MeshChange, WeightChanges};
use crate::humanoid::JointTree;
use crate::model::rig::Rig;

/// A skinned mesh instance of A paired with one of B (indices into `Rig::instances`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeshPair {
    pub a: usize,
    pub b: usize,
}

/// Pairs the skinned meshes of both skins by name (then by order), and keeps the pairs whose
/// primitives and vertex counts agree; the others, and bind geometry that moved, are changes.
pub(super) fn pair_meshes(
    a: &Rig,
    b: &Rig,
    o: &RigDiffOptions,
    size: f32,
    changes: &mut Vec<MeshChange>,
) -> Vec<MeshPair> {
    let skinned = |r: &Rig, skin: usize| -> Vec<usize> {
        (0..r.instances.len())
            .filter(|&k| r.instances[k].skin == Some(skin))
            .collect::<Vec<usize>>()
    };
    let mesh_a = |k: usize| &a.meshes[a.instances[k].mesh];
    let mesh_b = |k: usize| &b.meshes[b.instances[k].mesh];
    let (ma, mut mb) = (skinned(a, o.skin_a), skinned(b, o.skin_b));
    let mut pairs = Vec::new();
    let mut unpaired = Vec::new();
    // By name first, then what is left in order.
    for &x in &ma {
        let name = &mesh_a(x).name;
        match mb
            .iter()
            .position(|&y| !name.is_empty() && mesh_b(y).name == *name)
        {
            Some(k) => pairs.push(MeshPair {
                a: x,
                b: mb.remove(k),
            }),
            None => unpaired.push(x),
        }
    }
    let mut unpaired_a = Vec::new();
    for x in unpaired {
        if mb.is_empty() {
            unpaired_a.push(x);
        } else {
            pairs.push(MeshPair {
                a: x,
                b: mb.remove(0),
            });
        }
    }
    for x in unpaired_a {
        changes.push(MeshChange {
            mesh: mesh_a(x).name.clone(),
            problem: "skinned in A, no skinned mesh of B to pair it with".into(),
        });
    }
    for y in mb {
        changes.push(MeshChange {
            mesh: mesh_b(y).name.clone(),
            problem: "skinned in B, no skinned mesh of A to pair it with".into(),
        });
    }
    let tol = o.position_tolerance * size;
    pairs.retain(|p| {
        let (pa, pb) = (mesh_a(p.a), mesh_b(p.b));
        let name = if pa.name.is_empty() { pb.name.clone() } else { pa.name.clone() };
        if pa.primitives.len() != pb.primitives.len() {
            changes.push(MeshChange {
                mesh: name,
                problem: format!("{} primitives in A, {} in B", pa.primitives.len(), pb.primitives.len()),
            });
            return false;
        }
        for (k, (x, y)) in pa.primitives.iter().zip(&pb.primitives).enumerate() {
            if x.positions.len() != y.positions.len() {
                changes.push(MeshChange {
                    mesh: name,
                    problem: format!(
                        "primitive {k}: {} vertices in A, {} in B (weights and poses are not compared)",
                        x.positions.len(),
                        y.positions.len()
                    ),
                });
                return false;
            }
            let moved = x
                .positions
                .iter()
                .zip(&y.positions)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0f32, f32::max);
            if moved > tol {
                changes.push(MeshChange {
                    mesh: name.clone(),
                    problem: format!("primitive {k}: bind positions moved by up to {moved}"),
                });
            }
        }
        true
    });
    pairs
}

/// Per-vertex weight changes, with A's joints mapped to B's through the matching.
pub(super) fn weights(
    a: &Rig,
    b: &Rig,
    ta: &JointTree,
    tb: &JointTree,
    m: &JointMatching,
    meshes: &[MeshPair],
    o: &RigDiffOptions,
) -> WeightChanges {
    // Weights are keyed by B's joint index; A's removed joints get keys past B's joints.
    let key_of_a = |i: usize| m.b_of(i).unwrap_or(tb.len() + i);
    let name_of_key = |k: usize| {
        if k < tb.len() {
            tb.names[k].clone()
        } else {
            ta.names[k - tb.len()].clone()
        }
    };
    let mut out = WeightChanges::default();
    let mut per_joint: std::collections::BTreeMap<usize, (usize, f32)> = Default::default();
    let mut wa: Vec<(usize, f32)> = Vec::new();
    let mut wb: Vec<(usize, f32)> = Vec::new();
    for p in meshes {
        let (ma, mb) = (
            &a.meshes[a.instances[p.a].mesh],
            &b.meshes[b.instances[p.b].mesh],
        );
        for (x, y) in ma.primitives.iter().zip(&mb.primitives) {
            let (Some(ia), Some(ib)) = (&x.influences, &y.influences) else {
                continue;
            };
            for v in 0..x.positions.len() {
                gather(ia, v, &mut wa, key_of_a);
                gather(ib, v, &mut wb, |j| j);
                out.vertices += 1;
                let mut changed = false;
                // Both lists are sorted by key; walk them together.
                let (mut s, mut t) = (0, 0);
                while s < wa.len() || t < wb.len() {
                    let (key, d) = match (wa.get(s), wb.get(t)) {
                        (Some(&(ka, x)), Some(&(kb, y))) if ka == kb => {
                            s += 1;
                            t += 1;
                            (ka, (x - y).abs())
                        }
                        (Some(&(ka, x)), Some(&(kb, _))) if ka < kb => {
                            s += 1;
                            (ka, x)
                        }
                        (Some(&(ka, x)), None) => {
                            s += 1;
                            (ka, x)
                        }
                        (_, Some(&(kb, y))) => {
                            t += 1;
                            (kb, y)
                        }
                        (None, None) => break,
                    };
                    if d > o.weight_tolerance {
                        changed = true;
                        let e = per_joint.entry(key).or_default();
                        e.0 += 1;
                        e.1 = e.1.max(d);
                    }
                    out.largest = out.largest.max(d);
                }
                out.changed += usize::from(changed);
            }
        }
    }
    let mut joints: Vec<JointWeightChange> = per_joint
        .into_iter()
        .map(|(k, (vertices, largest))| JointWeightChange {
            joint: name_of_key(k),
            vertices,
            largest,
        })
        .collect();
    joints.sort_by(|x, y| y.vertices.cmp(&x.vertices).then(x.joint.cmp(&y.joint)));
    out.joints = joints;
    out
}

/// The non-zero weights of vertex `v`, keyed by `key(joint)`, summed per key and sorted.
fn gather(
    infl: &crate::model::mesh::Influences,
    v: usize,
    out: &mut Vec<(usize, f32)>,
    key: impl Fn(usize) -> usize,
) {
    out.clear();
    for set in &infl.sets {
        for (&j, &w) in set.joints[v].iter().zip(&set.weights[v]) {
            if w > 0.0 {
                out.push((key(j as usize), w));
            }
        }
    }
    out.sort_by_key(|&(k, _)| k);
    out.dedup_by(|next, kept| {
        if next.0 == kept.0 {
            kept.1 += next.1;
            true
        } else {
            false
        }
    });
}
