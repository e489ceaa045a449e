//! Analysis of cyclic performances cycle by cycle. A walk's style is in every one of its steps,
//! and two takes of one style start in other phases and take other numbers of steps, so a
//! performance is cut into its cycles as the prototypes are ([`crate::cycles`]) and every cycle
//! is fitted to the model's cycle slot of the same phase.
//!
//! The fit is the one of [`super::estimate`] (eqs. 5-7: the performance's fields against the
//! combined fields of the prototypes, its duration against their combined durations, eq. 9),
//! with two differences that matter for recognising a style from a few steps:
//!
//! - **Posture is kept.** Eq. 8 subtracts each segment's start-to-end line before
//!   correspondence, and the fields then hold the movement about it; eq. 9 combines the start
//!   and end points themselves. A cycle starts and ends in one posture, so here the segments are
//!   compared with their line put back: a sad walk's lowered head and hands are in the fit.
//! - **Every coordinate counts in its own spread.** Eq. 6 divides the spatial shift by the
//!   prototypes' variance σ² over all coordinates, so the feet's swing outweighs the head's
//!   height; here each coordinate is divided by its own spread over the prototypes' cycles
//!   (σ_c in place of σ), so that a few centimetres of head height count as much as they tell.
//!
//! Every curve (the prototypes' cycles, the performance's, a clip and the stretches it is matched
//! with) is compared on the spot: moved along the floor so that its body's mean place is the
//! origin ([`Floor`]), since a second take's third cycle is not walked where the prototype's
//! third was.
//!
//! Where the bodies were aligned frame by frame, two curves the points do not hold are compared
//! beside them: how far the root goes along the floor (`estimate::travel`) and the shares of the
//! cycle with no foot on the floor and with both feet on it (`estimate::support`, what tells a
//! run and a figure standing from a walk).
//!
//! The performance's weights are the cycles' weights summed (their mean); its residual is the
//! energy the weights leave unexplained per sample over the prototypes' own cycles' variation
//! per sample (one scale for every performance and for clips of any length, so slow, small
//! walks are not judged worse and a long clip is not judged by its own stretches' travel). Each
//! cycle's energy of eq. 6 (in the same coordinates) to every one of a prototype's cycles says
//! which prototype it is nearest in the model's own terms; the prototype nearest over all cycles
//! is the other label offered ([`CycleAnalysis::nearest`]).
//!
//! A performance that holds no two whole cycles (a clip of a second) is matched against every
//! stretch of as many frames of each prototype's walk, from every eighth of a cycle on (a clip
//! starts in any phase); each prototype's nearest stretch gives its energy, and the weights are
//! fitted on those stretches as on a cycle slot.

use serde::Serialize;

use super::support::{Shares, SupportModel};
use super::travel::{self, Travel, TravelModel};
use super::{fit, EstimateError, EstimateParams, Normal};
use crate::align::{ground, height, with_ground, Placement};
use crate::correspondence::{
    correspond_with_lambda, resample_curve, sample_at, CorrespondenceParams,
};
use crate::cycles::{gait_cycles, CyclePlan};
use crate::hierarchy::{normalise_segment, positions_in_order, HierarchicalModel, HierarchyParams};
use crate::motion::{Motion, UpAxis};

/// One cycle of a performance, fitted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleFit {
    /// The cycle's first and last frame (the performance's own frames).
    pub start: usize,
    pub end: usize,
    /// The model's primitive it was fitted to (a cycle slot, by phase; none for a clip fitted
    /// to the prototypes' nearest stretches).
    pub primitive: Option<usize>,
    /// One weight per prototype, summing to 1.
    pub weights: Vec<f64>,
    /// Unexplained energy over the prototypes' own cycles' variation.
    pub residual: f64,
    /// Per prototype, the least eq. 6 energy of the cycle's correspondence to any of that
    /// prototype's cycles, per sample (each coordinate in its own spread).
    pub energies: Vec<f64>,
}

/// A performance analysed cycle by cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleAnalysis {
    pub cycles: Vec<CycleFit>,
    /// The cycles' weights summed, over the number of cycles (sums to 1).
    pub weights: Vec<f64>,
    /// The cycles' residuals, each counting with its frames.
    pub residual: f64,
    /// Per prototype, the cycles' mean energy.
    pub energies: Vec<f64>,
    /// Why the performance was taken as one clip (no two whole cycles).
    pub whole: Option<String>,
    /// The roots' travel was compared beside the points ([`super::Travel`]).
    pub travel: bool,
    /// The feet's support was compared too: the shares of each cycle with no foot on the floor
    /// and with both feet on it (with the travel, where the prototypes' feet can be placed in
    /// the world).
    pub support: bool,
}

impl CycleAnalysis {
    /// The prototype with the least energy over the cycles: nearest in the model's terms.
    pub fn nearest(&self) -> Option<usize> {
        (0..self.energies.len()).min_by(|&a, &b| self.energies[a].total_cmp(&self.energies[b]))
    }
}

/// A curve `own` (`frames × dims`, its start-to-end line subtracted as eq. 8 does) with the line
/// from `start` to `end` put back, read at normalised time `s` into `out`.
fn with_line(own: &[f32], start: &[f64], end: &[f64], s: f64, out: &mut [f64]) {
    let dims = out.len();
    let n = own.len() / dims;
    let x = s.clamp(0.0, 1.0) * (n - 1) as f64;
    let i = (x as usize).min(n.saturating_sub(2));
    let j = (i + 1).min(n - 1);
    let a = x - i as f64;
    for c in 0..dims {
        let v = f64::from(own[i * dims + c]) * (1.0 - a) + f64::from(own[j * dims + c]) * a;
        out[c] = v + start[c] + s * (end[c] - start[c]);
    }
}

/// Prototype `q`'s curve in primitive `l` of `model`, posture included, at normalised times.
fn prototype_curve(model: &HierarchicalModel, l: usize, q: usize, times: &[f64]) -> Vec<f64> {
    let prim = &model.primitives[l];
    let dims = model.dims;
    let (start, end) = (
        &prim.starts[q * dims..(q + 1) * dims],
        &prim.ends[q * dims..(q + 1) * dims],
    );
    let mut out = vec![0.0; times.len() * dims];
    for (row, &s) in out.chunks_exact_mut(dims).zip(times) {
        with_line(&prim.aligned.frames[q], start, end, s, row);
    }
    out
}

/// The least travel, over the figure's height, of a walk that tells which points go with the
/// body (as the editor's walk in place takes a root travelling less than a third of its height
/// to stay in place).
const TRAVEL_OF_HEIGHT: f64 = 1.0 / 3.0;

/// Where on the floor a curve is compared from: the points that go with the body, and which way
/// is up. A style is in how the body moves about itself, not in where on the floor a cycle was
/// walked (a second take's third cycle is not where the prototype's third was), so every curve
/// is compared moved along the floor to the origin.
#[derive(Debug, Clone)]
struct Floor {
    up: UpAxis,
    /// Per point: it goes with the body. A point that stays behind while the body walks away (a
    /// BVH root left at the world origin) has its place on the floor left out of the comparison.
    body: Vec<bool>,
}

impl Floor {
    /// Of the prototypes' `walks` (`frames × dims` each, as recorded along the floor): a point
    /// goes with the body when, in every walk, it travels from the first frame to the last at
    /// least half as far as the point that travels furthest. A walk in which no point travels
    /// [`TRAVEL_OF_HEIGHT`] of the figure's height (on the spot) decides nothing.
    fn of(walks: &[Vec<f64>], dims: usize, up: UpAxis) -> Option<Self> {
        if dims == 0 || dims % 3 != 0 {
            return None;
        }
        let points = dims / 3;
        let point = |row: &[f64], i: usize| [row[3 * i], row[3 * i + 1], row[3 * i + 2]];
        let mut body = vec![true; points];
        for walk in walks {
            let frames = walk.len() / dims;
            if frames < 2 {
                continue;
            }
            let (first, last) = (&walk[..dims], &walk[(frames - 1) * dims..]);
            let travel: Vec<f64> = (0..points)
                .map(|i| {
                    let (a, b) = (ground(up, point(first, i)), ground(up, point(last, i)));
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .collect();
            let furthest = travel.iter().copied().fold(0.0, f64::max);
            if furthest < TRAVEL_OF_HEIGHT * height_span_m([walk.as_slice()], up) {
                continue;
            }
            for (b, t) in body.iter_mut().zip(&travel) {
                *b &= *t >= 0.5 * furthest;
            }
        }
        if !body.iter().any(|b| *b) {
            body.iter_mut().for_each(|b| *b = true);
        }
        Some(Self { up, body })
    }

    /// The shift along the floor that takes the body's points' mean place over `curve`'s
    /// samples to the origin.
    fn shift(&self, curve: &[f64]) -> [f64; 2] {
        let dims = 3 * self.body.len();
        let mut sum = [0.0; 2];
        let mut count = 0.0;
        for row in curve.chunks_exact(dims) {
            for (p, _) in row.chunks_exact(3).zip(&self.body).filter(|(_, b)| **b) {
                let g = ground(self.up, [p[0], p[1], p[2]]);
                sum[0] += g[0];
                sum[1] += g[1];
                count += 1.0;
            }
        }
        if count == 0.0 {
            return [0.0; 2];
        }
        [sum[0] / count, sum[1] / count]
    }

    /// `curve` with its body's points moved back by `shift` along the floor (points left behind
    /// stay where they are).
    fn moved(&self, mut curve: Vec<f64>, shift: [f64; 2]) -> Vec<f64> {
        let dims = 3 * self.body.len();
        for row in curve.chunks_exact_mut(dims) {
            for (p, _) in row.chunks_exact_mut(3).zip(&self.body).filter(|(_, b)| **b) {
                let x = [p[0], p[1], p[2]];
                let g = ground(self.up, x);
                p.copy_from_slice(&with_ground(self.up, x, [g[0] - shift[0], g[1] - shift[1]]));
            }
        }
        curve
    }

    /// `curve` moved so that its body is on the spot (its own shift).
    fn on_the_spot(&self, curve: Vec<f64>) -> Vec<f64> {
        let shift = self.shift(&curve);
        self.moved(curve, shift)
    }
}

/// From the lowest to the highest of the points of `curves` (3-D points, `x, y, z` each), m.
fn height_span_m<'a>(curves: impl IntoIterator<Item = &'a [f64]>, up: UpAxis) -> f64 {
    let (lowest, highest) = curves
        .into_iter()
        .flat_map(|c| c.chunks_exact(3))
        .map(|p| height(up, [p[0], p[1], p[2]]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
            (lo.min(h), hi.max(h))
        });
    (highest - lowest).max(0.0)
}

/// Of walks in the root's frame frame by frame (3-D points), how many points go with the root:
/// along the floor they stay within the figure's height of it in every frame (a BVH root left
/// at the world origin goes metres away as the body walks off).
fn points_with_the_root(walks: &[Vec<f64>], dims: usize, up: UpAxis) -> usize {
    if dims == 0 || dims % 3 != 0 {
        return 1;
    }
    let points = dims / 3;
    let figure_m = height_span_m(walks.iter().map(Vec::as_slice), up);
    let mut with = vec![true; points];
    for row in walks.iter().flat_map(|w| w.chunks_exact(dims)) {
        for (w, p) in with.iter_mut().zip(row.chunks_exact(3)) {
            let g = ground(up, [p[0], p[1], p[2]]);
            *w &= g[0].hypot(g[1]) <= figure_m;
        }
    }
    with.iter().filter(|w| **w).count().max(1)
}

/// [`Floor::on_the_spot`], or `curve` as it is where it holds no points of three coordinates.
fn on_the_spot(floor: Option<&Floor>, curve: Vec<f64>) -> Vec<f64> {
    match floor {
        Some(f) => f.on_the_spot(curve),
        None => curve,
    }
}

/// The shift that puts prototype `q`'s curve in primitive `l`, over its own frames, on the spot
/// (none without a floor). One shift serves the curve at any times, so that a warped curve and
/// the cycle it warps are in one place.
fn prototype_shift(
    model: &HierarchicalModel,
    l: usize,
    q: usize,
    floor: Option<&Floor>,
) -> [f64; 2] {
    let Some(floor) = floor else {
        return [0.0; 2];
    };
    let own_frames = (model.primitives[l].aligned.frames[q].len() / model.dims.max(1)).max(2);
    floor.shift(&prototype_curve(model, l, q, &even(own_frames)))
}

/// Prototype `q`'s curve in primitive `l` at normalised times, moved by `shift`
/// ([`prototype_shift`]).
fn prototype_on_the_spot(
    model: &HierarchicalModel,
    l: usize,
    q: usize,
    times: &[f64],
    floor: Option<&Floor>,
    shift: [f64; 2],
) -> Vec<f64> {
    let curve = prototype_curve(model, l, q, times);
    match floor {
        Some(floor) => floor.moved(curve, shift),
        None => curve,
    }
}

/// `k` even normalised times.
fn even(k: usize) -> Vec<f64> {
    (0..k).map(|j| j as f64 / (k - 1).max(1) as f64).collect()
}

/// `curve` with every coordinate divided by its spread.
fn standardised(mut curve: Vec<f64>, spread: &[f64]) -> Vec<f64> {
    for row in curve.chunks_exact_mut(spread.len()) {
        row.iter_mut().zip(spread).for_each(|(v, s)| *v /= s);
    }
    curve
}

/// Each coordinate's spread about its mean over `curves` (at least a thousandth of the largest
/// spread, so that a coordinate that hardly moves anywhere is not blown up).
fn spread_of(curves: &[Vec<f64>], dims: usize) -> Vec<f64> {
    let count = curves.iter().map(|c| c.len() / dims).sum::<usize>().max(1) as f64;
    let mut mean = vec![0.0; dims];
    for row in curves.iter().flat_map(|c| c.chunks_exact(dims)) {
        mean.iter_mut().zip(row).for_each(|(m, v)| *m += v / count);
    }
    let mut spread = vec![0.0; dims];
    for row in curves.iter().flat_map(|c| c.chunks_exact(dims)) {
        for ((s, v), m) in spread.iter_mut().zip(row).zip(&mean) {
            *s += (v - m).powi(2) / count;
        }
    }
    let largest = spread.iter().copied().fold(0.0, f64::max).sqrt();
    spread
        .iter()
        .map(|v| v.sqrt().max(1e-3 * largest).max(1e-12))
        .collect()
}

/// The variation of `curve` (`samples × dims`) about its mean.
fn variation(curve: &[f64], dims: usize) -> f64 {
    let k = (curve.len() / dims).max(1) as f64;
    let mut mean = vec![0.0; dims];
    for row in curve.chunks_exact(dims) {
        mean.iter_mut().zip(row).for_each(|(m, v)| *m += v / k);
    }
    curve
        .chunks_exact(dims)
        .flat_map(|row| row.iter().zip(&mean).map(|(v, m)| (v - m).powi(2)))
        .sum()
}

/// What a cycle (or a clip) is fitted to: the prototypes' curves on a reference's time axis.
struct Fitting {
    dims: usize,
    /// The reference the performance is put in correspondence with (eq. 8-normalised, the
    /// model's units), `samples × dims`.
    reference: Vec<f64>,
    effective_lambda: f64,
    /// Per prototype, its curve at the reference's times, posture kept, standardised.
    warped: Vec<Vec<f64>>,
    /// Per prototype, its time map from the reference's normalised time.
    time_maps: Vec<Vec<f64>>,
    durations_s: Vec<f64>,
    /// Per prototype, its root's travel at the reference's times (one value a sample, scaled
    /// as [`TravelModel::scaled`]); none without a track.
    travel: Option<Vec<Vec<f64>>>,
    /// Per prototype, its support's shares (scaled as [`SupportModel::scaled`]); none
    /// without feet.
    support: Option<Vec<Shares>>,
}

impl Fitting {
    /// Primitive `l` of `model`.
    fn slot(model: &HierarchicalModel, l: usize, cycles: &Cycles) -> Self {
        let prim = &model.primitives[l];
        let a = &prim.aligned;
        let (k, p) = (a.samples, a.prototype_count());
        let time_maps: Vec<Vec<f64>> = (0..p)
            .map(|q| a.time_maps[q * k..(q + 1) * k].to_vec())
            .collect();
        let warped: Vec<Vec<f64>> = time_maps
            .iter()
            .enumerate()
            .map(|(q, map)| {
                let shift = cycles.shifts[l - 1][q];
                let curve = prototype_on_the_spot(model, l, q, map, cycles.floor.as_ref(), shift);
                standardised(curve, &cycles.spread)
            })
            .collect();
        let travel = cycles.travel.as_ref().map(|t| {
            time_maps
                .iter()
                .zip(&t.cycles[l - 1])
                .map(|(map, own)| t.scaled_values(read_at(own, 1, map)))
                .collect()
        });
        let support = cycles.support.as_ref().map(|s| {
            s.cycles[l - 1]
                .iter()
                .map(|&shares| s.scaled_shares(shares))
                .collect()
        });
        Self {
            dims: model.dims,
            reference: a.reference.clone(),
            effective_lambda: prim.effective_lambda,
            warped,
            time_maps,
            durations_s: prim.durations_s.clone(),
            travel,
            support,
        }
    }

    /// Stretches of the prototypes (one each, `frames × dims` with posture, the model's units)
    /// lasting `duration_s`, already in phase: their mean is the reference, their time maps the
    /// identity. `travel`: their roots' (one value a frame, scaled), when known; `support`:
    /// their support's shares (scaled), when known.
    fn stretches(
        stretches: &[Vec<f64>],
        travel: Option<&[Vec<f64>]>,
        support: Option<Vec<Shares>>,
        dims: usize,
        duration_s: f64,
        spread: &[f64],
        params: &CorrespondenceParams,
    ) -> Self {
        let k = stretches
            .iter()
            .map(|s| s.len() / dims)
            .max()
            .unwrap_or(2)
            .clamp(8, 64);
        let normalised: Vec<Vec<f64>> = stretches
            .iter()
            .map(|s| normalise_segment(s, dims, k))
            .collect();
        let p = stretches.len().max(1) as f64;
        let mut reference = vec![0.0; k * dims];
        for c in &normalised {
            reference.iter_mut().zip(c).for_each(|(r, v)| *r += v / p);
        }
        let refs: Vec<&[f64]> = normalised.iter().map(Vec::as_slice).collect();
        let variance = crate::correspondence::spatial_variance(&refs, dims);
        let warped = stretches
            .iter()
            .map(|s| standardised(resample_curve(s, dims, k), spread))
            .collect();
        Self {
            dims,
            reference,
            effective_lambda: crate::correspondence::effective_lambda(params, variance),
            warped,
            time_maps: vec![even(k); stretches.len()],
            durations_s: vec![duration_s; stretches.len()],
            travel: travel.map(|t| t.iter().map(|c| resample_curve(c, 1, k)).collect()),
            support,
        }
    }

    /// Fits `segment` (`frames × dims` of the performance: the model's points, rate and frame)
    /// lasting `duration_s`, its root travelling `segment_travel` (one value a frame, scaled as the
    /// prototypes'; compared where both are known), its feet's support in the shares
    /// `segment_support` (scaled; likewise): its weights and residual, the energy left
    /// per sample over `variation_per_sample` (the prototypes' cycles',
    /// [`Cycles::variation_per_sample`]).
    #[allow(clippy::too_many_arguments)]
    fn fit(
        &self,
        segment: &[f64],
        segment_travel: Option<&[f64]>,
        segment_support: Option<Shares>,
        duration_s: f64,
        spread: &[f64],
        variation_per_sample: f64,
        correspondence: &CorrespondenceParams,
        options: &EstimateParams,
    ) -> Result<(Vec<f64>, f64), EstimateError> {
        let dims = self.dims;
        let k = self.reference.len() / dims;
        let p = self.warped.len();
        let frames = segment.len() / dims;
        let last = (k - 1).max(1) as f64;
        // The performance's correspondence to the reference (eq. 6, as the model's).
        let curve = normalise_segment(segment, dims, k);
        let own = correspond_with_lambda(
            &self.reference,
            &curve,
            dims,
            correspondence,
            self.effective_lambda,
        )?;
        let (start, end) = (&segment[..dims], &segment[(frames - 1) * dims..]);
        let trend_free: Vec<f32> = segment
            .chunks_exact(dims)
            .enumerate()
            .flat_map(|(f, row)| {
                let t = f as f64 / (frames - 1).max(1) as f64;
                row.iter()
                    .enumerate()
                    .map(move |(c, v)| (v - start[c] - t * (end[c] - start[c])) as f32)
            })
            .collect();
        let mut warped = vec![0.0; k * dims];
        for (row, &s) in warped.chunks_exact_mut(dims).zip(&own.time_map) {
            with_line(&trend_free, start, end, s, row);
        }
        let warped = standardised(warped, spread);
        // Features: the warped posture and movement, the time shifts, the duration.
        let time = options.time_weight.sqrt();
        let mean_duration =
            (self.durations_s.iter().sum::<f64>() / p.max(1) as f64).max(f64::MIN_POSITIVE);
        let scale = (k as f64 / 3.0).sqrt() * time;
        let travels = match (&self.travel, segment_travel) {
            (Some(prototypes), Some(t)) => Some((prototypes, read_at(t, 1, &own.time_map))),
            _ => None,
        };
        // Each share of the support is one more coordinate of every sample (constant over the
        // cycle).
        let supports = match (&self.support, segment_support) {
            (Some(prototypes), Some(own)) => Some((prototypes, own)),
            _ => None,
        };
        let per_sample = (k as f64).sqrt();
        let features = |w: &[f64],
                        travel: Option<&[f64]>,
                        support: Option<Shares>,
                        map: &[f64],
                        d: f64|
         -> Vec<f64> {
            let mut f = w.to_vec();
            f.extend_from_slice(travel.unwrap_or_default());
            f.extend(support.iter().flatten().map(|s| s * per_sample));
            f.extend(
                map.iter()
                    .enumerate()
                    .map(|(j, s)| (s - j as f64 / last) * time),
            );
            f.push(d / mean_duration * scale);
            f
        };
        let columns: Vec<(usize, Vec<f64>)> = (0..p)
            .map(|q| {
                let travel = travels.as_ref().map(|(t, _)| t[q].as_slice());
                let support = supports.map(|(s, _)| s[q]);
                let column = features(
                    &self.warped[q],
                    travel,
                    support,
                    &self.time_maps[q],
                    self.durations_s[q],
                );
                (q, column)
            })
            .collect();
        let travel = travels.as_ref().map(|(_, t)| t.as_slice());
        let target = features(
            &warped,
            travel,
            supports.map(|(_, own)| own),
            &own.time_map,
            duration_s,
        );
        let mut normal = Normal::zero(p, std::iter::once(0..p).collect());
        normal.add_term(&columns, &target);
        let weights = fit(&normal, options.convex).ok_or(EstimateError::Degenerate)?;
        let residual =
            normal.energy(&weights) / (k as f64 * variation_per_sample).max(f64::MIN_POSITIVE);
        Ok((weights, residual))
    }
}

/// The model's cycles as the analysis compares them: per slot and prototype, the cycle
/// (posture kept, standardised) on even time, and each prototype's walk (its distinct cycles one
/// after another at their own frames, the model's units).
struct Cycles {
    spread: Vec<f64>,
    /// `[slot][prototype]`.
    own: Vec<Vec<Vec<f64>>>,
    /// Per prototype, frames × dims.
    walks: Vec<Vec<f64>>,
    /// How curves are put on the spot (none for curves of other points than 3-D ones).
    floor: Option<Floor>,
    /// `[slot - 1][prototype]`: the shift that puts the prototype's cycle on the spot.
    shifts: Vec<Vec<[f64; 2]>>,
    /// The prototypes' cycles' mean variation about their means per sample (standardised, the
    /// travel's with it): the residual's one scale, for cycles and for clips of any length
    /// alike.
    variation_per_sample: f64,
    /// The prototypes' roots' travel, with bodies aligned frame by frame.
    travel: Option<TravelModel>,
    /// The prototypes' feet's support, where their feet can be placed in the world (with the
    /// travel).
    support: Option<SupportModel>,
}

/// `curve` (`frames × dims` on [0, 1]) at normalised `times`.
fn read_at(curve: &[f64], dims: usize, times: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; times.len() * dims];
    if curve.len() < 2 * dims {
        if let Some(first) = curve.get(..dims) {
            out.chunks_exact_mut(dims)
                .for_each(|row| row.copy_from_slice(first));
        }
        return out;
    }
    for (row, &s) in out.chunks_exact_mut(dims).zip(times) {
        sample_at(curve, dims, s, row);
    }
    out
}

/// A clip's nearest stretches of the prototypes' walks ([`Cycles::nearest_stretches`]).
struct NearestStretches {
    /// Per prototype, the least energy of eq. 6 to a stretch of its walk.
    energies: Vec<f64>,
    /// Per prototype, that stretch (`frames × dims`, on the spot).
    stretches: Vec<Vec<f64>>,
    /// Per prototype, the stretch's first frame in its walk and its frames.
    ranges: Vec<(usize, usize)>,
}

impl Cycles {
    fn of(
        model: &HierarchicalModel,
        slots: usize,
        up: UpAxis,
        tracks: Option<&[Vec<Placement>]>,
    ) -> Self {
        let dims = model.dims;
        let p = model.prototype_count;
        // Per prototype, the slots of its distinct cycles (a cycle repeated over slots once).
        let walk_slots: Vec<Vec<usize>> = (0..p)
            .map(|q| {
                let mut kept: Vec<usize> = Vec::new();
                for l in 1..=slots {
                    let cut = model.primitives[l].cuts[q];
                    if kept.last().map(|&k| model.primitives[k].cuts[q]) != Some(cut) {
                        kept.push(l);
                    }
                }
                kept
            })
            .collect();
        let walks: Vec<Vec<f64>> = walk_slots
            .iter()
            .enumerate()
            .map(|(q, kept)| {
                let mut walk: Vec<f64> = Vec::new();
                for &l in kept {
                    let n = model.primitives[l].aligned.frames[q].len() / dims;
                    let c = prototype_curve(model, l, q, &even(n));
                    let skip = usize::from(!walk.is_empty());
                    walk.extend_from_slice(&c[skip * dims..]);
                }
                walk
            })
            .collect();
        let floor = Floor::of(&walks, dims, up);
        let shifts: Vec<Vec<[f64; 2]>> = (1..=slots)
            .map(|l| {
                (0..p)
                    .map(|q| prototype_shift(model, l, q, floor.as_ref()))
                    .collect()
            })
            .collect();
        let raw: Vec<Vec<Vec<f64>>> = (1..=slots)
            .map(|l| {
                let k = model.primitives[l].aligned.samples;
                (0..p)
                    .map(|q| {
                        let shift = shifts[l - 1][q];
                        prototype_on_the_spot(model, l, q, &even(k), floor.as_ref(), shift)
                    })
                    .collect()
            })
            .collect();
        let spread = spread_of(&raw.iter().flatten().cloned().collect::<Vec<_>>(), dims);
        let own: Vec<Vec<Vec<f64>>> = raw
            .into_iter()
            .map(|slot| slot.into_iter().map(|c| standardised(c, &spread)).collect())
            .collect();
        // The tracks' walks must be the points' walks frame for frame.
        let travel = tracks
            .and_then(|t| {
                let body_points = points_with_the_root(&walks, dims, up);
                TravelModel::of(model, slots, &walk_slots, t, body_points)
            })
            .filter(|t| {
                t.walks
                    .iter()
                    .zip(&walks)
                    .all(|(track, walk)| track.len() * dims == walk.len())
            });
        let per_sample =
            |c: &Vec<f64>, dims: usize| variation(c, dims) / (c.len() / dims).max(1) as f64;
        let curves: Vec<&Vec<f64>> = own.iter().flatten().collect();
        let mut variation_per_sample =
            curves.iter().map(|c| per_sample(c, dims)).sum::<f64>() / curves.len().max(1) as f64;
        if let Some(t) = &travel {
            let scaled: Vec<Vec<f64>> = t
                .cycles
                .iter()
                .flatten()
                .map(|c| t.scaled_values(c.clone()))
                .collect();
            variation_per_sample +=
                scaled.iter().map(|c| per_sample(c, 1)).sum::<f64>() / scaled.len().max(1) as f64;
        }
        // The feet are placed in the world by the tracks the travel holds: without it the
        // bodies' frames may follow the root frame by frame, and their feet's speeds are not
        // theirs.
        let support = travel
            .as_ref()
            .and_then(|t| SupportModel::of(model, slots, &walk_slots, &walks, &t.walks, up));
        Self {
            spread,
            own,
            walks,
            floor,
            shifts,
            variation_per_sample,
            travel,
            support,
        }
    }

    /// Per prototype, the least energy of eq. 6 (per sample, standardised) of `cycle`
    /// (standardised, even time) to any of its cycles.
    fn energies(
        &self,
        cycle: &[f64],
        dims: usize,
        params: &CorrespondenceParams,
    ) -> Result<Vec<f64>, EstimateError> {
        let lambda = params.lambda * dims as f64;
        let k = (cycle.len() / dims).max(1) as f64;
        let mut least = vec![f64::INFINITY; self.walks.len()];
        for slot in &self.own {
            for (q, proto) in slot.iter().enumerate() {
                let c = correspond_with_lambda(proto, cycle, dims, params, lambda)?;
                least[q] = least[q].min(c.cost / k);
            }
        }
        Ok(least)
    }

    /// For a clip (`frames × dims`, the model's units), per prototype the least energy (as
    /// [`Self::energies`]) to a stretch of its walk as long as the clip (all of it when the clip
    /// is longer), that stretch, and its first frame and length in the walk.
    fn nearest_stretches(
        &self,
        clip: &[f64],
        dims: usize,
        cycle_frames: usize,
        params: &CorrespondenceParams,
    ) -> Result<NearestStretches, EstimateError> {
        let frames = clip.len() / dims;
        let k = frames.clamp(8, 64);
        let target = standardised(
            on_the_spot(self.floor.as_ref(), resample_curve(clip, dims, k)),
            &self.spread,
        );
        let lambda = params.lambda * dims as f64;
        let step = (cycle_frames / 8).max(1);
        let mut energies = Vec::with_capacity(self.walks.len());
        let mut stretches = Vec::with_capacity(self.walks.len());
        let mut ranges = Vec::with_capacity(self.walks.len());
        for walk in &self.walks {
            let total = walk.len() / dims;
            // A clip longer than the walk is compared with all of it.
            let length = frames.min(total);
            let mut best = (f64::INFINITY, 0);
            let mut offset = 0;
            while offset + length <= total {
                let window = &walk[offset * dims..(offset + length) * dims];
                let window = standardised(
                    on_the_spot(self.floor.as_ref(), resample_curve(window, dims, k)),
                    &self.spread,
                );
                let c = correspond_with_lambda(&window, &target, dims, params, lambda)?;
                if c.cost / (k as f64) < best.0 {
                    best = (c.cost / k as f64, offset);
                }
                offset += step;
            }
            stretches.push(on_the_spot(
                self.floor.as_ref(),
                walk[best.1 * dims..(best.1 + length) * dims].to_vec(),
            ));
            energies.push(best.0);
            ranges.push((best.1, length));
        }
        Ok(NearestStretches {
            energies,
            stretches,
            ranges,
        })
    }
}

/// Analyses `performance` cycle by cycle against `model`, built from the prototypes `plan`
/// cut into cycles (lead-in, M slots, lead-out) with `params`. `as_recorded` finds the
/// performance's cycles; `in_model_frame` (the same frames, in the frame the model's
/// prototypes were brought to) is fitted, with the roots' `travel` where the bodies were aligned
/// frame by frame (and the travel is then not in their points).
pub fn analyse_cycles(
    model: &HierarchicalModel,
    params: &HierarchyParams,
    plan: &CyclePlan,
    as_recorded: &Motion,
    in_model_frame: &Motion,
    travel: Option<Travel<'_>>,
    options: &EstimateParams,
) -> Result<CycleAnalysis, EstimateError> {
    for value in [options.time_weight, options.displacement_weight] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(EstimateError::BadFitWeight { value });
        }
    }
    let slots = plan.slots;
    if model.primitives.len() != plan.primitive_count() || slots == 0 {
        return Err(EstimateError::PrimitiveCount {
            expected: plan.primitive_count(),
            found: model.primitives.len(),
        });
    }
    // At the model's rate, so that cycles, cuts and energies share frames.
    let ratio = model.fps / in_model_frame.fps();
    let at_rate = |m: &Motion| -> Result<Motion, EstimateError> {
        if (ratio - 1.0).abs() <= 1e-9 {
            Ok(m.clone())
        } else {
            Ok(m.resample_to_rate(model.fps)?)
        }
    };
    let (recorded, local) = (at_rate(as_recorded)?, at_rate(in_model_frame)?);
    let positions = positions_in_order(&local, &model.point_names, 0).map_err(|e| match e {
        crate::hierarchy::MorphError::MissingPoint { point, .. } => {
            EstimateError::MissingPoint { point }
        }
        crate::hierarchy::MorphError::NoSamples { point, .. } => EstimateError::NoSamples { point },
        other => EstimateError::Morph(other),
    })?;
    let dims = model.dims;
    let n = local.frame_count();
    let back = |f: usize| ((f as f64 / ratio).round() as usize).min(as_recorded.frame_count() - 1);
    let up = in_model_frame.up_axis;
    // The roots' travel is compared where the performance's track covers its frames and the
    // prototypes' their cycles (and then the residual's scale takes it in).
    let travel = travel.filter(|t| t.performance.len() == as_recorded.frame_count());
    let cycles = Cycles::of(model, slots, up, travel.map(|t| t.prototypes));
    let own_track = match (&cycles.travel, travel) {
        (Some(_), Some(t)) => Some(travel::at_rate(t.performance, ratio, n)),
        _ => None,
    };
    let own_travel = |s: usize, e: usize| -> Option<Vec<f64>> {
        let t = cycles.travel.as_ref()?;
        Some(t.scaled(own_track.as_ref()?.get(s..=e)?))
    };
    // The performance's feet as recorded (the world's frame), at the model's rate.
    let own_down: Option<Vec<Option<usize>>> = cycles.support.as_ref().and_then(|s| {
        let world = positions_in_order(&recorded, &model.point_names, 0).ok()?;
        Some(crate::contacts::feet_down(
            &world, dims, model.fps, up, &s.feet,
        ))
    });
    let own_support = |s: usize, e: usize| -> Option<Shares> {
        let model = cycles.support.as_ref()?;
        Some(model.scaled(own_down.as_ref()?.get(s..=e)?))
    };
    let p = model.prototype_count;
    let mut fits = Vec::new();
    let whole = match gait_cycles(&recorded) {
        Ok(g) => {
            for k in 0..g.count() {
                let (s, e) = g.cycle(k);
                let l = 1
                    + (((k as f64 + 0.5) * slots as f64 / g.count() as f64) as usize)
                        .min(slots - 1);
                let fitting = Fitting::slot(model, l, &cycles);
                let segment = on_the_spot(
                    cycles.floor.as_ref(),
                    positions[s * dims..(e + 1) * dims].to_vec(),
                );
                let segment = segment.as_slice();
                let duration_s = (e - s) as f64 / model.fps;
                let (weights, residual) = fitting.fit(
                    segment,
                    own_travel(s, e).as_deref(),
                    own_support(s, e),
                    duration_s,
                    &cycles.spread,
                    cycles.variation_per_sample,
                    &params.correspondence,
                    options,
                )?;
                let kk = model.primitives[l].aligned.samples;
                let cycle = standardised(resample_curve(segment, dims, kk), &cycles.spread);
                fits.push(CycleFit {
                    start: back(s),
                    end: back(e),
                    primitive: Some(l),
                    weights,
                    residual,
                    energies: cycles.energies(&cycle, dims, &params.correspondence)?,
                });
            }
            None
        }
        Err(reason) => {
            if n < 3 {
                return Err(EstimateError::BadCut {
                    primitive: 0,
                    start: 0,
                    end: n.saturating_sub(1),
                    frames: n,
                });
            }
            let mean_cycle = (1..=slots)
                .map(|l| model.primitives[l].aligned.frames[0].len() / dims)
                .sum::<usize>()
                / slots;
            let NearestStretches {
                energies,
                stretches,
                ranges,
            } = cycles.nearest_stretches(&positions, dims, mean_cycle, &params.correspondence)?;
            let duration_s = (n - 1) as f64 / model.fps;
            let stretch_travel: Option<Vec<Vec<f64>>> = cycles.travel.as_ref().and_then(|t| {
                t.walks
                    .iter()
                    .zip(&ranges)
                    .map(|(walk, &(first, length))| {
                        Some(t.scaled(walk.get(first..first + length)?))
                    })
                    .collect()
            });
            let stretch_support: Option<Vec<Shares>> = cycles.support.as_ref().and_then(|s| {
                s.walks
                    .iter()
                    .zip(&ranges)
                    .map(|(walk, &(first, length))| {
                        Some(s.scaled(walk.get(first..first + length)?))
                    })
                    .collect()
            });
            let fitting = Fitting::stretches(
                &stretches,
                stretch_travel.as_deref(),
                stretch_support,
                dims,
                duration_s,
                &cycles.spread,
                &params.correspondence,
            );
            let clip = on_the_spot(cycles.floor.as_ref(), positions.clone());
            let (weights, residual) = fitting.fit(
                &clip,
                own_travel(0, n - 1).as_deref(),
                own_support(0, n - 1),
                duration_s,
                &cycles.spread,
                cycles.variation_per_sample,
                &params.correspondence,
                options,
            )?;
            fits.push(CycleFit {
                start: 0,
                end: back(n - 1),
                primitive: None,
                weights,
                residual,
                energies,
            });
            Some(reason.to_string())
        }
    };
    let count = fits.len().max(1) as f64;
    let weights = (0..p)
        .map(|q| fits.iter().map(|c| c.weights[q]).sum::<f64>() / count)
        .collect();
    let energies = (0..p)
        .map(|q| fits.iter().map(|c| c.energies[q]).sum::<f64>() / count)
        .collect();
    let frames: f64 = fits.iter().map(|c| (c.end - c.start + 1) as f64).sum();
    let residual = fits
        .iter()
        .map(|c| c.residual * (c.end - c.start + 1) as f64)
        .sum::<f64>()
        / frames.max(1.0);
    Ok(CycleAnalysis {
        cycles: fits,
        weights,
        residual,
        energies,
        whole,
        travel: own_track.is_some(),
        support: own_down.is_some(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four points (`frames × 12`), Y up: point 0 a root walking along z, point 1 a point
    /// relative to it (not travelling), point 2 a BVH root left at the origin, point 3 a hand
    /// walking with the root.
    fn walk(frames: usize, speed: f64, start: f64) -> Vec<f64> {
        (0..frames)
            .flat_map(|f| {
                let z = start + speed * f as f64;
                let sway = (f as f64 * 0.3).sin();
                [
                    0.1 * sway,
                    0.9,
                    z, // root
                    0.2,
                    0.5 + 0.1 * sway,
                    0.05, // relative
                    0.0,
                    0.0,
                    0.0, // left at the origin
                    0.3 + 0.05 * sway,
                    1.0,
                    z + 0.2 * sway, // hand
                ]
            })
            .collect()
    }

    #[test]
    fn points_that_travel_with_the_body_are_told_from_those_that_stay() {
        let floor = Floor::of(&[walk(60, 0.02, 0.0), walk(40, 0.03, 1.0)], 12, UpAxis::Y).unwrap();
        assert_eq!(floor.up, UpAxis::Y);
        assert_eq!(floor.body, vec![true, false, false, true]);
        // A walk on the spot decides nothing: every point counts.
        let in_place = Floor::of(&[walk(60, 0.0, 0.0)], 12, UpAxis::Y).unwrap();
        assert_eq!(in_place.body, vec![true; 4]);
        // Curves of other than three coordinates a point are not moved.
        assert!(Floor::of(&[vec![0.0; 20]], 4, UpAxis::Y).is_none());
        assert_eq!(on_the_spot(None, vec![1.0, 2.0]), vec![1.0, 2.0]);
    }

    #[test]
    fn a_point_left_at_the_origin_does_not_go_with_the_root() {
        // Y up, two points a frame in the root's frame: a hip beside the root, and a point left
        // at the world origin, 0.4 m behind the root a frame.
        let walk: Vec<f64> = (0..10)
            .flat_map(|f| [0.1, 1.0, 0.0, 0.0, 0.0, -0.4 * f as f64])
            .collect();
        assert_eq!(points_with_the_root(&[walk], 6, UpAxis::Y), 1);
        // Both stay beside it.
        let still: Vec<f64> = (0..10)
            .flat_map(|_| [0.1, 1.0, 0.0, 0.0, 0.0, 0.2])
            .collect();
        assert_eq!(points_with_the_root(&[still], 6, UpAxis::Y), 2);
    }

    #[test]
    fn a_cycle_is_compared_wherever_on_the_floor_it_was_walked() {
        let floor = Floor::of(&[walk(60, 0.02, 0.0)], 12, UpAxis::Y).unwrap();
        let here = floor.on_the_spot(walk(30, 0.02, 0.0));
        let there = floor.on_the_spot(walk(30, 0.02, 4.0));
        for (a, b) in here.iter().zip(&there) {
            assert!((a - b).abs() < 1e-12, "{a} against {b}");
        }
        let raw = walk(30, 0.02, 4.0);
        for (row, moved) in raw.chunks_exact(12).zip(there.chunks_exact(12)) {
            // Heights kept; the relative point and the one left behind not moved.
            for point in 0..4 {
                assert_eq!(row[3 * point + 1], moved[3 * point + 1]);
            }
            assert_eq!(&row[3..9], &moved[3..9]);
        }
        // The body's points' mean place on the floor is the origin.
        let [x, z] = floor.shift(&there);
        assert!(x.abs() < 1e-12 && z.abs() < 1e-12, "{x} {z}");
        // With Z up the floor is x and y: the same walk with y and z swapped moves alike and
        // keeps its heights.
        let z_up = |c: Vec<f64>| -> Vec<f64> {
            c.chunks_exact(3).flat_map(|p| [p[0], p[2], p[1]]).collect()
        };
        let floor_z = Floor::of(&[z_up(walk(60, 0.02, 0.0))], 12, UpAxis::Z).unwrap();
        assert_eq!(floor_z.body, floor.body);
        let moved_z = floor_z.on_the_spot(z_up(walk(30, 0.02, 4.0)));
        for (a, b) in moved_z.iter().zip(&z_up(there.clone())) {
            assert!((a - b).abs() < 1e-12, "{a} against {b}");
        }
    }
}
