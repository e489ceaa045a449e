//! UNIPEN on-line handwriting reader.
//!
//! Reads `.COORD` (any column order; `X` and `Y` required, `T` in milliseconds optional),
//! `.PEN_DOWN` / `.PEN_UP` components, `.X_POINTS_PER_INCH` / `.Y_POINTS_PER_INCH` (to metres),
//! `.POINTS_PER_SECOND`, `.DT` (milliseconds between components when there is no `T`),
//! `.INCLUDE` (searched as `<ancestor>/<path>` and `<ancestor>/include/<path>` for every
//! ancestor folder of the including file, then in [`ReadOptions::unipen_include_dirs`]) and
//! `.SEGMENT ... "label"` (components as `a-b`, `a,b`, `a:point`), which become
//! [`Label`]s. Components are numbered from 0 over the non-empty ones.
//!
//! The result is one point, `pen`, resampled at a fixed rate: the median sampling step of `T`
//! (or `.POINTS_PER_SECOND`). Pen-up intervals are filled by straight travel from the end of one
//! stroke to the start of the next (or by the hover samples the file recorded), so the path is
//! continuous, and the pen state is kept per frame.

use std::path::{Path, PathBuf};

use super::error::{FormatError, FormatErrorKind};
use super::text::{decode, numbered_lines, parse_f64};
use super::ReadOptions;
use crate::motion::{Label, Motion, UpAxis};
use crate::time_axis::AxisCursor;

const MAX_INCLUDE_DEPTH: usize = 4;
/// Most frames a pen path may have beyond 64 per recorded sample (long pauses).
const MAX_EXTRA_FRAMES: usize = 1_000_000;

/// Whether a text head looks like UNIPEN (keywords only UNIPEN uses).
pub fn looks_like_unipen(head: &str) -> bool {
    [
        ".COORD",
        ".VERSION",
        ".PEN_DOWN",
        ".INCLUDE",
        ".X_POINTS_PER_INCH",
        ".SEGMENT",
        ".HIERARCHY",
        ".DATA_SOURCE",
        ".POINTS_PER_SECOND",
    ]
    .iter()
    .any(|k| head.contains(k))
}

#[derive(Default)]
struct Component {
    pen_down: bool,
    /// x, y in tablet points; t in milliseconds when the file has T.
    samples: Vec<(f64, f64, Option<f64>)>,
}

struct SegmentSpec {
    components: Vec<usize>,
    text: String,
}

#[derive(Default)]
struct State {
    x_col: usize,
    y_col: usize,
    t_col: Option<usize>,
    coord_count: usize,
    x_ppi: Option<f64>,
    y_ppi: Option<f64>,
    points_per_second: Option<f64>,
    dt_s: Option<f64>,
    components: Vec<Component>,
    in_component: bool,
    segments: Vec<SegmentSpec>,
}

fn parse_into(
    bytes: &[u8],
    path: Option<&Path>,
    options: &ReadOptions,
    state: &mut State,
    depth: usize,
) -> Result<(), FormatError> {
    let text = decode(bytes);
    for (line_no, raw) in numbered_lines(&text) {
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('.') {
            let keyword = line.split_whitespace().next().unwrap_or("");
            let value = line[keyword.len()..].trim();
            match keyword {
                ".PEN_DOWN" | ".PEN_UP" => {
                    state.components.push(Component {
                        pen_down: keyword == ".PEN_DOWN",
                        samples: Vec::new(),
                    });
                    state.in_component = true;
                }
                ".COORD" => {
                    let names: Vec<&str> = value.split_whitespace().collect();
                    let find = |n: &str| names.iter().position(|c| c.eq_ignore_ascii_case(n));
                    let (Some(x), Some(y)) = (find("X"), find("Y")) else {
                        return Err(FormatError::at_line(
                            line_no,
                            FormatErrorKind::Missing {
                                what: "X and Y in .COORD".into(),
                            },
                        ));
                    };
                    state.x_col = x;
                    state.y_col = y;
                    state.t_col = find("T");
                    state.coord_count = names.len();
                    state.in_component = false;
                }
                ".X_POINTS_PER_INCH" | ".Y_POINTS_PER_INCH" | ".POINTS_PER_SECOND" | ".DT" => {
                    let v = parse_f64(value, keyword, line_no)?;
                    if v <= 0.0 && keyword != ".DT" || v < 0.0 {
                        return Err(FormatError::at_line(
                            line_no,
                            FormatErrorKind::OutOfRange {
                                what: keyword.into(),
                                value: value.into(),
                                range: "> 0".into(),
                            },
                        ));
                    }
                    match keyword {
                        ".X_POINTS_PER_INCH" => state.x_ppi = Some(v),
                        ".Y_POINTS_PER_INCH" => state.y_ppi = Some(v),
                        ".POINTS_PER_SECOND" => state.points_per_second = Some(v),
                        _ => state.dt_s = Some(v / 1000.0),
                    }
                    state.in_component = false;
                }
                ".INCLUDE" => {
                    state.in_component = false;
                    if depth >= MAX_INCLUDE_DEPTH {
                        return Err(FormatError::at_line(
                            line_no,
                            FormatErrorKind::TooMany {
                                what: ".INCLUDE nesting".into(),
                                count: depth as u64 + 1,
                                limit: MAX_INCLUDE_DEPTH as u64,
                            },
                        ));
                    }
                    let found = find_include(value, path, options).ok_or_else(|| {
                        FormatError::at_line(
                            line_no,
                            FormatErrorKind::Missing {
                                what: format!(
                                    "included file {value:?} (looked beside the file, in include/ of its ancestors and in the include folders given)"
                                ),
                            },
                        )
                    })?;
                    let included = super::read_bounded(&found).map_err(|e| {
                        FormatError::at_line(
                            line_no,
                            FormatErrorKind::Invalid {
                                what: format!(".INCLUDE: {e}"),
                            },
                        )
                    })?;
                    parse_into(&included, Some(&found), options, state, depth + 1).map_err(
                        |e| {
                            FormatError::at_line(
                                line_no,
                                FormatErrorKind::Invalid {
                                    what: format!("in included {}: {e}", found.display()),
                                },
                            )
                        },
                    )?;
                }
                ".SEGMENT" => {
                    state.in_component = false;
                    if let Some(spec) = parse_segment(value) {
                        state.segments.push(spec);
                    }
                }
                _ => state.in_component = false,
            }
            continue;
        }
        if !state.in_component {
            continue; // continuation text of a keyword such as .DATA_CONTACT
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let needed = state.coord_count.max(2);
        if fields.len() < needed {
            return Err(FormatError::at_line(
                line_no,
                FormatErrorKind::CountMismatch {
                    what: "coordinates in the sample (vs .COORD)".into(),
                    declared: needed as u64,
                    found: fields.len() as u64,
                },
            ));
        }
        let x = parse_f64(fields[state.x_col], "X", line_no)?;
        let y = parse_f64(fields[state.y_col], "Y", line_no)?;
        let t = match state.t_col {
            Some(c) => Some(parse_f64(fields[c], "T", line_no)?),
            None => None,
        };
        if let Some(component) = state.components.last_mut() {
            component.samples.push((x, y, t));
        }
    }
    Ok(())
}

fn find_include(relative: &str, path: Option<&Path>, options: &ReadOptions) -> Option<PathBuf> {
    let relative = relative.trim().trim_matches('"');
    if relative.is_empty() {
        return None;
    }
    let mut candidates = Vec::new();
    if let Some(p) = path {
        for ancestor in p.ancestors().skip(1) {
            candidates.push(ancestor.join(relative));
            candidates.push(ancestor.join("include").join(relative));
        }
    }
    for dir in &options.unipen_include_dirs {
        candidates.push(dir.join(relative));
    }
    candidates.into_iter().find(|c| c.is_file())
}

fn parse_segment(value: &str) -> Option<SegmentSpec> {
    // <level> <components> [<quality>] ["label"]
    let text = value
        .split_once('"')
        .and_then(|(_, rest)| rest.rsplit_once('"'))
        .map(|(label, _)| label.to_string())?;
    let components_text = value.split_whitespace().nth(1)?;
    let mut components = Vec::new();
    for part in components_text.split(',') {
        let component_of = |s: &str| {
            s.split(':')
                .next()
                .and_then(|c| c.trim().parse::<usize>().ok())
        };
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (component_of(a)?, component_of(b)?);
                if b < a || b - a > 100_000 {
                    return None;
                }
                components.extend(a..=b);
            }
            None => components.push(component_of(part)?),
        }
    }
    Some(SegmentSpec { components, text })
}

/// Reads a UNIPEN file's bytes; `path` lets `.INCLUDE` be followed.
pub fn read(
    bytes: &[u8],
    name: &str,
    path: Option<&Path>,
    options: &ReadOptions,
) -> Result<Motion, FormatError> {
    let mut state = State {
        x_col: 0,
        y_col: 1,
        coord_count: 2,
        ..State::default()
    };
    parse_into(bytes, path, options, &mut state, 0)?;
    let components: Vec<Component> = state
        .components
        .into_iter()
        .filter(|c| !c.samples.is_empty())
        .collect();
    if !components.iter().any(|c| c.pen_down) {
        return Err(FormatError::whole(FormatErrorKind::Missing {
            what: "pen-down samples (.PEN_DOWN followed by coordinates)".into(),
        }));
    }
    let x_ppi = state.x_ppi.or(state.y_ppi);
    let y_ppi = state.y_ppi.or(state.x_ppi);
    let (to_m_x, to_m_y, units) = match (x_ppi, y_ppi) {
        (Some(x), Some(y)) => (0.0254 / x, 0.0254 / y, format!("1/{x} in")),
        // Without a resolution the tablet's units are unknown; 1000 points per inch is typical.
        _ => (
            0.0254 / 1000.0,
            0.0254 / 1000.0,
            "1/1000 in (assumed)".to_string(),
        ),
    };

    // Time of every sample, in seconds.
    let has_t = components
        .iter()
        .all(|c| c.samples.iter().all(|s| s.2.is_some()));
    let mut times: Vec<f64> = Vec::new();
    let mut xs: Vec<(f64, f64)> = Vec::new();
    let mut spans: Vec<(f64, f64, bool)> = Vec::new(); // component time spans, pen state
    let fps;
    if has_t {
        let mut steps: Vec<f64> = Vec::new();
        let mut last: Option<f64> = None;
        for c in &components {
            let start = c.samples[0].2.unwrap_or(0.0);
            for (k, s) in c.samples.iter().enumerate() {
                let t = s.2.unwrap_or(0.0);
                if let Some(prev) = last {
                    if t < prev {
                        return Err(FormatError::whole(FormatErrorKind::TimeNotIncreasing {
                            previous_s: prev / 1000.0,
                            current_s: t / 1000.0,
                        }));
                    }
                    if k > 0 && t > prev {
                        steps.push(t - prev);
                    }
                }
                last = Some(t);
                times.push(t / 1000.0);
                xs.push((s.0, s.1));
            }
            spans.push((start / 1000.0, last.unwrap_or(start) / 1000.0, c.pen_down));
        }
        steps.sort_by(f64::total_cmp);
        fps = match steps.get(steps.len() / 2) {
            Some(&median_ms) => 1000.0 / median_ms,
            None => state.points_per_second.ok_or_else(|| {
                FormatError::whole(FormatErrorKind::Missing {
                    what: ".POINTS_PER_SECOND (too few time stamps to derive the rate)".into(),
                })
            })?,
        };
    } else {
        fps = state.points_per_second.ok_or_else(|| {
            FormatError::whole(FormatErrorKind::Missing {
                what: ".POINTS_PER_SECOND or a T coordinate".into(),
            })
        })?;
        // Typical pen speed, for the duration of pen-up travel.
        let mut speeds: Vec<f64> = Vec::new();
        for c in components.iter().filter(|c| c.pen_down) {
            for w in c.samples.windows(2) {
                speeds.push(((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt() * fps);
            }
        }
        speeds.sort_by(f64::total_cmp);
        let speed = speeds.get(speeds.len() / 2).copied().filter(|s| *s > 0.0);
        let mut t = 0.0;
        for (ci, c) in components.iter().enumerate() {
            if ci > 0 {
                let (px, py) = xs[xs.len() - 1];
                let (nx, ny) = (c.samples[0].0, c.samples[0].1);
                let travel_s = match (state.dt_s, speed) {
                    (Some(dt), _) => dt,
                    (None, Some(v)) => ((nx - px).powi(2) + (ny - py).powi(2)).sqrt() / v,
                    _ => 0.0,
                };
                t += travel_s.max(1.0 / fps);
            }
            let start = t;
            for (k, s) in c.samples.iter().enumerate() {
                if k > 0 {
                    t += 1.0 / fps;
                }
                times.push(t);
                xs.push((s.0, s.1));
            }
            spans.push((start, t, c.pen_down));
        }
    }
    if !(fps.is_finite() && fps > 0.0) {
        return Err(FormatError::whole(FormatErrorKind::Invalid {
            what: format!("sampling rate {fps} Hz"),
        }));
    }
    let t0 = times[0];
    let duration = times[times.len() - 1] - t0;
    let limit = times
        .len()
        .saturating_mul(64)
        .saturating_add(MAX_EXTRA_FRAMES);
    let frames_f = (duration * fps + 1e-6).floor() + 1.0;
    if frames_f > limit as f64 {
        return Err(FormatError::whole(FormatErrorKind::TooMany {
            what: format!("frames for {duration} s at {fps:.3} Hz"),
            count: frames_f as u64,
            limit: limit as u64,
        }));
    }
    let frames = frames_f as usize;
    let mut positions = Vec::with_capacity(frames * 3);
    let mut pen = Vec::with_capacity(frames);
    let mut cursor = AxisCursor::new(&times);
    let mut span = 0;
    for k in 0..frames {
        let t = t0 + k as f64 / fps;
        let (seg, next, a) = cursor.locate(t);
        let (xa, ya) = xs[seg];
        let (xb, yb) = xs[next];
        positions.extend([
            (xa + a * (xb - xa)) * to_m_x,
            (ya + a * (yb - ya)) * to_m_y,
            0.0,
        ]);
        while span + 1 < spans.len() && spans[span].1 < t - 1e-9 {
            span += 1;
        }
        let (s0, s1, down) = spans[span];
        pen.push(down && t >= s0 - 1e-9 && t <= s1 + 1e-9);
    }
    // Labels: frame span of their components.
    let frame_of = |t: f64| (((t - t0) * fps).round().max(0.0) as usize).min(frames - 1);
    let labels = state
        .segments
        .iter()
        .filter_map(|s| {
            let first = *s.components.iter().min()?;
            let last = *s.components.iter().max()?;
            let (start, _, _) = spans.get(first)?;
            let (_, end, _) = spans.get(last)?;
            Some(Label {
                text: s.text.clone(),
                start_frame: frame_of(*start),
                end_frame: frame_of(*end),
            })
        })
        .collect();
    let mut motion = Motion::new(name, fps, vec!["pen".into()], positions, None)?;
    motion.source_units = units;
    motion.up_axis = UpAxis::Y;
    motion.start_time_s = if has_t { t0 } else { 0.0 };
    motion.labels = labels;
    motion.with_pen_down(pen).map_err(FormatError::from)
}
