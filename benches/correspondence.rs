//! Correspondence cost per dynamic-programming cell (section 2.3): eq. 6 on 1000 x 1100 and
//! 4000 x 4400 samples (where a full cost matrix fits in no cache) of 3-D and 60-D trajectories.
//! `benches/compare_dtaidistance.py` runs this beside dtaidistance's C code on the same data
//! (it sets HSTMM_DTW_DATA to its data folder).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hstmm::correspondence::dtw;

/// A random walk (xorshift), `n x dims`.
fn walk(n: usize, dims: usize, seed: u64) -> Vec<f64> {
    let mut s = seed | 1;
    let mut out = vec![0.0; n * dims];
    for i in 0..n {
        for c in 0..dims {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let step = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            out[i * dims + c] = if i > 0 {
                out[(i - 1) * dims + c] + step
            } else {
                0.0
            };
        }
    }
    out
}

/// Trajectories from the comparison script: little-endian f64, `[n, m, dims]` then a, then b.
fn from_file(n: usize, m: usize, dims: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let dir = std::env::var("HSTMM_DTW_DATA").ok()?;
    let bytes = std::fs::read(format!("{dir}/dtw_{n}x{m}_{dims}d.bin")).ok()?;
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let (n, m) = (values[0] as usize, values[1] as usize);
    let a = values[3..3 + n * dims].to_vec();
    let b = values[3 + n * dims..3 + (n + m) * dims].to_vec();
    Some((a, b))
}

fn bench(c: &mut Criterion) {
    for (n, m, samples) in [(1000usize, 1100usize, 20usize), (4000, 4400, 10)] {
        let mut group = c.benchmark_group(format!("dtw_{n}x{m}"));
        group.sample_size(samples);
        for dims in [3usize, 60] {
            let (a, b) =
                from_file(n, m, dims).unwrap_or_else(|| (walk(n, dims, 1), walk(m, dims, 2)));
            let cells = (a.len() / dims) as u64 * (b.len() / dims) as u64;
            group.throughput(Throughput::Elements(cells));
            // Steps (1,1), (1,2), (2,1) as in the editor's default would also allow (1,3),
            // (3,1); max_step 2 is the closest to dtaidistance's three predecessors.
            group.bench_function(format!("{dims}d"), |bench| {
                bench.iter(|| {
                    dtw(&a, &b, dims, 0.0, 2)
                        .map(|p| p.cost)
                        .unwrap_or(f64::NAN)
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
