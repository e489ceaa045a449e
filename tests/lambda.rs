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
    use common::warped_pairs::{pair_of, Kind};
    let pairs = (0..4).flat_map(|seed| {
        [
            (seed, pair(seed)),
            (seed, pair_of(Kind::Tempo, seed)),
            (seed, pair_of(Kind::Style, seed)),
        ]
    });
    for (seed, pair) in pairs {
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

/// The worst RMS error of the 0.25 and 0.5 in-betweens over 10 seeds of `kind`, as a share of
/// the range, with `params`; and the worst difference of the same morphs made at a tenth and at
/// ten times the size (scaled back), as a share of the range.
fn worst_of_kind(kind: common::warped_pairs::Kind, params: &HierarchyParams) -> (f64, f64) {
    let (mut worst, mut across_sizes): (f64, f64) = (0.0, 0.0);
    for seed in 0..10 {
        let pair = common::warped_pairs::pair_of(kind, seed);
        let build = |scale: f64| {
            let motions = [pair[0].motion(100.0, scale), pair[1].motion(100.0, scale)];
            let cuts: Vec<Vec<(usize, usize)>> = motions
                .iter()
                .map(|m| vec![(0, m.frame_count() - 1)])
                .collect();
            HierarchicalModel::build(&motions, &cuts, params).unwrap()
        };
        let models = [build(1.0), build(0.1), build(10.0)];
        for w in [0.25, 0.5] {
            let s = morph(&models[0], w);
            let expected = truth(&pair, w, s.frames);
            worst = worst.max(rms(&s.positions, &expected) / range(&expected));
            for (model, scale) in models[1..].iter().zip([0.1, 10.0]) {
                let other = morph(model, w);
                assert_eq!(other.frames, s.frames);
                let back: Vec<f64> = other.positions.iter().map(|v| v / scale).collect();
                across_sizes = across_sizes.max(rms(&back, &s.positions) / range(&expected));
            }
        }
    }
    (worst, across_sizes)
}

/// Issue 38: pairs whose local tempo differs by up to 3:1, and pairs whose spatial styles are
/// half the movement's amplitude, both within 1 % of their true in-between at the default
/// settings; settings that are clearly worse on one kind (one pass of eq. 6 without the
/// displacement field, or a large λ) are told apart.
#[test]
fn one_default_serves_pairs_of_tempo_and_of_style() {
    use common::warped_pairs::Kind;
    let default = HierarchyParams::default();
    let (tempo, tempo_sizes) = worst_of_kind(Kind::Tempo, &default);
    let (style, style_sizes) = worst_of_kind(Kind::Style, &default);
    eprintln!(
        "default: tempo pairs {:.2} %, style pairs {:.2} % of the range at worst; x0.1 and x10 \
         agree within {:.1e} and {:.1e} of the range",
        100.0 * tempo,
        100.0 * style,
        tempo_sizes,
        style_sizes
    );
    // docs/core.md states 0.11 % (asserted with a 10 % margin) and 0.97 % (asserted at the
    // issue's goal, 1 %).
    assert!(tempo < 0.0012, "tempo pairs: {:.3} %", 100.0 * tempo);
    assert!(style < 0.01, "style pairs: {:.3} %", 100.0 * style);
    assert!(tempo_sizes < 1e-3 && style_sizes < 1e-3);
    let mut one_pass = default;
    one_pass.correspondence.displacement_passes = 0;
    let (style_one_pass, _) = worst_of_kind(Kind::Style, &one_pass);
    let mut stiff = default;
    stiff.correspondence.lambda = 100.0;
    let (tempo_stiff, _) = worst_of_kind(Kind::Tempo, &stiff);
    eprintln!(
        "without the displacement field: style pairs {:.2} %; λ = 100: tempo pairs {:.2} %",
        100.0 * style_one_pass,
        100.0 * tempo_stiff
    );
    assert!(
        style_one_pass > 2.0 * style,
        "{style_one_pass} against {style}"
    );
    assert!(tempo_stiff > 0.02, "{tempo_stiff}");
}
