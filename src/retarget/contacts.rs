//! Finding the frames where a foot is planted, so retargeting can hold it there with IK.
//!
//! A foot is planted while its lowest point (the foot or toe joint, whichever is lower) stays
//! near the ground and hardly moves. Both thresholds scale with the character's size, so the
//! same defaults work for a mocap take in centimetres and a glTF rig in metres: the ground is the
//! lowest height the foot reaches in the whole take, "near" is within [`HEIGHT_FRACTION`] of the
//! size above it, and "hardly moves" is a speed below [`SPEED_FRACTION`] of the size per second
//! (central differences over the frame time). Runs shorter than [`MIN_SECONDS`] are noise; gaps of
//! up to [`MAX_GAP_SECONDS`] inside a contact are closed (mocap jitter).

use glam::Vec3;

use crate::humanoid::Side;

/// A foot counts as on the ground within this fraction of the character's size above the
/// lowest height it reaches.
pub const HEIGHT_FRACTION: f32 = 0.03;
/// A planted foot moves slower than this fraction of the character's size per second.
pub const SPEED_FRACTION: f32 = 0.15;
/// Contacts shorter than this many seconds are ignored (and never fewer than 3 frames).
pub const MIN_SECONDS: f32 = 0.1;
/// Gaps of up to this many seconds inside a contact are closed.
pub const MAX_GAP_SECONDS: f32 = 0.05;

/// One foot's planted range.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Contact {
    /// Which foot.
    pub side: Side,
    /// First planted frame.
    pub start: usize,
    /// Last planted frame (inclusive).
    pub end: usize,
}

impl Contact {
    /// Number of frames in the contact.
    pub fn len(&self) -> usize {
        self.end + 1 - self.start
    }

    /// Whether the contact has no frames (never true for detected contacts).
    pub fn is_empty(&self) -> bool {
        self.end < self.start
    }
}

/// The planted frames of one foot, whose lowest point is at `points[f]` in frame `f`, with `up`
/// the world's up direction, `size` the character's size and `frame_time` the seconds between
/// frames.
pub fn detect_contacts(
    side: Side,
    points: &[Vec3],
    up: Vec3,
    size: f32,
    frame_time: f32,
) -> Vec<Contact> {
    let n = points.len();
    if !(size > 0.0 && size.is_finite() && frame_time > 0.0 && frame_time.is_finite()) {
        return Vec::new();
    }
    let min_frames = ((MIN_SECONDS / frame_time).ceil() as usize).max(3);
    let max_gap = (MAX_GAP_SECONDS / frame_time).floor() as usize;
    if n < min_frames {
        return Vec::new();
    }
    let height: Vec<f32> = points.iter().map(|p| p.dot(up)).collect();
    let ground = height.iter().copied().fold(f32::INFINITY, f32::min);
    let planted: Vec<bool> = (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            let speed = (points[b] - points[a]).length() / ((b - a).max(1) as f32 * frame_time);
            height[f] - ground <= HEIGHT_FRACTION * size && speed <= SPEED_FRACTION * size
        })
        .collect();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut f = 0;
    while f < n {
        if !planted[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && planted[f] {
            f += 1;
        }
        match runs.last_mut() {
            Some(last) if start - last.1 - 1 <= max_gap => last.1 = f - 1,
            _ => runs.push((start, f - 1)),
        }
    }
    runs.into_iter()
        .filter(|&(s, e)| e + 1 - s >= min_frames)
        .map(|(start, end)| Contact { side, start, end })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walking_foot_has_one_contact_per_step() {
        // 2 s at 60 fps, a 1.8 m character: the foot stands for 0.5 s, swings for 0.5 s
        // (10 cm up, 0.7 m forward), twice; millimetre jitter on the ground.
        let dt = 1.0 / 60.0;
        let mut points = Vec::new();
        let mut x = 0.0f32;
        for f in 0..120 {
            let phase = (f % 60) as f32 / 60.0;
            let jitter = if f % 7 == 0 { 0.001 } else { 0.0 };
            if phase < 0.5 {
                points.push(Vec3::new(x, 0.08 + jitter, 0.0));
            } else {
                let s = (phase - 0.5) / 0.5;
                points.push(Vec3::new(
                    x + 0.7 * s,
                    0.08 + 0.1 * (s * std::f32::consts::PI).sin(),
                    0.0,
                ));
                if f % 60 == 59 {
                    x += 0.7;
                }
            }
        }
        let c = detect_contacts(Side::Left, &points, Vec3::Y, 1.8, dt);
        assert_eq!(c.len(), 2, "{c:?}");
        for (k, contact) in c.iter().enumerate() {
            let step = 60 * k;
            assert!(
                contact.start <= step + 1 && contact.end + 3 >= step + 29,
                "{contact:?}"
            );
            assert!(contact.end < step + 33, "{contact:?}");
        }
        // Units do not matter: the same take in centimetres.
        let cm: Vec<Vec3> = points.iter().map(|p| *p * 100.0).collect();
        assert_eq!(detect_contacts(Side::Left, &cm, Vec3::Y, 180.0, dt), c);
        assert!(detect_contacts(Side::Left, &points[..3], Vec3::Y, 1.8, dt).is_empty());
        assert!(detect_contacts(Side::Left, &points, Vec3::Y, f32::NAN, dt).is_empty());
    }
}
