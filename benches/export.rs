//! What writing a result costs: the glTF 2.0 export (`.glb`) of a 60 s skeleton at 30 fps
//! (22 joints, like the Bandai takes) and of the 41-marker demo walk at 120 Hz, each beside the
//! BVH or TRC text of the same motion measured in the same run.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::formats::{gltf, read_bytes, write_string, Format, ReadOptions};

/// A BVH of a chain body: a 6-channel root and `joints - 1` 3-channel joints in a tree of five
/// limbs, each frame's angles a smooth function of time.
fn skeleton_bvh(joints: usize, frames: usize) -> String {
    let mut text = String::from("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    let per_limb = (joints - 1) / 5;
    for limb in 0..5 {
        for k in 0..per_limb {
            text.push_str(&format!(
                "JOINT L{limb}J{k}\n{{\n\tOFFSET {} {} 0\n\tCHANNELS 3 Zrotation Xrotation Yrotation\n",
                limb as f64 * 3.0 - 6.0,
                if limb < 2 { -12.0 } else { 10.0 }
            ));
        }
        text.push_str("End Site\n{\n\tOFFSET 0 5 0\n}\n");
        for _ in 0..per_limb {
            text.push_str("}\n");
        }
    }
    text.push_str("}\nMOTION\n");
    let channels = 6 + 3 * 5 * per_limb;
    text.push_str(&format!("Frames: {frames}\nFrame Time: 0.0333333\n"));
    for f in 0..frames {
        let t = f as f64 / 30.0;
        let values: Vec<String> = (0..channels)
            .map(|c| match c {
                0 => format!("{:.4}", 100.0 * t),
                1 => format!("{:.4}", 90.0 + 2.0 * (6.0 * t).sin()),
                2 => "0".into(),
                _ => format!("{:.4}", 20.0 * (3.0 * t + c as f64).sin()),
            })
            .collect();
        text.push_str(&values.join(" "));
        text.push('\n');
    }
    text
}

fn bench(c: &mut Criterion) {
    let bvh = skeleton_bvh(21, 1800);
    let skeleton = read_bytes(
        bvh.as_bytes(),
        Format::Bvh,
        "body",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    let walk = hstmm::demo::walking::walking_sequence(hstmm::demo::walking::HAPPY)
        .unwrap()
        .motion;
    let mut group = c.benchmark_group("export");
    group.sample_size(20);
    group.bench_function("skeleton_60s_30fps_glb", |b| {
        b.iter(|| {
            gltf::glb(&gltf::document(&skeleton).unwrap())
                .unwrap()
                .len()
        })
    });
    group.bench_function("skeleton_60s_30fps_bvh_text", |b| {
        b.iter(|| write_string(&skeleton, Format::Bvh).unwrap().len())
    });
    group.bench_function("markers_demo_walk_glb", |b| {
        b.iter(|| gltf::glb(&gltf::document(&walk).unwrap()).unwrap().len())
    });
    group.bench_function("markers_demo_walk_trc_text", |b| {
        b.iter(|| write_string(&walk, Format::Trc).unwrap().len())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
