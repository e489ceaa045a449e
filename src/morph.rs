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

use crate::time_axis::AxisCursor;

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
    /// Samples of the reference axis.
    pub samples: usize,
    /// ζ_0, `samples × dims`.
    pub reference: Vec<f64>,
    /// s_p(u_k), `prototypes × samples`.
    pub time_maps: Vec<f64>,
    /// ζ_p(s_p(u_k)): the prototypes warped onto the reference axis, `prototypes × samples ×
    /// dims` (for plots and the correspondence fields).
    pub warped: Vec<f64>,
    /// Each prototype's own (normalised) frames, `frames_p × dims`: the morph evaluates them at
    /// its time directly, so that unit weights give back the prototype's frames. Stored as f32
    /// (sub-micrometre for trend-free segments): a weight change reads all of them, and memory
    /// bandwidth is what a slider drag costs.
    pub frames: Vec<Vec<f32>>,
}

impl AlignedPrototypes {
    pub fn prototype_count(&self) -> usize {
        self.time_maps.len() / self.samples.max(1)
    }
    fn time_map(&self, p: usize) -> &[f64] {
        &self.time_maps[p * self.samples..(p + 1) * self.samples]
    }
}

/// The combined time map of eq. 7, t(u_k) = u_k + Σ w_p τ_p(u_k), made strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    pub times: Vec<f64>,
    pub guard: Vec<GuardEvent>,
}

/// Eq. 7 for time: combines the prototypes' temporal shifts with `weights` (any finite values).
pub fn blend_time(aligned: &AlignedPrototypes, weights: &[f64]) -> Blend {
    let m = aligned.samples;
    let sum: f64 = weights.iter().sum();
    let last = (m - 1).max(1) as f64;
    let mut times: Vec<f64> = (0..m).map(|k| (1.0 - sum) * k as f64 / last).collect();
    for (p, &w) in weights.iter().enumerate() {
        if w != 0.0 {
            for (t, s) in times.iter_mut().zip(aligned.time_map(p)) {
                *t += w * s;
            }
        }
    }
    let guard = keep_increasing(&mut times);
    Blend { times, guard }
}

/// `out += w · curve(x)`, linear between the rows of `curve` (`rows × dims`).
#[inline(always)]
fn add_lerp_row<T: Copy + Into<f64>>(curve: &[T], dims: usize, x: f64, w: f64, out: &mut [f64]) {
    let n = curve.len() / dims;
    if n == 0 {
        return;
    }
    let x = x.clamp(0.0, (n - 1) as f64);
    let i = (x as usize).min(n.saturating_sub(2));
    let j = (i + 1).min(n - 1);
    let a = x - i as f64;
    let (wp, wq) = (w * (1.0 - a), w * a);
    let p = &curve[i * dims..(i + 1) * dims];
    let q = &curve[j * dims..(j + 1) * dims];
    for ((o, &pv), &qv) in out.iter_mut().zip(p).zip(q) {
        *o += wp * pv.into() + wq * qv.into();
    }
}

/// The morph of eq. 5 with the shifts of eq. 7 at `frames` even steps of its own time: for each
/// output time t, the reference time u with t(u) = t, then ζ_0(u) + Σ w_p ξ_p(u) =
/// (1 − Σ w) ζ_0(u) + Σ w_p ζ_p(s_p(u)), with ζ_p read from the prototype's own frames.
/// Returns the positions (`frames × dims`, normalised) and, per output frame, the fractional
/// reference sample u it came from.
pub fn morph_frames(
    aligned: &AlignedPrototypes,
    weights: &[f64],
    blend: &Blend,
    frames: usize,
) -> (Vec<f64>, Vec<f64>) {
    let zeros = vec![0.0; aligned.dims];
    let mut out = vec![0.0; frames * aligned.dims];
    let segment = MorphSegment {
        aligned,
        weights,
        blend,
        frames,
        first: 0,
        trend: (&zeros, &zeros),
    };
    let source = morph_frames_into(&segment, &mut out);
    (out, source)
}

/// One output segment of a morph: [`morph_frames`] for output frames `first..frames`,
/// un-normalised on the way (eq. 8 backwards: the linear trend from `trend.0` to `trend.1`).
pub struct MorphSegment<'a> {
    pub aligned: &'a AlignedPrototypes,
    pub weights: &'a [f64],
    pub blend: &'a Blend,
    pub frames: usize,
    pub first: usize,
    pub trend: (&'a [f64], &'a [f64]),
}

/// Writes `segment` into `out` (`(frames − first) × dims`); returns the reference sample of
/// every frame `0..frames`.
pub fn morph_frames_into(segment: &MorphSegment, out: &mut [f64]) -> Vec<f64> {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { morph_frames_avx2(segment, out) };
        }
    }
    morph_frames_generic(segment, out)
}

/// [`morph_frames_into`] compiled for 256-bit vectors.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn morph_frames_avx2(segment: &MorphSegment, out: &mut [f64]) -> Vec<f64> {
    morph_frames_generic(segment, out)
}

#[inline(always)]
fn morph_frames_generic(segment: &MorphSegment, out: &mut [f64]) -> Vec<f64> {
    let &MorphSegment {
        aligned,
        weights,
        blend,
        frames,
        first,
        trend,
    } = segment;
    let dims = aligned.dims;
    let sum: f64 = weights.iter().sum();
    let times = &blend.times;
    let mut source = Vec::with_capacity(frames);
    let mut cursor = AxisCursor::new(times);
    let last = (frames - 1).max(1) as f64;
    for k in 0..frames {
        let t = k as f64 / last;
        let (seg, next, a) = cursor.locate(t);
        let x = seg as f64 + a;
        source.push(x);
        if k < first {
            continue;
        }
        let row = &mut out[(k - first) * dims..(k - first + 1) * dims];
        for ((o, s), e) in row.iter_mut().zip(trend.0).zip(trend.1) {
            *o = s + t * (e - s);
        }
        if sum != 1.0 {
            add_lerp_row(&aligned.reference, dims, x, 1.0 - sum, row);
        }
        for (p, &w) in weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            let map = aligned.time_map(p);
            let s = map[seg] + a * (map[next] - map[seg]);
            let own = &aligned.frames[p];
            let n_p = own.len() / dims;
            add_lerp_row(own, dims, s * (n_p - 1) as f64, w, row);
        }
    }
    source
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

#[cfg(test)]
mod tests {
    use super::*;

    fn aligned() -> AlignedPrototypes {
        // Two 1-D prototypes on 5 reference samples: time maps slow then fast, and fast then
        // slow; their own frames are 5 samples of a triangle of height 4 and 1.
        AlignedPrototypes {
            dims: 1,
            samples: 5,
            reference: vec![0.0, 1.0, 2.0, 1.0, 0.0],
            time_maps: vec![0.0, 0.4, 0.7, 0.9, 1.0, 0.0, 0.1, 0.3, 0.6, 1.0],
            warped: vec![0.0; 10],
            frames: vec![vec![0.0, 2.0, 4.0, 2.0, 0.0], vec![0.0, 0.5, 1.0, 0.5, 0.0]],
        }
    }

    #[test]
    fn unit_weights_give_the_prototype_frames() {
        let a = aligned();
        let b = blend_time(&a, &[1.0, 0.0]);
        assert_eq!(b.times, [0.0, 0.4, 0.7, 0.9, 1.0]);
        let (frames, _) = morph_frames(&a, &[1.0, 0.0], &b, 5);
        for (x, y) in frames.iter().zip([0.0, 2.0, 4.0, 2.0, 0.0]) {
            assert!((x - y).abs() < 1e-12, "{frames:?}");
        }
        assert!(b.guard.is_empty());
        let h = blend_time(&a, &[0.5, 0.5]);
        assert!((h.times[1] - 0.25).abs() < 1e-12);
    }

    #[test]
    fn exaggeration_keeps_time_running_forward_and_says_where() {
        let a = aligned();
        let b = blend_time(&a, &[-1.5, 2.5]);
        assert!(b.times.windows(2).all(|w| w[1] > w[0]), "{:?}", b.times);
        assert_eq!(b.times[0], 0.0);
        assert!((b.times[4] - 1.0).abs() < 1e-12);
        assert!(!b.guard.is_empty());
    }
}
