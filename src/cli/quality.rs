//! `hstmm quality FILE... [--json]`: what makes a motion usable (`crate::quality`): foot skate
//! during contact (mean and 95th percentile, cm/s), the feet's speed where they are low by two
//! measures without a contact detector (cm/s), floor penetration (cm), the largest change of a
//! bone's length (%), the root's path length and heading change.

use std::path::PathBuf;

use serde::Serialize;

use super::error::CliError;
use crate::quality::{measure, Quality};

#[derive(Debug, clap::Args)]
pub struct QualityArgs {
    /// Motion files (BVH, C3D, TRC, CSV).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// One JSON object per file, one per line.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

#[derive(Debug, Serialize)]
struct Line<'a> {
    file: String,
    #[serde(flatten)]
    quality: &'a Quality,
}

pub fn run(args: &QualityArgs) -> Result<(), CliError> {
    for path in &args.files {
        let (_, motion) = args.read.read(path)?;
        let q = measure(&motion, None);
        if args.json {
            super::print_json(&Line {
                file: path.display().to_string(),
                quality: &q,
            })?;
            continue;
        }
        let opt =
            |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.2} {unit}"));
        say!("file:              {}", path.display());
        say!(
            "bone lengths:      largest change {}{}",
            opt(q.bone_length_change_pct, "%"),
            q.worst_bone
                .as_ref()
                .map(|b| format!(" ({b})"))
                .unwrap_or_default()
        );
        say!(
            "feet:              {}",
            if q.feet.is_empty() {
                "-".into()
            } else {
                q.feet.join(", ")
            }
        );
        if let Some(note) = &q.contacts_note {
            say!("contacts:          {note}");
        }
        say!(
            "foot skate:        mean {}, 95th percentile {} over {} contact frames",
            opt(q.skate_mean_cm_s, "cm/s"),
            opt(q.skate_p95_cm_s, "cm/s"),
            q.contact_frames
        );
        say!(
            "feet where low:    {} over each foot joint's lowest fifth of frames, {} within 2 cm of its lowest height (no contact detector)",
            opt(q.low_feet.lowest_fifth_cm_s, "cm/s"),
            opt(q.low_feet.near_floor_cm_s, "cm/s")
        );
        say!("floor penetration: {}", opt(q.floor_penetration_cm, "cm"));
        say!(
            "root:              path {:.2} m, heading change {:.0}°",
            q.root_path_m,
            q.heading_change_deg
        );
    }
    Ok(())
}
