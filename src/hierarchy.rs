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
        if order.is_empty() {
            return Err(MorphError::EmptyOrder);
        }
        if let Some((index, &value)) = order
            .iter()
            .enumerate()
            .find(|(_, &v)| v >= self.primitives.len())
        {
            return Err(MorphError::BadOrder {
                index,
                value,
                primitives: self.primitives.len(),
            });
        }
        let dims = self.dims;
        // Eq. 9: start and end points and durations per output segment.
        let mut starts: Vec<Vec<f64>> = Vec::with_capacity(order.len());
        let mut ends: Vec<Vec<f64>> = Vec::with_capacity(order.len());
        let mut frames_of: Vec<usize> = Vec::with_capacity(order.len());
        for &q in order {
            let prim = &self.primitives[q];
            let w = &weights[q];
            let mut s = vec![0.0; dims];
            let mut e = vec![0.0; dims];
            let mut d = 0.0;
            for (p, &wp) in w.iter().enumerate() {
                for c in 0..dims {
                    s[c] += wp * prim.starts[p * dims + c];
                    e[c] += wp * prim.ends[p * dims + c];
                }
                d += wp * prim.durations_s[p];
            }
            // A segment lasts at least two frames, however the durations extrapolate.
            frames_of.push(((d * self.fps).round().max(1.0) as usize) + 1);
            starts.push(s);
            ends.push(e);
        }
        // Continuity: natural neighbours meet at the average of their start and end; a
        // primitive placed after one it did not follow in the prototypes starts where it ends.
        for i in 1..order.len() {
            if order[i] == order[i - 1] + 1 {
                for c in 0..dims {
                    let mid = 0.5 * (ends[i - 1][c] + starts[i][c]);
                    ends[i - 1][c] = mid;
                    starts[i][c] = mid;
                }
            } else {
                for c in 0..dims {
                    let shift = ends[i - 1][c] - starts[i][c];
                    starts[i][c] += shift;
                    ends[i][c] += shift;
                }
            }
        }
        let total_frames = frames_of.iter().map(|f| f - 1).sum::<usize>() + 1;
        // Each output segment is independent now (segments after the first leave out the frame
        // the previous one ends on): taken from the cache when it was computed before, else
        // blended and un-normalised, on all cores when there is enough of it.
        let mut entries: Vec<Option<CachedSegment>> = Vec::with_capacity(order.len());
        let mut misses: Vec<(usize, SegmentKey)> = Vec::new();
        for (i, ((&q, start), end)) in order.iter().zip(starts).zip(ends).enumerate() {
            let key = SegmentKey {
                primitive: q,
                weights: weights[q].clone(),
                frames: frames_of[i],
                first: usize::from(i > 0),
                start,
                end,
            };
            let entry = cache.take(&key);
            if entry.is_none() {
                misses.push((i, key));
            }
            entries.push(entry);
        }
        let segment = |key: SegmentKey| -> CachedSegment {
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
            CachedSegment {
                guard: b.guard.iter().map(|e| (e.start_u, e.end_u)).collect(),
                positions,
                source,
                key,
            }
        };
        let miss_count = misses.len();
        let miss_values: usize = misses.iter().map(|(_, key)| key.rows() * dims).sum();
        let threads = std::thread::available_parallelism()
            .map_or(1, |t| t.get())
            .min(miss_count)
            .max(1);
        let computed: Vec<(usize, CachedSegment)> = if threads == 1 || miss_values < 200_000 {
            misses
                .into_iter()
                .map(|(i, key)| (i, segment(key)))
                .collect()
        } else {
            let chunk = miss_count.div_ceil(threads);
            let mut groups: Vec<Vec<(usize, SegmentKey)>> = Vec::new();
            for (k, miss) in misses.into_iter().enumerate() {
                if k % chunk == 0 {
                    groups.push(Vec::new());
                }
                if let Some(g) = groups.last_mut() {
                    g.push(miss);
                }
            }
            std::thread::scope(|scope| {
                let handles: Vec<_> = groups
                    .into_iter()
                    .map(|group| {
                        let segment = &segment;
                        scope.spawn(move || {
                            group
                                .into_iter()
                                .map(|(i, key)| (i, segment(key)))
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| h.join().unwrap_or_default())
                    .collect()
            })
        };
        if computed.len() != miss_count {
            return Err(MorphError::WorkerFailed);
        }
        for (i, entry) in computed {
            entries[i] = Some(entry);
        }
        let Some(entries) = entries.into_iter().collect::<Option<Vec<_>>>() else {
            return Err(MorphError::WorkerFailed);
        };
        let mut positions = Vec::with_capacity(total_frames * dims);
        for entry in &entries {
            positions.extend_from_slice(&entry.positions);
        }
        let mut boundaries = Vec::with_capacity(order.len() + 1);
        let mut guards = Vec::new();
        let mut reference_position = Vec::with_capacity(order.len());
        let mut first_frame = 0;
        for (i, entry) in entries.iter().enumerate() {
            let n = frames_of[i];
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
        cache.segments = entries;
        Ok(Synthesis {
            positions,
            frames: total_frames,
            boundaries,
            guards,
            reference_position,
            blended_segments: miss_count,
        })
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
        m.edges = like.edges.clone();
        m.up_axis = like.up_axis;
        m.source_units = like.source_units.clone();
        Ok(m)
    }
}
