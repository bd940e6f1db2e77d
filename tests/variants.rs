//! Characters as web pipelines ship them (tests/fixtures/variants, made by gltfpack and
//! glTF-Transform; see the README there): meshopt-compressed, Draco-compressed and quantized
//! files load into the same rig as the decoded reference the same tools write back.

mod common;

use std::path::{Path, PathBuf};

use rigpose::{load, Mesh, Rig};

fn variants() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/variants")
}

/// Every compressed or quantized geometry variant with its decoded reference.
fn geometry_variants() -> Vec<(PathBuf, PathBuf)> {
    let mut pairs: Vec<(PathBuf, PathBuf)> = std::fs::read_dir(variants())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?;
            let stem = name.strip_suffix(".glb")?;
            if stem.ends_with(".decoded") {
                return None;
            }
            let reference = p.with_file_name(format!("{stem}.decoded.glb"));
            reference.exists().then_some((p, reference))
        })
        .collect();
    pairs.sort();
    pairs
}

/// Asserts that two meshes hold the same decoded geometry, value for value.
#[track_caller]
fn assert_same_mesh(a: &Mesh, b: &Mesh, what: &str) {
    assert_eq!(a.primitives.len(), b.primitives.len(), "{what}: primitives");
    for (p, (pa, pb)) in a.primitives.iter().zip(&b.primitives).enumerate() {
        let at = format!("{what} primitive {p}");
        assert_eq!(pa.positions, pb.positions, "{at}: POSITION");
        assert_eq!(pa.normals, pb.normals, "{at}: NORMAL");
        assert_eq!(pa.tangents, pb.tangents, "{at}: TANGENT");
        assert_eq!(pa.uv0, pb.uv0, "{at}: TEXCOORD_0");
        assert_eq!(pa.colors, pb.colors, "{at}: COLOR_0");
        assert_eq!(pa.influences, pb.influences, "{at}: JOINTS/WEIGHTS");
        assert_eq!(pa.triangles, pb.triangles, "{at}: indices");
        assert_eq!(pa.material, pb.material, "{at}: material");
    }
}

#[track_caller]
fn assert_same_rig(a: &Rig, b: &Rig, what: &str) {
    assert_eq!(
        a.skeleton.rest(),
        b.skeleton.rest(),
        "{what}: node transforms"
    );
    assert_eq!(a.skins.len(), b.skins.len(), "{what}: skins");
    for (sa, sb) in a.skins.iter().zip(&b.skins) {
        assert_eq!(sa.joints, sb.joints, "{what}: joints");
        assert_eq!(
            sa.inverse_bind, sb.inverse_bind,
            "{what}: inverse bind matrices"
        );
    }
    assert_eq!(a.instances, b.instances, "{what}: mesh instances");
    assert_eq!(a.meshes.len(), b.meshes.len(), "{what}: meshes");
    for (m, (ma, mb)) in a.meshes.iter().zip(&b.meshes).enumerate() {
        assert_same_mesh(ma, mb, &format!("{what} mesh {m}"));
    }
    assert_eq!(a.animations.len(), b.animations.len(), "{what}: animations");
    for (aa, ab) in a.animations.iter().zip(&b.animations) {
        for (ca, cb) in aa.channels.iter().zip(&ab.channels) {
            assert_eq!(ca.times, cb.times, "{what}: key times");
            assert_eq!(ca.values, cb.values, "{what}: key values");
        }
    }
}

#[test]
fn compressed_and_quantized_variants_load_as_their_decoded_references() {
    let pairs = geometry_variants();
    let has = |tag: &str| pairs.iter().any(|(p, _)| p.to_string_lossy().contains(tag));
    for tag in [
        "gltfpack-c.",
        "gltfpack-cc.",
        "-khr.",
        "gt-meshopt",
        "gt-draco",
        "gt-quantize",
        "gltfpack.",
    ] {
        assert!(has(tag), "no {tag} variant among {pairs:?}");
    }
    for (variant, reference) in &pairs {
        let name = variant.file_name().unwrap().to_string_lossy().into_owned();
        let file = load(variant).unwrap_or_else(|e| panic!("{name}: {e}"));
        let expected = load(reference).unwrap_or_else(|e| panic!("{name} reference: {e}"));
        let vertices: usize = file
            .rig
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .map(|p| p.positions.len())
            .sum();
        assert!(vertices > 0, "{name}: no geometry decoded");
        assert_same_rig(&file.rig, &expected.rig, &name);
    }
}
