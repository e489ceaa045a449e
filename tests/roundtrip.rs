//! Writers: reading what was written gives back the same data, on generated and real files.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::fixtures;
use hstmm::formats::{read_bytes, read_file, write_file, write_string, Format, ReadOptions};
use hstmm::Motion;

fn reread(m: &Motion, format: Format) -> Motion {
    let text = write_string(m, format).unwrap();
    read_bytes(
        text.as_bytes(),
        format,
        &m.name,
        None,
        &ReadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{format}: {e}"))
}

fn assert_same(a: &Motion, b: &Motion, tol_m: f64, what: &str, keeps_pen: bool) {
    assert_eq!(a.point_names(), b.point_names(), "{what}");
    assert!(
        (a.fps() - b.fps()).abs() < 1e-6 * a.fps(),
        "{what}: {} vs {}",
        a.fps(),
        b.fps()
    );
    let d = common::max_position_difference(a, b);
    assert!(d <= tol_m, "{what}: positions differ by {d} m");
    assert!(
        (a.start_time_s - b.start_time_s).abs() < 1e-6,
        "{what}: start time"
    );
    if !keeps_pen {
        return;
    }
    assert_eq!(
        a.pen_down().is_some(),
        b.pen_down().is_some(),
        "{what}: pen"
    );
    if let (Some(p), Some(q)) = (a.pen_down(), b.pen_down()) {
        assert_eq!(p, q, "{what}: pen state");
    }
}

fn check_all_writers(m: &Motion, what: &str) {
    assert_same(
        m,
        &reread(m, Format::Csv),
        1e-12,
        &format!("{what} via CSV"),
        true,
    );
    let trc = reread(m, Format::Trc);
    // TRC has no column for the pen state.
    assert_same(m, &trc, 1e-9, &format!("{what} via TRC"), false);
    if m.skeleton().is_some() {
        let bvh = reread(m, Format::Bvh);
        assert_same(m, &bvh, 1e-9, &format!("{what} via BVH"), true);
        assert_eq!(
            bvh.skeleton().unwrap().values(),
            m.skeleton().unwrap().values()
        );
        assert_eq!(bvh.edges, m.edges);
    }
}

#[test]
fn generated_files_round_trip() {
    let bvh = read_bytes(
        fixtures::bvh_text(50, "\r\n").as_bytes(),
        Format::Bvh,
        "mixed",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(bvh.skeleton().unwrap().channel_count(), 24);
    check_all_writers(&bvh, "generated BVH");
    let frames = fixtures::c3d_frames();
    let c3d = fixtures::c3d_bytes(&fixtures::C3dSpec {
        processor: fixtures::Processor::Dec,
        float: true,
        labels: &["A", "B", "C"],
        frames: &frames,
        rate_hz: 100.0,
        scale: 0.1,
        analog_channels: 2,
        units: "mm",
    });
    let c3d = read_bytes(&c3d, Format::C3d, "gen", None, &ReadOptions::default()).unwrap();
    assert_eq!(c3d.gap_count(), 1);
    check_all_writers(&c3d, "generated C3D");
    let pen = read_bytes(
        fixtures::unipen_text().as_bytes(),
        Format::Unipen,
        "pen",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    check_all_writers(&pen, "generated UNIPEN");
}

#[test]
fn bvh_round_trip_keeps_hierarchy_and_resampling_keeps_pose() {
    let m = read_bytes(
        fixtures::bvh_text(121, "\n").as_bytes(),
        Format::Bvh,
        "mixed",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    // Resampling rotations by slerp and re-expressing them in each joint's channel order keeps
    // the pose at the frames that exist in both.
    let half = m.resample_to_rate(60.0).unwrap();
    assert_eq!(half.frame_count(), 61);
    let recomputed = half.skeleton().unwrap().all_positions_m();
    assert!(recomputed
        .iter()
        .zip(half.positions_m())
        .all(|(a, b)| (a - b).abs() < 1e-9));
    for k in 0..half.frame_count() {
        for p in 0..m.point_count() {
            let a = half.position(k, p).unwrap();
            let b = m.position(2 * k, p).unwrap();
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() < 1e-9, "frame {k} point {p}");
            }
        }
    }
    check_all_writers(&half, "resampled BVH");
}

#[test]
fn write_file_is_atomic_and_picks_format_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let m = read_bytes(
        fixtures::unipen_text().as_bytes(),
        Format::Unipen,
        "pen",
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    for ext in ["csv", "trc"] {
        let path = dir.path().join(format!("out.{ext}"));
        write_file(&m, &path).unwrap();
        let (format, back) = read_file(&path).unwrap();
        assert_eq!(format.name(), ext);
        assert_eq!(back.frame_count(), m.frame_count());
    }
    assert!(
        write_file(&m, &dir.path().join("out.bvh")).is_err(),
        "no hierarchy, no BVH"
    );
    assert!(write_file(&m, &dir.path().join("out.xyz")).is_err());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        2,
        "no temporary files left"
    );
}

#[test]
fn real_files_round_trip() {
    let Some(data) = common::shared_data("real_files_round_trip") else {
        return;
    };
    let mut files = common::files_with_ext(&data.join("bandai-walk"), "bvh");
    files.truncate(6);
    files.extend(common::files_with_ext(&data.join("c3d"), "c3d"));
    let unipen = common::files_with_ext(&data.join("unipen/data/6/sie/word/htca"), "dat");
    files.extend(unipen.into_iter().take(10));
    for path in &files {
        let (_, m) = read_file(path).unwrap();
        check_all_writers(&m, &path.display().to_string());
    }
}
