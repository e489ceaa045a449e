//! What a weight-slider drag costs on a hierarchical morph (section 2.4) of 7 prototypes, 20
//! primitives, 30 s at 120 Hz, 41 points, after one weight changed: the whole morph from
//! scratch, and with the segment cache the editor keeps (the moved primitive and its neighbours
//! blended again, the rest copied).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams, SegmentCache};
use hstmm::Motion;

fn bench(c: &mut Criterion) {
    let built = hstmm::demo::large::large_morph().unwrap();
    let prototypes: Vec<Motion> = built.iter().map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().map(|b| b.cuts.clone()).collect();
    let start = std::time::Instant::now();
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    eprintln!(
        "model build (correspondences, done when cuts change): {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let order: Vec<usize> = (0..20).collect();
    let mut weights: Vec<Vec<f64>> = vec![vec![1.0 / 7.0; 7]; 20];
    let mut k = 0usize;
    // One slider moved: primitive k's weight of prototype 0 up, the rest rescaled.
    let mut move_slider = move |weights: &mut Vec<Vec<f64>>| {
        k = (k + 1) % 20;
        let w = &mut weights[k];
        w[0] = if w[0] > 0.5 { 0.1 } else { 0.6 };
        let rest = (1.0 - w[0]) / 6.0;
        for v in w.iter_mut().skip(1) {
            *v = rest;
        }
    };
    c.bench_function("hierarchical_morph_7x20_30s_41pts", |b| {
        b.iter(|| {
            move_slider(&mut weights);
            model
                .synthesize(&weights, &order)
                .map(|s| s.frames)
                .unwrap_or(0)
        })
    });
    cached_synthesis(
        c,
        "hierarchical_morph_7x20_30s_41pts_segment_cache",
        &model,
        &order,
        &mut weights,
        &mut move_slider,
    );
}

/// A weight change synthesised with the segment cache the editor keeps.
fn cached_synthesis(
    c: &mut Criterion,
    name: &str,
    model: &HierarchicalModel,
    order: &[usize],
    weights: &mut Vec<Vec<f64>>,
    move_slider: &mut dyn FnMut(&mut Vec<Vec<f64>>),
) {
    let mut cache = SegmentCache::default();
    c.bench_function(name, |b| {
        b.iter(|| {
            move_slider(weights);
            model
                .synthesize_with(weights, order, &mut cache)
                .map(|s| s.frames)
                .unwrap_or(0)
        })
    });
}

/// What finishing a result adds to a weight change (`hstmm::finish`: per-frame placement and
/// planted feet with leg IK) on the walking demo: 3 prototypes, 4 primitives, about 11 s at
/// 120 Hz, 41 markers, against the cached synthesis alone.
fn finish(c: &mut Criterion) {
    use hstmm::demo::Demo;
    let built = Demo::Walking.prototypes().unwrap();
    let prototypes: Vec<Motion> = built.iter().map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().map(|b| b.cuts.clone()).collect();
    let prepared = hstmm::align::prepare(prototypes, hstmm::align::AlignMode::Auto);
    let model =
        HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default()).unwrap();
    let finishing = hstmm::finish::Finishing::build(&prepared, &model, true);
    assert!(finishing.contacts.is_ok());
    let order: Vec<usize> = (0..model.primitives.len()).collect();
    let mut weights = vec![vec![1.0 / 3.0; 3]; order.len()];
    let mut k = 0usize;
    let mut move_slider = move |weights: &mut Vec<Vec<f64>>| {
        k = (k + 1) % weights.len();
        let w = &mut weights[k];
        w[0] = if w[0] > 0.5 { 0.2 } else { 0.6 };
        w[1] = (1.0 - w[0]) / 2.0;
        w[2] = w[1];
    };
    cached_synthesis(
        c,
        "walking_demo_weight_change_synthesis",
        &model,
        &order,
        &mut weights,
        &mut move_slider,
    );
    let mut cache = SegmentCache::default();
    c.bench_function("walking_demo_weight_change_synthesis_and_finish", |b| {
        b.iter(|| {
            move_slider(&mut weights);
            let s = model.synthesize_with(&weights, &order, &mut cache).unwrap();
            finishing
                .finish(&model, s, &weights, &order, &prepared.motions[0], None)
                .map(|f| f.motion.frame_count())
                .unwrap_or(0)
        })
    });
}

criterion_group!(benches, bench, finish);
criterion_main!(benches);
