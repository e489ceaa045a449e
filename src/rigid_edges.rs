//! Rigid edges for marker figures (issue 12): a morph of positions stretches the edges of a
//! stick figure whose markers sit on one body segment (heel to toe, knee to thigh marker),
//! because it blends the markers, not the segments. An edge is rigid when its length stays
//! within 5 % of its median over every prototype; in a result, each frame's rigid edges are
//! brought back to the weighted prototypes' lengths at the frames it blends (so unit weights
//! change nothing) by a few rounds of projection (each round
//! moves both ends of every rigid edge half way to its length, edge after edge), as
//! position-based dynamics does. Edges that a joint bends (thigh marker to shank marker) are
//! left alone.

use serde::Serialize;

use crate::hierarchy::FrameSource;
use crate::motion::Motion;

/// An edge whose length changes less than this fraction of its median in every prototype is
/// rigid.
const RIGID_TOLERANCE: f64 = 0.05;
/// Rounds of projection per frame.
const ROUNDS: usize = 10;

/// The rigid edges of a set of prototypes and each prototype's length of each in every frame
/// (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidEdges {
    edges: Vec<[usize; 2]>,
    /// `[edge][prototype][frame]` (a gap takes the median).
    lengths: Vec<Vec<Vec<f64>>>,
}

/// `values` at fractional index `x`.
fn at(values: &[f64], x: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let (i, j, a) = crate::time_axis::bracket(values.len(), x);
    values[i] + a * (values[j] - values[i])
}

/// What keeping the edges rigid did to a result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigidEdgesReport {
    pub edges: usize,
    /// The largest change of a rigid edge's length from its target, in %, before and after.
    pub worst_before_pct: f64,
    pub worst_after_pct: f64,
}

fn length(positions: &[f64], a: usize, b: usize) -> f64 {
    let (a, b) = (&positions[3 * a..3 * a + 3], &positions[3 * b..3 * b + 3]);
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl RigidEdges {
    /// The edges of the first prototype's stick figure (its known marker set's when it has
    /// none) that are rigid in every prototype; `None` when there are none.
    pub fn find(prototypes: &[Motion]) -> Option<Self> {
        let first = prototypes.first()?;
        let edges = if first.edges.is_empty() {
            crate::motion::marker_edges(first.point_names())
        } else {
            first.edges.clone()
        };
        let mut rigid = Vec::new();
        let mut lengths = Vec::new();
        'edges: for [a, b] in edges {
            let mut per = Vec::with_capacity(prototypes.len());
            for m in prototypes {
                let every: Vec<Option<f64>> = (0..m.frame_count())
                    .map(|f| {
                        let (x, y) = (m.position(f, a)?, m.position(f, b)?);
                        Some(
                            ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2))
                                .sqrt(),
                        )
                    })
                    .collect();
                let mut l: Vec<f64> = every.iter().flatten().copied().collect();
                if l.is_empty() {
                    continue 'edges;
                }
                l.sort_by(f64::total_cmp);
                let median = l[l.len() / 2];
                if median <= 1e-9 || (l[l.len() - 1] - l[0]) > RIGID_TOLERANCE * median {
                    continue 'edges;
                }
                per.push(every.into_iter().map(|v| v.unwrap_or(median)).collect());
            }
            rigid.push([a, b]);
            lengths.push(per);
        }
        (!rigid.is_empty()).then_some(Self {
            edges: rigid,
            lengths,
        })
    }

    /// Brings every frame's rigid edges of `positions` (`frames × points × 3`, the output
    /// frames of `sources`) to the lengths the frame's weights give them.
    pub fn enforce(
        &self,
        sources: &[FrameSource],
        weights: &[Vec<f64>],
        positions: &mut [f64],
    ) -> RigidEdgesReport {
        let frames = sources.len().max(1);
        let per_frame = positions.len() / frames;
        let mut report = RigidEdgesReport {
            edges: self.edges.len(),
            worst_before_pct: 0.0,
            worst_after_pct: 0.0,
        };
        if per_frame == 0 || positions.len() != frames * per_frame {
            return report;
        }
        for (frame, source) in positions.chunks_mut(per_frame).zip(sources) {
            let w = &weights[source.primitive];
            let targets: Vec<f64> = self
                .lengths
                .iter()
                .map(|per| {
                    per.iter()
                        .zip(w)
                        .zip(&source.frames)
                        .map(|((l, wp), &x)| at(l, x) * wp)
                        .sum::<f64>()
                        .max(0.0)
                })
                .collect();
            let off = |frame: &[f64]| {
                self.edges
                    .iter()
                    .zip(&targets)
                    .map(|(&[a, b], &t)| 100.0 * (length(frame, a, b) - t).abs() / t.max(1e-9))
                    .fold(0.0, f64::max)
            };
            report.worst_before_pct = report.worst_before_pct.max(off(frame));
            for _ in 0..ROUNDS {
                for (&[a, b], &target) in self.edges.iter().zip(&targets) {
                    let now = length(frame, a, b);
                    if now <= 1e-12 {
                        continue;
                    }
                    let k = 0.5 * (now - target) / now;
                    for c in 0..3 {
                        let d = frame[3 * b + c] - frame[3 * a + c];
                        frame[3 * a + c] += k * d;
                        frame[3 * b + c] -= k * d;
                    }
                }
            }
            report.worst_after_pct = report.worst_after_pct.max(off(frame));
        }
        report
    }
}
