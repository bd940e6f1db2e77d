//! Tests on the real rigs in tests/fixtures/models (Blender and assimp exports, messy weights).

mod common;

use common::{assert_approx_eq, fixture_model_files, zip_exact};
use glam::{Affine3A, Vec3};
use rigpose::{character_size, posed_bounds};
use rigpose::{forward_kinematics, skin_vertices, Pose, SkinnedVertices, Trs, WorldTransforms};
use rigpose::{load, posed_bytes, ContainerKind};

/// The pose in which every joint's world transform is the inverse of its bind matrix, found
/// joint by joint from the root down, and whether FK reproduces it exactly (a bind pose with
/// non-uniform scale under rotation has shear, which node TRS cannot hold).
fn bind_pose(rig: &rigpose::Rig, skin: usize) -> (Pose, bool) {
    let s = &rig.skeleton;
    let mut pose = Pose::rest(s);
    let mut world = WorldTransforms::new(s);
    forward_kinematics(s, &pose, &mut world);
    let skin = &rig.skins[skin];
    let mut order: Vec<usize> = (0..skin.joints.len()).collect();
    order.sort_by_key(|&k| skin.joints[k]);
    for &k in &order {
        let j = skin.joints[k];
        let target = skin.inverse_bind[k].inverse();
        let parent = s
            .parent(j)
            .map_or(Affine3A::IDENTITY, |p| world.matrices[p]);
        pose.locals[j] = Trs::from_affine(&(parent.inverse() * target));
        forward_kinematics(s, &pose, &mut world);
    }
    let exact = order.iter().all(|&k| {
        let w = world.matrices[skin.joints[k]];
        (w * skin.inverse_bind[k]).abs_diff_eq(Affine3A::IDENTITY, 1e-4)
    });
    (pose, exact)
}

/// Skins instance `instance` with the given joint matrices.
fn skin_with(rig: &rigpose::Rig, instance: usize, joints: &[Affine3A]) -> Vec<SkinnedVertices> {
    let inst = rig.instances[instance];
    rig.meshes[inst.mesh]
        .primitives
        .iter()
        .map(|p| {
            let mut out = SkinnedVertices::default();
            skin_vertices(
                p.influences.as_ref().unwrap(),
                joints,
                &p.positions,
                p.normals.as_deref(),
                &mut out,
            );
            out
        })
        .collect()
}

fn skinned(rig: &rigpose::Rig, pose: &Pose, instance: usize) -> Vec<SkinnedVertices> {
    let mut world = WorldTransforms::new(&rig.skeleton);
    forward_kinematics(&rig.skeleton, pose, &mut world);
    let mut joints = Vec::new();
    rig.skins[rig.instances[instance].skin.unwrap()].joint_matrices(&world, &mut joints);
    skin_with(rig, instance, &joints)
}

fn assert_reproduces(rig: &rigpose::Rig, instance: usize, out: &[SkinnedVertices], what: &str) {
    let mesh = &rig.meshes[rig.instances[instance].mesh];
    let size = rigpose::Bounds::of(
        mesh.primitives
            .iter()
            .flat_map(|p| p.positions.iter().copied()),
    )
    .unwrap()
    .max_extent();
    for (prim, out) in zip_exact(&mesh.primitives, out, "primitives") {
        for (v, (a, b)) in zip_exact(&prim.positions, &out.positions, what).enumerate() {
            assert_approx_eq(*a, *b, 1e-5 * size, format!("{what} vertex {v}"));
        }
    }
}

#[test]
fn every_fixture_rig_loads_with_its_skins_and_meshes() {
    for path in fixture_model_files() {
        let file = load(&path).unwrap_or_else(|e| panic!("{e}"));
        let rig = &file.rig;
        assert!(!rig.skins.is_empty(), "{}: no skin", path.display());
        assert!(
            rig.instances.iter().any(|i| i.skin.is_some()),
            "{}: no skinned instance",
            path.display()
        );
        for s in 0..rig.skeleton.len() {
            if let Some(p) = rig.skeleton.parent(s) {
                assert!(p < s, "{}: parent after child", path.display());
            }
        }
    }
}

#[test]
fn bind_pose_skinning_reproduces_the_bind_mesh_on_every_fixture_rig() {
    let mut through_fk = 0;
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let rig = &file.rig;
        for (i, inst) in rig
            .instances
            .iter()
            .enumerate()
            .filter(|(_, i)| i.skin.is_some())
        {
            let skin = &rig.skins[inst.skin.unwrap()];
            // Joint worlds at the bind matrices' inverses: joint matrices are identities.
            let mut world = WorldTransforms::new(&rig.skeleton);
            for (k, &j) in skin.joints.iter().enumerate() {
                world.matrices[j] = skin.inverse_bind[k].inverse();
            }
            let mut joints = Vec::new();
            skin.joint_matrices(&world, &mut joints);
            assert_reproduces(
                rig,
                i,
                &skin_with(rig, i, &joints),
                &path.display().to_string(),
            );
            // The same through FK, where node TRS can express the bind pose.
            let (pose, exact) = bind_pose(rig, inst.skin.unwrap());
            if exact {
                assert_reproduces(
                    rig,
                    i,
                    &skinned(rig, &pose, i),
                    &format!("{} (FK)", path.display()),
                );
                through_fk += 1;
            }
        }
    }
    assert!(through_fk >= 4, "only {through_fk} rigs checked through FK");
}

#[test]
fn rest_pose_skinning_reproduces_the_bind_mesh_where_rest_is_bind() {
    // Blender's exporter writes IBMs that invert the rest pose: there the rest pose must skin to
    // the stored mesh. (The assimp conversions bind elsewhere; the test above covers them.)
    let mut checked = Vec::new();
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let rig = &file.rig;
        let report = rigpose::inspect(rig, &Pose::rest(&rig.skeleton));
        let rest_is_bind = report
            .skins
            .iter()
            .all(|s| s.joints.iter().all(|j| j.bind_error < 1e-5));
        if !rest_is_bind {
            continue;
        }
        let rest = Pose::rest(&rig.skeleton);
        for (i, inst) in rig
            .instances
            .iter()
            .enumerate()
            .filter(|(_, i)| i.skin.is_some())
        {
            let mesh = &rig.meshes[inst.mesh];
            for (prim, out) in zip_exact(&mesh.primitives, skinned(rig, &rest, i), "primitives") {
                for (a, b) in zip_exact(&prim.positions, &out.positions, "positions") {
                    assert_approx_eq(*a, *b, 1e-5 * report.size, path.display().to_string());
                }
            }
        }
        checked.push(path.file_name().unwrap().to_string_lossy().into_owned());
    }
    assert!(
        checked.iter().any(|n| n == "humanoid_basic.glb"),
        "checked only {checked:?}"
    );
}

#[test]
fn an_empty_pose_reproduces_every_fixture_rig_byte_for_byte() {
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let (bytes, summary) = posed_bytes(
            &file,
            &Pose::rest(&file.rig.skeleton),
            file.container.kind,
            false,
        )
        .unwrap();
        assert_eq!(summary.moved_nodes, 0);
        assert!(bytes == file.container.bytes, "{} changed", path.display());
    }
}

/// Splits a written file into its JSON value and buffer bytes.
fn json_and_bin(path: &std::path::Path, bytes: Vec<u8>) -> (serde_json::Value, Option<Vec<u8>>) {
    let c = rigpose::Container::parse(path, bytes).unwrap();
    (
        serde_json::from_slice(c.json_bytes()).unwrap(),
        c.bin_bytes().map(<[u8]>::to_vec),
    )
}

#[test]
fn a_posed_file_differs_only_in_the_moved_nodes_trs_and_reaches_the_pose() {
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let rig = &file.rig;
        let skin = &rig.skins[0];
        let mut pose = Pose::rest(&rig.skeleton);
        // Rotate every other joint and move the root.
        let mut moved = Vec::new();
        for (k, &j) in skin.joints.iter().enumerate().step_by(2) {
            let axis = Vec3::new(1.0, k as f32, 0.5).normalize();
            pose.locals[j].rotation *= glam::Quat::from_axis_angle(axis, 0.3 + k as f32 * 0.1);
            moved.push(rig.skeleton.source_index(j));
        }
        if let Some(r) = skin.root {
            pose.locals[r].translation += Vec3::new(0.01, 0.02, -0.03);
            moved.push(rig.skeleton.source_index(r));
        }
        let (bytes, summary) = posed_bytes(&file, &pose, file.container.kind, false).unwrap();
        moved.sort();
        moved.dedup();
        assert_eq!(summary.moved_nodes, moved.len());
        let (mut before, bin_before) = json_and_bin(&path, file.container.bytes.clone());
        let (mut after, bin_after) = json_and_bin(&path, bytes.clone());
        assert_eq!(
            bin_before,
            bin_after,
            "{}: BIN chunk changed",
            path.display()
        );
        for &n in &moved {
            for key in ["translation", "rotation", "scale", "matrix"] {
                before["nodes"][n].as_object_mut().unwrap().remove(key);
                after["nodes"][n].as_object_mut().unwrap().remove(key);
            }
        }
        assert_eq!(
            before,
            after,
            "{}: more than the moved nodes' TRS changed",
            path.display()
        );

        // The written file, read back, has exactly the pose's world transforms.
        let reread = rigpose::load_bytes(&path, bytes).unwrap();
        let mut w1 = WorldTransforms::new(&rig.skeleton);
        let mut w2 = WorldTransforms::new(&rig.skeleton);
        forward_kinematics(&rig.skeleton, &pose, &mut w1);
        forward_kinematics(
            &reread.rig.skeleton,
            &Pose::rest(&reread.rig.skeleton),
            &mut w2,
        );
        let height = character_size(posed_bounds(rig, &w1));
        for &j in &skin.joints {
            assert_approx_eq(
                w1.matrices[j].translation,
                w2.matrices[j].translation,
                1e-6 * height,
                path.display().to_string(),
            );
        }
    }
}

#[test]
fn converting_between_glb_and_gltf_keeps_the_pose_and_the_data() {
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let mut pose = Pose::rest(&file.rig.skeleton);
        let j = file.rig.skins[0].joints[0];
        pose.locals[j].rotation = glam::Quat::from_rotation_y(0.7) * pose.locals[j].rotation;
        let other = match file.container.kind {
            ContainerKind::Glb => ContainerKind::Json,
            ContainerKind::Json => ContainerKind::Glb,
        };
        let (converted, _) = posed_bytes(&file, &pose, other, false).unwrap();
        let back = rigpose::load_bytes(&path, converted).unwrap();
        assert_eq!(back.container.kind, other);
        let (bytes_back, _) = posed_bytes(
            &back,
            &Pose::rest(&back.rig.skeleton),
            file.container.kind,
            false,
        )
        .unwrap();
        let (posed, _) = posed_bytes(&file, &pose, file.container.kind, false).unwrap();
        let (mut a, _) = json_and_bin(&path, posed.clone());
        let (mut b, _) = json_and_bin(&path, bytes_back.clone());
        // Buffers may be merged into the BIN chunk on the way, so the buffer layout changes;
        // everything else in the JSON must not, and every accessor must read the same.
        for v in [&mut a, &mut b] {
            let o = v.as_object_mut().unwrap();
            o.remove("buffers");
            o.remove("bufferViews");
        }
        assert_eq!(
            a,
            b,
            "{}: JSON changed through the round trip",
            path.display()
        );
        let ra = rigpose::load_bytes(&path, posed).unwrap().rig;
        let rb = rigpose::load_bytes(&path, bytes_back).unwrap().rig;
        for (ma, mb) in zip_exact(&ra.meshes, &rb.meshes, "meshes") {
            for (pa, pb) in zip_exact(&ma.primitives, &mb.primitives, "primitives") {
                assert_eq!(pa.positions, pb.positions);
                assert_eq!(pa.normals, pb.normals);
                assert_eq!(pa.influences, pb.influences);
                assert_eq!(pa.triangles, pb.triangles);
            }
        }
        for (sa, sb) in zip_exact(&ra.skins, &rb.skins, "skins") {
            assert_eq!(sa.inverse_bind, sb.inverse_bind);
        }
        for (aa, ab) in zip_exact(&ra.animations, &rb.animations, "animations") {
            for (ca, cb) in zip_exact(&aa.channels, &ab.channels, "channels") {
                assert_eq!((&ca.times, &ca.values), (&cb.times, &cb.values));
            }
        }
    }
}

#[test]
fn baking_reproduces_the_skinned_pose_as_static_geometry() {
    use rigpose::{instance_geometry, GeometryScratch};
    for path in fixture_model_files() {
        let file = load(&path).unwrap();
        let rig = &file.rig;
        let mut pose = Pose::rest(&rig.skeleton);
        for (k, &j) in rig.skins[0].joints.iter().enumerate() {
            pose.locals[j].rotation *= glam::Quat::from_rotation_x(0.2 + 0.05 * k as f32);
        }
        let mut world = WorldTransforms::new(&rig.skeleton);
        forward_kinematics(&rig.skeleton, &pose, &mut world);
        let height = character_size(posed_bounds(rig, &world));
        for kind in [ContainerKind::Glb, ContainerKind::Json] {
            let (bytes, summary) = posed_bytes(&file, &pose, kind, true).unwrap();
            assert_eq!(
                summary.baked_instances,
                rig.instances.iter().filter(|i| i.skin.is_some()).count()
            );
            let baked = rigpose::load_bytes(&path, bytes).unwrap();
            assert!(
                baked.rig.instances.iter().all(|i| i.skin.is_none()),
                "{}: still skinned",
                path.display()
            );
            let mut baked_world = WorldTransforms::new(&baked.rig.skeleton);
            forward_kinematics(
                &baked.rig.skeleton,
                &Pose::rest(&baked.rig.skeleton),
                &mut baked_world,
            );
            let mut scratch = GeometryScratch::default();
            for (a, b) in zip_exact(&rig.instances, &baked.rig.instances, "instances") {
                let (mut pa, mut pb) = (Vec::new(), Vec::new());
                instance_geometry(rig, &world, a, &mut scratch, &mut pa);
                instance_geometry(&baked.rig, &baked_world, b, &mut scratch, &mut pb);
                for (x, y) in zip_exact(&pa, &pb, "primitives") {
                    for (p, q) in zip_exact(&x.positions, &y.positions, "positions") {
                        assert_approx_eq(
                            *p,
                            *q,
                            1e-5 * height,
                            format!("{} baked", path.display()),
                        );
                    }
                    for (p, q) in zip_exact(&x.normals, &y.normals, "normals") {
                        assert_approx_eq(*p, *q, 1e-4, format!("{} baked normal", path.display()));
                    }
                }
            }
        }
    }
}
