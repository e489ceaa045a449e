//! Segmentation of real performances across styles (issue 13's evaluation).
//!
//! Sequences of five (or four) different Bandai actions of one style, joined with their root
//! path continued and 0.3 s cross-fades so that the boundaries are known
//! (`common::concat`), are segmented from templates cut from the same actions, joined the same
//! way, in another style. Every ordered pair of the 15 styles is one sequence (210). One in
//! three sequences holds a one-hand wave and its mirror image. Forward walks in other
//! directions (walk, walk-left, walk-right) are one movement in the body's frame, as a dash and a
//! run nearly are: a sequence holds at most one of each group. Takes under 1.2 s (the normal
//! style's dash, run and walk-back are fragments of 0.7-1.0 s) are left out of their pairs.
//! κ: head, hands and feet relative to the hips, in the body's frame. A found boundary (the
//! middle of any pause between two primitives, `Segmentation::boundary_frames`) is right
//! within 5 % of the shorter neighbour's duration, or anywhere in the rest between the two
//! actions (every point slower than 0.15 m/s relative to the hips, touching the cross-fade).
//!
//! The same again with templates of three styles (the pair's and the next two), each primitive
//! matched with whichever fits. Both print the share of boundaries right, how wrong the
//! doubtful (low-confidence) boundaries are against the others, cascades, and the share right
//! where the template's takes were cropped at the sequence's poses and elsewhere (in 7 of 15
//! styles the one-hand wave's take starts and ends with the hand raised, in the others at the
//! side), and where a rest touches the cross-fade and where both takes were cropped while
//! moving.
//!
//! The same sequences are also turned, resized, resampled, jittered and given lost markers,
//! and must be segmented alike (`real_sequences_transformed_are_segmented_alike`).
//! With a movement no template holds put between two of their actions, the ends beside it
//! and the other boundaries are measured (`real_sequences_with_an_unknown_movement_between_two_actions`).
//!
//! Every evaluation runs over all 210 sequences in every build (3.5 min in the test profile on
//! a 2-core machine) and asserts the figures docs/evaluation.md states within 2 points
//! (`common::at_claim`); `cargo test --test real_data_segmentation -- --nocapture` prints them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::concat::{join, mirrored, Joined};
use hstmm::features::{parse_point_specs, reduced_trajectory, reduced_trajectory_in, KappaFrame};
use hstmm::segmentation::learn::{self, LearnParams};
use hstmm::segmentation::{
    segment, segment_sequence, segment_with_learned_templates, segment_with_templates,
    templates_from_cuts, SegmentationParams, Template,
};
use hstmm::Motion;

use common::scoring::{at_rest, boundary_tolerance_s, rest_around, right_at, tolerance_s};
use common::BANDAI_STYLES as STYLES;

/// The actions every style has; "bye-mirrored" is the one-hand wave mirrored.
const ACTIONS: [&str; 11] = [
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
    "bye-mirrored",
];

const POINTS: [&str; 5] = [
    "Head-Hips",
    "Hand_L-Hips",
    "Hand_R-Hips",
    "Foot_L-Hips",
    "Foot_R-Hips",
];

/// κ's coordinates.
const DIMS: usize = POINTS.len() * 3;

struct Takes {
    /// [style][action]
    takes: Vec<Vec<Motion>>,
}

fn load(data: &std::path::Path) -> Takes {
    let takes = STYLES
        .iter()
        .map(|style| {
            ACTIONS
                .iter()
                .map(|&action| {
                    let path =
                        match action {
                            "walk" => data
                                .join(format!("bandai-walk/data/dataset-1_walk_{style}_001.bvh")),
                            "bye-mirrored" => data
                                .join(format!("bandai-actions/data/dataset-1_bye_{style}_001.bvh")),
                            a => data
                                .join(format!("bandai-actions/data/dataset-1_{a}_{style}_001.bvh")),
                        };
                    let m = hstmm::formats::read_file(&path).unwrap().1;
                    if action == "bye-mirrored" {
                        mirrored(&m)
                    } else {
                        m
                    }
                })
                .collect()
        })
        .collect();
    Takes { takes }
}

/// The actions of sequence `k`: five (four for odd k) different ones, drawn by a fixed
/// generator; every third sequence holds both waves.
fn actions_of(k: usize, usable: &dyn Fn(usize) -> bool) -> Vec<usize> {
    let count = if k % 2 == 0 { 5 } else { 4 };
    let mut seed = 0x9E37_79B9_7F4A_7C15u64 ^ (k as u64).wrapping_mul(0x2545_F491_4F6C_DD1D);
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let mut chosen: Vec<usize> = Vec::new();
    if k % 3 == 0 && usable(1) && usable(10) {
        chosen.push(1);
        chosen.push(10);
    }
    // Walks forward in other directions (walk, walk-left, walk-right) are one movement in the
    // body's frame, and a dash and a run nearly so: at most one of each group.
    let group = |a: usize| match ACTIONS[a] {
        "walk" | "walk-left" | "walk-right" => 100,
        "dash" | "run" => 101,
        _ => a,
    };
    while chosen.len() < count {
        let a = next() % ACTIONS.len();
        if usable(a) && !chosen.iter().any(|&c| group(c) == group(a)) {
            chosen.push(a);
        }
    }
    // Shuffle so that the waves are not always first.
    for i in (1..chosen.len()).rev() {
        let j = next() % (i + 1);
        chosen.swap(i, j);
    }
    chosen
}

/// Per take, its first and last κ frames: the poses it was cropped at.
type Ends = (Vec<f64>, Vec<f64>);

fn ends(m: &Motion) -> Ends {
    let k = kappa(m);
    let dims = POINTS.len() * 3;
    (k[..dims].to_vec(), k[k.len() - dims..].to_vec())
}

/// Two crops agree when no characteristic point is further apart than this (m) between them.
const CROP_AGREES_M: f64 = 0.35;

fn crops_agree(a: &[f64], b: &[f64]) -> bool {
    a.chunks_exact(3).zip(b.chunks_exact(3)).all(|(p, q)| {
        p.iter()
            .zip(q)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
            <= CROP_AGREES_M
    })
}

/// κ of the evaluation's points in the body's frame: what is segmented, unless
/// [`Points::Guessed`], and always what the rest and the crops are read from.
fn kappa(m: &Motion) -> Vec<f64> {
    let specs = parse_point_specs(m, &POINTS).unwrap();
    reduced_trajectory_in(m, &specs, KappaFrame::Body).unwrap()
}

/// The characteristic points the sequences are segmented with.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Points {
    /// [`POINTS`] in the body's frame.
    Evaluation,
    /// What the editor guesses from the point names
    /// (`editor::auto_segment::default_points`: the head, hands and toes relative to the
    /// hips), in their natural frame (the body's) as the editor and `segment` compare them.
    Guessed,
}

impl Points {
    /// κ of `m` and its coordinates a frame.
    fn kappa(self, m: &Motion) -> (Vec<f64>, usize) {
        match self {
            Points::Evaluation => (kappa(m), DIMS),
            Points::Guessed => {
                let names = hstmm::editor::auto_segment::default_points(m);
                let refs: Vec<&str> = names.iter().map(String::as_str).collect();
                let specs = parse_point_specs(m, &refs).unwrap();
                (reduced_trajectory(m, &specs).unwrap(), specs.len() * 3)
            }
        }
    }
}

struct Outcome {
    right: usize,
    total: usize,
    /// (confidence, right) per boundary.
    graded: Vec<(f64, bool)>,
    /// Per boundary, whether no rest touches its cross-fade: both takes were cropped while
    /// moving, so the truth is where the sequence's take happened to be cropped.
    moving: Vec<bool>,
    wrong: Vec<String>,
    mirror_ok: Option<bool>,
    /// Whether each wave's found segment covers its own wave (intersection over union at
    /// least one half), whatever its boundaries' precision: the two told apart.
    mirror_apart: Option<bool>,
    /// Found minus true boundary frame, per boundary.
    errors: Vec<i64>,
    /// Boundaries eqs. 1-4 alone got right.
    first_right: usize,
    /// Per wrong boundary, whether it was doubtful and whether its alternative (where the best
    /// segmentation with it elsewhere puts it) is right.
    wrong_alternatives: Vec<(bool, bool)>,
}

/// One sequence segmented from hand-cut template `sets` (the first also by eqs. 1-4), with
/// `learned` ones helping to find the primitives, and scored.
fn evaluate(
    sets: &[Vec<Template>],
    learned: &[Vec<Template>],
    sequence: &Joined,
    actions: &[usize],
    points: Points,
) -> Outcome {
    let fps = sequence.motion.fps();
    let params = SegmentationParams::default();
    let (k, dims) = points.kappa(&sequence.motion);
    // Eqs. 1-4 alone with the first set, for comparison.
    let first_stage = segment_sequence(&sets[0], &k, dims, fps, &params);
    let both_waves = actions.contains(&1) && actions.contains(&10);
    let result = match segment_with_learned_templates(sets, learned, &k, dims, fps, &params) {
        Ok(r) => r,
        Err(e) => {
            let total = sequence.cuts.len() - 1;
            return Outcome {
                right: 0,
                total,
                graded: Vec::new(),
                moving: Vec::new(),
                wrong: vec![format!("failed: {e}")],
                errors: Vec::new(),
                first_right: 0,
                wrong_alternatives: Vec::new(),
                mirror_ok: Some(false).filter(|_| both_waves),
                mirror_apart: Some(false).filter(|_| both_waves),
            };
        }
    };
    let rest = at_rest(&kappa(&sequence.motion), DIMS, fps);
    let mut outcome = Outcome {
        right: 0,
        total: 0,
        graded: Vec::new(),
        moving: Vec::new(),
        wrong: Vec::new(),
        mirror_ok: None,
        mirror_apart: None,
        errors: Vec::new(),
        first_right: 0,
        wrong_alternatives: Vec::new(),
    };
    let mut boundary_ok = Vec::new();
    let found_frames = result.boundary_frames();
    for b in 0..sequence.cuts.len() - 1 {
        let truth = sequence.cuts[b + 1].0;
        let tol_s = boundary_tolerance_s(&sequence.cuts, b, fps);
        let found = found_frames[b];
        // Eqs. 1-4's primitives are key-feature windows: read at the next one's start, as in
        // the paper.
        let first_found = first_stage.as_ref().map(|r| r.segments[b + 1].start).ok();
        let (lo, hi) = rest_around(&rest, truth, fps);
        outcome.errors.push(found as i64 - truth as i64);
        let right = |f: usize| right_at(f, truth, tol_s, fps, (lo, hi));
        let ok = right(found);
        outcome.first_right += first_found.is_some_and(right) as usize;
        outcome.right += ok as usize;
        outcome.total += 1;
        outcome.graded.push((result.boundary_confidence[b], ok));
        outcome.moving.push(lo == hi);
        boundary_ok.push(ok);
        if !ok {
            let confidence = result.boundary_confidence[b];
            outcome.wrong_alternatives.push((
                confidence < hstmm::segmentation::DOUBTFUL_CONFIDENCE,
                result.boundary_alternative[b].is_some_and(right),
            ));
            outcome.wrong.push(format!(
                "{}|{}: found {found}, true {truth} (tol {:.0} frames, rest {lo}..{hi}, confidence {:.2})",
                ACTIONS[actions[b]],
                ACTIONS[actions[b + 1]],
                tol_s * fps,
                result.boundary_confidence[b]
            ));
        }
    }
    // Both waves: each wave's two boundaries right (or the sequence's end).
    if let (Some(i), Some(j)) = (
        actions.iter().position(|&a| a == 1),
        actions.iter().position(|&a| a == 10),
    ) {
        let both =
            |l: usize| (l == 0 || boundary_ok[l - 1]) && (l + 1 == actions.len() || boundary_ok[l]);
        outcome.mirror_ok = Some(both(i) && both(j));
        let covers = |l: usize| {
            let (found, truth) = (&result.segments[l], sequence.cuts[l]);
            let shared = found
                .end
                .min(truth.1)
                .saturating_sub(found.start.max(truth.0));
            let union = found.end.max(truth.1) - found.start.min(truth.0);
            2 * shared >= union
        };
        outcome.mirror_apart = Some(covers(i) && covers(j));
    }
    outcome
}

/// One sequence of a template style's batch.
struct Item {
    /// The sequence's style.
    si: usize,
    /// The styles its hand-cut templates come from.
    template_styles: Vec<usize>,
    sequence: Joined,
    actions: Vec<usize>,
    /// Its hand-cut template sets, one per template style.
    sets: Vec<Vec<Template>>,
}

/// For every sequence of `batch`, the template sets learned from the others
/// ([`learn`]): each sequence segmented with its hand-cut sets, the sure primitives' examples
/// kept per action, and each sequence given the others' best, its first hand-cut set standing
/// in where an action has too few. Nothing here sees the truth.
fn learned_sets(batch: &[Item], p: &LearnParams, points: Points) -> Vec<Vec<Vec<Template>>> {
    let params = SegmentationParams::default();
    let (kappas, dims): (Vec<Vec<f64>>, Vec<usize>) = batch
        .iter()
        .map(|i| points.kappa(&i.sequence.motion))
        .unzip();
    let fps = |i: usize| batch[i].sequence.motion.fps();
    let found: Vec<_> = common::on_every_core(batch.iter().enumerate().collect(), |(i, item)| {
        segment_with_templates(&item.sets, &kappas[i], dims[i], fps(i), &params).ok()
    });
    let first_round = found
        .iter()
        .zip(batch)
        .map(|(r, item)| r.as_ref().map(|r| (r, item.actions.as_slice())));
    let learned = learn::Learned::from_first_round(first_round, p, |e| {
        Some(
            learn::example_template(
                &kappas[e.sequence],
                dims[e.sequence],
                fps(e.sequence),
                e,
                &params,
            )
            .unwrap(),
        )
    });
    batch
        .iter()
        .enumerate()
        .map(|(i, item)| {
            learned
                .for_sequence(i, &item.actions, &item.sets[0], p.sets)
                .sets
        })
        .collect()
}

/// Per template style, its batch: one sequence per other style, with hand-cut templates from the template style and `extra` more styles (the next
/// ones after it that are not the sequence's).
/// Sequence k's actions are the `draw + k`-th of [`actions_of`] (0: the draw the settings were
/// chosen on).
fn batches(takes: &Takes, extra: usize, points: Points, draw: usize) -> Vec<Vec<Item>> {
    let params = SegmentationParams::default();
    let mut sequences = 0usize;
    let mut all = Vec::new();
    for ti in 0..STYLES.len() {
        let mut batch: Vec<Item> = Vec::new();
        for (si, _) in STYLES.iter().enumerate() {
            if ti == si {
                continue;
            }
            let template_styles: Vec<usize> = (0..STYLES.len())
                .map(|k| (ti + k) % STYLES.len())
                .filter(|&t| t != si)
                .take(1 + extra)
                .collect();
            // Takes shorter than 1.2 s are fragments of the action (the normal style's dash,
            // run and walk-back: 0.7-1.0 s, where every other style takes 2-13 s); they are
            // left out of the pairs they would be in.
            let usable = |a: usize| {
                takes.takes[si][a].duration_s() >= 1.2
                    && template_styles
                        .iter()
                        .all(|&t| takes.takes[t][a].duration_s() >= 1.2)
            };
            let actions = actions_of(draw + sequences, &usable);
            sequences += 1;
            let pick = |style: usize| -> Vec<Motion> {
                actions
                    .iter()
                    .map(|&a| takes.takes[style][a].clone())
                    .collect()
            };
            let sets = template_styles
                .iter()
                .map(|&t| {
                    let joined = join(&pick(t), 0.3);
                    let fps = joined.motion.fps();
                    let (k, dims) = points.kappa(&joined.motion);
                    templates_from_cuts(&k, dims, fps, &joined.cuts, &params).unwrap()
                })
                .collect();
            batch.push(Item {
                si,
                template_styles,
                sequence: join(&pick(si), 0.3),
                actions,
                sets,
            });
        }
        all.push(batch);
    }
    all
}

/// What one evaluation over every ordered style pair found.
struct Totals {
    right: usize,
    total: usize,
    first_right: usize,
    sequences: usize,
    /// % wrong of the doubtful boundaries (confidence below `DOUBTFUL_CONFIDENCE`) and of the
    /// others.
    doubtful_wrong_pct: f64,
    confident_wrong_pct: f64,
    /// Sequences with both waves, and those whose waves were told apart.
    mirror_sequences: usize,
    mirror_apart: usize,
}

/// Every ordered pair of styles (template style, sequence style), one sequence each, segmented
/// from templates of the pair's template style and of `extra` more styles (the next ones
/// after it that are not the sequence's): all 210, in every build, so that the figures
/// docs/evaluation.md states are the ones CI checks. Prints the table the docs quote.
fn across_styles(
    takes: &Takes,
    extra: usize,
    learning: Option<LearnParams>,
    points: Points,
    draw: usize,
) -> Totals {
    let (mut right, mut total, mut first_right) = (0, 0, 0);
    let mut graded = Vec::new();
    // (right, total) of boundaries in cross-fades between moving takes, and of those at a rest.
    let (mut moving, mut resting) = ((0usize, 0usize), (0usize, 0usize));
    let (mut mirror_right, mut mirror_total, mut mirror_apart) = (0, 0, 0);
    let mut by_template = vec![(0usize, 0usize); STYLES.len()];
    let mut by_sequence = vec![(0usize, 0usize); STYLES.len()];
    let mut sequences = 0;
    let mut errors: Vec<i64> = Vec::new();
    let mut wrong_alternatives: Vec<(bool, bool)> = Vec::new();
    // (wrong, counted) of boundaries right after a wrong one.
    let mut after_wrong = (0usize, 0usize);
    let crop: Vec<Vec<Ends>> = takes
        .takes
        .iter()
        .map(|style| style.iter().map(ends).collect())
        .collect();
    // (right, total) of boundaries where a template style's takes were cropped at the
    // sequence's poses on both sides, and of the others.
    let (mut agree, mut differ) = ((0usize, 0usize), (0usize, 0usize));
    for (ti, batch) in batches(takes, extra, points, draw).into_iter().enumerate() {
        // The template style's batch: each sequence with its hand-cut sets, and those it
        // learned from the others.
        let learned = match learning {
            Some(p) => learned_sets(&batch, &p, points),
            None => vec![Vec::new(); batch.len()],
        };
        // Segmented on every core, tallied in order (the evaluations are deterministic).
        let outcomes =
            common::on_every_core(batch.iter().zip(learned).collect(), |(item, more)| {
                evaluate(&item.sets, &more, &item.sequence, &item.actions, points)
            });
        for (item, o) in batch.iter().zip(outcomes) {
            let Item {
                si,
                template_styles,
                actions,
                ..
            } = item;
            sequences += 1;
            let si = *si;
            right += o.right;
            first_right += o.first_right;
            total += o.total;
            by_template[ti].0 += o.right;
            by_template[ti].1 += o.total;
            by_sequence[si].0 += o.right;
            by_sequence[si].1 += o.total;
            // Cascades: how often the boundary after a wrong one is wrong too.
            for w in o.graded.windows(2) {
                if !w[0].1 {
                    after_wrong.1 += 1;
                    after_wrong.0 += !w[1].1 as usize;
                }
            }
            for (b, g) in o.graded.iter().enumerate() {
                let (left, right) = (actions[b], actions[b + 1]);
                let same = template_styles.iter().any(|&t| {
                    crops_agree(&crop[t][left].1, &crop[si][left].1)
                        && crops_agree(&crop[t][right].0, &crop[si][right].0)
                });
                let tally = if same { &mut agree } else { &mut differ };
                tally.0 += g.1 as usize;
                tally.1 += 1;
            }
            for (g, &m) in o.graded.iter().zip(&o.moving) {
                let tally = if m { &mut moving } else { &mut resting };
                tally.0 += g.1 as usize;
                tally.1 += 1;
            }
            graded.extend(o.graded);
            wrong_alternatives.extend(o.wrong_alternatives);
            errors.extend(o.errors);
            mirror_apart += o.mirror_apart.unwrap_or(false) as usize;
            if let Some(ok) = o.mirror_ok {
                mirror_total += 1;
                mirror_right += ok as usize;
            }
            for w in o.wrong {
                eprintln!("  {} -> {}: {w}", STYLES[ti], STYLES[si]);
            }
        }
    }
    let pct = |(r, t): (usize, usize)| 100.0 * r as f64 / t.max(1) as f64;
    let learned = if learning.is_some() {
        ", and learned from the batch"
    } else {
        ""
    };
    eprintln!("templates from {} style(s){learned}", 1 + extra);
    eprintln!("style       as template   as sequence");
    for (i, s) in STYLES.iter().enumerate() {
        eprintln!(
            "{s:<14} {:>5.1} %      {:>5.1} %",
            pct(by_template[i]),
            pct(by_sequence[i])
        );
    }
    let mut abs: Vec<i64> = errors.iter().map(|e| e.abs()).collect();
    abs.sort_unstable();
    let q = |p: f64| {
        abs.get(((abs.len() as f64 - 1.0) * p) as usize)
            .copied()
            .unwrap_or(0)
    };
    eprintln!(
        "boundary error in frames (30 fps): median {}, 75 % {}, 90 % {}, worst {}",
        q(0.5),
        q(0.75),
        q(0.9),
        q(1.0)
    );
    let wrong_rate =
        |v: &[bool]| 100.0 * v.iter().filter(|ok| !**ok).count() as f64 / v.len().max(1) as f64;
    let sides = |threshold: f64| -> (Vec<bool>, Vec<bool>) {
        let side = |low: bool| {
            graded
                .iter()
                .filter(|g| (g.0 < threshold) == low)
                .map(|g| g.1)
                .collect()
        };
        (side(true), side(false))
    };
    let split = |threshold: f64| -> String {
        let (low, high) = sides(threshold);
        format!(
            "confidence < {threshold}: {} boundaries, {:.1} % wrong; >= {threshold}: {}, {:.1} % wrong",
            low.len(),
            wrong_rate(&low),
            high.len(),
            wrong_rate(&high)
        )
    };
    eprintln!(
        "real cross-style, templates from {} style(s){learned}: {right} of {total} boundaries right ({:.1} %) over {sequences} sequences; both waves right in {mirror_right} of {mirror_total}, told apart (each found wave over its own, intersection over union >= 0.5) in {mirror_apart}",
        1 + extra,
        pct((right, total)),
    );
    eprintln!("  {}", split(hstmm::segmentation::DOUBTFUL_CONFIDENCE));
    eprintln!(
        "  where a template style's takes were cropped at the sequence's poses (every point within {CROP_AGREES_M} m) on both sides: {} of {} right ({:.1} %); elsewhere {} of {} ({:.1} %)",
        agree.0,
        agree.1,
        pct(agree),
        differ.0,
        differ.1,
        pct(differ)
    );
    eprintln!(
        "  in a cross-fade between takes cropped while moving (no rest touching it): {} of {} right ({:.1} %); touching a rest {} of {} ({:.1} %)",
        moving.0,
        moving.1,
        pct(moving),
        resting.0,
        resting.1,
        pct(resting)
    );
    eprintln!(
        "  after a wrong boundary the next is wrong in {} of {} ({:.1} %; {:.1} % of all are wrong)",
        after_wrong.0,
        after_wrong.1,
        pct(after_wrong),
        100.0 - pct((right, total))
    );
    let alternatives_right = |doubtful_only: bool| {
        let of: Vec<_> = wrong_alternatives
            .iter()
            .filter(|(d, _)| *d || !doubtful_only)
            .collect();
        (of.iter().filter(|(_, r)| *r).count(), of.len())
    };
    let (all, doubtful) = (alternatives_right(false), alternatives_right(true));
    eprintln!(
        "  wrong boundaries whose alternative is right: {} of {} ({:.1} %); of the doubtful wrong ones {} of {} ({:.1} %)",
        all.0,
        all.1,
        pct(all),
        doubtful.0,
        doubtful.1,
        pct(doubtful)
    );
    for t in [0.1, 0.5, 0.7] {
        eprintln!("  {}", split(t));
    }
    eprintln!(
        "  eqs. 1-4 alone: {first_right} of {total} ({:.1} %)",
        pct((first_right, total))
    );
    let (doubtful, confident) = sides(hstmm::segmentation::DOUBTFUL_CONFIDENCE);
    Totals {
        right,
        total,
        first_right,
        sequences,
        doubtful_wrong_pct: wrong_rate(&doubtful),
        confident_wrong_pct: wrong_rate(&confident),
        mirror_sequences: mirror_total,
        mirror_apart,
    }
}

/// Templates from one other style. The issue asks for 95 %; this is short of it (docs).
/// Held here, at the docs' figures: 654 of 735 right (89.0 %), against 192 (26.1 %) by
/// eqs. 1-4 alone; waves told apart in 99 of 103 sequences.
#[test]
fn real_sequences_across_styles() {
    let Some(data) = common::shared_data("real_sequences_across_styles") else {
        return;
    };
    let t = across_styles(&load(&data), 0, None, Points::Evaluation, 0);
    assert_eq!(t.sequences, 210);
    common::at_claim("templates from one style", t.right, t.total, 89.0);
    common::at_claim("eqs. 1-4 alone", t.first_right, t.total, 26.1);
    waves_told_apart(&t, 96.1);
    confidence_tells(&t);
}

/// Both waves' segments cover their own waves in the sequences with both, as often as the docs
/// say (`claimed_pct`, within 2 points).
fn waves_told_apart(t: &Totals, claimed_pct: f64) {
    common::at_claim(
        "waves told apart",
        t.mirror_apart,
        t.mirror_sequences,
        claimed_pct,
    );
}

/// Doubtful boundaries are the ones to inspect: wrong several times as often as the rest.
fn confidence_tells(t: &Totals) {
    assert!(
        t.doubtful_wrong_pct >= 3.0 * t.confident_wrong_pct,
        "{:.1} % vs {:.1} %",
        t.doubtful_wrong_pct,
        t.confident_wrong_pct
    );
}

/// Templates from three other styles, each primitive matched with whichever fits: how a
/// researcher with a few cut examples works.
#[test]
fn real_sequences_from_three_template_styles() {
    let Some(data) = common::shared_data("real_sequences_from_three_template_styles") else {
        return;
    };
    // 680 of 735 (92.5 %); waves told apart in 108 of 108.
    let t = across_styles(&load(&data), 2, None, Points::Evaluation, 0);
    assert_eq!(t.sequences, 210);
    common::at_claim("templates from three styles", t.right, t.total, 92.5);
    waves_told_apart(&t, 100.0);
    confidence_tells(&t);
}

/// Templates from one other style, and then also from the sure primitives of the template
/// style's other sequences (a batch of the 14 other styles' sequences, each learning from the
/// other 13; [`learn`]): how a researcher with one cut example and many takes works.
#[test]
fn real_sequences_learning_from_the_batch() {
    let Some(data) = common::shared_data("real_sequences_learning_from_the_batch") else {
        return;
    };
    // 692 of 735 (94.1 %; 694 before the ends were settled, issue 38); waves 102 of 103.
    learning_holds(&data, Points::Evaluation, 94.1);
}

/// Every pair, each template style's batch learning from itself with `points`: `claimed_pct`
/// right (within 2 points), the waves told apart in 102 of 103 sequences, doubtful boundaries
/// wrong more often.
fn learning_holds(data: &std::path::Path, points: Points, claimed_pct: f64) {
    let t = across_styles(&load(data), 0, Some(LearnParams::default()), points, 0);
    assert_eq!(t.sequences, 210);
    common::at_claim(
        &format!("learning from the batch, {points:?} points"),
        t.right,
        t.total,
        claimed_pct,
    );
    waves_told_apart(&t, 99.0);
    confidence_tells(&t);
}

/// As [`real_sequences_learning_from_the_batch`], with the characteristic points the editor
/// guesses from the point names and compares in their natural frame (the head, hands and toes
/// relative to the hips, in the body's frame): what a researcher gets without choosing any.
/// 697 of 735 (94.8 %; 699 before the ends were settled) over every pair, 655 without learning (README: within the spread that
/// neutral changes give, so the 95 % is reached here but not shown to hold).
#[test]
fn real_sequences_learning_from_the_batch_with_the_guessed_points() {
    let Some(data) =
        common::shared_data("real_sequences_learning_from_the_batch_with_the_guessed_points")
    else {
        return;
    };
    learning_holds(&data, Points::Guessed, 94.8);
}

/// Held out: the same pairs of styles with other actions in their sequences (the 1000th and
/// 2000th draws on, where every setting above was chosen on the first), learning from the
/// batch with the evaluation's points and with the guessed ones. Over every pair: 673 and
/// 673 of 735 (91.6 %; 670 and 672 before the ends were settled; 632 and 653 without
/// learning, against 652), guessed 669 and 679 (91.0, 92.4 %; 669, 683): 2-3 points below the
/// first draw's 94.1 % (94.8 % guessed), which is how far the settings fit the draw they were
/// chosen on.
#[test]
fn real_sequences_learning_from_the_batch_on_held_out_draws() {
    let Some(data) =
        common::shared_data("real_sequences_learning_from_the_batch_on_held_out_draws")
    else {
        return;
    };
    let takes = load(&data);
    for (points, draw, claimed_pct) in [
        (Points::Evaluation, 1000, 91.6),
        (Points::Evaluation, 2000, 91.6),
        (Points::Guessed, 1000, 91.0),
        (Points::Guessed, 2000, 92.4),
    ] {
        let t = across_styles(&takes, 0, Some(LearnParams::default()), points, draw);
        eprintln!("{points:?}, draw {draw}: {} of {}", t.right, t.total);
        assert_eq!(t.sequences, 210);
        common::at_claim(
            &format!("held out, {points:?} points, draw {draw}"),
            t.right,
            t.total,
            claimed_pct,
        );
    }
}

/// UNIPEN "Hotel" across writers: gs's word (gsaa1007) cut into letters by hand segments
/// writer ht's (htca1007). Truth, read off ht's pen strokes: the H is three strokes (pen down
/// 0-18, 25-40, 55-71) and the o begins where the pen goes down again, frame 91. The refined
/// boundary must be within 5 frames of it; eqs. 1-4 alone merge H and o (printed). The same
/// writer's other "Hotel" (gsaa1027) keeps its e and l within 5 frames of the hand cuts 87 and
/// 102.
#[test]
fn handwriting_across_writers_keeps_h_and_o_apart() {
    let Some(data) = common::shared_data("handwriting_across_writers_keeps_h_and_o_apart") else {
        return;
    };
    let word = |f: &str| {
        hstmm::formats::read_file(&data.join("unipen/data/6/sie/word").join(f))
            .unwrap()
            .1
    };
    let pen = |m: &Motion| {
        let s = parse_point_specs(m, &["pen"]).unwrap();
        reduced_trajectory(m, &s).unwrap()
    };
    let gs = word("gsaa/gsaa1007.dat");
    let mut params = SegmentationParams::default();
    params.features.savgol.window_s = 0.1;
    params.features.min_speed = 0.001;
    let cuts = [(0, 44), (44, 64), (64, 86), (86, 101), (101, 114)];
    let run = |f: &str| {
        let m = word(f);
        let r = segment(&pen(&gs), &cuts, &pen(&m), 3, m.fps(), &params).unwrap();
        let starts: Vec<usize> = r.segments.iter().map(|s| s.start).collect();
        let templates = templates_from_cuts(&pen(&gs), 3, gs.fps(), &cuts, &params).unwrap();
        let first: Vec<usize> = segment_sequence(&templates, &pen(&m), 3, m.fps(), &params)
            .map(|f| f.segments.iter().map(|s| s.start).collect())
            .unwrap_or_default();
        eprintln!(
            "{f}: letters start at {starts:?} (eqs. 1-4 alone: {first:?}), boundary confidences {:.2?}",
            r.boundary_confidence
        );
        starts
    };
    let ht = run("htca/htca1007.dat");
    assert!(
        ht[1].abs_diff(91) <= 5,
        "ht's o starts at {}, truth 91",
        ht[1]
    );
    let gs2 = run("gsaa/gsaa1027.dat");
    assert!(
        gs2[3].abs_diff(87) <= 5 && gs2[4].abs_diff(102) <= 5,
        "{gs2:?}"
    );
}

/// One way a recording can differ from the ones the evaluation was made on.
struct Transform {
    name: &'static str,
    apply: fn(&Motion) -> Motion,
    /// Whether κ (relative points in the body's frame) and its normalisation undo it, so that
    /// every boundary must stay.
    undone: bool,
    /// What docs/evaluation.md states over every pair: % of boundaries where the recording as
    /// made had them, and % right.
    claimed_alike_pct: f64,
    claimed_right_pct: f64,
}

/// Every position moved by `f(frame, point, [x, y, z])`; `None` makes the point missing there.
fn moved(m: &Motion, f: &mut dyn FnMut(usize, usize, [f64; 3]) -> Option<[f64; 3]>) -> Motion {
    let n = m.point_count();
    let mut pos = m.positions_m().to_vec();
    let mut present = m.present().to_vec();
    for fr in 0..m.frame_count() {
        for p in 0..n {
            let i = (fr * n + p) * 3;
            match f(fr, p, [pos[i], pos[i + 1], pos[i + 2]]) {
                Some(q) => pos[i..i + 3].copy_from_slice(&q),
                None => present[fr * n + p] = false,
            }
        }
    }
    m.with_positions(pos, present).unwrap()
}

const TRANSFORMS: [Transform; 6] = [
    Transform {
        name: "turned 137° about the vertical and moved 3 m",
        claimed_alike_pct: 100.0,
        claimed_right_pct: 89.0,
        undone: true,
        apply: |m| common::concat::turned(m, 137.0, [3.0, -1.0]),
    },
    Transform {
        name: "a smaller figure (0.8 times the size)",
        claimed_alike_pct: 100.0,
        claimed_right_pct: 89.4,
        undone: true,
        apply: |m| moved(m, &mut |_, _, q| Some(q.map(|v| 0.8 * v))),
    },
    Transform {
        name: "at 120 fps",
        claimed_alike_pct: 99.3,
        claimed_right_pct: 87.6,
        undone: false,
        apply: |m| m.resample_to_rate(120.0).unwrap(),
    },
    Transform {
        name: "at 24 fps",
        claimed_alike_pct: 96.6,
        claimed_right_pct: 88.0,
        undone: false,
        apply: |m| m.resample_to_rate(24.0).unwrap(),
    },
    Transform {
        name: "5 mm of noise on every coordinate",
        claimed_alike_pct: 98.1,
        claimed_right_pct: 87.9,
        undone: false,
        apply: |m| {
            let mut rng = common::synth::Rng(7);
            moved(m, &mut |_, _, q| Some(q.map(|v| v + 0.005 * rng.normal())))
        },
    },
    Transform {
        name: "markers lost: 3 % of each point's frames, in runs of 1-8",
        claimed_alike_pct: 99.0,
        claimed_right_pct: 89.1,
        undone: false,
        apply: |m| {
            let n = m.point_count();
            let frames = m.frame_count();
            let mut rng = common::synth::Rng(11);
            let mut lost = vec![false; frames * n];
            for p in 0..n {
                let mut f = 0;
                while f < frames {
                    // A run starts at a frame with probability 3 % / 4.5 (mean run length).
                    if rng.next_f64() < 0.03 / 4.5 {
                        let run = 1 + (rng.next_f64() * 8.0) as usize;
                        for g in f..(f + run).min(frames) {
                            lost[g * n + p] = true;
                        }
                        f += run;
                    }
                    f += 1;
                }
            }
            moved(m, &mut |f, p, q| (!lost[f * n + p]).then_some(q))
        },
    },
];

/// The evaluation's sequences turned, resized, resampled, jittered or with markers lost are
/// segmented alike: a turn or a smaller figure keeps every boundary where the recording as
/// made had it (within its tolerance, [`tolerance_s`], or right in both), the others as many as
/// the docs state (96.6-99.3 %), and each as many right as stated (87.6-89.4 %, as recorded
/// 89.0 %), within 2 points. Templates from one other style, every pair.
#[test]
fn real_sequences_transformed_are_segmented_alike() {
    let Some(data) = common::shared_data("real_sequences_transformed_are_segmented_alike") else {
        return;
    };
    let items: Vec<Item> = batches(&load(&data), 0, Points::Evaluation, 0)
        .into_iter()
        .flatten()
        .collect();
    // Per sequence and boundary as recorded: how far from the truth it was found (s), how far
    // it may be, and whether it was right.
    let recorded: Vec<Vec<(f64, f64, bool)>> =
        common::on_every_core(items.iter().collect(), |item| {
            let o = evaluate(
                &item.sets,
                &[],
                &item.sequence,
                &item.actions,
                Points::Evaluation,
            );
            let fps = item.sequence.motion.fps();
            let cuts = &item.sequence.cuts;
            o.errors
                .iter()
                .zip(&o.graded)
                .enumerate()
                .map(|(b, (&e, g))| (e as f64 / fps, boundary_tolerance_s(cuts, b, fps), g.1))
                .collect()
        });
    let total: usize = recorded.iter().map(Vec::len).sum();
    let right_recorded = recorded.iter().flatten().filter(|r| r.2).count();
    eprintln!(
        "as recorded: {right_recorded} of {total} boundaries right over {} sequences",
        items.len()
    );
    for t in &TRANSFORMS {
        // Per sequence: boundaries right, boundaries alike, whether it failed.
        let each =
            common::on_every_core(items.iter().zip(&recorded).collect(), |(item, recorded)| {
                let motion = (t.apply)(&item.sequence.motion);
                let ratio = motion.fps() / item.sequence.motion.fps();
                let last = motion.frame_count() - 1;
                let map = |f: usize| ((f as f64 * ratio).round() as usize).min(last);
                let sequence = Joined {
                    cuts: item
                        .sequence
                        .cuts
                        .iter()
                        .map(|&(a, b)| (map(a), map(b)))
                        .collect(),
                    motion,
                };
                let o = evaluate(
                    &item.sets,
                    &[],
                    &sequence,
                    &item.actions,
                    Points::Evaluation,
                );
                if o.errors.is_empty() {
                    return (o.right, 0, 1);
                }
                let fps = sequence.motion.fps();
                // Alike: within the tolerance of where it was found as recorded, or right in both
                // (anywhere in the rest between two actions is right).
                let alike = o
                    .errors
                    .iter()
                    .zip(&o.graded)
                    .zip(recorded)
                    .filter(|((&e, g), &(e0, tol, ok0))| {
                        (e as f64 / fps - e0).abs() <= tol || (g.1 && ok0)
                    })
                    .count();
                (o.right, alike, 0)
            });
        let (right, alike, failed) = each.iter().fold((0usize, 0usize, 0usize), |t, e| {
            (t.0 + e.0, t.1 + e.1, t.2 + e.2)
        });
        eprintln!(
            "{}: {alike} of {total} boundaries where as recorded ({:.1} %), {right} right (as recorded {right_recorded}), {failed} sequences failed",
            t.name,
            100.0 * alike as f64 / total as f64
        );
        assert_eq!(failed, 0, "{}", t.name);
        if t.undone {
            assert_eq!(alike, total, "{}", t.name);
        }
        common::at_claim(t.name, alike, total, t.claimed_alike_pct);
        common::at_claim(t.name, right, total, t.claimed_right_pct);
    }
}

/// Movements no template holds, put between two actions: normal-style takes of actions no
/// sequence has.
const UNKNOWN: [&str; 3] = [
    "dataset-1_call_normal_001.bvh",
    "dataset-1_respond_normal_001.bvh",
    "dataset-1_call_normal_002.bvh",
];

/// A movement no template holds (a call or a response, [`UNKNOWN`]) joined in between two
/// actions of each evaluation sequence. Every sample between the first primitive and the last
/// belongs to one, so one of the two neighbours takes the movement on (or both share it):
/// usually only one of the two ends beside it is right, and a cascade may move others.
/// This measures how much (docs/evaluation.md): 180 of the 420 ends beside the movement right
/// (42.9 %), 447 of the 525 other boundaries (85.1 %), asserted within 2 points. Templates from
/// one other style, every pair.
#[test]
fn real_sequences_with_an_unknown_movement_between_two_actions() {
    let Some(data) =
        common::shared_data("real_sequences_with_an_unknown_movement_between_two_actions")
    else {
        return;
    };
    let takes = load(&data);
    let unknown: Vec<Motion> = UNKNOWN
        .iter()
        .map(|f| {
            hstmm::formats::read_file(&data.join("bandai-actions/data").join(f))
                .unwrap()
                .1
        })
        .collect();
    let items: Vec<Item> = batches(&takes, 0, Points::Evaluation, 0)
        .into_iter()
        .flatten()
        .collect();
    // (right, total) of the two ends beside the unknown movement, and of the other boundaries;
    // (doubtful, total) of the boundary there, and of the others.
    let (mut beside, mut others) = ((0usize, 0usize), (0usize, 0usize));
    let (mut doubtful_beside, mut doubtful_others) = ((0usize, 0usize), (0usize, 0usize));
    let doubtful = |c: f64| (c < hstmm::segmentation::DOUBTFUL_CONFIDENCE) as usize;
    for (k, item) in items.iter().enumerate() {
        // After action d.
        let d = k % (item.actions.len() - 1);
        let mut parts: Vec<Motion> = item
            .actions
            .iter()
            .map(|&a| takes.takes[item.si][a].clone())
            .collect();
        parts.insert(d + 1, unknown[k % unknown.len()].clone());
        let sequence = join(&parts, 0.3);
        let fps = sequence.motion.fps();
        let kappa = kappa(&sequence.motion);
        let rest = at_rest(&kappa, DIMS, fps);
        let cuts = &sequence.cuts;
        let duration_s = |c: usize| (cuts[c].1 - cuts[c].0) as f64 / fps;
        let right = |found: usize, truth: usize, tol_s: f64| {
            right_at(found, truth, tol_s, fps, rest_around(&rest, truth, fps))
        };
        let params = SegmentationParams::default();
        let r = segment_with_templates(&item.sets, &kappa, DIMS, fps, &params).unwrap();
        let s = &r.segments;
        // The primitive before the movement ends where its take does, the one after starts
        // where its take does.
        let ends = [
            right(s[d].end, cuts[d + 1].0, tolerance_s(duration_s(d))),
            right(
                s[d + 1].start,
                cuts[d + 2].0,
                tolerance_s(duration_s(d + 2)),
            ),
        ];
        beside.0 += ends.iter().filter(|&&ok| ok).count();
        beside.1 += 2;
        doubtful_beside.0 += doubtful(r.boundary_confidence[d]);
        doubtful_beside.1 += 1;
        let found = r.boundary_frames();
        for b in (0..item.actions.len() - 1).filter(|&b| b != d) {
            // Takes b and b + 1 of the sequence are takes c and c + 1 of the joined one.
            let c = if b < d { b } else { b + 1 };
            let tol_s = boundary_tolerance_s(cuts, c, fps);
            others.0 += right(found[b], cuts[c + 1].0, tol_s) as usize;
            others.1 += 1;
            doubtful_others.0 += doubtful(r.boundary_confidence[b]);
            doubtful_others.1 += 1;
        }
    }
    let pct = |(r, t): (usize, usize)| 100.0 * r as f64 / t.max(1) as f64;
    eprintln!(
        "unknown movement between two actions: ends beside it {} of {} right ({:.1} %), other boundaries {} of {} ({:.1} %) over {} sequences",
        beside.0,
        beside.1,
        pct(beside),
        others.0,
        others.1,
        pct(others),
        items.len()
    );
    eprintln!(
        "  doubtful: the boundary beside it {} of {} ({:.1} %), the others {} of {} ({:.1} %)",
        doubtful_beside.0,
        doubtful_beside.1,
        pct(doubtful_beside),
        doubtful_others.0,
        doubtful_others.1,
        pct(doubtful_others)
    );
    assert_eq!(items.len(), 210);
    common::at_claim("ends beside the unknown movement", beside.0, beside.1, 42.9);
    common::at_claim("other boundaries", others.0, others.1, 85.1);
    // The confidence notices: 43.3 % doubtful beside the movement against 24.4 % elsewhere.
    assert!(
        pct(doubtful_beside) > pct(doubtful_others),
        "{doubtful_beside:?} {doubtful_others:?}"
    );
}
