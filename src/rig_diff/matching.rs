//! Which joint of rig B is which joint of rig A.
//!
//! Names first (the common case: a re-export keeps them), then the humanoid map (a rig renamed
//! from one convention to another keeps its bones), then place and shape: an unmatched joint of
//! B whose rest position equals an unmatched joint of A and whose parent is the match of A's
//! parent is the same joint renamed. What is left over was added (in B) or removed (from A).

use std::collections::HashMap;

use crate::humanoid::{HumanoidMap, JointTree};

/// How a pair of joints was matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MatchedBy {
    /// Same name.
    Name,
    /// Same humanoid bone.
    Humanoid,
    /// Same rest position and matching parent.
    Position,
}

/// The joint correspondence between two skins, in indices of their [`JointTree`]s.
#[derive(Debug, Clone, Default)]
pub struct JointMatching {
    /// Matched pairs (a, b, how), in A's order.
    pub pairs: Vec<(usize, usize, MatchedBy)>,
    /// Joints of A with no match (removed).
    pub removed: Vec<usize>,
    /// Joints of B with no match (added).
    pub added: Vec<usize>,
    b_of_a: Vec<Option<usize>>,
}

impl JointMatching {
    /// The joint of B matched to joint `a` of A.
    pub fn b_of(&self, a: usize) -> Option<usize> {
        self.b_of_a.get(a).copied().flatten()
    }
}

/// Matches the joints of `a` and `b`; `size` is the character's size (positions closer than
/// `position_tolerance × size` are the same place). `maps` are the humanoid maps of `a` and `b`
/// (ids as the trees' `ids`), each detected from its tree when `None`.
pub fn match_joints(
    a: &JointTree,
    b: &JointTree,
    maps: (Option<&HumanoidMap>, Option<&HumanoidMap>),
    size: f32,
    position_tolerance: f32,
) -> JointMatching {
    let mut b_of_a: Vec<Option<usize>> = vec![None; a.len()];
    let mut a_of_b: Vec<Option<usize>> = vec![None; b.len()];
    let mut how: Vec<Option<MatchedBy>> = vec![None; a.len()];
    // 1. Names (duplicates pair up in order).
    let mut by_name: HashMap<&str, Vec<usize>> = HashMap::new();
    for (j, n) in b.names.iter().enumerate().rev() {
        by_name.entry(n.as_str()).or_default().push(j);
    }
    for (i, n) in a.names.iter().enumerate() {
        if let Some(j) = by_name.get_mut(n.as_str()).and_then(Vec::pop) {
            b_of_a[i] = Some(j);
            a_of_b[j] = Some(i);
            how[i] = Some(MatchedBy::Name);
        }
    }
    // 2. Humanoid bones.
    if b_of_a.iter().any(Option::is_none) {
        let detected = |map: Option<&HumanoidMap>, t: &JointTree| {
            map.cloned().unwrap_or_else(|| HumanoidMap::detect(t))
        };
        let (ma, mb) = (detected(maps.0, a), detected(maps.1, b));
        let index = |t: &JointTree, id: usize| t.ids.iter().position(|&x| x == id);
        for (bone, ida) in ma.iter() {
            let (Some(i), Some(j)) = (index(a, ida), mb.get(bone).and_then(|id| index(b, id)))
            else {
                continue;
            };
            if b_of_a[i].is_none() && a_of_b[j].is_none() {
                b_of_a[i] = Some(j);
                a_of_b[j] = Some(i);
                how[i] = Some(MatchedBy::Humanoid);
            }
        }
    }
    // 3. Place and parent, parents first so a renamed chain matches link by link.
    let tol = position_tolerance * size;
    let order = parents_first(a);
    for &i in &order {
        if b_of_a[i].is_some() {
            continue;
        }
        let want_parent = a.parents[i].map(|p| b_of_a[p]);
        let best = (0..b.len())
            .filter(|&j| a_of_b[j].is_none())
            .filter(|&j| match want_parent {
                None => b.parents[j].is_none(),
                Some(wp) => wp.is_some() && b.parents[j] == wp,
            })
            .map(|j| (j, (a.rest_positions[i] - b.rest_positions[j]).length()))
            .filter(|&(_, d)| d <= tol)
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((j, _)) = best {
            b_of_a[i] = Some(j);
            a_of_b[j] = Some(i);
            how[i] = Some(MatchedBy::Position);
        }
    }
    JointMatching {
        pairs: (0..a.len())
            .filter_map(|i| Some((i, b_of_a[i]?, how[i]?)))
            .collect(),
        removed: (0..a.len()).filter(|&i| b_of_a[i].is_none()).collect(),
        added: (0..b.len()).filter(|&j| a_of_b[j].is_none()).collect(),
        b_of_a,
    }
}

/// Tree indices with every parent before its children.
fn parents_first(t: &JointTree) -> Vec<usize> {
    let n = t.len();
    let mut children = vec![Vec::new(); n];
    let mut stack = Vec::new();
    for (i, p) in t.parents.iter().enumerate() {
        match *p {
            Some(p) if p < n => children[p].push(i),
            _ => stack.push(i),
        }
    }
    stack.reverse();
    let mut out = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    while let Some(i) = stack.pop() {
        if std::mem::replace(&mut seen[i], true) {
            continue;
        }
        out.push(i);
        stack.extend(children[i].iter().rev());
    }
    out
}
