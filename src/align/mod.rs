//! Alignment of prototypes before correspondence (after Kovar and Gleicher's registration):
//! bodies are expressed frame by frame in the frame of their root on the floor and their heading
//! (`track`: what the morph sees, and how its result's root is integrated from the weighted
//! prototypes' steps and turns); bodies without a left/right pair to face by are aligned once
//! per take, by a rotation about the vertical axis and a horizontal translation found by a 2-D
//! rigid (Procrustes) fit of the root path to the reference's ([`fit`], [`placements`]). Unit
//! weights leave a prototype exactly where it was recorded either way. Walks that travel in
//! opposite or perpendicular directions then blend like walks in one direction, instead of
//! averaging into a figure that stays in place with its shoulders squeezed together.
//!
//! Only bodies that travel are aligned by default ([`decide`]): arms, hands, pens and marker
//! sets without a body are morphed where they were recorded.
//!
//! The root is the hips or pelvis by name, else the points' centroid. A root that hardly
//! travels (less than a fifth of the figure's height) gives no direction: only the translation
//! is fitted. Skeletons are moved with their root joints, so bones stay rigid.

use glam::{DQuat, DVec3};
use serde::Serialize;

use crate::motion::{Motion, UpAxis};

mod decision;
mod heading;
mod track;

pub use decision::{
    decide, root_extent_m, AlignDecision, AlignMode, AlignReason, MIN_TRAVEL_HEIGHTS,
};
pub use heading::{has_heading, heading_track, hip_pair, side_pair, wrap};
pub(crate) use track::track_at;
pub use track::{frame_track, prepare, Alignment, Prepared};

/// Samples of a root path the fit compares (by normalised time).
const FIT_SAMPLES: usize = 64;
/// Headings that spread more than this (the weighted mean's resultant below it) are not
/// averaged: the most-weighted prototype's placement is used.
const MIN_RESULTANT: f64 = 0.5;

/// Where a motion stands: world_from_aligned, a rotation by `heading_rad` about the vertical
/// axis (counter-clockwise seen from above) and then a horizontal shift.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    pub heading_rad: f64,
    /// Horizontal shift, metres: (x, z) for Y-up motions, (x, y) for Z-up.
    pub offset_m: [f64; 2],
}

impl Placement {
    pub const IDENTITY: Placement = Placement {
        heading_rad: 0.0,
        offset_m: [0.0, 0.0],
    };

    /// `p` (horizontal coordinates) placed.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        self.apply_turned(self.heading_rad.sin_cos(), p)
    }

    /// [`Self::apply`] with the heading's sine and cosine given (once for many points).
    fn apply_turned(&self, (s, c): (f64, f64), p: [f64; 2]) -> [f64; 2] {
        [
            c * p[0] - s * p[1] + self.offset_m[0],
            s * p[0] + c * p[1] + self.offset_m[1],
        ]
    }

    /// The placement that undoes this one.
    pub fn inverse(&self) -> Placement {
        let back = Placement {
            heading_rad: -self.heading_rad,
            offset_m: [0.0, 0.0],
        };
        let o = back.apply(self.offset_m);
        Placement {
            heading_rad: -self.heading_rad,
            offset_m: [-o[0], -o[1]],
        }
    }
}

/// The 3-D rotation that turns horizontal coordinates by `heading_rad` as
/// [`Placement::apply`] does (counter-clockwise seen from above): about +Z for Z up, about -Y
/// for Y up (x towards z).
pub(crate) fn turn_about_up(up: UpAxis, heading_rad: f64) -> DQuat {
    match up {
        UpAxis::Y => DQuat::from_axis_angle(DVec3::Y, -heading_rad),
        UpAxis::Z => DQuat::from_axis_angle(DVec3::Z, heading_rad),
    }
}

/// A point's height along the up axis.
pub(crate) fn height(up: UpAxis, p: [f64; 3]) -> f64 {
    match up {
        UpAxis::Y => p[1],
        UpAxis::Z => p[2],
    }
}

/// Horizontal coordinates of a point, and back.
pub(crate) fn ground(up: UpAxis, p: [f64; 3]) -> [f64; 2] {
    match up {
        UpAxis::Y => [p[0], p[2]],
        UpAxis::Z => [p[0], p[1]],
    }
}

/// `p` with its ground coordinates replaced by `g`, its height kept.
pub(crate) fn with_ground(up: UpAxis, p: [f64; 3], g: [f64; 2]) -> [f64; 3] {
    match up {
        UpAxis::Y => [g[0], p[1], g[1]],
        UpAxis::Z => [g[0], g[1], p[2]],
    }
}

/// The root's horizontal path: the hips or pelvis by name, else the centroid of the points
/// (frames without a root sample left out).
pub fn root_path(m: &Motion) -> Vec<[f64; 2]> {
    let pelvis = pelvis(m);
    (0..m.frame_count())
        .filter_map(|f| root_at(m, pelvis, f))
        .collect()
}

/// The length of a path along the floor, m (the sum of its steps).
pub(crate) fn path_length_m(path: &[[f64; 2]]) -> f64 {
    path.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// The hips or pelvis point, by name (after a namespace such as Mixamo's `mixamorig:`).
pub(crate) fn pelvis(m: &Motion) -> Option<usize> {
    m.point_names().iter().position(|n| {
        let n = n.rsplit(':').next().unwrap_or(n).to_ascii_lowercase();
        n == "hips" || n == "hip" || n.contains("pelvis") || n.ends_with("_hips")
    })
}

/// The root on the floor in frame `f`: the `pelvis` point, else the centroid of the points.
pub(crate) fn root_at(m: &Motion, pelvis: Option<usize>, f: usize) -> Option<[f64; 2]> {
    match pelvis {
        Some(p) => m.position(f, p).map(|x| ground(m.up_axis, x)),
        None => {
            let points: Vec<[f64; 2]> = (0..m.point_count())
                .filter_map(|p| m.position(f, p).map(|x| ground(m.up_axis, x)))
                .collect();
            (!points.is_empty()).then(|| {
                let k = points.len() as f64;
                let s = points
                    .iter()
                    .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
                [s[0] / k, s[1] / k]
            })
        }
    }
}

/// The root on the floor in every frame of `m` ([`root_at`]), bridged over the frames that
/// lack it (linear inside, held at the ends: a marker capture loses its pelvis markers now and
/// then); `None` when no frame has it.
pub(crate) fn bridged_root_path(m: &Motion) -> Option<Vec<[f64; 2]>> {
    let pelvis = pelvis(m);
    let samples: Vec<Option<[f64; 2]>> = (0..m.frame_count())
        .map(|f| root_at(m, pelvis, f))
        .collect();
    let present: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let axis = |k: usize| -> Option<Vec<f64>> {
        let values: Vec<f64> = samples.iter().map(|s| s.map_or(0.0, |p| p[k])).collect();
        crate::signal::bridge_gaps(&values, &present)
    };
    let (x, z) = (axis(0)?, axis(1)?);
    Some(x.into_iter().zip(z).map(|(a, b)| [a, b]).collect())
}

/// `path` at `samples` evenly spaced normalised times.
pub(crate) fn resampled(path: &[[f64; 2]], samples: usize) -> Vec<[f64; 2]> {
    if path.is_empty() {
        return Vec::new();
    }
    (0..samples)
        .map(|k| {
            let x = k as f64 / (samples - 1).max(1) as f64 * (path.len() - 1) as f64;
            let i = (x.floor() as usize).min(path.len().saturating_sub(2));
            let t = x - i as f64;
            let (a, b) = (path[i], path[(i + 1).min(path.len() - 1)]);
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
        })
        .collect()
}

/// The placement that carries `path` onto `reference` best (least squares over normalised time):
/// a 2-D rigid fit; translation only when either path hardly travels (`min_travel_m`).
pub fn fit(reference: &[[f64; 2]], path: &[[f64; 2]], min_travel_m: f64) -> Placement {
    let (r, p) = (
        resampled(reference, FIT_SAMPLES),
        resampled(path, FIT_SAMPLES),
    );
    if r.is_empty() || p.is_empty() {
        return Placement::IDENTITY;
    }
    let mean = |v: &[[f64; 2]]| {
        let s = v.iter().fold([0.0, 0.0], |s, q| [s[0] + q[0], s[1] + q[1]]);
        [s[0] / v.len() as f64, s[1] / v.len() as f64]
    };
    let (mr, mp) = (mean(&r), mean(&p));
    let travel = |v: &[[f64; 2]], m: [f64; 2]| {
        v.iter()
            .map(|q| ((q[0] - m[0]).powi(2) + (q[1] - m[1]).powi(2)).sqrt())
            .fold(0.0, f64::max)
    };
    let heading = if travel(&r, mr) < min_travel_m || travel(&p, mp) < min_travel_m {
        0.0
    } else {
        let centred = |v: &[[f64; 2]], m: [f64; 2]| -> Vec<[f64; 2]> {
            v.iter().map(|q| [q[0] - m[0], q[1] - m[1]]).collect()
        };
        crate::linalg::kabsch_2d(&centred(&p, mp), &centred(&r, mr)).unwrap_or(0.0)
    };
    let rotated = Placement {
        heading_rad: heading,
        offset_m: [0.0, 0.0],
    }
    .apply(mp);
    Placement {
        heading_rad: heading,
        offset_m: [mr[0] - rotated[0], mr[1] - rotated[1]],
    }
}

/// `m` moved by `placement` (positions, and the skeleton's root joints).
pub fn placed(m: &Motion, placement: &Placement) -> Motion {
    placed_frames(m, &|_| *placement)
}

/// `m` with frame `f` moved by `placement(f)` (positions, and the skeleton's root joints).
pub fn placed_frames(m: &Motion, placement: &dyn Fn(usize) -> Placement) -> Motion {
    let n = m.point_count();
    let mut positions = Vec::with_capacity(m.frame_count() * n * 3);
    let mut present = Vec::with_capacity(m.frame_count() * n);
    for f in 0..m.frame_count() {
        let at = placement(f);
        let turn = at.heading_rad.sin_cos();
        for p in 0..n {
            match m.position(f, p) {
                Some(x) => {
                    let g = at.apply_turned(turn, ground(m.up_axis, x));
                    positions.extend(with_ground(m.up_axis, x, g));
                    present.push(true);
                }
                None => {
                    positions.extend([0.0; 3]);
                    present.push(false);
                }
            }
        }
    }
    let Ok(mut moved) = m.with_positions(positions, present) else {
        return m.clone();
    };
    if let Some(sk) = m.skeleton() {
        let poses: Vec<_> = (0..sk.frame_count())
            .map(|f| {
                let at = placement(f);
                let turn = turn_about_up(m.up_axis, at.heading_rad);
                let shift = with_ground(m.up_axis, [0.0; 3], at.offset_m);
                let shift = DVec3::from_array(shift) / sk.metres_per_unit;
                let mut pose = sk.local_pose(f);
                for (j, joint) in sk.joints.iter().enumerate() {
                    if joint.parent.is_none() {
                        let (t, q) = pose[j];
                        pose[j] = (turn * t + shift, turn * q);
                    }
                }
                pose
            })
            .collect();
        let skeleton = sk.with_poses(&poses, sk.frame_time_s);
        // Same frames by construction: the skeleton always fits.
        moved = match moved.with_skeleton(skeleton) {
            Ok(with_skeleton) => with_skeleton,
            Err(_) => return m.clone(),
        };
    }
    moved
}

/// Each prototype's placement relative to the first (the reference): the aligned prototypes
/// are `placed(prototype, &placement.inverse())`.
pub fn placements(prototypes: &[Motion]) -> Vec<Placement> {
    let Some(first) = prototypes.first() else {
        return Vec::new();
    };
    let reference = root_path(first);
    prototypes
        .iter()
        .map(|m| {
            let size = figure_height(m);
            fit(&reference, &root_path(m), 0.2 * size).inverse()
        })
        .collect()
}

/// A performance in the frame of the prototypes aligned to `reference` (the first prototype),
/// for analysis with an aligned model.
pub fn to_reference(reference: &Motion, performance: &Motion) -> Motion {
    let size = figure_height(performance);
    let fit = fit(&root_path(reference), &root_path(performance), 0.2 * size);
    placed(performance, &fit)
}

/// The figure's height: the median over (up to 50 sampled) frames of its points' vertical
/// extent (for the travel threshold here and the contact thresholds of `crate::quality`).
pub fn figure_height(m: &Motion) -> f64 {
    figure_height_of(m.frame_count(), m.point_count(), m.up_axis, &|f, p| {
        m.position(f, p)
    })
}

/// [`figure_height`] of `frames` frames of `points` points, each known or not.
pub(crate) fn figure_height_of(
    frames: usize,
    points: usize,
    up: UpAxis,
    position: &dyn Fn(usize, usize) -> Option<[f64; 3]>,
) -> f64 {
    let step = (frames / 50).max(1);
    let mut hs: Vec<f64> = (0..frames)
        .step_by(step)
        .filter_map(|f| {
            let ys: Vec<f64> = (0..points)
                .filter_map(|p| position(f, p).map(|x| height(up, x)))
                .collect();
            let lo = ys.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            (hi > lo).then_some(hi - lo)
        })
        .collect();
    hs.sort_by(f64::total_cmp);
    hs.get(hs.len() / 2).copied().unwrap_or(1.0)
}

/// Where the result of `weights` (one per prototype) stands: the weighted prototypes'
/// placements (their mean heading and shift), or the most-weighted prototype's where the
/// headings disagree too much to average.
pub fn blended(placements: &[Placement], weights: &[f64]) -> Placement {
    let (mut s, mut c, mut x, mut z, mut total) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (p, &w) in placements.iter().zip(weights) {
        s += w * p.heading_rad.sin();
        c += w * p.heading_rad.cos();
        x += w * p.offset_m[0];
        z += w * p.offset_m[1];
        total += w;
    }
    let most = weights
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .and_then(|(k, _)| placements.get(k).copied())
        .unwrap_or(Placement::IDENTITY);
    if total.abs() < 1e-9 || (s * s + c * c).sqrt() < MIN_RESULTANT * total.abs() {
        return most;
    }
    Placement {
        heading_rad: s.atan2(c),
        offset_m: [x / total, z / total],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walker along `dir` (radians from +x, counter-clockwise seen from above) from `start`:
    /// hips, two shoulders 0.4 m apart.
    fn walker(dir: f64, start: [f64; 2], frames: usize) -> Motion {
        let names = ["Hips", "Shoulder_L", "Shoulder_R"]
            .map(String::from)
            .to_vec();
        let (s, c) = dir.sin_cos();
        let mut pos = Vec::new();
        for f in 0..frames {
            let d = 0.02 * f as f64;
            let hips = [start[0] + c * d, start[1] + s * d];
            // Shoulders across the direction of travel.
            let across = [-s * 0.2, c * 0.2];
            pos.extend([hips[0], 0.95, hips[1]]);
            pos.extend([hips[0] + across[0], 1.45, hips[1] + across[1]]);
            pos.extend([hips[0] - across[0], 1.45, hips[1] - across[1]]);
        }
        Motion::new("w", 30.0, names, pos, None).unwrap()
    }

    #[test]
    fn the_hips_are_found_by_name_also_in_a_namespace() {
        let rename = |names: [&str; 3]| {
            let m = walker(0.0, [0.0, 0.0], 4);
            let positions = m.positions_m().to_vec();
            Motion::new("w", 30.0, names.map(String::from).to_vec(), positions, None).unwrap()
        };
        assert_eq!(
            pelvis(&rename(["Hips", "Shoulder_L", "Shoulder_R"])),
            Some(0)
        );
        // Mixamo's joints: until 2026-12-24 its hips went unfound and the root was the
        // points' centroid.
        let mixamo = [
            "mixamorig:Hips",
            "mixamorig:LeftShoulder",
            "mixamorig:RightShoulder",
        ];
        assert_eq!(pelvis(&rename(mixamo)), Some(0));
        assert_eq!(pelvis(&rename(["Spine", "Shoulder_L", "Shoulder_R"])), None);
    }

    #[test]
    fn opposite_walks_align_and_unit_weights_stay_where_they_were() {
        let a = walker(0.0, [0.0, 0.0], 120);
        let b = walker(std::f64::consts::PI, [5.0, 2.0], 120);
        let placements = placements(&[a.clone(), b.clone()]);
        assert!(placements[0].heading_rad.abs() < 1e-9);
        let aligned_b = placed(&b, &placements[1].inverse());
        for f in [0, 60, 119] {
            for p in 0..3 {
                let (x, y) = (a.position(f, p).unwrap(), aligned_b.position(f, p).unwrap());
                assert!(
                    (0..3).all(|c| (x[c] - y[c]).abs() < 1e-9),
                    "{f} {p}: {x:?} {y:?}"
                );
            }
        }
        // Placing the aligned motion back gives the recording.
        let back = placed(&aligned_b, &placements[1]);
        let worst = (0..b.frame_count())
            .flat_map(|f| (0..3).map(move |p| (f, p)))
            .map(|(f, p)| {
                let (x, y) = (b.position(f, p).unwrap(), back.position(f, p).unwrap());
                (0..3).map(|c| (x[c] - y[c]).abs()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-9);
        // Unit weights: that prototype's placement; opposite headings at 0.5: no average.
        assert_eq!(blended(&placements, &[0.0, 1.0]), placements[1]);
        assert_eq!(blended(&placements, &[0.6, 0.4]), placements[0]);
        let turned = [
            Placement::IDENTITY,
            Placement {
                heading_rad: 0.5,
                offset_m: [2.0, 0.0],
            },
        ];
        let half = blended(&turned, &[0.5, 0.5]);
        assert!((half.heading_rad - 0.25).abs() < 1e-9 && (half.offset_m[0] - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_root_that_does_not_travel_is_only_shifted() {
        let still = walker(0.0, [3.0, 1.0], 1);
        let p = fit(
            &root_path(&walker(0.0, [0.0, 0.0], 50)),
            &root_path(&still),
            0.3,
        );
        assert_eq!(p.heading_rad, 0.0);
        let i = Placement {
            heading_rad: 0.7,
            offset_m: [1.0, -2.0],
        };
        let round = i.inverse().apply(i.apply([0.3, 0.4]));
        assert!((round[0] - 0.3).abs() < 1e-12 && (round[1] - 0.4).abs() < 1e-12);
    }
}
