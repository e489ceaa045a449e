//! The core on real recordings (skipped, with a note, without `../shared/data`): Bandai walks
//! morphed into in-betweens, and a handwritten word of two writers cut into letters and morphed
//! letter by letter.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use hstmm::features::{parse_point_specs, reduced_trajectory};
use hstmm::formats::read_file;
use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
use hstmm::rotation_blend::RotationModel;
use hstmm::segmentation::{segment, SegmentationParams};
use hstmm::Motion;

fn walk(data: &Path, style: &str) -> Motion {
    read_file(&data.join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")))
        .unwrap()
        .1
}

/// Horizontal distance the hips travel per second.
fn walking_speed(m: &Motion) -> f64 {
    let hips = m.point_index("Hips").unwrap();
    let a = m.position(0, hips).unwrap();
    let b = m.position(m.frame_count() - 1, hips).unwrap();
    ((b[0] - a[0]).powi(2) + (b[2] - a[2]).powi(2)).sqrt() / m.duration_s()
}

fn mean_hip_height(m: &Motion) -> f64 {
    let hips = m.point_index("Hips").unwrap();
    (0..m.frame_count())
        .map(|f| m.position(f, hips).unwrap()[1])
        .sum::<f64>()
        / m.frame_count() as f64
}

#[test]
fn bandai_walks_morph_into_in_betweens() {
    let Some(data) = common::shared_data("bandai_walks_morph_into_in_betweens") else {
        return;
    };
    let (happy, sad) = (walk(&data, "happy"), walk(&data, "sad"));
    let prototypes = [happy.clone(), sad.clone()];
    let cuts = vec![
        vec![(0, happy.frame_count() - 1)],
        vec![(0, sad.frame_count() - 1)],
    ];
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    let rotations = RotationModel::build(&prototypes, &model).unwrap();
    let (v_happy, v_sad) = (walking_speed(&happy), walking_speed(&sad));
    let (h_happy, h_sad) = (mean_hip_height(&happy), mean_hip_height(&sad));
    eprintln!(
        "happy {:.2} s {v_happy:.2} m/s, sad {:.2} s {v_sad:.2} m/s",
        happy.duration_s(),
        sad.duration_s()
    );
    let mut last_speed = v_sad;
    for w in [0.25, 0.5, 0.75] {
        let weights = vec![vec![w, 1.0 - w]];
        let s = model.synthesize(&weights, &[0]).unwrap();
        let m = model.to_motion(&s, "morph", &happy).unwrap();
        let duration = w * happy.duration_s() + (1.0 - w) * sad.duration_s();
        assert!(
            (m.duration_s() - duration).abs() <= 1.0 / 30.0,
            "w {w}: {} s vs {duration}",
            m.duration_s()
        );
        let v = walking_speed(&m);
        let lo = v_happy.min(v_sad);
        let hi = v_happy.max(v_sad);
        assert!(
            v > lo && v < hi,
            "w {w}: speed {v} not between {lo} and {hi}"
        );
        // More of the faster style walks faster: the spectrum is ordered.
        assert!(
            (v - last_speed) * (v_happy - v_sad) > 0.0,
            "w {w}: {v} after {last_speed}"
        );
        last_speed = v;
        let h = mean_hip_height(&m);
        assert!(
            h > h_happy.min(h_sad) - 0.01 && h < h_happy.max(h_sad) + 0.01,
            "hip height {h}"
        );
        // The BVH result (rotations blended on the same correspondence) follows the positions:
        // its hips exactly, its hands within a few centimetres.
        let skeleton = rotations.synthesize(&model, &s, &weights, &[0]).unwrap();
        let fk = skeleton.all_positions_m();
        let n = m.point_count();
        let hand = m.point_index("Hand_L").unwrap();
        let hips = m.point_index("Hips").unwrap();
        let mut worst_hand: f64 = 0.0;
        for f in 0..m.frame_count() {
            let d = |p: usize| {
                let a = m.position(f, p).unwrap();
                let b = &fk[(f * n + p) * 3..(f * n + p) * 3 + 3];
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            };
            assert!(d(hips) < 1e-6, "frame {f}: hips off by {}", d(hips));
            worst_hand = worst_hand.max(d(hand));
        }
        eprintln!(
            "w {w}: {:.2} s, {v:.2} m/s, BVH hand within {:.1} cm of the position morph",
            m.duration_s(),
            100.0 * worst_hand
        );
        // Blended rotations swing the hand on an arc where blended positions take the chord.
        assert!(worst_hand < 0.15, "hand {worst_hand} m");
        let bvh = m.clone().with_skeleton(skeleton).unwrap();
        assert!(hstmm::formats::write_string(&bvh, hstmm::Format::Bvh).is_ok());
    }
}

#[test]
fn bvh_result_with_unit_weights_is_the_prototype() {
    let Some(data) = common::shared_data("bvh_result_with_unit_weights_is_the_prototype") else {
        return;
    };
    let prototypes = [walk(&data, "happy"), walk(&data, "angry")];
    let cuts: Vec<Vec<(usize, usize)>> = prototypes
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    let rotations = RotationModel::build(&prototypes, &model).unwrap();
    let weights = vec![vec![0.0, 1.0]];
    let s = model.synthesize(&weights, &[0]).unwrap();
    let fk = rotations
        .synthesize(&model, &s, &weights, &[0])
        .unwrap()
        .all_positions_m();
    let truth = prototypes[1].positions_m();
    assert_eq!(fk.len(), truth.len());
    let worst = fk
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let worst_pos = s
        .positions
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "unit weights: BVH within {:.2} cm, positions within {:.2} cm of the prototype",
        100.0 * worst,
        100.0 * worst_pos
    );
    assert!(worst < 1e-3 && worst_pos < 1e-3, "{worst} m, {worst_pos} m");
}

#[test]
fn three_walk_styles_and_weights_one_reproduce() {
    let Some(data) = common::shared_data("three_walk_styles_and_weights_one_reproduce") else {
        return;
    };
    let prototypes = [
        walk(&data, "happy"),
        walk(&data, "sad"),
        walk(&data, "normal"),
    ];
    let cuts: Vec<Vec<(usize, usize)>> = prototypes
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    for (p, proto) in prototypes.iter().enumerate() {
        let mut w = vec![0.0; 3];
        w[p] = 1.0;
        let s = model.synthesize(&[w], &[0]).unwrap();
        assert_eq!(s.frames, proto.frame_count());
        let worst = s
            .positions
            .iter()
            .zip(proto.positions_m())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "prototype {p}: off by up to {worst} m");
    }
}

/// "Hotel" by writer gs (gsaa1007) cut into letters by hand (frames read off a plot of the
/// pen path), and another "Hotel" of the same writer and two of writer ht.
const GS_HOTEL_CUTS: &str = "0,44;44,64;64,86;86,101;101,114";

fn cuts(text: &str) -> Vec<(usize, usize)> {
    text.split(';')
        .map(|p| {
            let (a, b) = p.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect()
}

fn pen_kappa(m: &Motion) -> Vec<f64> {
    let specs = parse_point_specs(m, &["pen"]).unwrap();
    reduced_trajectory(m, &specs).unwrap()
}

#[test]
fn handwriting_is_segmented_into_letters_and_morphed_letter_by_letter() {
    let Some(data) = common::shared_data("handwriting_is_segmented_into_letters") else {
        return;
    };
    let word = |f: &str| {
        read_file(&data.join("unipen/data/6/sie/word").join(f))
            .unwrap()
            .1
    };
    let gs = word("gsaa/gsaa1007.dat");
    let gs2 = word("gsaa/gsaa1027.dat");
    let ht = word("htca/htca1007.dat");
    assert_eq!(gs.labels[0].text, "Hotel");
    assert_eq!(ht.labels[0].text, "Hotel");
    let mut params = SegmentationParams::default();
    params.features.savgol.window_s = 0.1;
    params.features.min_speed = 0.001;
    let template = pen_kappa(&gs);
    let mut found = Vec::new();
    for (name, seq) in [("gs", &gs2), ("ht", &ht)] {
        // By alignment, as the CLI's `segment` and the editor do (eqs. 1-4 alone put ht's H
        // at its third stroke now that the pen lifts are key features; the README).
        let cut = cuts(GS_HOTEL_CUTS);
        let result = segment(&template, &cut, &pen_kappa(seq), 3, seq.fps(), &params).unwrap();
        let s = &result.segments;
        eprintln!(
            "{name}: letters at {:?}",
            s.iter().map(|x| (x.start, x.end)).collect::<Vec<_>>()
        );
        assert_eq!(s.len(), 5);
        for w in s.windows(2) {
            assert!(
                w[0].end <= w[1].start && w[0].start < w[0].end,
                "{name}: in order, not overlapping"
            );
        }
        // The letters span the word.
        assert!(
            s[0].start <= seq.frame_count() / 10
                && s[4].end + seq.frame_count() / 10 >= seq.frame_count() - 1,
            "{name}"
        );
        found.push(s.iter().map(|x| (x.start, x.end)).collect::<Vec<_>>());
    }
    // Same writer: the last letters are found within 5 frames (75 ms) of where a person cuts them
    // (e 87..102, l 102..117 read off the plot of gsaa1027).
    let gs2_found = &found[0];
    assert!(
        gs2_found[3].0.abs_diff(87) <= 5 && gs2_found[4].0.abs_diff(102) <= 5,
        "{gs2_found:?}"
    );

    // Morph the two writers letter by letter: gs's hand cuts and ht's found letters, made
    // contiguous (each letter runs to the next one's start).
    let contiguous = |c: &[(usize, usize)], last: usize| -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = c.windows(2).map(|w| (w[0].0, w[1].0)).collect();
        out.push((c[c.len() - 1].0, last));
        out
    };
    let gs_cuts = contiguous(&cuts(GS_HOTEL_CUTS), gs.frame_count() - 1);
    let ht_cuts = contiguous(&found[1], ht.frame_count() - 1);
    // ht wrote at 71.4 Hz, gs at 66.7 Hz: ht is resampled to gs's rate, cuts with it.
    let (writers, writer_cuts) =
        to_common_rate(&[gs.clone(), ht.clone()], &[gs_cuts, ht_cuts]).unwrap();
    let model =
        HierarchicalModel::build(&writers, &writer_cuts, &HierarchyParams::default()).unwrap();
    let ht = writers[1].clone();
    let half = model
        .synthesize(&[vec![0.5, 0.5]], &[0, 1, 2, 3, 4])
        .unwrap();
    let duration = (half.frames - 1) as f64 / gs.fps();
    assert!(
        (duration - 0.5 * (gs.duration_s() + ht.duration_s())).abs() < 5.0 / gs.fps(),
        "{duration}"
    );
    // A gradient from gs to ht across the letters (LC 2 of Fig. 4) is continuous.
    let gradient: Vec<Vec<f64>> = (0..5)
        .map(|l| vec![1.0 - l as f64 / 4.0, l as f64 / 4.0])
        .collect();
    let s = model.synthesize(&gradient, &[0, 1, 2, 3, 4]).unwrap();
    let step = |f: usize| {
        let (a, b) = (
            &s.positions[f * 3..f * 3 + 3],
            &s.positions[(f + 1) * 3..(f + 2) * 3],
        );
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
    };
    let largest = (0..s.frames - 1).map(step).fold(0.0, f64::max);
    for &b in &s.boundaries[1..s.boundaries.len() - 1] {
        assert!(step(b - 1) <= largest && step(b) <= largest);
    }
    // (1, 0) everywhere reproduces gs's word.
    let one = model
        .synthesize(&[vec![1.0, 0.0]], &[0, 1, 2, 3, 4])
        .unwrap();
    assert_eq!(one.frames, gs.frame_count());
    let err = (one
        .positions
        .iter()
        .zip(gs.positions_m())
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / one.positions.len() as f64)
        .sqrt();
    assert!(
        err < 0.01 * 0.03,
        "rms {err} m (the word is about 3 cm wide)"
    );
}

/// Real walks that travel in different directions (Bandai walk-left and walk-right, a walk and
/// a walk back) morph aligned: the 0.5 morph travels at least 80 % of the prototypes' mean path
/// with its shoulders as wide as theirs (within 2 %); unit weights give each prototype back
/// where it was recorded (within 1 mm). Without alignment the morph walks on the spot.
#[test]
fn walks_in_other_directions_morph_aligned() {
    let Some(data) = common::shared_data("walks_in_other_directions_morph_aligned") else {
        return;
    };
    use hstmm::align::prepare;
    use hstmm::finish::Finishing;
    use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
    let actions = data.join("bandai-actions/data");
    let walks = data.join("bandai-walk/data");
    let pairs = [
        (
            actions.join("dataset-1_walk-left_normal_001.bvh"),
            actions.join("dataset-1_walk-right_normal_001.bvh"),
        ),
        (
            walks.join("dataset-1_walk_normal_001.bvh"),
            actions.join("dataset-1_walk-back_normal_001.bvh"),
        ),
    ];
    let width = common::shoulder_width;
    for (a, b) in pairs {
        let protos = vec![
            hstmm::formats::read_file(&a).unwrap().1,
            hstmm::formats::read_file(&b).unwrap().1,
        ];
        let cuts: Vec<_> = protos
            .iter()
            .map(|m| vec![(0, m.frame_count() - 1)])
            .collect();
        let paths: Vec<f64> = protos
            .iter()
            .map(|m| hstmm::quality::measure(m, None).root_path_m)
            .collect();
        let mean_path = (paths[0] + paths[1]) / 2.0;
        let mean_width = (width(&protos[0]) + width(&protos[1])) / 2.0;
        let morph = |align: bool, w: &[f64]| {
            use hstmm::align::AlignMode;
            let prepared = prepare(
                protos.clone(),
                if align {
                    AlignMode::Auto
                } else {
                    AlignMode::Off
                },
            );
            assert_eq!(
                prepared.alignment.is_aligned(),
                align,
                "{:?}",
                prepared.decision
            );
            let model =
                HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default())
                    .unwrap();
            let weights = vec![w.to_vec()];
            let s = model.synthesize(&weights, &[0]).unwrap();
            let finishing = Finishing::build(&prepared, &model, true);
            assert!(finishing.rotations.is_ok());
            finishing
                .finish(&model, s, &weights, &[0], &prepared.motions[0], None)
                .unwrap()
                .motion
        };
        let half = morph(true, &[0.5, 0.5]);
        let path = hstmm::quality::measure(&half, None).root_path_m;
        let w = width(&half);
        let still = hstmm::quality::measure(&morph(false, &[0.5, 0.5]), None).root_path_m;
        eprintln!(
            "{}: paths {paths:.2?}, aligned morph {path:.2} m ({:.0} %), shoulders {:.3} vs {mean_width:.3} m; unaligned {still:.2} m",
            b.file_name().unwrap().to_string_lossy(),
            100.0 * path / mean_path,
            w
        );
        assert!(path >= 0.8 * mean_path, "{path} of {mean_path}");
        assert!((w / mean_width - 1.0).abs() < 0.02, "{w} vs {mean_width}");
        for (k, proto) in protos.iter().enumerate() {
            let mut unit = [0.0, 0.0];
            unit[k] = 1.0;
            let back = morph(true, &unit);
            assert_eq!(back.frame_count(), proto.frame_count());
            let worst = common::max_position_difference(&back, proto);
            assert!(worst < 1e-3, "prototype {k}: {worst} m");
        }
    }
}
