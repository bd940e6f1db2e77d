//! Numeric regressions a thumbnail cannot show: joint goldens (`rigpose snapshot`, `kind =
//! "joints"` cases) and the semantic rig diff (`rigpose diff-rig`, `kind = "rig"` cases), on
//! copies of the sample with one change planted in the file each.

mod common;

use std::path::{Path, PathBuf};

use common::glb::Glb;
use common::rigpose;
use serde_json::Value;

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb")
}

/// Moves node `name`'s rest translation by `offset` in the file.
fn move_node(path: &Path, name: &str, offset: [f64; 3]) {
    let mut g = Glb::read(path);
    let n = g.node(name);
    let t = g.json["nodes"][n]["translation"]
        .as_array()
        .map(|a| a.iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>())
        .unwrap_or(vec![0.0; 3]);
    g.json["nodes"][n]["translation"] =
        serde_json::json!([t[0] + offset[0], t[1] + offset[1], t[2] + offset[2]]);
    g.write(path);
}

fn check(manifest: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "check",
        manifest.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    rigpose(&args)
}

fn case<'a>(v: &'a Value, name: &str) -> &'a Value {
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name} in {v}"))
}

#[test]
fn a_joint_golden_fails_on_a_one_millimetre_move_that_the_256_thumbnail_passes() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.glb");
    std::fs::copy(sample(), &model).unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        "[defaults]\nsize = [256, 256]\n\n\
         [[case]]\nname = \"thumb\"\nmodel = \"model.glb\"\ngolden = \"golden/thumb.png\"\n\n\
         [[case]]\nname = \"joints\"\nkind = \"joints\"\nmodel = \"model.glb\"\n\
         golden = \"golden/rest.joints.json\"\n\n\
         [[case]]\nname = \"walk-joints\"\nkind = \"joints\"\nmodel = \"model.glb\"\n\
         animation = \"Walk\"\nframes = [0.0, 0.5]\ngolden = \"golden/walk.joints.json\"\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = check(&m, &out, &["--bless"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let blessed = stdout.lines().filter(|l| l.starts_with("blessed ")).count();
    assert_eq!(blessed, 3, "{stdout}");
    // `rigpose snapshot` writes the same file as blessing the case.
    let snap = dir.path().join("cli.joints.json");
    let (code, _, stderr) = rigpose(&["snapshot", &s(&model), "-o", &s(&snap)]);
    assert_eq!(code, 0, "{stderr}");
    let golden = std::fs::read(dir.path().join("golden/rest.joints.json")).unwrap();
    assert_eq!(std::fs::read(&snap).unwrap(), golden);
    let walk = dir.path().join("walk.joints.json");
    let (code, _, stderr) = rigpose(&[
        "snapshot",
        &s(&model),
        "--animation",
        "Walk",
        "--times",
        "0,0.5",
        "-o",
        &s(&walk),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(
        std::fs::read(&walk).unwrap(),
        std::fs::read(dir.path().join("golden/walk.joints.json")).unwrap()
    );
    let v_golden: Value = serde_json::from_slice(&golden).unwrap();
    let v = &v_golden;
    assert_eq!(v["frames"][0]["joints"].as_object().unwrap().len(), 25);
    assert!(v["frames"][0]["joints"]["shin.L"]["position"].is_array());
    assert!(v["frames"][0]["bounds"].is_array());
    let (code, stdout, _) = check(&m, &out, &[]);
    assert_eq!(code, 0, "{stdout}");

    // 1 mm on a 1.8 m character: 0.14 px at 256², not a pixel counted.
    move_node(&model, "shin.L", [0.001, 0.0, 0.0]);
    let report = dir.path().join("report.html");
    let (code, stdout, _) = check(&m, &out, &["--json", "--report", &s(&report)]);
    assert_eq!(code, 1, "{stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(case(&v, "thumb")["status"], "pass", "{stdout}");
    let joints = case(&v, "joints");
    assert_eq!(joints["status"], "fail", "{stdout}");
    // shin.L and the joints below it moved by 1 mm, and no other joint.
    let worst = joints["joints"]["worst"].as_array().unwrap();
    let mut names: Vec<&str> = worst.iter().map(|e| e["joint"].as_str().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["foot.L", "shin.L", "toe.L"], "{stdout}");
    for e in worst {
        let moved = e["position"].as_f64().unwrap();
        assert!((moved - 0.001).abs() < 1e-5, "{moved}");
    }
    assert!(joints["message"].as_str().unwrap().contains("shin.L"));
    // Every frame of the clip sees it, and the evidence snapshot is attached.
    let walk = case(&v, "walk-joints");
    assert_eq!(walk["status"], "fail");
    let frames: Vec<u64> = walk["joints"]["worst"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["frame"].as_u64().unwrap())
        .collect();
    assert!(frames.contains(&0) && frames.contains(&1), "{walk}");
    let attachments = joints["attachments"].as_array().unwrap();
    assert_eq!(attachments.len(), 1);
    assert!(Path::new(attachments[0].as_str().unwrap()).is_file());
    // The moved joints, farthest first (equal distances by name), in percent of the golden's
    // height (its bounds along Y).
    let bounds = &v_golden["frames"][0]["bounds"];
    let height = bounds[1][1].as_f64().unwrap() - bounds[0][1].as_f64().unwrap();
    let moved = &joints["moved"];
    assert_eq!(moved["count"], 3, "{moved}");
    assert!(
        (moved["height"].as_f64().unwrap() - height).abs() < 1e-6,
        "{moved}"
    );
    let rows = moved["joints"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|e| e["joint"].as_str().unwrap()).collect();
    assert_eq!(names, ["foot.L", "shin.L", "toe.L"], "{moved}");
    for e in rows {
        let d = e["distance"].as_f64().unwrap();
        let percent = e["percent_of_height"].as_f64().unwrap();
        assert!((percent - 100.0 * d / height).abs() < 1e-4, "{e}");
        assert_eq!(e["frame"], Value::Null, "one pose: no frame");
    }
    assert!(case(&v, "walk-joints")["moved"]["joints"][0]["frame"].is_u64());
    let page = std::fs::read_to_string(&report).unwrap();
    assert!(
        page.contains(&format!(
            "<tr class=\"joint\" data-joint=\"shin.L\" data-distance=\"{:e}\"><td>shin.L</td><td>0.001000</td><td>{:.4}%</td>",
            rows[1]["distance"].as_f64().unwrap() as f32,
            rows[1]["percent_of_height"].as_f64().unwrap() as f32
        )),
        "report"
    );

    // A tolerance of 1e-3 × size (1.8 mm) lets it pass; bless makes it the new golden.
    let relaxed = std::fs::read_to_string(&m).unwrap().replace(
        "golden = \"golden/rest.joints.json\"",
        "golden = \"golden/rest.joints.json\"\nposition_tolerance = 1e-3",
    );
    let m2 = dir.path().join("relaxed.toml");
    std::fs::write(&m2, relaxed).unwrap();
    let (code, stdout, _) = check(&m2, &out, &["--case", "joints"]);
    assert_eq!(code, 0, "{stdout}");
    let (code, stdout, _) = check(&m, &out, &["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    assert!(
        stdout.contains("blessed joints: golden written (differed)"),
        "{stdout}"
    );
    let (code, stdout, _) = check(&m, &out, &[]);
    assert_eq!(code, 0, "{stdout}");
}

#[test]
fn joint_and_rig_case_keys_and_snapshot_arguments_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.glb");
    std::fs::copy(sample(), &model).unwrap();
    let m = dir.path().join("check.toml");
    for (case, key) in [
        ("kind = \"joints\"\ngolden = \"g.png\"", "golden"),
        (
            "kind = \"joints\"\ngolden = \"g.json\"\nmask = \"m.png\"",
            "mask",
        ),
        (
            "kind = \"rig\"\ngolden = \"g.glb\"\npose = \"p.json\"",
            "pose",
        ),
        ("golden = \"g.png\"\nrandom_poses = 3", "random_poses"),
        (
            "kind = \"joints\"\ngolden = \"g.json\"\nview = \"front\"",
            "view",
        ),
        (
            "kind = \"rig\"\ngolden = \"g.glb\"\nthreshold = 0.2",
            "threshold",
        ),
        (
            "golden = \"g.png\"\nposition_tolerance = 1e-3",
            "position_tolerance",
        ),
        (
            "kind = \"joints\"\ngolden = \"g.json\"\nweight_tolerance = 0.1",
            "weight_tolerance",
        ),
        (
            "kind = \"joints\"\ngolden = \"g.json\"\nposition_tolerance = -1.0",
            "position_tolerance",
        ),
    ] {
        std::fs::write(
            &m,
            format!("[[case]]\nname = \"c\"\nmodel = \"model.glb\"\n{case}\n"),
        )
        .unwrap();
        let (code, _, stderr) = check(&m, &dir.path().join("out"), &[]);
        assert_eq!(code, 2, "{case}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains(key) && stderr.contains("check.toml:"),
            "{stderr}"
        );
    }
    for (args, expect) in [
        (vec!["-o", "x.png"], "must be a .json file"),
        (
            vec!["--animation", "Walk", "-o", "x.json"],
            "--animation needs --time",
        ),
        (
            vec!["--animation", "Nope", "--frames", "2", "-o", "x.json"],
            "Nope",
        ),
    ] {
        let mut a = vec!["snapshot", model.to_str().unwrap()];
        a.extend(args);
        let (code, _, stderr) = rigpose(&a);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains(expect), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    // The snapshot never overwrites its model.
    let (code, _, stderr) = rigpose(&["snapshot", &s(&model), "-o", &s(&model)]);
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(
        std::fs::read(&model).unwrap(),
        std::fs::read(sample()).unwrap()
    );
}

/// The skin-joint index of node `name`.
fn joint_index(g: &Glb, name: &str) -> usize {
    let node = g.node(name) as u64;
    g.json["skins"][0]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .position(|j| j.as_u64() == Some(node))
        .unwrap()
}

/// Hands half of `from`'s weight to `to` on every vertex `from` influences by more than 0.1
/// (with a free slot); returns how many vertices changed.
fn plant_weight_change(g: &mut Glb, from: &str, to: &str) -> usize {
    let (jf, jt) = (joint_index(g, from) as u8, joint_index(g, to) as u8);
    let prims: Vec<(usize, usize, usize)> = g.json["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m["primitives"].as_array().unwrap().clone())
        .map(|p| {
            let j = p["attributes"]["JOINTS_0"].as_u64().unwrap() as usize;
            let w = p["attributes"]["WEIGHTS_0"].as_u64().unwrap() as usize;
            let count = g.json["accessors"][w]["count"].as_u64().unwrap() as usize;
            (j, w, count)
        })
        .collect();
    let mut planted = 0;
    for (ja, wa, count) in prims {
        assert_eq!(g.json["accessors"][ja]["componentType"], 5121);
        for i in 0..count {
            let (at, _) = g.element(ja, i);
            let mut ws = g.floats(wa, i);
            let js = &mut g.bin[at..at + 4];
            if let Some(k) = (0..4).find(|&k| js[k] == jf && ws[k] > 0.1) {
                if let Some(f) = (0..4).find(|&f| ws[f] == 0.0) {
                    js[f] = jt;
                    ws[f] = ws[k] * 0.5;
                    ws[k] *= 0.5;
                    g.set_floats(wa, i, &ws);
                    planted += 1;
                }
            }
        }
    }
    planted
}

fn diff_rig(a: &Path, b: &Path, extra: &[&str]) -> (i32, Value, String) {
    let mut args = vec![
        "diff-rig",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = rigpose(&args);
    let v = serde_json::from_str(&stdout).unwrap_or(Value::Null);
    (code, v, stderr)
}

fn names(list: &Value, key: &str) -> Vec<String> {
    list.as_array()
        .unwrap()
        .iter()
        .map(|x| x[key].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn diff_rig_names_each_planted_change_and_nothing_in_an_equivalent_re_export() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.glb");
    std::fs::copy(sample(), &a).unwrap();
    let variant = |name: &str, edit: &dyn Fn(&mut Glb)| {
        let mut g = Glb::read(&a);
        edit(&mut g);
        let p = dir.path().join(name);
        g.write(&p);
        p
    };

    // Equivalent re-exports: the JSON re-formatted with its keys reordered, and the GLB
    // converted to a .gltf with its buffer beside it.
    let reformatted = dir.path().join("reformatted.glb");
    {
        let g = Glb::read(&a);
        let pretty = serde_json::to_string_pretty(&g.json).unwrap();
        let mut json: Value = serde_json::from_str(&pretty).unwrap();
        json.as_object_mut().unwrap().sort_keys();
        let mut g2 = Glb { json, bin: g.bin };
        g2.json["asset"]["generator"] = "a re-export".into();
        g2.write(&reformatted);
    }
    assert_ne!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&reformatted).unwrap()
    );
    let gltf = dir.path().join("converted.gltf");
    let (code, _, stderr) = rigpose(&["pose", &s(&a), "-o", &s(&gltf)]);
    assert_eq!(code, 0, "{stderr}");
    for b in [&a, &reformatted, &gltf] {
        let (code, v, stderr) = diff_rig(&a, b, &["--random", "6", "--seed", "3"]);
        assert_eq!(code, 0, "{}: {v} {stderr}", b.display());
        assert_eq!(v["equal"], true);
        assert_eq!(
            v["moved"],
            serde_json::json!([]),
            "no joint stands elsewhere"
        );
        let (code, stdout, _) = rigpose(&["diff-rig", &s(&a), &s(b)]);
        assert_eq!(code, 0);
        assert!(stdout.contains("equal within tolerance"), "{stdout}");
    }

    // A weight change on one vertex group.
    let mut planted = 0;
    let weights = variant("weights.glb", &|g| {
        let n = plant_weight_change(g, "forearm.L", "upper_arm.L");
        assert!(n > 10);
    });
    {
        let mut g = Glb::read(&a);
        planted += plant_weight_change(&mut g, "forearm.L", "upper_arm.L");
    }
    let (code, v, _) = diff_rig(&a, &weights, &[]);
    assert_eq!(code, 1, "{v}");
    assert_eq!(v["weights"]["changed"].as_u64().unwrap() as usize, planted);
    assert_eq!(
        names(&v["weights"]["joints"], "joint"),
        ["forearm.L", "upper_arm.L"]
    );
    for key in [
        "renamed",
        "reparented",
        "bind",
        "rest",
        "moved",
        "added",
        "removed",
    ] {
        assert!(v[key].as_array().unwrap().is_empty(), "{key}: {v}");
    }
    let region = &v["poses"]["regions"][0];
    assert!(
        region["pose"].as_str().unwrap().starts_with("random-"),
        "{v}"
    );

    // Under the sample's pose files, the worst pose is named by its file.
    let poses = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/poses");
    let (code, v, stderr) = diff_rig(&a, &weights, &["--poses", poses.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(v["poses"]["poses"], 5);
    let pose = v["poses"]["regions"][0]["pose"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        ["crouch", "reach", "tpose-to-apose", "walk-mid", "wave"].contains(&pose.as_str()),
        "{pose}"
    );

    // A re-parented joint: hand.R moves from forearm.R to upper_arm.R, keeping its place.
    let reparented = variant("reparented.glb", &|g| {
        let (hand, forearm, upper) = (g.node("hand.R"), g.node("forearm.R"), g.node("upper_arm.R"));
        let children = g.json["nodes"][forearm]["children"].as_array_mut().unwrap();
        children.retain(|c| c.as_u64() != Some(hand as u64));
        if children.is_empty() {
            g.json["nodes"][forearm]
                .as_object_mut()
                .unwrap()
                .remove("children");
        }
        g.json["nodes"][upper]["children"]
            .as_array_mut()
            .unwrap()
            .push(hand.into());
        // hand.R's local translation is now relative to upper_arm.R.
        let f = g.json["nodes"][forearm]["translation"].clone();
        let h = g.json["nodes"][hand]["translation"].clone();
        let sum: Vec<f64> = (0..3)
            .map(|k| f[k].as_f64().unwrap_or(0.0) + h[k].as_f64().unwrap_or(0.0))
            .collect();
        g.json["nodes"][hand]["translation"] = serde_json::json!(sum);
    });
    let (code, v, _) = diff_rig(&a, &reparented, &[]);
    assert_eq!(code, 1);
    assert_eq!(names(&v["reparented"], "joint"), ["hand.R"], "{v}");
    assert_eq!(v["reparented"][0]["from"], "forearm.R");
    assert_eq!(v["reparented"][0]["to"], "upper_arm.R");
    assert!(v["renamed"].as_array().unwrap().is_empty());

    // A changed inverse bind matrix.
    let ibm = variant("ibm.glb", &|g| {
        let accessor = g.json["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize;
        let k = joint_index(g, "shin.L");
        let mut m = g.floats(accessor, k);
        m[13] += 0.01;
        g.set_floats(accessor, k, &m);
    });
    let (code, v, _) = diff_rig(&a, &ibm, &[]);
    assert_eq!(code, 1);
    assert_eq!(names(&v["bind"], "joint"), ["shin.L"], "{v}");
    assert!(
        v["rest"].as_array().unwrap().is_empty() && v["reparented"].as_array().unwrap().is_empty()
    );

    // A renamed joint.
    let renamed = variant("renamed.glb", &|g| {
        let n = g.node("forearm.L");
        g.json["nodes"][n]["name"] = "lowerarm_l".into();
    });
    let (code, v, _) = diff_rig(&a, &renamed, &[]);
    assert_eq!(code, 1);
    assert_eq!(names(&v["renamed"], "from"), ["forearm.L"], "{v}");
    assert_eq!(names(&v["renamed"], "to"), ["lowerarm_l"]);
    assert!(
        v["added"].as_array().unwrap().is_empty() && v["removed"].as_array().unwrap().is_empty()
    );
    // The sample's pose files name forearm.L: carried over to lowerarm_l, they pose B alike.
    let (code, v, stderr) = diff_rig(&a, &renamed, &["--poses", poses.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(names(&v["renamed"], "to"), ["lowerarm_l"]);
    assert_eq!(v["poses"]["poses"], 5);
    assert!(v["poses"]["largest"].as_f64().unwrap() < 1e-5, "{v}");
    let (code, text, _) = rigpose(&["diff-rig", &s(&a), &s(&renamed)]);
    assert_eq!(code, 1);
    assert!(text.contains("forearm.L -> lowerarm_l"), "{text}");

    // Errors: exit 2, one line naming the file.
    let missing = dir.path().join("missing.glb");
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let (a, missing, empty) = (s(&a), s(&missing), s(&empty));
    for extra in [
        vec![missing.as_str()],
        vec![a.as_str(), "--poses", empty.as_str()],
        vec![a.as_str(), "--random", "5000"],
        vec![a.as_str(), "--skin-b", "3"],
        vec![a.as_str(), "--weight-tolerance", "-1"],
    ] {
        let mut args = vec!["diff-rig", a.as_str()];
        args.extend(extra);
        let (code, _, stderr) = rigpose(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
}

#[test]
fn a_rig_case_blesses_passes_and_fails_naming_the_change() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.glb");
    std::fs::copy(sample(), &model).unwrap();
    let m = dir.path().join("check.toml");
    std::fs::write(
        &m,
        "[[case]]\nname = \"rig\"\nkind = \"rig\"\nmodel = \"model.glb\"\n\
         golden = \"golden/model.glb\"\nrandom_poses = 4\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, _) = check(&m, &out, &[]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("no golden"), "{stdout}");
    let (code, stdout, _) = check(&m, &out, &["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    // A GLB model is blessed byte for byte.
    assert_eq!(
        std::fs::read(dir.path().join("golden/model.glb")).unwrap(),
        std::fs::read(&model).unwrap()
    );
    let (code, stdout, _) = check(&m, &out, &[]);
    assert_eq!(code, 0, "{stdout}");
    let mut g = Glb::read(&model);
    let n = g.node("shin.R");
    g.json["nodes"][n]["name"] = "calf_r".into();
    g.write(&model);
    let junit = dir.path().join("junit.xml");
    let (code, stdout, _) = check(&m, &out, &["--json", "--junit", &s(&junit)]);
    assert_eq!(code, 1, "{stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let r = case(&v, "rig");
    assert!(
        r["message"]
            .as_str()
            .unwrap()
            .contains("renamed shin.R -> calf_r"),
        "{r}"
    );
    assert_eq!(r["rig"]["renamed"][0]["to"], "calf_r");
    let evidence = r["attachments"][0].as_str().unwrap();
    assert!(std::fs::read_to_string(evidence)
        .unwrap()
        .contains("shin.R -> calf_r"));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains(&format!("[[ATTACHMENT|{evidence}]]")), "{xml}");
    let (code, stdout, _) = check(&m, &out, &["--bless"]);
    assert_eq!(code, 0, "{stdout}");
    let (code, stdout, _) = check(&m, &out, &[]);
    assert_eq!(code, 0, "{stdout}");
    // A joint moved 2 mm: it and the joints below it stand 2 mm aside in the rest pose.
    move_node(&model, "shin.L", [0.002, 0.0, 0.0]);
    let (code, stdout, _) = check(&m, &out, &["--json"]);
    assert_eq!(code, 1, "{stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let moved = &case(&v, "rig")["moved"];
    assert_eq!(moved["count"], 3, "{moved}");
    let rows = moved["joints"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|e| e["joint"].as_str().unwrap()).collect();
    assert_eq!(names, ["foot.L", "shin.L", "toe.L"], "{moved}");
    for e in rows {
        assert!(
            (e["distance"].as_f64().unwrap() - 0.002).abs() < 1e-5,
            "{e}"
        );
        assert!(e["rotation_deg"].as_f64().unwrap() < 1e-3, "{e}");
    }
}

#[test]
fn diff_rig_takes_humanoid_map_files_for_matching_and_for_the_poses_bones() {
    let dir = tempfile::tempdir().unwrap();
    let guess = common::guessed_forearm_rig(dir.path());
    let basic = common::fixture_models().join("humanoid_basic.glb");
    let map = dir.path().join("map.toml");
    std::fs::write(&map, "leftLowerArm = \"Bone.007\"\n").unwrap();
    let warning = |flag: &str| {
        format!(
            "rigpose: warning: {}: humanoid map: leftLowerArm only guessed; name it with {flag} MAP.toml\n",
            s(&guess)
        )
    };
    // The renamed forearm is matched by its bone, which B's map only guessed: a warning, until
    // B's map file names it.
    for (extra, stderr) in [
        (&[][..], warning("--humanoid")),
        (&["--humanoid-b", map.to_str().unwrap()][..], String::new()),
    ] {
        let (code, v, err) = diff_rig(&basic, &guess, extra);
        assert_eq!((code, err), (1, stderr), "{extra:?}");
        assert_eq!(v["renamed"][0]["to"], "Bone.007");
        assert_eq!(v["renamed"][0]["matched_by"], "humanoid");
    }
    // --humanoid alone is both rigs' map: A has no Bone.007.
    let (code, _, err) = diff_rig(&basic, &guess, &["--humanoid", map.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with(&format!("rigpose: error: {}: ", s(&basic)))
            && err.contains("unknown joint \"Bone.007\""),
        "{err}"
    );
    // --poses files name bones through A's map.
    let poses = dir.path().join("poses");
    std::fs::create_dir(&poses).unwrap();
    std::fs::write(
        poses.join("bend.json"),
        r#"{"version": 1, "joints": {"@leftLowerArm": {"rotate": {"euler_deg": [0, 0, 60]}}}}"#,
    )
    .unwrap();
    let other = dir.path().join("other.glb");
    std::fs::copy(&guess, &other).unwrap();
    let p = poses.to_str().unwrap();
    let (code, _, err) = diff_rig(&guess, &other, &["--poses", p]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("leftLowerArm only guessed"), "{err}");
    let (code, v, err) = diff_rig(
        &guess,
        &other,
        &["--poses", p, "--map", map.to_str().unwrap()],
    );
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(v["poses"]["poses"], 1, "{v}");
}
