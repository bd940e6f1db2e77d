//! Forward kinematics: local transforms to world (scene) transforms.
//!
//! The course writes FK as Q_i = Q_parent·R_i and p_i = p_parent + Q_parent·l_i. glTF nodes also
//! carry scale, so the same recursion runs on affine matrices: `world_i = world_parent · local_i`
//! with `local_i = T·R·S`. With unit scales the rotation part of `world_i` is exactly Q_i and its
//! translation exactly p_i. Because the skeleton is sorted parent-before-child the recursion is
//! one forward loop.

use glam::{Affine3A, Mat3A, Vec3A, Vec4, Vec4Swizzles};

use crate::model::pose::{Pose, WorldTransforms};
use crate::model::skeleton::{Skeleton, NO_PARENT};
use crate::model::transform::Trs;

/// Computes every node's world transform from `pose`.
pub fn forward_kinematics(skeleton: &Skeleton, pose: &Pose, world: &mut WorldTransforms) {
    update_range(skeleton, pose, &mut world.matrices, 0..skeleton.len());
}

/// Recomputes the world transforms of node `root` and its descendants only, assuming every other
/// node is up to date (cheap after a solver touched one joint).
pub fn forward_kinematics_subtree(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
    root: usize,
) {
    update_range(
        skeleton,
        pose,
        &mut world.matrices,
        root..skeleton.subtree_end(root),
    );
}

/// Recomputes the world transforms of `nodes` only: a list in skeleton order that holds the
/// parent of each of its nodes (the ancestors of a set of joints, say). Other nodes are left as
/// they were.
pub(crate) fn forward_kinematics_nodes(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
    nodes: &[usize],
) {
    let parents = skeleton.parents();
    let n = parents.len();
    let world = &mut world.matrices[..];
    assert!(pose.locals.len() == n && world.len() == n);
    let locals = &pose.locals[..n];
    for &i in nodes {
        let p = parents[i];
        world[i] = if p == NO_PARENT {
            locals[i].to_affine()
        } else {
            compose(&world[p as usize], &locals[i])
        };
    }
}

/// Recomputes `range` of `world` from `pose`. On x86-64 processors with AVX the same code is
/// compiled a second time for AVX and chosen at run time: its three-operand instructions drop
/// most of the register copies the two-operand SSE code needs, and it does the same
/// arithmetic (no fused multiply-adds), so the matrices are the same to the bit.
#[inline]
fn update_range(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut [Affine3A],
    range: std::ops::Range<usize>,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX, checked on the line above.
        unsafe { update_range_avx(skeleton, pose, world, range) };
        return;
    }
    update_range_portable(skeleton, pose, world, range);
}

/// [`update_range_portable`] compiled with AVX.
///
/// # Safety
///
/// The processor must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn update_range_avx(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut [Affine3A],
    range: std::ops::Range<usize>,
) {
    update_range_portable(skeleton, pose, world, range);
}

#[inline(always)]
fn update_range_portable(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut [Affine3A],
    range: std::ops::Range<usize>,
) {
    let parents = skeleton.parents();
    let n = parents.len();
    assert!(pose.locals.len() == n && world.len() == n && range.end <= n);
    let locals = &pose.locals[..n];
    // The node just computed, kept in registers: in skeleton order a node's parent is most often
    // the node before it, and reading it back from `world` would put a store-to-load round trip
    // on the chain of dependent products from the root down.
    let mut previous: Option<(usize, Affine3A)> = None;
    for i in range {
        let p = parents[i];
        let m = if p == NO_PARENT {
            locals[i].to_affine()
        } else {
            // Parents precede children, so world[p] is final.
            let parent = match previous {
                Some((k, m)) if k == p as usize => m,
                _ => world[p as usize],
            };
            compose(&parent, &locals[i])
        };
        world[i] = m;
        previous = Some((i, m));
    }
}

/// `parent · local.to_affine()`, bit for bit, without building the local matrix: the rotation
/// matrix's nine entries (glam's `Mat3A::from_quat`), each times its column's scale, are
/// broadcast straight onto the parent's columns, in the order of glam's `Mat3A` product.
///
/// The nine entries are made four lanes at a time: the products x·2x … w·2z in three vector
/// multiplies, then the diagonal 1 − (yy + zz) …, the sums xy + wz … and the differences
/// xz − wy … each in one vector operation, and the scales in three more (entry i of each
/// vector belongs to column i). Every lane does the scalar code's operations in its order (a
/// sum's operands swapped at most), so the result is the same to the bit; the scalar form is
/// kept in the tests as the reference.
#[inline(always)]
fn compose(parent: &Affine3A, local: &Trs) -> Affine3A {
    let q = Vec4::from(local.rotation);
    let two = q + q;
    // (xx, xy, xz), (yy, yz, zz), (wx, wy, wz) in lanes 0..3.
    let a = q.xxxx() * two;
    let b = q.yyzz() * two.yzzz();
    let w = q.wwww() * two;
    let s = Vec4::from((local.scale, 1.0));
    // 1 − (yy + zz), 1 − (xx + zz), 1 − (xx + yy).
    let diagonal =
        (Vec4::ONE - (Vec4::new(b.x, a.x, a.x, 0.0) + Vec4::new(b.z, b.z, b.x, 0.0))) * s;
    // (xy, yz, xz) + (wz, wx, wy) and (xz, xy, yz) − (wy, wz, wx).
    let p = Vec4::new(a.y, b.y, a.z, 0.0);
    let sums = (p + w.zxyw()) * s;
    let differences = (p.zxyw() - w.yzxw()) * s;
    let m = &parent.matrix3;
    let column = |a: Vec4, b: Vec4, c: Vec4| -> Vec3A {
        m.x_axis * Vec3A::from_vec4(a)
            + m.y_axis * Vec3A::from_vec4(b)
            + m.z_axis * Vec3A::from_vec4(c)
    };
    Affine3A {
        matrix3: Mat3A::from_cols(
            column(diagonal.xxxx(), sums.xxxx(), differences.xxxx()),
            column(differences.yyyy(), diagonal.yyyy(), sums.yyyy()),
            column(sums.zzzz(), differences.zzzz(), diagonal.zzzz()),
        ),
        translation: *m * Vec3A::from(local.translation) + parent.translation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::assert_approx_eq;
    use crate::model::skeleton::RawNode;
    use glam::{Quat, Vec3, Vec3Swizzles};
    use std::f32::consts::FRAC_PI_2;

    /// The course's 5-joint planar chain: unit links along x, each joint rotating about z.
    fn chain(angles: [f32; 5]) -> (Skeleton, Pose) {
        let raw: Vec<RawNode> = (0..5)
            .map(|i| RawNode {
                name: format!("j{i}"),
                children: if i < 4 { vec![i + 1] } else { vec![] },
                rest: Trs {
                    translation: if i == 0 { Vec3::ZERO } else { Vec3::X },
                    rotation: Quat::from_rotation_z(angles[i]),
                    scale: Vec3::ONE,
                },
            })
            .collect();
        let s = Skeleton::build(&raw).unwrap();
        let p = Pose::rest(&s);
        (s, p)
    }

    #[test]
    fn five_joint_chain_matches_hand_derived_positions() {
        // θ = (90°, -90°, 90°, 0, -90°): p1 = (0,1), p2 = (1,1), p3 = (1,2), p4 = (1,3).
        let (s, p) = chain([FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0, -FRAC_PI_2]);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        let expected = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]];
        for (m, e) in w.matrices.iter().zip(expected) {
            let t = m.translation;
            assert!(
                (t.x - e[0]).abs() < 1e-6 && (t.y - e[1]).abs() < 1e-6,
                "{t} vs {e:?}"
            );
        }
        // Q_4 is the sum of all angles about z: 0°, so the last frame's x axis is world x.
        let x4 = w.matrices[4].transform_vector3(Vec3::X);
        assert!((x4 - Vec3::X).length() < 1e-6, "{x4}");
        // The end effector one link further along lies at (2, 3).
        let tip = w.matrices[4].transform_point3(Vec3::X);
        assert!((tip - Vec3::new(2.0, 3.0, 0.0)).length() < 1e-6, "{tip}");
    }

    #[test]
    fn general_chain_matches_the_course_recursion() {
        // Q_i = Q_parent·R_i, p_i = p_parent + Q_parent·l_i, written out independently.
        let angles = [0.3f32, -1.1, 0.7, 2.0, -0.4];
        let (s, p) = chain(angles);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        let (mut q, mut pos) = (Quat::IDENTITY, Vec3::ZERO);
        for (i, angle) in angles.iter().enumerate() {
            let l = if i == 0 { Vec3::ZERO } else { Vec3::X };
            pos += q * l;
            q *= Quat::from_rotation_z(*angle);
            let p = Vec3::from(w.matrices[i].translation);
            assert_approx_eq(p, pos, 1e-5, format!("p_{i} = p_parent + Q_parent·l_{i}"));
            let (_, rot, _) = w.matrices[i].to_scale_rotation_translation();
            assert_approx_eq(rot, q, 3e-3, format!("Q_{i} = Q_parent·R_{i}"));
        }
    }

    #[test]
    fn subtree_update_equals_full_update() {
        let (s, mut p) = chain([0.1, 0.2, 0.3, 0.4, 0.5]);
        let mut w = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut w);
        p.locals[2].rotation = Quat::from_rotation_y(0.9);
        forward_kinematics_subtree(&s, &p, &mut w, 2);
        let mut full = WorldTransforms::new(&s);
        forward_kinematics(&s, &p, &mut full);
        assert_eq!(w.matrices, full.matrices);
    }

    /// The scalar composition `compose` had before its entries were made four lanes at a time.
    fn scalar_compose(parent: &Affine3A, local: &Trs) -> Affine3A {
        let q = local.rotation;
        let s = local.scale;
        let (x2, y2, z2) = (q.x + q.x, q.y + q.y, q.z + q.z);
        let (xx, xy, xz) = (q.x * x2, q.x * y2, q.x * z2);
        let (yy, yz, zz) = (q.y * y2, q.y * z2, q.z * z2);
        let (wx, wy, wz) = (q.w * x2, q.w * y2, q.w * z2);
        let m = &parent.matrix3;
        let column = |a: f32, b: f32, c: f32| -> Vec3A {
            m.x_axis * Vec3A::splat(a) + m.y_axis * Vec3A::splat(b) + m.z_axis * Vec3A::splat(c)
        };
        Affine3A {
            matrix3: Mat3A::from_cols(
                column((1.0 - (yy + zz)) * s.x, (xy + wz) * s.x, (xz - wy) * s.x),
                column((xy - wz) * s.y, (1.0 - (xx + zz)) * s.y, (yz + wx) * s.y),
                column((xz + wy) * s.z, (yz - wx) * s.z, (1.0 - (xx + yy)) * s.z),
            ),
            translation: *m * Vec3A::from(local.translation) + parent.translation,
        }
    }

    fn bits(m: &Affine3A) -> [u32; 12] {
        let mut out = [0; 12];
        for (o, v) in out.iter_mut().zip(m.to_cols_array()) {
            *o = v.to_bits();
        }
        out
    }

    #[test]
    fn lane_wise_compose_equals_the_scalar_one_to_the_bit() {
        let mut rng = crate::rng::SplitMix64::new(5);
        let mut r = || rng.unit() * 2.0 - 1.0;
        for case in 0..20_000 {
            let axis = Vec3::new(r(), r(), r()).normalize_or(Vec3::Z);
            let rotation = Quat::from_axis_angle(axis, 4.0 * r());
            let scale = match case % 4 {
                0 => Vec3::ONE,
                1 => Vec3::splat(1.0 + r()),
                2 => Vec3::new(r(), 3.0 * r(), -0.8),
                _ => Vec3::new(1e-3 * r(), 100.0 * r(), 1.0),
            };
            let local = Trs {
                translation: Vec3::new(r(), r(), r()) * 10.0,
                rotation: if case % 7 == 0 {
                    rotation
                } else {
                    rotation.normalize()
                },
                scale,
            };
            let parent_trs = Trs {
                translation: Vec3::new(r(), r(), r()),
                rotation: Quat::from_axis_angle(axis.yzx(), 3.0 * r()),
                scale: Vec3::new(1.0 + r(), 1.0, 0.5 + r()),
            };
            let parent = parent_trs.to_affine();
            assert_eq!(
                bits(&compose(&parent, &local)),
                bits(&scalar_compose(&parent, &local)),
                "case {case}: {local:?} under {parent:?}"
            );
        }
    }

    #[test]
    fn the_dispatched_fk_equals_the_portable_loop_to_the_bit() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/corpus/vroid_avatar.glb");
        let rig = crate::gltf_io::load(&path).unwrap().rig;
        let s = &rig.skeleton;
        let mut rng = crate::rng::SplitMix64::new(9);
        for case in 0..50 {
            let mut pose = Pose::rest(s);
            for t in &mut pose.locals {
                let axis = Vec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5);
                t.rotation = (Quat::from_axis_angle(axis.normalize_or(Vec3::Y), 3.0 * rng.unit())
                    * t.rotation)
                    .normalize();
                if case % 2 == 1 {
                    t.scale = Vec3::new(0.5 + rng.unit(), 0.5 + rng.unit(), 1.0 - 2.0 * rng.unit());
                }
            }
            let mut dispatched = WorldTransforms::new(s);
            forward_kinematics(s, &pose, &mut dispatched);
            let mut portable = WorldTransforms::new(s);
            update_range_portable(s, &pose, &mut portable.matrices, 0..s.len());
            for (a, b) in dispatched.matrices.iter().zip(&portable.matrices) {
                assert_eq!(bits(a), bits(b), "case {case}");
            }
        }
    }

    /// The composition FK had before the fused one: build each local matrix, then multiply.
    fn reference_fk(s: &Skeleton, pose: &Pose) -> Vec<Affine3A> {
        let mut out: Vec<Affine3A> = Vec::with_capacity(s.len());
        for (i, local) in pose.locals.iter().enumerate() {
            let m = local.to_affine();
            out.push(match s.parent(i) {
                Some(p) => out[p] * m,
                None => m,
            });
        }
        out
    }

    #[test]
    fn fused_fk_equals_matrix_products_on_the_fixture_rigs_with_scale() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
        let files = [
            "models/humanoid_basic.glb",
            "models/Testwuson.glb",
            "models/huesitos.glb",
            "corpus/vroid_avatar.glb",
            "corpus/biped_max.glb",
            "corpus/mixamo_tpose.glb",
        ];
        let mut rng = crate::rng::SplitMix64::new(22);
        for file in files {
            let rig = crate::gltf_io::load(&dir.join(file)).unwrap().rig;
            let s = &rig.skeleton;
            for case in 0..4 {
                let mut pose = Pose::rest(s);
                for t in &mut pose.locals {
                    let axis = Vec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5);
                    let turn = Quat::from_axis_angle(axis.normalize_or(Vec3::Y), 3.0 * rng.unit());
                    t.rotation = (turn * t.rotation).normalize();
                    t.translation += Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
                    t.scale *= match case {
                        0 => Vec3::ONE,
                        1 => Vec3::splat(0.5 + rng.unit()),
                        // Non-uniform, and a mirrored axis now and then.
                        _ => Vec3::new(0.3 + rng.unit(), 0.5 + 2.0 * rng.unit(), -0.8),
                    };
                }
                let mut w = WorldTransforms::new(s);
                forward_kinematics(s, &pose, &mut w);
                let expected = reference_fk(s, &pose);
                for (i, (got, want)) in w.matrices.iter().zip(&expected).enumerate() {
                    // Relative to the matrix's size: scales compound down a chain.
                    let size = want
                        .matrix3
                        .abs()
                        .to_cols_array()
                        .iter()
                        .fold(1.0f32, |a, &b| a.max(b))
                        .max(want.translation.abs().max_element());
                    let diff = (got.matrix3 - want.matrix3)
                        .abs()
                        .to_cols_array()
                        .iter()
                        .fold(0.0f32, |a, &b| a.max(b))
                        .max((got.translation - want.translation).abs().max_element());
                    assert!(
                        diff <= 1e-6 * size,
                        "{file} case {case} node {i}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }
}
