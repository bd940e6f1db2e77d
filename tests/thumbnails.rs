//! `rigpose thumbnails` over a library: the mirrored tree, `index.json`, `--incremental` and
//! `--turntable`.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::run_rigpose as rigpose;
use serde_json::Value;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// A library of mixed rigs: two `hero.glb` in different folders, a VRM, a Z-up rig, a
/// Draco-compressed one, a .gltf with its buffer beside it, a broken file and a file that is
/// no model. Returns the folder and the inputs' paths below it (sorted).
fn library(root: &Path) -> (PathBuf, Vec<&'static str>) {
    let lib = root.join("lib");
    let files: [(&str, &str); 7] = [
        ("chars/hero.glb", "samples/humanoid.glb"),
        ("props/deep/hero.glb", "samples/humanoid.glb"),
        (
            "avatars/vroid.vrm",
            "tests/fixtures/corpus/vroid_avatar.glb",
        ),
        ("zup/biped.glb", "tests/fixtures/corpus/biped_max.glb"),
        (
            "packed/huesitos.glb",
            "tests/fixtures/variants/huesitos.gt-draco.glb",
        ),
        (
            "gltf/rigify.gltf",
            "tests/fixtures/corpus/rigify_deform.gltf",
        ),
        (
            "gltf/rigify_deform.bin",
            "tests/fixtures/corpus/rigify_deform.bin",
        ),
    ];
    for (to, from) in files {
        let to = lib.join(to);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(repo(from), to).unwrap();
    }
    std::fs::write(lib.join("broken.glb"), b"not a glb").unwrap();
    std::fs::write(lib.join("chars/notes.txt"), b"not a model").unwrap();
    let mut inputs = vec![
        "avatars/vroid.vrm",
        "broken.glb",
        "chars/hero.glb",
        "gltf/rigify.gltf",
        "packed/huesitos.glb",
        "props/deep/hero.glb",
        "zup/biped.glb",
    ];
    inputs.sort();
    (lib, inputs)
}

fn thumbnails(lib: &Path, out: &Path, extra: &[&str]) -> common::Run {
    thumbnails_sized(lib, out, "48x48", extra)
}

fn thumbnails_sized(lib: &Path, out: &Path, size: &str, extra: &[&str]) -> common::Run {
    let (lib, out) = (s(lib), s(out));
    let mut args = vec!["thumbnails", &lib, "-o", &out, "--size", size];
    args.extend_from_slice(extra);
    rigpose(&args)
}

fn index(out: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(out.join("index.json")).unwrap()).unwrap()
}

fn entries(index: &Value) -> BTreeMap<String, Value> {
    index["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["path"].as_str().unwrap().to_string(), e.clone()))
        .collect()
}

/// Every file below `dir` (relative, `/`-separated) with its bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                files.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    files
}

fn mtimes(dir: &Path, names: &[String]) -> Vec<std::time::SystemTime> {
    names
        .iter()
        .map(|n| std::fs::metadata(dir.join(n)).unwrap().modified().unwrap())
        .collect()
}

#[test]
fn thumbnails_mirror_the_folders_and_index_every_input() {
    let dir = tempfile::tempdir().unwrap();
    let (lib, inputs) = library(dir.path());
    let out = dir.path().join("out");
    let r = thumbnails(&lib, &out, &["--jobs", "2"]);
    // The broken file fails as before: reported, the batch goes on, exit 2.
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .lines()
            .any(|l| l.starts_with("rigpose: error: ") && l.contains("broken.glb")),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("thumbnails: made 6, failed 1, skipped 0 (7 files found, "),
        "{}",
        r.stderr
    );
    // The tree mirrors the library; the old flat names are gone.
    let made = tree(&out);
    let expected: Vec<&str> = vec![
        "avatars/vroid.png",
        "chars/hero.png",
        "gltf/rigify.png",
        "index.json",
        "packed/huesitos.png",
        "props/deep/hero.png",
        "zup/biped.png",
    ];
    assert_eq!(
        made.keys().map(String::as_str).collect::<Vec<_>>(),
        expected
    );
    for name in expected.iter().filter(|n| n.ends_with(".png")) {
        let size = image::image_dimensions(out.join(name)).unwrap();
        assert_eq!(size, (48, 48), "{name}");
    }
    // Every figure is drawn: each thumbnail has pixels other than the background.
    for name in ["zup/biped.png", "avatars/vroid.png", "packed/huesitos.png"] {
        let img = image::open(out.join(name)).unwrap().to_rgba8();
        let bg = *img.get_pixel(0, 0);
        let drawn = img.pixels().filter(|p| **p != bg).count();
        assert!(drawn > 48, "{name}: {drawn} pixels drawn");
    }
    let index = index(&out);
    let by_path = entries(&index);
    assert_eq!(
        by_path.keys().map(String::as_str).collect::<Vec<_>>(),
        inputs
    );
    for (path, e) in &by_path {
        let input = lib.join(path);
        let hash = rigpose::content_hash(&input, rigpose::InputKind::Gltf, false).unwrap();
        assert_eq!(e["hash"], hash.as_str(), "{path}");
        if path == "broken.glb" {
            assert_eq!(e["status"], "failed");
            assert!(e["error"].as_str().unwrap().contains("broken.glb"), "{e}");
            assert!(e["joints"].is_null() && e["triangles"].is_null(), "{e}");
            continue;
        }
        assert_eq!(e["status"], "rendered", "{path}");
        let output = e["output"].as_str().unwrap();
        assert!(made.contains_key(output), "{path}: {output}");
        // The counts are the model's, counted here from the loaded rig.
        let rig = rigpose::load(&input).unwrap().rig;
        let joints: std::collections::HashSet<usize> = rig
            .skins
            .iter()
            .flat_map(|s| s.joints.iter().copied())
            .collect();
        let triangles: usize = rig
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .map(|p| p.triangles.len())
            .sum();
        assert_eq!(e["joints"], joints.len(), "{path}");
        assert_eq!(e["triangles"], triangles, "{path}");
        assert!(triangles > 0 && !joints.is_empty(), "{path}");
        let (min, max) = (&e["bounds"]["min"], &e["bounds"]["max"]);
        for k in 0..3 {
            assert!(
                min[k].as_f64().unwrap() < max[k].as_f64().unwrap(),
                "{path}: {e}"
            );
        }
        // Every figure but the Draco-packed bones (not a humanoid) maps some bones.
        let mapped = e["humanoid"]["mapped"].as_u64().unwrap();
        assert_eq!(mapped > 0, !path.starts_with("packed/"), "{path}: {e}");
        assert_eq!(e["humanoid"]["bones"], 55, "{path}");
    }
    // The Z-up rig (1.95 m, in a T-pose) stands up along Y, in metres.
    let b = &by_path["zup/biped.glb"]["bounds"];
    let extent = |k: usize| b["max"][k].as_f64().unwrap() - b["min"][k].as_f64().unwrap();
    assert!((extent(1) - 1.95).abs() < 0.02 && extent(2) < 0.5, "{b}");
    // The VRM maps every required bone.
    let vrm = &by_path["avatars/vroid.vrm"]["humanoid"];
    assert_eq!(vrm["missing_required"], serde_json::json!([]), "{vrm}");
    // The same bytes hash the same; others differ.
    assert_eq!(
        by_path["chars/hero.glb"]["hash"],
        by_path["props/deep/hero.glb"]["hash"]
    );
    assert_ne!(
        by_path["chars/hero.glb"]["hash"],
        by_path["zup/biped.glb"]["hash"]
    );
    // Whatever the thread count, the same files.
    let again = dir.path().join("again");
    let r = thumbnails(&lib, &again, &["--jobs", "1"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(tree(&again), made);
}

#[test]
fn incremental_runs_render_only_what_changed() {
    let dir = tempfile::tempdir().unwrap();
    let (lib, _) = library(dir.path());
    let out = dir.path().join("out");
    let r = thumbnails(&lib, &out, &["--jobs", "2"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let first = tree(&out);
    let pngs: Vec<String> = first
        .keys()
        .filter(|k| k.ends_with(".png"))
        .cloned()
        .collect();
    assert_eq!(pngs.len(), 6);
    let before = mtimes(&out, &pngs);

    // Nothing changed: nothing is rendered (the broken file is tried again and fails again).
    let r = thumbnails(&lib, &out, &["--incremental"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("thumbnails: made 0, failed 1, skipped 0, unchanged 6 ("),
        "{}",
        r.stderr
    );
    assert_eq!(mtimes(&out, &pngs), before);
    let second = tree(&out);
    assert_eq!(
        second
            .iter()
            .filter(|(k, _)| k.ends_with(".png"))
            .collect::<Vec<_>>(),
        first
            .iter()
            .filter(|(k, _)| k.ends_with(".png"))
            .collect::<Vec<_>>()
    );
    let by_path = entries(&index(&out));
    for (path, e) in &by_path {
        let want = if path == "broken.glb" {
            "failed"
        } else {
            "unchanged"
        };
        assert_eq!(e["status"], want, "{path}");
    }
    let unchanged_hero = by_path["chars/hero.glb"].clone();

    // One input rewritten with other bytes: exactly that one is rendered again.
    std::fs::copy(
        repo("tests/fixtures/corpus/cc_base.glb"),
        lib.join("chars/hero.glb"),
    )
    .unwrap();
    let r = thumbnails(&lib, &out, &["--incremental"]);
    assert!(
        r.stderr
            .contains("thumbnails: made 1, failed 1, skipped 0, unchanged 5 ("),
        "{}",
        r.stderr
    );
    let third = tree(&out);
    for png in &pngs {
        assert_eq!(third[png] == first[png], png != "chars/hero.png", "{png}");
    }

    let hero = &entries(&index(&out))["chars/hero.glb"];
    assert_eq!(hero["status"], "rendered");
    assert_ne!(hero["hash"], unchanged_hero["hash"]);
    assert_ne!(hero["joints"], unchanged_hero["joints"]);

    // One input only touched (same bytes, newer than its image): drawn again, as make would.
    let vrm = lib.join("avatars/vroid.vrm");
    let image = out.join("avatars/vroid.png");
    // (The image is made older than the input, as a touch after it was drawn leaves them.)
    let earlier =
        std::fs::metadata(&vrm).unwrap().modified().unwrap() - std::time::Duration::from_secs(10);
    std::fs::File::options()
        .write(true)
        .open(&image)
        .unwrap()
        .set_modified(earlier)
        .unwrap();
    let r = thumbnails(&lib, &out, &["--incremental"]);
    assert!(
        r.stderr
            .contains("thumbnails: made 1, failed 1, skipped 0, unchanged 5 ("),
        "{}",
        r.stderr
    );
    let r = thumbnails(&lib, &out, &["--incremental"]);
    assert!(
        r.stderr
            .contains("thumbnails: made 0, failed 1, skipped 0, unchanged 6 ("),
        "{}",
        r.stderr
    );

    // A buffer beside a .gltf is part of its content.
    let gltf = lib.join("gltf/rigify.gltf");
    let hash = rigpose::content_hash(&gltf, rigpose::InputKind::Gltf, false).unwrap();
    let bin = lib.join("gltf/rigify_deform.bin");
    let mut bytes = std::fs::read(&bin).unwrap();
    bytes.push(0);
    std::fs::write(&bin, bytes).unwrap();
    let changed = rigpose::content_hash(&gltf, rigpose::InputKind::Gltf, false).unwrap();
    assert_ne!(hash, changed);

    // Other options render everything again; an input gone leaves the index.
    std::fs::remove_file(lib.join("zup/biped.glb")).unwrap();
    let r = thumbnails(&lib, &out, &["--incremental", "--view", "front"]);
    assert!(
        r.stderr
            .contains("thumbnails: made 5, failed 1, skipped 0, unchanged 0 ("),
        "{}",
        r.stderr
    );
    let by_path = entries(&index(&out));
    assert!(!by_path.contains_key("zup/biped.glb"));
    assert_eq!(by_path.len(), 6);
    // Its old thumbnail is left where it was.
    assert!(out.join("zup/biped.png").exists());
}

/// The rows and columns of the pixels that are not transparent.
fn extent(pixels: &[u8], width: usize) -> (usize, usize) {
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, px) in pixels.chunks(4).enumerate() {
        if px[3] > 0 {
            let (x, y) = (i % width, i / width);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    assert!(x0 <= x1, "an empty frame");
    (x1 - x0 + 1, y1 - y0 + 1)
}

#[test]
fn a_turntable_turns_the_camera_around_a_figure_that_keeps_its_size() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir_all(lib.join("chars")).unwrap();
    std::fs::copy(repo("samples/humanoid.glb"), lib.join("chars/hero.glb")).unwrap();
    let out = dir.path().join("out");
    let r = thumbnails(&lib, &out, &["--turntable", "6", "--gif"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let gif = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(
        std::fs::read(out.join("chars/hero.gif")).unwrap(),
    ))
    .unwrap();
    let frames = image::AnimationDecoder::into_frames(gif)
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 6);
    assert_eq!(
        entries(&index(&out))["chars/hero.glb"]["output"],
        "chars/hero.gif"
    );

    // Losslessly, on a transparent background, in an image narrower than the figure is wide
    // (framing each view on its own would scale it to each view's width): the views differ,
    // the figure's height not.
    let r = thumbnails_sized(
        &lib,
        &out,
        "32x64",
        &[
            "--turntable",
            "4",
            "--apng",
            "--background",
            "transparent",
            "--view",
            "front",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let bytes = std::fs::read(out.join("chars/hero.png")).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 4);
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let mut views = Vec::new();
    for _ in 0..4 {
        reader.next_frame(&mut buf).unwrap();
        views.push(buf.clone());
    }
    let sizes: Vec<(usize, usize)> = views.iter().map(|v| extent(v, 32)).collect();
    let heights: Vec<usize> = sizes.iter().map(|s| s.1).collect();
    let (lo, hi) = (heights.iter().min().unwrap(), heights.iter().max().unwrap());
    assert!(hi - lo <= 2, "{sizes:?}");
    // Front and side views: the arms span the front view, not the side one.
    assert!(sizes[0].0 > sizes[1].0 + 4, "{sizes:?}");
    assert_ne!(views[0], views[2]);

    // A placed camera does not turn.
    let r = thumbnails(&lib, &out, &["--turntable", "4", "--gif", "--camera", "0"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

#[test]
fn bvh_takes_are_drawn_only_with_include_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let lib = dir.path().join("lib");
    std::fs::create_dir_all(lib.join("takes")).unwrap();
    std::fs::copy(repo("samples/humanoid.glb"), lib.join("hero.glb")).unwrap();
    std::fs::copy(
        repo("tests/fixtures/bvh/animation_export.bvh"),
        lib.join("takes/wave.bvh"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let r = thumbnails(&lib, &out, &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(entries(&index(&out)).len(), 1);
    assert!(!out.join("takes").exists());
    let r = thumbnails(&lib, &out, &["--include-bvh", "--incremental"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("made 1, failed 0, skipped 0, unchanged 1 ("),
        "{}",
        r.stderr
    );
    let take = &entries(&index(&out))["takes/wave.bvh"];
    assert_eq!(take["status"], "rendered", "{take}");
    assert_eq!(take["output"], "takes/wave.png");
    assert_eq!(take["triangles"], 0);
    assert!(take["joints"].as_u64().unwrap() > 1, "{take}");
    // The skeleton is drawn.
    let img = image::open(out.join("takes/wave.png")).unwrap().to_rgba8();
    let bg = *img.get_pixel(0, 0);
    assert!(img.pixels().filter(|p| **p != bg).count() > 20);
}
