//! Crash recovery in the editor: the session is autosaved into the recovery folder
//! ([`crate::editor::recovery`]) every ten seconds while it has unsaved changes, project or not;
//! earlier sessions' autosaves are offered back in a modal dialog before anything else (at start,
//! and when a project with newer unsaved changes is opened), and a restore is one undoable edit.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use eframe::egui;

use super::loading::Loading;
use super::sources::PrototypeKey;
use super::HstmmApp;
use crate::editor::command::Command;
use crate::editor::project::Project;
use crate::editor::recovery::{
    self, now_unix_ms, without_prototypes, Autosave, Offer, RecoveryDir, AUTOSAVE_INTERVAL_S,
};
use crate::Motion;

/// This session's autosave and the offers of earlier ones.
#[derive(Debug)]
pub struct Recovery {
    /// The recovery folder; `None` (tests, no data folder): nothing is autosaved.
    pub dir: Option<RecoveryDir>,
    /// This session's id (its autosave's name).
    pub session: String,
    /// Earlier sessions' unsaved work, newest first.
    pub offers: Vec<Offer>,
    /// The dialog is up (closed by "Decide later"; File > Recover… opens it again).
    pub dialog_open: bool,
    last_attempt_s: f64,
    /// The last autosave error, reported once until an autosave succeeds.
    last_error: Option<String>,
    /// What the last autosave held (project, project file, edits): an unchanged session is not
    /// written again.
    last_written: Option<(Project, Option<PathBuf>, usize)>,
}

impl Default for Recovery {
    fn default() -> Self {
        Self {
            dir: None,
            session: recovery::new_session_id(),
            offers: Vec::new(),
            dialog_open: false,
            last_attempt_s: 0.0,
            last_error: None,
            last_written: None,
        }
    }
}

/// Where the editor keeps autosaves: `HSTMM_RECOVERY_DIR`, or `recovery` in eframe's data folder
/// (`~/.local/share/hstmm/recovery` on Linux).
pub fn default_dir() -> Option<PathBuf> {
    super::switches::Switches::get()
        .recovery_dir
        .clone()
        .or_else(|| eframe::storage_dir("hstmm").map(|d| d.join("recovery")))
}

impl HstmmApp {
    /// Autosaves into `dir` from now on and offers back the unsaved work found there (files it
    /// cannot read are named in the problems and skipped).
    pub fn use_recovery_dir(&mut self, dir: RecoveryDir) {
        self.recovery.dir = Some(dir);
        self.rescan_recovery(None);
    }

    /// Looks into the folder again; the dialog opens when there is an offer (with `project`:
    /// one of that project's).
    fn rescan_recovery(&mut self, project: Option<&Path>) {
        let Some(dir) = &self.recovery.dir else {
            return;
        };
        let scan = dir.scan(Some(&self.recovery.session));
        for e in scan.problems {
            self.diagnostics.errors.push(format!("recovery: {e}"));
        }
        let wanted = project.map(|p| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()));
        let relevant = scan
            .offers
            .iter()
            .any(|o| wanted.is_none() || o.autosave.project_path == wanted);
        self.recovery.dialog_open |= relevant;
        self.recovery.offers = scan.offers;
    }

    /// After a project was opened: its unsaved changes from an earlier session, if any.
    pub(super) fn offer_recovery_of(&mut self, project: &Path) {
        self.rescan_recovery(Some(project));
    }

    /// Autosaves every [`AUTOSAVE_INTERVAL_S`] while there are unsaved changes; an idle window
    /// is woken for it (egui draws only on input otherwise).
    pub(super) fn autosave(&mut self, ctx: &egui::Context, now_s: f64) {
        if !self.editor.dirty || self.recovery.dir.is_none() {
            return;
        }
        let due_in_s = self.recovery.last_attempt_s + AUTOSAVE_INTERVAL_S - now_s;
        if due_in_s > 0.0 {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(due_in_s));
            return;
        }
        self.recovery.last_attempt_s = now_s;
        if self.recovery.last_written.as_ref() != Some(&self.autosave_contents()) {
            self.autosave_now();
        }
    }

    /// What an autosave of this session holds now: the project with the camera, its file, the
    /// edits since the save.
    fn autosave_contents(&self) -> (Project, Option<PathBuf>, usize) {
        let mut project = self.editor.project.clone();
        self.camera.store(&mut project.view);
        project.view.sync = self.playback.sync;
        (project, self.project_path.clone(), self.editor.edits)
    }

    /// Writes this session's autosave now; an error is reported once (until one succeeds).
    /// True when it was written.
    pub fn autosave_now(&mut self) -> bool {
        let Some(dir) = &self.recovery.dir else {
            return false;
        };
        let contents = self.autosave_contents();
        let autosave = Autosave::of(
            &self.recovery.session,
            &contents.0,
            contents.1.as_deref(),
            contents.2,
        );
        match dir.write(&autosave) {
            Ok(_) => {
                self.recovery.last_error = None;
                self.recovery.last_written = Some(contents);
                true
            }
            Err(e) => {
                let message = format!("autosave failed, unsaved changes are not kept: {e}");
                if self.recovery.last_error.as_ref() != Some(&message) {
                    self.diagnostics.errors.push(message.clone());
                    self.recovery.last_error = Some(message);
                }
                false
            }
        }
    }

    /// This session's work is in its project file: its autosave goes.
    pub(super) fn drop_own_autosave(&mut self) {
        if let Some(dir) = &self.recovery.dir {
            dir.remove(&self.recovery.session);
        }
        self.recovery.last_written = None;
    }

    /// A clean exit: with nothing unsaved, or when the user chose to close without saving
    /// ([`super::closing`]), the autosave goes; unsaved changes nobody decided on (the system
    /// closing the window) are autosaved and offered at the next start.
    pub fn exit_cleanly(&mut self) {
        if self.editor.dirty && self.closing != super::closing::Closing::Discarding {
            self.autosave_now();
        } else {
            self.drop_own_autosave();
        }
    }

    /// Restores offer `index`: its prototypes' files are read in the background, then the
    /// project replaces the session's as one undoable edit.
    pub fn restore_offer(&mut self, index: usize) {
        if index >= self.recovery.offers.len() {
            return;
        }
        let offer = self.recovery.offers.remove(index);
        self.recovery.dialog_open = !self.recovery.offers.is_empty();
        self.loading.push(Loading::recovered(offer));
    }

    /// Removes offer `index` and its file.
    pub fn discard_offer(&mut self, index: usize) {
        if index >= self.recovery.offers.len() {
            return;
        }
        let offer = self.recovery.offers.remove(index);
        if let Some(dir) = &self.recovery.dir {
            dir.discard(&offer);
        }
        self.recovery.dialog_open = !self.recovery.offers.is_empty();
    }

    /// The offer's prototypes are read (`None`: the file is gone or unreadable, with why): the
    /// rest is restored, the gone ones named.
    pub(super) fn apply_recovered(&mut self, offer: Offer, motions: Vec<Result<Motion, String>>) {
        let gone: Vec<usize> = motions
            .iter()
            .enumerate()
            .filter(|(_, m)| m.is_err())
            .map(|(i, _)| i)
            .collect();
        for m in motions.iter().filter_map(|m| m.as_ref().err()) {
            self.diagnostics
                .errors
                .push(format!("restored without this prototype: {m}"));
        }
        let Some(project) = without_prototypes(&offer.autosave.project, &gone) else {
            self.diagnostics.errors.push(format!(
                "{}: nothing restored, none of its prototypes can be read (the autosave is kept)",
                offer.file.display()
            ));
            self.recovery.offers.insert(0, offer);
            return;
        };
        let entries = offer.autosave.project.prototypes.iter();
        for (entry, motion) in entries.zip(motions) {
            if let Ok(m) = motion {
                self.motions.insert(PrototypeKey::of(entry), Arc::new(m));
            }
        }
        self.edit(Command::ReplaceProject(Box::new(project)));
        self.project_path = offer.autosave.project_path.clone();
        self.editor.edits += offer.autosave.edits;
        self.camera = super::camera::OrbitCamera::from_view(&self.editor.project.view);
        self.layout();
        // The work now lives in this session: its autosave replaces the earlier one.
        if self.autosave_now() || self.recovery.dir.is_none() {
            if let Some(dir) = &self.recovery.dir {
                dir.discard(&offer);
            }
        }
    }

    /// The offer, drawn over everything while it is open.
    pub(super) fn recovery_dialog(&mut self, ctx: &egui::Context) {
        if !self.recovery.dialog_open || self.recovery.offers.is_empty() {
            return;
        }
        let now = now_unix_ms();
        let mut restore = None;
        let mut discard = None;
        let mut later = false;
        let modal = egui::Modal::new(egui::Id::unique("recovery")).show(ctx, |ui| {
            ui.set_max_width(560.0);
            ui.heading("Unsaved work from an earlier session");
            ui.label(
                "hstmm closed before this work was saved. Restore it (one step you can undo), \
                 discard it, or decide later (File > Recover unsaved work).",
            );
            for (i, offer) in self.recovery.offers.iter().enumerate() {
                ui.separator();
                let a = &offer.autosave;
                ui.strong(a.summary(now));
                ui.label(format!("Prototypes: {}", a.prototype_names().join(", ")));
                ui.horizontal(|ui| {
                    if ui.button("Restore").clicked() {
                        restore = Some(i);
                    }
                    if ui.button("Discard").clicked() {
                        discard = Some(i);
                    }
                });
            }
            ui.separator();
            if ui.button("Decide later").clicked() {
                later = true;
            }
        });
        if let Some(i) = restore {
            self.restore_offer(i);
        } else if let Some(i) = discard {
            self.discard_offer(i);
        } else if later || modal.should_close() {
            self.recovery.dialog_open = false;
        }
    }
}
