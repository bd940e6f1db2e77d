//! Decoder benchmarks (issue #9): meshopt vertex and index decoding (throughput, the
//! meshoptimizer project quotes several GB/s for vertex data), Draco decoding of a skinned
//! character of 88k triangles (target: well under 50 ms), KTX2 transcoding of a 1024² texture.
//!
//! Run with `cargo bench --bench codec`. The inputs are committed fixtures
//! (tests/fixtures/variants/bench, see the README there) or made from them here.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rigpose::codec::{draco, ktx2, meshopt};
use serde_json::Value;

fn bench_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/variants/bench")
}

/// JSON and binary chunk of a GLB.
fn glb(name: &str) -> (Value, Vec<u8>) {
    let data = std::fs::read(bench_dir().join(name)).expect("bench fixture");
    let word = |at: usize| u32::from_le_bytes(data[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json: Value = serde_json::from_slice(&data[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    (json, data[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec())
}

fn view<'a>(json: &Value, bin: &'a [u8], index: &Value) -> &'a [u8] {
    let v = &json["bufferViews"][index.as_u64().unwrap() as usize];
    let offset = v["byteOffset"].as_u64().unwrap_or(0) as usize;
    &bin[offset..offset + v["byteLength"].as_u64().unwrap() as usize]
}

/// An attribute request with its name owned: (semantic, unique id, component type, components).
type Request = (String, u32, draco::ComponentType, usize);

/// The Draco character's primitive: bytes and attribute requests.
fn draco_input() -> (Vec<u8>, Vec<Request>) {
    let (json, bin) = glb("humanoid_basic.split6.gt-draco.glb");
    let prim = &json["meshes"][0]["primitives"][0];
    let ext = &prim["extensions"]["KHR_draco_mesh_compression"];
    let requests = ext["attributes"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(semantic, id)| {
            let accessor =
                &json["accessors"][prim["attributes"][semantic].as_u64().unwrap() as usize];
            let components = match accessor["type"].as_str().unwrap() {
                "VEC2" => 2,
                "VEC3" => 3,
                _ => 4,
            };
            let ct =
                draco::ComponentType::from_gltf(accessor["componentType"].as_u64().unwrap() as u32)
                    .unwrap();
            (
                semantic.clone(),
                id.as_u64().unwrap() as u32,
                ct,
                components,
            )
        })
        .collect();
    (view(&json, &bin, &ext["bufferView"]).to_vec(), requests)
}

fn decode_draco(
    data: &[u8],
    requests: &[(String, u32, draco::ComponentType, usize)],
) -> draco::DracoPrimitive {
    let requests: Vec<draco::AttributeRequest<'_>> = requests
        .iter()
        .map(
            |(semantic, unique_id, component_type, components)| draco::AttributeRequest {
                semantic,
                unique_id: *unique_id,
                component_type: *component_type,
                components: *components,
            },
        )
        .collect();
    draco::decode(data, &requests, 1 << 30).unwrap()
}

/// 16-byte vertices laid out as gltfpack stores them (14-bit positions, 8-bit normals, 12-bit
/// UVs, all integers), taken from the Draco character.
fn quantized_vertices(prim: &draco::DracoPrimitive) -> Vec<[u16; 8]> {
    let get = |name: &str| match &prim
        .attributes
        .iter()
        .find(|a| a.semantic == name)
        .unwrap()
        .data
    {
        draco::AttributeData::F32(v) => v.clone(),
        _ => unreachable!(),
    };
    let (p, n, t) = (get("POSITION"), get("NORMAL"), get("TEXCOORD_0"));
    let (lo, hi) = p
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let q = |x: f32, lo: f32, hi: f32, bits: u32| {
        (((x - lo) / (hi - lo)) * ((1 << bits) - 1) as f32).round() as u16
    };
    (0..prim.vertex_count)
        .map(|i| {
            let s = |x: f32| (x * 127.0).round() as i8 as u8;
            [
                q(p[3 * i], lo, hi, 14),
                q(p[3 * i + 1], lo, hi, 14),
                q(p[3 * i + 2], lo, hi, 14),
                0,
                u16::from_le_bytes([s(n[3 * i]), s(n[3 * i + 1])]),
                u16::from_le_bytes([s(n[3 * i + 2]), 0]),
                q(t[2 * i], 0.0, 1.0, 12),
                q(t[2 * i + 1], 0.0, 1.0, 12),
            ]
        })
        .collect()
}

fn bench_meshopt(c: &mut Criterion) {
    let (data, requests) = draco_input();
    let prim = decode_draco(&data, &requests);
    let vertices = quantized_vertices(&prim);
    let mut group = c.benchmark_group("meshopt");
    group.throughput(Throughput::Bytes((vertices.len() * 16) as u64));
    for version in [0, 1] {
        let encoded = ::meshopt::encode_vertex_buffer_level(&vertices, 2, Some(version)).unwrap();
        let view = meshopt::MeshoptView {
            buffer: &encoded,
            byte_offset: 0,
            byte_length: encoded.len(),
            byte_stride: 16,
            count: vertices.len(),
            mode: meshopt::Mode::Attributes,
            filter: meshopt::Filter::None,
            view_byte_length: vertices.len() * 16,
        };
        let name = format!(
            "vertices {}×16 B v{version} ({} B compressed)",
            vertices.len(),
            encoded.len()
        );
        group.bench_function(name, |b| {
            b.iter(|| meshopt::decode(black_box(&view), 1 << 30).unwrap())
        });
    }
    let encoded = ::meshopt::encode_index_buffer(&prim.indices, prim.vertex_count).unwrap();
    let view = meshopt::MeshoptView {
        buffer: &encoded,
        byte_offset: 0,
        byte_length: encoded.len(),
        byte_stride: 4,
        count: prim.indices.len(),
        mode: meshopt::Mode::Triangles,
        filter: meshopt::Filter::None,
        view_byte_length: prim.indices.len() * 4,
    };
    group.throughput(Throughput::Bytes((prim.indices.len() * 4) as u64));
    group.bench_function(
        format!("triangles {} indices × 4 B", prim.indices.len()),
        |b| b.iter(|| meshopt::decode(black_box(&view), 1 << 30).unwrap()),
    );
    group.finish();
}

fn bench_draco(c: &mut Criterion) {
    let (data, requests) = draco_input();
    let prim = decode_draco(&data, &requests);
    let name = format!(
        "character {} triangles, {} points, {} attributes ({} KB)",
        prim.indices.len() / 3,
        prim.vertex_count,
        requests.len(),
        data.len() / 1024
    );
    c.bench_function(&format!("draco/{name}"), |b| {
        b.iter(|| decode_draco(black_box(&data), &requests))
    });
}

fn bench_ktx2(c: &mut Criterion) {
    let mut group = c.benchmark_group("ktx2");
    for name in [
        "checker_quad_1k.ktx2-etc1s.glb",
        "checker_quad_1k.ktx2-uastc.glb",
    ] {
        let (json, bin) = glb(name);
        let data = view(&json, &bin, &json["images"][0]["bufferView"]).to_vec();
        let image = ktx2::decode(&data, 1 << 24).unwrap();
        group.throughput(Throughput::Elements(u64::from(image.width * image.height)));
        let label = format!(
            "{}×{} {}",
            image.width,
            image.height,
            name.split('.').nth(1).unwrap()
        );
        group.bench_function(label, |b| {
            b.iter(|| ktx2::decode(black_box(&data), 1 << 24).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_meshopt, bench_draco, bench_ktx2);
criterion_main!(benches);
