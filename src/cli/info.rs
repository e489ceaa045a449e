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
    /// The axis that points up, and why: "--up", "BVH convention", "pen data", "data" (the
    /// axis the figure spreads most along) or "file" (the data did not decide).
    pub up_axis: crate::motion::UpAxis,
    pub up_axis_from: String,
    /// The points' median extents along Y and Z (metres), which the data decides by.
    pub up_extents_m: [f64; 2],
    /// Missing samples (one point in one frame).
    pub gaps: usize,
    pub has_skeleton: bool,
    pub joints: Option<usize>,
    pub edges: usize,
    pub pen_down_frames: Option<usize>,
    pub labels: Vec<String>,
}

impl Info {
    pub fn new(file: String, format: Format, m: &Motion, up_asked: bool) -> Self {
        let data = crate::motion::up::from_data(m);
        let up_axis_from = if up_asked {
            "--up"
        } else if format == Format::Bvh {
            "BVH convention"
        } else if format == Format::Unipen || m.pen_down().is_some() {
            "pen data"
        } else if data.axis == Some(m.up_axis) {
            "data"
        } else {
            "file"
        };
        Self {
            up_axis: m.up_axis,
            up_axis_from: up_axis_from.into(),
            up_extents_m: [data.extent_y_m, data.extent_z_m],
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
    let info = Info::new(
        args.file.display().to_string(),
        format,
        &motion,
        args.read.up.is_some(),
    );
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
    say!(
        "up axis:   {:?} ({}; extents Y {:.2} m, Z {:.2} m)",
        info.up_axis,
        info.up_axis_from,
        info.up_extents_m[0],
        info.up_extents_m[1]
    );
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
