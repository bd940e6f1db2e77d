//! `rigpose render` and `rigpose thumbnails`: outputs, summaries, failures and exit codes.

mod common;

use std::path::Path;
use std::process::Command;

use common::{fixture_models, textured_square, write_gltf, Builder};
use serde_json::json;

use common::run_rigpose as rigpose;

fn sample() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples/humanoid.glb")
        .display()
        .to_string()
}

fn png_size(path: &Path) -> (u32, u32) {
    image::image_dimensions(path).unwrap()
}

#[test]
fn render_writes_a_png_of_the_requested_size_the_same_every_time() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    let pose = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/poses/wave.json");
    for out in [&a, &b] {
        let args = [
            "render",
            &sample(),
            "--pose",
            &pose.display().to_string(),
            "-o",
            &out.display().to_string(),
            "--size",
            "96x64",
            "--view",
            "front",
            "--skeleton",
        ];
        let r = rigpose(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(r.stderr.starts_with("wrote "), "{}", r.stderr);
    }
    assert_eq!(png_size(&a), (96, 64));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn bad_render_arguments_are_one_line_errors_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png").display().to_string();
    let jpg = dir.path().join("out.jpg").display().to_string();
    let model = sample();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--size", "0x0"],
            "invalid value '0x0' for '--size <WxH>': image size 0x0 is out of range: each side must be 1 to 8192 pixels",
        ),
        (
            vec!["--size", "9000x100"],
            "'--size <WxH>': image size 9000x100 is out of range",
        ),
        (
            vec!["--size", "big"],
            "invalid value 'big' for '--size <WxH>': expected WIDTHxHEIGHT",
        ),
        (
            vec!["--ssaa", "0"],
            "invalid value '0' for '--ssaa <N>': supersampling factor 0 is out of range: 1 to 8",
        ),
        (
            vec!["--fov", "180"],
            "invalid value '180' for '--fov <DEG>': camera: the field of view",
        ),
        (
            vec!["--yaw", "nan"],
            "invalid value 'nan' for '--yaw <DEG>': must be a finite number",
        ),
        (
            vec!["--background", "red"],
            "invalid value 'red' for '--background <auto|RRGGBB|transparent>': expected auto, RRGGBB",
        ),
        (
            vec!["--view", "sideways"],
            "invalid value 'sideways' for '--view <VIEW>' [possible values: front, back, left, right, top, three-quarter]",
        ),
        (
            vec!["--projection", "orthographic", "--fov", "40"],
            "--fov goes with the perspective projection",
        ),
        (vec!["--camera", "0"], "camera 0: the file has 0 camera(s)"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["render", &model, "-o", &out];
        args.extend(extra);
        let r = rigpose(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.lines().count(), 1, "{args:?}: {}", r.stderr);
        assert!(
            r.stderr.starts_with("rigpose: error: ") && r.stderr.contains(needle),
            "{args:?}: {}",
            r.stderr
        );
        assert!(!Path::new(&out).exists());
    }
    let r = rigpose(&["render", &model, "-o", &jpg]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("the output must be a .png file"),
        "{}",
        r.stderr
    );
    let missing = dir.path().join("missing.glb").display().to_string();
    let r = rigpose(&["render", &missing, "-o", &out]);
    assert_eq!((r.code, r.stderr.lines().count()), (2, 1), "{}", r.stderr);
}

#[test]
fn thumbnails_render_every_model_report_failures_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("more")).unwrap();
    std::fs::copy(sample(), models.join("hero.glb")).unwrap();
    std::fs::copy(sample(), models.join("more/hero.glb")).unwrap();
    std::fs::copy(
        fixture_models().join("simple_skin.gltf"),
        models.join("more/simple.gltf"),
    )
    .unwrap();
    std::fs::write(models.join("broken.glb"), b"not a glb").unwrap();
    std::fs::write(models.join("notes.txt"), b"ignored").unwrap();
    let out = dir.path().join("thumbs");
    let args = [
        "thumbnails",
        &models.display().to_string(),
        "-o",
        &out.display().to_string(),
        "--size",
        "64x48",
        "--jobs",
        "2",
    ];
    #[cfg(unix)]
    {
        // A FIFO named like a model is not read (it would block): skipped, with a warning.
        let fifo = models.join("pipe.glb");
        let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
    }
    let skipped = if cfg!(unix) { 1 } else { 0 };
    let r = rigpose(&args);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 2 + skipped, "{}", r.stderr);
    if cfg!(unix) {
        assert!(
            lines[0].starts_with("rigpose: warning: ")
                && lines[0].contains("pipe.glb: not a regular file; skipped"),
            "{}",
            lines[0]
        );
    }
    let error = lines[skipped];
    assert!(
        error.starts_with("rigpose: error: ") && error.contains("broken.glb"),
        "{error}"
    );
    let summary = lines[1 + skipped];
    assert!(
        summary.starts_with(&format!(
            "thumbnails: made 3, failed 1, skipped {skipped} ({} files found, ",
            4 + skipped
        )),
        "{summary}"
    );
    // Sorted: broken.glb, hero.glb, more/hero.glb, more/simple.gltf; the tree mirrored.
    for name in ["hero.png", "more/hero.png", "more/simple.png"] {
        assert_eq!(png_size(&out.join(name)), (64, 48), "{name}");
    }
    assert!(!out.join("broken.png").exists());
}

#[test]
fn thumbnails_refuse_bad_arguments_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("thumbs").display().to_string();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let missing = dir.path().join("missing").display().to_string();
    for (args, needle) in [
        (vec!["thumbnails", &missing, "-o", &out], "missing"),
        (
            vec!["thumbnails", empty.to_str().unwrap(), "-o", &out],
            "no .gltf, .glb or .vrm files found",
        ),
        (
            vec!["thumbnails", &sample(), "-o", &out, "--jobs", "0"],
            "invalid value '0' for '--jobs <N>': must be at least 1",
        ),
        (
            vec!["thumbnails", &sample(), "-o", &out, "--size", "0x5"],
            "invalid value '0x5' for '--size <WxH>'",
        ),
    ] {
        let r = rigpose(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(
            r.stderr.starts_with("rigpose: error: ") && r.stderr.contains(needle),
            "{args:?}: {}",
            r.stderr
        );
    }
}

#[test]
fn the_file_camera_is_used_and_bad_indices_are_refused() {
    // A triangle facing +Z, a camera 3 units in front of it, and a camera no node uses.
    let mut b = Builder::default();
    let pos = b.floats("VEC3", &[-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 0.0]);
    let perspective = json!({"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.01}});
    let doc = b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0.0, 0.0, 3.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}],
        "cameras": [perspective.clone(), perspective],
    }));
    let (dir, model) = write_gltf(&doc);
    let model = model.display().to_string();
    let out = dir.path().join("view.png");
    let out_s = out.display().to_string();
    let args = [
        "render",
        &model,
        "-o",
        &out_s,
        "--size",
        "32x32",
        "--camera",
        "0",
        "--background",
        "000000",
    ];
    let r = rigpose(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let img = image::open(&out).unwrap().to_rgba8();
    assert!(
        img.get_pixel(16, 16).0[0] > 100,
        "the triangle is in the middle: {:?}",
        img.get_pixel(16, 16)
    );
    assert_eq!(
        img.get_pixel(0, 0).0,
        [0, 0, 0, 255],
        "and does not reach the corner"
    );
    for (n, needle) in [
        ("1", "cameras[1]: no node uses the camera"),
        ("2", "camera 2: the file has 2 camera(s)"),
    ] {
        let r = rigpose(&["render", &model, "-o", &out_s, "--camera", n]);
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(r.stderr.contains(needle), "{}", r.stderr);
    }
    let r = rigpose(&[
        "render", &model, "-o", &out_s, "--camera", "0", "--view", "front",
    ]);
    assert_eq!(r.code, 2, "--camera conflicts with --view: {}", r.stderr);
}

#[test]
fn a_missing_or_undecodable_texture_draws_the_mesh_untextured_with_one_warning() {
    // An assimp export naming a default.bmp that is not there, and an image that is not one.
    let garbage = format!(
        "data:image/png;base64,{}",
        base64::Engine::encode(&base64::engine::general_purpose::STANDARD, b"not a png")
    );
    for (image, needles) in [
        (
            json!({"uri": "default.bmp"}),
            vec![
                "images[0]",
                "default.bmp",
                "drawn without this texture",
                "cannot read",
            ],
        ),
        (
            json!({"uri": garbage}),
            vec![
                "images[0]",
                "embedded",
                "drawn without this texture",
                "cannot decode",
            ],
        ),
    ] {
        let (dir, model) = write_gltf(&textured_square(image));
        let out = dir.path().join("square.png");
        let r = rigpose(&[
            "render",
            &model.display().to_string(),
            "-o",
            &out.display().to_string(),
            "--size",
            "32x32",
            "--view",
            "front",
            "--quiet",
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let warnings: Vec<&str> = r.stderr.lines().collect();
        assert_eq!(warnings.len(), 1, "one warning: {}", r.stderr);
        assert!(
            warnings[0].starts_with("rigpose: warning: "),
            "{}",
            warnings[0]
        );
        for n in needles {
            assert!(warnings[0].contains(n), "{n:?} not in {:?}", warnings[0]);
        }
        // thumbnails and check draw it too, with the same one warning.
        let thumbs = dir.path().join("thumbs");
        let r = rigpose(&[
            "thumbnails",
            &model.display().to_string(),
            "-o",
            &thumbs.display().to_string(),
            "--size",
            "16x16",
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let lines: Vec<&str> = r.stderr.lines().collect();
        assert_eq!(lines.len(), 2, "{}", r.stderr);
        assert!(
            lines[0].contains("drawn without this texture"),
            "{}",
            lines[0]
        );
        assert!(
            lines[1].starts_with("thumbnails: made 1, failed 0"),
            "{}",
            lines[1]
        );
        let manifest = dir.path().join("check.toml");
        std::fs::write(
            &manifest,
            "[defaults]\nsize = [16, 16]\n\n[[case]]\nname = \"square\"\nmodel = \"case.gltf\"\ngolden = \"g/square.png\"\n",
        )
        .unwrap();
        let r = rigpose(&["check", &manifest.display().to_string(), "--bless"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
        assert!(
            r.stderr.contains("drawn without this texture"),
            "{}",
            r.stderr
        );
        // The square is drawn in its base colour factor (red), without the texture.
        let img = image::open(&out).unwrap().to_rgba8();
        let [r_, g, _, _] = img.get_pixel(16, 16).0;
        assert!(
            r_ > 100 && g < r_ / 2,
            "untextured red square: {:?}",
            img.get_pixel(16, 16)
        );
    }
}

/// A folder with `models/m.gltf`, the textured square whose image is `image_uri`, beside
/// `tex/x.png` (a solid green PNG, so a square drawn with it is green, not red) and
/// `models/plain.gltf`, the same square with no texture at all.
fn square_with_image(image_uri: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    for d in [&models, &dir.path().join("tex"), &models.join("tex")] {
        std::fs::create_dir_all(d).unwrap();
    }
    let green = image::RgbaImage::from_pixel(4, 4, image::Rgba([0, 255, 0, 255]));
    green.save(dir.path().join("tex/x.png")).unwrap();
    green.save(models.join("tex/x.png")).unwrap();
    let doc = textured_square(json!({"uri": image_uri}));
    std::fs::write(
        models.join("m.gltf"),
        serde_json::to_vec_pretty(&doc).unwrap(),
    )
    .unwrap();
    let mut plain = doc.clone();
    let material = plain["materials"][0]["pbrMetallicRoughness"]
        .as_object_mut()
        .unwrap();
    material.remove("baseColorTexture");
    let plain = plain.as_object_mut().unwrap();
    plain.remove("textures");
    plain.remove("images");
    std::fs::write(
        models.join("plain.gltf"),
        serde_json::to_vec_pretty(&plain).unwrap(),
    )
    .unwrap();
    (dir, models.join("m.gltf"))
}

fn render_square(model: &Path, out: &Path, extra: &[&str]) -> common::Run {
    let (m, o) = (model.display().to_string(), out.display().to_string());
    let mut args = vec![
        "render", &m, "-o", &o, "--size", "32x32", "--view", "front", "-q",
    ];
    args.extend_from_slice(extra);
    rigpose(&args)
}

#[test]
fn an_image_outside_the_folder_is_one_warning_and_the_mesh_is_drawn_untextured() {
    let (dir, model) = square_with_image("../tex/x.png");
    let models = model.parent().unwrap();
    let m = model.display().to_string();
    let warning = format!(
        "rigpose: warning: {m}: images[0].uri: \"../tex/x.png\" climbs out of the model's \
         folder; pass --allow-external to read it; textures using it are drawn without it"
    );
    let only_the_warning = |r: &common::Run, what: &str| {
        assert_eq!(r.code, 0, "{what}: {}", r.stderr);
        let lines: Vec<&str> = r.stderr.lines().collect();
        assert_eq!(lines, [warning.as_str()], "{what}");
    };

    // render: drawn exactly as the same square without a texture.
    let (out, plain_out, allowed_out) = (
        dir.path().join("m.png"),
        dir.path().join("plain.png"),
        dir.path().join("allowed.png"),
    );
    only_the_warning(&render_square(&model, &out, &[]), "render");
    let r = render_square(&models.join("plain.gltf"), &plain_out, &[]);
    assert_eq!((r.code, r.stderr.as_str()), (0, ""));
    let drawn = image::open(&out).unwrap().to_rgba8();
    assert_eq!(drawn, image::open(&plain_out).unwrap().to_rgba8());
    let [red, green, _, _] = drawn.get_pixel(16, 16).0;
    assert!(
        red > 100 && green < red / 2,
        "{:?}",
        drawn.get_pixel(16, 16)
    );
    // With --allow-external the texture is read and drawn (green), with no warning.
    let r = render_square(&model, &allowed_out, &["--allow-external"]);
    assert_eq!((r.code, r.stderr.as_str()), (0, ""));
    let textured = image::open(&allowed_out).unwrap().to_rgba8();
    let [red, green, _, _] = textured.get_pixel(16, 16).0;
    assert!(green > 2 * red, "{:?}", textured.get_pixel(16, 16));

    // inspect
    let r = rigpose(&["inspect", &m]);
    only_the_warning(&r, "inspect");
    assert!(!r.stdout.is_empty());

    // thumbnails: the warning, then the summary.
    let thumbs = dir.path().join("thumbs");
    let r = rigpose(&[
        "thumbnails",
        &m,
        "-o",
        &thumbs.display().to_string(),
        "--size",
        "16x16",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{}", r.stderr);
    assert_eq!(lines[0], warning);
    assert!(
        lines[1].starts_with("thumbnails: made 1, failed 0"),
        "{}",
        lines[1]
    );
    assert!(thumbs.join("m.png").exists());

    // pose, beside the model: the output names the image as the input did.
    let posed = models.join("posed.gltf");
    let r = rigpose(&["pose", &m, "-o", &posed.display().to_string(), "-q"]);
    only_the_warning(&r, "pose");
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&posed).unwrap()).unwrap();
    assert_eq!(written["images"][0]["uri"], "../tex/x.png");
    // pose into another folder: the image is not copied from outside the folder, and says so.
    let elsewhere = dir.path().join("a/b");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let posed = elsewhere.join("posed.gltf");
    let r = rigpose(&["pose", &m, "-o", &posed.display().to_string(), "-q"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{}", r.stderr);
    assert_eq!(lines[0], warning);
    assert!(
        lines[1].starts_with("rigpose: warning: ")
            && lines[1].contains("images[0].uri")
            && lines[1].contains("../tex/x.png")
            && lines[1].contains("--allow-external")
            && lines[1].ends_with("the output names it but it was not copied"),
        "{}",
        lines[1]
    );
    assert!(posed.exists());
    assert!(!dir.path().join("a/tex").exists());
}

#[test]
fn an_image_inside_the_folder_is_copied_beside_an_output_elsewhere() {
    let (dir, model) = square_with_image("tex/x.png");
    let elsewhere = dir.path().join("out");
    std::fs::create_dir(&elsewhere).unwrap();
    let posed = elsewhere.join("posed.gltf");
    let r = rigpose(&[
        "pose",
        &model.display().to_string(),
        "-o",
        &posed.display().to_string(),
        "-q",
    ]);
    assert_eq!((r.code, r.stderr.as_str()), (0, ""));
    assert_eq!(
        std::fs::read(elsewhere.join("tex/x.png")).unwrap(),
        std::fs::read(dir.path().join("models/tex/x.png")).unwrap()
    );
}

#[test]
fn a_buffer_outside_the_folder_is_still_an_error() {
    let (dir, model) = square_with_image("tex/x.png");
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    let data = {
        use base64::Engine as _;
        let uri = doc["buffers"][0]["uri"].as_str().unwrap().to_string();
        base64::engine::general_purpose::STANDARD
            .decode(uri.split_once(',').unwrap().1)
            .unwrap()
    };
    std::fs::write(dir.path().join("square.bin"), &data).unwrap();
    doc["buffers"][0]["uri"] = json!("../square.bin");
    std::fs::write(&model, serde_json::to_vec(&doc).unwrap()).unwrap();
    let m = model.display().to_string();
    let out = dir.path().join("out.png").display().to_string();
    let posed = dir.path().join("posed.gltf").display().to_string();
    let thumbs = dir.path().join("thumbs").display().to_string();
    for args in [
        vec!["inspect", &m],
        vec!["render", &m, "-o", &out, "--size", "16x16"],
        vec!["pose", &m, "-o", &posed],
        vec!["thumbnails", &m, "-o", &thumbs, "--size", "16x16"],
    ] {
        let r = rigpose(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        let errors: Vec<&str> = r
            .stderr
            .lines()
            .filter(|l| l.starts_with("rigpose: error: "))
            .collect();
        assert_eq!(errors.len(), 1, "{args:?}: {}", r.stderr);
        assert!(
            errors[0].contains("buffers[0].uri")
                && errors[0].contains("../square.bin")
                && errors[0].contains("--allow-external"),
            "{args:?}: {}",
            errors[0]
        );
    }
    assert!(!Path::new(&out).exists() && !Path::new(&posed).exists());
    let r = render_square(&model, Path::new(&out), &["--allow-external"]);
    assert_eq!((r.code, r.stderr.as_str()), (0, ""));
}

#[test]
fn a_bvh_root_with_30_000_children_renders_its_skeleton() {
    // The fuzzed take: the skeleton overlay stroked every bone in one path, 9 s in release.
    let dir = tempfile::tempdir().unwrap();
    let take = dir.path().join("wide.bvh");
    std::fs::write(&take, common::wide_bvh(30_000)).unwrap();
    let out = dir.path().join("wide.png");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rigpose"));
    cmd.arg("render")
        .arg(&take)
        .args(["--size", "128x128", "-o"])
        .arg(&out);
    let run = common::output_within(&mut cmd, 60);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.starts_with("wrote "), "{stderr}");
    // The bones fill a disc around the root: a bone colour (saturated, unlike the grey
    // background and the white joints) at the middle of the picture.
    let image = image::open(&out).unwrap().to_rgba8();
    let [r, g, b, _] = image.get_pixel(64, 64).0;
    let (hi, lo) = (r.max(g).max(b), r.min(g).min(b));
    assert!(hi - lo > 100, "{r} {g} {b}");
}

#[test]
fn thumbnails_pose_every_model_with_the_pose_options_and_the_humanoid_map() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::guessed_forearm_rig(dir.path());
    let map = dir.path().join("map.toml");
    std::fs::write(&map, "leftLowerArm = \"Bone.007\"\n").unwrap();
    let (m, map) = (model.display().to_string(), map.display().to_string());
    let thumbs = dir.path().join("thumbs");
    let t = thumbs.display().to_string();
    let thumb = thumbs.join("guess.png");
    let pixels = |p: &Path| rigpose::Rgba::read(p).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["thumbnails", &m, "-o", &t, "--size", "48x48", "--ssaa", "1"];
        args.extend(extra);
        rigpose(&args)
    };
    let r = run(&[]);
    assert_eq!((r.code, r.stderr.lines().count()), (0, 1), "{}", r.stderr);
    let rest = pixels(&thumb);
    // The guessed bone is refused, as by render, and leaves no thumbnail.
    std::fs::remove_file(&thumb).unwrap();
    let bend = ["--rotate", "@leftLowerArm=0,0,60"];
    let r = run(&bend);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.starts_with("rigpose: error: ")
            && r.stderr.contains("humanoid map: leftLowerArm only guessed"),
        "{}",
        r.stderr
    );
    assert!(!thumb.exists());
    // A map file that names it: the bone resolves, and the thumbnail is render's image.
    let r = run(&[&bend[..], &["--humanoid", &map]].concat());
    assert_eq!((r.code, r.stderr.lines().count()), (0, 1), "{}", r.stderr);
    let rendered = dir.path().join("r.png");
    let r = rigpose(
        &[
            &["render", &m, "--size", "48x48", "--ssaa", "1", "-q"][..],
            &bend,
            &["--map", &map, "-o", rendered.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!((r.code, r.stderr.as_str()), (0, ""));
    let bent = pixels(&thumb);
    assert!(bent == pixels(&rendered), "thumbnail and render differ");
    assert!(bent != rest, "the pose changed nothing");
    // Edits that use the map, but not its guessed bone, warn about the gap.
    let r = run(&["--rotate", "@leftHand=0,0,60"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        r.stderr.lines().next(),
        Some(format!("rigpose: warning: {m}: humanoid map: leftLowerArm only guessed; name it with --humanoid MAP.toml").as_str())
    );
}

#[test]
fn render_frames_take_the_humanoid_map_file_as_a_single_pose_does() {
    let dir = tempfile::tempdir().unwrap();
    // A map file that swaps the hands.
    let map = dir.path().join("map.toml");
    std::fs::write(&map, "leftHand = \"hand.R\"\nrightHand = \"hand.L\"\n").unwrap();
    let model = sample();
    let frame = |name: &str, edits: &[&str]| {
        let out = dir.path().join(format!("{name}.png"));
        let mut args = vec!["render", &model, "--animation", "Walk"];
        args.extend(["--times", "0.5", "--framing", "frame", "--size", "40x40"]);
        args.extend(["--ssaa", "1", "-q", "-o", out.to_str().unwrap()]);
        args.extend(edits);
        let r = rigpose(&args);
        assert_eq!((r.code, r.stderr.as_str()), (0, ""), "{args:?}");
        rigpose::Rgba::read(&dir.path().join(format!("{name}-000.png"))).unwrap()
    };
    let m = map.to_str().unwrap();
    let mapped = frame("mapped", &["--rotate", "@leftHand=0,0,80", "--humanoid", m]);
    assert!(mapped == frame("right", &["--rotate", "hand.R=0,0,80"]));
    assert!(mapped != frame("left", &["--rotate", "hand.L=0,0,80"]));
}

/// The sample with `copies` more nodes that each instance its mesh: a file of a few hundred KB
/// that asks to draw `copies` × 14,656 triangles.
fn sample_instanced(dir: &Path, copies: usize) -> std::path::PathBuf {
    let bytes = std::fs::read(sample()).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin = &bytes[20 + json_len..];
    let nodes = doc["nodes"].as_array().unwrap().clone();
    let mesh_node = nodes
        .iter()
        .find(|n| n.get("mesh").is_some())
        .unwrap()
        .clone();
    let scene = doc.get("scene").and_then(|s| s.as_u64()).unwrap_or(0) as usize;
    for k in 0..copies {
        let mut n = mesh_node.clone();
        n["name"] = json!(format!("copy {k}"));
        doc["nodes"].as_array_mut().unwrap().push(n);
        let index = nodes.len() + k;
        doc["scenes"][scene]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(index));
    }
    let mut json = serde_json::to_vec(&doc).unwrap();
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + json.len() + bin.len()) as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend(bin);
    let path = dir.join(format!("instanced{copies}.glb"));
    std::fs::write(&path, out).unwrap();
    path
}

/// Found by instancing: a mesh is decoded once however many nodes draw it, so 40,000 nodes of
/// the sample's mesh (a 2.4 MB file) asked `render` and `pose --bake` for 586M triangles and
/// the allocation aborted the process. Past `MAX_DRAWN_GEOMETRY` both now refuse, on one line.
#[test]
fn a_file_whose_instances_draw_too_much_is_refused_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    // 1,201 instances (the sample's own and 1,200 more) of 14,656 triangles: 17.6M, just past
    // the limit of 2^24.
    let big = sample_instanced(dir.path(), 1_200);
    let png = dir.path().join("big.png");
    let baked = dir.path().join("baked.glb");
    for args in [
        vec![
            "render",
            big.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--size",
            "32",
        ],
        vec![
            "pose",
            big.to_str().unwrap(),
            "--bake",
            "-o",
            baked.to_str().unwrap(),
        ],
    ] {
        let run = rigpose(&args);
        assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
        assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
        assert!(run.stderr.contains("instanced1200.glb"), "{}", run.stderr);
        assert!(run.stderr.contains("17601856 triangles"), "{}", run.stderr);
    }
    assert!(!png.exists() && !baked.exists());
    // Within the limit, the same kind of file draws.
    let fine = sample_instanced(dir.path(), 3);
    let run = rigpose(&[
        "render",
        fine.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "32",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
}
