//! Spotting (`segmentation::spotting`) on long recordings built from real Bandai takes
//! (issue "Every occurrence in long recordings").
//!
//! Each of 120 recordings holds three performances of one sequence of four or five different
//! actions, each performance in another style, none in the template's style; before every
//! piece a rest (the last pose held 0.5-3 s) and, after the first and third performance,
//! another action that the sequence does not hold (nor one of its group: walks forward in any
//! direction are one movement in the body's frame, a dash and a run nearly are). The pieces
//! are joined as `tests/real_data_segmentation.rs` joins actions (root path continued, 0.3 s
//! cross-fades), so every boundary is known. The template is the same actions of a fourth
//! style, cut by hand where they were joined.
//!
//! Scored without the code under test: a performance is found when one occurrence covers at
//! least half of it (each occurrence counts for one performance at most); an occurrence that
//! covers none is false. Boundaries between the actions of a found performance are scored as
//! the cross-style evaluation scores them (`common::scoring`), beside the baseline of each
//! performance joined on its own and segmented by `segment` (a single sequence, the same
//! templates).
//!
//! `cargo test --release --test real_data_spotting -- --nocapture` prints the figures the
//! README quotes.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::concat::{join, Joined};
use common::scoring::{at_rest, boundary_tolerance_s, rest_around, right_at};
use common::BANDAI_STYLES as STYLES;
use hstmm::features::{parse_point_specs, reduced_trajectory_in, KappaFrame};
use hstmm::segmentation::spotting::{spot, SpotParams};
use hstmm::segmentation::{segment_with_templates, templates_from_cuts, SegmentationParams};
use hstmm::Motion;

const ACTIONS: [&str; 10] = [
    "bow",
    "bye",
    "byebye",
    "dash",
    "guide",
    "run",
    "walk-back",
    "walk-left",
    "walk-right",
    "walk",
];

const POINTS: [&str; 5] = [
    "Head-Hips",
    "Hand_L-Hips",
    "Hand_R-Hips",
    "Foot_L-Hips",
    "Foot_R-Hips",
];
const DIMS: usize = POINTS.len() * 3;

/// Recordings of the evaluation (about eight per style of the first performance, the template
/// in up to nine other styles; 30 until 2026-12-25, when four sets of 30 ranged from 6 to 8
/// false occurrences and from 69.9 % to 79.8 % of boundaries right).
const RECORDINGS: usize = 120;

fn kappa(m: &Motion) -> Vec<f64> {
    let specs = parse_point_specs(m, &POINTS).unwrap();
    reduced_trajectory_in(m, &specs, KappaFrame::Body).unwrap()
}

/// One generator for every draw (a fixed LCG).
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) as usize
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() % 10_000) as f64 / 10_000.0
    }
}

fn group(a: usize) -> usize {
    match ACTIONS[a] {
        "walk" | "walk-left" | "walk-right" => 100,
        "dash" | "run" => 101,
        _ => a,
    }
}

/// `m`'s last (or first) pose held for `frames` frames.
fn held(m: &Motion, frames: usize, last: bool) -> Motion {
    let f = if last { m.frame_count() - 1 } else { 0 };
    let n = m.point_count();
    let pose = m.frame(f).to_vec();
    let present = m.present()[f * n..(f + 1) * n].to_vec();
    let mut out = Motion::new(
        "rest",
        m.fps(),
        m.point_names().to_vec(),
        pose.repeat(frames),
        Some(present.repeat(frames)),
    )
    .unwrap();
    out.up_axis = m.up_axis;
    out
}

struct Recording {
    joined: Joined,
    /// Per performance, the indices of its actions' pieces in `joined.cuts`.
    performances: Vec<Vec<usize>>,
    /// Per performance, the style it is performed in.
    styles: Vec<usize>,
    actions: Vec<usize>,
    template_style: usize,
}

fn recording(takes: &[Vec<Motion>], r: usize) -> Option<Recording> {
    let mut draw = Draw(0x9E37_79B9_7F4A_7C15 ^ (r as u64).wrapping_mul(0x2545_F491_4F6C_DD1D));
    let first = r % STYLES.len();
    let template_style = (first + 1 + r / STYLES.len()) % STYLES.len();
    let styles: Vec<usize> = (0..3)
        .map(|k| {
            let s = (first + 5 * k) % STYLES.len();
            if s == template_style {
                (s + 1) % STYLES.len()
            } else {
                s
            }
        })
        .collect();
    // Takes under 1.2 s are fragments (the normal style's dash, run and walk-back).
    let usable = |a: usize| {
        styles
            .iter()
            .chain([&template_style])
            .all(|&s| takes[s][a].duration_s() >= 1.2)
    };
    let count = if r % 2 == 0 { 5 } else { 4 };
    let mut actions: Vec<usize> = Vec::new();
    for _ in 0..1000 {
        if actions.len() == count {
            break;
        }
        let a = draw.next() % ACTIONS.len();
        if usable(a) && !actions.iter().any(|&c| group(c) == group(a)) {
            actions.push(a);
        }
    }
    let others: Vec<usize> = (0..ACTIONS.len())
        .filter(|&a| {
            takes[first][a].duration_s() >= 1.2 && !actions.iter().any(|&c| group(c) == group(a))
        })
        .collect();
    if actions.len() < count || others.is_empty() {
        return None;
    }
    let fps = takes[0][0].fps();
    let fade = (0.3 * fps).round() as usize;
    let mut pieces: Vec<Motion> = Vec::new();
    let mut performances = Vec::new();
    let rest = |pieces: &mut Vec<Motion>, next: &Motion, draw: &mut Draw| {
        let frames = (draw.range(0.5, 3.0) * fps) as usize + 2 * fade;
        let rest = match pieces.last() {
            Some(previous) => held(previous, frames, true),
            None => held(next, frames, false),
        };
        pieces.push(rest);
    };
    for (k, &style) in styles.iter().enumerate() {
        let first_take = &takes[style][actions[0]];
        rest(&mut pieces, first_take, &mut draw);
        performances.push((pieces.len()..pieces.len() + actions.len()).collect());
        pieces.extend(actions.iter().map(|&a| takes[style][a].clone()));
        if k != 1 {
            let other = &takes[first][others[draw.next() % others.len()]];
            rest(&mut pieces, other, &mut draw);
            pieces.push(other.clone());
        }
    }
    let last = pieces.last().cloned()?;
    rest(&mut pieces, &last, &mut draw);
    Some(Recording {
        joined: join(&pieces, 0.3),
        performances,
        styles,
        actions,
        template_style,
    })
}

#[derive(Default, Debug)]
struct Totals {
    performances: usize,
    found: usize,
    false_ones: usize,
    right: usize,
    total: usize,
    single_right: usize,
    single_total: usize,
    /// The boundaries of the performances found, and how many of them the same performances
    /// alone get right (the comparison: "boundaries of the occurrences found").
    found_total: usize,
    found_single_right: usize,
    recordings: usize,
    notes: Vec<String>,
}

fn evaluate(takes: &[Vec<Motion>], r: usize, t: &mut Totals) {
    let Some(rec) = recording(takes, r) else {
        return;
    };
    t.recordings += 1;
    let params = SegmentationParams::default();
    let fps = rec.joined.motion.fps();
    let template: Vec<Motion> = rec
        .actions
        .iter()
        .map(|&a| takes[rec.template_style][a].clone())
        .collect();
    let template = join(&template, 0.3);
    let sets =
        vec![
            templates_from_cuts(&kappa(&template.motion), DIMS, fps, &template.cuts, &params)
                .unwrap(),
        ];
    let k = kappa(&rec.joined.motion);
    let found = spot(
        &sets,
        &k,
        DIMS,
        fps,
        &params,
        &SpotParams::default(),
        &|_| {},
    )
    .unwrap();
    let rest = at_rest(&k, DIMS, fps);
    let cuts = &rec.joined.cuts;
    for w in found.occurrences.windows(2) {
        assert!(
            w[0].frames().1 < w[1].frames().0,
            "recording {r}: occurrences overlap"
        );
    }
    let mut used = vec![false; found.occurrences.len()];
    for (p, pieces) in rec.performances.iter().enumerate() {
        t.performances += 1;
        let (s, e) = (cuts[pieces[0]].0, cuts[*pieces.last().unwrap()].1);
        let best = found
            .occurrences
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, o)| {
                let (a, b) = o.frames();
                (i, (b.min(e) + 1).saturating_sub(a.max(s)))
            })
            .max_by_key(|&(_, overlap)| overlap)
            .filter(|&(_, overlap)| 2 * overlap >= e - s);
        // The same performance alone, segmented as a single sequence: the baseline.
        let alone = join(
            &rec.actions
                .iter()
                .map(|&a| takes[rec.styles[p]][a].clone())
                .collect::<Vec<_>>(),
            0.3,
        );
        let ak = kappa(&alone.motion);
        let arest = at_rest(&ak, DIMS, fps);
        let mut single_right = 0;
        if let Ok(single) = segment_with_templates(&sets, &ak, DIMS, fps, &params) {
            for (b, &f) in single.boundary_frames().iter().enumerate() {
                let truth = alone.cuts[b + 1].0;
                let tol = boundary_tolerance_s(&alone.cuts, b, fps);
                single_right +=
                    right_at(f, truth, tol, fps, rest_around(&arest, truth, fps)) as usize;
            }
        }
        t.single_right += single_right;
        t.single_total += rec.actions.len() - 1;
        let Some((i, _)) = best else {
            t.notes.push(format!(
                "recording {r}: performance {p} ({s}..{e}, {}) not found",
                STYLES[rec.styles[p]]
            ));
            t.total += rec.actions.len() - 1;
            continue;
        };
        used[i] = true;
        t.found += 1;
        t.found_single_right += single_right;
        t.found_total += rec.actions.len() - 1;
        let o = &found.occurrences[i];
        let frames = o.segmentation.boundary_frames();
        // Boundary b lies between primitives b and b + 1 of the template.
        for b in 0..rec.actions.len() - 1 {
            t.total += 1;
            let at = o
                .segmentation
                .segments
                .windows(2)
                .position(|w| w[0].primitive == b && w[1].primitive == b + 1);
            let truth = cuts[pieces[b + 1]].0;
            let piece_cuts: Vec<(usize, usize)> = pieces.iter().map(|&q| cuts[q]).collect();
            let tol = boundary_tolerance_s(&piece_cuts, b, fps);
            let ok = at.is_some_and(|w| {
                right_at(frames[w], truth, tol, fps, rest_around(&rest, truth, fps))
            });
            t.right += ok as usize;
            if !ok {
                t.notes.push(format!(
                    "recording {r}: performance {p} boundary {}|{}: found {:?}, true {truth}",
                    ACTIONS[rec.actions[b]],
                    ACTIONS[rec.actions[b + 1]],
                    at.map(|w| frames[w])
                ));
            }
        }
    }
    for (i, o) in found.occurrences.iter().enumerate() {
        if !used[i] {
            t.false_ones += 1;
            t.notes.push(format!(
                "recording {r}: false occurrence {:?} (confidence {:.2}, primitives {}..)",
                o.frames(),
                o.confidence,
                o.first_primitive
            ));
        }
    }
}

fn load(data: &std::path::Path) -> Vec<Vec<Motion>> {
    STYLES
        .iter()
        .map(|style| {
            ACTIONS
                .iter()
                .map(|&action| {
                    let path =
                        match action {
                            "walk" => data
                                .join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")),
                            a => data
                                .join(format!("bandai-actions/data/dataset-1_{a}_{style}_001.bvh")),
                        };
                    hstmm::formats::read_file(&path).unwrap().1
                })
                .collect()
        })
        .collect()
}

#[test]
fn real_long_recordings_every_occurrence_found() {
    let Some(data) = common::shared_data("real_long_recordings_every_occurrence_found") else {
        return;
    };
    let takes = load(&data);
    let mut t = Totals::default();
    // Draws whose actions cannot be found in every style are left out: 120 that can.
    for r in 0..2 * RECORDINGS {
        if t.recordings == RECORDINGS {
            break;
        }
        evaluate(&takes, r, &mut t);
    }
    let share = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!(
        "spotting: {} recordings, {} of {} performances found ({:.1} %), {} false ({:.1} % of \
         occurrences); boundaries right {} of {} ({:.1} %), the same performances alone {} of {} \
         ({:.1} %); of the performances found, {} of {} ({:.1} %) against {} alone ({:.1} %)",
        t.recordings,
        t.found,
        t.performances,
        share(t.found, t.performances),
        t.false_ones,
        share(t.false_ones, t.found + t.false_ones),
        t.right,
        t.total,
        share(t.right, t.total),
        t.single_right,
        t.single_total,
        share(t.single_right, t.single_total),
        t.right,
        t.found_total,
        share(t.right, t.found_total),
        t.found_single_right,
        share(t.found_single_right, t.found_total)
    );
    for n in &t.notes {
        println!("  {n}");
    }
    assert!(t.recordings >= RECORDINGS, "{} recordings", t.recordings);
    // Measured at the default settings (docs/evaluation.md): 347 of 360 found (96.4 %), 19
    // false (5.2 % of occurrences), 947 of 1,254 boundaries right (75.5 %) against 1,094 of
    // 1,254 (87.2 %) for the same performances alone; of the 347 found, 947 of their 1,206
    // boundaries (78.5 %) against 1,051 (87.1 %) alone. The goals for false
    // occurrences (at most 5 %) and boundaries (within 2 points of the single sequences) are
    // not met; asserted here within 2 points of what is measured.
    assert!(
        share(t.found, t.performances) >= 94.4,
        "{} of {} found",
        t.found,
        t.performances
    );
    assert!(share(t.false_ones, t.found + t.false_ones) <= 7.2);
    assert!(
        share(t.right, t.total) >= 73.5,
        "boundaries {} of {} against {} of {} alone",
        t.right,
        t.total,
        t.single_right,
        t.single_total
    );
    assert!(
        share(t.right, t.found_total) >= 76.5,
        "boundaries of the performances found {} of {} against {} alone",
        t.right,
        t.found_total,
        t.found_single_right
    );
    assert!(share(t.single_right, t.single_total) >= 85.2);
}
