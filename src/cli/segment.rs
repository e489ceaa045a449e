//! `hstmm segment TEMPLATE --cuts ... --points ... SEQUENCE... [--also FILE=CUTS]...
//! [--body-frame | --world-frame] [--first-stage] [--json | --jsonl] [--curves] [--jobs N]`:
//! automatic segmentation of sequences from hand-cut templates by aligning whole trajectories
//! (section 2.2's task; `--first-stage`: eqs. 1-4 alone), with a confidence for every
//! primitive and boundary; many sequences are segmented on all cores, one JSON line each (a
//! file that fails is `{file, error}` and the rest go on), with a progress bar on stderr when
//! it is a terminal.

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::features::{parse_point_specs, reduced_trajectory_in, KappaFrame};
use crate::segmentation::learn::{self, Example, LearnParams};
use crate::segmentation::{
    boundary_confidences, boundary_frames, confidences, segment_sequence,
    segment_with_learned_templates, templates_from_cuts, RefineParams, Segment, SegmentationError,
    SegmentationParams, SegmentationResult, Template, DOUBTFUL_CONFIDENCE,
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
    pub(super) sequences: Vec<PathBuf>,
    /// Print JSON (one object; with several sequences, one per line as --jsonl).
    #[arg(long)]
    pub(super) json: bool,
    /// One JSON object per sequence, one per line, as each is done (in the given order).
    #[arg(long)]
    pub(super) jsonl: bool,
    /// Threads for many sequences (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Include the δ curve of every primitive (Fig. 8) and the key features in the JSON.
    #[arg(long)]
    curves: bool,
    /// Another cut example of the same primitives, "FILE=s0,e0;s1,e1;..." (repeatable): each
    /// primitive is matched with whichever example fits it best.
    #[arg(long = "also", value_name = "FILE=CUTS")]
    also: Vec<String>,
    /// κ in the body's frame (turned with its heading): movements match whichever way the
    /// performers face. Without it or --world-frame, each file's natural frame: writing (a
    /// file with a pen state) in its page's axes, so a word matches on a tablet, a board or a
    /// turned page; a body whose points are all relative to another ("Hand_R-Hips") in its
    /// own frame; anything else as recorded.
    #[arg(long, conflicts_with = "world_frame")]
    body_frame: bool,
    /// κ as recorded, in the files' own axes (where the takes all face one way and which way
    /// tells movements apart).
    #[arg(long)]
    world_frame: bool,
    /// Eqs. 1-4 alone (the paper's method), without the refinement by whole trajectories.
    #[arg(long)]
    first_stage: bool,
    /// Align the templates as cut, without mapping each onto the pose and amplitude its
    /// primitive was first found with, nor trying that from other placements
    /// (segmentation::adapt, segmentation::placement).
    #[arg(long)]
    no_adapt: bool,
    /// Boundaries whose confidence is below this are doubtful: marked in the output, and a
    /// batch ends with a summary of them on stderr (the sequences to inspect).
    #[arg(long, value_name = "CONFIDENCE", default_value_t = DOUBTFUL_CONFIDENCE)]
    pub(super) doubtful_below: f64,
    /// Learn from the batch: segment every sequence, then again with the primitives the
    /// other sequences got surely (segmentation::learn) as more templates; where the
    /// boundaries are placed, the cut examples are preferred (--learned-surcharge).
    #[arg(long)]
    learn: bool,
    /// With --learn: a found primitive at least this sure is an example for the others.
    #[arg(long, value_name = "CONFIDENCE", default_value_t = LearnParams::default().min_confidence)]
    learn_confidence: f64,
    /// With --learn: how many examples of each primitive a sequence gets from the others.
    #[arg(long, value_name = "N", default_value_t = LearnParams::default().sets)]
    learn_sets: usize,
    /// With --learn: extra cost per sample of a learned template against a cut one where the
    /// boundaries are placed (0: alike).
    #[arg(
        long,
        value_name = "COST",
        allow_negative_numbers = true,
        default_value_t = RefineParams::default().learned_surcharge
    )]
    learned_surcharge: f64,
    /// Extra cost of each step that runs a template faster than performed or holds it
    /// inside (segmentation::refine): higher is stiffer. The default suits body movements
    /// that styles hurry through or dwell on, and handwriting across writers (README).
    #[arg(
        long,
        value_name = "COST",
        allow_negative_numbers = true,
        default_value_t = RefineParams::default().warp_penalty
    )]
    warp_penalty: f64,
    /// A template may run up to this many times as fast as performed.
    #[arg(long, value_name = "N", default_value_t = RefineParams::default().max_speedup)]
    max_speedup: usize,
    /// Every occurrence of the template's primitives in each recording (long sessions with
    /// rests and other movements), each segmented with its confidences
    /// (segmentation::spotting); the time between them is listed as unmatched.
    #[arg(long, conflicts_with_all = ["first_stage", "learn", "curves"])]
    pub(super) all: bool,
    /// With --all: leave out occurrences less sure than this (from 0 to 1).
    #[arg(
        long,
        value_name = "CONFIDENCE",
        default_value_t = 0.0,
        requires = "all"
    )]
    pub(super) min_confidence: f64,
    /// With --all: only occurrences of the whole sequence, none that starts or stops part-way.
    #[arg(long, requires = "all")]
    pub(super) whole_only: bool,
    /// With --all: a primitive may be performed at most this many times as slowly as its
    /// template (pauses left out); lower finds more occurrences among long rests and other
    /// movements, and more false ones (docs/evaluation.md).
    #[arg(long, value_name = "FACTOR", default_value_t = crate::segmentation::spotting::SpotParams::default().max_slowdown, requires = "all")]
    pub(super) max_slowdown: f64,
    /// With --all: every occurrence of this one primitive (numbered from 0) instead.
    #[arg(long, value_name = "N", requires = "all")]
    pub(super) primitive: Option<usize>,
    #[command(flatten)]
    features: parse::FeatureOptions,
    #[command(flatten)]
    pub(super) read: super::parse::ReadArgs,
}

#[derive(Serialize)]
struct CurvePoint {
    window_start: usize,
    start: usize,
    end: usize,
    delta: f64,
}

/// A boundary between neighbouring primitives, how sure it is, and where the best
/// segmentation with it elsewhere puts it (not with --first-stage).
#[derive(Serialize)]
pub(super) struct Boundary {
    pub(super) frame: usize,
    pub(super) confidence: f64,
    /// Confidence below `--doubtful-below`: one to inspect.
    pub(super) doubtful: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) alternative: Option<usize>,
}

#[derive(Serialize)]
struct Output {
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    segments: Vec<Segment>,
    /// Per primitive, in [0, 1] (see `segmentation::Segmentation`).
    confidence: Vec<f64>,
    /// Per primitive, which cut example matched it (0: TEMPLATE, 1..: each --also).
    #[serde(skip_serializing_if = "Option::is_none")]
    template_set: Option<Vec<usize>>,
    boundaries: Vec<Boundary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<Vec<Vec<CurvePoint>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sequence_key_features: Option<Vec<usize>>,
    /// With --learn: the batch's files whose sure primitives helped find this one's.
    #[serde(skip_serializing_if = "Option::is_none")]
    learned_from: Option<Vec<String>>,
}

/// The template's templates and its point specs, made once for every sequence.
pub(super) struct Setup {
    /// One set of templates per cut example.
    pub(super) sets: Vec<Vec<crate::segmentation::Template>>,
    names: Vec<String>,
    /// `None`: each file's [`KappaFrame::natural`].
    frame: Option<KappaFrame>,
    pub(super) params: SegmentationParams,
}

/// The templates of one cut example.
fn template_set(
    args: &SegmentArgs,
    path: &std::path::Path,
    cuts: &str,
    names: &[&str],
    frame: Option<KappaFrame>,
    params: &SegmentationParams,
) -> Result<Vec<crate::segmentation::Template>, CliError> {
    let (_, template) = args.read.read(path)?;
    let cuts = parse::cuts(cuts).map_err(|e| format!("{}: {e}", path.display()))?;
    let specs =
        parse_point_specs(&template, names).map_err(|e| format!("{}: {e}", path.display()))?;
    let frame = frame.unwrap_or_else(|| KappaFrame::natural(&template, &specs));
    let kappa = reduced_trajectory_in(&template, &specs, frame)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let dims = specs.len() * 3;
    Ok(
        templates_from_cuts(&kappa, dims, template.fps(), &cuts, params)
            .map_err(|e| format!("template {}: {e}", path.display()))?,
    )
}

/// The templates of TEMPLATE and every `--also`, and the settings, from the arguments.
pub(super) fn setup(args: &SegmentArgs) -> Result<Setup, CliError> {
    if !(0.0..=1.0).contains(&args.doubtful_below) {
        return Err(format!(
            "--doubtful-below {}: a confidence, from 0 to 1",
            args.doubtful_below
        )
        .into());
    }
    let names = parse::names(&args.points);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut params = SegmentationParams::default();
    args.features.apply(&mut params.features);
    params.refine.adapt = !args.no_adapt;
    params.refine.learned_surcharge = args.learned_surcharge;
    params.refine.warp_penalty = args.warp_penalty;
    params.refine.max_speedup = args.max_speedup;
    if let Err((name, value)) = params.refine.validate() {
        // The library names the setting; the user typed the option (the others keep their
        // defaults, which are in range).
        let (option, range) = match name {
            "learned_surcharge" => ("--learned-surcharge", "a cost per sample, from 0 to 1000"),
            "warp_penalty" => ("--warp-penalty", "a cost per step, from 0 to 1000"),
            "max_speedup" => ("--max-speedup", "from 1 to 100"),
            _ => (name, "out of range"),
        };
        return Err(format!("{option} {value}: {range}").into());
    }
    // Unless a frame is asked for, each file's natural one (KappaFrame::natural).
    let frame = if args.body_frame {
        Some(KappaFrame::Body)
    } else {
        args.world_frame.then_some(KappaFrame::World)
    };
    let mut sets = vec![template_set(
        args,
        &args.template,
        &args.cuts,
        &refs,
        frame,
        &params,
    )?];
    for also in &args.also {
        let (file, cuts) = also
            .rsplit_once('=')
            .ok_or_else(|| format!("--also {also:?}: expected FILE=CUTS"))?;
        sets.push(template_set(
            args,
            std::path::Path::new(file),
            cuts,
            &refs,
            frame,
            &params,
        )?);
    }
    Ok(Setup {
        sets,
        names,
        frame,
        params,
    })
}

pub fn run(args: &SegmentArgs) -> Result<(), CliError> {
    let learning = args
        .learn
        .then_some(LearnParams {
            min_confidence: args.learn_confidence,
            sets: args.learn_sets,
        })
        .map(|p| match p.validate() {
            Ok(()) => Ok(p),
            // The library names the setting; the user typed the option.
            Err(SegmentationError::BadLearnParams {
                name: "min_confidence",
                value,
            }) => Err(format!(
                "--learn-confidence {value}: a confidence, from 0 to 1"
            )),
            Err(SegmentationError::BadLearnParams { value, .. }) => Err(format!(
                "--learn-sets {value}: from 1 to {}",
                learn::MAX_LEARNED_SETS
            )),
            Err(e) => Err(e.to_string()),
        })
        .transpose()?;
    if learning.is_some() && args.first_stage {
        return Err(
            "--learn helps the alignment find the primitives; --first-stage (eqs. 1-4) does \
             not use it"
                .into(),
        );
    }
    let setup = setup(args)?;
    if args.sequences.len() == 1 && !args.jsonl {
        if args.learn {
            return Err(
                "--learn: a batch learns from its other sequences; give two or more".into(),
            );
        }
        let path = &args.sequences[0];
        let (output, fps) = segment_one(args, &setup, path, &[])?;
        return print(args, &output, fps);
    }
    // Many: on all cores, one line per sequence in the given order.
    let threads = args.jobs.unwrap_or_else(crate::parallel::cores).max(1);
    let rounds = if args.learn { 2 } else { 1 };
    let bar = progress_bar(args.sequences.len() * rounds);
    let learned = match learning {
        Some(p) => Some(learn_from_batch(args, &setup, &p, threads, bar.as_ref())?),
        None => None,
    };
    let indexed: Vec<(usize, PathBuf)> = args.sequences.iter().cloned().enumerate().collect();
    let lines = crate::parallel::map(indexed, threads, |(i, path)| {
        let (sets, from) = learned
            .as_ref()
            .map_or_else(Default::default, |l| l.for_sequence(i));
        let done = segment_one(args, &setup, &path, &sets).map(|(mut output, fps)| {
            if learned.is_some() {
                output.learned_from = Some(from);
            }
            (output, fps)
        });
        let outcome = match &done {
            Ok((output, _)) => Ok(doubtful_of(output)),
            Err(_) => Err(()),
        };
        let line = match done {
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
        (line, outcome)
    })
    .ok_or_else(|| CliError::Internal("a segmentation worker stopped".into()))?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let mut outcomes = Vec::with_capacity(lines.len());
    for (line, outcome) in lines {
        let line = line.map_err(CliError::Internal)?;
        say!("{line}");
        outcomes.push(outcome);
    }
    let mut summary = batch_summary(&args.sequences, &outcomes, args.doubtful_below);
    if let Some(l) = &learned {
        summary.push_str(&format!("\n{}", l.describe()));
    }
    super::embedded::note(&summary);
    Ok(())
}

/// What a batch learned from itself ([`learn`]): the most confident examples of each
/// primitive and their templates, cut from the sequences they were found in.
struct Learned {
    learned: learn::Learned,
    /// The sequences' files, to name where examples came from.
    files: Vec<String>,
    /// The first cut example, standing in where a primitive has too few examples.
    fallback: Vec<Template>,
    params: LearnParams,
}

impl Learned {
    /// Sequence `i`'s learned template sets (never from itself), and the files they came from.
    fn for_sequence(&self, i: usize) -> (Vec<Vec<Template>>, Vec<String>) {
        let primitives: Vec<usize> = (0..self.fallback.len()).collect();
        let sets = self
            .learned
            .for_sequence(i, &primitives, &self.fallback, self.params.sets);
        let files = sets
            .sources()
            .iter()
            .filter_map(|&s| self.files.get(s).cloned())
            .collect();
        (sets.sets, files)
    }

    fn describe(&self) -> String {
        let l = &self.learned;
        let lost = if l.lost > 0 {
            format!(
                " ({} more could not be cut: their files could not be read again)",
                l.lost
            )
        } else {
            String::new()
        };
        format!(
            "learned {} examples of {} of {} primitives (confidence at least {:.2}) from {} \
             sequences{lost}",
            l.examples.len(),
            l.primitives().len(),
            self.fallback.len(),
            self.params.min_confidence,
            l.sources().len()
        )
    }
}

/// The first round of `--learn`: every sequence segmented with the cut examples, the sure
/// primitives' best examples kept and cut from their sequences (each read once more).
fn learn_from_batch(
    args: &SegmentArgs,
    setup: &Setup,
    params: &LearnParams,
    threads: usize,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<Learned, CliError> {
    let fallback = setup.sets.first().cloned().ok_or("no templates")?;
    let primitives: Vec<usize> = (0..fallback.len()).collect();
    let indexed: Vec<(usize, PathBuf)> = args.sequences.iter().cloned().enumerate().collect();
    let found = crate::parallel::map(indexed, threads, |(i, path)| {
        let examples = segment_one(args, setup, &path, &[]).map_or_else(
            |_| Vec::new(),
            |(o, _)| {
                learn::examples(
                    &o.segments,
                    &o.confidence,
                    &primitives,
                    i,
                    params.min_confidence,
                )
            },
        );
        if let Some(bar) = bar {
            bar.inc(1);
        }
        examples
    })
    .ok_or_else(|| CliError::Internal("a segmentation worker stopped".into()))?;
    let best = learn::best_examples(found.into_iter().flatten(), params.sets);
    let mut sequences: Vec<usize> = best.iter().map(|e| e.sequence).collect();
    sequences.sort_unstable();
    sequences.dedup();
    let cut = crate::parallel::map(sequences, threads, |s| {
        let mine: Vec<Example> = best.iter().filter(|e| e.sequence == s).copied().collect();
        let kappa = args
            .sequences
            .get(s)
            .ok_or("no such sequence")
            .map_err(CliError::from)
            .and_then(|path| sequence_kappa(args, setup, path));
        mine.into_iter()
            .map(|e| {
                let template = kappa.as_ref().ok().and_then(|(k, dims, fps)| {
                    learn::example_template(k, *dims, *fps, &e, &setup.params).ok()
                });
                (e, template)
            })
            .collect::<Vec<_>>()
    })
    .ok_or_else(|| CliError::Internal("a segmentation worker stopped".into()))?;
    Ok(Learned {
        learned: learn::Learned::from_cut(cut.into_iter().flatten().collect()),
        files: args
            .sequences
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
        fallback,
        params: *params,
    })
}

/// A doubtful boundary of one sequence: which (between primitives `after` and `after + 1`),
/// its frame and confidence.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Doubt {
    after: usize,
    frame: usize,
    confidence: f64,
}

fn doubtful_of(output: &Output) -> Vec<Doubt> {
    output
        .boundaries
        .iter()
        .enumerate()
        .filter(|(_, b)| b.doubtful)
        .map(|(after, b)| Doubt {
            after,
            frame: b.frame,
            confidence: b.confidence,
        })
        .collect()
}

/// How many least sure boundaries a batch's summary names.
const SUMMARY_LISTED: usize = 10;

/// What a batch found, for stderr: how many sequences failed, how many boundaries are doubtful
/// in how many sequences, and the least sure of them with their files, so the researcher
/// knows which to inspect.
fn batch_summary(files: &[PathBuf], outcomes: &[Result<Vec<Doubt>, ()>], below: f64) -> String {
    let failed = outcomes.iter().filter(|o| o.is_err()).count();
    let mut doubts: Vec<(&PathBuf, Doubt)> = files
        .iter()
        .zip(outcomes)
        .filter_map(|(f, o)| o.as_ref().ok().map(|d| (f, d)))
        .flat_map(|(f, d)| d.iter().map(move |&d| (f, d)))
        .collect();
    let sequences = files
        .iter()
        .zip(outcomes)
        .filter(|(_, o)| o.as_ref().is_ok_and(|d| !d.is_empty()))
        .count();
    let mut text = format!(
        "segmented {} of {} sequences{}; {} boundaries doubtful (confidence below {below:.2}) in \
         {sequences} of them",
        outcomes.len() - failed,
        outcomes.len(),
        if failed > 0 {
            format!(" ({failed} failed: see their \"error\" lines)")
        } else {
            String::new()
        },
        doubts.len(),
    );
    doubts.sort_by(|a, b| a.1.confidence.total_cmp(&b.1.confidence));
    if !doubts.is_empty() {
        let shown = doubts.len().min(SUMMARY_LISTED);
        text.push_str(&format!(
            "; the least sure{}:",
            if shown < doubts.len() {
                format!(" {shown}")
            } else {
                String::new()
            }
        ));
        for (file, d) in doubts.iter().take(shown) {
            text.push_str(&format!(
                "\n  {}: boundary {}|{} at frame {}, confidence {:.2}",
                file.display(),
                d.after,
                d.after + 1,
                d.frame,
                d.confidence
            ));
        }
    }
    text
}

/// A bar on stderr when it is a terminal (indicatif).
fn progress_bar(total: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal as _;
    if !std::io::stderr().is_terminal() || super::embedded::is_active() {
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

/// A bar on stderr counting frames gone through, when it is a terminal (`--all`); each
/// recording adds its frames to its length.
pub(super) fn progress_bar_frames() -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal as _;
    if !std::io::stderr().is_terminal() || super::embedded::is_active() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
    {
        bar.set_style(style);
    }
    Some(bar)
}

/// What either method found in one sequence.
struct Found {
    segments: Vec<Segment>,
    confidence: Vec<f64>,
    boundary_confidence: Vec<f64>,
    /// Per boundary, where the best segmentation with it elsewhere puts it (empty for eqs.
    /// 1-4).
    boundary_alternative: Vec<Option<usize>>,
    template_sets: Option<Vec<usize>>,
    /// Eqs. 1-4's result, for the δ curves.
    first: Option<SegmentationResult>,
}

/// A sequence's κ, its coordinate count and its rate.
pub(super) fn sequence_kappa(
    args: &SegmentArgs,
    setup: &Setup,
    path: &std::path::Path,
) -> Result<(Vec<f64>, usize, f64), CliError> {
    let (_, sequence) = args.read.read(path)?;
    let refs: Vec<&str> = setup.names.iter().map(String::as_str).collect();
    let s_specs =
        parse_point_specs(&sequence, &refs).map_err(|e| format!("{}: {e}", path.display()))?;
    let frame = setup
        .frame
        .unwrap_or_else(|| KappaFrame::natural(&sequence, &s_specs));
    let s_kappa = reduced_trajectory_in(&sequence, &s_specs, frame)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((s_kappa, s_specs.len() * 3, sequence.fps()))
}

/// One sequence segmented with the cut examples (and `learned` template sets helping to find
/// the primitives): the output and the sequence's rate.
fn segment_one(
    args: &SegmentArgs,
    setup: &Setup,
    path: &std::path::Path,
    learned: &[Vec<Template>],
) -> Result<(Output, f64), CliError> {
    let (s_kappa, dims, fps) = sequence_kappa(args, setup, path)?;
    let failed = |e: crate::segmentation::SegmentationError| format!("{}: {e}", path.display());
    let Found {
        segments,
        confidence,
        boundary_confidence,
        boundary_alternative,
        template_sets,
        first,
    } = if args.first_stage {
        let templates = setup.sets.first().ok_or("no templates")?;
        let r = segment_sequence(templates, &s_kappa, dims, fps, &setup.params).map_err(failed)?;
        let confidence = confidences(&r);
        let boundary = boundary_confidences(&confidence);
        Found {
            segments: r.segments.clone(),
            confidence,
            boundary_confidence: boundary,
            boundary_alternative: Vec::new(),
            template_sets: None,
            first: Some(r),
        }
    } else {
        let r = segment_with_learned_templates(
            &setup.sets,
            learned,
            &s_kappa,
            dims,
            fps,
            &setup.params,
        )
        .map_err(failed)?;
        let sets = (setup.sets.len() > 1).then(|| r.template_set.clone());
        // Eqs. 1-4's δ curves are shown, not used: computed only when asked for.
        let first = match setup.sets.first() {
            Some(templates) if args.curves => {
                segment_sequence(templates, &s_kappa, dims, fps, &setup.params).ok()
            }
            _ => None,
        };
        Found {
            segments: r.segments,
            confidence: r.confidence,
            boundary_confidence: r.boundary_confidence,
            boundary_alternative: r.boundary_alternative,
            template_sets: sets,
            first,
        }
    };
    let boundaries = boundary_frames(&segments)
        .into_iter()
        .zip(&boundary_confidence)
        .enumerate()
        .map(|(b, (frame, &confidence))| Boundary {
            frame,
            confidence,
            doubtful: confidence < args.doubtful_below,
            alternative: boundary_alternative.get(b).copied().flatten(),
        })
        .collect();
    let output = Output {
        file: (args.sequences.len() > 1 || args.jsonl).then(|| path.display().to_string()),
        confidence,
        template_set: template_sets,
        boundaries,
        curves: first.as_ref().filter(|_| args.curves).map(|result| {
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
        sequence_key_features: first
            .as_ref()
            .filter(|_| args.curves)
            .map(|result| result.sequence_features.frames.clone()),
        segments,
        learned_from: None,
    };
    Ok((output, fps))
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
    if !output.boundaries.is_empty() {
        say!("boundary   frame  confidence  else_at");
        for (b, boundary) in output.boundaries.iter().enumerate() {
            let pair = format!("{b}|{}", b + 1);
            let else_at = boundary
                .alternative
                .map_or_else(|| "-".to_string(), |f| f.to_string());
            say!(
                "{pair:>8} {:>7} {:>11.2} {else_at:>8}{}",
                boundary.frame,
                boundary.confidence,
                if boundary.doubtful { "  doubtful" } else { "" }
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batch_summary_counts_failures_and_lists_the_least_sure_boundaries() {
        let files: Vec<PathBuf> = ["a.csv", "b.csv", "c.csv"].map(PathBuf::from).to_vec();
        let doubt = |after, frame, confidence| Doubt {
            after,
            frame,
            confidence,
        };
        let outcomes = vec![
            Ok(vec![doubt(0, 40, 0.25), doubt(2, 300, 0.05)]),
            Err(()),
            Ok(Vec::new()),
        ];
        let text = batch_summary(&files, &outcomes, 0.3);
        assert!(
            text.starts_with(
                "segmented 2 of 3 sequences (1 failed: see their \"error\" lines); 2 boundaries \
                 doubtful (confidence below 0.30) in 1 of them; the least sure:"
            ),
            "{text}"
        );
        let listed: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(
            listed,
            [
                "  a.csv: boundary 2|3 at frame 300, confidence 0.05",
                "  a.csv: boundary 0|1 at frame 40, confidence 0.25"
            ]
        );
        // Many: only the least sure are named.
        let many: Vec<Result<Vec<Doubt>, ()>> = (0..20)
            .map(|i| Ok(vec![doubt(0, i, i as f64 / 100.0)]))
            .collect();
        let names: Vec<PathBuf> = (0..20).map(|i| PathBuf::from(format!("{i}.csv"))).collect();
        let text = batch_summary(&names, &many, 0.3);
        assert!(text.contains("20 boundaries doubtful") && text.contains("least sure 10:"));
        assert_eq!(text.lines().count(), 1 + SUMMARY_LISTED);
        assert!(text.lines().nth(1).unwrap().starts_with("  0.csv:"));
        // Nothing doubtful, nothing failed.
        let text = batch_summary(&files[2..], &outcomes[2..], 0.3);
        assert_eq!(
            text,
            "segmented 1 of 1 sequences; 0 boundaries doubtful (confidence below 0.30) in 0 of \
             them"
        );
    }
}
