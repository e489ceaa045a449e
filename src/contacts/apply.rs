//! The planted feet's corrections applied: each leg solved by two-bone IK towards its shifted
//! ankle, for marker figures (the points riding on thigh, shank and foot moved with them) and
//! for skeletons (hip, knee and ankle rotations changed, the foot keeping its world
//! orientation, the positions the new forward kinematics).

use glam::{DQuat, DVec3};

use super::{ik, ContactModel, ContactReport};
use crate::motion::Skeleton;

/// A leg solved by two-bone IK towards its ankle moved by `step` (cut to what the leg reaches),
/// bent towards `bend`; `None` when the move is nothing (`shift_m2`, its squared length in
/// metres, not at least 1e-18) or there is no bend direction yet.
fn moved_leg(
    [hip, knee, ankle]: [DVec3; 3],
    step: DVec3,
    shift_m2: f64,
    bend: Option<DVec3>,
) -> Option<ik::LegSolution> {
    // Written so that a NaN shift is no move either.
    (shift_m2 >= 1e-18).then_some(())?;
    let target = ankle + ik::reachable(hip, knee, ankle, step);
    ik::solve(hip, knee, ankle, target, bend?)
}

impl ContactModel {
    /// Solves each leg towards its shifted ankle and moves the points that ride on it.
    pub(super) fn apply_to_points(
        &self,
        shifts: &[Vec<DVec3>],
        positions: &mut [f64],
        report: &mut ContactReport,
    ) {
        let points = self.names.len();
        for (leg, shift) in self.legs.iter().zip(shifts) {
            let mut bend = None;
            let mut last = DVec3::ZERO;
            for (f, s) in shift.iter().enumerate() {
                let frame = &mut positions[f * points * 3..(f + 1) * points * 3];
                let get = |frame: &[f64], p: usize| {
                    DVec3::new(frame[3 * p], frame[3 * p + 1], frame[3 * p + 2])
                };
                let (hip, knee, ankle) = (
                    get(frame, leg.hip),
                    get(frame, leg.knee),
                    get(frame, leg.ankle),
                );
                bend = ik::bend_direction(hip, knee, ankle).or(bend);
                let solved = moved_leg([hip, knee, ankle], *s, s.length_squared(), bend);
                let correction = solved.map_or(DVec3::ZERO, |x| x.ankle - ankle);
                report.note_correction(100.0 * correction, 100.0 * last);
                last = correction;
                let Some(solved) = solved else {
                    continue;
                };
                report.unreachable_frames += usize::from(!solved.reached);
                let shank = solved.shank_rotation * solved.thigh_rotation;
                let mut moved: Vec<(usize, DVec3)> = Vec::new();
                moved.extend(
                    leg.thigh
                        .iter()
                        .map(|&p| (p, hip + solved.thigh_rotation * (get(frame, p) - hip))),
                );
                moved.extend(
                    leg.shank
                        .iter()
                        .map(|&p| (p, solved.knee + shank * (get(frame, p) - knee))),
                );
                moved.extend(
                    leg.foot
                        .iter()
                        .map(|&p| (p, get(frame, p) + (solved.ankle - ankle))),
                );
                moved.push((leg.knee, solved.knee));
                for (p, x) in moved {
                    frame[3 * p..3 * p + 3].copy_from_slice(&x.to_array());
                }
            }
        }
    }

    /// The skeleton's version of [`Self::apply_to_points`]: the hip's, knee's and ankle's local
    /// rotations change so that the thigh and shank turn as the IK says and the foot keeps its
    /// world orientation; the positions are the new forward kinematics.
    pub(super) fn apply_to_skeleton(
        &self,
        sk: &mut Skeleton,
        shifts: &[Vec<DVec3>],
        positions: &mut [f64],
        report: &mut ContactReport,
    ) {
        let unit = sk.metres_per_unit;
        if unit <= 0.0 || sk.frame_count() != shifts.first().map_or(0, Vec::len) {
            return;
        }
        let mut bends: Vec<Option<DVec3>> = vec![None; self.legs.len()];
        let mut last = vec![DVec3::ZERO; self.legs.len()];
        let poses: Vec<Vec<(DVec3, DQuat)>> = (0..sk.frame_count())
            .map(|f| {
                let mut pose = sk.local_pose(f);
                let world = sk.world_from_local(&pose);
                for (((leg, shift), bend), last) in
                    self.legs.iter().zip(shifts).zip(&mut bends).zip(&mut last)
                {
                    let Some([h, k, a]) = leg.joints else {
                        continue;
                    };
                    let (hip, knee, ankle) = (world[h].0, world[k].0, world[a].0);
                    *bend = ik::bend_direction(hip, knee, ankle).or(*bend);
                    let s = shift[f] / unit;
                    let solved = moved_leg([hip, knee, ankle], s, shift[f].length_squared(), *bend);
                    let correction = solved.map_or(DVec3::ZERO, |x| unit * (x.ankle - ankle));
                    report.note_correction(100.0 * correction, 100.0 * *last);
                    *last = correction;
                    let Some(solved) = solved else {
                        continue;
                    };
                    report.unreachable_frames += usize::from(!solved.reached);
                    let hip_rot = solved.thigh_rotation * world[h].1;
                    let knee_rot = solved.shank_rotation * solved.thigh_rotation * world[k].1;
                    let parent_rot = sk.joints[h].parent.map_or(DQuat::IDENTITY, |p| world[p].1);
                    pose[h].1 = (parent_rot.inverse() * hip_rot).normalize();
                    pose[k].1 = (hip_rot.inverse() * knee_rot).normalize();
                    pose[a].1 = (knee_rot.inverse() * world[a].1).normalize();
                }
                pose
            })
            .collect();
        *sk = sk.with_poses(&poses, sk.frame_time_s);
        let fk = sk.all_positions_m();
        if fk.len() == positions.len() {
            positions.copy_from_slice(&fk);
        }
    }
}
