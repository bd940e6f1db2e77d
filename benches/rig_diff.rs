//! Rig diff benchmark: `diff_rigs` of two versions of a ~51k-vertex rig under 20 random poses
//! (structure, weights, and both rigs skinned in every pose), and the random poses themselves.
//!
//! Run with `cargo bench --bench rig_diff`. The sample humanoid's primitives are repeated seven
//! times (51 478 skinned vertices); B hands a tenth of every vertex's first weight to its second
//! joint, so weights and posed surfaces differ. Target (issue 13): `rigpose diff-rig` of two
//! 60-joint 50k-vertex rigs with 20 poses under 1 s (the whole process; `tools/perf/run.sh`).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use rigpose::{diff_rigs, random_pose_pairs, Rig, RigDiffOptions};

fn big_rig() -> Rig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/humanoid.glb");
    let mut rig = rigpose::load(&path).unwrap().rig;
    for mesh in &mut rig.meshes {
        let once = mesh.primitives.clone();
        for _ in 1..7 {
            mesh.primitives.extend(once.iter().cloned());
        }
    }
    rig
}

fn bench_rig_diff(c: &mut Criterion) {
    let a = big_rig();
    let mut b = a.clone();
    for prim in b.meshes.iter_mut().flat_map(|m| &mut m.primitives) {
        if let Some(infl) = &mut prim.influences {
            for ws in &mut infl.sets[0].weights {
                let moved = ws[0] * 0.1;
                ws[0] -= moved;
                ws[1] += moved;
            }
        }
    }
    let o = RigDiffOptions::default();
    let poses = random_pose_pairs(&a, &b, &o, 20, 1).unwrap();
    let d = diff_rigs(&a, &b, &o, &poses).unwrap();
    assert!(d.weights.vertices > 50_000 && d.weights.changed > 0);
    c.bench_function("rig_diff/51k_vertices_20_poses", |bench| {
        bench.iter(|| black_box(diff_rigs(&a, &b, &o, &poses).unwrap()))
    });
    c.bench_function("rig_diff/random_pose_pairs_20", |bench| {
        bench.iter(|| black_box(random_pose_pairs(&a, &b, &o, 20, 1).unwrap()))
    });
}

criterion_group!(benches, bench_rig_diff);
criterion_main!(benches);
