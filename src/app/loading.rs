//! Files read in the background: motion files, projects (with their prototypes' files) and
//! performances to analyse are read and parsed on a worker thread with a byte counter, so that
//! the window keeps drawing (and shows a bar) while a large file loads. What they give is then
//! applied on the UI thread as editor commands: adding prototypes is an undoable edit.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use super::jobs::Job;
use super::sources::PrototypeKey;
use super::HstmmApp;
use crate::editor::command::{applied, Command};
use crate::editor::project::{Project, PrototypeEntry};
use crate::editor::recovery::Offer;
use crate::editor::timeline::scaled_cuts;
use crate::formats::csv_columns::{header_columns, ColumnMapping};
use crate::formats::{read_file_counting, Format, FormatErrorKind, LengthUnit, ReadError};
use crate::Motion;

/// What a load is for.
#[derive(Debug, Clone, PartialEq)]
pub enum Purpose {
    /// Prototypes joining the session (the first replaces a demo).
    Prototypes,
    /// Prototype `index` read again from another file.
    Replace(usize),
    /// A project replacing the session.
    Project,
    /// A performance to analyse.
    Performance,
    /// An earlier session's autosave being restored.
    Recovered,
}

/// One file to read, and how.
#[derive(Debug, Clone)]
pub struct Request {
    pub path: PathBuf,
    pub units: Option<LengthUnit>,
    pub columns: Option<ColumnMapping>,
}

/// Why a file gave no motion.
#[derive(Debug, Clone)]
pub enum Failure {
    /// Reading or parsing failed (the message names the file).
    Error(String),
    /// A CSV in another layout than the documented one: its header columns, for a mapping.
    NeedsMapping { headers: Vec<String>, error: String },
}

/// What a finished load gives.
pub enum Loaded {
    Motions(Vec<(Request, Result<Motion, Failure>)>),
    Project {
        path: PathBuf,
        outcome: Box<Result<(Project, Vec<Motion>), String>>,
    },
    /// An autosave's prototypes, each read or why not.
    Recovered {
        offer: Box<Offer>,
        motions: Vec<Result<Motion, String>>,
    },
}

/// A load in progress.
pub struct Loading {
    pub(super) job: Job<Loaded, Purpose>,
    /// What is being read, for the bar.
    pub label: String,
    bytes_total: usize,
    bytes_read: Arc<AtomicUsize>,
}

impl Loading {
    /// Starts reading `requests` (motion files) for `purpose`.
    pub fn motions(purpose: Purpose, requests: Vec<Request>) -> Self {
        let label = label_of(requests.iter().map(|r| r.path.as_path()));
        let bytes_total = requests.iter().map(|r| file_size(&r.path)).sum();
        Self::spawn(purpose, label, bytes_total, move |counter| {
            let mut done = 0;
            let mut out = Vec::with_capacity(requests.len());
            for r in requests {
                let outcome = read_counting(&r, done, counter);
                done += file_size(&r.path);
                out.push((r, outcome));
            }
            Loaded::Motions(out)
        })
    }

    /// Starts reading the project at `path` and its prototypes' files (demo entries generated).
    pub fn project(path: PathBuf) -> Self {
        let label = label_of(std::iter::once(path.as_path()));
        // The files' sizes are known once the project is read: count the project alone first.
        let bytes_total = file_size(&path);
        Self::spawn(Purpose::Project, label, bytes_total, move |counter| {
            let outcome = read_project(&path, counter);
            Loaded::Project {
                path,
                outcome: Box::new(outcome),
            }
        })
    }

    /// Starts reading the prototypes of an autosave (files that are gone are named, not fatal).
    pub fn recovered(offer: Offer) -> Self {
        let project = &offer.autosave.project;
        let label = format!(
            "{} (restoring)",
            label_of(project.prototypes.iter().map(|e| Path::new(&e.path)),)
        );
        let bytes_total = project
            .prototypes
            .iter()
            .map(|e| file_size(Path::new(&e.path)))
            .sum();
        Self::spawn(Purpose::Recovered, label, bytes_total, move |counter| {
            let mut done = 0;
            let mut motions = Vec::with_capacity(offer.autosave.project.prototypes.len());
            for entry in &offer.autosave.project.prototypes {
                motions.push(read_entry(entry, Path::new(&entry.path), done, counter));
                done += file_size(Path::new(&entry.path));
            }
            Loaded::Recovered {
                offer: Box::new(offer),
                motions,
            }
        })
    }

    fn spawn(
        purpose: Purpose,
        label: String,
        bytes_total: usize,
        work: impl FnOnce(&AtomicUsize) -> Loaded + Send + 'static,
    ) -> Self {
        let bytes_read = Arc::new(AtomicUsize::new(0));
        let counter = bytes_read.clone();
        let job = Job::spawn(purpose, 1, move |finished| {
            let loaded = work(&counter);
            finished.store(1, Ordering::Relaxed);
            loaded
        });
        Self {
            job,
            label,
            bytes_total: bytes_total.max(1),
            bytes_read,
        }
    }

    /// The read fraction in [0, 1] and whether reading is over (parsing goes on).
    pub fn progress(&self) -> (f32, bool) {
        let read = self.bytes_read.load(Ordering::Relaxed);
        let fraction = (read as f64 / self.bytes_total as f64).min(1.0) as f32;
        (fraction, read >= self.bytes_total)
    }
}

fn file_size(path: &Path) -> usize {
    std::fs::metadata(path).map_or(0, |m| m.len() as usize)
}

fn label_of<'a>(paths: impl Iterator<Item = &'a Path>) -> String {
    let names: Vec<String> = paths
        .map(|p| {
            p.file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
        })
        .collect();
    match names.as_slice() {
        [one] => one.clone(),
        _ => format!("{} files", names.len()),
    }
}

/// Reads one motion file, adding its bytes to `counter` (after `before` bytes of others).
fn read_counting(r: &Request, before: usize, counter: &AtomicUsize) -> Result<Motion, Failure> {
    let options = crate::formats::ReadOptions {
        bvh_units: r.units,
        csv_columns: r.columns.clone(),
        ..crate::formats::ReadOptions::default()
    };
    let mut tell = |read: u64| counter.store(before + read as usize, Ordering::Relaxed);
    match read_file_counting(&r.path, &options, &mut tell) {
        Ok((_, motion)) => Ok(motion),
        Err(e) => Err(failure(&r.path, r.columns.is_some(), e)),
    }
}

/// A CSV the documented reader refuses for its layout asks for a mapping; the rest is an error.
fn failure(path: &Path, mapped: bool, e: ReadError) -> Failure {
    let layout = matches!(
        &e,
        ReadError::Format {
            format: Format::Csv,
            error,
            ..
        } if matches!(
            error.kind,
            FormatErrorKind::Unexpected { .. } | FormatErrorKind::Missing { .. }
        )
    );
    if layout && !mapped {
        // The header is in the first bytes; a large file is not read again.
        let head = std::fs::File::open(path).and_then(|f| {
            use std::io::Read as _;
            let mut bytes = Vec::new();
            f.take(64 * 1024).read_to_end(&mut bytes).map(|_| bytes)
        });
        if let Ok(bytes) = head {
            let headers = header_columns(&bytes);
            if !headers.is_empty() {
                return Failure::NeedsMapping {
                    headers,
                    error: e.to_string(),
                };
            }
        }
    }
    Failure::Error(e.to_string())
}

fn read_project(path: &Path, counter: &AtomicUsize) -> Result<(Project, Vec<Motion>), String> {
    let project = Project::load(path).map_err(|e| e.to_string())?;
    let mut motions = Vec::with_capacity(project.prototypes.len());
    for (i, entry) in project.prototypes.iter().enumerate() {
        let file = project.resolve(i, path).unwrap_or_default();
        let motion = read_entry(entry, &file, 0, counter);
        motions.push(motion.map_err(|e| format!("{}: {e}", path.display()))?);
    }
    Ok((project, motions))
}

/// Reads a project entry's motion from `file` (a demo entry is generated).
fn read_entry(
    entry: &PrototypeEntry,
    file: &Path,
    before: usize,
    counter: &AtomicUsize,
) -> Result<Motion, String> {
    if entry.path.starts_with("demo:") {
        return crate::demo::prototype(&entry.path)
            .map(|b| b.motion)
            .map_err(|e| e.to_string());
    }
    let request = Request {
        path: file.to_path_buf(),
        units: entry.units,
        columns: entry.columns.clone(),
    };
    read_counting(&request, before, counter).map_err(|f| match f {
        Failure::Error(e) | Failure::NeedsMapping { error: e, .. } => e,
    })
}

impl HstmmApp {
    /// Opens files the way the dialog and drag-and-drop do, in the background: projects
    /// (`.json`) replace the session; motion files join it (the first replaces a demo).
    pub fn open_paths(&mut self, paths: &[PathBuf]) {
        let (projects, files): (Vec<&PathBuf>, Vec<&PathBuf>) = paths.iter().partition(|p| {
            p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        });
        for path in projects {
            self.loading.push(Loading::project(path.clone()));
        }
        if !files.is_empty() {
            let requests = files
                .into_iter()
                .map(|path| Request {
                    path: path.clone(),
                    units: self.bvh_units,
                    columns: None,
                })
                .collect();
            self.loading
                .push(Loading::motions(Purpose::Prototypes, requests));
        }
    }

    /// Reads `request` in the background for `purpose`.
    pub fn load(&mut self, purpose: Purpose, request: Request) {
        self.loading.push(Loading::motions(purpose, vec![request]));
    }

    /// The loads in progress (for the bar).
    pub fn loads(&self) -> &[Loading] {
        &self.loading
    }

    /// Applies finished loads; true while some are still running.
    pub(super) fn poll_loading(&mut self) -> bool {
        let mut i = 0;
        while i < self.loading.len() {
            match self.loading[i].job.poll() {
                None => i += 1,
                Some(loaded) => {
                    let load = self.loading.remove(i);
                    match loaded {
                        Some(loaded) => self.apply_loaded(load.job.key, loaded),
                        None => self
                            .diagnostics
                            .errors
                            .push(format!("{}: the reader stopped", load.label)),
                    }
                }
            }
        }
        !self.loading.is_empty()
    }

    /// Blocks until every load is done and applies them (tests, scripted runs).
    pub fn wait_for_loading(&mut self) {
        for load in std::mem::take(&mut self.loading) {
            let purpose = load.job.key.clone();
            match load.job.wait() {
                Some(loaded) => self.apply_loaded(purpose, loaded),
                None => self
                    .diagnostics
                    .errors
                    .push(format!("{}: the reader stopped", load.label)),
            }
        }
    }

    fn apply_loaded(&mut self, purpose: Purpose, loaded: Loaded) {
        match loaded {
            Loaded::Project { path, outcome } => match *outcome {
                Ok((project, motions)) => self.open_loaded_project(&path, project, motions),
                Err(e) => self.diagnostics.errors.push(e),
            },
            Loaded::Recovered { offer, motions } => self.apply_recovered(*offer, motions),
            Loaded::Motions(list) => {
                let mut motions = Vec::with_capacity(list.len());
                for (request, outcome) in list {
                    match outcome {
                        Ok(m) => motions.push((request, m)),
                        Err(Failure::Error(e)) => self.diagnostics.errors.push(e),
                        Err(Failure::NeedsMapping { headers, error }) => {
                            self.ask_for_mapping(purpose.clone(), request, headers, error)
                        }
                    }
                }
                match purpose {
                    Purpose::Prototypes => self.add_prototypes(motions),
                    Purpose::Replace(index) => {
                        if let Some((request, m)) = motions.into_iter().next() {
                            self.replace_prototype(index, request, m);
                        }
                    }
                    Purpose::Performance => {
                        if let Some((request, m)) = motions.into_iter().next() {
                            self.start_analysis(&request.path, m);
                        }
                    }
                    Purpose::Project | Purpose::Recovered => {}
                }
            }
        }
    }

    /// Motions join the session as one undoable edit. Over a demo or an empty session they
    /// start a new project (undo brings the demo back) with equal weights; otherwise each joins
    /// with the first prototype's cuts scaled to its length and weight 0.
    fn add_prototypes(&mut self, motions: Vec<(Request, Motion)>) {
        if motions.is_empty() {
            return;
        }
        let p = &self.editor.project;
        let fresh =
            p.prototypes.is_empty() || p.prototypes.iter().all(|e| e.path.starts_with("demo:"));
        let mut next = if fresh {
            Project::new(Vec::new(), Vec::new())
        } else {
            p.clone()
        };
        for (request, motion) in motions {
            let Some(entry) = self.entry_for(&next, &request, &motion) else {
                continue;
            };
            let add = Command::AddPrototype {
                entry: entry.clone(),
                equal_weights: fresh,
            };
            match applied(&next, add) {
                Ok(p) => {
                    self.motions
                        .insert(PrototypeKey::of(&entry), Arc::new(motion));
                    self.remember(&request.path);
                    next = p;
                }
                Err(e) => self
                    .diagnostics
                    .errors
                    .push(format!("{}: {e}", request.path.display())),
            }
        }
        if next != self.editor.project {
            if fresh {
                self.project_path = None;
            }
            self.edit(Command::ReplaceProject(Box::new(next)));
        }
    }

    /// The project entry of `motion` read by `request`: the first prototype's cuts scaled to its
    /// length, or one primitive for the first.
    fn entry_for(
        &mut self,
        p: &Project,
        request: &Request,
        motion: &Motion,
    ) -> Option<PrototypeEntry> {
        let frames = motion.frame_count();
        let cuts = match p.prototypes.first() {
            Some(first) => scaled_cuts(&first.cuts, first.frames, frames),
            None => (frames >= 2).then(|| vec![(0, frames - 1)]),
        };
        let Some(cuts) = cuts else {
            self.diagnostics.errors.push(format!(
                "{}: {frames} frames are too few for {} primitives",
                request.path.display(),
                p.primitive_names.len().max(1)
            ));
            return None;
        };
        Some(PrototypeEntry {
            path: request.path.to_string_lossy().into_owned(),
            cuts,
            frames,
            units: request.units,
            columns: request.columns.clone(),
        })
    }

    /// Prototype `index` read from another file (File > Replace prototype…), as one edit.
    fn replace_prototype(&mut self, index: usize, request: Request, motion: Motion) {
        let p = self.editor.project.clone();
        let Some(old) = p.prototypes.get(index) else {
            return;
        };
        let frames = motion.frame_count();
        let Some(cuts) = scaled_cuts(&old.cuts, old.frames, frames) else {
            self.diagnostics.errors.push(format!(
                "{}: {frames} frames are too few for {} primitives",
                request.path.display(),
                old.cuts.len()
            ));
            return;
        };
        let entry = PrototypeEntry {
            path: request.path.to_string_lossy().into_owned(),
            cuts,
            frames,
            units: request.units,
            columns: request.columns.clone(),
        };
        self.motions
            .insert(PrototypeKey::of(&entry), Arc::new(motion));
        self.remember(&request.path);
        self.edit(Command::ReplacePrototype { index, entry });
    }
}
