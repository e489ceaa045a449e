//! Automatic segmentation of a project's prototypes from a template prototype (section 2.2), as
//! the editor runs it in the background: the template's cuts give the templates, every other
//! prototype is segmented against them by aligning whole trajectories
//! ([`crate::segmentation::segment_with_templates`], with a confidence per boundary), and eqs.
//! 1-4's δ curves (Fig. 8) and feature alignments are kept for the inspector. Also the
//! key-feature frames that boundaries snap to, and a guess of characteristic points from
//! point names.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::features::{key_features, parse_point_specs, reduced_trajectory};
use crate::motion::names::{side_and_part, Side};
use crate::motion::Motion;
use crate::segmentation::learn::{self, LearnParams};
use crate::segmentation::{
    boundary_frame, segment_sequence, segment_with_learned_templates, templates_from_cuts,
    Segmentation, SegmentationParams, Template, WindowMatch,
};

/// A proposed segmentation of one prototype, with what the inspector shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    pub prototype: usize,
    /// One `(start, end)` per primitive, where it moves (a pause between two belongs to
    /// neither).
    pub cuts: Vec<(usize, usize)>,
    /// δ of eq. 4 of each primitive's match by eqs. 1-4 alone (empty when they could not
    /// place the primitives).
    pub deltas: Vec<f64>,
    /// Per primitive, δ at every window position (Fig. 8; empty as `deltas`).
    pub curves: Vec<Vec<WindowMatch>>,
    /// Frames of the prototype's key features (the `matched` indices of [`WindowMatch`]).
    pub sequence_features: Vec<usize>,
    /// Per primitive, frames of the template's key features.
    pub template_features: Vec<Vec<usize>>,
    /// How sure each boundary between primitives l and l + 1 is
    /// ([`crate::segmentation::Segmentation::boundary_confidence`]).
    pub boundary_confidences: Vec<f64>,
    /// Per boundary, where the best segmentation with it elsewhere puts it, as the end of the
    /// primitive before and the start of the next: one frame as the core gives it
    /// ([`crate::segmentation::Segmentation::boundary_alternative`]), the proposal's own pause
    /// once the user swapped the two ([`Proposal::swap_alternative`]).
    pub boundary_alternatives: Vec<Option<(usize, usize)>>,
    /// With learning, the prototypes (project indices, ascending) whose surely found
    /// primitives helped segment this one, empty when none was sure enough; `None` without
    /// learning.
    pub learned_from: Option<Vec<usize>>,
}

/// Boundaries below this confidence are doubtful by default: the editor marks and lists them.
pub use crate::segmentation::DOUBTFUL_CONFIDENCE;

/// A boundary of a proposal to inspect: between primitives `after` and `after + 1`, at `frame`,
/// or else (the best segmentation that puts it elsewhere) at `alternative`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubtfulBoundary {
    pub after: usize,
    pub frame: usize,
    pub confidence: f64,
    pub alternative: Option<usize>,
}

impl DoubtfulBoundary {
    /// How the editor lists it, for prototype `prototype` with primitives named
    /// `primitive_names`: `walk_sad: wave | turn at frame 818, confidence 0.24, else at 790`.
    pub fn describe(&self, prototype: &str, primitive_names: &[String]) -> String {
        let name = |i: usize| primitive_names.get(i).map_or("?", String::as_str);
        let alternative = self
            .alternative
            .map_or_else(String::new, |f| format!(", else at {f}"));
        format!(
            "{prototype}: {} | {} at frame {}, confidence {:.2}{alternative}",
            name(self.after),
            name(self.after + 1),
            self.frame,
            self.confidence
        )
    }
}

impl Proposal {
    /// The boundaries between neighbouring primitives whose confidence is below `threshold`,
    /// each in the middle of any pause between them ([`boundary_frame`]).
    pub fn doubtful_boundaries(&self, threshold: f64) -> Vec<DoubtfulBoundary> {
        self.boundary_confidences
            .iter()
            .enumerate()
            .filter(|(_, c)| **c < threshold)
            .filter_map(|(after, &confidence)| {
                let (before, next) = (self.cuts.get(after)?, self.cuts.get(after + 1)?);
                Some(DoubtfulBoundary {
                    after,
                    frame: boundary_frame(before.1, next.0),
                    confidence,
                    alternative: self
                        .boundary_alternatives
                        .get(after)
                        .copied()
                        .flatten()
                        .map(|(end, start)| boundary_frame(end, start)),
                })
            })
            .collect()
    }

    /// Whether boundary `after` (between primitives `after` and `after + 1`) can move to its
    /// alternative without crossing its neighbours: the alternative must leave both primitives
    /// at least one frame. The error says why not, for the user.
    pub fn alternative_fits(&self, after: usize) -> Result<(usize, usize), String> {
        let (Some(&(start, _)), Some(&(_, end))) = (self.cuts.get(after), self.cuts.get(after + 1))
        else {
            return Err(format!("no boundary after primitive {after}"));
        };
        let Some((alt_end, alt_start)) = self.boundary_alternatives.get(after).copied().flatten()
        else {
            return Err(format!(
                "boundary after primitive {after} has no alternative"
            ));
        };
        if alt_end <= start || alt_start >= end || alt_end > alt_start {
            return Err(format!(
                "the alternative at frame {} leaves no room between frames {start} and {end}, \
                 where the primitives beside it start and end (the segmentation that puts it \
                 there also moves them): drag the boundary on the timeline instead",
                boundary_frame(alt_end, alt_start)
            ));
        }
        Ok((alt_end, alt_start))
    }

    /// Moves boundary `after` to its alternative, and makes the pause it had the alternative,
    /// so that a second swap restores the proposal exactly. Its confidence, the margin between
    /// the two places, stays.
    pub fn swap_alternative(&mut self, after: usize) -> Result<(), String> {
        let (alt_end, alt_start) = self.alternative_fits(after)?;
        let was = (self.cuts[after].1, self.cuts[after + 1].0);
        self.cuts[after].1 = alt_end;
        self.cuts[after + 1].0 = alt_start;
        self.boundary_alternatives[after] = Some(was);
        Ok(())
    }
}

/// κ of `motion` for characteristic points such as `RFIN-RSHO` (names or differences).
pub fn kappa(motion: &Motion, points: &[String]) -> Result<(Vec<f64>, usize), String> {
    let refs: Vec<&str> = points.iter().map(String::as_str).collect();
    let specs = parse_point_specs(motion, &refs).map_err(|e| format!("{}: {e}", motion.name))?;
    let kappa = reduced_trajectory(motion, &specs).map_err(|e| format!("{}: {e}", motion.name))?;
    Ok((kappa, specs.len() * 3))
}

/// Frames of `motion`'s key features (zero-velocity points, first and last frame).
pub fn key_feature_frames(
    motion: &Motion,
    points: &[String],
    params: &SegmentationParams,
) -> Result<Vec<usize>, String> {
    let (kappa, dims) = kappa(motion, points)?;
    let (features, _) = key_features(&kappa, dims, motion.fps(), &params.features)
        .map_err(|e| format!("{}: {e}", motion.name))?;
    Ok(features.frames)
}

/// The nearest of `features` to `frame` within `reach` frames.
pub fn snap(frame: usize, features: &[usize], reach: usize) -> Option<usize> {
    features
        .iter()
        .copied()
        .filter(|f| f.abs_diff(frame) <= reach)
        .min_by_key(|f| f.abs_diff(frame))
}

/// Segments every prototype in `sequences` (index, motion) from `template` cut at
/// `template_cuts`. With `learn`, the prototypes are segmented twice, the second time with the
/// primitives the other prototypes got surely helping to find each one's
/// ([`crate::segmentation::learn`]). `progress` counts finished segmentations (one or two per
/// prototype). Each prototype fails on its own.
pub fn segment_prototypes(
    template: &Motion,
    template_cuts: &[(usize, usize)],
    sequences: &[(usize, Motion)],
    points: &[String],
    params: &SegmentationParams,
    learn: Option<LearnParams>,
    progress: &AtomicUsize,
) -> Result<Vec<Result<Proposal, String>>, String> {
    if let Some(p) = &learn {
        p.validate().map_err(|e| e.to_string())?;
    }
    let (t_kappa, dims) = kappa(template, points)?;
    let templates: Vec<Template> =
        templates_from_cuts(&t_kappa, dims, template.fps(), template_cuts, params)
            .map_err(|e| format!("template {}: {e}", template.name))?;
    let template_features: Vec<Vec<usize>> = templates
        .iter()
        .map(|t| t.features.frames.clone())
        .collect();
    let sets = std::slice::from_ref(&templates);
    let kappas: Vec<Result<Vec<f64>, String>> = sequences
        .iter()
        .map(|(_, motion)| {
            let (k, d) = kappa(motion, points)?;
            if d != dims {
                return Err(format!("{}: {d} coordinates, template {dims}", motion.name));
            }
            Ok(k)
        })
        .collect();
    let segment = |i: usize, learned: &[Vec<Template>]| {
        let motion = &sequences[i].1;
        let r = kappas[i].as_ref().map_err(String::clone).and_then(|k| {
            segment_with_learned_templates(sets, learned, k, dims, motion.fps(), params)
                .map_err(|e| format!("{}: {e}", motion.name))
        });
        progress.fetch_add(1, Ordering::Relaxed);
        r
    };
    let mut found: Vec<Result<Segmentation, String>> =
        (0..sequences.len()).map(|i| segment(i, &[])).collect();
    let mut learned_from: Vec<Option<Vec<usize>>> = vec![None; sequences.len()];
    if let Some(p) = learn {
        let primitives: Vec<usize> = (0..templates.len()).collect();
        let first_round = found
            .iter()
            .map(|r| r.as_ref().ok().map(|r| (r, primitives.as_slice())));
        let learned = learn::Learned::from_first_round(first_round, &p, |e| {
            let k = kappas[e.sequence].as_ref().ok()?;
            let fps = sequences[e.sequence].1.fps();
            learn::example_template(k, dims, fps, e, params).ok()
        });
        found = (0..sequences.len())
            .map(|i| {
                let learned = learned.for_sequence(i, &primitives, &templates, p.sets);
                // Batch indices ascend with the project's.
                learned_from[i] = Some(learned.sources().iter().map(|&j| sequences[j].0).collect());
                segment(i, &learned.sets)
            })
            .collect();
    }
    Ok(sequences
        .iter()
        .zip(found.into_iter().zip(learned_from))
        .enumerate()
        .map(|(i, ((index, motion), (r, learned_from)))| {
            let r = r?;
            // Eqs. 1-4 for the inspector's δ curves; a sequence they cannot place still
            // has its proposal.
            let first = kappas[i]
                .as_ref()
                .ok()
                .and_then(|k| segment_sequence(&templates, k, dims, motion.fps(), params).ok());
            let (deltas, curves, sequence_features) = match first {
                Some(f) => (
                    f.segments.iter().map(|s| s.delta).collect(),
                    f.curves,
                    f.sequence_features.frames,
                ),
                None => (Vec::new(), Vec::new(), Vec::new()),
            };
            Ok(Proposal {
                prototype: *index,
                cuts: r.segments.iter().map(|s| (s.start, s.end)).collect(),
                deltas,
                curves,
                sequence_features,
                template_features: template_features.clone(),
                boundary_confidences: r.boundary_confidence,
                boundary_alternatives: r
                    .boundary_alternative
                    .iter()
                    .map(|a| a.map(|f| (f, f)))
                    .collect(),
                learned_from,
            })
        })
        .collect())
}

const HAND: &[&str] = &["fin", "hand", "han", "wrist", "wr"];
const SHOULDER: &[&str] = &["shoulder", "sho", "clavicle", "clav"];
const FOOT: &[&str] = &["toe", "foot", "ank", "ankle", "heel", "hee"];
const ROOT: &[&str] = &["hips", "pelvis", "lasi", "sacr", "root", "hip"];
const HEAD: &[&str] = &["head", "fhd", "forehead"];

fn find(motion: &Motion, side: Option<Side>, part: &[&str]) -> Option<String> {
    let parsed: Vec<(Option<Side>, String)> = motion
        .point_names()
        .iter()
        .map(|n| side_and_part(n))
        .collect();
    for token in part {
        for (i, (s, rest)) in parsed.iter().enumerate() {
            let name = &motion.point_names()[i];
            // Without a side, the whole name counts (LASI is the pelvis, not a left "asi").
            let whole = side.is_none() && name.to_ascii_lowercase().starts_with(token);
            if whole || (*s == side && rest.starts_with(token)) {
                return Some(name.clone());
            }
        }
    }
    None
}

/// Characteristic points guessed from point names: for writing the pen or finger; for a body
/// with a root (hips, pelvis) its head and both hands and feet relative to it, compared in the
/// body's frame ([`crate::features::KappaFrame::natural`]), as the real cross-style evaluation
/// cuts them (`tests/real_data_segmentation.rs`, with the toes: 655 of 735 boundaries right
/// from one style, the same with the sequences turned 137°, 699 learning from the batch; the
/// previous guess, hands relative to the shoulders, feet to the pelvis and the pelvis itself,
/// as recorded: 659 as recorded, **139** turned); for a body without one both hands relative
/// to their shoulders and both feet; else the first point.
pub fn default_points(motion: &Motion) -> Vec<String> {
    let hand = |side| find(motion, Some(side), HAND);
    if motion.pen_down().is_some() {
        let pen = motion
            .point_names()
            .iter()
            .find(|n| n.eq_ignore_ascii_case("pen"))
            .cloned();
        if let Some(h) = pen
            .or_else(|| hand(Side::Right))
            .or_else(|| hand(Side::Left))
        {
            return vec![h];
        }
    }
    let root = find(motion, None, ROOT);
    let feet = [Side::Right, Side::Left].map(|side| find(motion, Some(side), FOOT));
    let mut out = Vec::new();
    if let Some(r) = &root {
        let head = find(motion, None, HEAD).or_else(|| find(motion, Some(Side::Right), HEAD));
        let hands = [Side::Right, Side::Left].map(hand);
        for point in std::iter::once(head).chain(hands).chain(feet).flatten() {
            if point != *r {
                out.push(format!("{point}-{r}"));
            }
        }
    } else {
        for side in [Side::Right, Side::Left] {
            if let Some(h) = hand(side) {
                match find(motion, Some(side), SHOULDER) {
                    Some(s) => out.push(format!("{h}-{s}")),
                    None => out.push(h),
                }
            }
        }
        out.extend(feet.into_iter().flatten());
    }
    if out.is_empty() {
        if let Some(first) = root.or_else(|| motion.point_names().first().cloned()) {
            out.push(first);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn doubtful_boundaries_are_those_below_the_threshold() {
        let p = super::Proposal {
            prototype: 0,
            cuts: vec![(0, 10), (12, 20), (20, 30)],
            deltas: vec![0.0; 3],
            curves: Vec::new(),
            sequence_features: Vec::new(),
            template_features: Vec::new(),
            boundary_confidences: vec![0.2, 0.6],
            boundary_alternatives: vec![Some((4, 4)), None],
            learned_from: None,
        };
        let d = p.doubtful_boundaries(0.3);
        assert_eq!(d.len(), 1, "{d:?}");
        // In the middle of the pause 10..12 between the two, or else at 4.
        assert_eq!(
            (d[0].after, d[0].frame, d[0].confidence, d[0].alternative),
            (0, 11, 0.2, Some(4))
        );
        let all = p.doubtful_boundaries(0.7);
        assert_eq!(all.len(), 2);
        assert_eq!(all[1].alternative, None);
        assert!(p.doubtful_boundaries(0.1).is_empty());
    }

    #[test]
    fn swapping_a_boundary_with_its_alternative_twice_restores_it() {
        let mut p = super::Proposal {
            prototype: 0,
            cuts: vec![(0, 10), (12, 20), (20, 30)],
            deltas: Vec::new(),
            curves: Vec::new(),
            sequence_features: Vec::new(),
            template_features: Vec::new(),
            boundary_confidences: vec![0.2, 0.1],
            boundary_alternatives: vec![Some((4, 4)), Some((31, 31))],
            learned_from: None,
        };
        let before = p.clone();
        p.swap_alternative(0).unwrap();
        assert_eq!(p.cuts, vec![(0, 4), (4, 20), (20, 30)]);
        let d = p.doubtful_boundaries(0.3);
        assert_eq!((d[0].frame, d[0].alternative), (4, Some(11)));
        assert_eq!(d[0].confidence, 0.2);
        p.swap_alternative(0).unwrap();
        assert_eq!(p, before, "the pause 10..12 is back");
        // Past the next primitive's end (30): refused with the frames, nothing changed.
        let e = p.swap_alternative(1).unwrap_err();
        assert!(e.contains("frame 31") && e.contains("30"), "{e}");
        assert_eq!(p, before);
        assert!(p.swap_alternative(2).is_err(), "no third boundary");
        // An alternative onto the primitive's first frame would empty it.
        p.boundary_alternatives[0] = Some((0, 0));
        assert!(p.alternative_fits(0).is_err());
    }

    use super::*;

    fn motion(names: &[&str]) -> Motion {
        let n = names.len();
        Motion::new(
            "m",
            30.0,
            names.iter().map(|s| s.to_string()).collect(),
            vec![0.0; n * 3 * 2],
            None,
        )
        .unwrap()
    }

    #[test]
    fn names_of_marker_sets_and_skeletons_are_recognised() {
        let vicon = motion(&[
            "LFHD", "RFHD", "LSHO", "RSHO", "LFIN", "RFIN", "LASI", "RTOE", "LTOE",
        ]);
        assert_eq!(
            default_points(&vicon),
            [
                "RFHD-LASI",
                "RFIN-LASI",
                "LFIN-LASI",
                "RTOE-LASI",
                "LTOE-LASI"
            ]
        );
        // Without a root: hands relative to their shoulders, and the feet.
        let rootless = motion(&["LSHO", "RSHO", "LFIN", "RFIN", "RTOE", "LTOE"]);
        assert_eq!(
            default_points(&rootless),
            ["RFIN-RSHO", "LFIN-LSHO", "RTOE", "LTOE"]
        );
        let bandai = motion(&[
            "joint_Root",
            "Hips",
            "Head",
            "Shoulder_R",
            "Hand_R",
            "Shoulder_L",
            "Hand_L",
            "Foot_R",
            "Foot_L",
        ]);
        // The evaluation's points (`tests/real_data_segmentation.rs`).
        assert_eq!(
            default_points(&bandai),
            [
                "Head-Hips",
                "Hand_R-Hips",
                "Hand_L-Hips",
                "Foot_R-Hips",
                "Foot_L-Hips"
            ]
        );
        assert_eq!(default_points(&motion(&["a", "b"])), ["a"]);
    }

    #[test]
    fn snapping_takes_the_nearest_feature_in_reach() {
        assert_eq!(snap(50, &[10, 47, 56], 5), Some(47));
        assert_eq!(snap(50, &[10, 60], 5), None);
    }
}
