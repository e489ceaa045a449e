//! Identification of movement primitives (section 2.2, eqs. 1-4).
//!
//! A template is the key features κ^m_0..κ^m_q of one manually cut example. A window of
//! `2q` sequence key features κ^s_0..κ^s_p slides over the sequence's features; for each window
//! position the dynamic programme of eq. 1 aligns the difference vectors, eq. 2 starts it, eq. 3
//! merges difference vectors over skipped features, and eq. 4 gives δ, the cost of the best
//! match ending anywhere in the window. For `L` primitives in a known order, a second dynamic
//! programme picks one window per primitive, in order and without overlap, with the least total δ
//! plus the κ displacement left unexplained between consecutive primitives.
//!
//! The transitions of eq. 1 are all combinations of skipping 0, 1 or 2 sequence features and 0
//! or 1 template feature (six; the paper prints the last one twice). Because a merged step
//! costs at most the sum of its parts (triangle inequality), the paper's cost alone lets merged
//! steps win over one-to-one matches; [`SegmentationParams::skip_penalty`] adds a small cost per
//! skipped feature (0 gives the paper's cost exactly).

mod adapt;
mod cycle;
pub mod learn;
mod placement;
mod refine;

use placement::moving;

use serde::{Deserialize, Serialize};

use crate::features::{key_features, FeatureError, KeyFeatureParams, KeyFeatures};
pub use refine::{Normalisation, RefineParams};

/// Boundaries with a confidence below this are doubtful: the editor marks them, and they are
/// the ones to inspect.
pub const DOUBTFUL_CONFIDENCE: f64 = 0.3;

/// Segmentation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentationParams {
    pub features: KeyFeatureParams,
    /// Cost per skipped key feature, as a fraction of the template's median |Δκ^m|.
    pub skip_penalty: f64,
    /// Window length in multiples of the template's key-feature count (the paper: 2).
    pub window_factor: usize,
    /// The second stage: boundaries refined by aligning whole trajectories.
    #[serde(default)]
    pub refine: RefineParams,
}

impl Default for SegmentationParams {
    fn default() -> Self {
        Self {
            features: KeyFeatureParams::default(),
            skip_penalty: 0.1,
            window_factor: 2,
            refine: RefineParams::default(),
        }
    }
}

/// Ways segmentation can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SegmentationError {
    #[error(transparent)]
    Features(#[from] FeatureError),
    #[error("cut {index} ({start}..{end}) is not inside the template's {frames} frames")]
    BadCut {
        index: usize,
        start: usize,
        end: usize,
        frames: usize,
    },
    #[error("template primitive {index} has {found} key features; at least 2 are needed")]
    TooFewTemplateFeatures { index: usize, found: usize },
    #[error(
        "the sequence has {features} key features, too few for {primitives} primitives in order"
    )]
    SequenceTooShort { features: usize, primitives: usize },
    #[error("primitive {primitive} cannot be placed after primitive {previous} (the sequence has {features} key features)")]
    NoPlacement {
        primitive: usize,
        previous: usize,
        features: usize,
    },
    #[error("the characteristic coordinates differ: template {template}, sequence {sequence}")]
    DimensionMismatch { template: usize, sequence: usize },
    #[error("no templates given")]
    NoTemplates,
    #[error("refinement setting {name} = {value} is out of range")]
    BadRefineParams { name: &'static str, value: f64 },
    #[error("learning setting {name} = {value} is out of range")]
    BadLearnParams { name: &'static str, value: f64 },
    #[error("template set {set} has {primitives} primitives, the first has {first}")]
    TemplateSetsDiffer {
        set: usize,
        primitives: usize,
        first: usize,
    },
    #[error("the templates' trajectories cannot be aligned with the sequence's {samples} samples in order")]
    NoAlignment { samples: usize },
    #[error("{primitives} primitives over {samples} samples is more than the alignment's limit of {limit} (cut the sequence or lower rate_hz)")]
    TooLarge {
        primitives: usize,
        samples: usize,
        limit: usize,
    },
}

/// The key features of one template primitive, and its whole trajectory for the refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    pub features: KeyFeatures,
    pub start_frame: usize,
    pub end_frame: usize,
    /// The template recording's rate.
    pub fps: f64,
    /// Smoothed κ of the frames cut by hand (not moved to key features).
    pub smooth: Vec<f64>,
    /// κ's velocity there.
    pub velocity: Vec<f64>,
    /// The centre and scales of κ over the whole template recording.
    pub normalisation: Normalisation,
}

/// Templates from hand cuts `[start, end]` (frames, inclusive) of a template recording's κ:
/// the zero-velocity points inside each cut, with the cut's own ends as first and last feature.
pub fn templates_from_cuts(
    kappa: &[f64],
    dims: usize,
    fps: f64,
    cuts: &[(usize, usize)],
    params: &SegmentationParams,
) -> Result<Vec<Template>, SegmentationError> {
    let frames = kappa.len() / dims.max(1);
    let (all, kin) = key_features(kappa, dims, fps, &params.features)?;
    let merge = (params.features.merge_s * fps).round() as usize;
    // Over the whole recording, as a sequence's is: one recording segmented from itself
    // gives identical samples.
    let normalisation = refine::normalisation(&kin.smooth, &kin.velocity, dims);
    cuts.iter()
        .enumerate()
        .map(|(index, &(start, end))| {
            let cut = (start, end);
            if start >= end || end >= frames {
                return Err(SegmentationError::BadCut {
                    index,
                    start,
                    end,
                    frames,
                });
            }
            // A cut that is not at a zero-velocity point (letters of cursive writing join in
            // mid-stroke) is moved to the nearest key feature within a quarter of the
            // primitive, so that the template starts and ends on events a sequence also has.
            let reach = ((end - start) / 4).max(merge);
            let snap = |cut: usize| {
                all.frames
                    .iter()
                    .copied()
                    .filter(|f| f.abs_diff(cut) <= reach)
                    .min_by_key(|f| f.abs_diff(cut))
                    .unwrap_or(cut)
            };
            let (start, end) = match (snap(start), snap(end)) {
                (s, e) if s < e => (s, e),
                _ => (start, end),
            };
            let mut at: Vec<usize> = all
                .frames
                .iter()
                .copied()
                .filter(|&f| f > start + merge && f + merge < end)
                .collect();
            at.push(start);
            at.push(end);
            let features = crate::features::collapse_holds(
                &KeyFeatures::at_frames(&kin.smooth, dims, at),
                params.features.hold_fraction,
            );
            if features.len() < 2 {
                return Err(SegmentationError::TooFewTemplateFeatures {
                    index,
                    found: features.len(),
                });
            }
            Ok(Template {
                features,
                start_frame: start,
                end_frame: end,
                fps,
                smooth: kin.smooth[cut.0 * dims..(cut.1 + 1) * dims].to_vec(),
                velocity: kin.velocity[cut.0 * dims..(cut.1 + 1) * dims].to_vec(),
                normalisation: normalisation.clone(),
            })
        })
        .collect()
}

/// The best match of a template in one window position (a point of Fig. 8's δ curve).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowMatch {
    /// Index of the window's first sequence key feature.
    pub window_start: usize,
    /// δ of eq. 4.
    pub delta: f64,
    /// For each template key feature 0..=q, the sequence key feature matched to it (`None` when
    /// skipped).
    pub matched: Vec<Option<usize>>,
    pub start_frame: usize,
    pub end_frame: usize,
    /// Index of the sequence key feature the match ends on.
    pub end_feature: usize,
    /// Every end the window's alignment can reach: (sequence key feature, D(k, q)).
    pub ends: Vec<(usize, f64)>,
}

fn distance(a: &[f64], a0: &[f64], b: &[f64], b0: &[f64]) -> f64 {
    let mut sum = 0.0;
    for k in 0..a.len() {
        let d = (a[k] - a0[k]) - (b[k] - b0[k]);
        sum += d * d;
    }
    sum.sqrt()
}

fn median_step(t: &KeyFeatures) -> f64 {
    let mut steps: Vec<f64> = (1..t.len())
        .map(|i| t.difference(i).iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    steps.sort_by(f64::total_cmp);
    steps.get(steps.len() / 2).copied().unwrap_or(0.0)
}

/// Eqs. 1-4 for one window: `seq` features from `w` on, at most `factor * q` differences.
fn match_window(
    template: &Template,
    seq: &KeyFeatures,
    w: usize,
    factor: usize,
    penalty: f64,
) -> Option<WindowMatch> {
    let m = &template.features;
    let q = m.len() - 1;
    let p = (factor * q).min(seq.len().saturating_sub(1 + w));
    if p == 0 {
        return None;
    }
    let cols = q + 1;
    let mut d = vec![f64::INFINITY; (p + 1) * cols];
    let mut from = vec![(0u8, 0u8); (p + 1) * cols];
    d[0] = 0.0; // D(0, 0): eq. 2 follows as D(1, 1) = ||Δκ^s_1 − Δκ^m_1||.
    for i in 1..=p {
        for j in 1..=q {
            let mut best = f64::INFINITY;
            let mut arg = (0u8, 0u8);
            for di in 1..=3usize.min(i) {
                for dj in 1..=2usize.min(j) {
                    let prev = d[(i - di) * cols + (j - dj)];
                    if !prev.is_finite() {
                        continue;
                    }
                    // Eq. 3: merged difference vectors over the skipped features.
                    let cost = distance(
                        seq.value(w + i),
                        seq.value(w + i - di),
                        m.value(j),
                        m.value(j - dj),
                    ) + penalty * ((di - 1) + (dj - 1)) as f64;
                    if prev + cost < best {
                        best = prev + cost;
                        arg = (di as u8, dj as u8);
                    }
                }
            }
            d[i * cols + j] = best;
            from[i * cols + j] = arg;
        }
    }
    // Eq. 4: δ = min_k D(k, q).
    let (k, delta) = (1..=p)
        .map(|k| (k, d[k * cols + q]))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let mut matched = vec![None; q + 1];
    let (mut i, mut j) = (k, q);
    matched[q] = Some(w + k);
    while i > 0 && j > 0 {
        let (di, dj) = from[i * cols + j];
        i -= di as usize;
        j -= dj as usize;
        matched[j] = Some(w + i);
    }
    let ends = (1..=p)
        .filter(|&k| d[k * cols + q].is_finite())
        .map(|k| (w + k, d[k * cols + q]))
        .collect();
    Some(WindowMatch {
        window_start: w,
        delta,
        matched,
        start_frame: seq.frames[w],
        end_frame: seq.frames[w + k],
        end_feature: w + k,
        ends,
    })
}

/// δ for every window position of one template over a sequence (Fig. 8).
pub fn delta_curve(
    template: &Template,
    seq: &KeyFeatures,
    params: &SegmentationParams,
) -> Vec<WindowMatch> {
    let penalty = params.skip_penalty * median_step(&template.features);
    (0..seq.len())
        .filter_map(|w| match_window(template, seq, w, params.window_factor.max(1), penalty))
        .collect()
}

/// One identified primitive.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    pub primitive: usize,
    pub start: usize,
    pub end: usize,
    pub delta: f64,
}

/// The frame where a primitive ending (moving) at `previous_end` hands over to the next, which
/// starts moving at `next_start`: the middle of any pause between them. Either end of a pause
/// is as likely a primitive's end as the other (a style may hold a pose its template does not,
/// or start from rest where the template's take started in mid-movement). On the real
/// cross-style evaluation, when it was introduced: 76.2 % of boundaries right against 75.0 %
/// at the next's start (three template styles: 84.9 % against 83.7 %).
pub fn boundary_frame(previous_end: usize, next_start: usize) -> usize {
    let (a, b) = (previous_end.min(next_start), previous_end.max(next_start));
    a + (b - a) / 2
}

/// The frame of every boundary between neighbouring `segments` ([`boundary_frame`] of the
/// one's end and the next's start), in order.
pub fn boundary_frames(segments: &[Segment]) -> Vec<usize> {
    segments
        .windows(2)
        .map(|w| boundary_frame(w[0].end, w[1].start))
        .collect()
}

/// All templates' δ curves and the chosen segments.
#[derive(Debug, Clone)]
pub struct SegmentationResult {
    pub segments: Vec<Segment>,
    pub curves: Vec<Vec<WindowMatch>>,
    pub sequence_features: KeyFeatures,
}

/// Finds `templates.len()` primitives in the sequence κ, in order and without overlap.
pub fn segment_sequence(
    templates: &[Template],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
) -> Result<SegmentationResult, SegmentationError> {
    same_dims(templates, dims)?;
    let (seq, _) = key_features(kappa, dims, fps, &params.features)?;
    place_primitives(templates, seq, params)
}

/// The templates' characteristic coordinates must be the sequence's.
fn same_dims(templates: &[Template], dims: usize) -> Result<(), SegmentationError> {
    match templates.first() {
        Some(t) if t.features.dims != dims => Err(SegmentationError::DimensionMismatch {
            template: t.features.dims,
            sequence: dims,
        }),
        _ => Ok(()),
    }
}

/// The order DP of [`segment_sequence`] over a sequence's key features.
fn place_primitives(
    templates: &[Template],
    seq: KeyFeatures,
    params: &SegmentationParams,
) -> Result<SegmentationResult, SegmentationError> {
    let dims = seq.dims;
    let curves: Vec<Vec<WindowMatch>> = templates
        .iter()
        .map(|t| delta_curve(t, &seq, params))
        .collect();
    if curves.iter().any(|c| c.is_empty()) || seq.len() < templates.len() + 1 {
        return Err(SegmentationError::SequenceTooShort {
            features: seq.len(),
            primitives: templates.len(),
        });
    }
    // Order DP over every (window start, end) a primitive can take: the least total of the
    // primitives' costs D(k, q) plus the κ displacement left unexplained between consecutive
    // primitives (zero across a pause, large when a stretch of movement is left out), before
    // the first and after the last.
    let zeros = vec![0.0; dims];
    let gap = |from: usize, to: usize| distance(seq.value(to), seq.value(from), &zeros, &zeros);
    let n = seq.len();
    // Per primitive: candidates (start, end, cost) and, per candidate, its total and predecessor.
    let mut candidates: Vec<Vec<(usize, usize, f64)>> = Vec::with_capacity(curves.len());
    let mut totals: Vec<Vec<f64>> = Vec::with_capacity(curves.len());
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(curves.len());
    for (l, curve) in curves.iter().enumerate() {
        let cands: Vec<(usize, usize, f64)> = curve
            .iter()
            .flat_map(|m| m.ends.iter().map(move |&(e, c)| (m.window_start, e, c)))
            .collect();
        let mut total = vec![f64::INFINITY; cands.len()];
        let mut arg = vec![usize::MAX; cands.len()];
        if l == 0 {
            for (ci, &(start, _, c)) in cands.iter().enumerate() {
                total[ci] = c + gap(0, start);
            }
        } else {
            // The best previous candidate ending at each key feature.
            let mut best_by_end = vec![(f64::INFINITY, usize::MAX); n];
            for (pi, &(_, end, _)) in candidates[l - 1].iter().enumerate() {
                if totals[l - 1][pi] < best_by_end[end].0 {
                    best_by_end[end] = (totals[l - 1][pi], pi);
                }
            }
            for (ci, &(start, _, c)) in cands.iter().enumerate() {
                for (end, &(t, pi)) in best_by_end.iter().enumerate().take(start + 1) {
                    if !t.is_finite() {
                        continue;
                    }
                    let v = t + gap(end, start) + c;
                    if v < total[ci] {
                        total[ci] = v;
                        arg[ci] = pi;
                    }
                }
            }
        }
        if total.iter().all(|v| !v.is_finite()) {
            return Err(SegmentationError::NoPlacement {
                primitive: l,
                previous: l.saturating_sub(1),
                features: n,
            });
        }
        candidates.push(cands);
        totals.push(total);
        back.push(arg);
    }
    let last = curves.len() - 1;
    let (mut ci, _) = totals[last]
        .iter()
        .zip(&candidates[last])
        .map(|(t, &(_, end, _))| t + gap(end, n - 1))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or(SegmentationError::SequenceTooShort {
            features: n,
            primitives: templates.len(),
        })?;
    let mut segments = Vec::with_capacity(curves.len());
    for l in (0..curves.len()).rev() {
        let (start, end, cost) = candidates[l][ci];
        segments.push(Segment {
            primitive: l,
            start: seq.frames[start],
            end: seq.frames[end],
            delta: cost,
        });
        ci = back[l][ci];
    }
    segments.reverse();
    Ok(SegmentationResult {
        segments,
        curves,
        sequence_features: seq,
    })
}

/// How sure each identified primitive is, in [0, 1]: one minus the ratio of its δ to the best δ
/// of a clearly different placement (a window starting more than a quarter of the primitive's
/// duration away). 0: another placement matches as well; near 1: no other comes close. A
/// primitive with no other placement at all is 1.
pub fn confidences(result: &SegmentationResult) -> Vec<f64> {
    result
        .segments
        .iter()
        .map(|seg| {
            let Some(curve) = result.curves.get(seg.primitive) else {
                return 0.0;
            };
            let reach = (seg.end.saturating_sub(seg.start) / 4).max(1);
            let other = curve
                .iter()
                .filter(|m| m.start_frame.abs_diff(seg.start) > reach)
                .map(|m| m.delta)
                .fold(f64::INFINITY, f64::min);
            if !other.is_finite() {
                return 1.0;
            }
            if other <= 0.0 {
                return 0.0;
            }
            (1.0 - seg.delta / other).clamp(0.0, 1.0)
        })
        .collect()
}

/// The confidence of each boundary between neighbouring primitives: the lesser of theirs.
pub fn boundary_confidences(per_primitive: &[f64]) -> Vec<f64> {
    per_primitive.windows(2).map(|w| w[0].min(w[1])).collect()
}

/// A segmentation of one sequence by aligning whole trajectories (the `refine` module's doc):
/// first coarsely over the whole sequence, then at the full rate around that. Eqs. 1-4
/// ([`segment_sequence`]) are not needed for it; their δ curves are for display.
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
/// in [`SegmentationError::TemplateSetsDiffer`]) cut automatically ([`learn`]): the coarse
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
/// 688 with the surcharge. With [`learn::LearnParams`]' default examples: 694 and 689.
pub fn segment_with_learned_templates(
    sets: &[Vec<Template>],
    learned: &[Vec<Template>],
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &SegmentationParams,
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
    let shortest_s = sets
        .iter()
        .flatten()
        .map(|t| (t.smooth.len() / dims.max(1)).saturating_sub(1) as f64 / t.fps)
        .fold(f64::INFINITY, f64::min);
    let coarse_rate_hz = rp
        .coarse_rate_hz
        .max(COARSE_SAMPLES_PER_TEMPLATE / shortest_s)
        .min(rp.rate_hz);
    let coarse = Sampled::new(&kin, dims, fps, &every, &norm, coarse_rate_hz, rp);
    let whole = vec![(0, coarse.samples - 1); count];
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
    let segments: Vec<Segment> = refined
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
    let b = &refined.boundary_confidence;
    let confidence = (0..count)
        .map(|l| {
            let before = l.checked_sub(1).and_then(|k| b.get(k)).copied();
            let after = b.get(l).copied();
            before.unwrap_or(1.0).min(after.unwrap_or(1.0))
        })
        .collect();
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

/// Primitives times sequence samples the alignment takes on (each of its two passes keeps 40
/// bytes per primitive and sample: 160 MB at this limit).
const MAX_PRIMITIVE_SAMPLES: usize = 4_000_000;

/// The coarse alignment samples the shortest template at least this many times.
const COARSE_SAMPLES_PER_TEMPLATE: f64 = 8.0;

/// Recording frames per alignment sample at `rate_hz` (decimation, never interpolation).
fn frames_per_sample(fps: f64, rate_hz: f64) -> usize {
    ((fps / rate_hz.max(1e-9)).round() as usize).max(1)
}

/// The sequence and every set's templates as features at one sample rate.
struct Sampled {
    /// κ's coordinates (a sample has twice as many features).
    dims: usize,
    /// Sequence frames per sample.
    step: usize,
    samples: usize,
    seq: Vec<refine::Feature>,
    /// Per primitive, one template per set.
    templates: Vec<Vec<refine::TemplateSamples>>,
}

impl Sampled {
    fn new(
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
    fn bands_around(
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
fn levels_of(templates: &[Vec<refine::TemplateSamples>]) -> Vec<Vec<&refine::TemplateSamples>> {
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
