//! Demo (b) of section 4: a short kata (turns, down blocks, lunge punches, a rising block, as in
//! "Heian Shodan") at three skill levels. Experts move faster with deeper stances, longer steps,
//! full extension and short pauses; beginners are slower, shallower and hesitate.

use std::f64::consts::PI;

use glam::DVec3;

use super::body::{min_jerk, Body, Limb, Pose};
use super::sequence::{build, Built, Movement, MovementMaker, Start};
use crate::motion::MotionError;

/// A skill level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skill {
    pub name: &'static str,
    pub technique_s: f64,
    pub pause_s: f64,
    pub stance_depth_m: f64,
    pub step_m: f64,
    /// Residual elbow bend at full extension.
    pub extension_bend: f64,
    /// > 1 starts slowly (hesitation), < 1 explodes.
    pub onset: f64,
}

pub const BEGINNER: Skill = Skill {
    name: "beginner",
    technique_s: 1.05,
    pause_s: 0.6,
    stance_depth_m: 0.04,
    step_m: 0.5,
    extension_bend: 0.4,
    onset: 1.35,
};
pub const INTERMEDIATE: Skill = Skill {
    name: "intermediate",
    technique_s: 0.8,
    pause_s: 0.4,
    stance_depth_m: 0.08,
    step_m: 0.65,
    extension_bend: 0.2,
    onset: 1.1,
};
pub const EXPERT: Skill = Skill {
    name: "expert",
    technique_s: 0.6,
    pause_s: 0.25,
    stance_depth_m: 0.13,
    step_m: 0.8,
    extension_bend: 0.05,
    onset: 0.85,
};

impl Skill {
    /// The karateka `t` of the way from `self` to `other` (0: self, 1: other), every parameter
    /// interpolated linearly: skill levels in between, or beyond for t outside [0, 1].
    pub fn towards(&self, other: &Skill, t: f64) -> Skill {
        let m = |x: f64, y: f64| x + t * (y - x);
        Skill {
            name: "in between",
            technique_s: m(self.technique_s, other.technique_s),
            pause_s: m(self.pause_s, other.pause_s),
            stance_depth_m: m(self.stance_depth_m, other.stance_depth_m),
            step_m: m(self.step_m, other.step_m),
            extension_bend: m(self.extension_bend, other.extension_bend),
            onset: m(self.onset, other.onset),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Technique {
    DownBlock,
    Punch,
    RisingBlock,
}

/// The striking arm's (preparation, final) angles and the other arm's final angles.
fn arm_targets(t: Technique, skill: &Skill) -> (Limb, Limb, Limb) {
    let limb = |flexion, abduction, bend| Limb {
        flexion,
        abduction,
        twist: 0.0,
        bend,
        distal: 0.0,
    };
    let hikite = limb(-0.45, 0.1, 1.9);
    match t {
        Technique::DownBlock => (
            limb(1.3, -0.2, 2.3),
            limb(0.55, 0.45, skill.extension_bend),
            hikite,
        ),
        Technique::Punch => (
            limb(-0.45, 0.1, 1.9),
            limb(1.55, 0.0, skill.extension_bend),
            hikite,
        ),
        Technique::RisingBlock => (
            limb(0.9, -0.3, 1.6),
            limb(2.4, 0.25, 1.2 + skill.extension_bend),
            hikite,
        ),
    }
}

fn ready(body: &Body, start: Start) -> Pose {
    let arm = Limb {
        flexion: 0.15,
        abduction: 0.15,
        bend: 0.5,
        ..Limb::default()
    };
    let leg = Limb {
        abduction: 0.08,
        ..Limb::default()
    };
    Pose::standing(body, start.position, start.heading, arm, leg)
}

/// Turn by `turn` (radians, positive to the right), step forward with the `right` or left leg
/// into a front stance and perform `technique` with the same side's arm.
fn technique(
    technique: Technique,
    turn: f64,
    right: bool,
    skill: Skill,
    body: Body,
) -> MovementMaker {
    Box::new(move |start: Start| {
        let duration_s = skill.technique_s + skill.pause_s;
        Movement {
            name: match technique {
                Technique::DownBlock => "down block",
                Technique::Punch => "lunge punch",
                Technique::RisingBlock => "rising block",
            },
            duration_s,
            pose: Box::new(move |t| {
                let s = (t / skill.technique_s).clamp(0.0, 1.0);
                let progress = min_jerk(s.powf(skill.onset));
                // Arms: preparation in the first 40 %, then the strike.
                let (prep, fin, other) = arm_targets(technique, &skill);
                let base = ready(&body, start);
                let strike_arm = |a: &Limb| {
                    let p1 = min_jerk((s / 0.4).min(1.0));
                    let p2 = min_jerk(((s - 0.4) / 0.6).clamp(0.0, 1.0).powf(skill.onset));
                    let l = |x: f64, y: f64, z: f64| x + p1 * (y - x) + p2 * (z - y);
                    Limb {
                        flexion: l(a.flexion, prep.flexion, fin.flexion),
                        abduction: l(a.abduction, prep.abduction, fin.abduction),
                        twist: 0.0,
                        bend: l(a.bend, prep.bend, fin.bend),
                        distal: 0.0,
                    }
                };
                let pull = |a: &Limb| Limb {
                    flexion: a.flexion + progress * (other.flexion - a.flexion),
                    abduction: a.abduction + progress * (other.abduction - a.abduction),
                    twist: 0.0,
                    bend: a.bend + progress * (other.bend - a.bend),
                    distal: 0.0,
                };
                let heading = start.heading + turn * min_jerk((s / 0.6).min(1.0));
                let dir = DVec3::new(heading.cos(), 0.0, heading.sin());
                let step = skill.step_m * progress;
                let front = Limb {
                    flexion: 0.6 * progress + 0.3 * (PI * s).sin(),
                    abduction: 0.1,
                    twist: 0.0,
                    bend: 0.75 * progress + 0.5 * (PI * s).sin(),
                    distal: -0.1 * progress,
                };
                let back = Limb {
                    flexion: -0.35 * progress,
                    abduction: 0.1,
                    twist: 0.0,
                    bend: 0.05 + 0.1 * (PI * s).sin(),
                    distal: 0.2 * progress,
                };
                let mut pose = base;
                pose.heading = heading;
                pose.pelvis = DVec3::new(start.position.x, 0.0, start.position.z)
                    + dir * step
                    + DVec3::Y
                        * (body.standing_pelvis_height()
                            - 0.01
                            - skill.stance_depth_m * progress
                            - 0.02 * (PI * s).sin());
                pose.twist = if right { 1.0 } else { -1.0 } * 0.25 * (PI * s).sin();
                pose.lean = 0.05 * progress;
                if right {
                    pose.right_leg = front;
                    pose.left_leg = back;
                    pose.right_arm = strike_arm(&base.right_arm);
                    pose.left_arm = pull(&base.left_arm);
                } else {
                    pose.left_leg = front;
                    pose.right_leg = back;
                    pose.left_arm = strike_arm(&base.left_arm);
                    pose.right_arm = pull(&base.right_arm);
                }
                pose
            }),
        }
    })
}

/// Six techniques at 120 Hz: the motion and the techniques' frame ranges.
pub fn kata_sequence(skill: Skill) -> Result<Built, MotionError> {
    let body = Body::default();
    let makers = vec![
        technique(Technique::DownBlock, -PI / 2.0, false, skill, body),
        technique(Technique::Punch, 0.0, true, skill, body),
        technique(Technique::DownBlock, PI, true, skill, body),
        technique(Technique::Punch, 0.0, false, skill, body),
        technique(Technique::DownBlock, -PI / 2.0, false, skill, body),
        technique(Technique::RisingBlock, 0.0, true, skill, body),
    ];
    build(&format!("kata_{}", skill.name), &body, makers, 120.0, 0.2)
}
