//! Demo (a) of section 3: walking, waving, turning 180° and walking back, in three emotional
//! styles (sad, neutral, happy) that differ as the paper lists: head posture, arm swing, step
//! length, speed and body posture in the turn.

use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::body::{min_jerk, Body, Limb, Pose};
use super::sequence::{build, Built, Movement, MovementMaker, Start};
use crate::motion::MotionError;

/// An emotional walking style.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkStyle {
    pub name: &'static str,
    pub speed_mps: f64,
    pub stride_m: f64,
    pub arm_swing: f64,
    pub knee_swing: f64,
    pub bounce_m: f64,
    pub lean: f64,
    pub nod: f64,
    pub elbow: f64,
    pub wave_lift: f64,
    pub wave_amplitude: f64,
    pub wave_hz: f64,
    pub turn_s: f64,
}

pub const SAD: WalkStyle = WalkStyle {
    name: "sad",
    speed_mps: 0.75,
    stride_m: 1.0,
    arm_swing: 0.1,
    knee_swing: 0.85,
    bounce_m: 0.008,
    lean: 0.16,
    nod: 0.4,
    elbow: 0.12,
    wave_lift: 1.3,
    wave_amplitude: 0.25,
    wave_hz: 1.2,
    turn_s: 2.2,
};

pub const NEUTRAL: WalkStyle = WalkStyle {
    name: "neutral",
    speed_mps: 1.25,
    stride_m: 1.35,
    arm_swing: 0.32,
    knee_swing: 1.05,
    bounce_m: 0.02,
    lean: 0.04,
    nod: 0.1,
    elbow: 0.3,
    wave_lift: 2.2,
    wave_amplitude: 0.45,
    wave_hz: 1.8,
    turn_s: 1.6,
};

pub const HAPPY: WalkStyle = WalkStyle {
    name: "happy",
    speed_mps: 1.55,
    stride_m: 1.5,
    arm_swing: 0.6,
    knee_swing: 1.15,
    bounce_m: 0.035,
    lean: -0.03,
    nod: -0.08,
    elbow: 0.55,
    wave_lift: 2.7,
    wave_amplitude: 0.7,
    wave_hz: 2.4,
    turn_s: 1.2,
};

/// A periodic bump of width `w` (radians) centred on `c`.
fn bump(phi: f64, c: f64, w: f64) -> f64 {
    let d = (phi - c + PI).rem_euclid(TAU) - PI;
    (-(d / w).powi(2)).exp()
}

/// Leg angles at gait phase φ (0 = this leg's heel strike).
fn gait_leg(phi: f64, style: &WalkStyle) -> Limb {
    Limb {
        flexion: 0.4 * (style.stride_m / 1.35) * phi.cos() + 0.05,
        abduction: 0.03,
        twist: 0.0,
        bend: 0.25 * bump(phi, 0.12 * TAU, 0.5) + style.knee_swing * bump(phi, 0.72 * TAU, 0.55),
        distal: 0.15 * bump(phi, 0.6 * TAU, 0.4) - 0.1 * bump(phi, 0.05 * TAU, 0.3),
    }
}

fn standing(style: &WalkStyle, body: &Body, start: Start) -> Pose {
    let arm = Limb {
        flexion: 0.05,
        abduction: 0.08,
        twist: 0.0,
        bend: style.elbow,
        distal: 0.0,
    };
    let leg = Limb {
        flexion: 0.02,
        abduction: 0.04,
        ..Limb::default()
    };
    Pose {
        lean: style.lean,
        nod: style.nod,
        ..Pose::standing(body, start.position, start.heading, arm, leg)
    }
}

fn walk(style: WalkStyle, body: Body, strides: f64, name: &'static str) -> MovementMaker {
    Box::new(move |start: Start| {
        let duration_s = strides * style.stride_m / style.speed_mps;
        let dir = DVec3::new(start.heading.cos(), 0.0, start.heading.sin());
        Movement {
            name,
            duration_s,
            pose: Box::new(move |t| {
                let distance = style.speed_mps * t;
                let phi = TAU * distance / style.stride_m;
                let arm = |p: f64| Limb {
                    flexion: -style.arm_swing * p.cos(),
                    abduction: 0.08,
                    twist: 0.0,
                    bend: style.elbow + 0.15 * style.arm_swing * (1.0 - p.cos()),
                    distal: 0.0,
                };
                let h = body.standing_pelvis_height() - 0.03 + style.bounce_m * (2.0 * phi).cos();
                Pose {
                    pelvis: DVec3::new(start.position.x, h, start.position.z) + dir * distance,
                    heading: start.heading,
                    lean: style.lean + 0.02 * (2.0 * phi).cos(),
                    tilt: 0.04 * phi.sin(),
                    twist: 0.08 * style.arm_swing * phi.sin(),
                    nod: style.nod,
                    right_leg: gait_leg(phi, &style),
                    left_leg: gait_leg(phi + PI, &style),
                    right_arm: arm(phi),
                    left_arm: arm(phi + PI),
                }
            }),
        }
    })
}

fn wave(style: WalkStyle, body: Body) -> MovementMaker {
    Box::new(move |start: Start| {
        let (raise, hold, lower) = (0.6, 1.6, 0.6);
        Movement {
            name: "wave",
            duration_s: raise + hold + lower,
            pose: Box::new(move |t| {
                let mut pose = standing(&style, &body, start);
                let up = if t < raise {
                    min_jerk(t / raise)
                } else if t < raise + hold {
                    1.0
                } else {
                    1.0 - min_jerk((t - raise - hold) / lower)
                };
                let waving = if t > raise && t < raise + hold {
                    let s = (t - raise) / hold;
                    (TAU * style.wave_hz * (t - raise)).sin() * (PI * s).sin().powf(0.5)
                } else {
                    0.0
                };
                pose.right_arm = Limb {
                    flexion: 0.3 * up,
                    abduction: 0.08 + style.wave_lift * 0.55 * up,
                    twist: -0.9 * up + style.wave_amplitude * waving,
                    bend: style.elbow + (1.9 - style.elbow) * up,
                    distal: 0.2 * waving,
                };
                pose.nod = style.nod * (1.0 - 0.6 * up);
                pose.tilt = -0.05 * up;
                pose
            }),
        }
    })
}

fn turn(style: WalkStyle, body: Body) -> MovementMaker {
    Box::new(move |start: Start| {
        let duration_s = style.turn_s;
        Movement {
            name: "turn",
            duration_s,
            pose: Box::new(move |t| {
                let s = t / duration_s;
                let mut pose = standing(&style, &body, start);
                pose.heading = start.heading + PI * min_jerk(s);
                // Three small steps on the spot while turning.
                let phi = TAU * 1.5 * s;
                let lift = |p: f64| (p.sin().max(0.0)) * (PI * s).sin();
                pose.right_leg.flexion += 0.35 * lift(phi);
                pose.right_leg.bend += 0.7 * lift(phi);
                pose.left_leg.flexion += 0.35 * lift(phi + PI);
                pose.left_leg.bend += 0.7 * lift(phi + PI);
                pose.twist = 0.25 * (PI * s).sin() * style.arm_swing.min(0.4) / 0.4;
                pose.lean = style.lean + 0.05 * (PI * s).sin();
                pose
            }),
        }
    })
}

/// Walk, wave, turn 180°, walk, at 120 Hz: the motion and its four primitives' frame ranges.
pub fn walking_sequence(style: WalkStyle) -> Result<Built, MotionError> {
    let body = Body::default();
    let makers = vec![
        walk(style, body, 3.0, "walk"),
        wave(style, body),
        turn(style, body),
        walk(style, body, 3.0, "walk back"),
    ];
    build(&format!("walk_{}", style.name), &body, makers, 120.0, 0.35)
}
