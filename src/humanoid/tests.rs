//! Detection on synthetic humanoids named after each convention users' rigs ship with, and on
//! the same skeleton with meaningless names (shape only).

use glam::Vec3;

use super::*;

/// Logical joints of a test humanoid: (key, parent key, rest position of the left/centre side).
/// T-pose, Y up, facing +Z, its left is +X. Right-side joints mirror `l_` keys.
const LAYOUT: &[(&str, &str, [f32; 3])] = &[
    ("root", "", [0.0, 0.0, 0.0]),
    ("hips", "root", [0.0, 1.0, 0.0]),
    ("spine", "hips", [0.0, 1.1, 0.0]),
    ("chest", "spine", [0.0, 1.25, 0.0]),
    ("upperChest", "chest", [0.0, 1.4, 0.0]),
    ("neck", "upperChest", [0.0, 1.55, 0.0]),
    ("head", "neck", [0.0, 1.65, 0.0]),
    ("headEnd", "head", [0.0, 1.85, 0.0]),
    ("l_shoulder", "upperChest", [0.05, 1.5, 0.0]),
    ("l_upperArm", "l_shoulder", [0.18, 1.5, 0.0]),
    ("l_armTwist", "l_upperArm", [0.3, 1.5, 0.0]),
    ("l_lowerArm", "l_upperArm", [0.45, 1.5, 0.0]),
    ("l_hand", "l_lowerArm", [0.7, 1.5, 0.0]),
    ("l_thumb1", "l_hand", [0.72, 1.48, 0.03]),
    ("l_thumb2", "l_thumb1", [0.75, 1.47, 0.05]),
    ("l_thumb3", "l_thumb2", [0.78, 1.46, 0.07]),
    ("l_index1", "l_hand", [0.78, 1.5, 0.02]),
    ("l_index2", "l_index1", [0.82, 1.5, 0.02]),
    ("l_index3", "l_index2", [0.85, 1.5, 0.02]),
    ("l_upperLeg", "hips", [0.1, 0.95, 0.0]),
    ("l_lowerLeg", "l_upperLeg", [0.1, 0.5, 0.0]),
    ("l_foot", "l_lowerLeg", [0.1, 0.08, 0.0]),
    ("l_toes", "l_foot", [0.1, 0.0, 0.12]),
];

/// Builds a tree from `names` (logical key → joint name; `{}` in a name is replaced by the
/// side's word from `sides`). Logical joints without a name are left out, their children
/// attached to the nearest named ancestor; `reparent` moves a logical joint under another.
fn humanoid(names: &[(&str, &str)], sides: (&str, &str), reparent: &[(&str, &str)]) -> JointTree {
    let mut keys: Vec<String> = Vec::new();
    let mut parents_key: Vec<String> = Vec::new();
    let mut positions: Vec<Vec3> = Vec::new();
    for &(key, parent, pos) in LAYOUT {
        let parent = reparent
            .iter()
            .find(|(k, _)| *k == key.trim_start_matches("l_"))
            .map(|(_, p)| p.to_string())
            .unwrap_or_else(|| parent.to_string());
        if let Some(base) = key.strip_prefix("l_") {
            for (prefix, mirror) in [("l_", 1.0), ("r_", -1.0)] {
                keys.push(format!("{prefix}{base}"));
                let p = if let Some(rest) = parent.strip_prefix("l_") {
                    format!("{prefix}{rest}")
                } else if LAYOUT.iter().any(|(k, _, _)| *k == format!("l_{parent}")) {
                    format!("{prefix}{parent}")
                } else {
                    parent.clone()
                };
                parents_key.push(p);
                positions.push(Vec3::new(pos[0] * mirror, pos[1], pos[2]));
            }
        } else {
            keys.push(key.to_string());
            parents_key.push(parent);
            positions.push(Vec3::from(pos));
        }
    }
    let name_of = |key: &str| -> Option<String> {
        let (side, base) = match key.split_once('_') {
            Some(("l", b)) => (Some(sides.0), b),
            Some(("r", b)) => (Some(sides.1), b),
            _ => (None, key),
        };
        let template = names.iter().find(|(k, _)| *k == base)?.1;
        Some(match side {
            Some(s) => template.replace("{}", s),
            None => template.to_string(),
        })
    };
    let mut tree = JointTree {
        ids: Vec::new(),
        names: Vec::new(),
        parents: Vec::new(),
        rest_positions: Vec::new(),
    };
    let mut index_of: std::collections::HashMap<String, usize> = Default::default();
    for (k, key) in keys.iter().enumerate() {
        let Some(name) = name_of(key) else { continue };
        // Nearest named ancestor.
        let mut p = parents_key[k].clone();
        let parent = loop {
            if p.is_empty() {
                break None;
            }
            if let Some(&i) = index_of.get(&p) {
                break Some(i);
            }
            let pk = keys.iter().position(|x| *x == p).unwrap();
            p = parents_key[pk].clone();
        };
        index_of.insert(key.clone(), tree.names.len());
        tree.ids.push(100 + tree.names.len());
        tree.names.push(name);
        tree.parents.push(parent);
        tree.rest_positions.push(positions[k]);
    }
    tree
}

/// The name each required bone must get, by logical key.
fn expect(tree: &JointTree, map: &HumanoidMap, names: &[(&str, &str)], sides: (&str, &str)) {
    let required = [
        ("hips", HumanBone::Hips, None),
        ("spine", HumanBone::Spine, None),
        ("head", HumanBone::Head, None),
        ("upperArm", HumanBone::LeftUpperArm, Some(sides.0)),
        ("lowerArm", HumanBone::LeftLowerArm, Some(sides.0)),
        ("hand", HumanBone::LeftHand, Some(sides.0)),
        ("upperArm", HumanBone::RightUpperArm, Some(sides.1)),
        ("lowerArm", HumanBone::RightLowerArm, Some(sides.1)),
        ("hand", HumanBone::RightHand, Some(sides.1)),
        ("upperLeg", HumanBone::LeftUpperLeg, Some(sides.0)),
        ("lowerLeg", HumanBone::LeftLowerLeg, Some(sides.0)),
        ("foot", HumanBone::LeftFoot, Some(sides.0)),
        ("upperLeg", HumanBone::RightUpperLeg, Some(sides.1)),
        ("lowerLeg", HumanBone::RightLowerLeg, Some(sides.1)),
        ("foot", HumanBone::RightFoot, Some(sides.1)),
    ];
    let mut checked = 0;
    for (key, bone, side) in required {
        let template = names.iter().find(|(k, _)| *k == key).unwrap().1;
        let want = side.map_or(template.to_string(), |s| template.replace("{}", s));
        let got = map
            .get(bone)
            .and_then(|id| tree.ids.iter().position(|&x| x == id))
            .map(|i| tree.names[i].as_str());
        assert_eq!(got, Some(want.as_str()), "{bone} in {:?}", tree.names);
        checked += 1;
    }
    assert_eq!(checked, 15);
    assert!(map.missing_required().is_empty());
}

fn check(names: &[(&str, &str)], sides: (&str, &str), reparent: &[(&str, &str)]) -> HumanoidMap {
    let tree = humanoid(names, sides, reparent);
    let map = HumanoidMap::detect(&tree);
    expect(&tree, &map, names, sides);
    map
}

#[test]
fn mixamo_names_with_and_without_prefix() {
    for prefix in ["mixamorig:", "mixamorig1:", ""] {
        let n = |s: &str| format!("{prefix}{s}");
        let owned: Vec<(&str, String)> = vec![
            ("hips", n("Hips")),
            ("spine", n("Spine")),
            ("chest", n("Spine1")),
            ("upperChest", n("Spine2")),
            ("neck", n("Neck")),
            ("head", n("Head")),
            ("headEnd", n("HeadTop_End")),
            ("shoulder", n("{}Shoulder")),
            ("upperArm", n("{}Arm")),
            ("lowerArm", n("{}ForeArm")),
            ("hand", n("{}Hand")),
            ("thumb1", n("{}HandThumb1")),
            ("thumb2", n("{}HandThumb2")),
            ("thumb3", n("{}HandThumb3")),
            ("index1", n("{}HandIndex1")),
            ("index2", n("{}HandIndex2")),
            ("index3", n("{}HandIndex3")),
            ("upperLeg", n("{}UpLeg")),
            ("lowerLeg", n("{}Leg")),
            ("foot", n("{}Foot")),
            ("toes", n("{}ToeBase")),
        ];
        let names: Vec<(&str, &str)> = owned.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let map = check(&names, ("Left", "Right"), &[]);
        assert_eq!(map.source(), MapSource::Names);
        for b in [
            HumanBone::Chest,
            HumanBone::UpperChest,
            HumanBone::Neck,
            HumanBone::LeftShoulder,
            HumanBone::LeftToes,
            HumanBone::RightThumbDistal,
            HumanBone::LeftIndexIntermediate,
        ] {
            assert!(map.get(b).is_some(), "{b} missing");
        }
        // Only the spine chain's middle bones are settled by structure.
        let guessed: Vec<HumanBone> = map.guessed().collect();
        assert!(guessed.is_empty(), "{guessed:?}");
    }
}

#[test]
fn unreal_vroid_biped_daz_cc_assimp_and_cmu_names() {
    // Unreal: pelvis, spine_01..03, twist bones that must not be taken for limbs.
    check(
        &[
            ("root", "root"),
            ("hips", "pelvis"),
            ("spine", "spine_01"),
            ("chest", "spine_02"),
            ("upperChest", "spine_03"),
            ("neck", "neck_01"),
            ("head", "head"),
            ("shoulder", "clavicle_{}"),
            ("upperArm", "upperarm_{}"),
            ("armTwist", "upperarm_twist_01_{}"),
            ("lowerArm", "lowerarm_{}"),
            ("hand", "hand_{}"),
            ("thumb1", "thumb_01_{}"),
            ("upperLeg", "thigh_{}"),
            ("lowerLeg", "calf_{}"),
            ("foot", "foot_{}"),
            ("toes", "ball_{}"),
        ],
        ("l", "r"),
        &[],
    );
    check(
        &[
            ("hips", "J_Bip_C_Hips"),
            ("spine", "J_Bip_C_Spine"),
            ("chest", "J_Bip_C_Chest"),
            ("upperChest", "J_Bip_C_UpperChest"),
            ("neck", "J_Bip_C_Neck"),
            ("head", "J_Bip_C_Head"),
            ("shoulder", "J_Bip_{}_Shoulder"),
            ("upperArm", "J_Bip_{}_UpperArm"),
            ("lowerArm", "J_Bip_{}_LowerArm"),
            ("hand", "J_Bip_{}_Hand"),
            ("upperLeg", "J_Bip_{}_UpperLeg"),
            ("lowerLeg", "J_Bip_{}_LowerLeg"),
            ("foot", "J_Bip_{}_Foot"),
            ("toes", "J_Bip_{}_ToeBase"),
        ],
        ("L", "R"),
        &[],
    );
    // 3ds Max Biped hangs the clavicles from the neck.
    let biped = check(
        &[
            ("root", "Bip01"),
            ("hips", "Bip01 Pelvis"),
            ("spine", "Bip01 Spine"),
            ("chest", "Bip01 Spine1"),
            ("neck", "Bip01 Neck"),
            ("head", "Bip01 Head"),
            ("headEnd", "Bip01 HeadNub"),
            ("shoulder", "Bip01 {} Clavicle"),
            ("upperArm", "Bip01 {} UpperArm"),
            ("lowerArm", "Bip01 {} Forearm"),
            ("hand", "Bip01 {} Hand"),
            ("upperLeg", "Bip01 {} Thigh"),
            ("lowerLeg", "Bip01 {} Calf"),
            ("foot", "Bip01 {} Foot"),
            ("toes", "Bip01 {} Toe0"),
        ],
        ("L", "R"),
        &[("shoulder", "neck")],
    );
    assert!(biped.get(HumanBone::Neck).is_some());
    check(
        &[
            ("hips", "hip"),
            ("spine", "abdomenLower"),
            ("chest", "chestLower"),
            ("neck", "neckLower"),
            ("head", "head"),
            ("shoulder", "{}Collar"),
            ("upperArm", "{}ShldrBend"),
            ("armTwist", "{}ShldrTwist"),
            ("lowerArm", "{}ForearmBend"),
            ("hand", "{}Hand"),
            ("upperLeg", "{}ThighBend"),
            ("lowerLeg", "{}Shin"),
            ("foot", "{}Foot"),
            ("toes", "{}Toe"),
        ],
        ("l", "r"),
        &[],
    );
    check(
        &[
            ("root", "CC_Base_BoneRoot"),
            ("hips", "CC_Base_Hip"),
            ("spine", "CC_Base_Waist"),
            ("chest", "CC_Base_Spine01"),
            ("upperChest", "CC_Base_Spine02"),
            ("neck", "CC_Base_NeckTwist01"),
            ("head", "CC_Base_Head"),
            ("shoulder", "CC_Base_{}_Clavicle"),
            ("upperArm", "CC_Base_{}_Upperarm"),
            ("lowerArm", "CC_Base_{}_Forearm"),
            ("hand", "CC_Base_{}_Hand"),
            ("upperLeg", "CC_Base_{}_Thigh"),
            ("lowerLeg", "CC_Base_{}_Calf"),
            ("foot", "CC_Base_{}_Foot"),
            ("toes", "CC_Base_{}_ToeBase"),
        ],
        ("L", "R"),
        &[],
    );
    check(
        &[
            ("hips", "B_Pelvis"),
            ("spine", "B_Spine"),
            ("chest", "B_Spine1"),
            ("neck", "B_Neck"),
            ("head", "B_Head"),
            ("shoulder", "B_Clavicle_{}"),
            ("upperArm", "B_UpperArm_{}"),
            ("lowerArm", "B_Forearm_{}"),
            ("hand", "B_Hand_{}"),
            ("upperLeg", "B_Thigh_{}"),
            ("lowerLeg", "B_Calf_{}"),
            ("foot", "B_Foot_{}"),
        ],
        ("Left", "Right"),
        &[],
    );
    // CMU BVH: zero-length hip joints between the hips and the legs.
    check(
        &[
            ("hips", "Hips"),
            ("spine", "LowerBack"),
            ("chest", "Spine"),
            ("upperChest", "Spine1"),
            ("neck", "Neck"),
            ("head", "Head"),
            ("shoulder", "{}Shoulder"),
            ("upperArm", "{}Arm"),
            ("lowerArm", "{}ForeArm"),
            ("hand", "{}Hand"),
            ("thumb1", "{}Thumb"),
            ("upperLeg", "{}UpLeg"),
            ("lowerLeg", "{}Leg"),
            ("foot", "{}Foot"),
            ("toes", "{}ToeBase"),
        ],
        ("Left", "Right"),
        &[],
    );
}

#[test]
fn rigify_calls_its_hips_spine_and_structure_settles_it() {
    let names = [
        ("hips", "spine"),
        ("spine", "spine.001"),
        ("chest", "spine.002"),
        ("upperChest", "spine.003"),
        ("neck", "spine.004"),
        ("head", "spine.006"),
        ("shoulder", "shoulder.{}"),
        ("upperArm", "upper_arm.{}"),
        ("lowerArm", "forearm.{}"),
        ("hand", "hand.{}"),
        ("index1", "f_index.01.{}"),
        ("index2", "f_index.02.{}"),
        ("index3", "f_index.03.{}"),
        ("upperLeg", "thigh.{}"),
        ("lowerLeg", "shin.{}"),
        ("foot", "foot.{}"),
        ("toes", "toe.{}"),
    ];
    let map = check(&names, ("L", "R"), &[]);
    let guessed: Vec<HumanBone> = map.guessed().collect();
    assert_eq!(
        guessed,
        [HumanBone::Hips, HumanBone::Neck, HumanBone::Head],
        "the hips, neck and head have no telling names"
    );
    // DEF- deform bones with a split upper arm (`DEF-upper_arm.L.001` below `DEF-upper_arm.L`).
    let def = [
        ("hips", "DEF-spine"),
        ("spine", "DEF-spine.001"),
        ("chest", "DEF-spine.002"),
        ("upperChest", "DEF-spine.003"),
        ("neck", "DEF-spine.004"),
        ("head", "DEF-spine.006"),
        ("shoulder", "DEF-shoulder.{}"),
        ("upperArm", "DEF-upper_arm.{}"),
        ("armTwist", "DEF-upper_arm.{}.001"),
        ("lowerArm", "DEF-forearm.{}"),
        ("hand", "DEF-hand.{}"),
        ("upperLeg", "DEF-thigh.{}"),
        ("lowerLeg", "DEF-shin.{}"),
        ("foot", "DEF-foot.{}"),
        ("toes", "DEF-toe.{}"),
    ];
    check(&def, ("L", "R"), &[]);
}

#[test]
fn meaningless_names_fall_back_on_the_skeletons_symmetry() {
    // The same layout named Bone, Bone.001, ... in file order.
    let keys = [
        "root",
        "hips",
        "spine",
        "chest",
        "upperChest",
        "neck",
        "head",
        "headEnd",
        "shoulder",
        "upperArm",
        "lowerArm",
        "hand",
        "upperLeg",
        "lowerLeg",
        "foot",
        "toes",
    ];
    let named: Vec<(&str, String)> = keys
        .iter()
        .enumerate()
        .map(|(i, k)| (*k, format!("Bone.{i:03}{{}}")))
        .collect();
    let names: Vec<(&str, &str)> = named.iter().map(|(k, v)| (*k, v.as_str())).collect();
    let tree = humanoid(&names, ("a", "b"), &[]);
    let map = HumanoidMap::detect(&tree);
    assert_eq!(map.source(), MapSource::Shape);
    expect(&tree, &map, &names, ("a", "b"));
    assert!(map.is_guessed(HumanBone::LeftUpperArm));
    assert!(map.get(HumanBone::LeftToes).is_some());
}

#[test]
fn a_quadruped_or_a_bone_chain_is_not_a_humanoid() {
    let tree = JointTree {
        ids: vec![0, 1, 2],
        names: vec!["Bone".into(), "Bone.001".into(), "Bone.002".into()],
        parents: vec![None, Some(0), Some(1)],
        rest_positions: vec![Vec3::ZERO, Vec3::Y, Vec3::Y * 2.0],
    };
    let map = HumanoidMap::detect(&tree);
    assert!(map.get(HumanBone::LeftUpperArm).is_none());
    assert_eq!(map.missing_required().len(), 15 - map.len().min(15));
}

#[test]
fn overrides_replace_detected_bones_and_vrm_completes_from_names() {
    let tree = humanoid(
        &[
            ("hips", "Hips"),
            ("spine", "Spine"),
            ("head", "Head"),
            ("upperArm", "{}Arm"),
            ("lowerArm", "{}ForeArm"),
            ("hand", "{}Hand"),
            ("upperLeg", "{}UpLeg"),
            ("lowerLeg", "{}Leg"),
            ("foot", "{}Foot"),
        ],
        ("Left", "Right"),
        &[],
    );
    let detected = HumanoidMap::detect(&tree);
    let vrm = [VrmBone {
        bone: HumanBone::Hips,
        node: 7,
    }];
    let from_vrm = HumanoidMap::from_vrm(&vrm, |n| Some(1000 + n), Some(&detected));
    assert_eq!(from_vrm.source(), MapSource::Vrm);
    assert_eq!(from_vrm.get(HumanBone::Hips), Some(1007));
    assert_eq!(
        from_vrm.get(HumanBone::LeftHand),
        detected.get(HumanBone::LeftHand)
    );
    let mut map = detected.clone();
    let head = map.get(HumanBone::Head).unwrap();
    map.set(HumanBone::Neck, head);
    assert_eq!(
        map.get(HumanBone::Head),
        None,
        "one joint stands for one bone"
    );
    assert_eq!(map.bone_of(head), Some(HumanBone::Neck));
}

/// `tree` with a joint `name` added at `at`, under `parent`, and `children` moved under it.
fn insert(tree: &mut JointTree, name: &str, parent: &str, at: Vec3, children: &[&str]) {
    let index = |t: &JointTree, n: &str| t.names.iter().position(|x| x == n).unwrap();
    let p = index(tree, parent);
    let new = tree.names.len();
    for c in children {
        let c = index(tree, c);
        tree.parents[c] = Some(new);
    }
    tree.ids.push(100 + new);
    tree.names.push(name.to_string());
    tree.parents.push(Some(p));
    tree.rest_positions.push(at);
}

fn joint_name<'t>(tree: &'t JointTree, map: &HumanoidMap, bone: HumanBone) -> Option<&'t str> {
    let id = map.get(bone)?;
    let i = tree.ids.iter().position(|&x| x == id)?;
    Some(tree.names[i].as_str())
}

const ASSIMP: &[(&str, &str)] = &[
    ("hips", "Pelvis_L"),
    ("spine", "Spine1"),
    ("chest", "Spine2"),
    ("upperChest", "Spine3"),
    ("neck", "Neck"),
    ("head", "Head"),
    ("shoulder", "Clavicle_{}"),
    ("upperArm", "UpperArm_{}"),
    ("lowerArm", "Forearm_{}"),
    ("hand", "Hand_{}"),
    ("upperLeg", "Thigh_{}"),
    ("lowerLeg", "Calf_{}"),
    ("foot", "Foot_{}"),
    ("toes", "Toe_{}"),
];

#[test]
fn legs_under_a_sibling_of_the_spines_root_make_their_common_parent_the_hips() {
    // assimp splits the pelvis: Pelvis_L carries Pelvis_T (at the same place, above the spine)
    // and LowerPelvis (which carries the legs).
    let mut tree = humanoid(ASSIMP, ("L", "R"), &[]);
    let hips = Vec3::new(0.0, 1.0, 0.0);
    insert(&mut tree, "Pelvis_T", "Pelvis_L", hips, &["Spine1"]);
    insert(
        &mut tree,
        "LowerPelvis",
        "Pelvis_L",
        hips,
        &["Thigh_L", "Thigh_R"],
    );
    let map = HumanoidMap::detect(&tree);
    expect(&tree, &map, ASSIMP, ("L", "R"));
    assert_eq!(joint_name(&tree, &map, HumanBone::Chest), Some("Spine2"));
    assert_eq!(
        joint_name(&tree, &map, HumanBone::UpperChest),
        Some("Spine3")
    );
    assert_eq!(joint_name(&tree, &map, HumanBone::Neck), Some("Neck"));
    // Found where legs and spine meet, not by a name.
    assert_eq!(map.evidence(HumanBone::Hips), Some(Evidence::Shape));
    assert_eq!(map.evidence(HumanBone::Spine), Some(Evidence::Name));
    assert!(map.gaps().is_empty(), "{:?}", map.gaps());
    // The trunk holds the unmapped Pelvis_T between the hips and the spine.
    let parent = |id: usize| {
        let i = tree.ids.iter().position(|&x| x == id)?;
        tree.parents[i].map(|p| tree.ids[p])
    };
    let trunk: Vec<&str> = map
        .trunk_joints(parent)
        .into_iter()
        .map(|id| tree.names[tree.ids.iter().position(|&x| x == id).unwrap()].as_str())
        .collect();
    assert_eq!(
        trunk,
        ["Pelvis_L", "Pelvis_T", "Spine1", "Spine2", "Spine3", "Neck", "Head"]
    );
}

#[test]
fn biped_thighs_under_the_spine_leave_the_hips_to_the_pelvis_name() {
    let names = [
        ("root", "Bip01"),
        ("hips", "Bip01 Pelvis"),
        ("spine", "Bip01 Spine"),
        ("chest", "Bip01 Spine1"),
        ("upperChest", "Bip01 Spine2"),
        ("neck", "Bip01 Neck"),
        ("head", "Bip01 Head"),
        ("headEnd", "Bip01 HeadNub"),
        ("shoulder", "Bip01 {} Clavicle"),
        ("upperArm", "Bip01 {} UpperArm"),
        ("lowerArm", "Bip01 {} Forearm"),
        ("hand", "Bip01 {} Hand"),
        ("upperLeg", "Bip01 {} Thigh"),
        ("lowerLeg", "Bip01 {} Calf"),
        ("foot", "Bip01 {} Foot"),
        ("toes", "Bip01 {} Toe0"),
    ];
    let map = check(
        &names,
        ("L", "R"),
        &[("upperLeg", "spine"), ("shoulder", "neck")],
    );
    let tree = humanoid(
        &names,
        ("L", "R"),
        &[("upperLeg", "spine"), ("shoulder", "neck")],
    );
    assert_eq!(map.evidence(HumanBone::Hips), Some(Evidence::Name));
    assert_eq!(
        joint_name(&tree, &map, HumanBone::Chest),
        Some("Bip01 Spine1")
    );
    assert_eq!(
        joint_name(&tree, &map, HumanBone::UpperChest),
        Some("Bip01 Spine2")
    );
    assert_eq!(joint_name(&tree, &map, HumanBone::Neck), Some("Bip01 Neck"));
}

#[test]
fn a_head_without_a_head_name_ends_where_the_eyes_and_jaw_hang() {
    // Rigify's deform head is DEF-spine.006; its main chain would run on into an eye.
    let names = [
        ("hips", "DEF-spine"),
        ("spine", "DEF-spine.001"),
        ("chest", "DEF-spine.002"),
        ("upperChest", "DEF-spine.003"),
        ("neck", "DEF-spine.004"),
        ("head", "DEF-spine.006"),
        ("shoulder", "DEF-shoulder.{}"),
        ("upperArm", "DEF-upper_arm.{}"),
        ("lowerArm", "DEF-forearm.{}"),
        ("hand", "DEF-hand.{}"),
        ("upperLeg", "DEF-thigh.{}"),
        ("lowerLeg", "DEF-shin.{}"),
        ("foot", "DEF-foot.{}"),
        ("toes", "DEF-toe.{}"),
    ];
    let mut tree = humanoid(&names, ("L", "R"), &[]);
    insert(
        &mut tree,
        "DEF-eye.L",
        "DEF-spine.006",
        Vec3::new(0.03, 1.72, 0.08),
        &[],
    );
    insert(
        &mut tree,
        "DEF-eye.R",
        "DEF-spine.006",
        Vec3::new(-0.03, 1.72, 0.08),
        &[],
    );
    insert(
        &mut tree,
        "DEF-jaw",
        "DEF-spine.006",
        Vec3::new(0.0, 1.66, 0.03),
        &[],
    );
    let map = HumanoidMap::detect(&tree);
    expect(&tree, &map, &names, ("L", "R"));
    assert_eq!(map.evidence(HumanBone::Head), Some(Evidence::Shape));
    assert_eq!(
        joint_name(&tree, &map, HumanBone::LeftEye),
        Some("DEF-eye.L")
    );
    assert_eq!(
        joint_name(&tree, &map, HumanBone::RightEye),
        Some("DEF-eye.R")
    );
    assert_eq!(joint_name(&tree, &map, HumanBone::Jaw), Some("DEF-jaw"));
}

#[test]
fn of_two_shoulder_words_the_one_nearest_the_trunk_is_the_shoulder() {
    // MakeHuman: clavicle.L, then the shoulder01.L helper, then upperarm01.L.
    let names = [
        ("hips", "root"),
        ("spine", "spine05"),
        ("chest", "spine04"),
        ("upperChest", "spine03"),
        ("neck", "neck01"),
        ("head", "head"),
        ("shoulder", "clavicle.{}"),
        ("upperArm", "upperarm01.{}"),
        ("lowerArm", "lowerarm01.{}"),
        ("hand", "wrist.{}"),
        ("upperLeg", "upperleg01.{}"),
        ("lowerLeg", "lowerleg01.{}"),
        ("foot", "foot.{}"),
        ("toes", "toe1-1.{}"),
    ];
    let mut tree = humanoid(&names, ("L", "R"), &[]);
    insert(
        &mut tree,
        "shoulder01.L",
        "clavicle.L",
        Vec3::new(0.14, 1.5, 0.0),
        &["upperarm01.L"],
    );
    let map = HumanoidMap::detect(&tree);
    expect(&tree, &map, &names, ("L", "R"));
    assert_eq!(
        joint_name(&tree, &map, HumanBone::LeftShoulder),
        Some("clavicle.L")
    );
}

#[test]
fn a_limb_part_taken_for_its_place_is_a_guess_and_a_gap() {
    // The left forearm's name says nothing: it is the joint between the named upper arm and
    // hand, a guess the map reports as a gap.
    let names = [
        ("hips", "Hips"),
        ("spine", "Spine"),
        ("head", "Head"),
        ("upperArm", "{}Arm"),
        ("lowerArm", "{}ForeArm"),
        ("hand", "{}Hand"),
        ("upperLeg", "{}UpLeg"),
        ("lowerLeg", "{}Leg"),
        ("foot", "{}Foot"),
    ];
    let mut tree = humanoid(&names, ("Left", "Right"), &[]);
    let i = tree.names.iter().position(|n| n == "LeftForeArm").unwrap();
    tree.names[i] = "Bone.007".into();
    let map = HumanoidMap::detect(&tree);
    assert_eq!(
        joint_name(&tree, &map, HumanBone::LeftLowerArm),
        Some("Bone.007")
    );
    assert_eq!(
        map.evidence(HumanBone::LeftLowerArm),
        Some(Evidence::Guessed)
    );
    assert_eq!(map.evidence(HumanBone::RightLowerArm), Some(Evidence::Name));
    let gaps = map.gaps();
    assert_eq!(gaps.guessed, [HumanBone::LeftLowerArm]);
    assert!(gaps.not_found.is_empty());
    assert_eq!(
        gaps.message("--humanoid"),
        "humanoid map: leftLowerArm only guessed; name it with --humanoid MAP.toml"
    );
    // Named in a map file, it is no gap; removed by one, its absence is none either.
    let mut named = map.clone();
    named.set(HumanBone::LeftLowerArm, tree.ids[i]);
    assert_eq!(
        named.evidence(HumanBone::LeftLowerArm),
        Some(Evidence::MapFile)
    );
    assert!(named.gaps().is_empty());
    let mut without = map.clone();
    without.remove(HumanBone::Spine);
    without.remove(HumanBone::LeftLowerArm);
    assert!(without.gaps().is_empty());
    let mut lacking = map;
    lacking.bones.remove(&HumanBone::Spine);
    lacking.evidence.remove(&HumanBone::Spine);
    assert_eq!(
        lacking.gaps().message("--map"),
        "humanoid map: spine not found, leftLowerArm only guessed; name them with --map MAP.toml"
    );
}
