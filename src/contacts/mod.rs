//! Foot contacts, after Kovar, Schreiner and Gleicher's footskate cleanup (2002), without a
//! click: found in every prototype, carried through the correspondence (section 2.3) to the
//! result, and enforced there by analytic two-bone leg IK.
//!
//! - **Detection.** A foot point (heel, toe, ankle, foot, by name) touches the floor in a frame
//!   when it is low (within 4 % of the figure's height above the floor, the 2nd percentile of
//!   the feet's heights) and slow (below 15 % of the figure's height per second: 25 cm/s for a
//!   person, over the 1/30 s before the frame), for at least 0.1 s. The thresholds are
//!   relative to the figure's size and in seconds, so they hold in any unit and at any rate.
//! - **Transfer.** An output frame is a contact of a foot point when the weights of the
//!   prototypes in contact at the frames it blends ([`HierarchicalModel::frame_sources`]) sum to
//!   at least one half, and the result's own foot there is low and slower than twice the
//!   contact speed (where the result's timing differs, a foot already in the air is not pulled
//!   down).
//! - **Enforcement.** During a contact the planted point (the ankle, or the toe once the heel is
//!   up) keeps the result's own steps along the floor, each no longer than the weighted
//!   prototypes' planted points step at the frames blended (the weights renormalised over the
//!   prototypes in contact), anchored where the result's foot is on average over the contact:
//!   the result skates no more than the prototypes do, a result already in step is left as
//!   still as it is, and unit weights change nothing. The correction is along the floor only
//!   (heights are the weighted prototypes'); no foot point goes lower than any prototype's ever
//!   goes, unless the weighted prototypes do at that frame; a move the leg cannot reach is cut
//!   at its reach. The foot keeps its orientation; knee and hip follow by two-bone IK that keeps
//!   the knee's direction ([`apply`](self)). The correction goes from one contact's to the
//!   next's across a swing and fades out beside long gaps ([`fade`](self)), and a contact whose
//!   correction would not lower its foot's travel is left alone: planting never makes a foot
//!   move more, and nothing pops.
//! - **Feet that follow the position morph** ([`follow_poses`]): a rigid result's feet are
//!   put where the blend of the prototypes' feet is before anything is planted.
//!
//! [`HierarchicalModel::frame_sources`]: crate::hierarchy::HierarchicalModel::frame_sources

mod apply;
mod detect;
mod fade;
mod follow;
mod ik;
mod legs;

pub use detect::{detect, feet_down, runs};
use detect::{detect_with, drop_short_runs, min_contact_frames, Samples};
use fade::fade_between_contacts;

pub use follow::follow_poses;
pub use legs::{foot_points, foot_points_named, is_foot_name, legs, Leg};

use glam::DVec3;
use serde::Serialize;

use crate::hierarchy::FrameSource;
use crate::motion::{Motion, Skeleton, UpAxis};

/// A result's foot that moves up to this many times the contact speed may still be planted
/// (it skates where the prototypes' feet stand).
const RESULT_SPEED_FACTOR: f64 = 2.0;
/// How long the correction takes to fade in before a contact and out after it where no other
/// contact of the leg is near (seconds).
const BLEND_S: f64 = 0.25;
/// Between two contacts of one leg at most this far apart (seconds: a swing, even a slow
/// walk's), the correction goes from one contact's to the next's over the whole gap, so the foot
/// in the air takes up the difference gradually instead of popping beside the floor.
const BRIDGE_S: f64 = 1.5;

/// The height of `p` along `up`.
fn height(up: UpAxis, p: DVec3) -> f64 {
    crate::align::height(up, p.to_array())
}

/// Why contacts are not enforced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactsOff {
    #[error("contacts off: {prototype} has no point named like a foot (toe, heel, ankle, foot)")]
    NoFeet { prototype: String },
    #[error(
        "contacts off: no leg (hip, knee and ankle joined by the skeleton or the stick figure) \
         leads to the feet {feet:?}"
    )]
    NoLegs { feet: Vec<String> },
    #[error("contacts off: writing has no feet")]
    Writing,
    #[error("contacts off (asked for)")]
    Asked,
}

/// One foot point of one prototype: where it is in every frame (metres, gaps filled from the
/// nearest sample) and whether it touches the floor.
#[derive(Debug, Clone)]
struct Track {
    positions: Vec<DVec3>,
    on: Vec<bool>,
}

impl Track {
    /// The position at fractional frame `x`.
    fn at(&self, x: f64) -> DVec3 {
        let (i, j, a) = crate::time_axis::bracket(self.positions.len(), x);
        self.positions[i].lerp(self.positions[j], a)
    }

    fn on_at(&self, x: f64) -> bool {
        let i = (x.round().max(0.0) as usize).min(self.on.len() - 1);
        self.on[i]
    }
}

/// The prototypes' legs and foot contacts, for results of one model.
#[derive(Debug, Clone)]
pub struct ContactModel {
    legs: Vec<Leg>,
    /// `[prototype][foot point of the legs]`; the foot points are `feet`.
    tracks: Vec<Vec<Track>>,
    feet: Vec<usize>,
    /// The lowest of the prototypes' floors (heights, metres).
    pub floor_m: f64,
    /// Per foot point of `feet`, the lowest height any prototype's reaches (metres).
    lowest_m: Vec<f64>,
    up: UpAxis,
    fps: f64,
    names: Vec<String>,
    /// The prototypes' mean figure height (metres), for the result's own contacts.
    size_m: f64,
}

/// The contacts of one leg in a result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegContacts {
    /// The ankle's name.
    pub leg: String,
    /// Contacts as inclusive frame ranges.
    pub intervals: Vec<(usize, usize)>,
}

/// What enforcing contacts did to a result.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct ContactReport {
    pub legs: Vec<LegContacts>,
    /// Frames in contact, summed over the legs.
    pub planted_frames: usize,
    /// Frames where a foot was lifted to the floor.
    pub lifted_frames: usize,
    /// Frames whose target the leg could not reach (straightened towards it instead).
    pub unreachable_frames: usize,
    /// The largest correction of an ankle, cm.
    pub largest_correction_cm: f64,
    /// Contact frames left as the morph made them: correcting them would not have lowered the
    /// foot's travel along the floor.
    pub kept_frames: usize,
    /// The largest change of an ankle's correction from one frame to the next, cm: how far
    /// planting moves a foot in a frame beyond what the morph moves it (no pop: small).
    pub largest_correction_step_cm: f64,
}

impl ContactReport {
    /// Takes one frame's ankle correction (cm) and the one of the frame before.
    fn note_correction(&mut self, correction_cm: DVec3, before_cm: DVec3) {
        self.largest_correction_cm = self.largest_correction_cm.max(correction_cm.length());
        self.largest_correction_step_cm = self
            .largest_correction_step_cm
            .max((correction_cm - before_cm).length());
    }
}

impl ContactModel {
    /// Legs, foot tracks and contacts of `prototypes` (those the model was built from, as
    /// recorded: same points, one rate), with each one's heading in every frame.
    pub fn build(prototypes: &[Motion]) -> Result<Self, ContactsOff> {
        let first = prototypes.first().ok_or(ContactsOff::Asked)?;
        if prototypes.iter().any(|m| m.pen_down().is_some()) {
            return Err(ContactsOff::Writing);
        }
        if let Some(m) = prototypes.iter().find(|m| foot_points(m).is_empty()) {
            return Err(ContactsOff::NoFeet {
                prototype: m.name.clone(),
            });
        }
        let legs = legs(first);
        if legs.is_empty() {
            return Err(ContactsOff::NoLegs {
                feet: foot_points(first)
                    .iter()
                    .map(|&p| first.point_names()[p].clone())
                    .collect(),
            });
        }
        let mut feet: Vec<usize> = legs.iter().flat_map(|l| l.foot.iter().copied()).collect();
        feet.sort_unstable();
        feet.dedup();
        let mut floor_m = f64::INFINITY;
        let tracks: Vec<Vec<Track>> = prototypes
            .iter()
            .map(|m| {
                let (on, floor) = detect(m, &feet);
                floor_m = floor_m.min(floor);
                feet.iter()
                    .zip(on)
                    .map(|(&p, on)| Track {
                        positions: filled_positions(m, p),
                        on,
                    })
                    .collect()
            })
            .collect();
        let lowest_m = (0..feet.len())
            .map(|k| {
                tracks
                    .iter()
                    .flat_map(|t| t[k].positions.iter().map(|x| height(first.up_axis, *x)))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Ok(Self {
            legs,
            tracks,
            feet,
            floor_m,
            lowest_m,
            up: first.up_axis,
            fps: first.fps(),
            names: first.point_names().to_vec(),
            size_m: prototypes
                .iter()
                .map(crate::align::figure_height)
                .sum::<f64>()
                / prototypes.len() as f64,
        })
    }

    /// Plants the feet of a result: `positions` (`frames × points × 3`, metres) of the output
    /// frames `sources` with the model's expanded `weights`;
    /// a `skeleton` result gets its hip, knee and ankle rotations changed and `positions` become
    /// its forward kinematics again.
    pub fn enforce(
        &self,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
        positions: &mut [f64],
        skeleton: Option<&mut Skeleton>,
    ) -> ContactReport {
        let frames = sources.len();
        let points = self.names.len();
        let mut report = ContactReport::default();
        if frames == 0 || positions.len() != frames * points * 3 {
            return report;
        }
        let point = |f: usize, p: usize| -> DVec3 {
            let i = (f * points + p) * 3;
            DVec3::new(positions[i], positions[i + 1], positions[i + 2])
        };
        // Only where the result's own foot is low and slowish: where the result's timing
        // differs from the prototypes', a foot already in the air is not pulled down.
        let read = |f: usize, p: usize| {
            let i = (f * points + p) * 3;
            Some([positions[i], positions[i + 1], positions[i + 2]])
        };
        let own = detect_with(
            &Samples {
                frames,
                fps: self.fps,
                up: self.up,
                size_m: self.size_m,
                position: &read,
            },
            &self.feet,
            RESULT_SPEED_FACTOR,
        )
        .0;
        let blend = (BLEND_S * self.fps).round().max(1.0) as usize;
        let bridge = (BRIDGE_S * self.fps).round().max(1.0) as usize;
        let min_frames = min_contact_frames(self.fps);
        let up = UpAxis::vector(self.up);
        // Per leg, per frame, the shift of its foot (metres).
        let mut shifts: Vec<Vec<DVec3>> = Vec::with_capacity(self.legs.len());
        for leg in &self.legs {
            let slot = |p: usize| self.feet.iter().position(|&q| q == p);
            let on: Vec<Vec<bool>> = leg
                .foot
                .iter()
                .map(|&p| {
                    let k = slot(p).unwrap_or(0);
                    let mut on = self.transferred(k, sources, weights);
                    if let Some(own) = own.get(k) {
                        on.iter_mut().zip(own).for_each(|(a, b)| *a &= *b);
                    }
                    drop_short_runs(&mut on, min_frames);
                    on
                })
                .collect();
            let ankle_k = leg.foot.iter().position(|&p| p == leg.ankle).unwrap_or(0);
            // The point that is planted in each frame: the ankle, else the first toe down.
            let planted: Vec<Option<usize>> = (0..frames)
                .map(|f| {
                    if on[ankle_k][f] {
                        Some(ankle_k)
                    } else {
                        (0..leg.foot.len()).find(|&k| on[k][f])
                    }
                })
                .collect();
            let leg_on: Vec<bool> = planted.iter().map(Option::is_some).collect();
            let intervals = runs(&leg_on);
            report.planted_frames += leg_on.iter().filter(|c| **c).count();
            report.legs.push(LegContacts {
                leg: leg.name.clone(),
                intervals: intervals.clone(),
            });
            let mut shift = vec![DVec3::ZERO; frames];
            // Runs of one planted point follow the prototypes' motion of that point.
            let mut f = 0;
            let mut previous_end: Option<(usize, DVec3)> = None;
            while f < frames {
                let Some(k) = planted[f] else {
                    f += 1;
                    continue;
                };
                let start = f;
                while f < frames && planted[f] == Some(k) {
                    f += 1;
                }
                let end = f - 1;
                let slot_k = slot(leg.foot[k]).unwrap_or(0);
                // The planted point keeps the morph's own steps along the floor, each no longer
                // than the weighted prototypes' planted points step there.
                let mut travelled = DVec3::ZERO;
                let mut offsets = Vec::with_capacity(end + 1 - start);
                for g in start..=end {
                    if g > start {
                        let own = point(g, leg.foot[k]) - point(g - 1, leg.foot[k]);
                        let own = own - own.dot(up) * up;
                        let bound = self.blended_step_length(slot_k, &sources[g], weights);
                        let length = own.length();
                        travelled += if length > bound {
                            own * (bound / length)
                        } else {
                            own
                        };
                    }
                    offsets.push(travelled);
                }
                // A contact's first run is anchored where the morph's point is on average over
                // it; a run that starts where another ends (the toe taking over from the heel)
                // goes on from the other's shift, so the foot does not jump.
                let anchor = match previous_end.filter(|(e, _)| e + 1 == start) {
                    Some((_, last)) => point(start, leg.foot[k]) + last,
                    None => {
                        (start..=end)
                            .zip(&offsets)
                            .map(|(g, o)| point(g, leg.foot[k]) - *o)
                            .sum::<DVec3>()
                            / offsets.len() as f64
                    }
                };
                for (g, o) in (start..=end).zip(&offsets) {
                    // Along the floor only: the morph's heights are the weighted prototypes'
                    // (lifted out of the floor below); lowering a foot would drag it.
                    let s = anchor + *o - point(g, leg.foot[k]);
                    shift[g] = s - s.dot(up) * up;
                }
                previous_end = Some((end, shift[end]));
            }
            // Planting never makes a foot move more: a contact whose correction does not
            // lower its foot points' travel along the floor over the contact and its fades is
            // dropped (the morph's foot already stands).
            for (a, b) in runs(&leg_on) {
                let (from, to) = (a.saturating_sub(blend), (b + blend).min(frames - 1));
                // Over the contact and its fades (frames `from..=to`), with the correction faded
                // as it would be alone, and without it.
                let travel = |with: bool| -> f64 {
                    let mut faded = vec![DVec3::ZERO; to + 1 - from];
                    if with {
                        faded[a - from..=b - from].copy_from_slice(&shift[a..=b]);
                        let on: Vec<bool> = (from..=to).map(|g| (a..=b).contains(&g)).collect();
                        fade_between_contacts(&mut faded, &on, blend, 0);
                    }
                    (from + 1..=to)
                        .flat_map(|g| leg.foot.iter().map(move |&p| (g, p)))
                        .map(|(g, p)| {
                            let d = point(g, p) + faded[g - from]
                                - point(g - 1, p)
                                - faded[g - 1 - from];
                            (d - d.dot(up) * up).length()
                        })
                        .sum()
                };
                if travel(true) >= travel(false) {
                    shift[a..=b].iter_mut().for_each(|s| *s = DVec3::ZERO);
                    report.kept_frames += b + 1 - a;
                }
            }
            fade_between_contacts(&mut shift, &leg_on, blend, bridge);
            // No foot point lower than the prototypes' ever goes, unless the weighted
            // prototypes go there at that frame.
            for (g, s) in shift.iter_mut().enumerate() {
                let lift = leg
                    .foot
                    .iter()
                    .map(|&p| {
                        let k = slot(p).unwrap_or(0);
                        let blended = self.blended_height(k, &sources[g], weights);
                        self.lowest_m[k].min(blended) - height(self.up, point(g, p) + *s)
                    })
                    .fold(0.0, f64::max);
                if lift > 0.0 {
                    *s += lift * up;
                    report.lifted_frames += 1;
                }
            }
            shifts.push(shift);
        }
        match skeleton {
            Some(sk) => self.apply_to_skeleton(sk, &shifts, positions, &mut report),
            None => self.apply_to_points(&shifts, positions, &mut report),
        }
        report
    }

    /// Output frames in contact for foot point `k` (before short runs are dropped).
    fn transferred(&self, k: usize, sources: &[FrameSource], weights: &[Vec<f64>]) -> Vec<bool> {
        sources
            .iter()
            .map(|s| {
                let w = &weights[s.primitive];
                let vote: f64 = w
                    .iter()
                    .zip(&s.frames)
                    .zip(&self.tracks)
                    .filter(|((_, &x), tracks)| tracks[k].on_at(x))
                    .map(|((wp, _), _)| *wp)
                    .sum();
                vote >= 0.5
            })
            .collect()
    }

    /// How far foot point `k` steps along the floor into the frame of `source` in the prototypes
    /// whose point is down there: their step lengths' weighted mean, the weights renormalised
    /// over them (none down: no step).
    fn blended_step_length(&self, k: usize, source: &FrameSource, weights: &[Vec<f64>]) -> f64 {
        let up = UpAxis::vector(self.up);
        let (mut length, mut total) = (0.0, 0.0);
        for ((wp, (&now, &before)), tracks) in weights[source.primitive]
            .iter()
            .zip(source.frames.iter().zip(&source.previous))
            .zip(&self.tracks)
        {
            let track = &tracks[k];
            if track.on_at(now) {
                let own = track.at(now) - track.at(before);
                length += *wp * (own - own.dot(up) * up).length();
                total += *wp;
            }
        }
        if total.abs() > 1e-9 {
            (length / total).max(0.0)
        } else {
            0.0
        }
    }

    /// The weighted prototypes' height of foot point `k` at the frame of `source`.
    fn blended_height(&self, k: usize, source: &FrameSource, weights: &[Vec<f64>]) -> f64 {
        weights[source.primitive]
            .iter()
            .zip(&source.frames)
            .zip(&self.tracks)
            .map(|((wp, &x), tracks)| *wp * height(self.up, tracks[k].at(x)))
            .sum()
    }
}

/// Every sample of point `p` of `m`, gaps filled with the nearest earlier sample (the first
/// present one before any).
fn filled_positions(m: &Motion, p: usize) -> Vec<DVec3> {
    let first = (0..m.frame_count())
        .find_map(|f| m.position(f, p))
        .map_or(DVec3::ZERO, DVec3::from_array);
    let mut last = first;
    (0..m.frame_count())
        .map(|f| {
            if let Some(x) = m.position(f, p) {
                last = DVec3::from_array(x);
            }
            last
        })
        .collect()
}
