//! The editor's state, split by the panel it belongs to. [`Session`] is everything derived from
//! one session's prototypes: a new session (a demo, a project, the first file) is
//! `Session::default()`, so nothing of the previous one can be left behind by a forgotten field.

use std::collections::VecDeque;
use std::sync::Arc;

use super::analysis::Analysis;
use super::inspector::SegmentOutcome;
use super::jobs::Job;
use super::result::{Built, ModelKey, ModelOutcome};
use super::scene::Figure;
use crate::editor::auto_segment::Proposal;
use crate::editor::project::PrototypeEntry;
use crate::editor::timeline::BoundaryDrag;
use crate::formats::csv_columns::ColumnMapping;
use crate::formats::LengthUnit;
use crate::hierarchy::{SegmentCache, SegmentGuard};
use crate::robot::Retargeting;
use crate::Motion;

/// Everything derived from the prototypes of one session.
#[derive(Default)]
pub struct Session {
    /// The prototypes' figures, in the project's order.
    pub figures: Vec<Figure>,
    /// Where each figure's motion came from (parallel to `figures`).
    pub sources: Vec<PrototypeKey>,
    pub morph: MorphState,
    pub timeline: TimelineState,
    pub segmentation: SegmentationState,
    pub proposals: Proposals,
    /// Key-feature frames per prototype (boundaries snap to them, the trajectory plot marks
    /// them), with what they were found from.
    pub(super) key_features: Option<(KeyFeaturesKey, Vec<Vec<usize>>)>,
    /// The PA-10 panel (its camera is framed on each session's arm).
    pub robot: super::robot_view::RobotPanel,
    /// A performance being analysed (File > Analyse performance…).
    pub analysis: Option<Analysis>,
    /// An opened project's camera is kept when its result arrives.
    pub keep_camera_once: bool,
}

/// The morph result and the model behind it (the result panel, the PA-10 panel).
#[derive(Default)]
pub struct MorphState {
    pub result: Option<Figure>,
    /// The PA-10 writing the result (handwriting).
    pub robot: Option<Figure>,
    /// The hierarchical model of the prototypes and cuts with its key (rebuilt in the
    /// background only when they change; a weight change only synthesises).
    pub(super) model: Option<(ModelKey, Built)>,
    /// Recently used models (undo of a cut edit is instant).
    pub(super) cache: VecDeque<(ModelKey, Built)>,
    /// The last synthesis's output segments and the key of the model that made them (a weight
    /// change recomputes only the segments it touches).
    pub(super) segment_cache: Option<(ModelKey, SegmentCache)>,
    pub(super) job: Option<Job<ModelOutcome, ModelKey>>,
    /// The key whose model failed (not retried until the cuts change).
    pub(super) failed: Option<ModelKey>,
    /// Where the last synthesis held time back.
    pub guards: Vec<SegmentGuard>,
    /// The PA-10's retargeting of the result (Fig. 16 series).
    pub retargeting: Option<Retargeting>,
    /// First frame of each of the result's primitives, then its last frame.
    pub boundaries: Vec<usize>,
    /// The result's foot contacts as planted (`None`: contacts off).
    pub contacts: Option<crate::contacts::ContactReport>,
    /// The result's feet where they are low against the prototypes', measured without the
    /// contact detector (`crate::quality::low_feet`; `None`: no feet).
    pub low_feet: Option<crate::quality::low_feet::LowFeetVsPrototypes>,
}

/// The timeline of primitives: selection, drags and text fields being edited.
pub struct TimelineState {
    /// The primitive chosen on the timeline (weights pad, inspector, rename, delete).
    pub selected: usize,
    pub boundary_drag: Option<BoundaryDrag>,
    /// A result block being dragged to a new place in the order: its position and the
    /// pointer's last x.
    pub(super) order_drag: Option<(usize, f32)>,
    /// The name being edited: (primitive, text), and whether its field has focus.
    pub(super) rename_buffer: (usize, String),
    pub(super) rename_focus: bool,
    /// The order being typed, and whether its field has focus.
    pub(super) order_buffer: (String, bool),
}

impl Default for TimelineState {
    fn default() -> Self {
        Self {
            selected: 0,
            boundary_drag: None,
            order_drag: None,
            rename_buffer: (usize::MAX, String::new()),
            rename_focus: false,
            order_buffer: (String::new(), false),
        }
    }
}

/// What the key features of the timeline's snapping depend on.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyFeaturesKey {
    pub sources: Vec<PrototypeKey>,
    pub points: Vec<String>,
    pub params: crate::segmentation::SegmentationParams,
}

/// The segmentation panel's choices for this session's prototypes: the template prototype and
/// the prototype the inspector shows (how boundaries are judged and whether the prototypes
/// learn from each other are kept across sessions: [`super::ui_state::SegmentationChoices`]).
#[derive(Default)]
pub struct SegmentationState {
    pub template: usize,
    pub inspected: usize,
    /// The characteristic points being typed, and whether the field has focus.
    pub(super) points_buffer: (String, bool),
}

/// Automatic segmentation's run: the job, its proposals, and whether they await accept/reject.
#[derive(Default)]
pub struct Proposals {
    pub(super) job: Option<Job<SegmentOutcome>>,
    pub list: Vec<Proposal>,
    pub pending: bool,
}

/// The weights panel's choices (kept across sessions).
pub struct WeightsState {
    /// Weight gradient preset: from and to prototype.
    pub gradient: (usize, usize),
    /// Weight sliders: convex rows (sum 1) or free (exaggeration).
    pub convex: bool,
    /// Weight sliders move every primitive's weights together.
    pub same_for_all: bool,
}

impl Default for WeightsState {
    fn default() -> Self {
        Self {
            gradient: (0, 1),
            convex: true,
            same_for_all: false,
        }
    }
}

/// The plot panel's choices: which point and axis the trajectory plot shows.
pub struct PlotState {
    pub point: String,
    pub axis: usize,
}

impl Default for PlotState {
    fn default() -> Self {
        Self {
            point: String::new(),
            axis: 1,
        }
    }
}

/// Where a prototype's motion comes from: its file (or demo name), read how.
#[derive(Debug, Clone, PartialEq)]
pub struct PrototypeKey {
    pub path: String,
    pub units: Option<LengthUnit>,
    pub columns: Option<ColumnMapping>,
}

impl PrototypeKey {
    pub fn of(entry: &PrototypeEntry) -> Self {
        Self {
            path: entry.path.clone(),
            units: entry.units,
            columns: entry.columns.clone(),
        }
    }
}

/// Motions read in this run, by where they came from: undo and redo of adding, removing or
/// replacing a prototype bring its figure back without reading the file again.
#[derive(Default)]
pub struct MotionStore {
    motions: Vec<(PrototypeKey, Arc<Motion>)>,
}

impl MotionStore {
    pub fn insert(&mut self, key: PrototypeKey, motion: Arc<Motion>) {
        self.motions.retain(|(k, _)| *k != key);
        self.motions.push((key, motion));
    }

    pub fn get(&self, key: &PrototypeKey) -> Option<Arc<Motion>> {
        self.motions
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, m)| m.clone())
    }

    /// Forgets motions no longer named by `keep` (a new session).
    pub fn retain(&mut self, keep: &[PrototypeKey]) {
        self.motions.retain(|(k, _)| keep.contains(k));
    }
}
