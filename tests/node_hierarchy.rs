//! Files without a skin pose: animated props, a face mesh with morph targets and no skin, node
//! hierarchies. Their nodes pose as joints (FK, edits, IK on a node chain, animations, morph
//! weights), and inspect counts every channel and gives every clip's length.

mod common;

use std::path::Path;

use common::{run_rigpose, Builder};
use serde_json::{json, Value};

/// A lamp: `Base` → `Arm` (1 up) → `Lid` (1 up), `Lid` drawing a triangle with one morph
/// target and no skin; clip `Spin` turns `Arm` and animates the morph weight, clip `Pointer`
/// has only a KHR_animation_pointer channel lasting 2.5 s.
fn lamp() -> Value {
    let mut b = Builder::default();
    let pos = b.floats("VEC3", &[-0.2, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3, 0.0]);
    let delta = b.floats("VEC3", &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.0]);
    let times = b.floats("SCALAR", &[0.0, 1.0]);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let turns = b.floats("VEC4", &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -half, half]);
    let weights = b.floats("SCALAR", &[0.0, 1.0]);
    let pointer_times = b.floats("SCALAR", &[0.0, 2.5]);
    let cutoffs = b.floats("SCALAR", &[0.1, 0.9]);
    b.document(json!({
        "extensionsUsed": ["KHR_animation_pointer"],
        "materials": [{"alphaMode": "MASK"}],
        "meshes": [{"name": "Shade", "primitives": [{"attributes": {"POSITION": pos},
                    "material": 0, "targets": [{"POSITION": delta}]}],
                    "weights": [0.0], "extras": {"targetNames": ["Open"]}}],
        "nodes": [
            {"name": "Base", "children": [1]},
            {"name": "Arm", "translation": [0.0, 1.0, 0.0], "children": [2]},
            {"name": "Lid", "translation": [0.0, 1.0, 0.0], "mesh": 0}
        ],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "animations": [
            {"name": "Spin",
             "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}},
                          {"sampler": 1, "target": {"node": 2, "path": "weights"}}],
             "samplers": [{"input": times, "output": turns},
                          {"input": times, "output": weights}]},
            {"name": "Pointer",
             "channels": [{"sampler": 0, "target": {"path": "pointer", "extensions":
                 {"KHR_animation_pointer": {"pointer": "/materials/0/alphaCutoff"}}}}],
             "samplers": [{"input": pointer_times, "output": cutoffs}]}
        ]
    }))
}

fn read_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap();
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

fn inspect(path: &Path, extra: &[&str]) -> Value {
    let run = run_rigpose(&[&["inspect", path.to_str().unwrap(), "--json"], extra].concat());
    assert_eq!(run.code, 0, "{}", run.stderr);
    serde_json::from_str(&run.stdout).unwrap()
}

fn joint_position(report: &Value, name: &str) -> [f32; 3] {
    let joint = report["skins"][0]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == name)
        .unwrap_or_else(|| panic!("no {name}"));
    let p = &joint["world_position"];
    [0, 1, 2].map(|k| p[k].as_f64().unwrap() as f32)
}

fn close(a: [f32; 3], b: [f32; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-4)
}

#[test]
fn a_prop_without_a_skin_inspects_its_nodes_channels_and_clip_lengths() {
    let (_dir, path) = common::write_gltf(&lamp());
    let report = inspect(&path, &[]);
    let skin = &report["skins"][0];
    assert_eq!(skin["node_hierarchy"], true, "{skin}");
    assert_eq!(skin["joints"].as_array().unwrap().len(), 3);
    assert!(close(joint_position(&report, "Lid"), [0.0, 2.0, 0.0]));
    let clips = report["animations"].as_array().unwrap();
    // The weights channel counts; the pointer clip lasts as long as its keys.
    assert_eq!(clips[0]["channels"], 2, "{}", clips[0]);
    assert_eq!(clips[1]["channels"], 1, "{}", clips[1]);
    assert_eq!(clips[1]["duration"], 2.5, "{}", clips[1]);
    // Sampled at its end, the clip turns the arm a quarter, bringing the lid to +X.
    let posed = inspect(&path, &["--animation", "Spin", "--time", "1"]);
    assert!(
        close(joint_position(&posed, "Lid"), [1.0, 1.0, 0.0]),
        "{posed}"
    );
    assert!(close(joint_position(&posed, "Arm"), [0.0, 1.0, 0.0]));
}

#[test]
fn a_prop_without_a_skin_poses_renders_and_snapshots() {
    let (dir, path) = common::write_gltf(&lamp());
    let model = path.to_str().unwrap();
    let out = dir.path().join("turned.glb");
    let run = run_rigpose(&[
        "pose",
        model,
        "--rotate",
        "Arm=0,0,90",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let written = read_json(&out);
    assert!(written.get("skins").is_none(), "no skin is added");
    let r: Vec<f64> = written["nodes"][1]["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let half = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (r[2] - half).abs() < 1e-6 && (r[3] - half).abs() < 1e-6,
        "{r:?}"
    );
    // The lid went round to -X, as a reader of the written file sees it.
    let report = inspect(&out, &[]);
    assert!(
        close(joint_position(&report, "Lid"), [-1.0, 1.0, 0.0]),
        "{report}"
    );

    // An animation's pose with its morph weight is written; the morph-only mesh bakes.
    let clip = dir.path().join("clip.glb");
    let run = run_rigpose(&[
        "pose",
        model,
        "--animation",
        "Spin",
        "--time",
        "1",
        "-o",
        clip.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(read_json(&clip)["nodes"][2]["weights"], json!([1]));
    let baked = dir.path().join("baked.glb");
    let run = run_rigpose(&[
        "pose",
        model,
        "--animation",
        "Spin",
        "--time",
        "1",
        "--bake",
        "-o",
        baked.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let doc = read_json(&baked);
    let lid = &doc["nodes"][2];
    assert!(lid.get("weights").is_none(), "{lid}");
    let mesh = lid["mesh"].as_u64().unwrap() as usize;
    assert_ne!(mesh, 0, "the node draws the baked copy");
    assert!(doc["meshes"][mesh]["primitives"][0]
        .get("targets")
        .is_none());
    let file = rigpose::load(&baked).unwrap();
    let top = file.rig.meshes[mesh].primitives[0].positions[2];
    assert!(
        (top.y - 0.7).abs() < 1e-6,
        "the shade opened fully: {top:?}"
    );

    // IK on a node chain: the lid reaches a point only a turn of the arm gets it to.
    let ik = dir.path().join("ik.glb");
    let run = run_rigpose(&[
        "pose",
        model,
        "--target",
        "Lid=0.6,1.8,0",
        "--full-body",
        "-o",
        ik.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let report = inspect(&ik, &[]);
    let lid = joint_position(&report, "Lid");
    let miss = ((lid[0] - 0.6).powi(2) + (lid[1] - 1.8).powi(2) + lid[2].powi(2)).sqrt();
    assert!(miss < 1e-3, "the lid is at {lid:?}");

    // Renders of the clip at two times differ, and a snapshot is written.
    let a = dir.path().join("a.png");
    let b = dir.path().join("b.png");
    for (t, png) in [("0", &a), ("1", &b)] {
        let run = run_rigpose(&[
            "render",
            model,
            "--animation",
            "Spin",
            "--time",
            t,
            "--size",
            "64x64",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert_eq!(run.code, 0, "{}", run.stderr);
    }
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let snap = dir.path().join("lamp.joints.json");
    let run = run_rigpose(&[
        "snapshot",
        model,
        "--rotate",
        "Arm=0,0,90",
        "--output",
        snap.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&snap).unwrap();
    assert!(text.contains("\"Lid\""), "{text}");
}
