//! Which axis of a file's coordinates points up, decided from the data: a person (or any
//! figure that stands) is taller than it is wide or deep, so over the frames the points spread
//! most along the up axis. BVH is Y-up by convention; C3D, TRC and CSV files come either way
//! (Z for most labs, Y for OpenSim and many exporters) and their headers rarely say.

use serde::Serialize;

use super::{Motion, UpAxis};

/// The spread along one axis must beat the other's by this factor to decide.
const DECISIVE_RATIO: f64 = 1.3;

/// What the data says about the up axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UpFromData {
    /// `None` when neither axis spreads clearly more (the reader's choice stands).
    pub axis: Option<UpAxis>,
    /// Median over frames of the points' extent along Y and along Z, metres.
    pub extent_y_m: f64,
    pub extent_z_m: f64,
}

/// A point further than this many times the points' median distance from their middle is no
/// part of the figure's spread in that frame.
const OUTLIER_FACTOR: f64 = 4.0;

/// The points of frame `f` that belong to the figure: all but those much further from the
/// points' middle (per coordinate, the median) than the points are in the median (a BVH's root
/// joint left at the world origin while the body walks off, a lab's reference marker).
fn figure_points(m: &Motion, f: usize) -> Vec<[f64; 3]> {
    let points: Vec<[f64; 3]> = (0..m.point_count())
        .filter_map(|p| m.position(f, p))
        .collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    let middle = [0, 1, 2].map(|k| median(points.iter().map(|x| x[k]).collect()));
    let distance = |x: &[f64; 3]| {
        (0..3)
            .map(|k| (x[k] - middle[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let typical = median(points.iter().map(distance).collect());
    points
        .into_iter()
        .filter(|x| distance(x) <= OUTLIER_FACTOR * typical)
        .collect()
}

/// The points' extents along Y and Z (medians over up to 50 frames, each frame's points far
/// from the others left out), and the axis they decide. Motions of fewer than three points
/// decide nothing.
pub fn from_data(m: &Motion) -> UpFromData {
    let step = (m.frame_count() / 50).max(1);
    let mut extents: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    if m.point_count() >= 3 {
        for f in (0..m.frame_count()).step_by(step) {
            let figure = figure_points(m, f);
            for (k, axis) in [1, 2].into_iter().enumerate() {
                let values: Vec<f64> = figure.iter().map(|x| x[axis]).collect();
                if values.len() >= 3 {
                    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    extents[k].push(hi - lo);
                }
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    let (y, z) = (median(&mut extents[0]), median(&mut extents[1]));
    let axis = if y > DECISIVE_RATIO * z {
        Some(UpAxis::Y)
    } else if z > DECISIVE_RATIO * y {
        Some(UpAxis::Z)
    } else {
        None
    };
    UpFromData {
        axis,
        extent_y_m: y,
        extent_z_m: z,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing figure of three points, `height` along `up`.
    fn figure(up: usize) -> Motion {
        let mut positions = Vec::new();
        for f in 0..10 {
            for (p, h) in [0.0, 0.9, 1.7].iter().enumerate() {
                let mut x = [0.01 * f as f64, 0.1 * p as f64, 0.1 * p as f64];
                x[up] = *h;
                positions.extend(x);
            }
        }
        let names = ["a", "b", "c"].map(String::from).to_vec();
        Motion::new("m", 30.0, names, positions, None).unwrap()
    }

    /// A figure that walks 5 m away from a point left at the origin (a BVH root joint
    /// exported with the joints): the point is no part of its spread.
    #[test]
    fn a_point_left_behind_does_not_decide() {
        let mut positions = Vec::new();
        for f in 0..10 {
            let z = 0.5 * f as f64;
            for (p, h) in [0.0, 0.5, 0.9, 1.3, 1.7].iter().enumerate() {
                positions.extend([0.1 * p as f64, *h, z + 0.05 * p as f64]);
            }
            positions.extend([0.0, 0.0, 0.0]);
        }
        let names = ["a", "b", "c", "d", "e", "root"].map(String::from).to_vec();
        let m = Motion::new("m", 30.0, names, positions, None).unwrap();
        let up = from_data(&m);
        assert_eq!(up.axis, Some(UpAxis::Y), "{up:?}");
        assert!((up.extent_y_m - 1.7).abs() < 1e-9, "{up:?}");
    }

    #[test]
    fn the_long_axis_is_up() {
        assert_eq!(from_data(&figure(1)).axis, Some(UpAxis::Y));
        assert_eq!(from_data(&figure(2)).axis, Some(UpAxis::Z));
        let two = Motion::new("m", 30.0, vec!["a".into(), "b".into()], vec![0.0; 6], None).unwrap();
        assert_eq!(from_data(&two).axis, None);
    }
}
