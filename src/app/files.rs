//! Projects in the editor: saved (temporary file + rename), opened (read in the background by
//! [`super::loading`]) with their autosave offered back, and the result exported.

use std::path::Path;
use std::sync::Arc;

use super::camera::OrbitCamera;
use super::loading::Loading;
use super::session::PrototypeKey;
use super::HstmmApp;
use crate::editor::project::{self, Project};
use crate::formats::write_file;
use crate::Motion;

impl HstmmApp {
    pub(super) fn remember(&mut self, path: &Path) {
        let path = path.to_path_buf();
        self.state.recent_files.retain(|p| *p != path);
        self.state.recent_files.insert(0, path);
        self.state.recent_files.truncate(10);
    }

    /// Saves the project (temporary file + rename) and drops its autosave.
    pub fn save_project(&mut self, path: &Path) {
        let mut p = self.editor.project.clone();
        self.camera.store(&mut p.view);
        p.view.sync = self.playback.sync;
        match p.save(path) {
            Ok(()) => {
                self.editor.project = p;
                self.editor.dirty = false;
                project::discard_autosave(path);
                self.project_path = Some(path.to_path_buf());
                self.state.last_project = Some(path.to_path_buf());
                self.remember(path);
            }
            Err(e) => self.diagnostics.errors.push(e.to_string()),
        }
    }

    /// Opens a project in the background: its prototype files are read (demo entries
    /// generated); an autosave newer than the project is offered back.
    pub fn open_project(&mut self, path: &Path) {
        self.loading.push(Loading::project(path.to_path_buf()));
    }

    /// A project read with its motions becomes the session, its camera kept.
    pub(super) fn open_loaded_project(
        &mut self,
        path: &Path,
        project: Project,
        motions: Vec<Motion>,
    ) {
        for (entry, motion) in project.prototypes.iter().zip(motions) {
            self.motions
                .insert(PrototypeKey::of(entry), Arc::new(motion));
        }
        let camera = OrbitCamera::from_view(&project.view);
        self.start_session(project, Some(path.to_path_buf()));
        self.recovery = project::recoverable(path);
        self.state.last_project = Some(path.to_path_buf());
        self.remember(path);
        self.camera = camera;
        // The result arrives from the background: it must not move the saved camera.
        self.session.keep_camera_once = self.session.morph.result.is_none();
    }

    /// Writes the result (or the first figure) as TRC, CSV or BVH by the extension.
    pub fn export(&mut self, path: &Path) {
        let Some(figure) = self
            .session
            .morph
            .result
            .as_ref()
            .or(self.session.figures.first())
        else {
            self.diagnostics.errors.push("nothing to export".into());
            return;
        };
        if let Err(e) = write_file(&figure.motion, path) {
            self.diagnostics.errors.push(e.to_string());
        }
    }
}
