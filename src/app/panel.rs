//! What a panel reads and what it asks for. Each panel (weights, timeline, segmentation) keeps
//! its own state and draws itself with `ui(&mut self, ui, &PanelView) -> Option<Action>`: it
//! reads the session through the read-only [`PanelView`] and returns what it wants done, which
//! the app applies at the end of the frame through one path ([`super::HstmmApp::apply`]), edits
//! through the editor's undo history.

use super::proposals::Proposals;
use super::result::MorphState;
use super::scene::Figure;
use super::sources::PrototypeKey;
use crate::editor::command::{Command, Editor};
use crate::editor::playback::{Playback, Sync};
use crate::editor::project::Project;

/// The session as the panels see it this frame.
pub struct PanelView<'a> {
    pub project: &'a Project,
    pub figures: &'a [Figure],
    /// Where each figure's motion came from.
    pub sources: &'a [PrototypeKey],
    pub morph: &'a MorphState,
    /// Automatic segmentation's run and proposals.
    pub proposals: &'a Proposals,
    /// Key-feature frames per prototype.
    pub key_features: &'a [Vec<usize>],
    /// A performance under analysis.
    pub analysis: Option<&'a Figure>,
    /// The template prototype of automatic segmentation.
    pub template: usize,
    /// Proposed boundaries below this confidence are doubtful.
    pub doubtful_below: f64,
    pub playback: &'a Playback,
    /// The primitive chosen on the timeline.
    pub selected: usize,
    pub dark: bool,
    /// How figures are drawn, and whether there is a GPU to draw 3-D views with.
    pub figure_style: super::scene::FigureStyle,
    pub has_gpu: bool,
    pub can_undo: bool,
    pub can_redo: bool,
}

impl<'a> PanelView<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        editor: &'a Editor,
        figures: &'a [Figure],
        sources: &'a [PrototypeKey],
        morph: &'a MorphState,
        proposals: &'a Proposals,
        key_features: &'a [Vec<usize>],
        analysis: Option<&'a Figure>,
        (template, doubtful_below): (usize, f64),
        playback: &'a Playback,
        selected: usize,
        ui_state: &super::UiState,
        has_gpu: bool,
    ) -> Self {
        Self {
            project: &editor.project,
            figures,
            sources,
            morph,
            proposals,
            key_features,
            analysis,
            template,
            doubtful_below,
            playback,
            selected,
            dark: ui_state.dark,
            figure_style: ui_state.figure_style,
            has_gpu,
            can_undo: editor.can_undo(),
            can_redo: editor.can_redo(),
        }
    }

    /// The playback time at which a motion of `frames` frames at `fps` shows `frame`.
    pub fn time_of_frame(&self, frame: usize, frames: usize, fps: f64) -> f64 {
        match self.playback.sync {
            Sync::Normalized => {
                frame as f64 / frames.saturating_sub(1).max(1) as f64 * self.playback.duration_s()
            }
            Sync::Absolute => frame as f64 / fps.max(1e-9),
        }
    }

    /// The frame figure `f` shows at the playback cursor.
    pub fn frame_of(&self, f: &Figure) -> usize {
        self.playback
            .frame_of(f.motion.frame_count(), f.motion.fps())
    }

    /// The project's characteristic points, or those guessed from the template's names.
    pub fn characteristic_points(&self) -> Vec<String> {
        let chosen = &self.project.characteristic_points;
        if !chosen.is_empty() {
            return chosen.clone();
        }
        let template = self.template.min(self.figures.len().saturating_sub(1));
        self.figures
            .get(template)
            .map(|f| crate::editor::auto_segment::default_points(&f.motion))
            .unwrap_or_default()
    }

    /// The split of the chosen primitive where the cursor is (the S key, Split at cursor).
    pub fn split_command(&self) -> Option<Command> {
        let frame = self.frame_of(self.figures.first()?);
        crate::editor::timeline::split_command(self.project, frame, self.selected)
    }

    /// The prototypes, then the result, the robot and a performance under analysis.
    pub fn all_figures(&self) -> impl Iterator<Item = &'a Figure> {
        self.figures
            .iter()
            .chain(self.morph.result.iter())
            .chain(self.morph.robot.iter())
            .chain(self.analysis)
    }

    /// The prototypes' names, in order.
    pub fn names(&self) -> Vec<String> {
        self.figures.iter().map(|f| f.motion.name.clone()).collect()
    }
}

/// What a panel asks the app to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// An edit of the project; edits of one drag `gesture` are one undo step.
    Edit {
        command: Command,
        gesture: Option<u64>,
    },
    Undo,
    Redo,
    /// Choose a primitive (weights pad, inspector, rename, delete).
    Select(usize),
    /// Move the playback cursor to this time.
    Seek {
        time_s: f64,
    },
    /// Segment every prototype but the template, in the background.
    StartSegmentation,
    AcceptProposals,
    RejectProposals,
    /// Move a proposed boundary (after primitive `after` of `prototype`'s proposal) to its
    /// alternative, or back.
    SwapAlternative {
        prototype: usize,
        after: usize,
    },
    /// Something the user typed that cannot be used: shown in the problems list.
    Problem(String),
    /// Every primitive's weights from the analysed performance's estimate (with free sliders
    /// when the estimate extrapolates).
    UseEstimatedWeights {
        free_sliders: bool,
    },
    /// Close the analysis of a performance.
    CloseAnalysis,
    /// Analyse this occurrence of the recording under analysis as the performance.
    AnalyseOccurrence(usize),
    /// Add this occurrence of the recording under analysis as a prototype.
    AddOccurrence(usize),
    /// Cut walks into cycles (with the result's number of cycles), or back into whole takes.
    SetCycles(crate::cycles::CycleChoice),
}

impl Action {
    /// An edit of its own (not part of a drag).
    pub fn edit(command: Command) -> Self {
        Self::Edit {
            command,
            gesture: None,
        }
    }
}

/// A [`PanelView`] of `app`'s fields (disjoint from the panel states it is used beside).
macro_rules! panel_view {
    ($app:expr) => {
        $crate::app::panel::PanelView::new(
            &$app.editor,
            &$app.session.figures,
            &$app.session.sources,
            &$app.session.morph,
            &$app.session.proposals,
            $app.session
                .key_features
                .as_ref()
                .map_or(&[][..], |(_, all)| all.as_slice()),
            $app.session.analysis.as_ref().map(|a| &a.figure),
            (
                $app.session.segmentation.template,
                $app.state.segmentation.doubtful_below,
            ),
            &$app.playback,
            $app.session.timeline.selected,
            &$app.state,
            $app.has_gpu(),
        )
    };
}
pub(crate) use panel_view;
