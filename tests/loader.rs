//! The loader on files the glTF 2.0 specification allows (each once refused or crashed on), on
//! hostile files (huge counts, deep chains, devices, URIs that reach out of the folder), and the
//! CLI's one-line errors for them. The small files live in tests/fixtures/spec (made by its
//! make.py); the big and hostile ones are generated here.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use glam::Vec3;
use rigpose::ImageSource;
use rigpose::{forward_kinematics, Pose, WorldTransforms};
use rigpose::{
    load, load_bytes, load_with, posed_bytes, Geometry, GltfError, LoadOptions, Location,
};
use serde_json::{json, Value};

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/spec")
        .join(name)
}

fn rigpose() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rigpose"))
}

/// Runs the CLI and asserts exit code 2 with one stderr line holding every `needle`.
#[track_caller]
fn assert_cli_error(args: &[&str], needles: &[&str]) {
    let out = common::output_within(rigpose().args(args), 60);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(
        errors.len(),
        1,
        "{args:?}: expected one error line: {stderr}"
    );
    for n in needles {
        assert!(errors[0].contains(n), "{n:?} not in {:?}", errors[0]);
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn invalid(e: &GltfError) -> (&str, &str) {
    match e {
        GltfError::Invalid {
            location: Location::Json(path),
            problem,
            ..
        } => (path.as_str(), problem.as_str()),
        other => panic!("expected an invalid-file error at a JSON path, got {other}"),
    }
}

#[test]
fn an_accessor_without_buffer_view_reads_as_zeros_under_its_sparse_values() {
    let file = load(&spec("accessor_without_buffer_view.gltf")).unwrap();
    let p = &file.rig.meshes[0].primitives[0].positions;
    assert_eq!(p, &[Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO]);
}

#[test]
fn textures_from_extensions_fall_back_to_source_or_to_no_texture() {
    // WebP and KTX2 decode: their images are drawn, the fallback source is not needed.
    let file = load(&spec("texture_from_extension.gltf")).unwrap();
    let webp = file.rig.materials[0].base_color_texture.as_ref().unwrap();
    assert_eq!(webp.image, 1);
    let ext = webp.extension_image.as_ref().unwrap();
    assert_eq!((ext.extension.as_str(), ext.image), ("EXT_texture_webp", 1));
    let basisu = file.rig.materials[1].base_color_texture.as_ref().unwrap();
    assert_eq!(basisu.image, 2);
    assert!(!file.warnings.iter().any(|w| w.contains("textures[")));
    // The .webp and .ktx2 files do not exist: images are only located, never read, at load.
    assert!(matches!(file.rig.images[1].source, ImageSource::File(_)));
    // Formats rigpose does not decode fall back to the texture's source, or to no texture.
    let mut doc: Value =
        serde_json::from_slice(&std::fs::read(spec("texture_from_extension.gltf")).unwrap())
            .unwrap();
    let mut other = doc.clone();
    other["textures"][0]["extensions"] = json!({"EXT_texture_avif": {"source": 1}});
    other["textures"][1]["extensions"] = json!({"MSFT_texture_dds": {"source": 2}});
    let file = load_json(&other).unwrap();
    let with_fallback = file.rig.materials[0].base_color_texture.as_ref().unwrap();
    assert_eq!(with_fallback.image, 0);
    assert!(file.rig.materials[1].base_color_texture.is_none());
    let warning = file
        .warnings
        .iter()
        .find(|w| w.contains("textures[1]"))
        .expect("a warning for the texture without a usable image");
    assert!(
        warning.contains("MSFT_texture_dds") && warning.contains("images[2]"),
        "{warning}"
    );
    // A texture naming both prefers the format rigpose decodes.
    other["textures"][0]["extensions"] =
        json!({"EXT_texture_avif": {"source": 0}, "KHR_texture_basisu": {"source": 2}});
    let file = load_json(&other).unwrap();
    assert_eq!(
        file.rig.materials[0]
            .base_color_texture
            .as_ref()
            .unwrap()
            .image,
        2
    );
    // A remote image is never fetched, and costs only the image.
    doc["images"][0]["uri"] = json!("https://example.com/skin.png");
    let file = load_json(&doc).unwrap();
    assert!(matches!(
        file.rig.images[0].source,
        ImageSource::Unavailable(_)
    ));
    assert!(file
        .warnings
        .iter()
        .any(|w| w.contains("images[0]") && w.contains("https")));
}

#[test]
fn pointer_channels_are_kept_not_sampled_and_said_once() {
    let path = spec("animation_pointer.gltf");
    let file = load(&path).unwrap();
    let anim = &file.rig.animations[0];
    assert_eq!(anim.channels.len(), 1, "only the node channel is sampled");
    let said: Vec<&String> = file
        .warnings
        .iter()
        .filter(|w| w.contains("KHR_animation_pointer"))
        .collect();
    assert_eq!(said.len(), 1, "{:?}", file.warnings);
    // Sampling the base pose moves the tip; the pointer channel is ignored.
    let mut pose = Pose::rest(&file.rig.skeleton);
    anim.sample_into(1.0, &mut pose).unwrap();
    let tip = file.rig.skeleton.from_source(1);
    assert_eq!(pose.locals[tip].translation, Vec3::new(0.0, 2.0, 0.0));
    // An unchanged pose writes the file back byte for byte, the pointer channel included.
    let rest = Pose::rest(&file.rig.skeleton);
    let (bytes, _) = posed_bytes(&file, &rest, file.container.kind, false).unwrap();
    assert_eq!(bytes, std::fs::read(&path).unwrap());
}

#[test]
fn integers_as_floats_empty_scenes_empty_images_and_missing_positions_load() {
    let file = load(&spec("lenient_values.gltf")).unwrap();
    assert_eq!(file.rig.skins[0].joints.len(), 2);
    assert_eq!(file.rig.meshes[0].primitives[0].positions.len(), 3);
    assert!(matches!(
        file.rig.images[0].source,
        ImageSource::Unavailable(_)
    ));
    assert!(file.rig.meshes[1].primitives[0].positions.is_empty());
    for needle in ["images[0]", "no POSITION"] {
        assert!(
            file.warnings.iter().any(|w| w.contains(needle)),
            "{needle}: {:?}",
            file.warnings
        );
    }
}

#[test]
fn a_buffer_without_data_may_be_absent_until_something_needs_it() {
    load(&spec("unused_buffer_without_data.gltf")).unwrap();
    let e = load(&spec("needed_buffer_without_data.gltf")).unwrap_err();
    let (path, problem) = invalid(&e);
    assert_eq!(path, "buffers[1]");
    assert!(problem.contains("no data"), "{problem}");
    assert!(
        problem.contains("meshes[0].primitives[0].attributes.POSITION"),
        "{problem}"
    );
}

#[test]
fn a_glb_whose_buffer_is_a_data_uri_loads() {
    let file = load(&spec("glb_with_data_uri_buffer.glb")).unwrap();
    assert_eq!(file.rig.meshes[0].primitives[0].positions.len(), 3);
}

#[test]
fn required_extensions_that_change_nothing_we_draw_load() {
    let file = load(&spec("required_extensions.gltf")).unwrap();
    let p = &file.rig.meshes[0].primitives[0].positions;
    assert_eq!(p[1], Vec3::X, "normalized shorts dequantise to 1");
    let e = load(&spec("instancing_required.gltf")).unwrap_err();
    let (path, problem) = invalid(&e);
    assert_eq!(path, "extensionsRequired[0]");
    assert_eq!(
        problem,
        "EXT_mesh_gpu_instancing is required by this file and not supported"
    );
}

/// The skinned triangle of the fixtures as a JSON value, to break in tests.
fn triangle() -> Value {
    serde_json::from_slice(&std::fs::read(spec("animation_pointer.gltf")).unwrap()).unwrap()
}

fn load_json(doc: &Value) -> Result<rigpose::GltfFile, GltfError> {
    load_bytes(Path::new("case.gltf"), serde_json::to_vec(doc).unwrap())
}

#[test]
fn hostile_documents_fail_with_the_place_and_the_problem() {
    type Break = fn(&mut Value);
    let cases: &[(&str, Break, &str, &str)] = &[
        (
            "POSITION out of range",
            |d| d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99),
            "meshes[0].primitives[0].attributes.POSITION",
            "index 99 is out of range",
        ),
        (
            "target.node out of range",
            |d| d["animations"][0]["channels"][0]["target"]["node"] = json!(1000),
            "animations[0].channels[0].target.node",
            "out of range",
        ),
        (
            "sparse count 0 with a huge offset",
            |d| {
                d["accessors"][0]["sparse"] = json!({"count": 0,
                    "indices": {"bufferView": 0, "byteOffset": 4_000_000_000u64, "componentType": 5123},
                    "values": {"bufferView": 0}});
            },
            "accessors[0].sparse.indices",
            "out of range",
        ),
        (
            "2^31 vertices",
            |d| d["accessors"][0]["count"] = json!(1u64 << 31),
            "accessors[0]",
            "out of range",
        ),
        (
            "2^30 inverse bind matrices",
            |d| d["accessors"][3]["count"] = json!(1u64 << 30),
            "accessors[3]",
            "out of range",
        ),
        (
            "2^30 key times",
            |d| d["accessors"][4]["count"] = json!(1u64 << 30),
            "accessors[4]",
            "out of range",
        ),
        (
            "2^30 zeros without a bufferView",
            |d| {
                d["accessors"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("bufferView");
                d["accessors"][0]["count"] = json!(1u64 << 30);
            },
            "accessors[0]",
            "no bufferView",
        ),
        (
            "unknown path: ignored, so the file loads",
            |d| d["animations"][0]["channels"][0]["target"]["path"] = json!("foo"),
            "",
            "",
        ),
        (
            "an integer that is not one",
            |d| d["accessors"][0]["count"] = json!(2.5),
            "accessors[0].count",
            "invalid value",
        ),
        (
            "a stride smaller than the element",
            |d| d["bufferViews"][0]["byteStride"] = json!(4),
            "bufferViews[0].byteStride",
            "smaller",
        ),
        (
            "a URI that splits a character",
            |d| d["buffers"][0]["uri"] = json!("%aé.bin"),
            "buffers[0].uri",
            "%aé.bin",
        ),
    ];
    for (what, breaks, path, problem) in cases {
        let mut doc = triangle();
        breaks(&mut doc);
        let start = Instant::now();
        let result = load_json(&doc);
        assert!(start.elapsed() < Duration::from_secs(2), "{what}: too slow");
        if path.is_empty() {
            let file = result.unwrap_or_else(|e| panic!("{what}: {e}"));
            assert!(!file.warnings.is_empty(), "{what}: no warning");
            continue;
        }
        let e = match result {
            Ok(_) => panic!("{what}: loaded"),
            Err(e) => e,
        };
        let text = e.to_string();
        assert!(
            text.contains(path) && text.contains(problem),
            "{what}: {text}"
        );
    }
}

#[test]
fn joint_indices_beyond_the_skin_are_errors_with_weight_and_cleared_without() {
    let mut doc = triangle();
    // Component 2 of vertex 0 names joint 200 of a 2-joint skin.
    let bytes = |d: &Value| {
        let uri = d["buffers"][0]["uri"].as_str().unwrap().to_string();
        use base64::Engine as _;
        base64::engine::general_purpose::STANDARD
            .decode(uri.split_once(',').unwrap().1)
            .unwrap()
    };
    let set = |d: &mut Value, bin: &[u8]| {
        use base64::Engine as _;
        d["buffers"][0]["uri"] = json!(format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(bin)
        ));
    };
    let mut bin = bytes(&doc);
    bin[36 + 2] = 200;
    set(&mut doc, &bin);
    // Weight of component 2 is 0 in the fixture: cleared with a warning, and inspect works.
    let file = load_json(&doc).unwrap();
    assert!(file.warnings.iter().any(|w| w.contains("zero weight")));
    let report = rigpose::inspect(&file.rig, &Pose::rest(&file.rig.skeleton));
    assert_eq!(report.meshes[0].vertices, 3);
    // With a weight it is an error naming the component.
    let w = 48 + 8; // vertex 0, component 2 of WEIGHTS_0
    bin[w..w + 4].copy_from_slice(&0.25f32.to_le_bytes());
    set(&mut doc, &bin);
    let e = load_json(&doc).unwrap_err().to_string();
    assert!(
        e.contains("JOINTS_0") && e.contains("component 2") && e.contains("joint index 200"),
        "{e}"
    );
}

/// A glTF of `n` nodes in one parent chain; the first `joints` of them form one skin, and a
/// triangle skinned to the last joint hangs at the end.
fn chain(n: usize, joints: usize) -> Value {
    let mut doc = triangle();
    let mut nodes: Vec<Value> = (0..n)
        .map(|i| {
            let mut node = json!({"translation": [0.0, 1.0, 0.0]});
            if i + 1 < n {
                node["children"] = json!([i + 1]);
            }
            node
        })
        .collect();
    nodes.push(json!({"mesh": 0, "skin": 0}));
    doc["nodes"] = json!(nodes);
    doc["scenes"] = json!([{"nodes": [0, n]}]);
    doc["skins"] = json!([{"joints": (0..joints).rev().collect::<Vec<_>>()}]);
    doc.as_object_mut().unwrap().remove("animations");
    doc
}

#[test]
fn a_100_000_node_chain_loads_poses_and_renders() {
    let doc = chain(100_000, 2);
    let start = Instant::now();
    let file = load_json(&doc).unwrap();
    let rig = &file.rig;
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut world);
    let leaf = rig.skeleton.from_source(99_999);
    assert_eq!(world.matrices[leaf].translation.y, 100_000.0);
    let options = rigpose::RenderOptions {
        width: 32,
        height: 32,
        ..Default::default()
    };
    rigpose::render(rig, &Pose::rest(&rig.skeleton), &options).unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn a_10_000_joint_chain_in_one_skin_loads_and_inspects_in_linear_time() {
    // Cubic costs took over 20 s in release for 10 000 joints; linear ones take milliseconds.
    let time = |joints: usize| {
        let doc = chain(joints, joints);
        let start = Instant::now();
        let file = load_json(&doc).unwrap();
        let report = rigpose::inspect(&file.rig, &Pose::rest(&file.rig.skeleton));
        let skin = &report.skins[0];
        assert_eq!(skin.joints.len(), joints);
        assert_eq!(skin.joints_in_tree_order().len(), joints);
        let deepest = skin.joints.iter().map(|j| j.depth).max().unwrap();
        assert_eq!(deepest, joints - 1);
        start.elapsed()
    };
    let small = time(1_000);
    let big = time(10_000);
    assert!(big < Duration::from_secs(20), "{big:?}");
    // Ten times the joints, allowing for noise: far from the 1000× of a cubic cost.
    assert!(
        big < small * 40 + Duration::from_millis(200),
        "1 000 joints {small:?}, 10 000 joints {big:?}"
    );
}

#[test]
fn geometry_can_be_skipped_and_decoded_per_mesh() {
    let path = spec("animation_pointer.gltf");
    let options = LoadOptions {
        geometry: Geometry::Skip,
        ..Default::default()
    };
    let file = load_with(&path, &options).unwrap();
    assert!(file.rig.meshes[0].primitives.is_empty());
    assert_eq!(file.rig.instances.len(), 1);
    let (mesh, _) = file.decode_mesh(0).unwrap();
    assert_eq!(mesh.primitives[0].positions.len(), 3);
    let rest = Pose::rest(&file.rig.skeleton);
    assert!(posed_bytes(&file, &rest, file.container.kind, true).is_err());
    posed_bytes(&file, &rest, file.container.kind, false).unwrap();
}

/// A folder holding the triangle with its buffer in `triangle.bin`, and the .gltf.
fn with_external_buffer(uri: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir(&models).unwrap();
    let mut doc = triangle();
    let data = {
        use base64::Engine as _;
        let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
        base64::engine::general_purpose::STANDARD
            .decode(uri.split_once(',').unwrap().1)
            .unwrap()
    };
    std::fs::write(dir.path().join("outside.bin"), &data).unwrap();
    std::fs::write(models.join("triangle.bin"), &data).unwrap();
    doc["buffers"][0]["uri"] = json!(uri);
    let path = models.join("m.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    (dir, path)
}

#[test]
fn uris_resolve_inside_the_model_folder_unless_allowed() {
    let (_d, ok) = with_external_buffer("triangle.bin");
    load(&ok).unwrap();
    let allow = LoadOptions {
        allow_external: true,
        ..Default::default()
    };
    let (_d, up) = with_external_buffer("../outside.bin");
    let e = load(&up).unwrap_err().to_string();
    assert!(
        e.contains("buffers[0].uri") && e.contains("../outside.bin"),
        "{e}"
    );
    load_with(&up, &allow).unwrap();
    let (d, link) = with_external_buffer("link.bin");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(
            d.path().join("outside.bin"),
            d.path().join("models/link.bin"),
        )
        .unwrap();
        let e = load(&link).unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        load_with(&link, &allow).unwrap();
    }
    let (_d, abs) = with_external_buffer("/dev/zero");
    let e = load(&abs).unwrap_err().to_string();
    assert!(e.contains("absolute path"), "{e}");
    // Allowed, /dev/zero is still not followed: it is no regular file.
    let e = load_with(&abs, &allow).unwrap_err().to_string();
    assert!(e.contains("character device"), "{e}");
    assert_cli_error(
        &["inspect", up.to_str().unwrap()],
        &["m.gltf", "buffers[0].uri", "--allow-external"],
    );
    let out = rigpose()
        .args(["inspect", up.to_str().unwrap(), "--allow-external"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn only_regular_files_are_read() {
    assert_cli_error(
        &["inspect", "/dev/urandom"],
        &["/dev/urandom", "character device"],
    );
    let dir = tempfile::tempdir().unwrap();
    assert_cli_error(
        &["inspect", dir.path().to_str().unwrap()],
        &["not a regular file (a folder)"],
    );
    #[cfg(unix)]
    {
        let fifo = dir.path().join("pipe.glb");
        let made = Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            assert_cli_error(&["inspect", fifo.to_str().unwrap()], &["pipe.glb", "FIFO"]);
        }
    }
}

#[test]
fn a_glb_is_read_up_to_its_declared_length() {
    let mut bytes = std::fs::read(spec("glb_with_data_uri_buffer.glb")).unwrap();
    bytes.extend_from_slice(&[0xAB; 4096]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trailing.glb");
    std::fs::write(&path, &bytes).unwrap();
    let file = load(&path).unwrap();
    assert_eq!(file.container.bytes.len(), bytes.len() - 4096);
}

#[test]
fn the_cli_reports_hostile_files_on_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, doc: &Value| {
        let p = dir.path().join(name);
        std::fs::write(&p, serde_json::to_vec(doc).unwrap()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut huge = triangle();
    huge["accessors"][0]["count"] = json!(1u64 << 31);
    let huge = write("huge.gltf", &huge);
    let unsupported = spec("instancing_required.gltf");
    let unsupported = unsupported.to_str().unwrap();
    for command in ["inspect", "render", "pose"] {
        let out = dir.path().join(format!(
            "out.{}",
            if command == "render" { "png" } else { "glb" }
        ));
        let out = out.to_str().unwrap();
        let args = |model: &str| -> Vec<String> {
            let mut a = vec![command.to_string(), model.to_string()];
            if command != "inspect" {
                a.extend(["-o".to_string(), out.to_string()]);
            }
            a
        };
        let run = |model: &str, needles: &[&str]| {
            let a = args(model);
            let a: Vec<&str> = a.iter().map(String::as_str).collect();
            assert_cli_error(&a, needles);
        };
        run(&huge, &["huge.gltf", "accessors[0]", "out of range"]);
        run(
            unsupported,
            &[
                "instancing_required.gltf",
                "extensionsRequired[0]",
                "not supported",
            ],
        );
        assert!(!Path::new(out).exists(), "{command} left {out} behind");
    }
    // The same through the time option: a NaN time is refused, not a panic.
    let pointer = spec("animation_pointer.gltf");
    assert_cli_error(
        &[
            "inspect",
            pointer.to_str().unwrap(),
            "--animation",
            "0",
            "--time",
            "nan",
        ],
        &["--time", "must be a finite number"],
    );
}

/// A mesh of `vertices` vertices (a strip of triangles) with `targets` morph targets that all
/// name one POSITION accessor, every weight 0.
fn shared_morph_targets(vertices: usize, targets: usize) -> Value {
    let mut b = common::Builder::default();
    let positions: Vec<f32> = (0..vertices)
        .flat_map(|v| [v as f32 * 0.01, (v % 2) as f32, 0.0])
        .collect();
    let deltas: Vec<f32> = (0..vertices)
        .flat_map(|v| [0.0, 0.001 * (v % 7) as f32, 0.0])
        .collect();
    let pos = b.floats("VEC3", &positions);
    let delta = b.floats("VEC3", &deltas);
    let indices: Vec<u32> = (0..vertices as u32 - 2)
        .flat_map(|i| [i, i + 1, i + 2])
        .collect();
    let idx = b.ints("SCALAR", common::U32, &indices, false);
    let target_list: Vec<Value> = (0..targets).map(|_| json!({"POSITION": delta})).collect();
    b.document(json!({
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "indices": idx,
                                     "targets": target_list}],
                    "weights": vec![0.0; targets]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
    }))
}

#[test]
fn morph_targets_sharing_one_accessor_load_in_linear_time() {
    // Expanding the shared accessor once per target cost targets × vertices (27 s for 4 000
    // targets of 1.5 M vertices); decoded once, ten times the file costs about ten times. Timed
    // as CPU time on one thread (common::assert_linear): as wall time, the test failed once
    // beside a busy build.
    common::assert_linear(
        "morph targets sharing one accessor",
        100,
        |targets| (shared_morph_targets(50 * targets, targets), targets),
        |(doc, targets)| {
            let file = load_json(doc).unwrap();
            let report = rigpose::inspect(&file.rig, &Pose::rest(&file.rig.skeleton));
            assert_eq!(report.meshes[0].vertices, 50 * targets);
            assert_eq!(file.rig.meshes[0].primitives[0].targets.len(), *targets);
        },
    );
}

#[test]
fn loading_without_geometry_reads_no_image() {
    // images[0] lies in buffer 1, a file nothing else reads and that is not there; images[1]
    // is a data URI. Loaded for drawing, the first is a warning; loaded for posing
    // (`Geometry::Skip`, what `rigpose pose` does), neither is read.
    let mut doc = triangle();
    let views = doc["bufferViews"].as_array().unwrap().len();
    doc["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({"uri": "images.bin", "byteLength": 8}));
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 1, "byteLength": 8}));
    doc["images"] = json!([
        {"bufferView": views, "mimeType": "image/png"},
        {"uri": "data:image/png;base64,AAECAw=="}
    ]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();

    let drawn = load(&path).unwrap();
    assert!(matches!(
        drawn.rig.images[0].source,
        ImageSource::Unavailable(_)
    ));
    assert_eq!(
        drawn.rig.images[1].source,
        ImageSource::Embedded(vec![0, 1, 2, 3])
    );
    // (The triangle's own warning, about its pointer channel, is left out.)
    let about_images = |file: &rigpose::GltfFile| -> Vec<String> {
        let w = file.warnings.iter().filter(|w| w.contains("images"));
        w.cloned().collect()
    };
    let said = about_images(&drawn);
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].contains("images[0]") && said[0].contains("images.bin"),
        "{said:?}"
    );

    let skip = LoadOptions {
        geometry: Geometry::Skip,
        ..Default::default()
    };
    let posed = load_with(&path, &skip).unwrap();
    assert_eq!(about_images(&posed), Vec::<String>::new());
    for image in &posed.rig.images {
        assert_eq!(image.source, ImageSource::Skipped);
    }
}

#[test]
fn an_image_outside_the_folder_is_a_warning_and_a_buffer_there_an_error() {
    let (d, path) = with_external_buffer("triangle.bin");
    let mut doc: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    std::fs::create_dir(d.path().join("tex")).unwrap();
    std::fs::write(d.path().join("tex/skin.png"), b"not read").unwrap();
    doc["images"] = json!([{"uri": "../tex/skin.png"}]);
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    for geometry in [Geometry::Decode, Geometry::Skip] {
        let options = LoadOptions {
            geometry,
            ..Default::default()
        };
        let file = load_with(&path, &options).unwrap();
        assert!(matches!(
            file.rig.images[0].source,
            ImageSource::Unavailable(_)
        ));
        let said: Vec<&String> = file
            .warnings
            .iter()
            .filter(|w| w.contains("images"))
            .collect();
        assert_eq!(
            said,
            [&format!(
                "{}: images[0].uri: \"../tex/skin.png\" climbs out of the model's folder; pass \
                 --allow-external to read it; textures using it are drawn without it",
                path.display()
            )]
        );
    }
    let allow = LoadOptions {
        allow_external: true,
        ..Default::default()
    };
    let file = load_with(&path, &allow).unwrap();
    assert!(
        !file.warnings.iter().any(|w| w.contains("images")),
        "{:?}",
        file.warnings
    );
    assert_eq!(
        file.rig.images[0].source,
        ImageSource::File(path.parent().unwrap().join("../tex/skin.png"))
    );
    // The same URI on a buffer stays an error.
    let (_d, up) = with_external_buffer("../outside.bin");
    let e = load(&up).unwrap_err().to_string();
    assert!(
        e.contains("buffers[0].uri") && e.contains("--allow-external"),
        "{e}"
    );
}

#[test]
fn a_glb_decoded_with_its_bin_chunk_left_on_disk_loads_and_writes_the_same() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
    let read = load(&path).unwrap();
    let options = LoadOptions {
        bin_on_disk: true,
        ..Default::default()
    };
    let mapped = load_with(&path, &options).unwrap();
    assert!(!read.container.bin_on_disk());
    assert!(mapped.container.bin_on_disk());
    assert!(!mapped.rig.meshes[0].primitives.is_empty());
    assert_eq!(format!("{:?}", read.rig), format!("{:?}", mapped.rig));
    let rest = Pose::rest(&read.rig.skeleton);
    for bake in [false, true] {
        assert_eq!(
            posed_bytes(&read, &rest, read.container.kind, bake)
                .unwrap()
                .0,
            posed_bytes(&mapped, &rest, mapped.container.kind, bake)
                .unwrap()
                .0,
            "bake {bake}"
        );
    }
}

/// A GLB of `n` vertices on a wavy sheet: one interleaved vertex buffer of 52-byte vertices
/// (POSITION, TEXCOORD_0, NORMAL, JOINTS_0 of bytes, WEIGHTS_0, as Blender's exporter lays
/// out a skinned mesh), TEXCOORD_1 tightly packed in a view of its own, and u32 indices.
fn interleaved_sheet(n: usize) -> Vec<u8> {
    let side = (n as f64).sqrt().ceil() as usize;
    let mut bin = Vec::new();
    let f = |bin: &mut Vec<u8>, v: f32| bin.extend_from_slice(&v.to_le_bytes());
    for i in 0..n {
        let (x, y) = ((i % side) as f32 * 0.01, (i / side) as f32 * 0.01);
        let z = (x * 7.0).sin() * 0.05;
        for v in [x, y, z, x, 1.0 - y] {
            f(&mut bin, v);
        }
        let (nx, nz) = ((x * 7.0).cos() * -0.35, 1.0f32);
        let len = (nx * nx + nz * nz).sqrt();
        for v in [nx / len, 0.0, nz / len] {
            f(&mut bin, v);
        }
        bin.extend_from_slice(&[0, 1, 0, 0]);
        let w = (i % 7) as f32 / 8.0;
        for v in [1.0 - w, w, 0.0, 0.0] {
            f(&mut bin, v);
        }
    }
    let vertex_bytes = bin.len();
    for i in 0..n {
        f(&mut bin, (i % 13) as f32 / 13.0);
        f(&mut bin, (i % 5) as f32 / 5.0);
    }
    let indices_at = bin.len();
    let mut triangles = 0;
    for row in 0..(n / side).saturating_sub(1) {
        for col in 0..side - 1 {
            let a = (row * side + col) as u32;
            for t in [
                [a, a + 1, a + side as u32],
                [a + 1, a + side as u32 + 1, a + side as u32],
            ] {
                for v in t {
                    bin.extend_from_slice(&v.to_le_bytes());
                }
                triangles += 1;
            }
        }
    }
    let x = side as f32 * 0.01;
    let doc = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": vertex_bytes, "byteStride": 52, "target": 34962},
            {"buffer": 0, "byteOffset": vertex_bytes, "byteLength": n * 8, "target": 34962},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": triangles * 12, "target": 34963}
        ],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [0.0, 0.0, -0.05], "max": [x, x, 0.05]},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 0, "byteOffset": 20, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 32, "componentType": 5121, "count": n, "type": "VEC4"},
            {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": n, "type": "VEC4"},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5125, "count": triangles * 3, "type": "SCALAR"}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "NORMAL": 2,
            "JOINTS_0": 3, "WEIGHTS_0": 4, "TEXCOORD_1": 5}, "indices": 6}]}],
        "nodes": [{"name": "sheet", "mesh": 0, "skin": 0, "children": [1, 2]}, {"name": "a"}, {"name": "b"}],
        "skins": [{"joints": [1, 2]}],
        "scenes": [{"nodes": [0]}]
    });
    common::glb::Glb { json: doc, bin }.bytes()
}

#[test]
fn big_interleaved_and_packed_accessors_decode_the_same_from_the_mapped_file() {
    // 60,000 vertices: a 3.1 MB interleaved buffer, a 480 kB packed one and 1.4 MB of
    // indices, each decoded in several pieces read from the file (a render's load).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sheet.glb");
    std::fs::write(&path, interleaved_sheet(60_000)).unwrap();
    let read = load(&path).unwrap();
    let options = LoadOptions {
        bin_on_disk: true,
        ..Default::default()
    };
    let mapped = load_with(&path, &options).unwrap();
    assert!(mapped.container.bin_on_disk());
    let (a, b) = (
        &read.rig.meshes[0].primitives[0],
        &mapped.rig.meshes[0].primitives[0],
    );
    assert_eq!(a.positions.len(), 60_000);
    assert!(a.triangles.len() > 118_000, "{}", a.triangles.len());
    assert!(a.influences.is_some() && a.uv1.is_some() && a.normals.is_some());
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    // Every value against the ones written, so that a piece decoded into the wrong place
    // (which the two loads would share) is seen.
    let side = 245;
    let (uv1, joints) = (
        a.uv1.as_ref().unwrap(),
        &a.influences.as_ref().unwrap().sets[0],
    );
    for (i, p) in a.positions.iter().enumerate() {
        let (x, y) = ((i % side) as f32 * 0.01, (i / side) as f32 * 0.01);
        assert_eq!((p.x, p.y), (x, y), "vertex {i}");
        assert_eq!(a.uv0.as_ref().unwrap()[i].y, 1.0 - y, "vertex {i}");
        assert_eq!(uv1[i].x, (i % 13) as f32 / 13.0, "vertex {i}");
        assert_eq!(joints.joints[i], [0, 1, 0, 0], "vertex {i}");
        assert_eq!(joints.weights[i][1], (i % 7) as f32 / 8.0, "vertex {i}");
    }
    for (t, tri) in a.triangles.iter().enumerate() {
        let (row, col) = (t / 2 / (side - 1), t / 2 % (side - 1));
        let c = (row * side + col) as u32;
        let s = side as u32;
        let want = if t % 2 == 0 {
            [c, c + 1, c + s]
        } else {
            [c + 1, c + s + 1, c + s]
        };
        assert_eq!(*tri, want, "triangle {t}");
    }
}
