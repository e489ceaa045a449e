//! The result of a morph as an animator gets it, the same in the editor and the CLI: the
//! synthesis of section 2.4 made rigid (a shared skeleton's forward kinematics of the blended
//! rotations, [`crate::rotation_blend`]), its feet planted ([`crate::contacts`]), and placed
//! where the weighted prototypes stand ([`crate::align`]).

use crate::align::{self, Placement};
use crate::contacts::{ContactModel, ContactReport, ContactsOff};
use crate::hierarchy::{HierarchicalModel, MorphError, SegmentGuard, Synthesis};
use crate::motion::Motion;
use crate::rotation_blend::{RotationError, RotationModel};

/// What a model's results are finished with, built once per model from the prototypes the
/// model was built from (aligned, at one rate).
#[derive(Debug, Clone)]
pub struct Finishing {
    /// The rotation model when the prototypes share one BVH hierarchy.
    pub rotations: Result<RotationModel, RotationError>,
    /// The prototypes' legs and foot contacts, or why the feet are left alone.
    pub contacts: Result<ContactModel, ContactsOff>,
    /// Each prototype's placement (world from aligned) when bodies were aligned.
    pub placements: Option<Vec<Placement>>,
}

/// A finished result and what was done to it.
#[derive(Debug, Clone)]
pub struct Finished {
    /// Placed (when the prototypes were aligned), rigid when they share a skeleton.
    pub motion: Motion,
    /// Where the result was placed (identity when not aligned).
    pub placement: Placement,
    /// What planting the feet did (`None` when contacts are off).
    pub contacts: Option<ContactReport>,
    /// The synthesis's: first frame of each output segment, then the last frame; where time
    /// was held back.
    pub boundaries: Vec<usize>,
    pub guards: Vec<SegmentGuard>,
}

impl Finishing {
    /// `contacts`: whether feet are planted (`ContactsOff::Asked` otherwise).
    pub fn build(
        prototypes: &[Motion],
        model: &HierarchicalModel,
        placements: Option<Vec<Placement>>,
        contacts: bool,
    ) -> Self {
        Self {
            rotations: RotationModel::build(prototypes, model),
            contacts: if contacts {
                ContactModel::build(prototypes)
            } else {
                Err(ContactsOff::Asked)
            },
            placements,
        }
    }

    /// Where the result of `weights` (expanded: one list per primitive) and `order` stands by
    /// default: the weighted prototypes' placements with the first primitive's weights, so
    /// that unit weights leave a prototype where it was recorded.
    pub fn placement(&self, weights: &[Vec<f64>], order: &[usize]) -> Placement {
        match &self.placements {
            Some(ps) => {
                let first = order.first().and_then(|&q| weights.get(q));
                align::blended(ps, first.map_or(&[][..], Vec::as_slice))
            }
            None => Placement::IDENTITY,
        }
    }

    /// The finished result of `synthesis` (made by `model` with `weights` and `order`), named
    /// `result`, with the stick figure and units of `like`. `start` places it instead of the
    /// default placement (it gets the unplaced result).
    pub fn finish(
        &self,
        model: &HierarchicalModel,
        mut synthesis: Synthesis,
        weights: &[Vec<f64>],
        order: &[usize],
        like: &Motion,
        start: Option<&dyn Fn(&Motion) -> Placement>,
    ) -> Result<Finished, MorphError> {
        let expanded = model.expand_weights(weights)?;
        let mut skeleton = match &self.rotations {
            Ok(r) => Some(r.make_rigid(model, &mut synthesis, weights, order)?),
            Err(_) => None,
        };
        let contacts = self.contacts.as_ref().ok().map(|c| {
            let sources = model.frame_sources(&synthesis, order);
            c.enforce(
                &sources,
                &expanded,
                &mut synthesis.positions,
                skeleton.as_mut(),
            )
        });
        let boundaries = std::mem::take(&mut synthesis.boundaries);
        let guards = std::mem::take(&mut synthesis.guards);
        let motion = model.into_motion(synthesis, "result", like)?;
        let motion = match skeleton {
            Some(sk) => motion.with_skeleton(sk)?,
            None => motion,
        };
        let placement = match start {
            Some(at) => at(&motion),
            None => self.placement(&expanded, order),
        };
        let motion = if self.placements.is_some() || start.is_some() {
            align::placed(&motion, &placement)
        } else {
            motion
        };
        Ok(Finished {
            motion,
            placement,
            contacts,
            boundaries,
            guards,
        })
    }
}
