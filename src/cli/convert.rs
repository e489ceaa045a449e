//! `hstmm convert INPUT --out FILE`: read any supported format, write TRC, CSV, BVH or glTF
//! (`.gltf` with a `.bin`, or `.glb`).

use super::error::CliError;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// A BVH, C3D, TRC, CSV or UNIPEN file.
    input: PathBuf,
    /// Output file: .trc, .csv, .bvh (only for motions read from BVH), .gltf (with a .bin
    /// beside it) or .glb.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    read: super::parse::ReadArgs,
}

pub fn run(args: &ConvertArgs) -> Result<(), CliError> {
    let (_, motion) = args.read.read(&args.input)?;
    let format = super::embedded::write_output(&motion, &args.out)?;
    let format = format.map_or_else(|| "in memory".to_string(), |f| f.to_string());
    say!(
        "wrote {} ({format}, {} frames)",
        args.out.display(),
        motion.frame_count()
    );
    Ok(())
}
