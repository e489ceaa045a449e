//! The up axis of marker files is decided from the data (issue 12): a walk written Z-up reads
//! Z-up, the same walk Y-up reads Y-up, `info --json` says which and why, and `--up` overrides
//! it. The walk's feet are then found on the right floor either way.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use hstmm::formats::{read_bytes, write_string, Format, ReadOptions};
use hstmm::motion::UpAxis;
use hstmm::Motion;

/// The demo's neutral walk (Y up), and the same walk turned so that Z is up (x, y, z) →
/// (x, -z, y).
fn walks() -> (Motion, Motion) {
    let y_up = hstmm::demo::prototype("demo:walk_neutral").unwrap().motion;
    let turned: Vec<f64> = y_up
        .positions_m()
        .chunks(3)
        .flat_map(|p| [p[0], -p[2], p[1]])
        .collect();
    let mut z_up = y_up
        .with_positions(turned, y_up.present().to_vec())
        .unwrap();
    z_up.up_axis = UpAxis::Z;
    (y_up, z_up)
}

#[test]
fn marker_files_are_read_with_the_up_axis_their_data_has() {
    let (y_up, z_up) = walks();
    for (m, up) in [(&y_up, UpAxis::Y), (&z_up, UpAxis::Z)] {
        for format in [Format::Trc, Format::Csv] {
            let text = write_string(m, format).unwrap();
            let read = read_bytes(
                text.as_bytes(),
                format,
                "walk",
                None,
                &ReadOptions::default(),
            )
            .unwrap();
            assert_eq!(read.up_axis, up, "{format:?}");
            // The feet stand on the floor of the right axis: the same contacts either way.
            let q = hstmm::quality::measure(&read, None);
            let truth = hstmm::quality::measure(&y_up, None);
            assert_eq!(q.contact_frames, truth.contact_frames, "{format:?} {up:?}");
            let forced = read_bytes(
                text.as_bytes(),
                format,
                "walk",
                None,
                &ReadOptions {
                    up: Some(UpAxis::Y),
                    ..ReadOptions::default()
                },
            )
            .unwrap();
            assert_eq!(forced.up_axis, UpAxis::Y);
        }
    }
}

#[test]
fn info_says_which_axis_is_up_and_why() {
    let (_, z_up) = walks();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walk.trc");
    std::fs::write(&path, write_string(&z_up, Format::Trc).unwrap()).unwrap();
    let path = path.to_str().unwrap();
    let info = |extra: &[&str]| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hstmm"))
            .args(["info", path, "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let decided = info(&[]);
    assert_eq!(decided["up_axis"], "Z");
    assert_eq!(decided["up_axis_from"], "data");
    let extents = decided["up_extents_m"].as_array().unwrap();
    assert!(extents[1].as_f64().unwrap() > 1.3 * extents[0].as_f64().unwrap());
    let forced = info(&["--up", "y"]);
    assert_eq!(forced["up_axis"], "Y");
    assert_eq!(forced["up_axis_from"], "--up");
}
