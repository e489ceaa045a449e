//! `hstmm convert INPUT --out FILE`: read any supported format, write TRC, CSV or BVH.

use std::path::PathBuf;

use crate::formats::{read_file, write_file};

#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// A BVH, C3D, TRC, CSV or UNIPEN file.
    input: PathBuf,
    /// Output file: .trc, .csv or .bvh (BVH only for motions read from BVH).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &ConvertArgs) -> Result<(), String> {
    let (_, motion) = read_file(&args.input).map_err(|e| e.to_string())?;
    let format = write_file(&motion, &args.out).map_err(|e| e.to_string())?;
    say!(
        "wrote {} ({format}, {} frames)",
        args.out.display(),
        motion.frame_count()
    );
    Ok(())
}
