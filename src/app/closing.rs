//! Closing the window with unsaved changes: asked first (Save, Close without saving, Cancel), so
//! that no click loses work by accident. Closing without saving is the one way an autosave is
//! removed with work in it; a close nobody answered (the system shutting down) keeps it.

use eframe::egui;

use super::HstmmApp;

/// Where a close of the window stands.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub enum Closing {
    /// Nobody asked to close.
    #[default]
    Open,
    /// The window was asked to close with unsaved changes: the question is up.
    Asking,
    /// The user chose to close without saving.
    Discarding,
}

impl HstmmApp {
    /// The window was asked to close: true when it may (nothing unsaved, or the user chose to
    /// discard it); otherwise the question goes up.
    pub fn close_requested(&mut self) -> bool {
        if !self.editor.dirty || self.closing == Closing::Discarding {
            return true;
        }
        self.closing = Closing::Asking;
        false
    }

    /// Once a frame: a close of the window waits for the answer while there are unsaved changes.
    pub(super) fn handle_close(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && !self.close_requested() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
        }
        self.close_dialog(ctx);
    }

    fn close_dialog(&mut self, ctx: &egui::Context) {
        if self.closing != Closing::Asking {
            return;
        }
        let edits = self.editor.edits;
        let what = match &self.project_path {
            Some(p) => p
                .file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()),
            None => "This session (never saved as a project)".into(),
        };
        let mut choice = None;
        let modal = egui::Modal::new(egui::Id::unique("closing")).show(ctx, |ui| {
            ui.set_max_width(480.0);
            ui.heading("Save changes before closing?");
            ui.label(format!(
                "{what} has {edits} unsaved edit{}.",
                if edits == 1 { "" } else { "s" }
            ));
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    choice = Some(Answer::Save);
                }
                if ui.button("Close without saving").clicked() {
                    choice = Some(Answer::Discard);
                }
                if ui.button("Cancel").clicked() {
                    choice = Some(Answer::Cancel);
                }
            });
        });
        match choice {
            Some(Answer::Save) => {
                self.save_project_asking();
                if self.editor.dirty {
                    // Not saved (cancelled, or the save failed and says why): stay open.
                    self.closing = Closing::Open;
                } else {
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Some(Answer::Discard) => {
                self.closing = Closing::Discarding;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            Some(Answer::Cancel) => self.closing = Closing::Open,
            None if modal.should_close() => self.closing = Closing::Open,
            None => {}
        }
    }
}

enum Answer {
    Save,
    Discard,
    Cancel,
}
