//! Repeated movements in a template (walks, runs, waves): the period that lets the refinement
//! (section 2.2's second stage, `refine`) align a template with a performance of more or fewer
//! cycles, by looping back one period or skipping one forward.
//!
//! A style changes how many steps a walk takes or how many times a hand waves, not only how
//! fast and how wide; a time warp alone cannot map three cycles onto ten.

/// A template's period and where a jump of one period keeps the movement's state.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cycle {
    /// Samples per cycle.
    pub period: usize,
    /// `ok[j]`: samples j and j + period are alike, so the alignment may go from j + period
    /// back to j (another cycle) or from j on to j + period (one fewer).
    pub ok: Vec<bool>,
}

/// Shortest cycle looked for, in seconds.
const MIN_PERIOD_S: f64 = 0.3;
/// Longest cycle looked for, in seconds.
const MAX_PERIOD_S: f64 = 4.0;
/// A lag is a period when samples one lag apart are on average at most this fraction of the
/// template's typical distance between samples apart.
const PERIODIC_RATIO: f64 = 0.5;

/// The template's cycle when at least two of them are in it; `values` holds `m` samples of
/// `fdims` features at `rate_hz`, `distance` compares two samples.
pub(crate) fn cycle_of<T>(
    values: &[T],
    fdims: usize,
    rate_hz: f64,
    distance: impl Fn(&[T], &[T]) -> f64,
) -> Option<Cycle> {
    let m = values.len() / fdims.max(1);
    let sample = |j: usize| &values[j * fdims..(j + 1) * fdims];
    let min_lag = ((MIN_PERIOD_S * rate_hz).round() as usize).max(2);
    let max_lag = ((MAX_PERIOD_S * rate_hz).round() as usize).min(m / 2);
    if max_lag <= min_lag + 1 {
        return None;
    }
    // Mean distance of samples `lag` apart, for every lag up to the longest period and for a
    // spread of longer ones (the baseline).
    let mean_at = |lag: usize| -> f64 {
        let pairs = m - lag;
        (0..pairs)
            .map(|j| distance(sample(j), sample(j + lag)))
            .sum::<f64>()
            / pairs as f64
    };
    let by_lag: Vec<f64> = (0..=max_lag + 1)
        .map(|lag| if lag < min_lag - 1 { 0.0 } else { mean_at(lag) })
        .collect();
    // At most 64 lags, so that a long template costs no more than a few of its own passes.
    let span = m.saturating_sub(2 * min_lag);
    let baseline_lags: Vec<usize> = (min_lag..m.saturating_sub(min_lag))
        .step_by((span / 64).max(3))
        .collect();
    if baseline_lags.is_empty() {
        return None;
    }
    let baseline =
        baseline_lags.iter().map(|&l| mean_at(l)).sum::<f64>() / baseline_lags.len() as f64;
    if baseline.is_nan() || baseline <= 1e-12 {
        return None;
    }
    // The first local minimum that is clearly periodic.
    let period = (min_lag..=max_lag).find(|&lag| {
        by_lag[lag] <= by_lag[lag - 1]
            && by_lag[lag] <= by_lag[lag + 1]
            && by_lag[lag] < PERIODIC_RATIO * baseline
    })?;
    let gate = PERIODIC_RATIO * baseline;
    // Never from or to the first or last sample: they mark where the movement starts and stops.
    let ok = (0..m)
        .map(|j| j >= 1 && j + period + 1 < m && distance(sample(j), sample(j + period)) < gate)
        .collect();
    Some(Cycle { period, ok })
}

impl Cycle {
    /// The same cycle on the template played backwards (`m` samples).
    pub(crate) fn reversed(&self, m: usize) -> Cycle {
        let p = self.period;
        let ok = (0..m)
            .map(|r| {
                // Pair (r, r + p) reversed is (m - 1 - r - p, m - 1 - r).
                (m - 1).checked_sub(r + p).is_some_and(|j| self.ok[j])
            })
            .collect();
        Cycle { period: p, ok }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn euclid(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Position and velocity of a circle run `turns` times at `rate` samples per second,
    /// `period_s` per turn, after a still lead-in.
    fn circling(turns: f64, period_s: f64, rate: f64) -> Vec<f64> {
        let n = (turns * period_s * rate) as usize;
        let w = std::f64::consts::TAU / period_s;
        (0..n)
            .flat_map(|k| {
                let t = k as f64 / rate;
                [(w * t).cos(), (w * t).sin(), -(w * t).sin(), (w * t).cos()]
            })
            .collect()
    }

    #[test]
    fn a_repeated_movement_has_its_period_and_a_single_one_none() {
        let c = cycle_of(&circling(4.0, 0.8, 40.0), 4, 40.0, euclid).unwrap();
        assert_eq!(c.period, 32);
        assert!(c.ok[1] && c.ok[50]);
        assert!(!c.ok[0], "never from the first sample");
        // One turn and a half: no two cycles.
        assert!(cycle_of(&circling(1.5, 0.8, 40.0), 4, 40.0, euclid).is_none());
        // A movement that never comes back (a straight reach).
        let reach: Vec<f64> = (0..200)
            .flat_map(|k| [k as f64 / 200.0, 0.0, 1.0, 0.0])
            .collect();
        assert!(cycle_of(&reach, 4, 40.0, euclid).is_none());
    }

    #[test]
    fn reversing_keeps_the_pairs() {
        let values = circling(3.0, 1.0, 20.0);
        let m = values.len() / 4;
        let c = cycle_of(&values, 4, 20.0, euclid).unwrap();
        let r = c.reversed(m);
        for j in 0..m {
            if c.ok[j] {
                assert!(r.ok[m - 1 - j - c.period]);
            }
        }
        assert_eq!(
            r.ok.iter().filter(|&&b| b).count(),
            c.ok.iter().filter(|&&b| b).count()
        );
    }
}
