//! Helpers shared by the integration tests: the real rigs copied into `tests/fixtures/models`, and
//! a tiny builder of hand-written glTF files for the specification's edge cases.
#![allow(dead_code)]

use std::path::PathBuf;

pub mod approx;
pub mod corpus;
pub mod glb;
#[allow(unused_imports)]
pub use approx::assert_approx_eq;

use base64::Engine as _;
use serde_json::{json, Value};

/// The skeleton index of the node named `name` (panics, naming it, when there is none).
pub fn node(rig: &rigpose::Rig, name: &str) -> usize {
    (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

/// The world transforms of `pose` of `rig`.
pub fn world(rig: &rigpose::Rig, pose: &rigpose::Pose) -> rigpose::WorldTransforms {
    let mut w = rigpose::WorldTransforms::new(&rig.skeleton);
    rigpose::forward_kinematics(&rig.skeleton, pose, &mut w);
    w
}

/// The folder of real rigs (Blender and assimp exports) committed with their attribution in
/// `tests/fixtures/models/SOURCES.md`.
pub fn fixture_models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models")
}

/// The Rigify fixture (`humanoid_basic.glb`) with its left forearm renamed `Bone.007`, written
/// as `guess.glb` in `dir`: detection only guesses the left lower arm (a gap of the humanoid map)
/// and a map file `leftLowerArm = "Bone.007"` settles it.
pub fn guessed_forearm_rig(dir: &std::path::Path) -> PathBuf {
    let mut glb = glb::Glb::read(&fixture_models().join("humanoid_basic.glb"));
    let forearm = glb.node("forearm.L");
    glb.json["nodes"][forearm]["name"] = json!("Bone.007");
    let path = dir.join("guess.glb");
    glb.write(&path);
    path
}

/// Every glTF/GLB file of the fixture rigs, sorted.
pub fn fixture_model_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixture_models())
        .expect("tests/fixtures/models is part of the repository")
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("glb" | "gltf")))
        .collect();
    files.sort();
    assert_eq!(
        files.len(),
        6,
        "expected the six fixture rigs, found {files:?}"
    );
    files
}

/// A glTF document under construction with one embedded (data-URI) buffer.
#[derive(Default)]
pub struct Builder {
    pub bin: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
}

/// glTF component types.
pub const F32: u32 = 5126;
pub const U8: u32 = 5121;
pub const U16: u32 = 5123;
pub const U32: u32 = 5125;

impl Builder {
    fn push_bytes(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}));
        self.views.len() - 1
    }

    /// Adds an accessor of floats.
    pub fn floats(&mut self, kind: &str, values: &[f32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let n = components(kind);
        let view = self.push_bytes(&bytes);
        let mut acc = json!({"bufferView": view, "componentType": F32, "count": values.len() / n, "type": kind});
        if kind == "VEC3" {
            let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
            for c in values.chunks(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// Adds an accessor of unsigned integers of `component` type (optionally normalized).
    pub fn ints(&mut self, kind: &str, component: u32, values: &[u32], normalized: bool) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|&v| match component {
                U8 => vec![v as u8],
                U16 => (v as u16).to_le_bytes().to_vec(),
                _ => v.to_le_bytes().to_vec(),
            })
            .collect();
        let view = self.push_bytes(&bytes);
        let mut acc = json!({"bufferView": view, "componentType": component, "count": values.len() / components(kind), "type": kind});
        if normalized {
            acc["normalized"] = json!(true);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    /// The finished document with `extra` members (nodes, meshes, skins, ...) merged in.
    pub fn document(&self, extra: Value) -> Value {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "buffers": [{"byteLength": self.bin.len(), "uri": uri}],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        for (k, v) in extra.as_object().unwrap() {
            doc[k] = v.clone();
        }
        doc
    }
}

fn components(kind: &str) -> usize {
    match kind {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => panic!("bad type {kind}"),
    }
}

/// Writes `doc` as a .gltf into a fresh temporary folder and returns (folder, path).
pub fn write_gltf(doc: &Value) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(doc).unwrap()).unwrap();
    (dir, path)
}

/// A square facing +Z with UVs and a base colour texture whose image is `image` (a member
/// object such as `{"uri": "default.bmp"}`).
pub fn textured_square(image: Value) -> Value {
    let mut b = Builder::default();
    let pos = b.floats(
        "VEC3",
        &[
            -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
        ],
    );
    let uv = b.floats("VEC2", &[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let indices = b.ints("SCALAR", U16, &[0, 1, 2, 0, 2, 3], false);
    b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "indices": indices, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.2, 0.2, 1.0], "baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}],
        "images": [image],
    }))
}

/// `a` zipped with `b` after asserting that they have the same length: a plain zip stops at
/// the shorter and would compare nothing of the rest.
#[track_caller]
pub fn zip_exact<A, B>(a: A, b: B, what: &str) -> std::iter::Zip<A::IntoIter, B::IntoIter>
where
    A: IntoIterator,
    B: IntoIterator,
    A::IntoIter: ExactSizeIterator,
    B::IntoIter: ExactSizeIterator,
{
    let (a, b) = (a.into_iter(), b.into_iter());
    assert_eq!(a.len(), b.len(), "{what}: the lists differ in length");
    a.zip(b)
}

/// Runs `cmd` to completion like `Command::output`, but fails the test (killing the child) when
/// it takes longer than `seconds`: a command that hangs on hostile input is a bug to report, not
/// a test run that never ends.
#[track_caller]
pub fn output_within(cmd: &mut std::process::Command, seconds: u64) -> std::process::Output {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the command starts");
    let pipe = |p: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut p) = p {
                let _ = p.read_to_end(&mut buf);
            }
            buf
        })
    };
    let out = pipe(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let err = pipe(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("the command can be waited for") {
            break status;
        }
        if start.elapsed().as_secs() >= seconds {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} did not finish within {seconds} s (a hang)");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
    }
}

/// A finished run of the rigpose binary.
pub struct Run {
    /// Exit code (-1 when killed by a signal).
    pub code: i32,
    /// Standard output, lossily decoded.
    pub stdout: String,
    /// Standard error, lossily decoded.
    pub stderr: String,
}

/// Runs the rigpose binary with `args` (failing the test if it hangs for 120 s).
pub fn run_rigpose(args: &[&str]) -> Run {
    let (code, stdout, stderr) = rigpose(args);
    Run {
        code,
        stdout,
        stderr,
    }
}

/// Runs the rigpose binary with `args`: its exit code, stdout and stderr.
pub fn rigpose(args: &[&str]) -> (i32, String, String) {
    let out = output_within(
        std::process::Command::new(env!("CARGO_BIN_EXE_rigpose")).args(args),
        120,
    );
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that `work` takes time linear in the size of its input: ten times the input (from
/// `input(10 * small)`) in at most 20 times the time of `input(small)`: a quadratic step takes
/// 100 times, while n·log n work with the allocator and caches was measured at up to 15.3 times
/// in a debug build on a loaded 2-core machine. The inputs are built
/// outside the timing. Each size is timed as the shortest of three runs, on one thread (with
/// any rayon work it spawns) whose CPU time is what is measured where the system reports it, so
/// a busy machine delaying a run fails nothing.
#[track_caller]
pub fn assert_linear<T: Sync>(
    what: &str,
    small: usize,
    input: impl Fn(usize) -> T,
    work: impl Fn(&T) + Sync,
) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let best = |n: usize| {
        let x = input(n);
        pool.install(|| (0..3).map(|_| cpu_timed(|| work(&x))).min().unwrap())
    };
    let (a, b) = (best(small), best(10 * small));
    let ratio = b.as_secs_f64() / a.as_secs_f64().max(1e-9);
    assert!(
        ratio <= 20.0,
        "{what}: {small} in {a:?}, {} in {b:?}: {ratio:.1} times the time for 10 times the input",
        10 * small
    );
}

/// The CPU time the calling thread spends in `f` (Linux), or the wall time elsewhere.
fn cpu_timed(f: impl FnOnce()) -> std::time::Duration {
    let (cpu, wall) = (thread_cpu_time(), std::time::Instant::now());
    f();
    match (cpu, thread_cpu_time()) {
        (Some(a), Some(b)) => b.saturating_sub(a),
        _ => wall.elapsed(),
    }
}

#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn thread_cpu_time() -> Option<std::time::Duration> {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec for the duration of the call.
    let ok = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    (ok && t.sec >= 0).then(|| std::time::Duration::new(t.sec as u64, t.nsec as u32))
}

#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn thread_cpu_time() -> Option<std::time::Duration> {
    None
}

/// The direction of child `i` of `n` spread on a circle in the xy plane.
fn spoke(i: usize, n: usize) -> (f64, f64) {
    let a = std::f64::consts::TAU * i as f64 / n as f64;
    (a.cos(), a.sin())
}

/// A BVH take whose root (1 above the ground, rotation channels only) has `n` leaf children
/// spread on a circle of radius 1 around it, with one frame of zeros (`tools/perf/make-wide.py`
/// writes such takes, with End Sites, for timing the binary).
pub fn wide_bvh(n: usize) -> String {
    let mut text = String::from(
        "HIERARCHY\nROOT root\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n",
    );
    for i in 0..n {
        let (x, y) = spoke(i, n);
        text.push_str(&format!(
            "JOINT j{i}\n{{\nOFFSET {x:.6} {y:.6} 0\nCHANNELS 0\n}}\n"
        ));
    }
    text.push_str("}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0\n");
    text
}

/// The skeleton of [`wide_bvh`] as a glTF: one skin over the root and its `n` children, no mesh.
pub fn wide_gltf(n: usize) -> Value {
    let mut nodes = vec![json!({
        "name": "root",
        "translation": [0.0, 1.0, 0.0],
        "children": (1..=n).collect::<Vec<_>>(),
    })];
    nodes.extend((0..n).map(|i| {
        let (x, y) = spoke(i, n);
        json!({"name": format!("j{i}"), "translation": [x, y, 0.0]})
    }));
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "skins": [{"joints": (0..=n).collect::<Vec<_>>()}],
    })
}
