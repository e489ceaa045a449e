//! Where each primitive is before the fine pass: the templates adapted to a first coarse
//! placement ([`super::adapt`], section 2.3's spatial displacement) and the coarse alignment run
//! again, from several placements, the least total cost winning.
//!
//! A wrong first placement adapts the templates to itself, and then fits them better than the
//! true one does; only a placement the templates were adapted to can show it is better. So the
//! adaptation starts from the first placement and from the one positions alone give, then
//! moves, round by round, to the best of the least confident boundaries' alternatives
//! ([`refine::Refined`]) while that lowers the total cost.

use super::aligned::{levels_of, moving, Sampled};
use super::{adapt, refine, RefineParams};

impl Sampled {
    /// Where each primitive is once its templates are mapped onto its placement ([`adapt`]):
    /// the templates mapped onto `placed` (a first alignment) and aligned again near it; the
    /// same from `by_position` ([`Sampled::positions_placement`]); then, for up to
    /// [`ADAPT_ROUNDS`] rounds, the same from the best placement with each of the
    /// [`ADAPT_ALTERNATIVES`] least confident boundaries elsewhere ([`refine::Refined`]'s
    /// alternatives), while that lowers the total cost. A placement within a sample of one
    /// tried already is not tried again.
    pub(super) fn adapted_placement(
        &self,
        rest: &[bool],
        placed: Vec<refine::RefinedLevel>,
        by_position: Option<Vec<refine::RefinedLevel>>,
        rp: &RefineParams,
    ) -> Vec<refine::RefinedLevel> {
        let fdims = 2 * self.dims;
        let from = |placed: &[refine::RefinedLevel]| {
            let mapped = adapt::adapted(&self.templates, &self.seq, fdims, &moving(placed));
            let near = self.bands_around(placed, self.step, rp.band);
            refine::refine(
                &self.seq,
                fdims,
                rest,
                &levels_of(&mapped),
                &near,
                ADAPT_ALTERNATIVES,
                rp,
            )
        };
        let Some(mut best) = from(&placed) else {
            return placed;
        };
        let mut tried = vec![moving(&placed)];
        if let Some(start) = by_position.filter(|p| !near_any(&tried, &moving(p))) {
            tried.push(moving(&start));
            if let Some(r) = from(&start).filter(|r| r.total_cost < best.total_cost) {
                best = r;
            }
        }
        for _ in 0..ADAPT_ROUNDS {
            let mut better: Option<refine::Refined> = None;
            for (_, other) in &best.alternatives {
                if near_any(&tried, &moving(other)) {
                    continue;
                }
                tried.push(moving(other));
                let to_beat = better.as_ref().map_or(best.total_cost, |r| r.total_cost);
                if let Some(r) = from(other).filter(|r| r.total_cost < to_beat) {
                    better = Some(r);
                }
            }
            match better {
                Some(r) => best = r,
                None => break,
            }
        }
        best.levels
    }

    /// The best placement over the whole sequence with only positions compared (every
    /// sample's velocities set to 0 in the sequence and the templates alike): where the body
    /// is, whatever the speed a style moves it at.
    pub(super) fn positions_placement(
        &self,
        rp: &RefineParams,
    ) -> Option<Vec<refine::RefinedLevel>> {
        let (fdims, dims) = (2 * self.dims, self.dims);
        let positions = |values: &[refine::Feature]| -> Vec<refine::Feature> {
            let mut out = values.to_vec();
            for sample in out.chunks_exact_mut(fdims) {
                sample[dims..].fill(0.0);
            }
            out
        };
        let templates: Vec<Vec<refine::TemplateSamples>> = self
            .templates
            .iter()
            .map(|level| {
                level
                    .iter()
                    .map(|t| refine::TemplateSamples {
                        values: positions(&t.values),
                        cycle: t.cycle.clone(),
                        surcharge: t.surcharge,
                    })
                    .collect()
            })
            .collect();
        let whole = vec![(0, self.samples.saturating_sub(1)); templates.len()];
        let seq = positions(&self.seq);
        refine::align(&seq, fdims, &levels_of(&templates), &whole, rp).map(|a| a.levels)
    }
}

/// Whether `placement` is within a sample, level by level, of one of `tried` (which would
/// adapt the templates all but alike).
fn near_any(tried: &[Vec<(usize, usize)>], placement: &[(usize, usize)]) -> bool {
    tried.iter().any(|t| {
        t.len() == placement.len()
            && t.iter()
                .zip(placement)
                .all(|(a, b)| a.0.abs_diff(b.0) <= 1 && a.1.abs_diff(b.1) <= 1)
    })
}

/// Rounds of [`Sampled::adapted_placement`]'s search (on the real cross-style evaluation
/// it had settled after three).
const ADAPT_ROUNDS: usize = 4;

/// Boundaries, the least confident first, whose alternatives each round of
/// [`Sampled::adapted_placement`] tries.
const ADAPT_ALTERNATIVES: usize = 2;

#[cfg(test)]
mod tests {
    use super::*;

    /// A placement a sample off at every end counts as tried; two samples off at one end, or
    /// another level count, does not.
    #[test]
    fn a_placement_within_a_sample_of_one_tried_is_not_tried_again() {
        let tried = vec![vec![(0, 10), (11, 20)], vec![(0, 4), (6, 20)]];
        assert!(near_any(&tried, &[(1, 9), (12, 21)]));
        assert!(near_any(&tried, &[(0, 5), (5, 19)]));
        assert!(!near_any(&tried, &[(0, 12), (13, 20)]));
        assert!(!near_any(&tried, &[(0, 10)]));
        assert!(!near_any(&[], &[(0, 10)]));
    }
}
