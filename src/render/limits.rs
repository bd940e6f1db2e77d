//! The ranges a preview accepts: the sizes, supersampling and margins past which a render would
//! cost more than any preview is worth, or frame nothing.

/// The largest image side accepted, in pixels.
pub const MAX_SIZE: u32 = 8192;
/// The largest supersampling factor accepted.
pub const MAX_SSAA: u32 = 8;
/// The largest margin accepted: the fraction of the image left free on each side.
pub const MAX_MARGIN: f32 = 0.4;
