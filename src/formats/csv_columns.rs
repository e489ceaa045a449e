//! CSV files in any column layout, read through a [`ColumnMapping`]: which columns hold the time
//! (seconds, milliseconds, or minutes + seconds + hundredths), or a fixed rate; which columns are
//! x, y and z of which point; and the length unit.
//!
//! The text form (the CLI's `--columns`, the editor shows it too) is a `;`-separated list:
//!
//! ```text
//! time=min,seg,milseg; kick=x,y; units=cm
//! ```
//!
//! - `time=C` seconds in column C; `time_ms=C` milliseconds; `time=M,S,H` minutes, seconds and
//!   hundredths in three columns; `rate=HZ` rows evenly spaced at HZ instead of a time column.
//! - `NAME=X,Y[,Z]` a point: its x, y and (optional: 2-D data has z = 0) z columns.
//! - `units=U` lengths in m, cm, mm, in, or a number of metres per file unit (`units=0.002`
//!   for pixels of 2 mm).
//!
//! Columns are named by their header text or by `#N` (1-based). A file whose first row is all
//! numbers has no header and is mapped by `#N` only.
//!
//! Time stamps are as precise as they are written: stamps in hundredths of a second at 60 Hz
//! step 0.01, 0.02, 0.02, ... and stand for an even rate. Rows count as evenly spaced (no
//! resampling) when no stamp is further from the straight-line fit than the stamps' resolution;
//! the rate is the fit's slope, snapped to a whole number when it is within what the resolution
//! can tell apart.

use serde::{Deserialize, Serialize};

use super::csv::{check_row, push_time, split};
use super::error::{FormatError, FormatErrorKind};
use super::text::{decode, is_missing_value, numbered_lines, parse_f64};
use super::LengthUnit;
use crate::motion::{Motion, UpAxis};

/// Most columns a mapped row may have.
const MAX_COLUMNS: usize = 10_000;

/// Where the time of a row comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeSource {
    /// Seconds in one column.
    Seconds { column: String },
    /// Milliseconds in one column.
    Milliseconds { column: String },
    /// Minutes, seconds and hundredths of a second in three columns.
    MinSecHundredths {
        minutes: String,
        seconds: String,
        hundredths: String,
    },
    /// No time column: rows evenly spaced at this rate.
    Rate { fps: f64 },
}

/// One point's columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointColumns {
    pub name: String,
    pub x: String,
    pub y: String,
    /// `None`: 2-D data (z = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<String>,
}

/// A CSV layout: time, points, units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnMapping {
    pub time: TimeSource,
    pub points: Vec<PointColumns>,
    /// Metres per length unit of the file.
    pub metres_per_unit: f64,
}

/// Why a `--columns` text is not a mapping.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MappingError {
    #[error("item {item:?}: expected NAME=COLUMNS (time=..., rate=HZ, units=U or POINT=X,Y[,Z])")]
    NotAnAssignment { item: String },
    #[error("item {item:?}: {reason}")]
    BadItem { item: String, reason: String },
    #[error("no time: give time=COLUMN, time_ms=COLUMN, time=MIN,SEC,HUNDREDTHS or rate=HZ")]
    NoTime,
    #[error("no point: give at least one POINT=X,Y[,Z]")]
    NoPoints,
    #[error("point {name:?} is given twice")]
    DuplicatePoint { name: String },
}

impl ColumnMapping {
    /// Parses the text form (see the module documentation).
    pub fn parse(text: &str) -> Result<Self, MappingError> {
        let mut time = None;
        let mut points: Vec<PointColumns> = Vec::new();
        let mut metres_per_unit = 1.0;
        for item in text.split(';').map(str::trim).filter(|i| !i.is_empty()) {
            let bad = |reason: &str| MappingError::BadItem {
                item: item.to_string(),
                reason: reason.to_string(),
            };
            let (key, value) = item
                .split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .filter(|(k, v)| !k.is_empty() && !v.is_empty())
                .ok_or_else(|| MappingError::NotAnAssignment {
                    item: item.to_string(),
                })?;
            let columns: Vec<String> = value.split(',').map(|c| c.trim().to_string()).collect();
            if columns.iter().any(String::is_empty) {
                return Err(bad("an empty column name"));
            }
            match key.to_ascii_lowercase().as_str() {
                "time" | "time_s" | "time_ms" if time.is_some() => {
                    return Err(bad("the time is given twice"))
                }
                "rate" if time.is_some() => return Err(bad("the time is given twice")),
                "time" | "time_s" => {
                    time = Some(match columns.as_slice() {
                        [c] => TimeSource::Seconds { column: c.clone() },
                        [m, s, h] => TimeSource::MinSecHundredths {
                            minutes: m.clone(),
                            seconds: s.clone(),
                            hundredths: h.clone(),
                        },
                        _ => {
                            return Err(bad(
                                "time takes one column (seconds) or three (min,sec,hundredths)",
                            ))
                        }
                    })
                }
                "time_ms" => match columns.as_slice() {
                    [c] => time = Some(TimeSource::Milliseconds { column: c.clone() }),
                    _ => return Err(bad("time_ms takes one column")),
                },
                "rate" => match value.parse::<f64>() {
                    Ok(fps) if fps.is_finite() && fps > 0.0 && fps <= 1e6 => {
                        time = Some(TimeSource::Rate { fps })
                    }
                    _ => return Err(bad("the rate must be a number of Hz in (0, 1e6]")),
                },
                "units" => {
                    metres_per_unit =
                        match LengthUnit::parse(value) {
                            Some(u) => u.metres(),
                            None => match value.parse::<f64>() {
                                Ok(f) if f.is_finite() && f > 0.0 => f,
                                _ => return Err(bad(
                                    "units must be m, cm, mm, in or a positive number of metres",
                                )),
                            },
                        }
                }
                _ => {
                    let (x, y, z) = match columns.as_slice() {
                        [x, y] => (x.clone(), y.clone(), None),
                        [x, y, z] => (x.clone(), y.clone(), Some(z.clone())),
                        _ => return Err(bad("a point takes two columns (x,y) or three (x,y,z)")),
                    };
                    if points.iter().any(|p| p.name == key) {
                        return Err(MappingError::DuplicatePoint { name: key.into() });
                    }
                    points.push(PointColumns {
                        name: key.to_string(),
                        x,
                        y,
                        z,
                    });
                }
            }
        }
        let time = time.ok_or(MappingError::NoTime)?;
        if points.is_empty() {
            return Err(MappingError::NoPoints);
        }
        Ok(Self {
            time,
            points,
            metres_per_unit,
        })
    }

    /// The text form; [`Self::parse`] reads it back to the same mapping.
    pub fn to_text(&self) -> String {
        let mut items = vec![match &self.time {
            TimeSource::Seconds { column } => format!("time={column}"),
            TimeSource::Milliseconds { column } => format!("time_ms={column}"),
            TimeSource::MinSecHundredths {
                minutes,
                seconds,
                hundredths,
            } => format!("time={minutes},{seconds},{hundredths}"),
            TimeSource::Rate { fps } => format!("rate={fps}"),
        }];
        for p in &self.points {
            let mut item = format!("{}={},{}", p.name, p.x, p.y);
            if let Some(z) = &p.z {
                item.push(',');
                item.push_str(z);
            }
            items.push(item);
        }
        let unit = LengthUnit::ALL
            .iter()
            .find(|u| u.metres() == self.metres_per_unit)
            .map_or_else(
                || self.metres_per_unit.to_string(),
                |u| u.name().to_string(),
            );
        items.push(format!("units={unit}"));
        items.join("; ")
    }

    /// A mapping a person would likely choose for these header columns: a time column (`time`,
    /// `t`, `seconds`, ...) or minutes/seconds/hundredths columns (`min`, `sec`/`seg`,
    /// `cs`/`hundredths`/`milseg`), else a rate of 30 Hz; points from `P.x`/`P_x`/`P x` columns
    /// or bare `x`, `y`, `z`. `None` when it finds no x and y.
    pub fn suggest(headers: &[String]) -> Option<Self> {
        let lower: Vec<String> = headers.iter().map(|h| h.to_ascii_lowercase()).collect();
        let find = |names: &[&str]| -> Option<String> {
            lower
                .iter()
                .position(|h| names.contains(&h.as_str()))
                .map(|i| headers[i].clone())
        };
        let time = if let (Some(m), Some(s), Some(h)) = (
            find(&["min", "mins", "minutes", "minute"]),
            find(&["sec", "secs", "seg", "seconds", "second", "s"]),
            find(&["cs", "hundredths", "milseg", "centiseconds", "hs"]),
        ) {
            TimeSource::MinSecHundredths {
                minutes: m,
                seconds: s,
                hundredths: h,
            }
        } else if let Some(c) = find(&["time", "time_s", "t", "seconds", "secs", "timestamp"]) {
            TimeSource::Seconds { column: c }
        } else if let Some(c) = find(&["time_ms", "ms", "millis", "milliseconds"]) {
            TimeSource::Milliseconds { column: c }
        } else {
            TimeSource::Rate { fps: 30.0 }
        };
        // Points: the text before an axis suffix, in header order.
        let mut points: Vec<PointColumns> = Vec::new();
        for (i, h) in lower.iter().enumerate() {
            let Some((stem, axis)) = split_axis(h) else {
                continue;
            };
            let name = if stem.is_empty() {
                "point".to_string()
            } else {
                headers[i][..stem.len()].to_string()
            };
            let column = headers[i].clone();
            let p = match points.iter().position(|p| p.name == name) {
                Some(p) => p,
                None => {
                    points.push(PointColumns {
                        name,
                        x: String::new(),
                        y: String::new(),
                        z: None,
                    });
                    points.len() - 1
                }
            };
            match axis {
                0 => points[p].x = column,
                1 => points[p].y = column,
                _ => points[p].z = Some(column),
            }
        }
        points.retain(|p| !p.x.is_empty() && !p.y.is_empty());
        if points.is_empty() {
            return None;
        }
        Some(Self {
            time,
            points,
            metres_per_unit: 1.0,
        })
    }
}

/// `"hand.x"` → `("hand", 0)`, `"x"` → `("", 0)`, `"rfoot_z"` → `("rfoot", 2)`; a name that
/// ends in x, y or z without a separator (`max`, `index`) is no axis column.
fn split_axis(lower: &str) -> Option<(&str, usize)> {
    let axis = match lower.chars().last()? {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    let stem = &lower[..lower.len() - 1];
    if stem.is_empty() {
        return Some(("", axis));
    }
    stem.strip_suffix(['.', '_', ' ', '-']).map(|s| (s, axis))
}

/// The header fields of a CSV (for a mapping dialog): the first non-comment line's fields, or
/// `#1`, `#2`, ... when that line is all numbers.
pub fn header_columns(bytes: &[u8]) -> Vec<String> {
    let head = decode(&bytes[..bytes.len().min(64 * 1024)]);
    let Some((_, line)) = numbered_lines(&head)
        .find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
    else {
        return Vec::new();
    };
    let mut fields = split(line);
    while fields.len() > 1 && fields.last().is_some_and(|c| c.is_empty()) {
        fields.pop();
    }
    if fields.iter().all(|f| f.parse::<f64>().is_ok()) {
        (1..=fields.len().min(MAX_COLUMNS))
            .map(|i| format!("#{i}"))
            .collect()
    } else {
        fields
            .into_iter()
            .take(MAX_COLUMNS)
            .map(str::to_string)
            .collect()
    }
}

/// The index of `column` (a header name, or `#N`) among `header`.
fn resolve(column: &str, header: &[&str], line: usize) -> Result<usize, FormatError> {
    if let Some(n) = column
        .strip_prefix('#')
        .and_then(|n| n.parse::<usize>().ok())
    {
        if (1..=header.len()).contains(&n) {
            return Ok(n - 1);
        }
    } else if let Some(i) = header.iter().position(|h| h.eq_ignore_ascii_case(column)) {
        return Ok(i);
    }
    Err(FormatError::at_line(
        line,
        FormatErrorKind::Missing {
            what: format!(
                "column {column:?} of the mapping (the file has {})",
                header.join(", ")
            ),
        },
    ))
}

/// How a row's time is computed from its fields.
enum TimeReader {
    Seconds(usize, f64),
    Clock([usize; 3]),
    Rate(f64),
}

/// Reads a CSV file's bytes through `mapping`.
pub fn read(bytes: &[u8], name: &str, mapping: &ColumnMapping) -> Result<Motion, FormatError> {
    let text = decode(bytes);
    let mut lines = numbered_lines(&text)
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .peekable();
    let (first_line, first) = *lines.peek().ok_or_else(|| {
        FormatError::whole(FormatErrorKind::Missing {
            what: "data rows".into(),
        })
    })?;
    let mut first_fields = split(first);
    while first_fields.len() > 1 && first_fields.last().is_some_and(|c| c.is_empty()) {
        first_fields.pop();
    }
    if first_fields.len() > MAX_COLUMNS {
        return Err(FormatError::at_line(
            first_line,
            FormatErrorKind::TooMany {
                what: "columns".into(),
                count: first_fields.len() as u64,
                limit: MAX_COLUMNS as u64,
            },
        ));
    }
    let has_header = !first_fields.iter().all(|f| f.parse::<f64>().is_ok());
    let numbered: Vec<String> = (1..=first_fields.len()).map(|i| format!("#{i}")).collect();
    let header: Vec<&str> = if has_header {
        lines.next();
        first_fields
    } else {
        numbered.iter().map(String::as_str).collect()
    };
    let col = |c: &str| resolve(c, &header, first_line);
    let time = match &mapping.time {
        TimeSource::Seconds { column } => TimeReader::Seconds(col(column)?, 1.0),
        TimeSource::Milliseconds { column } => TimeReader::Seconds(col(column)?, 1e-3),
        TimeSource::MinSecHundredths {
            minutes,
            seconds,
            hundredths,
        } => TimeReader::Clock([col(minutes)?, col(seconds)?, col(hundredths)?]),
        TimeSource::Rate { fps } if fps.is_finite() && *fps > 0.0 => TimeReader::Rate(*fps),
        TimeSource::Rate { fps } => {
            return Err(FormatError::whole(FormatErrorKind::OutOfRange {
                what: "the mapping's rate".into(),
                value: fps.to_string(),
                range: "a positive number of Hz".into(),
            }))
        }
    };
    if !(mapping.metres_per_unit.is_finite() && mapping.metres_per_unit > 0.0) {
        return Err(FormatError::whole(FormatErrorKind::OutOfRange {
            what: "the mapping's metres per unit".into(),
            value: mapping.metres_per_unit.to_string(),
            range: "a positive number".into(),
        }));
    }
    let mut point_columns = Vec::with_capacity(mapping.points.len());
    for p in &mapping.points {
        let z = p.z.as_deref().map(col).transpose()?;
        point_columns.push([Some(col(&p.x)?), Some(col(&p.y)?), z]);
    }
    if point_columns.is_empty() {
        return Err(FormatError::whole(FormatErrorKind::Missing {
            what: "points in the mapping".into(),
        }));
    }
    let n = point_columns.len();
    let mut times: Vec<f64> = Vec::new();
    let mut decimals = 0usize;
    let mut positions: Vec<f64> = Vec::new();
    let mut present: Vec<bool> = Vec::new();
    for (line_no, line) in lines {
        let mut f = split(line);
        // Spreadsheet exports: rows of empty cells, and empty cells past the last column.
        if f.iter().all(|c| c.is_empty()) {
            continue;
        }
        while f.len() > header.len() && f.last().is_some_and(|c| c.is_empty()) {
            f.pop();
        }
        check_row(&f, header.len(), "the first row", line_no)?;
        let t = match time {
            TimeReader::Seconds(c, scale) => {
                decimals = decimals.max(decimals_of(f[c]));
                parse_f64(f[c], header[c], line_no)? * scale
            }
            TimeReader::Clock([m, s, h]) => {
                parse_f64(f[m], header[m], line_no)? * 60.0
                    + parse_f64(f[s], header[s], line_no)?
                    + parse_f64(f[h], header[h], line_no)? / 100.0
            }
            TimeReader::Rate(fps) => times.len() as f64 / fps,
        };
        push_time(&mut times, t, line_no)?;
        for columns in &point_columns {
            let mut xyz = [0.0; 3];
            let mut missing = false;
            for (axis, c) in columns.iter().enumerate() {
                let Some(c) = *c else { continue };
                if is_missing_value(f[c]) {
                    missing = true;
                } else {
                    xyz[axis] = parse_f64(f[c], header[c], line_no)? * mapping.metres_per_unit;
                }
            }
            positions.extend(if missing { [0.0; 3] } else { xyz });
            present.push(!missing);
        }
    }
    if times.is_empty() {
        return Err(FormatError::at_line(
            first_line,
            FormatErrorKind::Missing {
                what: "data rows".into(),
            },
        ));
    }
    let resolution_s = match time {
        TimeReader::Seconds(_, scale) => 10f64.powi(-(decimals.min(12) as i32)) * scale,
        TimeReader::Clock(_) => 0.01,
        TimeReader::Rate(_) => 0.0,
    };
    let (fps, even) = match time {
        TimeReader::Rate(fps) => (fps, true),
        _ => rate_of_stamps(&times, resolution_s),
    };
    let names = mapping.points.iter().map(|p| p.name.clone()).collect();
    let mut motion = Motion::new(name, fps, names, positions, Some(present))?;
    debug_assert_eq!(motion.point_count(), n);
    motion.source_units = LengthUnit::ALL
        .iter()
        .find(|u| u.metres() == mapping.metres_per_unit)
        .map_or_else(
            || format!("{} m", mapping.metres_per_unit),
            |u| u.name().to_string(),
        );
    motion.up_axis = UpAxis::Y;
    motion.start_time_s = times[0];
    if !even {
        motion = super::csv::resample_uneven(&motion, &times, fps);
    }
    Ok(motion)
}

/// Digits after the decimal point of a number's text.
fn decimals_of(text: &str) -> usize {
    let t = text.trim();
    let mantissa = t.split(['e', 'E']).next().unwrap_or(t);
    mantissa.split_once('.').map_or(0, |(_, d)| d.len())
}

/// The rate of time stamps written to `resolution_s` (the straight-line fit's slope, snapped to
/// a whole number within what the resolution can tell apart), and whether they are even: no
/// stamp further from the fit than the resolution (or 1 % of a step).
pub(crate) fn rate_of_stamps(times: &[f64], resolution_s: f64) -> (f64, bool) {
    let n = times.len();
    if n < 2 {
        return (1.0, true);
    }
    let nf = n as f64;
    let mean_k = (nf - 1.0) / 2.0;
    let mean_t = times.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, t) in times.iter().enumerate() {
        let dk = k as f64 - mean_k;
        sxy += dk * (t - mean_t);
        sxx += dk * dk;
    }
    let step_s = sxy / sxx;
    let fps = 1.0 / step_s;
    let worst = times
        .iter()
        .enumerate()
        .map(|(k, t)| (t - (mean_t + (k as f64 - mean_k) * step_s)).abs())
        .fold(0.0, f64::max);
    let even = worst <= resolution_s.max(0.01 * step_s) * (1.0 + 1e-9);
    // The slope is known to about two resolutions over the whole span.
    let span_s = times[n - 1] - times[0];
    let tolerance = (2.0 * resolution_s / span_s).max(1e-4);
    let rounded = fps.round();
    let fps = if rounded > 0.0 && ((fps - rounded) / rounded).abs() < tolerance {
        rounded
    } else {
        fps
    };
    (fps, even)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_text_form_round_trips_and_bad_texts_say_why() {
        let m = ColumnMapping::parse("time=min,seg,milseg; kick=x,y; units=cm").unwrap();
        assert_eq!(
            m.time,
            TimeSource::MinSecHundredths {
                minutes: "min".into(),
                seconds: "seg".into(),
                hundredths: "milseg".into()
            }
        );
        assert_eq!(m.points[0].z, None);
        assert_eq!(m.metres_per_unit, 0.01);
        assert_eq!(ColumnMapping::parse(&m.to_text()).unwrap(), m);
        let m = ColumnMapping::parse("rate=30;a=#1,#2,#3;b=4,5,6;units=0.002").unwrap();
        assert_eq!(ColumnMapping::parse(&m.to_text()).unwrap(), m);
        assert_eq!(
            ColumnMapping::parse("a=x,y").unwrap_err(),
            MappingError::NoTime
        );
        assert_eq!(
            ColumnMapping::parse("rate=30").unwrap_err(),
            MappingError::NoPoints
        );
        for bad in [
            "rate=0;a=x,y",
            "rate=NaN;a=x,y",
            "time=a,b;a=x,y",
            "rate=3;a=x",
            "rate=3;a=x,y;units=-1",
            "rate=3;a=x,,y",
        ] {
            assert!(
                matches!(ColumnMapping::parse(bad), Err(MappingError::BadItem { .. })),
                "{bad}"
            );
        }
        assert!(matches!(
            ColumnMapping::parse("rate=3;a=x,y;a=x,y"),
            Err(MappingError::DuplicatePoint { .. })
        ));
    }

    #[test]
    fn a_clock_layout_reads_at_its_true_rate_without_resampling() {
        // 60 Hz stamped in hundredths: steps of 0.02, 0.01, 0.02, ...
        let mut text = String::from("x,y,min,seg,milseg\n");
        for k in 0..120 {
            let t = 82.63 + k as f64 / 60.0;
            let cs = ((t.fract() * 100.0) + 1e-6).floor();
            text.push_str(&format!("{},{},1,{},{cs}\n", k, -k, t.floor() as i64 - 60));
        }
        let mapping = ColumnMapping::suggest(&header_columns(text.as_bytes())).unwrap();
        assert_eq!(mapping.points.len(), 1);
        let m = read(text.as_bytes(), "kick", &mapping).unwrap();
        assert_eq!(m.fps(), 60.0);
        assert_eq!(m.frame_count(), 120);
        assert_eq!(m.position(7, 0), Some([7.0, -7.0, 0.0]));
        assert!((m.start_time_s - 82.63).abs() < 1e-9);
    }

    #[test]
    fn headerless_files_map_by_number_and_errors_name_the_place() {
        let m = ColumnMapping::parse("time_ms=#1; p=#2,#3,#4; units=mm").unwrap();
        let motion = read(b"0,1,2,3\n10,4,5,6,\n20,,,\n,,,,\n", "t", &m).unwrap();
        assert_eq!(
            motion.frame_count(),
            3,
            "empty rows and cells past the end are skipped"
        );
        assert_eq!(motion.fps(), 100.0);
        assert_eq!(motion.position(1, 0), Some([0.004, 0.005, 0.006]));
        assert_eq!(motion.position(2, 0), None);
        let e = read(b"0,1,2,3\n10,4,x,6\n", "t", &m).unwrap_err();
        assert_eq!(e.location, crate::formats::Location::Line(2));
        let e = read(b"0,1,2\n", "t", &m).unwrap_err();
        assert!(e.to_string().contains("#4"), "{e}");
        let e = read(b"0,1,2,3\n0,1,2,3\n", "t", &m).unwrap_err();
        assert!(matches!(e.kind, FormatErrorKind::TimeNotIncreasing { .. }));
    }

    #[test]
    fn suggestions_find_points_and_time() {
        let h: Vec<String> = [
            "time", "hand.x", "hand.y", "hand.z", "max", "foot_x", "foot_y",
        ]
        .map(String::from)
        .to_vec();
        let m = ColumnMapping::suggest(&h).unwrap();
        assert_eq!(
            m.time,
            TimeSource::Seconds {
                column: "time".into()
            }
        );
        assert_eq!(m.points.len(), 2);
        assert_eq!(m.points[0].z.as_deref(), Some("hand.z"));
        assert_eq!(m.points[1].name, "foot");
        assert!(ColumnMapping::suggest(&["a".to_string(), "b".to_string()]).is_none());
    }
}
