//! A human body for the built-in demos: joint angles to 41 marker positions (a full-body marker
//! set like the paper's VICON recordings), Y up, metres.

use glam::{DMat3, DVec3};

/// Segment lengths of an adult of about 1.75 m.
#[derive(Debug, Clone, Copy)]
pub struct Body {
    pub pelvis_half_width: f64,
    pub thigh: f64,
    pub shank: f64,
    pub foot: f64,
    pub ankle_height: f64,
    pub torso: f64,
    pub neck: f64,
    pub head: f64,
    pub shoulder_half_width: f64,
    pub upper_arm: f64,
    pub forearm: f64,
    pub hand: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self {
            pelvis_half_width: 0.12,
            thigh: 0.44,
            shank: 0.43,
            foot: 0.2,
            ankle_height: 0.08,
            torso: 0.48,
            neck: 0.1,
            head: 0.22,
            shoulder_half_width: 0.19,
            upper_arm: 0.3,
            forearm: 0.27,
            hand: 0.09,
        }
    }
}

/// Angles of one side's limbs, radians.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limb {
    /// Forward swing of the thigh / upper arm (flexion).
    pub flexion: f64,
    /// Sideways lift away from the body (abduction).
    pub abduction: f64,
    /// Rotation of the upper arm about its own axis (moves the forearm in or out).
    pub twist: f64,
    /// Bend of the knee / elbow (positive flexes).
    pub bend: f64,
    /// Ankle / wrist flexion.
    pub distal: f64,
}

/// A whole-body pose.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pose {
    /// Pelvis centre, world.
    pub pelvis: DVec3,
    /// Heading about +Y (0 faces +X).
    pub heading: f64,
    /// Forward lean of the trunk.
    pub lean: f64,
    /// Sideways tilt of the trunk.
    pub tilt: f64,
    /// Rotation of the shoulders against the pelvis about the spine.
    pub twist: f64,
    /// Head nod (positive looks down).
    pub nod: f64,
    pub left_leg: Limb,
    pub right_leg: Limb,
    pub left_arm: Limb,
    pub right_arm: Limb,
}

impl Pose {
    /// Standing at `position` (pelvis over the floor point) facing `heading`, with both arms
    /// and both legs in the given angles.
    pub fn standing(body: &Body, position: DVec3, heading: f64, arm: Limb, leg: Limb) -> Self {
        Self {
            pelvis: DVec3::new(position.x, body.standing_pelvis_height() - 0.01, position.z),
            heading,
            left_leg: leg,
            right_leg: leg,
            left_arm: arm,
            right_arm: arm,
            ..Self::default()
        }
    }
}

/// The 41 marker names, in output order.
pub const MARKERS: [&str; 41] = [
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "RSHO", "LUPA",
    "RUPA", "LELB", "RELB", "LFRM", "RFRM", "LWRA", "RWRA", "LWRB", "RWRB", "LFIN", "RFIN", "LASI",
    "RASI", "LPSI", "RPSI", "LTHI", "RTHI", "LKNE", "RKNE", "LTIB", "RTIB", "LANK", "RANK", "LHEE",
    "RHEE", "LTOE", "RTOE", "LMT5", "RMT5",
];

/// Stick-figure edges between [`MARKERS`] (the Plug-in Gait connections).
pub fn edges() -> Vec<[usize; 2]> {
    let names: Vec<String> = MARKERS.iter().map(|m| m.to_string()).collect();
    crate::motion::marker_edges(&names)
}

fn rot_x(a: f64) -> DMat3 {
    DMat3::from_rotation_x(a)
}
fn rot_y(a: f64) -> DMat3 {
    DMat3::from_rotation_y(a)
}
fn rot_z(a: f64) -> DMat3 {
    DMat3::from_rotation_z(a)
}

impl Body {
    /// The 41 marker positions of a pose, in [`MARKERS`] order.
    ///
    /// Body frame: +X forward, +Y up, +Z to the right. Limbs hang along −Y; flexion turns a limb
    /// forward (about +Z for the side's frame), abduction outwards.
    pub fn markers(&self, pose: &Pose) -> [DVec3; 41] {
        let world = rot_y(-pose.heading);
        let pelvis_frame = world;
        let trunk_frame = world * rot_y(-pose.twist) * rot_z(-pose.lean) * rot_x(pose.tilt);
        let at = |frame: DMat3, origin: DVec3, local: DVec3| origin + frame * local;
        let p = pose.pelvis;
        // Pelvis markers.
        let hw = self.pelvis_half_width;
        let lasi = at(pelvis_frame, p, DVec3::new(0.08, 0.05, -hw));
        let rasi = at(pelvis_frame, p, DVec3::new(0.08, 0.05, hw));
        let lpsi = at(pelvis_frame, p, DVec3::new(-0.09, 0.07, -0.05));
        let rpsi = at(pelvis_frame, p, DVec3::new(-0.09, 0.07, 0.05));
        // Trunk and head.
        let neck_base = at(trunk_frame, p, DVec3::new(0.0, self.torso, 0.0));
        let c7 = at(trunk_frame, neck_base, DVec3::new(-0.06, 0.0, 0.0));
        let t10 = at(trunk_frame, p, DVec3::new(-0.1, 0.25, 0.0));
        let clav = at(trunk_frame, neck_base, DVec3::new(0.07, -0.03, 0.0));
        let strn = at(trunk_frame, p, DVec3::new(0.1, 0.3, 0.0));
        let rbak = at(trunk_frame, p, DVec3::new(-0.1, 0.32, 0.09));
        let head_frame = trunk_frame * rot_z(-pose.nod);
        let head_centre = at(
            head_frame,
            neck_base,
            DVec3::new(0.02, self.neck + 0.1, 0.0),
        );
        let lfhd = at(head_frame, head_centre, DVec3::new(0.09, 0.04, -0.06));
        let rfhd = at(head_frame, head_centre, DVec3::new(0.09, 0.04, 0.06));
        let lbhd = at(head_frame, head_centre, DVec3::new(-0.09, 0.05, -0.06));
        let rbhd = at(head_frame, head_centre, DVec3::new(-0.09, 0.05, 0.06));
        // Arms: side = -1 left, +1 right.
        let arm = |limb: &Limb, side: f64| {
            let shoulder = at(
                trunk_frame,
                neck_base,
                DVec3::new(0.0, -0.04, side * self.shoulder_half_width),
            );
            let upper = trunk_frame
                * rot_z(limb.flexion)
                * rot_x(-side * limb.abduction)
                * rot_y(-side * limb.twist);
            let elbow = at(upper, shoulder, DVec3::new(0.0, -self.upper_arm, 0.0));
            let fore = upper * rot_z(limb.bend);
            let wrist = at(fore, elbow, DVec3::new(0.0, -self.forearm, 0.0));
            let hand_frame = fore * rot_z(limb.distal);
            let fin = at(hand_frame, wrist, DVec3::new(0.0, -self.hand, 0.0));
            [
                shoulder,
                at(upper, shoulder, DVec3::new(0.0, -0.15, side * 0.05)),
                at(upper, elbow, DVec3::new(0.0, 0.0, side * 0.04)),
                at(fore, elbow, DVec3::new(0.0, -0.13, side * 0.04)),
                at(fore, wrist, DVec3::new(0.02, 0.0, side * 0.02)),
                at(fore, wrist, DVec3::new(-0.02, 0.0, -side * 0.02)),
                fin,
            ]
        };
        let leg = |limb: &Limb, side: f64| {
            let hip = at(pelvis_frame, p, DVec3::new(0.0, -0.05, side * hw * 0.75));
            let thigh = pelvis_frame * rot_z(limb.flexion) * rot_x(-side * limb.abduction);
            let knee = at(thigh, hip, DVec3::new(0.0, -self.thigh, 0.0));
            let shank = thigh * rot_z(-limb.bend);
            let ankle = at(shank, knee, DVec3::new(0.0, -self.shank, 0.0));
            let foot = shank * rot_z(limb.distal);
            let heel = at(
                foot,
                ankle,
                DVec3::new(-0.05, -self.ankle_height * 0.6, 0.0),
            );
            let toe = at(
                foot,
                ankle,
                DVec3::new(self.foot - 0.05, -self.ankle_height, 0.0),
            );
            [
                at(thigh, hip, DVec3::new(0.0, -0.25, side * 0.07)),
                at(thigh, knee, DVec3::new(0.0, 0.0, side * 0.05)),
                at(shank, knee, DVec3::new(0.0, -0.22, side * 0.05)),
                at(shank, ankle, DVec3::new(0.0, 0.0, side * 0.04)),
                heel,
                toe,
                at(
                    foot,
                    ankle,
                    DVec3::new(self.foot - 0.1, -self.ankle_height, side * 0.04),
                ),
            ]
        };
        let la = arm(&pose.left_arm, -1.0);
        let ra = arm(&pose.right_arm, 1.0);
        let ll = leg(&pose.left_leg, -1.0);
        let rl = leg(&pose.right_leg, 1.0);
        [
            lfhd, rfhd, lbhd, rbhd, c7, t10, clav, strn, rbak, la[0], ra[0], la[1], ra[1], la[2],
            ra[2], la[3], ra[3], la[4], ra[4], la[5], ra[5], la[6], ra[6], lasi, rasi, lpsi, rpsi,
            ll[0], rl[0], ll[1], rl[1], ll[2], rl[2], ll[3], rl[3], ll[4], rl[4], ll[5], rl[5],
            ll[6], rl[6],
        ]
    }

    /// Height of the pelvis above the floor for straight legs (ankle height included).
    pub fn standing_pelvis_height(&self) -> f64 {
        0.05 + self.thigh + self.shank + self.ankle_height
    }
}

/// Linear blend of two poses (angles and positions), for transitions between movements.
pub fn mix(a: &Pose, b: &Pose, t: f64) -> Pose {
    let l = |x: f64, y: f64| x + t * (y - x);
    let limb = |x: &Limb, y: &Limb| Limb {
        flexion: l(x.flexion, y.flexion),
        abduction: l(x.abduction, y.abduction),
        twist: l(x.twist, y.twist),
        bend: l(x.bend, y.bend),
        distal: l(x.distal, y.distal),
    };
    Pose {
        pelvis: a.pelvis.lerp(b.pelvis, t),
        heading: l(a.heading, b.heading),
        lean: l(a.lean, b.lean),
        tilt: l(a.tilt, b.tilt),
        twist: l(a.twist, b.twist),
        nod: l(a.nod, b.nod),
        left_leg: limb(&a.left_leg, &b.left_leg),
        right_leg: limb(&a.right_leg, &b.right_leg),
        left_arm: limb(&a.left_arm, &b.left_arm),
        right_arm: limb(&a.right_arm, &b.right_arm),
    }
}

/// Minimum-jerk progress 0 → 1 (the profile of human point-to-point movements).
pub fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}
