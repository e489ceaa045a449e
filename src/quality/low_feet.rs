//! Foot skate measured without a contact detector: where a foot joint is low it should stand
//! still, so the measures are the horizontal speed of every foot joint (ankles, heels, toes, by
//! name) over the frames where it is low, by two definitions that use nothing of
//! [`crate::contacts`] (the detector that also decides what gets planted must not grade the
//! planting):
//!
//! - **(a) lowest fifth**: per foot joint, the frames where it is in its lowest 20 % of heights
//!   over the clip;
//! - **(b) near the floor**: per foot joint, the frames within 2 cm of a given lowest height
//!   (for a morph: that joint's lowest height over all prototypes, so that prototypes and result
//!   are measured against one floor; for a file alone, its own).
//!
//! "Frames" are samples of the clip at a fixed 120 Hz ([`MEASURE_RATE_HZ`], linear between its
//! own frames), so that the measures mean the same at any capture rate: a 30 Hz capture and the
//! same capture at 120 Hz measure alike. The speed of a sample is the central difference of the
//! joint's horizontal position over 1/30 s on either side (shorter at the ends); a clip's figure
//! is the mean over its foot joints of each one's mean speed over its low samples. A morph is judged by the ratio of
//! its figure to the prototypes' mean figure.

use serde::Serialize;

use crate::motion::Motion;

/// The fraction of a clip's frames, per foot joint, that measure (a) takes: its lowest.
pub const LOWEST_FRACTION: f64 = 0.2;
/// How far above its lowest height a foot joint counts as near the floor for measure (b), m.
pub const NEAR_FLOOR_M: f64 = 0.02;
/// Speeds are differences over this time on either side of a frame, seconds.
pub const SPEED_HALF_WINDOW_S: f64 = 1.0 / 30.0;

/// The two measures of one clip, cm/s (`None`: no foot joints, or no frame to measure).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LowFootSpeeds {
    /// (a): mean horizontal speed over each foot joint's lowest 20 % of frames.
    pub lowest_fifth_cm_s: Option<f64>,
    /// (b): mean horizontal speed over the frames within 2 cm of each foot joint's floor.
    pub near_floor_cm_s: Option<f64>,
}

/// Each foot joint's lowest height (metres) over `motions`, by name: the floor of measure (b)
/// shared by prototypes and their results. Joints missing from a motion are left out of it.
pub fn foot_floors(motions: &[&Motion]) -> Vec<(String, f64)> {
    let mut floors: Vec<(String, f64)> = Vec::new();
    for m in motions {
        for p in crate::contacts::foot_points(m) {
            let name = &m.point_names()[p];
            let lowest = (0..m.frame_count())
                .filter_map(|f| m.position(f, p))
                .map(|x| crate::align::height(m.up_axis, x))
                .fold(f64::INFINITY, f64::min);
            if !lowest.is_finite() {
                continue;
            }
            match floors.iter_mut().find(|(n, _)| n == name) {
                Some((_, h)) => *h = h.min(lowest),
                None => floors.push((name.clone(), lowest)),
            }
        }
    }
    floors
}

/// The measures sample every clip at this rate, Hz, whatever it was captured at: "its lowest
/// 20 % of frames" is then its lowest fifth of the time, and a 30 Hz capture and the same
/// capture at 120 Hz pick the same moments (on the clip's own frames a landing sampled at 30 Hz
/// falls on either side of the threshold, which moved (a) by up to 18 % between the two).
pub const MEASURE_RATE_HZ: f64 = 120.0;
/// At most this many samples per frame of the clip (clips captured below 7.5 Hz are sampled
/// more coarsely than [`MEASURE_RATE_HZ`]).
const MAX_SAMPLES_PER_FRAME: usize = 16;

/// The position of point `p` at time `t_s`, linear between the frames either side (`None`
/// where one of them lacks it).
fn position_at(m: &Motion, p: usize, t_s: f64) -> Option<[f64; 3]> {
    let last = m.frame_count().checked_sub(1)?;
    let u = (t_s * m.fps()).clamp(0.0, last as f64);
    let f0 = (u.floor() as usize).min(last);
    let f1 = (f0 + 1).min(last);
    let a = u - f0 as f64;
    let x0 = m.position(f0, p)?;
    if a <= 0.0 || f1 == f0 {
        return Some(x0);
    }
    let x1 = m.position(f1, p)?;
    Some(std::array::from_fn(|c| x0[c] + a * (x1[c] - x0[c])))
}

/// At every sample of [`MEASURE_RATE_HZ`] over the clip, the horizontal speed of point `p`
/// (m/s, the central difference over [`SPEED_HALF_WINDOW_S`] either side, shorter at the ends;
/// `None` where it or a neighbour is missing) and its height.
fn speeds_and_heights(m: &Motion, p: usize) -> Vec<Option<(f64, f64)>> {
    let duration_s = m.duration_s();
    // A clip captured slower than 120 / MAX_SAMPLES_PER_FRAME Hz is sampled at most that many
    // times a frame: the samples stay bounded by the frames whatever rate a file claims.
    let frames = m.frame_count();
    let at_rate = (duration_s * MEASURE_RATE_HZ + 1e-9).floor() as usize + 1;
    let bound = frames.saturating_mul(MAX_SAMPLES_PER_FRAME).max(1);
    let (samples, step_s) = if at_rate <= bound {
        (at_rate, 1.0 / MEASURE_RATE_HZ)
    } else {
        (bound, duration_s / (bound - 1).max(1) as f64)
    };
    // Each sample interpolated once; speeds are differences over SPEED_HALF_WINDOW_S of them.
    let at: Vec<Option<[f64; 3]>> = (0..samples)
        .map(|k| position_at(m, p, k as f64 * step_s))
        .collect();
    let half = ((SPEED_HALF_WINDOW_S / step_s).round() as usize).max(1);
    let ground = |k: usize| at[k].map(|x| crate::align::ground(m.up_axis, x));
    (0..samples)
        .map(|k| {
            let x = at[k]?;
            let (a, b) = (k.saturating_sub(half), (k + half).min(samples - 1));
            if a == b {
                return None;
            }
            let (ga, gb) = (ground(a)?, ground(b)?);
            let speed = (gb[0] - ga[0]).hypot(gb[1] - ga[1]) / ((b - a) as f64 * step_s);
            Some((speed, crate::align::height(m.up_axis, x)))
        })
        .collect()
}

/// The mean of the per-joint means (each a `Some` over frames `low` picks), cm/s.
fn mean_of_means(per_joint: &[Option<f64>]) -> Option<f64> {
    let known: Vec<f64> = per_joint.iter().flatten().copied().collect();
    (!known.is_empty()).then(|| 100.0 * known.iter().sum::<f64>() / known.len() as f64)
}

/// Both measures of `m`. `floors` gives measure (b)'s lowest height per foot joint by name (see
/// [`foot_floors`]); a joint it does not name, or every joint without it, uses its own.
pub fn low_foot_speeds(m: &Motion, floors: Option<&[(String, f64)]>) -> LowFootSpeeds {
    let mut lowest_fifth = Vec::new();
    let mut near_floor = Vec::new();
    for p in crate::contacts::foot_points(m) {
        let samples: Vec<(f64, f64)> = speeds_and_heights(m, p).into_iter().flatten().collect();
        if samples.is_empty() {
            continue;
        }
        let mut heights: Vec<f64> = samples.iter().map(|s| s.1).collect();
        heights.sort_by(f64::total_cmp);
        let keep = ((heights.len() as f64 * LOWEST_FRACTION).round() as usize).max(1);
        let threshold = heights[keep - 1];
        let own_floor = heights[0];
        let floor = floors
            .and_then(|fs| fs.iter().find(|(n, _)| *n == m.point_names()[p]))
            .map_or(own_floor, |(_, h)| *h);
        let mean_where = |low: &dyn Fn(f64) -> bool| -> Option<f64> {
            let picked: Vec<f64> = samples.iter().filter(|s| low(s.1)).map(|s| s.0).collect();
            (!picked.is_empty()).then(|| picked.iter().sum::<f64>() / picked.len() as f64)
        };
        lowest_fifth.push(mean_where(&|h| h <= threshold));
        near_floor.push(mean_where(&|h| h <= floor + NEAR_FLOOR_M));
    }
    LowFootSpeeds {
        lowest_fifth_cm_s: mean_of_means(&lowest_fifth),
        near_floor_cm_s: mean_of_means(&near_floor),
    }
}

/// The largest step from one frame to the next (cm, along the floor) of a foot joint of `m` in
/// a frame of its lowest fifth: how far a prototype's own foot moves in a frame where it is low,
/// at the rate it was captured (the bound of planting's corrections).
pub fn largest_low_step_cm(m: &Motion) -> Option<f64> {
    let mut largest: Option<f64> = None;
    for p in crate::contacts::foot_points(m) {
        let heights: Vec<Option<f64>> = (0..m.frame_count())
            .map(|f| m.position(f, p).map(|x| crate::align::height(m.up_axis, x)))
            .collect();
        let mut sorted: Vec<f64> = heights.iter().flatten().copied().collect();
        if sorted.len() < 2 {
            continue;
        }
        sorted.sort_by(f64::total_cmp);
        let keep = ((sorted.len() as f64 * LOWEST_FRACTION).round() as usize).max(1);
        let threshold = sorted[keep - 1];
        for f in 1..m.frame_count() {
            let (Some(a), Some(b), Some(h)) = (m.position(f - 1, p), m.position(f, p), heights[f])
            else {
                continue;
            };
            if h > threshold {
                continue;
            }
            let (ga, gb) = (
                crate::align::ground(m.up_axis, a),
                crate::align::ground(m.up_axis, b),
            );
            let step = 100.0 * (gb[0] - ga[0]).hypot(gb[1] - ga[1]);
            largest = Some(largest.map_or(step, |l: f64| l.max(step)));
        }
    }
    largest
}

/// A result's measures against its prototypes': each a ratio to the prototypes' mean.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LowFeetVsPrototypes {
    pub result: LowFootSpeeds,
    pub prototypes: Vec<LowFootSpeeds>,
    /// (a) of the result over the prototypes' mean (a).
    pub lowest_fifth_ratio: Option<f64>,
    /// (b) of the result over the prototypes' mean (b), all against the prototypes' floors.
    pub near_floor_ratio: Option<f64>,
}

/// What a result's measures are compared with: the prototypes' floors and their own measures,
/// found once per set of prototypes (the editor keeps it with its model, so that a weight drag
/// measures only the result).
#[derive(Debug, Clone, PartialEq)]
pub struct LowFeetReference {
    floors: Vec<(String, f64)>,
    prototypes: Vec<LowFootSpeeds>,
}

impl LowFeetReference {
    /// `prototypes` as recorded (heights are kept by the alignment).
    pub fn of(prototypes: &[&Motion]) -> Self {
        let floors = foot_floors(prototypes);
        let prototypes = prototypes
            .iter()
            .map(|p| low_foot_speeds(p, Some(&floors)))
            .collect();
        Self { floors, prototypes }
    }

    /// Measures (a) and (b) of `result`, (b) against the prototypes' floor of every foot joint,
    /// beside the prototypes'.
    pub fn against(&self, result: &Motion) -> LowFeetVsPrototypes {
        let r = low_foot_speeds(result, Some(&self.floors));
        let ratio = |get: fn(&LowFootSpeeds) -> Option<f64>| -> Option<f64> {
            let values: Option<Vec<f64>> = self.prototypes.iter().map(get).collect();
            let values = values.filter(|v| !v.is_empty())?;
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            (mean > 0.0).then(|| get(&r).map(|x| x / mean)).flatten()
        };
        LowFeetVsPrototypes {
            lowest_fifth_ratio: ratio(|s| s.lowest_fifth_cm_s),
            near_floor_ratio: ratio(|s| s.near_floor_cm_s),
            result: r,
            prototypes: self.prototypes.clone(),
        }
    }
}

/// Measures (a) and (b) of `result` and of `prototypes` (as recorded: heights are kept by the
/// alignment), (b) against the prototypes' floor of every foot joint.
pub fn against_prototypes(result: &Motion, prototypes: &[&Motion]) -> LowFeetVsPrototypes {
    LowFeetReference::of(prototypes).against(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One foot `Toe` that stands for `stand` frames at height 0 and swings `swing` frames at
    /// height 0.1 m and `swing_speed` m/s, sliding `slide` m/s while it stands, at 30 fps.
    fn stepping(stand: usize, swing: usize, swing_speed: f64, slide: f64) -> Motion {
        let names = vec!["Hips".to_string(), "Toe".to_string()];
        let (mut x, mut positions) = (0.0, Vec::new());
        for cycle in 0..6 {
            for f in 0..stand + swing {
                let standing = f < stand;
                x += if standing { slide } else { swing_speed } / 30.0;
                let h = if standing { 0.0 } else { 0.1 };
                positions.extend([x, 0.9, 0.0, x, h, 0.0]);
                let _ = cycle;
            }
        }
        Motion::new("steps", 30.0, names, positions, None).unwrap()
    }

    #[test]
    fn a_foot_that_stands_still_when_low_measures_nothing_and_a_sliding_one_its_slide() {
        let still = low_foot_speeds(&stepping(12, 18, 2.0, 0.0), None);
        // The lowest fifth is inside the stance; central differences at its ends see a little
        // of the swing (one frame in 12).
        assert!(still.lowest_fifth_cm_s.unwrap() < 20.0, "{still:?}");
        let sliding = low_foot_speeds(&stepping(12, 18, 2.0, 0.3), None);
        assert!(
            sliding.lowest_fifth_cm_s.unwrap() > still.lowest_fifth_cm_s.unwrap() + 25.0,
            "{sliding:?}"
        );
        // Near the floor: every stance frame (12 of 30), the same picture.
        let (a, b) = (
            still.near_floor_cm_s.unwrap(),
            sliding.near_floor_cm_s.unwrap(),
        );
        assert!(b - a > 25.0 && b - a < 35.0, "{a} {b}");
    }

    /// One definition at every rate: the same steps captured at 30 Hz and resampled to 120 Hz
    /// (or 60) measure alike, which on the clips' own frames they did not.
    #[test]
    fn a_capture_and_its_resampling_measure_alike() {
        let at30 = stepping(11, 17, 1.7, 0.12);
        let m30 = low_foot_speeds(&at30, None);
        for fps in [60.0, 120.0] {
            let other = low_foot_speeds(&at30.resample_to_rate(fps).unwrap(), None);
            for (x, y) in [
                (m30.lowest_fifth_cm_s, other.lowest_fifth_cm_s),
                (m30.near_floor_cm_s, other.near_floor_cm_s),
            ] {
                let (x, y) = (x.unwrap(), y.unwrap());
                assert!(
                    (x - y).abs() < 1e-9 * x.max(1.0),
                    "{fps} Hz: {x} against {y}"
                );
            }
        }
    }

    /// A file that claims a very slow rate is sampled at most 16 times a frame, not at 120 Hz
    /// over its days: a bounded allocation, and still a measure.
    #[test]
    fn a_clip_at_an_absurdly_slow_rate_is_sampled_a_bounded_number_of_times() {
        let mut slow = stepping(12, 18, 2.0, 0.0);
        slow = Motion::new(
            "slow",
            1e-4,
            slow.point_names().to_vec(),
            slow.positions_m().to_vec(),
            None,
        )
        .unwrap();
        let toe = slow.point_index("Toe").unwrap();
        assert_eq!(
            speeds_and_heights(&slow, toe).len(),
            16 * slow.frame_count()
        );
        assert!(low_foot_speeds(&slow, None).lowest_fifth_cm_s.is_some());
    }

    #[test]
    fn the_ratio_of_a_prototype_to_itself_is_one_and_feetless_clips_have_none() {
        let m = stepping(12, 18, 2.0, 0.1);
        let r = against_prototypes(&m, &[&m, &m]);
        assert!((r.lowest_fifth_ratio.unwrap() - 1.0).abs() < 1e-12);
        assert!((r.near_floor_ratio.unwrap() - 1.0).abs() < 1e-12);
        let names = vec!["a".to_string()];
        let none = Motion::new("x", 30.0, names, vec![0.0; 30], None).unwrap();
        assert_eq!(low_foot_speeds(&none, None), LowFootSpeeds::default());
    }
}
