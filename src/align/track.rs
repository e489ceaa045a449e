//! Alignment frame by frame, so that a walk, a turn and a walk back morph as well as straight
//! walks: every prototype is expressed in the frame of its own root on the floor and its heading
//! ([`super::heading_track`]) in every frame, which removes where it is and which way it faces
//! at every moment, not only once per take. The morph blends these local motions; the result's
//! root then follows the weighted prototypes' local root steps and turning rates at the frames
//! each output frame blends, integrated from the weighted prototypes' start placement. Unit
//! weights integrate a prototype's own steps and turns: it comes back where it was recorded.
//! Primitives join continuously in position and heading because the integration runs on over
//! the boundaries.
//!
//! Bodies without a left/right pair to take a heading from are aligned once per take
//! ([`super::placements`]); whether anything is aligned at all is [`super::decide`]'s choice.

use super::{
    blended, decide, placed, placed_frames, placements, AlignDecision, AlignMode, Placement,
};
use crate::hierarchy::FrameSource;
use crate::motion::Motion;

/// How the prototypes were aligned.
#[derive(Debug, Clone, PartialEq)]
pub enum Alignment {
    /// Morphed where they were recorded (no body that travels, pen data, `--no-align`).
    None,
    /// One placement per prototype (world from aligned).
    Whole(Vec<Placement>),
    /// Per prototype and frame, world from local: the root on the floor and the heading.
    Frames(Vec<Vec<Placement>>),
}

/// The prototypes as recorded and as the morph sees them.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub world: Vec<Motion>,
    pub motions: Vec<Motion>,
    pub alignment: Alignment,
    /// Why it was aligned or not.
    pub decision: AlignDecision,
}

/// Each frame's world_from_local of `m`: its root on the floor and the way it faces; `None`
/// without a left/right pair or without a root in any frame (a missing root is bridged).
pub fn frame_track(m: &Motion) -> Option<Vec<Placement>> {
    let headings = super::heading_track(m)?;
    let roots = super::bridged_root_path(m)?;
    Some(
        headings
            .into_iter()
            .zip(roots)
            .map(|(heading_rad, offset_m)| Placement {
                heading_rad,
                offset_m,
            })
            .collect(),
    )
}

/// How much more than facing `reference` the way it does `m` must turn to travel the way the
/// reference travels, in quarter turns: half a turn for a walk backwards against a walk
/// forward, none for takes that travel the way they face alike (or hardly travel). Found as the
/// difference between the whole-take fit of the root paths ([`super::fit`]) and the mean
/// difference of the headings over normalised time, rounded to a quarter turn when it is within
/// [`MAX_TRAVEL_SKEW_RAD`] of one.
fn travel_offset(
    reference: &Motion,
    reference_track: &[Placement],
    m: &Motion,
    track: &[Placement],
) -> f64 {
    use std::f64::consts::FRAC_PI_2;
    let min_travel_m = 0.2 * super::figure_height(m);
    let (a, b) = (super::root_path(reference), super::root_path(m));
    if super::path_length_m(&a) < 2.0 * min_travel_m
        || super::path_length_m(&b) < 2.0 * min_travel_m
    {
        return 0.0;
    }
    let turn = super::fit(&a, &b, min_travel_m).heading_rad;
    let headings =
        |t: &[Placement]| -> Vec<[f64; 2]> { t.iter().map(|p| [p.heading_rad, 0.0]).collect() };
    let (ha, hb) = (
        super::resampled(&headings(reference_track), 64),
        super::resampled(&headings(track), 64),
    );
    let (mut s, mut c) = (0.0, 0.0);
    for (x, y) in ha.iter().zip(&hb) {
        let d = x[0] - y[0];
        s += d.sin();
        c += d.cos();
    }
    let facing_turn = s.atan2(c);
    let extra = super::wrap(turn - facing_turn);
    let quarters = (extra / FRAC_PI_2).round() * FRAC_PI_2;
    // A walk that travels diagonally to the way it faces (as Bandai's walks to the left do, at
    // 11-49° off) is no quarter turn from the reference: it is taken by the way it faces, as
    // its body says, rather than turned a quarter by a few degrees either side of 45° (a sad
    // walk to the left was, and `estimate` fitted it at a residual of 97).
    if (extra - quarters).abs() <= MAX_TRAVEL_SKEW_RAD {
        quarters
    } else {
        0.0
    }
}

/// How far from a whole quarter turn the way of travel may differ between two takes for one to
/// be turned by that quarter (an eighth of a quarter turn either side of it is still the same
/// way: a walk backwards that drifts, a side step that leans).
const MAX_TRAVEL_SKEW_RAD: f64 = std::f64::consts::FRAC_PI_8;

/// `track` turned so that its local frame turns `offset_rad` more.
fn turned_by(track: Vec<Placement>, offset_rad: f64) -> Vec<Placement> {
    track
        .into_iter()
        .map(|p| Placement {
            heading_rad: p.heading_rad - offset_rad,
            ..p
        })
        .collect()
}

/// The prototypes as the morph sees them: when [`decide`] says so for `mode` (bodies that
/// travel, by default), bodies in their frame-by-frame local frames (or, without a heading,
/// aligned once to the first prototype); else as recorded.
pub fn prepare(prototypes: Vec<Motion>, mode: AlignMode) -> Prepared {
    let decision = decide(&prototypes, mode);
    if !decision.align {
        return Prepared {
            motions: prototypes.clone(),
            world: prototypes,
            alignment: Alignment::None,
            decision,
        };
    }
    let tracks: Option<Vec<Vec<Placement>>> = prototypes.iter().map(frame_track).collect();
    let (motions, alignment) = match tracks {
        Some(mut tracks) => {
            for p in 1..tracks.len() {
                let offset = travel_offset(&prototypes[0], &tracks[0], &prototypes[p], &tracks[p]);
                tracks[p] = turned_by(std::mem::take(&mut tracks[p]), offset);
            }
            let local = prototypes
                .iter()
                .zip(&tracks)
                .map(|(m, t)| placed_frames(m, &|f| t[f].inverse()))
                .collect();
            (local, Alignment::Frames(tracks))
        }
        None => {
            let ps = placements(&prototypes);
            let aligned = prototypes
                .iter()
                .zip(&ps)
                .map(|(m, p)| placed(m, &p.inverse()))
                .collect();
            (aligned, Alignment::Whole(ps))
        }
    };
    Prepared {
        world: prototypes,
        motions,
        alignment,
        decision,
    }
}

/// The placement of `track` at fractional frame `x`.
pub(crate) fn track_at(track: &[Placement], x: f64) -> Placement {
    let (i, j, t) = crate::time_axis::bracket(track.len(), x);
    let (a, b) = (track[i], track[j]);
    Placement {
        heading_rad: a.heading_rad + t * (b.heading_rad - a.heading_rad),
        offset_m: [
            a.offset_m[0] + t * (b.offset_m[0] - a.offset_m[0]),
            a.offset_m[1] + t * (b.offset_m[1] - a.offset_m[1]),
        ],
    }
}

impl Alignment {
    pub fn is_aligned(&self) -> bool {
        !matches!(self, Alignment::None)
    }

    /// Each prototype's heading in each of its frames (radians; 0 when not aligned).
    pub fn headings(&self, world: &[Motion]) -> Vec<Vec<f64>> {
        world
            .iter()
            .enumerate()
            .map(|(p, m)| match self {
                Alignment::None => vec![0.0; m.frame_count()],
                Alignment::Whole(ps) => {
                    vec![ps.get(p).map_or(0.0, |q| q.heading_rad); m.frame_count()]
                }
                Alignment::Frames(tracks) => tracks[p].iter().map(|q| q.heading_rad).collect(),
            })
            .collect()
    }

    /// A performance in the frame the model's prototypes were brought to (for analysis).
    pub fn performance(&self, reference: &Motion, performance: &Motion) -> Motion {
        match self {
            Alignment::None => performance.clone(),
            Alignment::Whole(_) => super::to_reference(reference, performance),
            Alignment::Frames(_) => match self.performance_track(reference, performance) {
                Some(t) => placed_frames(performance, &|f| t[f].inverse()),
                None => super::to_reference(reference, performance),
            },
        }
    }

    /// With alignment frame by frame, the performance's world_from_local per frame as
    /// [`Self::performance`] takes it out (turned as the prototypes' are against the first);
    /// `None` otherwise, or where the performance has no track.
    pub fn performance_track(
        &self,
        reference: &Motion,
        performance: &Motion,
    ) -> Option<Vec<Placement>> {
        let Alignment::Frames(tracks) = self else {
            return None;
        };
        let t = frame_track(performance)?;
        let offset = travel_offset(reference, tracks.first()?, performance, &t);
        Some(turned_by(t, offset))
    }

    /// With alignment frame by frame, each prototype's world_from_local per frame.
    pub fn prototype_tracks(&self) -> Option<&[Vec<Placement>]> {
        match self {
            Alignment::Frames(tracks) => Some(tracks),
            _ => None,
        }
    }

    /// Where the result stands in each of its `frames` (made with the expanded `weights`, the
    /// first of them of `first_primitive`): `None` when not aligned. Alignment frame by frame
    /// needs the frames' `sources`; once per take does not.
    pub fn result_track(
        &self,
        first_primitive: usize,
        frames: usize,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
    ) -> Option<Vec<Placement>> {
        let w0 = weights.get(first_primitive)?;
        match self {
            Alignment::None => None,
            Alignment::Whole(ps) => Some(vec![blended(ps, w0); frames]),
            Alignment::Frames(tracks) => {
                let first = sources.first()?;
                let starts: Vec<Placement> = tracks
                    .iter()
                    .zip(&first.frames)
                    .map(|(t, &x)| track_at(t, x))
                    .collect();
                let mut now = blended(&starts, w0);
                let mut out = Vec::with_capacity(sources.len());
                out.push(now);
                for s in &sources[1..] {
                    let w = &weights[s.primitive];
                    let (mut turn, mut step) = (0.0, [0.0, 0.0]);
                    for ((t, &x), (&before, wp)) in
                        tracks.iter().zip(&s.frames).zip(s.previous.iter().zip(w))
                    {
                        let (a, b) = (track_at(t, before), track_at(t, x));
                        // The step in the prototype's own frame (as it faced before it).
                        let local = Placement {
                            heading_rad: -a.heading_rad,
                            offset_m: [0.0, 0.0],
                        }
                        .apply([b.offset_m[0] - a.offset_m[0], b.offset_m[1] - a.offset_m[1]]);
                        turn += wp * (b.heading_rad - a.heading_rad);
                        step = [step[0] + wp * local[0], step[1] + wp * local[1]];
                    }
                    let world_step = Placement {
                        heading_rad: now.heading_rad,
                        offset_m: [0.0, 0.0],
                    }
                    .apply(step);
                    now = Placement {
                        heading_rad: now.heading_rad + turn,
                        offset_m: [
                            now.offset_m[0] + world_step[0],
                            now.offset_m[1] + world_step[1],
                        ],
                    };
                    out.push(now);
                }
                Some(out)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::ground;
    use super::*;

    /// A walker with hips and thighs that walks `dist` metres along heading `dir`, then turns by
    /// `turn` over a second and walks on.
    fn walker(dir: f64, turn: f64, frames: usize) -> Motion {
        let names = ["Hips", "UpperLeg_L", "UpperLeg_R", "Head"]
            .map(String::from)
            .to_vec();
        let fps = 30.0;
        let mut pos = Vec::new();
        let (mut x, mut z, mut h) = (1.0, -2.0, dir);
        for f in 0..frames {
            let t = f as f64 / fps;
            if (3.0..4.0).contains(&t) {
                h += turn / fps;
            }
            x += 1.2 / fps * h.cos();
            z += 1.2 / fps * h.sin();
            // Left→right hip line along the heading + 90° (so the heading is the line's).
            let (s, c) = h.sin_cos();
            pos.extend([x, 0.95, z]);
            pos.extend([x - 0.1 * c, 0.9, z - 0.1 * s]);
            pos.extend([x + 0.1 * c, 0.9, z + 0.1 * s]);
            pos.extend([x, 1.7, z]);
        }
        Motion::new("w", fps, names, pos, None).unwrap()
    }

    /// A walker going straight along heading 0.2 rad, forwards or backwards, for `frames` at
    /// 30 fps: the way the body faces is [`walker`]'s.
    fn straight(backwards: bool, frames: usize) -> Motion {
        let way = if backwards { -1.0 } else { 1.0 };
        let mut m = walker(0.2, 0.0, frames);
        if backwards {
            // Walked back along the same line: every frame's root goes the other way.
            let hips = m.point_index("Hips").unwrap();
            let start = m.position(0, hips).unwrap();
            let mut p = m.positions_m().to_vec();
            for f in 0..m.frame_count() {
                let root = m.position(f, hips).unwrap();
                for q in 0..m.point_count() {
                    for c in [0, 2] {
                        p[(f * m.point_count() + q) * 3 + c] += (way - 1.0) * (root[c] - start[c]);
                    }
                }
            }
            let present = m.present().to_vec();
            m = m.with_positions(p, present).unwrap();
        }
        m
    }

    /// A walk backwards is half a turn from a walk forwards; a walk that travels 47° off the way
    /// it faces (a diagonal walk) is no quarter turn from it, one that travels 80° off is.
    #[test]
    fn walks_backwards_and_sideways_are_turned_and_diagonal_ones_not() {
        let reference = walker(0.0, 0.0, 240);
        let offset = |m: &Motion| {
            let (a, b) = (frame_track(&reference).unwrap(), frame_track(m).unwrap());
            travel_offset(&reference, &a, m, &b)
        };
        let pi = std::f64::consts::PI;
        assert_eq!(offset(&straight(false, 240)), 0.0);
        assert!((offset(&straight(true, 240)).abs() - pi).abs() < 1e-9);
        let crab = |skew_deg: f64| {
            let mut m = straight(false, 240);
            let hips = m.point_index("Hips").unwrap();
            let (s, c) = skew_deg.to_radians().sin_cos();
            let mut p = m.positions_m().to_vec();
            let start = m.position(0, hips).unwrap();
            for f in 0..m.frame_count() {
                let root = m.position(f, hips).unwrap();
                let (dx, dz) = (root[0] - start[0], root[2] - start[2]);
                let (nx, nz) = (c * dx - s * dz, s * dx + c * dz);
                for q in 0..m.point_count() {
                    p[(f * m.point_count() + q) * 3] += nx - dx;
                    p[(f * m.point_count() + q) * 3 + 2] += nz - dz;
                }
            }
            let present = m.present().to_vec();
            m = m.with_positions(p, present).unwrap();
            offset(&m)
        };
        assert_eq!(crab(47.0), 0.0);
        assert!((crab(80.0).abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }

    #[test]
    fn local_frames_round_trip_and_remove_the_turn() {
        let m = walker(0.3, std::f64::consts::PI, 240);
        let track = frame_track(&m).unwrap();
        let local = placed_frames(&m, &|f| track[f].inverse());
        let back = placed_frames(&local, &|f| track[f]);
        for (a, b) in m.positions_m().iter().zip(back.positions_m()) {
            assert!((a - b).abs() < 1e-9);
        }
        // In its own frame the walker stands at the origin.
        let hips = local.point_index("Hips").unwrap();
        for f in 0..local.frame_count() {
            let g = ground(local.up_axis, local.position(f, hips).unwrap());
            assert!(g[0].abs() < 1e-9 && g[1].abs() < 1e-9);
        }
    }
}
