//! The feet's support in the analysis of walks: what holds the body up, in the gait's phases.
//! A walk always has a foot on the floor and both for a share of every step (double support),
//! a run has a flight in every step with none, and a figure standing (a bow, a wave) has both
//! feet down throughout. The points of a cycle do not show it (a jog moves its limbs much as a
//! brisk walk does, and a figure bowing in a slow walk's posture is as far from it as the walk's
//! own movement), so the fit of a cycle (eqs. 5-7) compares, beside them, the shares of the
//! cycle's frames with no foot on the floor and with every foot on it (`contacts::feet_down`,
//! the feet grouped by side by their names), each one more coordinate of every sample in its
//! own spread over the prototypes' cycles. A run, or a figure standing, is then not explained
//! by walks as well as a walk is.

use crate::align::{ground, with_ground, Placement};
use crate::hierarchy::HierarchicalModel;
use crate::motion::names::{side_and_part, Side};
use crate::motion::UpAxis;

/// The least spread of the prototypes' shares over their cycles: a twentieth of a cycle, so
/// that prototypes that all keep a foot down do not blow a performance's odd frame up.
const MIN_SPREAD: f64 = 0.05;

/// What is compared of a stretch's support: the shares of its frames with no foot down and
/// with every foot down (the latter 0 when the feet are one group), among the frames whose
/// feet are known (0 when none is).
pub(super) type Shares = [f64; 2];

/// The shares of `down` (per frame, how many of `feet` feet are on the floor).
fn shares(down: &[Option<usize>], feet: usize) -> Shares {
    let known = down.iter().flatten().count().max(1) as f64;
    let with = |n: usize| down.iter().filter(|d| **d == Some(n)).count() as f64 / known;
    [with(0), if feet > 1 { with(feet) } else { 0.0 }]
}

/// The foot points `feet` of points named `names` grouped into feet: left and right by their
/// names when both sides have points (those of neither side left out), else all as one.
fn by_side(names: &[String], feet: &[usize]) -> Vec<Vec<usize>> {
    let side = |s: Side| -> Vec<usize> {
        feet.iter()
            .copied()
            .filter(|&p| names.get(p).and_then(|n| side_and_part(n).0) == Some(s))
            .collect()
    };
    let (left, right) = (side(Side::Left), side(Side::Right));
    if left.is_empty() || right.is_empty() {
        vec![feet.to_vec()]
    } else {
        vec![left, right]
    }
}

/// `walk` (`frames × dims`, 3-D points in the frames the bodies were aligned to) placed in the
/// world by its `track` (world_from_local a frame).
fn in_world(walk: &[f64], dims: usize, up: UpAxis, track: &[Placement]) -> Vec<f64> {
    let mut out = walk.to_vec();
    for (row, placement) in out.chunks_exact_mut(dims).zip(track) {
        for p in row.chunks_exact_mut(3) {
            let x = [p[0], p[1], p[2]];
            let placed = with_ground(up, x, placement.apply(ground(up, x)));
            p.copy_from_slice(&placed);
        }
    }
    out
}

/// The prototypes' support as the fit compares it.
pub(super) struct SupportModel {
    /// The model's foot points, by foot.
    pub(super) feet: Vec<Vec<usize>>,
    /// Per prototype, each frame of its walk (as the analysis lays it out): how many feet are
    /// down (`None`: no foot known).
    pub(super) walks: Vec<Vec<Option<usize>>>,
    /// `[slot - 1][prototype]`: the cycle's shares.
    pub(super) cycles: Vec<Vec<Shares>>,
    /// Each share's spread over the prototypes' cycles (at least [`MIN_SPREAD`]).
    pub(super) spread: Shares,
}

impl SupportModel {
    /// Of the prototypes' `walks` (`frames × dims`, their distinct cycles one after another as
    /// `walk_slots` lays them out, in the frames the bodies were aligned to frame by frame)
    /// placed by `tracks` (the same frames' world_from_local); `None` without foot points or
    /// 3-D points.
    pub(super) fn of(
        model: &HierarchicalModel,
        slots: usize,
        walk_slots: &[Vec<usize>],
        walks: &[Vec<f64>],
        tracks: &[Vec<Placement>],
        up: UpAxis,
    ) -> Option<Self> {
        let dims = model.dims;
        let points = crate::contacts::foot_points_named(&model.point_names);
        if points.is_empty()
            || dims == 0
            || dims % 3 != 0
            || walks.len() != walk_slots.len()
            || tracks.len() != walks.len()
        {
            return None;
        }
        let feet = by_side(&model.point_names, &points);
        let down: Vec<Vec<Option<usize>>> = walks
            .iter()
            .zip(tracks)
            .map(|(walk, track)| {
                let world = in_world(walk, dims, up, track);
                crate::contacts::feet_down(&world, dims, model.fps, up, &feet)
            })
            .collect();
        // Each kept cycle's frames in its walk; a slot that repeats a cycle takes the kept
        // one's.
        let mut cycles = vec![vec![[0.0; 2]; walks.len()]; slots];
        for (q, kept) in walk_slots.iter().enumerate() {
            let mut at = 0usize;
            let mut last_shares = [0.0; 2];
            let mut next_kept = kept.iter().peekable();
            for l in 1..=slots {
                if next_kept.peek() == Some(&&l) {
                    next_kept.next();
                    let (s, e) = model.primitives[l].cuts[q];
                    let frames = e.checked_sub(s)? + 1;
                    // After the first, a cycle's first frame is the one before's last.
                    let first = at.saturating_sub(usize::from(at > 0));
                    let range = down[q].get(first..first + frames)?;
                    last_shares = shares(range, feet.len());
                    at = first + frames;
                }
                cycles[l - 1][q] = last_shares;
            }
        }
        let spread = [0, 1].map(|i| {
            let values: Vec<f64> = cycles.iter().flatten().map(|s| s[i]).collect();
            let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len().max(1) as f64)
                .sqrt()
                .max(MIN_SPREAD)
        });
        Some(Self {
            feet,
            walks: down,
            cycles,
            spread,
        })
    }

    /// The shares of `down` (frames of a walk: how many feet are down) as compared.
    pub(super) fn scaled(&self, down: &[Option<usize>]) -> Shares {
        self.scaled_shares(shares(down, self.feet.len()))
    }

    /// Shares as compared: each over its spread.
    pub(super) fn scaled_shares(&self, shares: Shares) -> Shares {
        [shares[0] / self.spread[0], shares[1] / self.spread[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walk_is_placed_by_its_track() {
        // One point, Y up, at (1, 0.5, 0) in the body's frame; the track turns it a quarter
        // and moves it 2 m along x.
        let track = [Placement {
            heading_rad: std::f64::consts::FRAC_PI_2,
            offset_m: [2.0, 0.0],
        }];
        let world = in_world(&[1.0, 0.5, 0.0], 3, UpAxis::Y, &track);
        let expected = with_ground(UpAxis::Y, [1.0, 0.5, 0.0], track[0].apply([1.0, 0.0]));
        for (a, b) in world.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-12, "{world:?} against {expected:?}");
        }
        assert!((world[1] - 0.5).abs() < 1e-12, "heights are kept");
    }

    #[test]
    fn the_shares_count_frames_with_no_foot_and_every_foot_down() {
        let down = [Some(0), Some(1), Some(2), Some(2)];
        assert_eq!(shares(&down, 2), [0.25, 0.5]);
        // One foot group: never every foot of two.
        assert_eq!(shares(&[Some(0), Some(1)], 1), [0.5, 0.0]);
        // Frames with no foot known do not count.
        assert_eq!(shares(&[Some(0), None, Some(2), None], 2), [0.5, 0.5]);
        assert_eq!(shares(&[], 2), [0.0, 0.0]);
        assert_eq!(shares(&[None, None], 2), [0.0, 0.0]);
    }

    #[test]
    fn feet_are_grouped_by_side_when_both_sides_have_points() {
        let names: Vec<String> = ["Hips", "Foot_L", "Toe_L", "Foot_R", "Toe_R", "Foot"]
            .map(String::from)
            .to_vec();
        assert_eq!(by_side(&names, &[1, 2, 3, 4, 5]), [vec![1, 2], vec![3, 4]]);
        assert_eq!(by_side(&names, &[1, 2, 5]), [vec![1, 2, 5]]);
        let markers: Vec<String> = ["LANK", "RANK", "LTOE", "RTOE"].map(String::from).to_vec();
        assert_eq!(by_side(&markers, &[0, 1, 2, 3]), [vec![0, 2], vec![1, 3]]);
    }
}
