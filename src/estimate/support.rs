//! The feet's support in the analysis of walks. Walking and running differ by what holds the
//! body up: a walk always has a foot on the floor, a run has a flight in every step with none.
//! The points of a cycle do not show it (a jog moves its limbs much as a brisk walk does), so
//! the fit of a cycle (eqs. 5-7) compares, beside them, the share of the cycle's frames with no
//! foot on the floor (`contacts::airborne`), as one more coordinate of every sample in its own
//! spread over the prototypes' cycles. A run is then not explained by walks as well as a walk
//! is.

use crate::align::{ground, with_ground, Placement};
use crate::hierarchy::HierarchicalModel;
use crate::motion::UpAxis;

/// The least spread of the prototypes' airborne shares over their cycles: a twentieth of a
/// cycle, so that prototypes that all keep a foot down do not blow a performance's odd frame
/// up.
const MIN_SPREAD: f64 = 0.05;

/// The share of `airborne` frames among those whose feet are known (0 when none is).
pub(super) fn share(airborne: &[Option<bool>]) -> f64 {
    let known = airborne.iter().flatten().count();
    airborne.iter().filter(|a| **a == Some(true)).count() as f64 / known.max(1) as f64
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
    /// The model's foot points.
    pub(super) feet: Vec<usize>,
    /// Per prototype, each frame of its walk (as the analysis lays it out): no foot down
    /// (`None`: no foot known).
    pub(super) walks: Vec<Vec<Option<bool>>>,
    /// `[slot - 1][prototype]`: the cycle's airborne share.
    pub(super) cycles: Vec<Vec<f64>>,
    /// The shares' spread over the prototypes' cycles (at least [`MIN_SPREAD`]).
    pub(super) spread: f64,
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
        let feet = crate::contacts::foot_points_named(&model.point_names);
        if feet.is_empty()
            || dims == 0
            || dims % 3 != 0
            || walks.len() != walk_slots.len()
            || tracks.len() != walks.len()
        {
            return None;
        }
        let airborne: Vec<Vec<Option<bool>>> = walks
            .iter()
            .zip(tracks)
            .map(|(walk, track)| {
                let world = in_world(walk, dims, up, track);
                crate::contacts::airborne(&world, dims, model.fps, up, &feet)
            })
            .collect();
        // Each kept cycle's frames in its walk; a slot that repeats a cycle takes the kept
        // one's.
        let mut cycles = vec![vec![0.0; walks.len()]; slots];
        for (q, kept) in walk_slots.iter().enumerate() {
            let mut at = 0usize;
            let mut last_share = 0.0;
            let mut next_kept = kept.iter().peekable();
            for l in 1..=slots {
                if next_kept.peek() == Some(&&l) {
                    next_kept.next();
                    let (s, e) = model.primitives[l].cuts[q];
                    let frames = e.checked_sub(s)? + 1;
                    // After the first, a cycle's first frame is the one before's last.
                    let first = at.saturating_sub(usize::from(at > 0));
                    let range = airborne[q].get(first..first + frames)?;
                    last_share = share(range);
                    at = first + frames;
                }
                cycles[l - 1][q] = last_share;
            }
        }
        let values: Vec<f64> = cycles.iter().flatten().copied().collect();
        let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
        let spread = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>()
            / values.len().max(1) as f64)
            .sqrt()
            .max(MIN_SPREAD);
        Some(Self {
            feet,
            walks: airborne,
            cycles,
            spread,
        })
    }

    /// An airborne share as compared.
    pub(super) fn scaled(&self, share: f64) -> f64 {
        share / self.spread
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
    fn the_share_counts_frames_with_no_foot_down() {
        assert_eq!(
            share(&[Some(true), Some(false), Some(false), Some(true)]),
            0.5
        );
        // Frames with no foot known do not count.
        assert_eq!(share(&[Some(true), None, Some(false), None]), 0.5);
        assert_eq!(share(&[]), 0.0);
        assert_eq!(share(&[None, None]), 0.0);
    }
}
