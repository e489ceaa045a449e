//! Prototypes as a morph takes them, the same in the CLI, the editor and the analysis: whole
//! takes of cyclic motions are cut into cycles (their lead-in and lead-out completed), anything
//! else is left as given.

use serde::Serialize;

use super::plan::{CycleChoice, CyclePlan, LeadCrop, NoCycles};
use crate::hierarchy::Cuts;
use crate::motion::Motion;

/// The prototypes and cuts a model is built from.
#[derive(Debug, Clone)]
pub struct Cycled {
    /// The prototypes as given, or completed to whole lead-in and lead-out cycles.
    pub motions: Vec<Motion>,
    /// Their cuts, in the frames of `motions`.
    pub cuts: Vec<Cuts>,
    /// The cycles, when the prototypes were cut into them.
    pub plan: Option<CyclePlan>,
    /// Why whole takes were not cut into cycles (`auto` on motions that are not cyclic).
    pub note: Option<String>,
    /// The choice made.
    pub choice: CycleChoice,
}

/// What the result's cycles are, for reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclesReport {
    /// Per prototype, its whole cycles.
    pub prototype_cycles: Vec<usize>,
    /// Per prototype, the frames (as given) where its cycles start.
    pub touchdowns: Vec<Vec<usize>>,
    /// The result's cycles.
    pub result_cycles: usize,
    /// `auto` (the weighted mean count, rounded) or the count chosen.
    pub choice: CycleChoice,
}

impl Cycled {
    /// `prototypes` (at one rate) with `cuts` (`None`: whole takes) as `choice` says: whole
    /// takes of cyclic prototypes cut into cycles unless `Off`. `Count` asks for cycles, so
    /// prototypes that are not cyclic, or cuts given, are an error; `Auto` leaves them as given
    /// and says why in [`Self::note`].
    pub fn prepare(
        prototypes: Vec<Motion>,
        cuts: Option<Vec<Cuts>>,
        choice: CycleChoice,
    ) -> Result<Self, NoCycles> {
        let whole = |ms: &[Motion]| -> Vec<Cuts> {
            ms.iter()
                .map(|m| vec![(0, m.frame_count().saturating_sub(1))])
                .collect()
        };
        let as_given = |motions: Vec<Motion>, cuts: Option<Vec<Cuts>>, note: Option<String>| {
            let cuts = cuts.unwrap_or_else(|| whole(&motions));
            Self {
                motions,
                cuts,
                plan: None,
                note,
                choice,
            }
        };
        if choice == CycleChoice::Off {
            return Ok(as_given(prototypes, cuts, None));
        }
        if let Some(given) = cuts {
            if let CycleChoice::Count(_) = choice {
                return Err(NoCycles::CutsGiven);
            }
            return Ok(as_given(prototypes, Some(given), None));
        }
        match CyclePlan::find(&prototypes) {
            Ok(plan) => {
                let frames: Vec<usize> = prototypes.iter().map(Motion::frame_count).collect();
                let cuts = plan.extended_cuts(&frames);
                let motions = plan.extend(&prototypes)?;
                Ok(Self {
                    motions,
                    cuts,
                    plan: Some(plan),
                    note: None,
                    choice,
                })
            }
            Err(e) if choice == CycleChoice::Auto => Ok(as_given(
                prototypes,
                None,
                Some(format!("whole takes: {e}")),
            )),
            Err(e) => Err(e),
        }
    }

    /// The result's order of primitives for `weights` (one list, or one per primitive):
    /// lead-in, the cycles, lead-out when cut into cycles, else every primitive once.
    pub fn order(&self, weights: &[Vec<f64>]) -> Vec<usize> {
        match &self.plan {
            Some(plan) => plan.order(plan.count(self.choice, weights)),
            None => (0..self.cuts.first().map_or(1, Vec::len)).collect(),
        }
    }

    /// How a result is cut back to the prototypes' own lead-in and lead-out.
    pub fn lead_crop(&self) -> Option<LeadCrop> {
        self.plan.as_ref().map(|plan| plan.lead_crop())
    }

    /// The cycles for a report, with the result's count for `weights`.
    pub fn report(&self, weights: &[Vec<f64>]) -> Option<CyclesReport> {
        let plan = self.plan.as_ref()?;
        Some(CyclesReport {
            prototype_cycles: plan.gaits.iter().map(|g| g.count()).collect(),
            touchdowns: plan.gaits.iter().map(|g| g.touchdowns.clone()).collect(),
            result_cycles: plan.count(self.choice, weights),
            choice: self.choice,
        })
    }
}
