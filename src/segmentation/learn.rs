//! Templates learned from a batch (section 2.2's templates, cut automatically): the primitives
//! that one sequence's segmentation found with a high confidence become cut examples for the
//! other sequences of the same batch, which are then segmented again with them beside the
//! hand-cut templates ([`super::segment_with_learned_templates`]): they help find where each
//! primitive is, and where the boundaries are placed the hand-cut ones are preferred.
//!
//! Examples of other performers and styles are what make templates hold on a new performance
//! (on the real cross-style evaluation, templates cut by hand from three styles place 92.8 % of
//! the boundaries right against 88.7 % from one; README), and a batch of many takes holds such
//! examples already. A sequence never learns from itself: its own first answer fits it best,
//! right or wrong. Only the most confident examples of each primitive are kept, so memory stays
//! bounded by the primitives times the sets, whatever the batch's size.

use serde::{Deserialize, Serialize};

use super::{Segment, Segmentation, SegmentationError, SegmentationParams, Template};

/// How a batch learns from itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LearnParams {
    /// A found primitive (the lesser of its boundaries' confidences) at least this sure is an
    /// example for the others.
    pub min_confidence: f64,
    /// Learned template sets per sequence, beside the hand-cut ones: set k holds each
    /// primitive's k-th most confident example from another sequence.
    pub sets: usize,
}

impl Default for LearnParams {
    /// An example is a primitive neither of whose boundaries is doubtful
    /// ([`super::DOUBTFUL_CONFIDENCE`]), four per primitive. On the real cross-style
    /// evaluation (one hand-cut style, 210 sequences, 652 of 735 boundaries right without
    /// learning): 694 with these; at a confidence of 0.1 / 0.2 / 0.4 / 0.5 / 0.7: 693 / 693 /
    /// 697 / 690 / 678; at 0.5 with two or eight sets 679 and 690 (690 with four).
    fn default() -> Self {
        Self {
            min_confidence: super::DOUBTFUL_CONFIDENCE,
            sets: 4,
        }
    }
}

/// At most this many learned sets (each is one more alignment per sequence).
pub const MAX_LEARNED_SETS: usize = 16;

impl LearnParams {
    /// Checks the settings, naming the one out of range.
    pub fn validate(&self) -> Result<(), SegmentationError> {
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return Err(SegmentationError::BadLearnParams {
                name: "min_confidence",
                value: self.min_confidence,
            });
        }
        if !(1..=MAX_LEARNED_SETS).contains(&self.sets) {
            return Err(SegmentationError::BadLearnParams {
                name: "sets",
                value: self.sets as f64,
            });
        }
        Ok(())
    }
}

/// A primitive found in one sequence of a batch, sure enough to stand for it in the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Example {
    /// Which primitive: a label shared across the batch (the template's index, or an action).
    pub primitive: usize,
    /// Which sequence of the batch it was found in.
    pub sequence: usize,
    /// Where it moves there (frames, inclusive), as [`super::Segmentation::segments`] has it.
    pub start: usize,
    pub end: usize,
    pub confidence: f64,
}

/// The examples a segmentation of batch sequence `sequence` offers (its `segments` with
/// their `confidence`s, as [`super::Segmentation`] has them): every primitive with a confidence of at
/// least `min_confidence`; `primitives[l]` labels its l-th primitive.
pub fn examples(
    segments: &[Segment],
    confidence: &[f64],
    primitives: &[usize],
    sequence: usize,
    min_confidence: f64,
) -> Vec<Example> {
    segments
        .iter()
        .zip(confidence)
        .zip(primitives)
        .filter(|((s, &c), _)| c >= min_confidence && s.end > s.start)
        .map(|((s, &confidence), &primitive)| Example {
            primitive,
            sequence,
            start: s.start,
            end: s.end,
            confidence,
        })
        .collect()
}

/// Per primitive, the `sets + 1` most confident of `examples` (the earlier sequence first
/// among equals), so that every sequence has `sets` from the others whatever it offered
/// itself; ordered by primitive, then confidence.
pub fn best_examples(examples: impl IntoIterator<Item = Example>, sets: usize) -> Vec<Example> {
    let mut all: Vec<Example> = examples.into_iter().collect();
    all.sort_by(preferred);
    let mut kept: Vec<Example> = Vec::with_capacity(all.len());
    for e in all {
        let same = kept
            .iter()
            .rev()
            .take_while(|k| k.primitive == e.primitive)
            .count();
        if same <= sets {
            kept.push(e);
        }
    }
    kept
}

/// The order [`best_examples`] keeps examples in (and [`learned_sets`] reads them in): by
/// primitive, then the most confident first, then the earlier sequence.
pub fn preferred(a: &Example, b: &Example) -> std::cmp::Ordering {
    a.primitive
        .cmp(&b.primitive)
        .then(b.confidence.total_cmp(&a.confidence))
        .then(a.sequence.cmp(&b.sequence))
}

/// The template of `example`, cut from its sequence's κ (`kappa`, `dims` coordinates at
/// `fps`) as a hand cut would be ([`super::templates_from_cuts`]).
pub fn example_template(
    kappa: &[f64],
    dims: usize,
    fps: f64,
    example: &Example,
    params: &SegmentationParams,
) -> Result<Template, SegmentationError> {
    super::templates_from_cuts(kappa, dims, fps, &[(example.start, example.end)], params)?
        .pop()
        .ok_or(SegmentationError::NoTemplates)
}

/// What a batch learned: its best examples ([`best_examples`]) that could be cut into
/// templates, each with its template, in [`preferred`] order (which [`learned_sets`] reads).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Learned {
    pub examples: Vec<Example>,
    pub templates: Vec<Template>,
    /// Examples that could not be cut (their sequence could not be read again, or the cut
    /// failed), left out.
    pub lost: usize,
}

impl Learned {
    /// From examples paired with their templates (`None`: it could not be cut), in any order.
    pub fn from_cut(mut cut: Vec<(Example, Option<Template>)>) -> Self {
        cut.sort_by(|a, b| preferred(&a.0, &b.0));
        let lost = cut.iter().filter(|(_, t)| t.is_none()).count();
        let (examples, templates) = cut.into_iter().filter_map(|(e, t)| Some((e, t?))).unzip();
        Self {
            examples,
            templates,
            lost,
        }
    }

    /// What the first round of a batch held in memory teaches: `found[i]` is sequence i's
    /// segmentation with its hand-cut templates and its primitives' labels (`None` where it
    /// failed); their [`examples`] at `params.min_confidence`, the [`best_examples`] kept, each
    /// cut by `template_of`.
    pub fn from_first_round<'a>(
        found: impl IntoIterator<Item = Option<(&'a Segmentation, &'a [usize])>>,
        params: &LearnParams,
        template_of: impl FnMut(&Example) -> Option<Template>,
    ) -> Self {
        let examples = found.into_iter().enumerate().flat_map(|(i, found)| {
            found.map_or_else(Vec::new, |(r, primitives)| {
                examples(
                    &r.segments,
                    &r.confidence,
                    primitives,
                    i,
                    params.min_confidence,
                )
            })
        });
        Self::cut(best_examples(examples, params.sets), template_of)
    }

    /// Each of `examples` cut by `template_of`.
    pub fn cut(
        examples: Vec<Example>,
        mut template_of: impl FnMut(&Example) -> Option<Template>,
    ) -> Self {
        Self::from_cut(
            examples
                .into_iter()
                .map(|e| {
                    let t = template_of(&e);
                    (e, t)
                })
                .collect(),
        )
    }

    /// The learned template sets of batch sequence `sequence` ([`learned_sets`]).
    pub fn for_sequence(
        &self,
        sequence: usize,
        primitives: &[usize],
        fallback: &[Template],
        sets: usize,
    ) -> LearnedSets {
        learned_sets(
            &self.examples,
            &self.templates,
            sequence,
            primitives,
            fallback,
            sets,
        )
    }

    /// The batch sequences examples came from, ascending, each once.
    pub fn sources(&self) -> Vec<usize> {
        distinct(self.examples.iter().map(|e| e.sequence))
    }

    /// The primitives examples were found of, ascending, each once.
    pub fn primitives(&self) -> Vec<usize> {
        distinct(self.examples.iter().map(|e| e.primitive))
    }
}

/// `values` ascending, each once.
fn distinct(values: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut out: Vec<usize> = values.collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Template sets learned for one sequence, and where each template came from.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedSets {
    /// Per set, one template per primitive of the sequence.
    pub sets: Vec<Vec<Template>>,
    /// Per set and primitive, the batch sequence its template was cut from; `None` where the
    /// set holds the hand-cut template for want of an example.
    pub from: Vec<Vec<Option<usize>>>,
}

impl LearnedSets {
    /// The batch sequences any of its templates were cut from, ascending, each once.
    pub fn sources(&self) -> Vec<usize> {
        distinct(self.from.iter().flatten().flatten().copied())
    }
}

/// The learned template sets for batch sequence `sequence`, whose primitives are labelled
/// `primitives`: set k holds, per primitive, the k-th most confident example of it from another
/// sequence (`examples[i]` made into `templates[i]`, as [`best_examples`] orders them), or the
/// hand-cut `fallback[l]` where there are fewer. A set without any learned template is left
/// out; at most `sets` sets; none unless `fallback` has a template per primitive.
pub fn learned_sets(
    examples: &[Example],
    templates: &[Template],
    sequence: usize,
    primitives: &[usize],
    fallback: &[Template],
    sets: usize,
) -> LearnedSets {
    let mut out = LearnedSets {
        sets: Vec::new(),
        from: Vec::new(),
    };
    if fallback.len() < primitives.len() {
        return out;
    }
    for k in 0..sets {
        let picked: Vec<Option<usize>> = primitives
            .iter()
            .map(|&p| {
                examples
                    .iter()
                    .enumerate()
                    .filter(|(i, e)| {
                        e.primitive == p && e.sequence != sequence && *i < templates.len()
                    })
                    .nth(k)
                    .map(|(i, _)| i)
            })
            .collect();
        if picked.iter().all(Option::is_none) {
            break;
        }
        out.sets.push(
            picked
                .iter()
                .zip(fallback)
                .map(|(i, hand)| i.map_or(hand, |i| &templates[i]).clone())
                .collect(),
        );
        out.from.push(
            picked
                .iter()
                .map(|i| i.map(|i| examples[i].sequence))
                .collect(),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(primitive: usize, sequence: usize, confidence: f64) -> Example {
        Example {
            primitive,
            sequence,
            start: 10 * sequence,
            end: 10 * sequence + 5,
            confidence,
        }
    }

    #[test]
    fn only_sure_primitives_are_examples() {
        let seg = |start, end| Segment {
            primitive: 0,
            start,
            end,
            delta: 0.1,
        };
        let segments = vec![seg(0, 10), seg(12, 20), seg(20, 20)];
        let confidence = [0.9, 0.4, 0.8];
        // The third is sure but empty: no example.
        let e = examples(&segments, &confidence, &[7, 8, 9], 3, 0.5);
        assert_eq!(
            e,
            vec![Example {
                primitive: 7,
                sequence: 3,
                start: 0,
                end: 10,
                confidence: 0.9
            }]
        );
        assert_eq!(
            examples(&segments, &confidence, &[7, 8, 9], 3, 0.3).len(),
            2
        );
    }

    #[test]
    fn the_best_examples_are_kept_per_primitive_and_a_sequence_never_learns_from_itself() {
        let all = vec![
            example(0, 0, 0.6),
            example(0, 1, 1.0),
            example(0, 2, 1.0),
            example(0, 3, 0.9),
            example(1, 3, 0.7),
        ];
        let best = best_examples(all, 2);
        let kept: Vec<(usize, usize)> = best.iter().map(|e| (e.primitive, e.sequence)).collect();
        // Three of primitive 0 (sets + 1), the earlier sequence first among equals.
        assert_eq!(kept, vec![(0, 1), (0, 2), (0, 3), (1, 3)]);
        let kappa: Vec<f64> = (0..60).map(|i| ((i as f64) * 0.3).sin()).collect();
        let template = |start: usize| {
            let params = SegmentationParams::default();
            crate::segmentation::templates_from_cuts(
                &kappa,
                1,
                30.0,
                &[(start, start + 20)],
                &params,
            )
            .unwrap()
            .remove(0)
        };
        let templates: Vec<Template> = (0..best.len()).map(|i| template(i * 5)).collect();
        let hand = vec![template(30), template(35)];
        // Sequence 1: its own example of primitive 0 is skipped; primitive 1 has one example
        // (from sequence 3), then the hand-cut template stands in.
        let learned = learned_sets(&best, &templates, 1, &[0, 1], &hand, 4);
        assert_eq!(
            learned.from,
            vec![vec![Some(2), Some(3)], vec![Some(3), None]]
        );
        assert_eq!(learned.sets[0][0], templates[1]);
        assert_eq!(learned.sets[1][1], hand[1]);
        assert_eq!(learned.sources(), vec![2, 3]);
        // Sequence 3 offered primitive 1's only example: nothing to learn for it there.
        let learned = learned_sets(&best, &templates, 3, &[1], &hand[1..], 4);
        assert!(learned.sets.is_empty());
        // At most `sets`.
        assert_eq!(
            learned_sets(&best, &templates, 0, &[0], &hand, 1)
                .sets
                .len(),
            1
        );
    }

    /// Examples cut in any order come back in preference order; those that could not be cut
    /// are counted and left out, and the sets read only the others.
    #[test]
    fn what_was_learned_is_kept_in_preference_order_without_what_could_not_be_cut() {
        let kappa: Vec<f64> = (0..60).map(|i| ((i as f64) * 0.3).sin()).collect();
        let template = |start: usize| {
            crate::segmentation::templates_from_cuts(
                &kappa,
                1,
                30.0,
                &[(start, start + 20)],
                &SegmentationParams::default(),
            )
            .unwrap()
            .remove(0)
        };
        let best = best_examples(
            vec![
                example(0, 1, 0.9),
                example(0, 2, 0.8),
                example(1, 3, 0.7),
                example(1, 0, 0.95),
            ],
            2,
        );
        // Sequence 2 cannot be read again.
        let learned = Learned::cut(best.clone(), |e| {
            (e.sequence != 2).then(|| template(e.sequence * 5))
        });
        assert_eq!(learned.lost, 1);
        let kept: Vec<(usize, usize)> = learned
            .examples
            .iter()
            .map(|e| (e.primitive, e.sequence))
            .collect();
        assert_eq!(kept, vec![(0, 1), (1, 0), (1, 3)]);
        assert_eq!(learned.templates[2], template(15));
        assert_eq!(learned.sources(), vec![0, 1, 3]);
        assert_eq!(learned.primitives(), vec![0, 1]);
        let mut shuffled: Vec<(Example, Option<Template>)> = best
            .iter()
            .rev()
            .map(|e| (*e, (e.sequence != 2).then(|| template(e.sequence * 5))))
            .collect();
        shuffled.swap(0, 2);
        assert_eq!(Learned::from_cut(shuffled), learned);
        let hand = vec![template(30), template(35)];
        let sets = learned.for_sequence(1, &[0, 1], &hand, 2);
        assert_eq!(sets.from, vec![vec![None, Some(0)], vec![None, Some(3)]]);
    }

    proptest::proptest! {
        /// Whatever the examples: at most `sets + 1` kept per primitive, in preference order;
        /// a sequence's learned sets never hold its own examples, are at most `sets`, and
        /// have a template for every primitive.
        #[test]
        fn learned_sets_never_come_from_the_sequence_itself(
            raw in proptest::collection::vec((0usize..3, 0usize..5, 0.0f64..=1.0), 0..40),
            sets in 1usize..5,
        ) {
            let all: Vec<Example> = raw
                .iter()
                .map(|&(p, s, c)| Example { primitive: p, sequence: s, start: 0, end: 1, confidence: c })
                .collect();
            let best = best_examples(all, sets);
            for p in 0..3 {
                proptest::prop_assert!(best.iter().filter(|e| e.primitive == p).count() <= sets + 1);
            }
            proptest::prop_assert!(best.windows(2).all(|w| preferred(&w[0], &w[1]).is_le()));
            let kappa: Vec<f64> = (0..40).map(|i| (i as f64 * 0.3).sin()).collect();
            let params = SegmentationParams::default();
            let one = crate::segmentation::templates_from_cuts(&kappa, 1, 30.0, &[(0, 20)], &params)
                .unwrap()
                .remove(0);
            let templates = vec![one.clone(); best.len()];
            let hand = vec![one; 3];
            for sequence in 0..5 {
                let learned = learned_sets(&best, &templates, sequence, &[0, 1, 2], &hand, sets);
                proptest::prop_assert!(learned.sets.len() <= sets);
                proptest::prop_assert_eq!(learned.sets.len(), learned.from.len());
                for (set, from) in learned.sets.iter().zip(&learned.from) {
                    proptest::prop_assert_eq!(set.len(), 3);
                    proptest::prop_assert!(from.iter().flatten().all(|&s| s != sequence));
                    proptest::prop_assert!(from.iter().any(Option::is_some));
                }
            }
        }
    }

    #[test]
    fn settings_out_of_range_are_named() {
        assert!(LearnParams::default().validate().is_ok());
        for (p, name) in [
            (
                LearnParams {
                    min_confidence: f64::NAN,
                    ..LearnParams::default()
                },
                "min_confidence",
            ),
            (
                LearnParams {
                    sets: 0,
                    ..LearnParams::default()
                },
                "sets",
            ),
            (
                LearnParams {
                    sets: MAX_LEARNED_SETS + 1,
                    ..LearnParams::default()
                },
                "sets",
            ),
        ] {
            match p.validate() {
                Err(SegmentationError::BadLearnParams { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{other:?}"),
            }
        }
    }
}
