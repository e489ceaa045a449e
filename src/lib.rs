//! # hstmm — Hierarchical Spatio-Temporal Morphable Models
//!
//! An implementation of Ilg, Bakır, Mezger and Giese, *On the Representation, Learning and
//! Transfer of Spatio-Temporal Movement Characteristics* (`../shared/docs/hstmm-paper.md`):
//! motion-capture prototypes are cut into movement primitives, put into spatio-temporal
//! correspondence, blended primitive by primitive and concatenated without seams.
//!
//! Modules, by part of the paper:
//! - [`motion`]: the trajectories ζ(t) (section 2.3) as named 3-D points at a fixed rate.
//! - [`formats`]: reading recordings (BVH, C3D, TRC, CSV, UNIPEN) and writing results.
//! - [`signal`]: Savitzky-Golay smoothing and velocity (footnote 5).
//! - [`features`]: key features, the zero-velocity points of κ(t) (section 2.1).
//! - [`segmentation`]: identification of movement primitives (section 2.2, eqs. 1-4), refined by
//!   aligning whole trajectories (section 2.3), with a confidence per boundary.
//! - [`correspondence`]: spatio-temporal correspondence τ(t), ξ(t) (section 2.3, eqs. 5-6).
//! - [`reference`](mod@reference): the reference trajectory ζ_0 (section 2.3, footnote 2).
//! - [`morph`]: linear combination of the shifts (section 2.3, eq. 7).
//! - [`hierarchy`]: the hierarchical model, normalisation, blend and concatenation (section 2.4,
//!   eqs. 8-9).
//! - [`cycles`]: cyclic prototypes (walks, runs) cut into their cycles, slots by phase, lead-in
//!   and lead-out completed by periodicity: the hierarchy of section 2.4 for gaits.
//! - [`rotation_blend`]: BVH joint rotations combined on the same correspondence.
//! - [`align`]: prototypes in the frame of their root and heading, frame by frame (after Kovar
//!   and Gleicher's registration), and the result placed by integrating their steps and turns.
//! - [`contacts`]: foot contacts found, carried to the result and enforced with leg IK (after
//!   Kovar, Schreiner and Gleicher's footskate cleanup).
//! - [`rigid_edges`]: a marker figure's rigid edges kept rigid.
//! - [`finish`]: the result as the editor and the CLI give it (rigid, placed, feet planted).
//! - [`quality`]: what makes a result usable, measured (skate, floor, bones, path; the feet where
//!   low without a contact detector).
//! - [`robot`]: imitation on the PA-10 robot arm (section 5.2, eqs. 10-19).
//! - [`demo`]: the built-in demos (walking styles, kata skill levels, two writers' "ICAR").
//! - [`editor`]: the editor's UI-free state: playback, projects, commands with undo.
//! - `app` (feature `gui`): the desktop editor.
//! - [`cli`]: the `hstmm` command line.

pub mod align;
#[cfg(feature = "gui")]
pub mod app;
pub mod atomic_write;
pub mod cli;
pub mod contacts;
pub mod correspondence;
pub mod cycles;
pub mod demo;
pub mod editor;
pub mod estimate;
pub mod features;
pub mod finish;
pub mod formats;
pub mod hierarchy;
pub mod linalg;
pub mod morph;
pub mod motion;
pub mod parallel;
pub mod quality;
pub mod reference;
pub mod rigid_edges;
pub mod robot;
pub mod rotation_blend;
pub mod segmentation;
pub mod signal;
pub mod time_axis;

pub use formats::{read_file, Format};
pub use motion::Motion;
