//! The built-in demos (generated in code): plausible human movement with known primitives, and
//! the whole pipeline (segment, morph, retarget) running on them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use hstmm::demo::{handwriting, kata, walking};
use hstmm::features::{parse_point_specs, reduced_trajectory};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
use hstmm::segmentation::{segment_sequence, templates_from_cuts, SegmentationParams};
use hstmm::Motion;

fn column(m: &Motion, name: &str, axis: usize) -> Vec<f64> {
    let p = m.point_index(name).unwrap();
    (0..m.frame_count())
        .map(|f| m.position(f, p).unwrap()[axis])
        .collect()
}

fn range(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
}

fn check_body(m: &Motion) {
    assert_eq!(m.point_count(), 41);
    let head = column(m, "LFHD", 1);
    let toe = column(m, "LTOE", 1);
    for f in 0..m.frame_count() {
        assert!(
            head[f] > 1.45 && head[f] < 1.9,
            "{}: frame {f}: head at {} m",
            m.name,
            head[f]
        );
        assert!(
            toe[f] > -0.05 && toe[f] < 0.5,
            "{}: frame {f}: toe at {} m",
            m.name,
            toe[f]
        );
    }
    // Rigid segments stay rigid: the shank markers keep their distance.
    let (k, a) = (
        m.point_index("RKNE").unwrap(),
        m.point_index("RANK").unwrap(),
    );
    let d = |f: usize| {
        let (p, q) = (m.position(f, k).unwrap(), m.position(f, a).unwrap());
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    for f in 0..m.frame_count() {
        assert!((d(f) - d(0)).abs() < 1e-9);
    }
}

#[test]
fn walking_styles_are_human_and_differ_as_the_paper_says() {
    let styles = [walking::SAD, walking::NEUTRAL, walking::HAPPY];
    let built: Vec<_> = styles
        .iter()
        .map(|s| walking::walking_sequence(*s).unwrap())
        .collect();
    for b in &built {
        check_body(&b.motion);
        assert_eq!(b.names, ["walk", "wave", "turn", "walk back"]);
        assert_eq!(b.cuts.last().unwrap().1, b.motion.frame_count() - 1);
    }
    // Speed of the first walk, head height, arm swing: sad < neutral < happy (head: sad lowest).
    let speed = |b: &hstmm::demo::Built| {
        let x = column(&b.motion, "LASI", 0);
        let (s, e) = b.cuts[0];
        (x[e] - x[s]).abs() / ((e - s) as f64 / b.motion.fps())
    };
    let swing = |b: &hstmm::demo::Built| {
        let (s, e) = b.cuts[0];
        let fin = column(&b.motion, "LFIN", 0);
        let c7 = column(&b.motion, "C7", 0);
        range(&(s..e).map(|f| fin[f] - c7[f]).collect::<Vec<_>>())
    };
    let nod = |b: &hstmm::demo::Built| {
        let (s, e) = b.cuts[0];
        let front = column(&b.motion, "LFHD", 1);
        let back = column(&b.motion, "LBHD", 1);
        (s..e).map(|f| back[f] - front[f]).sum::<f64>() / (e - s) as f64
    };
    assert!(speed(&built[0]) < speed(&built[1]) && speed(&built[1]) < speed(&built[2]));
    assert!(swing(&built[0]) < swing(&built[1]) && swing(&built[1]) < swing(&built[2]));
    assert!(
        nod(&built[0]) > nod(&built[1]) && nod(&built[1]) > nod(&built[2]),
        "the sad head hangs"
    );
    // The three styles morph primitive by primitive, seamlessly.
    let motions: Vec<Motion> = built.iter().map(|b| b.motion.clone()).collect();
    let cuts: Vec<Vec<(usize, usize)>> = built.iter().map(|b| b.cuts.clone()).collect();
    let model = HierarchicalModel::build(&motions, &cuts, &HierarchyParams::default()).unwrap();
    let s = model
        .synthesize(&[vec![0.5, 0.0, 0.5]], &[0, 1, 2, 3])
        .unwrap();
    let d = (s.frames - 1) as f64 / 120.0;
    assert!(d > motions[2].duration_s() && d < motions[0].duration_s());
}

#[test]
fn kata_skill_levels_differ() {
    let built: Vec<_> = [kata::BEGINNER, kata::INTERMEDIATE, kata::EXPERT]
        .iter()
        .map(|s| kata::kata_sequence(*s).unwrap())
        .collect();
    for b in &built {
        check_body(&b.motion);
        assert_eq!(b.cuts.len(), 6);
    }
    assert!(
        built[0].motion.duration_s() > built[1].motion.duration_s()
            && built[1].motion.duration_s() > built[2].motion.duration_s()
    );
    // Experts stand deeper.
    let lowest = |b: &hstmm::demo::Built| {
        column(&b.motion, "LASI", 1)
            .iter()
            .cloned()
            .fold(f64::MAX, f64::min)
    };
    assert!(lowest(&built[2]) < lowest(&built[0]));
}

#[test]
fn demo_walks_are_segmented_from_another_style() {
    let template = walking::walking_sequence(walking::NEUTRAL).unwrap();
    let kappa = |m: &Motion| {
        let specs = parse_point_specs(m, &["RFIN-RSHO", "LFIN-LSHO", "LASI"]).unwrap();
        reduced_trajectory(m, &specs).unwrap()
    };
    let params = SegmentationParams::default();
    let templates =
        templates_from_cuts(&kappa(&template.motion), 9, 120.0, &template.cuts, &params).unwrap();
    for style in [walking::SAD, walking::HAPPY] {
        let seq = walking::walking_sequence(style).unwrap();
        let r = segment_sequence(&templates, &kappa(&seq.motion), 9, 120.0, &params).unwrap();
        eprintln!(
            "{}: found {:?}, true {:?}",
            style.name,
            r.segments
                .iter()
                .map(|s| (s.start, s.end))
                .collect::<Vec<_>>(),
            seq.cuts
        );
        for (found, truth) in r.segments.iter().zip(&seq.cuts) {
            // Demo movements cross-fade over 0.35 s (42 frames): a boundary inside the fade, or
            // within 20 % of the primitive, is right.
            let tol = ((truth.1 - truth.0) / 5).max(42);
            assert!(
                found.start.abs_diff(truth.0) <= tol && found.end.abs_diff(truth.1) <= tol,
                "{}: {found:?} vs {truth:?}",
                style.name
            );
        }
    }
}

#[test]
fn icar_is_written_by_two_hands_and_the_arm_follows() {
    let a = handwriting::icar(handwriting::WRITER_A).unwrap();
    let b = handwriting::icar(handwriting::WRITER_B).unwrap();
    assert_eq!(a.names, ["I", "C", "A", "R"]);
    for w in [&a, &b] {
        let m = &w.motion;
        assert_eq!(m.point_count(), 10);
        let pen = m.pen_down().unwrap();
        assert!(pen.iter().filter(|d| **d).count() > m.frame_count() / 2);
        // The pen slows in curves: speed and curvature are negatively correlated while writing.
        let (x, y) = (column(m, "RFIN", 0), column(m, "RFIN", 1));
        let mut pairs = Vec::new();
        for f in 2..m.frame_count() - 2 {
            if !(pen[f - 2] && pen[f + 2]) {
                continue;
            }
            let v = ((x[f + 1] - x[f - 1]).powi(2) + (y[f + 1] - y[f - 1]).powi(2)).sqrt();
            let (ax, ay) = (
                x[f + 1] - 2.0 * x[f] + x[f - 1],
                y[f + 1] - 2.0 * y[f] + y[f - 1],
            );
            if v > 1e-6 {
                pairs.push((
                    v,
                    (ax * (y[f + 1] - y[f - 1]) - ay * (x[f + 1] - x[f - 1])).abs() / v.powi(3),
                ));
            }
        }
        let n = pairs.len() as f64;
        let (mv, mc) = (
            pairs.iter().map(|p| p.0).sum::<f64>() / n,
            pairs.iter().map(|p| p.1.min(1e4).ln_1p()).sum::<f64>() / n,
        );
        let cov: f64 = pairs
            .iter()
            .map(|p| (p.0 - mv) * (p.1.min(1e4).ln_1p() - mc))
            .sum::<f64>()
            / n;
        assert!(cov < 0.0, "{}: speed and curvature covary {cov}", m.name);
    }
    // Writer A writes faster and slanted.
    assert!(a.motion.duration_s() < b.motion.duration_s());
    // Morph the writers letter by letter and let the arm write it with the writer's posture.
    let model = HierarchicalModel::build(
        &[a.motion.clone(), b.motion.clone()],
        &[a.cuts.clone(), b.cuts.clone()],
        &HierarchyParams::default(),
    )
    .unwrap();
    let s = model.synthesize(&[vec![0.5, 0.5]], &[0, 1, 2, 3]).unwrap();
    let m = model.to_motion(&s, "icar_mix", &a.motion).unwrap();
    let track = |name: &str| -> Vec<glam::DVec3> {
        let p = m.point_index(name).unwrap();
        (0..m.frame_count())
            .map(|f| glam::DVec3::from_array(m.position(f, p).unwrap()))
            .collect()
    };
    let markers = hstmm::robot::ArmMarkers {
        left_shoulder: track("LSHO"),
        right_shoulder: track("RSHO"),
        elbow: track("RELB"),
        hand: None,
    };
    let r = hstmm::robot::retarget(
        &track("RFIN"),
        Some(&markers),
        &hstmm::robot::RetargetParams::default(),
    )
    .unwrap();
    assert!(r.unreachable.is_empty() && r.limits_ok);
    assert!(r.position_error_m.iter().all(|e| *e < 1e-6));
}
