//! Cyclic prototypes (walks, runs) cut into their cycles: the hierarchy of section 2.4 with a
//! gait's cycles as movement primitives, so that every prototype's primitive k is the same step
//! and the STMM of each (section 2.3, eqs. 5-7) blends steps in step.
//!
//! - [`events`](gait_cycles): where every cycle starts (the left foot's furthest reach ahead),
//!   and whether a motion is cyclic at all.
//! - [`plan`](CyclePlan): lead-in, cycle slots mapped by phase, lead-out; the result's number of
//!   cycles and its order of primitives.
//! - [`extend`](Extension): lead-in and lead-out completed to whole cycles by periodicity, and
//!   the result cut back to the weighted prototypes' own share of them.

mod events;
mod extend;
mod plan;
mod prepare;

pub use events::{gait_cycles, GaitCycles, NotCyclic};
pub use extend::{extended, Extension};
pub use plan::{
    slot_order, weighted_count, CycleChoice, CyclePlan, LeadCrop, NoCycles, MAX_CYCLES,
};
pub use prepare::{Cycled, CyclesReport};
