//! Every file rigpose writes is valid: the reproducers of the write findings of issue 24, kept
//! as regression tests. Each exit-0 output is parsed strictly (serde_json rejects trailing
//! commas, `NaN` and `inf`) and its written values are checked; each refusal is exit 2 with one
//! line naming the input, and writes nothing.

mod common;

use std::path::{Path, PathBuf};

use common::glb::Glb;
use common::run_rigpose;
use serde_json::{json, Value};

fn morph_rig() -> PathBuf {
    common::fixture_models().join("humanoid_morph.glb")
}

/// The morph rig with its skinned node `Body` replaced by `node` (keys are written in
/// alphabetical order, so `skin` and `weights` end the object).
fn with_body_node(dir: &Path, node: Value) -> PathBuf {
    let mut glb = Glb::read(&morph_rig());
    let body = glb.node("Body");
    glb.json["nodes"][body] = node;
    let path = dir.join("in.glb");
    glb.write(&path);
    path
}

/// With `RIGPOSE_KEEP_OUTPUTS=DIR`, copies an input and what was written from it into DIR
/// (`NAME.in.EXT`, `NAME.out.EXT`) for `.ci/check-writer`, which runs the Khronos validator on
/// each pair.
fn keep(name: &str, input: &Path, output: &Path) {
    let Ok(dir) = std::env::var("RIGPOSE_KEEP_OUTPUTS") else {
        return;
    };
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    let ext = |p: &Path| p.extension().unwrap().to_str().unwrap().to_string();
    std::fs::copy(input, dir.join(format!("{name}.in.{}", ext(input)))).unwrap();
    std::fs::copy(output, dir.join(format!("{name}.out.{}", ext(output)))).unwrap();
}

/// The JSON chunk or text of a written file, parsed strictly.
fn strict_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap();
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        bytes[20..20 + len].to_vec()
    } else {
        bytes
    };
    let text = std::str::from_utf8(&text).unwrap();
    serde_json::from_str(text.trim_end())
        .unwrap_or_else(|e| panic!("{} does not parse strictly: {e}", path.display()))
}

fn assert_unit(v: &[f32], what: &str) {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    assert!(
        v.iter().all(|x| x.is_finite()) && (n - 1.0).abs() < 1e-5,
        "{what}: {v:?} is not unit"
    );
}

/// Refused with exit 2, one line on stderr containing `needle`, and nothing written.
fn assert_refused(args: &[&str], out: &Path, needle: &str) {
    let run = run_rigpose(args);
    assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(lines.len(), 1, "{}", run.stderr);
    assert!(lines[0].contains(needle), "{needle:?} not in {}", lines[0]);
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn bake_of_a_node_ending_in_skin_and_weights_writes_valid_json() {
    let dir = tempfile::tempdir().unwrap();
    let input = with_body_node(
        dir.path(),
        json!({"mesh": 0, "name": "Body", "skin": 0, "weights": [0.5, 0.0]}),
    );
    for out in ["out.glb", "out.gltf"] {
        let out = dir.path().join(out);
        let run = run_rigpose(&[
            "pose",
            input.to_str().unwrap(),
            "--rotate",
            "upper_arm.L=0,0,30",
            "--bake",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        keep("trailing-comma", &input, &out);
        let doc = strict_json(&out);
        let body = doc["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == "Body")
            .unwrap();
        assert!(
            body.get("skin").is_none() && body.get("weights").is_none(),
            "{body}"
        );
        assert_eq!(body["mesh"], 1, "{body}");
    }
}

#[test]
fn bake_under_an_overflowing_node_scale_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = with_body_node(
        dir.path(),
        json!({"mesh": 0, "name": "Body", "skin": 0, "scale": [1e30, 1e30, 1e30]}),
    );
    let out = dir.path().join("out.glb");
    assert_refused(
        &[
            "pose",
            input.to_str().unwrap(),
            "--bake",
            "-o",
            out.to_str().unwrap(),
        ],
        &out,
        "overflows",
    );
}

#[test]
fn huge_quaternions_are_normalised_not_turned_into_nan() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let rig = morph_rig();
    let rig = rig.to_str().unwrap();
    let run = run_rigpose(&[
        "pose",
        rig,
        "--set-rotation",
        "upper_arm.L=2e19,0,0,2e19",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    keep("huge-quaternion", Path::new(rig), &out);
    let doc = strict_json(&out);
    let glb = Glb::read(rig.as_ref());
    let arm = glb.node("upper_arm.L");
    let r: Vec<f32> = doc["nodes"][arm]["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    assert_unit(&r, "the written rotation");
    assert!(
        (r[0] - r[3]).abs() < 1e-6 && r[1] == 0.0 && r[2] == 0.0,
        "{r:?}"
    );
    // The same quaternion from a pose file.
    let pose = dir.path().join("pose.json");
    std::fs::write(
        &pose,
        r#"{"version": 1, "joints": {"upper_arm.L": {"rotate": {"quat": [0, 3e38, 0, 3e38]}}}}"#,
    )
    .unwrap();
    let out2 = dir.path().join("out2.glb");
    let run = run_rigpose(&[
        "pose",
        rig,
        "--pose",
        pose.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let doc = strict_json(&out2);
    let r: Vec<f32> = doc["nodes"][arm]["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    assert_unit(&r, "the pose file's rotation");
    // A joint snapshot of the same pose has finite positions.
    let snap = dir.path().join("pose.joints.json");
    let run = run_rigpose(&[
        "snapshot",
        rig,
        "--set-rotation",
        "upper_arm.L=2e19,0,0,2e19",
        "--output",
        snap.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&snap).unwrap();
    assert!(!text.contains("null"), "{text}");
    let _: Value = serde_json::from_str(&text).unwrap();
}

#[test]
fn huge_morph_weights_bake_unit_normals_or_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rig = morph_rig();
    let out = dir.path().join("out.glb");
    let run = run_rigpose(&[
        "pose",
        rig.to_str().unwrap(),
        "--morph",
        "Body:Bulge=1e20",
        "--bake",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    keep("huge-morph-weight", &rig, &out);
    let doc = strict_json(&out);
    let glb = Glb::read(&out);
    let body = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == "Body")
        .unwrap();
    let mesh = body["mesh"].as_u64().unwrap() as usize;
    let normal = doc["meshes"][mesh]["primitives"][0]["attributes"]["NORMAL"]
        .as_u64()
        .unwrap() as usize;
    let count = doc["accessors"][normal]["count"].as_u64().unwrap() as usize;
    for v in 0..count {
        assert_unit(&glb.floats(normal, v), &format!("baked normal {v}"));
    }
    // Weights whose displaced positions do not fit in f32 are refused, naming the weights.
    let mut glb = Glb::read(&rig);
    let target = glb.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    glb.set_floats(target, 0, &[1e30, 1e30, 1e30]);
    glb.json["accessors"][target]["max"] = json!([1e30, 1e30, 1e30]);
    let big = dir.path().join("big-delta.glb");
    glb.write(&big);
    let out = dir.path().join("out-big.glb");
    assert_refused(
        &[
            "pose",
            big.to_str().unwrap(),
            "--morph",
            "Body:Bulge=1e10",
            "--bake",
            "-o",
            out.to_str().unwrap(),
        ],
        &out,
        "morph weights",
    );
}

#[test]
fn bake_of_a_glb_whose_buffer_0_is_a_data_uri_writes_its_data_where_the_views_point() {
    // The BIN chunk belongs to buffer 0 only when buffer 0 has no URI; the baked bytes then
    // move with buffer 0 into a BIN chunk (found by the fuzzer once it checked its outputs).
    let input = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/spec/glb_with_data_uri_buffer.glb");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let run = run_rigpose(&[
        "pose",
        input.to_str().unwrap(),
        "--bake",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    keep("data-uri-buffer-0", &input, &out);
    let doc = strict_json(&out);
    // The baked POSITION's bounds hold for the data its view points at (rigpose reads it back
    // and the writer's invariant compared them before writing; here the data is read again).
    let file = rigpose::load(&out).unwrap();
    let mesh = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n.get("skin").is_none() && n.get("mesh").is_some())
        .map(|n| n["mesh"].as_u64().unwrap() as usize)
        .unwrap();
    let positions = &file.rig.meshes[mesh].primitives[0].positions;
    let acc = &doc["accessors"][doc["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize];
    for k in 0..3 {
        let lo = positions.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min);
        let hi = positions
            .iter()
            .map(|p| p[k])
            .fold(f32::NEG_INFINITY, f32::max);
        assert_eq!(acc["min"][k].as_f64().unwrap() as f32, lo, "{acc}");
        assert_eq!(acc["max"][k].as_f64().unwrap() as f32, hi, "{acc}");
    }
}
