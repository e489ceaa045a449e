//! Spotting (`segmentation::spotting`) in a long generated session, timed: every occurrence
//! of a 20-primitive template in MINUTES of sloppy performances at 30 Hz with rests of 0.5-3 s
//! between them (the criterion bench `benches/spotting.rs` makes the same session). Prints the
//! frames, the occurrences found and the time; run it under `/usr/bin/time -v` for the peak
//! memory (docs/benchmarks.md):
//!
//! `cargo build --release --no-default-features --example spot_long &&
//!  /usr/bin/time -v target/release/examples/spot_long 60`

#![allow(clippy::unwrap_used, clippy::expect_used)]

use hstmm::segmentation::spotting::{spot, SpotParams};
use hstmm::segmentation::{templates_from_cuts, SegmentationParams};

#[path = "../tests/common/synth.rs"]
#[allow(dead_code)]
mod synth;

fn main() {
    let minutes: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(60.0);
    let fps = 30.0;
    let prims = synth::library(20, 3);
    let order: Vec<usize> = (0..20).collect();
    let template = synth::perform(&prims, &order, fps, synth::CLEAN, 1);
    let hand = |m: &hstmm::Motion| -> Vec<f64> {
        (0..m.frame_count())
            .flat_map(|f| {
                let fr = m.frame(f);
                [fr[0] - fr[3], fr[1] - fr[4], fr[2] - fr[5]]
            })
            .collect()
    };
    let params = SegmentationParams::default();
    let sets = vec![
        templates_from_cuts(&hand(&template.motion), 3, fps, &template.cuts, &params).unwrap(),
    ];
    let frames = (minutes * 60.0 * fps) as usize;
    // The session is made in pieces of ten performances, so that its making does not hold
    // more than the κ it gives.
    let mut kappa: Vec<f64> = Vec::with_capacity(frames * 3);
    let mut seed = 10;
    while kappa.len() < frames * 3 {
        let performances: Vec<_> = (0..10)
            .map(|k| synth::perform(&prims, &order, fps, synth::SLOPPY, seed + k))
            .collect();
        seed += 10;
        let session = synth::session(&performances, &[], 0, (0.5, 3.0), seed);
        kappa.extend(hand(&session.motion));
    }
    kappa.truncate(frames * 3);
    let started = std::time::Instant::now();
    let found = spot(
        &sets,
        &kappa,
        3,
        fps,
        &params,
        &SpotParams::default(),
        &|_| {},
    )
    .unwrap();
    println!(
        "{frames} frames ({minutes} min at 30 Hz): {} occurrences in {:.2} s",
        found.occurrences.len(),
        started.elapsed().as_secs_f64()
    );
}
