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
///
/// On x86-64 processors with AVX the nodes are computed two at a time in the skeleton's
/// [`FkSchedule`](crate::model::skeleton::FkSchedule) (see [`update_all_avx`]); elsewhere one at
/// a time in skeleton order. Both give the same matrices to the bit.
pub fn forward_kinematics(skeleton: &Skeleton, pose: &Pose, world: &mut WorldTransforms) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the processor has AVX, checked on the line above.
        unsafe { update_all_avx(skeleton, pose, &mut world.matrices) };
        return;
    }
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

/// Every node's world matrix, two nodes at a time in 256-bit registers: each 128-bit lane holds
/// one node's column and does [`compose`]'s operations in its order (the broadcasts are in-lane
/// permutes), so the matrices are the same to the bit as the one-at-a-time loop's.
///
/// A group's two parents are loaded as two 256-bit halves each ([x y] columns and [z t]) and
/// rearranged to "column k of both parents" with four 128-bit-lane shuffles; the results go back
/// the same way. A group of one node (along a chain) uses [`compose`] instead.
///
/// # Safety
///
/// The processor must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn update_all_avx(skeleton: &Skeleton, pose: &Pose, world: &mut [Affine3A]) {
    use std::arch::x86_64::*;

    // The 16 bytes from a translation end inside the scale that follows it.
    const _: () =
        assert!(std::mem::offset_of!(Trs, translation) + 12 == std::mem::offset_of!(Trs, scale));
    const _: () = assert!(std::mem::size_of::<Affine3A>() == 64);

    let schedule = skeleton.fk_schedule();
    let n = skeleton.len();
    assert!(pose.locals.len() == n && world.len() == n);
    let out = world.as_mut_ptr() as *mut f32;
    let locals = pose.locals.as_ptr();
    // Results are stored in 256-bit halves, as a group loads its parents: a load that spans
    // several smaller stores still in flight cannot be forwarded from them and waits for them
    // to reach the cache.
    let store = |i: usize, m: Affine3A| {
        let at = out.add(16 * i);
        _mm256_storeu_ps(
            at,
            _mm256_set_m128(m.matrix3.y_axis.into(), m.matrix3.x_axis.into()),
        );
        _mm256_storeu_ps(
            at.add(8),
            _mm256_set_m128(m.translation.into(), m.matrix3.z_axis.into()),
        );
    };
    // SAFETY (for every `add` below): the schedule's indices are nodes of `skeleton` (see
    // `FkSchedule`), and `pose.locals` and `world` hold one entry per node (asserted above).
    for &r in schedule.roots() {
        let r = r as usize;
        store(r, (*locals.add(r)).to_affine());
    }

    /// `_MM_SHUFFLE`-style immediate: lane i of the result is lane `i` of the source.
    const fn sel(a: i32, b: i32, c: i32, d: i32) -> i32 {
        a | (b << 2) | (c << 4) | (d << 6)
    }
    const XXXX: i32 = sel(0, 0, 0, 0);
    const YYYY: i32 = sel(1, 1, 1, 1);
    const ZZZZ: i32 = sel(2, 2, 2, 2);
    const WWWW: i32 = sel(3, 3, 3, 3);
    const YYZZ: i32 = sel(1, 1, 2, 2);
    const YZZZ: i32 = sel(1, 2, 2, 2);
    const ZXYW: i32 = sel(2, 0, 1, 3);
    const YZXW: i32 = sel(1, 2, 0, 3);
    const ZZXW: i32 = sel(2, 2, 0, 3);
    const YXZW: i32 = sel(1, 0, 2, 3);
    // Blend masks, one bit per float: lanes 1 and 2, and lanes 0 and 2, of each 128-bit lane.
    const L12: i32 = 0x66;
    const L02: i32 = 0x55;
    // Three floats of a `Vec3`; the fourth lane is not read (and never used: only x, y and z
    // are broadcast).
    let xyz = _mm_set_epi32(0, -1, -1, -1);
    let one = _mm256_set1_ps(1.0);

    for g in schedule.groups() {
        if g.len == 1 {
            let (i, p) = (g.nodes[0] as usize, g.parents[0] as usize);
            // p is computed (an earlier group or a root) and is not i.
            store(
                i,
                compose(&*(out.add(16 * p) as *const Affine3A), &*locals.add(i)),
            );
            continue;
        }
        // The schedule's byte offsets: 64 · node (parent) in `world`, size_of::<Trs>() · node in
        // `pose.locals`.
        let (p0, p1) = (
            out.byte_add(g.at.parent_world[0]),
            out.byte_add(g.at.parent_world[1]),
        );
        // Column k of both parents in register k.
        let (a0, a1) = (_mm256_loadu_ps(p0), _mm256_loadu_ps(p1));
        let (b0, b1) = (_mm256_loadu_ps(p0.add(8)), _mm256_loadu_ps(p1.add(8)));
        let mx = _mm256_permute2f128_ps::<0x20>(a0, a1);
        let my = _mm256_permute2f128_ps::<0x31>(a0, a1);
        let mz = _mm256_permute2f128_ps::<0x20>(b0, b1);
        let mt = _mm256_permute2f128_ps::<0x31>(b0, b1);
        let (l0, l1) = (
            &*locals.byte_add(g.at.local[0]),
            &*locals.byte_add(g.at.local[1]),
        );
        // A `Quat` is 16-byte aligned.
        let quat = |l: &Trs| _mm_load_ps(&l.rotation as *const _ as *const f32);
        let vec3 = |v: &glam::Vec3| _mm_maskload_ps(v as *const _ as *const f32, xyz);
        let q = _mm256_set_m128(quat(l1), quat(l0));
        let s = _mm256_set_m128(vec3(&l1.scale), vec3(&l0.scale));
        // The translation and the scale's x: all of it data (asserted above), and only x, y and
        // z are broadcast.
        let vec3_and_next = |v: &glam::Vec3| _mm_loadu_ps(v as *const _ as *const f32);
        let t = _mm256_set_m128(
            vec3_and_next(&l1.translation),
            vec3_and_next(&l0.translation),
        );

        // `compose`, lane for lane.
        let two = _mm256_add_ps(q, q);
        let a = _mm256_mul_ps(_mm256_permute_ps::<XXXX>(q), two);
        let b = _mm256_mul_ps(_mm256_permute_ps::<YYZZ>(q), _mm256_permute_ps::<YZZZ>(two));
        let w = _mm256_mul_ps(_mm256_permute_ps::<WWWW>(q), two);
        // (b.x, a.x, a.x) + (b.z, b.z, b.x): b with lanes 1 and 2 replaced by a.x.
        let d1 = _mm256_blend_ps::<L12>(b, _mm256_permute_ps::<XXXX>(a));
        let d2 = _mm256_permute_ps::<ZZXW>(b);
        let diagonal = _mm256_mul_ps(_mm256_sub_ps(one, _mm256_add_ps(d1, d2)), s);
        // p = (a.y, b.y, a.z): b with lanes 0 and 2 replaced by a.y and a.z.
        let p = _mm256_blend_ps::<L02>(b, _mm256_permute_ps::<YXZW>(a));
        let sums = _mm256_mul_ps(_mm256_add_ps(p, _mm256_permute_ps::<ZXYW>(w)), s);
        let differences = _mm256_mul_ps(
            _mm256_sub_ps(_mm256_permute_ps::<ZXYW>(p), _mm256_permute_ps::<YZXW>(w)),
            s,
        );
        let column = |a: __m256, b: __m256, c: __m256| {
            _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(mx, a), _mm256_mul_ps(my, b)),
                _mm256_mul_ps(mz, c),
            )
        };
        let c0 = column(
            _mm256_permute_ps::<XXXX>(diagonal),
            _mm256_permute_ps::<XXXX>(sums),
            _mm256_permute_ps::<XXXX>(differences),
        );
        let c1 = column(
            _mm256_permute_ps::<YYYY>(differences),
            _mm256_permute_ps::<YYYY>(diagonal),
            _mm256_permute_ps::<YYYY>(sums),
        );
        let c2 = column(
            _mm256_permute_ps::<ZZZZ>(sums),
            _mm256_permute_ps::<ZZZZ>(differences),
            _mm256_permute_ps::<ZZZZ>(diagonal),
        );
        let ct = _mm256_add_ps(
            column(
                _mm256_permute_ps::<XXXX>(t),
                _mm256_permute_ps::<YYYY>(t),
                _mm256_permute_ps::<ZZZZ>(t),
            ),
            mt,
        );
        // Neither node is a parent in this group, so the loads above are not affected; a
        // repeated node gets the same value twice.
        let (o0, o1) = (out.byte_add(g.at.world[0]), out.byte_add(g.at.world[1]));
        _mm256_storeu_ps(o0, _mm256_permute2f128_ps::<0x20>(c0, c1));
        _mm256_storeu_ps(o1, _mm256_permute2f128_ps::<0x31>(c0, c1));
        _mm256_storeu_ps(o0.add(8), _mm256_permute2f128_ps::<0x20>(c2, ct));
        _mm256_storeu_ps(o1.add(8), _mm256_permute2f128_ps::<0x31>(c2, ct));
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

    /// A random pose of `s`: every rotation turned, translations moved, and per `case` unit,
    /// uniform, or non-uniform scales with a mirrored axis; case 3 also puts exact zeros,
    /// negative zeros and huge values in.
    fn random_pose(s: &Skeleton, rng: &mut crate::rng::SplitMix64, case: usize) -> Pose {
        let mut pose = Pose::rest(s);
        for (i, t) in pose.locals.iter_mut().enumerate() {
            let axis = Vec3::new(rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5);
            let turn = Quat::from_axis_angle(axis.normalize_or(Vec3::Y), 3.0 * rng.unit());
            t.rotation = (turn * t.rotation).normalize();
            t.translation += Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
            t.scale *= match case % 4 {
                0 => Vec3::ONE,
                1 => Vec3::splat(0.5 + rng.unit()),
                2 => Vec3::new(0.3 + rng.unit(), 0.5 + 2.0 * rng.unit(), -0.8),
                _ => Vec3::new(1e20 * rng.unit(), -0.0, 1.0 - 2.0 * rng.unit()),
            };
            if case % 4 == 3 && i % 3 == 0 {
                t.rotation = Quat::from_xyzw(0.0, -0.0, 0.0, 1.0);
                t.translation = Vec3::new(-0.0, 0.0, 1e30);
            }
        }
        pose
    }

    #[test]
    fn the_dispatched_fk_equals_the_portable_loop_to_the_bit() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
        let mut files: Vec<_> = ["corpus", "models"]
            .iter()
            .flat_map(|d| std::fs::read_dir(dir.join(d)).unwrap())
            .map(|e| e.unwrap().path())
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("glb" | "gltf")))
            .collect();
        files.sort();
        assert!(files.len() >= 18, "{files:?}");
        let mut rng = crate::rng::SplitMix64::new(9);
        for file in &files {
            let rig = crate::gltf_io::load(file).unwrap().rig;
            let s = &rig.skeleton;
            for case in 0..24 {
                let pose = random_pose(s, &mut rng, case);
                let mut dispatched = WorldTransforms::new(s);
                forward_kinematics(s, &pose, &mut dispatched);
                let mut portable = WorldTransforms::new(s);
                update_range_portable(s, &pose, &mut portable.matrices, 0..s.len());
                let mut sequential = WorldTransforms::new(s);
                update_range(s, &pose, &mut sequential.matrices, 0..s.len());
                for (i, (a, b)) in dispatched
                    .matrices
                    .iter()
                    .zip(&portable.matrices)
                    .enumerate()
                {
                    let at = format!("{} case {case} node {i}", file.display());
                    assert_eq!(bits(a), bits(b), "{at}");
                    assert_eq!(bits(a), bits(&sequential.matrices[i]), "{at}");
                }
            }
        }
    }

    #[test]
    fn the_grouped_fk_equals_the_portable_loop_on_wide_and_deep_trees() {
        // Fans (full groups), chains (groups of one), and forests, at several sizes.
        let mut rng = crate::rng::SplitMix64::new(31);
        for n in [1usize, 2, 3, 5, 8, 17, 64, 200] {
            for shape in 0..3 {
                let raw: Vec<RawNode> = (0..n)
                    .map(|i| RawNode {
                        name: format!("n{i}"),
                        children: (0..n)
                            .filter(|&c| {
                                c > i
                                    && match shape {
                                        0 => c == i + 1,
                                        1 => (c - 1) / 3 == i,
                                        _ => c % 7 != 0 && (c - 1) / 2 == i,
                                    }
                            })
                            .collect(),
                        rest: Trs::IDENTITY,
                    })
                    .collect();
                let s = Skeleton::build(&raw).unwrap();
                for case in 0..4 {
                    let pose = random_pose(&s, &mut rng, case);
                    let mut dispatched = WorldTransforms::new(&s);
                    forward_kinematics(&s, &pose, &mut dispatched);
                    let mut portable = WorldTransforms::new(&s);
                    update_range_portable(&s, &pose, &mut portable.matrices, 0..n);
                    let mut sequential = WorldTransforms::new(&s);
                    update_range(&s, &pose, &mut sequential.matrices, 0..n);
                    for (i, (a, b)) in dispatched
                        .matrices
                        .iter()
                        .zip(&portable.matrices)
                        .enumerate()
                    {
                        let at = format!("n {n} shape {shape} case {case} node {i}");
                        assert_eq!(bits(a), bits(b), "{at}");
                        assert_eq!(bits(a), bits(&sequential.matrices[i]), "{at}");
                    }
                }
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
