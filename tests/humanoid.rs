//! The humanoid map on real rigs: a Rigify export from Blender, the project's sample, and the
//! non-humanoid assimp rigs (which must not be taken for humanoids).

use std::path::Path;

use rigpose::humanoid::{HumanBone, HumanoidMap, JointTree, MapSource};
use rigpose::load;

fn map_of(path: &str) -> (JointTree, HumanoidMap) {
    let file = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap();
    let tree = JointTree::from_skin(&file.rig, 0);
    let map = HumanoidMap::detect(&tree);
    (tree, map)
}

fn name(tree: &JointTree, map: &HumanoidMap, bone: HumanBone) -> Option<String> {
    let id = map.get(bone)?;
    let i = tree.ids.iter().position(|&x| x == id)?;
    Some(tree.names[i].clone())
}

#[test]
fn the_rigify_export_maps_every_required_bone() {
    let (tree, map) = map_of("tests/fixtures/models/humanoid_basic.glb");
    let want = [
        (HumanBone::Hips, "spine"),
        (HumanBone::Spine, "spine.001"),
        (HumanBone::Chest, "spine.002"),
        (HumanBone::UpperChest, "spine.003"),
        (HumanBone::Neck, "spine.004"),
        (HumanBone::Head, "spine.006"),
        (HumanBone::LeftShoulder, "shoulder.L"),
        (HumanBone::LeftUpperArm, "upper_arm.L"),
        (HumanBone::LeftLowerArm, "forearm.L"),
        (HumanBone::LeftHand, "hand.L"),
        (HumanBone::RightUpperArm, "upper_arm.R"),
        (HumanBone::RightLowerArm, "forearm.R"),
        (HumanBone::RightHand, "hand.R"),
        (HumanBone::LeftUpperLeg, "thigh.L"),
        (HumanBone::LeftLowerLeg, "shin.L"),
        (HumanBone::LeftFoot, "foot.L"),
        (HumanBone::LeftToes, "toe.L"),
        (HumanBone::RightUpperLeg, "thigh.R"),
        (HumanBone::RightLowerLeg, "shin.R"),
        (HumanBone::RightFoot, "foot.R"),
    ];
    for (bone, joint) in want {
        assert_eq!(name(&tree, &map, bone).as_deref(), Some(joint), "{bone}");
    }
    assert!(map.missing_required().is_empty());
    assert_eq!(map.source(), MapSource::Names);
}

#[test]
fn the_sample_maps_by_names_and_by_shape_alike() {
    let (tree, map) = map_of("samples/humanoid.glb");
    assert!(
        map.missing_required().is_empty(),
        "{:?}",
        map.missing_required()
    );
    assert_eq!(name(&tree, &map, HumanBone::Hips).as_deref(), Some("hips"));
    assert_eq!(
        name(&tree, &map, HumanBone::UpperChest).as_deref(),
        Some("upper_chest")
    );
    assert_eq!(
        name(&tree, &map, HumanBone::LeftToes).as_deref(),
        Some("toe.L")
    );
    // The same skeleton with its names scrambled: symmetry alone finds the same required bones.
    let mut blind = tree.clone();
    for (i, n) in blind.names.iter_mut().enumerate() {
        *n = format!("Bone.{i:03}");
    }
    let by_shape = HumanoidMap::detect(&blind);
    assert_eq!(by_shape.source(), MapSource::Shape);
    let mut compared = 0;
    for &bone in HumanBone::ALL.iter().filter(|b| b.required()) {
        assert_eq!(by_shape.get(bone), map.get(bone), "{bone}");
        assert!(by_shape.is_guessed(bone), "{bone} is reported as guessed");
        compared += 1;
    }
    assert_eq!(compared, 15);
}

#[test]
fn rigs_that_are_not_humanoids_map_no_limbs() {
    for path in [
        "tests/fixtures/models/Testwuson.glb",
        "tests/fixtures/models/huesitos.glb",
        "tests/fixtures/models/animation_with_skeleton.glb",
        "tests/fixtures/models/simple_skin.gltf",
    ] {
        let (_, map) = map_of(path);
        let limbs = [
            HumanBone::LeftUpperArm,
            HumanBone::LeftUpperLeg,
            HumanBone::LeftHand,
        ];
        assert!(
            limbs.iter().all(|&b| map.get(b).is_none()),
            "{path}: {:?}",
            map.iter().collect::<Vec<_>>()
        );
    }
}

#[test]
fn cmu_mocap_names_map_every_required_bone() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bvh/01_01.bvh");
    let bvh = rigpose::bvh::read(&path).unwrap();
    let tree = JointTree::from_bvh(&bvh);
    let map = HumanoidMap::detect(&tree);
    let want = [
        (HumanBone::Hips, "Hips"),
        (HumanBone::Spine, "LowerBack"),
        (HumanBone::Chest, "Spine"),
        (HumanBone::UpperChest, "Spine1"),
        (HumanBone::Neck, "Neck"),
        (HumanBone::Head, "Head"),
        (HumanBone::LeftShoulder, "LeftShoulder"),
        (HumanBone::LeftUpperArm, "LeftArm"),
        (HumanBone::LeftLowerArm, "LeftForeArm"),
        (HumanBone::LeftHand, "LeftHand"),
        (HumanBone::RightHand, "RightHand"),
        (HumanBone::LeftUpperLeg, "LeftUpLeg"),
        (HumanBone::LeftLowerLeg, "LeftLeg"),
        (HumanBone::LeftFoot, "LeftFoot"),
        (HumanBone::LeftToes, "LeftToeBase"),
        (HumanBone::RightUpperLeg, "RightUpLeg"),
        (HumanBone::RightLowerLeg, "RightLeg"),
        (HumanBone::RightFoot, "RightFoot"),
    ];
    for (bone, joint) in want {
        assert_eq!(name(&tree, &map, bone).as_deref(), Some(joint), "{bone}");
    }
    assert!(map.missing_required().is_empty());
}
