//! Which real takes are cyclic (`hstmm::cycles`), by the feet's reach alone: every Bandai walk,
//! run and dash long enough to hold two cycles, walks to the side and backwards, and none of the
//! actions that stand or step to and fro (bows, waves, calls, guides, slashes, punches, a
//! kick). Skipped, with a note, without `../shared/data`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use hstmm::cycles::{gait_cycles, CyclePlan};
use hstmm::formats::read_file;

/// Every take of `kind` in the Bandai folders that reads, with its name.
fn takes(data: &std::path::Path, kind: &str) -> Vec<(String, hstmm::Motion)> {
    let mut out = Vec::new();
    for folder in ["bandai-walk/data", "bandai-actions/data"] {
        for path in common::files_with_ext(&data.join(folder), "bvh") {
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            if !name.starts_with(&format!("dataset-1_{kind}_")) {
                continue;
            }
            if let Ok((_, m)) = read_file(&path) {
                out.push((name, m));
            }
        }
    }
    out
}

#[test]
fn gaits_are_cyclic_and_standing_actions_are_not() {
    let Some(data) = common::shared_data("gaits_are_cyclic_and_standing_actions_are_not") else {
        return;
    };
    let mut gaits = 0;
    for kind in [
        "walk",
        "run",
        "dash",
        "walk-back",
        "walk-left",
        "walk-right",
    ] {
        for (name, m) in takes(&data, kind) {
            let two_cycles_at_least = m.duration_s() >= 3.0;
            match gait_cycles(&m) {
                Ok(g) => {
                    assert!(
                        (0.45..=2.1).contains(&g.period_s),
                        "{name}: period {} s",
                        g.period_s
                    );
                    // Cycles tile the take between the first and last touchdown.
                    assert!(g.touchdowns.windows(2).all(|w| w[0] < w[1]));
                    gaits += 1;
                }
                // Takes of a second (dataset-1 walk normal_002, 31 frames) hold no two cycles.
                Err(e) => assert!(!two_cycles_at_least, "{name}: {e}"),
            }
        }
    }
    // 100 of the 107 gait takes: the others hold one cycle or less (24-90 frames).
    eprintln!("{gaits} gait takes cyclic");
    assert!(gaits >= 100, "only {gaits} gaits found");
    let mut standing = 0;
    for kind in [
        "bow", "bye", "byebye", "call", "guide", "slash", "punch", "kick", "respond",
    ] {
        for (name, m) in takes(&data, kind) {
            let found = gait_cycles(&m);
            assert!(found.is_err(), "{name} taken as cyclic: {found:?}");
            standing += 1;
        }
    }
    assert!(standing >= 65, "only {standing} standing takes");
}

#[test]
fn prototypes_of_other_step_counts_get_slots_by_phase_and_whole_cycles_at_the_ends() {
    let Some(data) = common::shared_data(
        "prototypes_of_other_step_counts_get_slots_by_phase_and_whole_cycles_at_the_ends",
    ) else {
        return;
    };
    let read = |style: &str| {
        read_file(&data.join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")))
            .unwrap()
            .1
    };
    // Giant: 4 cycles; not-confident: 10.
    let protos = vec![read("giant"), read("not-confident")];
    let plan = CyclePlan::find(&protos).unwrap();
    let counts: Vec<usize> = plan.gaits.iter().map(|g| g.count()).collect();
    assert_eq!(counts, [4, 10]);
    assert_eq!(plan.slots, 10);
    let frames: Vec<usize> = protos.iter().map(|m| m.frame_count()).collect();
    let cuts = plan.cuts(&frames);
    // Each prototype's cycles in order, each at least once, lead-in first and lead-out last.
    for (p, c) in cuts.iter().enumerate() {
        assert_eq!(c.len(), 12);
        assert_eq!(c[0].0, 0);
        assert_eq!(c[11].1, frames[p] - 1);
        let mut distinct = c[1..11].to_vec();
        distinct.dedup();
        assert_eq!(distinct.len(), counts[p], "prototype {p}: {c:?}");
    }
    // Completed lead-in and lead-out are whole cycles, and the copies join the takes.
    let extended = plan.extend(&protos).unwrap();
    let extended_cuts = plan.extended_cuts(&frames);
    for ((m, e), (g, x)) in extended
        .iter()
        .zip(&extended_cuts)
        .zip(plan.gaits.iter().zip(&plan.extensions))
    {
        let first = g.touchdowns[1] - g.touchdowns[0];
        assert_eq!(e[0].1 - e[0].0, first.max(g.touchdowns[0]));
        // The head's last frame and the take's first frame are no further apart than a step of
        // the take's own (the copy is the same phase one cycle later, placed one cycle back).
        if x.head_frames > 0 {
            let hips = m.point_index("Hips").unwrap();
            let (a, b) = (
                m.position(x.head_frames - 1, hips).unwrap(),
                m.position(x.head_frames, hips).unwrap(),
            );
            let jump = ((a[0] - b[0]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            assert!(
                jump < 0.15,
                "the completed lead-in joins with a jump of {jump} m"
            );
        }
    }
}

/// The completed lead-in and lead-out meet the take with the standing foot where it stands: a
/// gait is not exactly periodic, so the copy placed by the body's root would put it a centimetre
/// or so off, a jump in one frame (at 120 fps, 1 m/s for 1/120 s while the foot stands); the
/// copy is eased onto it. Over the 15 dataset-1 walks, the standing foot's step across each
/// junction is no larger than the lowest foot point's largest step in the take's first (last)
/// cycle: at most 0.70 of it (0.04-1.47 cm); before the easing 1.0-10.5 cm, up to 8.95 times.
#[test]
fn completed_cycles_meet_the_take_with_the_standing_foot_in_place() {
    let Some(data) =
        common::shared_data("completed_cycles_meet_the_take_with_the_standing_foot_in_place")
    else {
        return;
    };
    let mut worst: f64 = 0.0;
    for style in common::BANDAI_STYLES {
        let m = read_file(&data.join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")))
            .unwrap()
            .1;
        let plan = CyclePlan::find(std::slice::from_ref(&m)).unwrap();
        let x = plan.extensions[0];
        let e = &plan.extend(std::slice::from_ref(&m)).unwrap()[0];
        let feet: Vec<usize> = ["Foot_L", "Toes_L", "Foot_R", "Toes_R"]
            .iter()
            .map(|n| e.point_index(n).unwrap())
            .collect();
        // The lowest foot point at frame `f` and its step along the floor into frame `f`.
        let step = |f: usize| -> f64 {
            let p = *feet
                .iter()
                .min_by(|a, b| {
                    e.position(f, **a).unwrap()[1].total_cmp(&e.position(f, **b).unwrap()[1])
                })
                .unwrap();
            let (a, b) = (e.position(f - 1, p).unwrap(), e.position(f, p).unwrap());
            (a[0] - b[0]).hypot(a[2] - b[2])
        };
        let n = m.frame_count();
        let own = |range: std::ops::Range<usize>| {
            range.map(|f| step(f + x.head_frames)).fold(0.0, f64::max)
        };
        let g = &plan.gaits[0];
        let (first, last) = (g.touchdowns[1], g.touchdowns[g.touchdowns.len() - 2]);
        for (junction, own_max) in [
            (x.head_frames, own(1..first)),
            (x.head_frames + n, own(last..n)),
        ] {
            if junction == 0 || junction >= e.frame_count() {
                continue;
            }
            let s = step(junction);
            eprintln!("{style}: junction {junction}: standing foot step {:.2} cm, own largest while standing {:.2} cm", 100.0 * s, 100.0 * own_max);
            worst = worst.max(s / own_max.max(1e-9));
        }
    }
    // Measured 0.70 (before the copies were eased onto the takes, 8.95: jumps of 1-10 cm).
    eprintln!("worst junction step over the take's own: {worst:.2}");
    assert!(worst <= 1.0, "a junction step {worst} times the take's own");
}

/// A marker capture loses markers now and then. The dataset-1 walks with the hips missing in every fifth frame and for 10 frames a third of the way in, and the
/// ankles for 5 frames at the middle, are cyclic as they are whole, their touchdowns within a
/// frame of the gapless take's (before, a take whose root missed one frame had "no root").
#[test]
fn marker_gaps_leave_the_cycles_as_they_are() {
    let Some(data) = common::shared_data("marker_gaps_leave_the_cycles_as_they_are") else {
        return;
    };
    for style in common::BANDAI_STYLES {
        let m = read_file(&data.join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")))
            .unwrap()
            .1;
        let Ok(whole) = gait_cycles(&m) else {
            continue;
        };
        let n = m.frame_count();
        let hips = m.point_index("Hips").unwrap();
        let ankles = [
            m.point_index("Foot_L").unwrap(),
            m.point_index("Foot_R").unwrap(),
        ];
        let markers = common::with_samples_missing(&m, |f, p| {
            (p == hips && common::hips_missing_at(f, n))
                || (ankles.contains(&p) && (n / 2..n / 2 + 5).contains(&f))
        });
        let gapped = gait_cycles(&markers).unwrap_or_else(|e| panic!("{style}: {e}"));
        assert_eq!(
            gapped.touchdowns.len(),
            whole.touchdowns.len(),
            "{style}: {:?} against {:?}",
            gapped.touchdowns,
            whole.touchdowns
        );
        for (a, b) in gapped.touchdowns.iter().zip(&whole.touchdowns) {
            assert!(
                a.abs_diff(*b) <= 1,
                "{style}: {:?} against {:?}",
                gapped.touchdowns,
                whole.touchdowns
            );
        }
    }
}
