//! A rigid result's feet where the position morph puts them. Blending joint rotations
//! ([`crate::rotation_blend`]) keeps bones rigid but not the feet's paths: the foot at the end
//! of blended hip, knee and ankle rotations is not the blend of the prototypes' feet, and it
//! dips below the floor or slides where every prototype's foot stands still. The position morph
//! (section 2.3's linear combination of the feet's own trajectories, eq. 7) has the feet's paths
//! right but stretches bones. So each leg is solved by two-bone IK and the ankle joint turned so
//! that the foot points where the position morph's foot (ankle to toes) does along the floor and
//! drops from ankle to toes as far as it does (not along its line: a blend of feet that point
//! different ways is shorter along the floor, and the prototypes' foot laid along it would
//! reach through the floor): bones keep their lengths, knees their bend, and the feet move as
//! the weighted prototypes' feet do, at their heights. Where the morph's foot is shorter or
//! longer along the floor than the skeleton's, the foot is slid along the floor so that the end
//! nearer its floor (the heel at a heel strike, the toes at a push-off; both in between) is
//! where the morph has it, so a foot on the floor is not pushed into it or dragged. Unit weights
//! change nothing (the two morphs agree).
//!
//! It works on the blended poses (local translations and rotations) before they become the
//! skeleton's channels, so a weight change pays for no extra conversion.

use glam::{DQuat, DVec3};

use super::ik;
use super::legs::Leg;
use crate::motion::{Skeleton, UpAxis};

/// Heights below this (metres) count as both feet's ends on their floors alike.
const ANCHOR_EPS_M: f64 = 0.002;

/// Point `p` of frame `f` of frame-major positions of `points` points (any unit).
fn at(positions: &[f64], points: usize, f: usize, p: usize) -> DVec3 {
    let i = (f * points + p) * 3;
    DVec3::new(positions[i], positions[i + 1], positions[i + 2])
}

/// Where each of a skeleton's points is: (its joint, whether it is the joint's end site).
fn point_joints(sk: &Skeleton) -> Vec<(usize, bool)> {
    let mut out = Vec::new();
    for (j, joint) in sk.joints.iter().enumerate() {
        out.push((j, false));
        if joint.end_site.is_some() {
            out.push((j, true));
        }
    }
    out
}

/// Point `p`'s position (file units) in a frame of world transforms.
fn point_in(sk: &Skeleton, joints: &[(usize, bool)], world: &[(DVec3, DQuat)], p: usize) -> DVec3 {
    let (j, end) = joints[p];
    match (end, sk.joints[j].end_site) {
        (true, Some(e)) => world[j].0 + world[j].1 * DVec3::from_array(e),
        _ => world[j].0,
    }
}

/// The mean of a leg's foot points other than the ankle, the way the foot points.
fn foot_tip(leg: &Leg, point: &dyn Fn(usize) -> DVec3) -> Option<DVec3> {
    let tips: Vec<DVec3> = leg
        .foot
        .iter()
        .filter(|&&p| p != leg.ankle)
        .map(|&p| point(p))
        .collect();
    (!tips.is_empty()).then(|| tips.iter().sum::<DVec3>() / tips.len() as f64)
}

/// The direction to lay a foot of `length` (metres) along the position morph's foot
/// `ankle_to_tip` (metres), `up` the up vector: the morph's heading along the floor and its
/// drop from ankle to toes, so that with the ankle where the morph has it the toes are at the
/// morph's height too. The morph's foot is a blend of the prototypes' feet: where they point
/// along the floor in different directions at the same moment (a walk to the left blended with
/// one to the right) it is shorter along the floor than each, and laid along its own line a
/// foot of the prototypes' length would point more steeply and go through the floor (1 cm,
/// issue "Walks in step"). `None` for a foot of no length.
fn foot_direction(ankle_to_tip: DVec3, length: f64, up: DVec3) -> Option<DVec3> {
    if length <= 0.0 || !length.is_finite() {
        return None;
    }
    let drop = ankle_to_tip.dot(up);
    let along_floor = ankle_to_tip - drop * up;
    let Some(heading) = along_floor.try_normalize() else {
        return ankle_to_tip.try_normalize();
    };
    let drop = drop.clamp(-length, length);
    let level = (length * length - drop * drop).max(0.0).sqrt();
    (heading * level + up * drop).try_normalize()
}

/// Turns the legs of `poses` (one per frame of `sk`'s hierarchy: local translations in file
/// units and rotations) so that each ankle and foot follow `morph` (the position morph of the
/// same frames, metres, the skeleton's point order, `up` the motion's up axis). Legs without
/// skeleton joints are left alone. Returns the largest move of an ankle, metres.
pub fn follow_poses(
    sk: &Skeleton,
    poses: &mut [Vec<(DVec3, DQuat)>],
    legs: &[Leg],
    up: UpAxis,
    morph: &[f64],
) -> f64 {
    let joints = point_joints(sk);
    let points = joints.len();
    let frames = poses.len();
    let unit = sk.metres_per_unit;
    if unit <= 0.0 || morph.len() != frames * points * 3 {
        return 0.0;
    }
    let up = UpAxis::vector(up);
    // Each leg's ankle and toe floor: their lowest heights in the morph.
    let lowest = |point: &dyn Fn(usize) -> Option<DVec3>| {
        (0..frames)
            .filter_map(|f| point(f).map(|x| x.dot(up)))
            .fold(f64::INFINITY, f64::min)
    };
    let floors: Vec<(f64, f64)> = legs
        .iter()
        .map(|leg| {
            (
                lowest(&|f| Some(at(morph, points, f, leg.ankle))),
                lowest(&|f| foot_tip(leg, &|p| at(morph, points, f, p))),
            )
        })
        .collect();
    let mut largest = 0.0f64;
    let mut bends: Vec<Option<DVec3>> = vec![None; legs.len()];
    for (f, pose) in poses.iter_mut().enumerate() {
        let world = sk.world_from_local(pose);
        for ((leg, bend), &(ankle_floor, tip_floor)) in legs.iter().zip(&mut bends).zip(&floors) {
            let Some([h, k, a]) = leg.joints else {
                continue;
            };
            let (hip, knee, ankle) = (world[h].0, world[k].0, world[a].0);
            *bend = ik::bend_direction(hip, knee, ankle).or(*bend);
            let morph_ankle = at(morph, points, f, leg.ankle);
            let tip = foot_tip(leg, &|p| point_in(sk, &joints, &world, p) * unit);
            let morph_tip = foot_tip(leg, &|p| at(morph, points, f, p));
            // The skeleton's foot (its tip, length and direction) laid along the morph's.
            let foot = tip.zip(morph_tip).and_then(|(tip, morph_tip)| {
                let length = (tip - ankle * unit).length();
                foot_direction(morph_tip - morph_ankle, length, up)
                    .map(|d| (tip, morph_tip, length, d))
            });
            // Anchored at its lower end.
            let target = match foot {
                Some((_, morph_tip, length, d)) => {
                    let heel_up = (morph_ankle.dot(up) - ankle_floor).max(0.0);
                    let toes_up = (morph_tip.dot(up) - tip_floor).max(0.0);
                    let toes_anchor = heel_up / (heel_up + toes_up + ANCHOR_EPS_M);
                    morph_ankle + toes_anchor * (morph_tip - length * d - morph_ankle)
                }
                None => morph_ankle,
            } / unit;
            let Some(solved) = bend.and_then(|b| ik::solve(hip, knee, ankle, target, b)) else {
                continue;
            };
            largest = largest.max(unit * (solved.ankle - ankle).length());
            let hip_rot = solved.thigh_rotation * world[h].1;
            let knee_rot = solved.shank_rotation * solved.thigh_rotation * world[k].1;
            // The foot turned to point where the position morph's does.
            let turn = foot
                .and_then(|(tip, _, _, d)| {
                    let own = (tip / unit - ankle).try_normalize()?;
                    Some(DQuat::from_rotation_arc(own, d))
                })
                .unwrap_or(DQuat::IDENTITY);
            let ankle_rot = turn * world[a].1;
            let parent_rot = sk.joints[h].parent.map_or(DQuat::IDENTITY, |p| world[p].1);
            pose[h].1 = (parent_rot.inverse() * hip_rot).normalize();
            pose[k].1 = (hip_rot.inverse() * knee_rot).normalize();
            pose[a].1 = (knee_rot.inverse() * ankle_rot).normalize();
        }
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two feet of 15 cm pitched 30° down that point 35° to either side of the heading: their
    /// mean is shorter along the floor than either, and a foot of 15 cm laid along that mean
    /// would point more steeply and reach 1 cm lower. The foot keeps the mean's drop instead.
    #[test]
    fn a_blended_foot_keeps_its_drop_to_the_toes() {
        let (length, pitch, turn) = (0.15f64, 30f64.to_radians(), 35f64.to_radians());
        let foot = |side: f64| {
            DVec3::new(
                length * pitch.cos() * (side * turn).sin(),
                -length * pitch.sin(),
                length * pitch.cos() * turn.cos(),
            )
        };
        let mean = (foot(1.0) + foot(-1.0)) / 2.0;
        let up = DVec3::Y;
        let along = foot_direction(mean, length, up).unwrap();
        assert!(
            (length * along.dot(up) - mean.dot(up)).abs() < 1e-12,
            "{along}"
        );
        assert!(along.x.abs() < 1e-12 && along.z > 0.0, "{along}");
        // Laid along the mean itself, the toes would be 1 cm lower.
        let steeper = length * mean.normalize().dot(up) - mean.dot(up);
        assert!(steeper < -0.009, "{steeper}");
        // One foot alone is laid exactly along itself.
        let one = foot_direction(foot(1.0), length, up).unwrap();
        assert!((one - foot(1.0) / length).length() < 1e-12);
        // A drop longer than the foot points it straight down; no length, no direction.
        let down = foot_direction(DVec3::new(0.01, -0.3, 0.0), length, up).unwrap();
        assert!((down - DVec3::NEG_Y).length() < 1e-9, "{down}");
        assert!(foot_direction(mean, 0.0, up).is_none());
        assert!(foot_direction(mean, f64::NAN, up).is_none());
    }
}
