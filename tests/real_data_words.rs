//! Segmentation of real handwriting across writers, word by word: issue 13's second data set
//! with known boundaries, a check that the segmentation's settings (set on the Bandai actions,
//! `real_data_segmentation`) hold on other movements, other people and another sensor.
//!
//! UNIPEN's Siemens words by the writers gs and ht: five (or four) different words by one
//! writer are written one after another on a line (`common::concat::write_on_a_line`: each
//! word 5 mm right of the previous one, at its mean height, joined by a 0.2 s pen-up travel), so
//! the boundaries are known, and segmented from templates cut from the same words, written
//! the same way, by the other writer (across writers) or by the same writer in other takes
//! (within a writer, for comparison). Words that differ in one letter (Hotel and Motel, wen
//! and wem, das, der, die, du) may share a sequence. κ: the pen's position in the page's
//! axes, lifted off the page while the pen is up (`features::in_page_axes`; the reader fills
//! a word's pen-up intervals with straight travel, as this harness fills the gaps between
//! words); the sequences are also moved onto other pages (a turned one, a board). A found
//! boundary is right within 5 % of the shorter neighbour's duration (rounded up to whole
//! frames, at least one), or anywhere in the pen-up travel between the two words. Each
//! (template writer, sequence writer) is 40 sequences, segmented from the hand-cut templates
//! alone and then learning from the batch (`segmentation::learn`: the 40 are one batch).
//!
//! `cargo test --release --test real_data_words -- --nocapture` prints the table the README
//! quotes.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::collections::BTreeMap;

use common::concat::{write_on_a_line, Joined};
use common::synth::Rng;
use hstmm::features::{parse_point_specs, reduced_trajectory};
use hstmm::motion::UpAxis;
use hstmm::segmentation::learn::{self, LearnParams};
use hstmm::segmentation::{
    segment_with_learned_templates, templates_from_cuts, SegmentationParams, Template,
};
use hstmm::Motion;

const WRITERS: [&str; 2] = ["gsaa", "htca"];
/// Sequences per (template writer, sequence writer).
const SEQUENCES: usize = 40;
const GAP_M: f64 = 0.005;
const TRAVEL_S: f64 = 0.2;

/// Per writer, each word's takes (in file order).
type Takes = Vec<BTreeMap<String, Vec<Motion>>>;

fn load(data: &std::path::Path) -> Takes {
    WRITERS
        .iter()
        .map(|w| {
            let dir = data.join("unipen/data/6/sie/word").join(w);
            let mut by_word: BTreeMap<String, Vec<Motion>> = BTreeMap::new();
            for f in common::files_with_ext(&dir, "dat") {
                let (_, m) = hstmm::formats::read_file(&f).unwrap();
                let Some(word) = m.labels.first().map(|l| l.text.clone()) else {
                    continue;
                };
                by_word.entry(word).or_default().push(m);
            }
            by_word
        })
        .collect()
}

/// κ in the page's axes (`KappaFrame::natural` of writing).
fn pen(m: &Motion) -> Vec<f64> {
    let s = parse_point_specs(m, &["pen"]).unwrap();
    reduced_trajectory(m, &s).unwrap()
}

/// Where the sequences are written: as the tablet recorded them, or moved onto another page.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Page {
    Tablet,
    /// The tablet turned 25° on the desk.
    Turned,
    /// A board in front of the writer, in a z-up capture (the tablet's y is z, its z −y),
    /// written three times as large.
    Board,
}

impl Page {
    fn apply(self, m: &Motion) -> Motion {
        let (sin, cos) = 25f64.to_radians().sin_cos();
        let place = |p: &[f64]| match self {
            Page::Tablet => [p[0], p[1], p[2]],
            Page::Turned => [cos * p[0] - sin * p[1], sin * p[0] + cos * p[1], p[2]],
            Page::Board => [3.0 * p[0], -3.0 * p[2], 3.0 * p[1]],
        };
        let positions = m.positions_m().chunks_exact(3).flat_map(place).collect();
        let mut out = m.with_positions(positions, m.present().to_vec()).unwrap();
        if self == Page::Board {
            out.up_axis = UpAxis::Z;
        }
        out
    }
}

/// The settings handwriting is segmented with (as the "Hotel" letters are,
/// `real_data_segmentation`): a shorter smoothing window for a pen's quick strokes and a pen's
/// slowest movement.
fn params() -> SegmentationParams {
    let mut params = SegmentationParams::default();
    params.features.savgol.window_s = 0.1;
    params.features.min_speed = 0.001;
    params
}

/// What one (template writer, sequence writer) run found.
#[derive(Default)]
struct Tally {
    right: usize,
    total: usize,
    /// (confidence, right) per boundary.
    graded: Vec<(f64, bool)>,
    errors: Vec<i64>,
    failed: usize,
}

impl Tally {
    fn add(&mut self, other: Tally) {
        self.right += other.right;
        self.total += other.total;
        self.failed += other.failed;
        self.graded.extend(other.graded);
        self.errors.extend(other.errors);
    }
}

/// One sequence of a batch: its words (indices into the words both wrote), its template set,
/// and where its pen-up travels are.
struct Item {
    words: Vec<usize>,
    templates: Vec<Template>,
    sequence: Joined,
    travels: Vec<(usize, usize)>,
    kappa: Vec<f64>,
}

/// Words both writers wrote at least twice.
fn shared_words(takes: &Takes) -> Vec<String> {
    let words: Vec<String> = takes[0]
        .keys()
        .filter(|w| {
            takes
                .iter()
                .all(|by| by.get(*w).is_some_and(|v| v.len() >= 2))
        })
        .cloned()
        .collect();
    assert!(words.len() >= 10, "{} words", words.len());
    words
}

/// `SEQUENCES` sequences of writer `s`'s words, each with its template set of writer `t`'s;
/// within one writer a word's template take is never its sequence take.
fn batch(
    takes: &Takes,
    words: &[String],
    t: usize,
    s: usize,
    params: &SegmentationParams,
    page: Page,
) -> Vec<Item> {
    let mut rng = Rng(0x5EED ^ ((t * 2 + s) as u64) << 32);
    (0..SEQUENCES)
        .map(|k| {
            let count = if k % 2 == 0 { 5 } else { 4 };
            let mut chosen: Vec<usize> = Vec::new();
            while chosen.len() < count {
                let w = (rng.next_f64() * words.len() as f64) as usize % words.len();
                if !chosen.contains(&w) {
                    chosen.push(w);
                }
            }
            let pick = |writer: usize, r: &mut Rng, not: &[usize]| -> Vec<usize> {
                chosen
                    .iter()
                    .enumerate()
                    .map(|(j, &w)| {
                        let n = takes[writer][&words[w]].len();
                        loop {
                            let i = (r.next_f64() * n as f64) as usize % n;
                            if not.get(j) != Some(&i) {
                                break i;
                            }
                        }
                    })
                    .collect()
            };
            let template_takes = pick(t, &mut rng, &[]);
            let avoid = if t == s {
                template_takes.clone()
            } else {
                Vec::new()
            };
            let sequence_takes = pick(s, &mut rng, &avoid);
            let written = |writer: usize, which: &[usize]| {
                let takes: Vec<Motion> = chosen
                    .iter()
                    .zip(which)
                    .map(|(&w, &i)| takes[writer][&words[w]][i].clone())
                    .collect();
                write_on_a_line(&takes, GAP_M, TRAVEL_S)
            };
            let (template, _) = written(t, &template_takes);
            let (mut sequence, travels) = written(s, &sequence_takes);
            sequence.motion = page.apply(&sequence.motion);
            let templates = templates_from_cuts(
                &pen(&template.motion),
                3,
                template.motion.fps(),
                &template.cuts,
                params,
            )
            .unwrap();
            let kappa = pen(&sequence.motion);
            Item {
                words: chosen,
                templates,
                sequence,
                travels,
                kappa,
            }
        })
        .collect()
}

/// Each of `batch` segmented (with the template sets the others taught it when `learn`), and
/// scored; wrong boundaries printed as `label`.
fn run(
    batch: &[Item],
    words: &[String],
    params: &SegmentationParams,
    learn: Option<&LearnParams>,
    label: &str,
) -> Tally {
    let segment = |item: &Item, learned: &[Vec<Template>]| {
        segment_with_learned_templates(
            std::slice::from_ref(&item.templates),
            learned,
            &item.kappa,
            3,
            item.sequence.motion.fps(),
            params,
        )
    };
    let mut found: Vec<_> = batch.iter().map(|item| segment(item, &[])).collect();
    if let Some(p) = learn {
        let first_round = found
            .iter()
            .zip(batch)
            .map(|(r, item)| r.as_ref().ok().map(|r| (r, item.words.as_slice())));
        let learned = learn::Learned::from_first_round(first_round, p, |e| {
            let item = &batch[e.sequence];
            learn::example_template(&item.kappa, 3, item.sequence.motion.fps(), e, params).ok()
        });
        found = batch
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let sets = learned.for_sequence(i, &item.words, &item.templates, p.sets);
                segment(item, &sets.sets)
            })
            .collect();
    }
    let mut tally = Tally::default();
    for (item, found) in batch.iter().zip(found) {
        let count = item.words.len();
        let found = match found {
            Ok(r) => r,
            Err(e) => {
                eprintln!("  {label}: {:?} failed: {e}", item.words);
                tally.failed += 1;
                tally.total += count - 1;
                continue;
            }
        };
        let cuts = &item.sequence.cuts;
        let frames = found.boundary_frames();
        for b in 0..count - 1 {
            let truth = cuts[b + 1].0;
            let duration = |(a, e): (usize, usize)| e - a;
            let shorter = duration(cuts[b]).min(duration(cuts[b + 1]));
            let tol = ((0.05 * shorter as f64 - 1e-9).ceil() as usize).max(1);
            let (lo, hi) = item.travels[b];
            let right = frames[b].abs_diff(truth) <= tol || (lo..=hi).contains(&frames[b]);
            tally.right += right as usize;
            tally.total += 1;
            tally.graded.push((found.boundary_confidence[b], right));
            tally.errors.push(frames[b] as i64 - truth as i64);
            if !right {
                eprintln!(
                    "  {label}: {}|{}: found {}, true {truth} (tol {tol}, travel {lo}..{hi}, confidence {:.2})",
                    words[item.words[b]],
                    words[item.words[b + 1]],
                    frames[b],
                    found.boundary_confidence[b]
                );
            }
        }
    }
    tally
}

fn pct(right: usize, total: usize) -> f64 {
    100.0 * right as f64 / total.max(1) as f64
}

/// The share wrong of the boundaries below `threshold` and of the others.
fn split(graded: &[(f64, bool)], threshold: f64) -> ((usize, f64), (usize, f64)) {
    let side = |low: bool| {
        let of: Vec<bool> = graded
            .iter()
            .filter(|g| (g.0 < threshold) == low)
            .map(|g| g.1)
            .collect();
        let wrong = of.iter().filter(|ok| !**ok).count();
        (of.len(), pct(wrong, of.len()))
    };
    (side(true), side(false))
}

/// Both writers' words segmented from the other's (across) and from their own other takes
/// (within), first from the hand-cut templates alone, then learning from the batch (the
/// sequences of one template writer and sequence writer: [`learn`]).
fn evaluate(data: &std::path::Path, learn: Option<&LearnParams>, page: Page) -> (Tally, Tally) {
    let takes = load(data);
    let words = shared_words(&takes);
    let params = params();
    let mut across = Tally::default();
    let mut within = Tally::default();
    for t in 0..WRITERS.len() {
        for s in 0..WRITERS.len() {
            let label = format!("{} -> {}", WRITERS[t], WRITERS[s]);
            let r = run(
                &batch(&takes, &words, t, s, &params, page),
                &words,
                &params,
                learn,
                &label,
            );
            eprintln!(
                "templates by {}, sequences by {} ({page:?}): {} of {} boundaries right ({:.1} %), {} failed",
                WRITERS[t],
                WRITERS[s],
                r.right,
                r.total,
                pct(r.right, r.total),
                r.failed
            );
            if t == s { &mut within } else { &mut across }.add(r);
        }
    }
    let learned = if learn.is_some() {
        ", learning from the batch"
    } else {
        ""
    };
    for (name, r) in [("across writers", &across), ("within a writer", &within)] {
        let mut abs: Vec<i64> = r.errors.iter().map(|e| e.abs()).collect();
        abs.sort_unstable();
        let q = |p: f64| {
            abs.get(((abs.len() as f64 - 1.0) * p) as usize)
                .copied()
                .unwrap_or(0)
        };
        let ((low, low_wrong), (high, high_wrong)) =
            split(&r.graded, hstmm::segmentation::DOUBTFUL_CONFIDENCE);
        eprintln!(
            "handwritten words {name}{learned} ({page:?}): {} of {} boundaries right ({:.1} %); error in frames median {}, 90 % {}, worst {}; doubtful {low} ({low_wrong:.1} % wrong), the others {high} ({high_wrong:.1} % wrong)",
            r.right,
            r.total,
            pct(r.right, r.total),
            q(0.5),
            q(0.9),
            q(1.0)
        );
    }
    assert_eq!(across.failed + within.failed, 0);
    (across, within)
}

/// Doubtful boundaries are wrong at least `factor` times as often as the others.
fn confidence_tells(t: &Tally, factor: f64) {
    let ((_, low_wrong), (_, high_wrong)) =
        split(&t.graded, hstmm::segmentation::DOUBTFUL_CONFIDENCE);
    assert!(
        low_wrong >= factor * high_wrong,
        "{low_wrong:.1} % vs {high_wrong:.1} %"
    );
}

/// From the hand-cut templates alone: 88.2 % across writers, 100 % within one (release and
/// debug alike: all 160 sequences run in both; 88.6 % across in the recording's axes, 78.9 %
/// and 99.3 % before κ lifted the pen off the page while it is up, `features::lift_pen_ups`).
#[test]
fn handwritten_words_segmented_across_writers() {
    let Some(data) = common::shared_data("handwritten_words_segmented_across_writers") else {
        return;
    };
    let (across, within) = evaluate(&data, None, Page::Tablet);
    assert_eq!(across.total, 2 * SEQUENCES * 7 / 2);
    common::right_at_least(across.right, across.total, 0.85);
    common::right_at_least(within.right, within.total, 0.99);
    // Doubtful 48.3 % wrong, the others 7.6 %.
    confidence_tells(&across, 3.0);
}

/// Learning from the batch (each sequence from the sure words of the other 39 by the same
/// writer): 95.0 % across writers (as in the recording's axes; 90.7 % before the pen was
/// lifted), within a writer unchanged (100 %).
#[test]
fn handwritten_words_learning_from_the_batch() {
    let Some(data) = common::shared_data("handwritten_words_learning_from_the_batch") else {
        return;
    };
    let (across, within) = evaluate(&data, Some(&LearnParams::default()), Page::Tablet);
    common::right_at_least(across.right, across.total, 0.92);
    common::right_at_least(within.right, within.total, 0.99);
    // Doubtful 71.4 % wrong, the others 3.3 %.
    confidence_tells(&across, 2.0);
}

/// The sequences written on a page turned 25° on the desk and on a board (a z-up capture,
/// three times as large) against the tablet's templates: κ in the page's axes makes every
/// boundary the same as on the tablet (in the recording's axes, measured once: 85.4 % and
/// 36.4 % across writers instead of 88.6 %, 100 % and 55.7 % within a writer; 131 and 7 of
/// the 280 boundaries across writers where they were on the tablet).
#[test]
fn handwritten_words_on_other_pages_are_segmented_alike() {
    let Some(data) = common::shared_data("handwritten_words_on_other_pages_are_segmented_alike")
    else {
        return;
    };
    let (across, within) = evaluate(&data, None, Page::Tablet);
    for page in [Page::Turned, Page::Board] {
        let (a, w) = evaluate(&data, None, page);
        for (on_tablet, there) in [(&across, &a), (&within, &w)] {
            assert_eq!(on_tablet.errors.len(), there.errors.len());
            let alike = on_tablet
                .errors
                .iter()
                .zip(&there.errors)
                .filter(|(x, y)| x == y)
                .count();
            eprintln!(
                "{page:?}: {alike} of {} boundaries where they were on the tablet",
                there.errors.len()
            );
            assert_eq!(alike, there.errors.len(), "{page:?}");
        }
    }
}
