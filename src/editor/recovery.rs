//! Crash recovery: every editor session's unsaved work is autosaved into one recovery folder, one
//! file per session, whether or not the session has a project file. On the next start the
//! autosaves that hold work nobody saved are offered back: those of sessions that were never
//! saved, and those newer than their project. A clean save removes its session's autosave; only
//! the newest [`KEEP`] are kept; a file that cannot be read is reported, set aside and skipped.
//!
//! Prototypes are stored by absolute path (demo entries by name), so that an autosave means the
//! same files wherever the recovery folder is.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use super::command::{applied, Command};
use super::project::{InvalidProject, Project};

/// The autosave format's version; newer files are reported, not misread.
pub const RECOVERY_VERSION: u32 = 1;
/// Autosaves kept in the folder (the newest); older ones are removed when one is written.
pub const KEEP: usize = 5;
/// How often a session with unsaved changes is autosaved.
pub const AUTOSAVE_INTERVAL_S: f64 = 10.0;
/// Autosaves larger than this are not read (a project is a few kilobytes).
const MAX_AUTOSAVE_BYTES: u64 = 64 << 20;
const PREFIX: &str = "session-";
const EXTENSION: &str = "json";
/// What an unreadable autosave is renamed to, so that it is reported once and kept for a look.
const SET_ASIDE: &str = "unreadable";

/// One session's unsaved work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autosave {
    pub version: u32,
    /// The session it belongs to ([`new_session_id`]).
    pub session: String,
    /// When it was written (milliseconds since 1970, UTC).
    pub written_unix_ms: u64,
    /// The project file the session was saved to or opened from; `None`: never saved.
    pub project_path: Option<PathBuf>,
    /// Edits (undo steps, undos and redos) since the session's last save.
    pub edits: usize,
    /// The project, its prototypes' paths absolute.
    pub project: Project,
}

impl Autosave {
    /// The autosave of `project` (its paths made absolute) for `session`, written now.
    pub fn of(session: &str, project: &Project, project_path: Option<&Path>, edits: usize) -> Self {
        Self {
            version: RECOVERY_VERSION,
            session: session.to_string(),
            written_unix_ms: now_unix_ms(),
            project_path: project_path.map(absolute),
            edits,
            project: with_absolute_paths(project, project_path),
        }
    }

    /// The prototypes' file names (demo entries as `demo:NAME`), for the offer.
    pub fn prototype_names(&self) -> Vec<String> {
        self.project
            .prototypes
            .iter()
            .map(|e| {
                if e.path.starts_with("demo:") {
                    return e.path.clone();
                }
                Path::new(&e.path)
                    .file_name()
                    .map_or_else(|| e.path.clone(), |n| n.to_string_lossy().into_owned())
            })
            .collect()
    }

    /// One line on what it holds: when it was written, the project (or none) and the edits.
    pub fn summary(&self, now_unix_ms: u64) -> String {
        let project = match &self.project_path {
            Some(p) => format!(
                "changes to {}",
                p.file_name()
                    .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
            ),
            None => "a session never saved as a project".into(),
        };
        format!(
            "{project}, written {} ({}), {} edit{}",
            ago(now_unix_ms.saturating_sub(self.written_unix_ms)),
            utc_minute(self.written_unix_ms),
            self.edits,
            if self.edits == 1 { "" } else { "s" }
        )
    }
}

/// An autosave found in the folder, to offer back.
#[derive(Debug, Clone, PartialEq)]
pub struct Offer {
    pub file: PathBuf,
    pub autosave: Autosave,
}

/// Why an autosave could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecoveryError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a readable autosave (line {line}, column {column}: {message}); set aside as {}", path.display(), set_aside.display())]
    Unreadable {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
        set_aside: PathBuf,
    },
    #[error("{}: autosave version {version} is newer than this hstmm reads ({supported})", path.display())]
    TooNew {
        path: PathBuf,
        version: u32,
        supported: u32,
    },
    #[error("{}: {size_bytes} bytes is larger than an autosave can be", path.display())]
    TooLarge { path: PathBuf, size_bytes: u64 },
    #[error("{}: {reason}", path.display())]
    Invalid {
        path: PathBuf,
        reason: InvalidProject,
    },
    #[error("{}: {message}", path.display())]
    Serialize { path: PathBuf, message: String },
}

/// What a look into the folder found: the offers (newest first) and the files it skipped.
#[derive(Debug, Default)]
pub struct Scan {
    pub offers: Vec<Offer>,
    pub problems: Vec<RecoveryError>,
}

/// The recovery folder.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryDir {
    dir: PathBuf,
}

impl RecoveryDir {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of `session`'s autosave.
    pub fn file_of(&self, session: &str) -> PathBuf {
        let safe: String = session
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        self.dir.join(format!("{PREFIX}{safe}.{EXTENSION}"))
    }

    /// Writes `autosave` (temporary file + rename) and removes all but the newest [`KEEP`].
    pub fn write(&self, autosave: &Autosave) -> Result<PathBuf, RecoveryError> {
        let file = self.file_of(&autosave.session);
        let io = |source| RecoveryError::Io {
            path: file.clone(),
            source,
        };
        autosave
            .project
            .validate()
            .map_err(|reason| RecoveryError::Invalid {
                path: file.clone(),
                reason,
            })?;
        let text =
            serde_json::to_string_pretty(autosave).map_err(|e| RecoveryError::Serialize {
                path: file.clone(),
                message: e.to_string(),
            })?;
        std::fs::create_dir_all(&self.dir).map_err(io)?;
        crate::atomic_write::write_atomically(&file, text.as_bytes()).map_err(io)?;
        self.prune(KEEP);
        Ok(file)
    }

    /// Removes `session`'s autosave (after a clean save, or when it was restored or declined).
    pub fn remove(&self, session: &str) {
        let _ = std::fs::remove_file(self.file_of(session));
    }

    /// Removes an offer's file.
    pub fn discard(&self, offer: &Offer) {
        let _ = std::fs::remove_file(&offer.file);
    }

    /// The autosaves that hold unsaved work, newest first, except `own_session`'s: a session
    /// never saved, or one newer than its project. Autosaves older than their project are
    /// stale and removed; unreadable ones are reported and set aside.
    pub fn scan(&self, own_session: Option<&str>) -> Scan {
        let mut scan = Scan::default();
        let own = own_session.map(|s| self.file_of(s));
        for file in self.session_files() {
            if Some(&file) == own.as_ref() {
                continue;
            }
            match read(&file) {
                Ok(autosave) if is_running(&autosave.session) => {
                    // Another editor is running that session: its work is not lost.
                }
                Ok(autosave) => {
                    if is_stale(&autosave) {
                        let _ = std::fs::remove_file(&file);
                    } else {
                        scan.offers.push(Offer { file, autosave });
                    }
                }
                Err(e) => scan.problems.push(e),
            }
        }
        scan.offers
            .sort_by_key(|o| std::cmp::Reverse(o.autosave.written_unix_ms));
        scan
    }

    /// Keeps the newest `keep` autosaves (by the file's time) and removes the rest, with set-aside
    /// files beyond as many.
    pub fn prune(&self, keep: usize) {
        let by_age = |mut files: Vec<PathBuf>| {
            files.sort_by_key(|f| {
                std::cmp::Reverse(
                    std::fs::metadata(f)
                        .and_then(|m| m.modified())
                        .unwrap_or(UNIX_EPOCH),
                )
            });
            for f in files.into_iter().skip(keep) {
                let _ = std::fs::remove_file(f);
            }
        };
        by_age(self.session_files());
        by_age(self.files_with(SET_ASIDE));
    }

    fn session_files(&self) -> Vec<PathBuf> {
        self.files_with(EXTENSION)
    }

    fn files_with(&self, extension: &str) -> Vec<PathBuf> {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|e| e == extension)
                    && p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with(PREFIX))
            })
            .collect()
    }
}

/// Reads one autosave; one that cannot be parsed is renamed aside (reported once).
pub fn read(file: &Path) -> Result<Autosave, RecoveryError> {
    let io = |source| RecoveryError::Io {
        path: file.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(file).map_err(io)?.len();
    if size > MAX_AUTOSAVE_BYTES {
        return Err(RecoveryError::TooLarge {
            path: file.to_path_buf(),
            size_bytes: size,
        });
    }
    let bytes = std::fs::read(file).map_err(io)?;
    let set_aside = |line, column, message: String| {
        let aside = file.with_extension(SET_ASIDE);
        let _ = std::fs::rename(file, &aside);
        RecoveryError::Unreadable {
            path: file.to_path_buf(),
            line,
            column,
            message,
            set_aside: aside,
        }
    };
    let value: serde_json::Value = match serde_json::from_slice(&bytes) {
        Ok(v) => v,
        Err(e) => return Err(set_aside(e.line(), e.column(), e.to_string())),
    };
    let version = value.get("version").and_then(|v| v.as_u64()).unwrap_or(0);
    if version > u64::from(RECOVERY_VERSION) {
        return Err(RecoveryError::TooNew {
            path: file.to_path_buf(),
            version: u32::try_from(version).unwrap_or(u32::MAX),
            supported: RECOVERY_VERSION,
        });
    }
    let autosave: Autosave = match serde_json::from_value(value) {
        Ok(a) => a,
        Err(e) => return Err(set_aside(0, 0, e.to_string())),
    };
    autosave
        .project
        .validate()
        .map_err(|reason| RecoveryError::Invalid {
            path: file.to_path_buf(),
            reason,
        })?;
    Ok(autosave)
}

/// Whether `session` belongs to another process that is still running (Linux: its `/proc`
/// entry is there). Elsewhere nothing counts as running, and every autosave is offered.
fn is_running(session: &str) -> bool {
    let Some(pid) = session
        .rsplit('-')
        .next()
        .and_then(|p| p.parse::<u32>().ok())
    else {
        return false;
    };
    pid != std::process::id()
        && cfg!(target_os = "linux")
        && Path::new("/proc").join(pid.to_string()).is_dir()
}

/// Whether the autosave's project file was saved after it (the work is in the project).
fn is_stale(autosave: &Autosave) -> bool {
    let Some(path) = &autosave.project_path else {
        return false;
    };
    let saved_ms = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map(|d| d.as_millis() as u64);
    saved_ms.is_some_and(|saved| saved >= autosave.written_unix_ms)
}

/// `project` with every file prototype's path absolute: relative entries are relative to the
/// project's folder (`project_path`) or, never saved, to the working folder.
pub fn with_absolute_paths(project: &Project, project_path: Option<&Path>) -> Project {
    let mut out = project.clone();
    for (i, entry) in out.prototypes.iter_mut().enumerate() {
        if entry.path.starts_with("demo:") {
            continue;
        }
        let resolved = match project_path {
            Some(pp) => project
                .resolve(i, pp)
                .unwrap_or_else(|| entry.path.clone().into()),
            None => PathBuf::from(&entry.path),
        };
        entry.path = absolute(&resolved).to_string_lossy().into_owned();
    }
    out
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The file prototypes of `project` whose file is not there any more (index and path).
pub fn missing_files(project: &Project) -> Vec<(usize, PathBuf)> {
    project
        .prototypes
        .iter()
        .enumerate()
        .filter(|(_, e)| !e.path.starts_with("demo:"))
        .map(|(i, e)| (i, PathBuf::from(&e.path)))
        .filter(|(_, p)| !p.is_file())
        .collect()
}

/// `project` without the prototypes `gone` (each primitive's weights keep their sum over the
/// rest, as removing one in the editor does); `None` when none would remain.
pub fn without_prototypes(project: &Project, gone: &[usize]) -> Option<Project> {
    let mut gone: Vec<usize> = gone.to_vec();
    gone.sort_unstable();
    gone.dedup();
    if gone.len() >= project.prototypes.len() {
        return None;
    }
    let mut out = project.clone();
    for &index in gone.iter().rev() {
        out = applied(&out, Command::RemovePrototype { index }).ok()?;
    }
    Some(out)
}

/// A session id unique on this machine: the start time and the process.
pub fn new_session_id() -> String {
    format!("{:x}-{}", now_unix_ms(), std::process::id())
}

pub fn now_unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

fn ago(ms: u64) -> String {
    let s = ms / 1000;
    match s {
        0..=59 => format!("{s} s ago"),
        60..=3599 => format!("{} min ago", s / 60),
        3600..=86_399 => format!("{} h ago", s / 3600),
        _ => format!("{} days ago", s / 86_400),
    }
}

/// `2026-12-23 18:40 UTC` (the civil date of the days since 1970, proleptic Gregorian).
fn utc_minute(unix_ms: u64) -> String {
    let secs = unix_ms / 1000;
    let days = (secs / 86_400) as i64;
    let (hour, minute) = ((secs % 86_400) / 3600, (secs % 3600) / 60);
    // Howard Hinnant's days-to-civil.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {hour:02}:{minute:02} UTC")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::project::PrototypeEntry;

    fn project(dir: &Path) -> Project {
        let file = dir.join("a.trc");
        std::fs::write(&file, "x").unwrap();
        let entries = vec![
            PrototypeEntry {
                path: file.to_string_lossy().into_owned(),
                cuts: vec![(0, 10)],
                frames: 40,
                units: None,
                columns: None,
            },
            PrototypeEntry {
                path: "demo:walk_sad".into(),
                cuts: vec![(0, 12)],
                frames: 0,
                units: None,
                columns: None,
            },
        ];
        Project::new(entries, vec!["walk".into()])
    }

    #[test]
    fn a_written_autosave_is_offered_back_whole() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryDir::new(dir.path().join("recovery"));
        let mut p = project(dir.path());
        p.weights[0] = vec![0.25, 0.75];
        let a = Autosave::of("s1", &p, None, 3);
        store.write(&a).unwrap();
        let scan = store.scan(None);
        assert!(scan.problems.is_empty());
        assert_eq!(scan.offers.len(), 1);
        assert_eq!(scan.offers[0].autosave, a);
        assert_eq!(scan.offers[0].autosave.project, p);
        // The session's own autosave is not offered to itself.
        assert!(store.scan(Some("s1")).offers.is_empty());
        store.remove("s1");
        assert!(store.scan(None).offers.is_empty());
    }

    #[test]
    fn an_autosave_older_than_its_project_is_stale_and_removed() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryDir::new(dir.path());
        let path = dir.path().join("p.json");
        let p = project(dir.path());
        let mut a = Autosave::of("s1", &p, Some(&path), 1);
        a.written_unix_ms -= 60_000;
        p.save(&path).unwrap();
        store.write(&a).unwrap();
        assert!(store.scan(None).offers.is_empty());
        assert!(!store.file_of("s1").exists());
        // Newer than its project: offered.
        let a = Autosave::of("s2", &p, Some(&path), 1);
        std::thread::sleep(std::time::Duration::from_millis(5));
        store.write(&a).unwrap();
        let offers = store.scan(None).offers;
        assert_eq!(offers.len(), 1);
        assert!(offers[0].autosave.summary(now_unix_ms()).contains("p.json"));
    }

    #[test]
    fn garbage_and_truncated_autosaves_are_reported_once_and_skipped() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryDir::new(dir.path());
        let p = project(dir.path());
        store.write(&Autosave::of("good", &p, None, 2)).unwrap();
        let text = std::fs::read_to_string(store.file_of("good")).unwrap();
        std::fs::write(store.file_of("cut"), &text[..text.len() / 2]).unwrap();
        std::fs::write(store.file_of("junk"), [0xff, 0x00, 0x13, 0x37]).unwrap();
        std::fs::write(store.file_of("shape"), "{\"version\": 1, \"session\": 5}").unwrap();
        let scan = store.scan(None);
        assert_eq!(scan.offers.len(), 1, "{:?}", scan.problems);
        assert_eq!(scan.problems.len(), 3);
        for e in &scan.problems {
            let text = e.to_string();
            assert!(
                text.contains("session-") && text.contains("set aside"),
                "{text}"
            );
        }
        let again = store.scan(None);
        assert!(again.problems.is_empty() && again.offers.len() == 1);
        std::fs::write(store.file_of("new"), "{\"version\": 99}").unwrap();
        assert!(matches!(
            store.scan(None).problems.as_slice(),
            [RecoveryError::TooNew { version: 99, .. }]
        ));
    }

    /// Another editor still running its session: not offered (its work is not lost), and
    /// offered once that process has ended.
    #[test]
    #[cfg(target_os = "linux")]
    fn a_session_still_running_elsewhere_is_not_offered() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryDir::new(dir.path());
        let p = project(dir.path());
        let mut other = std::process::Command::new("sleep")
            .arg("30")
            .spawn()
            .unwrap();
        let session = format!("1a2b-{}", other.id());
        store.write(&Autosave::of(&session, &p, None, 1)).unwrap();
        assert!(store.scan(None).offers.is_empty());
        other.kill().unwrap();
        other.wait().unwrap();
        assert_eq!(store.scan(None).offers.len(), 1);
    }

    #[test]
    fn only_the_newest_autosaves_are_kept() {
        let dir = tempfile::tempdir().unwrap();
        let store = RecoveryDir::new(dir.path());
        let p = project(dir.path());
        for i in 0..8 {
            store
                .write(&Autosave::of(&format!("s{i}"), &p, None, i))
                .unwrap();
            std::thread::sleep(std::time::Duration::from_millis(15));
        }
        let offers = store.scan(None).offers;
        let sessions: Vec<&str> = offers.iter().map(|o| o.autosave.session.as_str()).collect();
        assert_eq!(sessions, ["s7", "s6", "s5", "s4", "s3"]);
    }

    #[test]
    fn vanished_files_are_dropped_and_the_rest_kept() {
        let dir = tempfile::tempdir().unwrap();
        let p = project(dir.path());
        assert!(missing_files(&p).is_empty());
        std::fs::remove_file(dir.path().join("a.trc")).unwrap();
        let missing = missing_files(&p);
        assert_eq!(missing.len(), 1);
        assert_eq!(missing[0].0, 0);
        let rest = without_prototypes(&p, &[0]).unwrap();
        assert_eq!(rest.prototypes.len(), 1);
        assert_eq!(rest.prototypes[0].path, "demo:walk_sad");
        assert_eq!(rest.weights, vec![vec![1.0]]);
        assert!(without_prototypes(&p, &[0, 1]).is_none());
    }

    #[test]
    fn relative_paths_become_absolute() {
        let dir = tempfile::tempdir().unwrap();
        let mut p = project(dir.path());
        p.prototypes[0].path = "a.trc".into();
        let path = dir.path().join("p.json");
        let abs = with_absolute_paths(&p, Some(&path));
        assert_eq!(Path::new(&abs.prototypes[0].path), dir.path().join("a.trc"));
        assert_eq!(abs.prototypes[1].path, "demo:walk_sad");
        let cwd = with_absolute_paths(&p, None);
        assert!(Path::new(&cwd.prototypes[0].path).is_absolute());
    }

    #[test]
    fn times_read_as_dates() {
        assert_eq!(utc_minute(0), "1970-01-01 00:00 UTC");
        // 2026-12-23 18:40:00 UTC.
        assert_eq!(utc_minute(1_798_051_200_000), "2026-12-23 18:40 UTC");
        assert_eq!(utc_minute(951_782_400_000), "2000-02-29 00:00 UTC");
        assert_eq!(ago(125_000), "2 min ago");
    }
}
