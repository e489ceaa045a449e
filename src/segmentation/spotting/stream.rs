//! The streaming pass of spotting (the parent module's doc): one cell per template sample,
//! the unmatched state, and the occurrences of each path shared in a list.

use std::rc::Rc;

use super::super::aligned::Sampled;
use super::super::refine::{self, Feature, TemplateSamples};
use super::{Found, SpotParams};

/// The occurrences before a path, newest first, shared by every path that has them.
struct Chain {
    found: Found,
    before: Option<Rc<Chain>>,
}

impl Drop for Chain {
    /// Unlinks the list one occurrence at a time: a session of many thousands of occurrences
    /// does not drop them recursively.
    fn drop(&mut self) {
        unlink(self.before.take(), |c| c.before.take());
    }
}

/// Drops a shared list from `next` on one node at a time, as far as no other list holds it.
fn unlink<T>(mut next: Option<Rc<T>>, before: fn(&mut T) -> Option<Rc<T>>) {
    while let Some(rc) = next {
        match Rc::try_unwrap(rc) {
            Ok(mut node) => next = before(&mut node),
            Err(_) => break,
        }
    }
}

/// Where a path entered each level of its occurrence, newest first.
struct Entered {
    sample: u32,
    before: Option<Rc<Entered>>,
}

impl Drop for Entered {
    /// Unlinks the list one entry at a time (as [`Chain`]).
    fn drop(&mut self) {
        unlink(self.before.take(), |e| e.before.take());
    }
}

/// The least cost of a path through one template sample, and where its occurrence started.
#[derive(Clone)]
struct Cell {
    cost: f64,
    start: u32,
    first: u32,
    /// The path's cost before the occurrence, and its charges.
    cost_before: f64,
    charges: f64,
    /// The sample the path left its level's first template sample at ([`NOT_MOVED`]: not
    /// yet): the primitive's duration so far, its pauses left out.
    moved_at: u32,
    before: Option<Rc<Chain>>,
    /// The samples it entered its occurrence's levels at.
    entered: Option<Rc<Entered>>,
}

const NOT_MOVED: u32 = u32::MAX;

const NO_CELL: Cell = Cell {
    cost: f64::INFINITY,
    start: 0,
    first: 0,
    cost_before: 0.0,
    charges: 0.0,
    moved_at: NOT_MOVED,
    before: None,
    entered: None,
};

/// The streaming pass: the least-cost labelling of every coarse sample as unmatched or aligned
/// with a template sample, occurrences in order.
pub(super) fn stream(
    coarse: &Sampled,
    spot: &SpotParams,
    rp: &refine::RefineParams,
    progress: &dyn Fn(usize),
) -> Vec<Found> {
    let fdims = 2 * coarse.dims;
    let points = refine::points_of(coarse.dims);
    let levels = coarse.templates.len();
    // Every template of every level, flattened: (level, its samples, offset of its cells).
    let mut layout: Vec<(usize, &TemplateSamples, usize)> = Vec::new();
    let mut cells = 0;
    for (l, ts) in coarse.templates.iter().enumerate() {
        for t in ts {
            layout.push((l, t, cells));
            cells += t.values.len() / fdims;
        }
    }
    // Each sample's unmatched cost (the filler's), and their mean over the recording.
    let unmatched: Vec<f64> = (0..coarse.samples)
        .map(|i| {
            let x: &[Feature] = &coarse.seq[i * fdims..(i + 1) * fdims];
            let nearest = layout
                .iter()
                .flat_map(|(_, t, _)| {
                    t.values
                        .chunks_exact(fdims)
                        .map(|v| refine::distance(x, v, points) + t.surcharge)
                })
                .fold(f64::INFINITY, f64::min);
            spot.unmatched_ratio * nearest + spot.unmatched_floor
        })
        .collect();
    // Prefix sums: an occurrence's stretch left unmatched, for its confidence.
    let mut unmatched_before = Vec::with_capacity(unmatched.len() + 1);
    unmatched_before.push(0.0);
    for u in &unmatched {
        unmatched_before.push(unmatched_before.last().copied().unwrap_or(0.0) + u);
    }
    let typical = unmatched_before.last().copied().unwrap_or(0.0) / unmatched.len().max(1) as f64;
    // Template samples each level lacks before / after it (its templates' mean length).
    let lengths: Vec<f64> = coarse
        .templates
        .iter()
        .map(|ts| {
            ts.iter()
                .map(|t| (t.values.len() / fdims) as f64)
                .sum::<f64>()
                / ts.len().max(1) as f64
        })
        .collect();
    let charge = |missing: &[f64]| spot.partial_charge * typical * missing.iter().sum::<f64>();
    let before_charge: Vec<f64> = (0..levels).map(|l| charge(&lengths[..l])).collect();
    let after_charge: Vec<f64> = (0..levels).map(|l| charge(&lengths[l + 1..])).collect();
    // An occurrence ends after the last primitive, or (partial) after at least half of them.
    let may_end = |last: usize, first: usize| {
        last + 1 == levels || (spot.partial && 2 * (last + 1 - first.min(last)) >= levels)
    };
    let wp = rp.warp_penalty;
    // Each template's distances to the current sample, summed along it: a skip costs half
    // the skipped samples' distances (a symmetric step: squeezing a primitive into a few
    // samples of a rest or another movement costs about what aligning it there would).
    let mut distance_sums: Vec<f64> = Vec::new();
    let max_step = rp.max_speedup.max(1);
    let mut prev = vec![NO_CELL; cells];
    let mut next = vec![NO_CELL; cells];
    // The unmatched state: its cost and the occurrences on its path.
    let mut unmatched_cost = 0.0;
    let mut unmatched_chain: Option<Rc<Chain>> = None;
    let mut level_end: Vec<Option<usize>> = vec![None; levels];
    for i in 0..coarse.samples {
        if i % 4096 == 0 {
            progress(i);
        }
        let x: &[Feature] = &coarse.seq[i * fdims..(i + 1) * fdims];
        let u = unmatched[i];
        // The cheapest end of each level at the previous sample (cell index).
        for (l, end) in level_end.iter_mut().enumerate() {
            *end = layout
                .iter()
                .filter(|(tl, _, _)| *tl == l)
                .map(|(_, t, off)| off + t.values.len() / fdims - 1)
                .filter(|&c| prev[c].cost.is_finite())
                .min_by(|&a, &b| prev[a].cost.total_cmp(&prev[b].cost));
        }
        // Unmatched at i: after unmatched or after an occurrence that ended at i - 1.
        let mut best_exit: Option<(f64, usize, usize)> = None;
        if i > 0 {
            for (l, end) in level_end.iter().enumerate() {
                let Some(c) = *end else { continue };
                if !may_end(l, prev[c].first as usize) {
                    continue;
                }
                let cost = prev[c].cost + after_charge[l];
                if best_exit.is_none_or(|(b, _, _)| cost < b) {
                    best_exit = Some((cost, l, c));
                }
            }
        }
        let (new_unmatched_cost, new_unmatched_chain) = match best_exit {
            Some((cost, l, c)) if cost < unmatched_cost => {
                let cell = &prev[c];
                let chain = Rc::new(Chain {
                    found: Found {
                        first: cell.first as usize,
                        last: l,
                        start: cell.start as usize,
                        end: i - 1,
                        cost: cell.cost - cell.cost_before - cell.charges,
                        unmatched: unmatched_before[i] - unmatched_before[cell.start as usize],
                        level_starts: level_starts(cell),
                    },
                    before: cell.before.clone(),
                });
                (cost + u, Some(chain))
            }
            _ => (unmatched_cost + u, unmatched_chain.clone()),
        };
        for &(l, t, off) in &layout {
            let n = t.values.len() / fdims;
            // Entering the level at i: after the previous level's end, or after unmatched time.
            let from_level = l.checked_sub(1).and_then(|p| level_end[p]).map(|c| Cell {
                moved_at: NOT_MOVED,
                ..prev[c].clone()
            });
            let from_unmatched = (l == 0 || spot.partial).then(|| {
                let charges = before_charge[l];
                Cell {
                    cost: unmatched_cost + charges,
                    start: i as u32,
                    first: l as u32,
                    cost_before: unmatched_cost,
                    charges,
                    moved_at: NOT_MOVED,
                    before: unmatched_chain.clone(),
                    entered: None,
                }
            });
            let entry = match (from_level, from_unmatched) {
                (Some(a), Some(b)) => Some(if a.cost <= b.cost { a } else { b }),
                (a, b) => a.or(b),
            };
            // A primitive performed at most this many times as slowly as its template.
            let longest = (spot.max_slowdown * n as f64).ceil() as u32;
            distance_sums.clear();
            distance_sums.push(0.0);
            for v in t.values.chunks_exact(fdims) {
                let d = refine::distance(x, v, points) + t.surcharge;
                distance_sums.push(distance_sums.last().copied().unwrap_or(0.0) + d);
            }
            for j in 0..n {
                // Hold (free at the template's ends), one step, or a skip of up to max_step - 1,
                // from a path that has not been in the primitive longer than `longest` (its
                // pauses before and after left out).
                let within = |f: usize, s: usize| {
                    let moved_at = prev[f].moved_at;
                    j == 0 || (s == 0 && j + 1 == n) || moved_at == NOT_MOVED || {
                        (i as u32).saturating_sub(moved_at) <= longest
                    }
                };
                let d = distance_sums[j + 1] - distance_sums[j];
                // A pause before or after the primitive costs at least what unmatched time
                // does: an occurrence does not reach over rests and other movements that
                // are cheaper left unmatched.
                // A hold costs at least unmatched time (the module's doc), inside the template
                // at least the warp penalty too.
                let hold = if j == 0 || j + 1 == n {
                    (u - d).max(0.0)
                } else {
                    (u - d).max(wp)
                };
                let (mut best, mut from) = (f64::INFINITY, None);
                if within(off + j, 0) {
                    best = prev[off + j].cost + hold;
                    from = Some(off + j);
                }
                for s in 1..=max_step.min(j) {
                    let skipped = distance_sums[j] - distance_sums[j + 1 - s];
                    let cost = prev[off + j - s].cost
                        + (s - 1) as f64 * wp
                        + spot.partial_charge * skipped;
                    if cost < best && within(off + j - s, s) {
                        best = cost;
                        from = Some(off + j - s);
                    }
                }
                let cell = match &entry {
                    Some(e) if j == 0 && e.cost < best => {
                        let mut c = e.clone();
                        c.cost += d;
                        c.entered = Some(Rc::new(Entered {
                            sample: i as u32,
                            before: c.entered.take(),
                        }));
                        c
                    }
                    _ if best.is_finite() => {
                        let mut c = from.map_or(NO_CELL, |f| prev[f].clone());
                        c.cost = best + d;
                        if j > 0 && c.moved_at == NOT_MOVED {
                            c.moved_at = i as u32;
                        }
                        c
                    }
                    _ => NO_CELL,
                };
                next[off + j] = cell;
            }
        }
        std::mem::swap(&mut prev, &mut next);
        unmatched_cost = new_unmatched_cost;
        unmatched_chain = new_unmatched_chain;
    }
    // The recording ends unmatched, or at the end of a level (a performance cut off is partial).
    let mut chain = unmatched_chain;
    let mut best = unmatched_cost;
    for &(l, t, off) in &layout {
        let cell = &prev[off + t.values.len() / fdims - 1];
        if !cell.cost.is_finite() || !may_end(l, cell.first as usize) {
            continue;
        }
        let cost = cell.cost + after_charge[l];
        if cost < best {
            best = cost;
            chain = Some(Rc::new(Chain {
                found: Found {
                    first: cell.first as usize,
                    last: l,
                    start: cell.start as usize,
                    end: coarse.samples - 1,
                    cost: cell.cost - cell.cost_before - cell.charges,
                    unmatched: unmatched_before[coarse.samples]
                        - unmatched_before[cell.start as usize],
                    level_starts: level_starts(cell),
                },
                before: cell.before.clone(),
            }));
        }
    }
    let mut found = Vec::new();
    let mut at = chain.as_deref();
    while let Some(c) = at {
        found.push(c.found.clone());
        at = c.before.as_deref();
    }
    found.reverse();
    found
}

/// The samples a path entered its occurrence's levels at, in order.
fn level_starts(cell: &Cell) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut at = cell.entered.as_deref();
    while let Some(e) = at {
        starts.push(e.sample as usize);
        at = e.before.as_deref();
    }
    starts.reverse();
    starts
}
