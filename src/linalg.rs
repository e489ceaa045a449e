//! The project's linear algebra, through nalgebra: small dense solves (the robot's KKT steps,
//! eqs. 18-19; the estimate's constrained normal equations) and the principal components of a
//! point cloud (the page of eq. 11 and of handwriting's κ frame).

use glam::DVec3;
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen};

/// Solves `m x = rhs` for an `n × n` row-major `m` (`n = rhs.len()`) by LU decomposition with
/// partial pivoting; `None` when the matrix is not `n × n` or a pivot is smaller than `tiny` in
/// magnitude (singular for the caller's scale).
pub(crate) fn solve(m: &[f64], rhs: &[f64], tiny: f64) -> Option<Vec<f64>> {
    let n = rhs.len();
    if m.len() != n * n {
        return None;
    }
    let lu = DMatrix::from_row_slice(n, n, m).lu();
    if lu.u().diagonal().iter().any(|p| p.is_nan() || p.abs() < tiny) {
        return None;
    }
    lu.solve(&DVector::from_column_slice(rhs))
        .map(|x| x.as_slice().to_vec())
}

/// [`solve`] for a fixed-size system.
pub(crate) fn solve_fixed<const N: usize>(m: &[[f64; N]; N], rhs: &[f64; N], tiny: f64) -> Option<[f64; N]> {
    let x = solve(m.as_flattened(), rhs, tiny)?;
    x.try_into().ok()
}

/// Eigen-decomposition of a symmetric 3x3 matrix (nalgebra's symmetric QR iteration):
/// eigenvalues in decreasing order with their unit eigenvectors.
pub fn symmetric_eigen(a: [[f64; 3]; 3]) -> ([f64; 3], [DVec3; 3]) {
    let m = Matrix3::from_fn(|r, c| a[r][c]);
    let SymmetricEigen {
        eigenvalues,
        eigenvectors,
    } = m.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&x, &y| eigenvalues[y].total_cmp(&eigenvalues[x]));
    let values = order.map(|k| eigenvalues[k]);
    let vectors = order.map(|k| {
        let v = eigenvectors.column(k);
        DVec3::new(v[0], v[1], v[2]).normalize()
    });
    (values, vectors)
}

/// The mean of `points` and the principal components of their spread about it (eq. 11): the
/// eigenvalues of their covariance in decreasing order, with its unit eigenvectors. The
/// eigenvalues sum to the mean squared distance from the mean; the last eigenvector is the
/// normal of the plane the points lie closest to. All zero for no points.
pub fn principal_components(points: &[DVec3]) -> (DVec3, [f64; 3], [DVec3; 3]) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().copied().sum::<DVec3>() / n;
    let mut cov = [[0.0f64; 3]; 3];
    for p in points {
        let a = (*p - mean).to_array();
        for r in 0..3 {
            for c in 0..3 {
                cov[r][c] += a[r] * a[c] / n;
            }
        }
    }
    let (values, vectors) = symmetric_eigen(cov);
    (mean, values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting_and_refuses_a_singular_one() {
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = solve(&m, &[4.0, 2.0, 5.0], 1e-14).unwrap();
        // x = (1, 1, 2)
        for (x, e) in x.iter().zip([1.0, 1.0, 2.0]) {
            assert!((x - e).abs() < 1e-12, "{x}");
        }
        assert!(solve(&[1.0, 2.0, 2.0, 4.0], &[1.0, 2.0], 1e-14).is_none());
        assert!(solve(&[1.0, 2.0, 2.0], &[1.0, 2.0], 1e-14).is_none());
        let fixed = solve_fixed(&[[2.0, 0.0], [0.0, 4.0]], &[2.0, 2.0], 1e-14).unwrap();
        assert_eq!(fixed, [1.0, 0.5]);
        assert!(solve(&[f64::NAN, 0.0, 0.0, 1.0], &[1.0, 1.0], 1e-14).is_none());
    }

    #[test]
    fn eigen_of_a_known_matrix() {
        let (values, vectors) =
            symmetric_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        assert!(
            (values[0] - 5.0).abs() < 1e-12
                && (values[1] - 3.0).abs() < 1e-12
                && (values[2] - 1.0).abs() < 1e-12
        );
        assert!((vectors[1].dot(DVec3::new(1.0, 1.0, 0.0).normalize()).abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn principal_components_of_a_tilted_plane() {
        let normal = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let (u, v) = normal.any_orthonormal_pair();
        let points: Vec<DVec3> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.1;
                DVec3::splat(0.5) + 2.0 * t.sin() * u + 0.5 * (1.7 * t).cos() * v
            })
            .collect();
        let (mean, values, vectors) = principal_components(&points);
        assert!((mean - DVec3::splat(0.5)).length() < 0.1);
        assert!(values[0] > values[1] && values[1] > 1e-3 && values[2].abs() < 1e-12);
        assert!((vectors[2].dot(normal).abs() - 1.0).abs() < 1e-9);
    }
}
