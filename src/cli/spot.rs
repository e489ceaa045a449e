//! `hstmm segment TEMPLATE --cuts ... --points ... RECORDING... --all [--min-confidence C]
//! [--whole-only] [--max-slowdown F] [--primitive N] [--json | --jsonl]`: every occurrence of the template's
//! primitives in long recordings (`segmentation::spotting`), each segmented with its
//! confidences, and the time between them. Recordings go one after another (each uses every
//! core); one that fails is `{file, error}` and the rest go on. On a terminal a bar counts the
//! frames gone through.

use std::path::Path;

use serde::Serialize;

use super::error::CliError;
use super::segment::{progress_bar_frames, sequence_kappa, Boundary, SegmentArgs, Setup};
use crate::segmentation::spotting::{spot, spot_primitive, Occurrence, SpotParams, Spotting};
use crate::segmentation::{boundary_frames, Segment};

/// One occurrence as printed.
#[derive(Serialize)]
struct OccurrenceOut {
    /// Its first and last frame.
    start: usize,
    end: usize,
    /// In [0, 1]: how clearly it is cheaper than unmatched time (`Occurrence::confidence`).
    confidence: f64,
    match_cost: f64,
    /// Whether it lacks primitives at its start or end.
    partial: bool,
    segments: Vec<Segment>,
    /// Per primitive, in [0, 1].
    primitive_confidence: Vec<f64>,
    /// Per primitive, which cut example matched it (0: TEMPLATE, 1..: each --also).
    template_set: Vec<usize>,
    boundaries: Vec<Boundary>,
}

#[derive(Serialize)]
struct Output {
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    frames: usize,
    fps: f64,
    occurrences: Vec<OccurrenceOut>,
    /// Frames `[start, end]` outside every occurrence.
    unmatched: Vec<(usize, usize)>,
    /// Stretches that looked like an occurrence but could not be segmented, and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    dropped: Vec<Dropped>,
}

#[derive(Serialize)]
struct Dropped {
    start: usize,
    end: usize,
    why: String,
}

pub fn run(args: &SegmentArgs) -> Result<(), CliError> {
    if !(0.0..=1.0).contains(&args.min_confidence) {
        return Err(format!(
            "--min-confidence {}: a confidence, from 0 to 1",
            args.min_confidence
        )
        .into());
    }
    let setup = &super::segment::setup(args)?;
    let primitives = setup.sets.first().map_or(0, Vec::len);
    if let Some(p) = args.primitive.filter(|&p| p >= primitives) {
        return Err(format!(
            "--primitive {p}: the template has {primitives} primitives, numbered from 0"
        )
        .into());
    }
    let spot_params = SpotParams {
        partial: !args.whole_only,
        min_confidence: args.min_confidence,
        max_slowdown: args.max_slowdown,
        ..SpotParams::default()
    };
    if let Err(e) = spot_params.validate() {
        return Err(match e {
            crate::segmentation::SegmentationError::BadSpotParams {
                name: "max_slowdown",
                value,
            } => format!("--max-slowdown {value}: from 1 to 1000"),
            e => e.to_string(),
        }
        .into());
    }
    let bar = progress_bar_frames();
    let single = args.sequences.len() == 1 && !args.jsonl;
    for path in &args.sequences {
        let done = spot_one(args, setup, &spot_params, path, bar.as_ref());
        match (done, single) {
            (Ok(output), true) => {
                if let Some(bar) = &bar {
                    bar.finish_and_clear();
                }
                return print(args, &output);
            }
            (Err(e), true) => return Err(e),
            (Ok(output), false) => super::print_json(&output)?,
            (Err(e), false) => super::print_json(&serde_json::json!({
                "file": path.display().to_string(),
                "error": e.to_string(),
            }))?,
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    Ok(())
}

fn spot_one(
    args: &SegmentArgs,
    setup: &Setup,
    spot_params: &SpotParams,
    path: &Path,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<Output, CliError> {
    let (kappa, dims, fps) = sequence_kappa(args, setup, path)?;
    let frames = kappa.len() / dims.max(1);
    let base = bar.map_or(0, |b| {
        let at = b.length().unwrap_or(0);
        b.set_length(at + frames as u64);
        at
    });
    let progress = |done: usize| {
        if let Some(b) = bar {
            b.set_position(base + done as u64);
        }
    };
    let found = match args.primitive {
        Some(p) => spot_primitive(
            &setup.sets,
            p,
            &kappa,
            dims,
            fps,
            &setup.params,
            spot_params,
            &progress,
        ),
        None => spot(
            &setup.sets,
            &kappa,
            dims,
            fps,
            &setup.params,
            spot_params,
            &progress,
        ),
    }
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(output(args, path, fps, found))
}

fn output(args: &SegmentArgs, path: &Path, fps: f64, found: Spotting) -> Output {
    Output {
        file: (args.sequences.len() > 1 || args.jsonl).then(|| path.display().to_string()),
        frames: found.frames,
        fps,
        occurrences: found
            .occurrences
            .into_iter()
            .map(|o| occurrence(o, args.doubtful_below))
            .collect(),
        unmatched: found.unmatched,
        dropped: found
            .dropped
            .into_iter()
            .map(|((start, end), why)| Dropped { start, end, why })
            .collect(),
    }
}

fn occurrence(o: Occurrence, doubtful_below: f64) -> OccurrenceOut {
    let (start, end) = o.frames();
    let s = o.segmentation;
    let boundaries = boundary_frames(&s.segments)
        .into_iter()
        .zip(&s.boundary_confidence)
        .zip(&s.boundary_alternative)
        .map(|((frame, &confidence), &alternative)| Boundary {
            frame,
            confidence,
            doubtful: confidence < doubtful_below,
            alternative,
        })
        .collect();
    OccurrenceOut {
        start,
        end,
        confidence: o.confidence,
        match_cost: o.match_cost,
        partial: o.partial,
        segments: s.segments,
        primitive_confidence: s.confidence,
        template_set: s.template_set,
        boundaries,
    }
}

fn print(args: &SegmentArgs, output: &Output) -> Result<(), CliError> {
    if args.json {
        return super::print_json(output);
    }
    say!(
        "{} occurrences in {} frames ({:.1} s)",
        output.occurrences.len(),
        output.frames,
        output.frames as f64 / output.fps
    );
    say!("occurrence  start    end  confidence  primitives  partial");
    for (k, o) in output.occurrences.iter().enumerate() {
        let first = o.segments.first().map_or(0, |s| s.primitive);
        let last = o.segments.last().map_or(0, |s| s.primitive);
        say!(
            "{k:>10} {:>6} {:>6} {:>11.2} {:>11} {}",
            o.start,
            o.end,
            o.confidence,
            format!("{first}-{last}"),
            if o.partial { "  partial" } else { "" }
        );
    }
    let unmatched_frames: usize = output.unmatched.iter().map(|(a, b)| b + 1 - a).sum();
    say!(
        "unmatched: {} spans, {:.1} s",
        output.unmatched.len(),
        unmatched_frames as f64 / output.fps
    );
    for d in &output.dropped {
        say!("dropped {}..{}: {}", d.start, d.end, d.why);
    }
    Ok(())
}
