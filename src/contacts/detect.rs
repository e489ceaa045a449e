//! Foot contacts found without a click: a foot point (heel, toe, ankle, foot, by name) touches
//! the floor in a frame when it is low (within 4 % of the figure's height above the floor, the
//! 2nd percentile of the feet's heights) and slow (below 15 % of the figure's height per second:
//! 25 cm/s for a person, its speed taken over the 1/30 s before the frame), for at least 0.1 s.
//! The thresholds are relative to the figure's size and in seconds, so they hold in any unit
//! and at any frame rate: a capture and its resampling find the same contacts.

use glam::DVec3;

use crate::motion::{Motion, UpAxis};

/// A foot's height above the floor that may still be a contact, as a fraction of the figure's
/// height.
pub(super) const CONTACT_HEIGHT: f64 = 0.04;
/// A foot's speed that may still be a contact: fraction of the figure's height per second
/// (25 cm/s for a person 1.7 m tall).
pub(super) const CONTACT_SPEED: f64 = 0.15;
/// The shortest contact (seconds).
pub(super) const CONTACT_MIN_S: f64 = 0.1;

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

/// Per frame of `positions` (`frames × dims`, 3-D points in any unit, `up` up, at `fps`), how
/// many of the `feet` (each a group of foot points: a left foot's ankle and toes, say) have a
/// point on the floor (the module's rule, the figure's height taken from the points as
/// [`crate::align::figure_height`] takes it): 0 in a run's flight, which a walk has not; every
/// foot while standing or in a walk's double support. `None` in a frame where no foot point is
/// known (missing or not finite); indices beyond the points are ignored.
pub fn feet_down(
    positions: &[f64],
    dims: usize,
    fps: f64,
    up: UpAxis,
    feet: &[Vec<usize>],
) -> Vec<Option<usize>> {
    let frames = positions.len().checked_div(dims).unwrap_or(0);
    let points = dims / 3;
    let at = |f: usize, p: usize| -> Option<[f64; 3]> {
        let i = f * dims + 3 * p;
        let x = positions.get(i..i + 3)?;
        x.iter().all(|v| v.is_finite()).then(|| [x[0], x[1], x[2]])
    };
    let samples = Samples {
        frames,
        fps,
        up,
        size_m: crate::align::figure_height_of(frames, points, up, &at),
        position: &at,
    };
    let feet: Vec<Vec<usize>> = feet
        .iter()
        .map(|foot| foot.iter().copied().filter(|&p| p < points).collect())
        .collect();
    let all: Vec<usize> = feet.iter().flatten().copied().collect();
    let (on, _) = detect_with(&samples, &all, 1.0);
    // `on` follows `all`: each foot's points are the next `foot.len()` rows.
    let mut rows = Vec::with_capacity(feet.len());
    let mut next = 0;
    for foot in &feet {
        rows.push(next..next + foot.len());
        next += foot.len();
    }
    (0..frames)
        .map(|f| {
            all.iter().any(|&p| at(f, p).is_some()).then(|| {
                rows.iter()
                    .filter(|r| on[(*r).clone()].iter().any(|point| point[f]))
                    .count()
            })
        })
        .collect()
}

/// The samples contacts are found in: a motion's, or a result's positions as they are made.
pub(super) struct Samples<'a> {
    pub frames: usize,
    pub fps: f64,
    pub up: UpAxis,
    /// The figure's height, metres.
    pub size_m: f64,
    pub position: &'a dyn Fn(usize, usize) -> Option<[f64; 3]>,
}

/// [`detect`] with the speed threshold times `speed_factor`.
pub(super) fn detect_with(m: &Samples, feet: &[usize], speed_factor: f64) -> (Vec<Vec<bool>>, f64) {
    let (n, size, fps) = (m.frames, m.size_m, m.fps);
    let height = |x: [f64; 3]| crate::align::height(m.up, x);
    let mut heights: Vec<f64> = feet
        .iter()
        .flat_map(|&p| (0..n).filter_map(move |f| (m.position)(f, p).map(height)))
        .collect();
    let floor = low_percentile(&mut heights).unwrap_or(0.0);
    let min_frames = min_contact_frames(fps);
    let span = speed_span_frames(fps);
    let per_foot = feet
        .iter()
        .map(|&p| {
            let mut on: Vec<bool> = (0..n)
                .map(|f| {
                    // Over the span before the frame (after it in the first frames).
                    let (from, to) = if f >= span {
                        (f - span, f)
                    } else {
                        (f, (f + span).min(n - 1))
                    };
                    let (Some(here), Some(a), Some(b)) = (
                        (m.position)(f, p),
                        (m.position)(from, p),
                        (m.position)(to, p),
                    ) else {
                        return false;
                    };
                    let frames_apart = to.abs_diff(from).max(1) as f64;
                    let speed =
                        DVec3::from_array(a).distance(DVec3::from_array(b)) * fps / frames_apart;
                    height(here) - floor <= CONTACT_HEIGHT * size
                        && speed <= speed_factor * CONTACT_SPEED * size
                })
                .collect();
            drop_short_runs(&mut on, min_frames);
            on
        })
        .collect();
    (per_foot, floor)
}

/// The time a foot's speed is taken over (seconds): one frame of a 30 Hz capture, as many
/// frames as make it at any other rate, so that a capture and its resampling find the same
/// contacts and a 120 Hz capture's frame-to-frame jitter does not break them up.
pub(super) const SPEED_SPAN_S: f64 = 1.0 / 30.0;

/// [`SPEED_SPAN_S`] in frames at `fps` (at least one).
pub(super) fn speed_span_frames(fps: f64) -> usize {
    ((SPEED_SPAN_S * fps).round() as usize).max(1)
}

pub(super) fn min_contact_frames(fps: f64) -> usize {
    ((CONTACT_MIN_S * fps).round() as usize).max(2)
}

/// Runs of `true` shorter than `min_frames` become `false`.
pub(super) fn drop_short_runs(on: &mut [bool], min_frames: usize) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A foot that swings, stands 0.5 s and swings again, at `fps`, with `jitter_m` added to
    /// every other frame along the floor.
    fn contacts_of(fps: f64, jitter_m: f64) -> Vec<(f64, f64)> {
        let frames = (1.5 * fps).round() as usize + 1;
        let x = |t: f64| -> f64 {
            // 1 m/s until 0.5 s, still until 1 s, 1 m/s after.
            t.min(0.5) + (t - 1.0).max(0.0)
        };
        let position = |f: usize, _p: usize| -> Option<[f64; 3]> {
            let t = f as f64 / fps;
            let wobble = if f % 2 == 1 { jitter_m } else { 0.0 };
            let lift = if (0.5..=1.0).contains(&t) { 0.0 } else { 0.2 };
            Some([x(t) + wobble, lift, 0.0])
        };
        let samples = Samples {
            frames,
            fps,
            up: UpAxis::Y,
            size_m: 1.7,
            position: &position,
        };
        let (on, _) = detect_with(&samples, &[0], 1.0);
        runs(&on[0])
            .into_iter()
            .map(|(a, b)| (a as f64 / fps, b as f64 / fps))
            .collect()
    }

    #[test]
    fn a_capture_and_its_resampling_find_the_same_contacts() {
        let at_30 = contacts_of(30.0, 0.0);
        assert_eq!(at_30.len(), 1, "{at_30:?}");
        for fps in [60.0, 120.0, 240.0] {
            let other = contacts_of(fps, 0.0);
            assert_eq!(other.len(), 1, "{fps}: {other:?}");
            assert!(
                (other[0].0 - at_30[0].0).abs() <= 1.0 / 30.0
                    && (other[0].1 - at_30[0].1).abs() <= 1.0 / 30.0,
                "{fps} fps: {other:?} against {at_30:?}"
            );
        }
        // 3 mm of frame-to-frame jitter at 120 fps (36 cm/s over one frame) does not break the
        // contact up: the speed is taken over 1/30 s.
        let jittered = contacts_of(120.0, 0.003);
        assert_eq!(jittered.len(), 1, "{jittered:?}");
        assert!((jittered[0].1 - jittered[0].0) >= 0.4, "{jittered:?}");
    }

    /// A figure of a head and two feet (Y up, 1.7 m tall, 30 fps) moving 1.5 m/s: each foot
    /// stands still on the floor while the body passes over it and swings 0.1 m up and at
    /// twice the speed between. `stance` is the share of each step a foot stands: over a half
    /// the stances overlap (a walk), under a half there are flights (a run).
    fn gait(stance: f64, frames: usize) -> Vec<f64> {
        let (fps, speed, period_s) = (30.0, 1.5, 1.0);
        let foot = |t: f64, phase: f64| -> [f64; 3] {
            // Where the foot is along its cycle: standing, then swinging ahead.
            let cycles = t / period_s + phase;
            let (whole, u) = (cycles.floor(), cycles.fract());
            let step = speed * period_s;
            if u < stance {
                [whole * step, 0.0, 0.0]
            } else {
                let swing = (u - stance) / (1.0 - stance);
                let lift = 0.1 * (std::f64::consts::PI * swing).sin();
                [whole * step + swing * step, lift, 0.0]
            }
        };
        (0..frames)
            .flat_map(|f| {
                let t = f as f64 / fps;
                let (l, r) = (foot(t, 0.0), foot(t, 0.5));
                [[speed * t, 1.7, 0.0], l, r]
            })
            .flatten()
            .collect()
    }

    #[test]
    fn a_run_has_flights_between_its_steps_and_a_walk_double_support() {
        let frames = 90;
        let sides = [vec![1], vec![2]];
        let share = |down: &[Option<usize>], n: usize| {
            down.iter().filter(|d| **d == Some(n)).count() as f64 / down.len() as f64
        };
        let walk = feet_down(&gait(0.6, frames), 9, 30.0, UpAxis::Y, &sides);
        assert_eq!(walk.len(), frames);
        assert!(walk.iter().all(|d| d.is_some_and(|n| n > 0)), "{walk:?}");
        // Each foot stands 60 % of its cycle, half a cycle apart: both 20 % of the frames.
        assert!((share(&walk, 2) - 0.2).abs() < 0.1, "{walk:?}");
        let run = feet_down(&gait(0.3, frames), 9, 30.0, UpAxis::Y, &sides);
        // Each foot stands 30 % of its cycle, so 40 % of the frames have neither down.
        assert!((share(&run, 0) - 0.4).abs() < 0.1, "{run:?}");
        assert_eq!(share(&run, 2), 0.0, "{run:?}");
        // Both feet as one group: never more than one down.
        let one = feet_down(&gait(0.6, frames), 9, 30.0, UpAxis::Y, &[vec![1, 2]]);
        assert!(one.iter().all(|d| *d == Some(1)), "{one:?}");
        // No frames, none; a foot index beyond the points is ignored.
        assert!(feet_down(&[], 9, 30.0, UpAxis::Y, &[vec![1]]).is_empty());
        let beyond = feet_down(&gait(0.6, 10), 9, 30.0, UpAxis::Y, &[vec![1, 7], vec![2]]);
        assert!(beyond.iter().all(|d| d.is_some_and(|n| n > 0)));
        // Frames where neither foot is known are not taken for flights.
        let mut gaps = gait(0.6, 30);
        for f in 10..15 {
            for c in 3..9 {
                gaps[f * 9 + c] = f64::NAN;
            }
        }
        let with_gaps = feet_down(&gaps, 9, 30.0, UpAxis::Y, &sides);
        assert!(
            with_gaps[10..15].iter().all(Option::is_none),
            "{with_gaps:?}"
        );
        assert!(with_gaps[20].is_some_and(|n| n > 0));
    }

    #[test]
    fn runs_and_short_runs() {
        let mut on = vec![true, true, false, true, false, true, true, true];
        assert_eq!(runs(&on), [(0, 1), (3, 3), (5, 7)]);
        drop_short_runs(&mut on, 2);
        assert_eq!(runs(&on), [(0, 1), (5, 7)]);
    }
}
