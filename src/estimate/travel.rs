//! The root's travel in the analysis of walks. The hierarchical model's synthesis (section 2.4)
//! places its result's root by the weighted prototypes' steps along the floor, and bodies
//! aligned frame by frame ([`crate::align`]) hold no travel in their points, so the fit of a
//! cycle (eqs. 5-7) compares it beside them: how far along the floor the root goes over the
//! cycle, frame by frame. A bow performed on the spot or a run of a longer stride is then not
//! explained by walks as well as a walk is.

use crate::align::{track_at, Placement};
use crate::hierarchy::HierarchicalModel;

/// What the root did, for analysis with bodies aligned frame by frame.
#[derive(Debug, Clone, Copy)]
pub struct Travel<'a> {
    /// Per prototype, world_from_local in each of the frames the model was built from.
    pub prototypes: &'a [Vec<Placement>],
    /// The performance's, in each of its frames as recorded, turned as the alignment turns
    /// its frames ([`crate::align::Alignment::performance_track`]).
    pub performance: &'a [Placement],
}

impl<'a> Travel<'a> {
    /// Of the prototypes' tracks ([`crate::align::Alignment::prototype_tracks`]) and the
    /// performance's; `None` without either.
    pub fn of(
        prototypes: Option<&'a [Vec<Placement>]>,
        performance: Option<&'a [Placement]>,
    ) -> Option<Self> {
        Some(Self {
            prototypes: prototypes?,
            performance: performance?,
        })
    }
}

/// The performance's track at the model's rate: `frames` frames, frame `f` at recorded frame
/// `f / ratio`.
pub(super) fn at_rate(track: &[Placement], ratio: f64, frames: usize) -> Vec<Placement> {
    (0..frames)
        .map(|f| track_at(track, f as f64 / ratio))
        .collect()
}

/// How far the root has gone along the floor over `track`'s frames (one value a frame, metres):
/// the distance along its path from the first frame, less its mean over the frames. The way it
/// goes does not count (a walk that curves to the left, or steps off its facing, goes as far as
/// one straight ahead), nor where.
pub(super) fn along_path(track: &[Placement]) -> Vec<f64> {
    let mut gone = Vec::with_capacity(track.len());
    let mut total = 0.0;
    for (f, p) in track.iter().enumerate() {
        if let Some(before) = f.checked_sub(1).map(|b| track[b].offset_m) {
            total += (p.offset_m[0] - before[0]).hypot(p.offset_m[1] - before[1]);
        }
        gone.push(total);
    }
    let mean = gone.iter().sum::<f64>() / gone.len().max(1) as f64;
    gone.iter_mut().for_each(|g| *g -= mean);
    gone
}

/// The least spread of the prototypes' travel over their cycles.
const MIN_SPREAD_M: f64 = 1e-3;

/// The prototypes' roots' travel as the fit compares it.
pub(super) struct TravelModel {
    /// Per prototype, its track over its walk's frames: its distinct whole cycles one after
    /// another, as the analysis lays out the prototype's walk.
    pub(super) walks: Vec<Vec<Placement>>,
    /// `[slot - 1][prototype]`: the cycle's travel along its path at its own frames (metres,
    /// [`along_path`]).
    pub(super) cycles: Vec<Vec<Vec<f64>>>,
    /// The travel's spread over the prototypes' cycles over the root of the number of points
    /// that go with the body: the travel counts in its own spread as it would in each of those
    /// points if they were compared where they walked.
    pub(super) scale: f64,
}

impl TravelModel {
    /// Of the prototypes' `tracks` (the frames the model was built from), their walks laid out
    /// as `walk_slots` (per prototype, the slots of its distinct cycles in order); `None` when a
    /// cycle reaches past a track.
    pub(super) fn of(
        model: &HierarchicalModel,
        slots: usize,
        walk_slots: &[Vec<usize>],
        tracks: &[Vec<Placement>],
        body_points: usize,
    ) -> Option<Self> {
        let p = model.prototype_count;
        if tracks.len() != p || walk_slots.len() != p {
            return None;
        }
        let mut walks = Vec::with_capacity(p);
        for (q, (track, walk_slots)) in tracks.iter().zip(walk_slots).enumerate() {
            let mut walk: Vec<Placement> = Vec::new();
            for &l in walk_slots {
                let (s, e) = model.primitives[l].cuts[q];
                if e >= track.len() || s > e {
                    return None;
                }
                let skip = usize::from(!walk.is_empty());
                walk.extend_from_slice(&track[s + skip.min(e - s)..=e]);
            }
            walks.push(walk);
        }
        let cycles: Vec<Vec<Vec<f64>>> = (1..=slots)
            .map(|l| {
                (0..p)
                    .map(|q| {
                        let (s, e) = model.primitives[l].cuts[q];
                        Some(along_path(tracks[q].get(s..=e)?))
                    })
                    .collect::<Option<Vec<_>>>()
            })
            .collect::<Option<Vec<_>>>()?;
        // Each cycle's travel has mean 0, so the spread is the root of the mean square (at
        // least a millimetre, so that prototypes that hardly go anywhere do not blow a
        // performance's jitter up).
        let values: Vec<f64> = cycles.iter().flatten().flatten().copied().collect();
        let spread = (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64)
            .sqrt()
            .max(MIN_SPREAD_M);
        let weight = (body_points.max(1) as f64).sqrt();
        Some(Self {
            walks,
            cycles,
            scale: spread / weight,
        })
    }

    /// `track` (frames of the performance or of a prototype's walk) as compared: its travel
    /// along its path, scaled.
    pub(super) fn scaled(&self, track: &[Placement]) -> Vec<f64> {
        self.scaled_values(along_path(track))
    }

    /// Travel along a path (metres) as compared.
    pub(super) fn scaled_values(&self, mut travel: Vec<f64>) -> Vec<f64> {
        travel.iter_mut().for_each(|v| *v /= self.scale);
        travel
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn travel_is_the_distance_along_the_path_whichever_way() {
        // 1 m in 4 frames, along +y from (5, 5), and the same along a diagonal facing +x.
        let along = |dir: [f64; 2], heading_rad: f64| -> Vec<Placement> {
            (0..5)
                .map(|f| Placement {
                    heading_rad,
                    offset_m: [
                        5.0 + 0.25 * f as f64 * dir[0],
                        5.0 + 0.25 * f as f64 * dir[1],
                    ],
                })
                .collect()
        };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let expected = [-0.5, -0.25, 0.0, 0.25, 0.5];
        for track in [along([0.0, 1.0], 1.0), along([h, h], 0.0)] {
            let t = along_path(&track);
            for (f, e) in expected.iter().enumerate() {
                assert!((t[f] - e).abs() < 1e-12, "frame {f}: {t:?}");
            }
        }
        // Standing still: nothing.
        let still = along([0.0, 0.0], 0.3);
        assert!(along_path(&still).iter().all(|g| g.abs() < 1e-15));
    }

    #[test]
    fn a_track_is_read_at_the_models_rate() {
        let track: Vec<Placement> = (0..3)
            .map(|f| Placement {
                heading_rad: 0.0,
                offset_m: [f as f64, 0.0],
            })
            .collect();
        // Twice the rate: 5 frames over the same time.
        let t = at_rate(&track, 2.0, 5);
        let xs: Vec<f64> = t.iter().map(|p| p.offset_m[0]).collect();
        assert_eq!(xs, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    }
}
