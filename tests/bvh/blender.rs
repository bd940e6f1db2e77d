//! FK against independent values: Blender 4.2's BVH importer (positions committed as JSON by
//! `tools/blender/bvh_positions.py`, see `tests/fixtures/bvh/SOURCES.md`) and a hand-written
//! FK on rotation matrices that shares no code with `rigpose::bvh`'s FK.

use std::collections::HashMap;

use glam::{DMat3, DVec3};
use rigpose::bvh::{Axis, Bvh, Channel};
use serde_json::Value;

use super::{fixture, read_fixture};

/// One frame of Blender's positions: bone name → (head, tail of a childless bone).
pub type BlenderFrame = HashMap<String, (DVec3, Option<DVec3>)>;

/// Blender's positions: (0-based file frame, positions) for each frame it was asked for.
pub struct BlenderPositions {
    /// How many frames Blender's importer read from the file.
    pub frame_count: usize,
    pub frames: Vec<(usize, BlenderFrame)>,
}

fn vec3(v: &Value) -> DVec3 {
    let a: [f64; 3] = serde_json::from_value(v.clone()).expect("three numbers");
    DVec3::from_array(a)
}

/// Reads a JSON file written by `tools/blender/bvh_positions.py` or `bvh_roundtrip.py`.
pub fn blender_positions(name: &str) -> BlenderPositions {
    let text = std::fs::read_to_string(fixture(name)).expect("committed Blender data");
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["import"]["axis_forward"], "Y", "{name}: file axes kept");
    assert_eq!(v["import"]["axis_up"], "Z", "{name}: file axes kept");
    assert_eq!(v["import"]["global_scale"], 1.0);
    let frames = v["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let joints = f["joints"]
                .as_object()
                .unwrap()
                .iter()
                .map(|(name, j)| {
                    let tail = j.get("tail").map(vec3);
                    (name.clone(), (vec3(&j["head"]), tail))
                })
                .collect();
            (f["frame"].as_u64().unwrap() as usize, joints)
        })
        .collect();
    BlenderPositions {
        frame_count: v["frame_count"].as_u64().expect("frame_count") as usize,
        frames,
    }
}

/// The worst distance between our FK and Blender's, over every joint head and End Site of every
/// frame in `blender`, divided by the skeleton's size.
pub fn worst_against_blender(b: &Bvh, blender: &BlenderPositions) -> (f64, usize) {
    let size = b.size();
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (frame, joints) in &blender.frames {
        let w = b.world(*frame).unwrap();
        assert_eq!(
            joints.len(),
            b.joints().len(),
            "frame {frame}: one bone per joint"
        );
        for (i, j) in b.joints().iter().enumerate() {
            let (head, _) = joints[j.name()];
            worst = worst.max(head.distance(w.positions[i]) / size);
            compared += 1;
        }
        for (k, e) in b.end_sites().iter().enumerate() {
            let name = b.joints()[e.parent()].name();
            let tail = joints[name]
                .1
                .expect("a joint with an End Site is a childless bone");
            worst = worst.max(tail.distance(w.end_sites[k]) / size);
            compared += 1;
        }
    }
    (worst, compared)
}

#[test]
fn cmu_take_agrees_with_blender_on_every_joint() {
    let b = read_fixture("01_01.bvh");
    let blender = blender_positions("01_01.blender.json");
    let frames: Vec<usize> = blender.frames.iter().map(|f| f.0).collect();
    assert!(frames.len() >= 50 && frames[0] == 0 && *frames.last().unwrap() == 2751);
    let (worst, compared) = worst_against_blender(&b, &blender);
    eprintln!("01_01.bvh vs Blender: {compared} points, worst {worst:.3e} × size");
    assert!(worst < 1e-4, "worst {worst} × size");
    assert_eq!(compared, frames.len() * 38);
}

#[test]
fn mixed_orders_roots_and_position_channels_agree_with_blender() {
    let b = read_fixture("mixed.bvh");
    let blender = blender_positions("mixed.blender.json");
    assert_eq!(blender.frames.len(), b.frame_count());
    let (worst, _) = worst_against_blender(&b, &blender);
    eprintln!("mixed.bvh vs Blender: worst {worst:.3e} × size");
    assert!(worst < 1e-4, "worst {worst} × size");
}

#[test]
fn frame_counts_that_differ_from_the_lines_read_every_line_as_blender_does() {
    // extra_line.bvh declares 5 frames and has 6 lines (as MotionBuilder exports do);
    // missing_lines.bvh declares 8 and has 5. Blender reads every line of both.
    for (name, declared, lines) in [("extra_line", 5, 6), ("missing_lines", 8, 5)] {
        let file = rigpose::bvh::read(&fixture(&format!("{name}.bvh"))).unwrap();
        let warnings: Vec<String> = file.warnings.iter().map(|w| w.to_string()).collect();
        assert_eq!(warnings.len(), 1, "{name}: {warnings:?}");
        assert!(
            warnings[0].contains(&format!(
                "{name}.bvh: line 59: `Frames:` declares {declared} frames but {lines} follow"
            )) && warnings[0].ends_with(&format!("reading {lines}")),
            "{warnings:?}"
        );
        let b = file.bvh;
        let blender = blender_positions(&format!("{name}.blender.json"));
        assert_eq!(b.frame_count(), lines, "{name}");
        assert_eq!(blender.frame_count, lines, "{name}: Blender's frame count");
        assert_eq!(blender.frames.len(), lines, "{name}: every frame compared");
        let (worst, compared) = worst_against_blender(&b, &blender);
        eprintln!("{name}.bvh vs Blender: {compared} points, worst {worst:.3e} × size");
        assert!(worst < 1e-4, "{name}: worst {worst} × size");
        // The frames the count covers are mixed.bvh's.
        let mixed = read_fixture("mixed.bvh");
        for f in 0..lines.min(5) {
            assert_eq!(
                b.frame(f).unwrap(),
                mixed.frame(f).unwrap(),
                "{name} frame {f}"
            );
        }
    }
}

/// The elementary rotation about `axis` by `deg` degrees, written out.
fn elementary(axis: Axis, deg: f64) -> DMat3 {
    let (s, c) = deg.to_radians().sin_cos();
    let cols = match axis {
        Axis::X => [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]],
        Axis::Y => [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]],
        Axis::Z => [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
    };
    DMat3::from_cols_array_2d(&cols)
}

/// The course's FK on matrices: Q_i = Q_parent·R_i, p_i = p_parent + Q_parent·l_i.
fn hand_fk(b: &Bvh, row: &[f64]) -> (Vec<DVec3>, Vec<DVec3>) {
    let mut q: Vec<DMat3> = Vec::new();
    let mut p: Vec<DVec3> = Vec::new();
    for j in b.joints() {
        let mut r = DMat3::IDENTITY;
        let mut l = j.offset();
        let mut moved = [false; 3];
        for (k, c) in j.channels().iter().enumerate() {
            let v = row[j.first_channel() + k];
            match c {
                Channel::Rotation(axis) => r *= elementary(*axis, v),
                Channel::Position(axis) => {
                    let a = axis.index();
                    if !moved[a] {
                        moved = [true; 3];
                        l = DVec3::ZERO;
                    }
                    l[a] = v;
                }
            }
        }
        let (qi, pi) = match j.parent() {
            Some(parent) => (q[parent] * r, p[parent] + q[parent] * l),
            None => (r, l),
        };
        q.push(qi);
        p.push(pi);
    }
    let ends = b
        .end_sites()
        .iter()
        .map(|e| p[e.parent()] + q[e.parent()] * e.offset())
        .collect();
    (p, ends)
}

#[test]
fn every_frame_of_the_cmu_take_matches_a_hand_written_fk() {
    for name in ["01_01.bvh", "mixed.bvh"] {
        let b = read_fixture(name);
        let size = b.size();
        let mut worst: f64 = 0.0;
        for f in 0..b.frame_count() {
            let (p, ends) = hand_fk(&b, b.frame(f).unwrap());
            let w = b.world(f).unwrap();
            worst = worst
                .max(super::worst_distance(&p, &w.positions))
                .max(super::worst_distance(&ends, &w.end_sites));
        }
        eprintln!(
            "{name}: hand-written FK, every frame, worst {:.3e} × size",
            worst / size
        );
        assert!(worst < 1e-9 * size, "{name}: {worst}");
    }
}
