//! The project's linear algebra, through nalgebra: small dense solves (the robot's KKT steps,
//! eqs. 18-19; the estimate's constrained normal equations), the principal components of a
//! point cloud (the page of eq. 11 and of handwriting's κ frame) and the rigid fit of root paths
//! (Kabsch, for the alignment's turn about the vertical).

use glam::DVec3;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix3, OMatrix, OVector, SymmetricEigen};

/// Solves the equality-constrained least-squares step `min ½ xᵀ H x − cᵀ x` subject to
/// `A x = b`, i.e. the KKT system `[H Aᵀ; A 0] [x; ν] = [c; b]`, for a symmetric positive
/// definite `H`: by the Cholesky factors of `H` and of the Schur complement `S = A H⁻¹ Aᵀ`
/// (`S ν = A H⁻¹ c − b`, `x = H⁻¹ (c − Aᵀ ν)`). `None` when `H` is not positive definite, or `S`
/// is singular for its scale: a Cholesky pivot of `S` squared below `tiny` times the largest.
pub(crate) fn solve_kkt<N, M>(
    h: OMatrix<f64, N, N>,
    a: &OMatrix<f64, M, N>,
    c: &OVector<f64, N>,
    b: &OVector<f64, M>,
    tiny: f64,
) -> Option<OVector<f64, N>>
where
    N: Dim,
    M: Dim,
    DefaultAllocator: Allocator<N, N>
        + Allocator<M, N>
        + Allocator<N, M>
        + Allocator<M, M>
        + Allocator<N>
        + Allocator<M>,
{
    // H = L Lᵀ; W = L⁻¹ Aᵀ gives S = Wᵀ W, and y = L⁻¹ c gives A H⁻¹ c = Wᵀ y.
    let h = h.cholesky()?;
    let l = h.l_dirty();
    let w = l.solve_lower_triangular(&a.transpose())?;
    let y = l.solve_lower_triangular(c)?;
    let s = (w.transpose() * &w).cholesky()?;
    let pivots = s.l_dirty().diagonal();
    let largest = pivots.iter().fold(0.0f64, |m, p| m.max(p * p));
    if pivots.iter().any(|p| p.is_nan() || p * p < tiny * largest) {
        return None;
    }
    let nu = s.solve(&(w.transpose() * &y - b));
    // x = H⁻¹ (c − Aᵀ ν) = L⁻ᵀ (y − W ν).
    l.tr_solve_lower_triangular(&(y - w * nu))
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

/// The rotation (counter-clockwise, radians) that carries the centred 2-D points `from` best
/// onto `to` in least squares (Kabsch: the SVD of their covariance, a reflection refused);
/// `None` without a pair of points or when the SVD does not converge.
pub(crate) fn kabsch_2d(from: &[[f64; 2]], to: &[[f64; 2]]) -> Option<f64> {
    if from.is_empty() || from.len() != to.len() {
        return None;
    }
    // H = Σ a bᵀ; H = U Σ Vᵀ gives R = V diag(1, det(V Uᵀ)) Uᵀ.
    let mut h = nalgebra::Matrix2::zeros();
    for (a, b) in from.iter().zip(to) {
        h += nalgebra::Vector2::new(a[0], a[1]) * nalgebra::RowVector2::new(b[0], b[1]);
    }
    let svd = h.try_svd(true, true, f64::EPSILON, 0)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let rotation = v * nalgebra::Matrix2::new(1.0, 0.0, 0.0, d) * u.transpose();
    Some(rotation[(1, 0)].atan2(rotation[(0, 0)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kabsch_finds_the_turn_between_two_point_sets() {
        let from = [[1.0, 0.0], [0.0, 2.0], [-1.0, -0.5], [0.0, -1.5]];
        for angle in [0.0f64, 0.7, -2.5, 3.1] {
            let (s, c) = angle.sin_cos();
            let to: Vec<[f64; 2]> = from
                .iter()
                .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
                .collect();
            let found = kabsch_2d(&from, &to).unwrap();
            assert!(
                crate::align::wrap(found - angle).abs() < 1e-12,
                "{angle}: {found}"
            );
        }
        // A mirror image is not a rotation: the best rotation, not the reflection.
        let mirrored: Vec<[f64; 2]> = from.iter().map(|p| [p[0], -p[1]]).collect();
        assert!(kabsch_2d(&from, &mirrored).is_some());
        assert!(kabsch_2d(&from, &from[..2]).is_none());
        assert!(kabsch_2d(&[], &[]).is_none());
    }

    #[test]
    fn kkt_solutions_satisfy_the_constraints_and_stationarity() {
        use nalgebra::{DMatrix, DVector, Matrix2x3, Matrix3, Vector2, Vector3};
        // min ½ xᵀ H x − cᵀ x  s.t.  x0 + x1 + x2 = 1, x0 − x2 = 0.2.
        let h = Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0);
        let a = Matrix2x3::new(1.0, 1.0, 1.0, 1.0, 0.0, -1.0);
        let (c, b) = (Vector3::new(1.0, -2.0, 0.5), Vector2::new(1.0, 0.2));
        let x = solve_kkt(h, &a, &c, &b, 1e-14).unwrap();
        assert!((a * x - b).norm() < 1e-12);
        // H x − c lies in the row space of A: it is Aᵀ ν for the ν least squares gives.
        let g = h * x - c;
        let nu = (a * a.transpose()).cholesky().unwrap().solve(&(a * g));
        assert!((g - a.transpose() * nu).norm() < 1e-12);
        // The same through dynamic sizes.
        let xd = solve_kkt(
            DMatrix::from_fn(3, 3, |r, k| h[(r, k)]),
            &DMatrix::from_fn(2, 3, |r, k| a[(r, k)]),
            &DVector::from_column_slice(c.as_slice()),
            &DVector::from_column_slice(b.as_slice()),
            1e-14,
        )
        .unwrap();
        assert!((xd[0] - x[0]).abs() + (xd[1] - x[1]).abs() + (xd[2] - x[2]).abs() < 1e-12);
        // Dependent constraints, and an H that is not positive definite.
        let twice = Matrix2x3::new(1.0, 1.0, 1.0, 2.0, 2.0, 2.0);
        assert!(solve_kkt(h, &twice, &c, &b, 1e-14).is_none());
        assert!(solve_kkt(-h, &a, &c, &b, 1e-14).is_none());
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
