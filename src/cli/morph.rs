//! `hstmm morph A B [C ...] --weights ... [--cuts ...]... [--order ...] [--lambda X] --out FILE
//! [--json]`: whole-file or hierarchical morphs (sections 2.3-2.4).

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::formats::{write_file, Format};
use crate::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams, SegmentGuard};
use crate::motion::Motion;
use crate::rotation_blend::RotationModel;

#[derive(Debug, clap::Args)]
pub struct MorphArgs {
    /// Prototype files (BVH, C3D, TRC, CSV, UNIPEN), at least two.
    #[arg(required = true, num_args = 2..)]
    prototypes: Vec<PathBuf>,
    /// Weights: one list "w_A,w_B,..." for all primitives, or one per primitive separated by ';'.
    #[arg(long, allow_hyphen_values = true)]
    weights: String,
    /// One per prototype, in order: its primitives as inclusive frames "s,e;s,e;...".
    /// Without --cuts every file is one primitive.
    #[arg(long)]
    cuts: Vec<String>,
    /// The primitives to concatenate, in this order (repeats allowed): "0,2,1,3".
    #[arg(long)]
    order: Option<String>,
    /// λ of eq. 6, a pure number: the weight of the squared time shift (normalised time)
    /// against the squared spatial shift divided by the prototypes' spatial variance, so that it
    /// means the same in any unit and at any size. Default 1.
    #[arg(long)]
    lambda: Option<f64>,
    /// Output file: .trc, .csv or .bvh.
    #[arg(long)]
    out: PathBuf,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

#[derive(Serialize)]
struct Summary {
    out: String,
    format: Format,
    frames: usize,
    fps: f64,
    duration_s: f64,
    primitives: usize,
    order: Vec<usize>,
    /// First frame of each output segment, then the last frame.
    boundaries: Vec<usize>,
    /// Where the time-monotonicity guard held time back (weights outside [0, 1]).
    guards: Vec<SegmentGuard>,
    extrapolated: bool,
    /// The normalised λ of eq. 6 that was used.
    lambda: f64,
    /// Per primitive, λ in the positions' units: λ times the primitive's spatial variance (m²).
    effective_lambda: Vec<f64>,
    /// Whether the result is a skeleton's forward kinematics (bones keep their lengths).
    rigid: bool,
    /// Foot skate, floor penetration (against the prototypes' floor), bone lengths, root path.
    quality: crate::quality::Quality,
}

pub fn run(args: &MorphArgs) -> Result<(), CliError> {
    let mut prototypes: Vec<Motion> = Vec::with_capacity(args.prototypes.len());
    for path in &args.prototypes {
        prototypes.push(args.read.read(path)?.1);
    }
    let cuts = parse::prototype_cuts(&args.cuts, &prototypes)?;
    let (prototypes, cuts) = to_common_rate(&prototypes, &cuts).map_err(|e| e.to_string())?;
    let weights = parse::weights(&args.weights)?;
    let mut params = HierarchyParams::default();
    if let Some(lambda) = args.lambda {
        params.correspondence.lambda = lambda;
    }
    let model = HierarchicalModel::build(&prototypes, &cuts, &params).map_err(|e| e.to_string())?;
    let order = match &args.order {
        Some(o) => parse::order(o)?,
        None => (0..model.primitives.len()).collect(),
    };
    let mut synthesis = model
        .synthesize(&weights, &order)
        .map_err(|e| e.to_string())?;
    // Prototypes of one BVH hierarchy: the result is that skeleton's forward kinematics of the
    // blended rotations (bones keep their lengths) in every output format.
    let rotations = RotationModel::build(&prototypes, &model);
    let skeleton = match &rotations {
        Ok(r) => Some(
            r.make_rigid(&model, &mut synthesis, &weights, &order)
                .map_err(|e| e.to_string())?,
        ),
        Err(_) => None,
    };
    let mut result = model
        .to_motion(&synthesis, "morph", &prototypes[0])
        .map_err(|e| e.to_string())?;
    let format = Format::from_extension(&args.out);
    match skeleton {
        Some(skeleton) => result = result.with_skeleton(skeleton).map_err(|e| e.to_string())?,
        None if format == Some(Format::Bvh) => {
            let why = rotations.err().map(|e| e.to_string()).unwrap_or_default();
            return Err(
                format!("BVH output needs BVH prototypes with one hierarchy: {why}").into(),
            );
        }
        None => {}
    }
    // The prototypes' floor, for the result's floor penetration.
    let floor = prototypes
        .iter()
        .filter_map(|p| {
            let feet = crate::quality::foot_points(p);
            (!feet.is_empty()).then(|| crate::quality::contacts(p, &feet).1)
        })
        .fold(None, |lo: Option<f64>, f| Some(lo.map_or(f, |l| l.min(f))));
    let quality = crate::quality::measure(&result, floor);
    let written = write_file(&result, &args.out)?;
    let extrapolated = model
        .expand_weights(&weights)
        .map(|lists| lists.iter().flatten().any(|w| !(0.0..=1.0).contains(w)))
        .unwrap_or(false);
    let summary = Summary {
        out: args.out.display().to_string(),
        format: written,
        frames: result.frame_count(),
        fps: result.fps(),
        duration_s: result.duration_s(),
        primitives: model.primitives.len(),
        order,
        boundaries: synthesis.boundaries.clone(),
        guards: synthesis.guards.clone(),
        extrapolated,
        lambda: params.correspondence.lambda,
        effective_lambda: model
            .primitives
            .iter()
            .map(|p| p.effective_lambda)
            .collect(),
        rigid: result.skeleton().is_some(),
        quality,
    };
    if args.json {
        super::print_json(&summary)?;
    } else {
        say!(
            "wrote {} ({} frames, {:.3} s at {} Hz)",
            summary.out,
            summary.frames,
            summary.duration_s,
            summary.fps
        );
        for g in &summary.guards {
            say!("warning: segment {} (primitive {}): time held back from frame {} to {} to keep it running forward", g.segment, g.primitive, g.start_frame, g.end_frame);
        }
    }
    Ok(())
}
