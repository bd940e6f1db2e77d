//! Mutation fuzzing of everything that parses input, run by `cargo test` on stable Rust.
//!
//! Each target starts from a seed corpus (the fixture rigs, the sample, the hand-written spec
//! files, the sample's pose files and manifest, golden PNGs) and runs seeded mutations of it:
//! byte flips, truncations, splices of two inputs, and JSON-aware edits (numbers swapped for
//! huge, negative, fractional or tiny values, members dropped, types changed, arrays
//! duplicated). Every case runs under `catch_unwind` and a counting allocator: a panic, or a
//! single allocation larger than the input could pay for (64 × its size + 64 MiB), fails the
//! target, prints the case's seed and writes the input to `target/fuzz-failures/` so it can be
//! kept under `tests/fuzz_regressions/`.
//!
//! `cargo test` runs a few thousand cases in all. `RIGPOSE_FUZZ_CASES=N` runs N per target
//! and `RIGPOSE_FUZZ_SEED=S` changes the seed (CI runs more in release: see `.ci/fuzz`).
//! Mutations are deterministic per (target, seed, case).

mod common;
#[path = "../fuzz/exercise.rs"]
mod exercise;

use exercise::load_and_use;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use serde_json::Value;

// ---------------------------------------------------------------------------------------------
// Allocation accounting, per thread so that targets running in parallel do not mix.

struct Counting;

thread_local! {
    /// Largest single request since the last reset.
    static LARGEST: Cell<usize> = const { Cell::new(0) };
    /// Requests above this abort the run after naming the case (see `alloc`).
    static HARD_CAP: Cell<usize> = const { Cell::new(usize::MAX) };
    static CASE: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

/// Records a request. One that the machine could not satisfy would abort the process before an
/// assertion could see it, so its case is named on stderr first (formatted on the stack: no
/// allocation inside the allocator).
fn note(size: usize) {
    let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    let cap = HARD_CAP.try_with(Cell::get).unwrap_or(usize::MAX);
    if size > cap {
        let case = CASE.try_with(Cell::get).unwrap_or(0);
        let mut buf = [0u8; 160];
        let mut w = std::io::Cursor::new(&mut buf[..]);
        let _ = writeln!(
            w,
            "fuzz: case {case:#x} asked for {size} bytes in one allocation"
        );
        let n = w.position() as usize;
        let _ = std::io::stderr().write_all(&buf[..n]);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

// ---------------------------------------------------------------------------------------------
// A small seeded generator (SplitMix64): deterministic, no dependency.

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
    fn chance(&mut self, one_in: u64) -> bool {
        self.next().is_multiple_of(one_in)
    }
}

// ---------------------------------------------------------------------------------------------
// Mutations.

/// Numbers that break assumptions: huge counts and offsets, negatives, fractions, tiny values.
const NASTY: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "3",
    "4",
    "255",
    "256",
    "65535",
    "65536",
    "4294967295",
    "4294967296",
    "2147483648",
    "1073741824",
    "9007199254740993",
    "1e300",
    "-1e300",
    "3.5e38",
    "1e-45",
    "0.5",
    "1.0",
    "-0.0",
    "17.25",
    "1e39",
    "18446744073709551615",
];

fn nasty_number(rng: &mut Rng) -> Value {
    serde_json::from_str(NASTY[rng.below(NASTY.len())]).unwrap_or(Value::Null)
}

/// Visits a random node of `v` (depth-first choice) and mutates it.
fn mutate_value(v: &mut Value, rng: &mut Rng, depth: usize) {
    let descend = depth < 16 && !rng.chance(12);
    match v {
        Value::Object(map) if descend && !map.is_empty() => {
            let k = map
                .keys()
                .nth(rng.below(map.len()))
                .cloned()
                .unwrap_or_default();
            if rng.chance(6) {
                map.remove(&k);
            } else if let Some(child) = map.get_mut(&k) {
                mutate_value(child, rng, depth + 1);
            }
        }
        Value::Array(items) if descend && !items.is_empty() => {
            let i = rng.below(items.len());
            match rng.below(8) {
                0 => {
                    items.remove(i);
                }
                1 => {
                    // Duplicate the array's elements (bounded).
                    let copy: Vec<Value> = items.iter().take(64).cloned().collect();
                    items.extend(copy);
                }
                _ => mutate_value(&mut items[i], rng, depth + 1),
            }
        }
        _ => {
            *v = match rng.below(10) {
                0..=4 => nasty_number(rng),
                5 => Value::String("%aé/../x".into()),
                6 => Value::Bool(true),
                7 => Value::Array(vec![nasty_number(rng)]),
                8 => Value::Object(Default::default()),
                _ => Value::Null,
            };
        }
    }
}

fn mutate_bytes(input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = input.to_vec();
    match rng.below(4) {
        0 => {
            for _ in 0..1 + rng.below(8) {
                if !out.is_empty() {
                    let i = rng.below(out.len());
                    out[i] ^= 1 << rng.below(8);
                }
            }
        }
        1 => out.truncate(rng.below(out.len() + 1)),
        2 => {
            // Splice: a prefix of one input and a suffix of another.
            let a = rng.below(out.len() + 1);
            let b = rng.below(other.len() + 1);
            out.truncate(a);
            out.extend_from_slice(&other[b..]);
        }
        _ => {
            // Overwrite 4 bytes with a little-endian nasty integer (counts, lengths, offsets).
            if out.len() >= 4 {
                let i = rng.below(out.len() - 3);
                let v = [0u32, 1, 0x7FFF_FFFF, 0xFFFF_FFFF, 0x4000_0000, 12, 8][rng.below(7)];
                out[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
    }
    out
}

/// Splits a GLB into its JSON and BIN parts, when it is one.
fn glb_parts(bytes: &[u8]) -> Option<(Value, Option<Vec<u8>>)> {
    let c = rigpose::Container::parse(Path::new("seed.glb"), bytes.to_vec()).ok()?;
    let json = serde_json::from_slice(c.json_bytes()).ok()?;
    Some((json, c.bin_bytes().map(<[u8]>::to_vec)))
}

/// A mutated glTF: JSON-aware for most cases (re-packed as GLB for GLB seeds), bytes otherwise.
fn mutate_gltf(seed: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    if rng.below(3) == 0 {
        return mutate_bytes(seed, other, rng);
    }
    let (mut json, bin) = match glb_parts(seed) {
        Some((json, bin)) => (json, Some(bin)),
        None => match serde_json::from_slice::<Value>(seed) {
            Ok(json) => (json, None),
            Err(_) => return mutate_bytes(seed, other, rng),
        },
    };
    for _ in 0..1 + usize::from(rng.chance(3)) {
        mutate_value(&mut json, rng, 0);
    }
    let text = serde_json::to_vec(&json).unwrap_or_default();
    match bin {
        Some(bin) => rigpose::write_glb(&text, bin.as_deref()),
        None => text,
    }
}

fn mutate_text(seed: &[u8], other: &[u8], rng: &mut Rng, json: bool) -> Vec<u8> {
    if json && rng.below(3) != 0 {
        if let Ok(mut v) = serde_json::from_slice::<Value>(seed) {
            for _ in 0..1 + rng.below(3) {
                mutate_value(&mut v, rng, 0);
            }
            return serde_json::to_vec(&v).unwrap_or_default();
        }
    }
    if !json && rng.below(2) == 0 {
        // TOML: replace a number or a quoted value on a random line.
        let text = String::from_utf8_lossy(seed).into_owned();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        if !lines.is_empty() {
            let i = rng.below(lines.len());
            if let Some((k, _)) = lines[i].split_once('=') {
                let values = [
                    "nan",
                    "inf",
                    "-1",
                    "0",
                    "1e9",
                    "[1, 2, 3]",
                    "\"/abs/x\"",
                    "\"\"",
                    "[]",
                    "{}",
                    "true",
                ];
                lines[i] = format!("{k}= {}", values[rng.below(values.len())]);
            } else if rng.chance(2) {
                lines.remove(i);
            } else {
                let dup = lines[i].clone();
                lines.insert(i, dup);
            }
        }
        return lines.join("\n").into_bytes();
    }
    mutate_bytes(seed, other, rng)
}

// ---------------------------------------------------------------------------------------------
// The harness.

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(dir: &Path, extensions: &[&str]) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.contains(&e))
    });
    files.sort();
    files
}

fn cases(default: usize) -> usize {
    std::env::var("RIGPOSE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn base_seed() -> u64 {
    std::env::var("RIGPOSE_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5EED)
}

/// Runs `count` mutated cases of `target`; panics (after all cases) if any case panicked or
/// allocated more than its input pays for.
fn fuzz(
    target: &str,
    seeds: &[Vec<u8>],
    count: usize,
    mutate: impl Fn(&[u8], &[u8], &mut Rng) -> Vec<u8>,
    run: impl Fn(&[u8]) -> bool,
) {
    assert!(!seeds.is_empty(), "{target}: no seeds");
    let name_seed = target
        .bytes()
        .fold(base_seed(), |h, b| h.wrapping_mul(31) ^ b as u64);
    let mut failures = Vec::new();
    let mut largest_ratio = 0.0f64;
    let mut accepted = 0usize;
    let out_dir = root().join("target/fuzz-failures");
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for case in 0..count as u64 {
        let case_seed = name_seed ^ case.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut rng = Rng::new(case_seed);
        let seed = &seeds[rng.below(seeds.len())];
        let other = &seeds[rng.below(seeds.len())];
        let mut input = mutate(seed, other, &mut rng);
        if rng.chance(4) {
            input = mutate(&input, other, &mut rng);
        }
        let budget = 64 * input.len() + (64 << 20);
        CASE.with(|c| c.set(case_seed));
        HARD_CAP.with(|c| c.set(budget.max(1 << 30)));
        LARGEST.with(|l| l.set(0));
        let outcome = catch_unwind(AssertUnwindSafe(|| run(&input)));
        let largest = LARGEST.with(Cell::get);
        HARD_CAP.with(|c| c.set(usize::MAX));
        largest_ratio = largest_ratio.max(largest as f64 / input.len().max(1) as f64);
        accepted += usize::from(matches!(outcome, Ok(true)));
        let problem = match outcome {
            Err(_) => Some("panicked".to_string()),
            Ok(_) if largest > budget => Some(format!(
                "allocated {largest} bytes at once for a {}-byte input",
                input.len()
            )),
            Ok(_) => None,
        };
        if let Some(problem) = problem {
            let _ = std::fs::create_dir_all(&out_dir);
            let file = out_dir.join(format!("{target}-{case_seed:016x}.bin"));
            let _ = std::fs::write(&file, &input);
            failures.push(format!(
                "case {case_seed:#018x}: {problem} (input in {})",
                file.display()
            ));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "fuzz {target}: {count} cases ({accepted} accepted by the parser), {} failures, largest single allocation {largest_ratio:.1}× its input",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "fuzz {target}:\n{}",
        failures.join("\n")
    );
}

fn read_all(paths: &[PathBuf]) -> Vec<Vec<u8>> {
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

fn gltf_seeds() -> Vec<Vec<u8>> {
    let mut paths = common::fixture_model_files();
    paths.push(root().join("samples/humanoid.glb"));
    paths.extend(files_in(
        &root().join("tests/fixtures/spec"),
        &["gltf", "glb"],
    ));
    read_all(&paths)
}

#[test]
fn fuzz_gltf_load() {
    fuzz(
        "gltf",
        &gltf_seeds(),
        cases(1200),
        mutate_gltf,
        load_and_use,
    );
}

#[test]
fn fuzz_pose_file() {
    let seeds = read_all(&files_in(&root().join("samples/poses"), &["json"]));
    let file = rigpose::load(&root().join("samples/humanoid.glb")).unwrap();
    let rig = &file.rig;
    let written = std::cell::Cell::new(0usize);
    fuzz(
        "pose",
        &seeds,
        cases(800),
        |s, o, r| mutate_text(s, o, r, true),
        |bytes| {
            let text = String::from_utf8_lossy(bytes);
            let Ok(spec) = rigpose::parse_pose("case.json", &text) else {
                return false;
            };
            let Ok((pose, _)) = rigpose::PoseEdits::from(spec).apply_with_ik(rig) else {
                return false;
            };
            // What the pose writes must be valid; every moved rotation unit.
            let doc = exercise::check_written(rigpose::posed_bytes(
                &file,
                &pose,
                rigpose::ContainerKind::Glb,
                written.get().is_multiple_of(16),
            ));
            written.set(written.get() + 1);
            if let Some(doc) = doc {
                for i in pose.moved_nodes(&rig.skeleton) {
                    let node = &doc["nodes"][rig.skeleton.source_index(i)];
                    if let Some(r) = node["rotation"].as_array() {
                        let n: f64 = r.iter().map(|v| v.as_f64().unwrap().powi(2)).sum();
                        assert!((n.sqrt() - 1.0).abs() < 1e-5, "moved rotation {r:?}");
                    }
                }
            }
            true
        },
    );
}

#[test]
fn fuzz_manifest() {
    let seeds = read_all(&[root().join("samples/check.toml")]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("check.toml");
    fuzz(
        "manifest",
        &seeds,
        cases(400),
        |s, o, r| mutate_text(s, o, r, false),
        |bytes| {
            std::fs::write(&path, bytes).unwrap();
            rigpose::load_manifest(&path).is_ok()
        },
    );
}

#[test]
fn fuzz_joint_snapshot() {
    // A joint golden is input too: read it, and compare the real snapshot against it.
    let golden = root().join("samples/golden/humanoid-walk.joints.json");
    let seeds = read_all(std::slice::from_ref(&golden));
    let actual = rigpose::read_snapshot(&golden).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.joints.json");
    fuzz(
        "joint snapshot",
        &seeds,
        cases(300),
        |s, o, r| mutate_text(s, o, r, true),
        |bytes| {
            std::fs::write(&path, bytes).unwrap();
            let Ok(expected) = rigpose::read_snapshot(&path) else {
                return false;
            };
            actual
                .compare(&expected, rigpose::SnapshotTolerance::default())
                .passed
        },
    );
}

#[test]
fn fuzz_png_decode() {
    let mut paths = files_in(&root().join("tests/golden/render"), &["png"]);
    paths.truncate(4);
    // A golden that records its camera in a tEXt chunk, which `check` reads too.
    paths.push(root().join("samples/golden/humanoid-rest.png"));
    let seeds = read_all(&paths);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.png");
    fuzz("png", &seeds, cases(150), mutate_bytes, |bytes| {
        std::fs::write(&path, bytes).unwrap();
        let text = rigpose::Rgba::read_text(&path, rigpose::FixedCamera::PNG_KEYWORD).unwrap();
        let camera = text.map(|t| rigpose::FixedCamera::parse(&t));
        rigpose::Rgba::read(&path).is_ok() && camera.is_none_or(|c| c.is_ok())
    });
}

#[test]
fn fuzz_camera_text() {
    // The text `render --camera` takes and goldens record (a mutated chunk fails its CRC, so
    // the text is fuzzed on its own).
    let golden = root().join("samples/golden/humanoid-rest.png");
    let recorded = rigpose::Rgba::read_text(&golden, rigpose::FixedCamera::PNG_KEYWORD)
        .unwrap()
        .expect("the sample goldens record their cameras");
    let seeds = vec![
        recorded.into_bytes(),
        b"eye=0,1,4;target=0,0.9,0;ortho=2.5;near=0;far=1e30".to_vec(),
    ];
    fuzz(
        "camera text",
        &seeds,
        cases(400),
        |s, o, r| mutate_text(s, o, r, false),
        |bytes| {
            let Ok(camera) = rigpose::FixedCamera::parse(&String::from_utf8_lossy(bytes)) else {
                return false;
            };
            // What parses is a usable camera, and reads back as itself.
            let again = rigpose::FixedCamera::parse(&camera.to_text());
            assert_eq!(again, Ok(camera));
            camera.project(camera.target, 16, 16).is_some()
        },
    );
}

/// Every input kept under tests/fuzz_regressions/ loads, or fails with a clean error, without
/// a panic; the loader's also as the expectations file says (`name: ok` or `name: error TEXT`).
#[test]
fn fuzz_regressions_fail_cleanly() {
    let dir = root().join("tests/fuzz_regressions");
    let expected = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    let mut checked = 0;
    for line in expected
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
    {
        let (name, expect) = line.split_once(": ").expect("name: expectation");
        let bytes = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let result = catch_unwind(AssertUnwindSafe(|| {
            load_and_use(&bytes);
            rigpose::load_bytes(Path::new("/nonexistent-fuzz-dir/case.glb"), bytes.clone())
                .map(|_| ())
                .map_err(|e| e.to_string())
        }));
        let result = result.unwrap_or_else(|_| panic!("{name}: panicked"));
        match (expect.strip_prefix("error "), result) {
            (None, Ok(())) if expect == "ok" => {}
            (Some(text), Err(e)) if e.contains(text) => {}
            (_, other) => panic!("{name}: expected {expect}, got {other:?}"),
        }
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} regression files checked");
}

/// Replays the files named by `RIGPOSE_FUZZ_REPLAY` (colon-separated) through the glTF target
/// without catching panics, to see where a failure found above comes from.
#[test]
fn replay_gltf_cases() {
    let Ok(list) = std::env::var("RIGPOSE_FUZZ_REPLAY") else {
        return;
    };
    for path in list.split(':') {
        let bytes = std::fs::read(path).unwrap();
        load_and_use(&bytes);
    }
}
