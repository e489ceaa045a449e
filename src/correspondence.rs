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

use crate::time_axis::AxisCursor;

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

#[inline(always)]
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    if a.len() == 3 && b.len() == 3 {
        let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        return x * x + y * y + z * z;
    }
    // Sixteen independent accumulators (four 256-bit registers) let the compiler vectorise
    // long vectors without waiting on one addition chain.
    let mut acc = [0.0f64; 16];
    let mut ca = a.chunks_exact(16);
    let mut cb = b.chunks_exact(16);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..16 {
            let d = x[l] - y[l];
            acc[l] += d * d;
        }
    }
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut ca4 = ra.chunks_exact(4);
    let mut cb4 = rb.chunks_exact(4);
    for (x, y) in (&mut ca4).zip(&mut cb4) {
        for l in 0..4 {
            let d = x[l] - y[l];
            acc[l] += d * d;
        }
    }
    let mut sum = 0.0;
    for l in 0..4 {
        sum += (acc[l] + acc[l + 4]) + (acc[l + 8] + acc[l + 12]);
    }
    for (x, y) in ca4.remainder().iter().zip(cb4.remainder()) {
        let d = x - y;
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
    if !(2..=8).contains(&max_step) {
        return Err(CorrespondenceError::BadStep { max_step });
    }
    if n - 1 > max_step * (m - 1) || m - 1 > max_step * (n - 1) {
        return Err(CorrespondenceError::Unalignable {
            reference: n,
            prototype: m,
            max_step,
        });
    }
    let mut back = vec![0u8; n * m];
    let grid = Grid {
        a: reference,
        b: prototype,
        dims,
        lambda,
        max_step,
        n,
        m,
    };
    let cost = fill(&grid, &mut back);
    // Back-pointer codes: 0 = (1,1); 2k-3 = (1,k); 2k-2 = (k,1) for k >= 2.
    let step_of = |code: u8| -> (usize, usize) {
        match code {
            0 => (1, 1),
            c if c % 2 == 1 => (1, (c as usize + 3) / 2),
            c => ((c as usize + 2) / 2, 1),
        }
    };
    let mut path = vec![(n - 1, m - 1)];
    let (mut i, mut j) = (n - 1, m - 1);
    while i > 0 || j > 0 {
        let (di, dj) = step_of(back[i * m + j]);
        i -= di;
        j -= dj;
        path.push((i, j));
    }
    path.reverse();
    Ok(DtwPath { path, cost })
}

/// The two trajectories and settings of one dynamic programme.
struct Grid<'a> {
    a: &'a [f64],
    b: &'a [f64],
    dims: usize,
    lambda: f64,
    max_step: usize,
    n: usize,
    m: usize,
}

/// Fills the accumulated-cost rows and the back-pointers; returns the cost of the full path.
fn fill(grid: &Grid, back: &mut [u8]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if grid.dims >= 8
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { fill_avx2(grid, back) };
        }
    }
    fill_with(grid, back, squared_distance)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fill_avx2(grid: &Grid, back: &mut [u8]) -> f64 {
    // SAFETY: this function only runs where AVX2 and FMA are available.
    fill_with(grid, back, |x, y| unsafe { squared_distance_avx2(x, y) })
}

/// Squared distance with 256-bit registers: four independent FMA chains of four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn squared_distance_avx2(a: &[f64], b: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let len = a.len().min(b.len());
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    let mut acc = [_mm256_setzero_pd(); 4];
    let mut k = 0;
    // SAFETY: every load reads 4 doubles at k..k+4 < len from both slices.
    unsafe {
        while k + 16 <= len {
            for (l, accumulator) in acc.iter_mut().enumerate() {
                let d = _mm256_sub_pd(
                    _mm256_loadu_pd(pa.add(k + 4 * l)),
                    _mm256_loadu_pd(pb.add(k + 4 * l)),
                );
                *accumulator = _mm256_fmadd_pd(d, d, *accumulator);
            }
            k += 16;
        }
        while k + 4 <= len {
            let d = _mm256_sub_pd(_mm256_loadu_pd(pa.add(k)), _mm256_loadu_pd(pb.add(k)));
            acc[0] = _mm256_fmadd_pd(d, d, acc[0]);
            k += 4;
        }
        let sum4 = _mm256_add_pd(_mm256_add_pd(acc[0], acc[1]), _mm256_add_pd(acc[2], acc[3]));
        let mut lanes = [0.0f64; 4];
        _mm256_storeu_pd(lanes.as_mut_ptr(), sum4);
        let mut sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
        while k < len {
            let d = a[k] - b[k];
            sum += d * d;
            k += 1;
        }
        sum
    }
}

#[inline(always)]
fn fill_with(grid: &Grid, back: &mut [u8], distance: impl Fn(&[f64], &[f64]) -> f64) -> f64 {
    let &Grid {
        a,
        b,
        dims,
        lambda,
        max_step,
        n,
        m,
    } = grid;
    let rows = max_step + 1;
    let mut acc = vec![f64::INFINITY; rows * m];
    let du = 1.0 / (n - 1) as f64;
    let dv = 1.0 / (m - 1) as f64;
    let weight: Vec<f64> = (0..=max_step).map(|k| (1 + k) as f64 / 2.0).collect();
    let mut prev = vec![0usize; max_step + 1];
    // Local costs are computed for blocks of reference rows at a time, so that each prototype
    // sample is read from memory once per block rather than once per cell.
    const BLOCK: usize = 8;
    let mut local = vec![0.0f64; BLOCK * m];
    for block_start in (0..n).step_by(BLOCK) {
        let block_end = (block_start + BLOCK).min(n);
        for j in 0..m {
            let q = &b[j * dims..(j + 1) * dims];
            let v = j as f64 * dv;
            for i in block_start..block_end {
                let dt = i as f64 * du - v;
                local[(i - block_start) * m + j] =
                    distance(&a[i * dims..(i + 1) * dims], q) + lambda * dt * dt;
            }
        }
        for i in block_start..block_end {
            let cur = (i % rows) * m;
            let row_local = &local[(i - block_start) * m..(i - block_start + 1) * m];
            for (k, p) in prev.iter_mut().enumerate() {
                *p = ((i + rows - k) % rows) * m;
            }
            let p1 = prev[1];
            if i == 0 {
                acc[cur] = row_local[0];
                for v in acc[cur + 1..cur + m].iter_mut() {
                    *v = f64::INFINITY;
                }
                continue;
            }
            acc[cur] = f64::INFINITY;
            // Near the first row and column some steps do not exist; inside, all do and the
            // minimum is taken with selects rather than unpredictable branches.
            let edge = max_step.min(m);
            for j in 1..m {
                let local = row_local[j];
                let mut best = acc[p1 + j - 1] + local;
                let mut code = 0u8;
                if i >= max_step && j >= edge {
                    for k in 2..=max_step {
                        let w = weight[k] * local;
                        let c = acc[p1 + j - k] + w;
                        code = if c < best { (2 * k - 3) as u8 } else { code };
                        best = best.min(c);
                        let c = acc[prev[k] + j - 1] + w;
                        code = if c < best { (2 * k - 2) as u8 } else { code };
                        best = best.min(c);
                    }
                } else {
                    for k in 2..=max_step {
                        let w = weight[k] * local;
                        if j >= k {
                            let c = acc[p1 + j - k] + w;
                            if c < best {
                                best = c;
                                code = (2 * k - 3) as u8;
                            }
                        }
                        if i >= k {
                            let c = acc[prev[k] + j - 1] + w;
                            if c < best {
                                best = c;
                                code = (2 * k - 2) as u8;
                            }
                        }
                    }
                }
                acc[cur + j] = best;
                back[i * m + j] = code;
            }
        }
    }
    acc[((n - 1) % rows) * m + (m - 1)]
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
                    params.lambda,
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
    // The time map at every reference sample, and the warped prototype.
    let mut time_map = Vec::with_capacity(m_ref);
    let mut warped = Vec::with_capacity(m_ref * dims);
    let cost = map_cost(
        reference,
        prototype,
        dims,
        params.lambda,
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
