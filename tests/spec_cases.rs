//! The glTF specification's skinning edge cases, each in a small hand-written file.

mod common;

use common::{assert_approx_eq, write_gltf, Builder, U16, U8};
use glam::{Quat, Vec3};
use rigpose::load;
use rigpose::{forward_kinematics, Pose, WorldTransforms};
use rigpose::{instance_geometry, GeometryScratch};
use serde_json::json;

/// A two-triangle strip of four vertices along +y, weighted to joint 0 at the bottom and joint 1
/// at the top.
fn strip(b: &mut Builder) -> serde_json::Value {
    let pos = b.floats(
        "VEC3",
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0],
    );
    let joints = b.ints(
        "VEC4",
        U8,
        &[0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0],
        false,
    );
    let weights = b.floats(
        "VEC4",
        &[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        ],
    );
    json!({"attributes": {"POSITION": pos, "JOINTS_0": joints, "WEIGHTS_0": weights}, "mode": 5})
}

fn world_positions(
    path: &std::path::Path,
    pose: impl Fn(&rigpose::Rig, &mut Pose),
) -> Vec<Vec<Vec3>> {
    let file = load(path).unwrap_or_else(|e| panic!("{e}"));
    let rig = &file.rig;
    let mut p = Pose::rest(&rig.skeleton);
    pose(rig, &mut p);
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &p, &mut world);
    let mut scratch = GeometryScratch::default();
    rig.instances
        .iter()
        .map(|inst| {
            let mut prims = Vec::new();
            instance_geometry(rig, &world, inst, &mut scratch, &mut prims);
            prims[0].positions.clone()
        })
        .collect()
}

fn node_named(rig: &rigpose::Rig, name: &str) -> usize {
    (0..rig.skeleton.len())
        .find(|&i| rig.skeleton.name(i) == name)
        .unwrap()
}

#[test]
fn missing_inverse_bind_matrices_mean_identity() {
    let mut b = Builder::default();
    let prim = strip(&mut b);
    // Joints at the origin and at y=1, no IBMs: the vertices are in joint space, so vertices of
    // joint 1 appear one unit higher than stored.
    let doc = b.document(json!({
        "nodes": [
            {"name": "mesh", "mesh": 0, "skin": 0},
            {"name": "j0", "children": [2]},
            {"name": "j1", "translation": [0.0, 1.0, 0.0]}
        ],
        "meshes": [{"primitives": [prim]}],
        "skins": [{"joints": [1, 2]}],
        "scenes": [{"nodes": [0, 1]}]
    }));
    let (_dir, path) = write_gltf(&doc);
    let pos = world_positions(&path, |_, _| {});
    assert_approx_eq(pos[0][0], Vec3::ZERO, 1e-6, "bottom vertex");
    assert_approx_eq(pos[0][2], Vec3::new(0.0, 2.0, 0.0), 1e-6, "top vertex");
    // A triangle strip of 4 vertices gives 2 triangles with alternating winding.
    let file = load(&path).unwrap();
    assert_eq!(
        file.rig.meshes[0].primitives[0].triangles,
        vec![[0, 1, 2], [2, 1, 3]]
    );
}

#[test]
fn the_skinned_mesh_nodes_own_transform_is_ignored_and_non_joint_nodes_count() {
    let mut b = Builder::default();
    let prim = strip(&mut b);
    let ibm = b.floats(
        "MAT4",
        &[
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, //
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0,
        ],
    );
    // j0 -> "offset" (a non-joint node, rotates 90° about z) -> j1. The mesh node sits under a
    // translated, scaled parent: that must change nothing.
    let doc = b.document(json!({
        "nodes": [
            {"name": "parent", "translation": [5.0, 5.0, 5.0], "scale": [3.0, 3.0, 3.0], "children": [1]},
            {"name": "mesh", "mesh": 0, "skin": 0, "translation": [10.0, 0.0, 0.0]},
            {"name": "j0", "children": [3]},
            {"name": "offset", "rotation": [0.0, 0.0, 0.70710677, 0.70710677], "children": [4]},
            {"name": "j1", "translation": [0.0, 1.0, 0.0]}
        ],
        "meshes": [{"primitives": [prim]}],
        "skins": [{"joints": [2, 4], "inverseBindMatrices": ibm}],
        "scenes": [{"nodes": [0, 2]}]
    }));
    let (_dir, path) = write_gltf(&doc);
    let pos = world_positions(&path, |_, _| {});
    // j1's world: rotate 90° about z, then translate (0,1,0) in the rotated frame = (-1,0,0).
    // Vertex (0,1,0) bound at j1's bind (0,1,0) → local (0,0,0) → world (-1,0,0).
    assert_approx_eq(
        pos[0][2],
        Vec3::new(-1.0, 0.0, 0.0),
        1e-6,
        "vertex under j1",
    );
    assert_approx_eq(
        pos[0][3],
        Vec3::new(-1.0, 1.0, 0.0),
        1e-6,
        "second vertex under j1",
    );
    assert_approx_eq(pos[0][1], Vec3::new(1.0, 0.0, 0.0), 1e-6, "vertex under j0");
    let file = load(&path).unwrap();
    // The skin's root is the joints' lowest common ancestor.
    assert_eq!(file.rig.skins[0].root, Some(node_named(&file.rig, "j0")));
}

#[test]
fn joints_listed_children_first_and_matrix_nodes() {
    let mut b = Builder::default();
    let prim = strip(&mut b);
    // Node order and skin.joints order are both child-first; the parent uses `matrix`.
    let doc = b.document(json!({
        "nodes": [
            {"name": "j1", "translation": [0.0, 1.0, 0.0]},
            {"name": "j0", "matrix": [0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 1.0], "children": [0]},
            {"name": "mesh", "mesh": 0, "skin": 0}
        ],
        "meshes": [{"primitives": [prim]}],
        "skins": [{"joints": [1, 0]}],
        "scenes": [{"nodes": [1, 2]}]
    }));
    // JOINTS refer to skin.joints order: joint 0 is node 1 ("j0"), joint 1 is node 0 ("j1").
    let (_dir, path) = write_gltf(&doc);
    let file = load(&path).unwrap();
    let rig = &file.rig;
    let j0 = node_named(rig, "j0");
    let j1 = node_named(rig, "j1");
    assert!(j0 < j1, "parent must come first after sorting");
    assert_eq!(rig.skins[0].joints, vec![j0, j1]);
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, &Pose::rest(&rig.skeleton), &mut world);
    // j0: rotate 90° about z then translate (2,0,0); j1 one unit along j0's y = world -x.
    assert_approx_eq(
        world.matrices[j1].translation.into(),
        Vec3::new(1.0, 0.0, 0.0),
        1e-6,
        "j1",
    );

    // Posing the matrix node writes TRS instead of the matrix.
    let mut pose = Pose::rest(&rig.skeleton);
    pose.locals[j0].rotation = Quat::from_rotation_z(0.3) * pose.locals[j0].rotation;
    let (bytes, _) = rigpose::posed_bytes(&file, &pose, file.container.kind, false).unwrap();
    let out: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    let node = &out["nodes"][1];
    assert!(node.get("matrix").is_none(), "{node}");
    assert_eq!(node["translation"], json!([2, 0, 0]));
    let q = &node["rotation"];
    let q = Quat::from_xyzw(
        q[0].as_f64().unwrap() as f32,
        q[1].as_f64().unwrap() as f32,
        q[2].as_f64().unwrap() as f32,
        q[3].as_f64().unwrap() as f32,
    );
    assert!(
        q.dot(Quat::from_rotation_z(0.3 + std::f32::consts::FRAC_PI_2))
            .abs()
            > 1.0 - 1e-6
    );
}

#[test]
fn a_skin_shared_by_two_meshes_poses_both() {
    let mut b = Builder::default();
    let p0 = strip(&mut b);
    let p1 = strip(&mut b);
    let doc = b.document(json!({
        "nodes": [
            {"name": "a", "mesh": 0, "skin": 0},
            {"name": "b", "mesh": 1, "skin": 0, "translation": [100.0, 0.0, 0.0]},
            {"name": "j0", "children": [3]},
            {"name": "j1", "translation": [0.0, 1.0, 0.0]}
        ],
        "meshes": [{"primitives": [p0]}, {"primitives": [p1]}],
        "skins": [{"joints": [2, 3]}],
        "scenes": [{"nodes": [0, 1, 2]}]
    }));
    let (_dir, path) = write_gltf(&doc);
    let pos = world_positions(&path, |rig, pose| {
        let j0 = node_named(rig, "j0");
        pose.locals[j0].translation = Vec3::new(0.0, 0.0, 7.0);
    });
    assert_eq!(pos.len(), 2);
    for p in &pos {
        assert_approx_eq(
            p[0],
            Vec3::new(0.0, 0.0, 7.0),
            1e-6,
            "both meshes follow the shared skin",
        );
        assert_approx_eq(p[3], Vec3::new(1.0, 2.0, 7.0), 1e-6, "top vertex");
    }
}

#[test]
fn normalized_integer_weights_fans_and_unnormalised_sums() {
    let mut b = Builder::default();
    let pos = b.floats(
        "VEC3",
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0],
    );
    let joints = b.ints(
        "VEC4",
        U16,
        &[0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0],
        false,
    );
    // u8 normalized weights: 128/255 + 64/255 (sums to 192/255 ≠ 1 → renormalised to 2/3, 1/3).
    let weights = b.ints(
        "VEC4",
        U8,
        &[128, 64, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 0, 0],
        true,
    );
    let doc = b.document(json!({
        "nodes": [
            {"name": "mesh", "mesh": 0, "skin": 0},
            {"name": "j0", "children": [2]},
            {"name": "j1", "translation": [0.0, 0.0, 3.0]}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "JOINTS_0": joints, "WEIGHTS_0": weights}, "mode": 6}]}],
        "skins": [{"joints": [1, 2]}],
        "scenes": [{"nodes": [0, 1]}]
    }));
    let (_dir, path) = write_gltf(&doc);
    let file = load(&path).unwrap();
    assert_eq!(file.warnings.len(), 2, "{:?}", file.warnings);
    assert!(
        file.warnings[0].contains("1 of 4 vertices have weights not summing to 1"),
        "{}",
        file.warnings[0]
    );
    assert!(
        file.warnings[1].contains("1 vertices have no joint weights"),
        "{}",
        file.warnings[1]
    );
    let prim = &file.rig.meshes[0].primitives[0];
    // A fan of 4 vertices: (1,2,0), (2,3,0).
    assert_eq!(prim.triangles, vec![[1, 2, 0], [2, 3, 0]]);
    let pos = world_positions(&path, |_, _| {});
    assert_approx_eq(pos[0][0], Vec3::new(0.0, 0.0, 1.0), 1e-5, "2/3·0 + 1/3·3");
    assert_approx_eq(pos[0][2], Vec3::new(1.0, 1.0, 3.0), 1e-6, "fully on j1");
    assert_approx_eq(
        pos[0][3],
        Vec3::new(0.0, 1.0, 0.0),
        1e-6,
        "unweighted vertex keeps its bind position",
    );
}

#[test]
fn eight_influences_use_both_joint_sets() {
    let mut b = Builder::default();
    let pos = b.floats("VEC3", &[0.0, 0.0, 0.0]);
    let j0 = b.ints("VEC4", U8, &[0, 0, 0, 0], false);
    let w0 = b.floats("VEC4", &[0.5, 0.0, 0.0, 0.0]);
    let j1 = b.ints("VEC4", U8, &[1, 0, 0, 0], false);
    let w1 = b.floats("VEC4", &[0.5, 0.0, 0.0, 0.0]);
    let doc = b.document(json!({
        "nodes": [
            {"mesh": 0, "skin": 0},
            {"name": "j0", "translation": [2.0, 0.0, 0.0]},
            {"name": "j1", "translation": [0.0, 4.0, 0.0]}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "JOINTS_0": j0, "WEIGHTS_0": w0, "JOINTS_1": j1, "WEIGHTS_1": w1}, "mode": 0}]}],
        "skins": [{"joints": [1, 2]}],
        "scenes": [{"nodes": [0, 1, 2]}]
    }));
    let (_dir, path) = write_gltf(&doc);
    let pos = world_positions(&path, |_, _| {});
    assert_approx_eq(
        pos[0][0],
        Vec3::new(1.0, 2.0, 0.0),
        1e-6,
        "half on each set",
    );
}
