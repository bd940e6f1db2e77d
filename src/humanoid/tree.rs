//! The joint tree a humanoid map is detected on: names, parents and rest positions, independent
//! of where they came from (a glTF skin, a BVH hierarchy).

use glam::Vec3;

use crate::model::fk::forward_kinematics;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;
use crate::model::skeleton::Skeleton;

/// Joints with their hierarchy and rest positions; `parents[i] < i` is not required.
#[derive(Debug, Clone)]
pub struct JointTree {
    /// The caller's id of each joint (a skeleton node index for a rig).
    pub ids: Vec<usize>,
    /// Joint names.
    pub names: Vec<String>,
    /// Index (into this tree) of each joint's nearest joint ancestor.
    pub parents: Vec<Option<usize>>,
    /// Rest world position of each joint, in the scene's frame.
    pub rest_positions: Vec<Vec3>,
}

/// Derived structure: children, depth-first entry/exit times (O(1) ancestor tests), depths.
#[derive(Debug)]
pub(crate) struct Topology {
    pub children: Vec<Vec<usize>>,
    pub depth: Vec<usize>,
    enter: Vec<usize>,
    exit: Vec<usize>,
    pub subtree_size: Vec<usize>,
    /// The joints reached from a root, children before parents.
    pub post_order: Vec<usize>,
}

impl JointTree {
    /// The joints of `rig`'s skin `skin` (parents are the nearest ancestors that are joints of
    /// the same skin), with rest positions from forward kinematics of the rest pose.
    pub fn from_skin(rig: &Rig, skin: usize) -> JointTree {
        JointTree::from_nodes(&rig.skeleton, &rig.skins[skin].joints)
    }

    /// The nodes `joints` of `skeleton` as a tree: each joint's parent is its nearest ancestor
    /// among `joints`; ids are the skeleton indices.
    pub fn from_nodes(skeleton: &Skeleton, joints: &[usize]) -> JointTree {
        let mut tree_index = vec![usize::MAX; skeleton.len()];
        for (k, &node) in joints.iter().enumerate() {
            tree_index[node] = k;
        }
        let mut world = WorldTransforms::new(skeleton);
        forward_kinematics(skeleton, &Pose::rest(skeleton), &mut world);
        // Nearest joint ancestor of every node, in one parent-before-child pass.
        let mut nearest = vec![usize::MAX; skeleton.len()];
        for i in 0..skeleton.len() {
            if let Some(p) = skeleton.parent(i) {
                nearest[i] = if tree_index[p] != usize::MAX {
                    tree_index[p]
                } else {
                    nearest[p]
                };
            }
        }
        JointTree {
            ids: joints.to_vec(),
            names: joints
                .iter()
                .map(|&n| skeleton.name(n).to_string())
                .collect(),
            parents: joints
                .iter()
                .map(|&n| Some(nearest[n]).filter(|&p| p != usize::MAX))
                .collect(),
            rest_positions: joints
                .iter()
                .map(|&n| Vec3::from(world.matrices[n].translation))
                .collect(),
        }
    }

    /// The joints of a BVH hierarchy (ids are BVH joint indices; End Sites are left out), with
    /// the rest positions of its OFFSETs.
    pub fn from_bvh(bvh: &crate::bvh::Bvh) -> JointTree {
        let joints = bvh.joints();
        JointTree {
            ids: (0..joints.len()).collect(),
            names: joints.iter().map(|j| j.name().to_string()).collect(),
            parents: joints.iter().map(|j| j.parent()).collect(),
            rest_positions: bvh.rest_positions().iter().map(|p| p.as_vec3()).collect(),
        }
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the tree has no joints.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub(crate) fn topology(&self) -> Topology {
        let n = self.len();
        let mut children = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for (i, p) in self.parents.iter().enumerate() {
            match *p {
                Some(p) if p < n && p != i => children[p].push(i),
                _ => roots.push(i),
            }
        }
        let (mut enter, mut exit) = (vec![0; n], vec![0; n]);
        let mut depth = vec![0; n];
        let mut subtree_size = vec![1; n];
        let mut clock = 0;
        let mut order = Vec::with_capacity(n);
        // Iterative depth-first walk: (node, next child to visit).
        let mut stack: Vec<(usize, usize)> = Vec::new();
        let mut seen = vec![false; n];
        for &r in &roots {
            stack.push((r, 0));
            seen[r] = true;
            enter[r] = clock;
            clock += 1;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if let Some(&c) = children[node].get(*next) {
                    *next += 1;
                    if !seen[c] {
                        seen[c] = true;
                        depth[c] = depth[node] + 1;
                        enter[c] = clock;
                        clock += 1;
                        stack.push((c, 0));
                    }
                } else {
                    exit[node] = clock;
                    order.push(node);
                    stack.pop();
                }
            }
        }
        // Post-order: children before parents.
        for &i in &order {
            if let Some(p) = self.parents[i].filter(|&p| p < n && p != i && seen[p]) {
                subtree_size[p] += subtree_size[i];
            }
        }
        Topology {
            children,
            depth,
            enter,
            exit,
            subtree_size,
            post_order: order,
        }
    }
}

impl Topology {
    /// Whether `a` is a proper ancestor of `b`.
    pub fn is_ancestor(&self, a: usize, b: usize) -> bool {
        a != b && self.enter[a] <= self.enter[b] && self.exit[b] <= self.exit[a]
    }

    /// Whether `a` is `b` or an ancestor of it.
    pub fn is_ancestor_or_self(&self, a: usize, b: usize) -> bool {
        a == b || self.is_ancestor(a, b)
    }
}
