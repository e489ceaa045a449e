//! Alignment only for bodies that travel (`align::decide`): generated arm movements (a
//! fingertip and an elbow, no body) are morphed where they were recorded by default, exactly as
//! with `--no-align`, and the JSON says so and why; `--align` still turns them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;
use std::process::Command;

use common::warped_pairs::{pair, range, rms, truth};
use hstmm::Motion;

fn arm(m: &Motion) -> Motion {
    let names = vec!["fingertip".to_string(), "elbow".to_string()];
    Motion::new("arm", m.fps(), names, m.positions_m().to_vec(), None).unwrap()
}

/// `hstmm morph A B --weights 0.5,0.5 --out OUT --json [extra]`: the JSON and the result.
fn morph(a: &Path, b: &Path, out: &Path, extra: &[&str]) -> (serde_json::Value, Motion) {
    let output = Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .args(["morph", a.to_str().unwrap(), b.to_str().unwrap()])
        .args([
            "--weights",
            "0.5,0.5",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json = serde_json::from_slice(&output.stdout).unwrap();
    (json, hstmm::formats::read_file(out).unwrap().1)
}

#[test]
fn arm_movements_are_morphed_where_they_were_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let (mut errors, mut forced): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for seed in 0..10 {
        let performers = pair(seed);
        let (a, b) = (dir.path().join("arm_a.trc"), dir.path().join("arm_b.trc"));
        hstmm::formats::write_file(&arm(&performers[0].motion(100.0, 1.0)), &a).unwrap();
        hstmm::formats::write_file(&arm(&performers[1].motion(100.0, 1.0)), &b).unwrap();
        let out = dir.path().join("morph.trc");
        let (json, default) = morph(&a, &b, &out, &[]);
        assert_eq!(json["aligned"], false, "seed {seed}: {json}");
        assert_eq!(json["alignment"], "none");
        assert_eq!(json["align_mode"], "auto");
        let reason = json["alignment_reason"].as_str().unwrap();
        assert!(
            reason.contains("arm_a.trc") && reason.contains("no hips or pelvis"),
            "{reason}"
        );
        let (json_off, off) = morph(&a, &b, &out, &["--no-align"]);
        assert_eq!(json_off["align_mode"], "off");
        assert_eq!(default.positions_m(), off.positions_m(), "seed {seed}");
        let (json_on, aligned) = morph(&a, &b, &out, &["--align"]);
        assert_eq!(json_on["aligned"], true, "{json_on}");
        assert_eq!(json_on["alignment"], "per take");
        // The in-between against the truth, as a share of the range (reported: its own goal is
        // the correspondence's, issue 38 part 2).
        let truth = truth(&performers, 0.5, default.frame_count());
        errors.push(rms(default.positions_m(), &truth) / range(&truth));
        forced.push(rms(aligned.positions_m(), &truth) / range(&truth));
    }
    let worst = |e: &[f64]| e.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "arm pairs, w = 0.5: in-between off by at most {:.2} % of the range by default, {:.2} % \
         with --align",
        100.0 * worst(&errors),
        100.0 * worst(&forced)
    );
    // docs/evaluation.md and the README state 0.43 % by default and 8.77 % forced; 10 % margin.
    assert!(worst(&errors) < 0.0048, "{errors:?}");
    assert!(
        (worst(&forced) / 0.0877 - 1.0).abs() <= 0.1,
        "forced: {forced:?}"
    );
}

#[test]
fn both_flags_at_once_are_refused() {
    let output = Command::new(env!("CARGO_BIN_EXE_hstmm"))
        .args([
            "morph",
            "a.trc",
            "b.trc",
            "--weights",
            "0.5,0.5",
            "--out",
            "x.trc",
        ])
        .args(["--align", "--no-align"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let text = String::from_utf8_lossy(&output.stderr);
    assert!(
        text.contains("--align") && text.contains("--no-align"),
        "{text}"
    );
}
