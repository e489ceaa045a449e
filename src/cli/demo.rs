//! `hstmm demo --out DIR`: writes the built-in demos (generated in code) as TRC/CSV files with a
//! cuts file per demo family, for use with `segment`, `morph` and `retarget`.

use super::error::CliError;
use std::fmt::Write as _;
use std::path::PathBuf;

use crate::demo::{Built, Demo};
use crate::formats::write_file;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Folder to write into (created if missing).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    std::fs::create_dir_all(&args.out).map_err(|source| crate::formats::WriteError::Io {
        path: args.out.clone(),
        source,
    })?;
    let mut all: Vec<(Built, &str)> = Vec::new();
    for demo in Demo::ALL.into_iter().filter(|d| d.is_written()) {
        // Pen data as CSV (its pen_down column), bodies as TRC.
        let ext = if demo == Demo::Handwriting {
            "csv"
        } else {
            "trc"
        };
        for built in demo.prototypes().map_err(|e| e.to_string())? {
            all.push((built, ext));
        }
    }
    let mut cuts = String::from("# file\tprimitives\tcuts (inclusive frames)\n");
    for (built, ext) in &all {
        let path = args.out.join(format!("{}.{ext}", built.motion.name));
        write_file(&built.motion, &path)?;
        let list: Vec<String> = built.cuts.iter().map(|(s, e)| format!("{s},{e}")).collect();
        let _ = writeln!(
            cuts,
            "{}\t{}\t{}",
            path.display(),
            built.names.join(","),
            list.join(";")
        );
        say!(
            "wrote {} ({} frames, {} primitives)",
            path.display(),
            built.motion.frame_count(),
            built.cuts.len()
        );
    }
    let index = args.out.join("cuts.tsv");
    crate::atomic_write::write_atomically(&index, cuts.as_bytes()).map_err(|source| {
        crate::formats::WriteError::Io {
            path: index.to_path_buf(),
            source,
        }
    })?;
    say!("wrote {}", index.display());
    Ok(())
}
