//! Spotting (`segmentation::spotting`): every occurrence of a 20-primitive template in one hour
//! of a generated session at 30 Hz (108,000 frames: sloppy performances with rests of 0.5-3 s
//! between them), and in two hours, which should take at most 2.2x as long.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::segmentation::spotting::{spot, SpotParams};
use hstmm::segmentation::{templates_from_cuts, SegmentationParams};

#[path = "../tests/common/synth.rs"]
#[allow(dead_code)]
mod synth;

fn kappa(m: &hstmm::Motion) -> Vec<f64> {
    (0..m.frame_count())
        .flat_map(|f| {
            let fr = m.frame(f);
            [fr[0] - fr[3], fr[1] - fr[4], fr[2] - fr[5]]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let fps = 30.0;
    let prims = synth::library(20, 3);
    let order: Vec<usize> = (0..20).collect();
    let template = synth::perform(&prims, &order, fps, synth::CLEAN, 1);
    let params = SegmentationParams::default();
    let sets = vec![
        templates_from_cuts(&kappa(&template.motion), 3, fps, &template.cuts, &params).unwrap(),
    ];
    let session = |frames: usize| {
        let mut performances = Vec::new();
        let mut total = 0;
        let mut seed = 10;
        while total < frames {
            let p = synth::perform(&prims, &order, fps, synth::SLOPPY, seed);
            total += p.motion.frame_count() + 60;
            performances.push(p);
            seed += 1;
        }
        let s = synth::session(&performances, &[], 0, (0.5, 3.0), 5);
        let k = kappa(&s.motion);
        k[..(frames * 3).min(k.len())].to_vec()
    };
    let hour = session(108_000);
    let two = session(216_000);
    let mut group = c.benchmark_group("spotting");
    group.sample_size(10);
    group.bench_function("spot_1h_30hz_20_primitives", |b| {
        b.iter(|| {
            spot(
                &sets,
                &hour,
                3,
                fps,
                &params,
                &SpotParams::default(),
                &|_| {},
            )
            .map(|s| s.occurrences.len())
            .unwrap_or(0)
        })
    });
    group.bench_function("spot_2h_30hz_20_primitives", |b| {
        b.iter(|| {
            spot(
                &sets,
                &two,
                3,
                fps,
                &params,
                &SpotParams::default(),
                &|_| {},
            )
            .map(|s| s.occurrences.len())
            .unwrap_or(0)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
