//! Demo (b) of section 4: the kata "Heian Shodan" at the paper's scale: its 20 techniques (turns,
//! down blocks, lunge punches, a hammer fist, rising blocks, knife-hand blocks) by seven
//! generated karatekas of the belt levels from white to black, 25-35 s each, numbered 1-7 in
//! the order of skill ([`heian_shodan`], [`BELTS`]); and a short kata of its first six
//! techniques at three skill levels ([`kata_sequence`]). Experts move faster with deeper stances,
//! longer steps, full extension and short pauses; beginners are slower, shallower and hesitate.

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
    /// Tettsui-uchi: the fist swung down from above the head, in place.
    HammerFist,
    /// Shuto-uke: the open hand cutting out in front, the other hand at the solar plexus.
    KnifeHand,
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
        Technique::HammerFist => (
            limb(2.6, 0.6, 1.0),
            limb(1.2, 0.7, 0.3 + skill.extension_bend),
            hikite,
        ),
        Technique::KnifeHand => (
            limb(0.3, -0.5, 2.2),
            limb(1.0, 0.55, 0.9 + skill.extension_bend),
            limb(0.7, -0.35, 2.0),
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
                Technique::HammerFist => "hammer fist",
                Technique::KnifeHand => "knife-hand block",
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
                // The hammer fist is struck in place; the knife-hand blocks step in a shorter
                // back stance.
                let reach = match technique {
                    Technique::HammerFist => 0.0,
                    Technique::KnifeHand => 0.7,
                    _ => 1.0,
                };
                let step = reach * skill.step_m * progress;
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

/// A belt level of [`heian_shodan`]: its number in the order of skill (1: white belt, 7: black
/// belt) and its name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Belt {
    pub level: u8,
    pub name: &'static str,
}

/// The seven karatekas, in the order of skill.
pub const BELTS: [Belt; 7] = [
    Belt {
        level: 1,
        name: "white",
    },
    Belt {
        level: 2,
        name: "yellow",
    },
    Belt {
        level: 3,
        name: "orange",
    },
    Belt {
        level: 4,
        name: "green",
    },
    Belt {
        level: 5,
        name: "blue",
    },
    Belt {
        level: 6,
        name: "brown",
    },
    Belt {
        level: 7,
        name: "black",
    },
];

/// The first karateka of [`BELTS`]: 1.7 s a technique, 34 s for the kata.
const WHITE_BELT: Skill = Skill {
    name: "white",
    technique_s: 1.08,
    pause_s: 0.62,
    stance_depth_m: 0.04,
    step_m: 0.5,
    extension_bend: 0.4,
    onset: 1.35,
};

/// The last: 1.28 s a technique, 25.6 s for the kata.
const BLACK_BELT: Skill = Skill {
    name: "black",
    technique_s: 0.82,
    pause_s: 0.46,
    stance_depth_m: 0.13,
    step_m: 0.8,
    extension_bend: 0.05,
    onset: 0.85,
};

/// The karateka of belt level `level` (1-7; in between and beyond interpolate).
pub fn belt_skill(level: f64) -> Skill {
    let mut skill = WHITE_BELT.towards(&BLACK_BELT, (level - 1.0) / 6.0);
    skill.name = BELTS
        .iter()
        .find(|b| f64::from(b.level) == level)
        .map_or("in between", |b| b.name);
    skill
}

/// Each karateka's build: a little taller and broader with each of the seven, so that no two
/// share a body (1.66-1.84 m).
fn karateka_body(level: f64) -> Body {
    let scale = 0.95 + 0.0167 * (level - 1.0);
    let b = Body::default();
    Body {
        pelvis_half_width: b.pelvis_half_width * scale,
        thigh: b.thigh * scale,
        shank: b.shank * scale,
        foot: b.foot * scale,
        ankle_height: b.ankle_height,
        torso: b.torso * scale,
        neck: b.neck * scale,
        head: b.head * scale,
        shoulder_half_width: b.shoulder_half_width * (0.9 + 0.03 * (level - 1.0)),
        upper_arm: b.upper_arm * scale,
        forearm: b.forearm * scale,
        hand: b.hand * scale,
    }
}

/// The 20 techniques of Heian Shodan: (technique, turn before it, with the right side).
const HEIAN_SHODAN: [(Technique, f64, bool); 20] = [
    (Technique::DownBlock, -PI / 2.0, false),
    (Technique::Punch, 0.0, true),
    (Technique::DownBlock, PI, true),
    (Technique::HammerFist, 0.0, true),
    (Technique::Punch, 0.0, false),
    (Technique::DownBlock, -PI / 2.0, false),
    (Technique::RisingBlock, 0.0, true),
    (Technique::RisingBlock, 0.0, false),
    (Technique::RisingBlock, 0.0, true),
    (Technique::DownBlock, -1.5 * PI, false),
    (Technique::Punch, 0.0, true),
    (Technique::DownBlock, PI, true),
    (Technique::Punch, 0.0, false),
    (Technique::DownBlock, -PI / 2.0, false),
    (Technique::Punch, 0.0, true),
    (Technique::Punch, 0.0, false),
    (Technique::Punch, 0.0, true),
    (Technique::KnifeHand, -1.5 * PI, false),
    (Technique::KnifeHand, PI / 4.0, true),
    (Technique::KnifeHand, 0.75 * PI, true),
];

/// Heian Shodan by the karateka of belt level `level` (1-7, see [`BELTS`]; other values give
/// karatekas in between or beyond) at 120 Hz: the motion (`kata_L<level>_<belt>`) and its 20
/// techniques' frame ranges.
pub fn heian_shodan(level: f64) -> Result<Built, MotionError> {
    let skill = belt_skill(level);
    let body = karateka_body(level);
    let makers = HEIAN_SHODAN
        .iter()
        .map(|&(t, turn, right)| technique(t, turn, right, skill, body))
        .collect();
    let name = if skill.name == "in between" {
        format!("kata_L{level:.2}")
    } else {
        format!("kata_L{level}_{}", skill.name)
    };
    build(&name, &body, makers, 120.0, 0.2)
}
