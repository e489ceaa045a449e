//! `hstmm estimate PROTOTYPE... --cuts "..." [--labels ...] [--points A,B] PERFORMANCE...
//! [--json | --jsonl]`: where each performance lies between the prototypes, primitive by
//! primitive (analysis by synthesis, `crate::estimate`).

use super::error::CliError;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::parse;
use crate::estimate::{
    analyse_cycles, estimate, label, segment_and_estimate, EstimateParams, LabelValue, Labels,
    PrimitiveEstimate, Travel,
};
use crate::hierarchy::{to_common_rate, HierarchicalModel, HierarchyParams};
use crate::motion::Motion;
use crate::segmentation::SegmentationParams;

#[derive(Debug, clap::Args)]
pub struct EstimateArgs {
    /// The prototypes, then the performances. How many are prototypes: --prototypes, else the
    /// number of --cuts, else the number of --labels.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// How many of the files are prototypes.
    #[arg(long)]
    prototypes: Option<usize>,
    /// One per prototype, in order: its primitives as inclusive frames "s,e;s,e;...". Without
    /// --cuts every prototype is one primitive.
    #[arg(long)]
    cuts: Vec<String>,
    /// The prototypes' labels, one each: numbers ("1,2,3": the performance gets the weighted
    /// value) or names ("sad,neutral,happy": the most-weighted name and its margin).
    #[arg(long)]
    labels: Option<String>,
    /// Points whose trajectories are κ for segmenting the performances (`A-B`: A relative to
    /// B); needed with more than one primitive unless --performance-cuts is given.
    #[arg(long)]
    points: Option<String>,
    /// Cuts of the performances by hand, one per performance: "s,e;s,e;...".
    #[arg(long)]
    performance_cuts: Vec<String>,
    /// Keep every weight ≥ 0 (convex combinations).
    #[arg(long)]
    convex: bool,
    /// λ of eq. 6 (normalised, default 1).
    #[arg(long)]
    lambda: Option<f64>,
    /// Print one JSON object with every performance.
    #[arg(long)]
    json: bool,
    /// Print one JSON line per performance as it is done.
    #[arg(long)]
    jsonl: bool,
    /// Cyclic prototypes (walks, runs) given as whole takes: "auto" (default) cuts prototypes
    /// and performances into cycles and fits each cycle to the cycle of the same phase; "off"
    /// fits whole takes.
    #[arg(long, default_value = "auto", value_parser = crate::cycles::CycleChoice::parse)]
    cycles: crate::cycles::CycleChoice,
    /// With cycles and named labels: "nearest" (default) labels a performance with the
    /// prototype its cycles are nearest to in eq. 6's energy, "weights" with the most-weighted
    /// label. Numbers are always the weighted value.
    #[arg(long, value_enum, default_value_t = LabelBy::Nearest)]
    label_by: LabelBy,
    #[command(flatten)]
    features: parse::FeatureOptions,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

/// `--label-by`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LabelBy {
    Nearest,
    Weights,
}

/// One cycle of a performance analysed cycle by cycle.
#[derive(Serialize)]
struct CycleOutput {
    #[serde(flatten)]
    fit: crate::estimate::CycleFit,
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<LabelValue>,
    /// The prototype nearest in eq. 6's energy.
    nearest: usize,
}

/// What cycle-by-cycle analysis adds to a performance's output.
#[derive(Serialize)]
struct CyclesOutput {
    /// How the label was chosen: "nearest" (eq. 6 energy over the cycles) or "weights".
    label_by: LabelBy,
    /// The prototype nearest over the cycles, and its label.
    nearest: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_label: Option<LabelValue>,
    /// The most-weighted prototype's label (weights summed over the cycles).
    #[serde(skip_serializing_if = "Option::is_none")]
    weights_label: Option<LabelValue>,
    /// Per prototype, the cycles' mean energy.
    energies: Vec<f64>,
    /// Why the performance was fitted as one clip (no two whole cycles).
    #[serde(skip_serializing_if = "Option::is_none")]
    whole: Option<String>,
    /// The roots' travel along the floor was compared beside the points (bodies aligned frame
    /// by frame).
    travel: bool,
    /// The feet's support was compared too: the shares of each cycle with no foot on the floor
    /// and with both feet on it.
    support: bool,
    cycles: Vec<CycleOutput>,
}

#[derive(Serialize)]
struct PrimitiveOutput {
    #[serde(flatten)]
    estimate: PrimitiveEstimate,
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<LabelValue>,
}

#[derive(Serialize)]
struct PerformanceOutput {
    file: String,
    weights: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<LabelValue>,
    #[serde(skip_serializing_if = "Option::is_none")]
    label_margin: Option<f64>,
    residual: f64,
    explained: f64,
    /// "whole", "hand", "cycles" or "cut with prototype K's templates, refined by synthesis".
    segmentation: String,
    primitives: Vec<PrimitiveOutput>,
    /// Cycle by cycle: each cycle's fit, the nearest prototype, which label is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    cycles: Option<CyclesOutput>,
}

#[derive(Serialize)]
struct Failure {
    file: String,
    error: String,
}

#[derive(Serialize)]
#[serde(untagged)]
enum Outcome {
    Done(Box<PerformanceOutput>),
    Failed(Failure),
}

#[derive(Serialize)]
struct Output {
    prototypes: Vec<String>,
    performances: Vec<Outcome>,
}

fn parse_labels(text: &str, count: usize) -> Result<Labels, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != count {
        return Err(format!(
            "--labels: {} labels for {count} prototypes",
            parts.len()
        ));
    }
    let numbers: Option<Vec<f64>> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    Ok(match numbers {
        Some(v) => Labels::Numeric(v),
        None => Labels::Categorical(parts.iter().map(|p| p.to_string()).collect()),
    })
}

/// What the model needs besides the files.
struct Setup<'a> {
    args: &'a EstimateArgs,
    prototypes: Vec<Motion>,
    cuts: Vec<Vec<(usize, usize)>>,
    model: HierarchicalModel,
    params: HierarchyParams,
    labels: Option<Labels>,
    segmentation: SegmentationParams,
    /// With cycles: the plan and the prototypes as the model saw them.
    cycled: Option<(crate::cycles::CyclePlan, crate::align::Prepared)>,
}

fn analyse(setup: &Setup, index: usize, path: &Path) -> Result<PerformanceOutput, String> {
    let args = setup.args;
    let (_, performance) = setup.args.read.read(path).map_err(|e| e.to_string())?;
    let options = EstimateParams {
        convex: args.convex,
        ..EstimateParams::default()
    };
    if let Some((plan, prepared)) = &setup.cycled {
        return analyse_by_cycles(setup, plan, prepared, path, &performance, &options);
    }
    let (e, how) = if let Some(text) = args.performance_cuts.get(index) {
        let cuts = parse::cuts(text)?;
        let e = estimate(&setup.model, &setup.params, &performance, &cuts, &options)
            .map_err(|e| e.to_string())?;
        (e, "hand".to_string())
    } else {
        let points = args.points.as_deref().map(parse::names).unwrap_or_default();
        if points.is_empty() && setup.model.primitives.len() > 1 {
            return Err(
                "more than one primitive: give --points to segment the performance, or \
                        --performance-cuts"
                    .into(),
            );
        }
        let analysed = segment_and_estimate(
            &setup.model,
            &setup.params,
            &setup.prototypes,
            &setup.cuts,
            &points,
            crate::estimate::Performance::as_recorded(&performance),
            &setup.segmentation,
            &options,
        )?;
        let names: Vec<String> = (0..setup.prototypes.len())
            .map(|p| format!("prototype {p}"))
            .collect();
        let how = analysed.how(&names);
        (analysed.estimate, how)
    };
    let (overall_label, margin) = match &setup.labels {
        Some(l) => {
            let (v, m) = label(l, &e.weights);
            (Some(v), m)
        }
        None => (None, None),
    };
    Ok(PerformanceOutput {
        file: path.display().to_string(),
        weights: e.weights.clone(),
        label: overall_label,
        label_margin: margin,
        residual: e.residual,
        explained: e.explained,
        segmentation: how,
        primitives: e
            .primitives
            .into_iter()
            .map(|p| PrimitiveOutput {
                label: setup.labels.as_ref().map(|l| label(l, &p.weights).0),
                estimate: p,
            })
            .collect(),
        cycles: None,
    })
}

/// A performance analysed cycle by cycle against prototypes cut into cycles.
fn analyse_by_cycles(
    setup: &Setup,
    plan: &crate::cycles::CyclePlan,
    prepared: &crate::align::Prepared,
    path: &Path,
    performance: &Motion,
    options: &EstimateParams,
) -> Result<PerformanceOutput, String> {
    let local = prepared
        .alignment
        .performance(&prepared.world[0], performance);
    let track = prepared
        .alignment
        .performance_track(&prepared.world[0], performance);
    let a = analyse_cycles(
        &setup.model,
        &setup.params,
        plan,
        performance,
        &local,
        Travel::of(prepared.alignment.prototype_tracks(), track.as_deref()),
        options,
    )
    .map_err(|e| e.to_string())?;
    let nearest = a.nearest().ok_or("no prototypes")?;
    let labels = setup.labels.as_ref();
    let weights_label = labels.map(|l| label(l, &a.weights));
    let nearest_label = labels.map(|l| match l {
        Labels::Categorical(names) => LabelValue::Category(names[nearest].clone()),
        Labels::Numeric(values) => LabelValue::Number(values[nearest]),
    });
    let label_by = match labels {
        Some(Labels::Categorical(_)) => setup.args.label_by,
        _ => LabelBy::Weights,
    };
    let (overall, margin) = match (label_by, &weights_label, &nearest_label) {
        (LabelBy::Nearest, _, Some(n)) => {
            // The margin of the nearest: how much more energy the next nearest label needs.
            let mut others: Vec<f64> = (0..a.energies.len())
                .filter(|&q| match labels {
                    Some(Labels::Categorical(names)) => names[q] != names[nearest],
                    _ => q != nearest,
                })
                .map(|q| a.energies[q])
                .collect();
            others.sort_by(f64::total_cmp);
            let margin = others.first().map(|e| e - a.energies[nearest]);
            (Some(n.clone()), margin)
        }
        (_, Some((v, m)), _) => (Some(v.clone()), *m),
        _ => (None, None),
    };
    let cycles = a
        .cycles
        .iter()
        .map(|c| CycleOutput {
            label: labels.map(|l| label(l, &c.weights).0),
            nearest: (0..c.energies.len())
                .min_by(|&x, &y| c.energies[x].total_cmp(&c.energies[y]))
                .unwrap_or(0),
            fit: c.clone(),
        })
        .collect();
    Ok(PerformanceOutput {
        file: path.display().to_string(),
        weights: a.weights.clone(),
        label: overall,
        label_margin: margin,
        residual: a.residual,
        explained: (1.0 - a.residual).max(0.0),
        segmentation: "cycles".into(),
        primitives: Vec::new(),
        cycles: Some(CyclesOutput {
            label_by,
            nearest,
            nearest_label,
            weights_label: weights_label.map(|(v, _)| v),
            energies: a.energies.clone(),
            whole: a.whole.clone(),
            travel: a.travel,
            support: a.support,
            cycles,
        }),
    })
}

pub fn run(args: &EstimateArgs) -> Result<(), CliError> {
    let count = args
        .prototypes
        .or((!args.cuts.is_empty()).then_some(args.cuts.len()))
        .or(args
            .labels
            .as_deref()
            .map(|l| l.split(',').count()))
        .ok_or("say how many of the files are prototypes: --prototypes N (or one --cuts, or --labels, per prototype)")?;
    if count < 2 {
        return Err(format!(
            "{count} prototype(s): estimate weighs a performance between prototypes and needs at \
             least two (with one, its weight is 1 whatever the performance)"
        )
        .into());
    }
    if count >= args.files.len() {
        return Err(format!(
            "{count} prototypes among {} files: give at least one prototype and one performance",
            args.files.len()
        )
        .into());
    }
    let (prototype_files, performance_files) = args.files.split_at(count);
    if args.performance_cuts.len() > performance_files.len() {
        return Err(format!(
            "{} --performance-cuts for {} performances",
            args.performance_cuts.len(),
            performance_files.len()
        )
        .into());
    }
    let mut prototypes = Vec::with_capacity(count);
    for path in prototype_files {
        prototypes.push(args.read.read(path)?.1);
    }
    // Markers some prototype never recorded are left out (as `morph` does).
    let recorded = crate::motion::recorded::with_recorded_points(prototypes)
        .map_err(|e| format!("prototypes: {e}"))?;
    if let Some(note) = recorded.note() {
        eprintln!("note: {note}");
    }
    let prototypes = recorded.motions;
    let cuts = parse::prototype_cuts(&args.cuts, &prototypes)?;
    let labels = args
        .labels
        .as_deref()
        .map(|l| parse_labels(l, count))
        .transpose()?;
    let mut params = HierarchyParams::default();
    if let Some(lambda) = args.lambda {
        params.correspondence.lambda = lambda;
    }
    let (common, common_cuts) = to_common_rate(&prototypes, &cuts).map_err(|e| e.to_string())?;
    // Whole takes of walks and runs are analysed cycle by cycle (in the frame of their root and
    // heading); anything else as the files are.
    let cycled = if args.cuts.is_empty() && args.cycles.is_on() {
        let c = crate::cycles::Cycled::prepare(common.clone(), None, args.cycles)
            .map_err(|e| e.to_string())?;
        c.plan.clone().map(|plan| (plan, c))
    } else {
        None
    };
    let (model, cycled) = match cycled {
        Some((plan, c)) => {
            let prepared = crate::align::prepare(c.motions, crate::align::AlignMode::Auto);
            let model = HierarchicalModel::build(&prepared.motions, &c.cuts, &params)
                .map_err(|e| e.to_string())?;
            (model, Some((plan, prepared)))
        }
        None => {
            let model = HierarchicalModel::build(&common, &common_cuts, &params)
                .map_err(|e| e.to_string())?;
            (model, None)
        }
    };
    let mut segmentation = SegmentationParams::default();
    args.features.apply(&mut segmentation.features);
    let setup = Setup {
        args,
        prototypes,
        cuts,
        model,
        params,
        labels,
        segmentation,
        cycled,
    };
    let mut outcomes = Vec::with_capacity(performance_files.len());
    for (index, path) in performance_files.iter().enumerate() {
        let outcome = match analyse(&setup, index, path) {
            Ok(o) => Outcome::Done(Box::new(o)),
            Err(error) => Outcome::Failed(Failure {
                file: path.display().to_string(),
                error,
            }),
        };
        if args.jsonl {
            super::print_json(&outcome)?;
        } else if !args.json {
            print_text(&outcome);
        }
        outcomes.push(outcome);
    }
    if args.json {
        super::print_json(&Output {
            prototypes: prototype_files
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            performances: outcomes,
        })?;
    }
    Ok(())
}

fn print_text(outcome: &Outcome) {
    let fmt = |w: &[f64]| {
        w.iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let text = |l: &Option<LabelValue>| match l {
        Some(LabelValue::Number(v)) => format!(" label {v:.3}"),
        Some(LabelValue::Category(c)) => format!(" label {c}"),
        None => String::new(),
    };
    match outcome {
        Outcome::Failed(f) => say!("{}: error: {}", f.file, f.error),
        Outcome::Done(o) => {
            say!(
                "{}: weights {}{} residual {:.4} ({})",
                o.file,
                fmt(&o.weights),
                text(&o.label),
                o.residual,
                o.segmentation
            );
            if let Some(c) = &o.cycles {
                say!(
                    "  label by {}: nearest prototype {}{}, most weighted{}{}",
                    match c.label_by {
                        LabelBy::Nearest => "eq. 6 energy (nearest prototype)",
                        LabelBy::Weights => "weights (most weighted)",
                    },
                    c.nearest,
                    text(&c.nearest_label),
                    text(&c.weights_label),
                    c.whole
                        .as_ref()
                        .map(|w| format!(" (one clip: {w})"))
                        .unwrap_or_default()
                );
                for (k, cycle) in c.cycles.iter().enumerate() {
                    say!(
                        "  cycle {:>2} frames {:>5}-{:<5} weights {}{} nearest {} residual {:.4}",
                        k,
                        cycle.fit.start,
                        cycle.fit.end,
                        fmt(&cycle.fit.weights),
                        text(&cycle.label),
                        cycle.nearest,
                        cycle.fit.residual
                    );
                }
            }
            for p in &o.primitives {
                say!(
                    "  primitive {:>2} frames {:>5}-{:<5} weights {}{} residual {:.4}",
                    p.estimate.primitive,
                    p.estimate.start,
                    p.estimate.end,
                    fmt(&p.estimate.weights),
                    text(&p.label),
                    p.estimate.residual
                );
            }
        }
    }
}
