//! Crash recovery, end to end: an editor process killed with SIGKILL in the middle of a session
//! that was never saved comes back whole in the next one, offered in a dialog before anything
//! else; files that have gone are named and the rest restored; a project's newer unsaved
//! changes are offered when it is opened; a broken autosave is reported and skipped.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};

use common::gui::harness;
use egui_kittest::kittest::Queryable;
use hstmm::app::closing::Closing;
use hstmm::app::{HstmmApp, UiState};
use hstmm::editor::command::Command;
use hstmm::editor::project::Project;
use hstmm::editor::recovery::{with_absolute_paths, RecoveryDir};

const CHILD: &str = "child_edits_a_session_and_waits_to_be_killed";

/// Writes the walking demo's prototypes as TRC files (the project's own generator).
fn write_walks(dir: &Path) -> Vec<PathBuf> {
    hstmm::app::Demo::Walking
        .prototypes()
        .unwrap()
        .iter()
        .map(|b| {
            let path = dir.join(format!("{}.trc", b.motion.name));
            hstmm::formats::write_file(&b.motion, &path).unwrap();
            path
        })
        .collect()
}

/// The edits of the killed session: weights of two primitives, a boundary, λ, the order.
fn edit(app: &mut HstmmApp) {
    let edits = [
        Command::SetWeight {
            primitive: Some(0),
            prototype: 1,
            value: 0.7,
            convex: true,
        },
        Command::SetWeight {
            primitive: None,
            prototype: 2,
            value: 0.2,
            convex: true,
        },
        Command::SetLambda(3.0),
    ];
    let before = app.editor.edits;
    for c in edits {
        app.edit(c);
    }
    assert!(app.editor.dirty && app.editor.edits == before + 3);
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
}

/// Run as a child process by the test below: opens the files, edits, autosaves and waits.
#[test]
#[ignore = "run as a child process by a_never_saved_session_killed_with_sigkill_comes_back_whole"]
fn child_edits_a_session_and_waits_to_be_killed() {
    let recovery = PathBuf::from(std::env::var_os("HSTMM_TEST_RECOVERY").unwrap());
    let files: Vec<PathBuf> = std::env::var("HSTMM_TEST_FILES")
        .unwrap()
        .split('\n')
        .map(PathBuf::from)
        .collect();
    let mut app = HstmmApp::headless(UiState::default());
    app.use_recovery_dir(RecoveryDir::new(&recovery));
    app.open_paths(&files);
    app.wait_for_background();
    edit(&mut app);
    assert!(app.autosave_now());
    let edited = with_absolute_paths(&app.editor.project, None);
    println!(
        "EDITED {} {}",
        app.editor.edits,
        serde_json::to_string(&edited).unwrap()
    );
    loop {
        std::thread::sleep(std::time::Duration::from_secs(1));
    }
}

#[test]
fn a_never_saved_session_killed_with_sigkill_comes_back_whole() {
    let dir = tempfile::tempdir().unwrap();
    let recovery = dir.path().join("recovery");
    let files = write_walks(dir.path());
    let list: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    let mut child = Process::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            CHILD,
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("HSTMM_TEST_RECOVERY", &recovery)
        .env("HSTMM_TEST_FILES", list.join("\n"))
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut edited: Option<(usize, Project)> = None;
    for line in BufReader::new(child.stdout.take().unwrap()).lines() {
        let line = line.unwrap();
        // libtest prints the test's name before it, on the same line.
        if let Some((edits, json)) = line
            .find("EDITED ")
            .and_then(|at| line[at + "EDITED ".len()..].split_once(' '))
        {
            edited = Some((edits.parse().unwrap(), serde_json::from_str(json).unwrap()));
            break;
        }
    }
    // SIGKILL: nothing of the child's own shutdown runs.
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the child was killed: {status:?}");
    let (edits, edited) = edited.expect("the child reports its edited project before it waits");

    let mut h = harness();
    h.state_mut().use_recovery_dir(RecoveryDir::new(&recovery));
    h.run();
    assert!(h.state().recovery.dialog_open);
    assert!(
        h.query_by_label("Unsaved work from an earlier session")
            .is_some(),
        "the offer is drawn on the first frame"
    );
    let summary = h.state().recovery.offers[0].autosave.summary(0);
    assert!(
        summary.contains("never saved") && summary.contains(&format!("{edits} edits")),
        "{summary}"
    );
    h.get_by_label("Restore").click();
    h.run();
    h.state_mut().wait_for_background();
    h.run();
    let app = h.state();
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    let mut restored = app.editor.project.clone();
    // The camera is the restored one (the autosave keeps it); everything else is compared.
    restored.view = edited.view.clone();
    assert_eq!(restored, edited);
    assert_eq!(app.session.figures.len(), 3);
    assert!(app.session.morph.result.is_some());
    assert!(!app.recovery.dialog_open && app.recovery.offers.is_empty());
    assert!(app.editor.dirty, "restored work is still unsaved");
    // The restored work is this session's autosave now; the killed one's is gone.
    let left: Vec<_> = std::fs::read_dir(&recovery).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(RecoveryDir::new(&recovery)
        .scan(Some(&app.recovery.session))
        .offers
        .is_empty());
    // Restoring is one edit: undo brings the demo back.
    h.state_mut().undo_redo(true);
    h.run();
    assert!(h.state().editor.project.prototypes[0]
        .path
        .starts_with("demo:"));
}

#[test]
fn files_that_have_gone_are_named_and_the_rest_restored() {
    let dir = tempfile::tempdir().unwrap();
    let recovery = dir.path().join("recovery");
    let files = write_walks(dir.path());
    let mut app = HstmmApp::headless(UiState::default());
    app.use_recovery_dir(RecoveryDir::new(&recovery));
    app.open_paths(&files);
    app.wait_for_background();
    edit(&mut app);
    assert!(app.autosave_now());
    std::fs::remove_file(&files[1]).unwrap();

    let mut again = HstmmApp::headless(UiState::default());
    again.use_recovery_dir(RecoveryDir::new(&recovery));
    assert_eq!(again.recovery.offers.len(), 1);
    again.restore_offer(0);
    again.wait_for_background();
    let errors = &again.diagnostics.errors;
    assert_eq!(errors.len(), 1, "{errors:?}");
    let name = files[1].file_name().unwrap().to_string_lossy();
    assert!(errors[0].contains(&*name), "{errors:?}");
    let p = &again.editor.project;
    assert_eq!(p.prototypes.len(), 2);
    assert!(p.prototypes.iter().all(|e| !e.path.contains(&*name)));
    for row in &p.weights {
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{row:?}");
    }
    assert_eq!(again.session.figures.len(), 2);
    // Every file gone: nothing restored, and the autosave is kept for when they are back.
    for f in &files {
        let _ = std::fs::remove_file(f);
    }
    let mut third = HstmmApp::headless(UiState::default());
    third.use_recovery_dir(RecoveryDir::new(&recovery));
    let offers = third.recovery.offers.len();
    assert!(offers >= 1);
    third.restore_offer(0);
    third.wait_for_background();
    assert!(third.editor.project.prototypes[0].path.starts_with("demo:"));
    assert!(third
        .diagnostics
        .errors
        .iter()
        .any(|e| e.contains("nothing restored")));
    assert_eq!(third.recovery.offers.len(), offers);
}

#[test]
fn a_projects_newer_unsaved_changes_are_offered_when_it_opens() {
    let dir = tempfile::tempdir().unwrap();
    let recovery = dir.path().join("recovery");
    let path = dir.path().join("walks.json");
    let mut app = HstmmApp::headless(UiState::default());
    app.use_recovery_dir(RecoveryDir::new(&recovery));
    app.save_project(&path);
    assert!(
        app.diagnostics.errors.is_empty(),
        "{:?}",
        app.diagnostics.errors
    );
    edit(&mut app);
    assert!(app.autosave_now());
    let edited = app.editor.project.clone();
    // A clean save removes the autosave; this one was killed before it saved.
    drop(app);

    let mut again = HstmmApp::headless(UiState::default());
    again.recovery.dir = Some(RecoveryDir::new(&recovery));
    again.open_project(&path);
    again.wait_for_background();
    assert!(again.recovery.dialog_open);
    let summary = again.recovery.offers[0].autosave.summary(0);
    assert!(summary.contains("walks.json"), "{summary}");
    assert_ne!(again.editor.project.weights, edited.weights);
    again.restore_offer(0);
    again.wait_for_background();
    assert_eq!(again.editor.project.weights, edited.weights);
    assert_eq!(again.project_path.as_deref(), Some(path.as_path()));
    // Saved now: the autosave goes, and nothing is offered next time.
    again.save_project(&path);
    let next = RecoveryDir::new(&recovery).scan(None);
    assert!(next.offers.is_empty(), "{:?}", next.offers);
}

#[test]
fn a_broken_autosave_is_reported_and_start_up_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let store = RecoveryDir::new(dir.path());
    std::fs::write(
        store.file_of("cut"),
        "{\"version\": 1, \"session\": \"cut\", \"proj",
    )
    .unwrap();
    std::fs::write(store.file_of("junk"), [0u8, 159, 146, 150]).unwrap();
    let mut h = harness();
    h.state_mut().use_recovery_dir(store.clone());
    h.run();
    let app = h.state();
    assert!(!app.recovery.dialog_open);
    assert_eq!(
        app.diagnostics.errors.len(),
        2,
        "{:?}",
        app.diagnostics.errors
    );
    assert!(app
        .diagnostics
        .errors
        .iter()
        .all(|e| e.contains("set aside")));
    assert!(
        app.session.morph.result.is_some(),
        "the demo is up as usual"
    );
}

#[test]
fn closing_with_unsaved_changes_asks_and_only_a_choice_discards_them() {
    let dir = tempfile::tempdir().unwrap();
    let store = RecoveryDir::new(dir.path());
    let mut h = harness();
    h.state_mut().use_recovery_dir(store.clone());
    edit(h.state_mut());
    assert!(h.state_mut().autosave_now());
    let own = store.file_of(&h.state().recovery.session);
    // A close with unsaved changes waits for an answer.
    assert!(!h.state_mut().close_requested());
    h.run();
    assert!(h.query_by_label("Save changes before closing?").is_some());
    h.get_by_label("Cancel").click();
    h.run();
    assert_eq!(h.state().closing, Closing::Open);
    // The system closing the window without an answer: the work is kept for the next start.
    h.state_mut().exit_cleanly();
    assert!(own.exists());
    assert!(!h.state_mut().close_requested());
    h.run();
    h.get_by_label("Close without saving").click();
    h.run();
    assert_eq!(h.state().closing, Closing::Discarding);
    assert!(h.state_mut().close_requested(), "the choice was made");
    h.state_mut().exit_cleanly();
    assert!(!own.exists(), "closing without saving removes the autosave");
}

#[test]
fn a_clean_save_or_a_clean_exit_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let store = RecoveryDir::new(dir.path());
    let mut app = HstmmApp::headless(UiState::default());
    app.use_recovery_dir(store.clone());
    edit(&mut app);
    assert!(app.autosave_now());
    let own = store.file_of(&app.recovery.session);
    assert!(own.exists());
    app.save_project(&dir.path().join("p.json"));
    assert!(!own.exists(), "a clean save removes the autosave");
    assert!(app.close_requested(), "nothing unsaved: no question");
    assert!(app.autosave_now());
    app.editor.mark_saved();
    app.exit_cleanly();
    assert!(
        !own.exists(),
        "a clean exit with nothing unsaved removes it"
    );
    assert!(store.scan(None).offers.is_empty());
}
