//! The sweep behind the default λ of eq. 6 (normalised by the prototypes' spatial variance):
//!
//! - generated pairs with a known in-between (`tests/common/warped_pairs.rs`): RMS error of the
//!   morph at w = 0.25 and 0.5, in % of the range, over 10 seeds;
//! - real pairs without a known answer, where a poor correspondence shows as shrinkage of the
//!   average: two takes of one walking style (`../shared/data/bandai-walk`), the mean change of
//!   the 0.5 morph's bone lengths (%), and two writers' "Hotel" (`unipen`), the change of the
//!   0.5 morph's pen-path length against the mean of the writers' (%).
//!
//!     cargo run --release --example lambda_sweep

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/warped_pairs.rs"]
mod warped_pairs;

use std::path::Path;

use hstmm::formats::read_file;
use hstmm::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
use hstmm::Motion;

const LAMBDAS: [f64; 11] = [
    0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0,
];

/// The settings of one column: λ and the displacement passes of eq. 6.
#[derive(Clone, Copy)]
struct Setting {
    lambda: f64,
    passes: usize,
}

fn params(setting: Setting) -> HierarchyParams {
    let mut p = HierarchyParams::default();
    p.correspondence.lambda = setting.lambda;
    p.correspondence.displacement_passes = setting.passes;
    p
}

fn morph(prototypes: &[Motion], setting: Setting, w: f64) -> Option<(Vec<f64>, usize)> {
    let cuts: Vec<Vec<(usize, usize)>> = prototypes
        .iter()
        .map(|m| vec![(0, m.frame_count() - 1)])
        .collect();
    let (prototypes, cuts) = to_common_rate(prototypes, &cuts).ok()?;
    let model = HierarchicalModel::build(&prototypes, &cuts, &params(setting)).ok()?;
    let s = model.synthesize(&[vec![w, 1.0 - w]], &[0]).ok()?;
    Some((s.positions, s.frames))
}

/// Mean over seeds and w of the RMS error against the true in-between (% of range), and the
/// largest: the original generated pairs (`kind` None), or pairs of one kind of issue 38.
fn generated(kind: Option<warped_pairs::Kind>, setting: Setting) -> (f64, f64) {
    let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
    for seed in 0..10 {
        let pair = match kind {
            None => warped_pairs::pair(seed),
            Some(kind) => warped_pairs::pair_of(kind, seed),
        };
        let motions = [pair[0].motion(100.0, 1.0), pair[1].motion(100.0, 1.0)];
        for w in [0.25, 0.5] {
            let Some((positions, frames)) = morph(&motions, setting, w) else {
                continue;
            };
            let truth = warped_pairs::truth(&pair, w, frames);
            let e = 100.0 * warped_pairs::rms(&positions, &truth) / warped_pairs::range(&truth);
            sum += e;
            worst = worst.max(e);
            count += 1;
        }
    }
    (sum / count.max(1) as f64, worst)
}

fn bone_change(prototypes: &[Motion], positions: &[f64], frames: usize) -> f64 {
    let edges = &prototypes[0].edges;
    let n = prototypes[0].point_count();
    let length = |pos: &[f64], f: usize, [a, b]: [usize; 2]| {
        let (p, q) = (&pos[(f * n + a) * 3..][..3], &pos[(f * n + b) * 3..][..3]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let mut sum = 0.0;
    let mut count = 0;
    for &e in edges {
        let mut reference = 0.0;
        let mut k = 0;
        for m in prototypes {
            for f in 0..m.frame_count() {
                reference += length(m.positions_m(), f, e);
                k += 1;
            }
        }
        reference /= k as f64;
        if reference < 1e-3 {
            continue;
        }
        for f in 0..frames {
            sum += (length(positions, f, e) / reference - 1.0).abs();
            count += 1;
        }
    }
    100.0 * sum / count.max(1) as f64
}

fn path_length(pos: &[f64], frames: usize) -> f64 {
    (1..frames)
        .map(|f| {
            let (p, q) = (&pos[(f - 1) * 3..][..3], &pos[f * 3..][..3]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .sum()
}

fn main() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let read = |p: &str| read_file(&data.join(p)).ok().map(|(_, m)| m);
    // Two takes of one style, cut to the frames where the hips travel the same 4 m (-2..2 m
    // along the walking direction), so that both hold about the same number of steps.
    let middle = |m: Motion| -> Option<Motion> {
        let hips = m.point_index("Hips")?;
        let z = |f: usize| m.position(f, hips).map_or(f64::NAN, |p| p[2]);
        let start = (0..m.frame_count()).find(|&f| z(f) >= -2.0)?;
        let end = (start..m.frame_count()).find(|&f| z(f) >= 2.0)?;
        m.slice(start, end).ok()
    };
    let walks: Vec<[Motion; 2]> = ["happy", "sad", "tired", "proud", "angry", "old"]
        .iter()
        .filter_map(|style| {
            let take = |n: u32| {
                read(&format!(
                    "bandai-walk/data/dataset-1_walk_{style}_00{n}.bvh"
                ))
                .and_then(middle)
            };
            Some([take(1)?, take(2)?])
        })
        .collect();
    let words: Vec<[Motion; 2]> = [
        ("gsaa1007", "htca1007"),
        ("gsaa1027", "htca1047"),
        ("gsaa1047", "htca1107"),
        ("gsaa1007", "gsaa1027"),
        ("htca1007", "htca1047"),
    ]
    .iter()
    .filter_map(|(a, b)| {
        let word = |w: &str| read(&format!("unipen/data/6/sie/word/{}/{w}.dat", &w[..4]));
        Some([word(a)?, word(b)?])
    })
    .collect();
    if walks.is_empty() || words.is_empty() {
        eprintln!("note: ../shared/data not found or incomplete: real pairs left out");
    }
    let row = |setting: Setting, label: String| {
        let (mean, worst) = generated(None, setting);
        let (_, tempo) = generated(Some(warped_pairs::Kind::Tempo), setting);
        let (_, style) = generated(Some(warped_pairs::Kind::Style), setting);
        let walk_change: Vec<f64> = walks
            .iter()
            .filter_map(|pair| {
                let (pos, frames) = morph(pair, setting, 0.5)?;
                Some(bone_change(pair, &pos, frames))
            })
            .collect();
        let word_change: Vec<f64> = words
            .iter()
            .filter_map(|pair| {
                let (pos, frames) = morph(pair, setting, 0.5)?;
                let mean = 0.5
                    * pair
                        .iter()
                        .map(|m| path_length(m.positions_m(), m.frame_count()))
                        .sum::<f64>();
                Some(100.0 * (path_length(&pos, frames) / mean - 1.0).abs())
            })
            .collect();
        let avg = |v: &[f64]| {
            if v.is_empty() {
                "-".to_string()
            } else {
                format!("{:.2}", v.iter().sum::<f64>() / v.len() as f64)
            }
        };
        println!(
            "| {label} | {mean:.3} | {worst:.3} | {tempo:.2} | {style:.2} | {} | {} |",
            avg(&walk_change),
            avg(&word_change)
        );
    };
    let header = |first: &str| {
        println!("| {first} | generated: mean error (% of range) | generated: worst | tempo pairs up to 3:1: worst | style pairs of half the amplitude: worst | walks: bone-length change (%) | writers: pen-path length change (%) |");
        println!("|---|---|---|---|---|---|---|");
    };
    let passes = hstmm::correspondence::CorrespondenceParams::default().displacement_passes;
    header(&format!("λ ({passes} displacement passes)"));
    for lambda in LAMBDAS {
        row(Setting { lambda, passes }, format!("{lambda}"));
    }
    println!();
    header("displacement passes (λ 1)");
    for passes in 0..=4 {
        row(
            Setting {
                lambda: 1.0,
                passes,
            },
            format!("{passes}"),
        );
    }
}
