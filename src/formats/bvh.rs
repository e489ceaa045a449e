//! BVH (Biovision hierarchy) reader and writer.
//!
//! Accepts any channel order, per-joint channel counts from 0 to 6 with position channels on any
//! joint, several roots, `End Site` (any case), tabs, trailing spaces, CRLF, braces on the same
//! line as a name, names with spaces, and frames that wrap over lines (as some exporters write
//! them). Joint positions come from forward kinematics ([`Skeleton::forward_kinematics`]); bones
//! become stick-figure edges.
//!
//! BVH has no length unit. The reader picks the one that makes the figure a person (its joints
//! spanning 1.2-2.1 m, for people 1.4-2.1 m tall), among mm, cm, inch, the CMU database's
//! 1/0.45 inch and m (see `guess_unit`), reads a
//! figure no unit makes human in centimetres, and says which and how sure in
//! `Motion::unit_guess`. [`ReadOptions::bvh_units`] overrides the guess.

use std::fmt::Write as _;

use super::error::{FormatError, FormatErrorKind, Location};
use super::text::{decode, numbered_lines, parse_count, parse_f64};
use super::{LengthUnit, ReadOptions};
use crate::motion::{Channel, Joint, Motion, Skeleton, UnitGuess, UpAxis};

/// Most joints a BVH file may declare.
pub const MAX_JOINTS: u64 = 10_000;
/// Most frames a BVH file may declare.
pub const MAX_FRAMES: u64 = 100_000_000;

struct Token<'a> {
    text: &'a str,
    line: usize,
}

fn tokenize(text: &str) -> Vec<Token<'_>> {
    let mut tokens = Vec::new();
    for (line, content) in numbered_lines(text) {
        for word in content.split_whitespace() {
            // Split braces glued to words ("Hips{" or "{").
            let mut rest = word;
            while !rest.is_empty() {
                if let Some(pos) = rest.find(['{', '}']) {
                    if pos > 0 {
                        tokens.push(Token {
                            text: &rest[..pos],
                            line,
                        });
                    }
                    tokens.push(Token {
                        text: &rest[pos..pos + 1],
                        line,
                    });
                    rest = &rest[pos + 1..];
                } else {
                    tokens.push(Token { text: rest, line });
                    break;
                }
            }
        }
    }
    tokens
}

struct Parser<'a> {
    tokens: Vec<Token<'a>>,
    pos: usize,
    last_line: usize,
}

impl<'a> Parser<'a> {
    fn peek(&self) -> Option<&Token<'a>> {
        self.tokens.get(self.pos)
    }
    fn next(&mut self, expected: &str) -> Result<&Token<'a>, FormatError> {
        match self.tokens.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok(t)
            }
            None => Err(FormatError::at_line(
                self.last_line,
                FormatErrorKind::UnexpectedEnd {
                    expected: expected.into(),
                },
            )),
        }
    }
    fn expect(&mut self, word: &str) -> Result<usize, FormatError> {
        let t = self.next(&format!("\"{word}\""))?;
        if t.text.eq_ignore_ascii_case(word) {
            Ok(t.line)
        } else {
            Err(FormatError::at_line(
                t.line,
                FormatErrorKind::Unexpected {
                    expected: format!("\"{word}\""),
                    found: t.text.into(),
                },
            ))
        }
    }
    fn number(&mut self, field: &str) -> Result<f64, FormatError> {
        let t = self.next(field)?;
        parse_f64(t.text, field, t.line)
    }
    fn vec3(&mut self, field: &str) -> Result<[f64; 3], FormatError> {
        Ok([
            self.number(field)?,
            self.number(field)?,
            self.number(field)?,
        ])
    }
    /// A name: every token up to the next "{".
    fn name(&mut self, what: &str) -> Result<String, FormatError> {
        let mut parts = Vec::new();
        while let Some(t) = self.peek() {
            if t.text == "{" {
                break;
            }
            parts.push(t.text.to_string());
            self.pos += 1;
        }
        if parts.is_empty() {
            let line = self.peek().map_or(self.last_line, |t| t.line);
            return Err(FormatError::at_line(
                line,
                FormatErrorKind::Missing {
                    what: format!("{what} name"),
                },
            ));
        }
        Ok(parts.join(" "))
    }

    /// Parses a joint body after its name: `{ OFFSET .. CHANNELS .. children }`.
    fn joint(
        &mut self,
        name: String,
        parent: Option<usize>,
        joints: &mut Vec<Joint>,
        channel_count: &mut usize,
        depth: usize,
    ) -> Result<(), FormatError> {
        let open_line = self.expect("{")?;
        if depth > 1000 {
            return Err(FormatError::at_line(
                open_line,
                FormatErrorKind::TooMany {
                    what: "hierarchy depth".into(),
                    count: depth as u64,
                    limit: 1000,
                },
            ));
        }
        if joints.len() as u64 >= MAX_JOINTS {
            return Err(FormatError::at_line(
                open_line,
                FormatErrorKind::TooMany {
                    what: "joints".into(),
                    count: joints.len() as u64 + 1,
                    limit: MAX_JOINTS,
                },
            ));
        }
        let me = joints.len();
        joints.push(Joint {
            name,
            parent,
            offset: [0.0; 3],
            channels: Vec::new(),
            first_channel: *channel_count,
            end_site: None,
        });
        loop {
            let t = self.next("\"}\" closing a joint")?;
            let (found, line) = (t.text.to_string(), t.line);
            let word = found.to_ascii_uppercase();
            match word.as_str() {
                "OFFSET" => joints[me].offset = self.vec3("OFFSET")?,
                "CHANNELS" => {
                    let t = self.next("channel count")?;
                    let n = parse_count(t.text, "CHANNELS count", t.line, 6)?;
                    let mut channels = Vec::with_capacity(n);
                    for _ in 0..n {
                        let t = self.next("channel name")?;
                        let c = Channel::parse(t.text).ok_or_else(|| {
                            FormatError::at_line(
                                t.line,
                                FormatErrorKind::Unsupported {
                                    what: format!("channel {:?}", t.text),
                                },
                            )
                        })?;
                        channels.push(c);
                    }
                    joints[me].channels = channels;
                    *channel_count += n;
                }
                "JOINT" => {
                    let child = self.name("JOINT")?;
                    self.joint(child, Some(me), joints, channel_count, depth + 1)?;
                }
                "END" => {
                    self.expect("Site")?;
                    self.expect("{")?;
                    self.expect("OFFSET")?;
                    joints[me].end_site = Some(self.vec3("End Site OFFSET")?);
                    self.expect("}")?;
                }
                "}" => return Ok(()),
                _ => {
                    return Err(FormatError::at_line(
                        line,
                        FormatErrorKind::Unexpected {
                            expected: "OFFSET, CHANNELS, JOINT, End Site or \"}\"".into(),
                            found,
                        },
                    ))
                }
            }
            // Channels of a joint must come before its children so indices stay in file order.
            if joints.len() > me + 1
                && joints[me].first_channel + joints[me].channels.len()
                    != joints[me + 1].first_channel
            {
                return Err(FormatError::at_line(
                    line,
                    FormatErrorKind::Invalid {
                        what: format!("joint {}: CHANNELS after its child joints", joints[me].name),
                    },
                ));
            }
        }
    }
}

/// Reads a BVH file's bytes.
pub fn read(bytes: &[u8], name: &str, options: &ReadOptions) -> Result<Motion, FormatError> {
    let text = decode(bytes);
    if text.trim().is_empty() {
        return Err(FormatError::whole(FormatErrorKind::Empty));
    }
    let tokens = tokenize(&text);
    let last_line = tokens.last().map_or(1, |t| t.line);
    let mut p = Parser {
        tokens,
        pos: 0,
        last_line,
    };
    p.expect("HIERARCHY")?;
    let mut joints = Vec::new();
    let mut channel_count = 0;
    loop {
        let t = p.next("ROOT or MOTION")?;
        let line = t.line;
        match t.text.to_ascii_uppercase().as_str() {
            "ROOT" => {
                let root = p.name("ROOT")?;
                p.joint(root, None, &mut joints, &mut channel_count, 0)?;
            }
            "MOTION" => break,
            _ => {
                return Err(FormatError::at_line(
                    line,
                    FormatErrorKind::Unexpected {
                        expected: "ROOT or MOTION".into(),
                        found: t.text.into(),
                    },
                ))
            }
        }
    }
    if joints.is_empty() {
        return Err(FormatError::at_line(
            p.last_line,
            FormatErrorKind::Missing {
                what: "ROOT joint".into(),
            },
        ));
    }
    let frames_line = p.expect("Frames:")?;
    let t = p.next("frame count")?;
    let declared_frames = parse_count(t.text, "Frames", t.line, MAX_FRAMES)?;
    p.expect("Frame")?;
    p.expect("Time:")?;
    let frame_time_s = p.number("Frame Time")?;
    if frame_time_s <= 0.0 || frame_time_s > 3600.0 {
        return Err(FormatError::at_line(
            frames_line + 1,
            FormatErrorKind::OutOfRange {
                what: "Frame Time".into(),
                value: frame_time_s.to_string(),
                range: "0 < seconds <= 3600".into(),
            },
        ));
    }
    let remaining = p.tokens.len() - p.pos;
    let found_frames = remaining
        .checked_div(channel_count)
        .unwrap_or(declared_frames);
    if channel_count > 0 && (found_frames != declared_frames || remaining % channel_count != 0) {
        let line = p.tokens.last().map_or(frames_line, |t| t.line);
        return Err(FormatError::at_line(
            line,
            FormatErrorKind::CountMismatch {
                what: format!("frames of {channel_count} channel values"),
                declared: declared_frames as u64,
                found: if remaining % channel_count == 0 {
                    found_frames as u64
                } else {
                    remaining as u64 / channel_count as u64
                },
            },
        ));
    }
    if channel_count == 0 && remaining > 0 {
        return Err(FormatError::at_line(
            p.tokens[p.pos].line,
            FormatErrorKind::Invalid {
                what: "motion values but no CHANNELS".into(),
            },
        ));
    }
    let mut values = Vec::with_capacity(remaining);
    while p.pos < p.tokens.len() {
        let t = &p.tokens[p.pos];
        let frame_idx = (values.len() / channel_count.max(1)) as u64;
        let field = format!("frame {frame_idx} value");
        values.push(parse_f64(t.text, &field, t.line)?);
        p.pos += 1;
    }
    let fps = snap_rate(1.0 / frame_time_s);
    // Length unit from the size of the rest pose (offsets only, no rotation).
    // Positions in the file's own units first (one unit = 1), to guess the unit from.
    let mut skeleton =
        Skeleton::new(joints, 1.0, frame_time_s, values).map_err(FormatError::from)?;
    let in_units = skeleton.all_positions_m();
    let (guessed, guess) = guess_unit(&in_units, skeleton.point_names().len());
    let unit = options.bvh_units.unwrap_or(guessed);
    skeleton.metres_per_unit = unit.metres();
    let positions: Vec<f64> = in_units.iter().map(|v| v * unit.metres()).collect();
    if let Some(bad) = positions.iter().position(|v| !v.is_finite()) {
        let frame_idx = bad / (skeleton.point_names().len() * 3);
        return Err(FormatError::new(
            Location::Whole,
            FormatErrorKind::NonFinite {
                field: format!("joint position in frame {frame_idx}"),
                text: "overflow".into(),
            },
        ));
    }
    let mut motion = Motion::new(name, fps, skeleton.point_names(), positions, None)
        .map_err(FormatError::from)?;
    motion.edges = skeleton.edges();
    motion.source_units = unit.name().into();
    motion.unit_guess = options.bvh_units.is_none().then_some(guess);
    motion.up_axis = UpAxis::Y;
    motion.with_skeleton(skeleton).map_err(FormatError::from)
}

/// A rate given as a rounded frame time (0.0333333 s, 0.008333 s) back to the integer rate it
/// stands for: six decimals of a frame time are within 1e-4 of the rate.
pub(crate) fn snap_rate(fps: f64) -> f64 {
    let rounded = fps.round();
    if rounded > 0.0 && ((fps - rounded) / rounded).abs() < 1e-4 {
        rounded
    } else {
        fps
    }
}

/// The vertical extent of a standing person's joints (m) a unit must give for the guess to be
/// sure: people are 1.4-2.1 m tall, and the joints span 85-95 % of that (a head joint is not the
/// top of the skull), down to about 1.2 m; a figure whose joints span more than 2.1 m is taken
/// for no person. No two units are within a factor 1.75 of each other, so at most one fits.
const HUMAN_HEIGHT_M: std::ops::RangeInclusive<f64> = 1.2..=2.1;

/// The unit that makes the figure a person: its height read in millimetres, centimetres,
/// inches, CMU units (1/0.45 in) or metres must fall in [`HUMAN_HEIGHT_M`]. The height is the
/// median over frames of the joints' vertical extent (Y up; a walk or a kata stands upright
/// most of the time). At most one unit fits; when none does (a robot, a hand, a figure lying
/// down) the figure is read in centimetres, the commonest BVH unit, and the guess says it is
/// not sure. `positions` are frame-major in file units, `points` per frame.
fn guess_unit(positions: &[f64], points: usize) -> (LengthUnit, UnitGuess) {
    let extent = |xyz: &[f64]| {
        let ys = xyz.iter().skip(1).step_by(3);
        let hi = ys.clone().cloned().fold(f64::NEG_INFINITY, f64::max);
        let lo = ys.cloned().fold(f64::INFINITY, f64::min);
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    };
    let per_frame = (points * 3).max(1);
    let frames = positions.len() / per_frame;
    // At most 200 frames, evenly spread.
    let stride = frames.div_ceil(200).max(1);
    let mut heights: Vec<f64> = (0..frames)
        .step_by(stride)
        .map(|f| extent(&positions[f * per_frame..(f + 1) * per_frame]))
        .filter(|h| h.is_finite())
        .collect();
    heights.sort_by(f64::total_cmp);
    let standing = heights.get(heights.len() / 2).copied().unwrap_or(0.0);
    let human = |height: f64| {
        LengthUnit::ALL
            .into_iter()
            .find(|u| HUMAN_HEIGHT_M.contains(&(height * u.metres())))
    };
    let (unit, sure) = match human(standing) {
        Some(u) => (u, true),
        None => (LengthUnit::Centimetre, false),
    };
    let height = standing;
    (
        unit,
        UnitGuess {
            unit: unit.name().into(),
            height_units: height,
            height_m: height * unit.metres(),
            sure,
        },
    )
}

/// Writes a motion that came from BVH (or was morphed from BVH motions) with its hierarchy.
pub fn write(motion: &Motion) -> Result<String, String> {
    let sk = motion
        .skeleton()
        .ok_or_else(|| "the motion has no BVH hierarchy (it was not read from BVH)".to_string())?;
    let mut out = String::from("HIERARCHY\n");
    fn indent(out: &mut String, depth: usize) {
        for _ in 0..depth {
            out.push('\t');
        }
    }
    // Depth-first, children in file order; parents precede children so a stack suffices.
    let children: Vec<Vec<usize>> = (0..sk.joints.len())
        .map(|i| {
            (0..sk.joints.len())
                .filter(|&c| sk.joints[c].parent == Some(i))
                .collect()
        })
        .collect();
    fn write_joint(
        out: &mut String,
        sk: &Skeleton,
        children: &[Vec<usize>],
        idx: usize,
        depth: usize,
    ) {
        let j = &sk.joints[idx];
        indent(out, depth);
        let kind = if j.parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{kind} {}", j.name);
        indent(out, depth);
        out.push_str("{\n");
        indent(out, depth + 1);
        let _ = writeln!(
            out,
            "OFFSET {} {} {}",
            j.offset[0], j.offset[1], j.offset[2]
        );
        if !j.channels.is_empty() {
            indent(out, depth + 1);
            let names: Vec<&str> = j.channels.iter().map(|c| c.name()).collect();
            let _ = writeln!(out, "CHANNELS {} {}", j.channels.len(), names.join(" "));
        }
        for &c in &children[idx] {
            write_joint(out, sk, children, c, depth + 1);
        }
        if let Some(e) = j.end_site {
            indent(out, depth + 1);
            out.push_str("End Site\n");
            indent(out, depth + 1);
            out.push_str("{\n");
            indent(out, depth + 2);
            let _ = writeln!(out, "OFFSET {} {} {}", e[0], e[1], e[2]);
            indent(out, depth + 1);
            out.push_str("}\n");
        }
        indent(out, depth);
        out.push_str("}\n");
    }
    for (idx, j) in sk.joints.iter().enumerate() {
        if j.parent.is_none() {
            write_joint(&mut out, sk, &children, idx, 0);
        }
    }
    let _ = writeln!(
        out,
        "MOTION\nFrames: {}\nFrame Time: {}",
        sk.frame_count(),
        sk.frame_time_s
    );
    for f in 0..sk.frame_count() {
        let mut first = true;
        for v in sk.frame_values(f) {
            if !first {
                out.push(' ');
            }
            first = false;
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_str(text: &str) -> Result<Motion, FormatError> {
        read(text.as_bytes(), "t", &ReadOptions::default())
    }

    /// Layouts other exporters write: braces on the name's line, lower-case `End site`, names
    /// with colons and spaces, a joint without channels, two roots, frames wrapped over lines.
    #[test]
    fn exporter_variants() {
        let text = "HIERARCHY\nROOT mixamorig:Hips {\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n JOINT Left Up Leg {\n  OFFSET 0 -40 0\n  CHANNELS 0\n  End site {\n   OFFSET 0 -40 0\n  }\n }\n}\nROOT Prop\n{\n OFFSET 100 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.0416667\n0 90 0 0 0 90\n 1 2 3\n1 90 0 0 0 0 4 5 6\n";
        let m = read_str(text).unwrap();
        assert_eq!(m.fps(), 24.0);
        assert_eq!(m.frame_count(), 2);
        assert_eq!(
            m.point_names(),
            ["mixamorig:Hips", "Left Up Leg", "Left Up Leg_End", "Prop"]
        );
        assert_eq!(m.source_units, "cm");
        // Frame 0: hips rotated 90 deg about z, so the leg (0,-40,0) points along +x.
        let leg = m.position(0, 1).unwrap();
        assert!(
            (leg[0] - 0.4).abs() < 1e-12 && (leg[1] - 0.9).abs() < 1e-12,
            "{leg:?}"
        );
        assert_eq!(m.position(1, 3).unwrap(), [0.04, 0.05, 0.06]);
        assert_eq!(m.edges, [[0, 1], [1, 2]]);
    }

    #[test]
    fn errors_say_where() {
        let e = read_str("HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n").unwrap_err();
        assert_eq!(e.location, Location::Line(5));
        let e = read_str(
            "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Wrotation\n}\n",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("line 5") && e.to_string().contains("Wrotation"),
            "{e}"
        );
        let e = read_str("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\nFrame Time: 0\n1\n2\n").unwrap_err();
        assert!(e.to_string().contains("Frame Time"), "{e}");
        let e = read_str("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n1\n2\n").unwrap_err();
        assert!(
            matches!(
                e.kind,
                FormatErrorKind::CountMismatch {
                    declared: 3,
                    found: 2,
                    ..
                }
            ),
            "{e}"
        );
    }
}
