//! Thumbnails of a library of models (`rigpose thumbnails`): finding the inputs under some
//! folders, the mirrored output names, each input's content hash, the index (`index.json`)
//! that records what became of every input, and the incremental decision (an input whose
//! content and options match its entry, and whose output is there, is not rendered again).
//!
//! The index is deterministic: entries sorted by path, no timestamps, and only what the inputs
//! and the options decide, whatever the thread count.

use std::collections::{BTreeMap, HashSet};
use std::io::Read;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::humanoid::{HumanBone, HumanoidMap};
use crate::model::fk::forward_kinematics;
use crate::model::geometry::posed_bounds;
use crate::model::pose::{Pose, WorldTransforms};
use crate::model::rig::Rig;

/// The index's file name in the output folder.
pub const INDEX_FILE: &str = "index.json";

/// The index format's version; an index of another version is ignored (everything renders).
pub const INDEX_VERSION: u32 = 1;

/// What an input is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A glTF model: `.gltf`, `.glb`, or `.vrm` (a GLB with a VRM extension).
    Gltf,
    /// A BVH take (`.bvh`), drawn as its skeleton.
    Bvh,
}

/// The kind of `path` by its extension (case-insensitive), `.bvh` only when `include_bvh`.
pub fn input_kind(path: &Path, include_bvh: bool) -> Option<InputKind> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "gltf" | "glb" | "vrm" => Some(InputKind::Gltf),
        "bvh" if include_bvh => Some(InputKind::Bvh),
        _ => None,
    }
}

/// One input of a library.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LibraryInput {
    /// The file, as found (the folder named joined with the path below it).
    pub path: PathBuf,
    /// Its path below the folder named (its file name for a file named), `/`-separated: its
    /// key in the index and the shape of its output's path.
    pub rel: String,
    /// What it is.
    pub kind: InputKind,
}

impl LibraryInput {
    /// The output's path below the output folder: `rel` with its extension replaced by `ext`
    /// (`chars/hero.glb` → `chars/hero.png`).
    pub fn output(&self, ext: &str) -> String {
        output_name(&self.rel, ext)
    }
}

/// `rel` with its extension replaced by `ext`.
pub fn output_name(rel: &str, ext: &str) -> String {
    let (dir, name) = rel.rsplit_once('/').map_or(("", rel), |(d, n)| (d, n));
    let stem = match name.rfind('.') {
        Some(i) if i > 0 => &name[..i],
        _ => name,
    };
    if dir.is_empty() {
        format!("{stem}.{ext}")
    } else {
        format!("{dir}/{stem}.{ext}")
    }
}

/// What some folders and files hold.
#[derive(Debug, Default)]
pub struct FoundInputs {
    /// The inputs, each once, in the order named, each folder's sorted by path.
    pub inputs: Vec<LibraryInput>,
    /// Entries with an input's extension that are not regular files (FIFOs, devices, broken
    /// links).
    pub skipped: Vec<PathBuf>,
}

/// The files named, and the inputs under the folders named (recursively; symbolic links to
/// folders are not followed), each once. An I/O error names the path it concerns.
pub fn find_inputs(roots: &[PathBuf], include_bvh: bool) -> Result<FoundInputs, String> {
    let mut found = FoundInputs::default();
    for root in roots {
        let meta = std::fs::metadata(root).map_err(|e| format!("{}: {e}", root.display()))?;
        if meta.is_dir() {
            let mut here = FoundInputs::default();
            walk(root, root, include_bvh, &mut here)
                .map_err(|e| format!("{}: cannot list: {e}", root.display()))?;
            here.inputs.sort_by(|a, b| a.rel.cmp(&b.rel));
            here.skipped.sort();
            found.inputs.extend(here.inputs);
            found.skipped.extend(here.skipped);
        } else if meta.is_file() {
            let rel = root
                .file_name()
                .map_or_else(|| "model".into(), |n| n.to_string_lossy().into_owned());
            found.inputs.push(LibraryInput {
                path: root.clone(),
                kind: input_kind(root, true).unwrap_or(InputKind::Gltf),
                rel,
            });
        } else {
            found.skipped.push(root.clone());
        }
    }
    let mut seen = HashSet::new();
    found.inputs.retain(|f| seen.insert(f.path.clone()));
    Ok(found)
}

fn walk(root: &Path, dir: &Path, include_bvh: bool, out: &mut FoundInputs) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        let kind = entry.file_type()?;
        if kind.is_dir() {
            walk(root, &path, include_bvh, out)?;
        } else if let Some(input) = input_kind(&path, include_bvh) {
            // A link counts as what it points to; anything else that is not a file is skipped.
            if kind.is_file() || path.is_file() {
                let rel = relative(root, &path);
                out.inputs.push(LibraryInput {
                    path,
                    rel,
                    kind: input,
                });
            } else {
                out.skipped.push(path);
            }
        }
    }
    Ok(())
}

/// `path` below `root`, `/`-separated.
fn relative(root: &Path, path: &Path) -> String {
    let below = path.strip_prefix(root).unwrap_or(path);
    let parts: Vec<String> = below
        .components()
        .filter_map(|c| match c {
            Component::Normal(p) => Some(p.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect();
    parts.join("/")
}

/// For each input, the input found before it with the same output (`a/hero.glb` and
/// `a/hero.gltf` both make `a/hero.png`), if any: such an input is not rendered.
pub fn output_clashes<'a>(inputs: &'a [LibraryInput], ext: &str) -> Vec<Option<&'a str>> {
    let mut first: BTreeMap<String, &str> = BTreeMap::new();
    inputs
        .iter()
        .map(|input| {
            let out = input.output(ext);
            match first.get(&out) {
                Some(&earlier) => Some(earlier),
                None => {
                    first.insert(out, &input.rel);
                    None
                }
            }
        })
        .collect()
}

/// The content hash of an input: BLAKE3 over all its bytes and, for a glTF model, those of
/// every buffer and image file it names (each under its URI's path; a missing one hashes as
/// missing), as `blake3:<hex>`. Only a regular file is read. Its modification time plays no
/// part: a file rewritten with the same bytes is unchanged.
pub fn content_hash(
    path: &Path,
    kind: InputKind,
    allow_external: bool,
) -> Result<String, std::io::Error> {
    let mut hasher = blake3::Hasher::new();
    let bytes = crate::gltf_io::read_regular(path, u64::MAX)?;
    hasher.update(&(bytes.len() as u64).to_le_bytes());
    hasher.update(&bytes);
    if kind == InputKind::Gltf {
        for file in crate::gltf_io::referenced_files(path, &bytes, allow_external) {
            let name = file.to_string_lossy();
            hasher.update(&(name.len() as u64).to_le_bytes());
            hasher.update(name.as_bytes());
            match std::fs::File::open(&file) {
                Ok(f) if f.metadata().is_ok_and(|m| m.is_file()) => {
                    let mut buf = Vec::new();
                    f.take(u64::MAX).read_to_end(&mut buf)?;
                    hasher.update(b"file");
                    hasher.update(&(buf.len() as u64).to_le_bytes());
                    hasher.update(&buf);
                }
                _ => {
                    hasher.update(b"missing");
                }
            }
        }
    }
    Ok(format!("blake3:{}", hasher.finalize().to_hex()))
}

/// The fingerprint of the options that decide an output: BLAKE3 over rigpose's version and
/// `parts` (each option's canonical text), as `blake3:<hex>`.
pub fn options_fingerprint(parts: &[&str]) -> String {
    let mut hasher = blake3::Hasher::new();
    hasher.update(env!("CARGO_PKG_VERSION").as_bytes());
    for p in parts {
        hasher.update(&(p.len() as u64).to_le_bytes());
        hasher.update(p.as_bytes());
    }
    format!("blake3:{}", hasher.finalize().to_hex())
}

/// What became of an input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EntryStatus {
    /// Its output was written by this run.
    Rendered,
    /// Its content and the options match the index, and its output is there: not rendered
    /// again (`--incremental`).
    Unchanged,
    /// It could not be loaded, posed, rendered or written (the error says why).
    Failed,
}

/// A box in the index.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundsEntry {
    /// Smallest corner.
    pub min: [f32; 3],
    /// Largest corner.
    pub max: [f32; 3],
}

/// How much of the humanoid skeleton a model's map covers.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Coverage {
    /// Bones mapped to a joint.
    pub mapped: usize,
    /// Bones a humanoid map has.
    pub bones: usize,
    /// Required bones left unmapped (VRM names).
    pub missing_required: Vec<String>,
}

impl Coverage {
    /// The coverage of `map`.
    pub fn of(map: &HumanoidMap) -> Coverage {
        Coverage {
            mapped: map.len(),
            bones: HumanBone::ALL.len(),
            missing_required: map
                .missing_required()
                .into_iter()
                .map(|b| b.name().to_string())
                .collect(),
        }
    }
}

/// What a model holds, as the index records it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelFacts {
    /// Joints of its skins (each once).
    pub joints: usize,
    /// Triangles of its meshes.
    pub triangles: usize,
    /// The box around the posed geometry (the joints where there is none).
    pub bounds: Option<BoundsEntry>,
    /// The humanoid map's coverage (none without a skin).
    pub humanoid: Option<Coverage>,
}

impl ModelFacts {
    /// The facts of `rig` in `pose`, with its humanoid map.
    pub fn of(rig: &Rig, pose: &Pose, map: Option<&HumanoidMap>) -> ModelFacts {
        let joints: HashSet<usize> = rig
            .skins
            .iter()
            .flat_map(|s| s.joints.iter().copied())
            .collect();
        let triangles = rig
            .meshes
            .iter()
            .flat_map(|m| m.primitives.iter())
            .map(|p| p.triangles.len())
            .sum();
        let mut world = WorldTransforms::new(&rig.skeleton);
        forward_kinematics(&rig.skeleton, pose, &mut world);
        let bounds = posed_bounds(rig, &world).map(|b| BoundsEntry {
            min: b.min.to_array(),
            max: b.max.to_array(),
        });
        ModelFacts {
            joints: joints.len(),
            triangles,
            bounds,
            humanoid: map.map(Coverage::of),
        }
    }
}

/// One input in the index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexEntry {
    /// The input below the folder named (`chars/hero.glb`).
    pub path: String,
    /// Its output below the output folder (`chars/hero.png`).
    pub output: String,
    /// What became of it.
    pub status: EntryStatus,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The warnings it raised, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Its content hash ([`content_hash`]), when it could be read.
    #[serde(default)]
    pub hash: Option<String>,
    /// Joints of its skins.
    #[serde(default)]
    pub joints: Option<usize>,
    /// Triangles of its meshes.
    #[serde(default)]
    pub triangles: Option<usize>,
    /// The box around the posed figure.
    #[serde(default)]
    pub bounds: Option<BoundsEntry>,
    /// The humanoid map's coverage.
    #[serde(default)]
    pub humanoid: Option<Coverage>,
}

impl IndexEntry {
    /// An entry of `input` with its output `output`, without facts.
    pub fn new(input: &LibraryInput, output: String, status: EntryStatus) -> IndexEntry {
        IndexEntry {
            path: input.rel.clone(),
            output,
            status,
            error: None,
            warnings: Vec::new(),
            hash: None,
            joints: None,
            triangles: None,
            bounds: None,
            humanoid: None,
        }
    }

    /// Records `facts`.
    pub fn set_facts(&mut self, facts: ModelFacts) {
        self.joints = Some(facts.joints);
        self.triangles = Some(facts.triangles);
        self.bounds = facts.bounds;
        self.humanoid = facts.humanoid;
    }
}

/// `index.json`: the options' fingerprint and one entry per input, sorted by path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryIndex {
    /// [`INDEX_VERSION`].
    pub version: u32,
    /// The rigpose version that wrote it.
    pub rigpose: String,
    /// [`options_fingerprint`] of the run.
    pub options: String,
    /// The entries, sorted by path.
    pub entries: Vec<IndexEntry>,
}

impl LibraryIndex {
    /// An index of `entries` (sorted here) made with the options of `fingerprint`.
    pub fn new(fingerprint: String, mut entries: Vec<IndexEntry>) -> LibraryIndex {
        entries.sort_by(|a, b| a.path.cmp(&b.path));
        LibraryIndex {
            version: INDEX_VERSION,
            rigpose: env!("CARGO_PKG_VERSION").to_string(),
            options: fingerprint,
            entries,
        }
    }

    /// Parses an index; `None` when it is not one of this version.
    pub fn parse(bytes: &[u8]) -> Option<LibraryIndex> {
        serde_json::from_slice::<LibraryIndex>(bytes)
            .ok()
            .filter(|i| i.version == INDEX_VERSION)
    }

    /// The index as written: pretty JSON ending in a newline.
    pub fn to_json(&self) -> Vec<u8> {
        let mut bytes = serde_json::to_vec_pretty(self).expect("an index serialises");
        bytes.push(b'\n');
        bytes
    }

    /// The entry of `input` when it need not be rendered again: this index was made with the
    /// options of `fingerprint`, the entry has the content hash `hash` and the output
    /// `output`, it did not fail, and its output is a file in `out_dir`.
    pub fn unchanged(
        &self,
        fingerprint: &str,
        input: &LibraryInput,
        output: &str,
        hash: &str,
        out_dir: &Path,
    ) -> Option<&IndexEntry> {
        if self.options != fingerprint {
            return None;
        }
        let i = self
            .entries
            .binary_search_by(|e| e.path.as_str().cmp(&input.rel))
            .ok()?;
        let entry = &self.entries[i];
        let target = out_dir.join(output);
        // A touched input (newer than its image, as make sees it) is drawn again even when its
        // bytes are the same: `touch` is how users ask for it. The index keeps no times, so it
        // stays the same bytes for the same inputs.
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        if let (Some(i), Some(o)) = (modified(&input.path), modified(&target)) {
            if i > o {
                return None;
            }
        }
        (entry.status != EntryStatus::Failed
            && entry.hash.as_deref() == Some(hash)
            && entry.output == output
            && target.is_file())
        .then_some(entry)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(rel: &str) -> LibraryInput {
        LibraryInput {
            path: PathBuf::from(rel),
            rel: rel.into(),
            kind: InputKind::Gltf,
        }
    }

    #[test]
    fn outputs_mirror_the_path_with_the_extension_replaced() {
        assert_eq!(output_name("chars/hero.glb", "png"), "chars/hero.png");
        assert_eq!(output_name("a/b/v.1.vrm", "gif"), "a/b/v.1.gif");
        assert_eq!(output_name("plain", "png"), "plain.png");
        assert_eq!(output_name(".hidden", "png"), ".hidden.png");
    }

    #[test]
    fn a_second_input_with_the_same_output_names_the_first() {
        let inputs = [
            input("a/hero.glb"),
            input("a/hero.gltf"),
            input("b/hero.glb"),
        ];
        assert_eq!(
            output_clashes(&inputs, "png"),
            [None, Some("a/hero.glb"), None]
        );
    }

    #[test]
    fn unchanged_needs_the_same_options_hash_output_and_the_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.png"), b"png").unwrap();
        let a = input("a.glb");
        let mut entry = IndexEntry::new(&a, "a.png".into(), EntryStatus::Rendered);
        entry.hash = Some("h".into());
        let index = LibraryIndex::new("opts".into(), vec![entry.clone()]);
        assert!(index
            .unchanged("opts", &a, "a.png", "h", dir.path())
            .is_some());
        assert!(index
            .unchanged("other", &a, "a.png", "h", dir.path())
            .is_none());
        assert!(index
            .unchanged("opts", &a, "a.png", "h2", dir.path())
            .is_none());
        assert!(index
            .unchanged("opts", &a, "a.gif", "h", dir.path())
            .is_none());
        assert!(index
            .unchanged("opts", &input("b.glb"), "a.png", "h", dir.path())
            .is_none());
        std::fs::remove_file(dir.path().join("a.png")).unwrap();
        assert!(index
            .unchanged("opts", &a, "a.png", "h", dir.path())
            .is_none());
        // A failed entry is rendered again.
        std::fs::write(dir.path().join("a.png"), b"png").unwrap();
        entry.status = EntryStatus::Failed;
        let failed = LibraryIndex::new("opts".into(), vec![entry]);
        assert!(failed
            .unchanged("opts", &a, "a.png", "h", dir.path())
            .is_none());
        // The index reads back as written.
        assert_eq!(LibraryIndex::parse(&index.to_json()), Some(index));
    }
}
