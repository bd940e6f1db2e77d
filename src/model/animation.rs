//! glTF animation clips and their sampling into a pose.
//!
//! Sampling follows the specification's appendix C: STEP holds the previous key, LINEAR lerps
//! translations, scales and morph weights and slerps rotations, CUBICSPLINE evaluates the
//! Hermite spline with tangents scaled by the key interval. Times outside the keys clamp to the
//! first or last key.

use glam::{Quat, Vec4};

use crate::model::pose::Pose;

/// Why a clip cannot be sampled.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// The time is NaN or infinite.
    #[error("time {0} is not a finite number of seconds")]
    NonFiniteTime(f32),
}

/// Which node property a channel drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Property {
    /// `translation`.
    Translation,
    /// `rotation`.
    Rotation,
    /// `scale`.
    Scale,
}

/// How a sampler interpolates between keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Hold the previous key.
    Step,
    /// Linear (spherical for rotations).
    Linear,
    /// Cubic Hermite spline with in/out tangents stored beside each key.
    CubicSpline,
}

/// One animated property of one node.
#[derive(Debug, Clone)]
pub struct Channel {
    /// Skeleton index of the node.
    pub node: usize,
    /// The driven property.
    pub property: Property,
    /// The interpolation.
    pub interpolation: Interpolation,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// Key values: 3 or 4 floats per key, or three such groups (in-tangent, value, out-tangent)
    /// per key for CUBICSPLINE.
    pub values: Vec<f32>,
}

/// The morph weights of one node (a `weights` channel), one value per target.
#[derive(Debug, Clone)]
pub struct MorphChannel {
    /// Skeleton index of the node (which draws a mesh with `targets` morph targets).
    pub node: usize,
    /// Number of weights per key.
    pub targets: usize,
    /// The interpolation.
    pub interpolation: Interpolation,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// `targets` weights per key, or three such groups (in-tangent, value, out-tangent) per key
    /// for CUBICSPLINE.
    pub values: Vec<f32>,
}

/// A named animation clip.
#[derive(Debug, Clone)]
pub struct Animation {
    /// The clip's name, empty when none.
    pub name: String,
    /// The channels that drive node transforms.
    pub channels: Vec<Channel>,
    /// The channels that drive morph weights.
    pub morph_channels: Vec<MorphChannel>,
    /// Channels of the file that are not sampled (`KHR_animation_pointer` targets, extension
    /// paths): they count in the clip and its length, and stay in written files.
    pub unsampled_channels: usize,
    /// The last key time of the unsampled channels' samplers (0 when none).
    pub unsampled_end: f32,
}

impl Animation {
    /// A clip of node channels only.
    pub fn new(name: impl Into<String>, channels: Vec<Channel>) -> Animation {
        Animation {
            name: name.into(),
            channels,
            morph_channels: Vec::new(),
            unsampled_channels: 0,
            unsampled_end: 0.0,
        }
    }

    /// The clip's length: the last key time over all of its samplers' inputs, those of the
    /// channels that are not sampled included.
    pub fn duration(&self) -> f32 {
        self.channels
            .iter()
            .map(|c| &c.times)
            .chain(self.morph_channels.iter().map(|c| &c.times))
            .filter_map(|t| t.last().copied())
            .fold(self.unsampled_end.max(0.0), f32::max)
    }

    /// Every channel of the clip: node transforms, morph weights and those not sampled.
    pub fn channel_count(&self) -> usize {
        self.channels.len() + self.morph_channels.len() + self.unsampled_channels
    }

    /// Overwrites the animated properties of `pose` (node transforms and morph weights) with
    /// their values at `time` seconds.
    ///
    /// A time that is NaN or infinite is refused: it names no moment of the clip.
    pub fn sample_into(&self, time: f32, pose: &mut Pose) -> Result<(), SampleError> {
        if !time.is_finite() {
            return Err(SampleError::NonFiniteTime(time));
        }
        for c in &self.morph_channels {
            let mut weights = vec![0.0; c.targets];
            c.sample_into(time, &mut weights);
            pose.morphs.set(c.node, weights);
        }
        for c in &self.channels {
            let local = &mut pose.locals[c.node];
            match c.property {
                Property::Translation => local.translation = c.sample(time).truncate(),
                Property::Scale => local.scale = c.sample(time).truncate(),
                Property::Rotation => {
                    local.rotation =
                        crate::model::rotation::unit_quat(Quat::from_vec4(c.sample(time)))
                            .unwrap_or(Quat::IDENTITY);
                }
            }
        }
        Ok(())
    }
}

impl Channel {
    fn width(&self) -> usize {
        match self.property {
            Property::Rotation => 4,
            _ => 3,
        }
    }

    /// Element `k` of a group of `width` floats, as a Vec4 (w = 0 for 3-vectors).
    fn element(&self, k: usize) -> Vec4 {
        let w = self.width();
        let s = &self.values[k * w..k * w + w];
        Vec4::new(s[0], s[1], s[2], if w == 4 { s[3] } else { 0.0 })
    }

    /// The value of key `k` (skipping cubic-spline tangents).
    fn key(&self, k: usize) -> Vec4 {
        match self.interpolation {
            Interpolation::CubicSpline => self.element(3 * k + 1),
            _ => self.element(k),
        }
    }

    /// The channel's value at `time` (a NaN time gives the first key).
    pub fn sample(&self, time: f32) -> Vec4 {
        let (k, u, dt) = match locate(&self.times, time) {
            At::Key(k) => return self.key(k),
            At::Between { k, u, dt } => (k, u, dt),
        };
        match self.interpolation {
            Interpolation::Step => self.key(k),
            Interpolation::Linear => {
                let (a, b) = (self.key(k), self.key(k + 1));
                if self.property == Property::Rotation {
                    let unit = |q: Vec4| {
                        crate::model::rotation::unit_quat(Quat::from_vec4(q))
                            .unwrap_or(Quat::IDENTITY)
                    };
                    Vec4::from(unit(a).slerp(unit(b), u))
                } else {
                    a.lerp(b, u)
                }
            }
            Interpolation::CubicSpline => {
                let [h0, h1, h2, h3] = hermite(u, dt);
                self.element(3 * k + 1) * h0
                    + self.element(3 * k + 2) * h1
                    + self.element(3 * (k + 1) + 1) * h2
                    + self.element(3 * (k + 1)) * h3
            }
        }
    }
}

impl MorphChannel {
    /// Group `g` of `targets` floats.
    fn group(&self, g: usize) -> &[f32] {
        &self.values[g * self.targets..(g + 1) * self.targets]
    }

    /// The weights of key `k` (skipping cubic-spline tangents).
    fn key(&self, k: usize) -> &[f32] {
        match self.interpolation {
            Interpolation::CubicSpline => self.group(3 * k + 1),
            _ => self.group(k),
        }
    }

    /// Writes the weights at `time` into `out` (`targets` long).
    pub fn sample_into(&self, time: f32, out: &mut [f32]) {
        let (k, u, dt) = match locate(&self.times, time) {
            At::Key(k) => return out.copy_from_slice(self.key(k)),
            At::Between { k, u, dt } => (k, u, dt),
        };
        match self.interpolation {
            Interpolation::Step => out.copy_from_slice(self.key(k)),
            Interpolation::Linear => {
                for ((o, a), b) in out.iter_mut().zip(self.key(k)).zip(self.key(k + 1)) {
                    *o = a + (b - a) * u;
                }
            }
            Interpolation::CubicSpline => {
                let h = hermite(u, dt);
                let groups = [3 * k + 1, 3 * k + 2, 3 * (k + 1) + 1, 3 * (k + 1)];
                for (t, o) in out.iter_mut().enumerate() {
                    *o = (0..4).map(|i| self.group(groups[i])[t] * h[i]).sum();
                }
            }
        }
    }
}

/// Where a time falls among a channel's keys.
enum At {
    /// At (or clamped to) key `k`.
    Key(usize),
    /// `times[k] <= time < times[k + 1]`, a fraction `u` of the interval `dt`.
    Between { k: usize, u: f32, dt: f32 },
}

/// Finds `time` among the strictly increasing `times` (a NaN time gives the first key).
fn locate(times: &[f32], time: f32) -> At {
    let last = times.len().saturating_sub(1);
    if time.is_nan() || last == 0 || time <= times[0] {
        return At::Key(0);
    }
    if time >= times[last] {
        return At::Key(last);
    }
    let k = times.partition_point(|&t| t <= time) - 1;
    let dt = times[k + 1] - times[k];
    At::Between {
        k,
        u: (time - times[k]) / dt,
        dt,
    }
}

/// The cubic Hermite weights of (value k, out-tangent k, value k+1, in-tangent k+1) at `u`,
/// tangents scaled by the interval `dt` (glTF 2.0, appendix C).
fn hermite(u: f32, dt: f32) -> [f32; 4] {
    let (u2, u3) = (u * u, u * u * u);
    [
        2.0 * u3 - 3.0 * u2 + 1.0,
        (u3 - 2.0 * u2 + u) * dt,
        -2.0 * u3 + 3.0 * u2,
        (u3 - u2) * dt,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;
    use glam::Vec3;

    fn channel(
        property: Property,
        interpolation: Interpolation,
        times: &[f32],
        values: &[f32],
    ) -> Channel {
        Channel {
            node: 0,
            property,
            interpolation,
            times: times.to_vec(),
            values: values.to_vec(),
        }
    }

    #[test]
    fn linear_step_and_clamping() {
        let c = channel(
            Property::Translation,
            Interpolation::Linear,
            &[1.0, 3.0],
            &[0.0, 0.0, 0.0, 4.0, 2.0, 0.0],
        );
        assert_eq!(c.sample(2.0).truncate(), Vec3::new(2.0, 1.0, 0.0));
        assert_eq!(c.sample(0.0).truncate(), Vec3::ZERO);
        assert_eq!(c.sample(9.0).truncate(), Vec3::new(4.0, 2.0, 0.0));
        let s = channel(
            Property::Translation,
            Interpolation::Step,
            &[1.0, 3.0],
            &[0.0, 0.0, 0.0, 4.0, 2.0, 0.0],
        );
        assert_eq!(s.sample(2.9).truncate(), Vec3::ZERO);
        // Issue 8: a NaN time once underflowed the key search.
        assert_eq!(c.sample(f32::NAN).truncate(), Vec3::ZERO);
    }

    #[test]
    fn non_finite_times_are_refused() {
        let anim = Animation::new(
            "",
            vec![channel(
                Property::Translation,
                Interpolation::Linear,
                &[0.0, 1.0],
                &[0.0; 6],
            )],
        );
        let skeleton =
            crate::model::skeleton::Skeleton::build(&[crate::model::skeleton::RawNode {
                name: "n".into(),
                children: vec![],
                rest: crate::model::transform::Trs::IDENTITY,
            }])
            .unwrap();
        let mut pose = Pose::rest(&skeleton);
        for t in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(matches!(
                anim.sample_into(t, &mut pose),
                Err(SampleError::NonFiniteTime(_))
            ));
        }
        assert_eq!(anim.sample_into(0.5, &mut pose), Ok(()));
    }

    #[test]
    fn rotations_slerp_at_constant_angular_speed() {
        let q1 = Quat::from_rotation_y(2.0);
        let v: Vec<f32> = [Quat::IDENTITY, q1]
            .iter()
            .flat_map(|q| q.to_array())
            .collect();
        let c = channel(Property::Rotation, Interpolation::Linear, &[0.0, 1.0], &v);
        let q = Quat::from_vec4(c.sample(0.25));
        assert_approx_eq(q, Quat::from_rotation_y(0.5), 3e-3, "a quarter of the way");
    }

    #[test]
    fn cubic_spline_passes_through_keys_and_follows_tangents() {
        // One axis: p0 = 0 with out-tangent 1, p1 = 1 with in-tangent 1, keys 2 s apart.
        let v = [
            0.0, 0.0, 0.0, /* in */ 0.0, 0.0, 0.0, /* value */ 1.0, 0.0,
            0.0, /* out */
            1.0, 0.0, 0.0, /* in */ 1.0, 0.0, 0.0, /* value */ 0.0, 0.0,
            0.0, /* out */
        ];
        let c = channel(
            Property::Translation,
            Interpolation::CubicSpline,
            &[0.0, 2.0],
            &v,
        );
        assert_eq!(c.sample(0.0).x, 0.0);
        assert_eq!(c.sample(2.0).x, 1.0);
        // Tangents scale by dt (m0 = m1 = 2): p(u) = h01(u) + 2·h10(u) + 2·h11(u) at u = 0.25.
        let u: f32 = 0.25;
        let expect = (-2.0 * u.powi(3) + 3.0 * u * u)
            + 2.0 * (u.powi(3) - 2.0 * u * u + u)
            + 2.0 * (u.powi(3) - u * u);
        assert_approx_eq(c.sample(0.5).x, expect, 1e-6, "Hermite at u = 0.25");
    }

    #[test]
    fn morph_weights_sample_per_target_in_every_interpolation() {
        let channel = |interpolation, values: &[f32]| MorphChannel {
            node: 0,
            targets: 2,
            interpolation,
            times: vec![0.0, 2.0],
            values: values.to_vec(),
        };
        let mut w = [0.0; 2];
        channel(Interpolation::Linear, &[0.0, 1.0, 1.0, 0.0]).sample_into(0.5, &mut w);
        assert_eq!(w, [0.25, 0.75]);
        channel(Interpolation::Step, &[0.0, 1.0, 1.0, 0.0]).sample_into(1.9, &mut w);
        assert_eq!(w, [0.0, 1.0]);
        channel(Interpolation::Linear, &[0.0, 1.0, 1.0, 0.0]).sample_into(5.0, &mut w);
        assert_eq!(w, [1.0, 0.0], "clamped to the last key");
        // CUBICSPLINE: (in, value, out) per key; target 0 as the translation test's x axis,
        // target 1 constant 0.5 with zero tangents.
        let cubic = channel(
            Interpolation::CubicSpline,
            &[0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.0, 0.0],
        );
        cubic.sample_into(0.5, &mut w);
        let u: f32 = 0.25;
        let expect = (-2.0 * u.powi(3) + 3.0 * u * u)
            + 2.0 * (u.powi(3) - 2.0 * u * u + u)
            + 2.0 * (u.powi(3) - u * u);
        assert_approx_eq(w[0], expect, 1e-6, "Hermite weight");
        assert_approx_eq(w[1], 0.5, 1e-6, "constant weight");
    }
}
