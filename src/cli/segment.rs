//! `hstmm segment TEMPLATE --cuts ... --points ... SEQUENCE... [--json | --jsonl] [--curves]
//! [--jobs N]`: automatic segmentation of sequences from one hand-cut template (section 2.2),
//! with a confidence for every primitive and boundary; many sequences are segmented on all
//! cores, one JSON line each (a file that fails is `{file, error}` and the rest go on), with a
//! progress bar on stderr when it is a terminal.

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::features::{parse_point_specs, reduced_trajectory};
use crate::segmentation::{
    boundary_confidences, confidences, segment_sequence, templates_from_cuts, Segment,
    SegmentationParams,
};

#[derive(Debug, clap::Args)]
pub struct SegmentArgs {
    /// The template recording, cut by hand.
    template: PathBuf,
    /// The template's primitives as inclusive frame ranges: "s0,e0;s1,e1;...".
    #[arg(long)]
    cuts: String,
    /// Points whose trajectories are κ: "A,B" (A-B means A relative to B).
    #[arg(long)]
    points: String,
    /// The recordings to segment.
    #[arg(required = true)]
    sequences: Vec<PathBuf>,
    /// Print JSON (one object; with several sequences, one per line as --jsonl).
    #[arg(long)]
    json: bool,
    /// One JSON object per sequence, one per line, as each is done (in the given order).
    #[arg(long)]
    jsonl: bool,
    /// Threads for many sequences (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Include the δ curve of every primitive (Fig. 8) and the key features in the JSON.
    #[arg(long)]
    curves: bool,
    #[command(flatten)]
    features: parse::FeatureOptions,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

#[derive(Serialize)]
struct CurvePoint {
    window_start: usize,
    start: usize,
    end: usize,
    delta: f64,
}

/// A boundary between neighbouring primitives and how sure it is.
#[derive(Serialize)]
struct Boundary {
    frame: usize,
    confidence: f64,
}

#[derive(Serialize)]
struct Output {
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    segments: Vec<Segment>,
    /// Per primitive, in [0, 1] (see `segmentation::confidences`).
    confidence: Vec<f64>,
    boundaries: Vec<Boundary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<Vec<Vec<CurvePoint>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sequence_key_features: Option<Vec<usize>>,
}

/// The template's templates and its point specs, made once for every sequence.
struct Setup {
    templates: Vec<crate::segmentation::Template>,
    names: Vec<String>,
    params: SegmentationParams,
}

pub fn run(args: &SegmentArgs) -> Result<(), CliError> {
    let (_, template) = args.read.read(&args.template)?;
    let cuts = parse::cuts(&args.cuts)?;
    let names = parse::names(&args.points);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let t_specs = parse_point_specs(&template, &refs)
        .map_err(|e| format!("{}: {e}", args.template.display()))?;
    let t_kappa = reduced_trajectory(&template, &t_specs).map_err(|e| e.to_string())?;
    let dims = t_specs.len() * 3;
    let mut params = SegmentationParams::default();
    args.features.apply(&mut params.features);
    let templates = templates_from_cuts(&t_kappa, dims, template.fps(), &cuts, &params)
        .map_err(|e| format!("template: {e}"))?;
    let setup = Setup {
        templates,
        names,
        params,
    };
    if args.sequences.len() == 1 && !args.jsonl {
        let path = &args.sequences[0];
        let (output, fps) = segment_one(args, &setup, path)?;
        return print(args, &output, fps);
    }
    // Many: on all cores, one line per sequence in the given order.
    let threads = args.jobs.unwrap_or_else(crate::parallel::cores).max(1);
    let bar = progress_bar(args.sequences.len());
    let lines = crate::parallel::map(args.sequences.clone(), threads, |path| {
        let line = match segment_one(args, &setup, &path) {
            Ok((output, _)) => serde_json::to_string(&output).map_err(|e| e.to_string()),
            Err(e) => serde_json::to_string(&serde_json::json!({
                "file": path.display().to_string(),
                "error": e.to_string(),
            }))
            .map_err(|e| e.to_string()),
        };
        if let Some(bar) = &bar {
            bar.inc(1);
        }
        line
    })
    .ok_or_else(|| CliError::Internal("a segmentation worker stopped".into()))?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    for line in lines {
        let line = line.map_err(CliError::Internal)?;
        say!("{line}");
    }
    Ok(())
}

/// A bar on stderr when it is a terminal (indicatif).
fn progress_bar(total: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal as _;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} sequences, {eta} left")
    {
        bar.set_style(style);
    }
    Some(bar)
}

/// One sequence segmented: the output and the sequence's rate.
fn segment_one(
    args: &SegmentArgs,
    setup: &Setup,
    path: &std::path::Path,
) -> Result<(Output, f64), CliError> {
    let (_, sequence) = args.read.read(path)?;
    let refs: Vec<&str> = setup.names.iter().map(String::as_str).collect();
    let s_specs =
        parse_point_specs(&sequence, &refs).map_err(|e| format!("{}: {e}", path.display()))?;
    let s_kappa = reduced_trajectory(&sequence, &s_specs).map_err(|e| e.to_string())?;
    let dims = s_specs.len() * 3;
    let result = segment_sequence(
        &setup.templates,
        &s_kappa,
        dims,
        sequence.fps(),
        &setup.params,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    let confidence = confidences(&result);
    let boundaries = result
        .segments
        .windows(2)
        .zip(boundary_confidences(&confidence))
        .map(|(w, confidence)| Boundary {
            frame: w[1].start,
            confidence,
        })
        .collect();
    let output = Output {
        file: (args.sequences.len() > 1 || args.jsonl).then(|| path.display().to_string()),
        confidence,
        boundaries,
        curves: args.curves.then(|| {
            result
                .curves
                .iter()
                .map(|c| {
                    c.iter()
                        .map(|m| CurvePoint {
                            window_start: m.window_start,
                            start: m.start_frame,
                            end: m.end_frame,
                            delta: m.delta,
                        })
                        .collect()
                })
                .collect()
        }),
        sequence_key_features: args.curves.then(|| result.sequence_features.frames.clone()),
        segments: result.segments,
    };
    Ok((output, sequence.fps()))
}

fn print(args: &SegmentArgs, output: &Output, fps: f64) -> Result<(), CliError> {
    if args.json {
        return super::print_json(output);
    }
    say!("primitive  start    end   duration_s  delta  confidence");
    for (s, c) in output.segments.iter().zip(&output.confidence) {
        say!(
            "{:>9} {:>6} {:>6} {:>11.3}  {:.4}  {:.2}",
            s.primitive,
            s.start,
            s.end,
            (s.end - s.start) as f64 / fps,
            s.delta,
            c
        );
    }
    Ok(())
}
