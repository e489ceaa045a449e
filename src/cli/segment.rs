//! `hstmm segment TEMPLATE --cuts ... --points ... SEQUENCE [--json] [--curves]`: automatic
//! segmentation of a sequence from one hand-cut template (section 2.2).

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::features::{parse_point_specs, reduced_trajectory};
use crate::segmentation::{segment_sequence, templates_from_cuts, Segment, SegmentationParams};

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
    /// The recording to segment.
    sequence: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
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

#[derive(Serialize)]
struct Output {
    segments: Vec<Segment>,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<Vec<Vec<CurvePoint>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sequence_key_features: Option<Vec<usize>>,
}

pub fn run(args: &SegmentArgs) -> Result<(), CliError> {
    let (_, template) = args.read.read(&args.template)?;
    let (_, sequence) = args.read.read(&args.sequence)?;
    let cuts = parse::cuts(&args.cuts)?;
    let names = parse::names(&args.points);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let context = |what: &str, e: String| format!("{what}: {e}");
    let t_specs = parse_point_specs(&template, &refs)
        .map_err(|e| context(&args.template.display().to_string(), e.to_string()))?;
    let s_specs = parse_point_specs(&sequence, &refs)
        .map_err(|e| context(&args.sequence.display().to_string(), e.to_string()))?;
    let t_kappa = reduced_trajectory(&template, &t_specs).map_err(|e| e.to_string())?;
    let s_kappa = reduced_trajectory(&sequence, &s_specs).map_err(|e| e.to_string())?;
    let dims = t_specs.len() * 3;
    let mut params = SegmentationParams::default();
    args.features.apply(&mut params.features);
    let templates = templates_from_cuts(&t_kappa, dims, template.fps(), &cuts, &params)
        .map_err(|e| context("template", e.to_string()))?;
    let result = segment_sequence(&templates, &s_kappa, dims, sequence.fps(), &params)
        .map_err(|e| context("sequence", e.to_string()))?;
    let output = Output {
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
    if args.json {
        super::print_json(&output)?;
    } else {
        say!("primitive  start    end   duration_s  delta");
        for s in &output.segments {
            say!(
                "{:>9} {:>6} {:>6} {:>11.3}  {:.4}",
                s.primitive,
                s.start,
                s.end,
                (s.end - s.start) as f64 / sequence.fps(),
                s.delta
            );
        }
    }
    Ok(())
}
