//! The dynamic programme of the correspondence (section 2.3, eq. 6, first step): the discrete
//! Σ |ξ|² + λ τ² over a monotone path whose steps advance both time axes, (1,1), (1,k) and (k,1)
//! for k = 2..=`max_step`, each step's local cost weighted by its length, (1 + k) / 2.
//!
//! Laid out so that its speed does not depend on the size of the caches:
//!
//! - every step comes from an earlier row, so a row is a data-parallel minimum over its columns:
//!   on x86-64 with AVX2 four columns at a time, without branches;
//! - the accumulated costs live in a ring of `BLOCK_ROWS + max_step` rows, padded on the left
//!   with `max_step` infinite cells so that no column needs a special case;
//! - rows are processed in blocks of `BLOCK_ROWS` and columns in tiles of `TILE_COLS`: a tile's
//!   local costs (16 KiB), its slice of the ring (< 20 KiB) and the block's reference samples stay
//!   in the first-level cache while each prototype sample is read once per block of rows;
//! - back-pointers are 4 bits a cell, two cells a byte, written once, row after row;
//! - 3-D trajectories (a pen, one marker) have the prototype transposed into x, y and z columns,
//!   so the local costs of four cells are computed at once.
//!
//! The arithmetic is the same operation for operation as the plain recurrence, so paths and
//! costs are bit for bit those of a textbook implementation (a test checks this).

use super::CorrespondenceError;

/// A monotone alignment path and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct DtwPath {
    /// (reference index, prototype index), strictly increasing in both.
    pub path: Vec<(usize, usize)>,
    pub cost: f64,
}

/// Reference rows per block.
const BLOCK_ROWS: usize = 16;
/// Prototype columns per tile.
const TILE_COLS: usize = 128;

/// Squared Euclidean distance of two samples.
#[inline(always)]
pub(super) fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    if a.len() == 3 && b.len() == 3 {
        let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        return x * x + y * y + z * z;
    }
    // Sixteen independent accumulators (four 256-bit registers) let the compiler vectorise
    // long vectors without waiting on one addition chain.
    let mut acc = [0.0f64; 16];
    let mut ca = a.chunks_exact(16);
    let mut cb = b.chunks_exact(16);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..16 {
            let d = x[l] - y[l];
            acc[l] += d * d;
        }
    }
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut ca4 = ra.chunks_exact(4);
    let mut cb4 = rb.chunks_exact(4);
    for (x, y) in (&mut ca4).zip(&mut cb4) {
        for l in 0..4 {
            let d = x[l] - y[l];
            acc[l] += d * d;
        }
    }
    let mut sum = 0.0;
    for l in 0..4 {
        sum += (acc[l] + acc[l + 4]) + (acc[l + 8] + acc[l + 12]);
    }
    for (x, y) in ca4.remainder().iter().zip(cb4.remainder()) {
        let d = x - y;
        sum += d * d;
    }
    sum
}

/// Squared distance with 256-bit registers: four independent FMA chains of four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn squared_distance_avx2(a: &[f64], b: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let len = a.len().min(b.len());
    let (pa, pb) = (a.as_ptr(), b.as_ptr());
    let mut acc = [_mm256_setzero_pd(); 4];
    let mut k = 0;
    // SAFETY: every load reads 4 doubles at k..k+4 <= len from both slices.
    unsafe {
        while k + 16 <= len {
            for (l, accumulator) in acc.iter_mut().enumerate() {
                let d = _mm256_sub_pd(
                    _mm256_loadu_pd(pa.add(k + 4 * l)),
                    _mm256_loadu_pd(pb.add(k + 4 * l)),
                );
                *accumulator = _mm256_fmadd_pd(d, d, *accumulator);
            }
            k += 16;
        }
        while k + 4 <= len {
            let d = _mm256_sub_pd(_mm256_loadu_pd(pa.add(k)), _mm256_loadu_pd(pb.add(k)));
            acc[0] = _mm256_fmadd_pd(d, d, acc[0]);
            k += 4;
        }
        let sum4 = _mm256_add_pd(_mm256_add_pd(acc[0], acc[1]), _mm256_add_pd(acc[2], acc[3]));
        let mut lanes = [0.0f64; 4];
        _mm256_storeu_pd(lanes.as_mut_ptr(), sum4);
        let mut sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
        while k < len {
            let d = a[k] - b[k];
            sum += d * d;
            k += 1;
        }
        sum
    }
}

/// Which instructions the kernels may use, decided once per programme.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Isa {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Isa::Avx2;
        }
    }
    Isa::Portable
}

/// The two trajectories and settings of one dynamic programme.
struct Grid<'a> {
    a: &'a [f64],
    b: &'a [f64],
    dims: usize,
    lambda: f64,
    max_step: usize,
    n: usize,
    m: usize,
    /// 1 / (n − 1) and 1 / (m − 1): the normalised time of a row and of a column.
    du: f64,
    dv: f64,
    /// The prototype's x, y and z columns when `dims == 3`.
    soa: Option<[Vec<f64>; 3]>,
}

/// Back-pointer codes: 0 = (1,1); 2k−3 = (1,k); 2k−2 = (k,1) for k ≥ 2 (at most 14: 4 bits).
fn step_of(code: u8) -> (usize, usize) {
    match code {
        0 => (1, 1),
        c if c % 2 == 1 => (1, (c as usize + 3) / 2),
        c => ((c as usize + 2) / 2, 1),
    }
}

/// Dynamic programming of eq. 6 on two sampled trajectories (`dims` values per sample), with
/// steps that advance both indices. Cells: `reference.len() / dims` × `prototype.len() / dims`.
pub fn dtw(
    reference: &[f64],
    prototype: &[f64],
    dims: usize,
    lambda: f64,
    max_step: usize,
) -> Result<DtwPath, CorrespondenceError> {
    let n = reference.len() / dims.max(1);
    let m = prototype.len() / dims.max(1);
    if n < 2 || m < 2 {
        return Err(CorrespondenceError::TooShort {
            reference: n,
            prototype: m,
        });
    }
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(CorrespondenceError::BadLambda { lambda });
    }
    if !(2..=8).contains(&max_step) {
        return Err(CorrespondenceError::BadStep { max_step });
    }
    if n - 1 > max_step * (m - 1) || m - 1 > max_step * (n - 1) {
        return Err(CorrespondenceError::Unalignable {
            reference: n,
            prototype: m,
            max_step,
        });
    }
    let soa = (dims == 3).then(|| {
        let column = |c: usize| (0..m).map(|j| prototype[j * 3 + c]).collect::<Vec<f64>>();
        [column(0), column(1), column(2)]
    });
    let grid = Grid {
        a: reference,
        b: prototype,
        dims,
        lambda,
        max_step,
        n,
        m,
        du: 1.0 / (n - 1) as f64,
        dv: 1.0 / (m - 1) as f64,
        soa,
    };
    let row_bytes = m.div_ceil(2);
    let mut back = vec![0u8; n * row_bytes];
    let cost = fill(&grid, isa(), &mut back);
    let code_at = |i: usize, j: usize| (back[i * row_bytes + j / 2] >> (4 * (j % 2))) & 0x0f;
    let mut path = vec![(n - 1, m - 1)];
    let (mut i, mut j) = (n - 1, m - 1);
    while i > 0 || j > 0 {
        let (di, dj) = step_of(code_at(i, j));
        // Every reachable cell's predecessor lies inside the grid; stop rather than wrap if not.
        if di > i || dj > j {
            break;
        }
        i -= di;
        j -= dj;
        path.push((i, j));
    }
    path.reverse();
    Ok(DtwPath { path, cost })
}

/// Fills the accumulated costs block by block and tile by tile, and the back-pointers; returns
/// the cost of the full path.
fn fill(grid: &Grid, isa: Isa, back: &mut [u8]) -> f64 {
    let &Grid { n, m, max_step, .. } = grid;
    let pad = max_step;
    let stride = pad + m;
    let ring_rows = BLOCK_ROWS + max_step;
    // Slot `ring_rows` is a row of infinities standing for the rows above the first.
    let mut ring = vec![f64::INFINITY; (ring_rows + 1) * stride];
    let slot = |r: usize| (r % ring_rows) * stride;
    let weight: Vec<f64> = (0..=max_step).map(|k| (1 + k) as f64 / 2.0).collect();
    let mut local = vec![0.0f64; BLOCK_ROWS * TILE_COLS];
    let mut codes = [0u8; TILE_COLS];
    let row_bytes = m.div_ceil(2);
    for block_start in (0..n).step_by(BLOCK_ROWS) {
        let block_end = (block_start + BLOCK_ROWS).min(n);
        for tile_start in (0..m).step_by(TILE_COLS) {
            let tile_end = (tile_start + TILE_COLS).min(m);
            let width = tile_end - tile_start;
            local_costs(
                grid,
                isa,
                block_start..block_end,
                tile_start..tile_end,
                &mut local,
            );
            for i in block_start..block_end {
                let row_local = &local[(i - block_start) * TILE_COLS..][..width];
                let cur = slot(i);
                if i == 0 {
                    // Only the first cell is reached, by the empty path.
                    if tile_start == 0 {
                        ring[cur + pad] = row_local[0];
                    }
                    continue;
                }
                let mut previous = [ring_rows * stride + pad; 9];
                for (k, p) in previous.iter_mut().enumerate().take(max_step + 1).skip(1) {
                    if i >= k {
                        *p = slot(i - k) + pad;
                    }
                }
                // Column 0 of the rows below the first is unreachable.
                let from = tile_start.max(1);
                if tile_start == 0 {
                    ring[cur + pad] = f64::INFINITY;
                    codes[0] = 0;
                }
                let rows = Rows {
                    weight: &weight,
                    previous: &previous[..=max_step],
                    cur: cur + pad,
                };
                let offset = from - tile_start;
                let (local, out) = (&row_local[offset..], &mut codes[offset..width]);
                match isa {
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: the CPU has AVX2 (checked by `isa`).
                    Isa::Avx2 => unsafe { row_avx2(&mut ring, from, local, out, &rows) },
                    Isa::Portable => row_portable(&mut ring, from, local, out, &rows),
                }
                // Two cells a byte; tiles start at even columns, so they own whole bytes.
                let row_back = &mut back[i * row_bytes + tile_start / 2..][..width.div_ceil(2)];
                for (byte, pair) in row_back.iter_mut().zip(codes[..width].chunks(2)) {
                    *byte = pair[0] | pair.get(1).map_or(0, |c| c << 4);
                }
            }
        }
    }
    ring[slot(n - 1) + pad + m - 1]
}

/// Where one row's steps come from and go to, as offsets into the ring of accumulated costs
/// (each already past the row's left padding, so column j is at offset + j).
struct Rows<'a> {
    /// (1 + k) / 2 for a step of length k.
    weight: &'a [f64],
    /// Rows i − k for k = 1..=max_step (index 0 unused).
    previous: &'a [usize],
    /// Row i.
    cur: usize,
}

/// Local costs, squared distance plus λ τ², of reference rows `rows` against prototype columns
/// `cols`, into `local` laid out `BLOCK_ROWS × TILE_COLS`.
fn local_costs(
    grid: &Grid,
    isa: Isa,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
    local: &mut [f64],
) {
    let (dims, lambda) = (grid.dims, grid.lambda);
    let block_start = rows.start;
    if let Some(soa) = &grid.soa {
        for i in rows {
            let out = &mut local[(i - block_start) * TILE_COLS..][..cols.len()];
            let a = &grid.a[i * 3..i * 3 + 3];
            let columns = [
                &soa[0][cols.clone()],
                &soa[1][cols.clone()],
                &soa[2][cols.clone()],
            ];
            let u = i as f64 * grid.du;
            match isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: the CPU has AVX2 (checked by `isa`).
                Isa::Avx2 => unsafe {
                    local_row_3d_avx2(a, columns, u, cols.start, grid.dv, lambda, out)
                },
                Isa::Portable => local_row_3d(a, columns, u, cols.start, grid.dv, lambda, out),
            }
        }
        return;
    }
    // Each prototype sample is read once for the block's rows, which stay in the cache.
    for j in cols.clone() {
        let q = &grid.b[j * dims..(j + 1) * dims];
        let v = j as f64 * grid.dv;
        for i in rows.clone() {
            let p = &grid.a[i * dims..(i + 1) * dims];
            let distance = match isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: the CPU has AVX2 and FMA (checked by `isa`).
                Isa::Avx2 if dims >= 8 => unsafe { squared_distance_avx2(p, q) },
                _ => squared_distance(p, q),
            };
            let dt = i as f64 * grid.du - v;
            local[(i - block_start) * TILE_COLS + j - cols.start] = distance + lambda * dt * dt;
        }
    }
}

/// One reference row's local costs against 3-D prototype columns starting at column `j0`.
fn local_row_3d(
    a: &[f64],
    [x, y, z]: [&[f64]; 3],
    u: f64,
    j0: usize,
    dv: f64,
    lambda: f64,
    out: &mut [f64],
) {
    for (c, o) in out.iter_mut().enumerate() {
        let (dx, dy, dz) = (a[0] - x[c], a[1] - y[c], a[2] - z[c]);
        let dt = u - (j0 + c) as f64 * dv;
        *o = (dx * dx + dy * dy + dz * dz) + lambda * dt * dt;
    }
}

/// [`local_row_3d`] four columns at a time, the same operations in the same order.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn local_row_3d_avx2(
    a: &[f64],
    [x, y, z]: [&[f64]; 3],
    u: f64,
    j0: usize,
    dv: f64,
    lambda: f64,
    out: &mut [f64],
) {
    use std::arch::x86_64::*;
    let len = out.len().min(x.len()).min(y.len()).min(z.len());
    let four = len / 4 * 4;
    let (ax, ay, az) = (
        _mm256_set1_pd(a[0]),
        _mm256_set1_pd(a[1]),
        _mm256_set1_pd(a[2]),
    );
    let (vu, vdv, vl) = (
        _mm256_set1_pd(u),
        _mm256_set1_pd(dv),
        _mm256_set1_pd(lambda),
    );
    let lanes = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    let mut c = 0;
    // SAFETY: every load and store touches c..c+4 <= len of slices at least len long.
    unsafe {
        while c < four {
            let dx = _mm256_sub_pd(ax, _mm256_loadu_pd(x.as_ptr().add(c)));
            let dy = _mm256_sub_pd(ay, _mm256_loadu_pd(y.as_ptr().add(c)));
            let dz = _mm256_sub_pd(az, _mm256_loadu_pd(z.as_ptr().add(c)));
            let d = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let column = _mm256_add_pd(_mm256_set1_pd((j0 + c) as f64), lanes);
            let dt = _mm256_sub_pd(vu, _mm256_mul_pd(column, vdv));
            let t = _mm256_mul_pd(_mm256_mul_pd(vl, dt), dt);
            _mm256_storeu_pd(out.as_mut_ptr().add(c), _mm256_add_pd(d, t));
            c += 4;
        }
    }
    local_row_3d(
        a,
        [&x[four..], &y[four..], &z[four..]],
        u,
        j0 + four,
        dv,
        lambda,
        &mut out[four..],
    );
}

/// One row of the recurrence for columns `from..from + local.len()`: the cheapest of the steps
/// into each cell, in the order (1,1), then (1,k) and (k,1) for k = 2, 3, ..., the first of equal
/// costs kept.
fn row_portable(ring: &mut [f64], from: usize, local: &[f64], codes: &mut [u8], rows: &Rows) {
    let p1 = rows.previous[1];
    let max_step = rows.previous.len() - 1;
    for (c, (&l, code_out)) in local.iter().zip(codes.iter_mut()).enumerate() {
        let j = from + c;
        let mut best = ring[p1 + j - 1] + l;
        let mut code = 0u8;
        for k in 2..=max_step {
            let w = rows.weight[k] * l;
            let cost = ring[p1 + j - k] + w;
            if cost < best {
                best = cost;
                code = (2 * k - 3) as u8;
            }
            let cost = ring[rows.previous[k] + j - 1] + w;
            if cost < best {
                best = cost;
                code = (2 * k - 2) as u8;
            }
        }
        ring[rows.cur + j] = best;
        *code_out = code;
    }
}

/// [`row_portable`] four columns at a time with masks instead of branches.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn row_avx2(ring: &mut [f64], from: usize, local: &[f64], codes: &mut [u8], rows: &Rows) {
    use std::arch::x86_64::*;
    let p1 = rows.previous[1];
    let max_step = rows.previous.len() - 1;
    let len = local.len().min(codes.len());
    let four = len / 4 * 4;
    // Every offset below is at least 1 column into a row's padding and at most its last column.
    let lowest = rows
        .previous
        .iter()
        .skip(1)
        .chain([&rows.cur])
        .min()
        .copied();
    let highest = rows
        .previous
        .iter()
        .skip(1)
        .chain([&rows.cur])
        .max()
        .copied();
    let in_ring = match (lowest, highest) {
        (Some(lo), Some(hi)) => lo + from >= max_step && hi + from + len <= ring.len(),
        _ => false,
    };
    let mut c = 0;
    if in_ring {
        let base = ring.as_mut_ptr();
        // SAFETY: `in_ring` bounds every read (from row offset + from − max_step on) and write
        // (to row offset + from + len) inside `ring`; local and codes have at least `four`.
        unsafe {
            while c < four {
                let j = from + c;
                let l = _mm256_loadu_pd(local.as_ptr().add(c));
                let mut best = _mm256_add_pd(_mm256_loadu_pd(base.add(p1 + j - 1)), l);
                let mut code = _mm256_setzero_pd();
                for k in 2..=max_step {
                    let w = _mm256_mul_pd(_mm256_set1_pd(rows.weight[k]), l);
                    let cost = _mm256_add_pd(_mm256_loadu_pd(base.add(p1 + j - k)), w);
                    let lower = _mm256_cmp_pd::<_CMP_LT_OQ>(cost, best);
                    best = _mm256_blendv_pd(best, cost, lower);
                    code = _mm256_blendv_pd(code, _mm256_set1_pd((2 * k - 3) as f64), lower);
                    let cost =
                        _mm256_add_pd(_mm256_loadu_pd(base.add(rows.previous[k] + j - 1)), w);
                    let lower = _mm256_cmp_pd::<_CMP_LT_OQ>(cost, best);
                    best = _mm256_blendv_pd(best, cost, lower);
                    code = _mm256_blendv_pd(code, _mm256_set1_pd((2 * k - 2) as f64), lower);
                }
                _mm256_storeu_pd(base.add(rows.cur + j), best);
                let words = _mm256_cvttpd_epi32(code);
                let bytes = _mm_packus_epi16(_mm_packus_epi32(words, words), words);
                let packed = (_mm_cvtsi128_si32(bytes) as u32).to_le_bytes();
                codes[c..c + 4].copy_from_slice(&packed);
                c += 4;
            }
        }
    }
    row_portable(ring, from + c, &local[c..], &mut codes[c..], rows);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recurrence as written in the module's documentation, on a full matrix.
    fn textbook(a: &[f64], b: &[f64], dims: usize, lambda: f64, max_step: usize) -> DtwPath {
        let (n, m) = (a.len() / dims, b.len() / dims);
        let (du, dv) = (1.0 / (n - 1) as f64, 1.0 / (m - 1) as f64);
        let isa = isa();
        let local = |i: usize, j: usize| {
            let (p, q) = (&a[i * dims..(i + 1) * dims], &b[j * dims..(j + 1) * dims]);
            let distance = match isa {
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 if dims >= 8 => unsafe { squared_distance_avx2(p, q) },
                _ => squared_distance(p, q),
            };
            let dt = i as f64 * du - j as f64 * dv;
            distance + lambda * dt * dt
        };
        let mut acc = vec![f64::INFINITY; n * m];
        let mut back = vec![(0usize, 0usize); n * m];
        acc[0] = local(0, 0);
        for i in 1..n {
            for j in 1..m {
                let l = local(i, j);
                let mut best = (acc[(i - 1) * m + j - 1] + l, (1, 1));
                for k in 2..=max_step {
                    let w = (1 + k) as f64 / 2.0 * l;
                    for (di, dj) in [(1, k), (k, 1)] {
                        if i >= di && j >= dj {
                            let c = acc[(i - di) * m + j - dj] + w;
                            if c < best.0 {
                                best = (c, (di, dj));
                            }
                        }
                    }
                }
                acc[i * m + j] = best.0;
                back[i * m + j] = best.1;
            }
        }
        let mut path = vec![(n - 1, m - 1)];
        let (mut i, mut j) = (n - 1, m - 1);
        while i > 0 || j > 0 {
            let (di, dj) = back[i * m + j];
            i -= di;
            j -= dj;
            path.push((i, j));
        }
        path.reverse();
        DtwPath {
            path,
            cost: acc[n * m - 1],
        }
    }

    fn walk(n: usize, dims: usize, seed: u64) -> Vec<f64> {
        let mut s = seed | 1;
        let mut out = vec![0.0; n * dims];
        for i in 0..n * dims {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let step = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            out[i] = if i >= dims {
                out[i - dims] + step
            } else {
                step
            };
        }
        out
    }

    #[test]
    fn equals_the_textbook_recurrence_bit_for_bit() {
        let mut seed = 1;
        for dims in [1usize, 2, 3, 5, 8, 13, 60] {
            for (n, m) in [(2, 2), (3, 5), (17, 40), (130, 150), (300, 257), (40, 17)] {
                for max_step in [2usize, 3, 5, 8] {
                    if n - 1 > max_step * (m - 1) || m - 1 > max_step * (n - 1) {
                        continue;
                    }
                    seed += 1;
                    let (a, b) = (walk(n, dims, seed), walk(m, dims, seed + 1000));
                    for lambda in [0.0, 0.3] {
                        let fast = dtw(&a, &b, dims, lambda, max_step).unwrap();
                        let slow = textbook(&a, &b, dims, lambda, max_step);
                        assert_eq!(
                            fast.cost.to_bits(),
                            slow.cost.to_bits(),
                            "{dims}-D {n}x{m} step {max_step} λ {lambda}"
                        );
                        assert_eq!(fast.path, slow.path, "{dims}-D {n}x{m} step {max_step}");
                        if isa() != Isa::Portable {
                            let mut back = vec![0u8; n * m.div_ceil(2)];
                            let grid = Grid {
                                a: &a,
                                b: &b,
                                dims,
                                lambda,
                                max_step,
                                n,
                                m,
                                du: 1.0 / (n - 1) as f64,
                                dv: 1.0 / (m - 1) as f64,
                                soa: None,
                            };
                            let portable = fill(&grid, Isa::Portable, &mut back);
                            if dims < 8 {
                                assert_eq!(portable.to_bits(), slow.cost.to_bits());
                            }
                        }
                    }
                }
            }
        }
    }
}
