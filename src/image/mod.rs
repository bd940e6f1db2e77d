//! Images for regression testing: PNG in and out (`io`), pixelmatch-compatible perceptual
//! comparison (`diff`) with regions left out (`mask`), and the one compare-and-bless against
//! a golden (`golden`) that both `rigpose check` and [`crate::testing::assert_golden`] use.

pub mod diff;
pub mod golden;
pub mod io;
pub mod mask;
