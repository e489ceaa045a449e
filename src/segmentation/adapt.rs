//! Templates adapted to the performance, primitive by primitive (section 2.3's spatial
//! displacement in its simplest form: an offset and a scale per coordinate and primitive).
//!
//! Normalising each recording as a whole ([`super::refine::normalisation`]) removes what a
//! style does to every movement alike. What it does to one movement only stays: the hands
//! held higher through a whole wave, a deeper bow, a wave swung twice as far or a walk's arms
//! swinging less. So once a first alignment has placed every primitive, each template is
//! mapped onto the sequence samples placed in its primitive, coordinate by coordinate:
//!
//! - a position coordinate keeps its shape about its mean, moved to the primitive's mean and
//!   scaled to its spread;
//! - a velocity coordinate is scaled to the primitive's RMS speed in it (its level is the
//!   direction the movement goes, which is what tells primitives apart, so it is not moved);
//!
//! each scale staying within [`MAX_SCALE`] either way, and the alignment runs again with the
//! mapped templates. A template that fits its primitive keeps its shape; what changes is
//! that the style's own pose and amplitude for this primitive are no longer counted against
//! it at its boundaries. On the real cross-style evaluation, when it was introduced: 76.9 ->
//! 86.7 % of boundaries right from one template style, 85.4 -> 91.7 % from three.
//!
//! A wrong first placement adapts the templates to itself, so the mapping is tried from
//! other placements too ([`super::placement`]): 88.8 % from one style, 92.8 % from three.

use super::refine::{Feature, TemplateSamples};

/// A coordinate's spread (or RMS speed) is scaled by at most this factor, or its inverse.
pub(crate) const MAX_SCALE: f64 = 2.0;

/// Spreads and speeds (in the recording's spreads and RMS speeds, after saturation) are
/// compared raised by this, so a coordinate the template hardly moves is not scaled by what
/// is noise in the sequence, nor one the sequence holds still by what the template's noise
/// is.
const STILL: f64 = 0.05;

/// Per feature coordinate of `samples` (`fdims` values each: `fdims / 2` positions, then as
/// many velocities): the mean and spread of a position, and 0 and the RMS of a velocity.
fn moments(samples: &[Feature], fdims: usize) -> Vec<(f64, f64)> {
    let dims = fdims / 2;
    let count = (samples.len() / fdims.max(1)).max(1) as f64;
    (0..fdims)
        .map(|c| {
            let values = || samples.chunks_exact(fdims).map(move |s| f64::from(s[c]));
            let mean = if c < dims {
                values().sum::<f64>() / count
            } else {
                0.0
            };
            let spread = (values().map(|v| (v - mean).powi(2)).sum::<f64>() / count).sqrt();
            (mean, spread)
        })
        .collect()
}

/// `template` mapped onto `target`'s moments ([`moments`]).
fn mapped(template: &TemplateSamples, target: &[(f64, f64)], fdims: usize) -> TemplateSamples {
    let own = moments(&template.values, fdims);
    let maps: Vec<(f64, f64, f64)> = own
        .iter()
        .zip(target)
        .map(|(&(mean, spread), &(to_mean, to_spread))| {
            let scale = ((to_spread + STILL) / (spread + STILL)).clamp(1.0 / MAX_SCALE, MAX_SCALE);
            (mean, to_mean, scale)
        })
        .collect();
    let mut values = template.values.clone();
    for sample in values.chunks_exact_mut(fdims) {
        for (v, &(mean, to_mean, scale)) in sample.iter_mut().zip(&maps) {
            *v = (to_mean + scale * (f64::from(*v) - mean)) as Feature;
        }
    }
    TemplateSamples {
        values,
        cycle: template.cycle.clone(),
        surcharge: template.surcharge,
    }
}

/// Each level's templates mapped onto the sequence samples `placed[l]` (first and last,
/// inclusive, clamped to the sequence) that a first alignment gave level l. An empty
/// sequence leaves them as they are.
pub(crate) fn adapted(
    levels: &[Vec<TemplateSamples>],
    seq: &[Feature],
    fdims: usize,
    placed: &[(usize, usize)],
) -> Vec<Vec<TemplateSamples>> {
    let n = seq.len() / fdims.max(1);
    levels
        .iter()
        .zip(placed)
        .map(|(templates, &(first, last))| {
            if n == 0 {
                return templates.iter().map(TemplateSamples::clone).collect();
            }
            let last = last.min(n - 1);
            let first = first.min(last);
            let target = moments(&seq[first * fdims..(last + 1) * fdims], fdims);
            templates
                .iter()
                .map(|t| mapped(t, &target, fdims))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn template(values: Vec<Feature>) -> TemplateSamples {
        TemplateSamples {
            values,
            cycle: None,
            surcharge: 0.0,
        }
    }

    proptest! {
        /// A template mapped onto its own samples is itself. Mapped onto other samples (here
        /// a moved and scaled copy of it), each position gets their mean, and each coordinate
        /// its spread scaled as the mapping promises (the ratio of spreads raised by STILL,
        /// within MAX_SCALE); velocities keep their sign.
        #[test]
        fn mapping_matches_the_target_moments(
            pairs in prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0), 4..20),
            offset in -1.0f32..1.0,
            scale in 0.3f32..3.0,
        ) {
            // One position and one velocity coordinate a sample.
            let fdims = 2;
            let values: Vec<Feature> = pairs.iter().flat_map(|&(p, v)| [p, v]).collect();
            let last = pairs.len() - 1;
            let same = adapted(&[vec![template(values.clone())]], &values, fdims, &[(0, last)]);
            for (a, b) in same[0][0].values.iter().zip(&values) {
                prop_assert!((a - b).abs() < 1e-4);
            }
            let copy: Vec<Feature> =
                pairs.iter().flat_map(|&(p, v)| [offset + scale * p, scale * v]).collect();
            let to = adapted(&[vec![template(values.clone())]], &copy, fdims, &[(0, last)]);
            let (own, target, got) = (
                moments(&values, fdims),
                moments(&copy, fdims),
                moments(&to[0][0].values, fdims),
            );
            prop_assert!((got[0].0 - target[0].0).abs() < 1e-4);
            for c in 0..fdims {
                let promised = ((target[c].1 + STILL) / (own[c].1 + STILL))
                    .clamp(1.0 / MAX_SCALE, MAX_SCALE);
                prop_assert!((got[c].1 - promised * own[c].1).abs() < 1e-3);
            }
            for (a, b) in to[0][0].values.iter().zip(&values).skip(1).step_by(2) {
                prop_assert!(a * b >= 0.0);
            }
        }
    }

    /// Each level is mapped onto its own placement; a placement past the sequence's end is
    /// clamped to it.
    #[test]
    fn each_level_maps_onto_its_own_samples() {
        // Position then velocity; the first half of the sequence sits at 1, the second at -1.
        let seq: Vec<Feature> = (0..20)
            .flat_map(|i| {
                let p = if i < 10 { 1.0 } else { -1.0 };
                [p + 0.1 * (i % 2) as Feature, 0.5]
            })
            .collect();
        let levels = vec![
            vec![template(vec![0.0, 0.2, 0.1, 0.2])],
            vec![template(vec![0.0, 0.2, 0.1, 0.2])],
        ];
        let out = adapted(&levels, &seq, 2, &[(0, 9), (10, 400)]);
        let first = moments(&out[0][0].values, 2);
        let second = moments(&out[1][0].values, 2);
        assert!((first[0].0 - 1.05).abs() < 1e-5, "{first:?}");
        assert!((second[0].0 + 0.95).abs() < 1e-5, "{second:?}");
        // The velocity's RMS goes from 0.2 towards 0.5 (raised by STILL, within the limit).
        let expected = 0.2 * ((0.5 + STILL) / (0.2 + STILL)).min(MAX_SCALE);
        assert!((first[1].1 - expected).abs() < 1e-5, "{first:?}");
        // Velocity levels are scaled, not moved: the sign stays.
        assert!(out[0][0].values.chunks_exact(2).all(|s| s[1] > 0.0));
        // Nothing to map onto: the templates as they were.
        let none = adapted(&levels, &[], 2, &[(0, 9), (10, 400)]);
        assert_eq!(none[1][0].values, levels[1][0].values);
    }
}
