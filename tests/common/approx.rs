//! The one approximate-equality assertion of the test suites, for numbers, vectors, rotations
//! and matrices; on failure it prints both values and their distance. The integration tests
//! reach it through `mod common`, the library's unit tests through a `#[path]` module.
#![allow(dead_code)]

use glam::{Affine3A, Mat3, Mat4, Quat, Vec2, Vec3, Vec3A, Vec4};

/// A value with a distance to another of its kind.
pub trait Approx: std::fmt::Debug {
    /// The distance to `other`: the length of the difference for vectors, the angle between
    /// them in radians for rotations (q and −q are the same), the largest absolute difference
    /// of entries for matrices.
    fn distance(&self, other: &Self) -> f64;
}

impl Approx for f32 {
    fn distance(&self, other: &f32) -> f64 {
        (*self as f64 - *other as f64).abs()
    }
}

impl Approx for f64 {
    fn distance(&self, other: &f64) -> f64 {
        (self - other).abs()
    }
}

fn largest(diffs: impl IntoIterator<Item = f32>) -> f64 {
    diffs.into_iter().fold(0.0f64, |m, d| {
        if d.is_nan() {
            f64::NAN
        } else {
            m.max(d.abs() as f64)
        }
    })
}

impl Approx for Vec2 {
    fn distance(&self, other: &Vec2) -> f64 {
        (*self - *other).length() as f64
    }
}

impl Approx for Vec3 {
    fn distance(&self, other: &Vec3) -> f64 {
        (*self - *other).length() as f64
    }
}

impl Approx for Vec3A {
    fn distance(&self, other: &Vec3A) -> f64 {
        (*self - *other).length() as f64
    }
}

impl Approx for Vec4 {
    fn distance(&self, other: &Vec4) -> f64 {
        (*self - *other).length() as f64
    }
}

impl Approx for Quat {
    fn distance(&self, other: &Quat) -> f64 {
        let dot = (self.normalize().dot(other.normalize()).abs() as f64).min(1.0);
        2.0 * dot.acos()
    }
}

impl Approx for Mat3 {
    fn distance(&self, other: &Mat3) -> f64 {
        largest((*self - *other).to_cols_array())
    }
}

impl Approx for Mat4 {
    fn distance(&self, other: &Mat4) -> f64 {
        largest((*self - *other).to_cols_array())
    }
}

impl Approx for Affine3A {
    fn distance(&self, other: &Affine3A) -> f64 {
        Mat4::from(*self).distance(&Mat4::from(*other))
    }
}

impl Approx for nalgebra::DMatrix<f64> {
    fn distance(&self, other: &Self) -> f64 {
        if self.shape() != other.shape() {
            return f64::INFINITY;
        }
        (self - other).amax()
    }
}

impl<T: Approx> Approx for &T {
    fn distance(&self, other: &Self) -> f64 {
        (*self).distance(*other)
    }
}

/// Asserts that `actual` is within `tolerance` of `expected`; the failure names `what` and
/// prints both values and their distance.
#[track_caller]
pub fn assert_approx_eq<T: Approx>(
    actual: T,
    expected: T,
    tolerance: impl Into<f64>,
    what: impl std::fmt::Display,
) {
    let tolerance = tolerance.into();
    let d = actual.distance(&expected);
    assert!(
        d <= tolerance, // false for NaN
        "{what}: {actual:?} and {expected:?} differ by {d:e} (tolerance {tolerance:e})"
    );
}
