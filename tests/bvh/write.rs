//! Writing: read → write → read round trips, folding of non-joint nodes, what a BVH cannot hold,
//! and export of glTF rig poses read back by our reader and (committed data) by Blender.
//!
//! The export fixtures `humanoid_export.bvh` and `animation_export.bvh` are the writer's output
//! for poses built here; the tests check the writer still writes exactly them, so Blender's
//! positions for them (`*.blender.json`, from `tools/blender/bvh_roundtrip.py`) still describe
//! today's writer. After a deliberate change of the output, regenerate both with the commands in
//! `tests/fixtures/bvh/SOURCES.md`.

use std::path::Path;

use glam::{DMat4, DVec3, Quat, Vec3};
use rigpose::bvh::{self, Bvh, PositionChannels, RotationOrder, WriteOptions, WrittenBvh};
use rigpose::RawNode;
use rigpose::{forward_kinematics, Pose, Skeleton, Trs, WorldTransforms};
use serde_json::json;

use super::blender::blender_positions;
use super::{fixture, read_fixture, worst_distance};

/// World positions of `nodes` in each pose: the model's FK (world = parent world · T·R·S)
/// written out again in `f64`, so `f32` rounding does not blur a 1e-6 comparison.
fn model_positions(skeleton: &Skeleton, poses: &[Pose], nodes: &[usize]) -> Vec<Vec<DVec3>> {
    poses
        .iter()
        .map(|p| {
            let mut world: Vec<DMat4> = Vec::with_capacity(skeleton.len());
            for (i, t) in p.locals.iter().enumerate() {
                let local = DMat4::from_scale_rotation_translation(
                    t.scale.as_dvec3(),
                    t.rotation.as_dquat(),
                    t.translation.as_dvec3(),
                );
                let w = skeleton
                    .parent(i)
                    .map_or(local, |parent| world[parent] * local);
                world.push(w);
            }
            nodes.iter().map(|&n| world[n].w_axis.truncate()).collect()
        })
        .collect()
}

/// The same positions by rigpose's own (`f32`) forward kinematics.
fn model_positions_f32(skeleton: &Skeleton, poses: &[Pose], nodes: &[usize]) -> Vec<Vec<DVec3>> {
    let mut world = WorldTransforms::new(skeleton);
    poses
        .iter()
        .map(|p| {
            forward_kinematics(skeleton, p, &mut world);
            nodes
                .iter()
                .map(|&n| Vec3::from(world.matrices[n].translation).as_dvec3())
                .collect()
        })
        .collect()
}

/// Reads a written file back and returns the worst joint distance to `expected` per frame.
fn reread_worst(written: &WrittenBvh, expected: &[Vec<DVec3>]) -> f64 {
    let b = super::parse_named(&written.text, "written.bvh");
    assert_eq!(b.frame_count(), expected.len());
    let names: Vec<&str> = b.joints().iter().map(|j| j.name()).collect();
    assert_eq!(names, written.names);
    expected
        .iter()
        .enumerate()
        .map(|(f, e)| worst_distance(&b.world_positions(f).unwrap(), e))
        .fold(0.0, f64::max)
}

#[test]
fn cmu_take_round_trips_through_the_writer_in_every_order() {
    let b = read_fixture("01_01.bvh");
    let s = b.to_skeleton();
    let size = b.size();
    for order in RotationOrder::ALL {
        let step = if order == RotationOrder::ZXY { 1 } else { 50 };
        let frames: Vec<usize> = (0..b.frame_count()).step_by(step).collect();
        let poses: Vec<Pose> = frames.iter().map(|&f| b.pose(&s, f).unwrap()).collect();
        let options = WriteOptions {
            order,
            ..WriteOptions::default()
        };
        let written = bvh::write(
            &s.skeleton,
            &s.joint_nodes,
            &poses,
            b.frame_time(),
            &options,
        )
        .unwrap();
        let back = super::parse_named(&written.text, "written.bvh");
        assert_eq!(back.frame_time(), b.frame_time());
        assert_eq!(back.joints().len(), b.joints().len());
        for (a, j) in back.joints().iter().zip(b.joints()) {
            assert_eq!(a.name(), j.name());
            assert!(a.offset().distance(j.offset()) < 1e-6 * size);
            assert_eq!(a.has_position(), j.parent().is_none());
            assert_eq!(a.rotation_axes(), Some(order.axes()));
        }
        // Against the original file's own FK, not the model's.
        let mut worst: f64 = 0.0;
        for (k, &f) in frames.iter().enumerate() {
            let ours = back.world_positions(k).unwrap();
            worst = worst.max(worst_distance(&ours, &b.world_positions(f).unwrap()));
        }
        eprintln!(
            "01_01.bvh → write {order} ({} frames) → read: worst {:.3e} × size, writer's own check {:.3e} × size",
            frames.len(),
            worst / size,
            written.max_position_error / size
        );
        assert!(worst < 1e-6 * size, "{order}: {worst}");
        assert!(written.max_position_error < 1e-6 * size);
    }
}

#[test]
fn output_is_deterministic_and_shaped_like_cmu_files() {
    let b = read_fixture("mixed.bvh");
    let s = b.to_skeleton();
    let poses: Vec<Pose> = (0..b.frame_count())
        .map(|f| b.pose(&s, f).unwrap())
        .collect();
    let all: Vec<usize> = s.joint_nodes.clone();
    let w1 = bvh::write(&s.skeleton, &all, &poses, 0.04, &WriteOptions::default()).unwrap();
    let w2 = bvh::write(&s.skeleton, &all, &poses, 0.04, &WriteOptions::default()).unwrap();
    assert_eq!(w1.text, w2.text);
    let lines: Vec<&str> = w1.text.lines().collect();
    assert_eq!(
        lines[..4],
        ["HIERARCHY", "ROOT Pelvis", "{", "\tOFFSET 1 2 3"]
    );
    assert_eq!(
        lines[4],
        "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
    );
    assert!(w1.text.contains("\nROOT Prop\n"));
    assert!(w1.text.contains(
        "\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    ));
    assert!(w1.text.contains("MOTION\nFrames: 5\nFrame Time: 0.04\n"));
    // Neck's position channels are not kept (roots only), so the pose is reproduced only where
    // Neck sits at its rest offset: the writer says how far off it is.
    let expected = model_positions(&s.skeleton, &poses, &all);
    let worst = reread_worst(&w1, &expected);
    assert!(
        (worst - w1.max_position_error).abs() < 1e-9,
        "{worst} vs {}",
        w1.max_position_error
    );
    assert!(w1.max_position_error > 0.1 * b.size());
    // With position channels on every joint it is exact.
    let options = WriteOptions {
        position_channels: PositionChannels::All,
        ..WriteOptions::default()
    };
    let exact = bvh::write(&s.skeleton, &all, &poses, 0.04, &options).unwrap();
    let worst = reread_worst(&exact, &expected);
    assert!(worst < 1e-6 * b.size(), "{worst}");
    assert!(exact.max_position_error < 1e-6 * b.size());
}

/// A rig whose joints sit under a rotated, scaled, translated non-joint node, with a non-joint
/// node between two joints: Armature → hips (joint) → socket (not a joint) → thigh (joint) →
/// shin (joint), and hips → tail (joint).
fn folded_rig(armature_scale: Vec3) -> Skeleton {
    let node = |name: &str, children: Vec<usize>, t: Vec3, r: Quat, s: Vec3| RawNode {
        name: name.into(),
        children,
        rest: Trs {
            translation: t,
            rotation: r,
            scale: s,
        },
    };
    Skeleton::build(&[
        node(
            "Armature",
            vec![1],
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            armature_scale,
        ),
        node(
            "hips",
            vec![2, 5],
            Vec3::new(0.0, 0.0, 90.0),
            Quat::from_rotation_z(0.3),
            Vec3::ONE,
        ),
        node(
            "socket",
            vec![3],
            Vec3::new(10.0, 0.0, -5.0),
            Quat::from_rotation_y(0.7),
            Vec3::ONE,
        ),
        node(
            "thigh",
            vec![4],
            Vec3::new(0.0, 0.0, -5.0),
            Quat::from_rotation_x(0.2),
            Vec3::ONE,
        ),
        node(
            "shin",
            vec![],
            Vec3::new(0.0, -2.0, -40.0),
            Quat::IDENTITY,
            Vec3::ONE,
        ),
        node(
            "tail",
            vec![],
            Vec3::new(0.0, -20.0, 0.0),
            Quat::IDENTITY,
            Vec3::ONE,
        ),
    ])
    .unwrap()
}

fn folded_poses(skeleton: &Skeleton) -> Vec<Pose> {
    (0..4)
        .map(|k| {
            let t = k as f32;
            let mut p = Pose::rest(skeleton);
            p.locals[1].translation += Vec3::new(3.0 * t, -t, 2.0);
            p.locals[1].rotation *= Quat::from_euler(glam::EulerRot::XYZ, 0.4 * t, -0.3, 0.2 * t);
            p.locals[3].rotation *= Quat::from_rotation_x(-0.5 * t);
            p.locals[4].rotation *= Quat::from_rotation_z(1.1 * t);
            p.locals[5].rotation *= Quat::from_rotation_y(0.9);
            p
        })
        .collect()
}

#[test]
fn non_joint_nodes_fold_into_offsets_in_scene_space() {
    // The Armature node carries rotation, translation and a uniform scale (as FBX conversions
    // do); the socket between hips and thigh carries its own rotation.
    let s = folded_rig(Vec3::splat(0.01));
    let joints = [1, 3, 4, 5].map(|i| s.from_source(i));
    let poses = folded_poses(&s);
    let written = bvh::write(&s, &joints, &poses, 1.0 / 30.0, &WriteOptions::default()).unwrap();
    let b = super::parse_named(&written.text, "written.bvh");
    let names: Vec<&str> = b.joints().iter().map(|j| j.name()).collect();
    assert_eq!(names, ["hips", "thigh", "shin", "tail"]);
    assert_eq!(b.joints()[1].parent(), Some(0));
    // The rest pose reads back as the glTF rest pose in scene space.
    let rest = model_positions(&s, &[Pose::rest(&s)], &joints);
    assert!(worst_distance(&b.rest_positions(), &rest[0]) < 1e-6 * written.size);
    let expected = model_positions(&s, &poses, &joints);
    let worst = reread_worst(&written, &expected);
    eprintln!("folded rig: worst {:.3e} × size", worst / written.size);
    assert!(worst < 1e-6 * written.size, "{worst}");
    // Leaves get End Sites continuing their bone by half its length.
    let shin = b.find_joint("shin").unwrap();
    let end = b.end_sites().iter().find(|e| e.parent() == shin).unwrap();
    assert!(end.offset().distance(b.joints()[shin].offset() * 0.5) < 1e-6);
}

#[test]
fn what_a_bvh_cannot_hold_is_measured_not_hidden() {
    // A non-uniform scale above the joints shears their rotations: no BVH reproduces that.
    let s = folded_rig(Vec3::new(0.01, 0.03, 0.01));
    let joints = [1, 3, 4, 5].map(|i| s.from_source(i));
    let poses = folded_poses(&s);
    let written = bvh::write(&s, &joints, &poses, 1.0 / 30.0, &WriteOptions::default()).unwrap();
    let worst = reread_worst(&written, &model_positions(&s, &poses, &joints));
    assert!(worst > 1e-3 * written.size);
    assert!((worst - written.max_position_error).abs() < 1e-9 * written.size);

    // Bad input is refused with a reason.
    let rest = [Pose::rest(&s)];
    let opts = WriteOptions::default();
    let msg = |r: Result<WrittenBvh, bvh::WriteError>| r.unwrap_err().to_string();
    assert_eq!(
        msg(bvh::write(&s, &[], &rest, 0.1, &opts)),
        "no joints to write"
    );
    assert_eq!(
        msg(bvh::write(&s, &[9], &rest, 0.1, &opts)),
        "joint 9 is not a node of the skeleton (6 nodes)"
    );
    assert_eq!(
        msg(bvh::write(&s, &[1, 1], &rest, 0.1, &opts)),
        "joint 1 is listed twice"
    );
    assert!(msg(bvh::write(&s, &[1], &rest, 0.0, &opts)).contains("frame time"));
    let mut far = Pose::rest(&s);
    far.locals[1].translation.x = f32::NAN;
    assert!(msg(bvh::write(&s, &[1], &[far], 0.1, &opts)).contains("out of range"));
    // Both joints lie within ±1e10, but the child's offset from its parent does not.
    let node = |name: &str, children: Vec<usize>, x: f32| RawNode {
        name: name.into(),
        children,
        rest: Trs {
            translation: Vec3::new(x, 0.0, 0.0),
            ..Trs::IDENTITY
        },
    };
    let wide = Skeleton::build(&[node("a", vec![1], 9e9), node("b", vec![], -1.8e10)]).unwrap();
    assert_eq!(
        msg(bvh::write(&wide, &[0, 1], &[Pose::rest(&wide)], 0.1, &opts)),
        "the rest pose puts joint `b` out of range (non-finite or beyond ±1e10)"
    );
    let short = Pose::from_locals(vec![]);
    assert_eq!(
        msg(bvh::write(&s, &[1], &[short], 0.1, &opts)),
        "pose 0 has 0 nodes, the skeleton 6"
    );
}

/// The expected positions of an export as JSON for `tools/blender/bvh_roundtrip.py --expected`.
fn expected_json(written: &WrittenBvh, expected: &[Vec<DVec3>]) -> String {
    let frames: Vec<_> = expected
        .iter()
        .enumerate()
        .map(|(f, ps)| {
            let joints: serde_json::Map<String, serde_json::Value> = written
                .names
                .iter()
                .zip(ps)
                .map(|(n, p)| (n.clone(), json!(p.to_array())))
                .collect();
            json!({"frame": f, "joints": joints})
        })
        .collect();
    serde_json::to_string(&json!({"size": written.size, "frames": frames})).unwrap() + "\n"
}

/// Writes `poses` of `rig`'s first skin and checks the file against the glTF poses: read back by
/// our reader, compared byte for byte with the committed fixture, and read back by Blender
/// (committed positions). `RIGPOSE_BLESS_BVH=1` rewrites the fixture and the expected positions
/// (in `target/bvh-export/`) instead.
fn check_export(fixture_name: &str, rig: &rigpose::Rig, poses: &[Pose], frame_time: f64) {
    let joints = &rig.skins[0].joints;
    let written = bvh::write(
        &rig.skeleton,
        joints,
        poses,
        frame_time,
        &WriteOptions::default(),
    )
    .unwrap();
    let expected = model_positions(&rig.skeleton, poses, &written.joints);
    let size = written.size;
    let ours = reread_worst(&written, &expected);
    eprintln!(
        "{fixture_name}: our reader vs glTF pose: worst {:.3e} × size (writer's own check {:.3e})",
        ours / size,
        written.max_position_error / size
    );
    // Not 1e-6: Blender's exporter leaves scale noise on joints (humanoid_basic's thigh.R has
    // scale z = 0.99999714), which shears a rotated child by a few 1e-6 — a shear no BVH holds.
    // The writer measures it: its own figure is the error we find.
    assert!(ours < 1e-5 * size, "{fixture_name}: {ours}");
    assert!((ours - written.max_position_error).abs() < 1e-9 * size);
    let model = model_positions_f32(&rig.skeleton, poses, &written.joints);
    let ours_f32 = reread_worst(&written, &model);
    eprintln!(
        "{fixture_name}: our reader vs rigpose's f32 FK of the pose: worst {:.3e} × size",
        ours_f32 / size
    );
    assert!(ours_f32 < 1e-5 * size);

    let path = fixture(fixture_name);
    if std::env::var_os("RIGPOSE_BLESS_BVH").is_some() {
        std::fs::write(&path, &written.text).unwrap();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bvh-export");
        std::fs::create_dir_all(&dir).unwrap();
        let json = dir.join(fixture_name.replace(".bvh", ".expected.json"));
        std::fs::write(&json, expected_json(&written, &expected)).unwrap();
        eprintln!("wrote {} and {}", path.display(), json.display());
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap();
    assert!(
        committed == written.text,
        "{fixture_name}: the writer's output changed; if deliberate, regenerate it and its \
         Blender positions (tests/fixtures/bvh/SOURCES.md)"
    );

    let blender = blender_positions(&fixture_name.replace(".bvh", ".blender.json"));
    assert_eq!(blender.frames.len(), poses.len());
    let mut worst: f64 = 0.0;
    for (f, joints) in &blender.frames {
        for (k, name) in written.names.iter().enumerate() {
            worst = worst.max(joints[name].0.distance(expected[*f][k]));
        }
    }
    eprintln!(
        "{fixture_name}: Blender vs glTF pose: worst {:.3e} × size",
        worst / size
    );
    assert!(worst < 1e-4 * size, "{fixture_name}: Blender {worst}");
}

fn node(rig: &rigpose::Rig, name: &str) -> usize {
    (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == name)
        .unwrap_or_else(|| panic!("no node {name}"))
}

#[test]
fn humanoid_poses_export_and_read_back_in_ours_and_blender() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
    let file = rigpose::load(&path).unwrap();
    let rig = &file.rig;
    let deg = f32::to_radians;
    let edits: [&[(&str, Quat)]; 2] = [
        &[
            ("upper_arm.L", Quat::from_rotation_z(deg(-60.0))),
            ("forearm.L", Quat::from_rotation_x(deg(45.0))),
            ("thigh.R", Quat::from_rotation_x(deg(-40.0))),
            ("shin.R", Quat::from_rotation_x(deg(70.0))),
            ("spine.001", Quat::from_rotation_y(deg(20.0))),
        ],
        &[
            (
                "upper_arm.R",
                Quat::from_euler(glam::EulerRot::XYZ, deg(30.0), deg(-20.0), deg(75.0)),
            ),
            ("hand.R", Quat::from_rotation_x(deg(-50.0))),
            ("thigh.L", Quat::from_rotation_x(deg(60.0))),
            ("foot.L", Quat::from_rotation_x(deg(-30.0))),
            ("spine.004", Quat::from_rotation_z(deg(-15.0))),
            ("spine", Quat::from_rotation_y(deg(90.0))),
        ],
    ];
    let mut poses = vec![Pose::rest(&rig.skeleton)];
    for (k, set) in edits.iter().enumerate() {
        let mut p = Pose::rest(&rig.skeleton);
        for (name, q) in set.iter() {
            let n = node(rig, name);
            p.locals[n].rotation = (p.locals[n].rotation * *q).normalize();
        }
        let root = node(rig, "spine");
        p.locals[root].translation += Vec3::new(0.1, -0.05 * k as f32, 0.2);
        poses.push(p);
    }
    check_export("humanoid_export.bvh", rig, &poses, 1.0 / 24.0);
}

#[test]
fn an_fbx_conversion_with_two_roots_under_a_scaled_armature_exports_its_clip() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/models/animation_with_skeleton.glb");
    let file = rigpose::load(&path).unwrap();
    let rig = &file.rig;
    let clip = &rig.animations[0];
    let frames = 8;
    let poses: Vec<Pose> = (0..frames)
        .map(|k| {
            let mut p = Pose::rest(&rig.skeleton);
            clip.sample_into(clip.duration() * k as f32 / (frames - 1) as f32, &mut p)
                .unwrap();
            p
        })
        .collect();
    let written = bvh::write(
        &rig.skeleton,
        &rig.skins[0].joints,
        &poses[..1],
        0.1,
        &WriteOptions::default(),
    )
    .unwrap();
    let b: Bvh = super::parse_named(&written.text, "x.bvh");
    assert_eq!(b.roots().count(), 2);
    check_export(
        "animation_export.bvh",
        rig,
        &poses,
        clip.duration() as f64 / (frames - 1) as f64,
    );
}
