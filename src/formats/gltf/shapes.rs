//! The simple shapes an export carries so that a viewer shows a figure: an octahedral bone
//! between a joint and its child, and a small octahedron per marker.

use glam::DVec3;

/// Triangles over vertex indices.
pub(super) struct Shape {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u16; 3]>,
}

/// An octahedral bone from `head` to `tail` (Blender's bone shape): the head, a square ring at a
/// fifth of the length whose half-diagonal is a tenth of the length (at most `max_radius`), and
/// the tail. `None` for a bone of no length.
pub(super) fn bone(head: DVec3, tail: DVec3, max_radius: f64) -> Option<Shape> {
    let along = tail - head;
    let length = along.length();
    if length.is_nan() || length <= 1e-9 {
        return None;
    }
    let axis = along / length;
    let (side, other) = axis.any_orthonormal_pair();
    let radius = (0.1 * length).min(max_radius);
    let centre = head + 0.2 * along;
    let mut positions = vec![head];
    positions.extend([side, other, -side, -other].map(|d| centre + radius * d));
    positions.push(tail);
    Some(Shape {
        positions,
        triangles: octahedron_faces(),
    })
}

/// A regular octahedron of `radius` about `centre`.
pub(super) fn marker(centre: DVec3, radius: f64) -> Shape {
    let mut positions = vec![centre - radius * DVec3::Z];
    positions.extend([DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y].map(|d| centre + radius * d));
    positions.push(centre + radius * DVec3::Z);
    Shape {
        positions,
        triangles: octahedron_faces(),
    }
}

/// The eight faces of six vertices: 0 an apex, 1-4 the ring (turning right-handed about the
/// axis from 0 to 5), 5 the other apex; every face wound counter-clockwise seen from outside.
fn octahedron_faces() -> Vec<[u16; 3]> {
    let mut faces = Vec::with_capacity(8);
    for k in 0..4u16 {
        let a = 1 + k;
        let b = 1 + (k + 1) % 4;
        faces.push([0, b, a]);
        faces.push([5, a, b]);
    }
    faces
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each face's normal points away from the shape's centroid.
    fn faces_point_out(shape: &Shape) -> bool {
        let centroid =
            shape.positions.iter().copied().sum::<DVec3>() / shape.positions.len() as f64;
        shape.triangles.iter().all(|t| {
            let [a, b, c] = t.map(|i| shape.positions[i as usize]);
            let normal = (b - a).cross(c - a);
            normal.dot((a + b + c) / 3.0 - centroid) > 0.0
        })
    }

    #[test]
    fn shapes_are_wound_outwards_and_span_their_ends() {
        let b = bone(DVec3::ZERO, DVec3::new(0.0, 0.3, 0.1), 1.0).unwrap();
        assert!(faces_point_out(&b));
        assert_eq!(b.positions[0], DVec3::ZERO);
        assert_eq!(b.positions[5], DVec3::new(0.0, 0.3, 0.1));
        let m = marker(DVec3::new(1.0, 2.0, 3.0), 0.01);
        assert!(faces_point_out(&m));
        assert!(bone(DVec3::ONE, DVec3::ONE, 1.0).is_none());
    }
}
