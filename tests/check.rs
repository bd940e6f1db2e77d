//! `rigpose diff` and `rigpose check`: exit codes, counts, the bless → pass → fail cycle,
//! partitions and reports.

mod common;

use std::path::{Path, PathBuf};

use common::rigpose;
use rigpose::Rgba;

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb")
}

fn solid(w: u32, h: u32, c: [u8; 4]) -> Rgba {
    Rgba {
        width: w,
        height: h,
        pixels: c
            .iter()
            .copied()
            .cycle()
            .take((w * h * 4) as usize)
            .collect(),
    }
}

#[test]
fn diff_exit_codes_counts_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c, small) = (
        dir.path().join("a.png"),
        dir.path().join("b.png"),
        dir.path().join("c.png"),
        dir.path().join("s.png"),
    );
    let white = solid(40, 30, [255, 255, 255, 255]);
    white.write_png(&a).unwrap();
    white.write_png(&b).unwrap();
    let mut changed = white.clone();
    for y in 10..14 {
        for x in 5..15 {
            let i = ((y * 40 + x) * 4) as usize;
            changed.pixels[i..i + 4].copy_from_slice(&[200, 0, 0, 255]);
        }
    }
    changed.write_png(&c).unwrap();
    solid(20, 30, [255, 255, 255, 255])
        .write_png(&small)
        .unwrap();
    assert_eq!(rigpose(&["diff", &s(&a), &s(&b)]).0, 0);
    let out = dir.path().join("d.png");
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&c), "--json", "-o", &s(&out)]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["diff_pixels"], 40);
    assert_eq!(v["match"], false);
    assert_eq!(v["width"], 40);
    let d = Rgba::read(&out).unwrap();
    assert_eq!(
        &d.pixels[((11 * 40 + 7) * 4) as usize..][..4],
        &[255, 0, 0, 255]
    );
    assert_eq!(
        rigpose(&["diff", &s(&a), &s(&c), "--max-diff-pixels", "40"]).0,
        0
    );
    assert_eq!(
        rigpose(&["diff", &s(&a), &s(&c), "--max-diff-percent", "4"]).0,
        0,
        "40 of 1200 is 3.3%"
    );
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&small)]);
    assert_eq!(code, 1);
    assert!(stdout.contains("differ in size"), "{stdout}");
    let (code, _, stderr) = rigpose(&["diff", &s(&a), "/nonexistent.png"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("/nonexistent.png"), "{stderr}");
}

fn manifest(dir: &Path, cases: &[(&str, &str)]) -> PathBuf {
    let mut text = String::from("[defaults]\nsize = [64, 64]\nssaa = 1\n");
    for (name, view) in cases {
        text += &format!("\n[[case]]\nname = \"{name}\"\nmodel = {:?}\ngolden = \"golden/{name}.png\"\nview = \"{view}\"\n", s(&sample()));
    }
    let path = dir.join("check.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bless_then_pass_then_fail_with_actual_and_diff_images() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(
        dir.path(),
        &[("front", "front"), ("side", "left"), ("top", "top")],
    );
    let out = dir.path().join("out");
    let args = |extra: &[&str]| {
        let mut v = vec!["check".to_string(), s(&m), "--out".into(), s(&out)];
        v.extend(extra.iter().map(|e| e.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        rigpose(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 1, "missing goldens fail");
    assert!(stdout.contains("run with --bless"), "{stdout}");
    let (code, stdout, _) = run(&["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.matches("blessed ").count(), 3);
    let golden = dir.path().join("golden/front.png");
    let before = std::fs::read(&golden).unwrap();
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("3 passed"), "{stdout}");
    // Blessing again touches nothing that passes.
    let (_, stdout, _) = run(&["--bless"]);
    assert!(!stdout.contains("blessed "), "{stdout}");
    assert_eq!(std::fs::read(&golden).unwrap(), before);
    // Damage one golden: that case fails and names its ACTUAL and DIFF images.
    let mut g = Rgba::read(&golden).unwrap();
    for p in g.pixels.chunks_mut(4).take(200) {
        p.copy_from_slice(&[0, 0, 255, 255]);
    }
    g.write_png(&golden).unwrap();
    let junit = dir.path().join("junit.xml");
    let (code, stdout, _) = run(&["--junit", &s(&junit), "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["failed"], 1);
    assert_eq!(v["passed"], 2);
    let failing = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["status"] == "fail")
        .unwrap();
    assert_eq!(failing["name"], "front");
    assert!(Path::new(failing["actual"].as_str().unwrap()).exists());
    assert!(Path::new(failing["diff"].as_str().unwrap()).exists());
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("tests=\"3\" failures=\"1\""), "{xml}");
    assert_eq!(xml.matches("<testcase").count(), 3);
    assert_eq!(xml.matches("<failure").count(), 1);
    // --filter and --partition select subsets; the partitions together cover every case once.
    let (_, stdout, _) = run(&["--filter", "si", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    let mut names = Vec::new();
    for k in 1..=2 {
        let part = format!("hash:{k}/2");
        let (_, stdout, _) = run(&["--partition", &part, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        names.extend(
            v["cases"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["name"].as_str().unwrap().to_string()),
        );
    }
    names.sort();
    assert_eq!(names, vec!["front", "side", "top"]);
}

#[test]
fn a_bad_manifest_is_exit_2_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("bad.toml");
    std::fs::write(
        &m,
        "[defaults]\nsize = [64, 64]\n\n[[case]]\nname = \"x\"\nmodle = \"a.glb\"\n",
    )
    .unwrap();
    let (code, _, stderr) = rigpose(&["check", &s(&m)]);
    assert_eq!(code, 2);
    assert!(
        stderr
            .contains("bad.toml:6:1: unknown key \"modle\" in case \"x\"; did you mean \"model\"?"),
        "{stderr}"
    );
    std::fs::write(
        &m,
        "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = \"g.png\"\nview = \"sideways\"\n",
    )
    .unwrap();
    let (code, _, stderr) = rigpose(&["check", &s(&m)]);
    assert_eq!(code, 2);
    assert!(stderr.contains("unknown view"), "{stderr}");
}

#[test]
fn manifests_with_no_cases_bad_numbers_or_goldens_outside_are_refused_with_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    let case = |extra: &str| {
        format!(
            "[[case]]\nname = \"x\"\nmodel = {:?}\ngolden = \"g/x.png\"\n{extra}\n",
            s(&sample())
        )
    };
    let cases: Vec<(String, &str)> = vec![
        ("[defaults]\nsize = [64, 64]\n".into(), "has no [[case]]"),
        (
            case("size = [1, 2, 3]"),
            "case \"x\": size must be [width, height]: two numbers, not 3",
        ),
        (
            case("max_diff_percent = nan"),
            "max_diff_percent NaN must be a finite number >= 0",
        ),
        (
            case("threshold = inf"),
            "threshold inf must be between 0 and 1",
        ),
        (case("fov = nan"), "the field of view"),
        (
            format!(
                "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = {:?}\n",
                s(&dir.path().join("abs/g.png"))
            ),
            "must be a relative path inside the manifest's folder",
        ),
        (
            "[[case]]\nname = \"x\"\nmodel = \"a.glb\"\ngolden = \"../up/g.png\"\n".into(),
            "golden ../up/g.png: must be a relative path inside",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&m, &text).unwrap();
        for extra in [&[][..], &["--bless"][..]] {
            let mut args = vec!["check", m.to_str().unwrap()];
            args.extend_from_slice(extra);
            let (code, _, stderr) = rigpose(&args);
            assert_eq!(code, 2, "{text}: {stderr}");
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            assert!(
                stderr.starts_with("rigpose: error: ")
                    && stderr.contains("m.toml")
                    && stderr.contains(needle),
                "{needle:?} not in {stderr}"
            );
        }
    }
    // --bless wrote nothing anywhere: no folders beside the manifest or at the absolute path.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("m.toml")]);
}

#[test]
fn an_error_case_is_reported_and_the_other_cases_still_run() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        format!(
            "[defaults]\nsize = [32, 32]\nssaa = 1\n\n[[case]]\nname = \"broken\"\nmodel = \"missing.glb\"\ngolden = \"g/broken.png\"\n\n[[case]]\nname = \"good\"\nmodel = {:?}\ngolden = \"g/good.png\"\n",
            s(&sample())
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, _) = rigpose(&["check", &s(&m), "--bless", "--out", &s(&out), "--json"]);
    assert_eq!(code, 2, "a case that cannot run is an error: {stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["errors"], 1);
    assert_eq!(v["blessed"], 1);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    assert_eq!(cases[0]["status"], "error");
    let message = cases[0]["message"].as_str().unwrap();
    assert!(message.contains("missing.glb"), "{message}");
    assert!(dir.path().join("g/good.png").exists());
}

#[test]
fn diff_refuses_bad_numbers_and_reports_a_size_mismatch_with_the_documented_fields() {
    let dir = tempfile::tempdir().unwrap();
    let (a, small) = (dir.path().join("a.png"), dir.path().join("s.png"));
    solid(40, 30, [255; 4]).write_png(&a).unwrap();
    solid(20, 30, [255; 4]).write_png(&small).unwrap();
    for (option, value, needle) in [
        (
            "--max-diff-percent",
            "nan",
            "--max-diff-percent NaN: must be a finite number >= 0",
        ),
        (
            "--max-diff-percent",
            "-1",
            "--max-diff-percent -1: must be a finite number >= 0",
        ),
        (
            "--threshold",
            "nan",
            "--threshold NaN: must be between 0 and 1",
        ),
        ("--threshold", "2", "--threshold 2: must be between 0 and 1"),
    ] {
        let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&a), option, value]);
        assert_eq!(code, 2, "{option} {value}: {stderr}");
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
    }
    let (code, stdout, _) = rigpose(&["diff", &s(&a), &s(&small), "--json"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "width",
        "height",
        "diff_pixels",
        "aa_pixels",
        "diff_percent",
        "max_delta",
        "ignored_pixels",
    ] {
        assert!(v[key].is_null(), "{key} is not measured across sizes: {v}");
    }
    assert_eq!(v["match"], false);
    assert_eq!(v["expected_size"], serde_json::json!([40, 30]));
    assert_eq!(v["actual_size"], serde_json::json!([20, 30]));
    assert!(v["reason"].as_str().unwrap().contains("differ in size"));
    let (_, stdout, _) = rigpose(&["diff", &s(&a), &s(&a), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        (v["match"].clone(), v["reason"].clone()),
        (true.into(), serde_json::Value::Null)
    );
}

#[test]
fn assert_golden_into_a_missing_folder_fails_clearly_and_leaves_the_render_there() {
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("not/yet/x.png");
    let pixmap = tiny_skia::Pixmap::new(4, 4).unwrap();
    let message =
        std::panic::catch_unwind(|| rigpose::assert_golden(&pixmap, &golden, Default::default()))
            .unwrap_err();
    let message = message.downcast_ref::<String>().unwrap();
    assert!(message.starts_with("no golden at "), "{message}");
    assert!(message.contains("RIGPOSE_BLESS=1"), "{message}");
    assert!(dir.path().join("not/yet/x.actual.png").exists());
}

#[test]
fn diff_leaves_out_ignored_rectangles_and_masks_and_small_channel_changes() {
    let dir = tempfile::tempdir().unwrap();
    let (a, c, mask) = (
        dir.path().join("a.png"),
        dir.path().join("c.png"),
        dir.path().join("mask.png"),
    );
    let white = solid(40, 30, [255, 255, 255, 255]);
    white.write_png(&a).unwrap();
    let mut changed = white.clone();
    let mut m = solid(40, 30, [0, 0, 0, 255]);
    for y in 10..14 {
        for x in 5..15 {
            let i = ((y * 40 + x) * 4) as usize;
            changed.pixels[i..i + 4].copy_from_slice(&[200, 0, 0, 255]);
            m.pixels[i + 3] = 0;
        }
    }
    changed.write_png(&c).unwrap();
    m.write_png(&mask).unwrap();
    let json = |extra: &[&str]| {
        let mut args = vec!["diff", a.to_str().unwrap(), c.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = rigpose(&args);
        let v: serde_json::Value = serde_json::from_str(&stdout)
            .unwrap_or_else(|_| serde_json::json!({ "stderr": stderr }));
        (code, v)
    };
    let (code, v) = json(&["--ignore", "5,10,10,4"]);
    assert_eq!(
        (
            code,
            v["diff_pixels"].as_u64(),
            v["ignored_pixels"].as_u64()
        ),
        (0, Some(0), Some(40)),
        "{v}"
    );
    // One row of the block left uncovered: exactly its 10 pixels count.
    let (code, v) = json(&["--ignore", "5,10,10,3"]);
    assert_eq!((code, v["diff_pixels"].as_u64()), (1, Some(10)), "{v}");
    let (code, v) = json(&["--mask", mask.to_str().unwrap()]);
    assert_eq!((code, v["ignored_pixels"].as_u64()), (0, Some(40)), "{v}");
    // 200,0,0 against white: channels differ by 55 and 255.
    assert_eq!(json(&["--max-channel-delta", "254"]).0, 1);
    assert_eq!(json(&["--max-channel-delta", "255"]).0, 0);
    let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&c), "--ignore", "35,0,10,1"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--ignore 35,0,10,1: [35, 0, 10, 1] must have a positive width and height and lie inside the 40x30 image"), "{stderr}");
    let (code, _, stderr) = rigpose(&["diff", &s(&a), &s(&c), "--ignore", "1,2,3"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("X,Y,W,H"), "{stderr}");
}

#[test]
fn a_case_mask_hides_exactly_its_region_and_bad_masks_are_refused_with_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.toml");
    let write = |extra: &str| {
        std::fs::write(
            &m,
            format!(
                "[defaults]\nsize = [64, 64]\nssaa = 1\n\n[[case]]\nname = \"x\"\nmodel = {:?}\ngolden = \"g/x.png\"\n{extra}\n",
                s(&sample())
            ),
        )
        .unwrap()
    };
    let check = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--json", "--out"];
        let out = dir.path().join("out");
        let out = s(&out);
        args.push(&out);
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = rigpose(&args);
        (
            code,
            serde_json::from_str::<serde_json::Value>(&stdout).ok(),
            stderr,
        )
    };
    write("");
    assert_eq!(check(&["--bless"]).0, 0);
    // Damage a 10x6 block of the golden at (20, 30).
    let golden = dir.path().join("g/x.png");
    let mut g = Rgba::read(&golden).unwrap();
    for y in 30..36 {
        for x in 20..30 {
            let i = ((y * 64 + x) * 4) as usize;
            g.pixels[i..i + 4].copy_from_slice(&[0, 0, 255, 255]);
        }
    }
    g.write_png(&golden).unwrap();
    let (code, v, _) = check(&[]);
    assert_eq!(code, 1);
    let damaged = v.unwrap()["cases"][0]["stats"]["diff_pixels"]
        .as_u64()
        .unwrap();
    assert!(damaged > 0);
    write("ignore = [[20, 30, 10, 6]]");
    let (code, v, stderr) = check(&[]);
    let v = v.unwrap_or_else(|| panic!("{stderr}"));
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["cases"][0]["stats"]["ignored_pixels"], 60);
    assert_eq!(v["cases"][0]["stats"]["diff_pixels"], 0);
    // One column short: that column's damaged pixels count again.
    write("ignore = [[20, 30, 9, 6]]");
    let (code, v, _) = check(&[]);
    assert_eq!(code, 1);
    let left = v.unwrap()["cases"][0]["stats"]["diff_pixels"]
        .as_u64()
        .unwrap();
    assert!((1..=6).contains(&left), "{left}");
    // The same region as a mask image (alpha 0 = ignored).
    let mut mask = Rgba::solid(64, 64, [0, 0, 0, 255]);
    for y in 30..36 {
        for x in 20..30 {
            mask.pixels[((y * 64 + x) * 4 + 3) as usize] = 0;
        }
    }
    std::fs::create_dir_all(dir.path().join("masks")).unwrap();
    mask.write_png(&dir.path().join("masks/x.png")).unwrap();
    write("mask = \"masks/x.png\"");
    assert_eq!(check(&[]).0, 0);
    Rgba::solid(32, 64, [0; 4])
        .write_png(&dir.path().join("masks/small.png"))
        .unwrap();
    // Refused, with the line and column of the key (line 9 is the first after `golden`).
    for (extra, needle) in [
        (
            "ignore = [[60, 0, 5, 5]]",
            "m.toml:9:1: case \"x\": ignore[0]: [60, 0, 5, 5] must have a positive width and height and lie inside the 64x64 image",
        ),
        (
            "ignore = [[0, 0, 5]]",
            "m.toml:9:1: case \"x\": ignore[0] must be [x, y, width, height]",
        ),
        (
            "ignore = [[0, -1, 5, 5]]",
            "ignore[0] must be [x, y, width, height]: four whole numbers >= 0",
        ),
        (
            "mask = \"../x.png\"",
            "m.toml:9:1: case \"x\": mask ../x.png: must be a relative path inside",
        ),
        (
            "mask = \"masks/small.png\"",
            "the mask is 32x64, the images are 64x64",
        ),
        ("mask = \"masks/none.png\"", "masks/none.png: cannot read"),
        (
            "max_channel_delta = 256",
            "m.toml:9:1: case \"x\": max_channel_delta 256 must be a whole number from 0 to 255",
        ),
        (
            "size = [1, 2, 3]",
            "m.toml:9:1: case \"x\": size must be [width, height]",
        ),
    ] {
        write(extra);
        let (code, _, stderr) = check(&[]);
        assert_eq!(code, 2, "{extra}: {stderr}");
        assert!(
            stderr.contains("m.toml:") && stderr.contains(needle),
            "{needle:?} not in {stderr}"
        );
    }
}

/// `[[ATTACHMENT|path]]` lines of a JUnit report, in order.
fn attachments(xml: &str) -> Vec<String> {
    xml.lines()
        .filter_map(|l| l.strip_prefix("[[ATTACHMENT|")?.strip_suffix("]]"))
        .map(String::from)
        .collect()
}

#[test]
fn junit_attachments_and_json_name_the_evidence_files_that_exist() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &[("front", "front"), ("side", "left")]);
    let out = dir.path().join("out");
    let reports = dir.path().join("reports");
    std::fs::create_dir_all(&reports).unwrap();
    let junit = reports.join("junit.xml");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    let golden = dir.path().join("golden/front.png");
    let mut g = Rgba::read(&golden).unwrap();
    g.pixels[..400].fill(0);
    g.write_png(&golden).unwrap();
    // Absolute by default.
    let (code, stdout, _) = run(&["--junit", junit.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let files = attachments(&xml);
    assert_eq!(files.len(), 2, "{xml}");
    assert!(files[0].ends_with("front.actual.png") && files[1].ends_with("front.diff.png"));
    for f in &files {
        assert!(Path::new(f).is_absolute() && Path::new(f).exists(), "{f}");
    }
    assert_eq!(
        xml.matches("<system-out>").count(),
        1,
        "only the failing case: {xml}"
    );
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let front = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "front")
        .unwrap();
    assert_eq!(front["attachments"], serde_json::json!(files));
    // Relative to a folder: the report's own folder here, so they resolve from the JUnit file.
    let (code, stdout, _) = run(&[
        "--junit",
        junit.to_str().unwrap(),
        "--json",
        "--attachments-relative-to",
        reports.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    let files = attachments(&std::fs::read_to_string(&junit).unwrap());
    assert_eq!(files[0], "../out/front.actual.png");
    for f in &files {
        assert!(reports.join(f).exists(), "{f}");
    }
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let front = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "front")
        .unwrap();
    assert_eq!(front["attachments"], serde_json::json!(files));
    // --case runs exactly the named case.
    let (code, stdout, _) = run(&["--case", "side", "--json"]);
    assert_eq!(code, 0, "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    let (code, _, stderr) = run(&["--case", "sid"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--case sid: ") && stderr.contains("has no case of that name"),
        "{stderr}"
    );
}

#[test]
fn check_unused_finds_a_planted_golden_and_nothing_a_case_uses() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample(), dir.path().join("walk.glb")).unwrap();
    std::fs::create_dir_all(dir.path().join("poses")).unwrap();
    std::fs::write(dir.path().join("poses/p.json"), "{\"version\": 1}").unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        "[defaults]\nsize = [32, 32]\nssaa = 1\n\n\
         [[case]]\nname = \"rest\"\nmodel = \"walk.glb\"\npose = \"poses/p.json\"\ngolden = \"golden/rest.png\"\n\n\
         [[case]]\nname = \"walk\"\nmodel = \"walk.glb\"\nanimation = \"Walk\"\nevery = 0.5\ngolden = \"golden/clips/walk.png\"\n",
    )
    .unwrap();
    let out = dir.path().join("golden/out");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    // Evidence in --out (inside the golden folder here) is never listed.
    std::fs::create_dir_all(&out).unwrap();
    Rgba::solid(2, 2, [0; 4])
        .write_png(&out.join("x.actual.png"))
        .unwrap();
    let (code, stdout, _) = run(&["--unused"]);
    assert_eq!((code, stdout.trim()), (0, "0 unused golden(s)"), "{stdout}");
    // Planted: an old golden, a frame the clip no longer has, a stale joint golden and lint
    // list.
    for planted in [
        "golden/old.png",
        "golden/clips/walk@1.500.png",
        "golden/clips/deep/x.joints.json",
        "golden/stale.lint.txt",
    ] {
        let p = dir.path().join(planted);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, b"x").unwrap();
    }
    std::fs::write(dir.path().join("golden/notes.txt"), b"not a golden").unwrap();
    let (code, stdout, _) = run(&["--unused", "--json"]);
    assert_eq!(code, 1, "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let listed: Vec<String> = v["unused"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            Path::new(p.as_str().unwrap())
                .strip_prefix(dir.path())
                .unwrap()
                .display()
                .to_string()
        })
        .collect();
    assert_eq!(
        listed,
        [
            "golden/clips/deep/x.joints.json",
            "golden/clips/walk@1.500.png",
            "golden/old.png",
            "golden/stale.lint.txt"
        ]
    );
    let (code, stdout, _) = run(&["--unused"]);
    assert_eq!(code, 1);
    assert!(
        stdout.contains("unused ") && stdout.ends_with("4 unused golden(s)\n"),
        "{stdout}"
    );
}

#[test]
fn the_html_report_lists_failures_first_with_their_images_figures_and_bless_command() {
    use base64::Engine as _;
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &[("a-pass", "front"), ("b-fail", "left")]);
    let out = dir.path().join("out");
    let report = dir.path().join("report.html");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    // b-fail's golden becomes a-pass's: every image of b-fail differs.
    std::fs::copy(
        dir.path().join("golden/a-pass.png"),
        dir.path().join("golden/b-fail.png"),
    )
    .unwrap();
    let (code, _, stderr) = run(&["--report", report.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Nothing is fetched: no http(s) URL, no external script or style.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page fetches nothing"
    );
    let fail = html.find("id=\"case-b-fail\"").expect("the failing case");
    let pass = html.find("id=\"case-a-pass\"").expect("the passing case");
    assert!(fail < pass, "failures first");
    let section = &html[fail..pass];
    for needle in [
        "pixels differing",
        "percent",
        "max delta",
        "anti-aliased pixels",
        "tolerance</th><td>at most 0 pixels beyond threshold 0.1",
        "type=\"range\"",
        "flip expected / actual",
        &format!("rigpose check {} --bless --case b-fail", m.display()),
    ] {
        assert!(
            section.contains(needle),
            "{needle:?} not in the failing case"
        );
    }
    // Its expected, actual and diff images are inlined PNGs of the case's size: the golden,
    // the render and the diff image written under --out, byte for byte.
    let uris: Vec<&str> = section
        .split("src=\"data:image/png;base64,")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert_eq!(uris.len(), 3, "three figures, each inlined once");
    // The slider's two images take the figures' sources in the page's script.
    assert_eq!(section.matches("data-copy=\"expected\"").count(), 1);
    assert_eq!(section.matches("data-copy=\"actual\"").count(), 1);
    let bytes: Vec<Vec<u8>> = uris
        .iter()
        .map(|u| base64::engine::general_purpose::STANDARD.decode(u).unwrap())
        .collect();
    assert_eq!(
        bytes[0],
        std::fs::read(dir.path().join("golden/b-fail.png")).unwrap()
    );
    assert_eq!(
        bytes[1],
        std::fs::read(out.join("b-fail.actual.png")).unwrap()
    );
    assert_eq!(
        bytes[2],
        std::fs::read(out.join("b-fail.diff.png")).unwrap()
    );
    for b in &bytes {
        let img = image::load_from_memory(b).unwrap();
        assert_eq!((img.width(), img.height()), (64, 64));
    }
    // The passing case shows its golden.
    assert_eq!(
        html[pass..].matches("src=\"data:image/png;base64,").count(),
        1
    );
}

#[test]
fn a_one_pixel_change_is_one_boxed_region_in_json_and_the_report_which_fetches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = manifest(dir.path(), &[("speck", "front")]);
    let out = dir.path().join("out");
    let report = dir.path().join("report.html");
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        rigpose(&args)
    };
    assert_eq!(run(&["--bless"]).0, 0);
    // One background pixel of the golden turns black; its camera record is kept.
    let golden = dir.path().join("golden/speck.png");
    let camera = Rgba::read_text(&golden, "rigpose:camera").unwrap().unwrap();
    let mut image = pixels(&golden);
    let (x, y) = (5u32, 4u32);
    let at = ((y * image.width + x) * 4) as usize;
    assert_ne!(&image.pixels[at..at + 4], &[0, 0, 0, 255]);
    image.pixels[at..at + 4].copy_from_slice(&[0, 0, 0, 255]);
    image
        .write_png_with_text(&golden, Some(("rigpose:camera", &camera)))
        .unwrap();
    let (code, stdout, stderr) = run(&["--json", "--report", report.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let r = &v["cases"][0];
    assert_eq!(
        r["regions"],
        serde_json::json!({"count": 1, "largest": [{"x": 5, "y": 4, "width": 1, "height": 1, "pixels": 1}]}),
        "{r}"
    );
    assert!(
        r["message"]
            .as_str()
            .unwrap()
            .contains("in 1 region at 5,4 1x1"),
        "{r}"
    );
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(
        html.contains(r#"<tr class="region" tabindex="0" data-region="1" data-x="5" data-y="4" data-width="1" data-height="1" data-pixels="1">"#),
        "the region's row"
    );
    assert_eq!(html.matches("<tr class=\"region\"").count(), 1);
    assert!(
        html.contains(r#"<div class="box" data-region="1" title="region 1: 1 pixel(s) in 1x1 at 5,4" style="left: calc(100% * 5 / 64); top: calc(100% * 4 / 64); width: calc(100% * 1 / 64); height: calc(100% * 1 / 64)">"#),
        "the region's box over the diff"
    );
    // Every image is inlined, and nothing is linked or fetched: no src= but data: URIs, no
    // href=, no <link>, no URL.
    for src in html.split(" src=\"").skip(1) {
        assert!(src.starts_with("data:image/png;base64,"), "{}", &src[..40]);
    }
    for needle in ["href=", "<link", "http://", "https://", "<script src"] {
        assert!(!html.contains(needle), "{needle} in the page");
    }
}

/// The pixels of a PNG.
fn pixels(path: &Path) -> Rgba {
    Rgba::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn samples(rel: &str) -> String {
    s(&Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(rel))
}

#[test]
fn the_view_keys_draw_what_the_render_flags_draw() {
    let dir = tempfile::tempdir().unwrap();
    let reach = samples("poses/reach.json");
    // (case, its keys, the same view as `rigpose render` flags)
    let cases: [(&str, String, Vec<&str>); 8] = [
        ("plain", String::new(), vec![]),
        ("yaw", "yaw = 70".into(), vec!["--yaw", "70"]),
        ("pitch", "pitch = -20".into(), vec!["--pitch", "-20"]),
        (
            "background",
            "background = \"#203040\"".into(),
            vec!["--background", "#203040"],
        ),
        ("grid", "grid = true".into(), vec!["--grid"]),
        ("skeleton", "skeleton = true".into(), vec!["--skeleton"]),
        ("reach", format!("pose = {reach:?}"), vec!["--pose", &reach]),
        (
            "targets",
            format!("pose = {reach:?}\ntargets = true"),
            vec!["--pose", &reach, "--targets"],
        ),
    ];
    let mut text = String::from("[defaults]\nsize = [48, 40]\nssaa = 1\n");
    for (name, keys, _) in &cases {
        text += &format!(
            "\n[[case]]\nname = \"{name}\"\nmodel = {:?}\ngolden = \"g/{name}.png\"\n{keys}\n",
            s(&sample())
        );
    }
    let m = dir.path().join("check.toml");
    std::fs::write(&m, text).unwrap();
    let out = dir.path().join("out");
    // No goldens: every case fails and leaves its render.
    let (code, stdout, stderr) = rigpose(&["check", &s(&m), "--out", &s(&out)]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let plain = pixels(&out.join("plain.actual.png"));
    let model = s(&sample());
    for (name, _, flags) in &cases {
        let actual = pixels(&out.join(format!("{name}.actual.png")));
        let rendered = dir.path().join(format!("{name}.png"));
        let mut args = vec!["render", &model, "--size", "48x40"];
        args.extend(["--ssaa", "1", "-q", "-o", rendered.to_str().unwrap()]);
        args.extend(flags);
        let (code, _, stderr) = rigpose(&args);
        assert_eq!(code, 0, "{args:?}: {stderr}");
        assert!(
            actual == pixels(&rendered),
            "case {name} draws otherwise than render {flags:?}"
        );
        let base = if *name == "targets" {
            pixels(&out.join("reach.actual.png"))
        } else {
            plain.clone()
        };
        if *name != "plain" {
            assert!(actual != base, "case {name}: the key changed nothing");
        }
    }
}

#[test]
fn an_unknown_key_is_named_at_its_line_and_column_with_the_closest_keys() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("check.toml");
    let case = format!(
        "[[case]]\nname = \"wave\"\nmodel = {:?}\ngolden = \"g/wave.png\"\n",
        s(&sample())
    );
    for (text, want) in [
        (
            format!("{case}yew = 30\n"),
            "5:1: unknown key \"yew\" in case \"wave\"; did you mean \"yaw\"?",
        ),
        (
            format!("[defaults]\nsize = [8, 8]\n  backgruond = \"000000\"\n\n{case}"),
            "3:3: unknown key \"backgruond\" in [defaults]; did you mean \"background\"?",
        ),
        (
            format!("{case}animation = \"Walk\"\nframes = [0.0]\ntargets = true\n"),
            "7:1: case \"wave\": targets marks the IK goals of one pose; it does not go with frames or every",
        ),
        (
            format!("{case}kind = \"joints\"\ngrid = true\n"),
            "6:1: case \"wave\": grid goes with image cases, not joints ones",
        ),
        (
            format!("{case}background = \"grey\"\n"),
            "5:1: case \"wave\": background \"grey\" must be RRGGBB, RRGGBBAA or transparent",
        ),
        (
            format!("{case}yaw = nan\n"),
            "5:1: case \"wave\": yaw NaN must be a finite number of degrees",
        ),
    ] {
        std::fs::write(&m, &text).unwrap();
        let (code, stdout, stderr) = rigpose(&["check", &s(&m)]);
        assert_eq!((code, stdout.as_str()), (2, ""), "{text}");
        assert_eq!(
            stderr,
            format!("rigpose: error: {}:{want}\n", s(&m)),
            "{text}"
        );
    }
}

#[test]
fn quiet_prints_only_failures_and_the_summary_and_a_pass_removes_its_stale_evidence() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = s(&out);
    let m = manifest(dir.path(), &[("a", "front"), ("b", "left")]);
    let run = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", &o];
        args.extend(extra);
        rigpose(&args)
    };
    let (code, stdout, _) = run(&["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.matches("blessed ").count(), 2, "{stdout}");
    // b now differs from its golden: quiet prints its FAIL line and the summary, nothing else.
    let m2 = manifest(dir.path(), &[("a", "front"), ("b", "right")]);
    assert_eq!(m2, m);
    let (code, stdout, stderr) = run(&["-q"]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].starts_with("FAIL b: "), "{stdout}");
    assert!(
        lines[1].contains("2 case(s) in ")
            && lines[1].ends_with(": 1 passed, 1 failed, 0 error(s)"),
        "{stdout}"
    );
    assert_eq!(stderr, "");
    let (actual, diff) = (out.join("b.actual.png"), out.join("b.diff.png"));
    assert!(actual.exists() && diff.exists());
    // Files beside them that are no case's evidence, or another case's, are left alone.
    let others = [
        out.join("b.notes.txt"),
        out.join("c.actual.png"),
        out.join("b.actual.png.bak"),
    ];
    for f in &others {
        std::fs::write(f, "kept").unwrap();
    }
    // --bless -q: no `blessed` line.
    let (code, stdout, _) = run(&["--bless", "-q"]);
    assert_eq!(code, 0, "{stdout}");
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.ends_with(", 1 blessed\n"), "{stdout}");
    // b passes now (blessed, then passing): its render and diff image of the failing run are
    // gone, and nothing else.
    assert!(!actual.exists() && !diff.exists());
    for f in &others {
        assert_eq!(std::fs::read_to_string(f).unwrap(), "kept");
    }
    let (code, stdout, _) = run(&[]);
    assert_eq!(code, 0, "{stdout}");
    // Failing again leaves the evidence; passing (b back at its golden's view... the same
    // golden) removes it again.
    manifest(dir.path(), &[("a", "front"), ("b", "left")]);
    assert_eq!(run(&[]).0, 1);
    assert!(actual.exists() && diff.exists());
    manifest(dir.path(), &[("a", "front"), ("b", "right")]);
    assert_eq!(run(&["-q"]).0, 0);
    assert!(!actual.exists() && !diff.exists());
}

#[test]
fn a_humanoid_key_names_the_bones_of_a_cases_pose() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::guessed_forearm_rig(dir.path());
    std::fs::create_dir(dir.path().join("maps")).unwrap();
    std::fs::write(
        dir.path().join("maps/guess.toml"),
        "leftLowerArm = \"Bone.007\"\n",
    )
    .unwrap();
    let bend = dir.path().join("bend.json");
    std::fs::write(
        &bend,
        r#"{"version": 1, "joints": {"@leftLowerArm": {"rotate": {"euler_deg": [0, 0, 60]}}}}"#,
    )
    .unwrap();
    let hand = dir.path().join("hand.json");
    std::fs::write(
        &hand,
        r#"{"version": 1, "joints": {"@leftHand": {"rotate": {"euler_deg": [0, 0, 60]}}}}"#,
    )
    .unwrap();
    let case = |name: &str, pose: &Path, extra: &str| {
        format!(
            "\n[[case]]\nname = \"{name}\"\nmodel = \"guess.glb\"\npose = {:?}\ngolden = \"g/{name}.png\"\n{extra}\n",
            s(pose)
        )
    };
    let m = dir.path().join("check.toml");
    let out = dir.path().join("out");
    let check = |extra: &[&str]| {
        let mut args = vec!["check", m.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend(extra);
        rigpose(&args)
    };
    let head = "[defaults]\nsize = [48, 48]\nssaa = 1\n";
    let text = [
        head.to_string(),
        case("bare", &bend, ""),
        case("mapped", &bend, "humanoid = \"maps/guess.toml\""),
        case("hand", &hand, ""),
    ]
    .concat();
    std::fs::write(&m, text).unwrap();
    let (code, stdout, stderr) = check(&[]);
    // Without the map the guessed bone is refused; with it the pose applies.
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stdout.contains("ERROR bare: ") && stdout.contains("leftLowerArm only guessed"),
        "{stdout}"
    );
    assert!(stdout.contains("FAIL mapped: no golden"), "{stdout}");
    // A pose that uses the map, not the guessed bone, warns about the gap as render does.
    let warning = format!(
        "rigpose: warning: {}: humanoid map: leftLowerArm only guessed; name it with humanoid = MAP.toml\n",
        s(&model)
    );
    assert_eq!(stderr, warning);
    assert_eq!(check(&["-q"]).2, "", "quiet prints no warnings");
    // The case's image is render's with --humanoid.
    let rendered = dir.path().join("r.png");
    let map = dir.path().join("maps/guess.toml");
    let (code, _, stderr) = rigpose(&[
        "render",
        &s(&model),
        "--pose",
        &s(&bend),
        "--humanoid",
        &s(&map),
        "--size",
        "48x48",
        "--ssaa",
        "1",
        "-q",
        "-o",
        &s(&rendered),
    ]);
    assert_eq!((code, stderr.as_str()), (0, ""));
    assert!(pixels(&out.join("mapped.actual.png")) == pixels(&rendered));
    // In [defaults] the map serves every case: nothing is refused and the gap is settled.
    let text = [
        format!("{head}humanoid = \"maps/guess.toml\"\n"),
        case("bare", &bend, ""),
        case("hand", &hand, ""),
    ]
    .concat();
    std::fs::write(&m, text).unwrap();
    let (code, stdout, stderr) = check(&[]);
    assert_eq!((code, stderr.as_str()), (1, ""), "{stdout}");
    assert!(pixels(&out.join("bare.actual.png")) == pixels(&rendered));
    // A map file that does not fit is refused where the key is, or names the model.
    for (map_text, key, want) in [
        (
            "leftLowrArm = \"x\"\n",
            "humanoid = \"maps/bad.toml\"",
            "10:1: case \"bare\": humanoid: ",
        ),
        (
            "",
            "humanoid = \"maps/none.toml\"",
            "10:1: case \"bare\": humanoid ",
        ),
    ] {
        if !map_text.is_empty() {
            std::fs::write(dir.path().join("maps/bad.toml"), map_text).unwrap();
        }
        std::fs::write(&m, [head.to_string(), case("bare", &bend, key)].concat()).unwrap();
        let (code, _, stderr) = check(&[]);
        assert_eq!(code, 2, "{stderr}");
        assert!(
            stderr.starts_with(&format!("rigpose: error: {}:{want}", s(&m))),
            "{stderr}"
        );
    }
    std::fs::write(
        dir.path().join("maps/bad.toml"),
        "leftLowerArm = \"forearm.L\"\n",
    )
    .unwrap();
    let key = "humanoid = \"maps/bad.toml\"";
    std::fs::write(&m, [head.to_string(), case("bare", &bend, key)].concat()).unwrap();
    let (code, stdout, _) = check(&[]);
    assert_eq!(code, 2);
    assert!(
        stdout.contains("ERROR bare: ") && stdout.contains("unknown joint \"forearm.L\" in skin 0"),
        "{stdout}"
    );
}
/// A manifest of one image case `c` of `model.glb` (in `dir`), 96×96, with `extra` keys.
fn one_case(dir: &Path, extra: &str) -> PathBuf {
    let m = dir.join("check.toml");
    std::fs::write(
        &m,
        format!(
            "[defaults]\nsize = [96, 96]\nssaa = 2\n\n[[case]]\nname = \"c\"\nmodel = \"model.glb\"\ngolden = \"g/c.png\"\n{extra}\n"
        ),
    )
    .unwrap();
    m
}

/// `rigpose check` of a manifest, JSON parsed: exit code and the first result.
fn check_json(m: &Path, extra: &[&str]) -> (i32, serde_json::Value) {
    let out = m.parent().unwrap().join("out");
    let mut args = vec!["check", m.to_str().unwrap(), "--json", "--out"];
    let out = s(&out);
    args.push(&out);
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = rigpose(&args);
    let v: serde_json::Value =
        serde_json::from_str(&stdout).unwrap_or_else(|_| panic!("{stdout}{stderr}"));
    (code, v["cases"][0].clone())
}

/// The sample rig with `edit` made to its glTF JSON, written to `path`.
fn edited_sample(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut glb = common::glb::Glb::read(&sample());
    edit(&mut glb.json);
    glb.write(path);
}

/// The node called `name` of a glTF JSON.
fn json_node<'a>(json: &'a mut serde_json::Value, name: &str) -> &'a mut serde_json::Value {
    json["nodes"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|n| n["name"] == name)
        .unwrap_or_else(|| panic!("no node {name}"))
}

/// The camera a golden records, read with the png crate's own decoder: a standard `tEXt`
/// chunk, which any PNG tool lists.
fn recorded_camera(golden: &Path) -> rigpose::FixedCamera {
    let file = std::io::BufReader::new(std::fs::File::open(golden).unwrap());
    let reader = png::Decoder::new(file).read_info().unwrap();
    let texts = &reader.info().uncompressed_latin1_text;
    let chunk = texts
        .iter()
        .find(|t| t.keyword == "rigpose:camera")
        .unwrap_or_else(|| panic!("{}: no rigpose:camera chunk", golden.display()));
    rigpose::FixedCamera::parse(&chunk.text).unwrap()
}

/// The box `(x0, y0, x1, y1)` of the pixels where two images of one size differ at all.
fn changed_box(a: &Rgba, b: &Rgba) -> Option<(u32, u32, u32, u32)> {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut bbox: Option<(u32, u32, u32, u32)> = None;
    for (i, (p, q)) in a.pixels.chunks(4).zip(b.pixels.chunks(4)).enumerate() {
        if p != q {
            let (x, y) = (i as u32 % a.width, i as u32 / a.width);
            bbox = Some(bbox.map_or((x, y, x, y), |(x0, y0, x1, y1)| {
                (x0.min(x), y0.min(y), x1.max(x), y1.max(y))
            }));
        }
    }
    bbox
}

#[test]
fn a_golden_owns_its_camera_so_scale_offset_and_a_longer_forearm_fail_and_a_re_export_passes() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.glb");
    let golden = dir.path().join("g/c.png");
    let file = rigpose::load(&sample()).unwrap();
    let rest = rigpose::Pose::rest(&file.rig.skeleton);
    let world = common::world(&file.rig, &rest);
    let bounds = rigpose::posed_bounds(&file.rig, &world).unwrap();
    let height = bounds.max.y - bounds.min.y;
    // A threshold fine enough for the forearm's 5 mm (a quarter pixel here).
    let tight = "threshold = 0.02\ninclude_aa = true";
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: [(&str, Edit); 3] = [
        (
            "root scaled by 1.25",
            Box::new(|j| json_node(j, "Armature")["scale"] = serde_json::json!([1.25, 1.25, 1.25])),
        ),
        (
            "root moved by 1% of the height",
            Box::new(move |j| {
                json_node(j, "Armature")["translation"] =
                    serde_json::json!([0.01 * height, 0.0, 0.0])
            }),
        ),
        (
            "forearm 2% longer",
            Box::new(|j| {
                let hand = json_node(j, "hand.L");
                let x = hand["translation"][0].as_f64().unwrap();
                hand["translation"][0] = (x * 1.02).into();
            }),
        ),
    ];
    for (framing, owned) in [("", true), ("framing = \"auto\"", false)] {
        let m = one_case(dir.path(), &format!("{tight}\n{framing}"));
        std::fs::copy(sample(), &model).unwrap();
        let _ = std::fs::remove_dir_all(dir.path().join("g"));
        let (code, r) = check_json(&m, &["--bless"]);
        assert_eq!((code, r["status"].as_str()), (0, Some("blessed")), "{r}");
        let expected = Rgba::read(&golden).unwrap();
        if owned {
            let camera = recorded_camera(&golden);
            // The camera looks at the character from the three-quarter view's side.
            assert!(camera.eye.x > 0.0 && camera.eye.z > 0.0, "{camera:?}");
        } else {
            let text = Rgba::read_text(&golden, "rigpose:camera").unwrap();
            assert_eq!(text, None, "framing = \"auto\" records nothing");
        }
        for (what, edit) in &edits {
            edited_sample(&model, edit);
            let (code, r) = check_json(&m, &[]);
            let failed = r["status"] == "fail";
            if !owned {
                // Framed on every render, a scaled or moved character draws the same picture:
                // what `check` could not see before goldens owned their cameras; and a longer
                // forearm re-frames the whole figure, changing pixels from head to feet.
                if what.starts_with("root") {
                    assert_eq!((code, failed), (0, false), "auto, {what}: {r}");
                } else {
                    assert_eq!((code, failed), (1, true), "auto, {what}: {r}");
                    let actual = Rgba::read(Path::new(r["actual"].as_str().unwrap())).unwrap();
                    let (_, y0, _, y1) = changed_box(&expected, &actual).unwrap();
                    assert!(y1 - y0 > 70, "auto, {what}: rows {y0} to {y1} changed");
                }
                continue;
            }
            assert_eq!((code, failed), (1, true), "{what}: {r}");
            if what.starts_with("forearm") {
                // The changed pixels lie around the forearm and hand only: the joints from
                // the forearm to the finger tips, projected with the recorded camera, and the
                // arm's thickness (6 cm) around them.
                let camera = recorded_camera(&golden);
                let edited = rigpose::load(&model).unwrap();
                let w = common::world(&edited.rig, &rigpose::Pose::rest(&edited.rig.skeleton));
                let (mut x0, mut y0, mut x1, mut y1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
                for name in ["forearm.L", "hand.L", "fingers.L"] {
                    let p =
                        glam::Vec3::from(w.matrices[common::node(&edited.rig, name)].translation);
                    for k in 0..27 {
                        let d = glam::Vec3::new(
                            (k % 3) as f32 - 1.0,
                            (k / 3 % 3) as f32 - 1.0,
                            (k / 9) as f32 - 1.0,
                        );
                        let q = camera.project(p + 0.06 * d, 96, 96).unwrap();
                        (x0, y0, x1, y1) = (x0.min(q.x), y0.min(q.y), x1.max(q.x), y1.max(q.y));
                    }
                }
                let actual = Rgba::read(Path::new(r["actual"].as_str().unwrap())).unwrap();
                let (cx0, cy0, cx1, cy1) = changed_box(&expected, &actual).unwrap();
                let inside = x0.floor() <= cx0 as f32
                    && y0.floor() <= cy0 as f32
                    && cx1 as f32 <= x1.ceil()
                    && cy1 as f32 <= y1.ceil();
                assert!(
                    inside,
                    "changed pixels {:?} outside the forearm's box {:?}",
                    (cx0, cy0, cx1, cy1),
                    (x0, y0, x1, y1)
                );
                // The box is the arm's, not most of the image.
                assert!(
                    (x1 - x0) * (y1 - y0) < 0.15 * 96.0 * 96.0,
                    "{:?}",
                    (x0, y0, x1, y1)
                );
            }
        }
        if owned {
            // An unchanged re-export (`rigpose pose` with no edit) and a copy both pass.
            std::fs::copy(sample(), dir.path().join("original.glb")).unwrap();
            let (code, _, stderr) = rigpose(&[
                "pose",
                &s(&dir.path().join("original.glb")),
                "-o",
                &s(&model),
            ]);
            assert_eq!(code, 0, "{stderr}");
            let (code, r) = check_json(&m, &[]);
            assert_eq!(
                (code, r["status"].as_str()),
                (0, Some("pass")),
                "re-export: {r}"
            );
            std::fs::copy(sample(), &model).unwrap();
            let (code, r) = check_json(&m, &[]);
            assert_eq!((code, r["status"].as_str()), (0, Some("pass")), "copy: {r}");
            assert_eq!(r["stats"]["diff_pixels"], 0);
        }
    }
}

#[test]
fn a_golden_without_a_camera_is_framed_as_before_with_a_note_and_bless_records_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample(), dir.path().join("model.glb")).unwrap();
    let m = one_case(dir.path(), "");
    let golden = dir.path().join("g/c.png");
    assert_eq!(check_json(&m, &["--bless"]).0, 0);
    // The golden as one made before goldens recorded cameras: the same pixels, no chunk.
    let pixels = Rgba::read(&golden).unwrap();
    pixels.write_png(&golden).unwrap();
    assert_eq!(Rgba::read_text(&golden, "rigpose:camera").unwrap(), None);
    let (code, stdout, stderr) = rigpose(&["check", &s(&m), "--out", &s(&dir.path().join("out"))]);
    assert_eq!(code, 0, "framed as before, it passes: {stdout}{stderr}");
    let notes: Vec<&str> = stdout.lines().filter(|l| l.starts_with("note ")).collect();
    assert_eq!(notes.len(), 1, "{stdout}");
    assert!(
        notes[0].starts_with("note c: the golden records no camera")
            && notes[0].contains("framed on the render as before")
            && notes[0].contains(&format!("rigpose check {} --bless --case c", m.display())),
        "{}",
        notes[0]
    );
    assert!(stderr.is_empty(), "a note is no warning: {stderr}");
    let (_, r) = check_json(&m, &[]);
    assert_eq!(r["notes"].as_array().unwrap().len(), 1, "{r}");
    // Bless records the camera though the pixels pass, and says why; then nothing to note.
    let (code, r) = check_json(&m, &["--bless"]);
    assert_eq!(code, 0);
    assert_eq!(
        r["message"], "golden written (had no recorded camera)",
        "{r}"
    );
    let camera = recorded_camera(&golden);
    let (code, r) = check_json(&m, &[]);
    assert_eq!((code, r["notes"].as_array().unwrap().len()), (0, 0), "{r}");
    assert_eq!(
        Rgba::read(&golden).unwrap(),
        pixels,
        "the camera drew the same picture"
    );
    // PNG output is deterministic: blessing again from scratch writes the same bytes.
    let bytes = std::fs::read(&golden).unwrap();
    std::fs::remove_file(&golden).unwrap();
    assert_eq!(check_json(&m, &["--bless"]).0, 0);
    assert_eq!(std::fs::read(&golden).unwrap(), bytes);
    // A golden whose camera looks another way than the case's view is framed as the case
    // says, with a note, and bless records the view's camera.
    std::fs::write(
        &m,
        std::fs::read_to_string(&m).unwrap() + "view = \"front\"\n",
    )
    .unwrap();
    let (code, r) = check_json(&m, &[]);
    assert_eq!(code, 1, "{r}");
    assert!(
        r["notes"][0]
            .as_str()
            .unwrap()
            .contains("does not look as the case's view"),
        "{r}"
    );
    assert_eq!(check_json(&m, &["--bless"]).0, 0);
    let front = recorded_camera(&golden);
    assert!(
        front.eye.x.abs() < 1e-3 * front.eye.z && camera.eye.x > 0.1,
        "{front:?}"
    );
}

#[test]
fn render_with_a_goldens_camera_draws_the_goldens_pixels() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample(), dir.path().join("model.glb")).unwrap();
    let m = one_case(dir.path(), "pose = \"wave.json\"\nview = \"front\"");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/poses/wave.json"),
        dir.path().join("wave.json"),
    )
    .unwrap();
    assert_eq!(check_json(&m, &["--bless"]).0, 0);
    let golden = dir.path().join("g/c.png");
    let expected = Rgba::read(&golden).unwrap();
    let out = dir.path().join("r.png");
    let model = s(&dir.path().join("model.glb"));
    let pose = s(&dir.path().join("wave.json"));
    let base = [
        "render",
        &model,
        "--pose",
        &pose,
        "--ssaa",
        "2",
        "-o",
        out.to_str().unwrap(),
    ];
    // --camera-from takes the golden's camera and size.
    let mut args = base.to_vec();
    args.extend(["--camera-from", golden.to_str().unwrap(), "--quiet"]);
    let (code, _, stderr) = rigpose(&args);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(Rgba::read(&out).unwrap(), expected);
    // --camera with the recorded text draws the same.
    let text = Rgba::read_text(&golden, "rigpose:camera").unwrap().unwrap();
    let mut args = base.to_vec();
    args.extend(["--camera", &text, "--size", "96x96", "--quiet"]);
    let (code, _, stderr) = rigpose(&args);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(Rgba::read(&out).unwrap(), expected);
    // A golden without a camera, and bad camera text, are refused in one line.
    let plain = dir.path().join("plain.png");
    expected.write_png(&plain).unwrap();
    let mut args = base.to_vec();
    args.extend(["--camera-from", plain.to_str().unwrap()]);
    let (code, _, stderr) = rigpose(&args);
    assert_eq!(code, 2);
    assert!(
        stderr.starts_with("rigpose: error: --camera-from ")
            && stderr.contains("plain.png: records no camera")
            && stderr.lines().count() == 1,
        "{stderr}"
    );
    let mut args = base.to_vec();
    args.extend(["--camera", "eye=0,1,4;target=0,1,4"]);
    let (code, _, stderr) = rigpose(&args);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("the target must lie apart from the eye"),
        "{stderr}"
    );
}

#[test]
fn a_clips_frames_share_one_camera_unless_framed_each_and_a_manifest_camera_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample(), dir.path().join("model.glb")).unwrap();
    let frames = "animation = \"Walk\"\nframes = [0.0, 0.5]\nsize = [32, 32]\nssaa = 1";
    let texts = |m: &Path| {
        assert_eq!(check_json(m, &["--bless"]).0, 0);
        ["g/c@0.000.png", "g/c@0.500.png"].map(|f| {
            Rgba::read_text(&dir.path().join(f), "rigpose:camera")
                .unwrap()
                .unwrap()
        })
    };
    let m = one_case(dir.path(), frames);
    let [a, b] = texts(&m);
    assert_eq!(a, b, "one camera for the clip");
    let _ = std::fs::remove_dir_all(dir.path().join("g"));
    let m = one_case(dir.path(), &format!("{frames}\nframing = \"frame\""));
    let [a, b] = texts(&m);
    assert_ne!(a, b, "each frame its own camera");
    // Blessing a missing frame of a clip keeps to the camera its other frames record.
    std::fs::remove_file(dir.path().join("g/c@0.500.png")).unwrap();
    let m = one_case(dir.path(), frames);
    let [a2, b2] = texts(&m);
    assert_eq!((a2.as_str(), b2.as_str()), (a.as_str(), a.as_str()));
    // A camera table is what the golden records, number for number.
    let _ = std::fs::remove_dir_all(dir.path().join("g"));
    let m = one_case(
        dir.path(),
        "camera = { eye = [0.5, 1.2, 4], target = [0, 0.9, 0], fov = 35, near = 0.1 }",
    );
    assert_eq!(check_json(&m, &["--bless"]).0, 0);
    assert_eq!(
        Rgba::read_text(&dir.path().join("g/c.png"), "rigpose:camera")
            .unwrap()
            .as_deref(),
        Some("eye=0.5,1.2,4;target=0,0.9,0;up=0,1,0;fov=35;near=0.1")
    );
    // Bad tables are refused at their line.
    for (extra, needle) in [
        (
            "camera = { eye = [0, 1], target = [0, 1, 0] }",
            "check.toml:9:1: case \"c\": camera: eye must be [x, y, z]",
        ),
        (
            "camera = { eye = [0, 1, 4], target = [0, 1, 0] }\nview = \"front\"",
            "leave out view",
        ),
        (
            "framing = \"tight\"",
            "check.toml:9:1: case \"c\": framing: unknown framing \"tight\" (clip, frame, auto)",
        ),
        (
            "camera = { eye = [0, 1, 4], targte = [0, 1, 0] }",
            "unknown field `targte`",
        ),
    ] {
        let m = one_case(dir.path(), extra);
        let (code, _, stderr) = rigpose(&["check", &s(&m)]);
        assert_eq!(code, 2, "{extra}: {stderr}");
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
    }
}
