//! Imitation on the PA-10 (section 5.2): a synthesised pen path (and, where recorded, the
//! writer's shoulders and elbow) mapped onto a 7-DOF arm that reproduces the end-effector path
//! exactly and the arm posture as far as its kinematics allow.
//!
//! - [`arm`]: DH kinematics, Jacobian, limits (`../shared/docs/pa10.md`).
//! - [`mapping`]: coordinate systems, eqs. 10-13.
//! - [`posture`]: posture specifiers and the initial posture, eqs. 14-17.
//! - [`execution`]: task execution, eqs. 18-19.

pub mod arm;
pub mod execution;
pub mod mapping;
pub mod posture;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use arm::{Arm, Joints, JOINTS};
use mapping::{map_path, DrawingPlane, MappingError};
use posture::{default_posture, fit_elbow, plane_normal, robot_elbow_normal, robot_hand_normal};

/// Retargeting settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RetargetParams {
    /// α of eq. 18: weight of joint motion against posture imitation.
    pub alpha: f64,
    pub plane: DrawingPlane,
    pub arm: Arm,
    /// The robot's virtual left shoulder (Fig. 14), base frame.
    pub virtual_left_shoulder: [f64; 3],
    /// The recording's up axis (`UpAxis::vector`), which tells the page's up and the side it
    /// is seen from ([`crate::features::page_axes`]): +y for pen data, whose y is the page's.
    #[serde(default = "default_source_up")]
    pub source_up: [f64; 3],
}

fn default_source_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

impl Default for RetargetParams {
    fn default() -> Self {
        Self {
            alpha: 0.01,
            plane: DrawingPlane::default(),
            arm: Arm::default(),
            virtual_left_shoulder: [0.0, 0.35, 0.315],
            source_up: default_source_up(),
        }
    }
}

/// The writer's arm markers per sample, in the prototype space (same frames as the pen path).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmMarkers {
    pub left_shoulder: Vec<DVec3>,
    pub right_shoulder: Vec<DVec3>,
    pub elbow: Vec<DVec3>,
    /// A hand or wrist marker, for eq. 15 (optional).
    pub hand: Option<Vec<DVec3>>,
}

/// A target the arm could not reach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Unreachable {
    pub sample: usize,
    pub distance_m: f64,
}

/// Ways retargeting can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetargetError {
    #[error(transparent)]
    Mapping(#[from] MappingError),
    #[error("α = {alpha} must be a finite number > 0")]
    BadAlpha { alpha: f64 },
    #[error("arm markers have {found} samples for a path of {expected}")]
    MarkerCount { expected: usize, found: usize },
}

/// The joint trajectory and the Fig. 16 series.
#[derive(Debug, Clone, PartialEq)]
pub struct Retargeting {
    pub joints: Vec<Joints>,
    /// ζ*(t_i), base frame.
    pub targets: Vec<DVec3>,
    /// ||q(t_i) − q(t_{i−1})|| (0 for the first sample).
    pub joint_velocity: Vec<f64>,
    /// ||e_d − e_r||.
    pub elbow_error: Vec<f64>,
    /// |P_r(q(t_i)) − ζ*(t_i)|.
    pub position_error_m: Vec<f64>,
    pub unreachable: Vec<Unreachable>,
    pub limits_ok: bool,
    /// True when the input had no arm markers and the arm started from the default posture.
    pub default_posture: bool,
    /// True when eq. 17 ran (a hand marker was given).
    pub hand_posture_fitted: bool,
    pub scale: f64,
    /// The start posture: eq. 18 at the first sample solved to convergence.
    pub start: StartPosture,
}

/// How the start posture was found (eq. 18 at t_1, [`execution::settle`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StartPosture {
    /// ||e_d − e_r||² of eq. 16's posture (or the default posture) on ζ*(t_1), before settling.
    pub cost_before: f64,
    /// ||e_d − e_r||² where it settled: eq. 18's cost at the first sample.
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
}

impl std::fmt::Display for StartPosture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "eq. 18 cost |e_d − e_r|² {:.2e} at the first sample ({:.2e} before settling, {} steps{})",
            self.cost,
            self.cost_before,
            self.iterations,
            if self.converged { "" } else { ", not converged" }
        )
    }
}

/// The proximal weight of the settling steps: the fixed point does not depend on it, and a
/// small one converges in few steps.
const SETTLE_ALPHA: f64 = 0.01;

/// Retargets a pen path (prototype space, metres) onto the arm.
pub fn retarget(
    pen: &[DVec3],
    markers: Option<&ArmMarkers>,
    params: &RetargetParams,
) -> Result<Retargeting, RetargetError> {
    if !(params.alpha.is_finite() && params.alpha > 0.0) {
        return Err(RetargetError::BadAlpha {
            alpha: params.alpha,
        });
    }
    if let Some(m) = markers {
        for len in [m.left_shoulder.len(), m.right_shoulder.len(), m.elbow.len()] {
            if len != pen.len() {
                return Err(RetargetError::MarkerCount {
                    expected: pen.len(),
                    found: len,
                });
            }
        }
    }
    let arm = &params.arm;
    let (mapping, targets) = map_path(pen, DVec3::from_array(params.source_up), &params.plane)?;
    let p = targets[0];
    let left = DVec3::from_array(params.virtual_left_shoulder);
    // Posture specifiers e_d(t_i) in the task space (eq. 14, reference point ζ*(t1)).
    let e_d: Vec<DVec3> = match markers {
        Some(m) => (0..pen.len())
            .map(|i| {
                plane_normal(
                    mapping.apply(m.left_shoulder[i]),
                    mapping.apply(m.elbow[i]),
                    p,
                )
                .unwrap_or(DVec3::Z)
            })
            .collect(),
        None => vec![robot_elbow_normal(arm, &default_posture(), left, p); pen.len()],
    };
    // Initial posture: eq. 16 for joints 1-2, then the flange onto ζ*(t1) with the others and,
    // with a hand marker, eq. 17.
    let mut q0 = default_posture();
    if markers.is_some() {
        q0 = fit_elbow(arm, e_d[0], left, p, p, &q0);
    }
    let mut elbow_fixed = [false; JOINTS];
    elbow_fixed[0] = markers.is_some();
    elbow_fixed[1] = markers.is_some();
    let mut hand_posture_fitted = false;
    let f_d = markers.and_then(|m| {
        let hand = m.hand.as_ref()?;
        plane_normal(
            mapping.apply(m.right_shoulder[0]),
            mapping.apply(hand[0]),
            p,
        )
    });
    let place = |q: &mut Joints| execution::project(arm, q, p, &elbow_fixed);
    place(&mut q0);
    if let Some(f_d) = f_d {
        hand_posture_fitted = true;
        let cost =
            |q: &Joints| robot_hand_normal(arm, q, p).map_or(4.0, |f| (f - f_d).length_squared());
        let mut best = q0;
        let mut best_cost = cost(&best);
        let mut step = 0.5;
        while step > 1e-4 {
            let mut improved = false;
            for j in [2usize, 4] {
                for sign in [-1.0, 1.0] {
                    let mut q = best;
                    q[j] += sign * step;
                    place(&mut q);
                    let c = cost(&q);
                    if c < best_cost && (arm.end_effector(&q) - p).length() < 1e-9 {
                        best = q;
                        best_cost = c;
                        improved = true;
                    }
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        q0 = best;
    }
    // Eq. 18 at the first sample solved to convergence, so that tracking starts at its optimum.
    let first = execution::StepProblem {
        target: targets[0],
        e_d: e_d[0],
        left_shoulder: left,
        p,
        alpha: params.alpha.min(SETTLE_ALPHA),
    };
    let settled = execution::settle(arm, &q0, &first);
    q0 = settled.q;
    let start = StartPosture {
        cost_before: settled.cost_before,
        cost: settled.cost,
        iterations: settled.iterations,
        converged: settled.converged,
    };
    // Task execution, eqs. 18-19.
    let n = targets.len();
    let mut joints = Vec::with_capacity(n);
    let mut joint_velocity = Vec::with_capacity(n);
    let mut elbow_error = Vec::with_capacity(n);
    let mut position_error_m = Vec::with_capacity(n);
    let mut unreachable = Vec::new();
    let mut previous = q0;
    for (i, target) in targets.iter().enumerate() {
        let problem = execution::StepProblem {
            target: *target,
            e_d: e_d[i],
            left_shoulder: left,
            p,
            alpha: params.alpha,
        };
        let result = execution::step(arm, &previous, &problem);
        if result.position_error_m > 1e-6 {
            unreachable.push(Unreachable {
                sample: i,
                distance_m: result.position_error_m,
            });
        }
        let velocity = if i == 0 {
            0.0
        } else {
            distance(&result.q, &previous)
        };
        joint_velocity.push(velocity);
        elbow_error.push((robot_elbow_normal(arm, &result.q, left, p) - e_d[i]).length());
        position_error_m.push(result.position_error_m);
        joints.push(result.q);
        previous = result.q;
    }
    let limits_ok = joints.iter().all(|q| arm.within_limits(q));
    Ok(Retargeting {
        joints,
        targets,
        joint_velocity,
        elbow_error,
        position_error_m,
        unreachable,
        limits_ok,
        default_posture: markers.is_none(),
        hand_posture_fitted,
        scale: mapping.scale,
        start,
    })
}

fn distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}
