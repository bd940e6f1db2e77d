//! The immutable node hierarchy of a rig, flattened parent-before-child.
//!
//! glTF lists nodes in any order and `skin.joints` often lists children first, so the hierarchy
//! is sorted once, at build time, into a depth-first order in which every parent precedes its
//! children (as ozz-animation's `Skeleton::build` does). Forward kinematics is then one forward
//! loop, and each node's subtree is a contiguous range. Every node takes part, not only joints:
//! the specification makes non-joint nodes between and above joints part of the joints' globals.

use crate::model::transform::Trs;

/// Marks a node without a parent in [`Skeleton::parents`].
pub const NO_PARENT: u32 = u32::MAX;

/// One node as the importer hands it over, before sorting.
#[derive(Debug, Clone)]
pub struct RawNode {
    /// The node's name; empty when the file gives none.
    pub name: String,
    /// Indices (in the raw list) of the node's children.
    pub children: Vec<usize>,
    /// The node's local transform in the file (its rest transform).
    pub rest: Trs,
}

/// Why a raw hierarchy cannot become a skeleton. [`BuildError::json_path`] and
/// [`BuildError::problem`] give the two parts of the message apart, so a loader can place the
/// error in its own file without parsing the text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {}", self.json_path(), self.problem())]
pub enum BuildError {
    /// A child index is not a node.
    MissingChild {
        /// The parent's raw index.
        parent: usize,
        /// The missing child's raw index.
        child: usize,
    },
    /// A node is listed as the child of two parents (or twice by one).
    TwoParents {
        /// The child's raw index.
        child: usize,
        /// One parent.
        first: usize,
        /// The other parent.
        second: usize,
    },
    /// The hierarchy has a cycle.
    Cycle {
        /// A node on the cycle.
        node: usize,
    },
}

impl BuildError {
    /// Where the problem is, as a glTF JSON path (raw indices are the file's node indices).
    pub fn json_path(&self) -> String {
        match self {
            BuildError::MissingChild { parent, .. } => format!("nodes[{parent}].children"),
            BuildError::TwoParents { child, .. } => format!("nodes[{child}]"),
            BuildError::Cycle { node } => format!("nodes[{node}]"),
        }
    }

    /// What is wrong, in plain words.
    pub fn problem(&self) -> String {
        match self {
            BuildError::MissingChild { child, .. } => format!("node {child} does not exist"),
            BuildError::TwoParents { first, second, .. } => {
                format!("the node has two parents ({first} and {second}); glTF nodes form a forest")
            }
            BuildError::Cycle { .. } => {
                "the node is its own ancestor (the hierarchy has a cycle)".to_string()
            }
        }
    }
}

/// The rig's nodes in parent-before-child order, as structure of arrays for fast loops.
#[derive(Debug, Clone)]
pub struct Skeleton {
    parents: Vec<u32>,
    subtree_end: Vec<u32>,
    depths: Vec<u32>,
    rest: Vec<Trs>,
    names: Vec<String>,
    source: Vec<u32>,
    by_source: Vec<u32>,
    fk_schedule: FkSchedule,
}

/// An order in which forward kinematics can compute several independent nodes at once: part of
/// the immutable model (Pinocchio's Model/Data split), built once with the skeleton.
///
/// The roots come first; then groups of up to [`FK_GROUP`] nodes, none of which is another's
/// parent, each group's parents lying in earlier groups or among the roots. A group of fewer
/// nodes repeats its last node (and parent) to fill the lanes: computing a node twice writes the
/// same matrix twice. Every non-root node is in exactly one group, and every index is a node of
/// the skeleton it was built with (the fields are private to this module, so forward kinematics
/// can rely on that without checking each index).
#[derive(Debug, Clone, Default)]
pub(crate) struct FkSchedule {
    roots: Vec<u32>,
    groups: Vec<FkGroup>,
}

/// How many nodes an [`FkGroup`] holds: two 4-lane columns fill one 256-bit (AVX) register.
pub(crate) const FK_GROUP: usize = 2;

/// Up to [`FK_GROUP`] nodes computed together, and their parents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FkGroup {
    /// The nodes; a group of `len` nodes repeats `nodes[len - 1]` in the lanes after it.
    pub(crate) nodes: [u32; FK_GROUP],
    /// `parents[k]` is the parent of `nodes[k]`.
    pub(crate) parents: [u32; FK_GROUP],
    /// How many distinct nodes the group holds (1 to [`FK_GROUP`]).
    pub(crate) len: u32,
    /// The byte offsets of `nodes`, of `parents` in an array of world matrices, and of `nodes`
    /// in an array of local transforms: made once here, so forward kinematics reads them
    /// instead of scaling indices in every pass.
    pub(crate) at: FkOffsets,
}

/// Byte offsets of an [`FkGroup`]'s nodes and parents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FkOffsets {
    /// `nodes[k] · size_of::<Affine3A>()`.
    pub(crate) world: [usize; FK_GROUP],
    /// `parents[k] · size_of::<Affine3A>()`.
    pub(crate) parent_world: [usize; FK_GROUP],
    /// `nodes[k] · size_of::<Trs>()`.
    pub(crate) local: [usize; FK_GROUP],
}

impl FkSchedule {
    /// The nodes without a parent, in skeleton order.
    pub(crate) fn roots(&self) -> &[u32] {
        &self.roots
    }

    /// The groups, in the order they must be computed.
    pub(crate) fn groups(&self) -> &[FkGroup] {
        &self.groups
    }

    /// Groups the non-root nodes greedily: a queue of the nodes whose parent is computed, in the
    /// order they became ready, cut into groups of [`FK_GROUP`] (fewer when the queue runs
    /// short: along a chain only one node is ready at a time).
    fn build(parents: &[u32]) -> FkSchedule {
        let n = parents.len();
        // Children lists, in skeleton order (CSR).
        let mut first = vec![0u32; n + 1];
        for &p in parents {
            if p != NO_PARENT {
                first[p as usize + 1] += 1;
            }
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let mut fill = first.clone();
        let mut children = vec![0u32; first[n] as usize];
        for (i, &p) in parents.iter().enumerate() {
            if p != NO_PARENT {
                children[fill[p as usize] as usize] = i as u32;
                fill[p as usize] += 1;
            }
        }
        let kids = |i: u32| &children[first[i as usize] as usize..first[i as usize + 1] as usize];
        let roots: Vec<u32> = (0..n as u32)
            .filter(|&i| parents[i as usize] == NO_PARENT)
            .collect();
        let mut ready: std::collections::VecDeque<u32> = std::collections::VecDeque::new();
        for &r in &roots {
            ready.extend(kids(r));
        }
        let mut groups = Vec::new();
        while !ready.is_empty() {
            let len = ready.len().min(FK_GROUP);
            let taken: Vec<u32> = ready.drain(..len).collect();
            let mut group = FkGroup {
                nodes: [taken[len - 1]; FK_GROUP],
                parents: [parents[taken[len - 1] as usize]; FK_GROUP],
                len: len as u32,
                at: FkOffsets {
                    world: [0; FK_GROUP],
                    parent_world: [0; FK_GROUP],
                    local: [0; FK_GROUP],
                },
            };
            for (k, &i) in taken.iter().enumerate() {
                group.nodes[k] = i;
                group.parents[k] = parents[i as usize];
                ready.extend(kids(i));
            }
            let (world, local) = (
                std::mem::size_of::<glam::Affine3A>(),
                std::mem::size_of::<Trs>(),
            );
            for k in 0..FK_GROUP {
                group.at.world[k] = world * group.nodes[k] as usize;
                group.at.parent_world[k] = world * group.parents[k] as usize;
                group.at.local[k] = local * group.nodes[k] as usize;
            }
            groups.push(group);
        }
        FkSchedule { roots, groups }
    }
}

impl Skeleton {
    /// The nodes as [`Skeleton::build`] takes them, in the file's (source) order: what tests
    /// edit to make a changed copy of a skeleton.
    #[cfg(test)]
    pub(crate) fn raw_nodes(&self) -> Vec<RawNode> {
        let mut raw: Vec<RawNode> = (0..self.len())
            .map(|src| {
                let i = self.from_source(src);
                RawNode {
                    name: self.name(i).to_string(),
                    children: Vec::new(),
                    rest: self.rest()[i],
                }
            })
            .collect();
        for i in 0..self.len() {
            if let Some(p) = self.parent(i) {
                raw[self.source_index(p)]
                    .children
                    .push(self.source_index(i));
            }
        }
        raw
    }

    /// Sorts `raw` depth-first (roots in index order, children in listed order) and checks it is
    /// a forest.
    pub fn build(raw: &[RawNode]) -> Result<Skeleton, BuildError> {
        let n = raw.len();
        let mut parent_of = vec![usize::MAX; n];
        for (p, node) in raw.iter().enumerate() {
            for &c in &node.children {
                if c >= n {
                    return Err(BuildError::MissingChild {
                        parent: p,
                        child: c,
                    });
                }
                if parent_of[c] != usize::MAX {
                    return Err(BuildError::TwoParents {
                        child: c,
                        first: parent_of[c],
                        second: p,
                    });
                }
                parent_of[c] = p;
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut by_source = vec![NO_PARENT; n];
        let mut stack = Vec::new();
        for root in (0..n).filter(|&i| parent_of[i] == usize::MAX) {
            stack.push(root);
            while let Some(i) = stack.pop() {
                by_source[i] = order.len() as u32;
                order.push(i);
                stack.extend(raw[i].children.iter().rev());
            }
        }
        if order.len() < n {
            // Every node left out lies on a cycle (or below one): no root reaches it.
            let node = (0..n).find(|&i| by_source[i] == NO_PARENT).unwrap_or(0);
            return Err(BuildError::Cycle { node });
        }
        let parents: Vec<u32> = order
            .iter()
            .map(|&i| match parent_of[i] {
                usize::MAX => NO_PARENT,
                p => by_source[p],
            })
            .collect();
        let mut depths = vec![0u32; n];
        for i in 0..n {
            if parents[i] != NO_PARENT {
                depths[i] = depths[parents[i] as usize] + 1;
            }
        }
        // In depth-first order a subtree is contiguous; it ends where depth falls back.
        let mut subtree_end = vec![n as u32; n];
        let mut open: Vec<usize> = Vec::new();
        for i in 0..n {
            while let Some(&top) = open.last() {
                if depths[top] >= depths[i] {
                    subtree_end[top] = i as u32;
                    open.pop();
                } else {
                    break;
                }
            }
            open.push(i);
        }
        Ok(Skeleton {
            fk_schedule: FkSchedule::build(&parents),
            subtree_end,
            depths,
            rest: order.iter().map(|&i| raw[i].rest).collect(),
            names: order.iter().map(|&i| raw[i].name.clone()).collect(),
            source: order.iter().map(|&i| i as u32).collect(),
            by_source,
            parents,
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.parents.len()
    }

    /// Whether the skeleton has no nodes.
    pub fn is_empty(&self) -> bool {
        self.parents.is_empty()
    }

    /// Parent of each node ([`NO_PARENT`] for roots); always smaller than the node's index.
    pub fn parents(&self) -> &[u32] {
        &self.parents
    }

    /// The parent of node `i`, if any.
    pub fn parent(&self, i: usize) -> Option<usize> {
        match self.parents[i] {
            NO_PARENT => None,
            p => Some(p as usize),
        }
    }

    /// The order in which forward kinematics computes several nodes at once.
    pub(crate) fn fk_schedule(&self) -> &FkSchedule {
        &self.fk_schedule
    }

    /// Node `i` and its descendants are the index range `i..subtree_end(i)`.
    pub fn subtree_end(&self, i: usize) -> usize {
        self.subtree_end[i] as usize
    }

    /// Depth of node `i` (roots are 0).
    pub fn depth(&self, i: usize) -> usize {
        self.depths[i] as usize
    }

    /// Rest (file) local transform of every node.
    pub fn rest(&self) -> &[Trs] {
        &self.rest
    }

    /// Name of node `i` (empty when the file gives none).
    pub fn name(&self, i: usize) -> &str {
        &self.names[i]
    }

    /// The index the node had in the source (the glTF `nodes` array).
    pub fn source_index(&self, i: usize) -> usize {
        self.source[i] as usize
    }

    /// The skeleton index of source node `source`.
    pub fn from_source(&self, source: usize) -> usize {
        self.by_source[source] as usize
    }

    /// Whether `ancestor` is `node` or one of its ancestors.
    pub fn is_ancestor_or_self(&self, ancestor: usize, node: usize) -> bool {
        ancestor <= node && node < self.subtree_end(ancestor)
    }

    /// The lowest common ancestor of `nodes`, or `None` if they lie in different trees.
    pub fn common_ancestor(&self, nodes: &[usize]) -> Option<usize> {
        let (&first, rest) = nodes.split_first()?;
        let mut lca = first;
        for &n in rest {
            while !self.is_ancestor_or_self(lca, n) {
                lca = self.parent(lca)?;
            }
        }
        Some(lca)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(children: &[&[usize]]) -> Vec<RawNode> {
        children
            .iter()
            .enumerate()
            .map(|(i, c)| RawNode {
                name: format!("n{i}"),
                children: c.to_vec(),
                rest: Trs::IDENTITY,
            })
            .collect()
    }

    #[test]
    fn children_listed_before_parents_are_sorted_parent_first() {
        // 0 is a leaf under 2, 1 under 0, 2 is the root: file order is child-first.
        let s = Skeleton::build(&raw(&[&[1], &[], &[0, 3], &[]])).unwrap();
        let order: Vec<usize> = (0..4).map(|i| s.source_index(i)).collect();
        assert_eq!(order, vec![2, 0, 1, 3]);
        for i in 0..4 {
            if let Some(p) = s.parent(i) {
                assert!(p < i, "node {i} has parent {p} after it");
            }
        }
        assert_eq!(s.subtree_end(0), 4);
        assert_eq!(s.subtree_end(1), 3);
        assert_eq!(s.depth(2), 2);
        let (n1, n3) = (s.from_source(1), s.from_source(3));
        assert_eq!(s.common_ancestor(&[n1, n3]), Some(0));
        assert_eq!(
            s.common_ancestor(&[n1, s.from_source(0)]),
            Some(s.from_source(0))
        );
    }

    #[test]
    fn the_fk_schedule_computes_every_node_once_after_its_parent() {
        // Two trees: a chain 0-1-2 with a fan of five under 2, and a lone root.
        let s = Skeleton::build(&raw(&[
            &[1],
            &[2],
            &[3, 4, 5, 6, 7],
            &[],
            &[],
            &[],
            &[],
            &[],
            &[],
        ]))
        .unwrap();
        let schedule = s.fk_schedule();
        let mut done = vec![false; s.len()];
        for &r in schedule.roots() {
            assert_eq!(s.parent(r as usize), None);
            done[r as usize] = true;
        }
        for g in schedule.groups() {
            let len = g.len as usize;
            assert!((1..=FK_GROUP).contains(&len), "{g:?}");
            for k in 0..FK_GROUP {
                let i = g.nodes[k] as usize;
                assert_eq!(g.parents[k], s.parents()[i]);
                assert!(done[g.parents[k] as usize], "{g:?}: parent not computed");
                if k >= len {
                    assert_eq!(g.nodes[k], g.nodes[len - 1]);
                }
                assert_eq!(g.at.world[k], 64 * i);
                assert_eq!(g.at.parent_world[k], 64 * g.parents[k] as usize);
                assert_eq!(g.at.local[k], std::mem::size_of::<Trs>() * i);
            }
            for &i in &g.nodes[..len] {
                assert!(!done[i as usize], "{g:?}: node {i} computed twice");
            }
            for &i in &g.nodes[..len] {
                done[i as usize] = true;
            }
        }
        assert!(done.iter().all(|&d| d));
        let lens: Vec<u32> = schedule.groups().iter().map(|g| g.len).collect();
        assert_eq!(lens, vec![1, 1, 2, 2, 1]);
    }

    #[test]
    fn build_errors_give_their_json_path_and_problem_apart() {
        let e = BuildError::MissingChild {
            parent: 3,
            child: 9,
        };
        assert_eq!(e.json_path(), "nodes[3].children");
        assert_eq!(e.problem(), "node 9 does not exist");
        assert_eq!(e.to_string(), "nodes[3].children: node 9 does not exist");
        let e = BuildError::Cycle { node: 2 };
        assert_eq!(
            e.to_string(),
            "nodes[2]: the node is its own ancestor (the hierarchy has a cycle)"
        );
    }

    #[test]
    fn forests_cycles_and_double_parents_are_told_apart() {
        let s = Skeleton::build(&raw(&[&[], &[]])).unwrap();
        assert_eq!(s.common_ancestor(&[0, 1]), None);
        assert_eq!(
            Skeleton::build(&raw(&[&[1], &[0]])).unwrap_err(),
            BuildError::Cycle { node: 0 }
        );
        let e = Skeleton::build(&raw(&[&[2], &[2], &[]])).unwrap_err();
        assert!(
            matches!(e, BuildError::TwoParents { child: 2, .. }),
            "{e:?}"
        );
        let e = Skeleton::build(&raw(&[&[5]])).unwrap_err();
        assert!(
            matches!(e, BuildError::MissingChild { child: 5, .. }),
            "{e:?}"
        );
    }
}
