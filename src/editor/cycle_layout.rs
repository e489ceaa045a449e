//! Walks in the editor: a project of cyclic prototypes opened as whole takes is laid out as
//! their cycles ([`crate::cycles`]): primitives lead-in, cycle 1 ... cycle M, lead-out, each
//! prototype's cuts its own cycles spread over the slots by phase, and the result plays the
//! weighted mean number of cycles (or the number chosen) between lead-in and lead-out. The rules
//! here are pure functions of the project (the cuts tell each prototype's cycles), so that the
//! order follows the weights in every edit, undo included.

use super::project::Project;
use crate::cycles::{slot_order, weighted_count, CycleChoice, CyclePlan};
use crate::hierarchy::Cuts;

/// The primitives, cuts, weights and order of a project, replaced together.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// One list per prototype.
    pub cuts: Vec<Cuts>,
    pub names: Vec<String>,
    pub weights: Vec<Vec<f64>>,
    pub order: Vec<usize>,
}

/// The name of the first and the last primitive of a cycle layout.
const LEAD_IN: &str = "lead-in";
const LEAD_OUT: &str = "lead-out";

/// Whether `project` is laid out in cycles (and asks for them).
pub fn is_cycle_layout(project: &Project) -> bool {
    let names = &project.primitive_names;
    project.cycles.is_on()
        && names.len() >= 3
        && names.first().is_some_and(|n| n == LEAD_IN)
        && names.last().is_some_and(|n| n == LEAD_OUT)
}

/// Each prototype's cycles in a cycle layout: the distinct cuts between lead-in and lead-out.
pub fn cycle_counts(project: &Project) -> Option<Vec<usize>> {
    if !is_cycle_layout(project) {
        return None;
    }
    let slots = project.primitive_names.len() - 2;
    Some(
        project
            .prototypes
            .iter()
            .map(|e| {
                let cuts = &e.cuts[1..=slots.min(e.cuts.len().saturating_sub(2))];
                1 + cuts.windows(2).filter(|w| w[0] != w[1]).count()
            })
            .collect(),
    )
}

/// The result's primitives in order: in a cycle layout lead-in, the cycles the weights (or the
/// chosen number) give, lead-out; else the project's order.
pub fn effective_order(project: &Project) -> Vec<usize> {
    let Some(counts) = cycle_counts(project) else {
        return project.order.clone();
    };
    let slots = project.primitive_names.len() - 2;
    let n = match project.cycles {
        CycleChoice::Count(n) => n,
        _ => weighted_count(&counts, &project.weights),
    };
    slot_order(slots, n)
}

/// The number of cycles the result has in a cycle layout.
pub fn result_cycles(project: &Project) -> Option<usize> {
    cycle_counts(project).map(|_| effective_order(project).len().saturating_sub(2))
}

/// The cycle layout of `plan` (found in the prototypes of `frames` frames) for `project`: every
/// primitive gets the weights of the project's mean row.
pub fn cycle_layout(project: &Project, plan: &CyclePlan, frames: &[usize]) -> Layout {
    let mean = mean_row(project);
    let names = plan.primitive_names();
    Layout {
        cuts: plan.cuts(frames),
        weights: vec![mean; names.len()],
        order: plan.order(plan.default_count(&project.weights)),
        names,
    }
}

/// The whole takes as one primitive each, with the project's mean row of weights.
pub fn whole_layout(project: &Project, frames: &[usize]) -> Layout {
    Layout {
        cuts: frames
            .iter()
            .map(|&n| vec![(0, n.saturating_sub(1))])
            .collect(),
        names: vec!["whole".into()],
        weights: vec![mean_row(project)],
        order: vec![0],
    }
}

/// The mean of the project's weight rows (equal weights when it has none).
fn mean_row(project: &Project) -> Vec<f64> {
    let p = project.prototypes.len();
    if project.weights.is_empty() {
        return vec![1.0 / p.max(1) as f64; p];
    }
    (0..p)
        .map(|q| {
            project
                .weights
                .iter()
                .map(|r| r.get(q).copied().unwrap_or(0.0))
                .sum::<f64>()
                / project.weights.len() as f64
        })
        .collect()
}

/// Whether the project's prototypes are whole takes (one primitive each, from the first frame
/// to the last): what opening files gives, and what cycles replace.
pub fn is_whole(project: &Project, frames: &[usize]) -> bool {
    project.primitive_names.len() == 1
        && project
            .prototypes
            .iter()
            .zip(frames)
            .all(|(e, &n)| e.cuts == [(0, n.saturating_sub(1))])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::project::PrototypeEntry;

    fn entry(cuts: Vec<(usize, usize)>) -> PrototypeEntry {
        PrototypeEntry {
            path: "x.bvh".into(),
            frames: 200,
            cuts,
            units: None,
            columns: None,
        }
    }

    /// Two walks of 4 and 6 cycles laid out over 6 slots.
    fn walks() -> Project {
        let a = vec![
            (0, 5),
            (5, 35),
            (35, 65),
            (35, 65),
            (65, 95),
            (95, 125),
            (95, 125),
            (125, 150),
        ];
        let b = vec![
            (0, 8),
            (8, 30),
            (30, 52),
            (52, 74),
            (74, 96),
            (96, 118),
            (118, 140),
            (140, 150),
        ];
        let mut names = vec!["lead-in".to_string()];
        names.extend((1..=6).map(|k| format!("cycle {k}")));
        names.push("lead-out".into());
        let mut p = Project::new(vec![entry(a), entry(b)], names);
        p.weights = vec![vec![0.5, 0.5]; 8];
        p.order = (0..8).collect();
        p
    }

    #[test]
    fn the_order_follows_the_weights_and_a_chosen_count() {
        let mut p = walks();
        assert_eq!(cycle_counts(&p), Some(vec![4, 6]));
        assert_eq!(result_cycles(&p), Some(5));
        assert_eq!(effective_order(&p), [0, 1, 2, 4, 5, 6, 7]);
        p.weights = vec![vec![1.0, 0.0]; 8];
        assert_eq!(result_cycles(&p), Some(4));
        p.cycles = CycleChoice::Count(9);
        assert_eq!(result_cycles(&p), Some(9));
        // Off: the project's own order.
        p.cycles = CycleChoice::Off;
        assert_eq!(effective_order(&p), (0..8).collect::<Vec<_>>());
        assert_eq!(result_cycles(&p), None);
    }
}
