//! Key features for movement primitives (section 2.1): the reduced trajectory κ(t) of a few
//! "characteristic coordinates", its zero-velocity points κ_i, and the difference vectors
//! Δκ_i = κ_i − κ_{i−1} between successive key features.
//!
//! A zero of the velocity in at least one coordinate (footnote 1) is found with hysteresis, so
//! that sensor noise around zero does not make a feature per frame: per coordinate, the velocity
//! is *quiet* from where |v| falls below a low threshold until it rises above a high one. A short
//! quiet interval (a reversal) gives one feature at its smallest |v|; a long one (a rest) gives
//! two, where the movement stops and where it starts again. Coordinates that never move faster
//! than `min_speed` give none. Features of all coordinates closer than `merge_s` are merged.

mod page;

pub use page::{in_page_axes, lift_pen_ups, page_axes, PageAxes, PEN_LIFT_OF_SPREAD};

use serde::{Deserialize, Serialize};

use crate::motion::Motion;
use crate::signal::{bridge_gaps, smooth_and_velocity, SavGolParams, SignalError};

/// Ways to fail building κ or its features.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    #[error("no point named {name:?} for the characteristic coordinates (points: {available})")]
    UnknownPoint { name: String, available: String },
    #[error("point {name:?} has no valid sample at all")]
    NoSamples { name: String },
    #[error("no characteristic points given")]
    NoPoints,
    #[error(transparent)]
    Signal(#[from] SignalError),
    #[error("κ in the body's frame needs the body's heading, from a left/right pair of hips or shoulders, and {motion:?} has no such pair apart in any frame (points: {available})")]
    NoHeading { motion: String, available: String },
}

/// The axes κ's coordinates are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum KappaFrame {
    /// As recorded (of writing, with the pen lifted off the page while it is up,
    /// [`lift_pen_ups`]).
    #[default]
    World,
    /// Turned about the up axis by the body's heading in each frame (its left→right hip line,
    /// else shoulders, smoothed; [`crate::align::heading_track`]): a movement has the same
    /// coordinates whichever way the performer faces or travels, and a left-hand move still
    /// differs from its mirror image. Meant for points relative to another (`Hand-Hips`).
    Body,
    /// Of writing, each point's page ([`page_axes`]): across the line the way the writing
    /// goes, up the page and off it, lifted off it while the pen is up ([`in_page_axes`]). A
    /// word has the same coordinates on a tablet, a board or a page turned on the desk. A
    /// motion without a pen state is taken as always down: the plane its points move in.
    Page,
}

impl KappaFrame {
    /// The frame κ of `specs` is compared in unless asked otherwise: of writing (a motion with
    /// a pen state) its page; of a body with a heading (a left/right pair of hips or
    /// shoulders, [`crate::align::has_heading`]) whose points are all relative to another
    /// (`Hand_R-Hips`: the body's own movement, not where it goes) the body's frame, so that
    /// takes facing or travelling other ways match; else the recording's axes (an absolute
    /// point is where the body goes, in the room).
    pub fn natural(motion: &Motion, specs: &[PointSpec]) -> Self {
        if motion.pen_down().is_some() {
            KappaFrame::Page
        } else if !specs.is_empty()
            && specs.iter().all(|s| s.relative_to.is_some())
            && crate::align::has_heading(motion)
        {
            KappaFrame::Body
        } else {
            KappaFrame::World
        }
    }
}

/// One characteristic point, optionally relative to another (hands relative to shoulders).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointSpec {
    pub point: usize,
    pub relative_to: Option<usize>,
}

/// Resolves names such as `RHand` or `RHand-RShoulder` (point minus point).
pub fn parse_point_specs(motion: &Motion, names: &[&str]) -> Result<Vec<PointSpec>, FeatureError> {
    if names.is_empty() {
        return Err(FeatureError::NoPoints);
    }
    let unknown = |name: &str| FeatureError::UnknownPoint {
        name: name.to_string(),
        available: motion.point_names().join(", "),
    };
    names
        .iter()
        .map(|name| {
            if let Some(point) = motion.point_index(name) {
                return Ok(PointSpec {
                    point,
                    relative_to: None,
                });
            }
            for (at, _) in name.match_indices('-') {
                let (a, b) = (&name[..at], &name[at + 1..]);
                if let (Some(point), Some(rel)) = (motion.point_index(a), motion.point_index(b)) {
                    return Ok(PointSpec {
                        point,
                        relative_to: Some(rel),
                    });
                }
            }
            Err(unknown(name))
        })
        .collect()
}

/// κ(t): frame-major, `3 * specs.len()` coordinates per frame, gaps bridged, in the motion's
/// [`KappaFrame::natural`] frame.
pub fn reduced_trajectory(motion: &Motion, specs: &[PointSpec]) -> Result<Vec<f64>, FeatureError> {
    reduced_trajectory_in(motion, specs, KappaFrame::natural(motion, specs))
}

/// κ(t) with its coordinates in `frame`'s axes. Of writing (a motion with a pen state) each
/// point is lifted off the page while the pen is up ([`lift_pen_ups`]).
pub fn reduced_trajectory_in(
    motion: &Motion,
    specs: &[PointSpec],
    frame: KappaFrame,
) -> Result<Vec<f64>, FeatureError> {
    let mut kappa = world_trajectory(motion, specs)?;
    let dims = specs.len() * 3;
    if frame == KappaFrame::Page {
        let always = vec![true; motion.frame_count()];
        in_page_axes(
            &mut kappa,
            dims,
            motion.pen_down().unwrap_or(&always),
            motion.up_axis.vector(),
        );
        return Ok(kappa);
    }
    if let Some(pen_down) = motion.pen_down() {
        lift_pen_ups(&mut kappa, dims, pen_down, motion.up_axis.vector());
    }
    if frame == KappaFrame::Body {
        let heading =
            crate::align::heading_track(motion).ok_or_else(|| FeatureError::NoHeading {
                motion: motion.name.clone(),
                available: motion.point_names().join(", "),
            })?;
        let up = motion.up_axis;
        for (values, &h) in kappa.chunks_exact_mut(dims.max(1)).zip(&heading) {
            // The ground coordinates the heading was measured in, turned by −heading: the
            // left→right line lies along the first one in every frame.
            let (sin, cos) = h.sin_cos();
            for p in values.chunks_exact_mut(3) {
                let point = [p[0], p[1], p[2]];
                let [x, y] = crate::align::ground(up, point);
                let turned =
                    crate::align::with_ground(up, point, [cos * x + sin * y, -sin * x + cos * y]);
                p.copy_from_slice(&turned);
            }
        }
    }
    Ok(kappa)
}

fn world_trajectory(motion: &Motion, specs: &[PointSpec]) -> Result<Vec<f64>, FeatureError> {
    let frames = motion.frame_count();
    let n = motion.point_count();
    let channel = |p: usize, axis: usize| -> Result<Vec<f64>, FeatureError> {
        let values: Vec<f64> = (0..frames)
            .map(|f| motion.positions_m()[(f * n + p) * 3 + axis])
            .collect();
        let present: Vec<bool> = (0..frames).map(|f| motion.is_present(f, p)).collect();
        bridge_gaps(&values, &present).ok_or_else(|| FeatureError::NoSamples {
            name: motion.point_names()[p].clone(),
        })
    };
    let dims = specs.len() * 3;
    let mut kappa = vec![0.0; frames * dims];
    for (s, spec) in specs.iter().enumerate() {
        for axis in 0..3 {
            let mut v = channel(spec.point, axis)?;
            if let Some(rel) = spec.relative_to {
                for (x, r) in v.iter_mut().zip(channel(rel, axis)?) {
                    *x -= r;
                }
            }
            for f in 0..frames {
                kappa[f * dims + s * 3 + axis] = v[f];
            }
        }
    }
    Ok(kappa)
}

/// Thresholds of the zero-velocity detection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyFeatureParams {
    pub savgol: SavGolParams,
    /// Leaving quiet: |v| above this fraction of the coordinate's robust peak speed.
    pub high_fraction: f64,
    /// Entering quiet: |v| below this fraction.
    pub low_fraction: f64,
    /// Speed (units/s) below which a coordinate is considered not to move at all.
    pub min_speed: f64,
    /// A quiet interval longer than this is a rest (two features: stop and start).
    pub rest_s: f64,
    /// Features closer than this are one.
    pub merge_s: f64,
    /// Successive features closer in κ than this fraction of the median |Δκ| are one
    /// ([`collapse_holds`]).
    pub hold_fraction: f64,
}

impl Default for KeyFeatureParams {
    fn default() -> Self {
        Self {
            savgol: SavGolParams::default(),
            high_fraction: 0.15,
            low_fraction: 0.05,
            min_speed: 0.01,
            rest_s: 0.2,
            merge_s: 0.06,
            hold_fraction: 0.1,
        }
    }
}

/// Key features of a trajectory: their frames and κ values.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyFeatures {
    pub dims: usize,
    pub frames: Vec<usize>,
    /// κ at each feature, `dims` values each.
    pub values: Vec<f64>,
}

impl KeyFeatures {
    pub fn len(&self) -> usize {
        self.frames.len()
    }
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
    pub fn value(&self, i: usize) -> &[f64] {
        &self.values[i * self.dims..(i + 1) * self.dims]
    }
    /// Δκ_i = κ_i − κ_{i−1}, for i ≥ 1.
    pub fn difference(&self, i: usize) -> Vec<f64> {
        self.value(i)
            .iter()
            .zip(self.value(i - 1))
            .map(|(a, b)| a - b)
            .collect()
    }
    /// The features at `frames` (any order; sorted, duplicates removed) with κ read from `kappa`.
    pub fn at_frames(kappa: &[f64], dims: usize, mut frames: Vec<usize>) -> Self {
        frames.sort_unstable();
        frames.dedup();
        let values = frames
            .iter()
            .flat_map(|&f| kappa[f * dims..(f + 1) * dims].iter().copied())
            .collect();
        Self {
            dims,
            frames,
            values,
        }
    }
}

/// Collapses runs of successive features that κ barely moves between (|Δκ| below `fraction`
/// of the median |Δκ|) into one: the stop and start of a short hold are one event, and a hold
/// found as two features in one performance and one in another must not decide a match. A run
/// that holds the first feature becomes its last one (where the movement begins), one that holds
/// the last feature its first one, and any other run its middle feature.
pub fn collapse_holds(features: &KeyFeatures, fraction: f64) -> KeyFeatures {
    let n = features.len();
    if n < 3 {
        return features.clone();
    }
    let step = |i: usize| {
        features
            .difference(i)
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
    };
    let mut steps: Vec<f64> = (1..n).map(step).collect();
    steps.sort_by(f64::total_cmp);
    let threshold = fraction * steps[steps.len() / 2];
    let mut keep: Vec<usize> = Vec::new();
    let mut start = 0;
    for i in 1..=n {
        if i < n && step(i) < threshold {
            continue; // feature i joins the group that started at `start`
        }
        let end = i - 1;
        // A hold at the start ends where the movement begins; one at the end starts where it
        // stops; one in between is represented by its middle.
        keep.push(if start == 0 {
            end
        } else if end == n - 1 {
            start
        } else {
            (start + end) / 2
        });
        start = i;
    }
    let frames: Vec<usize> = keep.iter().map(|&k| features.frames[k]).collect();
    let values = keep
        .iter()
        .flat_map(|&k| features.value(k).iter().copied())
        .collect();
    KeyFeatures {
        dims: features.dims,
        frames,
        values,
    }
}

/// Smoothed κ and its velocity.
pub struct Kinematics {
    pub dims: usize,
    /// κ as given (unsmoothed).
    pub raw: Vec<f64>,
    pub smooth: Vec<f64>,
    pub velocity: Vec<f64>,
}

pub fn kinematics(
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &KeyFeatureParams,
) -> Result<Kinematics, FeatureError> {
    let (smooth, velocity) = smooth_and_velocity(kappa, dims, fps, params.savgol)?;
    Ok(Kinematics {
        dims,
        raw: kappa.to_vec(),
        smooth,
        velocity,
    })
}

/// Zero-velocity frames of κ (sorted). Frames within `merge_s` of the first or last frame are
/// left out (the recording's ends stand for them).
///
/// Two sources: each coordinate's speed |v_c| (reversals and stops of that coordinate) and the
/// speed of κ as a whole (rests of the whole movement). Where both give a feature within
/// `merge_s`, the whole-movement rest wins; other close features are averaged.
pub fn zero_velocity_frames(k: &Kinematics, fps: f64, params: &KeyFeatureParams) -> Vec<usize> {
    let dims = k.dims;
    let frames = k.velocity.len().checked_div(dims).unwrap_or(0);
    let mut coordinate_features = Vec::new();
    for c in 0..dims {
        let velocity: Vec<f64> = (0..frames).map(|f| k.velocity[f * dims + c]).collect();
        reversal_features(&velocity, params, &mut coordinate_features);
    }
    // Rests are found on a velocity smoothed over twice the window: the noise of a derivative
    // falls with the window's length to the power 1.5, and a rest's edges need a low threshold.
    let wide = SavGolParams {
        window_s: params.savgol.window_s * 2.0,
        ..params.savgol
    };
    let rest_velocity = smooth_and_velocity(&k.smooth, dims, fps, wide)
        .map(|(_, v)| v)
        .unwrap_or_else(|_| k.velocity.clone());
    let total: Vec<f64> = (0..frames)
        .map(|f| {
            rest_velocity[f * dims..(f + 1) * dims]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let mut rest_features = Vec::new();
    let mut rests = Vec::new();
    // The edges of rests are refined on the unsmoothed κ: smoothing leaks a movement's start
    // half a window back into the rest.
    quiet_features(
        &total,
        Some((&k.raw, dims)),
        fps,
        params,
        &mut rest_features,
        &mut rests,
    );
    let merge = (params.merge_s * fps).round() as usize;
    // A coordinate's own stop or start next to a rest of the whole movement is the same event,
    // found less precisely.
    let near_rest = ((params.rest_s * fps).round() as usize).max(merge);
    coordinate_features.retain(|f| {
        !rest_features.iter().any(|r| r.abs_diff(*f) <= near_rest)
            && !rests.iter().any(|(a, b)| (a..=b).contains(&f))
    });
    coordinate_features.sort_unstable();
    let mut all = merge_close(coordinate_features, merge);
    all.extend(rest_features);
    all.sort_unstable();
    all.dedup();
    // Features this close to the first or last frame are those frames.
    all.into_iter()
        .filter(|&f| f > merge && f + merge + 1 < frames)
        .collect()
}

/// Zero crossings of one coordinate's velocity between two excursions of opposite sign, each
/// beyond the high threshold (the hysteresis that keeps noise from making features).
fn reversal_features(velocity: &[f64], params: &KeyFeatureParams, out: &mut Vec<usize>) {
    let mut sorted: Vec<f64> = velocity.iter().map(|v| v.abs()).collect();
    sorted.sort_by(f64::total_cmp);
    let peak = sorted.get(sorted.len() * 95 / 100).copied().unwrap_or(0.0);
    if peak < params.min_speed {
        return;
    }
    let high = (params.high_fraction * peak).max(params.min_speed);
    // (sign, last frame) of the latest excursion beyond ±high.
    let mut last: Option<(bool, usize)> = None;
    for (f, &v) in velocity.iter().enumerate() {
        if v.abs() <= high {
            continue;
        }
        let positive = v > 0.0;
        if let Some((was_positive, end)) = last {
            if was_positive != positive {
                // The crossing nearest to the middle of the quiet stretch, else its smallest |v|.
                let middle = (end + f) / 2;
                let crossing = (end..f)
                    .filter(|&g| (velocity[g] > 0.0) != (velocity[g + 1] > 0.0))
                    .min_by_key(|&g| g.abs_diff(middle));
                let at = crossing.unwrap_or_else(|| {
                    (end..f)
                        .min_by(|&a, &b| velocity[a].abs().total_cmp(&velocity[b].abs()))
                        .unwrap_or(end)
                });
                out.push(at);
            }
        }
        last = Some((positive, f));
    }
}

/// Features of one speed signal: per quiet interval between movements, one at the smallest
/// speed (a reversal) or, for a rest longer than `rest_s`, where the movement stops and where
/// it starts again, located with a fine threshold just above the noise and, where the positions
/// are given, refined by [`refine_rest_edge`].
fn quiet_features(
    speed: &[f64],
    positions: Option<(&[f64], usize)>,
    fps: f64,
    params: &KeyFeatureParams,
    out: &mut Vec<usize>,
    rests: &mut Vec<(usize, usize)>,
) {
    let frames = speed.len();
    let mut sorted = speed.to_vec();
    sorted.sort_by(f64::total_cmp);
    let peak = sorted.get(frames * 95 / 100).copied().unwrap_or(0.0);
    if peak < params.min_speed {
        return;
    }
    let high = (params.high_fraction * peak).max(params.min_speed);
    let low = (params.low_fraction * peak)
        .max(params.min_speed * 0.3)
        .min(high);
    // Noise level: the median speed of the quiet frames.
    let quiet: Vec<f64> = sorted.iter().copied().take_while(|v| *v < low).collect();
    let noise = quiet.get(quiet.len() / 2).copied().unwrap_or(0.0);
    let fine = (0.02 * peak).max(3.0 * noise).min(low);
    let rest_frames = (params.rest_s * fps).round() as usize;
    let mut quiet_start: Option<usize> = if speed[0] < high { Some(0) } else { None };
    let mut moved_before = false;
    let mut emit =
        |start: usize, end: usize, moved_before: bool, moves_after: bool, out: &mut Vec<usize>| {
            if end <= start {
                return;
            }
            if end - start > rest_frames {
                rests.push((start, end - 1));
                if moved_before {
                    let stop = (start..end).find(|&f| speed[f] < fine).unwrap_or(start);
                    let refined = positions.and_then(|(p, dims)| {
                        refine_rest_edge(p, dims, speed, low, start, end, Edge::Stop)
                    });
                    out.push(refined.unwrap_or(stop));
                }
                if moves_after {
                    let onset = (start..end)
                        .rev()
                        .find(|&f| speed[f] < fine)
                        .unwrap_or(end - 1);
                    let refined = positions.and_then(|(p, dims)| {
                        refine_rest_edge(p, dims, speed, low, start, onset, Edge::Onset)
                    });
                    out.push(refined.unwrap_or(onset));
                }
            } else if moved_before && moves_after {
                let best = (start..end)
                    .min_by(|&a, &b| speed[a].total_cmp(&speed[b]))
                    .unwrap_or(start);
                out.push(best);
            }
        };
    for (f, &v) in speed.iter().enumerate() {
        match quiet_start {
            None if v < low => quiet_start = Some(f),
            Some(start) if v > high => {
                emit(start, f, moved_before, true, out);
                quiet_start = None;
                moved_before = true;
            }
            _ => {}
        }
    }
    if let Some(start) = quiet_start {
        emit(start, frames, moved_before, false, out);
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Edge {
    /// Movement starts after the rest.
    Onset,
    /// Movement stops before the rest.
    Stop,
}

/// Where a smooth movement leaves (or reaches) a rest, from the displacement d(t) away from the
/// rest position: a movement that starts with zero velocity and acceleration (as minimum-jerk
/// movements do) moves d ∝ (t − t0)³ at first, so the times t1, t2 at which d crosses a level
/// just above the rest's jitter and five times that level give t0 = (r·t1 − t2) / (r − 1) with
/// r = 5^(1/3). Thresholds of speed alone find the edge late (early for a stop) by 5-10 % of the
/// move.
///
/// For an onset the rest is `rest_begin..=rest_end` (its last frame found by speed); for a stop
/// it is `rest_begin..rest_end` (its first frame found by speed).
fn refine_rest_edge(
    positions: &[f64],
    dims: usize,
    speed: &[f64],
    low: f64,
    rest_begin: usize,
    rest_end: usize,
    edge: Edge,
) -> Option<usize> {
    let frames = speed.len();
    let at = |f: usize| &positions[f * dims..(f + 1) * dims];
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    // The rest position is the mean of the rest's middle third; the displacement is followed
    // from the rest's middle outwards (the edge found by speed may already be late).
    let (lo, hi) = match edge {
        Edge::Onset => (rest_begin, rest_end),
        Edge::Stop => (rest_begin, rest_end.saturating_sub(1)),
    };
    if hi <= lo {
        return None;
    }
    let third = (hi - lo) / 3;
    let middle = (lo + hi) / 2;
    let rest: Vec<usize> = (lo + third..=hi - third).collect();
    let away: Vec<usize> = match edge {
        Edge::Onset => (middle..frames).collect(),
        Edge::Stop => (0..=middle).rev().collect(),
    };
    if rest.is_empty() || away.len() < 3 {
        return None;
    }
    let mut r = vec![0.0; dims];
    for &f in &rest {
        for (c, v) in at(f).iter().enumerate() {
            r[c] += v / rest.len() as f64;
        }
    }
    // Amplitude: displacement where this move next comes (nearly) to rest.
    let mut end_k = away.len() - 1;
    let mut seen_fast = false;
    for (k, &f) in away.iter().enumerate() {
        if speed[f] > 2.0 * low {
            seen_fast = true;
        } else if seen_fast && speed[f] < low {
            end_k = k;
            break;
        }
    }
    let d: Vec<f64> = away[..=end_k].iter().map(|&f| dist(at(f), &r)).collect();
    let amplitude = d.iter().cloned().fold(0.0, f64::max);
    if amplitude <= 0.0 {
        return None;
    }
    let crossing = |level: f64| -> Option<f64> {
        let k = d.iter().position(|&v| v > level)?;
        if k == 0 {
            return Some(0.0);
        }
        let (a, b) = (d[k - 1], d[k]);
        Some((k - 1) as f64 + (level - a) / (b - a))
    };
    // Levels above the rest's own jitter: 6 standard deviations (at least 0.5 % of the move),
    // and five times that, within the first half of the move.
    let rest_d: Vec<f64> = rest.iter().map(|&f| dist(at(f), &r)).collect();
    let jitter = (rest_d.iter().map(|v| v * v).sum::<f64>() / rest_d.len() as f64).sqrt();
    let level = (6.0 * jitter).max(0.005 * amplitude);
    if 5.0 * level > 0.5 * amplitude {
        return None;
    }
    let t1 = crossing(level)?;
    let t2 = crossing(5.0 * level)?;
    let ratio = 5f64.powf(1.0 / 3.0);
    let t0 = ((ratio * t1 - t2) / (ratio - 1.0)).clamp(0.0, t1);
    let k0 = t0.round() as usize;
    Some(away[k0.min(away.len() - 1)])
}

fn merge_close(sorted: Vec<usize>, within: usize) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(sorted.len());
    let mut cluster: Vec<usize> = Vec::new();
    for f in sorted {
        if let Some(&first) = cluster.first() {
            if f - first > within {
                out.push(cluster.iter().sum::<usize>() / cluster.len());
                cluster.clear();
            }
        }
        cluster.push(f);
    }
    if !cluster.is_empty() {
        out.push(cluster.iter().sum::<usize>() / cluster.len());
    }
    out
}

/// The key features of a whole recording: its zero-velocity points plus its first and last
/// frame, with κ taken from the smoothed trajectory.
pub fn key_features(
    kappa: &[f64],
    dims: usize,
    fps: f64,
    params: &KeyFeatureParams,
) -> Result<(KeyFeatures, Kinematics), FeatureError> {
    let k = kinematics(kappa, dims, fps, params)?;
    let frames = kappa.len() / dims.max(1);
    let mut at = zero_velocity_frames(&k, fps, params);
    if frames > 0 {
        at.push(0);
        at.push(frames - 1);
    }
    let features = KeyFeatures::at_frames(&k.smooth, dims, at);
    Ok((collapse_holds(&features, params.hold_fraction), k))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimum-jerk move from a to b over `n` frames.
    fn min_jerk(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let s = i as f64 / (n - 1) as f64;
                a + (b - a) * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
            })
            .collect()
    }

    #[test]
    fn reversals_and_rests_become_features_noise_does_not() {
        let fps = 100.0;
        // out 0 -> 0.3 (50 frames), back to 0.1 (40), rest 60 frames, to 0.4 (50).
        let mut x = min_jerk(0.0, 0.3, 50);
        x.extend(min_jerk(0.3, 0.1, 41).into_iter().skip(1));
        x.extend(std::iter::repeat_n(0.1, 60));
        x.extend(min_jerk(0.1, 0.4, 50));
        let mut seed = 7u64;
        let kappa: Vec<f64> = x
            .iter()
            .flat_map(|&v| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let n = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.001;
                [v + n, 0.5, 0.0]
            })
            .collect();
        let params = KeyFeatureParams::default();
        let (features, k) = key_features(&kappa, 3, fps, &params).unwrap();
        // Zero velocities: the reversal near frame 49, the rest's stop at 89 and start at 149
        // (located within 3 frames although the speed threshold alone is 5-10 frames off).
        let zeros = zero_velocity_frames(&k, fps, &params);
        let near = |target: usize, tol: usize| zeros.iter().any(|&g| g.abs_diff(target) <= tol);
        assert!(near(49, 3) && near(89, 3) && near(149, 3), "{zeros:?}");
        assert_eq!(zeros.len(), 3, "{zeros:?}");
        // As key features the rest is one event (its stop), between the recording's ends.
        let f = &features.frames;
        assert_eq!(f.len(), 4, "{f:?}");
        assert_eq!((f[0], f[3]), (0, x.len() - 1));
        assert!(f[2].abs_diff(89) <= 3, "{f:?}");
        let d = features.difference(1);
        assert!((d[0] - 0.3).abs() < 0.01, "{d:?}");
    }

    /// A hand moving forward and to the left of a figure, recorded facing two other ways: in
    /// the body's frame κ is the same (within rounding), and its mirror image is not.
    #[test]
    fn the_body_frame_follows_the_heading() {
        let record = |turn: f64, mirror: f64| {
            let (s, c) = turn.sin_cos();
            let names: Vec<String> = ["LeftUpLeg", "RightUpLeg", "Hips", "Hand"]
                .map(String::from)
                .to_vec();
            let mut positions = Vec::new();
            for f in 0..50 {
                let t = f as f64 / 49.0;
                // Body coordinates (left→right along x, forward along -z, Y up).
                let points = [
                    [-0.1, 0.9, 0.0],
                    [0.1, 0.9, 0.0],
                    [0.0, 0.9, 0.0],
                    [mirror * (-0.2 - 0.2 * t), 1.2, -0.3 * t],
                ];
                for p in points {
                    // Turned about +Y by `turn`, and moved 2 m away.
                    positions.extend([c * p[0] + s * p[2] + 2.0, p[1], -s * p[0] + c * p[2]]);
                }
            }
            let m = Motion::new("hand", 50.0, names, positions, None).unwrap();
            let specs = parse_point_specs(&m, &["Hand-Hips"]).unwrap();
            reduced_trajectory_in(&m, &specs, KappaFrame::Body).unwrap()
        };
        let a = record(0.0, 1.0);
        for turn in [1.2, -2.5] {
            let b = record(turn, 1.0);
            let worst = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-9, "turned {turn}: {worst}");
        }
        let mirrored = record(0.0, -1.0);
        assert!(
            (mirrored[0] - a[0]).abs() > 0.3,
            "{} vs {}",
            mirrored[0],
            a[0]
        );
    }

    #[test]
    fn each_motion_is_compared_in_its_natural_frame() {
        let names: Vec<String> = ["LeftUpLeg", "RightUpLeg", "Hips", "Hand"]
            .map(String::from)
            .to_vec();
        let positions: Vec<f64> = (0..20)
            .flat_map(|f| {
                let t = f as f64 * 0.01;
                [-0.1, 0.9, t, 0.1, 0.9, t, 0.0, 0.9, t, 0.3, 1.2, t]
            })
            .collect();
        let body = Motion::new("body", 50.0, names.clone(), positions.clone(), None).unwrap();
        let natural = |m: &Motion, points: &[&str]| {
            KappaFrame::natural(m, &parse_point_specs(m, points).unwrap())
        };
        assert_eq!(natural(&body, &["Hand-Hips"]), KappaFrame::Body);
        // An absolute point is where the body goes: as recorded.
        assert_eq!(natural(&body, &["Hand-Hips", "Hips"]), KappaFrame::World);
        // No left/right pair to take a heading from.
        let renamed: Vec<String> = ["A", "B", "Hips", "Hand"].map(String::from).to_vec();
        let blob = Motion::new("blob", 50.0, renamed, positions.clone(), None).unwrap();
        assert_eq!(natural(&blob, &["Hand-Hips"]), KappaFrame::World);
        // Left and right hips in one place: no heading either.
        let still: Vec<f64> = positions
            .chunks_exact(3)
            .enumerate()
            .flat_map(|(i, p)| {
                if i % 4 < 2 {
                    [0.0, 0.9, 0.0]
                } else {
                    [p[0], p[1], p[2]]
                }
            })
            .collect();
        let merged = Motion::new("merged", 50.0, names, still, None).unwrap();
        assert_eq!(natural(&merged, &["Hand-Hips"]), KappaFrame::World);
        // Writing: its page, whatever the points.
        let pen = body.with_pen_down(vec![true; 20]).unwrap();
        assert_eq!(natural(&pen, &["Hand"]), KappaFrame::Page);
    }
}
