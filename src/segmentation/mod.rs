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
//!
//! What holds on other performers and styles aligns whole trajectories instead
//! ([`segment_with_templates`]: the passes in `aligned.rs` over the programme in `refine.rs`,
//! whose module doc gives the cost), with templates a batch learns from itself ([`learn`]).

mod adapt;
mod aligned;
mod cycle;
pub mod learn;
mod placement;
mod refine;
pub mod spotting;
mod stops;

pub use aligned::{segment, segment_with_learned_templates, segment_with_templates, Segmentation};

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
    #[error("spotting setting {name} = {value} is out of range")]
    BadSpotParams { name: &'static str, value: f64 },
    #[error("the recording has {frames} frames, fewer than the shortest primitive's {shortest}")]
    ShorterThanAPrimitive { frames: usize, shortest: usize },
    #[error("primitive {primitive} asked for; the template has {primitives} (numbered from 0)")]
    NoSuchPrimitive { primitive: usize, primitives: usize },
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
