//! Humanoid-frame rotations give the same look on every rig: on each rig of the corpus
//! (different joint axes, rest poses, up axes, units and exporters), the same
//! `--rotate-humanoid` edits put the limbs in the same directions of the character's own axes,
//! as read back from the written file.

mod common;

use std::path::Path;

use common::run_rigpose;
use serde_json::Value;

/// A truth's axis as f64 components.
fn axis(text: &str) -> [f64; 3] {
    let v = common::corpus::axis(text);
    [v.x as f64, v.y as f64, v.z as f64]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = dot(v, v).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

fn degrees_between(a: [f64; 3], b: [f64; 3]) -> f64 {
    dot(unit(a), unit(b)).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The world positions `inspect --json` reads from the written file `out`: a lookup of a
/// humanoid bone's joint (named by `bones`, the truth's map).
fn written_positions(out: &Path) -> impl Fn(&serde_json::Map<String, Value>, &str) -> [f64; 3] {
    let run = run_rigpose(&["inspect", out.to_str().unwrap(), "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let report: Value = serde_json::from_str(&run.stdout).unwrap();
    let name = out.display().to_string();
    move |bones, bone| {
        let joint = bones[bone].as_str().unwrap();
        let j = report["skins"][0]["joints"]
            .as_array()
            .unwrap()
            .iter()
            .find(|j| j["name"] == joint)
            .unwrap_or_else(|| panic!("{name}: no joint {joint}"));
        let p = &j["world_position"];
        [0, 1, 2].map(|k| p[k].as_f64().unwrap())
    }
}

#[test]
fn the_same_humanoid_rotations_give_the_same_limb_directions_on_every_rig() {
    let (s, c) = (0.5f64, (3.0f64).sqrt() / 2.0);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // (from bone, to bone, expected direction in the character's axes: left, up, front).
    let expected: [(&str, &str, [f64; 3]); 3] = [
        // About Z by -60°: the left arm lowered from the T.
        ("leftUpperArm", "leftLowerArm", [s, -c, 0.0]),
        // Then about Y by -45° from it: the forearm bent forward.
        ("leftLowerArm", "leftHand", [h * s, -h * c, h]),
        // About X by -30°: the right leg raised forward.
        ("rightUpperLeg", "rightLowerLeg", [0.0, -c, s]),
    ];
    let mut worst = Vec::new();
    for rig in common::corpus::corpus() {
        let (model, truth) = (&rig.model, &rig.truth);
        let dir = tempfile::tempdir().unwrap();
        let map = &rig.map;
        let bones = truth["humanoid"].as_object().unwrap();
        let out = dir.path().join("posed.glb");
        let run = run_rigpose(&[
            "pose",
            model.to_str().unwrap(),
            "--humanoid",
            map.to_str().unwrap(),
            "--rotate-humanoid",
            "@leftUpperArm=0,0,-60",
            "--rotate-humanoid",
            "@leftLowerArm=0,-45,0",
            "--rotate-humanoid",
            "@rightUpperLeg=-30,0,0",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.code, 0, "{}: {}", model.display(), run.stderr);
        // Where the written file puts the joints.
        let at = written_positions(&out);
        let position = |bone: &str| at(bones, bone);
        let (left, up, front) = (
            axis(truth["left"].as_str().unwrap()),
            axis(truth["up"].as_str().unwrap()),
            axis(truth["front"].as_str().unwrap()),
        );
        let mut rig_worst = (0.0f64, "");
        for (from, to, want) in expected {
            let (a, b) = (position(from), position(to));
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let local = [dot(d, left), dot(d, up), dot(d, front)];
            let err = degrees_between(local, want);
            if err > rig_worst.0 {
                rig_worst = (err, from);
            }
        }
        worst.push((truth["rig"].as_str().unwrap().to_string(), rig_worst));
    }
    let report: Vec<String> = worst
        .iter()
        .map(|(rig, (e, bone))| format!("{rig}: {e:.3}° ({bone})"))
        .collect();
    println!("{}", report.join("\n"));
    assert!(
        worst.iter().all(|(_, (e, _))| *e < 2.0),
        "limb directions differ from the humanoid frame's by more than 2°:\n{}",
        report.join("\n")
    );
}

#[test]
fn a_pose_file_in_the_humanoid_frame_writes_what_the_command_line_does() {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
    let dir = tempfile::tempdir().unwrap();
    let pose = dir.path().join("pose.json");
    std::fs::write(
        &pose,
        r#"{"version": 1, "joints": {"@leftUpperArm": {"rotate": {"euler_deg": [0, 0, -60], "frame": "humanoid"}}}}"#,
    )
    .unwrap();
    let (a, b) = (dir.path().join("a.glb"), dir.path().join("b.glb"));
    let m = model.to_str().unwrap();
    let run = run_rigpose(&[
        "pose",
        m,
        "--pose",
        pose.to_str().unwrap(),
        "-o",
        a.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let run = run_rigpose(&[
        "pose",
        m,
        "--rotate-humanoid",
        "@leftUpperArm=0,0,-60",
        "-o",
        b.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&model).unwrap());
    // A rig without the bones the frame needs is refused with the fix.
    let (_d, stick) = common::write_gltf(&serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": [{"name": "a", "children": [1]}, {"name": "b", "translation": [0, 1, 0]}],
        "scene": 0,
        "scenes": [{"nodes": [0]}]
    }));
    let run = run_rigpose(&[
        "pose",
        stick.to_str().unwrap(),
        "--rotate-humanoid",
        "a=0,0,30",
        "-o",
        dir.path().join("c.glb").to_str().unwrap(),
    ]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(run.stderr.contains("--humanoid MAP.toml"), "{}", run.stderr);
}

/// The limb segments whose directions a humanoid pose sets: (from bone, to bone).
const LIMBS: [(&str, &str); 8] = [
    ("leftUpperArm", "leftLowerArm"),
    ("leftLowerArm", "leftHand"),
    ("rightUpperArm", "rightLowerArm"),
    ("rightLowerArm", "rightHand"),
    ("leftUpperLeg", "leftLowerLeg"),
    ("leftLowerLeg", "leftFoot"),
    ("rightUpperLeg", "rightLowerLeg"),
    ("rightLowerLeg", "rightFoot"),
];

/// The directions of [`LIMBS`] in the character's axes (left, up, front) after posing `model`
/// with `pose` (and `map`, when given), read back from the written file.
fn limb_directions(
    model: &Path,
    map: Option<&Path>,
    pose: &Path,
    axes: [[f64; 3]; 3],
    bones: &serde_json::Map<String, Value>,
) -> Vec<[f64; 3]> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("posed.glb");
    let mut args = vec!["pose", model.to_str().unwrap()];
    if let Some(map) = map {
        args.extend(["--humanoid", map.to_str().unwrap()]);
    }
    args.extend([
        "--pose",
        pose.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let run = run_rigpose(&args);
    assert_eq!(run.code, 0, "{}: {}", model.display(), run.stderr);
    let at = written_positions(&out);
    let position = |bone: &str| at(bones, bone);
    LIMBS
        .iter()
        .map(|(from, to)| {
            let (a, b) = (position(from), position(to));
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            [dot(d, axes[0]), dot(d, axes[1]), dot(d, axes[2])]
        })
        .collect()
}

#[test]
fn the_shipped_pose_files_give_the_same_look_on_every_rig() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sample = root.join("samples/humanoid.glb");
    // The sample's bones: VRM names to its joints (it faces +Z, its left is +X).
    let run = run_rigpose(&["inspect", sample.to_str().unwrap(), "--humanoid", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let sample_map: Value = serde_json::from_str(&run.stdout).unwrap();
    let sample_bones = sample_map["humanoid"].as_object().unwrap().clone();
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let rigs = common::corpus::corpus();
    let mut report = Vec::new();
    let mut worst_all = 0.0f64;
    // walk-mid.json starts from the sample's own Walk clip, which other rigs do not have.
    for name in ["wave", "crouch", "tpose-to-apose"] {
        let pose = root.join(format!("samples/poses/{name}.json"));
        let want = limb_directions(&sample, None, &pose, identity, &sample_bones);
        for rig in &rigs {
            let t = &rig.truth;
            let axes = ["left", "up", "front"].map(|k| axis(t[k].as_str().unwrap()));
            let bones = t["humanoid"].as_object().unwrap();
            let got = limb_directions(&rig.model, Some(&rig.map), &pose, axes, bones);
            let (err, limb) = got
                .iter()
                .zip(&want)
                .zip(LIMBS)
                .map(|((g, w), (from, _))| (degrees_between(*g, *w), from))
                .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
            worst_all = worst_all.max(err);
            report.push(format!("{name} on {}: {err:.3}° ({limb})", rig.name));
        }
    }
    println!("{}", report.join("\n"));
    assert!(
        worst_all < 2.0,
        "a shipped pose's limbs differ from the sample's by more than 2°:\n{}",
        report.join("\n")
    );
}
