//! Reading: the CMU take, mixed channel orders, End Sites, several roots, 3-channel roots,
//! position channels on non-roots, line-break and whitespace styles, the model conversion and
//! the inspect summary.

use glam::{DQuat, DVec3, Vec3};
use rigpose::bvh::{Axis, Channel};
use rigpose::{forward_kinematics, WorldTransforms};

use super::{parse, read_fixture, worst_distance};

#[test]
fn cmu_take_has_its_skeleton_and_every_frame() {
    let b = read_fixture("01_01.bvh");
    assert_eq!(b.joints().len(), 31);
    assert_eq!(b.end_sites().len(), 7);
    assert_eq!(b.channel_count(), 96);
    assert_eq!(b.frame_count(), 2752);
    assert_eq!(b.frame_time(), 0.0083333);
    assert!((b.duration() - 2751.0 * 0.0083333).abs() < 1e-9);
    let hips = &b.joints()[0];
    assert_eq!(hips.name(), "Hips");
    assert_eq!(hips.parent(), None);
    assert!(hips.has_position());
    assert_eq!(hips.rotation_axes(), Some([Axis::Z, Axis::Y, Axis::X]));
    assert_eq!(
        hips.channels()[..3],
        [
            Channel::Position(Axis::X),
            Channel::Position(Axis::Y),
            Channel::Position(Axis::Z)
        ]
    );
    let left_up_leg = b.find_joint("LeftUpLeg").unwrap();
    let j = &b.joints()[left_up_leg];
    assert_eq!(b.joints()[j.parent().unwrap()].name(), "LHipJoint");
    assert_eq!(j.offset(), DVec3::new(1.36306, -1.79463, 0.83929));
    assert_eq!(j.first_channel(), 9);
    // The first and last values of the motion, as written.
    assert_eq!(b.frame(0).unwrap()[..3], [9.3722, 17.8693, -17.3198]);
    assert_eq!(*b.frame(2751).unwrap().last().unwrap(), -0.9244);
    assert!(b.frame(2752).is_err());
    let toe = b.find_joint("LeftToeBase").unwrap();
    let end = b.end_sites().iter().find(|e| e.parent() == toe).unwrap();
    assert_eq!(end.offset(), DVec3::new(0.0, 0.0, 1.18966));
}

#[test]
fn mixed_orders_several_roots_and_three_channel_roots() {
    let b = read_fixture("mixed.bvh");
    let names: Vec<&str> = b.joints().iter().map(|j| j.name()).collect();
    assert_eq!(
        names,
        ["Pelvis", "Spine", "Neck", "Arm", "Hand", "Leg", "Prop", "Tip"]
    );
    assert_eq!(b.roots().collect::<Vec<_>>(), [0, 6]);
    let order = |name: &str| b.joints()[b.find_joint(name).unwrap()].rotation_axes();
    use Axis::*;
    assert_eq!(order("Pelvis"), Some([Z, X, Y]));
    assert_eq!(order("Spine"), Some([X, Y, Z]));
    assert_eq!(order("Neck"), Some([Y, Z, X]));
    assert_eq!(order("Leg"), Some([Y, Z, X]));
    assert_eq!(order("Tip"), Some([X, Z, Y]));
    let neck = &b.joints()[2];
    assert!(neck.has_position());
    assert!(!b.joints()[6].has_position());
    let parents: Vec<usize> = b.end_sites().iter().map(|e| e.parent()).collect();
    assert_eq!(parents, [2, 4, 5, 7]);

    for f in 0..b.frame_count() {
        let w = b.world(f).unwrap();
        let row = b.frame(f).unwrap();
        // A 3-channel root stays at its OFFSET and turns by its own channels only.
        assert_eq!(w.positions[6], DVec3::new(10.0, 0.0, -4.0));
        let prop =
            Axis::Z.rotation(row[24]) * Axis::Y.rotation(row[25]) * Axis::X.rotation(row[26]);
        assert!(w.rotations[6].dot(prop).abs() > 1.0 - 1e-12);
        // A root with position channels sits at them; a non-root's position channels replace
        // its OFFSET: Neck = Spine + Q_spine·(its channels).
        assert_eq!(w.positions[0], DVec3::new(row[0], row[1], row[2]));
        let neck_t = DVec3::new(row[10], row[12], row[14]);
        let expected = w.positions[1] + w.rotations[1] * neck_t;
        assert!(w.positions[2].distance(expected) < 1e-12);
    }
}

#[test]
fn crlf_tabs_lone_cr_and_extra_whitespace_read_the_same() {
    let text = std::fs::read_to_string(super::fixture("mixed.bvh")).unwrap();
    let reference = parse(&text);
    let crlf = text.replace('\n', "\r\n");
    let spaced = text
        .replace('\t', " \t  ")
        .replace(' ', " \t ")
        .replace('\n', "  \n\n");
    let old_mac = text.replace('\n', "\r");
    let bom = format!("\u{feff}{}", crlf.replace('\t', "        "));
    for variant in [crlf, spaced, old_mac, bom] {
        assert_eq!(parse(&variant), reference);
    }
}

#[test]
fn lenient_spellings_real_exporters_write() {
    // Lower-case keywords, braces on the name's line, a name of two words, a named End Site,
    // labels and values glued or split, numbers as exporters print them.
    let text =
        "hierarchy\nroot My Hips {\n offset 0 0 0\n channels 6 xposition YPOSITION Zposition \
                Zrotation Yrotation Xrotation\n End Site tip{ OFFSET .5 -0 1e-5 }\n}\nmotion\n\
                Frames:2\nFrame   Time:.0083333\n1 2 3 0 0 0\n\n-0 +1.5E1 3. -.5 5 6\n";
    let b = parse(text);
    assert_eq!(b.joints()[0].name(), "My_Hips");
    assert_eq!(b.end_sites()[0].offset(), DVec3::new(0.5, 0.0, 1e-5));
    assert_eq!(b.frame_count(), 2);
    assert_eq!(b.frame_time(), 0.0083333);
    assert_eq!(b.frame(1).unwrap(), [0.0, 15.0, 3.0, -0.5, 5.0, 6.0]);
    let split = "HIERARCHY ROOT a { OFFSET 1 2 3 CHANNELS 0 } MOTION Frames : 0 Frame Time : 0.1";
    let b = parse(split);
    assert_eq!(b.frame_count(), 0);
    assert_eq!(b.channel_count(), 0);
    assert_eq!(b.rest_positions(), [DVec3::new(1.0, 2.0, 3.0)]);
}

#[test]
fn joints_with_only_positions_or_no_channels() {
    let text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
                JOINT slider\n{\nOFFSET 1 0 0\nCHANNELS 3 Xposition Yposition Zposition\n\
                JOINT fixed\n{\nOFFSET 0 2 0\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 0 1\n}\n}\n}\n}\n\
                MOTION\nFrames: 1\nFrame Time: 0.5\n90 0 0 3 0 0\n";
    let b = parse(text);
    let w = b.world(0).unwrap();
    // r turns 90° about z: x → y, y → -x.
    let expected = [
        DVec3::ZERO,
        DVec3::new(0.0, 3.0, 0.0),
        DVec3::new(-2.0, 3.0, 0.0),
    ];
    assert!(worst_distance(&w.positions, &expected) < 1e-12);
    assert!(w.end_sites[0].distance(DVec3::new(-2.0, 3.0, 1.0)) < 1e-12);
    assert!(w.rotations[2].dot(DQuat::from_rotation_z(90f64.to_radians())) > 1.0 - 1e-12);
}

#[test]
fn model_skeleton_and_poses_give_the_same_positions() {
    for name in ["mixed.bvh", "01_01.bvh"] {
        let b = read_fixture(name);
        let s = b.to_skeleton();
        assert_eq!(s.skeleton.len(), b.joints().len() + b.end_sites().len());
        for (i, &node) in s.joint_nodes.iter().enumerate() {
            assert_eq!(s.skeleton.name(node), b.joints()[i].name());
            let parent = b.joints()[i].parent().map(|p| s.joint_nodes[p]);
            assert_eq!(s.skeleton.parent(node), parent);
        }
        for (k, &node) in s.end_site_nodes.iter().enumerate() {
            let parent = s.joint_nodes[b.end_sites()[k].parent()];
            assert_eq!(s.skeleton.parent(node), Some(parent));
            assert!(s.skeleton.name(node).ends_with("_end"));
        }
        let size = b.size();
        let mut world = WorldTransforms::new(&s.skeleton);
        for f in (0..b.frame_count()).step_by(97) {
            let bw = b.world(f).unwrap();
            forward_kinematics(&s.skeleton, &b.pose(&s, f).unwrap(), &mut world);
            let model: Vec<DVec3> = s
                .joint_nodes
                .iter()
                .chain(&s.end_site_nodes)
                .map(|&n| Vec3::from(world.matrices[n].translation).as_dvec3())
                .collect();
            let ours: Vec<DVec3> = bw.positions.iter().chain(&bw.end_sites).copied().collect();
            let worst = worst_distance(&model, &ours);
            assert!(worst < 1e-5 * size, "{name} frame {f}: {worst}");
        }
    }
}

#[test]
fn summary_serialises_to_the_inspect_json_shape() {
    let b = read_fixture("mixed.bvh");
    let s = b.summary(3).unwrap();
    let v = serde_json::to_value(&s).unwrap();
    assert_eq!(v["frames"], 5);
    assert_eq!(v["frame_time"], 0.04);
    assert_eq!(v["frame"], 3);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 8);
    assert_eq!(joints[0]["name"], "Pelvis");
    assert!(joints[0]["parent"].is_null());
    assert_eq!(joints[2]["parent"], "Spine");
    assert_eq!(joints[1]["offset"], serde_json::json!([0.0, 5.0, 0.0]));
    assert_eq!(
        joints[1]["channels"],
        serde_json::json!(["Xrotation", "Yrotation", "Zrotation"])
    );
    let w = b.world(3).unwrap();
    for (j, p) in joints.iter().zip(&w.positions) {
        let got: Vec<f64> = serde_json::from_value(j["world_position"].clone()).unwrap();
        assert_eq!(got, p.to_array());
    }
    assert_eq!(v["end_sites"][0]["parent"], "Neck");
    assert!(b.summary(5).is_err());
    let text = b.summary(5).unwrap_err().to_string();
    assert_eq!(
        text,
        "frame 5 does not exist: the motion has 5 frames (0 to 4)"
    );
}
