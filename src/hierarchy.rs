//! The hierarchical model (section 2.4, eqs. 8-9): prototypes cut into L movement primitives,
//! each primitive an STMM (eq. 7) of its normalised segments, recombined with per-primitive
//! weights and concatenated without seams.
//!
//! [`HierarchicalModel::build`] does the expensive part once per set of cuts: it normalises every
//! segment (resampled to a fixed number of steps, the linear trend of eq. 8 subtracted), builds
//! each primitive's reference and correspondences. [`HierarchicalModel::synthesize`] is what a
//! weight change costs: eq. 7 per primitive, eq. 9 for start and end points and durations, the
//! start/end pairs of neighbouring primitives averaged (or, where primitives are reassembled in a
//! new order, the next one moved to start where the last one ended), un-normalisation and
//! concatenation. [`HierarchicalModel::synthesize_with`] does the same reusing the output
//! segments of the last synthesis whose inputs did not change ([`SegmentCache`]): a slider moved
//! on one primitive blends three segments again.

use serde::Serialize;

use crate::correspondence::{resample_curve, CorrespondenceError, CorrespondenceParams};
use crate::morph::{blend_time, morph_frames_into, AlignedPrototypes, MorphSegment};
use crate::motion::{Motion, MotionError};
use crate::reference::build_reference;
use crate::signal::bridge_gaps;

/// Model settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HierarchyParams {
    pub correspondence: CorrespondenceParams,
    /// Normalised steps per primitive; 0 picks the longest segment's frame count (16..=400).
    pub steps: usize,
    /// Rounds of re-alignment of the reference.
    pub reference_rounds: usize,
}

impl Default for HierarchyParams {
    fn default() -> Self {
        Self {
            correspondence: CorrespondenceParams::default(),
            steps: 0,
            reference_rounds: 2,
        }
    }
}

/// The smallest |Σ w_p| of one primitive's weights a morph accepts. Eq. 7 adds (1 − Σ w) of the
/// reference: weights that cancel out (1e308, −1e308) leave nothing of the prototypes to blend.
pub const MIN_WEIGHT_SUM: f64 = 1e-6;

/// Checks that primitive `primitive`'s weights have a usable sum: finite, at least
/// [`MIN_WEIGHT_SUM`] away from 0, and every weight finite once divided by it.
pub fn check_weight_sum(primitive: usize, weights: &[f64]) -> Result<(), MorphError> {
    let sum: f64 = weights.iter().sum();
    let normalised_finite = weights.iter().all(|v| (v / sum).is_finite());
    if !sum.is_finite() || sum.abs() < MIN_WEIGHT_SUM || !normalised_finite {
        return Err(MorphError::UnusableWeightSum { primitive, sum });
    }
    Ok(())
}

/// Ways a hierarchical morph can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MorphError {
    #[error("a morph needs at least one prototype")]
    NoPrototypes,
    #[error("prototype {prototype} ({name}) has no point {point:?} that prototype 0 has")]
    MissingPoint {
        prototype: usize,
        name: String,
        point: String,
    },
    #[error("prototype {prototype}: {found} cuts, but prototype 0 has {expected}")]
    CutCountMismatch {
        prototype: usize,
        expected: usize,
        found: usize,
    },
    #[error("prototype {prototype}, cut {index}: {start}..{end} is not an interval inside its {frames} frames")]
    BadCut {
        prototype: usize,
        index: usize,
        start: usize,
        end: usize,
        frames: usize,
    },
    #[error("primitive {primitive}: {found} weights for {expected} prototypes")]
    WrongWeightCount {
        primitive: usize,
        expected: usize,
        found: usize,
    },
    #[error("primitive {primitive}, prototype {prototype}: weight {value} is not finite")]
    NonFiniteWeight {
        primitive: usize,
        prototype: usize,
        value: f64,
    },
    #[error("primitive {primitive}: the weights sum to {sum:?}; a blend needs a finite sum at least {MIN_WEIGHT_SUM} away from 0 (weights that sum to 1 interpolate)")]
    UnusableWeightSum { primitive: usize, sum: f64 },
    #[error(
        "{found} weight lists for {expected} primitives (give one per primitive, or one for all)"
    )]
    WeightListCount { expected: usize, found: usize },
    #[error("order entry {index} is primitive {value}, but there are {primitives}")]
    BadOrder {
        index: usize,
        value: usize,
        primitives: usize,
    },
    #[error("the order lists no primitive")]
    EmptyOrder,
    #[error("point {point:?} of prototype {prototype} has no valid sample")]
    NoSamples { prototype: usize, point: String },
    #[error("prototype {prototype}: sample rate {fps} differs from prototype 0's {expected}")]
    RateMismatch {
        prototype: usize,
        fps: f64,
        expected: f64,
    },
    #[error("a worker thread of the synthesis failed")]
    WorkerFailed,
    #[error(transparent)]
    Correspondence(#[from] CorrespondenceError),
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// One primitive of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveModel {
    pub aligned: AlignedPrototypes,
    /// ζ^s_{p,l} and ζ^e_{p,l}, `prototypes × dims`.
    pub starts: Vec<f64>,
    pub ends: Vec<f64>,
    /// D_{p,l} in seconds.
    pub durations_s: Vec<f64>,
    /// Frames of the cut, per prototype.
    pub cuts: Vec<(usize, usize)>,
    /// The weight of τ² in eq. 6 in the positions' units (m²): the normalised λ times the
    /// primitive's spatial variance.
    pub effective_lambda: f64,
    /// σ² of the primitive's normalised segments (m², `correspondence::spatial_variance`).
    pub spatial_variance: f64,
}

/// The model of a set of prototypes cut into primitives.
#[derive(Debug, Clone, PartialEq)]
pub struct HierarchicalModel {
    pub fps: f64,
    pub point_names: Vec<String>,
    pub dims: usize,
    pub primitives: Vec<PrimitiveModel>,
    pub prototype_count: usize,
}

/// A monotonicity guard that fired in one output segment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentGuard {
    pub segment: usize,
    pub primitive: usize,
    /// First and last output frame where time was held back.
    pub start_frame: usize,
    pub end_frame: usize,
}

/// A synthesised motion and what happened on the way.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// Positions, `frames × dims`.
    pub positions: Vec<f64>,
    pub frames: usize,
    /// First frame of each output segment (and the last frame at the end).
    pub boundaries: Vec<usize>,
    pub guards: Vec<SegmentGuard>,
    /// Per output segment, where its reference samples fall in output frames (fractional
    /// reference sample for each output frame), for rotation blending and plots.
    pub reference_position: Vec<Vec<f64>>,
    /// Output segments blended by this synthesis; the others were copied from the
    /// [`SegmentCache`].
    pub blended_segments: usize,
}

impl Synthesis {
    /// Keeps frames `first..=last` only, where `first` lies in the first output segment and
    /// `last` in the last (a lead-in and a lead-out cut back): the same segments, shorter at the
    /// ends. False (and nothing changed) when the range does not fit so.
    pub fn crop(&mut self, first: usize, last: usize, dims: usize) -> bool {
        let b = &self.boundaries;
        let Some(segments) = b.len().checked_sub(1) else {
            return false;
        };
        if segments < 2 || first >= b[1] || last <= b[segments - 1] || last >= self.frames {
            return false;
        }
        self.positions = self.positions[first * dims..(last + 1) * dims].to_vec();
        let mut boundaries = vec![0];
        boundaries.extend(b[1..segments].iter().map(|&x| x - first));
        boundaries.push(last - first);
        let lead_out = b[segments - 1];
        let reference = &mut self.reference_position;
        reference[0].drain(..first);
        reference[segments - 1].truncate(last - lead_out + 1);
        for g in &mut self.guards {
            g.start_frame = g.start_frame.clamp(first, last) - first;
            g.end_frame = g.end_frame.clamp(first, last) - first;
        }
        self.frames = last - first + 1;
        self.boundaries = boundaries;
        true
    }
}

/// Where one output frame is read in the prototypes ([`HierarchicalModel::frame_sources`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSource {
    /// The primitive of the frame's output segment.
    pub primitive: usize,
    /// Per prototype, the fractional frame (at the model's rate) the output frame blends.
    pub frames: Vec<f64>,
    /// The same for the frame before in the same output segment (the frame itself at the
    /// start of the motion): the step between the two is the prototypes' own motion, also
    /// across a boundary.
    pub previous: Vec<f64>,
}

/// What one output segment is computed from, besides the model.
#[derive(Debug, Clone, PartialEq)]
struct SegmentKey {
    primitive: usize,
    weights: Vec<f64>,
    frames: usize,
    /// 1 when the segment leaves out its first frame (the previous one ends on it).
    first: usize,
    start: Vec<f64>,
    end: Vec<f64>,
}

impl SegmentKey {
    /// Output frames the segment writes.
    fn rows(&self) -> usize {
        self.frames - self.first
    }
}

/// One output segment as computed: its part of the positions, the guard's ranges and the
/// reference sample of each frame.
#[derive(Debug, Clone)]
struct CachedSegment {
    key: SegmentKey,
    positions: Vec<f64>,
    guard: Vec<(f64, f64)>,
    source: Vec<f64>,
}

/// The output segments of the last synthesis of one model, for
/// [`HierarchicalModel::synthesize_with`]: a segment whose primitive, weights, length and end
/// points are unchanged is copied instead of blended again. A weight slider moves one
/// primitive, so only its segment and its neighbours' (whose end points it shares) are
/// recomputed. The cache holds no reference to the model: start a new one when the model
/// changes.
#[derive(Debug, Clone, Default)]
pub struct SegmentCache {
    segments: Vec<CachedSegment>,
}

impl SegmentCache {
    /// Output segments held.
    pub fn len(&self) -> usize {
        self.segments.len()
    }

    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// Removes and returns the segment computed from `key`.
    fn take(&mut self, key: &SegmentKey) -> Option<CachedSegment> {
        let i = self.segments.iter().position(|s| s.key == *key)?;
        Some(self.segments.swap_remove(i))
    }
}

/// One prototype's primitives as inclusive frame ranges.
pub type Cuts = Vec<(usize, usize)>;

/// Prototypes at another rate than the first are resampled to its rate, and their cuts (frames)
/// moved with them.
pub fn to_common_rate(
    prototypes: &[Motion],
    cuts: &[Vec<(usize, usize)>],
) -> Result<(Vec<Motion>, Vec<Cuts>), MorphError> {
    let first = prototypes.first().ok_or(MorphError::NoPrototypes)?;
    let fps = first.fps();
    let mut motions = Vec::with_capacity(prototypes.len());
    let mut moved = cuts.to_vec();
    for (p, m) in prototypes.iter().enumerate() {
        if (m.fps() - fps).abs() <= 1e-9 * fps {
            motions.push(m.clone());
            continue;
        }
        let ratio = fps / m.fps();
        let r = m.resample_to_rate(fps)?;
        let last = r.frame_count().saturating_sub(1);
        if let Some(c) = moved.get_mut(p) {
            for cut in c.iter_mut() {
                *cut = (
                    ((cut.0 as f64) * ratio).round() as usize,
                    (((cut.1 as f64) * ratio).round() as usize).min(last),
                );
            }
        }
        motions.push(r);
    }
    Ok((motions, moved))
}

/// Eq. 8 after re-sampling: `segment` (`frames × dims`) resampled to `steps` samples on [0, 1]
/// with the linear trend from its first to its last frame subtracted.
pub(crate) fn normalise_segment(segment: &[f64], dims: usize, steps: usize) -> Vec<f64> {
    let frames = segment.len() / dims.max(1);
    let (start, end) = (&segment[..dims], &segment[(frames - 1) * dims..]);
    let mut curve = resample_curve(segment, dims, steps);
    let last = (steps - 1).max(1) as f64;
    for k in 0..steps {
        let a = k as f64 / last;
        for c in 0..dims {
            curve[k * dims + c] -= start[c] + a * (end[c] - start[c]);
        }
    }
    curve
}

/// The motion's points in the order `names`, gaps bridged, `frames × (3 · names)`.
pub(crate) fn positions_in_order(
    motion: &Motion,
    names: &[String],
    prototype: usize,
) -> Result<Vec<f64>, MorphError> {
    let frames = motion.frame_count();
    let n = motion.point_count();
    let dims = names.len() * 3;
    let mut out = vec![0.0; frames * dims];
    for (k, name) in names.iter().enumerate() {
        let p = motion
            .point_index(name)
            .ok_or_else(|| MorphError::MissingPoint {
                prototype,
                name: motion.name.clone(),
                point: name.clone(),
            })?;
        let present: Vec<bool> = (0..frames).map(|f| motion.is_present(f, p)).collect();
        for axis in 0..3 {
            let values: Vec<f64> = (0..frames)
                .map(|f| motion.positions_m()[(f * n + p) * 3 + axis])
                .collect();
            let filled = bridge_gaps(&values, &present).ok_or_else(|| MorphError::NoSamples {
                prototype,
                point: name.clone(),
            })?;
            for f in 0..frames {
                out[f * dims + k * 3 + axis] = filled[f];
            }
        }
    }
    Ok(out)
}

impl HierarchicalModel {
    /// Builds the model. `cuts[p]` lists prototype p's primitives as inclusive frame ranges, the
    /// same number for every prototype. All prototypes must share prototype 0's points and rate.
    pub fn build(
        prototypes: &[Motion],
        cuts: &[Vec<(usize, usize)>],
        params: &HierarchyParams,
    ) -> Result<Self, MorphError> {
        let first = prototypes.first().ok_or(MorphError::NoPrototypes)?;
        let names = first.point_names().to_vec();
        let dims = names.len() * 3;
        let fps = first.fps();
        let count = cuts.first().map_or(0, |c| c.len());
        if cuts.len() != prototypes.len() {
            return Err(MorphError::CutCountMismatch {
                prototype: cuts.len().min(prototypes.len()),
                expected: prototypes.len(),
                found: cuts.len(),
            });
        }
        let mut positions = Vec::with_capacity(prototypes.len());
        for (p, m) in prototypes.iter().enumerate() {
            if (m.fps() - fps).abs() > 1e-9 * fps {
                return Err(MorphError::RateMismatch {
                    prototype: p,
                    fps: m.fps(),
                    expected: fps,
                });
            }
            if cuts[p].len() != count {
                return Err(MorphError::CutCountMismatch {
                    prototype: p,
                    expected: count,
                    found: cuts[p].len(),
                });
            }
            for (index, &(start, end)) in cuts[p].iter().enumerate() {
                if start >= end || end >= m.frame_count() {
                    return Err(MorphError::BadCut {
                        prototype: p,
                        index,
                        start,
                        end,
                        frames: m.frame_count(),
                    });
                }
            }
            positions.push(positions_in_order(m, &names, p)?);
        }
        let mut primitives = Vec::with_capacity(count);
        for l in 0..count {
            let longest = cuts.iter().map(|c| c[l].1 - c[l].0 + 1).max().unwrap_or(2);
            let steps = if params.steps > 0 {
                params.steps
            } else {
                longest.clamp(16, 400)
            };
            let mut normalised = Vec::with_capacity(prototypes.len());
            let mut own_frames = Vec::with_capacity(prototypes.len());
            let mut starts = Vec::with_capacity(prototypes.len() * dims);
            let mut ends = Vec::with_capacity(prototypes.len() * dims);
            let mut durations_s = Vec::with_capacity(prototypes.len());
            let mut segment_cuts = Vec::with_capacity(prototypes.len());
            for (p, pos) in positions.iter().enumerate() {
                let (s, e) = cuts[p][l];
                let segment = &pos[s * dims..(e + 1) * dims];
                let start = &pos[s * dims..(s + 1) * dims];
                let end = &pos[e * dims..(e + 1) * dims];
                normalised.push(normalise_segment(segment, dims, steps));
                // The segment's own frames, normalised the same way.
                let count = e - s + 1;
                let mut own = segment.to_vec();
                for k in 0..count {
                    let a = k as f64 / (count - 1) as f64;
                    for c in 0..dims {
                        own[k * dims + c] -= start[c] + a * (end[c] - start[c]);
                    }
                }
                own_frames.push(own.into_iter().map(|v| v as f32).collect());
                starts.extend_from_slice(start);
                ends.extend_from_slice(end);
                durations_s.push((e - s) as f64 / fps);
                segment_cuts.push((s, e));
            }
            let refs: Vec<&[f64]> = normalised.iter().map(|c| c.as_slice()).collect();
            let model = build_reference(
                &refs,
                dims,
                steps,
                params.reference_rounds,
                &params.correspondence,
            )?;
            let mut time_maps = Vec::with_capacity(prototypes.len() * steps);
            let mut warped = Vec::with_capacity(prototypes.len() * steps * dims);
            for c in &model.correspondences {
                time_maps.extend_from_slice(&c.time_map);
                warped.extend_from_slice(&c.warped);
            }
            primitives.push(PrimitiveModel {
                aligned: AlignedPrototypes {
                    dims,
                    samples: steps,
                    reference: model.reference,
                    time_maps,
                    warped,
                    frames: own_frames,
                },
                starts,
                ends,
                durations_s,
                cuts: segment_cuts,
                effective_lambda: model.effective_lambda,
                spatial_variance: model.spatial_variance,
            });
        }
        Ok(Self {
            fps,
            point_names: names,
            dims,
            primitives,
            prototype_count: prototypes.len(),
        })
    }

    /// Checks weights (one list per primitive, or one list for all) and expands them.
    pub fn expand_weights(&self, weights: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, MorphError> {
        let l = self.primitives.len();
        let lists: Vec<Vec<f64>> = match weights.len() {
            1 => vec![weights[0].clone(); l],
            n if n == l => weights.to_vec(),
            n => {
                return Err(MorphError::WeightListCount {
                    expected: l,
                    found: n,
                })
            }
        };
        for (primitive, w) in lists.iter().enumerate() {
            if w.len() != self.prototype_count {
                return Err(MorphError::WrongWeightCount {
                    primitive,
                    expected: self.prototype_count,
                    found: w.len(),
                });
            }
            if let Some((prototype, &value)) = w.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(MorphError::NonFiniteWeight {
                    primitive,
                    prototype,
                    value,
                });
            }
            check_weight_sum(primitive, w)?;
        }
        Ok(lists)
    }

    /// Synthesises the primitives listed in `order` (indices into the model's primitives, any
    /// order, repeats allowed), primitive `order[i]` with weights `weights[order[i]]`.
    pub fn synthesize(
        &self,
        weights: &[Vec<f64>],
        order: &[usize],
    ) -> Result<Synthesis, MorphError> {
        self.synthesize_with(weights, order, &mut SegmentCache::default())
    }

    /// [`Self::synthesize`], copying from `cache` every output segment whose inputs are those of
    /// an earlier synthesis and leaving in it this one's segments. `cache` must have been filled
    /// by this model only (see [`SegmentCache`]).
    pub fn synthesize_with(
        &self,
        weights: &[Vec<f64>],
        order: &[usize],
        cache: &mut SegmentCache,
    ) -> Result<Synthesis, MorphError> {
        let weights = self.expand_weights(weights)?;
        self.check_order(order)?;
        let mut trends = self.end_points(&weights, order);
        join_continuously(order, &mut trends);
        let (mut entries, misses) = lookup(cache, &weights, order, trends);
        let blended_segments = misses.len();
        for (i, entry) in self.blend_segments(misses)? {
            entries[i] = Some(entry);
        }
        let entries = entries
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or(MorphError::WorkerFailed)?;
        let synthesis = assemble(&entries, order, self.dims, blended_segments);
        cache.segments = entries;
        Ok(synthesis)
    }

    /// Every entry of `order` names a primitive.
    fn check_order(&self, order: &[usize]) -> Result<(), MorphError> {
        if order.is_empty() {
            return Err(MorphError::EmptyOrder);
        }
        match order
            .iter()
            .enumerate()
            .find(|(_, &v)| v >= self.primitives.len())
        {
            Some((index, &value)) => Err(MorphError::BadOrder {
                index,
                value,
                primitives: self.primitives.len(),
            }),
            None => Ok(()),
        }
    }

    /// Eq. 9: each output segment's start and end points and its length, blended from the
    /// prototypes' with the primitive's weights.
    fn end_points(&self, weights: &[Vec<f64>], order: &[usize]) -> Vec<Trend> {
        let dims = self.dims;
        order
            .iter()
            .map(|&q| {
                let prim = &self.primitives[q];
                let mut trend = Trend {
                    start: vec![0.0; dims],
                    end: vec![0.0; dims],
                    frames: 0,
                };
                // The segment's ends as the weighted frames of the prototypes' own cuts; its
                // blended length (eq. 9's Σ w_p D_p, in frames) is the one less the other.
                let (mut start_frame, mut end_frame) = (0.0, 0.0);
                for (p, &wp) in weights[q].iter().enumerate() {
                    for c in 0..dims {
                        trend.start[c] += wp * prim.starts[p * dims + c];
                        trend.end[c] += wp * prim.ends[p * dims + c];
                    }
                    start_frame += wp * prim.cuts[p].0 as f64;
                    end_frame += wp * prim.cuts[p].1 as f64;
                }
                // To the nearest whole frame. A tie (half and half of prototypes whose lengths
                // differ by an odd number of frames) is settled by rounding the segment's two
                // ends instead: where segments follow one another in the prototypes' order with
                // the same weights, one's end is the next one's start, so a run of ties keeps
                // every boundary within half a frame of its blended time (ties of 33.5 frames
                // alternate 34 and 33, also where a segment of whole frames comes between
                // them). A segment's length depends on its own weights only (a drag re-blends
                // only the segments it changes); unit weights give the prototype's own frames.
                // A segment lasts at least two frames, however the durations extrapolate.
                let exact = (end_frame - start_frame).max(0.0);
                let below = exact.floor();
                let intervals = if (exact - below - 0.5).abs() < TIE_FRAMES {
                    let whole = |frame: f64| (frame + 0.5 + TIE_FRAMES).floor();
                    (whole(end_frame) - whole(start_frame)).clamp(below, below + 1.0)
                } else {
                    exact.round()
                };
                let intervals = intervals.max(1.0) as usize;
                trend.frames = intervals + 1;
                trend
            })
            .collect()
    }

    /// Blends and un-normalises the output segments the cache did not have, on all cores when
    /// there is enough of them.
    fn blend_segments(
        &self,
        misses: Vec<(usize, SegmentKey)>,
    ) -> Result<Vec<(usize, CachedSegment)>, MorphError> {
        let dims = self.dims;
        let values: usize = misses.iter().map(|(_, key)| key.rows() * dims).sum();
        let threads = if values < PARALLEL_VALUES {
            1
        } else {
            crate::parallel::cores()
        };
        let segment = |(i, key): (usize, SegmentKey)| -> (usize, CachedSegment) {
            let aligned = &self.primitives[key.primitive].aligned;
            let b = blend_time(aligned, &key.weights);
            let job = MorphSegment {
                aligned,
                weights: &key.weights,
                blend: &b,
                frames: key.frames,
                first: key.first,
                trend: (&key.start, &key.end),
            };
            let mut positions = vec![0.0; key.rows() * dims];
            let source = morph_frames_into(&job, &mut positions);
            let entry = CachedSegment {
                guard: b.guard.iter().map(|e| (e.start_u, e.end_u)).collect(),
                positions,
                source,
                key,
            };
            (i, entry)
        };
        crate::parallel::map(misses, threads, segment).ok_or(MorphError::WorkerFailed)
    }

    /// Where every output frame of `synthesis` is read in every prototype, through its
    /// primitive's time maps (section 2.3): the frames, fractional, of the prototypes (at the
    /// model's rate) that the frame blends. `order` and the weights must be the synthesis's.
    pub fn frame_sources(&self, synthesis: &Synthesis, order: &[usize]) -> Vec<FrameSource> {
        let mut out = Vec::with_capacity(synthesis.frames);
        for (i, (&q, reference)) in order.iter().zip(&synthesis.reference_position).enumerate() {
            let prim = &self.primitives[q];
            let aligned = &prim.aligned;
            let m = aligned.samples;
            let at = |r: f64| -> Vec<f64> {
                let k = (r.max(0.0) as usize).min(m.saturating_sub(2));
                let a = r - k as f64;
                prim.cuts
                    .iter()
                    .enumerate()
                    .map(|(p, &(start, end))| {
                        let map = &aligned.time_maps[p * m..(p + 1) * m];
                        let s = map[k] + a * (map[(k + 1).min(m - 1)] - map[k]);
                        start as f64 + s.clamp(0.0, 1.0) * (end - start) as f64
                    })
                    .collect()
            };
            let mut previous: Option<Vec<f64>> = None;
            for (j, &r) in reference.iter().enumerate() {
                let frames = at(r);
                // Segments after the first leave out the frame the previous one ends on.
                if j > 0 || i == 0 {
                    out.push(FrameSource {
                        primitive: q,
                        previous: previous.clone().unwrap_or_else(|| frames.clone()),
                        frames: frames.clone(),
                    });
                }
                previous = Some(frames);
            }
        }
        out
    }

    /// The synthesis as a motion named `name`, with the stick-figure edges of `like`.
    pub fn to_motion(
        &self,
        synthesis: &Synthesis,
        name: &str,
        like: &Motion,
    ) -> Result<Motion, MorphError> {
        self.motion_of(synthesis.positions.clone(), name, like)
    }

    /// [`Self::to_motion`] taking the positions instead of copying them.
    pub fn into_motion(
        &self,
        synthesis: Synthesis,
        name: &str,
        like: &Motion,
    ) -> Result<Motion, MorphError> {
        self.motion_of(synthesis.positions, name, like)
    }

    fn motion_of(
        &self,
        positions: Vec<f64>,
        name: &str,
        like: &Motion,
    ) -> Result<Motion, MorphError> {
        let mut m = Motion::new(name, self.fps, self.point_names.clone(), positions, None)?;
        // `like`'s stick figure on the model's points, by name: `like` may hold points the
        // model left out (markers a prototype never recorded).
        m.edges = if like.point_names() == self.point_names.as_slice() {
            like.edges.clone()
        } else {
            let index = |p: usize| {
                let name = like.point_names().get(p)?;
                self.point_names.iter().position(|n| n == name)
            };
            like.edges
                .iter()
                .filter_map(|&[a, b]| Some([index(a)?, index(b)?]))
                .collect()
        };
        m.up_axis = like.up_axis;
        m.source_units = like.source_units.clone();
        Ok(m)
    }
}

/// Below this many output values a synthesis blends on the caller's thread (threads cost more
/// than they save).
const PARALLEL_VALUES: usize = 200_000;

/// One output segment's trend line (eq. 9) and length in frames.
#[derive(Debug, Clone, PartialEq)]
struct Trend {
    start: Vec<f64>,
    end: Vec<f64>,
    frames: usize,
}

/// The continuity rules of the concatenation (section 2.4): natural neighbours (primitive `q`
/// then `q + 1`, as in the prototypes) meet at the average of the first's end and the second's
/// start; a primitive placed after one it did not follow in the prototypes is moved to start
/// where the previous one ends.
fn join_continuously(order: &[usize], trends: &mut [Trend]) {
    for i in 1..order.len().min(trends.len()) {
        let (before, after) = trends.split_at_mut(i);
        let (previous, next) = (&mut before[i - 1], &mut after[0]);
        if order[i] == order[i - 1] + 1 {
            for (e, s) in previous.end.iter_mut().zip(next.start.iter_mut()) {
                let mid = 0.5 * (*e + *s);
                *e = mid;
                *s = mid;
            }
        } else {
            for ((e, s), n_end) in previous
                .end
                .iter()
                .zip(next.start.iter_mut())
                .zip(next.end.iter_mut())
            {
                let shift = *e - *s;
                *s += shift;
                *n_end += shift;
            }
        }
    }
}

/// Each output segment's cache entry when it was computed before (segments after the first
/// leave out the frame the previous one ends on), and the keys of those to compute.
fn lookup(
    cache: &mut SegmentCache,
    weights: &[Vec<f64>],
    order: &[usize],
    trends: Vec<Trend>,
) -> (Vec<Option<CachedSegment>>, Vec<(usize, SegmentKey)>) {
    let mut entries = Vec::with_capacity(order.len());
    let mut misses = Vec::new();
    for (i, (&q, trend)) in order.iter().zip(trends).enumerate() {
        let key = SegmentKey {
            primitive: q,
            weights: weights[q].clone(),
            frames: trend.frames,
            first: usize::from(i > 0),
            start: trend.start,
            end: trend.end,
        };
        let entry = cache.take(&key);
        if entry.is_none() {
            misses.push((i, key));
        }
        entries.push(entry);
    }
    (entries, misses)
}

/// The output segments one after another: positions, boundaries, where time was held back, and
/// the reference sample of every frame.
fn assemble(
    entries: &[CachedSegment],
    order: &[usize],
    dims: usize,
    blended_segments: usize,
) -> Synthesis {
    let total_frames = entries.iter().map(|e| e.key.frames - 1).sum::<usize>() + 1;
    let mut positions = Vec::with_capacity(total_frames * dims);
    let mut boundaries = Vec::with_capacity(order.len() + 1);
    let mut guards = Vec::new();
    let mut reference_position = Vec::with_capacity(order.len());
    let mut first_frame = 0;
    for (i, entry) in entries.iter().enumerate() {
        positions.extend_from_slice(&entry.positions);
        let n = entry.key.frames;
        boundaries.push(first_frame);
        for &(start_u, end_u) in &entry.guard {
            guards.push(SegmentGuard {
                segment: i,
                primitive: order[i],
                start_frame: first_frame + (start_u * (n - 1) as f64).floor() as usize,
                end_frame: first_frame + (end_u * (n - 1) as f64).ceil() as usize,
            });
        }
        reference_position.push(entry.source.clone());
        first_frame += n - 1;
    }
    boundaries.push(total_frames - 1);
    Synthesis {
        positions,
        frames: total_frames,
        boundaries,
        guards,
        reference_position,
        blended_segments,
    }
}

/// A segment's blended length this close to half a frame past a whole one is a tie, and a
/// blended end frame this close below a half rounds up like the half itself (frames).
const TIE_FRAMES: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    fn trend(start: f64, end: f64) -> Trend {
        Trend {
            start: vec![start, -start],
            end: vec![end, -end],
            frames: 10,
        }
    }

    #[test]
    fn natural_neighbours_meet_at_the_average_of_their_end_points() {
        let mut trends = vec![trend(0.0, 1.0), trend(3.0, 4.0), trend(5.0, 6.0)];
        join_continuously(&[0, 1, 2], &mut trends);
        // 1 and 3 meet at 2; then 4 and 5 at 4.5: each boundary alone.
        assert_eq!(trends[0], trend(0.0, 2.0));
        assert_eq!(trends[1], trend(2.0, 4.5));
        assert_eq!(trends[2], trend(4.5, 6.0));
    }

    #[test]
    fn a_primitive_out_of_its_place_starts_where_the_previous_ends() {
        // Primitive 2 after 0 (not its neighbour): shifted whole, its extent kept; then 1 after
        // 2 (not its neighbour either) follows on from the shifted end.
        let mut trends = vec![trend(0.0, 1.0), trend(5.0, 7.0), trend(3.0, 4.0)];
        join_continuously(&[0, 2, 1], &mut trends);
        assert_eq!(trends[0], trend(0.0, 1.0), "the first stays");
        assert_eq!(trends[1], trend(1.0, 3.0));
        assert_eq!(trends[2], trend(3.0, 4.0));
        // A repeat (0 then 0) is not a natural neighbour.
        let mut repeat = vec![trend(0.0, 1.0), trend(0.0, 1.0)];
        join_continuously(&[0, 0], &mut repeat);
        assert_eq!(repeat[1], trend(1.0, 2.0));
    }
}
