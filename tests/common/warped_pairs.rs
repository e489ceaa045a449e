//! Pairs of prototypes with a known in-between (eq. 6's λ): both follow one smooth path of two
//! points along their own monotone time warp, each with its own low-frequency spatial deviation
//! (zero at the ends, so start and end points agree), over different durations. The true morph
//! with weight w for the first prototype traces the path at parameter φ with the deviations
//! mixed w : 1 − w, at normalised time w·a⁻¹(φ) + (1 − w)·b⁻¹(φ), over the output's frames.
//! Shared by `tests/lambda.rs` and `examples/lambda_sweep.rs`.
#![allow(dead_code)]

use hstmm::Motion;

/// The common path, φ ∈ [0, 1] → two points (metres).
pub fn path(phi: f64) -> [f64; 6] {
    let a = std::f64::consts::TAU * phi;
    [
        0.3 * a.sin(),
        1.0 + 0.2 * (2.0 * a).cos(),
        0.1 * phi,
        0.5 * phi,
        1.4 + 0.05 * a.sin(),
        -0.2 * (1.5 * a).sin(),
    ]
}

/// Small deterministic random numbers (xorshift) in [-1, 1).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// One prototype: its time warp φ = t + a sin(πt) + c sin(2πt) (monotone for |a|π + 2|c|π < 1)
/// and its deviation Σ_k A_{k,c} sin(kπφ), k = 1..3 (up to about a tenth of the path's range).
#[derive(Debug, Clone)]
pub struct Performer {
    warp_a: f64,
    warp_c: f64,
    deviation: [[f64; 6]; 3],
    pub duration_s: f64,
}

impl Performer {
    fn random(noise: &mut Noise, duration_s: f64) -> Self {
        let mut deviation = [[0.0; 6]; 3];
        for (k, row) in deviation.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v = 0.08 * noise.next() / (k + 1) as f64;
            }
        }
        Self {
            warp_a: 0.2 * noise.next(),
            warp_c: 0.04 * noise.next(),
            deviation,
            duration_s,
        }
    }

    fn warp(&self, t: f64) -> f64 {
        use std::f64::consts::PI;
        t + self.warp_a * (PI * t).sin() + self.warp_c * (2.0 * PI * t).sin()
    }

    fn unwarp(&self, phi: f64) -> f64 {
        invert(|t| self.warp(t), phi)
    }

    fn deviation_at(&self, phi: f64) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (k, row) in self.deviation.iter().enumerate() {
            let s = ((k + 1) as f64 * std::f64::consts::PI * phi).sin();
            for (o, a) in out.iter_mut().zip(row) {
                *o += a * s;
            }
        }
        out
    }

    /// Where the performer is at the path's parameter φ.
    fn at(&self, phi: f64) -> [f64; 6] {
        let mut p = path(phi);
        for (v, d) in p.iter_mut().zip(self.deviation_at(phi)) {
            *v += d;
        }
        p
    }

    /// The performance at `fps`, its positions multiplied by `scale` (a unit or a size).
    pub fn motion(&self, fps: f64, scale: f64) -> Motion {
        let frames = (self.duration_s * fps).round() as usize + 1;
        let mut positions = Vec::with_capacity(frames * 6);
        for f in 0..frames {
            let phi = self.warp(f as f64 / (frames - 1) as f64);
            positions.extend(self.at(phi).iter().map(|v| v * scale));
        }
        Motion::new("warped", fps, vec!["a".into(), "b".into()], positions, None)
            .expect("generated motion is valid")
    }
}

/// x in [0, 1] with `f(x) = y`, for an increasing `f` (bisection).
pub fn invert(f: impl Fn(f64) -> f64, y: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < y {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// The two kinds of pair no single λ of eq. 6 used to serve (issue 38).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Local tempo differs by up to 3:1 between the two (warps of opposite sign, |a|π = 0.5),
    /// their spatial deviations small (2 % of the path's amplitude).
    Tempo,
    /// Spatial styles about half the movement's amplitude (each coordinate's deviation up to
    /// half its own amplitude), their tempos alike within 1.3:1.
    Style,
}

/// Each coordinate's amplitude along [`path`]: half its range.
fn amplitudes() -> [f64; 6] {
    let mut lo = [f64::MAX; 6];
    let mut hi = [f64::MIN; 6];
    for k in 0..=200 {
        for (c, v) in path(k as f64 / 200.0).into_iter().enumerate() {
            lo[c] = lo[c].min(v);
            hi[c] = hi[c].max(v);
        }
    }
    std::array::from_fn(|c| 0.5 * (hi[c] - lo[c]))
}

/// Two performers of one path of `kind`, from `seed`.
pub fn pair_of(kind: Kind, seed: u64) -> [Performer; 2] {
    let mut noise = Noise(0x51ed_27a3_c0ff_ee01 ^ seed.wrapping_mul(0x2545_f491_4f6c_dd1d) | 1);
    let first = 2.0 + 0.5 * noise.next();
    let second = first * (1.0 + 0.25 * noise.next());
    let amplitude = amplitudes();
    let mut performer = |duration_s: f64, sign: f64| {
        let (deviation_share, warp_a) = match kind {
            // (1 + aπ) / (1 − aπ) = 3 where the two warps' rates differ most.
            Kind::Tempo => (0.02, sign * 0.5 / std::f64::consts::PI),
            Kind::Style => (0.5, 0.04 * noise.next()),
        };
        let mut deviation = [[0.0; 6]; 3];
        for (k, row) in deviation.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                // Σ_k over three harmonics: the first, of 75-100 % of the share and either
                // sign, carries most of it.
                let n = noise.next();
                let size = if k == 0 {
                    n.signum() * (0.75 + 0.25 * n.abs())
                } else {
                    n
                };
                *v = deviation_share * amplitude[c] * size / (k + 1) as f64;
            }
        }
        Performer {
            warp_a,
            warp_c: 0.02 * noise.next(),
            deviation,
            duration_s,
        }
    };
    [performer(first, 1.0), performer(second, -1.0)]
}

/// Two performers of one path, from `seed`.
pub fn pair(seed: u64) -> [Performer; 2] {
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15 ^ seed.wrapping_mul(0x2545_f491_4f6c_dd1d) | 1);
    let first = 2.0 + 0.5 * noise.next();
    let second = first * (1.0 + 0.25 * noise.next());
    [
        Performer::random(&mut noise, first),
        Performer::random(&mut noise, second),
    ]
}

/// The true morph of `pair` with weight `w` for the first, on `frames` frames (unit scale).
pub fn truth(pair: &[Performer; 2], w: f64, frames: usize) -> Vec<f64> {
    let time_of = |phi: f64| w * pair[0].unwarp(phi) + (1.0 - w) * pair[1].unwarp(phi);
    let mut out = Vec::with_capacity(frames * 6);
    for f in 0..frames {
        let t = f as f64 / (frames - 1).max(1) as f64;
        let phi = invert(time_of, t);
        let (a, b) = (pair[0].at(phi), pair[1].at(phi));
        out.extend((0..6).map(|c| w * a[c] + (1.0 - w) * b[c]));
    }
    out
}

/// The largest range of any coordinate of `positions` (6 per frame).
pub fn range(positions: &[f64]) -> f64 {
    (0..6)
        .map(|c| {
            let v = positions.iter().skip(c).step_by(6);
            let max = v.clone().cloned().fold(f64::MIN, f64::max);
            let min = v.cloned().fold(f64::MAX, f64::min);
            max - min
        })
        .fold(0.0, f64::max)
}

/// RMS distance of two equally long position lists.
pub fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}
