//! Segmentation by correspondence (section 2.2's task with section 2.3's time alignment, on
//! whole trajectories).
//!
//! Eqs. 1-4 place each primitive from a handful of key features, which a style change (other
//! amplitudes, a hesitation, a missing reversal) can move. Here every template's whole
//! trajectory is aligned with the sequence, all primitives in one dynamic programme ("level
//! building" of connected-word recognition):
//!
//! - a sample is κ's position centred on its recording's mean and divided by the recording's
//!   spread, and κ's velocity divided by the recording's RMS speed: invariant to the figure's
//!   size, to a style's overall amplitude and speed, and keeping which limb moved which way
//!   (a left-hand wave and a right-hand wave differ);
//! - each sequence sample costs the distance to the template sample it is aligned with, so
//!   every segmentation is scored jointly by one sum over the sequence: one badly matching
//!   primitive cannot move its neighbours unless that makes the whole sum smaller;
//! - each normalised coordinate saturates ([`saturate`]): a pose or a speed far from the
//!   recording's usual ones (a hand held high through a whole wave, a wave three times as
//!   vigorous) counts about as much as one a little outside them, so a style's exaggeration of
//!   one movement does not outweigh the shape the movement shares with the template;
//! - samples are compared by the sum of absolute differences ([`distance`]), so a point a
//!   style holds elsewhere (a bent back, a raised elbow) weighs no more than its share;
//! - a template may run up to [`RefineParams::max_speedup`] times as fast as performed or be
//!   held (each skipped or held sample costs [`RefineParams::warp_penalty`] more): a style
//!   may hurry through or leave out a part of a movement (a shorter hold, a smaller wind-up)
//!   as well as dwell on one; holding its first or last sample costs nothing extra, so a
//!   pause before or after a primitive is absorbed;
//! - a template that repeats a movement (a walk's steps, a wave) may loop back one period at
//!   that cost, or skip one forward at the cost of the samples it skips, as running faster
//!   would ([`super::cycle`]): a style changes how many cycles are performed, not only how
//!   fast, but dropping cycles is no cheaper way to squeeze a template into a few samples;
//! - several templates (other examples, other styles) may stand for one primitive: the best
//!   matching one is used where it matches best; at the full rate one learned from the batch
//!   costs [`RefineParams::learned_surcharge`] more per sample than one cut by hand;
//! - sequence samples outside every primitive cost [`RefineParams::unexplained_cost`] each;
//! - the programme runs over the whole sequence at a coarse rate
//!   ([`RefineParams::coarse_rate_hz`], or finer so that the shortest template keeps eight
//!   samples); then each template is mapped onto the pose and amplitude of the samples placed
//!   in its primitive ([`super::adapt`], [`RefineParams::adapt`]) and the coarse programme
//!   runs again, near there; so it does from the placement positions alone give and, for a
//!   few rounds, from the placements its least confident boundaries' alternatives give
//!   (below), each with the templates mapped onto it, and the least total cost wins
//!   ([`super::placement`]); then at [`RefineParams::rate_hz`], with the templates mapped onto that
//!   coarse placement, each primitive searched within [`RefineParams::band`] template
//!   durations of it.
//!
//! The same programme run backwards gives, for every boundary and every sequence sample, the
//! least total cost of a segmentation with the boundary's first primitive ending there, and
//! where that segmentation has the one stop moving and the next start: a boundary (the middle
//! of any pause between the two, [`super::boundary_frame`]) has as confidence how much more
//! the best segmentation that puts it elsewhere (further than 5 % of its primitives'
//! durations and outside the rest it lies in, not merely a pause split at another sample)
//! costs, relative to the cost of the two primitives it separates; that segmentation, traced
//! back through both passes, is the boundary's alternative.

use serde::{Deserialize, Serialize};

use super::cycle::Cycle;

/// Settings of the refinement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RefineParams {
    /// Samples per second the trajectories are aligned at (recordings faster than this are
    /// decimated).
    pub rate_hz: f64,
    /// Weight of the normalised velocity against the normalised position.
    pub velocity_weight: f64,
    /// A normalised position coordinate (in the recording's spreads from its mean) saturates
    /// at about this (`refine::saturate`); 0 leaves it linear.
    #[serde(default = "default_position_saturation")]
    pub position_saturation: f64,
    /// A normalised velocity coordinate (in the recording's RMS speeds) saturates at about
    /// this; 0 leaves it linear.
    #[serde(default = "default_velocity_saturation")]
    pub velocity_saturation: f64,
    /// Extra cost of a step that runs the template faster or holds it inside.
    pub warp_penalty: f64,
    /// A template may run up to this many times as fast as performed (skipping up to one
    /// fewer of its samples a step).
    #[serde(default = "default_max_speedup")]
    pub max_speedup: usize,
    /// Cost of a sequence sample no primitive explains (before the first, after the last).
    pub unexplained_cost: f64,
    /// Samples per second of the first, coarse alignment over the whole sequence, which
    /// bounds where each primitive is searched at `rate_hz`.
    #[serde(default = "default_coarse_rate_hz")]
    pub coarse_rate_hz: f64,
    /// A primitive is searched within this many of its template's durations of the coarse
    /// alignment's placement.
    pub band: f64,
    /// A sample is at rest when its normalised speed is below this.
    pub rest_speed: f64,
    /// Whether each primitive's templates are mapped onto the pose and amplitude its first
    /// placement found, and the alignment run again (`segmentation::adapt`), from other
    /// placements too, the cheapest winning (`segmentation::placement`).
    #[serde(default = "default_adapt")]
    pub adapt: bool,
    /// Extra cost per sample of a template learned from the batch
    /// ([`super::segment_with_learned_templates`]) against a hand-cut one at the full rate,
    /// where the boundaries are placed.
    #[serde(default = "default_learned_surcharge")]
    pub learned_surcharge: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        Self {
            rate_hz: 30.0,
            velocity_weight: 1.0,
            position_saturation: default_position_saturation(),
            velocity_saturation: default_velocity_saturation(),
            warp_penalty: 0.02,
            max_speedup: default_max_speedup(),
            unexplained_cost: 2.0,
            coarse_rate_hz: default_coarse_rate_hz(),
            band: 0.5,
            rest_speed: 0.1,
            adapt: default_adapt(),
            learned_surcharge: default_learned_surcharge(),
        }
    }
}

/// A hand-cut template's ends are where a person put them, a learned one's where the first
/// round found them (the evaluation's plateau: `super::segment_with_learned_templates`).
fn default_learned_surcharge() -> f64 {
    0.1
}

fn default_position_saturation() -> f64 {
    0.7
}

fn default_velocity_saturation() -> f64 {
    1.5
}

fn default_coarse_rate_hz() -> f64 {
    7.5
}

fn default_adapt() -> bool {
    true
}

fn default_max_speedup() -> usize {
    11
}

impl RefineParams {
    /// The first setting out of range, named with its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let checks = [
            ("rate_hz", self.rate_hz, 1.0..=1000.0),
            ("coarse_rate_hz", self.coarse_rate_hz, 1.0..=1000.0),
            ("velocity_weight", self.velocity_weight, 0.0..=1e3),
            ("position_saturation", self.position_saturation, 0.0..=1e3),
            ("velocity_saturation", self.velocity_saturation, 0.0..=1e3),
            ("warp_penalty", self.warp_penalty, 0.0..=1e3),
            ("max_speedup", self.max_speedup as f64, 1.0..=100.0),
            ("unexplained_cost", self.unexplained_cost, 0.0..=1e3),
            ("band", self.band, 0.0..=100.0),
            ("rest_speed", self.rest_speed, 0.0..=1e3),
            ("learned_surcharge", self.learned_surcharge, 0.0..=1e3),
        ];
        // A range contains no NaN.
        match checks
            .iter()
            .find(|(_, value, range)| !range.contains(value))
        {
            Some(&(name, value, _)) => Err((name, value)),
            None => Ok(()),
        }
    }
}

/// A feature value as the alignment stores it: single precision, half the bytes a sample and
/// twice the coordinates a vector register holds (the real cross-style evaluation ran 14 %
/// faster than in double, with the same results); costs are summed in double.
pub(crate) type Feature = f32;

/// One template as aligned: its samples' features, `fdims` values each.
#[derive(Clone)]
pub(crate) struct TemplateSamples {
    pub values: Vec<Feature>,
    /// Its period when it repeats a movement ([`super::cycle`]).
    pub cycle: Option<Cycle>,
    /// Added to its distance to every sequence sample (a learned template's
    /// [`RefineParams::learned_surcharge`]; 0 for a hand-cut one).
    pub surcharge: f64,
}

impl TemplateSamples {
    fn len(&self, fdims: usize) -> usize {
        self.values.len() / fdims
    }
}

/// Centre and scales of one recording's κ.
#[derive(Debug, Clone, PartialEq)]
pub struct Normalisation {
    mean: Vec<f64>,
    position_scale: f64,
    velocity_scale: f64,
}

/// The normalisation of κ over a whole recording (smoothed κ and its velocity, frame-major).
pub(crate) fn normalisation(smooth: &[f64], velocity: &[f64], dims: usize) -> Normalisation {
    let dims = dims.max(1);
    let count = (smooth.len() / dims).max(1) as f64;
    let mut mean = vec![0.0; dims];
    for frame in smooth.chunks_exact(dims) {
        for (m, v) in mean.iter_mut().zip(frame) {
            *m += v / count;
        }
    }
    let spread: f64 = smooth
        .chunks_exact(dims)
        .flat_map(|frame| frame.iter().zip(&mean).map(|(v, m)| (v - m).powi(2)))
        .sum();
    let speed: f64 = velocity.iter().map(|v| v * v).sum();
    let points = points_of(dims);
    let position_scale = (spread / count / points).sqrt();
    let velocity_scale = (speed / count / points).sqrt();
    Normalisation {
        mean,
        position_scale: if position_scale > 1e-12 {
            position_scale
        } else {
            1.0
        },
        velocity_scale: if velocity_scale > 1e-12 {
            velocity_scale
        } else {
            1.0
        },
    }
}

/// Features of `frames`: normalised position, then weighted normalised velocity, each
/// coordinate saturated ([`saturate`]); `2 * dims` values a sample.
pub(crate) fn feature_samples(
    smooth: &[f64],
    velocity: &[f64],
    dims: usize,
    frames: impl Iterator<Item = usize>,
    norm: &Normalisation,
    params: &RefineParams,
) -> Vec<Feature> {
    let mut out = Vec::new();
    let (p_sat, v_sat) = (params.position_saturation, params.velocity_saturation);
    for f in frames {
        for c in 0..dims {
            let x = (smooth[f * dims + c] - norm.mean[c]) / norm.position_scale;
            out.push(saturate(x, p_sat) as Feature);
        }
        for c in 0..dims {
            let v = velocity[f * dims + c] / norm.velocity_scale;
            out.push((params.velocity_weight * saturate(v, v_sat)) as Feature);
        }
    }
    out
}

/// `x` squashed smoothly towards ±`limit`, which is `x` near 0 and reaches the limit at three
/// times it; a limit of 0 (or less) leaves `x` as it is.
///
/// `limit · g(x / limit)` with g tanh's Padé approximant u (27 + u²) / (27 + 9 u²), within
/// 2.5 % of tanh, monotone (g' = 9 (u² - 9)² / (27 + 9 u²)² ≥ 0) and 1 with slope 0 at
/// u = 3, beyond which it stays 1. No call to libm: it runs for every coordinate of every
/// sample of both passes.
pub(crate) fn saturate(x: f64, limit: f64) -> f64 {
    if limit <= 0.0 {
        return x;
    }
    let u = x / limit;
    if u.abs() >= 3.0 {
        return limit * u.signum();
    }
    let u2 = u * u;
    limit * u * (27.0 + u2) / (27.0 + 9.0 * u2)
}

/// Whether each of `frames` is at rest: κ's speed, divided by the recording's RMS speed, below
/// the rest speed per point (whatever weight velocity has in the features).
pub(crate) fn rest_samples(
    velocity: &[f64],
    dims: usize,
    frames: impl Iterator<Item = usize>,
    norm: &Normalisation,
    params: &RefineParams,
) -> Vec<bool> {
    let points = points_of(dims);
    frames
        .map(|f| {
            let speed = velocity[f * dims..(f + 1) * dims]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
                / norm.velocity_scale;
            speed / points.sqrt() < params.rest_speed
        })
        .collect()
}

/// Distance of two samples ([`feature_samples`]): half their L1 distance, per characteristic
/// point (`points` of them). Two samples one unit apart in one position and one velocity
/// coordinate of every point (units after saturation) are 1 apart. Summing absolute
/// differences rather than squares lets a point a style holds elsewhere (a bent back, a raised
/// elbow) weigh no more than its share, and needs no square root in the alignment's inner
/// loop.
pub(crate) fn distance(a: &[Feature], b: &[Feature], points: f64) -> f64 {
    // Eight sums side by side, which the compiler keeps in vector registers.
    const LANES: usize = 8;
    let mut sums = [0.0 as Feature; LANES];
    let (a8, b8) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let rest: Feature = a8
        .remainder()
        .iter()
        .zip(b8.remainder())
        .map(|(x, y)| (x - y).abs())
        .sum();
    for (p, q) in a8.zip(b8) {
        for k in 0..LANES {
            sums[k] += (p[k] - q[k]).abs();
        }
    }
    f64::from(sums.iter().sum::<Feature>() + rest) * 0.5 / points
}

/// The characteristic points of κ with `dims` coordinates.
pub(crate) fn points_of(dims: usize) -> f64 {
    dims.div_ceil(3).max(1) as f64
}

/// The best alignment of one level ending at each sequence sample.
pub(crate) struct LevelEnds {
    /// Least total cost with this level's template ending at sample i (∞: impossible).
    cost: Vec<f64>,
    /// Where that path entered the level and moved.
    origin: Vec<Origin>,
    /// Which of the level's templates.
    template: Vec<usize>,
}

/// Where a path through one template's alignment came from (sample indices; a sequence has
/// at most `MAX_PRIMITIVE_SAMPLES` samples, so they fit in 32 bits, which halves what each
/// cell copies).
#[derive(Clone, Copy)]
struct Origin {
    /// The sample the level was entered at.
    entry: u32,
    /// The last sample aligned with the template's first (after any pause before it).
    active_start: u32,
    /// The first sample aligned with the template's last (before any pause after it).
    active_end: u32,
}

const NO_ORIGIN: Origin = Origin {
    entry: u32::MAX,
    active_start: u32::MAX,
    active_end: u32::MAX,
};

/// One level's alignment for every template of it: `entry_cost[i]` is the least cost of
/// everything before a level entered at sample i.
fn level_pass(
    seq: &[Feature],
    fdims: usize,
    templates: &[&TemplateSamples],
    band: (usize, usize),
    entry_cost: &[f64],
    params: &RefineParams,
) -> LevelEnds {
    let n = seq.len() / fdims;
    let mut ends = LevelEnds {
        cost: vec![f64::INFINITY; n],
        origin: vec![NO_ORIGIN; n],
        template: vec![usize::MAX; n],
    };
    let (lo, hi) = (band.0, band.1.min(n.saturating_sub(1)));
    let eta = params.warp_penalty;
    let points = points_of(fdims / 2);
    let max_skip = params.max_speedup.saturating_sub(1);
    // The cheapest earlier cell of the previous sample a skip may come from, as a window
    // minimum of its cost less `eta` per sample (the skip penalty grows by `eta` a sample).
    // (A queue kept in a vector: each row pushes every k once.)
    let longest = templates.iter().map(|t| t.len(fdims)).max().unwrap_or(0);
    let mut window: Vec<usize> = vec![0; longest];
    for (t, template) in templates.iter().enumerate() {
        let m = template.len(fdims);
        if m == 0 {
            continue;
        }
        // Nothing is reachable before the level can be entered, and a path moves at most
        // `reach` template samples a step: cells beyond are never computed (they stay ∞).
        let Some(first) = (lo..=hi).find(|&i| entry_cost[i].is_finite()) else {
            continue;
        };
        let reach = template
            .cycle
            .as_ref()
            .map_or(max_skip + 1, |c| c.period.max(max_skip + 1));
        let mut top = 0usize;
        // Costs and where paths came from, for the previous and the current sample, and
        // each cost less `eta` per sample (what a skip from there is measured by).
        let mut prev_cost = vec![f64::INFINITY; m];
        let mut row_cost = vec![f64::INFINITY; m];
        let mut prev_value = vec![f64::INFINITY; m];
        let mut row_value = vec![f64::INFINITY; m];
        let mut prev = vec![NO_ORIGIN; m];
        let mut row = vec![NO_ORIGIN; m];
        let cycle = template.cycle.as_ref();
        // One cycle fewer skips the period's samples but one: they cost what skipping them by
        // running faster costs, so that dropping cycles is no cheaper way to squeeze a
        // template into a few samples.
        let skip_cost = cycle.map_or(0.0, |c| eta * c.period.saturating_sub(1) as f64);
        let last_j = m - 1;
        let mut dist = vec![0.0; m];
        for i in first..=hi {
            let s = &seq[i * fdims..(i + 1) * fdims];
            // This sample's distance to each template sample a path can reach.
            for (d, values) in dist
                .iter_mut()
                .zip(template.values[..(top + 1) * fdims].chunks_exact(fdims))
            {
                *d = distance(s, values, points) + template.surcharge;
            }
            // The template's first sample: entering the level here, or held at its start
            // (a pause before the primitive).
            let (best, from) = if prev_cost[0] < entry_cost[i] {
                (prev_cost[0], 0)
            } else {
                (entry_cost[i], m)
            };
            let mut origin = match from {
                0 => prev[0],
                _ if best.is_finite() => Origin {
                    entry: i as u32,
                    active_start: i as u32,
                    active_end: u32::MAX,
                },
                _ => NO_ORIGIN,
            };
            origin.active_start = i as u32;
            if last_j == 0 && from != 0 {
                origin.active_end = i as u32;
            }
            row_cost[0] = best + dist[0];
            row_value[0] = row_cost[0];
            row[0] = origin;
            // (The window's front is `head`, its end `tail`; the sample numbers before and at j
            // as floating point, counted up exactly.)
            let (mut head, mut tail) = (0, 0);
            let (mut j_before, mut j_at) = (0.0, 1.0);
            for j in 1..=top {
                // The cheapest way in: its cost and which previous cell.
                let (mut best, mut from) = (prev_cost[j - 1], j - 1);
                // Faster than the template: from j - 1 - skip, each skipped sample penalised
                // (the window holds k from j - 1 - max_skip to j - 2).
                if j >= 2 && max_skip > 0 {
                    let k = j - 2;
                    let v = prev_value[k];
                    while tail > head && prev_value[window[tail - 1]] >= v {
                        tail -= 1;
                    }
                    window[tail] = k;
                    tail += 1;
                    while window[head] + 1 + max_skip < j {
                        head += 1;
                    }
                    let k = window[head];
                    let skip = prev_value[k] + eta * j_before;
                    if skip < best {
                        (best, from) = (skip, k);
                    }
                }
                // Held: free at the end (a pause after the primitive), else penalised.
                let hold = prev_cost[j] + if j == last_j { 0.0 } else { eta };
                if hold < best {
                    (best, from) = (hold, j);
                }
                // A repeated movement: one cycle more (back from j + period) or one fewer
                // (on from j - period).
                if let Some(cycle) = cycle {
                    let p = cycle.period;
                    if cycle.ok[j] && prev_cost[j + p] + eta < best {
                        (best, from) = (prev_cost[j + p] + eta, j + p);
                    }
                    if j >= p && cycle.ok[j - p] && prev_cost[j - p] + skip_cost < best {
                        (best, from) = (prev_cost[j - p] + skip_cost, j - p);
                    }
                }
                let mut origin = if best.is_finite() {
                    prev[from]
                } else {
                    NO_ORIGIN
                };
                // Reaching the template's last sample from another: where its movement ends.
                if j == last_j && from != j {
                    origin.active_end = i as u32;
                }
                row_cost[j] = best + dist[j];
                row_value[j] = row_cost[j] - eta * j_at;
                row[j] = origin;
                j_before = j_at;
                j_at += 1.0;
            }
            let last = row_cost[last_j];
            if last < ends.cost[i] {
                ends.cost[i] = last;
                ends.origin[i] = row[last_j];
                ends.template[i] = t;
            }
            std::mem::swap(&mut prev_cost, &mut row_cost);
            std::mem::swap(&mut prev_value, &mut row_value);
            std::mem::swap(&mut prev, &mut row);
            top = (top + reach).min(m - 1);
        }
    }
    ends
}

/// The levels' best ends, in order, for a sequence of `n` samples.
fn forward(
    seq: &[Feature],
    fdims: usize,
    levels: &[Vec<&TemplateSamples>],
    bands: &[(usize, usize)],
    params: &RefineParams,
) -> Vec<LevelEnds> {
    let n = seq.len() / fdims;
    let rho = params.unexplained_cost;
    let mut out: Vec<LevelEnds> = Vec::with_capacity(levels.len());
    for (l, templates) in levels.iter().enumerate() {
        let entry_cost: Vec<f64> = match out.last() {
            None => (0..n).map(|i| rho * i as f64).collect(),
            Some(previous) => (0..n)
                .map(|i| {
                    if i == 0 {
                        f64::INFINITY
                    } else {
                        previous.cost[i - 1]
                    }
                })
                .collect(),
        };
        out.push(level_pass(
            seq,
            fdims,
            templates,
            bands[l],
            &entry_cost,
            params,
        ));
    }
    out
}

/// One primitive as aligned, in samples.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RefinedLevel {
    /// First and last sample it covers, pauses before and after included.
    pub first: usize,
    pub last: usize,
    /// Where it moves: from the last sample aligned with the template's first to the first
    /// aligned with its last.
    pub active_start: usize,
    pub active_end: usize,
    /// Which of its templates.
    pub template: usize,
    /// Mean cost per covered sample.
    pub cost: f64,
}

/// One alignment of every level: the forward pass's ends, the best placement traced back
/// from them, and its total cost (unexplained samples included).
pub(crate) struct Alignment {
    pub ends: Vec<LevelEnds>,
    pub levels: Vec<RefinedLevel>,
    pub total_cost: f64,
}

/// The best placement of every level (forward pass and its trace back); `None` when no
/// placement fits.
pub(crate) fn align(
    seq: &[Feature],
    fdims: usize,
    levels: &[Vec<&TemplateSamples>],
    bands: &[(usize, usize)],
    params: &RefineParams,
) -> Option<Alignment> {
    let n = seq.len() / fdims;
    if n == 0 || levels.is_empty() {
        return None;
    }
    let rho = params.unexplained_cost;
    let ends = forward(seq, fdims, levels, bands, params);
    let last = ends.last()?;
    let (end, total_cost) = (0..n)
        .map(|i| (i, last.cost[i] + rho * (n - 1 - i) as f64))
        .filter(|(_, c)| c.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let levels = trace(&ends, ends.len() - 1, end, rho)?;
    Some(Alignment {
        ends,
        levels,
        total_cost,
    })
}

/// Levels 0 to `top` of the best path whose level `top` ends at sample `end`, traced back
/// through `ends` (a forward pass).
fn trace(ends: &[LevelEnds], top: usize, mut end: usize, rho: f64) -> Option<Vec<RefinedLevel>> {
    let mut placed = Vec::with_capacity(top + 1);
    for l in (0..=top).rev() {
        let origin = ends.get(l)?.origin.get(end)?;
        if origin.entry == u32::MAX {
            return None;
        }
        let entry = origin.entry as usize;
        if entry > end {
            return None;
        }
        let before = if l == 0 {
            rho * entry as f64
        } else {
            ends[l - 1]
                .cost
                .get(entry.wrapping_sub(1))
                .copied()
                .unwrap_or(0.0)
        };
        let own = ends[l].cost[end] - before;
        placed.push(RefinedLevel {
            first: entry,
            last: end,
            active_start: (origin.active_start as usize).clamp(entry, end),
            active_end: (origin.active_end as usize).clamp(entry, end),
            template: ends[l].template[end],
            cost: own / (end - entry + 1) as f64,
        });
        if l > 0 {
            end = entry.checked_sub(1)?;
        }
    }
    placed.reverse();
    Some(placed)
}

/// The forward programme run on the reversed sequence, with the templates and the levels'
/// order reversed: its level k is level `count - 1 - k` read backwards.
fn backward(
    seq: &[Feature],
    fdims: usize,
    levels: &[Vec<&TemplateSamples>],
    bands: &[(usize, usize)],
    params: &RefineParams,
) -> Vec<LevelEnds> {
    let n = seq.len() / fdims;
    let reversed_seq: Vec<Feature> = seq.chunks_exact(fdims).rev().flatten().copied().collect();
    let reversed_templates: Vec<Vec<TemplateSamples>> = levels
        .iter()
        .rev()
        .map(|ts| {
            ts.iter()
                .map(|t| TemplateSamples {
                    values: t
                        .values
                        .chunks_exact(fdims)
                        .rev()
                        .flatten()
                        .copied()
                        .collect(),
                    cycle: t.cycle.as_ref().map(|c| c.reversed(t.len(fdims))),
                    surcharge: t.surcharge,
                })
                .collect()
        })
        .collect();
    let reversed_levels: Vec<Vec<&TemplateSamples>> = reversed_templates
        .iter()
        .map(|ts| ts.iter().collect())
        .collect();
    let reversed_bands: Vec<(usize, usize)> = bands
        .iter()
        .rev()
        .map(|&(lo, hi)| (n - 1 - hi.min(n - 1), n - 1 - lo.min(n - 1)))
        .collect();
    forward(
        &reversed_seq,
        fdims,
        &reversed_levels,
        &reversed_bands,
        params,
    )
}

/// The refined segmentation, in samples.
pub(crate) struct Refined {
    /// Per level, in order.
    pub levels: Vec<RefinedLevel>,
    /// Its total cost.
    pub total_cost: f64,
    /// Per boundary between levels l and l+1, its confidence in [0, 1].
    pub boundary_confidence: Vec<f64>,
    /// Per boundary, where the best placement with it elsewhere (as the confidence defines
    /// it) has level l stop moving and level l + 1 start, in samples; `None` where nothing
    /// else fits.
    pub boundary_alternative: Vec<Option<(usize, usize)>>,
    /// For the `alternatives` least confident boundaries asked for, the least confident
    /// first: the boundary (between levels b and b+1) and the best placement of every level
    /// with it elsewhere, where there is one.
    pub alternatives: Vec<(usize, Vec<RefinedLevel>)>,
}

/// Aligns the levels' templates with the sequence (`fdims` features per sample) within
/// `bands` (first and last sample each level may cover), with the alternatives of up to
/// `alternatives` boundaries; `None` when no placement fits.
pub(crate) fn refine(
    seq: &[Feature],
    fdims: usize,
    rest: &[bool],
    levels: &[Vec<&TemplateSamples>],
    bands: &[(usize, usize)],
    alternatives: usize,
    params: &RefineParams,
) -> Option<Refined> {
    let n = seq.len() / fdims;
    let count = levels.len();
    let rho = params.unexplained_cost;
    // Backwards (for the confidences) beside the forward alignment on another core.
    let (aligned, bwd) = crate::parallel::join(
        || align(seq, fdims, levels, bands, params),
        || backward(seq, fdims, levels, bands, params),
    );
    let Alignment {
        ends: fwd,
        levels: placed,
        total_cost,
    } = aligned?;
    let mut boundary_confidence = Vec::with_capacity(count.saturating_sub(1));
    // Per boundary, where its best alternative ends level l.
    let mut elsewhere = Vec::with_capacity(count.saturating_sub(1));
    for l in 0..count.saturating_sub(1) {
        // Total cost with level l ending at sample i and level l + 1 starting at i + 1.
        let after = &bwd[count - 2 - l];
        let total = |i: usize| -> f64 {
            if i + 1 >= n {
                return f64::INFINITY;
            }
            fwd[l].cost[i] + after.cost[n - 1 - (i + 1)]
        };
        // The boundary is where level l stops moving and level l + 1 starts, in the middle
        // of any pause between them (`super::boundary_frame`): elsewhere is where that
        // middle is elsewhere, not merely the pause split at another sample.
        let b = super::boundary_frame(placed[l].active_end, placed[l + 1].active_start);
        let best = total(placed[l].last);
        let shorter =
            (placed[l].last - placed[l].first).min(placed[l + 1].last - placed[l + 1].first);
        let tol = ((shorter as f64 * 0.05).ceil() as usize).max(1);
        let (mut lo, mut hi) = (b.saturating_sub(tol), (b + tol).min(n - 1));
        while lo > 0 && rest[lo - 1] && rest[lo] {
            lo -= 1;
        }
        while hi + 1 < n && rest[hi + 1] && rest[hi] {
            hi += 1;
        }
        let outside = |i: usize| {
            alternative_boundary(&fwd, &bwd, l, i, n).is_some_and(|(stops, starts)| {
                let m = super::boundary_frame(stops, starts);
                m < lo || m > hi
            })
        };
        let other = (0..n)
            .map(|i| (i, total(i)))
            .filter(|&(i, c)| c.is_finite() && outside(i))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let covered = |p: &RefinedLevel| p.cost * (p.last - p.first + 1) as f64;
        let local = (covered(&placed[l]) + covered(&placed[l + 1])).max(1e-12);
        match other {
            None => {
                boundary_confidence.push(1.0);
                elsewhere.push(None);
            }
            Some((at, cost)) => {
                boundary_confidence
                    .push(((cost - best) / local / CONFIDENT_MARGIN).clamp(0.0, 1.0));
                elsewhere.push(Some(at));
            }
        }
    }
    let boundary_alternative = elsewhere
        .iter()
        .enumerate()
        .map(|(l, at)| alternative_boundary(&fwd, &bwd, l, (*at)?, n))
        .collect();
    let mut doubtful: Vec<usize> = (0..boundary_confidence.len()).collect();
    doubtful.sort_by(|&a, &b| boundary_confidence[a].total_cmp(&boundary_confidence[b]));
    let alternatives = doubtful
        .into_iter()
        .take(alternatives)
        .filter_map(|b| {
            let at = elsewhere[b]?;
            Some((b, placement_through(&fwd, &bwd, b, at, n, rho)?))
        })
        .collect();
    Some(Refined {
        levels: placed,
        total_cost,
        boundary_confidence,
        boundary_alternative,
        alternatives,
    })
}

/// Where the best placement with level l ending at sample `at` has level l stop moving and
/// level l + 1 start moving (the two levels [`placement_through`] would trace, read off their
/// origins alone).
fn alternative_boundary(
    fwd: &[LevelEnds],
    bwd: &[LevelEnds],
    l: usize,
    at: usize,
    n: usize,
) -> Option<(usize, usize)> {
    let before = fwd.get(l)?.origin.get(at)?;
    let reversed_at = n.checked_sub(at + 2)?;
    let after = bwd
        .get(fwd.len().checked_sub(2 + l)?)?
        .origin
        .get(reversed_at)?;
    let (entry, reversed_entry) = (before.entry as usize, after.entry as usize);
    // A cell no path reaches has NO_ORIGIN, whose entry (u32::MAX) is past every sample.
    if entry > at || reversed_entry > reversed_at {
        return None;
    }
    let stops = (before.active_end as usize).clamp(entry, at);
    // The reversed level runs from its entry to `reversed_at`; it stops moving (read
    // backwards: starts) at its active end.
    let starts = n - 1 - (after.active_end as usize).clamp(reversed_entry, reversed_at);
    Some((stops, starts))
}

/// The best placement of every level with level l ending at sample `at` (and level l + 1
/// starting after it): the forward pass traced back from there, the backward pass traced
/// forward.
fn placement_through(
    fwd: &[LevelEnds],
    bwd: &[LevelEnds],
    l: usize,
    at: usize,
    n: usize,
    rho: f64,
) -> Option<Vec<RefinedLevel>> {
    let count = fwd.len();
    let mut placed = trace(fwd, l, at, rho)?;
    let reversed = trace(bwd, count - 2 - l, n - 1 - (at + 1), rho)?;
    let flip = |i: usize| n - 1 - i;
    placed.extend(reversed.iter().rev().map(|r| RefinedLevel {
        first: flip(r.last),
        last: flip(r.first),
        active_start: flip(r.active_end),
        active_end: flip(r.active_start),
        template: r.template,
        cost: r.cost,
    }));
    Some(placed)
}

/// A boundary whose best alternative costs this fraction of its two primitives' cost more
/// has confidence 1.
const CONFIDENT_MARGIN: f64 = 0.03;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Saturation keeps order and sign, never passes its limit, and is the identity near 0
        /// (and everywhere with a limit of 0).
        #[test]
        fn saturation_is_monotone_bounded_and_linear_near_zero(
            a in -50.0f64..50.0,
            b in -50.0f64..50.0,
            limit in 0.1f64..10.0,
        ) {
            let (sa, sb) = (saturate(a, limit), saturate(b, limit));
            if a < b {
                prop_assert!(sa <= sb);
            }
            prop_assert!(sa.abs() <= limit);
            prop_assert_eq!(sa.signum(), a.signum());
            let small = a * 1e-5 * limit;
            prop_assert!((saturate(small, limit) - small).abs() <= 1e-9 * limit);
            prop_assert_eq!(saturate(a, 0.0), a);
            prop_assert!((saturate(a, limit) - limit * (a / limit).tanh()).abs() <= 0.025 * limit);
        }
    }

    /// `count` samples (position, velocity) of a ramp from `from` to `to`.
    fn ramp(from: f32, to: f32, count: usize) -> Vec<Feature> {
        let step = (to - from) / (count - 1) as f32;
        (0..count)
            .flat_map(|k| [from + step * k as f32, step * 4.0])
            .collect()
    }

    /// One template per `(from, to)` ramp, `count` samples each, repeating nothing.
    fn ramp_templates(ends: &[(f32, f32)], count: usize) -> Vec<TemplateSamples> {
        ends.iter()
            .map(|&(a, b)| TemplateSamples {
                values: ramp(a, b, count),
                cycle: None,
                surcharge: 0.0,
            })
            .collect()
    }

    /// A pause between two primitives can be split at any of its samples at about the same
    /// cost; that moves no boundary (the pause's middle), so the boundary stays sure, and its
    /// alternative is a boundary elsewhere.
    #[test]
    fn a_pause_split_elsewhere_is_not_the_boundary_elsewhere() {
        let params = RefineParams::default();
        let templates = ramp_templates(&[(0.0, 1.0), (1.0, -1.0)], 12);
        let levels: Vec<Vec<&TemplateSamples>> = templates.iter().map(|t| vec![t]).collect();
        // Held at 1 for 12 samples between the two, not still enough to count as rest.
        let held: Vec<Feature> = (0..12).flat_map(|_| [1.0, 0.0]).collect();
        let seq: Vec<Feature> = [ramp(0.0, 1.0, 12), held, ramp(1.0, -1.0, 12)].concat();
        let n = seq.len() / 2;
        let rest = vec![false; n];
        let refined = refine(&seq, 2, &rest, &levels, &[(0, n - 1); 2], 1, &params).unwrap();
        let (a, b) = (&refined.levels[0], &refined.levels[1]);
        assert!(a.active_end <= 12 && b.active_start >= 23, "{a:?} {b:?}");
        assert!(
            refined.boundary_confidence[0] > 0.9,
            "{:?}",
            refined.boundary_confidence
        );
        let (stops, starts) = refined.boundary_alternative[0].unwrap();
        let found = super::super::boundary_frame(a.active_end, b.active_start);
        assert!(super::super::boundary_frame(stops, starts).abs_diff(found) > 1);
    }

    /// Every boundary's alternative is a whole placement: levels in order and touching, the
    /// boundary moved beyond its tolerance, costing at least the best placement and exactly
    /// what its confidence was computed from.
    #[test]
    fn alternatives_are_whole_placements_with_the_boundary_elsewhere() {
        let params = RefineParams::default();
        let templates = ramp_templates(&[(0.0, 1.0), (1.0, -1.0), (-1.0, 0.5)], 10);
        let levels: Vec<Vec<&TemplateSamples>> = templates.iter().map(|t| vec![t]).collect();
        let seq: Vec<Feature> =
            [ramp(0.0, 1.0, 14), ramp(1.0, -1.0, 7), ramp(-1.0, 0.5, 11)].concat();
        let n = seq.len() / 2;
        let rest = vec![false; n];
        let bands = vec![(0, n - 1); 3];
        let refined = refine(&seq, 2, &rest, &levels, &bands, 2, &params).unwrap();
        let total = |placed: &[RefinedLevel]| -> f64 {
            let covered: f64 = placed
                .iter()
                .map(|p| p.cost * (p.last - p.first + 1) as f64)
                .sum();
            let outside = placed[0].first + (n - 1 - placed[placed.len() - 1].last);
            covered + params.unexplained_cost * outside as f64
        };
        assert!((total(&refined.levels) - refined.total_cost).abs() < 1e-9);
        assert_eq!(refined.levels[1].first, 14);
        assert_eq!(refined.levels[2].first, 21);
        assert_eq!(refined.alternatives.len(), 2);
        let (first, second) = (refined.alternatives[0].0, refined.alternatives[1].0);
        assert_ne!(first, second);
        assert!(refined.boundary_confidence[first] <= refined.boundary_confidence[second]);
        // Every boundary's alternative puts it (the middle of the pause) beyond its tolerance.
        for (l, alternative) in refined.boundary_alternative.iter().enumerate() {
            let (stops, starts) = alternative.expect("somewhere else fits");
            let (a, b) = (&refined.levels[l], &refined.levels[l + 1]);
            let found = super::super::boundary_frame(a.active_end, b.active_start);
            let shorter = (a.last - a.first).min(b.last - b.first);
            let tol = ((shorter as f64 * 0.05).ceil() as usize).max(1);
            let elsewhere = super::super::boundary_frame(stops, starts);
            assert!(elsewhere.abs_diff(found) > tol, "{elsewhere} vs {found}");
        }
        // Only as many as asked for.
        let one = refine(&seq, 2, &rest, &levels, &bands, 1, &params).unwrap();
        assert_eq!(one.alternatives.len(), 1);
        assert_eq!(one.alternatives[0].0, first);
        for (l, alternative) in &refined.alternatives {
            let l = *l;
            assert_eq!(alternative.len(), 3);
            for w in alternative.windows(2) {
                assert_eq!(w[1].first, w[0].last + 1);
            }
            for p in alternative {
                assert!(p.first <= p.active_start && p.active_start <= p.active_end);
                assert!(p.active_end <= p.last && p.last < n);
            }
            assert!(alternative[l].last.abs_diff(refined.levels[l].last) > 1);
            // The boundary's alternative is the traced placement's, read off two levels.
            assert_eq!(
                refined.boundary_alternative[l],
                Some((alternative[l].active_end, alternative[l + 1].active_start))
            );
            let cost = total(alternative);
            assert!(cost >= refined.total_cost - 1e-9);
            let covered = |p: &RefinedLevel| p.cost * (p.last - p.first + 1) as f64;
            let local = covered(&refined.levels[l]) + covered(&refined.levels[l + 1]);
            let confidence =
                ((cost - refined.total_cost) / local / CONFIDENT_MARGIN).clamp(0.0, 1.0);
            assert!((confidence - refined.boundary_confidence[l]).abs() < 1e-6);
        }
    }

    /// Projects saved before the saturation and adaptation settings existed read with
    /// today's defaults.
    #[test]
    fn older_settings_read_with_today_s_defaults() {
        let mut value = serde_json::to_value(RefineParams::default()).unwrap();
        let object = value.as_object_mut().unwrap();
        object.remove("position_saturation");
        object.remove("velocity_saturation");
        object.remove("adapt");
        let read: RefineParams = serde_json::from_value(value).unwrap();
        assert_eq!(read, RefineParams::default());
    }
}
