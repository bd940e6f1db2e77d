//! Retargeting onto every rig of the corpus (`tests/fixtures/corpus`: twelve exporters' layouts,
//! names, rest poses, axes and units, with their truth maps), from three takes of real motion:
//! CMU 01_01 itself and the two derived from it by `tools/bvh/derive_takes.py` (Biped names in
//! centimetres resting arms down; Unreal names in metres in an A-pose, facing −Z). The written
//! clips are read back with the project's loader and checked against the takes' own joints:
//! - floor: while the take's feet are on its floor, the lowest skinned vertex of the target's
//!   feet is within 2% of the rig's height of its rest floor (both from the truth);
//! - shape: upper arms, forearms, thighs, shins, the spine and the neck point the way the take's
//!   do, within 3°, in each character's humanoid frame (left, up, front: the truth's axes for
//!   the rig, `tests/fixtures/bvh/takes.truth.json`'s for the take, which also gives the take's
//!   humanoid joints), at every sampled frame;
//! - map: each rig's map is its truth's, and a rig whose map lacks a bone (its left forearm's
//!   name taken away) is refused with exit 2 and a line naming the bone.
//!
//! The figures per rig are printed (`cargo test --test retarget_corpus -- --nocapture`);
//! `.ci/check-motion` checks the same retargets, over longer stretches, with three.js and a BVH
//! reader of its own.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use glam::{DVec3, Vec3};
use rigpose::bvh::Bvh;
use rigpose::{instance_geometry, GeometryScratch, Pose, Rig};
use serde_json::Value;

use common::corpus::{axis, corpus, CorpusRig};
use common::run_rigpose;

/// One source take, and how much of it is retargeted and checked.
struct Take {
    /// File in tests/fixtures/bvh.
    file: &'static str,
    /// `--range` given to retarget (frames), if not the whole take.
    range: Option<(usize, usize)>,
    /// Check every `step`-th frame.
    step: usize,
    /// `--fps` given to retarget (keys at every `step`-th frame, or more often).
    fps: Option<u32>,
}

const TAKES: &[Take] = &[
    Take {
        file: "01_01.bvh",
        // 4 s at 120 fps: standing, then the first steps.
        range: Some((0, 479)),
        step: 12,
        fps: Some(10),
    },
    Take {
        file: "cmu_01_01_biped_cm.bvh",
        range: None,
        step: 4,
        fps: None,
    },
    Take {
        file: "cmu_01_01_unreal_m.bvh",
        range: None,
        step: 4,
        fps: None,
    },
];

/// What the test knows of a take independently of rigpose (`takes.truth.json`, written by
/// `tools/bvh/derive_takes.py`): its humanoid joints and its rest axes.
struct TakeTruth {
    bones: BTreeMap<String, String>,
    /// Left, up, front.
    axes: [DVec3; 3],
}

fn take_truth(file: &str) -> TakeTruth {
    let all: Value =
        serde_json::from_slice(&std::fs::read(fixture("takes.truth.json")).unwrap()).unwrap();
    let t = &all[file];
    let bones = t["humanoid"]
        .as_object()
        .unwrap_or_else(|| panic!("takes.truth.json has no {file}"))
        .iter()
        .map(|(b, j)| (b.clone(), j.as_str().unwrap().to_string()))
        .collect();
    let axes = ["left", "up", "front"].map(|k| axis(t[k].as_str().unwrap()).as_dvec3());
    TakeTruth { bones, axes }
}

/// The directions compared: (name, from bone, to bones: the first the rig maps).
const LIMBS: &[(&str, &str, &[&str])] = &[
    ("left upper arm", "leftUpperArm", &["leftLowerArm"]),
    ("left forearm", "leftLowerArm", &["leftHand"]),
    ("right upper arm", "rightUpperArm", &["rightLowerArm"]),
    ("right forearm", "rightLowerArm", &["rightHand"]),
    ("left thigh", "leftUpperLeg", &["leftLowerLeg"]),
    ("left shin", "leftLowerLeg", &["leftFoot"]),
    ("right thigh", "rightUpperLeg", &["rightLowerLeg"]),
    ("right shin", "rightLowerLeg", &["rightFoot"]),
    ("spine", "spine", &["chest", "upperChest", "neck", "head"]),
    ("neck", "neck", &["head"]),
];

/// Frames of a take's first second: its feet are down and the median of their lowest point is
/// its floor (01_01 starts standing still).
fn standing_frames(bvh: &Bvh) -> usize {
    (1.0 / bvh.frame_time()).round() as usize
}

/// What one retarget measured.
#[derive(Debug, Clone, Default)]
struct Figures {
    /// Worst (signed) lowest foot vertex above the floor, as a fraction of the height.
    floor: f64,
    /// Frames with the take's feet down.
    down: usize,
    /// At the worst frame: the frame and the take's own lowest foot joint above its floor, as
    /// a fraction of its height (a take's toe dips below its floor now and then, and the
    /// target follows it, scaled).
    worst_frame: usize,
    take_there: f64,
    /// Worst direction error (degrees) and the limb.
    angle: f64,
    limb: &'static str,
    /// Frames compared.
    frames: usize,
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn fixture(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bvh")
        .join(file)
}

/// The truth joint of `bone`, if the rig has one.
fn truth_joint<'a>(rig: &'a CorpusRig, bone: &str) -> Option<&'a str> {
    rig.truth["humanoid"].get(bone).and_then(Value::as_str)
}

/// Per primitive of each mesh instance, which vertices belong to the feet: their strongest
/// influence is a foot or toes joint or a joint below one.
fn feet_vertices(rig: &Rig, feet: &[usize]) -> Vec<Vec<Vec<bool>>> {
    let below_feet = |mut n: usize| loop {
        if feet.contains(&n) {
            return true;
        }
        match rig.skeleton.parent(n) {
            Some(p) => n = p,
            None => return false,
        }
    };
    rig.instances
        .iter()
        .map(|inst| {
            rig.meshes[inst.mesh]
                .primitives
                .iter()
                .map(|prim| {
                    let (Some(skin), Some(infl)) = (inst.skin, &prim.influences) else {
                        return vec![false; prim.positions.len()];
                    };
                    let joints = &rig.skins[skin].joints;
                    (0..prim.positions.len())
                        .map(|v| {
                            let mut best = (0.0f32, None);
                            for set in &infl.sets {
                                for k in 0..4 {
                                    if set.weights[v][k] > best.0 {
                                        best = (set.weights[v][k], Some(set.joints[v][k]));
                                    }
                                }
                            }
                            best.1.is_some_and(|j| below_feet(joints[j as usize]))
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// The lowest of the masked vertices of `rig` in `pose` along `up`.
fn lowest_feet_vertex(rig: &Rig, pose: &Pose, mask: &[Vec<Vec<bool>>], up: Vec3) -> f32 {
    let w = common::world(rig, pose);
    let (mut scratch, mut prims) = (GeometryScratch::default(), Vec::new());
    let mut low = f32::INFINITY;
    for (inst, masks) in rig.instances.iter().zip(mask) {
        instance_geometry(rig, &w, inst, &mut scratch, &mut prims);
        for (p, m) in prims.iter().zip(masks) {
            for (v, &feet) in p.positions.iter().zip(m) {
                if feet {
                    low = low.min(v.dot(up));
                }
            }
        }
    }
    assert!(low.is_finite(), "no foot vertex");
    low
}

/// Retargets `take` onto `rig` and measures the written clip.
fn measure(take: &Take, known: &TakeTruth, bvh: &Bvh, rig: &CorpusRig, dir: &Path) -> Figures {
    let stem = take.file.trim_end_matches(".bvh");
    let out = dir.join(format!("{}.{stem}.glb", rig.name));
    let mut args = vec![
        "retarget".to_string(),
        s(&rig.model).to_string(),
        "--from".into(),
        s(&fixture(take.file)).to_string(),
        "--name".into(),
        "Take".into(),
        "-o".into(),
        s(&out).to_string(),
        "-q".into(),
    ];
    if let Some((a, b)) = take.range {
        args.extend(["--range".into(), format!("{a}..{b}")]);
    }
    if let Some(fps) = take.fps {
        args.extend(["--fps".into(), fps.to_string()]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = run_rigpose(&args);
    assert_eq!(
        run.code, 0,
        "{} onto {}: {}",
        take.file, rig.name, run.stderr
    );
    let file = rigpose::load(&out).unwrap();
    let written = &file.rig;
    let node = |name: &str| common::node(written, name);
    // The rig's frame, floor and height from its truth.
    let truth = &rig.truth;
    let [left, up, front] = ["left", "up", "front"].map(|k| axis(truth[k].as_str().unwrap()));
    let (floor, height) = (
        truth["floor"].as_f64().unwrap() as f32,
        truth["height"].as_f64().unwrap() as f32,
    );
    let feet: Vec<usize> = ["leftFoot", "rightFoot", "leftToes", "rightToes"]
        .iter()
        .filter_map(|b| truth_joint(rig, b))
        .map(node)
        .collect();
    let mask = feet_vertices(written, &feet);
    // The take's floor, feet and frame.
    let source = |bone: &str| {
        known.bones.get(bone).map(|j| {
            bvh.find_joint(j)
                .unwrap_or_else(|| panic!("{}: {j}", take.file))
        })
    };
    let take_feet: Vec<usize> = ["leftFoot", "rightFoot", "leftToes", "rightToes"]
        .iter()
        .filter_map(|b| source(b))
        .collect();
    let lowest_take_foot = |f: usize| {
        let p = bvh.world_positions(f).unwrap();
        take_feet
            .iter()
            .map(|&j| p[j].dot(known.axes[1]))
            .fold(f64::INFINITY, f64::min)
    };
    let mut standing: Vec<f64> = (0..standing_frames(bvh)).map(lowest_take_foot).collect();
    standing.sort_by(f64::total_cmp);
    let take_floor = standing[standing.len() / 2];
    let take_height = {
        let h: Vec<f64> = bvh
            .world_positions(0)
            .unwrap()
            .iter()
            .map(|p| p.dot(known.axes[1]))
            .collect();
        h.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - h.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let clip = written.find_animation("Take").unwrap();
    let (first, last) = take.range.unwrap_or((0, bvh.frame_count() - 1));
    let mut fig = Figures::default();
    let mut pose = Pose::rest(&written.skeleton);
    for f in (first..=last).step_by(take.step) {
        let t = ((f - first) as f64 * bvh.frame_time()) as f32;
        pose.clone_from(&Pose::rest(&written.skeleton));
        written.animations[clip].sample_into(t, &mut pose).unwrap();
        // Floor, while the take's feet are down.
        if lowest_take_foot(f) - take_floor < 0.015 * take_height {
            let d = ((lowest_feet_vertex(written, &pose, &mask, up) - floor) / height) as f64;
            if d.abs() > fig.floor.abs() {
                fig.floor = d;
                fig.worst_frame = f;
                fig.take_there = (lowest_take_foot(f) - take_floor) / take_height;
            }
            fig.down += 1;
        }
        // Shape, at every sampled frame.
        let w = common::world(written, &pose);
        let at = |joint: &str| Vec3::from(w.matrices[node(joint)].translation);
        let p = bvh.world_positions(f).unwrap();
        for &(limb, from, to) in LIMBS {
            let (Some(a), Some(b)) = (
                truth_joint(rig, from),
                to.iter().find_map(|&b| truth_joint(rig, b).map(|j| (b, j))),
            ) else {
                continue;
            };
            let (to_bone, b) = b;
            let d = at(b) - at(a);
            let target = DVec3::new(d.dot(left) as f64, d.dot(up) as f64, d.dot(front) as f64);
            let (sa, sb) = (source(from).unwrap(), source(to_bone).unwrap());
            let e = p[sb] - p[sa];
            let take_dir = DVec3::new(
                e.dot(known.axes[0]),
                e.dot(known.axes[1]),
                e.dot(known.axes[2]),
            );
            let angle = target
                .normalize()
                .dot(take_dir.normalize())
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            if angle > fig.angle {
                fig.angle = angle;
                fig.limb = limb;
            }
        }
        fig.frames += 1;
    }
    fig
}

#[test]
fn three_takes_drive_every_corpus_rig_on_its_floor_in_the_takes_shape() {
    let dir = tempfile::tempdir().unwrap();
    let rigs = corpus();
    let takes: Vec<(&Take, TakeTruth, Bvh)> = TAKES
        .iter()
        .map(|t| {
            let bvh = rigpose::bvh::read(&fixture(t.file)).unwrap().bvh;
            (t, take_truth(t.file), bvh)
        })
        .collect();
    // The takes' maps as rigpose detects them are the ones this test knows; their axes are
    // their rest's (left from the right thigh to the left, up from the hips to the head).
    for (take, known, bvh) in &takes {
        let bs = bvh.to_skeleton();
        let map = rigpose::detect_map(&bs.skeleton, &bs.joint_nodes);
        let detected: BTreeMap<String, String> = map
            .iter()
            .map(|(b, n)| (b.name().to_string(), bs.skeleton.name(n).to_string()))
            .collect();
        assert_eq!(detected, known.bones, "{}", take.file);
        let rest = bvh.rest_positions();
        let j = |bone: &str| rest[bvh.find_joint(&known.bones[bone]).unwrap()];
        let l = (j("leftUpperLeg") - j("rightUpperLeg")).normalize();
        let u = (j("head") - j("hips")).normalize();
        assert!(
            l.dot(known.axes[0]) > 0.99 && u.dot(known.axes[1]) > 0.99,
            "{}",
            take.file
        );
    }
    // Every (rig, take), on two threads.
    let jobs: Vec<(usize, usize)> = (0..rigs.len())
        .flat_map(|r| (0..takes.len()).map(move |t| (r, t)))
        .collect();
    let next = Mutex::new(0usize);
    let results = Mutex::new(BTreeMap::new());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| loop {
                let k = {
                    let mut n = next.lock().unwrap();
                    *n += 1;
                    *n - 1
                };
                let Some(&(r, t)) = jobs.get(k) else {
                    break;
                };
                let (take, known, bvh) = &takes[t];
                let fig = measure(take, known, bvh, &rigs[r], dir.path());
                results.lock().unwrap().insert((r, t), fig);
            });
        }
    });
    let results = results.into_inner().unwrap();
    let mut table = vec![
        "| rig | take | worst foot vertex off the floor, feet down (frames) | the take's feet there (frame) | worst direction (frames) |".to_string(),
        "|---|---|---|---|---|".to_string(),
    ];
    let mut failures = Vec::new();
    for ((r, t), fig) in &results {
        let (rig, take) = (&rigs[*r], takes[*t].0);
        table.push(format!(
            "| {} | {} | {:+.2}% ({}) | {:+.2}% ({}) | {:.3}° {} ({}) |",
            rig.name,
            take.file,
            100.0 * fig.floor,
            fig.down,
            100.0 * fig.take_there,
            fig.worst_frame,
            fig.angle,
            fig.limb,
            fig.frames
        ));
        if fig.down < 10 || fig.floor.abs() >= 0.02 {
            failures.push(format!(
                "{} from {}: foot {:+.2}% of the height off the floor over {} frames",
                rig.name,
                take.file,
                100.0 * fig.floor,
                fig.down
            ));
        }
        if fig.angle >= 3.0 {
            failures.push(format!(
                "{} from {}: {} {:.2}° off the take's",
                rig.name, take.file, fig.limb, fig.angle
            ));
        }
    }
    eprintln!("{}", table.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `rig`'s model with the names of its left forearm (the truth's joint and the in-chain joints
/// down to the hand) taken away, in `dir`.
fn without_forearm_names(rig: &CorpusRig, dir: &Path) -> PathBuf {
    let truth = |b: &str| truth_joint(rig, b).unwrap().to_string();
    let (forearm, hand) = (truth("leftLowerArm"), truth("leftHand"));
    let rename = |doc: &mut Value| {
        let nodes = doc["nodes"].as_array_mut().unwrap();
        let index = |name: &str| nodes.iter().position(|n| n["name"] == name).unwrap();
        let parent = |nodes: &[Value], k: usize| {
            nodes.iter().position(|n| {
                n["children"]
                    .as_array()
                    .is_some_and(|c| c.iter().any(|c| c.as_u64() == Some(k as u64)))
            })
        };
        let (top, mut k) = (index(&forearm), index(&hand));
        let mut renamed = 0;
        while k != top {
            k = parent(nodes, k).expect("the hand is below the forearm");
            nodes[k]["name"] = Value::from(format!("joint{k}"));
            renamed += 1;
        }
        assert!(renamed >= 1);
    };
    let file = rig.model.file_name().unwrap();
    let out = dir.join(file);
    if rig.model.extension().is_some_and(|e| e == "glb") {
        let mut glb = common::glb::Glb::read(&rig.model);
        rename(&mut glb.json);
        glb.write(&out);
    } else {
        let mut doc: Value = serde_json::from_slice(&std::fs::read(&rig.model).unwrap()).unwrap();
        rename(&mut doc);
        for buffer in doc["buffers"].as_array().unwrap() {
            if let Some(uri) = buffer["uri"].as_str().filter(|u| !u.starts_with("data:")) {
                std::fs::copy(rig.model.with_file_name(uri), dir.join(uri)).unwrap();
            }
        }
        std::fs::write(&out, serde_json::to_vec(&doc).unwrap()).unwrap();
    }
    out
}

#[test]
fn each_rig_maps_as_its_truth_says_and_one_that_lacks_a_bone_is_refused_naming_it() {
    let take = fixture("cmu_01_01_biped_cm.bvh");
    for rig in corpus() {
        // The map retargeting uses is the truth's.
        let file = rigpose::load(&rig.model).unwrap();
        let (map, _) = rigpose::humanoid_map(&file, 0, None).unwrap();
        let detected: BTreeMap<&str, &str> = map
            .iter()
            .map(|(b, n)| (b.name(), file.rig.skeleton.name(n)))
            .collect();
        let truth: BTreeMap<&str, &str> = rig.truth["humanoid"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(b, j)| (b.as_str(), j.as_str().unwrap()))
            .collect();
        assert_eq!(detected, truth, "{}", rig.name);
        // The unnamed rig maps by its shape: names cannot take a bone from it.
        if rig.name == "unnamed_child" {
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        let model = without_forearm_names(&rig, dir.path());
        let out = dir.path().join("out.glb");
        let run = run_rigpose(&["retarget", s(&model), "--from", s(&take), "-o", s(&out)]);
        assert_eq!(run.code, 2, "{}: {}", rig.name, run.stderr);
        assert_eq!(
            run.stderr.trim_end(),
            format!(
                "rigpose: error: {}: humanoid map: leftLowerArm only guessed; name it with --map MAP.toml",
                model.display()
            ),
            "{}",
            rig.name
        );
        assert!(!out.exists(), "{}", rig.name);
    }
}

/// `--contacts feet` on rigs whose legs are short for their hips: CMU 01_01's right foot is
/// planted with a straight leg over frames 841..1042, which the hip joints of these rigs stand
/// further from than their legs reach. The written clip, sampled back at every fourth frame of
/// every contact, keeps each foot joint within 1e-3 of the rig's height of the position the
/// report says it is held at (before the hips were let down, the foot slid by up to 1.3%); the
/// report says the hips came down, by no more than a tenth of a leg.
#[test]
fn planted_feet_stay_where_they_are_held_on_rigs_whose_legs_fall_short() {
    let dir = tempfile::tempdir().unwrap();
    let rigs = corpus();
    for name in ["biped_max", "lowpoly_chibi", "maya_humanik", "vroid_avatar"] {
        let rig = rigs.iter().find(|r| r.name == name).unwrap();
        let out = dir.path().join(format!("{name}.held.glb"));
        let report = dir.path().join(format!("{name}.held.json"));
        let run = run_rigpose(&[
            "retarget",
            s(&rig.model),
            "--from",
            s(&fixture("01_01.bvh")),
            "--range",
            "820..1060",
            "--contacts",
            "feet",
            "--name",
            "Take",
            "--report",
            s(&report),
            "-o",
            s(&out),
            "-q",
        ]);
        assert_eq!(run.code, 0, "{name}: {}", run.stderr);
        let r: Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
        let c = &r["contacts"];
        let contacts = c["contacts"].as_array().unwrap();
        assert!(!contacts.is_empty(), "{name}: no contact held");
        let lowered = c["lowered_frames"].as_u64().unwrap();
        let lowering = c["worst_lowering"].as_f64().unwrap();
        assert!(
            lowered > 0 && lowering > 0.0,
            "{name}: the hips were not let down: {c}"
        );
        assert!(lowering < 0.1, "{name}: hips let down by {lowering} × size");
        let dt = r["duration"].as_f64().unwrap() / (r["frames"].as_f64().unwrap() - 1.0);
        let mut frames = Vec::new();
        for contact in contacts {
            let (a, b) = (
                contact["start"].as_u64().unwrap(),
                contact["end"].as_u64().unwrap(),
            );
            frames.extend((a..=b).step_by(4).map(|f| (f, contact)));
        }
        let times: Vec<String> = frames
            .iter()
            .map(|(f, _)| format!("{:.6}", *f as f64 * dt))
            .collect();
        let snap = dir.path().join(format!("{name}.joints.json"));
        let run = run_rigpose(&[
            "snapshot",
            s(&out),
            "--animation",
            "Take",
            "--times",
            &times.join(","),
            "-o",
            s(&snap),
            "-q",
        ]);
        assert_eq!(run.code, 0, "{name}: {}", run.stderr);
        let snap: Value = serde_json::from_slice(&std::fs::read(&snap).unwrap()).unwrap();
        let height = rig.truth["height"].as_f64().unwrap();
        let mut worst = (0.0f64, 0u64);
        for ((f, contact), frame) in frames.iter().zip(snap["frames"].as_array().unwrap()) {
            let bone = if contact["side"] == "left" {
                "leftFoot"
            } else {
                "rightFoot"
            };
            let joint = truth_joint(rig, bone).unwrap();
            let p = &frame["joints"][joint]["position"];
            let d: f64 = (0..3)
                .map(|k| {
                    (p[k].as_f64().unwrap() - contact["position"][k].as_f64().unwrap()).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            if d > worst.0 {
                worst = (d, *f);
            }
        }
        println!(
            "{name}: {} contacts, foot at most {:.2e} × height from its held place (frame {}), hips let down in {lowered} frames by up to {lowering:.2e} × size",
            contacts.len(),
            worst.0 / height,
            worst.1
        );
        assert!(
            worst.0 < 1e-3 * height,
            "{name}: a held foot is {} from its place at frame {}",
            worst.0,
            worst.1
        );
    }
}

/// The hips come down only as far as the held feet need, eased in and out over the contacts'
/// blend (smoothstep over 0.1 s: at most 1.5/13 of the lowering a frame at 120 fps). Measured as
/// the hips joint's world position in the held clip against the same retarget without contacts,
/// at every frame of a stretch with straight-legged plants: an ease cut short (the hips snapping
/// back by up to 77% of their lowering in one frame, as the frames outside every contact's blend
/// once were left unlowered) fails.
#[test]
fn the_hips_come_down_and_up_without_a_pop_on_rigs_of_other_units_and_proportions() {
    let dir = tempfile::tempdir().unwrap();
    let rigs = corpus();
    for name in ["biped_max", "lowpoly_chibi", "vroid_avatar"] {
        let rig = rigs.iter().find(|r| r.name == name).unwrap();
        let hips = truth_joint(rig, "hips").unwrap();
        let take = fixture("01_01.bvh");
        let mut tracks = Vec::new();
        for held in [false, true] {
            let out = dir.path().join(format!("{name}.{held}.glb"));
            let mut args = vec![
                "retarget",
                s(&rig.model),
                "--from",
                s(&take),
                "--range",
                "1700..2200",
                "--name",
                "Take",
                "-o",
                s(&out),
                "-q",
            ];
            if held {
                args.extend(["--contacts", "feet"]);
            }
            let run = run_rigpose(&args);
            assert_eq!(run.code, 0, "{name}: {}", run.stderr);
            let snap = dir.path().join(format!("{name}.{held}.json"));
            let run = run_rigpose(&[
                "snapshot",
                s(&out),
                "--animation",
                "Take",
                "--frames",
                "501",
                "-o",
                s(&snap),
                "-q",
            ]);
            assert_eq!(run.code, 0, "{name}: {}", run.stderr);
            let snap: Value = serde_json::from_slice(&std::fs::read(&snap).unwrap()).unwrap();
            let track: Vec<DVec3> = snap["frames"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| {
                    let p = &f["joints"][hips]["position"];
                    DVec3::new(
                        p[0].as_f64().unwrap(),
                        p[1].as_f64().unwrap(),
                        p[2].as_f64().unwrap(),
                    )
                })
                .collect();
            tracks.push(track);
        }
        let lowering: Vec<f64> = tracks[0]
            .iter()
            .zip(&tracks[1])
            .map(|(free, held)| (*free - *held).length())
            .collect();
        let most = lowering.iter().cloned().fold(0.0, f64::max);
        let (step, at) = lowering
            .windows(2)
            .enumerate()
            .map(|(f, w)| ((w[1] - w[0]).abs(), f + 1))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        let height = rig.truth["height"].as_f64().unwrap();
        println!(
            "{name}: hips let down by up to {:.2e} × height, at most {:.0}% of that in one frame (frame {at})",
            most / height,
            100.0 * step / most
        );
        assert!(most > 1e-3 * height, "{name}: the hips were not let down");
        assert!(
            step < 0.2 * most,
            "{name}: the hips moved by {step} (of a lowering of {most}) in one frame, at frame {at} of 1700..2200"
        );
    }
}
