//! Finding the humanoid bones of a joint tree: names for the limbs, structure for the trunk,
//! and the skeleton's symmetry when names say nothing.
//!
//! Names are reliable for limbs (`LeftForeArm`, `upperarm_l`, `thigh.R`) but not for the trunk:
//! Rigify calls its hips `spine`, Mixamo numbers its spine `Spine`, `Spine1`, `Spine2`, UE5 has
//! five `spine_0N`. So limbs come from names, checked against the hierarchy (a lower arm must lie
//! below its upper arm), and the trunk from structure: the hips are where the legs' chains and
//! the spine's meet (a joint named pelvis above wins when that is a spine bone), the bones
//! between hips and the arms' common ancestor are spine, chest and upper chest (names that say
//! chest or upper chest place those two), the chain from there that is not an arm leads
//! through the neck to the head, which ends where the eyes and jaw hang. When names find no
//! limbs at all, the limbs are the longest mirror-symmetric chains: the pair that runs down is
//! the legs, the pair above it the arms. Each bone keeps its evidence: a name, the shape, or a
//! guess (a limb part taken for its place between named ones).

use std::collections::BTreeMap;

use glam::Vec3;

use super::bones::Evidence;
use super::bones::{Finger, HumanBone, Limb, Side};
use super::names::{classify, NameClass, Part, SpineHint};
use super::tree::{JointTree, Topology};
use crate::model::geometry::points_size;

/// What a detection found, in tree indices.
#[derive(Debug, Default)]
pub(crate) struct Found {
    pub bones: BTreeMap<HumanBone, usize>,
    pub evidence: BTreeMap<HumanBone, Evidence>,
    /// Whether the limbs came from the skeleton's shape rather than names.
    pub by_shape: bool,
}

struct Ctx<'a> {
    tree: &'a JointTree,
    topo: Topology,
    classes: Vec<Option<NameClass>>,
    size: f32,
    /// Each joint's child on its main chain: the one with the largest subtree (first on ties).
    main_child: Vec<Option<usize>>,
    /// The number of joints of each joint's main chain (itself included), and its last joint.
    chain_len: Vec<usize>,
    chain_end: Vec<usize>,
    found: Found,
}

/// The most chains of one joint count below one joint that are searched for mirror-image
/// pairs. A humanoid's limbs come in pairs; a crowd of equal chains is hair, cloth or a
/// fuzzer's fan, and comparing every two of them costs the square of the crowd.
const MAX_EQUAL_CHAINS: usize = 64;

/// Detects the humanoid bones of `tree`.
pub(crate) fn detect(tree: &JointTree) -> Found {
    let topo = tree.topology();
    let classes: Vec<Option<NameClass>> = tree.names.iter().map(|n| classify(n)).collect();
    let size = points_size(&tree.rest_positions);
    let main_child: Vec<Option<usize>> = topo
        .children
        .iter()
        .map(|kids| {
            kids.iter()
                .copied()
                .max_by_key(|&c| (topo.subtree_size[c], std::cmp::Reverse(c)))
        })
        .collect();
    let mut chain_len = vec![1; tree.len()];
    let mut chain_end: Vec<usize> = (0..tree.len()).collect();
    for &j in &topo.post_order {
        if let Some(c) = main_child[j] {
            chain_len[j] = 1 + chain_len[c];
            chain_end[j] = chain_end[c];
        }
    }
    let mut cx = Ctx {
        tree,
        topo,
        classes,
        size,
        main_child,
        chain_len,
        chain_end,
        found: Found::default(),
    };
    let named_limbs = cx.classes.iter().any(|c| {
        matches!(
            c,
            Some(NameClass {
                part: Part::Limb(Limb::UpperArm | Limb::UpperLeg | Limb::LowerLeg | Limb::Hand),
                ..
            })
        )
    });
    if named_limbs {
        for side in [Side::Left, Side::Right] {
            cx.named_limb(
                side,
                &[Limb::UpperLeg, Limb::LowerLeg, Limb::Foot, Limb::Toes],
                None,
            );
            cx.named_limb(
                side,
                &[Limb::UpperArm, Limb::LowerArm, Limb::Hand],
                Some(Limb::Shoulder),
            );
        }
    }
    if !cx.has_limbs() {
        cx.found = Found::default();
        cx.found.by_shape = true;
        cx.shape_limbs();
        if !cx.has_limbs() {
            // Without two arms and two legs the shape is not a humanoid's (a quadruped's hind
            // legs are symmetric too): claim nothing rather than half a map.
            return Found {
                by_shape: true,
                ..Found::default()
            };
        }
    }
    cx.trunk();
    for side in [Side::Left, Side::Right] {
        cx.fingers(side);
    }
    cx.head_parts();
    cx.found
}

impl Ctx<'_> {
    fn has_limbs(&self) -> bool {
        use HumanBone as B;
        [
            B::LeftUpperLeg,
            B::RightUpperLeg,
            B::LeftUpperArm,
            B::RightUpperArm,
        ]
        .iter()
        .all(|b| self.found.bones.contains_key(b))
    }

    /// Maps `bone` to `joint`, settled by structure (`by_structure`) or by its name.
    fn set(&mut self, bone: HumanBone, joint: usize, by_structure: bool) {
        let evidence = if by_structure {
            Evidence::Shape
        } else {
            Evidence::Name
        };
        self.set_as(bone, joint, evidence);
    }

    fn set_as(&mut self, bone: HumanBone, joint: usize, evidence: Evidence) {
        self.found.bones.insert(bone, joint);
        self.found.evidence.insert(bone, evidence);
    }

    fn candidates(&self, side: Side, limb: Limb) -> Vec<usize> {
        let mut c: Vec<usize> = (0..self.tree.len())
            .filter(|&i| {
                self.classes[i]
                    == Some(NameClass {
                        side: Some(side),
                        part: Part::Limb(limb),
                    })
            })
            .collect();
        c.sort_by_key(|&i| (self.topo.depth[i], i));
        c
    }

    /// For every joint, the first of `cands` (in their order) that lies below it, from one
    /// children-before-parents pass rather than a scan of `cands` per joint asked about.
    fn first_below(&self, cands: &[usize]) -> Vec<Option<usize>> {
        let n = self.tree.len();
        let mut rank = vec![usize::MAX; n];
        for (r, &c) in cands.iter().enumerate().rev() {
            rank[c] = r;
        }
        let mut below = vec![usize::MAX; n];
        for &j in &self.topo.post_order {
            below[j] = self.topo.children[j]
                .iter()
                .map(|&c| rank[c].min(below[c]))
                .min()
                .unwrap_or(usize::MAX);
        }
        below.into_iter().map(|r| cands.get(r).copied()).collect()
    }

    /// The path from `from` (exclusive) down to `to` (inclusive), top first.
    fn path_down(&self, from: usize, to: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut n = to;
        while n != from {
            path.push(n);
            match self.tree.parents[n] {
                Some(p) => n = p,
                None => return Vec::new(),
            }
        }
        path.reverse();
        path
    }

    /// Assigns a named limb chain (`parts` top to bottom, each below the previous) and its
    /// optional named root part above it (the shoulder). Missing middle or end parts are guessed
    /// from the hierarchy.
    fn named_limb(&mut self, side: Side, parts: &[Limb], above: Option<Limb>) {
        let cands: Vec<Vec<usize>> = parts.iter().map(|&l| self.candidates(side, l)).collect();
        // The first candidate of each later part below every joint: one pass per part, so
        // many candidates (a fan of `LeftHand` children) cost no product of their counts.
        let below: Vec<Vec<Option<usize>>> = cands[1..]
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Vec::new()
                } else {
                    self.first_below(c)
                }
            })
            .collect();
        // Pick, for each candidate of the first part that has one, the chain that lies below it.
        let mut best: Option<Vec<Option<usize>>> = None;
        let starts: Vec<Option<usize>> = if cands[0].is_empty() {
            vec![None]
        } else {
            cands[0].iter().map(|&c| Some(c)).collect()
        };
        for start in starts {
            let mut chain = vec![start];
            let mut last = start;
            for (c, below) in cands[1..].iter().zip(&below) {
                let pick = match last {
                    _ if c.is_empty() => None,
                    None => c.first().copied(),
                    Some(l) => below[l],
                };
                chain.push(pick);
                if pick.is_some() {
                    last = pick;
                }
            }
            let score = chain.iter().filter(|c| c.is_some()).count();
            if best
                .as_ref()
                .is_none_or(|b| score > b.iter().filter(|c| c.is_some()).count())
            {
                best = Some(chain);
            }
        }
        let Some(mut chain) = best else { return };
        if chain.iter().all(Option::is_none) {
            return;
        }
        let named: Vec<bool> = chain.iter().map(Option::is_some).collect();
        // A missing first part: the parent of the second (when the second is named).
        if chain[0].is_none() {
            if let Some(second) = chain[1] {
                chain[0] = self.tree.parents[second];
            }
        }
        // Missing parts between named ones lie on the path; missing end parts follow the main
        // chain (only the two middle parts of four, and the end of the required three, so a
        // leaf helper is not taken for toes).
        for k in 1..chain.len() {
            if chain[k].is_some() {
                continue;
            }
            let next_named = (k + 1..chain.len()).find_map(|m| chain[m].map(|j| (m, j)));
            let prev = chain[k - 1];
            chain[k] = match (prev, next_named) {
                // Between two known parts: the first joint on the path from one to the other,
                // if the path is long enough to hold the parts still missing.
                (Some(p), Some((m, j))) => {
                    let path = self.path_down(p, j);
                    (path.len() > m - k).then(|| path[0])
                }
                (Some(p), None) if k < 3 => self.main_child[p],
                _ => None,
            };
        }
        for (k, (&limb, joint)) in parts.iter().zip(&chain).enumerate() {
            if let Some(j) = *joint {
                // A part taken for its place next to named ones is a guess.
                let evidence = if named[k] {
                    Evidence::Name
                } else {
                    Evidence::Guessed
                };
                self.set_as(HumanBone::limb(side, limb), j, evidence);
            }
        }
        if let (Some(above), Some(top)) = (above, chain[0]) {
            // Of several shoulder words above the arm (MakeHuman's `clavicle.L` above its
            // `shoulder01.L` helper), the one nearest the trunk is the clavicle.
            let shoulder = self
                .candidates(side, above)
                .into_iter()
                .filter(|&s| self.topo.is_ancestor(s, top))
                .min_by_key(|&s| self.topo.depth[s]);
            if let Some(s) = shoulder {
                self.set(HumanBone::limb(side, above), s, false);
            }
        }
    }

    /// The legs and arms from the skeleton's mirror symmetry, for rigs whose names say nothing.
    fn shape_limbs(&mut self) {
        let tol = 0.05 * self.size;
        // Symmetric pairs of chains that start at the same branching joint, in the order of
        // the joints and of their children.
        let mut pairs: Vec<(usize, Vec<usize>, Vec<usize>)> = Vec::new();
        for j in 0..self.tree.len() {
            let kids = &self.topo.children[j];
            if kids.len() < 2 {
                continue;
            }
            // Only chains of one joint count can mirror each other, and a leaf is no limb: the
            // children by chain length, so a fan of leaves or of unequal chains costs no pairs.
            let mut by_len: Vec<(usize, usize)> = kids
                .iter()
                .enumerate()
                .map(|(k, &c)| (self.chain_len[c], k))
                .filter(|&(len, _)| len >= 2)
                .collect();
            by_len.sort_unstable();
            let mut found: Vec<(usize, usize, usize)> = Vec::new();
            let mut chains: Vec<Vec<usize>> = Vec::new();
            for group in by_len.chunk_by(|x, y| x.0 == y.0) {
                if group.len() < 2 || group.len() > MAX_EQUAL_CHAINS {
                    continue;
                }
                let first = chains.len();
                chains.extend(group.iter().map(|&(_, k)| self.chain_from(kids[k])));
                for a in 0..group.len() {
                    for b in a + 1..group.len() {
                        let (ca, cb) = (&chains[first + a], &chains[first + b]);
                        if self.mirrored(ca, cb, tol) {
                            found.push((group[a].1, first + a, first + b));
                        }
                    }
                }
            }
            // Back in the children's order (b follows a within a group).
            found.sort_unstable_by_key(|&(ka, _, b)| (ka, b));
            pairs.extend(
                found
                    .into_iter()
                    .map(|(_, a, b)| (j, chains[a].clone(), chains[b].clone())),
            );
        }
        let p = &self.tree.rest_positions;
        // Legs: the pair whose chains drop furthest below their branching joint.
        let drop =
            |(j, ca, _): &(usize, Vec<usize>, Vec<usize>)| p[*j].y - p[*ca.last().unwrap()].y;
        let Some(legs) = pairs
            .iter()
            .filter(|pr| drop(pr) > 0.25 * self.size)
            .max_by(|x, y| drop(x).total_cmp(&drop(y)))
            .cloned()
        else {
            return;
        };
        let hips = legs.0;
        let mut in_legs = vec![false; self.tree.len()];
        for &l in legs.1.iter().chain(&legs.2) {
            in_legs[l] = true;
        }
        // Arms: a pair branching below the hips (not inside a leg) that spreads sideways most.
        let spread = |(_, ca, cb): &(usize, Vec<usize>, Vec<usize>)| {
            (p[*ca.last().unwrap()] - p[*cb.last().unwrap()]).length()
        };
        let arms = pairs
            .iter()
            .filter(|(j, ca, _)| {
                self.topo.is_ancestor(hips, *j)
                    && !in_legs[*j]
                    && p[*ca.last().unwrap()].y > p[*legs.1.last().unwrap()].y + 0.25 * self.size
            })
            .max_by(|x, y| spread(x).total_cmp(&spread(y)))
            .cloned();
        let left = self.left_direction(&legs.1, &legs.2);
        let sided = |ca: &Vec<usize>, cb: &Vec<usize>| {
            let side_a = (p[ca[ca.len() - 1]] - p[cb[cb.len() - 1]]).dot(left) > 0.0;
            if side_a {
                [(Side::Left, ca.clone()), (Side::Right, cb.clone())]
            } else {
                [(Side::Left, cb.clone()), (Side::Right, ca.clone())]
            }
        };
        for (side, chain) in sided(&legs.1, &legs.2) {
            let parts = [Limb::UpperLeg, Limb::LowerLeg, Limb::Foot, Limb::Toes];
            self.assign_by_length(side, &chain, &parts, None);
        }
        if let Some(arms) = arms {
            for (side, chain) in sided(&arms.1, &arms.2) {
                let parts = [Limb::UpperArm, Limb::LowerArm, Limb::Hand];
                self.assign_by_length(side, &chain, &parts, Some(Limb::Shoulder));
            }
        }
    }

    /// The main chain from `start` down to a leaf.
    fn chain_from(&self, start: usize) -> Vec<usize> {
        let mut chain = Vec::with_capacity(self.chain_len[start]);
        chain.push(start);
        let mut n = start;
        while let Some(c) = self.main_child[n] {
            chain.push(c);
            n = c;
        }
        chain
    }

    /// Whether two chains are mirror images of each other across the plane that bisects them.
    fn mirrored(&self, a: &[usize], b: &[usize], tol: f32) -> bool {
        if a.len() != b.len() {
            return false;
        }
        let p = &self.tree.rest_positions;
        // The mirror plane's normal: the direction between the first joints that differ.
        let Some(normal) = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| p[x] - p[y])
            .find(|d| d.length() > tol)
            .map(Vec3::normalize)
        else {
            return false;
        };
        let k = a
            .iter()
            .zip(b)
            .position(|(&x, &y)| (p[x] - p[y]).length() > tol)
            .unwrap_or(0);
        let mid = (p[a[k]] + p[b[k]]) * 0.5;
        a.iter().zip(b).all(|(&x, &y)| {
            let q = p[y] - 2.0 * (p[y] - mid).dot(normal) * normal;
            (q - p[x]).length() <= tol
        })
    }

    /// The character's left: up × forward, with forward from the feet (foot → toes) when the
    /// legs have them, else glTF's +Z.
    fn left_direction(&self, leg_a: &[usize], leg_b: &[usize]) -> Vec3 {
        let p = &self.tree.rest_positions;
        let up = Vec3::Y;
        let foot_forward = |leg: &[usize]| -> Option<Vec3> {
            let n = leg.len();
            (n >= 2).then(|| {
                let d = p[leg[n - 1]] - p[leg[n - 2]];
                Vec3::new(d.x, 0.0, d.z)
            })
        };
        let forward = match (foot_forward(leg_a), foot_forward(leg_b)) {
            (Some(a), Some(b)) if (a + b).length() > 0.02 * self.size => (a + b).normalize(),
            _ => Vec3::Z,
        };
        up.cross(forward).normalize_or(Vec3::X)
    }

    /// Assigns the parts of a limb chain: the two longest consecutive segments are the upper and
    /// lower limb; what follows is the end part(s); a joint before them is the `above` part.
    fn assign_by_length(
        &mut self,
        side: Side,
        chain: &[usize],
        parts: &[Limb],
        above: Option<Limb>,
    ) {
        let p = &self.tree.rest_positions;
        let seg = |k: usize| (p[chain[k + 1]] - p[chain[k]]).length();
        if chain.len() < 3 {
            return;
        }
        let k = (0..chain.len() - 2)
            .max_by(|&x, &y| (seg(x) + seg(x + 1)).total_cmp(&(seg(y) + seg(y + 1))))
            .unwrap_or(0);
        for (m, &limb) in parts.iter().enumerate() {
            if let Some(&j) = chain.get(k + m) {
                self.set(HumanBone::limb(side, limb), j, true);
            }
        }
        if let (Some(above), true) = (above, k >= 1) {
            self.set(HumanBone::limb(side, above), chain[k - 1], true);
        }
    }

    fn named_as(&self, j: usize, part: Part) -> bool {
        matches!(self.classes[j], Some(NameClass { part: p, .. }) if p == part)
    }

    /// Hips, spine, chest, upper chest, neck and head from the limbs' places in the hierarchy.
    fn trunk(&mut self) {
        use HumanBone as B;
        let get = |f: &Found, b: HumanBone| f.bones.get(&b).copied();
        let legs = (
            get(&self.found, B::LeftUpperLeg),
            get(&self.found, B::RightUpperLeg),
        );
        let arm_roots = (
            get(&self.found, B::LeftShoulder).or(get(&self.found, B::LeftUpperArm)),
            get(&self.found, B::RightShoulder).or(get(&self.found, B::RightUpperArm)),
        );
        let arms_branch = match arm_roots {
            (Some(l), Some(r)) => self.common_ancestor(l, r),
            (Some(x), None) | (None, Some(x)) => self.tree.parents[x],
            (None, None) => None,
        };
        let (hips, evidence) = match legs {
            (Some(l), Some(r)) => match self.common_ancestor(l, r) {
                Some(legs_root) => self.hips_above(legs_root, arms_branch),
                None => return,
            },
            (Some(x), None) | (None, Some(x)) => match self.tree.parents[x] {
                Some(p) => (p, Evidence::Guessed),
                None => return,
            },
            (None, None) => match (0..self.tree.len())
                .filter(|&j| self.named_as(j, Part::Hips))
                .min_by_key(|&j| self.topo.depth[j])
            {
                Some(h) => (h, Evidence::Name),
                None => return,
            },
        };
        let evidence = match evidence {
            Evidence::Name if self.found.by_shape => Evidence::Shape,
            e => e,
        };
        self.set_as(B::Hips, hips, evidence);
        let branch = arms_branch.filter(|&b| self.topo.is_ancestor(hips, b));
        let Some(mut branch) = branch else {
            // No arms: the spine is the main chain above the hips, the head its named top.
            self.spine_without_arms(hips);
            return;
        };
        // Biped rigs hang the clavicles from the neck.
        let mut neck = None;
        if self.named_as(branch, Part::Neck) {
            neck = Some(branch);
            branch = self.tree.parents[branch].unwrap_or(branch);
        }
        let path = self.path_down(hips, branch);
        let path = self.without_hips_helpers(hips, &path);
        self.assign_spine(path);
        // The head chain: from the branch (or the neck) the child that leads to no arm.
        let arm_joints: Vec<usize> = [arm_roots.0, arm_roots.1].into_iter().flatten().collect();
        let top = neck.unwrap_or(branch);
        let head_chain = self.head_chain(top, &arm_joints);
        let named_head = head_chain
            .iter()
            .copied()
            .find(|&j| self.named_as(j, Part::Head));
        let head = named_head.or_else(|| head_chain.last().copied());
        let Some(head) = head else { return };
        if head == top {
            return;
        }
        self.set(B::Head, head, named_head.is_none());
        if neck.is_none() {
            let between: Vec<usize> = head_chain
                .iter()
                .copied()
                .take_while(|&j| j != head)
                .collect();
            neck = between
                .iter()
                .copied()
                .find(|&j| self.named_as(j, Part::Neck))
                .or_else(|| between.first().copied());
        }
        if let Some(n) = neck {
            self.set(B::Neck, n, !self.named_as(n, Part::Neck));
        }
    }

    /// The hips, given the joint the legs meet at (`legs_root`) and the one the arms meet at:
    /// the joint where the legs' chains and the spine's chain meet. Legs that hang under a
    /// sibling of the spine's root (assimp's `LowerPelvis`, Daz's and Character Creator's
    /// `pelvis` beside `hip`) make the hips their common parent. When that joint is a spine
    /// bone (a 3ds Max Biped with its thighs under `Bip01 Spine`), a joint above it named
    /// pelvis or hips wins.
    fn hips_above(&self, legs_root: usize, arms_branch: Option<usize>) -> (usize, Evidence) {
        let meet = arms_branch
            .and_then(|a| self.common_ancestor(legs_root, a))
            .unwrap_or(legs_root);
        if self.named_as(meet, Part::Hips) {
            return (meet, Evidence::Name);
        }
        let mut up = self.tree.parents[meet];
        let mut named = None;
        // The nearest ancestor named hips (bounded by the depth, so a malformed tree ends).
        for _ in 0..self.topo.depth[meet] {
            let Some(a) = up else { break };
            if self.named_as(a, Part::Hips) {
                named = Some(a);
                break;
            }
            up = self.tree.parents[a];
        }
        match named {
            Some(a) => (a, Evidence::Name),
            None => (meet, Evidence::Shape),
        }
    }

    /// `path` (the joints from the hips up to the arms' branch) without its first joints that
    /// sit where the hips are and have no spine name: parts of a split pelvis (assimp's
    /// `Pelvis_T`), not spine bones. At least one joint is kept.
    fn without_hips_helpers<'p>(&self, hips: usize, path: &'p [usize]) -> &'p [usize] {
        let p = &self.tree.rest_positions;
        let tol = 0.01 * self.size;
        let spine_named = |j: usize| {
            matches!(
                self.classes[j],
                Some(NameClass {
                    part: Part::Spine(_),
                    ..
                })
            )
        };
        let skip = path
            .iter()
            .take_while(|&&j| !spine_named(j) && (p[j] - p[hips]).length() <= tol)
            .count();
        &path[skip.min(path.len().saturating_sub(1))..]
    }

    fn common_ancestor(&self, a: usize, b: usize) -> Option<usize> {
        let mut x = a;
        loop {
            if self.topo.is_ancestor_or_self(x, b) {
                return Some(x);
            }
            x = self.tree.parents[x]?;
        }
    }

    /// Spine, chest and upper chest from the joints between the hips and the arms' branch: the
    /// first is the spine; the last (the arms' parent), or the one named upper chest, is the
    /// upper chest; the one named chest below it, or the middle one, is the chest.
    fn assign_spine(&mut self, path: &[usize]) {
        use HumanBone as B;
        let named = |cx: &Self, j: usize| {
            matches!(
                cx.classes[j],
                Some(NameClass {
                    part: Part::Spine(_),
                    ..
                })
            )
        };
        let hint = |cx: &Self, j: usize| match cx.classes[j] {
            Some(NameClass {
                part: Part::Spine(h),
                ..
            }) => Some(h),
            _ => None,
        };
        let picks: Vec<(HumanBone, usize)> = match path.len() {
            0 => Vec::new(),
            1 => vec![(B::Spine, path[0])],
            2 => {
                // Two bones: spine + chest, unless the names say spine + upper chest.
                let second = if hint(self, path[1]) == Some(SpineHint::UpperChest) {
                    B::UpperChest
                } else {
                    B::Chest
                };
                vec![(B::Spine, path[0]), (second, path[1])]
            }
            n => {
                let named_at = |h: SpineHint, range: std::ops::Range<usize>| {
                    range.into_iter().find(|&k| hint(self, path[k]) == Some(h))
                };
                let upper = named_at(SpineHint::UpperChest, 2..n).unwrap_or(n - 1);
                let chest = named_at(SpineHint::Chest, 1..upper).unwrap_or(upper / 2);
                vec![
                    (B::Spine, path[0]),
                    (B::Chest, path[chest]),
                    (B::UpperChest, path[upper]),
                ]
            }
        };
        for (bone, j) in picks {
            let guessed = !named(self, j);
            self.set(bone, j, guessed);
        }
    }

    /// The chain from `top` towards the head: the child that contains none of the arms, then
    /// its main chain, without trailing end bones (`HeadTop_End`).
    fn head_chain(&self, top: usize, arms: &[usize]) -> Vec<usize> {
        let p = &self.tree.rest_positions;
        let child = self.topo.children[top]
            .iter()
            .copied()
            .filter(|&c| !arms.iter().any(|&a| self.topo.is_ancestor_or_self(c, a)))
            // The neck goes up: prefer the child whose chain ends highest.
            .max_by(|&a, &b| p[self.chain_end[a]].y.total_cmp(&p[self.chain_end[b]].y));
        let Some(child) = child else {
            return Vec::new();
        };
        let mut chain = self.chain_from(child);
        // The head carries the face: the chain ends at the joint whose children are named eyes
        // or jaw (Rigify's head is `DEF-spine.006`, its main chain runs on into an eye).
        if let Some(k) = chain.iter().position(|&j| {
            self.topo.children[j]
                .iter()
                .any(|&c| self.named_as(c, Part::Jaw) || self.named_as(c, Part::Limb(Limb::Eye)))
        }) {
            chain.truncate(k + 1);
        }
        while chain.len() > 1 {
            let last = *chain.last().unwrap();
            let name = &self.tree.names[last];
            if classify(name).is_none() && is_end_name(name) {
                chain.pop();
            } else {
                break;
            }
        }
        // Without names, a leaf much further from its parent than the parent from its own is
        // the top of the skull (an end marker), not the head joint.
        if self.found.by_shape && chain.len() >= 3 {
            let n = chain.len();
            let seg = |a: usize, b: usize| (p[chain[b]] - p[chain[a]]).length();
            if seg(n - 2, n - 1) >= 1.5 * seg(n - 3, n - 2) {
                chain.pop();
            }
        }
        chain
    }

    /// Rigs without arms: spine from the hips' main chain, head by name.
    fn spine_without_arms(&mut self, hips: usize) {
        use HumanBone as B;
        let legs: Vec<usize> = [B::LeftUpperLeg, B::RightUpperLeg]
            .iter()
            .filter_map(|b| self.found.bones.get(b).copied())
            .collect();
        let chain = self.head_chain(hips, &legs);
        if let Some(&first) = chain.first() {
            self.set(
                B::Spine,
                first,
                !self.named_as(first, Part::Spine(SpineHint::Spine)),
            );
        }
        if let Some(head) = chain
            .iter()
            .copied()
            .find(|&j| self.named_as(j, Part::Head))
        {
            self.set(B::Head, head, false);
        }
    }

    /// Finger chains below each hand, by name: each finger's joints in depth order become its
    /// three VRM segments.
    fn fingers(&mut self, side: Side) {
        let Some(&hand) = self.found.bones.get(&HumanBone::limb(side, Limb::Hand)) else {
            return;
        };
        for finger in Finger::ALL {
            let mut joints: Vec<usize> = (0..self.tree.len())
                .filter(|&j| {
                    self.topo.is_ancestor(hand, j)
                        && self.classes[j]
                            == Some(NameClass {
                                side: Some(side),
                                part: Part::Finger(finger),
                            })
                })
                .collect();
            joints.sort_by_key(|&j| (self.topo.depth[j], j));
            // Keep one chain: each next joint must lie below the previous.
            let mut chain: Vec<usize> = Vec::new();
            for j in joints {
                if chain.last().is_none_or(|&l| self.topo.is_ancestor(l, j)) {
                    chain.push(j);
                }
            }
            for (segment, &j) in chain.iter().enumerate() {
                if let Some(bone) = HumanBone::finger(side, finger, segment) {
                    self.set(bone, j, false);
                }
            }
        }
    }

    /// Toes come with the legs; eyes and jaw are named below the head.
    fn head_parts(&mut self) {
        let Some(&head) = self.found.bones.get(&HumanBone::Head) else {
            return;
        };
        for side in [Side::Left, Side::Right] {
            if let Some(eye) = self
                .candidates(side, Limb::Eye)
                .into_iter()
                .find(|&e| self.topo.is_ancestor(head, e))
            {
                self.set(HumanBone::limb(side, Limb::Eye), eye, false);
            }
        }
        if let Some(jaw) = (0..self.tree.len())
            .filter(|&j| self.topo.is_ancestor(head, j) && self.named_as(j, Part::Jaw))
            .min_by_key(|&j| self.topo.depth[j])
        {
            self.set(HumanBone::Jaw, jaw, false);
        }
    }
}

/// Leaf bones exporters add at chain ends (`HeadTop_End`, `Head_end`, `Bip01 HeadNub`).
fn is_end_name(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    lower.ends_with("end") || lower.ends_with("nub") || lower.contains("top")
}
