//! λ of eq. 6 is a pure number (the spatial term is measured against the prototypes' spatial
//! variance): on generated pairs with a known in-between (`common/warped_pairs.rs`) the default
//! λ gives the in-between within 1 % of the range, and the same motions in millimetres or metres,
//! or at a tenth or ten times the size, give the same morph.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::warped_pairs::{pair, range, rms, truth, Performer};
use hstmm::correspondence::DEFAULT_LAMBDA;
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams, Synthesis};

/// Every size and unit a motion may come in: metres, millimetres, a tenth, ten times, and
/// ten times in millimetres.
const SCALES: [f64; 5] = [1.0, 1000.0, 0.1, 10.0, 10_000.0];

fn model(pair: &[Performer; 2], scale: f64) -> HierarchicalModel {
    let motions = [pair[0].motion(100.0, scale), pair[1].motion(100.0, scale)];
    let cuts: Vec<Vec<(usize, usize)>> = motions
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    HierarchicalModel::build(&motions, &cuts, &HierarchyParams::default()).unwrap()
}

fn morph(model: &HierarchicalModel, w: f64) -> Synthesis {
    model.synthesize(&[vec![w, 1.0 - w]], &[0]).unwrap()
}

#[test]
fn the_default_lambda_gives_the_true_in_between_at_every_unit_and_size() {
    assert_eq!(
        HierarchyParams::default().correspondence.lambda,
        DEFAULT_LAMBDA
    );
    let mut worst: f64 = 0.0;
    for seed in 0..10 {
        let pair = pair(seed);
        for scale in SCALES {
            let model = model(&pair, scale);
            for w in [0.25, 0.5] {
                let s = morph(&model, w);
                let expected: Vec<f64> = truth(&pair, w, s.frames)
                    .iter()
                    .map(|v| v * scale)
                    .collect();
                let error = rms(&s.positions, &expected) / range(&expected);
                worst = worst.max(error);
                assert!(
                    error < 0.01,
                    "seed {seed}, scale {scale}, w {w}: {:.3} % of the range",
                    100.0 * error
                );
            }
        }
    }
    eprintln!("largest error: {:.3} % of the range", 100.0 * worst);
}

#[test]
fn units_and_size_do_not_change_the_correspondence() {
    let mut worst: f64 = 0.0;
    for seed in 0..10 {
        let pair = pair(seed);
        let base_model = model(&pair, 1.0);
        for scale in SCALES[1..].iter().copied() {
            let scaled = model(&pair, scale);
            for (a, b) in base_model.primitives.iter().zip(&scaled.primitives) {
                // The weight of τ² in the positions' units grows with the square of the size.
                let ratio = b.effective_lambda / (a.effective_lambda * scale * scale);
                assert!(
                    (ratio - 1.0).abs() < 1e-9,
                    "seed {seed}, scale {scale}: {ratio}"
                );
            }
            for w in [0.0, 0.25, 0.5, 1.0] {
                let (s0, s) = (morph(&base_model, w), morph(&scaled, w));
                assert_eq!(s0.frames, s.frames, "seed {seed}, scale {scale}, w {w}");
                let back: Vec<f64> = s.positions.iter().map(|v| v / scale).collect();
                let difference = rms(&back, &s0.positions) / range(&s0.positions);
                worst = worst.max(difference);
                assert!(
                    difference < 1e-6,
                    "seed {seed}, scale {scale}, w {w}: {difference:e} of the range"
                );
            }
        }
    }
    eprintln!("largest difference across units and sizes: {worst:e} of the range");
}

#[test]
fn unit_weights_still_reproduce_each_prototype_at_every_scale() {
    for seed in 0..4 {
        let pair = pair(seed);
        for scale in SCALES {
            let model = model(&pair, scale);
            for (k, w) in [(0usize, 1.0), (1, 0.0)] {
                let s = morph(&model, w);
                let proto = pair[k].motion(100.0, scale);
                assert_eq!(s.frames, proto.frame_count());
                let error = rms(&s.positions, proto.positions_m()) / range(proto.positions_m());
                assert!(
                    error < 1e-4,
                    "seed {seed}, scale {scale}, prototype {k}: {error:e} of the range"
                );
            }
        }
    }
}
