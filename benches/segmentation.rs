//! Segmentation (section 2.2) of a 35 s sequence against 20 templates, key features included:
//! eqs. 1-4 alone (`segment_35s_20_templates`) and with the refinement by whole trajectories
//! (`segment_refined_35s_20_templates`, what `hstmm segment` does), and with four template sets
//! learned from other sequences of a batch helping to find the primitives
//! (`segment_learned_35s_20_templates_4_sets`, what `hstmm segment --learn` does in its second
//! round).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::segmentation::{
    segment_sequence, segment_with_learned_templates, segment_with_templates, templates_from_cuts,
    SegmentationParams,
};

#[path = "../tests/common/synth.rs"]
#[allow(dead_code)]
mod synth;

fn kappa(m: &hstmm::Motion) -> Vec<f64> {
    // Hand relative to shoulder, as the tests use.
    (0..m.frame_count())
        .flat_map(|f| {
            let fr = m.frame(f);
            [fr[0] - fr[3], fr[1] - fr[4], fr[2] - fr[5]]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let fps = 120.0;
    let mut prims = synth::library(20, 3);
    for p in prims.iter_mut() {
        p.duration_s *= 1.4; // 20 primitives of about 1.7 s: a 35 s sequence
    }
    let order: Vec<usize> = (0..20).collect();
    let template = synth::perform(&prims, &order, fps, synth::CLEAN, 1);
    let seq = synth::perform(&prims, &order, fps, synth::SLOPPY, 2);
    let params = SegmentationParams::default();
    let templates =
        templates_from_cuts(&kappa(&template.motion), 3, fps, &template.cuts, &params).unwrap();
    let k = kappa(&seq.motion);
    eprintln!("sequence: {:.1} s", seq.motion.duration_s());
    c.bench_function("segment_35s_20_templates", |b| {
        b.iter(|| {
            segment_sequence(&templates, &k, 3, fps, &params)
                .map(|r| r.segments.len())
                .unwrap_or(0)
        })
    });
    let sets = vec![templates];
    c.bench_function("segment_refined_35s_20_templates", |b| {
        b.iter(|| {
            segment_with_templates(&sets, &k, 3, fps, &params)
                .map(|r| r.segments.len())
                .unwrap_or(0)
        })
    });
    // Four other sloppy performances, cut where the segmentation found them.
    let learned: Vec<_> = (3..7)
        .map(|seed| {
            let other = synth::perform(&prims, &order, fps, synth::SLOPPY, seed);
            let k = kappa(&other.motion);
            let found = segment_with_templates(&sets, &k, 3, fps, &params).unwrap();
            let cuts: Vec<(usize, usize)> =
                found.segments.iter().map(|s| (s.start, s.end)).collect();
            templates_from_cuts(&k, 3, fps, &cuts, &params).unwrap()
        })
        .collect();
    c.bench_function("segment_learned_35s_20_templates_4_sets", |b| {
        b.iter(|| {
            segment_with_learned_templates(&sets, &learned, &k, 3, fps, &params)
                .map(|r| r.segments.len())
                .unwrap_or(0)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
