//! Analytic two-bone leg IK: the knee and ankle that put the ankle on a target while the thigh
//! and the shank keep their lengths and the knee keeps the direction it bends in.

use glam::{DQuat, DVec3};

/// A solved leg: where knee and ankle go, the rotations of thigh and shank that take them there
/// (world space, the thigh's about the hip, the shank's applied after the thigh's), and whether
/// the target was within reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSolution {
    pub knee: DVec3,
    pub ankle: DVec3,
    pub thigh_rotation: DQuat,
    pub shank_rotation: DQuat,
    pub reached: bool,
}

/// The knee's bend direction: the part of hip→knee across the hip→ankle line (`None` for a
/// straight leg).
pub fn bend_direction(hip: DVec3, knee: DVec3, ankle: DVec3) -> Option<DVec3> {
    let line = (ankle - hip).try_normalize()?;
    let k = knee - hip;
    (k - k.dot(line) * line).try_normalize()
}

/// Two-bone IK of hip, knee and ankle towards `target`. `bend` is the direction the knee bends
/// in (from [`bend_direction`], or the last one known for a straight leg). A target out of
/// reach is approached along the hip→target line as far as the leg goes. `None` when the
/// target is on the hip or the bones have no length.
pub fn solve(
    hip: DVec3,
    knee: DVec3,
    ankle: DVec3,
    target: DVec3,
    bend: DVec3,
) -> Option<LegSolution> {
    let (thigh, shank) = ((knee - hip).length(), (ankle - knee).length());
    if thigh < 1e-9 || shank < 1e-9 {
        return None;
    }
    let to_target = target - hip;
    let line = to_target.try_normalize()?;
    let (shortest, longest) = (
        (thigh - shank).abs() * (1.0 + 1e-9),
        (thigh + shank) * (1.0 - 1e-9),
    );
    let distance = to_target.length();
    let reached = (shortest..=longest).contains(&distance);
    let d = distance.clamp(shortest, longest);
    let across = (bend - bend.dot(line) * line).try_normalize()?;
    // The knee in the plane of the line and the bend direction: law of cosines.
    let along = (thigh * thigh - shank * shank + d * d) / (2.0 * d);
    let height = (thigh * thigh - along * along).max(0.0).sqrt();
    let new_knee = hip + along * line + height * across;
    let new_ankle = hip + d * line;
    let thigh_rotation = DQuat::from_rotation_arc((knee - hip) / thigh, (new_knee - hip) / thigh);
    let shank_before = (thigh_rotation * (ankle - knee)).try_normalize()?;
    let shank_after = (new_ankle - new_knee).try_normalize()?;
    let shank_rotation = DQuat::from_rotation_arc(shank_before, shank_after);
    Some(LegSolution {
        knee: new_knee,
        ankle: new_ankle,
        thigh_rotation,
        shank_rotation,
        reached,
    })
}

/// The part of the move `by` of the ankle that the leg reaches: all of it, or, where the
/// ankle would leave the leg's reach (a straight leg at mid-stance), the longest part along it
/// that stays within (so that the ankle goes where asked and no higher or lower).
pub fn reachable(hip: DVec3, knee: DVec3, ankle: DVec3, by: DVec3) -> DVec3 {
    let reach = ((knee - hip).length() + (ankle - knee).length()) * (1.0 - 1e-9);
    let from = ankle - hip;
    if (from + by).length() <= reach {
        return by;
    }
    // |from + a·by| = reach for the largest a in [0, 1]: a quadratic in a.
    let (qa, qb, qc) = (
        by.dot(by),
        2.0 * from.dot(by),
        from.dot(from) - reach * reach,
    );
    if qa < 1e-24 || qc > 0.0 {
        return DVec3::ZERO;
    }
    let a = (-qb + (qb * qb - 4.0 * qa * qc).max(0.0).sqrt()) / (2.0 * qa);
    by * a.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Bones keep their lengths, a reachable target is reached, the knee bends the same way
        /// and the rotations carry the old bones onto the new.
        #[test]
        fn lengths_kept_and_target_reached(
            kx in -0.2f64..0.2, kz in 0.05f64..0.3, ax in -0.2f64..0.2,
            tx in -0.3f64..0.3, ty in -0.2f64..0.2, tz in -0.1f64..0.1,
        ) {
            let hip = DVec3::new(0.0, 1.0, 0.0);
            let knee = DVec3::new(kx, 0.55, kz);
            let ankle = DVec3::new(ax, 0.1, 0.0);
            let target = ankle + DVec3::new(tx, ty, tz);
            let bend = bend_direction(hip, knee, ankle).unwrap();
            let s = solve(hip, knee, ankle, target, bend).unwrap();
            prop_assert!(((s.knee - hip).length() - (knee - hip).length()).abs() < 1e-9);
            prop_assert!(((s.ankle - s.knee).length() - (ankle - knee).length()).abs() < 1e-9);
            if s.reached {
                prop_assert!((s.ankle - target).length() < 1e-9);
                let new_bend = bend_direction(hip, s.knee, s.ankle).unwrap();
                let line = (s.ankle - hip).normalize();
                let old_across = (bend - bend.dot(line) * line).normalize();
                prop_assert!(new_bend.dot(old_across) > 0.999);
            } else {
                prop_assert!((s.ankle - hip).normalize().dot((target - hip).normalize()) > 1.0 - 1e-9);
            }
            prop_assert!((hip + s.thigh_rotation * (knee - hip) - s.knee).length() < 1e-9);
            let shank = s.shank_rotation * (s.thigh_rotation * (ankle - knee));
            prop_assert!((s.knee + shank - s.ankle).length() < 1e-9);
        }
    }

    #[test]
    fn a_move_out_of_reach_is_cut_where_the_leg_is_straight() {
        let (hip, knee, ankle) = (
            DVec3::Y,
            DVec3::new(0.0, 0.5, 0.01),
            DVec3::new(0.0, 0.0, 0.0),
        );
        let reach = (knee - hip).length() + (ankle - knee).length();
        let by = DVec3::new(0.3, 0.0, 0.0);
        let part = reachable(hip, knee, ankle, by);
        assert!(part.x > 0.0 && part.x < 0.3 && part.y == 0.0, "{part:?}");
        assert!(((ankle + part - hip).length() - reach).abs() < 1e-6);
        let small = DVec3::new(0.0, 0.1, 0.0);
        assert_eq!(reachable(hip, knee, ankle, small), small);
    }

    #[test]
    fn the_target_where_the_ankle_is_changes_nothing() {
        let (hip, knee, ankle) = (
            DVec3::Y,
            DVec3::new(0.0, 0.5, 0.1),
            DVec3::new(0.0, 0.05, 0.0),
        );
        let s = solve(
            hip,
            knee,
            ankle,
            ankle,
            bend_direction(hip, knee, ankle).unwrap(),
        )
        .unwrap();
        assert!((s.knee - knee).length() < 1e-12 && (s.ankle - ankle).length() < 1e-12);
    }
}
