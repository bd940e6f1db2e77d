//! BVH motion files: reading, forward kinematics, conversion into rigpose's model, writing.
//!
//! BVH (Biovision Hierarchy) stores a skeleton (`HIERARCHY`: joints with an `OFFSET` from their
//! parent and a list of `CHANNELS`) and a motion (`MOTION`: one line of channel values per
//! frame). It is where the course starts and what mocap libraries such as CMU's ship.
//!
//! - [`parse`] / [`read`] turn text into a [`Bvh`] (inside a [`BvhFile`], beside the warnings
//!   reading raised, such as a `Frames:` count that differs from the lines), with errors that
//!   give file, line and column ([`BvhError`]); any input is safe to read (bounded memory and
//!   nesting, finite numbers).
//! - [`Bvh::world`] and friends run FK on a frame in the file's units and axes ([`BvhWorld`]).
//! - [`Bvh::to_skeleton`] and [`Bvh::pose`] give a [`Skeleton`](crate::Skeleton) and
//!   [`Pose`](crate::Pose), so the rest of rigpose runs on BVH as on a glTF rig.
//! - [`Bvh::summary`] is what `inspect` reports ([`Summary`], serialisable to JSON).
//! - [`write()`] turns a skeleton and poses back into BVH text ([`WriteOptions`]).
//!
//! Conventions (all as Blender's importer reads files, which the tests check against): rotation
//! channels apply in written order as intrinsic rotations in degrees; position channels replace
//! a joint's `OFFSET`; End Sites are kept in a list of their own ([`Bvh::end_sites`]).

mod channel;
mod document;
mod error;
mod fk;
mod lex;
mod model;
mod parse;
mod summary;
mod write;

pub use channel::{Axis, Channel, RotationOrder, UnknownOrder};
pub use document::{Bvh, EndSite, Joint};
pub use error::{
    BvhError, BvhWarning, Found, FrameOutOfRange, Problem, WarningKind, MAX_ABS_VALUE, MAX_JOINTS,
};
pub use fk::BvhWorld;
pub use model::BvhSkeleton;
pub use parse::{parse, parse_bytes, read, BvhFile};
pub use summary::{EndSiteSummary, JointSummary, Summary};
pub use write::{write, PositionChannels, WriteError, WriteOptions, WrittenBvh};
