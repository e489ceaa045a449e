//! Smoothing and velocity: Savitzky-Golay polynomial least-squares filters (the filter of the
//! paper's footnote 5), with gaps bridged before filtering.
//!
//! At the ends the filter does not pad or mirror the signal (which would invent a velocity zero
//! at the first and last frame); it evaluates the polynomial fitted to the first (last) full
//! window at the end samples, as scipy's `savgol_filter(mode="interp")` does.

/// Filter settings. Defaults suit motion capture: order 3 over about 0.2 s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavGolParams {
    pub window_s: f64,
    pub order: usize,
}

impl Default for SavGolParams {
    fn default() -> Self {
        Self {
            window_s: 0.2,
            order: 3,
        }
    }
}

/// Ways filter settings can be wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    #[error("Savitzky-Golay order {order} is above the limit of 8")]
    OrderTooHigh { order: usize },
    #[error("Savitzky-Golay window {window_s} s is not a positive finite duration")]
    BadWindow { window_s: f64 },
    #[error("sample rate {fps} is not a positive finite number")]
    BadRate { fps: f64 },
    #[error("a Savitzky-Golay fit of order {order} over {len} samples is numerically singular")]
    IllConditioned { order: usize, len: usize },
}

/// A Savitzky-Golay filter for one sample rate: per output position within a window, the
/// weights giving the smoothed value and the first derivative.
#[derive(Debug, Clone)]
pub struct SavGol {
    half: usize,
    /// `value[e]`: weights for evaluation offset `e - half` (row `half` is the centre).
    value: Vec<Vec<f64>>,
    /// Derivative weights, per second.
    slope: Vec<Vec<f64>>,
}

impl SavGol {
    /// Builds the filter; the window is the odd number of samples nearest `window_s * fps`,
    /// at least `order + 2` (odd), so that the fit smooths.
    pub fn new(params: SavGolParams, fps: f64) -> Result<Self, SignalError> {
        if params.order > 8 {
            return Err(SignalError::OrderTooHigh {
                order: params.order,
            });
        }
        if !(params.window_s.is_finite() && params.window_s > 0.0) {
            return Err(SignalError::BadWindow {
                window_s: params.window_s,
            });
        }
        if !(fps.is_finite() && fps > 0.0) {
            return Err(SignalError::BadRate { fps });
        }
        let mut len = ((params.window_s * fps).round() as usize).max(params.order + 2);
        if len % 2 == 0 {
            len += 1;
        }
        let len = len.min(100_001);
        let half = len / 2;
        let terms = params.order + 1;
        // Least squares on x = offset / half (well conditioned): coefficients = (AᵀA)⁻¹ Aᵀ y.
        let xs: Vec<f64> = (0..len)
            .map(|k| (k as f64 - half as f64) / half.max(1) as f64)
            .collect();
        let a = nalgebra::DMatrix::from_fn(len, terms, |k, c| xs[k].powi(c as i32));
        // AᵀA is positive definite (the window holds more samples than terms, at distinct x).
        let ata = a.transpose() * &a;
        let inv = ata
            .cholesky()
            .map(|c| c.inverse())
            .ok_or(SignalError::IllConditioned {
                order: params.order,
                len,
            })?;
        // pinv[r][k]: coefficient r's weight on sample k.
        let pinv: Vec<Vec<f64>> = (0..terms)
            .map(|r| {
                xs.iter()
                    .map(|&x| (0..terms).map(|c| inv[(r, c)] * x.powi(c as i32)).sum())
                    .collect()
            })
            .collect();
        let dt_per_unit = half.max(1) as f64 / fps; // seconds per unit of x
        let mut value = Vec::with_capacity(len);
        let mut slope = Vec::with_capacity(len);
        for &x0 in &xs {
            value.push(
                (0..len)
                    .map(|k| (0..terms).map(|r| pinv[r][k] * x0.powi(r as i32)).sum())
                    .collect(),
            );
            slope.push(
                (0..len)
                    .map(|k| {
                        (1..terms)
                            .map(|r| pinv[r][k] * r as f64 * x0.powi(r as i32 - 1))
                            .sum::<f64>()
                            / dt_per_unit
                    })
                    .collect(),
            );
        }
        Ok(Self { half, value, slope })
    }

    pub fn window_len(&self) -> usize {
        2 * self.half + 1
    }

    /// Smoothed values and first derivative (per second) of one evenly sampled signal.
    pub fn apply(&self, signal: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = signal.len();
        let len = self.window_len();
        if n < len {
            return short_signal(signal, self.half);
        }
        let mut smooth = vec![0.0; n];
        let mut velocity = vec![0.0; n];
        for i in 0..n {
            // Window start and the evaluation row within it.
            let (start, row) = if i < self.half {
                (0, i)
            } else if i + self.half >= n {
                (n - len, i + len - n)
            } else {
                (i - self.half, self.half)
            };
            let window = &signal[start..start + len];
            smooth[i] = dot(&self.value[row], window);
            velocity[i] = dot(&self.slope[row], window);
        }
        (smooth, velocity)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Signals shorter than the window: a straight-line fit (value and slope) per sample.
fn short_signal(signal: &[f64], _half: usize) -> (Vec<f64>, Vec<f64>) {
    let n = signal.len();
    if n < 2 {
        return (signal.to_vec(), vec![0.0; n]);
    }
    let mean_x = (n - 1) as f64 / 2.0;
    let mean_y = signal.iter().sum::<f64>() / n as f64;
    let sxx: f64 = (0..n).map(|i| (i as f64 - mean_x).powi(2)).sum();
    let sxy: f64 = signal
        .iter()
        .enumerate()
        .map(|(i, y)| (i as f64 - mean_x) * (y - mean_y))
        .sum();
    let slope_per_sample = sxy / sxx;
    let smooth = (0..n)
        .map(|i| mean_y + slope_per_sample * (i as f64 - mean_x))
        .collect();
    // Per sample here; callers scale by fps.
    (smooth, vec![slope_per_sample; n])
}

/// Fills gaps of one channel by linear interpolation between the nearest present samples (held
/// constant before the first and after the last). `None` when no sample is present.
pub fn bridge_gaps(values: &[f64], present: &[bool]) -> Option<Vec<f64>> {
    let first = present.iter().position(|p| *p)?;
    let mut out = values.to_vec();
    let mut last = first;
    for v in out.iter_mut().take(first) {
        *v = values[first];
    }
    for i in first + 1..values.len() {
        if present[i] {
            if i > last + 1 {
                let (a, b) = (values[last], values[i]);
                for (k, v) in out.iter_mut().enumerate().take(i).skip(last + 1) {
                    let t = (k - last) as f64 / (i - last) as f64;
                    *v = a + t * (b - a);
                }
            }
            last = i;
        }
    }
    for v in out.iter_mut().skip(last + 1) {
        *v = values[last];
    }
    Some(out)
}

/// Smooths and differentiates frame-major data of `dims` channels sampled at `fps`, returning
/// (smoothed, velocity) frame-major. Short signals get a straight-line fit.
pub fn smooth_and_velocity(
    data: &[f64],
    dims: usize,
    fps: f64,
    params: SavGolParams,
) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let filter = SavGol::new(params, fps)?;
    let frames = data.len().checked_div(dims).unwrap_or(0);
    let mut smooth = vec![0.0; data.len()];
    let mut velocity = vec![0.0; data.len()];
    let short = frames < filter.window_len();
    let mut channel = vec![0.0; frames];
    for c in 0..dims {
        for f in 0..frames {
            channel[f] = data[f * dims + c];
        }
        let (s, mut v) = filter.apply(&channel);
        if short {
            for x in v.iter_mut() {
                *x *= fps;
            }
        }
        for f in 0..frames {
            smooth[f * dims + c] = s[f];
            velocity[f * dims + c] = v[f];
        }
    }
    Ok((smooth, velocity))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_is_reproduced_with_exact_derivative_everywhere() {
        let fps = 100.0;
        let f = |t: f64| 0.3 + 2.0 * t - 1.5 * t * t + 0.7 * t * t * t;
        let df = |t: f64| 2.0 - 3.0 * t + 2.1 * t * t;
        let signal: Vec<f64> = (0..200).map(|i| f(i as f64 / fps)).collect();
        let sg = SavGol::new(SavGolParams::default(), fps).unwrap();
        assert_eq!(sg.window_len(), 21);
        let (s, v) = sg.apply(&signal);
        for i in 0..200 {
            let t = i as f64 / fps;
            assert!((s[i] - f(t)).abs() < 1e-9, "value at {i}");
            assert!(
                (v[i] - df(t)).abs() < 1e-7,
                "slope at {i}: {} vs {}",
                v[i],
                df(t)
            );
        }
        // No invented zero velocity at the ends.
        assert!(v[0] > 1.9 && v[199] > 0.5);
    }

    #[test]
    fn smoothing_reduces_noise() {
        let fps = 120.0;
        let mut seed = 1u64;
        let mut noise = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let clean: Vec<f64> = (0..600).map(|i| (i as f64 / fps * 3.0).sin()).collect();
        let noisy: Vec<f64> = clean.iter().map(|c| c + 0.01 * noise()).collect();
        let (s, _) = SavGol::new(SavGolParams::default(), fps)
            .unwrap()
            .apply(&noisy);
        let err = |a: &[f64]| {
            (a.iter()
                .zip(&clean)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                / 600.0)
                .sqrt()
        };
        assert!(err(&s) < 0.5 * err(&noisy));
    }

    #[test]
    fn gaps_are_bridged_linearly() {
        let v = [0.0, 9.0, 9.0, 3.0, 9.0, 5.0];
        let p = [false, true, false, true, false, false];
        assert_eq!(bridge_gaps(&v, &p).unwrap(), [9.0, 9.0, 6.0, 3.0, 3.0, 3.0]);
        assert!(bridge_gaps(&v, &[false; 6]).is_none());
    }

    #[test]
    fn bad_settings_are_errors() {
        assert!(SavGol::new(
            SavGolParams {
                window_s: 0.0,
                order: 3
            },
            30.0
        )
        .is_err());
        assert!(SavGol::new(
            SavGolParams {
                window_s: 0.2,
                order: 12
            },
            30.0
        )
        .is_err());
        assert!(SavGol::new(SavGolParams::default(), f64::NAN).is_err());
    }
}
