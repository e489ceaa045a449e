//! Reading a curve given at increasing times at other times, in increasing order: the walk that
//! resampling, inverting time maps (eq. 7) and the piecewise-linear refinement (section 2.3) share.

/// A cursor over increasing `times` for queries that also increase.
#[derive(Debug, Clone)]
pub struct AxisCursor<'a> {
    times: &'a [f64],
    segment: usize,
}

impl<'a> AxisCursor<'a> {
    pub fn new(times: &'a [f64]) -> Self {
        Self { times, segment: 0 }
    }

    /// The samples `(i, j)` around `t` (`j = i + 1`, both clamped to the last sample) and the
    /// fraction `a` of the way from `times[i]` to `times[j]` (0 outside the range's start, 1 at
    /// its end).
    pub fn locate(&mut self, t: f64) -> (usize, usize, f64) {
        let n = self.times.len();
        if n < 2 {
            return (0, 0, 0.0);
        }
        while self.segment + 2 < n && self.times[self.segment + 1] < t {
            self.segment += 1;
        }
        let (i, j) = (self.segment, self.segment + 1);
        let (t0, t1) = (self.times[i], self.times[j]);
        let a = if t1 > t0 {
            ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (i, j, a)
    }
}

/// The samples `(i, j)` around fractional index `x` of `len` samples (clamped to them; `j = i +
/// 1`, or both 0 for a single sample) and the fraction `a` of the way from `i` to `j`.
pub fn bracket(len: usize, x: f64) -> (usize, usize, f64) {
    if len < 2 {
        return (0, 0, 0.0);
    }
    let last = len - 1;
    let x = x.clamp(0.0, last as f64);
    let i = (x.floor() as usize).min(last - 1);
    (i, i + 1, x - i as f64)
}

/// `rows × dims` values at `times`, linearly interpolated into `out` at `t`.
pub fn lerp_rows(values: &[f64], dims: usize, (i, j, a): (usize, usize, f64), out: &mut [f64]) {
    let (p, q) = (
        &values[i * dims..(i + 1) * dims],
        &values[j * dims..(j + 1) * dims],
    );
    for ((o, x), y) in out.iter_mut().zip(p).zip(q) {
        *o = x + a * (y - x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brackets_fractional_indices() {
        assert_eq!(bracket(4, 1.25), (1, 2, 0.25));
        assert_eq!(bracket(4, 3.0), (2, 3, 1.0));
        assert_eq!(bracket(4, -1.0), (0, 1, 0.0));
        assert_eq!(bracket(1, 0.7), (0, 0, 0.0));
    }

    #[test]
    fn locates_in_order() {
        let times = [0.0, 0.5, 0.75, 1.0];
        let mut c = AxisCursor::new(&times);
        assert_eq!(c.locate(0.0), (0, 1, 0.0));
        assert_eq!(c.locate(0.25), (0, 1, 0.5));
        assert_eq!(c.locate(0.875), (2, 3, 0.5));
        assert_eq!(c.locate(2.0), (2, 3, 1.0));
    }
}
