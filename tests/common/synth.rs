//! Synthetic movement sequences with known primitives: minimum-jerk moves through via points,
//! with random durations, time warps, amplitude changes, pauses and sensor noise.

use hstmm::Motion;

/// Deterministic random numbers (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.next_f64().max(1e-300), self.next_f64());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// One primitive: displacements of the hand between via points, and each move's share of time.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub moves: Vec<([f64; 3], f64)>,
    pub duration_s: f64,
}

/// `count` distinct primitives of 2-4 moves of 12-35 cm each.
pub fn library(count: usize, seed: u64) -> Vec<Primitive> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let n = 2 + (rng.next_f64() * 3.0) as usize;
            let moves = (0..n)
                .map(|_| {
                    // A reaching move of 12-35 cm in a random direction.
                    let (az, el) = (rng.range(0.0, std::f64::consts::TAU), rng.range(-0.6, 0.6));
                    let len = rng.range(0.12, 0.35);
                    let d = [
                        len * el.cos() * az.cos(),
                        len * el.cos() * az.sin(),
                        len * el.sin(),
                    ];
                    (d, rng.range(0.7, 1.3))
                })
                .collect();
            Primitive {
                moves,
                duration_s: rng.range(0.8, 1.6),
            }
        })
        .collect()
}

/// How to perform a sequence.
#[derive(Clone, Copy, Debug)]
pub struct Performance {
    pub duration_jitter: f64,
    pub warp: f64,
    pub amplitude_jitter: f64,
    pub max_pause_s: f64,
    pub noise_m: f64,
    /// Each coordinate's amplitude changed by its own factor in 1 ± this, per primitive.
    pub axis_amplitude_jitter: f64,
    /// Each coordinate of a move starts up to this share of the move later than the first and
    /// arrives up to this share earlier than the last, on its own: the coordinates reach their
    /// via points at different moments.
    pub axis_desync: f64,
    /// A slow sway of the hand (per coordinate, 0.4-1.2 Hz, this amplitude in metres), so that
    /// it never holds still in the pauses.
    pub sway_m: f64,
}

pub const CLEAN: Performance = Performance {
    duration_jitter: 0.0,
    warp: 0.0,
    amplitude_jitter: 0.0,
    max_pause_s: 0.0,
    noise_m: 0.0002,
    axis_amplitude_jitter: 0.0,
    axis_desync: 0.0,
    sway_m: 0.0,
};

/// Another performer: durations ±20 %, each move's timing and velocity profile warped ±15 %,
/// amplitudes ±10 %, pauses up to 0.3 s, 0.5 mm noise.
pub const SLOPPY: Performance = Performance {
    duration_jitter: 0.2,
    warp: 0.15,
    amplitude_jitter: 0.1,
    max_pause_s: 0.3,
    noise_m: 0.0005,
    axis_amplitude_jitter: 0.0,
    axis_desync: 0.0,
    sway_m: 0.0,
};

/// [`SLOPPY`] with the three ways of issue 38 in which held-out performances were sloppier: in
/// the pauses the hand sways by about 2 mm, each coordinate's amplitude changes by its own
/// ±12 %, and the coordinates of a move reach their via points at different moments (each up
/// to a quarter of the move late to start and early to arrive).
pub const SLOPPIER: Performance = Performance {
    axis_amplitude_jitter: 0.12,
    axis_desync: 0.25,
    sway_m: 0.002,
    ..SLOPPY
};

/// A harsher performer (for measuring, not asserting): ±30 %, ±25 %, ±20 %, 0.4 s, 1 mm.
pub const HARSH: Performance = Performance {
    duration_jitter: 0.3,
    warp: 0.25,
    amplitude_jitter: 0.2,
    max_pause_s: 0.4,
    noise_m: 0.001,
    axis_amplitude_jitter: 0.0,
    axis_desync: 0.0,
    sway_m: 0.0,
};

/// The performed sequence: a motion with points `hand` and `shoulder` (fixed) and, per primitive,
/// its true (start, end) frames and the pause (in frames) that precedes it.
pub struct Performed {
    pub motion: Motion,
    pub cuts: Vec<(usize, usize)>,
    pub pauses_before: Vec<usize>,
}

fn min_jerk(s: f64) -> f64 {
    10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)
}

pub fn perform(
    prims: &[Primitive],
    order: &[usize],
    fps: f64,
    how: Performance,
    seed: u64,
) -> Performed {
    let mut rng = Rng(seed);
    let mut pos = [0.0, 1.2, 0.3];
    let mut hand: Vec<[f64; 3]> = vec![pos];
    let mut cuts = Vec::new();
    let mut pauses = Vec::new();
    let rest = |hand: &mut Vec<[f64; 3]>, frames: usize, pos: [f64; 3]| {
        for _ in 0..frames {
            hand.push(pos);
        }
    };
    rest(&mut hand, (0.3 * fps) as usize, pos);
    for (k, &l) in order.iter().enumerate() {
        let p = &prims[l];
        let pause = if k == 0 {
            0
        } else {
            (rng.range(0.0, how.max_pause_s) * fps) as usize
        };
        rest(&mut hand, pause, pos);
        pauses.push(pause);
        let start = hand.len() - 1;
        let duration = p.duration_s * (1.0 + rng.range(-how.duration_jitter, how.duration_jitter));
        let amp = 1.0 + rng.range(-how.amplitude_jitter, how.amplitude_jitter);
        // Random numbers only for the properties a performance has, so that the other sets
        // stay as they were.
        let axis_amp = if how.axis_amplitude_jitter > 0.0 {
            [0; 3].map(|_| 1.0 + rng.range(-how.axis_amplitude_jitter, how.axis_amplitude_jitter))
        } else {
            [1.0; 3]
        };
        let total_share: f64 = p.moves.iter().map(|m| m.1).sum();
        for (d, share) in &p.moves {
            let warp = 1.0 + rng.range(-how.warp, how.warp);
            let frames = ((duration * share / total_share * warp * fps).round() as usize).max(4);
            let from = pos;
            let to = [0, 1, 2].map(|c| from[c] + amp * axis_amp[c] * d[c]);
            // A warped minimum-jerk profile: s -> s^g keeps the move's ends and reshapes it.
            let g = 1.0 + rng.range(-how.warp, how.warp);
            // Each coordinate's own window of the move.
            // The first to start starts with the move and the last to arrive ends it, so the
            // move's (and the primitive's) true ends are where the hand starts and stops.
            let windows = if how.axis_desync > 0.0 {
                let mut w = [0; 3].map(|_| {
                    (
                        rng.range(0.0, how.axis_desync),
                        1.0 - rng.range(0.0, how.axis_desync),
                    )
                });
                let first = w.iter().map(|x| x.0).fold(f64::MAX, f64::min);
                let last = w.iter().map(|x| x.1).fold(f64::MIN, f64::max);
                for x in &mut w {
                    *x = (x.0 - first, x.1 + 1.0 - last);
                }
                w
            } else {
                [(0.0, 1.0); 3]
            };
            for i in 1..=frames {
                let x = i as f64 / frames as f64;
                hand.push([0, 1, 2].map(|c| {
                    let (a, b) = windows[c];
                    let s = min_jerk(((x - a) / (b - a)).clamp(0.0, 1.0).powf(g));
                    from[c] + s * (to[c] - from[c])
                }));
            }
            pos = to;
        }
        cuts.push((start, hand.len() - 1));
    }
    rest(&mut hand, (0.3 * fps) as usize, pos);
    if how.sway_m > 0.0 {
        let waves = [0; 3].map(|_| {
            (
                rng.range(0.4, 1.2) * std::f64::consts::TAU,
                rng.range(0.0, std::f64::consts::TAU),
            )
        });
        for (f, h) in hand.iter_mut().enumerate() {
            let t = f as f64 / fps;
            for c in 0..3 {
                h[c] += how.sway_m * (waves[c].0 * t + waves[c].1).sin();
            }
        }
    }
    let mut positions = Vec::with_capacity(hand.len() * 6);
    for h in &hand {
        for c in 0..3 {
            positions.push(h[c] + how.noise_m * rng.normal());
        }
        positions.extend([0.0, 1.4, 0.0].map(|v| v + how.noise_m * rng.normal()));
    }
    let motion = Motion::new(
        "synthetic",
        fps,
        vec!["hand".into(), "shoulder".into()],
        positions,
        None,
    )
    .unwrap();
    Performed {
        motion,
        cuts,
        pauses_before: pauses,
    }
}

/// A long recording of several performances (and other movements) with known primitives.
pub struct Session {
    pub motion: Motion,
    /// Per performance, its primitives' true (start, end) frames in the session.
    pub cuts: Vec<Vec<(usize, usize)>>,
    /// Per performance, the pause before each primitive (as [`Performed::pauses_before`]).
    pub pauses_before: Vec<Vec<usize>>,
}

/// `performances` one after another, with `others` (movements that are not the template's)
/// between them in turn, one before every `other_every`-th performance (0: none): before each
/// piece a rest of `rest_s` seconds (drawn in that range) and a 0.8 s return of the hand to
/// where the piece starts. The hand is point 0 and the shoulder point 1, as [`perform`] makes
/// them.
pub fn session(
    performances: &[Performed],
    others: &[Performed],
    other_every: usize,
    rest_s: (f64, f64),
    seed: u64,
) -> Session {
    let mut rng = Rng(seed);
    let fps = performances[0].motion.fps();
    let mut positions: Vec<f64> = Vec::new();
    let mut cuts = Vec::new();
    let mut pauses_before = Vec::new();
    let mut hand = [0.0, 1.2, 0.3];
    let mut other = others.iter().cycle();
    let mut piece = |p: &Performed, positions: &mut Vec<f64>, hand: &mut [f64; 3]| -> usize {
        let m = &p.motion;
        let start = [0, 1, 2].map(|c| m.frame(0)[c]);
        let rest = (rng.range(rest_s.0, rest_s.1) * fps) as usize;
        let back = (0.8 * fps) as usize;
        for i in 0..rest + back {
            let s = min_jerk((i.saturating_sub(rest) as f64 / back as f64).min(1.0));
            positions.extend([0, 1, 2].map(|c| hand[c] + s * (start[c] - hand[c])));
            positions.extend([0.0, 1.4, 0.0]);
        }
        let offset = positions.len() / 6;
        positions.extend_from_slice(m.positions_m());
        let last = m.frame(m.frame_count() - 1);
        *hand = [last[0], last[1], last[2]];
        offset
    };
    for (k, p) in performances.iter().enumerate() {
        if other_every > 0 && k % other_every == 0 {
            if let Some(o) = other.next() {
                piece(o, &mut positions, &mut hand);
            }
        }
        let offset = piece(p, &mut positions, &mut hand);
        cuts.push(
            p.cuts
                .iter()
                .map(|&(s, e)| (s + offset, e + offset))
                .collect(),
        );
        pauses_before.push(p.pauses_before.clone());
    }
    for _ in 0..(rest_s.1 * fps) as usize {
        positions.extend(hand);
        positions.extend([0.0, 1.4, 0.0]);
    }
    let motion = Motion::new(
        "session",
        fps,
        vec!["hand".into(), "shoulder".into()],
        positions,
        None,
    )
    .unwrap();
    Session {
        motion,
        cuts,
        pauses_before,
    }
}
