//! Every occurrence of a template's primitive sequence in a long recording ("spotting"; section
//! 2.2's task over a session that performs the movement several times, with rests and other
//! movements between).
//!
//! A streaming pass over the recording at the coarse rate of `segmentation::aligned` aligns the
//! templates of all primitives, in order, open at both ends (subsequence alignment, as
//! Sakurai et al.'s SPRING; here the time between occurrences is a state of its own), after a
//! first pass that gives every sample its unmatched cost:
//!
//! - a sample inside an occurrence costs its distance to the template sample it is aligned
//!   with, with the steps, holds and skips of `segmentation::refine`, except that
//!   - a hold of a template sample (a pause before or after a primitive, at its first or
//!     last sample, or a slower passage inside it) costs at least what unmatched time does
//!     there, so that an occurrence does not reach over the rests and other movements beside
//!     it, nor sit out a rest on a template sample that resembles it;
//!   - a skip also costs half the skipped template samples' distances to the sample (a
//!     symmetric step), so that squeezing a primitive into a few samples of a rest costs
//!     about what aligning it there would;
//!   - a primitive takes at most [`SpotParams::max_slowdown`] times its template's samples,
//!     its pauses left out, so that one occurrence does not stretch over several
//!     performances;
//! - a sample between occurrences costs [`SpotParams::unmatched_ratio`] times its distance to
//!   the nearest template sample, of any primitive and in any order (a filler that explains
//!   every sample by whichever pose and speed of the templates is closest, as keyword
//!   spotting's garbage model), plus [`SpotParams::unmatched_floor`]: a stretch becomes an
//!   occurrence where aligning it with the templates in order costs less than that ratio of
//!   explaining it without order. The threshold so follows how well this performer's poses
//!   match the templates at all (another style, another figure), and a rest the templates end
//!   in is cheap to leave unmatched;
//! - with [`SpotParams::partial`], an occurrence may start at a later primitive or stop after
//!   an earlier one, charged [`SpotParams::partial_charge`] × the recording's mean unmatched
//!   cost for every template sample of the primitives it lacks, and holding at least half of
//!   them: a performance that stops halfway is found with the primitives it has, while one
//!   primitive-like movement alone is not worth the charge for the rest.
//!
//! The pass keeps one cell per template sample (the least cost of a path through it and where
//! that path's occurrence started) and a shared list of the occurrences before it, besides
//! two numbers per coarse sample (its unmatched cost and their running sum): time linear in
//! the recording, and no cost matrix. Without the slowdown bound the labelling
//! is the exact optimum a full cost matrix would give; with it, each cell keeps its cheapest
//! path (the usual approximation of duration-bounded alignment). Each path also keeps where it
//! entered each primitive (a shared list, one entry per primitive). Each occurrence is then
//! segmented as [`super::segment_with_learned_templates`] segments a single performance, with
//! the same refinement, confidences and alternatives, within its stretch (and a margin), each
//! primitive searched for near where the pass placed it (within half the placed length either
//! side) and anywhere in the window only where nothing fits there.

use serde::{Deserialize, Serialize};

mod stream;

use super::aligned::{coarse_rate_hz, primitive_confidences, segment_within, Sampled};
use super::refine;
use super::{same_dims, Segment, Segmentation, SegmentationError, SegmentationParams, Template};

/// Settings of spotting (on top of [`SegmentationParams`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpotParams {
    /// A coarse sample between occurrences costs this many times its distance to the nearest
    /// template sample (the module's doc).
    pub unmatched_ratio: f64,
    /// ... plus this, in the alignment's units (`segmentation::refine`'s distance of normalised
    /// samples).
    pub unmatched_floor: f64,
    /// Whether an occurrence may lack primitives at its start or end (it holds at least half
    /// of them).
    pub partial: bool,
    /// A partial occurrence costs this share of the recording's mean unmatched cost per
    /// sample for every template sample of the primitives it lacks.
    pub partial_charge: f64,
    /// A primitive may be performed at most this many times as slowly as its template (its
    /// pauses before and after left out): one occurrence does not stretch over several
    /// performances and what lies between them.
    pub max_slowdown: f64,
    /// Occurrences less sure than this ([`Occurrence::confidence`]) are left out: their time
    /// is unmatched.
    pub min_confidence: f64,
}

impl Default for SpotParams {
    fn default() -> Self {
        Self {
            unmatched_ratio: 2.0,
            unmatched_floor: 0.05,
            partial: true,
            partial_charge: 0.5,
            max_slowdown: 3.0,
            min_confidence: 0.0,
        }
    }
}

impl SpotParams {
    /// The first setting out of range, named with its value.
    pub fn validate(&self) -> Result<(), SegmentationError> {
        let checks = [
            ("unmatched_ratio", self.unmatched_ratio, 1.0..=1e3),
            ("unmatched_floor", self.unmatched_floor, 0.0..=1e3),
            ("partial_charge", self.partial_charge, 0.0..=1e3),
            ("max_slowdown", self.max_slowdown, 1.0..=1e3),
            ("min_confidence", self.min_confidence, 0.0..=1.0),
        ];
        match checks.iter().find(|(_, v, range)| !range.contains(v)) {
            Some(&(name, value, _)) => Err(SegmentationError::BadSpotParams { name, value }),
            None => Ok(()),
        }
    }
}

/// One occurrence of the template's primitives (or of some of them, [`Occurrence::partial`]).
#[derive(Debug, Clone)]
pub struct Occurrence {
    /// The first primitive it holds (0 unless it starts part-way).
    pub first_primitive: usize,
    /// Whether it lacks primitives at its start or end.
    pub partial: bool,
    /// Its primitives, refined within its stretch: frames of the whole recording, primitive
    /// numbers of the template (`first_primitive..`).
    pub segmentation: Segmentation,
    /// The coarse pass's mean alignment cost per sample over its stretch.
    pub match_cost: f64,
    /// In [0, 1]: 1 - its alignment cost / the cost of its stretch left unmatched, how
    /// clearly it is cheaper than time nothing explains.
    pub confidence: f64,
}

impl Occurrence {
    /// Its first and last frame: where its first primitive starts and its last ends.
    pub fn frames(&self) -> (usize, usize) {
        let s = &self.segmentation.segments;
        (
            s.first().map_or(0, |s| s.start),
            s.last().map_or(0, |s| s.end),
        )
    }
}

/// Every occurrence in one recording.
#[derive(Debug, Clone)]
pub struct Spotting {
    /// In time order, never overlapping.
    pub occurrences: Vec<Occurrence>,
    /// Frames `[start, end]` (inclusive) outside every occurrence.
    pub unmatched: Vec<(usize, usize)>,
    /// Stretches the coarse pass found that the refinement could not segment, or whose
    /// refinement performs fewer than half the template's primitives (a primitive squeezed or
    /// mostly at rest is not performed), and why.
    pub dropped: Vec<((usize, usize), String)>,
    pub frames: usize,
}

/// What the coarse pass found: primitives `first..=last` between samples `start..=end`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Found {
    pub(super) first: usize,
    pub(super) last: usize,
    pub(super) start: usize,
    pub(super) end: usize,
    /// Alignment cost of its samples (charges left out).
    pub(super) cost: f64,
    /// The cost of its samples left unmatched.
    pub(super) unmatched: f64,
    /// The sample it entered each of its levels at (`first..=last`).
    pub(super) level_starts: Vec<usize>,
}

/// Every occurrence of `sets`' primitive sequence (each set one cut example, as for
/// [`super::segment_with_learned_templates`]) in a recording's κ. `progress` is told the frames the
/// streaming pass has gone through.
pub fn spot(
    sets: &[Vec<Template>],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
    spot: &SpotParams,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Spotting, SegmentationError> {
    let Some(first_set) = sets.first() else {
        return Err(SegmentationError::NoTemplates);
    };
    spot.validate()?;
    params
        .refine
        .validate()
        .map_err(|(name, value)| SegmentationError::BadRefineParams { name, value })?;
    let count = first_set.len();
    if let Some((set, other)) = sets.iter().enumerate().find(|(_, s)| s.len() != count) {
        return Err(SegmentationError::TemplateSetsDiffer {
            set,
            primitives: other.len(),
            first: count,
        });
    }
    for set in sets {
        same_dims(set, dims)?;
    }
    let frames = kappa.len() / dims.max(1);
    if frames < 2 || count == 0 {
        return Err(SegmentationError::SequenceTooShort {
            features: frames,
            primitives: count,
        });
    }
    // Shorter than the shortest primitive: nothing could be in it.
    let shortest_frames = sets
        .iter()
        .flatten()
        .map(|t| (t.smooth.len() / dims.max(1)) as f64 * fps / t.fps)
        .fold(f64::INFINITY, f64::min);
    if (frames as f64) < shortest_frames {
        return Err(SegmentationError::ShorterThanAPrimitive {
            frames,
            shortest: shortest_frames.round() as usize,
        });
    }
    let rp = &params.refine;
    let mut kin = crate::features::kinematics(kappa, dims, fps, &params.features)?;
    kin.raw = Vec::new();
    let norm = refine::normalisation(&kin.smooth, &kin.velocity, dims);
    let every: Vec<&Vec<Template>> = sets.iter().collect();
    let rate_hz = coarse_rate_hz(sets, dims, rp);
    let coarse = Sampled::new(&kin, dims, fps, &every, &norm, rate_hz, rp);
    // Which frames are at rest: a primitive placed on a rest is not performed there.
    let at_rest = refine::rest_samples(&kin.velocity, dims, 0..frames, &norm, rp);
    drop(kin);
    if u32::try_from(coarse.samples).is_err() {
        return Err(SegmentationError::TooLarge {
            primitives: count,
            samples: coarse.samples,
            limit: u32::MAX as usize,
        });
    }
    let found = stream::stream(&coarse, spot, rp, &|sample| progress(sample * coarse.step));
    progress(frames);
    // Each stretch segmented on its own, within a margin that stops at its neighbours.
    let step = coarse.step;
    let stretches: Vec<(Found, (usize, usize))> = found
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let (a, b) = (f.start * step, ((f.end + 1) * step).min(frames) - 1);
            let margin = (2 * step).max((b - a) / 20);
            // The time between two stretches is shared out at its middle, so that no two
            // windows (and no two occurrences) overlap.
            let middle = |before: &Found, after: &Found| {
                (((before.end + 1) * step).min(frames) + (after.start * step).min(frames)) / 2
            };
            let lo = i.checked_sub(1).map_or(0, |p| middle(&found[p], f));
            let hi = found
                .get(i + 1)
                .map_or(frames, |n| middle(f, n))
                .saturating_sub(1);
            (
                f.clone(),
                (a.saturating_sub(margin).max(lo), (b + margin).min(hi)),
            )
        })
        .collect();
    let threads = crate::parallel::cores();
    let refined = crate::parallel::map(stretches, threads, |(f, (lo, hi))| {
        let part: Vec<Vec<Template>> = sets.iter().map(|s| s[f.first..=f.last].to_vec()).collect();
        let window = &kappa[lo * dims..(hi + 1) * dims];
        let samples = (f.end - f.start + 1) as f64;
        // Near the pass's placement; anywhere in the window where nothing fits there.
        let ranges = placed_ranges(&f, step, (lo, hi));
        segment_within(&part, &[], window, dims, fps, params, ranges.as_deref())
            .or_else(|_| segment_within(&part, &[], window, dims, fps, params, None))
            .map(|mut s| {
                let (front, back) = squeezed_ends(&s, &part, &f, count, dims, fps);
                s = without_ends(s, front, back);
                let f = Found {
                    first: f.first + front,
                    last: f.last - back,
                    ..f
                };
                for seg in &mut s.segments {
                    seg.primitive += f.first;
                    seg.start += lo;
                    seg.end += lo;
                }
                for a in s.boundary_alternative.iter_mut().flatten() {
                    *a += lo;
                }
                let match_cost = f.cost / samples;
                Occurrence {
                    first_primitive: f.first,
                    partial: f.first > 0 || f.last + 1 < count,
                    segmentation: s,
                    match_cost,
                    confidence: (1.0 - f.cost / f.unmatched.max(1e-12)).clamp(0.0, 1.0),
                }
            })
            .map_err(|e| ((lo, hi), e.to_string()))
    })
    .ok_or(SegmentationError::NoAlignment {
        samples: coarse.samples,
    })?;
    let mut occurrences = Vec::new();
    let mut dropped = Vec::new();
    for r in refined {
        match r {
            Ok(o) if o.confidence >= spot.min_confidence => {
                let shortest = |k: usize| shortest_template_frames(sets, k, dims, fps);
                let held = performed(&o.segmentation.segments, shortest, &at_rest);
                let needed = count.div_ceil(2);
                if held >= needed {
                    occurrences.push(o);
                } else {
                    let why = format!(
                        "performs {held} of the template's {count} primitives, at least \
                         {needed} needed (the others squeezed into a third of their template's \
                         duration, or with most of their frames at rest)"
                    );
                    dropped.push((o.frames(), why));
                }
            }
            Ok(_) => {}
            Err(e) => dropped.push(e),
        }
    }
    let unmatched = unmatched_spans(&occurrences, frames);
    Ok(Spotting {
        occurrences,
        unmatched,
        dropped,
        frames,
    })
}

/// Every occurrence of primitive `primitive` alone (as [`spot`] with a one-primitive template).
#[allow(clippy::too_many_arguments)]
pub fn spot_primitive(
    sets: &[Vec<Template>],
    primitive: usize,
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
    spot_params: &SpotParams,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Spotting, SegmentationError> {
    let primitives = sets.first().map_or(0, Vec::len);
    if primitive >= primitives {
        return Err(SegmentationError::NoSuchPrimitive {
            primitive,
            primitives,
        });
    }
    let one: Vec<Vec<Template>> = sets
        .iter()
        .filter_map(|s| s.get(primitive).cloned().map(|t| vec![t]))
        .collect();
    let mut found = spot(&one, kappa, dims, fps, params, spot_params, progress)?;
    for o in &mut found.occurrences {
        o.first_primitive = primitive;
        for s in &mut o.segmentation.segments {
            s.primitive = primitive;
        }
    }
    Ok(found)
}

/// The refinement searches each primitive within this share of the length the streaming pass
/// placed it over, either side of there (and two coarse samples more).
const PLACEMENT_MARGIN: f64 = 0.5;

/// Per primitive of a stretch, the frames of its window (`[lo, hi]` of the recording) the
/// refinement searches it in: where the streaming pass placed it, widened by
/// [`PLACEMENT_MARGIN`]. `None` when the pass's placement is incomplete.
fn placed_ranges(f: &Found, step: usize, (lo, hi): (usize, usize)) -> Option<Vec<(usize, usize)>> {
    let n = f.level_starts.len();
    if n != f.last + 1 - f.first {
        return None;
    }
    let ranges = (0..n)
        .map(|q| {
            let a = f.level_starts[q] * step;
            let b = f
                .level_starts
                .get(q + 1)
                .map_or((f.end + 1) * step, |&x| x * step);
            let m = (PLACEMENT_MARGIN * b.saturating_sub(a) as f64) as usize + 2 * step;
            (
                a.saturating_sub(m).saturating_sub(lo).min(hi - lo),
                (b + m).saturating_sub(lo).min(hi - lo),
            )
        })
        .collect();
    Some(ranges)
}

/// A partial occurrence's primitive at an open end performed more than this many times as
/// fast as its fastest template is not evidence of it: the alignment squeezed it into a rest
/// or a movement beside the occurrence, as no dearer than the charge for lacking it.
const EDGE_SPEEDUP: f64 = 3.0;

/// Whether `seg` lasts less than its shortest template's `shortest_frames` over
/// [`EDGE_SPEEDUP`].
fn squeezed_into(seg: &Segment, shortest_frames: f64) -> bool {
    ((seg.end - seg.start) as f64) * EDGE_SPEEDUP < shortest_frames
}

/// How many primitives at the open front and back of a partial occurrence's segmentation are
/// squeezed ([`EDGE_SPEEDUP`]), keeping at least half the template's.
fn squeezed_ends(
    s: &Segmentation,
    part: &[Vec<Template>],
    f: &Found,
    count: usize,
    dims: usize,
    fps: f64,
) -> (usize, usize) {
    let squeezed = |k: usize| {
        let shortest = shortest_template_frames(part, k, dims, fps);
        s.segments
            .get(k)
            .is_some_and(|seg| squeezed_into(seg, shortest))
    };
    let n = s.segments.len();
    let keep = count.div_ceil(2);
    let (mut front, mut back) = (0, 0);
    if f.last + 1 < count {
        while n - front - back > keep && squeezed(n - 1 - back) {
            back += 1;
        }
    }
    if f.first > 0 {
        while n - front - back > keep && squeezed(front) {
            front += 1;
        }
    }
    (front, back)
}

/// How many of `segments` (an occurrence's primitives) are performed: a primitive squeezed as
/// [`squeezed_ends`] sees it ([`EDGE_SPEEDUP`] times as fast as its fastest template, which
/// lasts `shortest_frames(primitive)`) or with most of its frames at rest (`at_rest`, per frame
/// of the recording: the refinement's rest speed) is not. The coarse pass's charge for a
/// partial occurrence asks it to hold at least half the template's primitives; one that places
/// them on the rests and the other movements beside a performance (its alignment there no
/// dearer than the charge for lacking them) holds them in name only, and is not an occurrence.
/// On the real evaluation (120 long recordings, when it was introduced): 29 false occurrences
/// → 19 and 353 of 360 performances found → 347; on 240 other draws not used to make it:
/// 53 → 25 and 705 of 720 → 695.
fn performed(
    segments: &[Segment],
    shortest_frames: impl Fn(usize) -> f64,
    at_rest: &[bool],
) -> usize {
    segments
        .iter()
        .filter(|seg| {
            let squeezed = squeezed_into(seg, shortest_frames(seg.primitive));
            let frames = seg.end + 1 - seg.start;
            let resting = at_rest
                .get(seg.start..=seg.end)
                .map_or(0, |r| r.iter().filter(|&&b| b).count());
            !squeezed && 2 * resting <= frames
        })
        .count()
}

/// The frames (at `fps`) of primitive `k`'s shortest template in `sets`.
fn shortest_template_frames(sets: &[Vec<Template>], k: usize, dims: usize, fps: f64) -> f64 {
    sets.iter()
        .filter_map(|set| set.get(k))
        .map(|t| (t.smooth.len() / dims.max(1)) as f64 * fps / t.fps)
        .fold(f64::INFINITY, f64::min)
}

/// `s` without its first `front` and last `back` primitives (and the boundaries beside them).
fn without_ends(mut s: Segmentation, front: usize, back: usize) -> Segmentation {
    let n = s.segments.len();
    if front == 0 && back == 0 || front + back >= n {
        return s;
    }
    let keep = front..n - back;
    s.segments = s.segments[keep.clone()].to_vec();
    s.template_set = s.template_set[keep].to_vec();
    let boundaries = front..n - 1 - back;
    s.boundary_confidence = s.boundary_confidence[boundaries.clone()].to_vec();
    s.boundary_alternative = s.boundary_alternative[boundaries].to_vec();
    // The primitives' own confidences now end at the kept boundaries.
    s.confidence = primitive_confidences(&s.boundary_confidence, s.segments.len());
    s
}

/// Frames outside every occurrence.
fn unmatched_spans(occurrences: &[Occurrence], frames: usize) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut next = 0;
    for o in occurrences {
        let (a, b) = o.frames();
        if a > next {
            spans.push((next, a - 1));
        }
        next = next.max(b + 1);
    }
    if next < frames {
        spans.push((next, frames - 1));
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_primitive_is_searched_near_where_the_pass_placed_it() {
        // Three primitives entered at coarse samples 10, 20 and 40, the last ending at 59; 3
        // frames a sample; the window frames 20-200 of the recording.
        let f = Found {
            first: 0,
            last: 2,
            start: 10,
            end: 59,
            cost: 0.0,
            unmatched: 0.0,
            level_starts: vec![10, 20, 40],
        };
        let ranges = placed_ranges(&f, 3, (20, 200)).unwrap();
        // Primitive 0 over frames 30-60: 15 + 6 frames either side, clipped at the window's
        // start; frames of the window.
        assert_eq!(ranges[0], (0, 60 + 21 - 20));
        // Primitive 1 over frames 60-120, 36 either side; primitive 2 over 120-180, clipped.
        assert_eq!(ranges[1], (60 - 36 - 20, 120 + 36 - 20));
        assert_eq!(ranges[2], (120 - 36 - 20, 180));
        // Every range holds the pass's placement of its primitive.
        for (q, &(a, b)) in ranges.iter().enumerate() {
            let start = f.level_starts[q] * 3 - 20;
            assert!(a <= start && start <= b, "{q}: {a}..{b}");
        }
        // A placement that lacks a primitive gives no ranges.
        let lacking = Found {
            level_starts: vec![10, 20],
            ..f
        };
        assert_eq!(placed_ranges(&lacking, 3, (20, 200)), None);
    }

    #[test]
    fn primitives_squeezed_or_at_rest_are_not_performed() {
        let seg = |primitive, start, end| Segment {
            primitive,
            start,
            end,
            delta: 0.0,
        };
        // Every template 90 frames; frames 100-199 at rest.
        let at_rest: Vec<bool> = (0..400).map(|f| (100..200).contains(&f)).collect();
        let shortest = |_: usize| 90.0;
        let segments = [
            seg(0, 0, 99),    // moving throughout: performed
            seg(1, 100, 189), // all at rest
            seg(2, 190, 220), // lasts 30 frames, a third of 90 (not squeezed); 10 of 31 at rest
            seg(3, 221, 249), // lasts 28 frames: squeezed
            seg(4, 150, 260), // 50 of 111 frames at rest: performed
        ];
        assert_eq!(performed(&segments, shortest, &at_rest), 3);
        // Half the frames at rest is still performed; more is not.
        assert_eq!(performed(&[seg(0, 150, 249)], shortest, &at_rest), 1);
        assert_eq!(performed(&[seg(0, 149, 247)], shortest, &at_rest), 0);
        // Frames beyond the recording count as moving (never the case in `spot`).
        assert_eq!(performed(&[seg(0, 350, 449)], shortest, &at_rest), 1);
    }
}
