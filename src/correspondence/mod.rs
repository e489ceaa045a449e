//! Spatio-temporal correspondence (section 2.3, eqs. 5-6).
//!
//! For a prototype ζ_p and a reference ζ_0, both sampled on normalised time [0, 1], find the
//! temporal shift τ(u) and spatial shift ξ(u) with ζ_p(u + τ(u)) = ζ_0(u) + ξ(u) — eq. 5 with
//! the fields defined on the reference's time axis, as in Giese & Poggio (2000), so that the
//! fields of all prototypes share one domain and can be combined by eq. 7. They minimise the
//! discrete form of eq. 6, Σ_u |ξ(u)|² / σ² + λ τ(u)², subject to u ↦ u + τ(u) being
//! continuous, one-to-one and increasing. σ² ([`spatial_variance`]) is the prototypes' own spatial
//! variance, so λ is a pure number: the same motions in millimetres or metres, or scaled by 10,
//! get the same correspondence. In the trajectories' units the weight of τ² is λ σ²
//! ([`effective_lambda`]). The default λ was chosen by a sweep on generated and real pairs
//! (`cargo run --release --example lambda_sweep`, README).
//!
//! 1. dynamic programming on temporally sub-sampled trajectories with steps that advance both
//!    time axes ((1,1), (1,2), (2,1), ... up to `max_step`), so no frame is ever frozen, each step
//!    weighted by its length so that long steps are not cheaper than short ones;
//! 2. a continuous refinement of the time map, piecewise linear between the sub-sampled knots,
//!    with the prototype linearly interpolated between its samples, by coordinate descent on the
//!    knots within their neighbours (keeping the map strictly increasing);
//! 3. space and time together: eq. 6 charges every difference of style as |ξ|², so a style of
//!    half the movement's amplitude pulls the warp towards wherever the shapes look alike, and
//!    only a large λ held it back, which in turn forbids true changes of tempo. So the spatial
//!    shift of the current correspondence, smoothed into a slow displacement field (a Gaussian
//!    of [`CorrespondenceParams::displacement_width`] of the normalised duration), is added to
//!    the reference and the warp is found again against it
//!    ([`CorrespondenceParams::displacement_passes`] times). The result's ξ is still the whole
//!    ζ_p(u + τ(u)) − ζ_0(u), so unit weights stay exact; the field is linear in the positions
//!    and the smoothing is in normalised time, so units and size still do not matter.

use serde::{Deserialize, Serialize};

mod dtw;

use dtw::squared_distance;
pub use dtw::{dtw, DtwPath};

use crate::time_axis::AxisCursor;

/// Correspondence settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CorrespondenceParams {
    /// Weight λ of the squared temporal shift (normalised time) against the squared spatial
    /// shift divided by the prototypes' spatial variance in eq. 6: a pure number, independent
    /// of units and size.
    pub lambda: f64,
    /// Samples of the re-sampled trajectories of the dynamic programme, whatever their frames.
    pub dp_samples: usize,
    /// Longest step of the dynamic programme along either axis (slopes 1/max_step..max_step).
    pub max_step: usize,
    /// Sweeps of the continuous refinement.
    pub refine_sweeps: usize,
    /// Passes that estimate a smooth spatial displacement field from the current
    /// correspondence and take it out before the time warp is found again (eq. 6 for space
    /// and time together; 0: the warp of one pass).
    #[serde(default)]
    pub displacement_passes: usize,
    /// Width of the smooth displacement field: the Gaussian's standard deviation in normalised
    /// time.
    #[serde(default = "default_displacement_width")]
    pub displacement_width: f64,
}

fn default_displacement_width() -> f64 {
    DEFAULT_DISPLACEMENT_WIDTH
}

/// The default [`CorrespondenceParams::displacement_passes`]: one (see docs/core.md for the
/// sweep; more passes fit generated style pairs closer still but make the analysis of
/// performances less linear in the weights).
pub const DEFAULT_DISPLACEMENT_PASSES: usize = 1;

/// The default [`CorrespondenceParams::displacement_width`].
pub const DEFAULT_DISPLACEMENT_WIDTH: f64 = 0.1;

impl Default for CorrespondenceParams {
    fn default() -> Self {
        Self {
            lambda: DEFAULT_LAMBDA,
            dp_samples: 64,
            max_step: 3,
            refine_sweeps: 3,
            displacement_passes: DEFAULT_DISPLACEMENT_PASSES,
            displacement_width: DEFAULT_DISPLACEMENT_WIDTH,
        }
    }
}

/// The default normalised λ of eq. 6 (see the module documentation for how it was chosen).
pub const DEFAULT_LAMBDA: f64 = 1.0;

/// The most samples the dynamic programme takes (its table grows with their square).
pub const MAX_DP_SAMPLES: usize = 1024;

/// The size σ² of a set of trajectories (each `samples × dims`) that eq. 6's spatial term is
/// measured against: the mean over the trajectories of the mean squared distance of a
/// trajectory's samples from its own mean, i.e. the trace of its spatial covariance, in the
/// trajectories' units squared. It grows with the square of the size and is blind to where each
/// trajectory lies, so that offsets between prototypes do not count as movement.
pub fn spatial_variance(curves: &[&[f64]], dims: usize) -> f64 {
    let mut total = 0.0;
    let mut counted = 0usize;
    for curve in curves {
        let samples = curve.len() / dims.max(1);
        if samples == 0 {
            continue;
        }
        let mut mean = vec![0.0; dims];
        for row in curve.chunks_exact(dims) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v / samples as f64;
            }
        }
        let mut sum = 0.0;
        for row in curve.chunks_exact(dims) {
            sum += squared_distance(row, &mean);
        }
        total += sum / samples as f64;
        counted += 1;
    }
    if counted == 0 {
        0.0
    } else {
        total / counted as f64
    }
}

/// λ in the trajectories' own units, λ σ², the weight of τ² against |ξ|² that the dynamic
/// programme and the refinement minimise. Trajectories that do not move at all (σ² = 0 or not
/// finite) keep λ itself: their spatial term is zero whatever the scale.
pub fn effective_lambda(params: &CorrespondenceParams, variance: f64) -> f64 {
    if variance.is_finite() && variance > 0.0 {
        params.lambda * variance
    } else {
        params.lambda
    }
}

/// Ways correspondence can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CorrespondenceError {
    #[error("trajectories need at least 2 samples (reference {reference}, prototype {prototype})")]
    TooShort { reference: usize, prototype: usize },
    #[error("trajectories of {reference} and {prototype} samples cannot be aligned with steps of at most {max_step}")]
    Unalignable {
        reference: usize,
        prototype: usize,
        max_step: usize,
    },
    #[error("λ = {lambda} is not a finite number ≥ 0")]
    BadLambda { lambda: f64 },
    #[error("max_step must be at least 2 (got {max_step})")]
    BadStep { max_step: usize },
}

/// The correspondence of a prototype to a reference on normalised time.
#[derive(Debug, Clone, PartialEq)]
pub struct Correspondence {
    /// For each reference sample k (u_k = k / (M − 1)): the prototype's time u_k + τ(u_k).
    pub time_map: Vec<f64>,
    /// ζ_p(u_k + τ(u_k)): the prototype warped onto the reference axis, `M × dims`.
    pub warped: Vec<f64>,
    /// The value of the discrete eq. 6 after refinement.
    pub cost: f64,
}

impl Correspondence {
    /// τ(u_k).
    pub fn temporal_shift(&self) -> Vec<f64> {
        let last = (self.time_map.len() - 1).max(1) as f64;
        self.time_map
            .iter()
            .enumerate()
            .map(|(k, s)| s - k as f64 / last)
            .collect()
    }
    /// ξ(u_k) = ζ_p(u_k + τ(u_k)) − ζ_0(u_k).
    pub fn spatial_shift(&self, reference: &[f64]) -> Vec<f64> {
        self.warped
            .iter()
            .zip(reference)
            .map(|(w, r)| w - r)
            .collect()
    }
}

/// `curve` (samples × dims, on [0, 1]) at normalised time `s`, linearly interpolated, into `out`.
pub fn sample_at(curve: &[f64], dims: usize, s: f64, out: &mut [f64]) {
    let n = curve.len() / dims;
    let x = (s.clamp(0.0, 1.0)) * (n - 1) as f64;
    let i = (x.floor() as usize).min(n - 2);
    let a = x - i as f64;
    let (p, q) = (
        &curve[i * dims..(i + 1) * dims],
        &curve[(i + 1) * dims..(i + 2) * dims],
    );
    for c in 0..dims {
        out[c] = p[c] + a * (q[c] - p[c]);
    }
}

/// Linear resampling of `curve` (samples × dims) to `samples` samples on the same [0, 1].
pub fn resample_curve(curve: &[f64], dims: usize, samples: usize) -> Vec<f64> {
    let mut out = vec![0.0; samples * dims];
    let last = (samples - 1).max(1) as f64;
    for k in 0..samples {
        sample_at(
            curve,
            dims,
            k as f64 / last,
            &mut out[k * dims..(k + 1) * dims],
        );
    }
    out
}

/// Eq. 6 over the reference samples `from..to` for the piecewise-linear time map through
/// `(knots_u, knots_s)`; `visit(k, s, ζ_p(s))` sees every sample's time and warped position.
#[allow(clippy::too_many_arguments)]
fn map_cost(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    lambda: f64,
    (knots_u, knots_s): (&[f64], &[f64]),
    from: usize,
    to: usize,
    scratch: &mut [f64],
    mut visit: impl FnMut(usize, f64, &[f64]),
) -> f64 {
    let last = (reference.len() / dims - 1) as f64;
    let mut cursor = AxisCursor::new(knots_u);
    let mut cost = 0.0;
    for k in from..to {
        let u = k as f64 / last;
        let (i, j, a) = cursor.locate(u);
        let s = knots_s[i] + a * (knots_s[j] - knots_s[i]);
        sample_at(prototype, dims, s, scratch);
        cost += squared_distance(&reference[k * dims..(k + 1) * dims], scratch)
            + lambda * (s - u) * (s - u);
        visit(k, s, scratch);
    }
    cost
}

/// Correspondence of `prototype` to `reference` (both `samples × dims` on [0, 1]), with λ
/// measured against the two trajectories' [`spatial_variance`].
pub fn correspond(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    params: &CorrespondenceParams,
) -> Result<Correspondence, CorrespondenceError> {
    let variance = spatial_variance(&[reference, prototype], dims);
    correspond_with_lambda(
        reference,
        prototype,
        dims,
        params,
        effective_lambda(params, variance),
    )
}

/// Correspondence of `prototype` to `reference` with the weight of τ² given in the
/// trajectories' own units (`params.lambda` is not used): what [`correspond`] does once λ σ² is
/// known, and what a model of several prototypes calls with one σ² for all of them.
pub fn correspond_with_lambda(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    params: &CorrespondenceParams,
    lambda: f64,
) -> Result<Correspondence, CorrespondenceError> {
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(CorrespondenceError::BadLambda { lambda });
    }
    let m_ref = reference.len() / dims.max(1);
    let m_proto = prototype.len() / dims.max(1);
    if m_ref < 2 || m_proto < 2 {
        return Err(CorrespondenceError::TooShort {
            reference: m_ref,
            prototype: m_proto,
        });
    }
    let mut knots = warp_knots(reference, prototype, dims, params, lambda)?;
    let mut scratch = vec![0.0; dims];
    for _ in 0..params.displacement_passes {
        // ξ(u) from the current map, smoothed, added to the reference: the time warp is then
        // found against where the prototype's style puts it, not against the reference itself.
        let mut shift = Vec::with_capacity(m_ref * dims);
        map_cost(
            reference,
            prototype,
            dims,
            lambda,
            (&knots.0, &knots.1),
            0,
            m_ref,
            &mut scratch,
            |k, _, w| {
                shift.extend(
                    w.iter()
                        .zip(&reference[k * dims..(k + 1) * dims])
                        .map(|(w, r)| w - r),
                )
            },
        );
        let smooth = smoothed(&shift, dims, params.displacement_width * (m_ref - 1) as f64);
        let target: Vec<f64> = reference.iter().zip(&smooth).map(|(r, d)| r + d).collect();
        knots = warp_knots(&target, prototype, dims, params, lambda)?;
    }
    let (knots_u, knots_s) = knots;
    // The time map at every reference sample, and the warped prototype.
    let mut time_map = Vec::with_capacity(m_ref);
    let mut warped = Vec::with_capacity(m_ref * dims);
    let cost = map_cost(
        reference,
        prototype,
        dims,
        lambda,
        (&knots_u, &knots_s),
        0,
        m_ref,
        &mut scratch,
        |_, s, w| {
            time_map.push(s);
            warped.extend_from_slice(w);
        },
    );
    Ok(Correspondence {
        time_map,
        warped,
        cost,
    })
}

/// Each coordinate of `curve` (samples × dims) smoothed by a Gaussian of `sigma` samples, the
/// ends mirrored.
fn smoothed(curve: &[f64], dims: usize, sigma: f64) -> Vec<f64> {
    let n = curve.len() / dims.max(1);
    if n < 2 || sigma.is_nan() || sigma <= 0.0 {
        return curve.to_vec();
    }
    let half = ((3.0 * sigma).ceil() as usize).clamp(1, n - 1);
    let kernel: Vec<f64> = (0..=half)
        .map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp())
        .collect();
    let mirror = |i: isize| -> usize {
        let last = (n - 1) as isize;
        let mut i = i;
        if i < 0 {
            i = -i;
        }
        if i > last {
            i = 2 * last - i;
        }
        i.clamp(0, last) as usize
    };
    let mut out = vec![0.0; curve.len()];
    for k in 0..n {
        let mut total = 0.0;
        for (d, w) in kernel.iter().enumerate() {
            let taps: &[isize] = if d == 0 { &[0] } else { &[-1, 1] };
            for t in taps {
                let j = mirror(k as isize + t * d as isize);
                for c in 0..dims {
                    out[k * dims + c] += w * curve[j * dims + c];
                }
                total += w;
            }
        }
        for c in 0..dims {
            out[k * dims + c] /= total;
        }
    }
    out
}

/// The knots (u, s) of the time map of `prototype` onto `reference`: the dynamic programme on
/// sub-sampled trajectories, then the continuous refinement.
fn warp_knots(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    params: &CorrespondenceParams,
    lambda: f64,
) -> Result<(Vec<f64>, Vec<f64>), CorrespondenceError> {
    let m_ref = reference.len() / dims.max(1);
    // 1. Dynamic programming on re-sampled trajectories, at the same number of samples however
    // many frames the trajectories have: a cycle of 33 frames at 30 fps and its 133 at 120 fps
    // get one time map (the samples were once capped at the frame count, so that a capture's
    // short segments were matched more coarsely than the same segments at a higher rate).
    let k = params.dp_samples.clamp(4, MAX_DP_SAMPLES);
    let sub_ref = resample_curve(reference, dims, k);
    let sub_proto = resample_curve(prototype, dims, k);
    let path = dtw(&sub_ref, &sub_proto, dims, lambda, params.max_step)?;
    // Knots: the path's nodes as (u, s) on normalised time; strictly increasing in both.
    let last = (k - 1) as f64;
    let knots_u: Vec<f64> = path.path.iter().map(|(i, _)| *i as f64 / last).collect();
    let mut knots_s: Vec<f64> = path.path.iter().map(|(_, j)| *j as f64 / last).collect();

    // 2. Continuous refinement of the inner knots, each within its neighbours.
    let mut scratch = vec![0.0; dims];
    let sample_of = |u: f64| ((u * (m_ref - 1) as f64).ceil() as usize).min(m_ref);
    // Slopes stay within those the dynamic programme allows, 1/max_step..max_step.
    let slope_lo = 1.0 / params.max_step as f64;
    let slope_hi = params.max_step as f64;
    for _ in 0..params.refine_sweeps {
        for i in 1..knots_s.len() - 1 {
            let (du0, du1) = (knots_u[i] - knots_u[i - 1], knots_u[i + 1] - knots_u[i]);
            let lo = (knots_s[i - 1] + slope_lo * du0).max(knots_s[i + 1] - slope_hi * du1);
            let hi = (knots_s[i + 1] - slope_lo * du1).min(knots_s[i - 1] + slope_hi * du0);
            if hi <= lo {
                continue;
            }
            let (from, to) = (sample_of(knots_u[i - 1]), sample_of(knots_u[i + 1]));
            let mut eval = |s: f64, knots_s: &mut Vec<f64>| {
                knots_s[i] = s;
                map_cost(
                    reference,
                    prototype,
                    dims,
                    lambda,
                    (&knots_u, knots_s),
                    from,
                    to,
                    &mut scratch,
                    |_, _, _| {},
                )
            };
            // Golden-section search on [lo, hi], starting from the current value's bracket.
            let current = knots_s[i];
            let mut best_s = current;
            let mut best_c = eval(current, &mut knots_s);
            let g = 0.618_033_988_75;
            let (mut a, mut b) = (lo, hi);
            let mut x1 = b - g * (b - a);
            let mut x2 = a + g * (b - a);
            let mut f1 = eval(x1, &mut knots_s);
            let mut f2 = eval(x2, &mut knots_s);
            for _ in 0..14 {
                if f1 < f2 {
                    b = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = b - g * (b - a);
                    f1 = eval(x1, &mut knots_s);
                } else {
                    a = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = a + g * (b - a);
                    f2 = eval(x2, &mut knots_s);
                }
            }
            for (x, f) in [(x1, f1), (x2, f2)] {
                if f < best_c {
                    best_c = f;
                    best_s = x;
                }
            }
            knots_s[i] = best_s;
        }
    }
    Ok((knots_u, knots_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(samples: usize, warp: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..samples)
            .flat_map(|k| {
                let t = warp(k as f64 / (samples - 1) as f64);
                [(6.0 * t).sin(), (3.0 * t).cos(), t * t]
            })
            .collect()
    }

    /// t in [0, 1] with `warp(t) = s`, for an increasing `warp` (bisection).
    fn inverse_of(warp: impl Fn(f64) -> f64, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if warp(mid) < s {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn recovers_a_known_time_warp() {
        let reference = curve(200, |t| t);
        // Monotone, ends fixed. With a warped prototype p(s) = shape(w⁻¹(s)) and the reference
        // reference(u) = shape(u), the map must be s = w(u).
        let warp = |t: f64| t + 0.15 * (std::f64::consts::PI * t).sin();
        let prototype = curve(200, |s| inverse_of(warp, s));
        let params = CorrespondenceParams {
            lambda: 0.0,
            ..CorrespondenceParams::default()
        };
        let c = correspond(&reference, &prototype, 3, &params).unwrap();
        for (k, s) in c.time_map.iter().enumerate() {
            let u = k as f64 / 199.0;
            assert!((s - warp(u)).abs() < 0.01, "u {u}: {s} vs {}", warp(u));
        }
        assert!(
            c.time_map.windows(2).all(|w| w[1] > w[0]),
            "strictly increasing"
        );
        let rms = (c
            .spatial_shift(&reference)
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            / 600.0)
            .sqrt();
        assert!(rms < 0.01, "{rms}");
    }

    #[test]
    fn a_short_segment_and_its_resampling_get_one_time_map() {
        // One pair of curves at 30 and at 120 samples (a cycle of a second at 30 and 120 fps):
        // the time maps agree at every common time, as the dynamic programme runs on the same
        // number of samples for both.
        let warp = |t: f64| t + 0.12 * (std::f64::consts::PI * t).sin();
        let params = CorrespondenceParams::default();
        // The programme runs on the same grid at either length: as many knots, more than the
        // short curve's samples.
        let knots: Vec<usize> = [30, 120]
            .iter()
            .map(|&n| {
                let reference = curve(n, |t| t);
                let prototype = curve(n, |s| inverse_of(warp, s));
                warp_knots(&reference, &prototype, 3, &params, 0.0)
                    .unwrap()
                    .0
                    .len()
            })
            .collect();
        assert!(knots[0] == knots[1] && knots[0] > 30, "knots {knots:?}");
        let maps: Vec<Vec<f64>> = [30, 120]
            .iter()
            .map(|&n| {
                let reference = curve(n, |t| t);
                let prototype = curve(n, |s| inverse_of(warp, s));
                correspond(&reference, &prototype, 3, &params)
                    .unwrap()
                    .time_map
            })
            .collect();
        let (coarse, fine) = (&maps[0], &maps[1]);
        let worst = (0..30)
            .map(|k| {
                let u = k as f64 / 29.0;
                let fine_at = fine[((u * 119.0).round() as usize).min(119)];
                (coarse[k] - fine_at).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.01, "the maps differ by {worst} of the segment");
    }

    #[test]
    fn a_smooth_style_no_longer_bends_the_time_warp() {
        // The prototype is the reference's shape along a known warp, plus a slow style of half
        // the shape's amplitude: the warp must still be found.
        let warp = |t: f64| t + 0.12 * (std::f64::consts::PI * t).sin();
        let inverse = |s: f64| inverse_of(warp, s);
        // A shape with some detail (a few turns), and a style slower than it.
        let shape = |samples: usize, warp: &dyn Fn(f64) -> f64| -> Vec<f64> {
            (0..samples)
                .flat_map(|k| {
                    let t = warp(k as f64 / (samples - 1) as f64);
                    [(14.0 * t).sin(), (9.0 * t).cos(), (5.0 * t).sin()]
                })
                .collect()
        };
        let reference = shape(200, &|t| t);
        let mut prototype = shape(200, &inverse);
        for (k, row) in prototype.chunks_exact_mut(3).enumerate() {
            let s = k as f64 / 199.0;
            let style = 0.5 * (std::f64::consts::PI * s).sin();
            row[0] += style;
            row[1] -= 0.6 * style;
        }
        let warp_error = |passes: usize| {
            let params = CorrespondenceParams {
                displacement_passes: passes,
                ..CorrespondenceParams::default()
            };
            let c = correspond(&reference, &prototype, 3, &params).unwrap();
            assert!(c.time_map.windows(2).all(|w| w[1] > w[0]));
            // ξ is still the whole difference: the warped prototype minus the reference.
            let shift = c.spatial_shift(&reference);
            for (k, s) in c.time_map.iter().enumerate() {
                let mut p = [0.0; 3];
                sample_at(&prototype, 3, *s, &mut p);
                for d in 0..3 {
                    assert!((reference[k * 3 + d] + shift[k * 3 + d] - p[d]).abs() < 1e-12);
                }
            }
            c.time_map
                .iter()
                .enumerate()
                .map(|(k, s)| (s - warp(k as f64 / 199.0)).abs())
                .sum::<f64>()
                / 200.0
        };
        let (one_pass, default) = (warp_error(0), warp_error(DEFAULT_DISPLACEMENT_PASSES));
        // Measured: a mean 0.0097 of the duration off with the field, 0.0168 without.
        assert!(
            default < 0.7 * one_pass && default < 0.011,
            "warp off by {default} with the displacement field, {one_pass} without"
        );
    }

    #[test]
    fn displacement_smoothing_keeps_constants_and_ignores_bad_widths() {
        let curve: Vec<f64> = (0..50).flat_map(|k| [2.0, k as f64]).collect();
        let smooth = smoothed(&curve, 2, 4.0);
        for (k, row) in smooth.chunks_exact(2).enumerate() {
            assert!((row[0] - 2.0).abs() < 1e-12);
            // A line stays a line away from the mirrored ends.
            if (12..38).contains(&k) {
                assert!((row[1] - k as f64).abs() < 1e-9, "{k}: {}", row[1]);
            }
        }
        assert_eq!(smoothed(&curve, 2, f64::NAN), curve);
        assert_eq!(smoothed(&curve, 2, -1.0), curve);
        assert_eq!(smoothed(&curve, 2, f64::INFINITY).len(), curve.len());
    }

    #[test]
    fn dtw_path_is_strictly_increasing_and_rejects_impossible_lengths() {
        let a = curve(50, |t| t);
        let b = curve(80, |t| t * t);
        let p = dtw(&a, &b, 3, 0.1, 3).unwrap();
        assert_eq!(p.path.first(), Some(&(0, 0)));
        assert_eq!(p.path.last(), Some(&(49, 79)));
        assert!(p
            .path
            .windows(2)
            .all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1));
        assert!(matches!(
            dtw(&a, &curve(200, |t| t), 3, 0.1, 3),
            Err(CorrespondenceError::Unalignable { .. })
        ));
        assert!(dtw(&a, &b, 3, f64::NAN, 3).is_err());
    }
}
