//! Segmentation of a sequence by aligning whole trajectories (section 2.2's task with
//! section 2.3's correspondence): the passes that [`super::refine`]'s programme runs in (coarse
//! over the whole sequence, again with the templates adapted to it, then at the full rate
//! around that) and the segmentation they give, with a confidence and an alternative for
//! every boundary. Eqs. 1-4 ([`super::segment_sequence`]) are not needed for it.

use super::refine::{self, Normalisation, RefineParams};
use super::{
    adapt, boundary_frame, boundary_frames, cycle, same_dims, templates_from_cuts, Segment,
    SegmentationError, SegmentationParams, Template,
};

/// A segmentation of one sequence by aligning whole trajectories (the `refine` module's doc):
/// first coarsely over the whole sequence, then at the full rate around that. Eqs. 1-4
/// ([`super::segment_sequence`]) are not needed for it; their δ curves are for display.
#[derive(Debug, Clone)]
pub struct Segmentation {
    /// The primitives as refined, each from where it starts moving to where it stops (a pause
    /// between two belongs to neither); `delta` is the mean alignment cost per sample.
    pub segments: Vec<Segment>,
    /// Per primitive, which template set's template matched it.
    pub template_set: Vec<usize>,
    /// Per primitive, in [0, 1]: the lesser of its boundaries' confidences.
    pub confidence: Vec<f64>,
    /// Per boundary between primitives l and l + 1 (at [`Segmentation::boundary_frames`]),
    /// in [0, 1].
    pub boundary_confidence: Vec<f64>,
    /// Per boundary, the frame where the best segmentation with it elsewhere (beyond 5 % of
    /// its primitives' durations and the rest it lies in, within the fine search's reach)
    /// puts it: where to look when it is doubtful. `None` where nothing else fits.
    pub boundary_alternative: Vec<Option<usize>>,
}

impl Segmentation {
    /// The frame of every boundary, in the order of [`Segmentation::boundary_confidence`]
    /// ([`boundary_frames`]).
    pub fn boundary_frames(&self) -> Vec<usize> {
        boundary_frames(&self.segments)
    }
}

/// Segments a sequence κ from a template recording's κ cut by hand at `cuts`.
pub fn segment(
    template_kappa: &[f64],
    cuts: &[(usize, usize)],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
) -> Result<Segmentation, SegmentationError> {
    let templates = templates_from_cuts(template_kappa, dims, fps, cuts, params)?;
    segment_with_templates(&[templates], kappa, dims, fps, params)
}

/// Segments a sequence κ from one or more template sets (each the primitives of one cut
/// example, in the same order; other performers or styles) by aligning whole trajectories
/// (the `refine` module's doc): each primitive is aligned with whichever set's template fits it
/// best.
pub fn segment_with_templates(
    sets: &[Vec<Template>],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
) -> Result<Segmentation, SegmentationError> {
    segment_with_learned_templates(sets, &[], kappa, dims, fps, params)
}

/// As [`segment_with_templates`], with more template sets (`learned`, numbered after `sets`
/// in [`SegmentationError::TemplateSetsDiffer`]) cut automatically ([`super::learn`]): the coarse
/// search over the whole sequence and the templates' adaptation to it use every set alike;
/// at the full rate, where the boundaries are placed, a learned template costs
/// [`RefineParams::learned_surcharge`] more per sample than a hand-cut one, so it is used
/// where it fits clearly better. A learned template finds a primitive that a style moves
/// differently, but its ends are only as precise as the segmentation that cut it. On the
/// real cross-style evaluation with one hand-cut style (652 of 735 boundaries right without
/// learning; examples at a confidence of 0.5): learned sets in the whole alignment at no
/// surcharge 675, in the coarse search alone 682, at the full rate with the surcharge 690
/// (0.07 / 0.1 / 0.12 / 0.15 / 0.2 / 0.3 per sample: 686 / 690 / 692 / 690 / 686 / 683; the
/// surcharge in the coarse search too: 684); three hand-cut styles: 687 in the search alone,
/// 688 with the surcharge. With [`super::learn::LearnParams`]' default examples: 694 and 689.
pub fn segment_with_learned_templates(
    sets: &[Vec<Template>],
    learned: &[Vec<Template>],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
) -> Result<Segmentation, SegmentationError> {
    segment_within(sets, learned, kappa, dims, fps, params, None)
}

/// As [`segment_with_learned_templates`], each primitive searched for only within its range of
/// frames (`[first, last]`, one per primitive) when `ranges` are given.
pub(super) fn segment_within(
    sets: &[Vec<Template>],
    learned: &[Vec<Template>],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
    ranges: Option<&[(usize, usize)]>,
) -> Result<Segmentation, SegmentationError> {
    let Some(first_set) = sets.first() else {
        return Err(SegmentationError::NoTemplates);
    };
    params
        .refine
        .validate()
        .map_err(|(name, value)| SegmentationError::BadRefineParams { name, value })?;
    let count = first_set.len();
    let every: Vec<&Vec<Template>> = sets.iter().chain(learned).collect();
    if let Some((set, other)) = every.iter().enumerate().find(|(_, s)| s.len() != count) {
        return Err(SegmentationError::TemplateSetsDiffer {
            set,
            primitives: other.len(),
            first: count,
        });
    }
    for set in &every {
        same_dims(set, dims)?;
    }
    let frames = kappa.len() / dims.max(1);
    let rp = &params.refine;
    // Each pass keeps a few numbers per primitive and sample: bounded before anything is made.
    let full_samples = frames.div_ceil(frames_per_sample(fps, rp.rate_hz));
    if count.saturating_mul(full_samples) > MAX_PRIMITIVE_SAMPLES {
        return Err(SegmentationError::TooLarge {
            primitives: count,
            samples: full_samples,
            limit: MAX_PRIMITIVE_SAMPLES,
        });
    }
    let kin = crate::features::kinematics(kappa, dims, fps, &params.features)?;
    if frames < 2 {
        return Err(SegmentationError::SequenceTooShort {
            features: frames,
            primitives: count,
        });
    }
    let norm = refine::normalisation(&kin.smooth, &kin.velocity, dims);
    let fdims = 2 * dims;
    // Where each primitive is: the whole sequence searched at a coarse rate, fine enough that
    // the shortest template keeps a few samples.
    let coarse_rate_hz = coarse_rate_hz(sets, dims, rp);
    let coarse = Sampled::new(&kin, dims, fps, &every, &norm, coarse_rate_hz, rp);
    let last_sample = coarse.samples - 1;
    let whole: Vec<(usize, usize)> = match ranges {
        Some(r) if r.len() == count => r
            .iter()
            .map(|&(a, b)| {
                (
                    (a / coarse.step).min(last_sample),
                    (b / coarse.step).min(last_sample),
                )
            })
            .collect(),
        _ => vec![(0, last_sample); count],
    };
    // The full rate's features are made meanwhile on another core, and then (for the
    // adaptation) the placement positions alone give.
    let (rough, (fine, by_position)) = crate::parallel::join(
        || refine::align(&coarse.seq, fdims, &coarse.levels(), &whole, rp),
        || {
            // Every set at the full rate too, a learned template costing more per sample
            // than a hand-cut one (a learned set's stand-in for a primitive without
            // examples, the hand-cut template surcharged, is never chosen over it).
            let mut fine = Sampled::new(&kin, dims, fps, &every, &norm, rp.rate_hz, rp);
            for level in &mut fine.templates {
                for t in level.iter_mut().skip(sets.len()) {
                    t.surcharge = rp.learned_surcharge;
                }
            }
            (
                fine,
                rp.adapt.then(|| coarse.positions_placement(rp)).flatten(),
            )
        },
    );
    let rough = rough
        .ok_or(SegmentationError::NoAlignment {
            samples: coarse.samples,
        })?
        .levels;
    // Once more with each template mapped onto the pose and amplitude of its placement, and
    // the same from the placement positions alone give and from the ones its doubtful
    // boundaries suggest, the cheapest winning.
    let rough = if rp.adapt {
        let rest = coarse.rest(&kin, &norm, rp);
        coarse.adapted_placement(&rest, rough, by_position, rp)
    } else {
        rough
    };
    // Its boundaries at the full rate, within `band` template durations of there.
    let (step, samples) = (fine.step, fine.samples);
    let bands = fine.bands_around(&rough, coarse.step, rp.band);
    // Rest only matters for the confidences (the fine pass's, and the coarse search's above).
    let rest = fine.rest(&kin, &norm, rp);
    // The full rate's templates mapped onto the coarse placement, at the full rate.
    let mapped = rp.adapt.then(|| {
        let placed: Vec<(usize, usize)> = moving(&rough)
            .iter()
            .map(|&(a, b)| (a * coarse.step / step, b * coarse.step / step))
            .collect();
        adapt::adapted(&fine.templates, &fine.seq, fdims, &placed)
    });
    let levels = mapped.as_deref().map_or_else(|| fine.levels(), levels_of);
    let refined = refine::refine(&fine.seq, fdims, &rest, &levels, &bands, 0, rp)
        .ok_or(SegmentationError::NoAlignment { samples })?;
    // A fine sample's frame (within the recording).
    let frame = |sample: usize| (sample * step).min(frames - 1);
    // Each primitive where it moves: a pause between two primitives belongs to neither.
    let mut segments: Vec<Segment> = refined
        .levels
        .iter()
        .enumerate()
        .map(|(l, level)| Segment {
            primitive: l,
            start: frame(level.active_start),
            end: frame(level.active_end),
            delta: level.cost,
        })
        .collect();
    // At the full rate, where each movement really starts and settles.
    super::stops::extend_to_stops(&mut segments, &kin.velocity, dims);
    let b = &refined.boundary_confidence;
    let confidence = primitive_confidences(b, count);
    Ok(Segmentation {
        segments,
        template_set: refined.levels.iter().map(|l| l.template).collect(),
        confidence,
        boundary_confidence: refined.boundary_confidence,
        boundary_alternative: refined
            .boundary_alternative
            .iter()
            .map(|a| a.map(|(stops, starts)| boundary_frame(frame(stops), frame(starts))))
            .collect(),
    })
}

/// Per primitive of `count`, the lesser of its boundaries' confidences (`boundary`: one per
/// boundary between neighbours; 1 where a primitive has none on a side).
pub(super) fn primitive_confidences(boundary: &[f64], count: usize) -> Vec<f64> {
    (0..count)
        .map(|l| {
            let before = l.checked_sub(1).and_then(|k| boundary.get(k)).copied();
            let after = boundary.get(l).copied();
            before.unwrap_or(1.0).min(after.unwrap_or(1.0))
        })
        .collect()
}

/// Primitives times sequence samples the alignment takes on (each of its two passes keeps 40
/// bytes per primitive and sample: 160 MB at this limit).
const MAX_PRIMITIVE_SAMPLES: usize = 4_000_000;

/// The coarse alignment samples the shortest template at least this many times.
const COARSE_SAMPLES_PER_TEMPLATE: f64 = 8.0;

/// The coarse search's rate: [`RefineParams::coarse_rate_hz`], or finer so that the shortest
/// of `sets`' templates keeps [`COARSE_SAMPLES_PER_TEMPLATE`] samples, never above `rate_hz`.
pub(super) fn coarse_rate_hz(sets: &[Vec<Template>], dims: usize, rp: &RefineParams) -> f64 {
    let shortest_s = sets
        .iter()
        .flatten()
        .map(|t| (t.smooth.len() / dims.max(1)).saturating_sub(1) as f64 / t.fps)
        .fold(f64::INFINITY, f64::min);
    rp.coarse_rate_hz
        .max(COARSE_SAMPLES_PER_TEMPLATE / shortest_s)
        .min(rp.rate_hz)
}

/// Recording frames per alignment sample at `rate_hz` (decimation, never interpolation).
fn frames_per_sample(fps: f64, rate_hz: f64) -> usize {
    ((fps / rate_hz.max(1e-9)).round() as usize).max(1)
}

/// The sequence and every set's templates as features at one sample rate.
pub(super) struct Sampled {
    /// κ's coordinates (a sample has twice as many features).
    pub(super) dims: usize,
    /// Sequence frames per sample.
    pub(super) step: usize,
    pub(super) samples: usize,
    pub(super) seq: Vec<refine::Feature>,
    /// Per primitive, one template per set.
    pub(super) templates: Vec<Vec<refine::TemplateSamples>>,
}

impl Sampled {
    pub(super) fn new(
        kin: &crate::features::Kinematics,
        dims: usize,
        fps: f64,
        sets: &[&Vec<Template>],
        norm: &Normalisation,
        rate_hz: f64,
        rp: &RefineParams,
    ) -> Self {
        let frames = kin.smooth.len() / dims.max(1);
        let step = frames_per_sample(fps, rate_hz);
        let samples = frames.div_ceil(step);
        let at = || (0..samples).map(|i| i * step);
        let rate = fps / step as f64;
        let count = sets.first().map_or(0, |s| s.len());
        Sampled {
            dims,
            step,
            samples,
            seq: refine::feature_samples(&kin.smooth, &kin.velocity, dims, at(), norm, rp),
            templates: (0..count)
                .map(|l| {
                    sets.iter()
                        .map(|set| template_samples(&set[l], dims, rate, rp))
                        .collect()
                })
                .collect(),
        }
    }

    /// Where each primitive is searched: within `band` of its longest template's durations
    /// of where `placed` (in samples of `placed_step` frames) put it; a stretch left between
    /// two primitives is searched by both.
    pub(super) fn bands_around(
        &self,
        placed: &[refine::RefinedLevel],
        placed_step: usize,
        band: f64,
    ) -> Vec<(usize, usize)> {
        let fdims = 2 * self.dims;
        let mut bands: Vec<(usize, usize)> = placed
            .iter()
            .zip(&self.templates)
            .map(|(level, templates)| {
                let longest = templates
                    .iter()
                    .map(|t| t.values.len() / fdims.max(1))
                    .max()
                    .unwrap_or(0);
                let reach = (band * longest as f64).ceil() as usize;
                let lo = level.first * placed_step / self.step;
                let hi = ((level.last + 1) * placed_step).div_ceil(self.step);
                (lo.saturating_sub(reach), (hi + reach).min(self.samples - 1))
            })
            .collect();
        for l in 1..bands.len() {
            let (hi, lo) = (bands[l - 1].1, bands[l].0);
            if hi < lo {
                bands[l - 1].1 = lo;
                bands[l].0 = hi;
            }
        }
        bands
    }

    fn levels(&self) -> Vec<Vec<&refine::TemplateSamples>> {
        levels_of(&self.templates)
    }

    /// Whether each sample is at rest ([`refine::rest_samples`]).
    fn rest(
        &self,
        kin: &crate::features::Kinematics,
        norm: &Normalisation,
        rp: &RefineParams,
    ) -> Vec<bool> {
        let at = (0..self.samples).map(|i| i * self.step);
        refine::rest_samples(&kin.velocity, self.dims, at, norm, rp)
    }
}

/// Each level's templates, borrowed.
pub(super) fn levels_of(
    templates: &[Vec<refine::TemplateSamples>],
) -> Vec<Vec<&refine::TemplateSamples>> {
    templates.iter().map(|ts| ts.iter().collect()).collect()
}

/// A template's trajectory at `rate` samples per second (linear interpolation), as features.
fn template_samples(
    t: &Template,
    dims: usize,
    rate: f64,
    params: &RefineParams,
) -> refine::TemplateSamples {
    let frames = t.smooth.len() / dims.max(1);
    let duration_s = frames.saturating_sub(1) as f64 / t.fps;
    let count = ((duration_s * rate).round() as usize + 1).max(2);
    let mut smooth = Vec::with_capacity(count * dims);
    let mut velocity = Vec::with_capacity(count * dims);
    for k in 0..count {
        let x = k as f64 / (count - 1) as f64 * frames.saturating_sub(1) as f64;
        let (a, b, u) = crate::time_axis::bracket(frames, x);
        for c in 0..dims {
            smooth.push(t.smooth[a * dims + c] * (1.0 - u) + t.smooth[b * dims + c] * u);
            velocity.push(t.velocity[a * dims + c] * (1.0 - u) + t.velocity[b * dims + c] * u);
        }
    }
    let values =
        refine::feature_samples(&smooth, &velocity, dims, 0..count, &t.normalisation, params);
    let points = refine::points_of(dims);
    let cycle = cycle::cycle_of(&values, 2 * dims, rate, |a, b| {
        refine::distance(a, b, points)
    });
    refine::TemplateSamples {
        values,
        cycle,
        surcharge: 0.0,
    }
}

/// Where each placed level moves (first and last sample, its pauses left out).
pub(super) fn moving(levels: &[refine::RefinedLevel]) -> Vec<(usize, usize)> {
    levels
        .iter()
        .map(|l| (l.active_start, l.active_end))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three reaching moves of a 1-D hand (x only) with rests between them, at 100 Hz.
    fn moves(durations_s: &[f64], rest_s: f64, amplitude: f64) -> (Vec<f64>, Vec<(usize, usize)>) {
        let fps = 100.0;
        let mut x = vec![0.0; (rest_s * fps) as usize];
        let mut cuts = Vec::new();
        let mut at = 0.0;
        for (k, d) in durations_s.iter().enumerate() {
            let n = (d * fps) as usize;
            let target = if k % 2 == 0 { amplitude } else { 0.0 };
            let start = x.len();
            for i in 0..n {
                let s = i as f64 / (n - 1) as f64;
                x.push(
                    at + (target - at) * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
                );
            }
            cuts.push((start, x.len() - 1));
            at = target;
            x.extend(std::iter::repeat_n(at, (rest_s * fps) as usize));
        }
        (x.iter().flat_map(|&v| [v, 0.1, 0.0]).collect(), cuts)
    }

    #[test]
    fn a_sequence_segmented_from_itself_is_cut_where_it_was_cut_and_sure() {
        let (kappa, cuts) = moves(&[0.8, 0.6, 1.0], 0.4, 0.3);
        let params = SegmentationParams::default();
        let r = segment(&kappa, &cuts, &kappa, 3, 100.0, &params).unwrap();
        for (seg, &(s, e)) in r.segments.iter().zip(&cuts) {
            assert!(
                seg.start.abs_diff(s) <= 3 && seg.end.abs_diff(e) <= 3,
                "{seg:?} vs {s}..{e}"
            );
        }
        assert!(
            r.boundary_confidence.iter().all(|&c| c > 0.5),
            "{:?}",
            r.boundary_confidence
        );
        // One boundary frame per confidence, each between its neighbours' cuts' pause.
        let frames = r.boundary_frames();
        assert_eq!(frames.len(), r.boundary_confidence.len());
        for (f, w) in frames.iter().zip(cuts.windows(2)) {
            assert!(
                (w[0].1.saturating_sub(3)..=w[1].0 + 3).contains(f),
                "{f} vs {w:?}"
            );
        }
    }

    /// A boundary is in the middle of the pause between two segments, or where they touch,
    /// in either order of end and start.
    #[test]
    fn boundary_frames_are_the_middles_of_the_pauses() {
        let at = |start, end| Segment {
            primitive: 0,
            start,
            end,
            delta: 0.0,
        };
        let segments = [at(0, 10), at(20, 30), at(30, 40), at(38, 50)];
        assert_eq!(boundary_frames(&segments), vec![15, 30, 39]);
        assert!(boundary_frames(&segments[..1]).is_empty());
        assert!(boundary_frames(&[]).is_empty());
    }

    #[test]
    fn slower_and_smaller_performances_are_cut_at_their_own_moves() {
        let (template, cuts) = moves(&[0.8, 0.6, 1.0], 0.4, 0.3);
        let (seq, truth) = moves(&[1.1, 0.45, 1.3], 0.25, 0.22);
        let params = SegmentationParams::default();
        let r = segment(&template, &cuts, &seq, 3, 100.0, &params).unwrap();
        for (seg, &(s, e)) in r.segments.iter().zip(&truth) {
            let tol = (e - s) / 20 + 3;
            assert!(
                seg.start.abs_diff(s) <= tol && seg.end.abs_diff(e) <= tol,
                "{seg:?} vs {s}..{e}"
            );
        }
    }

    /// A style may perform a movement several times as fast as the example (a quick wave
    /// against a slow one): up to `max_speedup`.
    #[test]
    fn much_faster_performances_are_cut_at_their_own_moves() {
        let (template, cuts) = moves(&[3.0, 2.4, 3.6], 0.4, 0.3);
        let (seq, truth) = moves(&[0.5, 0.4, 0.6], 0.25, 0.3);
        let params = SegmentationParams::default();
        let r = segment(&template, &cuts, &seq, 3, 100.0, &params).unwrap();
        // Each primitive holds its whole move and no part of its neighbours' (a boundary
        // anywhere in the pause between two moves is right).
        for (l, (seg, &(s, e))) in r.segments.iter().zip(&truth).enumerate() {
            let tol = (e - s) / 20 + 3;
            let after_previous = l == 0 || seg.start + tol >= truth[l - 1].1;
            let before_next = l + 1 == truth.len() || seg.end <= truth[l + 1].0 + tol;
            assert!(
                seg.start <= s + tol && seg.end + tol >= e && after_previous && before_next,
                "{seg:?} vs {s}..{e}"
            );
        }
    }

    #[test]
    fn bad_refinement_settings_are_named() {
        let (kappa, cuts) = moves(&[0.8, 0.6], 0.4, 0.3);
        let mut params = SegmentationParams::default();
        params.refine.rate_hz = f64::NAN;
        let e = segment(&kappa, &cuts, &kappa, 3, 100.0, &params).unwrap_err();
        assert!(e.to_string().contains("rate_hz"), "{e}");
        let mut params = SegmentationParams::default();
        params.refine.max_speedup = 0;
        let e = segment(&kappa, &cuts, &kappa, 3, 100.0, &params).unwrap_err();
        assert!(e.to_string().contains("max_speedup"), "{e}");
        let mut params = SegmentationParams::default();
        params.refine.position_saturation = -1.0;
        let e = segment(&kappa, &cuts, &kappa, 3, 100.0, &params).unwrap_err();
        assert!(e.to_string().contains("position_saturation"), "{e}");
        assert!(matches!(
            segment_with_templates(&[], &kappa, 3, 100.0, &SegmentationParams::default()),
            Err(SegmentationError::NoTemplates)
        ));
    }

    #[test]
    fn an_absurdly_long_sequence_is_refused_before_it_is_aligned() {
        let (kappa, cuts) = moves(&[0.8, 0.6], 0.4, 0.3);
        let params = SegmentationParams::default();
        let templates = templates_from_cuts(&kappa, 3, 100.0, &cuts, &params).unwrap();
        // Two primitives over 2.1 million samples (5.8 hours at 100 Hz, aligned at 100 Hz).
        let mut params = params;
        params.refine.rate_hz = 100.0;
        let long = vec![0.0; 2_100_000 * 3];
        let e = segment_with_templates(&[templates], &long, 3, 100.0, &params).unwrap_err();
        assert!(
            matches!(
                e,
                SegmentationError::TooLarge {
                    primitives: 2,
                    samples: 2_100_000,
                    ..
                }
            ),
            "{e}"
        );
    }
}
