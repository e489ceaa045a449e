//! Gait events: where every cycle of a walk or a run starts. A cycle starts when the left foot
//! reaches furthest ahead of the root along the way the body travels (about its touchdown: the
//! heel strike of a walk forwards, the toe strike of a walk backwards, the leading foot's reach
//! of a side step), the way it faces when it walks on the spot. The event needs no floor, no
//! contact thresholds and no names beyond the legs', so it holds at any rate, in any unit and for
//! sloppy feet; it is the same event in every prototype, so cycle k of each is the same step.
//!
//! A motion counts as cyclic when that reach rises and falls with a clear period (0.4-3 s), the
//! two feet alternate (their reaches are in anti-phase, as in walks and runs, not hops), the
//! feet step out by at least a tenth of the figure's height, and the take holds at least two
//! whole cycles of regular length.

use serde::Serialize;

use crate::motion::Motion;

/// Shortest and longest gait cycle looked for, seconds.
const MIN_PERIOD_S: f64 = 0.4;
const MAX_PERIOD_S: f64 = 3.0;
/// The normalised autocorrelation of the reach at the period must reach this.
const MIN_PERIODICITY: f64 = 0.4;
/// The feet alternate: the correlation of the two reaches must be below this.
const MAX_FEET_CORRELATION: f64 = -0.2;
/// The feet step out at least this fraction of the figure's height (the reach's spread, 10th
/// to 90th percentile).
const MIN_REACH: f64 = 0.1;
/// A root slower than this (figure heights per second) is not travelling: the reach is taken
/// along the way the body faces.
const MIN_TRAVEL_SPEED: f64 = 0.1;
/// The window over which the way of travel is taken, seconds.
const TRAVEL_WINDOW_S: f64 = 1.0;
/// Cycles of regular length last between these fractions of the median cycle.
const REGULAR: (f64, f64) = (0.6, 1.6);
/// A cycle must hold at least this many frames.
const MIN_CYCLE_FRAMES: usize = 4;
/// Over a cycle, a root that moves (more than a tenth of the figure's height) goes on its way:
/// its displacement is at least this fraction of its path (steps to and fro, as in a fighting
/// stance, are no gait).
const MIN_STEADINESS: f64 = 0.6;

/// The cycles of one cyclic motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaitCycles {
    /// Frames where the left foot reaches furthest ahead (each cycle's start), increasing; at
    /// least three.
    pub touchdowns: Vec<usize>,
    /// The foot the events are taken from (its ankle's name).
    pub foot: String,
    /// The median cycle, seconds.
    pub period_s: f64,
}

impl GaitCycles {
    /// Whole cycles (touchdown to touchdown).
    pub fn count(&self) -> usize {
        self.touchdowns.len().saturating_sub(1)
    }

    /// Cycle `k` as inclusive frames.
    pub fn cycle(&self, k: usize) -> (usize, usize) {
        (self.touchdowns[k], self.touchdowns[k + 1])
    }
}

/// Why a motion is not taken as cyclic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotCyclic {
    #[error("{motion}: no two legs (hip, knee and ankle) to take steps from")]
    NoLegs { motion: String },
    #[error("{motion}: no root to measure the feet's reach from")]
    NoRoot { motion: String },
    #[error("{motion}: {frames} frames are too short to hold two cycles")]
    TooShort { motion: String, frames: usize },
    #[error("{motion}: the feet hardly step out ({reach_m:.3} m, less than {min_m:.3} m)")]
    NoSteps {
        motion: String,
        reach_m: f64,
        min_m: f64,
    },
    #[error("{motion}: the feet's reach has no period of 0.4-3 s (best periodicity {periodicity:.2} < {MIN_PERIODICITY})")]
    NoPeriod { motion: String, periodicity: f64 },
    #[error("{motion}: the feet do not alternate (correlation of their reaches {correlation:.2})")]
    NotAlternating { motion: String, correlation: f64 },
    #[error("{motion}: {cycles} whole cycles of regular length, two are needed")]
    TooFewCycles { motion: String, cycles: usize },
    #[error("{motion}: over cycle {cycle} the root goes {displacement_m:.2} m along a path of {path_m:.2} m: steps to and fro, not a gait")]
    ToAndFro {
        motion: String,
        cycle: usize,
        displacement_m: f64,
        path_m: f64,
    },
    #[error("{motion}: cycle {cycle} lasts {duration_s:.2} s, the median {median_s:.2} s: not a steady gait")]
    Irregular {
        motion: String,
        cycle: usize,
        duration_s: f64,
        median_s: f64,
    },
}

/// The two legs, left first: the leg whose hip lies on the left of the body's side pair (else
/// by name, else as found).
fn left_then_right_legs<'a>(
    m: &Motion,
    legs: &'a [crate::contacts::Leg],
) -> Option<(&'a crate::contacts::Leg, &'a crate::contacts::Leg)> {
    let [a, b] = legs.get(..2)? else {
        return None;
    };
    let side = crate::align::side_pair(m);
    let leftness = |leg: &crate::contacts::Leg| -> f64 {
        let Some((l, r)) = side else {
            let n = leg.name.to_ascii_lowercase();
            return if n.ends_with("_l") || n.starts_with('l') || n.contains("left") {
                1.0
            } else {
                -1.0
            };
        };
        (0..m.frame_count())
            .step_by((m.frame_count() / 32).max(1))
            .filter_map(|f| {
                let (h, pl, pr) = (
                    m.position(f, leg.hip)?,
                    m.position(f, l)?,
                    m.position(f, r)?,
                );
                let d = |p: [f64; 3], q: [f64; 3]| {
                    (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt()
                };
                Some(d(h, pr) - d(h, pl))
            })
            .sum()
    };
    if leftness(a) >= leftness(b) {
        Some((a, b))
    } else {
        Some((b, a))
    }
}

/// The two legs' ankles, left first, and the left one's name.
fn left_then_right(m: &Motion, legs: &[crate::contacts::Leg]) -> Option<(usize, usize, String)> {
    let (l, r) = left_then_right_legs(m, legs)?;
    Some((l.ankle, r.ankle, l.name.clone()))
}

/// Per frame, the horizontal unit vector the reach is measured along: the root's way of travel
/// over [`TRAVEL_WINDOW_S`], or the way the body faces where the root hardly moves.
fn forward_track(m: &Motion, root: &[[f64; 2]], size_m: f64) -> Vec<[f64; 2]> {
    let n = root.len();
    let half = ((0.5 * TRAVEL_WINDOW_S * m.fps()).round() as usize).max(1);
    let facing = crate::align::heading_track(m);
    (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(half), (f + half).min(n - 1));
            let d = [root[b][0] - root[a][0], root[b][1] - root[a][1]];
            let length = d[0].hypot(d[1]);
            let speed = length * m.fps() / (b - a).max(1) as f64;
            if speed >= MIN_TRAVEL_SPEED * size_m {
                return [d[0] / length, d[1] / length];
            }
            // The way it faces: up × (left → right), on the floor (see `align::heading`).
            let h = facing
                .as_ref()
                .and_then(|t| t.get(f))
                .copied()
                .unwrap_or(0.0);
            let right = crate::align::with_ground(m.up_axis, [0.0; 3], [h.cos(), h.sin()]);
            let up = crate::motion::UpAxis::vector(m.up_axis);
            let ahead = up.cross(glam::DVec3::from_array(right)).to_array();
            let g = crate::align::ground(m.up_axis, ahead);
            let l = g[0].hypot(g[1]).max(1e-12);
            [g[0] / l, g[1] / l]
        })
        .collect()
}

/// Normalised autocorrelation of `x` (mean removed) at `lag`.
fn autocorrelation(x: &[f64], lag: usize) -> f64 {
    let n = x.len();
    if lag >= n {
        return 0.0;
    }
    let (mut num, mut a2, mut b2) = (0.0, 0.0, 0.0);
    for i in 0..n - lag {
        num += x[i] * x[i + lag];
        a2 += x[i] * x[i];
        b2 += x[i + lag] * x[i + lag];
    }
    num / (a2 * b2).sqrt().max(1e-300)
}

fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// How far each foot reaches ahead of the root along the way the body travels, per frame
/// (metres, gaps bridged), and what they were taken from.
pub(crate) struct Reaches {
    pub left: Vec<f64>,
    pub right: Vec<f64>,
    /// The left ankle's name.
    pub foot: String,
    /// The root on the floor in every frame.
    pub root: Vec<[f64; 2]>,
    /// The figure's height, metres.
    pub size_m: f64,
}

/// The feet's reaches of `m`.
pub(crate) fn reaches(m: &Motion) -> Result<Reaches, NotCyclic> {
    let motion = m.name.clone();
    let n = m.frame_count();
    let legs = crate::contacts::legs(m);
    let (left, right, foot) = left_then_right(m, &legs).ok_or(NotCyclic::NoLegs {
        motion: motion.clone(),
    })?;
    // A marker capture loses its pelvis markers now and then: the root is bridged over its
    // gaps as the feet's reaches are (below), and only a take that never has one has no root.
    let root = crate::align::bridged_root_path(m).ok_or(NotCyclic::NoRoot {
        motion: motion.clone(),
    })?;
    if n < 2 {
        return Err(NotCyclic::TooShort { motion, frames: n });
    }
    let size_m = crate::align::figure_height(m);
    let forward = forward_track(m, &root, size_m);
    let reach = |p: usize| -> Vec<f64> {
        let values: Vec<f64> = (0..n)
            .map(|f| {
                m.position(f, p).map_or(f64::NAN, |x| {
                    let g = crate::align::ground(m.up_axis, x);
                    (g[0] - root[f][0]) * forward[f][0] + (g[1] - root[f][1]) * forward[f][1]
                })
            })
            .collect();
        let present: Vec<bool> = values.iter().map(|v| v.is_finite()).collect();
        crate::signal::bridge_gaps(&values, &present).unwrap_or(values)
    };
    let (l, r) = (reach(left), reach(right));
    if l.iter().chain(&r).any(|v| !v.is_finite()) {
        return Err(NotCyclic::NoLegs { motion });
    }
    Ok(Reaches {
        left: l,
        right: r,
        foot,
        root,
        size_m,
    })
}

/// The cycles of `m`, or why it is not cyclic.
pub fn gait_cycles(m: &Motion) -> Result<GaitCycles, NotCyclic> {
    let motion = m.name.clone();
    let n = m.frame_count();
    let fps = m.fps();
    let min_period = ((MIN_PERIOD_S * fps).round() as usize).max(2);
    if n < 2 * min_period + 1 {
        return Err(NotCyclic::TooShort { motion, frames: n });
    }
    let Reaches {
        left: mut l,
        right: mut r,
        foot,
        root,
        size_m,
    } = reaches(m)?;
    let spread = percentile(&l, 0.9) - percentile(&l, 0.1);
    if spread < MIN_REACH * size_m {
        return Err(NotCyclic::NoSteps {
            motion,
            reach_m: spread,
            min_m: MIN_REACH * size_m,
        });
    }
    for x in [&mut l, &mut r] {
        let mean = x.iter().sum::<f64>() / n as f64;
        x.iter_mut().for_each(|v| *v -= mean);
    }
    // The period: the first clear peak of the reach's autocorrelation.
    let max_period = ((MAX_PERIOD_S * fps).round() as usize).min(n / 2);
    let by_lag: Vec<f64> = (0..=max_period + 1)
        .map(|lag| autocorrelation(&l, lag))
        .collect();
    let peak = (min_period..=max_period.max(min_period))
        .filter(|&k| k + 1 < by_lag.len())
        .find(|&k| {
            by_lag[k] >= by_lag[k - 1] && by_lag[k] >= by_lag[k + 1] && by_lag[k] >= MIN_PERIODICITY
        });
    let Some(period) = peak else {
        let periodicity = (min_period..by_lag.len().saturating_sub(1))
            .filter(|&k| by_lag[k] >= by_lag[k - 1] && by_lag[k] >= by_lag[k + 1])
            .map(|k| by_lag[k])
            .fold(0.0, f64::max);
        return Err(NotCyclic::NoPeriod {
            motion,
            periodicity,
        });
    };
    let correlation = l.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>()
        / (l.iter().map(|a| a * a).sum::<f64>() * r.iter().map(|b| b * b).sum::<f64>())
            .sqrt()
            .max(1e-300);
    if correlation > MAX_FEET_CORRELATION {
        return Err(NotCyclic::NotAlternating {
            motion,
            correlation,
        });
    }
    // Touchdowns: the highest reach within a third of a period on either side, clearly ahead.
    let window = (period / 3).max(1);
    let high = percentile(&l, 0.5) + 0.25 * spread;
    let mut touchdowns: Vec<usize> = Vec::new();
    for f in 0..n {
        let (a, b) = (f.saturating_sub(window), (f + window).min(n - 1));
        let is_peak = l[f] >= high
            && (a..=b).all(|g| l[g] < l[f] || (l[g] == l[f] && g >= f))
            // Not at the take's first or last frame: the reach may still be rising there.
            && f > 0
            && f + 1 < n;
        if is_peak {
            touchdowns.push(f);
        }
    }
    let durations: Vec<usize> = touchdowns.windows(2).map(|w| w[1] - w[0]).collect();
    if durations.len() < 2 {
        return Err(NotCyclic::TooFewCycles {
            motion,
            cycles: durations.len(),
        });
    }
    let mut sorted = durations.clone();
    sorted.sort_unstable();
    let median = sorted[sorted.len() / 2] as f64;
    for (cycle, &d) in durations.iter().enumerate() {
        let ratio = d as f64 / median;
        if !(REGULAR.0..=REGULAR.1).contains(&ratio) || d < MIN_CYCLE_FRAMES {
            return Err(NotCyclic::Irregular {
                motion,
                cycle,
                duration_s: d as f64 / fps,
                median_s: median / fps,
            });
        }
    }
    for (cycle, w) in touchdowns.windows(2).enumerate() {
        let path_m: f64 = (w[0]..w[1])
            .map(|f| (root[f + 1][0] - root[f][0]).hypot(root[f + 1][1] - root[f][1]))
            .sum();
        let displacement_m = (root[w[1]][0] - root[w[0]][0]).hypot(root[w[1]][1] - root[w[0]][1]);
        if path_m > MIN_REACH * size_m && displacement_m < MIN_STEADINESS * path_m {
            return Err(NotCyclic::ToAndFro {
                motion,
                cycle,
                displacement_m,
                path_m,
            });
        }
    }
    Ok(GaitCycles {
        touchdowns,
        foot,
        period_s: median / fps,
    })
}
