//! `hstmm morph A B [C ...] --weights ... [--cuts ...]... [--order ...] [--lambda X] --out FILE
//! [--json]`: whole-file or hierarchical morphs (sections 2.3-2.4).

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::align;
use crate::contacts::ContactsOff;
use crate::cycles::{CycleChoice, Cycled};
use crate::finish::Finishing;
use crate::formats::OutputFormat;
use crate::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams, SegmentGuard};
use crate::motion::Motion;

#[derive(Debug, clap::Args)]
pub struct MorphArgs {
    /// Prototype files (BVH, C3D, TRC, CSV, UNIPEN), at least two.
    #[arg(required = true, num_args = 2..)]
    prototypes: Vec<PathBuf>,
    /// Weights: one list "w_A,w_B,..." for all primitives, or one per primitive separated by ';'.
    /// Each list must sum away from 0; weights beyond ±10 need --allow-extrapolation.
    #[arg(long, allow_hyphen_values = true)]
    weights: String,
    /// Accept weights beyond ±10 (caricatures far outside the prototypes).
    #[arg(long)]
    allow_extrapolation: bool,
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
    /// Output file: .trc, .csv, .bvh, .gltf (with a .bin beside it) or .glb.
    #[arg(long)]
    out: PathBuf,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
    /// Morph the prototypes where they were recorded. By default only bodies that travel (a
    /// root or pelvis, a left/right pair, a root crossing at least the figure's height of
    /// floor) are aligned: turned about the vertical and shifted, frame by frame, into the
    /// frame of their root and heading; arms, hands, pens and marker sets without a body are
    /// not.
    #[arg(long, conflicts_with = "align")]
    no_align: bool,
    /// Align the prototypes whatever they are (see --no-align).
    #[arg(long)]
    align: bool,
    /// Where the result starts: "x,z,heading_deg" (its root at x, z metres, travelling at
    /// heading_deg counter-clockwise from +x seen from above). Default: the weighted
    /// prototypes' own start.
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
    /// Foot contacts: "auto" (default) plants the feet of bodies while the weighted prototypes'
    /// feet are planted; "off" leaves them as the morph makes them.
    #[arg(long, value_enum, default_value_t = ContactsChoice::Auto)]
    contacts: ContactsChoice,
    /// Cyclic prototypes (walks, runs) given as whole takes: "auto" (default) cuts them into
    /// cycles from the left foot's touchdowns and gives the result the weighted mean number of
    /// cycles, rounded; N gives it N cycles; "off" morphs whole takes.
    #[arg(long, default_value = "auto", value_parser = crate::cycles::CycleChoice::parse)]
    cycles: crate::cycles::CycleChoice,
    /// Marker figures: keep the stick figure's rigid edges (those whose length stays within 5 %
    /// in every prototype) at the weighted prototypes' lengths. Skeletons are rigid anyway.
    #[arg(long)]
    rigid_edges: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

/// `--contacts`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactsChoice {
    Auto,
    Off,
}

/// `"x,z,heading_deg"` → (x, z, heading in radians).
fn parse_start(text: &str) -> Result<(f64, f64, f64), String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--start {text:?}: expected \"x,z,heading_deg\""))?;
    match v.as_slice() {
        [x, z, h] if v.iter().all(|a| a.is_finite()) => Ok((*x, *z, h.to_radians())),
        _ => Err(format!(
            "--start {text:?}: expected three finite numbers x,z,heading_deg"
        )),
    }
}

/// The placement that puts `result`'s root at `x, z` travelling at `heading_rad`.
fn start_placement(result: &Motion, (x, z, heading_rad): (f64, f64, f64)) -> align::Placement {
    let path = align::root_path(result);
    let first = path.first().copied().unwrap_or([0.0, 0.0]);
    let lag = ((0.5 * result.fps()) as usize).clamp(1, path.len().saturating_sub(1).max(1));
    let later = path.get(lag).copied().unwrap_or(first);
    let travel = (later[1] - first[1]).atan2(later[0] - first[0]);
    let turn = align::Placement {
        heading_rad: heading_rad - travel,
        offset_m: [0.0, 0.0],
    };
    let (s, c) = turn.heading_rad.sin_cos();
    let turned = [c * first[0] - s * first[1], s * first[0] + c * first[1]];
    align::Placement {
        heading_rad: turn.heading_rad,
        offset_m: [x - turned[0], z - turned[1]],
    }
}

#[derive(Serialize)]
struct Summary {
    out: String,
    /// `None` for a result kept in memory (a host's `memory:` output).
    format: Option<OutputFormat>,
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
    /// Whether the prototypes were aligned before the morph.
    aligned: bool,
    /// How: "per frame" (each frame in the frame of its root and heading), "per take" (one
    /// placement per prototype: bodies without a left/right pair to face by) or "none".
    alignment: &'static str,
    /// Why: "aligned: bodies that travel (...)", "morphed where recorded: ... has no hips or
    /// pelvis (not a body)", ...
    alignment_reason: String,
    /// What was asked: "auto" (bodies that travel), "on" (--align) or "off" (--no-align).
    align_mode: &'static str,
    /// Per take: each prototype's placement relative to the first (world from aligned).
    placements: Option<Vec<align::Placement>>,
    /// Where the result starts (world from its first local frame).
    placement: align::Placement,
    /// The feet planted during their contacts: per leg the contact intervals (frames), and how
    /// much was corrected.
    contacts: Option<crate::contacts::ContactReport>,
    /// Why contacts were not enforced.
    contacts_note: Option<String>,
    /// With --rigid-edges: how many edges were kept rigid and their worst change before and
    /// after (%).
    rigid_edges: Option<crate::rigid_edges::RigidEdgesReport>,
    /// The primitives' names (with cycles: lead-in, cycle 1..M, lead-out).
    primitive_names: Vec<String>,
    /// Cyclic prototypes cut into cycles: each one's cycles and touchdowns, the result's.
    cycles: Option<crate::cycles::CyclesReport>,
    /// Why whole takes were not cut into cycles.
    cycles_note: Option<String>,
    /// Foot skate judged without the contact detector: the feet's speed where they are low,
    /// the result's over the prototypes' (`quality::low_feet`).
    low_feet: crate::quality::low_feet::LowFeetVsPrototypes,
    /// Bodies that travel (aligned frame by frame): the result's root path over the
    /// prototypes' own, weighted by each one's weight over the primitives played
    /// (`quality::root_path_ratio`); 1 goes as far as they do.
    root_path_ratio: Option<f64>,
    /// Points some prototype never recorded (no sample in any frame), left out of all of them
    /// and of the result.
    left_out_points: Vec<String>,
}

pub fn run(args: &MorphArgs) -> Result<(), CliError> {
    let mut prototypes: Vec<Motion> = Vec::with_capacity(args.prototypes.len());
    for path in &args.prototypes {
        prototypes.push(args.read.read(path)?.1);
    }
    // Markers a capture never recorded (no sample in any frame) are left out of every
    // prototype: nothing can be blended from them.
    let recorded = crate::motion::recorded::with_recorded_points(prototypes)
        .map_err(|e| format!("prototypes: {e}"))?;
    let left_out_note = recorded.note();
    let (prototypes, left_out_points) = (recorded.motions, recorded.left_out);
    let cuts = parse::prototype_cuts(&args.cuts, &prototypes)?;
    let (prototypes, cuts) = to_common_rate(&prototypes, &cuts).map_err(|e| e.to_string())?;
    let weights = parse::weights(&args.weights)?;
    for (i, w) in weights.iter().enumerate() {
        crate::hierarchy::check_weight_sum(i, w).map_err(|e| e.to_string())?;
    }
    if !args.allow_extrapolation {
        parse::within_extrapolation_limit(&weights)?;
    }
    let start = args.start.as_deref().map(parse_start).transpose()?;
    if args.order.is_some() && matches!(args.cycles, CycleChoice::Count(_)) {
        return Err(
            "--order reassembles primitives given by --cuts; it cannot be given with --cycles N"
                .into(),
        );
    }
    // Whole takes of walks and runs are cut into cycles (unless --cycles off, --cuts or
    // --order); bodies that travel are morphed aligned, everything else where it was recorded.
    let choice = if args.order.is_some() && args.cuts.is_empty() {
        CycleChoice::Off
    } else {
        args.cycles
    };
    let given = (!args.cuts.is_empty()).then_some(cuts);
    let cycled = Cycled::prepare(prototypes.clone(), given, choice).map_err(|e| e.to_string())?;
    let align_mode = match (args.align, args.no_align) {
        (true, _) => align::AlignMode::On,
        (_, true) => align::AlignMode::Off,
        _ => align::AlignMode::Auto,
    };
    let prepared = align::prepare(cycled.motions.clone(), align_mode);
    let mut params = HierarchyParams::default();
    if let Some(lambda) = args.lambda {
        params.correspondence.lambda = lambda;
    }
    let model = HierarchicalModel::build(&prepared.motions, &cycled.cuts, &params)
        .map_err(|e| e.to_string())?;
    let order = match &args.order {
        Some(o) => parse::order(o)?,
        None => cycled.order(&weights),
    };
    let synthesis = model
        .synthesize(&weights, &order)
        .map_err(|e| e.to_string())?;
    // Prototypes of one BVH hierarchy: the result is that skeleton's forward kinematics of the
    // blended rotations (bones keep their lengths) in every output format; feet are planted
    // unless asked not to; the result is placed where the weighted prototypes start (the first
    // primitive's weights), or at --start: unit weights leave a prototype where it was recorded.
    let mut finishing = Finishing::build(&prepared, &model, args.contacts == ContactsChoice::Auto);
    if args.rigid_edges {
        finishing = finishing.with_rigid_edges(&prepared);
    }
    if let Some(crop) = cycled.lead_crop() {
        finishing = finishing.with_lead_crop(crop);
    }
    let at_start = start.map(|s| move |m: &Motion| start_placement(m, s));
    let finished = finishing
        .finish(
            &model,
            synthesis,
            &weights,
            &order,
            &prepared.motions[0],
            at_start
                .as_ref()
                .map(|f| f as &dyn Fn(&Motion) -> align::Placement),
        )
        .map_err(|e| e.to_string())?;
    let mut result = finished.motion;
    result.name = "morph".into();
    let format = OutputFormat::from_extension(&args.out);
    if result.skeleton().is_none() && format == Some(OutputFormat::Bvh) {
        let why = finishing
            .rotations
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        return Err(format!("BVH output needs BVH prototypes with one hierarchy: {why}").into());
    }
    // The prototypes' floor (alignment keeps heights), for the result's floor penetration.
    let floor = prepared
        .world
        .iter()
        .filter_map(|p| {
            let feet = crate::contacts::foot_points(p);
            (!feet.is_empty()).then(|| crate::contacts::detect(p, &feet).1)
        })
        .fold(None, |lo: Option<f64>, f| Some(lo.map_or(f, |l| l.min(f))));
    let quality = crate::quality::measure(&result, floor);
    let placement = finished.placement;
    let contacts_note = finishing.contacts.as_ref().err().map(|e| e.to_string());
    let written = super::embedded::write_output(&result, &args.out)?;
    let extrapolated = model
        .expand_weights(&weights)
        .map(|lists| lists.iter().flatten().any(|w| !(0.0..=1.0).contains(w)))
        .unwrap_or(false);
    let root_path_ratio = finishing.root_path_ratio(
        &model,
        &weights,
        &order,
        quality.root_path_m,
        &prototypes
            .iter()
            .map(crate::quality::root_path_m)
            .collect::<Vec<_>>(),
    );
    let summary = Summary {
        out: args.out.display().to_string(),
        format: written,
        frames: result.frame_count(),
        fps: result.fps(),
        duration_s: result.duration_s(),
        primitives: model.primitives.len(),
        order,
        boundaries: finished.boundaries,
        guards: finished.guards,
        extrapolated,
        lambda: params.correspondence.lambda,
        effective_lambda: model
            .primitives
            .iter()
            .map(|p| p.effective_lambda)
            .collect(),
        rigid: result.skeleton().is_some(),
        quality,
        aligned: prepared.alignment.is_aligned(),
        alignment: match &prepared.alignment {
            align::Alignment::None => "none",
            align::Alignment::Whole(_) => "per take",
            align::Alignment::Frames(_) => "per frame",
        },
        alignment_reason: prepared
            .decision
            .reason
            .describe(&prototype_names(&args.prototypes)),
        align_mode: align_mode.name(),
        placements: match &prepared.alignment {
            align::Alignment::Whole(ps) => Some(ps.clone()),
            _ => None,
        },
        placement,
        contacts: finished.contacts,
        contacts_note,
        rigid_edges: finished.rigid_edges,
        primitive_names: match &cycled.plan {
            Some(plan) => plan.primitive_names(),
            None => (0..model.primitives.len())
                .map(|k| format!("primitive {k}"))
                .collect(),
        },
        cycles: cycled.report(&weights),
        cycles_note: cycled.note.clone(),
        low_feet: crate::quality::low_feet::against_prototypes(
            &result,
            &prototypes.iter().collect::<Vec<_>>(),
        ),
        root_path_ratio,
        left_out_points,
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
        say!("{}", summary.alignment_reason);
        if let Some(ratio) = summary.root_path_ratio {
            say!(
                "root path {:.2} m, {:.1} % of the weighted prototypes' own",
                summary.quality.root_path_m,
                100.0 * ratio
            );
        }
        if let Some(note) = &left_out_note {
            say!("note: {note}");
        }
        if let Some(note) = summary.contacts_note.as_ref().filter(|_| {
            matches!(
                finishing.contacts,
                Err(ContactsOff::NoFeet { .. } | ContactsOff::NoLegs { .. })
            )
        }) {
            say!("note: {note}");
        }
        for g in &summary.guards {
            say!("warning: segment {} (primitive {}): time held back from frame {} to {} to keep it running forward", g.segment, g.primitive, g.start_frame, g.end_frame);
        }
    }
    Ok(())
}

/// Each prototype's file name, for the messages that name one.
fn prototype_names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| {
            p.file_name().map_or_else(
                || p.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            )
        })
        .collect()
}
