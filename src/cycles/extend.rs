//! A cyclic take's lead-in and lead-out completed to whole cycles by periodicity: the phases
//! before its first touchdown that the take does not hold are copied from its first cycle (the
//! same phases one cycle later) and placed one cycle back, by the turn and shift on the floor
//! that carries the body from where it stands one cycle into the take to where it stands at its
//! first frame; the lead-out likewise from its last cycle, one cycle on. A gait is not exactly
//! periodic, so a copy placed so puts the standing foot up to 10 cm from where the take has it
//! (measured on the Bandai walks); the copy is eased along the floor onto it over its frames,
//! so the foot stays where it stands across the junction. Skeletons move with their root
//! joints, so the copies are the same poses and bones stay rigid.

use serde::Serialize;

use super::events::GaitCycles;
use crate::align::{frame_track, ground, height, placed_frames, Placement};
use crate::contacts::foot_points;
use crate::motion::{Motion, MotionError};

/// Frames added before and after a take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Extension {
    /// Frames copied before frame 0 (the first cycle's length minus the lead-in's).
    pub head_frames: usize,
    /// Frames copied after the last frame.
    pub tail_frames: usize,
}

impl Extension {
    /// What completes the lead-in and lead-out of a take of `frames` frames with cycles `g`.
    pub fn of(g: &GaitCycles, frames: usize) -> Self {
        let td = &g.touchdowns;
        let first = td[1] - td[0];
        let last = td[td.len() - 1] - td[td.len() - 2];
        let lead_out = (frames - 1).saturating_sub(td[td.len() - 1]);
        Self {
            head_frames: first.saturating_sub(td[0]),
            tail_frames: last.saturating_sub(lead_out),
        }
    }

    /// The fractions of the completed lead-in and lead-out that are the take's own frames.
    pub fn own_fractions(&self, g: &GaitCycles) -> (f64, f64) {
        let td = &g.touchdowns;
        let lead_in = td[0] as f64;
        let lead_out =
            (td[td.len() - 1] - td[td.len() - 2]).saturating_sub(self.tail_frames) as f64;
        let fraction = |own: f64, added: usize| {
            if added == 0 {
                1.0
            } else {
                own / (own + added as f64)
            }
        };
        (
            fraction(lead_in, self.head_frames),
            fraction(lead_out, self.tail_frames),
        )
    }
}

/// `b` after `a`: world_from_local of `a` then `b`.
fn then(a: &Placement, b: &Placement) -> Placement {
    Placement {
        heading_rad: a.heading_rad + b.heading_rad,
        offset_m: a.apply(b.offset_m),
    }
}

/// Which end of a copy meets the take.
#[derive(Clone, Copy)]
enum Meets {
    /// A lead-in's copy, before the take.
    AtItsEnd,
    /// A lead-out's copy, after it.
    AtItsStart,
}

/// `copy` placed by `placement` and moved along the floor by a share of `miss` that grows to the
/// whole of it towards the end that meets the take (and is none one frame beyond the other).
fn eased(copy: &Motion, placement: &Placement, miss: [f64; 2], meets: Meets) -> Motion {
    let frames = copy.frame_count();
    placed_frames(copy, &|k| {
        let towards_end = (k + 1) as f64 / (frames + 1) as f64;
        let share = match meets {
            Meets::AtItsEnd => towards_end,
            Meets::AtItsStart => 1.0 - towards_end,
        };
        let shift = Placement {
            heading_rad: 0.0,
            offset_m: [share * miss[0], share * miss[1]],
        };
        then(&shift, placement)
    })
}

/// Along the floor, how far the foot standing at frame `own` of `m` (its lowest foot point) is
/// from where the copy puts it: at frame `copied`, one cycle away, moved by `placement`. A gait
/// is not exactly periodic, so the copy placed by the body's root on the floor meets the take
/// with the standing foot a centimetre or so off; the copy is eased onto it instead of jumping
/// (a jump a foot makes in 1/120 s while it stands breaks the result's contacts at high rates).
/// Nothing where `m` has no foot points.
fn standing_foot_miss(m: &Motion, own: usize, copied: usize, placement: &Placement) -> [f64; 2] {
    let up = m.up_axis;
    let standing = foot_points(m)
        .into_iter()
        .filter_map(|p| Some((p, m.position(own, p)?, m.position(copied, p)?)))
        .min_by(|a, b| height(up, a.1).total_cmp(&height(up, b.1)));
    let Some((_, at, copy)) = standing else {
        return [0.0, 0.0];
    };
    let (a, b) = (ground(up, at), placement.apply(ground(up, copy)));
    [a[0] - b[0], a[1] - b[1]]
}

/// `m` with its lead-in and lead-out completed as `e` says (see the module).
pub fn extended(m: &Motion, g: &GaitCycles, e: &Extension) -> Result<Motion, MotionError> {
    let n = m.frame_count();
    let td = &g.touchdowns;
    let Some(track) = frame_track(m) else {
        return Ok(m.clone());
    };
    let mut out = m.clone();
    if e.head_frames > 0 {
        // Frames td[0]..first copy the phases before frame 0 one cycle later.
        let first = td[1] - td[0];
        let copy = m.slice(td[0], first)?;
        let back = then(&track[0], &track[first].inverse());
        // The copy ends where frame `first` would come, moved back: its standing foot eased
        // onto frame 0's over the copy.
        let miss = standing_foot_miss(m, 0, first, &back);
        out = eased(&copy, &back, miss, Meets::AtItsEnd).concat(&out)?;
    }
    if e.tail_frames > 0 {
        let last = td[td.len() - 1] - td[td.len() - 2];
        let from = n - last;
        let copy = m.slice(from, from + e.tail_frames)?;
        let on = then(&track[n - 1], &track[n - 1 - last].inverse());
        let miss = standing_foot_miss(m, n - 1, n - 1 - last, &on);
        out = out.concat(&eased(&copy, &on, miss, Meets::AtItsStart))?;
    }
    out.name = m.name.clone();
    Ok(out)
}
