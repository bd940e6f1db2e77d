//! The corpus of varied humanoid rigs (`tests/fixtures/corpus`, written by `tools/corpus/make.py`)
//! against the ground truth the generator computed beside each rig (`NAME.truth.json`): the rest
//! world position of every joint, the height, floor and bounds of the mesh, and the true VRM
//! humanoid map. The rigs differ in layout, names, rest pose, axes, units and node form, so the
//! forward kinematics and the humanoid detection meet what exporters really write.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use rigpose::Pose;
use serde_json::Value;

/// One rig of the corpus and its truth.
struct Case {
    name: String,
    model: PathBuf,
    truth: Value,
}

impl Case {
    fn height(&self) -> f64 {
        self.truth["height"].as_f64().unwrap()
    }
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/corpus")
}

/// Every rig of the corpus, by name; each model has its truth and each truth its model.
fn corpus() -> Vec<Case> {
    let dir = corpus_dir();
    let mut truths = Vec::new();
    let mut models = BTreeSet::new();
    for entry in std::fs::read_dir(&dir).expect("tests/fixtures/corpus is part of the repository") {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        if let Some(name) = file.strip_suffix(".truth.json") {
            truths.push(name.to_string());
        } else if file.ends_with(".glb") || file.ends_with(".gltf") {
            models.insert(file);
        }
    }
    truths.sort();
    let cases: Vec<Case> = truths
        .into_iter()
        .map(|name| {
            let path = dir.join(format!("{name}.truth.json"));
            let truth: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
            let model = truth["file"].as_str().unwrap().to_string();
            assert!(models.remove(&model), "{name}: no model {model}");
            Case {
                name,
                model: dir.join(model),
                truth,
            }
        })
        .collect();
    assert!(models.is_empty(), "models without a truth: {models:?}");
    assert!(cases.len() >= 10, "only {} rigs in the corpus", cases.len());
    cases
}

fn load(case: &Case) -> rigpose::GltfFile {
    let file = rigpose::load(&case.model).unwrap_or_else(|e| panic!("{}: {e}", case.name));
    assert!(
        file.warnings.is_empty(),
        "{}: {:?}",
        case.name,
        file.warnings
    );
    file
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

#[test]
fn every_joint_rests_where_the_generator_put_it() {
    for case in corpus() {
        let file = load(&case);
        let rig = &file.rig;
        let world = common::world(rig, &Pose::rest(&rig.skeleton));
        let joints = case.truth["joints"].as_object().unwrap();
        let skin: BTreeSet<&str> = rig.skins[0]
            .joints
            .iter()
            .map(|&j| rig.skeleton.name(j))
            .collect();
        let listed: BTreeSet<&str> = joints.keys().map(String::as_str).collect();
        assert_eq!(skin, listed, "{}: the skin's joints", case.name);
        let tol = 1e-5 * case.height();
        let mut worst = (0.0f64, String::new());
        for (name, want) in joints {
            let got = world.matrices[common::node(rig, name)].translation;
            let want = vec3(want);
            let d = (0..3)
                .map(|k| (got[k] as f64 - want[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            if d > worst.0 {
                worst = (d, name.clone());
            }
        }
        assert!(
            worst.0 <= tol,
            "{}: joint {} is {:.3e} from the truth (tolerance {tol:.3e})",
            case.name,
            worst.1,
            worst.0
        );
    }
}

#[test]
fn inspect_reports_the_height_floor_and_bounds_of_the_truth() {
    for case in corpus() {
        let file = load(&case);
        let report = rigpose::inspect(&file.rig, &Pose::rest(&file.rig.skeleton));
        let bounds = report.bounds.as_ref().expect("a skinned mesh has bounds");
        let h = case.height();
        let tol = 0.01 * h;
        let height = (bounds.max[1] - bounds.min[1]) as f64;
        assert!(
            (height - h).abs() <= tol,
            "{}: height {height} vs {h}",
            case.name
        );
        let floor = case.truth["floor"].as_f64().unwrap();
        assert!(
            (bounds.min[1] as f64 - floor).abs() <= tol,
            "{}: floor {} vs {floor}",
            case.name,
            bounds.min[1]
        );
        let (lo, hi) = (
            vec3(&case.truth["bounds"]["min"]),
            vec3(&case.truth["bounds"]["max"]),
        );
        for k in 0..3 {
            assert!(
                (bounds.min[k] as f64 - lo[k]).abs() <= tol
                    && (bounds.max[k] as f64 - hi[k]).abs() <= tol,
                "{}: bounds {bounds:?} vs {lo:?}..{hi:?}",
                case.name
            );
        }
        // `size` is the largest side of the bounds (the arm span of a T-pose, not the height).
        let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        assert!(
            (report.size as f64 - side).abs() <= 0.01 * side,
            "{}: size {} vs largest side {side}",
            case.name,
            report.size
        );
    }
}

/// The rigs whose detected humanoid map differs from the truth today, with each differing bone:
/// (bone, the truth's joint, the detected joint). Empty: every rig of the corpus maps as its
/// truth says. A rig that becomes wrong must be recorded here (or fixed), and one recorded that
/// becomes right must leave the table, so nothing slips through either way.
const KNOWN_MISMATCHES: &[(&str, &[Row])] = &[];

/// A recorded difference: (bone, the truth's joint, the detected joint).
type Row = (&'static str, Option<&'static str>, Option<&'static str>);

/// Differences as found: (bone, the truth's joint, the detected joint).
type Diff = Vec<(String, Option<String>, Option<String>)>;

/// (bone, truth, detected) for every bone where the two maps differ, in VRM order.
fn mismatches(case: &Case) -> Diff {
    let file = load(case);
    let rig = &file.rig;
    let (map, warnings) = rigpose::humanoid_map(&file, 0, None).unwrap();
    assert!(warnings.is_empty(), "{}: {warnings:?}", case.name);
    let detected: BTreeMap<&str, String> = map
        .iter()
        .map(|(bone, id)| (bone.name(), rig.skeleton.name(id).to_string()))
        .collect();
    let truth = case.truth["humanoid"].as_object().unwrap();
    rigpose::humanoid::HumanBone::ALL
        .iter()
        .map(|b| b.name())
        .filter_map(|bone| {
            let want = truth.get(bone).map(|v| v.as_str().unwrap().to_string());
            let got = detected.get(bone).cloned();
            (want != got).then(|| (bone.to_string(), want, got))
        })
        .collect()
}

fn table_row(name: &str, diff: &Diff) -> String {
    let q = |v: &Option<String>| match v {
        Some(s) => format!("Some({s:?})"),
        None => "None".to_string(),
    };
    let rows: String = diff
        .iter()
        .map(|(b, w, g)| format!("            ({b:?}, {}, {}),\n", q(w), q(g)))
        .collect();
    format!("    (\n        {name:?},\n        &[\n{rows}        ],\n    ),")
}

#[test]
fn detected_humanoid_maps_differ_from_the_truth_only_where_recorded() {
    let cases = corpus();
    let mut problems = Vec::new();
    let mut table = Vec::new();
    for (name, _) in KNOWN_MISMATCHES {
        assert!(
            cases.iter().any(|c| c.name == *name),
            "KNOWN_MISMATCHES lists {name}, which is not in the corpus"
        );
    }
    for case in &cases {
        let diff = mismatches(case);
        let known: Option<Diff> =
            KNOWN_MISMATCHES
                .iter()
                .find(|(n, _)| *n == case.name)
                .map(|(_, rows)| {
                    rows.iter()
                        .map(|(b, w, g)| {
                            (b.to_string(), w.map(str::to_string), g.map(str::to_string))
                        })
                        .collect()
                });
        if !diff.is_empty() {
            table.push(table_row(&case.name, &diff));
        }
        match (known, diff.is_empty()) {
            (None, true) => {}
            (None, false) => problems.push(format!(
                "{}: the detected map differs from the truth: {diff:?}",
                case.name
            )),
            (Some(_), true) => problems.push(format!(
                "{}: the detected map now equals the truth; remove it from KNOWN_MISMATCHES",
                case.name
            )),
            (Some(k), false) if k != diff => problems.push(format!(
                "{}: the differences changed (shrink or update KNOWN_MISMATCHES):\n  recorded {k:?}\n  now      {diff:?}",
                case.name
            )),
            (Some(_), false) => {}
        }
    }
    assert!(
        problems.is_empty(),
        "{}\n\nThe table as it stands today:\n{}",
        problems.join("\n"),
        table.join("\n")
    );
}

/// Every rig's map is whole (no required bone missing or only guessed, so no command warns),
/// its limbs come from names (from the shape on the unnamed rig), and its trunk runs from the
/// truth's hips to its head through every trunk bone, mapped or not, each joint the parent of
/// the next.
#[test]
fn every_map_is_whole_and_its_trunk_runs_from_the_hips_to_the_head() {
    use rigpose::humanoid::{Evidence, HumanBone};
    let mut trunks = BTreeMap::new();
    for case in corpus() {
        let file = load(&case);
        let rig = &file.rig;
        let (map, _) = rigpose::humanoid_map(&file, 0, None).unwrap();
        assert!(map.gaps().is_empty(), "{}: {}", case.name, map.gaps());
        let unnamed = case.name == "unnamed_child";
        for &bone in HumanBone::ALL.iter().filter(|b| b.required()) {
            let trunk = matches!(bone, HumanBone::Hips | HumanBone::Spine | HumanBone::Head);
            let want = if unnamed {
                Some(Evidence::Shape)
            } else if trunk {
                continue;
            } else {
                Some(Evidence::Name)
            };
            assert_eq!(map.evidence(bone), want, "{}: {bone}", case.name);
        }
        // The nearest ancestor that is a joint of the skin.
        let joints = &rig.skins[0].joints;
        let parent = |j: usize| {
            let mut p = rig.skeleton.parent(j);
            while let Some(n) = p.filter(|n| !joints.contains(n)) {
                p = rig.skeleton.parent(n);
            }
            p
        };
        let trunk = map.trunk_joints(parent);
        for pair in trunk.windows(2) {
            assert_eq!(parent(pair[1]), Some(pair[0]), "{}", case.name);
        }
        let names: Vec<&str> = trunk.iter().map(|&j| rig.skeleton.name(j)).collect();
        let truth = case.truth["humanoid"].as_object().unwrap();
        assert_eq!(
            names.first().copied(),
            truth["hips"].as_str(),
            "{}",
            case.name
        );
        assert_eq!(
            names.last().copied(),
            truth["head"].as_str(),
            "{}",
            case.name
        );
        for bone in ["spine", "chest", "upperChest", "neck"] {
            if let Some(j) = truth.get(bone).and_then(Value::as_str) {
                assert!(
                    names.contains(&j),
                    "{}: {bone} {j} not in {names:?}",
                    case.name
                );
            }
        }
        trunks.insert(case.name.clone(), names.join(" "));
    }
    // Unmapped joints on the trunk: assimp's Pelvis_T, UE5's spine_02, spine_04 and neck_02.
    assert_eq!(
        trunks["assimp_pelvis"],
        "Pelvis_L Pelvis_T Spine1 Spine2 Spine3 Spine4 Neck Head"
    );
    assert_eq!(
        trunks["unreal_mannequin"],
        "pelvis spine_01 spine_02 spine_03 spine_04 spine_05 neck_01 neck_02 head"
    );
    assert_eq!(
        trunks["daz_genesis"],
        "hip abdomenLower abdomenUpper chestLower chestUpper neckLower neckUpper head"
    );
}

/// The corpus covers what it is for: each kind of rest pose, axes, units, node form and bone
/// axis, heights from a child's to a tall adult's, fingers, eyes and jaw, and no two rigs with
/// the same skeleton under other names.
#[test]
fn the_corpus_covers_varied_rigs_that_are_not_renamings() {
    let cases = corpus();
    let values = |key: &str| -> BTreeSet<String> {
        cases
            .iter()
            .map(|c| c.truth[key].as_str().unwrap().to_string())
            .collect()
    };
    let set = |v: &[&str]| -> BTreeSet<String> { v.iter().map(|s| s.to_string()).collect() };
    assert_eq!(values("rest_pose"), set(&["A", "T", "down"]));
    assert_eq!(values("skeleton_up"), set(&["+Y", "+Z"]));
    assert_eq!(values("units"), set(&["cm", "m"]));
    assert_eq!(values("nodes"), set(&["matrix", "trs"]));
    assert_eq!(values("bone_axis").len(), 3);
    let heights: Vec<f64> = cases.iter().map(Case::height).collect();
    assert!(heights.iter().any(|&h| h <= 1.25) && heights.iter().any(|&h| h >= 1.9));
    let has = |bone: &str| {
        cases
            .iter()
            .filter(|c| c.truth["humanoid"].get(bone).is_some())
            .count()
    };
    assert!(has("leftIndexProximal") >= 1 && has("jaw") >= 1 && has("leftEye") >= 1);
    // Spines of one to five deforming joints between the hips and the arms.
    let spine_lengths: BTreeSet<u64> = cases
        .iter()
        .map(|c| c.truth["spine_joints"].as_u64().unwrap())
        .collect();
    assert_eq!(spine_lengths, (1..=5).collect());
    // Not renamings: the shape of the tree (joint count and every joint's depth and number of
    // children) and the height differ between every two rigs.
    let mut shapes = BTreeMap::new();
    for c in &cases {
        let file = load(c);
        let rig = &file.rig;
        let joints = &rig.skins[0].joints;
        let depth = |mut j: usize| {
            let mut d = 0;
            while let Some(p) = rig.skeleton.parent(j) {
                d += 1;
                j = p;
            }
            d
        };
        let mut shape: Vec<(usize, usize)> = joints
            .iter()
            .map(|&j| {
                let kids = (0..rig.skeleton.len())
                    .filter(|&k| rig.skeleton.parent(k) == Some(j))
                    .count();
                (depth(j), kids)
            })
            .collect();
        shape.sort();
        let key = (shape, (c.height() * 1000.0).round() as i64);
        if let Some(other) = shapes.insert(key, c.name.clone()) {
            panic!("{} and {other} have the same skeleton", c.name);
        }
    }
}
