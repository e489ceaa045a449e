//! One path for every change: panels' actions ([`panel::Action`]) and edits of the project
//! through the editor's undo history, after which the figures follow the project's prototypes
//! and the result is brought up to date.

use super::panel;
use super::HstmmApp;
use crate::editor::command::Command;

impl HstmmApp {
    /// Applies an edit through the editor (one path, with undo) and updates the result in place:
    /// the figures keep their places and the camera stays.
    pub fn edit(&mut self, command: Command) {
        self.edit_in_gesture(command, None);
    }

    /// An edit that belongs to a continuous gesture (a drag): the gesture is one undo step.
    pub fn edit_in_gesture(&mut self, command: Command, gesture: Option<u64>) {
        match self.editor.apply_in_gesture(command, gesture) {
            Ok(()) => self.after_edit(),
            Err(e) => self.diagnostics.errors.push(e.to_string()),
        }
    }

    /// Undo (`true`) or redo (`false`) one edit.
    pub fn undo_redo(&mut self, undo: bool) {
        let changed = if undo {
            self.editor.undo()
        } else {
            self.editor.redo()
        };
        if changed {
            self.after_edit();
        }
    }

    /// Does what a panel asked for (nothing for `None`).
    pub fn apply(&mut self, action: Option<panel::Action>) {
        use panel::Action;
        let Some(action) = action else {
            return;
        };
        match action {
            Action::Edit { command, gesture } => self.edit_in_gesture(command, gesture),
            Action::Undo => self.undo_redo(true),
            Action::Redo => self.undo_redo(false),
            Action::Select(primitive) => self.session.timeline.selected = primitive,
            Action::Seek { time_s } => self.playback.seek(time_s),
            Action::StartSegmentation => self.start_segmentation(),
            Action::AcceptProposals => self.accept_proposals(),
            Action::RejectProposals => self.session.proposals.pending = false,
            Action::SwapAlternative { prototype, after } => self.swap_alternative(prototype, after),
            Action::Problem(message) => self.diagnostics.errors.push(message),
            Action::UseEstimatedWeights { free_sliders } => {
                if let Some(c) = self.use_estimated_weights() {
                    if free_sliders {
                        // Free sliders, so that extrapolated weights show as they are.
                        self.weights.convex = false;
                    }
                    self.edit(c);
                }
            }
            Action::SetCycles(choice) => self.set_cycles(choice),
            Action::CloseAnalysis => {
                self.session.analysis = None;
                self.layout();
            }
            Action::AnalyseOccurrence(k) => self.analyse_occurrence(k),
            Action::AddOccurrence(k) => self.add_occurrence(k),
        }
    }

    /// After the project changed: figures for its prototypes, then the result.
    fn after_edit(&mut self) {
        if self.sync_figures() {
            // Walks opened as whole takes are laid out in their cycles.
            self.lay_out_cycles();
            self.session.morph.result = None;
            self.session.morph.robot = None;
            self.recompute_result();
            self.layout();
        } else {
            self.refresh_result();
        }
    }
}
