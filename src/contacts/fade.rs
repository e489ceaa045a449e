//! How a foot's correction eases in and out of its contacts: across a swing from one contact's
//! correction to the next, faded out beside long gaps and the take's ends, so nothing pops.

use glam::DVec3;

fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Outside the contacts, the shift goes smoothly from one contact's to the next's across a gap
/// of at most `bridge` frames, and fades to nothing over `blend` frames beside longer gaps and
/// the take's ends.
pub(super) fn fade_between_contacts(shift: &mut [DVec3], on: &[bool], blend: usize, bridge: usize) {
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
                (Some((e, a)), Some((s, b))) if s - e <= bridge.max(2 * blend) => {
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
        fade_between_contacts(&mut shift, &on, 2, 4);
        assert!((shift[1].x - (1.0 - smoothstep(1.0 / 3.0))).abs() < 1e-12);
        assert_eq!(shift[4], DVec3::ZERO, "far from both contacts");
        assert!(shift[3].x == 0.0 && shift[7].y > 0.5);
        // A gap of two frames goes from one shift to the other.
        let on = [true, false, false, true];
        let mut shift = vec![DVec3::X, DVec3::ZERO, DVec3::ZERO, DVec3::Y];
        fade_between_contacts(&mut shift, &on, 2, 4);
        assert!(shift[1].x > shift[2].x && shift[1].y < shift[2].y);
    }
}
