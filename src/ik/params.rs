//! Solver settings: which solver, how the Jacobian is computed, tolerances, damping and
//! regularisation, each with a named default.

use super::error::IkError;

/// Which solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Damped least squares (Levenberg–Marquardt).
    Dls,
    /// Gauss–Newton with the pseudoinverse.
    GaussNewton,
    /// Jacobian transpose with a line search.
    Jt,
    /// Cyclic coordinate descent.
    Ccd,
    /// FABRIK.
    Fabrik,
    /// Analytic two-bone.
    TwoBone,
}

impl SolverKind {
    /// All solvers, in documentation order.
    pub const ALL: [SolverKind; 6] = [
        SolverKind::Dls,
        SolverKind::GaussNewton,
        SolverKind::Jt,
        SolverKind::Ccd,
        SolverKind::Fabrik,
        SolverKind::TwoBone,
    ];

    /// The name used in pose files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Dls => "dls",
            SolverKind::GaussNewton => "gauss-newton",
            SolverKind::Jt => "jt",
            SolverKind::Ccd => "ccd",
            SolverKind::Fabrik => "fabrik",
            SolverKind::TwoBone => "two-bone",
        }
    }

    /// Parses a solver name.
    pub fn from_name(name: &str) -> Option<SolverKind> {
        SolverKind::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the solver can move the skeleton root (the analytic two-bone solver cannot).
    pub fn moves_root(self) -> bool {
        self != SolverKind::TwoBone
    }
}

/// How the Jacobian is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JacobianKind {
    /// a × r for positions, a for orientations.
    Analytic,
    /// Central finite differences (for tests of the analytic one).
    FiniteDifference,
}

impl JacobianKind {
    /// Both kinds, the default first.
    pub const ALL: [JacobianKind; 2] = [JacobianKind::Analytic, JacobianKind::FiniteDifference];

    /// The name used in pose files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            JacobianKind::Analytic => "analytic",
            JacobianKind::FiniteDifference => "fd",
        }
    }

    /// Parses a Jacobian kind's name.
    pub fn from_name(name: &str) -> Option<JacobianKind> {
        JacobianKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// How the regularisation toward the reference pose acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Regularization {
    /// In the null space of the targets' Jacobian: it never keeps a reachable target from being
    /// reached (task-priority behaviour). The default.
    NullSpace,
    /// The course's plain penalty (λ/2)(θ−θ_ref)ᵀW(θ−θ_ref): a trade-off of accuracy against
    /// staying close.
    Penalty,
}

impl Regularization {
    /// Both modes, the default first.
    pub const ALL: [Regularization; 2] = [Regularization::NullSpace, Regularization::Penalty];

    /// The name used in pose files.
    pub fn name(self) -> &'static str {
        match self {
            Regularization::NullSpace => "nullspace",
            Regularization::Penalty => "penalty",
        }
    }

    /// Parses a mode's name.
    pub fn from_name(name: &str) -> Option<Regularization> {
        Regularization::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Solver settings. Every field has a default ([`IkParams::default`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkParams {
    /// The solver. Default [`SolverKind::Dls`].
    pub solver: SolverKind,
    /// Iteration limit. Default [`IkParams::DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Position tolerance relative to the character's size (the largest side of its bounds).
    /// Default [`IkParams::DEFAULT_TOLERANCE`]; finite, ≥ 0.
    pub tolerance: f32,
    /// Rotation tolerance in radians. Default [`IkParams::DEFAULT_ROTATION_TOLERANCE`];
    /// finite, ≥ 0.
    pub rotation_tolerance: f32,
    /// Initial damping (DLS); its square is the Levenberg–Marquardt μ. Default
    /// [`IkParams::DEFAULT_DAMPING`]; finite, ≥ 0.
    pub damping: f32,
    /// λ, the pull toward the starting pose. Default [`IkParams::DEFAULT_REGULARIZATION`];
    /// finite, ≥ 0.
    pub regularization: f32,
    /// Where the regularisation acts. Default [`Regularization::NullSpace`].
    pub mode: Regularization,
    /// Analytic or finite-difference Jacobian. Default [`JacobianKind::Analytic`].
    pub jacobian: JacobianKind,
}

impl IkParams {
    /// 100 iterations.
    pub const DEFAULT_MAX_ITERATIONS: usize = 100;
    /// 1e-4 × the character's size.
    pub const DEFAULT_TOLERANCE: f32 = 1e-4;
    /// 1e-3 rad (0.057°).
    pub const DEFAULT_ROTATION_TOLERANCE: f32 = 1e-3;
    /// 0.1.
    pub const DEFAULT_DAMPING: f32 = 0.1;
    /// 0.01.
    pub const DEFAULT_REGULARIZATION: f32 = 0.01;

    /// Checks that every number is finite and not negative.
    pub fn validate(&self) -> Result<(), IkError> {
        for (name, value) in [
            ("tolerance", self.tolerance),
            ("rotation_tolerance", self.rotation_tolerance),
            ("damping", self.damping),
            ("regularization", self.regularization),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(IkError::BadParameter { name, value });
            }
        }
        Ok(())
    }
}

impl Default for IkParams {
    fn default() -> Self {
        IkParams {
            solver: SolverKind::Dls,
            max_iterations: Self::DEFAULT_MAX_ITERATIONS,
            tolerance: Self::DEFAULT_TOLERANCE,
            rotation_tolerance: Self::DEFAULT_ROTATION_TOLERANCE,
            damping: Self::DEFAULT_DAMPING,
            regularization: Self::DEFAULT_REGULARIZATION,
            mode: Regularization::NullSpace,
            jacobian: JacobianKind::Analytic,
        }
    }
}

/// Why a solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every target within tolerance.
    Reached,
    /// The iteration limit was hit.
    MaxIterations,
    /// No step improves the fit any more: the targets are out of reach, conflicting, or
    /// blocked by limits.
    Stalled,
}

impl StopReason {
    /// A sentence for messages.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Reached => "all targets reached",
            StopReason::MaxIterations => "iteration limit reached before the targets",
            StopReason::Stalled => {
                "no further progress: targets out of reach, conflicting or blocked by limits"
            }
        }
    }
}
