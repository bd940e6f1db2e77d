//! meshopt: committed gltfpack/glTF-Transform variants and meshoptimizer's JS test vectors.

use super::*;

const MESHOPT_VARIANTS: &[&str] = &[
    "huesitos.gltfpack-c",
    "huesitos.gltfpack-cc",
    "huesitos.gltfpack-cc-khr",
    "huesitos.gt-meshopt",
    "simple_skin.gltfpack-c",
    "simple_skin.gltfpack-cc",
    "simple_skin.gltfpack-cc-khr",
    "simple_skin.gt-meshopt",
    "humanoid_basic.gltfpack-cc-khr",
];

/// Accessors by what uses them (mesh attributes, indices and targets, skins, animations), as
/// (path, accessor index): `gltf-transform copy` renumbers accessors, the structure stays.
fn accessor_uses(json: &Value) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut push = |path: String, v: &Value| {
        if let Some(i) = v.as_u64() {
            out.push((path, i as usize));
        }
    };
    for (m, mesh) in json["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            for (semantic, a) in prim["attributes"].as_object().into_iter().flatten() {
                push(format!("mesh {m} primitive {p} {semantic}"), a);
            }
            push(format!("mesh {m} primitive {p} indices"), &prim["indices"]);
            for (t, target) in prim["targets"].as_array().into_iter().flatten().enumerate() {
                for (semantic, a) in target.as_object().into_iter().flatten() {
                    push(format!("mesh {m} primitive {p} target {t} {semantic}"), a);
                }
            }
        }
    }
    for (s, skin) in json["skins"].as_array().into_iter().flatten().enumerate() {
        push(
            format!("skin {s} inverseBindMatrices"),
            &skin["inverseBindMatrices"],
        );
    }
    for (a, anim) in json["animations"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        for (k, sampler) in anim["samplers"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            push(
                format!("animation {a} sampler {k} input"),
                &sampler["input"],
            );
            push(
                format!("animation {a} sampler {k} output"),
                &sampler["output"],
            );
        }
    }
    out
}

/// Every compressed bufferView of a variant, as the decoder's input.
fn meshopt_views(glb: &Glb) -> Vec<(usize, meshopt::MeshoptView<'_>)> {
    let mut out = Vec::new();
    for (i, view) in glb.json["bufferViews"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let ext = ["EXT_meshopt_compression", "KHR_meshopt_compression"]
            .iter()
            .find_map(|name| view["extensions"].get(*name));
        let Some(ext) = ext else { continue };
        assert_eq!(
            ext["buffer"].as_u64(),
            Some(0),
            "compressed data outside the GLB chunk"
        );
        let num = |key: &str| ext[key].as_u64().unwrap_or(0) as usize;
        out.push((
            i,
            meshopt::MeshoptView {
                buffer: &glb.bin,
                byte_offset: num("byteOffset"),
                byte_length: num("byteLength"),
                byte_stride: num("byteStride"),
                count: num("count"),
                mode: meshopt::Mode::from_gltf(ext["mode"].as_str().unwrap()).unwrap(),
                filter: meshopt::Filter::from_gltf(ext["filter"].as_str()).unwrap(),
                view_byte_length: view["byteLength"].as_u64().unwrap() as usize,
            },
        ));
    }
    out
}

#[test]
fn meshopt_variants_equal_the_reference_decode() {
    let mut checked = 0;
    let mut filters = std::collections::BTreeSet::new();
    for name in MESHOPT_VARIANTS {
        let packed = Glb::read(&format!("{name}.glb"));
        let decoded = Glb::read(&format!("{name}.decoded.glb"));
        let uses = accessor_uses(&packed.json);
        let reference_uses: std::collections::HashMap<String, usize> =
            accessor_uses(&decoded.json).into_iter().collect();
        assert_eq!(
            uses.len(),
            reference_uses.len(),
            "{name}: accessor uses differ"
        );
        let mut decoded_views = std::collections::HashMap::new();
        for (index, view) in meshopt_views(&packed) {
            filters.insert(format!("{:?}/{:?}", view.mode, view.filter));
            let bytes = meshopt::decode(&view, 1 << 24)
                .unwrap_or_else(|e| panic!("{name} bufferView {index}: {e}"));
            assert_eq!(bytes.len(), view.count * view.byte_stride);
            decoded_views.insert(index as u64, bytes);
        }
        assert!(
            !decoded_views.is_empty(),
            "{name} has no compressed bufferView"
        );
        for (path, a) in &uses {
            let accessor = &packed.json["accessors"][*a];
            let Some(bytes) = accessor["bufferView"]
                .as_u64()
                .and_then(|v| decoded_views.get(&v))
            else {
                continue;
            };
            let r = reference_uses[path];
            let reference = &decoded.json["accessors"][r];
            for key in ["componentType", "type", "count"] {
                assert_eq!(accessor[key], reference[key], "{name} {path} {key}");
            }
            let normalized = |a: &Value| a["normalized"].as_bool().unwrap_or(false);
            assert_eq!(normalized(accessor), normalized(reference), "{name} {path}");
            assert!(
                packed.accessor_elements(*a, bytes) == decoded.accessor(r),
                "{name}: {path} (accessor {a}) differs from the reference"
            );
            checked += 1;
        }
    }
    for expected in [
        "Attributes/None",
        "Attributes/Octahedral",
        "Attributes/Quaternion",
        "Triangles/None",
    ] {
        assert!(
            filters.contains(expected),
            "no variant exercises {expected}: {filters:?}"
        );
    }
    assert!(checked > 50, "only {checked} accessors compared");
}

#[test]
fn meshopt_vectors_equal_meshoptimizer_js() {
    let text = std::fs::read_to_string(variants().join("meshopt-vectors.json")).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let b64 = |v: &Value| {
        use base64::Engine;
        base64::engine::general_purpose::STANDARD
            .decode(v.as_str().unwrap())
            .unwrap()
    };
    let cases = json["cases"].as_array().unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let encoded = b64(&case["encoded"]);
        let count = case["count"].as_u64().unwrap() as usize;
        let stride = case["byteStride"].as_u64().unwrap() as usize;
        let view = meshopt::MeshoptView {
            buffer: &encoded,
            byte_offset: 0,
            byte_length: encoded.len(),
            byte_stride: stride,
            count,
            mode: meshopt::Mode::from_gltf(case["mode"].as_str().unwrap()).unwrap(),
            filter: meshopt::Filter::from_gltf(case["filter"].as_str()).unwrap(),
            view_byte_length: count * stride,
        };
        let bytes = meshopt::decode(&view, 1 << 24).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            bytes == b64(&case["decoded"]),
            "{name}: differs from meshoptimizer's JS decoder"
        );
        seen.insert(format!(
            "{:?}/{:?}/{:x}",
            view.mode, view.filter, encoded[0]
        ));
    }
    // Both vertex codec versions under every filter, and both index codecs.
    for filter in ["None", "Octahedral", "Quaternion", "Exponential", "Color"] {
        for header in ["a0", "a1"] {
            assert!(
                seen.contains(&format!("Attributes/{filter}/{header}")),
                "no {filter} {header} vector"
            );
        }
    }
    assert!(
        seen.iter().any(|s| s.starts_with("Triangles/"))
            && seen.iter().any(|s| s.starts_with("Indices/"))
    );
}

/// The first compressed view of a variant, with the data it names.
fn sample_view(glb: &Glb, mode: meshopt::Mode) -> meshopt::MeshoptView<'_> {
    meshopt_views(glb)
        .into_iter()
        .map(|(_, v)| v)
        .find(|v| v.mode == mode)
        .unwrap()
}

#[test]
fn meshopt_checks_the_view_before_it_allocates() {
    let glb = Glb::read("huesitos.gltfpack-cc.glb");
    let good = sample_view(&glb, meshopt::Mode::Attributes);
    let len = good.count * good.byte_stride;
    assert!(meshopt::decode(&good, len).is_ok());
    let fails =
        |view: meshopt::MeshoptView<'_>, budget: usize| meshopt::decode(&view, budget).unwrap_err();
    // The caller's budget.
    assert!(matches!(fails(good, len - 1), CodecError::TooLarge(_)));
    // A declared size the stream cannot pay for: huge count, parent byteLength to match.
    let huge = meshopt::MeshoptView {
        count: 1 << 40,
        view_byte_length: (1 << 40) * good.byte_stride,
        ..good
    };
    assert!(
        matches!(fails(huge, usize::MAX), CodecError::Invalid(m) if m.contains("cannot decode"))
    );
    // count · byteStride overflowing.
    let overflow = meshopt::MeshoptView {
        count: usize::MAX / 2,
        ..good
    };
    assert!(
        matches!(fails(overflow, usize::MAX), CodecError::Invalid(m) if m.contains("overflows"))
    );
    // The parent bufferView's byteLength must be count · byteStride.
    let mismatch = meshopt::MeshoptView {
        view_byte_length: len + 4,
        ..good
    };
    assert!(
        matches!(fails(mismatch, usize::MAX), CodecError::Invalid(m) if m.contains("byteLength"))
    );
    // Stride rules.
    for stride in [0, 2, 6, 260] {
        let bad = meshopt::MeshoptView {
            byte_stride: stride,
            view_byte_length: good.count * stride,
            ..good
        };
        assert!(
            matches!(fails(bad, usize::MAX), CodecError::Invalid(m) if m.contains("byteStride")),
            "stride {stride}"
        );
    }
    let quat = meshopt::MeshoptView {
        filter: meshopt::Filter::Quaternion,
        ..good
    };
    if good.byte_stride != 8 {
        assert!(
            matches!(fails(quat, usize::MAX), CodecError::Invalid(m) if m.contains("QUATERNION") || m.contains("Quaternion"))
        );
    }
    let tri = sample_view(&glb, meshopt::Mode::Triangles);
    let bad = meshopt::MeshoptView {
        count: tri.count - 1,
        view_byte_length: (tri.count - 1) * tri.byte_stride,
        ..tri
    };
    assert!(
        matches!(fails(bad, usize::MAX), CodecError::Invalid(m) if m.contains("multiple of 3"))
    );
    let bad = meshopt::MeshoptView {
        byte_stride: 8,
        view_byte_length: tri.count * 8,
        ..tri
    };
    assert!(matches!(fails(bad, usize::MAX), CodecError::Invalid(m) if m.contains("not 2 or 4")));
    let bad = meshopt::MeshoptView {
        filter: meshopt::Filter::Octahedral,
        ..tri
    };
    assert!(matches!(fails(bad, usize::MAX), CodecError::Invalid(m) if m.contains("only allowed")));
    // Compressed range outside the buffer.
    let outside = meshopt::MeshoptView {
        byte_offset: glb.bin.len() - 2,
        ..good
    };
    assert!(
        matches!(fails(outside, usize::MAX), CodecError::Invalid(m) if m.contains("past the end"))
    );
    let wrap = meshopt::MeshoptView {
        byte_offset: usize::MAX,
        ..good
    };
    assert!(
        matches!(fails(wrap, usize::MAX), CodecError::Invalid(m) if m.contains("past the end"))
    );
    assert!(
        meshopt::Mode::from_gltf("STRIPS").is_err()
            && meshopt::Filter::from_gltf(Some("ZIGZAG")).is_err()
    );
}

#[test]
fn meshopt_hostile_streams_are_errors_never_panics() {
    let glb = Glb::read("huesitos.gltfpack-cc-khr.glb");
    let mut total_err = 0;
    for (i, view) in meshopt_views(&glb) {
        let data = view.compressed().unwrap().to_vec();
        let (_, err) = mutations(&data, 400, 0x9E37_79B9 + i as u64, |m| {
            let v = meshopt::MeshoptView {
                buffer: m,
                byte_offset: 0,
                byte_length: m.len(),
                ..view
            };
            meshopt::decode(&v, 1 << 24)
        });
        total_err += err;
    }
    assert!(total_err > 1000, "only {total_err} mutations were refused");
}
