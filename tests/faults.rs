//! Fault injection for everything that writes what the user made:
//!
//! - a project save killed with SIGKILL at 200 random points leaves the old or the new project,
//!   never a file that does not parse;
//! - a full disk and a read-only folder (a small tmpfs in a private mount namespace,
//!   `unshare -rm`) make the project save, the autosave and `morph --out` fail with an error
//!   that names the file and the cause, and leave the old files as they were.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

use hstmm::editor::project::{Project, ProjectError, PrototypeEntry};

const SAVER: &str = "child_saves_a_large_project_over_and_over";
const BROKEN: &str = "child_writes_into_a_broken_folder";
const KILLS: usize = 200;

/// A project of a few megabytes (many prototypes and primitives), so that a save takes long
/// enough to be killed in the middle of its writing.
fn large_project() -> Project {
    project_of(150, 120)
}

fn project_of(prototypes: usize, primitives: usize) -> Project {
    let cuts: Vec<(usize, usize)> = (0..primitives).map(|i| (i * 10, i * 10 + 9)).collect();
    let entries = (0..prototypes)
        .map(|p| PrototypeEntry {
            path: format!("/recordings/session_{p:03}/take_with_a_long_name_{p}.bvh"),
            cuts: cuts.clone(),
            frames: primitives * 10,
            units: None,
            columns: None,
        })
        .collect();
    let names = (0..primitives).map(|i| format!("primitive {i}")).collect();
    Project::new(entries, names)
}

fn with_mark(mut p: Project, mark: u64) -> Project {
    p.lambda = mark as f64;
    p
}

#[test]
#[ignore = "run as a child process by a_save_killed_at_random_points_leaves_the_old_or_the_new_project"]
fn child_saves_a_large_project_over_and_over() {
    let file = PathBuf::from(std::env::var_os("HSTMM_TEST_FILE").unwrap());
    let from: u64 = std::env::var("HSTMM_TEST_FROM").unwrap().parse().unwrap();
    let base = large_project();
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready").unwrap();
    out.flush().unwrap();
    for mark in from + 1.. {
        with_mark(base.clone(), mark).save(&file).unwrap();
        writeln!(out, "saved {mark}").unwrap();
        out.flush().unwrap();
    }
}

/// Temporary files a killed save left beside `file`.
fn leftovers(file: &Path) -> Vec<PathBuf> {
    let name = file.file_name().unwrap().to_string_lossy().into_owned();
    std::fs::read_dir(file.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&format!(".{name}.tmp-"))
        })
        .collect()
}

#[test]
fn a_save_killed_at_random_points_leaves_the_old_or_the_new_project() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("project.json");
    let base = large_project();
    let started = Instant::now();
    with_mark(base.clone(), 0).save(&file).unwrap();
    let save = started.elapsed();
    let size = std::fs::metadata(&file).unwrap().len();
    // Kills fall uniformly over about three saves after the child is ready (a fixed LCG: the
    // same points every run, spread over every phase of a save).
    let window_us = (3 * save.as_micros()).max(1000) as u64;
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let (mut on_disk, mut mid_write, mut advanced) = (0u64, 0usize, 0usize);
    for kill in 0..KILLS {
        let mut child = Process::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                SAVER,
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("HSTMM_TEST_FILE", &file)
            .env("HSTMM_TEST_FROM", on_disk.to_string())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        let stdout = child.stdout.take().unwrap();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        // Wait for the child to be up, then kill it a random while later.
        while !rx
            .recv_timeout(Duration::from_secs(60))
            .unwrap()
            .contains("ready")
        {}
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        std::thread::sleep(Duration::from_micros((seed >> 33) % window_us));
        child.kill().unwrap();
        child.wait().unwrap();
        reader.join().unwrap();
        let last_saved = rx
            .try_iter()
            .filter_map(|l| l.strip_prefix("saved ").and_then(|n| n.parse::<u64>().ok()))
            .last()
            .unwrap_or(on_disk);
        let left = leftovers(&file);
        if !left.is_empty() {
            mid_write += 1;
        }
        let back = Project::load(&file)
            .unwrap_or_else(|e| panic!("kill {kill}: the project left on disk does not load: {e}"));
        let mark = back.lambda as u64;
        assert!(
            mark == last_saved || mark == last_saved + 1,
            "kill {kill}: the file holds save {mark}; the last finished was {last_saved}"
        );
        assert_eq!(back, with_mark(base.clone(), mark), "kill {kill}");
        if mark != on_disk {
            advanced += 1;
        }
        on_disk = mark;
        for f in left {
            std::fs::remove_file(f).unwrap();
        }
    }
    eprintln!(
        "{KILLS} kills of a {:.1} MB save ({:.0} ms each here): {mid_write} in the middle of \
         writing, {advanced} after at least one save finished",
        size as f64 / 1e6,
        save.as_secs_f64() * 1e3
    );
    // The kills must have hit saves in progress, or the test tested nothing.
    assert!(mid_write >= KILLS / 10, "only {mid_write} kills mid-write");
    assert!(advanced >= KILLS / 10, "only {advanced} kills after a save");
}

/// The fault a broken folder gives, as the OS words it.
fn fault_text(kind: &str) -> &'static str {
    match kind {
        "full" => "No space left on device",
        _ => "Read-only file system",
    }
}

/// Run inside a private mount namespace by the test below, with `HSTMM_TEST_DIR` a full or a
/// read-only tmpfs that holds the old files.
#[test]
#[ignore = "run in a mount namespace by a_full_disk_or_a_read_only_folder_keeps_the_old_files"]
fn child_writes_into_a_broken_folder() {
    let dir = PathBuf::from(std::env::var_os("HSTMM_TEST_DIR").unwrap());
    let kind = std::env::var("HSTMM_TEST_KIND").unwrap();
    let inputs = PathBuf::from(std::env::var_os("HSTMM_TEST_INPUTS").unwrap());
    let fault = fault_text(&kind);
    let project_file = dir.join("project.json");
    let old_project = std::fs::read(&project_file).unwrap();
    let old_result = std::fs::read(dir.join("out.trc")).unwrap();
    let intact = |what: &str| {
        assert_eq!(
            std::fs::read(&project_file).unwrap(),
            old_project,
            "{kind}: {what} changed the old project"
        );
        assert!(
            leftovers(&project_file).is_empty(),
            "{kind}: {what} left a temporary"
        );
    };

    // The project save.
    let err = large_project().save(&project_file).unwrap_err();
    assert!(matches!(err, ProjectError::Io { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("project.json") && text.contains(fault),
        "{kind}: {text}"
    );
    intact("Project::save");

    // The autosave.
    let store = hstmm::editor::recovery::RecoveryDir::new(dir.join("recovery"));
    let autosave = hstmm::editor::recovery::Autosave::of("s", &large_project(), None, 1);
    let text = store.write(&autosave).unwrap_err().to_string();
    assert!(text.contains(fault), "{kind}: {text}");

    // The editor: both say so in the window, and the old project stays.
    #[cfg(feature = "gui")]
    {
        use hstmm::app::{HstmmApp, UiState};
        use hstmm::editor::command::Command;
        let mut app = HstmmApp::headless(UiState::default());
        app.recovery.dir = Some(store.clone());
        app.edit(Command::SetLambda(2.0));
        assert!(!app.autosave_now());
        assert!(
            !app.autosave_now(),
            "a second failure is not reported again"
        );
        app.save_project(&project_file);
        let errors = &app.diagnostics.errors;
        assert_eq!(errors.len(), 2, "{kind}: {errors:?}");
        assert!(errors[0].contains("autosave failed") && errors[0].contains(fault));
        assert!(errors[1].contains("project.json") && errors[1].contains(fault));
        assert!(
            app.editor.dirty,
            "{kind}: a failed save leaves the changes unsaved"
        );
        intact("the editor's save");
    }

    // `morph --out`.
    let out = dir.join("out.trc");
    let run = Process::new(env!("CARGO_BIN_EXE_hstmm"))
        .arg("morph")
        .arg(inputs.join("walk_sad.trc"))
        .arg(inputs.join("walk_happy.trc"))
        .args(["--weights", "0.5,0.5", "--cycles", "off", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{kind}: {stderr}");
    assert!(
        stderr.contains("out.trc") && stderr.contains(fault),
        "{kind}: {stderr}"
    );
    assert_eq!(
        std::fs::read(&out).unwrap(),
        old_result,
        "{kind}: morph --out"
    );
    println!("FAULTS HANDLED {kind}");
}

#[test]
fn a_full_disk_or_a_read_only_folder_keeps_the_old_files() {
    let probe = Process::new("unshare")
        .args(["-rm", "true"])
        .output()
        .map(|o| o.status.success());
    if probe.as_ref().map_or(true, |ok| !ok) {
        let why = format!("`unshare -rm` is not available here ({probe:?})");
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{why}: the fault tests need a private mount namespace"
        );
        common::note_skipped(
            "a_full_disk_or_a_read_only_folder_keeps_the_old_files",
            &why,
        );
        return;
    }
    let root = tempfile::tempdir().unwrap();
    let inputs = root.path().join("inputs");
    std::fs::create_dir_all(&inputs).unwrap();
    for b in hstmm::demo::Demo::Walking.prototypes().unwrap() {
        let path = inputs.join(format!("{}.trc", b.motion.name));
        hstmm::formats::write_file(&b.motion, &path).unwrap();
    }
    let old_project = root.path().join("old.json");
    project_of(2, 3).save(&old_project).unwrap();
    let old_result = root.path().join("old.trc");
    std::fs::write(&old_result, "an earlier result\n").unwrap();
    let mount = root.path().join("mnt");
    std::fs::create_dir_all(&mount).unwrap();
    for kind in ["full", "readonly"] {
        // Mount a small tmpfs, put the old files in, then fill it or make it read-only.
        let break_it = match kind {
            "full" => format!(
                "dd if=/dev/zero of={}/filler bs=4k 2>/dev/null || true",
                mount.display()
            ),
            _ => format!("mount -o remount,ro {}", mount.display()),
        };
        let script = format!(
            "set -e; mount -t tmpfs -o size=512k tmpfs {m}; cp {p} {m}/project.json; \
             cp {r} {m}/out.trc; {break_it}; exec \"$0\" --exact {BROKEN} --ignored --nocapture",
            m = mount.display(),
            p = old_project.display(),
            r = old_result.display(),
        );
        let run = Process::new("unshare")
            .args(["-rm", "sh", "-c", &script])
            .arg(std::env::current_exe().unwrap())
            .env("HSTMM_TEST_DIR", &mount)
            .env("HSTMM_TEST_KIND", kind)
            .env("HSTMM_TEST_INPUTS", &inputs)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success() && stdout.contains(&format!("FAULTS HANDLED {kind}")),
            "{kind}:\n{stdout}\n{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
}
