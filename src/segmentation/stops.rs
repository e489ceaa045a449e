//! Where a primitive's movement really starts and stops (a refinement of section 2.2's
//! boundaries at the full rate). The alignment with the templates places each primitive's
//! active part at the fine pass's rate, where a template from a clean take says its movement
//! begins and ends; a performer whose coordinates reach their via points at different moments,
//! or who sways in the pauses, is still slowing down there. Each end is moved on while the
//! speed of κ keeps falling and stays above a small share of the primitive's peak, each start
//! back while it keeps rising towards the primitive: a deceleration tail belongs to the
//! movement it ends, and the extension stops at any rise of speed (a next movement) and at the
//! neighbour's own moving part.

use super::Segment;

/// A movement has settled where its speed is below this share of the primitive's peak speed.
pub const SETTLED_SHARE: f64 = 0.05;

/// `segments` (in order, not overlapping) with their ends moved to where the movement settles,
/// on the per-frame velocity of κ (`frames × dims`).
pub(super) fn extend_to_stops(segments: &mut [Segment], velocity: &[f64], dims: usize) {
    let frames = velocity.len() / dims.max(1);
    if frames < 2 {
        return;
    }
    let speed: Vec<f64> = velocity
        .chunks_exact(dims.max(1))
        .map(|v| v.iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect();
    for l in 0..segments.len() {
        let (start, end) = (segments[l].start, segments[l].end);
        if start >= end || end >= frames {
            continue;
        }
        let peak = speed[start..=end].iter().copied().fold(0.0, f64::max);
        let floor = SETTLED_SHARE * peak;
        if floor.is_nan() || floor <= 0.0 {
            continue;
        }
        let after = segments
            .get(l + 1)
            .map_or(frames - 1, |next| next.start.saturating_sub(1))
            .max(end);
        // Speed may wobble by less than the floor on the way down (a sway against the tail);
        // a rise of more than the floor above the least so far is a next movement.
        let settles = |frames: &mut dyn Iterator<Item = usize>| -> Option<usize> {
            let mut least = f64::INFINITY;
            let mut last = None;
            for f in frames {
                least = least.min(speed[f]);
                if speed[f].is_nan() || speed[f] <= floor || speed[f] > least + floor {
                    break;
                }
                last = Some(f);
            }
            last
        };
        let new_end = settles(&mut (end..=after)).map_or(end, |f| (f + 1).min(after));
        let before = if l == 0 { 0 } else { segments[l - 1].end + 1 }.min(start);
        let new_start =
            settles(&mut (before..=start).rev()).map_or(start, |f| f.saturating_sub(1).max(before));
        segments[l].start = new_start;
        segments[l].end = new_end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(start: usize, end: usize) -> Segment {
        Segment {
            primitive: 0,
            start,
            end,
            delta: 0.0,
        }
    }

    #[test]
    fn tails_are_taken_in_and_a_next_movement_is_not() {
        // A bell of speed over frames 10-50 (peak 1 at 30), then rest, then another from 70.
        let speed = |f: usize| -> f64 {
            let bell = |c: f64, w: f64| (-(((f as f64) - c) / w).powi(2)).exp();
            bell(30.0, 8.0) + bell(85.0, 6.0)
        };
        let velocity: Vec<f64> = (0..100).flat_map(|f| [speed(f), 0.0]).collect();
        let mut segments = [segment(24, 36), segment(80, 90)];
        extend_to_stops(&mut segments, &velocity, 2);
        // exp(-(d/8)²) falls below 0.05 at d = 14 (frames 16 and 44), exp(-(d/6)²) at d = 11.
        assert_eq!((segments[0].start, segments[0].end), (16, 44));
        assert_eq!((segments[1].start, segments[1].end), (74, 96));
        // Two movements that touch: neither takes the other's frames.
        let mut touching = [segment(24, 50), segment(51, 90)];
        extend_to_stops(&mut touching, &velocity, 2);
        assert!(touching[0].end < touching[1].start);
        // Bad input is left alone.
        let mut odd = [segment(5, 3)];
        extend_to_stops(&mut odd, &velocity, 2);
        assert_eq!((odd[0].start, odd[0].end), (5, 3));
        extend_to_stops(&mut odd, &[], 2);
    }
}
