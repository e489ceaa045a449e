//! Weight presets for the per-primitive weights of eq. 9 (section 2.4): all prototypes equal, a
//! gradient from prototype A to prototype B across the primitives (the LC 2 of Fig. 4), and the
//! barycentric weights of a point in a triangle whose corners are three prototypes (the 2-D pad).

use super::command::Command;

/// Equal weights for `prototypes` prototypes.
pub fn equal(prototypes: usize) -> Vec<f64> {
    vec![1.0 / prototypes.max(1) as f64; prototypes]
}

/// Rows for `primitives` primitives that move linearly from all-`a` on the first primitive to
/// all-`b` on the last (one primitive: halfway).
pub fn gradient(primitives: usize, prototypes: usize, a: usize, b: usize) -> Vec<Vec<f64>> {
    (0..primitives)
        .map(|l| {
            let t = if primitives > 1 {
                l as f64 / (primitives - 1) as f64
            } else {
                0.5
            };
            let mut row = vec![0.0; prototypes];
            if a < prototypes {
                row[a] += 1.0 - t;
            }
            if b < prototypes {
                row[b] += t;
            }
            row
        })
        .collect()
}

/// The gradient preset as one edit (one undo step).
pub fn gradient_command(primitives: usize, prototypes: usize, a: usize, b: usize) -> Command {
    Command::Batch(
        gradient(primitives, prototypes, a, b)
            .into_iter()
            .enumerate()
            .map(|(l, weights)| Command::SetWeights {
                primitive: Some(l),
                weights,
            })
            .collect(),
    )
}

/// Barycentric weights of `point` in the triangle `corners`, clamped to the triangle (a point
/// outside gets the weights of the nearest point on its border); they are ≥ 0 and sum to 1.
pub fn barycentric(point: [f64; 2], corners: [[f64; 2]; 3]) -> [f64; 3] {
    let [a, b, c] = corners;
    let v0 = [b[0] - a[0], b[1] - a[1]];
    let v1 = [c[0] - a[0], c[1] - a[1]];
    let v2 = nalgebra::Vector2::new(point[0] - a[0], point[1] - a[1]);
    // point − a = wb (b − a) + wc (c − a).
    let edges = nalgebra::Matrix2::new(v0[0], v1[0], v0[1], v1[1]);
    if edges.determinant().abs() < 1e-12 || !point.iter().all(|x| x.is_finite()) {
        return [1.0 / 3.0; 3];
    }
    let Some(wbc) = edges.lu().solve(&v2) else {
        return [1.0 / 3.0; 3];
    };
    let (wb, wc) = (wbc[0], wbc[1]);
    let w = [1.0 - wb - wc, wb, wc];
    if w.iter().all(|&x| x >= 0.0) {
        return w;
    }
    // Outside: the nearest point on the three edges.
    let nearest_on = |p: [f64; 2], q: [f64; 2]| {
        let d = [q[0] - p[0], q[1] - p[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 {
            (((point[0] - p[0]) * d[0] + (point[1] - p[1]) * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = [p[0] + t * d[0], p[1] + t * d[1]];
        let dist2 = (x[0] - point[0]).powi(2) + (x[1] - point[1]).powi(2);
        (dist2, t)
    };
    let edges = [(0usize, 1usize), (1, 2), (2, 0)];
    let mut best = (f64::INFINITY, [1.0 / 3.0; 3]);
    for (i, j) in edges {
        let (d2, t) = nearest_on(corners[i], corners[j]);
        if d2 < best.0 {
            let mut w = [0.0; 3];
            w[i] = 1.0 - t;
            w[j] = t;
            best = (d2, w);
        }
    }
    best.1
}

/// The point of the triangle with barycentric weights `w` (normalised to sum 1; negative
/// weights are taken as 0).
pub fn barycentric_point(w: [f64; 3], corners: [[f64; 2]; 3]) -> [f64; 2] {
    let w = w.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
    let sum: f64 = w.iter().sum();
    let w = if sum > 1e-12 {
        w.map(|x| x / sum)
    } else {
        [1.0 / 3.0; 3]
    };
    let mut p = [0.0; 2];
    for (k, c) in corners.iter().enumerate() {
        p[0] += w[k] * c[0];
        p[1] += w[k] * c[1];
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TRIANGLE: [[f64; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.3, 0.9]];

    #[test]
    fn gradient_runs_from_a_to_b() {
        let g = gradient(5, 3, 0, 2);
        assert_eq!(g[0], vec![1.0, 0.0, 0.0]);
        assert_eq!(g[4], vec![0.0, 0.0, 1.0]);
        assert_eq!(g[2], vec![0.5, 0.0, 0.5]);
        for row in &g {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(gradient(1, 2, 0, 1), vec![vec![0.5, 0.5]]);
        assert_eq!(equal(4), vec![0.25; 4]);
    }

    #[test]
    fn corners_are_unit_weights() {
        for (k, c) in TRIANGLE.iter().enumerate() {
            let w = barycentric(*c, TRIANGLE);
            for (i, x) in w.iter().enumerate() {
                assert!((x - if i == k { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }

    proptest! {
        #[test]
        fn barycentric_round_trips_inside_and_is_convex_outside(
            a in 0.0..1.0f64, b in 0.0..1.0f64, x in -2.0..3.0f64, y in -2.0..3.0f64
        ) {
            let (a, b) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            let w = [1.0 - a - b, a, b];
            let p = barycentric_point(w, TRIANGLE);
            let back = barycentric(p, TRIANGLE);
            for k in 0..3 {
                prop_assert!((back[k] - w[k]).abs() < 1e-9);
            }
            let outside = barycentric([x, y], TRIANGLE);
            prop_assert!(outside.iter().all(|&v| v >= -1e-12));
            prop_assert!((outside.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }
}
