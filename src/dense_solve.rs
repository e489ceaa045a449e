//! Small dense linear systems by Gaussian elimination with partial pivoting, in place on a
//! row-major matrix: the robot's KKT steps (eqs. 18-19) and the estimate's normal equations.

/// Solves `m x = rhs` (`n × n` row-major, `n = rhs.len()`), leaving x in `rhs`; false (and the
/// buffers spoiled) when a pivot is smaller than `tiny` in magnitude.
pub(crate) fn solve_in_place(m: &mut [f64], rhs: &mut [f64], tiny: f64) -> bool {
    let n = rhs.len();
    if m.len() != n * n {
        return false;
    }
    for col in 0..n {
        let Some(pivot) =
            (col..n).max_by(|&a, &b| m[a * n + col].abs().total_cmp(&m[b * n + col].abs()))
        else {
            return false;
        };
        if m[pivot * n + col].abs() < tiny {
            return false;
        }
        if pivot != col {
            for c in 0..n {
                m.swap(col * n + c, pivot * n + c);
            }
            rhs.swap(col, pivot);
        }
        for r in col + 1..n {
            let f = m[r * n + col] / m[col * n + col];
            if f != 0.0 {
                for c in col..n {
                    m[r * n + c] -= f * m[col * n + c];
                }
                rhs[r] -= f * rhs[col];
            }
        }
    }
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| m[r * n + c] * rhs[c]).sum();
        rhs[r] = (rhs[r] - s) / m[r * n + r];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting_and_refuses_a_singular_one() {
        let mut m = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let mut rhs = vec![4.0, 2.0, 5.0];
        assert!(solve_in_place(&mut m, &mut rhs, 1e-14));
        // x = (1, 1, 2)
        for (x, e) in rhs.iter().zip([1.0, 1.0, 2.0]) {
            assert!((x - e).abs() < 1e-12, "{rhs:?}");
        }
        let mut m = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!solve_in_place(&mut m, &mut [1.0, 2.0], 1e-14));
    }
}
