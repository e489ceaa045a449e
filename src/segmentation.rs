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

use serde::{Deserialize, Serialize};

use crate::features::{key_features, FeatureError, KeyFeatureParams, KeyFeatures};

/// Segmentation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentationParams {
    pub features: KeyFeatureParams,
    /// Cost per skipped key feature, as a fraction of the template's median |Δκ^m|.
    pub skip_penalty: f64,
    /// Window length in multiples of the template's key-feature count (the paper: 2).
    pub window_factor: usize,
}

impl Default for SegmentationParams {
    fn default() -> Self {
        Self {
            features: KeyFeatureParams::default(),
            skip_penalty: 0.1,
            window_factor: 2,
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
    #[error("the characteristic coordinates differ: template {template}, sequence {sequence}")]
    DimensionMismatch { template: usize, sequence: usize },
}

/// The key features of one template primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct Template {
    pub features: KeyFeatures,
    pub start_frame: usize,
    pub end_frame: usize,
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
    cuts.iter()
        .enumerate()
        .map(|(index, &(start, end))| {
            if start >= end || end >= frames {
                return Err(SegmentationError::BadCut {
                    index,
                    start,
                    end,
                    frames,
                });
            }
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
    Some(WindowMatch {
        window_start: w,
        delta,
        matched,
        start_frame: seq.frames[w],
        end_frame: seq.frames[w + k],
        end_feature: w + k,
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
    if let Some(t) = templates.first() {
        if t.features.dims != dims {
            return Err(SegmentationError::DimensionMismatch {
                template: t.features.dims,
                sequence: dims,
            });
        }
    }
    let (seq, _) = key_features(kappa, dims, fps, &params.features)?;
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
    // Order DP: best[l][m] = least total δ of primitives 0..=l with primitive l on match m, plus
    // the displacement of κ between the end of one primitive and the start of the next (zero
    // across a pause, large when a stretch of movement is left out).
    let zeros = vec![0.0; dims];
    let mut best: Vec<Vec<f64>> = Vec::with_capacity(curves.len());
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(curves.len());
    for (l, curve) in curves.iter().enumerate() {
        let mut row = Vec::with_capacity(curve.len());
        let mut arg = Vec::with_capacity(curve.len());
        for m in curve {
            if l == 0 {
                // Movement before the first primitive is unexplained too.
                let lead = distance(seq.value(m.window_start), seq.value(0), &zeros, &zeros);
                row.push(m.delta + lead);
                arg.push(usize::MAX);
                continue;
            }
            let prev = &curves[l - 1];
            let mut b = f64::INFINITY;
            let mut a = usize::MAX;
            for (pi, pm) in prev.iter().enumerate() {
                if pm.end_feature > m.window_start {
                    continue;
                }
                // Movement between two primitives that neither explains.
                let gap = distance(
                    seq.value(m.window_start),
                    seq.value(pm.end_feature),
                    &zeros,
                    &zeros,
                );
                let total = best[l - 1][pi] + gap;
                if total < b {
                    b = total;
                    a = pi;
                }
            }
            row.push(b + m.delta);
            arg.push(a);
        }
        best.push(row);
        back.push(arg);
    }
    let last = curves.len() - 1;
    let tail = |m: &WindowMatch| {
        distance(
            seq.value(seq.len() - 1),
            seq.value(m.end_feature),
            &zeros,
            &zeros,
        )
    };
    let (mut m, total) = best[last]
        .iter()
        .zip(&curves[last])
        .map(|(b, m)| b + tail(m))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or(SegmentationError::SequenceTooShort {
            features: seq.len(),
            primitives: templates.len(),
        })?;
    if !total.is_finite() {
        return Err(SegmentationError::SequenceTooShort {
            features: seq.len(),
            primitives: templates.len(),
        });
    }
    let mut segments = vec![];
    for l in (0..curves.len()).rev() {
        let w = &curves[l][m];
        segments.push(Segment {
            primitive: l,
            start: w.start_frame,
            end: w.end_frame,
            delta: w.delta,
        });
        m = back[l][m];
    }
    segments.reverse();
    Ok(SegmentationResult {
        segments,
        curves,
        sequence_features: seq,
    })
}
