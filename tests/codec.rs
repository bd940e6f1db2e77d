//! The decoders of `rigpose::codec` against the reference decoders, on the committed variants in
//! tests/fixtures/variants (made by tools/node/make-variants.mjs, see the README there):
//! meshopt and Draco output must equal, byte for byte, what `gltf-transform copy` (or
//! meshoptimizer's JS decoder) wrote back; KTX2 and WebP pixels must equal Binomial's transcoder
//! and libwebp. Hostile input: thousands of seeded truncations and bit flips must give errors or
//! data, never a panic.

use rigpose::codec::{self, draco, ktx2, meshopt, webp, CodecError, ImageFormat};

#[path = "codec/draco_tests.rs"]
mod draco_tests;
#[path = "codec/meshopt_tests.rs"]
mod meshopt_tests;
#[path = "codec/texture_tests.rs"]
mod texture_tests;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn variants() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/variants")
}

/// A GLB split into its JSON and binary chunk.
struct Glb {
    json: Value,
    bin: Vec<u8>,
}

impl Glb {
    fn read(name: &str) -> Glb {
        let path = variants().join(name);
        let data = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(&data[..4], b"glTF", "{name} is not a GLB");
        let word = |at: usize| u32::from_le_bytes(data[at..at + 4].try_into().unwrap()) as usize;
        let json_len = word(12);
        let json = serde_json::from_slice(&data[20..20 + json_len]).unwrap();
        let bin_at = 20 + json_len;
        let bin = if bin_at + 8 <= data.len() {
            data[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec()
        } else {
            Vec::new()
        };
        Glb { json, bin }
    }

    fn get(&self, kind: &str, index: &Value) -> &Value {
        &self.json[kind][index.as_u64().unwrap() as usize]
    }

    /// The bytes of a bufferView in buffer 0 (the GLB chunk).
    fn view(&self, index: &Value) -> &[u8] {
        let view = self.get("bufferViews", index);
        assert_eq!(
            view["buffer"].as_u64(),
            Some(0),
            "bufferView {index} is not in the GLB chunk"
        );
        let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        &self.bin[offset..offset + view["byteLength"].as_u64().unwrap() as usize]
    }

    /// An accessor's elements, tightly packed, read out of `view_bytes` laid out as its
    /// bufferView says.
    fn accessor_elements(&self, index: usize, view_bytes: &[u8]) -> Vec<u8> {
        let accessor = &self.json["accessors"][index];
        let element = element_size(accessor);
        let view = self.get("bufferViews", &accessor["bufferView"]);
        let stride = view["byteStride"].as_u64().map_or(element, |s| s as usize);
        let offset = accessor["byteOffset"].as_u64().unwrap_or(0) as usize;
        let count = accessor["count"].as_u64().unwrap() as usize;
        (0..count)
            .flat_map(|i| {
                view_bytes[offset + i * stride..offset + i * stride + element]
                    .iter()
                    .copied()
            })
            .collect()
    }

    fn accessor(&self, index: usize) -> Vec<u8> {
        let view = self.view(&self.json["accessors"][index]["bufferView"]);
        self.accessor_elements(index, view)
    }

    /// The bytes of image `index` (stored in a bufferView).
    fn image(&self, index: usize) -> &[u8] {
        self.view(&self.json["images"][index]["bufferView"])
    }
}

fn components(accessor: &Value) -> usize {
    match accessor["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        other => panic!("accessor type {other}"),
    }
}

fn element_size(accessor: &Value) -> usize {
    let code = accessor["componentType"].as_u64().unwrap() as u32;
    let size = draco::ComponentType::from_gltf(code).unwrap().size();
    // Matrices of 1- and 2-byte components have column padding; no variant has them.
    components(accessor) * size
}

/// A tiny deterministic generator for the mutation tests.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// `cases` seeded mutations of `data` (truncation, bit flips, random bytes, splices): each
/// is run through `decode` under `catch_unwind`; a panic fails the test with the seed.
fn mutations<T>(
    data: &[u8],
    cases: usize,
    seed: u64,
    decode: impl Fn(&[u8]) -> Result<T, CodecError>,
) -> (usize, usize) {
    let mut rng = XorShift(seed | 1);
    let (mut ok, mut err) = (0, 0);
    for case in 0..cases {
        let mut m = data.to_vec();
        match case % 4 {
            0 => m.truncate(rng.below(data.len())),
            1 => {
                for _ in 0..1 + rng.below(8) {
                    let at = rng.below(m.len());
                    m[at] ^= 1 << rng.below(8);
                }
            }
            2 => {
                for _ in 0..1 + rng.below(4) {
                    let at = rng.below(m.len());
                    m[at] = rng.next() as u8;
                }
            }
            _ => {
                let at = rng.below(m.len());
                let len = rng.below(16);
                if rng.below(2) == 0 {
                    m.drain(at..(at + len).min(m.len()));
                } else {
                    let junk: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
                    m.splice(at..at, junk);
                }
            }
        }
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| decode(&m))) {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(_)) => err += 1,
            Err(_) => panic!("decoder panicked on mutation {case} (seed {seed})"),
        }
    }
    (ok, err)
}
