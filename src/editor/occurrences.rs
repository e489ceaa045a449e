//! Every occurrence of the project's primitives in a long recording opened as a performance
//! (`segmentation::spotting`), UI-free: found with every prototype's hand cuts as one template
//! set, listed with their frames and confidences, and turned into what the editor does with one
//! (the performance to analyse, or a prototype cut at its primitives).

use crate::editor::auto_segment::kappa;
use crate::editor::project::PrototypeEntry;
use crate::segmentation::spotting::{spot, SpotParams};
use crate::segmentation::{templates_from_cuts, SegmentationParams};
use crate::Motion;

/// One occurrence as the editor lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    /// Its first and last frame in the recording.
    pub start: usize,
    pub end: usize,
    /// In [0, 1] (`spotting::Occurrence::confidence`).
    pub confidence: f64,
    /// Whether it lacks primitives at its start or end.
    pub partial: bool,
    /// The first primitive it holds.
    pub first_primitive: usize,
    /// Its primitives' frames `[start, end]` in the recording.
    pub cuts: Vec<(usize, usize)>,
}

/// A stretch the search found and did not keep (`spotting::Spotting::dropped`): its frames and
/// why (its primitives not performed there, or no segmentation of it).
#[derive(Debug, Clone, PartialEq)]
pub struct Rejected {
    pub start: usize,
    pub end: usize,
    pub why: String,
}

/// Every occurrence of the prototypes' primitive sequence in `recording`, in time order, and
/// the stretches found and not kept: each prototype's hand cuts are one template set, κ made of
/// `points` (as the editor segments).
pub fn find(
    prototypes: &[Motion],
    cuts: &[Vec<(usize, usize)>],
    points: &[String],
    recording: &Motion,
    params: &SegmentationParams,
) -> Result<(Vec<Found>, Vec<Rejected>), String> {
    let (sequence, dims) = kappa(recording, points)?;
    let mut sets = Vec::new();
    for (prototype, prototype_cuts) in prototypes.iter().zip(cuts) {
        let (template, template_dims) = kappa(prototype, points)?;
        if template_dims != dims {
            return Err(format!(
                "{}: {template_dims} characteristic coordinates, the recording {dims}",
                prototype.name
            ));
        }
        sets.push(
            templates_from_cuts(&template, dims, prototype.fps(), prototype_cuts, params)
                .map_err(|e| format!("templates of {}: {e}", prototype.name))?,
        );
    }
    let spotted = spot(
        &sets,
        &sequence,
        dims,
        recording.fps(),
        params,
        &SpotParams::default(),
        &|_| {},
    )
    .map_err(|e| format!("{}: {e}", recording.name))?;
    let rejected = spotted
        .dropped
        .iter()
        .map(|&((start, end), ref why)| Rejected {
            start,
            end,
            why: why.clone(),
        })
        .collect();
    let found = spotted
        .occurrences
        .iter()
        .map(|o| {
            let (start, end) = o.frames();
            Found {
                start,
                end,
                confidence: o.confidence,
                partial: o.partial,
                first_primitive: o.first_primitive,
                cuts: o
                    .segmentation
                    .segments
                    .iter()
                    .map(|s| (s.start, s.end))
                    .collect(),
            }
        })
        .collect();
    Ok((found, rejected))
}

/// The stretch of the recording an occurrence is analysed in: its frames and half a second
/// either side (as far as the recording goes), as `[start, end)`.
pub fn stretch(found: &Found, frames: usize, fps: f64) -> (usize, usize) {
    let margin = (0.5 * fps).round() as usize;
    let end = (found.end + 1 + margin).min(frames);
    (
        found
            .start
            .saturating_sub(margin)
            .min(end.saturating_sub(2)),
        end,
    )
}

/// A complete occurrence as a prototype: the recording's file, cut at the occurrence's
/// primitives (`None` for a partial one, which lacks primitives the model needs).
pub fn prototype_entry(
    found: &Found,
    path: &str,
    frames: usize,
    units: Option<crate::formats::LengthUnit>,
) -> Option<PrototypeEntry> {
    (!found.partial).then(|| PrototypeEntry {
        path: path.to_string(),
        cuts: found.cuts.clone(),
        frames,
        units,
        columns: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn found(partial: bool) -> Found {
        Found {
            start: 10,
            end: 90,
            confidence: 0.5,
            partial,
            first_primitive: 0,
            cuts: vec![(10, 40), (45, 90)],
        }
    }

    #[test]
    fn a_stretch_keeps_half_a_second_inside_the_recording() {
        assert_eq!(stretch(&found(false), 200, 30.0), (0, 106));
        assert_eq!(stretch(&found(false), 95, 30.0), (0, 95));
        let late = Found {
            start: 150,
            end: 199,
            ..found(false)
        };
        assert_eq!(stretch(&late, 200, 100.0), (100, 200));
    }

    #[test]
    fn only_a_complete_occurrence_becomes_a_prototype() {
        let entry = prototype_entry(&found(false), "long.trc", 200, None).unwrap();
        assert_eq!(entry.cuts, [(10, 40), (45, 90)]);
        assert_eq!((entry.path.as_str(), entry.frames), ("long.trc", 200));
        assert!(prototype_entry(&found(true), "long.trc", 200, None).is_none());
    }
}
