//! Why an IK problem cannot be built or solved. Not converging is not an error (it is a
//! [`super::SolveReport`] with `converged: false`); these are the inputs no solver can use.

/// What a node index names, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeRole {
    /// The node of target `k`.
    Target(usize),
    /// A joint given a limit.
    Limit,
    /// A joint given a stiffness.
    Stiffness,
    /// A locked joint.
    Locked,
    /// The middle joint of a pole.
    Pole,
    /// A joint given a stretch range.
    Stretch,
}

impl std::fmt::Display for NodeRole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NodeRole::Target(k) => write!(f, "target {k}"),
            NodeRole::Limit => f.write_str("limit"),
            NodeRole::Stiffness => f.write_str("stiffness"),
            NodeRole::Locked => f.write_str("locked joint"),
            NodeRole::Pole => f.write_str("pole"),
            NodeRole::Stretch => f.write_str("stretch"),
        }
    }
}

/// An invalid IK problem, settings or call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The problem has no targets.
    #[error("the IK problem has no targets")]
    NoTargets,
    /// Nothing can move.
    #[error("no joint can move toward the targets (all locked, or targets on the root)")]
    NothingToMove,
    /// The two-bone solver needs two moving joints above each target.
    #[error("two-bone needs two moving joints above target {node}: {why}")]
    NotTwoBone {
        /// Skeleton index of the target node.
        node: usize,
        /// What is missing.
        why: &'static str,
    },
    /// The rig has no skin with this index.
    #[error("skin {skin} does not exist: the rig has {skins} skin(s)")]
    NoSuchSkin {
        /// The index asked for.
        skin: usize,
        /// Skins in the rig.
        skins: usize,
    },
    /// A node index is not a node of the skeleton.
    #[error("{role}: node {node} does not exist: the skeleton has {nodes} nodes")]
    NodeOutOfRange {
        /// What the index was for.
        role: NodeRole,
        /// The index.
        node: usize,
        /// Nodes in the skeleton.
        nodes: usize,
    },
    /// A target has no goal: no position, no rotation, no aim.
    #[error("target {target}: give a position, a rotation or an aim")]
    NoGoal {
        /// The target's index.
        target: usize,
    },
    /// An aim goal cannot be used.
    #[error("target {target}: {why}")]
    BadAim {
        /// The target's index.
        target: usize,
        /// What is wrong.
        why: &'static str,
    },
    /// A stretch range is not finite with 0 < min <= max.
    #[error("{role} at node {node}: stretch from {min} to {max} needs finite ratios with 0 < min <= max")]
    BadStretch {
        /// The target or the stretch entry that gave it.
        role: NodeRole,
        /// The node (the target's node, or the stretching joint).
        node: usize,
        /// The smallest ratio given.
        min: f32,
        /// The largest ratio given.
        max: f32,
    },
    /// The solver does not handle a part of the problem.
    #[error("the {solver} solver does not handle {what}; {instead}")]
    Unsupported {
        /// The solver's name (as `--solver` takes it).
        solver: &'static str,
        /// What it does not handle.
        what: &'static str,
        /// What to use instead.
        instead: &'static str,
    },
    /// A target's position is not a finite point.
    #[error("target {target}: the position is not finite")]
    NonFiniteTarget {
        /// The target's index.
        target: usize,
    },
    /// A target's goal rotation is not finite or is the zero quaternion.
    #[error("target {target}: the goal rotation must be a finite, non-zero quaternion")]
    BadTargetRotation {
        /// The target's index.
        target: usize,
    },
    /// A target weight is negative or not finite.
    #[error("target {target}: {what} {value} must be a finite number >= 0")]
    BadWeight {
        /// The target's index.
        target: usize,
        /// `"weight"` or `"rotation_weight"`.
        what: &'static str,
        /// The value given.
        value: f32,
    },
    /// A joint limit cannot be satisfied or used.
    #[error("limit of node {node}: {problem}")]
    BadLimit {
        /// Skeleton index of the limited joint.
        node: usize,
        /// What is wrong with it.
        problem: LimitProblem,
    },
    /// A stiffness is not a positive finite number.
    #[error("stiffness of node {node}: {value} must be a finite number > 0")]
    BadStiffness {
        /// Skeleton index of the joint.
        node: usize,
        /// The value given.
        value: f32,
    },
    /// A pole cannot act.
    #[error("pole at node {node}: {why}")]
    BadPole {
        /// Skeleton index of the middle joint.
        node: usize,
        /// What is wrong.
        why: &'static str,
    },
    /// The character size (the unit of tolerances) is not a positive finite number.
    #[error("the character size {0} must be a finite number > 0")]
    BadSize(f32),
    /// Root translation was asked for, but the skin's joints share no root.
    #[error("skin {skin} has no common root to translate")]
    NoRoot {
        /// The skin.
        skin: usize,
    },
    /// A solver setting is out of range.
    #[error("{name} {value} must be a finite number >= 0")]
    BadParameter {
        /// The setting's name.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// The problem was built for another skeleton.
    #[error("the problem was built for a skeleton of {expected} nodes with another hierarchy; this skeleton has {found}")]
    WrongSkeleton {
        /// Nodes of the skeleton the problem was built for.
        expected: usize,
        /// Nodes of the skeleton given.
        found: usize,
    },
    /// The workspace was made for a problem of another shape.
    #[error("the workspace was made for another problem ({workspace}); this one needs {problem}")]
    WorkspaceMismatch {
        /// The workspace's shape.
        workspace: String,
        /// The problem's shape.
        problem: String,
    },
    /// A benchmark was asked for no problems.
    #[error("a benchmark needs at least one problem")]
    NoProblems,
    /// The pose does not fit the skeleton, or is not finite.
    #[error("the starting pose {0}")]
    BadPose(PoseProblem),
}

/// What is wrong with a joint limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum LimitProblem {
    /// The axis is not a unit vector.
    #[error("the axis must be a finite unit vector")]
    AxisNotUnit,
    /// A range is empty or not finite.
    #[error("each range needs finite bounds with min <= max")]
    EmptyRange,
    /// The cone's angle is negative or not finite.
    #[error("the cone's angle must be finite and >= 0")]
    BadCone,
}

/// What is wrong with a starting pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PoseProblem {
    /// It has a transform count other than the skeleton's node count.
    #[error("has {pose} node transforms but the skeleton has {nodes} nodes")]
    Length {
        /// Transforms in the pose.
        pose: usize,
        /// Nodes in the skeleton.
        nodes: usize,
    },
    /// A node's transform has a NaN or infinite component.
    #[error("is not finite at node {node}")]
    NotFinite {
        /// Skeleton index of the node.
        node: usize,
    },
}
