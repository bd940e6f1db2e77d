//! Morph targets: names and default weights, weights from the mesh, the node, the pose and
//! animations, applied before skinning everywhere geometry is read (bounds, bake, render), and
//! written back as `node.weights`. The shared morph rig is checked against three.js.

mod common;

use std::path::{Path, PathBuf};

use common::{assert_approx_eq, fixture_models, write_gltf, zip_exact, Builder, F32, U16, U8};
use glam::Vec3;
use rigpose::{
    character_size, forward_kinematics, inspect, instance_geometry_morphed, load, load_bytes,
    parse_pose, posed_bounds, posed_bounds_morphed, posed_bytes, render, ContainerKind,
    GeometryScratch, Pose, PoseEdits, RenderOptions, Rig, WorldTransforms,
};
use serde_json::{json, Value};

fn morph_rig() -> PathBuf {
    fixture_models().join("humanoid_morph.glb")
}

fn manifest() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// World-space positions of instance 0 of `rig` in `pose`.
fn positions(rig: &Rig, pose: &Pose) -> Vec<Vec3> {
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    let mut out = Vec::new();
    instance_geometry_morphed(
        rig,
        &world,
        &pose.morphs,
        &rig.instances[0],
        &mut GeometryScratch::default(),
        &mut out,
    );
    out.swap_remove(0).positions
}

fn size(rig: &Rig, pose: &Pose) -> f32 {
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    character_size(posed_bounds_morphed(rig, &world, &pose.morphs))
}

fn json_of(file: &rigpose::GltfFile) -> Value {
    serde_json::from_slice(file.container.json_bytes()).unwrap()
}

#[test]
fn the_morph_rig_names_its_targets_and_draws_its_default_weights() {
    let file = load(&morph_rig()).unwrap();
    let rig = &file.rig;
    let mesh = &rig.meshes[0];
    assert_eq!(mesh.target_names, ["Bulge", "Lift"]);
    assert_eq!(mesh.weights, [0.5, 0.0]);
    assert_eq!(mesh.primitives[0].targets.len(), 2);
    let rest = Pose::rest(&rig.skeleton);
    let report = inspect(rig, &rest);
    let targets = &report.meshes[0].targets;
    assert_eq!(
        targets
            .iter()
            .map(|t| (t.name.as_str(), t.default_weight))
            .collect::<Vec<_>>(),
        [("Bulge", 0.5), ("Lift", 0.0)]
    );
    // Half of "Bulge" makes the character wider than the same mesh without targets.
    let plain = load(&fixture_models().join("humanoid_basic.glb"))
        .unwrap()
        .rig;
    let bounds = |r: &Rig| {
        let mut world = WorldTransforms::new(&r.skeleton);
        forward_kinematics(&r.skeleton, &Pose::rest(&r.skeleton), &mut world);
        posed_bounds(r, &world).unwrap()
    };
    let (wide, thin) = (bounds(rig), bounds(&plain));
    let grown = (wide.max - wide.min) - (thin.max - thin.min);
    // 0.5 × 3 % of the height along the normals, on both sides.
    let expect = 2.0 * 0.5 * 0.03 * (thin.max.y - thin.min.y);
    assert!(
        (grown.x - expect).abs() < 0.2 * expect,
        "width grew by {grown}, expected about {expect}"
    );
    let report_bounds = report.bounds.unwrap();
    assert_eq!(
        report_bounds.max,
        wide.max.to_array(),
        "inspect's bounds are morphed"
    );
}

/// Positions of three.js's reference (every 7th vertex): (vertex index, position).
fn three_reference() -> Vec<(usize, Vec3)> {
    let text = std::fs::read_to_string(
        manifest().join("tests/fixtures/morph/humanoid_morph.wave-smile.three.json"),
    )
    .unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let mesh = &doc["meshes"][0];
    let indices = mesh["indices"].as_array().unwrap();
    let positions = mesh["positions"].as_array().unwrap();
    zip_exact(indices, positions, "reference")
        .map(|(i, p)| {
            let p: Vec<f32> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_f64().unwrap() as f32)
                .collect();
            (i.as_u64().unwrap() as usize, Vec3::new(p[0], p[1], p[2]))
        })
        .collect()
}

#[test]
fn posed_written_and_baked_morphs_equal_three_js_skinning() {
    let path = morph_rig();
    let file = load(&path).unwrap();
    let rig = &file.rig;
    let pose_path = manifest().join("tests/fixtures/morph/wave-smile.json");
    let text = std::fs::read_to_string(&pose_path).unwrap();
    let pose = PoseEdits::from(parse_pose("wave-smile.json", &text).unwrap())
        .apply(rig)
        .unwrap();
    assert_eq!(
        pose.morphs.get(rig.instances[0].node),
        Some(&[1.0, 0.7][..])
    );
    let tolerance = 1e-5 * size(rig, &pose);
    let reference = three_reference();
    assert!(
        reference.len() > 300,
        "{} reference vertices",
        reference.len()
    );
    let check = |ours: &[Vec3], what: &str| {
        for &(i, theirs) in &reference {
            assert_approx_eq(ours[i], theirs, tolerance, format!("{what} vertex {i}"));
        }
    };
    check(&positions(rig, &pose), "posed");
    // The written file carries the weights as node.weights and reads back into the same shape.
    let (bytes, summary) = posed_bytes(&file, &pose, ContainerKind::Glb, false).unwrap();
    assert_eq!(summary.morphed_nodes, 1);
    let written = load_bytes(&path, bytes).unwrap();
    let node = rig.skeleton.source_index(rig.instances[0].node);
    assert_eq!(json_of(&written)["nodes"][node]["weights"], json!([1, 0.7]));
    check(
        &positions(&written.rig, &Pose::rest(&written.rig.skeleton)),
        "written",
    );
    // Baked: static geometry of the morphed, skinned shape, with no targets left.
    let (bytes, _) = posed_bytes(&file, &pose, ContainerKind::Glb, true).unwrap();
    let baked = load_bytes(&path, bytes).unwrap();
    let inst = baked.rig.instances[0];
    assert!(inst.skin.is_none());
    let mesh = &baked.rig.meshes[inst.mesh];
    assert!(mesh.weights.is_empty() && mesh.primitives[0].targets.is_empty());
    let doc = json_of(&baked);
    assert!(
        doc["nodes"][node].get("weights").is_none(),
        "baked node keeps weights"
    );
    check(
        &positions(&baked.rig, &Pose::rest(&baked.rig.skeleton)),
        "baked",
    );
}

#[test]
fn renders_see_the_morphed_shape() {
    let rig = load(&morph_rig()).unwrap().rig;
    let options = RenderOptions {
        width: 128,
        height: 128,
        ..RenderOptions::default()
    };
    let rest = Pose::rest(&rig.skeleton);
    let mut lifted = rest.clone();
    lifted.morphs.set(rig.instances[0].node, vec![0.5, 1.0]);
    let a = render(&rig, &rest, &options).unwrap().pixmap;
    let b = render(&rig, &lifted, &options).unwrap().pixmap;
    let differ = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(p, q)| p != q)
        .count();
    assert!(
        differ > 500,
        "lifting the upper body changed only {differ} pixels"
    );
}

/// A one-triangle mesh with two targets: target 0 a sparse accessor without bufferView that
/// moves vertex 2 up by 1, target 1 a plain accessor moving every vertex by +x; mesh weights
/// [0.25, 0], node 0 overriding them with [1, 0.5] unless `node_weights` is false; a skin of
/// one joint (node 1) and one animation of the node's weights in `interpolation`.
fn morph_triangle(node_weights: bool, interpolation: &str) -> Value {
    let mut b = Builder::default();
    let pos = b.floats("VEC3", &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let shift = b.floats("VEC3", &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    let joints = b.ints("VEC4", U8, &[0; 12], false);
    let weights = b.floats(
        "VEC4",
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    );
    let sparse_index = b.ints("SCALAR", U16, &[2], false);
    let sparse_value = b.floats("VEC3", &[0.0, 1.0, 0.0]);
    let times = b.floats("SCALAR", &[0.0, 1.0]);
    let cubic = interpolation == "CUBICSPLINE";
    let values: Vec<f32> = if cubic {
        // (in, value, out) per key, two weights each.
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]
    } else {
        vec![0.0, 0.0, 1.0, 1.0]
    };
    let output = b.floats("SCALAR", &values);
    let mut doc = b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "tri", "mesh": 0, "skin": 0}, {"name": "root"}],
        "skins": [{"joints": [1]}],
        "meshes": [{"name": "Tri", "weights": [0.25, 0], "extras": {"targetNames": ["Up", "Right"]},
            "primitives": [{"attributes": {"POSITION": pos, "JOINTS_0": joints, "WEIGHTS_0": weights},
                "targets": [{"POSITION": 99}, {"POSITION": shift}]}]}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
            "samplers": [{"input": times, "output": output, "interpolation": interpolation}]}],
    }));
    // Target 0: no bufferView, one sparse value.
    let sparse = json!({"componentType": F32, "count": 3, "type": "VEC3",
        "sparse": {"count": 1,
            "indices": {"bufferView": doc["accessors"][sparse_index]["bufferView"], "componentType": U16},
            "values": {"bufferView": doc["accessors"][sparse_value]["bufferView"]}}});
    let accessors = doc["accessors"].as_array_mut().unwrap();
    accessors.push(sparse);
    let sparse_accessor = accessors.len() - 1;
    doc["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = json!(sparse_accessor);
    if node_weights {
        doc["nodes"][0]["weights"] = json!([1, 0.5]);
    }
    doc
}

#[test]
fn weights_come_from_the_mesh_the_node_the_pose_and_the_animation() {
    let (_d, path) = write_gltf(&morph_triangle(false, "LINEAR"));
    let file = load(&path).unwrap();
    let rig = &file.rig;
    let rest = Pose::rest(&rig.skeleton);
    // Mesh weights: 0.25 of "Up" on vertex 2 (a sparse accessor without bufferView).
    let p = positions(rig, &rest);
    assert_eq!(p[2], Vec3::new(0.0, 1.25, 0.0));
    assert_eq!(p[0], Vec3::ZERO);
    let (_d, path) = write_gltf(&morph_triangle(true, "LINEAR"));
    let file = load(&path).unwrap();
    let rig = &file.rig;
    let rest = Pose::rest(&rig.skeleton);
    // Node weights override: all of "Up", half of "Right".
    let p = positions(rig, &rest);
    assert_eq!(p[2], Vec3::new(0.5, 2.0, 0.0));
    assert_eq!(p[1], Vec3::new(1.5, 0.0, 0.0));
    // The pose overrides both.
    let mut pose = rest.clone();
    pose.morphs.set(rig.instances[0].node, vec![0.0, 0.0]);
    assert_eq!(positions(rig, &pose)[2], Vec3::new(0.0, 1.0, 0.0));
    // An animation base samples the weights (LINEAR halfway: 0.5, 0.5).
    let edits = PoseEdits {
        base: Some((rigpose::NameOrIndex::Index(0), 0.5)),
        ..PoseEdits::new("test")
    };
    let animated = edits.apply(rig).unwrap();
    assert_eq!(
        animated.morphs.get(rig.instances[0].node),
        Some(&[0.5, 0.5][..])
    );
    for (interpolation, expect) in [("STEP", [0.0, 0.0]), ("CUBICSPLINE", [0.5, 0.5])] {
        let (_d, path) = write_gltf(&morph_triangle(true, interpolation));
        let rig = load(&path).unwrap().rig;
        let pose = edits.apply(&rig).unwrap();
        let got = pose.morphs.get(rig.instances[0].node).unwrap();
        for (g, e) in got.iter().zip(expect) {
            assert_approx_eq(*g, e, 1e-6, interpolation);
        }
    }
}

#[test]
fn morph_edits_from_the_command_line_reach_the_written_file() {
    let dir = tempfile::tempdir().unwrap();
    let model = morph_rig();
    let model = model.to_str().unwrap();
    let out = dir.path().join("out.gltf");
    let out_s = out.to_str().unwrap();
    // By node name and target name, and by target index.
    let (code, _, err) = common::rigpose(&[
        "pose",
        model,
        "-o",
        out_s,
        "--morph",
        "Body:Lift=0.25",
        "--morph",
        "Body:0=1",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["nodes"][29]["weights"], json!([1, 0.25]));
    // Nothing else changed: the file reloads with the same geometry and nodes.
    let written = load(&out).unwrap();
    let original = load(Path::new(model)).unwrap();
    assert_eq!(written.rig.skeleton.rest(), original.rig.skeleton.rest());
    // inspect lists the targets and the weights the node draws them with.
    let (code, stdout, _) = common::rigpose(&["inspect", out_s]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("morph targets (default weight): \"Bulge\" 0.5, \"Lift\" 0")
            && stdout.contains("node 29 draws it with weights 1, 0.25"),
        "{stdout}"
    );
    // Unknown names list the closest.
    for (arg, needle) in [
        (
            "Body:Lfit=1",
            "no morph target \"Lfit\"; closest: Lift, Bulge",
        ),
        (
            "Bodi:Lift=1",
            "no node or mesh with morph targets is named \"Bodi\"; closest: Body",
        ),
        ("Body:Lift=x", "expected 1 comma-separated numbers"),
        ("Lift=1", "expected NODE:TARGET=WEIGHT"),
    ] {
        let (code, _, err) = common::rigpose(&["pose", model, "-o", out_s, "--morph", arg]);
        assert_eq!(code, 2, "{arg}: {err}");
        assert!(err.contains(needle), "{arg}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// The render of a morphed, posed character draws exactly the geometry its bake holds (which
/// `posed_written_and_baked_morphs_equal_three_js_skinning` checks against three.js), so the
/// preview shows the shape three.js would draw.
#[test]
fn the_render_of_a_morphed_pose_is_the_render_of_its_bake() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let model = morph_rig().display().to_string();
    let pose = manifest()
        .join("tests/fixtures/morph/wave-smile.json")
        .display()
        .to_string();
    for (args, out) in [
        (
            vec!["pose", &model, "--pose", &pose, "--morph", "Body:1=0.8"],
            "posed.glb",
        ),
        (
            vec![
                "pose",
                &model,
                "--pose",
                &pose,
                "--morph",
                "Body:1=0.8",
                "--bake",
            ],
            "baked.glb",
        ),
    ] {
        let out = path(out);
        let (code, _, err) = common::rigpose(&[args.as_slice(), &["-o", &out, "-q"]].concat());
        assert_eq!(code, 0, "{err}");
    }
    let mut images = Vec::new();
    for model in [path("posed.glb"), path("baked.glb"), model.clone()] {
        let png = format!("{model}.png");
        let (code, _, err) =
            common::rigpose(&["render", &model, "--size", "128x128", "-o", &png, "-q"]);
        assert_eq!(code, 0, "{err}");
        images.push(image::open(&png).unwrap().to_rgba8());
    }
    let differing = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
    };
    assert_eq!(
        differing(&images[0], &images[1]),
        0,
        "render and bake differ"
    );
    let moved = differing(&images[0], &images[2]);
    assert!(
        moved > 500,
        "the pose changed only {moved} pixels of the rest render"
    );
}
