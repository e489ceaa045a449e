//! Every reader on every real recording in `../shared/data` (skipped, with a note, when absent).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use hstmm::formats::{read_file, Format};

#[test]
fn bvh_every_bandai_file() {
    let Some(data) = common::shared_data("bvh_every_bandai_file") else {
        return;
    };
    let files = common::files_with_ext(&data.join("bandai-walk"), "bvh");
    assert!(files.len() >= 30, "found {} BVH files", files.len());
    for path in &files {
        let (format, m) = read_file(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(format, Format::Bvh);
        let text = std::fs::read_to_string(path).unwrap();
        let declared: usize = text
            .lines()
            .find_map(|l| l.strip_prefix("Frames:"))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert_eq!(m.frame_count(), declared, "{}", path.display());
        assert_eq!(m.fps(), 30.0, "{}", path.display());
        let sk = m.skeleton().expect("hierarchy kept");
        assert_eq!(sk.joints.len(), 22, "{}", path.display());
        assert_eq!(m.source_units, "cm");
        assert_eq!(m.gap_count(), 0);
        // Stick figure: one edge per non-root joint and end site, joined to a real point.
        assert_eq!(m.edges.len(), m.point_count() - 1);
        // A person: head above feet by 0.9 .. 2.0 m (a punch crouches) in every 10th frame; bones keep their length.
        let head = m.point_index("Head").unwrap();
        let toe = m.point_index("Toes_L").unwrap();
        let (hand, lower_arm) = (
            m.point_index("Hand_L").unwrap(),
            m.point_index("LowerArm_L").unwrap(),
        );
        let bone = |f: usize| {
            let a = m.position(f, hand).unwrap();
            let b = m.position(f, lower_arm).unwrap();
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        for f in (0..m.frame_count()).step_by(10) {
            let h = m.position(f, head).unwrap()[1] - m.position(f, toe).unwrap()[1];
            assert!(
                (0.9..2.0).contains(&h),
                "{}: frame {f}: head height {h}",
                path.display()
            );
            assert!((bone(f) - bone(0)).abs() < 1e-9);
        }
    }
    eprintln!("read {} BVH files", files.len());
}

#[test]
fn c3d_every_sample_agrees_with_c3dio() {
    let Some(data) = common::shared_data("c3d_every_sample_agrees_with_c3dio") else {
        return;
    };
    let files = common::files_with_ext(&data.join("c3d"), "c3d");
    assert!(files.len() >= 10);
    for path in &files {
        let (format, m) = read_file(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(format, Format::C3d);
        let theirs = c3dio::C3d::load_path(path.clone())
            .unwrap_or_else(|e| panic!("c3dio on {}: {e:?}", path.display()));
        let grid = &theirs.points.points;
        assert_eq!(m.frame_count(), grid.rows(), "{}", path.display());
        assert_eq!(m.point_count(), grid.cols(), "{}", path.display());
        assert_eq!(m.fps(), theirs.points.frame_rate as f64);
        for (i, label) in theirs
            .points
            .labels
            .iter()
            .enumerate()
            .take(m.point_count())
        {
            if !label.trim().is_empty() {
                assert!(
                    m.point_names()[i].starts_with(label.trim()),
                    "{}: {label}",
                    path.display()
                );
            }
        }
        let mut compared = 0;
        for f in 0..m.frame_count() {
            for p in 0..m.point_count() {
                let Some(ours) = m.position(f, p) else {
                    continue;
                };
                let theirs = grid.get(f, p).unwrap();
                if theirs.residual < 0.0 {
                    continue; // c3dio reads the residual byte alone; we use the whole word
                }
                for c in 0..3 {
                    let d = (ours[c] * 1000.0 - theirs.point[c] as f64).abs();
                    assert!(
                        d < 1e-3 + 1e-6 * (theirs.point[c] as f64).abs(),
                        "{}: frame {f} point {p}: {ours:?} vs {:?}",
                        path.display(),
                        theirs.point
                    );
                }
                compared += 1;
            }
        }
        assert!(compared > m.frame_count(), "{}", path.display());
    }
}

/// The c3d.org samples store the same capture in several encodings: all must read the same.
#[test]
fn c3d_encodings_read_identically() {
    let Some(data) = common::shared_data("c3d_encodings_read_identically") else {
        return;
    };
    for (dir, names) in [
        (
            "sample_01",
            &["Eb015pi.c3d", "Eb015pr.c3d", "Eb015si.c3d", "Eb015vr.c3d"][..],
        ),
        (
            "sample_02",
            &["pc_int.c3d", "pc_real.c3d", "dec_int.c3d", "sgi_real.c3d"][..],
        ),
    ] {
        let motions: Vec<_> = names
            .iter()
            .map(|n| read_file(&data.join("c3d").join(dir).join(n)).unwrap().1)
            .collect();
        let first = &motions[0];
        assert!(first.frame_count() > 50);
        for (m, n) in motions.iter().zip(names.iter()).skip(1) {
            assert_eq!(m.point_names(), first.point_names(), "{dir}/{n}");
            assert_eq!(m.gap_count(), first.gap_count(), "{dir}/{n}");
            // Integer files hold values quantised by the scale factor.
            let d = common::max_position_difference(first, m);
            assert!(d < 0.5e-3, "{dir}/{n}: {d} m");
        }
    }
}

#[test]
fn c3d_gait_and_motion_analysis_files() {
    let Some(data) = common::shared_data("c3d_gait_and_motion_analysis_files") else {
        return;
    };
    let (_, raw) = read_file(&data.join("c3d/sample_03/gait-raw.c3d")).unwrap();
    let (_, pig) = read_file(&data.join("c3d/sample_03/gait-pig.c3d")).unwrap();
    assert_eq!(raw.frame_count(), pig.frame_count());
    assert_eq!(raw.up_axis, hstmm::motion::UpAxis::Z);
    // The sacrum marker moves forward about a metre and stays about a metre up.
    let sacr = raw.point_index("SACR").unwrap();
    let first = (0..raw.frame_count())
        .find_map(|f| raw.position(f, sacr))
        .unwrap();
    let last = (0..raw.frame_count())
        .rev()
        .find_map(|f| raw.position(f, sacr))
        .unwrap();
    let travel = ((last[0] - first[0]).powi(2) + (last[1] - first[1]).powi(2)).sqrt();
    assert!(travel > 0.5 && travel < 5.0, "{travel}");
    assert!(first[2] > 0.6 && first[2] < 1.3, "{first:?}");
    let (_, walk) = read_file(&data.join("c3d/sample_06/newwalk.c3d")).unwrap();
    assert_eq!(walk.fps(), 60.0);
    assert_eq!(walk.point_count(), 25);
}

fn unipen_word_label(data: &Path, writer: &str, file: &str) -> String {
    let text = std::fs::read_to_string(data.join("unipen/data/6/sie/word").join(writer).join(file))
        .unwrap();
    let line = text.lines().find(|l| l.starts_with(".SEGMENT")).unwrap();
    line.split('"').nth(1).unwrap().to_string()
}

/// Median step between successive time stamps inside strokes, read independently of the reader.
fn median_time_step_ms(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut steps = Vec::new();
    let mut prev: Option<f64> = None;
    for line in text.lines() {
        if line.starts_with(".PEN") {
            prev = None;
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() == 3 && !line.starts_with('.') {
            if let Ok(t) = f[2].parse::<f64>() {
                if let Some(p) = prev.filter(|p| t > *p) {
                    steps.push(t - p);
                }
                prev = Some(t);
            }
        }
    }
    steps.sort_by(f64::total_cmp);
    steps[steps.len() / 2]
}

#[test]
fn unipen_every_word_file() {
    let Some(data) = common::shared_data("unipen_every_word_file") else {
        return;
    };
    let mut read = 0;
    for writer in ["gsaa", "htca"] {
        let dir = data.join("unipen/data/6/sie/word").join(writer);
        for path in common::files_with_ext(&dir, "dat") {
            // The labelled file follows .INCLUDE into include/sie/data/word/...
            let (format, m) = read_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(format, Format::Unipen);
            let label =
                unipen_word_label(&data, writer, path.file_name().unwrap().to_str().unwrap());
            assert_eq!(m.labels.len(), 1, "{}", path.display());
            assert_eq!(m.labels[0].text, label);
            let samples = data
                .join("unipen/include/sie/data/word")
                .join(writer)
                .join(path.file_name().unwrap());
            let step_ms = median_time_step_ms(&samples);
            assert!(
                (m.fps() - 1000.0 / step_ms).abs() < 1e-9,
                "{}: {} Hz",
                path.display(),
                m.fps()
            );
            let pen = m.pen_down().unwrap();
            assert!(
                pen[0] && pen[pen.len() - 1],
                "{}: starts and ends on paper",
                path.display()
            );
            // Continuous path: no frame-to-frame jump longer than 2 cm (fast pen travel).
            for f in 1..m.frame_count() {
                let a = m.position(f - 1, 0).unwrap();
                let b = m.position(f, 0).unwrap();
                let step = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert!(step < 0.02, "{}: frame {f}: {step} m", path.display());
            }
            // A word is a few centimetres wide.
            let xs: Vec<f64> = (0..m.frame_count())
                .map(|f| m.position(f, 0).unwrap()[0])
                .collect();
            let width = xs.iter().cloned().fold(f64::MIN, f64::max)
                - xs.iter().cloned().fold(f64::MAX, f64::min);
            assert!(
                width > 0.005 && width < 0.5,
                "{}: width {width}",
                path.display()
            );
            read += 1;
        }
    }
    assert!(read > 900, "{read}");
    // The bare sample files read too, with the same samples as through .INCLUDE.
    let inc = data.join("unipen/include/sie/data/word/gsaa/gsaa1007.dat");
    let (_, bare) = read_file(&inc).unwrap();
    let (_, via) = read_file(&data.join("unipen/data/6/sie/word/gsaa/gsaa1007.dat")).unwrap();
    assert_eq!(common::max_position_difference(&bare, &via), 0.0);
    assert_eq!(via.labels[0].text, "Hotel");
}

/// Pen-up gaps become straight travel at constant speed between the strokes' ends.
#[test]
fn unipen_pen_up_travel_is_straight() {
    let Some(data) = common::shared_data("unipen_pen_up_travel_is_straight") else {
        return;
    };
    let (_, m) = read_file(&data.join("unipen/data/6/sie/word/gsaa/gsaa1007.dat")).unwrap();
    let pen = m.pen_down().unwrap();
    let mut checked = 0;
    let mut f = 1;
    while f < pen.len() {
        if !pen[f] && pen[f - 1] {
            let start = f - 1;
            let mut end = f;
            while end < pen.len() && !pen[end] {
                end += 1;
            }
            if end < pen.len() && end - start >= 3 {
                let a = m.position(start, 0).unwrap();
                let b = m.position(end, 0).unwrap();
                for k in start + 1..end {
                    let p = m.position(k, 0).unwrap();
                    // Distance of p from the line a-b.
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let cross =
                        ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / (dx.hypot(dy) + 1e-12);
                    assert!(cross < 1e-6, "frame {k}: {cross}");
                }
                checked += 1;
            }
            f = end;
        } else {
            f += 1;
        }
    }
    assert!(checked >= 1);
}

/// The lateral-kick CSVs (x, y, then minutes, seconds and hundredths) through a column mapping:
/// every trial at its camera rate (30 or 60 Hz), one sample per row (the hundredths' rounding is
/// no unevenness), and the documented reader's refusal names the way out.
#[test]
fn csv_mapping_every_karate_kick_file() {
    let Some(data) = common::shared_data("csv_mapping_every_karate_kick_file") else {
        return;
    };
    use hstmm::formats::csv_columns::{header_columns, ColumnMapping};
    use hstmm::formats::{read_file_with, ReadOptions};
    let files = common::files_with_ext(&data.join("karate-kick"), "csv");
    assert!(files.len() >= 18, "found {} CSV files", files.len());
    let mut rates = Vec::new();
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        let e = read_file(path).unwrap_err().to_string();
        assert!(e.contains("--columns"), "{e}");
        // The suggested mapping is the one a person writes.
        let suggested = ColumnMapping::suggest(&header_columns(&bytes)).unwrap();
        let written = ColumnMapping::parse("time=min,seg,milseg; kick=x,y").unwrap();
        assert_eq!(suggested.time, written.time, "{}", path.display());
        assert_eq!(suggested.points.len(), 1);
        let options = ReadOptions {
            csv_columns: Some(written),
            ..ReadOptions::default()
        };
        let (format, m) = read_file_with(path, &options).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(format, Format::Csv);
        // Spreadsheet exports end with rows of empty cells.
        let rows = String::from_utf8_lossy(&bytes)
            .lines()
            .filter(|l| l.chars().any(|c| c != ',' && !c.is_whitespace()))
            .count()
            - 1;
        assert_eq!(m.frame_count(), rows, "{}", path.display());
        // Cameras at about 30 or 60 Hz (a trial's stamps say 30.2 Hz).
        assert!(
            [30.0, 60.0]
                .iter()
                .any(|r| (m.fps() / r - 1.0).abs() < 0.02),
            "{}: {} Hz",
            path.display(),
            m.fps()
        );
        assert_eq!(m.gap_count(), 0);
        rates.push(m.fps());
    }
    eprintln!("read {} kick files at {rates:?} Hz", files.len());
}
