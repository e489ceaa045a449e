//! Everything derived from one session's prototypes, gathered from the panels that own each
//! part (the state types live with their panels; this module only brings them together): a new session (a demo, a project, the first file) is
//! `Session::default()`, so nothing of the previous one can be left behind by a forgotten field.

use super::analysis::Analysis;
use super::inspector::{KeyFeaturesKey, SegmentationState};
use super::scene::Figure;
use super::timeline::TimelineState;

pub use super::plots::PlotState;
pub use super::proposals::Proposals;
pub use super::result::MorphState;
pub use super::sources::{MotionStore, PrototypeKey};
pub use super::weights::WeightsState;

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
