//! Retargeting a 1000-sample pen path onto the PA-10 (section 5.2): time per sample.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::DVec3;
use hstmm::robot::{retarget, RetargetParams};

/// A cursive-like path: loops travelling along x, 1000 samples, about 12 cm long.
fn pen_path() -> Vec<DVec3> {
    (0..1000)
        .map(|k| {
            let t = k as f64 / 999.0;
            let a = std::f64::consts::TAU * 9.0 * t;
            DVec3::new(
                0.12 * t + 0.008 * a.cos(),
                0.012 * a.sin() + 0.004 * (3.1 * a).sin(),
                0.0,
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let pen = pen_path();
    let params = RetargetParams::default();
    let check = retarget(&pen, None, &params).unwrap();
    let max_error = check.position_error_m.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "reachable samples solved: {} of {} (max position error {max_error:.1e} m, limits ok: {})",
        pen.len() - check.unreachable.len(),
        pen.len(),
        check.limits_ok
    );
    let mut group = c.benchmark_group("retarget");
    group.throughput(Throughput::Elements(pen.len() as u64));
    group.bench_function("pen_path_1000_samples", |b| {
        b.iter(|| {
            retarget(&pen, None, &params)
                .map(|r| r.joints.len())
                .unwrap_or(0)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
