//! The result of a morph as an animator gets it, the same in the editor and the CLI: the
//! synthesis of section 2.4 made rigid (a shared skeleton's forward kinematics of the blended
//! rotations, [`crate::rotation_blend`]), placed where the weighted prototypes go
//! ([`crate::align`]), and its feet planted ([`crate::contacts`]); the result of cyclic
//! prototypes is cut back to the weighted prototypes' own share of its lead-in and lead-out
//! ([`crate::cycles`]).

use crate::align::{self, Alignment, Placement, Prepared};
use crate::contacts::{ContactModel, ContactReport, ContactsOff, Leg};
use crate::cycles::LeadCrop;
use crate::hierarchy::{HierarchicalModel, MorphError, SegmentGuard, Synthesis};
use crate::motion::Motion;
use crate::rigid_edges::{RigidEdges, RigidEdgesReport};
use crate::rotation_blend::{Follow, RotationError, RotationModel};

/// What a model's results are finished with, built once per model from the prepared
/// prototypes the model was built from (at one rate).
#[derive(Debug, Clone)]
pub struct Finishing {
    /// The rotation model when the prototypes share one BVH hierarchy.
    pub rotations: Result<RotationModel, RotationError>,
    /// The prototypes' legs and foot contacts, or why the feet are left alone.
    pub contacts: Result<ContactModel, ContactsOff>,
    /// How the prototypes were aligned.
    pub alignment: Alignment,
    /// Why they were aligned or not.
    pub alignment_reason: crate::align::AlignReason,
    /// The marker figure's rigid edges, kept rigid when asked ([`Self::with_rigid_edges`]).
    pub rigid_edges: Option<RigidEdges>,
    /// For prototypes completed to whole lead-in and lead-out cycles: how the result is cut
    /// back ([`Self::with_lead_crop`]).
    pub lead_crop: Option<LeadCrop>,
    /// Per prototype, the root path of its own frames (metres; empty unless aligned frame by
    /// frame and cut back by a [`LeadCrop`]), which a result of the default count of cycles
    /// travels weighted.
    pub own_paths_m: Vec<f64>,
    /// The legs of a rigid result, whose feet are put where the position morph puts them
    /// ([`crate::contacts::follow_poses`]).
    pub legs: Vec<Leg>,
}

/// A finished result and what was done to it.
#[derive(Debug, Clone)]
pub struct Finished {
    /// Placed (when the prototypes were aligned), rigid when they share a skeleton.
    pub motion: Motion,
    /// Where the result starts (world from its first local frame; identity when not aligned).
    pub placement: Placement,
    /// What planting the feet did (`None` when contacts are off).
    pub contacts: Option<ContactReport>,
    /// The synthesis's: first frame of each output segment, then the last frame; where time
    /// was held back.
    pub boundaries: Vec<usize>,
    pub guards: Vec<SegmentGuard>,
    /// What keeping a marker figure's edges rigid did (`None` when not asked or none are).
    pub rigid_edges: Option<RigidEdgesReport>,
}

impl Finishing {
    /// `contacts`: whether feet are planted (`ContactsOff::Asked` otherwise).
    pub fn build(prepared: &Prepared, model: &HierarchicalModel, contacts: bool) -> Self {
        let rotations = RotationModel::build(&prepared.motions, model);
        let legs = match (&rotations, prepared.motions.first()) {
            (Ok(_), Some(first)) => crate::contacts::legs(first),
            _ => Vec::new(),
        };
        Self {
            rotations,
            legs,
            contacts: if contacts {
                ContactModel::build(&prepared.world)
            } else {
                Err(ContactsOff::Asked)
            },
            alignment: prepared.alignment.clone(),
            alignment_reason: prepared.decision.reason.clone(),
            rigid_edges: None,
            lead_crop: None,
            own_paths_m: Vec::new(),
        }
    }

    /// Cuts results that run from the first primitive to the last back to `crop`'s share of
    /// them (the model's prototypes are cyclic takes completed to whole cycles).
    pub fn with_lead_crop(mut self, crop: LeadCrop) -> Self {
        self.own_paths_m = match &self.alignment {
            Alignment::Frames(tracks) if tracks.len() == crop.added_frames.len() => tracks
                .iter()
                .zip(&crop.added_frames)
                .map(|(t, &(before, after))| {
                    let own = t.get(before..t.len().saturating_sub(after)).unwrap_or(&[]);
                    cumulative_path_m(own).last().copied().unwrap_or(0.0)
                })
                .collect(),
            _ => Vec::new(),
        };
        self.lead_crop = Some(crop);
        self
    }

    /// For bodies that travel (aligned frame by frame), a result's root path `result_path_m`
    /// against the prototypes' own root paths (`prototype_paths_m`), each weighted by its
    /// weight over the primitives `order` plays ([`crate::quality::root_path_ratio`]).
    pub fn root_path_ratio(
        &self,
        model: &HierarchicalModel,
        weights: &[Vec<f64>],
        order: &[usize],
        result_path_m: f64,
        prototype_paths_m: &[f64],
    ) -> Option<f64> {
        let Alignment::Frames(_) = self.alignment else {
            return None;
        };
        let lists = model.expand_weights(weights).ok()?;
        crate::quality::root_path_ratio(
            result_path_m,
            prototype_paths_m,
            &crate::quality::played_weights(&lists, order),
        )
    }

    /// Keeps the rigid edges of a marker figure rigid (prototypes without a shared skeleton,
    /// whose results are made rigid by forward kinematics instead).
    pub fn with_rigid_edges(mut self, prepared: &Prepared) -> Self {
        if self.rotations.is_err() {
            self.rigid_edges = RigidEdges::find(&prepared.motions);
        }
        self
    }

    /// The finished result of `synthesis` (made by `model` with `weights` and `order`), named
    /// `result`, with the stick figure and units of `like`. `start` moves the placed result
    /// (it gets it and says how).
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
        // The frames kept: all, or the weighted own share of a completed lead-in and lead-out
        // (cut before anything else is done to the frames), moved to keep the weighted root
        // path with the default count of cycles.
        let mut sources = None;
        let last_primitive = model.primitives.len().saturating_sub(1);
        if let (Some(crop), Some(&0), Some(&l)) = (&self.lead_crop, order.first(), order.last()) {
            if l == last_primitive && order.len() >= 3 {
                let (lead_in, lead_out) = (&expanded[0], &expanded[l]);
                let keeps_path =
                    !self.own_paths_m.is_empty() && crop.keeps_path(order.len() - 2, &expanded);
                let (first, last) = if keeps_path {
                    let all = model.frame_sources(&synthesis, order);
                    let track = self
                        .alignment
                        .result_track(0, synthesis.frames, &all, &expanded)
                        .unwrap_or_default();
                    let target_m = crop.weighted_path_m(&self.own_paths_m, &expanded);
                    let range = crop.range_keeping_path(
                        &synthesis.boundaries,
                        lead_in,
                        lead_out,
                        &cumulative_path_m(&track),
                        target_m,
                    );
                    sources = Some(all);
                    range
                } else {
                    crop.range(&synthesis.boundaries, lead_in, lead_out)
                };
                let whole = (first, last) == (0, synthesis.frames.saturating_sub(1));
                let cropped = !whole && synthesis.crop(first, last, model.dims);
                // The frames' sources, cut the same way: the first one starts the motion.
                if let (Some(all), true) = (&mut sources, cropped) {
                    all.truncate(last + 1);
                    all.drain(..first);
                    if let Some(s) = all.first_mut() {
                        s.previous.clone_from(&s.frames);
                    }
                }
            }
        }
        // Where each frame is read in the prototypes, once, when something needs it.
        let needs_sources = self.rotations.is_ok()
            || self.contacts.is_ok()
            || self.rigid_edges.is_some()
            || matches!(self.alignment, Alignment::Frames(_));
        let sources = match sources {
            Some(all) if all.len() == synthesis.frames => all,
            _ if needs_sources => model.frame_sources(&synthesis, order),
            _ => Vec::new(),
        };
        // Rigid: the forward kinematics of the blended rotations, the feet where the position
        // morph puts them.
        let skeleton = match &self.rotations {
            Ok(r) => {
                let follow = (!self.legs.is_empty()).then_some(Follow {
                    legs: &self.legs,
                    up: like.up_axis,
                });
                Some(r.make_rigid(model, &mut synthesis, &sources, weights, order, follow)?)
            }
            Err(_) => None,
        };
        let frames = synthesis.frames;
        let rigid_edges = self
            .rigid_edges
            .as_ref()
            .map(|r| r.enforce(&sources, &expanded, &mut synthesis.positions));
        let boundaries = std::mem::take(&mut synthesis.boundaries);
        let guards = std::mem::take(&mut synthesis.guards);
        let motion = model.into_motion(synthesis, "result", like)?;
        let motion = match skeleton {
            Some(sk) => motion.with_skeleton(sk)?,
            None => motion,
        };
        // Placed frame by frame where the weighted prototypes go, then moved to `start`.
        let first = order.first().copied().unwrap_or(0);
        let track = self
            .alignment
            .result_track(first, frames, &sources, &expanded);
        let mut motion = match &track {
            Some(t) => align::placed_frames(&motion, &|f| {
                t.get(f).copied().unwrap_or(Placement::IDENTITY)
            }),
            None => motion,
        };
        let mut placement = track
            .as_ref()
            .and_then(|t| t.first().copied())
            .unwrap_or(Placement::IDENTITY);
        if let Some(at) = start {
            let moved = at(&motion);
            motion = align::placed(&motion, &moved);
            placement = compose(&moved, &placement);
        }
        let contacts = match &self.contacts {
            Ok(c) => {
                let mut positions = motion.positions_m().to_vec();
                let mut skeleton = motion.skeleton().cloned();
                let report = c.enforce(&sources, &expanded, &mut positions, skeleton.as_mut());
                let present = motion.present().to_vec();
                let mut planted = motion.with_positions(positions, present)?;
                if let Some(sk) = skeleton {
                    planted = planted.with_skeleton(sk)?;
                }
                motion = planted;
                Some(report)
            }
            Err(_) => None,
        };
        Ok(Finished {
            motion,
            placement,
            contacts,
            boundaries,
            guards,
            rigid_edges,
        })
    }
}

/// The path along `track`'s offsets from its first placement to each one (metres).
fn cumulative_path_m(track: &[Placement]) -> Vec<f64> {
    let mut total = 0.0;
    let mut out = Vec::with_capacity(track.len());
    for (k, p) in track.iter().enumerate() {
        if k > 0 {
            let q = track[k - 1].offset_m;
            total += (p.offset_m[0] - q[0]).hypot(p.offset_m[1] - q[1]);
        }
        out.push(total);
    }
    out
}

/// `outer` after `inner`: world_from_local of a placement `inner` then moved by `outer`.
fn compose(outer: &Placement, inner: &Placement) -> Placement {
    let o = outer.apply(inner.offset_m);
    Placement {
        heading_rad: outer.heading_rad + inner.heading_rad,
        offset_m: o,
    }
}
