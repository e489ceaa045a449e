//! `hstmm info FILE [--json]`: a summary of a motion file.

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use crate::formats::Format;
use crate::motion::Motion;

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// A BVH, C3D, TRC, CSV or UNIPEN file.
    file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

/// What `info --json` prints.
#[derive(Debug, Serialize)]
pub struct Info {
    pub file: String,
    pub format: Format,
    pub frames: usize,
    pub fps: f64,
    pub duration_s: f64,
    pub start_time_s: f64,
    pub point_count: usize,
    pub points: Vec<String>,
    pub units: String,
    /// How the unit was guessed, for files that do not name one (BVH).
    pub unit_guess: Option<crate::motion::UnitGuess>,
    /// Missing samples (one point in one frame).
    pub gaps: usize,
    pub has_skeleton: bool,
    pub joints: Option<usize>,
    pub edges: usize,
    pub pen_down_frames: Option<usize>,
    pub labels: Vec<String>,
}

impl Info {
    pub fn new(file: String, format: Format, m: &Motion) -> Self {
        Self {
            file,
            format,
            frames: m.frame_count(),
            fps: m.fps(),
            duration_s: m.duration_s(),
            start_time_s: m.start_time_s,
            point_count: m.point_count(),
            points: m.point_names().to_vec(),
            units: m.source_units.clone(),
            unit_guess: m.unit_guess.clone(),
            gaps: m.gap_count(),
            has_skeleton: m.skeleton().is_some(),
            joints: m.skeleton().map(|s| s.joints.len()),
            edges: m.edges.len(),
            pen_down_frames: m.pen_down().map(|p| p.iter().filter(|d| **d).count()),
            labels: m.labels.iter().map(|l| l.text.clone()).collect(),
        }
    }
}

pub fn run(args: &InfoArgs) -> Result<(), CliError> {
    let (format, motion) = args.read.read(&args.file)?;
    let info = Info::new(args.file.display().to_string(), format, &motion);
    if args.json {
        return super::print_json(&info);
    }
    say!("file:      {}", info.file);
    say!("format:    {}", info.format);
    say!("frames:    {}", info.frames);
    say!("rate:      {} Hz", info.fps);
    say!(
        "duration:  {:.3} s (starts at {:.3} s)",
        info.duration_s,
        info.start_time_s
    );
    say!("units:     {} (stored in metres)", info.units);
    if let Some(g) = &info.unit_guess {
        if g.sure {
            say!(
                "           guessed: the figure stands {:.2} units = {:.2} m tall",
                g.height_units,
                g.height_m
            );
        } else {
            say!(
                "           not sure: no unit makes the figure ({:.2} units tall) a person; read in cm",
                g.height_units
            );
        }
    }
    let total = info.frames * info.point_count;
    let pct = if total > 0 {
        100.0 * info.gaps as f64 / total as f64
    } else {
        0.0
    };
    say!("gaps:      {} of {} samples ({pct:.1} %)", info.gaps, total);
    if let Some(j) = info.joints {
        say!("skeleton:  {j} joints (BVH hierarchy)");
    }
    if let Some(d) = info.pen_down_frames {
        say!("pen down:  {d} of {} frames", info.frames);
    }
    if !info.labels.is_empty() {
        say!("labels:    {}", info.labels.join(", "));
    }
    say!(
        "points:    {} ({})",
        info.point_count,
        info.points.join(", ")
    );
    Ok(())
}
