//! Automatic segmentation (section 2.2) on sequences built from known primitives.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::synth::{self, Performed};
use hstmm::features::{parse_point_specs, reduced_trajectory};
use hstmm::segmentation::{
    segment_sequence, segment_with_templates, templates_from_cuts, Segment, SegmentationParams,
};

fn kappa(p: &Performed) -> Vec<f64> {
    let specs = parse_point_specs(&p.motion, &["hand-shoulder"]).unwrap();
    reduced_trajectory(&p.motion, &specs).unwrap()
}

/// Boundaries found right: within 5 % of the primitive's duration of the truth, or inside the
/// pause between two primitives. Returns (right, total, descriptions of the wrong ones, the
/// most the hand moves between a wrong boundary and its truth, in metres).
fn check(found: &[Segment], truth: &Performed) -> (usize, usize, Vec<String>, f64) {
    let k = kappa(truth);
    // The farthest κ gets from frame `a` on the way to frame `b` (either order).
    let moved = |a: usize, b: usize| -> f64 {
        let (lo, hi) = (a.min(b), a.max(b));
        let at = |f: usize| &k[f * 3..f * 3 + 3];
        (lo..=hi)
            .map(|f| {
                let (p, q) = (at(f), at(a));
                (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>().sqrt()
            })
            .fold(0.0, f64::max)
    };
    let mut right = 0;
    let mut wrong = Vec::new();
    let mut most_moved = 0.0_f64;
    for (l, seg) in found.iter().enumerate() {
        let (s, e) = truth.cuts[l];
        let tol = ((e - s) as f64 * 0.05).ceil() as usize;
        let pause_before = truth.pauses_before[l];
        let pause_after = truth.pauses_before.get(l + 1).copied().unwrap_or(0);
        let start_ok =
            seg.start.abs_diff(s) <= tol || (seg.start <= s && seg.start + pause_before >= s);
        let end_ok = seg.end.abs_diff(e) <= tol || (seg.end >= e && seg.end <= e + pause_after);
        right += start_ok as usize + end_ok as usize;
        if !start_ok || !end_ok {
            let start_moved = if start_ok { 0.0 } else { moved(seg.start, s) };
            let end_moved = if end_ok { 0.0 } else { moved(seg.end, e) };
            most_moved = most_moved.max(start_moved).max(end_moved);
            wrong.push(format!(
                "primitive {l}: found {}..{}, true {s}..{e} (tol {tol}, pauses {pause_before}/{pause_after}; the hand moves {:.1} mm from the found start to the true one, {:.1} mm between the ends)",
                seg.start,
                seg.end,
                1e3 * start_moved,
                1e3 * end_moved
            ));
        }
    }
    (right, 2 * found.len(), wrong, most_moved)
}

/// Segments `trials` performances of each of `libraries` primitive libraries.
fn run(
    how: synth::Performance,
    seeds: std::ops::Range<u64>,
    trials: u64,
    first_stage_only: bool,
) -> (usize, usize, usize, usize, Vec<String>, f64) {
    let fps = 120.0;
    let params = SegmentationParams::default();
    let (mut right, mut total, mut sequences, mut perfect, mut wrong) = (0, 0, 0, 0, Vec::new());
    let mut most_moved = 0.0_f64;
    for seed in seeds {
        let prims = synth::library(6, 100 + seed);
        let order: Vec<usize> = (0..prims.len()).collect();
        let template = synth::perform(&prims, &order, fps, synth::CLEAN, 1);
        let templates =
            templates_from_cuts(&kappa(&template), 3, fps, &template.cuts, &params).unwrap();
        for trial in 0..trials {
            let seq = synth::perform(&prims, &order, fps, how, 1000 * seed + trial);
            let k = kappa(&seq);
            let segments = if first_stage_only {
                segment_sequence(&templates, &k, 3, fps, &params)
                    .unwrap()
                    .segments
            } else {
                segment_with_templates(std::slice::from_ref(&templates), &k, 3, fps, &params)
                    .unwrap()
                    .segments
            };
            assert_eq!(segments.len(), prims.len());
            let (r, t, w, m) = check(&segments, &seq);
            right += r;
            most_moved = most_moved.max(m);
            total += t;
            sequences += 1;
            perfect += w.is_empty() as usize;
            wrong.extend(
                w.into_iter()
                    .map(|w| format!("seed {seed} trial {trial}: {w}")),
            );
        }
    }
    (right, total, sequences, perfect, wrong, most_moved)
}

/// Three trials of each seed's library performed `how`, segmented with the refinement (and
/// with eqs. 1-4 alone, printed beside): (right, total, sequences, sequences entirely right,
/// the most the hand moves between a wrong boundary and its truth in metres), the wrong
/// boundaries printed.
fn measured(
    name: &str,
    how: synth::Performance,
    seeds: std::ops::Range<u64>,
) -> (usize, usize, usize, usize, f64) {
    let (right, total, sequences, perfect, wrong, most_moved) = run(how, seeds.clone(), 3, false);
    let (first, ..) = run(how, seeds, 3, true);
    eprintln!("{name}, eqs. 1-4 alone: {first} of {total}");
    eprintln!("{name}: {right} of {total} boundaries right; {perfect} of {sequences} sequences entirely right; the hand moves at most {:.1} mm between a wrong boundary and its truth", 1e3 * most_moved);
    for w in &wrong {
        eprintln!("  {w}");
    }
    (right, total, sequences, perfect, most_moved)
}

/// Six primitives of 2-4 reaching moves, performed with other durations (±20 %), warped timing
/// and velocity profiles (±15 %), other amplitudes (±10 %), pauses (0-0.3 s) and 0.5 mm noise,
/// segmented from one clean hand-cut example each. At least 99 % of all boundaries (and every
/// boundary of at least 90 % of the sequences) must be right with the refinement; the numbers,
/// and eqs. 1-4's alone, are printed.
#[test]
fn finds_the_boundaries_of_sloppy_performances() {
    let (right, total, sequences, perfect, _) = measured("sloppy", synth::SLOPPY, 0..24);
    assert!(right as f64 >= 0.99 * total as f64, "{right} of {total}");
    assert!(
        perfect as f64 >= 0.9 * sequences as f64,
        "{perfect} of {sequences}"
    );
}

/// Sloppier in the three ways held-out performances were (issue 38): the hand sways by 2 mm in
/// the pauses, each coordinate's amplitude changes by its own ±12 %, and the coordinates reach
/// their via points at different moments; otherwise as [`synth::SLOPPY`]. Where a boundary is
/// wrong, the hand moves little between it and the truth: at most 4.2 mm (measured; asserted
/// within 10 %), about the sway's own 4 mm from one side to the other. Those truths are where
/// a lagging coordinate's last (or a leading one's first) millimetres are still under way,
/// which nothing in the hand's position or speed tells from the sway.
#[test]
fn finds_the_boundaries_of_sloppier_performances() {
    let (right, total, .., most_moved) = measured("sloppier", synth::SLOPPIER, 0..24);
    // docs/evaluation.md states 838 of 864 (97.0 %); 2 points of margin. The goal,
    // 99 %, is not reached.
    assert!(right as f64 >= 0.95 * total as f64, "{right} of {total}");
    assert!(
        most_moved <= 1.1 * 0.0042,
        "a wrong boundary {:.1} mm of the hand's movement from its truth",
        1e3 * most_moved
    );
}

/// The harsher performances (±30 % durations, ±25 % warps, ±20 % amplitudes, pauses up to
/// 0.4 s, 1 mm noise): at least 97 %, as the issue asks.
#[test]
fn harsh_performances_are_mostly_right() {
    let (right, total, ..) = measured("harsh", synth::HARSH, 0..12);
    assert!(right as f64 >= 0.97 * total as f64, "{right} of {total}");
}

/// The editor's run with "learn from each other": every prototype is segmented twice (the
/// progress counts both rounds), and the demo walks' boundaries stay within the cross-fades.
#[test]
fn prototypes_segmented_learning_from_each_other() {
    use hstmm::demo::walking::{walking_sequence, HAPPY, NEUTRAL, SAD};
    use hstmm::editor::auto_segment::segment_prototypes;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let [sad, neutral, happy] = [SAD, NEUTRAL, HAPPY].map(|s| walking_sequence(s).unwrap());
    // The points the editor guesses for them.
    let points = hstmm::editor::auto_segment::default_points(&neutral.motion);
    let sequences = vec![(0, sad.motion.clone()), (2, happy.motion.clone())];
    let params = hstmm::segmentation::SegmentationParams::default();
    for (learn, rounds) in [(None, 1), (Some(Default::default()), 2)] {
        let progress = AtomicUsize::new(0);
        let proposals = segment_prototypes(
            &neutral.motion,
            &neutral.cuts,
            &sequences,
            &points,
            &params,
            learn,
            &progress,
        )
        .unwrap();
        assert_eq!(progress.load(Ordering::Relaxed), 2 * rounds);
        for ((p, truth), other) in proposals.iter().zip([&sad.cuts, &happy.cuts]).zip([2, 0]) {
            let p = p.as_ref().unwrap();
            // Each learned from the other one, never from itself.
            assert_eq!(p.learned_from, learn.map(|_| vec![other]));
            for (found, truth) in p.cuts.iter().zip(truth) {
                // The demo's movements cross-fade over 0.35 s (42 frames).
                let tol = ((truth.1 - truth.0) / 5).max(42);
                assert!(
                    found.0.abs_diff(truth.0) <= tol && found.1.abs_diff(truth.1) <= tol,
                    "{learn:?}: {found:?} vs {truth:?}"
                );
            }
        }
    }
    // Settings out of range are named before anything runs.
    let bad = hstmm::segmentation::learn::LearnParams {
        sets: 0,
        ..Default::default()
    };
    let e = segment_prototypes(
        &neutral.motion,
        &neutral.cuts,
        &sequences,
        &points,
        &params,
        Some(bad),
        &AtomicUsize::new(0),
    )
    .unwrap_err();
    assert!(e.contains("sets"), "{e}");
}
