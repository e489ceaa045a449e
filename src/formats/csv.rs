//! CSV: the project's simple documented table of point trajectories.
//!
//! ```text
//! # units: m                      (optional comment; m, cm, mm or in; default m)
//! time,hand.x,hand.y,hand.z,head.x,head.y,head.z[,pen_down]
//! 0.000,0.1,1.2,0.0,0.0,1.7,0.0[,1]
//! ```
//! The first column is time in seconds (header `time`, `time_s` or `t`), then three columns per
//! point named `<point>.x`, `<point>.y`, `<point>.z`. A point with only `.x` and `.y` columns is
//! 2-D data with z = 0. An optional `pen_down` column (0/1) is the pen state of handwriting.
//! Empty or `NaN` fields are gaps; other lines starting with `#` are comments. Time stamps must
//! increase; when they are not evenly spaced (more than 1 % off the median step) the rows are
//! resampled linearly onto the median rate.

use std::fmt::Write as _;

use super::error::{FormatError, FormatErrorKind};
use super::text::{decode, is_missing_value, numbered_lines, parse_f64};
use super::LengthUnit;
use crate::motion::{Motion, UpAxis};
use crate::time_axis::AxisCursor;

struct Column {
    point: usize,
    axis: usize,
}

pub(super) fn split(line: &str) -> Vec<&str> {
    line.split(',')
        .map(|f| f.trim().trim_matches('"'))
        .collect()
}

/// Reads a CSV file's bytes.
pub fn read(bytes: &[u8], name: &str) -> Result<Motion, FormatError> {
    let text = decode(bytes);
    let mut unit = LengthUnit::Metre;
    let mut lines = numbered_lines(&text).filter(|(_, l)| !l.trim().is_empty());
    let (header_line, header) = loop {
        let (n, line) = lines.next().ok_or_else(|| {
            FormatError::whole(FormatErrorKind::Missing {
                what: "the header line (time,<point>.x,...)".into(),
            })
        })?;
        let t = line.trim();
        if let Some(comment) = t.strip_prefix('#') {
            if let Some(u) = comment.trim().strip_prefix("units") {
                let u = u.trim_start_matches([':', '=', ' ']);
                unit = LengthUnit::parse(u).ok_or_else(|| {
                    FormatError::at_line(
                        n,
                        FormatErrorKind::Unsupported {
                            what: format!("units {u:?} (expected m, cm, mm or in)"),
                        },
                    )
                })?;
            }
            continue;
        }
        break (n, t);
    };
    let cols = split(header);
    if !["time", "time_s", "t"].contains(&cols[0].to_ascii_lowercase().as_str()) {
        return Err(FormatError::at_line(
            header_line,
            FormatErrorKind::Unexpected {
                expected: "a first column named time (other layouts: a column mapping, --columns)"
                    .into(),
                found: cols[0].into(),
            },
        ));
    }
    let mut point_names: Vec<String> = Vec::new();
    let mut columns: Vec<Option<Column>> = Vec::with_capacity(cols.len());
    let mut pen_column = None;
    for (idx, c) in cols.iter().enumerate().skip(1) {
        if c.eq_ignore_ascii_case("pen_down") {
            pen_column = Some(idx);
            columns.push(None);
            continue;
        }
        let (point, axis) = match c.rsplit_once('.') {
            Some((p, a)) if !p.is_empty() => match a.to_ascii_lowercase().as_str() {
                "x" => (p, 0),
                "y" => (p, 1),
                "z" => (p, 2),
                _ => (*c, 3),
            },
            _ => (*c, 3),
        };
        if axis == 3 {
            return Err(FormatError::at_line(
                header_line,
                FormatErrorKind::Unexpected {
                    expected: "columns named <point>.x, <point>.y, <point>.z or pen_down".into(),
                    found: c.to_string(),
                },
            ));
        }
        let point_idx = match point_names.iter().position(|n| n == point) {
            Some(i) => i,
            None => {
                point_names.push(point.to_string());
                point_names.len() - 1
            }
        };
        columns.push(Some(Column {
            point: point_idx,
            axis,
        }));
    }
    let n = point_names.len();
    if n == 0 {
        return Err(FormatError::at_line(
            header_line,
            FormatErrorKind::Missing {
                what: "point columns".into(),
            },
        ));
    }
    // Every point needs x and y; z is optional (2-D data).
    for (p, pname) in point_names.iter().enumerate() {
        for axis in 0..2 {
            if !columns
                .iter()
                .flatten()
                .any(|c| c.point == p && c.axis == axis)
            {
                return Err(FormatError::at_line(
                    header_line,
                    FormatErrorKind::Missing {
                        what: format!("column {pname}.{}", ["x", "y"][axis]),
                    },
                ));
            }
        }
    }

    let mut times: Vec<f64> = Vec::new();
    let mut positions: Vec<f64> = Vec::new();
    let mut present: Vec<bool> = Vec::new();
    let mut pen: Vec<bool> = Vec::new();
    for (line_no, line) in lines {
        if line.trim_start().starts_with('#') {
            continue;
        }
        let f = split(line);
        check_row(&f, cols.len(), "the header", line_no)?;
        let time = parse_f64(f[0], "time", line_no)?;
        push_time(&mut times, time, line_no)?;
        let mut frame = vec![0.0; n * 3];
        let mut missing = vec![false; n];
        for (idx, col) in columns.iter().enumerate() {
            let field = f[idx + 1];
            let Some(col) = col else {
                let v = parse_f64(field, "pen_down", line_no)?;
                pen.push(v != 0.0);
                continue;
            };
            if is_missing_value(field) {
                missing[col.point] = true;
            } else {
                frame[col.point * 3 + col.axis] =
                    parse_f64(field, cols[idx + 1], line_no)? * unit.metres();
            }
        }
        positions.extend(frame);
        present.extend(missing.iter().map(|m| !m));
    }
    if times.is_empty() {
        return Err(FormatError::at_line(
            header_line,
            FormatErrorKind::Missing {
                what: "data rows".into(),
            },
        ));
    }
    let (fps, resample) = rate_from_times(&times);
    let mut motion =
        Motion::new(name, fps, point_names, positions, Some(present)).map_err(FormatError::from)?;
    motion.source_units = unit.name().into();
    motion.up_axis = UpAxis::Y;
    motion.start_time_s = times[0];
    if pen_column.is_some() {
        motion = motion.with_pen_down(pen).map_err(FormatError::from)?;
    }
    if resample {
        motion = resample_uneven(&motion, &times, fps);
    }
    Ok(motion)
}

/// A row has as many fields as the line it is measured against (`against`, for the message).
pub(super) fn check_row(
    fields: &[&str],
    expected: usize,
    against: &str,
    line: usize,
) -> Result<(), FormatError> {
    if fields.len() == expected {
        return Ok(());
    }
    Err(FormatError::at_line(
        line,
        FormatErrorKind::CountMismatch {
            what: format!("fields in the row (vs {against})"),
            declared: expected as u64,
            found: fields.len() as u64,
        },
    ))
}

/// Appends a row's time stamp, which must come after the previous one.
pub(super) fn push_time(times: &mut Vec<f64>, time_s: f64, line: usize) -> Result<(), FormatError> {
    if let Some(&previous_s) = times.last() {
        if time_s <= previous_s {
            return Err(FormatError::at_line(
                line,
                FormatErrorKind::TimeNotIncreasing {
                    previous_s,
                    current_s: time_s,
                },
            ));
        }
    }
    times.push(time_s);
    Ok(())
}

/// The rate the time stamps stand for, and whether they are uneven enough to need resampling.
fn rate_from_times(times: &[f64]) -> (f64, bool) {
    if times.len() < 2 {
        return (1.0, false);
    }
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let uneven = steps.iter().any(|s| ((s - median) / median).abs() > 0.01);
    (super::bvh::snap_rate(1.0 / median), uneven)
}

/// Linear resampling of rows with uneven time stamps onto `fps`.
pub(super) fn resample_uneven(motion: &Motion, times: &[f64], fps: f64) -> Motion {
    let t0 = times[0];
    let duration = times[times.len() - 1] - t0;
    let frames = ((duration * fps + 1e-9).floor() as usize + 1).min(times.len() * 16);
    let n = motion.point_count();
    let mut positions = Vec::with_capacity(frames * n * 3);
    let mut present = Vec::with_capacity(frames * n);
    let mut pen = Vec::with_capacity(frames);
    let mut cursor = AxisCursor::new(times);
    for k in 0..frames {
        let (seg, fb, a) = cursor.locate(t0 + k as f64 / fps);
        for p in 0..n {
            match (motion.position(seg, p), motion.position(fb, p)) {
                (Some(x), Some(y)) => {
                    positions.extend((0..3).map(|c| x[c] + a * (y[c] - x[c])));
                    present.push(true);
                }
                _ => {
                    positions.extend([0.0; 3]);
                    present.push(false);
                }
            }
        }
        if let Some(src) = motion.pen_down() {
            pen.push(if a < 0.5 { src[seg] } else { src[fb] });
        }
    }
    // The inputs were validated above, so the only failure left is impossible shapes.
    let mut out = match Motion::new(
        motion.name.clone(),
        fps,
        motion.point_names().to_vec(),
        positions,
        Some(present),
    ) {
        Ok(m) => m,
        Err(_) => return motion.clone(),
    };
    out.source_units = motion.source_units.clone();
    out.up_axis = motion.up_axis;
    out.start_time_s = motion.start_time_s;
    if motion.pen_down().is_some() {
        out = out.with_pen_down(pen).unwrap_or_else(|_| motion.clone());
    }
    out
}

/// Writes any motion as CSV in metres (gaps as empty fields).
pub fn write(motion: &Motion) -> String {
    let mut out = String::from("time");
    for name in motion.point_names() {
        let _ = write!(out, ",{name}.x,{name}.y,{name}.z");
    }
    if motion.pen_down().is_some() {
        out.push_str(",pen_down");
    }
    out.push('\n');
    for f in 0..motion.frame_count() {
        let _ = write!(out, "{}", motion.start_time_s + f as f64 / motion.fps());
        for p in 0..motion.point_count() {
            match motion.position(f, p) {
                Some([x, y, z]) => {
                    let _ = write!(out, ",{x},{y},{z}");
                }
                None => out.push_str(",,,"),
            }
        }
        if let Some(pen) = motion.pen_down() {
            out.push_str(if pen[f] { ",1" } else { ",0" });
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_d_columns_give_z_zero_and_gaps_and_units_are_read() {
        let text = "# units: mm\ntime,pen.x,pen.y,pen_down\n0,10,20,1\n0.01,,,0\n0.02,30,40,1\n";
        let m = read(text.as_bytes(), "t").unwrap();
        assert_eq!(m.fps(), 100.0);
        assert_eq!(m.position(0, 0), Some([0.01, 0.02, 0.0]));
        assert_eq!(m.position(1, 0), None);
        assert_eq!(m.pen_down().unwrap(), [true, false, true]);
        let e = read(b"time,a.x\n0,1\n", "t").unwrap_err();
        assert!(e.to_string().contains("a.y"), "{e}");
        let e = read(b"x,y,min,seg,milseg\n1,2,0,1,5\n", "t").unwrap_err();
        assert!(e.to_string().contains("time"), "{e}");
        // Uneven time stamps are resampled onto the median rate.
        let m = read(
            b"time,a.x,a.y,a.z\n0,0,0,0\n0.1,1,0,0\n0.25,2.5,0,0\n0.3,3,0,0\n",
            "t",
        )
        .unwrap();
        assert_eq!(m.fps(), 10.0);
        assert_eq!(m.frame_count(), 4);
        assert!((m.position(2, 0).unwrap()[0] - 2.0).abs() < 1e-9);
    }
}
