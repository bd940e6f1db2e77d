//! BVH benchmarks: reading the CMU take 01_01 (2 MB, 31 joints, 2752 frames), FK of all its
//! frames, converting all frames to model poses, and writing them back.
//!
//! Run with `cargo bench --bench bvh`. Budget (issue 12): retargeting a 2 000-frame BVH onto a
//! 60-joint rig takes under 0.5 s in all, so reading and FK must be a small part of that.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use rigpose::bvh::{self, BvhWorld, WriteOptions};
use rigpose::Pose;

fn take() -> (String, &'static Path) {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/bvh/01_01.bvh"
    ));
    (std::fs::read_to_string(path).unwrap(), path)
}

fn benches(c: &mut Criterion) {
    let (text, path) = take();
    let b = bvh::parse(&text, path).unwrap().bvh;
    let mut group = c.benchmark_group("bvh 01_01 (31 joints, 2752 frames)");
    group.sample_size(20);
    group.bench_function("parse", |bench| {
        bench.iter(|| bvh::parse(black_box(&text), path).unwrap())
    });
    group.bench_function("fk all frames", |bench| {
        let mut world = BvhWorld::default();
        bench.iter(|| {
            for f in 0..b.frame_count() {
                b.world_into(f, &mut world).unwrap();
                black_box(&world);
            }
        })
    });
    let s = b.to_skeleton();
    group.bench_function("model poses all frames", |bench| {
        let mut pose = Pose::from_locals(Vec::new());
        bench.iter(|| {
            for f in 0..b.frame_count() {
                b.pose_into(&s, f, &mut pose).unwrap();
                black_box(&pose);
            }
        })
    });
    let poses: Vec<Pose> = (0..b.frame_count())
        .map(|f| b.pose(&s, f).unwrap())
        .collect();
    group.bench_function("write all frames (with its read-back check)", |bench| {
        bench.iter(|| {
            bvh::write(
                &s.skeleton,
                &s.joint_nodes,
                black_box(&poses),
                b.frame_time(),
                &WriteOptions::default(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(bvh_benches, benches);
criterion_main!(bvh_benches);
