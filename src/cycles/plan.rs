//! How cyclic prototypes become one hierarchical model (section 2.4): primitive 0 is the
//! lead-in, primitives 1..=M are cycle slots, primitive M + 1 the lead-out, where M is the
//! most cycles any prototype has. Prototype p's cycles are spread over the slots by phase (slot
//! j holds its cycle ⌊(j + ½) n_p / M⌋: a prototype of fewer cycles repeats some), so that
//! primitive k of every prototype is the same step of the walk. A result of N cycles plays the
//! slots ⌊(i + ½) M / N⌋, i = 0..N, between lead-in and lead-out; N is the weighted mean of the
//! prototypes' cycle counts, rounded, unless chosen. Unit weights give a prototype's own cycles,
//! each once, in order.
//!
//! The lead-in and lead-out are partial cycles that start (end) at different phases in every
//! take. Each is completed to a whole cycle by periodicity ([`super::extend`]): the phases a
//! take lacks before its first touchdown are copied from its first cycle and placed one cycle
//! back, so that the lead-in primitive of every prototype runs from a touchdown to its first
//! real one and is matched in phase. The result keeps of its lead-in the weighted fraction of
//! it the prototypes really hold (and the same for the lead-out): unit weights crop exactly a
//! prototype's own lead-in, and other weights cut the result where the weighted prototypes'
//! phases start.

use serde::Serialize;

use super::events::{gait_cycles, GaitCycles, NotCyclic};
use super::extend::{extended, Extension};
use crate::motion::{Motion, MotionError};

/// How many cycles a result of cyclic prototypes has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CycleChoice {
    /// Cut cyclic prototypes into cycles; the result has the weighted mean count, rounded.
    #[default]
    Auto,
    /// Morph whole takes (or the cuts given).
    Off,
    /// Cut into cycles; the result has this many.
    #[serde(untagged)]
    Count(usize),
}

impl CycleChoice {
    /// `auto`, `off` or a count.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "auto" => Ok(Self::Auto),
            "off" => Ok(Self::Off),
            t => match t.parse::<usize>() {
                Ok(n) if (1..=MAX_CYCLES).contains(&n) => Ok(Self::Count(n)),
                _ => Err(format!(
                    "--cycles {text:?}: expected auto, off or a number of cycles 1-{MAX_CYCLES}"
                )),
            },
        }
    }

    pub fn is_on(self) -> bool {
        self != Self::Off
    }
}

/// The most cycles a result may have.
pub const MAX_CYCLES: usize = 1_000;

/// The cycles of every prototype and how they are laid out as primitives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclePlan {
    /// Per prototype, its cycles (frames of the prototype as given).
    pub gaits: Vec<GaitCycles>,
    /// M: cycle slots between lead-in and lead-out.
    pub slots: usize,
    /// Per prototype, the frames its lead-in and lead-out were completed with.
    pub extensions: Vec<Extension>,
}

/// Why prototypes are not cut into cycles.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoCycles {
    #[error("cycles need at least one prototype")]
    NoPrototypes,
    #[error("prototype {prototype} cannot be cut into cycles: {reason}")]
    NotCyclic { prototype: usize, reason: NotCyclic },
    #[error("a number of cycles cuts whole takes into cycles: it cannot be given with cuts")]
    CutsGiven,
    #[error(transparent)]
    Motion(#[from] MotionError),
}

impl CyclePlan {
    /// The plan when every prototype is cyclic.
    pub fn find(prototypes: &[Motion]) -> Result<Self, NoCycles> {
        if prototypes.is_empty() {
            return Err(NoCycles::NoPrototypes);
        }
        let gaits = prototypes
            .iter()
            .enumerate()
            .map(|(prototype, m)| {
                gait_cycles(m).map_err(|reason| NoCycles::NotCyclic { prototype, reason })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let slots = gaits.iter().map(GaitCycles::count).max().unwrap_or(1);
        let extensions = prototypes
            .iter()
            .zip(&gaits)
            .map(|(m, g)| Extension::of(g, m.frame_count()))
            .collect();
        Ok(Self {
            gaits,
            slots,
            extensions,
        })
    }

    /// Primitives of the model: lead-in, the slots, lead-out.
    pub fn primitive_count(&self) -> usize {
        self.slots + 2
    }

    /// The primitives' names: `lead-in`, `cycle 1` ... `cycle M`, `lead-out`.
    pub fn primitive_names(&self) -> Vec<String> {
        std::iter::once("lead-in".to_string())
            .chain((1..=self.slots).map(|k| format!("cycle {k}")))
            .chain(std::iter::once("lead-out".to_string()))
            .collect()
    }

    /// The cycle of prototype `p` in slot `j` (0-based), by phase.
    pub fn cycle_in_slot(&self, p: usize, j: usize) -> usize {
        let n = self.gaits[p].count();
        (((j as f64 + 0.5) * n as f64 / self.slots as f64).floor() as usize).min(n - 1)
    }

    /// Each prototype's primitives as inclusive frames of the prototype as given: its lead-in
    /// from frame 0 to the first touchdown, its cycles in slot order (repeats where it has fewer
    /// than M), its lead-out from the last touchdown to its last frame.
    pub fn cuts(&self, frames: &[usize]) -> Vec<Vec<(usize, usize)>> {
        self.gaits
            .iter()
            .zip(frames)
            .enumerate()
            .map(|(p, (g, &n))| {
                let td = &g.touchdowns;
                let mut cuts = Vec::with_capacity(self.slots + 2);
                cuts.push((0, td[0]));
                cuts.extend((0..self.slots).map(|j| g.cycle(self.cycle_in_slot(p, j))));
                cuts.push((td[td.len() - 1], n - 1));
                cuts
            })
            .collect()
    }

    /// [`Self::cuts`] in the frames of the extended prototypes ([`Self::extend`]), where lead-in
    /// and lead-out are whole cycles.
    pub fn extended_cuts(&self, frames: &[usize]) -> Vec<Vec<(usize, usize)>> {
        self.cuts(frames)
            .into_iter()
            .zip(&self.extensions)
            .map(|(cuts, e)| {
                let last = cuts.len() - 1;
                cuts.into_iter()
                    .enumerate()
                    .map(|(k, (s, t))| {
                        let s = if k == 0 { 0 } else { s + e.head_frames };
                        let t = t + e.head_frames + if k == last { e.tail_frames } else { 0 };
                        (s, t)
                    })
                    .collect()
            })
            .collect()
    }

    /// The prototypes with their lead-in and lead-out completed to whole cycles.
    pub fn extend(&self, prototypes: &[Motion]) -> Result<Vec<Motion>, NoCycles> {
        prototypes
            .iter()
            .zip(&self.gaits)
            .zip(&self.extensions)
            .map(|((m, g), e)| extended(m, g, e).map_err(NoCycles::from))
            .collect()
    }

    /// The default number of cycles of a result: the prototypes' cycle counts weighted by the
    /// mean of the slots' weight lists (`weights`: one list for all primitives, or one per
    /// primitive), rounded, at least one.
    pub fn default_count(&self, weights: &[Vec<f64>]) -> usize {
        let counts: Vec<usize> = self.gaits.iter().map(GaitCycles::count).collect();
        weighted_count(&counts, weights)
    }

    /// The number of cycles `choice` gives for `weights`.
    pub fn count(&self, choice: CycleChoice, weights: &[Vec<f64>]) -> usize {
        match choice {
            CycleChoice::Count(n) => n.clamp(1, MAX_CYCLES),
            _ => self.default_count(weights),
        }
    }

    /// The order of primitives of a result of `cycles` cycles: lead-in, the slots by phase,
    /// lead-out.
    pub fn order(&self, cycles: usize) -> Vec<usize> {
        slot_order(self.slots, cycles)
    }

    /// How a result is cut back to the prototypes' own lead-in and lead-out.
    pub fn lead_crop(&self) -> LeadCrop {
        LeadCrop {
            fractions: self.own_fractions(),
            added_frames: self
                .extensions
                .iter()
                .map(|e| (e.head_frames, e.tail_frames))
                .collect(),
            cycle_counts: self.gaits.iter().map(GaitCycles::count).collect(),
        }
    }

    /// Per prototype, the fraction of its completed lead-in and lead-out that is its own
    /// frames (1 where nothing was added).
    pub fn own_fractions(&self) -> Vec<(f64, f64)> {
        self.gaits
            .iter()
            .zip(&self.extensions)
            .map(|(g, e)| e.own_fractions(g))
            .collect()
    }
}

/// The prototypes' cycle counts weighted by the mean of the slots' weight lists (`weights`: one
/// list for all primitives, or one per primitive of lead-in, slots and lead-out), rounded, at
/// least one.
pub fn weighted_count(counts: &[usize], weights: &[Vec<f64>]) -> usize {
    let count: f64 = mean_slot_weights(counts, weights)
        .iter()
        .zip(counts)
        .map(|(w, &n)| w * n as f64)
        .sum();
    if count.is_finite() {
        (count.round().max(1.0) as usize).min(MAX_CYCLES)
    } else {
        1
    }
}

/// Per prototype of `counts` cycles, the mean of its weight over the slots' weight lists
/// (`weights`: one list for all primitives, or one per primitive of lead-in, slots and
/// lead-out); 0 where a list is short.
fn mean_slot_weights(counts: &[usize], weights: &[Vec<f64>]) -> Vec<f64> {
    let slots = counts.iter().copied().max().unwrap_or(1);
    let rows: Vec<&Vec<f64>> = if weights.len() == slots + 2 {
        weights[1..=slots].iter().collect()
    } else {
        weights.iter().collect()
    };
    (0..counts.len())
        .map(|q| {
            rows.iter()
                .map(|r| r.get(q).copied().unwrap_or(0.0))
                .sum::<f64>()
                / rows.len().max(1) as f64
        })
        .collect()
}

/// The order of primitives of a result of `cycles` cycles from `slots` slots: lead-in (0), slot
/// ⌊(i + ½) M / N⌋ + 1 for i = 0..N, lead-out (M + 1).
pub fn slot_order(slots: usize, cycles: usize) -> Vec<usize> {
    let (n, m) = (cycles.max(1), slots.max(1));
    std::iter::once(0)
        .chain((0..n).map(|i| 1 + (((i as f64 + 0.5) * m as f64 / n as f64) as usize).min(m - 1)))
        .chain(std::iter::once(m + 1))
        .collect()
}

/// Where a result of the extended prototypes is cut: the weighted prototypes' own share of its
/// lead-in and lead-out ([`Self::range`]), and with the default count of cycles moved so that
/// the result travels the weighted prototypes' own root path ([`Self::range_keeping_path`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LeadCrop {
    /// Per prototype, the own fraction of lead-in and lead-out ([`CyclePlan::own_fractions`]).
    pub fractions: Vec<(f64, f64)>,
    /// Per prototype, the frames added before and after its own ([`Extension`]).
    pub added_frames: Vec<(usize, usize)>,
    /// Per prototype, its whole cycles: a result of their weighted count ([`weighted_count`],
    /// the default) keeps the weighted prototypes' root path ([`Self::keeps_path`]).
    pub cycle_counts: Vec<usize>,
}

impl LeadCrop {
    /// Whether a result of `cycles` cycles with `weights` (one list, or one per primitive)
    /// is cut to travel the weighted prototypes' own root path: when it has the default count,
    /// whose whole cycles of blended strides cover that path only to within half a cycle or so
    /// (prototypes of long and of short strides). Another count is the one chosen, and its
    /// lead-in and lead-out are the weighted own shares ([`Self::range`]).
    pub fn keeps_path(&self, cycles: usize, weights: &[Vec<f64>]) -> bool {
        !self.cycle_counts.is_empty() && cycles == weighted_count(&self.cycle_counts, weights)
    }

    /// The root path the result of `weights` (one list, or one per primitive) is to travel:
    /// the prototypes' own root paths (`own_paths_m`, over their own frames) weighted as the
    /// count of cycles weights their counts.
    pub fn weighted_path_m(&self, own_paths_m: &[f64], weights: &[Vec<f64>]) -> f64 {
        mean_slot_weights(&self.cycle_counts, weights)
            .iter()
            .zip(own_paths_m)
            .map(|(w, p)| w * p)
            .sum()
    }

    /// The frames `first..=last` of a synthesis with segment `boundaries` (first frame of each
    /// segment, then the last frame) to keep, the first segment's weights `lead_in` and the last
    /// one's `lead_out`. At least two frames of each are kept (the first segment's last frame is
    /// the second one's first).
    pub fn range(&self, boundaries: &[usize], lead_in: &[f64], lead_out: &[f64]) -> (usize, usize) {
        let share = |weights: &[f64], pick: fn(&(f64, f64)) -> f64| -> f64 {
            weights
                .iter()
                .zip(&self.fractions)
                .map(|(w, f)| w * pick(f))
                .sum::<f64>()
                .clamp(0.0, 1.0)
        };
        let Some((b1, before_last, end)) = lead_ends(boundaries) else {
            return (0, boundaries.last().copied().unwrap_or(0));
        };
        let keep_in = (share(lead_in, |f| f.0) * b1 as f64).round() as usize;
        let keep_out = (share(lead_out, |f| f.1) * (end - before_last) as f64).round() as usize;
        (
            b1 - keep_in.clamp(1, b1),
            before_last + keep_out.clamp(1, end - before_last),
        )
    }

    /// [`Self::range`] with its two ends moved within lead-in and lead-out so that the frames
    /// kept travel `target_m`: `path_m[f]` is the root's path from frame 0 to frame `f` of the
    /// synthesis (metres, non-decreasing). What the shared crop travels too far or too short is
    /// taken half from each end, the rest from the other end where one runs out of frames. An
    /// end stays where [`Self::range`] puts it unless a move comes nearer the target, so a crop
    /// that already travels it (unit weights) is the same.
    pub fn range_keeping_path(
        &self,
        boundaries: &[usize],
        lead_in: &[f64],
        lead_out: &[f64],
        path_m: &[f64],
        target_m: f64,
    ) -> (usize, usize) {
        let (first, last) = self.range(boundaries, lead_in, lead_out);
        let Some((b1, before_last, end)) = lead_ends(boundaries) else {
            return (first, last);
        };
        if path_m.len() != end + 1 || !target_m.is_finite() || path_m.iter().any(|p| !p.is_finite())
        {
            return (first, last);
        }
        // The paths of the kept lead-in and lead-out, and the most each can hold.
        let (kept_in, kept_out) = (
            path_m[b1] - path_m[first],
            path_m[last] - path_m[before_last],
        );
        let (most_in, most_out) = (path_m[b1] - path_m[0], path_m[end] - path_m[before_last]);
        let excess = kept_in + kept_out + path_m[before_last] - path_m[b1] - target_m;
        let want_in = (kept_in - 0.5 * excess).clamp(0.0, most_in);
        let want_out = (kept_out - (excess - (kept_in - want_in))).clamp(0.0, most_out);
        let want_in = (kept_in - (excess - (kept_out - want_out))).clamp(0.0, most_in);
        // The frame nearest each wanted path, moving only for a nearer one.
        let nearest = |from: usize,
                       frames: std::ops::RangeInclusive<usize>,
                       path: &dyn Fn(usize) -> f64,
                       want: f64| {
            let mut best = (from, (path(from) - want).abs());
            for f in frames {
                let miss = (path(f) - want).abs();
                if miss < best.1 - 1e-9 {
                    best = (f, miss);
                }
            }
            best.0
        };
        (
            nearest(first, 0..=b1 - 1, &|f| path_m[b1] - path_m[f], want_in),
            nearest(
                last,
                before_last + 1..=end,
                &|f| path_m[f] - path_m[before_last],
                want_out,
            ),
        )
    }
}

/// The lead-in's last frame, the lead-out's first and the last frame of a synthesis with
/// segment `boundaries`, when it has a lead-in, a lead-out and something between them.
fn lead_ends(boundaries: &[usize]) -> Option<(usize, usize, usize)> {
    let (&end, true) = (boundaries.last()?, boundaries.len() >= 3) else {
        return None;
    };
    let (b1, before_last) = (boundaries[1], boundaries[boundaries.len() - 2]);
    (b1 >= 1 && before_last < end && b1 <= before_last).then_some((b1, before_last, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(counts: &[usize]) -> CyclePlan {
        let gaits = counts
            .iter()
            .map(|&n| GaitCycles {
                touchdowns: (0..=n).map(|k| 5 + 30 * k).collect(),
                foot: "Foot_L".into(),
                period_s: 1.0,
            })
            .collect::<Vec<_>>();
        let extensions = gaits
            .iter()
            .map(|g| Extension::of(g, 30 * g.count() + 20))
            .collect();
        CyclePlan {
            slots: counts.iter().copied().max().unwrap_or(1),
            gaits,
            extensions,
        }
    }

    #[test]
    fn slots_spread_every_prototypes_cycles_by_phase_and_unit_weights_play_each_once() {
        let p = plan(&[4, 6]);
        assert_eq!(p.slots, 6);
        let a: Vec<usize> = (0..6).map(|j| p.cycle_in_slot(0, j)).collect();
        assert_eq!(a, [0, 1, 1, 2, 3, 3]);
        let b: Vec<usize> = (0..6).map(|j| p.cycle_in_slot(1, j)).collect();
        assert_eq!(b, [0, 1, 2, 3, 4, 5]);
        // Unit weights: each prototype's count, its own cycles once each, in order.
        for (k, unit) in [vec![vec![1.0, 0.0]], vec![vec![0.0, 1.0]]]
            .iter()
            .enumerate()
        {
            let n = p.default_count(unit);
            assert_eq!(n, [4, 6][k]);
            let played: Vec<usize> = p.order(n)[1..=n]
                .iter()
                .map(|&slot| p.cycle_in_slot(k, slot - 1))
                .collect();
            assert_eq!(played, (0..n).collect::<Vec<_>>(), "prototype {k}");
        }
        // Half and half: five cycles, the order lead-in first and lead-out last.
        let order = p.order(p.default_count(&[vec![0.5, 0.5]]));
        assert_eq!(order, [0, 1, 2, 4, 5, 6, 7]);
    }

    #[test]
    fn the_cuts_hold_lead_in_slots_and_lead_out_and_choices_parse() {
        let p = plan(&[2, 3]);
        let cuts = p.cuts(&[80, 110]);
        assert_eq!(cuts[0], [(0, 5), (5, 35), (35, 65), (35, 65), (65, 79)]);
        assert_eq!(cuts[1], [(0, 5), (5, 35), (35, 65), (65, 95), (95, 109)]);
        assert_eq!(CycleChoice::parse("auto"), Ok(CycleChoice::Auto));
        assert_eq!(CycleChoice::parse("off"), Ok(CycleChoice::Off));
        assert_eq!(CycleChoice::parse("7"), Ok(CycleChoice::Count(7)));
        assert!(CycleChoice::parse("0").is_err() && CycleChoice::parse("x").is_err());
    }

    #[test]
    fn the_crop_keeps_the_weighted_own_share_of_lead_in_and_lead_out() {
        let crop = LeadCrop {
            fractions: vec![(0.25, 1.0), (1.0, 0.5)],
            added_frames: vec![(30, 0), (0, 10)],
            cycle_counts: vec![2, 2],
        };
        // Segments: lead-in 0..40, cycles, lead-out 100..120.
        let b = [0, 40, 70, 100, 120];
        assert_eq!(crop.range(&b, &[1.0, 0.0], &[1.0, 0.0]), (30, 120));
        assert_eq!(crop.range(&b, &[0.0, 1.0], &[0.0, 1.0]), (0, 110));
        assert_eq!(crop.range(&b, &[0.5, 0.5], &[0.5, 0.5]), (15, 115));
    }

    #[test]
    fn the_crop_with_the_default_count_travels_the_weighted_path_and_a_chosen_count_does_not() {
        let crop = LeadCrop {
            fractions: vec![(0.5, 0.5), (0.5, 0.5)],
            added_frames: vec![(20, 10), (20, 10)],
            cycle_counts: vec![4, 6],
        };
        assert!(crop.keeps_path(5, &[vec![0.5, 0.5]]));
        assert!(!crop.keeps_path(6, &[vec![0.5, 0.5]]) && crop.keeps_path(6, &[vec![0.0, 1.0]]));
        // Own paths 3 and 5 m: half and half travels 4 m, three quarters of the second 4.5 m.
        assert!((crop.weighted_path_m(&[3.0, 5.0], &[vec![0.5, 0.5]]) - 4.0).abs() < 1e-12);
        assert!((crop.weighted_path_m(&[3.0, 5.0], &[vec![0.25, 0.75]]) - 4.5).abs() < 1e-12);
        // 1 cm a frame: lead-in 0..=40, lead-out 100..=120; the shared crop keeps 20 and 10
        // frames of them, 0.9 m in all.
        let b = [0, 40, 70, 100, 120];
        let path: Vec<f64> = (0..=120).map(|f| 0.01 * f as f64).collect();
        let w = [0.5, 0.5];
        assert_eq!(crop.range(&b, &w, &w), (20, 110));
        let keep = |target_m: f64| crop.range_keeping_path(&b, &w, &w, &path, target_m);
        assert_eq!(keep(0.9), (20, 110), "the shared crop already travels it");
        assert_eq!(keep(1.1), (10, 120), "10 cm more at each end");
        assert_eq!(
            keep(0.7),
            (30, 101),
            "the lead-out runs out: the rest from the lead-in"
        );
        assert_eq!(keep(1.5), (0, 120), "at most the whole of both");
        assert_eq!(keep(f64::NAN), (20, 110));
        // Standing still over the lead-in: no frame there comes nearer, so it stays shared.
        let still: Vec<f64> = (0..=120).map(|f| 0.01 * f.max(40) as f64 - 0.4).collect();
        let (first, last) = crop.range_keeping_path(&b, &w, &w, &still, 1.0);
        assert_eq!((first, last), (20, 120));
    }
}
