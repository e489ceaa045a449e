//! The timeline's rules without its drawing: which boundaries one can grab and where they may
//! go, cuts stretched onto another recording's length, orders moved and typed, and the split of
//! the primitive under the cursor.

use super::command::{Command, Edge};
use super::project::Project;

/// A boundary being dragged (shown where it would go; applied on release as one edit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryDrag {
    pub prototype: usize,
    pub primitive: usize,
    pub edge: Edge,
    pub frame: usize,
}

/// The boundaries of one prototype's cuts one can grab: (frame, primitive, edge), a boundary
/// shared by neighbours once (as the earlier one's end).
pub fn handles(cuts: &[(usize, usize)]) -> Vec<(usize, usize, Edge)> {
    let mut out = Vec::new();
    for (l, &(s, e)) in cuts.iter().enumerate() {
        let shared_start = l > 0 && cuts[l - 1].1 == s;
        if !shared_start {
            out.push((s, l, Edge::Start));
        }
        out.push((e, l, Edge::End));
    }
    out
}

/// Where a boundary may go: strictly inside its neighbours.
pub fn boundary_range(
    cuts: &[(usize, usize)],
    l: usize,
    edge: Edge,
    frames: usize,
) -> (usize, usize) {
    let (s, e) = cuts[l];
    match edge {
        Edge::Start => {
            let lo = if l > 0 && cuts[l - 1].1 == s {
                cuts[l - 1].0 + 1
            } else {
                0
            };
            (lo, e.saturating_sub(1).max(lo))
        }
        Edge::End => {
            let hi = if l + 1 < cuts.len() && cuts[l + 1].0 == e {
                cuts[l + 1].1.saturating_sub(1)
            } else {
                frames.saturating_sub(1)
            };
            ((s + 1).min(hi), hi)
        }
    }
}

/// `cuts` of a recording of `from_frames` frames stretched onto one of `to_frames` frames,
/// every primitive at least one frame long; `None` when `to_frames` is too short.
pub fn scaled_cuts(
    cuts: &[(usize, usize)],
    from_frames: usize,
    to_frames: usize,
) -> Option<Vec<(usize, usize)>> {
    if to_frames < cuts.len() + 1 || to_frames < 2 {
        return None;
    }
    let ratio = (to_frames - 1) as f64 / from_frames.saturating_sub(1).max(1) as f64;
    let last = to_frames - 1;
    let mut out: Vec<(usize, usize)> = Vec::with_capacity(cuts.len());
    for &(s, e) in cuts {
        let mut s = ((s as f64 * ratio).round() as usize).min(last - 1);
        if let Some(&(_, prev_end)) = out.last() {
            s = s.max(prev_end.min(last - 1));
        }
        let e = ((e as f64 * ratio).round() as usize).clamp(s + 1, last);
        out.push((s, e));
    }
    Some(out)
}

/// The order after moving the block at `from` to `to` (positions in the order).
pub fn moved(order: &[usize], from: usize, to: usize) -> Vec<usize> {
    let mut out = order.to_vec();
    if from < out.len() {
        let item = out.remove(from);
        out.insert(to.min(out.len()), item);
    }
    out
}

/// Primitive names typed as an order: `I C A R`, `walk, wave, walk back` (commas when names
/// have spaces), or `ICAR` when every name is one letter. `None` when a name is unknown.
pub fn parse_order(text: &str, names: &[String]) -> Option<Vec<usize>> {
    let tokens: Vec<String> = if text.contains(',') {
        text.split(',')
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty())
            .collect()
    } else {
        text.split_whitespace().map(String::from).collect()
    };
    let single_letters = names.iter().all(|n| n.chars().count() == 1);
    let tokens = if tokens.len() == 1 && single_letters {
        tokens[0].chars().map(String::from).collect()
    } else {
        tokens
    };
    if tokens.is_empty() {
        return None;
    }
    // A name several primitives share stands for them in turn (the k-th "down block" typed is
    // the k-th primitive of that name, cycling), so that the shown order parses back to itself.
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    tokens
        .iter()
        .map(|t| {
            let candidates: Vec<usize> = (0..names.len()).filter(|&i| names[i] == *t).collect();
            let k = seen.entry(t.as_str()).or_insert(0);
            let pick = candidates.get(*k % candidates.len().max(1)).copied();
            *k += 1;
            pick
        })
        .collect()
}

/// Splits the primitive of the first prototype under `frame` (else primitive `selected`, at
/// its middle) in every prototype at the same fraction of its length, named after it.
pub fn split_command(p: &Project, frame: usize, selected: usize) -> Option<Command> {
    let cuts0 = &p.prototypes.first()?.cuts;
    let l = cuts0
        .iter()
        .position(|&(s, e)| frame > s && frame < e)
        .unwrap_or(selected);
    let (s, e) = *cuts0.get(l)?;
    let r = if frame > s && frame < e {
        (frame - s) as f64 / (e - s) as f64
    } else {
        0.5
    };
    let frames: Option<Vec<usize>> = p
        .prototypes
        .iter()
        .map(|entry| {
            let (s, e) = *entry.cuts.get(l)?;
            (e > s + 1).then(|| (s + (r * (e - s) as f64).round() as usize).clamp(s + 1, e - 1))
        })
        .collect();
    let name = {
        let base = &p.primitive_names[l];
        let mut k = 2;
        let mut name = format!("{base} {k}");
        while p.primitive_names.contains(&name) {
            k += 1;
            name = format!("{base} {k}");
        }
        name
    };
    Some(Command::SplitPrimitive {
        index: l,
        frames: frames?,
        name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_boundaries_are_one_handle_and_stay_inside_their_neighbours() {
        let cuts = [(0, 10), (10, 20), (25, 40)];
        let h = handles(&cuts);
        assert_eq!(
            h,
            vec![
                (0, 0, Edge::Start),
                (10, 0, Edge::End),
                (20, 1, Edge::End),
                (25, 2, Edge::Start),
                (40, 2, Edge::End)
            ]
        );
        assert_eq!(boundary_range(&cuts, 0, Edge::End, 50), (1, 19));
        assert_eq!(boundary_range(&cuts, 2, Edge::Start, 50), (0, 39));
        assert_eq!(boundary_range(&cuts, 2, Edge::End, 50), (26, 49));
    }

    #[test]
    fn cuts_scale_onto_other_lengths() {
        let cuts = [(0, 50), (50, 99)];
        assert_eq!(
            scaled_cuts(&cuts, 100, 199),
            Some(vec![(0, 100), (100, 198)])
        );
        assert_eq!(scaled_cuts(&cuts, 100, 3), Some(vec![(0, 1), (1, 2)]));
        assert_eq!(scaled_cuts(&cuts, 100, 2), None);
    }

    #[test]
    fn orders_move_and_parse() {
        assert_eq!(moved(&[0, 1, 2, 3], 2, 1), vec![0, 2, 1, 3]);
        assert_eq!(moved(&[0, 1, 2, 3], 0, 3), vec![1, 2, 3, 0]);
        let names: Vec<String> = ["I", "C", "A", "R"].map(String::from).to_vec();
        assert_eq!(parse_order("IACR", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("I A C R", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("I, A, C, R", &names), Some(vec![0, 2, 1, 3]));
        assert_eq!(parse_order("IAXR", &names), None);
        let words: Vec<String> = ["walk", "wave", "walk back"].map(String::from).to_vec();
        assert_eq!(parse_order("walk wave walk", &words), Some(vec![0, 1, 0]));
        assert_eq!(
            parse_order("wave, walk back , walk", &words),
            Some(vec![1, 2, 0])
        );
        let kata: Vec<String> = ["block", "punch", "block"].map(String::from).to_vec();
        assert_eq!(parse_order("block punch block", &kata), Some(vec![0, 1, 2]));
        assert_eq!(parse_order("block block punch", &kata), Some(vec![0, 2, 1]));
    }
}
