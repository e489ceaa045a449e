//! The Mitsubishi PA-10 (7 DOF) by standard Denavit-Hartenberg parameters
//! (`../shared/docs/pa10.md`): forward kinematics of every frame, the geometric Jacobian of the
//! end-effector position, joint limits. Lengths are configurable.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// Number of joints.
pub const JOINTS: usize = 7;

/// Joint values in radians.
pub type Joints = [f64; JOINTS];

/// One DH link: rotate `theta = q` about z, translate `d` along z, `a` along x, rotate `alpha`
/// about x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Link {
    pub alpha_rad: f64,
    pub d_m: f64,
    pub a_m: f64,
    /// Symmetric joint limit ±limit.
    pub limit_rad: f64,
}

/// An arm: seven DH links.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Arm {
    pub links: [Link; JOINTS],
}

impl Default for Arm {
    /// The table of `pa10.md`: shoulder 0.315 m above the base, upper arm 0.45 m, forearm
    /// 0.50 m, wrist to flange 0.08 m.
    fn default() -> Self {
        Self::pa10(0.315, 0.45, 0.50, 0.08)
    }
}

/// A rigid transform: rotation and translation (world_from_frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub rotation: DMat3,
    pub origin: DVec3,
}

impl Arm {
    /// The PA-10 geometry with the given lengths (the real arm is often quoted as 0.317, 0.45,
    /// 0.48, 0.07 m).
    pub fn pa10(shoulder_m: f64, upper_arm_m: f64, forearm_m: f64, wrist_m: f64) -> Self {
        let deg = f64::to_radians;
        let alphas = [-90.0, 90.0, -90.0, 90.0, -90.0, 90.0, 0.0];
        let ds = [shoulder_m, 0.0, upper_arm_m, 0.0, forearm_m, 0.0, wrist_m];
        let limits = [177.0, 94.0, 174.0, 137.0, 255.0, 165.0, 255.0];
        let mut links = [Link {
            alpha_rad: 0.0,
            d_m: 0.0,
            a_m: 0.0,
            limit_rad: 0.0,
        }; JOINTS];
        for i in 0..JOINTS {
            links[i] = Link {
                alpha_rad: deg(alphas[i]),
                d_m: ds[i],
                a_m: 0.0,
                limit_rad: deg(limits[i]),
            };
        }
        Self { links }
    }

    /// Frames 0..=7 (0 is the base): `frames[i]` is after joint i's transform.
    pub fn frames(&self, q: &Joints) -> [Frame; JOINTS + 1] {
        let mut out = [Frame {
            rotation: DMat3::IDENTITY,
            origin: DVec3::ZERO,
        }; JOINTS + 1];
        for i in 0..JOINTS {
            let l = &self.links[i];
            let (st, ct) = q[i].sin_cos();
            let (sa, ca) = l.alpha_rad.sin_cos();
            // parent_from_child of standard DH.
            let rot = DMat3::from_cols(
                DVec3::new(ct, st, 0.0),
                DVec3::new(-st * ca, ct * ca, sa),
                DVec3::new(st * sa, -ct * sa, ca),
            );
            let trans = DVec3::new(l.a_m * ct, l.a_m * st, l.d_m);
            let prev = out[i];
            out[i + 1] = Frame {
                rotation: prev.rotation * rot,
                origin: prev.origin + prev.rotation * trans,
            };
        }
        out
    }

    /// End-effector (flange) position.
    pub fn end_effector(&self, q: &Joints) -> DVec3 {
        self.frames(q)[JOINTS].origin
    }

    /// The elbow (origin of frame 3), the wrist centre (origin of frame 5), the shoulder
    /// (origin of frame 1) and the flange.
    pub fn landmarks(&self, q: &Joints) -> Landmarks {
        let f = self.frames(q);
        Landmarks {
            shoulder: f[1].origin,
            elbow: f[3].origin,
            wrist: f[5].origin,
            flange: f[JOINTS].origin,
        }
    }

    /// Geometric Jacobian of the end-effector position: column i is z_{i} × (p_e − p_{i}) of
    /// frame i (the axis joint i+1 turns about).
    pub fn position_jacobian(&self, q: &Joints) -> ([DVec3; JOINTS], DVec3) {
        let f = self.frames(q);
        let pe = f[JOINTS].origin;
        let mut cols = [DVec3::ZERO; JOINTS];
        for (i, col) in cols.iter_mut().enumerate() {
            let z = f[i].rotation.col(2);
            *col = z.cross(pe - f[i].origin);
        }
        (cols, pe)
    }

    pub fn limits(&self) -> Joints {
        let mut out = [0.0; JOINTS];
        for (o, l) in out.iter_mut().zip(&self.links) {
            *o = l.limit_rad;
        }
        out
    }

    pub fn within_limits(&self, q: &Joints) -> bool {
        q.iter()
            .zip(&self.links)
            .all(|(v, l)| v.abs() <= l.limit_rad + 1e-12)
    }

    /// Distance the arm can reach from the shoulder (upper arm + forearm + wrist).
    pub fn reach_m(&self) -> f64 {
        self.links[2].d_m + self.links[4].d_m + self.links[6].d_m
    }
}

/// Points of the arm used for posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmarks {
    pub shoulder: DVec3,
    pub elbow: DVec3,
    pub wrist: DVec3,
    pub flange: DVec3,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_pose_points_straight_up() {
        let arm = Arm::default();
        let p = arm.end_effector(&[0.0; JOINTS]);
        assert!(
            (p - DVec3::new(0.0, 0.0, 0.315 + 0.45 + 0.5 + 0.08)).length() < 1e-12,
            "{p}"
        );
        let l = arm.landmarks(&[0.0; JOINTS]);
        assert!((l.elbow.z - 0.765).abs() < 1e-12 && (l.wrist.z - 1.265).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let arm = Arm::default();
        let q = [0.3, -0.7, 0.5, 1.1, -0.4, 0.9, 0.2];
        let (cols, _) = arm.position_jacobian(&q);
        for i in 0..JOINTS {
            let h = 1e-6;
            let mut a = q;
            let mut b = q;
            a[i] += h;
            b[i] -= h;
            let fd = (arm.end_effector(&a) - arm.end_effector(&b)) / (2.0 * h);
            assert!(
                (fd - cols[i]).length() < 1e-8,
                "column {i}: {fd} vs {}",
                cols[i]
            );
        }
    }
}
