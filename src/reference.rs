//! The reference trajectory ζ_0 (section 2.3, footnote 2): the average of the time-normalised
//! prototypes, refined by re-aligning every prototype to it and averaging again on the mean time
//! axis (DTW barycentre averaging), so that the result does not depend on the prototypes' order
//! and the prototypes' time shifts average to zero.

use crate::correspondence::{
    correspond_with_lambda, effective_lambda, resample_curve, spatial_variance, Correspondence,
    CorrespondenceError, CorrespondenceParams,
};
use crate::time_axis::{lerp_rows, AxisCursor};

/// A reference and every prototype's correspondence to it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceModel {
    pub dims: usize,
    /// ζ_0 on normalised time, `samples × dims`.
    pub reference: Vec<f64>,
    pub correspondences: Vec<Correspondence>,
    /// The weight of τ² in the trajectories' units that all correspondences used: λ times the
    /// prototypes' spatial variance (eq. 6, [`effective_lambda`]).
    pub effective_lambda: f64,
    /// σ² of the time-normalised prototypes ([`spatial_variance`]).
    pub spatial_variance: f64,
}

/// Builds the reference of `prototypes` (each `samples × dims` on [0, 1], any sample counts),
/// with `rounds` rounds of re-alignment; the result has `samples` samples.
pub fn build_reference(
    prototypes: &[&[f64]],
    dims: usize,
    samples: usize,
    rounds: usize,
    params: &CorrespondenceParams,
) -> Result<ReferenceModel, CorrespondenceError> {
    let p = prototypes.len();
    let normalised: Vec<Vec<f64>> = prototypes
        .iter()
        .map(|c| resample_curve(c, dims, samples))
        .collect();
    // Footnote 2: the average of the time-normalised prototypes.
    let mut reference = vec![0.0; samples * dims];
    for c in &normalised {
        for (r, v) in reference.iter_mut().zip(c) {
            *r += v / p as f64;
        }
    }
    // One scale for all prototypes, so that their fields are comparable (eq. 7).
    let curves: Vec<&[f64]> = normalised.iter().map(|c| c.as_slice()).collect();
    let variance = spatial_variance(&curves, dims);
    let lambda = effective_lambda(params, variance);
    let mut correspondences: Vec<Correspondence> = Vec::with_capacity(p);
    for round in 0..=rounds {
        correspondences = normalised
            .iter()
            .map(|c| correspond_with_lambda(&reference, c, dims, params, lambda))
            .collect::<Result<_, _>>()?;
        if round == rounds || p < 2 {
            break;
        }
        // Average the warped prototypes, placing each average at the mean of their times.
        let mut mean_time = vec![0.0; samples];
        let mut mean_value = vec![0.0; samples * dims];
        for c in &correspondences {
            for (m, s) in mean_time.iter_mut().zip(&c.time_map) {
                *m += s / p as f64;
            }
            for (m, w) in mean_value.iter_mut().zip(&c.warped) {
                *m += w / p as f64;
            }
        }
        reference = resample_on_axis(&mean_time, &mean_value, dims, samples);
    }
    Ok(ReferenceModel {
        dims,
        reference,
        correspondences,
        effective_lambda: lambda,
        spatial_variance: variance,
    })
}

/// A curve given at increasing times `times` (from 0 to 1) resampled on `samples` even steps.
pub fn resample_on_axis(times: &[f64], values: &[f64], dims: usize, samples: usize) -> Vec<f64> {
    let mut out = vec![0.0; samples * dims];
    let mut cursor = AxisCursor::new(times);
    let last = (samples - 1).max(1) as f64;
    for (k, row) in out.chunks_exact_mut(dims).enumerate() {
        lerp_rows(values, dims, cursor.locate(k as f64 / last), row);
    }
    out
}
