//! Analysis by synthesis (`hstmm::estimate`) on the large model, 7 prototypes x 20 primitives,
//! 30 s at 120 Hz, 41 points: the fit of all weights once the performance's fields are known,
//! a whole performance of 30 s (its correspondences with every primitive, then the fit), the same
//! with its automatic segmentation from one prototype's templates first, and the editor's whole
//! analysis: segmented with every prototype's templates, the best refined by synthesis.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::estimate::{
    estimate, fit_fields, performance_fields, segment_and_estimate, segment_performance,
    EstimateParams,
};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
use hstmm::segmentation::SegmentationParams;
use hstmm::Motion;

fn bench(c: &mut Criterion) {
    let built = hstmm::demo::large::large_morph().unwrap();
    let prototypes: Vec<Motion> = built.iter().map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().map(|b| b.cuts.clone()).collect();
    let params = HierarchyParams::default();
    let model = HierarchicalModel::build(&prototypes, &cuts, &params).unwrap();
    // A performance between the prototypes: the morph with a gradient of weights.
    let weights: Vec<Vec<f64>> = (0..20)
        .map(|l| {
            let mut w = vec![0.5 / 6.0; 7];
            w[l % 7] = 0.5;
            w
        })
        .collect();
    let order: Vec<usize> = (0..20).collect();
    let s = model.synthesize(&weights, &order).unwrap();
    let performance = model.to_motion(&s, "performance", &prototypes[0]).unwrap();
    let performance_cuts: Vec<(usize, usize)> =
        s.boundaries.windows(2).map(|w| (w[0], w[1])).collect();
    let options = EstimateParams::default();
    eprintln!(
        "performance: {:.1} s, {} frames",
        performance.duration_s(),
        performance.frame_count()
    );
    let fields =
        performance_fields(&model, &params, &performance, &performance_cuts, &options).unwrap();
    let mut group = c.benchmark_group("estimate_7x20_30s_41pts");
    group.sample_size(10);
    group.bench_function("fit_after_correspondence", |b| {
        b.iter(|| {
            fit_fields(&model, &fields, &options)
                .map(|e| e.residual)
                .unwrap_or(f64::NAN)
        })
    });
    group.bench_function("whole_performance_hand_cut", |b| {
        b.iter(|| {
            estimate(&model, &params, &performance, &performance_cuts, &options)
                .map(|e| e.residual)
                .unwrap_or(f64::NAN)
        })
    });
    let points = hstmm::editor::auto_segment::default_points(&prototypes[0]);
    let segmentation = SegmentationParams::default();
    // A benchmark of nothing would be worse than none.
    if let Err(e) = segment_performance(
        &prototypes[..1],
        &cuts[..1],
        &points,
        &performance,
        &segmentation,
    ) {
        panic!("segmentation of the performance failed: {e}");
    }
    group.bench_function(
        "whole_performance_segmented_by_prototype_0s_templates",
        |b| {
            b.iter(|| {
                let found = segment_performance(
                    &prototypes[..1],
                    &cuts[..1],
                    &points,
                    &performance,
                    &segmentation,
                );
                match found {
                    Ok(candidates) => {
                        estimate(&model, &params, &performance, &candidates[0].0, &options)
                            .map(|e| e.residual)
                            .unwrap_or(f64::NAN)
                    }
                    Err(_) => f64::NAN,
                }
            })
        },
    );
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(20));
    group.bench_function(
        "whole_performance_segmented_with_all_templates_and_refined",
        |b| {
            b.iter(|| {
                segment_and_estimate(
                    &model,
                    &params,
                    &prototypes,
                    &cuts,
                    &points,
                    hstmm::estimate::Performance::as_recorded(&performance),
                    &segmentation,
                    &options,
                )
                .map(|a| a.estimate.residual)
                .unwrap_or(f64::NAN)
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
