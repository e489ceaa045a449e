//! Files and projects in the editor: motion files opened by the dialog and by drag-and-drop
//! through one path, projects saved (temporary file + rename) and opened with their autosave
//! offered back, the result exported, and built-in demo prototypes found by their project name.

use std::path::{Path, PathBuf};

use super::camera::OrbitCamera;
use super::scene::Figure;
use super::{timeline, HstmmApp};
use crate::demo::{handwriting, kata, walking};
use crate::editor::command::Editor;
use crate::editor::project::{self, Project, PrototypeEntry};
use crate::formats::{read_file_with, write_file, LengthUnit, ReadOptions};

impl HstmmApp {
    /// Opens files the way the dialog and drag-and-drop do: projects (`.json`) replace the
    /// session; motion files join it (the first replaces a demo). A prototype joins with the
    /// cuts of the first scaled to its length; files opened into an empty session start as one
    /// primitive with equal weights. Failures go to the error list; the session goes on.
    pub fn open_paths(&mut self, paths: &[PathBuf]) {
        let mut fresh = false;
        let mut added = false;
        for path in paths {
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json"))
            {
                self.open_project(path);
                continue;
            }
            let motion = match read_file_with(path, &read_options(self.bvh_units)) {
                Ok((_, motion)) => motion,
                Err(e) => {
                    self.errors.push(e.to_string());
                    continue;
                }
            };
            let p = &self.editor.project;
            let demo = !p.prototypes.is_empty()
                && p.prototypes.iter().all(|e| e.path.starts_with("demo:"));
            if demo || self.figures.is_empty() {
                self.reset_session();
                self.figures.clear();
                self.editor = Editor::new(Project::new(Vec::new(), Vec::new()));
                fresh = true;
            }
            let frames = motion.frame_count();
            let mut p = self.editor.project.clone();
            if p.primitive_names.is_empty() {
                p.primitive_names.push("whole".into());
                p.order = vec![0];
                p.weights = vec![vec![1.0; p.prototypes.len()]];
            }
            let cuts = match p.prototypes.first() {
                Some(first) => timeline::scaled_cuts(&first.cuts, first.frames, frames),
                None => (frames >= 2).then(|| vec![(0, frames - 1)]),
            };
            let Some(cuts) = cuts else {
                self.errors.push(format!(
                    "{}: {frames} frames are too few for {} primitives",
                    path.display(),
                    p.primitive_names.len()
                ));
                continue;
            };
            p.prototypes.push(PrototypeEntry {
                path: path.to_string_lossy().into_owned(),
                cuts,
                frames,
                units: self.bvh_units,
            });
            for row in p.weights.iter_mut() {
                row.push(0.0);
            }
            if fresh {
                let n = p.prototypes.len();
                for row in p.weights.iter_mut() {
                    *row = crate::editor::presets::equal(n);
                }
            }
            let index = self.figures.len();
            self.figures.push(Figure::new(motion, index));
            self.editor = Editor::new(p);
            self.remember(path);
            added = true;
        }
        if added {
            self.model = None;
            self.result = None;
            self.robot = None;
            self.recompute_result();
            self.layout();
        }
    }

    fn remember(&mut self, path: &Path) {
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
            Err(e) => self.errors.push(e.to_string()),
        }
    }

    /// Opens a project: its prototype files are read (demo entries regenerated); an autosave
    /// newer than the project is offered back.
    pub fn open_project(&mut self, path: &Path) {
        let project = match Project::load(path) {
            Ok(p) => p,
            Err(e) => {
                self.errors.push(e.to_string());
                return;
            }
        };
        let mut figures = Vec::with_capacity(project.prototypes.len());
        for (i, entry) in project.prototypes.iter().enumerate() {
            let motion = match project.resolve(i, path) {
                Some(file) => read_file_with(&file, &read_options(entry.units))
                    .map(|(_, m)| m)
                    .map_err(|e| e.to_string()),
                None => demo_motion(&entry.path),
            };
            match motion {
                Ok(m) => figures.push(Figure::new(m, i)),
                Err(e) => {
                    self.errors.push(format!("{}: {e}", path.display()));
                    return;
                }
            }
        }
        self.reset_session();
        self.recovery = project::recoverable(path);
        self.camera = OrbitCamera::from_view(&project.view);
        self.figures = figures;
        self.editor = Editor::new(project);
        self.project_path = Some(path.to_path_buf());
        self.state.last_project = Some(path.to_path_buf());
        self.remember(path);
        self.recompute_result();
        let camera = self.camera;
        self.layout();
        self.camera = camera;
        // The result arrives from the background: it must not move the saved camera.
        self.keep_camera_once = self.result.is_none();
    }

    /// Writes the result (or the first figure) as TRC, CSV or BVH by the extension.
    pub fn export(&mut self, path: &Path) {
        let Some(figure) = self.result.as_ref().or(self.figures.first()) else {
            self.errors.push("nothing to export".into());
            return;
        };
        if let Err(e) = write_file(&figure.motion, path) {
            self.errors.push(e.to_string());
        }
    }
}

/// How files are read: BVH in `units`, or in the unit their figure's size suggests.
pub(super) fn read_options(units: Option<LengthUnit>) -> ReadOptions {
    ReadOptions {
        bvh_units: units,
        ..ReadOptions::default()
    }
}

/// A demo prototype by its project name (`demo:walk_sad`, ...).
fn demo_motion(path: &str) -> Result<crate::Motion, String> {
    let name = path.trim_start_matches("demo:");
    let all = [walking::SAD, walking::NEUTRAL, walking::HAPPY]
        .iter()
        .map(|s| walking::walking_sequence(*s))
        .chain(
            [kata::BEGINNER, kata::INTERMEDIATE, kata::EXPERT]
                .iter()
                .map(|s| kata::kata_sequence(*s)),
        )
        .chain(
            [handwriting::WRITER_A, handwriting::WRITER_B]
                .iter()
                .map(|w| handwriting::icar(*w)),
        );
    for b in all {
        let b = b.map_err(|e| e.to_string())?;
        if b.motion.name == name {
            return Ok(b.motion);
        }
    }
    Err(format!("no built-in demo named {name:?}"))
}
