//! The large morph the speed targets are stated for: 7 prototypes of 30 s at 120 Hz with 41
//! points, cut into 20 primitives (cuts jittered per prototype). Each coordinate is a sum of
//! three sines with its own amplitudes and phases: a workload, not a human movement (the
//! benchmarks and the editor's `HSTMM_MEASURE_DRAG` run use it).

use super::Built;
use crate::motion::{Motion, MotionError};

/// Names of the 20 primitives.
const NAMES: [&str; 20] = [
    "A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L", "M", "N", "O", "P", "Q", "R", "S",
    "T",
];

/// One smooth 41-point prototype of `frames` frames.
fn prototype(seed: u64, frames: usize, fps: f64) -> Result<Motion, MotionError> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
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
                    + 0.05 * k[2] * (4.3 * t + k[5]).sin()
                    + 1.0,
            );
        }
    }
    let names = (0..41).map(|i| format!("M{i}")).collect();
    Motion::new(format!("large_p{seed}"), fps, names, pos, None)
}

/// The 7 prototypes with their 20 cuts each.
pub fn large_morph() -> Result<Vec<Built>, MotionError> {
    let fps = 120.0;
    let frames = 3600;
    (0..7u64)
        .map(|p| {
            let mut bounds: Vec<usize> = (0..=20).map(|l| l * (frames - 1) / 20).collect();
            for b in bounds.iter_mut().skip(1).take(19) {
                *b = (*b as i64 + ((p as i64 * 7 + *b as i64) % 21) - 10) as usize;
            }
            Ok(Built {
                motion: prototype(p, frames, fps)?,
                cuts: bounds.windows(2).map(|w| (w[0], w[1])).collect(),
                names: NAMES.to_vec(),
            })
        })
        .collect()
}
