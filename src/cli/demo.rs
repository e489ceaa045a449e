//! `hstmm demo --out DIR`: writes the built-in demos (generated in code) as TRC/CSV files with a
//! cuts file per demo family, for use with `segment`, `morph` and `retarget`.

use std::fmt::Write as _;
use std::path::PathBuf;

use crate::demo::{handwriting, kata, walking, Built};
use crate::formats::write_file;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Folder to write into (created if missing).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &DemoArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let err = |e: crate::motion::MotionError| e.to_string();
    let mut all: Vec<(Built, &str)> = Vec::new();
    for style in [walking::SAD, walking::NEUTRAL, walking::HAPPY] {
        all.push((walking::walking_sequence(style).map_err(err)?, "trc"));
    }
    for skill in [kata::BEGINNER, kata::INTERMEDIATE, kata::EXPERT] {
        all.push((kata::kata_sequence(skill).map_err(err)?, "trc"));
    }
    for writer in [handwriting::WRITER_A, handwriting::WRITER_B] {
        all.push((handwriting::icar(writer).map_err(err)?, "csv"));
    }
    let mut cuts = String::from("# file\tprimitives\tcuts (inclusive frames)\n");
    for (built, ext) in &all {
        let path = args.out.join(format!("{}.{ext}", built.motion.name));
        write_file(&built.motion, &path).map_err(|e| e.to_string())?;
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
    crate::atomic_write::write_atomically(&index, cuts.as_bytes())
        .map_err(|e| format!("{}: {e}", index.display()))?;
    say!("wrote {}", index.display());
    Ok(())
}
