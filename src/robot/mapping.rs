//! Mapping of the coordinate systems (section 5.2, eqs. 10-13): the drawing plane's frame
//! T_t = [u v u×v] (eq. 10), the trajectory's own frame T_d from its first two principal
//! components (eq. 11), centring (eq. 12), a scale that fits the path into the drawing area, and
//! the target path ζ*(t) = p + s·T_t T_d⁻¹ (ζ̂(t) − ζ̂(0)) (eq. 13).

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// Where and how large the robot writes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrawingPlane {
    /// Start position p of the path (base frame, metres).
    pub start: [f64; 3],
    /// In-plane directions u (the writing direction) and v (up on the board).
    pub u: [f64; 3],
    pub v: [f64; 3],
    /// Drawing area (along u, along v) the path is scaled to fit, metres.
    pub size_m: [f64; 2],
}

impl Default for DrawingPlane {
    /// A vertical board in front of the arm, writing along +y, 0.25 m x 0.12 m.
    fn default() -> Self {
        Self {
            start: [0.55, -0.12, 0.55],
            u: [0.0, 1.0, 0.0],
            v: [0.0, 0.0, 1.0],
            size_m: [0.25, 0.12],
        }
    }
}

/// Ways the mapping can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MappingError {
    #[error("the drawing plane's u and v must be non-zero and not parallel")]
    DegeneratePlane,
    #[error("the drawing area {w} x {h} m must be positive")]
    BadArea { w: f64, h: f64 },
    #[error("the path has {samples} samples; at least 2 that are not all in one point are needed")]
    DegeneratePath { samples: usize },
}

/// The similarity transform from the prototype space to the robot's task space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskMapping {
    /// T_t T_d⁻¹ (a rotation).
    pub rotation: DMat3,
    pub scale: f64,
    /// ζ̂(0) + mean: the input point that lands on p.
    pub source_origin: DVec3,
    pub start: DVec3,
}

impl TaskMapping {
    /// Eq. 13 for any point of the prototype space (the pen path, or arm markers).
    pub fn apply(&self, x: DVec3) -> DVec3 {
        self.start + self.scale * (self.rotation * (x - self.source_origin))
    }
}

/// Eqs. 10-13 for a path (`samples`, metres) recorded with `source_up` up. The first principal
/// component runs from the path's start towards its end (writing direction), the second is
/// chosen so that the frame is right-handed with the third along the normal of the side the
/// page is seen from ([`crate::features::page_axes`]: a standing page upright, one lying
/// flat from above), so the robot writes the letters neither mirrored nor upside down
/// whichever way the page lay.
pub fn map_path(
    path: &[DVec3],
    source_up: DVec3,
    plane: &DrawingPlane,
) -> Result<(TaskMapping, Vec<DVec3>), MappingError> {
    let n = path.len();
    let u = DVec3::from_array(plane.u);
    let v = DVec3::from_array(plane.v);
    if u.length() < 1e-12
        || v.length() < 1e-12
        || u.cross(v).length() < 1e-9 * u.length() * v.length()
    {
        return Err(MappingError::DegeneratePlane);
    }
    let [w, h] = plane.size_m;
    if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
        return Err(MappingError::BadArea { w, h });
    }
    // Eq. 10, with v made orthogonal to u.
    let u = u.normalize();
    let v = (v - u * u.dot(v)).normalize();
    let t_t = DMat3::from_cols(u, v, u.cross(v));
    // Eq. 12: centre.
    if n < 2 {
        return Err(MappingError::DegeneratePath { samples: n });
    }
    // Eq. 11: principal components.
    let (mean, values, vectors) = principal_components(path);
    let centred: Vec<DVec3> = path.iter().map(|p| *p - mean).collect();
    if values[0] <= 1e-18 {
        return Err(MappingError::DegeneratePath { samples: n });
    }
    let mut e1 = vectors[0];
    let mut e2 = vectors[1];
    let progress = path[n - 1] - path[0];
    if e1.dot(progress) < 0.0 {
        e1 = -e1;
    }
    // e2 up the page: e1 × e2 off the page, towards the side it is seen from.
    let seen_from = crate::features::page_axes(path, &vec![true; n], source_up)
        .map_or(e1.cross(e2), |page| page.off);
    if e1.cross(e2).dot(seen_from) < 0.0 {
        e2 = -e2;
    }
    let t_d = DMat3::from_cols(e1, e2, e1.cross(e2));
    let rotation = t_t * t_d.transpose();
    // The scale that fits the path into the drawing area.
    let local: Vec<DVec3> = centred.iter().map(|p| t_d.transpose() * *p).collect();
    let extent = |axis: usize| {
        let (lo, hi) = local
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[axis]), hi.max(p[axis]))
            });
        hi - lo
    };
    let (ext_u, ext_v) = (extent(0), extent(1));
    let scale = (w / ext_u.max(1e-12)).min(h / ext_v.max(1e-12));
    let mapping = TaskMapping {
        rotation,
        scale,
        source_origin: path[0],
        start: DVec3::from_array(plane.start),
    };
    let target = path.iter().map(|p| mapping.apply(*p)).collect();
    Ok((mapping, target))
}

/// Principal components and the eigen-decomposition behind them live in [`crate::linalg`].
pub use crate::linalg::{principal_components, symmetric_eigen};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_keeps_its_shape_fits_the_area_and_starts_at_p() {
        // A planar zig-zag in the tablet's x-y plane, 3 cm wide.
        let path: Vec<DVec3> = (0..50)
            .map(|k| {
                let t = k as f64 / 49.0;
                DVec3::new(0.03 * t, 0.005 * (12.0 * t).sin() + 0.002 * t, 0.0)
            })
            .collect();
        let plane = DrawingPlane::default();
        let (m, target) = map_path(&path, DVec3::Y, &plane).unwrap();
        assert!((target[0] - DVec3::from_array(plane.start)).length() < 1e-12);
        // Similarity: all pairwise distances scale by the same factor.
        for (a, b) in [(0, 10), (5, 40), (17, 49)] {
            let ratio = (target[a] - target[b]).length() / (path[a] - path[b]).length();
            assert!((ratio - m.scale).abs() < 1e-9);
        }
        // In the plane (x constant) and inside the area.
        assert!(target.iter().all(|p| (p.x - plane.start[0]).abs() < 1e-9));
        let span = |f: fn(&DVec3) -> f64| {
            target.iter().map(f).fold(f64::MIN, f64::max)
                - target.iter().map(f).fold(f64::MAX, f64::min)
        };
        assert!(span(|p| p.y) <= plane.size_m[0] + 1e-9 && span(|p| p.z) <= plane.size_m[1] + 1e-9);
        // Writing direction along u, the tablet's up along v.
        assert!(target[49].y > target[0].y);
    }

    #[test]
    fn letters_are_written_upright_from_any_page() {
        use glam::DQuat;
        // A line along x with an ascender a third of the way, up the page along y, on a
        // tablet (y up) turned onto other pages.
        let board = DMat3::from_cols(DVec3::X, DVec3::Z, -DVec3::Y);
        let pages = [
            ("tablet", DMat3::IDENTITY, DVec3::Y),
            (
                "tablet turned 20°",
                DMat3::from_rotation_z(20f64.to_radians()),
                DVec3::Y,
            ),
            ("board, z up", board, DVec3::Z),
            (
                "easel leaning back 35°",
                DMat3::from_quat(DQuat::from_rotation_x(-35f64.to_radians())) * board,
                DVec3::Z,
            ),
            (
                "wall facing +x",
                DMat3::from_rotation_z(90f64.to_radians()) * board,
                DVec3::Z,
            ),
            (
                "wall turned 200°",
                DMat3::from_rotation_z(200f64.to_radians()) * board,
                DVec3::Z,
            ),
            (
                "desk, z up",
                DMat3::from_rotation_z(40f64.to_radians()),
                DVec3::Z,
            ),
            (
                "desk, y up",
                DMat3::from_cols(DVec3::X, -DVec3::Z, DVec3::Y),
                DVec3::Y,
            ),
        ];
        for (name, turn, up) in pages {
            let path: Vec<DVec3> = (0..80)
                .map(|k| {
                    let t = k as f64 / 79.0;
                    let ascender = if (0.3..0.36).contains(&t) { 0.012 } else { 0.0 };
                    turn * DVec3::new(0.06 * t, 0.004 * (20.0 * t).sin() + ascender, 0.0)
                })
                .collect();
            let (_, target) = map_path(&path, up, &DrawingPlane::default()).unwrap();
            // The board's up is +z, its writing direction +y.
            let highest = (0..80)
                .max_by(|&a, &b| target[a].z.total_cmp(&target[b].z))
                .unwrap();
            assert!((23..=29).contains(&highest), "{name}: highest at {highest}");
            assert!(target[79].y > target[0].y, "{name}");
        }
    }
}
