//! Times `hstmm segment --jsonl` on a batch of generated sequences (issue 13: 1000 sequences of
//! 10-30 s in under 60 s on a 2-core machine).
//!
//! ```text
//! cargo build --release && cargo run --release --example batch_segment -- /tmp/batch 1000
//! cargo run --release --example batch_segment -- /tmp/batch 1000 --learn
//! ```
//!
//! Arguments after COUNT are passed on to `hstmm segment` (`--learn`, `--jobs 1`).
//!
//! Writes a clean template of 16 primitives (minimum-jerk reaching moves of one hand, 120 Hz)
//! and COUNT sloppy performances of them (±20 % durations, ±15 % warps, ±10 % amplitudes,
//! pauses up to 0.3 s, 0.5 mm noise), each at its own tempo so that they last 10-30 s, as CSV
//! into OUT_DIR; then runs the release binary on all of them at once and prints the wall time,
//! the lines and errors it gave, and the share of boundaries within 5 % of their primitive's
//! duration (or inside the pause).

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/synth.rs"]
#[allow(dead_code)]
mod synth;

use std::path::{Path, PathBuf};

fn cuts_arg(cuts: &[(usize, usize)]) -> String {
    cuts.iter()
        .map(|(s, e)| format!("{s},{e}"))
        .collect::<Vec<_>>()
        .join(";")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: batch_segment OUT_DIR [COUNT [SEGMENT_ARGS...]]")?,
    );
    let count: usize = args.next().map_or(Ok(1000), |a| a.parse())?;
    let passed: Vec<String> = args.collect();
    let binary = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/hstmm");
    if !binary.is_file() {
        return Err(format!(
            "{} is missing: cargo build --release first",
            binary.display()
        )
        .into());
    }
    std::fs::create_dir_all(&dir)?;
    let fps = 120.0;
    let prims = synth::library(16, 11);
    let order: Vec<usize> = (0..prims.len()).collect();
    let template = synth::perform(&prims, &order, fps, synth::CLEAN, 1);
    let template_path = dir.join("template.csv");
    hstmm::formats::write_file(&template.motion, &template_path)?;
    let mut paths = Vec::with_capacity(count);
    let mut truths = Vec::with_capacity(count);
    let mut durations_s = Vec::with_capacity(count);
    for k in 0..count {
        // A tempo per sequence: the clean template lasts about 20 s.
        let tempo = 0.45 + 0.85 * ((k as f64 * 0.618_033_988_7) % 1.0);
        let mut slow = prims.clone();
        for p in slow.iter_mut() {
            p.duration_s *= tempo;
        }
        let seq = synth::perform(&slow, &order, fps, synth::SLOPPY, 1000 + k as u64);
        let path = dir.join(format!("seq{k:04}.csv"));
        hstmm::formats::write_file(&seq.motion, &path)?;
        durations_s.push(seq.motion.duration_s());
        paths.push(path);
        truths.push((seq.cuts, seq.pauses_before));
    }
    let (lo, hi) = durations_s
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
    eprintln!(
        "{count} sequences of {lo:.1}-{hi:.1} s written; template {:.1} s",
        template.motion.duration_s()
    );
    let started = std::time::Instant::now();
    let out = std::process::Command::new(&binary)
        .arg("segment")
        .arg(&template_path)
        .args([
            "--cuts",
            &cuts_arg(&template.cuts),
            "--points",
            "hand-shoulder",
            "--jsonl",
        ])
        .args(&passed)
        .args(&paths)
        .output()?;
    let wall_s = started.elapsed().as_secs_f64();
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    let text = String::from_utf8(out.stdout)?;
    let (mut lines, mut errors, mut right, mut total) = (0, 0, 0, 0);
    for (line, (cuts, pauses)) in text.lines().zip(&truths) {
        lines += 1;
        let j: serde_json::Value = serde_json::from_str(line)?;
        let Some(segments) = j["segments"].as_array() else {
            errors += 1;
            continue;
        };
        for (l, seg) in segments.iter().enumerate() {
            let (s, e) = cuts[l];
            let tol = ((e - s) as f64 * 0.05).ceil() as u64;
            let (start, end) = (
                seg["start"].as_u64().unwrap_or(0),
                seg["end"].as_u64().unwrap_or(0),
            );
            let (s, e) = (s as u64, e as u64);
            let before = pauses[l] as u64;
            let after = pauses.get(l + 1).copied().unwrap_or(0) as u64;
            right += (start.abs_diff(s) <= tol || (start <= s && start + before >= s)) as usize;
            right += (end.abs_diff(e) <= tol || (end >= e && end <= e + after)) as usize;
            total += 2;
        }
    }
    println!(
        "{count} sequences in {wall_s:.1} s wall ({:.1} ms each) on {} cores; {lines} lines, {errors} errors; {right} of {total} boundaries right ({:.1} %)",
        1000.0 * wall_s / count.max(1) as f64,
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        100.0 * right as f64 / total.max(1) as f64
    );
    Ok(())
}
