//! Correspondence, reference, morphs and the hierarchical model (sections 2.3-2.4) on motions
//! with known answers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::synth;
use hstmm::correspondence::{correspond, CorrespondenceParams};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams, SegmentCache};
use hstmm::reference::build_reference;
use hstmm::Motion;
use proptest::prelude::*;

// `shape`: a 2-point figure tracing φ ∈ [0, 1] → R⁶ (the path of the λ pairs).
use common::warped_pairs::{invert, path as shape};

/// A motion tracing the shape along φ = warp(t / duration) at `fps`.
fn traced(duration_s: f64, fps: f64, warp: impl Fn(f64) -> f64) -> Motion {
    let frames = (duration_s * fps).round() as usize + 1;
    let mut pos = Vec::new();
    for f in 0..frames {
        pos.extend(shape(warp(f as f64 / (frames - 1) as f64)));
    }
    Motion::new("traced", fps, vec!["a".into(), "b".into()], pos, None).unwrap()
}

fn range_of(m: &Motion) -> f64 {
    let mut r: f64 = 0.0;
    for c in 0..m.point_count() * 3 {
        let v: Vec<f64> = (0..m.frame_count()).map(|f| m.frame(f)[c]).collect();
        r = r.max(
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min),
        );
    }
    r
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

fn whole(m: &Motion) -> Vec<(usize, usize)> {
    vec![(0, m.frame_count() - 1)]
}

/// Monotone warps with fixed ends.
fn warp_a(t: f64) -> f64 {
    t + 0.12 * (std::f64::consts::PI * t).sin()
}
fn warp_b(t: f64) -> f64 {
    t - 0.1 * (std::f64::consts::PI * t).sin() * (1.0 - 0.3 * t)
}

#[test]
fn unit_weights_reproduce_each_prototype_and_half_weights_average_duration() {
    let fps = 100.0;
    let a = traced(2.0, fps, warp_a);
    let b = traced(3.0, fps, warp_b);
    let model = HierarchicalModel::build(
        &[a.clone(), b.clone()],
        &[whole(&a), whole(&b)],
        &HierarchyParams::default(),
    )
    .unwrap();
    for (weights, proto) in [(vec![1.0, 0.0], &a), (vec![0.0, 1.0], &b)] {
        let s = model
            .synthesize(std::slice::from_ref(&weights), &[0])
            .unwrap();
        assert_eq!(s.frames, proto.frame_count(), "{weights:?}");
        let err = rms(&s.positions, proto.positions_m());
        eprintln!(
            "weights {weights:?}: rms {:.4} % of range",
            100.0 * err / range_of(proto)
        );
        assert!(
            err < 0.01 * range_of(proto),
            "{weights:?}: rms {err} vs range {}",
            range_of(proto)
        );
        assert!(s.guards.is_empty());
    }
    let half = model.synthesize(&[vec![0.5, 0.5]], &[0]).unwrap();
    let duration = (half.frames - 1) as f64 / fps;
    assert!((duration - 2.5).abs() <= 1.0 / fps, "{duration}");
}

/// Prototypes that are time warps of one shape: the half-way morph is the shape traced with
/// the average of the two time maps (as functions of the shape's parameter), over the mean
/// duration.
#[test]
fn recovers_the_in_between_of_known_time_warps() {
    let fps = 100.0;
    let a = traced(2.0, fps, warp_a);
    let b = traced(3.0, fps, warp_b);
    let params = HierarchyParams {
        correspondence: CorrespondenceParams {
            lambda: 0.0,
            ..CorrespondenceParams::default()
        },
        ..HierarchyParams::default()
    };
    let model = HierarchicalModel::build(&[a.clone(), b.clone()], &[whole(&a), whole(&b)], &params)
        .unwrap();
    for wa in [0.5, 0.25] {
        let s = model.synthesize(&[vec![wa, 1.0 - wa]], &[0]).unwrap();
        // Expected: at parameter φ, normalised time wa·a⁻¹(φ) + (1 − wa)·b⁻¹(φ).
        let n = s.frames;
        let time_of = |phi: f64| wa * invert(warp_a, phi) + (1.0 - wa) * invert(warp_b, phi);
        let mut expected = Vec::with_capacity(n * 6);
        for f in 0..n {
            let t = f as f64 / (n - 1) as f64;
            expected.extend(shape(invert(time_of, t)));
        }
        let m = model.to_motion(&s, "m", &a).unwrap();
        let err = rms(&s.positions, &expected);
        eprintln!(
            "in-between w = {wa}: rms {:.3} % of range",
            100.0 * err / range_of(&m)
        );
        assert!(
            err < 0.02 * range_of(&m),
            "w = {wa}: rms {err}, range {}",
            range_of(&m)
        );
        let duration = (n - 1) as f64 / fps;
        assert!((duration - (wa * 2.0 + (1.0 - wa) * 3.0)).abs() <= 1.0 / fps);
    }
}

/// Contiguous cuts of a performed sequence: primitive l from its start to the next one's start.
fn contiguous_cuts(p: &synth::Performed) -> Vec<(usize, usize)> {
    let mut cuts: Vec<(usize, usize)> = p.cuts.windows(2).map(|w| (w[0].0, w[1].0)).collect();
    cuts.push(*p.cuts.last().unwrap());
    cuts
}

#[test]
fn hierarchical_morph_reproduces_and_has_no_seams() {
    let fps = 120.0;
    let prims = synth::library(5, 7);
    let order: Vec<usize> = (0..5).collect();
    let a = synth::perform(&prims, &order, fps, synth::SLOPPY, 11);
    let b = synth::perform(&prims, &order, fps, synth::SLOPPY, 12);
    let c = synth::perform(&prims, &order, fps, synth::SLOPPY, 13);
    let cuts = [
        contiguous_cuts(&a),
        contiguous_cuts(&b),
        contiguous_cuts(&c),
    ];
    let motions = [a.motion.clone(), b.motion.clone(), c.motion.clone()];
    let model = HierarchicalModel::build(&motions, &cuts, &HierarchyParams::default()).unwrap();
    // (1, 0, 0) everywhere gives prototype a between its first and last cut.
    let s = model.synthesize(&[vec![1.0, 0.0, 0.0]], &order).unwrap();
    let (first, last) = (cuts[0][0].0, cuts[0][4].1);
    let expected = a.motion.slice(first, last + 1).unwrap();
    assert_eq!(s.frames, expected.frame_count());
    let err = rms(&s.positions, expected.positions_m());
    eprintln!(
        "hierarchical (1,0,0): rms {:.4} % of range",
        100.0 * err / range_of(&expected)
    );
    assert!(err < 0.01 * range_of(&expected), "rms {err}");

    // Different weights per primitive (a gradient from a to c, LC 2 of Fig. 4): no jump at a
    // boundary larger than the largest step inside the primitives.
    let weights: Vec<Vec<f64>> = (0..5)
        .map(|l| {
            vec![
                1.0 - l as f64 / 4.0,
                0.3 * (l % 2) as f64,
                l as f64 / 4.0 - 0.3 * (l % 2) as f64,
            ]
        })
        .collect();
    let s = model.synthesize(&weights, &order).unwrap();
    let dims = model.dims;
    let step = |f: usize| {
        rms(
            &s.positions[f * dims..(f + 1) * dims],
            &s.positions[(f + 1) * dims..(f + 2) * dims],
        )
    };
    let boundary_frames: Vec<usize> = s.boundaries[1..s.boundaries.len() - 1].to_vec();
    let inner = (0..s.frames - 1)
        .filter(|f| !boundary_frames.iter().any(|b| f + 1 == *b || f == b))
        .map(step)
        .fold(0.0, f64::max);
    let worst = boundary_frames
        .iter()
        .map(|&b| step(b - 1).max(step(b)))
        .fold(0.0, f64::max);
    eprintln!("largest step at a boundary {worst:.5}, inside primitives {inner:.5}");
    for &b in &boundary_frames {
        assert!(
            step(b - 1) <= inner && step(b) <= inner,
            "boundary {b}: {} / {} vs {inner}",
            step(b - 1),
            step(b)
        );
    }
    // Cuts in the middle of movements (not at rests) are seamless too.
    let shifted: Vec<Vec<(usize, usize)>> = cuts
        .iter()
        .map(|c| {
            c.iter()
                .enumerate()
                .map(|(l, &(s, e))| {
                    (
                        if l == 0 { s } else { s + 20 },
                        if l == 4 { e } else { e + 20 },
                    )
                })
                .collect()
        })
        .collect();
    let moving = HierarchicalModel::build(&motions, &shifted, &HierarchyParams::default()).unwrap();
    let s2 = moving.synthesize(&weights, &order).unwrap();
    let step2 = |f: usize| {
        rms(
            &s2.positions[f * dims..(f + 1) * dims],
            &s2.positions[(f + 1) * dims..(f + 2) * dims],
        )
    };
    let inner2 = (0..s2.frames - 1)
        .filter(|f| !s2.boundaries.iter().any(|b| f + 1 == *b || f == b))
        .map(step2)
        .fold(0.0, f64::max);
    for &b in &s2.boundaries[1..s2.boundaries.len() - 1] {
        assert!(
            step2(b - 1) <= inner2 && step2(b) <= inner2,
            "cut in motion, boundary {b}: {} / {} vs {inner2}",
            step2(b - 1),
            step2(b)
        );
    }
    // Reassembly in another order, with a repeat (the "IACR" of Fig. 12), stays continuous.
    let s = model.synthesize(&weights, &[0, 2, 1, 3, 3]).unwrap();
    for &b in &s.boundaries[1..s.boundaries.len() - 1] {
        let jump = rms(
            &s.positions[(b - 1) * dims..b * dims],
            &s.positions[b * dims..(b + 1) * dims],
        );
        assert!(
            jump <= inner * 1.5,
            "reassembled boundary {b}: {jump} vs {inner}"
        );
    }
}

#[test]
fn exaggeration_keeps_time_monotone_and_reports_the_guard() {
    let fps = 100.0;
    let a = traced(2.0, fps, warp_a);
    let b = traced(2.0, fps, warp_b);
    let model = HierarchicalModel::build(
        &[a.clone(), b.clone()],
        &[whole(&a), whole(&b)],
        &HierarchyParams::default(),
    )
    .unwrap();
    let s = model.synthesize(&[vec![-2.5, 3.5]], &[0]).unwrap();
    assert!(!s.guards.is_empty(), "weights this far out make time stop");
    for r in &s.reference_position {
        assert!(
            r.windows(2).all(|w| w[1] >= w[0]),
            "time never runs backwards"
        );
    }
    let mild = model.synthesize(&[vec![-0.3, 1.3]], &[0]).unwrap();
    assert!(mild.guards.is_empty());
    // Bad weights are errors, not panics.
    assert!(model.synthesize(&[vec![0.5]], &[0]).is_err());
    assert!(model.synthesize(&[vec![f64::NAN, 1.0]], &[0]).is_err());
    assert!(model.synthesize(&[vec![0.5, 0.5]], &[1]).is_err());
    assert!(model
        .synthesize(&[vec![0.5, 0.5], vec![0.5, 0.5]], &[0])
        .is_err());
}

#[test]
fn reference_does_not_depend_on_prototype_order() {
    let curves: Vec<Vec<f64>> = [warp_a as fn(f64) -> f64, warp_b, |t: f64| {
        t * t * (3.0 - 2.0 * t)
    }]
    .iter()
    .map(|w| (0..120).flat_map(|k| shape(w(k as f64 / 119.0))).collect())
    .collect();
    let params = CorrespondenceParams::default();
    let r1 = build_reference(&[&curves[0], &curves[1], &curves[2]], 6, 120, 2, &params).unwrap();
    let r2 = build_reference(&[&curves[2], &curves[0], &curves[1]], 6, 120, 2, &params).unwrap();
    assert!(rms(&r1.reference, &r2.reference) < 1e-9);
    // The time shifts average to (nearly) zero on the reference axis.
    let mean_shift: f64 = r1
        .correspondences
        .iter()
        .map(|c| c.temporal_shift().iter().map(|t| t.abs()).sum::<f64>() / 120.0)
        .sum::<f64>()
        / 3.0;
    let mean_of_shifts: f64 = (0..120)
        .map(|k| {
            r1.correspondences
                .iter()
                .map(|c| c.temporal_shift()[k])
                .sum::<f64>()
                .abs()
                / 3.0
        })
        .sum::<f64>()
        / 120.0;
    assert!(
        mean_of_shifts < 0.2 * mean_shift,
        "{mean_of_shifts} vs {mean_shift}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// t ↦ t + τ(t) is continuous, one-to-one and increasing, from 0 to 1, for any pair of
    /// monotone warps and any λ.
    #[test]
    fn time_map_is_increasing(k1 in -0.15..0.15f64, k2 in -0.15..0.15f64, lambda in 0.0..1.0f64, n in 20usize..150) {
        let a: Vec<f64> = (0..n).flat_map(|k| shape(k as f64 / (n - 1) as f64 + k1 * (std::f64::consts::PI * k as f64 / (n - 1) as f64).sin())).collect();
        let m = n + 17;
        let b: Vec<f64> = (0..m).flat_map(|k| shape(k as f64 / (m - 1) as f64 + k2 * (std::f64::consts::TAU * k as f64 / (m - 1) as f64).sin() / 2.0)).collect();
        let c = correspond(&a, &b, 6, &CorrespondenceParams { lambda, ..CorrespondenceParams::default() }).unwrap();
        prop_assert_eq!(c.time_map[0], 0.0);
        prop_assert!((c.time_map[n - 1] - 1.0).abs() < 1e-12);
        prop_assert!(c.time_map.windows(2).all(|w| w[1] > w[0]));
        // Continuity: no step of the map larger than max_step even steps of the prototype.
        prop_assert!(c.time_map.windows(2).all(|w| w[1] - w[0] <= 3.0 / (n - 1) as f64 + 1e-9));
    }
}

/// A weight change reblends only the segments it touches, and the result is exactly that of a
/// synthesis from scratch, through weight changes, order changes and repeats.
#[test]
fn the_segment_cache_changes_nothing_but_the_work() {
    let built = hstmm::demo::large::large_morph().unwrap();
    let prototypes: Vec<Motion> = built.iter().take(3).map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().take(3).map(|b| b.cuts.clone()).collect();
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    let primitives = model.primitives.len();
    let natural: Vec<usize> = (0..primitives).collect();
    let mut weights = vec![vec![1.0 / 3.0; 3]; primitives];
    let mut cache = SegmentCache::default();
    let first = model
        .synthesize_with(&weights, &natural, &mut cache)
        .unwrap();
    assert_eq!(first.blended_segments, primitives);
    assert_eq!(cache.len(), primitives);
    let again = model
        .synthesize_with(&weights, &natural, &mut cache)
        .unwrap();
    assert_eq!(again.blended_segments, 0, "nothing changed");
    assert_eq!(again.positions, first.positions);
    let mut steps: Vec<(Vec<Vec<f64>>, Vec<usize>)> = Vec::new();
    for k in [3, 0, primitives - 1, 7] {
        weights[k] = vec![0.7, 0.2, 0.1];
        steps.push((weights.clone(), natural.clone()));
    }
    let mut reordered = natural.clone();
    reordered.swap(2, 5);
    reordered.push(4);
    steps.push((weights.clone(), reordered.clone()));
    weights[5] = vec![1.2, -0.1, -0.1];
    steps.push((weights.clone(), reordered));
    steps.push((weights.clone(), natural.clone()));
    for (n, (w, order)) in steps.iter().enumerate() {
        let cached = model.synthesize_with(w, order, &mut cache).unwrap();
        let fresh = model.synthesize(w, order).unwrap();
        assert_eq!(cached.positions, fresh.positions, "step {n}");
        assert_eq!(cached.boundaries, fresh.boundaries, "step {n}");
        assert_eq!(cached.guards, fresh.guards, "step {n}");
        assert_eq!(
            cached.reference_position, fresh.reference_position,
            "step {n}"
        );
        if n < 4 {
            // One primitive's weights: it and its neighbours.
            assert!(
                cached.blended_segments <= 3,
                "step {n}: {}",
                cached.blended_segments
            );
        }
    }
}

/// The walking demo's marker figures morphed with rigid edges kept: the edges that stay within
/// 5 % in every prototype (heel-toe, knee-thigh marker, ...) stretch by up to about 20 % in the
/// plain position morph and within 1 % with them kept; unit weights still give a prototype back
/// within 1 mm.
#[test]
fn rigid_edges_of_a_marker_figure_stay_rigid() {
    use hstmm::finish::Finishing;
    let built = hstmm::demo::Demo::Walking.prototypes().unwrap();
    let prototypes: Vec<Motion> = built.iter().map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().map(|b| b.cuts.clone()).collect();
    let prepared = hstmm::align::prepare(prototypes.clone(), hstmm::align::AlignMode::Auto);
    let model =
        HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default()).unwrap();
    let finishing = Finishing::build(&prepared, &model, true).with_rigid_edges(&prepared);
    let order: Vec<usize> = (0..model.primitives.len()).collect();
    let finish = |w: Vec<f64>| {
        let weights = vec![w; order.len()];
        let s = model.synthesize(&weights, &order).unwrap();
        finishing
            .finish(&model, s, &weights, &order, &prepared.motions[0], None)
            .unwrap()
    };
    let half = finish(vec![0.5, 0.25, 0.25]);
    let report = half.rigid_edges.unwrap();
    eprintln!("{report:?}");
    assert!(report.edges >= 20, "{report:?}");
    assert!(report.worst_before_pct > 5.0, "{report:?}");
    assert!(report.worst_after_pct < 1.0, "{report:?}");
    let back = finish(vec![0.0, 1.0, 0.0]);
    let worst = common::max_position_difference(&back.motion, &prototypes[1]);
    assert!(worst < 1e-3, "{worst} m");
}

/// Eq. 9 blends each primitive's duration, and each is made to the nearest whole frame; a half
/// and half blend of prototypes whose primitives differ by an odd number of frames ties in
/// every primitive, and the ties go alternately up and down, so the result ends where the
/// blended durations add up to, within half a frame, at any rate (five primitives of 33 and 34
/// frames last 167.5 frames: 168, not 5 × 34 = 170, as when every tie rounded up).
#[test]
fn the_blended_timing_does_not_drift_with_the_number_of_primitives() {
    for fps in [30.0, 120.0] {
        let scale = fps / 30.0;
        let a = traced(5.0 * 33.0 / 30.0, fps, warp_a);
        let b = traced(5.0 * 34.0 / 30.0, fps, warp_b);
        let cuts = |m: &Motion| -> Vec<(usize, usize)> {
            let n = m.frame_count() - 1;
            (0..5).map(|k| (k * n / 5, (k + 1) * n / 5)).collect()
        };
        let model = HierarchicalModel::build(
            &[a.clone(), b.clone()],
            &[cuts(&a), cuts(&b)],
            &HierarchyParams::default(),
        )
        .unwrap();
        let order: Vec<usize> = (0..5).collect();
        let s = model.synthesize(&[vec![0.5, 0.5]], &order).unwrap();
        let blended_frames = 0.5 * (5.0 * 33.0 + 5.0 * 34.0) * scale;
        assert!(
            (s.frames as f64 - 1.0 - blended_frames).abs() <= 0.5,
            "{fps} fps: {} frames for {blended_frames} blended",
            s.frames
        );
        // Every boundary within half a frame of its blended time.
        for (k, &b) in s.boundaries.iter().enumerate().take(5) {
            let at = 0.5 * (33.0 + 34.0) * scale * k as f64;
            assert!(
                (b as f64 - at).abs() <= 0.5,
                "{fps} fps: boundary {k} at {b}, {at} blended"
            );
        }
        // Unit weights still give a prototype's own frames.
        let one = model.synthesize(&[vec![1.0, 0.0]], &order).unwrap();
        assert_eq!(one.frames, a.frame_count());
        // No segment's length depends on another one's weights: a drag of the first primitive
        // leaves the others' lengths (and their cached blends) as they were.
        let mut dragged = vec![vec![0.5, 0.5]; 5];
        dragged[0] = vec![0.3, 0.7];
        let d = model.synthesize(&dragged, &order).unwrap();
        let lengths = |b: &[usize]| b.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>();
        assert_eq!(lengths(&d.boundaries)[1..], lengths(&s.boundaries)[1..]);
    }
}

/// Ties that a segment of whole frames separates: half and half of cycles of 33 and 34, 33 and
/// 35, then 34 and 33 frames is 33.5, 34 and 33.5. Rounding every tie by its place in the order
/// (down at even places) made both 33 and the result a frame short; rounding the segments' ends
/// keeps every boundary within half a frame of its blended time.
#[test]
fn ties_apart_keep_the_blended_timing() {
    let fps = 30.0;
    let a = traced(100.0 / fps, fps, warp_a);
    let b = traced(102.0 / fps, fps, warp_b);
    let model = HierarchicalModel::build(
        &[a, b],
        &[
            vec![(0, 33), (33, 66), (66, 100)],
            vec![(0, 34), (34, 69), (69, 102)],
        ],
        &HierarchyParams::default(),
    )
    .unwrap();
    let s = model.synthesize(&[vec![0.5, 0.5]], &[0, 1, 2]).unwrap();
    for (k, at) in [0.0, 33.5, 67.5, 101.0].into_iter().enumerate() {
        let b = s.boundaries[k] as f64;
        assert!(
            (b - at).abs() <= 0.5,
            "boundary {k} at {b}, {at} blended: {:?}",
            s.boundaries
        );
    }
}
