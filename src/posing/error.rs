//! Why pose edits cannot be applied to a rig: each error names its source (the pose file or
//! the command line) and the place in it.

use super::lookup::JointLookupError;
use crate::ik::IkError;
use crate::morphing::MorphLookupError;
use crate::pose_file::NameOrIndex;

/// Why edits cannot be applied to a rig.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PosingError {
    /// A morph weight names no node, mesh or target of the rig.
    #[error("{source_name}: {location}")]
    Morph {
        /// The pose file or `command line`.
        source_name: String,
        /// The place that names the weight.
        location: String,
        /// Why the names do not resolve.
        #[source]
        error: MorphLookupError,
    },
    /// A humanoid-frame rotation on a rig whose humanoid map lacks what the frame needs.
    #[error("{source_name}: {location}: the humanoid frame needs the humanoid map's {missing}, which it does not have; name the bones with --humanoid MAP.toml")]
    NoHumanoidFrame {
        /// The pose file or `command line`.
        source_name: String,
        /// The place that asks for the frame.
        location: String,
        /// The missing bones.
        missing: String,
    },
    /// The rig has no skin.
    #[error("{source_name}: skin: the model has no skin to pose")]
    NoSkin {
        /// Where the edits came from.
        source_name: String,
    },
    /// The named skin does not exist.
    #[error("{source_name}: skin: no skin {skin}; the model has: {available}")]
    UnknownSkin {
        /// Where the edits came from.
        source_name: String,
        /// The skin asked for.
        skin: NameOrIndex,
        /// The skins there are, as `index "name"`.
        available: String,
    },
    /// The named animation does not exist.
    #[error("{source_name}: base.animation: no animation {animation}; the model has: {available}")]
    UnknownAnimation {
        /// Where the edits came from.
        source_name: String,
        /// The animation asked for.
        animation: NameOrIndex,
        /// The animations there are, as `index "name"`, or `none`.
        available: String,
    },
    /// The animation time is not a finite number.
    #[error("{source_name}: base.time: {time} is not a finite number of seconds")]
    BadTime {
        /// Where the edits came from.
        source_name: String,
        /// The time given.
        time: f32,
    },
    /// A joint name does not name one joint of the skin.
    #[error("{source_name}: {location}")]
    Joint {
        /// The pose file or `command line`.
        source_name: String,
        /// The place that names the joint.
        location: String,
        /// Why the name does not resolve.
        #[source]
        error: JointLookupError,
    },
    /// The root offset is not finite.
    #[error("{source_name}: root.translation: the offset is not finite")]
    BadRootOffset {
        /// Where the edits came from.
        source_name: String,
    },
    /// The root offset cannot be applied.
    #[error("{source_name}: root: {problem}")]
    Root {
        /// Where the edits came from.
        source_name: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// The IK section has no targets.
    #[error("{source_name}: ik.targets: the IK section has no targets")]
    NoTargets {
        /// Where the IK section came from.
        source_name: String,
    },
    /// Humanoid limits were asked for on a rig whose humanoid map lacks required bones or only
    /// guessed some.
    #[error("{source_name}: ik.limits (--limits): \"humanoid\" needs a humanoid map; {gaps}")]
    NotHumanoid {
        /// Where the edits came from.
        source_name: String,
        /// What the map lacks ([`crate::humanoid::MapGaps::message`]).
        gaps: String,
    },
    /// Mirroring was asked for, but the rig has no left/right joint pairs.
    #[error("{source_name}: mirror: the skin has no left/right pairs of joints (by its humanoid map or names) to mirror across")]
    NoMirrorPairs {
        /// Where the edits came from.
        source_name: String,
    },
    /// Mirroring was asked for on a humanoid whose map lacks required bones or only guessed
    /// some: left and right would be swapped on the wrong joints.
    #[error("{source_name}: mirror: {gaps}")]
    MirrorMapGaps {
        /// Where the edits came from.
        source_name: String,
        /// What the map lacks ([`crate::humanoid::MapGaps::message`]).
        gaps: String,
    },
    /// The IK problem or settings are invalid.
    #[error("{source_name}: {location}")]
    Ik {
        /// Where the IK section came from.
        source_name: String,
        /// The place in it, as far as the error names one.
        location: String,
        /// What the solver refused.
        #[source]
        error: IkError,
    },
}
