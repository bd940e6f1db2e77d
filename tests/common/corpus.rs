//! The rigs of `tests/fixtures/corpus` (made by `tools/corpus/make.py`) with their ground truth,
//! and a humanoid map file of each truth, for the checks that run on every rig.

use std::path::{Path, PathBuf};

use glam::Vec3;
use serde_json::Value;

/// One corpus rig: its model, its truth (`NAME.truth.json`) and a map file of the truth's
/// humanoid bones (`--humanoid`), in a temporary folder that lives as long as the rig.
pub struct CorpusRig {
    pub name: String,
    pub model: PathBuf,
    pub truth: Value,
    pub map: PathBuf,
    _dir: tempfile::TempDir,
}

/// Every rig of the corpus, by name.
pub fn corpus() -> Vec<CorpusRig> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/corpus");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        let Some(name) = file.strip_suffix(".truth.json") else {
            continue;
        };
        let truth: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let map = tmp.path().join("map.toml");
        let text: String = truth["humanoid"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(bone, joint)| format!("{bone} = {joint}\n"))
            .collect();
        std::fs::write(&map, text).unwrap();
        let model = dir.join(truth["file"].as_str().unwrap());
        assert!(model.exists(), "{name}");
        out.push(CorpusRig {
            name: name.to_string(),
            model,
            truth,
            map,
            _dir: tmp,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    assert!(out.len() >= 10, "the corpus has {} rigs", out.len());
    out
}

/// A truth's axis (`"+X"`, `"-Z"`, ...) as a unit vector.
pub fn axis(text: &str) -> Vec3 {
    let sign = if text.starts_with('-') { -1.0 } else { 1.0 };
    sign * match &text[1..] {
        "X" => Vec3::X,
        "Y" => Vec3::Y,
        "Z" => Vec3::Z,
        other => panic!("axis {other}"),
    }
}
