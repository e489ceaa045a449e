//! What the editor has open: a built-in demo or a project starts a new session (its state the
//! `Default` one), the figures follow the project's prototypes (from the motion store), projects
//! are saved (temporary file + rename) and opened (read in the background by
//! [`super::loading`]) with their autosave offered back, and the result is exported.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::camera::OrbitCamera;
use super::loading::Loading;
use super::scene::{self, Figure};
use super::session::Session;
use super::sources::PrototypeKey;
use super::HstmmApp;
use crate::demo::Demo;
use crate::editor::command::Editor;
use crate::editor::project::Project;
use crate::formats::write_file;
use crate::Motion;

impl HstmmApp {
    /// Replaces the scene with a built-in demo: its prototypes side by side and their morph
    /// with equal weights, highlighted.
    pub fn load_demo(&mut self, demo: Demo) {
        let built = match demo.prototypes() {
            Ok(b) => b,
            Err(e) => {
                self.diagnostics.errors.push(format!("demo: {e}"));
                return;
            }
        };
        let project = Project::of_demo(&built);
        for (entry, b) in project.prototypes.iter().zip(built) {
            self.motions
                .insert(PrototypeKey::of(entry), Arc::new(b.motion));
        }
        self.start_session(project, None);
    }

    /// Starts a new session on `project` (its motions already in the store): everything derived
    /// from the previous one is dropped, and the undo history starts afresh.
    pub(super) fn start_session(&mut self, project: Project, path: Option<PathBuf>) {
        self.session = Session::default();
        self.editor = Editor::new(project);
        self.project_path = path;
        self.motions.retain(&self.prototype_keys());
        self.sync_figures();
        self.recompute_result();
        self.layout();
    }

    /// Where the project's prototypes come from, in order.
    fn prototype_keys(&self) -> Vec<PrototypeKey> {
        let prototypes = &self.editor.project.prototypes;
        prototypes.iter().map(PrototypeKey::of).collect()
    }

    /// Makes the figures those of the project's prototypes, in its order (figures that stay
    /// keep their visibility; the others come from the motion store). True when they changed.
    pub(super) fn sync_figures(&mut self) -> bool {
        let keys = self.prototype_keys();
        if keys == self.session.sources {
            return false;
        }
        let mut old: Vec<Option<Figure>> = std::mem::take(&mut self.session.figures)
            .into_iter()
            .map(Some)
            .collect();
        let old_sources = std::mem::take(&mut self.session.sources);
        for (i, key) in keys.into_iter().enumerate() {
            let kept = old_sources
                .iter()
                .enumerate()
                .find(|(j, k)| **k == key && old[*j].is_some())
                .and_then(|(j, _)| old[j].take());
            let figure = match kept {
                Some(mut f) => {
                    f.color = scene::PALETTE[i % scene::PALETTE.len()];
                    f
                }
                None => match self.motions.get(&key) {
                    Some(motion) => Figure::new((*motion).clone(), i),
                    None => {
                        // Not read in this run (cannot happen through the editor's paths).
                        self.diagnostics
                            .errors
                            .push(format!("{}: its motion is not loaded", key.path));
                        continue;
                    }
                },
            };
            self.session.figures.push(figure);
            self.session.sources.push(key);
        }
        let n = self.session.figures.len();
        let seg = &mut self.session.segmentation;
        seg.template = seg.template.min(n.saturating_sub(1));
        seg.inspected = seg.inspected.min(n.saturating_sub(1));
        true
    }

    pub(super) fn remember(&mut self, path: &Path) {
        let path = path.to_path_buf();
        self.state.recent_files.retain(|p| *p != path);
        self.state.recent_files.insert(0, path);
        self.state.recent_files.truncate(10);
    }

    /// Saves the project (temporary file + rename) and drops the session's autosave; on error
    /// the old file stays as it was and the window says why.
    pub fn save_project(&mut self, path: &Path) {
        let mut p = self.editor.project.clone();
        self.camera.store(&mut p.view);
        p.view.sync = self.playback.sync;
        match p.save(path) {
            Ok(()) => {
                self.editor.project = p;
                self.editor.mark_saved();
                self.drop_own_autosave();
                self.project_path = Some(path.to_path_buf());
                self.state.last_project = Some(path.to_path_buf());
                self.remember(path);
            }
            Err(e) => self.diagnostics.errors.push(e.to_string()),
        }
    }

    /// Saves the project to its file, or (never saved) to one the user chooses in a dialog.
    pub(super) fn save_project_asking(&mut self) {
        let path = self.project_path.clone().or_else(|| {
            rfd::FileDialog::new()
                .add_filter("project", &["json"])
                .save_file()
        });
        if let Some(path) = path {
            self.save_project(&path);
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
        self.offer_recovery_of(path);
        self.state.last_project = Some(path.to_path_buf());
        self.remember(path);
        self.camera = camera;
        // The result arrives from the background: it must not move the saved camera.
        self.session.keep_camera_once = self.session.morph.result.is_none();
    }

    /// Writes the result as TRC, CSV, BVH, glTF or GLB by the extension; without a result nothing is
    /// written, and the window says why.
    pub fn export(&mut self, path: &Path) {
        let Some(figure) = self.session.morph.result.as_ref() else {
            self.diagnostics.errors.push(format!(
                "{}: nothing written, there is no result yet (it is still being built, or the \
                 morph failed: see the problems above)",
                path.display()
            ));
            return;
        };
        if let Err(e) = write_file(&figure.motion, path) {
            self.diagnostics.errors.push(e.to_string());
        }
    }
}
