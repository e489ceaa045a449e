//! Presentation mode's controls without their drawing: one axis along chosen prototypes (the
//! kata's karatekas in the order of skill: "skill: white belt → black belt"), a position on it
//! that the arrow keys move and that may go beyond its ends (extrapolation, weights outside
//! [0, 1]), and presets on the number keys, among them LC 2 of Fig. 4 ("starts as a beginner and
//! improves with every technique").

use super::command::Command;

/// How far one arrow key moves along the axis (a twentieth of it).
pub const STEP: f64 = 0.05;
/// How far beyond its ends the axis goes (extrapolation).
pub const BEYOND: f64 = 0.5;

/// Prototypes in order along one axis, and a position on it: 0 at the first, 1 at the last,
/// between two neighbours a blend of just those two.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Prototype indices, in order along the axis (at least two).
    pub prototypes: Vec<usize>,
    pub position: f64,
}

/// A preset on a number key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Preset {
    /// Every primitive at one position.
    At(f64),
    /// From the start of the axis in the first primitive to its end in the last, in even steps
    /// (LC 2 of Fig. 4: a beginner who improves with every technique).
    Improving,
    /// Every prototype the same weight.
    Equal,
}

/// The presets, by number key (1-6).
pub const PRESETS: [(Preset, &str); 6] = [
    (Preset::At(0.0), "the first"),
    (Preset::At(0.5), "half way"),
    (Preset::At(1.0), "the last"),
    (Preset::Improving, "improves with every primitive (LC 2)"),
    (Preset::At(1.25), "beyond the last (extrapolated)"),
    (Preset::Equal, "all equal"),
];

impl Axis {
    /// Every prototype of a project of `prototypes`, in its order, at `position`.
    pub fn all(prototypes: usize, position: f64) -> Self {
        Self {
            prototypes: (0..prototypes).collect(),
            position,
        }
    }

    /// Moves `steps` arrow presses along the axis, at most [`BEYOND`] past either end.
    pub fn step(&mut self, steps: i32) {
        self.position = (self.position + f64::from(steps) * STEP).clamp(-BEYOND, 1.0 + BEYOND);
    }

    /// Whether the position lies beyond an end (the weights extrapolate).
    pub fn extrapolated(&self) -> bool {
        !(0.0..=1.0).contains(&self.position)
    }

    /// The weights of `count` prototypes at `position` along the axis: piecewise linear between
    /// neighbours (they sum to 1), continued linearly past the ends.
    pub fn weights_at(&self, count: usize, position: f64) -> Vec<f64> {
        let mut w = vec![0.0; count];
        let chain: Vec<usize> = self
            .prototypes
            .iter()
            .copied()
            .filter(|&p| p < count)
            .collect();
        match chain.as_slice() {
            [] => {}
            [only] => w[*only] = 1.0,
            _ => {
                let segments = (chain.len() - 1) as f64;
                let x = position * segments;
                // The segment the position lies on, the first or last one beyond the ends.
                let k = (x.floor().max(0.0) as usize).min(chain.len() - 2);
                let t = x - k as f64;
                w[chain[k]] += 1.0 - t;
                w[chain[k + 1]] += t;
            }
        }
        w
    }

    /// The edit that puts every primitive at the current position.
    pub fn command(&self, count: usize) -> Command {
        Command::SetWeights {
            primitive: None,
            weights: self.weights_at(count, self.position),
        }
    }

    /// The edit of `preset` for a project of `count` prototypes and `primitives` primitives
    /// (the position follows an `At` preset).
    pub fn apply_preset(&mut self, preset: Preset, count: usize, primitives: usize) -> Command {
        match preset {
            Preset::At(position) => {
                self.position = position;
                self.command(count)
            }
            Preset::Improving => Command::Batch(
                (0..primitives)
                    .map(|l| Command::SetWeights {
                        primitive: Some(l),
                        weights: self.weights_at(
                            count,
                            l as f64 / primitives.saturating_sub(1).max(1) as f64,
                        ),
                    })
                    .collect(),
            ),
            Preset::Equal => Command::SetWeights {
                primitive: None,
                weights: super::presets::equal(count),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_blends_neighbours_and_extrapolates_past_its_ends() {
        let axis = Axis::all(7, 0.0);
        assert_eq!(axis.weights_at(7, 0.0), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(axis.weights_at(7, 1.0), [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        // Half way between the 4th and 5th (levels 4 and 5 of 7: position 3.5 / 6).
        let w = axis.weights_at(7, 3.5 / 6.0);
        assert!(
            (w[3] - 0.5).abs() < 1e-12 && (w[4] - 0.5).abs() < 1e-12,
            "{w:?}"
        );
        // Beyond the last: the last pair extrapolated, still summing to 1.
        let w = axis.weights_at(7, 1.0 + 1.0 / 6.0);
        assert!(
            (w[5] + 1.0).abs() < 1e-12 && (w[6] - 2.0).abs() < 1e-12,
            "{w:?}"
        );
        for x in [-0.4, 0.1, 0.37, 0.9, 1.3] {
            assert!((axis.weights_at(7, x).iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // A chosen order: the third prototype first.
        let chosen = Axis {
            prototypes: vec![2, 0],
            position: 0.25,
        };
        assert_eq!(chosen.weights_at(3, 0.25), [0.25, 0.0, 0.75]);
    }

    #[test]
    fn arrows_step_and_stop_past_the_ends_and_presets_make_commands() {
        let mut axis = Axis::all(3, 0.5);
        axis.step(2);
        assert!((axis.position - 0.6).abs() < 1e-12);
        axis.step(1000);
        assert_eq!(axis.position, 1.0 + BEYOND);
        assert!(axis.extrapolated());
        let c = axis.apply_preset(Preset::Improving, 3, 5);
        let Command::Batch(rows) = c else {
            panic!("one command per primitive");
        };
        assert_eq!(rows.len(), 5);
        assert_eq!(
            rows[0],
            Command::SetWeights {
                primitive: Some(0),
                weights: vec![1.0, 0.0, 0.0]
            }
        );
        assert_eq!(
            rows[4],
            Command::SetWeights {
                primitive: Some(4),
                weights: vec![0.0, 0.0, 1.0]
            }
        );
        assert_eq!(
            axis.apply_preset(Preset::At(1.0), 3, 5),
            Command::SetWeights {
                primitive: None,
                weights: vec![0.0, 0.0, 1.0]
            }
        );
        assert_eq!(axis.position, 1.0);
    }
}
