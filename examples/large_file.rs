//! Writes a large motion file for measuring how the editor loads it: the large demo's first
//! prototype (41 markers) repeated until the TRC reaches the size asked for.
//!
//! ```text
//! cargo run --release --example large_file -- /tmp/large.trc 300
//! HSTMM_MEASURE_FRAMES=600 HSTMM_MEASURE_OPEN=/tmp/large.trc HSTMM_VSYNC=0 hstmm
//! ```

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write as _;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: large_file OUT.trc [MEGABYTES]")?;
    let megabytes: f64 = args.next().map_or(Ok(300.0), |a| a.parse())?;
    let built = hstmm::demo::large::large_morph()?;
    let motion = &built.first().ok_or("no prototype")?.motion;
    // One copy's text gives the bytes per frame; repeat whole copies up to the size.
    let one = hstmm::formats::trc::write(motion);
    let per_frame = one.len() as f64 / motion.frame_count() as f64;
    let frames = (megabytes * 1e6 / per_frame) as usize;
    let names = motion.point_names().to_vec();
    let fps = motion.fps();
    let mut positions = Vec::with_capacity(frames * names.len() * 3);
    for f in 0..frames {
        let src = f % motion.frame_count();
        for p in 0..names.len() {
            positions.extend(motion.position(src, p).unwrap_or([0.0; 3]));
        }
    }
    let big = hstmm::Motion::new("large", fps, names, positions, None)?;
    let text = hstmm::formats::trc::write(&big);
    let mut file = std::fs::File::create(&path)?;
    file.write_all(text.as_bytes())?;
    println!(
        "wrote {path}: {} frames, {:.0} MB",
        big.frame_count(),
        text.len() as f64 / 1e6
    );
    Ok(())
}
