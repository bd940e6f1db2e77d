//! Posing through the public API: rotation frames, stretched bones, mirroring and the humanoid
//! defaults of IK, on the sample and on the fixture humanoid (a Rigify export whose joints have
//! non-identity rest rotations).

mod common;

use std::path::Path;

use glam::{Quat, Vec3};
use rigpose::inspect;
use rigpose::{forward_kinematics, load, parse_pose, world_rotation, Pose, PoseEdits, Rig};
use rigpose::{GltfFile, WorldTransforms};

fn sample() -> GltfFile {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb")).unwrap()
}

fn fixture_humanoid() -> GltfFile {
    load(&common::fixture_models().join("humanoid_basic.glb")).unwrap()
}

fn node(rig: &Rig, name: &str) -> usize {
    (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

fn world(rig: &Rig, pose: &Pose) -> WorldTransforms {
    let mut w = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut w);
    w
}

fn posed(rig: &Rig, text: &str) -> Pose {
    PoseEdits::from(parse_pose("p.json", text).unwrap())
        .apply(rig)
        .unwrap()
}

fn degrees(a: Quat, b: Quat) -> f32 {
    a.angle_between(b).to_degrees()
}

#[test]
fn world_set_gives_the_joint_that_world_rotation_whatever_the_edits_of_its_parents() {
    let file = fixture_humanoid();
    let rig = &file.rig;
    let goal = Quat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 0.7).normalize();
    let [x, y, z, w] = goal.to_array();
    // `upper_arm.L` sorts after `hand.L`: its edit still applies first, as it is the parent.
    let pose = posed(
        rig,
        &format!(
            r#"{{ "joints": {{
                "hand.L": {{ "set": {{ "quat": [{x}, {y}, {z}, {w}], "frame": "world" }} }},
                "upper_arm.L": {{ "rotate": {{ "euler_deg": [10, 40, -30] }} }} }} }}"#
        ),
    );
    let got = world_rotation(&world(rig, &pose).matrices[node(rig, "hand.L")]);
    assert!(
        degrees(got, goal) < 0.01,
        "{} degrees off",
        degrees(got, goal)
    );
}

#[test]
fn world_and_parent_rotations_turn_about_those_axes() {
    let file = fixture_humanoid();
    let rig = &file.rig;
    let fore = node(rig, "forearm.L");
    let rest = Pose::rest(&rig.skeleton);
    let before = world_rotation(&world(rig, &rest).matrices[fore]);
    let delta = Quat::from_euler(glam::EulerRot::XYZ, 0.0, 0.0, 30f32.to_radians());
    let pose = posed(
        rig,
        r#"{ "joints": { "forearm.L": { "rotate": { "euler_deg": [0, 0, 30], "frame": "world" } } } }"#,
    );
    let after = world_rotation(&world(rig, &pose).matrices[fore]);
    assert!(degrees(after, delta * before) < 0.01, "world: Q' = ΔR·Q");
    let pose = posed(
        rig,
        r#"{ "joints": { "forearm.L": { "rotate": { "euler_deg": [0, 0, 30], "frame": "parent" } } } }"#,
    );
    let local = pose.locals[fore].rotation;
    let expected = delta * rest.locals[fore].rotation;
    assert!(degrees(local, expected) < 0.01, "parent: R' = ΔR·R");
    let pose = posed(
        rig,
        r#"{ "joints": { "forearm.L": { "rotate": { "euler_deg": [0, 0, 30] } } } }"#,
    );
    let expected = rest.locals[fore].rotation * delta;
    assert!(
        degrees(pose.locals[fore].rotation, expected) < 0.01,
        "local: R' = R·ΔR"
    );
}

#[test]
fn frames_are_checked_and_ik_goals_take_none() {
    let e = parse_pose(
        "p.json",
        r#"{ "joints": { "head": { "set": { "quat": [0, 0, 0, 1], "frame": "global" } } } }"#,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "p.json: joints.\"head\".set: \"frame\" \"global\" must be one of local, parent, world"
    );
    let e = parse_pose(
        "p.json",
        r#"{ "ik": { "targets": [ { "joint": "head", "position": [0, 1, 0], "rotation": { "quat": [0, 0, 0, 1], "frame": "world" } } ] } }"#,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("p.json: ik.targets[0].rotation: \"frame\" belongs to joint edits"),
        "{e}"
    );
}

#[test]
fn inspect_reports_local_rotations_and_bone_directions() {
    let file = sample();
    let rig = &file.rig;
    let pose = posed(
        rig,
        r#"{ "joints": { "upper_arm.L": { "rotate": { "euler_deg": [0, 0, 90] } } } }"#,
    );
    let report = inspect(rig, &pose);
    let joint = |name: &str| {
        report.skins[0]
            .joints
            .iter()
            .find(|j| j.name == name)
            .unwrap()
            .clone()
    };
    let upper = joint("upper_arm.L");
    let local = Quat::from_array(upper.local_rotation);
    assert!(degrees(local, Quat::from_rotation_z(90f32.to_radians())) < 1e-3);
    // The arm now points up: its bone runs to the forearm along +Y.
    let d = Vec3::from(upper.bone_direction.unwrap());
    assert!((d - Vec3::Y).length() < 1e-5, "{d}");
    // The hips' main child is the spine (more joints below it than below a thigh).
    let hips = Vec3::from(joint("hips").bone_direction.unwrap());
    assert!((hips - Vec3::Y).length() < 1e-5, "{hips}");
    assert_eq!(joint("toe.L").bone_direction, None, "a leaf has no bone");
}

#[test]
fn a_stretch_edit_scales_the_bone_to_the_children_and_is_written_as_their_translations() {
    let file = fixture_humanoid();
    let rig = &file.rig;
    let (fore, hand) = (node(rig, "forearm.L"), node(rig, "hand.L"));
    let rest = world(rig, &Pose::rest(&rig.skeleton));
    let pose = posed(rig, r#"{ "joints": { "forearm.L": { "stretch": 1.2 } } }"#);
    let w = world(rig, &pose);
    let length = |w: &WorldTransforms| {
        (Vec3::from(w.matrices[hand].translation) - Vec3::from(w.matrices[fore].translation))
            .length()
    };
    assert!((length(&w) / length(&rest) - 1.2).abs() < 1e-5);
    assert_eq!(
        pose.moved_nodes(&rig.skeleton).collect::<Vec<_>>(),
        vec![hand],
        "only the child's translation changes"
    );
    let (bytes, _) =
        rigpose::posed_bytes(&file, &pose, rigpose::ContainerKind::Glb, false).unwrap();
    let back = rigpose::load_bytes(Path::new("stretched.glb"), bytes).unwrap();
    let w = world(&back.rig, &Pose::rest(&back.rig.skeleton));
    assert!(
        (length(&w) / length(&rest) - 1.2).abs() < 1e-5,
        "written losslessly"
    );
    let e = parse_pose(
        "p.json",
        r#"{ "joints": { "forearm.L": { "stretch": 0 } } }"#,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "p.json: joints.\"forearm.L\".stretch: the stretch ratio 0 must be a finite number > 0"
    );
}
