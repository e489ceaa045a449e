//! Morphs of real walks with the feet planted (issue 12): Bandai walks of the 15 styles in pairs,
//! and walks that travel in other directions, morphed 0.5/0.5 with the result finished as the
//! editor and the CLI finish it (rigid skeleton, contacts, placement). Skipped, with a note,
//! without `../shared/data`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use hstmm::align::prepare;
use hstmm::finish::{Finished, Finishing};
use hstmm::formats::read_file;
use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
use hstmm::quality::{measure, Quality};
use hstmm::Motion;

/// Two takes to blend.
type Pair = (PathBuf, PathBuf);

/// The pairs: styles of one walk, and walks to the left and to the right.
fn pairs(data: &Path) -> Vec<(PathBuf, PathBuf)> {
    let walk = |s: &str| data.join(format!("bandai-walk/data/dataset-1_walk_{s}_001.bvh"));
    let action = |s: &str| data.join(format!("bandai-actions/data/dataset-1_{s}_001.bvh"));
    let mut out: Vec<(PathBuf, PathBuf)> = [
        ("happy", "sad"),
        ("active", "tired"),
        ("normal", "proud"),
        ("feminine", "masculinity"),
        ("old", "childish"),
        ("giant", "not-confident"),
        ("angry", "musical"),
    ]
    .iter()
    .map(|(a, b)| (walk(a), walk(b)))
    .collect();
    // Walk and walk back are not: an 8 m walk with a turn and 1.2 m back, whose 0.5 morph
    // has no foot low and slow for 0.1 s (also without contacts).
    out.push((action("walk-left_normal"), action("walk-right_normal")));
    out
}

/// Each prototype cut into `pieces` primitives of equal length.
fn even_cuts(protos: &[Motion], pieces: usize) -> Vec<Vec<(usize, usize)>> {
    protos
        .iter()
        .map(|m| {
            let n = m.frame_count();
            (0..pieces)
                .map(|k| (k * (n - 1) / pieces, (k + 1) * (n - 1) / pieces))
                .collect()
        })
        .collect()
}

/// The finished morph of `protos` with `weights` (one list per primitive) in their order.
fn morph(
    protos: &[Motion],
    cuts: &[Vec<(usize, usize)>],
    weights: &[Vec<f64>],
    contacts: bool,
) -> Finished {
    let (protos, cuts) = to_common_rate(protos, cuts).unwrap();
    let prepared = prepare(protos, hstmm::align::AlignMode::Auto);
    let model =
        HierarchicalModel::build(&prepared.motions, &cuts, &HierarchyParams::default()).unwrap();
    let order: Vec<usize> = (0..model.primitives.len()).collect();
    let s = model.synthesize(weights, &order).unwrap();
    let finishing = Finishing::build(&prepared, &model, contacts);
    assert!(
        finishing.contacts.is_ok() == contacts,
        "{:?}",
        finishing.contacts
    );
    finishing
        .finish(&model, s, weights, &order, &prepared.motions[0], None)
        .unwrap()
}

fn floor_of(protos: &[Motion]) -> f64 {
    protos
        .iter()
        .map(|p| hstmm::contacts::detect(p, &hstmm::contacts::foot_points(p)).1)
        .fold(f64::INFINITY, f64::min)
}

/// The largest frame-to-frame step of any point inside the segments, and across the
/// boundaries.
fn steps(m: &Motion, boundaries: &[usize]) -> (f64, f64) {
    let (mut inside, mut across) = (0.0f64, 0.0f64);
    for f in 1..m.frame_count() {
        let step = (0..m.point_count())
            .map(|p| {
                let (a, b) = (m.position(f - 1, p).unwrap(), m.position(f, p).unwrap());
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        // A boundary frame is shared: the steps into and out of it are the joins.
        if boundaries[1..boundaries.len() - 1]
            .iter()
            .any(|&b| f == b || f == b + 1)
        {
            across = across.max(step);
        } else {
            inside = inside.max(step);
        }
    }
    (inside, across)
}

/// In 0.5 morphs of real walks, whole and cut into three primitives with other weights each,
/// feet skate at most 1.2 × the prototypes' mean skate and go at most 0.5 cm under their floor;
/// bones keep their lengths within 0.1 %; the joins are no larger than the steps inside.
/// Contacts off, the same morphs skate more. The figures docs/cli.md states (worst 1.02 with
/// contacts; without, median 1.12 and worst 2.42) are asserted within 10 %.
#[test]
fn real_walk_morphs_keep_their_feet_planted() {
    let Some(data) = common::shared_data("real_walk_morphs_keep_their_feet_planted") else {
        return;
    };
    let mut worst_ratio = 0.0f64;
    let mut ratios_off = Vec::new();
    for (a, b) in pairs(&data) {
        let protos = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
        let own: Vec<Quality> = protos.iter().map(|p| measure(p, None)).collect();
        let mean_skate = own.iter().map(|q| q.skate_mean_cm_s.unwrap()).sum::<f64>() / 2.0;
        let floor = floor_of(&protos);
        let name = format!(
            "{} + {}",
            a.file_stem().unwrap().to_string_lossy(),
            b.file_stem().unwrap().to_string_lossy()
        );
        let cases = [
            ("whole", even_cuts(&protos, 1), vec![vec![0.5, 0.5]]),
            (
                "3 primitives",
                even_cuts(&protos, 3),
                vec![vec![0.2, 0.8], vec![0.5, 0.5], vec![0.8, 0.2]],
            ),
        ];
        for (what, cuts, weights) in cases {
            let on = morph(&protos, &cuts, &weights, true);
            let off = morph(&protos, &cuts, &weights, false);
            let (q_on, q_off) = (
                measure(&on.motion, Some(floor)),
                measure(&off.motion, Some(floor)),
            );
            let ratio = q_on.skate_mean_cm_s.unwrap() / mean_skate;
            eprintln!(
                "{name} ({what}): skate {:.2} cm/s = {ratio:.2} × prototypes' {mean_skate:.2} (off {:.2}), under the floor {:.2} cm (off {:.2}), bones {:.1e} %",
                q_on.skate_mean_cm_s.unwrap(),
                q_off.skate_mean_cm_s.unwrap(),
                q_on.floor_penetration_cm.unwrap(),
                q_off.floor_penetration_cm.unwrap(),
                q_on.bone_length_change_pct.unwrap(),
            );
            worst_ratio = worst_ratio.max(ratio);
            ratios_off.push(q_off.skate_mean_cm_s.unwrap() / mean_skate);
            assert!(ratio <= 1.2, "{name} ({what}): skate ratio {ratio}");
            assert!(
                q_on.floor_penetration_cm.unwrap() <= 0.5,
                "{name} ({what}): {q_on:?}"
            );
            assert!(
                q_on.bone_length_change_pct.unwrap() < 0.1,
                "{name} ({what}): {q_on:?}"
            );
            let report = on.contacts.as_ref().unwrap();
            assert_eq!(report.legs.len(), 2, "{report:?}");
            assert!(report.legs.iter().all(|l| !l.intervals.is_empty()));
            let (inside, across) = steps(&on.motion, &on.boundaries);
            let (inside_off, across_off) = steps(&off.motion, &off.boundaries);
            eprintln!("  joins {across:.3} m, inside {inside:.3} m (off {across_off:.3}, {inside_off:.3})");
            assert!(
                across <= inside + 1e-9,
                "{name} ({what}): join {across} m, inside {inside} m"
            );
        }
    }
    ratios_off.sort_by(f64::total_cmp);
    eprintln!(
        "worst skate ratio with contacts {worst_ratio:.2}; without, median {:.2}, worst {:.2}",
        ratios_off[ratios_off.len() / 2],
        ratios_off[ratios_off.len() - 1]
    );
    let near = |x: f64, claimed: f64| (x / claimed - 1.0).abs() <= 0.1;
    assert!(worst_ratio <= 1.1 * 1.02, "with contacts {worst_ratio}");
    assert!(
        near(ratios_off[ratios_off.len() / 2], 1.12),
        "{ratios_off:?}"
    );
    assert!(
        near(ratios_off[ratios_off.len() - 1], 2.42),
        "{ratios_off:?}"
    );
}

/// Unit weights give each prototype back within 1 mm with contacts on: planting the feet
/// changes nothing there.
#[test]
fn unit_weights_reproduce_with_contacts_on() {
    let Some(data) = common::shared_data("unit_weights_reproduce_with_contacts_on") else {
        return;
    };
    for (a, b) in pairs(&data).into_iter().take(3) {
        let protos = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
        for pieces in [1, 3] {
            let cuts = even_cuts(&protos, pieces);
            for k in 0..2 {
                let mut unit = vec![0.0, 0.0];
                unit[k] = 1.0;
                let back = morph(&protos, &cuts, &vec![unit; pieces], true);
                let worst = common::max_position_difference(&back.motion, &protos[k]);
                assert!(
                    worst < 1e-3,
                    "{a:?} prototype {k}, {pieces} primitives: {worst} m"
                );
            }
        }
    }
}

/// The morph as a user gets it from two whole takes and every default (issue "Walks in step"):
/// cut into cycles, aligned, rigid, feet planted unless `contacts` is false.
fn default_morph(protos: &[Motion], weights: &[f64], contacts: bool) -> Finished {
    use hstmm::cycles::{CycleChoice, Cycled};
    let cycled = Cycled::prepare(protos.to_vec(), None, CycleChoice::Auto).unwrap();
    assert!(cycled.plan.is_some(), "{:?}", cycled.note);
    let prepared = prepare(cycled.motions.clone(), hstmm::align::AlignMode::Auto);
    // Walks are bodies that travel: aligned frame by frame.
    assert!(
        matches!(prepared.alignment, hstmm::align::Alignment::Frames(_)),
        "{:?}",
        prepared.decision
    );
    let model =
        HierarchicalModel::build(&prepared.motions, &cycled.cuts, &HierarchyParams::default())
            .unwrap();
    let weights = vec![weights.to_vec()];
    let order = cycled.order(&weights);
    let s = model.synthesize(&weights, &order).unwrap();
    let mut finishing = Finishing::build(&prepared, &model, contacts);
    finishing = finishing.with_lead_crop(cycled.lead_crop().unwrap());
    finishing
        .finish(&model, s, &weights, &order, &prepared.motions[0], None)
        .unwrap()
}

/// A root path of `path_m` over the prototypes' mean root path (`quality`'s: the hips' path
/// along the floor as recorded).
fn of_mean_path(path_m: f64, protos: &[Motion]) -> f64 {
    let mean_m = protos
        .iter()
        .map(|m| measure(m, None).root_path_m)
        .sum::<f64>()
        / protos.len() as f64;
    path_m / mean_m
}

/// The default morph of two prototypes at 0.5/0.5 with the feet planted, and the issue's
/// measures (a) and (b) of it with planting and without.
fn half_and_half(protos: &[Motion]) -> (Finished, [f64; 4]) {
    use hstmm::quality::low_feet::against_prototypes;
    let refs: Vec<&Motion> = protos.iter().collect();
    let on = default_morph(protos, &[0.5, 0.5], true);
    let off = default_morph(protos, &[0.5, 0.5], false);
    let (r_on, r_off) = (
        against_prototypes(&on.motion, &refs),
        against_prototypes(&off.motion, &refs),
    );
    let measures = [
        r_on.lowest_fifth_ratio.unwrap(),
        r_on.near_floor_ratio.unwrap(),
        r_off.lowest_fifth_ratio.unwrap(),
        r_off.near_floor_ratio.unwrap(),
    ];
    (on, measures)
}

/// The measures of the issue, with no contact detector: (a) each foot joint's speed over its
/// lowest fifth of frames, (b) over its frames within 2 cm of its lowest height in the
/// prototypes, the result's over the prototypes' mean (`quality::low_feet`). On the seven
/// dataset-1 style pairs and walk-left/right, whole takes with every default, at 30 fps and
/// resampled to 120: both at most 1.2 (the worst measured 1.03 and 1.07); planting lowers both
/// or leaves them (within 0.02: a 0.2 mm change of a stance's height moves frames in and out of
/// the lowest fifth); planting never moves a foot further in a frame than the prototypes' own
/// feet move in a frame where they are low; unit weights give each prototype back within 1 mm;
/// bones rigid; the root travels the prototypes' mean path within 2 % (measured 99.7-101.8 %:
/// lead-in and lead-out cut to hold what the weighted count of whole cycles misses). The 120 fps ratios
/// agree with the 30 fps ones within 10 % on every pair for (a) (the worst measured 6.8 %,
/// angry/musical) and on all but one for (b): walk-left/right's are 10.7 % apart, where the
/// 120 fps result itself taken at 30 fps measures 0.82-0.87 against its 0.92 (printed for every
/// pair): its toes clear the floor by about the 2 cm of (b) at 3.4 m/s, and where the 30 fps
/// frames fall on that lowest point moves a frame in or out (docs/walks.md).
#[test]
fn walks_morphed_in_step_keep_their_feet_by_measures_without_the_detector() {
    use hstmm::quality::low_feet::{against_prototypes, largest_low_step_cm};
    let Some(data) = common::shared_data(
        "walks_morphed_in_step_keep_their_feet_by_measures_without_the_detector",
    ) else {
        return;
    };
    let mut ratios = Vec::new();
    for fps in [30.0, 120.0] {
        for (a, b) in pairs(&data) {
            let mut protos = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
            if fps != 30.0 {
                protos = protos
                    .iter()
                    .map(|m| m.resample_to_rate(fps).unwrap())
                    .collect();
            }
            let refs: Vec<&Motion> = protos.iter().collect();
            let name = format!(
                "{} + {} at {fps} fps",
                a.file_stem().unwrap().to_string_lossy(),
                b.file_stem().unwrap().to_string_lossy()
            );
            let (on, [a_on, b_on, a_off, b_off]) = half_and_half(&protos);
            let q = measure(&on.motion, None);
            let path = of_mean_path(q.root_path_m, &protos);
            let step = on.contacts.as_ref().unwrap().largest_correction_step_cm;
            let own_step = refs
                .iter()
                .filter_map(|m| largest_low_step_cm(m))
                .fold(0.0, f64::max);
            eprintln!(
                "{name}: (a) {a_on:.2} (off {a_off:.2}), (b) {b_on:.2} (off {b_off:.2}), root path {:.1} %, largest correction step {step:.2} cm (prototypes' low feet {own_step:.2} cm)",
                100.0 * path
            );
            assert!(a_on <= 1.2 && b_on <= 1.2, "{name}: {a_on} {b_on}");
            assert!(
                a_on <= a_off + 0.02 && b_on <= b_off + 0.02,
                "{name}: planting made feet move more: (a) {a_on} against {a_off}, (b) {b_on} against {b_off}"
            );
            assert!(
                step <= own_step,
                "{name}: a pop of {step} cm, the feet's own {own_step}"
            );
            assert!(q.bone_length_change_pct.unwrap() < 1e-6, "{name}: {q:?}");
            assert!((0.98..=1.02).contains(&path), "{name}: root path {path}");
            if fps == 30.0 {
                for k in 0..2 {
                    let mut unit = vec![0.0, 0.0];
                    unit[k] = 1.0;
                    let back = default_morph(&protos, &unit, true);
                    let worst = common::max_position_difference(&back.motion, &protos[k]);
                    assert!(worst < 1e-3, "{name}: prototype {k} back within {worst} m");
                }
            }
            if fps == 30.0 {
                // The README states (a) 0.44-1.02 at 30 fps; 10 % margin.
                assert!(
                    (0.44 / 1.1..=1.02 * 1.1).contains(&a_on),
                    "{name}: (a) {a_on}"
                );
            }
            // At 120 fps, the result taken at 30 fps from each of its first four frames.
            let (mut sub_a, mut sub_b) = (Vec::new(), Vec::new());
            if fps == 120.0 {
                for first in 0..4 {
                    let r = against_prototypes(&at_30_fps(&on.motion, first), &refs);
                    sub_a.push(r.lowest_fifth_ratio.unwrap());
                    sub_b.push(r.near_floor_ratio.unwrap());
                }
            }
            ratios.push((fps, name, a_on, b_on, sub_a, sub_b));
        }
    }
    let n = ratios.len() / 2;
    let mut agree = (0, 0);
    for k in 0..n {
        let (at30, at120) = (&ratios[k], &ratios[k + n]);
        let (da, db) = (
            (at120.2 / at30.2 - 1.0).abs(),
            (at120.3 / at30.3 - 1.0).abs(),
        );
        // The 120 fps result itself, taken at 30 fps from each of its first four frames.
        let (sa, sb) = (&at120.4, &at120.5);
        let range = |v: &[f64]| {
            (
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(0.0, f64::max),
            )
        };
        let ((a_lo, a_hi), (b_lo, b_hi)) = (range(sa), range(sb));
        eprintln!(
            "{}: 120 fps against 30: (a) {:+.1} %, (b) {:+.1} %; the 120 fps result taken at 30 fps: (a) {a_lo:.2}-{a_hi:.2}, (b) {b_lo:.2}-{b_hi:.2} (the 30 fps result: {:.2}, {:.2})",
            at30.1,
            100.0 * (at120.2 / at30.2 - 1.0),
            100.0 * (at120.3 / at30.3 - 1.0),
            at30.2,
            at30.3
        );
        agree.0 += usize::from(da <= 0.1);
        agree.1 += usize::from(db <= 0.1);
    }
    eprintln!(
        "within 10 %: (a) {} of {n}, (b) {} of {n}",
        agree.0, agree.1
    );
    assert!(
        agree.0 == n && agree.1 + 1 >= n,
        "within 10 % of each other: {agree:?} of {n}"
    );
}

/// `m` (a 120 fps clip) at 30 fps: every fourth frame from frame `first`.
fn at_30_fps(m: &Motion, first: usize) -> Motion {
    let points = m.point_names().len();
    let positions: Vec<f64> = (first..m.frame_count())
        .step_by(4)
        .flat_map(|f| m.positions_m()[f * points * 3..(f + 1) * points * 3].to_vec())
        .collect();
    let mut out =
        Motion::new("at 30 fps", 30.0, m.point_names().to_vec(), positions, None).unwrap();
    out.up_axis = m.up_axis;
    out
}

/// Held-out pairs, beside the (issue "Walks in step": judged on captures it was not
/// built on): walks to the left and to the right in the 14 other styles, second takes of the
/// walks (each style with the one four on in `BANDAI_STYLES`), and runs paired the same way,
/// whole takes with every default, 0.5/0.5. Takes that hold no two cycles (the normal style's
/// 1 s walk and 0.8 s run, the active style's run) are left out, as the morph leaves them
/// whole. On every pair planting lowers (a) and (b) or leaves them (within 0.02) and bones stay
/// rigid; the worst (a) and (b) of each set are asserted within 10 % of those measured
/// (docs/walks.md). Before the foot was laid along the position morph's heights
/// (`contacts::follow`), planting raised (a) from 1.24 to 5.65 on the not-confident walks to
/// the left and right and from 2.35 to 2.89 on the tired ones: the blended foot, shorter along
/// the floor than either prototype's, put the toes 1 cm through the floor, and lifting them
/// out held the ankle above its stance height.
#[test]
fn held_out_walks_and_runs_keep_their_feet() {
    use hstmm::cycles::{CycleChoice, Cycled};
    let Some(data) = common::shared_data("held_out_walks_and_runs_keep_their_feet") else {
        return;
    };
    let styles = common::BANDAI_STYLES;
    let walk =
        |s: &str, take: u32| data.join(format!("bandai-walk/data/dataset-1_walk_{s}_00{take}.bvh"));
    let action =
        |a: &str, s: &str| data.join(format!("bandai-actions/data/dataset-1_{a}_{s}_001.bvh"));
    // (set, pairs, its worst (a) and (b) measured)
    let sets: [(&str, Vec<Pair>, f64, f64); 3] = [
        (
            "walks to the left and right",
            styles[1..]
                .iter()
                .map(|s| (action("walk-left", s), action("walk-right", s)))
                .collect(),
            1.18,
            1.12,
        ),
        (
            "second takes",
            (0..styles.len())
                .map(|k| (walk(styles[k], 2), walk(styles[(k + 4) % styles.len()], 2)))
                .collect(),
            1.24,
            1.09,
        ),
        (
            "runs",
            (0..styles.len())
                .map(|k| {
                    (
                        action("run", styles[k]),
                        action("run", styles[(k + 4) % styles.len()]),
                    )
                })
                .collect(),
            1.47,
            1.12,
        ),
    ];
    for (set, pairs, worst_a, worst_b) in sets {
        let (mut most_a, mut most_b, mut within, mut morphed, mut whole) =
            (0.0f64, 0.0f64, 0, 0, 0);
        let (mut paths, mut paths_off) = ((f64::INFINITY, 0.0f64), Vec::new());
        for (a, b) in pairs {
            let protos = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
            let name = format!(
                "{} + {}",
                a.file_stem().unwrap().to_string_lossy(),
                b.file_stem().unwrap().to_string_lossy()
            );
            if Cycled::prepare(protos.clone(), None, CycleChoice::Auto)
                .unwrap()
                .plan
                .is_none()
            {
                whole += 1;
                continue;
            }
            morphed += 1;
            let (on, [a_on, b_on, a_off, b_off]) = half_and_half(&protos);
            let q = measure(&on.motion, None);
            let path = of_mean_path(q.root_path_m, &protos);
            paths = (paths.0.min(path), paths.1.max(path));
            if !(0.98..=1.02).contains(&path) {
                paths_off.push(format!("{name}: {:.1} %", 100.0 * path));
            }
            eprintln!(
                "{set}: {name}: (a) {a_on:.2} (off {a_off:.2}), (b) {b_on:.2} (off {b_off:.2}), root path {:.1} %",
                100.0 * path
            );
            assert!(
                a_on <= a_off + 0.02 && b_on <= b_off + 0.02,
                "{name}: planting made feet move more: (a) {a_on} against {a_off}, (b) {b_on} against {b_off}"
            );
            assert!(q.bone_length_change_pct.unwrap() < 1e-6, "{name}: {q:?}");
            most_a = most_a.max(a_on);
            most_b = most_b.max(b_on);
            within += usize::from(a_on <= 1.2 && b_on <= 1.2);
        }
        eprintln!(
            "{set}: {morphed} pairs morphed in cycles ({whole} left whole), both measures at most 1.2 on {within}; worst (a) {most_a:.2}, (b) {most_b:.2}; root path {:.1}-{:.1} %",
            100.0 * paths.0,
            100.0 * paths.1
        );
        assert!(morphed >= 10, "{set}: {morphed} pairs");
        // The runs of sad and masculinity (5 and 2 cycles of about 23 frames) travel 113.9 %:
        // their weighted count, 3.5, rounds to 4 cycles, and with lead-in and lead-out cropped
        // to two frames each the result still goes further than the mean.
        let paths_off_allowed = usize::from(set == "runs");
        assert!(
            paths_off.len() <= paths_off_allowed,
            "{set}: root paths more than 2 % off the mean: {paths_off:?}"
        );
        assert!(
            most_a <= 1.1 * worst_a && most_b <= 1.1 * worst_b,
            "{set}: worst (a) {most_a}, (b) {most_b}"
        );
    }
}

/// Walks that lose their root now and then (the hips missing in every fifth frame, the first
/// among them, and for 10 frames a third of the way in, as a marker capture loses its pelvis
/// markers) morph as the whole takes do: (a) within 5 % of theirs. Before, the lead-in was not
/// completed where the first frame lacked the root while the cuts were, and the model refused
/// the cuts.
#[test]
fn walks_with_gaps_in_their_root_morph_as_whole_ones() {
    use hstmm::quality::low_feet::against_prototypes;
    let Some(data) = common::shared_data("walks_with_gaps_in_their_root_morph_as_whole_ones")
    else {
        return;
    };
    let gapped = |m: &Motion| {
        let (n, hips) = (m.frame_count(), m.point_index("Hips").unwrap());
        common::with_samples_missing(m, |f, p| p == hips && common::hips_missing_at(f, n))
    };
    for (a, b) in pairs(&data).into_iter().take(6) {
        let protos = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
        let refs: Vec<&Motion> = protos.iter().collect();
        let with_gaps: Vec<Motion> = protos.iter().map(gapped).collect();
        let whole = against_prototypes(&default_morph(&protos, &[0.5, 0.5], true).motion, &refs);
        let gaps = against_prototypes(&default_morph(&with_gaps, &[0.5, 0.5], true).motion, &refs);
        let (w, g) = (
            whole.lowest_fifth_ratio.unwrap(),
            gaps.lowest_fifth_ratio.unwrap(),
        );
        eprintln!("{a:?}: (a) {w:.3} whole, {g:.3} with gaps");
        assert!(
            (g / w - 1.0).abs() <= 0.05,
            "{a:?}: (a) {g} with gaps, {w} whole"
        );
    }
}

/// The walks as joint positions, each written to TRC by the project's writer and read
/// back (no skeleton, no edges, joint names no marker set knows, the BVH's root joint left at
/// the world origin as a point): read Y up, their legs found from the points that keep their
/// distances (`motion::stick_figure`), cut into cycles, aligned, and planted: both measures at
/// most 1.2 (measured 0.44-1.03 and 0.57-1.05), planting never worse, the same within 0.1 as the
/// BVH walks' rigid morphs. Before, the point at the origin made the reader take Z for up (the
/// walker's distance from it spread more than its height), no leg was found, and the whole
/// takes morphed out of step: (a) 6.06 on happy/sad.
#[test]
fn walks_as_joint_markers_morph_in_step() {
    use hstmm::quality::low_feet::against_prototypes;
    let Some(data) = common::shared_data("walks_as_joint_markers_morph_in_step") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let markers = |path: &Path| {
        let m = read_file(path).unwrap().1;
        let out = dir.path().join(format!("{}.trc", m.name));
        hstmm::formats::write_file(&m, &out).unwrap();
        let back = read_file(&out).unwrap().1;
        assert!(back.skeleton().is_none() && back.edges.is_empty());
        assert_eq!(back.up_axis, hstmm::motion::UpAxis::Y, "{}", m.name);
        assert_eq!(hstmm::contacts::legs(&back).len(), 2, "{}", m.name);
        back
    };
    for (a, b) in pairs(&data) {
        let bvh = vec![read_file(&a).unwrap().1, read_file(&b).unwrap().1];
        let trc = vec![markers(&a), markers(&b)];
        let (_, [a_on, b_on, a_off, b_off]) = half_and_half(&trc);
        let refs: Vec<&Motion> = bvh.iter().collect();
        let rigid = against_prototypes(&default_morph(&bvh, &[0.5, 0.5], true).motion, &refs);
        eprintln!(
            "{a:?} as markers: (a) {a_on:.2} (off {a_off:.2}), (b) {b_on:.2} (off {b_off:.2}); as BVH (a) {:.2}, (b) {:.2}",
            rigid.lowest_fifth_ratio.unwrap(),
            rigid.near_floor_ratio.unwrap()
        );
        assert!(a_on <= 1.2 && b_on <= 1.2, "{a:?}: {a_on} {b_on}");
        assert!(
            a_on <= a_off + 0.02 && b_on <= b_off + 0.02,
            "{a:?}: planting made feet move more"
        );
        assert!(
            (a_on - rigid.lowest_fifth_ratio.unwrap()).abs() <= 0.1,
            "{a:?}: (a) {a_on}"
        );
        assert!(
            (b_on - rigid.near_floor_ratio.unwrap()).abs() <= 0.1,
            "{a:?}: (b) {b_on}"
        );
    }
}

/// Other exporters' joint names: happy/sad with the joints renamed as CMU's BVH files name
/// them (`LeftUpLeg`, `LeftLeg`, `LeftFoot`, `LeftToeBase`, ...) and with Mixamo's
/// `mixamorig:` prefix besides, each as BVH and written to TRC as joint positions: every one
/// cut into cycles and planted, (a) and (b) within 0.03 of the Bandai-named BVH walks'.
#[test]
fn walks_named_as_other_exporters_name_them_morph_alike() {
    use hstmm::quality::low_feet::against_prototypes;
    let Some(data) = common::shared_data("walks_named_as_other_exporters_name_them_morph_alike")
    else {
        return;
    };
    const CMU: [(&str, &str); 16] = [
        ("UpperLeg_L", "LeftUpLeg"),
        ("LowerLeg_L", "LeftLeg"),
        ("Foot_L", "LeftFoot"),
        ("Toes_L", "LeftToeBase"),
        ("UpperLeg_R", "RightUpLeg"),
        ("LowerLeg_R", "RightLeg"),
        ("Foot_R", "RightFoot"),
        ("Toes_R", "RightToeBase"),
        ("Shoulder_L", "LeftShoulder"),
        ("UpperArm_L", "LeftArm"),
        ("LowerArm_L", "LeftForeArm"),
        ("Hand_L", "LeftHand"),
        ("Shoulder_R", "RightShoulder"),
        ("UpperArm_R", "RightArm"),
        ("LowerArm_R", "RightForeArm"),
        ("Hand_R", "RightHand"),
    ];
    let dir = tempfile::tempdir().unwrap();
    let styles = ["happy", "sad"];
    let path = |s: &str| data.join(format!("bandai-walk/data/dataset-1_walk_{s}_001.bvh"));
    let bandai: Vec<Motion> = styles
        .iter()
        .map(|s| read_file(&path(s)).unwrap().1)
        .collect();
    let refs: Vec<&Motion> = bandai.iter().collect();
    let base = against_prototypes(&default_morph(&bandai, &[0.5, 0.5], true).motion, &refs);
    for (exporter, prefix) in [("cmu", ""), ("mixamo", "mixamorig:")] {
        for as_markers in [false, true] {
            let renamed: Vec<Motion> = styles
                .iter()
                .map(|s| {
                    let mut text = std::fs::read_to_string(path(s)).unwrap();
                    for (from, to) in CMU {
                        text = text.replace(from, to);
                    }
                    for word in ["ROOT ", "JOINT "] {
                        text = text.replace(word, &format!("{word}{prefix}"));
                    }
                    let file = dir.path().join(format!("{exporter}_{s}.bvh"));
                    std::fs::write(&file, text).unwrap();
                    let m = read_file(&file).unwrap().1;
                    if !as_markers {
                        return m;
                    }
                    let trc = dir.path().join(format!("{exporter}_{s}.trc"));
                    hstmm::formats::write_file(&m, &trc).unwrap();
                    read_file(&trc).unwrap().1
                })
                .collect();
            assert!(renamed[0]
                .point_index(&format!("{prefix}LeftToeBase"))
                .is_some());
            let (_, [a_on, b_on, ..]) = half_and_half(&renamed);
            eprintln!(
                "{exporter} names{}: (a) {a_on:.3}, (b) {b_on:.3}; Bandai's {:.3}, {:.3}",
                if as_markers { " as TRC" } else { "" },
                base.lowest_fifth_ratio.unwrap(),
                base.near_floor_ratio.unwrap()
            );
            assert!(
                (a_on - base.lowest_fifth_ratio.unwrap()).abs() <= 0.03,
                "{exporter} {as_markers}: (a) {a_on}"
            );
            assert!(
                (b_on - base.near_floor_ratio.unwrap()).abs() <= 0.03,
                "{exporter} {as_markers}: (b) {b_on}"
            );
        }
    }
}
