//! What a weight-slider drag costs: recomputing a whole hierarchical morph (section 2.4) of 7
//! prototypes, 20 primitives, 30 s at 120 Hz, 41 points, after one weight changed.

use criterion::{criterion_group, criterion_main, Criterion};
use hstmm::hierarchy::{HierarchicalModel, HierarchyParams};
use hstmm::Motion;

/// A smooth 41-point motion: every coordinate a sum of three sines with its own phases.
fn prototype(seed: u64, frames: usize, fps: f64) -> Motion {
    let mut s = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let coeffs: Vec<[f64; 6]> = (0..123)
        .map(|_| [rnd(), rnd(), rnd(), rnd() * 6.0, rnd() * 6.0, rnd() * 6.0])
        .collect();
    let speed = 0.9 + 0.2 * rnd();
    let mut pos = Vec::with_capacity(frames * 123);
    for f in 0..frames {
        let t = f as f64 / fps * speed;
        for k in &coeffs {
            pos.push(
                0.3 * k[0] * (0.7 * t + k[3]).sin()
                    + 0.1 * k[1] * (2.1 * t + k[4]).sin()
                    + 0.05 * k[2] * (4.3 * t + k[5]).sin(),
            );
        }
    }
    let names = (0..41).map(|i| format!("M{i}")).collect();
    Motion::new(format!("p{seed}"), fps, names, pos, None).unwrap()
}

fn bench(c: &mut Criterion) {
    let fps = 120.0;
    let frames = 3600;
    let prototypes: Vec<Motion> = (0..7).map(|p| prototype(p, frames, fps)).collect();
    let cuts: Vec<Vec<(usize, usize)>> = (0..7)
        .map(|p| {
            let mut bounds: Vec<usize> = (0..=20).map(|l| l * (frames - 1) / 20).collect();
            for b in bounds.iter_mut().skip(1).take(19) {
                *b = (*b as i64 + ((p as i64 * 7 + *b as i64) % 21) - 10) as usize;
            }
            bounds.windows(2).map(|w| (w[0], w[1])).collect()
        })
        .collect();
    let start = std::time::Instant::now();
    let model = HierarchicalModel::build(&prototypes, &cuts, &HierarchyParams::default()).unwrap();
    eprintln!(
        "model build (correspondences, done when cuts change): {:.2} s",
        start.elapsed().as_secs_f64()
    );
    let order: Vec<usize> = (0..20).collect();
    let mut weights: Vec<Vec<f64>> = vec![vec![1.0 / 7.0; 7]; 20];
    let mut k = 0usize;
    c.bench_function("hierarchical_morph_7x20_30s_41pts", |b| {
        b.iter(|| {
            // One slider moved: primitive k's weight of prototype 0 up, the rest rescaled.
            k = (k + 1) % 20;
            let w = &mut weights[k];
            w[0] = if w[0] > 0.5 { 0.1 } else { 0.6 };
            let rest = (1.0 - w[0]) / 6.0;
            for v in w.iter_mut().skip(1) {
                *v = rest;
            }
            model
                .synthesize(&weights, &order)
                .map(|s| s.frames)
                .unwrap_or(0)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
