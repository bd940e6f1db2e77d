//! The humanoid map on real rigs: a Rigify export from Blender, the project's sample, and the
//! non-humanoid assimp rigs (which must not be taken for humanoids).

mod common;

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
    let by_shape = HumanoidMap::detect(&blind(&tree));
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
    let bvh = rigpose::bvh::read(&path).unwrap().bvh;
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

/// `tree` with the joints of the sample's skeleton renamed `Bone.NNN`: names say nothing.
fn blind(tree: &JointTree) -> JointTree {
    let mut blind = tree.clone();
    for (i, n) in blind.names.iter_mut().enumerate() {
        *n = format!("Bone.{i:03}");
    }
    blind
}

/// `tree` with `n` more chains of `depth` joints hanging from the joint named `under`, fanned
/// out flat on a small circle around it (hair, a skirt, a fuzzer's 30 000 children); joint `k`
/// of chain `i` is called `name(i, k)`.
fn with_fan(
    tree: &JointTree,
    under: &str,
    n: usize,
    depth: usize,
    name: impl Fn(usize, usize) -> String,
) -> JointTree {
    let mut t = tree.clone();
    let root = t.names.iter().position(|x| x == under).unwrap();
    let mut next_id = t.ids.iter().max().unwrap() + 1;
    for i in 0..n {
        let a = std::f32::consts::TAU * i as f32 / n as f32;
        let step = 0.01 * glam::Vec3::new(a.cos(), 0.0, a.sin());
        let mut parent = root;
        for k in 0..depth {
            t.ids.push(next_id);
            next_id += 1;
            t.names.push(name(i, k));
            t.parents.push(Some(parent));
            t.rest_positions.push(t.rest_positions[parent] + step);
            parent = t.len() - 1;
        }
    }
    t
}

// The fuzzed rig's joint with 30 000 children took 17 s to map in release: every two children
// were compared as a possible pair of limbs. Detection is now linear in the joints whatever the
// fan-out; the maps are those of the rig without the fan.

#[test]
fn a_fan_of_leaves_is_mapped_in_linear_time_and_changes_nothing() {
    let (tree, _) = map_of("samples/humanoid.glb");
    let blind = blind(&tree);
    let by_shape = HumanoidMap::detect(&blind);
    assert!(by_shape.missing_required().is_empty());
    common::assert_linear(
        "leaves under the hips",
        2_000,
        |n| with_fan(&blind, "Bone.001", n, 1, |i, _| format!("Leaf.{i}")),
        |t| assert_eq!(HumanoidMap::detect(t), by_shape),
    );
}

#[test]
fn a_crowd_of_mirror_image_chains_is_mapped_in_linear_time_and_changes_nothing() {
    // Every two chains of a flat fan mirror each other: the pairs alone would fill gigabytes.
    let (tree, _) = map_of("samples/humanoid.glb");
    let blind = blind(&tree);
    let by_shape = HumanoidMap::detect(&blind);
    common::assert_linear(
        "two-joint chains under the hips",
        1_000,
        |n| with_fan(&blind, "Bone.001", n, 2, |i, k| format!("Hair.{i}.{k}")),
        |t| assert_eq!(HumanoidMap::detect(t), by_shape),
    );
}

#[test]
fn a_fan_of_named_limbs_is_mapped_in_linear_time_and_changes_nothing() {
    // Thousands of `thigh.L` > `shin.L` candidates beside the real left leg: the real one, with
    // its foot and toes below it, stays the left leg.
    let (tree, by_names) = map_of("samples/humanoid.glb");
    common::assert_linear(
        "named legs under the hips",
        1_000,
        |n| {
            with_fan(&tree, "hips", n, 2, |_, k| {
                ["thigh.L", "shin.L"][k].to_string()
            })
        },
        |t| assert_eq!(HumanoidMap::detect(t), by_names),
    );
}

#[test]
fn a_joint_with_30_000_children_is_no_humanoid_and_is_mapped_quickly() {
    // The fuzzed rigs, through the command line: `inspect --humanoid` of a glTF skin and
    // `pose --from` a BVH take took 17 s and 19 s in release.
    let dir = tempfile::tempdir().unwrap();
    let (gltf, bvh) = (dir.path().join("wide.gltf"), dir.path().join("wide.bvh"));
    std::fs::write(&gltf, common::wide_gltf(30_000).to_string()).unwrap();
    std::fs::write(&bvh, common::wide_bvh(30_000)).unwrap();
    let r = common::run_rigpose(&[
        "inspect",
        &gltf.display().to_string(),
        "--humanoid",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(
        report["humanoid"],
        serde_json::json!({}),
        "a fan is not a body"
    );
    assert_eq!(report["source"], "shape");
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
    let out = dir.path().join("posed.glb");
    let r = common::run_rigpose(&[
        "pose",
        &sample.display().to_string(),
        "--from",
        &bvh.display().to_string(),
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(
        r.stderr,
        format!(
            "rigpose: error: {}: the source's humanoid map lacks hips, leftUpperLeg, \
             rightUpperLeg; name them with --source-map MAP.toml\n",
            bvh.display()
        )
    );
    assert!(!out.exists());
}

/// Renamed copies of the fixture humanoid (a Rigify export with non-identity rest rotations):
/// the same skeleton under the names other tools give it, and under meaningless names with a
/// VRM humanoid section. Each is written as a GLB and mapped by `rigpose inspect --humanoid`.
mod conventions {
    use std::path::{Path, PathBuf};
    use std::process::Command;

    use rigpose::{write_glb, Container};
    use serde_json::{json, Value};

    /// The Rigify names of the fixture and what each convention calls them.
    const NAMES: &[(&str, &str, &str, &str)] = &[
        // (Rigify, Mixamo, Unreal, VRoid)
        ("spine", "mixamorig:Hips", "pelvis", "J_Bip_C_Hips"),
        ("spine.001", "mixamorig:Spine", "spine_01", "J_Bip_C_Spine"),
        ("spine.002", "mixamorig:Spine1", "spine_02", "J_Bip_C_Chest"),
        (
            "spine.003",
            "mixamorig:Spine2",
            "spine_03",
            "J_Bip_C_UpperChest",
        ),
        ("spine.004", "mixamorig:Neck", "neck_01", "J_Bip_C_Neck"),
        ("spine.005", "mixamorig:Neck1", "neck_02", "J_Adj_C_Neck2"),
        ("spine.006", "mixamorig:Head", "head", "J_Bip_C_Head"),
        (
            "shoulder.L",
            "mixamorig:LeftShoulder",
            "clavicle_l",
            "J_Bip_L_Shoulder",
        ),
        (
            "upper_arm.L",
            "mixamorig:LeftArm",
            "upperarm_l",
            "J_Bip_L_UpperArm",
        ),
        (
            "forearm.L",
            "mixamorig:LeftForeArm",
            "lowerarm_l",
            "J_Bip_L_LowerArm",
        ),
        ("hand.L", "mixamorig:LeftHand", "hand_l", "J_Bip_L_Hand"),
        (
            "shoulder.R",
            "mixamorig:RightShoulder",
            "clavicle_r",
            "J_Bip_R_Shoulder",
        ),
        (
            "upper_arm.R",
            "mixamorig:RightArm",
            "upperarm_r",
            "J_Bip_R_UpperArm",
        ),
        (
            "forearm.R",
            "mixamorig:RightForeArm",
            "lowerarm_r",
            "J_Bip_R_LowerArm",
        ),
        ("hand.R", "mixamorig:RightHand", "hand_r", "J_Bip_R_Hand"),
        (
            "breast.L",
            "mixamorig:LeftBreast",
            "breast_l",
            "J_Sec_L_Bust1",
        ),
        (
            "breast.R",
            "mixamorig:RightBreast",
            "breast_r",
            "J_Sec_R_Bust1",
        ),
        (
            "pelvis.L",
            "mixamorig:LeftPelvis",
            "pelvis_l",
            "J_Adj_L_Pelvis",
        ),
        (
            "pelvis.R",
            "mixamorig:RightPelvis",
            "pelvis_r",
            "J_Adj_R_Pelvis",
        ),
        (
            "thigh.L",
            "mixamorig:LeftUpLeg",
            "thigh_l",
            "J_Bip_L_UpperLeg",
        ),
        ("shin.L", "mixamorig:LeftLeg", "calf_l", "J_Bip_L_LowerLeg"),
        ("foot.L", "mixamorig:LeftFoot", "foot_l", "J_Bip_L_Foot"),
        (
            "toe.L",
            "mixamorig:LeftToeBase",
            "ball_l",
            "J_Bip_L_ToeBase",
        ),
        ("heel.02.L", "mixamorig:LeftHeel", "heel_l", "J_Adj_L_Heel"),
        (
            "thigh.R",
            "mixamorig:RightUpLeg",
            "thigh_r",
            "J_Bip_R_UpperLeg",
        ),
        ("shin.R", "mixamorig:RightLeg", "calf_r", "J_Bip_R_LowerLeg"),
        ("foot.R", "mixamorig:RightFoot", "foot_r", "J_Bip_R_Foot"),
        (
            "toe.R",
            "mixamorig:RightToeBase",
            "ball_r",
            "J_Bip_R_ToeBase",
        ),
        ("heel.02.R", "mixamorig:RightHeel", "heel_r", "J_Adj_R_Heel"),
    ];

    /// The 15 required VRM bones and the fixture's joint for each.
    const REQUIRED: &[(&str, &str)] = &[
        ("hips", "spine"),
        ("spine", "spine.001"),
        ("head", "spine.006"),
        ("leftUpperLeg", "thigh.L"),
        ("leftLowerLeg", "shin.L"),
        ("leftFoot", "foot.L"),
        ("rightUpperLeg", "thigh.R"),
        ("rightLowerLeg", "shin.R"),
        ("rightFoot", "foot.R"),
        ("leftUpperArm", "upper_arm.L"),
        ("leftLowerArm", "forearm.L"),
        ("leftHand", "hand.L"),
        ("rightUpperArm", "upper_arm.R"),
        ("rightLowerArm", "forearm.R"),
        ("rightHand", "hand.R"),
    ];

    fn fixture() -> (Container, Value) {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
        let container = Container::parse(&path, std::fs::read(&path).unwrap()).unwrap();
        let doc: Value = serde_json::from_slice(container.json_bytes()).unwrap();
        (container, doc)
    }

    /// The fixture with each node renamed by `rename`, and `extensions` merged into the root;
    /// written as `name.glb` in `dir`.
    fn variant(
        dir: &Path,
        name: &str,
        rename: impl Fn(&str) -> String,
        extensions: Option<Value>,
    ) -> PathBuf {
        let (container, mut doc) = fixture();
        for node in doc["nodes"].as_array_mut().unwrap() {
            if let Some(n) = node.get("name").and_then(Value::as_str) {
                let renamed = rename(n);
                node["name"] = json!(renamed);
            }
        }
        if let Some(ext) = extensions {
            doc["extensions"] = ext;
        }
        let json = serde_json::to_vec(&doc).unwrap();
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, write_glb(&json, container.bin_bytes())).unwrap();
        path
    }

    fn node_index(doc: &Value, name: &str) -> usize {
        doc["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n["name"] == json!(name))
            .unwrap_or_else(|| panic!("no node {name}"))
    }

    fn inspect_humanoid(path: &Path, extra: &[&str]) -> Value {
        let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
            .arg("inspect")
            .arg(path)
            .arg("--humanoid")
            .args(extra)
            .arg("--json")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    }

    fn renamed(column: usize) -> impl Fn(&str) -> String {
        move |n: &str| {
            NAMES
                .iter()
                .find(|r| r.0 == n)
                .map(|r| [r.0, r.1, r.2, r.3][column].to_string())
                .unwrap_or_else(|| n.to_string())
        }
    }

    #[test]
    fn mixamo_unreal_and_vroid_names_map_the_fifteen_required_bones() {
        let dir = tempfile::tempdir().unwrap();
        for (column, convention) in [(1, "mixamo"), (2, "unreal"), (3, "vroid")] {
            let rename = renamed(column);
            let path = variant(dir.path(), convention, &rename, None);
            let report = inspect_humanoid(&path, &[]);
            assert_eq!(report["source"], "names", "{convention}");
            for (bone, rigify) in REQUIRED {
                assert_eq!(
                    report["humanoid"][bone],
                    json!(rename(rigify)),
                    "{convention}: {bone}"
                );
            }
            let missing = report["missing"].as_array().unwrap();
            for (bone, _) in REQUIRED {
                assert!(!missing.contains(&json!(bone)), "{convention}: {bone}");
                // Each convention names all fifteen (the Rigify original names its hips spine).
                assert_eq!(report["evidence"][bone], "name", "{convention}: {bone}");
            }
            let mut keys: Vec<&String> = report.as_object().unwrap().keys().collect();
            keys.sort();
            assert_eq!(
                keys,
                ["evidence", "guessed", "humanoid", "missing", "source"],
                "{convention}"
            );
        }
    }

    /// World positions of every node of a written file (its rest pose is the pose written).
    fn written_positions(path: &Path) -> (rigpose::Rig, Vec<glam::Vec3>) {
        let rig = rigpose::load(path).unwrap().rig;
        let mut w = rigpose::WorldTransforms::new(&rig.skeleton);
        rigpose::forward_kinematics(&rig.skeleton, &rigpose::Pose::rest(&rig.skeleton), &mut w);
        let p = w
            .matrices
            .iter()
            .map(|m| glam::Vec3::from(m.translation))
            .collect();
        (rig, p)
    }

    fn pose(model: &Path, out: &Path, args: &[&str]) {
        let status = Command::new(env!("CARGO_BIN_EXE_rigpose"))
            .arg("pose")
            .arg(model)
            .arg("-o")
            .arg(out)
            .arg("-q")
            .args(args)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
    }

    #[test]
    fn natural_defaults_and_mirroring_hold_under_other_naming_conventions() {
        let dir = tempfile::tempdir().unwrap();
        for (column, convention) in [(1, "mixamo"), (2, "unreal"), (3, "vroid")] {
            let rename = renamed(column);
            let model = variant(dir.path(), convention, &rename, None);
            let (rest, at_rest) = written_positions(&model);
            let node = |rigify: &str| {
                let name = rename(rigify);
                (0..rest.skeleton.len())
                    .find(|&j| rest.skeleton.name(j) == name)
                    .unwrap()
            };
            let h = rigpose::character_size(rigpose::posed_bounds(&rest, &{
                let mut w = rigpose::WorldTransforms::new(&rest.skeleton);
                rigpose::forward_kinematics(
                    &rest.skeleton,
                    &rigpose::Pose::rest(&rest.skeleton),
                    &mut w,
                );
                w
            }));
            // A hand target the arm reaches: forward and up a little.
            let goal = at_rest[node("hand.L")] + glam::Vec3::new(-0.05, 0.15, 0.2) * h;
            let out = dir.path().join(format!("{convention}.reach.glb"));
            let target = format!("@leftHand={},{},{}", goal.x, goal.y, goal.z);
            pose(&model, &out, &["--target", &target]);
            let (posed, p) = written_positions(&out);
            assert!(
                (p[node("hand.L")] - goal).length() <= 1e-3 * h,
                "{convention}"
            );
            for rigify in ["spine", "spine.001", "spine.002", "spine.003"] {
                let j = node(rigify);
                let turn = posed.skeleton.rest()[j]
                    .rotation
                    .angle_between(rest.skeleton.rest()[j].rotation)
                    .to_degrees();
                assert!(turn < 5.0, "{convention}: {rigify} turned {turn}°");
            }
            for rigify in ["hand.R", "foot.L", "foot.R"] {
                let moved = (p[node(rigify)] - at_rest[node(rigify)]).length() / h;
                assert!(
                    moved <= 0.01,
                    "{convention}: {rigify} moved {moved} of the height"
                );
            }
            // Mirrored, the right hand goes to the mirror image of the goal.
            let mirrored = dir.path().join(format!("{convention}.mirrored.glb"));
            pose(&model, &mirrored, &["--target", &target, "--mirror"]);
            let (_, m) = written_positions(&mirrored);
            let (l, r) = (at_rest[node("hand.L")], at_rest[node("hand.R")]);
            let normal = (l - r).normalize();
            let centre = (l + r) / 2.0;
            let image = goal - 2.0 * (goal - centre).dot(normal) * normal;
            let off = (m[node("hand.R")] - image).length() / h;
            assert!(
                off <= 1e-3,
                "{convention}: mirrored hand {off} of the height off"
            );
        }
    }

    #[test]
    fn vrm_1_0_and_0_x_sections_map_meaningless_names() {
        let dir = tempfile::tempdir().unwrap();
        let (_, doc) = fixture();
        let scramble = |n: &str| {
            let k = NAMES.iter().position(|r| r.0 == n);
            k.map_or(n.to_string(), |k| format!("Bone.{k:03}"))
        };
        let node = |rigify: &str| node_index(&doc, rigify);
        let v1: serde_json::Map<String, Value> = REQUIRED
            .iter()
            .map(|(bone, rigify)| (bone.to_string(), json!({"node": node(rigify)})))
            .collect();
        let v1 = variant(
            dir.path(),
            "vrm1",
            scramble,
            Some(json!({"VRMC_vrm": {"specVersion": "1.0", "humanoid": {"humanBones": v1}}})),
        );
        let v0: Vec<Value> = REQUIRED
            .iter()
            .map(|(bone, rigify)| json!({"bone": bone, "node": node(rigify)}))
            .collect();
        let v0 = variant(
            dir.path(),
            "vrm0",
            scramble,
            Some(json!({"VRM": {"humanoid": {"humanBones": v0}}})),
        );
        for path in [v1, v0] {
            let report = inspect_humanoid(&path, &[]);
            assert_eq!(report["source"], "vrm", "{}", path.display());
            for (bone, rigify) in REQUIRED {
                assert_eq!(
                    report["humanoid"][bone],
                    json!(scramble(rigify)),
                    "{}: {bone}",
                    path.display()
                );
                let guessed = report["guessed"].as_array().unwrap();
                assert!(!guessed.contains(&json!(bone)), "{bone} came from the file");
                assert_eq!(report["evidence"][bone], "vrm", "{bone}");
            }
        }
    }

    #[test]
    fn a_map_file_overrides_and_completes_and_names_its_mistakes() {
        let dir = tempfile::tempdir().unwrap();
        let rename = renamed(2);
        let path = variant(dir.path(), "unreal", &rename, None);
        // Make the neck_02 joint the neck, and drop the toes.
        let map = dir.path().join("map.toml");
        std::fs::write(&map, "neck = \"neck_02\"\nleftToes = false\n").unwrap();
        let report = inspect_humanoid(&path, &[map.to_str().unwrap()]);
        assert_eq!(report["source"], "file");
        assert_eq!(report["humanoid"]["neck"], "neck_02");
        assert_eq!(report["evidence"]["neck"], "map file");
        assert_eq!(report["evidence"]["head"], "name");
        assert!(report["humanoid"].get("leftToes").is_none());
        assert!(report["missing"]
            .as_array()
            .unwrap()
            .contains(&json!("leftToes")));
        std::fs::write(&map, "hips = \"pelvis\"\nleftHand = \"hand_left\"\n").unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
            .arg("inspect")
            .arg(&path)
            .arg("--humanoid")
            .arg(&map)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(
                "map.toml:2:12: leftHand: unknown joint \"hand_left\" in skin 0; closest: hand_l"
            ),
            "{stderr}"
        );
    }

    /// Runs rigpose with `args`: (exit code, stderr).
    fn run(args: &[std::ffi::OsString]) -> (i32, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_rigpose"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    #[test]
    fn a_guessed_bone_warns_where_the_map_is_used_and_stops_what_needs_the_whole_body() {
        let dir = tempfile::tempdir().unwrap();
        // The left forearm's name says nothing: detection takes the joint between the named
        // upper arm and hand, a guess.
        let rename = |n: &str| match n {
            "forearm.L" => "Bone.007".to_string(),
            n => n.to_string(),
        };
        let model = variant(dir.path(), "guess", rename, None);
        let report = inspect_humanoid(&model, &[]);
        assert_eq!(report["humanoid"]["leftLowerArm"], "Bone.007");
        assert_eq!(report["evidence"]["leftLowerArm"], "guessed");
        assert_eq!(report["evidence"]["rightLowerArm"], "name");
        assert_eq!(
            report["evidence"]["hips"], "shape",
            "Rigify calls its hips spine"
        );
        let warning = format!(
            "rigpose: warning: {}: humanoid map: leftLowerArm only guessed; name it with --humanoid MAP.toml",
            model.display()
        );
        let out = dir.path().join("out.glb");
        let bvh = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bvh/01_01.bvh");
        let os = |s: &str| std::ffi::OsString::from(s);
        let pose = |extra: &[&str]| {
            let mut a = vec![
                os("pose"),
                model.clone().into(),
                os("-o"),
                out.clone().into(),
                os("-q"),
            ];
            a.extend(extra.iter().map(|s| os(s)));
            a
        };
        // inspect --humanoid shows the map and warns.
        let (code, stderr) = run(&[os("inspect"), model.clone().into(), os("--humanoid")]);
        assert_eq!(code, 0, "{stderr}");
        assert_eq!(stderr.trim_end(), warning);
        // Edits that use the map, but not the guessed bone, pose and warn.
        let (code, stderr) = run(&pose(&["--rotate", "@leftHand=0,0,10"]));
        assert_eq!(code, 0, "{stderr}");
        assert_eq!(stderr.trim_end(), warning);
        // Edits that do not use the map say nothing about it.
        let (code, stderr) = run(&pose(&["--rotate", "forearm.R=0,0,10"]));
        assert_eq!((code, stderr.as_str()), (0, ""));
        std::fs::remove_file(&out).unwrap();
        // Posing the guessed bone, mirroring, humanoid limits and retargeting refuse it.
        let refused = [
            pose(&["--rotate", "@leftLowerArm=0,0,10"]),
            pose(&["--rotate", "@leftHand=0,0,10", "--mirror"]),
            pose(&["--target", "@leftHand=0.5,1.2,0.2", "--limits", "humanoid"]),
            vec![
                os("retarget"),
                model.clone().into(),
                os("--from"),
                bvh.clone().into(),
                os("-o"),
                out.clone().into(),
            ],
        ];
        let flags = ["--humanoid", "--humanoid", "--humanoid", "--map"];
        for (a, flag) in refused.iter().zip(flags) {
            let (code, stderr) = run(a);
            assert_eq!(code, 2, "{a:?}: {stderr}");
            assert_eq!(stderr.lines().count(), 1, "{a:?}: {stderr}");
            assert!(stderr.starts_with("rigpose: error: "), "{a:?}: {stderr}");
            assert!(
                stderr.contains("humanoid map: leftLowerArm only guessed")
                    && stderr.contains(&format!("name it with {flag} MAP.toml")),
                "{a:?}: {stderr}"
            );
            assert!(!out.exists(), "{a:?} wrote its output");
        }
        // A map file that names the bone settles it: no warning, nothing refused.
        let map = dir.path().join("map.toml");
        std::fs::write(&map, "leftLowerArm = \"Bone.007\"\n").unwrap();
        let m = map.to_str().unwrap();
        for a in [
            pose(&[
                "--humanoid",
                m,
                "--rotate",
                "@leftLowerArm=0,0,10",
                "--mirror",
            ]),
            pose(&[
                "--humanoid",
                m,
                "--target",
                "@leftHand=0.5,1.2,0.2",
                "--limits",
                "humanoid",
            ]),
            vec![
                os("retarget"),
                model.clone().into(),
                os("--from"),
                bvh.clone().into(),
                os("-o"),
                out.clone().into(),
                os("--map"),
                os(m),
                os("--range"),
                os("0..2"),
                os("-q"),
            ],
        ] {
            let (code, stderr) = run(&a);
            assert_eq!(code, 0, "{a:?}: {stderr}");
            assert!(!stderr.contains("humanoid map"), "{a:?}: {stderr}");
        }
        // The fixture as it is has no gap: the same edits pose without a word.
        let fixture =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models/humanoid_basic.glb");
        let (code, stderr) = run(&[
            os("pose"),
            fixture.into(),
            os("-o"),
            out.into(),
            os("-q"),
            os("--rotate"),
            os("@leftLowerArm=0,0,10"),
            os("--mirror"),
        ]);
        assert_eq!((code, stderr.as_str()), (0, ""));
    }

    #[test]
    fn humanoid_bone_names_pose_the_same_joints_as_their_node_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = variant(dir.path(), "mixamo", renamed(1), None);
        let pose = |rotate: &str, out: &str| {
            let out = dir.path().join(out);
            let status = Command::new(env!("CARGO_BIN_EXE_rigpose"))
                .arg("pose")
                .arg(&path)
                .args(["--rotate", rotate, "--quiet", "-o"])
                .arg(&out)
                .status()
                .unwrap();
            assert!(status.success());
            std::fs::read(out).unwrap()
        };
        let by_bone = pose("@leftLowerArm=0,0,40", "bone.glb");
        let by_name = pose("mixamorig:LeftForeArm=0,0,40", "name.glb");
        assert_eq!(by_bone, by_name, "the same file either way");
    }
}
