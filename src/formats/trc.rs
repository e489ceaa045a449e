//! TRC (OpenSim / Motion Analysis marker trajectories) reader and writer.
//!
//! Layout: `PathFileType` line; a line of header names (`DataRate CameraRate NumFrames
//! NumMarkers Units ...`) and a line of their values, matched by name; a `Frame# Time M1 ...`
//! line of marker names; an `X1 Y1 Z1 ...` line; then one row per frame. Tab-separated (a file
//! without tabs is split on white space). Empty or `NaN` fields are gaps. Units `mm`, `cm`, `m`
//! (and `in`).

use std::fmt::Write as _;

use super::error::{FormatError, FormatErrorKind};
use super::text::{decode, is_missing_value, numbered_lines, parse_count, parse_f64};
use super::LengthUnit;
use crate::motion::{Motion, UpAxis};

/// Most markers a TRC file may declare.
pub const MAX_MARKERS: u64 = 100_000;
/// Most frames a TRC file may declare.
pub const MAX_FRAMES: u64 = 100_000_000;

fn fields(line: &str) -> Vec<&str> {
    if line.contains('\t') {
        line.split('\t').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// Reads a TRC file's bytes.
pub fn read(bytes: &[u8], name: &str) -> Result<Motion, FormatError> {
    let text = decode(bytes);
    let mut lines = numbered_lines(&text).filter(|(_, l)| !l.trim().is_empty());
    let mut next_line = |expected: &str| {
        lines.next().ok_or_else(|| {
            FormatError::whole(FormatErrorKind::UnexpectedEnd {
                expected: expected.into(),
            })
        })
    };
    let (n1, first) = next_line("the PathFileType line")?;
    if !first
        .trim_start()
        .to_ascii_lowercase()
        .starts_with("pathfiletype")
    {
        return Err(FormatError::at_line(
            n1,
            FormatErrorKind::Unexpected {
                expected: "PathFileType".into(),
                found: first.chars().take(40).collect(),
            },
        ));
    }
    let (n2, keys_line) = next_line("the header names line (DataRate ...)")?;
    let (n3, values_line) = next_line("the header values line")?;
    let keys = fields(keys_line);
    let values = fields(values_line);
    let header = |key: &str| -> Result<&str, FormatError> {
        let idx = keys
            .iter()
            .position(|k| k.eq_ignore_ascii_case(key))
            .ok_or_else(|| {
                FormatError::at_line(
                    n2,
                    FormatErrorKind::Missing {
                        what: format!("header {key}"),
                    },
                )
            })?;
        values.get(idx).copied().ok_or_else(|| {
            FormatError::at_line(
                n3,
                FormatErrorKind::Missing {
                    what: format!("value of {key}"),
                },
            )
        })
    };
    let fps = parse_f64(header("DataRate")?, "DataRate", n3)?;
    if fps <= 0.0 {
        return Err(FormatError::at_line(
            n3,
            FormatErrorKind::OutOfRange {
                what: "DataRate".into(),
                value: fps.to_string(),
                range: "> 0".into(),
            },
        ));
    }
    let declared_frames = parse_count(header("NumFrames")?, "NumFrames", n3, MAX_FRAMES)?;
    let declared_markers = parse_count(header("NumMarkers")?, "NumMarkers", n3, MAX_MARKERS)?;
    let units_text = header("Units")?;
    let unit = LengthUnit::parse(units_text).ok_or_else(|| {
        FormatError::at_line(
            n3,
            FormatErrorKind::Unsupported {
                what: format!("Units {units_text:?} (expected mm, cm, m or in)"),
            },
        )
    })?;

    let (n4, names_line) = next_line("the marker names line (Frame# Time ...)")?;
    let name_fields = fields(names_line);
    if name_fields.len() < 2 || !name_fields[0].to_ascii_lowercase().starts_with("frame") {
        return Err(FormatError::at_line(
            n4,
            FormatErrorKind::Unexpected {
                expected: "Frame#<tab>Time<tab>marker names".into(),
                found: names_line.chars().take(40).collect(),
            },
        ));
    }
    let names: Vec<String> = name_fields[2..]
        .iter()
        .filter(|n| !n.is_empty())
        .map(|n| n.to_string())
        .collect();
    if names.len() != declared_markers {
        return Err(FormatError::at_line(
            n4,
            FormatErrorKind::CountMismatch {
                what: "markers (NumMarkers vs names)".into(),
                declared: declared_markers as u64,
                found: names.len() as u64,
            },
        ));
    }
    if names.is_empty() {
        return Err(FormatError::at_line(
            n4,
            FormatErrorKind::Missing {
                what: "marker names".into(),
            },
        ));
    }
    let _axes = next_line("the X1 Y1 Z1 ... line")?;
    let n = names.len();
    let mut positions = Vec::with_capacity(declared_frames.min(bytes.len() / 8 + 1) * n * 3);
    let mut present = Vec::with_capacity(declared_frames.min(bytes.len() / 8 + 1) * n);
    let mut start_time_s = None;
    let mut rows = 0usize;
    let mut last_line = n4;
    for (line_no, line) in lines {
        last_line = line_no;
        let f = fields(line);
        if f.len() < 2 {
            return Err(FormatError::at_line(
                line_no,
                FormatErrorKind::Unexpected {
                    expected: "Frame#, Time and coordinates".into(),
                    found: line.chars().take(40).collect(),
                },
            ));
        }
        if rows >= declared_frames {
            rows += 1;
            continue; // counted for the mismatch error below
        }
        let time = parse_f64(f[1], "Time", line_no)?;
        start_time_s.get_or_insert(time);
        let coords = &f[2..];
        if coords.len() > 3 * n && coords[3 * n..].iter().any(|c| !c.is_empty()) {
            return Err(FormatError::at_line(
                line_no,
                FormatErrorKind::CountMismatch {
                    what: "coordinates in the row".into(),
                    declared: 3 * n as u64,
                    found: coords.len() as u64,
                },
            ));
        }
        for (m, marker) in names.iter().enumerate() {
            let get = |axis: usize| coords.get(3 * m + axis).copied().unwrap_or("");
            let raw = [get(0), get(1), get(2)];
            if raw.iter().all(|r| is_missing_value(r)) {
                present.push(false);
                positions.extend([0.0; 3]);
                continue;
            }
            for (axis, r) in raw.iter().enumerate() {
                let field = format!("{marker} {}", ["X", "Y", "Z"][axis]);
                if is_missing_value(r) {
                    return Err(FormatError::at_line(
                        line_no,
                        FormatErrorKind::Missing { what: field },
                    ));
                }
                positions.push(parse_f64(r, &field, line_no)? * unit.metres());
            }
            present.push(true);
        }
        rows += 1;
    }
    if rows != declared_frames {
        return Err(FormatError::at_line(
            last_line,
            FormatErrorKind::CountMismatch {
                what: "frames (NumFrames vs rows)".into(),
                declared: declared_frames as u64,
                found: rows as u64,
            },
        ));
    }
    let mut motion = Motion::new(
        name,
        super::bvh::snap_rate(fps),
        names,
        positions,
        Some(present),
    )
    .map_err(FormatError::from)?;
    motion.source_units = unit.name().into();
    motion.up_axis = UpAxis::Y;
    motion.start_time_s = start_time_s.unwrap_or(0.0);
    Ok(motion)
}

/// Writes any motion as TRC in millimetres (gaps as empty fields). TRC has no place for the pen
/// state of handwriting; CSV keeps it.
pub fn write(motion: &Motion) -> String {
    let mut out = String::new();
    let n = motion.point_count();
    let frames = motion.frame_count();
    let fps = motion.fps();
    let _ = writeln!(out, "PathFileType\t4\t(X/Y/Z)\t{}.trc", motion.name);
    out.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
    let _ = writeln!(out, "{fps}\t{fps}\t{frames}\t{n}\tmm\t{fps}\t1\t{frames}");
    out.push_str("Frame#\tTime");
    for name in motion.point_names() {
        let _ = write!(out, "\t{name}\t\t");
    }
    out.push_str("\n\t");
    for i in 1..=n {
        let _ = write!(out, "\tX{i}\tY{i}\tZ{i}");
    }
    out.push_str("\n\n");
    for f in 0..frames {
        let _ = write!(out, "{}\t{}", f + 1, motion.start_time_s + f as f64 / fps);
        for p in 0..n {
            match motion.position(f, p) {
                Some(xyz) => {
                    for v in xyz {
                        let _ = write!(out, "\t{}", v * 1000.0);
                    }
                }
                None => out.push_str("\t\t\t"),
            }
        }
        out.push('\n');
    }
    out
}
