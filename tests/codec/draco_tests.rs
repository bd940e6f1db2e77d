//! Draco: the glTF-Transform variants against the reference decoder's output.

use super::*;

const DRACO_VARIANTS: &[&str] = &[
    "simple_skin.gt-draco",
    "huesitos.gt-draco",
    "humanoid_basic.gt-draco",
];

/// Decodes every Draco primitive of `glb`: (mesh index, primitive index, result).
fn draco_primitives(glb: &Glb) -> Vec<(usize, usize, Result<draco::DracoPrimitive, CodecError>)> {
    let mut out = Vec::new();
    for (m, mesh) in glb.json["meshes"].as_array().unwrap().iter().enumerate() {
        for (p, prim) in mesh["primitives"].as_array().unwrap().iter().enumerate() {
            let Some(ext) = prim["extensions"].get("KHR_draco_mesh_compression") else {
                continue;
            };
            let requests = requests(glb, prim, ext);
            out.push((
                m,
                p,
                draco::decode(glb.view(&ext["bufferView"]), &requests, 1 << 26),
            ));
        }
    }
    out
}

#[test]
fn draco_variants_equal_the_reference_decoder_bit_for_bit() {
    let mut skin_attributes = 0;
    for name in DRACO_VARIANTS {
        let packed = Glb::read(&format!("{name}.glb"));
        let decoded = Glb::read(&format!("{name}.decoded.glb"));
        let prims = draco_primitives(&packed);
        assert!(!prims.is_empty(), "{name} has no Draco primitive");
        for (m, p, result) in prims {
            let prim = result.unwrap_or_else(|e| panic!("{name} mesh {m} primitive {p}: {e}"));
            let reference = &decoded.json["meshes"][m]["primitives"][p];
            let ref_indices = decoded.accessor(reference["indices"].as_u64().unwrap() as usize);
            let ref_indices: Vec<u32> =
                match decoded.get("accessors", &reference["indices"])["componentType"].as_u64() {
                    Some(5123) => ref_indices
                        .chunks(2)
                        .map(|c| u16::from_le_bytes([c[0], c[1]]) as u32)
                        .collect(),
                    _ => ref_indices
                        .chunks(4)
                        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
                        .collect(),
                };
            assert!(
                prim.indices == ref_indices,
                "{name} mesh {m} primitive {p}: indices differ (vertex order)"
            );
            for attribute in &prim.attributes {
                let a = reference["attributes"][&attribute.semantic]
                    .as_u64()
                    .unwrap() as usize;
                assert_eq!(
                    decoded.json["accessors"][a]["count"].as_u64(),
                    Some(prim.vertex_count as u64)
                );
                assert!(
                    attribute.data.to_le_bytes() == decoded.accessor(a),
                    "{name} mesh {m} primitive {p}: {} differs from the reference",
                    attribute.semantic
                );
                if attribute.semantic.starts_with("JOINTS_")
                    || attribute.semantic.starts_with("WEIGHTS_")
                {
                    skin_attributes += 1;
                }
            }
        }
    }
    assert!(
        skin_attributes >= 6,
        "skin attributes compared: {skin_attributes}"
    );
}

#[test]
fn draco_refuses_what_it_cannot_honour() {
    let glb = Glb::read("huesitos.gt-draco.glb");
    let prim = &glb.json["meshes"][0]["primitives"][0];
    let ext = &prim["extensions"]["KHR_draco_mesh_compression"];
    let data = glb.view(&ext["bufferView"]);
    let position = draco::AttributeRequest {
        semantic: "POSITION",
        unique_id: ext["attributes"]["POSITION"].as_u64().unwrap() as u32,
        component_type: draco::ComponentType::F32,
        components: 3,
    };
    let ok = draco::decode(data, &[position], 1 << 24).unwrap();
    assert_eq!(
        ok.attributes[0].data.to_le_bytes().len(),
        ok.vertex_count * 12
    );
    let err = |requests: &[draco::AttributeRequest<'_>], budget: usize| {
        draco::decode(data, requests, budget).unwrap_err()
    };
    assert!(matches!(
        err(&[position], 1000),
        CodecError::TooLarge(_) | CodecError::Invalid(_)
    ));
    let missing = draco::AttributeRequest {
        unique_id: 99,
        ..position
    };
    assert!(
        matches!(err(&[missing], 1 << 24), CodecError::Invalid(m) if m.contains("unique id 99"))
    );
    let wrong_width = draco::AttributeRequest {
        components: 4,
        ..position
    };
    assert!(
        matches!(err(&[wrong_width], 1 << 24), CodecError::Invalid(m) if m.contains("components"))
    );
    // Float positions do not fit unsigned bytes (ConvertValue refuses out-of-range values).
    let narrow = draco::AttributeRequest {
        component_type: draco::ComponentType::U8,
        ..position
    };
    assert!(
        matches!(err(&[narrow], 1 << 24), CodecError::Invalid(m) if m.contains("does not convert"))
    );
    let mut point_cloud = data.to_vec();
    point_cloud[7] = 0;
    assert!(matches!(
        draco::decode(&point_cloud, &[], 1 << 24),
        Err(CodecError::Unsupported(_))
    ));
    assert!(matches!(
        draco::decode(b"DRAC", &[], 1 << 24),
        Err(CodecError::Invalid(_))
    ));
}

#[test]
fn draco_hostile_streams_are_errors_never_panics() {
    for (name, cases) in [
        ("simple_skin.gt-draco.glb", 1500),
        ("huesitos.gt-draco.glb", 1500),
    ] {
        let glb = Glb::read(name);
        let prim = &glb.json["meshes"][0]["primitives"][0];
        let ext = &prim["extensions"]["KHR_draco_mesh_compression"];
        let requests = requests(&glb, prim, ext);
        let (_, err) = mutations(glb.view(&ext["bufferView"]), cases, 0xD5AC0, |m| {
            draco::decode(m, &requests, 1 << 22)
        });
        assert!(
            err > cases / 2,
            "{name}: only {err} of {cases} mutations refused"
        );
    }
}

/// The attribute requests of Draco extension `ext` on primitive `prim`, typed from its
/// accessors.
fn requests<'a>(glb: &'a Glb, prim: &'a Value, ext: &'a Value) -> Vec<draco::AttributeRequest<'a>> {
    ext["attributes"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(semantic, id)| {
            let accessor = glb.get("accessors", &prim["attributes"][semantic]);
            draco::AttributeRequest {
                semantic,
                unique_id: id.as_u64().unwrap() as u32,
                component_type: draco::ComponentType::from_gltf(
                    accessor["componentType"].as_u64().unwrap() as u32,
                )
                .unwrap(),
                components: components(accessor),
            }
        })
        .collect()
}
