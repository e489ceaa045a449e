//! Linear combination of spatio-temporal shifts (section 2.3, eq. 7) and the space-time morph of
//! the reference by eq. 5.
//!
//! On the reference's normalised time axis u, prototype p has time map s_p(u) = u + τ_p(u) and
//! warped positions ζ_p(s_p(u)) = ζ_0(u) + ξ_p(u). The morph takes τ = Σ w_p τ_p and
//! ξ = Σ w_p ξ_p: at its time s(u) = u + τ(u) it is at ζ_0(u) + ξ(u). Weights (1, 0, ...) give
//! s = s_1 and positions ζ_1(s_1(u)), i.e. prototype 1 itself.
//!
//! Weights outside [0, 1] (caricatures) can make s(u) stop increasing; the guard keeps it
//! strictly increasing (time never runs backwards) and reports where it had to.

use serde::Serialize;

/// Where the guard held time back: reference samples `start..end` (normalised time of the morph
/// `start_u..end_u`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GuardEvent {
    pub start_sample: usize,
    pub end_sample: usize,
    pub start_u: f64,
    pub end_u: f64,
}

/// Prototype data of one primitive on the reference axis, laid out for fast blending.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignedPrototypes {
    pub dims: usize,
    pub samples: usize,
    /// ζ_0, `samples × dims`.
    pub reference: Vec<f64>,
    /// s_p(u_k), `prototypes × samples`.
    pub time_maps: Vec<f64>,
    /// ζ_p(s_p(u_k)), `prototypes × samples × dims`.
    pub warped: Vec<f64>,
}

impl AlignedPrototypes {
    pub fn prototype_count(&self) -> usize {
        self.time_maps.len() / self.samples.max(1)
    }
}

/// The blended curve: times s(u_k) (strictly increasing from 0 to 1) and positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    pub times: Vec<f64>,
    pub values: Vec<f64>,
    pub guard: Vec<GuardEvent>,
}

/// Eq. 7: combines the prototypes' shifts with `weights` (one per prototype, any finite values).
pub fn blend(aligned: &AlignedPrototypes, weights: &[f64]) -> Blend {
    let (m, dims) = (aligned.samples, aligned.dims);
    let sum: f64 = weights.iter().sum();
    let last = (m - 1).max(1) as f64;
    // ζ_0 + Σ w (W_p − ζ_0) = (1 − Σw) ζ_0 + Σ w W_p, and likewise for time.
    let mut values: Vec<f64> = aligned.reference.iter().map(|r| (1.0 - sum) * r).collect();
    let mut times: Vec<f64> = (0..m).map(|k| (1.0 - sum) * k as f64 / last).collect();
    for (p, &w) in weights.iter().enumerate() {
        if w == 0.0 {
            continue;
        }
        let warped = &aligned.warped[p * m * dims..(p + 1) * m * dims];
        for (v, x) in values.iter_mut().zip(warped) {
            *v += w * x;
        }
        for (t, s) in times.iter_mut().zip(&aligned.time_maps[p * m..(p + 1) * m]) {
            *t += w * s;
        }
    }
    let guard = keep_increasing(&mut times);
    Blend {
        times,
        values,
        guard,
    }
}

/// Makes `times` strictly increasing from 0 to 1: where a step would not advance by at least a
/// tenth of an even step, it does, and the whole is rescaled to end at 1. Returns where.
pub fn keep_increasing(times: &mut [f64]) -> Vec<GuardEvent> {
    let m = times.len();
    if m < 2 {
        return Vec::new();
    }
    let min_step = 0.1 / (m - 1) as f64;
    let mut events: Vec<GuardEvent> = Vec::new();
    times[0] = 0.0;
    let mut open: Option<usize> = None;
    for k in 1..m {
        if times[k] < times[k - 1] + min_step {
            times[k] = times[k - 1] + min_step;
            open.get_or_insert(k);
        } else if let Some(start) = open.take() {
            events.push(GuardEvent {
                start_sample: start,
                end_sample: k,
                start_u: 0.0,
                end_u: 0.0,
            });
        }
    }
    if let Some(start) = open {
        events.push(GuardEvent {
            start_sample: start,
            end_sample: m,
            start_u: 0.0,
            end_u: 0.0,
        });
    }
    let end = times[m - 1];
    if end > 0.0 {
        for t in times.iter_mut() {
            *t /= end;
        }
    }
    for e in &mut events {
        e.start_u = times[e.start_sample - 1];
        e.end_u = times[e.end_sample - 1];
    }
    events
}

/// The blend resampled at `samples` even steps of its own time (linear interpolation).
pub fn resample_blend(blend: &Blend, dims: usize, samples: usize) -> Vec<f64> {
    crate::reference::resample_on_axis(&blend.times, &blend.values, dims, samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aligned() -> AlignedPrototypes {
        // Two 1-D prototypes on 5 samples: time maps slow then fast, and fast then slow.
        AlignedPrototypes {
            dims: 1,
            samples: 5,
            reference: vec![0.0, 1.0, 2.0, 1.0, 0.0],
            time_maps: vec![0.0, 0.4, 0.7, 0.9, 1.0, 0.0, 0.1, 0.3, 0.6, 1.0],
            warped: vec![0.0, 2.0, 4.0, 2.0, 0.0, 0.0, 0.5, 1.0, 0.5, 0.0],
        }
    }

    #[test]
    fn unit_weights_give_the_prototype() {
        let a = aligned();
        let b = blend(&a, &[1.0, 0.0]);
        assert_eq!(b.times, [0.0, 0.4, 0.7, 0.9, 1.0]);
        assert_eq!(b.values, [0.0, 2.0, 4.0, 2.0, 0.0]);
        assert!(b.guard.is_empty());
        let h = blend(&a, &[0.5, 0.5]);
        assert!((h.times[1] - 0.25).abs() < 1e-12 && (h.values[2] - 2.5).abs() < 1e-12);
    }

    #[test]
    fn exaggeration_keeps_time_running_forward_and_says_where() {
        let a = aligned();
        let b = blend(&a, &[-1.5, 2.5]);
        assert!(b.times.windows(2).all(|w| w[1] > w[0]), "{:?}", b.times);
        assert_eq!(b.times[0], 0.0);
        assert!((b.times[4] - 1.0).abs() < 1e-12);
        assert!(!b.guard.is_empty());
    }
}
