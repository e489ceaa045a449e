//! Analysis by synthesis: where a new performance lies between the prototypes of a hierarchical
//! model, primitive by primitive. The paper presents STMMs as suitable "for both the synthesis
//! and analysis of movements" (section 1); Giese and Poggio (ref. 11) recognised gaits by the
//! linear-combination weights that best reproduce them, and Ilg and Giese (ref. 16) estimated
//! karate skill levels with the same algorithms.
//!
//! For primitive l the performance's segment is normalised as the prototypes' were (eq. 8:
//! resampled to the model's steps, linear trend subtracted) and brought into correspondence with
//! the primitive's reference (eqs. 5-6, with the model's λ σ²), which gives its fields τ*(u) and
//! ξ*(u). A morph with weights w has the fields Σ w_p τ_p and Σ w_p ξ_p (eq. 7) and the duration
//! and start-to-end displacement Σ w_p D_p and Σ w_p Δ_p (eq. 9). The weights minimise the
//! energy of eq. 6 of what they leave unexplained,
//!
//! Σ_u |Σ w_p ξ_p(u) − ξ*(u)|² / σ² + λ_t Σ_u (Σ w_p τ_p(u) − τ*(u))²
//!   + (K/3) |Σ w_p Δ_p − Δ*|² / σ² + λ_t (K/3) ((Σ w_p D_p − D*) / D̄)²,
//!
//! subject to Σ w_p = 1 (and, optionally, w_p ≥ 0), with K the model's samples per primitive,
//! σ² its spatial variance and λ_t a normalised weight like λ of eq. 6 (10 by default,
//! [`DEFAULT_TIME_WEIGHT`]). Eq. 9 makes neighbouring primitives meet at the average of one's
//! end and the other's start, so the displacements couple neighbours: all primitives' weights
//! are fitted at once. The displacement and duration terms count as much as a linear trend or a
//! uniform time scaling over the K samples would. The residual is that energy as a fraction of
//! the performance's own spatial variation about its mean (Σ_u |ζ*(u) − μ*|² / σ², the same
//! units), so that it can be compared across primitives and files; the explained fraction is
//! one minus it.
//!
//! A performance can be cut by hand, or automatically ([`segment_and_estimate`]): every
//! prototype's templates propose a segmentation (section 2.2), the one the model explains best
//! is kept and its boundaries are moved to where the fit's unexplained energy is least
//! ([`refine_cuts`]), analysis by synthesis once more. Walks and runs given as whole takes are
//! analysed cycle by cycle instead ([`analyse_cycles`]).

mod cycles;
mod support;
mod travel;

pub use cycles::{analyse_cycles, CycleAnalysis, CycleFit};
pub use travel::Travel;

use serde::Serialize;

use crate::correspondence::{correspond_with_lambda, CorrespondenceError};
use crate::hierarchy::{
    normalise_segment, positions_in_order, HierarchicalModel, HierarchyParams, MorphError,
};
use crate::motion::{Motion, MotionError};

/// The default λ_t. Time shifts are read more reliably than spatial shifts (a field's spatial
/// part also holds what the re-alignment of a performance gets slightly wrong): with 10 instead
/// of eq. 6's λ = 1, known weights of generated kata morphs come back 2-4 times closer and more
/// real walks are recognised by style (README).
pub const DEFAULT_TIME_WEIGHT: f64 = 10.0;

/// Estimation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateParams {
    /// Keep every weight ≥ 0 (convex combinations); otherwise weights only sum to 1 and may
    /// extrapolate.
    pub convex: bool,
    /// λ_t: the weight of the time-shift residual against the spatial one (normalised, as λ of
    /// eq. 6).
    pub time_weight: f64,
    /// Weight of the start-to-end displacement term (1: as much as a linear trend over the
    /// primitive). Where neighbouring primitives have different weights, eq. 9 averages their
    /// shared end points, so a performance's displacement is only roughly Σ w_p Δ_p.
    pub displacement_weight: f64,
}

impl Default for EstimateParams {
    fn default() -> Self {
        Self {
            convex: false,
            time_weight: DEFAULT_TIME_WEIGHT,
            displacement_weight: 1.0,
        }
    }
}

/// Ways an estimate can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    #[error("the performance has no point {point:?}, which the prototypes have")]
    MissingPoint { point: String },
    #[error("point {point:?} of the performance has no valid sample")]
    NoSamples { point: String },
    #[error("the performance has {found} primitives, the model {expected}")]
    PrimitiveCount { expected: usize, found: usize },
    #[error("primitive {primitive}: {start}..{end} is not an interval inside the performance's {frames} frames")]
    BadCut {
        primitive: usize,
        start: usize,
        end: usize,
        frames: usize,
    },
    #[error("a weight of the fit, {value}, is not a finite number ≥ 0")]
    BadFitWeight { value: f64 },
    #[error("the prototypes' fields are degenerate: no weights fit")]
    Degenerate,
    #[error("{found} prototype(s): weights are estimated between at least two (with one, its weight is 1 whatever the performance)")]
    TooFewPrototypes { found: usize },
    #[error(transparent)]
    Correspondence(#[from] CorrespondenceError),
    #[error(transparent)]
    Motion(#[from] MotionError),
    #[error(transparent)]
    Morph(#[from] MorphError),
}

/// One primitive's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrimitiveEstimate {
    pub primitive: usize,
    /// The performance's frames of this primitive (inclusive).
    pub start: usize,
    pub end: usize,
    /// One weight per prototype, summing to 1.
    pub weights: Vec<f64>,
    /// Unexplained energy as a fraction of the performance's own variation.
    pub residual: f64,
    /// 1 − residual, at least 0.
    pub explained: f64,
    /// The unexplained energy and the performance's variation (normalised units).
    pub unexplained_energy: f64,
    pub variation: f64,
}

/// The estimate of a whole performance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    pub primitives: Vec<PrimitiveEstimate>,
    /// The primitives' weights averaged, each primitive counting with its variation.
    pub weights: Vec<f64>,
    /// All primitives' unexplained energy as a fraction of all their variation.
    pub residual: f64,
    pub explained: f64,
}

/// A least-squares problem in Gram form, minimise xᵀ G x − 2 hᵀ x + c, over variables split
/// into groups that each sum to 1 (one group per primitive, one variable per prototype).
#[derive(Clone)]
struct Normal {
    gram: Vec<f64>,
    h: Vec<f64>,
    c: f64,
    groups: Vec<std::ops::Range<usize>>,
}

impl Normal {
    fn zero(n: usize, groups: Vec<std::ops::Range<usize>>) -> Self {
        Self {
            gram: vec![0.0; n * n],
            h: vec![0.0; n],
            c: 0.0,
            groups,
        }
    }

    fn len(&self) -> usize {
        self.h.len()
    }

    /// Adds the term |Σ_v x_v col_v − target|² (columns given sparsely by variable).
    fn add_term(&mut self, columns: &[(usize, Vec<f64>)], target: &[f64]) {
        let n = self.len();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
        for (u, cu) in columns {
            for (v, cv) in columns {
                self.gram[u * n + v] += dot(cu, cv);
            }
            self.h[*u] += dot(cu, target);
        }
        self.c += dot(target, target);
    }

    /// The energy at `x`.
    fn energy(&self, x: &[f64]) -> f64 {
        let n = self.len();
        let mut e = self.c;
        for i in 0..n {
            e -= 2.0 * self.h[i] * x[i];
            e += x[i] * (0..n).map(|j| self.gram[i * n + j] * x[j]).sum::<f64>();
        }
        e.max(0.0)
    }
}

/// Samples of the dynamic programme and sweeps of the refinement for a performance's fields.
const PRECISE_DP_SAMPLES: usize = 128;
const PRECISE_SWEEPS: usize = 8;

/// What one primitive contributes: its fields' term in feature space, its displacement's scale
/// and the performance's variation.
#[derive(Clone)]
struct PrimitiveTerms {
    /// |A w − b|² in Gram form over this primitive's P weights, where the columns of A are the
    /// prototypes' feature vectors and b the performance's: ξ / σ, √λ_t τ, √(λ_t K/3) D / D̄.
    /// (The vectors themselves, K · dims long, are not kept.)
    fields: Normal,
    /// √(K/3) / σ times the displacement weight's root.
    displacement_scale: f64,
    variation: f64,
}

/// The fields of the performance's primitive `l` against the prototypes'.
fn primitive_terms(
    model: &HierarchicalModel,
    l: usize,
    params: &HierarchyParams,
    segment: &[f64],
    duration_s: f64,
    options: &EstimateParams,
    coarse: bool,
) -> Result<PrimitiveTerms, EstimateError> {
    let primitive = &model.primitives[l];
    let aligned = &primitive.aligned;
    let (dims, k) = (aligned.dims, aligned.samples);
    let p = aligned.prototype_count();
    let variance = if primitive.spatial_variance > 0.0 && primitive.spatial_variance.is_finite() {
        primitive.spatial_variance
    } else {
        1.0
    };
    let curve = normalise_segment(segment, dims, k);
    // The performance's fields are what the weights are read from: a finer dynamic programme
    // and more refinement than the model's own correspondences need (a search over cuts makes do
    // with the model's).
    let mut precise = params.correspondence;
    if !coarse {
        precise.dp_samples = precise.dp_samples.max(PRECISE_DP_SAMPLES);
        precise.refine_sweeps = precise.refine_sweeps.max(PRECISE_SWEEPS);
    }
    let own = correspond_with_lambda(
        &aligned.reference,
        &curve,
        dims,
        &precise,
        primitive.effective_lambda,
    )?;
    let mean_duration = primitive.durations_s.iter().sum::<f64>() / p.max(1) as f64;
    let mean_duration = if mean_duration > 0.0 {
        mean_duration
    } else {
        1.0
    };
    let last = (k - 1).max(1) as f64;
    let (space, time) = (1.0 / variance.sqrt(), options.time_weight.sqrt());
    let trend = (k as f64 / 3.0).sqrt();
    let features = |warped: &[f64], time_map: &[f64], d: f64| -> Vec<f64> {
        let mut f = Vec::with_capacity(k * dims + k + 1);
        f.extend(
            warped
                .iter()
                .zip(&aligned.reference)
                .map(|(w, r)| (w - r) * space),
        );
        f.extend(
            time_map
                .iter()
                .enumerate()
                .map(|(i, s)| (s - i as f64 / last) * time),
        );
        f.push(d / mean_duration * trend * time);
        f
    };
    let columns: Vec<(usize, Vec<f64>)> = (0..p)
        .map(|q| {
            (
                q,
                features(
                    &aligned.warped[q * k * dims..(q + 1) * k * dims],
                    &aligned.time_maps[q * k..(q + 1) * k],
                    primitive.durations_s[q],
                ),
            )
        })
        .collect();
    let target = features(&own.warped, &own.time_map, duration_s);
    let mut fields = Normal::zero(p, Vec::new());
    fields.add_term(&columns, &target);
    // The performance's own spatial variation about its mean (normalised by σ²).
    let mut mean = vec![0.0; dims];
    for row in curve.chunks_exact(dims) {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v / k as f64;
        }
    }
    let variation = curve
        .chunks_exact(dims)
        .map(|row| {
            row.iter()
                .zip(&mean)
                .map(|(v, m)| (v - m).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>()
        / variance;
    Ok(PrimitiveTerms {
        fields,
        displacement_scale: trend * options.displacement_weight.sqrt() * space,
        variation,
    })
}

/// The displacement of primitive `l` of a hierarchical morph (eq. 9) as a linear function of
/// all primitives' weights: its end minus its start, where natural neighbours meet at the
/// average of one's end and the other's start. Columns by variable `l · P + p`, scaled.
fn displacement_columns(model: &HierarchicalModel, l: usize, scale: f64) -> Vec<(usize, Vec<f64>)> {
    let (dims, p, count) = (model.dims, model.prototype_count, model.primitives.len());
    let point = |m: usize, q: usize, end: bool| {
        let prim = &model.primitives[m];
        let source = if end { &prim.ends } else { &prim.starts };
        source[q * dims..(q + 1) * dims].to_vec()
    };
    let mut columns: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut add = |variable: usize, coefficient: f64, v: Vec<f64>| {
        let scaled: Vec<f64> = v.iter().map(|x| x * coefficient * scale).collect();
        match columns.iter_mut().find(|(u, _)| *u == variable) {
            Some((_, c)) => c.iter_mut().zip(&scaled).for_each(|(a, b)| *a += b),
            None => columns.push((variable, scaled)),
        }
    };
    for q in 0..p {
        // The end, shared with the next primitive.
        if l + 1 < count {
            add(l * p + q, 0.5, point(l, q, true));
            add((l + 1) * p + q, 0.5, point(l + 1, q, false));
        } else {
            add(l * p + q, 1.0, point(l, q, true));
        }
        // The start, shared with the previous one.
        if l > 0 {
            add((l - 1) * p + q, -0.5, point(l - 1, q, true));
            add(l * p + q, -0.5, point(l, q, false));
        } else {
            add(l * p + q, -1.0, point(l, q, false));
        }
    }
    columns
}

/// The variables on `free` (the others 0) that minimise the energy with every group summing to
/// 1: the KKT system [G Eᵀ; E 0] [x; ν] = [h; 1], with a ridge of 1e-10 of G's mean diagonal
/// against prototypes whose fields coincide. Every group needs a free variable.
fn solve_on(normal: &Normal, free: &[usize]) -> Option<Vec<f64>> {
    let n = normal.len();
    let scale = (0..n).map(|i| normal.gram[i * n + i]).sum::<f64>() / n.max(1) as f64;
    let ridge = 1e-10 * scale.max(f64::MIN_POSITIVE);
    let (f, g) = (free.len(), normal.groups.len());
    let gram = nalgebra::DMatrix::from_fn(f, f, |a, b| {
        normal.gram[free[a] * n + free[b]] + if a == b { ridge } else { 0.0 }
    });
    let groups = nalgebra::DMatrix::from_fn(g, f, |k, a| {
        if normal.groups[k].contains(&free[a]) {
            1.0
        } else {
            0.0
        }
    });
    let h = nalgebra::DVector::from_fn(f, |a, _| normal.h[free[a]]);
    let ones = nalgebra::DVector::from_element(g, 1.0);
    let solution = crate::linalg::solve_kkt(gram, &groups, &h, &ones, 1e-300)?;
    if solution.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut x = vec![0.0; n];
    for (a, &i) in free.iter().enumerate() {
        x[i] = solution[a];
    }
    Some(x)
}

/// The variables with every group summing to 1 (and, when `convex`, none negative) with the
/// least energy. The convex case is an active-set method: a variable that comes out negative
/// leaves the free set, a zero one whose gradient says it would lower the energy rejoins it.
fn fit(normal: &Normal, convex: bool) -> Option<Vec<f64>> {
    let n = normal.len();
    let mut free: Vec<usize> = (0..n).collect();
    let mut x = solve_on(normal, &free)?;
    if !convex {
        return Some(x);
    }
    let group_of = |i: usize| normal.groups.iter().position(|g| g.contains(&i));
    for _ in 0..4 * n + 4 {
        // The most negative variable whose group keeps another free one.
        let negative = free
            .iter()
            .copied()
            .filter(|&i| x[i] < 0.0)
            .filter(|&i| {
                let g = group_of(i);
                free.iter().filter(|&&j| group_of(j) == g).count() > 1
            })
            .min_by(|&a, &b| x[a].total_cmp(&x[b]));
        if let Some(worst) = negative {
            free.retain(|&i| i != worst);
            x = solve_on(normal, &free)?;
            continue;
        }
        // KKT: the gradient 2(Gx − h) is one ν per group on its free variables; a zero
        // variable whose gradient is below its group's ν would lower the energy if it grew.
        let gradient: Vec<f64> = (0..n)
            .map(|i| {
                2.0 * ((0..n).map(|j| normal.gram[i * n + j] * x[j]).sum::<f64>() - normal.h[i])
            })
            .collect();
        let nu: Vec<f64> = normal
            .groups
            .iter()
            .map(|g| {
                let members: Vec<usize> = free.iter().copied().filter(|i| g.contains(i)).collect();
                members.iter().map(|&i| gradient[i]).sum::<f64>() / members.len().max(1) as f64
            })
            .collect();
        let tolerance = 1e-12 * (normal.c.abs() + 1.0);
        let join = (0..n)
            .filter(|i| !free.contains(i))
            .filter_map(|i| group_of(i).map(|g| (i, gradient[i] - nu[g])))
            .filter(|(_, d)| *d < -tolerance)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let Some((join, _)) = join else {
            break;
        };
        free.push(join);
        free.sort_unstable();
        let next = solve_on(normal, &free)?;
        if next[join] <= 0.0 {
            // Joining does not help after all: keep the current optimum.
            break;
        }
        x = next;
    }
    // Clean up round-off: clamp at 0 and renormalise every group.
    for g in &normal.groups {
        for v in x[g.clone()].iter_mut() {
            *v = v.max(0.0);
        }
        let sum: f64 = x[g.clone()].iter().sum();
        if sum <= 0.0 {
            return None;
        }
        for v in x[g.clone()].iter_mut() {
            *v /= sum;
        }
    }
    Some(x)
}

/// Estimates the weights of `performance` cut into the model's primitives by `cuts` (inclusive
/// frames of the performance, one per primitive, in the model's order). `params` must be those
/// the model was built with. A performance at another rate is resampled to the model's.
pub fn estimate(
    model: &HierarchicalModel,
    params: &HierarchyParams,
    performance: &Motion,
    cuts: &[(usize, usize)],
    options: &EstimateParams,
) -> Result<Estimate, EstimateError> {
    let fields = performance_fields(model, params, performance, cuts, options)?;
    fit_fields(model, &fields, options)
}

/// A performance's fields against the model, primitive by primitive: the expensive part of
/// [`estimate`] (a correspondence per primitive).
pub struct PerformanceFields {
    terms: Vec<PrimitiveTerms>,
    /// Per primitive, the performance's start-to-end displacement, scaled as its term.
    displacements: Vec<Vec<f64>>,
    /// The cuts in the performance's own frames.
    frames: Vec<(usize, usize)>,
}

/// A performance at the model's rate with its points in the model's order, ready to give the
/// fields of any cut.
struct Prepared<'a> {
    model: &'a HierarchicalModel,
    params: &'a HierarchyParams,
    options: &'a EstimateParams,
    /// `frames × dims`, gaps bridged.
    positions: Vec<f64>,
    frames: usize,
    /// Model frames per performance frame.
    ratio: f64,
    /// The model's own correspondence settings rather than the finer ones (for searches).
    coarse: bool,
}

impl<'a> Prepared<'a> {
    fn new(
        model: &'a HierarchicalModel,
        params: &'a HierarchyParams,
        performance: &Motion,
        options: &'a EstimateParams,
    ) -> Result<Self, EstimateError> {
        for value in [options.time_weight, options.displacement_weight] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(EstimateError::BadFitWeight { value });
            }
        }
        let ratio = model.fps / performance.fps();
        let resampled;
        let motion = if (ratio - 1.0).abs() <= 1e-9 {
            performance
        } else {
            resampled = performance.resample_to_rate(model.fps)?;
            &resampled
        };
        let positions = positions_in_order(motion, &model.point_names, 0).map_err(|e| match e {
            MorphError::MissingPoint { point, .. } => EstimateError::MissingPoint { point },
            MorphError::NoSamples { point, .. } => EstimateError::NoSamples { point },
            other => EstimateError::Morph(other),
        })?;
        Ok(Self {
            model,
            params,
            options,
            frames: motion.frame_count(),
            positions,
            ratio,
            coarse: false,
        })
    }

    /// Performance frames to model frames and back.
    fn to_model(&self, (s, e): (usize, usize)) -> (usize, usize) {
        let last = self.frames.saturating_sub(1);
        let s = ((s as f64) * self.ratio).round() as usize;
        (
            s.min(last),
            (((e as f64) * self.ratio).round() as usize).clamp(s + 1, last.max(s + 1)),
        )
    }
    fn to_performance(&self, (s, e): (usize, usize)) -> (usize, usize) {
        (
            (s as f64 / self.ratio).round() as usize,
            (e as f64 / self.ratio).round() as usize,
        )
    }

    /// The terms of primitive `l` cut at model frames `start..=end`, and its scaled
    /// displacement.
    fn primitive(
        &self,
        l: usize,
        (start, end): (usize, usize),
    ) -> Result<(PrimitiveTerms, Vec<f64>), EstimateError> {
        let dims = self.model.dims;
        let segment = &self.positions[start * dims..(end + 1) * dims];
        let duration_s = (end - start) as f64 / self.model.fps;
        let t = primitive_terms(
            self.model,
            l,
            self.params,
            segment,
            duration_s,
            self.options,
            self.coarse,
        )?;
        let displacement = (0..dims)
            .map(|c| {
                (self.positions[end * dims + c] - self.positions[start * dims + c])
                    * t.displacement_scale
            })
            .collect();
        Ok((t, displacement))
    }
}

/// Checks `cuts` (performance frames) against the model and the performance.
fn check_cuts(
    model: &HierarchicalModel,
    cuts: &[(usize, usize)],
    frames: usize,
) -> Result<(), EstimateError> {
    if cuts.len() != model.primitives.len() {
        return Err(EstimateError::PrimitiveCount {
            expected: model.primitives.len(),
            found: cuts.len(),
        });
    }
    for (primitive, &(start, end)) in cuts.iter().enumerate() {
        if start >= end || end >= frames {
            return Err(EstimateError::BadCut {
                primitive,
                start,
                end,
                frames,
            });
        }
    }
    Ok(())
}

/// The first stage of [`estimate`]: checks, resampling and the correspondences.
pub fn performance_fields(
    model: &HierarchicalModel,
    params: &HierarchyParams,
    performance: &Motion,
    cuts: &[(usize, usize)],
    options: &EstimateParams,
) -> Result<PerformanceFields, EstimateError> {
    if model.prototype_count < 2 {
        return Err(EstimateError::TooFewPrototypes {
            found: model.prototype_count,
        });
    }
    check_cuts(model, cuts, performance.frame_count())?;
    let prepared = Prepared::new(model, params, performance, options)?;
    let mut terms = Vec::with_capacity(cuts.len());
    let mut displacements = Vec::with_capacity(cuts.len());
    for (l, &cut) in cuts.iter().enumerate() {
        let (t, d) = prepared.primitive(l, prepared.to_model(cut))?;
        terms.push(t);
        displacements.push(d);
    }
    Ok(PerformanceFields {
        terms,
        displacements,
        frames: cuts.to_vec(),
    })
}

/// Shortest primitive the refinement leaves (model frames).
const MIN_PRIMITIVE_FRAMES: usize = 4;
/// Rounds over all boundaries.
const REFINE_SWEEPS: usize = 3;
/// A boundary's first step is its shorter neighbour's duration divided by this.
const INITIAL_STEP_DIVISOR: usize = 32;

/// Moves the boundaries of `cuts` (performance frames, e.g. from [`segment_performance`]) to
/// where the model explains the performance best, by analysis by synthesis: coordinate descent
/// on the boundaries (one shared by two neighbours moves for both), each tried a step earlier
/// and later, a move kept when the unexplained energy of the joint fit falls. The first step is
/// a 32nd of its shorter neighbour (the cuts of [`segment_performance`] are a few frames off);
/// a step that gains is doubled for the next try, up to a quarter of that neighbour (so cuts
/// far off still come back), one that does not is halved, down to one frame. Each try costs
/// the correspondences of the two primitives it changes (the others are kept). Returns the
/// cuts and their estimate.
pub fn refine_cuts(
    model: &HierarchicalModel,
    params: &HierarchyParams,
    performance: &Motion,
    cuts: &[(usize, usize)],
    options: &EstimateParams,
) -> Result<(Vec<(usize, usize)>, Estimate), EstimateError> {
    check_cuts(model, cuts, performance.frame_count())?;
    let mut prepared = Prepared::new(model, params, performance, options)?;
    prepared.coarse = true;
    let mut cuts: Vec<(usize, usize)> = cuts.iter().map(|&c| prepared.to_model(c)).collect();
    let mut cache: Cache = std::collections::HashMap::new();
    // The correspondences `trials` need that are not yet known, on all cores.
    let fill = |cache: &mut Cache, trials: &[&[(usize, usize)]]| -> Result<(), EstimateError> {
        let mut missing: Vec<(usize, (usize, usize))> = Vec::new();
        for trial in trials {
            for (l, &cut) in trial.iter().enumerate() {
                if !cache.contains_key(&(l, cut.0, cut.1)) && !missing.contains(&(l, cut)) {
                    missing.push((l, cut));
                }
            }
        }
        let threads = crate::parallel::cores().min(missing.len());
        let found = crate::parallel::map(missing.clone(), threads, |(l, cut)| {
            prepared.primitive(l, cut)
        })
        .ok_or(MorphError::WorkerFailed)?;
        for ((l, cut), terms) in missing.into_iter().zip(found) {
            cache.insert((l, cut.0, cut.1), terms?);
        }
        Ok(())
    };
    // The unexplained energy of the joint fit for `cuts`.
    let evaluate = |cache: &mut Cache, cuts: &[(usize, usize)]| -> Result<f64, EstimateError> {
        fill(cache, &[cuts])?;
        let mut terms = Vec::with_capacity(cuts.len());
        let mut displacements = Vec::with_capacity(cuts.len());
        for (l, &cut) in cuts.iter().enumerate() {
            let (t, d) = &cache[&(l, cut.0, cut.1)];
            terms.push(t.clone());
            displacements.push(d.clone());
        }
        let fields = PerformanceFields {
            terms,
            displacements,
            frames: cuts.iter().map(|&c| prepared.to_performance(c)).collect(),
        };
        let e = fit_fields(model, &fields, options)?;
        Ok(e.primitives.iter().map(|p| p.unexplained_energy).sum())
    };
    let mut best = evaluate(&mut cache, &cuts)?;
    let last = prepared.frames.saturating_sub(1);
    // A boundary: the positions (primitive, 0 = start / 1 = end) that share one frame.
    let handles = |cuts: &[(usize, usize)]| -> Vec<Vec<(usize, usize)>> {
        let mut out: Vec<Vec<(usize, usize)>> = Vec::new();
        for (l, &(s, _)) in cuts.iter().enumerate() {
            match out.last_mut() {
                Some(h) if l > 0 && cuts[l - 1].1 == s => h.push((l, 0)),
                _ => out.push(vec![(l, 0)]),
            }
            out.push(vec![(l, 1)]);
        }
        out
    };
    for _ in 0..REFINE_SWEEPS {
        let mut moved = false;
        for handle in handles(&cuts) {
            let span = handle
                .iter()
                .map(|&(l, _)| cuts[l].1 - cuts[l].0)
                .min()
                .unwrap_or(1);
            let widest = (span / 4).max(1);
            let mut step = (span / INITIAL_STEP_DIVISOR).clamp(1, widest);
            loop {
                // Both tries, earlier then later (each when it keeps the cuts in order), their
                // correspondences made side by side.
                let trials: Vec<Vec<(usize, usize)>> = [-1i64, 1]
                    .into_iter()
                    .filter_map(|direction| {
                        moved_boundary(&cuts, &handle, direction * step as i64, last)
                    })
                    .collect();
                let wanted: Vec<&[(usize, usize)]> = trials.iter().map(Vec::as_slice).collect();
                fill(&mut cache, &wanted)?;
                let mut improved = false;
                for trial in trials {
                    let energy = evaluate(&mut cache, &trial)?;
                    if energy < best {
                        best = energy;
                        cuts = trial;
                        improved = true;
                        moved = true;
                        break;
                    }
                }
                if improved {
                    step = (step * 2).min(widest);
                } else {
                    if step == 1 {
                        break;
                    }
                    step /= 2;
                }
            }
        }
        if !moved {
            break;
        }
    }
    let cuts: Vec<(usize, usize)> = cuts.iter().map(|&c| prepared.to_performance(c)).collect();
    // The estimate of the cuts found, with the fine correspondences.
    let estimate = self::estimate(model, params, performance, &cuts, options)?;
    Ok((cuts, estimate))
}

/// Correspondence terms and displacements per (primitive, start, end) in model frames.
type Cache = std::collections::HashMap<(usize, usize, usize), (PrimitiveTerms, Vec<f64>)>;

/// `cuts` with one boundary (`handle`: the (primitive, 0 = start / 1 = end) positions at it)
/// moved by `by` frames, or `None` when that leaves frames `0..=last` or puts the cuts out of
/// order (every primitive keeps [`MIN_PRIMITIVE_FRAMES`]).
fn moved_boundary(
    cuts: &[(usize, usize)],
    handle: &[(usize, usize)],
    by: i64,
    last: usize,
) -> Option<Vec<(usize, usize)>> {
    let mut trial = cuts.to_vec();
    for &(l, which) in handle {
        let cut = trial.get_mut(l)?;
        let frame = if which == 0 { &mut cut.0 } else { &mut cut.1 };
        let to = usize::try_from(*frame as i64 + by)
            .ok()
            .filter(|&to| to <= last)?;
        *frame = to;
    }
    let ordered = trial.iter().all(|&(s, e)| s + MIN_PRIMITIVE_FRAMES <= e)
        && trial.windows(2).all(|w| w[0].1 <= w[1].0);
    ordered.then_some(trial)
}

/// Fits the weights to a performance's fields (the cheap part of [`estimate`]).
pub fn fit_fields(
    model: &HierarchicalModel,
    fields: &PerformanceFields,
    options: &EstimateParams,
) -> Result<Estimate, EstimateError> {
    let p = model.prototype_count;
    if p < 2 {
        return Err(EstimateError::TooFewPrototypes { found: p });
    }
    let count = fields.terms.len();
    // One fit of all weights: the displacements couple neighbouring primitives through their
    // shared end points (eq. 9).
    let groups: Vec<std::ops::Range<usize>> = (0..count).map(|l| l * p..(l + 1) * p).collect();
    let mut normal = Normal::zero(count * p, groups);
    let mut moved_columns = Vec::with_capacity(count);
    let n = count * p;
    for (l, t) in fields.terms.iter().enumerate() {
        // This primitive's block of the fields' term, then its displacement's term.
        let block = &t.fields;
        for i in 0..p {
            for j in 0..p {
                normal.gram[(l * p + i) * n + l * p + j] += block.gram[i * p + j];
            }
            normal.h[l * p + i] += block.h[i];
        }
        normal.c += block.c;
        let moved = displacement_columns(model, l, t.displacement_scale);
        normal.add_term(&moved, &fields.displacements[l]);
        moved_columns.push(moved);
    }
    let x = fit(&normal, options.convex).ok_or(EstimateError::Degenerate)?;
    // |Σ_v x_v col_v − target|² of a displacement term.
    let misfit = |columns: &mut dyn Iterator<Item = (usize, &[f64])>, target: &[f64]| {
        let mut r = target.iter().map(|v| -v).collect::<Vec<f64>>();
        for (v, col) in columns {
            for (ri, ci) in r.iter_mut().zip(col) {
                *ri += x[v] * ci;
            }
        }
        r.iter().map(|v| v * v).sum::<f64>()
    };
    let mut primitives = Vec::with_capacity(count);
    for (l, t) in fields.terms.iter().enumerate() {
        let own = t.fields.energy(&x[l * p..(l + 1) * p]);
        let moved = misfit(
            &mut moved_columns[l].iter().map(|(v, c)| (*v, c.as_slice())),
            &fields.displacements[l],
        );
        let unexplained_energy = own + moved;
        let residual = unexplained_energy / t.variation.max(f64::MIN_POSITIVE);
        let (start, end) = fields.frames[l];
        primitives.push(PrimitiveEstimate {
            primitive: l,
            start,
            end,
            weights: x[l * p..(l + 1) * p].to_vec(),
            residual,
            explained: (1.0 - residual).max(0.0),
            unexplained_energy,
            variation: t.variation,
        });
    }
    let total: f64 = primitives.iter().map(|e| e.variation).sum();
    let weights: Vec<f64> = (0..p)
        .map(|q| {
            primitives
                .iter()
                .map(|e| e.weights[q] * e.variation)
                .sum::<f64>()
                / total.max(f64::MIN_POSITIVE)
        })
        .collect();
    let residual =
        primitives.iter().map(|e| e.unexplained_energy).sum::<f64>() / total.max(f64::MIN_POSITIVE);
    Ok(Estimate {
        primitives,
        weights,
        residual,
        explained: (1.0 - residual).max(0.0),
    })
}

/// A performance's cuts (inclusive frames, one per primitive) and the prototype whose templates
/// found them.
pub type Candidate = (Vec<(usize, usize)>, usize);

/// The performance cut into the model's primitives automatically (section 2.2): each
/// prototype's hand cuts are a set of templates, and the performance is segmented with every
/// set by aligning whole trajectories ([`crate::segmentation::segment_with_templates`], as
/// `segment` and the editor do; a pause between two primitives belongs to neither). Returns
/// each segmentation that found all primitives, with the prototype whose templates made it;
/// δ of different template sets is not comparable, so the caller picks the one the model
/// explains best ([`estimate`]'s residual: analysis by synthesis). κ is made of `points`
/// (`A-B`: A relative to B).
pub fn segment_performance(
    prototypes: &[Motion],
    cuts: &[Vec<(usize, usize)>],
    points: &[String],
    performance: &Motion,
    params: &crate::segmentation::SegmentationParams,
) -> Result<Vec<Candidate>, String> {
    use crate::editor::auto_segment::kappa;
    use crate::segmentation::{segment_with_templates, templates_from_cuts};
    let (sequence, dims) = kappa(performance, points)?;
    let mut found_all: Vec<Candidate> = Vec::new();
    let mut last_error = String::from("no prototype to take templates from");
    for (p, (prototype, prototype_cuts)) in prototypes.iter().zip(cuts).enumerate() {
        let attempt = kappa(prototype, points).and_then(|(template, template_dims)| {
            if template_dims != dims {
                return Err(format!(
                    "{}: {template_dims} characteristic coordinates, the performance {dims}",
                    prototype.name
                ));
            }
            let templates =
                templates_from_cuts(&template, dims, prototype.fps(), prototype_cuts, params)
                    .map_err(|e| format!("templates of {}: {e}", prototype.name))?;
            let sets = [templates];
            segment_with_templates(&sets, &sequence, dims, performance.fps(), params)
                .map_err(|e| format!("segmentation with {}'s templates: {e}", prototype.name))
        });
        match attempt {
            Ok(result) => {
                let found: Vec<(usize, usize)> =
                    result.segments.iter().map(|s| (s.start, s.end)).collect();
                if found.len() == prototype_cuts.len()
                    && !found_all.iter().any(|(f, _)| *f == found)
                {
                    found_all.push((found, p));
                }
            }
            Err(e) => last_error = e,
        }
    }
    if found_all.is_empty() {
        Err(last_error)
    } else {
        Ok(found_all)
    }
}

/// A performance cut and estimated automatically.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysed {
    /// The cuts (performance frames) the estimate is for.
    pub cuts: Vec<(usize, usize)>,
    pub estimate: Estimate,
    /// The prototype whose templates proposed the cuts before they were refined; `None` for a
    /// model of one primitive, where the performance is taken whole.
    pub template: Option<usize>,
}

impl Analysed {
    /// How the performance was cut, for people: "whole", or whose templates and refined.
    pub fn how(&self, prototype_names: &[String]) -> String {
        match self.template {
            None => "whole".into(),
            Some(p) => format!(
                "cut with {}'s templates, refined by synthesis",
                prototype_names.get(p).map_or("?", String::as_str)
            ),
        }
    }
}

/// The prototype with the largest weight.
pub fn most_weighted(weights: &[f64]) -> Option<usize> {
    (0..weights.len()).max_by(|&a, &b| weights[a].total_cmp(&weights[b]))
}

/// A performance as recorded (segmented against the prototypes as recorded) and in the frame the
/// model's prototypes were brought to (explained by the model, [`crate::align::Alignment`]).
#[derive(Debug, Clone, Copy)]
pub struct Performance<'a> {
    pub as_recorded: &'a Motion,
    pub in_model_frame: &'a Motion,
}

impl<'a> Performance<'a> {
    /// A performance whose model was built from prototypes as recorded.
    pub fn as_recorded(m: &'a Motion) -> Self {
        Self {
            as_recorded: m,
            in_model_frame: m,
        }
    }
}

/// Cuts `performance` into the model's primitives and estimates its weights: every prototype's
/// templates propose a segmentation ([`segment_performance`]), the one the model explains best
/// is refined by synthesis ([`refine_cuts`]). A model of one primitive takes the performance
/// whole (`points` are then not used). `prototypes` and `cuts` are those the model was
/// built from (any rate), as recorded: they are segmented against the performance as
/// recorded, and the model explains it in its own frame.
#[allow(clippy::too_many_arguments)]
pub fn segment_and_estimate(
    model: &HierarchicalModel,
    params: &HierarchyParams,
    prototypes: &[Motion],
    cuts: &[Vec<(usize, usize)>],
    points: &[String],
    performance: Performance,
    segmentation: &crate::segmentation::SegmentationParams,
    options: &EstimateParams,
) -> Result<Analysed, String> {
    let Performance {
        as_recorded,
        in_model_frame: performance,
    } = performance;
    if model.primitives.len() == 1 {
        let whole = vec![(0, performance.frame_count().saturating_sub(1))];
        let estimate =
            estimate(model, params, performance, &whole, options).map_err(|e| e.to_string())?;
        return Ok(Analysed {
            cuts: whole,
            estimate,
            template: None,
        });
    }
    let candidates = segment_performance(prototypes, cuts, points, as_recorded, segmentation)?;
    // Every candidate's estimate, on all cores.
    let estimates = crate::parallel::map(candidates, crate::parallel::cores(), |candidate| {
        let e = estimate(model, params, performance, &candidate.0, options);
        (e, candidate)
    })
    .ok_or_else(|| MorphError::WorkerFailed.to_string())?;
    let mut best: Option<(Estimate, Candidate)> = None;
    let mut error = String::from("no segmentation could be estimated");
    for (e, candidate) in estimates {
        match e {
            Ok(e) if best.as_ref().is_none_or(|(b, _)| e.residual < b.residual) => {
                best = Some((e, candidate))
            }
            Ok(_) => {}
            Err(e) => error = e.to_string(),
        }
    }
    let (_, (found, template)) = best.ok_or(error)?;
    let (cuts, estimate) =
        refine_cuts(model, params, performance, &found, options).map_err(|e| e.to_string())?;
    Ok(Analysed {
        cuts,
        estimate,
        template: Some(template),
    })
}

/// What the prototypes are labelled with.
#[derive(Debug, Clone, PartialEq)]
pub enum Labels {
    /// Skill levels, belt degrees: the performance's value is the weighted label.
    Numeric(Vec<f64>),
    /// Styles: the label with the most weight (prototypes may share one), with its margin.
    Categorical(Vec<String>),
}

/// A performance's label.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LabelValue {
    Number(f64),
    Category(String),
}

/// The label of `weights`, and for categorical labels the margin of the most-weighted label's
/// summed weight over the next one's.
pub fn label(labels: &Labels, weights: &[f64]) -> (LabelValue, Option<f64>) {
    match labels {
        Labels::Numeric(values) => (
            LabelValue::Number(values.iter().zip(weights).map(|(v, w)| v * w).sum()),
            None,
        ),
        Labels::Categorical(names) => {
            let mut totals: Vec<(&str, f64)> = Vec::new();
            for (name, w) in names.iter().zip(weights) {
                match totals.iter_mut().find(|(n, _)| *n == name.as_str()) {
                    Some((_, t)) => *t += w,
                    None => totals.push((name.as_str(), *w)),
                }
            }
            totals.sort_by(|a, b| b.1.total_cmp(&a.1));
            let best = totals.first().map_or(("", 0.0), |t| *t);
            let second = totals.get(1).map_or(0.0, |t| t.1);
            (
                LabelValue::Category(best.0.to_string()),
                Some(best.1 - second),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normal_from(rows: &[Vec<f64>], b: &[f64]) -> Normal {
        let everything = 0..rows.len();
        let mut n = Normal::zero(rows.len(), vec![everything]);
        let columns: Vec<(usize, Vec<f64>)> = rows.iter().cloned().enumerate().collect();
        n.add_term(&columns, b);
        n
    }

    #[test]
    fn exact_combinations_are_recovered_and_convex_fits_stay_on_the_simplex() {
        let rows = vec![
            vec![1.0, 0.0, 0.0, 0.5],
            vec![0.0, 1.0, 0.0, -0.5],
            vec![0.0, 0.0, 1.0, 0.2],
        ];
        for w in [[0.2, 0.3, 0.5], [-0.1, 0.6, 0.5], [1.0, 0.0, 0.0]] {
            let b: Vec<f64> = (0..4)
                .map(|c| (0..3).map(|p| w[p] * rows[p][c]).sum())
                .collect();
            let n = normal_from(&rows, &b);
            let fitted = fit(&n, false).unwrap();
            for (a, e) in fitted.iter().zip(w) {
                assert!((a - e).abs() < 1e-6, "{fitted:?} vs {w:?}");
            }
            assert!(n.energy(&fitted) < 1e-9);
            let convex = fit(&n, true).unwrap();
            assert!(convex.iter().all(|v| *v >= 0.0), "{convex:?}");
            assert!((convex.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            if w.iter().all(|v| *v >= 0.0) {
                for (a, e) in convex.iter().zip(w) {
                    assert!((a - e).abs() < 1e-6, "{convex:?} vs {w:?}");
                }
            } else {
                // The convex optimum is no worse than any vertex of the simplex.
                for vertex in 0..3 {
                    let mut v = vec![0.0; 3];
                    v[vertex] = 1.0;
                    assert!(n.energy(&convex) <= n.energy(&v) + 1e-12);
                }
            }
        }
    }

    #[test]
    fn labels_are_weighted_or_most_weighted_with_a_margin() {
        let (v, m) = label(&Labels::Numeric(vec![1.0, 2.0, 3.0]), &[0.0, 0.5, 0.5]);
        assert_eq!(v, LabelValue::Number(2.5));
        assert_eq!(m, None);
        let names = vec!["sad".to_string(), "happy".into(), "sad".into()];
        let (v, m) = label(&Labels::Categorical(names), &[0.3, 0.4, 0.3]);
        assert_eq!(v, LabelValue::Category("sad".into()));
        assert!((m.unwrap() - 0.2).abs() < 1e-12);
    }
}
