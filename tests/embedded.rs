//! The commands run in-process (`cli::embedded`, what the Python package calls): motions from
//! memory, lines and results captured, the same numbers as the `hstmm` binary.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::OsString;

use hstmm::cli::embedded;
use hstmm::demo::walking::{walking_sequence, HAPPY, SAD};

fn args(words: &[&str]) -> Vec<OsString> {
    words.iter().map(OsString::from).collect()
}

#[test]
fn a_morph_of_motions_in_memory_equals_the_binarys_of_the_same_files() {
    let sad = walking_sequence(SAD).unwrap().motion;
    let happy = walking_sequence(HAPPY).unwrap().motion;
    let dir = tempfile::tempdir().unwrap();
    let (sad_path, happy_path) = (dir.path().join("sad.csv"), dir.path().join("happy.csv"));
    hstmm::formats::write_file(&sad, &sad_path).unwrap();
    hstmm::formats::write_file(&happy, &happy_path).unwrap();
    let cli_out = dir.path().join("cli.csv");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .arg("morph")
        .args([&sad_path, &happy_path])
        .args(["--weights", "0.3,0.7", "--json", "--out"])
        .arg(&cli_out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let cli_summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let (_, from_cli) = hstmm::read_file(&cli_out).unwrap();

    // The CSV files the binary read hold every digit, so memory and files are the same input.
    let inputs = vec![
        hstmm::read_file(&sad_path).unwrap().1,
        hstmm::read_file(&happy_path).unwrap().1,
    ];
    let words = ["morph", "memory:0", "memory:1", "--weights", "0.3,0.7"];
    let outcome = embedded::run(
        args(&[&words[..], &["--out", "memory:result", "--json"]].concat()),
        inputs,
    )
    .unwrap();
    assert_eq!(outcome.lines.len(), 1);
    let summary: serde_json::Value = serde_json::from_str(&outcome.lines[0]).unwrap();
    assert_eq!(summary["format"], serde_json::Value::Null);
    assert_eq!(cli_summary["format"], "csv");
    for key in [
        "frames",
        "boundaries",
        "quality",
        "cycles",
        "effective_lambda",
    ] {
        assert_eq!(summary[key], cli_summary[key], "{key}");
    }
    let (name, result) = &outcome.results[0];
    assert_eq!(name, "memory:result");
    assert_eq!(result.frame_count(), from_cli.frame_count());
    let worst = result
        .positions_m()
        .iter()
        .zip(from_cli.positions_m())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst} m");
    // Nothing was written for the in-memory result.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn in_process_errors_are_the_commands_and_end_the_capture() {
    let m = walking_sequence(SAD).unwrap().motion;
    let e = embedded::run(args(&["info", "memory:3", "--json"]), vec![m.clone()]).unwrap_err();
    assert!(
        e.to_string()
            .contains("memory:3: no such motion in memory (1 given)"),
        "{e}"
    );
    let e = embedded::run(args(&["morf", "memory:0"]), vec![m.clone()]).unwrap_err();
    assert!(e.to_string().contains("unrecognized subcommand"), "{e}");
    let e = embedded::run(
        args(&[
            "morph",
            "memory:0",
            "memory:0",
            "--weights",
            "1,-1",
            "--out",
            "memory:r",
        ]),
        vec![m.clone()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("sum to 0"), "{e}");
    assert_eq!(e.exit_code(), 2);
    // After an error the next command runs with its own capture.
    let ok = embedded::run(args(&["info", "memory:0", "--json"]), vec![m]).unwrap();
    let info: serde_json::Value = serde_json::from_str(&ok.lines[0]).unwrap();
    assert_eq!(info["frames"], 1561);
    assert!(ok.results.is_empty() && ok.notes.is_empty());
}
