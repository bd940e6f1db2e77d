//! The goals' chains, for the geometric solvers (CCD, FABRIK): which joints move for which goal.
//!
//! A goal's chain is what the problem's layout gives it: the free joints above its node (its
//! node too for rotation and aim goals) up to its chain length. The Jacobian solvers need no
//! such table (a joint moves every goal below it, and the Jacobian says so); the geometric
//! solvers turn each joint for the goals whose chain holds it, so they read it here. Built once
//! per solve, before the iteration loop.

use super::problem::IkProblem;

/// Per moving joint (in the layout's order), the position goals whose chain holds it, and per
/// goal its chain, nearest joint first.
#[derive(Debug, Clone)]
pub(crate) struct Chains {
    /// Goal indices, grouped by joint.
    goals: Vec<u32>,
    /// Per moving joint, its range in `goals`.
    goal_ranges: Vec<std::ops::Range<usize>>,
    /// Skeleton indices, grouped by goal.
    joints: Vec<u32>,
    /// Per goal, its range in `joints`.
    joint_ranges: Vec<std::ops::Range<usize>>,
}

impl Chains {
    /// The chains of `problem`.
    pub fn new(problem: &IkProblem) -> Chains {
        let layout = &problem.layout;
        let mut joints = Vec::new();
        let mut joint_ranges = Vec::with_capacity(problem.targets.len());
        let mut per_joint: Vec<Vec<u32>> = vec![Vec::new(); layout.nodes.len()];
        for (k, t) in problem.targets.iter().enumerate() {
            let start = joints.len();
            for j in problem.chain_of(t) {
                joints.push(j as u32);
                let slot = layout.position[j];
                if t.position.is_some() && j != t.node && slot != super::problem::Layout::NOT_MOVING
                {
                    per_joint[slot as usize].push(k as u32);
                }
            }
            joint_ranges.push(start..joints.len());
        }
        let mut goals = Vec::new();
        let mut goal_ranges = Vec::with_capacity(per_joint.len());
        for list in per_joint {
            let start = goals.len();
            goals.extend(list);
            goal_ranges.push(start..goals.len());
        }
        Chains {
            goals,
            goal_ranges,
            joints,
            joint_ranges,
        }
    }

    /// The position goals moved by the `k`-th moving joint of the layout.
    pub fn goals_of(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        self.goals[self.goal_ranges[k].clone()]
            .iter()
            .map(|&g| g as usize)
    }

    /// The free joints of goal `g`'s chain, nearest first.
    pub fn chain(&self, g: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints[self.joint_ranges[g].clone()]
            .iter()
            .map(|&j| j as usize)
    }
}
