//! Task execution (section 5.2, eqs. 18-19): for every time step,
//! min ||e_d − e_r(q)||² + α ||q − q(t_{i−1})||² subject to P_r(q) = ζ*(t_i), joint limits held.
//!
//! Each step is a few Gauss-Newton iterations of the equality-constrained problem, solved in the
//! null space of the position Jacobian (footnote 9): the step Δq minimises the linearised cost
//! over {Δq : J Δq = ζ* − P_r(q)}, i.e. a particular solution plus the best motion in the null
//! space of J, found at once from the 10×10 KKT system. Joints that reach a limit are held there
//! and the rest solve again. A final projection puts the flange on ζ* to 1e-9 m where reachable.

use glam::DVec3;

use super::arm::{Arm, Joints, JOINTS};
use super::posture::plane_normal;

/// What one step needs besides the arm.
pub struct StepProblem {
    pub target: DVec3,
    pub e_d: DVec3,
    pub left_shoulder: DVec3,
    pub p: DVec3,
    pub alpha: f64,
}

/// Result of one step.
pub struct StepResult {
    pub q: Joints,
    pub position_error_m: f64,
}

/// e_r(q) and its Jacobian with respect to joints 1 and 2 (the only ones that move the elbow).
fn elbow_normal_and_jacobian(arm: &Arm, q: &Joints, problem: &StepProblem) -> (DVec3, [DVec3; 2]) {
    let normal = |q: &Joints| {
        plane_normal(problem.left_shoulder, arm.landmarks(q).elbow, problem.p).unwrap_or(DVec3::Z)
    };
    let e = normal(q);
    let h = 1e-7;
    let mut cols = [DVec3::ZERO; 2];
    for (j, col) in cols.iter_mut().enumerate() {
        let mut a = *q;
        let mut b = *q;
        a[j] += h;
        b[j] -= h;
        *col = (normal(&a) - normal(&b)) / (2.0 * h);
    }
    (e, cols)
}

/// One constrained Gauss-Newton step from `q` (joints in `frozen` held).
fn kkt_step(
    arm: &Arm,
    q: &Joints,
    previous: &Joints,
    problem: &StepProblem,
    frozen: &[bool; JOINTS],
) -> Option<Joints> {
    let (cols, pe) = arm.position_jacobian(q);
    let (e_r, je) = elbow_normal_and_jacobian(arm, q, problem);
    let residual = e_r - problem.e_d;
    // H = J_eᵀ J_e + α I, g = J_eᵀ (e_r − e_d) + α (q − q_prev), with J_e nonzero in columns 0, 1;
    // the step minimises ½ Δqᵀ H Δq + gᵀ Δq with J Δq = target − p_e. A frozen joint's row of H
    // is the identity's and its column of J zero: its step is 0.
    let mut h = nalgebra::SMatrix::<f64, JOINTS, JOINTS>::zeros();
    let mut minus_g = nalgebra::SVector::<f64, JOINTS>::zeros();
    let mut jacobian = nalgebra::SMatrix::<f64, 3, JOINTS>::zeros();
    for i in 0..JOINTS {
        if frozen[i] {
            h[(i, i)] = 1.0;
            continue;
        }
        h[(i, i)] = problem.alpha.max(1e-12);
        let mut g = problem.alpha * (q[i] - previous[i]);
        if i < 2 {
            for j in 0..2 {
                if !frozen[j] {
                    h[(i, j)] += je[i].dot(je[j]);
                }
            }
            g += je[i].dot(residual);
        }
        minus_g[i] = -g;
        for r in 0..3 {
            jacobian[(r, i)] = cols[i][r];
        }
    }
    let error = problem.target - pe;
    let error = nalgebra::Vector3::new(error.x, error.y, error.z);
    let x = crate::linalg::solve_kkt(h, &jacobian, &minus_g, &error, 1e-14)?;
    let mut out = *q;
    for i in 0..JOINTS {
        out[i] += x[i];
    }
    Some(out)
}

/// Moves the free joints (least-norm Newton steps, within the limits) until the flange is on
/// `target`; returns the distance left.
pub fn project(arm: &Arm, q: &mut Joints, target: DVec3, frozen: &[bool; JOINTS]) -> f64 {
    let limits = arm.limits();
    for _ in 0..20 {
        let (cols, pe) = arm.position_jacobian(q);
        let e = target - pe;
        if e.length() < 1e-10 {
            return e.length();
        }
        let mut jjt = [[0.0; 3]; 3];
        for (i, c) in cols.iter().enumerate() {
            if frozen[i] {
                continue;
            }
            for r in 0..3 {
                for k in 0..3 {
                    jjt[r][k] += c[r] * c[k];
                }
            }
        }
        let jjt =
            nalgebra::Matrix3::from_fn(|r, k| jjt[r][k]) + nalgebra::Matrix3::identity() * 1e-12;
        let Some(y) = jjt
            .cholesky()
            .map(|c| c.solve(&nalgebra::Vector3::new(e.x, e.y, e.z)))
        else {
            break;
        };
        let y = DVec3::new(y[0], y[1], y[2]);
        for (i, c) in cols.iter().enumerate() {
            if !frozen[i] {
                q[i] = (q[i] + c.dot(y)).clamp(-limits[i], limits[i]);
            }
        }
    }
    (target - arm.end_effector(q)).length()
}

/// Eqs. 18-19 for one time step, starting from the previous posture.
pub fn step(arm: &Arm, previous: &Joints, problem: &StepProblem) -> StepResult {
    let limits = arm.limits();
    let mut frozen = [false; JOINTS];
    let mut q = *previous;
    for _ in 0..4 {
        let Some(next) = kkt_step(arm, &q, previous, problem, &frozen) else {
            break;
        };
        let mut hit = false;
        for i in 0..JOINTS {
            if next[i].abs() > limits[i] && !frozen[i] {
                frozen[i] = true;
                hit = true;
            }
        }
        if hit {
            // Hold the joints at their limits and solve again.
            for i in 0..JOINTS {
                if frozen[i] {
                    q[i] = q[i].clamp(-limits[i], limits[i]);
                }
            }
            continue;
        }
        let change: f64 = next
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        q = next;
        if change < 1e-10 {
            break;
        }
    }
    for i in 0..JOINTS {
        q[i] = q[i].clamp(-limits[i], limits[i]);
    }
    let mut position_error_m = project(arm, &mut q, problem.target, &frozen);
    if position_error_m > 1e-6 && frozen.iter().any(|f| *f) {
        // Freeing the held joints may still reach the target within the limits.
        position_error_m = project(arm, &mut q, problem.target, &[false; JOINTS]);
    }
    StepResult {
        q,
        position_error_m,
    }
}

/// Where the start posture settled (eq. 18 at the first sample, solved to convergence).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    pub q: Joints,
    /// ||e_d − e_r||² of the posture before settling (eq. 16's, or the default posture).
    pub cost_before: f64,
    /// ||e_d − e_r||² after: eq. 18's cost at the first sample, whose α term is zero there.
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
    pub position_error_m: f64,
}

/// The largest joint change below which the start posture counts as settled (radians).
const SETTLE_TOLERANCE_RAD: f64 = 1e-9;
/// Proximal steps at most.
const SETTLE_ITERATIONS: usize = 400;

/// Eq. 18 at the first sample solved to convergence from `start`: steps of eq. 18 each taking the
/// posture before it as q(t_{i−1}) (proximal steps), until the posture stops moving. The fixed
/// point minimises ||e_d − e_r||² on the constraint P_r(q) = ζ*(t_1) near `start`, whatever α
/// is, so tracking then starts where the first sample's optimum is and the first steps do not
/// pull towards it.
pub fn settle(arm: &Arm, start: &Joints, problem: &StepProblem) -> Settled {
    let cost_of = |q: &Joints| {
        let e_r = plane_normal(problem.left_shoulder, arm.landmarks(q).elbow, problem.p)
            .unwrap_or(DVec3::Z);
        (e_r - problem.e_d).length_squared()
    };
    let cost_before = cost_of(start);
    let mut q = *start;
    let mut position_error_m = (problem.target - arm.end_effector(&q)).length();
    let mut iterations = 0;
    let mut converged = false;
    while iterations < SETTLE_ITERATIONS {
        iterations += 1;
        let result = step(arm, &q, problem);
        let change = result
            .q
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // A step that would leave the path or raise the cost ends the settling where it is.
        if result.position_error_m > 1e-6 || cost_of(&result.q) > cost_of(&q) + 1e-15 {
            converged = change < SETTLE_TOLERANCE_RAD;
            break;
        }
        q = result.q;
        position_error_m = result.position_error_m;
        if change < SETTLE_TOLERANCE_RAD {
            converged = true;
            break;
        }
    }
    Settled {
        q,
        cost_before,
        cost: cost_of(&q),
        iterations,
        converged,
        position_error_m,
    }
}
