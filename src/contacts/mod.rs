//! Foot contacts, after Kovar, Schreiner and Gleicher's footskate cleanup (2002), without a
//! click: found in every prototype, carried through the correspondence (section 2.3) to the
//! result, and enforced there by analytic two-bone leg IK.
//!
//! - **Detection.** A foot point (heel, toe, ankle, foot, by name) touches the floor in a frame
//!   when it is low (within 4 % of the figure's height above the floor, the 2nd percentile of
//!   the feet's heights) and slow (below 15 % of the figure's height per second: 25 cm/s for a
//!   person), for at least 0.1 s. The thresholds are relative to the figure's size and the
//!   rate, so they hold in any unit and at any frame rate.
//! - **Transfer.** An output frame is a contact of a foot point when the weights of the
//!   prototypes in contact at the frames it blends ([`HierarchicalModel::frame_sources`]) sum to
//!   at least one half, and the result's own foot there is low and slower than twice the
//!   contact speed (where the result's timing differs, a foot already in the air is not pulled
//!   down).
//! - **Enforcement.** During a contact the planted point (the ankle, or the toe once the heel is
//!   up) moves exactly as the prototypes' planted points move at the frames blended (the
//!   weights renormalised over the prototypes in contact, each step turned from the way its
//!   prototype faced to the way the result faces), anchored where the result's foot is on
//!   average over the contact: the result skates no more than the prototypes do, and unit
//!   weights change nothing. No foot point goes below the prototypes' floor, unless the
//!   weighted prototypes do at that frame. The foot keeps its orientation; knee and hip follow
//!   by two-bone IK that keeps the knee's direction; the correction fades in and out over 0.1 s
//!   beside each contact, so nothing pops.
//!
//! [`HierarchicalModel::frame_sources`]: crate::hierarchy::HierarchicalModel::frame_sources

mod ik;
mod legs;

pub use legs::{foot_points, is_foot_name, legs, Leg};

use glam::{DQuat, DVec3};
use serde::Serialize;

use crate::hierarchy::FrameSource;
use crate::motion::{Motion, Skeleton, UpAxis};

/// A foot's height above the floor that may still be a contact, as a fraction of the figure's
/// height.
const CONTACT_HEIGHT: f64 = 0.04;
/// A foot's speed that may still be a contact: fraction of the figure's height per second
/// (25 cm/s for a person 1.7 m tall).
const CONTACT_SPEED: f64 = 0.15;
/// The shortest contact (seconds).
const CONTACT_MIN_S: f64 = 0.1;
/// A result's foot that moves up to this many times the contact speed may still be planted
/// (it skates where the prototypes' feet stand).
const RESULT_SPEED_FACTOR: f64 = 2.0;
/// How long the correction takes to fade in before a contact and out after it (seconds).
const BLEND_S: f64 = 0.1;

/// The height of `p` along `up`.
fn height(up: UpAxis, p: DVec3) -> f64 {
    crate::align::height(up, p.to_array())
}

/// The 2nd percentile of `values` (the floor under a set of foot heights).
fn low_percentile(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let k = ((values.len() - 1) as f64 * 0.02).round() as usize;
    Some(*values.select_nth_unstable_by(k, f64::total_cmp).1)
}

/// Frames in which each foot point of `feet` touches the floor (see the module's rule), and the
/// floor's height.
pub fn detect(m: &Motion, feet: &[usize]) -> (Vec<Vec<bool>>, f64) {
    let samples = Samples {
        frames: m.frame_count(),
        fps: m.fps(),
        up: m.up_axis,
        size_m: crate::align::figure_height(m),
        position: &|f, p| m.position(f, p),
    };
    detect_with(&samples, feet, 1.0)
}

/// The samples contacts are found in: a motion's, or a result's positions as they are made.
struct Samples<'a> {
    frames: usize,
    fps: f64,
    up: UpAxis,
    /// The figure's height, metres.
    size_m: f64,
    position: &'a dyn Fn(usize, usize) -> Option<[f64; 3]>,
}

/// [`detect`] with the speed threshold times `speed_factor`.
fn detect_with(m: &Samples, feet: &[usize], speed_factor: f64) -> (Vec<Vec<bool>>, f64) {
    let (n, size, fps) = (m.frames, m.size_m, m.fps);
    let height = |x: [f64; 3]| crate::align::height(m.up, x);
    let mut heights: Vec<f64> = feet
        .iter()
        .flat_map(|&p| (0..n).filter_map(move |f| (m.position)(f, p).map(height)))
        .collect();
    let floor = low_percentile(&mut heights).unwrap_or(0.0);
    let min_frames = min_contact_frames(fps);
    let per_foot = feet
        .iter()
        .map(|&p| {
            let mut on: Vec<bool> = (0..n)
                .map(|f| {
                    let before = if f == 0 { 1.min(n - 1) } else { f - 1 };
                    let (Some(x), Some(prev)) = ((m.position)(f, p), (m.position)(before, p))
                    else {
                        return false;
                    };
                    let speed = DVec3::from_array(x).distance(DVec3::from_array(prev)) * fps;
                    height(x) - floor <= CONTACT_HEIGHT * size
                        && speed <= speed_factor * CONTACT_SPEED * size
                })
                .collect();
            drop_short_runs(&mut on, min_frames);
            on
        })
        .collect();
    (per_foot, floor)
}

fn min_contact_frames(fps: f64) -> usize {
    ((CONTACT_MIN_S * fps).round() as usize).max(2)
}

/// Runs of `true` shorter than `min_frames` become `false`.
fn drop_short_runs(on: &mut [bool], min_frames: usize) {
    for (start, end) in runs(on) {
        if end + 1 - start < min_frames {
            on[start..=end].iter_mut().for_each(|c| *c = false);
        }
    }
}

/// The runs of `true` in `on` as inclusive frame ranges.
pub fn runs(on: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut f = 0;
    while f < on.len() {
        if on[f] {
            let start = f;
            while f < on.len() && on[f] {
                f += 1;
            }
            out.push((start, f - 1));
        } else {
            f += 1;
        }
    }
    out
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

/// A prototype's heading at the frame nearest `x`.
fn heading_at(headings: &[f64], x: f64) -> f64 {
    let i = (x.round().max(0.0) as usize).min(headings.len().saturating_sub(1));
    headings.get(i).copied().unwrap_or(0.0)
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
    /// `[prototype][frame]`: which way each prototype faces (radians about the up axis, as
    /// `crate::align` measures headings).
    headings: Vec<Vec<f64>>,
    feet: Vec<usize>,
    /// The lowest of the prototypes' floors (heights, metres).
    pub floor_m: f64,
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
}

impl ContactModel {
    /// Legs, foot tracks and contacts of `prototypes` (those the model was built from, as
    /// recorded: same points, one rate), with each one's heading in every frame.
    pub fn build(prototypes: &[Motion], headings: &[Vec<f64>]) -> Result<Self, ContactsOff> {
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
        let tracks = prototypes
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
        let headings = (0..prototypes.len())
            .map(|k| headings.get(k).cloned().unwrap_or_default())
            .collect();
        Ok(Self {
            legs,
            tracks,
            headings,
            feet,
            floor_m,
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
    /// frames `sources` with the model's expanded `weights`, facing `headings` (one per frame);
    /// a `skeleton` result gets its hip, knee and ankle rotations changed and `positions` become
    /// its forward kinematics again.
    pub fn enforce(
        &self,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
        headings: &[f64],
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
                let mut travelled = DVec3::ZERO;
                let mut offsets = Vec::with_capacity(end + 1 - start);
                for g in start..=end {
                    if g > start {
                        let facing = headings.get(g - 1).copied().unwrap_or(0.0);
                        travelled += self.blended_step(slot_k, &sources[g], weights, facing);
                    }
                    offsets.push(travelled);
                }
                let anchor = (start..=end)
                    .zip(&offsets)
                    .map(|(g, o)| point(g, leg.foot[k]) - *o)
                    .sum::<DVec3>()
                    / offsets.len() as f64;
                for (g, o) in (start..=end).zip(&offsets) {
                    shift[g] = anchor + *o - point(g, leg.foot[k]);
                }
                // A run that starts where another ends (the toe taking over from the heel)
                // eases from the other's shift.
                if let Some((e, last)) = previous_end.filter(|(e, _)| e + 1 == start) {
                    let jump = last - shift[start];
                    for g in start..=(start + blend).min(end) {
                        let t = (g - e) as f64 / (blend + 1) as f64;
                        shift[g] += jump * (1.0 - smoothstep(t));
                    }
                }
                previous_end = Some((end, shift[end]));
            }
            fade_between_contacts(&mut shift, &leg_on, blend);
            // No foot point below the floor, unless the weighted prototypes go there too.
            for (g, s) in shift.iter_mut().enumerate() {
                let lift = leg
                    .foot
                    .iter()
                    .map(|&p| {
                        let k = slot(p).unwrap_or(0);
                        let blended = self.blended_height(k, &sources[g], weights);
                        self.floor_m.min(blended) - height(self.up, point(g, p) + *s)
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

    /// The step of foot point `k` into the frame of `source`: the weighted steps of the
    /// prototypes whose point is down there, their weights renormalised (none down: no step),
    /// each turned from the way its prototype faced to `facing_rad`, the result's.
    fn blended_step(
        &self,
        k: usize,
        source: &FrameSource,
        weights: &[Vec<f64>],
        facing_rad: f64,
    ) -> DVec3 {
        let (mut step, mut total) = (DVec3::ZERO, 0.0);
        for (((wp, (&now, &before)), tracks), headings) in weights[source.primitive]
            .iter()
            .zip(source.frames.iter().zip(&source.previous))
            .zip(&self.tracks)
            .zip(&self.headings)
        {
            let track = &tracks[k];
            if track.on_at(now) {
                let own = track.at(now) - track.at(before);
                let facing = heading_at(headings, before);
                let turn = crate::align::turn_about_up(self.up, facing_rad - facing);
                step += *wp * (turn * own);
                total += *wp;
            }
        }
        if total.abs() > 1e-9 {
            step / total
        } else {
            DVec3::ZERO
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

    /// Solves each leg towards its shifted ankle and moves the points that ride on it.
    fn apply_to_points(
        &self,
        shifts: &[Vec<DVec3>],
        positions: &mut [f64],
        report: &mut ContactReport,
    ) {
        let points = self.names.len();
        for (leg, shift) in self.legs.iter().zip(shifts) {
            let mut bend = None;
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
                if s.length_squared() < 1e-18 {
                    continue;
                }
                let Some(solved) = bend.and_then(|b| ik::solve(hip, knee, ankle, ankle + *s, b))
                else {
                    continue;
                };
                report.unreachable_frames += usize::from(!solved.reached);
                report.largest_correction_cm = report
                    .largest_correction_cm
                    .max(100.0 * (solved.ankle - ankle).length());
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
    fn apply_to_skeleton(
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
        let poses: Vec<Vec<(DVec3, DQuat)>> = (0..sk.frame_count())
            .map(|f| {
                let mut pose = sk.local_pose(f);
                let world = sk.world_from_local(&pose);
                for ((leg, shift), bend) in self.legs.iter().zip(shifts).zip(&mut bends) {
                    let Some([h, k, a]) = leg.joints else {
                        continue;
                    };
                    let (hip, knee, ankle) = (world[h].0, world[k].0, world[a].0);
                    *bend = ik::bend_direction(hip, knee, ankle).or(*bend);
                    let s = shift[f] / unit;
                    if shift[f].length_squared() < 1e-18 {
                        continue;
                    }
                    let Some(solved) = bend.and_then(|b| ik::solve(hip, knee, ankle, ankle + s, b))
                    else {
                        continue;
                    };
                    report.unreachable_frames += usize::from(!solved.reached);
                    report.largest_correction_cm = report
                        .largest_correction_cm
                        .max(100.0 * unit * (solved.ankle - ankle).length());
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

fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Outside the contacts, the shift fades to nothing over `blend` frames on each side (and goes
/// smoothly from one contact's to the next's across a shorter gap).
fn fade_between_contacts(shift: &mut [DVec3], on: &[bool], blend: usize) {
    let n = shift.len();
    let mut f = 0;
    while f < n {
        if on[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && !on[f] {
            f += 1;
        }
        // Frames start..f are free; the contacts around them end at start-1 and begin at f.
        let before = start.checked_sub(1).map(|e| (e, shift[e]));
        let after = (f < n).then(|| (f, shift[f]));
        for g in start..f {
            shift[g] = match (before, after) {
                (Some((e, a)), Some((s, b))) if s - e <= 2 * blend => {
                    a.lerp(b, smoothstep((g - e) as f64 / (s - e) as f64))
                }
                _ => {
                    let fade = |(edge, value): (usize, DVec3)| {
                        let d = edge.abs_diff(g) as f64 / (blend + 1) as f64;
                        value * (1.0 - smoothstep(d))
                    };
                    before.map_or(DVec3::ZERO, fade) + after.map_or(DVec3::ZERO, fade)
                }
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shift_fades_out_and_bridges_short_gaps() {
        let on = [true, false, false, false, false, false, false, false, true];
        let mut shift = vec![DVec3::ZERO; 9];
        shift[0] = DVec3::X;
        shift[8] = DVec3::Y;
        fade_between_contacts(&mut shift, &on, 2);
        assert!((shift[1].x - (1.0 - smoothstep(1.0 / 3.0))).abs() < 1e-12);
        assert_eq!(shift[4], DVec3::ZERO, "far from both contacts");
        assert!(shift[3].x == 0.0 && shift[7].y > 0.5);
        // A gap of two frames goes from one shift to the other.
        let on = [true, false, false, true];
        let mut shift = vec![DVec3::X, DVec3::ZERO, DVec3::ZERO, DVec3::Y];
        fade_between_contacts(&mut shift, &on, 2);
        assert!(shift[1].x > shift[2].x && shift[1].y < shift[2].y);
    }

    #[test]
    fn runs_and_short_runs() {
        let mut on = vec![true, true, false, true, false, true, true, true];
        assert_eq!(runs(&on), [(0, 1), (3, 3), (5, 7)]);
        drop_short_runs(&mut on, 2);
        assert_eq!(runs(&on), [(0, 1), (5, 7)]);
    }
}
