//! Posture specifiers and the initial posture (section 5.2, eqs. 14-17).
//!
//! e = normal of the plane through the left shoulder, the elbow and a reference point (eq. 14);
//! f = normal of the plane through the right shoulder, a point of the hand and the reference
//! point (eq. 15). For the robot, the reference point is the path's start p and the left
//! shoulder a virtual point fixed to the base (Fig. 14). The initial posture minimises
//! ||e_d − e_r(q1)|| over the joints that move the elbow (eq. 16: joints 1 and 2, since the
//! elbow is the origin of frame 3), then ||f_d − f_r(q2)|| over the others (eq. 17) while the
//! flange stays on ζ*(t1).
//!
//! The flange starts on p itself, so eq. 15 with the finger would be degenerate for both human
//! and robot; the hand point of eq. 15 is the wrist (robot: wrist centre, frame 5; human: a hand
//! or wrist marker). Without one, eq. 17 is skipped and the remaining joints start from the
//! default posture.

use glam::DVec3;

use super::arm::{Arm, Joints};

/// Unit normal of the plane through `a`, `b` and `reference`; `None` when they are collinear.
pub fn plane_normal(a: DVec3, b: DVec3, reference: DVec3) -> Option<DVec3> {
    let n = (a - reference).cross(b - reference);
    let len = n.length();
    (len > 1e-12).then(|| n / len)
}

/// The robot's e_r(q) (eq. 14 with the virtual left shoulder and p).
pub fn robot_elbow_normal(arm: &Arm, q: &Joints, left_shoulder: DVec3, p: DVec3) -> DVec3 {
    let elbow = arm.landmarks(q).elbow;
    plane_normal(left_shoulder, elbow, p).unwrap_or(DVec3::Z)
}

/// The robot's f_r(q) (eq. 15 with the shoulder, the wrist centre and p).
pub fn robot_hand_normal(arm: &Arm, q: &Joints, p: DVec3) -> Option<DVec3> {
    let l = arm.landmarks(q);
    plane_normal(l.shoulder, l.wrist, p)
}

/// A posture with the elbow out and down, the hand in front of the shoulder: the start when the
/// recording has no arm markers.
pub fn default_posture() -> Joints {
    [0.0, 0.6, 0.0, 1.3, 0.0, 0.8, 0.0]
}

/// Eq. 16: joints 1 and 2 whose elbow normal is closest to `e_d`, among those from which the
/// forearm can still reach `target`. Grid search over the limits, then pattern refinement.
pub fn fit_elbow(
    arm: &Arm,
    e_d: DVec3,
    left_shoulder: DVec3,
    p: DVec3,
    target: DVec3,
    start: &Joints,
) -> Joints {
    let forearm = arm.links[4].d_m + arm.links[6].d_m;
    let limits = arm.limits();
    let cost = |q: &Joints| -> f64 {
        let elbow = arm.landmarks(q).elbow;
        let miss = ((target - elbow).length() - 0.95 * forearm).max(0.0);
        (robot_elbow_normal(arm, q, left_shoulder, p) - e_d).length_squared() + 100.0 * miss * miss
    };
    let mut best = *start;
    let mut best_cost = cost(&best);
    let steps = 36;
    for a in 0..=steps {
        for b in 0..=steps {
            let mut q = *start;
            q[0] = -limits[0] + 2.0 * limits[0] * a as f64 / steps as f64;
            q[1] = -limits[1] + 2.0 * limits[1] * b as f64 / steps as f64;
            let c = cost(&q);
            if c < best_cost {
                best_cost = c;
                best = q;
            }
        }
    }
    let mut step = 2.0 * limits[0] / steps as f64;
    while step > 1e-6 {
        let mut improved = false;
        for j in 0..2 {
            for sign in [-1.0, 1.0] {
                let mut q = best;
                q[j] = (q[j] + sign * step).clamp(-limits[j], limits[j]);
                let c = cost(&q);
                if c < best_cost {
                    best_cost = c;
                    best = q;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    best
}
