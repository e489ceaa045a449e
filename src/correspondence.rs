//! Spatio-temporal correspondence (section 2.3, eqs. 5-6).
//!
//! For a prototype ζ_p and a reference ζ_0, both sampled on normalised time [0, 1], find the
//! temporal shift τ(u) and spatial shift ξ(u) with ζ_p(u + τ(u)) = ζ_0(u) + ξ(u) — eq. 5 with
//! the fields defined on the reference's time axis, as in Giese & Poggio (2000), so that the
//! fields of all prototypes share one domain and can be combined by eq. 7. They minimise the
//! discrete form of eq. 6, Σ_u |ξ(u)|² + λ τ(u)², subject to u ↦ u + τ(u) being continuous,
//! one-to-one and increasing:
//!
//! 1. dynamic programming on temporally sub-sampled trajectories with steps that advance both
//!    time axes ((1,1), (1,2), (2,1), ... up to `max_step`), so no frame is ever frozen, each step
//!    weighted by its length so that long steps are not cheaper than short ones;
//! 2. a continuous refinement of the time map, piecewise linear between the sub-sampled knots,
//!    with the prototype linearly interpolated between its samples, by coordinate descent on the
//!    knots within their neighbours (keeping the map strictly increasing).

use serde::{Deserialize, Serialize};

/// Correspondence settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CorrespondenceParams {
    /// Weight λ of the squared temporal shift (normalised time) against the squared spatial
    /// shift (units of the trajectory, squared) in eq. 6.
    pub lambda: f64,
    /// Length of the sub-sampled trajectories of the dynamic programme.
    pub dp_samples: usize,
    /// Longest step of the dynamic programme along either axis (slopes 1/max_step..max_step).
    pub max_step: usize,
    /// Sweeps of the continuous refinement.
    pub refine_sweeps: usize,
}

impl Default for CorrespondenceParams {
    fn default() -> Self {
        Self {
            lambda: 0.01,
            dp_samples: 64,
            max_step: 3,
            refine_sweeps: 3,
        }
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

/// A monotone alignment path and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct DtwPath {
    /// (reference index, prototype index), strictly increasing in both.
    pub path: Vec<(usize, usize)>,
    pub cost: f64,
}

#[inline]
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    // Four accumulators let the compiler vectorise long vectors.
    let mut acc = [0.0f64; 4];
    let chunks = a.len() / 4;
    for k in 0..chunks {
        for l in 0..4 {
            let d = a[4 * k + l] - b[4 * k + l];
            acc[l] += d * d;
        }
    }
    let mut sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for k in 4 * chunks..a.len() {
        let d = a[k] - b[k];
        sum += d * d;
    }
    sum
}

/// Dynamic programming of eq. 6 on two sampled trajectories (`dims` values per sample), with
/// steps that advance both indices. Cells: `reference.len() / dims` × `prototype.len() / dims`.
pub fn dtw(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    lambda: f64,
    max_step: usize,
) -> Result<DtwPath, CorrespondenceError> {
    let n = reference.len() / dims.max(1);
    let m = prototype.len() / dims.max(1);
    if n < 2 || m < 2 {
        return Err(CorrespondenceError::TooShort {
            reference: n,
            prototype: m,
        });
    }
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(CorrespondenceError::BadLambda { lambda });
    }
    if max_step < 2 {
        return Err(CorrespondenceError::BadStep { max_step });
    }
    if n - 1 > max_step * (m - 1) || m - 1 > max_step * (n - 1) {
        return Err(CorrespondenceError::Unalignable {
            reference: n,
            prototype: m,
            max_step,
        });
    }
    // Steps (di, dj) with weight (di + dj) / 2.
    let mut steps: Vec<(usize, usize, f64)> = vec![(1, 1, 1.0)];
    for k in 2..=max_step {
        steps.push((1, k, (1 + k) as f64 / 2.0));
        steps.push((k, 1, (1 + k) as f64 / 2.0));
    }
    let rows = max_step + 1;
    let mut acc = vec![f64::INFINITY; rows * m];
    let mut back = vec![0u8; n * m];
    let du = 1.0 / (n - 1) as f64;
    let dv = 1.0 / (m - 1) as f64;
    for i in 0..n {
        let row = (i % rows) * m;
        let r = &reference[i * dims..(i + 1) * dims];
        let u = i as f64 * du;
        for j in 0..m {
            let p = &prototype[j * dims..(j + 1) * dims];
            let dt = u - j as f64 * dv;
            let local = squared_distance(r, p) + lambda * dt * dt;
            if i == 0 && j == 0 {
                acc[row] = local;
                continue;
            }
            let mut best = f64::INFINITY;
            let mut arg = 0u8;
            for (s, &(di, dj, w)) in steps.iter().enumerate() {
                if di > i || dj > j {
                    continue;
                }
                let prev = acc[((i - di) % rows) * m + (j - dj)];
                let c = prev + w * local;
                if c < best {
                    best = c;
                    arg = s as u8;
                }
            }
            acc[row + j] = best;
            back[i * m + j] = arg;
        }
    }
    let cost = acc[((n - 1) % rows) * m + (m - 1)];
    let mut path = vec![(n - 1, m - 1)];
    let (mut i, mut j) = (n - 1, m - 1);
    while i > 0 || j > 0 {
        let (di, dj, _) = steps[back[i * m + j] as usize];
        i -= di;
        j -= dj;
        path.push((i, j));
    }
    path.reverse();
    Ok(DtwPath { path, cost })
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

/// Eq. 6 over the reference samples `from..to` for a piecewise-linear time map.
fn local_cost(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    lambda: f64,
    knots_u: &[f64],
    knots_s: &[f64],
    from: usize,
    to: usize,
    scratch: &mut [f64],
) -> f64 {
    let m = reference.len() / dims;
    let last = (m - 1) as f64;
    let mut seg = 0;
    let mut cost = 0.0;
    for k in from..to {
        let u = k as f64 / last;
        while seg + 2 < knots_u.len() && knots_u[seg + 1] < u {
            seg += 1;
        }
        let (u0, u1) = (knots_u[seg], knots_u[seg + 1]);
        let a = if u1 > u0 { (u - u0) / (u1 - u0) } else { 0.0 };
        let s = knots_s[seg] + a * (knots_s[seg + 1] - knots_s[seg]);
        sample_at(prototype, dims, s, scratch);
        let r = &reference[k * dims..(k + 1) * dims];
        cost += squared_distance(r, scratch) + lambda * (s - u) * (s - u);
    }
    cost
}

/// Correspondence of `prototype` to `reference` (both `samples × dims` on [0, 1]).
pub fn correspond(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    params: &CorrespondenceParams,
) -> Result<Correspondence, CorrespondenceError> {
    let m_ref = reference.len() / dims.max(1);
    let m_proto = prototype.len() / dims.max(1);
    if m_ref < 2 || m_proto < 2 {
        return Err(CorrespondenceError::TooShort {
            reference: m_ref,
            prototype: m_proto,
        });
    }
    // 1. Dynamic programming on sub-sampled trajectories.
    let k = params.dp_samples.clamp(4, m_ref.min(m_proto).max(4));
    let sub_ref = resample_curve(reference, dims, k);
    let sub_proto = resample_curve(prototype, dims, k);
    let path = dtw(&sub_ref, &sub_proto, dims, params.lambda, params.max_step)?;
    // Knots: the path's nodes as (u, s) on normalised time; strictly increasing in both.
    let last = (k - 1) as f64;
    let knots_u: Vec<f64> = path.path.iter().map(|(i, _)| *i as f64 / last).collect();
    let mut knots_s: Vec<f64> = path.path.iter().map(|(_, j)| *j as f64 / last).collect();

    // 2. Continuous refinement of the inner knots, each within its neighbours.
    let mut scratch = vec![0.0; dims];
    let sample_of = |u: f64| ((u * (m_ref - 1) as f64).ceil() as usize).min(m_ref);
    let min_gap = 0.05 / (m_proto - 1) as f64;
    for _ in 0..params.refine_sweeps {
        for i in 1..knots_s.len() - 1 {
            let lo = knots_s[i - 1] + min_gap;
            let hi = knots_s[i + 1] - min_gap;
            if hi <= lo {
                continue;
            }
            let (from, to) = (sample_of(knots_u[i - 1]), sample_of(knots_u[i + 1]));
            let mut eval = |s: f64, knots_s: &mut Vec<f64>| {
                knots_s[i] = s;
                local_cost(
                    reference,
                    prototype,
                    dims,
                    params.lambda,
                    &knots_u,
                    knots_s,
                    from,
                    to,
                    &mut scratch,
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
    // The time map at every reference sample, and the warped prototype.
    let mut time_map = Vec::with_capacity(m_ref);
    let mut warped = vec![0.0; m_ref * dims];
    let mut seg = 0;
    let mut cost = 0.0;
    for kk in 0..m_ref {
        let u = kk as f64 / (m_ref - 1) as f64;
        while seg + 2 < knots_u.len() && knots_u[seg + 1] < u {
            seg += 1;
        }
        let (u0, u1) = (knots_u[seg], knots_u[seg + 1]);
        let a = if u1 > u0 {
            ((u - u0) / (u1 - u0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = knots_s[seg] + a * (knots_s[seg + 1] - knots_s[seg]);
        time_map.push(s);
        let w = &mut warped[kk * dims..(kk + 1) * dims];
        sample_at(prototype, dims, s, w);
        cost += squared_distance(&reference[kk * dims..(kk + 1) * dims], w)
            + params.lambda * (s - u) * (s - u);
    }
    Ok(Correspondence {
        time_map,
        warped,
        cost,
    })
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

    #[test]
    fn recovers_a_known_time_warp() {
        let reference = curve(200, |t| t);
        let warp = |t: f64| t + 0.15 * (std::f64::consts::PI * t).sin(); // monotone, ends fixed
                                                                         // prototype(s) = shape(s); reference(u) = shape(u) = prototype(u): with a warped prototype
                                                                         // p(s) = shape(w⁻¹(s)), the map must be s = w(u).
        let inverse = |s: f64| {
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
        };
        let prototype = curve(200, inverse);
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
