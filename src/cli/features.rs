//! `hstmm features FILE --points A,B [--window-s S] [--json]`: the key features (zero-velocity
//! points, section 2.1) of a recording's characteristic coordinates.

use super::error::CliError;
use std::path::PathBuf;

use serde::Serialize;

use super::parse;
use crate::features::{key_features, parse_point_specs, reduced_trajectory, KeyFeatureParams};

#[derive(Debug, clap::Args)]
pub struct FeaturesArgs {
    /// A motion file.
    file: PathBuf,
    /// Points whose trajectories are κ: "A,B" (A-B means A relative to B).
    #[arg(long)]
    points: String,
    #[command(flatten)]
    features: parse::FeatureOptions,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

#[derive(Serialize)]
struct Output {
    frames: Vec<usize>,
    times_s: Vec<f64>,
    /// κ at each key feature, in metres, in the file's natural frame
    /// (`features::KappaFrame::natural`): of writing its page's axes (across, up and off the
    /// page from the pen-down mean), of a body whose points are all relative to another its
    /// own frame (turned with its heading), else as recorded.
    values: Vec<Vec<f64>>,
}

pub fn run(args: &FeaturesArgs) -> Result<(), CliError> {
    let (_, motion) = args.read.read(&args.file)?;
    let names = parse::names(&args.points);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let specs = parse_point_specs(&motion, &refs).map_err(|e| e.to_string())?;
    let kappa = reduced_trajectory(&motion, &specs).map_err(|e| e.to_string())?;
    let mut params = KeyFeatureParams::default();
    args.features.apply(&mut params);
    let (features, _) =
        key_features(&kappa, specs.len() * 3, motion.fps(), &params).map_err(|e| e.to_string())?;
    let out = Output {
        times_s: features
            .frames
            .iter()
            .map(|&f| f as f64 / motion.fps())
            .collect(),
        values: (0..features.len())
            .map(|i| features.value(i).to_vec())
            .collect(),
        frames: features.frames,
    };
    if args.json {
        super::print_json(&out)?;
    } else {
        say!(
            "{} key features at frames {:?}",
            out.frames.len(),
            out.frames
        );
    }
    Ok(())
}
